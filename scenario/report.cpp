#include "scenario/report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

namespace fogbot::scenario {
namespace {

using nlohmann::json;

// Reasons named as protocol::to_string(Reject) spells them.
const std::set<std::string> kFormatReasons = {"truncated",    "too_large",  "bad_magic", "bad_version",
                                              "unknown_type", "bad_length", "bad_value"};
const std::set<std::string> kAuthReasons = {"bad_tag", "unknown_sender"};

uint64_t take(uint64_t& pool, uint64_t want) {
  uint64_t got = std::min(pool, want);
  pool -= got;
  return got;
}

std::optional<double> number_at(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::nullopt;
  return j[key].get<double>();
}

std::optional<bool> bool_at(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) return std::nullopt;
  if (j[key].is_boolean()) return j[key].get<bool>();
  if (j[key].is_number()) return j[key].get<double>() != 0;  // a count ("attempted": 2) counts as true
  return std::nullopt;
}

json percentiles_json(const Percentiles& p) {
  return {{"count", p.count}, {"median", p.median}, {"p95", p.p95}, {"p99", p.p99}, {"max", p.max}};
}

// Ratios are quoted with their spread: min, median, p90, max.
json spread_json(const Percentiles& p) {
  return {{"count", p.count}, {"min", p.min}, {"median", p.median}, {"p90", p.p90}, {"max", p.max}};
}

json hop_json(const HopCounters& h) {
  return {{"sent", h.sent},           {"delivered", h.delivered},   {"lost", h.lost},
          {"duplicated", h.duplicated}, {"reordered", h.reordered}, {"out_of_order", h.out_of_order},
          {"dropped", h.dropped},     {"injected", h.injected}};
}

json exit_json(const std::optional<ExitStatus>& e) {
  if (!e) return {{"kind", "running"}};
  if (e->signaled) return {{"kind", "signaled"}, {"signal", e->signal}, {"text", describe(*e)}};
  return {{"kind", "exited"}, {"code", e->code}, {"text", describe(*e)}};
}

// "edge#2" -> "edge": memory and counters are grouped by role.
std::string role_of(const std::string& process) { return process.substr(0, process.find('#')); }

std::string format_double(double v, int precision) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", precision, v);
  return buffer;
}

// A successful pickup's time against the physical limit, from the edge's truth "approach" (the path
// from the edge's first tick to the first grasp; in a pickup trial the robot stands still before the
// pickup starts, so the path is the pickup's). nullopt without one or with a grasp before the start.
std::optional<TimeAgainstLimit> time_against_limit(double pickup_time_s, double start_s, const json& truth) {
  if (!truth.contains("approach") || !truth["approach"].is_object()) return std::nullopt;
  const json& approach = truth["approach"];
  const auto grasp_s = number_at(approach, "grasp_start_s");
  const auto at_limit_s = number_at(approach, "at_limit_s");
  if (!grasp_s || !at_limit_s || *grasp_s < start_s || *grasp_s - start_s > pickup_time_s) return std::nullopt;
  TimeAgainstLimit t;
  t.approach_s = *grasp_s - start_s;
  t.at_limit_s = *at_limit_s;
  t.path_m = number_at(approach, "path_m").value_or(0);
  t.rotation_rad = number_at(approach, "rotation_rad").value_or(0);
  constexpr double kNothingToDriveS = 0.1;
  if (t.at_limit_s >= kNothingToDriveS) t.approach_ratio = t.approach_s / t.at_limit_s;
  t.pickup_ratio = pickup_time_s / (pickup_time_s - t.approach_s + t.at_limit_s);
  return t;
}

