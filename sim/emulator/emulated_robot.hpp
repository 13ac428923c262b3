#pragma once
// One lightweight emulated robot for the fleet's load benchmarks (docs/fleet.md, "Scale"): no ODE, no
// edge core; it says hello until a relay node accepts it, then sends telemetry at a fixed period,
// answers the node's pings and keeps books on the drives it receives (echoing the last one in its
// telemetry's setpoint). Pure: time is an argument and nothing here touches a socket, so hundreds of
// them fit in one process around one io_context (bench/emulated_fleet.hpp). Given a recorded camera
// stream (sim/emulator/frame_recording.hpp) it also streams those frames, looping, at a given rate,
// fragmented with Reed-Solomon parity as the edge sends them (protocol::FecFragmenter, the parity
// from protocol::parity_for on the loss the node reports back), after telling the node its camera
// (CameraInfo until acknowledged, as the edge's CameraInfoSender does). A frame's fragments leave
// through the edge's pacer (protocol::VideoPacer) at a fixed rate, spread over a few milliseconds
// rather than in one burst.
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "protocol/fec_fragmenter.hpp"
#include "protocol/fec_policy.hpp"
#include "protocol/fragment_loss.hpp"
#include "protocol/messages.hpp"
#include "protocol/video_pacer.hpp"
#include "sim/emulator/frame_recording.hpp"

namespace fogbot::sim {

struct EmulatedRobotConfig {
  std::uint32_t robot_id = 0;
  /// The attachment epoch of its hello (docs/fleet.md): a fresh run should use a fresh one.
  std::uint64_t epoch = 1;
  /// Between hellos while not accepted (the edge's own retry is 500 ms).
  std::int64_t hello_retry_us = 500'000;
  /// Telemetry period once accepted: 100 ms (10 Hz); a flooding robot is given a tenth of it.
  std::int64_t telemetry_period_us = 100'000;
  /// When the first hello goes, after the start time: spreads a crowd of robots' hellos and so
  /// their telemetry ticks.
  std::int64_t start_offset_us = 0;
  /// The camera stream to play, or none (the robot streams no frames). Shared: many robots play one.
  std::shared_ptr<const FrameRecording> frames;
  /// Frames per second once accepted (1..120); the recording's own rate is not used.
  double frame_rate_hz = 15.0;
  /// Parity fragments as the edge's --fec on: protocol::parity_for under the loss the node reports.
  bool fec = true;
  protocol::FecPolicyConfig fec_policy;
  /// Between CameraInfo sends until acknowledged (the edge's 250 ms).
  std::int64_t camera_info_period_us = 250'000;
  /// The pacer's rate (the edge's pacer, protocol::VideoPacer, at the edge's highest rate) and its
  /// bucket: a frame of 19 KB leaves over about 6 ms, 4 fragments at most at once. 0: each frame
  /// in one burst, in the call that found it due.
  double pace_kbps = 20'000;
  std::int64_t pace_burst_us = 2'000;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

enum class EmulatedRobotState : std::uint8_t { hello_pending = 0, accepted = 1, refused = 2 };

/// What an emulated robot counted.
struct EmulatedRobotCounters {
  std::uint64_t hellos_sent = 0;
  std::uint64_t telemetry_sent = 0;
  /// Ticks that found the telemetry more than one period late: the schedule starts again from now
  /// rather than sending a burst.
  std::uint64_t telemetry_late = 0;
  std::uint64_t pings_answered = 0;
  std::uint64_t drives = 0;
  /// Drives whose origin_seq was not above the highest seen (duplicates and late ones).
  std::uint64_t drives_out_of_order = 0;
  /// origin_seq numbers skipped between consecutive drives (lost or still to come).
  std::uint64_t drive_seq_gaps = 0;
  /// Hello answers by result (index: protocol::HelloResult).
  std::array<std::uint64_t, 4> hello_results{};
  /// Messages a robot does not expect (counted and dropped).
  std::uint64_t ignored = 0;
  /// The camera stream: CameraInfo sends and acknowledgements, frames and their fragments, frame
  /// ticks found more than a period late (one frame goes, the schedule starts again from now),
  /// CameraFeedback reports taken.
  std::uint64_t camera_infos_sent = 0, camera_info_acks = 0;
  std::uint64_t frames_sent = 0, fragments_sent = 0, parity_fragments_sent = 0, frames_late = 0;
  std::uint64_t camera_feedback = 0;
  /// Paced: frames replaced in the pacer before their first fragment left (a frame rate beyond what
  /// the pace carries; the newest frame wins, as at the edge). Their fragments count as sent above.
  std::uint64_t frames_replaced = 0;
};

/// One frame stream() handed over.
struct StreamedFrame {
  std::uint32_t frame_id = 0;
  std::size_t recorded_index = 0;  ///< which frame of the recording
  protocol::FragmentsSent fragments;
};

class EmulatedRobot {
 public:
  /// Throws std::invalid_argument (config.validate()).
  EmulatedRobot(const EmulatedRobotConfig& config, std::int64_t start_us);

