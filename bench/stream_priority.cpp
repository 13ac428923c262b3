// fogbot-bench-stream: what the camera stream costs the commands, through the real programs on a
// capped link. fogbot-server and fogbot-edge (the simulated robot, static scene) run as child
// processes; two netsim proxies (in this process, on a thread of their own) sit on the edge hop and
// on the console hop, both directions of both impaired with the same profile (default
// `rate=1mbit`); this process is the operator: it sends a drive every 20 ms and reads what the
// server relays (telemetry, the camera view). Each repeat runs the stream off and on with the same
// seeds (the order alternates between repeats), so the two differ only by the video.
//
//   fogbot-bench-stream [repeats=3] [seconds=10] [profile=rate=1mbit] [edge_args=""] [bin_dir]
// edge_args: extra fogbot-edge flags for the "on" runs, space-separated (e.g. "--video-rate adaptive");
// several sets separated by '|' are several "on" modes, each run in every repeat with the same seeds
// ("--video-rate off|--video-rate adaptive": the two against each other and against video off).
//
// Measured, per run (after 4 s of registration and clock sync):
// - drive one-way: the operator's send to the edge's handling of the drive (the edge trace's
//   `drives`, arrival on the machine's one monotonic clock), the path console -> proxy -> server ->
//   proxy -> edge; and the drives' age as the edge judged it (its report's drive_age_ms, through the
//   clock sync of both hops), and how many it judged stale;
// - telemetry age at the operator (robot time, one clock) and the view's age since taken on arrival;
// - the uplink: bytes through the edge proxy's forward direction, its bottleneck queue's peak and drops;
// - the server's stream report (usable, lost, newest frame age) and the edge's frames sent.
// Prints JSON: the runs, and per mode the median over repeats of each figure with its min and max.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/percentiles_json.hpp"
#include "protocol/frame_assembly.hpp"
#include "protocol/transport/endpoint.hpp"
#include "scenario/harness_config.hpp"
#include "scenario/process.hpp"
#include "sim/network/profile.hpp"
#include "sim/network/udp_proxy.hpp"

#ifndef FOGBOT_BIN_DIR
#error "FOGBOT_BIN_DIR must be defined"
#endif

namespace {

using namespace fogbot;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using transport::udp;
using json = nlohmann::json;

constexpr std::uint32_t kRobot = 10, kOperator = 20, kServer = 1;

json ms_summary(std::vector<double> v) {
  using stats::Stat;
  return stats::to_json(stats::summarize(v), {Stat::median, Stat::p90, Stat::p99, Stat::max}, "_ms");
}

udp::endpoint loopback(std::uint16_t port) { return udp::endpoint(transport::asio::ip::make_address("127.0.0.1"), port); }

json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return json();
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return json();
  }
}

std::vector<std::string> split_words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

struct RunSpec {
  bool video = true;
  std::size_t mode = 0;  // which set of edge_args, for the "on" runs
  std::uint64_t seed = 1;
  double seconds = 10;
  netsim::Profile profile;
  std::vector<std::vector<std::string>> edge_args;  // per "on" mode
  std::string bin_dir;
};

