#include "edge_agent/sim_balancer.hpp"

#include <cmath>

#include "sim/lowlevel/arm_wire.hpp"

namespace fogbot::edge {
namespace {

sim::ArmAction to_sim(ArmRequest request) {
  switch (request) {
    case ArmRequest::none: return sim::ArmAction::none;
    case ArmRequest::grasp: return sim::ArmAction::grasp;
    case ArmRequest::release: return sim::ArmAction::release;
    case ArmRequest::clap: return sim::ArmAction::clap;
    case ArmRequest::disco: return sim::ArmAction::disco;
  }
  return sim::ArmAction::none;
}

}  // namespace

SimBalancer::SimBalancer(const SimBalancerConfig& config)
    : config_(config),
      world_(std::make_unique<sim::World>(config.scene)),
      encoder_(config.jpeg_quality),
      approach_(config.limits) {}

HeightRange SimBalancer::height_range() const {
  const auto& model = world_->config().controller.model;
  return HeightRange{model.min_height_m(), model.max_height_m(), config_.scene.start_height_m};
}

void SimBalancer::command(const BalancerSetpoint& setpoint, std::int64_t now_us) {
  sim::BalancerCommand cmd;
  cmd.linear_mps = setpoint.setpoint.linear_mps;
  cmd.yaw_rate_radps = setpoint.setpoint.yaw_rate_radps;
  cmd.height_m = setpoint.setpoint.height_m;
  // The simulation starts an arm action on a change of `arm`; a new request sequence is such a change.
  cmd.arm = sim::ArmAction::none;
  if (setpoint.arm.request != ArmRequest::none && setpoint.arm.seq != last_arm_seq_) {
    cmd.arm = to_sim(setpoint.arm.request);
    last_arm_seq_ = setpoint.arm.seq;
  }
  world_->set_command(cmd);
  if (last_now_us_ < 0) {
    first_now_us_ = last_now_us_ = now_us;
    sim_to_edge_us_ = now_us - world_->time_us();
  }
  std::int64_t dt = now_us - last_now_us_;
  const auto max_dt = static_cast<std::int64_t>(config_.max_step_s * 1e6);
  if (dt > max_dt) {
    // The process stalled: the simulated world pauses rather than jumping; keep the clock mapping.
    sim_to_edge_us_ += dt - max_dt;
    dt = max_dt;
  }
  if (dt > 0) world_->step(dt);
  last_now_us_ = now_us;
  const auto truth = world_->truth();
  peak_lean_rad_ = std::max(peak_lean_rad_, std::abs(truth.true_lean_rad));
  fell_ = fell_ || truth.fallen;
  box_clear_.on_step(truth.box_clear_of_support_s, truth.box_clear_max_s, now_us);
  approach_.on_pose(now_us, truth.chassis_position_m.x(), truth.chassis_position_m.y(), truth.yaw_rad);
  if (!grasp_start_us_ && world_->state().arm == sim::ArmPhase::moving) {
    grasp_start_us_ = now_us;
    approach_.close();
  }
  if (world_->camera_due()) {
    sim::CameraFrame frame = world_->render();
    encoder_.submit(std::move(frame.image), frame.capture_time_us + sim_to_edge_us_);
  }
}

std::optional<RobotReport> SimBalancer::report() const {
  const sim::RobotState s = world_->state();
  RobotReport r;
  r.time_us = s.time_us + sim_to_edge_us_;
  copy_motion(s, r);
  r.fell = s.fallen;
  r.arm_phase = sim::to_wire(s.arm);
  r.box_grasped = s.box_grasped;
  return r;
}

std::optional<CameraImage> SimBalancer::take_frame() { return encoder_.take(); }

nlohmann::json SimBalancer::truth() const {
  const auto t = world_->truth();
  nlohmann::json box_clear_start = nullptr;  // no interval yet
  if (const auto start_us = box_clear_.longest_start_us()) {
    box_clear_start = static_cast<double>(*start_us - first_now_us_) * 1e-6;
  }
  nlohmann::json truth = {{"fell", fell_},
          {"peak_lean_rad", peak_lean_rad_},
          {"box_present", t.box_present},
          {"box_clear_of_support_s", t.box_clear_of_support_s},
          {"box_clear_max_s", t.box_clear_max_s},
          {"box_clear_max_start_s", box_clear_start},
          {"box_attached", t.box_attached},
          {"robot_x_m", t.chassis_position_m.x()},
          {"robot_y_m", t.chassis_position_m.y()},
          {"robot_yaw_rad", t.yaw_rad},
          {"box_x_m", t.box_position_m.x()},
          {"box_y_m", t.box_position_m.y()},
          {"box_z_m", t.box_position_m.z()},
          {"carrier_holding", t.carrier_holding},
          {"sim_time_s", static_cast<double>(t.time_us) * 1e-6}};
  // The path from the first tick to the first grasp (the arms begin to reach), and the time it takes
  // at the edge's speed limits; the harness sets it against the pickup's approach time.
  truth["approach"] = {{"grasp_start_s", grasp_start_us_ ? nlohmann::json(static_cast<double>(*grasp_start_us_ - first_now_us_) * 1e-6)
                                                          : nlohmann::json()},
                       {"path_m", approach_.length_m()},
                       {"rotation_rad", approach_.rotation_rad()},
                       {"at_limit_s", approach_.at_limit_s()}};
  const sim::SceneConfig& scene = world_->config();
  if (scene.box == sim::BoxPlacement::table) {
    // Where the robot started, seen from the box's tag (the "anywhere" scene's draw): the distance
    // from the tag's centre on the floor, that line's angle off the tag's normal, and the robot's
    // heading off the direction to the tag (positive: turned left). The harness bins results by them.
    const double tag_x = scene.box_position_m.x() - std::cos(scene.box_yaw_rad) * scene.box_size_m / 2.0;
    const double tag_y = scene.box_position_m.y() - std::sin(scene.box_yaw_rad) * scene.box_size_m / 2.0;
    const double dx = tag_x - scene.robot_start.x_m;
    const double dy = tag_y - scene.robot_start.y_m;
    const double to_tag = std::atan2(dy, dx);
    const auto wrap_deg = [](double rad) { return std::remainder(rad, 2.0 * M_PI) * 180.0 / M_PI; };
    truth["start"] = {{"distance_m", std::hypot(dx, dy)},
                      {"off_normal_deg", wrap_deg(to_tag - scene.box_yaw_rad)},
                      {"bearing_deg", wrap_deg(scene.robot_start.yaw_rad - to_tag)}};
  }
  if (t.second_box_present) {
    truth["second_box_x_m"] = t.second_box_position_m.x();
    truth["second_box_y_m"] = t.second_box_position_m.y();
  }
  return truth;
}

}  // namespace fogbot::edge
