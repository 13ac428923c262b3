#pragma once
// fogbot-edge's network side: one authenticated UDP endpoint to the relay and the 200 Hz tick. It
// decodes messages into calls on the pure parts and sends what they decide: the AttachPolicy (which
// relay node of the list it obeys, and when it moves to the next), the CommandUnit (whether and how
// the robot moves, which arm and mode requests act), the SessionKeeper (hello, ping, clock sync, link
// time-out), to_telemetry() (the telemetry message), and the Balancer it drives, whose connected() it
// hands to the CommandUnit as the balancer link's state. It holds no policy of its own.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "edge_agent/balancer.hpp"
#include "edge_agent/camera_capture.hpp"
#include "edge_agent/camera_info_sender.hpp"
#include "edge_agent/core/attach_policy.hpp"
#include "edge_agent/core/command_unit.hpp"
#include "edge_agent/stop_meter.hpp"
#include "protocol/fec_fragmenter.hpp"
#include "protocol/fec_policy.hpp"
#include "protocol/fragment_loss.hpp"
#include "protocol/keys.hpp"
#include "protocol/session_keeper.hpp"
#include "protocol/stream_rate.hpp"
#include "protocol/video_pacer.hpp"
#include "protocol/transport/endpoint.hpp"
#include "protocol/transport/fixed_tick.hpp"
#include "protocol/transport/relay_nodes.hpp"

namespace fogbot::edge {

/// How the camera stream's rate follows the link (docs/camera.md, "Rate and priority"): adaptive,
/// paced at the rate the server's reports allow with the JPEG quality following it; fixed, paced at
/// fixed_kbps; off, every fragment of a frame sent at once (as before pacing).
enum class VideoRateMode : std::uint8_t { adaptive, fixed, off };

struct VideoRateConfig {
  VideoRateMode mode = VideoRateMode::off;
  double fixed_kbps = 0;  ///< mode fixed: the pacing rate
  protocol::RateControlConfig control;
  protocol::QualityConfig quality;  ///< max_quality: the camera's configured quality
  double frame_rate_hz = 15;        ///< the camera's rate, for a frame's share of the rate
  void validate() const;            ///< throws std::invalid_argument
};

struct EdgeNodeConfig {
  /// The relay nodes in the order the edge tries them (--server, --server-id): the first is attached
  /// at start. One node is the single-server system: it is never left, only said hello to again.
  std::vector<transport::RelayNode> nodes;
  transport::udp::endpoint bind;
  protocol::KeyFile key;  // this robot's key, shared with every relay node
  /// The first attachment's epoch (Hello::epoch); 0: the wall time at start in microseconds, so that
  /// a restarted edge asks for a higher one.
  std::uint64_t first_epoch = 0;
  EdgeConfig core;
  std::int64_t telemetry_period_us = 50'000;
  /// Hellos, pings, and the link time-out: no datagram from the server for session.silence_us
  /// (--link-timeout-ms) and the link counts as lost.
  protocol::SessionKeeperConfig session{500'000, 250'000, 1'000'000};
  double duration_s = 0;  // 0: run until signalled
  /// The robot's camera and pickup geometry, told to the server after every registration until it
  /// acknowledges (CameraInfoSender); nothing: not told (the server keeps its defaults).
  std::optional<camera::RobotCamera> camera_info;
  /// Reed-Solomon parity on camera frames, chosen from the loss the server reports (docs/camera.md);
  /// fec false (--fec off): none.
  bool fec = true;
  protocol::FecPolicyConfig fec_policy;
  VideoRateConfig video;
  /// Called every 100 ms with one trace record (docs/design.md, "Traces"); empty: no trace.
  std::function<void(const nlohmann::json&)> trace;
};

class EdgeNode {
 public:
  /// Binds the socket and starts the tick. Throws std::invalid_argument for a configuration the
  /// command unit or the session keeper refuses, boost::system::system_error for an address that
  /// cannot be bound. camera: the robot's own camera (--camera), whose frames replace the
  /// balancer's; nullptr: the balancer's frames. Both must outlive the node.
  EdgeNode(transport::asio::io_context& io, const EdgeNodeConfig& config, Balancer& balancer,
           CameraCapture* camera = nullptr);
  /// Stops the tick and closes the socket; the io_context then runs out of work.
  void shutdown();
  /// The --report summary (docs/edge_core.md, "The edge report").
  [[nodiscard]] nlohmann::json report() const;
  [[nodiscard]] bool stopped() const { return stopping_; }

