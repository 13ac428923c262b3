#pragma once
// What the pickup controller does while the tag is lost (Phase::lost): wait, or search for it by
// reversing and sweeping the yaw, chosen from where the tag was last estimated, then by driving back in
// front of where it was last seen; or, when the tag was
// never seen since the start, or when the search found nothing, scan for it (a full turn in place, a
// reverse, a second full turn) and give up when that finds nothing. docs/ibvs.md, "Losing the tag", gives the rules and the traces
// behind them.
//
// Pure: times are arguments, the robot's pose comes from odometry. A copyable value.
#include <cstdint>
#include <optional>
#include <variant>

#include "server/ibvs/geometry.hpp"
#include "server/ibvs/pickup_command.hpp"
#include "server/ibvs/pickup_config.hpp"
#include "server/ibvs/pickup_phase.hpp"

namespace fogbot::server::ibvs {

/// Where the lost tag was, to choose how to search for it.
struct SearchClue {
  double size_px = 0;         // the last estimate the law used (0 or not finite: none)
  double centre_x_px = 0;
  double predicted_side = 0;  // TargetEstimator::predicted_side: +1 left, -1 right, 0 not known
};

/// The lost-tag state machine. Which side first: the predicted side of a moving tag, else the edge the
/// last estimate left by (its box within edge_margin_px of it), else, after an occlusion, the side it
/// was more than a tolerance off centre, else left. A tag bigger than search_too_close_factor times the
/// target size is reversed from (before turning when no side is known, else while turning). A tag that
/// vanished mid-image at a normal size is an occlusion: waited for, then searched as after_occlusion.
class TagSearch {
 public:
  /// Lost and waiting with nothing pending: never seen, searching off, or the search timed out.
  struct Waiting {};
  /// No camera frames: stopped, since a search could not see what it finds.
  struct Blind {};
  /// The tag vanished mid-image (an occlusion): waiting in place until occlusion_wait_us has passed.
  struct OcclusionWait {
    int64_t since_us = 0;
  };
  /// What every searching state keeps: when the search began (its time-out and its reverse's time
  /// bound count from there) and the side it turns to first.
  struct Search {
    int64_t since_us = 0;
    double first_side = 1;  // +1 left (counter-clockwise), -1 right
  };
  /// Reversing straight back before any turn: the tag was too close and its side is not known, and the
  /// wider view may show it without a turn.
  struct Reversing {
    Search search;
    RobotPose from;  // where the reverse (and the search) began
  };
  /// The legs of the yaw sweep: search_sweep_rad toward the first side, back across the start heading
  /// to search_sweep_rad on the other side, then on round that way.
  enum class Leg : uint8_t { toward_first_side, back_across, round };
  /// Turning through the sweep by odometry heading; reversing as well while reversing_from is set.
  struct Sweeping {
    Search search;
    std::optional<RobotPose> reversing_from;
    Leg leg = Leg::toward_first_side;
    int64_t leg_since_us = 0;      // each leg also ends on time, in case odometry stops
    double start_heading_rad = 0;  // odometry heading where the turn began
  };
  /// The stages of the scan for a tag never seen: a full turn in place; then, in case the tag is too
  /// close to be detected (or hidden behind the robot's own start), a reverse of search_reverse_m and
  /// a second full turn.
  enum class ScanStage : uint8_t { turn, reverse, turn_again };
  /// Scanning for a tag never seen since the start, by odometry heading and distance; each stage is
  /// bounded in time too (twice its nominal time plus the round trip), and so is the whole scan, from
  /// since_us, however often blindness interrupts it.
  struct Scanning {
    int64_t since_us = 0;  // the pickup's first scan began (a restart after blindness keeps it)
    ScanStage stage = ScanStage::turn;
    int64_t stage_since_us = 0;
    RobotPose from;               // where the stage began (the reverse's distance)
    double turned_rad = 0;        // heading turned in this stage, accumulated from odometry
    double last_heading_rad = 0;  // odometry heading at the previous step
  };
  /// The stages of the return in front of the tag: in the near field, turn to the back-off's line
  /// (forward or backward, whichever needs less turn) and back off along it; turn to face the
  /// viewpoint (or turn the back to it, when it lies behind within search_reverse_m); drive to it;
  /// turn to face the tag.
  enum class ReturnStage : uint8_t { align_back_off, back_off, turn_to_point, drive, face_tag };
  /// Driving back by odometry to the viewpoint in front of the tag's last known place (on its
  /// normal at search_return_standoff_m, facing it), after the sweep turned both ways without a
  /// sighting. Bounded by search_return_timeout_us from since_us, each turn by twice a half turn's
  /// time plus the round trip, each drive by twice its time plus the round trip and by its length
  /// plus kDriveSlackM from where it began; then the full scan.
  struct Returning {
    Search search;
    ReturnStage stage = ReturnStage::turn_to_point;
    int64_t since_us = 0;        // the return began
    int64_t stage_since_us = 0;
    RobotPose from;              // where the stage began
    double goal_x_m = 0;         // the back-off's end (the back-off stages)
    double goal_y_m = 0;
    bool backwards = false;      // the stage's leg (back-off, or to the viewpoint) is driven backwards
    double view_x_m = 0;         // the viewpoint
    double view_y_m = 0;
    double face_rad = 0;         // the heading that faces the tag from the viewpoint
  };
  /// The scan ended without a sighting: the controller ends the pickup (Reason::tag_not_found).
  struct NotFound {
    int64_t since_us = 0;  // when the scan began
  };
  using State = std::variant<Waiting, Blind, OcclusionWait, Reversing, Sweeping, Scanning, NotFound, Returning>;

