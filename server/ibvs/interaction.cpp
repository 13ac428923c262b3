#include "server/ibvs/interaction.hpp"

#include <array>
#include <cassert>

#include <Eigen/Dense>

namespace fogbot::server::ibvs {

Eigen::Matrix<double, 2, 6> point_interaction_matrix(double x, double y, double Z) {
  assert(Z > 0);
  Eigen::Matrix<double, 2, 6> L;
  L << -1.0 / Z, 0.0, x / Z, x * y, -(1.0 + x * x), y,  //
      0.0, -1.0 / Z, y / Z, 1.0 + y * y, -x * y, -x;
  return L;
}

Eigen::Matrix<double, 1, 6> depth_feature_interaction(double x, double y, double a_n) {
  Eigen::Matrix<double, 1, 6> L;
  L << 0.0, 0.0, -1.0, -a_n * y, a_n * x, 0.0;
  return L;
}

Eigen::MatrixXd pseudo_inverse(const Eigen::MatrixXd& matrix) {
  return matrix.completeOrthogonalDecomposition().pseudoInverse();
}

CameraTwist camera_velocity(const Eigen::MatrixXd& interaction, const Eigen::VectorXd& error,
                            double lambda_per_s) {
  assert(interaction.cols() == 6 && interaction.rows() == error.size());
  return -lambda_per_s * pseudo_inverse(interaction) * error;
}

RobotVelocity robot_velocity_from_camera(const CameraTwist& twist) {
  return RobotVelocity{twist(2), -twist(4), -twist(1)};
}

CameraTwist camera_twist_from_robot(const RobotVelocity& velocity) {
  CameraTwist twist = CameraTwist::Zero();
  twist(1) = -velocity.height_rate_mps;
  twist(2) = velocity.linear_mps;
  twist(4) = -velocity.yaw_rate_radps;
  return twist;
}

Eigen::Vector3d target_feature_rate(const ServoFeatures& current,
                                    const Eigen::Vector3d& target_velocity_camera_mps) {
  const Eigen::Vector3d& v = target_velocity_camera_mps;
  const double z = current.depth_m;
  assert(z > 0);
  return {(v.x() - current.x * v.z()) / z, (v.y() - current.y * v.z()) / z, v.z()};
}

namespace {

// The restricted law for N features and N DOFs with fixed-size matrices (no heap allocation):
// rows and cols pick the features of (x, y, a_n) and the DOFs of the twist.
template <int N>
CameraTwist restricted_law(const Eigen::Matrix<double, 3, 6>& L, const Eigen::Vector3d& wanted_rate,
                           const std::array<int, static_cast<size_t>(N)>& rows,
                           const std::array<int, static_cast<size_t>(N)>& cols) {
  Eigen::Matrix<double, N, N> Ls;
  Eigen::Matrix<double, N, 1> rate;
  for (size_t r = 0; r < rows.size(); ++r) {
    rate(static_cast<int>(r)) = wanted_rate(rows[r]);
    for (size_t c = 0; c < cols.size(); ++c) Ls(static_cast<int>(r), static_cast<int>(c)) = L(rows[r], cols[c]);
  }
  const Eigen::Matrix<double, N, N> pinv =
      Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, N, N>>(Ls).pseudoInverse();
  const Eigen::Matrix<double, N, 1> v = pinv * rate;
  CameraTwist twist = CameraTwist::Zero();
  for (size_t c = 0; c < cols.size(); ++c) twist(cols[c]) = v(static_cast<int>(c));
  return twist;
}

}  // namespace

RobotVelocity servo_velocity(const ServoFeatures& current, const ServoFeatures& desired,
                             double lambda_per_s, ServoMode mode,
                             const Eigen::Vector3d& target_feature_rate_vec) {
  assert(current.depth_m > 0);
  // Full 3x6 interaction of (x, y, a_n); Z for the point rows is a_n (fronto-parallel tag).
  Eigen::Matrix<double, 3, 6> L;
  L.topRows<2>() = point_interaction_matrix(current.x, current.y, current.depth_m);
  L.row(2) = depth_feature_interaction(current.x, current.y, current.depth_m);
  const Eigen::Vector3d error{current.x - desired.x, current.y - desired.y,
                              current.depth_m - desired.depth_m};
  const Eigen::Vector3d wanted_rate = -lambda_per_s * error - target_feature_rate_vec;
  // Columns of the controllable DOFs in the twist: v_y (1), v_z (2), w_y (4).
  const CameraTwist twist =
      mode == ServoMode::full
          ? restricted_law<3>(L, wanted_rate, {0, 1, 2}, {1, 2, 4})
          : restricted_law<2>(L, wanted_rate, {0, 2}, {2, 4});  // phase 1: x and a_n; v_z and w_y
  return robot_velocity_from_camera(twist);
}

}  // namespace fogbot::server::ibvs
