// Linear-quadratic regulator for the balance law's state feedback (docs/sim.md): a discrete algebraic
// Riccati equation (DARE) solver, zero-order-hold discretisation, and the linearised wheeled inverted
// pendulum of the robot (masses, inertias and CoM height from RobotModel and the measured joints, eq. 1)
// with its gains. Pure: Eigen only, no clock.
#pragma once

#include <Eigen/Core>

#include "sim/kinematics.hpp"
#include "sim/robot_model.hpp"

namespace fogbot::sim {

/// Solves P = A' P A - A' P B (R + B' P B)^-1 B' P A + Q for the stabilising P (structure-preserving
/// doubling, quadratic convergence). Q symmetric >= 0, R symmetric > 0, (A, B) stabilisable.
/// Throws std::invalid_argument on mismatched sizes and std::runtime_error when it does not converge
/// or the result is not finite.
Eigen::MatrixXd solve_dare(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& q,
                           const Eigen::MatrixXd& r);

/// The discrete LQR gain K = (R + B' P B)^-1 B' P A for u = -K x, P from solve_dare.
Eigen::MatrixXd dlqr_gain(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& q,
                          const Eigen::MatrixXd& r);

/// Zero-order hold: x' = Ac x + Bc u held over dt_s becomes x+ = Ad x + Bd u (matrix exponential of
/// the augmented [Ac Bc; 0 0] by scaling and squaring of its Taylor series).
struct DiscreteSystem {
  Eigen::MatrixXd a;
  Eigen::MatrixXd b;
};
DiscreteSystem discretize_zoh(const Eigen::MatrixXd& ac, const Eigen::MatrixXd& bc, double dt_s);

/// The robot seen as a wheeled inverted pendulum in its sagittal plane: everything above the wheels as
/// one rigid body (the servo-held legs, chassis, arms and a held box) on two wheels.
struct PendulumModel {
  double body_mass_kg = 0.0;          ///< all but the wheels
  double com_distance_m = 0.0;        ///< body CoM to the wheel axle
  double body_inertia_kgm2 = 0.0;     ///< body pitch inertia about the axle
  double wheel_mass_kg = 0.0;         ///< both wheels
  double wheel_inertia_kgm2 = 0.0;    ///< both wheels about their axle
  double wheel_radius_m = 0.0;
};

/// The pendulum for the measured joints (eq. 1's bodies: the chassis box, thigh, shin and arm links
/// as rods), plus `payload_kg` as a point mass at `payload_m` (chassis frame; 0 for
/// none). Wheels are cylinders.
PendulumModel pendulum_model(const RobotModel& model, const JointAngles& joints, double payload_kg,
                             const Eigen::Vector3d& payload_m);

/// Linearised about upright and still, state x = (axle position, axle speed, lean, lean rate), input
/// u = total wheel torque (positive rolls forward, its reaction pitches the body back):
///   (M + m_w + I_w / r^2) x'' + M l theta''     = u / r
///   M l x''                  + I_b theta''      = M g l theta - u
/// with I_b the body's inertia about the axle. Returns (Ac 4x4, Bc 4x1).
DiscreteSystem pendulum_linear_model(const PendulumModel& p);

/// Weights of the quadratic cost sum x' Q x + u' R u, Q diagonal.
struct StateFeedbackWeights {
  double position = 0.0;   ///< per m^2 of position error
  double velocity = 0.0;   ///< per (m/s)^2
  double lean = 0.0;       ///< per rad^2
  double lean_rate = 0.0;  ///< per (rad/s)^2
  double torque = 1.0;     ///< per (N m)^2 of total wheel torque
  /// per (m s)^2 of the position error's integral (a fifth state, z' = position error); 0: no
  /// integral (its gain is then 0).
  double position_integral = 0.0;
};

/// Gains on (position error, speed error, lean, lean rate, position error integral).
using StateFeedbackGains = Eigen::Matrix<double, 1, 5>;

/// Discrete LQR gains (u = -K x, x as in pendulum_linear_model, plus the integral of the position
/// when its weight is positive) at the control period dt_s.
StateFeedbackGains pendulum_lqr_gains(const PendulumModel& p, const StateFeedbackWeights& w, double dt_s);

}  // namespace fogbot::sim
