// The emulated robot's camera stream, received as the server receives it: every fragment through the
// datagram codec and a protocol::FrameAssembler. The frames it reassembles must be the recorded ones,
// byte for byte, also when data fragments are lost and parity makes them whole.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <vector>

#include "protocol/codec.hpp"
#include "protocol/frame_assembly.hpp"
#include "protocol/keys.hpp"
#include "sim/emulator/emulated_robot.hpp"
#include "tests/sim/emulator/recording_fixture.hpp"

namespace fogbot::sim {
namespace {

constexpr std::uint32_t kRobot = 100;

/// The server side of one robot's stream: decode each datagram, reassemble.
struct Receiver {
  protocol::Key key = protocol::generate_key();
  protocol::Keyring ring;
  protocol::FrameAssembler assembler{protocol::AssemblerConfig{}};
  std::vector<std::pair<std::uint32_t, std::vector<std::uint8_t>>> frames;  // frame id, bytes
  std::uint64_t seq = 0, recovered = 0;
  Receiver() { ring.add(kRobot, protocol::PeerRole::robot, key); }

  void take(const protocol::FrameFragment& f, std::int64_t now_us) {
    std::array<std::uint8_t, protocol::kMaxDatagramBytes> datagram{};
    const protocol::Header header{protocol::MessageType::frame_fragment, kRobot, ++seq, now_us};
    const std::size_t n = protocol::encode(header, f, key, datagram);
    ASSERT_GT(n, 0U);
    const auto decoded = protocol::decode(std::span<const std::uint8_t>(datagram).first(n), ring);
    ASSERT_TRUE(decoded.ok()) << protocol::to_string(decoded.reject);
    const auto* fragment = std::get_if<protocol::FrameFragment>(&decoded.packet.message);
    ASSERT_NE(fragment, nullptr);
    if (assembler.add(*fragment, now_us) == protocol::FrameAssembler::Result::complete) {
      const auto frame = assembler.frame();
      frames.emplace_back(frame.info.frame_id, std::vector<std::uint8_t>(frame.bytes.begin(), frame.bytes.end()));
      recovered += frame.recovered;
    }
  }
};

EmulatedRobotConfig streaming_config(std::shared_ptr<const FrameRecording> rec) {
  EmulatedRobotConfig c;
  c.robot_id = kRobot;
  c.frames = std::move(rec);
  c.frame_rate_hz = 15.0;
  c.pace_kbps = 0;  // each frame whole in the call that finds it due (paced: the tests at the end)
  return c;
}

void accept(EmulatedRobot& robot, std::int64_t now_us) {
  ASSERT_TRUE(robot.tick(now_us));  // the hello
  robot.on_message(protocol::HelloAck{protocol::HelloResult::accepted, 0, 3000}, now_us, now_us);
}

TEST(EmulatedRobotStream, RefusesABadStreamConfiguration) {
  auto rec = std::make_shared<const FrameRecording>(testing::synthetic_recording({100}));
  auto c = streaming_config(rec);
  c.frame_rate_hz = 0.5;
  EXPECT_THROW(EmulatedRobot(c, 0), std::invalid_argument);
  c = streaming_config(rec);
  c.camera_info_period_us = 0;
  EXPECT_THROW(EmulatedRobot(c, 0), std::invalid_argument);
  c = streaming_config(rec);
  c.pace_kbps = 10;  // neither off nor a rate the pacer can carry a fragment at
  EXPECT_THROW(EmulatedRobot(c, 0), std::invalid_argument);
  c = streaming_config(rec);
  c.pace_kbps = 20'000;
  c.pace_burst_us = 0;
  EXPECT_THROW(EmulatedRobot(c, 0), std::invalid_argument);
  FrameRecording empty = *rec;
  empty.frames.clear();
  c = streaming_config(std::make_shared<const FrameRecording>(empty));
  EXPECT_THROW(EmulatedRobot(c, 0), std::invalid_argument);
}

TEST(EmulatedRobotStream, StreamsNothingBeforeAcceptanceOrWithoutARecording) {
  auto rec = std::make_shared<const FrameRecording>(testing::synthetic_recording({100}));
  EmulatedRobot robot(streaming_config(rec), 0);
  int fragments = 0;
  const auto count = [&](const protocol::FrameFragment&) { ++fragments; };
  EXPECT_FALSE(robot.stream(1'000'000, count));
  EmulatedRobotConfig plain;
  plain.robot_id = 5;
  EmulatedRobot no_camera(plain, 0);
  accept(no_camera, 0);
  EXPECT_FALSE(no_camera.stream(1'000'000, count));
  EXPECT_EQ(fragments, 0);
}

TEST(EmulatedRobotStream, SendsItsCameraInfoUntilAcknowledged) {
  auto rec = std::make_shared<const FrameRecording>(testing::synthetic_recording({100}));
  EmulatedRobot robot(streaming_config(rec), 0);
  accept(robot, 0);
  const auto first = robot.tick(0);
  ASSERT_TRUE(first);
  ASSERT_NE(std::get_if<protocol::CameraInfo>(&*first), nullptr);
  EXPECT_EQ(std::get<protocol::CameraInfo>(*first), rec->camera_info);
  ASSERT_TRUE(robot.tick(0));  // then the telemetry that was due too
  for (std::int64_t t = 1'000; t < 250'000; t += 1'000) {  // telemetry at 100 and 200 ms only
    if (const auto m = robot.tick(t)) {
      EXPECT_NE(std::get_if<protocol::Telemetry>(&*m), nullptr) << t;
    }
  }
  const auto again = robot.tick(250'000);  // 250 ms later, not yet acknowledged
  ASSERT_TRUE(again);
  EXPECT_NE(std::get_if<protocol::CameraInfo>(&*again), nullptr);
  robot.on_message(protocol::CameraInfoAck{41}, 0, 250'000);  // another revision: not ours
  robot.on_message(protocol::CameraInfoAck{42}, 0, 250'000);
  EXPECT_EQ(robot.counters().camera_info_acks, 1U);
  for (std::int64_t t = 250'000; t <= 2'000'000; t += 50'000) {
    if (const auto m = robot.tick(t)) {
      EXPECT_EQ(std::get_if<protocol::CameraInfo>(&*m), nullptr) << t;
    }
  }
  EXPECT_EQ(robot.counters().camera_infos_sent, 2U);
}

TEST(EmulatedRobotStream, TheServerReassemblesTheRecordedFramesByteForByteLooping) {
  // Sizes: one fragment, a last fragment of 1 byte (2 * 1170 + 1), and 40 fragments.
  const std::size_t one = protocol::kMaxFragmentDataBytes;
  auto rec = std::make_shared<const FrameRecording>(testing::synthetic_recording({300, 2 * one + 1, 40 * one - 7}));
  EmulatedRobot robot(streaming_config(rec), 0);
  accept(robot, 0);
  Receiver server;
  std::vector<StreamedFrame> sent;
  // 15 Hz: a period of 66 666 us; 1 s in 1 ms ticks gives frames at 0, 66 666, ... 933 324: 15 frames.
  for (std::int64_t t = 0; t < 1'000'000; t += 1'000) {
    if (auto s = robot.stream(t, [&](const protocol::FrameFragment& f) { server.take(f, t); })) sent.push_back(*s);
  }
  ASSERT_EQ(sent.size(), 15U);
  ASSERT_EQ(server.frames.size(), 15U);
  std::uint64_t parity = 0;
  for (std::size_t k = 0; k < sent.size(); ++k) {
    EXPECT_EQ(sent[k].frame_id, k + 1);
    EXPECT_EQ(sent[k].recorded_index, k % 3);  // looping over the three recorded frames
    EXPECT_EQ(server.frames[k].first, k + 1);
    EXPECT_EQ(server.frames[k].second, rec->frames[k % 3].jpeg) << "frame " << k;
    // No loss reported yet: the edge's FEC policy before any report, some parity on every frame.
    const std::size_t data = protocol::fragment_count(rec->frames[k % 3].jpeg.size());
    EXPECT_EQ(sent[k].fragments.data, data);
    EXPECT_EQ(sent[k].fragments.parity, protocol::parity_for(data, -1.0, -1.0, protocol::FecPolicyConfig{}));
    EXPECT_GT(sent[k].fragments.parity, 0U);
    parity += sent[k].fragments.parity;
  }
  EXPECT_EQ(robot.counters().frames_sent, 15U);
  EXPECT_EQ(robot.counters().frames_late, 0U);
  EXPECT_EQ(robot.counters().parity_fragments_sent, parity);
  EXPECT_EQ(server.recovered, 0U);
}

TEST(EmulatedRobotStream, ParityMakesAFrameWholeWhenDataFragmentsAreLost) {
  const std::size_t one = protocol::kMaxFragmentDataBytes;
  auto rec = std::make_shared<const FrameRecording>(testing::synthetic_recording({10 * one + 5, 6 * one}, 9));
  EmulatedRobot robot(streaming_config(rec), 0);
  accept(robot, 0);
  Receiver server;
  int frames = 0;
  for (std::int64_t t = 0; t < 400'000; t += 1'000) {
    std::uint16_t data_dropped = 0;
    // Drop the first three data fragments of every frame: the parity (4 before any loss report, for
  // frames of 6 and 11 fragments) covers them.
    const auto lossy = [&](const protocol::FrameFragment& f) {
      if (f.index < f.count && data_dropped < 3) {
        ++data_dropped;
        return;
      }
      server.take(f, t);
    };
    frames += robot.stream(t, lossy).has_value();
  }
  ASSERT_EQ(frames, 6);  // 0, 66 666, ... 333 330
  ASSERT_EQ(server.frames.size(), 6U);
  EXPECT_EQ(server.recovered, 6U);
  for (std::size_t k = 0; k < server.frames.size(); ++k) {
    EXPECT_EQ(server.frames[k].second, rec->frames[k % 2].jpeg) << "frame " << k;
  }
}

TEST(EmulatedRobotStream, ParityFollowsTheLossTheNodeReports) {
  auto rec = std::make_shared<const FrameRecording>(testing::synthetic_recording({5 * protocol::kMaxFragmentDataBytes}));
  auto c = streaming_config(rec);
  EmulatedRobot robot(c, 0);
  accept(robot, 0);
  const auto nothing = [](const protocol::FrameFragment&) {};
  // Two reports of no loss over 1000 fragments: the loss is measured as 0, and a link that loses
  // nothing gets no parity (the policy's min_parity is for a link that loses anything).
  robot.on_message(protocol::CameraFeedback{1000, 0, 0, std::nullopt}, 0, 0);
  robot.on_message(protocol::CameraFeedback{2000, 0, 0, std::nullopt}, 0, 0);
  const auto s = robot.stream(0, nothing);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->fragments.parity, 0U);
  EXPECT_EQ(s->fragments.data, 5U);
  // Then 100 of 1000 fragments lost in runs of 2: parity again, at least min_parity (2).
  robot.on_message(protocol::CameraFeedback{3000, 100, 50, std::nullopt}, 0, 100'000);
  const auto lossy = robot.stream(100'000, nothing);
  ASSERT_TRUE(lossy);
  EXPECT_GE(lossy->fragments.parity, c.fec_policy.min_parity);
  EXPECT_EQ(robot.counters().camera_feedback, 3U);
  c.fec = false;  // and none with FEC off
  EmulatedRobot plain(c, 0);
  accept(plain, 0);
  const auto p = plain.stream(0, nothing);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->fragments.parity, 0U);
  EXPECT_EQ(p->fragments.data, 5U);
}

TEST(EmulatedRobotStream, ALateTickSendsOneFrameAndRestartsTheSchedule) {
  auto rec = std::make_shared<const FrameRecording>(testing::synthetic_recording({100}));
  EmulatedRobot robot(streaming_config(rec), 0);
  accept(robot, 0);
  const auto nothing = [](const protocol::FrameFragment&) {};
  ASSERT_TRUE(robot.stream(0, nothing));
  EXPECT_FALSE(robot.stream(66'665, nothing));
  ASSERT_TRUE(robot.stream(500'000, nothing));  // seven periods late: one frame
  EXPECT_FALSE(robot.stream(500'000, nothing));  // no burst to catch up
  EXPECT_FALSE(robot.stream(566'665, nothing));
  EXPECT_TRUE(robot.stream(566'666, nothing));   // the schedule restarted at 500 000
  EXPECT_EQ(robot.counters().frames_late, 1U);
  EXPECT_EQ(robot.counters().frames_sent, 3U);
}

TEST(EmulatedRobotStream, PacedFragmentsLeaveOverAFewMillisecondsAndStillReassembleByteForByte) {
  // The default pace: 20 000 kbps (2500 bytes a ms), a 2 ms bucket (5000 bytes). A frame of 16
  // data fragments (19 KB) and its parity, about 22 KB on the wire, leaves over about 22000 / 2500 -
  // 2 ms (the full bucket) = 7 ms; ticks of 250 us.
  const std::size_t one = protocol::kMaxFragmentDataBytes;
  auto rec = std::make_shared<const FrameRecording>(testing::synthetic_recording({16 * one - 100, 3 * one}));
  EmulatedRobotConfig c = streaming_config(rec);
  c.pace_kbps = 20'000;
  c.pace_burst_us = 2'000;
  EmulatedRobot robot(c, 0);
  accept(robot, 0);
  Receiver server;
  std::map<std::uint32_t, std::pair<std::int64_t, std::int64_t>> span_us;  // frame id -> first, last fragment
  std::map<std::uint32_t, std::int64_t> finished_us;
  std::size_t most_in_a_call = 0;
  for (std::int64_t t = 0; t < 1'000'000; t += 250) {
    std::size_t in_call = 0;
    const auto s = robot.stream(t, [&](const protocol::FrameFragment& f) {
      server.take(f, t);
      ++in_call;
      auto [it, fresh] = span_us.try_emplace(f.frame_id, t, t);
      if (!fresh) it->second.second = t;
    });
    most_in_a_call = std::max(most_in_a_call, in_call);
    if (s) finished_us[s->frame_id] = t;
  }
  ASSERT_EQ(server.frames.size(), 15U);
  ASSERT_EQ(finished_us.size(), 15U);
  for (std::size_t k = 0; k < server.frames.size(); ++k) {
    const std::uint32_t id = server.frames[k].first;
    EXPECT_EQ(id, k + 1);
    EXPECT_EQ(server.frames[k].second, rec->frames[k % 2].jpeg) << "frame " << k;
    // Said to have gone at the call of its last fragment; spread over milliseconds, not at once.
    EXPECT_EQ(finished_us[id], span_us[id].second) << id;
    if (k % 2 == 0) {
      const std::int64_t spread = span_us[id].second - span_us[id].first;
      EXPECT_GE(spread, 4'000) << id;
      EXPECT_LE(spread, 10'000) << id;
    }
  }
  // A call sends at most the bucket: 5000 bytes, 4 fragments of about 1200 (and one past its edge).
  EXPECT_LE(most_in_a_call, 5U);
  EXPECT_EQ(robot.counters().frames_replaced, 0U);
}

TEST(EmulatedRobotStream, APaceTooSlowForTheFrameRateReplacesTheWaitingFrameAndSendsWholeFrames) {
  // 64 kbps (8 bytes a ms) cannot carry 15 frames a second of 3 fragments (about 3.6 KB, 450 ms a
  // frame): the frame waiting behind the one leaving is replaced by the newest, as at the edge.
  const std::size_t one = protocol::kMaxFragmentDataBytes;
  auto rec = std::make_shared<const FrameRecording>(testing::synthetic_recording({3 * one}));
  EmulatedRobotConfig c = streaming_config(rec);
  c.pace_kbps = 64;
  c.fec = false;
  EmulatedRobot robot(c, 0);
  accept(robot, 0);
  Receiver server;
  std::vector<StreamedFrame> finished;
  for (std::int64_t t = 0; t < 2'000'000; t += 1'000) {
    if (auto s = robot.stream(t, [&](const protocol::FrameFragment& f) { server.take(f, t); })) finished.push_back(*s);
  }
  // 2 s at 8 bytes a ms: 16 KB, about 4 frames whole; 30 frames were due.
  EXPECT_GE(finished.size(), 3U);
  EXPECT_LE(finished.size(), 6U);
  EXPECT_EQ(server.frames.size(), finished.size());
  for (std::size_t k = 0; k < finished.size(); ++k) {
    EXPECT_EQ(server.frames[k].first, finished[k].frame_id);
    EXPECT_EQ(server.frames[k].second, rec->frames[0].jpeg);
  }
  EXPECT_EQ(robot.counters().frames_sent, 30U);
  EXPECT_GE(robot.counters().frames_replaced, 20U);
}

}  // namespace
}  // namespace fogbot::sim
