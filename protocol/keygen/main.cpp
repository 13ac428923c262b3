// fogbot-keygen: creates a pre-shared key file (mode 0600) for one robot or operator.
#include <iostream>

#include "protocol/flags.hpp"
#include "protocol/keys.hpp"

int main(int argc, char** argv) {
  using namespace fogbot::protocol;
  std::uint32_t id = 0;
  std::string role_text = "robot", out;
  bool force = false;
  Flags flags("fogbot-keygen", "Creates a pre-shared key file for a robot or operator, readable only by its owner.\n"
                               "Give the same file to that peer and to the server's key directory.");
  flags.add("id", &id, "peer id, 1..4294967295 (the server is 1, so use others)");
  flags.add("role", &role_text, "robot, operator or low-level");
  flags.add("out", &out, "path of the key file to write");
  flags.add("force", &force, "overwrite an existing file");
  const auto outcome = flags.parse(argc, argv, std::cout, std::cerr);
  if (outcome != Flags::Outcome::run) return Flags::exit_status(outcome);
  const auto role = parse_role(role_text);
  if (id == 0 || !role || out.empty()) {
    std::cerr << "fogbot-keygen: --id (> 0), --role (robot, operator, low-level) and --out are required\n";
    return 2;
  }
  try {
    write_key_file(out, KeyFile{id, *role, generate_key()}, force);
  } catch (const std::exception& e) {
    std::cerr << "fogbot-keygen: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "fogbot-keygen: wrote " << to_string(*role) << " key " << id << " to " << out << "\n";
  return 0;
}
