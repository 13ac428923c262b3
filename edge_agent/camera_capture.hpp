#pragma once
// A real camera on the robot's computer, beside fogbot-edge: a V4L2 device (/dev/video0, or its index),
// or for tests and replays a video file or an image sequence ("frames/%04d.png"), all through OpenCV's
// VideoCapture. Frames are read on a thread of their own (a file or a sequence paced at rate_hz) and
// JPEG-encoded on the encoder's thread, newest frame winning at each step, so the 200 Hz tick only
// takes what is ready. Capture times are the frame's own: the driver's buffer time where the backend
// gives one (V4L2's CAP_PROP_POS_MSEC, on CLOCK_MONOTONIC like the edge's clock), else the read time
// minus latency_us. A source that stops delivering (unplugged, a file that ended) is reported
// stopped and the edge keeps running: the pickup controller sees "no camera frames".
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "edge_agent/balancer.hpp"
#include "edge_agent/jpeg_encoder.hpp"

namespace fogbot::edge {

/// What to open and how.
struct CameraCaptureConfig {
  /// A device path (/dev/videoN), a device index ("0"), a video file, or an image sequence pattern
  /// with a printf-style number ("frames/%04d.png", read from its lowest number on).
  std::string source;
  int width_px = 0;   ///< asked of a device (0: its own); frames of another size are resized to it
  int height_px = 0;
  /// A device's frame rate asked of it (0: its own), and the pace of a file or a sequence (0: 15 Hz).
  double rate_hz = 0;
  int jpeg_quality = 60;
  /// From the light hitting the sensor to the frame's read, where the backend gives no buffer time.
  std::int64_t latency_us = 30'000;
  /// Consecutive failed reads of a device before it counts as stopped (a file stops at its end).
  int max_failed_reads = 30;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// Whether the source is a device (else a file or a sequence).
bool is_device_source(const std::string& source);

/// How the capture is doing, for the report and telemetry.
struct CameraCaptureStatus {
  bool stopped = false;
  std::string why_stopped;       ///< "the sequence ended", "the device stopped delivering", ...
  std::uint64_t frames_read = 0;
  std::uint64_t frames_resized = 0;
  std::uint64_t buffer_times = 0;  ///< frames stamped with the driver's buffer time
  std::uint64_t encode_dropped = 0;
};

/// The capture thread and the encoder around one VideoCapture.
class CameraCapture {
 public:
  /// Opens the source and reads its first frame; throws std::invalid_argument with the reason when
  /// it cannot be opened or yields no frame (a missing device, an unreadable file): fogbot-edge then
  /// exits 2. `now_us` is the edge's clock (CLOCK_MONOTONIC, transport::now_us).
  CameraCapture(const CameraCaptureConfig& config, std::int64_t (*now_us)());
  ~CameraCapture();
  CameraCapture(const CameraCapture&) = delete;
  CameraCapture& operator=(const CameraCapture&) = delete;

  /// The newest encoded frame, if one finished since the last call. Never blocks on capture.
  std::optional<CameraImage> take();
  /// The JPEG quality of the frames from now on (the stream's rate adaptation).
  void set_jpeg_quality(int quality) { encoder_.set_quality(quality); }
  [[nodiscard]] CameraCaptureStatus status() const;
  [[nodiscard]] bool stopped() const { return stopped_.load(); }
  /// The frames' size (the first frame's, or the asked size).
  [[nodiscard]] int width_px() const { return width_px_; }
  [[nodiscard]] int height_px() const { return height_px_; }
  [[nodiscard]] nlohmann::json report() const;

 private:
  struct Source;
  void run();

  CameraCaptureConfig config_;
  std::int64_t (*now_us_)();
  std::unique_ptr<Source> source_;
  int width_px_ = 0, height_px_ = 0;
  JpegEncoder encoder_;
  mutable std::mutex mutex_;
  CameraCaptureStatus status_;
  std::atomic<bool> stopped_{false};
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: started once everything above exists
};

}  // namespace fogbot::edge
