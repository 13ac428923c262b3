#include <gtest/gtest.h>

#include "console/core/action_feedback.hpp"
#include "console/core/pickup_tracking.hpp"
#include "console/core/script.hpp"
#include "tests/console/core/script_fixtures.hpp"

namespace fogbot::console {
namespace {

constexpr std::int64_t kTick = 20'000;  // 50 Hz

TEST(ScriptPlayer, DriveForHoldsTheSetpointForItsDuration) {
  // drive for 100 ms starting at t=1000000: held at t0, t0+20ms .. t0+80ms (5 ticks), released
  // at t0+100ms, then `stop` runs in that same tick.
  ScriptPlayer player(parse_ok("drive 0.3 0.1 for 100ms\nstop\n"));
  RobotStatus status;
  const std::int64_t t0 = 1'000'000;
  int driving_ticks = 0;
  for (int i = 0; i < 5; ++i) {
    const auto tick = player.tick(t0 + i * kTick, status);
    ASSERT_TRUE(tick.drive.has_value()) << i;
    EXPECT_DOUBLE_EQ(tick.drive->linear_mps, 0.3);
    EXPECT_TRUE(tick.actions.empty());
    ++driving_ticks;
  }
  const auto end = player.tick(t0 + 5 * kTick, status);
  EXPECT_FALSE(end.drive.has_value());
  ASSERT_EQ(end.actions.size(), 1U);
  EXPECT_EQ(end.actions[0].kind, CommandKind::stop);
  EXPECT_EQ(driving_ticks, 5);
  EXPECT_EQ(player.state(), PlayerState::finished);
  EXPECT_TRUE(player.succeeded());
}

TEST(ScriptPlayer, RateScalesDriveAndWaitButNotTimeouts) {
  // At rate 2, "wait 1s" lasts 0.5 s; "expect fell within 1s" still times out after 1 s.
  PlayerConfig config;
  config.rate = 2.0;
  ScriptPlayer player(parse_ok("wait 1s\nexpect fell within 1s\n"), config);
  RobotStatus status;
  player.tick(0, status);
  player.tick(480'000, status);
  EXPECT_EQ(player.step_index(), 0U);  // still waiting at 0.48 s
  player.tick(500'000, status);        // the wait ends, expect begins at 0.5 s
  EXPECT_EQ(player.step_index(), 1U);
  player.tick(1'480'000, status);      // 0.98 s into the expectation
  EXPECT_EQ(player.state(), PlayerState::running);
  player.tick(1'500'000, status);      // 1.0 s: timed out
  EXPECT_EQ(player.state(), PlayerState::finished);
  ASSERT_EQ(player.results().size(), 1U);
  EXPECT_FALSE(player.results()[0].passed);
  EXPECT_EQ(player.results()[0].at_us, 1'500'000);
  EXPECT_FALSE(player.succeeded());
}

TEST(ScriptPlayer, ExpectWithinPassesWhenConditionArrives) {
  ScriptPlayer player(parse_ok("pickup start\nexpect pickup succeeded within 60s\n"));
  RobotStatus status;
  auto first = player.tick(0, status);
  ASSERT_EQ(first.actions.size(), 1U);
  EXPECT_EQ(first.actions[0].kind, CommandKind::pickup_start);
  EXPECT_EQ(first.actions[0].tag_id, -1);
  status.pickup = PickupOutcome::running;
  player.tick(10'000'000, status);
  EXPECT_EQ(player.state(), PlayerState::running);
  status.pickup = PickupOutcome::succeeded;
  player.tick(46'000'000, status);  // Table I: the paper's auto pickup took 46 s
  EXPECT_TRUE(player.succeeded());
  EXPECT_EQ(player.passed(), 1);
  EXPECT_EQ(player.results()[0].at_us, 46'000'000);
}

TEST(ScriptPlayer, ExpectPickupSucceededFailsAtOnceWhenThePickupFails) {
  // The pickup fails at 30 s: the expectation fails then, not at its 90 s timeout.
  ScriptPlayer player(parse_ok("pickup start\nexpect pickup succeeded within 90s\nexpect not fell\n"));
  RobotStatus status;
  player.tick(0, status);
  status.pickup = PickupOutcome::running;
  player.tick(10'000'000, status);
  EXPECT_EQ(player.state(), PlayerState::running);
  status.pickup = PickupOutcome::failed;
  player.tick(30'000'000, status);
  EXPECT_EQ(player.state(), PlayerState::finished);
  ASSERT_EQ(player.results().size(), 2U);
  EXPECT_FALSE(player.results()[0].passed);
  EXPECT_EQ(player.results()[0].reason, "pickup failed");
  EXPECT_EQ(player.results()[0].at_us, 30'000'000);
  // "expect not pickup succeeded" is not cut short by a failure: it holds at once.
  Condition c;
  c.kind = ConditionKind::pickup_succeeded;
  c.negated = true;
  EXPECT_FALSE(cannot_hold(c, status));
}

TEST(ScriptPlayer, ARestartAfterAFailedPickupWaitsForTheNewOneInsteadOfFailingAtOnce) {
  // The previous pickup failed (an e-stop). "pickup start" ends its tick, so the expectation after it
  // is judged on the status the program has updated with the start (apply_own_action: pending on
  // the start's id), not on the failure; it passes when the new pickup (id 500) succeeds.
  ScriptPlayer player(parse_ok("pickup start\nexpect pickup succeeded within 60s\n"));
  RobotStatus status;
  on_pickup_status(499, PickupReport::failed, status);
  const auto first = player.tick(0, status);
  ASSERT_EQ(first.actions.size(), 1U);
  EXPECT_TRUE(player.results().empty());
  EXPECT_EQ(player.step_index(), 1U);
  apply_own_action(first.actions[0], 500, status);
  ASSERT_EQ(status.pickup, PickupOutcome::pending);
  on_pickup_status(499, PickupReport::failed, status);  // the old outcome, repeated: ignored
  player.tick(kTick, status);
  player.tick(200'000, status);
  EXPECT_EQ(player.state(), PlayerState::running);
  EXPECT_TRUE(player.results().empty());
  on_pickup_status(500, PickupReport::running, status);
  player.tick(400'000, status);
  on_pickup_status(500, PickupReport::succeeded, status);
  player.tick(40'000'000, status);
  EXPECT_TRUE(player.succeeded());
  ASSERT_EQ(player.results().size(), 1U);
  EXPECT_EQ(player.results()[0].at_us, 40'000'000);
}

TEST(ScriptPlayer, WaitUntilPickupSucceededAbortsWhenCancelled) {
  ScriptPlayer player(parse_ok("wait until pickup succeeded within 60s\nstop\n"));
  RobotStatus status;
  status.pickup = PickupOutcome::cancelled;
  const auto tick = player.tick(0, status);
  EXPECT_EQ(player.state(), PlayerState::aborted);
  EXPECT_EQ(player.results()[0].reason, "pickup cancelled");
  ASSERT_EQ(tick.actions.size(), 1U);  // the abort's stop, not the script's
}

TEST(ScriptPlayer, WaitUntilTimeoutAbortsAndStops) {
  ScriptPlayer player(parse_ok("wait until state active within 1s\ndrive 0.3 0 for 5s\n"));
  RobotStatus status;
  status.liveness = "idle";
  player.tick(0, status);
  const auto tick = player.tick(1'000'000, status);  // 1 s: the wait times out
  EXPECT_EQ(player.state(), PlayerState::aborted);
  ASSERT_EQ(tick.actions.size(), 1U);
  EXPECT_EQ(tick.actions[0].kind, CommandKind::stop);
  EXPECT_FALSE(tick.drive.has_value());  // the drive after it never runs
  EXPECT_EQ(player.failed(), 1);
  EXPECT_FALSE(player.succeeded());
  // An aborted player outputs nothing more.
  EXPECT_FALSE(player.tick(2'000'000, status).drive.has_value());
}

TEST(ScriptPlayer, WaitUntilStateMatchesLivenessOrMode) {
  ScriptPlayer player(parse_ok("wait until state pickup within 5s\n"));
  RobotStatus status;
  status.liveness = "active";
  player.tick(0, status);
  EXPECT_EQ(player.state(), PlayerState::running);
  status.mode = "pickup";
  player.tick(kTick, status);
  EXPECT_TRUE(player.succeeded());
  EXPECT_TRUE(player.results().empty());  // a successful wait is not an expectation
}

TEST(ScriptPlayer, ExpectForFailsAtTheFirstViolation) {
  // "expect not fell for 3s": the robot falls at 1.2 s, so the expectation fails then.
  ScriptPlayer player(parse_ok("expect not fell for 3s\nexpect fell\n"));
  RobotStatus status;
  player.tick(0, status);
  player.tick(1'000'000, status);
  status.fell = true;
  player.tick(1'200'000, status);
  ASSERT_EQ(player.results().size(), 2U);  // both decided in the same tick
  EXPECT_FALSE(player.results()[0].passed);
  EXPECT_NE(player.results()[0].reason.find("1200 ms"), std::string::npos);
  EXPECT_TRUE(player.results()[1].passed);
  EXPECT_EQ(player.passed(), 1);
  EXPECT_EQ(player.failed(), 1);
}

TEST(ScriptPlayer, ExpectForPassesAfterItsDuration) {
  ScriptPlayer player(parse_ok("expect estopped for 100ms\n"));
  RobotStatus status;
  status.estopped = true;
  for (std::int64_t t = 0; t < 100'000; t += kTick) player.tick(t, status);
  EXPECT_EQ(player.state(), PlayerState::running);
  player.tick(100'000, status);
  EXPECT_TRUE(player.succeeded());
}

TEST(ScriptPlayer, DriveUntilDrivesUntilTheCondition) {
  ScriptPlayer player(parse_ok("drive 0.2 0 until speed above 0.1 within 2s\n"));
  RobotStatus status;
  status.telemetry_seen = true;
  EXPECT_TRUE(player.tick(0, status).drive.has_value());
  status.linear_mps = 0.15;  // |0.15| > 0.1
  EXPECT_FALSE(player.tick(kTick, status).drive.has_value());
  EXPECT_TRUE(player.succeeded());
}

TEST(ScriptPlayer, InstantStepsAreBoundedPerTick) {
  // 100 stops, at most 64 per tick: 64 in the first tick, 36 in the second.
  std::string text;
  for (int i = 0; i < 100; ++i) text += "stop\n";
  ScriptPlayer player(parse_ok(text.c_str()));
  RobotStatus status;
  EXPECT_EQ(player.tick(0, status).actions.size(), 64U);
  EXPECT_EQ(player.tick(kTick, status).actions.size(), 36U);
  EXPECT_EQ(player.state(), PlayerState::finished);
}

TEST(ScriptPlayer, EmptyScriptFinishesAtOnceAndBadConfigThrows) {
  ScriptPlayer empty(Script{});
  EXPECT_TRUE(empty.succeeded());
  PlayerConfig config;
  config.rate = 0;
  EXPECT_THROW(ScriptPlayer(Script{}, config), std::invalid_argument);
  config.rate = -1;
  EXPECT_THROW(ScriptPlayer(Script{}, config), std::invalid_argument);
  config = PlayerConfig{};
  config.max_steps_per_tick = 0;
  EXPECT_THROW(ScriptPlayer(Script{}, config), std::invalid_argument);
}

TEST(Conditions, EvaluateAgainstStatus) {
  RobotStatus status;
  Condition c;
  c.kind = ConditionKind::stopped;
  EXPECT_FALSE(evaluate(c, status));  // no telemetry yet: not known to be stopped
  status.telemetry_seen = true;
  EXPECT_TRUE(evaluate(c, status));
  status.linear_mps = -0.06;  // |-0.06| >= 0.05
  EXPECT_FALSE(evaluate(c, status));
  c.negated = true;
  EXPECT_TRUE(evaluate(c, status));

  c = Condition{};
  c.kind = ConditionKind::pickup_done;
  status.pickup = PickupOutcome::cancelled;
  EXPECT_TRUE(evaluate(c, status));
  status.pickup = PickupOutcome::running;
  EXPECT_FALSE(evaluate(c, status));

  c.kind = ConditionKind::height_below;
  c.value = 0.5;
  status.height_m = 0.45;
  EXPECT_TRUE(evaluate(c, status));
}

}  // namespace
}  // namespace fogbot::console
