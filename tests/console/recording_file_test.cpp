#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "console/recording_file.hpp"

namespace fogbot::console {
namespace {

std::shared_ptr<const std::string> json(const char* text) { return std::make_shared<const std::string>(text); }

TEST(RecordingFile, WithoutAPathTakesNothing) {
  RecordingFile recording("", 1024);
  for (const SessionChannel channel : kSessionChannels) EXPECT_FALSE(recording.takes(channel));
  recording.take(SessionChannel::log, 1, json("{}"));
  EXPECT_EQ(recording.messages(), 0U);
  recording.close();
}

TEST(RecordingFile, CountsWhatItWroteAndKeepsTheCountAfterClose) {
  const auto path = std::filesystem::temp_directory_path() / "fogbot_recording_file_test.mcap";
  {
    RecordingFile recording(path.string(), 1 << 20);
    for (const SessionChannel channel : kSessionChannels) EXPECT_TRUE(recording.takes(channel));
    recording.take(SessionChannel::log, 1, json("{}"));
    recording.take(SessionChannel::command, 2, json("{}"));
    recording.take(SessionChannel::telemetry, 3, json("{}"));
    EXPECT_EQ(recording.messages(), 3U);
    recording.close();
    EXPECT_EQ(recording.messages(), 3U);
    EXPECT_FALSE(recording.takes(SessionChannel::log));
    recording.take(SessionChannel::log, 4, json("{}"));  // ignored
    EXPECT_EQ(recording.messages(), 3U);
  }
  // MCAP ends with its 8-byte magic: \x89MCAP0\r\n.
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GE(bytes.size(), 8U);
  EXPECT_EQ(bytes.substr(bytes.size() - 8), std::string("\x89MCAP0\r\n"));
  std::filesystem::remove(path);
}

TEST(RecordingFile, AnUnwritablePathThrows) {
  EXPECT_THROW(RecordingFile("/nonexistent-dir/x.mcap", 1024), std::runtime_error);
}

}  // namespace
}  // namespace fogbot::console
