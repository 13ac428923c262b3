// The automatic pickup judged through the real programs: fogbot-server (detection + IBVS) and
// fogbot-edge with the simulated robot, a static box 2 m ahead, started by an in-test operator.
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "scenario/report.hpp"
#include "tests/system/system_support.hpp"

namespace fogbot::systest {
namespace {

constexpr auto kPhaseDone = protocol::PickupPhase::done;
constexpr auto kPhaseFailed = protocol::PickupPhase::failed;

// Whether the edge's report shows a successful pickup, judged as a scenario judges it: the box held
// clear of every support for 2 s after the start (scenario/report.cpp).
bool pickup_succeeded(const nlohmann::json& edge) {
  scenario::TrialResult trial;
  scenario::absorb_edge_report(trial, edge, "edge");
  return trial.pickup_succeeded;
}

// Waits for detections at the operator, starts a pickup of any tag, waits up to 60 s for its end
// and 3 s more (the box must stay held clear for 2 s). False, with the reason reported, when no
// detections came or the pickup did not end.
bool pickup_ends(System& sys, TestOperator& op) {
  if (!op.run_until([&] { return op.accepted() && op.synced() && op.detections() > 3; }, 15s)) {
    ADD_FAILURE() << "no detections reached the operator\n" << sys.logs();
    return false;
  }
  op.send(protocol::Mode{protocol::ModeKind::start_pickup, -1, 1});
  // The paper needs 46 s for this; we expect well under 60 s even on a loaded machine.
  const bool ended = op.run_until(
      [&] { return op.pickup() && (op.pickup()->phase == kPhaseDone || op.pickup()->phase == kPhaseFailed); }, 60s);
  op.run_for(3s);
  if (!ended) {
    ADD_FAILURE() << "pickup did not end; last reason: " << (op.pickup() ? op.pickup()->reason : "none") << "\n"
                  << sys.logs();
  }
  return ended;
}

TEST(PickupSystem, StaticBoxTwoMetresAheadIsPickedUp) {
  System sys("pickup");
  sys.start_server({"--trace", sys.keys.path("server.trace.jsonl")});
  sys.start_edge("static", {"--trace", sys.keys.path("edge.trace.jsonl")});
  TestOperator op(sys.keys.op, sys.server_addr, 100);
  const bool ended = pickup_ends(sys, op);
  // The outcome is repeated for 2 s at the 5 Hz cloud rate, so one lost datagram cannot hide it.
  EXPECT_GE(op.final_pickup_statuses(), 8u);
  const auto edge = sys.stop_edge();
  const auto server = sys.stop_server();
  ASSERT_TRUE(ended);
  EXPECT_EQ(op.pickup()->phase, kPhaseDone) << op.pickup()->reason << "\n" << sys.logs();
  ASSERT_TRUE(edge.is_object()) << sys.logs();
  EXPECT_FALSE(edge["fell"].get<bool>());
  EXPECT_TRUE(pickup_succeeded(edge)) << edge.dump(2);
  EXPECT_GE(edge["truth"]["box_clear_max_s"].get<double>(), 2.0) << edge["truth"].dump(2);
  EXPECT_EQ(server["pickups"]["done"].get<int>(), 1) << server.dump(2);

  // The traces (docs/design.md, "Traces") tell the same story on one clock.
  const auto read_lines = [&](const char* name) {
    std::vector<nlohmann::json> out;
    std::ifstream in(sys.keys.path(name));
    for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
    return out;
  };
  const auto server_trace = read_lines("server.trace.jsonl");
  const auto edge_trace = read_lines("edge.trace.jsonl");
  ASSERT_FALSE(server_trace.empty());
  ASSERT_GT(edge_trace.size(), 100u);  // 10 a second for well over 10 s
  double first_step_s = -1, done_s = -1;
  int visible = 0;
  for (const auto& r : server_trace) {
    if (r["kind"] == "detection" && r["visible"].get<bool>()) ++visible;
    if (r["kind"] != "step") continue;
    if (first_step_s < 0) first_step_s = r["mono_s"].get<double>();
    if (r["phase"] == "done" && done_s < 0) done_s = r["mono_s"].get<double>();
  }
  EXPECT_GT(visible, 10);
  ASSERT_GT(done_s, first_step_s);
  double pickup_seen_s = -1, lifted_s = -1, last_mono = 0;
  for (const auto& r : edge_trace) {
    EXPECT_GT(r["mono_s"].get<double>(), last_mono);
    last_mono = r["mono_s"].get<double>();
    if (pickup_seen_s < 0 && r["pickup_active"].get<bool>()) pickup_seen_s = last_mono;
    if (lifted_s < 0 && r["truth"]["box_attached"].get<bool>()) lifted_s = last_mono;
  }
  // The edge hears of the pickup within a cloud period (200 ms) of the server's first step, and the
  // box is attached to the hands before the server calls the pickup done.
  EXPECT_GE(pickup_seen_s, first_step_s - 0.25);
  EXPECT_LT(pickup_seen_s, first_step_s + 1.0);
  EXPECT_GT(lifted_s, first_step_s);
  EXPECT_LT(lifted_s, done_s);
}

TEST(PickupSystem, OperatorTakesOverThenRestartsAtOnce) {
  // The operator drives during a pickup (the human takes back control), stops, and asks for a new
  // pickup right away: the server streams again without a pause, and the new pickup must still
  // move the robot and succeed (the edge lifts the cancel on the new request, fencing only the IBVS
  // commands sent before it).
  System sys("pickup-restart");
  sys.start_server();
  sys.start_edge("static");
  TestOperator op(sys.keys.op, sys.server_addr, 100);
  ASSERT_TRUE(op.run_until([&] { return op.accepted() && op.synced() && op.detections() > 3; }, 15s)) << sys.logs();
  op.send(protocol::Mode{protocol::ModeKind::start_pickup, -1, 1});
  auto speed = [&] { return op.telemetry() ? op.telemetry()->linear_mps : 0.0F; };
  ASSERT_TRUE(op.run_until([&] { return speed() > 0.15F; }, 15s)) << "the pickup never moved the robot\n" << sys.logs();
  auto cancelled = [&] {
    for (const auto& e : op.events()) {
      if (e.code == protocol::EventCode::pickup_cancelled_by_operator) return true;
    }
    return false;
  };
  op.hold(-0.2F, 0.0F);
  ASSERT_TRUE(op.run_until(cancelled, 3s)) << "driving did not cancel the pickup\n" << sys.logs();
  op.run_for(500ms);
  op.explicit_stop();
  op.run_for(100ms);
  op.send(protocol::Mode{protocol::ModeKind::start_pickup, -1, 2});
  const bool ended = op.run_until(
      [&] { return op.pickup() && (op.pickup()->phase == kPhaseDone || op.pickup()->phase == kPhaseFailed); }, 60s);
  op.run_for(3s);
  const auto edge = sys.stop_edge();
  const auto server = sys.stop_server();
  ASSERT_TRUE(ended) << "the restarted pickup did not end; last reason: "
                     << (op.pickup() ? op.pickup()->reason : "none") << "\n" << sys.logs();
  EXPECT_EQ(op.pickup()->phase, kPhaseDone) << op.pickup()->reason << "\n" << sys.logs();
  ASSERT_TRUE(edge.is_object()) << sys.logs();
  EXPECT_FALSE(edge["fell"].get<bool>());
  EXPECT_TRUE(pickup_succeeded(edge)) << edge.dump(2);
  EXPECT_EQ(server["pickups"]["started"].get<int>(), 2) << server.dump(2);
  EXPECT_EQ(server["pickups"]["done"].get<int>(), 1) << server.dump(2);
}

// The same pickup seen through the realistic camera (docs/camera.md, "Realism": noise, motion blur
// from the robot's own motion, lighting and auto exposure, a webcam's lens, tag-like clutter): the
// edge tells the server the distorting model, the server undistorts and servos on the pinhole one.
TEST(PickupSystem, StaticBoxIsPickedUpThroughTheRealisticCamera) {
  System sys("pickup-real");
  sys.start_server();
  sys.start_edge("static", {"--camera-realism", "real"});
  TestOperator op(sys.keys.op, sys.server_addr, 100);
  const bool ended = pickup_ends(sys, op);
  const auto edge = sys.stop_edge();
  const auto server = sys.stop_server();
  ASSERT_TRUE(ended);
  EXPECT_EQ(op.pickup()->phase, kPhaseDone) << op.pickup()->reason << "\n" << sys.logs();
  ASSERT_TRUE(edge.is_object()) << sys.logs();
  EXPECT_TRUE(pickup_succeeded(edge)) << edge.dump(2);
  EXPECT_EQ(edge["camera_info"]["acknowledged"], true);
  ASSERT_TRUE(server.is_object());
  EXPECT_NE(server["vision"]["robot_cameras"]["100"].get<std::string>().find("k1 -0.2"), std::string::npos)
      << server["vision"].dump(2);
}

}  // namespace
}  // namespace fogbot::systest
