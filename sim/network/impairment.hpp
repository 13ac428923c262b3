#pragma once
// A UDP impairment model after Linux netem (sch_netem.c), as pure logic: it decides, for each datagram
// handed to on_send(), how many copies arrive and when. It never reads a clock and opens no socket,
// so it runs without root, inside tests, benchmarks and the UdpProxy alike.
//
// Order of decisions for one datagram (netem_enqueue order): duplication, loss, reordering, delay
// with jitter, rate limit with a bounded queue. Design notes and the differences from netem are in
// docs/netsim.md.

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace fogbot::netsim {

/// Shape of the delay distribution around delay_ms; jitter_ms is its spread (see Profile).
enum class Distribution {
  uniform,       ///< uniform on [delay - jitter, delay + jitter] (netem's default without a table)
  normal,        ///< normal with standard deviation jitter
  pareto,        ///< shifted Pareto (shape 5), mean delay, standard deviation jitter, long right tail
  paretonormal,  ///< netem's weighted sum 1/4 normal + 3/4 pareto, rescaled to the same mean and spread
};

/// Name used in specs and reports: "uniform", "normal", "pareto", "paretonormal".
std::string_view to_string(Distribution distribution);

/// One direction of a link. All percentages are 0..100. Delays are one-way.
struct Profile {
  double delay_ms = 0;      ///< mean one-way delay
  double jitter_ms = 0;     ///< spread of the delay (standard deviation; half-width for uniform)
  Distribution distribution = Distribution::normal;
  double loss_pct = 0;              ///< independent (or correlated) random loss
  double loss_correlation_pct = 0;  ///< 0 = independent; keeps the mean loss rate, lengthens bursts
  bool gilbert_elliott = false;     ///< use the 4-state-parameter Gilbert-Elliott model instead
  double ge_p_pct = 0;    ///< p: good -> bad transition probability per packet
  double ge_r_pct = 100;  ///< r: bad -> good transition probability per packet
  double ge_h_pct = 100;  ///< 1-h: loss probability in the bad state (netem's third gemodel value)
  double ge_k_pct = 0;    ///< 1-k: loss probability in the good state (netem's fourth gemodel value)
  double duplicate_pct = 0;  ///< probability that a datagram is delivered twice
  double reorder_pct = 0;    ///< probability that a datagram skips the delay (needs delay_ms > 0)
  double rate_kbps = 0;      ///< link rate in kbit/s (1000 bit/s); 0 = unlimited
  std::size_t queue_limit_packets = 1000;  ///< datagrams waiting for the rate-limited link
};

/// Throws std::invalid_argument with a clear message when a field is out of range or inconsistent
/// (negative or non-finite values, percentages over 100, reordering without delay, random loss and
/// Gilbert-Elliott both set, a zero queue limit).
void validate(const Profile& profile);

/// The named profiles of /work/shared/ANCHORS.md "Networks to test under": "none" (no impairment),
/// "lan", "wifi", "lte", "lte-bad", "satellite-ish". Throws std::invalid_argument for other names.
Profile preset(std::string_view name);

/// Names accepted by preset(), in a stable order.
std::vector<std::string_view> preset_names();

/// Parses "lte-bad", or "delay=40,jitter=20,loss=1.5,...", or a preset followed by overrides
/// ("lte,loss=5"). Keys: delay (ms), jitter (ms), distribution (uniform|normal|pareto|paretonormal),
/// loss (%), loss_correlation (%), ge_p, ge_r, ge_h, ge_k (%, any of them turns Gilbert-Elliott on and
/// clears loss), duplicate (%), reorder (%), rate (kbit/s), queue (packets). A value may carry its
/// unit ("40ms", "1.5%", "800kbps"). The result is validated; errors throw std::invalid_argument.
Profile parse_profile(std::string_view spec);

/// Canonical spec of a profile; parse_profile(describe(p)) gives p back.
std::string describe(const Profile& profile);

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
