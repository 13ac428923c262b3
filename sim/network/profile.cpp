#include "sim/network/profile.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace fogbot::netsim {
namespace {

constexpr double kMaxDelayMs = 3'600'000.0;  // one hour: keeps every time far from int64 overflow
constexpr double kMinRateKbps = 1.0;
constexpr double kMaxRateKbps = 1e8;  // 100 Gbit/s
constexpr std::size_t kMaxQueuePackets = 1'000'000;

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("netsim profile: " + message);
}

void check_non_negative(double value, std::string_view name, double max) {
  require(std::isfinite(value), std::string(name) + " must be a finite number");
  require(value >= 0.0, std::string(name) + " must be >= 0, got " + std::to_string(value));
  require(value <= max, std::string(name) + " must be <= " + std::to_string(max) + ", got " +
                            std::to_string(value));
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

bool ends_with_unit(std::string_view& number, std::string_view unit) {
  if (number.size() > unit.size() && number.ends_with(unit)) {
    number.remove_suffix(unit.size());
    return true;
  }
  return false;
}

double parse_number(std::string_view key, std::string_view text) {
  double value = 0;
  const auto* begin = text.data();
  const auto* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || text.empty()) {
    throw std::invalid_argument("netsim profile: bad number '" + std::string(text) + "' for " +
                                std::string(key));
  }
  return value;
}

// A duration in ms; accepts "40", "40ms", "40000us", "0.04s".
double parse_ms(std::string_view key, std::string_view text) {
  if (ends_with_unit(text, "ms")) return parse_number(key, text);
  if (ends_with_unit(text, "us")) return parse_number(key, text) / 1000.0;
  if (ends_with_unit(text, "s")) return parse_number(key, text) * 1000.0;
  return parse_number(key, text);
}

double parse_pct(std::string_view key, std::string_view text) {
  ends_with_unit(text, "%");
  return parse_number(key, text);
}

// A rate in kbit/s; accepts "800", "800kbps", "800kbit", "2mbit", "2mbps", "64000bps".
double parse_kbps(std::string_view key, std::string_view text) {
  if (ends_with_unit(text, "kbps") || ends_with_unit(text, "kbit")) return parse_number(key, text);
  if (ends_with_unit(text, "mbps") || ends_with_unit(text, "mbit")) {
    return parse_number(key, text) * 1000.0;
  }
  if (ends_with_unit(text, "bps") || ends_with_unit(text, "bit")) {
    return parse_number(key, text) / 1000.0;
  }
  return parse_number(key, text);
}

Distribution parse_distribution(std::string_view text) {
  for (auto d : {Distribution::uniform, Distribution::normal, Distribution::pareto,
                 Distribution::paretonormal}) {
    if (text == to_string(d)) return d;
  }
  throw std::invalid_argument("netsim profile: unknown distribution '" + std::string(text) +
                              "' (uniform, normal, pareto, paretonormal)");
}

std::string format_number(double value) {
  std::array<char, 32> buffer{};
  auto [ptr, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  (void)ec;
  return std::string(buffer.data(), ptr);
}

}  // namespace

std::string_view to_string(Distribution distribution) {
  switch (distribution) {
    case Distribution::uniform: return "uniform";
    case Distribution::normal: return "normal";
    case Distribution::pareto: return "pareto";
    case Distribution::paretonormal: return "paretonormal";
  }
  return "unknown";
}

void validate(const Profile& profile) {
  check_non_negative(profile.delay_ms, "delay_ms", kMaxDelayMs);
  check_non_negative(profile.jitter_ms, "jitter_ms", kMaxDelayMs);
  check_non_negative(profile.loss_pct, "loss_pct", 100.0);
  check_non_negative(profile.loss_correlation_pct, "loss_correlation_pct", 100.0);
  check_non_negative(profile.ge_p_pct, "ge_p_pct", 100.0);
  check_non_negative(profile.ge_r_pct, "ge_r_pct", 100.0);
  check_non_negative(profile.ge_h_pct, "ge_h_pct", 100.0);
  check_non_negative(profile.ge_k_pct, "ge_k_pct", 100.0);
  check_non_negative(profile.duplicate_pct, "duplicate_pct", 100.0);
  check_non_negative(profile.reorder_pct, "reorder_pct", 100.0);
  check_non_negative(profile.rate_kbps, "rate_kbps", kMaxRateKbps);
  switch (profile.distribution) {
    case Distribution::uniform:
    case Distribution::normal:
    case Distribution::pareto:
    case Distribution::paretonormal: break;
    default: require(false, "unknown distribution value");
  }
  require(profile.rate_kbps == 0.0 || profile.rate_kbps >= kMinRateKbps,
          "rate_kbps must be 0 (unlimited) or >= 1 kbit/s");
  require(profile.reorder_pct == 0.0 || profile.delay_ms > 0.0,
          "reordering needs some delay (netem: 'reordering not possible without specifying some "
          "delay')");
  require(!(profile.gilbert_elliott && profile.loss_pct > 0.0),
          "random loss (loss_pct) and Gilbert-Elliott loss are exclusive; set one");
  require(profile.queue_limit_packets >= 1 && profile.queue_limit_packets <= kMaxQueuePackets,
          "queue_limit_packets must be in 1.." + std::to_string(kMaxQueuePackets));
}

std::vector<std::string_view> preset_names() {
  return {"none", "lan", "wifi", "lte", "lte-bad", "satellite-ish"};
}

