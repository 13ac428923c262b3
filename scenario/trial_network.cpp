#include "scenario/trial_network.hpp"

#include <chrono>

namespace fogbot::scenario {
namespace {

using boost::asio::ip::udp;

// Captures kept per proxy for the replay fault (scenario/attacks.hpp).
constexpr std::size_t kCaptureLimit = 2000;

udp::endpoint loopback(uint16_t port) { return {boost::asio::ip::address_v4::loopback(), port}; }

}  // namespace

TrialNetwork::TrialNetwork(const TrialPorts& ports, const netsim::Profile& profile, uint64_t trial_seed,
                           bool with_intruder, bool fleet)
    : server_(loopback(ports.server)) {
  // In the fleet the operator's node is the last: the robot's (the first) is the one that fails.
  const uint16_t console_upstream = fleet ? ports.nodes[kFleetNodes - 1] : ports.server;
  console_proxy_ = make_proxy(ports.console_proxy, console_upstream, profile, trial_seed ^ 0xC0);
  edge_proxy_ = make_proxy(ports.edge_proxy, ports.server, profile, trial_seed ^ 0xED);
  if (fleet) {
    for (std::size_t i = 1; i < kFleetNodes; ++i) {
      edge_node_proxies_.push_back(
          make_proxy(ports.edge_node_proxies[i], ports.nodes[i], profile, trial_seed ^ (0xED00 + i)));
    }
  }
  if (with_intruder) intruder_proxy_ = make_proxy(ports.intruder_proxy, ports.server, netsim::Profile{}, trial_seed);
  work_.emplace(boost::asio::make_work_guard(io_));
  thread_ = std::thread([this] { io_.run(); });
}

TrialNetwork::~TrialNetwork() { stop(); }

std::unique_ptr<netsim::UdpProxy> TrialNetwork::make_proxy(uint16_t listen, uint16_t upstream,
                                                           const netsim::Profile& profile, uint64_t seed) {
  netsim::ProxyConfig config;
  config.listen = loopback(listen);
  config.upstream = loopback(upstream);
  config.forward = profile;
  config.back = profile;
  config.seed = seed;
  config.capture_limit = kCaptureLimit;
  return std::make_unique<netsim::UdpProxy>(io_, config);
}

netsim::UdpProxy* TrialNetwork::edge_node_proxy(std::size_t index) {
  if (index == 0) return edge_node_proxies_.empty() ? nullptr : edge_proxy_.get();
  return index <= edge_node_proxies_.size() ? edge_node_proxies_[index - 1].get() : nullptr;
}

const netsim::UdpProxy* TrialNetwork::edge_node_proxy(std::size_t index) const {
  return const_cast<TrialNetwork*>(this)->edge_node_proxy(index);
}

void TrialNetwork::stop() {
  for (auto* proxy : {console_proxy_.get(), edge_proxy_.get(), intruder_proxy_.get()}) {
    if (proxy) proxy->stop();
  }
  for (auto& proxy : edge_node_proxies_) proxy->stop();
  work_.reset();
  if (thread_.joinable()) {
    // stop() posts its work; give it a moment before the io_context is stopped.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    io_.stop();
    thread_.join();
  }
}

uint64_t datagrams_from_server(const netsim::UdpProxy& proxy) {
  return proxy.stats(netsim::Direction::back).received;
}

}  // namespace fogbot::scenario
