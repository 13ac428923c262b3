#include "common/relay_rotation.hpp"

#include <stdexcept>

namespace fogbot {

const char* to_string(RelayMoveCause cause) {
  switch (cause) {
    case RelayMoveCause::silence: return "silence";
    case RelayMoveCause::refusal: return "refusal";
  }
  return "unknown";
}

void RelayRotationConfig::validate() const {
  if (nodes == 0) throw std::invalid_argument("relay rotation: the node list is empty");
  if (silence_us <= 0) throw std::invalid_argument("relay rotation: silence_us must be positive");
  if (refusal_wait_us <= 0) throw std::invalid_argument("relay rotation: refusal_wait_us must be positive");
}

RelayRotation::RelayRotation(const RelayRotationConfig& config, std::int64_t now_us)
    : config_(config), last_heard_us_(now_us) {
  config_.validate();
}

void RelayRotation::on_heard(std::int64_t now_us) { last_heard_us_ = now_us; }

void RelayRotation::on_hello_result(bool accepted, std::int64_t now_us) {
  if (accepted) {
    refused_at_us_.reset();
  } else if (!refused_at_us_) {
    refused_at_us_ = now_us;
  }
}

std::optional<std::size_t> RelayRotation::tick(std::int64_t now_us) {
  if (config_.nodes == 1) return std::nullopt;
  // The same comparison as protocol::SessionKeeper's silence, so that both see one silence at one tick.
  const bool silent = now_us - last_heard_us_ > config_.silence_us;
  const bool refused = refused_at_us_ && now_us - *refused_at_us_ >= config_.refusal_wait_us;
  if (!silent && !refused) return std::nullopt;
  last_cause_ = silent ? RelayMoveCause::silence : RelayMoveCause::refusal;
  current_ = (current_ + 1) % config_.nodes;
  ++moves_;
  last_heard_us_ = now_us;  // the new node has a whole silence to answer
  refused_at_us_.reset();
  return current_;
}

}  // namespace fogbot
