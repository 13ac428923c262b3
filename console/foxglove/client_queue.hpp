#pragma once
// What waits to be written to one Foxglove client, bounded in frames and bytes, with the drop
// policy that keeps a slow client from holding anything up: camera images go first (a newer image
// replaces the oldest queued one beyond a few, and images are shed before anything else), then the
// oldest telemetry-class frame; the control frames of the connection (serverInfo, advertise) are
// never dropped, and there are only two of them. The frame being written stays put until its write
// ends. Pure: the adapter takes frames to write and says when a write ended.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "console/foxglove/ws_protocol.hpp"

namespace fogbot::console {

/// Which frames are shed first when a client falls behind.
enum class FrameLane : std::uint8_t { control, telemetry, image };

/// One WebSocket message to send: a JSON text frame (payload only), or a binary Message Data frame
/// (the 13-byte header, then the payload). Payloads are shared between the clients that get them.
struct OutgoingFrame {
  FrameLane lane = FrameLane::telemetry;
  bool text = false;
  MessageDataHeader header{};  // binary frames only
  std::shared_ptr<const std::string> payload;
  [[nodiscard]] std::size_t bytes() const { return (text ? 0 : header.size()) + (payload ? payload->size() : 0); }
};

struct ClientQueueConfig {
  std::size_t max_frames = 256;
  std::size_t max_bytes = 4 * 1024 * 1024;  // about 100 camera frames of the 160 px view
  std::size_t max_images = 2;               // queued images; a newer one replaces the oldest
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

class ClientQueue {
 public:
  /// Validates the configuration.
  explicit ClientQueue(ClientQueueConfig config = {});

  /// Queues a frame, dropping by the policy above; false when the frame itself was dropped.
  bool push(OutgoingFrame frame);
  /// The next frame to write (a copy: it shares the payload), marked as being written; nullopt
  /// when a write is under way or nothing waits.
  std::optional<OutgoingFrame> begin_write(std::int64_t now_us);
  /// The write begun last has ended (sent or failed): its frame leaves the queue.
  void end_write();

  [[nodiscard]] bool writing() const { return writing_; }
  /// When the write under way began (meaningful while writing()).
  [[nodiscard]] std::int64_t write_started_us() const { return write_started_us_; }
  [[nodiscard]] std::size_t frames() const { return frames_.size(); }
  [[nodiscard]] std::size_t bytes() const { return bytes_; }
  [[nodiscard]] std::uint64_t images_dropped() const { return images_dropped_; }
  [[nodiscard]] std::uint64_t telemetry_dropped() const { return telemetry_dropped_; }
  [[nodiscard]] std::uint64_t written() const { return written_; }

 private:
  // Drops the oldest frame of `lane` that is not being written; false when there is none.
  bool drop_oldest(FrameLane lane);
  [[nodiscard]] bool over_bound(std::size_t extra_bytes) const;

  ClientQueueConfig config_;
  std::deque<OutgoingFrame> frames_;
  std::size_t bytes_ = 0;
  std::size_t images_ = 0;
  bool writing_ = false;  // frames_.front() is being written
  std::int64_t write_started_us_ = 0;
  std::uint64_t images_dropped_ = 0;
  std::uint64_t telemetry_dropped_ = 0;
  std::uint64_t written_ = 0;
};

}  // namespace fogbot::console
