// The automatic pickup judged through the real programs: fogbot-server (detection + IBVS) and
// fogbot-edge with the simulated robot, a static box 2 m ahead, started by an in-test operator.
#include <cmath>
#include <fstream>
#include <functional>
#include <set>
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

// Two tagged boxes in view ("two_boxes" scene, sim/lowlevel/scenes.hpp): the box that can be lifted,
// tag 0, 2.2 m ahead and 0.35 m right, and a fixed one, tag 1, nearer (1.6 m ahead, 0.55 m left) and
// so larger in the image. Runs a pickup started with `tag_id`, polling its statuses; returns the tag
// ids its statuses named (>= 0) and stops once `until` holds or 60 s have passed.
std::set<int> run_two_box_pickup(System& sys, TestOperator& op, std::int32_t tag_id,
                                 const std::function<bool()>& until) {
  std::set<int> tags;
  if (!op.run_until([&] { return op.accepted() && op.synced() && op.detections() > 3; }, 15s)) {
    ADD_FAILURE() << "no detections reached the operator\n" << sys.logs();
    return tags;
  }
  // Both tags are in the camera's view before the pickup starts.
  const auto seen = [&](int id) {
    for (const auto& d : op.detection_log()) {
      for (std::size_t i = 0; i < d.count; ++i) {
        if (d.tags[i].id == id) return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(op.run_until([&] { return seen(0) && seen(1); }, 5s)) << "both tags were not in view";
  op.send(protocol::Mode{protocol::ModeKind::start_pickup, tag_id, 1});
  const bool ended = op.run_until(
      [&] {
        if (op.pickup() && op.pickup()->pickup_id == 1 && op.pickup()->tag_id >= 0) tags.insert(op.pickup()->tag_id);
        return until();
      },
      60s);
  if (!ended) {
    ADD_FAILURE() << "the pickup did not get there; last reason: " << (op.pickup() ? op.pickup()->reason : "none")
                  << "\n" << sys.logs();
  }
  return tags;
}

TEST(PickupSystem, TheNamedTagIsPickedUpWhenALargerOneIsInView) {
  // `pickup start 0`: the server servoes on tag 0 only, though tag 1 is nearer; the simulator's
  // truth says the box with tag 0 was lifted and held clear (the fixed box cannot be).
  System sys("pickup-named");
  sys.start_server();
  sys.start_edge("two_boxes");
  TestOperator op(sys.keys.op, sys.server_addr, 100);
  const auto ended = [&] {
    return op.pickup() && op.pickup()->pickup_id == 1 &&
           (op.pickup()->phase == kPhaseDone || op.pickup()->phase == kPhaseFailed);
  };
  const std::set<int> tags = run_two_box_pickup(sys, op, 0, ended);
  op.run_for(3s);  // the box must stay held clear for 2 s
  const auto edge = sys.stop_edge();
  sys.stop_server();
  ASSERT_TRUE(op.pickup().has_value());
  EXPECT_EQ(op.pickup()->phase, kPhaseDone) << op.pickup()->reason << "\n" << sys.logs();
  EXPECT_EQ(tags, std::set<int>{0});  // every status named tag 0, from the start
  ASSERT_TRUE(edge.is_object()) << sys.logs();
  EXPECT_FALSE(edge["fell"].get<bool>());
  EXPECT_TRUE(pickup_succeeded(edge)) << edge.dump(2);
  EXPECT_TRUE(edge["truth"].contains("second_box_x_m")) << edge["truth"].dump(2);
}

TEST(PickupSystem, WithoutANameTheLargestTagInViewIsTakenAndKept) {
  // `pickup start`: the documented rule takes the largest tag in view at the first sighting, tag 1
  // (the nearer box), and keeps it. Judged by the simulator's truth once the controller is aligning
  // the height (phase 2, the robot at its grasp distance): the robot stands in front of the fixed
  // box, facing it, and far from the other one.
  System sys("pickup-largest");
  sys.start_server();
  sys.start_edge("two_boxes");
  TestOperator op(sys.keys.op, sys.server_addr, 100);
  const auto aligning = [&] {
    return op.pickup() && op.pickup()->pickup_id == 1 &&
           (op.pickup()->phase == protocol::PickupPhase::align_height ||
            op.pickup()->phase == protocol::PickupPhase::grasp || op.pickup()->phase == kPhaseDone ||
            op.pickup()->phase == kPhaseFailed);
  };
  const std::set<int> tags = run_two_box_pickup(sys, op, -1, aligning);
  ASSERT_TRUE(op.pickup().has_value());
  const auto phase = op.pickup()->phase;
  // Cancel before the arms reach for a box that cannot be lifted, and let the robot come to rest.
  op.send(protocol::Mode{protocol::ModeKind::cancel_pickup, -1, 2});
  op.run_for(2s);
  const auto edge = sys.stop_edge();
  sys.stop_server();
  EXPECT_EQ(tags, std::set<int>{1}) << "the pickup did not keep to the largest tag, 1";
  EXPECT_TRUE(phase == protocol::PickupPhase::align_height || phase == protocol::PickupPhase::grasp)
      << protocol::to_string(phase) << ": " << op.pickup()->reason;
  ASSERT_TRUE(edge.is_object()) << sys.logs();
  EXPECT_FALSE(edge["fell"].get<bool>());
  const auto& truth = edge["truth"];
  ASSERT_TRUE(truth.contains("second_box_x_m")) << truth.dump(2);
  const double x = truth["robot_x_m"].get<double>(), y = truth["robot_y_m"].get<double>();
  // From 1.69 m at the start the robot came within 0.8 m of the fixed box's centre (the grasp
  // standoff is 0.70 m; the IBVS approach comes along the line of sight, not the tag's normal), it
  // faces that box within 20 degrees, and it is over 1 m from the liftable one.
  const double fixed_dx = truth["second_box_x_m"].get<double>() - x;
  const double fixed_dy = truth["second_box_y_m"].get<double>() - y;
  const double to_liftable = std::hypot(truth["box_x_m"].get<double>() - x, truth["box_y_m"].get<double>() - y);
  EXPECT_LT(std::hypot(fixed_dx, fixed_dy), 0.8) << truth.dump(2);
  const double facing_error = std::remainder(std::atan2(fixed_dy, fixed_dx) - truth["robot_yaw_rad"].get<double>(),
                                             2.0 * M_PI);
  EXPECT_LT(std::abs(facing_error), 20.0 * M_PI / 180.0) << truth.dump(2);
  EXPECT_GT(to_liftable, 1.0) << truth.dump(2);
  EXPECT_FALSE(pickup_succeeded(edge));  // the liftable box was never lifted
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
