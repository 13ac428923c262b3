// fogbot-bench-detect-offload: streaming robots served by one relay node with its own detection only,
// and with two fogbot-detector workers (docs/fleet.md, "Detection workers"), through the real programs
// on loopback.
//
// For each mode it starts a nats-server (scenario::NatsCluster, one server), one fogbot-server relay
// node (--cluster, --detect-offload never or always) and, for offload, two fogbot-detector processes.
// This process plays N emulated robots and N operators (bench/emulated_fleet.hpp; each its own key
// and UDP socket; operator k bound to robot k): the robots stream a recorded camera stream
// (sim/emulator/frame_recording.hpp; by default the build's, fogbot-record-frames: the vision
// tests' approach from 6 m to 0.5 m, 640x480 JPEG q80, 30 frames, looped) at rate_hz each,
// fragmented with parity as the edge sends them, and the operators receive the node's detections.
// Robots are added count by count; each count streams for a second of warm-up, then `seconds`
// measured.
//
//   fogbot-bench-detect-offload [seconds=6] [robots=2,4,8,16] [rate_hz=15] [worker_priority=idle] [bin_dir]
//                               [recording=the build's data/approach_30.fbrec]
//   fogbot-bench-detect-offload settings [jobs=60] [recording]
// `settings`: in this process, no programs: one worker's time per job (DetectService::run) when two
// nodes of different detector settings (the defaults; decimation 3 without ROI) share it, their
// robots' jobs alternating, so that the settings change at every job. Three cases: the worker as it
// was (one pipeline, replaced at each change, and libapriltag's decode table with it), a cache of
// one pipeline (replaced at each change, the table held), and the cache of four (the default). Prints
// per case the median, p90 and max of the jobs' times, the first job of each settings apart.
// worker_priority is the node's --worker-priority (idle, the server's default: its own detection runs
// on spare CPU only; low; normal). The fogbot-detector processes run at normal priority.
// Prints JSON: per mode and robot count, the frames sent and detected in the window, the fraction
// detected, the robots served (at least 90 % of their frames detected), the latency from a frame's
// last fragment sent to its detections at the operator (median, p90, p99), and the CPU (in cores) of
// the node, of the workers and of this process. {"error": ...} and exit 1 when it cannot run.
#include <unistd.h>

#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <filesystem>
#include <optional>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "bench/emulated_fleet.hpp"
#include "common/percentiles_json.hpp"
#include "protocol/transport/endpoint.hpp"
#include "scenario/harness_config.hpp"
#include "scenario/nats_cluster.hpp"
#include "scenario/process.hpp"
#include "server/detect/detect_service.hpp"
#include "sim/emulator/frame_recording.hpp"

#if !defined(FOGBOT_BIN_DIR) || !defined(FOGBOT_RECORDING)
#error "FOGBOT_BIN_DIR and FOGBOT_RECORDING must be defined"
#endif

