#include "server/vision/roi_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fogbot::server::vision {

namespace {

// A predicted size is held within this factor of the last observed one: a single noisy size rate must
// not shrink the window to nothing or blow it up to the full frame.
constexpr float kMaxScaleChange = 2.0f;

}  // namespace

void RoiTrackerConfig::validate() const {
  if (!(std::isfinite(margin_fraction) && margin_fraction >= 0.0f && margin_fraction <= 4.0f)) {
    throw std::invalid_argument("RoiTrackerConfig: margin_fraction must be in [0, 4]");
  }
  if (min_margin_px < 0 || min_margin_px > 512) {
    throw std::invalid_argument("RoiTrackerConfig: min_margin_px must be in [0, 512]");
  }
  if (max_age_us <= 0) throw std::invalid_argument("RoiTrackerConfig: max_age_us must be positive");
  if (max_tracks < 1 || max_tracks > kMaxRoiTracks) {
    throw std::invalid_argument("RoiTrackerConfig: max_tracks must be in [1, 64]");
  }
  if (max_missed_updates < 0 || max_missed_updates > 100) {
    throw std::invalid_argument("RoiTrackerConfig: max_missed_updates must be in [0, 100]");
  }
  if (!(std::isfinite(max_jump_sizes) && max_jump_sizes > 0.0f)) {
    throw std::invalid_argument("RoiTrackerConfig: max_jump_sizes must be positive");
  }
}

RoiTracker::RoiTracker(const RoiTrackerConfig& config) : config_(config) { config_.validate(); }

void RoiTracker::reset() {
  tracks_.clear();
  last_update_us_.reset();
}

void RoiTracker::restore(const RoiTrackerState& state) {
  tracks_ = state.tracks;
  if (tracks_.size() > config_.max_tracks) tracks_.resize(config_.max_tracks);
  last_update_us_ = state.last_update_us;
}

void shift_times(RoiTrackerState& state, int64_t delta_us) {
  for (TagTrack& track : state.tracks) track.last_capture_us += delta_us;
  if (state.last_update_us) *state.last_update_us += delta_us;
}

void RoiTracker::update(int64_t capture_us, const std::vector<TagDetection>& tags) {
  if (last_update_us_ && capture_us < *last_update_us_) return;
  std::vector<TagDetection> kept(tags.begin(), tags.end());
  // One detection per id (the most confident), then the max_tracks most confident ids.
  std::sort(kept.begin(), kept.end(), [](const TagDetection& a, const TagDetection& b) {
    return a.id != b.id ? a.id < b.id : a.decision_margin > b.decision_margin;
  });
  kept.erase(std::unique(kept.begin(), kept.end(), [](const TagDetection& a, const TagDetection& b) { return a.id == b.id; }),
             kept.end());
  if (kept.size() > config_.max_tracks) {
    std::partial_sort(kept.begin(), kept.begin() + static_cast<std::ptrdiff_t>(config_.max_tracks), kept.end(),
                      [](const TagDetection& a, const TagDetection& b) { return a.decision_margin > b.decision_margin; });
    kept.resize(config_.max_tracks);
  }

  std::vector<TagTrack> next;
  next.reserve(kept.size());
  for (const auto& tag : kept) {
    TagTrack track;
    track.last = tag;
    track.last_capture_us = capture_us;
    const auto previous = std::find_if(tracks_.begin(), tracks_.end(), [&](const TagTrack& t) { return t.last.id == tag.id; });
    if (previous != tracks_.end()) {
      const int64_t dt_us = capture_us - previous->last_capture_us;
      const float dt_s = static_cast<float>(dt_us) * 1e-6f;
      const cv::Point2f predicted =
          previous->last.centre_px + (previous->has_velocity ? previous->velocity_pxps * dt_s : cv::Point2f(0, 0));
      const cv::Point2f miss = tag.centre_px - predicted;
      const bool jumped = std::hypot(miss.x, miss.y) > config_.max_jump_sizes * std::max(tag.size_px, 1.0f);
      if (jumped) {
        // Restart: position only.
      } else if (dt_us > 0 && dt_us <= config_.max_age_us) {
        track.velocity_pxps = (tag.centre_px - previous->last.centre_px) / dt_s;
        track.size_rate_pxps = (tag.size_px - previous->last.size_px) / dt_s;
        track.has_velocity = true;
      } else if (dt_us == 0) {
        track.velocity_pxps = previous->velocity_pxps;
        track.size_rate_pxps = previous->size_rate_pxps;
        track.has_velocity = previous->has_velocity;
      }
    }
    next.push_back(track);
  }
  for (const auto& previous : tracks_) {
    if (next.size() >= config_.max_tracks) break;
    const bool seen = std::any_of(kept.begin(), kept.end(), [&](const TagDetection& t) { return t.id == previous.last.id; });
    if (seen || previous.missed_updates >= config_.max_missed_updates) continue;
    TagTrack coasting = previous;
    ++coasting.missed_updates;
    next.push_back(coasting);
  }
  tracks_ = std::move(next);
  last_update_us_ = capture_us;
}

std::optional<RoiPrediction> RoiTracker::predict(int64_t now_us, cv::Size frame) const {
  RoiPrediction prediction;
  cv::Rect2f window;
  bool any = false;
  for (const auto& track : tracks_) {
    const int64_t age_us = std::max<int64_t>(0, now_us - track.last_capture_us);
    if (age_us > config_.max_age_us) continue;
    const float age_s = static_cast<float>(age_us) * 1e-6f;
    cv::Point2f displacement{0, 0};
    float scale = 1.0f;
    if (track.has_velocity) {
      displacement = track.velocity_pxps * age_s;
      const float size = std::max(track.last.size_px, 1.0f);
      scale = std::clamp((size + track.size_rate_pxps * age_s) / size, 1.0f / kMaxScaleChange, kMaxScaleChange);
    }
    const cv::Point2f centre = track.last.centre_px + displacement;
    float min_x = centre.x, max_x = centre.x, min_y = centre.y, max_y = centre.y;
    for (const auto& corner : track.last.corners_px) {
      const cv::Point2f p = centre + (corner - track.last.centre_px) * scale;
      min_x = std::min(min_x, p.x);
      max_x = std::max(max_x, p.x);
      min_y = std::min(min_y, p.y);
      max_y = std::max(max_y, p.y);
    }
    const float size = track.last.size_px * scale;
    const float uncertainty = 0.5f * static_cast<float>(std::hypot(displacement.x, displacement.y));
    const float margin = std::max(config_.margin_fraction * size, static_cast<float>(config_.min_margin_px)) + uncertainty;
    const cv::Rect2f box(min_x - margin, min_y - margin, (max_x - min_x) + 2 * margin, (max_y - min_y) + 2 * margin);
    window = any ? (window | box) : box;
    any = true;
    prediction.max_size_px = std::max(prediction.max_size_px, size);
    prediction.ids.push_back(track.last.id);
  }
  if (!any) return std::nullopt;
  // Round outwards to whole pixels, then clip.
  const int x0 = static_cast<int>(std::floor(window.x));
  const int y0 = static_cast<int>(std::floor(window.y));
  const int x1 = static_cast<int>(std::ceil(window.x + window.width));
  const int y1 = static_cast<int>(std::ceil(window.y + window.height));
  prediction.roi = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, frame.width, frame.height);
  if (prediction.roi.empty()) return std::nullopt;
  return prediction;
}

}  // namespace fogbot::server::vision
