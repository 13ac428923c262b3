#pragma once
// The interface between the edge agent and the robot's low-level controller (the balancer). Two
// backends implement it: SimBalancer (the ODE simulation in-process) and UdpBalancer (a documented UDP
// link to a separate low-level controller: real hardware's own computer, or `fogbot-sim --serve`).
// The edge decides what the robot may do; the balancer only balances and follows set-points.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "edge_agent/core/types.hpp"
#include "protocol/messages.hpp"

namespace fogbot::edge {

/// Arm requests, numbered as protocol::ArmActionKind (0: none).
enum class ArmRequest : std::uint8_t { none = 0, grasp = 1, release = 2, clap = 3, disco = 4 };

/// The request of an arm message (an edge::ArmRequest never has a value the wire cannot carry).
constexpr ArmRequest arm_request_of(protocol::ArmActionKind action) {
  switch (action) {
    case protocol::ArmActionKind::grasp: return ArmRequest::grasp;
    case protocol::ArmActionKind::release: return ArmRequest::release;
    case protocol::ArmActionKind::clap: return ArmRequest::clap;
    case protocol::ArmActionKind::disco: return ArmRequest::disco;
  }
  return ArmRequest::none;
}

/// The request as the balancer link carries it (none: no action).
constexpr std::optional<protocol::ArmActionKind> to_wire(ArmRequest request) {
  switch (request) {
    case ArmRequest::none: return std::nullopt;
    case ArmRequest::grasp: return protocol::ArmActionKind::grasp;
    case ArmRequest::release: return protocol::ArmActionKind::release;
    case ArmRequest::clap: return protocol::ArmActionKind::clap;
    case ArmRequest::disco: return protocol::ArmActionKind::disco;
  }
  return std::nullopt;
}

struct BalancerSetpoint {
  Setpoint setpoint;
  ArmRequest arm = ArmRequest::none;
  std::uint32_t arm_seq = 0;  // a new value starts the request once
};

/// What the robot reports about itself (its sensors and controller, not a simulator's truth).
struct RobotReport {
  std::int64_t time_us = 0;
  double linear_mps = 0, yaw_rate_radps = 0, height_m = 0, lean_rad = 0, pitch_rad = 0;
  double odom_x_m = 0, odom_y_m = 0, odom_heading_rad = 0;
  bool fell = false;
  protocol::ArmPhase arm_phase = protocol::ArmPhase::idle;
  bool box_grasped = false;
};

/// A JPEG camera frame with its capture time on the edge's clock.
struct CameraImage {
  std::int64_t capture_us = 0;
  int width_px = 0, height_px = 0;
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
  /// Facts only a simulation knows (falls, box held clear), for the edge's --report; {} for hardware.
  [[nodiscard]] virtual nlohmann::json truth() const { return nlohmann::json::object(); }
  /// Whether the backend is connected (the UDP link hears its controller).
  [[nodiscard]] virtual bool connected() const { return true; }
};

}  // namespace fogbot::edge
