#include "sim/world/renderer_views.hpp"

#include <numbers>

#include "sim/scene_geometry.hpp"
#include "sim/world/ode_math.hpp"

namespace fogbot::sim::world_internal {

Pose3 camera_pose(const OdeScene& o, const RobotModel& m) {
  Pose3 world_from_chassis;
  world_from_chassis.rotation = body_rotation(o.chassis);
  world_from_chassis.translation_m = body_position(o.chassis);
  Pose3 chassis_from_camera;
  chassis_from_camera.rotation = forward_left_up_from_optical();
  chassis_from_camera.translation_m = {m.camera_x_m, 0.0, m.camera_z_m};
  return world_from_chassis * chassis_from_camera;
}

CameraMotion camera_motion(const OdeScene& o, const RobotModel& m) {
  const Pose3 world_from_camera = camera_pose(o, m);
  dVector3 linear;
  const Eigen::Vector3d& p = world_from_camera.translation_m;
  dBodyGetPointVel(o.chassis, p.x(), p.y(), p.z(), linear);
  const Eigen::Matrix3d camera_from_world = world_from_camera.rotation.transpose();
  CameraMotion motion;
  motion.linear_mps = camera_from_world * Eigen::Vector3d(linear[0], linear[1], linear[2]);
  motion.angular_radps = camera_from_world * body_angular_velocity(o.chassis);
  return motion;
}

SceneView scene_view(const OdeScene& o, const SceneConfig& config, const CarriedBox* carried) {
  SceneView view;
  if (o.box != nullptr) {
    BoxView box;
    box.world_from_box.rotation = body_rotation(o.box);
    box.world_from_box.translation_m = body_position(o.box);
    box.size_m = Eigen::Vector3d::Constant(config.box_size_m);
    box.tag_id = config.tag_id;
    box.tag_size_m = config.tag_size_m;
    view.box = box;
  }
  if (o.table_top != nullptr) {
    TableView table;
    table.world_from_table.rotation = rot_z(o.table_yaw_rad);
    table.world_from_table.translation_m = o.table_centre_m;
    table.size_m = {scene::kTableLengthM, scene::kTableWidthM, o.table_centre_m.z()};
    table.top_thickness_m = scene::kTableTopThicknessM;
    view.table = table;
  }
  if (o.second_box_geom != nullptr) {
    BoxView box;
    box.world_from_box.rotation = rot_z(config.second_box->yaw_rad);
    box.world_from_box.translation_m = o.second_box_centre_m;
    box.size_m = Eigen::Vector3d::Constant(config.box_size_m);
    box.tag_id = config.second_box->tag_id;
    box.tag_size_m = config.tag_size_m;
    view.second_box = box;
    TableView table;
    table.world_from_table.rotation = rot_z(config.second_box->yaw_rad);
    table.world_from_table.translation_m = o.second_table_centre_m;
    table.size_m = {scene::kTableLengthM, scene::kTableWidthM, o.second_table_centre_m.z()};
    table.top_thickness_m = scene::kTableTopThicknessM;
    view.second_table = table;
  }
  if (carried != nullptr) {
    // The person stands behind the box (on its +x side), facing the robot.
    PersonView person;
    const Eigen::Vector3d target = carried->hands_position_m();
    const Eigen::Matrix3d rb = rot_z(carried->box_yaw_rad());
    Eigen::Vector3d feet = target + rb * Eigen::Vector3d(scene::kPersonBehindBoxM, 0.0, 0.0);
    feet.z() = 0.0;
    person.world_from_person.rotation = rot_z(carried->box_yaw_rad() + std::numbers::pi);
    person.world_from_person.translation_m = feet;
    view.person = person;
  }
  return view;
}

}  // namespace fogbot::sim::world_internal
