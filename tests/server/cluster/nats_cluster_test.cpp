// scenario::NatsCluster, the fixture of the fleet's tests: refuses bad configurations, starts a
// three-server cluster with JetStream ready, and kills and restarts one server on its store.
#include "scenario/nats_cluster.hpp"

#include <unistd.h>

#include <stdexcept>

#include <gtest/gtest.h>

#include "scenario/harness_config.hpp"

namespace fogbot::scenario {
namespace {

using namespace std::chrono_literals;

TEST(NatsCluster, RefusesBadConfigurations) {
  NatsClusterConfig c;
  c.servers = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.program = "/nonexistent/nats-server";
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.base_port = 65530;  // 9 ports from 65530 pass 65535
  EXPECT_THROW(c.validate(), std::invalid_argument);
  if (const auto range = ephemeral_port_range()) {
    c = {};
    c.base_port = static_cast<std::uint16_t>(range->first);
    EXPECT_THROW(c.validate(), std::invalid_argument);
  }
}

TEST(NatsCluster, PicksFreePortsBelowTheEphemeralRange) {
  const std::uint16_t base = pick_nats_base_port(3, 42);
  EXPECT_GE(base, 10'000);
  if (const auto range = ephemeral_port_range()) {
    EXPECT_LT(base + 9 - 1, range->first);
  }
}

TEST(NatsCluster, StartsReadyAndSurvivesTheLossAndReturnOfAServer) {
  NatsClusterConfig config;
  config.seed = static_cast<std::uint32_t>(::getpid()) * 31 + 5;
  config.name = "fixturetest";
  std::filesystem::path dir;
  {
    NatsCluster nats(config);
    dir = nats.work_dir();
    EXPECT_TRUE(std::filesystem::exists(dir / "fixturetest-0"));
    EXPECT_EQ(nats.size(), 3);
    EXPECT_EQ(nats.urls(1), nats.url(1) + "," + nats.url(2) + "," + nats.url(0));
    EXPECT_TRUE(nats.meta_leader().has_value());
    nats.kill(1);
    EXPECT_FALSE(nats.running(1));
    EXPECT_TRUE(nats.wait_ready(15s));  // the two left are ready again (after an election if 1 led)
    nats.start(1);
    EXPECT_TRUE(nats.running(1));
    EXPECT_TRUE(nats.wait_ready(15s));
  }
  EXPECT_FALSE(std::filesystem::exists(dir));  // the stores and logs are removed afterwards
}

}  // namespace
}  // namespace fogbot::scenario
