#include "edge_agent/camera_capture.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace fogbot::edge {
namespace {

constexpr double kDefaultReplayRateHz = 15.0;
// A driver's buffer time is trusted when it lies within this of the read time (the V4L2 backend
// reports CLOCK_MONOTONIC milliseconds; a backend that reports something else is caught by this).
constexpr std::int64_t kBufferTimeWindowUs = 1'000'000;

bool all_digits(const std::string& text) {
  return !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
}

}  // namespace

bool is_device_source(const std::string& source) {
  return all_digits(source) || source.rfind("/dev/", 0) == 0;
}

void CameraCaptureConfig::validate() const {
  if (source.empty()) throw std::invalid_argument("camera source must not be empty");
  if (width_px < 0 || width_px > 8192 || height_px < 0 || height_px > 8192 || ((width_px == 0) != (height_px == 0))) {
    throw std::invalid_argument("camera size must be WxH within 8192x8192 (or 0x0: the source's own)");
  }
  if (!(std::isfinite(rate_hz) && rate_hz >= 0 && rate_hz <= 240)) {
    throw std::invalid_argument("camera rate_hz must be in [0, 240]");
  }
  if (jpeg_quality < 10 || jpeg_quality > 100) throw std::invalid_argument("camera jpeg_quality must be 10..100");
  if (latency_us < 0 || latency_us > 1'000'000) throw std::invalid_argument("camera latency must be 0..1000 ms");
  if (max_failed_reads < 1) throw std::invalid_argument("camera max_failed_reads must be >= 1");
}

struct CameraCapture::Source {
  cv::VideoCapture capture;
  cv::Mat first;  // the first frame, read at opening to prove the source works
  bool device = false;
};

CameraCapture::CameraCapture(const CameraCaptureConfig& config, std::int64_t (*now_us)())
    : config_((config.validate(), config)),
      now_us_(now_us),
      source_(std::make_unique<Source>()),
      encoder_(config.jpeg_quality) {
  Source& s = *source_;
  s.device = is_device_source(config_.source);
  bool opened = false;
  try {
    if (all_digits(config_.source)) {
      opened = s.capture.open(std::stoi(config_.source), cv::CAP_V4L2);
    } else {
      opened = s.capture.open(config_.source, s.device ? cv::CAP_V4L2 : cv::CAP_ANY);
    }
    if (opened && s.device) {
      if (config_.width_px > 0) {
        s.capture.set(cv::CAP_PROP_FRAME_WIDTH, config_.width_px);
        s.capture.set(cv::CAP_PROP_FRAME_HEIGHT, config_.height_px);
      }
      if (config_.rate_hz > 0) s.capture.set(cv::CAP_PROP_FPS, config_.rate_hz);
    }
    if (opened) opened = s.capture.read(s.first) && !s.first.empty();
  } catch (const cv::Exception& e) {
    throw std::invalid_argument("camera " + config_.source + ": " + e.what());
  }
  if (!opened) {
    throw std::invalid_argument("camera " + config_.source + ": cannot be opened or yields no frame" +
                                (s.device ? " (is the device there, and readable?)" : ""));
  }
  width_px_ = config_.width_px > 0 ? config_.width_px : s.first.cols;
  height_px_ = config_.height_px > 0 ? config_.height_px : s.first.rows;
  thread_ = std::thread([this] { run(); });
}

CameraCapture::~CameraCapture() {
  stop_ = true;
  thread_.join();
}

std::optional<CameraImage> CameraCapture::take() { return encoder_.take(); }

CameraCaptureStatus CameraCapture::status() const {
  const std::lock_guard lock(mutex_);
  CameraCaptureStatus s = status_;
  s.encode_dropped = encoder_.dropped();
  return s;
}

nlohmann::json CameraCapture::report() const {
  const CameraCaptureStatus s = status();
  return {{"source", config_.source},
          {"width_px", width_px_},
          {"height_px", height_px_},
          {"frames_read", s.frames_read},
          {"frames_resized", s.frames_resized},
          {"buffer_times", s.buffer_times},
          {"encode_dropped", s.encode_dropped},
          {"stopped", s.stopped},
          {"why_stopped", s.why_stopped}};
}

void CameraCapture::run() {
  Source& s = *source_;
  const double rate_hz = config_.rate_hz > 0 ? config_.rate_hz : kDefaultReplayRateHz;
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  cv::Mat frame = std::move(s.first);
  int failed = 0;
  while (!stop_) {
    if (frame.empty()) {
      // A device blocks in read() until its next frame; a file or a sequence is paced at rate_hz.
      if (!s.device) {
        next += period;
        std::this_thread::sleep_until(next);
        if (stop_) break;
      }
      bool ok = false;
      try {
        ok = s.capture.read(frame) && !frame.empty();
      } catch (const cv::Exception&) {
        ok = false;
      }
      if (!ok) {
        frame.release();
        if (!s.device || ++failed >= config_.max_failed_reads) {
          const std::lock_guard lock(mutex_);
          status_.stopped = true;
          status_.why_stopped = s.device ? "the device stopped delivering frames" : "the file or sequence ended";
          stopped_ = true;
          return;
        }
        continue;
      }
      failed = 0;
    }
    const std::int64_t read_us = now_us_();
    std::int64_t capture_us = read_us - config_.latency_us;
    bool buffer_time = false;
    if (s.device) {
      const double buffer_ms = s.capture.get(cv::CAP_PROP_POS_MSEC);
      const auto buffer_us = static_cast<std::int64_t>(buffer_ms * 1000.0);
      if (buffer_ms > 0 && std::llabs(read_us - buffer_us) < kBufferTimeWindowUs && buffer_us <= read_us) {
        capture_us = buffer_us;
        buffer_time = true;
      }
    }
    // Grey, as the server detects on grey and the simulated camera sends: a third of the bytes.
    // Fresh buffers each frame: the encoder holds the last one.
    if (frame.channels() != 1) {
      cv::Mat grey;
      cv::cvtColor(frame, grey, frame.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
      frame = grey;
    }
    bool resized = false;
    if (frame.cols != width_px_ || frame.rows != height_px_) {
      cv::Mat sized;
      cv::resize(frame, sized, cv::Size(width_px_, height_px_), 0, 0, cv::INTER_AREA);
      frame = sized;
      resized = true;
    }
    {
      const std::lock_guard lock(mutex_);
      ++status_.frames_read;
      status_.frames_resized += resized ? 1U : 0U;
      status_.buffer_times += buffer_time ? 1U : 0U;
    }
    encoder_.submit(std::move(frame), capture_us);
    frame = cv::Mat();
  }
}

}  // namespace fogbot::edge
