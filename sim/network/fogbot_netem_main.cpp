// fogbot-netem: a standalone UDP impairment proxy (see sim/network/netem_cli.hpp and docs/netsim.md).
#include <exception>
#include <iostream>

#include "sim/network/netem_cli.hpp"

int main(int argc, char** argv) {
  fogbot::netsim::NetemCommandLine command_line;
  if (const auto status = command_line.parse(argc, argv)) return *status;
  try {
    return fogbot::netsim::run_netem(command_line.options());
  } catch (const std::exception& error) {
    std::cerr << "fogbot-netem: " << error.what() << "\n";
    return 1;
  }
}
