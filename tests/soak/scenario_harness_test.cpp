// The trial runner end to end with fake programs: bash scripts that follow the programs' command-line
// contract (flags, --report at exit, SIGTERM handling) and send a datagram now and then through
// bash's /dev/udp. Bounded: each trial takes a few seconds with a small --time-scale.
#include "scenario/harness.hpp"

#include <gtest/gtest.h>

#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>
#include <fstream>

#include "scenario/cli.hpp"
#include "scenario/trial_folder.hpp"

namespace fogbot::scenario {
namespace {

namespace fs = std::filesystem;

const char* const kArgLoop = R"(report=""; server=""
while [ $# -gt 0 ]; do
  case "$1" in --report) report="$2"; shift;; --server) server="$2"; shift;; --out) out="$2"; shift;; esac
  shift
done
host=${server%:*}; port=${server##*:}
ping() { [ -n "$server" ] && { echo "hello" > /dev/udp/$host/$port; } 2>/dev/null; }
)";

void write_fake(const fs::path& dir, const std::string& name, const std::string& body) {
  fs::path path = dir / name;
  std::ofstream out(path);
  out << "#!/bin/bash\n" << kArgLoop << body;
  out.close();
  fs::permissions(path, fs::perms::owner_all);
}

class HarnessWithFakes : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fogbot-harness-test-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "bin");
    // Like fogbot-keygen without --force, it refuses to overwrite a key file.
    write_fake(dir_ / "bin", "fogbot-keygen", R"([ -n "$out" ] || exit 2
[ -e "$out" ] && { echo "fogbot-keygen: $out exists" >&2; exit 1; }
echo "fake key" > "$out"; chmod 600 "$out"
)");
    write_fake(dir_ / "bin", "fogbot-server", R"(finish() {
  [ -n "$FAKE_SERVER_CRASH" ] && kill -SEGV $$
  printf '{"datagrams":{"received":10,"rejected":{}}}' > "$report"; exit 0; }
trap finish TERM INT
while true; do sleep 0.2 & wait $!; done
)");
    write_fake(dir_ / "bin", "fogbot-edge", R"(finish() {
  printf '{"fell":false,"peak_lean_rad":0.05,"pickup":{"attempted":true,"succeeded":true,"time_s":1.5},'\
'"stops":{"explicit":[40,55]},"false_stops":0,%s"datagrams":{"received":10,"rejected":{"bad_magic":%s}}}' \
    "${FAKE_EDGE_RELAY:-}" "${FAKE_EDGE_REJECTS:-0}" > "$report"; exit 0; }
trap finish TERM INT
while true; do ping; sleep 0.1 & wait $!; done
)");
    write_fake(dir_ / "bin", "fogbot-console", R"(finish() {
  printf '{"expectations":{"passed":1,"failed":%s},"link":{}}' "${FAKE_CONSOLE_EXIT:-0}" > "$report"
  exit ${FAKE_CONSOLE_EXIT:-0}; }
trap finish TERM INT
for i in $(seq ${FAKE_CONSOLE_LOOPS:-5}); do ping; sleep 0.1 & wait $!; done
finish
)");
    // Logs what the harness waits for (a JetStream leader), then idles until stopped.
    write_fake(dir_ / "bin", "nats-server", R"(echo "[INF] Self is new JetStream cluster metadata leader"
trap 'exit 0' TERM INT
while true; do sleep 0.2 & wait $!; done
)");
    config_.bin_dir = (dir_ / "bin").string();
    config_.nats_server = (dir_ / "bin" / "nats-server").string();
    config_.work_dir = (dir_ / "work").string();
    config_.kind = Kind::teleop;
    config_.profile_spec = "delay=2,loss=10";
    config_.time_scale = 0.1;
    config_.grace_s = 2;
    config_.timeout_s = 20;
    config_.sample_period_s = 0.1;
    config_.base_port = static_cast<uint16_t>(20000 + getpid() % 1000 * 10);  // below the ephemeral range
    config_.verbose = false;
    unsetenv("FAKE_SERVER_CRASH");
    unsetenv("FAKE_EDGE_REJECTS");
    unsetenv("FAKE_CONSOLE_EXIT");
    unsetenv("FAKE_CONSOLE_LOOPS");
    unsetenv("FAKE_EDGE_RELAY");
  }
  void TearDown() override { fs::remove_all(dir_); }

  static bool has_failure(const TrialResult& t, const std::string& needle) {
    for (const auto& f : t.failures) {
      if (f.find(needle) != std::string::npos) return true;
    }
    return false;
  }

  fs::path dir_;
  HarnessConfig config_;
};

