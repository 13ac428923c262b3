#include "server/detect/offload_policy.hpp"

#include <cmath>
#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace fogbot::server::detect {
namespace {

void require(bool valid, const char* field, const char* rule) {
  if (!valid) throw std::invalid_argument(std::string("offload config: ") + field + " " + rule);
}

bool fraction(double value) { return std::isfinite(value) && value >= 0 && value <= 1; }

}  // namespace

const char* to_string(OffloadMode mode) {
  switch (mode) {
    case OffloadMode::never: return "never";
    case OffloadMode::automatic: return "auto";
    case OffloadMode::always: return "always";
  }
  return "unknown";
}

std::optional<OffloadMode> parse_offload_mode(const char* text) {
  if (text == nullptr) return std::nullopt;
  for (const auto mode : {OffloadMode::never, OffloadMode::automatic, OffloadMode::always}) {
    if (std::strcmp(text, to_string(mode)) == 0) return mode;
  }
  return std::nullopt;
}

const char* to_string(GateReason reason) {
  switch (reason) {
    case GateReason::mode_never: return "mode_never";
    case GateReason::mode_always: return "mode_always";
    case GateReason::keeping_up: return "keeping_up";
    case GateReason::behind: return "behind";
    case GateReason::cpu_high: return "cpu_high";
    case GateReason::holding: return "holding";
    case GateReason::workers_absent: return "workers_absent";
  }
  return "unknown";
}

