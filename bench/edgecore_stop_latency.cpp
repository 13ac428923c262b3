// fogbot-bench-stop-latency: stop latency and false stops of the edge command core, in virtual time.
//
// An operator holds a drive key (teleop) for seeded random durations, then releases: in explicit-stop
// runs the console sends 3 stop copies, in no-stop runs it simply stops sending. Every packet passes
// through the netsim impairment model (profiles lan, wifi, lte, lte-bad); the CommandUnit is ticked
// at 200 Hz (bench/stop_latency_sim.hpp). Each (send rate, profile, stop variant) is run with the
// paper's fixed 250 ms window (the baseline) and with the adaptive window on the same packet fates
// (same seed and send sequence, so the comparison is paired). The no-stop runs are measured against
// oracles (bench/stop_latency_oracle.hpp): the shortest window a detector could use on the same
// fates within the 0.1 % false-stop budget. The yardstick of the summary is the send-time oracle's
// window replayed through the same 200 Hz core (its deadline from the send time of the newest packet,
// as a fixed window): what any edge detector could reach, paying the tick and the refusal of old
// copies; the continuous-time send-time oracle and the all-arrivals bound are extra columns. Then: the cold start (how soon the window settles), the
// 4 Hz IBVS (pickup) source, the false-stop budget's trade-off under lte, and the CPU cost.
//
// Loss detection = ramp start minus the arrival of the last new drive packet (its newest seq): the
// last packet that may extend a window. Stop latency = release to ramp start (the first tick whose
// set-point is lower than the tick before). False stop = a window expiring while the operator holds.
//
// JSON on stdout; the summary table (markdown) on stderr.
// Usage: fogbot-bench-stop-latency [holds_per_run (default 1500)] [seed (default 1), or seeds A-B whose
//        runs are pooled: holds, held seconds and false stops together, one oracle over all of them]
//        [profiles separated by '|' (default "lan|wifi|lte|lte-bad"; netsim specs such as
//         "lte,loss=0" are accepted)] [send rates in Hz separated by '|' (default "50|100|200")]
//        [the adaptive model's budget fraction (default: the configuration's)]
//        fogbot-bench-stop-latency calibration [seeds A-B] [profiles] [send rates] [drive s per seed
//        (default 3000)] [budget fraction]: the loss model's aimed false stops against the measured
//        ones (bench/stop_latency_calibration.hpp), by loss bursts seen.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/stop_latency_calibration.hpp"
#include "bench/stop_latency_oracle.hpp"
#include "bench/stop_latency_sim.hpp"
#include "common/percentiles.hpp"
#include "edge_agent/core/false_stop_model.hpp"
#include "protocol/codec.hpp"

