// ServerConfig: validated once, by name, and shared out to the relay.
#include "server/server_config.hpp"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace fogbot::server {
namespace {

TEST(ServerConfig, DefaultsAreValidAndTunedToTheSimulatedRobot) {
  const ServerConfig defaults;
  EXPECT_NO_THROW(validate(defaults));
  // 600 px * 0.16 m / 0.45 m = 213.33 px at the grasp spot, 4 % of it as the size tolerance.
  EXPECT_NEAR(defaults.pickup.target_size_px, 213.333, 1e-3);
  EXPECT_NEAR(defaults.pickup.tolerance_size_px, 8.533, 1e-3);
  EXPECT_EQ(defaults.pickup.box_moved_factor, 6);
}

TEST(ServerConfig, BadValuesAreRefusedByName) {
  auto refused = [](auto mutate, const std::string& field) {
    ServerConfig c;
    mutate(c);
    try {
      validate(c);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  refused([](ServerConfig& c) { c.max_sessions = 0; }, "max_sessions");
  refused([](ServerConfig& c) { c.session_timeout_us = 50'000; }, "session_timeout_us");
  refused([](ServerConfig& c) { c.pickup_ttl_ms = 10; }, "pickup_ttl_ms");
  refused([](ServerConfig& c) { c.stop_copies = 0; }, "stop_copies");
  refused([](ServerConfig& c) { c.pickup.rate_hz = 100; }, "rate_hz");
  refused([](ServerConfig& c) { c.view_rate_hz = 0; }, "view_rate_hz");
  refused([](ServerConfig& c) { c.view_rate_hz = 31; }, "view_rate_hz");
  refused([](ServerConfig& c) { c.detector.quad_decimate = 0; }, "quad_decimate");
  refused([](ServerConfig& c) { c.policer.robot.per_s = 0; }, "robot_hz");
  refused(
      [](ServerConfig& c) {
        c.max_sessions = 200;
        c.policer.peers = 100;
      },
      "policer peers");
}

TEST(ServerConfig, ThePolicersTableHoldsTwiceTheSessionsUnlessGiven) {
  ServerConfig c;
  EXPECT_EQ(policer_config(c).peers, 4096U);
  c.max_sessions = 5000;
  EXPECT_NO_THROW(validate(c));
  EXPECT_EQ(policer_config(c).peers, 10'000U);
  c.policer.peers = 6000;
  EXPECT_EQ(policer_config(c).peers, 6000U);
}

TEST(ServerConfig, TheRelaysShareCarriesEveryField) {
  ServerConfig c;
  c.max_sessions = 7;
  c.session_timeout_us = 1'500'000;
  c.ping_period_us = 100'000;
  c.pickup_ttl_ms = 450;
  c.stop_copies = 5;
  c.pickup.lambda_per_s = 0.9;
  c.camera.fx_px = 610;
  const RelayConfig r = relay_config(c);
  EXPECT_EQ(r.max_sessions, 7u);
  EXPECT_EQ(r.session_timeout_us, 1'500'000);
  EXPECT_EQ(r.ping_period_us, 100'000);
  EXPECT_EQ(r.pickup.pickup_ttl_ms, 450);
  EXPECT_EQ(r.pickup.stop_copies, 5);
  EXPECT_EQ(r.pickup.controller.lambda_per_s, 0.9);
  EXPECT_EQ(r.pickup.camera.fx_px, 610);
}

}  // namespace
}  // namespace fogbot::server

namespace fogbot::server {
namespace {

TEST(ServerConfig, AClusterConfigurationPutsTheRelayInClusterModeAndIsValidatedToo) {
  ServerConfig c;
  EXPECT_FALSE(relay_config(c).cluster);
  c.cluster = cluster::ClusterConfig{};
  c.cluster->servers = {"nats://127.0.0.1:4222"};
  EXPECT_TRUE(relay_config(c).cluster);
  EXPECT_NO_THROW(validate(c));
  c.cluster->replicas = 0;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::server
