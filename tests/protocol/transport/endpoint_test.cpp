// Two real endpoints on 127.0.0.1: authenticated delivery, rejects counted, never thrown.
#include <gtest/gtest.h>

#include <thread>

#include "protocol/transport/endpoint.hpp"

namespace fogbot::transport {
namespace {

protocol::Key key_of(std::uint8_t seed) {
  protocol::Key k;
  k.bytes.fill(seed);
  return k;
}

/// Runs the io_context until `done` or 2 s pass (a bound, not a correctness sleep).
template <typename Pred>
void run_until(asio::io_context& io, Pred done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!done() && std::chrono::steady_clock::now() < deadline) {
    io.run_for(std::chrono::milliseconds(5));
    io.restart();
  }
}

TEST(Endpoint, DeliversAuthenticatedMessages) {
  asio::io_context io;
  const auto key = key_of(7);
  protocol::Keyring server_keys, robot_keys;
  server_keys.add(100, protocol::PeerRole::robot, key);
  robot_keys.add(1, protocol::PeerRole::server, key);
  std::vector<protocol::Drive> got;
  Endpoint server(io, parse_endpoint("127.0.0.1:0"), server_keys, 1, [&](const protocol::Packet& p, const udp::endpoint&) {
    if (auto* d = std::get_if<protocol::Drive>(&p.message)) got.push_back(*d);
  });
  Endpoint robot(io, parse_endpoint("127.0.0.1:0"), robot_keys, 100, {});
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(robot.send(server.local_endpoint(), key, protocol::Drive{protocol::CommandSource::teleop, true, 100,
                                                                         0.1f * static_cast<float>(i), 0, 0, 0, 0}));
  }
  run_until(io, [&] { return got.size() == 5; });
  ASSERT_EQ(got.size(), 5u);
  EXPECT_FLOAT_EQ(got[4].linear_mps, 0.4f);
  EXPECT_EQ(server.receiver().accepted(), 5u);
}

TEST(Endpoint, WrongKeyAndGarbageAreCountedAndDropped) {
  asio::io_context io;
  protocol::Keyring server_keys, robot_keys;
  server_keys.add(100, protocol::PeerRole::robot, key_of(7));
  int packets = 0;
  std::vector<protocol::Reject> rejects;
  Endpoint server(
      io, parse_endpoint("127.0.0.1:0"), server_keys, 1, [&](const protocol::Packet&, const udp::endpoint&) { ++packets; },
      [&](protocol::Reject r, const udp::endpoint&) { rejects.push_back(r); });
  Endpoint robot(io, parse_endpoint("127.0.0.1:0"), robot_keys, 100, {});
  robot.send(server.local_endpoint(), key_of(8), protocol::Ping{1});  // wrong key
  const std::uint8_t garbage[5] = {1, 2, 3, 4, 5};
  robot.send_raw(server.local_endpoint(), garbage);
  std::vector<std::uint8_t> huge(1500, 0x46);
  robot.send_raw(server.local_endpoint(), huge);
  run_until(io, [&] { return rejects.size() == 3; });
  ASSERT_EQ(rejects.size(), 3u);
  EXPECT_EQ(packets, 0);
  EXPECT_EQ(server.receiver().rejected(protocol::Reject::bad_tag), 1u);
  EXPECT_EQ(server.receiver().rejected(protocol::Reject::truncated), 1u);
  EXPECT_EQ(server.receiver().rejected(protocol::Reject::too_large), 1u);
}

// The kernel's stamp says when a datagram reached the socket; a busy receiver handles it later. Three
// drives and a garbage datagram wait 50 ms in the socket before the io_context runs: their stamps
// fall before the wait, their handling after it. The sender's address comes through recvmsg too:
// a reply to it arrives. On 127.0.0.1 and on ::1.
TEST(Endpoint, KernelReceiveTimeIsTheArrivalNotTheHandling) {
  for (const char* host : {"127.0.0.1:0", "[::1]:0"}) {
    SCOPED_TRACE(host);
    asio::io_context io;
    const auto key = key_of(7);
    protocol::Keyring server_keys, robot_keys;
    server_keys.add(100, protocol::PeerRole::robot, key);
    robot_keys.add(1, protocol::PeerRole::server, key);
    struct Got {
      std::int64_t stamp_us, handled_us;
    };
    std::vector<Got> got;
    int rejects = 0, replies = 0;
    Endpoint* server_ptr = nullptr;
    udp::endpoint bind;
    try {
      bind = parse_endpoint(host);
    } catch (const std::exception&) {
      continue;
    }
    boost::system::error_code probe_ec;
    udp::socket probe(io);
    probe.open(bind.protocol(), probe_ec);
    if (!probe_ec) probe.bind(bind, probe_ec);
    if (probe_ec) {
      std::cout << "skipping " << host << ": " << probe_ec.message() << "\n";
      continue;
    }
    probe.close();
    Endpoint server(
        io, bind, server_keys, 1,
        [&](const protocol::Packet& p, const udp::endpoint& from) {
          got.push_back({server_ptr->receive_time_us(), now_us()});
          if (std::get_if<protocol::Drive>(&p.message)) server_ptr->send(from, key, protocol::Ping{1});
        },
        [&](protocol::Reject, const udp::endpoint&) { ++rejects; });
    server_ptr = &server;
    ASSERT_TRUE(server.use_kernel_receive_time());
    Endpoint robot(io, bind, robot_keys, 100, [&](const protocol::Packet& p, const udp::endpoint&) {
      replies += std::holds_alternative<protocol::Ping>(p.message) ? 1 : 0;
    });
    // One datagram first: the receive armed in the constructor was replaced by a stamped one, and
    // the endpoint goes on receiving after it.
    robot.send(server.local_endpoint(), key, protocol::Ping{0});
    run_until(io, [&] { return got.size() == 1; });
    ASSERT_EQ(got.size(), 1u);
    EXPECT_GT(got[0].stamp_us, 0) << "the first datagram already has its kernel stamp";
    got.clear();
    const std::int64_t before_send = now_us();
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(robot.send(server.local_endpoint(), key, protocol::Drive{protocol::CommandSource::teleop, true, 100, 0.1F, 0, 0, 0, 0}));
    }
    const std::uint8_t garbage[5] = {1, 2, 3, 4, 5};
    robot.send_raw(server.local_endpoint(), garbage);
    const std::int64_t wait_start = now_us();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the receiver is busy elsewhere
    run_until(io, [&] { return got.size() == 3 && rejects == 1 && replies == 3; });
    ASSERT_EQ(got.size(), 3u);
    EXPECT_EQ(rejects, 1);
    EXPECT_EQ(replies, 3) << "replies to the address recvmsg gave";
    for (const Got& g : got) {
      EXPECT_GE(g.stamp_us, before_send - 1);
      EXPECT_LE(g.stamp_us, wait_start + 1);
      EXPECT_GE(g.handled_us, wait_start + 50'000);
    }
  }
}

TEST(Endpoint, ParseEndpoint) {
  EXPECT_EQ(parse_endpoint("127.0.0.1:47100").port(), 47100);
  EXPECT_EQ(parse_endpoint("localhost:5").address().to_string(), "127.0.0.1");
  EXPECT_TRUE(parse_endpoint("[::1]:9").address().is_v6());
  EXPECT_THROW(parse_endpoint("127.0.0.1"), std::invalid_argument);
  EXPECT_THROW(parse_endpoint("127.0.0.1:99999"), std::invalid_argument);
  EXPECT_THROW(parse_endpoint("example.com:80"), std::invalid_argument);
  EXPECT_THROW(parse_endpoint(":80"), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::transport
