// PickupController::step and its inputs allocate nothing after construction. This binary compiles the
// library sources itself with EIGEN_RUNTIME_NO_MALLOC, so Eigen asserts on any heap use while it is
// disallowed, and it counts global operator new for everything else.
#include <Eigen/Core>

#include <gtest/gtest.h>

#include "tests/common/allocation_counter.hpp"

#include "server/ibvs/pickup_controller.hpp"


namespace fogbot::server::ibvs {
namespace {

TEST(Allocation, StepAndInputsDoNotAllocate) {
  // 2000 periods through approach, align_height, grasp, back_off and lost (tag missing): zero
  // operator new calls and no Eigen heap allocation (Eigen would abort).
  PickupConfig config;
  config.max_retries = 100;
  PickupController controller(config, CameraModel{});
  controller.set_round_trip_us(300'000);
  int64_t now = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  const auto before = fogbot::test::allocations();
  controller.start(now);
  unsigned phases_seen = 0;
  for (int k = 0; k < 2000; ++k) {
    now += 200'000;
    controller.on_robot_motion(RobotMotion{now, 0.001 * k, 0, 0, 0.5});
    const bool visible = (k / 50) % 4 != 3;  // every fourth block of 10 s: tag gone
    const double size = k % 50 < 20 ? 120.0 : 192.0;
    controller.on_features(Features{visible, 319.5, 239.5, size, 7, now - 150'000, std::nullopt});
    controller.step(now);
    phases_seen |= 1u << static_cast<unsigned>(controller.status().phase);
    if (controller.status().phase == Phase::grasp && k % 7 == 0) controller.on_grasp_result(false, now);
  }
  const auto allocated = fogbot::test::allocations() - before;
  Eigen::internal::set_is_malloc_allowed(true);
  // Under ASan operator new is not counted, but Eigen still aborts on a heap allocation.
  if (fogbot::test::kCountingAllocations) {
    EXPECT_EQ(allocated, 0u);
  }
  EXPECT_EQ(controller.counters().steps, 2000u);
  for (Phase p : {Phase::approach, Phase::align_height, Phase::grasp, Phase::back_off, Phase::lost}) {
    EXPECT_TRUE(phases_seen & (1u << static_cast<unsigned>(p))) << to_string(p);
  }
}

}  // namespace
}  // namespace fogbot::server::ibvs
