#include "scenario/cli.hpp"

#include <signal.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace fogbot::scenario {
namespace {

template <typename T>
T parse_number(const std::string& flag, const std::string& text) {
  T value{};
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty()) {
    throw UsageError(flag + ": bad number '" + text + "'");
  }
  return value;
}

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

// "explicit=300,liveness=800"
void parse_stop_bounds(const std::string& text, Criteria& criteria) {
  std::size_t start = 0;
  while (start <= text.size()) {
    auto comma = text.find(',', start);
    std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw UsageError("--stop-bound-ms: expected CAUSE=MS, got '" + item + "'");
    double bound = parse_number<double>("--stop-bound-ms", item.substr(eq + 1));
    if (!(bound > 0)) throw UsageError("--stop-bound-ms: bounds must be > 0");
    std::string cause = item.substr(0, eq);
    if (cause == "*") {
      criteria.default_stop_bound_ms = bound;
    } else {
      criteria.stop_bound_ms[cause] = bound;
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
}

}  // namespace

std::string usage() {
  return "usage: fogbot-scenario [options]\n"
         "Runs fogbot-server, fogbot-edge (simulated robot) and fogbot-console (headless) on loopback\n"
         "with impairment proxies in between, and reports per trial (docs/scenario.md).\n"
         "  --scenario static|carrier|teleop|faults   what to run (default static)\n"
         "  --profile SPEC        network: lan|wifi|lte|lte-bad|satellite-ish|none or key=value,...\n"
         "                        (fogbot-netem syntax), both directions of both hops (default lan)\n"
         "  --trials N            number of trials (default 1)\n"
         "  --jobs J              trials at a time, on distinct ports (default 1)\n"
         "  --seed S              run seed; trial seeds derive from it (default 1)\n"
         "  --bin-dir DIR         where the fogbot programs are (default build/bin)\n"
         "  --work-dir DIR        trial folders: keys, scripts, logs, reports (default a new /tmp dir)\n"
         "  --base-port P         first port; trial slot k uses P+10k..P+10k+3 (default 24200;\n"
         "                        must stay below the ephemeral range, net.ipv4.ip_local_port_range)\n"
         "  --timeout-s T         per trial (default static 120, carrier 180, teleop 90, faults 120\n"
         "                        times --time-scale when that is over 1)\n"
         "  --pickup-timeout-s T  the console's pickup expectation (default 60)\n"
         "  --stop-bound-ms LIST  CAUSE=MS,... bounds on stop latency; '*' for any other cause\n"
         "                        (default *=1000)\n"
         "  --grace-s G           SIGTERM to SIGKILL (default 5)\n"
         "  --time-scale X        multiplies the fault timeline and settle times (default 1)\n"
         "  --memory-warmup-s W   memory samples before W s are ignored (default 5)\n"
         "  --report FILE         the JSON report\n"
         "  --table FILE          the table for people (also printed on stdout)\n"
         "  --quiet               no per-event log lines on stderr\n"
         "  --first-trial F       run trial indices F..F+N-1 of the run seed (rerun one trial: F and\n"
         "                        --trials 1 give the same trial seed as in the full run)\n"
         "  --trace               server and edge write trace.jsonl files into each trial folder\n"
         "  --server-worker-priority idle|low|normal  fogbot-server --worker-priority (default\n"
         "                        normal: the trials share the cores with each other's simulators)\n"
         "  --help                this text\n"
         "Exit status: 0 all trials passed, 1 a trial failed, 2 bad command line.\n";
}

CliOptions parse_cli(const std::vector<std::string>& args) {
  CliOptions options;
  auto& h = options.harness;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& flag = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw UsageError(flag + " needs a value");
      return args[++i];
    };
    try {
      if (flag == "--help" || flag == "-h") {
        options.help = true;
      } else if (flag == "--scenario") {
        h.kind = parse_kind(value());
      } else if (flag == "--profile") {
        h.profile_spec = value();
        netsim::parse_profile(h.profile_spec);
      } else if (flag == "--trials") {
        h.trials = parse_number<int>(flag, value());
      } else if (flag == "--jobs") {
        h.jobs = parse_number<int>(flag, value());
      } else if (flag == "--seed") {
        h.seed = parse_number<uint64_t>(flag, value());
      } else if (flag == "--bin-dir") {
        h.bin_dir = value();
      } else if (flag == "--work-dir") {
        h.work_dir = value();
      } else if (flag == "--base-port") {
        h.base_port = parse_number<uint16_t>(flag, value());
      } else if (flag == "--timeout-s") {
        h.timeout_s = parse_number<double>(flag, value());
      } else if (flag == "--pickup-timeout-s") {
        h.pickup_timeout_s = parse_number<int>(flag, value());
      } else if (flag == "--stop-bound-ms") {
        parse_stop_bounds(value(), h.criteria);
      } else if (flag == "--grace-s") {
        h.grace_s = parse_number<double>(flag, value());
      } else if (flag == "--time-scale") {
        h.time_scale = parse_number<double>(flag, value());
      } else if (flag == "--memory-warmup-s") {
        h.memory.warmup_s = parse_number<double>(flag, value());
      } else if (flag == "--report") {
        options.report_path = value();
      } else if (flag == "--table") {
        options.table_path = value();
      } else if (flag == "--first-trial") {
        h.first_trial = parse_number<int>(flag, value());
      } else if (flag == "--server-worker-priority") {
        h.server_worker_priority = value();
      } else if (flag == "--trace") {
        h.trace = true;
      } else if (flag == "--quiet") {
        h.verbose = false;
      } else {
        throw UsageError("unknown flag '" + flag + "' (see --help)");
      }
    } catch (const std::invalid_argument& error) {
      throw UsageError(flag + ": " + error.what());
    }
  }
  if (h.work_dir.empty()) {
    h.work_dir = (std::filesystem::temp_directory_path() / ("fogbot-scenario-" + std::to_string(getpid()))).string();
  }
  return options;
}

int run_cli(const std::vector<std::string>& args) {
  CliOptions options;
  try {
    options = parse_cli(args);
    if (options.help) {
      std::cout << usage();
      return 0;
    }
    validate(options.harness);
  } catch (const std::exception& error) {
    std::cerr << "fogbot-scenario: " << error.what() << "\n";
    return 2;
  }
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
  auto start = std::chrono::steady_clock::now();
  auto trials = run_trials(options.harness);
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  auto report = run_report(info, trials);
  std::string table = run_table(info, trials);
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

}  // namespace fogbot::scenario