// The failover criteria (docs/fleet.md): the edge moved off the hit node, control came back through
// the new one within the bound, and nothing of the hit node acted after the move.
template <typename Fail>
void evaluate_failover(const FailoverOutcome& f, const Criteria& criteria, Fail&& fail) {
  const std::string node = "node " + std::to_string(f.node_id);
  if (!f.fault_mono_s) {
    fail("the failover fault was never injected");
    return;
  }
  if (!f.edge_relay_seen) {
    fail("the edge report has no relay section");
    return;
  }
  if (f.attached_at_fault != f.node_id) {
    fail("the robot was attached to " +
         (f.attached_at_fault ? "node " + std::to_string(*f.attached_at_fault) : std::string("no node")) +
         ", not " + node + ", when the fault came");
  }
  if (!f.moved_to) {
    fail("the edge never attached to another node after the fault on " + node);
    return;
  }
  if (!f.control_back_s) {
    fail("control never came back through node " + std::to_string(*f.moved_to));
  } else if (*f.control_back_s > criteria.control_back_bound_s) {
    fail("control came back " + format_double(*f.control_back_s, 2) + " s after the fault (bound " +
         format_double(criteria.control_back_bound_s, 1) + " s)");
  }
  if (f.old_node_obeyed_after_move_s) {
    fail(node + "'s command was obeyed " + format_double(*f.old_node_obeyed_after_move_s, 3) +
         " s after the edge moved off it");
  }
}

json failover_json(const FailoverOutcome& f) {
  const auto opt = [](const auto& v) { return v ? json(*v) : json(nullptr); };
  return {{"variant", f.variant},
          {"node", f.node_id},
          {"fault_mono_s", opt(f.fault_mono_s)},
          {"attached_at_fault", opt(f.attached_at_fault)},
          {"moved_to", opt(f.moved_to)},
          {"moved_mono_s", opt(f.moved_mono_s)},
          {"control_back_s", opt(f.control_back_s)},
          {"old_node_obeyed_after_move_s", opt(f.old_node_obeyed_after_move_s)},
          {"old_node_dropped", f.old_node_dropped}};
}

}  // namespace

std::map<std::string, uint64_t> unexplained_rejections(const std::map<std::string, uint64_t>& rejected,
                                                       const RejectBudget& budget) {
  std::map<std::string, uint64_t> unexplained;
  auto remain = [&](const std::string& reason, uint64_t left) {
    if (left > 0) unexplained[reason] += left;
  };
  uint64_t garbage = budget.garbage;
  for (const auto& [reason, n] : rejected) {
    if (kFormatReasons.count(reason)) remain(reason, n - take(garbage, n));
  }
  // Garbage that got past the format checks fails authentication, like a wrong key does.
  uint64_t auth = budget.wrong_key + garbage;
  for (const auto& [reason, n] : rejected) {
    if (kAuthReasons.count(reason)) remain(reason, n - take(auth, n));
  }
  uint64_t repeats = budget.replayed + budget.duplicated;
  if (auto it = rejected.find("replay"); it != rejected.end()) {
    remain("replay", it->second - take(repeats, it->second));
  }
  // A duplicate or replay can also land behind the window; late datagrams always can.
  uint64_t late = budget.out_of_order + repeats;
  if (auto it = rejected.find("too_old"); it != rejected.end()) {
    remain("too_old", it->second - take(late, it->second));
  }
  for (const auto& [reason, n] : rejected) {
    bool known = kFormatReasons.count(reason) || kAuthReasons.count(reason) || reason == "replay" ||
                 reason == "too_old" || reason == "none";
    if (!known) remain(reason, n);
  }
  return unexplained;
}

void absorb_rejections(TrialResult& trial, const json& report, const std::string& process) {
  if (!report.is_object()) return;
  auto& into = trial.rejected[role_of(process)];
  // "datagrams.rejected" (the contract), or "link.rejected" (fogbot-console's link statistics).
  for (const char* section : {"datagrams", "link"}) {
    if (!report.contains(section) || !report[section].is_object()) continue;
    const json& part = report[section];
    if (!part.contains("rejected") || !part["rejected"].is_object()) continue;
    for (const auto& [reason, n] : part["rejected"].items()) {
      if (n.is_number_unsigned() || n.is_number_integer()) into[reason] += n.get<uint64_t>();
    }
    break;
  }
}

