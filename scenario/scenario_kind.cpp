#include "scenario/scenario_kind.hpp"

#include <stdexcept>
#include <string>

namespace fogbot::scenario {

std::string_view to_string(Kind kind) {
  switch (kind) {
    case Kind::static_pickup: return "static";
    case Kind::turned_pickup: return "turned";
    case Kind::anywhere_pickup: return "anywhere";
    case Kind::carrier_pickup: return "carrier";
    case Kind::teleop: return "teleop";
    case Kind::faults: return "faults";
    case Kind::failover: return "failover";
  }
  return "?";
}

Kind parse_kind(std::string_view text) {
  for (auto k : {Kind::static_pickup, Kind::turned_pickup, Kind::anywhere_pickup, Kind::carrier_pickup, Kind::teleop, Kind::faults,
                 Kind::failover}) {
    if (text == to_string(k)) return k;
  }
  throw std::invalid_argument("unknown scenario '" + std::string(text) +
                              "' (static, turned, anywhere, carrier, teleop, faults, failover)");
}

double default_timeout_s(Kind kind) {
  switch (kind) {
    case Kind::static_pickup: return 120;
    case Kind::turned_pickup: return 150;  // the scan's turn comes first
    case Kind::anywhere_pickup: return 150;  // a scan, and up to 5 m to cover
    case Kind::carrier_pickup: return 180;
    case Kind::teleop: return 90;
    case Kind::faults: return 120;
    case Kind::failover: return 120;
  }
  return 120;
}

std::string_view to_string(FailoverVariant variant) {
  switch (variant) {
    case FailoverVariant::drive: return "drive";
    case FailoverVariant::pickup: return "pickup";
    case FailoverVariant::partition: return "partition";
  }
  return "?";
}

FailoverVariant parse_failover_variant(std::string_view text) {
  for (auto v : kFailoverVariants) {
    if (text == to_string(v)) return v;
  }
  throw std::invalid_argument("unknown failover variant '" + std::string(text) + "' (drive, pickup, partition)");
}

FailoverVariant failover_variant_of_trial(int index) {
  return kFailoverVariants[static_cast<std::size_t>(index < 0 ? 0 : index) % std::size(kFailoverVariants)];
}

}  // namespace fogbot::scenario
