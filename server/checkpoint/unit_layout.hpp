#pragma once
// The checkpoint layout of the pickup controller's units' states (server/ibvs/): a frame's features,
// a pose, the odometry history, the target tracker, the target estimator, the grasp supervisor and
// the tag search. Each `layout` writes its fields (CheckpointWriter) or reads and checks them
// (CheckpointReader) in one order; docs/fleet.md, "The pickup checkpoint", gives the whole
// layout.
#include "server/checkpoint/checkpoint_io.hpp"
#include "server/ibvs/grasp_supervisor.hpp"
#include "server/ibvs/tag_search.hpp"
#include "server/ibvs/target_estimator.hpp"

namespace fogbot::server::checkpoint {

/// visible, centre, size, tag id, capture time: 37 bytes. A visible frame's values are finite with a
/// size > 0 (what PickupController::on_features accepts); an invisible one's are never read.
void layout(CheckpointWriter& out, const ibvs::Features& features);
void layout(CheckpointReader& in, ibvs::Features& features);

/// x, y, heading, height: 32 bytes, finite.
void layout(CheckpointWriter& out, const ibvs::RobotPose& pose);
void layout(CheckpointReader& in, ibvs::RobotPose& pose);

/// A count (at most MotionHistory::capacity), whether the coordinates are floats, then each sample:
/// time, x, y, heading, height. Times strictly increase, values are finite. Telemetry carries floats,
/// so a robot's history is written as floats (24 bytes a sample instead of 40) without losing a bit.
void layout(CheckpointWriter& out, const ibvs::MotionHistory::State& history);
void layout(CheckpointReader& in, ibvs::MotionHistory::State& history);

/// Per axis: initialised, then (if it is) updates, last update time, state and covariance.
void layout(CheckpointWriter& out, const ibvs::TargetTracker::State& tracker);
void layout(CheckpointReader& in, ibvs::TargetTracker::State& tracker);

/// History, tracker, whether a sighting is held, then (if it is) the sighting, which is visible.
void layout(CheckpointWriter& out, const ibvs::TargetEstimator::State& estimator);
void layout(CheckpointReader& in, ibvs::TargetEstimator::State& estimator);

/// Retries, grasp start, moved frames, hands closed, back-off start and pose, the pending abort.
void layout(CheckpointWriter& out, const ibvs::GraspSupervisor::State& grasp);
void layout(CheckpointReader& in, ibvs::GraspSupervisor::State& grasp);

/// The alternative's index (Waiting, Blind, OcclusionWait, Reversing, Sweeping, Scanning, NotFound,
/// Returning), then its fields.
void layout(CheckpointWriter& out, const ibvs::TagSearch::State& search);
void layout(CheckpointReader& in, ibvs::TagSearch::State& search);

}  // namespace fogbot::server::checkpoint
