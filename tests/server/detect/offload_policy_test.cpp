// OffloadGate and OffloadSchedule: when a node hands frames to workers, and the order of a robot's
// frames, its search state and its deadlines. Time is injected; nothing sleeps.
#include "server/detect/offload_policy.hpp"

#include <gtest/gtest.h>

namespace fogbot::server::detect {
namespace {

constexpr std::uint32_t kRobot = 10, kOther = 11;
constexpr std::int64_t kMs = 1000;

OffloadConfig config(OffloadMode mode) {
  OffloadConfig c;
  c.mode = mode;
  return c;
}

Frame frame(std::uint32_t id) { return Frame{id, static_cast<std::int64_t>(id) * 33 * kMs, {1, 2, 3}}; }

vision::TrackingState state(int frames_since_full) {
  vision::TrackingState s;
  s.frames_since_full = frames_since_full;
  return s;
}

DetectReply answer(const FrameStep& step, int frames_since_full) {
  DetectReply r;
  r.node_id = 1;
  r.job_id = step.job_id;
  r.robot_id = step.robot_id;
  r.tracking = state(frames_since_full);
  return r;
}

TEST(OffloadConfig, RefusesValuesOutOfRangeByName) {
  OffloadConfig c;
  c.deadline_us = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = OffloadConfig{};
  c.cpu_low_fraction = 0.9;  // not below cpu_high_fraction
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cpu_low_fraction"), std::string::npos);
  }
  c = OffloadConfig{};
  c.initial_in_flight = 300;  // beyond max_in_flight
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = OffloadConfig{};
  c.workers_silent_us = -1;
  EXPECT_THROW(OffloadGate{c}, std::invalid_argument);
  EXPECT_EQ(parse_offload_mode("auto"), OffloadMode::automatic);
  EXPECT_EQ(parse_offload_mode("sometimes"), std::nullopt);
}

TEST(OffloadGate, NeverOffloadsInModeNeverWhateverTheLoad) {
  OffloadGate gate(config(OffloadMode::never));
  gate.on_sample(0, LoadSample{0, 0, 0, 2});
  gate.on_sample(500 * kMs, LoadSample{100, 90, 1.0, 2});  // 90 % dropped, 100 % CPU
  EXPECT_FALSE(gate.offloading(500 * kMs));
  EXPECT_EQ(gate.reason(500 * kMs), GateReason::mode_never);
}

TEST(OffloadGate, OffloadsWhenTheLocalWorkersDropFramesAndComesBackWhenTheCpuIsLowAfterTheHold) {
  OffloadGate gate(config(OffloadMode::automatic));
  gate.on_sample(0, LoadSample{0, 0, 0, 2});
  // Window 1: 100 frames, 4 dropped (4 % <= 5 %), 0.5 s of CPU over 0.5 s on 2 cores (50 % <= 85 %).
  gate.on_sample(500 * kMs, LoadSample{100, 4, 0.5, 2});
  EXPECT_FALSE(gate.offloading(500 * kMs));
  EXPECT_EQ(gate.reason(500 * kMs), GateReason::keeping_up);
  // Window 2: 100 more, 10 dropped: 10 % > 5 %.
  gate.on_sample(1000 * kMs, LoadSample{200, 14, 1.0, 2});
  EXPECT_DOUBLE_EQ(gate.last_drop_fraction(), 0.10);
  EXPECT_TRUE(gate.offloading(1000 * kMs));
  EXPECT_EQ(gate.reason(1000 * kMs), GateReason::behind);
  // Windows during the 5 s hold: CPU 10 % (0.1 s over 0.5 s on 2 cores), yet it holds.
  double cpu = 1.0;
  std::int64_t t = 1000 * kMs;
  for (int i = 0; i < 9; ++i) {
    t += 500 * kMs;
    cpu += 0.1;
    gate.on_sample(t, LoadSample{200, 14, cpu, 2});
    EXPECT_TRUE(gate.offloading(t)) << t;
  }
  EXPECT_NEAR(gate.last_cpu_fraction(), 0.1, 1e-9);
  // t = 5.5 s: 4.5 s held. The next window ends at 6 s, 5 s after the switch: back to local.
  t += 500 * kMs;
  cpu += 0.1;
  gate.on_sample(t, LoadSample{200, 14, cpu, 2});
  EXPECT_FALSE(gate.offloading(t));
  EXPECT_EQ(gate.switches(), 2u);
  // The reason it offloaded is kept after it came back (the report's).
  EXPECT_EQ(gate.reason(t), GateReason::keeping_up);
  EXPECT_EQ(gate.offloaded_behind(), 1u);
  EXPECT_EQ(gate.offloaded_cpu_high(), 0u);
}

TEST(OffloadGate, OffloadsWhenTheCpuIsHighAndStaysWhileItIsNotLow) {
  OffloadGate gate(config(OffloadMode::automatic));
  gate.on_sample(0, LoadSample{0, 0, 0, 2});
  gate.on_sample(500 * kMs, LoadSample{10, 0, 0.9, 2});  // 0.9 s / (0.5 s * 2) = 90 % > 85 %
  EXPECT_EQ(gate.reason(500 * kMs), GateReason::cpu_high);
  EXPECT_EQ(gate.offloaded_cpu_high(), 1u);
  EXPECT_EQ(gate.offloaded_behind(), 0u);
  // After the hold, 60 % is not below 50 %: it stays.
  gate.on_sample(6000 * kMs, LoadSample{10, 0, 0.9 + 6.6, 2});  // 6.6 s over 5.5 s on 2 cores: 60 %
  EXPECT_TRUE(gate.offloading(6000 * kMs));
  EXPECT_EQ(gate.reason(6000 * kMs), GateReason::holding);
  // A window shorter than window_us is not judged.
  gate.on_sample(6100 * kMs, LoadSample{10, 0, 7.5, 2});
  EXPECT_TRUE(gate.offloading(6100 * kMs));
}

TEST(OffloadGate, StopsOffloadingWhileNoWorkerAnswersThenTriesAgain) {
  OffloadGate gate(config(OffloadMode::always));
  EXPECT_TRUE(gate.offloading(0));
  gate.on_answered(100 * kMs);
  // Frames lost while replies flow (within workers_silent_us = 1 s of the last one): overload.
  gate.on_timed_out(400 * kMs);
  gate.on_timed_out(1099 * kMs);
  EXPECT_TRUE(gate.offloading(1099 * kMs));
  // A frame lost 1 s after the last reply: no worker is there, for workers_absent_us = 5 s.
  gate.on_timed_out(1100 * kMs);
  EXPECT_FALSE(gate.offloading(1100 * kMs));
  EXPECT_EQ(gate.reason(1100 * kMs), GateReason::workers_absent);
  EXPECT_FALSE(gate.offloading(6099 * kMs));
  EXPECT_TRUE(gate.offloading(6100 * kMs));
}

TEST(OffloadGate, AFrameLostBeforeAnyReplyMeansNoWorkerYet) {
  OffloadGate gate(config(OffloadMode::always));
  gate.on_timed_out(250 * kMs);
  EXPECT_EQ(gate.reason(250 * kMs), GateReason::workers_absent);
  EXPECT_TRUE(gate.offloading(5250 * kMs));
}

TEST(OffloadSchedule, ModeNeverKeepsEveryFrameLocalWithoutTouchingTheState) {
  OffloadSchedule schedule(config(OffloadMode::never), 1000);
  const FrameStep step = schedule.on_frame(kRobot, frame(1), 0, state(3));
  EXPECT_EQ(step.kind, FrameStep::Kind::local);
  EXPECT_FALSE(step.tracking.has_value());
  EXPECT_EQ(step.frame.frame_id, 1u);
  EXPECT_FALSE(schedule.held_tracking(kRobot).has_value());
}

TEST(OffloadSchedule, TheStateTravelsWithEachFrameAndComesBackWithItsReply) {
  OffloadSchedule schedule(config(OffloadMode::always), 1000);
  const FrameStep a = schedule.on_frame(kRobot, frame(1), 0, state(3));
  ASSERT_EQ(a.kind, FrameStep::Kind::job);
  EXPECT_EQ(a.job_id, 1000u);
  ASSERT_TRUE(a.tracking.has_value());
  EXPECT_EQ(a.tracking->frames_since_full, 3);  // the local worker's state, taken when it was idle
  std::vector<FrameStep> next;
  EXPECT_EQ(schedule.on_reply(answer(a, 4), 20 * kMs, next), ReplyUse::accepted);
  EXPECT_TRUE(next.empty());
  EXPECT_EQ(schedule.held_tracking(kRobot)->frames_since_full, 4);
  // The next frame carries the state the reply brought back, whatever the local worker says now.
  const FrameStep b = schedule.on_frame(kRobot, frame(2), 33 * kMs, state(99));
  ASSERT_EQ(b.kind, FrameStep::Kind::job);
  EXPECT_EQ(b.job_id, 1001u);
  EXPECT_EQ(b.tracking->frames_since_full, 4);
}

TEST(OffloadSchedule, AFrameWaitsForTheBusyLocalWorkerAndGoesOutWithItsStateOnceItIsIdle) {
  OffloadSchedule schedule(config(OffloadMode::always), 1);
  // The local worker is busy (no idle state): the frame is not given to it (a worker behind its robot
  // would never be idle at a frame's arrival), it waits here until the worker has finished.
  EXPECT_EQ(schedule.on_frame(kRobot, frame(1), 0, std::nullopt).kind, FrameStep::Kind::none);
  EXPECT_EQ(schedule.waiting_for_local().count(kRobot), 1u);
  // Still busy at the next frame: the newest waits.
  EXPECT_EQ(schedule.on_frame(kRobot, frame(2), 33 * kMs, std::nullopt).kind, FrameStep::Kind::none);
  EXPECT_EQ(schedule.counts().replaced, 1u);
  // The worker is idle: frame 2 goes out with the state the worker ended with.
  std::vector<FrameStep> steps;
  schedule.on_local_idle(kRobot, state(6), 40 * kMs, steps);
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_EQ(steps[0].kind, FrameStep::Kind::job);
  EXPECT_EQ(steps[0].frame.frame_id, 2u);
  EXPECT_EQ(steps[0].tracking->frames_since_full, 6);
  EXPECT_TRUE(schedule.waiting_for_local().empty());
  EXPECT_EQ(schedule.held_tracking(kRobot)->frames_since_full, 6);
  EXPECT_EQ(schedule.counts().local, 0u);
  EXPECT_EQ(schedule.counts().jobs, 1u);
  EXPECT_EQ(schedule.counts().waited_for_local, 1u);
  // A second idle report has nothing to send.
  steps.clear();
  schedule.on_local_idle(kRobot, state(0), 41 * kMs, steps);
  EXPECT_TRUE(steps.empty());
}

TEST(OffloadSchedule, AWaitingFrameGoesOutAtTheNextFrameWhenTheWorkerIsIdleThen) {
  OffloadSchedule schedule(config(OffloadMode::always), 1);
  EXPECT_EQ(schedule.on_frame(kRobot, frame(1), 0, std::nullopt).kind, FrameStep::Kind::none);
  // The next frame finds the worker idle: it goes out, frame 1 is dropped (the newest wins).
  const FrameStep b = schedule.on_frame(kRobot, frame(2), 33 * kMs, state(3));
  ASSERT_EQ(b.kind, FrameStep::Kind::job);
  EXPECT_EQ(b.frame.frame_id, 2u);
  EXPECT_EQ(b.tracking->frames_since_full, 3);
  EXPECT_EQ(schedule.counts().replaced, 1u);
  EXPECT_TRUE(schedule.waiting_for_local().empty());
}

TEST(OffloadSchedule, AFrameWaitingForTheLocalWorkerGoesToItWhenOffloadingStops) {
  // auto: offload on a window of drops, then back after the hold while the frame still waits.
  OffloadConfig c = config(OffloadMode::automatic);
  c.hold_us = 0;
  OffloadSchedule schedule(c, 1);
  schedule.gate().on_sample(0, LoadSample{0, 0, 0, 2});
  schedule.gate().on_sample(500 * kMs, LoadSample{100, 50, 0.5, 2});  // 50 % dropped: behind
  ASSERT_TRUE(schedule.gate().offloading(500 * kMs));
  EXPECT_EQ(schedule.on_frame(kRobot, frame(1), 510 * kMs, std::nullopt).kind, FrameStep::Kind::none);
  schedule.gate().on_sample(1000 * kMs, LoadSample{100, 50, 0.6, 2});  // 10 % CPU: back
  ASSERT_FALSE(schedule.gate().offloading(1000 * kMs));
  std::vector<FrameStep> steps;
  schedule.on_tick(1000 * kMs, steps);
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_EQ(steps[0].kind, FrameStep::Kind::local);
  EXPECT_EQ(steps[0].frame.frame_id, 1u);
  EXPECT_FALSE(steps[0].tracking.has_value());  // the state never left the local worker
  EXPECT_TRUE(schedule.waiting_for_local().empty());
  EXPECT_EQ(schedule.on_frame(kRobot, frame(2), 1033 * kMs, std::nullopt).kind, FrameStep::Kind::local);
}

TEST(OffloadSchedule, OneJobInFlightPerRobotAndTheNewestWaitingFrameWins) {
  OffloadSchedule schedule(config(OffloadMode::always), 1);
  const FrameStep a = schedule.on_frame(kRobot, frame(1), 0, state(0));
  ASSERT_EQ(a.kind, FrameStep::Kind::job);
  EXPECT_EQ(schedule.on_frame(kRobot, frame(2), 33 * kMs, std::nullopt).kind, FrameStep::Kind::none);
  EXPECT_EQ(schedule.on_frame(kRobot, frame(3), 66 * kMs, std::nullopt).kind, FrameStep::Kind::none);
  EXPECT_EQ(schedule.counts().replaced, 1u);  // frame 2
  // Another robot is not held up.
  EXPECT_EQ(schedule.on_frame(kOther, frame(1), 66 * kMs, state(0)).kind, FrameStep::Kind::job);
  std::vector<FrameStep> next;
  ASSERT_EQ(schedule.on_reply(answer(a, 7), 80 * kMs, next), ReplyUse::accepted);
  ASSERT_EQ(next.size(), 1u);
  ASSERT_EQ(next[0].kind, FrameStep::Kind::job);
  EXPECT_EQ(next[0].frame.frame_id, 3u);
  EXPECT_EQ(next[0].tracking->frames_since_full, 7);  // the state after frame 1
}

TEST(OffloadSchedule, JobsInFlightAreBoundedByAWindowThatGrowsPerAnswerAndHalvesPerLoss) {
  OffloadSchedule schedule(config(OffloadMode::always), 1);  // window 4 at start
  std::vector<FrameStep> first;
  for (std::uint32_t robot = 1; robot <= 6; ++robot) first.push_back(schedule.on_frame(robot, frame(1), 0, state(0)));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(first[static_cast<std::size_t>(i)].kind, FrameStep::Kind::job) << i;
  EXPECT_EQ(first[4].kind, FrameStep::Kind::none);  // robots 5 and 6 wait here, not in a worker's queue
  EXPECT_EQ(first[5].kind, FrameStep::Kind::none);
  EXPECT_EQ(schedule.counts().held_for_window, 2u);
  EXPECT_EQ(schedule.on_frame(5, frame(2), 33 * kMs, std::nullopt).kind, FrameStep::Kind::none);
  EXPECT_EQ(schedule.counts().replaced, 1u);  // robot 5's frame 1: the newest waits
  // Robot 1 answered: 3 in flight, the window grows to 5: room for two, robots 5 (frame 2) and 6 in turn.
  std::vector<FrameStep> steps;
  ASSERT_EQ(schedule.on_reply(answer(first[0], 1), 10 * kMs, steps), ReplyUse::accepted);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].robot_id, 5u);
  EXPECT_EQ(steps[0].frame.frame_id, 2u);
  EXPECT_EQ(steps[1].robot_id, 6u);
  EXPECT_EQ(schedule.jobs_in_flight(), 5);
  EXPECT_DOUBLE_EQ(schedule.window(), 5.0);
  // All five lost at their deadlines: the window halves, 5 -> 2.5 -> 1.25 -> 1 -> 1 -> 1.
  steps.clear();
  schedule.on_tick(300 * kMs, steps);
  EXPECT_TRUE(steps.empty());
  EXPECT_EQ(schedule.jobs_in_flight(), 0);
  EXPECT_DOUBLE_EQ(schedule.window(), 1.0);
  EXPECT_TRUE(schedule.gate().offloading(300 * kMs));  // a reply 290 ms ago: overload, not absence
  // One job at a time now: robot 2's next frame goes, robot 3's waits.
  EXPECT_EQ(schedule.on_frame(2, frame(3), 310 * kMs, std::nullopt).kind, FrameStep::Kind::job);
  EXPECT_EQ(schedule.on_frame(3, frame(3), 311 * kMs, std::nullopt).kind, FrameStep::Kind::none);
}

