#include "sim/serial/serial_emulator.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "protocol/transport/run_loop.hpp"

namespace fogbot::sim {
namespace {

void log(const std::string& line) { std::cerr << "fogbot-serial-emulator: " << line << std::endl; }

ArmAction arm_of(std::uint8_t action) {
  switch (action) {
    case FOGBOT_LINK_ARM_GRASP: return ArmAction::grasp;
    case FOGBOT_LINK_ARM_RELEASE: return ArmAction::release;
    case FOGBOT_LINK_ARM_CLAP: return ArmAction::clap;
    case FOGBOT_LINK_ARM_DISCO: return ArmAction::disco;
    default: return ArmAction::none;
  }
}

std::uint8_t to_link(ArmPhase phase) {
  switch (phase) {
    case ArmPhase::idle: return FOGBOT_LINK_PHASE_IDLE;
    case ArmPhase::moving: return FOGBOT_LINK_PHASE_MOVING;
    case ArmPhase::closing: return FOGBOT_LINK_PHASE_CLOSING;
    case ArmPhase::lifting: return FOGBOT_LINK_PHASE_LIFTING;
    case ArmPhase::holding: return FOGBOT_LINK_PHASE_HOLDING;
    case ArmPhase::releasing: return FOGBOT_LINK_PHASE_RELEASING;
    case ArmPhase::failed: return FOGBOT_LINK_PHASE_FAILED;
    case ArmPhase::preset: return FOGBOT_LINK_PHASE_PRESET;
  }
  return FOGBOT_LINK_PHASE_IDLE;
}

fogbot_controller_config library_config(const SerialEmulatorConfig& config, const World& world) {
  fogbot_controller_config c;
  fogbot_controller_default_config(&c);
  c.command_lifetime_us = config.command_lifetime_us;
  const auto& model = world.config().controller.model;
  c.min_height_m = static_cast<float>(model.min_height_m());
  c.max_height_m = static_cast<float>(model.max_height_m());
  c.start_height_m = static_cast<float>(config.scene.start_height_m);
  return c;
}

SerialEmulatorConfig validated(const SerialEmulatorConfig& config) {
  config.validate();
  return config;
}

ByteFaultConfig faults(const SerialEmulatorConfig& config, std::uint64_t stream) {
  ByteFaultConfig f;
  f.rate = config.fault_rate;
  f.seed = config.seed * 2 + stream;
  return f;
}

}  // namespace

void SerialEmulatorConfig::validate() const {
  if (!(duration_s >= 0)) throw std::invalid_argument("--duration-s must be >= 0");
  if (command_lifetime_us < 10'000 || command_lifetime_us > 10'000'000) {
    throw std::invalid_argument("--lifetime-ms must be within [10, 10000]");
  }
  if (!(fault_rate >= 0 && fault_rate <= 1)) throw std::invalid_argument("--faults must be within [0, 1]");
  if (tick_us <= 0) throw std::invalid_argument("tick_us must be > 0");
}

SerialEmulator::SerialEmulator(transport::asio::io_context& io, const SerialEmulatorConfig& config)
    : config_(validated(config)),
      world_(std::make_unique<World>(config.scene)),
      master_(io),
      tx_faults_(faults(config, 0)),
      rx_faults_(faults(config, 1)),
      start_us_(transport::now_us()),
      last_tick_us_(start_us_),
      tick_(io, config.tick_us, [this](std::int64_t t) { tick(t); }) {
  const fogbot_controller_config c = library_config(config_, *world_);
  if (const char* bad = fogbot_controller_init(&controller_, &c, controller_time(start_us_))) {
    throw std::invalid_argument(std::string("the controller library refuses ") + bad);
  }
  open_pty();
}

SerialEmulator::~SerialEmulator() {
  boost::system::error_code ignored;
  master_.close(ignored);
}

void SerialEmulator::open_pty() {
  pty_ = std::make_unique<PseudoTerminal>();
  slave_path_ = pty_->slave_path();
  if (!config_.link_path.empty()) pty_->link_at(config_.link_path);
  master_.assign(pty_->release_master());
  std::cout << "PTY " << slave_path_ << std::endl;
  log("controller on " + slave_path_ + (config_.link_path.empty() ? "" : " (linked at " + config_.link_path + ")"));
  start_read();
}

void SerialEmulator::unplug() {
  if (!pty_) return;
  ++generation_;
  ++unplugs_;
  writing_ = false;
  boost::system::error_code ignored;
  master_.close(ignored);
  pty_.reset();
  log("unplugged");
}

void SerialEmulator::plug_in() {
  if (pty_) return;
  open_pty();
  log("plugged in");
}

void SerialEmulator::shutdown() {
  stopping_ = true;
  tick_.stop();
  unplug();
}

void SerialEmulator::start_read() {
  const std::uint64_t generation = generation_;
  master_.async_read_some(transport::asio::buffer(rx_), [this, generation](const boost::system::error_code& ec, std::size_t n) {
    if (generation != generation_) return;
    if (ec) {
      // EIO: no process holds the slave open right now (our own descriptor of it was closed, or the
      // kernel reports the other side gone). The cable is still in: wait for the edge to come back.
      if (ec != transport::asio::error::operation_aborted) {
        auto timer = std::make_shared<transport::asio::steady_timer>(master_.get_executor(), std::chrono::milliseconds(50));
        timer->async_wait([this, generation, timer](const boost::system::error_code&) {
          if (generation == generation_) start_read();
        });
      }
      return;
    }
    bytes_received_ += n;
    const auto bytes = rx_faults_.apply(std::span<const std::uint8_t>(rx_.data(), n));
    fogbot_controller_receive(&controller_, bytes.data(), bytes.size(), controller_time(transport::now_us()));
    start_read();
  });
}

void SerialEmulator::write(const std::uint8_t* bytes, std::size_t n) {
  if (!pty_ || n == 0) return;
  if (writing_) {
    ++write_skips_;  // the edge is not reading: this tick's frames are dropped, not queued
    return;
  }
  const auto faulted = tx_faults_.apply(std::span<const std::uint8_t>(bytes, n));
  const std::size_t m = std::min(faulted.size(), tx_.size());
  std::copy_n(faulted.begin(), m, tx_.begin());
  writing_ = true;
  const std::uint64_t generation = generation_;
  transport::asio::async_write(master_, transport::asio::buffer(tx_.data(), m),
                               [this, generation](const boost::system::error_code& ec, std::size_t written) {
                                 if (generation != generation_) return;
                                 writing_ = false;
                                 if (!ec) bytes_sent_ += written;
                               });
}

void SerialEmulator::tick(std::int64_t t) {
  // After a stall the physics steps at most 50 ms, as fogbot-sim --serve does.
  const std::int64_t dt = std::min<std::int64_t>(t - last_tick_us_, 50'000);
  last_tick_us_ = t;
  const std::uint32_t now = controller_time(t);
  const fogbot_setpoint sp = fogbot_controller_step(&controller_, now);
  if (sp.command_state != last_command_state_) {
    if (sp.command_state == FOGBOT_LINK_COMMAND_EXPIRED) {
      log("no command for " + std::to_string(config_.command_lifetime_us / 1000) + " ms: coming to rest");
    }
    if (sp.command_state == FOGBOT_LINK_COMMAND_FRESH) log("commands flowing");
    last_command_state_ = sp.command_state;
  }
  BalancerCommand command;
  command.linear_mps = sp.linear_mps;
  command.yaw_rate_radps = sp.yaw_rate_radps;
  command.height_m = sp.height_m;
  command.arm = arm_of(sp.arm_action);
  world_->set_command(command);
  if (dt > 0) world_->step(dt);
  const RobotState s = world_->state();
  const auto truth = world_->truth();
  fell_ = fell_ || truth.fallen;
  peak_lean_rad_ = std::max(peak_lean_rad_, std::abs(truth.true_lean_rad));

  fogbot_link_state m{};
  m.controller_time_us = now;
  copy_reported_motion(s, m);
  m.fell = s.fallen ? 1 : 0;
  m.box_grasped = s.box_grasped ? 1 : 0;
  m.arm_phase = to_link(s.arm);
  std::array<std::uint8_t, 2 * FOGBOT_LINK_MAX_WIRE_BYTES> out{};
  std::size_t n = fogbot_controller_build_state(&controller_, &m, out.data(), FOGBOT_LINK_MAX_WIRE_BYTES);
  n += fogbot_controller_build_stats(&controller_, now, out.data() + n, FOGBOT_LINK_MAX_WIRE_BYTES);
  write(out.data(), n);
  if (config_.duration_s > 0 && static_cast<double>(t - start_us_) * 1e-6 >= config_.duration_s) shutdown();
}

nlohmann::json SerialEmulator::report() const {
  const auto t = world_->truth();
  const fogbot_link_counters& d = controller_.decoder.counters;
  const fogbot_controller_counters& c = controller_.counters;
  const auto& tf = tx_faults_.counters();
  const auto& rf = rx_faults_.counters();
  return {{"program", "fogbot-serial-emulator"},
          {"fell", fell_},
          {"peak_lean_rad", peak_lean_rad_},
          {"speed_at_exit_mps", t.forward_speed_mps},
          {"sim_time_s", static_cast<double>(t.time_us) * 1e-6},
          {"commands", c.commands},
          {"commands_rejected", c.commands_rejected},
          {"commands_clamped", c.commands_clamped},
          {"lifetime_expiries", c.lifetime_expiries},
          {"arm_actions", c.arm_actions},
          {"received",
           {{"bytes", d.bytes}, {"frames", d.frames}, {"crc_errors", d.crc_errors}, {"framing_errors", d.framing_errors},
            {"bad_frames", d.bad_frames}, {"drops", d.drops}, {"seq_restarts", d.seq_restarts}, {"resyncs", d.resyncs}}},
          {"bytes_sent", bytes_sent_},
          {"bytes_read", bytes_received_},
          {"write_skips", write_skips_},
          {"unplugs", unplugs_},
          {"faults", {{"sent_hit", tf.hit}, {"received_hit", rf.hit}}}};
}

int run_serial_emulator(const SerialEmulatorConfig& config, const std::string& report_path) {
  transport::asio::io_context io;
  SerialEmulator emulator(io, config);
  // SIGUSR1 pulls the cable out, or puts it back.
  transport::asio::signal_set cable(io, SIGUSR1);
  std::function<void()> arm_cable = [&] {
    cable.async_wait([&](const boost::system::error_code& ec, int) {
      if (ec) return;
      if (emulator.plugged()) {
        emulator.unplug();
      } else {
        emulator.plug_in();
      }
      arm_cable();
    });
  };
  arm_cable();
  transport::run_until_stopped(io, emulator);
  cable.cancel();
  const auto report = emulator.report();
  if (!report_path.empty()) {
    std::ofstream out(report_path);
    out << report.dump(2) << "\n";
    out.close();
    if (!out) {
      log("cannot write the report to " + report_path);
      return 1;
    }
  }
  log("stopped");
  return report["fell"].get<bool>() ? 1 : 0;
}

}  // namespace fogbot::sim
