// RemoteRoutes: which envelopes of a robot's subjects act, who watches a robot from another node,
// and the subscriptions a node holds. Injected time.
#include "server/cluster/remote_routes.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace fogbot::server::cluster {
namespace {

constexpr std::uint32_t kRobot = 10, kOperator = 100, kOtherOperator = 101, kNodeA = 1, kNodeB = 2;

RemoteRoutes routes() { return RemoteRoutes(RemoteRoutesConfig{3'000'000, 1'000'000, 4}); }

const protocol::Message kDrive = protocol::Drive{protocol::CommandSource::teleop, true, 300, 0.2f, 0, 0, 1, 5};
const protocol::Message kInterest = protocol::Hello{protocol::PeerRole::operator_console, kRobot, "", 0};

TEST(RemoteRoutes, RefusesBadConstruction) {
  EXPECT_THROW(RemoteRoutes(RemoteRoutesConfig{50'000, 10'000, 4}), std::invalid_argument);
  EXPECT_THROW(RemoteRoutes(RemoteRoutesConfig{3'000'000, 3'000'000, 4}), std::invalid_argument);
  EXPECT_THROW(RemoteRoutes(RemoteRoutesConfig{3'000'000, 1'000'000, 0}), std::invalid_argument);
}

TEST(RemoteRoutes, OnlyOperatorCommandsForARobotAttachedHereAct) {
  RemoteRoutes r = routes();
  EXPECT_EQ(r.on_down(kRobot, kOperator, kNodeA, kDrive, true, 0), DownVerdict::command);
  EXPECT_EQ(r.on_down(kRobot, kOperator, kNodeA, kInterest, true, 0), DownVerdict::interest);
  // A node never acts for a robot that is not attached to it.
  EXPECT_EQ(r.on_down(kRobot, kOperator, kNodeA, kDrive, false, 0), DownVerdict::not_attached);
  // Operators do not send telemetry or pongs: nothing to relay.
  EXPECT_EQ(r.on_down(kRobot, kOperator, kNodeA, protocol::Telemetry{}, true, 0), DownVerdict::not_a_command);
  EXPECT_EQ(r.on_down(kRobot, kOperator, kNodeA, protocol::Pong{}, true, 0), DownVerdict::not_a_command);
  EXPECT_EQ(r.counters().down[static_cast<std::size_t>(DownVerdict::command)], 1u);
  EXPECT_EQ(r.counters().down[static_cast<std::size_t>(DownVerdict::not_a_command)], 2u);
}

TEST(RemoteRoutes, ARemoteOperatorWatchesItsRobotUntilItFallsSilent) {
  RemoteRoutes r = routes();
  EXPECT_FALSE(r.watched(kRobot));
  r.on_down(kRobot, kOperator, kNodeA, kInterest, true, 0);
  EXPECT_TRUE(r.watched(kRobot));
  EXPECT_EQ(r.take_watch_changes(), (std::vector<std::pair<std::uint32_t, bool>>{{kRobot, true}}));
  r.on_down(kRobot, kOtherOperator, kNodeB, kDrive, true, 1'000'000);
  EXPECT_TRUE(r.take_watch_changes().empty());  // already watched
  // 3 s of silence: the first operator (heard at 0) goes at 3'000'001; the second is still heard.
  EXPECT_TRUE(r.expire(3'000'000).empty());
  EXPECT_EQ(r.expire(3'000'001), (std::vector<RemoteOperator>{{kRobot, kOperator, kNodeA}}));
  EXPECT_TRUE(r.watched(kRobot));
  EXPECT_EQ(r.expire(4'000'001), (std::vector<RemoteOperator>{{kRobot, kOtherOperator, kNodeB}}));
  EXPECT_FALSE(r.watched(kRobot));
  EXPECT_EQ(r.take_watch_changes(), (std::vector<std::pair<std::uint32_t, bool>>{{kRobot, false}}));
  EXPECT_EQ(r.counters().remote_operators_gone, 2u);
}

TEST(RemoteRoutes, AWatchThatCameAndWentBetweenTwoLooksIsNoChange) {
  RemoteRoutes r = routes();
  r.on_down(kRobot, kOperator, kNodeA, kInterest, true, 0);
  r.forget_robot(kRobot);
  EXPECT_FALSE(r.watched(kRobot));
  EXPECT_TRUE(r.take_watch_changes().empty());
}

TEST(RemoteRoutes, RemoteOperatorsAreBounded) {
  RemoteRoutes r = routes();  // at most 4
  for (std::uint32_t op = 1; op <= 5; ++op) r.on_down(kRobot, op, kNodeA, kInterest, true, 0);
  EXPECT_EQ(r.remote_operators(), 4u);
  EXPECT_EQ(r.counters().remote_operators_ignored, 1u);
}

TEST(RemoteRoutes, UpTrafficIsShownOnlyFromTheRecordedNode) {
  RemoteRoutes r = routes();
  EXPECT_TRUE(r.accept_up(kNodeB, kNodeB, protocol::Telemetry{}));
  // A cut-off node that has not yet learnt of the move: not shown.
  EXPECT_FALSE(r.accept_up(kNodeA, kNodeB, protocol::Telemetry{}));
  EXPECT_FALSE(r.accept_up(kNodeA, 0, protocol::Telemetry{}));
  EXPECT_FALSE(r.accept_up(kNodeB, kNodeB, kDrive));  // a command is no robot traffic
  EXPECT_EQ(r.counters().up_delivered, 1u);
  EXPECT_EQ(r.counters().up_from_other_node, 2u);
  EXPECT_EQ(r.counters().up_not_robot_traffic, 1u);
}

TEST(RemoteRoutes, AnnouncesEachBoundOperatorOnceAPeriodAndAtOnceAfterAMove) {
  RemoteRoutes r = routes();
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> bound{{kRobot, kOperator}};
  EXPECT_EQ(r.due_interest(bound, 0), bound);
  EXPECT_TRUE(r.due_interest(bound, 999'999).empty());
  EXPECT_EQ(r.due_interest(bound, 1'000'000), bound);
  r.announce_soon(kRobot);
  EXPECT_EQ(r.due_interest(bound, 1'000'001), bound);
  // An operator no longer bound is forgotten; bound again, it is announced at once.
  EXPECT_TRUE(r.due_interest({}, 1'000'002).empty());
  EXPECT_EQ(r.due_interest(bound, 1'000'003), bound);
}

TEST(DiffSubscriptions, GivesWhatToStartAndWhatToEnd) {
  const std::set<Subscription> held{{SubjectKind::node, 1}, {SubjectKind::robot_down, 10}};
  const std::set<Subscription> wanted{{SubjectKind::node, 1}, {SubjectKind::robot_up, 11}};
  const SubscriptionChange change = diff_subscriptions(held, wanted);
  EXPECT_EQ(change.subscribe, (std::vector<Subscription>{{SubjectKind::robot_up, 11}}));
  EXPECT_EQ(change.unsubscribe, (std::vector<Subscription>{{SubjectKind::robot_down, 10}}));
}

}  // namespace
}  // namespace fogbot::server::cluster
