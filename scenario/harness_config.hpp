#pragma once
// The configuration of a fogbot-scenario run, validated once (validate), and what follows from it
// for each trial: its seed, its time-out and its ports.

#include <cstdint>
#include <array>
#include <optional>
#include <string>
#include <utility>

#include "scenario/report.hpp"
#include "scenario/scenario_kind.hpp"

namespace fogbot::scenario {

/// Ports one trial slot takes: base_port + kPortsPerSlot * slot and the next ones (the failover
/// scenario's fleet takes 14 of them).
inline constexpr int kPortsPerSlot = 20;
/// Relay nodes (and NATS servers) of the failover scenario's fleet.
inline constexpr int kFleetNodes = 3;

struct HarnessConfig {
  Kind kind = Kind::static_pickup;
  std::string profile_spec = "lan";  ///< netsim::parse_profile spec, both directions of both hops
  int trials = 1;
  int first_trial = 0;                ///< trial indices first_trial .. first_trial + trials - 1 (a rerun)
  int jobs = 1;
  uint64_t seed = 1;
  std::string bin_dir = "build/bin";  ///< fogbot-keygen, -server, -edge, -console
  std::string work_dir;               ///< holds the trial folders, trial-<index> (scenario/trial_folder.hpp)
  uint16_t base_port = 24200;         ///< slot k uses base_port + 10 k .. + 10 k + 3 (below the
                                      ///< ephemeral range: see validate)
  double timeout_s = 0;               ///< per trial; 0: the scenario's default (see trial_timeout_s)
  double time_scale = 1.0;            ///< multiplies the fault plan and settle times (tests: < 1)
  double sample_period_s = 0.5;       ///< memory sampling
  double grace_s = 5.0;               ///< SIGTERM to SIGKILL
  int pickup_timeout_s = 60;          ///< the console's expectation for pickups
  Criteria criteria;                  ///< require_pickup is set from kind
  MemoryTrendConfig memory;
  bool verbose = true;                ///< one line per trial event on stderr
  bool trace = false;                 ///< server and edge write --trace files into the trial folder
  /// fogbot-server --worker-priority. The trials share the machine's cores with each other's
  /// simulators: idle-priority detection (the server's default, right for a machine of its own)
  /// would get almost no CPU here.
  std::string server_worker_priority = "normal";
  /// fogbot-edge --camera-realism: clean (the renderer's defaults) or real (docs/camera.md).
  std::string camera_realism = "clean";
  /// failover: the variant of every trial; nullopt: trial i runs failover_variant_of_trial(i).
  std::optional<FailoverVariant> failover_variant;
  /// failover: the NATS server program (a name is looked up on PATH).
  std::string nats_server = "nats-server";
};

/// The variant trial `index` of the run runs (failover scenario).
FailoverVariant failover_variant(const HarnessConfig& config, int index);

/// Throws std::invalid_argument for bad values (trials/jobs < 1, a bad profile, ports that would
/// pass 65535 or overlap the ephemeral port range, non-positive scale or periods, a bin dir without
/// the programs). The trials' processes send from ephemeral ports (the kernel picks them from
/// net.ipv4.ip_local_port_range, 32768..60999 by default); a fixed trial port inside that range can
/// be taken by another trial's process, and the server then fails with "address already in use".
void validate(const HarnessConfig& config, bool check_programs = true);

/// The path of an executable `name` (a path, or a name looked up on PATH, then /usr/sbin and
/// /usr/local/sbin), or "" when there is none.
std::string find_program(const std::string& name);

/// A UDP port on 127.0.0.1 that was free a moment ago (the kernel's choice).
std::uint16_t free_udp_port();

/// The kernel's ephemeral port range (/proc/sys/net/ipv4/ip_local_port_range); nullopt if unreadable.
std::optional<std::pair<int, int>> ephemeral_port_range();

/// The trial time-out: --timeout-s, else the scenario's default, which for the fault scenario
/// stretches with a --time-scale over 1 (its timeline and drive loop stretch too).
double trial_timeout_s(const HarnessConfig& config);

/// Seed of trial i: a mix of the run seed and the index, so trials differ and runs repeat.
uint64_t trial_seed(uint64_t run_seed, int index);

/// The ports of one trial slot.
struct TrialPorts {
  uint16_t server = 0;          ///< fogbot-server listens here (failover: relay node 1, the robot's)
  uint16_t console_proxy = 0;   ///< the console's proxy to the server (failover: to the operator's node)
  uint16_t edge_proxy = 0;      ///< the edge's proxy to the server (failover: to node 1)
  uint16_t intruder_proxy = 0;  ///< the wrong-key console's proxy (no impairment)
  /// failover: the relay nodes' UDP ports (node i + 1 at index i; [0] is `server`), the edge's
  /// proxies to them ([0] is `edge_proxy`), and the NATS servers' client and route ports.
  std::array<uint16_t, kFleetNodes> nodes{}, edge_node_proxies{}, nats_client{}, nats_route{};
};

/// Slot k: base_port + 20 k .. + 13 (validate keeps them below 65536).
TrialPorts trial_ports(const HarnessConfig& config, int slot);

}  // namespace fogbot::scenario
