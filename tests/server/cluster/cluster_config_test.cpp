// ClusterConfig: validated once, by name; the subject and bucket names.
#include "server/cluster/cluster_config.hpp"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace fogbot::server::cluster {
namespace {

ClusterConfig valid() {
  ClusterConfig c;
  c.servers = {"nats://127.0.0.1:4222", "nats://nats-2.example:4222", "nats://[::1]:4223"};
  return c;
}

TEST(ClusterConfig, AValidConfigurationPasses) { EXPECT_NO_THROW(valid().validate()); }

TEST(ClusterConfig, BadValuesAreRefusedByName) {
  auto refused = [](auto mutate, const std::string& field) {
    ClusterConfig c = valid();
    mutate(c);
    try {
      c.validate();
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  refused([](ClusterConfig& c) { c.servers.clear(); }, "servers");
  refused([](ClusterConfig& c) { c.servers = {"127.0.0.1:4222"}; }, "nats://HOST:PORT");
  refused([](ClusterConfig& c) { c.servers = {"nats://127.0.0.1"}; }, "nats://HOST:PORT");
  refused([](ClusterConfig& c) { c.servers = {"nats://127.0.0.1:0"}; }, "port");
  refused([](ClusterConfig& c) { c.servers = {"nats://127.0.0.1:65536"}; }, "port");
  refused([](ClusterConfig& c) { c.servers = {"nats://127.0.0.1:42x"}; }, "port");
  refused([](ClusterConfig& c) { c.servers = {"nats://a b:4222"}; }, "host");
  refused([](ClusterConfig& c) { c.servers = {"nats://[::g]:4222"}; }, "IPv6");
  refused([](ClusterConfig& c) { c.prefix = ""; }, "prefix");
  refused([](ClusterConfig& c) { c.prefix = "fog.bot"; }, "prefix");
  refused([](ClusterConfig& c) { c.replicas = 0; }, "replicas");
  refused([](ClusterConfig& c) { c.replicas = 6; }, "replicas");
  refused([](ClusterConfig& c) { c.reconnect_wait_ms = 0; }, "reconnect_wait_ms");
  refused([](ClusterConfig& c) { c.reconnect_buffer_bytes = 1; }, "reconnect_buffer_bytes");
  refused([](ClusterConfig& c) { c.kv_timeout_ms = 10; }, "kv_timeout_ms");
  refused([](ClusterConfig& c) { c.publish_queue = 0; }, "publish_queue");
  refused([](ClusterConfig& c) { c.inbound_queue = 0; }, "inbound_queue");
  refused([](ClusterConfig& c) { c.kv_queue = 0; }, "kv_queue");
  refused([](ClusterConfig& c) { c.node_ping_period_us = 0; }, "node_ping_period_us");
  refused([](ClusterConfig& c) { c.health_period_us = 0; }, "health_period_us");
  refused([](ClusterConfig& c) { c.health_stale_us = c.health_period_us; }, "health_stale_us");
  refused([](ClusterConfig& c) { c.remote_operator_timeout_us = 0; }, "remote_operator_timeout_us");
  refused([](ClusterConfig& c) { c.checkpoint_fresh_us = 0; }, "checkpoint_fresh_us");
}

TEST(ClusterConfig, SplitsAServerListAndRefusesEmptyParts) {
  EXPECT_EQ(split_server_list("nats://a:1,nats://b:2"), (std::vector<std::string>{"nats://a:1", "nats://b:2"}));
  EXPECT_EQ(split_server_list("nats://a:1"), (std::vector<std::string>{"nats://a:1"}));
  EXPECT_THROW(split_server_list(""), std::invalid_argument);
  EXPECT_THROW(split_server_list("nats://a:1,"), std::invalid_argument);
  EXPECT_THROW(split_server_list(",nats://a:1"), std::invalid_argument);
}

TEST(ClusterConfig, NamesSubjectsBucketsAndKeys) {
  EXPECT_EQ(robot_down_subject("fogbot", 10), "fogbot.robot.10.down");
  EXPECT_EQ(robot_up_subject("fogbot", 10), "fogbot.robot.10.up");
  EXPECT_EQ(node_subject("fogbot", 2), "fogbot.node.2");
  EXPECT_EQ(health_subject("fogbot", 2), "fogbot.health.2");
  EXPECT_EQ(health_wildcard("fogbot"), "fogbot.health.*");
  EXPECT_EQ(attach_bucket("fogbot"), "fogbot_attach");
  EXPECT_EQ(pickup_bucket("fogbot"), "fogbot_pickup");
  EXPECT_EQ(robot_key(10), "r10");
  EXPECT_EQ(robot_of_key("r10"), 10u);
  EXPECT_EQ(robot_of_key("r4294967295"), 4294967295u);
  for (const char* bad : {"", "r", "10", "r0", "r010", "r10x", "x10", "r4294967296", "r-1"}) {
    EXPECT_EQ(robot_of_key(bad), 0u) << bad;
  }
}

}  // namespace
}  // namespace fogbot::server::cluster
