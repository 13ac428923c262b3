#pragma once
// JPEG encoding of camera frames on a thread of its own, so that the 200 Hz tick only hands over a
// rendered image. Newest frame wins: a frame not yet encoded when the next arrives is dropped.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <thread>

#include <opencv2/core.hpp>

#include "edge_agent/balancer.hpp"

namespace fogbot::edge {

class JpegEncoder {
 public:
  explicit JpegEncoder(int quality);
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;

  /// Hands over an image (moved, not copied) with its capture time.
  void submit(cv::Mat image, std::int64_t capture_us);
  /// The newest encoded frame, if one finished since the last call.
  std::optional<CameraImage> take();
  [[nodiscard]] std::uint64_t dropped() const;
  /// The quality of the frames encoded from now on (clamped to 10..100): the stream's rate
  /// adaptation turns it down on a slow link. Safe from any thread.
  void set_quality(int quality);

 private:
  void run();
  std::atomic<int> quality_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::optional<std::pair<cv::Mat, std::int64_t>> pending_;
  std::optional<CameraImage> done_;
  std::uint64_t dropped_ = 0;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace fogbot::edge