TEST_F(HarnessWithFakes, TeleopTrialPassesAndCountsHops) {
  validate(config_);
  auto t = run_trial(config_, 0, 0);
  EXPECT_TRUE(t.passed()) << (t.failures.empty() ? "" : t.failures.front());
  ASSERT_TRUE(t.console_exit_code.has_value());
  EXPECT_EQ(*t.console_exit_code, 0);
  EXPECT_EQ(t.stops_ms["explicit"].size(), 2u);
  // The console fake sends 5 hellos, the edge fake one every 0.1 s; 10 % loss on the way.
  EXPECT_GE(t.hops["console_to_server"].sent, 4u);
  EXPECT_GT(t.hops["edge_to_server"].sent, 3u);
  EXPECT_EQ(t.hops["edge_to_server"].sent, t.hops["edge_to_server"].delivered + t.hops["edge_to_server"].lost);
  ASSERT_EQ(t.processes.size(), 3u);  // server, edge, console
  for (const auto& p : t.processes) {
    EXPECT_TRUE(p.report_found) << p.name;
    EXPECT_FALSE(p.crashed) << p.name;
    EXPECT_GT(p.memory.peak_hwm_kib, 0) << p.name;
  }
  EXPECT_TRUE(fs::exists(fs::path(config_.work_dir) / "trial-0" / "keys" / "robot-10.key"));
  EXPECT_TRUE(fs::exists(fs::path(config_.work_dir) / "trial-0" / "console-1.script"));
}

TEST_F(HarnessWithFakes, UnexplainedRejectionsCrashesAndFailedScriptsFail) {
  setenv("FAKE_EDGE_REJECTS", "3", 1);  // no garbage was sent in teleop: 3 bad_magic are unexplained
  setenv("FAKE_SERVER_CRASH", "1", 1);  // dies by SIGSEGV when asked to stop
  setenv("FAKE_CONSOLE_EXIT", "1", 1);
  auto t = run_trial(config_, 0, 0);
  EXPECT_FALSE(t.passed());
  EXPECT_TRUE(has_failure(t, "3 unexplained bad_magic rejection(s) at edge"));
  EXPECT_TRUE(has_failure(t, "server crashed: signal 11"));
  EXPECT_TRUE(has_failure(t, "server wrote no report"));
  EXPECT_TRUE(has_failure(t, "console script failed"));
}

