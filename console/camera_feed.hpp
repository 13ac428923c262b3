#pragma once
// The camera panel's source: reassembles the server's frame fragments, decodes each completed JPEG
// to grey (only when a screen shows it), keeps the latest tag detections, and renders the latest
// frame with the paper's visual-servoing overlays (tag outline, target box, centre line). It also
// measures the view (console/core/view_quality.hpp): each frame's age since the robot took it, from
// the capture time the server stamps on its clock, and the frames lost.
#include <cstdint>
#include <span>

#include <opencv2/core.hpp>

#include "console/core/half_block.hpp"
#include "console/core/view.hpp"
#include "console/core/view_quality.hpp"
#include "protocol/clock_sync.hpp"
#include "protocol/frame_assembly.hpp"
#include "protocol/messages.hpp"

namespace fogbot::console {

/// Detections older than this are not outlined: the tag has moved on.
inline constexpr std::int64_t kDetectionsFreshUs = 500'000;

/// The overlays on a width x height frame: the target box (target_size_px, 0 for none) centred,
/// the centre line, and the first tag's outline (and id) when `detections` is fresh and holds a
/// tag. The detections and the target size are in the camera's pixels (detections.width_px wide),
/// the frame is the server's smaller view of it: both are scaled to the frame (unscaled while no
/// detection has said the camera's width).
ImageOverlay camera_overlay(int width_px, int height_px, double target_size_px,
                            const protocol::Detections& detections, bool detections_fresh);

class CameraFeed {
 public:
  /// `decode` false (headless): frames are reassembled for the recording but not decoded.
  explicit CameraFeed(bool decode);

  /// A fragment arrived at now_us. Returns the JPEG of the frame it completed (valid until the next
  /// call), or an empty span. server_clock: the console's clock sync with the server, which converts
  /// the view's capture time (the server's clock, 0 for none: docs/protocol.md) to ours.
  std::span<const std::uint8_t> on_fragment(const protocol::FrameFragment& fragment, std::int64_t now_us,
                                            const protocol::ClockSync& server_clock);
  void on_detections(const protocol::Detections& detections, std::int64_t now_us);
  /// Draws the latest frame into a cols x rows cell grid in view.camera, and the title with its age
  /// and the view's loss (camera_title); leaves the grid alone before the first frame or when there
  /// is no room.
  void render(int cols, int rows, double target_size_px, std::int64_t now_us, ConsoleView& view) const;
  /// The overlays on a width x height frame at now_us, from the latest detections (camera_overlay):
  /// what render() draws, for the recording and the live view.
  [[nodiscard]] ImageOverlay overlay(int width_px, int height_px, double target_size_px, std::int64_t now_us) const;

  [[nodiscard]] std::uint64_t completed() const { return frames_.stats().completed; }
  [[nodiscard]] std::uint64_t decoded() const { return decoded_; }
  [[nodiscard]] std::uint64_t undecodable() const { return undecodable_; }
  /// The view's frames received and lost and their ages (ViewQuality).
  [[nodiscard]] const ViewQuality& quality() const { return quality_; }

 private:
  bool decode_;
  protocol::FrameAssembler frames_;
  cv::Mat grey_;  // the last decoded frame
  protocol::Detections detections_;
  std::int64_t detections_time_us_ = 0;
  std::uint64_t decoded_ = 0;
  std::uint64_t undecodable_ = 0;
  std::uint64_t lost_seen_ = 0;  // the assembler's lost frames already told to quality_
  ViewQuality quality_;
};

}  // namespace fogbot::console
