#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "server/vision/roi_tracker.hpp"
#include "tests/server/vision/tag_fixture.hpp"

namespace fogbot::server::vision {
namespace {

using testing::square_tag;

RoiTrackerConfig config_half_margin() {
  RoiTrackerConfig config;
  config.margin_fraction = 0.5f;
  config.min_margin_px = 4;
  config.max_age_us = 500'000;
  return config;
}

const cv::Size kFrame(640, 480);

TEST(RoiTracker, NothingTrackedPredictsNothing) {
  const RoiTracker tracker(config_half_margin());
  EXPECT_FALSE(tracker.tracking());
  EXPECT_FALSE(tracker.predict(0, kFrame).has_value());
}

TEST(RoiTracker, StillTagGivesBoxPlusMargin) {
  // 20 px tag at (100, 100): box [90, 110]^2, margin max(0.5 * 20, 4) = 10 -> [80, 120]^2.
  RoiTracker tracker(config_half_margin());
  tracker.update(0, {square_tag(3, 100, 100, 20)});
  const auto prediction = tracker.predict(50'000, kFrame);
  ASSERT_TRUE(prediction.has_value());
  EXPECT_EQ(prediction->roi, cv::Rect(80, 80, 40, 40));
  EXPECT_FLOAT_EQ(prediction->max_size_px, 20.0f);
  EXPECT_EQ(prediction->ids, std::vector<int>{3});
}

TEST(RoiTracker, MinimumMarginAppliesToSmallTags) {
  // 4 px tag: 0.5 * 4 = 2 < min 4, so margin 4: box [98, 102] -> [94, 106].
  RoiTracker tracker(config_half_margin());
  tracker.update(0, {square_tag(1, 100, 100, 4)});
  EXPECT_EQ(tracker.predict(0, kFrame)->roi, cv::Rect(94, 94, 12, 12));
}

TEST(RoiTracker, ConstantVelocityMovesTheWindowAndWidensItByHalfTheDisplacement) {
  // Centre 100 -> 110 px in x over 0.1 s: 100 px/s. At t = 0.2 s: displacement 10 px, centre 120,
  // box x [110, 130], margin 10 + 0.5 * 10 = 15 -> x [95, 145]; y [90, 110] -> [75, 125].
  RoiTracker tracker(config_half_margin());
  tracker.update(0, {square_tag(3, 100, 100, 20)});
  tracker.update(100'000, {square_tag(3, 110, 100, 20)});
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_TRUE(tracker.tracks()[0].has_velocity);
  EXPECT_NEAR(tracker.tracks()[0].velocity_pxps.x, 100.0f, 1e-3f);
  const auto prediction = tracker.predict(200'000, kFrame);
  ASSERT_TRUE(prediction.has_value());
  EXPECT_EQ(prediction->roi, cv::Rect(95, 75, 50, 50));
}

TEST(RoiTracker, GrowingTagPredictsALargerWindow) {
  // Size 20 -> 24 px in 0.1 s: 40 px/s. At t = 0.2 s: size 28 (scale 28/24), box half 14 about
  // (100, 100), margin 0.5 * 28 = 14 -> [72, 128]^2.
  RoiTracker tracker(config_half_margin());
  tracker.update(0, {square_tag(3, 100, 100, 20)});
  tracker.update(100'000, {square_tag(3, 100, 100, 24)});
  const auto prediction = tracker.predict(200'000, kFrame);
  ASSERT_TRUE(prediction.has_value());
  EXPECT_NEAR(prediction->max_size_px, 28.0f, 1e-3f);
  EXPECT_EQ(prediction->roi, cv::Rect(72, 72, 56, 56));
}

TEST(RoiTracker, AJumpRestartsTheTrackWithoutVelocity) {
  // 20 px tag moving 10 px per 0.1 s, then seen 300 px away: 300 > 2 sizes (40 px) from the predicted
  // 120, so no velocity; the window is the still box around the new position: [390, 430] x [80, 120].
  RoiTracker tracker(config_half_margin());
  tracker.update(0, {square_tag(3, 100, 100, 20)});
  tracker.update(100'000, {square_tag(3, 110, 100, 20)});
  tracker.update(200'000, {square_tag(3, 410, 100, 20)});
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_FALSE(tracker.tracks()[0].has_velocity);
  EXPECT_EQ(tracker.predict(300'000, kFrame)->roi, cv::Rect(390, 80, 40, 40));
  // Within the gate (predicted 120, seen 125: 5 px) the velocity is kept: (125 - 110) / 0.1 = 150 px/s.
  RoiTracker steady(config_half_margin());
  steady.update(0, {square_tag(3, 100, 100, 20)});
  steady.update(100'000, {square_tag(3, 110, 100, 20)});
  steady.update(200'000, {square_tag(3, 125, 100, 20)});
  EXPECT_TRUE(steady.tracks()[0].has_velocity);
  EXPECT_NEAR(steady.tracks()[0].velocity_pxps.x, 150.0f, 1e-2f);
}

TEST(RoiTracker, OldTracksPredictNothing) {
  // max_age 0.5 s: at 0.5 s still predicted, at 0.500001 s not.
  RoiTracker tracker(config_half_margin());
  tracker.update(1'000'000, {square_tag(3, 100, 100, 20)});
  EXPECT_TRUE(tracker.predict(1'500'000, kFrame).has_value());
  EXPECT_FALSE(tracker.predict(1'500'001, kFrame).has_value());
}

TEST(RoiTracker, WindowIsClippedToTheFrame) {
  // 20 px tag at (5, 470): window [-15, 25] x [450, 490] clipped to [0, 25) x [450, 480).
  RoiTracker tracker(config_half_margin());
  tracker.update(0, {square_tag(3, 5, 470, 20)});
  EXPECT_EQ(tracker.predict(0, kFrame)->roi, cv::Rect(0, 450, 25, 30));
  // Entirely outside: nothing.
  RoiTracker outside(config_half_margin());
  outside.update(0, {square_tag(3, 900, 100, 20)});
  EXPECT_FALSE(outside.predict(0, kFrame).has_value());
}

TEST(RoiTracker, TwoTagsGiveTheUnionOfTheirWindows) {
  // [80, 120]^2 and, for a 20 px tag at (300, 200), [280, 320] x [180, 220]: union x [80, 320], y [80, 220].
  RoiTracker tracker(config_half_margin());
  tracker.update(0, {square_tag(3, 100, 100, 20), square_tag(4, 300, 200, 20)});
  const auto prediction = tracker.predict(0, kFrame);
  ASSERT_TRUE(prediction.has_value());
  EXPECT_EQ(prediction->roi, cv::Rect(80, 80, 240, 140));
  EXPECT_EQ(prediction->ids.size(), 2u);
}

TEST(RoiTracker, MissingIdsCoastForTwoUpdatesThenAreForgotten) {
  // Default max_missed_updates = 2: after the tag's last sighting at t = 0, updates at 10 and 20 ms
  // without it keep predicting its window; the third (30 ms) forgets it.
  RoiTrackerConfig config = config_half_margin();
  config.max_missed_updates = 2;
  RoiTracker tracker(config);
  tracker.update(0, {square_tag(3, 100, 100, 20)});
  tracker.update(10'000, {});
  ASSERT_TRUE(tracker.tracking());
  EXPECT_EQ(tracker.tracks()[0].missed_updates, 1);
  tracker.update(20'000, {});
  ASSERT_TRUE(tracker.tracking());
  EXPECT_EQ(tracker.predict(20'000, kFrame)->roi, cv::Rect(80, 80, 40, 40));
  tracker.update(30'000, {});
  EXPECT_FALSE(tracker.tracking());
  // Seen again while coasting: the miss count restarts.
  tracker.update(40'000, {square_tag(3, 100, 100, 20)});
  tracker.update(50'000, {});
  tracker.update(60'000, {square_tag(3, 100, 100, 20)});
  EXPECT_EQ(tracker.tracks()[0].missed_updates, 0);
}

TEST(RoiTracker, MissingIdsAreForgottenAndEmptyUpdateStopsTracking) {
  RoiTrackerConfig config = config_half_margin();
  config.max_missed_updates = 0;
  RoiTracker tracker(config);
  tracker.update(0, {square_tag(3, 100, 100, 20), square_tag(4, 300, 200, 20)});
  tracker.update(10'000, {square_tag(4, 300, 200, 20)});
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].last.id, 4);
  tracker.update(20'000, {});
  EXPECT_FALSE(tracker.tracking());
}

TEST(RoiTracker, OutOfOrderUpdateIsIgnored) {
  // An update at 50 ms after one at 100 ms must not change the track (nor give it a velocity).
  RoiTracker tracker(config_half_margin());
  tracker.update(100'000, {square_tag(3, 100, 100, 20)});
  tracker.update(50'000, {square_tag(3, 300, 300, 20)});
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_FLOAT_EQ(tracker.tracks()[0].last.centre_px.x, 100.0f);
  EXPECT_FALSE(tracker.tracks()[0].has_velocity);
}

TEST(RoiTracker, DuplicatesKeepTheMostConfidentAndTracksAreBounded) {
  RoiTrackerConfig config = config_half_margin();
  config.max_tracks = 2;
  RoiTracker tracker(config);
  // id 1 twice (margins 10 and 90), ids 2 (margin 20) and 3 (margin 30): keep id 1 (90) and id 3 (30).
  tracker.update(0, {square_tag(1, 100, 100, 20, 10), square_tag(1, 200, 100, 20, 90), square_tag(2, 300, 100, 20, 20),
                     square_tag(3, 400, 100, 20, 30)});
  ASSERT_EQ(tracker.tracks().size(), 2u);
  std::vector<int> ids;
  for (const auto& t : tracker.tracks()) ids.push_back(t.last.id);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<int>{1, 3}));
  for (const auto& t : tracker.tracks()) {
    if (t.last.id == 1) {
      EXPECT_FLOAT_EQ(t.last.centre_px.x, 200.0f);
    }
  }
}

TEST(RoiTracker, ResetForgetsEverything) {
  RoiTracker tracker(config_half_margin());
  tracker.update(0, {square_tag(3, 100, 100, 20)});
  tracker.reset();
  EXPECT_FALSE(tracker.tracking());
  // After a reset an earlier capture time is accepted again.
  tracker.update(-5, {square_tag(3, 100, 100, 20)});
  EXPECT_TRUE(tracker.tracking());
}

TEST(RoiTracker, BadConfigIsRejected) {
  RoiTrackerConfig config;
  config.margin_fraction = -1.0f;
  EXPECT_THROW(RoiTracker{config}, std::invalid_argument);
  config = RoiTrackerConfig{};
  config.min_margin_px = -1;
  EXPECT_THROW(RoiTracker{config}, std::invalid_argument);
  config = RoiTrackerConfig{};
  config.max_age_us = 0;
  EXPECT_THROW(RoiTracker{config}, std::invalid_argument);
  config = RoiTrackerConfig{};
  config.max_tracks = 0;
  EXPECT_THROW(RoiTracker{config}, std::invalid_argument);
  config = RoiTrackerConfig{};
  config.max_missed_updates = -1;
  EXPECT_THROW(RoiTracker{config}, std::invalid_argument);
  config = RoiTrackerConfig{};
  config.max_jump_sizes = 0.0f;
  EXPECT_THROW(RoiTracker{config}, std::invalid_argument);
}

TEST(RoiTracker, ARestoredTrackerPredictsAndUpdatesAsTheOriginal) {
  // Centre 100 -> 110 px over 0.1 s (100 px/s): the original and a tracker restored from its state
  // predict the same window at 0.2 s and, after the same update, at 0.3 s; a tracker without the
  // state predicts nothing.
  RoiTracker original(config_half_margin());
  original.update(0, {square_tag(3, 100, 100, 20)});
  original.update(100'000, {square_tag(3, 110, 100, 20)});
  RoiTracker restored(config_half_margin());
  EXPECT_FALSE(restored.predict(200'000, kFrame).has_value());
  restored.restore(original.state());
  ASSERT_TRUE(restored.predict(200'000, kFrame).has_value());
  EXPECT_EQ(restored.predict(200'000, kFrame)->roi, original.predict(200'000, kFrame)->roi);
  original.update(200'000, {square_tag(3, 121, 101, 21)});
  restored.update(200'000, {square_tag(3, 121, 101, 21)});
  EXPECT_EQ(restored.predict(300'000, kFrame)->roi, original.predict(300'000, kFrame)->roi);
  EXPECT_EQ(restored.predict(300'000, kFrame)->ids, original.predict(300'000, kFrame)->ids);
  // The restored time of the last update still refuses an older one.
  RoiTracker late(config_half_margin());
  late.restore(original.state());
  late.update(150'000, {square_tag(3, 500, 400, 20)});
  EXPECT_EQ(late.predict(300'000, kFrame)->roi, original.predict(300'000, kFrame)->roi);
}

TEST(RoiTracker, ARestoredStateIsBoundedByMaxTracks) {
  RoiTrackerConfig wide = config_half_margin();
  wide.max_tracks = 3;
  RoiTracker three(wide);
  three.update(0, {square_tag(1, 100, 100, 20), square_tag(2, 200, 100, 20), square_tag(3, 300, 100, 20)});
  RoiTrackerConfig narrow = config_half_margin();
  narrow.max_tracks = 2;
  RoiTracker two(narrow);
  two.restore(three.state());
  EXPECT_EQ(two.tracks().size(), 2u);
}

}  // namespace
}  // namespace fogbot::server::vision