void absorb_edge_report(TrialResult& trial, const json& report, const std::string& process) {
  bool first = !trial.edge_report_seen;
  trial.edge_report_seen = true;
  auto fell = bool_at(report, "fell");
  auto lean = number_at(report, "peak_lean_rad");
  if (!fell || !lean) {
    trial.failures.push_back(process + " report lacks \"fell\" or \"peak_lean_rad\"");
  }
  trial.fell = trial.fell || fell.value_or(false);
  trial.peak_lean_rad = first ? lean.value_or(0) : std::max(trial.peak_lean_rad, lean.value_or(0));
  if (report.contains("pickup") && report["pickup"].is_object()) {
    // The edge reports when its first pickup began and the simulation how long the box was held clear
    // of every support (its longest interval, and when that began), both on the edge's run clock. A
    // pickup succeeded when the box was held clear for kHoldS after the start; its time runs from the
    // start to that moment.
    constexpr double kHoldS = 2.0;
    const json& pickup = report["pickup"];
    trial.pickup_attempted = trial.pickup_attempted || number_at(pickup, "starts").value_or(0) > 0;
    const json& truth = report.contains("truth") ? report["truth"] : json::object();
    const auto start_s = number_at(pickup, "first_start_s");
    const auto held_s = number_at(truth, "box_clear_max_s");
    const auto held_from_s = number_at(truth, "box_clear_max_start_s");
    if (start_s && held_s && held_from_s) {
      const double done_s = std::max(*start_s, *held_from_s) + kHoldS;
      const bool succeeded = done_s <= *held_from_s + *held_s;
      if (succeeded && !trial.pickup_succeeded) {
        trial.pickup_time_s = done_s - *start_s;
        trial.against_limit = time_against_limit(*trial.pickup_time_s, *start_s, truth);
      }
      trial.pickup_succeeded = trial.pickup_succeeded || succeeded;
    }
  }
  if (!trial.start && report.contains("truth") && report["truth"].is_object() && report["truth"].contains("start")) {
    const json& start = report["truth"]["start"];
    const auto distance = number_at(start, "distance_m");
    const auto off_normal = number_at(start, "off_normal_deg");
    const auto bearing = number_at(start, "bearing_deg");
    if (distance && off_normal && bearing) trial.start = StartPose{*distance, *off_normal, *bearing};
  }
  if (report.contains("stops") && report["stops"].is_object()) {
    for (const auto& [cause, entry] : report["stops"].items()) {
      // The contract's "<cause>": [ms, ...], or fogbot-edge's {"samples_ms": [ms, ...], ...}.
      const json* latencies = &entry;
      if (entry.is_object() && entry.contains("samples_ms")) latencies = &entry["samples_ms"];
      if (!latencies->is_array()) continue;
      for (const auto& v : *latencies) {
        if (v.is_number()) trial.stops_ms[cause].push_back(v.get<double>());
      }
    }
  }
  if (auto f = number_at(report, "false_stops")) trial.false_stops += static_cast<uint64_t>(*f);
  absorb_rejections(trial, report, process);
}

void absorb_failover_report(TrialResult& trial, const json& report) {
  if (!trial.failover || !trial.failover->fault_mono_s) return;
  FailoverOutcome& f = *trial.failover;
  if (!report.is_object() || !report.contains("relay") || !report["relay"].is_object()) return;
  const json& relay = report["relay"];
  f.edge_relay_seen = true;
  // The first attachment the edge began after the fault is the move it caused.
  if (relay.contains("attachments") && relay["attachments"].is_array()) {
    for (const json& a : relay["attachments"]) {
      const auto started = number_at(a, "started_mono_s");
      if (!started) continue;
      if (*started < *f.fault_mono_s) {
        f.attached_at_fault = static_cast<uint32_t>(number_at(a, "node").value_or(0));
        continue;
      }
      f.moved_to = static_cast<uint32_t>(number_at(a, "node").value_or(0));
      f.moved_mono_s = started;
      if (const auto drive = number_at(a, "first_drive_mono_s")) f.control_back_s = *drive - *f.fault_mono_s;
      break;
    }
  }
  if (relay.contains("nodes") && relay["nodes"].is_array()) {
    for (const json& n : relay["nodes"]) {
      if (number_at(n, "id").value_or(0) != f.node_id) continue;
      if (n.contains("dropped") && n["dropped"].is_object()) {
        f.old_node_dropped = static_cast<uint64_t>(number_at(n["dropped"], "other_node").value_or(0) +
                                                   number_at(n["dropped"], "wrong_address").value_or(0));
      }
      const auto last = number_at(n, "last_command_mono_s");
      if (last && f.moved_mono_s && *last >= *f.moved_mono_s) f.old_node_obeyed_after_move_s = *last - *f.moved_mono_s;
    }
  }
}

