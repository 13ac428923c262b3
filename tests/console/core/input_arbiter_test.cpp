#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "console/core/input_arbiter.hpp"

namespace fogbot::console {
namespace {

// Keyboard: speed scale 0.5 of 0.45 m/s, so a held w drives at 0.225 m/s; a first press holds for
// 600 ms. Joystick: no deadzone and no expo, so a full stick is exactly 0.45 m/s.
constexpr double kKeyForwardMps = 0.225;
constexpr double kStickForwardMps = 0.45;
constexpr std::int16_t kStickUp = -32767;  // up is negative; the linear axis is inverted
constexpr int kDeadman = 4;                 // LB

JoystickConfig pad_config() {
  JoystickConfig config;
  config.deadzone = 0;
  config.expo = 0;
  return config;
}

InputArbiterConfig config_with(bool joystick, bool script) {
  InputArbiterConfig config;
  if (joystick) config.joystick = pad_config();
  config.script = script;
  return config;
}

std::vector<JsEvent> deadman(bool held) { return {{0, static_cast<std::int16_t>(held ? 1 : 0), kJsEventButton, kDeadman}}; }
const std::vector<JsEvent> kStickForward = {{0, kStickUp, kJsEventAxis, 1}};
const std::vector<JsEvent> kStickForwardDeadmanHeld = {{0, kStickUp, kJsEventAxis, 1},
                                                       {0, 1, kJsEventButton, kDeadman}};

PlayerTick script_drive(double linear_mps) {
  PlayerTick tick;
  tick.drive = DriveSetpoint{linear_mps, 0, 0};
  return tick;
}

TEST(InputArbiter, NoInputMeansNoDrive) {
  InputArbiter arbiter(config_with(true, false));
  const InputDecision decision = arbiter.decide(0);
  EXPECT_FALSE(decision.drive);
  EXPECT_EQ(decision.in_charge, InputSource::keyboard);  // the deadman is not held
}

TEST(InputArbiter, TheKeyboardDrivesWhileAKeyIsHeld) {
  InputArbiter arbiter(config_with(false, false));
  const std::vector<int> w = {'w'};
  EXPECT_TRUE(arbiter.on_live_input(w, {}, 0).actions.empty());  // motion, not an action
  auto decision = arbiter.decide(20'000);
  ASSERT_TRUE(decision.drive);
  EXPECT_DOUBLE_EQ(decision.drive->linear_mps, kKeyForwardMps);
  EXPECT_EQ(decision.in_charge, InputSource::keyboard);
  // The first press holds until 600 ms; after that nothing drives.
  EXPECT_TRUE(arbiter.decide(599'999).drive);
  EXPECT_FALSE(arbiter.decide(600'000).drive);
}

TEST(InputArbiter, AHeldDeadmanDrivesOverTheKeyboardAndHandsBackOnRelease) {
  InputArbiter arbiter(config_with(true, false));
  const std::vector<int> w = {'w'};
  arbiter.on_live_input(w, kStickForward, 0);
  // Deadman up: the stick is ignored and the held key drives.
  auto decision = arbiter.decide(10'000);
  EXPECT_EQ(decision.in_charge, InputSource::keyboard);
  ASSERT_TRUE(decision.drive);
  EXPECT_DOUBLE_EQ(decision.drive->linear_mps, kKeyForwardMps);
  // Deadman down: the stick drives, the held key is ignored.
  arbiter.on_live_input({}, deadman(true), 20'000);
  decision = arbiter.decide(20'000);
  EXPECT_EQ(decision.in_charge, InputSource::joystick);
  ASSERT_TRUE(decision.drive);
  EXPECT_DOUBLE_EQ(decision.drive->linear_mps, kStickForwardMps);
  // Deadman up again while w is still held (first press at 0 holds to 600 ms): the keyboard drives.
  arbiter.on_live_input({}, deadman(false), 40'000);
  decision = arbiter.decide(40'000);
  EXPECT_EQ(decision.in_charge, InputSource::keyboard);
  ASSERT_TRUE(decision.drive);
  EXPECT_DOUBLE_EQ(decision.drive->linear_mps, kKeyForwardMps);
}

TEST(InputArbiter, ReleasingTheDeadmanWithNothingElseHeldStops) {
  // The arbiter's nullopt drive after a held one is what makes the sender queue its stop.
  InputArbiter arbiter(config_with(true, false));
  CommandSender sender;
  arbiter.on_live_input({}, kStickForwardDeadmanHeld, 0);
  sender.set_drive(arbiter.decide(0).drive);
  auto sent = sender.tick();
  ASSERT_EQ(sent.size(), 1U);
  EXPECT_EQ(sent[0].kind, CommandKind::drive);
  arbiter.on_live_input({}, deadman(false), 20'000);
  const InputDecision decision = arbiter.decide(20'000);
  EXPECT_FALSE(decision.drive);
  sender.set_drive(decision.drive);
  sent = sender.tick();
  ASSERT_EQ(sent.size(), 1U);
  EXPECT_EQ(sent[0].kind, CommandKind::stop);
}

TEST(InputArbiter, AScriptExcludesLiveDriveAndDrivesOnlyOnTheTicksItRan) {
  InputArbiter arbiter(config_with(true, true));
  const std::vector<int> w = {'w'};
  arbiter.on_live_input(w, kStickForwardDeadmanHeld, 0);
  // Key held and deadman held, but a script plays and has not ticked: nothing drives.
  auto decision = arbiter.decide(0);
  EXPECT_EQ(decision.in_charge, InputSource::script);
  EXPECT_FALSE(decision.drive);
  // The script's drive goes out on the tick it ran, and only then.
  arbiter.on_script(script_drive(0.3));
  decision = arbiter.decide(20'000);
  ASSERT_TRUE(decision.drive);
  EXPECT_DOUBLE_EQ(decision.drive->linear_mps, 0.3);
  EXPECT_FALSE(arbiter.decide(40'000).drive);
}

TEST(InputArbiter, LiveActionsPassDuringAScriptInTheOrderTheyCame) {
  InputArbiter arbiter(config_with(true, true));
  const std::vector<int> keys = {' ', 'e'};
  const std::vector<JsEvent> pad = {{0, 1, kJsEventButton, 3}};  // Y: stop
  const LiveRequests live = arbiter.on_live_input(keys, pad, 0);
  ASSERT_EQ(live.actions.size(), 3U);
  EXPECT_EQ(live.actions[0].kind, CommandKind::stop);
  EXPECT_EQ(live.actions[1].kind, CommandKind::estop);
  EXPECT_EQ(live.actions[2].kind, CommandKind::stop);
  PlayerTick tick;
  tick.actions = {PlayerAction{CommandKind::arm, ArmAction::clap}};
  const auto script_actions = arbiter.on_script(tick);
  ASSERT_EQ(script_actions.size(), 1U);
  EXPECT_EQ(script_actions[0], (PlayerAction{CommandKind::arm, ArmAction::clap}));
}

TEST(InputArbiter, WithoutAScriptAPlayerTickCannotDrive) {
  InputArbiter arbiter(config_with(false, false));
  arbiter.on_script(script_drive(0.3));
  const InputDecision decision = arbiter.decide(0);
  EXPECT_EQ(decision.in_charge, InputSource::keyboard);
  EXPECT_FALSE(decision.drive);
}

TEST(InputArbiter, ShutdownSendsOneStopAndNoDriveFromAnyInput) {
  InputArbiter arbiter(config_with(true, true));
  const std::vector<int> w = {'w'};
  arbiter.on_live_input(w, kStickForwardDeadmanHeld, 0);
  const auto stop = arbiter.begin_shutdown(false);
  ASSERT_EQ(stop.size(), 1U);
  EXPECT_EQ(stop[0].kind, CommandKind::stop);
  EXPECT_TRUE(arbiter.begin_shutdown(false).empty());  // once
  EXPECT_TRUE(arbiter.stopping());
  arbiter.on_script(script_drive(0.3));
  const InputDecision decision = arbiter.decide(20'000);
  EXPECT_FALSE(decision.drive);
  EXPECT_FALSE(decision.in_charge);
  // Live input is no longer taken.
  const std::vector<int> estop = {'e'};
  EXPECT_TRUE(arbiter.on_live_input(estop, {}, 40'000).actions.empty());
}

TEST(InputArbiter, ShutdownOverALatchedEstopPushesNoStop) {
  InputArbiter arbiter(config_with(false, false));
  EXPECT_TRUE(arbiter.begin_shutdown(true).empty());
  EXPECT_TRUE(arbiter.stopping());
  EXPECT_FALSE(arbiter.decide(0).drive);
}

TEST(InputArbiter, QuitAndHelpAreRequestsForTheProgram) {
  InputArbiter arbiter(config_with(false, false));
  const std::vector<int> help_twice = {'h', 'h'};
  EXPECT_FALSE(arbiter.on_live_input(help_twice, {}, 0).toggle_help);  // flipped twice
  const std::vector<int> help_once = {'h'};
  EXPECT_TRUE(arbiter.on_live_input(help_once, {}, 0).toggle_help);
  const std::vector<int> q = {'q'};
  const LiveRequests quit = arbiter.on_live_input(q, {}, 0);
  EXPECT_TRUE(quit.quit);
  ASSERT_EQ(quit.actions.size(), 1U);  // q sends a stop of its own
  EXPECT_EQ(quit.actions[0].kind, CommandKind::stop);
  EXPECT_FALSE(arbiter.stopping());  // the program begins the shutdown
}

TEST(InputArbiter, JoystickEventsWithoutAJoystickAreIgnored) {
  InputArbiter arbiter(config_with(false, false));
  std::vector<JsEvent> pad = kStickForwardDeadmanHeld;
  pad.push_back({0, 1, kJsEventButton, 1});  // B: e-stop
  EXPECT_TRUE(arbiter.on_live_input({}, pad, 0).actions.empty());
  EXPECT_FALSE(arbiter.decide(0).drive);
}

TEST(InputArbiter, MainInputIsTheScriptThenTheJoystickThenTheKeyboard) {
  EXPECT_EQ(InputArbiter(config_with(true, true)).main_input(), InputSource::script);
  EXPECT_EQ(InputArbiter(config_with(true, false)).main_input(), InputSource::joystick);
  EXPECT_EQ(InputArbiter(config_with(false, false)).main_input(), InputSource::keyboard);
  EXPECT_STREQ(to_string(InputSource::script), "script");
  EXPECT_STREQ(to_string(InputSource::joystick), "joystick");
  EXPECT_STREQ(to_string(InputSource::keyboard), "keyboard");
  EXPECT_STREQ(to_string(InputSource::foxglove), "foxglove");
}

TEST(InputArbiter, RejectsABadKeyboardOrJoystickConfiguration) {
  InputArbiterConfig config;
  config.keyboard.max_linear_mps = 0;
  EXPECT_THROW(InputArbiter{config}, std::invalid_argument);
  config = InputArbiterConfig{};
  config.joystick = JoystickConfig{};
  config.joystick->deadzone = 1.0;
  EXPECT_THROW(InputArbiter{config}, std::invalid_argument);
}

// Foxglove's Teleop panel: a twist of 0.3 m/s forward, held 300 ms (RemoteTeleopConfig's default).
constexpr const char* kTwistForward = R"({"linear": {"x": 0.3}, "angular": {"z": 0}})";

InputArbiterConfig remote_config() {
  InputArbiterConfig config;
  config.remote = RemoteTeleopConfig{};
  return config;
}

TEST(InputArbiter, AFoxgloveTwistDrivesForItsHoldThenTheSenderStops) {
  InputArbiter arbiter(remote_config());
  CommandSender sender;
  EXPECT_EQ(arbiter.on_remote_twist(kTwistForward, 0), TwistResult::held);
  // 50 Hz ticks: t = 0, 20, ..., 280 ms drive (15 ticks); at 300 ms the hold is over and the
  // sender queues its 3-copy stop, one copy on each of the ticks at 300, 320 and 340 ms.
  int drives = 0, stops = 0;
  for (std::int64_t t = 0; t <= 400'000; t += 20'000) {
    const InputDecision decision = arbiter.decide(t);
    if (t < 300'000) {
      EXPECT_EQ(decision.in_charge, InputSource::foxglove) << t;
      ASSERT_TRUE(decision.drive) << t;
      EXPECT_DOUBLE_EQ(decision.drive->linear_mps, 0.3);
    } else {
      EXPECT_FALSE(decision.drive) << t;
    }
    sender.set_drive(decision.drive);
    for (const Command& c : sender.tick()) {
      drives += c.kind == CommandKind::drive;
      stops += c.kind == CommandKind::stop;
    }
  }
  EXPECT_EQ(drives, 15);
  EXPECT_EQ(stops, 3);
}

TEST(InputArbiter, TheKeysAtTheConsoleWinOverAFoxgloveTwist) {
  InputArbiter arbiter(remote_config());
  const std::vector<int> w = {'w'};
  arbiter.on_live_input(w, {}, 0);
  arbiter.on_remote_twist(kTwistForward, 0);
  auto decision = arbiter.decide(0);
  EXPECT_EQ(decision.in_charge, InputSource::keyboard);
  ASSERT_TRUE(decision.drive);
  EXPECT_DOUBLE_EQ(decision.drive->linear_mps, kKeyForwardMps);
  // The key's first press holds 600 ms, the twist 300 ms: a twist renewed at 500 ms takes over at
  // 600 ms, when the key is no longer held.
  arbiter.on_remote_twist(kTwistForward, 500'000);
  decision = arbiter.decide(600'000);
  EXPECT_EQ(decision.in_charge, InputSource::foxglove);
  ASSERT_TRUE(decision.drive);
  EXPECT_DOUBLE_EQ(decision.drive->linear_mps, 0.3);
}

TEST(InputArbiter, AFoxgloveTwistNeverDrivesWithoutTeleopOrDuringAScriptOrShutdown) {
  InputArbiter plain(config_with(false, false));
  EXPECT_EQ(plain.on_remote_twist(kTwistForward, 0), TwistResult::rejected);
  EXPECT_FALSE(plain.decide(0).drive);

  InputArbiterConfig scripted = remote_config();
  scripted.script = true;
  InputArbiter script(scripted);
  EXPECT_EQ(script.on_remote_twist(kTwistForward, 0), TwistResult::rejected);
  EXPECT_FALSE(script.decide(0).drive);  // the script played nothing this tick

  InputArbiter stopping(remote_config());
  stopping.on_remote_twist(kTwistForward, 0);
  EXPECT_EQ(stopping.begin_shutdown(false).size(), 1U);  // the shutdown's stop
  EXPECT_FALSE(stopping.decide(0).drive);
  EXPECT_EQ(stopping.on_remote_twist(kTwistForward, 10'000), TwistResult::rejected);
  EXPECT_FALSE(stopping.decide(20'000).drive);
}

TEST(InputArbiter, AnObserverDrivesNothingAndPushesNothingNotEvenAtShutdown) {
  InputArbiterConfig config;
  config.observe = true;
  InputArbiter arbiter(config);
  EXPECT_EQ(arbiter.main_input(), InputSource::none);
  // w, space (stop), e (e-stop), p (pickup), 1 (arm): no motion and no action; h and q still work.
  const std::vector<int> keys = {'w', ' ', 'e', 'p', '1', 'h', 'q'};
  const LiveRequests live = arbiter.on_live_input(keys, {}, 0);
  EXPECT_TRUE(live.actions.empty());
  EXPECT_TRUE(live.toggle_help);
  EXPECT_TRUE(live.quit);
  const InputDecision decision = arbiter.decide(20'000);
  EXPECT_FALSE(decision.drive);
  EXPECT_FALSE(decision.in_charge);
  EXPECT_TRUE(arbiter.begin_shutdown(false).empty());
  // With nothing held and nothing pushed, the sender sends nothing at all.
  CommandSender sender;
  sender.set_drive(arbiter.decide(40'000).drive);
  EXPECT_TRUE(sender.tick().empty());
}

TEST(InputArbiter, AnObserverTakesNoScriptJoystickOrRemoteTeleop) {
  for (int which = 0; which < 3; ++which) {
    InputArbiterConfig config;
    config.observe = true;
    if (which == 0) config.script = true;
    if (which == 1) config.joystick = pad_config();
    if (which == 2) config.remote = RemoteTeleopConfig{};
    EXPECT_THROW(InputArbiter{config}, std::invalid_argument) << which;
  }
}

}  // namespace
}  // namespace fogbot::console
