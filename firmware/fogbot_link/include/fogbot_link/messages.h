/* The payloads of the serial link's three messages, packed little-endian with IEEE-754 binary32
 * floats (docs/balancer_link.md has the byte offsets). The same content as the UDP link's
 * balancer_command and balancer_state, sized for a UART: the controller's clock is 32 bits of
 * microseconds, and the state echoes the newest command's sequence number and the command lifetime's
 * verdict. Unpacking refuses non-finite floats and out-of-range enumerations. */
#ifndef FOGBOT_LINK_MESSAGES_H
#define FOGBOT_LINK_MESSAGES_H

#include <stddef.h>
#include <stdint.h>

#include "fogbot_link/frame.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Arm actions, as the UDP link numbers them (protocol::ArmActionKind, 0: none). */
enum {
  FOGBOT_LINK_ARM_NONE = 0,
  FOGBOT_LINK_ARM_GRASP = 1,
  FOGBOT_LINK_ARM_RELEASE = 2,
  FOGBOT_LINK_ARM_CLAP = 3,
  FOGBOT_LINK_ARM_DISCO = 4,
  FOGBOT_LINK_ARM_LAST = FOGBOT_LINK_ARM_DISCO
};

/* Arm phases, as the UDP link numbers them (protocol::ArmPhase). */
enum {
  FOGBOT_LINK_PHASE_IDLE = 0,
  FOGBOT_LINK_PHASE_MOVING = 1,
  FOGBOT_LINK_PHASE_CLOSING = 2,
  FOGBOT_LINK_PHASE_LIFTING = 3,
  FOGBOT_LINK_PHASE_HOLDING = 4,
  FOGBOT_LINK_PHASE_RELEASING = 5,
  FOGBOT_LINK_PHASE_FAILED = 6,
  FOGBOT_LINK_PHASE_PRESET = 7,
  FOGBOT_LINK_PHASE_LAST = FOGBOT_LINK_PHASE_PRESET
};

/* What the command lifetime says about the commands the controller follows. */
enum {
  FOGBOT_LINK_COMMAND_NONE = 0,    /* no command since start-up: at rest */
  FOGBOT_LINK_COMMAND_FRESH = 1,   /* following a command younger than the lifetime */
  FOGBOT_LINK_COMMAND_EXPIRED = 2, /* the lifetime ran out: coming to rest by itself, balancing */
  FOGBOT_LINK_COMMAND_LAST = FOGBOT_LINK_COMMAND_EXPIRED
};

/** Host -> controller: the set-point, already ramped by the host, and the arm request. */
typedef struct fogbot_link_command {
  float linear_mps;
  float yaw_rate_radps;
  float height_m;
  uint8_t arm_action; /* FOGBOT_LINK_ARM_*; acts once per new arm_seq */
  uint32_t arm_seq;
} fogbot_link_command;

/** Controller -> host: what the robot's sensors and controller report. */
typedef struct fogbot_link_state {
  uint32_t controller_time_us; /* the controller's clock, wrapping */
  float linear_mps;
  float yaw_rate_radps;
  float height_m;
  float lean_rad;
  float pitch_rad;
  float odom_x_m;
  float odom_y_m;
  float odom_heading_rad;
  uint8_t fell;          /* 0 or 1 */
  uint8_t box_grasped;   /* 0 or 1 */
  uint8_t arm_phase;     /* FOGBOT_LINK_PHASE_* */
  uint8_t command_state; /* FOGBOT_LINK_COMMAND_* */
  uint16_t command_seq;  /* frame sequence number of the newest command accepted (0 before any) */
} fogbot_link_state;

/** Controller -> host, once a second: the controller's view of the link. */
typedef struct fogbot_link_stats {
  uint32_t frames;             /* good frames received */
  uint32_t crc_errors;
  uint32_t framing_errors;
  uint32_t drops;
  uint32_t resyncs;
  uint32_t lifetime_expiries;  /* times the command lifetime ran out */
  uint32_t commands_rejected;  /* good frames with values the controller refused */
} fogbot_link_stats;

/* Each writes exactly FOGBOT_LINK_<TYPE>_BYTES into out. */
void fogbot_link_pack_command(const fogbot_link_command *m, uint8_t out[FOGBOT_LINK_COMMAND_BYTES]);
void fogbot_link_pack_state(const fogbot_link_state *m, uint8_t out[FOGBOT_LINK_STATE_BYTES]);
void fogbot_link_pack_stats(const fogbot_link_stats *m, uint8_t out[FOGBOT_LINK_STATS_BYTES]);

/* Each returns 1 and fills *m when n is the payload size and every value is in range (floats
 * finite, enumerations known, flags 0 or 1); otherwise 0 and *m is unspecified. */
int fogbot_link_unpack_command(const uint8_t *in, size_t n, fogbot_link_command *m);
int fogbot_link_unpack_state(const uint8_t *in, size_t n, fogbot_link_state *m);
int fogbot_link_unpack_stats(const uint8_t *in, size_t n, fogbot_link_stats *m);

/* Each packs the message and builds its frame with sequence number `seq` into out (capacity cap;
 * FOGBOT_LINK_MAX_WIRE_BYTES is always enough). Returns the bytes to send, 0 when out is too small. */
size_t fogbot_link_encode_command(uint16_t seq, const fogbot_link_command *m, uint8_t *out, size_t cap);
size_t fogbot_link_encode_state(uint16_t seq, const fogbot_link_state *m, uint8_t *out, size_t cap);
size_t fogbot_link_encode_stats(uint16_t seq, const fogbot_link_stats *m, uint8_t *out, size_t cap);

/** Whether a float is finite, from its bits (so it holds under -ffast-math too). */
int fogbot_link_is_finite(float value);

#ifdef __cplusplus
}
#endif

#endif
