#include "server/ibvs/gain_schedule.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace fogbot::server::ibvs {

double stability_limit_gain(double delay_periods) {
  const double d = std::max(0.0, delay_periods);
  return 2.0 * std::sin(std::numbers::pi / (2.0 * (2.0 * d + 1.0)));
}

double critical_damping_gain(double delay_periods) {
  const double d = std::max(0.0, delay_periods);
  if (d == 0.0) return 1.0;
  // d^d / (d+1)^(d+1) computed in logs so that large d stays finite.
  return std::exp(d * std::log(d) - (d + 1.0) * std::log(d + 1.0));
}

double scheduled_lambda(double nominal_lambda_per_s, double period_s, double delay_s) {
  assert(period_s > 0 && nominal_lambda_per_s > 0);
  const double d = std::max(0.0, delay_s) / period_s;
  return std::min(nominal_lambda_per_s, critical_damping_gain(d) / period_s);
}

}  // namespace fogbot::server::ibvs
