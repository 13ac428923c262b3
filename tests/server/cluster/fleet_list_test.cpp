// FleetList: the fleet's robots for `fogbot-console --list` and a node's own health summary.
#include "server/cluster/fleet_list.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace fogbot::server::cluster {
namespace {

constexpr std::uint32_t kMe = 1, kOther = 2;

struct Rig {
  protocol::Keyring keys = [] {
    protocol::Keyring k;
    for (std::uint32_t id : {10u, 11u, 12u}) k.add(id, protocol::PeerRole::robot, protocol::generate_key());
    k.add(100, protocol::PeerRole::operator_console, protocol::generate_key());
    return k;
  }();
  SessionTable sessions{keys, AccessList{}, 16, 3'000'000};
  std::set<std::uint32_t> known{10, 11, 12};
  std::map<std::uint32_t, std::uint32_t> recorded;
  FleetList list{FleetListConfig{1'000'000, 3'000'000, 64}};

  void robot_here(std::uint32_t id, std::int64_t heard_us) {
    sessions.hello(id, protocol::Hello{protocol::PeerRole::robot, 0, "r", 1}, PeerAddress{"a"}, heard_us);
  }
  FleetView view(std::function<bool(std::uint32_t)> allowed = {}) {
    return FleetView{kMe, &sessions, &known, &recorded, std::move(allowed)};
  }
};

protocol::RobotList page_of(std::vector<protocol::RobotListEntry> entries) {
  protocol::RobotList p;
  p.count = static_cast<std::uint8_t>(entries.size());
  p.total = p.count;
  for (std::size_t i = 0; i < entries.size(); ++i) p.entries[i] = entries[i];
  return p;
}

TEST(FleetList, RefusesBadConstruction) {
  EXPECT_THROW(FleetList(FleetListConfig{0, 1, 1}), std::invalid_argument);
  EXPECT_THROW(FleetList(FleetListConfig{1, 0, 1}), std::invalid_argument);
  EXPECT_THROW(FleetList(FleetListConfig{1, 1, 0}), std::invalid_argument);
}

TEST(FleetList, ASummaryListsTheRobotsWithASessionHereAndIsNeverMissing) {
  Rig rig;
  EXPECT_EQ(rig.list.summary(rig.sessions, 1, 0).size(), 1u);  // empty, but the node is alive
  EXPECT_EQ(rig.list.summary(rig.sessions, 1, 0)[0].count, 0u);
  rig.robot_here(10, 0);
  rig.sessions.hello(100, protocol::Hello{protocol::PeerRole::operator_console, 10, "op", 0}, PeerAddress{"b"}, 0);
  const auto pages = rig.list.summary(rig.sessions, 7, 1'500'000);
  ASSERT_EQ(pages.size(), 1u);
  EXPECT_EQ(pages[0].request_id, 7u);
  ASSERT_EQ(pages[0].count, 1u);  // the operator is not a robot
  EXPECT_EQ(pages[0].entries[0].robot_id, 10u);
  // Heard 1.5 s ago: more than a second, so silent.
  EXPECT_EQ(pages[0].entries[0].state, protocol::RobotLinkState::silent);
  EXPECT_FLOAT_EQ(pages[0].entries[0].heard_age_ms, 1500.0F);
}

TEST(FleetList, APageShowsLocalRemoteAndOfflineRobots) {
  Rig rig;
  rig.robot_here(10, 1'000'000);
  rig.recorded = {{10, kMe}, {11, kOther}, {12, 3}};
  // Node 2 summarised robot 11, heard 200 ms before the summary, which came 300 ms ago.
  rig.list.on_summary(kOther, page_of({{11, 0, protocol::RobotLinkState::online, 42, 200}}), 1'200'000);
  const protocol::RobotList list = rig.list.page(protocol::ListRequest{5, 0}, rig.view(), 1'500'000);
  EXPECT_EQ(list.request_id, 5u);
  EXPECT_EQ(list.total, 3);
  ASSERT_EQ(list.count, 3);
  EXPECT_EQ(list.entries[0], (protocol::RobotListEntry{10, kMe, protocol::RobotLinkState::online, 0, 500}));
  // 200 ms + 300 ms = 500 ms since node 2 last heard it: online still; the node is the summary's.
  EXPECT_EQ(list.entries[1], (protocol::RobotListEntry{11, kOther, protocol::RobotLinkState::online, 42, 500}));
  // Recorded at node 3, which reports nothing: offline, last node kept.
  EXPECT_EQ(list.entries[2], (protocol::RobotListEntry{12, 3, protocol::RobotLinkState::offline, 0, 0}));
}

TEST(FleetList, AStaleSummaryIsNotShown) {
  Rig rig;
  rig.recorded = {{11, kOther}};
  rig.list.on_summary(kOther, page_of({{11, 0, protocol::RobotLinkState::online, 42, 0}}), 0);
  EXPECT_EQ(rig.list.page(protocol::ListRequest{1, 0}, rig.view(), 3'000'001).entries[1].state,
            protocol::RobotLinkState::offline);
  rig.list.expire(3'000'001);
  EXPECT_EQ(rig.list.page(protocol::ListRequest{1, 0}, rig.view(), 3'000'001).entries[1].state,
            protocol::RobotLinkState::offline);
}

TEST(FleetList, OnlyTheRecordedNodesSummaryCounts) {
  Rig rig;
  rig.recorded = {{11, kOther}};
  // Node 3 still lists robot 11 (it has not yet learnt that it moved): not shown.
  rig.list.on_summary(3, page_of({{11, 0, protocol::RobotLinkState::online, 9, 0}}), 0);
  const auto entry = rig.list.page(protocol::ListRequest{1, 0}, rig.view(), 10).entries[1];
  EXPECT_EQ(entry.node_id, kOther);
  EXPECT_EQ(entry.state, protocol::RobotLinkState::offline);
}

TEST(FleetList, TheAccessListFiltersAndPagesAreBounded) {
  Rig rig;
  for (std::uint32_t id = 1000; id < 1100; ++id) rig.known.insert(id);
  const auto allowed = [](std::uint32_t id) { return id != 11; };
  const protocol::RobotList first = rig.list.page(protocol::ListRequest{1, 0}, rig.view(allowed), 0);
  EXPECT_EQ(first.total, 102);  // 103 known robots but 11
  EXPECT_EQ(first.count, protocol::kMaxListEntries);
  EXPECT_EQ(first.entries[1].robot_id, 12u);
  const protocol::RobotList second = rig.list.page(protocol::ListRequest{2, 64}, rig.view(allowed), 0);
  EXPECT_EQ(second.first, 64);
  EXPECT_EQ(second.count, 102 - 64);
  const protocol::RobotList beyond = rig.list.page(protocol::ListRequest{3, 500}, rig.view(allowed), 0);
  EXPECT_EQ(beyond.count, 0);
}

TEST(FleetList, ANodeSpeaksOnlyForItsOwnRobotsAndIsBounded) {
  FleetList list(FleetListConfig{1'000'000, 3'000'000, 1});
  list.on_summary(kOther, page_of({{11, 7, protocol::RobotLinkState::online, 0, 0}, {12, 7, protocol::RobotLinkState::online, 0, 0}}), 0);
  EXPECT_EQ(list.entries_ignored(), 1u);
  std::map<std::uint32_t, std::uint32_t> none;
  const auto page = list.page(protocol::ListRequest{1, 0}, FleetView{kMe, nullptr, nullptr, &none, {}}, 0);
  ASSERT_EQ(page.count, 1);
  EXPECT_EQ(page.entries[0].node_id, kOther);  // not the 7 the summary claimed
}

}  // namespace
}  // namespace fogbot::server::cluster
