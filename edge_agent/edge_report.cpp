// EdgeNode's --report summary (docs/edge_core.md, "The edge report"): the product's own facts (stops,
// sources, datagrams, ticks, pickup starts) and, under "truth", what the balancer alone can know.
// Whether a pickup succeeded is not the edge's to say: a scenario judges it from these facts.
#include <optional>
#include <vector>

#include "common/percentiles_json.hpp"
#include "edge_agent/edge_node.hpp"

namespace fogbot::edge {
namespace {

nlohmann::json summary(const std::vector<double>& v) {
  using stats::Stat;
  return stats::to_json(stats::summarize(v), {Stat::median, Stat::p95, Stat::p99, Stat::max});
}

nlohmann::json stops_json(const StopMeter& meter) {
  nlohmann::json stops = nlohmann::json::object();
  for (const auto& [cause, list] : meter.samples()) {
    std::vector<double> ramp, zero;
    for (const auto& s : list) {
      ramp.push_back(s.to_ramp_ms);
      if (s.to_zero_ms >= 0) zero.push_back(s.to_zero_ms);
    }
    stops[cause] = {{"to_ramp_ms", summary(ramp)}, {"to_zero_ms", summary(zero)}, {"samples_ms", ramp}};
  }
  return stops;
}

nlohmann::json rejects_json(const protocol::Receiver& receiver) {
  nlohmann::json rejected = nlohmann::json::object();
  for (std::size_t i = 1; i < protocol::kRejectReasons; ++i) {
    const auto n = receiver.rejects()[i];
    if (n) rejected[protocol::to_string(static_cast<protocol::Reject>(i))] = n;
  }
  return rejected;
}

nlohmann::json source_json(const SourceStatus& st) {
  return {{"window_ms", static_cast<double>(st.window_us) / 1000.0},
          {"received", st.received},
          {"lost", st.lost},
          {"reordered", st.reordered},
          {"duplicated", st.duplicated},
          {"stale", st.stale},
          {"fenced", st.fenced},
          {"invalid", st.invalid}};
}

// A time on the edge's monotonic clock as the seconds every program's trace and report share, or null.
nlohmann::json mono_s(std::optional<std::int64_t> t_us) {
  return t_us ? nlohmann::json(static_cast<double>(*t_us) * 1e-6) : nlohmann::json();
}

}  // namespace

nlohmann::json EdgeNode::relay_report() const {
  nlohmann::json nodes = nlohmann::json::array();
  for (std::size_t i = 0; i < config_.nodes.size(); ++i) {
    const NodeCounts& c = attach_.counts(i);
    nodes.push_back({{"id", config_.nodes[i].id},
                     {"address", transport::to_string(config_.nodes[i].address)},
                     {"admitted", c.admitted},
                     {"dropped", {{"other_node", c.other_node}, {"wrong_address", c.wrong_address}}},
                     {"commands", c.commands},
                     {"last_command_mono_s", mono_s(c.last_command_us)}});
  }
  nlohmann::json attachments = nlohmann::json::array();
  for (const Attachment& a : attach_.attachments()) {
    attachments.push_back({{"node", a.node_id},
                           {"epoch", a.epoch},
                           {"started_mono_s", mono_s(a.started_us)},
                           {"accepted_mono_s", mono_s(a.accepted_us)},
                           {"first_drive_mono_s", mono_s(a.first_drive_us)}});
  }
  return {{"attached", attach_.attached_id()},
          {"epoch", attach_.epoch()},
          {"moves", attach_.moves()},
          {"nodes", nodes},
          {"attachments", attachments},
          {"attachments_total", attach_.attachments_total()},
          {"dropped_unknown_node", counters_.dropped_unknown_node}};
}

nlohmann::json EdgeNode::video_rate_report() const {
  const char* mode = config_.video.mode == VideoRateMode::adaptive ? "adaptive"
                     : config_.video.mode == VideoRateMode::fixed  ? "fixed"
                                                                   : "off";
  const protocol::PacerCounts& p = pacer_.counts();
  return {{"mode", mode},
          {"pacing_kbps", pacer_.rate_kbps()},
          {"target_kbps", config_.video.mode == VideoRateMode::adaptive ? nlohmann::json(rate_.target_kbps())
                                                                        : nlohmann::json()},
          {"pacing_headroom", config_.video.control.pacing_headroom},
          {"received_kbps", rate_.received_kbps() >= 0 ? nlohmann::json(rate_.received_kbps()) : nlohmann::json()},
          {"queue_delay_ms", static_cast<double>(rate_.queue_delay_us()) * 1e-3},
          {"decreases", rate_.decreases()},
          {"frames_replaced_unsent", p.frames_replaced},
          {"fragments_paced", p.fragments_sent},
          {"bytes_paced", p.bytes_sent},
          {"jpeg_quality", jpeg_quality_ != 0 ? nlohmann::json(jpeg_quality_) : nlohmann::json()},
          {"quality_changes", counters_.quality_changes}};
}

nlohmann::json EdgeNode::report() const {
  const PickupActivity& pickup = unit_.pickup_activity();
  const protocol::ClockSync& clock = session_.clock();
  const TickSchedule& schedule = tick_.schedule();
  nlohmann::json truth = balancer_.truth();
  nlohmann::json report = {
      {"program", "fogbot-edge"},
      {"robot_id", config_.key.id},
      {"liveness", to_string(config_.core.mode)},
      {"run_s", run_s(transport::now_us())},
      {"fell", truth.value("fell", false)},
      {"peak_lean_rad", truth.value("peak_lean_rad", 0.0)},
      {"pickup",
       {{"starts", pickup.starts},
        {"first_start_s", pickup.first_start_us ? nlohmann::json(run_s(*pickup.first_start_us)) : nlohmann::json()}}},
      {"stops", stops_json(stops_)},
      {"window_expiries", counters_.window_expiries},
      {"pickup_cancels_by_operator", counters_.pickup_cancels_by_operator},
      {"sources",
       {{"teleop", source_json(unit_.source_status(Source::teleop))},
        {"pickup", source_json(unit_.source_status(Source::pickup))}}},
      {"relay", relay_report()},
      {"datagrams",
       {{"received", endpoint_->receiver().accepted()},
        {"rejected", rejects_json(endpoint_->receiver())},
        {"sent", endpoint_->sent()},
        {"send_errors", endpoint_->send_errors()}}},
      {"drives", counters_.drives},
      {"drives_before_clock_sync", counters_.drives_unsynced},
      // Over the newest drives: arrival minus the origin time mapped through the clock sync, so an
      // error of the sync (a queue on one direction of a link biases it by half) is part of it.
      {"drive_age_ms", summary(drive_age_ms_)},
      {"arm_requests", counters_.arm_requests},
      // A frame a newer one replaced in the pacer before any of it left is not sent.
      {"frames_sent", counters_.frames_sent - pacer_.counts().frames_replaced},
      {"video_rate", video_rate_report()},
      {"frame_fec",
       {{"enabled", config_.fec},
        {"fragments_sent", counters_.fragments_sent},
        {"jpeg_bytes_sent", counters_.jpeg_bytes_sent},
        {"parity_fragments_sent", counters_.parity_fragments_sent},
        {"parity_bytes_sent", counters_.parity_bytes_sent},
        {"parity_bytes_share", counters_.jpeg_bytes_sent > 0 ? static_cast<double>(counters_.parity_bytes_sent) /
                                                                  static_cast<double>(counters_.jpeg_bytes_sent)
                                                            : 0.0},
        {"loss_reports", counters_.camera_feedbacks},
        {"loss_estimate", camera_loss_.loss() >= 0 ? nlohmann::json(camera_loss_.loss()) : nlohmann::json()},
        {"mean_loss_burst", camera_loss_.mean_burst() >= 0 ? nlohmann::json(camera_loss_.mean_burst()) : nlohmann::json()}}},
      {"camera", camera_ != nullptr ? camera_->report() : nlohmann::json({{"source", "balancer"}})},
      {"camera_info",
       camera_info_ ? nlohmann::json({{"revision", camera_info_->info().revision},
                                      {"sent", camera_info_->sent()},
                                      {"acknowledged", camera_info_->acknowledged()},
                                      {"camera", camera::describe(camera_info_->info().camera)}})
                    : nlohmann::json()},
      {"ticks", schedule.ticks()},
      {"late_ticks", schedule.late_ticks()},
      {"max_tick_late_ms", static_cast<double>(schedule.max_late_us()) / 1000.0},
      {"clock",
       {{"offset_us", clock.valid() ? clock.offset_us() : 0}, {"min_rtt_us", clock.valid() ? clock.min_rtt_us() : 0}}},
      {"truth", truth},
  };
  if (nlohmann::json link = balancer_.link_report(); !link.empty()) report["balancer_link"] = std::move(link);
  return report;
}

}  // namespace fogbot::edge
