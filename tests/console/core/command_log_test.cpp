#include <gtest/gtest.h>

#include "console/core/command_log.hpp"
#include "console/core/script.hpp"

namespace fogbot::console {
namespace {

TEST(CommandLogWriter, WritesDriveSegmentsWaitsAndActions) {
  // t=0..1 s idle, drive 0.3 from 1 s to 3 s, turn from 3 s to 3.5 s, stop at 3.5 s, 500 ms idle,
  // clap at 4 s.
  CommandLogWriter log;
  log.on_drive(0, std::nullopt);
  log.on_drive(1'000'000, DriveSetpoint{0.3, 0, 0});
  log.on_drive(2'000'000, DriveSetpoint{0.3001, 0, 0});  // rounds to the same 0.30
  log.on_drive(3'000'000, DriveSetpoint{0.3, 0.5, 0});
  log.on_drive(3'500'000, std::nullopt);
  log.on_action(3'500'000, CommandKind::stop);
  log.on_action(4'000'000, CommandKind::arm, ArmAction::clap);
  log.on_action(4'000'000, CommandKind::pickup_start, ArmAction::grasp, 3);
  const auto text = log.finish(5'000'000);
  EXPECT_EQ(text,
            "# fogbot-console command log\n"
            "wait 1000ms\n"
            "drive 0.30 0.00 for 2000ms\n"
            "drive 0.30 0.50 for 500ms\n"
            "stop\n"
            "wait 500ms\n"
            "arm clap\n"
            "pickup start 3\n");
}

TEST(CommandLogWriter, LogPlaysBackWithTheSameTiming) {
  // A 2 s drive then a stop: the parsed log drives for 2000 ms (100 ticks at 50 Hz).
  CommandLogWriter log;
  log.on_drive(0, DriveSetpoint{0.2, -0.1, 0.05});
  log.on_drive(2'000'000, std::nullopt);
  log.on_action(2'000'000, CommandKind::estop);
  log.on_action(2'000'000, CommandKind::estop_release);
  const auto parsed = parse_script(log.finish(2'000'000));
  ASSERT_TRUE(parsed.ok()) << parsed.errors.front().to_string();
  ScriptPlayer player(*parsed.script);
  RobotStatus status;
  int driving = 0;
  std::vector<CommandKind> actions;
  for (std::int64_t t = 0; t <= 2'100'000; t += 20'000) {
    const auto tick = player.tick(t, status);
    if (tick.drive) {
      ++driving;
      EXPECT_DOUBLE_EQ(tick.drive->height_rate_mps, 0.05);
    }
    for (const auto& a : tick.actions) actions.push_back(a.kind);
  }
  EXPECT_EQ(driving, 100);
  EXPECT_EQ(actions, (std::vector<CommandKind>{CommandKind::estop, CommandKind::estop_release}));
  EXPECT_TRUE(player.succeeded());
}

TEST(CommandLogWriter, IsBounded) {
  CommandLogWriter log(3);
  for (int i = 0; i < 10; ++i) log.on_action(i * 10'000, CommandKind::stop);
  EXPECT_TRUE(log.truncated());
  EXPECT_EQ(log.lines().size(), 2U);
  EXPECT_NE(log.finish(0).find("# log truncated"), std::string::npos);
  EXPECT_THROW(CommandLogWriter{1}, std::invalid_argument);
}

TEST(FormatDuration, RoundsToMilliseconds) {
  EXPECT_EQ(format_duration(1'499), "1ms");
  EXPECT_EQ(format_duration(1'500), "2ms");
  EXPECT_EQ(format_duration(2'000'000), "2000ms");
}

}  // namespace
}  // namespace fogbot::console