namespace {

using namespace fogbot;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using transport::udp;

constexpr std::uint32_t kNode = 1, kFirstRobot = 100, kFirstOperator = 1000;


std::vector<std::size_t> parse_counts(const std::string& text) {
  std::vector<std::size_t> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(static_cast<std::size_t>(std::stoul(item)));
  return out;
}

/// A streaming robot of the bench and when each of its frames' last fragment went.
struct Robot {
  bench::EmulatedRobotPeer peer;
  std::map<std::uint32_t, std::int64_t> sent_us;
};

struct Processes {
  fs::path dir;
  std::vector<std::unique_ptr<scenario::ChildProcess>> all;
  scenario::ChildProcess& spawn(const std::string& name, const std::string& program, const std::vector<std::string>& args) {
    all.push_back(std::make_unique<scenario::ChildProcess>(
        scenario::SpawnSpec{name, program, args, (dir / (name + ".log")).string()}));
    return *all.back();
  }
  ~Processes() {
    for (auto it = all.rbegin(); it != all.rend(); ++it) (*it)->terminate(3000ms);
  }
};

int fail(const std::string& why) {
  std::cout << nlohmann::json{{"bench", "detect_offload"}, {"error", why}}.dump(2) << "\n";
  return 1;
}

/// One mode's run over every robot count; the points are appended to `points`.
std::string run_mode(bool offload, const std::vector<std::size_t>& counts, double seconds, double rate_hz,
                     const std::string& worker_priority, const std::string& bin_dir, const std::string& nats_program,
                     const std::shared_ptr<const sim::FrameRecording>& frames, nlohmann::json& points,
                     nlohmann::json& summaries) {
  const std::size_t max_robots = *std::max_element(counts.begin(), counts.end());
  const fs::path dir = fs::temp_directory_path() / ("fogbot-bench-detect-" + std::to_string(::getpid()) +
                                                    (offload ? "-offload" : "-local"));
  fs::remove_all(dir);
  fs::create_directories(dir / "keys");
  const auto make_key = [](std::uint32_t id, protocol::PeerRole role) {
    return protocol::KeyFile{id, role, protocol::generate_key()};
  };
  const protocol::KeyFile node_key = make_key(kNode, protocol::PeerRole::server);
  protocol::write_key_file(dir / "keys/node-1.key", node_key, true);
  transport::asio::io_context io;
  std::vector<Robot> robots(max_robots);
  std::vector<bench::DetectionWatcher> operators(max_robots);
  for (std::size_t i = 0; i < max_robots; ++i) {
    bench::EmulatedRobotPeer& r = robots[i].peer;
    r.key = make_key(kFirstRobot + static_cast<std::uint32_t>(i), protocol::PeerRole::robot);
    operators[i].key = make_key(kFirstOperator + static_cast<std::uint32_t>(i), protocol::PeerRole::operator_console);
    for (auto [key, ring] : {std::pair{&r.key, &r.ring}, std::pair{&operators[i].key, &operators[i].ring}}) {
      protocol::write_key_file(dir / "keys" / ("peer-" + std::to_string(key->id) + ".key"), *key, true);
      ring->add(kNode, protocol::PeerRole::server, key->key);
    }
  }
  std::string error;
  {
    Processes processes;
    processes.dir = dir;
    std::unique_ptr<scenario::NatsCluster> nats;
    try {
      scenario::NatsClusterConfig config;
      config.program = nats_program;
      config.servers = 1;
      config.seed = static_cast<std::uint32_t>(::getpid()) + (offload ? 1u : 0u);
      config.work_dir = dir / "nats";
      config.keep_files = true;
      nats = std::make_unique<scenario::NatsCluster>(config);
    } catch (const std::exception& e) {
      return e.what();
    }
    const std::uint16_t port = scenario::free_udp_port();
    scenario::ChildProcess& node = processes.spawn(
        "node", bin_dir + "/fogbot-server",
        {"--listen", "127.0.0.1:" + std::to_string(port), "--keys", (dir / "keys").string(), "--server-id", "1",
         "--cluster", nats->url(0), "--no-view", "--max-sessions", "4096", "--worker-priority", worker_priority,
         "--detect-offload", offload ? "always" : "never",
         "--report", (dir / "node.json").string()});
    std::vector<scenario::ChildProcess*> workers;
    if (offload) {
      for (int w = 1; w <= 2; ++w) {
        workers.push_back(&processes.spawn("worker-" + std::to_string(w), bin_dir + "/fogbot-detector",
                                           {"--nats", nats->url(0), "--keys", (dir / "keys").string(), "--worker-id",
                                            std::to_string(w)}));
      }
    }
    std::this_thread::sleep_for(2000ms);
    const udp::endpoint relay(transport::asio::ip::make_address("127.0.0.1"), port);
    const std::uint64_t epoch = static_cast<std::uint64_t>(transport::wall_us());
    const std::int64_t start_us = transport::now_us();
    for (std::size_t i = 0; i < max_robots; ++i) {
      sim::EmulatedRobotConfig config;
      config.robot_id = robots[i].peer.key.id;
      config.epoch = epoch;
      config.hello_retry_us = 200'000;
      config.start_offset_us = static_cast<std::int64_t>(i % 100) * 1000;  // spreads their frame ticks
      config.frames = frames;
      config.frame_rate_hz = rate_hz;
      robots[i].peer.open(io, relay, config, start_us);
      operators[i].open(io, relay, robots[i].peer.key.id);
    }
    std::size_t streaming = 0;
    // Hellos, telemetry and frames of the first `streaming` robots, until `until_us`.
    const auto run = [&](std::int64_t until_us) {
      while (transport::now_us() < until_us) {
        const std::int64_t now_us = transport::now_us();
        for (std::size_t i = 0; i < max_robots; ++i) {
          const auto sent = robots[i].peer.pump(now_us, i < streaming);
          if (sent.frame) robots[i].sent_us[sent.frame->frame_id] = transport::now_us();
          if (robots[i].peer.robot->state() == sim::EmulatedRobotState::accepted) operators[i].pump(now_us);
        }
        io.run_for(1ms);
        io.restart();
      }
    };
    run(transport::now_us() + 2'000'000);  // every peer says hello
    for (const std::size_t count : counts) {
      streaming = count;
      run(transport::now_us() + 1'000'000);  // warm-up: the new robots' workers start
      const std::int64_t from_us = transport::now_us();
      const double node_cpu0 = scenario::read_cpu_seconds(node.pid()).value_or(0), self0 = scenario::self_cpu_seconds();
      double workers0 = 0;
      for (auto* w : workers) workers0 += scenario::read_cpu_seconds(w->pid()).value_or(0);
      run(from_us + static_cast<std::int64_t>(seconds * 1e6));
      const std::int64_t to_us = transport::now_us();
      const double wall_s = static_cast<double>(to_us - from_us) / 1e6;
      const double node_cpu = (scenario::read_cpu_seconds(node.pid()).value_or(0) - node_cpu0) / wall_s;
      double workers1 = 0;
      for (auto* w : workers) workers1 += scenario::read_cpu_seconds(w->pid()).value_or(0);
      run(to_us + 500'000);  // detections of the window's last frames
      std::uint64_t sent = 0, detected = 0;
      std::size_t served = 0;
      std::vector<double> latency_ms;
      for (std::size_t i = 0; i < count; ++i) {
        std::uint64_t robot_sent = 0, robot_detected = 0;
        for (const auto& [id, at_us] : robots[i].sent_us) {
          if (at_us < from_us || at_us >= to_us) continue;
          ++robot_sent;
          const auto it = operators[i].detected_us.find(id);
          if (it == operators[i].detected_us.end()) continue;
          ++robot_detected;
          latency_ms.push_back(static_cast<double>(it->second - at_us) / 1000.0);
        }
        sent += robot_sent;
        detected += robot_detected;
        served += robot_sent > 0 && static_cast<double>(robot_detected) >= 0.9 * static_cast<double>(robot_sent);
      }
      using stats::Stat;
      points.push_back({{"mode", offload ? "two_workers" : "local"},
                        {"robots", count},
                        {"rate_hz", rate_hz},
                        {"frames_sent", sent},
                        {"frames_detected", detected},
                        {"detected_fraction", sent ? static_cast<double>(detected) / static_cast<double>(sent) : 0.0},
                        {"robots_served", served},
                        {"latency", stats::to_json(stats::summarize(latency_ms), {Stat::median, Stat::p90, Stat::p99}, "_ms")},
                        {"node_cpu_cores", node_cpu},
                        {"workers_cpu_cores", (workers1 - workers0) / wall_s},
                        {"bench_cpu_cores", (scenario::self_cpu_seconds() - self0) / wall_s}});
      std::cerr << points.back().dump() << "\n";
    }
    streaming = 0;
    // The node's own account of where the frames went (its report's detect_offload and cameras).
    node.terminate(5000ms);
    std::ifstream in(dir / "node.json");
    const nlohmann::json report = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
    if (report.is_object()) {
      nlohmann::json summary{{"mode", offload ? "two_workers" : "local"}};
      if (report.contains("detect_offload")) summary["detect_offload"] = report["detect_offload"];
      std::uint64_t dropped = 0, processed = 0;
      const auto per_robot = report["vision"].value("per_robot", nlohmann::json::object());
      for (const auto& [robot, camera] : per_robot.items()) {
        dropped += camera.value("dropped", std::uint64_t{0});
        processed += camera.value("processed", std::uint64_t{0});
      }
      summary["local_worker_frames"] = {{"processed", processed}, {"dropped", dropped}};
      summaries.push_back(summary);
    }
  }
  fs::remove_all(dir);
  return error;
}

}  // namespace

/// Median, p90 and max of a sample (ms), and its count.
nlohmann::json summary_ms(std::vector<double> v) {
  if (v.empty()) return {{"count", 0}};
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))]; };
  return {{"count", v.size()}, {"median_ms", at(0.5)}, {"p90_ms", at(0.9)}, {"max_ms", v.back()}};
}

