// fogbot-bench-stop-rest: how the simulated robot comes to rest after a stop (issue 16's target:
// |v| < 0.05 m/s within 1.5 s of the stop and no motion after). The 200 Hz balance controller on the
// ODE model (no camera), driven as the edge drives it: up to speed at the edge's 1 m/s^2 (yaw at
// 2 rad/s^2), 3 s of cruise, then the commanded speed ramps down at the edge's stop deceleration
// (2 m/s^2; an e-stop 4 m/s^2; yaw twice that in rad/s^2), then 6 s at zero. Per stop: when the
// true speed and yaw rate were first under 0.05 (m/s, rad/s) with the command at zero ("settle"),
// the largest speed and yaw rate after that, when the speed first rose to 0.05 m/s again
// ("rebound"), the largest speed from 0.1 s after settling (past the crossing itself, where the
// wheel speed's tick-to-tick jitter of about 0.004 m/s is of the order of its fall per tick), and how far
// the robot moved after settling. Prints JSON: every stop, and per case the
// median and the spread over the seeds, for each balance law (BalanceConfig::law) in the same run:
// `cascade` (the default BalanceConfig), `cascade_before` (the cascade as it was before the fast lean
// estimate: the axle's acceleration filtered at 0.6 s, velocity kp 0.12, lean kd 7) and
// `state_feedback`. One more case reverses at 0.3 m/s holding the box (grasped from the table at the
// grasp spot first, 7 s); it is counted apart (`holding_stops...`), since the cascade holds a box on its
// arms-busy gains.
// The third argument sets the physics' solver iterations (SceneConfig::solver_iterations): the yaw
// rate after a stop holding the box is mostly the solver's jitter (docs/benchmarks.md).
// Usage: fogbot-bench-stop-rest [seeds, default 3] [cascade|cascade_before|state_feedback|all, default all]
//                               [solver iterations, default the scene's]
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/percentiles.hpp"
#include "sim/world.hpp"

