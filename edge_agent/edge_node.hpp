#pragma once
// fogbot-edge's network side: one authenticated UDP endpoint to the server, the 200 Hz tick that runs
// the command unit and drives the balancer, telemetry, camera uplink, ping/pong clock sync and link
// supervision. It adapts messages to the pure CommandUnit and holds no policy of its own.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "edge_agent/balancer.hpp"
#include "edge_agent/core/command_unit.hpp"
#include "edge_agent/stop_meter.hpp"
#include "protocol/clock_sync.hpp"
#include "protocol/keys.hpp"
#include "protocol/transport/endpoint.hpp"

namespace fogbot::edge {

struct EdgeNodeConfig {
  transport::udp::endpoint server;
  transport::udp::endpoint bind;
  protocol::KeyFile key;               // this robot's key, shared with the server
  std::uint32_t server_id = 1;
  EdgeConfig core;
  std::int64_t telemetry_period_us = 50'000;
  std::int64_t ping_period_us = 250'000;
  std::int64_t hello_period_us = 500'000;
  std::int64_t link_timeout_us = 1'000'000;  // no datagram from the server for this long: link lost
  double duration_s = 0;                     // 0: run until signalled
  double pickup_hold_s = 2.0;                // box held clear this long: a pickup succeeded
  /// Called every 100 ms with one trace record (docs/design.md, "Traces"); empty: no trace.
  std::function<void(const nlohmann::json&)> trace;
};

class EdgeNode {
 public:
  EdgeNode(transport::asio::io_context& io, const EdgeNodeConfig& config, Balancer& balancer);
  /// Stops the timers and closes the socket; the io_context then runs out of work.
  void shutdown();
  [[nodiscard]] nlohmann::json report() const;
  [[nodiscard]] bool stopped() const { return stopping_; }

 private:
  void on_packet(const protocol::Packet& packet, const transport::udp::endpoint& from);
  void schedule_tick();
  void tick();
  void send(const protocol::Message& message);
  void send_telemetry(const TickOutput& out, std::int64_t now_us);
  void send_frame(const CameraImage& image);
  void raise_events(const TickOutput& out);
  /// `truth`: the balancer's, read once per 100 ms check.
  void check_pickup(std::int64_t now_us, const nlohmann::json& truth);
  void write_trace(const TickOutput& out, std::int64_t now_us, nlohmann::json truth);
  void start_pickup(std::int64_t now_us);

  EdgeNodeConfig config_;
  Balancer& balancer_;
  protocol::Keyring keys_;
  CommandUnit unit_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  transport::asio::steady_timer timer_;
  std::int64_t next_tick_us_ = 0;
  std::int64_t start_us_ = 0;
  protocol::ClockSync clock_;
  StopMeter stops_;

  bool registered_ = false;
  bool link_up_ = true;
  std::int64_t last_rx_us_ = 0;
  std::int64_t next_ping_us_ = 0, next_hello_us_ = 0, next_telemetry_us_ = 0, next_truth_us_ = 0;
  std::uint32_t ping_id_ = 0;
  std::uint32_t frame_id_ = 0;
  ArmRequest arm_request_ = ArmRequest::none;
  std::uint32_t arm_seq_ = 0;
  std::uint64_t last_arm_origin_seq_ = 0;
  std::uint64_t last_start_origin_seq_ = 0;  // the latest start_pickup request
  bool pickup_active_ = false;
  std::int64_t pickup_started_us_ = 0;
  TickOutput last_out_{};
  bool stopping_ = false;

  struct Counters {
    std::uint64_t drives = 0, drives_unsynced = 0, stops = 0, estops = 0, frames_sent = 0, fragments_sent = 0,
                  telemetry_sent = 0, window_expiries = 0, pickup_cancels_by_operator = 0, ticks = 0,
                  late_ticks = 0, arm_requests = 0;
  } counters_;
  struct Pickup {
    int attempts = 0;
    bool succeeded = false;
    double time_s = 0;
  } pickup_;
  double max_tick_late_ms_ = 0;
};

}  // namespace fogbot::edge
