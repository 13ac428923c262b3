#include "server/server_report.hpp"

#include <string>

#include "common/percentiles_json.hpp"

namespace fogbot::server {
namespace {

nlohmann::json summary(const ReportSamples& samples) {
  using stats::Stat;
  return stats::to_json(stats::summarize(samples.values()), {Stat::median, Stat::p90, Stat::p99, Stat::max});
}

}  // namespace

const char* net_priority_text(vision::NetPriority requested, std::optional<bool> applied) {
  if (requested == vision::NetPriority::normal) return "normal";
  return !applied ? "realtime not applied" : *applied ? "realtime" : "realtime refused";
}

nlohmann::json server_report(const ServerReportInput& in) {
  nlohmann::json rejected = nlohmann::json::object();
  for (std::size_t i = 1; i < protocol::kRejectReasons; ++i) {
    if (const auto n = in.datagrams.rejects[i]) rejected[protocol::to_string(static_cast<protocol::Reject>(i))] = n;
  }
  nlohmann::json detectors = nlohmann::json::object();
  for (const CameraReport& camera : in.cameras) {
    detectors[std::to_string(camera.robot_id)] = {{"frames", camera.frames},
                                                  {"submitted", camera.submitted},
                                                  {"before_detector_ready", camera.before_detector_ready},
                                                  {"dropped", camera.dropped},
                                                  {"processed", camera.processed},
                                                  {"decode_errors", camera.decode_errors},
                                                  {"priority_applied", camera.priority_applied}};
  }
  nlohmann::json streams = nlohmann::json::object();
  for (const CameraStreamReport& stream : in.streams) {
    const auto& a = stream.assembly;
    streams[std::to_string(stream.robot_id)] = {
        {"frames_usable", a.completed},
        {"frames_recovered", a.recovered},
        {"frames_lost", a.evicted_incomplete},
        {"fragments", a.fragments},
        {"parity_fragments", a.parity_fragments},
        {"refused", {{"inconsistent", a.inconsistent}, {"too_large", a.too_large}, {"recovery_failed", a.recovery_failed}}},
        {"outdated_fragments", a.outdated},
        {"duplicates", a.duplicates},
        {"loss_reported",
         {{"fragments_expected", stream.loss.fragments_expected},
          {"fragments_lost", stream.loss.fragments_lost},
          {"loss_runs", stream.loss.loss_runs}}},
        {"newest_frame_age_ms", stream.newest_frame_age_ms ? summary(*stream.newest_frame_age_ms) : nlohmann::json()}};
  }
  const RelayCounters& c = in.relay.counters();
  const NodeMeasurements& m = in.measured;
  nlohmann::json report = {{"program", "fogbot-server"},
          {"run_s", in.run_s},
          {"sessions",
           {{"open", in.relay.sessions().size()},
            {"expired", c.sessions_expired},
            {"hellos", c.hellos},
            {"refused", c.not_allowed},
            {"refused_by_reason",
             {{"full", c.refused_by_result[static_cast<std::size_t>(protocol::HelloResult::full)]},
              {"not_allowed", c.refused_by_result[static_cast<std::size_t>(protocol::HelloResult::not_allowed)]},
              {"robot_unknown", c.refused_by_result[static_cast<std::size_t>(protocol::HelloResult::robot_unknown)]}}}}},
          {"datagrams",
           {{"received", in.datagrams.received},
            {"rejected", rejected},
            {"sent", in.datagrams.sent},
            {"send_errors", in.datagrams.send_errors},
            {"unregistered", c.unregistered}}},
          {"relay",
           {{"to_robot", c.relayed_to_robot},
            {"to_operator", c.relayed_to_operator},
            {"unsynced_drives_dropped", c.unsynced_drives},
            {"no_robot", c.no_robot},
            {"net_priority", in.net_priority},
            {"handling_us", summary(m.relay_us)},
            {"frame_handoff_us", summary(m.frame_us)},
            {"service_tick_us", summary(m.service_us)}}},
          {"vision",
           {{"frames_completed", m.frames_completed},
            {"detections_sent", c.detections_sent},
            {"views_sent", m.views_sent},
            {"camera_infos", c.camera_infos},
            {"camera_infos_refused", c.camera_infos_refused},
            {"robot_cameras", in.relay.robot_camera_lines()},
            {"worker_priority", vision::to_string(in.worker_priority)},
            {"detect_ms", summary(m.detect_ms)},
            {"total_ms", summary(m.total_ms)},
            {"queue_ms", summary(m.queue_ms)},
            {"per_robot", detectors},
            {"streams", streams}}},
          {"pickups",
           {{"started", c.pickups_started},
            {"done", c.pickups_done},
            {"failed", c.pickups_failed},
            {"cancelled", c.pickups_cancelled},
            {"time_s", summary(in.relay.pickup_times_s())}}}};
  if (in.policer != nullptr) {
    report["policer"] = in.policer->report();
    // Datagrams the policer dropped never reached the receiver: counted here beside its rejects.
    std::uint64_t policed = 0;
    for (std::size_t i = 1; i < kPoliceVerdicts; ++i) policed += in.policer->counts().dropped[i];
    report["datagrams"]["policed"] = policed;
  }
  return report;
}

}  // namespace fogbot::server
