// fogbot-bench-policer: what one datagram costs the relay's network thread before it reaches the
// relay, per path (docs/fleet.md, "Rate policing"): the policer's verdict on a source over its rate
// (a hash lookup and a bucket, the datagram then dropped), the policer passing a source under its
// rate, and the receiver's decode and HMAC verify of an authentic telemetry datagram (what every
// datagram cost before the policer, and what one it passes still costs). Pure code on one thread, no
// socket: the kernel's receive (a syscall and Asio's dispatch per datagram) is in none of them.
//
//   fogbot-bench-policer [datagrams=2000000] [sources=1000] [repeats=5]
// `sources` sources are tracked (the flooder among them). Prints JSON: ns per datagram of each path,
// median, least and most over the repeats.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocol/codec.hpp"
#include "protocol/receiver.hpp"
#include "server/ingress_policer.hpp"

namespace {

using namespace fogbot;
using Clock = std::chrono::steady_clock;

server::SourceKey source(std::uint32_t n) {
  server::SourceKey key;
  key.address = {127, static_cast<std::uint8_t>(n >> 16), static_cast<std::uint8_t>(n >> 8), static_cast<std::uint8_t>(n)};
  key.port = static_cast<std::uint16_t>(40000 + n % 20000);
  return key;
}

nlohmann::json summary(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {{"median_ns", v[v.size() / 2]}, {"min_ns", v.front()}, {"max_ns", v.back()}, {"each_ns", v}};
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t datagrams = 2'000'000, sources = 1000, repeats = 5;
  try {
    if (argc > 1) datagrams = std::stoul(argv[1]);
    if (argc > 2) sources = std::stoul(argv[2]);
    if (argc > 3) repeats = std::stoul(argv[3]);
  } catch (const std::exception&) {
    std::cerr << "fogbot-bench-policer: bad argument (datagrams sources repeats)\n";
    return 2;
  }
  if (datagrams < 1000 || datagrams > 100'000'000 || sources < 1 || sources > 100'000 || repeats < 1 || repeats > 50) {
    std::cerr << "fogbot-bench-policer: datagrams 1000..1e8, sources 1..100000, repeats 1..50\n";
    return 2;
  }
  constexpr auto kTelemetry = static_cast<std::uint8_t>(protocol::MessageType::telemetry);
  server::PolicerConfig config;
  config.peers = std::max<std::size_t>(4096, 2 * sources);
  std::vector<double> dropped_ns, passed_ns, verify_ns;
  std::uint64_t sink = 0;
  for (std::size_t r = 0; r < repeats; ++r) {
    server::IngressPolicer policer(config);
    std::int64_t now_us = 1'000'000;
    for (std::uint32_t s = 0; s < sources; ++s) {
      policer.admit(source(s), kTelemetry, now_us);
      policer.authenticated_last(server::PeerClass::robot);
    }
    // The flooder (source 0) empties its bucket, then every datagram is one over its rate; the
    // clock advances 1 us a datagram (1 MHz), as the node reads it per datagram.
    for (int i = 0; i < 1000; ++i) policer.admit(source(0), kTelemetry, now_us);
    const server::SourceKey flooder = source(0);
    auto t0 = Clock::now();
    for (std::size_t i = 0; i < datagrams; ++i) sink += policer.admit(flooder, kTelemetry, ++now_us).pass() ? 1 : 0;
    dropped_ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / static_cast<double>(datagrams));
    // Sources under their rate, in turn (each datagram from the next source: a lookup of a cold entry).
    std::vector<server::SourceKey> keys;
    for (std::uint32_t s = 1; s < sources; ++s) keys.push_back(source(s));
    if (keys.empty()) keys.push_back(source(1));
    now_us += 100'000'000;
    t0 = Clock::now();
    for (std::size_t i = 0; i < datagrams; ++i) {
      if (policer.admit(keys[i % keys.size()], kTelemetry, now_us + static_cast<std::int64_t>(i) * 10).pass()) {
        ++sink;
        policer.authenticated_last(server::PeerClass::robot);
      }
    }
    passed_ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / static_cast<double>(datagrams));
    sink += policer.counts().passed;
    // The receiver: decode and verify authentic telemetry, fresh sequence numbers (the replay
    // window accepts each).
    const protocol::Key key = protocol::generate_key();
    protocol::Keyring ring;
    ring.add(10, protocol::PeerRole::robot, key);
    protocol::Receiver receiver(ring);
    protocol::Sequencer sequencer(10, 1);
    const std::size_t n = std::min<std::size_t>(datagrams, 200'000);
    std::vector<std::vector<std::uint8_t>> encoded(n, std::vector<std::uint8_t>(protocol::kMaxDatagramBytes));
    for (auto& bytes : encoded) {
      protocol::Telemetry t;
      t.robot_time_us = 123;
      bytes.resize(protocol::encode(sequencer.next(0), t, key, bytes));
    }
    t0 = Clock::now();
    for (const auto& bytes : encoded) sink += receiver.accept(bytes).ok() ? 1 : 0;
    verify_ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / static_cast<double>(n));
  }
  std::cout << nlohmann::json{{"bench", "ingress_policer"},
                              {"datagrams", datagrams},
                              {"sources", sources},
                              {"repeats", repeats},
                              {"policed_drop", summary(dropped_ns)},
                              {"policer_pass", summary(passed_ns)},
                              {"receiver_decode_and_verify", summary(verify_ns)},
                              {"sink", sink}}
                   .dump(2)
            << "\n";
  return 0;
}