  /// A drive of the return may run this much past its planned length (odometry) before it ends.
  static constexpr double kDriveSlackM = 0.25;
  /// A turn of the return is done within this of its heading.
  static constexpr double kHeadingToleranceRad = 0.1;
  /// A drive of the return is done within this of its goal, along the heading.
  static constexpr double kArrivedM = 0.05;

  /// Requires a validated config (validate(config, camera)).
  TagSearch(const PickupConfig& config, const CameraModel& camera);

  /// Lost with nothing to search from, and not to be scanned for: Waiting.
  void wait();
  /// The tag was never seen since the start: Scanning from `pose`, its stages from the start, or
  /// Waiting with searching off (search_timeout_us == 0). `first_scan_us` (<= now_us) is when this
  /// pickup's first scan began: a scan started again after blindness ends with the same overall
  /// bound, the sum of its stages' bounds counted from there.
  void scan(int64_t now_us, const RobotPose& pose, int64_t first_scan_us);
  /// No camera frames: Blind, whatever the search was doing.
  void blind();
  /// The tag was just lost (or, with after_occlusion, an occlusion wait is over): chooses the first
  /// side and whether to reverse, then searches, or waits (an occlusion, or search_timeout_us == 0).
  /// `pose` is the robot's newest odometry pose.
  void begin(int64_t now_us, const SearchClue& clue, bool after_occlusion, const RobotPose& pose);

  /// In OcclusionWait for more than occlusion_wait_us: the caller begins the search (after_occlusion).
  bool occlusion_wait_over(int64_t now_us) const;
  /// One control period: the reverse and the sweep, by odometry `pose`, bounded in time (the bounds
  /// allow for round_trip_us). A search that finds nothing in search_timeout_us goes on as the scan (a
  /// never-seen tag's), which ends in NotFound after its last stage. With `place` (a static tag's
  /// last known place), the sweep that has turned both ways goes back in front of it (Returning)
  /// instead of going on round, unless that path is over search_return_max_m or the robot is
  /// already there; the return then goes on as the scan. Zero command unless searching or scanning.
  PickupCommand step(int64_t now_us, const RobotPose& pose, int64_t round_trip_us,
                     const std::optional<TagPlace>& place = std::nullopt);

  bool blind_now() const { return std::holds_alternative<Blind>(state_); }
  bool not_found() const { return std::holds_alternative<NotFound>(state_); }
  /// The operator's reason for the state: lost_waiting, no_frames, searching, scanning or
  /// tag_not_found.
  Reason reason() const;
  const State& state() const { return state_; }
  /// Continues from a snapshot of state().
  void restore(const State& state) { state_ = state; }

 private:
  PickupCommand scan_step(Scanning& scan, int64_t now_us, const RobotPose& pose, int64_t round_trip_us);
  /// Returning from `pose` to the viewpoint of `place`, or nullopt when the return is off, its path
  /// is over search_return_max_m, or the robot already stands at the viewpoint.
  std::optional<Returning> plan_return(int64_t now_us, const Search& search, const RobotPose& pose,
                                       const TagPlace& place) const;
  PickupCommand return_step(Returning& ret, int64_t now_us, const RobotPose& pose, int64_t round_trip_us);

  PickupConfig config_;
  CameraModel camera_;
  State state_ = Waiting{};
};

/// Moves the search state's times by delta_us: since_us of OcclusionWait, of a Search, of Scanning, of
/// Returning and of NotFound, leg_since_us of Sweeping, stage_since_us of Scanning and of Returning.
void shift_times(TagSearch::State& state, int64_t delta_us);

}  // namespace fogbot::server::ibvs
