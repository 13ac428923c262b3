// The fault plan of each scenario, and what --time-scale does to it: no processes, no clock.
#include "scenario/fault_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace fogbot::scenario {
namespace {

using Steps = std::vector<std::pair<double, FaultAction>>;

Steps steps_of(const FaultPlan& plan) {
  Steps steps;
  for (const auto& f : plan.faults) steps.emplace_back(f.at_s, f.action);
  return steps;
}

// The fault scenario's timeline at scale 1 (docs/scenario.md, "Fault timeline").
const Steps kFaultTimeline = {
    {3, FaultAction::kill_server},     {5, FaultAction::restart_server}, {8, FaultAction::garbage},
    {10, FaultAction::wrong_key},      {14, FaultAction::replay},        {15, FaultAction::stop_wrong_key},
    {17, FaultAction::check_recovery}, {17, FaultAction::stop_edge},     {18, FaultAction::restart_edge},
    {22, FaultAction::kill_console},   {24, FaultAction::restart_console},
};

TEST(FaultPlan, PickupsInjectNothingAndTheFirstConsoleIsJudged) {
  for (Kind kind : {Kind::static_pickup, Kind::carrier_pickup}) {
    const auto plan = make_fault_plan(kind, 7, 1.0);
    EXPECT_TRUE(plan.faults.empty()) << to_string(kind);
    EXPECT_TRUE(plan.first_console_is_main);
    EXPECT_DOUBLE_EQ(plan.server_settle_s, 0.5);
    EXPECT_DOUBLE_EQ(plan.edge_settle_s, 0.5);
    EXPECT_EQ(plan.drive_loop_s, 0);
    EXPECT_FALSE(contains(plan, FaultAction::wrong_key));
  }
}

TEST(FaultPlan, TeleopCutsTheConsoleLinkForOneAndAHalfSecondsOfItsFirstLeg) {
  const auto plan = make_fault_plan(Kind::teleop, 7, 1.0);
  // The course's first leg lasts 4 s: cut at 2.5 s, restored at 2.5 + 1.5 = 4 s.
  EXPECT_EQ(steps_of(plan), (Steps{{2.5, FaultAction::cut_console_link}, {4.0, FaultAction::restore_console_link}}));
  EXPECT_TRUE(plan.first_console_is_main);
}

TEST(FaultPlan, FailoverKillsOrCutsTheRobotsNodeMidDrive) {
  const auto drive = make_fault_plan(Kind::failover, 7, 1.0, FailoverVariant::drive);
  EXPECT_EQ(steps_of(drive), (Steps{{6, FaultAction::kill_robot_node}}));
  EXPECT_EQ(drive.drive_s, 16);  // the circle drive lasts from about 1 s to 17 s: the kill at 6 s is mid-drive
  EXPECT_DOUBLE_EQ(drive.server_settle_s, 1.0);
  EXPECT_TRUE(drive.first_console_is_main);
  // The cut comes back after 2 s: after the edge's 1 s link time-out, before the node's 3 s session expiry.
  const auto partition = make_fault_plan(Kind::failover, 7, 1.0, FailoverVariant::partition);
  EXPECT_EQ(steps_of(partition), (Steps{{6, FaultAction::cut_robot_hop}, {8, FaultAction::restore_robot_hop}}));
  const auto scaled = make_fault_plan(Kind::failover, 7, 2.0, FailoverVariant::partition);
  EXPECT_EQ(steps_of(scaled), (Steps{{12, FaultAction::cut_robot_hop}, {16, FaultAction::restore_robot_hop}}));
  EXPECT_EQ(scaled.drive_s, 32);
}

TEST(FaultPlan, AFailoverPickupsNodeDiesFourToTenSecondsInAsTheSeedSays) {
  std::set<double> times;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const auto plan = make_fault_plan(Kind::failover, seed, 1.0, FailoverVariant::pickup);
    ASSERT_EQ(plan.faults.size(), 1u);
    EXPECT_EQ(plan.faults[0].action, FaultAction::kill_robot_node);
    EXPECT_GE(plan.faults[0].at_s, 4.0);
    EXPECT_LT(plan.faults[0].at_s, 10.0);
    times.insert(plan.faults[0].at_s);
    EXPECT_EQ(plan.faults[0].at_s, make_fault_plan(Kind::failover, seed, 1.0, FailoverVariant::pickup).faults[0].at_s);
  }
  EXPECT_GT(times.size(), 150u);  // spread over the window, not a handful of values
  EXPECT_EQ(make_fault_plan(Kind::failover, 7, 1.0, FailoverVariant::pickup).drive_s, 0);
}

