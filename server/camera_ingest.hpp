#pragma once
// The camera side of the server's network thread: per robot, reassembles the camera fragments, hands
// each whole frame to that robot's detection worker (started off the network thread at the robot's
// first frame, so that robots that never stream get none) and, at the view rate while operators
// watch, to the view encoder. The decode and the search happen on the workers, never here. It also
// measures each stream's fragment loss for the edge's FEC policy (CameraFeedback every 250 ms) and
// samples the age of the newest usable frame for the report. On a relay node with detection workers
// (enable_offload), frames go to the workers when the OffloadSchedule says so, with the robot's
// camera model and search state, and the workers' replies come back as the robot's results
// (docs/fleet.md, "Detection workers").
#include <array>
#include <cstdint>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocol/fragment_loss.hpp"
#include "protocol/frame_assembly.hpp"
#include "protocol/stream_rate.hpp"
#include "server/detect/detect_job.hpp"
#include "server/detect/offload_policy.hpp"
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

  /// A camera fragment of robot_id, sent at sent_us on the robot's clock (its header time).
  /// watched() says whether operators are bound to the robot; it is asked only when a view is due.
  template <typename Watched>
  FrameIngest on_fragment(std::uint32_t robot_id, const protocol::FrameFragment& fragment, std::int64_t sent_us,
                          std::int64_t now_us, Watched&& watched) {
    Camera& camera = camera_of(robot_id);
    camera.loss.on_fragment(fragment);
    camera.rate.on_datagram(protocol::fragment_wire_bytes(fragment), sent_us, now_us);
    if (camera.assembler.add(fragment, now_us) != protocol::FrameAssembler::Result::complete) {
      return FrameIngest::incomplete;
    }
    camera.have_frame = true;
    camera.newest_capture_us = camera.assembler.frame().info.capture_time_us;
    return hand_over(robot_id, camera, now_us, view_due(camera, now_us) && watched());
  }

  /// Per streaming robot: every 250 ms, send(robot_id, CameraFeedback) with its loss counts; every
  /// 10 ms, the age of its newest usable frame, taking its capture time into the server's clock with
  /// to_server_clock(robot_id, capture_us) (a std::optional<std::int64_t>: none while the robot's
  /// clock is not synchronised, and no sample is taken).
  template <typename Send, typename ToServerClock>
  void on_service_tick(std::int64_t now_us, Send&& send, ToServerClock&& to_server_clock) {
    if (offload_) offload_tick(now_us);
    for (auto& [id, camera] : cameras_) {
      if (camera->assembler.stats().fragments == 0) continue;  // made by set_camera: no stream yet
      if (now_us >= camera->next_feedback_us) {
        camera->next_feedback_us = now_us + kFeedbackPeriodUs;
        protocol::CameraFeedback feedback = camera->loss.feedback();
        feedback.rate = camera->rate.report();
        send(id, feedback);
      }
      if (camera->have_frame && now_us >= camera->next_age_sample_us) {
        camera->next_age_sample_us = now_us + kAgeSamplePeriodUs;
        if (const auto captured = to_server_clock(id, camera->newest_capture_us)) {
          camera->newest_age_ms.add(static_cast<double>(now_us - *captured) / 1000.0);
        }
      }
    }
  }

  /// Takes up the workers that finished starting, then calls use(robot_id, result) for every
  /// detection result ready (the detection workers' answers too).
  template <typename Use>
  void take_results(Use&& use) {
    for (auto& [id, camera] : cameras_) {
      if (!detector_ready(*camera)) continue;
      while (auto result = camera->detector->take_result()) use(id, *result);
    }
    if (offload_) {
      for (const auto& [id, result] : offload_->ready) use(id, result);
      offload_->ready.clear();
    }
  }

  /// Hands frames to the fleet's detection workers as `config` decides: publish_job(bytes) sends a
  /// signed job (false: it was not queued). node_key signs jobs and verifies replies; first_job_id as
  /// in detect::OffloadSchedule. Validates config (std::invalid_argument). Call once, before frames.
  void enable_offload(const detect::OffloadConfig& config, std::uint32_t node_id, const protocol::Key& node_key,
                      std::uint64_t first_job_id, std::function<bool(std::vector<std::uint8_t>)> publish_job);
  /// A worker's reply (any bytes: refused ones are counted by reason).
  void on_detect_reply(std::span<const std::uint8_t> bytes, std::int64_t now_us);
  /// The report's "detect_offload" section (nothing without enable_offload).
  [[nodiscard]] std::optional<nlohmann::json> offload_report(std::int64_t now_us) const;

  [[nodiscard]] CameraCounts counts(std::uint32_t robot_id) const;
  /// Robots whose worker has started.
  [[nodiscard]] std::vector<CameraReport> report() const;
  /// Every robot that streamed: its frames, their recovery and loss; views into this object.
  [[nodiscard]] std::vector<CameraStreamReport> streams() const;

  /// The camera model robot_id's detection undistorts tag corners with (its CameraInfo), applied
  /// now or when its worker has started.
  void set_camera(std::uint32_t robot_id, const camera::CameraModel& model);

  /// The search state of robot_id's detection (RobotCloudState::roi).
  [[nodiscard]] vision::TrackingState tracking_state(std::uint32_t robot_id) const;
  /// Continues robot_id's detection from a snapshot (applied when its worker has started).
  void restore_tracking(std::uint32_t robot_id, const vision::TrackingState& state);

 private:
  static constexpr std::int64_t kFeedbackPeriodUs = 250'000;
  static constexpr std::int64_t kAgeSamplePeriodUs = 10'000;

  struct Camera {
    protocol::FrameAssembler assembler{protocol::AssemblerConfig{}};
    protocol::FragmentLossMeter loss;
    protocol::StreamRateMeter rate;
    std::int64_t next_feedback_us = 0, next_age_sample_us = 0;
    bool have_frame = false;
    std::int64_t newest_capture_us = 0;  // the robot's clock
    ReportSamples newest_age_ms;
    std::unique_ptr<vision::DetectionWorker> detector;
    std::future<std::unique_ptr<vision::DetectionWorker>> detector_coming;
    std::optional<vision::TrackingState> restore;  // for the worker, once it has started
    std::optional<camera::CameraModel> model;      // likewise
    camera::CameraModel current_model;             // the newest model (what offloaded frames carry)
    std::uint64_t frames = 0, frames_before_detector = 0;
    std::int64_t last_view_us = 0;
  };

  Camera& camera_of(std::uint32_t robot_id);
  [[nodiscard]] bool view_due(const Camera& camera, std::int64_t now_us) const;
  FrameIngest hand_over(std::uint32_t robot_id, Camera& camera, std::int64_t now_us, bool view);
  /// Offloaded frames past their deadline, and the gate's load sample every 100 ms.
  void offload_tick(std::int64_t now_us);
  /// Carries out where the offload schedule sent a frame.
  FrameIngest carry_out(detect::FrameStep step, std::int64_t now_us);
  /// The load the offload gate judges: the local workers' frames and drops, this process's CPU.
  [[nodiscard]] detect::LoadSample load_sample() const;
  /// Starts building the robot's detection worker off the network thread, once.
  void prepare_detector(Camera& camera);
  bool detector_ready(Camera& camera);

  vision::DetectorConfig detector_config_;
  vision::ThreadPriority worker_priority_;
  ViewEncoder* views_;
  std::int64_t view_period_us_;
  std::map<std::uint32_t, std::unique_ptr<Camera>> cameras_;

  struct Offload {
    Offload(const detect::OffloadConfig& config, std::uint64_t first_job_id) : schedule(config, first_job_id) {}
    detect::OffloadSchedule schedule;
    std::uint32_t node_id = 0;
    protocol::Keyring own_key;  // this node's key only: a reply for another node is refused
    std::function<bool(std::vector<std::uint8_t>)> publish_job;
    std::vector<std::pair<std::uint32_t, vision::DetectionResult>> ready;  // replies for take_results
    std::array<std::uint64_t, detect::kDetectRejectReasons> reply_rejects{};
    std::uint64_t publish_refused = 0, encode_failed = 0, answered_with_error = 0;
    std::int64_t next_sample_us = 0, deadline_us = 0;
    std::vector<detect::FrameStep> steps;  // reused
    std::vector<std::pair<std::uint32_t, vision::TrackingState>> idle;  // reused: local workers now idle
  };
  std::optional<Offload> offload_;
};

}  // namespace fogbot::server
