// fogbot-sim: runs a simulated scene headless and prints a summary, or serves the simulated robot as
// the edge agent's external low-level controller (see --help).
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include "common/cli.hpp"
#include "common/cli_checks.hpp"
#include "sim/lowlevel/serve.hpp"
#include "sim/scene_runner.hpp"

namespace {

constexpr const char* kSummary =
    "Runs the simulated robot (ODE physics at 1 kHz, 200 Hz balance controller) headless.\n"
    "Scenes: balance: stand still; push: seeded random pushes on the chassis; pickup: drive 0.7 m by\n"
    "odometry to the grasp spot, grasp the box on the table; carrier: a person walks a seeded path,\n"
    "stops at the grasp spot, the robot grasps. With --serve, the simulated robot is instead the edge\n"
    "agent's external low-level controller over UDP in real time (docs/balancer_link.md).";

/// Writes the scene's JSON report; false (with the reason on stderr) when it cannot.
bool write_report(const std::string& path, const std::string& json) {
  std::ofstream out(path);
  out << json << "\n";
  out.close();
  if (out) return true;
  std::cerr << "fogbot-sim: cannot write the report to " << path << "\n";
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  fogbot::sim::SceneRunOptions options;
  std::string scene = "balance", report_path, serve, key_path, serve_scene = "static";
  std::string law = fogbot::sim::to_string(options.law);
  fogbot::cli::Program program("fogbot-sim", kSummary);
  auto& app = program.app;
  app.add_option("--scene", scene, "balance, push, pickup or carrier")
      ->check(CLI::IsMember({"balance", "push", "pickup", "carrier"}));
  auto* duration = app.add_option("--duration-s", options.duration_s,
                                  "simulated seconds; with --serve, real seconds (0, its default: until "
                                  "SIGINT or SIGTERM)");
  app.add_option("--seed", options.seed, "seed of every random choice")->check(fogbot::cli::not_negative());
  app.add_option("--push-n", options.push_ns, "push scene: impulse of each push, N s");
  app.add_option("--push-interval-s", options.push_interval_s, "push scene: mean time between pushes");
  app.add_option("--slope-rad", options.slope_rad, "floor slope (gravity tilt), rising forward, [-0.35, 0.35]");
  app.add_option("--friction", options.floor_friction, "floor friction coefficient");
  app.add_option("--box-extra-kg", options.box_extra_mass_kg, "mass added to the 1 kg box");
  app.add_option("--balance-law", law,
                 "the balance controller's law: cascade or state_feedback (docs/sim.md, step 5; default " + law + ")")
      ->check(fogbot::cli::parsed_by([](const std::string& text) { fogbot::sim::parse_balance_law(text); },
                                     "cascade|state_feedback"));
  app.add_flag("--dodge", options.dodge, "carrier scene: the person moves the box after the robot commits to the grasp");
  app.add_flag("--camera", options.camera, "render camera frames at 15 Hz (costs time; implied by --dump-frames)");
  app.add_option("--dump-frames", options.dump_frames_dir, "write the camera frames as PNG files into DIR")
      ->check(fogbot::cli::writable_directory());
  app.add_option("--report", report_path, "write a JSON summary to FILE")->check(fogbot::cli::writable_file());
  auto* key = app.add_option("--key", key_path, "with --serve: the link's key file (fogbot-keygen --role low-level)")
                  ->check(CLI::ExistingFile);
  app.add_option("--serve", serve, "serve as the external low-level controller on HOST:PORT instead of running a scene")
      ->needs(key);
  app.add_option("--serve-scene", serve_scene, "with --serve: static, turned, anywhere, two_boxes, carrier or empty, varied by --seed")
      ->check(CLI::IsMember({"static", "turned", "anywhere", "two_boxes", "carrier", "empty"}));
  if (const auto status = program.parse(argc, argv)) return *status;

  try {
    options.law = fogbot::sim::parse_balance_law(law);
    if (!serve.empty()) {
      return fogbot::sim::run_serve(serve, key_path, serve_scene, options.seed,
                                    duration->count() > 0 ? options.duration_s : 0.0, report_path, options.law);
    }
    if (!fogbot::sim::parse_scene_kind(scene, options.kind)) throw std::invalid_argument("unknown scene " + scene);
    options.validate();
    if (!options.dump_frames_dir.empty()) std::filesystem::create_directories(options.dump_frames_dir);
  } catch (const std::filesystem::filesystem_error& e) {
    return program.refuse(std::invalid_argument("--dump-frames: " + std::string(e.what())));
  } catch (const std::invalid_argument& e) {
    return program.refuse(e);
  } catch (const std::exception& e) {
    std::cerr << "fogbot-sim: " << e.what() << "\n";
    return 1;
  }
  try {
    const fogbot::sim::SceneReport report = fogbot::sim::run_scene(options, std::cout);
    const std::string json = report.to_json();
    std::cout << json << "\n";
    if (!report_path.empty() && !write_report(report_path, json)) return 1;
    return report.fallen ? 1 : 0;
  } catch (const std::exception& e) {
    std::cerr << "fogbot-sim: " << e.what() << "\n";
    return 1;
  }
}
