// fogbot-bench-relay: the relay's added forwarding latency under load, against a raw loopback UDP round
// trip measured in the same run (11 to 32 us median on a 2-core machine, depending on load).
//
// One process, three threads of its own: the real ServerNode on its own io_context ("relay-net"); a
// raw UDP echo thread ("bench-echo", the baseline: two hops through a user-space process that does
// nothing); and the load thread ("bench-load") with N operator and N robot endpoints. Operators send
// drive commands at 50 Hz; the relayed command's arrival at its robot gives the relay path's latency
// (two hops plus verify, re-time, re-sign). K robots also stream camera frames at 15 Hz, so the
// server's detection workers (and, with view=1, its camera-view encoder) load the same cores.
//
// The load thread sleeps until its next send is due (a timer with 1 ns slack); it must not spin, or it
// would take the core the relay needs and the bench would measure itself. Arrival times are the
// kernel's (SO_TIMESTAMPNS on the robots' and the probe's sockets): when the datagram reached the
// socket, not when the busy load thread got round to it, so the load thread's own wake-ups and queue
// are in neither path. The times at which the load thread handled them are reported too
// ("as_handled"), and they are what this bench measured before it took kernel stamps.
//
//   fogbot-bench-relay [pairs=200] [camera_streams=10] [seconds=10] [worker_priority=idle] [view=0]
//                      [net_priority=normal]
// net_priority realtime puts both the relay-net and the bench-echo thread at SCHED_FIFO at the same
// priority (fogbot-server --net-priority realtime), so that the baseline and the relay path get the
// same treatment; the JSON's net_priority says what was requested and what each thread got.
// Prints JSON: relay one-way latency (operator send to the kernel's arrival at the robot's socket), the
// raw round trip (send to the kernel's arrival back), the difference of their percentiles (the relay's
// added latency), the same three as handled by the load thread, and CPU time and run-queue wait per
// thread name during the load (/proc/self/task/*/schedstat).
#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/percentiles_json.hpp"
#include "protocol/frame_assembly.hpp"
#include "server/server_node.hpp"
#include "server/vision/thread_priority.hpp"
#include "sim/camera/renderer.hpp"

namespace {

using namespace fogbot;
using transport::asio::io_context;
using transport::udp;

nlohmann::json percentiles_us(const stats::Percentiles& p) {
  using stats::Stat;
  return stats::to_json(p, {Stat::median, Stat::p90, Stat::p99, Stat::max}, "_us");
}

std::vector<std::uint8_t> camera_jpeg() {
  sim::CameraRenderer renderer(sim::CameraConfig{});
  sim::BoxView box;
  box.world_from_box = sim::Pose3::identity();
  box.world_from_box.translation_m = Eigen::Vector3d(2.0, 0.0, 0.5);
  box.size_m = Eigen::Vector3d(0.3, 0.3, 0.3);
  sim::SceneView scene;
  scene.box = box;
  sim::Pose3 camera = sim::Pose3::identity();
  camera.rotation = sim::forward_left_up_from_optical();
  camera.translation_m = Eigen::Vector3d(0, 0, 0.5);
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", renderer.render(camera, scene), jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
  return jpeg;
}

// CPU time and time spent runnable but waiting for a core, in seconds, per thread id.
struct ThreadTimes {
  std::string name;
  double cpu_s = 0, wait_s = 0;
};
std::map<int, ThreadTimes> thread_times() {
  std::map<int, ThreadTimes> out;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream comm(entry.path() / "comm"), sched(entry.path() / "schedstat");
    ThreadTimes t;
    double cpu_ns = 0, wait_ns = 0;
    if (!std::getline(comm, t.name) || !(sched >> cpu_ns >> wait_ns)) continue;  // the thread just ended
    t.cpu_s = cpu_ns * 1e-9;
    t.wait_s = wait_ns * 1e-9;
    out[std::stoi(entry.path().filename().string())] = t;
  }
  return out;
}

