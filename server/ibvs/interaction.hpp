#pragma once
// The paper's IBVS law (Tian et al., Sec. "Dynamic visual servoing"): e = s - s*, e_dot = L v_c,
// v_c = -lambda L+ e, with the point interaction matrix L and the Moore-Penrose pseudo-inverse L+,
// restricted to the three camera DOFs this robot controls, plus the depth feature a_n of ViSP's mobile
// base servo so that the depth gain is uniform over distance. docs/ibvs.md derives every sign.
#include <Eigen/Core>

namespace fogbot::server::ibvs {

/// A camera twist (v_x, v_y, v_z, w_x, w_y, w_z) in the camera frame (x right, y down, z forward).
using CameraTwist = Eigen::Matrix<double, 6, 1>;

/// The paper's point interaction matrix for normalised coordinates (x, y) at depth Z > 0:
///   [ -1/Z    0   x/Z    xy   -(1+x^2)   y ]
///   [   0   -1/Z  y/Z  1+y^2    -xy     -x ]
Eigen::Matrix<double, 2, 6> point_interaction_matrix(double x, double y, double Z);

/// Interaction row of the depth feature a_n = Z* sqrt(a*/a) (= Z for a fronto-parallel tag) of a tag
/// centred at (x, y): d(a_n)/dt = -v_z - a_n y w_x + a_n x w_y, i.e. [0, 0, -1, -a_n y, a_n x, 0].
Eigen::Matrix<double, 1, 6> depth_feature_interaction(double x, double y, double a_n);

/// Moore-Penrose pseudo-inverse through Eigen's complete orthogonal decomposition (handles rank loss).
Eigen::MatrixXd pseudo_inverse(const Eigen::MatrixXd& matrix);

/// The paper's law on the full twist: v_c = -lambda L+ e.
CameraTwist camera_velocity(const Eigen::MatrixXd& interaction, const Eigen::VectorXd& error,
                            double lambda_per_s);

/// The three velocities the robot can produce at the camera.
struct RobotVelocity {
  double linear_mps = 0;       // forward, camera +z
  double yaw_rate_radps = 0;   // counter-clockwise seen from above
  double height_rate_mps = 0;  // up
};

/// The camera-to-robot frame change, where the paper's "v_s = -v_c" sign flip lives for this robot:
/// linear = v_z, yaw rate = -w_y (camera y points down), height rate = -v_y. Other DOFs are dropped.
RobotVelocity robot_velocity_from_camera(const CameraTwist& twist);

/// The inverse map: the camera twist a robot velocity produces (v_y = -height, v_z = linear,
/// w_y = -yaw rate, others zero; the camera is on the yaw axis).
CameraTwist camera_twist_from_robot(const RobotVelocity& velocity);

/// The servo's feature vector: normalised centre (x, y) and depth feature a_n in metres.
struct ServoFeatures {
  double x = 0;
  double y = 0;
  double depth_m = 0;
};

/// Which features and DOFs the law uses.
enum class ServoMode : uint8_t {
  centre_line_and_size,  // phase 1: x and a_n with forward speed and yaw rate (2x2)
  full,                  // phase 2: x, y and a_n with forward speed, yaw rate and height rate (3x3)
};

/// The restricted law: v = L_s+ (-lambda e - e_dot_target), with L_s the rows of the used features and
/// the columns of the used DOFs (v_y, v_z, w_y), e = s - s*, and e_dot_target the rate at which the
/// target's own motion changes the features (zero for a static target; a feed-forward term).
/// In centre_line_and_size mode the height rate is zero.
RobotVelocity servo_velocity(const ServoFeatures& current, const ServoFeatures& desired,
                             double lambda_per_s, ServoMode mode,
                             const Eigen::Vector3d& target_feature_rate = Eigen::Vector3d::Zero());

/// The feature rate caused by the target moving with velocity (camera frame) V while the camera is
/// still: x_dot = (V_x - x V_z)/Z, y_dot = (V_y - y V_z)/Z, a_n_dot = V_z.
Eigen::Vector3d target_feature_rate(const ServoFeatures& current,
                                    const Eigen::Vector3d& target_velocity_camera_mps);

}  // namespace fogbot::server::ibvs
