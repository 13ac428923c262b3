#pragma once
// A minimal MCAP writer (https://mcap.dev/spec, format version "0"): magic, Header, Schema, Channel
// and Message records, DataEnd with the data section's CRC-32, an empty-summary Footer and the
// closing magic. No chunks, no summary, no index: Foxglove and @mcap/core read such files in
// streaming mode. Writes into a std::ostream the caller owns.
#include <cstdint>
#include <map>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace fogbot::console {

inline constexpr std::uint8_t kMcapMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

namespace mcap_opcode {
inline constexpr std::uint8_t header = 0x01;
inline constexpr std::uint8_t footer = 0x02;
inline constexpr std::uint8_t schema = 0x03;
inline constexpr std::uint8_t channel = 0x04;
inline constexpr std::uint8_t message = 0x05;
inline constexpr std::uint8_t data_end = 0x0F;
}  // namespace mcap_opcode

/// CRC-32 (IEEE 802.3, the zlib polynomial), continuing from `crc` (0 to start).
std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes);
/// RFC 4648 base64 with padding.
std::string base64_encode(std::span<const std::uint8_t> bytes);

enum class McapResult : std::uint8_t { ok, finished, unknown_channel, unknown_schema, stream_error, too_many };

class McapWriter {
 public:
  /// Writes the magic and the Header record.
  McapWriter(std::ostream& out, std::string_view profile, std::string_view library);

  /// Returns the new schema id (1-based), or 0 when finished/full.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  /// Returns the new channel id (0-based ids are allowed by the spec; ours start at 1), 0 on error.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  McapResult write_message(std::uint16_t channel_id, std::uint64_t log_time_ns,
                           std::uint64_t publish_time_ns, std::span<const std::uint8_t> data);
  McapResult write_message(std::uint16_t channel_id, std::uint64_t log_time_ns,
                           std::string_view data);
  /// Writes DataEnd, Footer and the closing magic. Further writes return McapResult::finished.
  McapResult finish();

  [[nodiscard]] std::uint64_t messages() const { return messages_; }
  [[nodiscard]] std::uint64_t bytes_written() const { return bytes_; }
  [[nodiscard]] bool finished() const { return finished_; }

 private:
  void begin_record(std::uint8_t opcode, std::size_t body_bytes);
  template <typename T>
  void put(T value) {
    std::uint8_t bytes[sizeof(T)];
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      bytes[i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(value) >> (8 * i));
    }
    write_raw(std::span<const std::uint8_t>(bytes, sizeof(T)));
  }
  void put_string(std::string_view s);
  void write_raw(std::span<const std::uint8_t> bytes);

  std::ostream& out_;
  std::uint32_t crc_ = 0;
  std::uint64_t bytes_ = 0;
  std::uint64_t messages_ = 0;
  bool finished_ = false;
  std::uint16_t schemas_ = 0;
  std::vector<std::uint32_t> channel_sequence_;  // index = channel id - 1
};

}  // namespace fogbot::console
