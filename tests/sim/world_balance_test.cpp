// Closed-loop tests of the simulated robot: the 200 Hz controller balancing the ODE model.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "sim/world.hpp"

namespace fogbot::sim {
namespace {

constexpr int64_t kTickUs = 5000;

SceneConfig bare() {
  SceneConfig config;
  config.camera = false;
  config.box = BoxPlacement::none;
  return config;
}

/// Runs `seconds` with `command`, calling `each` with the world after every tick.
template <typename F>
void run(World& world, const BalancerCommand& command, double seconds, F&& each) {
  world.set_command(command);
  const auto ticks = static_cast<int>(seconds * 1e6 / kTickUs);
  for (int i = 0; i < ticks; ++i) {
    world.step(kTickUs);
    each(world);
  }
}

TEST(WorldBalance, UprightForTenMinutesUnderRandomPushes) {
  // Pushes of 6 N s (about 0.47 m/s of velocity change for the 12.8 kg robot), horizontal in a
  // random direction every 3 to 6 s: about 600 / 4.5 = 133 pushes in 10 simulated minutes.
  SceneConfig config = bare();
  config.seed = 11;
  config.pushes.enabled = true;
  config.pushes.impulse_ns = 6.0;
  config.pushes.min_interval_s = 3.0;
  config.pushes.max_interval_s = 6.0;
  World world(config);
  double max_tilt = 0.0;
  run(world, BalancerCommand{}, 600.0, [&](const World& w) {
    max_tilt = std::max(max_tilt, w.truth().tilt_rad);
  });
  const GroundTruth truth = world.truth();
  EXPECT_FALSE(truth.fallen);
  EXPECT_FALSE(world.state().fallen);
  EXPECT_GE(truth.pushes, 100u);
  EXPECT_LT(max_tilt, 0.45);
}

TEST(WorldBalance, VelocityStepTrackedWithStatedRiseAndOvershoot) {
  // Step 0 -> 0.5 m/s. The set-point ramps at 0.8 m/s^2 (0.625 s to 0.5 m/s), so the 10-90 % rise
  // of the true speed is at least 0.5 s; stated: rise <= 1.0 s, overshoot <= 35 %, and the mean
  // speed 5..9 s after the step within 0.05 m/s of 0.5.
  World world(bare());
  run(world, BalancerCommand{}, 1.0, [](const World&) {});
  BalancerCommand command;
  command.linear_mps = 0.5;
  double t = 0.0, t10 = -1.0, t90 = -1.0, peak = 0.0, sum = 0.0;
  int samples = 0;
  run(world, command, 9.0, [&](const World& w) {
    t += 0.005;
    const double v = w.truth().forward_speed_mps;
    if (t10 < 0.0 && v > 0.05) t10 = t;
    if (t90 < 0.0 && v > 0.45) t90 = t;
    peak = std::max(peak, v);
    if (t >= 5.0) {
      sum += v;
      ++samples;
    }
  });
  ASSERT_GT(t10, 0.0);
  ASSERT_GT(t90, 0.0);
  EXPECT_LE(t90 - t10, 1.0);
  EXPECT_GE(t90 - t10, 0.2);  // cannot beat the ramp by much
  EXPECT_LE((peak - 0.5) / 0.5, 0.35);
  EXPECT_NEAR(sum / samples, 0.5, 0.05);
  // The robot's own estimate agrees with the truth.
  EXPECT_NEAR(world.state().linear_mps, world.truth().forward_speed_mps, 0.08);
  EXPECT_FALSE(world.truth().fallen);
}

// Issue 16's rest after a stop, with either law (BalanceConfig::law; the cascade is the default):
// 0.4 m/s, then the command ramped to 0 at the edge's 2 m/s^2. The true speed is under 0.05 m/s
// within 1.5 s of the stop and, from 0.1 s after it first is (past the crossing, where the wheel
// speed's tick-to-tick jitter is about 0.004 m/s), never at 0.05 m/s again in the next 5 s.
// Measured on seeds 1-10 (fogbot-bench-stop-rest 10): the cascade settled at 0.81 to 0.82 s, the
// state-feedback law at 0.69 to 0.71 s. The cascade as it was before its fast lean estimate
// (`cascade_before` in the bench) fails this: it rose to 0.075 m/s about 1 s after settling.
TEST(WorldBalance, ComesToRestAfterAStopAndStays) {
  for (const BalanceLaw law : {BalanceLaw::cascade, BalanceLaw::state_feedback}) {
    for (const uint64_t seed : {1u, 2u}) {
      SceneConfig config = bare();
      config.seed = seed;
      config.controller.law = law;
      World world(config);
      run(world, BalancerCommand{}, 1.0, [](const World&) {});
      BalancerCommand command;
      for (int i = 0; i < 600; ++i) {  // up to 0.4 m/s at 1 m/s^2, then cruise: 3 s
        command.linear_mps = std::min(0.4, command.linear_mps + 1.0 * 0.005);
        run(world, command, 0.005, [](const World&) {});
      }
      ASSERT_NEAR(world.truth().forward_speed_mps, 0.4, 0.05) << to_string(law);
      double t = 0.0, settled = -1.0, after = 0.0;
      for (int i = 0; i < 1200; ++i) {  // the stop and 6 s after it
        command.linear_mps = std::max(0.0, command.linear_mps - 2.0 * 0.005);
        run(world, command, 0.005, [](const World&) {});
        t += 0.005;
        const double v = std::abs(world.truth().forward_speed_mps);
        if (settled < 0.0 && command.linear_mps == 0.0 && v < 0.05) settled = t;
        if (settled >= 0.0 && t >= settled + 0.1) after = std::max(after, v);
      }
      EXPECT_GT(settled, 0.0) << to_string(law) << " seed " << seed;
      EXPECT_LE(settled, 1.5) << to_string(law) << " seed " << seed;
      EXPECT_LT(after, 0.05) << to_string(law) << " seed " << seed;
      EXPECT_FALSE(world.truth().fallen);
    }
  }
}

TEST(WorldBalance, HeightChangesOverTheKneeRangeWhileBalancing) {
  // Hip-to-axle height from 0.339 m down to 0.122 m (knee 2.65) and up to 0.474 m (knee 0.65),
  // at 0.15 m/s: each move takes under 2.5 s; 4 s are allowed, then within 1 cm.
  World world(bare());
  const RobotModel model;
  BalancerCommand command;
  command.height_m = model.min_height_m();
  double max_tilt = 0.0;
  const auto track = [&](const World& w) { max_tilt = std::max(max_tilt, w.truth().tilt_rad); };
  run(world, command, 4.0, track);
  EXPECT_NEAR(world.truth().hip_to_axle_m, model.min_height_m(), 0.01);
  EXPECT_NEAR(world.state().height_m, model.min_height_m(), 0.01);
  command.height_m = model.max_height_m();
  run(world, command, 4.0, track);
  EXPECT_NEAR(world.truth().hip_to_axle_m, model.max_height_m(), 0.01);
  EXPECT_FALSE(world.truth().fallen);
  EXPECT_LT(max_tilt, 0.3);
  // It stood still while doing so: less than 0.3 m of drift.
  EXPECT_LT(world.truth().chassis_position_m.head<2>().norm(), 0.3);
}

TEST(WorldBalance, YawRateTracked) {
  // 1.0 rad/s, ramped at 3 rad/s^2: mean true yaw rate over 2..5 s within 0.1 rad/s.
  World world(bare());
  BalancerCommand command;
  command.yaw_rate_radps = 1.0;
  double t = 0.0, sum = 0.0;
  int samples = 0;
  run(world, command, 5.0, [&](const World& w) {
    t += 0.005;
    if (t >= 2.0) {
      sum += w.truth().yaw_rate_radps;
      ++samples;
    }
  });
  EXPECT_NEAR(sum / samples, 1.0, 0.1);
  EXPECT_NEAR(world.state().yaw_rate_radps, 1.0, 0.15);
  // Turning on the spot: the robot stays within 0.3 m of where it started.
  EXPECT_LT(world.truth().chassis_position_m.head<2>().norm(), 0.3);
  EXPECT_FALSE(world.truth().fallen);
}

TEST(WorldBalance, HoldsStillOnASlopeAndOnLowFriction) {
  // 0.1 rad slope (5.7 degrees): the velocity integral finds the lean into the hill; after 10 s
  // the robot is up, slow (< 0.05 m/s) and within 0.5 m of its start.
  SceneConfig config = bare();
  config.slope_rad = 0.1;
  World slope(config);
  run(slope, BalancerCommand{}, 10.0, [](const World&) {});
  EXPECT_FALSE(slope.truth().fallen);
  EXPECT_LT(std::abs(slope.truth().forward_speed_mps), 0.05);
  EXPECT_LT(slope.truth().chassis_position_m.head<2>().norm(), 0.5);
  // Floor friction 0.3 (polished floor), driving 0.3 m/s: still balancing.
  config = bare();
  config.floor_friction = 0.3;
  World slippery(config);
  BalancerCommand command;
  command.linear_mps = 0.3;
  run(slippery, command, 6.0, [](const World&) {});
  EXPECT_FALSE(slippery.truth().fallen);
  EXPECT_NEAR(slippery.truth().forward_speed_mps, 0.3, 0.1);
  // Changing friction at run time is accepted; out-of-range values are ignored.
  slippery.set_floor_friction(0.2);
  slippery.set_floor_friction(-1.0);
  run(slippery, BalancerCommand{}, 4.0, [](const World&) {});
  EXPECT_FALSE(slippery.truth().fallen);
}

TEST(WorldBalance, ArmPresetsAreCompensated) {
  // Disco swings the arms 1.7 rad out of phase, clap sweeps them forward: the CoM model (eq. 1)
  // follows the measured arm angles, so the robot stays up and within 0.3 m of its start.
  World world(bare());
  BalancerCommand command;
  command.arm = ArmAction::disco;
  double max_tilt = 0.0;
  const auto track = [&](const World& w) { max_tilt = std::max(max_tilt, w.truth().tilt_rad); };
  run(world, command, 6.0, track);
  EXPECT_EQ(world.state().arm, ArmPhase::idle);
  command.arm = ArmAction::clap;
  run(world, command, 7.0, track);
  EXPECT_EQ(world.controller().arms().counters().actions_started, 2u);
  EXPECT_FALSE(world.truth().fallen);
  EXPECT_LT(max_tilt, 0.3);
  EXPECT_LT(world.truth().chassis_position_m.head<2>().norm(), 0.3);
}

TEST(WorldBalance, OdometryAgreesWithTruth) {
  // Driving 0.4 m/s for 5 s: the robot's wheel odometry agrees with the true distance within 5 %.
  World world(bare());
  BalancerCommand command;
  command.linear_mps = 0.4;
  run(world, command, 5.0, [](const World&) {});
  command.linear_mps = 0.0;
  run(world, command, 3.0, [](const World&) {});
  const double truth_x = world.truth().chassis_position_m.x();
  EXPECT_GT(truth_x, 1.5);
  EXPECT_NEAR(world.state().odom_x_m, truth_x, 0.05 * truth_x);
}

}  // namespace
}  // namespace fogbot::sim
