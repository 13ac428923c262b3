#include "server/checkpoint/roi_layout.hpp"

#include <cstdint>

namespace fogbot::server::checkpoint {
namespace {

constexpr int kMaxFrameSidePx = 65535;

template <class Io>
void point(Io& io, const char* field, Ref<Io, cv::Point2f> p) {
  io.finite(field, p.x);
  io.finite(field, p.y);
}

template <class Io>
void track(Io& io, Ref<Io, vision::TagTrack> t) {
  io.integer("roi.track.id", t.last.id, INT32_MIN, INT32_MAX);
  for (auto& corner : t.last.corners_px) point(io, "roi.track.corner_px", corner);
  point(io, "roi.track.centre_px", t.last.centre_px);
  io.finite("roi.track.size_px", t.last.size_px);
  io.finite("roi.track.decision_margin", t.last.decision_margin);
  io.integer("roi.track.hamming", t.last.hamming, INT32_MIN, INT32_MAX);
  io.time("roi.track.last_capture_us", t.last_capture_us);
  point(io, "roi.track.velocity_pxps", t.velocity_pxps);
  io.finite("roi.track.size_rate_pxps", t.size_rate_pxps);
  io.flag("roi.track.has_velocity", t.has_velocity);
  io.integer("roi.track.missed_updates", t.missed_updates, 0, kMaxCount);
}

template <class Io>
void tracking(Io& io, Ref<Io, vision::TrackingState> roi) {
  io.integer("roi.frame_width_px", roi.frame_size.width, 0, kMaxFrameSidePx);
  io.integer("roi.frame_height_px", roi.frame_size.height, 0, kMaxFrameSidePx);
  io.integer("roi.frames_since_full", roi.frames_since_full, 0, kMaxCount);
  io.integer("roi.next_band", roi.next_band, 0, kMaxCount);
  if (presence(io, "roi.has_last_update", roi.tracker.last_update_us)) {
    io.time("roi.last_update_us", *roi.tracker.last_update_us);
  }
  std::size_t n = roi.tracker.tracks.size();
  io.count("roi.track_count", n, vision::kMaxRoiTracks);
  if constexpr (Io::reading) roi.tracker.tracks.assign(n, vision::TagTrack{});  // n is checked against the capacity
  for (auto& t : roi.tracker.tracks) track(io, t);
}

}  // namespace

void layout(CheckpointWriter& out, const vision::TrackingState& roi) { tracking(out, roi); }
void layout(CheckpointReader& in, vision::TrackingState& roi) { tracking(in, roi); }

}  // namespace fogbot::server::checkpoint