  /// What to send at `now_us`, if anything: a hello while not accepted (every hello_retry_us, also
  /// after a refusal: a full node may have room later), once accepted the CameraInfo while due (with
  /// a recording) and telemetry. One message per call: what is also due goes at the next call.
  std::optional<protocol::Message> tick(std::int64_t now_us);
  /// With a recording, once accepted: the camera stream. When a frame is due at `now_us`, the next
  /// recorded frame's fragments, data then parity, go to the pacer; the fragments whose turn has come
  /// by now_us are handed to send(const protocol::FrameFragment&) (their data valid during the call),
  /// so call it every millisecond or so. Says which frame's last fragment went in this call (with
  /// pace_kbps 0: the frame due, sent whole). The recording loops; frame ids count up from 1.
  template <typename Send>
  std::optional<StreamedFrame> stream(std::int64_t now_us, Send&& send) {
    if (const auto due = frame_due(now_us)) {
      StreamedFrame out{due->frame_id, due->recorded_index, {}};
      const RecordedFrame& frame = config_.frames->frames[due->recorded_index];
      const protocol::FrameInfo info{due->frame_id, now_us, config_.frames->width_px, config_.frames->height_px};
      if (!pacer_) {
        out.fragments = fragmenter_.send(info, frame.jpeg, due->parity, send);
        count_sent(out.fragments);
        return out;
      }
      frame_fragments_.clear();
      out.fragments = fragmenter_.send(info, frame.jpeg, due->parity,
                                       [this](const protocol::FrameFragment& f) { frame_fragments_.push_back(f); });
      count_sent(out.fragments);
      const std::uint64_t replaced = pacer_->counts().frames_replaced;
      pacer_->add_frame(frame_fragments_);  // copies: the views need not outlive this call
      if (pacer_->counts().frames_replaced != replaced && !paced_.empty()) {
        paced_.pop_back();  // the waiting frame, never begun
        ++counters_.frames_replaced;
      }
      paced_.push_back(Paced{out, std::size_t{out.fragments.data} + out.fragments.parity});
    }
    if (!pacer_) return std::nullopt;
    const std::uint64_t before = pacer_->counts().fragments_sent;
    pacer_->release(now_us, send);
    return frames_finished(pacer_->counts().fragments_sent - before);
  }
  /// A verified message from the robot's relay node (`sent_us`: its header's send time). Returns the
  /// answer to send, if any (a Pong to a Ping).
  std::optional<protocol::Message> on_message(const protocol::Message& message, std::int64_t sent_us,
                                              std::int64_t now_us);

  [[nodiscard]] EmulatedRobotState state() const { return state_; }
  /// The last refusal's reason, if the node ever refused.
  [[nodiscard]] std::optional<protocol::HelloResult> last_refusal() const { return last_refusal_; }
  [[nodiscard]] const EmulatedRobotCounters& counters() const { return counters_; }
  [[nodiscard]] std::uint32_t id() const { return config_.robot_id; }
  /// The drive being echoed, if one arrived.
  [[nodiscard]] const std::optional<protocol::Drive>& last_drive() const { return last_drive_; }

 private:
  protocol::Telemetry telemetry(std::int64_t now_us) const;
  struct FrameDue {
    std::uint32_t frame_id;
    std::size_t recorded_index;
    std::uint8_t parity;
  };
  /// The stream's schedule: the frame to send now, if one is due.
  std::optional<FrameDue> frame_due(std::int64_t now_us);
  void count_sent(const protocol::FragmentsSent& sent) {
    counters_.fragments_sent += sent.data;
    counters_.parity_fragments_sent += sent.parity;
  }
  /// `released` more fragments left the pacer: the last frame they finished, if any.
  std::optional<StreamedFrame> frames_finished(std::uint64_t released);

  /// A frame in the pacer and how many of its fragments are still to leave.
  struct Paced {
    StreamedFrame frame;
    std::size_t remaining;
  };

  EmulatedRobotConfig config_;
  EmulatedRobotState state_ = EmulatedRobotState::hello_pending;
  std::optional<protocol::HelloResult> last_refusal_;
  std::int64_t next_hello_us_;
  std::int64_t next_telemetry_us_ = 0;
  std::uint64_t highest_seq_ = 0;
  std::optional<protocol::Drive> last_drive_;
  std::int64_t last_drive_us_ = 0;
  EmulatedRobotCounters counters_;
  std::int64_t frame_period_us_ = 0;
  std::int64_t next_frame_us_ = 0, next_camera_info_us_ = 0;
  bool camera_info_acked_ = false;
  std::uint32_t next_frame_id_ = 1;
  protocol::FecFragmenter fragmenter_;
  protocol::FragmentLossEstimate camera_loss_;
  std::optional<protocol::VideoPacer> pacer_;  // with a recording and pace_kbps > 0
  std::vector<protocol::FrameFragment> frame_fragments_;  // one frame's, on their way to the pacer
  std::deque<Paced> paced_;  // the pacer's frames, in order: at most the one leaving and the next
};

}  // namespace fogbot::sim
