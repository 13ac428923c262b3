// The proxy over real loopback sockets: bounded counts, every wait bounded by a deadline.
#include "sim/network/udp_proxy.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <vector>

namespace fogbot::netsim {
namespace {

using boost::asio::ip::udp;
using Clock = std::chrono::steady_clock;

const udp::endpoint kLoopbackAnyPort(boost::asio::ip::address_v4::loopback(), 0);

// Runs io handlers until done() holds or the deadline passes; returns done().
bool run_until(boost::asio::io_context& io, const std::function<bool()>& done,
               std::chrono::milliseconds deadline) {
  auto end = Clock::now() + deadline;
  while (!done() && Clock::now() < end) {
    io.restart();
    io.run_one_for(std::chrono::milliseconds(5));
  }
  return done();
}

// An upstream that echoes every datagram to its sender.
class Echo {
 public:
  explicit Echo(boost::asio::io_context& io) : socket_(io, kLoopbackAnyPort) { receive(); }
  udp::endpoint endpoint() const { return socket_.local_endpoint(); }
  udp::socket& socket() { return socket_; }
  int received = 0;
  udp::endpoint last_sender;

 private:
  void receive() {
    socket_.async_receive_from(boost::asio::buffer(buffer_), sender_,
                               [this](const boost::system::error_code& error, std::size_t size) {
                                 if (error) return;
                                 ++received;
                                 last_sender = sender_;
                                 boost::system::error_code ignored;
                                 socket_.send_to(boost::asio::buffer(buffer_.data(), size), sender_, 0,
                                                 ignored);
                                 receive();
                               });
  }
  udp::socket socket_;
  udp::endpoint sender_;
  std::array<uint8_t, 2048> buffer_{};
};

// A client that counts what comes back.
class Client {
 public:
  explicit Client(boost::asio::io_context& io) : socket_(io, kLoopbackAnyPort) { receive(); }
  void send(const udp::endpoint& to, const std::vector<uint8_t>& bytes) {
    socket_.send_to(boost::asio::buffer(bytes), to);
  }
  std::vector<std::vector<uint8_t>> replies;
  std::vector<Clock::time_point> reply_times;

