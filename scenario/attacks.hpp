#pragma once
// What the fault scenario aims at the programs, which must reject every bit of it: garbage bursts,
// a console with a wrong key, and replayed captures. Each returns what it sent to whom, the budget
// that explains the receivers' rejections (scenario/trial_accounting.hpp).

#include <cstdint>
#include <filesystem>
#include <random>
#include <vector>

#include "scenario/trial_network.hpp"
#include "scenario/trial_processes.hpp"
#include "sim/network/udp_proxy.hpp"

namespace fogbot::scenario {

/// Garbage datagrams per target of a burst.
inline constexpr int kGarbagePerTarget = 100;
/// Captured datagrams replayed per hop and direction at most.
inline constexpr std::size_t kReplayPerHop = 200;

/// One garbage datagram: 0 to 1400 random bytes; a quarter of them (when `real` is not empty) start
/// with the first 24 bytes of a real datagram, so that they get past the first checks.
std::vector<uint8_t> garbage_datagram(std::mt19937_64& rng, const std::vector<netsim::Captured>& real);

/// Datagrams an attack aimed at each program.
struct AttackCounts {
  uint64_t at_server = 0;
  uint64_t at_edge = 0;
  uint64_t at_console = 0;
};

/// kGarbagePerTarget garbage datagrams (bytes from `seed`, shaped on the console hop's captures) at
/// the server's port, through each proxy's upstream side (as if from its client), and at the edge's
/// and the console's own addresses once they have spoken.
AttackCounts send_garbage_burst(TrialNetwork& network, uint64_t seed);

/// Sends the proxies' captures again, up to kReplayPerHop per hop and direction: forward ones to
/// the server from the proxy's upstream side (they look like the real client), back ones to the
/// clients.
AttackCounts replay_captures(TrialNetwork& network);

/// Makes the wrong key, wrong/operator-20.key: the real operator's id with another secret.
std::filesystem::path make_wrong_key(TrialProcesses& processes);

/// Starts the "intruder", a console with that key, through the unimpaired proxy on `port`: all it
/// sends must be rejected (bad_tag); the proxy's count is the server's wrong_key budget.
void start_wrong_key_console(TrialProcesses& processes, const std::filesystem::path& key, uint16_t port);

}  // namespace fogbot::scenario
