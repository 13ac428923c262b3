// A fake fogbot-server and robot for the console's program tests: answers hello and pings, plays a
// robot that follows the console's commands (drive -> active and moving, stop -> stopped, e-stop ->
// latched, pickup start -> a pickup that succeeds after --pickup-s), sends telemetry at 20 Hz and a
// synthetic camera frame with a tag detection at 5 Hz. At exit (SIGINT/SIGTERM or --duration-s) it
// writes the commands it received as JSON to --report, with the gaps between the drives it received
// (the console's send timing as the link sees it). As a relay node of a fleet: its sender id (--id),
// the robots it lists to an operator bound to no robot (--robots, for --list), and a relay_moved
// event some time after the first hello (--relay-moved-after-s).
//   fake_server --listen 127.0.0.1:PORT --key OPERATOR.key [--report FILE] [--pickup-s 1] [--port-file F]
//               [--id 1] [--robots 0] [--relay-moved-after-s 0]
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>

#include "common/cli.hpp"
#include "common/percentiles.hpp"
#include "common/percentiles_json.hpp"
#include "protocol/frame_assembly.hpp"
#include "protocol/transport/endpoint.hpp"

namespace {

using namespace fogbot;

class FakeServer {
 public:
  struct Fleet {
    std::uint32_t id = 1;               // this node's sender id
    std::uint16_t robots = 0;           // robots 1001.. listed as attached here
    double relay_moved_after_s = 0;     // 0: never
  };

  FakeServer(transport::asio::io_context& io, const transport::udp::endpoint& listen,
             const protocol::KeyFile& key, double pickup_s, double duration_s, Fleet fleet)
      : key_(key), timer_(io), pickup_s_(pickup_s), duration_s_(duration_s), fleet_(fleet) {
    keys_.add(key.id, key.role, key.key);
    endpoint_ = std::make_unique<transport::Endpoint>(
        io, listen, keys_, fleet.id,
        [this](const protocol::Packet& p, const transport::udp::endpoint& from) { on_packet(p, from); });
    endpoint_->use_kernel_receive_time();  // the drive gaps are the console's, not this process's waits
    start_us_ = transport::now_us();
    std::cerr << "fake_server: listening on " << transport::to_string(endpoint_->local_endpoint()) << "\n";
    schedule();
  }

  void stop() {
    stopped_ = true;
    timer_.cancel();
    endpoint_->close();
  }
  [[nodiscard]] bool stopped() const { return stopped_; }
  [[nodiscard]] unsigned port() const { return endpoint_->local_endpoint().port(); }

  nlohmann::json report() const {
    return {{"received", counts_}, {"stop_copies_max", stop_copies_max_},
            {"estop_latched", estopped_}, {"drive_max_linear_mps", drive_max_},
            {"hello", hello_}, {"pongs", pongs_}, {"list_requests", list_requests_},
            {"drive_gap_ms", stats::to_json(stats::summarize(drive_gaps_ms_),
                                            {stats::Stat::median, stats::Stat::p99, stats::Stat::max})}};
  }

 private:
  void send(const protocol::Message& m) {
    if (operator_) endpoint_->send(*operator_, key_.key, m);
  }

