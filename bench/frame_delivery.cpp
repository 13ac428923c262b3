// fogbot-bench-frames: how many camera frames arrive whole, and how fresh the newest whole frame is,
// when JPEG frames are split into fragments and sent through the netsim impairment model (the same
// model the scenario proxies use) into the server's FrameAssembler. Pure and deterministic: no
// sockets, no clock; a frame's fragments leave together at 15 Hz as fogbot-edge sends them.
//
// For each profile it runs the same packet fates (seed) for a few receiver and sender settings and
// prints JSON: whole-frame rate, the age of the newest whole frame sampled every 10 ms (median, p90,
// p99: what the cloud controller works from) and the longest time without a new whole frame, plus the
// ratio of each setting's whole-frame rate to the baseline's (the shipped defaults of the build
// before this bench: 3 assembler slots, 10 fragments).
//
// Usage: fogbot-bench-frames [seconds (default 600)] [profile ... (default lte lte-bad)]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/percentiles.hpp"
#include "protocol/frame_assembly.hpp"
#include "sim/network/impairment.hpp"

namespace {

using fogbot::protocol::AssemblerConfig;
using fogbot::protocol::FrameAssembler;
using fogbot::protocol::FrameFragment;

struct Setting {
  std::string name;
  std::size_t slots;
  int fragments;
  int parity_groups = 0;  // > 0: modelled XOR parity, one per interleaved group (no assembler)
};

constexpr std::int64_t kFramePeriodUs = 66'667;  // 15 Hz
constexpr std::size_t kFragmentBytes = 1000;
constexpr std::int64_t kSampleUs = 10'000;      // the newest whole frame's age is sampled this often
constexpr std::int64_t kSettleUs = 2'000'000;   // ages are sampled after this

struct Arrival {
  std::int64_t at_us;
  std::uint32_t frame_id;
  std::uint16_t index;
};

/// A frame made whole at arrival_us, captured at capture_us.
struct Whole {
  std::int64_t arrival_us;
  std::int64_t capture_us;
};

/// What the controller would see: the frames used (a whole frame older than one already used is
/// outdated, the newest wins), the newest used frame's age every 10 ms, the longest gap between uses.
nlohmann::json freshness(std::vector<Whole> whole, std::uint32_t frames_sent) {
  std::sort(whole.begin(), whole.end(), [](const Whole& a, const Whole& b) { return a.arrival_us < b.arrival_us; });
  std::vector<double> ages_ms;
  double longest_gap_ms = 0;
  std::int64_t newest_capture_us = -1, last_use_us = 0;
  std::uint64_t used = 0;
  std::size_t next = 0;
  const std::int64_t end_us = static_cast<std::int64_t>(frames_sent) * kFramePeriodUs;
  for (std::int64_t now = 0; now < end_us; now += kSampleUs) {
    for (; next < whole.size() && whole[next].arrival_us <= now; ++next) {
      if (whole[next].capture_us <= newest_capture_us) continue;
      newest_capture_us = whole[next].capture_us;
      ++used;
      longest_gap_ms = std::max(longest_gap_ms, static_cast<double>(whole[next].arrival_us - last_use_us) / 1000.0);
      last_use_us = whole[next].arrival_us;
    }
    if (newest_capture_us >= 0 && now > kSettleUs) ages_ms.push_back(static_cast<double>(now - newest_capture_us) / 1000.0);
  }
  const auto p = fogbot::stats::summarize(ages_ms);
  return {{"frames_sent", frames_sent},
          {"frames_whole", used},
          {"whole_rate", static_cast<double>(used) / frames_sent},
          {"newest_frame_age_ms", {{"median", p.median}, {"p90", p.p90}, {"p99", p.p99}, {"max", p.max}}},
          {"longest_gap_ms", longest_gap_ms}};
}

// A frame with parity: fragment i (data 0..n-1, then parity 0..g-1) is in group i mod g (parity j in
// group j); the frame is whole once every group misses at most one member. No slot limit (8 slots
// never filled up in the measured rows).
nlohmann::json run_parity_model(const fogbot::netsim::Profile& profile, const Setting& setting, double seconds,
                                std::uint64_t seed) {
  fogbot::netsim::Impairment link(profile, seed);
  const auto frames = static_cast<std::uint32_t>(seconds * 1e6 / kFramePeriodUs);
  const int n = setting.fragments, g = setting.parity_groups;
  const auto group_of = [&](int k) { return static_cast<std::size_t>(k < n ? k % g : k - n); };
  std::vector<Whole> whole;
  for (std::uint32_t f = 0; f < frames; ++f) {
    const std::int64_t t = static_cast<std::int64_t>(f) * kFramePeriodUs;
    std::vector<std::pair<std::int64_t, std::size_t>> got;  // (arrival, group) of each surviving fragment
    for (int k = 0; k < n + g; ++k) {
      const auto fate = link.on_send(t, kFragmentBytes);
      if (fate.copies > 0) got.emplace_back(fate.deliver_us[0], group_of(k));
    }
    std::vector<int> missing(static_cast<std::size_t>(g), 0);  // members not arrived yet, per group
    for (int k = 0; k < n + g; ++k) ++missing[group_of(k)];
    std::sort(got.begin(), got.end());
    for (const auto& [at, group] : got) {
      --missing[group];
      if (std::all_of(missing.begin(), missing.end(), [](int m) { return m <= 1; })) {
        whole.push_back({at, t});
        break;
      }
    }
  }
  nlohmann::json out = freshness(std::move(whole), frames);
  out["setting"] = setting.name;
  out["fragments_per_frame"] = n;
  out["parity_groups"] = g;
  return out;
}

nlohmann::json run(const fogbot::netsim::Profile& profile, const Setting& setting, double seconds, std::uint64_t seed) {
  if (setting.parity_groups > 0) return run_parity_model(profile, setting, seconds, seed);
  fogbot::netsim::Impairment link(profile, seed);
  const auto frames = static_cast<std::uint32_t>(seconds * 1e6 / kFramePeriodUs);
  std::vector<Arrival> arrivals;
  for (std::uint32_t f = 0; f < frames; ++f) {
    const std::int64_t t = static_cast<std::int64_t>(f) * kFramePeriodUs;
    for (int k = 0; k < setting.fragments; ++k) {
      const auto fate = link.on_send(t, kFragmentBytes);
      for (int c = 0; c < fate.copies; ++c) arrivals.push_back({fate.deliver_us[static_cast<std::size_t>(c)], f, static_cast<std::uint16_t>(k)});
    }
  }
  std::stable_sort(arrivals.begin(), arrivals.end(), [](const Arrival& a, const Arrival& b) { return a.at_us < b.at_us; });

  AssemblerConfig config;
  config.slots = setting.slots;
  FrameAssembler assembler(config);
  std::vector<std::uint8_t> jpeg(kFragmentBytes * static_cast<std::size_t>(setting.fragments), 0xAB);
  std::vector<Whole> whole;
  for (const Arrival& a : arrivals) {
    const fogbot::protocol::FrameInfo info{a.frame_id, static_cast<std::int64_t>(a.frame_id) * kFramePeriodUs, 640, 480};
    const FrameFragment fragment = fogbot::protocol::make_fragment(info, jpeg, a.index, kFragmentBytes);
    if (assembler.add(fragment, a.at_us) == FrameAssembler::Result::complete) whole.push_back({a.at_us, info.capture_time_us});
  }
  nlohmann::json out = freshness(std::move(whole), frames);
  const auto& s = assembler.stats();
  out["setting"] = setting.name;
  out["slots"] = setting.slots;
  out["fragments_per_frame"] = setting.fragments;
  out["evicted_incomplete"] = s.evicted_incomplete;
  out["outdated_fragments"] = s.outdated;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 600.0;
  std::vector<std::string> profiles;
  for (int i = 2; i < argc; ++i) profiles.emplace_back(argv[i]);
  if (profiles.empty()) profiles = {"lte", "lte-bad"};
  if (!(seconds >= 10)) {
    std::fprintf(stderr, "fogbot-bench-frames: seconds must be >= 10\n");
    return 2;
  }
  const std::vector<Setting> settings = {
      {"baseline: 3 slots, 10 fragments", 3, 10},
      {"8 slots, 10 fragments", 8, 10},
      {"16 slots, 10 fragments", 16, 10},
      {"8 slots, 7 fragments", 8, 7},
      {"8 slots, 5 fragments", 8, 5},
      {"model: 10 fragments, 1 parity", 8, 10, 1},
      {"model: 10 fragments, 2 interleaved parities", 8, 10, 2},
      {"model: 10 fragments, 3 interleaved parities", 8, 10, 3},
      {"model: 7 fragments, 3 interleaved parities", 8, 7, 3},
      {"model: 10 fragments, 4 interleaved parities", 8, 10, 4},
  };
  nlohmann::json out;
  out["bench"] = "frame_delivery";
  out["seconds"] = seconds;
  out["frame_rate_hz"] = 15;
  for (const auto& name : profiles) {
    fogbot::netsim::Profile profile;
    try {
      profile = fogbot::netsim::parse_profile(name);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fogbot-bench-frames: %s\n", e.what());
      return 2;
    }
    nlohmann::json rows = nlohmann::json::array();
    double base = 0;
    for (const auto& setting : settings) {
      nlohmann::json row = run(profile, setting, seconds, 7);
      if (rows.empty()) base = row["whole_rate"].get<double>();
      row["whole_rate_vs_baseline"] = base > 0 ? row["whole_rate"].get<double>() / base : 0.0;
      rows.push_back(row);
    }
    out["profiles"][name] = rows;
  }
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
