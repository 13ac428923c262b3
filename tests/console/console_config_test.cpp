#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "console/console_config.hpp"

namespace fogbot::console {
namespace {

ConsoleConfig good() {
  ConsoleConfig config;
  config.key = protocol::KeyFile{2001, protocol::PeerRole::operator_console, {}};
  config.robot_id = 1001;
  return config;
}

// validate() refuses the configuration with a message naming `named`.
void refused(const ConsoleConfig& config, const std::string& named) {
  try {
    config.validate();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    return;
  }
  ADD_FAILURE() << "accepted a configuration with a bad " << named;
}

TEST(ConsoleConfig, TheDefaultsWithAKeyAndARobotAreValid) {
  EXPECT_NO_THROW(good().validate());
  // The session's periods: hello 1 s, ping 200 ms, silence 1 s.
  EXPECT_EQ(good().session.hello_period_us, 1'000'000);
  EXPECT_EQ(good().session.ping_period_us, 200'000);
  EXPECT_EQ(good().session.silence_us, 1'000'000);
  EXPECT_EQ(good().sender.tick_us, 20'000);  // 50 Hz
}

TEST(ConsoleConfig, RejectsEachBadFieldNamingIt) {
  ConsoleConfig c = good();
  c.key.role = protocol::PeerRole::robot;
  refused(c, "operator key");
  c = good();
  c.robot_id = 0;
  refused(c, "--robot");
  c = good();
  c.duration_s = std::nan("");
  refused(c, "--duration-s");
  c = good();
  c.record_max_mb = 0;
  refused(c, "--record-max-mb");
  c = good();
  c.headless = true;
  refused(c, "--headless");
  c = good();
  c.session.silence_us = 300'000;  // under two 200 ms ping periods
  refused(c, "silence");
  c = good();
  c.script_run.start_timeout_us = 0;
  refused(c, "start_timeout_us");
}

TEST(ConsoleConfig, AnObserverDrivesNothingAndMayRunHeadlessUntilASignal) {
  ConsoleConfig c = good();
  c.observe = true;
  c.headless = true;  // no script and no duration: an observer runs until a signal
  EXPECT_NO_THROW(c.validate());
  c.script = Script{};
  refused(c, "--script");
  c = good();
  c.observe = true;
  c.joystick_path = "/dev/input/js0";
  refused(c, "--joystick");
  c = good();
  c.observe = true;
  c.foxglove = FoxgloveOptions{};
  EXPECT_NO_THROW(c.validate());  // an observer serves the live view
  c.foxglove->teleop = true;
  refused(c, "--foxglove-teleop");
  c = good();
  c.foxglove = FoxgloveOptions{};
  c.foxglove->teleop = true;
  c.foxglove->remote.hold_us = 0;
  refused(c, "hold_us");
}

}  // namespace
}  // namespace fogbot::console
