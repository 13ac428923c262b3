#pragma once
// fogbot-edge's network side: one authenticated UDP endpoint to the server and the 200 Hz tick. It
// decodes messages into calls on the pure parts and sends what they decide: the CommandUnit (whether
// and how the robot moves, which arm and mode requests act), the SessionKeeper (hello, ping, clock
// sync, link time-out), to_telemetry() (the telemetry message), and the Balancer it drives, whose
// connected() it hands to the CommandUnit as the balancer link's state. It holds no policy of its own.
#include <cstdint>
#include <functional>
#include <memory>

#include <nlohmann/json.hpp>

#include "edge_agent/balancer.hpp"
#include "edge_agent/core/command_unit.hpp"
#include "edge_agent/stop_meter.hpp"
#include "protocol/keys.hpp"
#include "protocol/session_keeper.hpp"
#include "protocol/transport/endpoint.hpp"
#include "protocol/transport/fixed_tick.hpp"

namespace fogbot::edge {

struct EdgeNodeConfig {
  transport::udp::endpoint server;
  transport::udp::endpoint bind;
  protocol::KeyFile key;  // this robot's key, shared with the server
  std::uint32_t server_id = 1;
  EdgeConfig core;
  std::int64_t telemetry_period_us = 50'000;
  /// Hellos, pings, and the link time-out: no datagram from the server for session.silence_us
  /// (--link-timeout-ms) and the link counts as lost.
  protocol::SessionKeeperConfig session{500'000, 250'000, 1'000'000};
  double duration_s = 0;  // 0: run until signalled
  /// Called every 100 ms with one trace record (docs/design.md, "Traces"); empty: no trace.
  std::function<void(const nlohmann::json&)> trace;
};

class EdgeNode {
 public:
  /// Binds the socket and starts the tick. Throws std::invalid_argument for a configuration the
  /// command unit or the session keeper refuses, boost::system::system_error for an address that
  /// cannot be bound.
  EdgeNode(transport::asio::io_context& io, const EdgeNodeConfig& config, Balancer& balancer);
  /// Stops the tick and closes the socket; the io_context then runs out of work.
  void shutdown();
  /// The --report summary (docs/edge_core.md, "The edge report").
  [[nodiscard]] nlohmann::json report() const;
  [[nodiscard]] bool stopped() const { return stopping_; }

 private:
  void on_packet(const protocol::Packet& packet);
  void tick(std::int64_t now_us);
  void send(const protocol::Message& message);
  void send_frame(const CameraImage& image);
  void raise_events(const TickOutput& out);
  void write_trace(const TickOutput& out, std::int64_t now_us);
  /// Seconds of the run clock, which starts at the first tick (the balancer's truth uses it too).
  [[nodiscard]] double run_s(std::int64_t at_us) const { return static_cast<double>(at_us - start_us_) * 1e-6; }

  EdgeNodeConfig config_;
  Balancer& balancer_;
  protocol::Keyring keys_;
  CommandUnit unit_;
  protocol::SessionKeeper session_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  StopMeter stops_;
  std::int64_t start_us_ = 0;
  bool ticked_ = false;
  std::int64_t next_telemetry_us_ = 0, next_trace_us_ = 0;
  std::uint32_t frame_id_ = 0;
  bool balancer_up_ = false;  // the balancer's connected() at the last tick
  bool stopping_ = false;

  struct Counters {
    std::uint64_t drives = 0, drives_unsynced = 0, stops = 0, estops = 0, frames_sent = 0, fragments_sent = 0,
                  telemetry_sent = 0, window_expiries = 0, pickup_cancels_by_operator = 0, arm_requests = 0;
  } counters_;
  transport::FixedTick tick_;  // last: it starts ticking once everything above exists
};

}  // namespace fogbot::edge
