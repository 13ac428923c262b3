#include "console/recording_file.hpp"

#include <chrono>
#include <stdexcept>

#include "console/protocol_mapping.hpp"

namespace fogbot::console {
namespace {

// MCAP log times are wall-clock nanoseconds, so that a recording lines up with other logs.
std::uint64_t wall_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

}  // namespace

nlohmann::json telemetry_record(const protocol::Telemetry& t) {
  return {{"robot_time_us", t.robot_time_us}, {"liveness", protocol::to_string(t.liveness_state)},
          {"estopped", t.estopped},           {"fell", t.fell},
          {"pickup_active", t.pickup_active}, {"box_grasped", t.box_grasped},
          {"linear_mps", t.linear_mps},       {"yaw_rate_radps", t.yaw_rate_radps},
          {"height_m", t.height_m},           {"lean_rad", t.lean_rad},
          {"window_ms", t.teleop.window_ms},  {"rejected", t.rejected}};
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

nlohmann::json event_record(const protocol::Event& event) {
  return {{"code", event_name(event.code)}, {"text", event.text}};
}

RecordingFile::RecordingFile(const std::string& path, std::uint64_t max_bytes) : path_(path) {
  if (path_.empty()) return;
  file_.open(path_, std::ios::binary | std::ios::trunc);
  if (!file_) throw std::runtime_error("cannot write " + path_);
  recorder_ = std::make_unique<SessionRecorder>(file_, "fogbot-console", max_bytes);
}

RecordingFile::~RecordingFile() { close(); }

// Each entry point asks for the recorder first, so that no JSON is built without a file.
void RecordingFile::record(RecordChannel channel, const nlohmann::json& message) {
  recorder_->record(channel, wall_ns(), message);
}

void RecordingFile::telemetry(const protocol::Telemetry& t) {
  if (recorder_) record(RecordChannel::telemetry, telemetry_record(t));
}
void RecordingFile::pickup(const protocol::PickupStatus& p) {
  if (recorder_) record(RecordChannel::pickup, pickup_record(p));
}
void RecordingFile::detections(const protocol::Detections& d) {
  if (recorder_) record(RecordChannel::detections, detections_record(d));
}
void RecordingFile::robot_event(const protocol::Event& e) {
  if (recorder_) record(RecordChannel::event, event_record(e));
}
void RecordingFile::console_event(const std::string& text) {
  if (recorder_) record(RecordChannel::event, {{"code", "console"}, {"text", text}});
}
void RecordingFile::command(const Command& command) {
  if (recorder_) recorder_->record_command(wall_ns(), command);
}
void RecordingFile::camera(std::span<const std::uint8_t> jpeg) {
  if (recorder_) recorder_->record_jpeg(wall_ns(), jpeg);
}

void RecordingFile::close() {
  if (!recorder_) return;
  messages_ = recorder_->messages();
  dropped_ = recorder_->dropped();
  recorder_->finish();
  file_.close();
  recorder_.reset();
}

std::uint64_t RecordingFile::messages() const { return recorder_ ? recorder_->messages() : messages_; }
std::uint64_t RecordingFile::dropped() const { return recorder_ ? recorder_->dropped() : dropped_; }

}  // namespace fogbot::console
