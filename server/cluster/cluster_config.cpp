#include "server/cluster/cluster_config.hpp"

#include <cctype>
#include <charconv>
#include <stdexcept>

namespace fogbot::server::cluster {
namespace {

bool name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-'; }

bool host_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '.' || c == '-'; }

void require(bool ok, const std::string& why) {
  if (!ok) throw std::invalid_argument(why);
}

}  // namespace

const char* to_string(SubjectKind kind) {
  switch (kind) {
    case SubjectKind::robot_down: return "robot_down";
    case SubjectKind::robot_up: return "robot_up";
    case SubjectKind::node: return "node";
    case SubjectKind::health: return "health";
    case SubjectKind::detect: return "detect";
  }
  return "?";
}

void check_server_url(const std::string& url) {
  const std::string scheme = "nats://";
  const std::string bad = "cluster server '" + url + "' ";
  require(url.starts_with(scheme), bad + "must be nats://HOST:PORT");
  const std::string rest = url.substr(scheme.size());
  const std::size_t colon = rest.rfind(':');
  require(colon != std::string::npos && colon > 0, bad + "must be nats://HOST:PORT");
  const std::string host = rest.substr(0, colon), port = rest.substr(colon + 1);
  if (host.front() == '[') {
    require(host.size() > 2 && host.back() == ']', bad + "has a bad IPv6 host");
    for (std::size_t i = 1; i + 1 < host.size(); ++i) {
      require(std::isxdigit(static_cast<unsigned char>(host[i])) != 0 || host[i] == ':', bad + "has a bad IPv6 host");
    }
  } else {
    for (const char c : host) require(host_char(c), bad + "has a bad host");
  }
  int value = 0;
  const auto [end, error] = std::from_chars(port.data(), port.data() + port.size(), value);
  require(error == std::errc() && end == port.data() + port.size() && value >= 1 && value <= 65535,
          bad + "needs a port 1..65535");
}

std::vector<std::string> split_server_list(const std::string& list) {
  std::vector<std::string> servers;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string part = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    require(!part.empty(), "--cluster: an empty server in '" + list + "'");
    servers.push_back(part);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return servers;
}

void ClusterConfig::validate() const {
  require(!servers.empty() && servers.size() <= 32, "cluster servers: 1..32 nats://HOST:PORT");
  for (const std::string& url : servers) check_server_url(url);
  require(!prefix.empty() && prefix.size() <= 32, "cluster prefix must be 1..32 characters");
  for (const char c : prefix) require(name_char(c), "cluster prefix may hold letters, digits, '_' and '-' only");
  require(replicas >= 1 && replicas <= 5, "cluster replicas must be 1..5");
  require(reconnect_wait_ms >= 1 && reconnect_wait_ms <= 10'000, "cluster reconnect_wait_ms must be 1..10000");
  require(reconnect_buffer_bytes >= 64 * 1024 && reconnect_buffer_bytes <= (256 << 20),
          "cluster reconnect_buffer_bytes must be 64 KiB..256 MiB");
  require(kv_timeout_ms >= 100 && kv_timeout_ms <= 60'000, "cluster kv_timeout_ms must be 100..60000");
  require(publish_queue >= 16 && publish_queue <= 1'000'000, "cluster publish_queue must be 16..1000000");
  require(inbound_queue >= 16 && inbound_queue <= 1'000'000, "cluster inbound_queue must be 16..1000000");
  require(kv_queue >= 4 && kv_queue <= 100'000, "cluster kv_queue must be 4..100000");
  require(node_ping_period_us >= 10'000, "cluster node_ping_period_us must be at least 10 ms");
  require(health_period_us >= 100'000, "cluster health_period_us must be at least 100 ms");
  require(health_stale_us > health_period_us, "cluster health_stale_us must exceed health_period_us");
  require(remote_operator_timeout_us >= 100'000, "cluster remote_operator_timeout_us must be at least 100 ms");
  require(checkpoint_fresh_us >= 100'000, "cluster checkpoint_fresh_us must be at least 100 ms");
}

std::string robot_down_subject(const std::string& prefix, std::uint32_t robot_id) {
  return prefix + ".robot." + std::to_string(robot_id) + ".down";
}
std::string robot_up_subject(const std::string& prefix, std::uint32_t robot_id) {
  return prefix + ".robot." + std::to_string(robot_id) + ".up";
}
std::string node_subject(const std::string& prefix, std::uint32_t node_id) {
  return prefix + ".node." + std::to_string(node_id);
}
std::string health_subject(const std::string& prefix, std::uint32_t node_id) {
  return prefix + ".health." + std::to_string(node_id);
}
std::string health_wildcard(const std::string& prefix) { return prefix + ".health.*"; }
std::string attach_bucket(const std::string& prefix) { return prefix + "_attach"; }
std::string pickup_bucket(const std::string& prefix) { return prefix + "_pickup"; }
std::string robot_key(std::uint32_t robot_id) {
  std::string key(1, 'r');  // not "r" + ...: GCC 12 warns falsely (-Wrestrict) on that form
  key += std::to_string(robot_id);
  return key;
}

std::uint32_t robot_of_key(const std::string& key) {
  if (key.size() < 2 || key.size() > 11 || key[0] != 'r' || key[1] == '0') return 0;  // one spelling per robot
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(key.data() + 1, key.data() + key.size(), value);
  if (error != std::errc() || end != key.data() + key.size() || value == 0 || value > 0xFFFFFFFFull) return 0;
  return static_cast<std::uint32_t>(value);
}

}  // namespace fogbot::server::cluster
