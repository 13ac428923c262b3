#pragma once
// Driving from Foxglove's Teleop panel, which publishes geometry_msgs/Twist as JSON
// ({"linear": {"x": ...}, "angular": {"z": ...}}) at its publish rate while a button is held. A
// twist is held like a key press: for a hold time after it arrived, so that the panel's repeats
// drive continuously and silence ends the drive (the CommandSender then sends its stop, as when a
// key is released). A zero twist (the panel's stop button, or "stop on release") ends it at once.
// linear.x is the forward speed in m/s and angular.z the yaw rate in rad/s, each clamped to the
// keyboard's full speed; the other components are ignored. Pure: time is an argument.
#include <cstdint>
#include <optional>
#include <string_view>

#include "console/core/commands.hpp"

namespace fogbot::console {

struct RemoteTeleopConfig {
  std::int64_t hold_us = 300'000;   // a panel publishing at 10 Hz survives two late messages
  double max_linear_mps = 0.45;     // the keyboard's full speed
  double max_yaw_rate_radps = 1.5;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// The two components of a twist that drive the robot.
struct Twist {
  double linear_x_mps = 0;
  double angular_z_radps = 0;
};

/// A geometry_msgs/Twist in JSON. nullopt when the text is not a JSON object, when "linear" or
/// "angular" is there but not an object, or when x or z is there but not a finite number. Missing
/// parts count as 0.
std::optional<Twist> parse_twist_json(std::string_view json);

enum class TwistResult : std::uint8_t { held, released, rejected };

class RemoteTeleop {
 public:
  /// Validates the configuration.
  explicit RemoteTeleop(RemoteTeleopConfig config = {});

  /// A twist's JSON arrived at now_us: held until now_us + hold_us (released at once when zero;
  /// rejected, and counted, when it does not parse).
  TwistResult on_twist(std::string_view json, std::int64_t now_us);
  /// The drive a twist holds at now_us (nullopt: none).
  [[nodiscard]] std::optional<DriveSetpoint> drive(std::int64_t now_us) const;
  /// Forgets the held twist.
  void clear() { held_.reset(); }

  [[nodiscard]] std::uint64_t received() const { return received_; }
  [[nodiscard]] std::uint64_t rejected() const { return rejected_; }

 private:
  RemoteTeleopConfig config_;
  std::optional<DriveSetpoint> held_;
  std::int64_t held_until_us_ = 0;
  std::uint64_t received_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace fogbot::console
