#include "server/view_encoder.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <stdexcept>

namespace fogbot::server {

ViewEncoder::ViewEncoder(int width_px, int quality, vision::ThreadPriority priority)
    : width_px_(width_px), quality_(quality) {
  if (width_px < 16 || width_px > 640) throw std::invalid_argument("view width must be 16..640 px");
  if (quality < 10 || quality > 100) throw std::invalid_argument("view JPEG quality must be 10..100");
  thread_ = std::thread([this, priority] { run(priority); });
}

ViewEncoder::~ViewEncoder() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  ready_.notify_all();
  thread_.join();
}

void ViewEncoder::submit(std::uint32_t robot_id, std::uint32_t frame_id, std::int64_t capture_us,
                         std::vector<std::uint8_t> jpeg) {
  {
    std::lock_guard lock(mutex_);
    pending_[robot_id] = ViewFrame{robot_id, frame_id, capture_us, 0, 0, std::move(jpeg)};
  }
  ready_.notify_one();
}

std::vector<ViewFrame> ViewEncoder::take() {
  std::lock_guard lock(mutex_);
  std::vector<ViewFrame> out;
  for (auto& [id, frame] : done_) out.push_back(std::move(frame));
  done_.clear();
  return out;
}

std::uint64_t ViewEncoder::encoded() const {
  std::lock_guard lock(mutex_);
  return encoded_;
}

void ViewEncoder::run(vision::ThreadPriority priority) {
  vision::name_this_thread("fogbot-view");
  vision::apply_to_this_thread(priority);  // refused: runs at normal priority, which is only slower for others
  std::unique_lock lock(mutex_);
  while (true) {
    ready_.wait(lock, [&] { return stop_ || !pending_.empty(); });
    if (stop_) return;
    ViewFrame job = std::move(pending_.begin()->second);
    pending_.erase(pending_.begin());
    lock.unlock();
    const cv::Mat full = cv::imdecode(job.jpeg, cv::IMREAD_GRAYSCALE);
    std::vector<std::uint8_t> small_jpeg;
    int w = 0, h = 0;
    if (!full.empty()) {
      w = width_px_;
      h = full.rows * width_px_ / full.cols;
      cv::Mat small;
      cv::resize(full, small, cv::Size(w, h), 0, 0, cv::INTER_AREA);
      cv::imencode(".jpg", small, small_jpeg, {cv::IMWRITE_JPEG_QUALITY, quality_});
    }
    lock.lock();
    if (!small_jpeg.empty()) {
      job.width_px = w;
      job.height_px = h;
      job.jpeg = std::move(small_jpeg);
      done_[job.robot_id] = std::move(job);
      ++encoded_;
    }
  }
}

}  // namespace fogbot::server
