#include "edge_agent/core/false_stop_model.hpp"

#include <array>
#include <cmath>

namespace fogbot::edge {
namespace {

// P(delay > x) for a Gaussian delay; beyond 8 sigma the tail is taken as exactly 0 or 1, which
// saves the erfc and changes the result by less than 1e-15.
double late_probability(double x_us, double mean_us, double sigma_us) {
  if (!(sigma_us > 0.0)) return x_us < mean_us ? 1.0 : 0.0;
  const double z = (x_us - mean_us) / sigma_us;
  if (z > 8.0) return 0.0;
  if (z < -8.0) return 1.0;
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

}  // namespace

double continuation_probability(const ArrivalModel& model, int run) {
  if (!(model.burst_continue_weight > 0.0)) return model.burst_continue;
  const double seen = static_cast<double>(run - 1);
  return (model.burst_continue * model.burst_continue_weight + seen) / (model.burst_continue_weight + seen);
}

double silence_probability(const ArrivalModel& model, double window_us) {
  if (!(model.period_us > 0.0)) return 1.0;
  // Forward recursion over the packets after the latest one. lost[r] is P(every packet so far missed
  // the deadline, and the last r were lost); `late` is P(every packet so far missed it and the last
  // one was delivered, too late). The latest packet itself arrived: the chain starts delivered.
  std::array<double, kMaxModelRun + 1> continuation{};
  for (int r = 1; r <= kMaxModelRun; ++r) continuation[static_cast<std::size_t>(r)] = continuation_probability(model, r);
  std::array<double, kMaxModelRun + 1> lost{};
  double late = 1.0;
  for (int j = 1; j <= kMaxModelPackets; ++j) {
    const double slack_us = window_us - static_cast<double>(j) * model.period_us;
    if (slack_us < 0.0) break;  // sent after the deadline: cannot have arrived by then
    double delivered = late * (1.0 - model.burst_start);
    const double longest = lost[kMaxModelRun] * continuation[kMaxModelRun];
    for (std::size_t r = kMaxModelRun; r >= 1; --r) {
      delivered += lost[r] * (1.0 - continuation[r]);
      lost[r] = r > 1 ? lost[r - 1] * continuation[r - 1] : late * model.burst_start;
    }
    lost[kMaxModelRun] += longest;
    late = delivered * late_probability(slack_us, model.delay_mean_us, model.spread_us);
  }
  double silent = late;
  for (std::size_t r = 1; r <= kMaxModelRun; ++r) silent += lost[r];
  return silent;
}

double shortest_window_us(const ArrivalModel& model, double probability, double low_us, double high_us,
                          double resolution_us) {
  if (silence_probability(model, high_us) > probability) return high_us;
  if (silence_probability(model, low_us) <= probability) return low_us;
  double too_short = low_us;
  double enough = high_us;
  while (enough - too_short > resolution_us) {
    const double middle = 0.5 * (too_short + enough);
    if (silence_probability(model, middle) > probability) {
      too_short = middle;
    } else {
      enough = middle;
    }
  }
  return enough;
}

}  // namespace fogbot::edge
