#include "protocol/fec_policy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "protocol/messages.hpp"

namespace fogbot::protocol {

void FecPolicyConfig::validate() const {
  if (!(unrecoverable_target > 0.0 && unrecoverable_target < 1.0)) {
    throw std::invalid_argument("fec unrecoverable_target must be in (0, 1)");
  }
  if (max_parity > kMaxParityFragments) throw std::invalid_argument("fec max_parity must be <= 32");
  if (!(max_overhead >= 0.0 && max_overhead <= 4.0)) throw std::invalid_argument("fec max_overhead must be in [0, 4]");
  if (initial_parity > max_parity) throw std::invalid_argument("fec initial_parity must be <= max_parity");
}

double unrecoverable_probability(std::size_t data, std::size_t parity, double loss) {
  const std::size_t n = data + parity;
  if (loss <= 0.0) return 0.0;
  if (loss >= 1.0) return data > 0 ? 1.0 : 0.0;
  // P(X <= parity) for X ~ Binomial(n, loss), summing the terms C(n, i) p^i q^(n-i) upwards.
  const double q = 1.0 - loss;
  double term = std::pow(q, static_cast<double>(n));  // i = 0
  double kept = term;
  for (std::size_t i = 1; i <= parity && i <= n; ++i) {
    term *= static_cast<double>(n - i + 1) / static_cast<double>(i) * loss / q;
    kept += term;
  }
  return std::clamp(1.0 - kept, 0.0, 1.0);
}

std::uint8_t parity_for(std::size_t data, double loss, const FecPolicyConfig& config) {
  if (data == 0) return 0;
  const auto by_overhead = static_cast<std::size_t>(std::ceil(config.max_overhead * static_cast<double>(data)));
  const std::size_t cap = std::min<std::size_t>(config.max_parity, by_overhead);
  if (loss < 0.0) return static_cast<std::uint8_t>(std::min<std::size_t>(config.initial_parity, cap));
  std::size_t m = 0;
  while (m < cap && unrecoverable_probability(data, m, loss) > config.unrecoverable_target) ++m;
  return static_cast<std::uint8_t>(m);
}

}  // namespace fogbot::protocol
