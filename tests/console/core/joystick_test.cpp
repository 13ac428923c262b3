#include <gtest/gtest.h>

#include "console/core/joystick.hpp"

namespace fogbot::console {
namespace {

std::vector<std::uint8_t> bytes_of(const std::vector<JsEvent>& events) {
  std::vector<std::uint8_t> out;
  for (const auto& e : events) {
    const auto b = encode_js_event(e);
    out.insert(out.end(), b.begin(), b.end());
  }
  return out;
}

TEST(JsEventParser, DecodesKernelLayout) {
  // time 0x04030201 ms, value -2 (0xFFFE), type axis, number 3: bytes 01 02 03 04 FE FF 02 03.
  const std::uint8_t raw[8] = {0x01, 0x02, 0x03, 0x04, 0xFE, 0xFF, 0x02, 0x03};
  JsEventParser parser;
  std::vector<JsEvent> events;
  EXPECT_EQ(parser.feed(raw, events), 1U);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].time_ms, 0x04030201U);
  EXPECT_EQ(events[0].value, -2);
  EXPECT_EQ(events[0].type, kJsEventAxis);
  EXPECT_EQ(events[0].number, 3);
  EXPECT_EQ(encode_js_event(events[0]), std::to_array(raw));
}

TEST(JsEventParser, ReassemblesSplitReadsAndSkipsUnknownTypes) {
  const std::vector<JsEvent> input = {
      {10, 1, kJsEventButton | kJsEventInit, 4},
      {20, 0, 0x40, 0},  // unknown type: dropped and counted
      {30, 32767, kJsEventAxis, 1},
  };
  const auto bytes = bytes_of(input);
  JsEventParser parser;
  std::vector<JsEvent> events;
  // Feed in chunks of 3 bytes: 24 bytes = 8 chunks; events complete at bytes 8 and 24.
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    parser.feed(std::span(bytes).subspan(i, std::min<std::size_t>(3, bytes.size() - i)), events);
  }
  ASSERT_EQ(events.size(), 2U);
  EXPECT_EQ(events[0], input[0]);
  EXPECT_EQ(events[1], input[2]);
  EXPECT_EQ(parser.unknown_type(), 1U);
  EXPECT_EQ(parser.pending_bytes(), 0U);
  const std::uint8_t partial[5] = {1, 2, 3, 4, 5};
  parser.feed(partial, events);
  EXPECT_EQ(parser.pending_bytes(), 5U);
}

