#include "bench/stop_latency_oracle.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "common/percentiles.hpp"

namespace fogbot::bench {
namespace {

// For each kind, the window each "opportunity" needs to avoid a false stop: the time from the
// deadline's origin (an arrival, or a send time) to the next arrival that would move the deadline,
// or to the release for the last one. A window W false-stops once per requirement over W.
struct Requirements {
  std::vector<double> all, fresh, send;
};

struct LastFresh {
  int64_t sent_us = 0;
  int64_t arrival_us = 0;
  bool any = false;
};

Requirements requirements(const std::vector<HoldFates>& holds) {
  Requirements r;
  uint64_t newest = 0;
  for (const HoldFates& hold : holds) {
    int64_t previous_any = INT64_MIN;
    LastFresh fresh;  // the newest seq that arrived before the release, so far
    for (const Arrival& a : hold.arrivals) {
      if (a.arrival_us >= hold.release_us) break;  // in arrival order: the rest came after the release
      if (previous_any != INT64_MIN) r.all.push_back(static_cast<double>(a.arrival_us - previous_any) * 1e-3);
      previous_any = a.arrival_us;
      if (a.seq <= newest) continue;
      newest = a.seq;
      if (fresh.any) {
        r.fresh.push_back(static_cast<double>(a.arrival_us - fresh.arrival_us) * 1e-3);
        r.send.push_back(static_cast<double>(a.arrival_us - fresh.sent_us) * 1e-3);
      }
      fresh = LastFresh{a.sent_us, a.arrival_us, true};
    }
    if (previous_any != INT64_MIN) r.all.push_back(static_cast<double>(hold.release_us - previous_any) * 1e-3);
    if (fresh.any) {
      r.fresh.push_back(static_cast<double>(hold.release_us - fresh.arrival_us) * 1e-3);
      r.send.push_back(static_cast<double>(hold.release_us - fresh.sent_us) * 1e-3);
    }
  }
  return r;
}

double shortest(std::vector<double> needed, std::size_t allowed) {
  std::sort(needed.begin(), needed.end(), std::greater<>());
  return allowed < needed.size() ? needed[allowed] : 0.0;
}

}  // namespace

Oracles oracles(const RunResult& run, double budget_per_s) {
  return oracles(std::vector<const RunResult*>{&run}, budget_per_s);
}

Oracles oracles(const std::vector<const RunResult*>& runs, double budget_per_s) {
  Oracles o;
  Requirements r;
  // Each run's holds, with the newest seq of each hold (it may arrive after the release), which
  // decides the deadline in silence. Seqs start over in every run, so each is read on its own.
  struct Hold {
    const HoldFates* fates;
    LastFresh newest;
  };
  std::vector<Hold> holds;
  for (const RunResult* run : runs) {
    o.held_s += run->held_s;
    const Requirements one = requirements(run->fates);
    r.all.insert(r.all.end(), one.all.begin(), one.all.end());
    r.fresh.insert(r.fresh.end(), one.fresh.begin(), one.fresh.end());
    r.send.insert(r.send.end(), one.send.begin(), one.send.end());
    uint64_t newest = 0;
    for (const HoldFates& hold : run->fates) {
      LastFresh fresh;
      for (const Arrival& a : hold.arrivals) {
        if (a.seq > newest) {
          newest = a.seq;
          fresh = LastFresh{a.sent_us, a.arrival_us, true};
        }
      }
      holds.push_back(Hold{&hold, fresh});
    }
  }
  o.allowed_false_stops = static_cast<std::size_t>(std::floor(budget_per_s * o.held_s));
  o.all_arrivals.window_ms = shortest(r.all, o.allowed_false_stops);
  o.fresh_arrivals.window_ms = shortest(r.fresh, o.allowed_false_stops);
  o.send_time.window_ms = shortest(r.send, o.allowed_false_stops);
  std::vector<double> all_detect, all_release, fresh_detect, fresh_release, send_detect, send_release;
  for (const Hold& hold : holds) {
    const LastFresh& f = hold.newest;
    if (!f.any) continue;
    int64_t last_any = INT64_MIN;
    for (const Arrival& a : hold.fates->arrivals) last_any = std::max(last_any, a.arrival_us);
    const auto release = static_cast<double>(hold.fates->release_us) * 1e-3;
    const double arrival = static_cast<double>(f.arrival_us) * 1e-3;
    const double any = static_cast<double>(last_any) * 1e-3;
    const double sent = static_cast<double>(f.sent_us) * 1e-3;
    all_detect.push_back(any + o.all_arrivals.window_ms - arrival);
    all_release.push_back(any + o.all_arrivals.window_ms - release);
    fresh_detect.push_back(o.fresh_arrivals.window_ms);
    fresh_release.push_back(arrival + o.fresh_arrivals.window_ms - release);
    send_detect.push_back(sent + o.send_time.window_ms - arrival);
    send_release.push_back(sent + o.send_time.window_ms - release);
  }
  auto median = [](const std::vector<double>& v) { return stats::percentile(v, 0.5); };
  o.all_arrivals.detect_fresh_median_ms = median(all_detect);
  o.all_arrivals.release_median_ms = median(all_release);
  o.fresh_arrivals.detect_fresh_median_ms = median(fresh_detect);
  o.fresh_arrivals.release_median_ms = median(fresh_release);
  o.send_time.detect_fresh_median_ms = median(send_detect);
  o.send_time.release_median_ms = median(send_release);
  for (const double divisor : {4.0, 3.0, 2.0}) {
    const double w = 250.0 / divisor;
    const auto over = static_cast<double>(std::count_if(r.all.begin(), r.all.end(), [&](double g) { return g > w; }));
    o.all_arrivals_at.emplace_back(w, o.held_s > 0 ? 100.0 * over / o.held_s : 0.0);
  }
  return o;
}

std::vector<RunResult> through_core(const RunSpec& spec, const std::vector<const RunResult*>& runs, double window_ms,
                                    CoreDeadline deadline) {
  RunSpec core = spec;
  core.edge.mode = edge::LivenessMode::fixed;
  core.edge.fixed_from_send_time = deadline == CoreDeadline::from_send_time;
  // The core's fixed window must be longer than one tick (EdgeConfig::validate).
  core.edge.fixed_window_us =
      std::max<int64_t>(core.edge.tick_us + 1, static_cast<int64_t>(std::llround(window_ms * 1e3)) + 1);
  std::vector<RunResult> out;
  out.reserve(runs.size());
  for (const RunResult* run : runs) out.push_back(replay(core, run->fates));
  return out;
}

}  // namespace fogbot::bench
