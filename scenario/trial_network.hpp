#pragma once
// The network of one trial, in-process: the impairment proxies between the programs and the server
// (console hop, edge hop, and for the fault scenario the wrong-key console's unimpaired hop), all on
// one Asio thread of the harness. For the failover scenario's fleet: the edge's hop to each relay
// node, and the console's hop to the operator's node (the last of the fleet).

// Boost 1.74 asio/awaitable.hpp uses std::exchange without including <utility> (fails in C++20).
#include <utility>

#include <boost/asio.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "scenario/harness_config.hpp"
#include "sim/network/impairment.hpp"
#include "sim/network/udp_proxy.hpp"

namespace fogbot::scenario {

class TrialNetwork {
 public:
  /// Binds the proxies to their ports (throws boost::system::system_error when one is taken) and
  /// starts the Asio thread. Both directions of both hops get `profile`; each proxy direction its
  /// own seed derived from `trial_seed`. `with_intruder`: also the wrong-key console's proxy.
  /// `fleet`: the failover scenario's hops instead (the edge to every node, the console to the last).
  TrialNetwork(const TrialPorts& ports, const netsim::Profile& profile, uint64_t trial_seed, bool with_intruder,
               bool fleet = false);
  TrialNetwork(const TrialNetwork&) = delete;
  TrialNetwork& operator=(const TrialNetwork&) = delete;
  ~TrialNetwork();

  /// Closes the proxies and joins the thread; the counters stay readable. Idempotent.
  void stop();

  netsim::UdpProxy& console_proxy() { return *console_proxy_; }
  netsim::UdpProxy& edge_proxy() { return *edge_proxy_; }
  const netsim::UdpProxy& console_proxy() const { return *console_proxy_; }
  const netsim::UdpProxy& edge_proxy() const { return *edge_proxy_; }
  /// nullptr without the intruder's proxy.
  const netsim::UdpProxy* intruder_proxy() const { return intruder_proxy_.get(); }
  /// The fleet's edge hop to node `index` (0: edge_proxy()); nullptr outside the fleet.
  netsim::UdpProxy* edge_node_proxy(std::size_t index);
  const netsim::UdpProxy* edge_node_proxy(std::size_t index) const;

  /// The server's own address (the proxies' upstream).
  boost::asio::ip::udp::endpoint server() const { return server_; }
  /// The io_context the proxies run on (for sockets of the harness's own, e.g. garbage).
  boost::asio::io_context& io() { return io_; }

 private:
  std::unique_ptr<netsim::UdpProxy> make_proxy(uint16_t listen, uint16_t upstream, const netsim::Profile& profile,
                                               uint64_t seed);

  boost::asio::ip::udp::endpoint server_;
  boost::asio::io_context io_;
  std::optional<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> work_;
  std::unique_ptr<netsim::UdpProxy> console_proxy_, edge_proxy_, intruder_proxy_;
  std::vector<std::unique_ptr<netsim::UdpProxy>> edge_node_proxies_;  // fleet: nodes 2.. (node 1: edge_proxy_)
  std::thread thread_;
};

/// Datagrams that came from the server itself through a proxy's back direction (the harness's
/// injected replays and garbage do not count): whether the server speaks to that client.
uint64_t datagrams_from_server(const netsim::UdpProxy& proxy);

}  // namespace fogbot::scenario
