#include "scenario/nats_cluster.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "scenario/harness_config.hpp"

namespace fogbot::scenario {
namespace {

using namespace std::chrono_literals;

constexpr int kPortsPerServer = 3;
constexpr int kLowestPort = 10'000;

/// Closes a file descriptor at the end of its scope.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

bool tcp_port_free(std::uint16_t port) {
  Fd s{::socket(AF_INET, SOCK_STREAM, 0)};
  if (s.fd < 0) return false;
  const sockaddr_in a = loopback(port);
  return ::bind(s.fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
}

/// The highest port a block may use: below the ephemeral range, else 65535.
int highest_port() {
  const auto range = ephemeral_port_range();
  return range ? range->first - 1 : 65535;
}

}  // namespace

void NatsClusterConfig::validate() const {
  if (servers < 1 || servers > 9) throw std::invalid_argument("nats cluster: servers must be 1..9");
  if (::access(program.c_str(), X_OK) != 0) throw std::invalid_argument("nats cluster: no executable " + program);
  if (base_port != 0) {
    const int last = base_port + kPortsPerServer * servers - 1;
    if (base_port < 1024 || last > 65535) throw std::invalid_argument("nats cluster: base_port block must lie in 1024..65535");
    if (const auto range = ephemeral_port_range(); range && last >= range->first && base_port <= range->second) {
      throw std::invalid_argument("nats cluster: ports " + std::to_string(base_port) + ".." + std::to_string(last) +
                                  " overlap the ephemeral range " + std::to_string(range->first) + ".." +
                                  std::to_string(range->second) + " (net.ipv4.ip_local_port_range)");
    }
  }
  if (name.empty()) throw std::invalid_argument("nats cluster: name must not be empty");
  if (ready_timeout <= 0ms) throw std::invalid_argument("nats cluster: ready_timeout must be > 0");
}

std::uint16_t pick_nats_base_port(int servers, std::uint32_t seed) {
  const int block = kPortsPerServer * servers;
  const int blocks = (highest_port() - kLowestPort + 1) / block;
  if (blocks <= 0) throw std::runtime_error("nats cluster: no room for ports below the ephemeral range");
  for (int attempt = 0; attempt < 64; ++attempt) {
    // A multiplicative step spreads successive seeds and attempts over the whole range.
    const auto index = static_cast<int>((static_cast<std::uint64_t>(seed) * 2654435761u + static_cast<std::uint64_t>(attempt) * 40503u) %
                                        static_cast<std::uint64_t>(blocks));
    const int base = kLowestPort + index * block;
    bool free = true;
    for (int p = base; free && p < base + block; ++p) free = tcp_port_free(static_cast<std::uint16_t>(p));
    if (free) return static_cast<std::uint16_t>(base);
  }
  throw std::runtime_error("nats cluster: no free block of " + std::to_string(block) + " ports found");
}

std::optional<HttpReply> http_get(std::uint16_t port, const std::string& path, std::chrono::milliseconds timeout) {
  Fd s{::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK, 0)};
  if (s.fd < 0) return std::nullopt;
  const sockaddr_in a = loopback(port);
  if (::connect(s.fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 && errno != EINPROGRESS) return std::nullopt;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto wait_for = [&](short events) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left <= 0ms) return false;
    pollfd p{s.fd, events, 0};
    return ::poll(&p, 1, static_cast<int>(left.count())) == 1 && (p.revents & events) != 0;
  };
  if (!wait_for(POLLOUT)) return std::nullopt;
  int error = 0;
  socklen_t length = sizeof error;
  if (::getsockopt(s.fd, SOL_SOCKET, SO_ERROR, &error, &length) != 0 || error != 0) return std::nullopt;
  const std::string request = "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
  if (::send(s.fd, request.data(), request.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(request.size())) return std::nullopt;
  std::string reply;
  char buffer[4096];
  // HTTP/1.0: the server closes the connection after the body. Bounded: monitoring pages are small.
  while (reply.size() < (1u << 20) && wait_for(POLLIN)) {
    const ssize_t n = ::recv(s.fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    reply.append(buffer, static_cast<std::size_t>(n));
  }
  if (!reply.starts_with("HTTP/1.")) return std::nullopt;
  const std::size_t space = reply.find(' ');
  const std::size_t body = reply.find("\r\n\r\n");
  HttpReply out;
  out.status = std::atoi(reply.c_str() + space + 1);
  if (body != std::string::npos) out.body = reply.substr(body + 4);
  return out;
}

bool nats_healthy(std::uint16_t monitor_port, std::chrono::milliseconds timeout) {
  const auto reply = http_get(monitor_port, "/healthz", timeout);
  return reply && reply->status == 200;
}

NatsCluster::NatsCluster(NatsClusterConfig config) : config_(std::move(config)) {
  config_.validate();
  if (config_.base_port == 0) config_.base_port = pick_nats_base_port(config_.servers, config_.seed);
  if (config_.work_dir.empty()) {
    config_.work_dir = std::filesystem::temp_directory_path() /
                       ("fogbot-nats-" + std::to_string(::getpid()) + "-" + std::to_string(config_.base_port));
  }
  std::filesystem::remove_all(config_.work_dir);
  std::filesystem::create_directories(config_.work_dir);
  servers_.resize(static_cast<std::size_t>(config_.servers));
  killed_.assign(static_cast<std::size_t>(config_.servers), false);
  try {
    for (int i = 0; i < size(); ++i) start(i);
    if (!wait_ready(config_.ready_timeout)) {
      std::string tails;
      for (int i = 0; i < size(); ++i) tails += "\n--- server " + std::to_string(i) + ":\n" + log_tail(i);
      throw std::runtime_error("nats cluster: JetStream not ready after " + std::to_string(config_.ready_timeout.count()) +
                               " ms" + tails);
    }
  } catch (...) {
    servers_.clear();  // kills and reaps what started
    if (!config_.keep_files) std::filesystem::remove_all(config_.work_dir);
    throw;
  }
}

NatsCluster::~NatsCluster() {
  servers_.clear();
  std::error_code ignored;
  if (!config_.keep_files) std::filesystem::remove_all(config_.work_dir, ignored);
}

std::uint16_t NatsCluster::client_port(int server) const { return static_cast<std::uint16_t>(config_.base_port + server); }
std::uint16_t NatsCluster::route_port(int server) const {
  return static_cast<std::uint16_t>(config_.base_port + config_.servers + server);
}
std::uint16_t NatsCluster::monitor_port(int server) const {
  return static_cast<std::uint16_t>(config_.base_port + 2 * config_.servers + server);
}

std::string NatsCluster::url(int server) const { return "nats://127.0.0.1:" + std::to_string(client_port(server)); }

std::vector<std::string> NatsCluster::url_list(int first) const {
  std::vector<std::string> list;
  for (int k = 0; k < size(); ++k) list.push_back(url((first + k) % size()));
  return list;
}

std::string NatsCluster::urls(int first) const {
  std::string joined;
  for (const std::string& u : url_list(first)) joined += (joined.empty() ? "" : ",") + u;
  return joined;
}

SpawnSpec NatsCluster::spec(int server) const {
  const std::string id = config_.name + "-" + std::to_string(server);
  const std::filesystem::path store = config_.work_dir / id;
  std::filesystem::create_directories(store);
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string here.
  auto route_url = [&](int j) {
    std::string url = "nats://127.0.0.1:";
    url += std::to_string(route_port(j));
    return url;
  };
  std::string routes;
  for (int j = 0; j < size(); ++j) {
    if (j == server) continue;
    if (!routes.empty()) routes += ',';
    routes += route_url(j);
  }
  std::vector<std::string> args{"-js", "-sd", store.string(), "-a", "127.0.0.1", "-p", std::to_string(client_port(server)),
                                "-m", std::to_string(monitor_port(server)), "-n", id};
  if (size() > 1) {
    for (const std::string& a : {std::string("-cluster"), route_url(server), std::string("-routes"), routes,
                                 std::string("--cluster_name"), config_.name}) {
      args.push_back(a);
    }
  }
  return SpawnSpec{id, config_.program, args, (config_.work_dir / (id + ".log")).string()};
}

void NatsCluster::start(int server) {
  auto& slot = servers_.at(static_cast<std::size_t>(server));
  killed_.at(static_cast<std::size_t>(server)) = false;
  if (slot && slot->running()) return;
  slot = std::make_unique<ChildProcess>(spec(server));
}

void NatsCluster::kill(int server) {
  auto& slot = servers_.at(static_cast<std::size_t>(server));
  killed_.at(static_cast<std::size_t>(server)) = true;
  if (!slot || !slot->running()) return;
  slot->send_signal(SIGKILL);
  slot->wait_for(5s);
}

bool NatsCluster::running(int server) {
  auto& slot = servers_.at(static_cast<std::size_t>(server));
  return slot && slot->running();
}

bool NatsCluster::wait_ready(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    bool all = true;
    for (int i = 0; i < size() && all; ++i) {
      if (killed_[static_cast<std::size_t>(i)]) continue;
      // A server that ended by itself (a port taken meanwhile, a bad store) will never be ready.
      if (!running(i)) return false;
      // Each probe is bounded by what is left of the wait, so a short wait stays short.
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      all = nats_healthy(monitor_port(i), std::clamp(left, 20ms, 500ms));
    }
    if (all) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(100ms);
  }
}

std::optional<int> NatsCluster::server_named(const std::string& name) const {
  for (int i = 0; i < size(); ++i) {
    if (name == config_.name + "-" + std::to_string(i)) return i;
  }
  return std::nullopt;
}

std::optional<int> NatsCluster::meta_leader() {
  for (int i = 0; i < size(); ++i) {
    if (!running(i)) continue;
    const auto reply = http_get(monitor_port(i), "/jsz", 500ms);
    if (!reply || reply->status != 200) continue;
    const auto j = nlohmann::json::parse(reply->body, nullptr, false);
    if (j.is_object() && j.contains("meta_cluster") && j["meta_cluster"].contains("leader")) {
      return server_named(j["meta_cluster"]["leader"].get<std::string>());
    }
  }
  return std::nullopt;
}

std::optional<int> NatsCluster::stream_leader(const std::string& stream) {
  for (int i = 0; i < size(); ++i) {
    if (!running(i)) continue;
    const auto reply = http_get(monitor_port(i), "/jsz?accounts=true&streams=true", 500ms);
    if (!reply || reply->status != 200) continue;
    const auto j = nlohmann::json::parse(reply->body, nullptr, false);
    if (!j.is_object() || !j.contains("account_details")) continue;
    for (const auto& account : j["account_details"]) {
      for (const auto& detail : account.value("stream_detail", nlohmann::json::array())) {
        if (detail.value("name", "") == stream && detail.contains("cluster") && detail["cluster"].contains("leader")) {
          return server_named(detail["cluster"]["leader"].get<std::string>());
        }
      }
    }
  }
  return std::nullopt;
}

std::string NatsCluster::log_tail(int server, std::size_t max_bytes) const {
  std::ifstream in(config_.work_dir / (config_.name + "-" + std::to_string(server) + ".log"));
  std::stringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  return all.size() > max_bytes ? all.substr(all.size() - max_bytes) : all;
}

}  // namespace fogbot::scenario
