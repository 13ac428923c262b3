#include "server/checkpoint/unit_layout.hpp"

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <variant>

namespace fogbot::server::checkpoint {
namespace {

using ibvs::MotionHistory;
using ibvs::TagSearch;

template <class Io>
void features(Io& io, Ref<Io, ibvs::Features> f) {
  io.flag("features.visible", f.visible);
  if (f.visible) {
    io.finite("features.centre_x_px", f.centre_x_px);
    io.finite("features.centre_y_px", f.centre_y_px);
    io.finite("features.size_px", f.size_px);
    io.require(f.size_px > 0, "features.size_px");
  } else {
    io.any("features.centre_x_px", f.centre_x_px);
    io.any("features.centre_y_px", f.centre_y_px);
    io.any("features.size_px", f.size_px);
  }
  io.integer("features.tag_id", f.tag_id, INT32_MIN, INT32_MAX);
  io.time("features.capture_us", f.capture_us);
}

template <class Io>
void pose(Io& io, Ref<Io, ibvs::RobotPose> p) {
  io.finite("pose.x_m", p.x_m);
  io.finite("pose.y_m", p.y_m);
  io.finite("pose.heading_rad", p.heading_rad);
  io.finite("pose.height_m", p.height_m);
}

bool is_float(double value) {
  // The range check first: converting a double beyond FLT_MAX to float is undefined.
  return std::abs(value) <= FLT_MAX && static_cast<double>(static_cast<float>(value)) == value;
}

bool floats_exactly(const MotionHistory::State& history) {
  for (std::size_t i = 0; i < history.count && i < MotionHistory::capacity; ++i) {
    const ibvs::RobotMotion& m = history.samples[i];
    if (!is_float(m.odom_x_m) || !is_float(m.odom_y_m) || !is_float(m.odom_heading_rad) || !is_float(m.height_m)) {
      return false;
    }
  }
  return true;
}

template <class Io>
void history(Io& io, Ref<Io, MotionHistory::State> h) {
  io.count("history.count", h.count, MotionHistory::capacity);
  bool as_float = false;
  if constexpr (!Io::reading) as_float = floats_exactly(h);
  io.flag("history.as_float", as_float);
  for (std::size_t i = 0; i < h.count && i < MotionHistory::capacity; ++i) {
    auto& m = h.samples[i];
    io.time("history.time_us", m.time_us);
    io.require(i == 0 || m.time_us > h.samples[i - 1].time_us, "history.time_us");
    io.finite("history.odom_x_m", m.odom_x_m, as_float);
    io.finite("history.odom_y_m", m.odom_y_m, as_float);
    io.finite("history.odom_heading_rad", m.odom_heading_rad, as_float);
    io.finite("history.height_m", m.height_m, as_float);
  }
}

template <class Io>
void tracker(Io& io, Ref<Io, ibvs::TargetTracker::State> t) {
  for (auto& a : t.axes) {
    io.flag("tracker.initialised", a.initialised);
    if (!a.initialised) {
      if constexpr (Io::reading) a = {};
      continue;
    }
    io.integer("tracker.updates", a.updates, 1, kMaxCount);
    io.time("tracker.last_us", a.last_us);
    io.finite("tracker.position_m", a.state(0));
    io.finite("tracker.velocity_mps", a.state(1));
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) io.finite("tracker.covariance", a.covariance(r, c));
    }
    io.require(a.covariance(0, 0) >= 0 && a.covariance(1, 1) >= 0, "tracker.covariance");
  }
}

template <class Io>
void estimator(Io& io, Ref<Io, ibvs::TargetEstimator::State> e) {
  history(io, e.history);
  tracker(io, e.tracker);
  io.flag("estimator.has_sighting", e.has_sighting);
  if (e.has_sighting) {
    features(io, e.last_sighting);
    io.require(e.last_sighting.visible, "estimator.last_sighting.visible");
    if (presence(io, "estimator.place", e.place)) {
      io.finite("estimator.place.x_m", e.place->x_m);
      io.finite("estimator.place.y_m", e.place->y_m);
      io.finite("estimator.place.normal_rad", e.place->normal_rad);
      io.flag("estimator.place.normal_measured", e.place->normal_measured);
      io.flag("estimator.place.moving", e.place->moving);
    }
  } else if constexpr (Io::reading) {
    e.last_sighting = {};
    e.place.reset();
  }
}

