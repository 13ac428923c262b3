#pragma once
// Predicts where the tags seen in recent frames will be in the next one, so that the detector can
// search a small window at full resolution instead of the decimated full frame. Pure logic: time is
// the frames' capture time, passed in; no clock, no detector.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "server/vision/detection_types.hpp"

namespace fogbot::server::vision {

/// The most tracks any tracker may be configured for (RoiTrackerConfig::max_tracks).
inline constexpr std::size_t kMaxRoiTracks = 64;

struct RoiTrackerConfig {
  float margin_fraction = 0.6f;   // margin on each side of the predicted tag, as a fraction of its size
  int min_margin_px = 16;         // and at least this many pixels
  int64_t max_age_us = 500'000;   // a track older than this predicts nothing
  std::size_t max_tracks = 8;     // bound on tracked tags (the highest decision margins are kept)
  /// An observation farther than this many tag sizes from where its track predicted it restarts the
  /// track without velocity: it was found by a full-frame search after a jump (or is another tag with
  /// the same id), and a velocity computed across the jump would throw the next window off the frame.
  float max_jump_sizes = 2.0f;
  /// A tracked tag missing from this many consecutive updates is still predicted (coasting), so that
  /// a far tag that the decimated full-frame fallback cannot see keeps its full-resolution window
  /// through a frame or two of blur or occlusion. 0 forgets a tag at its first miss.
  int max_missed_updates = 2;
  /// Throws std::invalid_argument when a value is out of range.
  void validate() const;
};

/// A constant-velocity track of one tag's centre and size, from its last two observations.
struct TagTrack {
  TagDetection last;
  int64_t last_capture_us = 0;
  cv::Point2f velocity_pxps{0, 0};
  float size_rate_pxps = 0;
  bool has_velocity = false;
  int missed_updates = 0;  // consecutive updates without this id
};

/// Everything a RoiTracker carries from one update to the next, as plain data: a snapshot that
/// another tracker (on another worker, or in another process) can restore to continue identically.
struct RoiTrackerState {
  std::vector<TagTrack> tracks;
  std::optional<int64_t> last_update_us;
};

/// Moves the snapshot's times (each track's last_capture_us, last_update_us) by delta_us, for a
/// snapshot taken on another clock.
void shift_times(RoiTrackerState& state, int64_t delta_us);

/// The window to search and what is expected in it.
struct RoiPrediction {
  cv::Rect roi;               // clipped to the frame, never empty
  float max_size_px = 0;      // the largest predicted tag size
  std::vector<int> ids;       // the tracked tags expected inside
};

class RoiTracker {
 public:
  explicit RoiTracker(const RoiTrackerConfig& config);

  /// Replaces the tracks by the tags of the frame captured at capture_us. A tag id seen in the
  /// previous update gets a velocity from the two observations (unless it jumped); an id missing from
  /// tags coasts on its last observation for up to max_missed_updates updates, then is forgotten.
  /// New observations take precedence over coasting tracks for the max_tracks places. An update
  /// older than the last one is ignored, so that frames processed out of order cannot corrupt the
  /// velocities.
  void update(int64_t capture_us, const std::vector<TagDetection>& tags);

  /// The union of the predicted tag boxes at now_us, each grown by its margin plus half its predicted
  /// displacement (velocity uncertainty), clipped to frame. Nothing when no track is younger than
  /// max_age_us or the window falls outside the frame.
  std::optional<RoiPrediction> predict(int64_t now_us, cv::Size frame) const;

  void reset();
  /// A copy of the tracks and the time of the last update.
  RoiTrackerState state() const { return RoiTrackerState{tracks_, last_update_us_}; }
  /// Continues from a snapshot; tracks beyond max_tracks are dropped (the state may come from a
  /// tracker configured otherwise).
  void restore(const RoiTrackerState& state);
  bool tracking() const { return !tracks_.empty(); }
  const std::vector<TagTrack>& tracks() const { return tracks_; }

 private:
  RoiTrackerConfig config_;
  std::vector<TagTrack> tracks_;
  std::optional<int64_t> last_update_us_;
};

}  // namespace fogbot::server::vision