// One run: the programs, the proxies, the operator; returns the run's figures or {"error": ...}.
json run_once(const RunSpec& spec) {
  const fs::path dir = fs::temp_directory_path() / ("fogbot-bench-stream-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "keys");
  const protocol::KeyFile robot{kRobot, protocol::PeerRole::robot, protocol::generate_key()};
  const protocol::KeyFile op{kOperator, protocol::PeerRole::operator_console, protocol::generate_key()};
  protocol::write_key_file(dir / "keys" / "robot-10.key", robot, true);
  protocol::write_key_file(dir / "keys" / "operator-20.key", op, true);

  std::vector<std::unique_ptr<scenario::ChildProcess>> children;
  const auto spawn = [&](const std::string& name, const std::string& program, const std::vector<std::string>& args) {
    children.push_back(std::make_unique<scenario::ChildProcess>(
        scenario::SpawnSpec{name, spec.bin_dir + "/" + program, args, (dir / (name + ".log")).string()}));
  };
  const std::uint16_t server_port = scenario::free_udp_port();
  spawn("server", "fogbot-server",
        {"--listen", "127.0.0.1:" + std::to_string(server_port), "--keys", (dir / "keys").string(), "--report",
         (dir / "server.json").string()});

  // The proxies, on their own thread.
  transport::asio::io_context net_io;
  auto work = transport::asio::make_work_guard(net_io);
  const auto proxy = [&](std::uint64_t seed) {
    netsim::ProxyConfig c;
    c.listen = loopback(0);
    c.upstream = loopback(server_port);
    c.forward = spec.profile;
    c.back = spec.profile;
    c.seed = seed;
    return std::make_unique<netsim::UdpProxy>(net_io, c);
  };
  auto edge_proxy = proxy(spec.seed ^ 0xED);
  auto console_proxy = proxy(spec.seed ^ 0xC0);
  std::thread net_thread([&] { net_io.run(); });

  std::this_thread::sleep_for(700ms);  // the server builds its tag decode table
  std::vector<std::string> edge_args{"--server", "127.0.0.1:" + std::to_string(edge_proxy->listen_endpoint().port()),
                                     "--key", (dir / "keys" / "robot-10.key").string(), "--scene", "static", "--seed",
                                     std::to_string(spec.seed % 1000), "--duration-s",
                                     std::to_string(static_cast<int>(spec.seconds) + 30), "--report",
                                     (dir / "edge.json").string(), "--trace", (dir / "edge.trace.jsonl").string()};
  if (spec.video) {
    const std::vector<std::string>& extra = spec.edge_args[spec.mode];
    edge_args.insert(edge_args.end(), extra.begin(), extra.end());
  } else {
    edge_args.insert(edge_args.end(), {"--camera-stream", "off"});
  }
  spawn("edge", "fogbot-edge", edge_args);

  // The operator.
  transport::asio::io_context io;
  protocol::Keyring ring;
  ring.add(kServer, protocol::PeerRole::server, op.key);
  const udp::endpoint relay = console_proxy->listen_endpoint();
  std::unique_ptr<transport::Endpoint> endpoint;
  bool accepted = false;
  std::int64_t measure_from_us = 0;
  std::vector<double> telemetry_age_ms, view_age_ms;
  std::uint64_t view_frames = 0;
  protocol::FrameAssembler views(protocol::AssemblerConfig{});
  endpoint = std::make_unique<transport::Endpoint>(io, loopback(0), ring, kOperator, [&](const protocol::Packet& p, const udp::endpoint&) {
    const std::int64_t t = transport::now_us();
    if (const auto* ack = std::get_if<protocol::HelloAck>(&p.message)) accepted = ack->result == protocol::HelloResult::accepted;
    if (const auto* ping = std::get_if<protocol::Ping>(&p.message)) {
      endpoint->send(relay, op.key, protocol::Pong{ping->ping_id, p.header.send_time_us, t});
    }
    if (t < measure_from_us || measure_from_us == 0) return;
    // One machine, one monotonic clock: the robot's times need no mapping here.
    if (const auto* tel = std::get_if<protocol::Telemetry>(&p.message)) {
      telemetry_age_ms.push_back(static_cast<double>(t - tel->robot_time_us) * 1e-3);
    }
    if (const auto* f = std::get_if<protocol::FrameFragment>(&p.message)) {
      if (views.add(*f, t) == protocol::FrameAssembler::Result::complete) {
        ++view_frames;
        // The view's capture time is on the server's clock, taken from the robot's through the
        // server's clock sync (0 before it): on one machine, the robot's less that sync's error.
        const std::int64_t capture_us = views.frame().info.capture_time_us;
        if (capture_us != 0) view_age_ms.push_back(static_cast<double>(t - capture_us) * 1e-3);
      }
    }
  });
  std::vector<std::int64_t> sent_at(1 << 16, 0);
  std::uint64_t seq = 0, drives_measured = 0;
  const auto run = [&](std::chrono::milliseconds d) {
    const auto end = std::chrono::steady_clock::now() + d;
    auto next_drive = std::chrono::steady_clock::now();
    auto next_hello = next_drive;
    while (std::chrono::steady_clock::now() < end) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= next_hello) {
        next_hello = now + 500ms;
        if (!accepted) endpoint->send(relay, op.key, protocol::Hello{protocol::PeerRole::operator_console, kRobot, "bench", 0});
      }
      if (now >= next_drive) {
        next_drive += 20ms;
        ++seq;
        const std::int64_t t = transport::now_us();
        sent_at[seq & 0xFFFF] = t;
        if (measure_from_us != 0) ++drives_measured;
        // Deadman held, no motion asked: the robot balances in place, the commands flow.
        endpoint->send(relay, op.key, protocol::Drive{protocol::CommandSource::teleop, true, 300, 0.0F, 0.0F, 0.0F, seq, t});
      }
      io.run_for(1ms);
      io.restart();
    }
  };
  run(4000ms);
  const std::uint64_t first_measured_seq = seq + 1;
  measure_from_us = transport::now_us();
  run(std::chrono::milliseconds(static_cast<std::int64_t>(spec.seconds * 1000)));
  const std::uint64_t last_measured_seq = seq;
  const netsim::DirectionStats uplink = edge_proxy->stats(netsim::Direction::forward);
  const netsim::DirectionStats downlink = edge_proxy->stats(netsim::Direction::back);
  const netsim::DirectionStats view_hop = console_proxy->stats(netsim::Direction::back);
  for (auto it = children.rbegin(); it != children.rend(); ++it) (*it)->terminate(5000ms);
  edge_proxy->stop();
  console_proxy->stop();
  work.reset();
  std::this_thread::sleep_for(20ms);
  net_io.stop();
  net_thread.join();

  // The drives' arrivals at the edge, from its trace.
  std::vector<double> one_way_ms;
  std::map<std::uint64_t, bool> arrived;
  {
    std::ifstream in(dir / "edge.trace.jsonl");
    for (std::string line; std::getline(in, line);) {
      const json r = json::parse(line, nullptr, false);
      if (!r.is_object() || !r.contains("drives")) continue;
      for (const auto& d : r["drives"]) {
        const auto s = d[0].get<std::uint64_t>();
        if (s < first_measured_seq || s > last_measured_seq || arrived.count(s)) continue;
        arrived[s] = true;
        one_way_ms.push_back((d[1].get<double>() * 1e6 - static_cast<double>(sent_at[s & 0xFFFF])) * 1e-3);
      }
    }
  }
  const json edge = read_json(dir / "edge.json");
  const json server = read_json(dir / "server.json");
  if (edge.is_null() || server.is_null() || one_way_ms.empty()) {
    return {{"error", std::string(one_way_ms.empty() ? "no drive reached the edge" : "a report is missing") +
                          " (logs kept in " + dir.string() + ")"}};
  }
  json stream = json();
  if (server.contains("vision") && server["vision"]["streams"].contains(std::to_string(kRobot))) {
    stream = server["vision"]["streams"][std::to_string(kRobot)];
  }
  const double window_s = spec.seconds;
  // Of the frames the server settled, the share usable (whole or recovered); a frame the edge's pacer
  // replaced before it left never reached the server, which frames_usable_per_s shows.
  json usable_share = json();
  if (stream.is_object() && stream.contains("frames_usable") && stream.contains("frames_lost")) {
    const double usable = stream["frames_usable"].get<double>(), lost = stream["frames_lost"].get<double>();
    if (usable + lost > 0) usable_share = usable / (usable + lost);
  }
  json out = {
      {"video", spec.video},
      {"seed", spec.seed},
      {"drives_sent", drives_measured},
      {"drives_arrived", one_way_ms.size()},
      {"drive_one_way", ms_summary(one_way_ms)},
      {"drive_age_as_judged", edge["drive_age_ms"]},
      {"edge_clock_offset_ms", edge["clock"]["offset_us"].get<double>() * 1e-3},
      {"teleop_stale", edge["sources"]["teleop"]["stale"]},
      {"telemetry_age", ms_summary(telemetry_age_ms)},
      {"view_frames_per_s", static_cast<double>(view_frames) / window_s},
      {"view_age", ms_summary(view_age_ms)},
      {"uplink",
       {{"kbit_per_s_offered", static_cast<double>(uplink.received_bytes) * 8e-3 / (window_s + 4)},
        {"kbit_per_s_delivered", static_cast<double>(uplink.forwarded_bytes) * 8e-3 / (window_s + 4)},
        {"queue_drops", uplink.model.queue_drops},
        {"pending_peak", uplink.pending_peak}}},
      {"downlink_queue_drops", downlink.model.queue_drops},
      {"view_hop_kbit_per_s", static_cast<double>(view_hop.forwarded_bytes) * 8e-3 / (window_s + 4)},
      {"edge_frames_sent", edge["frames_sent"]},
      {"edge_frames_per_s", edge["frames_sent"].get<double>() / (window_s + 4)},
      {"edge_video_rate", edge["video_rate"]},
      {"edge_parity_share", edge["frame_fec"]["parity_bytes_share"]},
      {"view_hop_pending_peak", view_hop.pending_peak},
      {"server_stream", stream},
      {"frames_usable_share", usable_share},
      {"frames_usable_per_s",
       stream.is_object() && stream.contains("frames_usable") ? json(stream["frames_usable"].get<double>() / (window_s + 4))
                                                               : json()},
  };
  fs::remove_all(dir);
  return out;
}

