// ServerNode on loopback with a robot and an operator of its own: it registers them, syncs their
// clocks with its pings, and relays; a robot handed over to a second node (export_robot,
// adopt_robot) is driven through it at once, without a new hello; and a pickup checkpoint from
// another node (adopt_checkpoint) resumes the pickup and the detection's search on this node's clock.
#include "server/server_node.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "protocol/codec.hpp"
#include "protocol/frame_assembly.hpp"

#include "server/robot_checkpoint.hpp"
#include "tests/common/run_io_until.hpp"

namespace fogbot::server {
namespace {

using transport::udp;

constexpr std::uint32_t kRobot = 10, kOperator = 100;

/// A robot or operator endpoint that answers the server's pings and remembers what it got.
struct Peer {
  Peer(transport::asio::io_context& io, std::uint32_t peer_id, const protocol::Key& peer_key)
      : key(peer_key), id(peer_id), seq(transport::wall_us()) {
    ring.add(1, protocol::PeerRole::server, key);  // the servers' id: what they sign to us with our key
    endpoint = std::make_unique<transport::Endpoint>(
        io, transport::parse_endpoint("127.0.0.1:0"), ring, peer_id, [this](const protocol::Packet& p, const udp::endpoint& from) {
          if (const auto* ack = std::get_if<protocol::HelloAck>(&p.message)) accepted = ack->result == protocol::HelloResult::accepted;
          if (const auto* ping = std::get_if<protocol::Ping>(&p.message)) {
            send(from, protocol::Pong{ping->ping_id, p.header.send_time_us, clock_us()});
          }
          if (const auto* fragment = std::get_if<protocol::FrameFragment>(&p.message)) {
            fragment_captures_us.push_back(fragment->capture_time_us);
          }
          if (const auto* drive = std::get_if<protocol::Drive>(&p.message)) {
            last_drive = *drive;
            drive_from = from;
          }
          if (const auto* list = std::get_if<protocol::RobotList>(&p.message)) last_list = *list;
        });
  }
  /// Our clock: the process's, clock_ahead_us ahead.
  [[nodiscard]] std::int64_t clock_us() const { return transport::now_us() + clock_ahead_us; }
  void send(const udp::endpoint& to, const protocol::Message& m) {
    if (clock_ahead_us == 0) {
      endpoint->send(to, key, m);
      return;
    }
    // A clock of our own: the header's send time from it, so every datagram of this peer (and the
    // pongs the server's clock sync takes) says it. Only this path sends, so our sequence is ours.
    std::array<std::uint8_t, protocol::kMaxDatagramBytes> out{};
    const protocol::Header header{protocol::type_of(m), id, ++seq, clock_us()};
    endpoint->send_raw(to, std::span<const std::uint8_t>(out.data(), protocol::encode(header, m, key, out)));
  }

