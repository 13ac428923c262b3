// CheckpointPolicy: when a pickup is checkpointed, erased and resumed, and the clock shift of a
// resumed checkpoint. Injected time.
#include "server/cluster/checkpoint_policy.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace fogbot::server::cluster {
namespace {

constexpr std::uint32_t kRobot = 10;
constexpr std::int64_t kWall = 1'700'000'000'000'000;

CheckpointPolicy policy() { return CheckpointPolicy(CheckpointPolicyConfig{5'000'000, 2'000'000}); }

SignedRecord written(std::int64_t wall_us, std::uint64_t epoch = 100) {
  return SignedRecord{RecordKind::checkpoint, 2, kRobot, epoch, wall_us, 40'000'000, {9}};
}

std::uint64_t refused(const CheckpointPolicy& p, ResumeRefusal why) {
  return p.counters().refused[static_cast<std::size_t>(why)];
}

TEST(CheckpointPolicy, RefusesBadConstruction) {
  EXPECT_THROW(CheckpointPolicy(CheckpointPolicyConfig{0, 1}), std::invalid_argument);
  EXPECT_THROW(CheckpointPolicy(CheckpointPolicyConfig{1, 0}), std::invalid_argument);
}

TEST(CheckpointPolicy, WritesWhileThePickupRunsAndErasesWhenItEndsHere) {
  CheckpointPolicy p = policy();
  EXPECT_EQ(p.on_step(kRobot, true, false), CheckpointAction::none);
  EXPECT_EQ(p.on_step(kRobot, true, true), CheckpointAction::write);
  EXPECT_EQ(p.on_step(kRobot, true, true), CheckpointAction::write);
  EXPECT_EQ(p.on_step(kRobot, true, false), CheckpointAction::erase);
  EXPECT_EQ(p.on_step(kRobot, true, false), CheckpointAction::none);
  EXPECT_EQ(p.counters().written, 2u);
  EXPECT_EQ(p.counters().erased, 1u);
}

TEST(CheckpointPolicy, KeepsTheCheckpointOfARobotThatLeft) {
  CheckpointPolicy p = policy();
  p.on_step(kRobot, true, true);
  // The robot's session is gone (it moved on): the node it moved to may need the checkpoint.
  EXPECT_EQ(p.on_step(kRobot, false, false), CheckpointAction::none);
  EXPECT_EQ(p.on_step(kRobot, true, false), CheckpointAction::none);
  p.on_step(kRobot, true, true);
  p.on_left(kRobot);
  EXPECT_EQ(p.on_step(kRobot, true, false), CheckpointAction::none);
  EXPECT_EQ(p.counters().erased, 0u);
}

TEST(CheckpointPolicy, ResumesAFreshCheckpointWhenTheRobotSaysItsPickupIsActive) {
  CheckpointPolicy p = policy();
  EXPECT_TRUE(p.on_attached(kRobot, 101, 0));
  EXPECT_FALSE(p.on_attached(kRobot, 101, 1));  // read once per attachment
  EXPECT_FALSE(p.on_telemetry(kRobot, true, false, 2));  // the read has not answered yet
  // Written 4.9 s before now by the writer's wall clock: fresh (the bound is 5 s).
  p.on_read(kRobot, written(kWall - 4'900'000), kWall, 3);
  const auto resume = p.on_telemetry(kRobot, true, false, 4);
  ASSERT_TRUE(resume);
  EXPECT_EQ(*resume, written(kWall - 4'900'000));
  EXPECT_FALSE(p.on_telemetry(kRobot, true, false, 5));  // resumed once
  EXPECT_EQ(p.counters().resumed, 1u);
  EXPECT_EQ(p.counters().read, 1u);
}

TEST(CheckpointPolicy, DoesNotResumeWhatIsAbsentStaleOwnOrNoLongerRunning) {
  CheckpointPolicy p = policy();
  p.on_attached(kRobot, 101, 0);
  p.on_read(kRobot, std::nullopt, kWall, 0);
  EXPECT_EQ(refused(p, ResumeRefusal::absent), 1u);

  p.on_attached(kRobot, 102, 0);
  p.on_read(kRobot, written(kWall - 5'000'001), kWall, 0);  // 5.000001 s old
  EXPECT_EQ(refused(p, ResumeRefusal::stale), 1u);

  p.on_attached(kRobot, 103, 0);
  p.on_read(kRobot, written(kWall, 103), kWall, 0);  // this attachment's own checkpoint
  EXPECT_EQ(refused(p, ResumeRefusal::own_attachment), 1u);

  p.on_attached(kRobot, 104, 0);
  p.on_read(kRobot, written(kWall), kWall, 0);
  EXPECT_FALSE(p.on_telemetry(kRobot, false, false, 1));  // the edge ended the pickup meanwhile
  EXPECT_EQ(refused(p, ResumeRefusal::robot_not_in_pickup), 1u);

  p.on_attached(kRobot, 105, 0);
  p.on_read(kRobot, written(kWall), kWall, 0);
  EXPECT_FALSE(p.on_telemetry(kRobot, true, true, 1));  // an operator started a pickup here
  EXPECT_EQ(refused(p, ResumeRefusal::already_running), 1u);
  EXPECT_EQ(p.counters().resumed, 0u);
}

TEST(CheckpointPolicy, ACheckpointWaitsBoundedForTelemetry) {
  CheckpointPolicy p = policy();
  p.on_attached(kRobot, 101, 0);
  p.on_read(kRobot, written(kWall), kWall, 1'000);
  p.expire(1'000 + 2'000'000);
  EXPECT_TRUE(p.on_telemetry(kRobot, true, false, 1'000 + 2'000'000).has_value());
  p.on_attached(kRobot, 102, 0);
  p.on_read(kRobot, written(kWall), kWall, 1'000);
  p.expire(1'000 + 2'000'001);
  EXPECT_FALSE(p.on_telemetry(kRobot, true, false, 1'000 + 2'000'001));
  EXPECT_EQ(refused(p, ResumeRefusal::waited_too_long), 1u);
}

TEST(CheckpointPolicy, AReadOfARobotThatLeftIsIgnored) {
  CheckpointPolicy p = policy();
  p.on_attached(kRobot, 101, 0);
  p.on_left(kRobot);
  p.on_read(kRobot, written(kWall), kWall, 1);
  EXPECT_FALSE(p.on_telemetry(kRobot, true, false, 2));
  EXPECT_EQ(p.counters().read, 0u);
}

TEST(CheckpointShift, UsesTheWritersOffsetElseTheWallClocks) {
  const SignedRecord r = written(kWall);  // the writer's mono clock read 40 s at that wall time
  // Writer clock 2 s ahead of ours: a writer time t is t - 2 s here.
  EXPECT_EQ(checkpoint_shift_us(2'000'000, r, 0, 0), -2'000'000);
  // No offset: our mono clock reads 100 s at wall kWall + 1 s, so the writer's 40 s (at kWall)
  // is our 99 s: shift (kWall - 40 s) - (kWall + 1 s - 100 s) = +59 s.
  EXPECT_EQ(checkpoint_shift_us(std::nullopt, r, 100'000'000, kWall + 1'000'000), 59'000'000);
}

}  // namespace
}  // namespace fogbot::server::cluster
