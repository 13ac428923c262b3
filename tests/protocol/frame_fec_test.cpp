#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "protocol/fec_fragmenter.hpp"
#include "protocol/frame_assembly.hpp"
#include "protocol/frame_fec.hpp"

namespace fogbot::protocol {
namespace {

std::vector<std::uint8_t> pattern(std::size_t n, std::uint8_t seed) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(seed + i * 13 + (i >> 8));
  return v;
}

FrameInfo info(std::uint32_t id) { return FrameInfo{id, 5000 + id, 640, 480}; }

/// Every fragment the fragmenter sends, with its data copied (the views die with the next frame).
struct Sent {
  std::vector<FrameFragment> fragments;
  std::vector<std::vector<std::uint8_t>> bytes;
};

Sent fragments_of(FecFragmenter& fragmenter, std::uint32_t id, const std::vector<std::uint8_t>& jpeg,
                  std::uint8_t parity, std::size_t max_data) {
  Sent sent;
  fragmenter.send(info(id), jpeg, parity, [&](const FrameFragment& f) {
    sent.fragments.push_back(f);
    sent.bytes.emplace_back(f.data.begin(), f.data.end());
  }, max_data);
  for (std::size_t i = 0; i < sent.fragments.size(); ++i) sent.fragments[i].data = sent.bytes[i];
  return sent;
}

TEST(FecCodec, AnyKOfKPlusMShardsGiveTheDataBack) {
  // 4 data shards of 100 bytes (the last of 50, zero-padded) and 3 parity shards: every choice of 3
  // shards to lose (35 of them) leaves 4, which must rebuild the data exactly.
  const std::size_t k = 4, m = 3, shard = 100;
  const auto frame = pattern(350, 1);
  FecEncoder encoder;
  std::vector<std::uint8_t> parity;
  ASSERT_TRUE(encoder.encode(frame, shard, m, parity));
  ASSERT_EQ(parity.size(), m * shard);
  FecDecoder decoder;
  std::size_t cases = 0;
  for (std::size_t a = 0; a < k + m; ++a) {
    for (std::size_t b = a + 1; b < k + m; ++b) {
      for (std::size_t c = b + 1; c < k + m; ++c) {
        std::vector<std::uint8_t> data(k * shard, 0), par = parity;
        std::copy(frame.begin(), frame.end(), data.begin());
        std::vector<std::uint8_t*> shards;
        for (std::size_t i = 0; i < k; ++i) shards.push_back(data.data() + i * shard);
        for (std::size_t j = 0; j < m; ++j) shards.push_back(par.data() + j * shard);
        bool present[7] = {true, true, true, true, true, true, true};
        for (std::size_t lost : {a, b, c}) {
          present[lost] = false;
          std::fill(shards[lost], shards[lost] + shard, std::uint8_t{0xEE});  // garbage where it was lost
        }
        ASSERT_TRUE(decoder.recover(k, m, shard, shards, std::span<const bool>(present, 7)));
        EXPECT_TRUE(std::equal(frame.begin(), frame.end(), data.begin())) << a << b << c;
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 35u);  // C(7, 3)
}

TEST(FecCodec, RefusesBadArguments) {
  FecEncoder encoder;
  std::vector<std::uint8_t> parity;
  const auto frame = pattern(300, 2);
  EXPECT_FALSE(encoder.encode({}, 100, 2, parity));
  EXPECT_FALSE(encoder.encode(frame, 0, 2, parity));
  EXPECT_FALSE(encoder.encode(frame, 100, 0, parity));
  // 300 one-byte shards and 1 parity: 301 shards, over the 256 of GF(2^8).
  EXPECT_FALSE(encoder.encode(frame, 1, 1, parity));
  EXPECT_TRUE(parity.empty());

  FecDecoder decoder;
  std::vector<std::uint8_t> buffer(4 * 10, 0);
  std::vector<std::uint8_t*> shards = {buffer.data(), buffer.data() + 10, buffer.data() + 20, buffer.data() + 30};
  const bool two_of_four[4] = {true, false, false, true};
  // k = 3, m = 1 needs three shards; two arrived.
  EXPECT_FALSE(decoder.recover(3, 1, 10, shards, std::span<const bool>(two_of_four, 4)));
  const bool all[4] = {true, true, true, true};
  EXPECT_FALSE(decoder.recover(3, 2, 10, shards, std::span<const bool>(all, 4)));  // 4 shards for k + m = 5
  EXPECT_FALSE(decoder.recover(0, 4, 10, shards, std::span<const bool>(all, 4)));
  EXPECT_TRUE(decoder.recover(3, 1, 10, shards, std::span<const bool>(all, 4)));  // nothing to do
}

TEST(FecAssembly, FrameRecoveredFromAnyCountOfItsFragments) {
  // 2500 bytes in 1000-byte fragments: 3 data (1000, 1000, 500) and 2 parity. Losing any two of the
  // five (10 ways) still completes the frame, flagged recovered unless both lost were parity.
  FecFragmenter fragmenter;
  const auto jpeg = pattern(2500, 3);
  const Sent sent = fragments_of(fragmenter, 1, jpeg, 2, 1000);
  ASSERT_EQ(sent.fragments.size(), 5u);
  EXPECT_EQ(sent.fragments[3].index, 3u);
  EXPECT_EQ(sent.fragments[3].data.size(), 1000u);
  EXPECT_EQ(sent.fragments[0].parity, 2u);
  for (std::size_t a = 0; a < 5; ++a) {
    for (std::size_t b = a + 1; b < 5; ++b) {
      FrameAssembler assembler(AssemblerConfig{});
      FrameAssembler::Result last = FrameAssembler::Result::incomplete;
      for (std::size_t i = 0; i < 5; ++i) {
        if (i == a || i == b || last == FrameAssembler::Result::complete) continue;
        last = assembler.add(sent.fragments[i], 0);
      }
      ASSERT_EQ(last, FrameAssembler::Result::complete) << a << b;
      const auto frame = assembler.frame();
      EXPECT_TRUE(std::equal(jpeg.begin(), jpeg.end(), frame.bytes.begin(), frame.bytes.end())) << a << b;
      EXPECT_EQ(frame.recovered, a < 3) << a << b;
      EXPECT_EQ(assembler.stats().recovered, a < 3 ? 1u : 0u);
    }
  }
}

TEST(FecAssembly, TooManyLostIsDroppedAndLateParityIsOutdated) {
  FecFragmenter fragmenter;
  const auto f1 = pattern(3000, 1), f2 = pattern(3000, 2);
  const Sent one = fragments_of(fragmenter, 1, f1, 1, 1000);  // 3 data + 1 parity
  const Sent two = fragments_of(fragmenter, 2, f2, 1, 1000);
  FrameAssembler assembler(AssemblerConfig{});
  // Frame 1 loses two data fragments: 2 of 4 arrive, it cannot complete.
  EXPECT_EQ(assembler.add(one.fragments[0], 0), FrameAssembler::Result::incomplete);
  EXPECT_EQ(assembler.add(one.fragments[3], 0), FrameAssembler::Result::incomplete);
  // Frame 2 completes from 2 data and its parity; frame 1 is evicted, and frame 2's last data
  // fragment, arriving after, is outdated.
  EXPECT_EQ(assembler.add(two.fragments[0], 0), FrameAssembler::Result::incomplete);
  EXPECT_EQ(assembler.add(two.fragments[3], 0), FrameAssembler::Result::incomplete);
  EXPECT_EQ(assembler.add(two.fragments[2], 0), FrameAssembler::Result::complete);
  EXPECT_EQ(assembler.stats().evicted_incomplete, 1u);
  EXPECT_EQ(assembler.add(two.fragments[1], 0), FrameAssembler::Result::outdated);
  EXPECT_TRUE(std::equal(f2.begin(), f2.end(), assembler.frame().bytes.begin(), assembler.frame().bytes.end()));
  EXPECT_EQ(assembler.stats().parity_fragments, 2u);
}

TEST(FecAssembly, MalformedParityFragmentsAreCountedAndDropped) {
  FecFragmenter fragmenter;
  const auto jpeg = pattern(2500, 4);
  const Sent sent = fragments_of(fragmenter, 7, jpeg, 2, 1000);
  FrameAssembler assembler(AssemblerConfig{});
  ASSERT_EQ(assembler.add(sent.fragments[0], 0), FrameAssembler::Result::incomplete);
  std::uint64_t refused = 0;
  const auto refuse = [&](FrameFragment f) {
    EXPECT_EQ(assembler.add(f, 0), FrameAssembler::Result::inconsistent);
    ++refused;
  };
  FrameFragment short_shard = sent.fragments[3];
  short_shard.data = short_shard.data.first(999);  // a shard of another size than fragment 0's
  refuse(short_shard);
  FrameFragment shifted = sent.fragments[3];
  shifted.offset = 1000;  // parity has offset 0
  refuse(shifted);
  FrameFragment other_parity = sent.fragments[4];
  other_parity.parity = 3;  // disagrees with the frame's first fragment
  refuse(other_parity);
  FrameFragment too_many = sent.fragments[4];
  too_many.parity = kMaxParityFragments + 1;
  refuse(too_many);
  FrameFragment past_end = sent.fragments[4];
  past_end.index = 5;  // 3 data + 2 parity: indices 0..4
  refuse(past_end);
  FrameFragment misplaced = sent.fragments[1];
  misplaced.offset = 900;  // with parity, data fragment i sits at i shards
  refuse(misplaced);
  FrameFragment huge_code = sent.fragments[4];
  huge_code.count = 250;  // 250 + 2 > 256 shards... and its shard no longer fits the frame
  huge_code.parity = 10;
  refuse(huge_code);
  EXPECT_EQ(assembler.stats().inconsistent, refused);
  // The good fragments still complete the frame: 0 (already in), 3 and 4.
  EXPECT_EQ(assembler.add(sent.fragments[3], 0), FrameAssembler::Result::incomplete);
  ASSERT_EQ(assembler.add(sent.fragments[4], 0), FrameAssembler::Result::complete);
  EXPECT_TRUE(std::equal(jpeg.begin(), jpeg.end(), assembler.frame().bytes.begin(), assembler.frame().bytes.end()));
}

TEST(FecAssembly, CorruptParityGivesAWrongFrameOnlyWhereAuthenticationWouldHaveFailed) {
  // The code corrects erasures, not errors: a datagram's bytes are authenticated before they reach
  // the assembler, so a parity shard is either right or absent. This states that limit: a parity
  // byte flipped past the tag changes the recovered frame, and the assembler cannot tell.
  FecFragmenter fragmenter;
  const auto jpeg = pattern(2000, 5);
  Sent sent = fragments_of(fragmenter, 1, jpeg, 1, 1000);
  sent.bytes[2][0] ^= 0xFF;
  sent.fragments[2].data = sent.bytes[2];
  FrameAssembler assembler(AssemblerConfig{});
  EXPECT_EQ(assembler.add(sent.fragments[0], 0), FrameAssembler::Result::incomplete);
  ASSERT_EQ(assembler.add(sent.fragments[2], 0), FrameAssembler::Result::complete);
  EXPECT_FALSE(std::equal(jpeg.begin(), jpeg.end(), assembler.frame().bytes.begin(), assembler.frame().bytes.end()));
}

TEST(FecAssembly, RandomLossAndOrderAlwaysGiveTheFrameOrNothing) {
  // 200 frames of random sizes, random parity, fragments shuffled and each lost with p = 0.2 (seeded):
  // a frame completes exactly when at least `count` of its fragments arrived, and then byte-exact.
  std::mt19937 rng(17);
  FecFragmenter fragmenter;
  std::uint64_t completed = 0, recovered = 0;
  for (std::uint32_t id = 1; id <= 200; ++id) {
    const auto jpeg = pattern(std::uniform_int_distribution<std::size_t>(1, 12000)(rng), static_cast<std::uint8_t>(id));
    const auto parity = static_cast<std::uint8_t>(std::uniform_int_distribution<int>(0, 6)(rng));
    Sent sent = fragments_of(fragmenter, id, jpeg, parity, 1112);
    std::shuffle(sent.fragments.begin(), sent.fragments.end(), rng);
    const std::size_t count = sent.fragments.front().count;
    FrameAssembler assembler(AssemblerConfig{});
    std::size_t arrived = 0;
    bool complete = false;
    for (const auto& f : sent.fragments) {
      if (std::bernoulli_distribution(0.2)(rng)) continue;
      ++arrived;
      if (assembler.add(f, 0) == FrameAssembler::Result::complete) {
        complete = true;
        break;
      }
    }
    EXPECT_EQ(complete, arrived >= count) << "frame " << id;
    if (complete) {
      ++completed;
      recovered += assembler.stats().recovered;
      EXPECT_TRUE(std::equal(jpeg.begin(), jpeg.end(), assembler.frame().bytes.begin(), assembler.frame().bytes.end()));
    }
  }
  EXPECT_GT(recovered, 0u);  // the draw exercised recovery, not only whole frames
  EXPECT_GT(completed, recovered);
}

TEST(FecFragmenter, ParityFitsTheCodeAndCostsOneShardEach) {
  FecFragmenter fragmenter;
  std::size_t calls = 0;
  // 5000 bytes in 1112-byte fragments: 5 data; 3 parity of 1112 bytes = 3336 bytes of parity.
  const auto jpeg = pattern(5000, 6);
  const FragmentsSent sent = fragmenter.send(info(1), jpeg, 3, [&](const FrameFragment&) { ++calls; });
  EXPECT_EQ(sent.data, 5u);
  EXPECT_EQ(sent.parity, 3u);
  EXPECT_EQ(sent.parity_bytes, 3u * 1112u);
  EXPECT_EQ(calls, 8u);
  // 250 data fragments leave room for 6 parity in 256 shards, whatever was asked.
  const std::vector<std::uint8_t> big(250 * 100, 1);
  const FragmentsSent capped = fragmenter.send(info(2), big, 20, [](const FrameFragment&) {}, 100);
  EXPECT_EQ(capped.data, 250u);
  EXPECT_EQ(capped.parity, 6u);
  // A frame too large to send sends nothing, parity included.
  const std::vector<std::uint8_t> too_large(257 * 100, 1);
  calls = 0;
  const FragmentsSent none = fragmenter.send(info(3), too_large, 2, [&](const FrameFragment&) { ++calls; }, 100);
  EXPECT_EQ(none.data + none.parity + calls, 0u);
}

}  // namespace
}  // namespace fogbot::protocol
