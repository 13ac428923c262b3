// SerialLinkHealth: when the serial balancer link counts as up, why not, when a closed device is tried
// again, and the once-per-episode warning about bytes that never make a frame. Injected time.
#include "edge_agent/serial_link_health.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace fogbot::edge {
namespace {

constexpr std::int64_t kMs = 1000;

TEST(SerialLinkHealth, RefusesNonPositivePeriods) {
  EXPECT_THROW(SerialLinkHealth(SerialLinkConfig{0, 200 * kMs, 1000 * kMs}), std::invalid_argument);
  EXPECT_THROW(SerialLinkHealth(SerialLinkConfig{200 * kMs, -1, 1000 * kMs}), std::invalid_argument);
  EXPECT_THROW(SerialLinkHealth(SerialLinkConfig{200 * kMs, 200 * kMs, 0}), std::invalid_argument);
}

TEST(SerialLinkHealth, UpOnlyWhileStatesComeAndTheControllerFollows) {
  SerialLinkHealth h{SerialLinkConfig{}};
  EXPECT_EQ(h.why_down(0), SerialLinkDown::never_heard);
  h.on_state(false, 10 * kMs);  // the controller has no command yet
  EXPECT_EQ(h.why_down(10 * kMs), SerialLinkDown::controller_not_hearing);
  h.on_state(true, 15 * kMs);
  EXPECT_TRUE(h.connected(15 * kMs));
  // Silence: still up 199 ms after the last state, down at 200 ms (silence_us).
  EXPECT_TRUE(h.connected(214 * kMs));
  EXPECT_EQ(h.why_down(215 * kMs), SerialLinkDown::silent);
  h.on_state(true, 300 * kMs);
  EXPECT_TRUE(h.connected(300 * kMs));
  // A controller whose command lifetime ran out does not hear us, whatever we hear from it.
  h.on_state(false, 305 * kMs);
  EXPECT_EQ(h.why_down(305 * kMs), SerialLinkDown::controller_not_hearing);
}

TEST(SerialLinkHealth, AClosedDeviceIsTriedEveryReopenPeriodAndStartsUnheard) {
  SerialLinkHealth h{SerialLinkConfig{}};
  h.on_state(true, 0);
  h.on_closed(1000 * kMs);
  EXPECT_EQ(h.why_down(1000 * kMs), SerialLinkDown::device_closed);
  EXPECT_FALSE(h.device_open());
  // First try 200 ms after the close, then every 200 ms: at 1200, 1400, 1600 and not in between.
  EXPECT_FALSE(h.reopen_due(1100 * kMs));
  EXPECT_TRUE(h.reopen_due(1200 * kMs));
  EXPECT_FALSE(h.reopen_due(1300 * kMs));
  EXPECT_TRUE(h.reopen_due(1400 * kMs));
  EXPECT_TRUE(h.reopen_due(1600 * kMs));
  EXPECT_EQ(h.counters().reopen_attempts, 3u);
  h.on_closed(1650 * kMs);  // a second close while closed is the same episode
  EXPECT_EQ(h.counters().closes, 1u);
  h.on_opened(1700 * kMs);
  EXPECT_FALSE(h.reopen_due(2000 * kMs));  // open: nothing to retry
  // What was heard before the close does not count for the reopened device.
  EXPECT_EQ(h.why_down(1700 * kMs), SerialLinkDown::never_heard);
  h.on_state(true, 1710 * kMs);
  EXPECT_TRUE(h.connected(1710 * kMs));
  EXPECT_EQ(h.counters().reopens, 1u);
}

TEST(SerialLinkHealth, WarnsOncePerEpisodeOfBytesWithoutFrames) {
  SerialLinkHealth h{SerialLinkConfig{}};
  h.on_bytes(0);
  h.on_bytes(500 * kMs);  // the episode began at 0
  EXPECT_FALSE(h.garbage_warning_due(999 * kMs));
  EXPECT_TRUE(h.garbage_warning_due(1000 * kMs));
  EXPECT_FALSE(h.garbage_warning_due(5000 * kMs));  // once
  h.on_frame(5000 * kMs);                           // a good frame ends the episode
  h.on_bytes(6000 * kMs);
  EXPECT_FALSE(h.garbage_warning_due(6999 * kMs));
  EXPECT_TRUE(h.garbage_warning_due(7000 * kMs));
  EXPECT_EQ(h.counters().garbage_warnings, 2u);
  // Bytes that end in frames never warn.
  SerialLinkHealth quiet{SerialLinkConfig{}};
  for (std::int64_t t = 0; t < 5000 * kMs; t += 5 * kMs) {
    quiet.on_bytes(t);
    quiet.on_state(true, t);
    EXPECT_FALSE(quiet.garbage_warning_due(t));
  }
}

TEST(SerialLinkHealth, NamesEveryReason) {
  EXPECT_STREQ(to_string(SerialLinkDown::none), "none");
  EXPECT_STREQ(to_string(SerialLinkDown::device_closed), "device_closed");
  EXPECT_STREQ(to_string(SerialLinkDown::never_heard), "never_heard");
  EXPECT_STREQ(to_string(SerialLinkDown::silent), "silent");
  EXPECT_STREQ(to_string(SerialLinkDown::controller_not_hearing), "controller_not_hearing");
}

}  // namespace
}  // namespace fogbot::edge
