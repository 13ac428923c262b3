#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>

#include "protocol/payload.hpp"

namespace fogbot::protocol {
namespace {

/// Reads fields and remembers whether any value was out of range.
struct FieldReader {
  WireReader& r;
  bool bad_value = false;

  template <typename T>
  T get() { return r.get<T>(); }

  float finite() {
    float f = r.get<float>();
    if (!std::isfinite(f)) bad_value = true;
    return f;
  }
  bool flag() {
    auto v = r.get<std::uint8_t>();
    if (v > 1) bad_value = true;
    return v == 1;
  }
  template <typename E>
  E enumeration(std::underlying_type_t<E> lo, std::underlying_type_t<E> hi) {
    auto v = r.get<std::underlying_type_t<E>>();
    if (v < lo || v > hi) bad_value = true;
    return static_cast<E>(v);
  }
  /// An enumeration numbered from 0 up to `last`.
  template <typename E>
  E last_is(E last) {
    return enumeration<E>(0, static_cast<std::underlying_type_t<E>>(last));
  }
  std::string text(std::size_t max) {
    auto n = r.get<std::uint8_t>();
    if (n > max) {
      bad_value = true;
      return {};
    }
    auto bytes = r.get_bytes(n);
    return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
  }
  SourceLink link() {
    SourceLink s;
    s.window_ms = finite();
    s.received = get<std::uint32_t>();
    s.lost = get<std::uint32_t>();
    s.reordered = get<std::uint32_t>();
    s.duplicated = get<std::uint32_t>();
    s.stale = get<std::uint32_t>();
    return s;
  }
};

}  // namespace

Reject read_payload(MessageType type, WireReader& r, Message& out) {
  FieldReader f{r};
  switch (type) {
    case MessageType::hello: {
      Hello m;
      m.role = f.enumeration<PeerRole>(1, 4);
      m.robot_id = f.get<std::uint32_t>();
      m.name = f.text(32);
      m.epoch = f.get<std::uint64_t>();
      out = std::move(m);
      break;
    }
    case MessageType::hello_ack: {
      HelloAck m;
      m.result = f.enumeration<HelloResult>(0, 3);
      m.peer_id = f.get<std::uint32_t>();
      m.session_timeout_ms = f.get<std::uint32_t>();
      out = m;
      break;
    }
    case MessageType::drive: {
      Drive m;
      m.source = f.enumeration<CommandSource>(0, 1);
      m.deadman = f.flag();
      m.ttl_ms = f.get<std::uint16_t>();
      m.linear_mps = f.finite();
      m.yaw_rate_radps = f.finite();
      m.height_rate_mps = f.finite();
      m.origin_seq = f.get<std::uint64_t>();
      m.origin_time_us = f.get<std::int64_t>();
      out = m;
      break;
    }
    case MessageType::stop: {
      Stop m;
      m.source = f.enumeration<CommandSource>(0, 1);
      m.copy = f.get<std::uint8_t>();
      m.origin_seq = f.get<std::uint64_t>();
      m.origin_time_us = f.get<std::int64_t>();
      out = m;
      break;
    }
    case MessageType::estop: {
      EStop m;
      m.copy = f.get<std::uint8_t>();
      m.origin_time_us = f.get<std::int64_t>();
      out = m;
      break;
    }
    case MessageType::estop_release: {
      EStopRelease m;
      m.copy = f.get<std::uint8_t>();
      m.origin_time_us = f.get<std::int64_t>();
      out = m;
      break;
    }
    case MessageType::arm: {
      Arm m;
      m.action = f.enumeration<ArmActionKind>(1, static_cast<std::uint8_t>(kLastArmActionKind));
      m.origin_seq = f.get<std::uint64_t>();
      out = m;
      break;
    }
    case MessageType::mode: {
      Mode m;
      m.mode = f.enumeration<ModeKind>(1, 3);
      m.tag_id = f.get<std::int32_t>();
      if (m.tag_id < -1 || m.tag_id > kMaxTagId) f.bad_value = true;
      m.origin_seq = f.get<std::uint64_t>();
      out = m;
      break;
    }
    case MessageType::telemetry: {
      Telemetry m;
      m.robot_time_us = f.get<std::int64_t>();
      m.liveness_state = f.last_is<LivenessState>(kLastLivenessState);
      if (const auto source = f.get<std::uint8_t>(); source != kNoSource) {
        if (source > static_cast<std::uint8_t>(CommandSource::pickup)) f.bad_value = true;
        m.active_source = static_cast<CommandSource>(source);
      }
      auto flags = f.get<std::uint8_t>();
      if (flags > 31) f.bad_value = true;
      m.estopped = flags & 1;
      m.fell = flags & 2;
      m.pickup_active = flags & 4;
      m.box_grasped = flags & 8;
      m.camera_stopped = flags & 16;
      m.arm_phase = f.last_is<ArmPhase>(kLastArmPhase);
      for (float* p : {&m.linear_mps, &m.yaw_rate_radps, &m.height_m, &m.lean_rad, &m.pitch_rad, &m.odom_x_m,
                       &m.odom_y_m, &m.odom_heading_rad, &m.setpoint_linear_mps, &m.setpoint_yaw_rate_radps}) {
        *p = f.finite();
      }
      m.teleop = f.link();
      m.pickup = f.link();
      m.rejected = f.get<std::uint32_t>();
      out = m;
      break;
    }
    case MessageType::detections: {
      Detections m;
      m.frame_id = f.get<std::uint32_t>();
      m.capture_time_us = f.get<std::int64_t>();
      m.width_px = f.get<std::uint16_t>();
      m.height_px = f.get<std::uint16_t>();
      m.detect_ms = f.finite();
      m.count = f.get<std::uint8_t>();
      if (m.count > kMaxTagsPerFrame) return Reject::bad_value;  // never trust a count
      for (std::size_t i = 0; i < m.count; ++i) {
        auto& t = m.tags[i];
        t.id = f.get<std::int32_t>();
        for (float& c : t.corners_px) c = f.finite();
        t.centre_x_px = f.finite();
        t.centre_y_px = f.finite();
        t.size_px = f.finite();
        t.decision_margin = f.finite();
      }
      out = m;
      break;
    }
    case MessageType::frame_fragment: {
      FrameFragment m;
      m.frame_id = f.get<std::uint32_t>();
      m.capture_time_us = f.get<std::int64_t>();
      m.width_px = f.get<std::uint16_t>();
      m.height_px = f.get<std::uint16_t>();
      m.encoding = f.enumeration<FrameEncoding>(1, 1);
      m.index = f.get<std::uint16_t>();
      m.count = f.get<std::uint16_t>();
      m.parity = f.get<std::uint8_t>();
      m.offset = f.get<std::uint32_t>();
      m.total_bytes = f.get<std::uint32_t>();
      m.data = r.get_bytes(r.remaining());
      // A data fragment lies inside its frame; a parity fragment has offset 0, and count shards of
      // its size hold the frame. The assembler checks the rest against the frame's other fragments.
      const bool parity_fragment = m.index >= m.count;
      if (m.count == 0 || m.parity > kMaxParityFragments || m.index >= m.count + m.parity || m.data.empty() ||
          (!parity_fragment && static_cast<std::uint64_t>(m.offset) + m.data.size() > m.total_bytes) ||
          (parity_fragment &&
           (m.offset != 0 || static_cast<std::uint64_t>(m.data.size()) * m.count < m.total_bytes))) {
        f.bad_value = true;
      }
      out = m;
      break;
    }
    case MessageType::ping: {
      out = Ping{f.get<std::uint32_t>()};
      break;
    }
    case MessageType::pong: {
      Pong m;
      m.ping_id = f.get<std::uint32_t>();
      m.ping_send_time_us = f.get<std::int64_t>();
      m.ping_recv_time_us = f.get<std::int64_t>();
      out = m;
      break;
    }
    case MessageType::pickup_status: {
      PickupStatus m;
      m.phase = f.last_is<PickupPhase>(kLastPickupPhase);
      m.retries = f.get<std::uint8_t>();
      m.tag_id = f.get<std::int32_t>();
      m.pickup_id = f.get<std::uint64_t>();
      for (float* p : {&m.size_px, &m.target_size_px, &m.error_x_px, &m.error_y_px, &m.lambda_per_s,
                       &m.elapsed_s, &m.round_trip_ms}) {
        *p = f.finite();
      }
      m.reason = f.text(kMaxTextBytes);
      out = std::move(m);
      break;
    }
    case MessageType::event: {
      Event m;
      m.code = f.last_is<EventCode>(kLastEventCode);
      m.text = f.text(kMaxTextBytes);
      out = std::move(m);
      break;
    }
    case MessageType::balancer_command: {
      BalancerCommand m;
      m.linear_mps = f.finite();
      m.yaw_rate_radps = f.finite();
      m.height_m = f.finite();
      if (const auto action = f.get<std::uint8_t>(); action != 0) {
        if (action > static_cast<std::uint8_t>(kLastArmActionKind)) f.bad_value = true;
        m.arm_action = static_cast<ArmActionKind>(action);
      }
      m.arm_seq = f.get<std::uint32_t>();
      out = m;
      break;
    }
    case MessageType::balancer_state: {
      BalancerState m;
      m.robot_time_us = f.get<std::int64_t>();
      for (float* p : {&m.linear_mps, &m.yaw_rate_radps, &m.height_m, &m.lean_rad, &m.pitch_rad, &m.odom_x_m,
                       &m.odom_y_m, &m.odom_heading_rad}) {
        *p = f.finite();
      }
      auto flags = f.get<std::uint8_t>();
      if (flags > 3) f.bad_value = true;
      m.fell = flags & 1;
      m.box_grasped = flags & 2;
      m.arm_phase = f.last_is<ArmPhase>(kLastArmPhase);
      out = m;
      break;
    }
    case MessageType::list_request: {
      ListRequest m;
      m.request_id = f.get<std::uint32_t>();
      m.first = f.get<std::uint16_t>();
      out = m;
      break;
    }
    case MessageType::robot_list: {
      RobotList m;
      m.request_id = f.get<std::uint32_t>();
      m.first = f.get<std::uint16_t>();
      m.total = f.get<std::uint16_t>();
      m.count = f.get<std::uint8_t>();
      if (m.count > kMaxListEntries) return Reject::bad_value;  // never trust a count
      for (std::size_t i = 0; i < m.count; ++i) {
        auto& e = m.entries[i];
        e.robot_id = f.get<std::uint32_t>();
        e.node_id = f.get<std::uint32_t>();
        e.state = f.last_is<RobotLinkState>(kLastRobotLinkState);
        e.rtt_ms = f.finite();
        e.heard_age_ms = f.finite();
      }
      out = m;
      break;
    }
    case MessageType::camera_info: {
      CameraInfo m;
      camera::CameraModel& k = m.camera.model;
      camera::PickupGeometry& g = m.camera.pickup;
      m.revision = f.get<std::uint32_t>();
      k.width_px = f.get<std::uint16_t>();
      k.height_px = f.get<std::uint16_t>();
      for (double* v : {&k.fx_px, &k.fy_px, &k.cx_px, &k.cy_px, &k.k1, &k.k2, &k.p1, &k.p2, &k.k3}) *v = f.finite();
      g.box_tag_id = f.get<std::int32_t>();
      for (double* v : {&g.tag_size_m, &g.target_size_px, &g.grasp_height_m}) *v = f.finite();
      // Finite, positive and bounded, a principal point in the image, a lens that does not fold, a
      // grasp distance that makes sense: the same judgement as the edge's at its start.
      if (!f.bad_value && m.camera.problem() != nullptr) f.bad_value = true;
      out = m;
      break;
    }
    case MessageType::camera_info_ack: {
      out = CameraInfoAck{f.get<std::uint32_t>()};
      break;
    }
    case MessageType::camera_feedback: {
      CameraFeedback m;
      m.fragments_expected = f.get<std::uint32_t>();
      m.fragments_lost = f.get<std::uint32_t>();
      m.loss_runs = f.get<std::uint32_t>();
      // The rate tail is optional: a server that does not measure the rate sends the 12 bytes alone.
      if (r.remaining() == 8) m.rate = StreamRateReport{f.get<std::uint32_t>(), f.get<std::uint32_t>()};
      out = m;
      break;
    }
    default:
      return Reject::unknown_type;
  }
  if (!r.ok() || r.remaining() != 0) return Reject::bad_length;
  if (f.bad_value) return Reject::bad_value;
  return Reject::none;
}

}  // namespace fogbot::protocol
