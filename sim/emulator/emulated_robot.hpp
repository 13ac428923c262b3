#pragma once
// One lightweight emulated robot for the fleet's load benchmarks (docs/fleet.md, "Scale"): no ODE, no
// edge core; it says hello until a relay node accepts it, then sends telemetry at a fixed period,
// answers the node's pings and keeps books on the drives it receives (echoing the last one in its
// telemetry's setpoint). Pure: time is an argument and nothing here touches a socket, so hundreds of
// them fit in one process around one io_context (sim/emulator/robot_fleet_driver in the bench).
#include <array>
#include <cstdint>
#include <optional>

#include "protocol/messages.hpp"

namespace fogbot::sim {

struct EmulatedRobotConfig {
  std::uint32_t robot_id = 0;
  /// The attachment epoch of its hello (docs/fleet.md): a fresh run should use a fresh one.
  std::uint64_t epoch = 1;
  /// Between hellos while not accepted (the edge's own retry is 500 ms).
  std::int64_t hello_retry_us = 500'000;
  /// Telemetry period once accepted: 100 ms (10 Hz); a flooding robot is given a tenth of it.
  std::int64_t telemetry_period_us = 100'000;
  /// When the first hello goes, after the start time: spreads a crowd of robots' hellos and so
  /// their telemetry ticks.
  std::int64_t start_offset_us = 0;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

enum class EmulatedRobotState : std::uint8_t { hello_pending = 0, accepted = 1, refused = 2 };

/// What an emulated robot counted.
struct EmulatedRobotCounters {
  std::uint64_t hellos_sent = 0;
  std::uint64_t telemetry_sent = 0;
  /// Ticks that found the telemetry more than one period late: the schedule starts again from now
  /// rather than sending a burst.
  std::uint64_t telemetry_late = 0;
  std::uint64_t pings_answered = 0;
  std::uint64_t drives = 0;
  /// Drives whose origin_seq was not above the highest seen (duplicates and late ones).
  std::uint64_t drives_out_of_order = 0;
  /// origin_seq numbers skipped between consecutive drives (lost or still to come).
  std::uint64_t drive_seq_gaps = 0;
  /// Hello answers by result (index: protocol::HelloResult).
  std::array<std::uint64_t, 4> hello_results{};
  /// Messages a robot does not expect (counted and dropped).
  std::uint64_t ignored = 0;
};

class EmulatedRobot {
 public:
  /// Throws std::invalid_argument (config.validate()).
  EmulatedRobot(const EmulatedRobotConfig& config, std::int64_t start_us);

  /// What to send at `now_us`, if anything: a hello while not accepted (every hello_retry_us, also
  /// after a refusal: a full node may have room later), telemetry once accepted.
  std::optional<protocol::Message> tick(std::int64_t now_us);
  /// A verified message from the robot's relay node (`sent_us`: its header's send time). Returns the
  /// answer to send, if any (a Pong to a Ping).
  std::optional<protocol::Message> on_message(const protocol::Message& message, std::int64_t sent_us,
                                              std::int64_t now_us);

  [[nodiscard]] EmulatedRobotState state() const { return state_; }
  /// The last refusal's reason, if the node ever refused.
  [[nodiscard]] std::optional<protocol::HelloResult> last_refusal() const { return last_refusal_; }
  [[nodiscard]] const EmulatedRobotCounters& counters() const { return counters_; }
  [[nodiscard]] std::uint32_t id() const { return config_.robot_id; }
  /// The drive being echoed, if one arrived.
  [[nodiscard]] const std::optional<protocol::Drive>& last_drive() const { return last_drive_; }

 private:
  protocol::Telemetry telemetry(std::int64_t now_us) const;

  EmulatedRobotConfig config_;
  EmulatedRobotState state_ = EmulatedRobotState::hello_pending;
  std::optional<protocol::HelloResult> last_refusal_;
  std::int64_t next_hello_us_;
  std::int64_t next_telemetry_us_ = 0;
  std::uint64_t highest_seq_ = 0;
  std::optional<protocol::Drive> last_drive_;
  std::int64_t last_drive_us_ = 0;
  EmulatedRobotCounters counters_;
};

}  // namespace fogbot::sim
