#pragma once
// The chance that a liveness window expires while its sender is still sending: the model the adaptive
// window is chosen from. After packet n (sent at s), the window runs to s + W; it expires falsely when
// none of packets n+1, n+2, ... arrives by then. Packet n+j is sent at s + j T and arrives after a
// Gaussian delay of mean mu and standard deviation sigma (the delay's spread plus the sender's cadence
// jitter), unless it is lost. Losses follow Gilbert's two-state chain (as netem's): a packet after an
// arrived one is lost with the burst-start probability, one after a lost one with the continuation
// probability. That probability is known only from the bursts seen, so it is taken as a Beta
// posterior: within a burst, the continuation after r - 1 continuations has the predictive
// probability (a + r - 1) / (a + b + r - 1) (Polya's urn). Few bursts thus give a heavier tail of
// long bursts than their mean alone; many bursts give the plain chain. Pure functions; see
// docs/edge_core.md.

namespace fogbot::edge {

/// What the estimator believes about one source's packets.
struct ArrivalModel {
  double period_us = 0.0;       ///< T, the sender's period
  double delay_mean_us = 0.0;   ///< mu, mean of arrival minus send time
  double spread_us = 0.0;       ///< sigma, standard deviation of a packet's arrival around send + mu
  double burst_start = 0.0;     ///< P(a packet is lost | the packet before it arrived)
  double burst_continue = 0.0;  ///< mean P(a packet is lost | the packet before it was lost)
  /// a + b of the continuation's Beta posterior (a = burst_continue * weight); 0 takes
  /// burst_continue as exact.
  double burst_continue_weight = 0.0;
};

/// The continuation probability after `run` lost packets in a row (run >= 1), from the posterior.
double continuation_probability(const ArrivalModel& model, int run);

/// The model follows at most this many packets after the latest one; later ones count as not
/// arrived (which can only lengthen the window), so the work per call is bounded.
inline constexpr int kMaxModelPackets = 256;
/// Runs of losses are followed one by one up to this length; longer runs continue with the
/// probability of this length.
inline constexpr int kMaxModelRun = 16;

/// P(none of the packets after the latest one arrives within window_us of the latest one's send
/// time), given that the latest one arrived. Packets sent after the deadline cannot arrive before it.
/// 1 for a period that is not positive. Falls (weakly) as window_us grows.
double silence_probability(const ArrivalModel& model, double window_us);

/// The shortest window in [low_us, high_us] whose silence_probability is at most `probability`, to
/// within resolution_us (bisection, rounded up); high_us when even that is not enough.
double shortest_window_us(const ArrivalModel& model, double probability, double low_us, double high_us,
                          double resolution_us);

}  // namespace fogbot::edge
