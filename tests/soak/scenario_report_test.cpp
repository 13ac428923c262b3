// The harness's pure parts: statistics, memory trend, rejection accounting, criteria, report.
#include "scenario/report.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <cmath>
#include <optional>

#include "scenario/process.hpp"
#include "scenario/stats.hpp"

namespace fogbot::scenario {
namespace {

using nlohmann::json;

TEST(Summarize, NearestRankPercentiles) {
  // 1..100: median is rank 50 = 50, p95 rank 95 = 95, p99 = 99, max = 100.
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  auto p = summarize(v);
  EXPECT_EQ(p.count, 100u);
  EXPECT_DOUBLE_EQ(p.median, 50);
  EXPECT_DOUBLE_EQ(p.p95, 95);
  EXPECT_DOUBLE_EQ(p.p99, 99);
  EXPECT_DOUBLE_EQ(p.max, 100);
}

TEST(Summarize, EmptySingleAndNan) {
  EXPECT_EQ(summarize({}).count, 0u);
  EXPECT_DOUBLE_EQ(summarize({}).max, 0);
  auto one = summarize(std::vector<double>{7.5, std::nan("")});  // NaN ignored: one value is every percentile
  EXPECT_EQ(one.count, 1u);
  EXPECT_DOUBLE_EQ(one.median, 7.5);
  EXPECT_DOUBLE_EQ(one.p99, 7.5);
}

std::vector<MemorySample> ramp(int n, double kib_per_sample, int64_t base = 50'000) {
  std::vector<MemorySample> samples;
  for (int i = 0; i < n; ++i) {
    int64_t rss = base + static_cast<int64_t>(kib_per_sample * i);
    samples.push_back({static_cast<double>(i), rss, rss});
  }
  return samples;
}

TEST(AnalyzeMemory, SteadyLeakIsGrowing) {
  // 100 samples at 1 s, warm-up 5 s ignored: 95 samples rising 200 KiB each; quarter medians differ by
  // about 24 * 200 = 4.8 MiB, first to last about 14 MiB > max(4 MiB, 10 % of 55 MiB = 5.5 MiB).
  auto t = analyze_memory(ramp(100, 200));
  EXPECT_TRUE(t.evaluated);
  EXPECT_TRUE(t.growing);
  EXPECT_GT(t.growth_kib, 13'000);
  EXPECT_EQ(t.peak_hwm_kib, 50'000 + 99 * 200);
  EXPECT_EQ(t.first_rss_kib, 50'000 + 5 * 200);  // first sample at or after 5 s
}

TEST(AnalyzeMemory, FlatOrSmallGrowthIsNot) {
  EXPECT_FALSE(analyze_memory(ramp(100, 0)).growing);
  // 20 KiB a sample: about 1.4 MiB over the run, under the 4 MiB floor.
  EXPECT_FALSE(analyze_memory(ramp(100, 20)).growing);
}

TEST(AnalyzeMemory, StartupGrowthThenPlateauIsNot) {
  // Grows for the first 40 samples (after warm-up), then flat: quarters 3 and 4 are equal.
  std::vector<MemorySample> s;
  for (int i = 0; i < 100; ++i) {
    int64_t rss = 50'000 + 500 * std::min(i, 40);
    s.push_back({static_cast<double>(i), rss, rss});
  }
  auto t = analyze_memory(s);
  EXPECT_TRUE(t.evaluated);
  EXPECT_FALSE(t.growing);
}

TEST(AnalyzeMemory, LateStepToTheWorkingSetThenCreepIsNot) {
  // Warm-up 5 s, then 48 MiB until 20 s, a step to 97 MiB, then a creep of 10 KiB a sample: the
  // quarter medians rise every quarter and the last exceeds the first by far, but the second half
  // adds only about 0.4 MiB. A leak of the same total, spread evenly, is growing.
  std::vector<MemorySample> s;
  for (int i = 0; i < 100; ++i) {
    int64_t rss = i < 20 ? 48'000 : 97'000 + 10 * i;
    s.push_back({static_cast<double>(i), rss, rss});
  }
  auto t = analyze_memory(s);
  EXPECT_TRUE(t.evaluated);
  EXPECT_GT(t.growth_kib, 40'000);
  EXPECT_FALSE(t.growing);
  EXPECT_TRUE(analyze_memory(ramp(100, 520, 48'000)).growing);
}

TEST(AnalyzeMemory, TooFewSamplesAreNotJudged) {
  auto t = analyze_memory(ramp(12, 10'000));  // 7 samples after the 5 s warm-up
  EXPECT_FALSE(t.evaluated);
  EXPECT_FALSE(t.growing);
}

TEST(AnalyzeMemory, AWindowTooShortToTellAFillFromALeakIsNotJudged) {
  // A relay node killed 7 s after it began serving: 0.5 s samples rising from 88 to 102 MiB (the
  // working set a serving node holds) over the 14 samples after its warm-up. The same rise going on
  // over 30 s is judged, and growing.
  std::vector<MemorySample> short_run, long_run;
  for (int i = 0; i < 24; ++i) short_run.push_back({0.5 * i, 88'000 + 1'000 * i, 88'000 + 1'000 * i});
  for (int i = 0; i < 70; ++i) long_run.push_back({0.5 * i, 88'000 + 1'000 * i, 88'000 + 1'000 * i});
  const MemoryTrend cut = analyze_memory(short_run);
  EXPECT_FALSE(cut.evaluated);
  EXPECT_FALSE(cut.growing);
  EXPECT_EQ(cut.last_rss_kib, 88'000 + 23'000);
  const MemoryTrend judged = analyze_memory(long_run);
  EXPECT_TRUE(judged.evaluated);
  EXPECT_TRUE(judged.growing);
}

TEST(ParseProcStatus, ReadsKilobytes) {
  auto s = parse_proc_status("Name:\tfogbot-edge\nVmPeak:\t  300 kB\nVmHWM:\t   12345 kB\nVmRSS:\t    9876 kB\n");
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->vm_hwm_kib, 12345);
  EXPECT_EQ(s->vm_rss_kib, 9876);
  EXPECT_FALSE(parse_proc_status("Name: x\nVmRSS: 5 kB\n").has_value());  // no VmHWM (a zombie)
  EXPECT_FALSE(parse_proc_status("VmHWM: lots\nVmRSS: 5 kB\n").has_value());
}

TEST(IsCrash, OnlySignalsTheHarnessDidNotSend) {
  EXPECT_FALSE(is_crash(ExitStatus{false, 3, 0}, {}));          // an exit code is not a crash
  EXPECT_TRUE(is_crash(ExitStatus{true, 0, SIGSEGV}, {}));
  EXPECT_FALSE(is_crash(ExitStatus{true, 0, SIGKILL}, {SIGKILL}));
  EXPECT_TRUE(is_crash(ExitStatus{true, 0, SIGABRT}, {SIGTERM}));
  EXPECT_EQ(describe(ExitStatus{true, 0, SIGKILL}), "signal 9 (SIGKILL)");
  EXPECT_EQ(describe(ExitStatus{false, 2, 0}), "exit 2");
}

TEST(UnexplainedRejections, BudgetsExplainTheirReasons) {
  RejectBudget budget;
  budget.garbage = 100;
  budget.wrong_key = 10;
  budget.duplicated = 5;
  budget.out_of_order = 3;
  // 90 format rejections use 90 of the garbage, so 10 garbage + 10 wrong key = 20 explain auth
  // rejections: 25 bad_tag leaves 5 unexplained. replay 5 <= 5 duplicates; too_old 3 <= 3 late.
  std::map<std::string, uint64_t> rejected = {
      {"bad_magic", 60}, {"truncated", 30}, {"bad_tag", 25}, {"replay", 5}, {"too_old", 3}};
  auto u = unexplained_rejections(rejected, budget);
  ASSERT_EQ(u.size(), 1u);
  EXPECT_EQ(u["bad_tag"], 5u);
}

TEST(UnexplainedRejections, NothingExplainsWithoutABudgetAndUnknownReasonsNever) {
  auto u = unexplained_rejections({{"bad_magic", 2}, {"mystery", 1}, {"none", 0}}, RejectBudget{.garbage = 0});
  EXPECT_EQ(u["bad_magic"], 2u);
  EXPECT_EQ(u["mystery"], 1u);
  EXPECT_EQ(u.count("none"), 0u);
  RejectBudget lots{.garbage = 1000, .wrong_key = 1000, .replayed = 1000, .duplicated = 0, .out_of_order = 0};
  EXPECT_EQ(unexplained_rejections({{"mystery", 1}}, lots).size(), 1u);
  // Leftover replays explain too_old as well: 10 replayed, 4 replay rejections, 6 too_old.
  EXPECT_TRUE(unexplained_rejections({{"replay", 4}, {"too_old", 6}}, RejectBudget{.replayed = 10}).empty());
  EXPECT_EQ(unexplained_rejections({{"replay", 4}, {"too_old", 7}}, RejectBudget{.replayed = 10})["too_old"], 1u);
}

// A pickup started at 5 s; the box held clear from 44.5 s for 3 s (succeeded: 2 s held at 46.5 s,
// 41.5 s after the start) or for 0.5 s (not).
json edge_report(bool fell, double lean, bool succeeded, std::vector<double> explicit_stops) {
  return {{"fell", fell},
          {"peak_lean_rad", lean},
          {"pickup", {{"starts", 1}, {"first_start_s", 5.0}}},
          {"truth", {{"box_clear_max_s", succeeded ? 3.0 : 0.5}, {"box_clear_max_start_s", 44.5}}},
          {"stops", {{"explicit", explicit_stops}}},
          {"false_stops", 1},
          {"datagrams", {{"received", 1000}, {"rejected", {{"bad_magic", 4}}}}}};
}

TrialResult passing_trial() {
  TrialResult t;
  t.console_exit_code = 0;
  absorb_edge_report(t, edge_report(false, 0.08, true, {30, 45}), "edge");
  t.budgets["edge"].garbage = 4;
  return t;
}

TEST(Evaluate, AGoodTrialPasses) {
  auto t = passing_trial();
  evaluate(t, Criteria{.require_pickup = true});
  EXPECT_TRUE(t.passed()) << (t.failures.empty() ? "" : t.failures.front());
  EXPECT_TRUE(t.pickup_succeeded);
  EXPECT_DOUBLE_EQ(*t.pickup_time_s, 41.5);
  EXPECT_EQ(t.false_stops, 1u);
  EXPECT_EQ(t.rejected["edge"]["bad_magic"], 4u);
}

TEST(Evaluate, EachCriterionFails) {
  auto fails_with = [](auto mutate, const std::string& needle, Criteria criteria = {}) {
    auto t = passing_trial();
    mutate(t);
    evaluate(t, criteria);
    bool found = false;
    for (const auto& f : t.failures) found = found || f.find(needle) != std::string::npos;
    EXPECT_TRUE(found) << "expected a failure containing '" << needle << "'";
  };
  fails_with([](TrialResult& t) { absorb_edge_report(t, edge_report(true, 1.2, true, {}), "edge#2"); }, "fell");
  fails_with([](TrialResult& t) { t.budgets["edge"].garbage = 0; }, "unexplained bad_magic");
  fails_with([](TrialResult& t) { t.stops_ms["explicit"].push_back(1500); }, "explicit stop(s) over 1000 ms");
  fails_with([](TrialResult& t) { t.stops_ms["liveness"].push_back(400); }, "liveness stop(s) over 300 ms",
             Criteria{.stop_bound_ms = {{"liveness", 300}}});
  fails_with([](TrialResult& t) { t.console_exit_code = 1; }, "console script failed");
  fails_with([](TrialResult& t) { t.console_exit_code.reset(); }, "did not finish");
  fails_with([](TrialResult& t) { t.timed_out = true; }, "timed out");
  fails_with([](TrialResult& t) { t.pickup_succeeded = false; }, "no successful pickup", Criteria{.require_pickup = true});
  fails_with(
      [](TrialResult& t) {
        ProcessRecord p;
        p.name = "server";
        p.exit = ExitStatus{true, 0, SIGSEGV};
        p.crashed = true;
        t.processes.push_back(p);
      },
      "server crashed: signal 11");
  fails_with(
      [](TrialResult& t) {
        ProcessRecord p;
        p.name = "edge";
        p.memory.growing = true;
        p.memory.growth_kib = 9000;
        t.processes.push_back(p);
      },
      "memory keeps growing: +9000 KiB");
  fails_with(
      [](TrialResult& t) {
        ProcessRecord p;
        p.name = "console";
        p.report_expected = true;
        t.processes.push_back(p);
      },
      "console wrote no report");
  fails_with([](TrialResult& t) { absorb_edge_report(t, json{{"stops", json::object()}}, "edge#3"); },
             "lacks \"fell\"");
}

TEST(Evaluate, EdgeRestartsAccumulate) {
  // Two edge reports: falls OR-ed, lean maxed, stops and false stops summed.
  TrialResult t;
  absorb_edge_report(t, edge_report(false, 0.10, false, {30}), "edge");
  absorb_edge_report(t, edge_report(false, 0.25, true, {50, 60}), "edge#2");
  EXPECT_DOUBLE_EQ(t.peak_lean_rad, 0.25);
  EXPECT_EQ(t.stops_ms["explicit"].size(), 3u);
  EXPECT_EQ(t.false_stops, 2u);
  EXPECT_EQ(t.rejected["edge"]["bad_magic"], 8u);  // both instances grouped under "edge"
  EXPECT_TRUE(t.pickup_succeeded);
}

TEST(Evaluate, ReadsFogbotEdgeStopObjectsAndCountedStarts) {
  // fogbot-edge writes "stops": {"explicit": {"samples_ms": [...], "to_ramp_ms": {...}}} and its
  // pickup starts as a count; without a simulation's truth (hardware) no pickup is judged a success.
  TrialResult t;
  absorb_edge_report(t,
                     json{{"fell", false},
                          {"peak_lean_rad", 0.17},
                          {"pickup", {{"starts", 2}, {"first_start_s", 3.0}}},
                          {"stops", {{"explicit", {{"samples_ms", {1.4, 14.4}}, {"to_ramp_ms", {{"count", 2}}}}}}}},
                     "edge");
  EXPECT_TRUE(t.pickup_attempted);
  EXPECT_FALSE(t.pickup_succeeded);
  ASSERT_EQ(t.stops_ms["explicit"].size(), 2u);
  EXPECT_DOUBLE_EQ(t.stops_ms["explicit"][1], 14.4);
  EXPECT_TRUE(t.failures.empty());
}

// The trial after one edge report: a pickup first started at start_s (none: never), the box held
// clear for held_s from held_from_s.
TrialResult judged(std::optional<double> start_s, double held_s, double held_from_s) {
  TrialResult t;
  absorb_edge_report(t,
                     json{{"fell", false},
                          {"peak_lean_rad", 0.1},
                          {"pickup",
                           {{"starts", start_s ? 1 : 0}, {"first_start_s", start_s ? json(*start_s) : json(nullptr)}}},
                          {"truth", {{"box_clear_max_s", held_s}, {"box_clear_max_start_s", held_from_s}}}},
                     "edge");
  return t;
}

TEST(Evaluate, APickupSucceedsWhenTheBoxIsHeldClearTwoSecondsAfterTheStart) {
  // Started at 10 s, held clear from 30 s for 2.5 s: 2 s held at 32 s, 22 s after the start.
  auto t = judged(10.0, 2.5, 30.0);
  EXPECT_TRUE(t.pickup_attempted);
  EXPECT_TRUE(t.pickup_succeeded);
  EXPECT_DOUBLE_EQ(*t.pickup_time_s, 22.0);
  // Exactly 2 s is enough: from 30 s to 32 s.
  EXPECT_TRUE(judged(10.0, 2.0, 30.0).pickup_succeeded);
  // 1.9 s is not.
  t = judged(10.0, 1.9, 30.0);
  EXPECT_TRUE(t.pickup_attempted);
  EXPECT_FALSE(t.pickup_succeeded);
  EXPECT_FALSE(t.pickup_time_s.has_value());
}

TEST(Evaluate, OnlyTheTimeHeldClearAfterTheStartCounts) {
  // Held clear from 4 s to 7.5 s, started at 5 s: 2 s held after the start at 7 s (time 2 s).
  auto t = judged(5.0, 3.5, 4.0);
  EXPECT_TRUE(t.pickup_succeeded);
  EXPECT_DOUBLE_EQ(*t.pickup_time_s, 2.0);
  // Held clear from 1 s to 4 s, before a start at 5 s: no pickup of ours.
  EXPECT_FALSE(judged(5.0, 3.0, 1.0).pickup_succeeded);
  // Held clear from 4 s to 6.5 s, started at 5 s: only 1.5 s after the start.
  EXPECT_FALSE(judged(5.0, 2.5, 4.0).pickup_succeeded);
  // A box held clear without any pickup started is no pickup.
  t = judged(std::nullopt, 10.0, 1.0);
  EXPECT_FALSE(t.pickup_attempted);
  EXPECT_FALSE(t.pickup_succeeded);
}

// A pickup started at 10 s, held clear from 30 s (time 22 s), whose approach (first tick to the first
// grasp, on the edge's run clock) is given.
TrialResult judged_with_approach(const json& approach) {
  TrialResult t;
  absorb_edge_report(t,
                     json{{"fell", false},
                          {"peak_lean_rad", 0.1},
                          {"pickup", {{"starts", 1}, {"first_start_s", 10.0}}},
                          {"truth", {{"box_clear_max_s", 5.0}, {"box_clear_max_start_s", 30.0}, {"approach", approach}}}},
                     "edge");
  return t;
}

TEST(TimeAgainstLimit, TheApproachIsSetAgainstItsPathAtTheSpeedLimits) {
  // The grasp began at 26 s: a 16 s approach whose path takes 5 s at the limits; the other 6 s of
  // the 22 s pickup (grasp, lift, hold) count at their own time: 22 / (6 + 5) = 2.
  const auto t = judged_with_approach({{"grasp_start_s", 26.0}, {"path_m", 2.4}, {"rotation_rad", 1.0}, {"at_limit_s", 5.0}});
  ASSERT_TRUE(t.against_limit.has_value());
  EXPECT_DOUBLE_EQ(t.against_limit->approach_s, 16.0);
  EXPECT_DOUBLE_EQ(*t.against_limit->approach_ratio, 16.0 / 5.0);
  EXPECT_DOUBLE_EQ(t.against_limit->pickup_ratio, 2.0);
  EXPECT_DOUBLE_EQ(t.against_limit->path_m, 2.4);
  const json j = to_json(t);
  EXPECT_DOUBLE_EQ(j["pickup"]["against_limit"]["pickup_ratio"].get<double>(), 2.0);
}

TEST(TimeAgainstLimit, NothingToDriveHasNoApproachRatioAndNonsenseIsLeftOut) {
  // A robot already at the box: 0.05 s at the limits is no yardstick for the approach.
  auto t = judged_with_approach({{"grasp_start_s", 11.0}, {"path_m", 0.01}, {"rotation_rad", 0.0}, {"at_limit_s", 0.05}});
  ASSERT_TRUE(t.against_limit.has_value());
  EXPECT_FALSE(t.against_limit->approach_ratio.has_value());
  EXPECT_NEAR(t.against_limit->pickup_ratio, 22.0 / (21.0 + 0.05), 1e-12);
  // A grasp before the pickup started, or none at all: no figure.
  EXPECT_FALSE(judged_with_approach({{"grasp_start_s", 5.0}, {"at_limit_s", 3.0}}).against_limit.has_value());
  EXPECT_FALSE(judged_with_approach({{"grasp_start_s", nullptr}, {"at_limit_s", 3.0}}).against_limit.has_value());
  EXPECT_TRUE(judged_with_approach({{"grasp_start_s", 26.0}, {"at_limit_s", 3.0}}).pickup_succeeded);
}

TEST(TimeAgainstLimit, TheSummaryQuotesTheMedianRatioWithItsSpread) {
  std::vector<TrialResult> trials;
  for (double at_limit : {2.0, 5.0, 8.0}) {
    auto t = judged_with_approach({{"grasp_start_s", 26.0}, {"path_m", 1.0}, {"rotation_rad", 0.0}, {"at_limit_s", at_limit}});
    evaluate(t, {.require_console_success = false});
    trials.push_back(t);
  }
  RunInfo info{.scenario = "anywhere", .profile = "lte", .seed = 1, .trials = 3, .jobs = 1};
  const json r = run_report(info, trials);
  const json& ratio = r["summary"]["against_limit"]["pickup_ratio"];
  EXPECT_EQ(ratio["count"].get<std::size_t>(), 3u);
  EXPECT_DOUBLE_EQ(ratio["median"].get<double>(), 2.0);          // 22 / 11
  EXPECT_DOUBLE_EQ(ratio["max"].get<double>(), 22.0 / 8.0);      // the 2 s path
  EXPECT_DOUBLE_EQ(ratio["min"].get<double>(), 22.0 / 14.0);     // the 8 s path
  EXPECT_DOUBLE_EQ(r["summary"]["against_limit"]["approach_ratio"]["median"].get<double>(), 16.0 / 5.0);
  EXPECT_NE(run_table(info, trials).find("speed limits: median 2.00x"), std::string::npos);
}

TEST(RunReport, SummaryAndTable) {
  auto a = passing_trial();
  a.index = 0;
  evaluate(a, {});
  auto b = passing_trial();
  b.index = 1;
  b.fell = true;
  b.hops["edge_to_server"] = HopCounters{.sent = 100, .delivered = 90, .lost = 10};
  evaluate(b, {});
  RunInfo info{.scenario = "static", .profile = "lte", .seed = 3, .trials = 2, .jobs = 2};
  auto r = run_report(info, {a, b});
  EXPECT_FALSE(r["passed"].get<bool>());
  EXPECT_EQ(r["summary"]["passed"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(r["summary"]["success_rate"].get<double>(), 0.5);
  EXPECT_EQ(r["summary"]["falls"].get<int>(), 1);
  // Stop latencies pooled over both trials: 30, 45, 30, 45 -> median (rank 2) 30, max 45.
  EXPECT_DOUBLE_EQ(r["summary"]["stop_latency_ms"]["explicit"]["median"].get<double>(), 30);
  EXPECT_DOUBLE_EQ(r["summary"]["stop_latency_ms"]["explicit"]["max"].get<double>(), 45);
  EXPECT_EQ(r["summary"]["hops"]["edge_to_server"]["lost"].get<uint64_t>(), 10u);
  EXPECT_EQ(r["trials"].size(), 2u);
  std::string table = run_table(info, {a, b});
  EXPECT_NE(table.find("1/2 passed"), std::string::npos);
  EXPECT_NE(table.find("FAIL"), std::string::npos);
  EXPECT_NE(table.find("edge_to_server"), std::string::npos);
}

TEST(RunReport, TrialsAreBinnedByTheirStartPose) {
  // Three trials with the edge's truth.start: 0.8 m at 10 deg and 4.2 m at -120 deg (passed), 4.9 m
  // at 179 deg (its pickup failed). Bins: distance 0.6-1.5 / 1.5-3.0 / 3.0-5.0 m by |bearing| 0-30 /
  // 30-90 / 90-180 deg, 9 in all; the last distance bin includes 5.0, |-120| falls in 90-180.
  auto with_start = [](double distance, double bearing, bool succeeded, int index) {
    TrialResult t;
    t.index = index;
    t.console_exit_code = 0;
    json report = edge_report(false, 0.05, succeeded, {});
    report["truth"]["start"] = {{"distance_m", distance}, {"off_normal_deg", 20.0}, {"bearing_deg", bearing}};
    absorb_edge_report(t, report, "edge");
    t.budgets["edge"].garbage = 4;
    Criteria criteria;
    criteria.require_pickup = true;
    evaluate(t, criteria);
    return t;
  };
  const std::vector<TrialResult> trials{with_start(0.8, 10, true, 0), with_start(4.2, -120, true, 1),
                                        with_start(5.0, 179, false, 2)};
  ASSERT_TRUE(trials[0].start.has_value());
  EXPECT_DOUBLE_EQ(trials[0].start->off_normal_deg, 20.0);
  RunInfo info{.scenario = "anywhere", .profile = "lte-bad", .seed = 3, .trials = 3, .jobs = 2};
  const auto r = run_report(info, trials);
  const json& bins = r["summary"]["by_start"];
  ASSERT_EQ(bins.size(), 9u);
  auto bin = [&](const std::string& distance, const std::string& bearing) {
    for (const auto& b : bins) {
      if (b["distance"] == distance && b["bearing"] == bearing) return b;
    }
    ADD_FAILURE() << "no bin " << distance << " " << bearing;
    return json::object();
  };
  EXPECT_EQ(bin("0.6-1.5 m", "0.0-30.0 deg")["passed"].get<int>(), 1);
  const json far = bin("3.0-5.0 m", "90.0-180.0 deg");
  EXPECT_EQ(far["trials"].get<int>(), 2);
  EXPECT_EQ(far["passed"].get<int>(), 1);
  EXPECT_EQ(far["pickups_succeeded"].get<int>(), 1);
  EXPECT_EQ(bin("1.5-3.0 m", "30.0-90.0 deg")["trials"].get<int>(), 0);
  EXPECT_EQ(r["trials"][1]["start"]["bearing_deg"].get<double>(), -120.0);
  EXPECT_NE(run_table(info, trials).find("by start"), std::string::npos);
  // Trials without a start pose (no simulated box) leave the summary without bins.
  EXPECT_FALSE(run_report(info, {passing_trial()})["summary"].contains("by_start"));
}

// An edge report's relay section: attached to node 1 at 100 s, moved to node 2 at 107.02 s (the
// fault at 106 s, the 1 s link time-out), the first drive obeyed through node 2 at `first_drive_s`;
// node 1's last command that acted arrived at `node1_last_s`, and 40 of its datagrams were dropped.
json relay_report(std::optional<double> first_drive_s, double node1_last_s) {
  json moved = {{"node", 2}, {"epoch", 1001}, {"started_mono_s", 107.02}, {"accepted_mono_s", 107.03},
                {"first_drive_mono_s", first_drive_s ? json(*first_drive_s) : json(nullptr)}};
  json report = edge_report(false, 0.05, true, {});
  report["relay"] = {
      {"attached", 2},
      {"moves", 1},
      {"nodes",
       {{{"id", 1}, {"dropped", {{"other_node", 38}, {"wrong_address", 2}}}, {"last_command_mono_s", node1_last_s}},
        {{"id", 2}, {"dropped", {{"other_node", 0}, {"wrong_address", 0}}}, {"last_command_mono_s", 120.0}}}},
      {"attachments",
       {{{"node", 1}, {"epoch", 1000}, {"started_mono_s", 100.0}, {"first_drive_mono_s", 101.0}}, moved}}};
  return report;
}

TrialResult failover_trial(const json& report) {
  TrialResult t;
  t.console_exit_code = 0;
  t.failover = FailoverOutcome{};
  t.failover->variant = "drive";
  t.failover->node_id = 1;
  t.failover->fault_mono_s = 106.0;
  absorb_edge_report(t, report, "edge");
  absorb_failover_report(t, report);
  t.budgets["edge"].garbage = 4;
  return t;
}

TEST(Failover, ControlBackIsTheFirstDriveThroughTheNewNodeAfterTheFault) {
  auto t = failover_trial(relay_report(107.55, 105.99));
  evaluate(t, Criteria{});
  EXPECT_TRUE(t.passed()) << (t.failures.empty() ? "" : t.failures.front());
  const FailoverOutcome& f = *t.failover;
  EXPECT_EQ(f.attached_at_fault, 1u);
  EXPECT_EQ(f.moved_to, 2u);
  EXPECT_DOUBLE_EQ(*f.moved_mono_s, 107.02);
  EXPECT_NEAR(*f.control_back_s, 1.55, 1e-9);  // 107.55 - 106.0
  EXPECT_FALSE(f.old_node_obeyed_after_move_s);  // 105.99 < 107.02
  EXPECT_EQ(f.old_node_dropped, 40u);            // 38 + 2
  const json j = to_json(t);
  EXPECT_NEAR(j["failover"]["control_back_s"].get<double>(), 1.55, 1e-9);
  EXPECT_EQ(j["failover"]["moved_to"], 2);
}

TEST(Failover, EachCriterionFails) {
  auto fails_with = [](TrialResult t, const std::string& needle) {
    evaluate(t, Criteria{});
    bool found = false;
    for (const auto& f : t.failures) found = found || f.find(needle) != std::string::npos;
    EXPECT_TRUE(found) << needle << "; got: " << (t.failures.empty() ? "(none)" : t.failures.front());
  };
  // 2.5 s after the fault: over the 2 s bound.
  fails_with(failover_trial(relay_report(108.5, 105.99)), "control came back 2.50 s after the fault (bound 2.0 s)");
  fails_with(failover_trial(relay_report(std::nullopt, 105.99)), "control never came back through node 2");
  // Node 1's command acted 0.48 s after the edge moved off it (107.5 - 107.02).
  fails_with(failover_trial(relay_report(107.55, 107.5)), "node 1's command was obeyed 0.480 s after the edge moved off it");
  // No attachment after the fault: the edge stayed.
  json stayed = relay_report(107.55, 105.99);
  stayed["relay"]["attachments"].erase(1);
  fails_with(failover_trial(stayed), "the edge never attached to another node after the fault on node 1");
  // The robot had left node 1 before the fault (to node 3 at 103 s): the fault missed it.
  json elsewhere = relay_report(107.55, 105.99);
  elsewhere["relay"]["attachments"].insert(elsewhere["relay"]["attachments"].begin() + 1,
                                           json{{"node", 3}, {"started_mono_s", 103.0}});
  fails_with(failover_trial(elsewhere), "the robot was attached to node 3, not node 1, when the fault came");
  json no_relay = relay_report(107.55, 105.99);
  no_relay.erase("relay");
  fails_with(failover_trial(no_relay), "the edge report has no relay section");
  TrialResult never = failover_trial(relay_report(107.55, 105.99));
  never.failover->fault_mono_s.reset();
  fails_with(never, "the failover fault was never injected");
}

TEST(Failover, APickupVariantMustCompleteItsPickup) {
  auto t = failover_trial(relay_report(107.55, 105.99));
  t.failover->variant = "pickup";
  t.pickup_succeeded = false;
  evaluate(t, Criteria{.require_pickup = true});
  EXPECT_FALSE(t.passed());
}

TEST(Failover, TheSummaryPoolsControlBackAndCountsViolations) {
  auto a = failover_trial(relay_report(107.5, 105.99));  // back 1.5 s
  a.index = 0;
  evaluate(a, {});
  auto b = failover_trial(relay_report(107.2, 107.3));  // back 1.2 s, node 1 obeyed after the move
  b.index = 1;
  b.failover->variant = "pickup";
  evaluate(b, {});
  RunInfo info{.scenario = "failover", .profile = "lte", .seed = 3, .trials = 2, .jobs = 1};
  const json r = run_report(info, {a, b});
  const json& f = r["summary"]["failover"];
  EXPECT_EQ(f["trials"], 2);
  // Control back 1.2 and 1.5 s: median (nearest rank 1 of 2) 1.2, max 1.5.
  EXPECT_NEAR(f["control_back_s"]["median"].get<double>(), 1.2, 1e-9);
  EXPECT_NEAR(f["control_back_s"]["max"].get<double>(), 1.5, 1e-9);
  EXPECT_EQ(f["old_node_obeyed_after_move"], 1);
  EXPECT_EQ(f["pickups"]["trials"], 1);
  EXPECT_EQ(f["pickups"]["succeeded"], 1);
  const std::string table = run_table(info, {a, b});
  EXPECT_NE(table.find("failover: control back after the fault, s: n 2, median 1.20"), std::string::npos) << table;
  EXPECT_NE(table.find("old node obeyed after the move 1"), std::string::npos) << table;
}

}  // namespace
}  // namespace fogbot::scenario
