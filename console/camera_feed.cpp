#include "console/camera_feed.hpp"

#include <opencv2/imgcodecs.hpp>

#include <array>

namespace fogbot::console {

ImageOverlay camera_overlay(int width_px, int height_px, double target_size_px,
                            const protocol::Detections& detections, bool detections_fresh) {
  const double scale = detections.width_px > 0 ? width_px / static_cast<double>(detections.width_px) : 1.0;
  // A pixel centre p of the camera image is at (p + 0.5) * scale - 0.5 in the frame.
  const auto to_frame = [scale](double p) { return (p + 0.5) * scale - 0.5; };
  ImageOverlay overlay;
  overlay.centre_line = true;
  overlay.target_centre_x_px = (width_px - 1) / 2.0;
  overlay.target_centre_y_px = (height_px - 1) / 2.0;
  overlay.target_size_px = target_size_px * scale;
  if (detections_fresh && detections.count > 0) {
    const auto& corners_px = detections.tags[0].corners_px;
    std::array<PointPx, 4> corners{};
    for (std::size_t i = 0; i < corners.size(); ++i) {
      corners[i] = {to_frame(corners_px[2 * i]), to_frame(corners_px[2 * i + 1])};
    }
    overlay.tag_corners_px = corners;
    overlay.tag_id = detections.tags[0].id;
  }
  return overlay;
}

CameraFeed::CameraFeed(bool decode) : decode_(decode), frames_(protocol::AssemblerConfig{}) {}

std::span<const std::uint8_t> CameraFeed::on_fragment(const protocol::FrameFragment& fragment,
                                                      std::int64_t now_us,
                                                      const protocol::ClockSync& server_clock) {
  const protocol::FrameAssembler::Result result = frames_.add(fragment, now_us);
  // Frames begun and never completed: evicted by newer ones or aged out, or refused by the decoder.
  const protocol::FrameAssembler::Stats& stats = frames_.stats();
  const std::uint64_t lost = stats.evicted_incomplete + stats.recovery_failed;
  if (lost > lost_seen_) quality_.on_lost(now_us, lost - lost_seen_);
  lost_seen_ = lost;
  if (result != protocol::FrameAssembler::Result::complete) return {};
  const auto frame = frames_.frame();
  // 0: the server had no clock sync with the robot yet; without ours, no conversion either.
  std::optional<std::int64_t> taken_us;
  if (frame.info.capture_time_us != 0 && server_clock.valid()) {
    taken_us = server_clock.to_local(frame.info.capture_time_us);
  }
  if (!decode_) {
    quality_.on_frame(now_us, taken_us);
    return frame.bytes;
  }
  // imdecode only reads its input; the const_cast is for cv::Mat's constructor.
  const cv::Mat encoded(1, static_cast<int>(frame.bytes.size()), CV_8UC1,
                        const_cast<std::uint8_t*>(frame.bytes.data()));
  cv::Mat grey = cv::imdecode(encoded, cv::IMREAD_GRAYSCALE);
  if (grey.empty()) {
    ++undecodable_;
    quality_.on_lost(now_us, 1);  // whole but not shown
  } else {
    ++decoded_;
    grey_ = grey;
    quality_.on_frame(now_us, taken_us);
  }
  return frame.bytes;
}

void CameraFeed::on_detections(const protocol::Detections& detections, std::int64_t now_us) {
  detections_ = detections;
  detections_time_us_ = now_us;
}

void CameraFeed::render(int cols, int rows, double target_size_px, std::int64_t now_us,
                        ConsoleView& view) const {
  view.camera_title = camera_title(quality_.snapshot(now_us));
  if (grey_.empty() || cols <= 0) return;
  const ImageOverlay drawn = overlay(grey_.cols, grey_.rows, target_size_px, now_us);
  const GrayImageView image{grey_.cols, grey_.rows, std::span<const std::uint8_t>(grey_.data, grey_.total())};
  view.camera = render_half_blocks(image, cols, rows, drawn);
}

ImageOverlay CameraFeed::overlay(int width_px, int height_px, double target_size_px, std::int64_t now_us) const {
  return camera_overlay(width_px, height_px, target_size_px, detections_,
                        now_us - detections_time_us_ < kDetectionsFreshUs);
}

}  // namespace fogbot::console
