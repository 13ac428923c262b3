// An endpoint or tick destroyed while the io_context lives on (a relay node stopped in a process
// that keeps others running, as the fleet's in-process tests do) must not run its handlers after:
// a receive or timer that had already completed, its handler queued, would otherwise run on freed
// memory. Each test makes two objects complete in the same pass of the io_context and lets the first
// handler destroy the other.
#include <gtest/gtest.h>

#include <memory>
#include <thread>

#include "protocol/transport/endpoint.hpp"
#include "protocol/transport/fixed_tick.hpp"

namespace fogbot::transport {
namespace {

TEST(Lifetime, ATickDestroyedWithItsExpiryQueuedNeverRuns) {
  asio::io_context io;
  std::unique_ptr<FixedTick> a, b;
  int ticks = 0;
  // Both first ticks are due at once; whichever runs first destroys the other.
  a = std::make_unique<FixedTick>(io, 1'000'000, [&](std::int64_t) {
    ++ticks;
    b.reset();
  });
  b = std::make_unique<FixedTick>(io, 1'000'000, [&](std::int64_t) {
    ++ticks;
    a.reset();
  });
  io.run_for(std::chrono::milliseconds(50));
  EXPECT_EQ(ticks, 1);
  EXPECT_TRUE((a == nullptr) != (b == nullptr));
}

TEST(Lifetime, AnEndpointDestroyedWithADatagramQueuedNeverHandlesIt) {
  asio::io_context io;
  protocol::Key key;
  key.bytes.fill(7);
  protocol::Keyring keys;
  keys.add(100, protocol::PeerRole::robot, key);
  std::unique_ptr<Endpoint> a, b;
  int packets = 0;
  a = std::make_unique<Endpoint>(io, parse_endpoint("127.0.0.1:0"), keys, 1,
                                 [&](const protocol::Packet&, const udp::endpoint&) {
                                   ++packets;
                                   b.reset();
                                 });
  b = std::make_unique<Endpoint>(io, parse_endpoint("127.0.0.1:0"), keys, 2,
                                 [&](const protocol::Packet&, const udp::endpoint&) {
                                   ++packets;
                                   a.reset();
                                 });
  Endpoint robot(io, parse_endpoint("127.0.0.1:0"), keys, 100, {});
  // Both datagrams wait in their sockets before the io_context runs: one pass finds both readable.
  ASSERT_TRUE(robot.send(a->local_endpoint(), key, protocol::Ping{1}));
  ASSERT_TRUE(robot.send(b->local_endpoint(), key, protocol::Ping{2}));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  io.run_for(std::chrono::milliseconds(50));
  EXPECT_EQ(packets, 1);
  EXPECT_TRUE((a == nullptr) != (b == nullptr));
}

}  // namespace
}  // namespace fogbot::transport
