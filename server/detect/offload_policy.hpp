#pragma once
// Where a relay node's camera frames are detected (docs/fleet.md, "Detection workers"): on the node
// while its detection keeps up, on the fleet's detection workers when its queue or its CPU says it
// does not. Pure: time is an argument, frames are values, nothing here touches NATS or a thread.
//
// Two parts. OffloadGate decides for the whole node from load samples (the local workers' dropped
// frames, the node's CPU) with hysteresis, and stops offloading while workers do not answer.
// OffloadSchedule keeps, per robot, the order of its frames: one job in flight at a time with a
// deadline, the newest frame waiting behind it (an older waiting frame is dropped, as the local
// worker's slot does), and the robot's search state at the node while its frames go out, so that
// the search continues from exactly the state the last detected frame left (local or remote). A
// worker that dies mid-frame costs that frame: at its deadline the waiting frame goes on.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "server/detect/detect_job.hpp"
#include "server/vision/frame_pipeline.hpp"

namespace fogbot::server::detect {

enum class OffloadMode : std::uint8_t {
  never = 0,   // every frame on the node (the default; a single server always)
  automatic,   // offload while the node's detection does not keep up
  always,      // offload every frame while workers answer (tests, a node with no detection of its own)
};
const char* to_string(OffloadMode mode);
/// "never", "auto", "always"; nothing for anything else.
std::optional<OffloadMode> parse_offload_mode(const char* text);

struct OffloadConfig {
  OffloadMode mode = OffloadMode::never;
  /// An offloaded frame not answered within this is lost; the robot's next frame goes on.
  std::int64_t deadline_us = 250'000;
  /// automatic: the load is judged over windows of this length.
  std::int64_t window_us = 500'000;
  /// automatic: offload when, in a window, the local workers dropped more than this fraction of the
  /// frames submitted to them (a frame replaced in a worker's slot: detection is behind)...
  double behind_drop_fraction = 0.05;
  /// ...or the node used more than this fraction of the machine's cores.
  double cpu_high_fraction = 0.85;
  /// automatic: detect locally again once the node uses less than this and has offloaded for
  /// hold_us at least (below cpu_high_fraction by more than the detection's share, or it would
  /// come straight back).
  double cpu_low_fraction = 0.50;
  std::int64_t hold_us = 5'000'000;
  /// An offloaded frame lost at its deadline when no reply at all came for workers_silent_us (or
  /// none ever did) means no worker is there: frames stay on the node for workers_absent_us, then
  /// offloading is tried again. Lost frames while replies flow are overload, not absence.
  std::int64_t workers_silent_us = 1'000'000;
  std::int64_t workers_absent_us = 5'000'000;
  /// Jobs in flight from this node at once, a window that grows by one per answered job and halves
  /// per lost one (between 1 and max_in_flight), so that under overload jobs wait here, newest frame
  /// per robot and robots in turn, instead of in the workers' queues until their deadlines pass.
  int initial_in_flight = 4;
  int max_in_flight = 256;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Cumulative counters of the node, sampled by its adapter.
struct LoadSample {
  std::uint64_t local_submitted = 0;  // frames handed to the node's own detection workers
  std::uint64_t local_dropped = 0;    // of those, replaced before they were searched
  double cpu_s = 0;                   // the node process's CPU time (user + system)
  int cores = 1;                      // the machine's
};

/// Why the gate is where it is (the report's).
enum class GateReason : std::uint8_t { mode_never, mode_always, keeping_up, behind, cpu_high, holding, workers_absent };
const char* to_string(GateReason reason);

class OffloadGate {
 public:
  /// Validates config (std::invalid_argument).
  explicit OffloadGate(const OffloadConfig& config);

  /// A load sample at now_us; a window ends when window_us has passed since the last one judged.
  void on_sample(std::int64_t now_us, const LoadSample& sample);
  /// An offloaded frame answered, or lost at its deadline.
  void on_answered(std::int64_t now_us);
  void on_timed_out(std::int64_t now_us);

  /// Whether frames go to workers now.
  [[nodiscard]] bool offloading(std::int64_t now_us) const;
  [[nodiscard]] GateReason reason(std::int64_t now_us) const;
  [[nodiscard]] std::uint64_t switches() const { return switches_; }
  /// Of the switches, those to the workers, by the reason they were made (the reason itself is
  /// gone once the gate comes back; the report keeps what it was).
  [[nodiscard]] std::uint64_t offloaded_behind() const { return offloaded_behind_; }
  [[nodiscard]] std::uint64_t offloaded_cpu_high() const { return offloaded_cpu_high_; }
  /// The last window's figures.
  [[nodiscard]] double last_drop_fraction() const { return last_drop_fraction_; }
  [[nodiscard]] double last_cpu_fraction() const { return last_cpu_fraction_; }

