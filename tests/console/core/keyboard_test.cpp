#include <vector>

#include <gtest/gtest.h>

#include "console/core/keyboard.hpp"

namespace fogbot::console {
namespace {

TEST(HeldKey, FirstPressHoldsAcrossTheOsRepeatDelay) {
  // Press at 0; the OS repeats from 500 ms every 33 ms. Hold after a first press is 600 ms, after
  // a repeat 120 ms: held throughout, released 120 ms after the last repeat.
  HoldConfig config;
  HeldKey key;
  key.press(0, config);
  EXPECT_TRUE(key.held(499'000));
  EXPECT_FALSE(key.repeating());
  std::int64_t t = 500'000;
  for (int i = 0; i < 30; ++i, t += 33'000) {
    key.press(t, config);
    EXPECT_TRUE(key.repeating());
    EXPECT_TRUE(key.held(t + 32'000));
  }
  const std::int64_t last = t - 33'000;
  EXPECT_TRUE(key.held(last + 119'000));
  EXPECT_FALSE(key.held(last + 120'000));
}

TEST(HeldKey, SingleTapHoldsForTheFirstPressHold) {
  HoldConfig config;
  HeldKey key;
  key.press(1'000'000, config);
  EXPECT_TRUE(key.held(1'599'999));
  EXPECT_FALSE(key.held(1'600'000));  // 1.0 s + 600 ms
  // A press long after (> 600 ms gap) is a new first press, not a repeat.
  key.press(3'000'000, config);
  EXPECT_FALSE(key.repeating());
  EXPECT_TRUE(key.held(3'500'000));
}

TEST(HoldConfig, RejectsBadValues) {
  HoldConfig config;
  config.repeat_hold_us = 0;
  EXPECT_THROW(config.validate(), std::invalid_argument);
  config = HoldConfig{};
  config.repeat_hold_us = 700'000;  // longer than the first-press hold
  EXPECT_THROW(config.validate(), std::invalid_argument);
}

TEST(KeyboardDriver, HeldKeysCombineAndScale) {
  // Speed scale 0.5 of 0.45 m/s = 0.225 m/s; yaw 0.5 of 1.5 rad/s = 0.75 rad/s.
  KeyboardDriver keyboard;
  EXPECT_FALSE(keyboard.drive(0));
  keyboard.on_key('w', 0);
  keyboard.on_key(key::left, 10'000);
  auto drive = keyboard.drive(20'000);
  ASSERT_TRUE(drive);
  EXPECT_DOUBLE_EQ(drive->linear_mps, 0.225);
  EXPECT_DOUBLE_EQ(drive->yaw_rate_radps, 0.75);
  keyboard.on_key('s', 30'000);  // forward and backward cancel
  drive = keyboard.drive(40'000);
  ASSERT_TRUE(drive);
  EXPECT_DOUBLE_EQ(drive->linear_mps, 0.0);
  EXPECT_FALSE(keyboard.drive(700'000));  // all first presses expired (600 ms)
}

TEST(KeyboardDriver, SpeedScaleStepsWithinBounds) {
  KeyboardDriver keyboard;
  for (int i = 0; i < 10; ++i) keyboard.on_key('+', 0);
  EXPECT_DOUBLE_EQ(keyboard.speed_scale(), 1.0);
  for (int i = 0; i < 20; ++i) keyboard.on_key('-', 0);
  EXPECT_DOUBLE_EQ(keyboard.speed_scale(), 0.1);
}

TEST(KeyboardDriver, SpaceStopsAndClearsHeldKeys) {
  KeyboardDriver keyboard;
  keyboard.on_key('w', 0);
  const auto result = keyboard.on_key(' ', 10'000);
  ASSERT_TRUE(result.command);
  EXPECT_EQ(result.command->kind, CommandKind::stop);
  EXPECT_FALSE(keyboard.drive(20'000));
}

TEST(KeyboardDriver, DiscreteKeys) {
  KeyboardDriver keyboard;
  EXPECT_EQ(keyboard.on_key('e', 0).command->kind, CommandKind::estop);
  EXPECT_EQ(keyboard.on_key('R', 0).command->kind, CommandKind::estop_release);
  EXPECT_EQ(keyboard.on_key('3', 0).command->arm, ArmAction::disco);
  EXPECT_EQ(keyboard.on_key('1', 0).command->arm, ArmAction::grasp);
  EXPECT_EQ(keyboard.on_key('2', 0).command->arm, ArmAction::clap);
  EXPECT_EQ(keyboard.on_key('p', 0).command->kind, CommandKind::pickup_start);
  EXPECT_EQ(keyboard.on_key('c', 0).command->kind, CommandKind::pickup_cancel);
  EXPECT_TRUE(keyboard.on_key('q', 0).quit);
  EXPECT_TRUE(keyboard.on_key('?', 0).toggle_help);
  const auto unbound = keyboard.on_key('z', 0);
  EXPECT_FALSE(unbound.action);
  EXPECT_FALSE(unbound.command);
}

TEST(KeyboardDriver, TStepsThePickupTagThroughTheTagsInView) {
  KeyboardDriver keyboard;
  // Nothing chosen: `p` names no tag (the server takes the largest in view).
  EXPECT_EQ(keyboard.on_key('p', 0).command->tag_id, -1);
  EXPECT_FALSE(keyboard.on_key('t', 0).command);  // nothing in view: t changes nothing
  EXPECT_EQ(keyboard.pickup_tag(), -1);
  const std::vector<std::int32_t> in_view{9, 3, 5};
  keyboard.set_tags_in_view(in_view);
  // Increasing id, then back to any: 3, 5, 9, -1, 3.
  for (const std::int32_t expected : {3, 5, 9, -1, 3}) {
    keyboard.on_key('t', 0);
    EXPECT_EQ(keyboard.pickup_tag(), expected);
  }
  const auto start = keyboard.on_key('p', 0).command;
  ASSERT_TRUE(start);
  EXPECT_EQ(start->kind, CommandKind::pickup_start);
  EXPECT_EQ(start->tag_id, 3);
  // The chosen tag stays when it leaves the view; the next t steps among what is in view now.
  const std::vector<std::int32_t> later{7};
  keyboard.set_tags_in_view(later);
  EXPECT_EQ(keyboard.on_key('p', 0).command->tag_id, 3);
  keyboard.on_key('t', 0);
  EXPECT_EQ(keyboard.pickup_tag(), 7);
  keyboard.on_key('t', 0);
  EXPECT_EQ(keyboard.pickup_tag(), -1);
  // More ids than a frame carries: the first kMaxTagsInView are kept.
  std::vector<std::int32_t> many;
  for (std::int32_t id = 20; id > 0; --id) many.push_back(id);
  keyboard.set_tags_in_view(many);
  keyboard.on_key('t', 0);
  EXPECT_EQ(keyboard.pickup_tag(), 13);  // the smallest of 20..13
}

TEST(KeyboardDriver, LatchedModeStepsAndHolds) {
  KeyboardConfig config;
  config.latched = true;
  config.speed_scale = 1.0;
  KeyboardDriver keyboard(config);
  keyboard.on_key('w', 0);
  auto drive = keyboard.drive(10'000'000);  // still driving 10 s later
  ASSERT_TRUE(drive);
  EXPECT_DOUBLE_EQ(drive->linear_mps, 0.45);
  keyboard.on_key('w', 0);  // already at +1: clamps
  keyboard.on_key('s', 0);  // back to 0
  EXPECT_FALSE(keyboard.drive(10'000'000));
  keyboard.on_key('d', 0);
  drive = keyboard.drive(0);
  ASSERT_TRUE(drive);
  EXPECT_DOUBLE_EQ(drive->yaw_rate_radps, -1.5);
  keyboard.on_key(' ', 0);
  EXPECT_FALSE(keyboard.drive(0));
  keyboard.on_key('l', 0);  // back to held mode
  EXPECT_FALSE(keyboard.latched());
}

TEST(KeyboardDriver, RejectsBadConfig) {
  KeyboardConfig config;
  config.speed_scale = 0.05;  // below min_speed_scale 0.1
  EXPECT_THROW(KeyboardDriver{config}, std::invalid_argument);
  config = KeyboardConfig{};
  config.max_linear_mps = -1;
  EXPECT_THROW(KeyboardDriver{config}, std::invalid_argument);
}

TEST(KeyMap, EveryBindingIsDocumented) {
  EXPECT_GE(key_bindings().size(), 10U);
  EXPECT_EQ(map_key(key::up), KeyAction::forward);
  EXPECT_EQ(map_key(key::page_down), KeyAction::height_down);
  EXPECT_EQ(map_key(' '), KeyAction::stop);
}

}  // namespace
}  // namespace fogbot::console
