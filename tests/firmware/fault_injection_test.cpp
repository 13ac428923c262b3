// Faults on the byte stream (dropped bytes, flipped bits, truncated and concatenated frames, noise
// bursts), seeded: nothing corrupted is obeyed, every lost frame is counted, and every frame the
// faults did not touch arrives, so the link recovers at the next frame.
#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <vector>

#include "fogbot_link/controller.h"
#include "sim/serial/byte_stream_faults.hpp"
#include "tests/firmware/link_test_support.hpp"

namespace fogbot::link_test {
namespace {

// A command that differs in every field from every other seq's, so a frame that decoded into the
// wrong values would be seen.
fogbot_link_command command_for(std::uint32_t i) {
  return {static_cast<float>(i % 1000) * 1e-3F - 0.5F, static_cast<float>(i % 777) * 1e-3F, 0.2F + static_cast<float>(i % 100) * 1e-3F,
          static_cast<std::uint8_t>(i % 5), i};
}

Bytes payload_of(const fogbot_link_command& m) {
  std::uint8_t p[FOGBOT_LINK_COMMAND_BYTES];
  fogbot_link_pack_command(&m, p);
  return Bytes(p, p + sizeof p);
}

struct Outcome {
  std::uint32_t sent = 0, accepted = 0, lost = 0, lost_runs = 0, faulted = 0;
  fogbot_link_counters counters{};
  std::map<sim::ByteFault, std::uint32_t> faults;
};

// Sends `frames` commands through the faults into a decoder and a controller and checks every frame.
Outcome run(double rate, std::uint64_t seed, std::uint32_t frames) {
  sim::ByteStreamFaults faults(sim::ByteFaultConfig{rate, 32, seed});
  StreamDecoder decoder;
  fogbot_controller controller;
  fogbot_controller_config config;
  fogbot_controller_default_config(&config);
  config.max_linear_mps = 1.0F;  // nothing here is clamped: command_for stays within the limits
  EXPECT_EQ(fogbot_controller_init(&controller, &config, 0), nullptr);
  Outcome o;
  std::vector<bool> touched(frames + 1, false);
  std::vector<bool> arrived(frames + 1, false);
  for (std::uint32_t i = 0; i <= frames; ++i) {
    const fogbot_link_command sent = command_for(i);
    const Bytes clean = encode_command(static_cast<std::uint16_t>(i), sent);
    // The first and the last frame go through clean: drops are counted between good frames (frames
    // lost before the first good one are unknowable to a receiver).
    const bool clean_one = i == 0 || i == frames;
    const Bytes wire = clean_one ? clean : faults.apply(clean);
    const sim::ByteFault fault = clean_one ? sim::ByteFault::none : faults.last();
    if (fault != sim::ByteFault::none) {
      ++o.faults[fault];
      touched[i] = true;
      if (fault == sim::ByteFault::concatenate && i + 1 <= frames) touched[i + 1] = true;
    }
    for (const Frame& f : decoder.feed(wire)) {
      // Nothing corrupted is obeyed: an accepted frame is exactly a frame that was sent.
      EXPECT_EQ(f.payload, payload_of(command_for(f.seq))) << "seq " << f.seq;
      arrived[f.seq] = true;
      ++o.accepted;
    }
    fogbot_controller_receive(&controller, wire.data(), wire.size(), i * 5000u);
    if (controller.counters.commands > 0) {
      // What the controller follows is a command that was sent, for the sequence it came with.
      const fogbot_link_command expected = command_for(controller.command_seq);
      EXPECT_EQ(controller.command.linear_mps, expected.linear_mps);
      EXPECT_EQ(controller.command.yaw_rate_radps, expected.yaw_rate_radps);
      EXPECT_EQ(controller.command.height_m, expected.height_m);
      EXPECT_EQ(controller.command.arm_seq, expected.arm_seq);
    }
  }
  o.sent = frames + 1;
  bool in_run = false;
  for (std::uint32_t i = 0; i <= frames; ++i) {
    if (touched[i]) ++o.faulted;
    // Recovery at the next frame: every frame no fault touched arrived.
    EXPECT_TRUE(arrived[i] || touched[i]) << "frame " << i << " was not hit but did not arrive";
    if (!arrived[i]) {
      ++o.lost;
      if (!in_run) ++o.lost_runs;
    }
    in_run = !arrived[i];
  }
  o.counters = decoder.counters();
  // Every lost frame is counted as a drop by the next good frame's sequence number.
  EXPECT_EQ(o.accepted + o.counters.drops, o.sent);
  EXPECT_EQ(o.counters.drops, o.lost);
  // Every run of lost frames showed up as at least one discarded frame, and ended in a resync.
  const std::uint32_t discarded = o.counters.crc_errors + o.counters.framing_errors + o.counters.bad_frames;
  EXPECT_GE(discarded, o.lost_runs);
  EXPECT_GE(o.counters.resyncs, o.lost_runs);
  // The controller's decoder saw the same stream: the same counts.
  EXPECT_EQ(controller.decoder.counters.frames, o.accepted);
  EXPECT_EQ(controller.decoder.counters.drops, o.lost);
  EXPECT_EQ(controller.counters.commands, o.accepted);
  EXPECT_EQ(controller.counters.commands_rejected, 0u);
  return o;
}

TEST(LinkFaultInjection, EveryKindOfFaultAtOneInFiveFrames) {
  // 20000 frames, one in five hit: about 4000 faults, some 800 of each kind.
  const Outcome o = run(0.2, 42, 20000);
  EXPECT_GT(o.faulted, 3500u);
  for (auto kind : {sim::ByteFault::drop_byte, sim::ByteFault::flip_bit, sim::ByteFault::truncate,
                    sim::ByteFault::concatenate, sim::ByteFault::noise_burst}) {
    EXPECT_GT(o.faults.at(kind), 600u) << sim::to_string(kind);
  }
  EXPECT_GT(o.lost, 2000u);  // most faults cost their frame ...
  EXPECT_LT(o.lost, o.faulted);  // ... but a lost delimiter alone, or noise between frames, costs none
  EXPECT_GT(o.counters.crc_errors, 500u);
  EXPECT_GT(o.counters.framing_errors, 500u);
}

TEST(LinkFaultInjection, EveryFrameHitStillRecoversAtTheNextCleanOne) {
  // Every write but the first and last hit: whatever survives is exact, and the clean last frame is
  // taken.
  const Outcome o = run(1.0, 7, 2000);
  EXPECT_GE(o.accepted, 1u);
}

TEST(LinkFaultInjection, ACleanStreamLosesNothing) {
  const Outcome o = run(0.0, 1, 5000);
  EXPECT_EQ(o.accepted, o.sent);
  EXPECT_EQ(o.counters.resyncs, 0u);
  EXPECT_EQ(o.counters.crc_errors + o.counters.framing_errors, 0u);
}

TEST(ByteStreamFaults, RefusesABadConfigurationAndRepeatsForASeed) {
  EXPECT_THROW(sim::ByteStreamFaults(sim::ByteFaultConfig{1.5, 32, 1}), std::invalid_argument);
  EXPECT_THROW(sim::ByteStreamFaults(sim::ByteFaultConfig{0.5, 0, 1}), std::invalid_argument);
  sim::ByteStreamFaults a(sim::ByteFaultConfig{0.5, 32, 9}), b(sim::ByteFaultConfig{0.5, 32, 9});
  const Bytes frame = encode_command(1, command_for(1));
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.apply(frame), b.apply(frame));
  EXPECT_EQ(a.counters().hit, b.counters().hit);
  EXPECT_GT(a.counters().hit, 30u);  // about 50 of 100
}

}  // namespace
}  // namespace fogbot::link_test
