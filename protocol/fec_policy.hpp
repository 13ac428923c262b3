#pragma once
// How many Reed-Solomon parity fragments a camera frame gets: the fewest that keep the chance of an
// unrecoverable frame under the measured fragment loss below a target, within a cap. Pure.
#include <cstddef>
#include <cstdint>

namespace fogbot::protocol {

struct FecPolicyConfig {
  /// The chance of losing a frame aimed at. A frame of k data and m parity fragments is lost when
  /// more than m of its k + m fragments are, each taken as lost independently with the measured
  /// probability. Loss in bursts (lte-bad's Gilbert-Elliott chain) loses more frames than that
  /// binomial tail says, so the target is set below the loss wanted (docs/camera.md).
  double unrecoverable_target = 0.002;
  /// The most parity fragments of a frame (<= kMaxParityFragments), and the most parity bytes as a
  /// share of the frame's: the link's own capacity bounds how much redundancy helps.
  std::uint8_t max_parity = 12;
  double max_overhead = 1.0;
  /// Before any loss has been reported (the start, or after the receiver's counts started over).
  std::uint8_t initial_parity = 2;
  void validate() const;  // throws std::invalid_argument
};

/// The chance that more than `parity` of `data + parity` fragments are lost, each independently
/// with probability `loss` (the binomial tail).
double unrecoverable_probability(std::size_t data, std::size_t parity, double loss);

/// The parity for a frame of `data` fragments under the measured `loss` (negative: none measured yet).
std::uint8_t parity_for(std::size_t data, double loss, const FecPolicyConfig& config);

}  // namespace fogbot::protocol
