#include "scenario/scripts.hpp"

namespace fogbot::scenario {

// The console's script format (console/core/script.hpp, docs/console.md): "drive L Y for D",
// "stop", "pickup start", "wait D", "wait until C within D" (aborts the script on time-out),
// "expect C", "expect C within D"; conditions include "link up", "pickup done|succeeded",
// "stopped", "not fell".

std::string pickup_script(int timeout_s) {
  std::string t = std::to_string(timeout_s) + "s";
  return "# fogbot-scenario: autonomous pickup\n"
         "wait until link up within 10s\n"
         "pickup start\n"
         "wait until pickup done within " + t + "\n"
         "expect pickup succeeded\n"
         "# the box must stay held clear of its support for 2 s (judged by the edge's report)\n"
         "wait 3s\n"
         "expect not fell\n";
}

std::string teleop_course_script() {
  return "# fogbot-scenario: teleop course; each stop is a stop-latency probe\n"
         "wait until link up within 10s\n"
         "drive 0.3 0.0 for 4s\n"
         "stop\n"
         "expect stopped within 2s\n"
         "drive 0.0 0.5 for 2s\n"
         "stop\n"
         "expect stopped within 2s\n"
         "drive 0.3 0.3 for 3s\n"
         "stop\n"
         "expect stopped within 2s\n"
         "drive -0.2 0.0 for 2s\n"
         "stop\n"
         "expect stopped within 2s\n"
         "drive 0.4 -0.2 for 3s\n"
         "stop\n"
         "expect stopped within 2s\n"
         "expect not fell\n";
}

std::string drive_loop_script(int duration_s) {
  std::string script = "# fogbot-scenario: background driving during faults\n"
                       "wait until link up within 10s\n";
  for (int t = 0; t < duration_s; t += 5) {
    script += "drive 0.2 0.0 for 2s\nstop\nwait 500ms\ndrive -0.2 0.1 for 2s\nstop\nwait 500ms\n";
  }
  return script;
}

std::string circle_drive_script(int duration_s) {
  return "# fogbot-scenario: driving while the robot's relay node fails\n"
         "wait until link up within 10s\n"
         "drive 0.15 0.4 for " + std::to_string(duration_s) + "s\n"
         "stop\n"
         "expect stopped within 2s\n"
         "expect not fell\n";
}

std::string recovery_script() {
  return "# fogbot-scenario: after the console restart\n"
         "wait until link up within 10s\n"
         "drive 0.2 0.0 for 2s\n"
         "stop\n"
         "expect stopped within 2s\n"
         "expect not fell\n";
}

std::string intruder_script() {
  return "# fogbot-scenario: a sender with a wrong key\n"
         "drive 0.5 0.0 for 3s\n"
         "stop\n";
}

}  // namespace fogbot::scenario
