#include "sim/serial/byte_stream_faults.hpp"

#include <cmath>
#include <stdexcept>

namespace fogbot::sim {

const char* to_string(ByteFault fault) {
  switch (fault) {
    case ByteFault::none: return "none";
    case ByteFault::drop_byte: return "drop_byte";
    case ByteFault::flip_bit: return "flip_bit";
    case ByteFault::truncate: return "truncate";
    case ByteFault::concatenate: return "concatenate";
    case ByteFault::noise_burst: return "noise_burst";
  }
  return "none";
}

void ByteFaultConfig::validate() const {
  if (!(rate >= 0.0 && rate <= 1.0)) throw std::invalid_argument("fault rate must be within [0, 1]");
  if (max_noise_bytes < 1 || max_noise_bytes > 1024) throw std::invalid_argument("max_noise_bytes must be within [1, 1024]");
}

ByteStreamFaults::ByteStreamFaults(const ByteFaultConfig& config) : config_(config), random_(config.seed) {
  config_.validate();
}

std::size_t ByteStreamFaults::below(std::size_t n) {
  return static_cast<std::size_t>(std::uniform_int_distribution<std::uint64_t>(0, n - 1)(random_));
}

std::vector<std::uint8_t> ByteStreamFaults::apply(std::span<const std::uint8_t> write) {
  std::vector<std::uint8_t> out(write.begin(), write.end());
  ++counters_.writes;
  if (drop_leading_delimiter_ && !out.empty() && out.front() == 0) out.erase(out.begin());
  drop_leading_delimiter_ = false;
  last_ = ByteFault::none;
  if (out.empty() || !(std::uniform_real_distribution<double>(0.0, 1.0)(random_) < config_.rate)) return out;
  last_ = static_cast<ByteFault>(1 + below(5));
  ++counters_.hit;
  switch (last_) {
    case ByteFault::drop_byte:
      ++counters_.drop_byte;
      out.erase(out.begin() + static_cast<std::ptrdiff_t>(below(out.size())));
      break;
    case ByteFault::flip_bit:
      ++counters_.flip_bit;
      out[below(out.size())] ^= static_cast<std::uint8_t>(1u << below(8));
      break;
    case ByteFault::truncate:
      ++counters_.truncate;
      out.resize(below(out.size()));  // at least the last byte, the trailing delimiter, is lost
      break;
    case ByteFault::concatenate:
      ++counters_.concatenate;
      if (out.back() == 0) out.pop_back();
      drop_leading_delimiter_ = true;
      break;
    case ByteFault::noise_burst: {
      ++counters_.noise_burst;
      const std::size_t n = 1 + below(config_.max_noise_bytes);
      counters_.noise_bytes += n;
      std::vector<std::uint8_t> noise(n);
      for (auto& b : noise) b = static_cast<std::uint8_t>(below(256));
      out.insert(out.begin() + static_cast<std::ptrdiff_t>(below(out.size() + 1)), noise.begin(), noise.end());
      break;
    }
    case ByteFault::none: break;
  }
  return out;
}

}  // namespace fogbot::sim