TEST_F(HarnessWithFakes, AFailoverTrialRunsTheFleetAndKillsTheRobotsNode) {
  config_.kind = Kind::failover;
  config_.failover_variant = FailoverVariant::drive;
  // The fake edge stays on node 1 (its report has no move after the fault): that must fail the trial.
  setenv("FAKE_EDGE_RELAY", R"("relay":{"attachments":[{"node":1,"started_mono_s":0.5}],"nodes":[{"id":1}]},)", 1);
  auto t = run_trial(config_, 0, 0);
  ASSERT_TRUE(t.failover.has_value());
  EXPECT_EQ(t.failover->variant, "drive");
  EXPECT_TRUE(t.failover->fault_mono_s.has_value());
  std::vector<std::string> seen;
  for (const auto& f : t.faults) seen.push_back(f.what);
  EXPECT_NE(std::find(seen.begin(), seen.end(), "kill_robot_node"), seen.end());
  std::vector<std::string> names;
  for (const auto& p : t.processes) names.push_back(p.name);
  for (const char* name : {"nats", "nats#2", "nats#3", "server", "server#2", "server#3", "edge", "console"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  }
  for (const auto& p : t.processes) {
    EXPECT_FALSE(p.crashed) << p.name;  // node 1's SIGKILL was ours
    // Node 1 was killed, and nats-server writes no report.
    if (p.name == "server" || p.name.rfind("nats", 0) == 0) {
      EXPECT_FALSE(p.report_expected) << p.name;
    }
  }
  const fs::path trial = fs::path(config_.work_dir) / "trial-0";
  EXPECT_TRUE(fs::exists(trial / "nats-1.conf"));
  EXPECT_TRUE(fs::exists(trial / "keys" / "node-3.key"));
  EXPECT_TRUE(t.hops.count("edge_to_node2"));
  EXPECT_TRUE(t.hops.count("node3_to_edge"));
  EXPECT_TRUE(has_failure(t, "the edge never attached to another node after the fault on node 1"));
  EXPECT_EQ(t.failures.size(), 1u) << t.failures.back();
}

TEST_F(HarnessWithFakes, FaultTimelineRunsEveryFault) {
  config_.kind = Kind::faults;
  setenv("FAKE_EDGE_REJECTS", "3", 1);  // explained now by the garbage sent at the edge's address
  auto t = run_trial(config_, 0, 0);
  std::vector<std::string> seen;
  for (const auto& f : t.faults) seen.push_back(f.what);
  for (const char* what : {"garbage", "wrong_key", "replay", "kill_server", "restart_server", "stop_edge",
                           "restart_edge", "restart_console"}) {
    EXPECT_NE(std::find(seen.begin(), seen.end(), what), seen.end()) << what;
  }
  std::vector<std::string> names;
  for (const auto& p : t.processes) names.push_back(p.name);
  EXPECT_NE(std::find(names.begin(), names.end(), "server#2"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "edge#2"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "console#2"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "intruder"), names.end());
  for (const auto& p : t.processes) {
    if (p.name == "server") {
      EXPECT_FALSE(p.crashed);  // the SIGKILL was ours
      EXPECT_FALSE(p.report_expected);
    }
  }
  EXPECT_GE(t.budgets["server"].garbage, 300u);  // direct, and through both proxies
  EXPECT_GT(t.budgets["server"].replayed, 0u);
  // The fake server never sends anything, so the recovery check after its restart must fail, and
  // nothing else may (the edge's 3 rejections are explained by the garbage aimed at it).
  EXPECT_TRUE(has_failure(t, "the edge did not reconnect to the restarted server"));
  EXPECT_TRUE(has_failure(t, "the console did not reconnect to the restarted server"));
  EXPECT_EQ(t.failures.size(), 2u) << t.failures.back();
}

TEST_F(HarnessWithFakes, CliRunsTrialsInParallelAndWritesTheReport) {
  fs::path report = dir_ / "report.json";
  int status = run_cli({"--scenario", "teleop", "--profile", "lan", "--trials", "2", "--jobs", "2", "--seed", "5",
                        "--bin-dir", config_.bin_dir, "--work-dir", config_.work_dir, "--base-port",
                        std::to_string(config_.base_port), "--time-scale", "0.1", "--grace-s", "2", "--quiet",
                        "--report", report.string()});
  EXPECT_EQ(status, 0);
  std::ifstream in(report);
  auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["passed"].get<bool>());
  EXPECT_EQ(j["trials"].size(), 2u);
  EXPECT_NE(j["trials"][0]["seed"], j["trials"][1]["seed"]);
}

