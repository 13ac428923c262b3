// CRC-32C against its published check value and the iSCSI test patterns, and its continuation.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>

#include "fogbot_link/crc32c.h"

namespace {

TEST(Crc32c, CheckValueOfTheCatalogue) {
  // CRC-32/ISCSI: check = 0xE3069283 for the ASCII bytes "123456789".
  const char* text = "123456789";
  EXPECT_EQ(fogbot_link_crc32c(reinterpret_cast<const std::uint8_t*>(text), std::strlen(text)), 0xE3069283u);
}

TEST(Crc32c, IscsiTestPatterns) {
  // RFC 3720, appendix B.4: 32 bytes of zeros, of 0xFF, and of 0x00..0x1F.
  std::array<std::uint8_t, 32> zeros{}, ones{}, rising{};
  ones.fill(0xFF);
  for (std::size_t i = 0; i < rising.size(); ++i) rising[i] = static_cast<std::uint8_t>(i);
  EXPECT_EQ(fogbot_link_crc32c(zeros.data(), zeros.size()), 0x8A9136AAu);
  EXPECT_EQ(fogbot_link_crc32c(ones.data(), ones.size()), 0x62A8AB43u);
  EXPECT_EQ(fogbot_link_crc32c(rising.data(), rising.size()), 0x46DD794Eu);
}

TEST(Crc32c, EmptyInputIsZeroAndContinuationMatchesOnePass) {
  EXPECT_EQ(fogbot_link_crc32c(nullptr, 0), 0u);  // init 0xFFFFFFFF, final xor 0xFFFFFFFF, no bytes
  const std::uint8_t bytes[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const std::uint32_t whole = fogbot_link_crc32c(bytes, sizeof bytes);
  EXPECT_EQ(fogbot_link_crc32c_update(fogbot_link_crc32c(bytes, 4), bytes + 4, 6), whole);
}

TEST(Crc32c, EveryBurstOfUpTo32BitsChangesTheCrc) {
  // A degree-32 CRC detects every burst error no longer than 32 bits: flip 1 to 32 consecutive bits
  // starting at every bit of a 16-byte block, and the CRC must differ each time.
  std::array<std::uint8_t, 16> block{};
  for (std::size_t i = 0; i < block.size(); ++i) block[i] = static_cast<std::uint8_t>(37 * i + 11);
  const std::uint32_t good = fogbot_link_crc32c(block.data(), block.size());
  int bursts = 0;
  for (std::size_t start = 0; start < block.size() * 8; ++start) {
    for (std::size_t length = 1; length <= 32 && start + length <= block.size() * 8; ++length) {
      auto bad = block;
      for (std::size_t b = start; b < start + length; ++b) bad[b / 8] ^= static_cast<std::uint8_t>(1u << (b % 8));
      EXPECT_NE(fogbot_link_crc32c(bad.data(), bad.size()), good) << start << " " << length;
      ++bursts;
    }
  }
  EXPECT_EQ(bursts, 3600);  // 128 starts; lengths 1..32 where they fit: 97 * 32 + (31 + 30 + ... + 1)
}

}  // namespace
