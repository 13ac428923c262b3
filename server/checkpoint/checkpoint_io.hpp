#pragma once
// The typed, checked fields of a pickup checkpoint's binary layout (docs/fleet.md, "The pickup
// checkpoint"), on protocol::WireWriter / WireReader (little-endian, bounds-checked). Each part of the
// checkpoint describes its layout once, as a function template over the writer or the reader, so that
// the two cannot drift apart: the writer puts each field, the reader gets it and checks it (range, finite,
// enumeration, count against capacity). The reader keeps the first refusal (why, and which field)
// and reads nothing more after it; it never reads out of bounds and never sizes anything from an
// unchecked length.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <utility>
#include <variant>

#include "protocol/wire.hpp"

namespace fogbot::server {

/// Why a checkpoint was refused.
enum class CheckpointError : std::uint8_t {
  none,
  bad_version,     // the first byte is not a layout version this build reads
  truncated,       // the bytes end inside a field
  bad_value,       // a value out of its range: not finite, an enumeration beyond its last name, a time
                   // beyond the bound, a flag other than 0 or 1, odometry not in increasing time
  too_many,        // a count beyond its capacity
  trailing_bytes,  // bytes after the last field
};
const char* to_string(CheckpointError error);

}  // namespace fogbot::server

namespace fogbot::server::checkpoint {

/// Every absolute time in a checkpoint lies within +-2^60 us (36,000 years), and a time shift is
/// bounded the same way, so a shifted time and any difference of two times fit an int64.
inline constexpr std::int64_t kMaxTimeUs = std::int64_t{1} << 60;
/// Bound of the step and frame counts (dwell, retries, Kalman updates, missed frames): far beyond
/// any run, and an increment of it never overflows an int.
inline constexpr int kMaxCount = 1'000'000'000;

/// `T&` when reading, `const T&` when writing: the argument of a layout function.
template <class Io, class T>
using Ref = std::conditional_t<Io::reading, T&, const T&>;

/// Puts a checkpoint's fields into a fixed buffer (overflow latches ok() == false).
class CheckpointWriter {
 public:
  static constexpr bool reading = false;
  explicit CheckpointWriter(std::span<std::uint8_t> out) : wire_(out) {}

  void time(const char*, const std::int64_t& t_us) { wire_.put(t_us); }
  /// A time that may be INT64_MIN ("none").
  void time_or_none(const char*, const std::int64_t& t_us) { wire_.put(t_us); }
  void duration(const char*, const std::int64_t& d_us) { wire_.put(d_us); }
  void finite(const char*, const double& value) { wire_.put(value); }
  void finite(const char*, const float& value) { wire_.put(value); }
  /// Finite, written as a float when `as_float` (the caller checked that the value is one exactly).
  void finite(const char*, const double& value, bool as_float) {
    if (as_float) {
      wire_.put(static_cast<float>(value));
    } else {
      wire_.put(value);
    }
  }
  /// Any double, NaN included (a field the owner never reads in that state).
  void any(const char*, const double& value) { wire_.put(value); }
  void flag(const char*, const bool& value) { wire_.put(value); }
  void integer(const char*, const int& value, int, int) { wire_.put(static_cast<std::int32_t>(value)); }
  void unsigned64(const char*, const std::uint64_t& value, std::uint64_t = UINT64_MAX) { wire_.put(value); }
  void unsigned32(const char*, const std::uint32_t& value) { wire_.put(value); }
  template <class E>
  void enumeration(const char*, const E& value, E) {
    static_assert(std::is_same_v<std::underlying_type_t<E>, std::uint8_t>);
    wire_.put(value);
  }
  /// A count beyond `capacity` (a state no owner produces) fails the writing.
  void count(const char*, const std::size_t& n, std::size_t capacity) {
    if (n > capacity) beyond_capacity_ = true;
    wire_.put(static_cast<std::uint8_t>(n));
  }
  void index(const char*, const std::size_t& i, std::size_t) { wire_.put(static_cast<std::uint8_t>(i)); }
  /// A check of the reader's; the writer writes what its owner holds.
  void require(bool, const char*) {}

  /// False when the buffer was too small or a count beyond its capacity.
  [[nodiscard]] bool ok() const { return wire_.ok() && !beyond_capacity_; }
  [[nodiscard]] std::size_t size() const { return wire_.size(); }

 private:
  protocol::WireWriter wire_;
  bool beyond_capacity_ = false;
};

/// Gets and checks a checkpoint's fields; the first refusal stops the reading.
class CheckpointReader {
 public:
  static constexpr bool reading = true;
  explicit CheckpointReader(std::span<const std::uint8_t> in) : wire_(in) {}