TEST(OffloadSchedule, AWorkerThatDiesMidFrameCostsThatFrameOnly) {
  OffloadConfig c = config(OffloadMode::always);
  c.deadline_us = 250 * kMs;
  OffloadSchedule schedule(c, 1);
  std::vector<FrameStep> next;
  const FrameStep first = schedule.on_frame(kRobot, frame(0), 0, state(5));
  ASSERT_EQ(schedule.on_reply(answer(first, 5), 10 * kMs, next), ReplyUse::accepted);  // workers answer
  const FrameStep a = schedule.on_frame(kRobot, frame(1), 20 * kMs, std::nullopt);
  ASSERT_EQ(a.kind, FrameStep::Kind::job);
  schedule.on_frame(kRobot, frame(2), 53 * kMs, std::nullopt);  // waits behind frame 1
  std::vector<FrameStep> steps;
  schedule.on_tick(269 * kMs, steps);
  EXPECT_TRUE(steps.empty());
  schedule.on_tick(270 * kMs, steps);  // frame 1's deadline (20 + 250 ms): lost, frame 2 goes on
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_EQ(steps[0].kind, FrameStep::Kind::job);
  EXPECT_EQ(steps[0].frame.frame_id, 2u);
  EXPECT_EQ(steps[0].tracking->frames_since_full, 5);  // the state before the lost frame
  EXPECT_EQ(schedule.counts().timed_out, 1u);
  EXPECT_TRUE(schedule.gate().offloading(270 * kMs));  // a reply 260 ms ago: the workers are there
  // The dead worker's reply, if it ever comes, is stale and changes nothing.
  EXPECT_EQ(schedule.on_reply(answer(a, 50), 300 * kMs, next), ReplyUse::stale);
  EXPECT_EQ(schedule.held_tracking(kRobot)->frames_since_full, 5);
  EXPECT_EQ(schedule.on_reply(answer(steps[0], 6), 310 * kMs, next), ReplyUse::accepted);
  EXPECT_EQ(schedule.counts().answered, 2u);
  EXPECT_EQ(schedule.counts().stale, 1u);
}