TEST_F(HarnessWithFakes, ASecondRunInTheSameWorkDirReplacesItsTrialFolders) {
  // As the soak tests run: the same --work-dir twice. The second run passes only if it made new keys
  // (the keygen fake, like fogbot-keygen, refuses to overwrite a key file), and nothing of the first
  // run is left in its trial folders; a folder of a trial it does not run is left as it was.
  const std::vector<std::string> args = {"--scenario", "teleop", "--profile", "lan", "--trials", "2", "--jobs", "1",
                                         "--bin-dir", config_.bin_dir, "--work-dir", config_.work_dir, "--base-port",
                                         std::to_string(config_.base_port), "--time-scale", "0.1", "--grace-s", "2",
                                         "--quiet"};
  ASSERT_EQ(run_cli(args), 0);
  const fs::path work(config_.work_dir);
  std::ofstream(work / "trial-0" / "server-2.json") << "{}";  // as from a run with a server restart
  fs::create_directories(work / "trial-7");
  std::ofstream(work / "trial-7" / "notes.txt") << "not the harness's";
  ASSERT_EQ(run_cli(args), 0);
  for (const char* trial : {"trial-0", "trial-1"}) {
    EXPECT_TRUE(fs::exists(work / trial / "keys" / "operator-20.key")) << trial;
    EXPECT_TRUE(fs::exists(work / trial / "server.json")) << trial;
    EXPECT_TRUE(fs::exists(work / trial / kTrialFolderMark)) << trial;
  }
  EXPECT_FALSE(fs::exists(work / "trial-0" / "server-2.json"));
  EXPECT_TRUE(fs::exists(work / "trial-7" / "notes.txt"));
}

TEST_F(HarnessWithFakes, ATrialFolderTheHarnessDidNotMakeIsLeftAloneAndTheTrialFails) {
  const fs::path folder = fs::path(config_.work_dir) / "trial-0";
  fs::create_directories(folder);
  std::ofstream(folder / "precious.txt") << "a user's file";
  auto t = run_trial(config_, 0, 0);
  EXPECT_FALSE(t.passed());
  EXPECT_TRUE(has_failure(t, "harness: " + folder.string() + " exists and was not made by fogbot-scenario"));
  EXPECT_TRUE(t.processes.empty());  // nothing was started
  EXPECT_TRUE(fs::exists(folder / "precious.txt"));
}

TEST_F(HarnessWithFakes, AStopRequestEndsTheRunningTrialAndStartsNoOther) {
  // The console fake would run 5 s (50 x 0.1 s); a stop request at 1.5 s ends the trial at once,
  // with every process stopped by SIGTERM and its report read.
  setenv("FAKE_CONSOLE_LOOPS", "50", 1);
  std::thread stopper([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    request_stop();
  });
  auto start = std::chrono::steady_clock::now();
  config_.trials = 3;
  auto results = run_trials(config_);
  stopper.join();
  double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  clear_stop_request();
  ASSERT_EQ(results.size(), 1u);  // trials 1 and 2 never started
  EXPECT_TRUE(has_failure(results[0], "interrupted by a signal"));
  EXPECT_LT(took_s, 4.5);
  for (const auto& p : results[0].processes) EXPECT_TRUE(p.report_found) << p.name;
}

