#include "common/percentiles_json.hpp"

#include <string>

namespace fogbot::stats {
namespace {

std::string_view name_of(Stat s) {
  switch (s) {
    case Stat::min: return "min";
    case Stat::median: return "median";
    case Stat::p90: return "p90";
    case Stat::p95: return "p95";
    case Stat::p99: return "p99";
    case Stat::max: return "max";
  }
  return "unknown";
}

double value_of(const Percentiles& p, Stat s) {
  switch (s) {
    case Stat::min: return p.min;
    case Stat::median: return p.median;
    case Stat::p90: return p.p90;
    case Stat::p95: return p.p95;
    case Stat::p99: return p.p99;
    case Stat::max: return p.max;
  }
  return 0;
}

}  // namespace

nlohmann::json to_json(const Percentiles& p, std::initializer_list<Stat> stats, std::string_view suffix) {
  nlohmann::json j = {{"count", p.count}};
  if (p.count == 0) return j;
  for (const Stat s : stats) j[std::string(name_of(s)).append(suffix)] = value_of(p, s);
  return j;
}

}  // namespace fogbot::stats
