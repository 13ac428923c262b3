#pragma once
// Little-endian, bounds-checked byte writer and reader for the fogbot datagram format.
// Neither allocates; a reader that runs past its end latches a failure instead of reading out of bounds.
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <type_traits>

namespace fogbot::protocol {

/// Writes little-endian integers and IEEE-754 floats into a fixed buffer. Overflow latches ok() == false.
class WireWriter {
 public:
  explicit WireWriter(std::span<std::uint8_t> out) : out_(out) {}

  template <typename T>
  void put(T value) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    if constexpr (std::is_enum_v<T>) {
      put(static_cast<std::underlying_type_t<T>>(value));
    } else if constexpr (std::is_floating_point_v<T>) {
      using Bits = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
      put(std::bit_cast<Bits>(value));
    } else if constexpr (std::is_same_v<T, bool>) {
      put(static_cast<std::uint8_t>(value ? 1 : 0));
    } else {
      using U = std::make_unsigned_t<T>;
      auto bits = static_cast<U>(value);
      if (!reserve(sizeof(T))) return;
      for (std::size_t i = 0; i < sizeof(T); ++i) {
        out_[pos_ + i] = static_cast<std::uint8_t>(bits >> (8 * i));
      }
      pos_ += sizeof(T);
    }
  }

  void put_bytes(std::span<const std::uint8_t> bytes) {
    if (!reserve(bytes.size())) return;
    if (!bytes.empty()) std::memcpy(out_.data() + pos_, bytes.data(), bytes.size());
    pos_ += bytes.size();
  }

  /// Overwrites a 16-bit value at an earlier position (used for the payload length).
  void patch_u16(std::size_t at, std::uint16_t value) {
    if (at + 2 > pos_) {
      ok_ = false;
      return;
    }
    out_[at] = static_cast<std::uint8_t>(value);
    out_[at + 1] = static_cast<std::uint8_t>(value >> 8);
  }

  [[nodiscard]] std::size_t size() const { return pos_; }
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  bool reserve(std::size_t n) {
    if (!ok_ || n > out_.size() - pos_) {
      ok_ = false;
      return false;
    }
    return true;
  }
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

/// Reads what WireWriter wrote. A read past the end returns zero and latches ok() == false.
class WireReader {
 public:
  explicit WireReader(std::span<const std::uint8_t> in) : in_(in) {}

  template <typename T>
  T get() {
    static_assert(std::is_arithmetic_v<T>);
    if constexpr (std::is_floating_point_v<T>) {
      using Bits = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
      return std::bit_cast<T>(get<Bits>());
    } else if constexpr (std::is_same_v<T, bool>) {
      return get<std::uint8_t>() != 0;
    } else {
      using U = std::make_unsigned_t<T>;
      if (!ok_ || sizeof(T) > in_.size() - pos_) {
        ok_ = false;
        return T{};
      }
      U bits = 0;
      for (std::size_t i = 0; i < sizeof(T); ++i) {
        bits = static_cast<U>(bits | (static_cast<U>(in_[pos_ + i]) << (8 * i)));
      }
      pos_ += sizeof(T);
      return static_cast<T>(bits);
    }
  }

  /// A view of the next n bytes (empty and failed when fewer remain).
  std::span<const std::uint8_t> get_bytes(std::size_t n) {
    if (!ok_ || n > in_.size() - pos_) {
      ok_ = false;
      return {};
    }
    auto view = in_.subspan(pos_, n);
    pos_ += n;
    return view;
  }

  [[nodiscard]] std::size_t remaining() const { return ok_ ? in_.size() - pos_ : 0; }
  [[nodiscard]] bool ok() const { return ok_; }
  void fail() { ok_ = false; }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace fogbot::protocol
