#include "sim/world/contacts.hpp"

#include <algorithm>

#include "sim/world/ode_math.hpp"

namespace fogbot::sim::world_internal {
namespace {

constexpr int kMaxContacts = 8;  // per pair of geoms
// Friction of the robot's parts with the table and the box, and of the box with the table and hands.
constexpr double kChassisTableMu = 0.5;
constexpr double kChassisBoxMu = 0.5;
constexpr double kHandTableMu = 0.5;
constexpr double kBoxTableMu = 0.6;
constexpr double kHandBoxMu = 1.0;
// The box wakes when a hand, or the chassis's surface, comes within this distance of its centre.
constexpr double kWakeDistanceM = 0.45;
// It falls asleep only farther than kWakeDistanceM + kSleepMarginM, so that it does not flicker.
constexpr double kSleepMarginM = 0.05;
// The chassis's surface, for the wake distance, is this far from its centre.
constexpr double kChassisReachM = 0.3;
// A box at rest: slower than these, on its support, since the last step.
constexpr double kRestingSpeedMps = 1e-3;
constexpr double kRestingRateRadps = 1e-2;
// No sleep before the scene has settled.
constexpr int64_t kSettleUs = 100'000;

/// Contacts between two geoms; returns how many were made.
int collide_pair(OdeScene& o, dGeomID a, dGeomID b, double mu) {
  std::array<dContactGeom, kMaxContacts> geoms{};
  const int n = dCollide(a, b, kMaxContacts, geoms.data(), sizeof(dContactGeom));
  for (int i = 0; i < n; ++i) {
    dContact contact{};
    contact.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    contact.surface.mu = mu;
    contact.surface.soft_erp = 0.2;
    contact.surface.soft_cfm = 1e-5;
    contact.geom = geoms[static_cast<size_t>(i)];
    dJointID j = dJointCreateContact(o.world, o.contacts, &contact);
    dJointAttach(j, dGeomGetBody(a), dGeomGetBody(b));
  }
  return n;
}

}  // namespace

Contacts::Contacts(double floor_friction, bool box_asleep)
    : floor_mu_(floor_friction), box_asleep_(box_asleep), box_on_support_(box_asleep) {}

ContactFlags Contacts::collide(OdeScene& o, double arm_length_m, bool carried, bool attached, int64_t now_us) {
  ContactFlags flags;
  const bool was_on_support = box_on_support_;
  for (size_t i = 0; i < 2; ++i) collide_pair(o, o.wheel_geom[i], o.ground, floor_mu_);
  flags.chassis_on_floor = collide_pair(o, o.chassis_geom, o.ground, floor_mu_) > 0;
  if (o.table_top != nullptr) collide_pair(o, o.chassis_geom, o.table_top, kChassisTableMu);
  if (o.box != nullptr && !carried) {
    const Eigen::Vector3d box_centre = body_position(o.box);
    double nearest = (body_position(o.chassis) - box_centre).norm() - kChassisReachM;
    for (size_t i = 0; i < 2; ++i) {
      nearest = std::min(nearest, (o.hand_position_m(i, arm_length_m) - box_centre).norm());
    }
    const bool resting = was_on_support && body_velocity(o.box).norm() < kRestingSpeedMps &&
                         body_angular_velocity(o.box).norm() < kRestingRateRadps;
    if (box_asleep_ && nearest < kWakeDistanceM) {
      dBodyEnable(o.box);
      box_asleep_ = false;
    } else if (!box_asleep_ && resting && nearest > kWakeDistanceM + kSleepMarginM && !attached &&
               now_us > kSettleUs) {
      dBodySetLinearVel(o.box, 0.0, 0.0, 0.0);
      dBodySetAngularVel(o.box, 0.0, 0.0, 0.0);
      dBodyDisable(o.box);
      box_asleep_ = true;
    }
  }
  if (o.box != nullptr && box_asleep_) {
    flags.box_on_support = true;  // asleep only while resting on its support
  } else if (o.box != nullptr) {
    collide_pair(o, o.chassis_geom, o.box_geom, kChassisBoxMu);
    bool support = collide_pair(o, o.box_geom, o.ground, floor_mu_) > 0;
    if (o.table_top != nullptr) support = (collide_pair(o, o.box_geom, o.table_top, kBoxTableMu) > 0) || support;
    flags.box_on_support = support;
    if (!attached) {
      for (size_t i = 0; i < 2; ++i) flags.hand_on_box[i] = collide_pair(o, o.hand_geom[i], o.box_geom, kHandBoxMu) > 0;
    }
  }
  if (o.table_top != nullptr) {
    for (size_t i = 0; i < 2; ++i) collide_pair(o, o.hand_geom[i], o.table_top, kHandTableMu);
  }
  if (o.second_box_geom != nullptr) {
    // The fixed second box and its table: solid to the chassis and the hands, never held.
    collide_pair(o, o.chassis_geom, o.second_table_top, kChassisTableMu);
    collide_pair(o, o.chassis_geom, o.second_box_geom, kChassisBoxMu);
    for (size_t i = 0; i < 2; ++i) {
      collide_pair(o, o.hand_geom[i], o.second_table_top, kHandTableMu);
      collide_pair(o, o.hand_geom[i], o.second_box_geom, kHandBoxMu);
    }
  }
  box_on_support_ = flags.box_on_support;
  return flags;
}

}  // namespace fogbot::sim::world_internal
