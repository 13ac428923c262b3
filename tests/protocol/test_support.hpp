#pragma once
// Shared fixtures of the protocol tests: a fixed key and an encoder helper.
#include <cstdint>
#include <string>
#include <vector>

#include "protocol/codec.hpp"
#include "protocol/keys.hpp"

namespace fogbot::protocol::test {

/// Key bytes 0x00, 0x01, ..., 0x1f: fixed so that golden vectors are reproducible.
inline Key fixed_key() {
  Key key;
  for (std::size_t i = 0; i < key.bytes.size(); ++i) key.bytes[i] = static_cast<std::uint8_t>(i);
  return key;
}

inline Keyring ring_with(std::uint32_t id, const Key& key) {
  Keyring ring;
  ring.add(id, PeerRole::robot, key);
  return ring;
}

inline std::vector<std::uint8_t> encode_vec(const Header& h, const Message& m, const Key& key) {
  std::vector<std::uint8_t> out(kMaxDatagramBytes);
  out.resize(encode(h, m, key, out));
  return out;
}

inline std::string to_hex(const std::vector<std::uint8_t>& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (auto b : bytes) {
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

}  // namespace fogbot::protocol::test
