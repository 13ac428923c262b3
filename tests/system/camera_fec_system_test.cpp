// The camera stream over a bad link through the real programs: fogbot-edge (simulated robot, its
// 15 Hz camera) sends to fogbot-server through the netsim proxy under lte-bad in both directions
// (the server's loss reports reach the edge over the impaired way back). With the edge's forward
// error correction on, the server must find at least 95 % of the frames usable (whole or recovered)
// and its newest usable frame at most 250 ms old at p90 (issue 17's targets); with it off, the same
// link loses far more frames (the figures of both runs are docs/camera.md's).
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "sim/network/udp_proxy.hpp"
#include "tests/system/system_support.hpp"

namespace fogbot::systest {
namespace {

struct StreamFigures {
  double frames_sent = 0, frames_usable = 0, frames_recovered = 0, newest_age_median_ms = 0, newest_age_p90_ms = 0,
         parity_bytes_share = 0;
  std::string dump;
};

StreamFigures stream_under_lte_bad(const std::string& name, const std::string& fec, double seconds) {
  System sys(name);
  sys.start_server();
  transport::asio::io_context proxy_io;
  netsim::ProxyConfig proxy_config;
  proxy_config.listen = transport::parse_endpoint("127.0.0.1:0");
  proxy_config.upstream = transport::parse_endpoint(sys.server_addr);
  proxy_config.forward = netsim::parse_profile("lte-bad");
  proxy_config.back = netsim::parse_profile("lte-bad");
  proxy_config.seed = 17;
  netsim::UdpProxy proxy(proxy_io, proxy_config);
  auto work = transport::asio::make_work_guard(proxy_io);
  std::thread proxy_thread([&] { proxy_io.run(); });
  // --server given again: the last one counts, the proxy.
  sys.start_edge("static", {"--server", transport::to_string(proxy.listen_endpoint()), "--fec", fec,
                            "--duration-s", std::to_string(seconds), "--link-timeout-ms", "3000"});
  const auto edge = sys.edge->wait_for(std::chrono::milliseconds(static_cast<int>(seconds * 1000) + 15'000));
  const auto server = sys.stop_server();
  const auto edge_report = read_json(sys.keys.path("edge.json"));
  work.reset();
  proxy.stop();
  proxy_io.stop();
  proxy_thread.join();
  StreamFigures f;
  f.dump = edge_report.is_object() ? edge_report["frame_fec"].dump() + " " + edge_report["datagrams"].dump() : "no edge report";
  const netsim::DirectionStats forward = proxy.stats(netsim::Direction::forward);
  f.dump += " proxy forward: received " + std::to_string(forward.received) + ", lost " +
            std::to_string(forward.model.lost) + ", forwarded " + std::to_string(forward.forwarded) +
            ", pending drops " + std::to_string(forward.pending_drops) + ", send errors " +
            std::to_string(forward.send_errors);
  if (!edge || !server.is_object() || !edge_report.is_object()) return f;
  const auto& stream = server["vision"]["streams"]["100"];
  f.dump += " " + stream.dump() + " server datagrams " + server["datagrams"].dump();
  if (!stream.is_object()) return f;
  f.frames_sent = edge_report["frames_sent"].get<double>();
  f.frames_usable = stream["frames_usable"].get<double>();
  f.frames_recovered = stream["frames_recovered"].get<double>();
  f.newest_age_median_ms = stream["newest_frame_age_ms"]["median"].get<double>();
  f.newest_age_p90_ms = stream["newest_frame_age_ms"]["p90"].get<double>();
  f.parity_bytes_share = edge_report["frame_fec"]["parity_bytes_share"].get<double>();
  return f;
}

void record(const StreamFigures& f) {
  ::testing::Test::RecordProperty("frames_sent", std::to_string(f.frames_sent));
  ::testing::Test::RecordProperty("frames_usable", std::to_string(f.frames_usable));
  ::testing::Test::RecordProperty("frames_recovered", std::to_string(f.frames_recovered));
  ::testing::Test::RecordProperty("newest_age_median_ms", std::to_string(f.newest_age_median_ms));
  ::testing::Test::RecordProperty("newest_age_p90_ms", std::to_string(f.newest_age_p90_ms));
  ::testing::Test::RecordProperty("parity_bytes_share", std::to_string(f.parity_bytes_share));
}

TEST(CameraFecSystem, UnderLteBadRecoveryKeepsTheStreamUsableAndFresh) {
  const StreamFigures f = stream_under_lte_bad("camera-fec-on", "on", 30);
  ASSERT_GT(f.frames_sent, 300) << f.dump;  // 15 Hz for 30 s, less the start-up
  const double usable = f.frames_usable / f.frames_sent;
  record(f);
  EXPECT_GE(usable, 0.95) << f.dump;
  EXPECT_LE(f.newest_age_p90_ms, 250.0) << f.dump;
  EXPECT_GT(f.frames_recovered, 0.2 * f.frames_usable) << f.dump;  // recovery, not luck, made them usable
  EXPECT_GT(f.parity_bytes_share, 0.5) << f.dump;  // lte-bad's bursts take about one parity per data fragment
}

TEST(CameraFecSystem, UnderLteBadWithoutRecoveryFramesAreLost) {
  const StreamFigures f = stream_under_lte_bad("camera-fec-off", "off", 30);
  ASSERT_GT(f.frames_sent, 300) << f.dump;
  const double usable = f.frames_usable / f.frames_sent;
  record(f);
  EXPECT_LT(usable, 0.8) << f.dump;
  EXPECT_EQ(f.frames_recovered, 0) << f.dump;
  EXPECT_EQ(f.parity_bytes_share, 0) << f.dump;
}

}  // namespace
}  // namespace fogbot::systest
