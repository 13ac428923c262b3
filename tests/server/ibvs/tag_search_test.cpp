// TagSearch alone: the side chosen first, reversing when too close, the sweep legs by odometry heading
// and by time, the occlusion wait, the time-out, and blindness. Default config: 640 px wide image,
// edge margin 40 px, target size 192 px (too close: over 0.75 * 192 = 144 px), yaw rate 0.5 rad/s,
// sweep 1 rad, reverse 1 m at 0.35 m/s, time-out 20 s, occlusion wait 1.5 s.
#include "server/ibvs/tag_search.hpp"

#include <cmath>
#include <numbers>
#include <variant>

#include <gtest/gtest.h>

namespace fogbot::server::ibvs {
namespace {

using Leg = TagSearch::Leg;

constexpr int64_t kT0 = 10'000'000;
constexpr float kYaw = 0.5f;       // search_yaw_rate_radps (under max_yaw_rate_radps 0.8)
constexpr float kReverse = -0.35f;  // search_reverse_speed_mps (under max_linear_mps 0.4)

RobotPose heading(double heading_rad) { return RobotPose{0, 0, heading_rad, 0.5}; }
RobotPose at_x(double x_m) { return RobotPose{x_m, 0, 0, 0.5}; }

TagSearch begun(const SearchClue& clue, bool after_occlusion = false, PickupConfig config = {},
                const RobotPose& pose = RobotPose{}) {
  TagSearch search(config, CameraModel{});
  search.begin(kT0, clue, after_occlusion, pose);
  return search;
}

const TagSearch::Sweeping& sweeping(const TagSearch& search) {
  return std::get<TagSearch::Sweeping>(search.state());
}

TEST(TagSearch, OutByTheRightEdgeTurnsRightFirst) {
  // A 96 px box centred at 600 px ends at 648 > 639 - 40: out by the right edge, not too close
  // (96 < 144): sweep right (-1) without reversing.
  TagSearch search = begun({96, 600, 0});
  ASSERT_TRUE(std::holds_alternative<TagSearch::Sweeping>(search.state()));
  EXPECT_EQ(sweeping(search).search.first_side, -1.0);
  EXPECT_FALSE(sweeping(search).reversing_from.has_value());
  EXPECT_EQ(search.reason(), Reason::searching);
  const PickupCommand command = search.step(kT0, RobotPose{}, 0);
  EXPECT_FLOAT_EQ(command.yaw_rate_radps, -kYaw);
  EXPECT_EQ(command.linear_mps, 0.0f);
}

TEST(TagSearch, OutByTheLeftEdgeTurnsLeftFirst) {
  // 30 - 20 = 10 px < 40: out by the left edge.
  TagSearch search = begun({40, 30, 0});
  EXPECT_EQ(sweeping(search).search.first_side, 1.0);
  EXPECT_FLOAT_EQ(search.step(kT0, RobotPose{}, 0).yaw_rate_radps, kYaw);
}

TEST(TagSearch, ThePredictedSideComesFirst) {
  // Out by the right edge, but the tracker predicts the moving tag on the left now: left first.
  TagSearch search = begun({96, 600, 1.0});
  EXPECT_EQ(sweeping(search).search.first_side, 1.0);
  // A predicted side also rules out the occlusion wait for a tag that vanished mid-image.
  TagSearch mid = begun({96, 300, -1.0});
  EXPECT_EQ(sweeping(mid).search.first_side, -1.0);
}

TEST(TagSearch, TooCloseWithTheSideUnknownReversesFirstThenSweepsLeft) {
  // 288 px centred: over 144 px, by neither edge. Reverse straight back (no turn) up to 1 m by
  // odometry; the step that finds 1 m reversed starts the sweep, left (the default) at once.
  TagSearch search = begun({288, 319.5, 0});
  ASSERT_TRUE(std::holds_alternative<TagSearch::Reversing>(search.state()));
  EXPECT_EQ(search.reason(), Reason::searching);
  PickupCommand command = search.step(kT0, at_x(0), 0);
  EXPECT_FLOAT_EQ(command.linear_mps, kReverse);
  EXPECT_EQ(command.yaw_rate_radps, 0.0f);
  command = search.step(kT0 + 1'000'000, at_x(-0.99), 0);
  EXPECT_FLOAT_EQ(command.linear_mps, kReverse);
  command = search.step(kT0 + 2'000'000, at_x(-1.0), 0);
  EXPECT_EQ(command.linear_mps, 0.0f);
  EXPECT_FLOAT_EQ(command.yaw_rate_radps, kYaw);
  ASSERT_TRUE(std::holds_alternative<TagSearch::Sweeping>(search.state()));
  EXPECT_EQ(sweeping(search).leg, Leg::toward_first_side);
  EXPECT_EQ(sweeping(search).leg_since_us, kT0 + 2'000'000);
  // A box spanning both edges (600 px) gives no side either.
  EXPECT_TRUE(std::holds_alternative<TagSearch::Reversing>(begun({600, 319.5, 0}).state()));
}

TEST(TagSearch, TooCloseWithAKnownSideReversesWhileTurning) {
  // 200 px at 540: 640 > 599, out by the right edge, and over 144 px: turn right and reverse together
  // until 1 m is reversed, then turn only.
  TagSearch search = begun({200, 540, 0});
  ASSERT_TRUE(sweeping(search).reversing_from.has_value());
  PickupCommand command = search.step(kT0, at_x(0), 0);
  EXPECT_FLOAT_EQ(command.linear_mps, kReverse);
  EXPECT_FLOAT_EQ(command.yaw_rate_radps, -kYaw);
  command = search.step(kT0 + 3'000'000, at_x(-1.0), 0);
  EXPECT_EQ(command.linear_mps, 0.0f);
  EXPECT_FLOAT_EQ(command.yaw_rate_radps, -kYaw);
  EXPECT_FALSE(sweeping(search).reversing_from.has_value());
}

TEST(TagSearch, ReverseIsBoundedInTimeWithoutOdometry) {
  // Odometry stuck at the start: the reverse ends after 2 * 1 m / 0.35 m/s = 5.714285 s (truncated to
  // 5'714'285 us) plus the round trip (0 here).
  TagSearch search = begun({288, 319.5, 0});
  EXPECT_FLOAT_EQ(search.step(kT0 + 5'714'284, at_x(0), 0).linear_mps, kReverse);
  EXPECT_TRUE(std::holds_alternative<TagSearch::Reversing>(search.state()));
  const PickupCommand command = search.step(kT0 + 5'714'285, at_x(0), 0);
  EXPECT_EQ(command.linear_mps, 0.0f);
  EXPECT_FLOAT_EQ(command.yaw_rate_radps, kYaw);
}

TEST(TagSearch, SweepLegsFollowTheOdometryHeading) {
  // Left first from heading 0: left until turned 1 rad, then right back across 0 to -1 rad, then on
  // round to the right, whatever the heading does after that.
  TagSearch search = begun({40, 30, 0}, false, {}, heading(0));
  int64_t t = kT0;
  const auto yaw_at = [&](double heading_rad) {
    t += 200'000;
    return search.step(t, heading(heading_rad), 0).yaw_rate_radps;
  };
  EXPECT_FLOAT_EQ(yaw_at(0.0), kYaw);
  EXPECT_FLOAT_EQ(yaw_at(0.95), kYaw);
  EXPECT_EQ(sweeping(search).leg, Leg::toward_first_side);
  EXPECT_FLOAT_EQ(yaw_at(1.0), -kYaw);  // turned 1 rad: back across
  EXPECT_EQ(sweeping(search).leg, Leg::back_across);
  EXPECT_FLOAT_EQ(yaw_at(0.0), -kYaw);
  EXPECT_FLOAT_EQ(yaw_at(-0.95), -kYaw);
  EXPECT_EQ(sweeping(search).leg, Leg::back_across);
  EXPECT_FLOAT_EQ(yaw_at(-1.0), -kYaw);  // 1 rad on the other side: on round
  EXPECT_EQ(sweeping(search).leg, Leg::round);
  EXPECT_FLOAT_EQ(yaw_at(-3.0), -kYaw);
  EXPECT_FLOAT_EQ(yaw_at(1.5), -kYaw);
  EXPECT_EQ(sweeping(search).leg, Leg::round);
}

TEST(TagSearch, SweepMeasuresTheTurnAcrossTheHeadingWrap) {
  // Right first from heading -3.0 rad: 1.01 rad to the right is -4.01 rad, which odometry reports
  // wrapped as -4.01 + 2 pi = 2.273 rad; the turn is wrap(2.273 - (-3.0)) = -1.01 rad, i.e. 1.01 rad
  // right, past the 1 rad leg (0.9 rad, wrapped the same way, is not).
  TagSearch search = begun({96, 600, 0}, false, {}, heading(-3.0));
  EXPECT_FLOAT_EQ(search.step(kT0, heading(-3.0), 0).yaw_rate_radps, -kYaw);
  EXPECT_FLOAT_EQ(search.step(kT0 + 200'000, heading(-3.9 + 2 * std::numbers::pi), 0).yaw_rate_radps,
                  -kYaw);
  EXPECT_FLOAT_EQ(search.step(kT0 + 400'000, heading(-4.01 + 2 * std::numbers::pi), 0).yaw_rate_radps,
                  kYaw);
  EXPECT_EQ(sweeping(search).leg, Leg::back_across);
}

TEST(TagSearch, SweepLegsEndOnTimeWithoutOdometry) {
  // Heading stuck: leg 1 ends 2 * 1 rad / 0.5 rad/s + round trip (0.1 s) = 4.1 s after it began, leg
  // 2 after 2 * 2 rad / 0.5 rad/s + 0.1 s = 8.1 s.
  TagSearch search = begun({96, 600, 0});
  const int64_t rtt = 100'000;
  EXPECT_FLOAT_EQ(search.step(kT0 + 4'099'999, RobotPose{}, rtt).yaw_rate_radps, -kYaw);
  EXPECT_FLOAT_EQ(search.step(kT0 + 4'100'000, RobotPose{}, rtt).yaw_rate_radps, kYaw);
  const int64_t leg2 = kT0 + 4'100'000;
  EXPECT_FLOAT_EQ(search.step(leg2 + 8'099'999, RobotPose{}, rtt).yaw_rate_radps, kYaw);
  EXPECT_EQ(sweeping(search).leg, Leg::back_across);
  EXPECT_FLOAT_EQ(search.step(leg2 + 8'100'000, RobotPose{}, rtt).yaw_rate_radps, kYaw);
  EXPECT_EQ(sweeping(search).leg, Leg::round);
}

TEST(TagSearch, ASearchThatFindsNothingGoesOnAsTheScanWhichEndsIt) {
  // search_timeout_us 20 s, counted from begin(): at 20 s it still searches; after it, the full scan
  // (turning at once), which ends in NotFound: the pickup never waits silently.
  for (const SearchClue clue : {SearchClue{96, 600, 0}, SearchClue{288, 319.5, 0}}) {
    TagSearch search = begun(clue);
    EXPECT_EQ(search.reason(), Reason::searching);
    search.step(kT0 + 20'000'000, RobotPose{}, 0);
    EXPECT_EQ(search.reason(), Reason::searching);
    const PickupCommand command = search.step(kT0 + 20'000'001, RobotPose{}, 0);
    ASSERT_TRUE(std::holds_alternative<TagSearch::Scanning>(search.state()));
    EXPECT_EQ(search.reason(), Reason::scanning);
    EXPECT_EQ(command.linear_mps, 0.0f);
    EXPECT_NE(command.yaw_rate_radps, 0.0f);
    // Odometry that never turns: the scan's own time bounds end it.
    for (int64_t t = kT0 + 20'100'000; t < kT0 + 200'000'000 && !search.not_found(); t += 100'000) {
      search.step(t, RobotPose{}, 0);
    }
    EXPECT_TRUE(search.not_found());
    EXPECT_EQ(search.reason(), Reason::tag_not_found);
  }
}

TEST(TagSearch, VanishedMidImageIsWaitedForThenSearched) {
  // 96 px at 300 px: by neither edge, not too close, no prediction: an occlusion. Wait in place (zero
  // command, "lost, waiting") for more than occlusion_wait_us (1.5 s); then the caller begins the
  // search after the occlusion.
  TagSearch search = begun({96, 300, 0});
  ASSERT_TRUE(std::holds_alternative<TagSearch::OcclusionWait>(search.state()));
  EXPECT_EQ(search.reason(), Reason::lost_waiting);
  const PickupCommand command = search.step(kT0 + 1'000'000, RobotPose{}, 0);
  EXPECT_EQ(command.linear_mps, 0.0f);
  EXPECT_EQ(command.yaw_rate_radps, 0.0f);
  EXPECT_FALSE(search.occlusion_wait_over(kT0 + 1'500'000));
  EXPECT_TRUE(search.occlusion_wait_over(kT0 + 1'500'001));
  // A clue without a size (nothing was estimated) is treated the same way.
  EXPECT_TRUE(std::holds_alternative<TagSearch::OcclusionWait>(begun({0, 0, 0}).state()));
  EXPECT_TRUE(std::holds_alternative<TagSearch::OcclusionWait>(begun({std::nan(""), 300, 0}).state()));
}

TEST(TagSearch, AfterAnOcclusionTheOffsetGivesTheSideAndTheSizeTheReverse) {
  // 120 px is over half the target (96 px): reverse; 30 px left of the target (over the 10 px
  // tolerance): turn left while reversing.
  TagSearch both = begun({120, 289.5, 0}, true);
  ASSERT_TRUE(sweeping(both).reversing_from.has_value());
  EXPECT_EQ(sweeping(both).search.first_side, 1.0);
  const PickupCommand command = both.step(kT0, RobotPose{}, 0);
  EXPECT_FLOAT_EQ(command.linear_mps, kReverse);
  EXPECT_FLOAT_EQ(command.yaw_rate_radps, kYaw);
  // 5 px off: no side, so reverse first; 60 px centred: sweep left at once without reversing.
  EXPECT_TRUE(std::holds_alternative<TagSearch::Reversing>(begun({120, 314.5, 0}, true).state()));
  TagSearch small = begun({60, 319.5, 0}, true);
  EXPECT_FALSE(sweeping(small).reversing_from.has_value());
  EXPECT_EQ(sweeping(small).search.first_side, 1.0);
  // 60 px, 30 px right: sweep right.
  EXPECT_EQ(sweeping(begun({60, 349.5, 0}, true)).search.first_side, -1.0);
}

TEST(TagSearch, ZeroTimeoutTurnsTheSearchOff) {
  PickupConfig off;
  off.search_timeout_us = 0;
  for (const SearchClue clue : {SearchClue{96, 600, 0}, SearchClue{288, 319.5, 0}, SearchClue{96, 300, 0}}) {
    TagSearch search = begun(clue, false, off);
    EXPECT_TRUE(std::holds_alternative<TagSearch::Waiting>(search.state()));
    EXPECT_EQ(search.step(kT0, RobotPose{}, 0).yaw_rate_radps, 0.0f);
  }
}

TEST(TagSearch, BlindStopsAnySearchAndWaitWaits) {
  TagSearch search = begun({96, 600, 0});
  search.blind();
  EXPECT_TRUE(search.blind_now());
  EXPECT_EQ(search.reason(), Reason::no_frames);
  const PickupCommand command = search.step(kT0 + 200'000, RobotPose{}, 0);
  EXPECT_EQ(command.linear_mps, 0.0f);
  EXPECT_EQ(command.yaw_rate_radps, 0.0f);
  EXPECT_TRUE(search.blind_now());
  EXPECT_FALSE(search.occlusion_wait_over(kT0 + 60'000'000));
  search.wait();
  EXPECT_FALSE(search.blind_now());
  EXPECT_EQ(search.reason(), Reason::lost_waiting);
}

TEST(TagSearch, CopyContinuesIndependently) {
  // A value: a copy taken mid-sweep continues from the same leg, and stepping it leaves the original.
  TagSearch search = begun({40, 30, 0});
  search.step(kT0, heading(1.0), 0);  // into back_across
  TagSearch copy = search;
  EXPECT_EQ(sweeping(copy).leg, Leg::back_across);
  copy.step(kT0 + 200'000, heading(-1.0), 0);
  EXPECT_EQ(sweeping(copy).leg, Leg::round);
  EXPECT_EQ(sweeping(search).leg, Leg::back_across);
}

}  // namespace
}  // namespace fogbot::server::ibvs

namespace fogbot::server::ibvs {
namespace {

bool is_zero_command(const PickupCommand& c) {
  return c.linear_mps == 0 && c.yaw_rate_radps == 0 && c.height_rate_mps == 0;
}

// The scan for a tag never seen: a full turn left at 0.5 rad/s (2 pi / 0.5 = 12.6 s nominal), a 1 m
// reverse at 0.35 m/s, a second full turn, then NotFound. Each stage is bounded by twice its nominal
// time plus the round trip (a turn: 25.1 s; the reverse: 5.7 s).
TEST(TagSearchScan, TurnsAFullCircleThenReversesThenTurnsAgainThenGivesUp) {
  TagSearch search(PickupConfig{}, CameraModel{});
  search.scan(kT0, heading(0), kT0);
  ASSERT_TRUE(std::holds_alternative<TagSearch::Scanning>(search.state()));
  EXPECT_EQ(search.reason(), Reason::scanning);
  int64_t t = kT0;
  double yaw = 0;
  // The turn, by odometry heading (0.1 rad a 200 ms period, across the wrap at pi): 63 periods to
  // 6.3 rad >= 2 pi. No forward motion.
  int turning = 0;
  for (; turning < 80; ++turning) {
    const PickupCommand c = search.step(t, heading(wrap_angle(yaw)), 0);
    if (std::get<TagSearch::Scanning>(search.state()).stage != TagSearch::ScanStage::turn) break;
    EXPECT_FLOAT_EQ(c.yaw_rate_radps, kYaw);
    EXPECT_EQ(c.linear_mps, 0.0f);
    t += 200'000;
    yaw += 0.1;
  }
  EXPECT_EQ(turning, 63);
  // The reverse: 1 m by odometry, straight back.
  const PickupCommand back = search.step(t, RobotPose{0, 0, wrap_angle(yaw), 0.5}, 0);
  EXPECT_FLOAT_EQ(back.linear_mps, kReverse);
  EXPECT_EQ(back.yaw_rate_radps, 0.0f);
  t += 200'000;
  // 1.1 m back: over 1 m along the heading of 0.017 rad the turn ended at.
  const PickupCommand turning_again = search.step(t, RobotPose{-1.1, 0, wrap_angle(yaw), 0.5}, 0);
  EXPECT_EQ(std::get<TagSearch::Scanning>(search.state()).stage, TagSearch::ScanStage::turn_again);
  EXPECT_FLOAT_EQ(turning_again.yaw_rate_radps, kYaw);
  // The second turn, here with odometry stopped: it ends on time, 2 * 12.57 s = 25.13 s later.
  const int64_t turn_again_us = t;
  while (search.reason() == Reason::scanning && t < turn_again_us + 30'000'000) {
    t += 200'000;
    search.step(t, RobotPose{-1.1, 0, wrap_angle(yaw), 0.5}, 0);
  }
  EXPECT_TRUE(search.not_found());
  EXPECT_EQ(search.reason(), Reason::tag_not_found);
  EXPECT_GE(t - turn_again_us, 25'132'741);
  EXPECT_LT(t - turn_again_us, 25'132'741 + 200'000);
  EXPECT_EQ(std::get<TagSearch::NotFound>(search.state()).since_us, kT0);
  EXPECT_TRUE(is_zero_command(search.step(t + 200'000, heading(0), 0)));
}

TEST(TagSearchScan, TheReverseIsBoundedInTimeAndSearchingOffWaits) {
  // Odometry frozen: the turn ends at 25.13 s, the reverse at 2 * 1 / 0.35 = 5.71 s.
  TagSearch search(PickupConfig{}, CameraModel{});
  search.scan(kT0, heading(0), kT0);
  int64_t t = kT0;
  while (std::get<TagSearch::Scanning>(search.state()).stage == TagSearch::ScanStage::turn) {
    t += 200'000;
    search.step(t, heading(0), 0);
  }
  const int64_t reverse_us = t;
  while (std::get<TagSearch::Scanning>(search.state()).stage == TagSearch::ScanStage::reverse) {
    t += 200'000;
    search.step(t, heading(0), 0);
  }
  EXPECT_GE(t - reverse_us, 5'714'285);
  EXPECT_LT(t - reverse_us, 5'714'285 + 200'000);

  PickupConfig off;
  off.search_timeout_us = 0;
  TagSearch waiting(off, CameraModel{});
  waiting.scan(kT0, heading(0), kT0);
  EXPECT_TRUE(std::holds_alternative<TagSearch::Waiting>(waiting.state()));
  EXPECT_EQ(waiting.reason(), Reason::lost_waiting);
}

TEST(TagSearchScan, AScanStartedAgainKeepsTheFirstOnesOverallBound) {
  // The whole scan is bounded by 2 * 25.13 + 5.71 = 55.98 s from the first scan's start. Started
  // again (after blindness) 50 s after the first, it has 5.98 s left: it turns for that long, then
  // gives up, however little it turned.
  TagSearch search(PickupConfig{}, CameraModel{});
  const int64_t first = kT0 - 50'000'000;
  search.scan(kT0, heading(0), first);
  EXPECT_EQ(std::get<TagSearch::Scanning>(search.state()).since_us, first);
  int64_t t = kT0;
  EXPECT_FLOAT_EQ(search.step(t, heading(0), 0).yaw_rate_radps, kYaw);
  while (!search.not_found() && t < kT0 + 10'000'000) {
    t += 200'000;
    search.step(t, heading(0), 0);
  }
  EXPECT_TRUE(search.not_found());
  EXPECT_GE(t - first, 55'979'767);
  EXPECT_LT(t - first, 55'979'767 + 200'000);
  // A first scan time after now is taken as now.
  search.scan(kT0, heading(0), kT0 + 1);
  EXPECT_EQ(std::get<TagSearch::Scanning>(search.state()).since_us, kT0);
}

TEST(TagSearchScan, ShiftTimesMovesTheScansTimes) {
  TagSearch::State state = TagSearch::Scanning{5, TagSearch::ScanStage::reverse, 7, {}, 1.0, 2.0};
  shift_times(state, 100);
  EXPECT_EQ(std::get<TagSearch::Scanning>(state).since_us, 105);
  EXPECT_EQ(std::get<TagSearch::Scanning>(state).stage_since_us, 107);
  TagSearch::State over = TagSearch::NotFound{5};
  shift_times(over, -5);
  EXPECT_EQ(std::get<TagSearch::NotFound>(over).since_us, 0);
}

}  // namespace
}  // namespace fogbot::server::ibvs

namespace fogbot::server::ibvs {
namespace {

// Going back in front of the tag: after the sweep's two legs (1 rad left, then back across to 1 rad
// right) with the tag's place known, the search drives by odometry to the viewpoint 1.5 m out on the
// tag's normal and faces the tag; then the scan. Turns at up to 0.5 rad/s (1.5 per second times the
// heading error), drives at 0.3 m/s.
using Stage = TagSearch::ReturnStage;
constexpr double kPi = std::numbers::pi;

const TagSearch::Returning& returning(const TagSearch& search) {
  return std::get<TagSearch::Returning>(search.state());
}

// Begins a left-first search at `pose` and steps the sweep through its two legs by odometry heading
// (to +1 rad, then to -1 rad off the start heading); returns the time of the step that ended them.
int64_t sweep_both_ways(TagSearch& search, const RobotPose& pose, const std::optional<TagPlace>& place) {
  search.begin(kT0, SearchClue{40, 30, 0}, false, pose);  // out by the left edge: left first
  RobotPose turned = pose;
  turned.heading_rad = wrap_angle(pose.heading_rad + 1.0);
  search.step(kT0 + 2'000'000, turned, 0, place);
  turned.heading_rad = wrap_angle(pose.heading_rad - 1.0);
  search.step(kT0 + 6'000'000, turned, 0, place);
  return kT0 + 6'000'000;
}

// A unicycle that follows each command exactly for one 200 ms period, in 10 ms sub-steps.
RobotPose drive(RobotPose pose, const PickupCommand& command) {
  for (int i = 0; i < 20; ++i) {
    pose.heading_rad = wrap_angle(pose.heading_rad + command.yaw_rate_radps * 0.01);
    pose.x_m += command.linear_mps * 0.01 * std::cos(pose.heading_rad);
    pose.y_m += command.linear_mps * 0.01 * std::sin(pose.heading_rad);
  }
  return pose;
}

TEST(TagSearchReturn, TheViewpointLiesOnTheNormalAtTheStandoffFacingTheTag) {
  // Tag at (2, 1), its face looking +y (normal pi/2): viewpoint (2, 1 + 1.5) = (2, 2.5), facing -pi/2.
  // The robot at the origin, heading 0, swept to -1 rad: the bearing to the viewpoint is
  // atan2(2.5, 2) = 0.896 rad, 1.896 rad to its left: turn left at the 0.5 rad/s cap.
  TagSearch search(PickupConfig{}, CameraModel{});
  const TagPlace place{2, 1, kPi / 2, true, false};
  const int64_t t = sweep_both_ways(search, RobotPose{0, 0, 0, 0.5}, place);
  ASSERT_TRUE(std::holds_alternative<TagSearch::Returning>(search.state()));
  EXPECT_EQ(search.reason(), Reason::searching);
  const TagSearch::Returning& ret = returning(search);
  EXPECT_EQ(ret.stage, Stage::turn_to_point);
  EXPECT_FALSE(ret.backwards);  // 3.2 m away: forward whatever the side
  EXPECT_NEAR(ret.view_x_m, 2.0, 1e-12);
  EXPECT_NEAR(ret.view_y_m, 2.5, 1e-12);
  EXPECT_NEAR(ret.face_rad, -kPi / 2, 1e-12);
  EXPECT_EQ(ret.since_us, t);
  const PickupCommand command = search.step(t + 200'000, RobotPose{0, 0, -1.0, 0.5}, 0, place);
  EXPECT_FLOAT_EQ(command.yaw_rate_radps, kYaw);
  EXPECT_EQ(command.linear_mps, 0.0f);
  // 0.2 rad short of the bearing: 1.5 * 0.2 = 0.3 rad/s; within 0.1 rad: the drive, at 0.3 m/s.
  EXPECT_NEAR(search.step(t + 400'000, RobotPose{0, 0, 0.696, 0.5}, 0, place).yaw_rate_radps, 0.3, 1e-3);
  const PickupCommand driving = search.step(t + 600'000, RobotPose{0, 0, 0.85, 0.5}, 0, place);
  EXPECT_EQ(returning(search).stage, Stage::drive);
  EXPECT_FLOAT_EQ(driving.linear_mps, 0.3f);
  EXPECT_NEAR(driving.yaw_rate_radps, 1.5 * (std::atan2(2.5, 2.0) - 0.85), 1e-3);  // holds the bearing
}

TEST(TagSearchReturn, TheStagesByOdometryEndAtTheViewpointFacingTheTagThenScan) {
  // From 110 degrees off the tag's normal, 2.25 m away (where the tag faces away), the unicycle
  // follows the return to the viewpoint: turn, drive, turn, each stage ended by odometry. It ends
  // within 0.1 m of (1.5, 0) on the normal of a tag at the origin looking +x, heading pi (wrapped)
  // within the 0.1 rad tolerance, and the search goes on as the scan.
  const TagPlace place{0, 0, 0, true, false};
  const double off = 110 * kPi / 180;
  RobotPose pose{2.25 * std::cos(off), 2.25 * std::sin(off), 0.3, 0.5};
  TagSearch search(PickupConfig{}, CameraModel{});
  int64_t t = sweep_both_ways(search, pose, place);
  pose.heading_rad = wrap_angle(pose.heading_rad - 1.0);
  ASSERT_TRUE(std::holds_alternative<TagSearch::Returning>(search.state()));
  bool drove = false;
  bool faced = false;
  double driven_m = 0;
  PickupCommand command = search.step(t, pose, 0, place);
  while (std::holds_alternative<TagSearch::Returning>(search.state()) && t < kT0 + 60'000'000) {
    const RobotPose before = pose;
    pose = drive(pose, command);
    driven_m += std::hypot(pose.x_m - before.x_m, pose.y_m - before.y_m);
    t += 200'000;
    command = search.step(t, pose, 0, place);
    if (const auto* ret = std::get_if<TagSearch::Returning>(&search.state())) {
      drove = drove || ret->stage == Stage::drive;
      faced = faced || ret->stage == Stage::face_tag;
      EXPECT_NE(ret->stage, Stage::back_off);  // 2.25 m is outside the 0.6 m near field
    }
  }
  EXPECT_TRUE(drove);
  EXPECT_TRUE(faced);
  ASSERT_TRUE(std::holds_alternative<TagSearch::Scanning>(search.state()));
  EXPECT_EQ(search.reason(), Reason::scanning);
  EXPECT_NEAR(pose.x_m, 1.5, 0.1);
  EXPECT_NEAR(pose.y_m, 0.0, 0.1);
  EXPECT_LE(std::abs(wrap_angle(pose.heading_rad - kPi)), 0.1 + 0.02);  // one period's turn past it
  // The straight line from (-0.77, 2.11) to (1.5, 0) is 3.1 m; the drive's heading hold adds little.
  EXPECT_GT(driven_m, 3.0);
  EXPECT_LT(driven_m, 3.4);
  // Under 30 s: about 3.5 s turning to the point, 10.3 s driving, 4 s turning to the tag.
  EXPECT_LT(t - kT0 - 6'000'000, 30'000'000);
}

TEST(TagSearchReturn, InTheNearFieldItBacksOffAlongTheNormalFirst) {
  // Tag at (1, 0) looking -x (normal pi); the robot 0.3 m in front of it on the normal, facing it
  // (heading 0 after the sweep back to 0: start heading 1). Nearer than 0.6 m: back off along the
  // normal to 0.6 m, i.e. to (0.4, 0), backwards (the line is behind it); then the viewpoint
  // (1 - 1.5, 0) = (-0.5, 0), 0.9 m further behind: over search_reverse_m (1 m)? no, 0.9 m: backwards
  // too; then face the tag, heading 0, already faced.
  const TagPlace place{1, 0, kPi, true, false};
  RobotPose pose{0.7, 0, 1.0, 0.5};
  TagSearch search(PickupConfig{}, CameraModel{});
  int64_t t = sweep_both_ways(search, pose, place);
  ASSERT_TRUE(std::holds_alternative<TagSearch::Returning>(search.state()));
  EXPECT_NEAR(returning(search).goal_x_m, 0.4, 1e-12);
  EXPECT_NEAR(returning(search).goal_y_m, 0.0, 1e-12);
  EXPECT_TRUE(returning(search).backwards);
  pose.heading_rad = 0.0;  // the sweep's second leg ended at 1 - 1 = 0 rad
  PickupCommand command = search.step(t, pose, 0, place);
  // Aligned already (backwards along -x is heading 0): the back-off at once, 0.3 m left: -0.3 m/s.
  EXPECT_EQ(returning(search).stage, Stage::back_off);
  EXPECT_FLOAT_EQ(command.linear_mps, -0.3f);
  EXPECT_NEAR(command.yaw_rate_radps, 0.0f, 1e-6);
  while (std::holds_alternative<TagSearch::Returning>(search.state()) && t < kT0 + 60'000'000) {
    pose = drive(pose, command);
    t += 200'000;
    command = search.step(t, pose, 0, place);
    EXPECT_LE(command.linear_mps, 0.0f);  // never toward the box
  }
  ASSERT_TRUE(std::holds_alternative<TagSearch::Scanning>(search.state()));
  EXPECT_NEAR(pose.x_m, -0.5, 0.1);
  EXPECT_NEAR(pose.y_m, 0.0, 0.05);
  EXPECT_NEAR(wrap_angle(pose.heading_rad), 0.0, 0.1);
}

TEST(TagSearchReturn, FacingAwayInTheNearFieldItBacksOffForward) {
  // The same tag, the robot 0.3 m in front of it but turned away (heading pi after the sweep): the
  // back-off line (-x) lies ahead, so it drives forward to (0.4, 0) without turning.
  const TagPlace place{1, 0, kPi, true, false};
  TagSearch search(PickupConfig{}, CameraModel{});
  const int64_t t = sweep_both_ways(search, RobotPose{0.7, 0, wrap_angle(kPi + 1.0), 0.5}, place);
  ASSERT_TRUE(std::holds_alternative<TagSearch::Returning>(search.state()));
  EXPECT_FALSE(returning(search).backwards);
  const PickupCommand command = search.step(t, RobotPose{0.7, 0, kPi, 0.5}, 0, place);
  EXPECT_EQ(returning(search).stage, Stage::back_off);
  EXPECT_FLOAT_EQ(command.linear_mps, 0.3f);
  // Beside the box (behind the tag's plane: (1.2, 0.3), along the normal -0.2 m): straight out from
  // the tag to 0.6 m, along (0.2, 0.3) / 0.36 = (0.555, 0.832).
  TagSearch beside(PickupConfig{}, CameraModel{});
  sweep_both_ways(beside, RobotPose{1.2, 0.3, 1.0, 0.5}, place);
  const double r = std::hypot(0.2, 0.3);
  EXPECT_NEAR(returning(beside).goal_x_m, 1.2 + (0.6 - r) * 0.2 / r, 1e-12);
  EXPECT_NEAR(returning(beside).goal_y_m, 0.3 + (0.6 - r) * 0.3 / r, 1e-12);
}

TEST(TagSearchReturn, FaceTheTagAcrossTheHeadingWrap) {
  // Tag at the origin looking slightly left of +x (normal 0.05 rad): facing it is 0.05 + pi, wrapped
  // to -3.0916 rad. At the viewpoint with heading 2.9 rad the error is wrap(-3.0916 - 2.9) = 0.2916
  // rad: turn left (positive) at 1.5 * 0.2916 = 0.437 rad/s, across the wrap; at 3.12 rad the error
  // is 0.0716 < 0.1: faced, and the scan begins.
  const TagPlace place{0, 0, 0.05, true, false};
  const RobotPose at_view{1.5 * std::cos(0.05), 1.5 * std::sin(0.05), 2.9, 0.5};
  // Start 0.5 m short of the viewpoint along the normal so that a return is planned.
  TagSearch search(PickupConfig{}, CameraModel{});
  const int64_t t = sweep_both_ways(search, RobotPose{2.0, 0.1, 0.0, 0.5}, place);
  ASSERT_TRUE(std::holds_alternative<TagSearch::Returning>(search.state()));
  TagSearch::State state = search.state();
  std::get<TagSearch::Returning>(state).stage = Stage::face_tag;
  search.restore(state);
  EXPECT_NEAR(returning(search).face_rad, 0.05 - kPi, 1e-12);
  EXPECT_NEAR(search.step(t, at_view, 0, place).yaw_rate_radps, 1.5 * wrap_angle(0.05 - kPi - 2.9), 1e-5);
  EXPECT_GT(search.step(t + 200'000, at_view, 0, place).yaw_rate_radps, 0.4f);
  RobotPose faced = at_view;
  faced.heading_rad = 3.12;
  search.step(t + 400'000, faced, 0, place);
  EXPECT_TRUE(std::holds_alternative<TagSearch::Scanning>(search.state()));
}

TEST(TagSearchReturn, BoundedInTimeWithoutOdometryThenTheScan) {
  // Odometry frozen at heading -1 rad: the turn to the point ends on time, 2 * pi / 0.5 = 12.566 s;
  // the drive ends at once (the point, at bearing 0.896 rad, is not ahead: (2, 2.5) . (cos -1,
  // sin -1) = -1.02 m); the turn to face the tag ends on time too: 25.13 s in all, then the scan.
  // With search_return_timeout_us 10 s the return's own bound ends it first, at 10 s. Every command
  // before is within the search's limits.
  for (const int64_t bound_us : {int64_t{30'000'000}, int64_t{10'000'000}}) {
    PickupConfig config;
    config.search_return_timeout_us = bound_us;
    TagSearch search(config, CameraModel{});
    const TagPlace place{2, 1, kPi / 2, true, false};
    const RobotPose frozen{0, 0, -1.0, 0.5};
    const int64_t began = sweep_both_ways(search, RobotPose{0, 0, 0, 0.5}, place);
    int64_t t = began;
    while (std::holds_alternative<TagSearch::Returning>(search.state())) {
      t += 200'000;
      const PickupCommand command = search.step(t, frozen, 0, place);
      ASSERT_LT(t - began, 31'000'000);
      EXPECT_LE(std::abs(command.linear_mps), 0.3f);
      EXPECT_LE(std::abs(command.yaw_rate_radps), kYaw);
    }
    EXPECT_TRUE(std::holds_alternative<TagSearch::Scanning>(search.state()));
    const int64_t expected_us = bound_us == 10'000'000 ? 10'000'001 : 2 * 12'566'370;
    EXPECT_GE(t - began, expected_us);
    EXPECT_LT(t - began, expected_us + 2 * 200'000);
  }
}

TEST(TagSearchReturn, ADriveEndsPastItsLengthAndOffTooFarMovingOrAtTheViewpointItSweepsOn) {
  // The drive ends once odometry shows it went 0.25 m past its planned length, wherever it is.
  TagSearch search(PickupConfig{}, CameraModel{});
  const TagPlace place{2, 1, kPi / 2, true, false};
  const int64_t t = sweep_both_ways(search, RobotPose{0, 0, 0, 0.5}, place);
  TagSearch::State state = search.state();
  auto& ret = std::get<TagSearch::Returning>(state);
  ret.stage = Stage::drive;
  ret.from = RobotPose{0, 0, 0.896, 0.5};
  search.restore(state);
  const double leg = std::hypot(2.0, 2.5);  // 3.2 m
  // 3.5 m away along a heading off to the side (the goal still ahead of it): past 3.2 + 0.25.
  const RobotPose astray{3.5 * std::cos(0.2), 3.5 * std::sin(0.2), 1.5, 0.5};
  const PickupCommand command = search.step(t + 200'000, astray, 0, place);
  ASSERT_GT(3.5, leg + TagSearch::kDriveSlackM);
  EXPECT_EQ(returning(search).stage, Stage::face_tag);
  EXPECT_EQ(command.linear_mps, 0.0f);
  // A path over search_return_max_m (4 m), a moving target, the return off, or the robot already
  // at the viewpoint: the sweep goes on round as before.
  const auto goes_round = [](const RobotPose& pose, const TagPlace& where, PickupConfig config = {}) {
    TagSearch sweep(config, CameraModel{});
    sweep_both_ways(sweep, pose, where);
    return std::holds_alternative<TagSearch::Sweeping>(sweep.state()) &&
           std::get<TagSearch::Sweeping>(sweep.state()).leg == Leg::round;
  };
  EXPECT_TRUE(goes_round(RobotPose{0, 0, 0, 0.5}, TagPlace{4, 0, 0, true, false}));  // 5.5 m
  EXPECT_FALSE(goes_round(RobotPose{0, 0, 0, 0.5}, TagPlace{2.4, 0, 0, true, false}));  // 3.9 m
  EXPECT_TRUE(goes_round(RobotPose{0, 0, 0, 0.5}, TagPlace{2, 1, kPi / 2, true, true}));
  PickupConfig off;
  off.search_return_timeout_us = 0;
  EXPECT_TRUE(goes_round(RobotPose{0, 0, 0, 0.5}, place, off));
  EXPECT_TRUE(goes_round(RobotPose{2.1, 2.4, 0, 0.5}, place));  // 0.14 m from (2, 2.5)
  // No place (never a sighting's, or a checkpoint without one): round, as before.
  TagSearch none(PickupConfig{}, CameraModel{});
  sweep_both_ways(none, RobotPose{0, 0, 0, 0.5}, std::nullopt);
  EXPECT_EQ(sweeping(none).leg, Leg::round);
}

TEST(TagSearchReturn, ShiftTimesMovesTheReturnsTimes) {
  TagSearch::Returning ret;
  ret.search.since_us = 1;
  ret.since_us = 2;
  ret.stage_since_us = 3;
  TagSearch::State state = ret;
  shift_times(state, 100);
  EXPECT_EQ(std::get<TagSearch::Returning>(state).search.since_us, 101);
  EXPECT_EQ(std::get<TagSearch::Returning>(state).since_us, 102);
  EXPECT_EQ(std::get<TagSearch::Returning>(state).stage_since_us, 103);
}

}  // namespace
}  // namespace fogbot::server::ibvs
