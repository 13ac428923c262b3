#include "scenario/local_fleet.hpp"

#include <signal.h>

#include <boost/asio.hpp>

#include <fstream>
#include <thread>

#include "scenario/fleet_commands.hpp"

namespace fogbot::scenario {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::uint16_t free_tcp_port() {
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor acceptor(io, {boost::asio::ip::address_v4::loopback(), 0});
  return acceptor.local_endpoint().port();
}

std::uint16_t free_udp_port() {
  boost::asio::io_context io;
  boost::asio::ip::udp::socket socket(io, {boost::asio::ip::address_v4::loopback(), 0});
  return socket.local_endpoint().port();
}

bool help_mentions(const std::string& program, const std::string& flag, const fs::path& scratch) {
  ChildProcess help(SpawnSpec{"help", program, {"--help"}, scratch.string()});
  help.wait_for(5000ms);
  std::ifstream in(scratch);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  fs::remove(scratch);
  return text.find(flag) != std::string::npos;
}

LocalNatsCluster::LocalNatsCluster(fs::path dir, std::string program, std::size_t servers)
    : dir_(std::move(dir)), program_(std::move(program)), servers_(servers) {
  for (std::size_t i = 0; i < servers; ++i) {
    client_ports_.push_back(free_tcp_port());
    route_ports_.push_back(free_tcp_port());
  }
}

LocalNatsCluster::~LocalNatsCluster() {
  for (auto& server : servers_) {
    if (server) server->terminate(3000ms);
  }
}

void LocalNatsCluster::start(std::size_t index) {
  const std::string n = std::to_string(index + 1);
  const fs::path conf = dir_ / ("nats-" + n + ".conf");
  std::ofstream(conf) << nats_server_config(index, client_ports_, route_ports_, dir_ / ("nats-" + n + ".store"));
  servers_.at(index) = std::make_unique<ChildProcess>(
      SpawnSpec{"nats-" + n, program_, nats_server_args(conf), (dir_ / ("nats-" + n + ".log")).string()});
}

void LocalNatsCluster::start_all() {
  for (std::size_t i = 0; i < servers_.size(); ++i) start(i);
}

void LocalNatsCluster::kill(std::size_t index) {
  if (!servers_.at(index)) return;
  servers_[index]->send_signal(SIGKILL);
  servers_[index]->wait_for(2000ms);
}

bool LocalNatsCluster::wait_ready(std::chrono::milliseconds limit) const {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    for (std::size_t i = 0; i < servers_.size(); ++i) {
      std::ifstream log(dir_ / ("nats-" + std::to_string(i + 1) + ".log"));
      for (std::string line; std::getline(log, line);) {
        if (nats_cluster_ready_line(line)) return true;
      }
    }
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

std::string LocalNatsCluster::urls() const { return nats_urls(client_ports_); }

}  // namespace fogbot::scenario
