#include "scenario/attacks.hpp"

#include <algorithm>
#include <utility>

#include "scenario/scripts.hpp"

namespace fogbot::scenario {
namespace {

using boost::asio::ip::udp;
using netsim::Direction;

}  // namespace

std::vector<uint8_t> garbage_datagram(std::mt19937_64& rng, const std::vector<netsim::Captured>& real) {
  std::uniform_int_distribution<int> size(0, 1400);
  std::vector<uint8_t> bytes(static_cast<std::size_t>(size(rng)));
  for (auto& b : bytes) b = static_cast<uint8_t>(rng());
  if (!real.empty() && rng() % 4 == 0) {
    const auto& model = real[rng() % real.size()].bytes;
    const std::size_t prefix = std::min<std::size_t>(model.size(), 24);
    if (bytes.size() < prefix) bytes.resize(prefix);
    std::copy(model.begin(), model.begin() + static_cast<std::ptrdiff_t>(prefix), bytes.begin());
  }
  return bytes;
}

AttackCounts send_garbage_burst(TrialNetwork& network, uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto real = network.console_proxy().captured();
  udp::socket socket(network.io(), udp::endpoint(boost::asio::ip::address_v4::loopback(), 0));
  boost::system::error_code ignored;
  AttackCounts sent;
  auto send_to = [&](const udp::endpoint& to, uint64_t& count) {
    for (int i = 0; i < kGarbagePerTarget; ++i) {
      const auto bytes = garbage_datagram(rng, real);
      socket.send_to(boost::asio::buffer(bytes), to, 0, ignored);
      ++count;
    }
  };
  send_to(network.server(), sent.at_server);
  // Sending to a proxy's listen port would make the garbage socket its "last client"; its upstream
  // side reaches the server as the client's own datagrams do.
  for (auto* proxy : {&network.console_proxy(), &network.edge_proxy()}) {
    for (int i = 0; i < kGarbagePerTarget; ++i) {
      proxy->inject(Direction::forward, garbage_datagram(rng, real), true);
      ++sent.at_server;
    }
  }
  if (auto edge = network.edge_proxy().last_client()) send_to(*edge, sent.at_edge);
  if (auto console = network.console_proxy().last_client()) send_to(*console, sent.at_console);
  return sent;
}

AttackCounts replay_captures(TrialNetwork& network) {
  AttackCounts sent;
  for (auto [proxy, to_client] : {std::pair{&network.console_proxy(), &sent.at_console},
                                  std::pair{&network.edge_proxy(), &sent.at_edge}}) {
    std::size_t forward = 0, back = 0;
    for (const auto& c : proxy->captured()) {
      if (c.direction == Direction::forward && forward < kReplayPerHop) {
        proxy->inject(Direction::forward, c.bytes, false);
        ++forward;
      } else if (c.direction == Direction::back && back < kReplayPerHop) {
        proxy->inject(Direction::back, c.bytes, false);
        ++back;
      }
    }
    sent.at_server += forward;
    *to_client += back;
  }
  return sent;
}

std::filesystem::path make_wrong_key(TrialProcesses& processes) {
  const auto key = processes.folder() / "wrong" / processes.operator_key().filename();
  processes.keygen(kOperatorId, "operator", key);
  return key;
}

void start_wrong_key_console(TrialProcesses& processes, const std::filesystem::path& key, uint16_t port) {
  processes.start_console("intruder", intruder_script(), port, key, false);
}

}  // namespace fogbot::scenario
