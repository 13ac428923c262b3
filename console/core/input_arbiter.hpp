#pragma once
// Which of the console's inputs drives the robot, and what the inputs ask the CommandSender for.
// The rule, checked in this order each tick:
//   1. Once shutdown has begun (q, a signal, the script's end, --duration-s) nothing drives, and
//      shutdown pushes one stop, unless the e-stop is latched (its copies keep going instead).
//   2. A script, when one was given, is in charge for the whole run: only its drive goes out, and
//      only on the ticks the player ran (nothing before the script starts or after it ends).
//      Keys and joystick never drive during a script.
//   3. Without a script, a joystick whose deadman is held drives with its stick.
//   4. Otherwise the keyboard drives when it holds a drive: the held keys, or the latched velocity.
//   5. Otherwise a twist from Foxglove's Teleop panel (only with --foxglove-teleop) drives while it
//      is held (RemoteTeleop: a hold time after each message, like a key). The keys at the console
//      win over it, and it never drives during a script.
// An observer (--observe) drives nothing and pushes nothing, not even the shutdown's stop: its keys
// only quit and toggle the help, so that a second console can watch a robot without ever moving or
// stopping it.
// An input in charge that holds nothing (no key held, deadman just released) means no drive; the
// sender then sends the stop of the drive that ended, and nothing more. The discrete actions (stop,
// e-stop, release, arm, pickup) of every input are pushed whoever is in charge, in the order they
// come (keys, joystick buttons, script): a live stop or e-stop always reaches the robot, during a
// script too. Pure: time is an argument.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "console/core/commands.hpp"
#include "console/core/joystick.hpp"
#include "console/core/keyboard.hpp"
#include "console/core/remote_teleop.hpp"
#include "console/core/script.hpp"

namespace fogbot::console {

/// The console's inputs.
enum class InputSource : std::uint8_t { script, joystick, keyboard, foxglove, none };
const char* to_string(InputSource source);

struct InputArbiterConfig {
  KeyboardConfig keyboard;
  std::optional<JoystickConfig> joystick;  // set when a joystick is attached
  bool script = false;                     // a script plays
  std::optional<RemoteTeleopConfig> remote;  // set when Foxglove's Teleop panel may drive
  bool observe = false;                    // an observer: nothing drives, nothing is pushed
  /// Throws std::invalid_argument naming the bad field (the keyboard's and joystick's own checks).
  void validate() const;
};

/// What the live inputs of one tick (keys, joystick events) asked for besides motion.
struct LiveRequests {
  std::vector<PlayerAction> actions;  // to push, in the order they were typed or pressed
  bool quit = false;                  // q: begin shutdown
  bool toggle_help = false;           // the help overlay flips (an odd number of h presses)
};

/// The drive of one tick and the input it comes from.
struct InputDecision {
  std::optional<DriveSetpoint> drive;       // nullopt: nothing drives this tick
  std::optional<InputSource> in_charge;     // nullopt once shutdown has begun
};

class InputArbiter {
 public:
  /// Validates the configuration.
  explicit InputArbiter(InputArbiterConfig config);

  /// The keys typed and joystick events due since the last tick, at now_us. Their discrete actions
  /// are returned to push whoever is in charge; their motion is kept for decide(). Ignored (nothing
  /// returned) once shutdown has begun.
  LiveRequests on_live_input(std::span<const int> keys, std::span<const JsEvent> joystick,
                             std::int64_t now_us);
  /// The script player's output of this tick: its drive is held for this tick's decide(), its
  /// actions are returned to push. Without a script (config.script false) the drive is ignored.
  std::vector<PlayerAction> on_script(const PlayerTick& tick);
  /// A twist's JSON from Foxglove at now_us (rule 5). Ignored without config.remote, during a
  /// script, for an observer and once shutdown has begun.
  TwistResult on_remote_twist(std::string_view json, std::int64_t now_us);
  /// Begins shutdown: from now on nothing drives. Returns the actions to push: one stop, unless
  /// the e-stop is latched or this is an observer; nothing on a second call.
  std::vector<PlayerAction> begin_shutdown(bool estop_latched);
  /// The drive for the tick at now_us, by the rule above. Ends the tick: the script's drive is
  /// used once.
  InputDecision decide(std::int64_t now_us);

  /// The input the operator chose: none for an observer, the script if there is one, else the
  /// joystick if attached, else the keyboard. The screen's title names it.
  [[nodiscard]] InputSource main_input() const;
  [[nodiscard]] bool stopping() const { return stopping_; }
  [[nodiscard]] const KeyboardDriver& keyboard() const { return keyboard_; }
  /// The tags the camera shows now, for the keyboard's `t` (KeyboardDriver::set_tags_in_view).
  void set_tags_in_view(std::span<const std::int32_t> ids) { keyboard_.set_tags_in_view(ids); }
  /// Foxglove's teleop input, when configured.
  [[nodiscard]] const std::optional<RemoteTeleop>& remote() const { return remote_; }

 private:
  InputArbiterConfig config_;
  KeyboardDriver keyboard_;
  std::optional<JoystickMapper> joystick_;
  std::optional<RemoteTeleop> remote_;
  std::optional<DriveSetpoint> script_drive_;  // this tick's, until decide()
  bool stopping_ = false;
};

}  // namespace fogbot::console
