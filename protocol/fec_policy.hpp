#pragma once
// How many Reed-Solomon parity fragments a camera frame gets: the fewest that keep the chance of an
// unrecoverable frame, under the measured fragment loss and loss bursts, below a target, within a
// cap. Pure.
#include <cstddef>
#include <cstdint>

namespace fogbot::protocol {

struct FecPolicyConfig {
  /// The chance of losing a frame to fragment loss aimed at. Usable frames are also lost to
  /// reordering (a newer frame completing first), so this is well below the 5 % of frames that may
  /// be lost: 1 % gave 96 % usable under lte-bad, 0.5 % gives 97.5 % (docs/camera.md).
  double unrecoverable_target = 0.005;
  /// The most parity fragments of a frame (<= kMaxParityFragments), and the most parity bytes as a
  /// share of the frame's. lte-bad's bursts need about 1.3 parity fragments per data fragment
  /// (docs/camera.md); a link that loses more than that is not helped by more redundancy.
  std::uint8_t max_parity = 16;
  double max_overhead = 1.6;
  /// The least parity of a frame on a link that loses anything: a frame is usable once its first
  /// `count` fragments arrive, so parity also shortens the wait for the slowest fragment under
  /// jitter, where a frame overtaken by a newer one is dropped; the loss measurement does not see
  /// that (satellite-ish: 93 % usable without parity, 98 % with 2; docs/camera.md).
  std::uint8_t min_parity = 2;
  /// Before any loss has been reported (the start, or after the receiver's counts started over):
  /// generous, since it lasts only until the first report, a second or two.
  std::uint8_t initial_parity = 4;
  void validate() const;  // throws std::invalid_argument
};

/// The chance that more than `parity` of `data + parity` fragments sent back to back are lost, when
/// a fraction `loss` of fragments is lost in runs of `mean_burst` on average: Gilbert's two-state
/// channel (Gilbert 1960; every fragment lost in the bad state, none in the good), fitted to the
/// two measured moments: P(bad -> good) = 1 / mean_burst, P(good -> bad) = loss / (1 - loss) / mean_burst,
/// the first fragment in the stationary state. A mean_burst at or below 1 / (1 - loss) (or
/// negative: not measured) is independent loss, the binomial tail. Above kMaxParityFragments parity,
/// the chance of losing more than kMaxParityFragments.
double unrecoverable_probability(std::size_t data, std::size_t parity, double loss, double mean_burst = -1.0);

/// The parity for a frame of `data` fragments under the measured `loss` (negative: none measured
/// yet) and `mean_burst` (negative: not measured).
std::uint8_t parity_for(std::size_t data, double loss, double mean_burst, const FecPolicyConfig& config);

}  // namespace fogbot::protocol
