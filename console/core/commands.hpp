#pragma once
// The operator's commands as the console core sees them, and the one sending path every input
// (keyboard, joystick, script) goes through. The program maps these onto protocol messages.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace fogbot::console {

/// Arm presets of the paper's teleoperation interface (grasp, clap, "disco") and the release.
enum class ArmAction : std::uint8_t { grasp, release, clap, disco };
const char* to_string(ArmAction action);
std::optional<ArmAction> arm_action_from_string(const std::string& name);

/// What a command asks of the robot.
enum class CommandKind : std::uint8_t {
  drive,          // velocity set-point, sent every tick while an input holds it
  stop,           // explicit stop, sent as several copies
  estop,          // latch the emergency stop
  estop_release,  // release it
  arm,            // run an arm preset
  pickup_start,   // start the automatic pickup
  pickup_cancel,  // cancel it
};
const char* to_string(CommandKind kind);

/// A velocity set-point: forward speed, yaw rate and knee (height) rate.
struct DriveSetpoint {
  double linear_mps = 0;
  double yaw_rate_radps = 0;
  double height_rate_mps = 0;
  bool operator==(const DriveSetpoint&) const = default;
};

/// One command to put on the wire. `copy` numbers the copies of a repeated command (0-based);
/// `command_id` is the same for all copies of one operator action so that the edge can act once.
struct Command {
  CommandKind kind = CommandKind::drive;
  DriveSetpoint drive;
  ArmAction arm = ArmAction::grasp;
  std::int32_t tag_id = -1;  // pickup_start: -1 any tag
  std::uint8_t copy = 0;
  std::uint64_t command_id = 0;
  bool operator==(const Command&) const = default;
};

/// Configuration of the sending path.
struct SenderConfig {
  std::int64_t tick_us = 20'000;        // 50 Hz: the console's tick, which is its send rate
  std::uint8_t stop_copies = 3;         // teleop_twist_joy users found single stops lost over Wi-Fi
  std::uint8_t discrete_copies = 3;     // arm / pickup / release copies (same command_id)
  std::uint16_t copy_spacing_ticks = 1;   // ticks between two copies of one action (20 ms at 50 Hz)
  // A pickup start has no backstop on the robot's side (a lost stop has the liveness window; a lost
  // start has nothing), so after its quick copies it is repeated every start_resend_ticks ticks,
  // start_resends times, until acknowledge(pickup_start) (the server's "pickup started").
  std::uint8_t start_resends = 10;
  std::uint16_t start_resend_ticks = 10;  // 200 ms at 50 Hz: 2 s of resends in all
  std::size_t max_pending = 32;         // queued discrete commands; more are dropped and counted
  void validate() const;                // throws std::invalid_argument
};

/// The sending path at `send_hz` packets a second (10 to 200; throws std::invalid_argument naming
/// --send-hz otherwise): the tick is the send rate, while what an operator feels stays in
/// milliseconds whatever the rate: copies of one action 20 ms apart, a pickup start resent every
/// 200 ms (both rounded to whole ticks).
SenderConfig sender_config_at(double send_hz);

/// The single sending path. Inputs set the held drive set-point and push discrete actions; tick()
/// returns what to send this tick: the drive (while held), then pending copies, one copy of each
/// action per tick so that a burst loss does not take all copies. While the e-stop is latched an
/// estop copy goes out every tick and drive is suppressed. When a held drive ends (release), a stop
/// is queued automatically.
class CommandSender {
 public:
  explicit CommandSender(SenderConfig config = {});

  /// The drive an input holds now (nullopt: nothing held).
  void set_drive(std::optional<DriveSetpoint> drive);
  /// Queues an operator action (stop, estop, estop_release, arm, pickup_*). Drive is ignored here.
  /// Returns the command_id its copies carry, or nullopt when nothing new was queued (drive, estop,
  /// a release with no latch, a stop joining the one on its way, the queue full).
  std::optional<std::uint64_t> push(CommandKind kind, ArmAction arm = ArmAction::grasp, std::int32_t tag_id = -1);
  /// What to send this tick.
  std::vector<Command> tick();
  /// The far end confirmed an action of this kind: its resends stop (its quick copies still go out).
  void acknowledge(CommandKind kind);

  [[nodiscard]] bool estop_latched() const { return estop_latched_; }
  [[nodiscard]] std::optional<DriveSetpoint> held_drive() const { return drive_; }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_; }
  [[nodiscard]] std::uint64_t sent() const { return sent_; }
  [[nodiscard]] const SenderConfig& config() const { return config_; }

 private:
  struct Pending {
    Command command;
    std::uint8_t remaining = 0;       // quick copies, every copy_spacing_ticks ticks
    std::uint8_t resends = 0;         // then this many, every start_resend_ticks ticks
    std::uint16_t wait_ticks = 0;     // ticks until the next copy or resend (0 or 1: this tick)
    std::uint8_t sent_copies = 0;
  };
  std::optional<std::uint64_t> enqueue(Command command, std::uint8_t copies);

  SenderConfig config_;
  std::optional<DriveSetpoint> drive_;
  bool was_driving_ = false;
  bool estop_latched_ = false;
  std::uint8_t estop_copy_ = 0;
  std::deque<Pending> pending_;
  std::uint64_t next_id_ = 1;
  std::uint64_t dropped_ = 0;
  std::uint64_t sent_ = 0;
};

}  // namespace fogbot::console