namespace {

using fogbot::bench::kTickUs;
using fogbot::bench::Oracles;
using fogbot::bench::RunResult;
using fogbot::bench::RunSpec;
using fogbot::edge::CommandUnit;
using fogbot::edge::DriveCommand;
using fogbot::edge::EdgeConfig;
using fogbot::edge::LivenessMode;
using fogbot::edge::Source;
using fogbot::edge::TickOutput;
using nlohmann::json;

constexpr double kBudgetPerS = 1e-3;  // the false-stop budget: 0.1 % of held seconds
constexpr std::size_t kUdpIpHeaderBytes = 28;

// A teleop drive datagram as the console sends it (authenticated header and payload), plus IPv4 and
// UDP headers: what one packet costs on the wire.
std::size_t drive_datagram_bytes() {
  fogbot::protocol::Header header;
  header.type = fogbot::protocol::MessageType::drive;
  header.sender_id = 1;
  header.seq = 1;
  fogbot::protocol::Drive drive;
  drive.deadman = true;
  drive.ttl_ms = 500;
  std::array<std::uint8_t, fogbot::protocol::kMaxDatagramBytes> out{};
  return fogbot::protocol::encode(header, drive, fogbot::protocol::Key{}, out);
}

json summary(const std::vector<double>& values) {
  const fogbot::stats::Percentiles p = fogbot::stats::summarize(values);
  if (p.count == 0) return json{{"n", 0}};
  return json{{"n", p.count}, {"median", p.median}, {"p95", p.p95}, {"p99", p.p99}, {"max", p.max}, {"min", p.min}};
}

double median_of(const std::vector<double>& v) { return v.empty() ? std::nan("") : fogbot::stats::percentile(v, 0.5); }

double false_stop_pct(const RunResult& r) {
  return r.held_s > 0 ? 100.0 * static_cast<double>(r.false_stops) / r.held_s : 0.0;
}

// The model's budget fraction for every adaptive run (0: the configuration's default).
double g_budget_fraction = 0.0;

// Several runs (seeds) of one spec as one: their holds, held seconds and false stops together.
RunResult pooled(const std::vector<RunResult>& runs) {
  RunResult out;
  auto append = [](std::vector<double>& to, const std::vector<double>& from) {
    to.insert(to.end(), from.begin(), from.end());
  };
  for (const RunResult& r : runs) {
    append(out.ramp_start_ms, r.ramp_start_ms);
    append(out.zero_ms, r.zero_ms);
    append(out.edge_reaction_ms, r.edge_reaction_ms);
    append(out.detect_ms, r.detect_ms);
    append(out.detect_fresh_ms, r.detect_fresh_ms);
    for (const double t : r.false_stop_at_s) out.false_stop_at_s.push_back(out.held_s + t);
    out.false_stops += r.false_stops;
    out.held_s += r.held_s;
    out.all_stop_copies_lost += r.all_stop_copies_lost;
    out.holds_measured += r.holds_measured;
    out.status = r.status;
  }
  return out;
}

// Runs one spec once per seed.
std::vector<RunResult> run_seeds(RunSpec spec, const std::vector<uint64_t>& seeds) {
  std::vector<RunResult> out;
  for (const uint64_t seed : seeds) {
    spec.seed = seed;
    out.push_back(fogbot::bench::run(spec));
  }
  return out;
}

// The smallest and largest false-stop share (% of held seconds) of the seeds' runs.
std::pair<double, double> false_stop_range(const std::vector<RunResult>& runs) {
  double low = INFINITY, high = -INFINITY;
  for (const RunResult& r : runs) {
    low = std::min(low, false_stop_pct(r));
    high = std::max(high, false_stop_pct(r));
  }
  return {low, high};
}

EdgeConfig edge_config(LivenessMode mode) {
  EdgeConfig config;
  config.mode = mode;
  if (g_budget_fraction > 0.0) config.adaptive.model_budget_fraction = g_budget_fraction;
  return config;
}

json to_json(const RunSpec& spec, const RunResult& r) {
  return json{{"mode", fogbot::edge::to_string(spec.edge.mode)},
              {"window_ms", spec.edge.mode == LivenessMode::fixed ? static_cast<double>(spec.edge.fixed_window_us) * 1e-3
                                                                  : std::nan("")},
              {"holds", spec.holds},
              {"holds_measured", r.holds_measured},
              {"held_s", r.held_s},
              {"release_to_ramp_start_ms", summary(r.ramp_start_ms)},
              {"release_to_zero_ms", summary(r.zero_ms)},
              {"edge_reaction_after_first_stop_copy_ms", summary(r.edge_reaction_ms)},
              {"loss_detection_after_last_fresh_arrival_ms", summary(r.detect_fresh_ms)},
              {"loss_detection_after_last_arrival_ms", summary(r.detect_ms)},
              {"false_stops", r.false_stops},
              {"false_stops_pct_of_held_s", false_stop_pct(r)},
              {"false_stops_in_first_60_held_s",
               std::count_if(r.false_stop_at_s.begin(), r.false_stop_at_s.end(), [](double t) { return t < 60.0; })},
              {"all_stop_copies_lost", r.all_stop_copies_lost},
              {"final_window_ms", static_cast<double>(r.status.window_us) * 1e-3},
              {"counters",
               {{"received", r.status.received},
                {"lost", r.status.lost},
                {"reordered", r.status.reordered},
                {"duplicated", r.status.duplicated},
                {"stale", r.status.stale},
                {"fenced", r.status.fenced}}}};
}

json oracle_json(const fogbot::bench::OracleWindow& o) {
  return json{{"window_ms", o.window_ms},
              {"loss_detection_after_last_fresh_arrival_median_ms", o.detect_fresh_median_ms},
              {"release_to_deadline_median_ms", o.release_median_ms}};
}

json oracles_json(const Oracles& o) {
  json at = json::array();
  for (const auto& [window, pct] : o.all_arrivals_at) at.push_back(json{{"window_ms", window}, {"false_stops_pct_of_held_s", pct}});
  return json{{"held_s", o.held_s},
              {"budget_pct_of_held_s", 100.0 * kBudgetPerS},
              {"allowed_false_stops", o.allowed_false_stops},
              {"all_arrivals", oracle_json(o.all_arrivals)},
              {"fresh_arrivals", oracle_json(o.fresh_arrivals)},
              {"send_time", oracle_json(o.send_time)},
              {"all_arrivals_false_stops_at", at}};
}

// The no-stop runs of one (rate, profile): fixed 250 ms and adaptive, the oracles on the adaptive
// runs' fates (the same fates as the fixed runs': they depend only on the seed and the sends), and two
// of the oracles' windows replayed through the same 200 Hz core: the send-time oracle's (the
// yardstick: what any edge detector could reach, paying the tick and the refusal of old copies) and
// the fresh-arrivals oracle's (the best the fixed mode could have had).
struct NoStop {
  json entry;
  json row;
};

NoStop no_stop(const std::string& profile, int64_t period_us, int holds, const std::vector<uint64_t>& seeds,
               std::size_t wire_bytes) {
  RunSpec spec{profile, edge_config(LivenessMode::fixed), false, Source::teleop, period_us, 0, 0.3, 4.0, holds,
               seeds.front()};
  spec.packet_bytes = wire_bytes;
  const RunResult fixed = pooled(run_seeds(spec, seeds));
  const json fixed_json = to_json(spec, fixed);
  spec.edge = edge_config(LivenessMode::adaptive);
  const std::vector<RunResult> adaptive_runs = run_seeds(spec, seeds);
  std::vector<const RunResult*> adaptive_pointers;
  for (const RunResult& r : adaptive_runs) adaptive_pointers.push_back(&r);
  const Oracles o = fogbot::bench::oracles(adaptive_pointers, kBudgetPerS);
  const RunResult adaptive = pooled(adaptive_runs);
  const auto [adaptive_fs_low, adaptive_fs_high] = false_stop_range(adaptive_runs);
  const RunResult send_core = pooled(fogbot::bench::through_core(spec, adaptive_pointers, o.send_time.window_ms,
                                                                 fogbot::bench::CoreDeadline::from_send_time));
  const RunResult best_fixed = pooled(fogbot::bench::through_core(
      spec, adaptive_pointers, o.fresh_arrivals.window_ms, fogbot::bench::CoreDeadline::from_fresh_arrival));

  const double fixed_detect = median_of(fixed.detect_fresh_ms);
  const double adaptive_detect = median_of(adaptive.detect_fresh_ms);
  const double send_core_detect = median_of(send_core.detect_fresh_ms);
  const double x_sooner = fixed_detect / adaptive_detect;
  const double all_arrivals_ratio = 250.0 / o.all_arrivals.window_ms;
  const double send_ratio = fixed_detect / o.send_time.detect_fresh_median_ms;
  const double send_core_ratio = fixed_detect / send_core_detect;
  const double best_fixed_ratio = fixed_detect / median_of(best_fixed.detect_fresh_ms);
  const double packets_per_s = 1e6 / static_cast<double>(period_us);
  NoStop out;
  out.entry["fixed_250ms"] = fixed_json;
  out.entry["adaptive"] = to_json(spec, adaptive);
  out.entry["adaptive"]["window_ms"] = nullptr;
  RunSpec core_spec = spec;
  core_spec.edge.mode = LivenessMode::fixed;
  out.entry["send_time_oracle_through_core"] = to_json(core_spec, send_core);
  out.entry["send_time_oracle_through_core"]["mode"] = "fixed, from the send time";
  out.entry["send_time_oracle_through_core"]["window_ms"] = o.send_time.window_ms;
  out.entry["best_fixed_window"] = to_json(core_spec, best_fixed);
  out.entry["best_fixed_window"]["window_ms"] = o.fresh_arrivals.window_ms;
  out.entry["oracles"] = oracles_json(o);
  out.row = json{{"send_hz", packets_per_s},
                 {"profile", profile},
                 {"bytes_per_s", packets_per_s * static_cast<double>(wire_bytes)},
                 {"fixed_detect_ms", fixed_detect},
                 {"adaptive_detect_ms", adaptive_detect},
                 {"adaptive_x_sooner", x_sooner},
                 {"send_time_oracle_through_core_window_ms", o.send_time.window_ms},
                 {"send_time_oracle_through_core_detect_ms", send_core_detect},
                 {"send_time_oracle_through_core_x", send_core_ratio},
                 {"share_of_send_time_oracle_through_core", x_sooner / send_core_ratio},
                 {"send_time_oracle_through_core_false_stops_pct", false_stop_pct(send_core)},
                 {"adaptive_false_stops_pct", false_stop_pct(adaptive)},
                 {"adaptive_false_stops_pct_seed_range", {adaptive_fs_low, adaptive_fs_high}},
                 {"fixed_false_stops_pct", false_stop_pct(fixed)},
                 {"send_time_oracle_x", send_ratio},
                 {"share_of_send_time_oracle", x_sooner / send_ratio},
                 {"all_arrivals_bound_window_ms", o.all_arrivals.window_ms},
                 {"all_arrivals_bound_x", all_arrivals_ratio},
                 {"share_of_all_arrivals_bound", x_sooner / all_arrivals_ratio},
                 {"best_fixed_through_core_x", best_fixed_ratio},
                 {"best_fixed_through_core_false_stops_pct", false_stop_pct(best_fixed)},
                 {"release_to_ramp_fixed_ms", median_of(fixed.ramp_start_ms)},
                 {"release_to_ramp_adaptive_ms", median_of(adaptive.ramp_start_ms)},
                 {"release_to_ramp_send_time_oracle_through_core_ms", median_of(send_core.ramp_start_ms)}};
  return out;
}

json explicit_stop(const std::string& profile, int64_t period_us, int holds, const std::vector<uint64_t>& seeds,
                   std::size_t wire_bytes) {
  RunSpec spec{profile, edge_config(LivenessMode::fixed), true, Source::teleop, period_us, 0, 0.3, 4.0, holds,
               seeds.front()};
  spec.packet_bytes = wire_bytes;
  json entry;
  entry["fixed_250ms"] = to_json(spec, pooled(run_seeds(spec, seeds)));
  spec.edge = edge_config(LivenessMode::adaptive);
  entry["adaptive"] = to_json(spec, pooled(run_seeds(spec, seeds)));
  return entry;
}

// From cold starts (a new unit, one seed each), continuous driving for kColdDriveS: when the window
// settles and what the false stops on the way are. Settled = the median of the window over the second
// half of the drive; converged = the first time after which the window stays within 10 % of it.
constexpr int kColdStartSeeds = 20;
constexpr double kColdDriveS = 300.0;

json cold_starts_json(const std::string& profile, int64_t period_us, uint64_t first_seed) {
  std::vector<double> converged_s, settled_ms, at_10s_ms;
  std::array<int64_t, 3> within{};  // false stops in the first 10, 30 and 60 s, over all seeds
  constexpr std::array<double, 3> kWithinS{10.0, 30.0, 60.0};
  int64_t total = 0;
  int64_t seeds_with_one_in_60s = 0;
  for (int i = 0; i < kColdStartSeeds; ++i) {
    RunSpec spec{profile, edge_config(LivenessMode::adaptive), false, Source::teleop, period_us, 0, 0.3, 4.0, 1,
                 first_seed + static_cast<uint64_t>(i)};
    const fogbot::bench::ColdStart c = fogbot::bench::cold_start(spec, kColdDriveS);
    std::vector<double> tail;
    double at_10s = c.window_ms.empty() ? std::nan("") : c.window_ms.front();
    for (std::size_t k = 0; k < c.at_s.size(); ++k) {
      if (c.at_s[k] >= kColdDriveS / 2.0) tail.push_back(c.window_ms[k]);
      if (c.at_s[k] <= 10.0) at_10s = c.window_ms[k];
    }
    const double settled = median_of(tail);
    double converged = 0.0;
    for (std::size_t k = c.at_s.size(); k-- > 0;) {
      if (std::abs(c.window_ms[k] - settled) > 0.1 * settled) {
        converged = k + 1 < c.at_s.size() ? c.at_s[k + 1] : kColdDriveS;
        break;
      }
    }
    converged_s.push_back(converged);
    settled_ms.push_back(settled);
    at_10s_ms.push_back(at_10s);
    for (std::size_t w = 0; w < kWithinS.size(); ++w) {
      within[w] += std::count_if(c.false_stop_at_s.begin(), c.false_stop_at_s.end(),
                                 [&](double t) { return t < kWithinS[w]; });
    }
    seeds_with_one_in_60s +=
        std::any_of(c.false_stop_at_s.begin(), c.false_stop_at_s.end(), [](double t) { return t < 60.0; });
    total += static_cast<int64_t>(c.false_stop_at_s.size());
  }
  return json{{"send_hz", 1e6 / static_cast<double>(period_us)},
              {"profile", profile},
              {"seeds", kColdStartSeeds},
              {"first_seed", first_seed},
              {"drive_s", kColdDriveS},
              {"within_10pct_of_settled_after_s", summary(converged_s)},
              {"settled_window_ms", summary(settled_ms)},
              {"window_at_10s_ms", summary(at_10s_ms)},
              {"false_stops_first_10s", within[0]},
              {"false_stops_first_30s", within[1]},
              {"false_stops_first_60s", within[2]},
              {"cold_starts_with_a_false_stop_in_60s", seeds_with_one_in_60s},
              {"false_stops_total", total},
              {"false_stops_pct_of_driven_s", 100.0 * static_cast<double>(total) / (kColdDriveS * kColdStartSeeds)}};
}

// CPU cost of tick() with a 50 Hz source, in nanoseconds per tick, median and p99 over batches.
json tick_cost() {
  CommandUnit unit{EdgeConfig{}};
  std::vector<double> per_tick_ns;
  int64_t now = 0;
  uint64_t seq = 0;
  for (int batch = 0; batch < 200; ++batch) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < 1000; ++i, now += kTickUs) {
      if (now % 20000 == 0) {
        DriveCommand command;
        command.seq = ++seq;
        command.sent_us = now;
        command.linear_mps = 0.4F;
        command.deadman = true;
        command.ttl_ms = 500;
        unit.on_drive(command, now);
      }
      const TickOutput out = unit.tick(now);
      if (out.event_count > kTickUs) std::abort();  // keeps the call from being optimised away
    }
    const auto elapsed = std::chrono::steady_clock::now() - start;
    per_tick_ns.push_back(
        static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(elapsed).count()) / 1000.0);
  }
  // The heaviest refresh of the send window: a 200 Hz source under lte-bad-like statistics, whose
  // window spans ~48 packets (every refresh_packets packets, not every tick).
  fogbot::edge::ArrivalModel model;
  model.period_us = 5000.0;
  model.delay_mean_us = 150000.0;
  model.spread_us = 64000.0;
  model.burst_start = 0.034;
  model.burst_continue = 0.7;
  model.burst_continue_weight = 2000.0;
  std::vector<double> refresh_us;
  double sink = 0.0;
  for (int i = 0; i < 200; ++i) {
    const auto start = std::chrono::steady_clock::now();
    sink += fogbot::edge::shortest_window_us(model, 5e-6 * (1.0 + 1e-3 * i), 5000.0, 600000.0, 25.0);
    const auto elapsed = std::chrono::steady_clock::now() - start;
    refresh_us.push_back(static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(elapsed).count()) * 1e-3);
  }
  if (!(sink > 0.0)) std::abort();
  return json{{"tick_plus_drive_ns", summary(per_tick_ns)}, {"send_window_refresh_200hz_lte_bad_us", summary(refresh_us)}};
}

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (begin <= list.size()) {
    const std::size_t end = std::min(list.find('|', begin), list.size());
    if (end > begin) out.push_back(list.substr(begin, end - begin));
    begin = end + 1;
  }
  return out;
}

