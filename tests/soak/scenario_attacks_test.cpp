// Garbage datagrams: bounded sizes, repeatable from the seed, a quarter shaped like real ones.
#include "scenario/attacks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace fogbot::scenario {
namespace {

std::vector<netsim::Captured> captures(std::vector<std::vector<uint8_t>> datagrams) {
  std::vector<netsim::Captured> real;
  for (auto& bytes : datagrams) real.push_back({netsim::Direction::forward, 0, std::move(bytes)});
  return real;
}

bool starts_with(const std::vector<uint8_t>& bytes, const std::vector<uint8_t>& prefix) {
  return bytes.size() >= prefix.size() && std::equal(prefix.begin(), prefix.end(), bytes.begin());
}

TEST(GarbageDatagram, TheSameSeedGivesTheSameBytes) {
  const auto real = captures({std::vector<uint8_t>(40, 0xAB)});
  std::mt19937_64 a(5), b(5), c(6);
  int differ = 0;
  for (int i = 0; i < 50; ++i) {
    const auto from_a = garbage_datagram(a, real);
    EXPECT_EQ(from_a, garbage_datagram(b, real));
    differ += from_a != garbage_datagram(c, real) ? 1 : 0;
  }
  EXPECT_GT(differ, 40);  // another seed, other datagrams (two empty ones would be equal)
}

TEST(GarbageDatagram, AQuarterStartWithTwentyFourBytesOfARealDatagram) {
  // A 40-byte and a 10-byte capture: a shaped datagram starts with the first 24 bytes of the first,
  // or is the whole second one followed by random bytes.
  const std::vector<uint8_t> long_one(40, 0xAB), short_one(10, 0xCD);
  const auto real = captures({long_one, short_one});
  const std::vector<uint8_t> long_prefix(24, 0xAB);
  std::mt19937_64 rng(11);
  int shaped = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const auto bytes = garbage_datagram(rng, real);
    EXPECT_LE(bytes.size(), 1400u);
    if (starts_with(bytes, long_prefix)) {
      ++shaped;
    } else if (starts_with(bytes, short_one)) {
      ++shaped;
    }
  }
  // Expected n / 4 = 500 (binomial, sd about 19); random bytes match 10 bytes of 0xCD with odds
  // 256^-10, never.
  EXPECT_GT(shaped, 400);
  EXPECT_LT(shaped, 600);
}

TEST(GarbageDatagram, WithoutCapturesAllIsRandomAndSizesSpanTheRange) {
  std::mt19937_64 rng(3);
  std::size_t smallest = 1400, largest = 0;
  for (int i = 0; i < 500; ++i) {
    const auto bytes = garbage_datagram(rng, {});
    smallest = std::min(smallest, bytes.size());
    largest = std::max(largest, bytes.size());
  }
  // Uniform on 0..1400: of 500 draws the smallest is below 50 and the largest over 1350 (each
  // fails with odds (1350/1401)^500, about 1e-8).
  EXPECT_LT(smallest, 50u);
  EXPECT_GT(largest, 1350u);
  EXPECT_LE(largest, 1400u);
}

}  // namespace
}  // namespace fogbot::scenario
