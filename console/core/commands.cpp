#include "console/core/commands.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fogbot::console {

const char* to_string(ArmAction action) {
  switch (action) {
    case ArmAction::grasp: return "grasp";
    case ArmAction::release: return "release";
    case ArmAction::clap: return "clap";
    case ArmAction::disco: return "disco";
  }
  return "?";
}

std::optional<ArmAction> arm_action_from_string(const std::string& name) {
  for (auto action : {ArmAction::grasp, ArmAction::release, ArmAction::clap, ArmAction::disco}) {
    if (name == to_string(action)) return action;
  }
  return std::nullopt;
}

const char* to_string(CommandKind kind) {
  switch (kind) {
    case CommandKind::drive: return "drive";
    case CommandKind::stop: return "stop";
    case CommandKind::estop: return "estop";
    case CommandKind::estop_release: return "release";
    case CommandKind::arm: return "arm";
    case CommandKind::pickup_start: return "pickup start";
    case CommandKind::pickup_cancel: return "pickup cancel";
  }
  return "?";
}

void SenderConfig::validate() const {
  if (tick_us <= 0) throw std::invalid_argument("SenderConfig: tick_us must be positive");
  if (stop_copies == 0) throw std::invalid_argument("SenderConfig: stop_copies must be at least 1");
  if (discrete_copies == 0) {
    throw std::invalid_argument("SenderConfig: discrete_copies must be at least 1");
  }
  if (max_pending == 0) throw std::invalid_argument("SenderConfig: max_pending must be at least 1");
  if (copy_spacing_ticks == 0) throw std::invalid_argument("SenderConfig: copy_spacing_ticks must be at least 1");
  if (start_resends > 0 && start_resend_ticks == 0) {
    throw std::invalid_argument("SenderConfig: start_resend_ticks must be at least 1");
  }
}

SenderConfig sender_config_at(double send_hz) {
  if (!(send_hz >= 10.0 && send_hz <= 200.0)) throw std::invalid_argument("--send-hz must be 10..200");
  SenderConfig config;
  config.tick_us = std::llround(1e6 / send_hz);
  auto ticks = [&](double us) {
    return static_cast<std::uint16_t>(std::max(1.0, std::round(us / static_cast<double>(config.tick_us))));
  };
  config.copy_spacing_ticks = ticks(20'000.0);
  config.start_resend_ticks = ticks(200'000.0);
  return config;
}

CommandSender::CommandSender(SenderConfig config) : config_(config) { config_.validate(); }

void CommandSender::set_drive(std::optional<DriveSetpoint> drive) { drive_ = drive; }

std::optional<std::uint64_t> CommandSender::enqueue(Command command, std::uint8_t copies) {
  if (command.kind == CommandKind::stop) {
    // A stop already on its way is restarted rather than doubled.
    for (auto& pending : pending_) {
      if (pending.command.kind == CommandKind::stop) {
        pending.remaining = copies;
        return std::nullopt;
      }
    }
  }
  if (pending_.size() >= config_.max_pending) {
    ++dropped_;
    return std::nullopt;
  }
  command.command_id = next_id_++;
  Pending pending{command, copies};
  if (command.kind == CommandKind::pickup_start) pending.resends = config_.start_resends;
  pending_.push_back(pending);
  return command.command_id;
}

void CommandSender::acknowledge(CommandKind kind) {
  // The server has it; the quick copies still go out (the server relays each to the robot, whose
  // hop may lose some), only the resends end.
  for (Pending& p : pending_) {
    if (p.command.kind == kind) p.resends = 0;
  }
  std::erase_if(pending_, [](const Pending& p) { return p.remaining == 0 && p.resends == 0; });
}

std::optional<std::uint64_t> CommandSender::push(CommandKind kind, ArmAction arm, std::int32_t tag_id) {
  Command command;
  command.kind = kind;
  command.arm = arm;
  command.tag_id = tag_id;
  switch (kind) {
    case CommandKind::drive:
      return std::nullopt;
    case CommandKind::stop:
      return enqueue(command, config_.stop_copies);
    case CommandKind::estop:
      // The latch itself resends every tick; nothing to queue.
      if (!estop_latched_) estop_copy_ = 0;
      estop_latched_ = true;
      return std::nullopt;
    case CommandKind::estop_release:
      if (!estop_latched_) return std::nullopt;
      estop_latched_ = false;
      return enqueue(command, config_.discrete_copies);
    case CommandKind::pickup_start:
    case CommandKind::pickup_cancel:
      // The latest intent wins: a start still being repeated must not outlive a cancel, nor the
      // reverse, nor a newer start (the server would restart the pickup under the older start's id).
      std::erase_if(pending_, [](const Pending& p) {
        return p.command.kind == CommandKind::pickup_start || p.command.kind == CommandKind::pickup_cancel;
      });
      return enqueue(command, config_.discrete_copies);
    case CommandKind::arm:
      return enqueue(command, config_.discrete_copies);
  }
  return std::nullopt;
}

std::vector<Command> CommandSender::tick() {
  std::vector<Command> out;
  const bool driving = drive_.has_value() && !estop_latched_;
  if (estop_latched_) {
    Command estop;
    estop.kind = CommandKind::estop;
    estop.copy = estop_copy_;
    estop_copy_ = static_cast<std::uint8_t>(estop_copy_ + 1);
    out.push_back(estop);
  } else if (driving) {
    Command drive;
    drive.kind = CommandKind::drive;
    drive.drive = *drive_;
    out.push_back(drive);
  } else if (was_driving_) {
    // The held input ended: say so explicitly instead of waiting for the edge's window to expire.
    Command stop;
    stop.kind = CommandKind::stop;
    enqueue(stop, config_.stop_copies);
  }
  was_driving_ = driving;
  // The quick copies of each pending action, copy_spacing_ticks apart, then the spaced resends of a
  // pickup start.
  for (auto it = pending_.begin(); it != pending_.end();) {
    bool send = false;
    if (it->wait_ticks > 1) {
      --it->wait_ticks;
    } else if (it->remaining > 0) {
      send = true;
      --it->remaining;
      it->wait_ticks = it->remaining > 0 ? config_.copy_spacing_ticks : config_.start_resend_ticks;
    } else {
      send = true;
      --it->resends;
      it->wait_ticks = config_.start_resend_ticks;
    }
    if (send) {
      Command copy = it->command;
      copy.copy = it->sent_copies;
      it->sent_copies = static_cast<std::uint8_t>(it->sent_copies + 1);
      out.push_back(copy);
    }
    if (it->remaining == 0 && it->resends == 0) {
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
  sent_ += out.size();
  return out;
}

}  // namespace fogbot::console