 private:
  void on_packet(const protocol::Packet& packet, const transport::udp::endpoint& from);
  void tick(std::int64_t now_us);
  void move_to(const AttachMove& move, std::size_t previous, std::int64_t now_us);
  [[nodiscard]] protocol::Hello hello(std::uint64_t epoch) const;
  [[nodiscard]] nlohmann::json relay_report() const;
  void send(const protocol::Message& message);
  void send_frame(const CameraImage& image, std::int64_t now_us);
  void release_video(std::int64_t now_us);
  void on_camera_feedback(const protocol::CameraFeedback& feedback, std::int64_t receiver_time_us, std::int64_t now_us);
  [[nodiscard]] nlohmann::json video_rate_report() const;
  void raise_events(const TickOutput& out);
  void write_trace(const TickOutput& out, std::int64_t now_us);
  void note_drive_arrival(std::uint64_t origin_seq, double age_ms, std::int64_t now_us);
  /// Seconds of the run clock, which starts at the first tick (the balancer's truth uses it too).
  [[nodiscard]] double run_s(std::int64_t at_us) const { return static_cast<double>(at_us - start_us_) * 1e-6; }

  EdgeNodeConfig config_;
  Balancer& balancer_;
  CameraCapture* camera_;
  std::optional<CameraInfoSender> camera_info_;
  bool camera_stop_logged_ = false;
  protocol::Keyring keys_;
  AttachPolicy attach_;
  /// The refusal last logged, with the node and epoch it came from: a node that keeps refusing the
  /// hellos of one attachment for one reason is logged once, not at every hello.
  std::optional<std::tuple<std::uint32_t, std::uint64_t, protocol::HelloResult>> refusal_logged_;
  CommandUnit unit_;
  protocol::SessionKeeper session_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  StopMeter stops_;
  std::int64_t start_us_ = 0;
  bool ticked_ = false;
  std::int64_t next_telemetry_us_ = 0, next_trace_us_ = 0;
  std::uint32_t frame_id_ = 0;
  protocol::FecFragmenter fragmenter_;
  protocol::FragmentLossEstimate camera_loss_;
  std::vector<protocol::FrameFragment> frame_fragments_;  // one frame's, on their way to the pacer
  protocol::VideoPacer pacer_;
  protocol::RateController rate_;
  int jpeg_quality_ = 0;  // asked of the camera; 0: never changed
  std::uint64_t paced_bytes_at_feedback_ = 0;
  std::int64_t last_feedback_us_ = 0;
  bool balancer_up_ = false;  // the balancer's connected() at the last tick
  /// Each drive's age on arrival as this edge judges it (arrival minus its origin time mapped through
  /// the clock sync), the newest kDriveAgeSamples; and, for the trace, the drives that arrived since
  /// its last record (seq, arrival, age), at most kTraceDrives.
  static constexpr std::size_t kDriveAgeSamples = 16384, kTraceDrives = 64;
  std::vector<double> drive_age_ms_;
  std::size_t drive_age_next_ = 0;
  std::vector<std::array<double, 3>> trace_drives_;
  bool stopping_ = false;

  struct Counters {
    std::uint64_t drives = 0, drives_unsynced = 0, stops = 0, estops = 0, frames_sent = 0, fragments_sent = 0,
                  telemetry_sent = 0, window_expiries = 0, pickup_cancels_by_operator = 0, arm_requests = 0,
                  dropped_unknown_node = 0, jpeg_bytes_sent = 0, parity_fragments_sent = 0, parity_bytes_sent = 0,
                  camera_feedbacks = 0, quality_changes = 0;
  } counters_;
  transport::FixedTick tick_;  // last: it starts ticking once everything above exists
};

}  // namespace fogbot::edge