namespace {

constexpr int64_t kTickUs = 5000;
constexpr double kTickS = 0.005;
constexpr double kRestMps = 0.05;
constexpr double kRestRadps = 0.05;

struct Case {
  const char* name;
  double linear_mps, yaw_radps, decel_mps2;
  bool holding = false;  // grasps the box from the table first (the cascade's arms-busy gains)
};

struct Rest {
  double settle_s = -1;       // -1: never settled
  double speed_after_mps = 0;
  double yaw_after_radps = 0;
  double speed_from_100ms_mps = 0;    // the largest |v| from 0.1 s after settling
  double rebound_after_settle_s = -1;  // -1: no rebound
  double drift_after_m = 0;
  bool held = true;  // a holding case: the box was grasped and still held at the end
};

double towards(double value, double target, double step) {
  return value < target ? std::min(value + step, target) : std::max(value - step, target);
}

// A balance law as the bench names it, and the controller's configuration for it.
struct Law {
  const char* name;
  fogbot::sim::BalanceConfig config;
};

std::vector<Law> laws() {
  fogbot::sim::BalanceConfig before;
  before.cascade_fast_lean_estimate = false;
  before.velocity_kp = 0.12;
  before.lean_kd = 7.0;
  fogbot::sim::BalanceConfig state_feedback;
  state_feedback.law = fogbot::sim::BalanceLaw::state_feedback;
  return {{"cascade", fogbot::sim::BalanceConfig{}}, {"cascade_before", before}, {"state_feedback", state_feedback}};
}

Rest stop_once(const Case& c, uint64_t seed, const fogbot::sim::BalanceConfig& controller,
               int solver_iterations) {
  fogbot::sim::SceneConfig config;
  config.seed = seed;
  config.solver_iterations = solver_iterations;
  config.controller = controller;
  config.camera = false;
  if (c.holding) {
    config.robot_start = {config.box_position_m.x() - fogbot::sim::scene::kGraspStandoffM, 0.0, 0.0};
  } else {
    config.box = fogbot::sim::BoxPlacement::none;
  }
  fogbot::sim::World world(config);
  fogbot::sim::BalancerCommand command;
  if (c.holding) command.height_m = config.start_height_m;
  world.set_command(command);
  for (int i = 0; i < 200; ++i) world.step(kTickUs);  // 1 s standing
  if (c.holding) {  // grasp and lift: 7 s
    command.arm = fogbot::sim::ArmAction::grasp;
    world.set_command(command);
    for (int i = 0; i < 1400; ++i) world.step(kTickUs);
  }
  for (int i = 0; i < 600; ++i) {                      // up to speed, cruise: 3 s
    command.linear_mps = towards(command.linear_mps, c.linear_mps, 1.0 * kTickS);
    command.yaw_rate_radps = towards(command.yaw_rate_radps, c.yaw_radps, 2.0 * kTickS);
    world.set_command(command);
    world.step(kTickUs);
  }
  Rest rest;
  Eigen::Vector3d settled_at = Eigen::Vector3d::Zero();
  for (int i = 1; i <= 1400; ++i) {  // 7 s from the stop
    command.linear_mps = towards(command.linear_mps, 0.0, c.decel_mps2 * kTickS);
    command.yaw_rate_radps = towards(command.yaw_rate_radps, 0.0, 2.0 * c.decel_mps2 * kTickS);
    world.set_command(command);
    world.step(kTickUs);
    const double t = i * kTickS;
    const fogbot::sim::GroundTruth truth = world.truth();
    const double v = std::abs(truth.forward_speed_mps);
    const double w = std::abs(truth.yaw_rate_radps);
    if (rest.settle_s < 0) {
      if (v < kRestMps && w < kRestRadps && command.linear_mps == 0.0 && command.yaw_rate_radps == 0.0) {
        rest.settle_s = t;
        settled_at = truth.chassis_position_m;
      }
      continue;
    }
    rest.speed_after_mps = std::max(rest.speed_after_mps, v);
    if (t >= rest.settle_s + 0.1) rest.speed_from_100ms_mps = std::max(rest.speed_from_100ms_mps, v);
    rest.yaw_after_radps = std::max(rest.yaw_after_radps, w);
    if (rest.rebound_after_settle_s < 0 && v >= kRestMps) rest.rebound_after_settle_s = t - rest.settle_s;
    rest.drift_after_m = std::max(rest.drift_after_m, (truth.chassis_position_m - settled_at).head<2>().norm());
  }
  rest.held = !c.holding || (world.state().box_grasped && world.truth().box_attached && !world.truth().fallen);
  return rest;
}

nlohmann::json spread(const std::vector<double>& v) {
  const fogbot::stats::Percentiles p = fogbot::stats::summarize(v);
  return {{"median", p.median}, {"min", p.min}, {"max", p.max}};
}

nlohmann::json run_law(const Law& law, int seeds, int solver_iterations);

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 3;
  const std::string which = argc > 2 ? argv[2] : "all";
  const int solver_iterations = argc > 3 ? std::atoi(argv[3]) : fogbot::sim::SceneConfig{}.solver_iterations;
  const std::vector<Law> all = laws();
  const bool known = which == "all" || std::any_of(all.begin(), all.end(), [&](const Law& l) { return which == l.name; });
  if (seeds < 1 || seeds > 100 || argc > 4 || !known || solver_iterations < 1 || solver_iterations > 100) {
    std::cerr << "usage: fogbot-bench-stop-rest [seeds 1..100] [cascade|cascade_before|state_feedback|all]"
                 " [ODE solver iterations 1..100, default the scene's]\n";
    return 2;
  }
  nlohmann::json out;
  out["bench"] = "fogbot-bench-stop-rest";
  out["target"] = {{"settle_within_s", 1.5}, {"rest_mps", kRestMps}, {"rest_radps", kRestRadps}};
  out["solver_iterations"] = solver_iterations;
  out["laws"] = nlohmann::json::array();
  for (const Law& law : all) {
    if (which != "all" && which != law.name) continue;
    out["laws"].push_back(run_law(law, seeds, solver_iterations));
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}

namespace {

nlohmann::json run_law(const Law& law, int seeds, int solver_iterations) {
  const Case cases[] = {{"straight 0.4", 0.4, 0.0, 2.0},
                        {"turning 0.4, 0.6 rad/s", 0.4, 0.6, 2.0},
                        {"reverse 0.3", -0.3, 0.0, 2.0},
                        {"e-stop 0.4", 0.4, 0.0, 4.0},
                        {"full speed 0.6", 0.6, 0.0, 2.0},
                        {"reverse 0.3 holding the box", -0.3, 0.0, 2.0, true}};
  nlohmann::json out;
  out["law"] = law.name;
  out["cases"] = nlohmann::json::array();
  int meeting = 0, stops = 0, holding_meeting = 0, holding_stops = 0, holding_dropped = 0;
  for (const Case& c : cases) {
    std::vector<double> settle, speed_after, speed_later, rebound, drift;
    nlohmann::json runs = nlohmann::json::array();
    for (int s = 1; s <= seeds; ++s) {
      const Rest r = stop_once(c, static_cast<uint64_t>(s), law.config, solver_iterations);
      const bool meets = r.settle_s >= 0 && r.settle_s <= 1.5 && r.speed_after_mps < kRestMps &&
                         r.yaw_after_radps < kRestRadps;
      if (c.holding) {
        holding_meeting += meets ? 1 : 0;
        ++holding_stops;
        holding_dropped += r.held ? 0 : 1;
      } else {
        meeting += meets ? 1 : 0;
        ++stops;
      }
      runs.push_back({{"seed", s},
                      {"settle_s", r.settle_s},
                      {"speed_after_mps", r.speed_after_mps},
                      {"speed_from_100ms_after_mps", r.speed_from_100ms_mps},
                      {"yaw_after_radps", r.yaw_after_radps},
                      {"rebound_after_settle_s", r.rebound_after_settle_s},
                      {"drift_after_m", r.drift_after_m},
                      {"meets_target", meets},
                      {"box_held", r.held}});
      settle.push_back(r.settle_s);
      speed_after.push_back(r.speed_after_mps);
      speed_later.push_back(r.speed_from_100ms_mps);
      if (r.rebound_after_settle_s >= 0) rebound.push_back(r.rebound_after_settle_s);
      drift.push_back(r.drift_after_m);
    }
    out["cases"].push_back({{"case", c.name},
                            {"settle_s", spread(settle)},
                            {"speed_after_mps", spread(speed_after)},
                            {"speed_from_100ms_after_mps", spread(speed_later)},
                            {"rebound_after_settle_s", spread(rebound)},
                            {"rebounds", rebound.size()},
                            {"drift_after_m", spread(drift)},
                            {"runs", runs}});
  }
  out["stops"] = stops;
  out["stops_meeting_target"] = meeting;
  out["holding_stops"] = holding_stops;  // not in the counts above
  out["holding_stops_meeting_target"] = holding_meeting;
  out["holding_stops_box_lost"] = holding_dropped;
  return out;
}

}  // namespace
