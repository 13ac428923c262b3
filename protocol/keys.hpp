#pragma once
// Pre-shared keys, one per robot or operator, shared with the server. Key files are text, must not be
// readable by group or others, and their key bytes are never logged.
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "protocol/messages.hpp"

namespace fogbot::protocol {

inline constexpr std::size_t kKeyBytes = 32;

/// A 256-bit HMAC key. Wiped on destruction.
struct Key {
  std::array<std::uint8_t, kKeyBytes> bytes{};
  ~Key();
  Key() = default;
  Key(const Key&) = default;
  Key& operator=(const Key&) = default;
};

/// One key file: which peer it belongs to, its role, and the key.
struct KeyFile {
  std::uint32_t id = 0;
  PeerRole role = PeerRole::robot;
  Key key;
};

/// A fresh random key from libsodium's CSPRNG.
Key generate_key();

/// Writes a key file with mode 0600 (refuses to overwrite unless `overwrite`). Throws std::runtime_error.
void write_key_file(const std::filesystem::path& path, const KeyFile& file, bool overwrite);

/// Reads a key file; throws std::runtime_error naming the file and the line on any problem, and when the
/// file is readable by group or others ("chmod 600 it").
KeyFile read_key_file(const std::filesystem::path& path);

/// Parses key-file text (used by read_key_file and the tests). Throws std::invalid_argument.
KeyFile parse_key_file(const std::string& text, const std::string& origin);

const char* to_string(PeerRole role);
std::optional<PeerRole> parse_role(const std::string& text);

/// The keys a receiver accepts, by sender id.
class Keyring {
 public:
  void add(std::uint32_t id, PeerRole role, const Key& key);
  [[nodiscard]] const Key* find(std::uint32_t id) const;
  [[nodiscard]] std::optional<PeerRole> role_of(std::uint32_t id) const;
  [[nodiscard]] std::size_t size() const { return entries_.size(); }
  /// The ids whose key has this role, in increasing order.
  [[nodiscard]] std::vector<std::uint32_t> ids_of(PeerRole role) const;
  /// Loads every *.key file of a directory. Throws std::runtime_error on a bad file or a duplicate id.
  static Keyring load_directory(const std::filesystem::path& dir);

 private:
  struct Entry {
    PeerRole role;
    Key key;
  };
  std::map<std::uint32_t, Entry> entries_;
};

}  // namespace fogbot::protocol
