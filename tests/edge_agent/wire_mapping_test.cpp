#include "edge_agent/wire_mapping.hpp"

#include <gtest/gtest.h>

#include <string>

namespace fogbot::edge {
namespace {

TEST(WireMapping, SourcesRoundTrip) {
  for (const Source s : {Source::teleop, Source::pickup}) EXPECT_EQ(source_of(to_wire(s)), s);
  EXPECT_EQ(to_wire(Source::teleop), protocol::CommandSource::teleop);
  EXPECT_EQ(to_wire(Source::pickup), protocol::CommandSource::pickup);
}

TEST(WireMapping, EveryLivenessStateKeepsItsName) {
  // The two enumerations name the same states; each maps onto the one of the same name.
  for (const LivenessState s : {LivenessState::stopped, LivenessState::active, LivenessState::holding,
                                LivenessState::ramping_down, LivenessState::estopped, LivenessState::link_lost}) {
    EXPECT_EQ(std::string(protocol::to_string(to_wire(s))), to_string(s));
  }
}

TEST(WireMapping, ArmRequestsRoundTripAndNoneIsNoAction) {
  for (const auto a : {protocol::ArmActionKind::grasp, protocol::ArmActionKind::release, protocol::ArmActionKind::clap,
                       protocol::ArmActionKind::disco}) {
    EXPECT_EQ(to_wire(arm_request_of(a)), a);
    EXPECT_EQ(std::string(to_string(arm_request_of(a))), protocol::to_string(a));
  }
  EXPECT_FALSE(to_wire(ArmRequest::none).has_value());
}

TEST(WireMapping, ModeRequests) {
  EXPECT_EQ(mode_request_of(protocol::ModeKind::teleop), ModeRequest::teleop);
  EXPECT_EQ(mode_request_of(protocol::ModeKind::start_pickup), ModeRequest::start_pickup);
  EXPECT_EQ(mode_request_of(protocol::ModeKind::cancel_pickup), ModeRequest::cancel_pickup);
}

TEST(WireMapping, OnlyTheEventsOperatorsActOnAreSent) {
  EXPECT_EQ(event_code_of(EdgeEvent::window_expired), protocol::EventCode::window_expired);
  EXPECT_EQ(event_code_of(EdgeEvent::stop_received), protocol::EventCode::stop_received);
  EXPECT_EQ(event_code_of(EdgeEvent::estop_latched), protocol::EventCode::estop_latched);
  EXPECT_EQ(event_code_of(EdgeEvent::estop_released), protocol::EventCode::estop_released);
  EXPECT_EQ(event_code_of(EdgeEvent::link_lost), protocol::EventCode::link_lost);
  EXPECT_EQ(event_code_of(EdgeEvent::link_restored), protocol::EventCode::link_restored);
  EXPECT_EQ(event_code_of(EdgeEvent::pickup_cancelled_by_operator), protocol::EventCode::pickup_cancelled_by_operator);
  // The server announces pickups (it runs them): the edge's own start is not sent, nor are the
  // events that only the edge's log needs.
  for (const EdgeEvent e : {EdgeEvent::none, EdgeEvent::source_on, EdgeEvent::deadman_released, EdgeEvent::stale_dropped,
                            EdgeEvent::pickup_cancelled, EdgeEvent::pickup_started}) {
    EXPECT_FALSE(event_code_of(e).has_value()) << to_string(e);
  }
}

}  // namespace
}  // namespace fogbot::edge
