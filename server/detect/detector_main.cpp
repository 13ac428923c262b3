// fogbot-detector: a detection worker of a fleet (docs/fleet.md, "Detection workers"). Parses its
// flags, loads the fleet's node keys, and serves the nodes' camera frames from the NATS queue group
// until SIGINT or SIGTERM. Any number of them, on any machine; the nodes need no configuration.
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <unistd.h>

#include "common/cli.hpp"
#include "common/cli_checks.hpp"
#include "server/cluster/cluster_config.hpp"
#include "server/detect/detector_node.hpp"

namespace {

using namespace fogbot;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

struct Flags {
  std::string nats, keys_dir, prefix = "fogbot", report_path;
  std::uint32_t worker_id = 0, detector_threads = 1;
  int max_pending = 64, pipelines = 4;
  double decimate = 2;
  bool no_roi = false;
};

}  // namespace

int main(int argc, char** argv) {
  cli::Program program("fogbot-detector",
                       "A detection worker of a fleet of relay nodes: takes the nodes' camera frames from the NATS\n"
                       "queue group <prefix>-detectors on <prefix>.detect.jobs, detects AprilTags with the server's\n"
                       "pipeline (ROI tracking included: the search state travels with each frame) and answers the\n"
                       "node. Frames and answers are signed with the node's key. A job carries its node's detector\n"
                       "settings, which the worker uses; --decimate and --no-roi serve jobs from older nodes that\n"
                       "send none (job version 1), --detector-threads is the worker's own.");
  Flags f;
  auto& app = program.app;
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--nats", f.nats, "the fleet's NATS servers: nats://HOST:PORT[,nats://HOST:PORT...]")->required();
  app.add_option("--keys", f.keys_dir, "directory holding the key file of every relay node (role server)")->required();
  app.add_option("--prefix", f.prefix, "the fleet's subject prefix (fogbot-server --cluster-prefix)");
  app.add_option("--worker-id", f.worker_id, "this worker's id in its answers and report (default: its process id)");
  app.add_option("--max-pending", f.max_pending, "jobs that may wait for this worker, 1..1024 (the rest are dropped)");
  app.add_option("--pipelines", f.pipelines,
                 "detector settings (of the nodes' jobs) whose pipeline this worker keeps, 1..16; beyond, the least "
                 "recently used is rebuilt when its settings come back");
  app.add_option("--decimate", f.decimate, "AprilTag quad decimation of the full-frame search, for jobs that carry no settings (version 1)");
  app.add_option("--detector-threads", f.detector_threads, "libapriltag threads of this worker");
  app.add_flag("--no-roi", f.no_roi, "search every frame in full, for jobs that carry no settings (version 1)");
  app.add_option("--report", f.report_path, "write a JSON summary here at exit")->check(cli::writable_file());
  if (const auto status = program.parse(argc, argv)) return *status;

  server::detect::DetectorNodeConfig config;
  protocol::Keyring keys;
  try {
    config.servers = server::cluster::split_server_list(f.nats);
    for (const std::string& url : config.servers) server::cluster::check_server_url(url);
    config.prefix = f.prefix;
    config.worker_id = f.worker_id != 0 ? f.worker_id : static_cast<std::uint32_t>(getpid());
    config.max_pending_jobs = f.max_pending;
    config.pipelines = f.pipelines;
    config.detector.quad_decimate = static_cast<float>(f.decimate);
    config.detector.threads = static_cast<int>(f.detector_threads);
    config.detector.use_roi = !f.no_roi;
    config.validate();
    keys = protocol::Keyring::load_directory(f.keys_dir);
  } catch (const std::exception& e) {
    return program.refuse(e);
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    server::detect::DetectorNode node(config, keys);
    const int status = node.run(g_stop, [](const std::string& line) { std::cerr << "fogbot-detector: " << line << std::endl; });
    if (!f.report_path.empty()) std::ofstream(f.report_path) << node.report().dump(2) << "\n";
    std::cerr << "fogbot-detector: stopped\n";
    return status;
  } catch (const std::invalid_argument& e) {
    return program.refuse(e);
  } catch (const std::exception& e) {
    std::cerr << "fogbot-detector: " << e.what() << "\n";
    return 1;
  }
}
