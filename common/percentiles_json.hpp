#pragma once
// The JSON form of a Percentiles summary, for the programs' reports. Kept apart from
// percentiles.hpp so that the pure statistics need no JSON library.

#include <cstdint>
#include <initializer_list>
#include <string_view>

#include <nlohmann/json.hpp>

#include "common/percentiles.hpp"

namespace fogbot::stats {

/// One statistic of a Percentiles summary, named in JSON as the field is ("median", "p99", ...).
enum class Stat : std::uint8_t { min, median, p90, p95, p99, max };

/// {"count": n, "<stat><suffix>": value, ...} for the chosen statistics, e.g. suffix "_us" gives
/// "median_us". An empty sample gives {"count": 0} alone, so that a reader cannot mistake "no
/// samples" for a latency of zero.
nlohmann::json to_json(const Percentiles& p, std::initializer_list<Stat> stats, std::string_view suffix = "");

}  // namespace fogbot::stats
