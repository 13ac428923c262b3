#include "edge_agent/core/command_mux.hpp"

#include <gtest/gtest.h>

#include "edge_agent/core/event_buffer.hpp"
#include "edge_agent/core/liveness_state.hpp"

namespace fogbot::edge {
namespace {

TEST(CommandMux, EstopSelectsNothing) {
  MuxInput input;
  input.estop = true;
  input.teleop_on = input.teleop_input = input.pickup_on = true;
  const MuxDecision decision = select_source(input);
  EXPECT_FALSE(decision.selected.has_value());
  EXPECT_FALSE(decision.cancel_pickup);
}

TEST(CommandMux, OperatorInputBeatsAndCancelsPickup) {
  MuxInput input;
  input.teleop_on = input.teleop_input = input.pickup_on = true;
  const MuxDecision decision = select_source(input);
  EXPECT_EQ(decision.selected, Source::teleop);
  EXPECT_TRUE(decision.cancel_pickup);
  input.pickup_cancelled = true;  // already cancelled: no second cancel
  EXPECT_FALSE(select_source(input).cancel_pickup);
}

TEST(CommandMux, IdleOperatorYieldsToPickup) {
  MuxInput input;
  input.teleop_on = true;  // deadman held, zero input
  input.pickup_on = true;
  const MuxDecision decision = select_source(input);
  EXPECT_EQ(decision.selected, Source::pickup);
  EXPECT_FALSE(decision.cancel_pickup);
}

TEST(CommandMux, CancelledPickupNeverSelected) {
  MuxInput input;
  input.pickup_on = true;
  input.pickup_cancelled = true;
  EXPECT_FALSE(select_source(input).selected.has_value());
  input.teleop_on = true;
  EXPECT_EQ(select_source(input).selected, Source::teleop);
}

TEST(CommandMux, NothingOnSelectsNothing) {
  EXPECT_FALSE(select_source(MuxInput{}).selected.has_value());
}

TEST(LivenessState, Precedence) {
  StateInput input;
  EXPECT_EQ(classify_state(input), LivenessState::stopped);
  input.at_rest = false;
  EXPECT_EQ(classify_state(input), LivenessState::ramping_down);
  input.selected = Source::teleop;
  EXPECT_EQ(classify_state(input), LivenessState::holding);
  input.fresh = true;
  EXPECT_EQ(classify_state(input), LivenessState::active);
  input.link_up = false;
  EXPECT_EQ(classify_state(input), LivenessState::link_lost);
  input.estop = true;
  EXPECT_EQ(classify_state(input), LivenessState::estopped);
}

TEST(LivenessState, Names) {
  EXPECT_STREQ(to_string(LivenessState::active), "active");
  EXPECT_STREQ(to_string(LivenessState::holding), "holding");
  EXPECT_STREQ(to_string(LivenessState::ramping_down), "ramping_down");
  EXPECT_STREQ(to_string(LivenessState::stopped), "stopped");
  EXPECT_STREQ(to_string(LivenessState::estopped), "estopped");
  EXPECT_STREQ(to_string(LivenessState::link_lost), "link_lost");
  EXPECT_STREQ(to_string(EdgeEvent::pickup_cancelled_by_operator), "pickup_cancelled_by_operator");
  EXPECT_STREQ(to_string(Source::pickup), "pickup");
}

TEST(EventBuffer, CoalescesAndBounds) {
  EventBuffer buffer;
  buffer.push(EdgeEvent::stale_dropped, Source::teleop, 1);
  buffer.push(EdgeEvent::stale_dropped, Source::teleop, 2);  // coalesced
  buffer.push(EdgeEvent::stale_dropped, Source::pickup, 3);  // other source: kept
  EXPECT_EQ(buffer.size(), 2U);
  TickOutput output;
  buffer.drain(output);
  EXPECT_EQ(output.event_count, 2U);
  EXPECT_EQ(output.events[0].at_us, 1);
  EXPECT_EQ(buffer.size(), 0U);
  // 16 slots: 12 distinct kinds x 2 sources (with nullopt as a third) overflow them.
  int pushed = 0;
  for (int kind = 1; kind <= 11; ++kind) {
    for (std::optional<Source> source : {std::optional<Source>{}, std::optional<Source>{Source::teleop}}) {
      buffer.push(static_cast<EdgeEvent>(kind), source, kind);
      ++pushed;
    }
  }
  buffer.drain(output);
  // 22 distinct events, 16 fit: 6 dropped.
  EXPECT_EQ(output.event_count, kMaxEventsPerTick);
  EXPECT_EQ(output.events_dropped, static_cast<uint64_t>(pushed) - kMaxEventsPerTick);
}

}  // namespace
}  // namespace fogbot::edge
