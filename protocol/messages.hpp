#pragma once
// The fogbot message set (protocol version 1). docs/protocol.md documents every byte; the golden
// vectors in tests/protocol/golden_test.cpp pin it so that a format change is deliberate.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <variant>

#include "common/camera_model.hpp"

namespace fogbot::protocol {

inline constexpr std::uint16_t kMagic = 0x4246;  // bytes 'F' 'B' on the wire
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kMaxDatagramBytes = 1200;  // no IP fragmentation on cellular paths
inline constexpr std::size_t kHeaderBytes = 26;
inline constexpr std::size_t kTagBytes = 32;  // HMAC-SHA-512/256 (libsodium crypto_auth)
inline constexpr std::size_t kMaxPayloadBytes = kMaxDatagramBytes - kHeaderBytes - kTagBytes;
inline constexpr std::size_t kMaxTagsPerFrame = 8;
inline constexpr std::size_t kMaxTextBytes = 96;
/// The most Reed-Solomon parity fragments one camera frame may carry.
inline constexpr std::uint8_t kMaxParityFragments = 32;

enum class MessageType : std::uint8_t {
  hello = 1,
  hello_ack = 2,
  drive = 3,
  stop = 4,
  estop = 5,
  estop_release = 6,
  arm = 7,
  mode = 8,
  telemetry = 9,
  detections = 10,
  frame_fragment = 11,
  ping = 12,
  pong = 13,
  pickup_status = 14,
  event = 15,
  balancer_command = 16,
  balancer_state = 17,
  list_request = 18,
  robot_list = 19,
  camera_info = 20,
  camera_info_ack = 21,
  camera_feedback = 22,
};
const char* to_string(MessageType type);

/// Which stream a command belongs to. The edge keeps liveness and sequence state per source.
enum class CommandSource : std::uint8_t { teleop = 0, pickup = 1 };

enum class PeerRole : std::uint8_t { robot = 1, operator_console = 2, server = 3, low_level = 4 };

/// Registers a robot or operator with the server (and the edge with an external low-level controller).
struct Hello {
  PeerRole role = PeerRole::robot;
  std::uint32_t robot_id = 0;  // operators: the robot to drive; robots: 0
  std::string name;            // at most 32 bytes, for logs
  /// Robots: which attachment this hello asks for. The edge raises it each time it attaches to a relay
  /// node (starting from its start time in microseconds, so a restarted edge moves forward), and the
  /// fleet's record of where a robot is attached keeps the highest (docs/fleet.md). Others: 0.
  std::uint64_t epoch = 0;
  bool operator==(const Hello&) const = default;
};

enum class HelloResult : std::uint8_t { accepted = 0, not_allowed = 1, robot_unknown = 2, full = 3 };
/// "accepted", "not_allowed", "robot_unknown", "full".
const char* to_string(HelloResult result);
/// Why a node refused a hello, in a sentence for a log ("" for accepted).
const char* explain(HelloResult result);
struct HelloAck {
  HelloResult result = HelloResult::accepted;
  std::uint32_t peer_id = 0;  // the robot an operator is bound to, or the operator driving a robot
  std::uint32_t session_timeout_ms = 0;
  bool operator==(const HelloAck&) const = default;
};

/// A velocity command. origin_seq/origin_time_us are set by the command's author (operator or the
/// server's pickup controller); the relay keeps origin_seq and rewrites origin_time_us into its own
/// clock, so that the edge can judge the command's age end to end.
struct Drive {
  CommandSource source = CommandSource::teleop;
  bool deadman = false;
  std::uint16_t ttl_ms = 0;
  float linear_mps = 0;
  float yaw_rate_radps = 0;
  float height_rate_mps = 0;
  std::uint64_t origin_seq = 0;
  std::int64_t origin_time_us = 0;
  bool operator==(const Drive&) const = default;
};

/// An explicit stop; senders send several copies, the edge acts on the first.
struct Stop {
  CommandSource source = CommandSource::teleop;
  std::uint8_t copy = 0;
  std::uint64_t origin_seq = 0;
  std::int64_t origin_time_us = 0;
  bool operator==(const Stop&) const = default;
};

/// Latching emergency stop, and its explicit release.
struct EStop {
  std::uint8_t copy = 0;
  std::int64_t origin_time_us = 0;
  bool operator==(const EStop&) const = default;
};
struct EStopRelease {
  std::uint8_t copy = 0;
  std::int64_t origin_time_us = 0;
  bool operator==(const EStopRelease&) const = default;
};

enum class ArmActionKind : std::uint8_t { grasp = 1, release = 2, clap = 3, disco = 4 };
inline constexpr ArmActionKind kLastArmActionKind = ArmActionKind::disco;
const char* to_string(ArmActionKind action);
struct Arm {
  ArmActionKind action = ArmActionKind::grasp;
  std::uint64_t origin_seq = 0;
  bool operator==(const Arm&) const = default;
};

enum class ModeKind : std::uint8_t { teleop = 1, start_pickup = 2, cancel_pickup = 3 };
/// The largest tag id of the tag36h11 family; a Mode naming another id is refused (Reject::bad_value).
inline constexpr std::int32_t kMaxTagId = 586;
struct Mode {
  ModeKind mode = ModeKind::teleop;
  /// start_pickup: the tag to pick up (`pickup start TAG`), 0..kMaxTagId; -1: none named, the server
  /// follows the robot's configured box tag, else the largest in view (docs/ibvs.md, "Which tag").
  std::int32_t tag_id = -1;
  std::uint64_t origin_seq = 0;
  bool operator==(const Mode&) const = default;
};

/// What the edge's command unit is doing (edge::LivenessState maps onto it, exhaustively).
enum class LivenessState : std::uint8_t { stopped = 0, active = 1, holding = 2, ramping_down = 3, estopped = 4, link_lost = 5 };
inline constexpr LivenessState kLastLivenessState = LivenessState::link_lost;
const char* to_string(LivenessState state);

/// Where the robot's arms are in an action, as the low-level controller reports it.
enum class ArmPhase : std::uint8_t {
  idle = 0,       // at the idle pose
  moving = 1,     // grasp: reaching forward with open hands
  closing = 2,    // grasp: closing the hands on the box
  lifting = 3,    // grasp: lifting with the hands closed
  holding = 4,    // the box is held
  releasing = 5,  // lowering, opening, returning to idle
  failed = 6,     // the last grasp closed on nothing or lost the box; returning to idle
  preset = 7,     // clap or disco in progress
};
inline constexpr ArmPhase kLastArmPhase = ArmPhase::preset;
const char* to_string(ArmPhase phase);
/// The hands are on the box: closing, lifting or holding.
constexpr bool hands_on_box(ArmPhase phase) {
  return phase == ArmPhase::closing || phase == ArmPhase::lifting || phase == ArmPhase::holding;
}

/// The cloud pickup controller's phase (server::ibvs::Phase maps onto it, exhaustively).
enum class PickupPhase : std::uint8_t {
  idle = 0, approach = 1, align_height = 2, grasp = 3, done = 4, failed = 5, lost = 6, back_off = 7,
};
inline constexpr PickupPhase kLastPickupPhase = PickupPhase::back_off;
const char* to_string(PickupPhase phase);

/// Counters of one command source at the edge.
struct SourceLink {
  float window_ms = 0;
  std::uint32_t received = 0;
  std::uint32_t lost = 0;
  std::uint32_t reordered = 0;
  std::uint32_t duplicated = 0;
  std::uint32_t stale = 0;
  bool operator==(const SourceLink&) const = default;
};

/// The robot's state, its liveness state and its link statistics; edge -> server -> operator, 20 Hz.
struct Telemetry {
  std::int64_t robot_time_us = 0;
  LivenessState liveness_state = LivenessState::stopped;
  std::optional<CommandSource> active_source;  // on the wire 0xFF: none
  bool estopped = false;
  bool fell = false;
  bool pickup_active = false;
  ArmPhase arm_phase = ArmPhase::idle;
  bool box_grasped = false;
  bool camera_stopped = false;  // the robot's own camera (fogbot-edge --camera) stopped delivering
  float linear_mps = 0;
  float yaw_rate_radps = 0;
  float height_m = 0;
  float lean_rad = 0;
  float pitch_rad = 0;
  float odom_x_m = 0;
  float odom_y_m = 0;
  float odom_heading_rad = 0;
  float setpoint_linear_mps = 0;
  float setpoint_yaw_rate_radps = 0;
  SourceLink teleop;
  SourceLink pickup;
  std::uint32_t rejected = 0;  // datagrams the edge rejected (all reasons)
  bool operator==(const Telemetry&) const = default;
};

struct TagObservation {
  std::int32_t id = 0;
  std::array<float, 8> corners_px{};  // x0 y0 x1 y1 x2 y2 x3 y3, OpenCV pixel-centre convention
  float centre_x_px = 0;
  float centre_y_px = 0;
  float size_px = 0;
  float decision_margin = 0;
  bool operator==(const TagObservation&) const = default;
};

/// AprilTag detections of one camera frame; server -> operator.
struct Detections {
  std::uint32_t frame_id = 0;
  std::int64_t capture_time_us = 0;  // robot clock
  std::uint16_t width_px = 0;
  std::uint16_t height_px = 0;
  float detect_ms = 0;
  std::uint8_t count = 0;
  std::array<TagObservation, kMaxTagsPerFrame> tags{};
  bool operator==(const Detections&) const = default;
};

enum class FrameEncoding : std::uint8_t { jpeg = 1 };

/// One fragment of a JPEG camera frame. `data` views the datagram buffer it was decoded from.
/// Fragments 0 .. count-1 carry the JPEG's bytes; a frame sent with `parity` > 0 also has the
/// Reed-Solomon parity fragments count .. count+parity-1 (protocol/frame_fec.hpp), whose data is one
/// shard (the size of fragment 0) and whose offset is 0.
struct FrameFragment {
  std::uint32_t frame_id = 0;
  std::int64_t capture_time_us = 0;
  std::uint16_t width_px = 0;
  std::uint16_t height_px = 0;
  FrameEncoding encoding = FrameEncoding::jpeg;
  std::uint16_t index = 0;
  std::uint16_t count = 0;   // data fragments
  std::uint8_t parity = 0;   // parity fragments, <= kMaxParityFragments
  std::uint32_t offset = 0;
  std::uint32_t total_bytes = 0;
  std::span<const std::uint8_t> data;
  bool operator==(const FrameFragment& o) const;
};

/// Round-trip time and clock offset: the ping's send time is its header time.
struct Ping {
  std::uint32_t ping_id = 0;
  bool operator==(const Ping&) const = default;
};
/// Echoes the ping's header send time and the time it was received; the pong's header time is its
/// send time (NTP's t0, t1 and t2; the receiver of the pong takes t3).
struct Pong {
  std::uint32_t ping_id = 0;
  std::int64_t ping_send_time_us = 0;
  std::int64_t ping_recv_time_us = 0;
  bool operator==(const Pong&) const = default;
};

/// The cloud controller's pickup state; server -> operator.
struct PickupStatus {
  PickupPhase phase = PickupPhase::idle;
  std::uint8_t retries = 0;
  std::int32_t tag_id = -1;
  /// The start request this pickup answers: the origin_seq of its Mode start_pickup (0: none, the
  /// robot has had no pickup started on this server). An operator tells the status of the pickup it
  /// just started from a repeated final status of the one before by it.
  std::uint64_t pickup_id = 0;
  float size_px = 0;
  float target_size_px = 0;
  float error_x_px = 0;
  float error_y_px = 0;
  float lambda_per_s = 0;
  float elapsed_s = 0;
  float round_trip_ms = 0;
  std::string reason;  // at most kMaxTextBytes
  bool operator==(const PickupStatus&) const = default;
};

enum class EventCode : std::uint16_t {
  info = 0,
  pickup_cancelled_by_operator = 1,
  estop_latched = 2,
  estop_released = 3,
  link_lost = 4,
  link_restored = 5,
  window_expired = 6,
  stop_received = 7,
  pickup_started = 8,
  pickup_succeeded = 9,
  pickup_failed = 10,
  robot_fell = 11,
  session_expired = 12,
  relay_moved = 13,  // the robot is now attached to another relay node (the text names it)
};
inline constexpr EventCode kLastEventCode = EventCode::relay_moved;
struct Event {
  EventCode code = EventCode::info;
  std::string text;  // at most kMaxTextBytes
  bool operator==(const Event&) const = default;
};

/// Edge -> external low-level controller (the robot's own computer, or fogbot-sim --serve), 200 Hz.
struct BalancerCommand {
  float linear_mps = 0;
  float yaw_rate_radps = 0;
  float height_m = 0;
  std::optional<ArmActionKind> arm_action;  // on the wire 0: none
  std::uint32_t arm_seq = 0;    // increments with each new arm request, so repeats are idempotent
  bool operator==(const BalancerCommand&) const = default;
};

/// External low-level controller -> edge: what the robot's sensors and controller report, 200 Hz.
struct BalancerState {
  std::int64_t robot_time_us = 0;
  float linear_mps = 0;
  float yaw_rate_radps = 0;
  float height_m = 0;
  float lean_rad = 0;
  float pitch_rad = 0;
  float odom_x_m = 0;
  float odom_y_m = 0;
  float odom_heading_rad = 0;
  bool fell = false;
  ArmPhase arm_phase = ArmPhase::idle;
  bool box_grasped = false;
  bool operator==(const BalancerState&) const = default;
};

/// An operator asks its relay node for the robots of the fleet, `first` onwards (one page a reply).
struct ListRequest {
  std::uint32_t request_id = 0;
  std::uint16_t first = 0;
  bool operator==(const ListRequest&) const = default;
};

/// How a robot of the list is connected, as its relay node last saw it.
enum class RobotLinkState : std::uint8_t {
  online = 0,  // attached and heard within its session time-out
  silent = 1,  // attached, but not heard for over a second
  offline = 2, // known (a key file) but attached nowhere
};
inline constexpr RobotLinkState kLastRobotLinkState = RobotLinkState::offline;
const char* to_string(RobotLinkState state);

struct RobotListEntry {
  std::uint32_t robot_id = 0;
  std::uint32_t node_id = 0;  // the relay node it is attached to (0: none)
  RobotLinkState state = RobotLinkState::offline;
  float rtt_ms = 0;        // the node's smoothed round trip to the robot
  float heard_age_ms = 0;  // since the node last heard the robot
  bool operator==(const RobotListEntry&) const = default;
};
inline constexpr std::size_t kMaxListEntries = 64;

/// One page of the fleet's robots, ordered by id; node -> operator.
struct RobotList {
  std::uint32_t request_id = 0;
  std::uint16_t first = 0;  // the index of entries[0] in the whole list
  std::uint16_t total = 0;  // robots in the whole list
  std::uint8_t count = 0;   // entries in this page, <= kMaxListEntries
  std::array<RobotListEntry, kMaxListEntries> entries{};
  bool operator==(const RobotList&) const = default;
};

/// The robot's camera model and pickup geometry (common/camera_model.hpp); edge -> server after each
/// registration, repeated until a CameraInfoAck with its revision comes back. The decoder refuses a
/// model or geometry that RobotCamera::problem() refuses (bad_value). Floats on the wire: the model
/// arrives rounded to binary32.
struct CameraInfo {
  std::uint32_t revision = 0;  // the edge's: changes whenever the contents change
  camera::RobotCamera camera;
  bool operator==(const CameraInfo&) const = default;
};

/// The server took the CameraInfo of this revision; server -> edge.
struct CameraInfoAck {
  std::uint32_t revision = 0;
  bool operator==(const CameraInfoAck&) const = default;
};

/// What the robot's camera stream lost, as the server counted it: server -> edge, every 250 ms while
/// the robot streams. The counts cover the frames the server has settled (it stops waiting for a
/// frame's fragments 16 frames later) and are cumulative since it first heard the robot's camera,
/// wrapping at 2^32: a lost report loses nothing. The edge's FEC policy takes the loss and the mean
/// loss burst from the differences of successive reports (protocol/fragment_loss.hpp).
/// What the receiver measures of the stream's rate (an optional tail of camera_feedback): the
/// sender's bandwidth estimate and its delay-based congestion signal (protocol/stream_rate.hpp).
struct StreamRateReport {
  std::uint32_t bytes_received = 0;  // camera datagram bytes received, cumulative, wrapping at 2^32
  std::uint32_t queue_delay_us = 0;  // the stream's one-way delay now above its recent minimum
  bool operator==(const StreamRateReport&) const = default;
};

struct CameraFeedback {
  std::uint32_t fragments_expected = 0;  // data and parity fragments of the settled frames
  std::uint32_t fragments_lost = 0;      // of those, the ones that never arrived
  std::uint32_t loss_runs = 0;           // runs of consecutive lost fragment indices among them
  std::optional<StreamRateReport> rate;  // absent from a server that does not measure it
  bool operator==(const CameraFeedback&) const = default;
};

using Message = std::variant<Hello, HelloAck, Drive, Stop, EStop, EStopRelease, Arm, Mode, Telemetry,
                             Detections, FrameFragment, Ping, Pong, PickupStatus, Event,
                             BalancerCommand, BalancerState, ListRequest, RobotList, CameraInfo, CameraInfoAck,
                             CameraFeedback>;

MessageType type_of(const Message& message);

/// The fixed header in front of every payload.
struct Header {
  MessageType type = MessageType::hello;
  std::uint32_t sender_id = 0;
  std::uint64_t seq = 0;
  std::int64_t send_time_us = 0;  // the sender's monotonic clock
  bool operator==(const Header&) const = default;
};

struct Packet {
  Header header;
  Message message;
};

}  // namespace fogbot::protocol
