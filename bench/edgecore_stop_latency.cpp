// fogbot-bench-stop-latency: stop latency and false stops of the edge command core, in virtual time.
//
// An operator holds a drive key (teleop) for seeded random durations, then releases: in explicit-stop
// runs the console sends 3 stop copies, in no-stop runs it simply stops sending. Every packet passes
// through the netsim impairment model (profiles lan, wifi, lte, lte-bad); the CommandUnit is ticked
// at 200 Hz (bench/stop_latency_sim.hpp). Each (send rate, profile, stop variant) is run with the
// paper's fixed 250 ms window (the baseline) and with the adaptive window on the same packet fates
// (same seed and send sequence, so the comparison is paired). The no-stop runs are measured against
// oracles (bench/stop_latency_oracle.hpp): the shortest window a detector could use on the same
// fates within the 0.1 % false-stop budget. Then: the cold start (how soon the window settles), the
// 4 Hz IBVS (pickup) source, the false-stop budget's trade-off under lte, and the CPU cost.
//
// Loss detection = ramp start minus the arrival of the last new drive packet (its newest seq): the
// last packet that may extend a window. Stop latency = release to ramp start (the first tick whose
// set-point is lower than the tick before). False stop = a window expiring while the operator holds.
//
// JSON on stdout; the summary table (markdown) on stderr.
// Usage: fogbot-bench-stop-latency [holds_per_run (default 1500)] [seed (default 1)]
//        [profiles separated by '|' (default "lan|wifi|lte|lte-bad"; netsim specs such as
//         "lte,loss=0" are accepted)] [send rates in Hz separated by '|' (default "50|100|200")]
//        [the adaptive model's budget fraction (default: the configuration's)]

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

// The no-stop runs of one (rate, profile): fixed 250 ms, adaptive, and the fixed window at the
// fresh-arrivals oracle (the best window the fixed mode could have had, through the same 200 Hz core).
struct NoStop {
  json entry;
  json row;
};

NoStop no_stop(const std::string& profile, int64_t period_us, int holds, uint64_t seed, std::size_t wire_bytes) {
  RunSpec spec{profile, edge_config(LivenessMode::fixed), false, Source::teleop, period_us, 0, 0.3, 4.0, holds, seed};
  spec.packet_bytes = wire_bytes;
  const RunResult fixed = fogbot::bench::run(spec);
  const json fixed_json = to_json(spec, fixed);
  spec.edge = edge_config(LivenessMode::adaptive);
  const RunResult adaptive = fogbot::bench::run(spec);
  const Oracles o = fogbot::bench::oracles(adaptive, kBudgetPerS);
  spec.edge = edge_config(LivenessMode::fixed);
  // One microsecond over the oracle's window: the core expires a window whose next packet arrives
  // exactly at the deadline, the oracle counts only gaps longer than the window.
  spec.edge.fixed_window_us =
      std::max<int64_t>(kTickUs + 1, static_cast<int64_t>(std::ceil(o.fresh_arrivals.window_ms * 1e3)) + 1);
  const RunResult best_fixed = fogbot::bench::run(spec);

  const double fixed_detect = median_of(fixed.detect_fresh_ms);
  const double adaptive_detect = median_of(adaptive.detect_fresh_ms);
  const double x_sooner = fixed_detect / adaptive_detect;
  const double oracle_ratio = 250.0 / o.all_arrivals.window_ms;
  const double send_ratio = fixed_detect / o.send_time.detect_fresh_median_ms;
  const double core_ratio = fixed_detect / median_of(best_fixed.detect_fresh_ms);
  const double packets_per_s = 1e6 / static_cast<double>(period_us);
  NoStop out;
  out.entry["fixed_250ms"] = fixed_json;
  out.entry["adaptive"] = to_json(spec, adaptive);
  out.entry["adaptive"]["mode"] = "adaptive";
  out.entry["adaptive"]["window_ms"] = nullptr;
  out.entry["best_fixed_window"] = to_json(spec, best_fixed);
  out.entry["oracles"] = oracles_json(o);
  out.entry["oracle_any_detector"] = {{"min_window_ms_within_budget", o.all_arrivals.window_ms},
                                      {"best_possible_ratio_fixed_over_window", oracle_ratio}};
  out.row = json{{"send_hz", packets_per_s},
                 {"profile", profile},
                 {"bytes_per_s", packets_per_s * static_cast<double>(wire_bytes)},
                 {"fixed_detect_ms", fixed_detect},
                 {"adaptive_detect_ms", adaptive_detect},
                 {"adaptive_x_sooner", x_sooner},
                 {"oracle_window_ms", o.all_arrivals.window_ms},
                 {"oracle_ratio", oracle_ratio},
                 {"share_of_bound", x_sooner / oracle_ratio},
                 {"adaptive_false_stops_pct", false_stop_pct(adaptive)},
                 {"fixed_false_stops_pct", false_stop_pct(fixed)},
                 {"best_fixed_through_core_x", core_ratio},
                 {"best_fixed_through_core_false_stops_pct", false_stop_pct(best_fixed)},
                 {"send_time_oracle_x", send_ratio},
                 {"share_of_send_time_oracle", x_sooner / send_ratio},
                 {"release_to_ramp_fixed_ms", median_of(fixed.ramp_start_ms)},
                 {"release_to_ramp_adaptive_ms", median_of(adaptive.ramp_start_ms)}};
  return out;
}

