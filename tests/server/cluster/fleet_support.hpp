#pragma once
// Support for the fleet's system tests: a scripted robot and a scripted operator on one io_context
// that the test runs, speaking the protocol through the same transport as the real programs, and
// a fleet's key folder. The robot behaves as the edge does towards a fleet (docs/fleet.md): it is
// attached to one node at a time, acts only on that node's datagrams, and after a second of
// silence says hello to the next node of its list with an epoch one higher.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocol/clock_sync.hpp"
#include "protocol/keys.hpp"
#include "protocol/transport/endpoint.hpp"

namespace fogbot::fleettest {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// A program's JSON report, or null when it is missing or not JSON (yet).
inline nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
}

inline constexpr std::uint32_t kRobot = 10, kOperator = 100;

/// A key folder for a fleet of `nodes` relay nodes (ids 1..nodes), robot 10 and operator 100.
struct FleetKeys {
  fs::path dir;
  protocol::Key robot = protocol::generate_key(), op = protocol::generate_key();
  protocol::Keyring ring;
  FleetKeys(const std::string& name, std::uint32_t nodes) {
    dir = fs::temp_directory_path() / ("fogbot-fleet-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "keys");
    for (std::uint32_t n = 1; n <= nodes; ++n) {
      const protocol::KeyFile node{n, protocol::PeerRole::server, protocol::generate_key()};
      protocol::write_key_file(dir / "keys" / ("node" + std::to_string(n) + ".key"), node, true);
      ring.add(n, protocol::PeerRole::server, node.key);
    }
    protocol::write_key_file(dir / "keys/robot.key", protocol::KeyFile{kRobot, protocol::PeerRole::robot, robot}, true);
    protocol::write_key_file(dir / "keys/operator.key", protocol::KeyFile{kOperator, protocol::PeerRole::operator_console, op}, true);
    ring.add(kRobot, protocol::PeerRole::robot, robot);
    ring.add(kOperator, protocol::PeerRole::operator_console, op);
  }
  ~FleetKeys() { fs::remove_all(dir); }
  [[nodiscard]] std::string path(const std::string& leaf) const { return (dir / leaf).string(); }
};

/// A relay node as a peer sees it: its id and UDP address.
struct NodeAddress {
  std::uint32_t id = 0;
  transport::udp::endpoint address;
};

/// One drive the robot obeyed: when it arrived, from which node, and what it said.
struct ReceivedDrive {
  std::int64_t at_us = 0;
  std::uint32_t node = 0;
  protocol::Drive drive;
};

class ScriptedRobot {
 public:
  ScriptedRobot(transport::asio::io_context& io, const protocol::Key& key, std::vector<NodeAddress> nodes,
                std::uint64_t first_epoch)
      : key_(key), nodes_(std::move(nodes)), epoch_(first_epoch) {
    for (const NodeAddress& n : nodes_) ring_.add(n.id, protocol::PeerRole::server, key_);
    endpoint_ = std::make_unique<transport::Endpoint>(
        io, transport::parse_endpoint("127.0.0.1:0"), ring_, kRobot,
        [this](const protocol::Packet& p, const transport::udp::endpoint& from) { on_packet(p, from); });
  }

  /// Hello until accepted, pong, 20 Hz telemetry to the attached node; after link_timeout of silence
  /// from it (1 s, as the edge), the next node of the list with the next epoch.
  void tick(std::int64_t now_us) {
    if (accepted_at_us_ && now_us - last_heard_us_ > link_timeout_us) move_on(now_us);
    const NodeAddress& node = nodes_[current_];
    if (!accepted_at_us_ && now_us >= next_hello_us_) {
      next_hello_us_ = now_us + 100'000;
      send(node, protocol::Hello{protocol::PeerRole::robot, 0, "scripted", epoch_});
      if (last_heard_us_ == 0) last_heard_us_ = now_us;
    }
    if (accepted_at_us_ && now_us >= next_telemetry_us_) {
      next_telemetry_us_ = now_us + 50'000;
      protocol::Telemetry t;
      t.robot_time_us = now_us;
      t.pickup_active = pickup_active;
      send(node, t);
    }
  }
  /// Sends a message to the attached node (camera fragments, for the detection workers' tests).
  void send_attached(const protocol::Message& m) { send(nodes_[current_], m); }
  /// Stops hearing and talking to the attached node, as if cut off from it, and moves on at once.
  void cut_off_and_move(std::int64_t now_us) { move_on(now_us); }

  std::int64_t link_timeout_us = 1'000'000;
  bool pickup_active = false;

  [[nodiscard]] std::uint32_t attached_node() const { return nodes_[current_].id; }
  [[nodiscard]] std::uint64_t epoch() const { return epoch_; }
  [[nodiscard]] std::optional<std::int64_t> accepted_at_us() const { return accepted_at_us_; }
  [[nodiscard]] const std::vector<ReceivedDrive>& drives() const { return drives_; }
  /// The last datagram of any kind from a node, obeyed or not.
  [[nodiscard]] std::optional<std::int64_t> last_datagram_from(std::uint32_t node) const {
    const auto it = last_from_.find(node);
    return it == last_from_.end() ? std::nullopt : std::optional(it->second);
  }
  [[nodiscard]] std::uint64_t ignored() const { return ignored_; }

