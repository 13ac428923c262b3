// KvQueue: reads first, writes in order or latest-wins per key, bounded.
#include "server/cluster/kv_queue.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace fogbot::server::cluster {
namespace {

KvRequest request(KvOpKind kind, const std::string& key, std::uint64_t tag) {
  return KvRequest{Bucket::pickup, kind, key, {}, 0, tag, 0};
}

TEST(KvQueue, RefusesAZeroBound) { EXPECT_THROW(KvQueue(0, false), std::invalid_argument); }

TEST(KvQueue, ReadsGoBeforeWritesAndEachInOrder) {
  KvQueue q(8, false);
  q.push(request(KvOpKind::put, "r1", 1));
  q.push(request(KvOpKind::get, "r2", 2));
  q.push(request(KvOpKind::put, "r1", 3));
  q.push(request(KvOpKind::get, "r3", 4));
  std::vector<std::uint64_t> order;
  while (auto r = q.pop()) order.push_back(r->tag);
  EXPECT_EQ(order, (std::vector<std::uint64_t>{2, 4, 1, 3}));
}

TEST(KvQueue, LatestWinsReplacesAWaitingWriteOfTheSameKeyInItsPlace) {
  KvQueue q(8, true);
  EXPECT_EQ(q.push(request(KvOpKind::put, "r1", 1)), KvPush::queued);
  EXPECT_EQ(q.push(request(KvOpKind::put, "r2", 2)), KvPush::queued);
  EXPECT_EQ(q.push(request(KvOpKind::put, "r1", 3)), KvPush::replaced);
  EXPECT_EQ(q.push(request(KvOpKind::erase, "r2", 4)), KvPush::replaced);  // the end of a pickup replaces its last checkpoint
  ASSERT_EQ(q.size(), 2u);
  EXPECT_EQ(q.pop()->tag, 3u);
  const auto last = q.pop();
  EXPECT_EQ(last->tag, 4u);
  EXPECT_EQ(last->kind, KvOpKind::erase);
  EXPECT_FALSE(q.pop());
}

TEST(KvQueue, IsBoundedButAReplacementAlwaysFits) {
  KvQueue q(2, true);
  q.push(request(KvOpKind::put, "r1", 1));
  q.push(request(KvOpKind::put, "r2", 2));
  EXPECT_EQ(q.push(request(KvOpKind::put, "r3", 3)), KvPush::full);
  EXPECT_EQ(q.push(request(KvOpKind::get, "r3", 4)), KvPush::full);
  EXPECT_EQ(q.push(request(KvOpKind::put, "r1", 5)), KvPush::replaced);
  EXPECT_EQ(q.size(), 2u);
}

TEST(KvQueue, WithoutLatestWinsEveryWriteWaitsItsTurn) {
  KvQueue q(3, false);
  EXPECT_EQ(q.push(request(KvOpKind::create, "r1", 1)), KvPush::queued);
  EXPECT_EQ(q.push(request(KvOpKind::update, "r1", 2)), KvPush::queued);
  EXPECT_EQ(q.size(), 2u);
}

}  // namespace
}  // namespace fogbot::server::cluster
