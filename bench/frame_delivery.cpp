// fogbot-bench-frames: how many camera frames are usable at the server (whole, or recovered from
// Reed-Solomon parity), and how fresh the newest usable frame is, when JPEG frames are split into
// fragments and sent through the netsim impairment model (the same model the scenario proxies use)
// into the server's FrameAssembler. Pure and deterministic: no sockets, no clock; a frame's fragments
// leave together at 15 Hz as fogbot-edge sends them.
//
// Same packet fates with and without recovery: for every frame the link decides the fates of
// 10 + kMaxParity datagrams in a row; a setting sends the first 10 + m of them (m = 0 without
// recovery), so the data fragments meet the same losses and delays in every setting, and parity
// fragments the fates of the datagrams after them. The adaptive setting runs the edge's loop: the
// receiver's FragmentLossMeter is reported every 250 ms back over a second impairment of the same
// profile (reports can be lost and late), the sender's FragmentLossEstimate smooths the loss and the
// mean loss burst, and fec_policy picks each frame's parity.
//
// For each profile and seed it prints JSON: usable share, the age of the newest usable frame sampled
// every 10 ms (median, p90, p99), the longest time without a new usable frame, and the parity bytes
// as a share of the JPEG bytes; then per setting the median, min and max over the seeds.
//
// Usage: fogbot-bench-frames [seconds (default 600)] [seeds (default 5)] [profile ... (default lan wifi lte lte-bad satellite-ish)]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/percentiles.hpp"
#include "protocol/fec_fragmenter.hpp"
#include "protocol/fec_policy.hpp"
#include "protocol/fragment_loss.hpp"
#include "protocol/frame_assembly.hpp"
#include "sim/network/impairment.hpp"

