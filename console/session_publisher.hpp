#pragma once
// What the console hands on of its session. Each message it receives or sends becomes the JSON
// record of its session channel (session_channels.hpp), built once and stamped once with the wall
// clock, and goes to every sink that takes that channel: the MCAP recording and the live Foxglove
// view get the same bytes. A camera frame and its annotations share one time, so that Foxglove
// pairs them; each telemetry message gives the robot's pose too; the link statistics go out at most
// once per link period. Nothing is built when no sink takes the channel.
#include <cstdint>
#include <functional>
#include <span>
#include <string_view>
#include <vector>

#include "console/core/commands.hpp"
#include "console/core/half_block.hpp"
#include "console/core/session_sink.hpp"
#include "console/core/view.hpp"
#include "protocol/messages.hpp"

namespace fogbot::console {

/// Nanoseconds since the epoch of the system clock: MCAP's log time and Foxglove's message time.
std::uint64_t wall_clock_ns();

class SessionPublisher {
 public:
  using WallClock = std::function<std::uint64_t()>;

  /// Throws std::invalid_argument for a link period <= 0.
  explicit SessionPublisher(WallClock clock = wall_clock_ns, std::int64_t link_period_us = 200'000);

  /// Adds a sink (not owned: it outlives the publisher's calls). nullptr is ignored.
  void add_sink(SessionSink* sink);

  void telemetry(const protocol::Telemetry& telemetry);  // telemetry and pose
  void pickup(const protocol::PickupStatus& pickup);
  void detections(const protocol::Detections& detections);
  void robot_event(const protocol::Event& event);
  /// One of the console's own event lines (a Log named "console").
  void console_event(std::string_view text);
  /// One command copy as sent.
  void command(const Command& command);
  /// One completed camera frame and the overlays on it, both at one time.
  void camera(std::span<const std::uint8_t> jpeg, int width_px, int height_px, const ImageOverlay& overlay);
  /// The link as the operator sees it, at now_us (monotonic); sent when a link period has passed.
  void link(const LinkView& link, std::int64_t now_us);

 private:
  template <typename Build>
  void emit(SessionChannel channel, std::uint64_t time_ns, Build&& build);

  WallClock clock_;
  std::int64_t link_period_us_;
  std::int64_t next_link_us_ = 0;
  bool link_sent_ = false;
  std::vector<SessionSink*> sinks_;
};

}  // namespace fogbot::console
