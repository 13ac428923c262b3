#include "scenario/harness_config.hpp"

#include <unistd.h>

#include <boost/asio.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "sim/network/impairment.hpp"

namespace fogbot::scenario {
namespace {

const char* const kPrograms[] = {"fogbot-keygen", "fogbot-server", "fogbot-edge", "fogbot-console"};

}  // namespace

std::string find_program(const std::string& name) {
  if (name.find('/') != std::string::npos) return access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t colon = dirs.find(':', start);
    const std::string dir = dirs.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  // Debian installs nats-server in /usr/sbin, which a user's PATH may lack.
  for (const char* dir : {"/usr/sbin", "/usr/local/sbin"}) {
    const std::string candidate = std::string(dir) + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

std::uint16_t free_udp_port() {
  boost::asio::io_context io;
  boost::asio::ip::udp::socket socket(io, {boost::asio::ip::address_v4::loopback(), 0});
  return socket.local_endpoint().port();
}

std::optional<std::pair<int, int>> ephemeral_port_range() {
  std::ifstream in("/proc/sys/net/ipv4/ip_local_port_range");
  int lo = 0, hi = 0;
  if (!(in >> lo >> hi) || lo <= 0 || hi < lo) return std::nullopt;
  return std::make_pair(lo, hi);
}

double trial_timeout_s(const HarnessConfig& config) {
  if (config.timeout_s > 0) return config.timeout_s;
  const double scale =
      config.kind == Kind::faults || config.kind == Kind::failover ? std::max(1.0, config.time_scale) : 1.0;
  return default_timeout_s(config.kind) * scale;
}

uint64_t trial_seed(uint64_t run_seed, int index) {
  uint64_t x = run_seed * 1'000'003ULL + static_cast<uint64_t>(index) + 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
  return (x ^ (x >> 31U)) % 1'000'000'000ULL;  // small enough for any --seed parser
}

FailoverVariant failover_variant(const HarnessConfig& config, int index) {
  return config.failover_variant ? *config.failover_variant : failover_variant_of_trial(index);
}

TrialPorts trial_ports(const HarnessConfig& config, int slot) {
  const int base = config.base_port + slot * kPortsPerSlot;
  const auto port = [base](int offset) { return static_cast<uint16_t>(base + offset); };
  TrialPorts ports{port(0), port(1), port(2), port(3), {}, {}, {}, {}};
  // Base + 4 .. 13: nodes 2 and 3, the edge's proxies to them, the NATS client and route ports.
  ports.nodes = {port(0), port(4), port(5)};
  ports.edge_node_proxies = {port(2), port(6), port(7)};
  ports.nats_client = {port(8), port(9), port(10)};
  ports.nats_route = {port(11), port(12), port(13)};
  return ports;
}

void validate(const HarnessConfig& config, bool check_programs) {
  auto require = [](bool ok, const std::string& message) {
    if (!ok) throw std::invalid_argument(message);
  };
  require(config.trials >= 1 && config.trials <= 100'000, "--trials must be in 1..100000");
  require(config.first_trial >= 0 && config.first_trial <= 1'000'000, "--first-trial must be in 0..1000000");
  require(config.jobs >= 1 && config.jobs <= 64, "--jobs must be in 1..64");
  require(config.base_port >= 1024, "--base-port must be >= 1024");
  require(static_cast<int>(config.base_port) + config.jobs * kPortsPerSlot <= 65535,
          "--base-port + 20 * --jobs must stay below 65536");
  if (const auto range = ephemeral_port_range()) {
    const int first = config.base_port, last = config.base_port + config.jobs * kPortsPerSlot - 1;
    require(last < range->first || first > range->second,
            "ports " + std::to_string(first) + ".." + std::to_string(last) + " overlap the ephemeral range " +
                std::to_string(range->first) + ".." + std::to_string(range->second) +
                " (net.ipv4.ip_local_port_range), where other processes' sockets can take them: choose a "
                "--base-port below " + std::to_string(range->first - config.jobs * kPortsPerSlot + 1));
  }
  require(config.camera_realism == "clean" || config.camera_realism == "real", "--camera-realism must be clean or real");
  require(config.server_worker_priority == "idle" || config.server_worker_priority == "low" ||
              config.server_worker_priority == "normal",
          "--server-worker-priority must be idle, low or normal");
  require(config.time_scale > 0 && config.time_scale <= 100, "--time-scale must be in (0, 100]");
  require(config.sample_period_s >= 0.01, "sample period must be >= 0.01 s");
  require(config.grace_s >= 0.1 && config.grace_s <= 60, "--grace-s must be in 0.1..60");
  require(config.timeout_s >= 0 && config.timeout_s <= 24 * 3600, "--timeout-s must be in 0..86400");
  require(config.pickup_timeout_s >= 1, "pickup timeout must be >= 1 s");
  require(!config.work_dir.empty(), "a work dir is needed");
  netsim::parse_profile(config.profile_spec);  // throws with the profile's own message
  require(!config.nats_server.empty(), "--nats-server must name a program");
  if (check_programs) {
    for (const char* p : kPrograms) {
      std::filesystem::path path = std::filesystem::path(config.bin_dir) / p;
      require(access(path.c_str(), X_OK) == 0, "no executable " + path.string() + " (see --bin-dir)");
    }
    if (config.kind == Kind::failover) {
      require(!find_program(config.nats_server).empty(),
              "no executable " + config.nats_server + " (see --nats-server; Debian's package nats-server)");
    }
  }
}

}  // namespace fogbot::scenario
