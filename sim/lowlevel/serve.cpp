#include "sim/lowlevel/serve.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <iostream>

#include "protocol/frame_assembly.hpp"
#include "protocol/transport/run_loop.hpp"
#include "sim/lowlevel/arm_wire.hpp"
#include "sim/lowlevel/scenes.hpp"

namespace fogbot::sim {
namespace {
void log(const std::string& line) { std::cerr << "fogbot-sim: " << line << std::endl; }

double toward_zero(double value, double step) {
  if (std::abs(value) <= step) return 0.0;
  return value - std::copysign(step, value);
}
}  // namespace

LowLevelServer::LowLevelServer(transport::asio::io_context& io, const ServeConfig& config)
    : config_(config),
      world_(std::make_unique<World>(config.scene)),
      start_us_(transport::now_us()),
      tick_(io, config.tick_us, [this](std::int64_t t) { tick(t); }) {
  last_tick_us_ = start_us_;
  command_.height_m = config.scene.start_height_m;
  keys_.add(config.key.id, protocol::PeerRole::low_level, config.key.key);
  endpoint_ = std::make_unique<transport::Endpoint>(
      io, config.listen, keys_, config.key.id, [this](const protocol::Packet& p, const transport::udp::endpoint& from) {
        const auto* c = std::get_if<protocol::BalancerCommand>(&p.message);
        if (c == nullptr) return;
        if (!edge_) log("edge connected from " + transport::to_string(from));
        edge_ = from;
        command_.linear_mps = c->linear_mps;
        command_.yaw_rate_radps = c->yaw_rate_radps;
        command_.height_m = c->height_m;
        if (c->arm_action && c->arm_seq != last_arm_seq_) {
          last_arm_seq_ = c->arm_seq;
          pending_arm_ = from_wire(*c->arm_action);
        }
        last_command_us_ = transport::now_us();
        if (timed_out_) log("commands flowing");
        timed_out_ = false;
        ++commands_;
      });
  log("serving the low-level controller on " + transport::to_string(endpoint_->local_endpoint()));
}

void LowLevelServer::shutdown() {
  stopping_ = true;
  tick_.stop();
  endpoint_->close();
}

void LowLevelServer::tick(std::int64_t t) {
  // After a stall the schedule resynchronises instead of bursting, and the physics steps at most 50 ms.
  const std::int64_t dt = std::min<std::int64_t>(t - last_tick_us_, 50'000);
  last_tick_us_ = t;
  // The edge is gone: bring the robot to rest ourselves, keeping it balanced.
  if (!timed_out_ && t - last_command_us_ > config_.command_timeout_us) {
    timed_out_ = true;
    ++timeouts_;
    log("no command for " + std::to_string(config_.command_timeout_us / 1000) + " ms: ramping to rest");
  }
  if (timed_out_) {
    const double s = static_cast<double>(dt) * 1e-6;
    command_.linear_mps = toward_zero(command_.linear_mps, config_.timeout_decel_mps2 * s);
    command_.yaw_rate_radps = toward_zero(command_.yaw_rate_radps, config_.timeout_yaw_decel_radps2 * s);
  }
  BalancerCommand cmd = command_;
  cmd.arm = pending_arm_;  // an action starts on a change of `arm`: send it for one tick, then none
  pending_arm_ = ArmAction::none;
  world_->set_command(cmd);
  if (dt > 0) world_->step(dt);
  const RobotState s = world_->state();
  const auto truth = world_->truth();
  fell_ = fell_ || truth.fallen;
  peak_lean_rad_ = std::max(peak_lean_rad_, std::abs(truth.true_lean_rad));
  if (edge_) {
    protocol::BalancerState m;
    m.robot_time_us = t;
    copy_reported_motion(s, m);
    m.fell = s.fallen;
    m.arm_phase = to_wire(s.arm);
    m.box_grasped = s.box_grasped;
    endpoint_->send(*edge_, config_.key.key, m);
    if (world_->camera_due()) {
      const CameraFrame frame = world_->render();
      std::vector<std::uint8_t> jpeg;
      cv::imencode(".jpg", frame.image, jpeg, {cv::IMWRITE_JPEG_QUALITY, config_.jpeg_quality});
      const protocol::FrameInfo info{++frame_id_, t, static_cast<std::uint16_t>(frame.image.cols),
                                     static_cast<std::uint16_t>(frame.image.rows)};
      if (protocol::for_each_fragment(info, jpeg, [&](const protocol::FrameFragment& f) {
            endpoint_->send(*edge_, config_.key.key, f);
          }) > 0) {
        ++frames_;
      }
    }
  }
  if (config_.duration_s > 0 && static_cast<double>(t - start_us_) * 1e-6 >= config_.duration_s) shutdown();
}

nlohmann::json LowLevelServer::report() const {
  const auto t = world_->truth();
  return {{"program", "fogbot-sim"},
          {"mode", "serve"},
          {"fell", fell_},
          {"peak_lean_rad", peak_lean_rad_},
          {"commands", commands_},
          {"command_timeouts", timeouts_},
          {"frames_sent", frames_},
          {"box_clear_max_s", t.box_clear_max_s},
          {"sim_time_s", static_cast<double>(t.time_us) * 1e-6},
          {"datagrams", {{"received", endpoint_->receiver().accepted()}, {"rejected", endpoint_->receiver().rejected_total()}}}};
}

int run_serve(const std::string& listen, const std::string& key_path, const std::string& scene, std::uint64_t seed,
              double duration_s, const std::string& report_path, BalanceLaw law) {
  ServeConfig config;
  config.listen = transport::parse_endpoint(listen);
  try {
    config.key = protocol::read_key_file(key_path);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  if (config.key.role != protocol::PeerRole::low_level) throw std::invalid_argument(key_path + " is not a low-level key");
  config.scene = make_scene(scene, seed);
  config.scene.controller.law = law;
  if (duration_s < 0) throw std::invalid_argument("--duration-s must be >= 0");
  config.duration_s = duration_s;
  transport::asio::io_context io;
  LowLevelServer server(io, config);
  transport::run_until_stopped(io, server);
  const auto report = server.report();
  if (!report_path.empty()) std::ofstream(report_path) << report.dump(2) << "\n";
  log("stopped");
  return report["fell"].get<bool>() ? 1 : 0;
}

}  // namespace fogbot::sim