 private:
  void move_on(std::int64_t now_us) {
    current_ = (current_ + 1) % nodes_.size();
    ++epoch_;
    accepted_at_us_.reset();
    next_hello_us_ = now_us;
    last_heard_us_ = now_us;
  }
  void send(const NodeAddress& node, const protocol::Message& m) { endpoint_->send(node.address, key_, m); }
  void on_packet(const protocol::Packet& p, const transport::udp::endpoint& from) {
    const std::int64_t now_us = transport::now_us();
    const std::uint32_t node = p.header.sender_id;
    last_from_[node] = now_us;
    // The robot obeys its attached node only, at its address.
    if (node != nodes_[current_].id || from != nodes_[current_].address) {
      ++ignored_;
      return;
    }
    last_heard_us_ = now_us;
    if (const auto* ack = std::get_if<protocol::HelloAck>(&p.message)) {
      if (ack->result == protocol::HelloResult::accepted && !accepted_at_us_) accepted_at_us_ = now_us;
    } else if (const auto* ping = std::get_if<protocol::Ping>(&p.message)) {
      send(nodes_[current_], protocol::Pong{ping->ping_id, p.header.send_time_us, now_us});
    } else if (const auto* drive = std::get_if<protocol::Drive>(&p.message)) {
      drives_.push_back(ReceivedDrive{now_us, node, *drive});
    }
  }

  protocol::Key key_;
  std::vector<NodeAddress> nodes_;
  protocol::Keyring ring_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  std::size_t current_ = 0;
  std::uint64_t epoch_;
  std::optional<std::int64_t> accepted_at_us_;
  std::int64_t next_hello_us_ = 0, next_telemetry_us_ = 0, last_heard_us_ = 0;
  std::vector<ReceivedDrive> drives_;
  std::map<std::uint32_t, std::int64_t> last_from_;
  std::uint64_t ignored_ = 0;
};

/// An operator registered with one node: hello until accepted, pings for the clock offset, a held
/// drive at 50 Hz, and what it got back.
class ScriptedOperator {
 public:
  ScriptedOperator(transport::asio::io_context& io, const protocol::Key& key, NodeAddress node)
      : key_(key), node_(node) {
    ring_.add(node.id, protocol::PeerRole::server, key_);
    endpoint_ = std::make_unique<transport::Endpoint>(
        io, transport::parse_endpoint("127.0.0.1:0"), ring_, kOperator,
        [this](const protocol::Packet& p, const transport::udp::endpoint&) { on_packet(p); });
  }
  void tick(std::int64_t now_us) {
    if (!accepted_ && now_us >= next_hello_us_) {
      next_hello_us_ = now_us + 100'000;
      send(protocol::Hello{protocol::PeerRole::operator_console, kRobot, "scripted", 0});
    }
    if (now_us >= next_ping_us_) {
      next_ping_us_ = now_us + 100'000;
      send(protocol::Ping{++ping_id_});
    }
    if (driving && accepted_ && now_us >= next_drive_us_) {
      next_drive_us_ = now_us + 20'000;
      send(protocol::Drive{protocol::CommandSource::teleop, true, 300, 0.2F, 0, 0, ++seq_, now_us});
    }
  }
  void send(const protocol::Message& m) { endpoint_->send(node_.address, key_, m); }

  bool driving = false;
  [[nodiscard]] bool accepted() const { return accepted_; }
  [[nodiscard]] bool synced() const { return clock_.valid(); }
  [[nodiscard]] std::uint64_t telemetry() const { return telemetry_; }
  [[nodiscard]] const std::vector<protocol::Event>& events() const { return events_; }
  [[nodiscard]] const std::optional<protocol::RobotList>& list() const { return list_; }
  [[nodiscard]] const std::vector<protocol::Detections>& detections() const { return detections_; }

 private:
  void on_packet(const protocol::Packet& p) {
    const std::int64_t now_us = transport::now_us();
    if (const auto* ack = std::get_if<protocol::HelloAck>(&p.message)) accepted_ = ack->result == protocol::HelloResult::accepted;
    if (const auto* ping = std::get_if<protocol::Ping>(&p.message)) send(protocol::Pong{ping->ping_id, p.header.send_time_us, now_us});
    if (const auto* pong = std::get_if<protocol::Pong>(&p.message)) {
      clock_.add(pong->ping_send_time_us, pong->ping_recv_time_us, p.header.send_time_us, now_us);
    }
    if (std::holds_alternative<protocol::Telemetry>(p.message)) ++telemetry_;
    if (const auto* e = std::get_if<protocol::Event>(&p.message)) events_.push_back(*e);
    if (const auto* l = std::get_if<protocol::RobotList>(&p.message)) list_ = *l;
    if (const auto* d = std::get_if<protocol::Detections>(&p.message)) detections_.push_back(*d);
  }

  protocol::Key key_;
  NodeAddress node_;
  protocol::Keyring ring_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  bool accepted_ = false;
  protocol::ClockSync clock_;
  std::uint32_t ping_id_ = 0;
  std::uint64_t seq_ = 0;
  std::int64_t next_hello_us_ = 0, next_ping_us_ = 0, next_drive_us_ = 0;
  std::uint64_t telemetry_ = 0;
  std::vector<protocol::Event> events_;
  std::optional<protocol::RobotList> list_;
  std::vector<protocol::Detections> detections_;
};

/// Runs io and the peers' ticks until done() or the limit (which only bounds a hang).
inline bool run_until(transport::asio::io_context& io, const std::function<void(std::int64_t)>& tick,
                      const std::function<bool()>& done, std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    tick(transport::now_us());
    if (done()) return true;
    io.run_for(2ms);
    io.restart();
  }
  return done();
}

/// The longest gap between drives obeyed at or after from_us (and from its start to the first).
inline std::int64_t longest_drive_gap_us(const std::vector<ReceivedDrive>& drives, std::int64_t from_us, std::int64_t to_us) {
  std::int64_t last = from_us, gap = 0;
  for (const ReceivedDrive& d : drives) {
    if (d.at_us < from_us || d.at_us > to_us) continue;
    gap = std::max(gap, d.at_us - last);
    last = d.at_us;
  }
  return std::max(gap, to_us - last);
}

}  // namespace fogbot::fleettest