void absorb_console_report(TrialResult& trial, const json& report, const std::string& process,
                           bool main_script) {
  if (main_script && report.contains("expectations") && report["expectations"].is_object()) {
    trial.expectations_passed += static_cast<uint64_t>(number_at(report["expectations"], "passed").value_or(0));
    trial.expectations_failed += static_cast<uint64_t>(number_at(report["expectations"], "failed").value_or(0));
  }
  absorb_rejections(trial, report, process);
}

void evaluate(TrialResult& trial, const Criteria& criteria) {
  auto fail = [&](std::string why) { trial.failures.push_back(std::move(why)); };
  if (trial.timed_out) fail("timed out");
  if (trial.fell) fail("the robot fell");
  if (!trial.edge_report_seen) fail("no edge report");
  for (const auto& p : trial.processes) {
    if (p.crashed) fail(p.name + " crashed: " + (p.exit ? describe(*p.exit) : "?"));
    if (p.unclean_exit) fail(p.name + " did not exit cleanly after SIGTERM: " + (p.exit ? describe(*p.exit) : "?"));
    if (p.report_expected && !p.report_found) fail(p.name + " wrote no report");
    if (p.memory.growing) {
      fail(p.name + " memory keeps growing: +" + std::to_string(p.memory.growth_kib) + " KiB");
    }
  }
  for (const auto& [cause, latencies] : trial.stops_ms) {
    auto bound_it = criteria.stop_bound_ms.find(cause);
    double bound = bound_it == criteria.stop_bound_ms.end() ? criteria.default_stop_bound_ms : bound_it->second;
    int over = 0;
    double worst = 0;
    for (double ms : latencies) {
      if (ms > bound) ++over;
      worst = std::max(worst, ms);
    }
    if (over > 0) {
      fail(std::to_string(over) + " " + cause + " stop(s) over " + format_double(bound, 0) + " ms (worst " +
           format_double(worst, 1) + " ms)");
    }
  }
  trial.unexplained.clear();
  for (const auto& [process, reasons] : trial.rejected) {
    auto budget_it = trial.budgets.find(process);
    RejectBudget budget = budget_it == trial.budgets.end() ? RejectBudget{} : budget_it->second;
    auto unexplained = unexplained_rejections(reasons, budget);
    for (const auto& [reason, n] : unexplained) {
      fail(std::to_string(n) + " unexplained " + reason + " rejection(s) at " + process);
    }
    if (!unexplained.empty()) trial.unexplained[process] = unexplained;
  }
  if (criteria.require_console_success) {
    if (!trial.console_exit_code) {
      fail("the console script did not finish");
    } else if (*trial.console_exit_code != 0) {
      fail("the console script failed (exit " + std::to_string(*trial.console_exit_code) + ", " +
           std::to_string(trial.expectations_failed) + " expectation(s) failed)");
    }
  }
  if (criteria.require_pickup && !trial.pickup_succeeded) fail("no successful pickup");
  if (trial.failover) evaluate_failover(*trial.failover, criteria, fail);
}

