// fogbot-scenario: the soak and scenario harness (see scenario/cli.hpp and docs/scenario.md).
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "scenario/cli.hpp"

int main(int argc, char** argv) {
  try {
    return fogbot::scenario::run_cli(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::exception& error) {
    std::cerr << "fogbot-scenario: " << error.what() << "\n";
    return 1;
  }
}