// "N" or "A-B" (A <= B, at most 100 seeds): the seeds whose runs are pooled.
std::vector<uint64_t> parse_seeds(const std::string& text) {
  auto number = [&](const std::string& part) {
    if (part.empty() || part.find_first_not_of("0123456789") != std::string::npos) {
      throw std::invalid_argument("seed must be N or A-B with A <= B, got '" + text + "'");
    }
    return static_cast<uint64_t>(std::stoull(part));
  };
  const std::size_t dash = text.find('-');
  const uint64_t first = number(text.substr(0, dash));
  const uint64_t last = dash == std::string::npos ? first : number(text.substr(dash + 1));
  if (last < first || last - first >= 100) {
    throw std::invalid_argument("seed range must be A-B with A <= B and at most 100 seeds, got '" + text + "'");
  }
  std::vector<uint64_t> seeds;
  for (uint64_t s = first; s <= last; ++s) seeds.push_back(s);
  return seeds;
}

void print_table(const json& rows, const json& cold) {
  std::fprintf(stderr,
               "| send Hz | profile | bytes/s | adaptive, x sooner than 250 ms | send-time oracle through the core | "
               "share of it | adaptive false stops, mean [seeds' range] | the oracle's through the core | "
               "send-time oracle (continuous time) | all-arrivals bound | "
               "release to ramp in silence, fixed / adaptive / oracle through the core |\n"
               "|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const json& r : rows) {
    std::fprintf(stderr,
                 "| %.0f | %s | %.0f | %.2fx | %.2fx (%.1f ms) | %.2f | %.3f %% [%.3f, %.3f] | %.3f %% | %.2fx | %.2fx (%.1f ms) | "
                 "%.0f / %.0f / %.0f ms |\n",
                 r["send_hz"].get<double>(), r["profile"].get<std::string>().c_str(), r["bytes_per_s"].get<double>(),
                 r["adaptive_x_sooner"].get<double>(), r["send_time_oracle_through_core_x"].get<double>(),
                 r["send_time_oracle_through_core_window_ms"].get<double>(),
                 r["share_of_send_time_oracle_through_core"].get<double>(), r["adaptive_false_stops_pct"].get<double>(),
                 r["adaptive_false_stops_pct_seed_range"][0].get<double>(),
                 r["adaptive_false_stops_pct_seed_range"][1].get<double>(),
                 r["send_time_oracle_through_core_false_stops_pct"].get<double>(), r["send_time_oracle_x"].get<double>(),
                 r["all_arrivals_bound_x"].get<double>(), r["all_arrivals_bound_window_ms"].get<double>(),
                 r["release_to_ramp_fixed_ms"].get<double>(), r["release_to_ramp_adaptive_ms"].get<double>(),
                 r["release_to_ramp_send_time_oracle_through_core_ms"].get<double>());
  }
  std::fprintf(stderr,
               "\n| send Hz | profile | cold start: within 10 %% of settled after, median [min, max] | settled window | "
               "window at 10 s | false stops in the first 10 / 30 / 60 s (of %d cold starts) | over %.0f s |\n"
               "|---|---|---|---|---|---|---|\n",
               kColdStartSeeds, kColdDriveS);
  for (const json& c : cold) {
    const json& t = c["within_10pct_of_settled_after_s"];
    std::fprintf(stderr, "| %.0f | %s | %.1f s [%.1f, %.1f] | %.1f ms | %.1f ms | %lld / %lld / %lld | %.3f %% |\n",
                 c["send_hz"].get<double>(), c["profile"].get<std::string>().c_str(), t["median"].get<double>(),
                 t["min"].get<double>(), t["max"].get<double>(), c["settled_window_ms"]["median"].get<double>(),
                 c["window_at_10s_ms"]["median"].get<double>(),
                 static_cast<long long>(c["false_stops_first_10s"].get<int64_t>()),
                 static_cast<long long>(c["false_stops_first_30s"].get<int64_t>()),
                 static_cast<long long>(c["false_stops_first_60s"].get<int64_t>()),
                 c["false_stops_pct_of_driven_s"].get<double>());
  }
}

