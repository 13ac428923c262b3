#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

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

TEST(CommandSender, PickupStartIsRepeatedUntilAcknowledged) {
  // 3 quick copies (ticks 0, 1, 2), then one every 10 ticks (12, 22, ...) 10 times, all with one
  // command_id; acknowledge() ends it. Without an acknowledgement it stops after the 10th resend.
  auto start_ticks = [](CommandSender& sender, int ticks, int ack_at) {
    std::vector<int> at;
    std::uint64_t id = 0;
    for (int k = 0; k < ticks; ++k) {
      if (k == ack_at) sender.acknowledge(CommandKind::pickup_start);
      for (const Command& c : sender.tick()) {
        if (c.kind != CommandKind::pickup_start) continue;
        if (id == 0) id = c.command_id;
        EXPECT_EQ(c.command_id, id);
        EXPECT_EQ(c.copy, at.size());
        at.push_back(k);
      }
    }
    return at;
  };
  CommandSender never_acked;
  never_acked.push(CommandKind::pickup_start);
  const std::vector<int> all = start_ticks(never_acked, 200, -1);
  EXPECT_EQ(all, (std::vector<int>{0, 1, 2, 12, 22, 32, 42, 52, 62, 72, 82, 92, 102}));

  CommandSender acked;
  acked.push(CommandKind::pickup_start);
  EXPECT_EQ(start_ticks(acked, 200, 15), (std::vector<int>{0, 1, 2, 12}));
  // Acknowledged at once: the 3 quick copies still go out (the robot's hop may lose some).
  CommandSender early;
  early.push(CommandKind::pickup_start);
  EXPECT_EQ(start_ticks(early, 200, 1), (std::vector<int>{0, 1, 2}));

  // Other actions are not repeated beyond their copies.
  CommandSender arm;
  arm.push(CommandKind::arm);
  int copies = 0;
  for (int k = 0; k < 100; ++k) copies += static_cast<int>(arm.tick().size());
  EXPECT_EQ(copies, 3);
}

TEST(CommandSender, LatestPickupIntentWins) {
  // A cancel ends the repeats of a start still pending, and a new start those of a cancel.
  CommandSender sender;
  sender.push(CommandKind::pickup_start);
  for (int k = 0; k < 5; ++k) sender.tick();
  sender.push(CommandKind::pickup_cancel);
  int starts = 0;
  int cancels = 0;
  for (int k = 0; k < 100; ++k) {
    for (const Command& c : sender.tick()) {
      starts += c.kind == CommandKind::pickup_start ? 1 : 0;
      cancels += c.kind == CommandKind::pickup_cancel ? 1 : 0;
    }
  }
  EXPECT_EQ(starts, 0);
  EXPECT_EQ(cancels, 3);
}

TEST(CommandSender, ANewerStartEndsTheRepeatsOfTheOneBeforeAndPushSaysEachId) {
  // A start repeated after a newer one would make the server restart the pickup under the older id,
  // and the console would wait for the newer one's status for ever.
  CommandSender sender;
  const std::optional<std::uint64_t> first = sender.push(CommandKind::pickup_start);
  for (int k = 0; k < 5; ++k) sender.tick();
  const std::optional<std::uint64_t> second = sender.push(CommandKind::pickup_start);
  ASSERT_TRUE(first && second);
  EXPECT_NE(*first, *second);
  int old_copies = 0;
  int new_copies = 0;
  for (int k = 0; k < 300; ++k) {
    for (const Command& c : sender.tick()) {
      old_copies += c.command_id == *first ? 1 : 0;
      new_copies += c.command_id == *second && c.kind == CommandKind::pickup_start ? 1 : 0;
    }
  }
  EXPECT_EQ(old_copies, 0);
  EXPECT_EQ(new_copies, 3 + 10);  // quick copies, then the resends (never acknowledged here)
  EXPECT_FALSE(sender.push(CommandKind::drive));
  EXPECT_FALSE(sender.push(CommandKind::estop));  // the latch resends itself, nothing queued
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

// --send-hz: the tick is the send rate; copies stay 20 ms apart and a pickup start's resends 200 ms
// apart, in whole ticks: 50 Hz -> 20 ms tick, 1 and 10 ticks (the defaults); 100 Hz -> 10 ms, 2 and
// 20; 200 Hz -> 5 ms, 4 and 40; 30 Hz -> 33.333 ms, round(0.6) = 1 and round(6) = 6.
TEST(SenderConfigAt, TimingsStayInMilliseconds) {
  const SenderConfig at50 = sender_config_at(50.0);
  EXPECT_EQ(at50.tick_us, SenderConfig{}.tick_us);
  EXPECT_EQ(at50.copy_spacing_ticks, SenderConfig{}.copy_spacing_ticks);
  EXPECT_EQ(at50.start_resend_ticks, SenderConfig{}.start_resend_ticks);
  EXPECT_EQ(sender_config_at(100.0).tick_us, 10'000);
  EXPECT_EQ(sender_config_at(100.0).copy_spacing_ticks, 2);
  EXPECT_EQ(sender_config_at(100.0).start_resend_ticks, 20);
  EXPECT_EQ(sender_config_at(200.0).tick_us, 5'000);
  EXPECT_EQ(sender_config_at(200.0).copy_spacing_ticks, 4);
  EXPECT_EQ(sender_config_at(200.0).start_resend_ticks, 40);
  EXPECT_EQ(sender_config_at(30.0).tick_us, 33'333);
  EXPECT_EQ(sender_config_at(30.0).copy_spacing_ticks, 1);
  EXPECT_EQ(sender_config_at(30.0).start_resend_ticks, 6);
  for (const double bad : {9.9, 201.0, -50.0, std::nan("")}) {
    try {
      (void)sender_config_at(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("--send-hz"), std::string::npos);
    }
  }
}

// At 200 Hz a drive goes out every 5 ms tick, and the stop's 3 copies on release still span 40 ms:
// ticks 0, 4 and 8 after the release (a burst of loss that takes 4 consecutive packets at 200 Hz
// cannot take them all).
TEST(CommandSender, StopCopiesTwentyMillisecondsApartAt200Hz) {
  CommandSender sender(sender_config_at(200.0));
  sender.set_drive(DriveSetpoint{0.3, 0.0, 0.0});
  for (int i = 0; i < 4; ++i) ASSERT_EQ(kinds(sender.tick()), std::vector<CommandKind>{CommandKind::drive});
  sender.set_drive(std::nullopt);
  std::vector<int> stop_ticks;
  for (int t = 0; t < 20; ++t) {
    for (const Command& c : sender.tick()) {
      EXPECT_EQ(c.kind, CommandKind::stop);
      EXPECT_EQ(c.copy, stop_ticks.size());
      stop_ticks.push_back(t);
    }
  }
  EXPECT_EQ(stop_ticks, (std::vector<int>{0, 4, 8}));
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
  config = SenderConfig{};
  config.start_resend_ticks = 0;
  EXPECT_THROW(CommandSender{config}, std::invalid_argument);
  config = SenderConfig{};
  config.copy_spacing_ticks = 0;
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
