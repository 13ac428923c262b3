#pragma once
// The JSON messages of the session channels that need no wire types (session_channels.hpp names
// the channels and their schemas): the console's commands and link statistics, and the Foxglove
// messages (CompressedImage, ImageAnnotations, FrameTransform, Log) as npm @foxglove/schemas
// describes their JSON form. Times are wall-clock nanoseconds since the epoch.
#include <cstdint>
#include <span>
#include <string_view>

#include <nlohmann/json.hpp>

#include "console/core/commands.hpp"
#include "console/core/half_block.hpp"
#include "console/core/view.hpp"

namespace fogbot::console {

/// foxglove.Log's levels.
enum class LogLevel : std::uint8_t { unknown = 0, debug = 1, info = 2, warning = 3, error = 4, fatal = 5 };

/// Foxglove's time: {"sec", "nsec"}.
nlohmann::json foxglove_time(std::uint64_t time_ns);
/// A command copy as sent (/console/command).
nlohmann::json command_record(const Command& command);
/// The link statistics and the session as the operator sees them (/console/link).
nlohmann::json link_record(const LinkView& link);
/// foxglove.CompressedImage of a JPEG frame: data base64, format "jpeg".
nlohmann::json compressed_image_record(std::uint64_t time_ns, std::string_view frame_id,
                                       std::span<const std::uint8_t> jpeg);
/// foxglove.ImageAnnotations of the overlays the screen draws on the same image: the tag outline
/// (red, with its id as text), the target box (green) and the vertical centre line (purple). The
/// overlay is in OpenCV's pixel-centre coordinates; Foxglove's origin is the top-left corner of the
/// top-left pixel, so every point moves by half a pixel. Every annotation carries time_ns, the
/// image's own time, so that Foxglove can pair them.
nlohmann::json image_annotations_record(std::uint64_t time_ns, const ImageOverlay& overlay, int width_px,
                                        int height_px);
/// foxglove.FrameTransform of a planar pose: translation (x, y, 0), rotation heading about z.
nlohmann::json frame_transform_record(std::uint64_t time_ns, std::string_view parent_frame,
                                      std::string_view child_frame, double x_m, double y_m,
                                      double heading_rad);
/// foxglove.Log of one event line; name says whose it is ("robot", "console").
nlohmann::json log_record(std::uint64_t time_ns, LogLevel level, std::string_view message, std::string_view name);

}  // namespace fogbot::console
