// Which relay node the edge obeys: admission by id and address, the move after a silence or a
// refusal, the epochs, and the record that proves nothing of an old node acted after a move.
#include "edge_agent/core/attach_policy.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace fogbot::edge {
namespace {

constexpr uint64_t kStartEpoch = 1'700'000'000'000'000;  // a start wall time in microseconds

AttachConfig three_nodes() {
  AttachConfig c;
  c.node_ids = {11, 12, 13};
  c.silence_us = 1'000'000;
  c.refusal_wait_us = 500'000;
  c.first_epoch = kStartEpoch;
  return c;
}

TEST(AttachPolicy, StartsAttachedToTheFirstNodeWithTheFirstEpoch) {
  AttachPolicy p(three_nodes(), 1'000);
  EXPECT_EQ(p.attached(), 0u);
  EXPECT_EQ(p.attached_id(), 11u);
  EXPECT_EQ(p.epoch(), kStartEpoch);
  ASSERT_EQ(p.attachments().size(), 1u);
  EXPECT_EQ(p.attachments()[0].node_id, 11u);
  EXPECT_EQ(p.attachments()[0].epoch, kStartEpoch);
  EXPECT_EQ(p.attachments()[0].started_us, 1'000);
  EXPECT_FALSE(p.attachments()[0].accepted_us.has_value());
}

TEST(AttachPolicy, ObeysOnlyTheAttachedNodeFromItsAddress) {
  AttachPolicy p(three_nodes(), 0);
  EXPECT_EQ(p.admit(11, 0, 10), Admission::obey);
  // Node 12's datagram from node 12's address: another node, dropped.
  EXPECT_EQ(p.admit(12, 1, 20), Admission::other_node);
  // Node 11's id from node 12's address, or from no node's address: dropped.
  EXPECT_EQ(p.admit(11, 1, 30), Admission::wrong_address);
  EXPECT_EQ(p.admit(11, std::nullopt, 40), Admission::wrong_address);
  // Not a node of the list at all.
  EXPECT_EQ(p.admit(99, 0, 50), Admission::unknown_node);
  EXPECT_EQ(p.counts(0).admitted, 1u);
  EXPECT_EQ(p.counts(0).wrong_address, 2u);
  EXPECT_EQ(p.counts(1).other_node, 1u);
  EXPECT_EQ(p.counts(1).admitted, 0u);
  EXPECT_EQ(p.counts(2).other_node, 0u);
}

TEST(AttachPolicy, DroppedDatagramsDoNotKeepTheAttachedNodeAlive) {
  AttachPolicy p(three_nodes(), 0);
  p.admit(11, 0, 0);
  // Node 11 is silent; node 12 and a spoofer of 11 keep sending. Neither counts as node 11 heard:
  // the move comes 1 s after 11's last datagram all the same.
  for (int64_t t = 100'000; t <= 1'000'000; t += 100'000) {
    p.admit(12, 1, t);
    p.admit(11, std::nullopt, t);
    EXPECT_FALSE(p.tick(t));
  }
  const auto move = p.tick(1'000'001);
  ASSERT_TRUE(move);
  EXPECT_EQ(move->index, 1u);
}

TEST(AttachPolicy, AfterASilenceItMovesOnWithTheEpochOneHigher) {
  AttachPolicy p(three_nodes(), 0);
  p.admit(11, 0, 200'000);
  EXPECT_FALSE(p.tick(1'200'000));  // exactly the time-out: not yet
  const auto move = p.tick(1'200'001);
  ASSERT_TRUE(move);
  EXPECT_EQ(move->index, 1u);
  EXPECT_EQ(move->node_id, 12u);
  EXPECT_EQ(move->epoch, kStartEpoch + 1);
  EXPECT_EQ(p.attached_id(), 12u);
  EXPECT_EQ(p.epoch(), kStartEpoch + 1);
  ASSERT_EQ(p.attachments().size(), 2u);
  EXPECT_EQ(p.attachments()[1].node_id, 12u);
  EXPECT_EQ(p.attachments()[1].epoch, kStartEpoch + 1);
  EXPECT_EQ(p.attachments()[1].started_us, 1'200'001);
  EXPECT_EQ(p.moves(), 1u);
}

TEST(AttachPolicy, NoDatagramOfTheOldNodeIsObeyedAfterTheMove) {
  AttachPolicy p(three_nodes(), 0);
  ASSERT_EQ(p.admit(11, 0, 100'000), Admission::obey);
  p.on_command_obeyed(true, 100'000);
  ASSERT_TRUE(p.tick(1'100'001));
  // Node 11 comes back (it was cut off, not dead) and sends from its own address: dropped, every one.
  for (int64_t t = 1'200'000; t < 3'000'000; t += 20'000) EXPECT_EQ(p.admit(11, 0, t), Admission::other_node);
  EXPECT_EQ(p.admit(12, 1, 1'300'000), Admission::obey);
  p.on_command_obeyed(true, 1'300'000);
  // The record a test reads: node 11's last command acted at 0.1 s, before the move at 1.1 s.
  ASSERT_TRUE(p.counts(0).last_command_us.has_value());
  EXPECT_EQ(*p.counts(0).last_command_us, 100'000);
  EXPECT_LT(*p.counts(0).last_command_us, p.attachments()[1].started_us);
  EXPECT_EQ(p.counts(0).other_node, 90u);  // (3 s - 1.2 s) / 20 ms
  EXPECT_EQ(p.attachments()[1].first_drive_us, 1'300'000);
}

TEST(AttachPolicy, RecordsTheAcceptanceAndTheFirstDriveOfEachAttachment) {
  AttachPolicy p(three_nodes(), 0);
  p.admit(11, 0, 5'000);
  p.on_hello_result(true, 5'000);
  p.on_hello_result(true, 505'000);  // a later ack of the same attachment changes nothing
  p.on_command_obeyed(false, 30'000);  // a stop acts: not a drive, control is not "back" by it
  EXPECT_FALSE(p.attachments()[0].first_drive_us.has_value());
  p.on_command_obeyed(true, 40'000);
  p.on_command_obeyed(true, 60'000);
  EXPECT_EQ(p.attachments()[0].accepted_us, 5'000);
  EXPECT_EQ(p.attachments()[0].first_drive_us, 40'000);
  EXPECT_EQ(p.counts(0).commands, 3u);
  EXPECT_EQ(p.counts(0).last_command_us, 60'000);
}

TEST(AttachPolicy, ARefusalMovesOnAfterTheWait) {
  AttachPolicy p(three_nodes(), 0);
  p.admit(11, 0, 10'000);
  p.on_hello_result(false, 10'000);  // full or not allowed
  p.admit(11, 0, 300'000);           // it keeps answering
  EXPECT_FALSE(p.tick(509'999));
  const auto move = p.tick(510'000);
  ASSERT_TRUE(move);
  EXPECT_EQ(move->node_id, 12u);
  EXPECT_EQ(p.last_cause(), RelayMoveCause::refusal);
  EXPECT_FALSE(p.attachments()[0].accepted_us.has_value());
}

TEST(AttachPolicy, GoesRoundTheListAndBackToTheFirstNodeWithAHigherEpoch) {
  AttachPolicy p(three_nodes(), 0);
  std::int64_t t = 0;
  for (uint32_t expected : {12u, 13u, 11u, 12u}) {
    t += 1'000'001;
    const auto move = p.tick(t);
    ASSERT_TRUE(move);
    EXPECT_EQ(move->node_id, expected);
  }
  EXPECT_EQ(p.epoch(), kStartEpoch + 4);
  EXPECT_EQ(p.attachments().size(), 5u);
}

TEST(AttachPolicy, ASingleNodeIsTheSingleServerAndIsNeverLeft) {
  AttachConfig c = three_nodes();
  c.node_ids = {1};
  AttachPolicy p(c, 0);
  EXPECT_EQ(p.admit(1, 0, 0), Admission::obey);
  p.on_hello_result(false, 0);
  EXPECT_FALSE(p.tick(100'000'000));
  EXPECT_EQ(p.epoch(), kStartEpoch);
  EXPECT_EQ(p.attachments().size(), 1u);
}

TEST(AttachPolicy, KeepsTheLatestAttachmentsAndCountsThemAll) {
  AttachPolicy p(three_nodes(), 0);
  std::int64_t t = 0;
  for (std::size_t i = 0; i < AttachPolicy::kMaxAttachments + 10; ++i) {
    t += 1'000'001;
    ASSERT_TRUE(p.tick(t));
  }
  // 266 moves + the first attachment = 267 attachments; the latest 256 are kept, in order.
  EXPECT_EQ(p.attachments_total(), AttachPolicy::kMaxAttachments + 11);
  ASSERT_EQ(p.attachments().size(), AttachPolicy::kMaxAttachments);
  EXPECT_EQ(p.attachments().back().epoch, p.epoch());
  EXPECT_EQ(p.attachments().front().epoch, p.epoch() - (AttachPolicy::kMaxAttachments - 1));
}

TEST(AttachPolicy, RefusesABadConfiguration) {
  AttachConfig c = three_nodes();
  c.node_ids = {};
  EXPECT_THROW(AttachPolicy(c, 0), std::invalid_argument);
  c = three_nodes();
  c.node_ids = {11, 0};
  EXPECT_THROW(AttachPolicy(c, 0), std::invalid_argument);
  c = three_nodes();
  c.node_ids = {11, 12, 11};
  EXPECT_THROW(AttachPolicy(c, 0), std::invalid_argument);
  c = three_nodes();
  c.silence_us = 0;
  EXPECT_THROW(AttachPolicy(c, 0), std::invalid_argument);
  c = three_nodes();
  c.refusal_wait_us = 0;
  EXPECT_THROW(AttachPolicy(c, 0), std::invalid_argument);
  c = three_nodes();
  c.first_epoch = 0;
  EXPECT_THROW(AttachPolicy(c, 0), std::invalid_argument);
}

TEST(Admission, Names) {
  EXPECT_STREQ(to_string(Admission::obey), "obey");
  EXPECT_STREQ(to_string(Admission::other_node), "other_node");
  EXPECT_STREQ(to_string(Admission::wrong_address), "wrong_address");
  EXPECT_STREQ(to_string(Admission::unknown_node), "unknown_node");
}

}  // namespace
}  // namespace fogbot::edge
