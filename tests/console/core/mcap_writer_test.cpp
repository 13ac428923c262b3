#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include <nlohmann/json.hpp>

#include "console/core/mcap_writer.hpp"
#include "console/core/recording.hpp"
#include "console/core/session_records.hpp"

namespace fogbot::console {
namespace {

std::span<const std::uint8_t> as_bytes(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  // The CRC-32 check value of "123456789" is 0xCBF43926; computing in two parts gives the same.
  EXPECT_EQ(crc32_update(0, as_bytes("123456789")), 0xCBF43926U);
  EXPECT_EQ(crc32_update(crc32_update(0, as_bytes("1234")), as_bytes("56789")), 0xCBF43926U);
  EXPECT_EQ(crc32_update(0, {}), 0U);
}

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(base64_encode(as_bytes("")), "");
  EXPECT_EQ(base64_encode(as_bytes("f")), "Zg==");
  EXPECT_EQ(base64_encode(as_bytes("fo")), "Zm8=");
  EXPECT_EQ(base64_encode(as_bytes("foo")), "Zm9v");
  EXPECT_EQ(base64_encode(as_bytes("foob")), "Zm9vYg==");
  EXPECT_EQ(base64_encode(as_bytes("foobar")), "Zm9vYmFy");
  const std::uint8_t high[3] = {0xFF, 0xFE, 0xFD};
  EXPECT_EQ(base64_encode(high), "//79");
}

/// A tiny independent reader of the record stream for the byte-level checks.
struct Record {
  std::uint8_t opcode;
  std::string body;
};

std::uint64_t le(const std::string& s, std::size_t at, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(s[at + i])) << (8 * i);
  return v;
}

std::vector<Record> records_of(const std::string& file) {
  std::vector<Record> out;
  std::size_t at = 8;
  while (at + 9 <= file.size() - 8) {
    const auto opcode = static_cast<std::uint8_t>(file[at]);
    const auto length = le(file, at + 1, 8);
    out.push_back(Record{opcode, file.substr(at + 9, length)});
    at += 9 + length;
  }
  EXPECT_EQ(at, file.size() - 8);  // records end exactly at the closing magic
  return out;
}

TEST(McapWriter, WritesTheSpecRecordSequence) {
  std::ostringstream out;
  McapWriter writer(out, "", "test");
  const auto schema = writer.add_schema("s", "jsonschema", "{}");
  EXPECT_EQ(schema, 1);
  const auto channel = writer.add_channel(schema, "/t", "json", {{"k", "v"}});
  EXPECT_EQ(channel, 1);
  EXPECT_EQ(writer.write_message(channel, 5, "{\"a\":1}"), McapResult::ok);
  EXPECT_EQ(writer.write_message(channel, 6, "{\"a\":2}"), McapResult::ok);
  EXPECT_EQ(writer.write_message(9, 7, "{}"), McapResult::unknown_channel);
  EXPECT_EQ(writer.finish(), McapResult::ok);
  EXPECT_EQ(writer.finish(), McapResult::finished);
  EXPECT_EQ(writer.write_message(channel, 8, "{}"), McapResult::finished);

  const std::string file = out.str();
  ASSERT_GT(file.size(), 16U);
  EXPECT_EQ(std::memcmp(file.data(), kMcapMagic, 8), 0);
  EXPECT_EQ(std::memcmp(file.data() + file.size() - 8, kMcapMagic, 8), 0);
  const auto records = records_of(file);
  ASSERT_EQ(records.size(), 7U);  // Header Schema Channel Message Message DataEnd Footer
  const std::uint8_t expected[] = {0x01, 0x03, 0x04, 0x05, 0x05, 0x0F, 0x02};
  for (std::size_t i = 0; i < 7; ++i) EXPECT_EQ(records[i].opcode, expected[i]) << i;
  // Header: profile "" (4-byte zero length) then library "test".
  EXPECT_EQ(records[0].body, std::string("\0\0\0\0\4\0\0\0test", 12));
  // Channel: id 1, schema 1, "/t", "json", metadata map of 4+1+4+1 = 10 bytes.
  EXPECT_EQ(le(records[2].body, 0, 2), 1U);
  EXPECT_EQ(le(records[2].body, 2, 2), 1U);
  EXPECT_EQ(le(records[2].body, 4 + 6 + 8, 4), 10U);
  // Messages: sequence 0 then 1, log time 5 then 6, the JSON bytes after the 22-byte prefix.
  EXPECT_EQ(le(records[3].body, 2, 4), 0U);
  EXPECT_EQ(le(records[4].body, 2, 4), 1U);
  EXPECT_EQ(le(records[4].body, 6, 8), 6U);
  EXPECT_EQ(records[4].body.substr(22), "{\"a\":2}");
  // DataEnd's CRC covers every byte before the DataEnd record.
  const std::size_t data_end_at = file.size() - 8 - (9 + 20) - (9 + 4);
  EXPECT_EQ(le(records[5].body, 0, 4),
            crc32_update(0, as_bytes(std::string_view(file).substr(0, data_end_at))));
  EXPECT_EQ(records[6].body, std::string(20, '\0'));
}

