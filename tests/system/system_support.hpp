#pragma once
// Support for system tests: real fogbot programs on 127.0.0.1, and an in-test operator that speaks the
// protocol through the same transport the console uses. Loops are bounded in time.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "protocol/clock_sync.hpp"
#include "protocol/keys.hpp"
#include "protocol/transport/endpoint.hpp"
#include "scenario/process.hpp"

#ifndef FOGBOT_BIN_DIR
#error "FOGBOT_BIN_DIR must be defined"
#endif

namespace fogbot::systest {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

inline std::string bin(const std::string& program) { return std::string(FOGBOT_BIN_DIR) + "/" + program; }

/// A UDP port that was free a moment ago on 127.0.0.1.
inline unsigned short free_port() {
  transport::asio::io_context io;
  transport::udp::socket s(io, transport::udp::endpoint(transport::asio::ip::make_address("127.0.0.1"), 0));
  return s.local_endpoint().port();
}

/// A temporary directory with a robot key (id 100) and an operator key (id 200).
struct KeyDir {
  fs::path dir;
  protocol::KeyFile robot{100, protocol::PeerRole::robot, protocol::generate_key()};
  protocol::KeyFile op{200, protocol::PeerRole::operator_console, protocol::generate_key()};
  explicit KeyDir(const std::string& name) {
    dir = fs::temp_directory_path() / ("fogbot-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "keys");
    protocol::write_key_file(dir / "keys/robot.key", robot, true);
    protocol::write_key_file(dir / "keys/operator.key", op, true);
  }
  ~KeyDir() { fs::remove_all(dir); }
  [[nodiscard]] std::string path(const std::string& leaf) const { return (dir / leaf).string(); }
};

inline nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json();
  return nlohmann::json::parse(in, nullptr, false);
}

/// An operator in the test process: registers with the server (sender `server_id`), keeps clock sync,
/// sends commands with the console's conventions, and records the latest telemetry of its robot.
class TestOperator {
 public:
  TestOperator(const protocol::KeyFile& key, const std::string& server, std::uint32_t robot_id,
               std::uint32_t server_id = 1)
      : key_(key), server_(transport::parse_endpoint(server)), robot_id_(robot_id) {
    keys_.add(server_id, protocol::PeerRole::server, key.key);
    endpoint_ = std::make_unique<transport::Endpoint>(
        io_, transport::parse_endpoint("127.0.0.1:0"), keys_, key.id,
        [this](const protocol::Packet& p, const transport::udp::endpoint&) { on_packet(p); });
  }

