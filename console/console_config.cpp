#include "console/console_config.hpp"

#include <cmath>
#include <stdexcept>

namespace fogbot::console {

void ConsoleConfig::validate() const {
  if (key.role != protocol::PeerRole::operator_console) {
    throw std::invalid_argument("the key file is not an operator key (fogbot-keygen --role operator)");
  }
  if (robot_id == 0) throw std::invalid_argument("--robot ID is required");
  if (ttl_ms == 0) throw std::invalid_argument("--ttl-ms must be positive");
  if (draw_period_us <= 0) throw std::invalid_argument("draw_period_us must be positive");
  if (!(duration_s >= 0) || !std::isfinite(duration_s)) throw std::invalid_argument("--duration-s must be >= 0");
  if (!(record_max_mb > 0) || !std::isfinite(record_max_mb)) {
    throw std::invalid_argument("--record-max-mb must be positive");
  }
  if (headless && !script && duration_s == 0 && !observe) {
    throw std::invalid_argument("--headless needs --script or --duration-s (or --observe)");
  }
  if (observe && script) throw std::invalid_argument("--observe drives nothing: it takes no --script");
  if (observe && !joystick_path.empty()) throw std::invalid_argument("--observe drives nothing: it takes no --joystick");
  if (foxglove && foxglove->teleop) {
    if (observe) throw std::invalid_argument("--observe drives nothing: it takes no --foxglove-teleop");
    foxglove->remote.validate();
  }
  script_run.validate();
  keyboard.validate();
  joystick.validate();
  sender.validate();
  link.validate();
  session.validate();
}

}  // namespace fogbot::console
