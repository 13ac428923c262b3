// fogbot-bench-serial-link: the serial balancer link against the UDP one, in the same run.
//
// Round trip: an edge command to the controller's answering state, through the edge's real backends
// (SerialBalancer and UdpBalancer) on one io_context, against controllers that answer at once in a
// thread of their own: the fogbot_link controller library on the master side of a pseudo-terminal,
// and an authenticated UDP echo of balancer_command with balancer_state on loopback. The two are
// interleaved, one round trip each per 5 ms (the edge's 200 Hz), so both see the same machine. A pty
// moves bytes at memory speed, whatever the baud rate: the time the bytes take on a real line is
// computed from the frame sizes and printed beside it.
//
// Line use: the bytes each direction takes at the edge's 200 Hz, from the frame sizes and as counted
// during the run, and the fraction of a 921600-baud 8N1 line (10 bits a byte) they use.
//
//   fogbot-bench-serial-link [round_trips=2000]
// Prints JSON.
#include <poll.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/percentiles_json.hpp"
#include "edge_agent/serial_balancer.hpp"
#include "edge_agent/udp_balancer.hpp"
#include "fogbot_link/controller.h"
#include "sim/serial/pseudo_terminal.hpp"

namespace {

using namespace fogbot;
using transport::asio::io_context;

constexpr double kBaud = 921600.0;
constexpr double kBitsPerByte = 10.0;  // 8N1: a start bit, 8 data bits, a stop bit
constexpr double kRateHz = 200.0;

nlohmann::json percentiles_us(const std::vector<double>& v) {
  using stats::Stat;
  return stats::to_json(stats::summarize(v), {Stat::min, Stat::median, Stat::p90, Stat::p99, Stat::max}, "_us");
}

// The controller library on the pty's master, answering every command at once with a state.
void serial_controller(int master, const std::atomic<bool>& stop) {
  prctl(PR_SET_NAME, "bench-serial");
  fogbot_controller c;
  fogbot_controller_config config;
  fogbot_controller_default_config(&config);
  const auto t0 = std::chrono::steady_clock::now();
  auto now = [&] {
    return static_cast<std::uint32_t>(
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count());
  };
  fogbot_controller_init(&c, &config, now());
  std::uint8_t buffer[512], out[FOGBOT_LINK_MAX_WIRE_BYTES];
  while (!stop) {
    pollfd p{master, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = ::read(master, buffer, sizeof buffer);
    if (n <= 0) continue;
    const std::uint32_t before = c.counters.commands;
    fogbot_controller_receive(&c, buffer, static_cast<std::size_t>(n), now());
    if (c.counters.commands == before) continue;
    const fogbot_setpoint sp = fogbot_controller_step(&c, now());
    fogbot_link_state s{};
    s.controller_time_us = now();
    s.linear_mps = sp.linear_mps;
    s.height_m = sp.height_m;
    const std::size_t m = fogbot_controller_build_state(&c, &s, out, sizeof out);
    if (::write(master, out, m) != static_cast<ssize_t>(m)) std::perror("bench: write to the pty");
  }
}

// The UDP echo: every balancer_command answered with a balancer_state.
void udp_controller(io_context& io) {
  prctl(PR_SET_NAME, "bench-udp");
  io.run();
}

// One round trip through `balancer`: the command goes out, the io_context runs until a new report
// arrives. Returns microseconds, or -1 after 100 ms without an answer.
double round_trip(io_context& io, edge::Balancer& balancer, float linear_mps) {
  const std::int64_t before = balancer.report() ? balancer.report()->time_us : 0;
  const std::int64_t t0 = transport::now_us();
  balancer.command(edge::BalancerSetpoint{edge::Setpoint{linear_mps, 0.0F, 0.3F}, {}}, t0);
  while (transport::now_us() - t0 < 100'000) {
    io.run_one_for(std::chrono::milliseconds(10));
    if (io.stopped()) io.restart();
    if (balancer.report() && balancer.report()->time_us != before) {
      return static_cast<double>(balancer.report()->time_us - t0);
    }
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  const int round_trips = argc > 1 ? std::stoi(argv[1]) : 2000;
  if (round_trips < 1) {
    std::cerr << "usage: fogbot-bench-serial-link [round_trips=2000]\n";
    return 2;
  }
  std::atomic<bool> stop{false};

  // Serial: the edge's backend on the pty's slave, the library on its master.
  sim::PseudoTerminal pty;
  std::thread serial_thread(serial_controller, pty.master(), std::cref(stop));
  io_context io;
  edge::SerialBalancerConfig serial_config;
  serial_config.device.path = pty.slave_path();
  serial_config.device.baud = 921600;
  edge::SerialBalancer serial(io, serial_config);

  // UDP: the edge's backend against an authenticated echo on loopback.
  const protocol::KeyFile key{300, protocol::PeerRole::low_level, protocol::generate_key()};
  protocol::Keyring echo_keys;
  echo_keys.add(key.id, protocol::PeerRole::low_level, key.key);
  io_context echo_io;
  auto echo_guard = transport::asio::make_work_guard(echo_io);
  std::unique_ptr<transport::Endpoint> echo;
  echo = std::make_unique<transport::Endpoint>(
      echo_io, transport::parse_endpoint("127.0.0.1:0"), echo_keys, key.id,
      [&](const protocol::Packet& p, const transport::udp::endpoint& from) {
        if (const auto* c = std::get_if<protocol::BalancerCommand>(&p.message)) {
          protocol::BalancerState s;
          s.robot_time_us = transport::now_us();
          s.linear_mps = c->linear_mps;
          s.height_m = c->height_m;
          echo->send(from, key.key, s);
        }
      });
  edge::UdpBalancerConfig udp_config;
  udp_config.peer = echo->local_endpoint();
  udp_config.key = key;
  edge::UdpBalancer udp(io, udp_config);
  std::thread udp_thread(udp_controller, std::ref(echo_io));

  std::vector<double> serial_us, udp_us;
  int serial_lost = 0, udp_lost = 0;
  const auto start = std::chrono::steady_clock::now();
  auto next = start;
  for (int i = 0; i < round_trips; ++i) {
    const float v = 0.001F * static_cast<float>(i % 500);
    const double s = round_trip(io, serial, v);
    const double u = round_trip(io, udp, v);
    if (s >= 0) serial_us.push_back(s); else ++serial_lost;
    if (u >= 0) udp_us.push_back(u); else ++udp_lost;
    next += std::chrono::microseconds(5000);
    std::this_thread::sleep_until(next);
  }
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const nlohmann::json link = serial.link_report();
  stop = true;
  echo_guard.reset();
  echo_io.stop();
  serial_thread.join();
  udp_thread.join();

  const auto wire = [](std::uint8_t type) { return static_cast<double>(fogbot_link_wire_bytes(type)); };
  const double command_bytes = wire(FOGBOT_LINK_TYPE_COMMAND), state_bytes = wire(FOGBOT_LINK_TYPE_STATE),
               stats_bytes = wire(FOGBOT_LINK_TYPE_STATS);
  const double line_bytes_per_s = kBaud / kBitsPerByte;
  const double to_controller = kRateHz * command_bytes, to_edge = kRateHz * state_bytes + stats_bytes;
  const double on_line_us = (command_bytes + state_bytes) * kBitsPerByte / kBaud * 1e6;
  nlohmann::json out = {
      {"bench", "serial_link"},
      {"round_trips", round_trips},
      {"run_s", run_s},
      {"serial_pty_round_trip", percentiles_us(serial_us)},
      {"serial_lost", serial_lost},
      {"udp_loopback_round_trip", percentiles_us(udp_us)},
      {"udp_lost", udp_lost},
      {"frame_bytes_on_the_wire", {{"command", command_bytes}, {"state", state_bytes}, {"stats", stats_bytes}}},
      {"line_time_of_a_round_trip_at_921600_us", on_line_us},
      {"at_200_hz",
       {{"edge_to_controller_bytes_per_s", to_controller},
        {"controller_to_edge_bytes_per_s", to_edge},
        {"edge_to_controller_line_fraction", to_controller / line_bytes_per_s},
        {"controller_to_edge_line_fraction", to_edge / line_bytes_per_s}}},
      {"counted_in_this_run",
       {{"edge_sent_bytes", link["sent"]["bytes"]},
        {"edge_received_bytes", link["received"]["bytes"]},
        {"edge_sent_bytes_per_s", link["sent"]["bytes"].get<double>() / run_s},
        {"edge_received_bytes_per_s", link["received"]["bytes"].get<double>() / run_s},
        {"crc_errors", link["received"]["crc_errors"]},
        {"drops", link["received"]["drops"]}}},
  };
  std::cout << out.dump(2) << std::endl;
  return 0;
}
