#include "sim/emulator/frame_recording.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include "tests/sim/emulator/recording_fixture.hpp"

namespace fogbot::sim {
namespace {

using testing::synthetic_recording;

/// The reason decode_recording gives for `bytes` ("" when it takes them).
std::string refusal(const std::vector<std::uint8_t>& bytes) {
  try {
    decode_recording(bytes);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

/// Rewrites the checksum after an edit, so that the edited field itself is what the decoder judges.
void reseal(std::vector<std::uint8_t>& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i + 8 < bytes.size(); ++i) {
    h ^= bytes[i];
    h *= 0x100000001b3ULL;
  }
  for (std::size_t i = 0; i < 8; ++i) bytes[bytes.size() - 8 + i] = static_cast<std::uint8_t>(h >> (8 * i));
}

TEST(FrameRecording, RoundTripsEveryField) {
  const FrameRecording rec = synthetic_recording({100, 3000, 20'000});
  const auto bytes = encode_recording(rec);
  // 8 magic + 2 version + 2 + 2 + 4 period + 2 + 60 CameraInfo + 4 count + 3 * 8 + frames + 8 checksum.
  EXPECT_EQ(bytes.size(), 8U + 2 + 2 + 2 + 4 + 2 + 60 + 4 + 3 * 8 + 100 + 3000 + 20'000 + 8);
  EXPECT_EQ(decode_recording(bytes), rec);
}

TEST(FrameRecording, SavesAndLoadsAFile) {
  const auto path = std::filesystem::temp_directory_path() / ("fogbot-rec-test-" + std::to_string(::getpid()) + ".fbrec");
  const FrameRecording rec = synthetic_recording({500, 1500});
  save_recording(path, rec);
  EXPECT_EQ(load_recording(path), rec);
  std::filesystem::remove(path);
  try {
    load_recording(path);
    FAIL() << "a missing file loaded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
}

TEST(FrameRecording, RefusesWhatIsNotARecordingWithTheReason) {
  const auto good = encode_recording(synthetic_recording({100, 2000}));
  EXPECT_EQ(refusal(good), "");
  EXPECT_NE(refusal({}).find("no FBCAMREC magic"), std::string::npos);
  auto bytes = good;
  bytes[0] = 'X';
  EXPECT_NE(refusal(bytes).find("no FBCAMREC magic"), std::string::npos);
  bytes = good;
  bytes[8] = 2;  // version 2, little-endian u16 after the magic
  EXPECT_NE(refusal(bytes).find("version 2 (this build reads version 1)"), std::string::npos) << refusal(bytes);
  bytes = good;
  bytes.resize(bytes.size() - 100);
  EXPECT_NE(refusal(bytes).find("checksum mismatch"), std::string::npos);
  bytes = good;
  bytes[200] ^= 0x40;  // inside frame 1
  EXPECT_NE(refusal(bytes).find("checksum mismatch"), std::string::npos);
  bytes = good;
  bytes.insert(bytes.end() - 8, 3, 0);  // three bytes after the last frame, resealed
  reseal(bytes);
  EXPECT_NE(refusal(bytes).find("3 bytes after the last frame"), std::string::npos) << refusal(bytes);
}

TEST(FrameRecording, RefusesBadFieldsWithTheFieldsName) {
  const auto good = encode_recording(synthetic_recording({100, 2000}));
  // Offsets: magic 0..7, version 8, width 10, height 12, period 14, info length 18, info 20..79
  // (revision 20, width 24, height 26, fx 28 ...), frame count 80, frame 0 at 84.
  auto bytes = good;
  bytes[14] = bytes[15] = bytes[16] = bytes[17] = 0;  // frame_period_us 0
  reseal(bytes);
  EXPECT_NE(refusal(bytes).find("frame_period_us"), std::string::npos) << refusal(bytes);
  bytes = good;
  bytes[28] = bytes[29] = bytes[30] = bytes[31] = 0;  // fx 0.0f
  reseal(bytes);
  EXPECT_NE(refusal(bytes).find("camera_info refused by the protocol's decoder"), std::string::npos) << refusal(bytes);
  bytes = good;
  bytes[80] = bytes[81] = bytes[82] = bytes[83] = 0;  // no frames
  reseal(bytes);
  EXPECT_NE(refusal(bytes).find("frame_count must be 1..4096"), std::string::npos) << refusal(bytes);
  bytes = good;
  bytes[84 + 8] = 0x00;  // frame 0's first byte: no SOI
  reseal(bytes);
  EXPECT_NE(refusal(bytes).find("frame 0 does not start with a JPEG SOI marker"), std::string::npos) << refusal(bytes);
  bytes = good;
  bytes[84 + 6] = 0x01;  // frame 0's length 65 636: past the end of the file
  reseal(bytes);
  EXPECT_NE(refusal(bytes).find("truncated in frame 0"), std::string::npos) << refusal(bytes);
}

TEST(FrameRecording, ValidateNamesTheBadField) {
  FrameRecording rec = synthetic_recording({100});
  rec.frames.clear();
  EXPECT_THROW(encode_recording(rec), std::invalid_argument);
  rec = synthetic_recording({100, 100});
  rec.frames[1].capture_offset_us = 0;
  rec.frames[0].capture_offset_us = 5;
  EXPECT_THROW(rec.validate(), std::invalid_argument);
  rec = synthetic_recording({100});
  rec.frames[0].jpeg.assign(kMaxRecordedFrameBytes + 1, 0xFF);
  EXPECT_THROW(rec.validate(), std::invalid_argument);
  rec = synthetic_recording({100});
  rec.width_px = 8;
  EXPECT_THROW(rec.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::sim
