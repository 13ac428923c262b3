#include "server/camera_ingest.hpp"

#include <sys/resource.h>

#include <chrono>
#include <stdexcept>
#include <thread>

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
  if (offload_) {
    // The local worker's state may leave with this frame only when it has nothing in hand.
    std::optional<vision::TrackingState> idle_state;
    if (camera.detector->wait_idle(std::chrono::milliseconds(0))) idle_state = camera.detector->tracking_state();
    return carry_out(offload_->schedule.on_frame(
        robot_id, detect::Frame{frame.info.frame_id, frame.info.capture_time_us, std::move(jpeg)}, now_us, idle_state),
        now_us);
  }
  camera.detector->submit(frame.info.frame_id, frame.info.capture_time_us, std::move(jpeg));
  return FrameIngest::submitted;
}

void CameraIngest::enable_offload(const detect::OffloadConfig& config, std::uint32_t node_id,
                                  const protocol::Key& node_key, std::uint64_t first_job_id,
                                  std::function<bool(std::vector<std::uint8_t>)> publish_job) {
  offload_.emplace(config, first_job_id);
  offload_->node_id = node_id;
  offload_->own_key.add(node_id, protocol::PeerRole::server, node_key);
  offload_->publish_job = std::move(publish_job);
  offload_->deadline_us = config.deadline_us;
}

FrameIngest CameraIngest::carry_out(detect::FrameStep step, std::int64_t now_us) {
  Camera& camera = camera_of(step.robot_id);
  switch (step.kind) {
    case detect::FrameStep::Kind::none: return FrameIngest::submitted;  // waits behind its robot's job
    case detect::FrameStep::Kind::local:
      if (step.tracking) camera.detector->restore_tracking(std::move(*step.tracking));
      camera.detector->submit(step.frame.frame_id, step.frame.capture_us, std::move(step.frame.jpeg));
      return FrameIngest::submitted;
    case detect::FrameStep::Kind::job: break;
  }
  // The node's detector settings go with the frame: a worker searches it as this node would.
  const detect::DetectJob job{offload_->node_id,      step.job_id,          step.robot_id,
                              step.frame.frame_id,    step.frame.capture_us, now_us,
                              offload_->deadline_us,  camera.current_model,  detector_config_,
                              std::move(*step.tracking), std::move(step.frame.jpeg)};
  std::vector<std::uint8_t> bytes = detect::encode_job(job, *offload_->own_key.find(offload_->node_id));
  if (bytes.empty()) {
    ++offload_->encode_failed;  // beyond a capacity: lost at its deadline like any unanswered job
  } else if (!offload_->publish_job(std::move(bytes))) {
    ++offload_->publish_refused;
  }
  return FrameIngest::submitted;
}

void CameraIngest::on_detect_reply(std::span<const std::uint8_t> bytes, std::int64_t now_us) {
  if (!offload_) return;
  const auto reply = detect::decode_reply(bytes, offload_->own_key);
  if (!reply.ok()) {
    ++offload_->reply_rejects[static_cast<std::size_t>(reply.reject)];
    return;
  }
  offload_->steps.clear();
  if (offload_->schedule.on_reply(reply.value, now_us, offload_->steps) != detect::ReplyUse::accepted) return;  // counted
  if (reply.value.status == detect::DetectStatus::ok) {
    offload_->ready.emplace_back(reply.value.robot_id, reply.value.result);
  } else {
    ++offload_->answered_with_error;
  }
  for (detect::FrameStep& step : offload_->steps) carry_out(std::move(step), now_us);
}

