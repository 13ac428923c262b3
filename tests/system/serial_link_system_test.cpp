// The serial balancer link through the real programs over pseudo-terminals: fogbot-serial-emulator
// (the firmware library and the simulated robot) behind a pty, fogbot-edge --balancer serial on its
// slave, fogbot-server and an in-test operator.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <filesystem>
#include <thread>

#include "tests/system/system_support.hpp"

namespace fogbot::systest {
namespace {

/// fogbot-serial-emulator with its pty linked at `link`, started and waited for.
struct Emulator {
  std::string link, report;
  std::unique_ptr<scenario::ChildProcess> process;
  Emulator(System& sys, std::vector<std::string> extra = {})
      : link(sys.keys.path("ttyFOGBOT")), report(sys.keys.path("emulator.json")) {
    std::vector<std::string> args{"--link", link, "--scene", "empty", "--report", report};
    args.insert(args.end(), extra.begin(), extra.end());
    process = std::make_unique<scenario::ChildProcess>(
        scenario::SpawnSpec{"emulator", bin("fogbot-serial-emulator"), args, sys.keys.path("emulator.log")});
    const auto end = std::chrono::steady_clock::now() + 10s;
    while (!fs::exists(link) && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(10ms);
  }
  nlohmann::json stop() {
    process->terminate(5000ms);
    return read_json(report);
  }
};

std::string file_text(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

bool has_event(const TestOperator& op, const std::string& text) {
  for (const auto& e : op.events()) {
    if (e.text == text) return true;
  }
  return false;
}

/// fogbot-server, fogbot-serial-emulator, fogbot-edge on the emulator's pty, and an operator.
struct SerialSystem {
  System sys;
  Emulator emulator;
  TestOperator op;
  explicit SerialSystem(const std::string& name, std::vector<std::string> emulator_args = {})
      : sys(name), emulator(sys, std::move(emulator_args)), op(sys.keys.op, sys.server_addr, 100) {
    sys.start_server();
    sys.start_edge("empty", {"--balancer", "serial", "--device", emulator.link});
  }
  /// The operator registered and in sync, telemetry flowing, then driving at 0.3 m/s until the
  /// robot's own speed, back over the serial link, shows it.
  [[nodiscard]] ::testing::AssertionResult driving() {
    if (!fs::exists(emulator.link)) return ::testing::AssertionFailure() << file_text(sys.keys.path("emulator.log"));
    if (!op.run_until([&] { return op.accepted() && op.synced() && op.telemetry_count() > 5; }, 10s)) {
      return ::testing::AssertionFailure() << "no session: " << sys.logs();
    }
    op.hold(0.3F, 0.0F);
    if (!op.run_until([&] { return op.telemetry()->linear_mps > 0.2F; }, 5s)) {
      return ::testing::AssertionFailure() << "not moving: " << sys.logs();
    }
    return ::testing::AssertionSuccess();
  }
};

TEST(SerialLinkSystem, DrivesStopsAndTheControllerRestsWhenTheEdgeIsKilled) {
  SerialSystem rig("serial-drive");
  System& sys = rig.sys;
  Emulator& emulator = rig.emulator;
  TestOperator& op = rig.op;
  // The robot's speed comes back over the serial link as state frames and up to the operator.
  ASSERT_TRUE(rig.driving());
  op.explicit_stop();
  ASSERT_TRUE(op.run_until([&] { return std::abs(op.telemetry()->linear_mps) < 0.05F; }, 3s));
  op.hold(0.3F, 0.0F);
  ASSERT_TRUE(op.run_until([&] { return op.telemetry()->linear_mps > 0.2F; }, 5s));
  // kill -9 the edge while driving: the library's command lifetime brings the robot to rest, balancing.
  sys.edge->send_signal(SIGKILL);
  sys.edge->wait_for(2000ms);
  op.run_for(3s);
  const auto report = emulator.stop();
  ASSERT_TRUE(report.is_object()) << file_text(sys.keys.path("emulator.log"));
  EXPECT_FALSE(report["fell"].get<bool>()) << report.dump(2);
  EXPECT_EQ(report["lifetime_expiries"].get<int>(), 1) << report.dump(2);
  EXPECT_LT(std::abs(report["speed_at_exit_mps"].get<double>()), 0.05) << report.dump(2);
  EXPECT_GT(report["commands"].get<int>(), 500) << report.dump(2);  // 200 Hz for over 2.5 s
  EXPECT_EQ(report["received"]["crc_errors"].get<int>(), 0) << report.dump(2);
  EXPECT_EQ(report["received"]["framing_errors"].get<int>(), 0) << report.dump(2);
}

TEST(SerialLinkSystem, UnplugAndReplugReportTheLinkDownAndRecover) {
  SerialSystem rig("serial-unplug");
  System& sys = rig.sys;
  Emulator& emulator = rig.emulator;
  TestOperator& op = rig.op;
  ASSERT_TRUE(rig.driving());
  // The cable is pulled while driving: the edge's telemetry says the link is lost, with the reason.
  emulator.process->send_signal(SIGUSR1);
  ASSERT_TRUE(op.run_until([&] { return op.telemetry()->liveness_state == protocol::LivenessState::link_lost; }, 3s))
      << sys.logs();
  EXPECT_TRUE(op.run_until([&] { return has_event(op, "balancer link down"); }, 2s));
  op.run_for(1s);  // the controller's lifetime (200 ms) and the edge's own ramp bring it to rest
  // Back in: the edge reopens the device and the operator, still driving, moves the robot again.
  emulator.process->send_signal(SIGUSR1);
  ASSERT_TRUE(op.run_until([&] { return op.telemetry()->liveness_state == protocol::LivenessState::active; }, 3s))
      << sys.logs();
  EXPECT_TRUE(has_event(op, "balancer link up"));
  ASSERT_TRUE(op.run_until([&] { return op.telemetry()->linear_mps > 0.2F; }, 5s)) << sys.logs();
  op.explicit_stop();
  op.run_for(500ms);
  const auto edge = sys.stop_edge();
  const auto report = emulator.stop();
  ASSERT_TRUE(edge.is_object()) << sys.logs();
  const auto& link = edge["balancer_link"];
  EXPECT_EQ(link["closes"].get<int>(), 1) << link.dump(2);
  EXPECT_EQ(link["reopens"].get<int>(), 1) << link.dump(2);
  EXPECT_GE(link["reopen_attempts"].get<int>(), 1) << link.dump(2);
  EXPECT_FALSE(edge["fell"].get<bool>());
  EXPECT_EQ(report["unplugs"].get<int>(), 2) << report.dump(2);  // the pull, and the exit
  EXPECT_GE(report["lifetime_expiries"].get<int>(), 1) << report.dump(2);
  EXPECT_FALSE(report["fell"].get<bool>()) << report.dump(2);
  const std::string log = file_text(sys.keys.path("edge.log"));
  EXPECT_NE(log.find("closed (end of file)"), std::string::npos) << log;  // a pty that hangs up reads as end of file
  EXPECT_NE(log.find("reopened"), std::string::npos) << log;
}

TEST(SerialLinkSystem, DrivesThroughANoisyLineCountingWhatItLoses) {
  // One write in twenty each way is hit by a fault: dropped byte, flipped bit, truncation,
  // concatenation or a noise burst.
  SerialSystem rig("serial-noise", {"--faults", "0.05", "--seed", "11"});
  System& sys = rig.sys;
  Emulator& emulator = rig.emulator;
  TestOperator& op = rig.op;
  ASSERT_TRUE(rig.driving());
  // Lost frames are single ones, far from the 200 ms either side allows: the link never goes down.
  for (int i = 0; i < 30; ++i) {
    op.run_for(100ms);
    ASSERT_NE(op.telemetry()->liveness_state, protocol::LivenessState::link_lost) << sys.logs();
  }
  EXPECT_FALSE(has_event(op, "balancer link down"));
  op.explicit_stop();
  ASSERT_TRUE(op.run_until([&] { return std::abs(op.telemetry()->linear_mps) < 0.05F; }, 3s));
  const auto edge = sys.stop_edge();
  const auto report = emulator.stop();
  const auto& received = edge["balancer_link"]["received"];
  EXPECT_GT(received["crc_errors"].get<int>() + received["framing_errors"].get<int>(), 10) << received.dump(2);
  EXPECT_GT(received["drops"].get<int>(), 10) << received.dump(2);
  EXPECT_GT(received["resyncs"].get<int>(), 10) << received.dump(2);
  EXPECT_GT(report["received"]["crc_errors"].get<int>() + report["received"]["framing_errors"].get<int>(), 10)
      << report.dump(2);
  EXPECT_EQ(report["commands_rejected"].get<int>(), 0) << report.dump(2);  // nothing corrupt got past the CRC
  EXPECT_FALSE(report["fell"].get<bool>());
}

TEST(SerialLinkSystem, StartUpRefusesAMissingDeviceABadRateAndABusyDevice) {
  System sys("serial-start");
  auto edge_status = [&](const std::string& name, std::vector<std::string> args) {
    std::vector<std::string> all{"--key", sys.keys.path("keys/robot.key"), "--balancer", "serial"};
    all.insert(all.end(), args.begin(), args.end());
    scenario::ChildProcess edge({name, bin("fogbot-edge"), all, sys.keys.path(name + ".log")});
    const auto status = edge.wait_for(5000ms);
    return std::make_pair(status ? status->code : -1, file_text(sys.keys.path(name + ".log")));
  };
  const auto [missing, missing_log] = edge_status("missing", {"--device", sys.keys.path("ttyNONE")});
  EXPECT_EQ(missing, 2);
  EXPECT_NE(missing_log.find("ttyNONE: no such device"), std::string::npos) << missing_log;
  Emulator emulator(sys);
  const auto [slow, slow_log] = edge_status("slow", {"--device", emulator.link, "--baud", "115200"});
  EXPECT_EQ(slow, 2);
  EXPECT_NE(slow_log.find("--baud 115200: too slow for the link"), std::string::npos) << slow_log;
  const auto [odd, odd_log] = edge_status("odd", {"--device", emulator.link, "--baud", "12345"});
  EXPECT_EQ(odd, 2);
  EXPECT_NE(odd_log.find("--baud 12345: not a supported rate"), std::string::npos) << odd_log;
  // While one edge holds the device, a second one is refused.
  sys.start_edge("empty", {"--balancer", "serial", "--device", emulator.link});
  const auto end = std::chrono::steady_clock::now() + 5s;
  while (file_text(sys.keys.path("edge.log")).find("balancer on") == std::string::npos &&
         std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(10ms);
  }
  const auto [busy, busy_log] = edge_status("busy", {"--device", emulator.link});
  EXPECT_EQ(busy, 2);
  EXPECT_NE(busy_log.find("in use by another process"), std::string::npos) << busy_log;
  sys.stop_edge();
  emulator.stop();
}

}  // namespace
}  // namespace fogbot::systest
