#pragma once
// The interface between the edge agent and the robot's low-level controller (the balancer). Three
// backends implement it: SimBalancer (the ODE simulation in-process), UdpBalancer (a documented UDP
// link to a separate low-level controller: real hardware's own computer, or `fogbot-sim --serve`) and
// SerialBalancer (a UART or USB serial line to the robot's microcontroller, or
// `fogbot-serial-emulator`; docs/balancer_link.md).
// The edge decides what the robot may do; the balancer only balances and follows set-points.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "edge_agent/core/types.hpp"
#include "edge_agent/robot_report.hpp"

namespace fogbot::edge {

/// What the edge asks of the balancer every tick.
struct BalancerSetpoint {
  Setpoint setpoint;
  ArmCommand arm;  // a new arm.seq starts arm.request once
};

/// A JPEG camera frame with its capture time on the edge's clock.
struct CameraImage {
  std::int64_t capture_us = 0;
  int width_px = 0, height_px = 0;
  int jpeg_quality = 0;  // what it was encoded at (0: not known)
  std::vector<std::uint8_t> jpeg;
};

struct HeightRange {
  double min_m = 0, max_m = 0, start_m = 0;
};

class Balancer {
 public:
  virtual ~Balancer() = default;
  /// The body height range the robot can do, for the command unit's height limits.
  [[nodiscard]] virtual HeightRange height_range() const = 0;
  /// Called every edge tick with the ramped set-point; the backend advances to now_us.
  virtual void command(const BalancerSetpoint& setpoint, std::int64_t now_us) = 0;
  /// The newest report, if one arrived.
  [[nodiscard]] virtual std::optional<RobotReport> report() const = 0;
  /// A camera frame captured since the last call, if any.
  virtual std::optional<CameraImage> take_frame() = 0;
  /// The JPEG quality of the frames from now on (the stream's rate adaptation); ignored by a
  /// backend whose frames are not its own to encode.
  virtual void set_jpeg_quality(int /*quality*/) {}
  /// Facts only a simulation knows (falls, how long the box was held clear), for the edge's
  /// --report and trace, where a scenario judges them; {} for hardware. Times in it are on the edge's
  /// run clock: seconds since the first command() (the edge's first tick).
  [[nodiscard]] virtual nlohmann::json truth() const { return nlohmann::json::object(); }
  /// Whether the backend is connected (its link hears a controller that follows the commands). The
  /// edge treats a backend that goes from connected to not as a lost link: the robot's set-point
  /// ramps down, and only commands sent after it returns move it again.
  [[nodiscard]] virtual bool connected() const { return true; }
  /// The link's state and counters for the edge's --report ({} for a backend without a link).
  [[nodiscard]] virtual nlohmann::json link_report() const { return nlohmann::json::object(); }
};

}  // namespace fogbot::edge
