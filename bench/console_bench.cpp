// Benchmarks of the console core's hot paths, each against a simpler baseline measured in the same
// run. Prints JSON: per case the median and the 10th/90th percentiles of the per-call time over
// repeated runs, and the ratio of medians to its baseline.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/percentiles.hpp"
#include "console/core/half_block.hpp"
#include "console/core/link_stats.hpp"
#include "console/core/mcap_writer.hpp"
#include "console/core/script.hpp"

namespace {

using Clock = std::chrono::steady_clock;
volatile std::uint64_t g_sink = 0;  // keeps results alive
void keep(std::uint64_t value) { g_sink = g_sink + value; }

struct Stats {
  double median_us, p10_us, p90_us;
};

template <typename F>
Stats measure(F&& body, int runs, int calls_per_run) {
  std::vector<double> per_call;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = Clock::now();
    for (int i = 0; i < calls_per_run; ++i) body();
    const auto t1 = Clock::now();
    per_call.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / calls_per_run);
  }
  // Nearest-rank percentiles (fogbot::stats).
  std::sort(per_call.begin(), per_call.end());
  const auto at = [&](double q) { return fogbot::stats::percentile_of_sorted(per_call, q); };
  return {at(0.5), at(0.1), at(0.9)};
}

nlohmann::json entry(const std::string& what, const Stats& s, const Stats& base, const std::string& base_what) {
  return {{"case", what},
          {"median_us", s.median_us},
          {"p10_us", s.p10_us},
          {"p90_us", s.p90_us},
          {"baseline", base_what},
          {"baseline_median_us", base.median_us},
          {"baseline_p10_us", base.p10_us},
          {"baseline_p90_us", base.p90_us},
          {"ratio", s.median_us / base.median_us}};
}

}  // namespace

int main() {
  using namespace fogbot::console;
  nlohmann::json results = nlohmann::json::array();
  std::mt19937 rng(42);

  // 1. Camera: a 640x480 grey frame into the 80x24 layout's camera panel (40x17 cells inside) and
  // a 200x60 terminal's (132x47), with overlays; baseline: nearest-neighbour sampling, no overlays.
  std::vector<std::uint8_t> pixels(640 * 480);
  for (auto& p : pixels) p = static_cast<std::uint8_t>(rng());
  const GrayImageView image{640, 480, pixels};
  ImageOverlay overlay;
  overlay.target_centre_x_px = 319.5;
  overlay.target_centre_y_px = 239.5;
  overlay.target_size_px = 120;
  overlay.tag_corners_px = std::array<PointPx, 4>{{{200, 150}, {300, 150}, {300, 250}, {200, 250}}};
  for (const auto& [cols, rows] : {std::pair{40, 17}, std::pair{132, 47}}) {
    const auto render = measure(
        [&] { keep(render_half_blocks(image, cols, rows, overlay).cells.size()); }, 31, 20);
    const auto nearest = measure(
        [&] {
          std::vector<Cell> cells(static_cast<std::size_t>(cols * rows));
          for (int r = 0; r < rows; ++r) {
            for (int c = 0; c < cols; ++c) {
              const auto g = pixels[static_cast<std::size_t>((2 * r * 480 / (2 * rows)) * 640 + c * 640 / cols)];
              cells[static_cast<std::size_t>(r * cols + c)].bg = Rgb{g, g, g};
            }
          }
          keep(cells.size());
        },
        31, 20);
    results.push_back(entry("half_block_640x480_to_" + std::to_string(cols) + "x" + std::to_string(rows),
                            render, nearest, "nearest_neighbour_no_overlay"));
  }

  // 2. Script parsing: 1000 statements; baseline: splitting the text into lines only.
  std::string script;
  const char* lines[] = {"drive 0.3 0.1 for 2s", "wait until pickup done within 60s", "stop",
                         "expect not fell for 3s", "arm clap"};
  for (int i = 0; i < 1000; ++i) script += std::string(lines[i % 5]) + "  # step\n";
  const auto parse = measure([&] { keep(parse_script(script).script->steps.size()); }, 21, 5);
  const auto split = measure(
      [&] {
        std::size_t n = 0;
        for (std::size_t at = 0; (at = script.find('\n', at)) != std::string::npos; ++at) ++n;
        keep(n);
      },
      21, 5);
  results.push_back(entry("parse_script_1000_lines", parse, split, "line_split_only"));

  // 3. Link statistics: a snapshot over full windows (256 RTTs, 512 sequence numbers), as the
  // screen takes 20 times a second; baseline: copying the 256 samples.
  LinkStats link;
  for (int i = 0; i < 256; ++i) link.on_rtt(1000 + static_cast<std::int64_t>(rng() % 50000));
  for (std::uint64_t s = 0; s < 2000; ++s) {
    if (rng() % 50 != 0) link.on_sequence(s, 0);
  }
  std::vector<std::int64_t> samples(256, 7);
  const auto snapshot = measure([&] { keep(link.snapshot(0).rtt_samples); }, 31, 200);
  const auto copy = measure(
      [&] {
        std::vector<std::int64_t> c(samples);
        keep(c.size());
      },
      31, 200);
  results.push_back(entry("link_snapshot_256_rtt_512_seq", snapshot, copy, "copy_256_samples"));

  // 4. MCAP: 1000 JSON messages of ~200 bytes; baseline: writing the same bytes to the stream.
  const std::string message(200, 'x');
  const auto mcap = measure(
      [&] {
        std::ostringstream out;
        McapWriter writer(out, "", "bench");
        const auto channel = writer.add_channel(writer.add_schema("s", "jsonschema", "{}"), "/t", "json");
        for (int i = 0; i < 1000; ++i) writer.write_message(channel, static_cast<std::uint64_t>(i), message);
        writer.finish();
        keep(out.str().size());
      },
      21, 3);
  const auto raw = measure(
      [&] {
        std::ostringstream out;
        for (int i = 0; i < 1000; ++i) out.write(message.data(), static_cast<std::streamsize>(message.size()));
        keep(out.str().size());
      },
      21, 3);
  results.push_back(entry("mcap_1000_messages_200B", mcap, raw, "ostream_write_same_payloads"));

  std::cout << nlohmann::json{{"bench", "console"}, {"results", results}}.dump(2) << "\n";
  return g_sink == 0 ? 1 : 0;
}
