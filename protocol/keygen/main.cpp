// fogbot-keygen: creates a pre-shared key file (mode 0600) for one robot, operator or relay node.
#include <iostream>

#include "common/cli.hpp"
#include "protocol/keys.hpp"

int main(int argc, char** argv) {
  using namespace fogbot::protocol;
  std::uint32_t id = 0;
  std::string role_text = "robot", out;
  bool force = false;
  fogbot::cli::Program program("fogbot-keygen",
                               "Creates a pre-shared key file for a robot or operator, readable only by its owner.\n"
                               "Give the same file to that peer and to the server's key directory. A relay node of a\n"
                               "fleet (fogbot-server --cluster) has a key of role server under its --server-id, and\n"
                               "every node's key directory holds every node's key (docs/fleet.md).");
  auto& app = program.app;
  app.add_option("--id", id, "peer id, 1..4294967295 (the server is 1, so use others)")
      ->required()
      ->check(CLI::Range(std::uint32_t{1}, std::numeric_limits<std::uint32_t>::max()));
  app.add_option("--role", role_text, "robot, operator, low-level or server (a relay node's own key)")
      ->check(CLI::IsMember({"robot", "operator", "low-level", "server"}));
  app.add_option("--out", out, "path of the key file to write")->required();
  app.add_flag("--force", force, "overwrite an existing file");
  if (const auto status = program.parse(argc, argv)) return *status;
  try {
    write_key_file(out, KeyFile{id, *parse_role(role_text), generate_key()}, force);
  } catch (const std::exception& e) {
    std::cerr << "fogbot-keygen: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "fogbot-keygen: wrote " << role_text << " key " << id << " to " << out << "\n";
  return 0;
}
