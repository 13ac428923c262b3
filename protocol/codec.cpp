#include "protocol/codec.hpp"

#include <sodium.h>

#include <cmath>
#include <cstring>
#include <type_traits>

#include "protocol/wire.hpp"

namespace fogbot::protocol {
namespace {

static_assert(crypto_auth_BYTES == kTagBytes);
static_assert(crypto_auth_KEYBYTES == kKeyBytes);
static_assert(std::variant_size_v<Message> == static_cast<std::size_t>(MessageType::balancer_state),
              "Message alternatives are in MessageType order, starting at hello = 1");
// libsodium must be initialised before use; sodium_init() is idempotent and thread-safe.
[[maybe_unused]] const bool sodium_ready = sodium_init() >= 0;

constexpr std::uint8_t kNoSource = 0xFF;  // Telemetry::active_source when no source drives

// ---- payload encoding -------------------------------------------------------------------------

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
                                                   (m.pickup_active ? 4 : 0) | (m.box_grasped ? 8 : 0));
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
};

// ---- payload decoding -------------------------------------------------------------------------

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

Reject decode_payload(MessageType type, WireReader& r, Message& out) {
  FieldReader f{r};
  switch (type) {
    case MessageType::hello: {
      Hello m;
      m.role = f.enumeration<PeerRole>(1, 4);
      m.robot_id = f.get<std::uint32_t>();
      m.name = f.text(32);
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
      if (flags > 15) f.bad_value = true;
      m.estopped = flags & 1;
      m.fell = flags & 2;
      m.pickup_active = flags & 4;
      m.box_grasped = flags & 8;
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
      m.offset = f.get<std::uint32_t>();
      m.total_bytes = f.get<std::uint32_t>();
      m.data = r.get_bytes(r.remaining());
      if (m.count == 0 || m.index >= m.count || m.data.empty() ||
          static_cast<std::uint64_t>(m.offset) + m.data.size() > m.total_bytes) {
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
    default:
      return Reject::unknown_type;
  }
  if (!r.ok() || r.remaining() != 0) return Reject::bad_length;
  if (f.bad_value) return Reject::bad_value;
  return Reject::none;
}

bool known_type(std::uint8_t type) {
  return type >= static_cast<std::uint8_t>(MessageType::hello) &&
         type <= static_cast<std::uint8_t>(MessageType::balancer_state);
}

}  // namespace

const char* to_string(Reject reason) {
  switch (reason) {
    case Reject::none: return "none";
    case Reject::truncated: return "truncated";
    case Reject::too_large: return "too_large";
    case Reject::bad_magic: return "bad_magic";
    case Reject::bad_version: return "bad_version";
    case Reject::unknown_type: return "unknown_type";
    case Reject::bad_length: return "bad_length";
    case Reject::unknown_sender: return "unknown_sender";
    case Reject::bad_tag: return "bad_tag";
    case Reject::bad_value: return "bad_value";
    case Reject::replay: return "replay";
    case Reject::too_old: return "too_old";
    case Reject::count_: break;
  }
  return "unknown";
}

const char* to_string(MessageType type) {
  static constexpr const char* names[] = {"?",         "hello",      "hello_ack",      "drive",
                                          "stop",      "estop",      "estop_release",  "arm",
                                          "mode",      "telemetry",  "detections",     "frame_fragment",
                                          "ping",      "pong",       "pickup_status",  "event",
                                          "balancer_command", "balancer_state"};
  auto i = static_cast<std::size_t>(type);
  return i < std::size(names) ? names[i] : "?";
}

const char* to_string(LivenessState state) {
  switch (state) {
    case LivenessState::stopped: return "stopped";
    case LivenessState::active: return "active";
    case LivenessState::holding: return "holding";
    case LivenessState::ramping_down: return "ramping_down";
    case LivenessState::estopped: return "estopped";
    case LivenessState::link_lost: return "link_lost";
  }
  return "unknown";
}

const char* to_string(ArmPhase phase) {
  switch (phase) {
    case ArmPhase::idle: return "idle";
    case ArmPhase::moving: return "moving";
    case ArmPhase::closing: return "closing";
    case ArmPhase::lifting: return "lifting";
    case ArmPhase::holding: return "holding";
    case ArmPhase::releasing: return "releasing";
    case ArmPhase::failed: return "failed";
    case ArmPhase::preset: return "preset";
  }
  return "unknown";
}

const char* to_string(PickupPhase phase) {
  switch (phase) {
    case PickupPhase::idle: return "idle";
    case PickupPhase::approach: return "approach";
    case PickupPhase::align_height: return "align_height";
    case PickupPhase::grasp: return "grasp";
    case PickupPhase::done: return "done";
    case PickupPhase::failed: return "failed";
    case PickupPhase::lost: return "lost";
    case PickupPhase::back_off: return "back_off";
  }
  return "unknown";
}

const char* to_string(ArmActionKind action) {
  switch (action) {
    case ArmActionKind::grasp: return "grasp";
    case ArmActionKind::release: return "release";
    case ArmActionKind::clap: return "clap";
    case ArmActionKind::disco: return "disco";
  }
  return "unknown";
}

MessageType type_of(const Message& message) {
  return static_cast<MessageType>(message.index() + 1);
}

bool FrameFragment::operator==(const FrameFragment& o) const {
  return frame_id == o.frame_id && capture_time_us == o.capture_time_us && width_px == o.width_px &&
         height_px == o.height_px && encoding == o.encoding && index == o.index && count == o.count &&
         offset == o.offset && total_bytes == o.total_bytes && data.size() == o.data.size() &&
         (data.empty() || std::memcmp(data.data(), o.data.data(), data.size()) == 0);
}

std::size_t encode(const Header& header, const Message& message, const Key& key,
                   std::span<std::uint8_t> out) {
  if (out.size() < kMaxDatagramBytes) return 0;
  WireWriter w(out.first(kMaxDatagramBytes - kTagBytes));
  w.put(kMagic);
  w.put(kVersion);
  w.put(type_of(message));
  w.put(header.sender_id);
  w.put(header.seq);
  w.put(header.send_time_us);
  const std::size_t length_at = w.size();
  w.put(std::uint16_t{0});
  std::visit(PayloadWriter{w}, message);
  if (!w.ok()) return 0;
  const std::size_t payload = w.size() - kHeaderBytes;
  w.patch_u16(length_at, static_cast<std::uint16_t>(payload));
  crypto_auth(out.data() + w.size(), out.data(), w.size(), key.bytes.data());
  return w.size() + kTagBytes;
}

bool peek_sender(std::span<const std::uint8_t> datagram, std::uint32_t& sender_id) {
  if (datagram.size() < kHeaderBytes) return false;
  WireReader r(datagram.subspan(4, 4));
  sender_id = r.get<std::uint32_t>();
  return true;
}

DecodeResult decode(std::span<const std::uint8_t> datagram, const Keyring& keys) {
  DecodeResult result;
  if (datagram.size() > kMaxDatagramBytes) {
    result.reject = Reject::too_large;
    return result;
  }
  if (datagram.size() < kHeaderBytes + kTagBytes) {
    result.reject = Reject::truncated;
    return result;
  }
  WireReader r(datagram);
  const auto magic = r.get<std::uint16_t>();
  const auto version = r.get<std::uint8_t>();
  const auto type = r.get<std::uint8_t>();
  Header& h = result.packet.header;
  h.sender_id = r.get<std::uint32_t>();
  h.seq = r.get<std::uint64_t>();
  h.send_time_us = r.get<std::int64_t>();
  const auto payload_len = r.get<std::uint16_t>();
  if (magic != kMagic) {
    result.reject = Reject::bad_magic;
  } else if (version != kVersion) {
    result.reject = Reject::bad_version;
  } else if (!known_type(type)) {
    result.reject = Reject::unknown_type;
  } else if (kHeaderBytes + payload_len + kTagBytes != datagram.size()) {
    result.reject = Reject::bad_length;
  }
  if (!result.ok()) return result;
  h.type = static_cast<MessageType>(type);

  const Key* key = keys.find(h.sender_id);
  if (key == nullptr) {
    result.reject = Reject::unknown_sender;
    return result;
  }
  const std::size_t signed_len = kHeaderBytes + payload_len;
  if (crypto_auth_verify(datagram.data() + signed_len, datagram.data(), signed_len, key->bytes.data()) != 0) {
    result.reject = Reject::bad_tag;
    return result;
  }
  WireReader payload(datagram.subspan(kHeaderBytes, payload_len));
  result.reject = decode_payload(h.type, payload, result.packet.message);
  return result;
}

}  // namespace fogbot::protocol
