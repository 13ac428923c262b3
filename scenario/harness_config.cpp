#include "scenario/harness_config.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "sim/network/impairment.hpp"

namespace fogbot::scenario {
namespace {

const char* const kPrograms[] = {"fogbot-keygen", "fogbot-server", "fogbot-edge", "fogbot-console"};

}  // namespace

std::optional<std::pair<int, int>> ephemeral_port_range() {
  std::ifstream in("/proc/sys/net/ipv4/ip_local_port_range");
  int lo = 0, hi = 0;
  if (!(in >> lo >> hi) || lo <= 0 || hi < lo) return std::nullopt;
  return std::make_pair(lo, hi);
}

double trial_timeout_s(const HarnessConfig& config) {
  if (config.timeout_s > 0) return config.timeout_s;
  const double scale = config.kind == Kind::faults ? std::max(1.0, config.time_scale) : 1.0;
  return default_timeout_s(config.kind) * scale;
}

uint64_t trial_seed(uint64_t run_seed, int index) {
  uint64_t x = run_seed * 1'000'003ULL + static_cast<uint64_t>(index) + 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
  return (x ^ (x >> 31U)) % 1'000'000'000ULL;  // small enough for any --seed parser
}

TrialPorts trial_ports(const HarnessConfig& config, int slot) {
  const int base = config.base_port + slot * kPortsPerSlot;
  return {static_cast<uint16_t>(base), static_cast<uint16_t>(base + 1), static_cast<uint16_t>(base + 2),
          static_cast<uint16_t>(base + 3)};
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
          "--base-port + 10 * --jobs must stay below 65536");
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
  if (check_programs) {
    for (const char* p : kPrograms) {
      std::filesystem::path path = std::filesystem::path(config.bin_dir) / p;
      require(access(path.c_str(), X_OK) == 0, "no executable " + path.string() + " (see --bin-dir)");
    }
  }
}

}  // namespace fogbot::scenario
