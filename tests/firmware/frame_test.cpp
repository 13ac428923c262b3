// The frame layout byte by byte (golden frames written out by hand from docs/balancer_link.md and
// checked against an independent encoder), and the stream decoder's verdicts and counters.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <vector>

#include "fogbot_link/decoder.h"
#include "fogbot_link/frame.h"
#include "fogbot_link/messages.h"
#include "tests/firmware/link_test_support.hpp"

namespace fogbot::link_test {
namespace {

// Command {linear 0.25, yaw -0.5, height 0.34, grasp, arm_seq 7} as frame seq 0x0102.
const Bytes kGoldenCommand{0x00, 0x05, 0x01, 0x01, 0x02, 0x01, 0x01, 0x03, 0x80, 0x3E, 0x01, 0x01, 0x08, 0xBF,
                           0x7B, 0x14, 0xAE, 0x3E, 0x01, 0x07, 0x01, 0x01, 0x05, 0xF6, 0x01, 0x0A, 0x06, 0x00};

TEST(LinkFrame, GoldenCommandFrame) {
  // Unstuffed: 01 (version) 01 (command) 02 01 (seq 0x0102) | 00 00 80 3E (0.25f) 00 00 00 BF (-0.5f)
  // 7B 14 AE 3E (0.34f) 01 (grasp) 07 00 00 00 (arm_seq) | the CRC-32C of those 21 bytes. COBS turns
  // each zero into a code byte: 05 before "01 01 02 01", 01 for the second zero of 0.25f, and so on.
  const fogbot_link_command m{0.25F, -0.5F, 0.34F, FOGBOT_LINK_ARM_GRASP, 7};
  EXPECT_EQ(encode_command(0x0102, m), kGoldenCommand);
  EXPECT_EQ(kGoldenCommand.size(), 28u);  // 2 delimiters + 1 COBS code + 4 header + 17 payload + 4 CRC
}

TEST(LinkFrame, TheFuzzCorpusHoldsTheGoldenFrame) {
  // The decoder fuzz target's seeds start from frames of the current format.
  std::ifstream in(std::string(FOGBOT_SOURCE_DIR) + "/firmware/fuzz/corpus/command", std::ios::binary);
  ASSERT_TRUE(in);
  EXPECT_EQ(Bytes(std::istreambuf_iterator<char>(in), {}), kGoldenCommand);
}

TEST(LinkFrame, WireSizesOfEachType) {
  // 4 header + payload + 4 CRC, one COBS byte (under 254), two delimiters.
  EXPECT_EQ(encode_command(1, {}).size(), 4u + 17u + 4u + 1u + 2u);
  EXPECT_EQ(encode_state(1, valid_state()).size(), 4u + 42u + 4u + 1u + 2u);
  EXPECT_EQ(encode_stats(1, {}).size(), 4u + 28u + 4u + 1u + 2u);
  EXPECT_EQ(fogbot_link_wire_bytes(FOGBOT_LINK_TYPE_COMMAND), 28u);
  EXPECT_EQ(fogbot_link_wire_bytes(FOGBOT_LINK_TYPE_STATE), 53u);
  EXPECT_EQ(fogbot_link_wire_bytes(FOGBOT_LINK_TYPE_STATS), 39u);
  EXPECT_EQ(fogbot_link_wire_bytes(9), 0u);
}

TEST(LinkFrame, BuildRefusesUnknownTypesWrongLengthsAndSmallBuffers) {
  std::uint8_t payload[FOGBOT_LINK_MAX_PAYLOAD_BYTES] = {};
  std::uint8_t out[FOGBOT_LINK_MAX_WIRE_BYTES];
  EXPECT_EQ(fogbot_link_build_frame(9, 0, payload, 17, out, sizeof out), 0u);
  EXPECT_EQ(fogbot_link_build_frame(FOGBOT_LINK_TYPE_COMMAND, 0, payload, 16, out, sizeof out), 0u);
  EXPECT_EQ(fogbot_link_build_frame(FOGBOT_LINK_TYPE_COMMAND, 0, payload, 17, out, 27), 0u);  // needs 28
  EXPECT_EQ(fogbot_link_build_frame(FOGBOT_LINK_TYPE_COMMAND, 0, payload, 17, out, 28), 28u);
}

TEST(LinkDecoder, DecodesTheGoldenFrame) {
  StreamDecoder d;
  const auto frames = d.feed(kGoldenCommand);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].type, FOGBOT_LINK_TYPE_COMMAND);
  EXPECT_EQ(frames[0].seq, 0x0102);
  fogbot_link_command m{};
  ASSERT_TRUE(fogbot_link_unpack_command(frames[0].payload.data(), frames[0].payload.size(), &m));
  EXPECT_EQ(m.linear_mps, 0.25F);
  EXPECT_EQ(m.yaw_rate_radps, -0.5F);
  EXPECT_EQ(m.height_m, 0.34F);
  EXPECT_EQ(m.arm_action, FOGBOT_LINK_ARM_GRASP);
  EXPECT_EQ(m.arm_seq, 7u);
  EXPECT_EQ(d.counters().frames, 1u);
  EXPECT_EQ(d.counters().bytes, 28u);
  EXPECT_EQ(d.errors(), 0u);
  EXPECT_EQ(d.counters().resyncs, 0u);
}

