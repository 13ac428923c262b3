#include "console/core/session_records.hpp"

#include <cmath>
#include <string>

#include "console/core/mcap_writer.hpp"

namespace fogbot::console {
namespace {

using nlohmann::json;

// foxglove.PointsAnnotationType.
constexpr int kLineLoop = 2;
constexpr int kLineList = 4;
constexpr double kLineThicknessPx = 1.5;

json colour(Rgb rgb) {
  return {{"r", rgb.r / 255.0}, {"g", rgb.g / 255.0}, {"b", rgb.b / 255.0}, {"a", 1.0}};
}

// OpenCV pixel centres to Foxglove's corner-origin image coordinates.
json point(PointPx p) { return {{"x", p.x + 0.5}, {"y", p.y + 0.5}}; }

json polyline(const json& time, int type, const json& points, Rgb rgb) {
  return {{"timestamp", time}, {"type", type}, {"points", points}, {"outline_color", colour(rgb)},
          {"thickness", kLineThicknessPx}};
}

}  // namespace

json foxglove_time(std::uint64_t time_ns) {
  return {{"sec", time_ns / 1'000'000'000ULL}, {"nsec", time_ns % 1'000'000'000ULL}};
}

json command_record(const Command& command) {
  json j = {{"kind", to_string(command.kind)}, {"copy", command.copy}, {"command_id", command.command_id}};
  if (command.kind == CommandKind::drive) {
    j["linear_mps"] = command.drive.linear_mps;
    j["yaw_rate_radps"] = command.drive.yaw_rate_radps;
    j["height_rate_mps"] = command.drive.height_rate_mps;
  }
  if (command.kind == CommandKind::arm) j["arm"] = to_string(command.arm);
  if (command.kind == CommandKind::pickup_start) j["tag_id"] = command.tag_id;
  return j;
}

json link_record(const LinkView& link) {
  const LinkSnapshot& s = link.stats;
  return {{"rtt_median_ms", s.rtt_median_ms}, {"rtt_p99_ms", s.rtt_p99_ms},   {"rtt_samples", s.rtt_samples},
          {"jitter_ms", s.jitter_ms},         {"loss", s.loss},               {"received", s.received},
          {"lost", s.lost},                   {"reordered", s.reordered},     {"duplicated", s.duplicated},
          {"late", s.late},                   {"silence_ms", s.silence_ms},   {"health", to_string(s.health)},
          {"session_up", link.session_up},    {"edge_window_ms", link.window_ms},
          {"edge_rejects", link.auth_rejects}, {"local_rejects", link.local_rejects}};
}

json compressed_image_record(std::uint64_t time_ns, std::string_view frame_id, std::span<const std::uint8_t> jpeg) {
  return {{"timestamp", foxglove_time(time_ns)},
          {"frame_id", std::string(frame_id)},
          {"data", base64_encode(jpeg)},
          {"format", "jpeg"}};
}

json image_annotations_record(std::uint64_t time_ns, const ImageOverlay& overlay, int width_px, int height_px) {
  const json time = foxglove_time(time_ns);
  json points = json::array();
  json texts = json::array();
  if (overlay.centre_line && width_px > 0 && height_px > 0) {
    const double cx = (width_px - 1) / 2.0;
    points.push_back(polyline(time, kLineList, json::array({point({cx, -0.5}), point({cx, height_px - 0.5})}),
                              overlay_colour::centre));
  }
  if (overlay.target_size_px > 0) {
    const double h = overlay.target_size_px / 2;
    const double x = overlay.target_centre_x_px;
    const double y = overlay.target_centre_y_px;
    points.push_back(polyline(time, kLineLoop,
                              json::array({point({x - h, y - h}), point({x + h, y - h}), point({x + h, y + h}),
                                           point({x - h, y + h})}),
                              overlay_colour::target));
  }
  if (overlay.tag_corners_px) {
    const auto& c = *overlay.tag_corners_px;
    points.push_back(polyline(time, kLineLoop, json::array({point(c[0]), point(c[1]), point(c[2]), point(c[3])}),
                              overlay_colour::tag));
    if (overlay.tag_id >= 0) {
      texts.push_back({{"timestamp", time},
                       {"position", point(c[0])},
                       {"text", "tag " + std::to_string(overlay.tag_id)},
                       {"font_size", 12.0},
                       {"text_color", colour(overlay_colour::tag)},
                       {"background_color", {{"r", 0.0}, {"g", 0.0}, {"b", 0.0}, {"a", 0.5}}}});
    }
  }
  return {{"circles", json::array()}, {"points", std::move(points)}, {"texts", std::move(texts)}};
}

json frame_transform_record(std::uint64_t time_ns, std::string_view parent_frame, std::string_view child_frame,
                            double x_m, double y_m, double heading_rad) {
  // A rotation by heading about +z: q = (0, 0, sin(heading / 2), cos(heading / 2)).
  return {{"timestamp", foxglove_time(time_ns)},
          {"parent_frame_id", std::string(parent_frame)},
          {"child_frame_id", std::string(child_frame)},
          {"translation", {{"x", x_m}, {"y", y_m}, {"z", 0.0}}},
          {"rotation", {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(heading_rad / 2)}, {"w", std::cos(heading_rad / 2)}}}};
}

json log_record(std::uint64_t time_ns, LogLevel level, std::string_view message, std::string_view name) {
  return {{"timestamp", foxglove_time(time_ns)},
          {"level", static_cast<int>(level)},
          {"message", std::string(message)},
          {"name", std::string(name)},
          {"file", ""},
          {"line", 0}};
}

}  // namespace fogbot::console
