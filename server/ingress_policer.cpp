#include "server/ingress_policer.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "protocol/messages.hpp"

namespace fogbot::server {
namespace {

constexpr auto kStop = static_cast<std::uint8_t>(protocol::MessageType::stop);
constexpr auto kEstop = static_cast<std::uint8_t>(protocol::MessageType::estop);
constexpr auto kFragment = static_cast<std::uint8_t>(protocol::MessageType::frame_fragment);

// The log's own budget: a burst of 5 lines, then one a second.
constexpr BucketRate kLogRate{1, 5};

void check_rate(const BucketRate& rate, const char* name) {
  if (!(std::isfinite(rate.per_s) && rate.per_s > 0 && rate.per_s <= 1e7)) {
    throw std::invalid_argument(std::string("policer ") + name + "_hz must be in (0, 1e7]");
  }
  if (!(std::isfinite(rate.burst) && rate.burst >= 1 && rate.burst <= 1e7)) {
    throw std::invalid_argument(std::string("policer ") + name + "_burst must be in [1, 1e7]");
  }
}

}  // namespace

std::size_t SourceKeyHash::operator()(const SourceKey& key) const noexcept {
  // FNV-1a over the address, the port and the family.
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](std::uint8_t byte) {
    h ^= byte;
    h *= 1099511628211ULL;
  };
  for (const std::uint8_t b : key.address) mix(b);
  mix(static_cast<std::uint8_t>(key.port & 0xFF));
  mix(static_cast<std::uint8_t>(key.port >> 8));
  mix(key.v6 ? 1 : 0);
  return static_cast<std::size_t>(h);
}

const char* to_string(PoliceVerdict verdict) {
  switch (verdict) {
    case PoliceVerdict::pass: return "pass";
    case PoliceVerdict::control_rate: return "control_rate";
    case PoliceVerdict::frames_rate: return "frames_rate";
    case PoliceVerdict::stop_rate: return "stop_rate";
    case PoliceVerdict::newcomers: return "newcomers";
    case PoliceVerdict::table_full: return "table_full";
    case PoliceVerdict::count_: break;
  }
  return "?";
}

void PolicerConfig::validate() const {
  if (!enabled) return;
  if (peers != 0 && (peers < 16 || peers > 1'000'000)) throw std::invalid_argument("policer peers must be in [16, 1000000]");
  check_rate(robot, "robot");
  check_rate(operator_console, "operator");
  check_rate(stranger, "stranger");
  check_rate(frames, "frames");
  check_rate(stop_reserve, "stop");
  check_rate(newcomers, "newcomer");
  if (min_idle_us < 100'000 || min_idle_us > 3'600'000'000LL) {
    throw std::invalid_argument("policer min_idle_ms must be in [100, 3600000]");
  }
}

PolicerConfig parse_policer_config(const std::string& text, PolicerConfig base) {
  PolicerConfig config = base;
  config.enabled = true;
  if (text == "off") {
    config.enabled = false;
    return config;
  }
  if (text == "on") return config;
  if (text.empty()) throw std::invalid_argument("policer: empty (on, off or KEY=VALUE,...)");
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      throw std::invalid_argument("policer: '" + item + "' is not KEY=VALUE (on, off or KEY=VALUE,...)");
    }
    const std::string key = item.substr(0, eq), value_text = item.substr(eq + 1);
    static const std::array<const char*, 14> kKeys{
        "peers",       "robot_hz",       "robot_burst", "operator_hz", "operator_burst", "stranger_hz", "stranger_burst",
        "frames_hz",   "frames_burst",   "stop_hz",     "stop_burst",  "newcomer_hz",    "newcomer_burst", "min_idle_ms"};
    if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end()) {
      throw std::invalid_argument("policer: unknown key '" + key +
                                  "' (peers, robot_hz, robot_burst, operator_hz, operator_burst, stranger_hz, "
                                  "stranger_burst, frames_hz, frames_burst, stop_hz, stop_burst, newcomer_hz, "
                                  "newcomer_burst, min_idle_ms)");
    }
    double value = 0;
    std::size_t used = 0;
    try {
      value = std::stod(value_text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != value_text.size() || !std::isfinite(value)) {
      throw std::invalid_argument("policer: '" + item + "': the value is not a finite number");
    }
    if (key == "peers") {
      if (value != std::floor(value) || value < 0 || value > 1e9) {
        throw std::invalid_argument("policer: '" + item + "': peers must be a whole number");
      }
      config.peers = static_cast<std::size_t>(value);
    } else if (key == "robot_hz") {
      config.robot.per_s = value;
    } else if (key == "robot_burst") {
      config.robot.burst = value;
    } else if (key == "operator_hz") {
      config.operator_console.per_s = value;
    } else if (key == "operator_burst") {
      config.operator_console.burst = value;
    } else if (key == "stranger_hz") {
      config.stranger.per_s = value;
    } else if (key == "stranger_burst") {
      config.stranger.burst = value;
    } else if (key == "frames_hz") {
      config.frames.per_s = value;
    } else if (key == "frames_burst") {
      config.frames.burst = value;
    } else if (key == "stop_hz") {
      config.stop_reserve.per_s = value;
    } else if (key == "stop_burst") {
      config.stop_reserve.burst = value;
    } else if (key == "newcomer_hz") {
      config.newcomers.per_s = value;
    } else if (key == "newcomer_burst") {
      config.newcomers.burst = value;
    } else {  // min_idle_ms
      if (std::abs(value) > 1e12) throw std::invalid_argument("policer: '" + item + "': out of range");
      config.min_idle_us = static_cast<std::int64_t>(value * 1000);
    }
  }
  config.validate();
  return config;
}

