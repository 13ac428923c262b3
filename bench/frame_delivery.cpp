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

struct Arrival {
  std::int64_t at_us;
  std::uint32_t frame_id;
  std::uint16_t index;
};

// A frame with parity: fragment i (data 0..n-1, then parity 0..g-1) is in group i mod g (parity j in
// group j); the frame is whole once every group misses at most one member. Newest wins, as in the
// assembler; no slot limit (8 slots never filled up in the measured rows).
nlohmann::json run_parity_model(const fogbot::netsim::Profile& profile, const Setting& setting, double seconds,
                                std::uint64_t seed) {
  constexpr std::int64_t kFramePeriodUs = 66'667;
  fogbot::netsim::Impairment link(profile, seed);
  const auto frames = static_cast<std::uint32_t>(seconds * 1e6 / kFramePeriodUs);
  const int n = setting.fragments, g = setting.parity_groups;
  std::vector<std::pair<std::int64_t, std::int64_t>> whole;  // (arrival, capture) of recoverable frames
  for (std::uint32_t f = 0; f < frames; ++f) {
    const std::int64_t t = static_cast<std::int64_t>(f) * kFramePeriodUs;
    std::vector<std::int64_t> at;
    std::vector<int> group;
    for (int k = 0; k < n + g; ++k) {
      const auto fate = link.on_send(t, 1000);
      if (fate.copies > 0) {
        at.push_back(fate.deliver_us[0]);
        group.push_back(k < n ? k % g : k - n);
      }
    }
    std::vector<int> members(static_cast<std::size_t>(g), 0), got(static_cast<std::size_t>(g), 0);
    for (int k = 0; k < n + g; ++k) ++members[static_cast<std::size_t>(k < n ? k % g : k - n)];
    std::vector<std::size_t> order(at.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return at[a] < at[b]; });
    for (std::size_t i : order) {
      ++got[static_cast<std::size_t>(group[i])];
      bool ok = true;
      for (int j = 0; j < g; ++j) ok = ok && got[static_cast<std::size_t>(j)] >= members[static_cast<std::size_t>(j)] - 1;
      if (ok) {
        whole.emplace_back(at[i], t);
        break;
      }
    }
  }
  std::sort(whole.begin(), whole.end());
  std::vector<double> ages_ms;
  double longest_gap_ms = 0;
  std::int64_t newest_capture_us = -1, last_complete_us = 0;
  std::uint64_t used = 0;
  std::size_t next = 0;
  const std::int64_t end_us = static_cast<std::int64_t>(frames) * kFramePeriodUs;
  for (std::int64_t now = 0; now < end_us; now += 10'000) {
    for (; next < whole.size() && whole[next].first <= now; ++next) {
      if (whole[next].second <= newest_capture_us) continue;  // outdated: a newer frame won
      newest_capture_us = whole[next].second;
      ++used;
      longest_gap_ms = std::max(longest_gap_ms, static_cast<double>(whole[next].first - last_complete_us) / 1000.0);
      last_complete_us = whole[next].first;
    }
    if (newest_capture_us >= 0 && now > 2'000'000) ages_ms.push_back(static_cast<double>(now - newest_capture_us) / 1000.0);
  }
  const auto p = fogbot::stats::summarize(ages_ms);
  return {{"setting", setting.name},
          {"fragments_per_frame", n},
          {"parity_groups", g},
          {"frames_sent", frames},
          {"frames_whole", used},
          {"whole_rate", static_cast<double>(used) / frames},
          {"newest_frame_age_ms", {{"median", p.median}, {"p90", p.p90}, {"p99", p.p99}, {"max", p.max}}},
          {"longest_gap_ms", longest_gap_ms}};
}

nlohmann::json run(const fogbot::netsim::Profile& profile, const Setting& setting, double seconds, std::uint64_t seed) {
  if (setting.parity_groups > 0) return run_parity_model(profile, setting, seconds, seed);
  constexpr std::int64_t kFramePeriodUs = 66'667;  // 15 Hz
  constexpr std::size_t kFragmentBytes = 1000;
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
  std::vector<double> ages_ms;
  double longest_gap_ms = 0;
  std::int64_t newest_capture_us = -1, last_complete_us = 0;
  std::size_t next = 0;
  const std::int64_t end_us = static_cast<std::int64_t>(frames) * kFramePeriodUs;
  for (std::int64_t now = 0; now < end_us; now += 10'000) {
    for (; next < arrivals.size() && arrivals[next].at_us <= now; ++next) {
      const Arrival& a = arrivals[next];
      const fogbot::protocol::FrameInfo info{a.frame_id, static_cast<std::int64_t>(a.frame_id) * kFramePeriodUs, 640, 480};
      const FrameFragment fragment = fogbot::protocol::make_fragment(info, jpeg, a.index, kFragmentBytes);
      if (assembler.add(fragment, a.at_us) == FrameAssembler::Result::complete) {
        newest_capture_us = info.capture_time_us;
        longest_gap_ms = std::max(longest_gap_ms, static_cast<double>(a.at_us - last_complete_us) / 1000.0);
        last_complete_us = a.at_us;
      }
    }
    if (newest_capture_us >= 0 && now > 2'000'000) ages_ms.push_back(static_cast<double>(now - newest_capture_us) / 1000.0);
  }
  const auto p = fogbot::stats::summarize(ages_ms);
  const auto& s = assembler.stats();
  return {{"setting", setting.name},
          {"slots", setting.slots},
          {"fragments_per_frame", setting.fragments},
          {"frames_sent", frames},
          {"frames_whole", s.completed},
          {"whole_rate", static_cast<double>(s.completed) / frames},
          {"evicted_incomplete", s.evicted_incomplete},
          {"outdated_fragments", s.outdated},
          {"newest_frame_age_ms", {{"median", p.median}, {"p90", p.p90}, {"p99", p.p99}, {"max", p.max}}},
          {"longest_gap_ms", longest_gap_ms}};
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
