/* The controller side (see controller.h): liveness decides first (the command lifetime), then the
 * ramps shape the set-point. */
#include "fogbot_link/controller.h"

#include <string.h>

/* An interval on the wrapping clock: `later - earlier`, or 0 when `later` is in fact before
 * `earlier` (a receive stamped a little after the step that reads it). */
static uint32_t elapsed_us(uint32_t later, uint32_t earlier) {
  const uint32_t d = later - earlier;
  return d > 0x80000000u ? 0u : d;
}

static int positive(float v) { return fogbot_link_is_finite(v) && v > 0.0f; }

static float clamp(float v, float lo, float hi, int *clamped) {
  if (v < lo) {
    *clamped = 1;
    return lo;
  }
  if (v > hi) {
    *clamped = 1;
    return hi;
  }
  return v;
}

/* One step of a rate limit towards `target`: a magnitude that grows changes by at most grow * dt_s,
 * one that shrinks by at most shrink * dt_s. A target across zero is approached through zero, the
 * shrinking part first (this step stops at zero). */
static float slew(float value, float target, float grow, float shrink, float dt_s) {
  if (value > 0.0f && target < value) {
    const float next = value - shrink * dt_s;
    const float stop = target > 0.0f ? target : 0.0f;
    return next > stop ? next : stop;
  }
  if (value < 0.0f && target > value) {
    const float next = value + shrink * dt_s;
    const float stop = target < 0.0f ? target : 0.0f;
    return next < stop ? next : stop;
  }
  if (target > value) {
    const float next = value + grow * dt_s;
    return next < target ? next : target;
  }
  {
    const float next = value - grow * dt_s;
    return next > target ? next : target;
  }
}

void fogbot_controller_default_config(fogbot_controller_config *config) {
  config->command_lifetime_us = 200000u;
  config->rest_decel_mps2 = 2.0f;
  config->rest_yaw_decel_radps2 = 4.0f;
  config->follow_accel_mps2 = 2.0f;
  config->follow_decel_mps2 = 8.0f;
  config->follow_yaw_accel_radps2 = 4.0f;
  config->follow_yaw_decel_radps2 = 16.0f;
  config->max_linear_mps = 1.0f;
  config->max_yaw_rate_radps = 3.0f;
  config->min_height_m = 0.1211f;
  config->max_height_m = 0.4737f;
  config->start_height_m = 0.339184f;
  config->max_step_us = 50000u;
  config->stats_period_us = 1000000u;
}

const char *fogbot_controller_config_check(const fogbot_controller_config *config) {
  if (config->command_lifetime_us == 0 || config->command_lifetime_us >= 0x80000000u) return "command_lifetime_us";
  if (!positive(config->rest_decel_mps2)) return "rest_decel_mps2";
  if (!positive(config->rest_yaw_decel_radps2)) return "rest_yaw_decel_radps2";
  if (!positive(config->follow_accel_mps2)) return "follow_accel_mps2";
  if (!positive(config->follow_decel_mps2)) return "follow_decel_mps2";
  if (!positive(config->follow_yaw_accel_radps2)) return "follow_yaw_accel_radps2";
  if (!positive(config->follow_yaw_decel_radps2)) return "follow_yaw_decel_radps2";
  if (!positive(config->max_linear_mps)) return "max_linear_mps";
  if (!positive(config->max_yaw_rate_radps)) return "max_yaw_rate_radps";
  if (!fogbot_link_is_finite(config->min_height_m)) return "min_height_m";
  if (!fogbot_link_is_finite(config->max_height_m) || !(config->max_height_m > config->min_height_m)) {
    return "max_height_m";
  }
  if (!fogbot_link_is_finite(config->start_height_m) || config->start_height_m < config->min_height_m ||
      config->start_height_m > config->max_height_m) {
    return "start_height_m";
  }
  if (config->max_step_us == 0 || config->max_step_us >= 0x80000000u) return "max_step_us";
  if (config->stats_period_us == 0 || config->stats_period_us >= 0x80000000u) return "stats_period_us";
  return NULL;
}

const char *fogbot_controller_init(fogbot_controller *c, const fogbot_controller_config *config, uint32_t now_us) {
  const char *bad = fogbot_controller_config_check(config);
  memset(c, 0, sizeof *c);
  c->config = *config;
  fogbot_link_decoder_init(&c->decoder);
  c->command_state = FOGBOT_LINK_COMMAND_NONE;
  c->height_m = config->start_height_m;
  c->command.height_m = config->start_height_m;
  c->last_step_us = now_us;
  c->last_stats_us = now_us;
  return bad;
}

