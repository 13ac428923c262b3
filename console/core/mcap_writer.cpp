#include "console/core/mcap_writer.hpp"

#include <array>
#include <cstring>

namespace fogbot::console {
namespace {

constexpr std::uint16_t kMaxIds = 1024;

std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}

}  // namespace

std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes) {
  static const auto table = make_crc_table();
  std::uint32_t c = crc ^ 0xFFFFFFFFU;
  for (const std::uint8_t b : bytes) c = table[(c ^ b) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

std::string base64_encode(std::span<const std::uint8_t> bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t v = static_cast<std::uint32_t>(bytes[i]) << 16 |
                            static_cast<std::uint32_t>(bytes[i + 1]) << 8 | bytes[i + 2];
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest == 1) {
    const std::uint32_t v = static_cast<std::uint32_t>(bytes[i]) << 16;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += "==";
  } else if (rest == 2) {
    const std::uint32_t v =
        static_cast<std::uint32_t>(bytes[i]) << 16 | static_cast<std::uint32_t>(bytes[i + 1]) << 8;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += '=';
  }
  return out;
}

static std::size_t string_bytes(std::string_view s) { return 4 + s.size(); }

McapWriter::McapWriter(std::ostream& out, std::string_view profile, std::string_view library)
    : out_(out) {
  write_raw(std::span<const std::uint8_t>(kMcapMagic, sizeof kMcapMagic));
  begin_record(mcap_opcode::header, string_bytes(profile) + string_bytes(library));
  put_string(profile);
  put_string(library);
}

void McapWriter::write_raw(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return;
  out_.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  crc_ = crc32_update(crc_, bytes);
  bytes_ += bytes.size();
}

void McapWriter::put_string(std::string_view s) {
  put(static_cast<std::uint32_t>(s.size()));
  write_raw(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
}

void McapWriter::begin_record(std::uint8_t opcode, std::size_t body_bytes) {
  put(opcode);
  put(static_cast<std::uint64_t>(body_bytes));
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding,
                                     std::string_view data) {
  if (finished_ || schemas_ >= kMaxIds) return 0;
  const auto id = static_cast<std::uint16_t>(++schemas_);
  begin_record(mcap_opcode::schema,
               2 + string_bytes(name) + string_bytes(encoding) + string_bytes(data));
  put(id);
  put_string(name);
  put_string(encoding);
  put_string(data);  // uint32 length + bytes, the same layout as a string
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string_view topic,
                                      std::string_view message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  if (finished_ || channel_sequence_.size() >= kMaxIds || schema_id > schemas_) return 0;
  const auto id = static_cast<std::uint16_t>(channel_sequence_.size() + 1);
  channel_sequence_.push_back(0);
  std::size_t map_bytes = 0;
  for (const auto& [key, value] : metadata) map_bytes += string_bytes(key) + string_bytes(value);
  begin_record(mcap_opcode::channel,
               4 + string_bytes(topic) + string_bytes(message_encoding) + 4 + map_bytes);
  put(id);
  put(schema_id);
  put_string(topic);
  put_string(message_encoding);
  put(static_cast<std::uint32_t>(map_bytes));
  for (const auto& [key, value] : metadata) {
    put_string(key);
    put_string(value);
  }
  return id;
}

McapResult McapWriter::write_message(std::uint16_t channel_id, std::uint64_t log_time_ns,
                                     std::uint64_t publish_time_ns,
                                     std::span<const std::uint8_t> data) {
  if (finished_) return McapResult::finished;
  if (channel_id == 0 || channel_id > channel_sequence_.size()) return McapResult::unknown_channel;
  begin_record(mcap_opcode::message, 2 + 4 + 8 + 8 + data.size());
  put(channel_id);
  put(channel_sequence_[channel_id - 1U]++);
  put(log_time_ns);
  put(publish_time_ns);
  write_raw(data);
  ++messages_;
  return out_.good() ? McapResult::ok : McapResult::stream_error;
}

McapResult McapWriter::write_message(std::uint16_t channel_id, std::uint64_t log_time_ns,
                                     std::string_view data) {
  return write_message(channel_id, log_time_ns, log_time_ns,
                       std::span<const std::uint8_t>(
                           reinterpret_cast<const std::uint8_t*>(data.data()), data.size()));
}

McapResult McapWriter::finish() {
  if (finished_) return McapResult::finished;
  const std::uint32_t data_crc = crc_;  // everything before the DataEnd record
  begin_record(mcap_opcode::data_end, 4);
  put(data_crc);
  begin_record(mcap_opcode::footer, 8 + 8 + 4);
  put(std::uint64_t{0});  // summary_start: no summary section
  put(std::uint64_t{0});  // summary_offset_start
  put(std::uint32_t{0});  // summary_crc
  write_raw(std::span<const std::uint8_t>(kMcapMagic, sizeof kMcapMagic));
  finished_ = true;
  out_.flush();
  return out_.good() ? McapResult::ok : McapResult::stream_error;
}

}  // namespace fogbot::console
