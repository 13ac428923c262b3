// Relay: the routing rules, the access list, origin-time rewriting, the teleop-only rule, per-peer
// isolation, and the operators' mode requests and e-stops against each robot's pickup session.
#include "server/relay.hpp"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "tests/server/vision/tag_fixture.hpp"
#include "tests/server/relay_rig.hpp"

namespace fogbot::server {
namespace {

using namespace testing;
using vision::testing::detection;
using vision::testing::square_tag;
using protocol::CommandSource;
using protocol::EventCode;
using protocol::PeerRole;

constexpr std::int64_t kOperatorAheadUs = 1'000'000;  // the operators' clocks run 1 s ahead of the server's
constexpr std::int64_t kRobotBehindUs = -500'000;     // the robots' 0.5 s behind

// Both robots and all three operators registered; every clock synced.
RelayRig registered_rig(AccessList acl = AccessList{}) {
  RelayRig rig(std::move(acl));
  rig.robot(kRobot);
  rig.robot(kOtherRobot);
  rig.op(kOperator, kRobot);
  rig.op(kSecondOperator, kRobot);
  rig.op(kOtherOperator, kOtherRobot);
  for (std::uint32_t id : {kOperator, kSecondOperator, kOtherOperator}) rig.sync(id, kOperatorAheadUs);
  for (std::uint32_t id : {kRobot, kOtherRobot}) rig.sync(id, kRobotBehindUs);
  return rig;
}

protocol::Mode start_request(std::uint64_t seq) { return protocol::Mode{protocol::ModeKind::start_pickup, -1, seq}; }
protocol::Mode cancel_request(std::uint64_t seq) { return protocol::Mode{protocol::ModeKind::cancel_pickup, -1, seq}; }

TEST(RelayConfig, BadValuesAreRefusedByName) {
  auto refused = [](auto mutate, const std::string& field) {
    RelayConfig c;
    mutate(c);
    try {
      Relay relay(c, test_keys(), AccessList{});
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  refused([](RelayConfig& c) { c.max_sessions = 0; }, "max_sessions");
  refused([](RelayConfig& c) { c.max_sessions = 100001; }, "max_sessions");
  refused([](RelayConfig& c) { c.session_timeout_us = 99'999; }, "session_timeout_us");
  refused([](RelayConfig& c) { c.ping_period_us = 0; }, "ping_period_us");
  refused([](RelayConfig& c) { c.pickup.stop_copies = 0; }, "stop_copies");
}

TEST(Relay, AHelloIsAnsweredWithTheBoundRobotAndTheTimeoutAndLoggedOnce) {
  RelayRig rig;
  rig.relay.on_hello(kOperator, protocol::Hello{PeerRole::operator_console, kRobot, "op"}, PeerAddress{"10.0.0.5:4000"},
                     rig.now, rig.out);
  ASSERT_EQ(rig.out.messages.size(), 1u);
  EXPECT_EQ(rig.out.messages[0], (Outgoing{kOperator, protocol::HelloAck{protocol::HelloResult::accepted, kRobot, 3000}}));
  EXPECT_EQ(rig.out.log, std::vector<std::string>{"operator 100 registered from 10.0.0.5:4000 to drive robot 10"});
  rig.out.clear();
  rig.relay.on_hello(kOperator, protocol::Hello{PeerRole::operator_console, kRobot, "op"}, PeerAddress{"10.0.0.5:4000"},
                     rig.now, rig.out);
  EXPECT_TRUE(rig.out.log.empty());  // a refresh, not a registration
  EXPECT_EQ(rig.relay.counters().hellos, 2u);
}

TEST(Relay, RefusedHellosAreAnsweredWithTheReasonAndCounted) {
  RelayRig rig(AccessList::parse("allow 100 10\n", "acl"));
  EXPECT_EQ(rig.hello(kSecondOperator, PeerRole::operator_console, kRobot), protocol::HelloResult::not_allowed);
  EXPECT_EQ(rig.hello(kOperator, PeerRole::operator_console, 99), protocol::HelloResult::robot_unknown);
  EXPECT_EQ(rig.hello(kRobot, PeerRole::operator_console, kRobot), protocol::HelloResult::not_allowed);  // a robot key
  EXPECT_EQ(rig.hello(kOperator, PeerRole::operator_console, kRobot), protocol::HelloResult::accepted);
  EXPECT_EQ(rig.relay.counters().not_allowed, 3u);
  EXPECT_EQ(rig.relay.sessions().size(), 1u);
}

TEST(Relay, ADatagramWithoutASessionIsCountedAndIgnored) {
  RelayRig rig;
  EXPECT_EQ(rig.deliver(kOperator, protocol::Drive{}), Delivery::unregistered);
  EXPECT_TRUE(rig.out.messages.empty());
  EXPECT_EQ(rig.relay.counters().unregistered, 1u);
}

TEST(Relay, APingIsAnsweredWithItsSendTimeAndOurs) {
  RelayRig rig;
  rig.robot(kRobot);
  EXPECT_EQ(rig.deliver(kRobot, protocol::Ping{9}, 123'456), Delivery::handled);
  EXPECT_EQ(rig.take(), (std::vector<Outgoing>{{kRobot, protocol::Pong{9, 123'456, rig.now}}}));
}

TEST(Relay, AnOperatorDriveGoesToItsRobotAsTeleopOnTheServerClock) {
  RelayRig rig = registered_rig();
  // Sent 5 ms ago by the operator's clock (1 s ahead): origin 1 s + now - 5 ms -> now - 5 ms on ours.
  // The operator claims the pickup source: the relay forwards it as teleop.
  const protocol::Drive drive{CommandSource::pickup, true, 300, 0.5f, 0.1f, 0, 42, rig.now + kOperatorAheadUs - 5'000};
  EXPECT_EQ(rig.deliver(kOperator, drive), Delivery::handled);
  protocol::Drive relayed = drive;
  relayed.source = CommandSource::teleop;
  relayed.origin_time_us = rig.now - 5'000;
  EXPECT_EQ(rig.take(), (std::vector<Outgoing>{{kRobot, relayed}}));
  EXPECT_EQ(rig.relay.counters().relayed_to_robot, 1u);
}

TEST(Relay, DrivesOfAnUnsyncedOperatorAreDroppedAndCountedItsStopsGoThroughStampedNow) {
  RelayRig rig;
  rig.robot(kRobot);
  rig.op(kOperator, kRobot);  // no pong yet: its clock is not synced
  rig.deliver(kOperator, protocol::Drive{CommandSource::teleop, true, 300, 0.5f, 0, 0, 1, 777});
  EXPECT_TRUE(rig.take().empty());
  EXPECT_EQ(rig.relay.counters().unsynced_drives, 1u);
  // A Stop or an e-stop is always safe to forward; its age is unknown, so it is stamped with now.
  rig.deliver(kOperator, protocol::Stop{CommandSource::pickup, 0, 5, 777});
  rig.deliver(kOperator, protocol::EStop{0, 777});
  EXPECT_EQ(rig.take(), (std::vector<Outgoing>{{kRobot, protocol::Stop{CommandSource::teleop, 0, 5, rig.now}},
                                               {kRobot, protocol::EStop{0, rig.now}}}));
}

TEST(Relay, ARobotsTelemetryAndEventsGoToItsOperatorsOnly) {
  RelayRig rig = registered_rig();
  protocol::Telemetry tel;
  tel.robot_time_us = 5;
  rig.deliver(kRobot, tel);
  rig.deliver(kRobot, protocol::Event{EventCode::robot_fell, "fell"});
  EXPECT_EQ(rig.take(), (std::vector<Outgoing>{{kOperator, tel},
                                               {kSecondOperator, tel},
                                               {kOperator, protocol::Event{EventCode::robot_fell, "fell"}},
                                               {kSecondOperator, protocol::Event{EventCode::robot_fell, "fell"}}}));
  EXPECT_EQ(rig.relay.counters().relayed_to_operator, 4u);
}

TEST(Relay, OperatorsSendOnlyCommandsAndACommandForARobotWithoutSessionIsCounted) {
  RelayRig rig;
  rig.op(kOperator, kRobot);  // robot 10 has a key but no session
  rig.sync(kOperator, kOperatorAheadUs);
  rig.deliver(kOperator, protocol::Arm{protocol::ArmActionKind::clap, 3});
  rig.deliver(kOperator, protocol::Telemetry{});  // not an operator's to send: ignored
  rig.deliver(kOperator, start_request(1));       // nothing to start without the robot
  EXPECT_TRUE(rig.take().empty());
  EXPECT_EQ(rig.relay.counters().no_robot, 1u);  // the Arm
  EXPECT_EQ(rig.relay.counters().pickups_started, 0u);
}

TEST(Relay, OneOperatorsTrafficChangesNothingForAnotherRobotsRoute) {
  // The same traffic for robot 10 through two relays; in one, operator 102 (robot 11) also floods
  // it with drives, datagrams an operator has no business sending, mode requests and e-stops, and
  // tries to take robot 10 over.
  RelayRig quiet = registered_rig(AccessList::parse("allow 100 10\nallow 101 10\nallow 102 11\n", "acl"));
  RelayRig noisy = registered_rig(AccessList::parse("allow 100 10\nallow 101 10\nallow 102 11\n", "acl"));
  EXPECT_EQ(noisy.hello(kOtherOperator, PeerRole::operator_console, kRobot), protocol::HelloResult::not_allowed);
  noisy.out.clear();
  for (int k = 0; k < 200; ++k) {
    quiet.now = noisy.now = quiet.now + 5'000;
    for (int burst = 0; burst < 5; ++burst) {
      noisy.deliver(kOtherOperator, protocol::Drive{CommandSource::pickup, true, 60000, 9.0f, 9.0f, 9.0f, 1, -1});
      noisy.deliver(kOtherOperator, protocol::Telemetry{});
      noisy.deliver(kOtherOperator, start_request(static_cast<std::uint64_t>(k)));
      noisy.deliver(kOtherOperator, protocol::EStop{0, 0});
    }
    noisy.out.clear();
    const protocol::Drive drive{CommandSource::teleop, true, 300, 0.3f, 0, 0, static_cast<std::uint64_t>(k),
                                quiet.now + kOperatorAheadUs - 2'000};
    quiet.deliver(kOperator, drive);
    noisy.deliver(kOperator, drive);
    protocol::Telemetry tel;
    tel.robot_time_us = quiet.now + kRobotBehindUs;
    quiet.deliver(kRobot, tel);
    noisy.deliver(kRobot, tel);
    ASSERT_EQ(quiet.take(), noisy.take()) << "period " << k;
  }
  EXPECT_EQ(quiet.relay.export_robot(kRobot).route.operators.size(), 2u);
  EXPECT_EQ(noisy.relay.export_robot(kRobot).route.operators.size(), 2u);
  EXPECT_FALSE(noisy.relay.export_robot(kRobot).pickup.active());
}

TEST(Relay, CopiesOfOneStartRequestStartOnePickupAndTheFirstGoesOutInCopies) {
  RelayRig rig = registered_rig();
  for (int copy = 0; copy < 3; ++copy) rig.deliver(kOperator, start_request(7));
  const auto sent = rig.take();
  EXPECT_EQ(rig.relay.counters().pickups_started, 1u);
  // The first copy goes out stop_copies (3) times, each later copy once: 3 + 1 + 1.
  EXPECT_EQ(all_of<protocol::Mode>(sent, kRobot), std::vector<protocol::Mode>(5, start_request(7)));
  const auto events = all_of<protocol::Event>(sent, kOperator);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].code, EventCode::pickup_started);
  EXPECT_EQ(all_of<protocol::Event>(sent, kSecondOperator).size(), 1u);  // every operator of the robot
  EXPECT_TRUE(all_of<protocol::Event>(sent, kOtherOperator).empty());
  // A new request (another origin_seq) restarts it.
  rig.deliver(kOperator, start_request(8));
  EXPECT_EQ(rig.relay.counters().pickups_started, 2u);
}

TEST(Relay, ACancelEndsThePickupWithStopsAndIsForwarded) {
  RelayRig rig = registered_rig();
  rig.deliver(kOperator, start_request(1));
  rig.take();
  rig.deliver(kOperator, cancel_request(2));
  const auto sent = rig.take();
  EXPECT_EQ(rig.relay.counters().pickups_cancelled, 1u);
  // To the robot: three pickup Stops and the session's cancel (pickup sequence 1), then the request.
  const auto stops = all_of<protocol::Stop>(sent, kRobot);
  ASSERT_EQ(stops.size(), 3u);
  EXPECT_EQ(stops[0], (protocol::Stop{CommandSource::pickup, 0, 1, rig.now}));
  EXPECT_EQ(all_of<protocol::Mode>(sent, kRobot),
            (std::vector<protocol::Mode>{protocol::Mode{protocol::ModeKind::cancel_pickup, -1, 1}, cancel_request(2)}));
  EXPECT_EQ(all_of<protocol::Event>(sent, kOperator),
            (std::vector<protocol::Event>{{EventCode::info, "pickup ended: cancelled by the operator"}}));
  // With nothing running a cancel is only forwarded.
  rig.deliver(kOperator, cancel_request(3));
  EXPECT_EQ(rig.take(), (std::vector<Outgoing>{{kRobot, cancel_request(3)}}));
  EXPECT_EQ(rig.relay.counters().pickups_cancelled, 1u);
}

TEST(Relay, AnEStopEndsThePickupBeforeItIsForwarded) {
  RelayRig rig = registered_rig();
  rig.deliver(kOperator, start_request(1));
  rig.take();
  rig.deliver(kOperator, protocol::EStop{0, rig.now + kOperatorAheadUs});
  const auto sent = rig.take();
  ASSERT_GE(sent.size(), 5u);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::holds_alternative<protocol::Stop>(sent[static_cast<std::size_t>(i)].message));
  EXPECT_TRUE(std::holds_alternative<protocol::Mode>(sent[3].message));
  std::vector<Outgoing> to_robot;
  for (const auto& o : sent) {
    if (o.peer_id == kRobot) to_robot.push_back(o);
  }
  EXPECT_EQ(to_robot.back(), (Outgoing{kRobot, protocol::EStop{0, rig.now}}));  // last, on the server clock
  EXPECT_EQ(all_of<protocol::Event>(sent, kOperator),
            (std::vector<protocol::Event>{{EventCode::pickup_failed, "pickup ended: e-stop"}}));
  EXPECT_FALSE(rig.relay.export_robot(kRobot).pickup.active());
}

TEST(Relay, TheRobotsOperatorDroveEventEndsThePickupAndIsForwarded) {
  RelayRig rig = registered_rig();
  rig.deliver(kOperator, start_request(1));
  rig.take();
  const protocol::Event drove{EventCode::pickup_cancelled_by_operator, "teleop took over"};
  rig.deliver(kRobot, drove);
  EXPECT_EQ(rig.take(), (std::vector<Outgoing>{{kOperator, drove}, {kSecondOperator, drove}}));  // nothing to the robot
  EXPECT_EQ(rig.relay.counters().pickups_cancelled, 1u);
  EXPECT_FALSE(rig.relay.export_robot(kRobot).pickup.active());
}

TEST(Relay, ASilentOperatorsRobotIsStoppedAndASilentRobotsPickupEnds) {
  RelayRig rig = registered_rig();
  rig.deliver(kOperator, start_request(1));
  rig.deliver(kOtherOperator, protocol::Stop{CommandSource::teleop, 0, 1, rig.now + kOperatorAheadUs});  // 102 drove robot 11
  rig.take();
  // Robot 10 and operator 102 stay silent; the others are heard just before the 3 s timeout ends.
  rig.now += 2'900'000;
  for (std::uint32_t id : {kOperator, kSecondOperator, kOtherRobot}) rig.deliver(id, protocol::Ping{1});
  rig.take();
  rig.now += 200'000;  // 3.1 s after the last word of robot 10 and operator 102
  rig.relay.on_service_tick(rig.now, rig.out);
  const auto sent = rig.take();
  EXPECT_EQ(all_of<protocol::Stop>(sent, kOtherRobot),
            (std::vector<protocol::Stop>{{CommandSource::teleop, 0, 0, rig.now}}));
  EXPECT_EQ(all_of<protocol::Event>(sent, kOperator),
            (std::vector<protocol::Event>{{EventCode::session_expired, "robot session expired"}}));
  EXPECT_EQ(rig.relay.counters().sessions_expired, 2u);
  EXPECT_FALSE(rig.relay.export_robot(kRobot).pickup.active());
  EXPECT_EQ(rig.relay.sessions().size(), 3u);
}

TEST(Relay, AnOperatorThatNeverDroveExpiresWithoutStoppingItsRobot) {
  // Operator 100 starts a pickup of robot 10 and goes silent; it never sent a drive or a stop, so its
  // expiry must not send the teleop stop that would cancel the pickup on the edge.
  RelayRig rig = registered_rig();
  rig.deliver(kOperator, start_request(1));
  rig.take();
  rig.now += 2'900'000;
  for (std::uint32_t id : {kRobot, kOtherRobot, kSecondOperator, kOtherOperator}) rig.deliver(id, protocol::Ping{1});
  rig.take();
  rig.now += 200'000;  // 3.1 s after operator 100's last word, 0.2 s after everyone else's
  rig.relay.on_service_tick(rig.now, rig.out);
  EXPECT_EQ(rig.out.forgotten, std::vector<std::uint32_t>{kOperator});
  EXPECT_TRUE(all_of<protocol::Stop>(rig.take(), kRobot).empty());
  EXPECT_TRUE(rig.relay.export_robot(kRobot).pickup.active());
}

TEST(Relay, ExpiredSessionsAreForgottenAndLogged) {
  RelayRig rig;
  rig.robot(kRobot);
  rig.now += 3'000'001;
  rig.relay.on_service_tick(rig.now, rig.out);
  EXPECT_EQ(rig.out.forgotten, std::vector<std::uint32_t>{kRobot});
  EXPECT_EQ(rig.out.log, std::vector<std::string>{"robot 10 expired after 3000 ms of silence"});
}

TEST(Relay, DetectionsGoToTheOperatorsAndFeedThePickupOnlyOnceTheRobotsClockIsSynced) {
  RelayRig rig;
  rig.robot(kRobot);
  rig.op(kOperator, kRobot);
  rig.op(kSecondOperator, kRobot);
  rig.sync(kOperator, kOperatorAheadUs);
  rig.deliver(kOperator, start_request(1));
  rig.take();
  // The robot's clock is not synced: the capture time cannot be placed, so it is now, and the
  // controller is not fed (features_accepted counts what its step took in).
  const std::int64_t capture = rig.now + kRobotBehindUs - 80'000;
  DetectionUse use = rig.relay.on_detection(kRobot, detection(3, capture, {square_tag(7, 300, 240, 100)}), rig.now, rig.out);
  EXPECT_TRUE(use.pickup_active);
  EXPECT_EQ(use.features.capture_us, rig.now);
  const auto sent = rig.take();
  ASSERT_EQ(sent.size(), 2u);  // both operators
  EXPECT_EQ(std::get<protocol::Detections>(sent[0].message).frame_id, 3u);
  EXPECT_EQ(std::get<protocol::Detections>(sent[1].message).capture_time_us, capture);  // the robot's clock
  EXPECT_EQ(rig.relay.counters().detections_sent, 1u);
  rig.relay.on_cloud_tick(rig.now, rig.out);
  EXPECT_EQ(rig.relay.export_robot(kRobot).pickup.controller().counters().features_accepted, 0u);
  // Synced (0.5 s behind): 80 ms before now on the server's clock, and fed.
  rig.sync(kRobot, kRobotBehindUs);
  rig.now += 200'000;
  use = rig.relay.on_detection(kRobot, detection(4, rig.now + kRobotBehindUs - 80'000, {square_tag(7, 300, 240, 100)}),
                               rig.now, rig.out);
  EXPECT_EQ(use.features.capture_us, rig.now - 80'000);
  rig.relay.on_cloud_tick(rig.now, rig.out);
  EXPECT_EQ(rig.relay.export_robot(kRobot).pickup.controller().counters().features_accepted, 1u);
}

TEST(Relay, ACompletePickupIsCountedWithItsTime) {
  RelayRig rig = registered_rig();
  rig.deliver(kOperator, start_request(1));
  rig.take();
  const std::int64_t started = rig.now;
  protocol::Telemetry tel;
  tel.height_m = 0.5;
  std::int64_t done_at = 0;
  for (int k = 0; k < 30 && rig.relay.counters().pickups_done == 0; ++k) {
    rig.now += 200'000;
    tel.robot_time_us = rig.now + kRobotBehindUs;
    if (rig.relay.export_robot(kRobot).pickup.controller().status().phase == ibvs::Phase::grasp) {
      tel.arm_phase = protocol::ArmPhase::holding;
      tel.box_grasped = true;
      done_at = rig.now;
    }
    rig.deliver(kRobot, tel);
    rig.relay.on_detection(kRobot, detection(static_cast<std::uint32_t>(k), tel.robot_time_us - 100'000,
                                             {square_tag(7, 319.5f, 239.5f, 192)}),
                           rig.now, rig.out);
    const auto& steps = rig.relay.on_cloud_tick(rig.now, rig.out);
    ASSERT_EQ(steps.size(), 1u);
    EXPECT_EQ(steps[0].robot_id, kRobot);
    EXPECT_EQ(steps[0].clock_offset_us, kRobotBehindUs);
    rig.take();
  }
  EXPECT_EQ(rig.relay.counters().pickups_done, 1u);
  ASSERT_EQ(rig.relay.pickup_times_s().values().size(), 1u);
  EXPECT_DOUBLE_EQ(rig.relay.pickup_times_s().values()[0], static_cast<double>(done_at - started) * 1e-6);
}

}  // namespace
}  // namespace fogbot::server