void CameraIngest::offload_tick(std::int64_t now_us) {
  offload_->steps.clear();
  if (!offload_->schedule.waiting_for_local().empty()) {
    // Robots whose frame waits for their local worker to finish: those that have finished go out.
    offload_->idle.clear();
    for (const std::uint32_t id : offload_->schedule.waiting_for_local()) {
      const auto it = cameras_.find(id);
      if (it == cameras_.end() || !it->second->detector) continue;
      if (it->second->detector->wait_idle(std::chrono::milliseconds(0))) {
        offload_->idle.emplace_back(id, it->second->detector->tracking_state());
      }
    }
    for (const auto& [id, state] : offload_->idle) offload_->schedule.on_local_idle(id, state, now_us, offload_->steps);
  }
  offload_->schedule.on_tick(now_us, offload_->steps);
  for (detect::FrameStep& step : offload_->steps) carry_out(std::move(step), now_us);
  if (now_us >= offload_->next_sample_us) {
    offload_->next_sample_us = now_us + 100'000;
    offload_->schedule.gate().on_sample(now_us, load_sample());
  }
}

detect::LoadSample CameraIngest::load_sample() const {
  detect::LoadSample sample;
  for (const auto& [id, camera] : cameras_) {
    if (!camera->detector) continue;
    const auto s = camera->detector->stats();
    sample.local_submitted += s.submitted;
    sample.local_dropped += s.dropped;
  }
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) == 0) {
    sample.cpu_s = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                   static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
  }
  sample.cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return sample;
}

std::optional<nlohmann::json> CameraIngest::offload_report(std::int64_t now_us) const {
  if (!offload_) return std::nullopt;
  const auto& c = offload_->schedule.counts();
  const auto& gate = offload_->schedule.gate();
  nlohmann::json rejects = nlohmann::json::object();
  for (std::size_t i = 1; i < detect::kDetectRejectReasons; ++i) {
    rejects[detect::to_string(static_cast<detect::DetectReject>(i))] = offload_->reply_rejects[i];
  }
  return nlohmann::json{{"offloading", gate.offloading(now_us)},
                        {"reason", detect::to_string(gate.reason(now_us))},
                        {"switches", gate.switches()},
                        {"offloaded_for", {{"behind", gate.offloaded_behind()}, {"cpu_high", gate.offloaded_cpu_high()}}},
                        {"in_flight_window", offload_->schedule.window()},
                        {"last_drop_fraction", gate.last_drop_fraction()},
                        {"last_cpu_fraction", gate.last_cpu_fraction()},
                        {"frames", {{"local", c.local},
                                    {"jobs", c.jobs},
                                    {"answered", c.answered},
                                    {"answered_with_error", offload_->answered_with_error},
                                    {"timed_out", c.timed_out},
                                    {"held_for_window", c.held_for_window},
                                    {"waited_for_local", c.waited_for_local},
                                    {"replaced", c.replaced},
                                    {"stale_replies", c.stale},
                                    {"publish_refused", offload_->publish_refused},
                                    {"encode_failed", offload_->encode_failed}}},
                        {"replies_rejected", rejects}};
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
  if (offload_) {
    if (auto held = offload_->schedule.held_tracking(robot_id)) return *held;  // its frames are with the workers
  }
  const auto it = cameras_.find(robot_id);
  if (it == cameras_.end()) return {};
  if (it->second->detector) return it->second->detector->tracking_state();
  return it->second->restore.value_or(vision::TrackingState{});
}

void CameraIngest::set_camera(std::uint32_t robot_id, const camera::CameraModel& model) {
  Camera& camera = camera_of(robot_id);
  camera.current_model = model;
  if (offload_) {
    // As FramePipeline::set_camera: a camera of another size than the held search's forgets its tracks.
    if (auto held = offload_->schedule.held_tracking(robot_id);
        held && (held->frame_size.width != model.width_px || held->frame_size.height != model.height_px)) {
      held->tracker = {};
      held->frames_since_full = 0;
      offload_->schedule.set_held_tracking(robot_id, *held);
    }
  }
  if (camera.detector) {
    camera.detector->set_camera(model);
  } else {
    camera.model = model;
  }
}

void CameraIngest::restore_tracking(std::uint32_t robot_id, const vision::TrackingState& state) {
  if (offload_ && offload_->schedule.set_held_tracking(robot_id, state)) return;
  Camera& camera = camera_of(robot_id);
  if (camera.detector) {
    camera.detector->restore_tracking(state);
  } else {
    camera.restore = state;
  }
}

}  // namespace fogbot::server
