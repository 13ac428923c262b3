#pragma once
// Gain scheduling against the loop delay. A sampled servo with period T, gain lambda and a delay of d
// periods behaves, per feature, like e[k+1] = e[k] - K e[k-d] with K = lambda T (docs/ibvs.md).
// Its characteristic polynomial z^(d+1) - z^d + K has
//   - a stability limit K < 2 sin(pi / (2 (2d + 1))): 2 (d=0), 1 (d=1), 0.618 (d=2), 0.445 (d=3),
//     docs/references.md, "Sampled loop with delay";
//   - a fastest non-oscillating gain (a double real root) K = d^d / (d+1)^(d+1): 1, 0.25, 0.148, 0.105.
// The schedule takes the latter (so the loop does not overshoot), capped by the nominal gain; at 4 Hz and
// 250 ms (d = 1) it gives lambda = 0.25 / 0.25 s = 1 per second, the bound's figure.

namespace fogbot::server::ibvs {

/// Stability limit of K = lambda T for a delay of d periods (d >= 0, real d interpolates the formula).
double stability_limit_gain(double delay_periods);

/// Largest K = lambda T without oscillation for a delay of d periods: d^d / (d+1)^(d+1) (1 at d = 0).
double critical_damping_gain(double delay_periods);

/// The scheduled gain in 1/s: min(nominal, critical_damping_gain(delay / period) / period).
/// Requires period_s > 0, nominal > 0; a negative delay counts as zero.
double scheduled_lambda(double nominal_lambda_per_s, double period_s, double delay_s);

}  // namespace fogbot::server::ibvs
