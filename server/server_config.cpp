#include "server/server_config.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace fogbot::server {

ibvs::PickupConfig default_pickup() {
  ibvs::PickupConfig c;
  c.target_size_px = 600.0 * 0.16 / 0.45;
  c.tolerance_size_px = 0.04 * c.target_size_px;
  // While the arms reach and close, the balancing robot shifts by a few centimetres to carry their
  // weight (docs/sim.md: within 4 cm), which changes the tag's size by up to 19 px at 0.45 m, and
  // commands still in flight over a delayed link move it a little further. A box moved by a person
  // moves much further (a 0.5 m dodge takes the tag out of the image, and the grasp then closes on
  // nothing, which the arms report as a failed grasp): judge "box moved" at 6 tolerances, not 2.
  c.box_moved_factor = 6;
  return c;
}

RelayConfig relay_config(const ServerConfig& config) {
  RelayConfig relay;
  relay.max_sessions = config.max_sessions;
  relay.session_timeout_us = config.session_timeout_us;
  relay.ping_period_us = config.ping_period_us;
  relay.pickup.controller = config.pickup;
  relay.pickup.camera = config.camera;
  relay.pickup.pickup_ttl_ms = config.pickup_ttl_ms;
  relay.pickup.stop_copies = config.stop_copies;
  relay.cluster = config.cluster.has_value();
  return relay;
}

PolicerConfig policer_config(const ServerConfig& config) {
  PolicerConfig policer = config.policer;
  if (policer.peers == 0) policer.peers = std::max<std::size_t>(4096, 2 * config.max_sessions);
  return policer;
}

void validate(const ServerConfig& config) {
  relay_config(config).validate();
  config.detector.validate();
  if (!(config.view_rate_hz > 0 && config.view_rate_hz <= 30)) throw std::invalid_argument("view_rate_hz must be in (0, 30]");
  if (config.cluster) config.cluster->validate();
  config.offload.validate();
  policer_config(config).validate();
  if (config.policer.enabled && config.policer.peers != 0 && config.policer.peers < config.max_sessions) {
    throw std::invalid_argument("policer peers (" + std::to_string(config.policer.peers) +
                                ") must be at least --max-sessions (" + std::to_string(config.max_sessions) +
                                "): every session's source needs a bucket");
  }
  if (config.offload.mode != detect::OffloadMode::never && !config.cluster) {
    throw std::invalid_argument("--detect-offload needs --cluster: detection workers serve relay nodes of a fleet");
  }
}

}  // namespace fogbot::server
