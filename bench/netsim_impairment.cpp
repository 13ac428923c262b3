// Cost of Impairment::on_send per datagram for each preset, against a baseline that only draws one
// mt19937_64 number per datagram, measured in the same run. Prints JSON on stdout.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/percentiles.hpp"
#include "sim/network/impairment.hpp"

namespace {

constexpr int kPackets = 200'000;
constexpr int kRepeats = 9;

double median(const std::vector<double>& v) { return fogbot::stats::percentile(v, 0.5); }  // nearest rank

template <typename Body>
std::vector<double> time_ns_per_packet(Body body) {
  std::vector<double> samples;
  for (int r = 0; r < kRepeats; ++r) {
    auto start = std::chrono::steady_clock::now();
    body(r);
    auto ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
    samples.push_back(ns / kPackets);
  }
  return samples;
}

}  // namespace

int main() {
  using fogbot::netsim::Impairment;
  volatile uint64_t sink = 0;
  auto baseline = time_ns_per_packet([&](int r) {
    std::mt19937_64 rng(static_cast<uint64_t>(r));
    uint64_t acc = 0;
    for (int i = 0; i < kPackets; ++i) acc += rng();
    sink = sink + acc;
  });
  double baseline_median = median(baseline);
  nlohmann::json out;
  out["benchmark"] = "netsim_impairment";
  out["packets_per_repeat"] = kPackets;
  out["repeats"] = kRepeats;
  out["baseline"] = {{"what", "one mt19937_64 draw per datagram"},
                     {"ns_per_packet_median", baseline_median},
                     {"ns_per_packet_min", *std::min_element(baseline.begin(), baseline.end())},
                     {"ns_per_packet_max", *std::max_element(baseline.begin(), baseline.end())}};
  std::vector<std::string> specs;
  for (auto name : fogbot::netsim::preset_names()) specs.emplace_back(name);
  specs.emplace_back("lte-bad,duplicate=1,rate=10000,queue=1000,distribution=paretonormal");
  for (const auto& spec : specs) {
    auto profile = fogbot::netsim::parse_profile(spec);
    auto samples = time_ns_per_packet([&](int r) {
      Impairment link(profile, static_cast<uint64_t>(r));
      uint64_t acc = 0;
      for (int i = 0; i < kPackets; ++i) {
        auto fate = link.on_send(int64_t{i} * 1000, 200);
        acc += static_cast<uint64_t>(fate.copies) + static_cast<uint64_t>(fate.deliver_us[0]);
      }
      sink = sink + acc;
    });
    double m = median(samples);
    out["profiles"].push_back({{"profile", spec},
                               {"ns_per_packet_median", m},
                               {"ns_per_packet_min", *std::min_element(samples.begin(), samples.end())},
                               {"ns_per_packet_max", *std::max_element(samples.begin(), samples.end())},
                               {"ratio_to_baseline", m / baseline_median}});
  }
  std::cout << out.dump(2) << std::endl;
  return 0;
}