TEST(OffloadSchedule, ARefusedFrameLeavesTheSearchWhereItWas) {
  OffloadSchedule schedule(config(OffloadMode::always), 1);
  const FrameStep a = schedule.on_frame(kRobot, frame(1), 0, state(5));
  DetectReply r = answer(a, 9);
  r.status = DetectStatus::frame_rejected;
  std::vector<FrameStep> next;
  EXPECT_EQ(schedule.on_reply(r, 10 * kMs, next), ReplyUse::accepted);
  EXPECT_EQ(schedule.held_tracking(kRobot)->frames_since_full, 5);
}

TEST(OffloadSchedule, WhenWorkersAreAbsentTheStateGoesBackToTheLocalWorkerWithTheNextFrame) {
  OffloadSchedule schedule(config(OffloadMode::always), 1);
  schedule.on_frame(kRobot, frame(1), 0, state(5));
  std::vector<FrameStep> steps;
  schedule.on_tick(300 * kMs, steps);  // lost, and no reply ever: no worker, the gate closes for 5 s
  EXPECT_FALSE(schedule.gate().offloading(300 * kMs));
  const FrameStep b = schedule.on_frame(kRobot, frame(2), 310 * kMs, state(0));
  ASSERT_EQ(b.kind, FrameStep::Kind::local);
  ASSERT_TRUE(b.tracking.has_value());  // restored into the local worker before frame 2
  EXPECT_EQ(b.tracking->frames_since_full, 5);
  EXPECT_FALSE(schedule.held_tracking(kRobot).has_value());
  // The next frame is the local worker's as usual.
  EXPECT_FALSE(schedule.on_frame(kRobot, frame(3), 343 * kMs, std::nullopt).tracking.has_value());
}

TEST(OffloadSchedule, AReplyForAnotherRobotOrAnUnknownJobIsStale) {
  OffloadSchedule schedule(config(OffloadMode::always), 1);
  const FrameStep a = schedule.on_frame(kRobot, frame(1), 0, state(0));
  std::vector<FrameStep> next;
  DetectReply wrong_robot = answer(a, 1);
  wrong_robot.robot_id = kOther;
  EXPECT_EQ(schedule.on_reply(wrong_robot, 1, next), ReplyUse::stale);
  DetectReply wrong_job = answer(a, 1);
  wrong_job.job_id = a.job_id + 1;
  EXPECT_EQ(schedule.on_reply(wrong_job, 1, next), ReplyUse::stale);
  EXPECT_TRUE(schedule.in_flight(kRobot));
  EXPECT_EQ(schedule.on_reply(answer(a, 1), 1, next), ReplyUse::accepted);
  EXPECT_EQ(schedule.on_reply(answer(a, 1), 2, next), ReplyUse::stale);  // a duplicate
}

}  // namespace
}  // namespace fogbot::server::detect
