// NodeClocks: one clock offset per peer node from ping/pong, kept after the node falls silent,
// restarted when a node's clock jumps. Injected time.
#include "server/cluster/node_clocks.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace fogbot::server::cluster {
namespace {

TEST(NodeClocks, RefusesBadConstruction) {
  EXPECT_THROW(NodeClocks(1, {2}, 0), std::invalid_argument);
  EXPECT_THROW(NodeClocks(0, {2}, 250'000), std::invalid_argument);
}

TEST(NodeClocks, PingsEveryPeerButItselfOnceAPeriod) {
  NodeClocks clocks(1, {1, 2, 3}, 250'000);
  EXPECT_EQ(clocks.peers(), 2u);
  std::vector<NodePing> out;
  clocks.on_tick(0, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].node_id, 2u);
  EXPECT_EQ(out[1].node_id, 3u);
  EXPECT_EQ(out[0].ping.ping_id, 1u);
  clocks.on_tick(249'999, out);
  EXPECT_EQ(out.size(), 2u);
  clocks.on_tick(250'000, out);
  EXPECT_EQ(out.size(), 4u);
  EXPECT_EQ(out[2].ping.ping_id, 2u);
  // After a 2 s stall: one round now, the next a period later (no burst of the missed rounds).
  clocks.on_tick(2'250'000, out);
  EXPECT_EQ(out.size(), 6u);
  clocks.on_tick(2'250'001, out);
  EXPECT_EQ(out.size(), 6u);
  clocks.on_tick(2'500'000, out);
  EXPECT_EQ(out.size(), 8u);
}

TEST(NodeClocks, APongGivesThePeersOffsetWhichOutlivesThePeersSilence) {
  NodeClocks clocks(1, {2}, 250'000);
  EXPECT_FALSE(clocks.offset_us(2));
  // Peer 2's clock runs 5 s ahead; 10 ms each way: t0 = 0, t1 = t2 = 5'010'000, t3 = 20'000.
  // Offset = ((t1 - t0) + (t2 - t3)) / 2 = (5'010'000 + 4'990'000) / 2 = 5'000'000.
  EXPECT_TRUE(clocks.on_pong(2, protocol::Pong{1, 0, 5'010'000}, 5'010'000, 20'000));
  EXPECT_EQ(clocks.offset_us(2), 5'000'000);
  EXPECT_EQ(clocks.last_heard_us(2), 20'000);
  EXPECT_EQ(clocks.clock(2)->to_local(5'100'000), 100'000);
  EXPECT_EQ(clocks.offset_us(2), 5'000'000);  // nothing more heard: the last offset stays
}

TEST(NodeClocks, AnswersAPingWithItsTimes) {
  const NodeClocks clocks(1, {2}, 250'000);
  EXPECT_EQ(clocks.answer(protocol::Ping{7}, 1'000, 2'000), (protocol::Pong{7, 1'000, 2'000}));
}

TEST(NodeClocks, AClockJumpStartsThePeersClockAgain) {
  NodeClocks clocks(1, {2}, 250'000);
  clocks.on_pong(2, protocol::Pong{1, 0, 10'000}, 10'000, 20'000);  // offset 0
  ASSERT_EQ(clocks.offset_us(2), 0);
  // The node restarted on a clock 30 s ahead: the old samples must not be mixed in.
  clocks.on_pong(2, protocol::Pong{2, 100'000, 30'110'000}, 30'110'000, 120'000);
  EXPECT_EQ(clocks.offset_us(2), 30'000'000);
  EXPECT_EQ(clocks.clock_restarts(), 1u);
}

TEST(NodeClocks, PongsOfNodesThatAreNotPeersAreIgnored) {
  NodeClocks clocks(1, {2}, 250'000);
  EXPECT_FALSE(clocks.on_pong(9, protocol::Pong{1, 0, 10}, 10, 20));
  EXPECT_EQ(clocks.clock(9), nullptr);
  EXPECT_FALSE(clocks.offset_us(9));
  clocks.heard(9, 5);
  EXPECT_FALSE(clocks.last_heard_us(9));
}

}  // namespace
}  // namespace fogbot::server::cluster
