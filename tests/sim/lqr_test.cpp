#include "sim/lqr.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "sim/balance_law.hpp"
#include "sim/kinematics.hpp"

namespace fogbot::sim {
namespace {

constexpr double kDt = 0.005;

double spectral_radius(const Eigen::MatrixXd& m) {
  const Eigen::VectorXcd eigenvalues = m.eigenvalues();
  double radius = 0.0;
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) radius = std::max(radius, std::abs(eigenvalues(i)));
  return radius;
}

JointAngles standing(double knee_rad) {
  JointAngles j;
  j.knee_rad = knee_rad;
  j.hip_rad = RobotModel::level_hip_rad(knee_rad);
  j.arms = {ArmAngles{-1.0, 0.15}, ArmAngles{-1.0, 0.15}};  // the idle pose
  return j;
}

TEST(Dare, ScalarKnownCase) {
  // x+ = x + u, q = r = 1: P = P - P^2 / (1 + P) + 1, i.e. P^2 = P + 1, P = golden ratio; K = P / (1 + P).
  const Eigen::MatrixXd one = Eigen::MatrixXd::Ones(1, 1);
  const double golden = (1.0 + std::sqrt(5.0)) / 2.0;
  EXPECT_NEAR(solve_dare(one, one, one, one)(0, 0), golden, 1e-10);
  EXPECT_NEAR(dlqr_gain(one, one, one, one)(0, 0), golden / (1.0 + golden), 1e-10);
  // An unstable scalar a = 2, b = q = r = 1: P = 4 P - 4 P^2 / (1 + P) + 1, i.e. P^2 - 4 P - 1 = 0,
  // P = 2 + sqrt(5); K = a P / (1 + P) = 1.618..., the closed loop 2 - K = 0.382 stable.
  const Eigen::MatrixXd two = 2.0 * one;
  EXPECT_NEAR(solve_dare(two, one, one, one)(0, 0), 2.0 + std::sqrt(5.0), 1e-9);
  EXPECT_NEAR(dlqr_gain(two, one, one, one)(0, 0), 2.0 * (2.0 + std::sqrt(5.0)) / (3.0 + std::sqrt(5.0)), 1e-9);
  // With q = 0 the unstable mode is not seen by the cost: the doubling finds P = 0, which does not
  // stabilise, and that is refused.
  EXPECT_THROW(solve_dare(two, one, Eigen::MatrixXd::Zero(1, 1), one), std::runtime_error);
}

TEST(Dare, DoubleIntegratorSatisfiesTheEquationAndStabilises) {
  const DiscreteSystem s = discretize_zoh((Eigen::MatrixXd(2, 2) << 0, 1, 0, 0).finished(),
                                          (Eigen::MatrixXd(2, 1) << 0, 1).finished(), 0.1);
  const Eigen::MatrixXd q = Eigen::Vector2d(1.0, 0.5).asDiagonal();
  const Eigen::MatrixXd r = Eigen::MatrixXd::Constant(1, 1, 0.2);
  const Eigen::MatrixXd p = solve_dare(s.a, s.b, q, r);
  const Eigen::MatrixXd residual = s.a.transpose() * p * s.a -
                                   s.a.transpose() * p * s.b * (r + s.b.transpose() * p * s.b).inverse() *
                                       s.b.transpose() * p * s.a +
                                   q - p;
  EXPECT_LT(residual.norm(), 1e-9 * p.norm());
  EXPECT_LT((p - p.transpose()).norm(), 1e-12);
  EXPECT_GT(p.eigenvalues().real().minCoeff(), 0.0);
  const Eigen::MatrixXd k = dlqr_gain(s.a, s.b, q, r);
  EXPECT_LT(spectral_radius(s.a - s.b * k), 1.0);
  EXPECT_GT(spectral_radius(s.a), 0.999);  // the open loop is not (a double integrator)
}

TEST(Dare, RejectsBadInput) {
  const Eigen::MatrixXd one = Eigen::MatrixXd::Ones(1, 1);
  EXPECT_THROW(solve_dare(Eigen::MatrixXd::Identity(2, 2), one, one, one), std::invalid_argument);
  EXPECT_THROW(solve_dare(one, one, one, Eigen::MatrixXd::Zero(1, 1)), std::invalid_argument);
  // Not stabilisable: an unstable mode the input does not reach.
  EXPECT_THROW(solve_dare(2.0 * one, Eigen::MatrixXd::Zero(1, 1), one, one), std::runtime_error);
}

TEST(Discretize, DoubleIntegratorExact) {
  const DiscreteSystem s = discretize_zoh((Eigen::MatrixXd(2, 2) << 0, 1, 0, 0).finished(),
                                          (Eigen::MatrixXd(2, 1) << 0, 1).finished(), 0.3);
  EXPECT_NEAR(s.a(0, 0), 1.0, 1e-14);
  EXPECT_NEAR(s.a(0, 1), 0.3, 1e-14);
  EXPECT_NEAR(s.a(1, 0), 0.0, 1e-14);
  EXPECT_NEAR(s.b(0, 0), 0.045, 1e-14);  // dt^2 / 2
  EXPECT_NEAR(s.b(1, 0), 0.3, 1e-14);
  // A decaying scalar: exp(-2 * 1.5) and (1 - exp(-3)) / 2, through the scaling and squaring.
  const DiscreteSystem d = discretize_zoh(Eigen::MatrixXd::Constant(1, 1, -2.0), Eigen::MatrixXd::Ones(1, 1), 1.5);
  EXPECT_NEAR(d.a(0, 0), std::exp(-3.0), 1e-12);
  EXPECT_NEAR(d.b(0, 0), (1.0 - std::exp(-3.0)) / 2.0, 1e-12);
}

TEST(PendulumModel, MassesAndCoMFromEquationOne) {
  const RobotModel m;
  const JointAngles j = standing(1.65);
  const PendulumModel p = pendulum_model(m, j, 0.0, Eigen::Vector3d::Zero());
  EXPECT_NEAR(p.body_mass_kg, m.total_mass_kg() - 2.0 * m.wheel_mass_kg, 1e-12);
  EXPECT_NEAR(p.wheel_mass_kg, 1.2, 1e-12);
  EXPECT_NEAR(p.wheel_inertia_kgm2, 2.0 * 0.5 * 0.6 * 0.01, 1e-12);
  // The body CoM is eq. (1)'s CoM with the wheels (at the axle) taken out.
  const CenterOfMass com = center_of_mass(m, j);
  const Eigen::Vector3d body = (com.mass_kg * com.com_m - 2.0 * m.wheel_mass_kg * com.axle_mid_m) / p.body_mass_kg;
  EXPECT_NEAR(p.com_distance_m, std::hypot(body.x() - com.axle_mid_m.x(), body.z() - com.axle_mid_m.z()), 1e-12);
  EXPECT_GT(p.body_inertia_kgm2, p.body_mass_kg * p.com_distance_m * p.com_distance_m);
  // Knees bent lower the CoM; a box held ahead adds its mass and moves the CoM.
  const PendulumModel low = pendulum_model(m, standing(2.6), 0.0, Eigen::Vector3d::Zero());
  EXPECT_LT(low.com_distance_m, p.com_distance_m - 0.1);
  const PendulumModel held = pendulum_model(m, j, 1.0, Eigen::Vector3d(0.6, 0.0, 0.0));
  EXPECT_NEAR(held.body_mass_kg, p.body_mass_kg + 1.0, 1e-12);
  EXPECT_NE(held.com_distance_m, p.com_distance_m);
}

TEST(PendulumModel, LinearModelIsAnUnstablePendulum) {
  const PendulumModel p = pendulum_model(RobotModel{}, standing(1.65), 0.0, Eigen::Vector3d::Zero());
  const DiscreteSystem c = pendulum_linear_model(p);
  // Falling forward accelerates the lean (A(3,2) > 0); a forward torque rolls the wheels forward and
  // pitches the body back.
  EXPECT_GT(c.a(3, 2), 0.0);
  EXPECT_GT(c.b(1, 0), 0.0);
  EXPECT_LT(c.b(3, 0), 0.0);
  // The open loop has a real eigenvalue near +sqrt(g / l_eff): unstable.
  EXPECT_GT(c.a.eigenvalues().real().maxCoeff(), 3.0);
  PendulumModel bad = p;
  bad.com_distance_m = 0.0;
  EXPECT_THROW(pendulum_linear_model(bad), std::invalid_argument);
}

// The closed loop of the linear model with the default gains (the integral of the position error
// as the controller keeps it): a stop from 0.4 m/s (set-point ramped down at 0.8 m/s^2) is at rest,
// |v| < 0.05 m/s, within 1.5 s and stays there, at every height of the knee range and with a held
// box; and a small constant disturbing torque (a slope) is held where the robot stood.
TEST(PendulumLqr, ClosedLoopComesToRestOverTheConfigurations) {
  const StateFeedbackWeights w = BalanceConfig{}.state_feedback;  // the defaults
  const RobotModel m;
  StateFeedbackGains previous = StateFeedbackGains::Zero();
  for (const double knee : {m.knee_min_rad, 1.65, m.knee_max_rad}) {
    for (const double box : {0.0, 1.0}) {
      const PendulumModel p = pendulum_model(m, standing(knee), box, Eigen::Vector3d(0.5, 0.0, -0.1));
      const StateFeedbackGains k = pendulum_lqr_gains(p, w, kDt);
      EXPECT_GT((k - previous).norm(), 0.1) << "gains follow the configuration";
      previous = k;
      const DiscreteSystem c = pendulum_linear_model(p);
      const DiscreteSystem d = discretize_zoh(c.a, c.b, kDt);
      const auto run = [&](double speed, double disturbance_nm, Eigen::Vector4d& x, double& z) {
        // Cruise at `speed` (the equilibrium), then the set-point ramps down; 7 s from the stop.
        // The position error and its integral as the controller keeps them: the error within
        // position_error_limit_m, integrated only while within it.
        const BalanceConfig defaults;
        x = Eigen::Vector4d(0.0, speed, 0.0, 0.0);
        z = 0.0;
        double setpoint = speed, e = 0.0, settled = -1.0, after = 0.0;
        for (int i = 1; i <= 1400; ++i) {
          setpoint = std::max(0.0, setpoint - 0.8 * kDt);
          Eigen::Matrix<double, 5, 1> error;
          error << e, x(1) - setpoint, x(2), x(3), z;
          const double u = std::clamp(-(k * error).value(), -24.0, 24.0);
          const double before = x(0);
          x = d.a * x + d.b * (u + disturbance_nm);
          const double unclamped = e + (x(0) - before) - setpoint * kDt;
          e = std::clamp(unclamped, -defaults.position_error_limit_m, defaults.position_error_limit_m);
          if (e == unclamped) {
            z = std::clamp(z + e * kDt, -defaults.position_integral_limit_ms, defaults.position_integral_limit_ms);
          }
          const double t = i * kDt;
          if (settled < 0.0 && setpoint == 0.0 && std::abs(x(1)) < 0.05) settled = t;
          else if (settled >= 0.0) after = std::max(after, std::abs(x(1)));
        }
        EXPECT_GT(settled, 0.0);
        EXPECT_LE(settled, 1.5) << "knee " << knee << " box " << box;
        EXPECT_LT(after, 0.05) << "knee " << knee << " box " << box;
      };
      Eigen::Vector4d x;
      double z = 0.0;
      run(0.4, 0.0, x, z);
      EXPECT_LT(std::abs(x(1)), 2e-3);
      // Standing still against 0.5 N m (a 0.04 rad slope for the 12.8 kg robot): the integral takes
      // it, the robot ends within 1 cm of where it stood, still. (1.0 N m pushes the error past its
      // limit, where the integral stops: the robot then creeps, docs/sim.md.)
      run(0.0, -0.5, x, z);
      EXPECT_LT(std::abs(x(0)), 0.01) << "knee " << knee << " box " << box;
      EXPECT_LT(std::abs(x(1)), 2e-3);
      EXPECT_GT(std::abs(z), 0.01);  // the integral holds it
    }
  }
  // Without the integral weight the fifth gain is 0 and the loop is the 4-state LQR.
  const StateFeedbackGains k4 =
      pendulum_lqr_gains(pendulum_model(m, standing(1.65), 0.0, Eigen::Vector3d::Zero()),
                         {100.0, 100.0, 400.0, 1.0, 0.1, 0.0}, kDt);
  EXPECT_EQ(k4(4), 0.0);
  EXPECT_LT(k4(2), -50.0);
}

}  // namespace
}  // namespace fogbot::sim
