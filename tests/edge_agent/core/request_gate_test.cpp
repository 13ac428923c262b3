#include "edge_agent/core/request_gate.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace fogbot::edge {
namespace {

TEST(RequestGate, CopiesOfOneArmRequestStartOneAction) {
  RequestGate gate;
  EXPECT_EQ(gate.arm_command().request, ArmRequest::none);
  EXPECT_EQ(gate.arm_command().seq, 0U);
  // Three copies of request 41: the first acts (seq 0 -> 1), the others do nothing.
  EXPECT_TRUE(gate.on_arm(ArmRequest::grasp, 41, false));
  EXPECT_FALSE(gate.on_arm(ArmRequest::grasp, 41, false));
  EXPECT_FALSE(gate.on_arm(ArmRequest::grasp, 41, false));
  EXPECT_EQ(gate.arm_command().request, ArmRequest::grasp);
  EXPECT_EQ(gate.arm_command().seq, 1U);
  // A new request acts again (seq 2), even with the same action.
  EXPECT_TRUE(gate.on_arm(ArmRequest::grasp, 42, false));
  EXPECT_EQ(gate.arm_command().seq, 2U);
}

TEST(RequestGate, RequestsOfTwoAuthorsInterleave) {
  // The console numbers its requests from its own base; the server's are (robot id << 32) | n. Each
  // new number acts, whatever its size relative to the previous one.
  RequestGate gate;
  const uint64_t server = (uint64_t{1001} << 32) | 1U;
  EXPECT_TRUE(gate.on_arm(ArmRequest::grasp, server, false));
  EXPECT_TRUE(gate.on_arm(ArmRequest::clap, 7, false));
  EXPECT_TRUE(gate.on_arm(ArmRequest::release, server + 1, false));
  EXPECT_EQ(gate.arm_command().request, ArmRequest::release);
  EXPECT_EQ(gate.arm_command().seq, 3U);
}

TEST(RequestGate, TheFirstRequestActsWhateverItsNumber) {
  RequestGate gate;
  EXPECT_TRUE(gate.on_arm(ArmRequest::disco, 0, false));
  EXPECT_TRUE(gate.on_start_pickup(0));
}

TEST(RequestGate, NoArmActionDuringAnEstopAndARepeatActsAfterTheRelease) {
  RequestGate gate;
  EXPECT_FALSE(gate.on_arm(ArmRequest::grasp, 5, true));
  EXPECT_EQ(gate.arm_command().request, ArmRequest::none);
  EXPECT_EQ(gate.arm_command().seq, 0U);
  // The refused copy was not remembered: the server's repeat of request 5 acts once released.
  EXPECT_TRUE(gate.on_arm(ArmRequest::grasp, 5, false));
  EXPECT_EQ(gate.arm_command().request, ArmRequest::grasp);
  EXPECT_EQ(gate.arm_command().seq, 1U);
}

TEST(RequestGate, DroppingTheArmRequestLeavesNothingToStart) {
  RequestGate gate;
  ASSERT_TRUE(gate.on_arm(ArmRequest::grasp, 9, false));
  gate.drop_arm_request();
  EXPECT_EQ(gate.arm_command().request, ArmRequest::none);
  // A late copy of the dropped request does not bring it back; a new request does (seq 1 -> 2).
  EXPECT_FALSE(gate.on_arm(ArmRequest::grasp, 9, false));
  EXPECT_EQ(gate.arm_command().request, ArmRequest::none);
  EXPECT_TRUE(gate.on_arm(ArmRequest::release, 10, false));
  EXPECT_EQ(gate.arm_command().request, ArmRequest::release);
  EXPECT_EQ(gate.arm_command().seq, 2U);
}

TEST(RequestGate, ARequestForNoActionNeverActs) {
  RequestGate gate;
  EXPECT_FALSE(gate.on_arm(ArmRequest::none, 3, false));
  EXPECT_EQ(gate.arm_command().seq, 0U);
}

TEST(RequestGate, CopiesOfOneStartPickupRequestActOnce) {
  RequestGate gate;
  EXPECT_TRUE(gate.on_start_pickup(12));
  EXPECT_FALSE(gate.on_start_pickup(12));
  EXPECT_TRUE(gate.on_start_pickup(13));
  EXPECT_FALSE(gate.on_start_pickup(13));
  // Arm and mode requests are numbered apart: an arm request 13 is not a copy of start request 13.
  EXPECT_TRUE(gate.on_arm(ArmRequest::grasp, 13, false));
}

}  // namespace
}  // namespace fogbot::edge
