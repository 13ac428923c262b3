#pragma once
// One direction of an impaired link as netem describes it (delay, jitter and its distribution, random
// or Gilbert-Elliott loss, duplication, reordering, rate with a bounded queue): the Profile value, its
// validation, the named presets, and its text form ("lte-bad", "delay=40,loss=1.5", "lte,loss=5")
// as fogbot-netem and fogbot-scenario take it. Pure: the model that applies a profile is impairment.hpp.

#include <cstddef>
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

/// The named profiles the system is tested under (docs/netsim.md): "none" (no impairment), "lan",
/// "wifi", "lte", "lte-bad", "satellite-ish". Throws std::invalid_argument for other names.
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

}  // namespace fogbot::netsim