TEST(ShapeAxis, DeadzoneAndExpo) {
  // deadzone 0.1, expo 0: 0.05 -> 0; 0.55 -> (0.55 - 0.1) / 0.9 = 0.5; full -> 1.
  EXPECT_DOUBLE_EQ(shape_axis(static_cast<std::int16_t>(0.05 * 32767), 0.1, 0.0), 0.0);
  EXPECT_NEAR(shape_axis(static_cast<std::int16_t>(0.55 * 32767), 0.1, 0.0), 0.5, 1e-4);
  EXPECT_DOUBLE_EQ(shape_axis(32767, 0.1, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(shape_axis(-32768, 0.1, 0.0), -1.0);  // clamped
  // expo 0.5, no deadzone: x = 0.5 -> 0.5 * 0.5 + 0.5 * 0.125 = 0.3125; ends stay at +-1.
  EXPECT_NEAR(shape_axis(16384, 0.0, 0.5), 0.3125, 1e-4);
  EXPECT_DOUBLE_EQ(shape_axis(32767, 0.0, 0.5), 1.0);
  EXPECT_NEAR(shape_axis(-16384, 0.0, 0.5), -0.3125, 1e-4);
}

TEST(JoystickMapper, DrivesOnlyWhileDeadmanHeld) {
  JoystickConfig config;
  config.expo = 0;
  config.deadzone = 0;
  JoystickMapper pad(config);
  pad.on_event({0, -32767, kJsEventAxis, 1});  // stick fully up (inverted: forward)
  EXPECT_FALSE(pad.drive());                   // no deadman
  pad.on_event({10, 1, kJsEventButton, 4});    // LB down
  auto drive = pad.drive();
  ASSERT_TRUE(drive);
  EXPECT_DOUBLE_EQ(drive->linear_mps, 0.45);  // full stick = 0.45 m/s
  EXPECT_DOUBLE_EQ(drive->yaw_rate_radps, 0.0);
  pad.on_event({20, 0, kJsEventButton, 4});  // LB up
  EXPECT_FALSE(pad.drive());
}

TEST(JoystickMapper, ButtonPressEdgesGiveCommands) {
  JoystickMapper pad;
  const auto estop = pad.on_event({0, 1, kJsEventButton, 1});
  ASSERT_TRUE(estop);
  EXPECT_EQ(estop->kind, CommandKind::estop);
  EXPECT_FALSE(pad.on_event({1, 1, kJsEventButton, 1}));  // still down: no new edge
  EXPECT_FALSE(pad.on_event({2, 0, kJsEventButton, 1}));  // release
  EXPECT_EQ(pad.on_event({3, 1, kJsEventButton, 0})->kind, CommandKind::pickup_start);
  EXPECT_EQ(pad.on_event({4, 1, kJsEventButton, 2})->kind, CommandKind::pickup_cancel);
  EXPECT_EQ(pad.on_event({5, 1, kJsEventButton, 3})->kind, CommandKind::stop);
  EXPECT_EQ(pad.on_event({6, 1, kJsEventButton, 7})->kind, CommandKind::estop_release);
  // The initial-state burst never triggers commands.
  JoystickMapper fresh;
  EXPECT_FALSE(fresh.on_event({0, 1, kJsEventButton | kJsEventInit, 1}));
}

TEST(JoystickMapper, OutOfRangeNumbersAreCountedNotStored) {
  JoystickMapper pad;
  EXPECT_FALSE(pad.on_event({0, 100, kJsEventAxis, 200}));
  EXPECT_FALSE(pad.on_event({0, 1, kJsEventButton, 40}));
  EXPECT_EQ(pad.out_of_range(), 2U);
}

TEST(JoystickMapper, ReplayedBytesDriveTheSamePath) {
  // A recorded session: init burst, deadman down, half stick right, deadman up.
  const auto bytes = bytes_of({{0, 0, kJsEventButton | kJsEventInit, 4},
                               {100, 1, kJsEventButton, 4},
                               {120, 16384, kJsEventAxis, 0},
                               {400, 0, kJsEventButton, 4}});
  JsEventParser parser;
  std::vector<JsEvent> events;
  parser.feed(bytes, events);
  ASSERT_EQ(events.size(), 4U);
  JoystickConfig config;
  config.deadzone = 0;
  config.expo = 0;
  JoystickMapper pad(config);
  for (std::size_t i = 0; i < 3; ++i) pad.on_event(events[i]);
  auto drive = pad.drive();
  ASSERT_TRUE(drive);
  // Stick right (+0.5) inverted: yaw -0.5 * 1.5 = -0.75 rad/s (right turn).
  EXPECT_NEAR(drive->yaw_rate_radps, -0.75, 1e-3);
  pad.on_event(events[3]);
  EXPECT_FALSE(pad.drive());
}

TEST(JoystickConfig, RejectsBadValues) {
  JoystickConfig config;
  config.deadzone = 1.0;
  EXPECT_THROW(JoystickMapper{config}, std::invalid_argument);
  config = JoystickConfig{};
  config.axis_yaw = 16;
  EXPECT_THROW(JoystickMapper{config}, std::invalid_argument);
  config = JoystickConfig{};
  config.button_deadman = -1;
  EXPECT_THROW(JoystickMapper{config}, std::invalid_argument);
  config = JoystickConfig{};
  config.expo = 1.5;
  EXPECT_THROW(JoystickMapper{config}, std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::console
