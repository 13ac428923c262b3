// fogbot-netem: a standalone UDP impairment proxy (see sim/network/netem_cli.hpp and docs/netsim.md).
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "sim/network/netem_cli.hpp"

int main(int argc, char** argv) {
  try {
    return fogbot::netsim::run_netem(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::exception& error) {
    std::cerr << "fogbot-netem: " << error.what() << "\n";
    return 1;
  }
}