TEST(HarnessConfig, RejectsBadValues) {
  HarnessConfig c;
  c.work_dir = "/tmp/x";
  EXPECT_NO_THROW(validate(c, false));
  auto rejects = [&](auto mutate) {
    HarnessConfig bad = c;
    mutate(bad);
    EXPECT_THROW(validate(bad, false), std::invalid_argument);
  };
  rejects([](HarnessConfig& h) { h.trials = 0; });
  rejects([](HarnessConfig& h) { h.jobs = 0; });
  rejects([](HarnessConfig& h) { h.jobs = 100; });
  rejects([](HarnessConfig& h) { h.base_port = 65530; });
  rejects([](HarnessConfig& h) { h.server_worker_priority = "realtime"; });
  if (const auto range = ephemeral_port_range()) {
    // A trial port inside the kernel's ephemeral range could be taken by any process's socket.
    rejects([&](HarnessConfig& h) { h.base_port = static_cast<uint16_t>(range->first + 5); });
    HarnessConfig below = c;
    below.jobs = 4;
    below.base_port = static_cast<uint16_t>(range->first - 80);  // 4 slots of 20 ports
    EXPECT_NO_THROW(validate(below, false));
    below.base_port = static_cast<uint16_t>(range->first - 79);  // its last port enters the range
    EXPECT_THROW(validate(below, false), std::invalid_argument);
  }
  rejects([](HarnessConfig& h) { h.time_scale = 0; });
  rejects([](HarnessConfig& h) { h.profile_spec = "lte-worst"; });
  rejects([](HarnessConfig& h) { h.work_dir.clear(); });
  rejects([](HarnessConfig& h) { h.nats_server.clear(); });
  HarnessConfig no_programs = c;
  no_programs.bin_dir = "/nonexistent";
  EXPECT_THROW(validate(no_programs, true), std::invalid_argument);
}

TEST(HarnessConfig, TheFailoverScenarioNeedsANatsServer) {
  // The fake programs of these tests are enough for every other scenario.
  const fs::path bin = fs::temp_directory_path() / ("fogbot-harness-nats-" + std::to_string(getpid()));
  fs::create_directories(bin);
  for (const char* p : {"fogbot-keygen", "fogbot-server", "fogbot-edge", "fogbot-console"}) {
    std::ofstream(bin / p) << "#!/bin/sh\n";
    fs::permissions(bin / p, fs::perms::owner_all);
  }
  HarnessConfig c;
  c.work_dir = "/tmp/x";
  c.bin_dir = bin.string();
  c.kind = Kind::failover;
  c.nats_server = (bin / "no-nats-server").string();
  try {
    validate(c, true);
    ADD_FAILURE() << "accepted a missing NATS server";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--nats-server"), std::string::npos) << e.what();
  }
  c.nats_server = (bin / "fogbot-edge").string();  // any executable will do for the check
  EXPECT_NO_THROW(validate(c, true));
  c.kind = Kind::teleop;
  c.nats_server = (bin / "no-nats-server").string();
  EXPECT_NO_THROW(validate(c, true));  // only the failover scenario runs one
  fs::remove_all(bin);
}

TEST(TrialPorts, TheFleetTakesFourteenPortsOfItsSlot) {
  HarnessConfig c;
  c.base_port = 24000;
  const TrialPorts p = trial_ports(c, 2);  // slot 2: 24040 .. 24053
  EXPECT_EQ(p.server, 24040);
  EXPECT_EQ(p.console_proxy, 24041);
  EXPECT_EQ(p.edge_proxy, 24042);
  EXPECT_EQ(p.intruder_proxy, 24043);
  EXPECT_EQ(p.nodes, (std::array<uint16_t, 3>{24040, 24044, 24045}));
  EXPECT_EQ(p.edge_node_proxies, (std::array<uint16_t, 3>{24042, 24046, 24047}));
  EXPECT_EQ(p.nats_client, (std::array<uint16_t, 3>{24048, 24049, 24050}));
  EXPECT_EQ(p.nats_route, (std::array<uint16_t, 3>{24051, 24052, 24053}));
  EXPECT_LT(24053, 24000 + 3 * kPortsPerSlot);  // inside slot 2, below slot 3
}

TEST(TrialSeed, DiffersByIndexAndRepeats) {
  EXPECT_EQ(trial_seed(1, 0), trial_seed(1, 0));
  EXPECT_NE(trial_seed(1, 0), trial_seed(1, 1));
  EXPECT_NE(trial_seed(1, 0), trial_seed(2, 0));
  EXPECT_LT(trial_seed(~0ULL, 7), 1'000'000'000ULL);
}

}  // namespace
}  // namespace fogbot::scenario
