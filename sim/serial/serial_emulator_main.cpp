// fogbot-serial-emulator: the serial link's controller library and the simulated robot behind a
// pseudo-terminal. Parses its flags, builds its configuration, runs.
#include <iostream>
#include <stdexcept>
#include <string>

#include "common/cli.hpp"
#include "common/cli_checks.hpp"
#include "sim/lowlevel/scenes.hpp"
#include "sim/serial/serial_emulator.hpp"

int main(int argc, char** argv) {
  using namespace fogbot;
  cli::Program program(
      "fogbot-serial-emulator",
      "The robot's firmware on a host: the fogbot_link controller library, as a microcontroller runs it,\n"
      "on a pseudo-terminal, with the simulated robot (ODE, 200 Hz balance controller) as its balance\n"
      "loop. Prints 'PTY /dev/pts/N' on stdout; fogbot-edge --balancer serial --device opens that path\n"
      "(or --link's). SIGUSR1 pulls the cable out (the pty closes, the link is removed; the robot comes\n"
      "to rest by the command lifetime), a second SIGUSR1 puts it back (a new pty behind the same link).\n"
      "docs/balancer_link.md, \"The serial link\".");
  sim::SerialEmulatorConfig config;
  std::string scene = "static", report_path;
  std::uint64_t scene_seed = 0;
  double lifetime_ms = 200;
  auto& app = program.app;
  app.add_option("--link", config.link_path, "keep a symlink to the pty's slave at PATH (replaced at a replug)")
      ->check(cli::writable_file());
  app.add_option("--scene", scene, "static, turned, carrier or empty, varied by --seed")
      ->check(CLI::IsMember({"static", "turned", "anywhere", "two_boxes", "carrier", "empty"}));
  app.add_option("--seed", scene_seed, "seed of the scene's variation and of the faults")->check(cli::not_negative());
  app.add_option("--duration-s", config.duration_s, "exit after this long (0: until SIGINT or SIGTERM)")
      ->check(CLI::Range(0.0, 1e9));
  app.add_option("--lifetime-ms", lifetime_ms, "the command lifetime: no fresh command this long, come to rest")
      ->check(CLI::Range(10.0, 10000.0));
  app.add_option("--faults", config.fault_rate,
                 "the fraction of writes each way hit by a fault (dropped byte, flipped bit, truncation, "
                 "concatenation, noise burst)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--report", report_path, "write a JSON summary here at exit")->check(cli::writable_file());
  if (const auto status = program.parse(argc, argv)) return *status;
  try {
    config.scene = sim::make_scene(scene, scene_seed);
    config.seed = scene_seed;
    config.command_lifetime_us = static_cast<std::uint32_t>(lifetime_ms * 1000.0);
    config.validate();
  } catch (const std::invalid_argument& e) {
    return program.refuse(e);
  }
  try {
    return sim::run_serial_emulator(config, report_path);
  } catch (const std::exception& e) {
    std::cerr << "fogbot-serial-emulator: " << e.what() << "\n";
    return 1;
  }
}