json to_json(const TrialResult& t) {
  json j;
  j["index"] = t.index;
  j["seed"] = t.seed;
  j["scenario"] = t.scenario;
  j["profile"] = t.profile;
  j["passed"] = t.passed();
  j["failures"] = t.failures;
  j["notes"] = t.notes;
  j["duration_s"] = t.duration_s;
  j["timed_out"] = t.timed_out;
  j["pickup"] = {{"attempted", t.pickup_attempted},
                 {"succeeded", t.pickup_succeeded},
                 {"time_s", t.pickup_time_s ? json(*t.pickup_time_s) : json(nullptr)}};
  if (t.against_limit) {
    const TimeAgainstLimit& a = *t.against_limit;
    j["pickup"]["against_limit"] = {{"approach_s", a.approach_s},
                                    {"at_limit_s", a.at_limit_s},
                                    {"path_m", a.path_m},
                                    {"rotation_rad", a.rotation_rad},
                                    {"approach_ratio", a.approach_ratio ? json(*a.approach_ratio) : json(nullptr)},
                                    {"pickup_ratio", a.pickup_ratio}};
  }
  if (t.start) {
    j["start"] = {{"distance_m", t.start->distance_m},
                  {"off_normal_deg", t.start->off_normal_deg},
                  {"bearing_deg", t.start->bearing_deg}};
  }
  j["fell"] = t.fell;
  j["peak_lean_rad"] = t.peak_lean_rad;
  j["stops_ms"] = json::object();
  for (const auto& [cause, v] : t.stops_ms) j["stops_ms"][cause] = v;
  j["false_stops"] = t.false_stops;
  j["console"] = {{"exit_code", t.console_exit_code ? json(*t.console_exit_code) : json(nullptr)},
                  {"expectations_passed", t.expectations_passed},
                  {"expectations_failed", t.expectations_failed}};
  j["hops"] = json::object();
  for (const auto& [hop, h] : t.hops) j["hops"][hop] = hop_json(h);
  j["rejected"] = json::object();
  for (const auto& [process, reasons] : t.rejected) j["rejected"][process] = reasons;
  j["unexplained_rejections"] = json::object();
  for (const auto& [process, reasons] : t.unexplained) j["unexplained_rejections"][process] = reasons;
  j["reject_budgets"] = json::object();
  for (const auto& [process, b] : t.budgets) {
    j["reject_budgets"][process] = {{"garbage", b.garbage},       {"wrong_key", b.wrong_key},
                                    {"replayed", b.replayed},     {"duplicated", b.duplicated},
                                    {"out_of_order", b.out_of_order}};
  }
  j["processes"] = json::array();
  for (const auto& p : t.processes) {
    j["processes"].push_back({{"name", p.name},
                              {"pid", p.pid},
                              {"exit", exit_json(p.exit)},
                              {"sent_signals", p.sent_signals},
                              {"crashed", p.crashed},
                              {"unclean_exit", p.unclean_exit},
                              {"report", p.report_path ? json(*p.report_path) : json(nullptr)},
                              {"report_found", p.report_found},
                              {"vm_hwm_kib", p.memory.peak_hwm_kib},
                              {"vm_rss_first_kib", p.memory.first_rss_kib},
                              {"vm_rss_last_kib", p.memory.last_rss_kib},
                              {"rss_growth_kib", p.memory.growth_kib},
                              {"memory_evaluated", p.memory.evaluated},
                              {"memory_growing", p.memory.growing}});
  }
  j["faults"] = json::array();
  for (const auto& f : t.faults) j["faults"].push_back({{"at_s", f.at_s}, {"what", f.what}, {"detail", f.detail}});
  if (t.failover) j["failover"] = failover_json(*t.failover);
  return j;
}

namespace {

// The index of the bin of `value` between consecutive edges (the last bin includes its upper edge);
// values outside go to the nearest end bin.
template <std::size_t N>
std::size_t bin_of(double value, const double (&edges)[N]) {
  for (std::size_t i = 1; i + 1 < N; ++i) {
    if (value < edges[i]) return i - 1;
  }
  return N - 2;
}

template <std::size_t N>
std::string bin_name(std::size_t i, const double (&edges)[N], const char* unit) {
  return format_double(edges[i], 1) + "-" + format_double(edges[i + 1], 1) + " " + unit;
}

// The trials with a start pose, binned by distance and by |bearing| (docs/scenario.md, "by_start"):
// per bin the trials, those that passed, the pickups that succeeded and the falls.
json start_bins(const std::vector<TrialResult>& trials) {
  constexpr std::size_t kD = std::size(kStartDistanceEdgesM) - 1;
  constexpr std::size_t kB = std::size(kStartBearingEdgesDeg) - 1;
  struct Count {
    int trials = 0, passed = 0, pickups = 0, falls = 0;
  };
  std::array<std::array<Count, kB>, kD> cells{};
  for (const auto& t : trials) {
    if (!t.start) continue;
    Count& c = cells[bin_of(t.start->distance_m, kStartDistanceEdgesM)][bin_of(std::abs(t.start->bearing_deg),
                                                                               kStartBearingEdgesDeg)];
    ++c.trials;
    c.passed += t.passed() ? 1 : 0;
    c.pickups += t.pickup_succeeded ? 1 : 0;
    c.falls += t.fell ? 1 : 0;
  }
  json out = json::array();
  for (std::size_t d = 0; d < kD; ++d) {
    for (std::size_t b = 0; b < kB; ++b) {
      const Count& c = cells[d][b];
      out.push_back({{"distance", bin_name(d, kStartDistanceEdgesM, "m")},
                     {"bearing", bin_name(b, kStartBearingEdgesDeg, "deg")},
                     {"trials", c.trials},
                     {"passed", c.passed},
                     {"pickups_succeeded", c.pickups},
                     {"falls", c.falls}});
    }
  }
  return out;
}

}  // namespace

