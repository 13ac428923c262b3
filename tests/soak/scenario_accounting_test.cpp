// Accounting without processes or sockets: proxy counters as hops, attacks as budgets, the verdict.
#include "scenario/trial_accounting.hpp"

#include <gtest/gtest.h>

namespace fogbot::scenario {
namespace {

TEST(Accounting, ANewResultNamesTheTrial) {
  const auto t = new_trial_result(4, 99, Kind::carrier_pickup, "lte");
  EXPECT_EQ(t.index, 4);
  EXPECT_EQ(t.seed, 99u);
  EXPECT_EQ(t.scenario, "carrier");
  EXPECT_EQ(t.profile, "lte");
  EXPECT_TRUE(t.passed());
}

TEST(Accounting, EveryDropOfTheProxysOwnCountsAsDropped) {
  netsim::DirectionStats s;
  s.received = 100;
  s.forwarded = 80;
  s.model.lost = 9;
  s.model.duplicated = 2;
  s.model.out_of_order = 4;
  s.model.queue_drops = 1;
  s.pending_drops = 2;
  s.no_client_drops = 3;
  s.send_errors = 4;
  s.blackholed = 5;
  s.injected = 7;
  const auto h = hop_counters(s);
  EXPECT_EQ(h.sent, 100u);
  EXPECT_EQ(h.delivered, 80u);
  EXPECT_EQ(h.lost, 9u);
  EXPECT_EQ(h.duplicated, 2u);
  EXPECT_EQ(h.out_of_order, 4u);
  EXPECT_EQ(h.dropped, 15u);  // 1 + 2 + 3 + 4 + 5
  EXPECT_EQ(h.injected, 7u);
}

TEST(Accounting, AttacksAddUpInTheirTargetsBudgets) {
  auto t = new_trial_result(0, 1, Kind::faults, "lan");
  account_garbage(t, {300, 100, 100});
  account_garbage(t, {300, 0, 100});  // the edge had not spoken yet
  account_replay(t, {400, 57, 12});
  EXPECT_EQ(t.budgets["server"].garbage, 600u);
  EXPECT_EQ(t.budgets["edge"].garbage, 100u);
  EXPECT_EQ(t.budgets["console"].garbage, 200u);
  EXPECT_EQ(t.budgets["server"].replayed, 400u);
  EXPECT_EQ(t.budgets["edge"].replayed, 57u);
  EXPECT_EQ(t.budgets["console"].replayed, 12u);
  // 150 bad_magic and 10 bad_tag at the edge: 100 garbage explain 100 bad_magic, nothing else.
  t.rejected["edge"] = {{"bad_magic", 150}, {"bad_tag", 10}};
  t.edge_report_seen = true;
  t.console_exit_code = 0;
  judge(t, Kind::faults, Criteria{});
  EXPECT_EQ(t.unexplained["edge"]["bad_magic"], 50u);
  EXPECT_EQ(t.unexplained["edge"]["bad_tag"], 10u);
}

TEST(Accounting, OnlyThePickupScenariosRequireAPickup) {
  for (Kind kind : {Kind::static_pickup, Kind::carrier_pickup, Kind::teleop, Kind::faults}) {
    auto t = new_trial_result(0, 1, kind, "lan");
    t.edge_report_seen = true;
    t.console_exit_code = 0;
    Criteria criteria;
    criteria.require_pickup = true;  // judge() decides from the scenario, whatever this says
    judge(t, kind, criteria);
    const bool pickup = kind == Kind::static_pickup || kind == Kind::carrier_pickup;
    EXPECT_EQ(t.passed(), !pickup) << to_string(kind);
  }
}

}  // namespace
}  // namespace fogbot::scenario
