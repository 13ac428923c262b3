#include "scenario/harness.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "scenario/attacks.hpp"
#include "scenario/fault_plan.hpp"
#include "scenario/scripts.hpp"
#include "scenario/trial_accounting.hpp"
#include "scenario/trial_folder.hpp"
#include "scenario/trial_log.hpp"
#include "scenario/trial_network.hpp"
#include "scenario/trial_processes.hpp"

namespace fogbot::scenario {
namespace {

using netsim::Direction;

std::atomic<bool> stop_flag{false};
static_assert(std::atomic<bool>::is_always_lock_free, "request_stop() runs in a signal handler");

// The drive loop's period: reap exits, run due faults, check the end.
constexpr auto kPollPeriod = std::chrono::milliseconds(50);

class Trial {
 public:
  Trial(const HarnessConfig& config, int index, int slot)
      : config_(config),
        seed_(trial_seed(config.seed, index)),
        index_(index),
        variant_(failover_variant(config, index)),
        ports_(trial_ports(config, slot)),
        log_(index, config.verbose),
        result_(new_trial_result(index, seed_, config.kind, config.profile_spec)) {}

  TrialResult run() {
    try {
      plan_ = make_fault_plan(config_.kind, seed_, config_.time_scale, variant_);
      if (config_.kind == Kind::failover) {
        result_.failover = FailoverOutcome{};
        result_.failover->variant = std::string(to_string(variant_));
        result_.failover->node_id = 1;  // the robot attaches to the first node of its list
      }
      start();
      play();
    } catch (const std::exception& error) {
      result_.failures.push_back(std::string("harness: ") + error.what());
      log_.line(std::string("error: ") + error.what());
    }
    finish();
    return result_;
  }

 private:
  // The folder, the keys, the network, then the server, the edge and the first console, each given
  // the plan's time to settle before the next.
  void start() {
    const auto folder = prepare_trial_folder(config_.work_dir, index_);
    processes_ = std::make_unique<TrialProcesses>(config_, folder, ports_, seed_, log_, variant_);
    processes_->make_keys();
    if (config_.kind == Kind::failover) {
      start_fleet();
      return;
    }
    const bool wrong_key = contains(plan_, FaultAction::wrong_key);
    if (wrong_key) wrong_key_ = make_wrong_key(*processes_);
    network_ = std::make_unique<TrialNetwork>(ports_, netsim::parse_profile(config_.profile_spec), seed_, wrong_key);
    log_.restart_clock();
    log_.line("ports server " + std::to_string(ports_.server) + ", console proxy " +
              std::to_string(ports_.console_proxy) + ", edge proxy " + std::to_string(ports_.edge_proxy) +
              "; profile " + config_.profile_spec);
    processes_->start_server();
    std::this_thread::sleep_for(std::chrono::duration<double>(plan_.server_settle_s));
    processes_->start_edge();
    std::this_thread::sleep_for(std::chrono::duration<double>(plan_.edge_settle_s));
    processes_->start_console("console", first_script(), ports_.console_proxy, processes_->operator_key(),
                              plan_.first_console_is_main);
    console_started_s_ = log_.elapsed_s();
  }

  // The failover scenario's fleet (docs/fleet.md): the NATS cluster, then the relay nodes on it,
  // then the edge with the node list and the operator's console on the last node.
  void start_fleet() {
    processes_->make_node_keys();
    network_ = std::make_unique<TrialNetwork>(ports_, netsim::parse_profile(config_.profile_spec), seed_, false, true);
    log_.restart_clock();
    log_.line("fleet: nodes on ports " + std::to_string(ports_.nodes[0]) + ".." + std::to_string(ports_.nodes[2]) +
              ", NATS on " + std::to_string(ports_.nats_client[0]) + ".." + std::to_string(ports_.nats_client[2]) +
              "; variant " + std::string(to_string(variant_)) + "; profile " + config_.profile_spec);
    for (std::size_t i = 0; i < kFleetNodes; ++i) processes_->start_nats(i);
    processes_->wait_for_nats_cluster(15.0 * std::max(1.0, config_.time_scale));
    for (std::size_t i = 0; i < kFleetNodes; ++i) processes_->start_node(i);
    std::this_thread::sleep_for(std::chrono::duration<double>(plan_.server_settle_s));
    processes_->start_edge();
    std::this_thread::sleep_for(std::chrono::duration<double>(plan_.edge_settle_s));
    processes_->start_console("console", first_script(), ports_.console_proxy, processes_->operator_key(), true);
    console_started_s_ = log_.elapsed_s();
  }

