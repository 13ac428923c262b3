// PickupSession: the cloud's side of one robot's pickup around the IBVS controller. A static robot
// with the tag straight ahead at the grasp spot (PickupConfig's 192 px target, image centre) reaches
// the grasp phase within a few steps; the tests then play the robot's telemetry by hand.
#include "server/pickup_session.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <variant>

#include <gtest/gtest.h>

namespace fogbot::server {
namespace {

using protocol::ArmActionKind;
using protocol::ArmPhase;
using protocol::CommandSource;
using protocol::EventCode;

constexpr std::uint32_t kRobot = 10;
constexpr std::int64_t kPeriodUs = 200'000;  // 5 Hz
constexpr std::uint64_t kFirstArmId = (std::uint64_t{kRobot} << 32) | 1;  // robot id high, request 1 low

template <typename M>
std::vector<M> all_of(const std::vector<protocol::Message>& messages) {
  std::vector<M> out;
  for (const auto& m : messages) {
    if (const auto* x = std::get_if<M>(&m)) out.push_back(*x);
  }
  return out;
}

struct Rig {
  explicit Rig(PickupSessionConfig config = PickupSessionConfig{}) : session(kRobot, config) {
    session.on_round_trip(0);
  }
  /// One period: odometry at the origin, a frame of the tag captured 100 ms ago, a step.
  PickupStep period(double u = 319.5, double v = 239.5, double size = 192, ArmPhase arms = ArmPhase::idle,
                    bool grasped = false) {
    telemetry(arms, grasped);
    session.on_features(ibvs::Features{true, u, v, size, 7, now - 100'000, std::nullopt});
    out.clear();
    const PickupStep step = session.step(now, 40'000, out);
    now += kPeriodUs;
    return step;
  }
  void telemetry(ArmPhase arms, bool grasped = false) {
    protocol::Telemetry tel;
    tel.arm_phase = arms;
    tel.box_grasped = grasped;
    tel.height_m = 0.5;
    session.on_telemetry(tel, now, now);
  }
  void start(std::uint64_t pickup_id = 1) {
    out.clear();
    session.start(now, pickup_id, -1, out);
  }
  /// Steps until the controller commits to the grasp; the output is that step's.
  void reach_grasp() {
    for (int k = 0; k < 15 && session.controller().status().phase != ibvs::Phase::grasp; ++k) period();
    ASSERT_EQ(session.controller().status().phase, ibvs::Phase::grasp);
  }
  PickupSession session;
  PickupOutput out;
  std::int64_t now = 1'000'000;
};

TEST(PickupSessionConfig, BadValuesAreRefusedByName) {
  auto refused = [](auto mutate, const std::string& field) {
    PickupSessionConfig c;
    mutate(c);
    try {
      PickupSession session(kRobot, c);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  refused([](PickupSessionConfig& c) { c.pickup_ttl_ms = 49; }, "pickup_ttl_ms");
  refused([](PickupSessionConfig& c) { c.stop_copies = 0; }, "stop_copies");
  refused([](PickupSessionConfig& c) { c.stop_copies = 11; }, "stop_copies");
  refused([](PickupSessionConfig& c) { c.final_status_repeat_us = -1; }, "final_status_repeat_us");
  refused([](PickupSessionConfig& c) { c.controller.rate_hz = 0.4; }, "rate_hz");
  refused([](PickupSessionConfig& c) { c.controller.rate_hz = 51; }, "rate_hz");
  refused([](PickupSessionConfig& c) { c.controller.dwell_steps = 0; }, "dwell_steps");  // the controller's own
  EXPECT_NO_THROW(PickupSession(kRobot, PickupSessionConfig{}));
}

TEST(PickupSession, EveryStatusNamesTheStartItAnswersAndTheRepeatedOutcomeKeepsTheOldOne) {
  Rig rig;
  const auto statuses = [&] { return all_of<protocol::PickupStatus>(rig.out.to_operators); };
  rig.start(101);
  rig.period();
  ASSERT_EQ(statuses().size(), 1u);
  EXPECT_EQ(statuses()[0].pickup_id, 101u);
  rig.reach_grasp();
  rig.period(319.5, 239.5, 192, ArmPhase::holding, true);  // success: the final status
  ASSERT_FALSE(rig.session.active());
  ASSERT_EQ(statuses().size(), 1u);
  EXPECT_EQ(statuses()[0].phase, protocol::PickupPhase::done);
  EXPECT_EQ(statuses()[0].pickup_id, 101u);
  rig.period();  // idle: the outcome repeated, still under the first start's id
  ASSERT_EQ(statuses().size(), 1u);
  EXPECT_EQ(statuses()[0].pickup_id, 101u);
  rig.start(202);  // a new start: its statuses carry its own id, and the old outcome stops
  rig.period();
  ASSERT_EQ(statuses().size(), 1u);
  EXPECT_NE(statuses()[0].phase, protocol::PickupPhase::done);
  EXPECT_EQ(statuses()[0].pickup_id, 202u);
  EXPECT_EQ(rig.session.checkpoint().pickup_id, 202u);
}

TEST(PickupSession, AStartNamingATagFollowsThatTagOnlyAndTheNextStartChoosesAgain) {
  // `pickup start 3`: the rig's frames show tag 7, which this pickup refuses; its statuses name tag 3
  // and it never leaves the wait for its tag. A later start without a name takes tag 7.
  Rig rig;
  rig.out.clear();
  rig.session.start(rig.now, 301, 3, rig.out);
  EXPECT_EQ(rig.session.target_tag_id(), 3);
  ASSERT_FALSE(rig.out.log.empty());
  EXPECT_NE(rig.out.log[0].find("(tag 3)"), std::string::npos) << rig.out.log[0];
  for (int k = 0; k < 3; ++k) rig.period();
  const auto statuses = all_of<protocol::PickupStatus>(rig.out.to_operators);
  ASSERT_EQ(statuses.size(), 1u);
  EXPECT_EQ(statuses[0].tag_id, 3);
  EXPECT_EQ(statuses[0].pickup_id, 301u);
  EXPECT_EQ(rig.session.controller().counters().features_other_tag, 3u);
  EXPECT_EQ(rig.session.controller().counters().features_accepted, 0u);
  rig.start(302);
  EXPECT_EQ(rig.session.target_tag_id(), -1);
  rig.period();
  EXPECT_EQ(rig.session.target_tag_id(), 7);
}

TEST(PickupSession, IdleSendsNothingAndStartTellsTheOperators) {
  Rig rig;
  EXPECT_FALSE(rig.period().stepped);
  EXPECT_TRUE(rig.out.to_robot.empty());
  EXPECT_TRUE(rig.out.to_operators.empty());
  rig.start();
  EXPECT_TRUE(rig.session.active());
  ASSERT_EQ(rig.out.to_operators.size(), 1u);
  EXPECT_EQ(std::get<protocol::Event>(rig.out.to_operators[0]).code, EventCode::pickup_started);
  EXPECT_EQ(rig.out.log, std::vector<std::string>{"pickup started for robot 10 (the largest tag in view)"});
}

TEST(PickupSession, EachStepIsAPickupSourceDriveAndAStatus) {
  Rig rig;
  rig.start();
  const std::int64_t t = rig.now;
  const PickupStep first = rig.period(379.5, 239.5, 96);  // far and to the right: phase 1
  ASSERT_TRUE(first.stepped);
  const auto drives = all_of<protocol::Drive>(rig.out.to_robot);
  ASSERT_EQ(drives.size(), 1u);
  EXPECT_EQ(drives[0].source, CommandSource::pickup);
  EXPECT_TRUE(drives[0].deadman);
  EXPECT_EQ(drives[0].ttl_ms, 600);
  EXPECT_EQ(drives[0].origin_seq, 1u);
  EXPECT_EQ(drives[0].origin_time_us, t);
  EXPECT_EQ(drives[0].linear_mps, first.command.linear_mps);
  EXPECT_EQ(drives[0].yaw_rate_radps, first.command.yaw_rate_radps);
  const auto statuses = all_of<protocol::PickupStatus>(rig.out.to_operators);
  ASSERT_EQ(statuses.size(), 1u);
  EXPECT_EQ(statuses[0].phase, protocol::PickupPhase::approach);
  EXPECT_FLOAT_EQ(statuses[0].round_trip_ms, 40.0f);  // the 40 000 us the step was given
  EXPECT_FLOAT_EQ(statuses[0].target_size_px, 192.0f);
  rig.period(379.5, 239.5, 96);
  EXPECT_EQ(all_of<protocol::Drive>(rig.out.to_robot).at(0).origin_seq, 2u);  // one sequence per step
}

TEST(PickupSession, EndSendsStopCopiesAndACancelModeThenTellsTheOperators) {
  Rig rig;
  rig.start(31);
  rig.period();  // Drive seq 1
  rig.out.clear();
  EXPECT_TRUE(rig.session.end(rig.now, "cancelled by the operator", EventCode::info, rig.out));
  EXPECT_FALSE(rig.session.active());
  // Three Stops of the pickup source (copies 0, 1, 2) with the next sequence (2), then the cancel.
  ASSERT_EQ(rig.out.to_robot.size(), 4u);
  for (std::uint8_t i = 0; i < 3; ++i) {
    EXPECT_EQ(std::get<protocol::Stop>(rig.out.to_robot[i]), (protocol::Stop{CommandSource::pickup, i, 2, rig.now}));
  }
  EXPECT_EQ(std::get<protocol::Mode>(rig.out.to_robot[3]), (protocol::Mode{protocol::ModeKind::cancel_pickup, -1, 2}));
  // The operators: this pickup's final status (idle: ended without an outcome, the cause as its
  // reason), then the event.
  ASSERT_EQ(rig.out.to_operators.size(), 2u);
  const auto final_status = std::get<protocol::PickupStatus>(rig.out.to_operators[0]);
  EXPECT_EQ(final_status.phase, protocol::PickupPhase::idle);
  EXPECT_EQ(final_status.pickup_id, 31u);
  EXPECT_EQ(final_status.reason, "cancelled by the operator");
  EXPECT_EQ(std::get<protocol::Event>(rig.out.to_operators[1]),
            (protocol::Event{EventCode::info, "pickup ended: cancelled by the operator"}));
  // Nothing active: nothing more to end, and the next steps only repeat the final status, for
  // final_status_repeat_us (2 s: 10 periods).
  rig.out.clear();
  EXPECT_FALSE(rig.session.end(rig.now, "again", EventCode::info, rig.out));
  EXPECT_TRUE(rig.out.to_robot.empty() && rig.out.to_operators.empty());
  int repeats = 0;
  for (int k = 0; k < 15; ++k) {
    EXPECT_FALSE(rig.period().stepped);
    EXPECT_TRUE(rig.out.to_robot.empty());
    for (const auto& status : all_of<protocol::PickupStatus>(rig.out.to_operators)) {
      EXPECT_EQ(status, final_status);
      ++repeats;
    }
  }
  EXPECT_EQ(repeats, 10);
}

TEST(PickupSession, AnEStopEndsThePickupWithAFailedFinalStatusOfIt) {
  Rig rig;
  rig.start(32);
  rig.period();
  rig.out.clear();
  EXPECT_TRUE(rig.session.end(rig.now, "e-stop", EventCode::pickup_failed, rig.out));
  const auto statuses = all_of<protocol::PickupStatus>(rig.out.to_operators);
  ASSERT_EQ(statuses.size(), 1u);
  EXPECT_EQ(statuses[0].phase, protocol::PickupPhase::failed);
  EXPECT_EQ(statuses[0].pickup_id, 32u);
  EXPECT_EQ(statuses[0].reason, "e-stop");
}

TEST(PickupSession, ATagNeverFoundEndsThePickupSayingHowLongItWasSearchedFor) {
  // No tag in any frame: 2.1 s waiting, then the scan (the rig's robot does not turn, so each stage
  // ends on time: 25.13 s a turn, 5.71 s the reverse): failed after about 58 s, by the reason.
  Rig rig;
  rig.start();
  PickupStep step;
  for (int k = 0; k < 400 && step.ended == PickupEnd::none; ++k) {
    rig.telemetry(ArmPhase::idle);
    rig.session.on_features(ibvs::Features{false, 0, 0, 0, -1, rig.now - 100'000, std::nullopt});
    rig.out.clear();
    step = rig.session.step(rig.now, 40'000, rig.out);
    rig.now += kPeriodUs;
  }
  ASSERT_EQ(step.ended, PickupEnd::failed);
  EXPECT_EQ(step.status.reason_code, ibvs::Reason::tag_not_found);
  const auto statuses = all_of<protocol::PickupStatus>(rig.out.to_operators);
  ASSERT_EQ(statuses.size(), 1u);
  EXPECT_EQ(statuses[0].phase, protocol::PickupPhase::failed);
  EXPECT_EQ(statuses[0].reason, "no tag found after 58 s");
  const auto events = all_of<protocol::Event>(rig.out.to_operators);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0], (protocol::Event{EventCode::pickup_failed, "pickup ended: no tag found after 58 s"}));
  // A checkpoint of the ended session restores the same text.
  PickupSession other(kRobot, PickupSessionConfig{});
  other.restore(rig.session.checkpoint());
  PickupOutput out;
  other.step(rig.now, 0, out);
  const auto repeated = all_of<protocol::PickupStatus>(out.to_operators);
  ASSERT_EQ(repeated.size(), 1u);
  EXPECT_EQ(repeated[0].reason, "no tag found after 58 s");
}

TEST(PickupSession, OperatorDroveAndRobotGoneStopTheControllerWithoutSendingToTheRobot) {
  Rig rig;
  rig.start();
  rig.period();
  rig.out.clear();
  EXPECT_TRUE(rig.session.on_operator_drove(rig.now, rig.out));
  EXPECT_FALSE(rig.session.active());
  EXPECT_EQ(rig.session.controller().status().phase, ibvs::Phase::idle);
  EXPECT_TRUE(rig.out.to_robot.empty());  // the edge dropped the pickup source itself
  EXPECT_EQ(rig.out.log, std::vector<std::string>{"pickup of robot 10 cancelled: the operator drove"});
  EXPECT_FALSE(rig.session.on_operator_drove(rig.now, rig.out));

  rig.start();
  EXPECT_TRUE(rig.session.on_robot_gone(rig.now));
  EXPECT_FALSE(rig.session.active());
  EXPECT_FALSE(rig.session.on_robot_gone(rig.now));
}

TEST(PickupSession, GraspIsRequestedInCopiesThenRepeatedUntilTheArmsMove) {
  Rig rig;
  rig.start();
  rig.reach_grasp();
  // The committing step: stop_copies (3) grasp requests, one id.
  auto arms = all_of<protocol::Arm>(rig.out.to_robot);
  ASSERT_EQ(arms.size(), 3u);
  for (const auto& a : arms) EXPECT_EQ(a, (protocol::Arm{ArmActionKind::grasp, kFirstArmId}));
  EXPECT_NE(std::find(rig.out.log.begin(), rig.out.log.end(), "robot 10: grasp"), rig.out.log.end());
  // Telemetry still shows idle arms: the request is repeated once a step, with the same id.
  rig.period();
  EXPECT_EQ(all_of<protocol::Arm>(rig.out.to_robot), (std::vector<protocol::Arm>{{ArmActionKind::grasp, kFirstArmId}}));
  // The arms are reaching: no more requests.
  rig.period(319.5, 239.5, 192, ArmPhase::moving);
  EXPECT_TRUE(all_of<protocol::Arm>(rig.out.to_robot).empty());
  rig.period(319.5, 239.5, 192, ArmPhase::closing);
  EXPECT_TRUE(all_of<protocol::Arm>(rig.out.to_robot).empty());
  EXPECT_EQ(rig.session.controller().status().phase, ibvs::Phase::grasp);
}

TEST(PickupSession, HoldingTheBoxIsSuccessWithStopsAndTheFinalStatusRepeatedForTwoSeconds) {
  Rig rig;
  rig.start();
  const std::int64_t started = rig.now;
  rig.reach_grasp();
  rig.period(319.5, 239.5, 192, ArmPhase::lifting);
  const std::int64_t t_done = rig.now;
  const PickupStep done = rig.period(319.5, 239.5, 192, ArmPhase::holding, true);
  EXPECT_EQ(done.ended, PickupEnd::done);
  EXPECT_EQ(done.status.phase, ibvs::Phase::done);
  EXPECT_DOUBLE_EQ(done.duration_s, static_cast<double>(t_done - started) * 1e-6);
  EXPECT_FALSE(rig.session.active());
  // No Drive at the end (the controller is done), three pickup Stops, no cancel Mode.
  EXPECT_TRUE(all_of<protocol::Drive>(rig.out.to_robot).empty());
  EXPECT_EQ(all_of<protocol::Stop>(rig.out.to_robot).size(), 3u);
  EXPECT_TRUE(all_of<protocol::Mode>(rig.out.to_robot).empty());
  const auto events = all_of<protocol::Event>(rig.out.to_operators);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0], (protocol::Event{EventCode::pickup_succeeded, "box grasped"}));
  const auto final_status = all_of<protocol::PickupStatus>(rig.out.to_operators).at(0);
  EXPECT_EQ(final_status.phase, protocol::PickupPhase::done);
  // Steps at t_done + 0.2 s ... + 1.8 s repeat it (9 steps); the one at + 2.0 s does not (2 s elapsed).
  for (int k = 1; k <= 9; ++k) {
    EXPECT_FALSE(rig.period().stepped);
    EXPECT_EQ(rig.out.to_operators, (std::vector<protocol::Message>{final_status})) << "step " << k;
    EXPECT_TRUE(rig.out.to_robot.empty());
  }
  rig.period();
  EXPECT_TRUE(rig.out.to_operators.empty());
}

PickupSessionConfig without_retries() {
  PickupSessionConfig config;
  config.controller.max_retries = 0;
  return config;
}

// Starts, reaches the grasp, closes the hands, and has the arms report a failed grasp.
PickupStep fail_the_grasp(Rig& rig) {
  rig.start();
  rig.reach_grasp();
  rig.period(319.5, 239.5, 192, ArmPhase::closing);
  return rig.period(319.5, 239.5, 192, ArmPhase::failed);
}

TEST(PickupSession, AFailedGraspWithoutRetriesLeftEndsThePickupAsFailed) {
  Rig rig(without_retries());
  const PickupStep failed = fail_the_grasp(rig);
  EXPECT_EQ(failed.ended, PickupEnd::failed);
  EXPECT_FALSE(rig.session.active());
  EXPECT_EQ(all_of<protocol::Stop>(rig.out.to_robot).size(), 3u);
  EXPECT_EQ(all_of<protocol::Mode>(rig.out.to_robot).size(), 1u);
  const auto events = all_of<protocol::Event>(rig.out.to_operators);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].code, EventCode::pickup_failed);
  EXPECT_EQ(events[0].text, std::string("pickup ended: ") + failed.status.reason);
  // The failed status is the one repeated.
  rig.period();
  EXPECT_EQ(std::get<protocol::PickupStatus>(rig.out.to_operators.at(0)).phase, protocol::PickupPhase::failed);
}

TEST(PickupSession, ABoxMovedDuringTheGraspReleasesTheArmsWithANewId) {
  Rig rig;
  rig.start();
  rig.reach_grasp();
  // The box pulled 40 px sideways (> 2 tolerances of 10 px) on two frames after the commit: back off.
  rig.now += kPeriodUs;
  rig.period(359.5);
  const PickupStep backing = rig.period(359.5);
  ASSERT_TRUE(backing.command.abort_grasp);
  const auto arms = all_of<protocol::Arm>(rig.out.to_robot);
  ASSERT_EQ(arms.size(), 3u);
  for (const auto& a : arms) EXPECT_EQ(a, (protocol::Arm{ArmActionKind::release, kFirstArmId + 1}));
  // Released once: later steps of the back-off send no more.
  rig.period(359.5);
  EXPECT_TRUE(all_of<protocol::Arm>(rig.out.to_robot).empty());
}

TEST(PickupSession, ARestartForgetsTheEarlierOutcome) {
  Rig rig(without_retries());
  ASSERT_EQ(fail_the_grasp(rig).ended, PickupEnd::failed);
  rig.start();  // within the 2 s of repetition
  EXPECT_TRUE(rig.session.active());
  const PickupStep step = rig.period();
  EXPECT_TRUE(step.stepped);
  const auto statuses = all_of<protocol::PickupStatus>(rig.out.to_operators);
  ASSERT_EQ(statuses.size(), 1u);  // this run's status, not the failed one as well
  EXPECT_NE(statuses[0].phase, protocol::PickupPhase::failed);
}

TEST(PickupSession, IsACopyableValueThatContinuesLikeTheOriginal) {
  Rig rig;
  rig.start();
  rig.period(379.5, 239.5, 96);
  rig.period(369.5, 239.5, 110);
  Rig copy = rig;  // the session, its controller and the rig's clock
  for (int k = 0; k < 20; ++k) {
    const double u = 359.5 - 2.0 * k, size = 120.0 + 4.0 * k;
    const PickupStep a = rig.period(u, 239.5, size), b = copy.period(u, 239.5, size);
    EXPECT_EQ(a.command.linear_mps, b.command.linear_mps) << k;
    EXPECT_EQ(a.command.yaw_rate_radps, b.command.yaw_rate_radps) << k;
    EXPECT_EQ(rig.out.to_robot, copy.out.to_robot) << k;
    EXPECT_EQ(rig.out.to_operators, copy.out.to_operators) << k;
  }
}

}  // namespace
}  // namespace fogbot::server
