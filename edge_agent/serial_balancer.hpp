#pragma once
// The serial balancer backend: fogbot-edge to a low-level controller on a UART or USB serial line,
// framed by the fogbot_link C library (docs/balancer_link.md, "The serial link"); the controller side
// is that library in the robot's firmware, or fogbot-serial-emulator on a pseudo-terminal.
//
// Every edge tick sends one command frame; state frames (200 Hz) and statistics frames (1 Hz) come
// back. It never blocks the tick: reads and writes are asynchronous (Boost.Asio serial_port), at most
// one write is in flight and a tick that finds one, or a driver queue holding more than two frames,
// sends nothing (a late command is worth less than the next one). A device that closes (read error,
// end of file, hang-up: unplugged) is reported down and reopened every reopen_period_us from the tick
// until it is back. The camera does not travel on the serial link. SerialLinkHealth decides whether
// the link is up; this class holds no policy of its own.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "edge_agent/balancer.hpp"
#include "edge_agent/serial_device.hpp"
#include "edge_agent/serial_link_health.hpp"
#include "fogbot_link/decoder.h"
#include "fogbot_link/messages.h"
#include "protocol/transport/endpoint.hpp"

namespace fogbot::edge {

struct SerialBalancerConfig {
  SerialDeviceConfig device;
  SerialLinkConfig link;
  HeightRange heights{0.1211, 0.4737, 0.339184};  // the simulated robot's knee range, docs/sim.md
};

class SerialBalancer final : public Balancer {
 public:
  /// Opens the device. Throws std::invalid_argument naming --device (or --baud) when it cannot: a
  /// missing device, one in use, not a serial device, a rate it refuses.
  SerialBalancer(transport::asio::io_context& io, const SerialBalancerConfig& config);
  ~SerialBalancer() override;
  [[nodiscard]] HeightRange height_range() const override { return config_.heights; }
  void command(const BalancerSetpoint& setpoint, std::int64_t now_us) override;
  [[nodiscard]] std::optional<RobotReport> report() const override { return report_; }
  std::optional<CameraImage> take_frame() override { return std::nullopt; }
  [[nodiscard]] nlohmann::json truth() const override;
  [[nodiscard]] bool connected() const override { return health_.connected(last_now_us_); }
  [[nodiscard]] nlohmann::json link_report() const override;

 private:
  void start_read();
  void on_read(const boost::system::error_code& ec, std::size_t n, std::uint64_t generation);
  void on_frame(const fogbot_link_frame& frame, std::int64_t now_us);
  void close_device(const std::string& reason, std::int64_t now_us);
  void try_reopen(std::int64_t now_us);
  void send(const BalancerSetpoint& setpoint);

  SerialBalancerConfig config_;
  transport::asio::serial_port port_;
  std::uint64_t generation_ = 0;  // bumped at every close: handlers of a closed port do nothing
  std::array<std::uint8_t, 512> rx_{};
  std::array<std::uint8_t, FOGBOT_LINK_MAX_WIRE_BYTES> tx_{};
  bool writing_ = false;
  fogbot_link_decoder decoder_{};
  std::uint16_t tx_seq_ = 0;
  SerialLinkHealth health_;
  std::int64_t last_now_us_ = 0;
  std::string last_reopen_error_;
  std::optional<RobotReport> report_;
  std::optional<fogbot_link_stats> controller_stats_;
  std::uint8_t controller_command_state_ = FOGBOT_LINK_COMMAND_NONE;
  bool fell_ = false;
  double peak_lean_rad_ = 0;

  struct Counters {
    std::uint64_t frames_sent = 0, bytes_sent = 0, skipped_busy = 0, skipped_backlog = 0, write_errors = 0,
                  states = 0, states_refused = 0, stats_frames = 0, unexpected_frames = 0;
  } counters_;
};

}  // namespace fogbot::edge
