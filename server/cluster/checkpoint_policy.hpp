#pragma once
// When a relay node checkpoints a robot's pickup and when it resumes one (docs/fleet.md, "What
// happens when"). Writing: at every cloud-controller step while the pickup of a robot attached here
// runs; the checkpoint is deleted when the pickup ends while the robot is still here (done, failed,
// cancelled), and kept when the robot left (the node it moved to may need it). Resuming: when a
// robot attaches here its checkpoint is read; it is resumed if it is fresh by its writer's wall
// time, was written by another attachment than this one, and the robot's first telemetry here says
// its pickup is active (the edge still runs it), unless a pickup already runs here. Also the clock
// shift for the resumed times. Pure: time is an argument.
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>

#include "server/cluster/signed_record.hpp"

namespace fogbot::server::cluster {

struct CheckpointPolicyConfig {
  /// A checkpoint written longer ago than this (writer's wall time) is not resumed.
  std::int64_t fresh_us = 5'000'000;
  /// A checkpoint read at attach waits this long for the robot's first telemetry, then is dropped.
  std::int64_t wait_for_telemetry_us = 2'000'000;
  void validate() const;
};

/// What to do with a robot's checkpoint at a cloud-controller step.
enum class CheckpointAction : std::uint8_t { none, write, erase };

/// Why a checkpoint read at attach was not resumed.
enum class ResumeRefusal : std::uint8_t { none, absent, stale, own_attachment, robot_not_in_pickup, already_running, waited_too_long };
inline constexpr std::size_t kResumeRefusals = 7;
const char* to_string(ResumeRefusal refusal);

struct CheckpointCounters {
  std::uint64_t written = 0, erased = 0, read = 0, resumed = 0;
  std::array<std::uint64_t, kResumeRefusals> refused{};
};

class CheckpointPolicy {
 public:
  /// Validates the configuration (std::invalid_argument).
  explicit CheckpointPolicy(const CheckpointPolicyConfig& config);

  /// A cloud-controller step of a robot attached here (robot_here: its session is here; pickup_active:
  /// its pickup here runs).
  CheckpointAction on_step(std::uint32_t robot_id, bool robot_here, bool pickup_active);
  /// The robot left this node: it has nothing to write (and its checkpoint stays).
  void on_left(std::uint32_t robot_id);

  /// The robot attached here with this epoch: whether its checkpoint is to be read (once per
  /// attachment).
  bool on_attached(std::uint32_t robot_id, std::uint64_t epoch, std::int64_t now_us);
  /// The checkpoint read for the robot (nothing: none stored or unreadable), with this node's wall
  /// clock now. Kept until the robot's telemetry decides, if it may be resumed.
  void on_read(std::uint32_t robot_id, std::optional<SignedRecord> record, std::int64_t wall_now_us, std::int64_t now_us);
  /// The robot's telemetry here: the checkpoint to resume now, if any (each is resumed or refused
  /// once). local_pickup_active: a pickup of this robot already runs here.
  std::optional<SignedRecord> on_telemetry(std::uint32_t robot_id, bool robot_pickup_active, bool local_pickup_active,
                                           std::int64_t now_us);
  /// Drops checkpoints that waited too long for telemetry.
  void expire(std::int64_t now_us);

  [[nodiscard]] const CheckpointCounters& counters() const { return counters_; }

 private:
  struct Held {
    std::uint64_t epoch = 0;       // the attachment it was read for
    std::optional<SignedRecord> record;
    std::int64_t read_at_us = 0;
    bool read_done = false;
  };
  void refuse(ResumeRefusal why) { ++counters_.refused[static_cast<std::size_t>(why)]; }

  CheckpointPolicyConfig config_;
  std::map<std::uint32_t, bool> writing_;  // robot -> its pickup ran at the last step
  std::map<std::uint32_t, Held> held_;
  CheckpointCounters counters_;
};

/// The shift that moves a checkpoint's times (writer's monotonic clock) into this node's clock: the
/// writer's measured offset when known (writer clock minus ours), else the difference of the two
/// clocks' readings against the wall clock (writer's mono and wall at writing, ours now), which
/// is as good as the two machines' wall clocks agree.
std::int64_t checkpoint_shift_us(std::optional<std::int64_t> writer_offset_us, const SignedRecord& record,
                                 std::int64_t mono_now_us, std::int64_t wall_now_us);

}  // namespace fogbot::server::cluster
