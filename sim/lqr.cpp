#include "sim/lqr.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace fogbot::sim {
namespace {

constexpr double kGravity = 9.81;

// Inertia about the axle (pitch, the y axis) of a point mass at `r` from it in the sagittal plane.
double point_inertia(double mass_kg, const Eigen::Vector3d& r) {
  return mass_kg * (r.x() * r.x() + r.z() * r.z());
}

// A thin rod from `a` to `b`: its centre's point inertia plus m L^2 / 12 of the sagittal part.
double rod_inertia(double mass_kg, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& axle) {
  const Eigen::Vector3d d = b - a;
  return point_inertia(mass_kg, 0.5 * (a + b) - axle) + mass_kg * (d.x() * d.x() + d.z() * d.z()) / 12.0;
}

}  // namespace

Eigen::MatrixXd solve_dare(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& q,
                           const Eigen::MatrixXd& r) {
  const Eigen::Index n = a.rows();
  if (n == 0 || a.cols() != n || b.rows() != n || b.cols() == 0 || q.rows() != n || q.cols() != n ||
      r.rows() != b.cols() || r.cols() != b.cols()) {
    throw std::invalid_argument("solve_dare: matrix sizes do not match");
  }
  if (!a.allFinite() || !b.allFinite() || !q.allFinite() || !r.allFinite()) {
    throw std::invalid_argument("solve_dare: non-finite input");
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> r_lu(r);
  if (!r_lu.isInvertible()) throw std::invalid_argument("solve_dare: R is singular");
  // Structure-preserving doubling (SDA): A_k -> 0, H_k -> P, each step doubles the horizon.
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd ak = a;
  Eigen::MatrixXd gk = b * r_lu.solve(b.transpose());
  Eigen::MatrixXd hk = q;
  for (int iteration = 0; iteration < 100; ++iteration) {
    const Eigen::FullPivLU<Eigen::MatrixXd> w(identity + gk * hk);
    if (!w.isInvertible()) break;
    const Eigen::MatrixXd w_a = w.solve(ak);
    const Eigen::MatrixXd w_g = w.solve(gk);
    const Eigen::MatrixXd h_next = hk + ak.transpose() * hk * w_a;
    gk = gk + ak * w_g * ak.transpose();
    ak = ak * w_a;
    const double change = (h_next - hk).norm();
    hk = 0.5 * (h_next + h_next.transpose());
    if (!hk.allFinite() || !std::isfinite(change)) break;
    if (change <= 1e-12 * std::max(1.0, hk.norm())) {
      // Only the stabilising solution will do: A - B K must have its eigenvalues inside the unit circle.
      const Eigen::MatrixXd k = (r + b.transpose() * hk * b).fullPivLu().solve(b.transpose() * hk * a);
      const Eigen::VectorXcd poles = (a - b * k).eigenvalues();
      if (poles.cwiseAbs().maxCoeff() < 1.0) return hk;
      break;
    }
  }
  throw std::runtime_error("solve_dare: no stabilising solution found (is (A, B) stabilisable?)");
}

Eigen::MatrixXd dlqr_gain(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& q,
                          const Eigen::MatrixXd& r) {
  const Eigen::MatrixXd p = solve_dare(a, b, q, r);
  const Eigen::MatrixXd s = r + b.transpose() * p * b;
  return s.fullPivLu().solve(b.transpose() * p * a);
}

DiscreteSystem discretize_zoh(const Eigen::MatrixXd& ac, const Eigen::MatrixXd& bc, double dt_s) {
  const Eigen::Index n = ac.rows();
  const Eigen::Index m = bc.cols();
  if (ac.cols() != n || bc.rows() != n || !(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("discretize_zoh: bad sizes or period");
  }
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + m, n + m);
  augmented.topLeftCorner(n, n) = ac * dt_s;
  augmented.topRightCorner(n, m) = bc * dt_s;
  // exp(M) = exp(M / 2^s)^(2^s) with |M / 2^s| <= 0.5, the Taylor series to 12 terms there.
  int squarings = 0;
  const double norm = augmented.lpNorm<1>();
  while (norm / std::ldexp(1.0, squarings) > 0.5 && squarings < 60) ++squarings;
  const Eigen::MatrixXd scaled = augmented / std::ldexp(1.0, squarings);
  Eigen::MatrixXd term = Eigen::MatrixXd::Identity(n + m, n + m);
  Eigen::MatrixXd exponential = term;
  for (int k = 1; k <= 12; ++k) {
    term = term * scaled / static_cast<double>(k);
    exponential += term;
  }
  for (int i = 0; i < squarings; ++i) exponential = exponential * exponential;
  return {exponential.topLeftCorner(n, n), exponential.topRightCorner(n, m)};
}

PendulumModel pendulum_model(const RobotModel& model, const JointAngles& joints, double payload_kg,
                             const Eigen::Vector3d& payload_m) {
  Eigen::Vector3d axle = Eigen::Vector3d::Zero();
  double mass = model.chassis_mass_kg;
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();  // the chassis centre is the origin
  struct Rod {
    double mass_kg;
    Eigen::Vector3d a, b;
  };
  Rod rods[6];
  int rod_count = 0;
  for (const Side side : {Side::left, Side::right}) {
    const LegPoints leg = leg_points(model, side, joints.hip_rad, joints.knee_rad);
    axle += 0.5 * leg.axle_m;
    rods[rod_count++] = {model.thigh_mass_kg, leg.hip_m, leg.knee_m};
    rods[rod_count++] = {model.shin_mass_kg, leg.knee_m, leg.axle_m};
    const ArmPoints arm = arm_points(model, side, joints.arms[static_cast<size_t>(side)]);
    rods[rod_count++] = {arm.mass_kg, arm.shoulder_m, arm.hand_m};
  }
  for (const Rod& rod : rods) {
    weighted += rod.mass_kg * 0.5 * (rod.a + rod.b);
    mass += rod.mass_kg;
  }
  const double payload = std::max(0.0, payload_kg);
  weighted += payload * payload_m;
  mass += payload;

  PendulumModel p;
  p.body_mass_kg = mass;
  const Eigen::Vector3d com = weighted / mass - axle;
  p.com_distance_m = std::hypot(com.x(), com.z());
  p.body_inertia_kgm2 =
      point_inertia(model.chassis_mass_kg, -axle) +
      model.chassis_mass_kg *
          (model.chassis_size_x_m * model.chassis_size_x_m + model.chassis_size_z_m * model.chassis_size_z_m) /
          12.0 +
      point_inertia(payload, payload_m - axle);
  for (const Rod& rod : rods) p.body_inertia_kgm2 += rod_inertia(rod.mass_kg, rod.a, rod.b, axle);
  p.wheel_mass_kg = 2.0 * model.wheel_mass_kg;
  p.wheel_inertia_kgm2 = 2.0 * 0.5 * model.wheel_mass_kg * model.wheel_radius_m * model.wheel_radius_m;
  p.wheel_radius_m = model.wheel_radius_m;
  return p;
}

DiscreteSystem pendulum_linear_model(const PendulumModel& p) {
  if (!(p.body_mass_kg > 0.0) || !(p.com_distance_m > 0.0) || !(p.wheel_radius_m > 0.0) ||
      !(p.body_inertia_kgm2 >= p.body_mass_kg * p.com_distance_m * p.com_distance_m * 0.999)) {
    throw std::invalid_argument("pendulum_linear_model: masses, CoM distance, radius must be positive "
                                "and the inertia about the axle at least M l^2");
  }
  const double m = p.body_mass_kg;
  const double l = p.com_distance_m;
  const double r = p.wheel_radius_m;
  const double m_eff = m + p.wheel_mass_kg + p.wheel_inertia_kgm2 / (r * r);
  Eigen::Matrix2d mass_matrix;
  mass_matrix << m_eff, m * l, m * l, p.body_inertia_kgm2;
  const Eigen::Matrix2d inverse = mass_matrix.inverse();
  // Right-hand sides: (u / r, M g l theta - u).
  Eigen::MatrixXd ac = Eigen::MatrixXd::Zero(4, 4);
  Eigen::MatrixXd bc = Eigen::MatrixXd::Zero(4, 1);
  ac(0, 1) = 1.0;
  ac(2, 3) = 1.0;
  ac(1, 2) = inverse(0, 1) * m * kGravity * l;
  ac(3, 2) = inverse(1, 1) * m * kGravity * l;
  bc(1, 0) = inverse(0, 0) / r - inverse(0, 1);
  bc(3, 0) = inverse(1, 0) / r - inverse(1, 1);
  return {ac, bc};
}

StateFeedbackGains pendulum_lqr_gains(const PendulumModel& p, const StateFeedbackWeights& w, double dt_s) {
  const DiscreteSystem continuous = pendulum_linear_model(p);
  const bool integral = w.position_integral > 0.0;
  const Eigen::Index n = integral ? 5 : 4;
  Eigen::MatrixXd ac = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd bc = Eigen::MatrixXd::Zero(n, 1);
  ac.topLeftCorner(4, 4) = continuous.a;
  bc.topRows(4) = continuous.b;
  if (integral) ac(4, 0) = 1.0;  // z' = position error
  const DiscreteSystem discrete = discretize_zoh(ac, bc, dt_s);
  Eigen::VectorXd diagonal(n);
  diagonal.head(4) << w.position, w.velocity, w.lean, w.lean_rate;
  if (integral) diagonal(4) = w.position_integral;
  const Eigen::MatrixXd q = diagonal.asDiagonal();
  const Eigen::MatrixXd r = Eigen::MatrixXd::Constant(1, 1, w.torque);
  const Eigen::MatrixXd k = dlqr_gain(discrete.a, discrete.b, q, r);
  StateFeedbackGains gains = StateFeedbackGains::Zero();
  gains.head(n) = k.row(0);
  return gains;
}

}  // namespace fogbot::sim
