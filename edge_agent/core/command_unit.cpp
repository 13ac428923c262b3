#include "edge_agent/core/command_unit.hpp"

#include <algorithm>
#include <cmath>

#include "edge_agent/core/liveness_state.hpp"

namespace fogbot::edge {
namespace {

// A tick that comes late integrates at most this many tick periods at once: a stalled caller must not
// turn into a large set-point step (the ramp limits then act per bounded step).
constexpr int64_t kMaxTicksPerStep = 20;

const EdgeConfig& validated(const EdgeConfig& config) {
  config.validate();
  return config;
}

}  // namespace

CommandUnit::CommandUnit(const EdgeConfig& config)
    : config_(validated(config)),
      channels_{SourceChannel(Source::teleop, config_), SourceChannel(Source::pickup, config_)},
      height_(config_.height, config_.height_rate) {}

bool CommandUnit::asks_for_motion(const DriveCommand& command) const {
  const double eps = config_.input_epsilon;
  return std::abs(command.linear_mps) > eps || std::abs(command.yaw_rate_radps) > eps ||
         std::abs(command.height_rate_mps) > eps || command.height_target_m.has_value();
}

void CommandUnit::raise_pickup_cancel(EdgeEvent kind, int64_t now_us) {
  pickup_.active = false;
  if (pickup_cancelled_) return;
  pickup_cancelled_ = true;
  events_.push(kind, Source::pickup, now_us);
}

void CommandUnit::mark_pickup_started(int64_t now_us) {
  if (pickup_.active) return;
  pickup_.active = true;
  ++pickup_.starts;
  if (!pickup_.first_start_us) pickup_.first_start_us = now_us;
  events_.push(EdgeEvent::pickup_started, Source::pickup, now_us);
}

DriveVerdict CommandUnit::on_drive(const DriveCommand& command, int64_t now_us) {
  if (command.source != Source::teleop && command.source != Source::pickup) return DriveVerdict::invalid;
  SourceChannel& source = channel(command.source);
  const bool blocked = estop_latched_ || !link_up_;
  const SourceChannel::DriveResult result = source.on_drive(command, now_us, blocked);
  if (command.source == Source::pickup && result.verdict != DriveVerdict::invalid) {
    last_pickup_packet_us_ = now_us;
  }
  if (result.expired) events_.push(EdgeEvent::window_expired, command.source, now_us);
  if (result.switched_on) events_.push(EdgeEvent::source_on, command.source, now_us);
  if (result.deadman_released) events_.push(EdgeEvent::deadman_released, command.source, now_us);
  if (result.verdict == DriveVerdict::stale) events_.push(EdgeEvent::stale_dropped, command.source, now_us);
  // The cloud controller's commands start the pickup as well, should every copy of the relayed
  // request have been lost; commands still in flight after a cancel do not.
  if (command.source == Source::pickup && result.verdict == DriveVerdict::accepted && !pickup_cancelled_) {
    mark_pickup_started(now_us);
  }
  return result.verdict;
}

void CommandUnit::on_stop(Source source, uint64_t seq, int64_t now_us) {
  if (source != Source::teleop && source != Source::pickup) return;
  if (!channel(source).on_stop(seq)) return;
  events_.push(EdgeEvent::stop_received, source, now_us);
  if (source == Source::teleop && channel(Source::pickup).on()) {
    raise_pickup_cancel(EdgeEvent::pickup_cancelled_by_operator, now_us);
  }
}

void CommandUnit::on_estop(int64_t now_us) {
  if (estop_latched_) return;
  estop_latched_ = true;
  for (auto& source : channels_) source.force_off();
  requests_.drop_arm_request();
  events_.push(EdgeEvent::estop_latched, std::nullopt, now_us);
}

void CommandUnit::on_estop_release(int64_t now_us) {
  if (!estop_latched_) return;
  estop_latched_ = false;
  // Commands sent while latched (or queued in the network) never count as the fresh command.
  for (auto& source : channels_) source.fence(now_us);
  events_.push(EdgeEvent::estop_released, std::nullopt, now_us);
}

void CommandUnit::on_link_state(bool up, int64_t now_us) {
  server_link_up_ = up;
  update_link(now_us);
}

void CommandUnit::on_balancer_link_state(bool up, int64_t now_us) {
  balancer_link_up_ = up;
  update_link(now_us);
}

void CommandUnit::update_link(int64_t now_us) {
  const bool up = server_link_up_ && balancer_link_up_;
  if (up == link_up_) return;
  link_up_ = up;
  if (!up) {
    for (auto& source : channels_) source.force_off();
    events_.push(EdgeEvent::link_lost, std::nullopt, now_us);
  } else {
    for (auto& source : channels_) source.fence(now_us);
    events_.push(EdgeEvent::link_restored, std::nullopt, now_us);
  }
}

bool CommandUnit::on_arm(ArmRequest request, uint64_t origin_seq) {
  return requests_.on_arm(request, origin_seq, estop_latched_);
}

void CommandUnit::on_mode(ModeRequest mode, uint64_t origin_seq, int64_t sent_us, int64_t now_us) {
  switch (mode) {
    case ModeRequest::start_pickup:
      if (requests_.on_start_pickup(origin_seq)) start_pickup(sent_us, now_us);
      return;
    case ModeRequest::cancel_pickup:
    case ModeRequest::teleop: cancel_pickup(now_us); return;
  }
}

void CommandUnit::cancel_pickup(int64_t now_us) {
  raise_pickup_cancel(EdgeEvent::pickup_cancelled, now_us);
  channel(Source::pickup).force_off();
}

void CommandUnit::start_pickup(int64_t started_us, int64_t now_us) {
  channel(Source::pickup).fence(std::min(started_us, now_us));
  pickup_cancelled_ = false;
  mark_pickup_started(now_us);
}

TickOutput CommandUnit::tick(int64_t now_us) {
  int64_t dt_us = has_ticked_ ? now_us - last_tick_us_ : config_.tick_us;
  dt_us = std::clamp<int64_t>(dt_us, 0, kMaxTicksPerStep * config_.tick_us);
  if (!has_ticked_ || now_us > last_tick_us_) last_tick_us_ = now_us;
  has_ticked_ = true;
  const double dt_s = static_cast<double>(dt_us) * 1e-6;

  // 1. Liveness decides.
  for (auto& source : channels_) {
    if (source.expire(now_us)) events_.push(EdgeEvent::window_expired, source.source(), now_us);
  }
  SourceChannel& teleop = channel(Source::teleop);
  SourceChannel& pickup = channel(Source::pickup);
  // A cancelled pickup stays cancelled until the server's stream has stopped for a window, so
  // IBVS commands already in flight cannot take the robot back from the operator.
  if (pickup_cancelled_ && !pickup.on() &&
      now_us - last_pickup_packet_us_ >= pickup.status().window_us) {
    pickup_cancelled_ = false;
  }

  // 2. The mux picks the source.
  MuxInput mux;
  mux.estop = estop_latched_;
  mux.teleop_on = link_up_ && teleop.on();
  mux.teleop_input = mux.teleop_on && asks_for_motion(teleop.latest());
  mux.pickup_on = link_up_ && pickup.on();
  mux.pickup_cancelled = pickup_cancelled_;
  const MuxDecision decision = select_source(mux);
  if (decision.cancel_pickup) raise_pickup_cancel(EdgeEvent::pickup_cancelled_by_operator, now_us);

  // 3. The ramps shape.
  double linear_target = 0.0;
  double yaw_target = 0.0;
  double height_rate = 0.0;
  std::optional<double> height_target;
  if (decision.selected.has_value()) {
    const DriveCommand& command = channel(*decision.selected).latest();
    linear_target = std::clamp(static_cast<double>(command.linear_mps), -config_.linear.max_abs,
                               config_.linear.max_abs);
    yaw_target = std::clamp(static_cast<double>(command.yaw_rate_radps), -config_.yaw.max_abs,
                            config_.yaw.max_abs);
    height_rate = static_cast<double>(command.height_rate_mps);
    if (command.height_target_m.has_value()) height_target = static_cast<double>(*command.height_target_m);
  }
  const RampLimits linear_limits = estop_latched_ ? estop_limits(config_.linear) : config_.linear.normal;
  const RampLimits yaw_limits = estop_latched_ ? estop_limits(config_.yaw) : config_.yaw.normal;
  linear_.step(linear_target, dt_s, linear_limits);
  yaw_.step(yaw_target, dt_s, yaw_limits);
  height_.step(height_rate, height_target, dt_s, estop_latched_);

  // 4. Telemetry.
  const bool teleop_fresh = teleop.take_fresh();
  const bool pickup_fresh = pickup.take_fresh();
  StateInput state_input;
  state_input.estop = estop_latched_;
  state_input.link_up = link_up_;
  state_input.selected = decision.selected;
  state_input.fresh = decision.selected == Source::teleop ? teleop_fresh : pickup_fresh;
  state_input.at_rest = linear_.settled(0.0) && yaw_.settled(0.0) && height_.rate_mps() == 0.0;
  state_ = classify_state(state_input);

  TickOutput output;
  output.setpoint.linear_mps = static_cast<float>(linear_.value());
  output.setpoint.yaw_rate_radps = static_cast<float>(yaw_.value());
  output.setpoint.height_m = static_cast<float>(height_.height_m());
  output.state = state_;
  output.active_source = decision.selected;
  output.arm = requests_.arm_command();
  output.pickup_active = pickup_.active;
  events_.drain(output);
  return output;
}

SourceStatus CommandUnit::source_status(Source source) const { return channel(source).status(); }

}  // namespace fogbot::edge
