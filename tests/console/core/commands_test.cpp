#include <gtest/gtest.h>

#include "console/core/commands.hpp"

namespace fogbot::console {
namespace {

std::vector<CommandKind> kinds(const std::vector<Command>& commands) {
  std::vector<CommandKind> out;
  for (const auto& c : commands) out.push_back(c.kind);
  return out;
}

TEST(CommandSender, SendsHeldDriveEveryTickThenThreeStopsOnRelease) {
  CommandSender sender;
  sender.set_drive(DriveSetpoint{0.3, 0.0, 0.0});
  for (int i = 0; i < 3; ++i) {
    const auto out = sender.tick();
    ASSERT_EQ(out.size(), 1U);
    EXPECT_EQ(out[0].kind, CommandKind::drive);
    EXPECT_DOUBLE_EQ(out[0].drive.linear_mps, 0.3);
  }
  sender.set_drive(std::nullopt);
  // Release: stop copies 0, 1, 2 over three ticks, one per tick, same command id.
  std::uint64_t id = 0;
  for (std::uint8_t copy = 0; copy < 3; ++copy) {
    const auto out = sender.tick();
    ASSERT_EQ(out.size(), 1U) << int(copy);
    EXPECT_EQ(out[0].kind, CommandKind::stop);
    EXPECT_EQ(out[0].copy, copy);
    if (copy == 0) id = out[0].command_id;
    EXPECT_EQ(out[0].command_id, id);
  }
  EXPECT_TRUE(sender.tick().empty());  // idle: nothing on the wire
  EXPECT_EQ(sender.sent(), 6U);        // 3 drives + 3 stops
}

TEST(CommandSender, ExplicitStopDuringReleaseIsNotDoubled) {
  CommandSender sender;
  sender.set_drive(DriveSetpoint{0.3, 0, 0});
  sender.tick();
  sender.set_drive(std::nullopt);
  sender.push(CommandKind::stop);  // space, in the same tick as the release
  int stops = 0;
  for (int i = 0; i < 6; ++i) stops += static_cast<int>(sender.tick().size());
  EXPECT_EQ(stops, 3);  // one stop of three copies, not two
}

TEST(CommandSender, EstopLatchesSuppressesDriveAndReleaseSendsCopies) {
  CommandSender sender;
  sender.set_drive(DriveSetpoint{0.3, 0, 0});
  sender.push(CommandKind::estop);
  EXPECT_TRUE(sender.estop_latched());
  for (std::uint8_t i = 0; i < 5; ++i) {
    const auto out = sender.tick();
    ASSERT_EQ(out.size(), 1U);
    EXPECT_EQ(out[0].kind, CommandKind::estop);
    EXPECT_EQ(out[0].copy, i);  // counts up while latched
  }
  sender.set_drive(std::nullopt);
  sender.push(CommandKind::estop_release);
  EXPECT_FALSE(sender.estop_latched());
  EXPECT_EQ(kinds(sender.tick()), std::vector<CommandKind>{CommandKind::estop_release});
  EXPECT_EQ(kinds(sender.tick()), std::vector<CommandKind>{CommandKind::estop_release});
  EXPECT_EQ(kinds(sender.tick()), std::vector<CommandKind>{CommandKind::estop_release});
  EXPECT_TRUE(sender.tick().empty());
  // A release without a latch sends nothing.
  sender.push(CommandKind::estop_release);
  EXPECT_TRUE(sender.tick().empty());
}

TEST(CommandSender, DiscreteActionsKeepTheirIdAcrossCopies) {
  CommandSender sender;
  sender.push(CommandKind::arm, ArmAction::disco);
  sender.push(CommandKind::pickup_start, ArmAction::grasp, 5);
  const auto first = sender.tick();
  ASSERT_EQ(first.size(), 2U);
  EXPECT_EQ(first[0].arm, ArmAction::disco);
  EXPECT_EQ(first[1].tag_id, 5);
  EXPECT_NE(first[0].command_id, first[1].command_id);
  const auto second = sender.tick();
  ASSERT_EQ(second.size(), 2U);
  EXPECT_EQ(second[0].command_id, first[0].command_id);
  EXPECT_EQ(second[0].copy, 1);
}

TEST(CommandSender, QueueIsBoundedAndOverflowCounted) {
  SenderConfig config;
  config.max_pending = 2;
  CommandSender sender(config);
  sender.push(CommandKind::arm);
  sender.push(CommandKind::arm);
  sender.push(CommandKind::arm);  // third one dropped
  EXPECT_EQ(sender.dropped(), 1U);
  EXPECT_EQ(sender.tick().size(), 2U);
}

TEST(CommandSender, RejectsBadConfig) {
  SenderConfig config;
  config.stop_copies = 0;
  EXPECT_THROW(CommandSender{config}, std::invalid_argument);
  config = SenderConfig{};
  config.tick_us = 0;
  EXPECT_THROW(CommandSender{config}, std::invalid_argument);
  config = SenderConfig{};
  config.max_pending = 0;
  EXPECT_THROW(CommandSender{config}, std::invalid_argument);
  config = SenderConfig{};
  config.discrete_copies = 0;
  EXPECT_THROW(CommandSender{config}, std::invalid_argument);
}

TEST(ArmAction, NamesRoundTrip) {
  for (auto a : {ArmAction::grasp, ArmAction::release, ArmAction::clap, ArmAction::disco}) {
    EXPECT_EQ(arm_action_from_string(to_string(a)), a);
  }
  EXPECT_FALSE(arm_action_from_string("wave"));
}

}  // namespace
}  // namespace fogbot::console
