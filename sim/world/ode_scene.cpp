#include "sim/world/ode_scene.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "sim/world/ode_math.hpp"

namespace fogbot::sim::world_internal {
namespace {

// Cross-section of the leg and arm links and width of the wheels, for their inertia only (the
// contacts are the chassis box and the wheel and hand spheres).
constexpr double kLinkThicknessM = 0.05;
constexpr double kWheelWidthM = 0.05;

void init_ode_once() {
  static std::once_flag flag;
  std::call_once(flag, [] { dInitODE2(0); });
}

}  // namespace

OdeScene::OdeScene(int solver_iterations) {
  init_ode_once();
  world = dWorldCreate();
  contacts = dJointGroupCreate(0);
  dWorldSetQuickStepNumIterations(world, solver_iterations);
  dWorldSetERP(world, 0.2);
  dWorldSetCFM(world, 1e-6);
  dWorldSetAutoDisableFlag(world, 0);
  ground = dCreatePlane(nullptr, 0.0, 0.0, 1.0, 0.0);
}

OdeScene::~OdeScene() {
  for (dGeomID g : {ground, chassis_geom, box_geom, table_top, wheel_geom[0], wheel_geom[1], hand_geom[0],
                    hand_geom[1], second_box_geom, second_table_top}) {
    if (g != nullptr) dGeomDestroy(g);
  }
  if (contacts != nullptr) dJointGroupDestroy(contacts);
  if (world != nullptr) dWorldDestroy(world);  // destroys bodies and joints
}

ArmAngles OdeScene::arm_angles(size_t i) const {
  const Eigen::Matrix3d rel = body_rotation(chassis).transpose() * body_rotation(arm[i]);
  const Eigen::Vector3d d = rel.col(0);
  const double sign = i == 0 ? 1.0 : -1.0;
  return {std::atan2(-d.z(), d.x()), std::asin(std::clamp(sign * d.y(), -1.0, 1.0))};
}

double OdeScene::hip_angle() const { return relative_angle_y(chassis, thigh); }

double OdeScene::knee_angle() const { return -relative_angle_y(thigh, shin); }

Eigen::Vector3d OdeScene::axle_midpoint_m() const {
  return 0.5 * (body_position(wheel[0]) + body_position(wheel[1]));
}

Eigen::Vector3d OdeScene::hand_position_m(size_t i, double arm_length_m) const {
  return body_rotation(arm[i]) * Eigen::Vector3d(0.5 * arm_length_m, 0.0, 0.0) + body_position(arm[i]);
}

void OdeScene::set_gravity(const Eigen::Vector3d& gravity) {
  gravity_mps2 = gravity;
  dWorldSetGravity(world, gravity.x(), gravity.y(), gravity.z());
}

void OdeScene::solve(double dt_s) {
  dRandSetSeed(ode_random_seed);
  dWorldQuickStep(world, dt_s);
  ode_random_seed = dRandGetSeed();
  dJointGroupEmpty(contacts);
}

StartPose build_robot(OdeScene& o, const SceneConfig& config) {
  const RobotModel& m = config.controller.model;
  const double knee0 = m.knee_for_height_rad(config.start_height_m);
  const double hip0 = RobotModel::level_hip_rad(knee0);
  JointAngles joints0;
  joints0.hip_rad = hip0;
  joints0.knee_rad = knee0;
  joints0.arms = {config.controller.arms.idle, config.controller.arms.idle};
  const CenterOfMass com0 = center_of_mass(m, joints0);
  const Eigen::Vector3d pendulum0 = com0.com_m - com0.axle_mid_m;
  const double pitch0 = std::atan2(-pendulum0.x(), pendulum0.z());
  const Eigen::Matrix3d rc = rot_z(config.robot_start.yaw_rad) * rot_y(pitch0);
  const Eigen::Vector3d axle_world(config.robot_start.x_m, config.robot_start.y_m, m.wheel_radius_m);
  const Eigen::Vector3d pc = axle_world - rc * com0.axle_mid_m;
  const auto world_point = [&](const Eigen::Vector3d& local) -> Eigen::Vector3d { return pc + rc * local; };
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
  dMassSetBoxTotal(&mass, 2.0 * m.thigh_mass_kg, m.thigh_length_m, m.wheelbase_m, kLinkThicknessM);
  dBodySetMass(o.thigh, &mass);
  set_body_pose(o.thigh, world_point(0.5 * (hip_mid + knee_mid)), rc * rot_y(hip0));
  o.shin = dBodyCreate(o.world);
  dMassSetBoxTotal(&mass, 2.0 * m.shin_mass_kg, m.shin_length_m, m.wheelbase_m, kLinkThicknessM);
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

  // Wheels: spheres for contact (cheap and robust), cylinder inertia.
  for (size_t i = 0; i < 2; ++i) {
    const double y = (i == 0 ? 0.5 : -0.5) * m.wheelbase_m;
    const Eigen::Vector3d centre = world_point(axle_mid + Eigen::Vector3d(0.0, y, 0.0));
    o.wheel[i] = dBodyCreate(o.world);
    dMassSetCylinderTotal(&mass, m.wheel_mass_kg, 2, m.wheel_radius_m, kWheelWidthM);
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
  const ArmAngles idle = config.controller.arms.idle;
  for (size_t i = 0; i < 2; ++i) {
    const Side side = i == 0 ? Side::left : Side::right;
    const double sign = side_sign(side);
    const ArmPoints arm = arm_points(m, side, idle);
    const Eigen::Matrix3d ra = rc * rot_y(idle.pitch_rad) * rot_z(sign * idle.yaw_rad);
    o.arm[i] = dBodyCreate(o.world);
    dMassSetBoxTotal(&mass, m.arm_mass_kg, m.arm_length_m, kLinkThicknessM, kLinkThicknessM);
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
  }
  return {hip0, knee0};
}

namespace {

// A table top (static geom) under a box of size s centred at box_centre, turned by yaw: the box's near
// face stands kBoxInsetFromTableEdgeM behind the table's near edge. `top_centre` gets the centre of
// the top surface.
dGeomID make_table_top(const Eigen::Vector3d& box_centre, double yaw_rad, double s, Eigen::Vector3d& top_centre) {
  const double table_height = box_centre.z() - s / 2.0;
  const double offset = scene::kTableLengthM / 2.0 - s / 2.0 - scene::kBoxInsetFromTableEdgeM;
  top_centre = box_centre + rot_z(yaw_rad) * Eigen::Vector3d(offset, 0.0, 0.0);
  top_centre.z() = table_height;
  dGeomID top = dCreateBox(nullptr, scene::kTableLengthM, scene::kTableWidthM, scene::kTableTopThicknessM);
  dGeomSetPosition(top, top_centre.x(), top_centre.y(), table_height - scene::kTableTopThicknessM / 2.0);
  dMatrix3 r;
  dRFromAxisAndAngle(r, 0.0, 0.0, 1.0, yaw_rad);
  dGeomSetRotation(top, r);
  return top;
}

}  // namespace

void build_second_box(OdeScene& o, const SceneConfig& config) {
  if (!config.second_box) return;
  const double s = config.box_size_m;
  const FixedBoxConfig& b = *config.second_box;
  o.second_box_centre_m = Eigen::Vector3d(b.position_m.x(), b.position_m.y(), config.box_height_m);
  o.second_table_top = make_table_top(o.second_box_centre_m, b.yaw_rad, s, o.second_table_centre_m);
  o.second_box_geom = dCreateBox(nullptr, s, s, s);
  dGeomSetPosition(o.second_box_geom, o.second_box_centre_m.x(), o.second_box_centre_m.y(), o.second_box_centre_m.z());
  dMatrix3 r;
  dRFromAxisAndAngle(r, 0.0, 0.0, 1.0, b.yaw_rad);
  dGeomSetRotation(o.second_box_geom, r);
}

void build_box(OdeScene& o, const SceneConfig& config, const std::optional<Eigen::Vector3d>& held_at) {
  const double s = config.box_size_m;
  dMass mass;
  o.box = dBodyCreate(o.world);
  o.box_mass_kg = config.box_mass_kg;
  dMassSetBoxTotal(&mass, config.box_mass_kg, s, s, s);
  dBodySetMass(o.box, &mass);
  o.box_geom = dCreateBox(nullptr, s, s, s);
  dGeomSetBody(o.box_geom, o.box);
  const Eigen::Matrix3d rb = rot_z(config.box_yaw_rad);
  Eigen::Vector3d box_centre(config.box_position_m.x(), config.box_position_m.y(), s / 2.0);
  if (config.box == BoxPlacement::table) {
    box_centre.z() = config.box_height_m;
    dBodyDisable(o.box);  // resting exactly on the top: it sleeps until the robot comes near
    o.table_yaw_rad = config.box_yaw_rad;
    o.table_top = make_table_top(box_centre, config.box_yaw_rad, s, o.table_centre_m);
  } else if (held_at) {
    box_centre = *held_at;
    dBodySetKinematic(o.box);
  }
  set_body_pose(o.box, box_centre, rb);
}

}  // namespace fogbot::sim::world_internal
