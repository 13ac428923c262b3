// Detection workers through the real programs (docs/fleet.md, "Detection workers"): a NATS server,
// a fogbot-server relay node with --detect-offload always, two fogbot-detector workers (the second
// started mid-stream, with no change to the node, and with detector flags unlike the node's: the
// node's settings travel in each job and the worker uses them), a scripted robot streaming rendered
// camera frames and a scripted operator who receives the detections. The detections must be those of the server's
// own pipeline on the same frames (replayed here), and a worker killed (SIGKILL) mid-stream must cost
// at most one frame, after which detection goes on. And the `auto` policy: a node whose detection
// falls behind a robot's stream offloads it, and comes back to its own detection after its hold.
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "protocol/frame_assembly.hpp"
#include "scenario/harness_config.hpp"
#include "scenario/nats_cluster.hpp"
#include "scenario/process.hpp"
#include "server/detection_mapping.hpp"
#include "server/vision/frame_pipeline.hpp"
#include "tests/server/cluster/fleet_support.hpp"
#include "tests/server/vision/vision_scene.hpp"

#ifndef FOGBOT_BIN_DIR
#error "FOGBOT_BIN_DIR must be defined"
#endif

namespace fogbot::fleettest {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

std::string tail(const std::string& path) {
  const std::string all = read_text(path);
  return "--- " + path + ":\n" + (all.size() > 3000 ? all.substr(all.size() - 3000) : all);
}

/// A program of the test, as a child process with its log and report in the key folder.
struct Program {
  std::string report, log;
  std::unique_ptr<scenario::ChildProcess> process;
  Program(const FleetKeys& keys, const std::string& name, const std::string& program, std::vector<std::string> args) {
    report = keys.path(name + ".json");
    log = keys.path(name + ".log");
    args.insert(args.end(), {"--report", report});
    process = std::make_unique<scenario::ChildProcess>(
        scenario::SpawnSpec{name, std::string(FOGBOT_BIN_DIR) + "/" + program, args, log});
  }
  nlohmann::json stop() {
    process->terminate(std::chrono::milliseconds(5000));
    return read_json(report);
  }
  bool log_has(const std::string& text) const { return read_text(log).find(text) != std::string::npos; }
  /// Waits up to `timeout` for `text` in the log; whether it came.
  bool wait_for_log(const std::string& text, std::chrono::seconds timeout = std::chrono::seconds(20)) const {
    const auto by = std::chrono::steady_clock::now() + timeout;
    while (!log_has(text) && std::chrono::steady_clock::now() < by) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return log_has(text);
  }
};

/// One nats-server of its own (JetStream, loopback ports and store folder of its own), removed after.
scenario::NatsClusterConfig one_nats_server(const std::string& name, std::uint32_t seed_salt) {
  scenario::NatsClusterConfig config;
  config.servers = 1;
  config.seed = static_cast<std::uint32_t>(::getpid()) * 13 + seed_salt;
  config.name = name;
  return config;
}

bool same_tags(const protocol::Detections& a, const protocol::Detections& b) {
  return a.frame_id == b.frame_id && a.capture_time_us == b.capture_time_us && a.width_px == b.width_px &&
         a.height_px == b.height_px && a.count == b.count && a.tags == b.tags;
}

TEST(DetectionWorkers, OffloadedDetectionsAreTheNodesOwnAndAKilledWorkerCostsAtMostAFrame) {
  FleetKeys keys("detect", 1);
  scenario::NatsCluster nats(one_nats_server("detecttest", 7));
  const unsigned short port = scenario::free_udp_port();
  // A 250 ms deadline under the 333 ms frame period: a frame lost with its worker is that frame only.
  Program node(keys, "node1", "fogbot-server",
               {"--listen", "127.0.0.1:" + std::to_string(port), "--keys", keys.path("keys"), "--server-id", "1",
                "--cluster", nats.url(0), "--no-view", "--worker-priority", "normal", "--detect-offload", "always",
                "--detect-deadline-ms", "250"});
  Program worker_a(keys, "worker1", "fogbot-detector", {"--nats", nats.url(0), "--keys", keys.path("keys"), "--worker-id", "1"});
  ASSERT_TRUE(worker_a.wait_for_log("serving")) << tail(worker_a.log);
  std::optional<Program> worker_b;  // joins mid-stream: the node is told nothing

  transport::asio::io_context io;
  const NodeAddress address{1, transport::parse_endpoint("127.0.0.1:" + std::to_string(port))};
  ScriptedRobot robot(io, keys.robot, {address}, static_cast<std::uint64_t>(transport::wall_us()));
  ScriptedOperator op(io, keys.op, address);
  auto tick = [&](std::int64_t now_us) {
    robot.tick(now_us);
    op.tick(now_us);
  };
  ASSERT_TRUE(run_until(io, tick, [&] { return robot.accepted_at_us() && op.accepted(); }, 15s)) << tail(node.log);

  // 42 frames of the vision tests' approach (6 m to 0.5 m) at 3 Hz; worker 2 starts after 8 frames,
  // worker 1 is killed after 24.
  server::vision::testing::Scene scene;
  const auto sequence = server::vision::testing::approach_sequence(42);
  std::vector<std::vector<std::uint8_t>> jpegs;
  for (const auto& placement : sequence) jpegs.push_back(server::vision::testing::encode_jpeg(scene.render(placement).gray));
  std::vector<std::int64_t> capture_us(jpegs.size());
  constexpr std::size_t kJoinAfter = 8, kKillAfter = 24;
  constexpr std::int64_t kPeriodUs = 333'333;
  const std::int64_t start_us = transport::now_us();
  for (std::size_t i = 0; i < jpegs.size(); ++i) {
    const std::int64_t due_us = start_us + static_cast<std::int64_t>(i) * kPeriodUs;
    run_until(io, tick, [&] { return transport::now_us() >= due_us; }, 5s);
    if (i == kJoinAfter) {
      worker_b.emplace(keys, "worker2", "fogbot-detector",
                       std::vector<std::string>{"--nats", nats.url(0), "--keys", keys.path("keys"), "--worker-id", "2",
                                                "--decimate", "4", "--no-roi"});
    }
    // Killed as a frame goes out: its job goes to worker 2, or to worker 1 as it dies (then lost).
    if (i == kKillAfter) worker_a.process->send_signal(SIGKILL);
    capture_us[i] = transport::now_us();
    const protocol::FrameInfo info{static_cast<std::uint32_t>(i + 1), capture_us[i], 640, 480};
    protocol::for_each_fragment(info, jpegs[i], [&](const protocol::FrameFragment& f) { robot.send_attached(f); });
  }
  const std::int64_t end_us = transport::now_us() + 1'000'000;
  run_until(io, tick, [&] { return transport::now_us() >= end_us; }, 5s);
  const nlohmann::json node_report = node.stop();
  ASSERT_TRUE(worker_b->log_has("serving")) << tail(worker_b->log);
  const nlohmann::json b_report = worker_b->stop();

  std::map<std::uint32_t, protocol::Detections> received;
  for (const protocol::Detections& d : op.detections()) received[d.frame_id] = d;
  // The node's search ran over exactly the frames it detected (a frame lost or replaced leaves the
  // search as it was), so the server's own pipeline on those frames, in order, must give the same.
  server::vision::FramePipeline local(server::vision::DetectorConfig{});
  std::size_t compared = 0, with_tag = 0;
  for (const auto& [frame_id, theirs] : received) {
    const std::size_t i = frame_id - 1;
    ASSERT_LT(i, jpegs.size());
    const auto mine = local.process(frame_id, capture_us[i], jpegs[i]);
    ASSERT_TRUE(mine.has_value());
    EXPECT_TRUE(same_tags(server::operator_detections(*mine), theirs)) << "frame " << frame_id;
    ++compared;
    with_tag += theirs.count > 0;
  }
  std::size_t lost_before = 0, lost_after = 0;
  for (std::size_t i = 0; i < jpegs.size(); ++i) {
    const bool got = received.count(static_cast<std::uint32_t>(i + 1)) != 0;
    (i < kKillAfter ? lost_before : lost_after) += !got;
  }
  const auto& frames = node_report["detect_offload"]["frames"];
  std::cerr << "detections " << compared << " (with the tag " << with_tag << "), lost before the kill " << lost_before
            << ", after " << lost_after << "; node " << frames.dump() << "; worker 2 " << b_report["jobs"].dump() << "\n";
  // Before the kill: every frame but the first one or two (the node's own worker starts at the
  // first frame, and frames are offloaded from it once it is idle).
  EXPECT_LE(lost_before, 2u) << tail(node.log);
  EXPECT_LE(lost_after, 1u) << tail(node.log);
  for (std::size_t i = jpegs.size() - 5; i < jpegs.size(); ++i) EXPECT_EQ(received.count(static_cast<std::uint32_t>(i + 1)), 1u) << i;
  EXPECT_GE(with_tag, compared - 4);  // the approach is in view throughout; acquisition takes up to 3 frames
  EXPECT_GE(frames["jobs"].get<std::uint64_t>(), jpegs.size() - 2);
  // The killed worker's frame only: worker 2 built a pipeline for the node's settings at its first
  // job, but with its own decode table still held (the same family and hamming), which takes
  // milliseconds, not the table's build that once cost that job its 250 ms deadline.
  EXPECT_LE(frames["timed_out"].get<std::uint64_t>(), 1u);
  EXPECT_EQ(frames["local"].get<std::uint64_t>(), 0u);
  // Both workers served: worker 2, which joined mid-stream, answered some of the jobs, not all.
  const auto b_answered = b_report["jobs"]["answered"].get<std::uint64_t>();
  EXPECT_GT(b_answered, 0u);
  EXPECT_LT(b_answered, frames["answered"].get<std::uint64_t>());
  EXPECT_EQ(b_report["jobs"]["replayed"].get<std::uint64_t>(), 0u);
  // Its own --decimate 4 --no-roi gave way to the node's settings at its first job, and stayed so.
  EXPECT_EQ(b_report["frames"]["settings_changes"].get<std::uint64_t>(), 1u);
  // Two pipelines: its own at start (kept: a version 1 job would use it), the node's at that job.
  EXPECT_EQ(b_report["pipelines"]["built"].get<std::uint64_t>(), 2u);
  EXPECT_EQ(b_report["pipelines"]["evicted"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(b_report["pipelines"]["hits"].get<std::uint64_t>(), b_answered - 1);
}

TEST(DetectionWorkers, AnAutoNodeOffloadsWhileItsDetectionFallsBehindAndComesBackAfterItsHold) {
  // --detect-offload auto through the real programs: a node whose detection cannot keep up with a
  // robot's stream hands its frames to a worker, detections come back, and once the stream stops it
  // comes back to its own detection after its 5 s hold. The overload holds on any machine: a robot's
  // frames are detected on one thread, and the robot sends them faster than that thread can search
  // them, at three times the rate of one search, measured here first with the node's settings
  // (--decimate 1 --no-roi: every frame searched in full at full resolution). The jobs' deadline is
  // 1 s: a full search on a worker sharing a loaded machine with the node's own can take over the
  // default 250 ms, and a first job lost before any reply reads as no worker at all (workers_absent).
  server::vision::testing::Scene scene;
  const auto sequence = server::vision::testing::approach_sequence(12, 4.0, 1.0);
  std::vector<std::vector<std::uint8_t>> jpegs;
  for (const auto& placement : sequence) jpegs.push_back(server::vision::testing::encode_jpeg(scene.render(placement).gray));
  server::vision::DetectorConfig node_settings;
  node_settings.quad_decimate = 1.0f;
  node_settings.use_roi = false;
  std::vector<double> cost_ms;
  {
    server::vision::FramePipeline probe(node_settings);
    for (std::size_t i = 0; i < jpegs.size(); ++i) {
      const auto from = std::chrono::steady_clock::now();
      ASSERT_TRUE(probe.process(static_cast<std::uint32_t>(i), 0, jpegs[i]).has_value());
      cost_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - from).count());
    }
  }
  std::sort(cost_ms.begin(), cost_ms.end());
  const double search_ms = cost_ms[cost_ms.size() / 2];
  // Three searches' worth of frames a second, within 20 to 150 Hz (150 Hz of ~25-fragment frames is
  // under a third of the node's 12000 fragments a second per source).
  const double rate_hz = std::clamp(3000.0 / search_ms, 20.0, 150.0);
  ASSERT_GE(rate_hz * search_ms / 1000.0, 1.5) << "a search takes " << search_ms << " ms: too fast to overload at "
                                               << rate_hz << " Hz";

  FleetKeys keys("detectauto", 1);
  scenario::NatsCluster nats(one_nats_server("detectauto", 3));
  const unsigned short port = scenario::free_udp_port();
  Program node(keys, "node1", "fogbot-server",
               {"--listen", "127.0.0.1:" + std::to_string(port), "--keys", keys.path("keys"), "--server-id", "1",
                "--cluster", nats.url(0), "--no-view", "--worker-priority", "normal", "--detect-offload", "auto",
                "--decimate", "1", "--no-roi", "--detect-deadline-ms", "1000"});
  Program worker(keys, "worker1", "fogbot-detector", {"--nats", nats.url(0), "--keys", keys.path("keys"), "--worker-id", "1"});
  ASSERT_TRUE(worker.wait_for_log("serving")) << tail(worker.log);

  transport::asio::io_context io;
  const NodeAddress address{1, transport::parse_endpoint("127.0.0.1:" + std::to_string(port))};
  ScriptedRobot robot(io, keys.robot, {address}, static_cast<std::uint64_t>(transport::wall_us()));
  ScriptedOperator op(io, keys.op, address);
  auto tick = [&](std::int64_t now_us) {
    robot.tick(now_us);
    op.tick(now_us);
  };
  ASSERT_TRUE(run_until(io, tick, [&] { return robot.accepted_at_us() && op.accepted(); }, 15s)) << tail(node.log);

  std::uint32_t frame_id = 0;
  std::map<std::uint32_t, std::size_t> frame_jpeg;  // frame id -> index in jpegs
  auto send_frame = [&](std::size_t index) {
    ++frame_id;
    frame_jpeg[frame_id] = index;
    const protocol::FrameInfo info{frame_id, transport::now_us(), 640, 480};
    protocol::for_each_fragment(info, jpegs[index], [&](const protocol::FrameFragment& f) { robot.send_attached(f); });
  };
  // The overload: frames at rate_hz until the worker answers the node's first job (the node judged
  // its detection behind), then 1 s more; at most 20 s.
  const auto period_us = static_cast<std::int64_t>(1e6 / rate_hz);
  std::int64_t next_us = transport::now_us();
  const std::int64_t load_start_us = next_us, give_up_us = next_us + 20'000'000;
  std::optional<std::int64_t> offloaded_us, last_check_us;
  const std::uint32_t first_load_frame = frame_id + 1;
  run_until(io, tick, [&] {
    const std::int64_t now = transport::now_us();
    if (now >= next_us) {
      send_frame(frame_id % jpegs.size());
      next_us = std::max(next_us + period_us, now - period_us);  // no burst to catch up
    }
    if (!offloaded_us && (!last_check_us || now - *last_check_us > 100'000)) {
      last_check_us = now;
      if (worker.log_has("first job of node 1")) offloaded_us = now;
    }
    return (offloaded_us && now >= *offloaded_us + 1'000'000) || now >= give_up_us;
  }, 25s);
  const std::uint32_t load_frames = frame_id - first_load_frame + 1;
  if (!offloaded_us) {
    const nlohmann::json report = node.stop();
    FAIL() << "no job reached the worker in 20 s of " << rate_hz << " Hz (" << load_frames << " frames); node: "
           << report.dump() << "\n" << tail(node.log) << tail(worker.log);
  }

  // Quiet until the hold (5 s from the switch) is over and a window has judged the CPU low; then the
  // worker goes, so that a frame the node still offloaded would be lost and say so (workers_absent).
  const std::int64_t back_by_us = *offloaded_us + 7'000'000;
  run_until(io, tick, [&] { return transport::now_us() >= back_by_us; }, 10s);
  const nlohmann::json worker_report = worker.stop();
  // Frames at 2 Hz after the load: the node's own detection, each of them detected.
  const std::uint32_t first_slow_frame = frame_id + 1;
  constexpr int kSlowFrames = 6;
  for (int i = 0; i < kSlowFrames; ++i) {
    const std::int64_t due_us = transport::now_us() + 500'000;
    run_until(io, tick, [&] { return transport::now_us() >= due_us; }, 2s);
    send_frame(static_cast<std::size_t>(i) % jpegs.size());
  }
  const std::int64_t end_us = transport::now_us() + 1'000'000;
  run_until(io, tick, [&] { return transport::now_us() >= end_us; }, 3s);
  const nlohmann::json node_report = node.stop();

  std::map<std::uint32_t, protocol::Detections> received;
  for (const protocol::Detections& d : op.detections()) received[d.frame_id] = d;
  std::size_t during_load = 0;
  for (const auto& [id, d] : received) during_load += id < first_slow_frame;
  const auto& offload = node_report["detect_offload"];
  std::cerr << "search " << search_ms << " ms, " << rate_hz << " Hz: " << load_frames << " frames sent in the load, "
            << during_load << " detected; the worker's first job " << (*offloaded_us - load_start_us) / 1000
            << " ms into it; node " << offload.dump() << "; worker " << worker_report["jobs"].dump() << "\n";
  // It offloaded because its detection was behind (or its CPU high), and the worker's detections came back.
  ASSERT_TRUE(offload.is_object()) << tail(node.log);
  EXPECT_GE(offload["offloaded_for"]["behind"].get<std::uint64_t>() + offload["offloaded_for"]["cpu_high"].get<std::uint64_t>(), 1u);
  EXPECT_GT(offload["frames"]["answered"].get<std::uint64_t>(), 0u);
  EXPECT_GT(worker_report["jobs"]["answered"].get<std::uint64_t>(), 0u);
  EXPECT_GT(offload["frames"]["local"].get<std::uint64_t>(), 0u);
  EXPECT_GT(during_load, 0u);
  // ...and came back: every switch to the workers has its switch back, the gate ends at keeping_up,
  // and every frame after the load was detected on the node, the server's own pipeline's result.
  const auto switches = offload["switches"].get<std::uint64_t>();
  EXPECT_GE(switches, 2u);
  EXPECT_EQ(switches % 2, 0u);
  EXPECT_FALSE(offload["offloading"].get<bool>());
  EXPECT_EQ(offload["reason"].get<std::string>(), "keeping_up");
  server::vision::FramePipeline local(node_settings);
  for (std::uint32_t id = first_slow_frame; id <= frame_id; ++id) {
    ASSERT_EQ(received.count(id), 1u) << "frame " << id << " after the load\n" << tail(node.log);
    const auto mine = local.process(id, received[id].capture_time_us, jpegs[frame_jpeg[id]]);
    ASSERT_TRUE(mine.has_value());
    EXPECT_TRUE(same_tags(server::operator_detections(*mine), received[id])) << "frame " << id;
    EXPECT_GT(received[id].count, 0u) << "frame " << id;
  }
}

}  // namespace
}  // namespace fogbot::fleettest