 private:
  void receive() {
    socket_.async_receive_from(boost::asio::buffer(buffer_), sender_,
                               [this](const boost::system::error_code& error, std::size_t size) {
                                 if (error) return;
                                 replies.emplace_back(buffer_.begin(),
                                                      buffer_.begin() + static_cast<std::ptrdiff_t>(size));
                                 reply_times.push_back(Clock::now());
                                 receive();
                               });
  }
  udp::socket socket_;
  udp::endpoint sender_;
  std::array<uint8_t, 2048> buffer_{};
};

std::vector<uint8_t> numbered(uint32_t n) {
  std::vector<uint8_t> bytes(64, 0);
  std::memcpy(bytes.data(), &n, sizeof n);
  return bytes;
}

uint32_t number_of(const std::vector<uint8_t>& bytes) {
  uint32_t n = 0;
  std::memcpy(&n, bytes.data(), sizeof n);
  return n;
}

ProxyConfig config_to(const udp::endpoint& upstream) {
  ProxyConfig config;
  config.listen = kLoopbackAnyPort;
  config.upstream = upstream;
  return config;
}

TEST(UdpProxy, DelaysAndLosesRoughlyAsConfigured) {
  // 300 datagrams, one every 2 ms; forward: 20 ms delay, 20 % loss; back: none. The loss pattern
  // depends only on the seed, so the number lost is exactly what an Impairment with the same profile
  // and seed decides; each round trip is at least 20 ms and, on loopback, at most a few ms more.
  boost::asio::io_context io;
  Echo echo(io);
  ProxyConfig config = config_to(echo.endpoint());
  config.forward = parse_profile("delay=20,loss=20");
  config.seed = 99;
  UdpProxy proxy(io, config);
  Client client(io);

  Impairment reference(config.forward, config.seed);
  int expected_lost = 0;
  for (int i = 0; i < 300; ++i) expected_lost += reference.on_send(0, 64).copies == 0 ? 1 : 0;

  std::vector<Clock::time_point> sent_at;
  boost::asio::steady_timer pacer(io);
  std::function<void()> send_next = [&] {
    sent_at.push_back(Clock::now());
    client.send(proxy.listen_endpoint(), numbered(static_cast<uint32_t>(sent_at.size() - 1)));
    if (sent_at.size() < 300) {
      pacer.expires_after(std::chrono::milliseconds(2));
      pacer.async_wait([&](const boost::system::error_code&) { send_next(); });
    }
  };
  send_next();
  std::size_t expected = static_cast<std::size_t>(300 - expected_lost);
  run_until(io, [&] { return sent_at.size() == 300 && client.replies.size() >= expected; },
            std::chrono::seconds(5));
  run_until(io, [] { return false; }, std::chrono::milliseconds(50));  // let stragglers in

  auto forward = proxy.stats(Direction::forward);
  auto back = proxy.stats(Direction::back);
  EXPECT_EQ(forward.received, 300u);
  EXPECT_EQ(forward.model.lost, static_cast<uint64_t>(expected_lost));
  EXPECT_NEAR(expected_lost, 60, 25);  // 20 % of 300, binomial sigma 6.9
  EXPECT_EQ(forward.forwarded, expected);
  EXPECT_EQ(back.forwarded, expected);
  EXPECT_EQ(client.replies.size(), expected);

  std::vector<double> rtt_ms;
  for (std::size_t i = 0; i < client.replies.size(); ++i) {
    uint32_t n = number_of(client.replies[i]);
    ASSERT_LT(n, sent_at.size());
    rtt_ms.push_back(std::chrono::duration<double, std::milli>(client.reply_times[i] - sent_at[n]).count());
  }
  std::sort(rtt_ms.begin(), rtt_ms.end());
  ASSERT_FALSE(rtt_ms.empty());
  EXPECT_GE(rtt_ms.front(), 19.9);
  EXPECT_LT(rtt_ms[rtt_ms.size() / 2], 26.0);  // median: 20 ms plus loopback and timer slack
}

TEST(UdpProxy, RepliesGoToTheLastClientAndUnsolicitedBeforeAnyClientAreDropped) {
  boost::asio::io_context io;
  Echo echo(io);
  UdpProxy proxy(io, config_to(echo.endpoint()));
  // Before any client spoke, a datagram from the upstream has nowhere to go.
  echo.socket().send_to(boost::asio::buffer(numbered(7)), proxy.upstream_side_endpoint());
  ASSERT_TRUE(run_until(io, [&] { return proxy.stats(Direction::back).no_client_drops == 1; },
                        std::chrono::seconds(2)));

  Client a(io), b(io);
  a.send(proxy.listen_endpoint(), numbered(1));
  ASSERT_TRUE(run_until(io, [&] { return a.replies.size() == 1; }, std::chrono::seconds(2)));
  b.send(proxy.listen_endpoint(), numbered(2));
  ASSERT_TRUE(run_until(io, [&] { return b.replies.size() == 1; }, std::chrono::seconds(2)));
  // The upstream saw both through the proxy's one upstream-side socket.
  EXPECT_EQ(echo.last_sender, proxy.upstream_side_endpoint());
  echo.socket().send_to(boost::asio::buffer(numbered(3)), proxy.upstream_side_endpoint());
  ASSERT_TRUE(run_until(io, [&] { return b.replies.size() == 2; }, std::chrono::seconds(2)));
  EXPECT_EQ(number_of(b.replies[1]), 3u);
  EXPECT_EQ(a.replies.size(), 1u);  // a is no longer the last client
}

TEST(UdpProxy, TimerQueueIsBounded) {
  // 1 s delay, room for 10: of 50 sent at once, 40 are dropped and none delivered yet.
  boost::asio::io_context io;
  Echo echo(io);
  ProxyConfig config = config_to(echo.endpoint());
  config.forward = parse_profile("delay=1000");
  config.max_pending = 10;
  UdpProxy proxy(io, config);
  Client client(io);
  for (uint32_t i = 0; i < 50; ++i) client.send(proxy.listen_endpoint(), numbered(i));
  ASSERT_TRUE(run_until(io, [&] { return proxy.stats(Direction::forward).received == 50; },
                        std::chrono::seconds(2)));
  auto s = proxy.stats(Direction::forward);
  EXPECT_EQ(s.pending_drops, 40u);
  EXPECT_EQ(s.pending, 10u);
  EXPECT_EQ(s.pending_peak, 10u);
  EXPECT_EQ(s.forwarded, 0u);
  EXPECT_EQ(echo.received, 0);
}

TEST(UdpProxy, CapturesTheNewestAndReplaysThemAsTheClient) {
  // capture_limit 3: of the 10 datagrams seen (5 forward, 5 echoed back) the ring keeps the newest
  // 3, oldest first. Replaying one reaches the upstream again from the proxy's upstream-side address,
  // as a replay attack on the path would.
  boost::asio::io_context io;
  Echo echo(io);
  ProxyConfig config = config_to(echo.endpoint());
  config.capture_limit = 3;
  UdpProxy proxy(io, config);
  Client client(io);
  for (uint32_t i = 0; i < 5; ++i) client.send(proxy.listen_endpoint(), numbered(i));
  ASSERT_TRUE(run_until(io, [&] { return client.replies.size() == 5; }, std::chrono::seconds(2)));
  auto captured = proxy.captured();
  ASSERT_EQ(captured.size(), 3u);
  for (std::size_t i = 1; i < captured.size(); ++i) EXPECT_LE(captured[i - 1].at_us, captured[i].at_us);
  int before = echo.received;
  proxy.inject(Direction::forward, captured.front().bytes);
  ASSERT_TRUE(run_until(io, [&] { return echo.received == before + 1; }, std::chrono::seconds(2)));
  EXPECT_EQ(echo.last_sender, proxy.upstream_side_endpoint());
  EXPECT_EQ(proxy.stats(Direction::forward).injected, 1u);
}

TEST(UdpProxy, StopClosesAndReportsJson) {
  boost::asio::io_context io;
  Echo echo(io);
  UdpProxy proxy(io, config_to(echo.endpoint()));
  Client client(io);
  client.send(proxy.listen_endpoint(), numbered(1));
  ASSERT_TRUE(run_until(io, [&] { return client.replies.size() == 1; }, std::chrono::seconds(2)));
  proxy.stop();
  run_until(io, [] { return false; }, std::chrono::milliseconds(20));
  client.send(proxy.listen_endpoint(), numbered(2));  // nobody listens any more
  run_until(io, [] { return false; }, std::chrono::milliseconds(50));
  EXPECT_EQ(client.replies.size(), 1u);
  std::string report = proxy.report_json();
  EXPECT_NE(report.find("\"forward\""), std::string::npos);
  EXPECT_NE(report.find("\"forwarded\": 1"), std::string::npos);
}

TEST(UdpProxy, RejectsBadConfig) {
  boost::asio::io_context io;
  Echo echo(io);
  ProxyConfig no_room = config_to(echo.endpoint());
  no_room.max_pending = 0;
  EXPECT_THROW(UdpProxy(io, no_room), std::invalid_argument);
  ProxyConfig no_upstream_port = config_to(udp::endpoint(boost::asio::ip::address_v4::loopback(), 0));
  EXPECT_THROW(UdpProxy(io, no_upstream_port), std::invalid_argument);
  ProxyConfig bad_profile = config_to(echo.endpoint());
  bad_profile.back.loss_pct = 300;
  EXPECT_THROW(UdpProxy(io, bad_profile), std::invalid_argument);
  ProxyConfig taken = config_to(echo.endpoint());
  taken.listen = echo.endpoint();  // the echo socket holds this port
  EXPECT_THROW(UdpProxy(io, taken), boost::system::system_error);
}

TEST(ParseEndpoint, AcceptsLiteralsAndRejectsJunk) {
  EXPECT_EQ(parse_endpoint("127.0.0.1:47100").port(), 47100);
  EXPECT_EQ(parse_endpoint("localhost:5").address().to_string(), "127.0.0.1");
  EXPECT_TRUE(parse_endpoint("[::1]:80").address().is_v6());
  EXPECT_EQ(to_string(parse_endpoint("[::1]:80")), "[::1]:80");
  for (const char* bad : {"", "127.0.0.1", ":80", "127.0.0.1:", "127.0.0.1:70000", "127.0.0.1:-1",
                          "host.example:80", "127.0.0.1:80x"}) {
    EXPECT_THROW(parse_endpoint(bad), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace fogbot::netsim
