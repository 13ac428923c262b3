#pragma once
// A UDP impairment model after Linux netem (sch_netem.c), as pure logic: it decides, for each datagram
// handed to on_send(), how many copies arrive and when. It never reads a clock and opens no socket,
// so it runs without root, inside tests, benchmarks and the UdpProxy alike.
//
// Order of decisions for one datagram (netem_enqueue order): duplication, loss, reordering, delay
// with jitter, rate limit with a bounded queue. Design notes and the differences from netem are in
// docs/netsim.md; the link's parameters (Profile) are profile.hpp.

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <random>

#include "sim/network/profile.hpp"

namespace fogbot::netsim {

/// The impairment of one direction of a link, driven by a seeded std::mt19937_64, deterministic for
/// a given (profile, seed, sequence of on_send calls). Not thread-safe: one owner.
class Impairment {
 public:
  /// Validates the profile (throws std::invalid_argument).
  Impairment(const Profile& profile, uint64_t seed);

  /// What happens to one datagram: copies is 0 (lost or dropped at the queue), 1, or 2 (duplicated);
  /// deliver_us[i] for i < copies is the monotonic time at which copy i arrives (>= now_us). Entries
  /// at and after copies are 0.
  struct Fate {
    int copies;
    std::array<int64_t, 2> deliver_us;
  };

  /// Decides the fate of a datagram of `bytes` bytes handed to the link at now_us. now_us should not
  /// go backwards; if it does, the last time seen is used and stats().clock_regressions counts it.
  Fate on_send(int64_t now_us, std::size_t bytes);

  /// Counters since construction. Invariant: sent + duplicated == delivered + lost + queue_drops.
  struct Stats {
    uint64_t sent;         ///< datagrams handed to on_send
    uint64_t delivered;    ///< copies scheduled for delivery
    uint64_t lost;         ///< copies removed by the loss model (one per loss event)
    uint64_t duplicated;   ///< duplication events
    uint64_t reordered;    ///< datagrams sent without delay by the reorder rule (netem's meaning)
    uint64_t queue_drops;  ///< copies dropped because the rate-limited queue was full
    uint64_t out_of_order = 0;       ///< copies scheduled before a copy of an earlier datagram
    uint64_t clock_regressions = 0;  ///< on_send calls whose now_us went backwards
  };
  Stats stats() const;

  const Profile& profile() const { return profile_; }

 private:
  bool lose();
  int64_t sample_delay_us();
  double uniform01(std::mt19937_64& rng);
  double standard_normal();
  double standard_pareto();

  Profile profile_;
  std::mt19937_64 delay_rng_;
  std::mt19937_64 loss_rng_;
  std::mt19937_64 duplicate_rng_;
  std::mt19937_64 reorder_rng_;
  bool last_lost_ = false;      // correlated random loss: a two-state Markov chain
  bool ge_bad_state_ = false;   // Gilbert-Elliott state
  int64_t last_now_us_ = INT64_MIN;
  bool link_used_ = false;
  double link_free_us_ = 0;                 // when the rate-limited link finishes its last datagram
  std::deque<int64_t> queue_finish_us_;     // finish times of datagrams not yet serialised (bounded)
  int64_t latest_delivery_us_ = INT64_MIN;  // for out_of_order
  Stats stats_{};
};

}  // namespace fogbot::netsim
