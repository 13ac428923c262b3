// Round trip of a 64-byte datagram on loopback, direct to an echo socket against the same through a
// UdpProxy with the "none" profile (both in one io_context, one thread), measured in the same run:
// what the proxy itself adds. Then the same through "lan" to show the model's 2 x 0.2 ms.
// Prints JSON on stdout.
#include <utility>

#include <boost/asio.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <iostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/percentiles.hpp"
#include "sim/network/udp_proxy.hpp"

namespace {

using boost::asio::ip::udp;
using Clock = std::chrono::steady_clock;
constexpr int kPings = 2000;
constexpr int kWarmup = 100;

struct Echo {
  explicit Echo(boost::asio::io_context& io) : socket(io, udp::endpoint(boost::asio::ip::address_v4::loopback(), 0)) {
    receive();
  }
  void receive() {
    socket.async_receive_from(boost::asio::buffer(buffer), sender, [this](boost::system::error_code ec, std::size_t n) {
      if (ec) return;
      socket.send_to(boost::asio::buffer(buffer.data(), n), sender, 0, ec);
      receive();
    });
  }
  udp::socket socket;
  udp::endpoint sender;
  std::array<uint8_t, 2048> buffer{};
};

// Ping-pong kPings times through `to`; returns round trips in microseconds.
std::vector<double> ping(boost::asio::io_context& io, const udp::endpoint& to) {
  udp::socket client(io, udp::endpoint(boost::asio::ip::address_v4::loopback(), 0));
  std::array<uint8_t, 64> out{}, in{};
  udp::endpoint from;
  std::vector<double> rtt_us;
  for (int i = 0; i < kPings + kWarmup; ++i) {
    bool got = false;
    auto start = Clock::now();
    client.send_to(boost::asio::buffer(out), to);
    client.async_receive_from(boost::asio::buffer(in), from, [&](boost::system::error_code ec, std::size_t) { got = !ec; });
    auto deadline = start + std::chrono::seconds(1);
    while (!got && Clock::now() < deadline) {
      io.restart();
      io.run_one_for(std::chrono::milliseconds(100));
    }
    if (!got) {
      client.cancel();
      io.restart();
      io.poll();
      continue;
    }
    if (i >= kWarmup) rtt_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
  }
  return rtt_us;
}

// Nearest-rank percentiles (fogbot::stats); all zero when no ping came back.
nlohmann::json stats(const std::vector<double>& v) {
  const fogbot::stats::Percentiles p = fogbot::stats::summarize(v);
  return {{"count", p.count}, {"median_us", p.median}, {"p90_us", p.p90}, {"p99_us", p.p99},
          {"max_us", p.max},  {"min_us", p.min}};
}

}  // namespace

int main() {
  boost::asio::io_context io;
  Echo echo(io);
  auto direct = ping(io, echo.socket.local_endpoint());

  fogbot::netsim::ProxyConfig config;
  config.listen = udp::endpoint(boost::asio::ip::address_v4::loopback(), 0);
  config.upstream = echo.socket.local_endpoint();
  fogbot::netsim::UdpProxy none(io, config);
  auto via_none = ping(io, none.listen_endpoint());

  config.forward = config.back = fogbot::netsim::preset("lan");
  fogbot::netsim::UdpProxy lan(io, config);
  auto via_lan = ping(io, lan.listen_endpoint());

  auto direct_stats = stats(direct);
  auto none_stats = stats(via_none);
  nlohmann::json out = {{"benchmark", "netsim_proxy"},
                        {"datagram_bytes", 64},
                        {"pings", kPings},
                        {"baseline_direct", direct_stats},
                        {"via_proxy_none", none_stats},
                        {"via_proxy_lan", stats(via_lan)},
                        {"ratio_median_none_to_direct",
                         none_stats["median_us"].get<double>() / direct_stats["median_us"].get<double>()},
                        {"added_median_us_none",
                         none_stats["median_us"].get<double>() - direct_stats["median_us"].get<double>()}};
  std::cout << out.dump(2) << std::endl;
  return 0;
}
