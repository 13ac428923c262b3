#include "sim/network/impairment.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fogbot::netsim {
namespace {

// Shape of the Pareto part: 5 keeps the fourth moment finite, so the sample standard deviation of
// 100k packets converges to within a few percent, and still gives a visibly long right tail.
constexpr double kParetoShape = 5.0;
// Standardisation of a Pareto(x_m = 1, shape a): mean a/(a-1), variance a/((a-1)^2 (a-2)).
const double kParetoMean = kParetoShape / (kParetoShape - 1.0);
const double kParetoStd =
    std::sqrt(kParetoShape / ((kParetoShape - 1.0) * (kParetoShape - 1.0) * (kParetoShape - 2.0)));

// splitmix64, to derive independent generator seeds from one user seed.
uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31U);
}

}  // namespace

Impairment::Impairment(const Profile& profile, uint64_t seed)
    : profile_(profile),
      delay_rng_(splitmix64(seed ^ 0x1ULL)),
      loss_rng_(splitmix64(seed ^ 0x2ULL)),
      duplicate_rng_(splitmix64(seed ^ 0x3ULL)),
      reorder_rng_(splitmix64(seed ^ 0x4ULL)) {
  validate(profile_);
}

double Impairment::uniform01(std::mt19937_64& rng) {
  // 53 random bits: uniform on [0, 1), identical on every standard library.
  return static_cast<double>(rng() >> 11U) * 0x1.0p-53;
}

double Impairment::standard_normal() {
  // Box-Muller; 1 - u lies in (0, 1], so the logarithm is finite.
  double u1 = 1.0 - uniform01(delay_rng_);
  double u2 = uniform01(delay_rng_);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

double Impairment::standard_pareto() {
  // Inverse CDF of Pareto(x_m = 1, shape a): x = u^(-1/a), then mean 0 and standard deviation 1.
  double u = 1.0 - uniform01(delay_rng_);
  double x = std::pow(u, -1.0 / kParetoShape);
  return (x - kParetoMean) / kParetoStd;
}

int64_t Impairment::sample_delay_us() {
  double delay_ms = profile_.delay_ms;
  if (profile_.jitter_ms > 0.0) {
    double z = 0;
    switch (profile_.distribution) {
      case Distribution::uniform: z = 2.0 * uniform01(delay_rng_) - 1.0; break;
      case Distribution::normal: z = standard_normal(); break;
      case Distribution::pareto: z = standard_pareto(); break;
      case Distribution::paretonormal: {
        // netem's paretonormal table: 0.25 normal + 0.75 pareto; the weighted sum has standard
        // deviation sqrt(0.25^2 + 0.75^2), divided out so that jitter stays the standard deviation.
        double normal = standard_normal();
        double pareto = standard_pareto();
        z = (0.25 * normal + 0.75 * pareto) / std::sqrt(0.25 * 0.25 + 0.75 * 0.75);
        break;
      }
    }
    delay_ms += z * profile_.jitter_ms;
  }
  return std::llround(std::max(0.0, delay_ms) * 1000.0);
}

bool Impairment::lose() {
  if (profile_.gilbert_elliott) {
    // netem loss_gilb_ell(): the loss is decided with the probability of the state the packet finds,
    // then the state moves on.
    double transition = uniform01(loss_rng_);
    double loss = uniform01(loss_rng_);
    bool lost = false;
    if (ge_bad_state_) {
      lost = loss < profile_.ge_h_pct / 100.0;
      if (transition < profile_.ge_r_pct / 100.0) ge_bad_state_ = false;
    } else {
      lost = loss < profile_.ge_k_pct / 100.0;
      if (transition < profile_.ge_p_pct / 100.0) ge_bad_state_ = true;
    }
    return lost;
  }
  if (profile_.loss_pct <= 0.0) return false;
  // Two-state Markov chain: P(loss | last lost) = c + (1-c) p, P(loss | last kept) = (1-c) p. Its
  // stationary loss rate is exactly p, unlike netem's get_crandom() mixing, and bursts have mean
  // length 1 / (1 - c - (1-c) p).
  double p = profile_.loss_pct / 100.0;
  double c = profile_.loss_correlation_pct / 100.0;
  double threshold = last_lost_ ? c + (1.0 - c) * p : (1.0 - c) * p;
  last_lost_ = uniform01(loss_rng_) < threshold;
  return last_lost_;
}

Impairment::Fate Impairment::on_send(int64_t now_us, std::size_t bytes) {
  if (now_us < last_now_us_) {
    ++stats_.clock_regressions;
    now_us = last_now_us_;
  }
  last_now_us_ = now_us;
  ++stats_.sent;

  Fate fate{0, {0, 0}};
  int copies = 1;
  if (profile_.duplicate_pct > 0.0 && uniform01(duplicate_rng_) < profile_.duplicate_pct / 100.0) {
    copies = 2;
    ++stats_.duplicated;
  }
  if (lose()) {
    --copies;
    ++stats_.lost;
  }
  bool reorder = profile_.reorder_pct > 0.0 && uniform01(reorder_rng_) < profile_.reorder_pct / 100.0;

  int64_t latest_this_datagram = INT64_MIN;
  for (int copy = 0; copy < copies; ++copy) {
    double departure_us = static_cast<double>(now_us);
    if (profile_.rate_kbps > 0.0) {
      while (!queue_finish_us_.empty() && queue_finish_us_.front() <= now_us) {
        queue_finish_us_.pop_front();
      }
      if (queue_finish_us_.size() >= profile_.queue_limit_packets) {
        ++stats_.queue_drops;
        continue;
      }
      // Serialisation: bytes * 8 bit / (rate_kbps * 1000 bit/s), in microseconds.
      double transmit_us = static_cast<double>(bytes) * 8000.0 / profile_.rate_kbps;
      double start_us = link_used_ ? std::max(departure_us, link_free_us_) : departure_us;
      link_used_ = true;
      link_free_us_ = start_us + transmit_us;
      departure_us = link_free_us_;
      queue_finish_us_.push_back(static_cast<int64_t>(std::ceil(link_free_us_)));
    }
    // netem: a reordered packet goes out at once; its duplicate (if any) takes the normal path.
    bool skip_delay = reorder && copy == 0;
    int64_t delay_us = skip_delay ? 0 : sample_delay_us();
    int64_t deliver_us = static_cast<int64_t>(std::ceil(departure_us)) + delay_us;
    if (skip_delay) ++stats_.reordered;
    if (deliver_us < latest_delivery_us_) ++stats_.out_of_order;
    latest_this_datagram = std::max(latest_this_datagram, deliver_us);
    fate.deliver_us[static_cast<std::size_t>(fate.copies)] = deliver_us;
    ++fate.copies;
    ++stats_.delivered;
  }
  latest_delivery_us_ = std::max(latest_delivery_us_, latest_this_datagram);
  return fate;
}

Impairment::Stats Impairment::stats() const { return stats_; }

}  // namespace fogbot::netsim
