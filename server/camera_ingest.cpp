#include "server/camera_ingest.hpp"

#include <chrono>
#include <stdexcept>

namespace fogbot::server {

CameraIngest::CameraIngest(const vision::DetectorConfig& detector, vision::ThreadPriority worker_priority,
                           ViewEncoder* views, double view_rate_hz)
    : detector_config_(detector),
      worker_priority_(worker_priority),
      views_(views),
      view_period_us_(static_cast<std::int64_t>(1e6 / view_rate_hz)) {
  if (!(view_rate_hz > 0)) throw std::invalid_argument("view_rate_hz must be > 0");
  detector_config_.validate();
}

CameraIngest::~CameraIngest() = default;

CameraIngest::Camera& CameraIngest::camera_of(std::uint32_t robot_id) {
  auto it = cameras_.find(robot_id);
  if (it == cameras_.end()) it = cameras_.emplace(robot_id, std::make_unique<Camera>()).first;
  return *it->second;
}

bool CameraIngest::view_due(const Camera& camera, std::int64_t now_us) const {
  return views_ != nullptr && now_us - camera.last_view_us >= view_period_us_;
}

FrameIngest CameraIngest::hand_over(std::uint32_t robot_id, Camera& camera, std::int64_t now_us, bool view) {
  const auto frame = camera.assembler.frame();
  ++camera.frames;
  prepare_detector(camera);  // at the first frame: robots that never stream get no detector
  if (!camera.detector) {
    ++camera.frames_before_detector;
    return FrameIngest::no_detector_yet;
  }
  // One copy of the frame, handed over by move: the decode happens on the worker, never here.
  std::vector<std::uint8_t> jpeg(frame.bytes.begin(), frame.bytes.end());
  if (view) {
    camera.last_view_us = now_us;
    views_->submit(robot_id, frame.info.frame_id, frame.info.capture_time_us, jpeg);
  }
  camera.detector->submit(frame.info.frame_id, frame.info.capture_time_us, std::move(jpeg));
  return FrameIngest::submitted;
}

void CameraIngest::prepare_detector(Camera& camera) {
  if (camera.detector || camera.detector_coming.valid()) return;
  // Off the network thread and at the workers' priority: starting a worker's threads and its first
  // allocations would otherwise delay every other peer's commands. The decode table, the costly
  // part, is shared and built at start-up (vision::hold_decode_table). At idle priority the start
  // can wait for the CPU on a saturated machine, which is why the soak runs its servers with
  // --worker-priority normal.
  camera.detector_coming = std::async(std::launch::async, [detector = detector_config_, priority = worker_priority_] {
    vision::name_this_thread("fogbot-det-init");
    vision::apply_to_this_thread(priority);
    return std::make_unique<vision::DetectionWorker>(detector, priority);
  });
}

bool CameraIngest::detector_ready(Camera& camera) {
  if (!camera.detector && camera.detector_coming.valid() &&
      camera.detector_coming.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    camera.detector = camera.detector_coming.get();
    if (camera.model) {
      camera.detector->set_camera(*camera.model);
      camera.model.reset();
    }
    if (camera.restore) {
      camera.detector->restore_tracking(std::move(*camera.restore));
      camera.restore.reset();
    }
  }
  return camera.detector != nullptr;
}

CameraCounts CameraIngest::counts(std::uint32_t robot_id) const {
  const auto it = cameras_.find(robot_id);
  if (it == cameras_.end()) return {};
  return CameraCounts{it->second->frames, it->second->assembler.stats()};
}

std::vector<CameraReport> CameraIngest::report() const {
  std::vector<CameraReport> out;
  for (const auto& [id, camera] : cameras_) {
    if (!camera->detector) continue;
    const auto s = camera->detector->stats();
    out.push_back(CameraReport{id, camera->frames, camera->frames_before_detector, s.submitted, s.dropped, s.processed,
                               s.decode_errors, camera->detector->priority_applied()});
  }
  return out;
}

std::vector<CameraStreamReport> CameraIngest::streams() const {
  std::vector<CameraStreamReport> out;
  for (const auto& [id, camera] : cameras_) {
    if (camera->assembler.stats().fragments == 0) continue;
    out.push_back(CameraStreamReport{id, camera->assembler.stats(), camera->loss.feedback(), &camera->newest_age_ms});
  }
  return out;
}

vision::TrackingState CameraIngest::tracking_state(std::uint32_t robot_id) const {
  const auto it = cameras_.find(robot_id);
  if (it == cameras_.end()) return {};
  if (it->second->detector) return it->second->detector->tracking_state();
  return it->second->restore.value_or(vision::TrackingState{});
}

void CameraIngest::set_camera(std::uint32_t robot_id, const camera::CameraModel& model) {
  Camera& camera = camera_of(robot_id);
  if (camera.detector) {
    camera.detector->set_camera(model);
  } else {
    camera.model = model;
  }
}

void CameraIngest::restore_tracking(std::uint32_t robot_id, const vision::TrackingState& state) {
  Camera& camera = camera_of(robot_id);
  if (camera.detector) {
    camera.detector->restore_tracking(state);
  } else {
    camera.restore = state;
  }
}

}  // namespace fogbot::server