json explicit_stop(const std::string& profile, int64_t period_us, int holds, uint64_t seed, std::size_t wire_bytes) {
  RunSpec spec{profile, edge_config(LivenessMode::fixed), true, Source::teleop, period_us, 0, 0.3, 4.0, holds, seed};
  spec.packet_bytes = wire_bytes;
  const RunResult fixed = fogbot::bench::run(spec);
  json entry;
  entry["fixed_250ms"] = to_json(spec, fixed);
  spec.edge = edge_config(LivenessMode::adaptive);
  entry["adaptive"] = to_json(spec, fogbot::bench::run(spec));
  return entry;
}

// From a cold start, continuous driving: the first time after which the window stays within 10 % of
// its settled value (the median of the last 30 s), and the false stops before it.
json cold_start_json(const std::string& profile, int64_t period_us, uint64_t seed) {
  RunSpec spec{profile, edge_config(LivenessMode::adaptive), false, Source::teleop, period_us, 0, 0.3, 4.0, 1, seed};
  constexpr double kDriveS = 120.0;
  const fogbot::bench::ColdStart c = fogbot::bench::cold_start(spec, kDriveS);
  std::vector<double> tail;
  for (std::size_t i = 0; i < c.at_s.size(); ++i) {
    if (c.at_s[i] >= kDriveS - 30.0) tail.push_back(c.window_ms[i]);
  }
  const double settled = median_of(tail);
  double converged = 0.0;
  for (std::size_t i = c.at_s.size(); i-- > 0;) {
    if (std::abs(c.window_ms[i] - settled) > 0.1 * settled) {
      converged = i + 1 < c.at_s.size() ? c.at_s[i + 1] : kDriveS;
      break;
    }
  }
  const auto before = std::count_if(c.false_stop_at_s.begin(), c.false_stop_at_s.end(),
                                    [&](double t) { return t < converged; });
  return json{{"send_hz", 1e6 / static_cast<double>(period_us)},
              {"profile", profile},
              {"drive_s", kDriveS},
              {"settled_window_ms", settled},
              {"within_10pct_after_s", converged},
              {"false_stops_before", before},
              {"false_stops_total", c.false_stop_at_s.size()}};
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

void print_table(const json& rows, const json& cold) {
  std::fprintf(stderr,
               "| send Hz | profile | bytes/s | adaptive, x sooner than 250 ms | oracle bound | share of the bound | "
               "adaptive false stops | best fixed window through the core | send-time oracle | share of it | "
               "release to ramp in silence, fixed / adaptive |\n"
               "|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const json& r : rows) {
    std::fprintf(stderr, "| %.0f | %s | %.0f | %.2fx | %.2fx | %.2f | %.3f %% | %.2fx | %.2fx | %.2f | %.0f / %.0f ms |\n",
                 r["send_hz"].get<double>(), r["profile"].get<std::string>().c_str(), r["bytes_per_s"].get<double>(),
                 r["adaptive_x_sooner"].get<double>(), r["oracle_ratio"].get<double>(), r["share_of_bound"].get<double>(),
                 r["adaptive_false_stops_pct"].get<double>(), r["best_fixed_through_core_x"].get<double>(),
                 r["send_time_oracle_x"].get<double>(), r["share_of_send_time_oracle"].get<double>(),
                 r["release_to_ramp_fixed_ms"].get<double>(), r["release_to_ramp_adaptive_ms"].get<double>());
  }
  std::fprintf(stderr, "\n| send Hz | profile | cold start: window within 10 %% of settled after | settled window | false stops before |\n|---|---|---|---|---|\n");
  for (const json& c : cold) {
    std::fprintf(stderr, "| %.0f | %s | %.1f s | %.1f ms | %lld |\n", c["send_hz"].get<double>(), c["profile"].get<std::string>().c_str(),
                 c["within_10pct_after_s"].get<double>(), c["settled_window_ms"].get<double>(),
                 static_cast<long long>(c["false_stops_before"].get<int64_t>()));
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const int holds = argc > 1 ? std::max(10, std::atoi(argv[1])) : 1500;
    const uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
    const std::vector<std::string> profiles = split(argc > 3 ? argv[3] : "lan|wifi|lte|lte-bad");
    const std::vector<std::string> rates = split(argc > 4 ? argv[4] : "50|100|200");
    if (argc > 5) g_budget_fraction = std::stod(argv[5]);
    const std::size_t datagram = drive_datagram_bytes();
    const std::size_t wire_bytes = datagram + kUdpIpHeaderBytes;
    json report;
    report["bench"] = "fogbot-bench-stop-latency";
    report["holds_per_run"] = holds;
    report["seed"] = seed;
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
        NoStop silent = no_stop(profile, period_us, holds, seed, wire_bytes);
        json per_profile;
        per_profile["explicit_stop"] = explicit_stop(profile, period_us, holds, seed, wire_bytes);
        per_profile["no_stop"] = silent.entry;
        report["teleop"][key][profile] = per_profile;
        report["summary"].push_back(silent.row);
        report["cold_start"].push_back(cold_start_json(profile, period_us, seed));
      }
    }
    // The cloud controller's IBVS stream: 4 Hz, +-25 ms sender cadence jitter, holds of 5 to 20 s.
    report["pickup_4hz"] = json::object();
    for (const std::string& profile : profiles) {
      RunSpec spec{profile, edge_config(LivenessMode::fixed), false, Source::pickup, 250000, 25000, 5.0, 20.0,
                   std::max(10, holds / 10), seed + 1};
      json entry;
      entry["fixed_250ms"] = to_json(spec, fogbot::bench::run(spec));
      spec.edge = edge_config(LivenessMode::adaptive);
      entry["adaptive"] = to_json(spec, fogbot::bench::run(spec));
      report["pickup_4hz"][profile] = entry;
    }
    // The trade-off the false-stop budget makes under lte at 50 Hz: a larger budget buys a shorter window.
    report["lte_budget_sweep_no_stop"] = json::array();
    for (const double budget : {1e-2, 3e-3, 1e-3, 3e-4}) {
      RunSpec spec{"lte", edge_config(LivenessMode::adaptive), false, Source::teleop, 20000, 0, 0.3, 4.0, holds, seed};
      spec.edge.adaptive.false_stop_budget_per_s = budget;
      const RunResult r = fogbot::bench::run(spec);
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
  } catch (const std::exception& error) {
    std::fprintf(stderr, "fogbot-bench-stop-latency: %s\n", error.what());
    return 1;
  }
}