IngressPolicer::IngressPolicer(const PolicerConfig& config) : config_(config) {
  config_.validate();
  if (config_.peers == 0) config_.peers = 4096;
  if (!config_.enabled) return;
  entries_.resize(config_.peers);
  free_.reserve(config_.peers);
  for (std::size_t i = config_.peers; i-- > 0;) free_.push_back(static_cast<std::uint32_t>(i));
  index_.reserve(config_.peers);
  newcomers_ = Bucket{config_.newcomers.burst, std::numeric_limits<std::int64_t>::min()};
  log_budget_ = Bucket{kLogRate.burst, std::numeric_limits<std::int64_t>::min()};
}

bool IngressPolicer::take(Bucket& bucket, const BucketRate& rate, std::int64_t now_us) {
  // A bucket first used at an unknown time (min) is full; time going backwards refills nothing.
  if (bucket.at_us == std::numeric_limits<std::int64_t>::min()) {
    bucket.tokens = rate.burst;
  } else if (now_us > bucket.at_us) {
    bucket.tokens = std::min(rate.burst, bucket.tokens + static_cast<double>(now_us - bucket.at_us) * 1e-6 * rate.per_s);
  }
  if (now_us > bucket.at_us) bucket.at_us = now_us;
  if (bucket.tokens < 1) return false;
  bucket.tokens -= 1;
  return true;
}

void IngressPolicer::unlink(std::uint32_t slot) {
  Entry& e = entries_[slot];
  List& list = list_of(e);
  if (e.prev != kNone) entries_[e.prev].next = e.next; else list.head = e.next;
  if (e.next != kNone) entries_[e.next].prev = e.prev; else list.tail = e.prev;
  e.prev = e.next = kNone;
}

void IngressPolicer::push_front(std::uint32_t slot) {
  Entry& e = entries_[slot];
  List& list = list_of(e);
  e.prev = kNone;
  e.next = list.head;
  if (list.head != kNone) entries_[list.head].prev = slot;
  list.head = slot;
  if (list.tail == kNone) list.tail = slot;
}

std::uint32_t IngressPolicer::make_room(std::int64_t now_us) {
  if (!free_.empty()) {
    const std::uint32_t slot = free_.back();
    free_.pop_back();
    return slot;
  }
  std::uint32_t victim = strangers_.tail;
  if (victim != kNone) {
    ++counts_.evicted_unauthenticated;
  } else {
    victim = known_.tail;
    if (victim == kNone || now_us - entries_[victim].last_us < config_.min_idle_us) return kNone;
    ++counts_.evicted_idle;
  }
  unlink(victim);
  index_.erase(entries_[victim].key);
  return victim;
}

bool IngressPolicer::log_allowed(std::int64_t now_us) {
  if (take(log_budget_, kLogRate, now_us)) {
    ++counts_.log_lines;
    return true;
  }
  ++counts_.log_lines_suppressed;
  return false;
}

