#pragma once
// A NATS cluster of a fleet on one machine (docs/fleet.md), for the system tests and the fleet
// benchmarks: nats-server processes on free loopback ports with the configurations of
// scenario/fleet_commands.hpp, their files in one folder. The scenario harness starts its own
// through TrialProcesses (which also watches them as trial processes).
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "scenario/process.hpp"

namespace fogbot::scenario {

/// A TCP (NATS) or UDP (relay node) port on 127.0.0.1 that was free a moment ago.
std::uint16_t free_tcp_port();
std::uint16_t free_udp_port();

/// Whether `program --help` mentions `flag` (a fogbot-server with the fleet's server side has
/// --cluster); `scratch` is a file it may write the help text to.
bool help_mentions(const std::string& program, const std::string& flag, const std::filesystem::path& scratch);

class LocalNatsCluster {
 public:
  /// `servers` servers of `program` (a path), files in `dir` (which must exist). Starts nothing.
  LocalNatsCluster(std::filesystem::path dir, std::string program, std::size_t servers = 3);
  LocalNatsCluster(const LocalNatsCluster&) = delete;
  LocalNatsCluster& operator=(const LocalNatsCluster&) = delete;
  /// SIGTERM to those still running.
  ~LocalNatsCluster();

  /// Starts server `index` (again, after a kill): nats-<index+1>.conf, .store and .log in the folder.
  void start(std::size_t index);
  void start_all();
  /// kill -9 of server `index`.
  void kill(std::size_t index);
  /// Waits until one server logs its JetStream leader; false after `limit`.
  bool wait_ready(std::chrono::milliseconds limit) const;

  /// fogbot-server --cluster's value.
  [[nodiscard]] std::string urls() const;
  [[nodiscard]] std::size_t size() const { return client_ports_.size(); }

 private:
  std::filesystem::path dir_;
  std::string program_;
  std::vector<std::uint16_t> client_ports_, route_ports_;
  std::vector<std::unique_ptr<ChildProcess>> servers_;
};

}  // namespace fogbot::scenario