/// The `settings` mode (above).
int run_settings(int jobs, const sim::FrameRecording& frames) {
  using server::vision::DetectorConfig;
  DetectorConfig other;
  other.quad_decimate = 3.0f;
  other.use_roi = false;
  const std::array<DetectorConfig, 2> settings{DetectorConfig{}, other};
  struct Case {
    const char* name;
    std::size_t pipelines;  // 0: the worker as it was
  };
  nlohmann::json cases = nlohmann::json::array();
  for (const Case c : {Case{"one_pipeline_table_freed", 0}, Case{"cache_of_1", 1}, Case{"cache_of_4", 4}}) {
    // As the worker was: one pipeline, replaced by emplace (the old one, and the table it alone
    // held, destroyed first). Else a DetectService with its cache.
    std::optional<server::vision::FramePipeline> single;
    std::optional<server::detect::DetectService> service;
    if (c.pipelines == 0) {
      single.emplace(settings[0]);
    } else {
      service.emplace(DetectorConfig{}, 1, c.pipelines);
    }
    std::array<server::vision::TrackingState, 2> tracking{};
    std::vector<double> first_ms, change_ms;
    std::array<bool, 2> seen{};
    int current = 0;
    for (int i = 0; i < jobs; ++i) {
      const int which = i % 2;
      const auto& frame = frames.frames[static_cast<std::size_t>(i / 2) % frames.frames.size()];
      const auto from = std::chrono::steady_clock::now();
      if (single) {
        if (which != current) {
          single.emplace(settings[static_cast<std::size_t>(which)]);
          current = which;
        }
        single->restore_tracking(tracking[static_cast<std::size_t>(which)]);
        if (!single->process(static_cast<std::uint32_t>(i), 0, frame.jpeg)) return fail("a recorded frame was refused");
        tracking[static_cast<std::size_t>(which)] = single->tracking_state();
      } else {
        server::detect::DetectJob job;
        job.node_id = 1 + static_cast<std::uint32_t>(which);
        job.job_id = static_cast<std::uint64_t>(i) + 1;
        job.robot_id = 100 + static_cast<std::uint32_t>(which);
        job.frame_id = static_cast<std::uint32_t>(i);
        job.detector = settings[static_cast<std::size_t>(which)];
        job.tracking = tracking[static_cast<std::size_t>(which)];
        job.jpeg = frame.jpeg;
        const auto reply = service->run(job);
        if (reply.status != server::detect::DetectStatus::ok) return fail("a recorded frame was refused");
        tracking[static_cast<std::size_t>(which)] = reply.tracking;
      }
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - from).count();
      (seen[static_cast<std::size_t>(which)] ? change_ms : first_ms).push_back(ms);
      seen[static_cast<std::size_t>(which)] = true;
    }
    nlohmann::json out{{"case", c.name}, {"first_job_of_each_settings", summary_ms(first_ms)},
                       {"other_jobs", summary_ms(change_ms)}};
    if (service) {
      const auto& p = service->pipeline_stats();
      out["pipelines"] = {{"built", p.built}, {"hits", p.hits}, {"evicted", p.evicted}};
    }
    cases.push_back(out);
  }
  std::cout << nlohmann::json{{"bench", "detect_offload"}, {"mode", "settings"}, {"jobs", jobs},
                              {"settings", "alternating: defaults, decimate 3 without ROI"},
                              {"cores", std::thread::hardware_concurrency()}, {"cases", cases}}
                   .dump(2)
            << "\n";
  return 0;
}

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "settings") {
    const int jobs = argc > 2 ? std::atoi(argv[2]) : 60;
    if (jobs < 4 || jobs > 100000) {
      std::cerr << "fogbot-bench-detect-offload settings [jobs 4..100000] [recording]\n";
      return 2;
    }
    try {
      return run_settings(jobs, sim::load_recording(argc > 3 ? argv[3] : FOGBOT_RECORDING));
    } catch (const std::invalid_argument& e) {
      std::cerr << "fogbot-bench-detect-offload: " << e.what() << "\n";
      return 2;
    }
  }
  const double seconds = argc > 1 ? std::atof(argv[1]) : 6.0;
  std::vector<std::size_t> counts;
  try {
    counts = parse_counts(argc > 2 ? argv[2] : "2,4,8,16");
  } catch (const std::exception&) {
    counts.clear();
  }
  const double rate_hz = argc > 3 ? std::atof(argv[3]) : 15.0;
  const std::string worker_priority = argc > 4 ? argv[4] : "idle";
  const std::string bin_dir = argc > 5 ? argv[5] : FOGBOT_BIN_DIR;
  const std::string recording = argc > 6 ? argv[6] : FOGBOT_RECORDING;
  if (!(seconds >= 1 && seconds <= 600) || counts.empty() || counts.front() == 0 || *std::max_element(counts.begin(), counts.end()) > 200 ||
      !(rate_hz >= 1 && rate_hz <= 60) ||
      (worker_priority != "idle" && worker_priority != "low" && worker_priority != "normal")) {
    std::cerr << "fogbot-bench-detect-offload: [seconds 1..600] [robots, e.g. 2,4,8 (1..200)] [rate_hz 1..60] "
                 "[worker_priority idle|low|normal] [bin_dir] [recording]\n";
    return 2;
  }
  std::shared_ptr<const sim::FrameRecording> frames;
  try {
    frames = std::make_shared<const sim::FrameRecording>(sim::load_recording(recording));
  } catch (const std::invalid_argument& e) {
    std::cerr << "fogbot-bench-detect-offload: " << e.what() << "\n";
    return 2;
  }
  const std::string nats = scenario::find_program("nats-server");
  if (nats.empty()) return fail("nats-server is not installed");
  nlohmann::json points = nlohmann::json::array(), summaries = nlohmann::json::array();
  for (const bool offload : {false, true}) {
    const std::string error = run_mode(offload, counts, seconds, rate_hz, worker_priority, bin_dir, nats, frames, points, summaries);
    if (!error.empty()) return fail(error);
  }
  std::cout << nlohmann::json{{"bench", "detect_offload"},
                              {"seconds_per_point", seconds},
                              {"node_worker_priority", worker_priority},
                              {"recording", recording},
                              {"recorded_frames", frames->frames.size()},
                              {"cores", std::thread::hardware_concurrency()},
                              {"points", points},
                              {"nodes", summaries}}
                   .dump(2)
            << "\n";
  return 0;
}
