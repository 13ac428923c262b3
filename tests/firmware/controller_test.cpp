// The controller side: the command lifetime, the ramps, arm actions, refusals, and the frames it sends,
// with injected time (microseconds, 5 ms balance ticks).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "fogbot_link/controller.h"
#include "tests/firmware/link_test_support.hpp"

namespace fogbot::link_test {
namespace {

constexpr std::uint32_t kTickUs = 5000;

fogbot_controller_config defaults() {
  fogbot_controller_config c;
  fogbot_controller_default_config(&c);
  return c;
}

/// A controller and a host that sends it commands.
struct Rig {
  fogbot_controller c{};
  std::uint16_t seq = 0;
  explicit Rig(std::uint32_t start_us = 0, const fogbot_controller_config& config = defaults()) {
    EXPECT_EQ(fogbot_controller_init(&c, &config, start_us), nullptr);
  }
  void send(const fogbot_link_command& m, std::uint32_t now_us) {
    const Bytes wire = encode_command(seq++, m);
    fogbot_controller_receive(&c, wire.data(), wire.size(), now_us);
  }
  fogbot_setpoint step(std::uint32_t now_us) { return fogbot_controller_step(&c, now_us); }
  fogbot_link_state sent_state() {
    std::uint8_t out[FOGBOT_LINK_MAX_WIRE_BYTES];
    const fogbot_link_state robot = valid_state();
    const std::size_t n = fogbot_controller_build_state(&c, &robot, out, sizeof out);
    StreamDecoder d;
    const auto frames = d.feed(Bytes(out, out + n));
    EXPECT_EQ(frames.size(), 1u);
    fogbot_link_state s{};
    if (!frames.empty()) {
      EXPECT_TRUE(fogbot_link_unpack_state(frames[0].payload.data(), frames[0].payload.size(), &s));
    }
    return s;
  }
};

fogbot_link_command drive(float linear_mps, float yaw_radps = 0.0F) { return {linear_mps, yaw_radps, 0.3F, 0, 0}; }

TEST(LinkControllerConfig, DefaultsAreUsableAndEachBadFieldIsNamed) {
  const fogbot_controller_config usable = defaults();
  EXPECT_EQ(fogbot_controller_config_check(&usable), nullptr);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  struct Case {
    const char* field;
    void (*spoil)(fogbot_controller_config&, float);
  };
  const Case cases[] = {
      {"command_lifetime_us", [](fogbot_controller_config& c, float) { c.command_lifetime_us = 0; }},
      {"rest_decel_mps2", [](fogbot_controller_config& c, float v) { c.rest_decel_mps2 = v; }},
      {"rest_yaw_decel_radps2", [](fogbot_controller_config& c, float) { c.rest_yaw_decel_radps2 = -1; }},
      {"follow_accel_mps2", [](fogbot_controller_config& c, float) { c.follow_accel_mps2 = 0; }},
      {"follow_decel_mps2", [](fogbot_controller_config& c, float v) { c.follow_decel_mps2 = v; }},
      {"follow_yaw_accel_radps2", [](fogbot_controller_config& c, float) { c.follow_yaw_accel_radps2 = 0; }},
      {"follow_yaw_decel_radps2", [](fogbot_controller_config& c, float) { c.follow_yaw_decel_radps2 = 0; }},
      {"max_linear_mps", [](fogbot_controller_config& c, float v) { c.max_linear_mps = v; }},
      {"max_yaw_rate_radps", [](fogbot_controller_config& c, float) { c.max_yaw_rate_radps = 0; }},
      {"min_height_m", [](fogbot_controller_config& c, float v) { c.min_height_m = v; }},
      {"max_height_m", [](fogbot_controller_config& c, float) { c.max_height_m = c.min_height_m; }},
      {"start_height_m", [](fogbot_controller_config& c, float) { c.start_height_m = c.max_height_m + 0.01F; }},
      {"max_step_us", [](fogbot_controller_config& c, float) { c.max_step_us = 0; }},
      {"stats_period_us", [](fogbot_controller_config& c, float) { c.stats_period_us = 0x80000000u; }},
  };
  for (const Case& k : cases) {
    fogbot_controller_config c = defaults();
    k.spoil(c, nan);
    const char* bad = fogbot_controller_config_check(&c);
    ASSERT_NE(bad, nullptr) << k.field;
    EXPECT_EQ(std::string(bad), k.field);
    fogbot_controller controller;
    EXPECT_EQ(std::string(fogbot_controller_init(&controller, &c, 0)), k.field);
  }
}

TEST(LinkController, AtRestAndReportingNoCommandBeforeTheFirst) {
  Rig rig;
  for (std::uint32_t t = 0; t <= 1'000'000; t += kTickUs) {
    const fogbot_setpoint sp = rig.step(t);
    ASSERT_EQ(sp.linear_mps, 0.0F);
    ASSERT_EQ(sp.yaw_rate_radps, 0.0F);
    ASSERT_EQ(sp.height_m, defaults().start_height_m);
    ASSERT_EQ(sp.command_state, FOGBOT_LINK_COMMAND_NONE);
  }
  EXPECT_EQ(rig.sent_state().command_state, FOGBOT_LINK_COMMAND_NONE);
  EXPECT_EQ(rig.c.counters.lifetime_expiries, 0u);  // nothing was ever followed
}

TEST(LinkController, ARampWithinTheHostsLimitsPassesUnchanged) {
  // The edge ramps at 1 m/s^2: +0.005 m/s per 5 ms. The follow limit allows 2 m/s^2 (0.01 per tick),
  // so every set-point equals the command just received.
  Rig rig;
  float v = 0.0F;
  for (std::uint32_t t = kTickUs; t < 600'000; t += kTickUs) {
    v = std::min(v + 0.005F, 0.5F);
    rig.send(drive(v, -v), t);
    const fogbot_setpoint sp = rig.step(t);
    ASSERT_EQ(sp.linear_mps, v) << t;
    ASSERT_EQ(sp.yaw_rate_radps, -v) << t;
    ASSERT_EQ(sp.command_state, FOGBOT_LINK_COMMAND_FRESH);
  }
  EXPECT_EQ(rig.sent_state().command_seq, rig.seq - 1);
}

TEST(LinkController, AJumpIsSlewedAtTheFollowLimits) {
  // A first command of 0.3 m/s: the set-point grows 2 m/s^2 * 5 ms = 0.01 per tick, 0.3 after 30.
  Rig rig;
  std::uint32_t t = 0;
  auto run = [&](float command, int ticks) {
    fogbot_setpoint sp{};
    for (int i = 0; i < ticks; ++i) {
      t += kTickUs;
      rig.send(drive(command), t);
      sp = rig.step(t);
    }
    return sp.linear_mps;
  };
  EXPECT_NEAR(run(0.3F, 1), 0.01F, 1e-6F);
  EXPECT_NEAR(run(0.3F, 28), 0.29F, 1e-5F);
  EXPECT_NEAR(run(0.3F, 1), 0.3F, 1e-5F);
  EXPECT_EQ(run(0.3F, 1), 0.3F);  // landed, float rounding included
  // A reversal to -0.3: shrink at 8 m/s^2 (0.04 per tick) through zero, 0.3 / 0.04 = 7.5 ticks, the
  // 8th stopping at zero; then grow at 0.01 per tick, -0.3 after 30 more.
  EXPECT_NEAR(run(-0.3F, 7), 0.02F, 1e-5F);
  EXPECT_EQ(run(-0.3F, 1), 0.0F);
  EXPECT_NEAR(run(-0.3F, 1), -0.01F, 1e-6F);
  EXPECT_NEAR(run(-0.3F, 29), -0.3F, 1e-5F);
}

TEST(LinkController, TheLifetimeExpiresAndTheSpeedRampsToRestWithTheHeightHeld) {
  Rig rig;
  std::uint32_t t = 0;
  for (; t <= 300'000; t += kTickUs) {  // up to 0.3 m/s, 1.0 rad/s, height 0.3
    rig.send(drive(0.3F, 1.0F), t);
    rig.step(t);
  }
  const std::uint32_t last_command_us = t - kTickUs;
  // Still fresh at exactly the lifetime (200 ms after the last command), expired one tick later.
  fogbot_setpoint sp{};
  for (; t <= last_command_us + 200'000; t += kTickUs) {
    sp = rig.step(t);
    ASSERT_EQ(sp.command_state, FOGBOT_LINK_COMMAND_FRESH);
    ASSERT_EQ(sp.linear_mps, 0.3F);
  }
  sp = rig.step(t);
  EXPECT_EQ(sp.command_state, FOGBOT_LINK_COMMAND_EXPIRED);
  EXPECT_EQ(rig.c.counters.lifetime_expiries, 1u);
  EXPECT_EQ(rig.sent_state().command_state, FOGBOT_LINK_COMMAND_EXPIRED);
  // 2 m/s^2: -0.01 m/s per tick, 0.3 -> 0 in 30 ticks; yaw 4 rad/s^2: -0.02 per tick, 1.0 -> 0 in 50.
  EXPECT_NEAR(sp.linear_mps, 0.29F, 1e-5F);
  EXPECT_NEAR(sp.yaw_rate_radps, 0.98F, 1e-5F);
  float previous = sp.linear_mps;
  for (int tick = 2; tick <= 60; ++tick) {
    t += kTickUs;
    sp = rig.step(t);
    ASSERT_LE(sp.linear_mps, previous);  // monotone, never past zero
    ASSERT_GE(sp.linear_mps, 0.0F);
    ASSERT_GE(sp.yaw_rate_radps, 0.0F);
    ASSERT_EQ(sp.height_m, 0.3F);
    ASSERT_EQ(sp.command_state, FOGBOT_LINK_COMMAND_EXPIRED);
    previous = sp.linear_mps;
    if (tick == 29) {
      EXPECT_NEAR(sp.linear_mps, 0.01F, 1e-5F);
    }
    if (tick == 31) {
      EXPECT_EQ(sp.linear_mps, 0.0F);
    }
    if (tick == 49) {
      EXPECT_NEAR(sp.yaw_rate_radps, 0.02F, 1e-5F);
    }
    if (tick == 51) {
      EXPECT_EQ(sp.yaw_rate_radps, 0.0F);
    }
  }
  EXPECT_EQ(rig.c.counters.lifetime_expiries, 1u);  // one expiry, however long the silence
}

TEST(LinkController, TheNextCommandAfterAnExpiryResumesFromRestAtTheFollowLimit) {
  Rig rig;
  std::uint32_t t = 0;
  rig.send(drive(0.2F), t);
  for (; t < 1'000'000; t += kTickUs) rig.step(t);  // expired long ago, at rest
  rig.send(drive(0.2F), t);
  const fogbot_setpoint sp = rig.step(t);
  EXPECT_EQ(sp.command_state, FOGBOT_LINK_COMMAND_FRESH);
  EXPECT_NEAR(sp.linear_mps, 0.01F, 1e-6F);  // one tick at 2 m/s^2, not a jump to 0.2
}

TEST(LinkController, WorksAcrossTheClockWrap) {
  // Start 100 ms before the 32-bit clock wraps; the lifetime and the ramps go on across it.
  const std::uint32_t start = 0xFFFFFFFFu - 100'000u;
  Rig rig(start);
  std::uint32_t t = start;
  for (int i = 0; i < 60; ++i, t += kTickUs) {  // 300 ms of commands, crossing the wrap
    rig.send(drive(0.1F), t);
    ASSERT_EQ(rig.step(t).command_state, FOGBOT_LINK_COMMAND_FRESH) << i;
  }
  for (int i = 0; i < 40; ++i, t += kTickUs) ASSERT_EQ(rig.step(t).command_state, FOGBOT_LINK_COMMAND_FRESH) << i;
  t += kTickUs;  // 205 ms after the last command
  EXPECT_EQ(rig.step(t).command_state, FOGBOT_LINK_COMMAND_EXPIRED);
}

TEST(LinkController, AReceiveStampedAfterTheStepIsNoExpiry) {
  // An interrupt-driven firmware may stamp a command a little after the tick that reads it; that
  // must read as age 0, not as 2^32 microseconds.
  Rig rig;
  rig.send(drive(0.1F), 10'100);
  EXPECT_EQ(rig.step(10'000).command_state, FOGBOT_LINK_COMMAND_FRESH);
}

TEST(LinkController, ALongPauseRampsOnlyMaxStep) {
  // After a 1 s stall the step ramps as if 50 ms passed: 2 m/s^2 * 0.05 s = 0.1 m/s.
  Rig rig;
  rig.step(0);
  rig.send(drive(0.5F), 1'000'000);
  EXPECT_NEAR(rig.step(1'000'000).linear_mps, 0.1F, 1e-6F);
}

TEST(LinkController, ArmActionsStartOncePerNewSeqAndNeverOnTheFirstCommand) {
  Rig rig;
  std::uint32_t t = 0;
  auto arm = [&](std::uint8_t action, std::uint32_t seq) {
    rig.send({0, 0, 0.3F, action, seq}, t);
    const std::uint8_t out = rig.step(t).arm_action;
    t += kTickUs;
    return out;
  };
  EXPECT_EQ(arm(FOGBOT_LINK_ARM_RELEASE, 5), FOGBOT_LINK_ARM_NONE);  // the baseline: a restart replays nothing
  EXPECT_EQ(arm(FOGBOT_LINK_ARM_RELEASE, 5), FOGBOT_LINK_ARM_NONE);
  EXPECT_EQ(arm(FOGBOT_LINK_ARM_GRASP, 6), FOGBOT_LINK_ARM_GRASP);   // new seq: once ...
  EXPECT_EQ(arm(FOGBOT_LINK_ARM_GRASP, 6), FOGBOT_LINK_ARM_NONE);    // ... and not again
  EXPECT_EQ(rig.step(t).arm_action, FOGBOT_LINK_ARM_NONE);
  EXPECT_EQ(arm(FOGBOT_LINK_ARM_NONE, 7), FOGBOT_LINK_ARM_NONE);     // a new seq with no action
  EXPECT_EQ(arm(FOGBOT_LINK_ARM_CLAP, 8), FOGBOT_LINK_ARM_CLAP);
  EXPECT_EQ(rig.c.counters.arm_actions, 2u);
}

TEST(LinkController, RefusedAndClampedCommands) {
  Rig rig;
  rig.send(drive(0.1F), 0);
  rig.step(0);
  // A non-finite speed in a frame with a good CRC: refused, the previous command still followed.
  rig.send(drive(std::numeric_limits<float>::quiet_NaN()), 1000);
  // A state frame sent to the controller: not a command.
  const Bytes state = encode_state(99, valid_state());
  fogbot_controller_receive(&rig.c, state.data(), state.size(), 2000);
  EXPECT_EQ(rig.c.counters.commands_rejected, 2u);
  EXPECT_EQ(rig.c.counters.commands, 1u);
  EXPECT_EQ(rig.c.command.linear_mps, 0.1F);
  // Beyond the limits: clamped to 1 m/s, 3 rad/s and the height range, and counted once.
  rig.send({5.0F, -9.0F, 2.0F, 0, 0}, 3000);
  EXPECT_EQ(rig.c.counters.commands_clamped, 1u);
  EXPECT_EQ(rig.c.command.linear_mps, 1.0F);
  EXPECT_EQ(rig.c.command.yaw_rate_radps, -3.0F);
  EXPECT_EQ(rig.c.command.height_m, defaults().max_height_m);
  EXPECT_EQ(fogbot_controller_stats(&rig.c).commands_rejected, 2u);
}

TEST(LinkController, StatsOncePerPeriodAndStateAndStatsShareTheSequence) {
  Rig rig(0);
  std::uint8_t out[FOGBOT_LINK_MAX_WIRE_BYTES];
  EXPECT_EQ(fogbot_controller_build_stats(&rig.c, 999'999, out, sizeof out), 0u);
  rig.send(drive(0.1F), 10);
  const Bytes noise{0x00, 0x33, 0x44, 0x00};
  fogbot_controller_receive(&rig.c, noise.data(), noise.size(), 20);
  const fogbot_link_state robot = valid_state();
  Bytes stream(out, out + fogbot_controller_build_state(&rig.c, &robot, out, sizeof out));
  const std::size_t n = fogbot_controller_build_stats(&rig.c, 1'000'000, out, sizeof out);
  ASSERT_GT(n, 0u);
  append(stream, Bytes(out, out + n));
  EXPECT_EQ(fogbot_controller_build_stats(&rig.c, 1'500'000, out, sizeof out), 0u);  // next at 2 s
  EXPECT_GT(fogbot_controller_build_stats(&rig.c, 2'000'000, out, sizeof out), 0u);
  StreamDecoder host;
  const auto frames = host.feed(stream);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].type, FOGBOT_LINK_TYPE_STATE);
  EXPECT_EQ(frames[1].type, FOGBOT_LINK_TYPE_STATS);
  EXPECT_EQ(frames[1].seq, frames[0].seq + 1);
  fogbot_link_stats s{};
  ASSERT_TRUE(fogbot_link_unpack_stats(frames[1].payload.data(), frames[1].payload.size(), &s));
  EXPECT_EQ(s.frames, 1u);
  EXPECT_EQ(s.framing_errors, 1u);  // "33 44" decodes to nothing valid
  EXPECT_EQ(rig.c.decoder.counters.crc_errors + rig.c.decoder.counters.framing_errors, 1u);
  // Too small a buffer: nothing built, the sequence unchanged.
  EXPECT_EQ(fogbot_controller_build_state(&rig.c, &robot, out, FOGBOT_LINK_MAX_WIRE_BYTES - 1), 0u);
}

}  // namespace
}  // namespace fogbot::link_test