/* A good command frame: clamp, take it as the newest, note an arm request. */
static void take_command(fogbot_controller *c, const fogbot_link_frame *frame, uint32_t now_us) {
  fogbot_link_command m;
  int clamped = 0;
  const fogbot_controller_config *k = &c->config;
  if (frame->type != FOGBOT_LINK_TYPE_COMMAND || !fogbot_link_unpack_command(frame->payload, frame->payload_bytes, &m)) {
    ++c->counters.commands_rejected;
    return;
  }
  m.linear_mps = clamp(m.linear_mps, -k->max_linear_mps, k->max_linear_mps, &clamped);
  m.yaw_rate_radps = clamp(m.yaw_rate_radps, -k->max_yaw_rate_radps, k->max_yaw_rate_radps, &clamped);
  m.height_m = clamp(m.height_m, k->min_height_m, k->max_height_m, &clamped);
  if (clamped) ++c->counters.commands_clamped;
  if (!c->have_arm_baseline) {
    c->have_arm_baseline = 1;
  } else if (m.arm_seq != c->last_arm_seq && m.arm_action != FOGBOT_LINK_ARM_NONE) {
    c->pending_arm = m.arm_action;
  }
  c->last_arm_seq = m.arm_seq;
  c->command = m;
  c->command_at_us = now_us;
  c->command_seq = frame->seq;
  c->command_state = FOGBOT_LINK_COMMAND_FRESH;
  ++c->counters.commands;
}

void fogbot_controller_receive(fogbot_controller *c, const uint8_t *bytes, size_t n, uint32_t now_us) {
  size_t i;
  for (i = 0; i < n; ++i) {
    fogbot_link_frame frame;
    if (fogbot_link_decoder_push(&c->decoder, bytes[i], &frame) == FOGBOT_LINK_FRAME) take_command(c, &frame, now_us);
  }
}

fogbot_setpoint fogbot_controller_step(fogbot_controller *c, uint32_t now_us) {
  const fogbot_controller_config *k = &c->config;
  fogbot_setpoint out;
  uint32_t dt_us = elapsed_us(now_us, c->last_step_us);
  float dt_s;
  if (dt_us > k->max_step_us) dt_us = k->max_step_us;
  dt_s = (float)dt_us * 1e-6f;
  c->last_step_us = now_us;
  /* Liveness first: a command older than its lifetime is no longer followed. */
  if (c->command_state == FOGBOT_LINK_COMMAND_FRESH && elapsed_us(now_us, c->command_at_us) > k->command_lifetime_us) {
    c->command_state = FOGBOT_LINK_COMMAND_EXPIRED;
    ++c->counters.lifetime_expiries;
  }
  if (c->command_state == FOGBOT_LINK_COMMAND_FRESH) {
    c->linear_mps = slew(c->linear_mps, c->command.linear_mps, k->follow_accel_mps2, k->follow_decel_mps2, dt_s);
    c->yaw_rate_radps =
        slew(c->yaw_rate_radps, c->command.yaw_rate_radps, k->follow_yaw_accel_radps2, k->follow_yaw_decel_radps2, dt_s);
    c->height_m = c->command.height_m;
  } else {
    c->linear_mps = slew(c->linear_mps, 0.0f, k->rest_decel_mps2, k->rest_decel_mps2, dt_s);
    c->yaw_rate_radps = slew(c->yaw_rate_radps, 0.0f, k->rest_yaw_decel_radps2, k->rest_yaw_decel_radps2, dt_s);
  }
  out.linear_mps = c->linear_mps;
  out.yaw_rate_radps = c->yaw_rate_radps;
  out.height_m = c->height_m;
  out.arm_action = c->pending_arm;
  out.command_state = c->command_state;
  if (c->pending_arm != FOGBOT_LINK_ARM_NONE) ++c->counters.arm_actions;
  c->pending_arm = FOGBOT_LINK_ARM_NONE;
  return out;
}

size_t fogbot_controller_build_state(fogbot_controller *c, const fogbot_link_state *robot, uint8_t *out, size_t cap) {
  fogbot_link_state m = *robot;
  size_t n;
  if (cap < FOGBOT_LINK_MAX_WIRE_BYTES) return 0;
  m.command_state = c->command_state;
  m.command_seq = c->command_seq;
  n = fogbot_link_encode_state(c->tx_seq, &m, out, cap);
  if (n > 0) ++c->tx_seq;
  return n;
}

fogbot_link_stats fogbot_controller_stats(const fogbot_controller *c) {
  fogbot_link_stats s;
  s.frames = c->decoder.counters.frames;
  s.crc_errors = c->decoder.counters.crc_errors;
  s.framing_errors = c->decoder.counters.framing_errors;
  s.drops = c->decoder.counters.drops;
  s.resyncs = c->decoder.counters.resyncs;
  s.lifetime_expiries = c->counters.lifetime_expiries;
  s.commands_rejected = c->counters.commands_rejected + c->decoder.counters.bad_frames;
  return s;
}

size_t fogbot_controller_build_stats(fogbot_controller *c, uint32_t now_us, uint8_t *out, size_t cap) {
  fogbot_link_stats s;
  size_t n;
  if (elapsed_us(now_us, c->last_stats_us) < c->config.stats_period_us) return 0;
  if (cap < FOGBOT_LINK_MAX_WIRE_BYTES) return 0;
  s = fogbot_controller_stats(c);
  n = fogbot_link_encode_stats(c->tx_seq, &s, out, cap);
  if (n > 0) {
    ++c->tx_seq;
    c->last_stats_us = now_us;
  }
  return n;
}