template <class Io>
void grasp(Io& io, Ref<Io, ibvs::GraspSupervisor::State> g) {
  io.integer("grasp.retries", g.retries, 0, kMaxCount);
  io.time("grasp.grasp_since_us", g.grasp_since_us);
  io.integer("grasp.box_moved_count", g.box_moved_count, 0, kMaxCount);
  io.flag("grasp.hands_closed", g.hands_closed);
  io.time("grasp.backoff_since_us", g.backoff_since_us);
  pose(io, g.backoff_start_pose);
  io.flag("grasp.abort_once", g.abort_once);
}

template <class Io>
void search_common(Io& io, Ref<Io, TagSearch::Search> s) {
  io.time("search.since_us", s.since_us);
  io.finite("search.first_side", s.first_side);
  io.require(s.first_side == 1.0 || s.first_side == -1.0, "search.first_side");
}

// One function per alternative of TagSearch::State.
template <class Io>
void search_alternative(Io&, Ref<Io, TagSearch::Waiting>) {}
template <class Io>
void search_alternative(Io&, Ref<Io, TagSearch::Blind>) {}
template <class Io>
void search_alternative(Io& io, Ref<Io, TagSearch::OcclusionWait> w) {
  io.time("search.occlusion_since_us", w.since_us);
}
template <class Io>
void search_alternative(Io& io, Ref<Io, TagSearch::Reversing> r) {
  search_common(io, r.search);
  pose(io, r.from);
}
template <class Io>
void search_alternative(Io& io, Ref<Io, TagSearch::Sweeping> s) {
  search_common(io, s.search);
  if (presence(io, "search.reversing", s.reversing_from)) pose(io, *s.reversing_from);
  io.enumeration("search.leg", s.leg, TagSearch::Leg::round);
  io.time("search.leg_since_us", s.leg_since_us);
  io.finite("search.start_heading_rad", s.start_heading_rad);
}

template <class Io>
void search_alternative(Io& io, Ref<Io, TagSearch::Scanning> s) {
  io.time("search.scan_since_us", s.since_us);
  io.enumeration("search.scan_stage", s.stage, TagSearch::ScanStage::turn_again);
  io.time("search.scan_stage_since_us", s.stage_since_us);
  pose(io, s.from);
  io.finite("search.scan_turned_rad", s.turned_rad);
  io.finite("search.scan_last_heading_rad", s.last_heading_rad);
}
template <class Io>
void search_alternative(Io& io, Ref<Io, TagSearch::NotFound> n) {
  io.time("search.not_found_since_us", n.since_us);
}

template <class Io>
void search_alternative(Io& io, Ref<Io, TagSearch::Returning> r) {
  search_common(io, r.search);
  io.enumeration("search.return_stage", r.stage, TagSearch::ReturnStage::face_tag);
  io.time("search.return_since_us", r.since_us);
  io.time("search.return_stage_since_us", r.stage_since_us);
  pose(io, r.from);
  io.finite("search.return_goal_x_m", r.goal_x_m);
  io.finite("search.return_goal_y_m", r.goal_y_m);
  io.flag("search.return_backwards", r.backwards);
  io.finite("search.return_view_x_m", r.view_x_m);
  io.finite("search.return_view_y_m", r.view_y_m);
  io.finite("search.return_face_rad", r.face_rad);
}

template <class Io>
void search(Io& io, Ref<Io, TagSearch::State> state) {
  alternative(io, "search.state", state);
  std::visit([&io](auto& alternative_state) { search_alternative(io, alternative_state); }, state);
}

}  // namespace

void layout(CheckpointWriter& out, const ibvs::Features& f) { features(out, f); }
void layout(CheckpointReader& in, ibvs::Features& f) { features(in, f); }
void layout(CheckpointWriter& out, const ibvs::RobotPose& p) { pose(out, p); }
void layout(CheckpointReader& in, ibvs::RobotPose& p) { pose(in, p); }
void layout(CheckpointWriter& out, const MotionHistory::State& h) { history(out, h); }
void layout(CheckpointReader& in, MotionHistory::State& h) { history(in, h); }
void layout(CheckpointWriter& out, const ibvs::TargetTracker::State& t) { tracker(out, t); }
void layout(CheckpointReader& in, ibvs::TargetTracker::State& t) { tracker(in, t); }
void layout(CheckpointWriter& out, const ibvs::TargetEstimator::State& e) { estimator(out, e); }
void layout(CheckpointReader& in, ibvs::TargetEstimator::State& e) { estimator(in, e); }
void layout(CheckpointWriter& out, const ibvs::GraspSupervisor::State& g) { grasp(out, g); }
void layout(CheckpointReader& in, ibvs::GraspSupervisor::State& g) { grasp(in, g); }
void layout(CheckpointWriter& out, const TagSearch::State& s) { search(out, s); }
void layout(CheckpointReader& in, TagSearch::State& s) { search(in, s); }

}  // namespace fogbot::server::checkpoint