TEST(LinkDecoder, EachVerdictAndItsCounter) {
  StreamDecoder d;
  // A flipped payload bit: well stuffed, wrong CRC.
  Bytes crc_bad = kGoldenCommand;
  crc_bad[9] ^= 0x04;
  EXPECT_EQ(d.verdicts(crc_bad).back(), FOGBOT_LINK_CRC_ERROR);
  // A code byte pointing past the delimiter: bad stuffing.
  EXPECT_EQ(d.verdicts({0x00, 0x09, 0x01, 0x02, 0x00}).back(), FOGBOT_LINK_FRAMING_ERROR);
  // Well stuffed but shorter than header + CRC (7 bytes).
  EXPECT_EQ(d.verdicts({0x00, 0x08, 1, 2, 3, 4, 5, 6, 7, 0x00}).back(), FOGBOT_LINK_FRAMING_ERROR);
  // 100 non-zero bytes: more than the largest frame.
  Bytes big(100, 0x55);
  big.push_back(0x00);
  EXPECT_EQ(d.verdicts(big).back(), FOGBOT_LINK_OVERSIZE);
  // A good CRC over a header of version 2, and over an unknown type 9, and over a command 1 byte short.
  EXPECT_EQ(d.verdicts(raw_frame({2, 1, 0, 0}, Bytes(17, 1))).back(), FOGBOT_LINK_BAD_VERSION);
  EXPECT_EQ(d.verdicts(raw_frame({1, 9, 0, 0}, Bytes(17, 1))).back(), FOGBOT_LINK_BAD_TYPE);
  EXPECT_EQ(d.verdicts(raw_frame({1, 1, 0, 0}, Bytes(16, 1))).back(), FOGBOT_LINK_BAD_TYPE);
  const fogbot_link_counters& c = d.counters();
  EXPECT_EQ(c.crc_errors, 1u);
  EXPECT_EQ(c.framing_errors, 3u);  // bad stuffing, too short, oversize
  EXPECT_EQ(c.bad_frames, 3u);
  EXPECT_EQ(c.frames, 0u);
  // The next good frame is taken, and counts one resync after the run of discarded ones.
  EXPECT_EQ(d.feed(kGoldenCommand).size(), 1u);
  EXPECT_EQ(c.resyncs, 1u);
}

TEST(LinkDecoder, BackToBackFramesShowOnlyEmptyFramesBetween) {
  StreamDecoder d;
  Bytes stream;
  for (std::uint16_t seq = 10; seq < 15; ++seq) append(stream, encode_command(seq, {}));
  const auto verdicts = d.verdicts(stream);
  int frames = 0, empty = 0;
  for (auto v : verdicts) {
    frames += v == FOGBOT_LINK_FRAME;
    empty += v == FOGBOT_LINK_EMPTY;
  }
  EXPECT_EQ(frames, 5);
  EXPECT_EQ(empty, 5);  // each frame's leading delimiter ends an empty frame (the first one's too)
  EXPECT_EQ(d.errors(), 0u);
  EXPECT_EQ(d.counters().drops, 0u);
}

TEST(LinkDecoder, SequenceGapsAreDropsAndAStepBackIsARestart) {
  StreamDecoder d;
  Bytes stream;
  for (std::uint16_t seq : std::initializer_list<std::uint16_t>{100, 101, 104, 105, 3, 4}) append(stream, encode_command(seq, {}));
  EXPECT_EQ(d.feed(stream).size(), 6u);
  EXPECT_EQ(d.counters().drops, 2u);         // 102 and 103
  EXPECT_EQ(d.counters().seq_restarts, 1u);  // 105 -> 3
}

TEST(LinkDecoder, SequenceWrapsWithoutDrops) {
  StreamDecoder d;
  Bytes stream;
  for (std::uint16_t seq : std::initializer_list<std::uint16_t>{65534, 65535, 0, 1}) append(stream, encode_command(seq, {}));
  EXPECT_EQ(d.feed(stream).size(), 4u);
  EXPECT_EQ(d.counters().drops, 0u);
  EXPECT_EQ(d.counters().seq_restarts, 0u);
}

TEST(LinkDecoder, JoiningMidFrameCostsThatFrameOnly) {
  // A receiver that starts listening in the middle of a frame sees its tail as a bad frame, then
  // every later frame.
  StreamDecoder d;
  Bytes stream = encode_command(1, {});
  stream.erase(stream.begin(), stream.begin() + 10);
  append(stream, encode_command(2, {}));
  append(stream, encode_command(3, {}));
  EXPECT_EQ(d.feed(stream).size(), 2u);
  EXPECT_EQ(d.errors(), 1u);
  EXPECT_EQ(d.counters().resyncs, 1u);
}

}  // namespace
}  // namespace fogbot::link_test
