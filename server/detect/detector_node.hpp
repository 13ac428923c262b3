#pragma once
// fogbot-detector's connection to the fleet's NATS cluster (cnats): one queue subscription of the
// jobs subject (docs/fleet.md, "Detection workers"), a bounded number of jobs waiting in it (cnats
// drops the rest and they are counted: a node's job not answered is lost at its deadline, as a frame
// the node's own worker replaced would be), and the replies published to each job's node. Jobs are
// authenticated with their node's key (a key file of role `server` in the worker's key directory),
// replay-checked per node, run by a DetectService, and answered signed with the same key. One job
// at a time, on the calling thread.
#include <array>
#include <atomic>
#include <functional>
#include <span>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocol/keys.hpp"
#include "protocol/replay_window.hpp"
#include "server/detect/detect_job.hpp"
#include "server/detect/detect_service.hpp"
#include "server/detect/job_ages.hpp"

namespace fogbot::server::detect {

struct DetectorNodeConfig {
  std::vector<std::string> servers;  // "nats://HOST:PORT", tried in this order
  std::string prefix = "fogbot";
  std::uint32_t worker_id = 0;
  int max_pending_jobs = 64;  // jobs waiting in the subscription, 1..1024
  int pipelines = 4;          // detector settings whose pipeline is kept, 1..kMaxCachedSettings
  vision::DetectorConfig detector;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

class DetectorNode {
 public:
  struct Counts {
    std::uint64_t received = 0, answered = 0, replayed = 0, expired = 0, publish_errors = 0, dropped_by_nats = 0;
    std::array<std::uint64_t, kDetectRejectReasons> rejects{};
  };

  /// Validates the configuration; `keys` (the fleet's node keys) must outlive this. Throws
  /// std::invalid_argument when no key of role server is there.
  DetectorNode(const DetectorNodeConfig& config, const protocol::Keyring& keys);

  /// Connects (retrying until `stop`), subscribes, calls on_ready once the NATS server has the
  /// subscription, and serves jobs until `stop` is set. Returns 0, or 1 when the connection could
  /// not be made before the stop.
  int run(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& log);

  /// Takes one job's bytes at now_us (this machine's monotonic clock): the reply's bytes, or nothing
  /// (rejected, replayed, or taken after its budget: counted). For tests and run().
  std::vector<std::uint8_t> serve(std::span<const std::uint8_t> job_bytes, std::int64_t now_us, std::uint32_t& node_id);

  [[nodiscard]] const Counts& counts() const { return counts_; }
  [[nodiscard]] nlohmann::json report() const;

 private:
  DetectorNodeConfig config_;
  const protocol::Keyring& keys_;
  DetectService service_;
  std::map<std::uint32_t, protocol::ReplayWindow> windows_;  // per node, on job ids
  JobAges ages_;
  Counts counts_;
  std::set<std::uint32_t> nodes_served_;  // for the log line at each node's first job
};

}  // namespace fogbot::server::detect
