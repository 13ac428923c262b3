#include "edge_agent/core/command_unit.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/edge_agent/core/harness.hpp"

namespace fogbot::edge {
namespace {

using test::Delivery;
using test::drive;
using test::replay;

constexpr int64_t kTick = 5000;

// Drives teleop at 50 Hz with `linear` from t=0 until until_us (sent = arrival - 1 ms), ticking.
struct Rig {
  explicit Rig(EdgeConfig config = {}) : unit(config) {}
  CommandUnit unit;
  int64_t now = 0;
  uint64_t seq = 0;
  TickOutput out;

  // Advances to `until` in ticks; a teleop packet every 20 ms when hold is true.
  void run(int64_t until, bool hold, float linear = 0.5F, Source source = Source::teleop,
           int64_t period_us = 20000) {
    for (; now <= until; now += kTick) {
      if (hold && now % period_us == 0) unit.on_drive(drive(source, ++seq, now - 1000, linear), now);
      out = unit.tick(now);
    }
  }
};

TEST(CommandUnit, StartsStoppedAtStartHeight) {
  CommandUnit unit{EdgeConfig{}};
  const TickOutput out = unit.tick(0);
  EXPECT_EQ(out.state, LivenessState::stopped);
  EXPECT_FALSE(out.active_source.has_value());
  EXPECT_FLOAT_EQ(out.setpoint.linear_mps, 0.0F);
  EXPECT_FLOAT_EQ(out.setpoint.height_m, 0.45F);
}

TEST(CommandUnit, HoldDrivesThenSilenceRampsDown) {
  EdgeConfig config;
  config.adaptive.prior_burst_start = 0.0;  // trust the link from the start
  Rig rig(config);
  rig.run(1000000, true);
  // 1 s of 0.5 m/s: the ramp reaches 0.5 in ~0.7 s.
  EXPECT_FLOAT_EQ(rig.out.setpoint.linear_mps, 0.5F);
  EXPECT_EQ(rig.out.active_source, Source::teleop);
  const int64_t last_packet = 1000000;
  // Adaptive window after 50 clean packets: 2.5 * 20 ms + margin ~ 50 ms. Run 2 s more in silence.
  bool saw_ramp = false;
  float previous = rig.out.setpoint.linear_mps;
  int64_t ramp_start = -1;
  for (rig.now = last_packet + kTick; rig.now <= 3000000; rig.now += kTick) {
    rig.out = rig.unit.tick(rig.now);
    if (rig.out.state == LivenessState::ramping_down) saw_ramp = true;
    if (ramp_start < 0 && rig.out.setpoint.linear_mps < previous) ramp_start = rig.now;
    EXPECT_LE(rig.out.setpoint.linear_mps, previous);  // monotone
    previous = rig.out.setpoint.linear_mps;
  }
  EXPECT_TRUE(saw_ramp);
  const int64_t window = rig.unit.source_status(Source::teleop).window_us;
  EXPECT_LT(window, 60000);
  // The ramp starts at the first tick at or after last packet + window.
  EXPECT_GE(ramp_start, last_packet + window);
  EXPECT_LE(ramp_start, last_packet + window + kTick);
  EXPECT_EQ(rig.out.state, LivenessState::stopped);
  EXPECT_FLOAT_EQ(rig.out.setpoint.linear_mps, 0.0F);
}

TEST(CommandUnit, ActiveAndHoldingAlternateBetweenPackets) {
  Rig rig;
  rig.run(500000, true);
  // Packets every 20 ms = every 4th tick: 1 tick active, 3 ticks holding.
  int active = 0;
  int holding = 0;
  for (int i = 0; i < 40; ++i) {
    if (rig.now % 20000 == 0) rig.unit.on_drive(drive(Source::teleop, ++rig.seq, rig.now, 0.5F), rig.now);
    const TickOutput out = rig.unit.tick(rig.now);
    rig.now += kTick;
    active += out.state == LivenessState::active ? 1 : 0;
    holding += out.state == LivenessState::holding ? 1 : 0;
  }
  EXPECT_EQ(active, 10);
  EXPECT_EQ(holding, 30);
}

TEST(CommandUnit, ExplicitStopActsAtFirstCopyBypassingWindow) {
  Rig rig;
  rig.run(1000000, true);
  const float before = rig.out.setpoint.linear_mps;
  // Copies 1 and 2 lost; copy 3 arrives 2 ms after the last tick.
  rig.unit.on_stop(Source::teleop, ++rig.seq, rig.now - kTick + 2000);
  rig.out = rig.unit.tick(rig.now);
  // The very next tick ramps down: decel builds at 20 m/s^3 -> drop of 20 * 0.005^2 = 0.0005 m/s.
  EXPECT_LT(rig.out.setpoint.linear_mps, before);
  EXPECT_GT(rig.out.setpoint.linear_mps, before - 0.01F);  // no jump (decel 2 * 0.005 = 0.01)
  EXPECT_EQ(rig.out.state, LivenessState::ramping_down);
  ASSERT_GE(rig.out.event_count, 1U);
  EXPECT_EQ(rig.out.events[0].kind, EdgeEvent::stop_received);
  // A duplicate copy arriving later raises nothing.
  rig.unit.on_stop(Source::teleop, rig.seq, rig.now + 1000);
  rig.now += kTick;
  EXPECT_EQ(rig.unit.tick(rig.now).event_count, 0U);
}

TEST(CommandUnit, EstopLatchRampsAndNeedsReleaseThenFreshDeadman) {
  Rig rig;
  rig.run(1000000, true);
  rig.unit.on_estop(rig.now);
  float previous = rig.out.setpoint.linear_mps;
  int ticks_to_zero = 0;
  // The operator keeps sending drive packets during the e-stop: they are fenced.
  for (int i = 0; i < 200; ++i) {
    rig.now += kTick;
    rig.unit.on_drive(drive(Source::teleop, ++rig.seq, rig.now, 0.5F), rig.now);
    rig.out = rig.unit.tick(rig.now);
    EXPECT_EQ(rig.out.state, LivenessState::estopped);
    EXPECT_LE(rig.out.setpoint.linear_mps, previous);
    EXPECT_LE(previous - rig.out.setpoint.linear_mps, 4.0F * 0.005F + 1e-6F);  // e-stop decel * dt
    if (rig.out.setpoint.linear_mps > 0.0F) ++ticks_to_zero;
    previous = rig.out.setpoint.linear_mps;
  }
  // From 0.5 m/s at 4 m/s^2 with jerk 80: 0.125 + 0.05 = 0.175 s = ~35 ticks; a ramp, not a jump.
  EXPECT_NEAR(ticks_to_zero, 35, 4);
  EXPECT_GT(rig.unit.source_status(Source::teleop).fenced, 150U);
  // Release alone does not move.
  rig.now += kTick;
  rig.unit.on_estop_release(rig.now);
  const int64_t release = rig.now;
  rig.out = rig.unit.tick(rig.now);
  EXPECT_EQ(rig.out.state, LivenessState::stopped);
  // A command sent before the release (queued in the network) arrives after it: fenced.
  rig.now += kTick;
  EXPECT_EQ(rig.unit.on_drive(drive(Source::teleop, ++rig.seq, release - 1000, 0.5F), rig.now),
            DriveVerdict::fenced);
  // A fresh command without deadman: accepted but no motion.
  EXPECT_EQ(rig.unit.on_drive(drive(Source::teleop, ++rig.seq, rig.now, 0.5F, false), rig.now),
            DriveVerdict::accepted);
  for (int i = 0; i < 20; ++i) {
    rig.out = rig.unit.tick(rig.now);
    rig.now += kTick;
  }
  EXPECT_FLOAT_EQ(rig.out.setpoint.linear_mps, 0.0F);
  EXPECT_EQ(rig.out.state, LivenessState::stopped);
  // A fresh deadman command moves again.
  EXPECT_EQ(rig.unit.on_drive(drive(Source::teleop, ++rig.seq, rig.now, 0.5F), rig.now),
            DriveVerdict::accepted);
  rig.out = rig.unit.tick(rig.now);
  EXPECT_GT(rig.out.setpoint.linear_mps, 0.0F);
  EXPECT_EQ(rig.out.state, LivenessState::active);
}

TEST(CommandUnit, EstopEventsOnceEach) {
  CommandUnit unit{EdgeConfig{}};
  unit.on_estop(0);
  unit.on_estop(1);  // repeat: no second event
  TickOutput out = unit.tick(5000);
  ASSERT_EQ(out.event_count, 1U);
  EXPECT_EQ(out.events[0].kind, EdgeEvent::estop_latched);
  unit.on_estop_release(6000);
  unit.on_estop_release(7000);
  out = unit.tick(10000);
  ASSERT_EQ(out.event_count, 1U);
  EXPECT_EQ(out.events[0].kind, EdgeEvent::estop_released);
}

TEST(CommandUnit, LinkLossRampsDownAndReturnNeedsFreshDeadman) {
  Rig rig;
  rig.run(1000000, true);
  rig.unit.on_link_state(false, rig.now);
  rig.now += kTick;
  rig.out = rig.unit.tick(rig.now);
  EXPECT_EQ(rig.out.state, LivenessState::link_lost);
  EXPECT_LT(rig.out.setpoint.linear_mps, 0.5F);
  EXPECT_GT(rig.out.setpoint.linear_mps, 0.49F);  // normal decel: a ramp
  // Packets arriving while down are fenced.
  EXPECT_EQ(rig.unit.on_drive(drive(Source::teleop, ++rig.seq, rig.now, 0.5F), rig.now),
            DriveVerdict::fenced);
  rig.run(2000000, false);
  EXPECT_FLOAT_EQ(rig.out.setpoint.linear_mps, 0.0F);
  rig.unit.on_link_state(true, rig.now);
  const int64_t up = rig.now;
  // Queued commands sent before the link came back arrive after it: fenced, no motion.
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(rig.unit.on_drive(drive(Source::teleop, ++rig.seq, up - 100000 + i * 20000, 0.5F), up + 1000),
              DriveVerdict::fenced);
  }
  rig.out = rig.unit.tick(rig.now);
  EXPECT_EQ(rig.out.state, LivenessState::stopped);
  EXPECT_FLOAT_EQ(rig.out.setpoint.linear_mps, 0.0F);
  rig.now += kTick;
  EXPECT_EQ(rig.unit.on_drive(drive(Source::teleop, ++rig.seq, up + 1, 0.5F), rig.now),
            DriveVerdict::accepted);
  rig.out = rig.unit.tick(rig.now);
  EXPECT_GT(rig.out.setpoint.linear_mps, 0.0F);
}

TEST(CommandUnit, TheBalancerLinkIsPartOfTheCommandPath) {
  Rig rig;
  rig.run(1000000, true);
  // The balancer link goes down while the server link is up: the same as a lost link.
  rig.unit.on_balancer_link_state(false, rig.now);
  rig.now += kTick;
  rig.out = rig.unit.tick(rig.now);
  EXPECT_EQ(rig.out.state, LivenessState::link_lost);
  ASSERT_EQ(rig.out.event_count, 1U);
  EXPECT_EQ(rig.out.events[0].kind, EdgeEvent::link_lost);
  EXPECT_GT(rig.out.setpoint.linear_mps, 0.49F);  // a ramp down (2 m/s^2 * 5 ms = 0.01 per tick at most)
  EXPECT_LT(rig.out.setpoint.linear_mps, 0.5F);
  // The server link drops and returns meanwhile: still down, and no second event.
  rig.unit.on_link_state(false, rig.now);
  rig.unit.on_link_state(true, rig.now);
  rig.run(rig.now + 500000, true);
  EXPECT_EQ(rig.out.state, LivenessState::link_lost);
  EXPECT_FLOAT_EQ(rig.out.setpoint.linear_mps, 0.0F);  // 0.5 m/s at 2 m/s^2 is at rest within 0.25 s
  // The balancer back: the path is up, fenced at that time.
  const int64_t up = rig.now;
  rig.unit.on_balancer_link_state(true, up);
  EXPECT_EQ(rig.unit.on_drive(drive(Source::teleop, ++rig.seq, up - 1000, 0.5F), up + 1000), DriveVerdict::fenced);
  rig.now += kTick;
  rig.out = rig.unit.tick(rig.now);
  ASSERT_EQ(rig.out.event_count, 1U);
  EXPECT_EQ(rig.out.events[0].kind, EdgeEvent::link_restored);
  EXPECT_EQ(rig.unit.on_drive(drive(Source::teleop, ++rig.seq, up + 1, 0.5F), rig.now), DriveVerdict::accepted);
  // Either link down is enough: the server link alone now.
  rig.unit.on_link_state(false, rig.now);
  rig.unit.on_balancer_link_state(true, rig.now);
  rig.now += kTick;
  EXPECT_EQ(rig.unit.tick(rig.now).state, LivenessState::link_lost);
}

TEST(CommandUnit, OperatorInputCancelsPickupUntilStreamStops) {
  Rig rig;
  uint64_t pickup_seq = 0;
  uint64_t teleop_seq = 0;
  auto pickup_at = [&](int64_t t) {
    rig.unit.on_drive(drive(Source::pickup, ++pickup_seq, t, 0.2F), t);
  };
  int cancels = 0;
  std::optional<Source> active;
  auto step = [&](bool pickup, bool teleop, float teleop_linear) {
    if (pickup && rig.now % 250000 == 0) pickup_at(rig.now);
    if (teleop && rig.now % 20000 == 0) {
      rig.unit.on_drive(drive(Source::teleop, ++teleop_seq, rig.now, teleop_linear), rig.now);
    }
    rig.out = rig.unit.tick(rig.now);
    for (std::size_t i = 0; i < rig.out.event_count; ++i) {
      if (rig.out.events[i].kind == EdgeEvent::pickup_cancelled_by_operator) ++cancels;
    }
    active = rig.out.active_source;
    rig.now += kTick;
  };
  // 0..3 s: pickup alone at 4 Hz drives at 0.2 m/s; an idle operator (deadman, zero) does not cancel.
  while (rig.now < 3000000) step(true, rig.now > 2000000, 0.0F);
  EXPECT_EQ(active, Source::pickup);
  EXPECT_EQ(cancels, 0);
  EXPECT_NEAR(rig.out.setpoint.linear_mps, 0.2F, 1e-6F);
  // 3..4 s: the operator drives: pickup cancelled once, teleop active.
  while (rig.now < 4000000) step(true, true, -0.3F);
  EXPECT_EQ(cancels, 1);
  EXPECT_EQ(active, Source::teleop);
  EXPECT_TRUE(rig.unit.pickup_cancelled());
  // 4..6 s: the operator lets go (silence) while the server still streams: pickup stays cancelled.
  while (rig.now < 6000000) step(true, false, 0.0F);
  EXPECT_FALSE(active.has_value());
  EXPECT_TRUE(rig.unit.pickup_cancelled());
  EXPECT_FLOAT_EQ(rig.out.setpoint.linear_mps, 0.0F);
  // 6..8 s: the server stops its stream; after a pickup window of silence the cancel clears.
  while (rig.now < 8000000) step(false, false, 0.0F);
  EXPECT_FALSE(rig.unit.pickup_cancelled());
  // 8..9 s: a new pickup starts and drives again.
  while (rig.now < 9000000) step(true, false, 0.0F);
  EXPECT_EQ(active, Source::pickup);
  EXPECT_EQ(cancels, 1);
}

TEST(CommandUnit, NewPickupRequestRestartsWithoutSilenceButFencesTheOldStream) {
  // The operator cancels by driving, then asks for a new pickup while the server's stream never
  // paused (as when the console restarts at once): without start_pickup the cancel would hold.
  Rig rig;
  uint64_t pickup_seq = 0;
  uint64_t teleop_seq = 0;
  std::optional<Source> active;
  auto step = [&](bool teleop, float pickup_linear, int64_t pickup_sent_lag_us) {
    if (rig.now % 250000 == 0) {
      rig.unit.on_drive(drive(Source::pickup, ++pickup_seq, rig.now - pickup_sent_lag_us, pickup_linear), rig.now);
    }
    if (teleop && rig.now % 20000 == 0) {
      rig.unit.on_drive(drive(Source::teleop, ++teleop_seq, rig.now, -0.3F), rig.now);
    }
    rig.out = rig.unit.tick(rig.now);
    active = rig.out.active_source;
    rig.now += kTick;
  };
  while (rig.now < 2000000) step(false, 0.2F, 0);
  EXPECT_EQ(active, Source::pickup);
  while (rig.now < 3000000) step(true, 0.2F, 0);  // the operator takes over: cancelled
  EXPECT_TRUE(rig.unit.pickup_cancelled());
  while (rig.now < 4000000) step(false, 0.2F, 0);  // stream goes on, operator idle: still cancelled
  EXPECT_TRUE(rig.unit.pickup_cancelled());
  EXPECT_FALSE(active.has_value());
  // New pickup asked at 4 s. Commands sent before it (here: sent 100 ms before their arrival, so
  // the one arriving at 4.0 s was sent at 3.9 s) are fenced; later ones drive.
  const int64_t started = rig.now;
  rig.unit.start_pickup(started, rig.now);
  EXPECT_FALSE(rig.unit.pickup_cancelled());
  const uint64_t fenced_before = rig.unit.source_status(Source::pickup).fenced;
  step(false, 0.3F, 100000);  // arrives at 4.0 s, sent at 3.9 s: the cancelled pickup's
  EXPECT_EQ(rig.unit.source_status(Source::pickup).fenced, fenced_before + 1);
  while (rig.now < 5000000) step(false, 0.3F, 100000);
  EXPECT_EQ(active, Source::pickup);
  EXPECT_GT(rig.out.setpoint.linear_mps, 0.0F);
}

TEST(CommandUnit, CancelPickupMessageStopsPickup) {
  Rig rig;
  rig.run(2000000, true, 0.2F, Source::pickup, 250000);
  EXPECT_EQ(rig.out.active_source, Source::pickup);
  rig.unit.cancel_pickup(rig.now);
  rig.out = rig.unit.tick(rig.now + kTick);
  EXPECT_FALSE(rig.out.active_source.has_value());
  ASSERT_GE(rig.out.event_count, 1U);
  EXPECT_EQ(rig.out.events[0].kind, EdgeEvent::pickup_cancelled);
}

TEST(CommandUnit, TeleopStopAlsoEndsPickup) {
  Rig rig;
  rig.run(2000000, true, 0.2F, Source::pickup, 250000);
  rig.unit.on_stop(Source::teleop, 1, rig.now);
  rig.out = rig.unit.tick(rig.now + kTick);
  EXPECT_FALSE(rig.out.active_source.has_value());
  EXPECT_TRUE(rig.unit.pickup_cancelled());
}

TEST(CommandUnit, StaleCommandsAfterOutageNeverExecute) {
  CommandUnit unit{EdgeConfig{}};
  // 1 s outage: 50 commands (TTL 200 ms) sent 0..980 ms, all delivered at once at 1.2 s.
  std::vector<Delivery> deliveries;
  for (uint64_t i = 0; i < 50; ++i) {
    const int64_t sent = static_cast<int64_t>(i) * 20000;
    deliveries.push_back(Delivery{1200000, false, drive(Source::teleop, i + 1, sent, 0.5F, true, 200)});
  }
  const test::Trace trace = replay(unit, deliveries, 0, 2000000);
  // Age at 1.2 s is 1200 - sent >= 220 ms > 200 ms for every command: all stale, no motion.
  EXPECT_EQ(unit.source_status(Source::teleop).stale, 50U);
  for (const TickOutput& out : trace.outputs) EXPECT_FLOAT_EQ(out.setpoint.linear_mps, 0.0F);
  EXPECT_EQ(trace.count(EdgeEvent::stale_dropped), 1);  // coalesced within the tick
}

TEST(CommandUnit, HeightRateIntegratesWithinLimits) {
  Rig rig;
  for (; rig.now <= 10000000; rig.now += kTick) {
    if (rig.now % 20000 == 0) {
      DriveCommand command = drive(Source::teleop, ++rig.seq, rig.now, 0.0F);
      command.height_rate_mps = -0.08F;
      rig.unit.on_drive(command, rig.now);
    }
    rig.out = rig.unit.tick(rig.now);
    EXPECT_GE(rig.out.setpoint.height_m, 0.30F);
  }
  // 10 s at -0.08 m/s would be -0.8 m: it rests on height_min 0.30.
  EXPECT_NEAR(rig.out.setpoint.height_m, 0.30F, 1e-3F);
}

TEST(CommandUnit, SaturatesCommandMagnitude) {
  Rig rig;
  rig.run(3000000, true, 5.0F);
  EXPECT_FLOAT_EQ(rig.out.setpoint.linear_mps, 0.6F);  // linear.max_abs
}

TEST(CommandUnit, LateTickIntegratesBoundedStep) {
  Rig rig;
  rig.run(1000000, true);
  rig.unit.on_stop(Source::teleop, ++rig.seq, rig.now);
  // The caller stalls 10 s: one step integrates at most 20 ticks (100 ms) -> at most 0.2 m/s lost.
  const TickOutput out = rig.unit.tick(rig.now + 10000000);
  EXPECT_GE(out.setpoint.linear_mps, 0.29F);  // 0.5 - 2 m/s^2 * 0.1 s = 0.3
  EXPECT_LT(out.setpoint.linear_mps, 0.5F);
}

}  // namespace
}  // namespace fogbot::edge
