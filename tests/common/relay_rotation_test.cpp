#include <gtest/gtest.h>

#include <stdexcept>

#include "common/relay_rotation.hpp"

namespace fogbot {
namespace {

RelayRotationConfig three_nodes() {
  RelayRotationConfig c;
  c.nodes = 3;
  c.silence_us = 1'000'000;
  c.refusal_wait_us = 500'000;
  return c;
}

TEST(RelayRotation, MovesToTheNextNodeAfterASilenceOfTheCurrentOne) {
  RelayRotation r(three_nodes(), 0);
  r.on_heard(200'000);
  // Silent means more than 1 s since the last datagram at 0.2 s: not at 1.2 s, at 1.2 s + 1 us.
  EXPECT_FALSE(r.tick(1'200'000));
  const auto moved = r.tick(1'200'001);
  ASSERT_TRUE(moved);
  EXPECT_EQ(*moved, 1u);
  EXPECT_EQ(r.current(), 1u);
  EXPECT_EQ(r.moves(), 1u);
  EXPECT_EQ(r.last_cause(), RelayMoveCause::silence);
}

TEST(RelayRotation, ANodeThatNeverAnswersIsLeftOneSilenceAfterTheMoveToIt) {
  RelayRotation r(three_nodes(), 0);
  ASSERT_EQ(r.tick(1'000'001), std::optional<std::size_t>(1));
  // Node 1 gets a whole silence from the move (1.000001 s): it is left at 2.000002 s, not earlier.
  EXPECT_FALSE(r.tick(1'500'000));
  EXPECT_FALSE(r.tick(2'000'001));
  EXPECT_EQ(r.tick(2'000'002), std::optional<std::size_t>(2));
  // Round the list: after the last node, the first.
  EXPECT_EQ(r.tick(3'000'003), std::optional<std::size_t>(0));
  EXPECT_EQ(r.moves(), 3u);
}

TEST(RelayRotation, DatagramsOfTheCurrentNodeKeepItsSessionAlive) {
  RelayRotation r(three_nodes(), 0);
  for (std::int64_t t = 0; t <= 10'000'000; t += 250'000) {
    r.on_heard(t);
    EXPECT_FALSE(r.tick(t + 5'000));
  }
  EXPECT_EQ(r.current(), 0u);
}

TEST(RelayRotation, ARefusalMovesOnAfterTheWaitEvenWhileTheNodeAnswers) {
  RelayRotation r(three_nodes(), 0);
  r.on_heard(100'000);
  r.on_hello_result(false, 100'000);
  // A refusing node still answers (its refusals, pongs): the wait of 0.5 s from the first refusal
  // decides, and a second refusal does not push it back.
  r.on_heard(400'000);
  r.on_hello_result(false, 400'000);
  EXPECT_FALSE(r.tick(599'999));
  EXPECT_EQ(r.tick(600'000), std::optional<std::size_t>(1));
  EXPECT_EQ(r.last_cause(), RelayMoveCause::refusal);
  EXPECT_STREQ(to_string(r.last_cause()), "refusal");
  // The refusal belonged to node 0: node 1 starts with none pending.
  r.on_heard(700'000);
  EXPECT_FALSE(r.tick(1'200'000));
}

TEST(RelayRotation, AnAcceptanceCancelsAPendingRefusal) {
  RelayRotation r(three_nodes(), 0);
  r.on_hello_result(false, 100'000);
  r.on_heard(300'000);
  r.on_hello_result(true, 300'000);
  EXPECT_FALSE(r.tick(700'000));
  EXPECT_EQ(r.current(), 0u);
}

TEST(RelayRotation, ASingleNodeIsNeverLeft) {
  RelayRotationConfig c = three_nodes();
  c.nodes = 1;
  RelayRotation r(c, 0);
  r.on_hello_result(false, 0);
  EXPECT_FALSE(r.tick(60'000'000));
  EXPECT_EQ(r.current(), 0u);
  EXPECT_EQ(r.moves(), 0u);
}

TEST(RelayRotation, RefusesABadConfiguration) {
  RelayRotationConfig c = three_nodes();
  c.nodes = 0;
  EXPECT_THROW(RelayRotation(c, 0), std::invalid_argument);
  c = three_nodes();
  c.silence_us = 0;
  EXPECT_THROW(RelayRotation(c, 0), std::invalid_argument);
  c = three_nodes();
  c.refusal_wait_us = -1;
  EXPECT_THROW(RelayRotation(c, 0), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot
