#include "console/message_records.hpp"

#include "console/protocol_mapping.hpp"

namespace fogbot::console {
namespace {

const char* source_name(const std::optional<protocol::CommandSource>& source) {
  if (!source) return "none";
  switch (*source) {
    case protocol::CommandSource::teleop: return "teleop";
    case protocol::CommandSource::pickup: return "pickup";
  }
  return "none";
}

nlohmann::json source_link_record(const protocol::SourceLink& link) {
  return {{"window_ms", link.window_ms}, {"received", link.received},     {"lost", link.lost},
          {"reordered", link.reordered}, {"duplicated", link.duplicated}, {"stale", link.stale}};
}

}  // namespace

nlohmann::json telemetry_record(const protocol::Telemetry& t) {
  return {{"robot_time_us", t.robot_time_us},
          {"liveness", protocol::to_string(t.liveness_state)},
          {"active_source", source_name(t.active_source)},
          {"estopped", t.estopped},
          {"fell", t.fell},
          {"pickup_active", t.pickup_active},
          {"arm_phase", protocol::to_string(t.arm_phase)},
          {"box_grasped", t.box_grasped},
          {"linear_mps", t.linear_mps},
          {"yaw_rate_radps", t.yaw_rate_radps},
          {"height_m", t.height_m},
          {"lean_rad", t.lean_rad},
          {"pitch_rad", t.pitch_rad},
          {"odom_x_m", t.odom_x_m},
          {"odom_y_m", t.odom_y_m},
          {"odom_heading_rad", t.odom_heading_rad},
          {"setpoint_linear_mps", t.setpoint_linear_mps},
          {"setpoint_yaw_rate_radps", t.setpoint_yaw_rate_radps},
          {"window_ms", t.teleop.window_ms},
          {"teleop", source_link_record(t.teleop)},
          {"pickup_source", source_link_record(t.pickup)},
          {"rejected", t.rejected}};
}

nlohmann::json pose_record(const protocol::Telemetry& t, std::uint64_t time_ns) {
  return frame_transform_record(time_ns, "odom", "base_link", t.odom_x_m, t.odom_y_m, t.odom_heading_rad);
}

nlohmann::json pickup_record(const protocol::PickupStatus& p) {
  return {{"phase", protocol::to_string(p.phase)}, {"tag_id", p.tag_id},
          {"size_px", p.size_px},                  {"target_size_px", p.target_size_px},
          {"error_x_px", p.error_x_px},            {"error_y_px", p.error_y_px},
          {"elapsed_s", p.elapsed_s},              {"reason", p.reason}};
}

nlohmann::json detections_record(const protocol::Detections& d) {
  nlohmann::json tags = nlohmann::json::array();
  for (std::size_t i = 0; i < d.count && i < d.tags.size(); ++i) {
    const auto& tag = d.tags[i];
    tags.push_back({{"id", tag.id},
                    {"corners_px", tag.corners_px},
                    {"centre_x_px", tag.centre_x_px},
                    {"centre_y_px", tag.centre_y_px},
                    {"size_px", tag.size_px}});
  }
  return {{"frame_id", d.frame_id}, {"width_px", d.width_px}, {"height_px", d.height_px},
          {"detect_ms", d.detect_ms}, {"tags", tags}};
}

LogLevel event_level(protocol::EventCode code) {
  switch (code) {
    case protocol::EventCode::robot_fell: return LogLevel::error;
    case protocol::EventCode::estop_latched:
    case protocol::EventCode::link_lost:
    case protocol::EventCode::window_expired:
    case protocol::EventCode::pickup_failed:
    case protocol::EventCode::session_expired: return LogLevel::warning;
    case protocol::EventCode::info:
    case protocol::EventCode::pickup_cancelled_by_operator:
    case protocol::EventCode::estop_released:
    case protocol::EventCode::link_restored:
    case protocol::EventCode::stop_received:
    case protocol::EventCode::pickup_started:
    case protocol::EventCode::pickup_succeeded:
    case protocol::EventCode::relay_moved: return LogLevel::info;
  }
  return LogLevel::info;
}

nlohmann::json event_record(const protocol::Event& event, std::uint64_t time_ns) {
  std::string message = event_name(event.code);
  if (!event.text.empty()) message += ": " + event.text;
  return log_record(time_ns, event_level(event.code), message, "robot");
}

}  // namespace fogbot::console