  /// Runs the network for `d`, sending the held drive command at 50 Hz, hello until accepted and pings.
  void run_for(std::chrono::milliseconds d) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end) {
      const std::int64_t t = transport::now_us();
      if (!accepted_ && t >= next_hello_) {
        next_hello_ = t + 200'000;
        send(protocol::Hello{protocol::PeerRole::operator_console, robot_id_, "systest"});
      }
      if (t >= next_ping_) {
        next_ping_ = t + 100'000;
        send(protocol::Ping{++ping_id_});
      }
      if (holding_ && t >= next_drive_) {
        next_drive_ = t + 20'000;
        send(protocol::Drive{protocol::CommandSource::teleop, true, 300, linear_, yaw_, 0.0F, ++seq_, t});
      }
      io_.run_for(2ms);
      io_.restart();
    }
  }
  /// Runs until `pred` holds or `limit` passes; returns whether it held.
  bool run_until(const std::function<bool()>& pred, std::chrono::milliseconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
      if (pred()) return true;
      run_for(10ms);
    }
    return pred();
  }
  void hold(float linear_mps, float yaw_radps) {
    holding_ = true;
    linear_ = linear_mps;
    yaw_ = yaw_radps;
  }
  /// Stops sending drive commands without a stop: as if the operator's process died.
  void go_silent() { holding_ = false; }
  void explicit_stop() {
    holding_ = false;
    ++seq_;
    for (std::uint8_t i = 0; i < 3; ++i) send(protocol::Stop{protocol::CommandSource::teleop, i, seq_, transport::now_us()});
  }
  void estop() {
    holding_ = false;
    for (std::uint8_t i = 0; i < 3; ++i) send(protocol::EStop{i, transport::now_us()});
  }
  void estop_release() {
    for (std::uint8_t i = 0; i < 3; ++i) send(protocol::EStopRelease{i, transport::now_us()});
  }
  void send(const protocol::Message& m) { endpoint_->send(server_, key_.key, m); }
  void reregister() { accepted_ = false; }

  [[nodiscard]] bool accepted() const { return accepted_; }
  [[nodiscard]] bool synced() const { return clock_.valid(); }
  [[nodiscard]] const std::optional<protocol::Telemetry>& telemetry() const { return telemetry_; }
  [[nodiscard]] std::uint64_t telemetry_count() const { return telemetry_count_; }
  [[nodiscard]] const std::vector<protocol::Event>& events() const { return events_; }
  [[nodiscard]] const std::optional<protocol::PickupStatus>& pickup() const { return pickup_; }
  [[nodiscard]] std::uint64_t detections() const { return detections_; }
  /// The first kMaxKeptDetections detections received, in order.
  [[nodiscard]] const std::vector<protocol::Detections>& detection_log() const { return detection_log_; }
  static constexpr std::size_t kMaxKeptDetections = 512;
  /// Pickup statuses received with a final phase (done or failed).
  [[nodiscard]] std::uint64_t final_pickup_statuses() const { return final_pickup_statuses_; }

 private:
  void on_packet(const protocol::Packet& p) {
    if (const auto* ack = std::get_if<protocol::HelloAck>(&p.message)) accepted_ = ack->result == protocol::HelloResult::accepted;
    if (const auto* ping = std::get_if<protocol::Ping>(&p.message)) send(protocol::Pong{ping->ping_id, p.header.send_time_us, transport::now_us()});
    if (const auto* pong = std::get_if<protocol::Pong>(&p.message)) {
      clock_.add(pong->ping_send_time_us, pong->ping_recv_time_us, p.header.send_time_us, transport::now_us());
    }
    if (const auto* t = std::get_if<protocol::Telemetry>(&p.message)) {
      telemetry_ = *t;
      ++telemetry_count_;
    }
    if (const auto* e = std::get_if<protocol::Event>(&p.message)) events_.push_back(*e);
    if (const auto* s = std::get_if<protocol::PickupStatus>(&p.message)) {
      pickup_ = *s;
      if (s->phase == protocol::PickupPhase::done || s->phase == protocol::PickupPhase::failed) ++final_pickup_statuses_;
    }
    if (const auto* d = std::get_if<protocol::Detections>(&p.message)) {
      ++detections_;
      if (detection_log_.size() < kMaxKeptDetections) detection_log_.push_back(*d);
    }
  }

  transport::asio::io_context io_;
  protocol::KeyFile key_;
  transport::udp::endpoint server_;
  std::uint32_t robot_id_;
  protocol::Keyring keys_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  protocol::ClockSync clock_;
  bool accepted_ = false, holding_ = false;
  float linear_ = 0, yaw_ = 0;
  std::uint64_t seq_ = 0;
  std::uint32_t ping_id_ = 0;
  std::int64_t next_hello_ = 0, next_ping_ = 0, next_drive_ = 0;
  std::optional<protocol::Telemetry> telemetry_;
  std::uint64_t telemetry_count_ = 0;
  std::vector<protocol::Event> events_;
  std::optional<protocol::PickupStatus> pickup_;
  std::uint64_t detections_ = 0;
  std::vector<protocol::Detections> detection_log_;
  std::uint64_t final_pickup_statuses_ = 0;
};

/// fogbot-server and fogbot-edge (simulated robot) on fresh ports.
struct System {
  KeyDir keys;
  unsigned short port = free_port();
  std::string server_addr = "127.0.0.1:" + std::to_string(port);
  std::unique_ptr<scenario::ChildProcess> server, edge;

  explicit System(const std::string& name) : keys(name) {}
  void start_server(std::vector<std::string> extra = {}) {
    std::vector<std::string> args{"--listen", server_addr, "--keys", keys.path("keys"), "--report", keys.path("server.json")};
    args.insert(args.end(), extra.begin(), extra.end());
    server = std::make_unique<scenario::ChildProcess>(scenario::SpawnSpec{"server", bin("fogbot-server"), args, keys.path("server.log")});
  }
  void start_edge(const std::string& scene, std::vector<std::string> extra = {}) {
    std::vector<std::string> args{"--server", server_addr, "--key", keys.path("keys/robot.key"), "--scene", scene,
                                  "--report", keys.path("edge.json")};
    args.insert(args.end(), extra.begin(), extra.end());
    edge = std::make_unique<scenario::ChildProcess>(scenario::SpawnSpec{"edge", bin("fogbot-edge"), args, keys.path("edge.log")});
  }
  nlohmann::json stop_edge() {
    if (edge) edge->terminate(5000ms);
    return read_json(keys.path("edge.json"));
  }
  nlohmann::json stop_server() {
    if (server) server->terminate(5000ms);
    return read_json(keys.path("server.json"));
  }
  std::string logs() const {
    std::string out;
    for (const char* f : {"server.log", "edge.log"}) {
      std::ifstream in(keys.path(f));
      out += std::string("--- ") + f + "\n" + std::string(std::istreambuf_iterator<char>(in), {});
    }
    return out;
  }
};

}  // namespace fogbot::systest
