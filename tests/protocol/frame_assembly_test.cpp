#include <gtest/gtest.h>

#include <numeric>

#include "protocol/frame_assembly.hpp"

namespace fogbot::protocol {
namespace {

std::vector<std::uint8_t> pattern(std::size_t n, std::uint8_t seed) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(seed + i * 7);
  return v;
}

FrameInfo info(std::uint32_t id) { return FrameInfo{id, 1000 + id, 640, 480}; }

TEST(FrameFragments, CountAndOffsets) {
  // 1200 - 26 header - 32 tag - 30 fragment fields = 1112 data bytes a fragment.
  // 2500 bytes: 1112 + 1112 + 276, three fragments.
  EXPECT_EQ(kMaxFragmentDataBytes, 1112u);
  EXPECT_EQ(fragment_count(2500), 3u);
  EXPECT_EQ(fragment_count(1112), 1u);
  EXPECT_EQ(fragment_count(0), 0u);
  const auto jpeg = pattern(2500, 1);
  const auto last = make_fragment(info(1), jpeg, 2);
  EXPECT_EQ(last.offset, 2224u);
  EXPECT_EQ(last.data.size(), 276u);
  EXPECT_EQ(last.count, 3u);
}

TEST(FrameFragments, EveryFragmentInOrderAndNothingOfAFrameTooLarge) {
  const auto jpeg = pattern(2500, 3);
  std::vector<FrameFragment> sent;
  EXPECT_EQ(for_each_fragment(info(4), jpeg, [&](const FrameFragment& f) { sent.push_back(f); }), 3u);
  ASSERT_EQ(sent.size(), 3u);
  for (std::uint16_t i = 0; i < 3; ++i) EXPECT_EQ(sent[i], make_fragment(info(4), jpeg, i));
  // 256 fragments of 1112 bytes is the largest frame; one byte more would need 257.
  sent.clear();
  const std::vector<std::uint8_t> largest(256 * kMaxFragmentDataBytes, 1);
  EXPECT_EQ(for_each_fragment(info(5), largest, [&](const FrameFragment& f) { sent.push_back(f); }), 256u);
  const std::vector<std::uint8_t> too_large(largest.size() + 1, 1);
  EXPECT_EQ(for_each_fragment(info(6), too_large, [&](const FrameFragment& f) { sent.push_back(f); }), 0u);
  EXPECT_EQ(sent.size(), 256u);  // none of the refused frame
  EXPECT_EQ(for_each_fragment(info(7), {}, [&](const FrameFragment& f) { sent.push_back(f); }), 0u);
}

TEST(FrameAssembler, ReassemblesOutOfOrder) {
  FrameAssembler a(AssemblerConfig{});
  const auto jpeg = pattern(3000, 3);
  EXPECT_EQ(a.add(make_fragment(info(1), jpeg, 2), 0), FrameAssembler::Result::incomplete);
  EXPECT_EQ(a.add(make_fragment(info(1), jpeg, 0), 0), FrameAssembler::Result::incomplete);
  EXPECT_EQ(a.add(make_fragment(info(1), jpeg, 0), 0), FrameAssembler::Result::duplicate);
  ASSERT_EQ(a.add(make_fragment(info(1), jpeg, 1), 0), FrameAssembler::Result::complete);
  const auto frame = a.frame();
  EXPECT_EQ(frame.info.frame_id, 1u);
  EXPECT_EQ(frame.info.capture_time_us, 1001);
  EXPECT_TRUE(std::equal(jpeg.begin(), jpeg.end(), frame.bytes.begin(), frame.bytes.end()));
}

TEST(FrameAssembler, NewestFrameWinsAndOlderAreDropped) {
  FrameAssembler a(AssemblerConfig{});
  const auto f1 = pattern(2000, 1), f2 = pattern(2000, 2);
  a.add(make_fragment(info(1), f1, 0), 0);  // frame 1 half done
  a.add(make_fragment(info(2), f2, 0), 0);
  ASSERT_EQ(a.add(make_fragment(info(2), f2, 1), 0), FrameAssembler::Result::complete);
  // Frame 1 was evicted when 2 completed, and its late fragment is outdated.
  EXPECT_EQ(a.stats().evicted_incomplete, 1u);
  EXPECT_EQ(a.add(make_fragment(info(1), f1, 1), 0), FrameAssembler::Result::outdated);
}

TEST(FrameAssembler, BoundedSlotsEvictOldest) {
  AssemblerConfig c;
  c.slots = 2;
  FrameAssembler a(c);
  const auto f = pattern(2000, 1);
  a.add(make_fragment(info(1), f, 0), 0);
  a.add(make_fragment(info(2), f, 0), 0);
  a.add(make_fragment(info(3), f, 0), 0);  // no free slot: frame 1 goes
  EXPECT_EQ(a.stats().evicted_incomplete, 1u);
  EXPECT_EQ(a.add(make_fragment(info(2), f, 1), 0), FrameAssembler::Result::complete);
}

TEST(FrameAssembler, DefaultSlotsHoldSixInterleavedFrames) {
  // Jitter wider than the frame period interleaves the fragments of consecutive frames: the first
  // halves of frames 1..6 arrive, then the second halves in order. Each frame completes in turn.
  FrameAssembler a(AssemblerConfig{});
  const auto f = pattern(2000, 1);
  for (std::uint32_t id = 1; id <= 6; ++id) {
    ASSERT_EQ(a.add(make_fragment(info(id), f, 0), 0), FrameAssembler::Result::incomplete);
  }
  for (std::uint32_t id = 1; id <= 6; ++id) {
    EXPECT_EQ(a.add(make_fragment(info(id), f, 1), 0), FrameAssembler::Result::complete) << "frame " << id;
  }
  EXPECT_EQ(a.stats().completed, 6u);
  EXPECT_EQ(a.stats().evicted_incomplete, 0u);
}

TEST(FrameAssembler, IncompleteFramesAgeOut) {
  AssemblerConfig c;
  c.max_age_us = 100'000;
  FrameAssembler a(c);
  const auto f = pattern(2000, 1);
  a.add(make_fragment(info(1), f, 0), 0);
  // 200 ms later frame 1 is dropped; its second fragment starts a fresh, incomplete frame 1.
  EXPECT_EQ(a.add(make_fragment(info(1), f, 1), 200'000), FrameAssembler::Result::incomplete);
  EXPECT_EQ(a.stats().evicted_incomplete, 1u);
}

TEST(FrameAssembler, RejectsOversizedAndInconsistent) {
  AssemblerConfig c;
  c.max_frame_bytes = 4000;
  FrameAssembler a(c);
  const auto big = pattern(5000, 1);
  EXPECT_EQ(a.add(make_fragment(info(1), big, 0), 0), FrameAssembler::Result::too_large);
  const auto f = pattern(2000, 1);
  auto first = make_fragment(info(2), f, 0);
  a.add(first, 0);
  auto liar = make_fragment(info(2), f, 1);
  liar.total_bytes = 2500;  // disagrees with the frame's first fragment
  EXPECT_EQ(a.add(liar, 0), FrameAssembler::Result::inconsistent);
  auto bad_index = first;
  bad_index.index = 5;
  EXPECT_EQ(a.add(bad_index, 0), FrameAssembler::Result::inconsistent);
}

TEST(FrameAssembler, OverlappingFragmentsDoNotCompleteAFrame) {
  FrameAssembler a(AssemblerConfig{});
  const auto f = pattern(2000, 1);
  auto f0 = make_fragment(info(1), f, 0);
  auto f1 = make_fragment(info(1), f, 0);  // same bytes, claiming to be index 1
  f1.index = 1;
  a.add(f0, 0);
  EXPECT_EQ(a.add(f1, 0), FrameAssembler::Result::inconsistent);
  EXPECT_EQ(a.stats().completed, 0u);
}

TEST(FrameAssembler, SenderRestartIsNotOutdatedForever) {
  FrameAssembler a(AssemblerConfig{});
  const auto f = pattern(100, 1);
  ASSERT_EQ(a.add(make_fragment(info(50000), f, 0), 0), FrameAssembler::Result::complete);
  // A restarted sender counts from 0 again: 50000 frames back is a new stream, not reordering.
  EXPECT_EQ(a.add(make_fragment(info(0), f, 0), 0), FrameAssembler::Result::complete);
}

TEST(FrameAssembler, BadConfigRejected) {
  AssemblerConfig c;
  c.slots = 0;
  EXPECT_THROW(FrameAssembler{c}, std::invalid_argument);
  c = AssemblerConfig{};
  c.max_frame_bytes = 0;
  EXPECT_THROW(FrameAssembler{c}, std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::protocol
