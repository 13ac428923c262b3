// A real camera through OpenCV's VideoCapture, on image sequences written here (no device on the
// test machine): frames delivered in order at the given pace and size, stamped with the read time
// minus the latency, the end of the sequence reported as a stop, a missing source refused.
#include "edge_agent/camera_capture.hpp"

#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace fogbot::edge {
namespace {

namespace fs = std::filesystem;

std::int64_t fake_now_us() { return 5'000'000; }

class CameraCaptureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "fogbot-camera-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    // Five 320x240 frames whose grey level is 40 * (index + 1): 40, 80, ..., 200.
    for (int i = 0; i < 5; ++i) {
      cv::Mat frame(240, 320, CV_8UC3, cv::Scalar::all(40 * (i + 1)));
      ASSERT_TRUE(cv::imwrite((dir_ / ("f" + std::to_string(1000 + i).substr(1) + ".png")).string(), frame));
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string sequence() const { return (dir_ / "f%03d.png").string(); }

  // Takes frames until the capture stops (bounded: the sequence has 5 frames at 100 Hz).
  std::vector<CameraImage> drain(CameraCapture& capture) {
    std::vector<CameraImage> frames;
    for (int i = 0; i < 400 && !(capture.stopped() && frames.size() >= 1); ++i) {
      if (auto f = capture.take()) frames.push_back(std::move(*f));
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (auto f = capture.take()) frames.push_back(std::move(*f));
    return frames;
  }

  fs::path dir_;
};

TEST_F(CameraCaptureTest, ASequenceIsStreamedResizedStampedAndReportedStoppedAtItsEnd) {
  CameraCaptureConfig config;
  config.source = sequence();
  config.width_px = 160;
  config.height_px = 120;
  config.rate_hz = 100;
  config.latency_us = 30'000;
  CameraCapture capture(config, &fake_now_us);
  EXPECT_EQ(capture.width_px(), 160);
  const std::vector<CameraImage> frames = drain(capture);
  ASSERT_TRUE(capture.stopped());
  ASSERT_FALSE(frames.empty());
  const CameraCaptureStatus status = capture.status();
  EXPECT_EQ(status.frames_read, 5u);
  EXPECT_EQ(status.frames_resized, 5u);
  EXPECT_EQ(status.why_stopped, "the file or sequence ended");
  for (const CameraImage& f : frames) {
    EXPECT_EQ(f.width_px, 160);
    EXPECT_EQ(f.height_px, 120);
    EXPECT_EQ(f.capture_us, 5'000'000 - 30'000);  // no buffer time from files: the read time - latency
    const cv::Mat grey = cv::imdecode(f.jpeg, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty());
  }
  // Newest wins: whatever was taken last is the last frame of the sequence (grey 200).
  const cv::Mat last = cv::imdecode(frames.back().jpeg, cv::IMREAD_GRAYSCALE);
  EXPECT_NEAR(cv::mean(last)[0], 200, 2);
  EXPECT_EQ(capture.report()["stopped"], true);
}

TEST_F(CameraCaptureTest, AMissingSourceIsRefusedWithTheReason) {
  CameraCaptureConfig config;
  config.source = (dir_ / "none%03d.png").string();
  try {
    CameraCapture capture(config, &fake_now_us);
    FAIL() << "opened a sequence that does not exist";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be opened or yields no frame"), std::string::npos) << e.what();
  }
  config.source = "/dev/video97";  // no such device on this machine
  EXPECT_THROW(CameraCapture(config, &fake_now_us), std::invalid_argument);
}

TEST(CameraCaptureConfig, BadValuesAreRefused) {
  CameraCaptureConfig c;
  EXPECT_THROW(c.validate(), std::invalid_argument);  // no source
  c.source = "0";
  EXPECT_NO_THROW(c.validate());
  EXPECT_TRUE(is_device_source("0"));
  EXPECT_TRUE(is_device_source("/dev/video2"));
  EXPECT_FALSE(is_device_source("frames/%04d.png"));
  c.width_px = 640;  // a width without a height
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.height_px = 480;
  c.jpeg_quality = 5;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::edge