  std::string first_script() const {
    switch (config_.kind) {
      case Kind::static_pickup:
      case Kind::turned_pickup:
      case Kind::anywhere_pickup:
      case Kind::carrier_pickup: return pickup_script(config_.pickup_timeout_s);
      case Kind::teleop: return teleop_course_script();
      case Kind::faults: return drive_loop_script(plan_.drive_loop_s);
      case Kind::failover:
        return variant_ == FailoverVariant::pickup ? pickup_script(config_.pickup_timeout_s)
                                                   : circle_drive_script(plan_.drive_s);
    }
    return "";
  }

  // The failover fault's time on the monotonic clock every program's report uses. Whichever node
  // the robot moves to begins serving it now (its memory warm-up counts from here).
  void mark_failover_fault() {
    const double mono_s = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    if (result_.failover && !result_.failover->fault_mono_s) result_.failover->fault_mono_s = mono_s;
    for (std::size_t i = 1; i < static_cast<std::size_t>(kFleetNodes); ++i) {
      TrialProcess* other = processes_->node(i);
      if (other != nullptr && !other->serving_from_age_s) other->serving_from_age_s = other->process->age_s();
    }
  }

  // Runs the plan's steps as they fall due, samples memory and reaps exits, until the plan is done
  // and the main console has ended, a stop is requested, or the trial times out.
  void play() {
    const double timeout_s = trial_timeout_s(config_);
    const double deadline_s = console_started_s_ + timeout_s;
    double next_sample_s = 0;
    std::size_t next_step = 0;
    while (true) {
      const double now_s = log_.elapsed_s();
      if (now_s >= next_sample_s) {
        processes_->sample_memory();
        next_sample_s = now_s + config_.sample_period_s;
      }
      while (next_step < plan_.faults.size() && console_started_s_ + plan_.faults[next_step].at_s <= now_s) {
        perform(plan_.faults[next_step].action);
        ++next_step;
      }
      for (auto& line : processes_->note_exits()) result_.failures.push_back(std::move(line));
      TrialProcess* main = processes_->main_console();
      if (next_step == plan_.faults.size() && main && !main->process->running()) {
        const auto status = main->process->poll();
        if (status && !status->signaled) result_.console_exit_code = status->code;
        return;
      }
      if (stop_requested()) {
        result_.failures.push_back("interrupted by a signal");
        log_.line("interrupted");
        return;
      }
      if (now_s >= deadline_s) {
        result_.timed_out = true;
        log_.line("timed out after " + std::to_string(static_cast<int>(timeout_s)) + " s");
        return;
      }
      std::this_thread::sleep_for(kPollPeriod);
    }
  }

