// A fingerprint of the simulated world's behaviour: scripted, seeded runs of the scenes that reach
// every part of World (the table, carrier, floor and empty scenes; random and explicit pushes, the
// other faults, the grasp aid, release, the camera), hashed step by step. Two builds of World that
// print the same fingerprints behave bit-identically on these runs; a refactoring of World must keep
// them (run `fogbot-sim-trace` before and after and compare).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fogbot::sim::trace {

/// FNV-1a (64 bit) of everything the runs observe, per kind of observation.
struct TraceHashes {
  std::string scene;
  uint64_t truth = 0;    ///< GroundTruth after every step
  uint64_t state = 0;    ///< RobotState (the robot's own estimate) after every step
  uint64_t sensors = 0;  ///< SensorReading and WorldCounters after every step
  uint64_t views = 0;    ///< camera_pose() and scene_view() at every frame
  uint64_t frames = 0;   ///< every rendered frame's pixels, capture time and sequence number
  uint64_t steps = 0;
  uint64_t frames_rendered = 0;
  uint64_t attachments = 0;  ///< the grasp aid's attachments in the run (the script should reach it)
  uint64_t pushes = 0;

  bool operator==(const TraceHashes&) const = default;
};

/// The scripted scenes: "table" (grasp and release at the spot, random pushes, faults set at run
/// time), "carrier" (a person walks in, hands the box over), "dodge" (the person steps away after the
/// commit), "floor" (box on the floor, the robot drives and turns near it), "external" (no box, the
/// controller outside the world through sensors() and set_actuators()).
std::vector<std::string> scene_names();

/// Runs one scene for `seconds` of simulated time. Throws std::invalid_argument for an unknown name.
TraceHashes run_trace(const std::string& scene, uint64_t seed, double seconds);

/// One line: scene and hashes in hexadecimal.
std::string to_string(const TraceHashes& hashes);

}  // namespace fogbot::sim::trace
