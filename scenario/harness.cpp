#include "scenario/harness.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

#include "scenario/scripts.hpp"
#include "sim/network/udp_proxy.hpp"

namespace fogbot::scenario {
namespace {

namespace fs = std::filesystem;
using boost::asio::ip::udp;
using Clock = std::chrono::steady_clock;
using netsim::Direction;

constexpr int kRobotId = 10;  // fogbot-server is sender 1
constexpr int kOperatorId = 20;
constexpr std::size_t kCaptureLimit = 2000;
constexpr int kGarbagePerTarget = 100;
constexpr std::size_t kReplayPerHop = 200;
constexpr int kPortsPerSlot = 10;
const char* const kPrograms[] = {"fogbot-keygen", "fogbot-server", "fogbot-edge", "fogbot-console"};

std::mutex log_mutex;
std::atomic<bool> stop_flag{false};
static_assert(std::atomic<bool>::is_always_lock_free, "request_stop() runs in a signal handler");

std::chrono::milliseconds ms(double seconds) {
  return std::chrono::milliseconds(static_cast<int64_t>(std::max(0.0, seconds) * 1000.0));
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

HopCounters hop_from(const netsim::DirectionStats& s) {
  HopCounters h;
  h.sent = s.received;
  h.delivered = s.forwarded;
  h.lost = s.model.lost;
  h.duplicated = s.model.duplicated;
  h.reordered = s.model.reordered;
  h.out_of_order = s.model.out_of_order;
  h.dropped = s.model.queue_drops + s.pending_drops + s.no_client_drops + s.send_errors + s.blackholed;
  h.injected = s.injected;
  return h;
}

// One spawned process and what the harness knows about it.
struct Spawned {
  std::unique_ptr<ChildProcess> process;
  std::string role;  // "server", "edge", "console", "intruder"
  std::optional<std::string> report_path;
  bool main_console = false;
  bool sigkilled_by_us = false;
  bool terminated_by_us = false;
  bool exit_noted = false;
};

class Trial {
 public:
  Trial(const HarnessConfig& config, int index, int slot)
      : config_(config), index_(index), seed_(trial_seed(config.seed, index)) {
    int base = config.base_port + slot * kPortsPerSlot;
    server_port_ = static_cast<uint16_t>(base);
    console_proxy_port_ = static_cast<uint16_t>(base + 1);
    edge_proxy_port_ = static_cast<uint16_t>(base + 2);
    intruder_proxy_port_ = static_cast<uint16_t>(base + 3);
    dir_ = fs::path(config.work_dir) / ("trial-" + std::to_string(index));
    result_.index = index;
    result_.seed = seed_;
    result_.scenario = std::string(to_string(config.kind));
    result_.profile = config.profile_spec;
  }

  ~Trial() { stop_proxies(); }

  TrialResult run() {
    try {
      setup();
      drive();
    } catch (const std::exception& error) {
      result_.failures.push_back(std::string("harness: ") + error.what());
      log(std::string("error: ") + error.what());
    }
    finish();
    return result_;
  }

 private:
  double scaled(double seconds) const { return seconds * config_.time_scale; }
  double elapsed_s() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

  void log(const std::string& message) {
    if (!config_.verbose) return;
    std::lock_guard lock(log_mutex);
    std::cerr << "fogbot-scenario: trial " << index_ << " t=" << static_cast<int>(elapsed_s() * 10) / 10.0
              << "s: " << message << "\n";
  }

  void fault(const std::string& what, const std::string& detail) {
    result_.faults.push_back({elapsed_s(), what, detail});
    log(what + (detail.empty() ? "" : ": " + detail));
  }

  std::string program(const char* name) const { return (fs::path(config_.bin_dir) / name).string(); }
  std::string addr(uint16_t port) const { return "127.0.0.1:" + std::to_string(port); }

  void keygen(int id, const char* role, const fs::path& out) {
    ChildProcess p({"keygen", program("fogbot-keygen"),
                    {"--id", std::to_string(id), "--role", role, "--out", out.string()},
                    (dir_ / "keygen.log").string()});
    auto status = p.wait_for(std::chrono::seconds(10));
    if (!status || status->signaled || status->code != 0) {
      throw std::runtime_error("fogbot-keygen failed for " + out.string() + ": " +
                               (status ? describe(*status) : "timed out"));
    }
  }

  Spawned& spawn(const std::string& role, const char* binary, std::vector<std::string> args, bool with_report,
                 bool main_console = false) {
    int& count = instance_count_[role];
    ++count;
    std::string name = count == 1 ? role : role + "#" + std::to_string(count);
    std::string stem = count == 1 ? role : role + "-" + std::to_string(count);
    Spawned s;
    s.role = role;
    s.main_console = main_console;
    if (with_report) {
      s.report_path = (dir_ / (stem + ".json")).string();
      args.push_back("--report");
      args.push_back(*s.report_path);
    }
    if (config_.trace && (role == "server" || role == "edge")) {
      args.push_back("--trace");
      args.push_back((dir_ / (stem + ".trace.jsonl")).string());
    }
    s.process = std::make_unique<ChildProcess>(
        SpawnSpec{name, program(binary), std::move(args), (dir_ / (stem + ".log")).string()});
    log("started " + name + " (pid " + std::to_string(s.process->pid()) + ")");
    processes_.push_back(std::move(s));
    return processes_.back();
  }

  Spawned* latest(const std::string& role) {
    for (auto it = processes_.rbegin(); it != processes_.rend(); ++it) {
      if (it->role == role) return &*it;
    }
    return nullptr;
  }

  void start_server() {
    spawn("server", "fogbot-server",
          {"--listen", addr(server_port_), "--keys", (dir_ / "keys").string(), "--worker-priority",
           config_.server_worker_priority},
          true);
  }

  void start_edge() {
    const char* scene = config_.kind == Kind::static_pickup   ? "static"
                        : config_.kind == Kind::carrier_pickup ? "carrier"
                                                               : "empty";
    double duration_s = timeout_s() + 30;  // a safety net: an orphan ends by itself
    spawn("edge", "fogbot-edge",
          {"--server", addr(edge_proxy_port_), "--key", (dir_ / "keys" / "robot-10.key").string(), "--scene", scene,
           "--seed", std::to_string(seed_), "--duration-s", std::to_string(static_cast<int>(duration_s))},
          true);
  }

  void start_console(const std::string& role, const std::string& script, uint16_t port, const fs::path& key,
                     bool main_console) {
    int n = instance_count_[role] + 1;
    fs::path script_path = dir_ / (role + "-" + std::to_string(n) + ".script");
    write_file(script_path, script);
    spawn(role, "fogbot-console",
          {"--server", addr(port), "--key", key.string(), "--robot", std::to_string(kRobotId), "--script",
           script_path.string(), "--headless"},
          true, main_console);
  }

  double timeout_s() const {
    if (config_.timeout_s > 0) return config_.timeout_s;
    // The fault timeline and its drive loop stretch with --time-scale (a long soak), so does its limit.
    const double scale = config_.kind == Kind::faults ? std::max(1.0, config_.time_scale) : 1.0;
    return default_timeout_s(config_.kind) * scale;
  }

  std::unique_ptr<netsim::UdpProxy> make_proxy(uint16_t listen, const netsim::Profile& profile, uint64_t seed) {
    netsim::ProxyConfig pc;
    pc.listen = udp::endpoint(boost::asio::ip::address_v4::loopback(), listen);
    pc.upstream = udp::endpoint(boost::asio::ip::address_v4::loopback(), server_port_);
    pc.forward = profile;
    pc.back = profile;
    pc.seed = seed;
    pc.capture_limit = kCaptureLimit;
    return std::make_unique<netsim::UdpProxy>(io_, pc);
  }

  void setup() {
    fs::create_directories(dir_ / "keys");
    fs::create_directories(dir_ / "wrong");
    keygen(kRobotId, "robot", dir_ / "keys" / "robot-10.key");
    keygen(kOperatorId, "operator", dir_ / "keys" / "operator-20.key");
    if (config_.kind == Kind::faults) {
      keygen(kOperatorId, "operator", dir_ / "wrong" / "operator-20.key");  // same id, other key
    }
    netsim::Profile profile = netsim::parse_profile(config_.profile_spec);
    console_proxy_ = make_proxy(console_proxy_port_, profile, seed_ ^ 0xC0);
    edge_proxy_ = make_proxy(edge_proxy_port_, profile, seed_ ^ 0xED);
    if (config_.kind == Kind::faults) intruder_proxy_ = make_proxy(intruder_proxy_port_, netsim::Profile{}, seed_);
    work_.emplace(boost::asio::make_work_guard(io_));
    io_thread_ = std::thread([this] { io_.run(); });
    started_ = Clock::now();
    log("ports server " + std::to_string(server_port_) + ", console proxy " + std::to_string(console_proxy_port_) +
        ", edge proxy " + std::to_string(edge_proxy_port_) + "; profile " + config_.profile_spec);

    start_server();
    std::this_thread::sleep_for(ms(scaled(0.5)));
    start_edge();
    std::this_thread::sleep_for(ms(scaled(0.5)));
    std::string script;
    switch (config_.kind) {
      case Kind::static_pickup:
      case Kind::carrier_pickup: script = pickup_script(config_.pickup_timeout_s); break;
      case Kind::teleop: script = teleop_course_script(); break;
      case Kind::faults: script = drive_loop_script(static_cast<int>(std::max(5.0, scaled(30)))); break;
    }
    start_console("console", script, console_proxy_port_, dir_ / "keys" / "operator-20.key",
                  config_.kind != Kind::faults);
    console_started_s_ = elapsed_s();
    if (config_.kind == Kind::faults) plan_faults();
    if (config_.kind == Kind::teleop) plan_link_cut();
  }

  // A liveness stop-latency probe: the course starts with a 4 s leg; 2.5 s after the console
  // started, the console -> server hop goes silent for 1.5 s, so the edge must stop on its own.
  void plan_link_cut() {
    timeline_.push_back({console_started_s_ + scaled(2.5), [this] {
                           console_proxy_->set_paused(Direction::forward, true);
                           fault("cut_console_link", "console -> server silent for 1.5 s while driving");
                         }});
    timeline_.push_back({console_started_s_ + scaled(4.0), [this] {
                           console_proxy_->set_paused(Direction::forward, false);
                           fault("restore_console_link", "");
                         }});
  }

  void plan_faults() {
    auto at = [&](double t, std::function<void()> action) {
      timeline_.push_back({console_started_s_ + scaled(t), std::move(action)});
    };
    // The server is killed and restarted first, so that the faults after it reach server#2, whose
    // report (rejections by reason) survives to the end of the trial.
    at(3, [this] {
      if (auto* s = latest("server")) {
        s->sigkilled_by_us = true;
        s->process->send_signal(SIGKILL);
        fault("kill_server", "kill -9 while driving");
      }
    });
    at(5, [this] {
      if (auto* s = latest("server")) s->process->wait_for(std::chrono::seconds(2));
      start_server();
      fault("restart_server", "");
      to_edge_at_restart_ = from_server(*edge_proxy_);
      to_console_at_restart_ = from_server(*console_proxy_);
    });
    at(8, [this] { garbage_burst(); });
    at(10, [this] {
      start_console("intruder", intruder_script(), intruder_proxy_port_, dir_ / "wrong" / "operator-20.key", false);
      fault("wrong_key", "a console with a wrong operator key via port " + std::to_string(intruder_proxy_port_));
    });
    // Captures from before the restart, re-sent to the new server: its replay window is fresh.
    at(14, [this] { replay("captures from before and after the server restart"); });
    at(15, [this] {
      if (auto* s = latest("intruder")) terminate(*s);
    });
    at(17, [this] {
      // Recovery: by now the edge and the console must have found the restarted server (it sends
      // them nothing until they register again).
      if (from_server(*edge_proxy_) == to_edge_at_restart_) {
        result_.failures.push_back("the edge did not reconnect to the restarted server within " +
                                   std::to_string(static_cast<int>(scaled(12))) + " s");
      }
      if (from_server(*console_proxy_) == to_console_at_restart_) {
        result_.failures.push_back("the console did not reconnect to the restarted server within " +
                                   std::to_string(static_cast<int>(scaled(12))) + " s");
      }
      if (auto* e = latest("edge")) terminate(*e);
      fault("stop_edge", "SIGTERM to the edge agent");
    });
    at(18, [this] {
      start_edge();
      fault("restart_edge", "");
    });
    at(22, [this] {
      if (auto* c = latest("console")) {
        if (c->process->running()) {
          c->sigkilled_by_us = true;
          c->process->send_signal(SIGKILL);
          fault("kill_console", "kill -9 of the operator console");
        }
      }
    });
    at(24, [this] {
      start_console("console", recovery_script(), console_proxy_port_, dir_ / "keys" / "operator-20.key", true);
      fault("restart_console", "recovery script");
    });
  }

  // Datagrams that came from the server itself through a proxy's back direction (our replays and
  // garbage, injected, do not count).
  static uint64_t from_server(const netsim::UdpProxy& proxy) { return proxy.stats(Direction::back).received; }

  void terminate(Spawned& s) {
    if (!s.process->running()) return;
    s.terminated_by_us = true;
    s.process->send_signal(SIGTERM);
    s.process->wait_for(ms(config_.grace_s));
    if (s.process->running()) s.process->send_signal(SIGKILL);
    s.process->wait_for(std::chrono::seconds(5));
  }

  std::vector<uint8_t> garbage(std::mt19937_64& rng, const std::vector<netsim::Captured>& real) {
    std::uniform_int_distribution<int> size(0, 1400);
    std::vector<uint8_t> bytes(static_cast<std::size_t>(size(rng)));
    for (auto& b : bytes) b = static_cast<uint8_t>(rng());
    // A quarter start like a real datagram, so that they get past the first checks.
    if (!real.empty() && rng() % 4 == 0) {
      const auto& model = real[rng() % real.size()].bytes;
      std::size_t prefix = std::min<std::size_t>(model.size(), 24);
      if (bytes.size() < prefix) bytes.resize(prefix);
      std::copy(model.begin(), model.begin() + static_cast<std::ptrdiff_t>(prefix), bytes.begin());
    }
    return bytes;
  }

  void garbage_burst() {
    std::mt19937_64 rng(seed_ ^ 0x6A5BA6E);
    auto real = console_proxy_->captured();
    udp::socket socket(io_, udp::endpoint(boost::asio::ip::address_v4::loopback(), 0));
    boost::system::error_code ignored;
    auto send_to = [&](const udp::endpoint& to, uint64_t& budget) {
      for (int i = 0; i < kGarbagePerTarget; ++i) {
        auto bytes = garbage(rng, real);
        socket.send_to(boost::asio::buffer(bytes), to, 0, ignored);
        ++budget;
      }
    };
    udp::endpoint server(boost::asio::ip::address_v4::loopback(), server_port_);
    send_to(server, result_.budgets["server"].garbage);
    // Through each proxy's upstream side, as if from the client's address (sending to the proxy's
    // listen port would make the garbage socket its "last client").
    for (auto* proxy : {console_proxy_.get(), edge_proxy_.get()}) {
      for (int i = 0; i < kGarbagePerTarget; ++i) {
        proxy->inject(Direction::forward, garbage(rng, real), true);
        ++result_.budgets["server"].garbage;
      }
    }
    if (auto edge = edge_proxy_->last_client()) send_to(*edge, result_.budgets["edge"].garbage);
    if (auto console = console_proxy_->last_client()) send_to(*console, result_.budgets["console"].garbage);
    fault("garbage", std::to_string(kGarbagePerTarget) + " datagrams at each port");
  }

  void replay(const std::string& when) {
    std::size_t total = 0;
    for (auto [proxy, role] : {std::pair{console_proxy_.get(), "console"}, std::pair{edge_proxy_.get(), "edge"}}) {
      std::size_t forward = 0, back = 0;
      for (const auto& c : proxy->captured()) {
        if (c.direction == Direction::forward && forward < kReplayPerHop) {
          proxy->inject(Direction::forward, c.bytes, false);
          ++forward;
        } else if (c.direction == Direction::back && back < kReplayPerHop) {
          proxy->inject(Direction::back, c.bytes, false);
          ++back;
        }
      }
      result_.budgets["server"].replayed += forward;
      result_.budgets[role].replayed += back;
      total += forward + back;
    }
    fault("replay", std::to_string(total) + " captured datagrams re-sent " + when);
  }

  void note_exits() {
    for (auto& s : processes_) {
      if (s.exit_noted) continue;
      auto status = s.process->poll();
      if (!status) continue;
      s.exit_noted = true;
      log(s.process->name() + " ended: " + describe(*status));
      bool ours = s.sigkilled_by_us || s.terminated_by_us;
      if (!ours && (s.role == "server" || s.role == "edge") && !ending_) {
        result_.failures.push_back(s.process->name() + " ended on its own: " + describe(*status));
      }
    }
  }

  void drive() {
    double deadline_s = console_started_s_ + timeout_s();
    double next_sample_s = 0;
    std::size_t next_event = 0;
    while (true) {
      double now = elapsed_s();
      if (now >= next_sample_s) {
        for (auto& s : processes_) s.process->sample_memory();
        next_sample_s = now + config_.sample_period_s;
      }
      while (next_event < timeline_.size() && timeline_[next_event].first <= now) {
        timeline_[next_event].second();
        ++next_event;
      }
      note_exits();
      bool timeline_done = next_event == timeline_.size();
      Spawned* main = nullptr;
      for (auto& s : processes_) {
        if (s.main_console) main = &s;
      }
      if (timeline_done && main && !main->process->running()) {
        auto status = main->process->poll();
        if (status && !status->signaled) result_.console_exit_code = status->code;
        break;
      }
      if (stop_requested()) {
        result_.failures.push_back("interrupted by a signal");
        log("interrupted");
        break;
      }
      if (now >= deadline_s) {
        result_.timed_out = true;
        log("timed out after " + std::to_string(static_cast<int>(timeout_s())) + " s");
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  void stop_proxies() {
    for (auto* p : {console_proxy_.get(), edge_proxy_.get(), intruder_proxy_.get()}) {
      if (p) p->stop();
    }
    work_.reset();
    if (io_thread_.joinable()) {
      // stop() posts its work; give it a moment before the io_context is stopped.
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      io_.stop();
      io_thread_.join();
    }
  }

  void finish() {
    ending_ = true;
    result_.duration_s = elapsed_s();
    // SIGTERM to everything still running (consoles first), then wait the grace period for all.
    for (const char* role : {"intruder", "console", "edge", "server"}) {
      for (auto& s : processes_) {
        if (s.role == role && s.process->running()) {
          s.terminated_by_us = true;
          s.process->send_signal(SIGTERM);
        }
      }
    }
    auto grace_end = Clock::now() + ms(config_.grace_s);
    for (auto& s : processes_) {
      auto left = std::chrono::duration_cast<std::chrono::milliseconds>(grace_end - Clock::now());
      if (!s.process->wait_for(std::max(left, std::chrono::milliseconds(0)))) {
        log(s.process->name() + " ignored SIGTERM for " + std::to_string(config_.grace_s) + " s; SIGKILL");
        s.process->send_signal(SIGKILL);
        s.process->wait_for(std::chrono::seconds(5));
      }
    }
    note_exits();
    stop_proxies();
    if (console_proxy_) {
      result_.hops["console_to_server"] = hop_from(console_proxy_->stats(Direction::forward));
      result_.hops["server_to_console"] = hop_from(console_proxy_->stats(Direction::back));
      auto& server = result_.budgets["server"];
      auto& console = result_.budgets["console"];
      server.duplicated += console_proxy_->stats(Direction::forward).model.duplicated;
      server.out_of_order += console_proxy_->stats(Direction::forward).model.out_of_order;
      console.duplicated += console_proxy_->stats(Direction::back).model.duplicated;
      console.out_of_order += console_proxy_->stats(Direction::back).model.out_of_order;
    }
    if (edge_proxy_) {
      result_.hops["edge_to_server"] = hop_from(edge_proxy_->stats(Direction::forward));
      result_.hops["server_to_edge"] = hop_from(edge_proxy_->stats(Direction::back));
      auto& server = result_.budgets["server"];
      auto& edge = result_.budgets["edge"];
      server.duplicated += edge_proxy_->stats(Direction::forward).model.duplicated;
      server.out_of_order += edge_proxy_->stats(Direction::forward).model.out_of_order;
      edge.duplicated += edge_proxy_->stats(Direction::back).model.duplicated;
      edge.out_of_order += edge_proxy_->stats(Direction::back).model.out_of_order;
    }
    if (intruder_proxy_) {
      result_.hops["intruder_to_server"] = hop_from(intruder_proxy_->stats(Direction::forward));
      result_.budgets["server"].wrong_key += intruder_proxy_->stats(Direction::forward).received;
    }
    for (auto& s : processes_) collect(s);
    Criteria criteria = config_.criteria;
    criteria.require_pickup = config_.kind == Kind::static_pickup || config_.kind == Kind::carrier_pickup;
    evaluate(result_, criteria);
    log(result_.passed() ? "PASS" : "FAIL (" + std::to_string(result_.failures.size()) + " failure(s))");
  }

  void collect(Spawned& s) {
    ProcessRecord record;
    record.name = s.process->name();
    record.pid = s.process->pid();
    record.exit = s.process->poll();
    record.sent_signals = s.process->sent_signals();
    record.crashed = record.exit && is_crash(*record.exit, record.sent_signals);
    // A console's exit status is its script's verdict (1: expectations failed), so for consoles only
    // an end by signal after our SIGTERM is unclean; server and edge must exit 0.
    bool console_like = s.role == "console" || s.role == "intruder";
    record.unclean_exit = s.terminated_by_us && !s.sigkilled_by_us && record.exit && !record.crashed &&
                          (record.exit->signaled || (!console_like && record.exit->code != 0));
    if (s.role == "console" && s.terminated_by_us && s.main_console) {
      // The main console was still running at the end: its script did not finish in time.
      result_.notes.push_back(record.name + " was stopped by the harness before its script ended");
    }
    record.report_path = s.report_path;
    record.report_expected = s.report_path.has_value() && !s.sigkilled_by_us && s.role != "intruder";
    record.memory = analyze_memory(s.process->samples(), config_.memory);
    if (s.report_path && fs::exists(*s.report_path)) {
      record.report_found = true;
      try {
        std::ifstream in(*s.report_path);
        nlohmann::json report = nlohmann::json::parse(in);
        if (s.role == "edge") {
          absorb_edge_report(result_, report, record.name);
        } else if (s.role == "console") {
          absorb_console_report(result_, report, record.name, s.main_console);
        } else if (s.role == "server") {
          absorb_rejections(result_, report, record.name);
        }
      } catch (const std::exception& error) {
        result_.failures.push_back(record.name + " report is not valid JSON: " + error.what());
      }
    }
    result_.processes.push_back(std::move(record));
  }

  const HarnessConfig& config_;
  int index_;
  uint64_t seed_;
  uint16_t server_port_ = 0, console_proxy_port_ = 0, edge_proxy_port_ = 0, intruder_proxy_port_ = 0;
  fs::path dir_;
  TrialResult result_;
  boost::asio::io_context io_;
  std::optional<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> work_;
  std::thread io_thread_;
  std::unique_ptr<netsim::UdpProxy> console_proxy_, edge_proxy_, intruder_proxy_;
  std::deque<Spawned> processes_;  // a deque: pointers to entries stay valid as it grows
  std::map<std::string, int> instance_count_;
  std::vector<std::pair<double, std::function<void()>>> timeline_;
  Clock::time_point started_ = Clock::now();
  double console_started_s_ = 0;
  uint64_t to_edge_at_restart_ = 0;
  uint64_t to_console_at_restart_ = 0;
  bool ending_ = false;
};

}  // namespace

std::string_view to_string(Kind kind) {
  switch (kind) {
    case Kind::static_pickup: return "static";
    case Kind::carrier_pickup: return "carrier";
    case Kind::teleop: return "teleop";
    case Kind::faults: return "faults";
  }
  return "?";
}

Kind parse_kind(std::string_view text) {
  for (auto k : {Kind::static_pickup, Kind::carrier_pickup, Kind::teleop, Kind::faults}) {
    if (text == to_string(k)) return k;
  }
  throw std::invalid_argument("unknown scenario '" + std::string(text) + "' (static, carrier, teleop, faults)");
}

double default_timeout_s(Kind kind) {
  switch (kind) {
    case Kind::static_pickup: return 120;
    case Kind::carrier_pickup: return 180;
    case Kind::teleop: return 90;
    case Kind::faults: return 120;
  }
  return 120;
}

std::optional<std::pair<int, int>> ephemeral_port_range() {
  std::ifstream in("/proc/sys/net/ipv4/ip_local_port_range");
  int lo = 0, hi = 0;
  if (!(in >> lo >> hi) || lo <= 0 || hi < lo) return std::nullopt;
  return std::make_pair(lo, hi);
}

uint64_t trial_seed(uint64_t run_seed, int index) {
  uint64_t x = run_seed * 1'000'003ULL + static_cast<uint64_t>(index) + 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
  return (x ^ (x >> 31U)) % 1'000'000'000ULL;  // small enough for any --seed parser
}

void validate(const HarnessConfig& config, bool check_programs) {
  auto require = [](bool ok, const std::string& message) {
    if (!ok) throw std::invalid_argument("fogbot-scenario: " + message);
  };
  require(config.trials >= 1 && config.trials <= 100'000, "--trials must be in 1..100000");
  require(config.first_trial >= 0 && config.first_trial <= 1'000'000, "--first-trial must be in 0..1000000");
  require(config.jobs >= 1 && config.jobs <= 64, "--jobs must be in 1..64");
  require(config.base_port >= 1024, "--base-port must be >= 1024");
  require(static_cast<int>(config.base_port) + config.jobs * kPortsPerSlot <= 65535,
          "--base-port + 10 * --jobs must stay below 65536");
  if (const auto range = ephemeral_port_range()) {
    const int first = config.base_port, last = config.base_port + config.jobs * kPortsPerSlot - 1;
    require(last < range->first || first > range->second,
            "ports " + std::to_string(first) + ".." + std::to_string(last) + " overlap the ephemeral range " +
                std::to_string(range->first) + ".." + std::to_string(range->second) +
                " (net.ipv4.ip_local_port_range), where other processes' sockets can take them: choose a "
                "--base-port below " + std::to_string(range->first - config.jobs * kPortsPerSlot + 1));
  }
  require(config.server_worker_priority == "idle" || config.server_worker_priority == "low" ||
              config.server_worker_priority == "normal",
          "--server-worker-priority must be idle, low or normal");
  require(config.time_scale > 0 && config.time_scale <= 100, "--time-scale must be in (0, 100]");
  require(config.sample_period_s >= 0.01, "sample period must be >= 0.01 s");
  require(config.grace_s >= 0.1 && config.grace_s <= 60, "--grace-s must be in 0.1..60");
  require(config.timeout_s >= 0 && config.timeout_s <= 24 * 3600, "--timeout-s must be in 0..86400");
  require(config.pickup_timeout_s >= 1, "pickup timeout must be >= 1 s");
  require(!config.work_dir.empty(), "a work dir is needed");
  netsim::parse_profile(config.profile_spec);  // throws with the profile's own message
  if (check_programs) {
    for (const char* p : kPrograms) {
      fs::path path = fs::path(config.bin_dir) / p;
      require(access(path.c_str(), X_OK) == 0, "no executable " + path.string() + " (see --bin-dir)");
    }
  }
}

TrialResult run_trial(const HarnessConfig& config, int index, int slot) {
  Trial trial(config, index, slot);
  return trial.run();
}

void request_stop() { stop_flag.store(true); }
bool stop_requested() { return stop_flag.load(); }
void clear_stop_request() { stop_flag.store(false); }

std::vector<TrialResult> run_trials(const HarnessConfig& config) {
  std::vector<std::optional<TrialResult>> slots(static_cast<std::size_t>(config.trials));
  std::vector<std::thread> workers;
  int jobs = std::min(config.jobs, config.trials);
  for (int slot = 0; slot < jobs; ++slot) {
    workers.emplace_back([&, slot] {
      for (int i = slot; i < config.trials && !stop_requested(); i += jobs) {
        slots[static_cast<std::size_t>(i)] = run_trial(config, config.first_trial + i, slot);
      }
    });
  }
  for (auto& w : workers) w.join();
  std::vector<TrialResult> results;
  for (auto& r : slots) {
    if (r) results.push_back(std::move(*r));
  }
  return results;
}

}  // namespace fogbot::scenario