json run_report(const RunInfo& info, const std::vector<TrialResult>& trials) {
  json j;
  j["tool"] = "fogbot-scenario";
  j["schema_version"] = 1;
  j["scenario"] = info.scenario;
  j["profile"] = info.profile;
  j["seed"] = info.seed;
  j["trials_requested"] = info.trials;
  j["jobs"] = info.jobs;
  j["bin_dir"] = info.bin_dir;
  j["started_utc"] = info.started_utc;
  j["wall_s"] = info.wall_s;

  int passed = 0, falls = 0, crashes = 0, pickups = 0;
  uint64_t false_stops = 0;
  double peak_lean = 0;
  std::vector<double> pickup_times, pickup_ratios, approach_ratios;
  std::map<std::string, std::vector<double>> stops;
  std::map<std::string, HopCounters> hops;
  std::map<std::string, std::map<std::string, uint64_t>> rejected;
  std::map<std::string, int64_t> peak_memory, max_growth;
  std::vector<double> control_back;
  int failover_trials = 0, not_back = 0, violations = 0, failover_pickups = 0, failover_pickups_done = 0;
  for (const auto& t : trials) {
    if (t.failover) {
      ++failover_trials;
      if (t.failover->control_back_s) {
        control_back.push_back(*t.failover->control_back_s);
      } else {
        ++not_back;
      }
      violations += t.failover->old_node_obeyed_after_move_s ? 1 : 0;
      if (t.failover->variant == "pickup") {
        ++failover_pickups;
        failover_pickups_done += t.pickup_succeeded ? 1 : 0;
      }
    }
    passed += t.passed() ? 1 : 0;
    falls += t.fell ? 1 : 0;
    pickups += t.pickup_succeeded ? 1 : 0;
    false_stops += t.false_stops;
    peak_lean = std::max(peak_lean, t.peak_lean_rad);
    if (t.pickup_succeeded && t.pickup_time_s) pickup_times.push_back(*t.pickup_time_s);
    if (t.pickup_succeeded && t.against_limit) {
      pickup_ratios.push_back(t.against_limit->pickup_ratio);
      if (t.against_limit->approach_ratio) approach_ratios.push_back(*t.against_limit->approach_ratio);
    }
    for (const auto& [cause, v] : t.stops_ms) stops[cause].insert(stops[cause].end(), v.begin(), v.end());
    for (const auto& [name, h] : t.hops) {
      auto& total = hops[name];
      total.sent += h.sent;
      total.delivered += h.delivered;
      total.lost += h.lost;
      total.duplicated += h.duplicated;
      total.reordered += h.reordered;
      total.out_of_order += h.out_of_order;
      total.dropped += h.dropped;
      total.injected += h.injected;
    }
    for (const auto& [process, reasons] : t.rejected) {
      for (const auto& [reason, n] : reasons) rejected[process][reason] += n;
    }
    for (const auto& p : t.processes) {
      crashes += p.crashed ? 1 : 0;
      auto role = role_of(p.name);
      peak_memory[role] = std::max(peak_memory[role], p.memory.peak_hwm_kib);
      max_growth[role] = std::max(max_growth[role], p.memory.growth_kib);
    }
  }
  json summary;
  summary["trials"] = trials.size();
  summary["passed"] = passed;
  summary["success_rate"] = trials.empty() ? 0.0 : static_cast<double>(passed) / static_cast<double>(trials.size());
  summary["pickups_succeeded"] = pickups;
  summary["pickup_time_s"] = percentiles_json(summarize(pickup_times));
  if (!pickup_ratios.empty()) {
    summary["against_limit"] = {{"pickup_ratio", spread_json(summarize(pickup_ratios))},
                                {"approach_ratio", spread_json(summarize(approach_ratios))}};
  }
  summary["falls"] = falls;
  summary["peak_lean_rad"] = peak_lean;
  summary["false_stops"] = false_stops;
  summary["crashes"] = crashes;
  summary["stop_latency_ms"] = json::object();
  for (const auto& [cause, v] : stops) summary["stop_latency_ms"][cause] = percentiles_json(summarize(v));
  summary["hops"] = json::object();
  for (const auto& [name, h] : hops) summary["hops"][name] = hop_json(h);
  summary["rejected"] = json::object();
  for (const auto& [process, reasons] : rejected) summary["rejected"][process] = reasons;
  summary["peak_vm_hwm_kib"] = peak_memory;
  summary["max_rss_growth_kib"] = max_growth;
  if (failover_trials > 0) {
    summary["failover"] = {{"trials", failover_trials},
                           {"control_back_s", percentiles_json(summarize(control_back))},
                           {"not_back", not_back},
                           {"old_node_obeyed_after_move", violations},
                           {"pickups", {{"trials", failover_pickups}, {"succeeded", failover_pickups_done}}}};
  }
  if (std::any_of(trials.begin(), trials.end(), [](const TrialResult& t) { return t.start.has_value(); })) {
    summary["by_start"] = start_bins(trials);
  }
  j["summary"] = summary;
  j["passed"] = passed == static_cast<int>(trials.size()) && !trials.empty();
  j["trials"] = json::array();
  for (const auto& t : trials) j["trials"].push_back(to_json(t));
  return j;
}