  void on_packet(const protocol::Packet& packet, const transport::udp::endpoint& from) {
    const std::int64_t t = transport::now_us();
    operator_ = from;
    counts_[protocol::to_string(protocol::type_of(packet.message))] =
        counts_.value(protocol::to_string(protocol::type_of(packet.message)), 0) + 1;
    std::visit(
        [&](const auto& m) {
          using M = std::decay_t<decltype(m)>;
          if constexpr (std::is_same_v<M, protocol::Hello>) {
            ++hello_;
            if (!first_hello_us_) first_hello_us_ = t;
            send(protocol::HelloAck{protocol::HelloResult::accepted, m.robot_id, 5000});
          } else if constexpr (std::is_same_v<M, protocol::ListRequest>) {
            ++list_requests_;
            send(list_page(m));
          } else if constexpr (std::is_same_v<M, protocol::Ping>) {
            send(protocol::Pong{m.ping_id, packet.header.send_time_us, t});
          } else if constexpr (std::is_same_v<M, protocol::Pong>) {
            ++pongs_;
          } else if constexpr (std::is_same_v<M, protocol::Drive>) {
            // The console's send timing as the link sees it: the gaps between drives (50 Hz: 20 ms).
            const std::int64_t arrived_us = endpoint_->receive_time_us() != 0 ? endpoint_->receive_time_us() : t;
            if (last_drive_us_ != 0 && drive_gaps_ms_.size() < kMaxDriveGaps) {
              drive_gaps_ms_.push_back(static_cast<double>(arrived_us - last_drive_us_) * 1e-3);
            }
            last_drive_us_ = arrived_us;
            if (!estopped_) {
              linear_ = m.linear_mps;
              yaw_ = m.yaw_rate_radps;
              height_ += m.height_rate_mps * 0.02f;
              drive_until_us_ = t + 250'000;  // the paper's 250 ms window
              drive_max_ = std::max(drive_max_, static_cast<double>(m.linear_mps));
            }
          } else if constexpr (std::is_same_v<M, protocol::Stop>) {
            stop_copies_max_ = std::max<int>(stop_copies_max_, m.copy + 1);
            drive_until_us_ = 0;
          } else if constexpr (std::is_same_v<M, protocol::EStop>) {
            if (!estopped_) send(protocol::Event{protocol::EventCode::estop_latched, "fake"});
            estopped_ = true;
            drive_until_us_ = 0;
          } else if constexpr (std::is_same_v<M, protocol::EStopRelease>) {
            if (estopped_) send(protocol::Event{protocol::EventCode::estop_released, "fake"});
            estopped_ = false;
          } else if constexpr (std::is_same_v<M, protocol::Mode>) {
            if (m.mode == protocol::ModeKind::start_pickup && !pickup_until_us_) {
              pickup_until_us_ = t + static_cast<std::int64_t>(pickup_s_ * 1e6);
              pickup_id_ = m.origin_seq;  // as the real server: its statuses name the start
              send(protocol::Event{protocol::EventCode::pickup_started, ""});
            } else if (m.mode == protocol::ModeKind::cancel_pickup && pickup_until_us_) {
              pickup_until_us_.reset();
              send(protocol::Event{protocol::EventCode::pickup_cancelled_by_operator, ""});
            }
          }
        },
        packet.message);
  }

  // Robots 1001.. from m.first on, a page of at most kMaxListEntries.
  protocol::RobotList list_page(const protocol::ListRequest& m) const {
    protocol::RobotList list;
    list.request_id = m.request_id;
    list.first = m.first;
    list.total = fleet_.robots;
    for (std::uint32_t i = m.first; i < fleet_.robots && list.count < protocol::kMaxListEntries; ++i) {
      list.entries[list.count++] =
          protocol::RobotListEntry{1001 + i, fleet_.id, protocol::RobotLinkState::online, 10.0F, 20.0F};
    }
    return list;
  }

  void schedule() {
    if (stopped_) return;
    timer_.expires_after(std::chrono::milliseconds(50));
    timer_.async_wait([this](boost::system::error_code ec) {
      if (ec || stopped_) return;
      tick();
      schedule();
    });
  }

  void tick() {
    const std::int64_t t = transport::now_us();
    ++ticks_;
    const bool driving = t < drive_until_us_ && !estopped_;
    protocol::Telemetry telemetry;
    telemetry.robot_time_us = t;
    telemetry.liveness_state = estopped_ ? protocol::LivenessState::estopped
                               : driving ? protocol::LivenessState::active
                                         : protocol::LivenessState::stopped;
    telemetry.estopped = estopped_;
    telemetry.pickup_active = pickup_until_us_.has_value();
    telemetry.linear_mps = driving ? linear_ : 0.0f;
    telemetry.yaw_rate_radps = driving ? yaw_ : 0.0f;
    telemetry.height_m = height_;
    telemetry.lean_rad = driving ? 0.05f : 0.0f;
    telemetry.teleop.window_ms = 250;
    send(telemetry);
    if (pickup_until_us_) {
      protocol::PickupStatus status;
      status.pickup_id = pickup_id_;
      const bool done = t >= *pickup_until_us_;
      status.phase = done ? protocol::PickupPhase::done : protocol::PickupPhase::approach;
      status.tag_id = 0;
      status.size_px = 60;
      status.target_size_px = 80;
      status.elapsed_s = 1;
      send(status);
      if (done) {
        send(protocol::Event{protocol::EventCode::pickup_succeeded, "fake grasp"});
        pickup_until_us_.reset();
      }
    }
    if (ticks_ % 4 == 0) send_frame(t);
    if (fleet_.relay_moved_after_s > 0 && first_hello_us_ && !relay_moved_sent_ &&
        static_cast<double>(t - *first_hello_us_) * 1e-6 >= fleet_.relay_moved_after_s) {
      relay_moved_sent_ = true;
      send(protocol::Event{protocol::EventCode::relay_moved, "robot 1001 is now on node 3"});
    }
    if (ticks_ % 20 == 0) send(protocol::Ping{++ping_id_});
    if (duration_s_ > 0 && static_cast<double>(t - start_us_) * 1e-6 > duration_s_) stop();
  }