 private:
  OffloadConfig config_;
  std::optional<std::int64_t> window_start_us_;
  LoadSample window_start_;
  bool busy_ = false;  // automatic: the node's own detection is judged behind
  GateReason busy_reason_ = GateReason::keeping_up;
  std::int64_t busy_since_us_ = 0;
  std::optional<std::int64_t> last_answer_us_;
  std::optional<std::int64_t> absent_until_us_;
  std::uint64_t switches_ = 0, offloaded_behind_ = 0, offloaded_cpu_high_ = 0;
  double last_drop_fraction_ = 0, last_cpu_fraction_ = 0;
};

/// A whole camera frame of a robot.
struct Frame {
  std::uint32_t frame_id = 0;
  std::int64_t capture_us = 0;
  std::vector<std::uint8_t> jpeg;
};

/// What to do with a frame.
struct FrameStep {
  enum class Kind : std::uint8_t {
    none,   // nothing now (the frame waits behind the robot's job in flight)
    local,  // hand the frame to the node's own worker; first restore `tracking` into it, if set
    job,    // send the frame to the workers as job `job_id`, with `tracking`
  };
  Kind kind = Kind::none;
  std::uint32_t robot_id = 0;
  Frame frame;
  std::uint64_t job_id = 0;
  std::optional<vision::TrackingState> tracking;
};

/// How a reply was taken.
enum class ReplyUse : std::uint8_t {
  accepted,  // the robot's job in flight: its result is the robot's detection, its state the robot's
  stale,     // no such job in flight (answered after its deadline, a duplicate, another robot's)
};

class OffloadSchedule {
 public:
  struct Counts {
    std::uint64_t jobs = 0;          // frames sent to workers
    std::uint64_t answered = 0;      // replies accepted
    std::uint64_t timed_out = 0;     // jobs lost at their deadline
    std::uint64_t stale = 0;         // replies not accepted
    std::uint64_t replaced = 0;      // waiting frames replaced by a newer one (dropped)
    std::uint64_t local = 0;         // frames detected on the node
    std::uint64_t held_for_window = 0;  // frames that waited for a place in the in-flight window
    std::uint64_t waited_for_local = 0;  // frames that waited for the local worker to finish its own
  };

  /// job ids start at first_job_id (the node's wall clock in microseconds at start, so that a
  /// restarted node's jobs are never taken for its earlier ones). Validates the gate's config.
  OffloadSchedule(const OffloadConfig& config, std::uint64_t first_job_id);

  OffloadGate& gate() { return gate_; }
  [[nodiscard]] const OffloadGate& gate() const { return gate_; }

  /// A whole frame of robot_id. local_idle_state: the robot's search state in the node's own worker
  /// when that worker has nothing pending or in progress (or has never run), else nothing: a robot's
  /// frames move to the workers only from an idle local worker, so that no frame's state is lost.
  /// While offloading, a frame of a robot whose local worker is busy is not given to that worker (a
  /// robot behind its own detection would never leave it idle): it waits here, the newest one, until
  /// the worker has finished what it holds (on_local_idle), and then goes out with its state.
  FrameStep on_frame(std::uint32_t robot_id, Frame frame, std::int64_t now_us,
                     const std::optional<vision::TrackingState>& local_idle_state);
  /// The robots whose frame waits for their local worker to be idle (the adapter polls those workers).
  [[nodiscard]] const std::set<std::uint32_t>& waiting_for_local() const { return waiting_for_local_; }
  /// robot_id's local worker is idle with `state`: its waiting frame goes on (its step appended).
  void on_local_idle(std::uint32_t robot_id, const vision::TrackingState& state, std::int64_t now_us,
                     std::vector<FrameStep>& steps);
  /// A reply from a worker (authenticated by the caller). When accepted, the steps of the frames
  /// that go on now (this robot's waiting one, robots waiting for the window) are appended.
  ReplyUse on_reply(const DetectReply& reply, std::int64_t now_us, std::vector<FrameStep>& steps);
  /// Jobs past their deadline are lost; each robot's waiting frame goes on (its steps appended). A
  /// frame waiting for its local worker goes to that worker once offloading has stopped.
  void on_tick(std::int64_t now_us, std::vector<FrameStep>& steps);

  /// The robot's search state while it is held here (its frames are with the workers), else nothing.
  [[nodiscard]] std::optional<vision::TrackingState> held_tracking(std::uint32_t robot_id) const;
  /// Replaces the held state (a checkpoint resumed, a camera of another size); false when the
  /// robot's state is not held here (its owner is the local worker).
  bool set_held_tracking(std::uint32_t robot_id, const vision::TrackingState& state);
  [[nodiscard]] bool in_flight(std::uint32_t robot_id) const;
  /// Jobs in flight now, and the window's size.
  [[nodiscard]] int jobs_in_flight() const { return in_flight_; }
  [[nodiscard]] double window() const { return window_; }
  [[nodiscard]] const Counts& counts() const { return counts_; }

 private:
  struct Robot {
    bool remote = false;  // the state is held here, not in the local worker
    vision::TrackingState tracking;
    std::optional<std::uint64_t> job_id;
    std::int64_t deadline_us = 0;
    std::optional<Frame> waiting;
    bool queued = false;  // in window_queue_: its waiting frame goes when the window has room
    bool draining = false;  // in waiting_for_local_: its waiting frame goes when the local worker is idle
  };
  /// The step of a robot's frame when nothing is in flight.
  /// local_idle_state as in on_frame; only read for a robot whose state is in the local worker.
  FrameStep dispatch(std::uint32_t robot_id, Robot& robot, Frame frame, std::int64_t now_us,
                     const std::optional<vision::TrackingState>& local_idle_state);

  /// Frames of robots waiting for the window, in turn, while it has room (or offloading stopped).
  void release(std::int64_t now_us, std::vector<FrameStep>& steps);

  OffloadConfig config_;
  OffloadGate gate_;
  std::uint64_t next_job_id_;
  double window_;
  int in_flight_ = 0;
  std::deque<std::uint32_t> window_queue_;
  std::set<std::uint32_t> waiting_for_local_;
  std::map<std::uint32_t, Robot> robots_;
  Counts counts_;
};

}  // namespace fogbot::server::detect