Profile preset(std::string_view name) {
  Profile p;
  if (name == "none") return p;
  if (name == "lan") {
    p.delay_ms = 0.2;
    p.jitter_ms = 0.1;
    return p;
  }
  if (name == "wifi") {
    // 0.2 % bursty: Gilbert-Elliott with mean bad-state stay 1/r = 2 packets, every one lost;
    // stationary loss p / (p + r) = 0.1002 / 50.1002 = 0.2 %.
    p.delay_ms = 20;
    p.jitter_ms = 10;
    p.gilbert_elliott = true;
    p.ge_p_pct = 0.1002;
    p.ge_r_pct = 50;
    p.ge_h_pct = 100;
    p.ge_k_pct = 0;
    return p;
  }
  if (name == "lte") {
    // 40 to 60 ms: the middle; 1 to 2 % loss: the middle, mildly correlated.
    p.delay_ms = 50;
    p.jitter_ms = 20;
    p.loss_pct = 1.5;
    p.loss_correlation_pct = 25;
    return p;
  }
  if (name == "lte-bad") {
    // 10 % in bursts: p / (p + r) = (10/3) / (10/3 + 30) = 10 %, mean burst 1/r = 3.3 packets.
    p.delay_ms = 150;
    p.jitter_ms = 60;
    p.gilbert_elliott = true;
    p.ge_p_pct = 10.0 / 3.0;
    p.ge_r_pct = 30;
    p.ge_h_pct = 100;
    p.ge_k_pct = 0;
    p.reorder_pct = 2;
    return p;
  }
  if (name == "satellite-ish") {
    p.delay_ms = 600;
    p.jitter_ms = 50;
    p.loss_pct = 0.2;
    return p;
  }
  std::string known;
  for (auto n : preset_names()) {
    if (!known.empty()) known += ", ";
    known += n;
  }
  throw std::invalid_argument("netsim: unknown profile '" + std::string(name) + "' (known: " + known +
                              ", or key=value,...)");
}

Profile parse_profile(std::string_view spec) {
  spec = trim(spec);
  require(!spec.empty(), "empty profile spec");
  Profile p;
  bool first = true;
  while (!spec.empty()) {
    auto comma = spec.find(',');
    std::string_view item = trim(spec.substr(0, comma));
    spec = comma == std::string_view::npos ? std::string_view{} : spec.substr(comma + 1);
    require(!item.empty(), "empty item in profile spec");
    auto eq = item.find('=');
    if (eq == std::string_view::npos) {
      require(first, "a preset name ('" + std::string(item) + "') may only come first");
      p = preset(item);
      first = false;
      continue;
    }
    first = false;
    std::string_view key = trim(item.substr(0, eq));
    std::string_view value = trim(item.substr(eq + 1));
    if (key == "delay") {
      p.delay_ms = parse_ms(key, value);
    } else if (key == "jitter") {
      p.jitter_ms = parse_ms(key, value);
    } else if (key == "distribution") {
      p.distribution = parse_distribution(value);
    } else if (key == "loss") {
      p.loss_pct = parse_pct(key, value);
      p.gilbert_elliott = false;
    } else if (key == "loss_correlation") {
      p.loss_correlation_pct = parse_pct(key, value);
    } else if (key == "ge_p" || key == "ge_r" || key == "ge_h" || key == "ge_k") {
      double v = parse_pct(key, value);
      if (!p.gilbert_elliott) {
        p.gilbert_elliott = true;
        p.loss_pct = 0;
        p.loss_correlation_pct = 0;
      }
      if (key == "ge_p") p.ge_p_pct = v;
      if (key == "ge_r") p.ge_r_pct = v;
      if (key == "ge_h") p.ge_h_pct = v;
      if (key == "ge_k") p.ge_k_pct = v;
    } else if (key == "duplicate") {
      p.duplicate_pct = parse_pct(key, value);
    } else if (key == "reorder") {
      p.reorder_pct = parse_pct(key, value);
    } else if (key == "rate") {
      p.rate_kbps = parse_kbps(key, value);
    } else if (key == "queue") {
      double v = parse_number(key, value);
      require(v >= 1 && v <= static_cast<double>(kMaxQueuePackets) && v == std::floor(v),
              "queue must be a whole number of packets in 1.." + std::to_string(kMaxQueuePackets));
      p.queue_limit_packets = static_cast<std::size_t>(v);
    } else {
      throw std::invalid_argument(
          "netsim profile: unknown key '" + std::string(key) +
          "' (delay, jitter, distribution, loss, loss_correlation, ge_p, ge_r, ge_h, ge_k, duplicate, "
          "reorder, rate, queue)");
    }
  }
  validate(p);
  return p;
}

std::string describe(const Profile& p) {
  std::string s = "delay=" + format_number(p.delay_ms) + ",jitter=" + format_number(p.jitter_ms) +
                  ",distribution=" + std::string(to_string(p.distribution));
  if (p.gilbert_elliott) {
    s += ",ge_p=" + format_number(p.ge_p_pct) + ",ge_r=" + format_number(p.ge_r_pct) +
         ",ge_h=" + format_number(p.ge_h_pct) + ",ge_k=" + format_number(p.ge_k_pct);
  } else {
    s += ",loss=" + format_number(p.loss_pct) +
         ",loss_correlation=" + format_number(p.loss_correlation_pct);
  }
  s += ",duplicate=" + format_number(p.duplicate_pct) + ",reorder=" + format_number(p.reorder_pct) +
       ",rate=" + format_number(p.rate_kbps) + ",queue=" + std::to_string(p.queue_limit_packets);
  return s;
}

}  // namespace fogbot::netsim
