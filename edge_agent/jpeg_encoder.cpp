#include "edge_agent/jpeg_encoder.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <stdexcept>

namespace fogbot::edge {

JpegEncoder::JpegEncoder(int quality) : quality_(quality) {
  if (quality < 10 || quality > 100) throw std::invalid_argument("JPEG quality must be 10..100");
  thread_ = std::thread([this] { run(); });
}

JpegEncoder::~JpegEncoder() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  ready_.notify_all();
  thread_.join();
}

void JpegEncoder::submit(cv::Mat image, std::int64_t capture_us) {
  {
    std::lock_guard lock(mutex_);
    if (pending_) ++dropped_;
    pending_.emplace(std::move(image), capture_us);
  }
  ready_.notify_one();
}

std::optional<CameraImage> JpegEncoder::take() {
  std::lock_guard lock(mutex_);
  auto out = std::move(done_);
  done_.reset();
  return out;
}

void JpegEncoder::set_quality(int quality) { quality_ = std::clamp(quality, 10, 100); }

std::uint64_t JpegEncoder::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

void JpegEncoder::run() {
  std::unique_lock lock(mutex_);
  while (true) {
    ready_.wait(lock, [&] { return stop_ || pending_.has_value(); });
    if (stop_) return;
    auto [image, capture_us] = std::move(*pending_);
    pending_.reset();
    lock.unlock();
    CameraImage out;
    out.capture_us = capture_us;
    out.width_px = image.cols;
    out.height_px = image.rows;
    out.jpeg_quality = quality_;
    cv::imencode(".jpg", image, out.jpeg, {cv::IMWRITE_JPEG_QUALITY, out.jpeg_quality});
    lock.lock();
    if (done_) ++dropped_;
    done_ = std::move(out);
  }
}

}  // namespace fogbot::edge
