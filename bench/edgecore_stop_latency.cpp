// fogbot-bench-stop-latency: stop latency and false stops of the edge command core, in virtual time.
//
// An operator holds a drive key (teleop, 50 Hz) for seeded random durations, then releases: in
// explicit-stop runs the console sends 3 stop copies, in no-stop runs it simply stops sending. Every
// packet passes through the netsim impairment model (profiles lan, wifi, lte, lte-bad); the
// CommandUnit is ticked at 200 Hz. Each (profile, stop variant) is run with the paper's fixed 250 ms
// window (the baseline) and with the adaptive window on the same packet fates (same seed and same
// send sequence, so the comparison is paired). A second part runs the 4 Hz IBVS (pickup) source.
//
// Stop latency: from the release to the first tick whose set-point is lower than the tick before
// (ramp start), and to the first tick at zero. False stop: a window expiring while the operator
// still holds. Also: the edge's own reaction (ramp start minus arrival of the first surviving stop
// copy) and loss detection (ramp start minus arrival of the last drive packet). The no-stop runs also
// report an oracle: from the gaps between arrivals while held, the shortest window that any detector
// (however it estimates) could use within the 0.1 % false-stop budget on the same fates. JSON on stdout.
//
// Usage: fogbot-bench-stop-latency [holds_per_run (default 1500)] [seed (default 1)]
//        [profiles separated by '|' (default "lan|wifi|lte|lte-bad"; netsim specs such as
//         "lte,loss=0" are accepted)]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/percentiles.hpp"
#include "edge_agent/core/command_unit.hpp"
#include "sim/network/impairment.hpp"

