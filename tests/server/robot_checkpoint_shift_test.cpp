// The pickup checkpoint's time shift: every absolute time moves by the reader's clock minus the
// writer's, and nothing else does; a session restored on a clock far ahead (or behind), fed the same
// inputs at the same instants of its own clock, does exactly what the original does.
#include "server/robot_checkpoint.hpp"

#include <cstdint>
#include <variant>

#include <gtest/gtest.h>

#include "tests/server/checkpoint_scenarios.hpp"

namespace fogbot::server {
namespace {

using namespace testing;

// About 3.9 years, and 11.6 days behind: far beyond every interval the controller measures.
constexpr std::int64_t kAheadUs = 123'456'789'012'345;
constexpr std::int64_t kBehindUs = -1'000'000'000'003;

TEST(RobotCheckpointShift, ASessionOnAnotherClockContinuesAsTheOriginalFedUnshiftedInputs) {
  for (const std::int64_t delta : {kAheadUs, kBehindUs}) {
    SCOPED_TRACE(delta);
    for (const CheckpointScenario& s : checkpoint_scenarios()) expect_resumes_alike(s, delta);
  }
}

// Moves back by delta_us exactly the fields shift_times is documented to move, checking that each
// moved; what is left must then be the original checkpoint, byte for byte.
void unshift_listed_fields(RobotCheckpoint& c, const RobotCheckpoint& original, std::int64_t delta_us) {
  const auto back = [&](std::int64_t& shifted, std::int64_t was, const char* field) {
    EXPECT_EQ(shifted, was + delta_us) << field;
    shifted -= delta_us;
  };
  PickupCheckpoint& p = c.pickup;
  const PickupCheckpoint& o = original.pickup;
  back(p.started_us, o.started_us, "session.started_us");
  if (p.final_status) back(p.final_status->until_us, o.final_status->until_us, "final.until_us");
  ibvs::PickupController::State& s = p.controller;
  const ibvs::PickupController::State& so = o.controller;
  back(s.start_us, so.start_us, "controller.start_us");
  back(s.newest_frame_capture_us, so.newest_frame_capture_us, "controller.newest_frame_capture_us");
  back(s.newest_arrived_capture_us, so.newest_arrived_capture_us, "controller.newest_arrived_capture_us");
  back(s.lost_since_us, so.lost_since_us, "controller.lost_since_us");
  for (std::size_t i = 0; i < s.pending_count; ++i) back(s.pending[i].capture_us, so.pending[i].capture_us, "pending");
  for (std::size_t i = 0; i < s.estimator.history.count; ++i) {
    back(s.estimator.history.samples[i].time_us, so.estimator.history.samples[i].time_us, "history");
  }
  for (std::size_t a = 0; a < 3; ++a) {
    if (s.estimator.tracker.axes[a].initialised) {
      back(s.estimator.tracker.axes[a].last_us, so.estimator.tracker.axes[a].last_us, "tracker.last_us");
    }
  }
  if (s.estimator.has_sighting) {
    back(s.estimator.last_sighting.capture_us, so.estimator.last_sighting.capture_us, "last_sighting");
  }
  back(s.grasp.grasp_since_us, so.grasp.grasp_since_us, "grasp.grasp_since_us");
  back(s.grasp.backoff_since_us, so.grasp.backoff_since_us, "grasp.backoff_since_us");
  using ibvs::TagSearch;
  if (auto* w = std::get_if<TagSearch::OcclusionWait>(&s.search)) {
    back(w->since_us, std::get<TagSearch::OcclusionWait>(so.search).since_us, "occlusion since_us");
  }
  if (auto* r = std::get_if<TagSearch::Reversing>(&s.search)) {
    back(r->search.since_us, std::get<TagSearch::Reversing>(so.search).search.since_us, "reversing since_us");
  }
  if (auto* w = std::get_if<TagSearch::Sweeping>(&s.search)) {
    const auto& was = std::get<TagSearch::Sweeping>(so.search);
    back(w->search.since_us, was.search.since_us, "sweeping since_us");
    back(w->leg_since_us, was.leg_since_us, "sweeping leg_since_us");
  }
  for (std::size_t i = 0; i < c.roi.tracker.tracks.size(); ++i) {
    back(c.roi.tracker.tracks[i].last_capture_us, original.roi.tracker.tracks[i].last_capture_us, "roi track");
  }
  if (c.roi.tracker.last_update_us) back(*c.roi.tracker.last_update_us, *original.roi.tracker.last_update_us, "roi");
}

TEST(RobotCheckpointShift, EveryTimeFieldMovesAndNothingElse) {
  // The largest checkpoint holds every time field once, each a different value; the search state
  // is tried in each alternative that holds a time.
  using ibvs::TagSearch;
  const RobotCheckpoint largest = largest_checkpoint();
  std::vector<TagSearch::State> searches = {largest.pickup.controller.search, TagSearch::OcclusionWait{1'000'013},
                                            TagSearch::Reversing{{1'000'014, 1.0}, {}}, TagSearch::Blind{}};
  for (const TagSearch::State& search : searches) {
    RobotCheckpoint original = largest;
    original.pickup.controller.search = search;
    RobotCheckpoint c = original;
    ASSERT_TRUE(shift_times(c, kAheadUs));
    EXPECT_NE(encode_checkpoint(c), encode_checkpoint(original));
    unshift_listed_fields(c, original, kAheadUs);
    EXPECT_EQ(encode_checkpoint(c), encode_checkpoint(original)) << "a field moved that is not a time";
  }
}

TEST(RobotCheckpointShift, NoneStaysNoneAndTheBoundIsKept) {
  // INT64_MIN means "no time" (nothing arrived since the start, lost before any sighting): it does
  // not move. An uninitialised tracker axis has no time either.
  RobotCheckpoint c = largest_checkpoint();
  c.pickup.controller.newest_arrived_capture_us = INT64_MIN;
  c.pickup.controller.lost_since_us = INT64_MIN;
  c.pickup.controller.estimator.tracker.axes[1] = {};
  ASSERT_TRUE(shift_times(c, kBehindUs));
  EXPECT_EQ(c.pickup.controller.newest_arrived_capture_us, INT64_MIN);
  EXPECT_EQ(c.pickup.controller.lost_since_us, INT64_MIN);
  EXPECT_EQ(c.pickup.controller.estimator.tracker.axes[1].last_us, 0);
  EXPECT_EQ(c.pickup.controller.start_us, 1'000'009 + kBehindUs);
  // A shift beyond +-2^60 us is refused and moves nothing.
  const RobotCheckpoint before = c;
  EXPECT_FALSE(shift_times(c, kMaxCheckpointShiftUs + 1));
  EXPECT_FALSE(shift_times(c, INT64_MIN));
  EXPECT_EQ(encode_checkpoint(c), encode_checkpoint(before));
}

}  // namespace
}  // namespace fogbot::server