void OffloadConfig::validate() const {
  require(mode <= OffloadMode::always, "mode", "must be never, auto or always");
  require(deadline_us >= 1'000 && deadline_us <= 10'000'000, "deadline_us", "must be in [1 ms, 10 s]");
  require(window_us >= 10'000 && window_us <= 60'000'000, "window_us", "must be in [10 ms, 60 s]");
  require(fraction(behind_drop_fraction), "behind_drop_fraction", "must be in [0, 1]");
  require(fraction(cpu_high_fraction) && cpu_high_fraction > 0, "cpu_high_fraction", "must be in (0, 1]");
  require(fraction(cpu_low_fraction) && cpu_low_fraction < cpu_high_fraction, "cpu_low_fraction",
          "must be in [0, cpu_high_fraction)");
  require(hold_us >= 0 && hold_us <= 600'000'000, "hold_us", "must be in [0, 600 s]");
  require(workers_silent_us >= 0 && workers_silent_us <= 600'000'000, "workers_silent_us", "must be in [0, 600 s]");
  require(max_in_flight >= 1 && max_in_flight <= 65536, "max_in_flight", "must be in [1, 65536]");
  require(initial_in_flight >= 1 && initial_in_flight <= max_in_flight, "initial_in_flight", "must be in [1, max_in_flight]");
  require(workers_absent_us >= 0 && workers_absent_us <= 600'000'000, "workers_absent_us", "must be in [0, 600 s]");
}

OffloadGate::OffloadGate(const OffloadConfig& config) : config_((config.validate(), config)) {}

void OffloadGate::on_sample(std::int64_t now_us, const LoadSample& sample) {
  if (!window_start_us_) {
    window_start_us_ = now_us;
    window_start_ = sample;
    return;
  }
  const std::int64_t elapsed_us = now_us - *window_start_us_;
  if (elapsed_us < config_.window_us) return;
  const std::uint64_t submitted = sample.local_submitted - window_start_.local_submitted;
  const std::uint64_t dropped = sample.local_dropped - window_start_.local_dropped;
  last_drop_fraction_ = submitted == 0 ? 0.0 : static_cast<double>(dropped) / static_cast<double>(submitted);
  const double cores = static_cast<double>(sample.cores > 0 ? sample.cores : 1);
  last_cpu_fraction_ = (sample.cpu_s - window_start_.cpu_s) / (static_cast<double>(elapsed_us) / 1e6 * cores);
  window_start_us_ = now_us;
  window_start_ = sample;
  if (!busy_) {
    if (last_drop_fraction_ > config_.behind_drop_fraction) {
      busy_reason_ = GateReason::behind;
    } else if (last_cpu_fraction_ > config_.cpu_high_fraction) {
      busy_reason_ = GateReason::cpu_high;
    } else {
      return;
    }
    busy_ = true;
    busy_since_us_ = now_us;
    ++switches_;
    ++(busy_reason_ == GateReason::behind ? offloaded_behind_ : offloaded_cpu_high_);
  } else if (now_us - busy_since_us_ >= config_.hold_us && last_cpu_fraction_ < config_.cpu_low_fraction) {
    busy_ = false;
    busy_reason_ = GateReason::keeping_up;
    ++switches_;
  }
}

void OffloadGate::on_answered(std::int64_t now_us) { last_answer_us_ = now_us; }

void OffloadGate::on_timed_out(std::int64_t now_us) {
  if (last_answer_us_ && now_us - *last_answer_us_ < config_.workers_silent_us) return;  // slow, not gone
  absent_until_us_ = now_us + config_.workers_absent_us;
}

bool OffloadGate::offloading(std::int64_t now_us) const {
  switch (reason(now_us)) {
    case GateReason::mode_always:
    case GateReason::behind:
    case GateReason::cpu_high:
    case GateReason::holding: return true;
    default: return false;
  }
}

GateReason OffloadGate::reason(std::int64_t now_us) const {
  if (config_.mode == OffloadMode::never) return GateReason::mode_never;
  if (absent_until_us_ && now_us < *absent_until_us_) return GateReason::workers_absent;
  if (config_.mode == OffloadMode::always) return GateReason::mode_always;
  if (!busy_) return GateReason::keeping_up;
  return now_us - busy_since_us_ < config_.hold_us ? busy_reason_ : GateReason::holding;
}

OffloadSchedule::OffloadSchedule(const OffloadConfig& config, std::uint64_t first_job_id)
    : config_(config), gate_(config), next_job_id_(first_job_id), window_(config.initial_in_flight) {}

FrameStep OffloadSchedule::dispatch(std::uint32_t robot_id, Robot& robot, Frame frame, std::int64_t now_us,
                                    const std::optional<vision::TrackingState>& local_idle_state) {
  FrameStep step;
  step.robot_id = robot_id;
  step.frame = std::move(frame);
  if (gate_.offloading(now_us)) {
    if (!robot.remote && local_idle_state) {
      robot.remote = true;  // the state leaves the idle local worker with this frame
      robot.tracking = *local_idle_state;
    }
    if (robot.remote && in_flight_ >= static_cast<int>(window_)) {
      // No room in the window: the frame waits here, newest wins, and the robot takes its turn.
      ++counts_.held_for_window;
      robot.waiting = std::move(step.frame);
      if (!robot.queued) {
        robot.queued = true;
        window_queue_.push_back(robot_id);
      }
      return FrameStep{FrameStep::Kind::none, robot_id, {}, 0, std::nullopt};
    }
    if (robot.remote) {
      ++in_flight_;
      step.kind = FrameStep::Kind::job;
      step.job_id = next_job_id_++;
      step.tracking = robot.tracking;
      robot.job_id = step.job_id;
      robot.deadline_us = now_us + config_.deadline_us;
      ++counts_.jobs;
      return step;
    }
    if (!robot.remote) {
      // The local worker is busy with this robot's frames. Fed this one, a worker that is behind
      // would never be idle at a frame's arrival and the robot would never move: the frame waits
      // here instead, and goes out with the state once the worker has finished (on_local_idle).
      ++counts_.waited_for_local;
      robot.waiting = std::move(step.frame);
      robot.draining = true;
      waiting_for_local_.insert(robot_id);
      return FrameStep{FrameStep::Kind::none, robot_id, {}, 0, std::nullopt};
    }
  }
  step.kind = FrameStep::Kind::local;
  if (robot.remote) {
    step.tracking = robot.tracking;  // the state goes back into the local worker before this frame
    robot.remote = false;
  }
  ++counts_.local;
  return step;
}

FrameStep OffloadSchedule::on_frame(std::uint32_t robot_id, Frame frame, std::int64_t now_us,
                                    const std::optional<vision::TrackingState>& local_idle_state) {
  Robot& robot = robots_[robot_id];
  if (robot.draining) {
    if (robot.waiting) ++counts_.replaced;  // the newest frame wins
    robot.waiting.reset();
    if (!local_idle_state) {
      robot.waiting = std::move(frame);
      return FrameStep{FrameStep::Kind::none, robot_id, {}, 0, std::nullopt};
    }
    robot.draining = false;  // idle now: this frame goes on with the worker's state
    waiting_for_local_.erase(robot_id);
  }
  if (robot.job_id || robot.queued) {
    if (robot.waiting) ++counts_.replaced;  // newest frame wins, as in the local worker's slot
    robot.waiting = std::move(frame);
    return FrameStep{FrameStep::Kind::none, robot_id, {}, 0, std::nullopt};
  }
  return dispatch(robot_id, robot, std::move(frame), now_us, local_idle_state);
}

ReplyUse OffloadSchedule::on_reply(const DetectReply& reply, std::int64_t now_us, std::vector<FrameStep>& steps) {
  const auto it = robots_.find(reply.robot_id);
  if (it == robots_.end() || !it->second.job_id || *it->second.job_id != reply.job_id) {
    ++counts_.stale;
    return ReplyUse::stale;
  }
  Robot& robot = it->second;
  robot.job_id.reset();
  --in_flight_;
  window_ = std::min(window_ + 1.0, static_cast<double>(config_.max_in_flight));
  ++counts_.answered;
  gate_.on_answered(now_us);
  // A frame the pipeline refused leaves the search where it was, as on the node.
  if (reply.status == DetectStatus::ok) robot.tracking = reply.tracking;
  if (robot.waiting && !robot.queued) {
    Frame frame = std::move(*robot.waiting);
    robot.waiting.reset();
    FrameStep next = dispatch(reply.robot_id, robot, std::move(frame), now_us, std::nullopt);
    if (next.kind != FrameStep::Kind::none) steps.push_back(std::move(next));
  }
  release(now_us, steps);
  return ReplyUse::accepted;
}

void OffloadSchedule::on_local_idle(std::uint32_t robot_id, const vision::TrackingState& state, std::int64_t now_us,
                                    std::vector<FrameStep>& steps) {
  const auto it = robots_.find(robot_id);
  if (it == robots_.end() || !it->second.draining) return;
  Robot& robot = it->second;
  robot.draining = false;
  waiting_for_local_.erase(robot_id);
  if (!robot.waiting) return;
  Frame frame = std::move(*robot.waiting);
  robot.waiting.reset();
  FrameStep next = dispatch(robot_id, robot, std::move(frame), now_us, state);
  if (next.kind != FrameStep::Kind::none) steps.push_back(std::move(next));
}

void OffloadSchedule::on_tick(std::int64_t now_us, std::vector<FrameStep>& steps) {
  if (!waiting_for_local_.empty() && !gate_.offloading(now_us)) {
    // Offloading stopped while frames waited for their local workers: they go to those workers.
    for (const std::uint32_t id : waiting_for_local_) {
      Robot& robot = robots_[id];
      robot.draining = false;
      if (!robot.waiting) continue;
      Frame frame = std::move(*robot.waiting);
      robot.waiting.reset();
      steps.push_back(dispatch(id, robot, std::move(frame), now_us, std::nullopt));
    }
    waiting_for_local_.clear();
  }
  for (auto& [id, robot] : robots_) {
    if (!robot.job_id || now_us < robot.deadline_us) continue;
    robot.job_id.reset();  // lost: its reply, if it ever comes, is stale
    --in_flight_;
    window_ = std::max(1.0, window_ / 2);
    ++counts_.timed_out;
    gate_.on_timed_out(now_us);
    if (robot.waiting && !robot.queued) {
      Frame frame = std::move(*robot.waiting);
      robot.waiting.reset();
      FrameStep next = dispatch(id, robot, std::move(frame), now_us, std::nullopt);
      if (next.kind != FrameStep::Kind::none) steps.push_back(std::move(next));
    }
  }
  release(now_us, steps);
}

void OffloadSchedule::release(std::int64_t now_us, std::vector<FrameStep>& steps) {
  while (!window_queue_.empty() && (in_flight_ < static_cast<int>(window_) || !gate_.offloading(now_us))) {
    const std::uint32_t id = window_queue_.front();
    window_queue_.pop_front();
    Robot& robot = robots_[id];
    robot.queued = false;
    if (!robot.waiting) continue;
    Frame frame = std::move(*robot.waiting);
    robot.waiting.reset();
    steps.push_back(dispatch(id, robot, std::move(frame), now_us, std::nullopt));
  }
}

std::optional<vision::TrackingState> OffloadSchedule::held_tracking(std::uint32_t robot_id) const {
  const auto it = robots_.find(robot_id);
  if (it == robots_.end() || !it->second.remote) return std::nullopt;
  return it->second.tracking;
}

bool OffloadSchedule::set_held_tracking(std::uint32_t robot_id, const vision::TrackingState& state) {
  const auto it = robots_.find(robot_id);
  if (it == robots_.end() || !it->second.remote) return false;
  it->second.tracking = state;
  return true;
}

bool OffloadSchedule::in_flight(std::uint32_t robot_id) const {
  const auto it = robots_.find(robot_id);
  return it != robots_.end() && it->second.job_id.has_value();
}

}  // namespace fogbot::server::detect
