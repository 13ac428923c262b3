// The ingress policer: per-source token buckets before authentication, on injected time. A flood is
// cut to its bucket's rate; a source's stops outlive its own flood; camera fragments have their own
// bucket; a full table evicts strangers, then idle peers, never an active authenticated one; a
// spoofed-source flood is held to the newcomer rate; each policed source is logged once.
#include "server/ingress_policer.hpp"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "protocol/messages.hpp"

namespace fogbot::server {
namespace {

constexpr auto kTelemetry = static_cast<std::uint8_t>(protocol::MessageType::telemetry);
constexpr auto kDrive = static_cast<std::uint8_t>(protocol::MessageType::drive);
constexpr auto kStop = static_cast<std::uint8_t>(protocol::MessageType::stop);
constexpr auto kEstop = static_cast<std::uint8_t>(protocol::MessageType::estop);
constexpr auto kFragment = static_cast<std::uint8_t>(protocol::MessageType::frame_fragment);

SourceKey source(std::uint32_t n, std::uint16_t port = 47000) {
  SourceKey key;
  key.address = {10, static_cast<std::uint8_t>(n >> 16), static_cast<std::uint8_t>(n >> 8), static_cast<std::uint8_t>(n)};
  key.port = port;
  return key;
}

PolicerConfig small() {
  PolicerConfig c;
  c.peers = 16;
  c.robot = {100, 50};
  c.operator_console = {400, 200};
  c.stranger = {100, 50};
  c.frames = {1000, 200};
  c.stop_reserve = {10, 5};
  c.newcomers = {100, 20};
  c.min_idle_us = 1'000'000;
  return c;
}

std::uint64_t dropped(const IngressPolicer& p, PoliceVerdict v) { return p.counts().dropped[static_cast<std::size_t>(v)]; }

/// Sends `n` datagrams of `type` from `from`, spread evenly over [t0, t0 + span_us); returns how many passed.
int send(IngressPolicer& p, const SourceKey& from, std::uint8_t type, int n, std::int64_t t0, std::int64_t span_us,
         bool authenticate = true) {
  int passed = 0;
  for (int i = 0; i < n; ++i) {
    if (p.admit(from, type, t0 + span_us * i / n).pass()) {
      ++passed;
      if (authenticate) p.authenticated_last(PeerClass::robot);
    }
  }
  return passed;
}

TEST(IngressPolicer, AWellBehavedPeerIsNeverDropped) {
  IngressPolicer p(small());
  // 50 Hz (half the control rate) for 10 s, telemetry and drives alternating.
  int passed = 0;
  for (int i = 0; i < 500; ++i) {
    passed += p.admit(source(1), i % 2 ? kDrive : kTelemetry, i * 20'000).pass() ? 1 : 0;
    p.authenticated_last(PeerClass::robot);
  }
  EXPECT_EQ(passed, 500);
  EXPECT_EQ(p.counts().policed_sources, 0U);
}

TEST(IngressPolicer, AFloodIsCutToItsBucketsRateAndLoggedOnce) {
  IngressPolicer p(small());
  // 10000 a second for 2 s: the burst (50) and 100 a second pass, to within a token.
  const int passed = send(p, source(1), kTelemetry, 20'000, 0, 2'000'000);
  EXPECT_NEAR(passed, 50 + 200, 2);
  EXPECT_EQ(dropped(p, PoliceVerdict::control_rate), static_cast<std::uint64_t>(20'000 - passed));
  EXPECT_EQ(p.counts().policed_sources, 1U);
  EXPECT_EQ(p.counts().log_lines, 1U);  // once for the source, not per datagram
  // Another source is untouched by the first one's flood.
  EXPECT_EQ(send(p, source(2), kTelemetry, 40, 2'000'000, 1'000'000), 40);
}

TEST(IngressPolicer, TheControlRateIsTheSourcesAuthenticatedRole) {
  IngressPolicer p(small());
  // An operator's source: 400 a second, burst 200 (its first datagram came in at the stranger's).
  int op = 0;
  for (int i = 0; i < 10'000; ++i) {
    if (p.admit(source(1), kDrive, i * 100).pass()) {
      ++op;
      p.authenticated_last(PeerClass::operator_console);
    }
  }
  EXPECT_NEAR(op, 50 + 400, 3);
  // A robot's: 100 a second, burst 50. A stranger's (nothing authenticates): 100, burst 50.
  EXPECT_NEAR(send(p, source(2), kTelemetry, 10'000, 0, 1'000'000), 50 + 100, 2);
  EXPECT_NEAR(send(p, source(3), kTelemetry, 10'000, 0, 1'000'000, false), 50 + 100, 2);
  // The DefaultRates: a robot at 20 Hz telemetry and 4 Hz pongs, and an operator at 200 Hz drives, are
  // far below theirs.
  const PolicerConfig d;
  EXPECT_GE(d.robot.per_s, 8 * (20 + 4));
  EXPECT_GE(d.operator_console.per_s, 4 * (200 + 4));
}

TEST(IngressPolicer, StopsPassThroughTheSourcesOwnFlood) {
  IngressPolicer p(small());
  // The operator's own drives empty its control bucket...
  send(p, source(1), kDrive, 5'000, 0, 1'000'000);
  send(p, source(1), kDrive, 10, 1'000'000, 1);  // whatever fraction of a token was left
  EXPECT_FALSE(p.admit(source(1), kDrive, 1'000'000).pass());
  // ...and its stop and e-stop still pass, from the stop reserve.
  EXPECT_TRUE(p.admit(source(1), kStop, 1'000'000).pass());
  EXPECT_TRUE(p.admit(source(1), kEstop, 1'000'001).pass());
  // A flood of stops is held to the reserve: its burst (5, two taken), then 10 a second.
  const int passed = send(p, source(1), kStop, 1'000, 1'000'002, 1'000'000);
  EXPECT_LE(passed, 3 + 10 + 100 + 1);  // the control bucket refills too, and a stop takes it first
  EXPECT_GT(dropped(p, PoliceVerdict::stop_rate), 800U);
}

TEST(IngressPolicer, CameraFragmentsHaveTheirOwnBucket) {
  IngressPolicer p(small());
  // A 900 fragments a second stream (below frames_hz) for 2 s, while the same source's telemetry floods.
  int fragments = 0;
  for (int i = 0; i < 1800; ++i) {
    const std::int64_t t = i * 1'000'000 / 900;
    fragments += p.admit(source(1), kFragment, t).pass() ? 1 : 0;
    p.admit(source(1), kTelemetry, t);
    p.admit(source(1), kTelemetry, t);
  }
  EXPECT_EQ(fragments, 1800);
  EXPECT_GT(dropped(p, PoliceVerdict::control_rate), 3000U);
  // A fragment flood is cut to frames_hz.
  const int passed = send(p, source(2), kFragment, 10'000, 0, 1'000'000);
  EXPECT_NEAR(passed, 200 + 1000, 2);
  EXPECT_GT(dropped(p, PoliceVerdict::frames_rate), 8'000U);
}

TEST(IngressPolicer, TheBucketRefillsAtItsRate) {
  IngressPolicer p(small());
  send(p, source(1), kTelemetry, 1'000, 0, 1'000);  // empties the bucket at once
  EXPECT_FALSE(p.admit(source(1), kTelemetry, 1'000).pass());
  // 0.5 s later: 50 tokens (100 a second).
  EXPECT_EQ(send(p, source(1), kTelemetry, 60, 501'000, 1), 50);
  // Time going backwards refills nothing.
  EXPECT_FALSE(p.admit(source(1), kTelemetry, 0).pass());
}

TEST(IngressPolicer, ASpoofedSourceFloodNeverEvictsActivePeers) {
  IngressPolicer p(small());
  // 10 authenticated robots at 10 Hz.
  std::int64_t t = 0;
  for (std::uint32_t r = 0; r < 10; ++r) {
    ASSERT_TRUE(p.admit(source(r), kTelemetry, t).pass());
    p.authenticated_last(PeerClass::robot);
  }
  // A flood from 100000 forged sources over 5 s (none authenticates), while the robots keep sending.
  int robot_passed = 0, robot_sent = 0;
  for (int i = 0; i < 100'000; ++i) {
    t = static_cast<std::int64_t>(i) * 50;
    p.admit(source(1'000 + static_cast<std::uint32_t>(i)), kTelemetry, t);
    if (i % 2'000 == 0) {  // every 100 ms
      for (std::uint32_t r = 0; r < 10; ++r) {
        ++robot_sent;
        if (p.admit(source(r), kTelemetry, t).pass()) {
          ++robot_passed;
          p.authenticated_last(PeerClass::robot);
        }
      }
    }
  }
  EXPECT_EQ(robot_passed, robot_sent);
  EXPECT_EQ(p.counts().evicted_idle, 0U);
  // Forged sources got through at the newcomer rate (100 a second, burst 20) only.
  EXPECT_LE(p.counts().passed - static_cast<std::uint64_t>(robot_passed) - 10, 20U + 5U * 100U + 1U);
  EXPECT_GT(dropped(p, PoliceVerdict::newcomers), 99'000U);
  EXPECT_GT(p.counts().evicted_unauthenticated, 0U);
  EXPECT_LE(p.tracked(), 16U);
}

TEST(IngressPolicer, AFullTableOfActivePeersDropsNewcomersAndEvictsOnlyIdleOnes) {
  PolicerConfig c = small();
  c.newcomers = {1e6, 1e6};
  IngressPolicer p(c);
  for (std::uint32_t r = 0; r < 16; ++r) {
    ASSERT_TRUE(p.admit(source(r), kTelemetry, 0).pass());
    p.authenticated_last(PeerClass::robot);
  }
  EXPECT_EQ(p.admit(source(99), kTelemetry, 500'000).verdict, PoliceVerdict::table_full);
  // Peer 0 falls silent; the others go on. After min_idle (1 s) the newcomer takes peer 0's slot.
  for (std::uint32_t r = 1; r < 16; ++r) ASSERT_TRUE(p.admit(source(r), kTelemetry, 900'000).pass());
  EXPECT_EQ(p.admit(source(99), kTelemetry, 1'000'001).verdict, PoliceVerdict::pass);
  EXPECT_EQ(p.counts().evicted_idle, 1U);
  // Peer 0 comes back with a full bucket, evicting the newcomer that never authenticated.
  EXPECT_EQ(send(p, source(0), kTelemetry, 50, 1'100'000, 1), 50);
  EXPECT_EQ(p.counts().evicted_unauthenticated, 1U);
}

TEST(IngressPolicer, PortsAreDistinctSources) {
  IngressPolicer p(small());
  send(p, source(1, 1000), kTelemetry, 1'000, 0, 1'000);
  EXPECT_FALSE(p.admit(source(1, 1000), kTelemetry, 1'000).pass());
  EXPECT_TRUE(p.admit(source(1, 1001), kTelemetry, 1'000).pass());
  SourceKey v6 = source(1, 1000);
  v6.v6 = true;
  EXPECT_TRUE(p.admit(v6, kTelemetry, 1'000).pass());
}

TEST(IngressPolicer, TheLogIsRateLimitedOverSources) {
  IngressPolicer p(small());
  // 20 sources flood at once: 5 lines (the burst), the rest suppressed; one more a second later.
  for (std::uint32_t s = 0; s < 15; ++s) send(p, source(s), kTelemetry, 200, 0, 100);
  EXPECT_EQ(p.counts().policed_sources, 15U);
  EXPECT_EQ(p.counts().log_lines, 5U);
  EXPECT_EQ(p.counts().log_lines_suppressed, 10U);
  send(p, source(15), kTelemetry, 200, 1'100'000, 100);
  EXPECT_EQ(p.counts().log_lines, 6U);
}

TEST(IngressPolicer, OffPassesEverything) {
  IngressPolicer p(parse_policer_config("off"));
  EXPECT_EQ(send(p, source(1), kTelemetry, 100'000, 0, 1'000), 100'000);
  EXPECT_EQ(p.report()["enabled"], false);
}

TEST(IngressPolicer, TheReportCountsDropsByReason) {
  IngressPolicer p(small());
  send(p, source(1), kTelemetry, 1'000, 0, 1'000);
  const nlohmann::json r = p.report();
  EXPECT_EQ(r["enabled"], true);
  EXPECT_EQ(r["passed"], 50);
  EXPECT_EQ(r["dropped"], 950);
  EXPECT_EQ(r["dropped_by_reason"]["control_rate"], 950);
  EXPECT_EQ(r["dropped_by_reason"]["stop_rate"], 0);
  EXPECT_EQ(r["policed_sources"], 1);
  EXPECT_EQ(r["tracked_sources"], 1);
}

TEST(PolicerConfig, ParsesOnOffAndOverrides) {
  EXPECT_TRUE(parse_policer_config("on").enabled);
  EXPECT_FALSE(parse_policer_config("off").enabled);
  const PolicerConfig c = parse_policer_config("robot_hz=2000,operator_hz=3000,stranger_burst=7,stop_burst=10,peers=64,min_idle_ms=500");
  EXPECT_TRUE(c.enabled);
  EXPECT_EQ(c.robot.per_s, 2000);
  EXPECT_EQ(c.robot.burst, PolicerConfig{}.robot.burst);
  EXPECT_EQ(c.operator_console.per_s, 3000);
  EXPECT_EQ(c.stranger.burst, 7);
  EXPECT_EQ(c.stop_reserve.burst, 10);
  EXPECT_EQ(c.peers, 64U);
  EXPECT_EQ(c.min_idle_us, 500'000);
}

TEST(PolicerConfig, BadValuesAreRefusedWithTheirReason) {
  auto refused = [](const std::string& text, const std::string& says) {
    try {
      parse_policer_config(text);
      ADD_FAILURE() << "accepted " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  refused("", "empty");
  refused("fast", "KEY=VALUE");
  refused("robot_hz=", "KEY=VALUE");
  refused("robot_hz=abc", "finite number");
  refused("robot_hz=nan", "finite number");
  refused("robot_hz=0", "robot_hz");
  refused("operator_burst=0", "operator_burst");
  refused("stranger_hz=1e9", "stranger_hz");
  refused("frames_burst=0.5", "frames_burst");
  refused("stop_hz=-1", "stop_hz");
  refused("peers=8", "peers");
  refused("peers=20.5", "whole number");
  refused("min_idle_ms=10", "min_idle_ms");
  refused("colour=red", "unknown key 'colour'");
}

}  // namespace
}  // namespace fogbot::server
