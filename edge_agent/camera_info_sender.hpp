#pragma once
// The edge's side of telling the server its camera: after every registration (a first hello, a hello
// after the link was lost, a hello to another relay node) the robot's CameraInfo goes out every
// period until a CameraInfoAck with its revision comes back. Why not with every hello: a hello is
// repeated only until accepted, so an info riding with the accepted one could be lost with nothing
// left to repeat it; why not forever: a robot's camera does not change while it runs. Pure: time is
// an argument, the node sends what due() returns.
#include <cstdint>
#include <optional>

#include "common/camera_model.hpp"
#include "protocol/messages.hpp"

namespace fogbot::edge {

class CameraInfoSender {
 public:
  /// Validates the camera (std::invalid_argument naming the field, as the server's decoder judges
  /// it: RobotCamera::problem() after rounding to the wire's binary32).
  explicit CameraInfoSender(const camera::RobotCamera& camera, std::int64_t period_us = 250'000);

  /// The server accepted a hello: send the info until it is acknowledged, starting now.
  void on_registered(std::int64_t now_us);
  /// The info to send now, if one is due (registered, not acknowledged, a period since the last).
  std::optional<protocol::CameraInfo> due(std::int64_t now_us);
  /// An acknowledgement: true (and no more sending) when it names this info's revision.
  bool on_ack(const protocol::CameraInfoAck& ack);

  [[nodiscard]] bool acknowledged() const { return acknowledged_; }
  [[nodiscard]] std::uint64_t sent() const { return sent_; }
  [[nodiscard]] const protocol::CameraInfo& info() const { return info_; }

 private:
  protocol::CameraInfo info_;
  std::int64_t period_us_;
  bool registered_ = false, acknowledged_ = false;
  std::int64_t next_us_ = 0;
  std::uint64_t sent_ = 0;
};

/// The revision of a camera: a hash (FNV-1a) of its fields as the wire carries them, so that any
/// change gives another revision.
std::uint32_t camera_revision(const camera::RobotCamera& camera);

}  // namespace fogbot::edge
