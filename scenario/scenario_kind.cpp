#include "scenario/scenario_kind.hpp"

#include <stdexcept>
#include <string>

namespace fogbot::scenario {

std::string_view to_string(Kind kind) {
  switch (kind) {
    case Kind::static_pickup: return "static";
    case Kind::carrier_pickup: return "carrier";
    case Kind::teleop: return "teleop";
    case Kind::faults: return "faults";
  }
  return "?";
}

Kind parse_kind(std::string_view text) {
  for (auto k : {Kind::static_pickup, Kind::carrier_pickup, Kind::teleop, Kind::faults}) {
    if (text == to_string(k)) return k;
  }
  throw std::invalid_argument("unknown scenario '" + std::string(text) + "' (static, carrier, teleop, faults)");
}

double default_timeout_s(Kind kind) {
  switch (kind) {
    case Kind::static_pickup: return 120;
    case Kind::carrier_pickup: return 180;
    case Kind::teleop: return 90;
    case Kind::faults: return 120;
  }
  return 120;
}

}  // namespace fogbot::scenario
