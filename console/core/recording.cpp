#include "console/core/recording.hpp"

namespace fogbot::console {
namespace {

nlohmann::json object_schema(const std::string& title, nlohmann::json properties) {
  return nlohmann::json{{"$schema", "https://json-schema.org/draft/2020-12/schema"},
                        {"title", title},
                        {"type", "object"},
                        {"properties", std::move(properties)}};
}

const nlohmann::json kNumber = {{"type", "number"}};
const nlohmann::json kInteger = {{"type", "integer"}};
const nlohmann::json kString = {{"type", "string"}};
const nlohmann::json kBool = {{"type", "boolean"}};

nlohmann::json schema_for(RecordChannel channel) {
  switch (channel) {
    case RecordChannel::command:
      return object_schema("fogbot.console.Command",
                           {{"kind", kString}, {"linear_mps", kNumber}, {"yaw_rate_radps", kNumber},
                            {"height_rate_mps", kNumber}, {"arm", kString}, {"tag_id", kInteger},
                            {"copy", kInteger}, {"command_id", kInteger}});
    case RecordChannel::telemetry:
      return object_schema("fogbot.Telemetry",
                           {{"robot_time_us", kInteger}, {"liveness", kString}, {"estopped", kBool},
                            {"fell", kBool}, {"linear_mps", kNumber}, {"yaw_rate_radps", kNumber},
                            {"height_m", kNumber}, {"lean_rad", kNumber},
                            {"window_ms", kNumber}});
    case RecordChannel::detections:
      return object_schema("fogbot.Detections",
                           {{"frame_id", kInteger}, {"width_px", kInteger}, {"height_px", kInteger},
                            {"tags", {{"type", "array"}, {"items", {{"type", "object"}}}}}});
    case RecordChannel::pickup:
      return object_schema("fogbot.PickupStatus",
                           {{"phase", kString}, {"tag_id", kInteger}, {"size_px", kNumber},
                            {"target_size_px", kNumber}, {"error_x_px", kNumber},
                            {"error_y_px", kNumber}, {"elapsed_s", kNumber}});
    case RecordChannel::event:
      return object_schema("fogbot.Event", {{"code", kString}, {"text", kString}});
    case RecordChannel::camera: {
      // foxglove.CompressedImage as Foxglove's JSON schema describes it.
      const nlohmann::json time = {
          {"type", "object"},
          {"properties", {{"sec", kInteger}, {"nsec", kInteger}}}};
      return object_schema("foxglove.CompressedImage",
                           {{"timestamp", time},
                            {"frame_id", kString},
                            {"data", {{"type", "string"}, {"contentEncoding", "base64"}}},
                            {"format", kString}});
    }
  }
  return {};
}

const char* schema_name(RecordChannel channel) {
  switch (channel) {
    case RecordChannel::command: return "fogbot.console.Command";
    case RecordChannel::telemetry: return "fogbot.Telemetry";
    case RecordChannel::detections: return "fogbot.Detections";
    case RecordChannel::pickup: return "fogbot.PickupStatus";
    case RecordChannel::event: return "fogbot.Event";
    case RecordChannel::camera: return "foxglove.CompressedImage";
  }
  return "?";
}

}  // namespace

const char* SessionRecorder::topic(RecordChannel channel) {
  switch (channel) {
    case RecordChannel::command: return "/console/command";
    case RecordChannel::telemetry: return "/robot/telemetry";
    case RecordChannel::detections: return "/server/detections";
    case RecordChannel::pickup: return "/server/pickup";
    case RecordChannel::event: return "/robot/event";
    case RecordChannel::camera: return "/robot/camera";
  }
  return "?";
}

nlohmann::json to_json(const Command& command) {
  nlohmann::json j = {{"kind", to_string(command.kind)}, {"copy", command.copy},
                      {"command_id", command.command_id}};
  if (command.kind == CommandKind::drive) {
    j["linear_mps"] = command.drive.linear_mps;
    j["yaw_rate_radps"] = command.drive.yaw_rate_radps;
    j["height_rate_mps"] = command.drive.height_rate_mps;
  }
  if (command.kind == CommandKind::arm) j["arm"] = to_string(command.arm);
  if (command.kind == CommandKind::pickup_start) j["tag_id"] = command.tag_id;
  return j;
}

SessionRecorder::SessionRecorder(std::ostream& out, std::string library, std::uint64_t max_bytes)
    : writer_(out, "", library), max_bytes_(max_bytes) {
  for (int i = 0; i < 6; ++i) {
    const auto channel = static_cast<RecordChannel>(i);
    const auto schema = writer_.add_schema(schema_name(channel), "jsonschema",
                                           schema_for(channel).dump());
    channel_ids_[i] = writer_.add_channel(schema, topic(channel), "json");
  }
}

McapResult SessionRecorder::record(RecordChannel channel, std::uint64_t time_ns,
                                   const nlohmann::json& message) {
  if (writer_.bytes_written() >= max_bytes_) {
    ++dropped_;
    return McapResult::too_many;
  }
  return writer_.write_message(channel_ids_[static_cast<int>(channel)], time_ns, message.dump());
}

McapResult SessionRecorder::record_command(std::uint64_t time_ns, const Command& command) {
  return record(RecordChannel::command, time_ns, to_json(command));
}

McapResult SessionRecorder::record_jpeg(std::uint64_t time_ns, std::span<const std::uint8_t> jpeg,
                                        const std::string& frame_id) {
  const nlohmann::json message = {
      {"timestamp",
       {{"sec", time_ns / 1'000'000'000ULL}, {"nsec", time_ns % 1'000'000'000ULL}}},
      {"frame_id", frame_id},
      {"data", base64_encode(jpeg)},
      {"format", "jpeg"}};
  return record(RecordChannel::camera, time_ns, message);
}

}  // namespace fogbot::console