  void time(const char* field, std::int64_t& t_us) {
    t_us = get<std::int64_t>(field);
    require(t_us >= -kMaxTimeUs && t_us <= kMaxTimeUs, field);
  }
  void time_or_none(const char* field, std::int64_t& t_us) {
    t_us = get<std::int64_t>(field);
    require(t_us == INT64_MIN || (t_us >= -kMaxTimeUs && t_us <= kMaxTimeUs), field);
  }
  void duration(const char* field, std::int64_t& d_us) {
    d_us = get<std::int64_t>(field);
    require(d_us >= 0 && d_us <= kMaxTimeUs, field);
  }
  void finite(const char* field, double& value) {
    value = get<double>(field);
    require(std::isfinite(value), field);
  }
  void finite(const char* field, float& value) {
    value = get<float>(field);
    require(std::isfinite(value), field);
  }
  void finite(const char* field, double& value, bool as_float) {
    if (as_float) {
      value = static_cast<double>(get<float>(field));
    } else {
      value = get<double>(field);
    }
    require(std::isfinite(value), field);
  }
  void any(const char* field, double& value) { value = get<double>(field); }
  void flag(const char* field, bool& value) {
    const auto byte = get<std::uint8_t>(field);
    require(byte <= 1, field);
    value = byte == 1;
  }
  void integer(const char* field, int& value, int lo, int hi) {
    value = get<std::int32_t>(field);
    require(value >= lo && value <= hi, field);
  }
  void unsigned64(const char* field, std::uint64_t& value, std::uint64_t max = UINT64_MAX) {
    value = get<std::uint64_t>(field);
    require(value <= max, field);
  }
  void unsigned32(const char* field, std::uint32_t& value) { value = get<std::uint32_t>(field); }
  template <class E>
  void enumeration(const char* field, E& value, E last) {
    static_assert(std::is_same_v<std::underlying_type_t<E>, std::uint8_t>);
    const auto byte = get<std::uint8_t>(field);
    require(byte <= static_cast<std::uint8_t>(last), field);
    value = ok() ? static_cast<E>(byte) : E{};
  }
  /// A count of at most `capacity` entries (0 once the reading failed, so no loop runs on garbage).
  void count(const char* field, std::size_t& n, std::size_t capacity) {
    n = get<std::uint8_t>(field);
    if (ok() && n > capacity) refuse(CheckpointError::too_many, field);
    if (!ok()) n = 0;
  }
  /// An index (of a variant's alternative) of at most `last`.
  void index(const char* field, std::size_t& i, std::size_t last) {
    i = get<std::uint8_t>(field);
    require(i <= last, field);
    if (!ok()) i = 0;
  }
  /// A check across fields: refuses `field` as bad_value unless `valid`.
  void require(bool valid, const char* field) {
    if (!valid) refuse(CheckpointError::bad_value, field);
  }
  /// Records the first refusal only.
  void refuse(CheckpointError error, const char* field) {
    if (error_ != CheckpointError::none) return;
    error_ = error;
    field_ = field;
  }

  [[nodiscard]] bool ok() const { return error_ == CheckpointError::none; }
  [[nodiscard]] CheckpointError error() const { return error_; }
  /// The field of the first refusal ("" if none).
  [[nodiscard]] const char* field() const { return field_; }
  [[nodiscard]] std::size_t remaining() const { return wire_.remaining(); }

 private:
  template <class T>
  T get(const char* field) {
    if (!ok()) return T{};
    const T value = wire_.get<T>();
    if (!wire_.ok()) {
      refuse(CheckpointError::truncated, field);
      return T{};
    }
    return value;
  }

  protocol::WireReader wire_;
  CheckpointError error_ = CheckpointError::none;
  const char* field_ = "";
};

/// Whether a std::optional holds a value, as a flag; reading makes it hold a default value (for the
/// caller to read next, when this returns true) or nothing.
template <class Io, class Optional>
bool presence(Io& io, const char* field, Optional& value) {
  bool present = value.has_value();
  io.flag(field, present);
  if constexpr (Io::reading) {
    if (present) {
      value.emplace();
    } else {
      value.reset();
    }
  }
  return present;
}

/// The index of a std::variant's alternative, as an index of its own; reading emplaces it (for the
/// caller to read its fields next).
template <class Io, class Variant>
void alternative(Io& io, const char* field, Variant& variant) {
  constexpr std::size_t last = std::variant_size_v<std::remove_const_t<Variant>> - 1;
  std::size_t index = variant.index();
  io.index(field, index, last);
  if constexpr (Io::reading) {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((index == I ? (void)variant.template emplace<I>() : void()), ...);
    }(std::make_index_sequence<last + 1>{});
  }
}

}  // namespace fogbot::server::checkpoint
