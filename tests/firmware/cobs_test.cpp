// COBS against the examples of Cheshire and Baker's encoding (as commonly tabulated), round trips of
// every length around the 254-byte run, and the decoder's refusals.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "fogbot_link/cobs.h"

namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes encode(const Bytes& in) {
  Bytes out(fogbot_link_cobs_max_encoded(in.size()));
  const std::size_t n = fogbot_link_cobs_encode(in.data(), in.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

long decode(const Bytes& in, Bytes& out) {
  out.assign(in.size() + 1, 0xAA);
  const long n = fogbot_link_cobs_decode(in.data(), in.size(), out.data(), out.size());
  out.resize(n < 0 ? 0 : static_cast<std::size_t>(n));
  return n;
}

TEST(Cobs, KnownEncodings) {
  EXPECT_EQ(encode({}), (Bytes{0x01}));
  EXPECT_EQ(encode({0x00}), (Bytes{0x01, 0x01}));
  EXPECT_EQ(encode({0x00, 0x00}), (Bytes{0x01, 0x01, 0x01}));
  EXPECT_EQ(encode({0x00, 0x11, 0x00}), (Bytes{0x01, 0x02, 0x11, 0x01}));
  EXPECT_EQ(encode({0x11, 0x22, 0x00, 0x33}), (Bytes{0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(encode({0x11, 0x22, 0x33, 0x44}), (Bytes{0x05, 0x11, 0x22, 0x33, 0x44}));
  EXPECT_EQ(encode({0x11, 0x00, 0x00, 0x00}), (Bytes{0x02, 0x11, 0x01, 0x01, 0x01}));
}

TEST(Cobs, FullRunsOf254) {
  // 254 non-zero bytes: one full run, code 0xFF, and nothing after it (255 bytes in all).
  Bytes run(254);
  for (std::size_t i = 0; i < run.size(); ++i) run[i] = static_cast<std::uint8_t>(i + 1);
  Bytes expected{0xFF};
  expected.insert(expected.end(), run.begin(), run.end());
  EXPECT_EQ(encode(run), expected);
  // A zero before them: 01 FF 01..FE.
  Bytes zero_first{0x00};
  zero_first.insert(zero_first.end(), run.begin(), run.end());
  Bytes expected2{0x01, 0xFF};
  expected2.insert(expected2.end(), run.begin(), run.end());
  EXPECT_EQ(encode(zero_first), expected2);
  // 255 non-zero bytes: FF 01..FE 02 FF.
  Bytes longer = run;
  longer.push_back(0xFF);
  Bytes expected3 = expected;
  expected3.push_back(0x02);
  expected3.push_back(0xFF);
  EXPECT_EQ(encode(longer), expected3);
}

TEST(Cobs, RoundTripsEveryLengthAndNeverEmitsZero) {
  for (std::size_t n = 0; n <= 600; ++n) {
    for (int pattern = 0; pattern < 3; ++pattern) {
      Bytes in(n);
      for (std::size_t i = 0; i < n; ++i) {
        // all non-zero; every 7th byte zero; all zero
        in[i] = pattern == 0 ? static_cast<std::uint8_t>(1 + i % 255) : pattern == 1 ? static_cast<std::uint8_t>(i % 7 ? i : 0) : 0;
      }
      const Bytes e = encode(in);
      ASSERT_FALSE(e.empty()) << n;
      ASSERT_LE(e.size(), n + 1 + n / 254) << n;
      for (std::uint8_t b : e) ASSERT_NE(b, 0) << n;
      Bytes out;
      ASSERT_EQ(decode(e, out), static_cast<long>(n)) << n << " " << pattern;
      EXPECT_EQ(out, in) << n << " " << pattern;
    }
  }
}

TEST(Cobs, EncoderRefusesASmallBuffer) {
  const Bytes in{1, 2, 3};
  std::uint8_t out[3];
  EXPECT_EQ(fogbot_link_cobs_encode(in.data(), in.size(), out, sizeof out), 0u);  // needs 3 + 1 + 0
}

TEST(Cobs, DecoderRefusesMalformedBlocks) {
  Bytes out;
  EXPECT_EQ(decode({}, out), -1);                       // nothing at all
  EXPECT_EQ(decode({0x00}, out), -1);                   // a zero code byte
  EXPECT_EQ(decode({0x03, 0x11}, out), -1);             // the code runs past the end
  EXPECT_EQ(decode({0x03, 0x11, 0x00}, out), -1);       // a zero inside a run
  EXPECT_EQ(decode({0x02, 0x11, 0x05, 0x22}, out), -1); // the second code runs past the end
  // Output capacity: 05 11 22 33 44 decodes to 4 bytes and must not fit in 3.
  const Bytes four{0x05, 0x11, 0x22, 0x33, 0x44};
  std::uint8_t small[3];
  EXPECT_EQ(fogbot_link_cobs_decode(four.data(), four.size(), small, sizeof small), -1);
}

}  // namespace
