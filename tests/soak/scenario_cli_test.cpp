// fogbot-scenario's command line: every flag, its default, --help, and usage errors naming the flag.
#include "scenario/cli.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace fogbot::scenario {
namespace {

struct Parsed {
  ParsedCli cli;
  std::string out, err;
};

Parsed parse(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  Parsed p{parse_cli(args, out, err), "", ""};
  p.out = out.str();
  p.err = err.str();
  return p;
}

TEST(Cli, TheDefaultsAreTheHarnessConfigsAndTheWorkDirIsANewTempFolder) {
  const auto p = parse({});
  ASSERT_FALSE(p.cli.exit_status.has_value()) << p.err;
  const HarnessConfig& h = p.cli.options.harness;
  const HarnessConfig defaults;
  EXPECT_EQ(h.kind, Kind::static_pickup);
  EXPECT_EQ(h.profile_spec, "lan");
  EXPECT_EQ(h.trials, 1);
  EXPECT_EQ(h.first_trial, 0);
  EXPECT_EQ(h.jobs, 1);
  EXPECT_EQ(h.seed, 1u);
  EXPECT_EQ(h.bin_dir, "build/bin");
  EXPECT_EQ(h.base_port, 24200);
  EXPECT_EQ(h.timeout_s, 0);
  EXPECT_EQ(h.time_scale, 1.0);
  EXPECT_EQ(h.grace_s, 5.0);
  EXPECT_EQ(h.pickup_timeout_s, 60);
  EXPECT_EQ(h.memory.warmup_s, 5.0);
  EXPECT_TRUE(h.verbose);
  EXPECT_FALSE(h.trace);
  EXPECT_EQ(h.server_worker_priority, "normal");
  EXPECT_EQ(h.camera_realism, "clean");
  EXPECT_EQ(h.criteria.stop_bound_ms, defaults.criteria.stop_bound_ms);
  EXPECT_EQ(h.criteria.default_stop_bound_ms, 1000);
  EXPECT_NE(h.work_dir.find("fogbot-scenario-"), std::string::npos) << h.work_dir;
  EXPECT_FALSE(p.cli.options.report_path.has_value());
  EXPECT_FALSE(p.cli.options.table_path.has_value());
}

TEST(Cli, EveryFlagReachesTheConfiguration) {
  const auto p = parse({"--scenario", "faults", "--profile", "delay=20,loss=1", "--trials", "8", "--jobs", "2",
                        "--seed", "11", "--first-trial", "3", "--bin-dir", "/opt/fogbot", "--work-dir", "/tmp/w",
                        "--base-port", "24500", "--timeout-s", "200", "--pickup-timeout-s", "90", "--stop-bound-ms",
                        "explicit=300,*=900", "--grace-s", "2", "--time-scale", "0.5", "--memory-warmup-s", "8",
                        "--report", "r.json", "--table", "t.txt", "--quiet", "--trace", "--server-worker-priority",
                        "low", "--camera-realism", "real"});
  ASSERT_FALSE(p.cli.exit_status.has_value()) << p.err;
  const HarnessConfig& h = p.cli.options.harness;
  EXPECT_EQ(h.kind, Kind::faults);
  EXPECT_EQ(h.profile_spec, "delay=20,loss=1");
  EXPECT_EQ(h.trials, 8);
  EXPECT_EQ(h.jobs, 2);
  EXPECT_EQ(h.seed, 11u);
  EXPECT_EQ(h.first_trial, 3);
  EXPECT_EQ(h.bin_dir, "/opt/fogbot");
  EXPECT_EQ(h.work_dir, "/tmp/w");
  EXPECT_EQ(h.base_port, 24500);
  EXPECT_EQ(h.timeout_s, 200);
  EXPECT_EQ(h.pickup_timeout_s, 90);
  // Added to the default bounds: explicit is new, window_pickup and link_lost stay.
  EXPECT_EQ(h.criteria.stop_bound_ms.at("explicit"), 300);
  EXPECT_EQ(h.criteria.stop_bound_ms.at("window_pickup"), 2000);
  EXPECT_EQ(h.criteria.default_stop_bound_ms, 900);
  EXPECT_EQ(h.grace_s, 2);
  EXPECT_EQ(h.time_scale, 0.5);
  EXPECT_EQ(h.memory.warmup_s, 8);
  EXPECT_EQ(p.cli.options.report_path, "r.json");
  EXPECT_EQ(p.cli.options.table_path, "t.txt");
  EXPECT_FALSE(h.verbose);
  EXPECT_TRUE(h.trace);
  EXPECT_EQ(h.server_worker_priority, "low");
  EXPECT_EQ(h.camera_realism, "real");
}

TEST(Cli, TheFailoverScenarioTakesItsVariantAndNatsServer) {
  auto p = parse({"--scenario", "failover", "--failover-variant", "partition", "--nats-server", "/opt/nats/bin/nats-server"});
  ASSERT_FALSE(p.cli.exit_status.has_value()) << p.err;
  EXPECT_EQ(p.cli.options.harness.kind, Kind::failover);
  EXPECT_EQ(p.cli.options.harness.failover_variant, FailoverVariant::partition);
  EXPECT_EQ(p.cli.options.harness.nats_server, "/opt/nats/bin/nats-server");
  // By default the variants take turns by trial index, and nats-server comes from PATH.
  p = parse({"--scenario", "failover"});
  ASSERT_FALSE(p.cli.exit_status.has_value()) << p.err;
  EXPECT_FALSE(p.cli.options.harness.failover_variant.has_value());
  EXPECT_EQ(p.cli.options.harness.nats_server, "nats-server");
  EXPECT_EQ(failover_variant(p.cli.options.harness, 4), FailoverVariant::pickup);
}

TEST(Cli, HelpListsEveryFlagAndExitsZero) {
  const auto p = parse({"--help"});
  ASSERT_EQ(p.cli.exit_status, 0);
  for (const char* flag : {"--scenario", "--profile", "--trials", "--jobs", "--seed", "--first-trial", "--bin-dir",
                           "--work-dir", "--base-port", "--timeout-s", "--pickup-timeout-s", "--stop-bound-ms",
                           "--grace-s", "--time-scale", "--memory-warmup-s", "--report", "--table", "--quiet",
                           "--trace", "--server-worker-priority", "--camera-realism", "--failover-variant",
                           "--nats-server", "Exit status"}) {
    EXPECT_NE(p.out.find(flag), std::string::npos) << flag;
  }
  EXPECT_NE(p.out.find("link_lost=1500,window_pickup=2000,*=1000"), std::string::npos);  // the default bounds
}

TEST(Cli, ABadFlagOrValueExitsTwoNamingTheFlag) {
  for (const auto& [args, named] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--bogus"}, "--bogus"},
           {{"--scenario", "dance"}, "--scenario"},
           {{"--trials", "x"}, "--trials"},
           {{"--trials"}, "--trials"},
           {{"--base-port", "70000"}, "--base-port"},
           {{"--seed", "-3"}, "--seed"},
           {{"--jobs", "2", "--jobs", "3"}, "--jobs"},
           {{"--profile", "lte-worst"}, "--profile"},
           {{"--stop-bound-ms", "explicit"}, "--stop-bound-ms"},
           {{"--stop-bound-ms", "explicit=0"}, "--stop-bound-ms"},
           {{"--server-worker-priority", "realtime"}, "--server-worker-priority"},
           {{"--camera-realism", "blurry"}, "--camera-realism"},
           {{"--failover-variant", "flood"}, "--failover-variant"}}) {
    const auto p = parse(args);
    ASSERT_EQ(p.cli.exit_status, 2) << named;
    EXPECT_NE(p.err.find(named), std::string::npos) << p.err;
    EXPECT_EQ(p.err.rfind("fogbot-scenario: ", 0), 0u) << p.err;
  }
}

TEST(Cli, ARunTheConfigurationRefusesExitsTwo) {
  EXPECT_EQ(run_cli({"--bogus"}), 2);
  EXPECT_EQ(run_cli({"--bin-dir", "/nonexistent"}), 2);  // no programs there
  EXPECT_EQ(run_cli({"--trials", "0", "--bin-dir", "/nonexistent"}), 2);
}

}  // namespace
}  // namespace fogbot::scenario