TEST(McapWriter, ChannelNeedsAKnownSchema) {
  std::ostringstream out;
  McapWriter writer(out, "", "test");
  EXPECT_EQ(writer.add_channel(3, "/x", "json"), 0);
}

TEST(SessionRecorder, WritesEverySessionChannelWithItsSchema) {
  std::ostringstream out;
  SessionRecorder recorder(out);
  Command drive;
  drive.kind = CommandKind::drive;
  drive.drive.linear_mps = 0.25;
  EXPECT_EQ(recorder.record(SessionChannel::command, 1'000, command_record(drive).dump()), McapResult::ok);
  const std::uint8_t jpeg[4] = {0xFF, 0xD8, 0xFF, 0xD9};
  EXPECT_EQ(recorder.record(SessionChannel::camera, 1'500'000'002ULL,
                            compressed_image_record(1'500'000'002ULL, "camera", jpeg).dump()),
            McapResult::ok);
  EXPECT_EQ(recorder.finish(), McapResult::ok);
  const auto records = records_of(out.str());
  int schemas = 0, channels = 0, messages = 0;
  std::string camera_json, first_schema;
  for (const auto& r : records) {
    schemas += r.opcode == 0x03;
    if (r.opcode == 0x03 && first_schema.empty()) first_schema = r.body;
    channels += r.opcode == 0x04;
    if (r.opcode == 0x05) {
      ++messages;
      // Message body: channel id u16, sequence u32, log time u64, publish time u64 = 22 bytes.
      if (messages == 2) camera_json = r.body.substr(22);
    }
  }
  EXPECT_EQ(schemas, static_cast<int>(kSessionChannelCount));
  EXPECT_EQ(channels, static_cast<int>(kSessionChannelCount));
  EXPECT_EQ(messages, 2);
  // The first Schema record is the command channel's: id 1, then its name and encoding.
  EXPECT_NE(first_schema.find("fogbot.console.Command"), std::string::npos);
  EXPECT_NE(first_schema.find("jsonschema"), std::string::npos);
  const auto image = nlohmann::json::parse(camera_json);
  EXPECT_EQ(image["format"], "jpeg");
  EXPECT_EQ(image["data"], "/9j/2Q==");  // base64 of FF D8 FF D9
  EXPECT_EQ(image["timestamp"]["sec"], 1);
  EXPECT_EQ(image["timestamp"]["nsec"], 500'000'002);
}

TEST(SessionRecorder, StopsAtItsSizeBoundAndStaysValid) {
  // A 1 byte bound: the header and schemas already exceed it, so every message is dropped, and the
  // file still ends with DataEnd, Footer and the magic.
  std::ostringstream out;
  SessionRecorder recorder(out, "bounded", 1);
  Command stop;
  stop.kind = CommandKind::stop;
  EXPECT_EQ(recorder.record(SessionChannel::command, 1, command_record(stop).dump()), McapResult::too_many);
  EXPECT_EQ(recorder.record(SessionChannel::log, 2, "{}"), McapResult::too_many);
  EXPECT_EQ(recorder.dropped(), 2U);
  EXPECT_EQ(recorder.messages(), 0U);
  EXPECT_EQ(recorder.finish(), McapResult::ok);
  const auto records = records_of(out.str());
  ASSERT_GE(records.size(), 2U);
  EXPECT_EQ(records[records.size() - 2].opcode, 0x0F);
  EXPECT_EQ(records.back().opcode, 0x02);
}

}  // namespace
}  // namespace fogbot::console
