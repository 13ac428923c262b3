// PickupController::state() and restore(): a controller restored from another's snapshot under the same
// configuration continues bit for bit, on the same clock or, shifted, on another; the status texts
// come from their codes and the target size from the restoring controller's own configuration.
#include "server/ibvs/pickup_controller.hpp"

#include <cstdint>
#include <variant>

#include <gtest/gtest.h>

#include "tests/server/ibvs/pickup_rig.hpp"

namespace fogbot::server::ibvs {
namespace {

using testing::expect_found_again_alike;
using testing::lose_tag;
using testing::plain_config;
using testing::reach_grasp;
using testing::Rig;

TEST(PickupControllerState, ARestoredControllerContinuesExactlyAsTheOriginal) {
  Rig rig(plain_config());
  rig.start();
  lose_tag(rig, 600, 96);  // sweeping to the right
  ASSERT_TRUE(std::holds_alternative<TagSearch::Sweeping>(rig.controller.state().search));
  Rig restored(plain_config());
  restored.controller.restore(rig.controller.state());
  restored.now = rig.now;
  expect_found_again_alike(rig, restored);
}

TEST(PickupControllerState, AShiftedStateOnAClockFarAheadContinuesAlike) {
  // 10^14 us (3.2 years) ahead: every input the restored controller gets is 10^14 us later, and every
  // interval it measures is the same, so it does exactly what the original does.
  constexpr int64_t kAheadUs = 100'000'000'000'000;
  Rig rig(plain_config());
  rig.start();
  lose_tag(rig, 600, 96);
  PickupController::State state = rig.controller.state();
  shift_times(state, kAheadUs);
  EXPECT_EQ(state.start_us, rig.controller.state().start_us + kAheadUs);
  Rig restored(plain_config());
  restored.controller.restore(state);
  restored.now = rig.now + kAheadUs;
  expect_found_again_alike(rig, restored);
}

TEST(PickupControllerState, TextsComeFromTheCodesAndTheTargetSizeFromTheConfiguration) {
  Rig rig;
  rig.start();
  reach_grasp(rig);
  rig.tick(360, 239.5, 192);  // out of 2 x 10 px twice: the box moved, back off
  rig.tick(360, 239.5, 192);
  ASSERT_EQ(rig.controller.status().phase, Phase::back_off);
  PickupController::State state = rig.controller.state();
  ASSERT_EQ(state.status.last_failure_code, Reason::box_moved);
  state.status.reason = "not a static text";
  state.status.last_failure = "not a static text";
  PickupConfig other;
  other.target_size_px = 150;
  PickupController restored(other, CameraModel{});
  restored.restore(state);
  EXPECT_EQ(restored.status().reason, to_string(state.status.reason_code));  // the same static string
  EXPECT_EQ(restored.status().last_failure, to_string(Reason::box_moved));
  EXPECT_EQ(restored.status().phase, Phase::back_off);
  EXPECT_EQ(restored.status().retries, 1);
  EXPECT_EQ(restored.status().target_size_px, 150.0);
  // No failure yet: no text.
  state.status.last_failure_code.reset();
  restored.restore(state);
  EXPECT_STREQ(restored.status().last_failure, "");
}

}  // namespace
}  // namespace fogbot::server::ibvs
