// The relay's per-datagram path allocates nothing once its Outbox has grown: an operator's drive to
// its robot, the robot's telemetry to its operators, a ping's pong. This binary counts every global
// operator new, so it has a file of its own.
#include <gtest/gtest.h>

#include "tests/common/allocation_counter.hpp"

#include "tests/server/relay_rig.hpp"


namespace fogbot::server {
namespace {

using namespace testing;

TEST(RelayAllocation, RelayingADatagramAllocatesNothing) {
  RelayRig rig;
  rig.robot(kRobot);
  rig.op(kOperator, kRobot);
  rig.op(kSecondOperator, kRobot);
  rig.sync(kOperator, 1'000'000);
  rig.sync(kRobot, -1'000'000);
  const auto drive = packet(kOperator, protocol::Drive{protocol::CommandSource::teleop, true, 300, 0.2f, 0, 0, 1, 0});
  protocol::Telemetry tel;
  const auto telemetry = packet(kRobot, tel);
  const auto ping = packet(kOperator, protocol::Ping{3});
  auto one_round = [&] {
    rig.relay.on_datagram(drive, nullptr, rig.now, rig.out);
    rig.relay.on_datagram(telemetry, nullptr, rig.now, rig.out);
    rig.relay.on_datagram(ping, nullptr, rig.now, rig.out);
    rig.out.clear();
    rig.now += 5'000;
  };
  one_round();  // the Outbox grows to its working size here, and the robot's pickup session is made
  if (!fogbot::test::kCountingAllocations) GTEST_SKIP() << "allocation counting is disabled under ASan";
  const auto before = fogbot::test::allocations();
  for (int k = 0; k < 1000; ++k) one_round();
  const auto allocated = fogbot::test::allocations() - before;
  EXPECT_EQ(allocated, 0u);
  EXPECT_EQ(rig.relay.counters().relayed_to_robot, 1001u);
  EXPECT_EQ(rig.relay.counters().relayed_to_operator, 2002u);  // telemetry to both operators
}

}  // namespace
}  // namespace fogbot::server
