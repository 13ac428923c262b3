#include "server/robot_camera_config.hpp"

namespace fogbot::server {

PickupSessionConfig config_for_camera(const PickupSessionConfig& base, const camera::RobotCamera& robot) {
  PickupSessionConfig out = base;
  const camera::CameraModel& model = robot.model;
  const camera::PickupGeometry& geometry = robot.pickup;
  ibvs::PickupConfig& c = out.controller;
  out.camera = model.pinhole();
  c.tag_size_m = geometry.tag_size_m;
  c.target_tag_id = geometry.box_tag_id;
  c.tolerance_size_px = base.controller.tolerance_size_px * geometry.target_size_px / base.controller.target_size_px;
  c.target_size_px = geometry.target_size_px;
  // The target keeps its place relative to the image centre (the paper's green box in the centre).
  c.target_x_px = base.controller.target_x_px - 0.5 * (base.camera.width_px - 1) + 0.5 * (model.width_px - 1);
  c.target_y_px = base.controller.target_y_px - 0.5 * (base.camera.height_px - 1) + 0.5 * (model.height_px - 1);
  out.validate();
  return out;
}

}  // namespace fogbot::server
