#include "server/ibvs/kalman.hpp"

#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace fogbot::server::ibvs {
namespace {

TEST(ConstantVelocityKalman, RejectsBadConfig) {
  EXPECT_THROW(ConstantVelocityKalman(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(ConstantVelocityKalman(1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(ConstantVelocityKalman(std::nan(""), 1.0), std::invalid_argument);
}

TEST(ConstantVelocityKalman, LearnsAConstantVelocityAndPredictsAhead) {
  // Position 1 + 0.3 t measured at 5 Hz with 1 cm noise for 6 s, acceleration noise 0.05 m/s^2 (tracking
  // index 0.05 * 0.2^2 / 0.01 = 0.2, a smoothing filter); the velocity estimate must be 0.3 +- 0.03 m/s, and the prediction 0.5 s past the last measurement 1 + 0.3 * (5.8 + 0.5) = 2.89
  // within 3 cm (a lag-free estimate; holding the last measurement would be 0.15 m off).
  ConstantVelocityKalman kf(0.05, 1.0);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  int64_t t = 0;
  for (int k = 0; k < 30; ++k, t += 200'000) {
    ASSERT_TRUE(kf.update(t, 1.0 + 0.3 * static_cast<double>(t) * 1e-6 + noise(rng), 1e-4));
  }
  const int64_t last = t - 200'000;  // 5.8 s
  EXPECT_NEAR(kf.velocity_mps(), 0.3, 0.03);
  EXPECT_NEAR(kf.position_at(last + 500'000), 2.89, 0.03);
  EXPECT_EQ(kf.updates(), 30);
}

TEST(ConstantVelocityKalman, RefusesOutOfOrderAndNonFinite) {
  ConstantVelocityKalman kf(0.5, 0.5);
  ASSERT_TRUE(kf.update(1'000'000, 2.0, 1e-4));
  EXPECT_FALSE(kf.update(900'000, 2.1, 1e-4));  // older than the last update
  EXPECT_FALSE(kf.update(1'100'000, std::nan(""), 1e-4));
  EXPECT_FALSE(kf.update(1'100'000, 2.0, 0.0));  // variance must be > 0
  EXPECT_EQ(kf.updates(), 1);
  EXPECT_DOUBLE_EQ(kf.position_at(1'000'000), 2.0);
  kf.reset();
  EXPECT_FALSE(kf.initialised());
}

TEST(TargetTracker, ThreeAxesAndHorizontalSpeed) {
  // A point moving at (0.3, -0.4, 0) m/s: horizontal speed 0.5 m/s after 4 s of noiseless 5 Hz updates.
  TargetTracker tracker(0.5, 1.0);
  for (int k = 0; k < 20; ++k) {
    const double t = 0.2 * k;
    ASSERT_TRUE(tracker.update(static_cast<int64_t>(t * 1e6), Eigen::Vector3d{0.3 * t, -0.4 * t, 0.5},
                               Eigen::Vector3d::Constant(1e-6)));
  }
  EXPECT_NEAR(tracker.horizontal_speed_mps(), 0.5, 0.01);
  EXPECT_NEAR(tracker.velocity_mps().z(), 0.0, 1e-3);
  EXPECT_FALSE(tracker.update(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(1e-6)));
  EXPECT_FALSE(tracker.update(5'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()));
}

}  // namespace
}  // namespace fogbot::server::ibvs
