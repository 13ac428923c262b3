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
  EXPECT_EQ(w.accept(100), Reject::none);
  // 100 - 63 = 37 is the oldest sequence number still inside the 64-wide window.
  EXPECT_EQ(w.accept(37), Reject::none);
  EXPECT_EQ(w.accept(37), Reject::replay);
  EXPECT_EQ(w.accept(99), Reject::none);
  EXPECT_EQ(w.accept(99), Reject::replay);
  EXPECT_EQ(w.accept(36), Reject::too_old);  // 100 - 36 = 64: just outside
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
  EXPECT_EQ(w.accept(1000), Reject::none);
  // 1000 - 937 = 63: inside, never seen, so accepted; 936 is 64 behind: too old.
  EXPECT_EQ(w.accept(937), Reject::none);
  EXPECT_EQ(w.accept(936), Reject::too_old);
  EXPECT_EQ(w.accept(64), Reject::too_old);
}

TEST(ReplayWindow, ShiftByExactlyWidth) {
  ReplayWindow w;
  w.accept(10);
  EXPECT_EQ(w.accept(74), Reject::none);  // shift 64: the old bitmap falls out entirely
  EXPECT_EQ(w.accept(11), Reject::none);  // 74 - 11 = 63: inside and unseen
  EXPECT_EQ(w.accept(10), Reject::too_old);
}

TEST(ReplayWindow, NearTheTopOfTheSequenceSpace) {
  ReplayWindow w;
  const std::uint64_t top = std::numeric_limits<std::uint64_t>::max();
  EXPECT_EQ(w.accept(top - 1), Reject::none);
  EXPECT_EQ(w.accept(top), Reject::none);
  EXPECT_EQ(w.accept(top - 1), Reject::replay);
  EXPECT_EQ(w.accept(top - 63), Reject::none);
  EXPECT_EQ(w.accept(top - 64), Reject::too_old);
  // The sequence never wraps: 0 after the top is 2^64 - 1 behind, far outside the window.
  EXPECT_EQ(w.accept(0), Reject::too_old);
}

TEST(ReplayWindow, RandomReorderingAcceptsEachPacketExactlyOnce) {
  // Shuffle 1..2000 within blocks of 32 (reordering depth < 64) and send each twice.
  ReplayWindow w;
  std::vector<std::uint64_t> order;
  for (std::uint64_t base = 1; base <= 2000; base += 32) {
    for (std::uint64_t k = 0; k < 32; ++k) order.push_back(base + (k * 13) % 32);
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
