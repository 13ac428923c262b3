#include "sim/world.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <mutex>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include <ode/ode.h>

#include "sim/kinematics.hpp"

namespace fogbot::sim {
namespace {

constexpr int64_t kPhysicsStepUs = 1000;  // 1 kHz
constexpr double kPhysicsStepS = 1e-3;
constexpr double kGravity = 9.81;
constexpr double kPushDurationS = 0.01;
constexpr int kMaxContacts = 8;
constexpr double kTableThicknessM = 0.04;
constexpr double kServoGainLeg = 20.0;   // 1/s: velocity = gain * position error
constexpr double kServoGainArm = 10.0;
constexpr double kLegServoMaxRadps = 4.0;
constexpr double kArmServoMaxRadps = 3.0;
constexpr double kLegServoMaxNm = 80.0;  // both legs together
constexpr double kArmServoMaxNm = 30.0;
constexpr double kWakeDistanceM = 0.45;  // hand or chassis surface to box centre

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("SceneConfig: " + message);
}

bool in_range(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

void init_ode_once() {
  static std::once_flag flag;
  std::call_once(flag, [] { dInitODE2(0); });
}

Eigen::Matrix3d rot_y(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

Eigen::Matrix3d body_rotation(dBodyID body) {
  const dReal* r = dBodyGetRotation(body);  // 3x4 row-major
  Eigen::Matrix3d m;
  m << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
  return m;
}

Eigen::Vector3d body_position(dBodyID body) {
  const dReal* p = dBodyGetPosition(body);
  return {p[0], p[1], p[2]};
}

Eigen::Vector3d body_velocity(dBodyID body) {
  const dReal* v = dBodyGetLinearVel(body);
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d body_angular_velocity(dBodyID body) {
  const dReal* w = dBodyGetAngularVel(body);
  return {w[0], w[1], w[2]};
}

void set_body_rotation(dBodyID body, const Eigen::Matrix3d& m) {
  dMatrix3 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[4 * i + j] = m(i, j);
    r[4 * i + 3] = 0.0;
  }
  dBodySetRotation(body, r);
}

void set_body_pose(dBodyID body, const Eigen::Vector3d& p, const Eigen::Matrix3d& r) {
  dBodySetPosition(body, p.x(), p.y(), p.z());
  set_body_rotation(body, r);
}

/// Rotation of `child` relative to `parent` about their common y axis.
double relative_angle_y(dBodyID parent, dBodyID child) {
  const Eigen::Matrix3d rel = body_rotation(parent).transpose() * body_rotation(child);
  return std::atan2(rel(0, 2), rel(0, 0));
}

double wrap_pi(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

}  // namespace

struct World::Ode {
  dWorldID world = nullptr;
  dJointGroupID contacts = nullptr;
  dBodyID chassis = nullptr, thigh = nullptr, shin = nullptr, box = nullptr;
  std::array<dBodyID, 2> wheel{}, arm{};
  dJointID hip = nullptr, knee = nullptr;
  std::array<dJointID, 2> wheel_joint{}, shoulder{}, grip{};
  dGeomID ground = nullptr, chassis_geom = nullptr, box_geom = nullptr, table_top = nullptr;
  std::array<dGeomID, 2> wheel_geom{}, hand_geom{};
  std::array<double, 2> wheel_angle_rad{}, wheel_raw_rad{};
  Eigen::Vector3d gravity{0.0, 0.0, -kGravity};
  Eigen::Vector3d last_sample_velocity = Eigen::Vector3d::Zero();
  bool have_sample_velocity = false;
  double floor_mu = 1.0;
  double box_mass_kg = 1.0;
  Eigen::Vector3d table_centre_m = Eigen::Vector3d::Zero();  // centre of the top surface
  double table_yaw_rad = 0.0;
  std::mt19937_64 rng{1};
  std::normal_distribution<double> normal{0.0, 1.0};
  // Per-step contact flags.
  bool box_on_floor_or_table = false;
  std::array<bool, 2> hand_touch{};
  bool chassis_on_floor = false;
  bool box_asleep = false;
  unsigned long ode_random_seed = 0;

  ~Ode() {
    for (dGeomID g : {ground, chassis_geom, box_geom, table_top, wheel_geom[0], wheel_geom[1],
                      hand_geom[0], hand_geom[1]}) {
      if (g != nullptr) dGeomDestroy(g);
    }
    if (contacts != nullptr) dJointGroupDestroy(contacts);
    if (world != nullptr) dWorldDestroy(world);  // destroys bodies and joints
  }

  ArmAngles arm_angles(size_t i) const {
    const Eigen::Matrix3d rel = body_rotation(chassis).transpose() * body_rotation(arm[i]);
    const Eigen::Vector3d d = rel.col(0);
    const double sign = i == 0 ? 1.0 : -1.0;
    return {std::atan2(-d.z(), d.x()), std::asin(std::clamp(sign * d.y(), -1.0, 1.0))};
  }
  double hip_angle() const { return relative_angle_y(chassis, thigh); }
  double knee_angle() const { return -relative_angle_y(thigh, shin); }

  /// Contacts between two geoms; returns how many were made.
  int collide(dGeomID a, dGeomID b, double mu) {
    std::array<dContactGeom, kMaxContacts> geoms{};
    const int n = dCollide(a, b, kMaxContacts, geoms.data(), sizeof(dContactGeom));
    for (int i = 0; i < n; ++i) {
      dContact contact{};
      contact.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
      contact.surface.mu = mu;
      contact.surface.soft_erp = 0.2;
      contact.surface.soft_cfm = 1e-5;
      contact.geom = geoms[static_cast<size_t>(i)];
      dJointID j = dJointCreateContact(world, contacts, &contact);
      dJointAttach(j, dGeomGetBody(a), dGeomGetBody(b));
    }
    return n;
  }
};

void SceneConfig::validate() const {
  require(std::isfinite(robot_start.x_m) && std::isfinite(robot_start.y_m) &&
              std::isfinite(robot_start.yaw_rad),
          "robot_start must be finite");
  const RobotModel& m = controller.model;
  require(in_range(start_height_m, m.min_height_m(), m.max_height_m()),
          "start_height_m must lie in the knee range's heights");
  require(box_position_m.allFinite() && std::isfinite(box_yaw_rad), "box pose must be finite");
  require(in_range(box_height_m, box_size_m / 2.0 + 0.05, 1.5), "box_height_m must be in (size/2+0.05, 1.5]");
  require(in_range(box_mass_kg, 0.05, 10.0), "box_mass_kg must be in [0.05, 10]");
  require(in_range(box_size_m, 0.1, 0.6), "box_size_m must be in [0.1, 0.6]");
  require(tag_id >= 0 && tag_id <= 586, "tag_id must be in [0, 586] (tag36h11)");
  require(in_range(tag_size_m, 0.01, box_size_m * 0.8), "tag_size_m must fit on the box face");
  if (box == BoxPlacement::carrier) carrier.validate();
  require(in_range(slope_rad, -0.35, 0.35), "slope_rad must be in [-0.35, 0.35]");
  require(in_range(floor_friction, 0.05, 5.0), "floor_friction must be in [0.05, 5]");
  require(in_range(imu.accel_noise_mps2, 0.0, 5.0) && in_range(imu.gyro_noise_radps, 0.0, 1.0),
          "IMU noise out of range");
  require(imu.accel_bias_mps2.allFinite() && imu.accel_bias_mps2.norm() <= 5.0 &&
              imu.gyro_bias_radps.allFinite() && imu.gyro_bias_radps.norm() <= 1.0,
          "IMU bias out of range");
  if (pushes.enabled) {
    require(in_range(pushes.impulse_ns, 0.0, 100.0), "pushes.impulse_ns must be in [0, 100]");
    require(in_range(pushes.min_interval_s, 0.1, 3600.0) &&
                in_range(pushes.max_interval_s, pushes.min_interval_s, 3600.0),
            "push intervals must satisfy 0.1 <= min <= max");
  }
  require(in_range(camera_rate_hz, 0.1, 120.0), "camera_rate_hz must be in [0.1, 120]");
  require(solver_iterations >= 5 && solver_iterations <= 200, "solver_iterations must be in [5, 200]");
  controller.validate();
}

World::World(const SceneConfig& config) : config_(config), controller_(config.controller) {
  config_.validate();
  init_ode_once();
  ode_ = std::make_unique<Ode>();
  Ode& o = *ode_;
  o.rng.seed(config_.seed);
  o.ode_random_seed = static_cast<unsigned long>(config_.seed);
  o.floor_mu = config_.floor_friction;
  o.box_mass_kg = config_.box_mass_kg;
  o.world = dWorldCreate();
  o.contacts = dJointGroupCreate(0);
  dWorldSetQuickStepNumIterations(o.world, config_.solver_iterations);
  dWorldSetERP(o.world, 0.2);
  dWorldSetCFM(o.world, 1e-6);
  dWorldSetAutoDisableFlag(o.world, 0);
  set_slope(config_.slope_rad);
  o.ground = dCreatePlane(nullptr, 0.0, 0.0, 1.0, 0.0);

  const RobotModel& m = config_.controller.model;
  const double knee0 = m.knee_for_height_rad(config_.start_height_m);
  const double hip0 = RobotModel::level_hip_rad(knee0);
  // Start balanced: pitch the whole robot about the axle so that its CoM (eq. 1 at the start
  // pose) stands straight above the wheel centres, with the axle at (x, y, wheel radius).
  JointAngles joints0;
  joints0.hip_rad = hip0;
  joints0.knee_rad = knee0;
  joints0.arms = {config_.controller.arms.idle, config_.controller.arms.idle};
  const CenterOfMass com0 = center_of_mass(m, joints0);
  const Eigen::Vector3d pendulum0 = com0.com_m - com0.axle_mid_m;
  const double pitch0 = std::atan2(-pendulum0.x(), pendulum0.z());
  const Eigen::Matrix3d rc = rot_z(config_.robot_start.yaw_rad) * rot_y(pitch0);
  const Eigen::Vector3d axle_world(config_.robot_start.x_m, config_.robot_start.y_m, m.wheel_radius_m);
  const Eigen::Vector3d pc = axle_world - rc * com0.axle_mid_m;
  const auto world_point = [&](const Eigen::Vector3d& local) -> Eigen::Vector3d {
    return pc + rc * local;
  };
  const Eigen::Vector3d axis_y = rc * Eigen::Vector3d::UnitY();

  dMass mass;
  // Chassis.
  o.chassis = dBodyCreate(o.world);
  dMassSetBoxTotal(&mass, m.chassis_mass_kg, m.chassis_size_x_m, m.chassis_size_y_m, m.chassis_size_z_m);
  dBodySetMass(o.chassis, &mass);
  set_body_pose(o.chassis, pc, rc);
  o.chassis_geom = dCreateBox(nullptr, m.chassis_size_x_m, m.chassis_size_y_m, m.chassis_size_z_m);
  dGeomSetBody(o.chassis_geom, o.chassis);

  // Legs: both thighs as one body, both shins as one body (they move together).
  const LegPoints leg = leg_points(m, Side::left, hip0, knee0);
  const Eigen::Vector3d hip_mid(0.0, 0.0, m.hip_z_m);
  const Eigen::Vector3d knee_mid(leg.knee_m.x(), 0.0, leg.knee_m.z());
  const Eigen::Vector3d axle_mid(leg.axle_m.x(), 0.0, leg.axle_m.z());
  o.thigh = dBodyCreate(o.world);
  dMassSetBoxTotal(&mass, 2.0 * m.thigh_mass_kg, m.thigh_length_m, m.wheelbase_m, 0.05);
  dBodySetMass(o.thigh, &mass);
  set_body_pose(o.thigh, world_point(0.5 * (hip_mid + knee_mid)), rc * rot_y(hip0));
  o.shin = dBodyCreate(o.world);
  dMassSetBoxTotal(&mass, 2.0 * m.shin_mass_kg, m.shin_length_m, m.wheelbase_m, 0.05);
  dBodySetMass(o.shin, &mass);
  set_body_pose(o.shin, world_point(0.5 * (knee_mid + axle_mid)), rc * rot_y(hip0 - knee0));

  o.hip = dJointCreateHinge(o.world, nullptr);
  dJointAttach(o.hip, o.thigh, o.chassis);
  const Eigen::Vector3d hip_w = world_point(hip_mid);
  dJointSetHingeAnchor(o.hip, hip_w.x(), hip_w.y(), hip_w.z());
  dJointSetHingeAxis(o.hip, axis_y.x(), axis_y.y(), axis_y.z());
  o.knee = dJointCreateHinge(o.world, nullptr);
  dJointAttach(o.knee, o.shin, o.thigh);
  const Eigen::Vector3d knee_w = world_point(knee_mid);
  dJointSetHingeAnchor(o.knee, knee_w.x(), knee_w.y(), knee_w.z());
  dJointSetHingeAxis(o.knee, axis_y.x(), axis_y.y(), axis_y.z());
  for (dJointID j : {o.hip, o.knee}) dJointSetHingeParam(j, dParamFMax, kLegServoMaxNm);

  // Wheels: spheres for contact (cheap and robust), cylinder inertia.
  for (size_t i = 0; i < 2; ++i) {
    const double y = (i == 0 ? 0.5 : -0.5) * m.wheelbase_m;
    const Eigen::Vector3d centre = world_point(axle_mid + Eigen::Vector3d(0.0, y, 0.0));
    o.wheel[i] = dBodyCreate(o.world);
    dMassSetCylinderTotal(&mass, m.wheel_mass_kg, 2, m.wheel_radius_m, 0.05);
    dBodySetMass(o.wheel[i], &mass);
    set_body_pose(o.wheel[i], centre, rc * rot_y(hip0 - knee0));
    o.wheel_geom[i] = dCreateSphere(nullptr, m.wheel_radius_m);
    dGeomSetBody(o.wheel_geom[i], o.wheel[i]);
    o.wheel_joint[i] = dJointCreateHinge(o.world, nullptr);
    dJointAttach(o.wheel_joint[i], o.wheel[i], o.shin);
    dJointSetHingeAnchor(o.wheel_joint[i], centre.x(), centre.y(), centre.z());
    dJointSetHingeAxis(o.wheel_joint[i], axis_y.x(), axis_y.y(), axis_y.z());
  }

  // Arms: one link each on a universal joint (axis 1: yaw, arm-fixed; axis 2: pitch, chassis-fixed),
  // built at the idle pose.
  const ArmAngles idle = config_.controller.arms.idle;
  for (size_t i = 0; i < 2; ++i) {
    const Side side = i == 0 ? Side::left : Side::right;
    const double sign = side_sign(side);
    const ArmPoints arm = arm_points(m, side, idle);
    const Eigen::Matrix3d ra = rc * rot_y(idle.pitch_rad) * rot_z(sign * idle.yaw_rad);
    o.arm[i] = dBodyCreate(o.world);
    dMassSetBoxTotal(&mass, m.arm_mass_kg, m.arm_length_m, 0.05, 0.05);
    dBodySetMass(o.arm[i], &mass);
    set_body_pose(o.arm[i], world_point(arm.com_m), ra);
    o.hand_geom[i] = dCreateSphere(nullptr, m.hand_radius_m);
    dGeomSetBody(o.hand_geom[i], o.arm[i]);
    dGeomSetOffsetPosition(o.hand_geom[i], 0.5 * m.arm_length_m, 0.0, 0.0);
    o.shoulder[i] = dJointCreateUniversal(o.world, nullptr);
    dJointAttach(o.shoulder[i], o.arm[i], o.chassis);
    const Eigen::Vector3d anchor = world_point(arm.shoulder_m);
    const Eigen::Vector3d yaw_axis = sign * (ra * Eigen::Vector3d::UnitZ());
    dJointSetUniversalAnchor(o.shoulder[i], anchor.x(), anchor.y(), anchor.z());
    dJointSetUniversalAxis1(o.shoulder[i], yaw_axis.x(), yaw_axis.y(), yaw_axis.z());
    dJointSetUniversalAxis2(o.shoulder[i], axis_y.x(), axis_y.y(), axis_y.z());
    dJointSetUniversalParam(o.shoulder[i], dParamFMax, kArmServoMaxNm);
    dJointSetUniversalParam(o.shoulder[i], dParamFMax2, kArmServoMaxNm);
  }

  // Box, table, carrier.
  if (config_.box != BoxPlacement::none) {
    const double s = config_.box_size_m;
    o.box = dBodyCreate(o.world);
    dMassSetBoxTotal(&mass, config_.box_mass_kg, s, s, s);
    dBodySetMass(o.box, &mass);
    o.box_geom = dCreateBox(nullptr, s, s, s);
    dGeomSetBody(o.box_geom, o.box);
    const Eigen::Matrix3d rb = rot_z(config_.box_yaw_rad);
    Eigen::Vector3d box_centre(config_.box_position_m.x(), config_.box_position_m.y(), s / 2.0);
    if (config_.box == BoxPlacement::table) {
      box_centre.z() = config_.box_height_m;
      o.box_asleep = true;  // resting exactly on the top: it sleeps until the robot comes near
      dBodyDisable(o.box);
      o.box_on_floor_or_table = true;
      const double table_height = config_.box_height_m - s / 2.0;
      o.table_yaw_rad = config_.box_yaw_rad;
      // The box's near face stands kBoxInset behind the table's near edge.
      const double offset = 0.40 - s / 2.0 - 0.05;
      o.table_centre_m = box_centre + rb * Eigen::Vector3d(offset, 0.0, 0.0);
      o.table_centre_m.z() = table_height;
      o.table_top = dCreateBox(nullptr, 0.80, 0.60, kTableThicknessM);
      dGeomSetPosition(o.table_top, o.table_centre_m.x(), o.table_centre_m.y(),
                       table_height - kTableThicknessM / 2.0);
      dMatrix3 r;
      dRFromAxisAndAngle(r, 0.0, 0.0, 1.0, o.table_yaw_rad);
      dGeomSetRotation(o.table_top, r);
    } else if (config_.box == BoxPlacement::carrier) {
      carrier_.emplace(config_.carrier, config_.seed ^ 0x9e3779b97f4a7c15ULL);
      box_centre = carrier_->box_position(0);
      dBodySetKinematic(o.box);
      carrier_holding_ = true;
      carrier_yaw_rad_ = config_.box_yaw_rad;
    }
    set_body_pose(o.box, box_centre, rb);
  }

  // Unwrapped wheel encoders start at zero.
  for (size_t i = 0; i < 2; ++i) o.wheel_raw_rad[i] = relative_angle_y(o.shin, o.wheel[i]);

  if (config_.camera) {
    CameraConfig camera = config_.camera_config;
    camera.seed = config_.seed;
    renderer_ = std::make_unique<CameraRenderer>(camera);
  }
  actuators_.knee_target_rad = knee0;
  actuators_.hip_target_rad = hip0;
  actuators_.arm_targets = {idle, idle};
  command_.height_m = config_.start_height_m;
  if (config_.pushes.enabled) schedule_next_push();
  last_reading_ = sensors();
}

World::~World() = default;

void World::set_command(const BalancerCommand& command) {
  // An arm action starts on a change of `arm` at a controller tick (200 Hz). A caller that sends an
  // action for one call and `none` on the next (fogbot-edge ticks at 200 Hz too, and a late tick is
  // followed by a quick one) could change it back before any controller tick saw it: the action
  // would be lost. So a new action is held until a controller tick has run with it.
  const bool hold = arm_unseen_ && command.arm == ArmAction::none;
  const ArmAction held = command_.arm;
  if (command.arm != ArmAction::none && command.arm != command_.arm) arm_unseen_ = true;
  command_ = command;
  if (hold) command_.arm = held;
}

void World::set_actuators(const ActuatorCommand& command) { actuators_ = command; }

void World::step(int64_t dt_us) {
  if (dt_us <= 0) return;
  time_us_ += dt_us;
  while (physics_time_us_ + kPhysicsStepUs <= time_us_) physics_step();
}

void World::schedule_next_push() {
  std::uniform_real_distribution<double> interval(config_.pushes.min_interval_s,
                                                  config_.pushes.max_interval_s);
  next_push_us_ = physics_time_us_ + static_cast<int64_t>(interval(ode_->rng) * 1e6);
}

void World::push(const Eigen::Vector3d& impulse_ns) {
  if (!impulse_ns.allFinite()) return;
  push_force_n_ = impulse_ns / kPushDurationS;
  push_end_us_ = physics_time_us_ + static_cast<int64_t>(kPushDurationS * 1e6);
  ++counters_.pushes;
}

void World::set_floor_friction(double mu) {
  if (in_range(mu, 0.05, 5.0)) ode_->floor_mu = mu;
}

void World::set_slope(double slope_rad) {
  if (!in_range(slope_rad, -0.35, 0.35)) return;
  // A floor rising towards +x: gravity gains a component towards -x.
  ode_->gravity = {-kGravity * std::sin(slope_rad), 0.0, -kGravity * std::cos(slope_rad)};
  dWorldSetGravity(ode_->world, ode_->gravity.x(), ode_->gravity.y(), ode_->gravity.z());
}

void World::add_box_mass(double mass_kg) {
  Ode& o = *ode_;
  if (o.box == nullptr || !in_range(mass_kg, 0.0, 10.0)) return;
  o.box_mass_kg += mass_kg;
  dMass mass;
  const double s = config_.box_size_m;
  dMassSetBoxTotal(&mass, o.box_mass_kg, s, s, s);
  const bool kinematic = dBodyIsKinematic(o.box) != 0;
  dBodySetMass(o.box, &mass);
  if (kinematic) dBodySetKinematic(o.box);
}

void World::set_imu_bias(const Eigen::Vector3d& accel_bias_mps2,
                         const Eigen::Vector3d& gyro_bias_radps) {
  if (!accel_bias_mps2.allFinite() || !gyro_bias_radps.allFinite()) return;
  config_.imu.accel_bias_mps2 = accel_bias_mps2;
  config_.imu.gyro_bias_radps = gyro_bias_radps;
}

SensorReading World::sensors() const {
  const Ode& o = *ode_;
  SensorReading r = last_reading_;
  r.time_us = physics_time_us_;
  r.joints.hip_rad = o.hip_angle();
  r.joints.knee_rad = o.knee_angle();
  r.joints.arms = {o.arm_angles(0), o.arm_angles(1)};
  const Eigen::Vector3d axis = body_rotation(o.shin).col(1);
  for (size_t i = 0; i < 2; ++i) {
    r.wheel_angle_rad[i] = o.wheel_angle_rad[i];
    r.wheel_rate_radps[i] =
        axis.dot(body_angular_velocity(o.wheel[i]) - body_angular_velocity(o.shin));
  }
  return r;
}

void World::control_tick() {
  Ode& o = *ode_;
  SensorReading reading = sensors();
  const Eigen::Matrix3d rc = body_rotation(o.chassis);
  const Eigen::Vector3d velocity = body_velocity(o.chassis);
  const double dt = config_.controller.period_s;
  const Eigen::Vector3d acceleration =
      o.have_sample_velocity ? Eigen::Vector3d((velocity - o.last_sample_velocity) / dt)
                             : Eigen::Vector3d::Zero();
  o.last_sample_velocity = velocity;
  o.have_sample_velocity = true;
  const auto noise = [&o](double sigma) {
    return Eigen::Vector3d(sigma * o.normal(o.rng), sigma * o.normal(o.rng), sigma * o.normal(o.rng));
  };
  reading.accel_mps2 = rc.transpose() * (acceleration - o.gravity) + config_.imu.accel_bias_mps2 +
                       noise(config_.imu.accel_noise_mps2);
  reading.gyro_radps = rc.transpose() * body_angular_velocity(o.chassis) +
                       config_.imu.gyro_bias_radps + noise(config_.imu.gyro_noise_radps);
  last_reading_ = reading;
  ++counters_.control_ticks;
  if (config_.internal_controller) {
    actuators_ = controller_.update(reading, command_);
    arm_unseen_ = false;
    const ArmPhase phase = controller_.state().arm;
    if (!grasp_committed_ && (phase == ArmPhase::moving || phase == ArmPhase::closing)) {
      grasp_committed_ = true;
      if (carrier_) carrier_->on_grasp_committed(carrier_time_us_);
    }
    if (phase == ArmPhase::idle) grasp_committed_ = false;
  }
}

void World::update_attachment(bool left_touch, bool right_touch) {
  Ode& o = *ode_;
  if (o.box == nullptr) return;
  const std::array<ArmAngles, 2> measured = {o.arm_angles(0), o.arm_angles(1)};
  const bool attached = o.grip[0] != nullptr;
  if (!attached) {
    // The aid engages only when both hands touch the box and both squeeze (target inside).
    const bool squeezing = actuators_.arm_targets[0].yaw_rad < measured[0].yaw_rad - 0.005 &&
                           actuators_.arm_targets[1].yaw_rad < measured[1].yaw_rad - 0.005;
    if (left_touch && right_touch && squeezing) {
      for (size_t i = 0; i < 2; ++i) {
        o.grip[i] = dJointCreateFixed(o.world, nullptr);
        dJointAttach(o.grip[i], o.arm[i], o.box);
        dJointSetFixed(o.grip[i]);
      }
      attach_time_us_ = physics_time_us_;
      ++counters_.attachments;
    }
    return;
  }
  // Opening either hand (target outside the held pose) lets go.
  const bool opening = actuators_.arm_targets[0].yaw_rad > measured[0].yaw_rad + 0.01 ||
                       actuators_.arm_targets[1].yaw_rad > measured[1].yaw_rad + 0.01;
  if (opening) {
    for (auto& g : o.grip) {
      dJointDestroy(g);
      g = nullptr;
    }
    attach_time_us_ = -1;
    ++counters_.detachments;
  }
}

void World::physics_step() {
  Ode& o = *ode_;
  if (physics_time_us_ >= next_control_us_) {
    control_tick();
    next_control_us_ += static_cast<int64_t>(std::llround(config_.controller.period_s * 1e6));
  }
  // Wheels: torque. Knees, hips, arms: position servos (velocity motors, > 1 kHz like HEBI's).
  for (size_t i = 0; i < 2; ++i) dJointAddHingeTorque(o.wheel_joint[i], actuators_.wheel_torque_nm[i]);
  const auto leg_velocity = [](double target, double current) {
    return std::clamp(kServoGainLeg * (target - current), -kLegServoMaxRadps, kLegServoMaxRadps);
  };
  dJointSetHingeParam(o.hip, dParamVel, leg_velocity(actuators_.hip_target_rad, o.hip_angle()));
  // The knee hinge measures shin-relative-to-thigh about +y, which is minus the knee angle.
  dJointSetHingeParam(o.knee, dParamVel, -leg_velocity(actuators_.knee_target_rad, o.knee_angle()));
  for (size_t i = 0; i < 2; ++i) {
    const ArmAngles now = o.arm_angles(i);
    const ArmAngles& target = actuators_.arm_targets[i];
    const auto arm_velocity = [](double t, double c) {
      return std::clamp(kServoGainArm * (t - c), -kArmServoMaxRadps, kArmServoMaxRadps);
    };
    dJointSetUniversalParam(o.shoulder[i], dParamVel, arm_velocity(target.yaw_rad, now.yaw_rad));
    dJointSetUniversalParam(o.shoulder[i], dParamVel2, arm_velocity(target.pitch_rad, now.pitch_rad));
  }
  // Pushes.
  if (next_push_us_ >= 0 && physics_time_us_ >= next_push_us_) {
    std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
    const double a = angle(o.rng);
    push(config_.pushes.impulse_ns * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0));
    schedule_next_push();
  }
  if (physics_time_us_ < push_end_us_) {
    dBodyAddForce(o.chassis, push_force_n_.x(), push_force_n_.y(), push_force_n_.z());
  }
  // Carrier: the box follows the carrier's hands kinematically.
  if (carrier_holding_ && o.box != nullptr) {
    const Eigen::Vector3d now = carrier_->box_position(carrier_time_us_);
    Eigen::Vector3d next = carrier_->box_position(carrier_time_us_ + kPhysicsStepUs);
    // Where the person sees the robot: its axle midpoint (SceneConfig::robot_start's point).
    const Eigen::Vector3d axle = 0.5 * (body_position(o.wheel[0]) + body_position(o.wheel[1]));
    bool blocked = false;
    if (config_.carrier.keep_clear_m > 0.0) {
      const double d_now = (now - axle).head<2>().norm();
      const double d_next = (next - axle).head<2>().norm();
      blocked = d_next < config_.carrier.keep_clear_m && d_next < d_now;
    }
    if (blocked) {
      next = now;  // stands and waits for the robot to make room
    } else {
      carrier_time_us_ += kPhysicsStepUs;
    }
    const Eigen::Vector3d velocity = (next - now) / kPhysicsStepS;
    dBodySetPosition(o.box, now.x(), now.y(), now.z());
    dBodySetLinearVel(o.box, velocity.x(), velocity.y(), velocity.z());
    // The person turns the tag face (the box's -x face) toward the robot, rate-limited.
    double yaw_rate = 0.0;
    if (config_.carrier.face_robot_radps > 0.0) {
      const double wanted = std::atan2(now.y() - axle.y(), now.x() - axle.x());
      const double error = std::remainder(wanted - carrier_yaw_rad_, 2.0 * std::numbers::pi);
      const double limit = config_.carrier.face_robot_radps * kPhysicsStepS;
      const double turn = std::clamp(error, -limit, limit);
      carrier_yaw_rad_ = std::remainder(carrier_yaw_rad_ + turn, 2.0 * std::numbers::pi);
      yaw_rate = turn / kPhysicsStepS;
    }
    dBodySetAngularVel(o.box, 0.0, 0.0, yaw_rate);
    set_body_rotation(o.box, rot_z(carrier_yaw_rad_));
    if (attach_time_us_ >= 0 &&
        physics_time_us_ - attach_time_us_ >=
            static_cast<int64_t>(config_.carrier.release_after_attach_s * 1e6)) {
      dBodySetDynamic(o.box);
      carrier_holding_ = false;
    }
  }
  // Collisions: only the pairs that matter.
  o.chassis_on_floor = false;
  const bool was_on_support = o.box_on_floor_or_table;
  o.box_on_floor_or_table = false;
  o.hand_touch = {false, false};
  for (size_t i = 0; i < 2; ++i) o.collide(o.wheel_geom[i], o.ground, o.floor_mu);
  o.chassis_on_floor = o.collide(o.chassis_geom, o.ground, o.floor_mu) > 0;
  if (o.table_top != nullptr) o.collide(o.chassis_geom, o.table_top, 0.5);
  // A box resting on its support with nothing of the robot near it sleeps (no contacts, no
  // solver rows): it is the largest cost of a step otherwise. Anything within kWakeDistanceM wakes it.
  if (o.box != nullptr && !carrier_holding_) {
    const Eigen::Vector3d box_centre = body_position(o.box);
    double nearest = (body_position(o.chassis) - box_centre).norm() - 0.3;
    for (size_t i = 0; i < 2; ++i) {
      const Eigen::Vector3d hand = body_rotation(o.arm[i]) *
                                       Eigen::Vector3d(0.5 * config_.controller.model.arm_length_m, 0.0, 0.0) +
                                   body_position(o.arm[i]);
      nearest = std::min(nearest, (hand - box_centre).norm());
    }
    const bool resting = was_on_support && body_velocity(o.box).norm() < 1e-3 &&
                         body_angular_velocity(o.box).norm() < 1e-2;
    if (o.box_asleep && nearest < kWakeDistanceM) {
      dBodyEnable(o.box);
      o.box_asleep = false;
    } else if (!o.box_asleep && resting && nearest > kWakeDistanceM + 0.05 && o.grip[0] == nullptr &&
               physics_time_us_ > 100'000) {
      dBodySetLinearVel(o.box, 0.0, 0.0, 0.0);
      dBodySetAngularVel(o.box, 0.0, 0.0, 0.0);
      dBodyDisable(o.box);
      o.box_asleep = true;
    }
  }
  if (o.box != nullptr && o.box_asleep) {
    o.box_on_floor_or_table = true;  // asleep only while resting on its support
  } else if (o.box != nullptr) {
    o.collide(o.chassis_geom, o.box_geom, 0.5);
    bool support = o.collide(o.box_geom, o.ground, o.floor_mu) > 0;
    if (o.table_top != nullptr) support = (o.collide(o.box_geom, o.table_top, 0.6) > 0) || support;
    o.box_on_floor_or_table = support;
    for (size_t i = 0; i < 2; ++i) {
      if (o.grip[i] == nullptr) o.hand_touch[i] = o.collide(o.hand_geom[i], o.box_geom, 1.0) > 0;
    }
  }
  if (o.table_top != nullptr) {
    for (size_t i = 0; i < 2; ++i) o.collide(o.hand_geom[i], o.table_top, 0.5);
  }
  // QuickStep reorders constraints with ODE's global random generator: give each world its own
  // sequence, so that worlds in one process do not perturb each other (determinism per seed).
  dRandSetSeed(o.ode_random_seed);
  dWorldQuickStep(o.world, kPhysicsStepS);
  o.ode_random_seed = dRandGetSeed();
  dJointGroupEmpty(o.contacts);
  physics_time_us_ += kPhysicsStepUs;
  ++counters_.physics_steps;

  // Encoders: unwrap the wheel angles (at most ~0.02 rad per step at full speed).
  for (size_t i = 0; i < 2; ++i) {
    const double raw = relative_angle_y(o.shin, o.wheel[i]);
    o.wheel_angle_rad[i] += wrap_pi(raw - o.wheel_raw_rad[i]);
    o.wheel_raw_rad[i] = raw;
  }
  if (o.box != nullptr) {
    if (o.grip[0] == nullptr) {
      update_attachment(o.hand_touch[0], o.hand_touch[1]);
    } else {
      update_attachment(true, true);
    }
    box_on_support_ = o.box_on_floor_or_table || carrier_holding_;
    if (box_on_support_) {
      box_clear_s_ = 0.0;
    } else {
      box_clear_s_ += kPhysicsStepS;
      box_clear_max_s_ = std::max(box_clear_max_s_, box_clear_s_);
    }
  }
  if (o.chassis_on_floor) chassis_touched_floor_ = true;
}

RobotState World::state() const { return controller_.state(); }

GroundTruth World::truth() const {
  const Ode& o = *ode_;
  GroundTruth t;
  t.time_us = physics_time_us_;
  const Eigen::Matrix3d rc = body_rotation(o.chassis);
  t.chassis_position_m = body_position(o.chassis);
  t.chassis_orientation = Eigen::Quaterniond(rc);
  t.yaw_rad = std::atan2(rc(1, 0), rc(0, 0));
  t.pitch_rad = std::asin(std::clamp(-rc(2, 0), -1.0, 1.0));
  t.roll_rad = std::atan2(rc(2, 1), rc(2, 2));
  t.tilt_rad = std::acos(std::clamp(rc(2, 2), -1.0, 1.0));
  const Eigen::Vector3d heading(std::cos(t.yaw_rad), std::sin(t.yaw_rad), 0.0);
  const Eigen::Vector3d axle =
      0.5 * (body_position(o.wheel[0]) + body_position(o.wheel[1]));
  t.forward_speed_mps =
      heading.dot(0.5 * (body_velocity(o.wheel[0]) + body_velocity(o.wheel[1])));
  t.yaw_rate_radps = body_angular_velocity(o.chassis).z();
  // True CoM of the robot's bodies.
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  double total = 0.0;
  for (dBodyID b : {o.chassis, o.thigh, o.shin, o.wheel[0], o.wheel[1], o.arm[0], o.arm[1]}) {
    dMass mass;
    dBodyGetMass(b, &mass);
    weighted += mass.mass * body_position(b);
    total += mass.mass;
  }
  const Eigen::Vector3d pendulum = rc.transpose() * (weighted / total - axle);
  const Eigen::Vector3d up = rc.transpose() * (-o.gravity.normalized());
  t.true_lean_rad = signed_lean_rad(pendulum, up);
  t.hip_to_axle_m =
      (Eigen::Vector3d(0.0, 0.0, config_.controller.model.hip_z_m) - rc.transpose() * (axle - t.chassis_position_m)).z();
  if (o.box != nullptr) {
    t.box_present = true;
    t.box_position_m = body_position(o.box);
    t.box_orientation = Eigen::Quaterniond(body_rotation(o.box));
    t.box_attached = o.grip[0] != nullptr;
    t.box_on_support = box_on_support_;
    t.box_clear_of_support_s = box_clear_s_;
    t.box_clear_max_s = box_clear_max_s_;
    t.carrier_holding = carrier_holding_;
    if (carrier_) t.carrier_box_target_m = carrier_->box_position(carrier_time_us_);
  }
  t.fallen = t.tilt_rad > 1.0 || chassis_touched_floor_;
  t.pushes = counters_.pushes;
  return t;
}

Pose3 World::camera_pose() const {
  const Ode& o = *ode_;
  const RobotModel& m = config_.controller.model;
  Pose3 world_from_chassis;
  world_from_chassis.rotation = body_rotation(o.chassis);
  world_from_chassis.translation_m = body_position(o.chassis);
  Pose3 chassis_from_camera;
  chassis_from_camera.rotation = forward_left_up_from_optical();
  chassis_from_camera.translation_m = {m.camera_x_m, 0.0, m.camera_z_m};
  return world_from_chassis * chassis_from_camera;
}

SceneView World::scene_view() const {
  const Ode& o = *ode_;
  SceneView view;
  if (o.box != nullptr) {
    BoxView box;
    box.world_from_box.rotation = body_rotation(o.box);
    box.world_from_box.translation_m = body_position(o.box);
    box.size_m = Eigen::Vector3d::Constant(config_.box_size_m);
    box.tag_id = config_.tag_id;
    box.tag_size_m = config_.tag_size_m;
    view.box = box;
  }
  if (o.table_top != nullptr) {
    TableView table;
    table.world_from_table.rotation = rot_z(o.table_yaw_rad);
    table.world_from_table.translation_m = o.table_centre_m;
    table.size_m = {0.80, 0.60, o.table_centre_m.z()};
    table.top_thickness_m = kTableThicknessM;
    view.table = table;
  }
  if (carrier_) {
    // The person stands behind the box (on its +x side), facing the robot.
    PersonView person;
    const Eigen::Vector3d target = carrier_->box_position(carrier_time_us_);
    const Eigen::Matrix3d rb = rot_z(carrier_yaw_rad_);
    Eigen::Vector3d feet = target + rb * Eigen::Vector3d(0.40, 0.0, 0.0);
    feet.z() = 0.0;
    person.world_from_person.rotation = rot_z(carrier_yaw_rad_ + std::numbers::pi);
    person.world_from_person.translation_m = feet;
    view.person = person;
  }
  return view;
}

bool World::camera_due() const { return renderer_ != nullptr && time_us_ >= next_frame_us_; }

CameraFrame World::render() {
  if (renderer_ == nullptr) return CameraFrame{};
  CameraFrame frame = renderer_->capture(time_us_, camera_pose(), scene_view());
  ++counters_.frames_rendered;
  const auto period_us = static_cast<int64_t>(std::llround(1e6 / config_.camera_rate_hz));
  next_frame_us_ += period_us;
  if (next_frame_us_ <= time_us_) next_frame_us_ = time_us_ + period_us;
  return frame;
}

}  // namespace fogbot::sim
