#include "protocol/fec_policy.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "protocol/frame_fec.hpp"
#include "protocol/messages.hpp"

namespace fogbot::protocol {

void FecPolicyConfig::validate() const {
  if (!(unrecoverable_target > 0.0 && unrecoverable_target < 1.0)) {
    throw std::invalid_argument("fec unrecoverable_target must be in (0, 1)");
  }
  if (max_parity > kMaxParityFragments) throw std::invalid_argument("fec max_parity must be <= 32");
  if (!(max_overhead >= 0.0 && max_overhead <= 4.0)) throw std::invalid_argument("fec max_overhead must be in [0, 4]");
  if (initial_parity > max_parity) throw std::invalid_argument("fec initial_parity must be <= max_parity");
  if (min_parity > max_parity) throw std::invalid_argument("fec min_parity must be <= max_parity");
}

double unrecoverable_probability(std::size_t data, std::size_t parity, double loss, double mean_burst) {
  const std::size_t n = data + parity;
  if (n == 0 || n > kMaxFecShards || loss <= 0.0) return 0.0;
  if (loss >= 1.0) return data > 0 ? 1.0 : 0.0;
  // Independent loss is the chain whose bad state lasts 1 / (1 - loss) fragments on average.
  const double burst = std::max(mean_burst, 1.0 / (1.0 - loss));
  const double to_good = 1.0 / burst;
  const double to_bad = loss / (1.0 - loss) * to_good;
  // good[l], bad[l]: the chance of l lost so far and the last fragment's state. Counts above
  // `parity` are pooled in the last entry: only whether it is exceeded matters.
  std::array<double, kMaxParityFragments + 2> good{}, bad{}, next_good{}, next_bad{};
  const std::size_t top = std::min<std::size_t>(parity + 1, kMaxParityFragments + 1);
  good[0] = 1.0 - loss;
  bad[std::min<std::size_t>(1, top)] = loss;
  for (std::size_t i = 1; i < n; ++i) {
    next_good.fill(0.0);
    next_bad.fill(0.0);
    for (std::size_t l = 0; l <= top; ++l) {
      const std::size_t more = std::min(l + 1, top);
      next_good[l] += good[l] * (1.0 - to_bad) + bad[l] * to_good;
      next_bad[more] += good[l] * to_bad + bad[l] * (1.0 - to_good);
    }
    good = next_good;
    bad = next_bad;
  }
  return std::clamp(good[top] + bad[top], 0.0, 1.0);
}

std::uint8_t parity_for(std::size_t data, double loss, double mean_burst, const FecPolicyConfig& config) {
  if (data == 0) return 0;
  const auto by_overhead = static_cast<std::size_t>(std::ceil(config.max_overhead * static_cast<double>(data)));
  const std::size_t room = data < kMaxFecShards ? kMaxFecShards - data : 0;
  const std::size_t cap = std::min<std::size_t>({config.max_parity, by_overhead, room});
  if (loss < 0.0) return static_cast<std::uint8_t>(std::min<std::size_t>(config.initial_parity, cap));
  std::size_t m = loss > 0.0 ? std::min<std::size_t>(config.min_parity, cap) : 0;
  while (m < cap && unrecoverable_probability(data, m, loss, mean_burst) > config.unrecoverable_target) ++m;
  return static_cast<std::uint8_t>(m);
}

}  // namespace fogbot::protocol
