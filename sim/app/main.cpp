// fogbot-sim: runs a simulated scene headless and prints a summary (see --help).
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include "sim/lowlevel/serve.hpp"
#include "sim/scene_runner.hpp"

namespace {

constexpr const char* kHelp = R"(usage: fogbot-sim [flags]
Runs the simulated robot (ODE physics at 1 kHz, 200 Hz balance controller) headless.
  --scene NAME          balance | push | pickup | carrier (default balance)
                          balance: stand still; push: seeded random pushes on the chassis;
                          pickup: drive 0.7 m by odometry to the grasp spot, grasp the box on the table;
                          carrier: a person walks a seeded path, stops at the grasp spot, robot grasps
  --duration-s S        simulated seconds (default 20)
  --seed N              seed of every random choice (default 1)
  --push-n NS           push scene: impulse of each push, N s (default 5)
  --push-interval-s S   push scene: mean time between pushes (default 4)
  --slope-rad A         floor slope (gravity tilt), rising forward, [-0.35, 0.35] (default 0)
  --friction MU         floor friction coefficient (default 1)
  --box-extra-kg KG     mass added to the 1 kg box (default 0)
  --dodge               carrier scene: the person moves the box after the robot commits to the grasp
  --camera              render camera frames at 15 Hz (costs time; implied by --dump-frames)
  --dump-frames DIR     write the camera frames as PNG files into DIR
  --report FILE         write a JSON summary to FILE
  --serve HOST:PORT     serve as the edge agent's external low-level controller over UDP in real time
                          (docs/balancer_link.md) instead of running a scene; --duration-s 0 runs until
                          SIGINT/SIGTERM
  --key FILE            with --serve: the link's key file (fogbot-keygen --role low-level)
  --serve-scene NAME    with --serve: static | carrier | empty (default static), varied by --seed
  --help                this text
)";

bool parse_number(const std::string& text, double& value) {
  try {
    size_t used = 0;
    value = std::stod(text, &used);
    return used == text.size();
  } catch (const std::exception&) {
    return false;
  }
}

int fail(const std::string& message) {
  std::cerr << "fogbot-sim: " << message << " (see --help)\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  fogbot::sim::SceneRunOptions options;
  std::string report_path, serve, key_path, serve_scene = "static";
  bool duration_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    const auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string text;
    double number = 0.0;
    if (flag == "--help" || flag == "-h") {
      std::cout << kHelp;
      return 0;
    } else if (flag == "--dodge") {
      options.dodge = true;
    } else if (flag == "--camera") {
      options.camera = true;
    } else if (flag == "--scene") {
      if (!value(text) || !fogbot::sim::parse_scene_kind(text, options.kind)) {
        return fail("--scene needs balance, push, pickup or carrier");
      }
    } else if (flag == "--serve") {
      if (!value(serve)) return fail("--serve needs HOST:PORT");
    } else if (flag == "--key") {
      if (!value(key_path)) return fail("--key needs a file");
    } else if (flag == "--serve-scene") {
      if (!value(serve_scene)) return fail("--serve-scene needs static, carrier or empty");
    } else if (flag == "--dump-frames") {
      if (!value(options.dump_frames_dir)) return fail("--dump-frames needs a directory");
    } else if (flag == "--report") {
      if (!value(report_path)) return fail("--report needs a file name");
    } else if (flag == "--seed") {
      if (!value(text) || !parse_number(text, number) || number < 0 || number > 1e15 ||
          number != static_cast<double>(static_cast<uint64_t>(number))) {
        return fail("--seed needs a non-negative integer");
      }
      options.seed = static_cast<uint64_t>(number);
    } else if (flag == "--duration-s" || flag == "--push-n" || flag == "--push-interval-s" ||
               flag == "--slope-rad" || flag == "--friction" || flag == "--box-extra-kg") {
      if (!value(text) || !parse_number(text, number)) return fail(flag + " needs a number");
      if (flag == "--duration-s") {
        options.duration_s = number;
        duration_given = true;
      }
      if (flag == "--push-n") options.push_ns = number;
      if (flag == "--push-interval-s") options.push_interval_s = number;
      if (flag == "--slope-rad") options.slope_rad = number;
      if (flag == "--friction") options.floor_friction = number;
      if (flag == "--box-extra-kg") options.box_extra_mass_kg = number;
    } else {
      return fail("unknown flag " + flag);
    }
  }
  if (!serve.empty()) {
    if (key_path.empty()) return fail("--serve needs --key");
    try {
      return fogbot::sim::run_serve(serve, key_path, serve_scene, options.seed, duration_given ? options.duration_s : 0.0,
                                    report_path);
    } catch (const std::invalid_argument& e) {
      return fail(e.what());
    } catch (const std::exception& e) {
      std::cerr << "fogbot-sim: " << e.what() << "\n";
      return 1;
    }
  }
  try {
    const fogbot::sim::SceneReport report = fogbot::sim::run_scene(options, std::cout);
    const std::string json = report.to_json();
    std::cout << json << "\n";
    if (!report_path.empty()) {
      std::ofstream out(report_path);
      out << json << "\n";
      if (!out) return fail("cannot write " + report_path);
    }
    return report.fallen ? 1 : 0;
  } catch (const std::invalid_argument& e) {
    return fail(e.what());
  }
}
