// Writes a sample console recording (every channel, a real JPEG camera frame) for the independent
// @mcap/core reader test: mcap_sample OUT.mcap
#include <array>
#include <fstream>
#include <iostream>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "console/core/recording.hpp"
#include "console/core/session_records.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: mcap_sample OUT.mcap\n";
    return 2;
  }
  std::ofstream file(argv[1], std::ios::binary);
  if (!file) {
    std::cerr << "cannot open " << argv[1] << "\n";
    return 1;
  }
  using fogbot::console::SessionChannel;
  namespace console = fogbot::console;
  console::SessionRecorder recorder(file);
  const auto record = [&](SessionChannel channel, std::uint64_t t, const nlohmann::json& message) {
    recorder.record(channel, t, message.dump());
  };
  const std::uint64_t t0 = 1'700'000'000'000'000'000ULL;
  cv::Mat image(120, 160, CV_8UC1, cv::Scalar(90));
  cv::rectangle(image, cv::Rect(60, 40, 40, 40), cv::Scalar(255), cv::FILLED);
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
  for (int i = 0; i < 10; ++i) {
    const std::uint64_t t = t0 + static_cast<std::uint64_t>(i) * 20'000'000ULL;
    console::Command drive;
    drive.kind = console::CommandKind::drive;
    drive.drive.linear_mps = 0.3;
    record(SessionChannel::command, t, console::command_record(drive));
    record(SessionChannel::telemetry, t,
           {{"robot_time_us", i * 20000}, {"liveness", "active"}, {"estopped", false},
            {"fell", false}, {"linear_mps", 0.29}, {"yaw_rate_radps", 0.0},
            {"height_m", 0.5}, {"lean_rad", 0.01}, {"window_ms", 250.0}});
    record(SessionChannel::pose, t, console::frame_transform_record(t, "odom", "base_link", 0.01 * i, 0, 0.1 * i));
  }
  console::LinkView link;
  link.session_up = true;
  record(SessionChannel::link, t0, console::link_record(link));
  record(SessionChannel::detections, t0, {{"frame_id", 1}, {"width_px", 160},
                                          {"height_px", 120}, {"tags", nlohmann::json::array()}});
  record(SessionChannel::pickup, t0, {{"phase", "approach"}, {"tag_id", 0}, {"size_px", 40.0},
                                      {"target_size_px", 80.0}, {"error_x_px", 1.0},
                                      {"error_y_px", 2.0}, {"elapsed_s", 1.0}});
  record(SessionChannel::log, t0, console::log_record(t0, console::LogLevel::warning, "e-stop latched", "robot"));
  console::ImageOverlay overlay;
  overlay.target_centre_x_px = 79.5;
  overlay.target_centre_y_px = 59.5;
  overlay.target_size_px = 40;
  overlay.tag_corners_px = std::array<console::PointPx, 4>{{{60, 40}, {99, 40}, {99, 79}, {60, 79}}};
  overlay.tag_id = 0;
  for (const std::uint64_t t : {t0, t0 + std::uint64_t{100'000'000}}) {
    record(SessionChannel::camera, t, console::compressed_image_record(t, "camera", jpeg));
    record(SessionChannel::annotations, t, console::image_annotations_record(t, overlay, 160, 120));
  }
  if (recorder.finish() != fogbot::console::McapResult::ok) return 1;
  std::cout << recorder.messages() << " messages\n";
  return 0;
}