  protocol::Key key;
  std::uint32_t id;
  std::uint64_t seq;  // the raw path's (clock_ahead_us != 0)
  protocol::Keyring ring;
  std::unique_ptr<transport::Endpoint> endpoint;
  bool accepted = false;
  std::optional<protocol::Drive> last_drive;
  udp::endpoint drive_from;
  std::optional<protocol::RobotList> last_list;
  std::int64_t clock_ahead_us = 0;
  std::vector<std::int64_t> fragment_captures_us;  // of every camera fragment received
};

bool run_until(transport::asio::io_context& io, const std::function<bool()>& done) {
  return fogbot::testing::run_io_until(io, done);
}

ServerConfig loopback_config() {
  ServerConfig config;
  config.listen = transport::parse_endpoint("127.0.0.1:0");
  config.view = false;
  config.worker_priority = vision::ThreadPriority::normal;
  return config;
}

/// A robot and an operator with their keys, on one io_context.
struct Peers {
  transport::asio::io_context io;
  protocol::Key robot_key = protocol::generate_key(), operator_key = protocol::generate_key();
  protocol::Keyring keys = [this] {
    protocol::Keyring k;
    k.add(kRobot, protocol::PeerRole::robot, robot_key);
    k.add(kOperator, protocol::PeerRole::operator_console, operator_key);
    return k;
  }();
  Peer robot{io, kRobot, robot_key};
  Peer op{io, kOperator, operator_key};
};

TEST(ServerNode, ARobotHandedToAnotherNodeIsDrivenThroughItWithoutANewHello) {
  Peers peers;
  auto& [io, robot_key, operator_key, keys, robot, op] = peers;

  ServerNode first(io, loopback_config(), keys, AccessList{});
  robot.send(first.local_endpoint(), protocol::Hello{protocol::PeerRole::robot, 0, "robot"});
  op.send(first.local_endpoint(), protocol::Hello{protocol::PeerRole::operator_console, kRobot, "op"});
  // Registered, and both clocks synced by the first node's pings (4 a second per session).
  ASSERT_TRUE(run_until(io, [&] {
    const RobotCloudState s = first.export_robot(kRobot);
    return robot.accepted && op.accepted && s.route.robot && s.route.robot->clock.valid() &&
           s.route.operators.size() == 1 && s.route.operators[0].session.clock.valid();
  }));
  // Through the first node: an operator drive reaches the robot, as teleop.
  op.send(first.local_endpoint(), protocol::Drive{protocol::CommandSource::teleop, true, 300, 0.25f, 0, 0, 1,
                                                  transport::now_us()});
  ASSERT_TRUE(run_until(io, [&] { return robot.last_drive.has_value(); }));
  EXPECT_EQ(robot.drive_from, first.local_endpoint());

  const RobotCloudState state = first.export_robot(kRobot);
  ServerNode second(io, loopback_config(), keys, AccessList{});
  ASSERT_TRUE(second.adopt_robot(state));
  robot.last_drive.reset();
  const std::int64_t sent_us = transport::now_us();
  op.send(second.local_endpoint(), protocol::Drive{protocol::CommandSource::pickup, true, 300, 0.3f, 0, 0, 2, sent_us});
  ASSERT_TRUE(run_until(io, [&] { return robot.last_drive.has_value(); }));
  EXPECT_EQ(robot.drive_from, second.local_endpoint());
  EXPECT_EQ(robot.last_drive->origin_seq, 2u);
  EXPECT_EQ(robot.last_drive->source, protocol::CommandSource::teleop);
  // One process, one clock: the origin time comes back within the offset estimate's error.
  EXPECT_NEAR(static_cast<double>(robot.last_drive->origin_time_us), static_cast<double>(sent_us), 5'000.0);
  const nlohmann::json report = second.report();
  EXPECT_EQ(report["sessions"]["open"], 2);
  EXPECT_EQ(report["sessions"]["hellos"], 0);
  EXPECT_EQ(report["relay"]["to_robot"], 1);
  first.shutdown();
  second.shutdown();
}

TEST(ServerNode, TheViewCarriesTheCaptureTimeOnTheServersClock) {
  // The robot's clock is 1 s ahead of the server's (one process, one clock: the robot says so in its
  // pongs and stamps its frames 1 s ahead). The operator's view must carry the capture time on the
  // server's clock, within the offset estimate's error (a few ms on loopback), not the robot's.
  Peers peers;
  auto& [io, robot_key, operator_key, keys, robot, op] = peers;
  robot.clock_ahead_us = 1'000'000;
  ServerConfig config = loopback_config();
  config.view = true;
  ServerNode node(io, config, keys, AccessList{});
  robot.send(node.local_endpoint(), protocol::Hello{protocol::PeerRole::robot, 0, "robot"});
  op.send(node.local_endpoint(), protocol::Hello{protocol::PeerRole::operator_console, kRobot, "op"});
  ASSERT_TRUE(run_until(io, [&] {
    const RobotCloudState s = node.export_robot(kRobot);
    return robot.accepted && op.accepted && s.route.robot && s.route.robot->clock.valid() &&
           s.route.operators.size() == 1;
  }));
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", cv::Mat(480, 640, CV_8UC1, cv::Scalar(100)), jpeg);
  std::int64_t taken_us = 0;
  // A frame every 100 ms until a view comes back (the view encoder runs on its own thread).
  std::uint32_t frame_id = 0;
  std::int64_t next_us = 0;
  ASSERT_TRUE(run_until(io, [&] {
    if (!op.fragment_captures_us.empty()) return true;
    const std::int64_t now = transport::now_us();
    if (now >= next_us) {
      next_us = now + 100'000;
      taken_us = now;
      protocol::for_each_fragment(protocol::FrameInfo{++frame_id, robot.clock_us(), 640, 480}, jpeg,
                                  [&](const protocol::FrameFragment& f) { robot.send(node.local_endpoint(), f); });
    }
    return false;
  }));
  const std::int64_t capture_us = op.fragment_captures_us.front();
  // Taken at most 100 ms before the last frame sent (the view may be of the one before it).
  EXPECT_LT(std::abs(capture_us - taken_us), 110'000);
  EXPECT_GT(std::abs(capture_us - (taken_us + robot.clock_ahead_us)), 800'000);  // not the robot's clock
  node.shutdown();
}

/// The names of this process's threads (/proc/self/task/*/comm).
std::vector<std::string> thread_names() {
  std::vector<std::string> names;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream in(task.path() / "comm");
    std::string name;
    std::getline(in, name);
    names.push_back(name);
  }
  return names;
}

TEST(ServerNode, ASingleServerHasNoFleetAndAnswersAListRequestWithItsOwnRobots) {
  Peers peers;
  auto& [io, robot_key, operator_key, keys, robot, op] = peers;
  keys.add(kRobot + 1, protocol::PeerRole::robot, protocol::generate_key());  // a robot never seen
  ServerNode node(io, loopback_config(), keys, AccessList{});
  EXPECT_EQ(node.fleet(), nullptr);
  robot.send(node.local_endpoint(), protocol::Hello{protocol::PeerRole::robot, 0, "robot"});
  ASSERT_TRUE(run_until(io, [&] { return robot.accepted; }));
  // No session needed: any operator key may ask; the list is what its access list lets it see.
  op.send(node.local_endpoint(), protocol::ListRequest{3, 0});
  ASSERT_TRUE(run_until(io, [&] { return op.last_list.has_value(); }));
  EXPECT_EQ(op.last_list->request_id, 3u);
  ASSERT_EQ(op.last_list->count, 2);
  EXPECT_EQ(op.last_list->entries[0].robot_id, kRobot);
  EXPECT_EQ(op.last_list->entries[0].node_id, 1u);  // this server's id
  EXPECT_EQ(op.last_list->entries[0].state, protocol::RobotLinkState::online);
  EXPECT_EQ(op.last_list->entries[1].robot_id, kRobot + 1);
  EXPECT_EQ(op.last_list->entries[1].state, protocol::RobotLinkState::offline);
  // A robot's key may not ask.
  op.last_list.reset();
  robot.send(node.local_endpoint(), protocol::ListRequest{4, 0});
  io.run_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(robot.last_list.has_value());
  // Without --cluster the server never starts the NATS link's threads.
  for (const std::string& name : thread_names()) EXPECT_EQ(name.find("fogbot-nats"), std::string::npos) << name;
  EXPECT_FALSE(node.report().contains("cluster"));
  node.shutdown();
}

TEST(ServerNode, APickupCheckpointResumesThePickupAndTheSearchOnThisNodesClock) {
  transport::asio::io_context io;
  protocol::Keyring keys;
  keys.add(kRobot, protocol::PeerRole::robot, protocol::generate_key());
  ServerNode node(io, loopback_config(), keys, AccessList{});
  // Another node's pickup, started at 5 s of its clock, and its ROI search updated at 4.9 s.
  PickupSession elsewhere(kRobot, PickupSessionConfig{});
  PickupOutput out;
  elsewhere.start(5'000'000, 1, -1, out);
  RobotCheckpoint checkpoint{kRobot, elsewhere.checkpoint(), {}};
  checkpoint.roi.frame_size = {640, 480};
  checkpoint.roi.tracker.last_update_us = 4'900'000;
  checkpoint.roi.tracker.tracks.resize(1);
  checkpoint.roi.tracker.tracks[0].last_capture_us = 4'900'000;
  const CheckpointDecode decoded = decode_checkpoint(encode_checkpoint(checkpoint));
  ASSERT_TRUE(decoded.checkpoint.has_value()) << decoded.field;

  EXPECT_FALSE(node.adopt_checkpoint(*decoded.checkpoint, kMaxCheckpointShiftUs + 1));
  EXPECT_FALSE(node.export_robot(kRobot).pickup.active());
  // This node's clock runs 1 s ahead of the writer's: every time moves by 1 s.
  ASSERT_TRUE(node.adopt_checkpoint(*decoded.checkpoint, 1'000'000));
  const RobotCloudState state = node.export_robot(kRobot);
  EXPECT_TRUE(state.pickup.active());
  EXPECT_EQ(state.pickup.checkpoint().started_us, 6'000'000);
  EXPECT_EQ(state.roi.frame_size, cv::Size(640, 480));
  EXPECT_EQ(state.roi.tracker.last_update_us, 5'900'000);
  ASSERT_EQ(state.roi.tracker.tracks.size(), 1u);
  EXPECT_EQ(state.roi.tracker.tracks[0].last_capture_us, 5'900'000);
  node.shutdown();
}

}  // namespace
}  // namespace fogbot::server
