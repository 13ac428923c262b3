#include "server/ibvs/interaction.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace fogbot::server::ibvs {
namespace {

TEST(PointInteractionMatrix, MatchesThePaperEntriesByHand) {
  // x = 0.2, y = -0.1, Z = 2:
  // row 1: [-1/2, 0, 0.2/2, 0.2*-0.1, -(1+0.04), -0.1] = [-0.5, 0, 0.1, -0.02, -1.04, -0.1]
  // row 2: [0, -1/2, -0.1/2, 1+0.01, -(0.2*-0.1), -0.2] = [0, -0.5, -0.05, 1.01, 0.02, -0.2]
  const auto L = point_interaction_matrix(0.2, -0.1, 2.0);
  Eigen::Matrix<double, 2, 6> expected;
  expected << -0.5, 0, 0.1, -0.02, -1.04, -0.1, 0, -0.5, -0.05, 1.01, 0.02, -0.2;
  EXPECT_TRUE(L.isApprox(expected, 1e-12)) << L;
}

TEST(PointInteractionMatrix, PredictsTheMotionOfAProjectedPoint) {
  // Finite difference: a point P = (0.3, -0.2, 1.5) seen by a camera moving with twist v for 1 us moves
  // by P_dot = -v - w x P; its projection (X/Z, Y/Z) must change at L v.
  const Eigen::Vector3d P{0.3, -0.2, 1.5};
  CameraTwist v;
  v << 0.1, -0.05, 0.2, 0.03, -0.4, 0.07;
  const Eigen::Vector3d P_dot = -v.head<3>() - v.tail<3>().cross(P);
  const double h = 1e-6;
  const Eigen::Vector3d Q = P + h * P_dot;
  const Eigen::Vector2d numeric{(Q.x() / Q.z() - P.x() / P.z()) / h, (Q.y() / Q.z() - P.y() / P.z()) / h};
  const Eigen::Vector2d analytic = point_interaction_matrix(P.x() / P.z(), P.y() / P.z(), P.z()) * v;
  EXPECT_NEAR(numeric.x(), analytic.x(), 1e-5);
  EXPECT_NEAR(numeric.y(), analytic.y(), 1e-5);
}

TEST(DepthFeature, InteractionMatchesTheDepthRate) {
  // a_n = Z for a fronto-parallel tag; Z_dot = -v_z - Z y w_x + Z x w_y. For x = 0.1, y = 0.2, a_n = 2:
  // row = [0, 0, -1, -0.4, 0.2, 0]; with v_z = 0.5, w_x = 0.1, w_y = -0.3: -0.5 - 0.04 - 0.06 = -0.6.
  const auto row = depth_feature_interaction(0.1, 0.2, 2.0);
  CameraTwist v;
  v << 0, 0, 0.5, 0.1, -0.3, 0;
  EXPECT_NEAR((row * v)(0), -0.6, 1e-12);
}

TEST(PseudoInverse, EqualsTheNormalEquationsFormForFullColumnRank) {
  // Two points (a 4x6 stack) restricted to 3 columns is a tall full-rank 4x3 matrix, so
  // L+ = (L^T L)^-1 L^T (the paper's formula) must hold, and L+ L = I.
  Eigen::Matrix<double, 4, 6> stacked;
  stacked.topRows<2>() = point_interaction_matrix(0.1, 0.05, 1.2);
  stacked.bottomRows<2>() = point_interaction_matrix(-0.2, 0.15, 1.4);
  Eigen::MatrixXd L(4, 3);
  L.col(0) = stacked.col(1);
  L.col(1) = stacked.col(2);
  L.col(2) = stacked.col(4);
  const Eigen::MatrixXd normal = (L.transpose() * L).inverse() * L.transpose();
  const Eigen::MatrixXd pinv = pseudo_inverse(L);
  EXPECT_TRUE(pinv.isApprox(normal, 1e-10));
  EXPECT_TRUE((pinv * L).isApprox(Eigen::Matrix3d::Identity(), 1e-10));
}

TEST(PseudoInverse, HandlesAWideRankDeficientMatrix) {
  // A 2x6 interaction matrix has rank 2: L L+ = I (2x2) and the Penrose identity L L+ L = L.
  const Eigen::MatrixXd L = point_interaction_matrix(0.3, -0.2, 0.8);
  const Eigen::MatrixXd pinv = pseudo_inverse(L);
  EXPECT_TRUE((L * pinv).isApprox(Eigen::Matrix2d::Identity(), 1e-10));
  EXPECT_TRUE((L * pinv * L).isApprox(L, 1e-10));
}

TEST(CameraVelocity, IsMinusLambdaPinvTimesError) {
  // A single point at x = 0.1, y = 0, Z = 1 using only v_x: L = [-1; 0], L+ = [-1, 0].
  // e = (0.1, 0), lambda = 2: v = -2 * (-1 * 0.1) = 0.2 m/s to the right, which brings x back to 0
  // (x_dot = -v_x / Z = -0.2).
  Eigen::MatrixXd L(2, 6);
  L.setZero();
  L(0, 0) = -1.0;
  L(1, 1) = -1.0;
  const CameraTwist v = camera_velocity(L, Eigen::Vector2d{0.1, 0.0}, 2.0);
  EXPECT_NEAR(v(0), 0.2, 1e-12);
  EXPECT_NEAR(v(1), 0.0, 1e-12);
}

TEST(CameraVelocity, LiteralNegationOfTheCameraTwistDiverges) {
  // Integrate e_dot = L v for 1 s at lambda = 1 from x = 0.2, y = 0.1, Z = 1 (point stays at Z = 1 in the
  // linearisation). With v = v_c the error shrinks by e^-1 (to about 0.37 of its norm); with the literal
  // v = -v_c on the same twist it grows by about e (2.7x). So the paper's "v_s = -v_c" must be read as
  // the camera-to-robot frame change, which robot_velocity_from_camera implements.
  auto run = [](double sign) {
    Eigen::Vector2d e{0.2, 0.1};
    for (int k = 0; k < 1000; ++k) {
      const auto L = point_interaction_matrix(e.x(), e.y(), 1.0);
      const CameraTwist v = sign * camera_velocity(L, e, 1.0);
      e += 0.001 * (L * v);
    }
    return e.norm() / Eigen::Vector2d{0.2, 0.1}.norm();
  };
  EXPECT_NEAR(run(+1.0), std::exp(-1.0), 0.01);
  EXPECT_GT(run(-1.0), 2.5);
}

TEST(RobotMapping, SignsOfTheFrameChange) {
  // Camera twist (v_y = -0.1 i.e. up, v_z = 0.3, w_y = 0.5 i.e. turning right): robot linear 0.3,
  // yaw rate -0.5 (clockwise), height rate +0.1.
  CameraTwist v = CameraTwist::Zero();
  v(1) = -0.1;
  v(2) = 0.3;
  v(4) = 0.5;
  const RobotVelocity r = robot_velocity_from_camera(v);
  EXPECT_DOUBLE_EQ(r.linear_mps, 0.3);
  EXPECT_DOUBLE_EQ(r.yaw_rate_radps, -0.5);
  EXPECT_DOUBLE_EQ(r.height_rate_mps, 0.1);
  EXPECT_TRUE(camera_twist_from_robot(r).isApprox(v));
}

TEST(ServoVelocity, Phase1ByHand) {
  // Phase 1 at x = 0.1, a_n = Z = 1 m, desired x* = 0, Z* = 0.5 m, lambda = 1:
  // rows (x, a_n), cols (v_z, w_y): L_s = [[x/Z, -(1+x^2)], [-1, a_n x]] = [[0.1, -1.01], [-1, 0.1]].
  // wanted rate = -lambda e = (-0.1, -0.5). det = 0.01 - 1.01 = -1.
  // L_s^-1 = (1/det) [[0.1, 1.01], [1, 0.1]] = [[-0.1, -1.01], [-1, -0.1]].
  // v_z = -0.1*-0.1 + -1.01*-0.5 = 0.01 + 0.505 = 0.515; w_y = -1*-0.1 + -0.1*-0.5 = 0.1 + 0.05 = 0.15.
  // Robot: forward 0.515 m/s, yaw rate -0.15 rad/s (tag to the right: turn right), height 0.
  const RobotVelocity r =
      servo_velocity({0.1, 0.0, 1.0}, {0.0, 0.0, 0.5}, 1.0, ServoMode::centre_line_and_size);
  EXPECT_NEAR(r.linear_mps, 0.515, 1e-12);
  EXPECT_NEAR(r.yaw_rate_radps, -0.15, 1e-12);
  EXPECT_DOUBLE_EQ(r.height_rate_mps, 0.0);
}

TEST(ServoVelocity, FullModeHeightSign) {
  // Tag below the centre (y = 0.1, x = 0) at the grasp depth (a_n = Z* = 0.5), lambda = 1: only the
  // y row has an error. L_s (rows x, y, a_n; cols v_y, v_z, w_y) = [[0, 0, -1], [-2, 0.2, 0], [0, -1, 0]];
  // wanted = (0, -0.1, 0) -> w_y = 0, v_z = 0, v_y = 0.1 * 0.5 = 0.05 (camera down), so the height rate
  // is -0.05 m/s: the robot lowers itself toward the tag.
  const RobotVelocity r = servo_velocity({0.0, 0.1, 0.5}, {0.0, 0.0, 0.5}, 1.0, ServoMode::full);
  EXPECT_NEAR(r.height_rate_mps, -0.05, 1e-12);
  EXPECT_NEAR(r.linear_mps, 0.0, 1e-12);
  EXPECT_NEAR(r.yaw_rate_radps, 0.0, 1e-12);
}

TEST(ServoVelocity, FeedForwardFollowsARecedingTarget) {
  // At the goal (no error) a target receding at 0.2 m/s along the axis changes a_n at 0.2 m/s
  // (target_feature_rate = (0, 0, 0.2)); the law must drive forward at 0.2 m/s to cancel it.
  const ServoFeatures at_goal{0.0, 0.0, 0.5};
  const Eigen::Vector3d rate = target_feature_rate(at_goal, Eigen::Vector3d{0.0, 0.0, 0.2});
  EXPECT_TRUE(rate.isApprox(Eigen::Vector3d{0.0, 0.0, 0.2}));
  const RobotVelocity r = servo_velocity(at_goal, at_goal, 1.0, ServoMode::full, rate);
  EXPECT_NEAR(r.linear_mps, 0.2, 1e-12);
}

}  // namespace
}  // namespace fogbot::server::ibvs
