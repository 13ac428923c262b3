#pragma once
// `fogbot-sim --serve`: the simulated robot as a separate low-level controller process, reached by
// fogbot-edge's UDP balancer link (docs/balancer_link.md), which is how real hardware attaches.
#include <cstdint>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "protocol/keys.hpp"
#include "protocol/transport/endpoint.hpp"
#include "protocol/transport/fixed_tick.hpp"
#include "sim/world.hpp"

namespace fogbot::sim {

struct ServeConfig {
  transport::udp::endpoint listen;
  protocol::KeyFile key;  // role low-level, shared with the edge
  SceneConfig scene;
  double duration_s = 0;  // 0: until SIGINT/SIGTERM
  int jpeg_quality = 80;
  std::int64_t command_timeout_us = 200'000;  // no command this long: ramp to rest by ourselves
  double timeout_decel_mps2 = 2.0;            // the edge's own deceleration limits
  double timeout_yaw_decel_radps2 = 4.0;
  std::int64_t tick_us = 5000;                // the balance controller's 200 Hz
};

class LowLevelServer {
 public:
  LowLevelServer(transport::asio::io_context& io, const ServeConfig& config);
  void shutdown();
  [[nodiscard]] bool stopped() const { return stopping_; }
  [[nodiscard]] nlohmann::json report() const;

 private:
  void tick(std::int64_t now_us);

  ServeConfig config_;
  std::unique_ptr<World> world_;
  protocol::Keyring keys_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  std::optional<transport::udp::endpoint> edge_;
  BalancerCommand command_{};
  std::uint32_t last_arm_seq_ = 0;
  ArmAction pending_arm_ = ArmAction::none;
  std::int64_t last_command_us_ = 0, last_tick_us_ = 0, start_us_ = 0;
  std::uint64_t commands_ = 0, timeouts_ = 0, frames_ = 0;
  std::uint32_t frame_id_ = 0;
  bool timed_out_ = true;
  bool stopping_ = false;
  bool fell_ = false;
  double peak_lean_rad_ = 0;
  transport::FixedTick tick_;  // last: it starts ticking once everything above exists
};

/// The --serve mode of fogbot-sim: builds the server from its flags and runs until done or signalled.
/// `law` is the simulated robot's balance law. Throws std::invalid_argument on a bad address, key or scene.
int run_serve(const std::string& listen, const std::string& key_path, const std::string& scene, std::uint64_t seed,
              double duration_s, const std::string& report_path, BalanceLaw law);

}  // namespace fogbot::sim