TEST(FaultPlan, FailoverVariantsByNameAndTrial) {
  for (FailoverVariant v : kFailoverVariants) EXPECT_EQ(parse_failover_variant(to_string(v)), v);
  EXPECT_THROW(parse_failover_variant("earthquake"), std::invalid_argument);
  EXPECT_EQ(failover_variant_of_trial(0), FailoverVariant::drive);
  EXPECT_EQ(failover_variant_of_trial(1), FailoverVariant::pickup);
  EXPECT_EQ(failover_variant_of_trial(5), FailoverVariant::partition);
  EXPECT_EQ(parse_kind("failover"), Kind::failover);
  EXPECT_EQ(default_timeout_s(Kind::failover), 120);
}

TEST(FaultPlan, FaultsRunTheWholeTimelineAndJudgeTheRestartedConsole) {
  const auto plan = make_fault_plan(Kind::faults, 7, 1.0);
  EXPECT_EQ(steps_of(plan), kFaultTimeline);
  EXPECT_FALSE(plan.first_console_is_main);  // console#2 (restart_console) runs the judged script
  EXPECT_EQ(plan.drive_loop_s, 30);
  EXPECT_DOUBLE_EQ(plan.recovery_window_s, 12);  // restart_server at 5 s to check_recovery at 17 s
  EXPECT_TRUE(contains(plan, FaultAction::wrong_key));
}

TEST(FaultPlan, TimeScaleMultipliesEveryTimeAndKeepsTheOrder) {
  const auto plan = make_fault_plan(Kind::faults, 7, 2.0);
  Steps doubled = kFaultTimeline;
  for (auto& [at_s, action] : doubled) at_s *= 2;
  EXPECT_EQ(steps_of(plan), doubled);
  EXPECT_DOUBLE_EQ(plan.server_settle_s, 1.0);     // 0.5 s x 2
  EXPECT_DOUBLE_EQ(plan.edge_settle_s, 1.0);
  EXPECT_EQ(plan.drive_loop_s, 60);                // 30 s x 2
  EXPECT_DOUBLE_EQ(plan.recovery_window_s, 24);    // 12 s x 2
  const auto teleop = make_fault_plan(Kind::teleop, 7, 0.1);
  ASSERT_EQ(teleop.faults.size(), 2u);
  EXPECT_DOUBLE_EQ(teleop.faults[0].at_s, 0.25);   // 2.5 s x 0.1
  EXPECT_DOUBLE_EQ(teleop.faults[1].at_s, 0.4);    // 4 s x 0.1
  EXPECT_DOUBLE_EQ(teleop.server_settle_s, 0.05);
}

TEST(FaultPlan, TheDriveLoopLastsAtLeastFiveSeconds) {
  EXPECT_EQ(make_fault_plan(Kind::faults, 7, 0.1).drive_loop_s, 5);   // 30 x 0.1 = 3 s, raised to 5
  EXPECT_EQ(make_fault_plan(Kind::faults, 7, 0.2).drive_loop_s, 6);   // 30 x 0.2 = 6 s
  EXPECT_EQ(make_fault_plan(Kind::faults, 7, 120).drive_loop_s, 3600);  // the one-hour soak
}

TEST(FaultPlan, TheGarbageSeedFollowsTheTrialSeed) {
  EXPECT_EQ(make_fault_plan(Kind::faults, 7, 1).garbage_seed, make_fault_plan(Kind::faults, 7, 3).garbage_seed);
  EXPECT_NE(make_fault_plan(Kind::faults, 7, 1).garbage_seed, make_fault_plan(Kind::faults, 8, 1).garbage_seed);
  EXPECT_NE(make_fault_plan(Kind::faults, 7, 1).garbage_seed, 7u);  // not the proxies' seed itself
}

TEST(FaultPlan, RefusesATimeScaleThatIsNotPositiveAndFinite) {
  for (double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(make_fault_plan(Kind::faults, 7, bad), std::invalid_argument) << bad;
  }
}

TEST(FaultPlan, EveryActionHasItsOwnName) {
  std::set<std::string> names;
  for (const auto& [at_s, action] : kFaultTimeline) names.insert(std::string(to_string(action)));
  names.insert(std::string(to_string(FaultAction::cut_console_link)));
  names.insert(std::string(to_string(FaultAction::restore_console_link)));
  for (FaultAction a : {FaultAction::kill_robot_node, FaultAction::cut_robot_hop, FaultAction::restore_robot_hop}) {
    names.insert(std::string(to_string(a)));
  }
  EXPECT_EQ(names.size(), 16u);  // 11 in the timeline, 2 in teleop's, 3 in failover's
  EXPECT_EQ(names.count("?"), 0u);
  EXPECT_EQ(to_string(FaultAction::garbage), "garbage");  // the report's "faults[].what"
}

TEST(ScenarioKind, NamesRoundTripAndUnknownNamesAreRefused) {
  for (Kind kind : {Kind::static_pickup, Kind::carrier_pickup, Kind::teleop, Kind::faults, Kind::failover}) {
    EXPECT_EQ(parse_kind(to_string(kind)), kind);
  }
  EXPECT_THROW(parse_kind("dance"), std::invalid_argument);
  EXPECT_THROW(parse_kind(""), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::scenario
