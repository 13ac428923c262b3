#include "protocol/stream_rate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <iostream>
#include <random>
#include <stdexcept>
#include <vector>

namespace fogbot::protocol {
namespace {

CameraFeedback with_rate(std::uint32_t bytes, std::uint32_t queue_delay_us) {
  return CameraFeedback{0, 0, 0, StreamRateReport{bytes, queue_delay_us}};
}

TEST(StreamRateMeter, CountsBytesAndTheMedianDelayAboveItsRecentFloor) {
  StreamRateMeter meter;
  EXPECT_EQ(meter.report(), (StreamRateReport{0, 0}));  // nothing yet
  // The sender's clock is 1 s ahead: delays are -1 s + 20 ms; only their changes count. Equal
  // delays: no spread, so no noise; the median, -980 ms, is the floor.
  meter.on_datagram(1000, 1'000'000, 20'000);
  meter.on_datagram(500, 1'010'000, 30'000);
  meter.on_datagram(500, 1'020'000, 40'000);
  EXPECT_EQ(meter.report(), (StreamRateReport{2000, 0}));
  // Next interval: two at -940 ms, 40 ms above the floor.
  meter.on_datagram(1000, 1'300'000, 360'000);
  meter.on_datagram(1000, 1'310'000, 370'000);
  EXPECT_EQ(meter.report(), (StreamRateReport{4000, 40'000}));
  // An interval without datagrams repeats the last queue.
  EXPECT_EQ(meter.report(), (StreamRateReport{4000, 40'000}));
  EXPECT_EQ(meter.spread_us(), 0.0);
}

TEST(StreamRateMeter, AReorderedOrLateDatagramDoesNotMoveTheMedian) {
  StreamRateMeter meter;
  // Five at 100 ms: spread 0. Then a burst of five sent at once (no trend to take out): 0 (sent
  // without its delay, netem's reorder), 100, 100, 100 and 300 ms (late): the median stays 100 ms,
  // no queue.
  for (int i = 0; i < 5; ++i) meter.on_datagram(100, i, 100'000 + i);
  EXPECT_EQ(meter.report().queue_delay_us, 0u);
  for (const std::int64_t delay : {0, 100'000, 100'000, 100'000, 300'000}) meter.on_datagram(100, 10, 10 + delay);
  EXPECT_EQ(meter.report().queue_delay_us, 0u);
  // The spread: sorted 0, 100, 100, 100, 300 ms, the sum of (2i - 4) x_i = -200 + 200 + 1200 =
  // 1200 ms over 10 pairs, a mean difference of 120 ms, sigma 120 x 0.8862 = 106.3 ms, an eighth of
  // it taken: 13.29 ms. The noise of the median, 2 x 1.2533 x 13.29 / sqrt(5) = 14.9 ms, hides no
  // queue: the median's 100 ms less 14.9 is below the first interval's 100.
  EXPECT_NEAR(meter.spread_us(), 120'000 * 0.886227 / 8, 1);
}

TEST(StreamRateMeter, TheBaselineIsTheThirdLowestAndForgetsAfterItsWindow) {
  StreamRateMeter meter;
  // 5 ms, then 7 at 10 ms: of the first 8 intervals, the baseline is the lowest, 5 ms.
  meter.on_datagram(100, 0, 5'000);
  EXPECT_EQ(meter.report().queue_delay_us, 0u);
  for (int i = 0; i < 7; ++i) {
    meter.on_datagram(100, 0, 10'000);
    EXPECT_EQ(meter.report().queue_delay_us, 5'000u) << i;
  }
  // One more: 9 intervals, the 2nd lowest (10 ms); from 17 the 3rd lowest (10 ms too).
  meter.on_datagram(100, 0, 10'000);
  EXPECT_EQ(meter.report().queue_delay_us, 0u);
  // 31 intervals at 30 ms fill the window of 40: they see the 10 ms baseline (20 ms of queue).
  for (std::size_t i = 0; i < StreamRateMeter::kBaseIntervals - 9; ++i) {
    meter.on_datagram(100, 0, 30'000);
    EXPECT_EQ(meter.report().queue_delay_us, 20'000u) << i;
  }
  // Each next one pushes out an old one: 5, then the 10s; the 3rd lowest is 30 ms once only two
  // 10s are left, at the 7th.
  for (int i = 0; i < 6; ++i) {
    meter.on_datagram(100, 0, 30'000);
    EXPECT_EQ(meter.report().queue_delay_us, 20'000u) << i;
  }
  meter.on_datagram(100, 0, 30'000);
  EXPECT_EQ(meter.report().queue_delay_us, 0u);
}

TEST(StreamRateMeter, AQueueGrowingWithinAnIntervalIsATrendNotSpread) {
  StreamRateMeter meter;
  // 10 datagrams an interval, 25 ms apart, their delay growing 2 ms each (a queue filling at the
  // bottleneck): the residuals of the line are 0, so no spread and no noise; the median rises by
  // 20 ms an interval (10 x 2 ms), all of it reported: 20, 40, 60 ms above the first interval's.
  std::int64_t delay = 0;
  for (int k = 0; k < 4; ++k) {
    for (int i = 0; i < 10; ++i) {
      const std::int64_t sent = k * 250'000 + i * 25'000;
      meter.on_datagram(100, sent, sent + delay);
      delay += 2'000;
    }
    EXPECT_EQ(meter.report().queue_delay_us, static_cast<std::uint32_t>(20'000 * k)) << k;
  }
  EXPECT_NEAR(meter.spread_us(), 0, 1);
}

TEST(StreamRateMeter, KeepsABoundedShareOfABusyInterval) {
  StreamRateMeter meter;
  // More datagrams than it keeps: the bytes all count, the delays kept are the first ones (all
  // 50 ms here, then 1 s for the rest): the median is 50 ms, nothing grows.
  for (std::size_t i = 0; i < StreamRateMeter::kIntervalSamples; ++i) meter.on_datagram(10, 0, 50'000);
  EXPECT_EQ(meter.report().queue_delay_us, 0u);
  for (std::size_t i = 0; i < StreamRateMeter::kIntervalSamples; ++i) meter.on_datagram(10, 0, 50'000);
  for (std::size_t i = 0; i < 3 * StreamRateMeter::kIntervalSamples; ++i) meter.on_datagram(10, 0, 1'000'000);
  const StreamRateReport r = meter.report();
  EXPECT_EQ(r.queue_delay_us, 0u);
  EXPECT_EQ(r.bytes_received, 10u * 5 * StreamRateMeter::kIntervalSamples);
}

TEST(StreamRateMeter, BytesWrapLikeTheWire) {
  StreamRateMeter meter;
  meter.on_datagram(4'000'000'000u, 0, 0);
  meter.on_datagram(400'000'000u, 0, 0);
  // 4.4e9 modulo 2^32 = 4.4e9 - 4'294'967'296 = 105'032'704
  EXPECT_EQ(meter.report().bytes_received, 105'032'704u);
}

// A seeded link, as netsim models one: a bottleneck of rate_kbps (0: none) with its queue, then the
// radio's delay, delay_ms plus normal jitter of jitter_ms clamped at 0, and reorder_share of the
// datagrams sent without their delay (netem's reorder; lte-bad: 150 +- 60 ms, 2 %; lte: 50 +- 20).
struct LinkModel {
  double rate_kbps = 0, delay_ms = 0, jitter_ms = 0, reorder_share = 0;
  std::mt19937_64 rng{1};
  std::normal_distribution<double> z{0.0, 1.0};
  std::uniform_real_distribution<double> u{0.0, 1.0};
  double busy_until_us = 0;  // when the bottleneck has sent what it holds

  std::int64_t arrival_us(std::int64_t sent_us, std::size_t bytes) {
    double t = static_cast<double>(sent_us);
    if (rate_kbps > 0) {
      // 1250 bytes at 1000 kbit/s: 10'000 bits in 10 ms.
      busy_until_us = std::max(busy_until_us, t) + static_cast<double>(bytes) * 8000.0 / rate_kbps;
      t = busy_until_us;
    }
    const double jitter = jitter_ms * z(rng);
    const double delay_us = u(rng) < reorder_share ? 0.0 : std::max(0.0, (delay_ms + jitter) * 1000.0);
    return static_cast<std::int64_t>(t + delay_us);
  }
  double queue_us(std::int64_t now_us) const { return std::max(0.0, busy_until_us - static_cast<double>(now_us)); }
};

LinkModel lte_bad(std::uint64_t seed, double rate_kbps = 0) {
  LinkModel link{rate_kbps, 150, 60, 0.02};
  link.rng.seed(seed);
  return link;
}
LinkModel lte(std::uint64_t seed, double rate_kbps = 0) {
  LinkModel link{rate_kbps, 50, 20, 0};
  link.rng.seed(seed);
  return link;
}

constexpr std::int64_t kInterval = 250'000;
constexpr std::size_t kFragment = 1200;
constexpr std::uint32_t kOveruse = 25'000;  // RateControlConfig's default threshold

// n datagrams sent evenly over the interval that starts at t0; their delays go to the meter.
void send_interval(StreamRateMeter& meter, LinkModel& link, std::int64_t t0, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t sent = t0 + static_cast<std::int64_t>(i) * kInterval / static_cast<std::int64_t>(n);
    meter.on_datagram(kFragment, sent, link.arrival_us(sent, kFragment));
  }
}

TEST(StreamRateMeter, JitterIsNotAQueueAtAnyRate) {
  // lte-bad without a cap: no queue, only jitter. From 3 datagrams an interval (a collapsed stream)
  // to 100 (about 4 Mbit/s): 60 s each, and never two reports in a row over the threshold, which
  // is what the controller takes for over-use.
  for (const std::size_t n : {3u, 5u, 10u, 25u, 100u}) {
    StreamRateMeter meter;
    LinkModel link = lte_bad(n);
    int over = 0, in_a_row = 0, most_in_a_row = 0;
    // The old rule for contrast: the interval's lowest delay above the lowest of the last 40.
    std::vector<std::int64_t> lowest;
    double old_rise_sum = 0, spread_sum = 0;
    LinkModel same = lte_bad(n);
    for (int k = 0; k < 240; ++k) {
      send_interval(meter, link, k * kInterval, n);
      const std::uint32_t q = meter.report().queue_delay_us;
      over += q > kOveruse;
      in_a_row = q > kOveruse ? in_a_row + 1 : 0;
      most_in_a_row = std::max(most_in_a_row, in_a_row);
      spread_sum += meter.spread_us();
      std::int64_t low = INT64_MAX;
      for (std::size_t i = 0; i < n; ++i) low = std::min(low, same.arrival_us(0, kFragment));
      lowest.push_back(low);
      const auto from = lowest.end() - std::min<std::ptrdiff_t>(40, static_cast<std::ptrdiff_t>(lowest.size()));
      old_rise_sum += static_cast<double>(low - *std::min_element(from, lowest.end()));
    }
    EXPECT_LE(most_in_a_row, 1) << n;
    EXPECT_LE(over, 12) << n;  // at most 5 % of the reports
    // The spread it measures is the jitter's 60 ms, on average within 10 % below and 30 % above
    // (datagrams sent without their delay, 2 %, count in the mean difference: the safe side).
    const double spread = spread_sum / 240;
    std::cerr << n << " datagrams an interval: " << over << " reports over, spread " << spread << " us\n";
    EXPECT_GT(spread, 0.9 * 60'000) << n;
    EXPECT_LT(spread, 1.3 * 60'000) << n;
    // What the old rule saw: the lowest of 10 or fewer sits far above the lowest of 40 intervals
    // (about 48 ms at 10, 72 at 5, 93 at 3: a lower rate read as a bigger queue).
    if (n <= 10) {
      EXPECT_GT(old_rise_sum / 240, 40'000) << n;
    }
  }
}

TEST(StreamRateMeter, BurstsThatShareASendTimeAndArriveSortedKeepTheirSpread) {
  // The edge's pacer lets a frame's fragments out in bursts from its 5 ms tick: a burst's fragments
  // share their send time, and arrive sorted by their delay. lte-bad, 4 bursts of 6 an interval:
  // the spread is still the jitter's (a measure of neighbours in arrival order would see almost
  // none), and the jitter no queue.
  StreamRateMeter meter;
  LinkModel link = lte_bad(11);
  int most_in_a_row = 0, in_a_row = 0;
  for (int k = 0; k < 240; ++k) {
    for (int b = 0; b < 4; ++b) {
      const std::int64_t sent = k * kInterval + b * kInterval / 4;
      std::vector<std::int64_t> arrivals;
      for (int i = 0; i < 6; ++i) arrivals.push_back(link.arrival_us(sent, kFragment));
      std::sort(arrivals.begin(), arrivals.end());
      for (const std::int64_t arrival : arrivals) meter.on_datagram(kFragment, sent, arrival);
    }
    in_a_row = meter.report().queue_delay_us > kOveruse ? in_a_row + 1 : 0;
    most_in_a_row = std::max(most_in_a_row, in_a_row);
  }
  EXPECT_LE(most_in_a_row, 1);
  EXPECT_NEAR(meter.spread_us(), 60'000, 12'000);
}

TEST(StreamRateMeter, AQueueAtTheBottleneckShowsThroughTheJitter) {
  // A 1 Mbit/s bottleneck: 8 s at 800 kbit/s (83 datagrams a second, about 21 an interval: no
  // queue), then 1400 kbit/s (36 an interval): the queue grows by 0.4 s a second, 100 ms an
  // interval. Without jitter, with lte's 20 ms and with lte-bad's 60 ms.
  const std::size_t under = 21, over_n = 36;
  const std::pair<LinkModel, int> links[] = {{LinkModel{1000, 20, 0, 0}, 2}, {lte(7, 1000), 3}, {lte_bad(7, 1000), 5}};
  for (const auto& [model, within] : links) {
    LinkModel link = model;
    StreamRateMeter meter;
    int k = 0;
    for (; k < 32; ++k) {
      send_interval(meter, link, k * kInterval, under);
      EXPECT_LE(meter.report().queue_delay_us, kOveruse) << model.jitter_ms << " at " << k;
    }
    // Over-use: two reports in a row over the threshold within `within` intervals.
    int in_a_row = 0, first = -1;
    for (int j = 0; j < 8; ++j, ++k) {
      send_interval(meter, link, k * kInterval, over_n);
      in_a_row = meter.report().queue_delay_us > kOveruse ? in_a_row + 1 : 0;
      if (in_a_row == 2 && first < 0) first = j;
    }
    EXPECT_GE(first, 0) << model.jitter_ms;
    EXPECT_LE(first, within) << model.jitter_ms;
  }
}

// The controller and the meter in a loop over a link: the stream would send demand_kbps, paces at
// the controller's rate, in fragments, and the server's reports reach it at once. Returns the rate
// and the bottleneck's queue of every report after the first 10 s.
struct LoopResult {
  std::vector<double> rate_kbps, queue_ms;
  std::uint64_t decreases = 0;
};
LoopResult run_loop(LinkModel link, double demand_kbps, int seconds, const RateControlConfig& config = {},
                    std::vector<double>* start_queue_ms = nullptr) {
  StreamRateMeter meter;
  RateController rc(config);
  LoopResult out;
  double carry_bytes = 0;
  for (int k = 0; k < seconds * 4; ++k) {
    // Paced at pacing_kbps (0: unpaced, the stream's whole demand).
    const double send_kbps = rc.pacing_kbps() > 0 ? std::min(demand_kbps, rc.pacing_kbps()) : demand_kbps;
    carry_bytes += send_kbps * 1000.0 / 8.0 * 0.25;
    const auto n = static_cast<std::size_t>(carry_bytes / kFragment);
    carry_bytes -= static_cast<double>(n * kFragment);
    send_interval(meter, link, k * kInterval, n);
    const std::int64_t now = (k + 1) * kInterval;
    rc.on_feedback(CameraFeedback{0, 0, 0, meter.report()}, now, send_kbps);
    if (start_queue_ms != nullptr && k < 40) start_queue_ms->push_back(link.queue_us(now) / 1000.0);
    if (k >= 40) {
      out.rate_kbps.push_back(rc.target_kbps());
      out.queue_ms.push_back(link.queue_us(now) / 1000.0);
    }
  }
  out.decreases = rc.decreases();
  return out;
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(RateController, WithTheMeterDoesNotCollapseOnJitter) {
  // lte-bad, uncapped, a 3 Mbit/s stream: no queue ever, so no decrease; the rate grows to what the
  // stream uses (1000 x 1.25^k, held at 3000 / 0.6 = 5000 by app_limited_share).
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const LoopResult r = run_loop(lte_bad(seed), 3000, 60);
    EXPECT_LE(r.decreases, 1u) << seed;
    EXPECT_GE(*std::min_element(r.rate_kbps.begin(), r.rate_kbps.end()), 3000) << seed;
  }
}

TEST(RateController, WithTheMeterKeepsACappedLinksQueueShort) {
  // A 1 Mbit/s cap and a 3 Mbit/s stream: the rate settles near the cap and the queue stays short;
  // without jitter, under lte's and under lte-bad's (where a queue must stand out of 60 ms of noise).
  struct Case {
    LinkModel link;
    double queue_median_ms, queue_max_ms;
  };
  const Case cases[] = {{LinkModel{1000, 20, 0, 0}, 30, 150}, {lte(5, 1000), 40, 200}, {lte_bad(5, 1000), 80, 400}};
  for (const Case& c : cases) {
    const LoopResult r = run_loop(c.link, 3000, 60);
    const double rate = median(r.rate_kbps);
    EXPECT_GT(rate, 600) << c.link.jitter_ms;
    EXPECT_LT(rate, 1200) << c.link.jitter_ms;
    EXPECT_LT(median(r.queue_ms), c.queue_median_ms) << c.link.jitter_ms;
    EXPECT_LT(*std::max_element(r.queue_ms.begin(), r.queue_ms.end()), c.queue_max_ms) << c.link.jitter_ms;
    std::cerr << "jitter " << c.link.jitter_ms << " rate median " << rate << " queue median " << median(r.queue_ms)
              << " max " << *std::max_element(r.queue_ms.begin(), r.queue_ms.end()) << " decreases " << r.decreases << "\n";
  }
}

TEST(RateController, WithTheMeterAnUnpacedStartLeavesACappedLinkABriefQueue) {
  // The same 1 Mbit/s cap with the start unpaced: the 3 Mbit/s stream goes out whole until the
  // meter shows a queue. Its second report does (the first sets the floor): 500 ms of 2 Mbit/s
  // over the cap is a 1 s queue; then the start rate, the decrease below what arrives, and the
  // drain. The queue is gone by the 10th second and the rate settles as with a paced start.
  RateControlConfig config;
  config.unpaced_start = true;
  for (const LinkModel& link : {LinkModel{1000, 20, 0, 0}, lte(5, 1000), lte_bad(5, 1000)}) {
    std::vector<double> start_queue_ms;
    const LoopResult r = run_loop(link, 3000, 60, config, &start_queue_ms);
    const double rate = median(r.rate_kbps);
    EXPECT_GT(rate, 600) << link.jitter_ms;
    EXPECT_LT(rate, 1200) << link.jitter_ms;
    EXPECT_LT(*std::max_element(start_queue_ms.begin(), start_queue_ms.end()), 2000) << link.jitter_ms;
    EXPECT_LT(start_queue_ms.back(), 200) << link.jitter_ms;
    std::cerr << "jitter " << link.jitter_ms << " start queue max "
              << *std::max_element(start_queue_ms.begin(), start_queue_ms.end()) << " at 10 s " << start_queue_ms.back()
              << " rate median " << rate << "\n";
  }
  // Uncapped lte-bad: never a queue, so the whole run unpaced (as fresh as no rate control).
  const LoopResult free = run_loop(lte_bad(1), 3000, 60, config);
  EXPECT_LE(free.decreases, 1u);
}

TEST(RateController, AnUnpacedStartSendsAtOnceUntilTheFirstSignOfAQueue) {
  RateControlConfig config;
  config.start_kbps = 1000;
  config.pacing_headroom = 3;
  config.unpaced_start = true;
  RateController rc(config);
  EXPECT_TRUE(rc.starting());
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 0);  // before any report: unpaced
  rc.on_feedback(with_rate(0, 0), 0, 3000);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 0);
  // 93'750 bytes in 250 ms = 3000 kbit/s, no queue: still unpaced, and the target grows as in any
  // start (the stream used it): 1000 x 1.25.
  rc.on_feedback(with_rate(93'750, 0), 250'000, 3000);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 1250);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 0);
  // 6'249 us is under a quarter of the 25 ms threshold: not yet a sign.
  rc.on_feedback(with_rate(187'500, 6'249), 500'000, 3000);
  EXPECT_TRUE(rc.starting());
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 0);
  // 6'250 us is: paced from now on, at the target (1562.5 x 1.05, the start's steps over; the
  // stream used over 0.65 of it, so no headroom), and never unpaced again.
  rc.on_feedback(with_rate(281'250, 6'250), 750'000, 3000);
  EXPECT_FALSE(rc.starting());
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 1562.5 * 1.05);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 1562.5 * 1.05);
  rc.on_feedback(with_rate(375'000, 0), 1'000'000, 500);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 3 * 1562.5 * 1.05);  // the headroom, not unpaced
  // The first report may end the start too (a receiver that knew the stream before).
  RateController again(config);
  again.on_feedback(with_rate(0, 30'000), 0, 3000);
  EXPECT_FALSE(again.starting());
  EXPECT_DOUBLE_EQ(again.pacing_kbps(), 1000);
  // Without unpaced_start (the struct's default): at the start rate from the first frame.
  RateController paced{RateControlConfig{}};
  EXPECT_DOUBLE_EQ(paced.pacing_kbps(), 1000);
}

TEST(RateController, RefusesBadConfigs) {
  const auto refused = [](auto change) {
    RateControlConfig c;
    change(c);
    EXPECT_THROW(RateController{c}, std::invalid_argument);
  };
  refused([](RateControlConfig& c) { c.min_kbps = 0; });
  refused([](RateControlConfig& c) { c.max_kbps = 10; });
  refused([](RateControlConfig& c) { c.start_kbps = 30000; });
  refused([](RateControlConfig& c) { c.overuse_delay_us = 0; });
  refused([](RateControlConfig& c) { c.overuse_reports = 0; });
  refused([](RateControlConfig& c) { c.decrease = 1; });
  refused([](RateControlConfig& c) { c.increase = 1; });
  refused([](RateControlConfig& c) { c.start_increase = 1.01; });  // below increase
  refused([](RateControlConfig& c) { c.app_limited_share = 1.5; });
  refused([](RateControlConfig& c) { c.pacing_headroom = 0.9; });
  refused([](RateControlConfig& c) { c.pacing_headroom = 9; });
  refused([](RateControlConfig& c) { c.headroom_share = 1.1; });
  EXPECT_NO_THROW(RateController{RateControlConfig{}});
}

TEST(RateController, GrowsWhileTheDelayIsFlatAndTheRateIsUsed) {
  RateControlConfig config;
  config.start_kbps = 500;
  RateController rc(config);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 500);
  rc.on_feedback(with_rate(0, 0), 0, 500);  // the first report only sets the reference
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 500);
  EXPECT_LT(rc.received_kbps(), 0);
  // 15'625 bytes in 250 ms = 500 kbit/s arrived, no queue, before any decrease: x 1.25 = 625.
  rc.on_feedback(with_rate(15'625, 0), 250'000, 500);
  EXPECT_DOUBLE_EQ(rc.received_kbps(), 500);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 625);
  // The stream sent 200 kbit/s, under 0.6 x 625: limited by its frames, the rate stays.
  rc.on_feedback(with_rate(15'625 + 6'250, 0), 500'000, 200);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 625);
  // A report without the rate tail (an older server) changes nothing.
  rc.on_feedback(CameraFeedback{}, 750'000, 625);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 625);
  // Two reports of a 40 ms queue with 500 kbit/s arriving: (0.85 - 0.04) x 500 = 405.
  rc.on_feedback(with_rate(21'875 + 15'625, 40'000), 1'000'000, 625);
  rc.on_feedback(with_rate(21'875 + 31'250, 40'000), 1'250'000, 625);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 405);
  // Two reports of hold, then growth after a decrease is x 1.05: 425.25.
  std::uint32_t bytes = 21'875 + 31'250;
  for (int i = 1; i <= 3; ++i) {
    bytes += 12'656;
    rc.on_feedback(with_rate(bytes, 0), 1'250'000 + 250'000 * i, 405);
  }
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 405 * 1.05);
}

TEST(RateController, OnAQueueFallsBelowWhatArrivedThenWaits) {
  RateControlConfig config;
  config.start_kbps = 2000;
  RateController rc(config);
  rc.on_feedback(with_rate(0, 0), 0, 2000);
  // 31'250 bytes in 250 ms = 1000 kbit/s arrived with a 60 ms queue: once is jitter, not yet a queue.
  rc.on_feedback(with_rate(31'250, 60'000), 250'000, 2000);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 2000);
  // A second report over 25 ms: (0.85 - 0.06 to drain the 60 ms in a second) x 1000 = 790.
  rc.on_feedback(with_rate(62'500, 60'000), 500'000, 2000);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 790);
  EXPECT_EQ(rc.decreases(), 1u);
  // Two reports of hold: the queue is still draining, no second decrease.
  rc.on_feedback(with_rate(93'750, 50'000), 750'000, 850);
  rc.on_feedback(with_rate(125'000, 45'000), 1'000'000, 850);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 790);
  // Still a queue after the hold, twice: down again, never above the rate it had: (0.85 - 0.045) x
  // 1000 = 805 > 790, so 790; with 1000 kbit/s arriving and a 300 ms queue, (0.85 - 0.3) x 1000 = 550.
  rc.on_feedback(with_rate(156'250, 45'000), 1'250'000, 850);
  rc.on_feedback(with_rate(187'500, 45'000), 1'500'000, 850);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 790);
  EXPECT_EQ(rc.decreases(), 2u);
  // Between half the threshold (12.5 ms) and the threshold (25 ms): neither up nor down.
  rc.on_feedback(with_rate(218'750, 20'000), 1'750'000, 850);
  rc.on_feedback(with_rate(250'000, 20'000), 2'000'000, 850);
  rc.on_feedback(with_rate(281'250, 20'000), 2'250'000, 850);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 790);
  // Over, then under, then over: no two in a row, no decrease.
  rc.on_feedback(with_rate(312'500, 30'000), 2'500'000, 850);
  rc.on_feedback(with_rate(343'750, 15'000), 2'750'000, 850);
  rc.on_feedback(with_rate(375'000, 30'000), 3'000'000, 850);
  EXPECT_EQ(rc.decreases(), 2u);
  // A long queue of 300 ms, the second report in a row over 25 ms: (0.85 - 0.3) x 1000 = 550.
  rc.on_feedback(with_rate(406'250, 300'000), 3'250'000, 790);
  rc.on_feedback(with_rate(437'500, 300'000), 3'500'000, 790);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 550);
}

TEST(RateController, PacesWithHeadroomOnlyWhileNoQueueShowsAndTheStreamLeavesRoom) {
  RateControlConfig config;
  config.start_kbps = 1000;
  config.pacing_headroom = 3;
  RateController rc(config);
  // Before any report nothing says the link has room: at the rate.
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 1000);
  rc.on_feedback(with_rate(0, 0), 0, 1000);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 1000);  // the first report only sets the reference
  // 31'250 bytes in 250 ms = 1000 kbit/s, no queue, the rate used: x 1.25 = 1250. The stream sent
  // its whole rate (not under 0.65 of it), as on a capped link: paced at the rate.
  rc.on_feedback(with_rate(31'250, 0), 250'000, 1000);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 1250);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 1250);
  // It sent 500 < 0.65 x 1250 (and < 0.6 x 1250: the rate stays), no queue: 3 x 1250.
  rc.on_feedback(with_rate(46'875, 0), 500'000, 500);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 1250);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 3750);
  // Where the app-limited rule holds a stream: 0.62 x 1250 = 775 sent, over 0.6 (the rate grows
  // to 1562.5) and under 0.65 of the rate it had: the headroom stays, 3 x 1562.5.
  rc.on_feedback(with_rate(46'875 + 24'219, 0), 625'000, 775);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 1562.5);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 4687.5);
  // A queue of 6.25 ms (a quarter of the 25 ms threshold) is a sign of one: at the rate.
  rc.on_feedback(with_rate(86'719, 6'250), 875'000, 500);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 1562.5);
  // Under a quarter again: the headroom is back. 6'249 us: 4 x 6'249 < 25'000.
  rc.on_feedback(with_rate(102'344, 6'249), 1'125'000, 500);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 4687.5);
  // Never above max_kbps: with a 20 Mbit/s target, 20 Mbit/s.
  RateControlConfig high = config;
  high.start_kbps = 20'000;
  RateController top(high);
  top.on_feedback(with_rate(0, 0), 0, 5'000);
  top.on_feedback(with_rate(156'250, 0), 250'000, 5'000);
  EXPECT_DOUBLE_EQ(top.pacing_kbps(), 20'000);
  // The default (1): at the rate, queue or not.
  RateController plain{RateControlConfig{}};
  plain.on_feedback(with_rate(0, 0), 0, 100);
  plain.on_feedback(with_rate(3'125, 0), 250'000, 100);
  EXPECT_DOUBLE_EQ(plain.pacing_kbps(), plain.target_kbps());
}

TEST(RateController, NoHeadroomDuringTheHoldAfterADecrease) {
  // Two reports of a 60 ms queue with 1000 kbit/s arriving: down to (0.85 - 0.06) x 1000 = 790, at
  // the rate; the hold's two reports of no queue leave it there; the report after them, the stream
  // sending 300 < 0.65 x 790, restores the headroom: 2 x 790 (300 < 0.6 x 790: the rate stays).
  RateControlConfig config;
  config.start_kbps = 2000;
  config.pacing_headroom = 2;
  RateController rc(config);
  rc.on_feedback(with_rate(0, 0), 0, 2000);
  rc.on_feedback(with_rate(31'250, 60'000), 250'000, 2000);
  rc.on_feedback(with_rate(62'500, 60'000), 500'000, 2000);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 790);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 790);
  rc.on_feedback(with_rate(72'000, 0), 750'000, 300);
  rc.on_feedback(with_rate(81'500, 0), 1'000'000, 300);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 790);
  rc.on_feedback(with_rate(91'000, 0), 1'250'000, 300);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 790);
  EXPECT_DOUBLE_EQ(rc.pacing_kbps(), 2 * 790);
}

TEST(RateController, StaysWithinItsBoundsAndIgnoresReportsOutOfOrder) {
  RateControlConfig config;
  config.min_kbps = 100;
  config.max_kbps = 600;
  config.start_kbps = 500;
  RateController rc(config);
  rc.on_feedback(with_rate(0, 0), 0, 500);
  // Nothing arrived and a long queue, twice: the floor, not 0.
  rc.on_feedback(with_rate(0, 200'000), 250'000, 500);
  rc.on_feedback(with_rate(0, 200'000), 500'000, 500);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 100);
  // A report older than the last one measures nothing and changes nothing.
  rc.on_feedback(with_rate(10'000, 0), 400'000, 500);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 100);
  // Growth stops at the ceiling.
  std::uint32_t bytes = 10'000;
  for (int i = 1; i <= 60; ++i) {
    bytes += 20'000;
    rc.on_feedback(with_rate(bytes, 0), 400'000 + 250'000 * i, 1e6);
  }
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 600);
}

TEST(JpegQuality, FollowsTheFramesShareOfTheRate) {
  const QualityConfig q{20, 60};
  // 600 kbit/s at 15 Hz: 5000 bytes a frame. 7000 > 1.2 x 5000: down 10.
  EXPECT_EQ(next_jpeg_quality(60, 7000, 600, 15, q), 50);
  EXPECT_EQ(next_jpeg_quality(60, 5500, 600, 15, q), 60);  // within the band
  EXPECT_EQ(next_jpeg_quality(40, 2000, 600, 15, q), 45);  // 2000 < 0.6 x 5000: up 5
  EXPECT_EQ(next_jpeg_quality(58, 2000, 600, 15, q), 60);  // not above the configured quality
  EXPECT_EQ(next_jpeg_quality(25, 90'000, 600, 15, q), 20);  // not below the floor
  EXPECT_EQ(next_jpeg_quality(70, 2000, 0, 15, q), 60);      // no rate: only the bounds
  EXPECT_THROW((QualityConfig{0, 60}.validate()), std::invalid_argument);
  EXPECT_THROW((QualityConfig{50, 40}.validate()), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::protocol
