// Two real endpoints on 127.0.0.1: authenticated delivery, rejects counted, never thrown.
#include <gtest/gtest.h>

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
