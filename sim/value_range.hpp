// The range check of every configuration in sim/: finite and within closed bounds.
#pragma once

#include <cmath>

namespace fogbot::sim {

/// True when v is finite and lo <= v <= hi.
inline bool in_range(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

}  // namespace fogbot::sim
