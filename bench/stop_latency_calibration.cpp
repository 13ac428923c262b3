#include "bench/stop_latency_calibration.hpp"

#include <algorithm>
#include <vector>

#include "edge_agent/core/false_stop_model.hpp"
#include "edge_agent/core/source_channel.hpp"
#include "sim/network/impairment.hpp"

namespace fogbot::bench {
namespace {

struct Copy {
  int64_t arrival_us;
  uint64_t seq;
  int64_t sent_us;
  uint64_t bursts_before;  // loss bursts the link had started before this packet was sent
};

std::size_t phase_of(uint64_t bursts_before) {
  std::size_t phase = 0;
  for (std::size_t i = 0; i < kCalibrationPhaseFirstBurst.size(); ++i) {
    if (bursts_before >= kCalibrationPhaseFirstBurst[i]) phase = i;
  }
  return phase;
}

}  // namespace

Calibration calibrate(const std::string& profile, const edge::EdgeConfig& config, int64_t period_us,
                      uint64_t seed, double drive_s) {
  netsim::Impairment impairment(netsim::parse_profile(profile), seed);
  std::vector<Copy> copies;
  const int64_t start_us = 1234;
  const int64_t end_us = start_us + static_cast<int64_t>(drive_s * 1e6);
  uint64_t seq = 0;
  uint64_t bursts = 0;
  bool previous_lost = false;
  for (int64_t sent = start_us; sent < end_us; sent += period_us) {
    const netsim::Impairment::Fate fate = impairment.on_send(sent, 118);
    ++seq;
    const bool lost = fate.copies == 0;
    for (int i = 0; i < fate.copies; ++i) {
      copies.push_back(Copy{fate.deliver_us[static_cast<std::size_t>(i)], seq, sent, bursts});
    }
    if (lost && !previous_lost) ++bursts;
    previous_lost = lost;
  }
  std::stable_sort(copies.begin(), copies.end(),
                   [](const Copy& a, const Copy& b) { return a.arrival_us < b.arrival_us; });

  edge::SourceChannel channel(edge::Source::teleop, config);
  Calibration out;
  const double period_s = static_cast<double>(period_us) * 1e-6;
  bool has_deadline = false;
  int64_t deadline_us = 0;
  std::size_t deadline_phase = 0;
  bool has_sent = false;
  int64_t previous_sent_us = 0;
  for (const Copy& c : copies) {
    edge::DriveCommand command;
    command.source = edge::Source::teleop;
    command.seq = c.seq;
    command.sent_us = c.sent_us;
    command.linear_mps = 0.4F;
    command.deadman = true;
    command.ttl_ms = 500;
    const edge::SourceChannel::DriveResult result = channel.on_drive(command, c.arrival_us, false);
    if (result.verdict != edge::DriveVerdict::accepted) continue;
    // The previous accepted packet's deadline passed before this one came: a false stop.
    if (has_deadline && c.arrival_us >= deadline_us) {
      ++out.phases[deadline_phase].measured;
      ++out.measured;
    }
    const std::size_t phase = phase_of(c.bursts_before);
    deadline_us = channel.deadline_us();
    has_deadline = true;
    deadline_phase = phase;
    const edge::ArrivalEstimator& estimator = channel.estimator();
    // The model's rate is its silence probability per period: an accepted packet stands for the
    // periods since the previous accepted one (the packets lost or overtaken in between).
    const double periods =
        has_sent ? static_cast<double>(c.sent_us - previous_sent_us) / static_cast<double>(period_us) : 1.0;
    has_sent = true;
    previous_sent_us = c.sent_us;
    if (estimator.warm()) {
      const double aimed =
          periods * edge::silence_probability(estimator.model(), static_cast<double>(deadline_us - c.sent_us));
      out.phases[phase].aimed += aimed;
      out.aimed += aimed;
    }
  }
  // Driven time by phase: each packet slot stands for one period.
  std::vector<uint64_t> bursts_at_seq(seq + 1, 0);
  for (const Copy& c : copies) bursts_at_seq[c.seq] = c.bursts_before;
  uint64_t carried = 0;
  for (uint64_t s = 1; s <= seq; ++s) {
    // A lost packet has no copy: it belongs to the phase of the packet before it.
    if (bursts_at_seq[s] > carried) carried = bursts_at_seq[s];
    out.phases[phase_of(carried)].driven_s += period_s;
  }
  out.driven_s = static_cast<double>(seq) * period_s;
  return out;
}

}  // namespace fogbot::bench
