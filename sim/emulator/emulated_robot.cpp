#include "sim/emulator/emulated_robot.hpp"

#include <algorithm>
#include <stdexcept>
#include <type_traits>
#include <variant>

namespace fogbot::sim {

void EmulatedRobotConfig::validate() const {
  if (robot_id == 0) throw std::invalid_argument("emulated robot: robot_id must be > 0");
  if (hello_retry_us < 1'000 || hello_retry_us > 60'000'000) {
    throw std::invalid_argument("emulated robot: hello_retry_us must be 1 ms..60 s");
  }
  if (telemetry_period_us < 1'000 || telemetry_period_us > 10'000'000) {
    throw std::invalid_argument("emulated robot: telemetry_period_us must be 1 ms..10 s");
  }
  if (start_offset_us < 0 || start_offset_us > 60'000'000) {
    throw std::invalid_argument("emulated robot: start_offset_us must be 0..60 s");
  }
  if (frames) {
    frames->validate();
    if (!(frame_rate_hz >= 1.0 && frame_rate_hz <= 120.0)) {
      throw std::invalid_argument("emulated robot: frame_rate_hz must be 1..120");
    }
    if (camera_info_period_us < 1'000 || camera_info_period_us > 10'000'000) {
      throw std::invalid_argument("emulated robot: camera_info_period_us must be 1 ms..10 s");
    }
    fec_policy.validate();
    if (!(pace_kbps == 0 || (pace_kbps >= 64 && pace_kbps <= 1'000'000))) {
      throw std::invalid_argument("emulated robot: pace_kbps must be 0 (no pacing) or 64..1000000");
    }
    if (pace_burst_us < 100 || pace_burst_us > 100'000) {
      throw std::invalid_argument("emulated robot: pace_burst_us must be 100 us..100 ms");
    }
  }
}

EmulatedRobot::EmulatedRobot(const EmulatedRobotConfig& config, std::int64_t start_us)
    : config_((config.validate(), config)),
      next_hello_us_(start_us + config.start_offset_us),
      frame_period_us_(config.frames ? static_cast<std::int64_t>(1e6 / config.frame_rate_hz) : 0) {
  if (config_.frames && config_.pace_kbps > 0) {
    pacer_.emplace(protocol::PacerConfig{config_.pace_kbps, config_.pace_burst_us});
  }
}

std::optional<StreamedFrame> EmulatedRobot::frames_finished(std::uint64_t released) {
  std::optional<StreamedFrame> last;
  while (released > 0 && !paced_.empty()) {
    Paced& front = paced_.front();
    const std::size_t take = static_cast<std::size_t>(std::min<std::uint64_t>(released, front.remaining));
    front.remaining -= take;
    released -= take;
    if (front.remaining == 0) {
      last = front.frame;
      paced_.pop_front();
    }
  }
  return last;
}

std::optional<protocol::Message> EmulatedRobot::tick(std::int64_t now_us) {
  if (state_ != EmulatedRobotState::accepted) {
    if (now_us < next_hello_us_) return std::nullopt;
    next_hello_us_ = now_us + config_.hello_retry_us;
    ++counters_.hellos_sent;
    return protocol::Hello{protocol::PeerRole::robot, 0, "emulated", config_.epoch};
  }
  if (config_.frames && !camera_info_acked_ && now_us >= next_camera_info_us_) {
    next_camera_info_us_ = now_us + config_.camera_info_period_us;
    ++counters_.camera_infos_sent;
    return config_.frames->camera_info;
  }
  if (now_us < next_telemetry_us_) return std::nullopt;
  next_telemetry_us_ += config_.telemetry_period_us;
  if (next_telemetry_us_ <= now_us) {  // more than a period late: no burst to catch up
    ++counters_.telemetry_late;
    next_telemetry_us_ = now_us + config_.telemetry_period_us;
  }
  ++counters_.telemetry_sent;
  return telemetry(now_us);
}

std::optional<protocol::Message> EmulatedRobot::on_message(const protocol::Message& message, std::int64_t sent_us,
                                                           std::int64_t now_us) {
  return std::visit(
      [&](const auto& m) -> std::optional<protocol::Message> {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, protocol::HelloAck>) {
          const auto result = static_cast<std::size_t>(m.result);
          if (result < counters_.hello_results.size()) ++counters_.hello_results[result];
          if (m.result == protocol::HelloResult::accepted) {
            if (state_ != EmulatedRobotState::accepted) {  // the first telemetry and frame at the next tick
              next_telemetry_us_ = now_us;
              next_frame_us_ = now_us;
              next_camera_info_us_ = now_us;
            }
            state_ = EmulatedRobotState::accepted;
          } else if (state_ != EmulatedRobotState::accepted) {
            // A refusal of a session already up (an old ack arriving late) changes nothing.
            state_ = EmulatedRobotState::refused;
            last_refusal_ = m.result;
          }
        } else if constexpr (std::is_same_v<M, protocol::Ping>) {
          ++counters_.pings_answered;
          return protocol::Pong{m.ping_id, sent_us, now_us};
        } else if constexpr (std::is_same_v<M, protocol::Drive>) {
          ++counters_.drives;
          if (m.origin_seq <= highest_seq_) {
            ++counters_.drives_out_of_order;
          } else {
            if (highest_seq_ != 0) counters_.drive_seq_gaps += m.origin_seq - highest_seq_ - 1;
            highest_seq_ = m.origin_seq;
            last_drive_ = m;
            last_drive_us_ = now_us;
          }
        } else if constexpr (std::is_same_v<M, protocol::CameraInfoAck>) {
          if (config_.frames && m.revision == config_.frames->camera_info.revision) {
            camera_info_acked_ = true;
            ++counters_.camera_info_acks;
          } else {
            ++counters_.ignored;
          }
        } else if constexpr (std::is_same_v<M, protocol::CameraFeedback>) {
          ++counters_.camera_feedback;
          camera_loss_.on_feedback(m);
        } else if constexpr (std::is_same_v<M, protocol::Stop>) {
          last_drive_.reset();
        } else {
          ++counters_.ignored;
        }
        return std::nullopt;
      },
      message);
}

