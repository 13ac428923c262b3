#pragma once
// The camera side of the server's network thread: per robot, reassembles the camera fragments, hands
// each whole frame to that robot's detection worker (started off the network thread at the robot's
// first frame, so that robots that never stream get none) and, at the view rate while operators
// watch, to the view encoder. The decode and the search happen on the workers, never here.
#include <cstdint>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "protocol/frame_assembly.hpp"
#include "server/server_report.hpp"
#include "server/server_trace.hpp"
#include "server/view_encoder.hpp"
#include "server/vision/detection_worker.hpp"

namespace fogbot::server {

/// What a fragment did.
enum class FrameIngest : std::uint8_t {
  incomplete,       // the frame is not whole yet (or the fragment was refused: the assembler counts it)
  no_detector_yet,  // a whole frame, dropped: the robot's worker is still starting
  submitted,        // a whole frame, handed to the robot's worker
};

/// Every robot's camera stream on the network thread: see the top of this file.
class CameraIngest {
 public:
  /// views: where camera views go (nullptr: none); it must outlive this.
  CameraIngest(const vision::DetectorConfig& detector, vision::ThreadPriority worker_priority, ViewEncoder* views,
               double view_rate_hz);
  ~CameraIngest();
  CameraIngest(const CameraIngest&) = delete;
  CameraIngest& operator=(const CameraIngest&) = delete;

  /// A camera fragment of robot_id. watched() says whether operators are bound to the robot; it is
  /// asked only when a view is due.
  template <typename Watched>
  FrameIngest on_fragment(std::uint32_t robot_id, const protocol::FrameFragment& fragment, std::int64_t now_us,
                          Watched&& watched) {
    Camera& camera = camera_of(robot_id);
    if (camera.assembler.add(fragment, now_us) != protocol::FrameAssembler::Result::complete) {
      return FrameIngest::incomplete;
    }
    return hand_over(robot_id, camera, now_us, view_due(camera, now_us) && watched());
  }

  /// Takes up the workers that finished starting, then calls use(robot_id, result) for every
  /// detection result ready.
  template <typename Use>
  void take_results(Use&& use) {
    for (auto& [id, camera] : cameras_) {
      if (!detector_ready(*camera)) continue;
      while (auto result = camera->detector->take_result()) use(id, *result);
    }
  }

  [[nodiscard]] CameraCounts counts(std::uint32_t robot_id) const;
  /// Robots whose worker has started.
  [[nodiscard]] std::vector<CameraReport> report() const;

  /// The camera model robot_id's detection undistorts tag corners with (its CameraInfo), applied
  /// now or when its worker has started.
  void set_camera(std::uint32_t robot_id, const camera::CameraModel& model);

  /// The search state of robot_id's detection (RobotCloudState::roi).
  [[nodiscard]] vision::TrackingState tracking_state(std::uint32_t robot_id) const;
  /// Continues robot_id's detection from a snapshot (applied when its worker has started).
  void restore_tracking(std::uint32_t robot_id, const vision::TrackingState& state);

 private:
  struct Camera {
    protocol::FrameAssembler assembler{protocol::AssemblerConfig{}};
    std::unique_ptr<vision::DetectionWorker> detector;
    std::future<std::unique_ptr<vision::DetectionWorker>> detector_coming;
    std::optional<vision::TrackingState> restore;  // for the worker, once it has started
    std::optional<camera::CameraModel> model;      // likewise
    std::uint64_t frames = 0, frames_before_detector = 0;
    std::int64_t last_view_us = 0;
  };

  Camera& camera_of(std::uint32_t robot_id);
  [[nodiscard]] bool view_due(const Camera& camera, std::int64_t now_us) const;
  FrameIngest hand_over(std::uint32_t robot_id, Camera& camera, std::int64_t now_us, bool view);
  /// Starts building the robot's detection worker off the network thread, once.
  void prepare_detector(Camera& camera);
  bool detector_ready(Camera& camera);

  vision::DetectorConfig detector_config_;
  vision::ThreadPriority worker_priority_;
  ViewEncoder* views_;
  std::int64_t view_period_us_;
  std::map<std::uint32_t, std::unique_ptr<Camera>> cameras_;
};

}  // namespace fogbot::server