// The calibration mode: per (rate, profile), the seeds' cold-start drives pooled.
int calibration_main(int argc, char** argv) {
  const std::vector<uint64_t> seeds = parse_seeds(argc > 2 ? argv[2] : "1-10");
  const std::vector<std::string> profiles = split(argc > 3 ? argv[3] : "wifi|lte|lte-bad");
  const std::vector<std::string> rates = split(argc > 4 ? argv[4] : "50");
  const double drive_s = argc > 5 ? std::stod(argv[5]) : 3000.0;
  if (!(drive_s >= 10.0 && drive_s <= 1e5)) throw std::invalid_argument("drive seconds must be 10..1e5");
  if (argc > 6) g_budget_fraction = std::stod(argv[6]);
  const EdgeConfig config = edge_config(LivenessMode::adaptive);
  json report;
  report["bench"] = "fogbot-bench-stop-latency calibration";
  report["seeds_pooled"] = seeds;
  report["drive_s_per_seed"] = drive_s;
  report["model_budget_fraction"] = config.adaptive.model_budget_fraction;
  report["rows"] = json::array();
  std::fprintf(stderr,
               "| send Hz | profile | driven s | aimed false stops (%% of driven s) | measured | measured / aimed | "
               "by loss bursts before: none / 1 / 2-9 / 10-99 / 100+, measured (aimed) |\n"
               "|---|---|---|---|---|---|---|\n");
  for (const std::string& rate : rates) {
    const double hz = std::stod(rate);
    if (!(hz >= 10.0 && hz <= 200.0)) throw std::invalid_argument("send rates must be 10..200 Hz");
    const auto period_us = static_cast<int64_t>(std::llround(1e6 / hz));
    for (const std::string& profile : profiles) {
      fogbot::bench::Calibration total;
      for (const uint64_t seed : seeds) {
        const fogbot::bench::Calibration c = fogbot::bench::calibrate(profile, config, period_us, seed, drive_s);
        total.driven_s += c.driven_s;
        total.aimed += c.aimed;
        total.measured += c.measured;
        for (std::size_t i = 0; i < c.phases.size(); ++i) {
          total.phases[i].driven_s += c.phases[i].driven_s;
          total.phases[i].aimed += c.phases[i].aimed;
          total.phases[i].measured += c.phases[i].measured;
        }
      }
      json phases = json::array();
      std::string cells;
      for (std::size_t i = 0; i < total.phases.size(); ++i) {
        const auto& p = total.phases[i];
        phases.push_back(json{{"bursts_before_at_least", fogbot::bench::kCalibrationPhaseFirstBurst[i]},
                              {"driven_s", p.driven_s},
                              {"aimed", p.aimed},
                              {"measured", p.measured}});
        char cell[64];
        std::snprintf(cell, sizeof cell, "%s%llu (%.1f)", i == 0 ? "" : " / ",
                      static_cast<unsigned long long>(p.measured), p.aimed);
        cells += cell;
      }
      const double measured = static_cast<double>(total.measured);
      report["rows"].push_back(json{{"send_hz", hz},
                                    {"profile", profile},
                                    {"driven_s", total.driven_s},
                                    {"aimed", total.aimed},
                                    {"measured", total.measured},
                                    {"aimed_pct_of_driven_s", 100.0 * total.aimed / total.driven_s},
                                    {"measured_pct_of_driven_s", 100.0 * measured / total.driven_s},
                                    {"measured_over_aimed", measured / total.aimed},
                                    {"by_bursts_before", phases}});
      std::fprintf(stderr, "| %.0f | %s | %.0f | %.1f (%.3f %%) | %llu (%.3f %%) | %.2f | %s |\n", hz, profile.c_str(),
                   total.driven_s, total.aimed, 100.0 * total.aimed / total.driven_s,
                   static_cast<unsigned long long>(total.measured), 100.0 * measured / total.driven_s,
                   measured / total.aimed, cells.c_str());
    }
  }
  std::cout << report.dump(2) << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc > 1 && std::string(argv[1]) == "calibration") return calibration_main(argc, argv);
    const int holds = argc > 1 ? std::max(10, std::atoi(argv[1])) : 1500;
    const std::vector<uint64_t> seeds = parse_seeds(argc > 2 ? argv[2] : "1");
    const uint64_t seed = seeds.front();
    const std::vector<std::string> profiles = split(argc > 3 ? argv[3] : "lan|wifi|lte|lte-bad");
    const std::vector<std::string> rates = split(argc > 4 ? argv[4] : "50|100|200");
    if (argc > 5) g_budget_fraction = std::stod(argv[5]);
    const std::size_t datagram = drive_datagram_bytes();
    const std::size_t wire_bytes = datagram + kUdpIpHeaderBytes;
    json report;
    report["bench"] = "fogbot-bench-stop-latency";
    report["holds_per_run"] = holds;
    report["seed"] = seed;
    report["seeds_pooled"] = seeds;
    report["tick_us"] = kTickUs;
    report["model_budget_fraction"] = edge_config(LivenessMode::adaptive).adaptive.model_budget_fraction;
    report["drive_datagram_bytes"] = {{"datagram", datagram}, {"on_wire_with_udp_ip", wire_bytes}};
    report["summary"] = json::array();
    report["cold_start"] = json::array();
    report["teleop"] = json::object();
    for (const std::string& rate : rates) {
      const double hz = std::stod(rate);
      if (!(hz >= 10.0 && hz <= 200.0)) throw std::invalid_argument("send rates must be 10..200 Hz");
      const auto period_us = static_cast<int64_t>(std::llround(1e6 / hz));
      const std::string key = rate + "hz";
      report["teleop"][key] = json::object();
      for (const std::string& profile : profiles) {
        NoStop silent = no_stop(profile, period_us, holds, seeds, wire_bytes);
        json per_profile;
        per_profile["explicit_stop"] = explicit_stop(profile, period_us, holds, seeds, wire_bytes);
        per_profile["no_stop"] = silent.entry;
        report["teleop"][key][profile] = per_profile;
        report["summary"].push_back(silent.row);
        report["cold_start"].push_back(cold_starts_json(profile, period_us, seed));
      }
    }
    // The cloud controller's IBVS stream: 4 Hz, +-25 ms sender cadence jitter, holds of 5 to 20 s.
    report["pickup_4hz"] = json::object();
    for (const std::string& profile : profiles) {
      RunSpec spec{profile, edge_config(LivenessMode::fixed), false, Source::pickup, 250000, 25000, 5.0, 20.0,
                   std::max(10, holds / 10), seed + 1};
      std::vector<uint64_t> pickup_seeds;
      for (const uint64_t s : seeds) pickup_seeds.push_back(s + 1);
      json entry;
      entry["fixed_250ms"] = to_json(spec, pooled(run_seeds(spec, pickup_seeds)));
      spec.edge = edge_config(LivenessMode::adaptive);
      entry["adaptive"] = to_json(spec, pooled(run_seeds(spec, pickup_seeds)));
      report["pickup_4hz"][profile] = entry;
    }
    // The trade-off the false-stop budget makes under lte at 50 Hz: a larger budget buys a shorter window.
    report["lte_budget_sweep_no_stop"] = json::array();
    for (const double budget : {1e-2, 3e-3, 1e-3, 3e-4}) {
      RunSpec spec{"lte", edge_config(LivenessMode::adaptive), false, Source::teleop, 20000, 0, 0.3, 4.0, holds, seed};
      spec.edge.adaptive.false_stop_budget_per_s = budget;
      const RunResult r = pooled(run_seeds(spec, seeds));
      report["lte_budget_sweep_no_stop"].push_back(
          json{{"false_stop_budget_per_s", budget},
               {"loss_detection_after_last_fresh_arrival_ms", summary(r.detect_fresh_ms)},
               {"release_to_ramp_start_ms", summary(r.ramp_start_ms)},
               {"false_stops", r.false_stops},
               {"false_stops_pct_of_held_s", false_stop_pct(r)}});
    }
    report["cost"] = tick_cost();
    print_table(report["summary"], report["cold_start"]);
    std::cout << report.dump(2) << std::endl;
    return 0;
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "fogbot-bench-stop-latency: %s\n", error.what());
    return 2;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "fogbot-bench-stop-latency: %s\n", error.what());
    return 1;
  }
}
