#include <cstdint>
#include <string>

#include "protocol/payload.hpp"

namespace fogbot::protocol {
namespace {

void put_text(WireWriter& w, const std::string& text, std::size_t max) {
  const std::size_t n = text.size() < max ? text.size() : max;
  w.put(static_cast<std::uint8_t>(n));
  w.put_bytes({reinterpret_cast<const std::uint8_t*>(text.data()), n});
}

void put_link(WireWriter& w, const SourceLink& s) {
  w.put(s.window_ms);
  w.put(s.received);
  w.put(s.lost);
  w.put(s.reordered);
  w.put(s.duplicated);
  w.put(s.stale);
}

struct PayloadWriter {
  WireWriter& w;
  void operator()(const Hello& m) {
    w.put(m.role);
    w.put(m.robot_id);
    put_text(w, m.name, 32);
    w.put(m.epoch);
  }
  void operator()(const HelloAck& m) {
    w.put(m.result);
    w.put(m.peer_id);
    w.put(m.session_timeout_ms);
  }
  void operator()(const Drive& m) {
    w.put(m.source);
    w.put(static_cast<std::uint8_t>(m.deadman ? 1 : 0));
    w.put(m.ttl_ms);
    w.put(m.linear_mps);
    w.put(m.yaw_rate_radps);
    w.put(m.height_rate_mps);
    w.put(m.origin_seq);
    w.put(m.origin_time_us);
  }
  void operator()(const Stop& m) {
    w.put(m.source);
    w.put(m.copy);
    w.put(m.origin_seq);
    w.put(m.origin_time_us);
  }
  void operator()(const EStop& m) {
    w.put(m.copy);
    w.put(m.origin_time_us);
  }
  void operator()(const EStopRelease& m) {
    w.put(m.copy);
    w.put(m.origin_time_us);
  }
  void operator()(const Arm& m) {
    w.put(m.action);
    w.put(m.origin_seq);
  }
  void operator()(const Mode& m) {
    w.put(m.mode);
    w.put(m.tag_id);
    w.put(m.origin_seq);
  }
  void operator()(const Telemetry& m) {
    w.put(m.robot_time_us);
    w.put(m.liveness_state);
    w.put(m.active_source ? static_cast<std::uint8_t>(*m.active_source) : kNoSource);
    std::uint8_t flags = static_cast<std::uint8_t>((m.estopped ? 1 : 0) | (m.fell ? 2 : 0) |
                                                   (m.pickup_active ? 4 : 0) | (m.box_grasped ? 8 : 0) |
                                                   (m.camera_stopped ? 16 : 0));
    w.put(flags);
    w.put(m.arm_phase);
    for (float f : {m.linear_mps, m.yaw_rate_radps, m.height_m, m.lean_rad, m.pitch_rad, m.odom_x_m,
                    m.odom_y_m, m.odom_heading_rad, m.setpoint_linear_mps, m.setpoint_yaw_rate_radps}) {
      w.put(f);
    }
    put_link(w, m.teleop);
    put_link(w, m.pickup);
    w.put(m.rejected);
  }
  void operator()(const Detections& m) {
    w.put(m.frame_id);
    w.put(m.capture_time_us);
    w.put(m.width_px);
    w.put(m.height_px);
    w.put(m.detect_ms);
    w.put(m.count);
    for (std::size_t i = 0; i < m.count && i < kMaxTagsPerFrame; ++i) {
      const auto& t = m.tags[i];
      w.put(t.id);
      for (float c : t.corners_px) w.put(c);
      w.put(t.centre_x_px);
      w.put(t.centre_y_px);
      w.put(t.size_px);
      w.put(t.decision_margin);
    }
  }
  void operator()(const FrameFragment& m) {
    w.put(m.frame_id);
    w.put(m.capture_time_us);
    w.put(m.width_px);
    w.put(m.height_px);
    w.put(m.encoding);
    w.put(m.index);
    w.put(m.count);
    w.put(m.parity);
    w.put(m.offset);
    w.put(m.total_bytes);
    w.put_bytes(m.data);
  }
  void operator()(const Ping& m) { w.put(m.ping_id); }
  void operator()(const Pong& m) {
    w.put(m.ping_id);
    w.put(m.ping_send_time_us);
    w.put(m.ping_recv_time_us);
  }
  void operator()(const PickupStatus& m) {
    w.put(m.phase);
    w.put(m.retries);
    w.put(m.tag_id);
    w.put(m.pickup_id);
    for (float f : {m.size_px, m.target_size_px, m.error_x_px, m.error_y_px, m.lambda_per_s, m.elapsed_s,
                    m.round_trip_ms}) {
      w.put(f);
    }
    put_text(w, m.reason, kMaxTextBytes);
  }
  void operator()(const Event& m) {
    w.put(m.code);
    put_text(w, m.text, kMaxTextBytes);
  }
  void operator()(const BalancerCommand& m) {
    w.put(m.linear_mps);
    w.put(m.yaw_rate_radps);
    w.put(m.height_m);
    w.put(m.arm_action ? static_cast<std::uint8_t>(*m.arm_action) : std::uint8_t{0});
    w.put(m.arm_seq);
  }
  void operator()(const BalancerState& m) {
    w.put(m.robot_time_us);
    for (float f : {m.linear_mps, m.yaw_rate_radps, m.height_m, m.lean_rad, m.pitch_rad, m.odom_x_m,
                    m.odom_y_m, m.odom_heading_rad}) {
      w.put(f);
    }
    std::uint8_t flags = static_cast<std::uint8_t>((m.fell ? 1 : 0) | (m.box_grasped ? 2 : 0));
    w.put(flags);
    w.put(m.arm_phase);
  }
  void operator()(const ListRequest& m) {
    w.put(m.request_id);
    w.put(m.first);
  }
  void operator()(const RobotList& m) {
    w.put(m.request_id);
    w.put(m.first);
    w.put(m.total);
    w.put(m.count);
    for (std::size_t i = 0; i < m.count && i < kMaxListEntries; ++i) {
      const auto& e = m.entries[i];
      w.put(e.robot_id);
      w.put(e.node_id);
      w.put(e.state);
      w.put(e.rtt_ms);
      w.put(e.heard_age_ms);
    }
  }
  void operator()(const CameraInfo& m) {
    const camera::CameraModel& k = m.camera.model;
    const camera::PickupGeometry& g = m.camera.pickup;
    w.put(m.revision);
    w.put(static_cast<std::uint16_t>(k.width_px));
    w.put(static_cast<std::uint16_t>(k.height_px));
    for (double v : {k.fx_px, k.fy_px, k.cx_px, k.cy_px, k.k1, k.k2, k.p1, k.p2, k.k3}) w.put(static_cast<float>(v));
    w.put(static_cast<std::int32_t>(g.box_tag_id));
    for (double v : {g.tag_size_m, g.target_size_px, g.grasp_height_m}) w.put(static_cast<float>(v));
  }
  void operator()(const CameraInfoAck& m) { w.put(m.revision); }
  void operator()(const CameraFeedback& m) {
    w.put(m.fragments_expected);
    w.put(m.fragments_lost);
    w.put(m.loss_runs);
    if (m.rate) {
      w.put(m.rate->bytes_received);
      w.put(m.rate->queue_delay_us);
    }
  }
};

}  // namespace

void write_payload(WireWriter& writer, const Message& message) { std::visit(PayloadWriter{writer}, message); }

}  // namespace fogbot::protocol
