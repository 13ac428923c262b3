#include <gtest/gtest.h>

#include <limits>

#include "protocol/receiver.hpp"
#include "protocol/replay_window.hpp"
#include "tests/protocol/test_support.hpp"

namespace fogbot::protocol {
namespace {

TEST(ReplayWindow, InOrderAccepted) {
  ReplayWindow w;
  for (std::uint64_t s = 1; s <= 200; ++s) EXPECT_EQ(w.accept(s), Reject::none) << s;
  EXPECT_EQ(w.highest(), 200u);
}

TEST(ReplayWindow, DuplicateRejected) {
  ReplayWindow w;
  EXPECT_EQ(w.accept(10), Reject::none);
  EXPECT_EQ(w.accept(10), Reject::replay);
  EXPECT_EQ(w.accept(11), Reject::none);
  EXPECT_EQ(w.accept(10), Reject::replay);
}

TEST(ReplayWindow, ReorderedInsideWindowAcceptedOnce) {
  ReplayWindow w;
  ASSERT_EQ(ReplayWindow::kWidth, 1024u);
  EXPECT_EQ(w.accept(2000), Reject::none);
  // 2000 - 1023 = 977 is the oldest sequence number still inside the 1024-wide window.
  EXPECT_EQ(w.accept(977), Reject::none);
  EXPECT_EQ(w.accept(977), Reject::replay);
  EXPECT_EQ(w.accept(1999), Reject::none);
  EXPECT_EQ(w.accept(1999), Reject::replay);
  EXPECT_EQ(w.accept(976), Reject::too_old);  // 2000 - 976 = 1024: just outside
}

TEST(ReplayWindow, CheckDoesNotModify) {
  ReplayWindow w;
  EXPECT_EQ(w.accept(5), Reject::none);
  EXPECT_EQ(w.check(6), Reject::none);
  EXPECT_EQ(w.check(6), Reject::none);
  EXPECT_EQ(w.highest(), 5u);
}

TEST(ReplayWindow, BigJumpClearsHistory) {
  ReplayWindow w;
  for (std::uint64_t s = 1; s <= 64; ++s) w.accept(s);
  EXPECT_EQ(w.accept(5000), Reject::none);
  // 5000 - 3977 = 1023: inside, never seen, so accepted; 3976 is 1024 behind: too old.
  EXPECT_EQ(w.accept(3977), Reject::none);
  EXPECT_EQ(w.accept(3976), Reject::too_old);
  EXPECT_EQ(w.accept(64), Reject::too_old);
}

TEST(ReplayWindow, ShiftByExactlyWidthAndByLessKeepsWhatWasSeen) {
  ReplayWindow w;
  w.accept(10);
  EXPECT_EQ(w.accept(1034), Reject::none);  // shift 1024: the old bitmap falls out entirely
  EXPECT_EQ(w.accept(11), Reject::none);    // 1034 - 11 = 1023: inside and unseen
  EXPECT_EQ(w.accept(10), Reject::too_old);
  // A shift across a 64-bit word of the bitmap keeps the bits that were set: 11 and 1034 move up by
  // 100 and stay replays.
  EXPECT_EQ(w.accept(1134), Reject::none);
  EXPECT_EQ(w.accept(1034), Reject::replay);
  EXPECT_EQ(w.accept(111), Reject::none);   // 1134 - 111 = 1023, unseen
  EXPECT_EQ(w.accept(11), Reject::too_old); // 1123 behind
}

TEST(ReplayWindow, NearTheTopOfTheSequenceSpace) {
  ReplayWindow w;
  const std::uint64_t top = std::numeric_limits<std::uint64_t>::max();
  EXPECT_EQ(w.accept(top - 1), Reject::none);
  EXPECT_EQ(w.accept(top), Reject::none);
  EXPECT_EQ(w.accept(top - 1), Reject::replay);
  EXPECT_EQ(w.accept(top - 1023), Reject::none);
  EXPECT_EQ(w.accept(top - 1024), Reject::too_old);
  // The sequence never wraps: 0 after the top is 2^64 - 1 behind, far outside the window.
  EXPECT_EQ(w.accept(0), Reject::too_old);
}

TEST(ReplayWindow, RandomReorderingAcceptsEachPacketExactlyOnce) {
  // Shuffle 1..20000 within blocks of 512 (reordering depth < 1024) and send each twice.
  ReplayWindow w;
  std::vector<std::uint64_t> order;
  for (std::uint64_t base = 1; base <= 20000; base += 512) {
    for (std::uint64_t k = 0; k < 512; ++k) order.push_back(base + (k * 13) % 512);
  }
  std::size_t accepted = 0, replays = 0;
  for (auto s : order) {
    accepted += w.accept(s) == Reject::none;
    replays += w.accept(s) == Reject::replay;
  }
  EXPECT_EQ(accepted, order.size());
  EXPECT_EQ(replays, order.size());
}

TEST(Receiver, ReplayedDatagramRejectedAfterTagCheck) {
  const Key key = test::fixed_key();
  const Keyring ring = test::ring_with(9, key);
  Receiver rx(ring);
  const auto a = test::encode_vec(Header{MessageType::hello, 9, 5, 0}, Ping{1}, key);
  const auto b = test::encode_vec(Header{MessageType::hello, 9, 4, 0}, Ping{2}, key);
  EXPECT_TRUE(rx.accept(a).ok());
  EXPECT_TRUE(rx.accept(b).ok());  // reordered, inside the window
  EXPECT_EQ(rx.accept(a).reject, Reject::replay);
  EXPECT_EQ(rx.accept(b).reject, Reject::replay);
  EXPECT_EQ(rx.accepted(), 2u);
  EXPECT_EQ(rx.rejected(Reject::replay), 2u);
}

TEST(Receiver, ForgedPacketDoesNotAdvanceWindow) {
  // A forged datagram with a huge sequence number must not push genuine traffic out of the window.
  const Key key = test::fixed_key();
  Key wrong = key;
  wrong.bytes[5] ^= 0x55;
  const Keyring ring = test::ring_with(9, key);
  Receiver rx(ring);
  EXPECT_TRUE(rx.accept(test::encode_vec(Header{MessageType::hello, 9, 10, 0}, Ping{1}, key)).ok());
  EXPECT_EQ(rx.accept(test::encode_vec(Header{MessageType::hello, 9, 1'000'000, 0}, Ping{1}, wrong)).reject,
            Reject::bad_tag);
  EXPECT_TRUE(rx.accept(test::encode_vec(Header{MessageType::hello, 9, 11, 0}, Ping{1}, key)).ok());
  EXPECT_EQ(rx.rejected_total(), 1u);
}

TEST(Sequencer, StrictlyIncreasingFromBase) {
  Sequencer s(3, 1000);
  EXPECT_EQ(s.next(1).seq, 1000u);
  EXPECT_EQ(s.next(2).seq, 1001u);
  EXPECT_EQ(s.next(3).sender_id, 3u);
}

}  // namespace
}  // namespace fogbot::protocol
