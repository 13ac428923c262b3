#include "server/detect/detector_node.hpp"

#include <nats/nats.h>

#include <chrono>
#include <stdexcept>
#include <thread>

namespace fogbot::server::detect {

void DetectorNodeConfig::validate() const {
  if (servers.empty()) throw std::invalid_argument("--nats: at least one nats://HOST:PORT");
  if (prefix.empty()) throw std::invalid_argument("--prefix must not be empty");
  if (max_pending_jobs < 1 || max_pending_jobs > 1024) throw std::invalid_argument("--max-pending must be in [1, 1024]");
  if (pipelines < 1 || pipelines > static_cast<int>(kMaxCachedSettings)) {
    throw std::invalid_argument("--pipelines must be in [1, " + std::to_string(kMaxCachedSettings) + "]");
  }
  detector.validate();
}

DetectorNode::DetectorNode(const DetectorNodeConfig& config, const protocol::Keyring& keys)
    : config_((config.validate(), config)), keys_(keys), service_(config.detector, config.worker_id, static_cast<std::size_t>(config.pipelines)) {
  if (keys.ids_of(protocol::PeerRole::server).empty()) {
    throw std::invalid_argument("the key directory holds no key of role server: a worker needs the fleet's node keys");
  }
}

std::vector<std::uint8_t> DetectorNode::serve(std::span<const std::uint8_t> job_bytes, std::int64_t now_us,
                                              std::uint32_t& node_id) {
  ++counts_.received;
  const Decoded<DetectJob> job = decode_job(job_bytes, keys_);
  if (!job.ok()) {
    ++counts_.rejects[static_cast<std::size_t>(job.reject)];
    return {};
  }
  // The window moves only for an authenticated job, as for datagrams (RFC 4303 3.4.3).
  if (windows_[job.value.node_id].accept(job.value.job_id) != protocol::Reject::none) {
    ++counts_.replayed;
    return {};
  }
  if (ages_.age_us(job.value.node_id, job.value.sent_us, now_us) > job.value.budget_us) {
    ++counts_.expired;  // waited here past its node's deadline: the node has moved on
    return {};
  }
  node_id = job.value.node_id;
  const DetectReply reply = service_.run(job.value);
  const protocol::Key* key = keys_.find(node_id);
  std::vector<std::uint8_t> bytes = encode_reply(reply, *key);  // decode_job found the key
  if (!bytes.empty()) ++counts_.answered;
  return bytes;
}

int DetectorNode::run(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& log) {
  std::vector<const char*> urls;
  for (const std::string& url : config_.servers) urls.push_back(url.c_str());
  natsOptions* options = nullptr;
  if (natsOptions_Create(&options) != NATS_OK) return 1;
  natsOptions_SetServers(options, urls.data(), static_cast<int>(urls.size()));
  natsOptions_SetNoRandomize(options, true);
  const std::string name = "fogbot-detector " + std::to_string(config_.worker_id);
  natsOptions_SetName(options, name.c_str());
  natsOptions_SetMaxReconnect(options, -1);
  natsOptions_SetReconnectWait(options, 50);
  natsOptions_SetTimeout(options, 1000);
  natsConnection* nc = nullptr;
  while (!stop.load() && natsConnection_Connect(&nc, options) != NATS_OK) {
    nc = nullptr;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  natsOptions_Destroy(options);
  if (nc == nullptr) return 1;
  natsSubscription* sub = nullptr;
  const std::string subject = jobs_subject(config_.prefix), group = workers_queue_group(config_.prefix);
  if (natsConnection_QueueSubscribeSync(&sub, nc, subject.c_str(), group.c_str()) != NATS_OK) {
    natsConnection_Destroy(nc);
    return 1;
  }
  // A few jobs wait; beyond that cnats drops (slow consumer) rather than queue old frames.
  natsSubscription_SetPendingLimits(sub, config_.max_pending_jobs, 256 << 20);
  natsConnection_Flush(nc);
  char url[256] = "";
  natsConnection_GetConnectedUrl(nc, url, sizeof url);
  log("worker " + std::to_string(config_.worker_id) + " serving " + subject + " (queue group " + group + ") on " + url);
  while (!stop.load()) {
    natsMsg* msg = nullptr;
    const natsStatus status = natsSubscription_NextMsg(&msg, sub, 200);
    if (status != NATS_OK || msg == nullptr) continue;  // time-out, slow consumer (counted below), reconnecting
    const auto* data = reinterpret_cast<const std::uint8_t*>(natsMsg_GetData(msg));
    std::uint32_t node_id = 0;
    const std::vector<std::uint8_t> reply =
        serve(std::span<const std::uint8_t>(data, static_cast<std::size_t>(natsMsg_GetDataLength(msg))),
              std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count(),
              node_id);
    natsMsg_Destroy(msg);
    if (reply.empty()) continue;
    if (nodes_served_.insert(node_id).second) log("first job of node " + std::to_string(node_id) + " answered");
    const std::string to = reply_subject(config_.prefix, node_id);
    if (natsConnection_Publish(nc, to.c_str(), reply.data(), static_cast<int>(reply.size())) != NATS_OK) {
      ++counts_.publish_errors;
    }
    int64_t dropped = 0;
    if (natsSubscription_GetDropped(sub, &dropped) == NATS_OK) counts_.dropped_by_nats = static_cast<std::uint64_t>(dropped);
  }
  natsConnection_Flush(nc);
  natsSubscription_Destroy(sub);
  natsConnection_Close(nc);
  natsConnection_Destroy(nc);
  return 0;
}

nlohmann::json DetectorNode::report() const {
  nlohmann::json rejects = nlohmann::json::object();
  for (std::size_t i = 1; i < kDetectRejectReasons; ++i) {
    rejects[to_string(static_cast<DetectReject>(i))] = counts_.rejects[i];
  }
  const auto& s = service_.stats();
  const auto& p = service_.pipeline_stats();
  return {{"worker_id", config_.worker_id},
          {"jobs", {{"received", counts_.received},
                    {"answered", counts_.answered},
                    {"replayed", counts_.replayed},
                    {"expired", counts_.expired},
                    {"rejected", rejects},
                    {"dropped_by_nats", counts_.dropped_by_nats},
                    {"publish_errors", counts_.publish_errors}}},
          {"frames", {{"detected", s.jobs - s.frames_rejected - s.bad_camera},
                      {"rejected", s.frames_rejected},
                      {"bad_camera", s.bad_camera},
                      {"settings_changes", s.settings_changes}}},
          {"pipelines", {{"cached", service_.pipelines_cached()},
                         {"capacity", config_.pipelines},
                         {"built", p.built},
                         {"hits", p.hits},
                         {"evicted", p.evicted}}}};
}

}  // namespace fogbot::server::detect
