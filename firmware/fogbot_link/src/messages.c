/* Payload packing (see messages.h). Floats travel as their binary32 bits. */
#include "fogbot_link/messages.h"

#include <string.h>

/* The wire carries binary32 floats: a platform whose float is not 32 bits fails to compile here. */
typedef char fogbot_link_float_is_32_bits[sizeof(float) == 4 ? 1 : -1];

typedef struct writer {
  uint8_t *at;
} writer;

typedef struct reader {
  const uint8_t *at;
  int ok;
} reader;

static void put_u8(writer *w, uint8_t v) { *w->at++ = v; }
static void put_u16(writer *w, uint16_t v) {
  put_u8(w, (uint8_t)(v & 0xFFu));
  put_u8(w, (uint8_t)(v >> 8));
}
static void put_u32(writer *w, uint32_t v) {
  put_u16(w, (uint16_t)(v & 0xFFFFu));
  put_u16(w, (uint16_t)(v >> 16));
}
static void put_f32(writer *w, float v) {
  uint32_t bits;
  memcpy(&bits, &v, sizeof bits);
  put_u32(w, bits);
}

static uint8_t get_u8(reader *r) { return *r->at++; }
static uint16_t get_u16(reader *r) {
  const uint16_t low = get_u8(r);
  return (uint16_t)(low | (uint16_t)(get_u8(r) << 8));
}
static uint32_t get_u32(reader *r) {
  const uint32_t low = get_u16(r);
  return low | ((uint32_t)get_u16(r) << 16);
}
static float get_f32(reader *r) {
  const uint32_t bits = get_u32(r);
  float v;
  memcpy(&v, &bits, sizeof v);
  if (!fogbot_link_is_finite(v)) r->ok = 0;
  return v;
}
/* A byte that must be at most `last`. */
static uint8_t get_enum(reader *r, uint8_t last) {
  const uint8_t v = get_u8(r);
  if (v > last) r->ok = 0;
  return v;
}

int fogbot_link_is_finite(float value) {
  uint32_t bits;
  memcpy(&bits, &value, sizeof bits);
  return (bits & 0x7F800000u) != 0x7F800000u;
}

void fogbot_link_pack_command(const fogbot_link_command *m, uint8_t out[FOGBOT_LINK_COMMAND_BYTES]) {
  writer w;
  w.at = out;
  put_f32(&w, m->linear_mps);
  put_f32(&w, m->yaw_rate_radps);
  put_f32(&w, m->height_m);
  put_u8(&w, m->arm_action);
  put_u32(&w, m->arm_seq);
}

int fogbot_link_unpack_command(const uint8_t *in, size_t n, fogbot_link_command *m) {
  reader r;
  if (n != FOGBOT_LINK_COMMAND_BYTES) return 0;
  r.at = in;
  r.ok = 1;
  m->linear_mps = get_f32(&r);
  m->yaw_rate_radps = get_f32(&r);
  m->height_m = get_f32(&r);
  m->arm_action = get_enum(&r, FOGBOT_LINK_ARM_LAST);
  m->arm_seq = get_u32(&r);
  return r.ok;
}

void fogbot_link_pack_state(const fogbot_link_state *m, uint8_t out[FOGBOT_LINK_STATE_BYTES]) {
  writer w;
  w.at = out;
  put_u32(&w, m->controller_time_us);
  put_f32(&w, m->linear_mps);
  put_f32(&w, m->yaw_rate_radps);
  put_f32(&w, m->height_m);
  put_f32(&w, m->lean_rad);
  put_f32(&w, m->pitch_rad);
  put_f32(&w, m->odom_x_m);
  put_f32(&w, m->odom_y_m);
  put_f32(&w, m->odom_heading_rad);
  put_u8(&w, m->fell);
  put_u8(&w, m->box_grasped);
  put_u8(&w, m->arm_phase);
  put_u8(&w, m->command_state);
  put_u16(&w, m->command_seq);
}

int fogbot_link_unpack_state(const uint8_t *in, size_t n, fogbot_link_state *m) {
  reader r;
  if (n != FOGBOT_LINK_STATE_BYTES) return 0;
  r.at = in;
  r.ok = 1;
  m->controller_time_us = get_u32(&r);
  m->linear_mps = get_f32(&r);
  m->yaw_rate_radps = get_f32(&r);
  m->height_m = get_f32(&r);
  m->lean_rad = get_f32(&r);
  m->pitch_rad = get_f32(&r);
  m->odom_x_m = get_f32(&r);
  m->odom_y_m = get_f32(&r);
  m->odom_heading_rad = get_f32(&r);
  m->fell = get_enum(&r, 1);
  m->box_grasped = get_enum(&r, 1);
  m->arm_phase = get_enum(&r, FOGBOT_LINK_PHASE_LAST);
  m->command_state = get_enum(&r, FOGBOT_LINK_COMMAND_LAST);
  m->command_seq = get_u16(&r);
  return r.ok;
}

void fogbot_link_pack_stats(const fogbot_link_stats *m, uint8_t out[FOGBOT_LINK_STATS_BYTES]) {
  writer w;
  w.at = out;
  put_u32(&w, m->frames);
  put_u32(&w, m->crc_errors);
  put_u32(&w, m->framing_errors);
  put_u32(&w, m->drops);
  put_u32(&w, m->resyncs);
  put_u32(&w, m->lifetime_expiries);
  put_u32(&w, m->commands_rejected);
}

int fogbot_link_unpack_stats(const uint8_t *in, size_t n, fogbot_link_stats *m) {
  reader r;
  if (n != FOGBOT_LINK_STATS_BYTES) return 0;
  r.at = in;
  r.ok = 1;
  m->frames = get_u32(&r);
  m->crc_errors = get_u32(&r);
  m->framing_errors = get_u32(&r);
  m->drops = get_u32(&r);
  m->resyncs = get_u32(&r);
  m->lifetime_expiries = get_u32(&r);
  m->commands_rejected = get_u32(&r);
  return r.ok;
}

size_t fogbot_link_encode_command(uint16_t seq, const fogbot_link_command *m, uint8_t *out, size_t cap) {
  uint8_t payload[FOGBOT_LINK_COMMAND_BYTES];
  fogbot_link_pack_command(m, payload);
  return fogbot_link_build_frame(FOGBOT_LINK_TYPE_COMMAND, seq, payload, sizeof payload, out, cap);
}

size_t fogbot_link_encode_state(uint16_t seq, const fogbot_link_state *m, uint8_t *out, size_t cap) {
  uint8_t payload[FOGBOT_LINK_STATE_BYTES];
  fogbot_link_pack_state(m, payload);
  return fogbot_link_build_frame(FOGBOT_LINK_TYPE_STATE, seq, payload, sizeof payload, out, cap);
}

size_t fogbot_link_encode_stats(uint16_t seq, const fogbot_link_stats *m, uint8_t *out, size_t cap) {
  uint8_t payload[FOGBOT_LINK_STATS_BYTES];
  fogbot_link_pack_stats(m, payload);
  return fogbot_link_build_frame(FOGBOT_LINK_TYPE_STATS, seq, payload, sizeof payload, out, cap);
}
