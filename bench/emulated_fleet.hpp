#pragma once
// The socket side of the emulated robots (sim/emulator/emulated_robot.hpp), shared by the fleet
// benches (fogbot-bench-fleet-scale, fogbot-bench-detect-offload): the one way a bench plays a robot,
// a streaming one included, and an operator that watches a robot's detections. Each peer owns its
// key and its UDP socket; all of them share the bench's io_context and are pumped from its loop.
#include <functional>
#include <map>
#include <memory>
#include <optional>

#include "protocol/keys.hpp"
#include "protocol/transport/endpoint.hpp"
#include "sim/emulator/emulated_robot.hpp"

namespace fogbot::bench {

/// One emulated robot and its socket.
struct EmulatedRobotPeer {
  protocol::KeyFile key;
  protocol::Keyring ring;  // the relay nodes' keys (the endpoint keeps a reference: do not move the peer)
  std::unique_ptr<sim::EmulatedRobot> robot;
  std::unique_ptr<transport::Endpoint> endpoint;
  transport::udp::endpoint node;

  /// What pump() sent.
  struct Sent {
    bool telemetry = false;
    std::optional<sim::StreamedFrame> frame;
  };

  /// Makes the robot and its socket (bound to an ephemeral loopback port). Every packet from the
  /// node goes to the robot, whose answer (a pong) is sent back; then to `also` if given, e.g. a
  /// bench's latency probe. Throws std::invalid_argument for a bad configuration.
  void open(transport::asio::io_context& io, const transport::udp::endpoint& to, const sim::EmulatedRobotConfig& config,
            std::int64_t now_us, std::function<void(const protocol::Packet&)> also = {}) {
    node = to;
    robot = std::make_unique<sim::EmulatedRobot>(config, now_us);
    endpoint = std::make_unique<transport::Endpoint>(
        io, transport::parse_endpoint("127.0.0.1:0"), ring, key.id,
        [this, also = std::move(also)](const protocol::Packet& p, const transport::udp::endpoint&) {
          if (auto answer = robot->on_message(p.message, p.header.send_time_us, transport::now_us())) {
            endpoint->send(node, key.key, *answer);
          }
          if (also) also(p);
        });
  }

  /// Sends what is due at `now_us`: the robot's next message and, with `stream` (and a recording),
  /// the fragments of a frame that is due.
  Sent pump(std::int64_t now_us, bool stream) {
    Sent sent;
    if (auto m = robot->tick(now_us)) {
      endpoint->send(node, key.key, *m);
      sent.telemetry = std::holds_alternative<protocol::Telemetry>(*m);
    }
    if (stream) {
      sent.frame = robot->stream(now_us, [this](const protocol::FrameFragment& f) { endpoint->send(node, key.key, f); });
    }
    return sent;
  }
};

/// An operator bound to one robot that only watches: hello until accepted, a ping every 500 ms to
/// stay alive, and the arrival time of each frame's detections.
struct DetectionWatcher {
  protocol::KeyFile key;
  protocol::Keyring ring;
  std::unique_ptr<transport::Endpoint> endpoint;
  transport::udp::endpoint node;
  std::uint32_t robot_id = 0;
  bool accepted = false;
  std::int64_t next_us = 0;
  std::uint32_t next_ping = 1;
  std::uint64_t detections = 0;
  std::map<std::uint32_t, std::int64_t> detected_us;  // frame id -> its detections' arrival

  void open(transport::asio::io_context& io, const transport::udp::endpoint& to, std::uint32_t robot) {
    node = to;
    robot_id = robot;
    endpoint = std::make_unique<transport::Endpoint>(
        io, transport::parse_endpoint("127.0.0.1:0"), ring, key.id,
        [this](const protocol::Packet& p, const transport::udp::endpoint&) {
          const std::int64_t now_us = transport::now_us();
          if (const auto* ack = std::get_if<protocol::HelloAck>(&p.message)) {
            accepted = ack->result == protocol::HelloResult::accepted;
          }
          if (const auto* ping = std::get_if<protocol::Ping>(&p.message)) {
            endpoint->send(node, key.key, protocol::Pong{ping->ping_id, p.header.send_time_us, now_us});
          }
          if (const auto* d = std::get_if<protocol::Detections>(&p.message)) {
            ++detections;
            detected_us.emplace(d->frame_id, now_us);
          }
        });
  }

  /// A hello every 200 ms until accepted, then a keep-alive ping every 500 ms.
  void pump(std::int64_t now_us) {
    if (now_us < next_us) return;
    if (!accepted) {
      next_us = now_us + 200'000;
      endpoint->send(node, key.key, protocol::Hello{protocol::PeerRole::operator_console, robot_id, "bench", 0});
    } else {
      next_us = now_us + 500'000;
      endpoint->send(node, key.key, protocol::Ping{next_ping++});
    }
  }
};

}  // namespace fogbot::bench
