// ThreePhaseLaw alone: the servo command of phases 1 and 2 by hand, saturation, the edge slow-down
// and height assist, the gain schedule, the phase transitions, the dwell and the commit. Camera
// f = 600 px, centre (319.5, 239.5); target 192 px at the centre (Z* = 0.5 m); tolerances 10, 10,
// 7.5 px; commit within 0.7 of them (7, 7, 5.25 px); fallback beyond 3 times (30 px, 22.5 px).
#include "server/ibvs/three_phase_law.hpp"

#include <algorithm>

#include <gtest/gtest.h>

#include "server/ibvs/interaction.hpp"

namespace fogbot::server::ibvs {
namespace {

PickupConfig plain_config() {
  // The law alone: lambda 1 per second, not scheduled.
  PickupConfig c;
  c.schedule_gain = false;
  c.lambda_per_s = 1.0;
  return c;
}

ThreePhaseLaw::Input at(double u, double v, double size, Phase phase = Phase::approach) {
  ThreePhaseLaw::Input input;
  input.phase = phase;
  input.features = Features{true, u, v, size, 7, 0, std::nullopt};
  input.target_slow = true;
  return input;
}

TEST(ThreePhaseLaw, Phase1ByHandAndSaturation) {
  // x = 60 / 600 = 0.1, 96 px -> Z = 1 m, Z* = 0.5 m, lambda 1: ServoVelocity.Phase1ByHand gives
  // forward 0.515 m/s and yaw -0.15 rad/s. Margins 211 px (x) and 191 px (y) are beyond the edge
  // margins, so neither the slow-down nor the height assist acts. At the default 0.4 m/s limit the
  // forward speed saturates; the yaw is unchanged.
  PickupConfig wide = plain_config();
  wide.max_linear_mps = 1.0;
  ThreePhaseLaw free_law(wide, CameraModel{});
  const ThreePhaseLaw::Output out = free_law.step(at(379.5, 239.5, 96));
  EXPECT_EQ(out.phase, Phase::approach);
  EXPECT_EQ(out.reason, Reason::centring);
  EXPECT_NEAR(out.command.linear_mps, 0.515, 1e-5);
  EXPECT_NEAR(out.command.yaw_rate_radps, -0.15, 1e-5);
  EXPECT_EQ(out.command.height_rate_mps, 0.0f);
  EXPECT_FALSE(out.command.grasp);
  EXPECT_DOUBLE_EQ(out.error_x_px, 60.0);
  EXPECT_DOUBLE_EQ(out.error_y_px, 0.0);
  EXPECT_DOUBLE_EQ(out.error_size_px, -96.0);
  EXPECT_DOUBLE_EQ(out.lambda_per_s, 1.0);

  ThreePhaseLaw limited(plain_config(), CameraModel{});
  const ThreePhaseLaw::Output sat = limited.step(at(379.5, 239.5, 96));
  EXPECT_FLOAT_EQ(sat.command.linear_mps, 0.4f);
  EXPECT_NEAR(sat.command.yaw_rate_radps, -0.15, 1e-5);
}

TEST(ThreePhaseLaw, Phase1SteersOntoTheTagsNormalWhileFarAndFadesBeforeTheGrasp) {
  ThreePhaseLaw law(plain_config(), CameraModel{});
  // Centred, 60 px (far), seen 0.5 rad to the right of the normal: the tag is to be held 0.3 (the
  // cap) x 600 = 180 px right of centre, so the robot turns left, toward the normal.
  ThreePhaseLaw::Input far = at(319.5, 239.5, 60);
  far.features.off_normal_rad = 0.5;
  const ThreePhaseLaw::Output out = law.step(far);
  EXPECT_EQ(out.phase, Phase::approach);
  EXPECT_DOUBLE_EQ(out.steer_x_px, 180.0);
  EXPECT_GT(out.command.yaw_rate_radps, 0.0f);
  EXPECT_DOUBLE_EQ(out.error_x_px, 0.0);  // the errors and the phase change stay on the centre
  // From the left of the normal: the other way.
  far.features.off_normal_rad = -0.1;
  EXPECT_DOUBLE_EQ(law.step(far).steer_x_px, -60.0);
  EXPECT_LT(law.step(far).command.yaw_rate_radps, 0.0f);
  // Fading from half the target size (96 px) to none at 0.8 of it (153.6 px): half at 124.8 px.
  ThreePhaseLaw::Input mid = at(319.5, 239.5, 124.8);
  mid.features.off_normal_rad = 0.5;
  EXPECT_NEAR(law.step(mid).steer_x_px, 90.0, 1e-9);
  ThreePhaseLaw::Input near = at(319.5, 239.5, 160);
  near.features.off_normal_rad = 0.5;
  EXPECT_DOUBLE_EQ(law.step(near).steer_x_px, 0.0);
  // Not for a moving target, not in phase 2, not without an angle, not with gain 0.
  ThreePhaseLaw::Input moving = far;
  moving.target_slow = false;
  moving.target_speed_mps = 0.3;  // a static box as the tracker sees it from a driving robot
  EXPECT_DOUBLE_EQ(law.step(moving).steer_x_px, -60.0);
  moving.target_speed_mps = 0.8;  // a person walking with it
  EXPECT_DOUBLE_EQ(law.step(moving).steer_x_px, 0.0);
  ThreePhaseLaw::Input unknown = at(319.5, 239.5, 60);
  EXPECT_DOUBLE_EQ(law.step(unknown).steer_x_px, 0.0);
  PickupConfig straight = plain_config();
  straight.normal_steer_gain = 0;
  ThreePhaseLaw paper_law(straight, CameraModel{});
  EXPECT_DOUBLE_EQ(paper_law.step(far).steer_x_px, 0.0);
}

TEST(ThreePhaseLaw, YawAndHeightRatesSaturate) {
  // Far left at the target size (x = -0.5): more than 0.1 rad/s of left turn, clamped to +0.1.
  // Centred with the target size, 100 px low: phase 2 at once, lowering, clamped to -0.01 m/s.
  PickupConfig c = plain_config();
  c.lambda_per_s = 1.9;
  c.max_yaw_rate_radps = 0.1;
  c.max_height_rate_mps = 0.01;
  ThreePhaseLaw law(c, CameraModel{});
  EXPECT_FLOAT_EQ(law.step(at(19.5 + 96, 239.5, 192)).command.yaw_rate_radps, 0.1f);
  const ThreePhaseLaw::Output down = law.step(at(319.5, 339.5, 192));
  EXPECT_EQ(down.phase, Phase::align_height);
  EXPECT_FLOAT_EQ(down.command.height_rate_mps, -0.01f);
}

TEST(ThreePhaseLaw, ForwardSpeedSlowsNearTheImageEdge) {
  // A 48 px tag at u = 600 ends at 624, 15 px from the right edge (639): forward speed is scaled by
  // 15 / 40 = 0.375 against the same step with the slow-down off (edge_margin_px 0).
  PickupConfig with = plain_config();
  with.max_linear_mps = 5.0;
  PickupConfig without = with;
  without.edge_margin_px = 0;
  ThreePhaseLaw a(with, CameraModel{});
  ThreePhaseLaw b(without, CameraModel{});
  const float slowed = a.step(at(600, 239.5, 48)).command.linear_mps;
  const float full = b.step(at(600, 239.5, 48)).command.linear_mps;
  ASSERT_GT(full, 0.1f);
  EXPECT_NEAR(slowed / full, 0.375, 1e-4);
}

TEST(ThreePhaseLaw, Phase1BorrowsTheHeightRateNearTheTopOrBottom) {
  // 96 px at v = 400: its box ends at 448, 31 px above the bottom (479): weight 1 - 31 / 80 = 0.6125
  // of phase 2's height rate. At v = 239.5 the margin is 191.5 px > 80: no height rate.
  PickupConfig c = plain_config();
  c.max_height_rate_mps = 1.0;
  ThreePhaseLaw law(c, CameraModel{});
  const ServoFeatures current{(319.5 - 319.5) / 600.0, (400 - 239.5) / 600.0, 600 * 0.16 / 96};
  const ServoFeatures desired{0.0, 0.0, 0.5};
  const double full = servo_velocity(current, desired, 1.0, ServoMode::full).height_rate_mps;
  ASSERT_LT(full, -0.1);  // the tag is low: lower the camera
  const ThreePhaseLaw::Output out = law.step(at(319.5, 400, 96));
  EXPECT_EQ(out.phase, Phase::approach);
  EXPECT_NEAR(out.command.height_rate_mps, 0.6125 * full, 1e-6);
  EXPECT_EQ(law.step(at(319.5, 239.5, 96)).command.height_rate_mps, 0.0f);
}

TEST(ThreePhaseLaw, FeedForwardFollowsATargetMovingAway) {
  // At the grasp spot (e = 0) a target moving away at 0.1 m/s (camera z) changes a_n at 0.1 m/s:
  // v = L_s+ (0 - e_dot_target) asks for 0.1 m/s forward and no turn. In tolerance but not slow:
  // "target still moving", no dwell.
  ThreePhaseLaw law(plain_config(), CameraModel{});
  ThreePhaseLaw::Input input = at(319.5, 239.5, 192);
  input.target_velocity_camera = {0.0, 0.0, 0.1};
  input.target_slow = false;
  const ThreePhaseLaw::Output out = law.step(input);
  EXPECT_EQ(out.phase, Phase::align_height);
  EXPECT_EQ(out.reason, Reason::target_moving);
  EXPECT_NEAR(out.command.linear_mps, 0.1, 1e-6);
  EXPECT_NEAR(out.command.yaw_rate_radps, 0.0, 1e-6);
  EXPECT_EQ(law.dwell_count(), 0);
}

TEST(ThreePhaseLaw, GainIsScheduledAgainstTheDelay) {
  // Nominal 1.25 at T = 0.2 s: delay 0.2 s (d = 1) -> 0.25 / 0.2 = 1.25; 0.4 s (d = 2) ->
  // (4/27) / 0.2 = 0.7407; 0.6 s (d = 3) -> (27/256) / 0.2 = 0.5273. Without scheduling: 1.25.
  PickupConfig scheduled = plain_config();
  scheduled.lambda_per_s = 1.25;
  scheduled.schedule_gain = true;
  PickupConfig fixed = scheduled;
  fixed.schedule_gain = false;
  ThreePhaseLaw a(scheduled, CameraModel{});
  ThreePhaseLaw b(fixed, CameraModel{});
  const double delays[] = {0.2, 0.4, 0.6};
  const double expected[] = {1.25, 0.7407, 0.5273};
  for (int i = 0; i < 3; ++i) {
    ThreePhaseLaw::Input input = at(319.5, 239.5, 96);
    input.delay_s = delays[i];
    EXPECT_NEAR(a.step(input).lambda_per_s, expected[i], 1e-4);
    EXPECT_DOUBLE_EQ(b.step(input).lambda_per_s, 1.25);
  }
}

TEST(ThreePhaseLaw, Phase1ToPhase2AtTheTolerancesAndBackBeyondTheFallback) {
  // Into phase 2 with |e_x| <= 10 and |e_size| <= 7.5 (inclusive); back to phase 1 only beyond 3
  // times that (30 px, 22.5 px), so errors between the two keep phase 2.
  ThreePhaseLaw law(plain_config(), CameraModel{});
  EXPECT_EQ(law.step(at(330.5, 239.5, 192)).phase, Phase::approach);  // 11 px
  EXPECT_EQ(law.step(at(329.5, 239.5, 184.5)).phase, Phase::align_height);  // 10 px, -7.5 px
  EXPECT_EQ(law.step(at(349.5, 239.5, 192, Phase::align_height)).phase, Phase::align_height);  // 30
  EXPECT_EQ(law.step(at(319.5, 239.5, 169.5, Phase::align_height)).phase, Phase::align_height);  // 22.5
  const ThreePhaseLaw::Output back = law.step(at(350.5, 239.5, 192, Phase::align_height));  // 31 px
  EXPECT_EQ(back.phase, Phase::approach);
  EXPECT_EQ(back.reason, Reason::centring);
  EXPECT_EQ(law.step(at(319.5, 239.5, 169, Phase::align_height)).phase, Phase::approach);  // 23 px
}

TEST(ThreePhaseLaw, DwellThenCommit) {
  // Within the commit window (3, 4, 2 px) on fresh frames with a slow target: dwell 1, 2, then on the
  // third step (dwell_steps 3) the commit: phase 3, zero velocity, grasp requested.
  ThreePhaseLaw law(plain_config(), CameraModel{});
  ThreePhaseLaw::Output out = law.step(at(322.5, 243.5, 194, Phase::align_height));
  EXPECT_EQ(out.reason, Reason::dwelling);
  EXPECT_EQ(law.dwell_count(), 1);
  EXPECT_FALSE(out.command.grasp);
  EXPECT_NE(out.command.height_rate_mps, 0.0f);  // still servoing while it dwells
  out = law.step(at(322.5, 243.5, 194, Phase::align_height));
  EXPECT_EQ(law.dwell_count(), 2);
  out = law.step(at(322.5, 243.5, 194, Phase::align_height));
  EXPECT_EQ(out.phase, Phase::grasp);
  EXPECT_EQ(out.reason, Reason::grasp_requested);
  EXPECT_TRUE(out.command.grasp);
  EXPECT_EQ(out.command.linear_mps, 0.0f);
  EXPECT_EQ(out.command.yaw_rate_radps, 0.0f);
  EXPECT_EQ(out.command.height_rate_mps, 0.0f);
}

TEST(ThreePhaseLaw, TheDwellNeedsFreshFramesTheCommitWindowAndASlowTarget) {
  ThreePhaseLaw law(plain_config(), CameraModel{});
  law.step(at(319.5, 239.5, 192, Phase::align_height));
  law.step(at(319.5, 239.5, 192, Phase::align_height));
  ASSERT_EQ(law.dwell_count(), 2);
  // Coasting (a prediction, no fresh frame) neither counts nor resets the dwell.
  ThreePhaseLaw::Input coasting = at(319.5, 239.5, 192, Phase::align_height);
  coasting.coasting = true;
  ThreePhaseLaw::Output out = law.step(coasting);
  EXPECT_EQ(out.reason, Reason::coasting);
  EXPECT_EQ(out.phase, Phase::align_height);
  EXPECT_EQ(law.dwell_count(), 2);
  // 8 px off: within the 10 px tolerance but outside the 7 px commit window: the dwell restarts.
  out = law.step(at(327.5, 239.5, 192, Phase::align_height));
  EXPECT_EQ(out.reason, Reason::aligning_height);
  EXPECT_EQ(law.dwell_count(), 0);
  // A target that is not slow restarts it too.
  law.step(at(319.5, 239.5, 192, Phase::align_height));
  ThreePhaseLaw::Input moving = at(319.5, 239.5, 192, Phase::align_height);
  moving.target_slow = false;
  EXPECT_EQ(law.step(moving).reason, Reason::target_moving);
  EXPECT_EQ(law.dwell_count(), 0);
  // restart() clears it.
  law.step(at(319.5, 239.5, 192, Phase::align_height));
  law.restart();
  EXPECT_EQ(law.dwell_count(), 0);
}

TEST(ThreePhaseLaw, EnteringPhase2StartsTheDwellAtZero) {
  // The step that enters phase 2 already counts as the first dwell step when it is within the commit
  // window: the transition is decided first, then the dwell.
  ThreePhaseLaw law(plain_config(), CameraModel{});
  const ThreePhaseLaw::Output out = law.step(at(319.5, 239.5, 192));
  EXPECT_EQ(out.phase, Phase::align_height);
  EXPECT_EQ(out.reason, Reason::dwelling);
  EXPECT_EQ(law.dwell_count(), 1);
}

}  // namespace
}  // namespace fogbot::server::ibvs
