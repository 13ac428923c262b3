#include "console/core/remote_teleop.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace fogbot::console {
namespace {

// The component `key` of the object `parent[part]`: 0 when either is missing, nullopt when present
// but of the wrong type or not finite.
std::optional<double> component(const nlohmann::json& parent, const char* part, const char* key) {
  const auto it = parent.find(part);
  if (it == parent.end()) return 0.0;
  if (!it->is_object()) return std::nullopt;
  const auto value = it->find(key);
  if (value == it->end()) return 0.0;
  if (!value->is_number()) return std::nullopt;
  const double v = value->get<double>();
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

void RemoteTeleopConfig::validate() const {
  if (hold_us <= 0) throw std::invalid_argument("RemoteTeleopConfig: hold_us must be positive");
  if (!(max_linear_mps > 0) || !std::isfinite(max_linear_mps)) {
    throw std::invalid_argument("RemoteTeleopConfig: max_linear_mps must be positive");
  }
  if (!(max_yaw_rate_radps > 0) || !std::isfinite(max_yaw_rate_radps)) {
    throw std::invalid_argument("RemoteTeleopConfig: max_yaw_rate_radps must be positive");
  }
}

std::optional<Twist> parse_twist_json(std::string_view text) {
  const auto json = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (json.is_discarded() || !json.is_object()) return std::nullopt;
  const auto linear = component(json, "linear", "x");
  const auto angular = component(json, "angular", "z");
  if (!linear || !angular) return std::nullopt;
  return Twist{*linear, *angular};
}

RemoteTeleop::RemoteTeleop(RemoteTeleopConfig config) : config_(config) { config_.validate(); }

TwistResult RemoteTeleop::on_twist(std::string_view json, std::int64_t now_us) {
  const auto twist = parse_twist_json(json);
  if (!twist) {
    ++rejected_;
    return TwistResult::rejected;
  }
  ++received_;
  if (twist->linear_x_mps == 0 && twist->angular_z_radps == 0) {
    held_.reset();
    return TwistResult::released;
  }
  held_ = DriveSetpoint{std::clamp(twist->linear_x_mps, -config_.max_linear_mps, config_.max_linear_mps),
                        std::clamp(twist->angular_z_radps, -config_.max_yaw_rate_radps, config_.max_yaw_rate_radps),
                        0.0};
  held_until_us_ = now_us + config_.hold_us;
  return TwistResult::held;
}

std::optional<DriveSetpoint> RemoteTeleop::drive(std::int64_t now_us) const {
  if (!held_ || now_us >= held_until_us_) return std::nullopt;
  return held_;
}

}  // namespace fogbot::console
