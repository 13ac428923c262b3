#pragma once
// A one-element mailbox where the newest value wins: the queue logic of the DetectionWorker, kept
// apart from its thread and lock so that it can be tested deterministically.
#include <cstdint>
#include <optional>
#include <utility>

namespace fogbot::server::vision {

/// Not thread-safe; the owner locks around it.
template <typename T>
class LatestSlot {
 public:
  /// Stores value. Returns true when it replaced a value nobody had taken (that one is dropped).
  bool put(T value) {
    const bool replaced = value_.has_value();
    value_ = std::move(value);
    ++puts_;
    if (replaced) ++replaced_;
    return replaced;
  }

  /// The stored value, leaving the slot empty; nothing when empty.
  std::optional<T> take() {
    std::optional<T> out = std::move(value_);
    value_.reset();
    return out;
  }

  bool empty() const { return !value_.has_value(); }
  uint64_t puts() const { return puts_; }
  uint64_t replaced() const { return replaced_; }

 private:
  std::optional<T> value_;
  uint64_t puts_ = 0;
  uint64_t replaced_ = 0;
};

}  // namespace fogbot::server::vision
