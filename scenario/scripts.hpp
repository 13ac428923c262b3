#pragma once
// Every console script the harness generates, in one place, so that they follow the console's
// script format (docs/console.md) from here alone.

#include <string>

namespace fogbot::scenario {

/// Static or carrier pickup: start the IBVS pickup and expect it to succeed within timeout_s.
std::string pickup_script(int timeout_s);

/// The teleop course with explicit stops between legs (stop-latency probes of cause "explicit").
/// Its first leg lasts 4 s: the harness cuts the link during it (a liveness probe).
std::string teleop_course_script();

/// A drive loop of about duration_s seconds (forward, stop, back, stop, ...) with no expectations,
/// the background traffic of the fault scenario.
std::string drive_loop_script(int duration_s);

/// The failover scenario's operator: one slow circle of about duration_s seconds (so the robot is
/// being driven when its node dies), then a stop.
std::string circle_drive_script(int duration_s);

/// The short script of the console restarted after the fault scenario's kill: drive, stop.
std::string recovery_script();

/// What the console with a wrong key tries to do.
std::string intruder_script();

}  // namespace fogbot::scenario
