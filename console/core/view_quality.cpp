#include "console/core/view_quality.hpp"

#include <algorithm>
#include <cstdio>
#include <span>
#include <stdexcept>

#include "common/percentiles.hpp"

namespace fogbot::console {

void ViewQualityConfig::validate() const {
  if (window_us <= 0 || window_us > 600'000'000) {
    throw std::invalid_argument("ViewQualityConfig: window_us must be in (0, 600 s]");
  }
}

ViewQuality::ViewQuality(ViewQualityConfig config) : config_(config) { config_.validate(); }

void ViewQuality::push(std::int64_t now_us, bool lost) {
  events_[event_next_] = Event{now_us, lost};
  event_next_ = (event_next_ + 1) % events_.size();
  event_count_ = std::min(event_count_ + 1, events_.size());
}

void ViewQuality::on_frame(std::int64_t now_us, std::optional<std::int64_t> taken_us) {
  ++received_;
  push(now_us, false);
  have_frame_ = true;
  frame_arrival_us_ = now_us;
  frame_taken_us_ = taken_us;
  if (taken_us) {
    ages_ms_[age_next_] = static_cast<double>(now_us - *taken_us) * 1e-3;
    age_next_ = (age_next_ + 1) % ages_ms_.size();
    age_count_ = std::min(age_count_ + 1, ages_ms_.size());
  }
}

void ViewQuality::on_lost(std::int64_t now_us, std::uint64_t frames) {
  lost_ += frames;
  // More than the ring holds in one call only evicts the oldest events: the window's share stays
  // bounded by what the ring can say.
  for (std::uint64_t i = 0; i < std::min<std::uint64_t>(frames, events_.size()); ++i) push(now_us, true);
}

ViewQualitySnapshot ViewQuality::snapshot(std::int64_t now_us) const {
  ViewQualitySnapshot s;
  s.received = received_;
  s.lost = lost_;
  for (std::size_t i = 0; i < event_count_; ++i) {
    const Event& e = events_[(event_next_ + events_.size() - 1 - i) % events_.size()];
    if (now_us - e.time_us >= config_.window_us) continue;
    ++(e.lost ? s.window_lost : s.window_received);
  }
  const std::uint64_t settled = s.window_received + s.window_lost;
  s.window_lost_share = settled > 0 ? static_cast<double>(s.window_lost) / static_cast<double>(settled) : 0.0;
  s.have_frame = have_frame_;
  if (have_frame_) {
    s.since_arrival_ms = static_cast<double>(now_us - frame_arrival_us_) * 1e-3;
    if (frame_taken_us_) s.age_ms = static_cast<double>(now_us - *frame_taken_us_) * 1e-3;
  }
  return s;
}

ViewAgeSummary ViewQuality::arrival_ages() const {
  const stats::Percentiles ages =
      stats::summarize(std::span<const double>(ages_ms_.data(), age_count_));
  return ViewAgeSummary{ages.count, ages.median, ages.p90, ages.p99, ages.max};
}

std::string camera_title(const ViewQualitySnapshot& view) {
  if (!view.have_frame) return " camera: no frame ";
  const double lost_percent = view.window_lost_share * 100;
  char title[96];
  if (!view.age_ms) {
    // The arrival last: a narrow panel truncates it first.
    std::snprintf(title, sizeof title, " camera ? ms, %.0f %% lost, arrived %.0f ms ago ", lost_percent,
                  std::max(0.0, view.since_arrival_ms));
  } else if (*view.age_ms >= 10'000) {
    std::snprintf(title, sizeof title, " camera %.1f s, %.0f %% lost ", *view.age_ms * 1e-3, lost_percent);
  } else {
    std::snprintf(title, sizeof title, " camera %.0f ms, %.0f %% lost ", std::max(0.0, *view.age_ms), lost_percent);
  }
  return title;
}

}  // namespace fogbot::console
