// fogbot-bench-steep-grasp: what a grasp does to the box when it is committed close to the box and
// far off its tag's normal, as the pickups of close, steep `anywhere` starts commit it (the first
// grasp of `fogbot-scenario --scenario anywhere --profile lte-bad --seed 31 --first-trial 16`:
// 0.62 m from the box centre, 43 degrees off the normal; seed 40 trial 39 alike). The ODE model (no
// camera), the robot placed on a grid around that pose on both sides of the normal (x 1.485 +- 0.03
// m, |y| 0.34 +- 0.03 m, |yaw| 0.76 +- 0.05 rad, turned towards the box: 54 poses), 1 s standing,
// then the grasp and 8 s. Per pose: the box lifted (held clear of the table at the end), left on
// the table (the grasp failed) or knocked off (on the floor). Prints JSON: the counts per variant
// of the balance law, in one run:
//   cascade                 the default BalanceConfig (the 0.6 s lean estimate while reaching)
//   cascade_fast_reaching   the fast estimate also while reaching (the cascade as it was before)
//   cascade_before          the earlier cascade (0.6 s estimate throughout, kp 0.12, kd 7)
// Usage: fogbot-bench-steep-grasp
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/world.hpp"

namespace {

struct Variant {
  const char* name;
  fogbot::sim::BalanceConfig config;
};

std::vector<Variant> variants() {
  fogbot::sim::BalanceConfig fast_reaching;
  fast_reaching.cascade_fast_lean_estimate_reaching = true;
  fogbot::sim::BalanceConfig before;
  before.cascade_fast_lean_estimate = false;
  before.velocity_kp = 0.12;
  before.lean_kd = 7.0;
  return {{"cascade", fogbot::sim::BalanceConfig{}},
          {"cascade_fast_reaching", fast_reaching},
          {"cascade_before", before}};
}

enum class Outcome { lifted, on_table, knocked_off };

Outcome grasp_from(const fogbot::sim::Pose2& pose, const fogbot::sim::BalanceConfig& controller) {
  fogbot::sim::SceneConfig config;
  config.camera = false;
  config.robot_start = pose;
  config.controller = controller;
  fogbot::sim::World world(config);
  fogbot::sim::BalancerCommand command;
  command.height_m = config.start_height_m;
  world.set_command(command);
  world.step(1'000'000);
  command.arm = fogbot::sim::ArmAction::grasp;
  world.set_command(command);
  for (int i = 0; i < 1600; ++i) world.step(5000);
  const fogbot::sim::GroundTruth t = world.truth();
  if (world.state().arm == fogbot::sim::ArmPhase::holding && t.box_attached) return Outcome::lifted;
  // The box's centre stands 0.607 m up on the table and 0.15 m on the floor.
  return t.box_position_m.z() > 0.5 ? Outcome::on_table : Outcome::knocked_off;
}

}  // namespace

int main(int argc, char**) {
  if (argc > 1) {
    std::cerr << "usage: fogbot-bench-steep-grasp\n";
    return 2;
  }
  std::vector<fogbot::sim::Pose2> poses;
  for (const int side : {1, -1}) {
    for (const double dx : {-0.03, 0.0, 0.03}) {
      for (const double dy : {-0.03, 0.0, 0.03}) {
        for (const double dyaw : {-0.05, 0.0, 0.05}) {
          poses.push_back({1.485 + dx, side * (0.34 + dy), -side * (0.76 + dyaw)});
        }
      }
    }
  }
  nlohmann::json out;
  out["bench"] = "fogbot-bench-steep-grasp";
  out["poses"] = poses.size();
  out["variants"] = nlohmann::json::array();
  for (const Variant& v : variants()) {
    int lifted = 0, on_table = 0, knocked_off = 0;
    for (const fogbot::sim::Pose2& p : poses) {
      switch (grasp_from(p, v.config)) {
        case Outcome::lifted: ++lifted; break;
        case Outcome::on_table: ++on_table; break;
        case Outcome::knocked_off: ++knocked_off; break;
      }
    }
    out["variants"].push_back(
        {{"variant", v.name}, {"lifted", lifted}, {"on_table", on_table}, {"knocked_off", knocked_off}});
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}
