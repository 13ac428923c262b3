// fogbot-bench-ibvs: closed-loop pickup over seeded trials, delays 0..600 ms, static and carried targets,
// for four controller variants (full; no gain scheduling; no prediction; neither = the paper's law on
// raw detections, the baseline). Prints JSON: success rate, first-grasp-in-tolerance rate, time to
// commit and to done (median, p90), worst overshoot, oscillation count, and ratios against the
// baseline measured in the same run; plus the controller's step cost.
//
// Usage: fogbot-bench-ibvs [trials_per_cell (default 60)]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/percentiles.hpp"
#include "server/ibvs/pickup_controller.hpp"
#include "tests/server/ibvs/kinematic_loop.hpp"

namespace {

using fogbot::server::ibvs::PickupCommand;
using fogbot::server::ibvs::PickupConfig;
using fogbot::server::ibvs::PickupController;
namespace loop = fogbot::server::ibvs::testing;

// Nearest-rank percentiles (fogbot::stats); -1 when no trial gave a time.
nlohmann::json median_p90(const std::vector<double>& values) {
  if (values.empty()) return {{"median", -1}, {"p90", -1}};
  const fogbot::stats::Percentiles p = fogbot::stats::summarize(values);
  return {{"median", p.median}, {"p90", p.p90}};
}

struct Variant {
  const char* name;
  bool predict;
  bool schedule;
};

nlohmann::json run_cell(const Variant& variant, double delay_s, double max_speed_mps, int trials) {
  PickupConfig config;
  config.predict = variant.predict;
  config.schedule_gain = variant.schedule;
  int done = 0, first = 0, swings = 0, lost = 0;
  double worst_overshoot = 0;
  std::vector<double> commit_s, done_s;
  for (int i = 0; i < trials; ++i) {
    loop::LoopScenario scenario;
    scenario.seed = 20'000 + static_cast<uint64_t>(i);  // the same worlds for every variant
    scenario.delay_s = delay_s;
    scenario.target_speed_mps = max_speed_mps * static_cast<double>(1 + i % 3) / 3.0;
    const loop::LoopResult r = loop::run_loop(scenario, config);
    if (r.done) {
      ++done;
      done_s.push_back(r.time_to_done_s);
    }
    if (r.time_to_first_commit_s >= 0) commit_s.push_back(r.time_to_first_commit_s);
    if (r.first_attempt_in_tolerance) ++first;
    if (r.saw_lost) ++lost;
    swings += r.size_swings;
    worst_overshoot = std::max(worst_overshoot, r.max_overshoot_m);
  }
  nlohmann::json cell;
  cell["variant"] = variant.name;
  cell["delay_ms"] = static_cast<int>(delay_s * 1000 + 0.5);
  cell["target"] = max_speed_mps > 0 ? "carried" : "static";
  cell["trials"] = trials;
  cell["success_rate"] = static_cast<double>(done) / trials;
  cell["first_grasp_in_tolerance_rate"] = static_cast<double>(first) / trials;
  cell["lost_rate"] = static_cast<double>(lost) / trials;
  cell["time_to_commit_s"] = median_p90(commit_s);
  cell["time_to_done_s"] = median_p90(done_s);
  cell["worst_overshoot_m"] = worst_overshoot;
  cell["size_swings"] = swings;
  return cell;
}

nlohmann::json step_cost() {
  // Wall time of PickupController::step with a fresh frame and telemetry each call (steady_clock).
  PickupConfig config;
  PickupController controller(config, fogbot::server::ibvs::CameraModel{});
  controller.start(0);
  std::vector<double> ns;
  int64_t now = 0;
  volatile float sink = 0;
  for (int k = 0; k < 20'000; ++k) {
    now += 200'000;
    controller.on_robot_motion({now, 0, 0, 0, 0.5});
    controller.on_features({true, 300.0 + (k % 7), 250.0, 100.0, 7, now - 100'000, std::nullopt});
    const auto t0 = std::chrono::steady_clock::now();
    const PickupCommand c = controller.step(now);
    const auto t1 = std::chrono::steady_clock::now();
    sink = sink + c.linear_mps;
    ns.push_back(static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
    if (k % 500 == 499) controller.start(now);  // stay in the servo phases
  }
  const fogbot::stats::Percentiles p = fogbot::stats::summarize(ns);
  return {{"median_us", p.median / 1000.0}, {"p99_us", p.p99 / 1000.0}, {"max_us", p.max / 1000.0}};
}

}  // namespace

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::max(1, std::atoi(argv[1])) : 60;
  const Variant variants[] = {{"full", true, true},
                              {"no_schedule", true, false},
                              {"no_predict", false, true},
                              {"baseline", false, false}};
  const double delays[] = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  const auto wall0 = std::chrono::steady_clock::now();
  nlohmann::json cells = nlohmann::json::array();
  for (double speed : {0.0, 0.3}) {
    for (double delay : delays) {
      std::vector<nlohmann::json> row;
      for (const Variant& v : variants) row.push_back(run_cell(v, delay, speed, trials));
      const nlohmann::json base = row.back();
      for (auto& cell : row) {
        const double base_rate = base["success_rate"].get<double>();
        const double base_median = base["time_to_done_s"]["median"].get<double>();
        const double median = cell["time_to_done_s"]["median"].get<double>();
        // A ratio is null when the baseline has nothing to compare with (no success at all).
        nlohmann::json ratios = {{"success_rate_ratio", nullptr}, {"median_time_ratio", nullptr}};
        if (base_rate > 0) ratios["success_rate_ratio"] = cell["success_rate"].get<double>() / base_rate;
        if (base_median > 0 && median > 0) ratios["median_time_ratio"] = median / base_median;
        cell["vs_baseline"] = ratios;
        cells.push_back(cell);
      }
    }
  }
  nlohmann::json out;
  out["bench"] = "fogbot-bench-ibvs";
  out["model"] = "tests/server/ibvs/kinematic_loop.hpp: unicycle + height, 5 Hz control and detections, "
                 "telemetry 20 Hz, detection delay D, telemetry and command delay D/2, robot lag 75-225 ms";
  out["carried_target"] = "0.1/0.2/0.3 m/s for 6 s, then still";
  out["cells"] = cells;
  out["step_cost"] = step_cost();
  out["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
