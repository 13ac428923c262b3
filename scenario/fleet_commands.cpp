#include "scenario/fleet_commands.hpp"

namespace fogbot::scenario {

std::string nats_server_config(std::size_t index, std::span<const std::uint16_t> client_ports,
                               std::span<const std::uint16_t> route_ports, const std::filesystem::path& store) {
  std::string routes;
  for (const std::uint16_t route : route_ports) routes += "    nats-route://127.0.0.1:" + std::to_string(route) + "\n";
  return "# NATS server " + std::to_string(index + 1) + " of a fogbot fleet on one machine\n"
         "server_name: n" + std::to_string(index + 1) + "\n"
         "listen: 127.0.0.1:" + std::to_string(client_ports[index]) + "\n"
         "jetstream {\n"
         "  store_dir: \"" + store.string() + "\"\n"
         "  max_memory_store: 64MB\n"
         "  max_file_store: 256MB\n"
         "}\n"
         "cluster {\n"
         "  name: fogbot\n"
         "  listen: 127.0.0.1:" + std::to_string(route_ports[index]) + "\n"
         "  routes: [\n" + routes + "  ]\n"
         "}\n";
}

std::vector<std::string> nats_server_args(const std::filesystem::path& config_file) {
  return {"-c", config_file.string()};
}

bool nats_cluster_ready_line(const std::string& line) {
  return line.find("JetStream cluster new metadata leader") != std::string::npos ||
         line.find("Self is new JetStream cluster metadata leader") != std::string::npos;
}

std::string nats_urls(std::span<const std::uint16_t> client_ports) {
  std::string urls;
  for (const std::uint16_t port : client_ports) {
    if (!urls.empty()) urls += ",";
    urls += "nats://127.0.0.1:" + std::to_string(port);
  }
  return urls;
}

std::vector<std::string> relay_node_args(std::uint32_t node_id, std::uint16_t udp_port, const std::string& keys_dir,
                                         const std::string& urls, int replicas) {
  return {"--listen", "127.0.0.1:" + std::to_string(udp_port), "--server-id", std::to_string(node_id),
          "--keys", keys_dir, "--cluster", urls, "--cluster-replicas", std::to_string(replicas)};
}

}  // namespace fogbot::scenario
