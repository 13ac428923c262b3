#include "edge_agent/serial_balancer.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <cmath>
#include <iostream>
#include <stdexcept>

#include "edge_agent/serial_wire.hpp"

namespace fogbot::edge {
namespace {

void log(const std::string& line) { std::cerr << "fogbot-edge: " << line << std::endl; }

nlohmann::json counters_json(const fogbot_link_counters& c) {
  return {{"bytes", c.bytes},           {"frames", c.frames}, {"crc_errors", c.crc_errors},
          {"framing_errors", c.framing_errors}, {"bad_frames", c.bad_frames}, {"drops", c.drops},
          {"seq_restarts", c.seq_restarts}, {"resyncs", c.resyncs}};
}

}  // namespace

SerialBalancer::SerialBalancer(transport::asio::io_context& io, const SerialBalancerConfig& config)
    : config_(config), port_(io), health_(config.link) {
  config_.device.validate();
  fogbot_link_decoder_init(&decoder_);
  const SerialOpenResult opened = open_serial_device(config_.device);
  if (opened.fd < 0) throw std::invalid_argument("--device " + opened.error);
  port_.assign(opened.fd);
  log("balancer on " + config_.device.path + " at " + std::to_string(config_.device.baud) + " baud, flow control " +
      to_string(config_.device.flow));
  start_read();
}

SerialBalancer::~SerialBalancer() {
  boost::system::error_code ignored;
  port_.close(ignored);
}

void SerialBalancer::start_read() {
  const std::uint64_t generation = generation_;
  port_.async_read_some(transport::asio::buffer(rx_), [this, generation](const boost::system::error_code& ec, std::size_t n) {
    on_read(ec, n, generation);
  });
}

void SerialBalancer::on_read(const boost::system::error_code& ec, std::size_t n, std::uint64_t generation) {
  if (generation != generation_) return;  // the port was closed (and perhaps reopened) since
  const std::int64_t now = transport::now_us();
  if (ec) {
    close_device(ec == transport::asio::error::eof ? "end of file" : ec.message(), now);
    return;
  }
  if (n > 0) health_.on_bytes(now);
  for (std::size_t i = 0; i < n; ++i) {
    fogbot_link_frame frame;
    if (fogbot_link_decoder_push(&decoder_, rx_[i], &frame) == FOGBOT_LINK_FRAME) on_frame(frame, now);
  }
  start_read();
}

void SerialBalancer::on_frame(const fogbot_link_frame& frame, std::int64_t now_us) {
  if (frame.type == FOGBOT_LINK_TYPE_STATE) {
    fogbot_link_state s;
    if (!fogbot_link_unpack_state(frame.payload, frame.payload_bytes, &s)) {
      ++counters_.states_refused;
      return;
    }
    ++counters_.states;
    report_ = robot_report_of(s, now_us);
    controller_command_state_ = s.command_state;
    fell_ = fell_ || report_->fell;
    peak_lean_rad_ = std::max(peak_lean_rad_, std::abs(report_->lean_rad));
    health_.on_state(s.command_state == FOGBOT_LINK_COMMAND_FRESH, now_us);
  } else if (frame.type == FOGBOT_LINK_TYPE_STATS) {
    fogbot_link_stats s;
    if (fogbot_link_unpack_stats(frame.payload, frame.payload_bytes, &s)) controller_stats_ = s;
    ++counters_.stats_frames;
    health_.on_frame(now_us);
  } else {
    // Our own command frames coming back: the line is looped (TX wired to RX), not a controller.
    if (counters_.unexpected_frames++ == 0) log("command frames come back from " + config_.device.path + ": is TX wired to RX?");
  }
}

void SerialBalancer::close_device(const std::string& reason, std::int64_t now_us) {
  ++generation_;
  writing_ = false;
  boost::system::error_code ignored;
  port_.close(ignored);
  // A half-received frame and the sequence are gone with the device; the counts stay.
  const fogbot_link_counters counts = decoder_.counters;
  fogbot_link_decoder_init(&decoder_);
  decoder_.counters = counts;
  health_.on_closed(now_us);
  last_reopen_error_.clear();
  log("balancer device " + config_.device.path + " closed (" + reason + "); reopening every " +
      std::to_string(config_.link.reopen_period_us / 1000) + " ms");
}

void SerialBalancer::try_reopen(std::int64_t now_us) {
  const SerialOpenResult opened = open_serial_device(config_.device);
  if (opened.fd < 0) {
    if (opened.error != last_reopen_error_) log("cannot reopen yet: " + opened.error);
    last_reopen_error_ = opened.error;
    return;
  }
  boost::system::error_code ec;
  port_.assign(opened.fd, ec);
  if (ec) {
    ::close(opened.fd);
    return;
  }
  health_.on_opened(now_us);
  log("balancer device " + config_.device.path + " reopened");
  start_read();
}

void SerialBalancer::command(const BalancerSetpoint& setpoint, std::int64_t now_us) {
  last_now_us_ = now_us;
  if (!health_.device_open()) {
    if (health_.reopen_due(now_us)) try_reopen(now_us);
    if (!health_.device_open()) return;
  }
  if (health_.garbage_warning_due(now_us)) {
    log("bytes arrive from " + config_.device.path + " but no frame decodes (" +
        std::to_string(decoder_.counters.crc_errors + decoder_.counters.framing_errors) +
        " discarded so far): does --baud " + std::to_string(config_.device.baud) + " match the controller's?");
  }
  send(setpoint);
}

void SerialBalancer::send(const BalancerSetpoint& setpoint) {
  if (writing_) {
    ++counters_.skipped_busy;
    return;
  }
  const fogbot_link_command m = to_link_command(setpoint);
  const std::size_t n = fogbot_link_encode_command(tx_seq_, &m, tx_.data(), tx_.size());
  // A driver queue that still holds two frames means the line is not draining (flow control held,
  // a stalled USB adapter): queueing more would only deliver stale commands later.
  int queued = 0;
  if (::ioctl(port_.native_handle(), TIOCOUTQ, &queued) == 0 && queued > static_cast<int>(2 * n)) {
    ++counters_.skipped_backlog;
    return;
  }
  ++tx_seq_;
  writing_ = true;
  const std::uint64_t generation = generation_;
  transport::asio::async_write(port_, transport::asio::buffer(tx_.data(), n),
                               [this, generation](const boost::system::error_code& ec, std::size_t written) {
                                 if (generation != generation_) return;
                                 writing_ = false;
                                 if (ec) {
                                   ++counters_.write_errors;
                                   return;  // the read side sees the device go and closes it
                                 }
                                 ++counters_.frames_sent;
                                 counters_.bytes_sent += written;
                               });
}

nlohmann::json SerialBalancer::truth() const {
  return {{"fell", fell_}, {"peak_lean_rad", peak_lean_rad_}, {"link_states", counters_.states}};
}

nlohmann::json SerialBalancer::link_report() const {
  const auto& h = health_.counters();
  nlohmann::json controller = nullptr;
  if (controller_stats_) {
    const fogbot_link_stats& s = *controller_stats_;
    controller = {{"frames", s.frames},   {"crc_errors", s.crc_errors},           {"framing_errors", s.framing_errors},
                  {"drops", s.drops},     {"resyncs", s.resyncs},                 {"lifetime_expiries", s.lifetime_expiries},
                  {"commands_rejected", s.commands_rejected}};
  }
  return {{"kind", "serial"},
          {"device", config_.device.path},
          {"baud", config_.device.baud},
          {"flow", to_string(config_.device.flow)},
          {"connected", connected()},
          {"down_reason", to_string(health_.why_down(last_now_us_))},
          {"closes", h.closes},
          {"reopen_attempts", h.reopen_attempts},
          {"reopens", h.reopens},
          {"garbage_warnings", h.garbage_warnings},
          {"controller_command_state", command_state_name(controller_command_state_)},
          {"received", counters_json(decoder_.counters)},
          {"states", counters_.states},
          {"states_refused", counters_.states_refused},
          {"stats_frames", counters_.stats_frames},
          {"unexpected_frames", counters_.unexpected_frames},
          {"sent", {{"frames", counters_.frames_sent}, {"bytes", counters_.bytes_sent}, {"skipped_busy", counters_.skipped_busy},
                    {"skipped_backlog", counters_.skipped_backlog}, {"write_errors", counters_.write_errors}}},
          {"controller", controller}};
}

}  // namespace fogbot::edge
