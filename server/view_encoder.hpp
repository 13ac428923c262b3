#pragma once
// The operator's camera view: robot frames decoded, downscaled and re-encoded as small JPEGs on a
// thread of their own, never on the network thread. Newest frame wins per robot.
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "server/vision/thread_priority.hpp"

namespace fogbot::server {

struct ViewFrame {
  std::uint32_t robot_id = 0;
  std::uint32_t frame_id = 0;
  std::int64_t capture_us = 0;  // robot clock, passed through
  int width_px = 0, height_px = 0;
  std::vector<std::uint8_t> jpeg;
};

class ViewEncoder {
 public:
  /// Starts the thread ("fogbot-view") at `priority`. Throws std::invalid_argument on a bad size or quality.
  ViewEncoder(int width_px, int quality, vision::ThreadPriority priority = vision::ThreadPriority::normal);
  ~ViewEncoder();
  ViewEncoder(const ViewEncoder&) = delete;
  ViewEncoder& operator=(const ViewEncoder&) = delete;

  void submit(std::uint32_t robot_id, std::uint32_t frame_id, std::int64_t capture_us, std::vector<std::uint8_t> jpeg);
  /// Finished views, at most one per robot.
  std::vector<ViewFrame> take();
  [[nodiscard]] std::uint64_t encoded() const;

 private:
  void run(vision::ThreadPriority priority);
  const int width_px_;
  const int quality_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::map<std::uint32_t, ViewFrame> pending_, done_;
  std::uint64_t encoded_ = 0;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace fogbot::server
