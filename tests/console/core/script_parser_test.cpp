#include <gtest/gtest.h>

#include "console/core/script.hpp"

namespace fogbot::console {
namespace {

TEST(ScriptParser, ParsesEveryStatement) {
  const auto result = parse_script(
      "# a pickup run\n"
      "drive 0.3 0 for 2s\n"
      "drive 0.2 0.5 0.05 for 250ms   # with a height rate\n"
      "height -0.05 for 1.5s\n"
      "stop\n"
      "arm clap\n"
      "pickup start 7\n"
      "wait until pickup done within 60s\n"
      "expect pickup succeeded within 1min\n"
      "expect not fell for 3s\n"
      "expect state active\n"
      "drive 0.1 0 until speed above 0.05 within 5s\n"
      "estop\n"
      "release\n"
      "pickup cancel\n"
      "wait 100ms\n");
  ASSERT_TRUE(result.ok()) << result.errors.front().to_string();
  const auto& steps = result.script->steps;
  ASSERT_EQ(steps.size(), 15U);
  EXPECT_EQ(steps[0].kind, StepKind::drive_for);
  EXPECT_EQ(steps[0].line, 2);
  EXPECT_DOUBLE_EQ(steps[0].drive.linear_mps, 0.3);
  EXPECT_EQ(steps[0].duration_us, 2'000'000);
  EXPECT_DOUBLE_EQ(steps[1].drive.yaw_rate_radps, 0.5);
  EXPECT_DOUBLE_EQ(steps[1].drive.height_rate_mps, 0.05);
  EXPECT_EQ(steps[1].duration_us, 250'000);
  EXPECT_EQ(steps[1].text, "drive 0.2 0.5 0.05 for 250ms");  // comment stripped
  EXPECT_DOUBLE_EQ(steps[2].drive.height_rate_mps, -0.05);
  EXPECT_EQ(steps[2].duration_us, 1'500'000);
  EXPECT_EQ(steps[3].kind, StepKind::stop);
  EXPECT_EQ(steps[4].arm, ArmAction::clap);
  EXPECT_EQ(steps[5].tag_id, 7);
  EXPECT_EQ(steps[6].kind, StepKind::wait_until);
  EXPECT_EQ(steps[6].condition.kind, ConditionKind::pickup_done);
  EXPECT_EQ(steps[6].duration_us, 60'000'000);
  EXPECT_EQ(steps[7].kind, StepKind::expect_within);
  EXPECT_EQ(steps[7].duration_us, 60'000'000);  // 1 min
  EXPECT_EQ(steps[8].kind, StepKind::expect_for);
  EXPECT_TRUE(steps[8].condition.negated);
  EXPECT_EQ(steps[8].condition.text, "not fell");
  EXPECT_EQ(steps[9].kind, StepKind::expect_now);
  EXPECT_EQ(steps[9].condition.name, "active");
  EXPECT_EQ(steps[10].kind, StepKind::drive_until);
  EXPECT_DOUBLE_EQ(steps[10].condition.value, 0.05);
  EXPECT_EQ(steps[14].kind, StepKind::wait);
}

TEST(ScriptParser, DurationUnits) {
  // 250ms = 250000 us, 1.5s = 1500000 us, 2min = 120000000 us, 0s = 0.
  EXPECT_EQ(parse_duration_us("250ms"), 250'000);
  EXPECT_EQ(parse_duration_us("1.5s"), 1'500'000);
  EXPECT_EQ(parse_duration_us("2min"), 120'000'000);
  EXPECT_EQ(parse_duration_us("0s"), 0);
  EXPECT_FALSE(parse_duration_us("5"));
  EXPECT_FALSE(parse_duration_us("-1s"));
  EXPECT_FALSE(parse_duration_us("s"));
  EXPECT_FALSE(parse_duration_us("1.5h"));
  EXPECT_FALSE(parse_duration_us("nans"));
}

struct BadCase {
  const char* text;
  int line;
  int column;
  const char* reason_part;
};

TEST(ScriptParser, RejectsBadStatementsWithLineColumnAndReason) {
  const BadCase cases[] = {
      {"fly 1 for 2s", 1, 1, "unknown statement 'fly'"},
      {"drive 0.3 for 2s", 1, 11, "'for' is not a number"},
      {"drive 5 0 for 1s", 1, 7, "exceeds the limit"},          // 5 m/s > 1 m/s
      {"drive 0.3 0 for 2", 1, 17, "not a duration"},
      {"drive 0.3 0 for", 1, 16, "expected a duration"},          // end of the 15-byte line
      {"stop now", 1, 6, "unexpected 'now'"},
      {"arm juggle", 1, 5, "unknown arm action 'juggle'"},
      {"pickup maybe", 1, 8, "'start' or 'cancel'"},
      {"pickup start 9999", 1, 14, "tag id"},
      {"wait until pickup done", 1, 23, "expected 'within'"},
      {"wait until pickup finished within 2s", 1, 19, "done, succeeded, failed or running"},
      {"expect flying within 2s", 1, 8, "unknown condition 'flying'"},
      {"expect fell during 2s", 1, 13, "'within' or 'for'"},
      {"expect state Active", 1, 14, "lower-case"},
      {"  height 0.05 until fell within 1s", 1, 15, "expected 'for'"},
      {"wait 2h", 1, 6, "not a duration"},
      {"wait 2min\nwait 61min", 2, 6, "one hour"},
      {"\n\n  estop   x", 3, 11, "unexpected 'x'"},
  };
  for (const auto& c : cases) {
    const auto result = parse_script(c.text);
    ASSERT_FALSE(result.ok()) << c.text;
    ASSERT_EQ(result.errors.size(), 1U) << c.text;
    const auto& error = result.errors.front();
    EXPECT_EQ(error.line, c.line) << c.text;
    EXPECT_EQ(error.column, c.column) << c.text << ": " << error.to_string();
    EXPECT_NE(error.reason.find(c.reason_part), std::string::npos) << c.text << ": " << error.reason;
  }
}

TEST(ScriptParser, ReportsEveryBadLineAndNoScript) {
  // Lines 1 and 3 are bad, line 2 is fine: two errors, and no script at all.
  const auto result = parse_script("jump\nstop\narm\n");
  EXPECT_FALSE(result.ok());
  ASSERT_EQ(result.errors.size(), 2U);
  EXPECT_EQ(result.errors[0].line, 1);
  EXPECT_EQ(result.errors[1].line, 3);
  EXPECT_EQ(result.errors[1].column, 4);  // just past "arm"
  EXPECT_EQ(result.errors[0].to_string(), "line 1, column 1: unknown statement 'jump'");
}

TEST(ScriptParser, EnforcesLimits) {
  ScriptLimits limits;
  limits.max_steps = 2;
  const auto result = parse_script("stop\nstop\nstop\n", limits);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.errors.front().line, 3);

  limits = ScriptLimits{};
  limits.max_line_bytes = 8;
  const auto long_line = parse_script("stop\nwait 100ms\n", limits);  // 10 bytes > 8
  ASSERT_FALSE(long_line.ok());
  EXPECT_EQ(long_line.errors.front().line, 2);
  EXPECT_EQ(long_line.errors.front().column, 9);

  limits = ScriptLimits{};
  limits.max_linear_mps = 0;
  EXPECT_THROW(parse_script("stop", limits), std::invalid_argument);
}

TEST(ScriptParser, EmptyAndCommentOnlyScriptsAreValid) {
  const auto result = parse_script("# nothing\n\n   \n# still nothing");
  ASSERT_TRUE(result.ok());
  EXPECT_TRUE(result.script->steps.empty());
}

}  // namespace
}  // namespace fogbot::console