  void perform(FaultAction action) {
    switch (action) {
      case FaultAction::cut_console_link:
        network_->console_proxy().set_paused(Direction::forward, true);
        note(action, "console -> server silent while driving");
        break;
      case FaultAction::restore_console_link:
        network_->console_proxy().set_paused(Direction::forward, false);
        note(action, "");
        break;
      case FaultAction::kill_server:
        if (auto* server = processes_->latest("server")) {
          processes_->kill(*server);
          note(action, "kill -9 while driving");
        }
        break;
      case FaultAction::restart_server:
        if (auto* server = processes_->latest("server")) server->process->wait_for(std::chrono::seconds(2));
        processes_->start_server();
        note(action, "");
        to_edge_at_restart_ = datagrams_from_server(network_->edge_proxy());
        to_console_at_restart_ = datagrams_from_server(network_->console_proxy());
        break;
      case FaultAction::garbage:
        account_garbage(result_, send_garbage_burst(*network_, plan_.garbage_seed));
        note(action, std::to_string(kGarbagePerTarget) + " datagrams at each port");
        break;
      case FaultAction::wrong_key:
        start_wrong_key_console(*processes_, wrong_key_, ports_.intruder_proxy);
        note(action, "a console with a wrong operator key via port " + std::to_string(ports_.intruder_proxy));
        break;
      case FaultAction::replay: {
        const AttackCounts sent = replay_captures(*network_);
        account_replay(result_, sent);
        note(action, std::to_string(sent.at_server + sent.at_edge + sent.at_console) + " captured datagrams re-sent");
        break;
      }
      case FaultAction::stop_wrong_key:
        if (auto* intruder = processes_->latest("intruder")) processes_->terminate(*intruder);
        break;
      case FaultAction::check_recovery: check_recovery(); break;
      case FaultAction::stop_edge:
        if (auto* edge = processes_->latest("edge")) processes_->terminate(*edge);
        note(action, "SIGTERM to the edge agent");
        break;
      case FaultAction::restart_edge:
        processes_->start_edge();
        note(action, "");
        break;
      case FaultAction::kill_console:
        if (auto* console = processes_->latest("console"); console && console->process->running()) {
          processes_->kill(*console);
          note(action, "kill -9 of the operator console");
        }
        break;
      case FaultAction::restart_console:
        processes_->start_console("console", recovery_script(), ports_.console_proxy, processes_->operator_key(),
                                  true);
        note(action, "recovery script");
        break;
      case FaultAction::kill_robot_node:
        if (auto* node = processes_->node(0)) {
          processes_->kill(*node);
          mark_failover_fault();
          note(action, "kill -9 of relay node 1 (the robot's)");
        }
        break;
      case FaultAction::cut_robot_hop:
        network_->edge_proxy().set_paused(Direction::forward, true);
        network_->edge_proxy().set_paused(Direction::back, true);
        mark_failover_fault();
        note(action, "the robot's hop to relay node 1 blackholed both ways; the node stays up");
        break;
      case FaultAction::restore_robot_hop:
        network_->edge_proxy().set_paused(Direction::forward, false);
        network_->edge_proxy().set_paused(Direction::back, false);
        note(action, "");
        break;
    }
  }

  // The restarted server sends nothing to a peer until it registers again: by now the edge and the
  // console must have found it.
  void check_recovery() {
    const std::string window = std::to_string(static_cast<int>(plan_.recovery_window_s)) + " s";
    if (datagrams_from_server(network_->edge_proxy()) == to_edge_at_restart_) {
      result_.failures.push_back("the edge did not reconnect to the restarted server within " + window);
    }
    if (datagrams_from_server(network_->console_proxy()) == to_console_at_restart_) {
      result_.failures.push_back("the console did not reconnect to the restarted server within " + window);
    }
  }

  void note(FaultAction action, const std::string& detail) {
    const std::string what(to_string(action));
    result_.faults.push_back({log_.elapsed_s(), what, detail});
    log_.line(what + (detail.empty() ? "" : ": " + detail));
  }

  // Everything stops (ends from here on are the harness's doing), then what the trial left is
  // collected and judged.
  void finish() {
    result_.duration_s = log_.elapsed_s();
    if (processes_) {
      processes_->stop_all();
      processes_->note_exits();
    }
    if (network_) {
      network_->stop();
      account_network(result_, *network_);
    }
    if (processes_) {
      for (auto& p : processes_->all()) account_process(result_, p, config_.memory);
    }
    judge(result_, config_.kind, config_.criteria);
    log_.line(result_.passed() ? "PASS" : "FAIL (" + std::to_string(result_.failures.size()) + " failure(s))");
  }

  const HarnessConfig& config_;
  const uint64_t seed_;
  const int index_;
  const FailoverVariant variant_;
  const TrialPorts ports_;
  TrialLog log_;
  TrialResult result_;
  FaultPlan plan_;
  std::filesystem::path wrong_key_;
  // Declared before the processes: the children are killed first, the proxies closed after.
  std::unique_ptr<TrialNetwork> network_;
  std::unique_ptr<TrialProcesses> processes_;
  double console_started_s_ = 0;
  uint64_t to_edge_at_restart_ = 0;
  uint64_t to_console_at_restart_ = 0;
};

}  // namespace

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
  const int jobs = std::min(config.jobs, config.trials);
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