std::optional<EmulatedRobot::FrameDue> EmulatedRobot::frame_due(std::int64_t now_us) {
  if (!config_.frames || state_ != EmulatedRobotState::accepted || now_us < next_frame_us_) return std::nullopt;
  next_frame_us_ += frame_period_us_;
  if (next_frame_us_ <= now_us) {  // more than a period late: one frame, no burst to catch up
    ++counters_.frames_late;
    next_frame_us_ = now_us + frame_period_us_;
  }
  const std::uint32_t id = next_frame_id_++;
  const std::size_t index = (id - 1U) % config_.frames->frames.size();
  const std::size_t data = protocol::fragment_count(config_.frames->frames[index].jpeg.size());
  const std::uint8_t parity =
      config_.fec ? protocol::parity_for(data, camera_loss_.loss(), camera_loss_.mean_burst(), config_.fec_policy) : 0;
  ++counters_.frames_sent;
  return FrameDue{id, index, parity};
}

protocol::Telemetry EmulatedRobot::telemetry(std::int64_t now_us) const {
  protocol::Telemetry t;
  t.robot_time_us = now_us;
  t.height_m = 0.3F;
  // The echo: a drive younger than its ttl is the setpoint, as the edge's teleop window would hold it.
  if (last_drive_ && now_us - last_drive_us_ <= std::int64_t{last_drive_->ttl_ms} * 1000) {
    t.liveness_state = protocol::LivenessState::active;
    t.active_source = last_drive_->source;
    t.setpoint_linear_mps = last_drive_->linear_mps;
    t.setpoint_yaw_rate_radps = last_drive_->yaw_rate_radps;
    t.linear_mps = last_drive_->linear_mps;
    t.yaw_rate_radps = last_drive_->yaw_rate_radps;
  }
  t.teleop.received = static_cast<std::uint32_t>(counters_.drives);
  t.teleop.lost = static_cast<std::uint32_t>(counters_.drive_seq_gaps);
  t.teleop.reordered = static_cast<std::uint32_t>(counters_.drives_out_of_order);
  return t;
}

}  // namespace fogbot::sim
