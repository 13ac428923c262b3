#pragma once
// A worker's pipelines, one per detector settings it serves (docs/fleet.md, "Detection workers"): a
// small least-recently-used cache keyed by the settings a job carries (same_job_settings), so that
// nodes with different settings sharing workers cost each worker one build per settings, at the
// first job that carries them, instead of one at every change. Bounded: beyond `capacity` settings
// the least recently used value is dropped. Pure: the value is made by a function the caller gives,
// so the cache is tested with values that count their making (tests/server/detect/settings_cache_test.cpp).
//
// A cached value keeps nothing of one robot for another only if the caller restores each job's own
// state into it (DetectService restores the job's tracking state before every frame).
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <list>
#include <stdexcept>
#include <string>
#include <utility>

#include "server/detect/detect_job.hpp"
#include "server/vision/detector_config.hpp"

namespace fogbot::server::detect {

inline constexpr std::size_t kMaxCachedSettings = 16;

struct SettingsCacheStats {
  std::uint64_t hits = 0;     // lookups that found their settings
  std::uint64_t built = 0;    // values made (a lookup that missed)
  std::uint64_t evicted = 0;  // values dropped beyond the capacity
};

template <typename Value>
class SettingsCache {
 public:
  using Stats = SettingsCacheStats;

  /// capacity: settings kept at once, 1..kMaxCachedSettings (std::invalid_argument otherwise).
  explicit SettingsCache(std::size_t capacity) : capacity_(capacity) {
    if (capacity < 1 || capacity > kMaxCachedSettings) {
      throw std::invalid_argument("pipeline cache: capacity must be in [1, " + std::to_string(kMaxCachedSettings) + "]");
    }
  }

  /// The value for these settings, now the most recently used: the cached one, or make(settings)'s.
  /// The new value is made before the oldest is dropped (a value that shares something with the
  /// oldest, as pipelines share libapriltag's decode table, finds it still there); if make throws,
  /// the cache is as it was.
  template <typename Make>
  Value& get(const vision::DetectorConfig& settings, Make&& make) {
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (same_job_settings(it->settings, settings)) {
        ++stats_.hits;
        entries_.splice(entries_.begin(), entries_, it);  // most recent first
        return entries_.front().value;
      }
    }
    entries_.emplace_front(settings, std::forward<Make>(make)(settings));
    ++stats_.built;
    if (entries_.size() > capacity_) {
      entries_.pop_back();
      ++stats_.evicted;
    }
    return entries_.front().value;
  }

  /// Whether these settings are cached (does not count as a use).
  [[nodiscard]] bool contains(const vision::DetectorConfig& settings) const {
    for (const Entry& e : entries_) {
      if (same_job_settings(e.settings, settings)) return true;
    }
    return false;
  }
  [[nodiscard]] std::size_t size() const { return entries_.size(); }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  [[nodiscard]] const Stats& stats() const { return stats_; }

 private:
  struct Entry {
    Entry(const vision::DetectorConfig& s, Value&& v) : settings(s), value(std::move(v)) {}
    vision::DetectorConfig settings;
    Value value;
  };
  std::size_t capacity_;
  std::list<Entry> entries_;  // most recently used first
  Stats stats_;
};

}  // namespace fogbot::server::detect