// The difference of two snapshots, summed per thread name, as fractions of the window.
nlohmann::json thread_load(const std::map<int, ThreadTimes>& before, const std::map<int, ThreadTimes>& after,
                           double window_s) {
  struct Sum {
    int threads = 0;
    double cpu_s = 0, wait_s = 0;
  };
  std::map<std::string, Sum> by_name;
  for (const auto& [tid, t] : after) {
    const auto it = before.find(tid);
    Sum& s = by_name[t.name];
    ++s.threads;
    s.cpu_s += t.cpu_s - (it == before.end() ? 0 : it->second.cpu_s);
    s.wait_s += t.wait_s - (it == before.end() ? 0 : it->second.wait_s);
  }
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, s] : by_name) {
    out[name] = {{"threads", s.threads}, {"cpu_fraction", s.cpu_s / window_s}, {"runqueue_wait_fraction", s.wait_s / window_s}};
  }
  return out;
}

// Busy CPU time of the whole machine (every process, every core), in seconds, from /proc/stat: the
// other tenants of a shared machine are part of every figure, so the report says how busy they were.
double machine_busy_s() {
  std::ifstream stat("/proc/stat");
  std::string cpu;
  double user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
  stat >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal;
  return (user + nice + system + irq + softirq + steal) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double process_cpu_s(const std::map<int, ThreadTimes>& threads) {
  double sum = 0;
  for (const auto& [tid, t] : threads) sum += t.cpu_s;
  return sum;
}

struct Peer {
  protocol::KeyFile key;
  std::unique_ptr<transport::Endpoint> endpoint;
  protocol::ClockSync clock;
  bool accepted = false;
  std::uint64_t seq = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const int pairs = argc > 1 ? std::atoi(argv[1]) : 200;
  const int cameras = argc > 2 ? std::atoi(argv[2]) : 10;
  const double seconds = argc > 3 ? std::atof(argv[3]) : 10.0;
  const auto priority = argc > 4 ? server::vision::parse_thread_priority(argv[4]) : server::ServerConfig{}.worker_priority;
  const bool view = argc > 5 && std::string(argv[5]) == "1";
  const auto net_priority = argc > 6 ? server::vision::parse_net_priority(argv[6]) : server::ServerConfig{}.net_priority;
  if (pairs < 1 || pairs > 1000 || cameras < 0 || cameras > pairs || seconds <= 0 || !priority ||
      (argc > 5 && !view && std::string(argv[5]) != "0") || !net_priority) {
    std::cerr << "usage: fogbot-bench-relay [pairs 1..1000] [camera_streams 0..pairs] [seconds > 0]"
                 " [worker_priority idle|low|normal] [view 0|1] [net_priority normal|realtime]\n";
    return 2;
  }
  server::vision::name_this_thread("bench-load");
  prctl(PR_SET_TIMERSLACK, 1UL);  // the load's timer wakes on time, not up to 50 us late
  const auto server_addr = transport::parse_endpoint("127.0.0.1:0");
  protocol::Keyring keys;
  std::vector<Peer> ops(static_cast<std::size_t>(pairs)), robots(static_cast<std::size_t>(pairs));
  for (int i = 0; i < pairs; ++i) {
    robots[static_cast<std::size_t>(i)].key = {static_cast<std::uint32_t>(1000 + i), protocol::PeerRole::robot, protocol::generate_key()};
    ops[static_cast<std::size_t>(i)].key = {static_cast<std::uint32_t>(5000 + i), protocol::PeerRole::operator_console, protocol::generate_key()};
    keys.add(robots[static_cast<std::size_t>(i)].key.id, protocol::PeerRole::robot, robots[static_cast<std::size_t>(i)].key.key);
    keys.add(ops[static_cast<std::size_t>(i)].key.id, protocol::PeerRole::operator_console, ops[static_cast<std::size_t>(i)].key.key);
  }
  // The relay under test, on its own thread.
  io_context server_io;
  server::ServerConfig config;
  config.listen = server_addr;
  config.view = view;
  config.worker_priority = *priority;
  config.net_priority = *net_priority;
  server::ServerNode node(server_io, config, keys, server::AccessList{});
  const udp::endpoint server = node.local_endpoint();
  // Each thread applies its priority first thing; registration and clock sync (over 0.7 s) come
  // before the measured load. The flags are read after the threads are joined.
  bool relay_net_applied = false, echo_applied = false;
  std::thread server_thread([&] {
    server::vision::name_this_thread("relay-net");
    relay_net_applied = node.apply_net_priority();
    server_io.run();
  });

  // The baseline: a raw UDP echo on its own thread (no decoding, no authentication).
  io_context echo_io;
  udp::socket echo(echo_io, transport::parse_endpoint("127.0.0.1:0"));
  std::atomic<bool> stop_echo{false};
  std::thread echo_thread([&] {
    server::vision::name_this_thread("bench-echo");
    echo_applied = *net_priority == server::vision::NetPriority::normal ||
                   server::vision::apply_realtime_to_this_thread(server::vision::kNetRealtimePriority);
    std::array<std::uint8_t, 64> buf{};
    udp::endpoint from;
    echo.non_blocking(false);
    while (!stop_echo) {
      boost::system::error_code ec;
      const std::size_t n = echo.receive_from(transport::asio::buffer(buf), from, 0, ec);
      if (!ec && n > 0) echo.send_to(transport::asio::buffer(buf.data(), n), from, 0, ec);
    }
  });

  io_context io;
  std::vector<double> relay_us, raw_us;                   // to the kernel's arrival stamp
  std::vector<double> relay_handled_us, raw_handled_us;   // to the load thread's handling
  // relay_us by the second of the load its command was sent in: a transient (robots' first frames,
  // say) shows there instead of hiding in the whole run's p99.
  std::vector<std::vector<double>> relay_us_by_second(static_cast<std::size_t>(std::ceil(seconds)));
  std::int64_t start = 0;  // of the load, set when it begins
  std::vector<std::int64_t> sent_at(1 << 20, 0);  // by op index * 4096 + seq % 4096
  auto slot = [](std::size_t op, std::uint64_t seq) { return (op << 12) | (seq & 4095); };
  bool stamps_refused = false;  // checked when the threads are joined
  std::vector<std::unique_ptr<protocol::Keyring>> rings;  // one per peer, outliving its endpoint
  for (std::size_t i = 0; i < ops.size(); ++i) {
    for (Peer* p : {&ops[i], &robots[i]}) {
      auto& ring = rings.emplace_back(std::make_unique<protocol::Keyring>());
      ring->add(config.server_id, protocol::PeerRole::server, p->key.key);
      const bool is_robot = p == &robots[i];
      p->endpoint = std::make_unique<transport::Endpoint>(
          io, transport::parse_endpoint("127.0.0.1:0"), *ring, p->key.id,
          [&, p, i, is_robot](const protocol::Packet& pk, const udp::endpoint&) {
            const std::int64_t t = transport::now_us();
            if (const auto* ack = std::get_if<protocol::HelloAck>(&pk.message)) p->accepted = ack->result == protocol::HelloResult::accepted;
            if (const auto* ping = std::get_if<protocol::Ping>(&pk.message)) p->endpoint->send(server, p->key.key, protocol::Pong{ping->ping_id, pk.header.send_time_us, t});
            if (const auto* pong = std::get_if<protocol::Pong>(&pk.message)) p->clock.add(pong->ping_send_time_us, pong->ping_recv_time_us, pk.header.send_time_us, t);
            if (const auto* d = std::get_if<protocol::Drive>(&pk.message); d && is_robot) {
              const std::int64_t at = sent_at[slot(i, d->origin_seq)];
              if (at > 0 && relay_us.size() < 2'000'000) {
                const double us = static_cast<double>(p->endpoint->receive_time_us() - at);
                relay_us.push_back(us);
                const auto second = static_cast<std::size_t>(std::max<std::int64_t>(0, at - start) / 1'000'000);
                if (second < relay_us_by_second.size()) relay_us_by_second[second].push_back(us);
                relay_handled_us.push_back(static_cast<double>(t - at));
              }
            }
          });
      if (is_robot && !p->endpoint->use_kernel_receive_time()) stamps_refused = true;
    }
  }
  // Register everyone and synchronise clocks (the relay forwards no drive before that).
  const auto jpeg = camera_jpeg();
  auto register_all = [&] {
    for (std::size_t i = 0; i < ops.size(); ++i) {
      robots[i].endpoint->send(server, robots[i].key.key, protocol::Hello{protocol::PeerRole::robot, 0, "bench"});
      ops[i].endpoint->send(server, ops[i].key.key, protocol::Hello{protocol::PeerRole::operator_console, robots[i].key.id, "bench"});
      ops[i].endpoint->send(server, ops[i].key.key, protocol::Ping{1});
    }
  };
  for (int round = 0; round < 20; ++round) {
    register_all();
    io.run_for(std::chrono::milliseconds(100));
    io.restart();
    if (std::all_of(ops.begin(), ops.end(), [](const Peer& p) { return p.accepted; })) break;
  }
  io.run_for(std::chrono::milliseconds(600));  // the server's pings (4 Hz) complete its clock sync
  io.restart();

  udp::socket raw(io, transport::parse_endpoint("127.0.0.1:0"));
  const udp::endpoint echo_at = echo.local_endpoint();
  std::array<std::uint8_t, 64> raw_buf{};
  udp::endpoint raw_from;
  if (!transport::enable_kernel_receive_time(raw)) stamps_refused = true;
  std::function<void()> raw_receive = [&] {
    raw.async_wait(udp::socket::wait_read, [&](boost::system::error_code ec) {
      if (ec == transport::asio::error::operation_aborted) return;
      while (const auto got = transport::receive_stamped(raw, raw_buf, raw_from)) {
        if (got->bytes != sizeof(std::int64_t)) continue;
        std::int64_t t0 = 0;
        std::memcpy(&t0, raw_buf.data(), sizeof t0);
        raw_us.push_back(static_cast<double>(got->kernel_time_us - t0));
        raw_handled_us.push_back(static_cast<double>(transport::now_us() - t0));
      }
      raw_receive();
    });
  };
  raw_receive();

  // The load: every operator at 50 Hz, spread over the 20 ms period; camera streams at 15 Hz; a raw echo
  // probe every millisecond, interleaved with the relay traffic.
  start = transport::now_us();
  const std::int64_t end = start + static_cast<std::int64_t>(seconds * 1e6);
  // Each operator pings at 4 Hz at its own phase, as independent consoles do: 200 pings in one burst
  // would queue every command behind 200 pongs at the relay, an artefact of the bench.
  std::int64_t next_raw = start;
  std::vector<std::int64_t> next_drive(ops.size()), next_ping(ops.size()), next_frame(static_cast<std::size_t>(cameras));
  for (std::size_t i = 0; i < ops.size(); ++i) {
    next_drive[i] = start + static_cast<std::int64_t>(i) * 20'000 / pairs;
    next_ping[i] = start + static_cast<std::int64_t>(i) * 250'000 / pairs;
  }
  for (std::size_t k = 0; k < next_frame.size(); ++k) next_frame[k] = start + static_cast<std::int64_t>(k) * 66'666 / std::max(cameras, 1);
  std::uint32_t frame_id = 0;
  std::uint64_t drives = 0, fragments = 0;
  transport::asio::steady_timer wake(io);
  const auto threads_before = thread_times();
  const double busy_before = machine_busy_s();
  while (transport::now_us() < end) {
    const std::int64_t t = transport::now_us();
    for (std::size_t i = 0; i < ops.size(); ++i) {
      if (t < next_drive[i]) continue;
      next_drive[i] += 20'000;
      Peer& op = ops[i];
      const std::uint64_t seq = ++op.seq;
      sent_at[slot(i, seq)] = transport::now_us();
      op.endpoint->send(server, op.key.key, protocol::Drive{protocol::CommandSource::teleop, true, 300, 0.1F, 0, 0, seq, t});
      ++drives;
    }
    for (std::size_t k = 0; k < next_frame.size(); ++k) {
      if (t < next_frame[k]) continue;
      next_frame[k] += 66'666;
      const protocol::FrameInfo info{++frame_id, t, 640, 480};
      for (std::size_t f = 0; f < protocol::fragment_count(jpeg.size()); ++f) {
        robots[k].endpoint->send(server, robots[k].key.key, protocol::make_fragment(info, jpeg, static_cast<std::uint16_t>(f)));
        ++fragments;
      }
    }
    if (t >= next_raw) {
      next_raw += 1000;
      const std::int64_t t0 = transport::now_us();
      boost::system::error_code ec;
      raw.send_to(transport::asio::buffer(&t0, sizeof t0), echo_at, 0, ec);
    }
    for (std::size_t i = 0; i < ops.size(); ++i) {  // keep the operators' clocks fresh, as a console does
      if (t < next_ping[i]) continue;
      next_ping[i] += 250'000;
      ops[i].endpoint->send(server, ops[i].key.key, protocol::Ping{2});
    }
    // Sleep until the next send is due, handling (and time-stamping) arrivals meanwhile.
    std::int64_t next = std::min(end, next_raw);
    for (const std::int64_t d : next_drive) next = std::min(next, d);
    for (const std::int64_t p : next_ping) next = std::min(next, p);
    for (const std::int64_t f : next_frame) next = std::min(next, f);
    bool woke = false;
    wake.expires_at(transport::asio::steady_timer::time_point(std::chrono::microseconds(next)));
    wake.async_wait([&](boost::system::error_code) { woke = true; });
    while (!woke) io.run_one();
  }
  const auto threads_after = thread_times();
  const double busy_after = machine_busy_s();
  io.run_for(std::chrono::milliseconds(100));
  stop_echo = true;
  boost::system::error_code ec;
  raw.send_to(transport::asio::buffer(&ec, 1), echo_at, 0, ec);  // wake the echo thread
  echo_thread.join();
  transport::asio::post(server_io, [&] { node.shutdown(); });
  server_thread.join();

  // What each thread got: the requested class, or "<requested> refused".
  auto got = [&](bool applied) {
    return std::string(server::vision::to_string(*net_priority)) + (applied ? "" : " refused");
  };
  const stats::Percentiles relay_summary = stats::summarize(relay_us);
  const stats::Percentiles raw_summary = stats::summarize(raw_us);
  const stats::Percentiles relay_handled = stats::summarize(relay_handled_us);
  const stats::Percentiles raw_handled = stats::summarize(raw_handled_us);
  nlohmann::json p99_by_second = nlohmann::json::array();
  for (const auto& in_second : relay_us_by_second) {
    p99_by_second.push_back(in_second.empty() ? 0.0 : stats::summarize(in_second).p99);
  }
  auto added = [](const stats::Percentiles& relayed, const stats::Percentiles& echoed) {
    return nlohmann::json{{"median", relayed.median - echoed.median}, {"p99", relayed.p99 - echoed.p99}};
  };
  nlohmann::json out = {
      {"benchmark", "relay_latency"},
      {"pairs", pairs},
      {"camera_streams", cameras},
      {"seconds", seconds},
      {"worker_priority", server::vision::to_string(*priority)},
      {"view", view},
      {"net_priority",
       {{"requested", server::vision::to_string(*net_priority)},
        {"fifo_priority", *net_priority == server::vision::NetPriority::realtime ? server::vision::kNetRealtimePriority : 0},
        {"relay-net", got(relay_net_applied)},
        {"bench-echo", got(echo_applied)}}},
      {"drives_sent", drives},
      {"drives_relayed", relay_us.size()},
      {"fragments_sent", fragments},
      {"relay_one_way", percentiles_us(relay_summary)},
      {"relay_one_way_p99_us_by_second", p99_by_second},
      {"raw_round_trip", percentiles_us(raw_summary)},
      {"added_latency_us", added(relay_summary, raw_summary)},
      {"as_handled",
       {{"relay_one_way", percentiles_us(relay_handled)},
        {"raw_round_trip", percentiles_us(raw_handled)},
        {"added_latency_us", added(relay_handled, raw_handled)}}},
      {"threads", thread_load(threads_before, threads_after, seconds)},
      {"machine",
       {{"cores", std::thread::hardware_concurrency()},
        {"busy_cores", (busy_after - busy_before) / seconds},
        {"this_process_cores", (process_cpu_s(threads_after) - process_cpu_s(threads_before)) / seconds},
        {"other_processes_cores",
         (busy_after - busy_before - process_cpu_s(threads_after) + process_cpu_s(threads_before)) / seconds}}},
      {"server", node.report()},
  };
  for (auto* list : {&ops, &robots}) {
    for (auto& p : *list) p.endpoint.reset();  // sockets go before the io_context they use
  }
  if (stamps_refused) {
    std::cerr << "fogbot-bench-relay: the kernel refuses receive time stamps (SO_TIMESTAMPNS)\n";
    return 1;
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}
