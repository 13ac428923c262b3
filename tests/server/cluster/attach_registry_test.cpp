// AttachRegistry: which write records an attachment, what a lost compare-and-swap means, and when
// this node's robot is superseded (docs/fleet.md, "Who decides what"). Injected time.
#include "server/cluster/attach_registry.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace fogbot::server::cluster {
namespace {

constexpr std::uint32_t kMe = 2, kOther = 3, kRobot = 10;

AttachRegistry registry(AttachRegistryConfig config = {}) { return AttachRegistry(kMe, config); }

TEST(AttachRegistry, RefusesBadConstruction) {
  EXPECT_THROW(AttachRegistry(0, {}), std::invalid_argument);
  AttachRegistryConfig c;
  c.max_conflicts = 0;
  EXPECT_THROW(AttachRegistry(kMe, c), std::invalid_argument);
  c = {};
  c.retry_after_us = 0;
  EXPECT_THROW(AttachRegistry(kMe, c), std::invalid_argument);
  c = {};
  c.max_robots = 0;
  EXPECT_THROW(AttachRegistry(kMe, c), std::invalid_argument);
}

TEST(AttachRegistry, AFirstAttachmentCreatesTheKeyOnceAndIsRecordedWhenTheWriteTakes) {
  AttachRegistry r = registry();
  ASSERT_TRUE(r.admits(kRobot, 100));
  r.on_attached(kRobot, 100, 0);
  EXPECT_TRUE(r.attached_here(kRobot));
  const auto writes = r.due_writes(0);
  ASSERT_EQ(writes.size(), 1u);
  EXPECT_EQ(writes[0], (AttachWrite{kRobot, 100, true, 0}));
  // One write in flight per robot: nothing more until it answers, even for a repeated hello.
  r.on_attached(kRobot, 100, 1);
  EXPECT_TRUE(r.due_writes(1).empty());
  r.on_write_done(writes[0], 7, 2);
  EXPECT_EQ(r.record(kRobot), (AttachRecord{kMe, 100, 7}));
  EXPECT_TRUE(r.due_writes(3).empty());
  EXPECT_EQ(r.counters().won, 1u);
  // First seen attached (from node 0): a move the adapter does not announce.
  EXPECT_EQ(r.take_moves(), (std::vector<NodeMove>{{kRobot, 0, kMe}}));
}

TEST(AttachRegistry, ANewerAttachmentUpdatesOnTheRevisionItRead) {
  AttachRegistry r = registry();
  r.on_record(kRobot, AttachRecord{kOther, 100, 41});
  ASSERT_TRUE(r.admits(kRobot, 101));
  r.on_attached(kRobot, 101, 0);
  EXPECT_EQ(r.due_writes(0), (std::vector<AttachWrite>{{kRobot, 101, false, 41}}));
}

TEST(AttachRegistry, RefusesAHelloOlderThanTheRecordOrEqualToAnotherNodesRecord) {
  AttachRegistry r = registry();
  r.on_record(kRobot, AttachRecord{kOther, 100, 5});
  EXPECT_FALSE(r.admits(kRobot, 99));   // older
  EXPECT_FALSE(r.admits(kRobot, 100));  // the same attachment, at the other node
  EXPECT_TRUE(r.admits(kRobot, 101));
  EXPECT_EQ(r.counters().refused_hellos, 2u);
  // This node's own record of the same epoch: a repeated hello, admitted.
  r.on_record(kRobot, AttachRecord{kMe, 101, 6});
  EXPECT_TRUE(r.admits(kRobot, 101));
}

TEST(AttachRegistry, RefusesALateHelloOfAnEarlierAttachmentHere) {
  AttachRegistry r = registry();
  r.on_attached(kRobot, 200, 0);
  EXPECT_FALSE(r.admits(kRobot, 199));
  EXPECT_TRUE(r.admits(kRobot, 200));
}

TEST(AttachRegistry, ALostCompareAndSwapAgainstANewerRecordSupersedes) {
  AttachRegistry r = registry();
  r.on_attached(kRobot, 100, 0);
  const auto write = r.due_writes(0).at(0);
  // Another node created the key first with a newer attachment: this node stops acting for it.
  r.on_write_conflict(write, AttachRecord{kOther, 101, 3}, 1);
  EXPECT_FALSE(r.attached_here(kRobot));
  EXPECT_EQ(r.take_superseded(), (std::vector<std::uint32_t>{kRobot}));
  EXPECT_TRUE(r.take_superseded().empty());  // reported once
  EXPECT_EQ(r.counters().lost, 1u);
  EXPECT_EQ(r.node_of(kRobot), kOther);
}

TEST(AttachRegistry, ALostCompareAndSwapAgainstAnOlderRecordRetriesWithTheNewRevision) {
  AttachRegistry r = registry();
  r.on_record(kRobot, AttachRecord{kOther, 90, 3});
  r.on_attached(kRobot, 100, 0);
  const auto first = r.due_writes(0).at(0);
  EXPECT_EQ(first.revision, 3u);
  // The key moved on (another older attachment wrote meanwhile): read again, update on revision 4.
  r.on_write_conflict(first, AttachRecord{kOther, 95, 4}, 1);
  EXPECT_TRUE(r.attached_here(kRobot));
  EXPECT_EQ(r.due_writes(1), (std::vector<AttachWrite>{{kRobot, 100, false, 4}}));
}

TEST(AttachRegistry, AConflictWithTheKeyGoneRecreatesIt) {
  AttachRegistry r = registry();
  r.on_record(kRobot, AttachRecord{kOther, 90, 3});
  r.on_attached(kRobot, 100, 0);
  r.on_write_conflict(r.due_writes(0).at(0), std::nullopt, 1);
  EXPECT_EQ(r.due_writes(1), (std::vector<AttachWrite>{{kRobot, 100, true, 0}}));
}

TEST(AttachRegistry, ConflictsInARowWaitBeforeTheNextTry) {
  AttachRegistryConfig c;
  c.max_conflicts = 2;
  c.retry_after_us = 500'000;
  AttachRegistry r = registry(c);
  r.on_attached(kRobot, 100, 0);
  r.on_write_conflict(r.due_writes(0).at(0), AttachRecord{kOther, 1, 10}, 0);  // 1st: retried at once
  auto second = r.due_writes(0);
  ASSERT_EQ(second.size(), 1u);
  r.on_write_conflict(second[0], AttachRecord{kOther, 2, 11}, 0);  // 2nd of 2: wait 500 ms
  EXPECT_TRUE(r.due_writes(499'999).empty());
  EXPECT_EQ(r.due_writes(500'000).size(), 1u);
  EXPECT_EQ(r.counters().conflicts, 2u);
}

TEST(AttachRegistry, AFailedWriteIsRetriedAfterTheWait) {
  AttachRegistry r = registry();
  r.on_attached(kRobot, 100, 0);
  const auto write = r.due_writes(0).at(0);
  r.on_write_failed(write, 1'000);
  EXPECT_TRUE(r.due_writes(1'000 + 499'999).empty());
  EXPECT_EQ(r.due_writes(1'000 + 500'000), (std::vector<AttachWrite>{write}));
  EXPECT_EQ(r.counters().failures, 1u);
}

TEST(AttachRegistry, TheWatchSupersedesWhenAnotherNodeRecordsANewerOrEqualEpoch) {
  AttachRegistry r = registry();
  r.on_attached(kRobot, 100, 0);
  r.on_write_done(r.due_writes(0).at(0), 5, 0);
  r.take_moves();
  r.on_record(kRobot, AttachRecord{kOther, 101, 6});
  EXPECT_EQ(r.take_superseded(), (std::vector<std::uint32_t>{kRobot}));
  EXPECT_EQ(r.take_moves(), (std::vector<NodeMove>{{kRobot, kMe, kOther}}));
  // The robot is no longer this node's: later records of it supersede nothing more.
  r.on_record(kRobot, AttachRecord{kOther, 102, 7});
  EXPECT_TRUE(r.take_superseded().empty());
}

TEST(AttachRegistry, OlderRevisionsFromTheWatchAreIgnored) {
  AttachRegistry r = registry();
  r.on_record(kRobot, AttachRecord{kOther, 100, 9});
  r.on_record(kRobot, AttachRecord{kMe, 50, 8});  // a late delivery of an earlier value
  EXPECT_EQ(r.record(kRobot), (AttachRecord{kOther, 100, 9}));
}

TEST(AttachRegistry, AnUnreadableValueIsOverwrittenNotObeyed) {
  AttachRegistry r = registry();
  r.on_record(kRobot, AttachRecord{0, 0, 4});  // node 0: the adapter could not verify the value
  EXPECT_TRUE(r.admits(kRobot, 0));
  r.on_attached(kRobot, 0, 0);
  EXPECT_EQ(r.due_writes(0), (std::vector<AttachWrite>{{kRobot, 0, false, 4}}));
  EXPECT_TRUE(r.take_superseded().empty());
}

TEST(AttachRegistry, ADeletedRecordOfThisNodeIsWrittenAgain) {
  AttachRegistry r = registry();
  r.on_attached(kRobot, 100, 0);
  r.on_write_done(r.due_writes(0).at(0), 5, 0);
  r.on_record(kRobot, std::nullopt);
  EXPECT_EQ(r.due_writes(1), (std::vector<AttachWrite>{{kRobot, 100, true, 0}}));
}

TEST(AttachRegistry, ADetachedRobotIsNeitherWrittenNorSuperseded) {
  AttachRegistry r = registry();
  r.on_attached(kRobot, 100, 0);
  r.on_detached(kRobot);
  EXPECT_FALSE(r.attached_here(kRobot));
  EXPECT_TRUE(r.due_writes(0).empty());
  r.on_record(kRobot, AttachRecord{kOther, 101, 2});
  EXPECT_TRUE(r.take_superseded().empty());
}

TEST(AttachRegistry, AWriteResultOfAnEarlierAttachmentDoesNotSettleTheNewOne) {
  AttachRegistry r = registry();
  r.on_attached(kRobot, 100, 0);
  const auto old_write = r.due_writes(0).at(0);
  r.on_attached(kRobot, 101, 1);  // the robot came back with a new attachment meanwhile
  r.on_write_done(old_write, 5, 2);
  // The record now says epoch 100 here; the new attachment (101) still needs its own write.
  EXPECT_EQ(r.due_writes(2), (std::vector<AttachWrite>{{kRobot, 101, false, 5}}));
}

TEST(AttachRegistry, RecordsBeyondTheBoundAreCountedAndIgnored) {
  AttachRegistryConfig c;
  c.max_robots = 1;
  AttachRegistry r = registry(c);
  r.on_record(1, AttachRecord{kOther, 1, 1});
  r.on_record(2, AttachRecord{kOther, 1, 2});
  EXPECT_EQ(r.records().size(), 1u);
  EXPECT_EQ(r.counters().records_ignored, 1u);
}

}  // namespace
}  // namespace fogbot::server::cluster