IngressPolicer::Decision IngressPolicer::admit(const SourceKey& source, std::uint8_t type_byte, std::int64_t now_us) {
  last_passed_ = kNone;
  if (!config_.enabled) {
    ++counts_.passed;
    return {};
  }
  std::uint32_t slot = kNone;
  if (const auto it = index_.find(source); it != index_.end()) {
    slot = it->second;
    unlink(slot);
  } else {
    if (!take(newcomers_, config_.newcomers, now_us)) {
      ++counts_.dropped[static_cast<std::size_t>(PoliceVerdict::newcomers)];
      return {PoliceVerdict::newcomers, false};
    }
    slot = make_room(now_us);
    if (slot == kNone) {
      ++counts_.dropped[static_cast<std::size_t>(PoliceVerdict::table_full)];
      return {PoliceVerdict::table_full, false};
    }
    Entry& fresh = entries_[slot];
    fresh = Entry{};
    fresh.key = source;
    fresh.control = full(config_.stranger, now_us);
    fresh.frames = full(config_.frames, now_us);
    fresh.stop = full(config_.stop_reserve, now_us);
    index_.emplace(source, slot);
  }
  Entry& e = entries_[slot];
  e.last_us = std::max(e.last_us, now_us);
  push_front(slot);
  PoliceVerdict verdict = PoliceVerdict::pass;
  if (type_byte == kFragment) {
    if (!take(e.frames, config_.frames, now_us)) verdict = PoliceVerdict::frames_rate;
  } else if (!take(e.control, control_rate(e.peer), now_us)) {
    const bool stop = type_byte == kStop || type_byte == kEstop;
    verdict = stop ? (take(e.stop, config_.stop_reserve, now_us) ? PoliceVerdict::pass : PoliceVerdict::stop_rate)
                   : PoliceVerdict::control_rate;
  }
  if (verdict == PoliceVerdict::pass) {
    ++counts_.passed;
    last_passed_ = slot;
    return {};
  }
  ++counts_.dropped[static_cast<std::size_t>(verdict)];
  bool log = false;
  if (!e.policed) {
    e.policed = true;
    ++counts_.policed_sources;
    log = log_allowed(now_us);
  }
  return {verdict, log};
}

const BucketRate& IngressPolicer::control_rate(PeerClass peer) const {
  switch (peer) {
    case PeerClass::robot: return config_.robot;
    case PeerClass::operator_console: return config_.operator_console;
    case PeerClass::stranger: break;
  }
  return config_.stranger;
}

void IngressPolicer::authenticated_last(PeerClass peer) {
  if (last_passed_ == kNone || peer == PeerClass::stranger) return;
  const std::uint32_t slot = last_passed_;
  last_passed_ = kNone;
  Entry& e = entries_[slot];
  if (e.peer == peer) return;
  unlink(slot);
  e.peer = peer;
  // The tokens it holds carry over, up to the new class's burst.
  e.control.tokens = std::min(e.control.tokens, control_rate(peer).burst);
  push_front(slot);
}

nlohmann::json IngressPolicer::report() const {
  nlohmann::json dropped = nlohmann::json::object();
  std::uint64_t total = 0;
  for (std::size_t i = 1; i < kPoliceVerdicts; ++i) {
    dropped[to_string(static_cast<PoliceVerdict>(i))] = counts_.dropped[i];
    total += counts_.dropped[i];
  }
  if (!config_.enabled) return {{"enabled", false}, {"passed", counts_.passed}};
  return {{"enabled", true},
          {"passed", counts_.passed},
          {"dropped", total},
          {"dropped_by_reason", dropped},
          {"policed_sources", counts_.policed_sources},
          {"tracked_sources", index_.size()},
          {"table_size", config_.peers},
          {"evicted", {{"unauthenticated", counts_.evicted_unauthenticated}, {"idle", counts_.evicted_idle}}},
          {"log_lines", counts_.log_lines},
          {"log_lines_suppressed", counts_.log_lines_suppressed},
          {"rates",
           {{"robot_hz", config_.robot.per_s},
            {"robot_burst", config_.robot.burst},
            {"operator_hz", config_.operator_console.per_s},
            {"operator_burst", config_.operator_console.burst},
            {"stranger_hz", config_.stranger.per_s},
            {"stranger_burst", config_.stranger.burst},
            {"frames_hz", config_.frames.per_s},
            {"frames_burst", config_.frames.burst},
            {"stop_hz", config_.stop_reserve.per_s},
            {"stop_burst", config_.stop_reserve.burst},
            {"newcomer_hz", config_.newcomers.per_s},
            {"newcomer_burst", config_.newcomers.burst}}}};
}

}  // namespace fogbot::server