// A figure of the runs of one mode: the median over repeats, with min and max.
json over_repeats(const std::vector<json>& runs, const json::json_pointer& at) {
  std::vector<double> v;
  for (const json& r : runs) {
    if (r.contains(at) && r[at].is_number()) v.push_back(r[at].get<double>());
  }
  if (v.empty()) return json();
  std::sort(v.begin(), v.end());
  return {{"median", v[(v.size() - 1) / 2]}, {"min", v.front()}, {"max", v.back()}};
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 3;
  const double seconds = argc > 2 ? std::atof(argv[2]) : 10.0;
  const std::string profile_text = argc > 3 ? argv[3] : "rate=1mbit";
  const std::string edge_args = argc > 4 ? argv[4] : "";
  const std::string bin_dir = argc > 5 ? argv[5] : FOGBOT_BIN_DIR;
  if (repeats < 1 || repeats > 50 || !(seconds >= 2 && seconds <= 600)) {
    std::cerr << "usage: fogbot-bench-stream [repeats 1..50] [seconds 2..600] [profile] [edge_args] [bin_dir]\n";
    return 2;
  }
  RunSpec spec;
  try {
    spec.profile = netsim::parse_profile(profile_text);
  } catch (const std::invalid_argument& e) {
    std::cerr << "fogbot-bench-stream: profile: " << e.what() << "\n";
    return 2;
  }
  spec.seconds = seconds;
  spec.bin_dir = bin_dir;
  {
    std::string rest = edge_args;
    for (;;) {
      const auto bar = rest.find('|');
      spec.edge_args.push_back(split_words(rest.substr(0, bar)));
      if (bar == std::string::npos) break;
      rest = rest.substr(bar + 1);
    }
  }
  const std::size_t on_modes = spec.edge_args.size();
  // Mode 0 is video off, 1.. the edge_args sets; the order rotates between repeats.
  std::vector<std::vector<json>> runs(on_modes + 1);
  json all = json::array();
  for (int r = 0; r < repeats; ++r) {
    spec.seed = 1000 + static_cast<std::uint64_t>(r);
    for (std::size_t k = 0; k <= on_modes; ++k) {
      const std::size_t mode = (k + static_cast<std::size_t>(r)) % (on_modes + 1);
      spec.video = mode != 0;
      spec.mode = mode == 0 ? 0 : mode - 1;
      json run = run_once(spec);
      run["repeat"] = r;
      if (spec.video) run["edge_args"] = spec.edge_args[spec.mode];
      std::cerr << "fogbot-bench-stream: repeat " << r << " video " << (spec.video ? "on" : "off")
                << (spec.video && on_modes > 1 ? " mode " + std::to_string(mode) : "") << ": "
                << (run.contains("error") ? run["error"].dump() : run["drive_one_way"].dump()) << "\n";
      if (!run.contains("error")) runs[mode].push_back(run);
      all.push_back(run);
    }
  }
  json summary = json::object();
  const std::array<const char*, 22> figures{
      "/drive_one_way/median_ms",   "/drive_one_way/p99_ms",         "/drive_one_way/max_ms",
      "/drive_age_as_judged/p99",   "/edge_clock_offset_ms",         "/teleop_stale",
      "/telemetry_age/median_ms",   "/telemetry_age/p99_ms",         "/view_age/median_ms",
      "/view_frames_per_s",         "/uplink/kbit_per_s_delivered",  "/uplink/pending_peak",
      "/server_stream/frames_usable", "/server_stream/newest_frame_age_ms/median",
      "/server_stream/newest_frame_age_ms/p90", "/edge_frames_per_s", "/frames_usable_share",
      "/frames_usable_per_s", "/edge_video_rate/pacing_kbps", "/edge_video_rate/decreases",
      "/edge_video_rate/jpeg_quality", "/uplink/queue_drops"};
  // With one set of edge_args the modes keep their names video_off and video_on; with several, each
  // "on" mode is named by its flags.
  const auto mode_name = [&](std::size_t mode) {
    if (mode == 0) return std::string("video_off");
    if (on_modes == 1) return std::string("video_on");
    std::string name = "video_on";
    for (const std::string& w : spec.edge_args[mode - 1]) name += " " + w;
    return name;
  };
  json added = json::object();
  for (std::size_t mode = 0; mode <= on_modes; ++mode) {
    json m = json::object();
    for (const char* f : figures) m[f] = over_repeats(runs[mode], json::json_pointer(f));
    summary[mode_name(mode)] = m;
  }
  const json p99_off = summary["video_off"]["/drive_one_way/p99_ms"];
  for (std::size_t mode = 1; mode <= on_modes; ++mode) {
    const json p99_on = summary[mode_name(mode)]["/drive_one_way/p99_ms"];
    added[mode_name(mode)] = p99_off.is_null() || p99_on.is_null()
                                 ? json()
                                 : json(p99_on["median"].get<double>() - p99_off["median"].get<double>());
  }
  json out = {{"bench", "stream_priority"},
              {"profile", netsim::describe(spec.profile)},
              {"seconds", seconds},
              {"repeats", repeats},
              {"edge_args", edge_args},
              {"summary", summary},
              {"drive_p99_added_by_video_ms", on_modes == 1 ? added["video_on"] : added},
              {"runs", all}};
  std::cout << out.dump(2) << "\n";
  return std::any_of(runs.begin(), runs.end(), [](const std::vector<json>& r) { return r.empty(); }) ? 1 : 0;
}