namespace {

using fogbot::edge::CommandUnit;
using fogbot::edge::DriveCommand;
using fogbot::edge::EdgeConfig;
using fogbot::edge::EdgeEvent;
using fogbot::edge::LivenessMode;
using fogbot::edge::Source;
using fogbot::edge::TickOutput;
using nlohmann::json;

constexpr int64_t kTickUs = 5000;
constexpr std::size_t kPacketBytes = 64;

struct Packet {
  int64_t arrival_us;
  uint64_t order;  // tie-break: stable delivery order
  bool is_stop;
  DriveCommand command;
  bool operator>(const Packet& other) const {
    return arrival_us != other.arrival_us ? arrival_us > other.arrival_us : order > other.order;
  }
};

struct RunSpec {
  std::string profile;
  LivenessMode mode;
  bool explicit_stop;
  Source source;
  int64_t period_us;       // sender period
  int64_t sender_jitter_us;  // uniform +- on each send instant (IBVS cadence varies)
  double hold_min_s;
  double hold_max_s;
  int holds;
  uint64_t seed;
  double false_stop_budget_per_s = 0.0;  // 0: the default configuration
};

struct RunResult {
  std::vector<double> ramp_start_ms;     // release -> ramp start
  std::vector<double> zero_ms;           // release -> zero velocity
  std::vector<double> edge_reaction_ms;  // first stop copy arrival -> ramp start
  std::vector<double> detect_ms;         // last drive arrival -> ramp start
  uint64_t false_stops = 0;
  double held_s = 0.0;
  uint64_t all_stop_copies_lost = 0;
  uint64_t holds_measured = 0;
  // Oracle: every gap between consecutive drive arrivals while held (the last one ends at the
  // release). A detector that stops W after the latest arrival false-stops once per gap longer than
  // W, whatever its estimator, so these gaps bound what any receiver-side window can achieve.
  std::vector<double> held_gaps_ms;
  fogbot::edge::SourceStatus status{};
};

// Nearest-rank percentiles (fogbot::stats).
json summary(const std::vector<double>& values) {
  const fogbot::stats::Percentiles p = fogbot::stats::summarize(values);
  if (p.count == 0) return json{{"n", 0}};
  return json{{"n", p.count}, {"median", p.median}, {"p95", p.p95}, {"p99", p.p99}, {"max", p.max}, {"min", p.min}};
}

// Gaps between consecutive arrivals in [first arrival, release), the last one ending at the release.
void record_held_gaps(std::vector<int64_t> arrivals, int64_t release_us, std::vector<double>& gaps_ms) {
  std::sort(arrivals.begin(), arrivals.end());
  int64_t previous = INT64_MIN;
  for (const int64_t a : arrivals) {
    if (a >= release_us) break;
    if (previous != INT64_MIN) gaps_ms.push_back(static_cast<double>(a - previous) * 1e-3);
    previous = a;
  }
  if (previous != INT64_MIN) gaps_ms.push_back(static_cast<double>(release_us - previous) * 1e-3);
}

// What the best possible receiver-side detector could do on these packet fates: the false-stop rate
// of a window of `window_ms` after the latest arrival, and the shortest window whose false stops stay
// within `budget_per_s` of held time.
json oracle(const RunResult& r, double fixed_window_ms, double budget_per_s) {
  std::vector<double> gaps = r.held_gaps_ms;
  std::sort(gaps.begin(), gaps.end(), std::greater<>());
  const auto allowed = static_cast<std::size_t>(std::floor(budget_per_s * r.held_s));
  const double min_window = allowed < gaps.size() ? gaps[allowed] : 0.0;
  json at = json::array();
  for (const double divisor : {4.0, 3.0, 2.0}) {
    const double w = fixed_window_ms / divisor;
    const auto over = static_cast<double>(std::count_if(gaps.begin(), gaps.end(), [&](double g) { return g > w; }));
    at.push_back(json{{"window_ms", w}, {"false_stops_pct_of_held_s", r.held_s > 0 ? 100.0 * over / r.held_s : 0.0}});
  }
  return json{{"held_s", r.held_s},
              {"budget_pct_of_held_s", 100.0 * budget_per_s},
              {"min_window_ms_within_budget", min_window},
              {"best_possible_ratio_fixed_over_window", min_window > 0 ? fixed_window_ms / min_window : std::nan("")},
              {"windows", at}};
}

RunResult run(const RunSpec& spec) {
  EdgeConfig config;
  config.mode = spec.mode;
  if (spec.false_stop_budget_per_s > 0.0) config.adaptive.false_stop_budget_per_s = spec.false_stop_budget_per_s;
  CommandUnit unit(config);
  fogbot::netsim::Impairment link(fogbot::netsim::parse_profile(spec.profile), spec.seed);
  std::mt19937_64 rng(spec.seed ^ 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> hold_s(spec.hold_min_s, spec.hold_max_s);
  std::uniform_real_distribution<double> idle_s(0.5, 1.5);
  std::uniform_int_distribution<int64_t> send_jitter(-spec.sender_jitter_us, spec.sender_jitter_us);
  std::priority_queue<Packet, std::vector<Packet>, std::greater<>> network;
  uint64_t order = 0;
  uint64_t seq = 0;
  RunResult result;

  auto send = [&](int64_t now_us, bool is_stop, const DriveCommand& command) -> int64_t {
    const auto fate = link.on_send(now_us, kPacketBytes);
    int64_t first = INT64_MAX;
    for (int i = 0; i < fate.copies; ++i) {
      const auto idx = static_cast<std::size_t>(i);
      network.push(Packet{fate.deliver_us[idx], order++, is_stop, command});
      first = std::min(first, fate.deliver_us[idx]);
    }
    return first;
  };

  int64_t now = 0;        // the next tick's time
  float previous_linear = 0.0F;
  // Per-hold bookkeeping, filled while ticking.
  auto tick_until = [&](int64_t until_us, auto&& on_tick) {
    for (; now <= until_us; now += kTickUs) {
      while (!network.empty() && network.top().arrival_us <= now) {
        const Packet packet = network.top();
        network.pop();
        if (packet.is_stop) {
          unit.on_stop(packet.command.source, packet.command.seq, packet.arrival_us);
        } else {
          unit.on_drive(packet.command, packet.arrival_us);
        }
      }
      const TickOutput out = unit.tick(now);
      on_tick(now, out);
      previous_linear = out.setpoint.linear_mps;
    }
  };

  // Start with the sender offset from the tick grid, as a real console would be.
  int64_t clock = 1234;
  for (int h = 0; h < spec.holds; ++h) {
    clock += static_cast<int64_t>(idle_s(rng) * 1e6);
    const int64_t hold_start = clock;
    const int64_t hold_us = static_cast<int64_t>(hold_s(rng) * 1e6);
    const int64_t release = hold_start + hold_us;
    int64_t last_drive_arrival = INT64_MIN;
    int64_t first_drive_arrival = INT64_MAX;
    std::vector<int64_t> hold_arrivals;
    // Sends interleaved with ticks in time order.
    for (int64_t nominal = hold_start; nominal < release; nominal += spec.period_us) {
      const int64_t sent = std::max(clock, nominal + send_jitter(rng));
      clock = sent;
      tick_until(sent - 1, [&](int64_t t, const TickOutput& out) {
        for (std::size_t i = 0; i < out.event_count; ++i) {
          if (out.events[i].kind == EdgeEvent::window_expired && out.events[i].source == spec.source &&
              out.events[i].at_us >= first_drive_arrival && t < release) {
            ++result.false_stops;
          }
        }
      });
      DriveCommand command;
      command.source = spec.source;
      command.seq = ++seq;
      command.sent_us = sent;
      command.linear_mps = 0.4F;
      command.deadman = true;
      command.ttl_ms = 500;
      const int64_t arrival = send(sent, false, command);
      if (arrival != INT64_MAX) {
        first_drive_arrival = std::min(first_drive_arrival, arrival);
        hold_arrivals.push_back(arrival);
      }
    }
    record_held_gaps(hold_arrivals, release, result.held_gaps_ms);
    clock = release;
    int64_t first_stop_arrival = INT64_MAX;
    tick_until(release - 1, [&](int64_t t, const TickOutput& out) {
      for (std::size_t i = 0; i < out.event_count; ++i) {
        if (out.events[i].kind == EdgeEvent::window_expired && out.events[i].source == spec.source &&
            out.events[i].at_us >= first_drive_arrival && t < release) {
          ++result.false_stops;
        }
      }
    });
    if (spec.explicit_stop) {
      ++seq;
      for (int copy = 0; copy < 3; ++copy) {
        DriveCommand stop;
        stop.source = spec.source;
        stop.seq = seq;
        stop.sent_us = release;
        first_stop_arrival = std::min(first_stop_arrival, send(release, true, stop));
      }
      if (first_stop_arrival == INT64_MAX) ++result.all_stop_copies_lost;
    }
    // Latest arrival of any drive copy of this hold: everything still queued is from this hold.
    {
      std::priority_queue<Packet, std::vector<Packet>, std::greater<>> copy = network;
      while (!copy.empty()) {
        if (!copy.top().is_stop) last_drive_arrival = std::max(last_drive_arrival, copy.top().arrival_us);
        copy.pop();
      }
    }
    result.held_s += static_cast<double>(hold_us) * 1e-6;
    // After release: run until at rest (or 3 s), measuring the ramp start and the zero crossing.
    int64_t ramp_start = -1;
    int64_t zero = -1;
    const int64_t settle_until = release + 3000000;
    tick_until(settle_until, [&](int64_t t, const TickOutput& out) {
      if (ramp_start < 0 && out.setpoint.linear_mps < previous_linear) ramp_start = t;
      if (zero < 0 && out.setpoint.linear_mps == 0.0F) zero = t;
    });
    clock = std::max(clock, now);
    if (ramp_start >= 0 && zero >= 0) {
      ++result.holds_measured;
      result.ramp_start_ms.push_back(static_cast<double>(ramp_start - release) * 1e-3);
      result.zero_ms.push_back(static_cast<double>(zero - release) * 1e-3);
      if (spec.explicit_stop && first_stop_arrival != INT64_MAX && ramp_start >= first_stop_arrival) {
        result.edge_reaction_ms.push_back(static_cast<double>(ramp_start - first_stop_arrival) * 1e-3);
      }
      // Loss detection: only meaningful where no stop copy made it (the window had to notice).
      if ((!spec.explicit_stop || first_stop_arrival == INT64_MAX) && last_drive_arrival != INT64_MIN) {
        result.detect_ms.push_back(static_cast<double>(ramp_start - last_drive_arrival) * 1e-3);
      }
    }
  }
  result.status = unit.source_status(spec.source);
  return result;
}

double false_stops_per_held_s(const RunResult& r) {
  return r.held_s > 0 ? static_cast<double>(r.false_stops) / r.held_s : 0.0;
}

json to_json(const RunSpec& spec, const RunResult& r) {
  const double per_held_s = false_stops_per_held_s(r);
  return json{{"mode", fogbot::edge::to_string(spec.mode)},
              {"holds", spec.holds},
              {"holds_measured", r.holds_measured},
              {"held_s", r.held_s},
              {"release_to_ramp_start_ms", summary(r.ramp_start_ms)},
              {"release_to_zero_ms", summary(r.zero_ms)},
              {"edge_reaction_after_first_stop_copy_ms", summary(r.edge_reaction_ms)},
              {"loss_detection_after_last_arrival_ms", summary(r.detect_ms)},
              {"false_stops", r.false_stops},
              {"false_stops_per_held_s", per_held_s},
              {"false_stops_pct_of_held_s", 100.0 * per_held_s},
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

double median_of(const std::vector<double>& v) { return v.empty() ? std::nan("") : fogbot::stats::percentile(v, 0.5); }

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
  return json{{"tick_plus_drive_ns", summary(per_tick_ns)}};
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const int holds = argc > 1 ? std::max(10, std::atoi(argv[1])) : 1500;
    const uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
    json report;
    report["bench"] = "fogbot-bench-stop-latency";
    report["holds_per_run"] = holds;
    report["seed"] = seed;
    report["tick_us"] = kTickUs;
    std::vector<std::string> profiles;
    {
      const std::string list = argc > 3 ? argv[3] : "lan|wifi|lte|lte-bad";
      std::size_t begin = 0;
      while (begin <= list.size()) {
        const std::size_t end = std::min(list.find('|', begin), list.size());
        if (end > begin) profiles.push_back(list.substr(begin, end - begin));
        begin = end + 1;
      }
    }
    report["teleop"] = json::object();
    for (const std::string& profile : profiles) {
      json per_profile;
      for (const bool explicit_stop : {true, false}) {
        RunSpec spec{profile, LivenessMode::fixed, explicit_stop, Source::teleop, 20000, 0, 0.3, 4.0,
                     holds, seed};
        const RunResult fixed = run(spec);
        const json fixed_json = to_json(spec, fixed);
        spec.mode = LivenessMode::adaptive;
        const RunResult adaptive = run(spec);
        json entry;
        entry["fixed_250ms"] = fixed_json;
        entry["adaptive"] = to_json(spec, adaptive);
        entry["ratio_fixed_over_adaptive"] = {
            {"release_to_ramp_start_median",
             median_of(fixed.ramp_start_ms) / median_of(adaptive.ramp_start_ms)},
            {"release_to_zero_median", median_of(fixed.zero_ms) / median_of(adaptive.zero_ms)},
            {"loss_detection_median", median_of(fixed.detect_ms) / median_of(adaptive.detect_ms)}};
        if (!explicit_stop) entry["oracle_any_detector"] = oracle(adaptive, 250.0, 1e-3);
        per_profile[explicit_stop ? "explicit_stop" : "no_stop"] = entry;
      }
      report["teleop"][profile] = per_profile;
    }
    // The cloud controller's IBVS stream: 4 Hz, +-25 ms sender cadence jitter, holds of 5 to 20 s.
    report["pickup_4hz"] = json::object();
    for (const std::string& profile : profiles) {
      RunSpec spec{profile, LivenessMode::fixed, false, Source::pickup, 250000, 25000, 5.0, 20.0,
                   std::max(10, holds / 10), seed + 1};
      const RunResult fixed = run(spec);
      json entry;
      entry["fixed_250ms"] = to_json(spec, fixed);
      spec.mode = LivenessMode::adaptive;
      const RunResult adaptive = run(spec);
      entry["adaptive"] = to_json(spec, adaptive);
      entry["ratio_fixed_over_adaptive"] = {
          {"false_stops", adaptive.false_stops > 0 ? static_cast<double>(fixed.false_stops) /
                                                         static_cast<double>(adaptive.false_stops)
                                                   : std::nan("")}};
      report["pickup_4hz"][profile] = entry;
    }
    // The trade-off the loss model makes under lte: a larger false-stop budget buys a shorter window.
    report["lte_budget_sweep_no_stop"] = json::array();
    for (const double budget : {1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 5e-4}) {
      RunSpec spec{"lte", LivenessMode::adaptive, false, Source::teleop, 20000, 0, 0.3, 4.0, holds, seed};
      spec.false_stop_budget_per_s = budget;
      const RunResult r = run(spec);
      const double per_s = false_stops_per_held_s(r);
      report["lte_budget_sweep_no_stop"].push_back(
          json{{"false_stop_budget_per_s", budget},
               {"loss_detection_after_last_arrival_ms", summary(r.detect_ms)},
               {"release_to_ramp_start_ms", summary(r.ramp_start_ms)},
               {"false_stops", r.false_stops},
               {"false_stops_pct_of_held_s", 100.0 * per_s}});
    }
    // What it would take under lte: the same 50 Hz commands sent as more packets (each command
    // repeated at a shorter period). The oracle shows the shortest window any detector could use.
    report["lte_packet_rate_no_stop"] = json::array();
    for (const int64_t period_us : {20000, 10000, 5000}) {
      RunSpec spec{"lte", LivenessMode::adaptive, false, Source::teleop, period_us, 0, 0.3, 4.0, holds, seed};
      const RunResult r = run(spec);
      const double per_s = false_stops_per_held_s(r);
      report["lte_packet_rate_no_stop"].push_back(
          json{{"packets_per_s", 1e6 / static_cast<double>(period_us)},
               {"adaptive_loss_detection_after_last_arrival_ms", summary(r.detect_ms)},
               {"adaptive_false_stops_pct_of_held_s", 100.0 * per_s},
               {"oracle_any_detector", oracle(r, 250.0, 1e-3)}});
    }
    report["cost"] = tick_cost();
    std::cout << report.dump(2) << std::endl;
    return 0;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "fogbot-bench-stop-latency: %s\n", error.what());
    return 1;
  }
}
