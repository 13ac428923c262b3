#pragma once
// Faults on a serial byte stream, for tests and for fogbot-serial-emulator --faults: each write (one
// frame, as the link sends them) is hit with probability `rate` by one of five faults drawn
// uniformly: a dropped byte, a flipped bit, a truncated frame (its tail lost), two frames
// concatenated (the delimiters between this write and the next removed), or a burst of random noise
// bytes inserted. Seeded, so a run is repeatable. Pure: no I/O, no clock.
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

namespace fogbot::sim {

enum class ByteFault : std::uint8_t { none, drop_byte, flip_bit, truncate, concatenate, noise_burst };

/// "none", "drop_byte", "flip_bit", "truncate", "concatenate", "noise_burst".
const char* to_string(ByteFault fault);

struct ByteFaultConfig {
  double rate = 0;                  ///< probability that a write is hit, [0, 1]
  std::size_t max_noise_bytes = 32; ///< a noise burst is 1 to this many bytes, [1, 1024]
  std::uint64_t seed = 1;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

class ByteStreamFaults {
 public:
  struct Counters {
    std::uint64_t writes = 0, hit = 0, drop_byte = 0, flip_bit = 0, truncate = 0, concatenate = 0, noise_burst = 0,
                  noise_bytes = 0;
  };

  /// Validates the configuration.
  explicit ByteStreamFaults(const ByteFaultConfig& config);

  /// The bytes of one write as they arrive, and in last() the fault that hit it.
  std::vector<std::uint8_t> apply(std::span<const std::uint8_t> write);
  [[nodiscard]] ByteFault last() const { return last_; }
  [[nodiscard]] const Counters& counters() const { return counters_; }

 private:
  std::size_t below(std::size_t n);  // uniform in [0, n)

  ByteFaultConfig config_;
  std::mt19937_64 random_;
  ByteFault last_ = ByteFault::none;
  bool drop_leading_delimiter_ = false;  // the previous write was concatenated with this one
  Counters counters_;
};

}  // namespace fogbot::sim
