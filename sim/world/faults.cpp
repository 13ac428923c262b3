#include "sim/world/faults.hpp"

#include <cmath>
#include <numbers>

namespace fogbot::sim::world_internal {
namespace {

constexpr double kGravityMps2 = 9.81;
constexpr double kPushDurationS = 0.01;

}  // namespace

void Pushes::start(int64_t now_us, std::mt19937_64& rng) {
  if (config_.enabled) schedule_next(now_us, rng);
}

void Pushes::schedule_next(int64_t now_us, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> interval(config_.min_interval_s, config_.max_interval_s);
  next_push_us_ = now_us + static_cast<int64_t>(interval(rng) * 1e6);
}

bool Pushes::before_step(OdeScene& o, int64_t now_us, std::mt19937_64& rng) {
  bool started = false;
  if (next_push_us_ >= 0 && now_us >= next_push_us_) {
    std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
    const double a = angle(rng);
    started = push(config_.impulse_ns * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0), now_us);
    schedule_next(now_us, rng);
  }
  if (now_us < push_end_us_) dBodyAddForce(o.chassis, push_force_n_.x(), push_force_n_.y(), push_force_n_.z());
  return started;
}

bool Pushes::push(const Eigen::Vector3d& impulse_ns, int64_t now_us) {
  if (!impulse_ns.allFinite()) return false;
  push_force_n_ = impulse_ns / kPushDurationS;
  push_end_us_ = now_us + static_cast<int64_t>(kPushDurationS * 1e6);
  return true;
}

Eigen::Vector3d gravity_on_slope(double slope_rad) {
  return {-kGravityMps2 * std::sin(slope_rad), 0.0, -kGravityMps2 * std::cos(slope_rad)};
}

void add_box_mass(OdeScene& o, double mass_kg, double size_m) {
  o.box_mass_kg += mass_kg;
  dMass mass;
  dMassSetBoxTotal(&mass, o.box_mass_kg, size_m, size_m, size_m);
  const bool kinematic = dBodyIsKinematic(o.box) != 0;
  dBodySetMass(o.box, &mass);
  if (kinematic) dBodySetKinematic(o.box);
}

}  // namespace fogbot::sim::world_internal