  void send_frame(std::int64_t t) {
    cv::Mat image(120, 160, CV_8UC1, cv::Scalar(70));
    cv::rectangle(image, cv::Rect(60, 40, 40, 40), cv::Scalar(230), cv::FILLED);
    std::vector<std::uint8_t> jpeg;
    cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
    const protocol::FrameInfo info{++frame_id_, t, 160, 120};
    protocol::for_each_fragment(info, jpeg, [this](const protocol::FrameFragment& f) { send(f); });
    protocol::Detections d;
    d.frame_id = frame_id_;
    d.width_px = 160;
    d.height_px = 120;
    d.count = 1;
    d.tags[0].corners_px = {60, 40, 100, 40, 100, 80, 60, 80};
    d.tags[0].centre_x_px = 80;
    d.tags[0].centre_y_px = 60;
    d.tags[0].size_px = 40;
    send(d);
  }

  protocol::KeyFile key_;
  protocol::Keyring keys_;
  transport::asio::steady_timer timer_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  std::optional<transport::udp::endpoint> operator_;
  double pickup_s_;
  double duration_s_;
  std::int64_t start_us_ = 0;
  bool stopped_ = false;
  std::uint64_t ticks_ = 0;
  std::uint32_t ping_id_ = 0;
  std::uint32_t frame_id_ = 0;
  bool estopped_ = false;
  float linear_ = 0, yaw_ = 0, height_ = 0.5f;
  std::int64_t drive_until_us_ = 0;
  std::optional<std::int64_t> pickup_until_us_;
  std::uint64_t pickup_id_ = 0;  // the running pickup's start request (its origin_seq)
  nlohmann::json counts_ = nlohmann::json::object();
  int stop_copies_max_ = 0;
  double drive_max_ = 0;
  int hello_ = 0;
  int pongs_ = 0;
  static constexpr std::size_t kMaxDriveGaps = 1 << 20;
  std::int64_t last_drive_us_ = 0;
  std::vector<double> drive_gaps_ms_;
  Fleet fleet_;
  std::optional<std::int64_t> first_hello_us_;
  bool relay_moved_sent_ = false;
  int list_requests_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string listen = "127.0.0.1:0", key_path, report_path, port_file;
  double pickup_s = 1.0, duration_s = 0;
  FakeServer::Fleet fleet;
  fogbot::cli::Program program("fake_server", "A fake server + robot for fogbot-console's tests.");
  auto& app = program.app;
  app.add_option("--listen", listen, "HOST:PORT to listen on");
  app.add_option("--key", key_path, "the operator's key file")->required();
  app.add_option("--report", report_path, "write what was received here at exit");
  app.add_option("--port-file", port_file, "write the bound port here once listening");
  app.add_option("--pickup-s", pickup_s, "a started pickup succeeds after this long")->check(CLI::Range(0.0, 3600.0));
  app.add_option("--duration-s", duration_s, "exit after this long (0: until a signal)")->check(CLI::Range(0.0, 86400.0));
  app.add_option("--id", fleet.id, "this node's sender id")->check(CLI::Range(1U, 4294967295U));
  app.add_option("--robots", fleet.robots, "robots listed to an operator's ListRequest (ids 1001..)");
  app.add_option("--relay-moved-after-s", fleet.relay_moved_after_s,
                 "send a relay_moved event this long after the first hello (0: never)")
      ->check(CLI::Range(0.0, 3600.0));
  if (const auto status = program.parse(argc, argv)) return *status;
  transport::udp::endpoint listen_at;
  protocol::KeyFile key;
  try {
    listen_at = transport::parse_endpoint(listen);
    key = protocol::read_key_file(key_path);
  } catch (const std::exception& e) {
    return program.refuse(e);
  }
  try {
    transport::asio::io_context io;
    FakeServer server(io, listen_at, key, pickup_s, duration_s, fleet);
    if (!port_file.empty()) {
      std::ofstream(port_file + ".tmp") << server.port() << "\n";
      std::rename((port_file + ".tmp").c_str(), port_file.c_str());  // appears complete
    }
    transport::asio::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&](boost::system::error_code ec, int) {
      if (!ec) server.stop();
    });
    while (!server.stopped()) io.run_for(std::chrono::milliseconds(100));
    if (!report_path.empty()) std::ofstream(report_path) << server.report().dump(2) << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "fake_server: " << e.what() << "\n";
    return 1;
  }
}
