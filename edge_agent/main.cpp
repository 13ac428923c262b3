// fogbot-edge: the robot's command unit. Parses its flags, builds its configuration, runs.
#include <iostream>
#include <memory>

#include "edge_agent/edge_program.hpp"

int main(int argc, char** argv) {
  using namespace fogbot;
  cli::Program program(
      "fogbot-edge",
      "The robot's command unit: receives commands from fogbot-server, applies liveness (heartbeat),\n"
      "explicit stops, e-stop, ramps and the command mux, and drives the balancer at 200 Hz: the\n"
      "simulated robot in-process (--balancer sim), a low-level controller over UDP (--balancer udp) or\n"
      "a microcontroller on a serial line (--balancer serial --device PATH).\n"
      "Streams camera frames and telemetry to the server.");
  edge::EdgeOptions options;
  edge::add_edge_options(program.app, options);
  if (const auto status = program.parse(argc, argv)) return *status;
  std::unique_ptr<edge::EdgeProgram> edge;
  try {
    edge = std::make_unique<edge::EdgeProgram>(edge::build_edge_config(options));
  } catch (const std::exception& e) {
    return program.refuse(e);
  }
  try {
    return edge->run();
  } catch (const std::exception& e) {
    std::cerr << "fogbot-edge: " << e.what() << "\n";
    return 1;
  }
}
