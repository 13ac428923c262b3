#pragma once
// The JSON summary fogbot-server writes at exit (--report). Its keys are read by the system tests
// and the scenario harness: they stay as they are. Pure: every figure is passed in.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocol/codec.hpp"
#include "protocol/frame_assembly.hpp"
#include "server/ingress_policer.hpp"
#include "server/relay.hpp"
#include "server/report_samples.hpp"
#include "server/vision/thread_priority.hpp"

namespace fogbot::server {

/// What the network thread measures itself.
struct NodeMeasurements {
  std::uint64_t frames_completed = 0;
  std::uint64_t views_sent = 0;
  ReportSamples detect_ms, total_ms, queue_ms;  // from the detection workers' results
  ReportSamples relay_us;    // datagram handling to forward, per relayed Drive or Stop
  ReportSamples frame_us;    // a frame's last fragment: the copy and the hand-over to its worker
  ReportSamples service_us;  // one service tick
};

/// The endpoint's datagram counts.
struct DatagramCounts {
  std::uint64_t received = 0, sent = 0, send_errors = 0;
  std::array<std::uint64_t, protocol::kRejectReasons> rejects{};  // indexed by protocol::Reject
};

/// One robot's detection worker.
struct CameraReport {
  std::uint32_t robot_id = 0;
  std::uint64_t frames = 0, before_detector_ready = 0, submitted = 0, dropped = 0, processed = 0, decode_errors = 0;
  bool priority_applied = false;
};

/// One robot's camera stream: its assembly (frames whole and recovered, lost, parity taken), the
/// loss counts sent back to the edge, and the age of its newest usable frame.
struct CameraStreamReport {
  std::uint32_t robot_id = 0;
  protocol::FrameAssembler::Stats assembly;
  protocol::CameraFeedback loss;
  const ReportSamples* newest_frame_age_ms = nullptr;
};

/// Every figure of the report, gathered by ServerNode::report().
struct ServerReportInput {
  double run_s = 0;
  const Relay& relay;
  DatagramCounts datagrams;
  const NodeMeasurements& measured;
  std::vector<CameraReport> cameras;  // robots whose detection worker has started
  std::vector<CameraStreamReport> streams;
  const char* net_priority = "normal";  // net_priority_text
  vision::ThreadPriority worker_priority = vision::ThreadPriority::idle;
  const IngressPolicer* policer = nullptr;  // the report's "policer" (IngressPolicer::report)
};

/// The report: program, run_s, sessions, datagrams, relay, vision, pickups and, with a policer, policer.
nlohmann::json server_report(const ServerReportInput& input);

/// The report's relay.net_priority: "normal", "realtime", "realtime refused", or "realtime not
/// applied" when realtime was asked for and ServerNode::apply_net_priority never ran (nothing).
const char* net_priority_text(vision::NetPriority requested, std::optional<bool> applied);

}  // namespace fogbot::server
