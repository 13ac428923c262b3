// fogbot-sim-trace: prints the world's behaviour fingerprints (tests/sim/world_trace.hpp), one line
// per scripted scene. Run it before and after a change to World that should not change behaviour
// and compare the output.
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/cli_checks.hpp"
#include "tests/sim/world_trace.hpp"

int main(int argc, char** argv) {
  uint64_t seed = 1;
  double seconds = 16.0;
  std::vector<std::string> scenes = fogbot::sim::trace::scene_names();
  fogbot::cli::Program program("fogbot-sim-trace",
                               "Runs seeded, scripted simulated scenes and prints hashes of every step's ground truth,\n"
                               "robot state, sensor reading and rendered frame.");
  program.app.add_option("--seed", seed, "seed of every scene")->check(fogbot::cli::not_negative());
  program.app.add_option("--seconds", seconds, "simulated seconds per scene")->check(CLI::Range(0.01, 600.0));
  program.app.add_option("--scene", scenes, "scenes to run")->check(CLI::IsMember(fogbot::sim::trace::scene_names()));
  if (const auto status = program.parse(argc, argv)) return *status;
  for (const std::string& scene : scenes) {
    std::cout << fogbot::sim::trace::to_string(fogbot::sim::trace::run_trace(scene, seed, seconds)) << "\n";
  }
  return 0;
}
