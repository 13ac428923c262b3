#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "console/core/script_run.hpp"
#include "tests/console/core/script_fixtures.hpp"

namespace fogbot::console {
namespace {

RobotStatus reported() {
  RobotStatus status;
  status.telemetry_seen = true;
  return status;
}

ScriptRunConfig with_timeout(std::int64_t start_timeout_us) {
  ScriptRunConfig config;
  config.start_timeout_us = start_timeout_us;
  return config;
}

TEST(ScriptRun, WaitsForTheSessionAndTheFirstTelemetry) {
  ScriptRun run(parse_ok("stop\n"), with_timeout(1'000'000), 0);
  // Session up but no telemetry yet, then telemetry but no session: neither starts it.
  EXPECT_FALSE(run.tick(20'000, true, RobotStatus{}).played);
  EXPECT_FALSE(run.tick(40'000, false, reported()).played);
  EXPECT_FALSE(run.started());
  const ScriptRunTick first = run.tick(60'000, true, reported());
  EXPECT_TRUE(run.started());
  ASSERT_TRUE(first.played);
  ASSERT_EQ(first.played->actions.size(), 1U);
  EXPECT_EQ(first.played->actions[0].kind, CommandKind::stop);
  // "script started", the step's line, and the player's closing line, in that order.
  ASSERT_GE(first.events.size(), 2U);
  EXPECT_EQ(first.events[0], "script started");
  EXPECT_EQ(first.events[1], "line 1: stop");
  EXPECT_TRUE(first.over);  // one instant step: finished at once
  EXPECT_EQ(run.exit_status(), 0);
  EXPECT_STREQ(run.state_name(), "finished");
  EXPECT_EQ(run.failed(), 0);
}

TEST(ScriptRun, AScriptWithNoStepsEndsOnceStarted) {
  // Comments only: the run still waits for the session like any script, then is over at once.
  ScriptRun run(parse_ok("# nothing to do\n"), with_timeout(1'000'000), 0);
  EXPECT_FALSE(run.tick(20'000, false, RobotStatus{}).over);
  const ScriptRunTick first = run.tick(40'000, true, reported());
  EXPECT_TRUE(first.over);
  EXPECT_FALSE(first.played);
  EXPECT_EQ(first.events, (std::vector<std::string>{"script started", "script finished: 0 passed, 0 failed"}));
  EXPECT_FALSE(run.tick(60'000, true, reported()).over);  // over is said once
  EXPECT_EQ(run.exit_status(), 0);
  EXPECT_STREQ(run.state_name(), "finished");
}

TEST(ScriptRun, FailsToStartAfterTheTimeout) {
  // Started at 1 s with a 0.5 s timeout: still waiting at 1.5 s, not started after it.
  ScriptRun run(parse_ok("stop\n"), with_timeout(500'000), 1'000'000);
  EXPECT_FALSE(run.tick(1'500'000, false, RobotStatus{}).over);
  const ScriptRunTick late = run.tick(1'500'001, false, RobotStatus{});
  EXPECT_TRUE(late.over);
  EXPECT_FALSE(late.played);
  ASSERT_EQ(late.events.size(), 1U);
  EXPECT_EQ(late.events[0], "script not started: no session with telemetry within the start timeout");
  EXPECT_TRUE(run.failed_to_start());
  // A session arriving later starts nothing.
  EXPECT_FALSE(run.tick(2'000'000, true, reported()).played);
  EXPECT_STREQ(run.state_name(), "not_started");
  EXPECT_EQ(run.failed(), 1);  // the start counts as one failure
  EXPECT_EQ(run.exit_status(), 1);
}

TEST(ScriptRun, ARunCutShortCountsOneFailureMore) {
  // "wait 10s" is still running at 1 s when the console stops: interrupted, 0 + 1 failed.
  ScriptRun run(parse_ok("wait 10s\n"), ScriptRunConfig{}, 0);
  run.tick(0, true, reported());
  EXPECT_FALSE(run.tick(1'000'000, true, reported()).over);
  EXPECT_STREQ(run.state_name(), "interrupted");
  EXPECT_EQ(run.failed(), 1);
  EXPECT_EQ(run.exit_status(), 1);
  EXPECT_EQ(run.progress_line(), "script line 1  0 passed 0 failed");
}

TEST(ScriptRun, AnAbortedScriptEndsTheRunAndFails) {
  // "wait until fell within 100ms" times out at 100 ms after its start and aborts the script.
  ScriptRun run(parse_ok("wait until fell within 100ms\nstop\n"), ScriptRunConfig{}, 0);
  EXPECT_FALSE(run.tick(0, true, reported()).over);
  const ScriptRunTick end = run.tick(100'000, true, reported());
  EXPECT_TRUE(end.over);
  EXPECT_STREQ(run.state_name(), "aborted");
  EXPECT_EQ(run.exit_status(), 1);
  EXPECT_FALSE(run.tick(120'000, true, reported()).played);  // nothing after the end
}

TEST(ScriptRun, FailedExpectationsGiveExitStatusOne) {
  ScriptRun run(parse_ok("expect fell\n"), ScriptRunConfig{}, 0);
  EXPECT_TRUE(run.tick(0, true, reported()).over);
  EXPECT_STREQ(run.state_name(), "finished");
  EXPECT_EQ(run.passed(), 0);
  EXPECT_EQ(run.failed(), 1);
  EXPECT_EQ(run.exit_status(), 1);
}

TEST(ScriptRun, RejectsABadConfiguration) {
  EXPECT_THROW(ScriptRun(Script{}, with_timeout(0), 0), std::invalid_argument);
  ScriptRunConfig config;
  config.player.rate = 0;
  EXPECT_THROW(ScriptRun(Script{}, config, 0), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::console
