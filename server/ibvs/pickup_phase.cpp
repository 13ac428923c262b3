#include "server/ibvs/pickup_phase.hpp"

namespace fogbot::server::ibvs {

const char* to_string(Phase phase) {
  switch (phase) {
    case Phase::idle: return "idle";
    case Phase::approach: return "approach";
    case Phase::align_height: return "align_height";
    case Phase::grasp: return "grasp";
    case Phase::done: return "done";
    case Phase::failed: return "failed";
    case Phase::lost: return "lost";
    case Phase::back_off: return "back_off";
  }
  return "unknown";
}

const char* to_string(Reason reason) {
  switch (reason) {
    case Reason::not_started: return "not started";
    case Reason::cancelled: return "cancelled by the operator";
    case Reason::waiting_for_tag: return "waiting for the tag";
    case Reason::centring: return "phase 1: centre line and size";
    case Reason::aligning_height: return "phase 2: height";
    case Reason::dwelling: return "in tolerance, dwelling";
    case Reason::target_moving: return "in tolerance, target still moving";
    case Reason::coasting: return "tag not seen, coasting on the prediction";
    case Reason::lost_waiting: return "lost, waiting";
    case Reason::searching: return "tag left the view, searching";
    case Reason::no_frames: return "no camera frames, waiting";
    case Reason::grasp_requested: return "phase 3: grasp requested";
    case Reason::grasp_succeeded: return "grasp succeeded";
    case Reason::grasp_failed: return "grasp failed";
    case Reason::grasp_timeout: return "no grasp report in time";
    case Reason::box_moved: return "box moved during the grasp";
    case Reason::backing_off: return "backing off to retry";
    case Reason::retries_exhausted: return "retries exhausted";
    case Reason::pickup_timeout: return "pickup timed out";
    case Reason::bad_estimate: return "tag estimate at or behind the camera";
    case Reason::scanning: return "tag not seen yet, scanning";
    case Reason::tag_not_found: return "no tag found";
  }
  return "unknown";
}

}  // namespace fogbot::server::ibvs
