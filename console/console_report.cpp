#include "console/console_report.hpp"

#include "protocol/codec.hpp"

namespace fogbot::console {
namespace {

constexpr CommandKind kCommandKinds[] = {CommandKind::drive,         CommandKind::stop,
                                         CommandKind::estop,         CommandKind::estop_release,
                                         CommandKind::arm,           CommandKind::pickup_start,
                                         CommandKind::pickup_cancel};

nlohmann::json rejects_json(std::span<const std::uint64_t> counts) {
  nlohmann::json rejects = nlohmann::json::object();
  // Index 0 is Reject::none, not a rejection.
  for (std::size_t i = 1; i < counts.size() && i < protocol::kRejectReasons; ++i) {
    if (counts[i] > 0) rejects[protocol::to_string(static_cast<protocol::Reject>(i))] = counts[i];
  }
  return rejects;
}

/// The camera view: frames received and lost (ever, and over the loss window), and their ages since
/// taken when they arrived; null ages when no frame carried a capture time.
nlohmann::json view_json(const ViewQualitySnapshot& view, const ViewAgeSummary& ages) {
  nlohmann::json age = nullptr;
  if (ages.samples > 0) {
    age = {{"samples", ages.samples}, {"median_ms", ages.median_ms}, {"p90_ms", ages.p90_ms},
           {"p99_ms", ages.p99_ms}, {"max_ms", ages.max_ms}};
  }
  return {{"received", view.received}, {"lost", view.lost},
          {"window_received", view.window_received}, {"window_lost", view.window_lost},
          {"age_on_arrival", age}};
}

}  // namespace

nlohmann::json console_report(const ReportInputs& in) {
  nlohmann::json commands = nlohmann::json::object();
  for (const CommandKind kind : kCommandKinds) commands[to_string(kind)] = in.commands.of(kind);
  nlohmann::json results = nlohmann::json::array();
  int passed = 0, failed = 0;
  std::string script_state = "none";
  int script_line = 0;
  if (in.script != nullptr) {
    for (const auto& r : in.script->player().results()) {
      results.push_back({{"line", r.line}, {"text", r.text}, {"passed", r.passed},
                         {"at_s", static_cast<double>(r.at_us) * 1e-6}, {"reason", r.reason}});
    }
    passed = in.script->passed();
    failed = in.script->failed();
    script_state = in.script->state_name();
    script_line = in.script->player().current_line();
  }
  const LinkSnapshot& s = in.link;
  return {
      {"expectations", {{"passed", passed}, {"failed", failed}, {"results", results}}},
      {"script", {{"state", script_state}, {"line", script_line}}},
      {"link",
       {{"rtt_median_ms", s.rtt_median_ms}, {"rtt_p99_ms", s.rtt_p99_ms},
        {"rtt_samples", s.rtt_samples}, {"jitter_ms", s.jitter_ms}, {"loss", s.loss},
        {"received", s.received}, {"lost", s.lost}, {"reordered", s.reordered},
        {"duplicated", s.duplicated}, {"late", s.late}, {"silence_ms", s.silence_ms},
        {"health", to_string(s.health)},
        {"session_up", in.link_view.session_up}, {"window_ms", in.link_view.window_ms},
        {"edge_rejects", in.link_view.auth_rejects}, {"rejected", rejects_json(in.rejects)}}},
      {"commands", {{"sent", commands}, {"dropped", in.commands_dropped},
                    {"send_failures", in.send_failures}}},
      {"relay", {{"node", in.relay.node_id}, {"moves", in.relay.moves},
                 {"other_node_datagrams", in.relay.other_node_datagrams},
                 {"relay_moved_events", in.relay.relay_moved_events}}},
      {"telemetry_received", in.telemetry_received},
      {"frames", {{"completed", in.frames_completed}, {"decoded", in.frames_decoded},
                  {"undecodable", in.frames_undecodable}}},
      {"view", view_json(in.view, in.view_ages)},
      {"robot", {{"liveness", in.robot.liveness}, {"fell", in.robot.fell},
                 {"estopped", in.robot.estopped}, {"pickup", to_string(in.robot.pickup)}}},
      {"recording", {{"path", in.record_path}, {"messages", in.recorded_messages},
                     {"dropped", in.recording_dropped}}},
      {"duration_s", in.duration_s},
  };
}

}  // namespace fogbot::console