namespace {

using fogbot::protocol::AssemblerConfig;
using fogbot::protocol::FrameAssembler;
using fogbot::protocol::FrameFragment;

struct Setting {
  std::string name;
  std::size_t slots = 8;
  int parity = 0;         // fixed parity per frame
  bool adaptive = false;  // parity from the measured loss (fec_policy defaults)
};

constexpr int kDataFragments = 10;
constexpr int kMaxParity = 16;  // at least FecPolicyConfig::max_parity, and every fixed setting
constexpr std::int64_t kFramePeriodUs = 66'667;  // 15 Hz
constexpr std::size_t kFragmentBytes = 1000;
constexpr std::int64_t kFeedbackPeriodUs = 250'000;  // the server's CameraFeedback period
constexpr std::int64_t kSampleUs = 10'000;       // the newest usable frame's age is sampled this often
constexpr std::int64_t kSettleUs = 2'000'000;    // ages are sampled after this

/// A frame made usable at arrival_us, captured at capture_us.
struct Usable {
  std::int64_t arrival_us;
  std::int64_t capture_us;
};

/// What the controller would see: the frames used (a usable frame older than one already used is
/// outdated, the newest wins), the newest used frame's age every 10 ms, the longest gap between uses.
nlohmann::json freshness(std::vector<Usable> usable, std::uint32_t frames_sent) {
  std::sort(usable.begin(), usable.end(), [](const Usable& a, const Usable& b) { return a.arrival_us < b.arrival_us; });
  std::vector<double> ages_ms;
  double longest_gap_ms = 0;
  std::int64_t newest_capture_us = -1, last_use_us = 0;
  std::uint64_t used = 0;
  std::size_t next = 0;
  const std::int64_t end_us = static_cast<std::int64_t>(frames_sent) * kFramePeriodUs;
  for (std::int64_t now = 0; now < end_us; now += kSampleUs) {
    for (; next < usable.size() && usable[next].arrival_us <= now; ++next) {
      if (usable[next].capture_us <= newest_capture_us) continue;
      newest_capture_us = usable[next].capture_us;
      ++used;
      longest_gap_ms = std::max(longest_gap_ms, static_cast<double>(usable[next].arrival_us - last_use_us) / 1000.0);
      last_use_us = usable[next].arrival_us;
    }
    if (newest_capture_us >= 0 && now > kSettleUs) ages_ms.push_back(static_cast<double>(now - newest_capture_us) / 1000.0);
  }
  const auto p = fogbot::stats::summarize(ages_ms);
  return {{"frames_sent", frames_sent},
          {"frames_usable", used},
          {"usable_share", static_cast<double>(used) / frames_sent},
          {"newest_frame_age_ms", {{"median", p.median}, {"p90", p.p90}, {"p99", p.p99}, {"max", p.max}}},
          {"longest_gap_ms", longest_gap_ms}};
}

struct Arrival {
  std::int64_t at_us;
  std::uint32_t frame_id;
  std::uint16_t index;
  std::uint8_t parity;  // the frame's
  bool operator>(const Arrival& o) const { return at_us > o.at_us; }
};

nlohmann::json run(const fogbot::netsim::Profile& profile, const Setting& setting, double seconds, std::uint64_t seed) {
  fogbot::netsim::Impairment link(profile, seed);
  fogbot::netsim::Impairment back(profile, seed ^ 0x5EEDULL);  // the reports' way back
  const auto frames = static_cast<std::uint32_t>(seconds * 1e6 / kFramePeriodUs);
  AssemblerConfig config;
  config.slots = setting.slots;
  FrameAssembler assembler(config);
  fogbot::protocol::FragmentLossMeter meter;
  fogbot::protocol::FragmentLossEstimate estimate;
  const fogbot::protocol::FecPolicyConfig policy;
  std::vector<std::uint8_t> jpeg(kFragmentBytes * kDataFragments);
  for (std::size_t i = 0; i < jpeg.size(); ++i) jpeg[i] = static_cast<std::uint8_t>(i * 31 + (i >> 7));
  // Every frame has the same bytes, so each parity count's shards are made once; the assembler does
  // not know that and decodes for real (and the bench checks the bytes it gives back).
  std::vector<std::vector<std::uint8_t>> parity_of(kMaxParity + 1);
  fogbot::protocol::FecEncoder encoder;
  for (int m = 1; m <= kMaxParity; ++m) encoder.encode(jpeg, kFragmentBytes, static_cast<std::size_t>(m), parity_of[static_cast<std::size_t>(m)]);

  std::priority_queue<Arrival, std::vector<Arrival>, std::greater<>> arrivals;
  std::deque<std::pair<std::int64_t, fogbot::protocol::CameraFeedback>> reports;  // (arrival at the edge, report)
  std::vector<Usable> usable;
  std::uint64_t data_bytes = 0, parity_bytes = 0, parity_fragments = 0, wrong_bytes = 0;
  std::int64_t next_report_us = kFeedbackPeriodUs;

  const auto fragment_of = [&](const Arrival& a) {
    const fogbot::protocol::FrameInfo info{a.frame_id, static_cast<std::int64_t>(a.frame_id) * kFramePeriodUs, 640, 480};
    if (a.index < kDataFragments) return fogbot::protocol::make_fragment(info, jpeg, a.index, kFragmentBytes, a.parity);
    const auto j = static_cast<std::uint8_t>(a.index - kDataFragments);
    return fogbot::protocol::make_parity_fragment(
        info, static_cast<std::uint32_t>(jpeg.size()), kDataFragments, a.parity, j,
        std::span<const std::uint8_t>(parity_of[a.parity]).subspan(j * kFragmentBytes, kFragmentBytes));
  };
  const auto deliver_until = [&](std::int64_t t) {
    while (!arrivals.empty() && arrivals.top().at_us <= t) {
      const Arrival a = arrivals.top();
      arrivals.pop();
      while (next_report_us <= a.at_us) {  // the server reports on its own tick
        const auto fate = back.on_send(next_report_us, 40);
        if (fate.copies > 0) reports.emplace_back(fate.deliver_us[0], meter.feedback());
        next_report_us += kFeedbackPeriodUs;
      }
      const FrameFragment f = fragment_of(a);
      meter.on_fragment(f);
      if (assembler.add(f, a.at_us) == FrameAssembler::Result::complete) {
        const auto frame = assembler.frame();
        if (!std::equal(jpeg.begin(), jpeg.end(), frame.bytes.begin(), frame.bytes.end())) ++wrong_bytes;
        usable.push_back({a.at_us, frame.info.capture_time_us});
      }
    }
  };

  std::vector<fogbot::netsim::Impairment::Fate> fates;
  for (std::uint32_t id = 0; id < frames; ++id) {
    const std::int64_t t = static_cast<std::int64_t>(id) * kFramePeriodUs;
    deliver_until(t);
    // Reports arrive out of order over a jittery path; the estimate takes them as they come.
    std::sort(reports.begin(), reports.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    while (!reports.empty() && reports.front().first <= t) {
      estimate.on_feedback(reports.front().second);
      reports.pop_front();
    }
    const int m = setting.adaptive ? fogbot::protocol::parity_for(kDataFragments, estimate.loss(), estimate.mean_burst(), policy) : setting.parity;
    // The fates of 10 + kMaxParity datagrams (26 header + 30 fragment fields + 1000 + 32 tag bytes),
    // whatever this setting sends.
    fates.clear();
    for (int k = 0; k < kDataFragments + kMaxParity; ++k) fates.push_back(link.on_send(t, kFragmentBytes + 88));
    for (int k = 0; k < kDataFragments + m; ++k) {
      const auto& fate = fates[static_cast<std::size_t>(k)];
      for (int c = 0; c < fate.copies; ++c) {
        arrivals.push({fate.deliver_us[static_cast<std::size_t>(c)], id, static_cast<std::uint16_t>(k), static_cast<std::uint8_t>(m)});
      }
    }
    data_bytes += jpeg.size();
    parity_bytes += static_cast<std::uint64_t>(m) * kFragmentBytes;
    parity_fragments += static_cast<std::uint64_t>(m);
  }
  deliver_until(INT64_MAX);
  nlohmann::json out = freshness(std::move(usable), frames);
  const auto& s = assembler.stats();
  out["setting"] = setting.name;
  out["recovered"] = s.recovered;
  out["parity_per_frame"] = static_cast<double>(parity_fragments) / frames;
  out["parity_bytes_share"] = static_cast<double>(parity_bytes) / static_cast<double>(data_bytes);
  out["evicted_incomplete"] = s.evicted_incomplete;
  out["wrong_frames"] = wrong_bytes;  // recovered bytes that differ from the sent ones: must be 0
  return out;
}

/// Median, min and max of one field over the seeds' rows.
nlohmann::json spread(const std::vector<nlohmann::json>& rows, const std::string& field, const std::string& sub = "") {
  std::vector<double> v;
  for (const auto& r : rows) v.push_back(sub.empty() ? r[field].get<double>() : r[field][sub].get<double>());
  const auto p = fogbot::stats::summarize(v);
  return {{"median", p.median}, {"min", p.min}, {"max", p.max}};
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 600.0;
  const int seeds = argc > 2 ? std::atoi(argv[2]) : 5;
  std::vector<std::string> profiles;
  for (int i = 3; i < argc; ++i) profiles.emplace_back(argv[i]);
  if (profiles.empty()) profiles = {"lan", "wifi", "lte", "lte-bad", "satellite-ish"};
  if (!(seconds >= 10) || seeds < 1 || seeds > 100) {
    std::fprintf(stderr, "fogbot-bench-frames: seconds must be >= 10 and seeds 1..100\n");
    return 2;
  }
  const std::vector<Setting> settings = {
      {"no recovery, 3 slots", 3, 0, false},
      {"no recovery", 8, 0, false},
      {"fixed parity 2", 8, 2, false},
      {"fixed parity 4", 8, 4, false},
      {"fixed parity 6", 8, 6, false},
      {"fixed parity 12", 8, 12, false},
      {"adaptive parity (fec_policy defaults)", 8, 0, true},
  };
  nlohmann::json out;
  out["bench"] = "frame_delivery";
  out["seconds"] = seconds;
  out["seeds"] = seeds;
  out["frame_rate_hz"] = 15;
  out["data_fragments_per_frame"] = kDataFragments;
  out["fragment_bytes"] = kFragmentBytes;
  for (const auto& name : profiles) {
    fogbot::netsim::Profile profile;
    try {
      profile = fogbot::netsim::parse_profile(name);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fogbot-bench-frames: %s\n", e.what());
      return 2;
    }
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& setting : settings) {
      std::vector<nlohmann::json> per_seed;
      for (int seed = 1; seed <= seeds; ++seed) per_seed.push_back(run(profile, setting, seconds, static_cast<std::uint64_t>(seed)));
      nlohmann::json row{{"setting", setting.name},
                         {"usable_share", spread(per_seed, "usable_share")},
                         {"newest_frame_age_p90_ms", spread(per_seed, "newest_frame_age_ms", "p90")},
                         {"newest_frame_age_median_ms", spread(per_seed, "newest_frame_age_ms", "median")},
                         {"longest_gap_ms", spread(per_seed, "longest_gap_ms")},
                         {"parity_per_frame", spread(per_seed, "parity_per_frame")},
                         {"parity_bytes_share", spread(per_seed, "parity_bytes_share")},
                         {"per_seed", per_seed}};
      rows.push_back(row);
    }
    out["profiles"][name] = rows;
  }
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