std::string run_table(const RunInfo& info, const std::vector<TrialResult>& trials) {
  json r = run_report(info, trials);
  const json& s = r["summary"];
  std::ostringstream out;
  out << "fogbot-scenario: " << info.scenario << " on " << info.profile << ", seed " << info.seed << ", "
      << trials.size() << " trial(s), " << info.jobs << " at a time: " << s["passed"].get<int>() << "/"
      << trials.size() << " passed\n\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-5s %-5s %-8s %-9s %-5s %-9s %-6s %s\n", "trial", "ok", "pickup", "time_s",
                "fell", "lean_rad", "stops", "failures");
  out << line;
  for (const auto& t : trials) {
    std::size_t stop_count = 0;
    for (const auto& [cause, v] : t.stops_ms) stop_count += v.size();
    std::string failures;
    for (const auto& f : t.failures) {
      if (!failures.empty()) failures += "; ";
      failures += f;
    }
    std::snprintf(line, sizeof line, "%-5d %-5s %-8s %-9s %-5s %-9.3f %-6zu ", t.index, t.passed() ? "PASS" : "FAIL",
                  t.pickup_succeeded ? "yes" : (t.pickup_attempted ? "failed" : "-"),
                  t.pickup_time_s ? format_double(*t.pickup_time_s, 1).c_str() : "-", t.fell ? "YES" : "no",
                  t.peak_lean_rad, stop_count);
    out << line << failures << "\n";
  }
  if (!s["stop_latency_ms"].empty()) {
    out << "\nstop latency ms by cause    n      median   p95      p99      max\n";
    for (const auto& [cause, p] : s["stop_latency_ms"].items()) {
      std::snprintf(line, sizeof line, "  %-24s %-6zu %-8.1f %-8.1f %-8.1f %-8.1f\n", cause.c_str(),
                    p["count"].get<std::size_t>(), p["median"].get<double>(), p["p95"].get<double>(),
                    p["p99"].get<double>(), p["max"].get<double>());
      out << line;
    }
  }
  if (s.contains("against_limit")) {
    const json& pickup = s["against_limit"]["pickup_ratio"];
    const json& approach = s["against_limit"]["approach_ratio"];
    out << "\npickup time against the same path at the speed limits: median " << format_double(pickup["median"].get<double>(), 2)
        << "x (min " << format_double(pickup["min"].get<double>(), 2) << ", max " << format_double(pickup["max"].get<double>(), 2)
        << "); the approach alone: median "
        << (approach["count"].get<std::size_t>() > 0 ? format_double(approach["median"].get<double>(), 2) + "x" : std::string("-"))
        << "\n";
  }
  if (s.contains("by_start")) {
    out << "\nby start (distance from the tag, |bearing| off the direction to it): passed/trials, pickups, falls\n";
    for (const auto& bin : s["by_start"]) {
      if (bin["trials"].get<int>() == 0) continue;
      std::snprintf(line, sizeof line, "  %-12s %-14s %3d/%-3d  pickups %-3d falls %d\n",
                    bin["distance"].get<std::string>().c_str(), bin["bearing"].get<std::string>().c_str(),
                    bin["passed"].get<int>(), bin["trials"].get<int>(), bin["pickups_succeeded"].get<int>(),
                    bin["falls"].get<int>());
      out << line;
    }
  }
  if (s.contains("failover")) {
    const json& f = s["failover"];
    const json& back = f["control_back_s"];
    out << "\nfailover: control back after the fault, s: n " << back["count"].get<std::size_t>() << ", median "
        << format_double(back["median"].get<double>(), 2) << ", p99 " << format_double(back["p99"].get<double>(), 2)
        << ", max " << format_double(back["max"].get<double>(), 2) << "; not back " << f["not_back"].get<int>()
        << "; old node obeyed after the move " << f["old_node_obeyed_after_move"].get<int>() << "; pickups "
        << f["pickups"]["succeeded"].get<int>() << "/" << f["pickups"]["trials"].get<int>() << "\n";
    std::snprintf(line, sizeof line, "  %-5s %-9s %-5s %-5s %-7s %s\n", "trial", "variant", "node", "to", "back_s",
                  "old node dropped");
    out << line;
    for (const auto& t : trials) {
      if (!t.failover) continue;
      const FailoverOutcome& fo = *t.failover;
      std::snprintf(line, sizeof line, "  %-5d %-9s %-5u %-5s %-7s %llu\n", t.index, fo.variant.c_str(), fo.node_id,
                    fo.moved_to ? std::to_string(*fo.moved_to).c_str() : "-",
                    fo.control_back_s ? format_double(*fo.control_back_s, 2).c_str() : "-",
                    static_cast<unsigned long long>(fo.old_node_dropped));
      out << line;
    }
  }
  out << "false stops: " << s["false_stops"].get<uint64_t>() << ", falls: " << s["falls"].get<int>()
      << ", crashes: " << s["crashes"].get<int>() << "\n";
  if (!s["hops"].empty()) {
    out << "\ndatagrams per hop          sent     delivered lost     out_order dup      dropped  injected\n";
    for (const auto& [name, h] : s["hops"].items()) {
      std::snprintf(line, sizeof line, "  %-24s %-8llu %-9llu %-8llu %-9llu %-8llu %-8llu %-8llu\n", name.c_str(),
                    static_cast<unsigned long long>(h["sent"].get<uint64_t>()),
                    static_cast<unsigned long long>(h["delivered"].get<uint64_t>()),
                    static_cast<unsigned long long>(h["lost"].get<uint64_t>()),
                    static_cast<unsigned long long>(h["out_of_order"].get<uint64_t>()),
                    static_cast<unsigned long long>(h["duplicated"].get<uint64_t>()),
                    static_cast<unsigned long long>(h["dropped"].get<uint64_t>()),
                    static_cast<unsigned long long>(h["injected"].get<uint64_t>()));
      out << line;
    }
  }
  if (!s["rejected"].empty()) {
    out << "\nrejected datagrams by process and reason\n";
    for (const auto& [process, reasons] : s["rejected"].items()) {
      out << "  " << process << ":";
      for (const auto& [reason, n] : reasons.items()) out << " " << reason << "=" << n.get<uint64_t>();
      out << "\n";
    }
  }
  out << "\npeak memory (VmHWM KiB) and largest RSS growth after warm-up\n";
  for (const auto& [role, kib] : s["peak_vm_hwm_kib"].items()) {
    out << "  " << role << ": " << kib.get<int64_t>() << " KiB, growth " << s["max_rss_growth_kib"][role].get<int64_t>()
        << " KiB\n";
  }
  return out.str();
}

}  // namespace fogbot::scenario
