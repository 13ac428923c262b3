#pragma once
// The external balancer backend: a UDP link to a separate low-level controller process (the robot's own
// computer on real hardware, or `fogbot-sim --serve` in CI). docs/balancer_link.md documents it.
// The edge sends a balancer_command every tick; the controller answers with balancer_state at its own
// rate and streams camera frames as frame_fragment datagrams. Both directions are authenticated with
// one pre-shared key of role low-level.
#include <optional>

#include "edge_agent/balancer.hpp"
#include "protocol/frame_assembly.hpp"
#include "protocol/keys.hpp"
#include "protocol/transport/endpoint.hpp"

namespace fogbot::edge {

struct UdpBalancerConfig {
  transport::udp::endpoint peer;
  transport::udp::endpoint bind = transport::parse_endpoint("127.0.0.1:0");
  protocol::KeyFile key;
  HeightRange heights{0.1211, 0.4737, 0.339184};  // the simulated robot's knee range, docs/sim.md
  std::int64_t silence_us = 200'000;               // no state for this long: disconnected
};

class UdpBalancer final : public Balancer {
 public:
  UdpBalancer(transport::asio::io_context& io, const UdpBalancerConfig& config);
  [[nodiscard]] HeightRange height_range() const override { return config_.heights; }
  void command(const BalancerSetpoint& setpoint, std::int64_t now_us) override;
  [[nodiscard]] std::optional<RobotReport> report() const override { return report_; }
  std::optional<CameraImage> take_frame() override;
  [[nodiscard]] nlohmann::json truth() const override;
  [[nodiscard]] bool connected() const override;

 private:
  UdpBalancerConfig config_;
  protocol::Keyring keys_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  protocol::FrameAssembler assembler_;
  std::optional<RobotReport> report_;
  std::optional<CameraImage> frame_;
  std::int64_t last_state_us_ = 0;
  std::int64_t last_now_us_ = 0;
  std::uint64_t states_ = 0;
  bool fell_ = false;
  double peak_lean_rad_ = 0;
};

}  // namespace fogbot::edge
