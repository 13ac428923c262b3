/* The controller side of the fogbot serial link, for a microcontroller's firmware: it parses the
 * host's commands from the received bytes, keeps the command lifetime, hands the balance loop the
 * set-point to follow, and builds the state and statistics frames to send back.
 *
 * The command lifetime (after HEBI's command_lifetime and ODrive's watchdog): a command is followed
 * for command_lifetime_us after it arrived. With no fresh command for longer, the controller reports
 * FOGBOT_LINK_COMMAND_EXPIRED and the set-point's speeds ramp to zero at rest_decel_mps2 and
 * rest_yaw_decel_radps2 (a constant deceleration, the host's normal stopping limits), the height held;
 * the firmware's balance loop keeps balancing throughout. The next good command resumes following.
 *
 * While commands are fresh the set-point follows them through a slew limit (follow_*), set above the
 * host's own ramps so that they pass unchanged; it bounds what a host that jumps, or a command after
 * an expiry, can ask of the balance loop in one tick.
 *
 * Arm actions: a command whose arm_seq differs from the previous command's starts its arm_action
 * once (set-point arm_action for one step). The first command after start-up only takes its arm_seq
 * as the baseline: a controller that restarts never replays the host's last action.
 *
 * Use: fogbot_controller_init once; fogbot_controller_receive with every byte or block of bytes the
 * UART delivers (from the main loop, not from an interrupt that may preempt step); then at the
 * balance loop's rate fogbot_controller_step, and send what fogbot_controller_build_state and
 * fogbot_controller_build_stats return. Time is the caller's microsecond clock as uint32_t; it may
 * wrap (intervals are computed modulo 2^32), and a millisecond clock times 1000 works too.
 * No allocation, no OS, float arithmetic only. */
#ifndef FOGBOT_LINK_CONTROLLER_H
#define FOGBOT_LINK_CONTROLLER_H

#include <stddef.h>
#include <stdint.h>

#include "fogbot_link/decoder.h"
#include "fogbot_link/messages.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The controller's limits and timings. fogbot_controller_default_config fills in fogbot's values;
 * the limits there are the simulated robot's (docs/sim.md): set the robot's own. */
typedef struct fogbot_controller_config {
  uint32_t command_lifetime_us;  /* 200000: no fresh command this long and the robot comes to rest */
  float rest_decel_mps2;         /* 2: the ramp to rest after an expiry, linear ... */
  float rest_yaw_decel_radps2;   /* 4: ... and yaw */
  float follow_accel_mps2;       /* 2: while following, the speed's magnitude grows at most this fast ... */
  float follow_decel_mps2;       /* 8: ... and shrinks at most this fast */
  float follow_yaw_accel_radps2; /* 4 */
  float follow_yaw_decel_radps2; /* 16 */
  float max_linear_mps;          /* 1: commands beyond are clamped (and counted) */
  float max_yaw_rate_radps;      /* 3 */
  float min_height_m;            /* 0.1211 */
  float max_height_m;            /* 0.4737 */
  float start_height_m;          /* 0.339184: the height before the first command */
  uint32_t max_step_us;          /* 50000: a step after a longer pause ramps as if this long */
  uint32_t stats_period_us;      /* 1000000: how often build_stats sends */
} fogbot_controller_config;

/** What the balance loop follows after a step. */
typedef struct fogbot_setpoint {
  float linear_mps;
  float yaw_rate_radps;
  float height_m;
  uint8_t arm_action;    /* an arm action to start now (once), FOGBOT_LINK_ARM_NONE otherwise */
  uint8_t command_state; /* FOGBOT_LINK_COMMAND_* */
} fogbot_setpoint;

/** The controller's own counters (the decoder's are in decoder.counters). They wrap at 2^32. */
typedef struct fogbot_controller_counters {
  uint32_t commands;          /* commands accepted */
  uint32_t commands_rejected; /* good frames refused: bad values, or not a command */
  uint32_t commands_clamped;  /* accepted with a value clamped to the limits */
  uint32_t lifetime_expiries; /* times the lifetime ran out while following */
  uint32_t arm_actions;       /* arm actions handed to the balance loop */
} fogbot_controller_counters;

/** The controller's whole state; plain data, no pointers, about 300 bytes. */
typedef struct fogbot_controller {
  fogbot_controller_config config;
  fogbot_link_decoder decoder;
  fogbot_link_command command; /* the newest accepted command, clamped */
  uint32_t command_at_us;
  uint16_t command_seq;
  uint8_t command_state;
  uint8_t pending_arm;
  int have_arm_baseline;
  uint32_t last_arm_seq;
  float linear_mps; /* the set-point handed out */
  float yaw_rate_radps;
  float height_m;
  uint32_t last_step_us; /* the previous step, or init */
  uint16_t tx_seq;
  uint32_t last_stats_us;
  fogbot_controller_counters counters;
} fogbot_controller;

/** fogbot's defaults (the values in the comments above). */
void fogbot_controller_default_config(fogbot_controller_config *config);

/** NULL when the configuration is usable, else the name of the first bad field: every limit finite
 * and > 0, min_height_m < max_height_m, start_height_m between them, the lifetime, step and stats
 * period > 0. */
const char *fogbot_controller_config_check(const fogbot_controller_config *config);

/** Starts the controller at now_us: no command, at rest, at start_height_m. Returns what
 * fogbot_controller_config_check returns; on a bad configuration the controller is not usable. */
const char *fogbot_controller_init(fogbot_controller *c, const fogbot_controller_config *config, uint32_t now_us);

/** Feeds received bytes, which arrived at now_us. Good command frames are taken at once; everything
 * else is counted. */
void fogbot_controller_receive(fogbot_controller *c, const uint8_t *bytes, size_t n, uint32_t now_us);

/** Advances to now_us: applies the command lifetime, then the ramps over the time since the previous
 * step (or init), at most max_step_us. Call at the balance loop's rate. */
fogbot_setpoint fogbot_controller_step(fogbot_controller *c, uint32_t now_us);

/** Builds the state frame to send after a step: `robot` is what the sensors and the balance loop
 * report; the library fills in command_state and command_seq itself. Returns the bytes to send (0 if
 * out is smaller than FOGBOT_LINK_MAX_WIRE_BYTES). */
size_t fogbot_controller_build_state(fogbot_controller *c, const fogbot_link_state *robot, uint8_t *out, size_t cap);

/** Builds the statistics frame when stats_period_us has passed since the last one (0 otherwise). */
size_t fogbot_controller_build_stats(fogbot_controller *c, uint32_t now_us, uint8_t *out, size_t cap);

/** The counters the statistics frame carries. */
fogbot_link_stats fogbot_controller_stats(const fogbot_controller *c);

#ifdef __cplusplus
}
#endif

#endif
