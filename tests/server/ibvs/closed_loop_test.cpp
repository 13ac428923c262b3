// The controller in a closed kinematic loop (kinematic_loop.hpp): 5 Hz control and detections,
// 100..600 ms of detection delay (half of it on telemetry and on commands), static targets and targets
// carried at up to 0.3 m/s, hundreds of seeded cases.
#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "tests/server/ibvs/kinematic_loop.hpp"

namespace fogbot::server::ibvs {
namespace {

using testing::LoopResult;
using testing::LoopScenario;
using testing::run_loop;

struct Sweep {
  int cases = 0;
  int done = 0;
  int first_in_tolerance = 0;
  double worst_overshoot_m = 0;
  int swings = 0;
  double worst_commit_x_px = 0, worst_commit_y_px = 0, worst_commit_size_px = 0;
  std::vector<double> times_s;
};

Sweep sweep(int cases, uint64_t seed0, double max_speed_mps, const PickupConfig& config) {
  Sweep s;
  for (int i = 0; i < cases; ++i) {
    LoopScenario scenario;
    scenario.seed = seed0 + static_cast<uint64_t>(i);
    scenario.delay_s = 0.1 + 0.5 * static_cast<double>(i % 11) / 10.0;  // 100, 150, ..., 600 ms
    scenario.target_speed_mps = max_speed_mps * static_cast<double>(i % 4) / 3.0;  // 0, 0.1, 0.2, 0.3
    if (max_speed_mps == 0) scenario.target_speed_mps = 0;
    scenario.frame_drop = i % 5 == 0 ? 0.2 : 0.05;  // every fifth case loses 20 % of its detections
    const LoopResult r = run_loop(scenario, config);
    ++s.cases;
    if (r.done) {
      ++s.done;
      s.times_s.push_back(r.time_to_done_s);
    }
    if (r.first_attempt_in_tolerance) ++s.first_in_tolerance;
    s.worst_overshoot_m = std::max(s.worst_overshoot_m, r.max_overshoot_m);
    s.swings += r.size_swings;
    s.worst_commit_x_px = std::max(s.worst_commit_x_px, std::abs(r.commit_error_x_px));
    s.worst_commit_y_px = std::max(s.worst_commit_y_px, std::abs(r.commit_error_y_px));
    s.worst_commit_size_px = std::max(s.worst_commit_size_px, std::abs(r.commit_error_size_px));
  }
  std::sort(s.times_s.begin(), s.times_s.end());
  return s;
}

TEST(ClosedLoop, StaticTargetsConvergeWithoutOscillation) {
  // 400 static cases (range 1.5..3.5 m, bearing +-15 deg, tag +-0.12 m off the camera height):
  // every pickup ends done, each first grasp is within tolerance (+-10 px, +-10 px, +-7.5 px of size,
  // evaluated on the true pose 0.3 s after the request reached the robot), the robot never comes
  // closer than the grasp distance by more than 5 cm (10 % of Z* = 0.5 m), and the size error never
  // swings from beyond +2 tolerances to beyond -2 tolerances (no oscillation).
  const Sweep s = sweep(400, 1000, 0.0, PickupConfig{});
  EXPECT_EQ(s.done, s.cases);
  EXPECT_EQ(s.first_in_tolerance, s.cases);
  EXPECT_LE(s.worst_overshoot_m, 0.05);
  EXPECT_EQ(s.swings, 0);
  EXPECT_LE(s.worst_commit_x_px, 10.0);
  EXPECT_LE(s.worst_commit_y_px, 10.0);
  EXPECT_LE(s.worst_commit_size_px, 7.5);
  ASSERT_FALSE(s.times_s.empty());
  // The paper's automatic pickup took 46 s; ours must stay well inside the 90 s limit.
  EXPECT_LT(s.times_s.back(), 45.0);
}

TEST(ClosedLoop, CarriedTargetsAreFollowedAndPickedUp) {
  // 400 cases with the box carried at 0, 0.1, 0.2 or 0.3 m/s for 6 s (mostly away or sideways, never
  // into the robot), then held still: all but at most 1 % end done (a carrier walking at the robot with
  // the tag low can leave the image faster than the knees follow; the robot then stops and waits, as
  // specified), and every first grasp is in tolerance.
  const Sweep s = sweep(400, 5000, 0.3, PickupConfig{});
  EXPECT_GE(s.done, s.cases - s.cases / 100);
  EXPECT_EQ(s.first_in_tolerance, s.cases);
  EXPECT_LE(s.worst_commit_x_px, 10.0);
  EXPECT_LE(s.worst_commit_size_px, 7.5);
  ASSERT_FALSE(s.times_s.empty());
  EXPECT_LT(s.times_s.back(), 60.0);
}

TEST(ClosedLoop, WithoutSchedulingOrPredictionLongDelaysOscillate) {
  // The baseline the features are measured against: the paper's fixed-gain law on raw (delayed)
  // detections. At 600 ms it loses the tag or oscillates; this shows the loop test can fail.
  PickupConfig baseline;
  baseline.predict = false;
  baseline.schedule_gain = false;
  int failed_or_oscillating = 0;
  for (int i = 0; i < 20; ++i) {
    LoopScenario scenario;
    scenario.seed = 9000 + static_cast<uint64_t>(i);
    scenario.delay_s = 0.6;
    const LoopResult r = run_loop(scenario, baseline);
    if (!r.done || r.size_swings > 0 || r.max_overshoot_m > 0.05) ++failed_or_oscillating;
  }
  EXPECT_GE(failed_or_oscillating, 15);
}

TEST(ClosedLoop, BoxMovedDuringTheGraspIsRetried) {
  // The carrier pulls the box 0.3 m sideways 0.4 s into the grasp (the paper's failure case): the
  // controller must notice, back off, re-approach and pick it up on a retry.
  int recovered = 0;
  for (int i = 0; i < 20; ++i) {
    LoopScenario scenario;
    scenario.seed = 7000 + static_cast<uint64_t>(i);
    scenario.delay_s = 0.1 + 0.025 * i;
    scenario.move_box_during_grasp_m = 0.3;
    const LoopResult r = run_loop(scenario, PickupConfig{});
    EXPECT_GE(r.grasp_attempts, 2) << i;
    if (r.done && r.retries >= 1) ++recovered;
  }
  EXPECT_EQ(recovered, 20);
}

}  // namespace
}  // namespace fogbot::server::ibvs
