#include "console/core/session_channels.hpp"

#include <nlohmann/json.hpp>

namespace fogbot::console {
namespace {

using nlohmann::json;

const json kNumber = {{"type", "number"}};
const json kInteger = {{"type", "integer"}};
const json kString = {{"type", "string"}};
const json kBool = {{"type", "boolean"}};

json object(json properties) { return json{{"type", "object"}, {"properties", std::move(properties)}}; }

json top_level(const std::string& title, json properties) {
  json schema = object(std::move(properties));
  schema["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  schema["title"] = title;
  return schema;
}

json array_of(json items) { return json{{"type", "array"}, {"items", std::move(items)}}; }

// The pieces of Foxglove's own schemas (npm @foxglove/schemas, jsonschema), as far as we use them.
json time() { return object({{"sec", kInteger}, {"nsec", kInteger}}); }
json colour() { return object({{"r", kNumber}, {"g", kNumber}, {"b", kNumber}, {"a", kNumber}}); }
json point2() { return object({{"x", kNumber}, {"y", kNumber}}); }

json source_link() {
  return object({{"window_ms", kNumber}, {"received", kInteger}, {"lost", kInteger},
                 {"reordered", kInteger}, {"duplicated", kInteger}, {"stale", kInteger}});
}

json schema_of(SessionChannel channel) {
  const std::string title = channel_spec(channel).schema_name;
  switch (channel) {
    case SessionChannel::command:
      return top_level(title, {{"kind", kString}, {"linear_mps", kNumber}, {"yaw_rate_radps", kNumber},
                               {"height_rate_mps", kNumber}, {"arm", kString}, {"tag_id", kInteger},
                               {"copy", kInteger}, {"command_id", kInteger}});
    case SessionChannel::telemetry:
      return top_level(title, {{"robot_time_us", kInteger}, {"liveness", kString}, {"active_source", kString},
                               {"estopped", kBool}, {"fell", kBool}, {"pickup_active", kBool},
                               {"arm_phase", kString}, {"box_grasped", kBool}, {"linear_mps", kNumber},
                               {"yaw_rate_radps", kNumber}, {"height_m", kNumber}, {"lean_rad", kNumber},
                               {"pitch_rad", kNumber}, {"odom_x_m", kNumber}, {"odom_y_m", kNumber},
                               {"odom_heading_rad", kNumber}, {"setpoint_linear_mps", kNumber},
                               {"setpoint_yaw_rate_radps", kNumber}, {"window_ms", kNumber},
                               {"teleop", source_link()}, {"pickup_source", source_link()},
                               {"rejected", kInteger}});
    case SessionChannel::link:
      return top_level(title, {{"rtt_median_ms", kNumber}, {"rtt_p99_ms", kNumber}, {"rtt_samples", kInteger},
                               {"jitter_ms", kNumber}, {"loss", kNumber}, {"received", kInteger},
                               {"lost", kInteger}, {"reordered", kInteger}, {"duplicated", kInteger},
                               {"late", kInteger}, {"silence_ms", kNumber}, {"health", kString},
                               {"session_up", kBool}, {"edge_window_ms", kNumber},
                               {"edge_rejects", kInteger}, {"local_rejects", kInteger}});
    case SessionChannel::pose:
      return top_level(title, {{"timestamp", time()},
                               {"parent_frame_id", kString},
                               {"child_frame_id", kString},
                               {"translation", object({{"x", kNumber}, {"y", kNumber}, {"z", kNumber}})},
                               {"rotation", object({{"x", kNumber}, {"y", kNumber}, {"z", kNumber}, {"w", kNumber}})}});
    case SessionChannel::detections:
      return top_level(title, {{"frame_id", kInteger},
                               {"width_px", kInteger},
                               {"height_px", kInteger},
                               {"detect_ms", kNumber},
                               {"tags", array_of(object({{"id", kInteger},
                                                         {"corners_px", array_of(kNumber)},
                                                         {"centre_x_px", kNumber},
                                                         {"centre_y_px", kNumber},
                                                         {"size_px", kNumber}}))}});
    case SessionChannel::pickup:
      return top_level(title, {{"phase", kString}, {"tag_id", kInteger}, {"size_px", kNumber},
                               {"target_size_px", kNumber}, {"error_x_px", kNumber},
                               {"error_y_px", kNumber}, {"elapsed_s", kNumber}, {"reason", kString}});
    case SessionChannel::log:
      return top_level(title, {{"timestamp", time()},
                               {"level", {{"type", "integer"}, {"minimum", 0}, {"maximum", 5}}},
                               {"message", kString},
                               {"name", kString},
                               {"file", kString},
                               {"line", kInteger}});
    case SessionChannel::camera:
      return top_level(title, {{"timestamp", time()},
                               {"frame_id", kString},
                               {"data", {{"type", "string"}, {"contentEncoding", "base64"}}},
                               {"format", kString}});
    case SessionChannel::annotations: {
      const json points = object({{"timestamp", time()},
                                  {"type", {{"type", "integer"}, {"minimum", 0}, {"maximum", 4}}},
                                  {"points", array_of(point2())},
                                  {"outline_color", colour()},
                                  {"outline_colors", array_of(colour())},
                                  {"fill_color", colour()},
                                  {"thickness", kNumber}});
      const json circles = object({{"timestamp", time()}, {"position", point2()}, {"diameter", kNumber},
                                   {"thickness", kNumber}, {"fill_color", colour()},
                                   {"outline_color", colour()}});
      const json texts = object({{"timestamp", time()}, {"position", point2()}, {"text", kString},
                                 {"font_size", kNumber}, {"text_color", colour()},
                                 {"background_color", colour()}});
      return top_level(title, {{"circles", array_of(circles)}, {"points", array_of(points)},
                               {"texts", array_of(texts)}});
    }
  }
  return {};
}

std::array<std::string, kSessionChannelCount> make_schemas() {
  std::array<std::string, kSessionChannelCount> schemas;
  for (const SessionChannel channel : kSessionChannels) schemas[channel_index(channel)] = schema_of(channel).dump();
  return schemas;
}

}  // namespace

const ChannelSpec& channel_spec(SessionChannel channel) {
  static const std::array<ChannelSpec, kSessionChannelCount> kTable = {{
      {"/console/command", "fogbot.console.Command", false},
      {"/robot/telemetry", "fogbot.Telemetry", false},
      {"/console/link", "fogbot.console.LinkStats", false},
      {"/robot/pose", "foxglove.FrameTransform", false},
      {"/server/detections", "fogbot.Detections", false},
      {"/server/pickup", "fogbot.PickupStatus", false},
      {"/robot/log", "foxglove.Log", false},
      {"/robot/camera", "foxglove.CompressedImage", true},
      {"/robot/camera/annotations", "foxglove.ImageAnnotations", false},
  }};
  return kTable[channel_index(channel)];
}

const std::string& channel_schema(SessionChannel channel) {
  static const std::array<std::string, kSessionChannelCount> kSchemas = make_schemas();
  return kSchemas[channel_index(channel)];
}

}  // namespace fogbot::console
