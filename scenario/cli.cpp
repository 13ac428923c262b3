#include "scenario/cli.hpp"

#include <signal.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "common/cli.hpp"
#include "scenario/harness.hpp"
#include "sim/network/impairment.hpp"

namespace fogbot::scenario {
namespace {

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

// "explicit=300,liveness=800,*=900" into the criteria's bounds; throws std::invalid_argument.
void parse_stop_bounds(const std::string& text, Criteria& criteria) {
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("expected CAUSE=MS, got '" + item + "'");
    const std::string number = item.substr(eq + 1);
    double bound = 0;
    const auto [end, error] = std::from_chars(number.data(), number.data() + number.size(), bound);
    if (error != std::errc() || end != number.data() + number.size() || number.empty()) {
      throw std::invalid_argument("bad number '" + number + "'");
    }
    if (!(bound > 0)) throw std::invalid_argument("bounds must be > 0");
    const std::string cause = item.substr(0, eq);
    if (cause == "*") {
      criteria.default_stop_bound_ms = bound;
    } else {
      criteria.stop_bound_ms[cause] = bound;
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
}

// The default bounds as --stop-bound-ms spells them.
std::string stop_bounds_text(const Criteria& criteria) {
  std::string text;
  for (const auto& [cause, bound] : criteria.stop_bound_ms) text += cause + "=" + std::to_string(static_cast<int>(bound)) + ",";
  return text + "*=" + std::to_string(static_cast<int>(criteria.default_stop_bound_ms));
}

// A CLI11 check that runs `parse` on the value and turns its std::invalid_argument into the error.
template <typename Parse>
CLI::Validator parses_as(Parse parse) {
  return CLI::Validator(
      [parse](std::string& value) -> std::string {
        try {
          parse(value);
        } catch (const std::invalid_argument& error) {
          return error.what();
        }
        return {};
      },
      "");
}

// The options bound to a CliOptions; parse() fills in what CLI11 cannot bind directly.
class CommandLine {
 public:
  CommandLine() {
    auto& h = options_.harness;
    auto& app = program.app;
    app.footer("Exit status: 0 all trials passed, 1 a trial failed or the run was interrupted, 2 bad command\n"
               "line. The report schema, the scenarios and the pass criteria: docs/scenario.md.");
    app.add_option("--scenario", kind_, "what to run: a pickup of a box at rest (static; turned: the robot turned 90 to 180 "
                   "degrees away from it; anywhere: 0.6 to 5 m from it, up to 50 degrees off its tag's normal, "
                   "any heading) or carried by a walking person, the teleop course, the "
                   "fault timeline over a drive loop, or a relay fleet losing the robot's node (failover)")
        ->check(CLI::IsMember({"static", "turned", "anywhere", "carrier", "teleop", "faults", "failover"}));
    app.add_option("--failover-variant", variant_,
                   "failover: drive (the robot's node killed while driving), pickup (killed during a pickup's "
                   "phase 1 or 2), partition (the robot's hop to its node cut), or mixed (trial i: the i-th of "
                   "the three in turn)")
        ->check(CLI::IsMember({"drive", "pickup", "partition", "mixed"}));
    app.add_option("--nats-server", h.nats_server, "failover: the NATS server program (looked up on PATH, then /usr/sbin)");
    app.add_option("--profile", h.profile_spec,
                   "network: lan|wifi|lte|lte-bad|satellite-ish|none or key=value,... (fogbot-netem syntax), "
                   "both directions of both hops")
        ->type_name("SPEC")
        ->check(parses_as([](const std::string& spec) { netsim::parse_profile(spec); }));
    app.add_option("--trials", h.trials, "number of trials");
    app.add_option("--jobs", h.jobs, "trials at a time, on distinct ports");
    app.add_option("--seed", h.seed, "run seed; trial seeds derive from it")
        ->check(parses_as([](const std::string& text) {  // CLI11 would wrap "-3" into an unsigned seed
          if (text.find('-') != std::string::npos) throw std::invalid_argument("must be 0 or more, got " + text);
        }));
    app.add_option("--first-trial", h.first_trial,
                   "run trial indices F..F+N-1 of the run seed (rerun one trial: F and --trials 1 give the same "
                   "trial seed as in the full run)");
    app.add_option("--bin-dir", h.bin_dir, "where the fogbot programs are");
    app.add_option("--work-dir", h.work_dir,
                   "holds the trial folders, trial-<index> (keys, scripts, logs, reports); a run replaces the "
                   "folders of its trials that an earlier run made")
        ->default_str("a new temp folder");
    app.add_option("--base-port", h.base_port,
                   "first port; trial slot k uses P+20k..P+20k+3 (failover: ..P+20k+13; all must stay below the "
                   "ephemeral range, net.ipv4.ip_local_port_range)");
    app.add_option("--timeout-s", h.timeout_s,
                   "per trial; 0: static 120, carrier 180, teleop 90, faults and failover 120 times --time-scale "
                   "when that is over 1");
    app.add_option("--pickup-timeout-s", h.pickup_timeout_s, "the console's pickup expectation");
    app.add_option("--stop-bound-ms", stop_bounds_,
                   "CAUSE=MS,... bounds on stop latency, added to the defaults; '*' for any other cause")
        ->type_name("CAUSE=MS,...")
        ->check(parses_as([](const std::string& text) {
          Criteria scratch;
          parse_stop_bounds(text, scratch);
        }))
        ->default_str(stop_bounds_text(h.criteria));
    app.add_option("--grace-s", h.grace_s, "SIGTERM to SIGKILL");
    app.add_option("--time-scale", h.time_scale, "multiplies the fault timeline and settle times");
    app.add_option("--memory-warmup-s", h.memory.warmup_s, "memory samples before this are ignored");
    app.add_option("--report", report_, "the JSON report");
    app.add_option("--table", table_, "the table for people (also printed on stdout)");
    app.add_flag("--quiet", quiet_, "no per-event log lines on stderr");
    app.add_flag("--trace", h.trace, "server and edge write trace.jsonl files into each trial folder");
    app.add_option("--server-worker-priority", h.server_worker_priority,
                   "fogbot-server --worker-priority (normal: the trials share the cores with each other's "
                   "simulators)")
        ->check(CLI::IsMember({"idle", "low", "normal"}));
    app.add_option("--camera-realism", h.camera_realism,
                   "fogbot-edge --camera-realism: clean or real (noise, motion blur, lighting, lens, clutter)")
        ->check(CLI::IsMember({"clean", "real"}));
  }

  std::optional<int> parse(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
    std::vector<const char*> argv{"fogbot-scenario"};
    for (const auto& a : args) argv.push_back(a.c_str());
    if (auto status = program.parse(static_cast<int>(argv.size()), argv.data(), out, err)) return status;
    auto& h = options_.harness;
    h.kind = parse_kind(kind_);
    if (variant_ != "mixed") h.failover_variant = parse_failover_variant(variant_);
    if (!stop_bounds_.empty()) parse_stop_bounds(stop_bounds_, h.criteria);
    h.verbose = !quiet_;
    if (!report_.empty()) options_.report_path = report_;
    if (!table_.empty()) options_.table_path = table_;
    if (h.work_dir.empty()) {
      h.work_dir = (std::filesystem::temp_directory_path() / ("fogbot-scenario-" + std::to_string(getpid()))).string();
    }
    return std::nullopt;
  }

  const CliOptions& options() const { return options_; }

  cli::Program program{"fogbot-scenario",
                       "Runs fogbot-server, fogbot-edge (simulated robot) and fogbot-console (headless) on loopback\n"
                       "with impairment proxies in between, injects the scenario's faults, and judges each trial.\n"
                       "The failover scenario runs a fleet: three nats-server processes and three relay nodes."};

 private:
  CliOptions options_;
  std::string kind_ = "static";
  std::string variant_ = "mixed";
  std::string stop_bounds_, report_, table_;
  bool quiet_ = false;
};

// The run as a whole: trials, then the report and the table.
int run(const CliOptions& options) {
  RunInfo info;
  info.scenario = std::string(to_string(options.harness.kind));
  info.profile = options.harness.profile_spec;
  info.seed = options.harness.seed;
  info.trials = options.harness.trials;
  info.jobs = options.harness.jobs;
  info.bin_dir = options.harness.bin_dir;
  info.started_utc = utc_now();
  std::filesystem::create_directories(options.harness.work_dir);
  std::cerr << "fogbot-scenario: " << info.trials << " " << info.scenario << " trial(s) on " << info.profile
            << ", work dir " << options.harness.work_dir << "\n";
  // SIGINT/SIGTERM: the running trials wrap up (children get SIGTERM) and the report is written.
  struct sigaction action {};
  action.sa_handler = [](int) { request_stop(); };
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  const auto start = std::chrono::steady_clock::now();
  const auto trials = run_trials(options.harness);
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto report = run_report(info, trials);
  const std::string table = run_table(info, trials);
  std::cout << table;
  if (options.report_path) {
    std::ofstream out(*options.report_path);
    out << report.dump(2) << "\n";
    if (!out) std::cerr << "fogbot-scenario: cannot write " << *options.report_path << "\n";
  }
  if (options.table_path) {
    std::ofstream out(*options.table_path);
    out << table;
  }
  if (stop_requested()) std::cerr << "fogbot-scenario: interrupted; " << trials.size() << " trial(s) reported\n";
  return report["passed"].get<bool>() && !stop_requested() ? 0 : 1;
}

}  // namespace

ParsedCli parse_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine command_line;
  ParsedCli parsed;
  parsed.exit_status = command_line.parse(args, out, err);
  parsed.options = command_line.options();
  return parsed;
}

int run_cli(const std::vector<std::string>& args) {
  CommandLine command_line;
  if (const auto status = command_line.parse(args, std::cout, std::cerr)) return *status;
  try {
    validate(command_line.options().harness);
  } catch (const std::invalid_argument& error) {
    return command_line.program.refuse(error);
  }
  return run(command_line.options());
}

}  // namespace fogbot::scenario
