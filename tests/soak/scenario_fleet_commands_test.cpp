// The fleet's command lines: nats-server's cluster configuration (checked by nats-server itself when
// it is installed) and fogbot-server's relay-node flags.
#include "scenario/fleet_commands.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "scenario/process.hpp"

namespace fogbot::scenario {
namespace {

namespace fs = std::filesystem;

constexpr std::array<std::uint16_t, 3> kClients{14221, 14222, 14223};
constexpr std::array<std::uint16_t, 3> kRoutes{14231, 14232, 14233};

TEST(FleetCommands, EachNatsServerListensOnItsPortsAndRoutesToAll) {
  const std::string conf = nats_server_config(1, kClients, kRoutes, "/var/lib/fogbot/nats-2");
  EXPECT_NE(conf.find("server_name: n2\n"), std::string::npos) << conf;
  EXPECT_NE(conf.find("listen: 127.0.0.1:14222\n"), std::string::npos) << conf;
  EXPECT_NE(conf.find("  listen: 127.0.0.1:14232\n"), std::string::npos) << conf;  // its route port
  for (const char* route : {"nats-route://127.0.0.1:14231", "nats-route://127.0.0.1:14232",
                            "nats-route://127.0.0.1:14233"}) {
    EXPECT_NE(conf.find(route), std::string::npos) << route;
  }
  EXPECT_NE(conf.find("store_dir: \"/var/lib/fogbot/nats-2\""), std::string::npos) << conf;
  EXPECT_NE(conf.find("name: fogbot"), std::string::npos);  // one cluster name for all three
  EXPECT_EQ(nats_server_args("/tmp/n2.conf"), (std::vector<std::string>{"-c", "/tmp/n2.conf"}));
}

TEST(FleetCommands, TheRelayNodeFlags) {
  EXPECT_EQ(nats_urls(kClients), "nats://127.0.0.1:14221,nats://127.0.0.1:14222,nats://127.0.0.1:14223");
  EXPECT_EQ(relay_node_args(2, 47101, "/etc/fogbot/keys", nats_urls(kClients), 3),
            (std::vector<std::string>{"--listen", "127.0.0.1:47101", "--server-id", "2", "--keys", "/etc/fogbot/keys",
                                      "--cluster", "nats://127.0.0.1:14221,nats://127.0.0.1:14222,nats://127.0.0.1:14223",
                                      "--cluster-replicas", "3"}));
}

TEST(FleetCommands, TheClusterIsReadyOnceItHasAJetStreamLeader) {
  EXPECT_TRUE(nats_cluster_ready_line("[22004] 2026/12/17 17:57:17.122429 [INF] Self is new JetStream cluster metadata leader"));
  EXPECT_TRUE(nats_cluster_ready_line("[22005] [INF] JetStream cluster new metadata leader: n2/fogbot"));
  EXPECT_FALSE(nats_cluster_ready_line("[22005] [INF] Server is ready"));
}

TEST(FleetCommands, NatsServerAcceptsTheConfiguration) {
  std::string nats;
  for (const char* candidate : {"/usr/sbin/nats-server", "/usr/bin/nats-server", "/usr/local/bin/nats-server"}) {
    if (access(candidate, X_OK) == 0) nats = candidate;
  }
  if (nats.empty()) GTEST_SKIP() << "nats-server is not installed";
  const fs::path dir = fs::temp_directory_path() / ("fogbot-fleet-commands-" + std::to_string(getpid()));
  fs::create_directories(dir);
  for (std::size_t i = 0; i < kClients.size(); ++i) {
    const std::string n = std::to_string(i + 1);
    const fs::path conf = dir / std::string("n").append(n).append(".conf");
    std::ofstream(conf) << nats_server_config(i, kClients, kRoutes, dir / std::string("store-").append(n));
    // -t: test the configuration and exit.
    std::vector<std::string> args = nats_server_args(conf);
    args.insert(args.begin(), "-t");
    ChildProcess check(SpawnSpec{"nats-check", nats, args, (dir / "check.log").string()});
    const auto status = check.wait_for(std::chrono::seconds(10));
    ASSERT_TRUE(status.has_value());
    EXPECT_FALSE(status->signaled);
    EXPECT_EQ(status->code, 0) << std::ifstream(dir / "check.log").rdbuf();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fogbot::scenario
