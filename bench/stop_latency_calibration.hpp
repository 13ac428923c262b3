#pragma once
// Calibration of the adaptive window's loss model: does it false-stop as often as it says it will?
// One source drives without a pause for drive_s seconds from a cold start, its packets through the
// netsim impairment model (same seeds as bench/stop_latency_sim.hpp's runs, another send pattern).
// At every accepted packet the model's own false-stop probability for the deadline it set
// (silence_probability of the estimator's model at deadline minus send time: the "aimed" false
// stops) is summed, beside the false stops that happened (no later packet accepted by that
// deadline). Both are split by how many loss bursts the link had started before the packet (the
// ground truth, which the model sees 64 slots later), so that a cold start's first bursts, which no
// model can know, are told apart from a model that is wrong once it has seen the link. Virtual time,
// no ticks (a deadline acts exactly when it passes).

#include <array>
#include <cstdint>
#include <string>

#include "edge_agent/core/config.hpp"

namespace fogbot::bench {

/// The phases of a run, by loss bursts started before the packet: none, 1, 2-9, 10-99, 100 and more.
inline constexpr std::array<uint64_t, 5> kCalibrationPhaseFirstBurst{0, 1, 2, 10, 100};

struct CalibrationPhase {
  double driven_s = 0.0;
  double aimed = 0.0;      ///< the model's expected false stops
  uint64_t measured = 0;   ///< the false stops that happened
};

struct Calibration {
  std::array<CalibrationPhase, kCalibrationPhaseFirstBurst.size()> phases{};
  double driven_s = 0.0;
  double aimed = 0.0;
  uint64_t measured = 0;
};

/// Drives one teleop source for drive_s from a cold start. Deterministic for its arguments.
Calibration calibrate(const std::string& profile, const edge::EdgeConfig& config, int64_t period_us,
                      uint64_t seed, double drive_s);

}  // namespace fogbot::bench
