#pragma once
// Where each robot of the fleet is attached, as this relay node knows it from the bucket
// `<prefix>_attach` (docs/fleet.md, "Who decides what"), and the node's own attachments: whether a
// robot's hello may be accepted here, which write records it (create when the key is absent, else a
// compare-and-swap update on the revision read, only for a higher epoch), what a lost
// compare-and-swap means (read again, decide again, a bounded number of times), and when a robot
// of this node has been superseded (recorded at another node with an epoch at least its own here):
// the node must then stop acting for it at once. Also reports each robot whose recorded node
// changed, for the operators' relay_moved event.
//
// Pure: no NATS, no clock. The adapter passes the watch's updates and the results of the writes it
// started (due_writes), with each event's time.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

namespace fogbot::server::cluster {

/// A robot's record in the bucket.
struct AttachRecord {
  std::uint32_t node_id = 0;
  std::uint64_t epoch = 0;
  std::uint64_t revision = 0;  // the bucket's revision of the value
  bool operator==(const AttachRecord&) const = default;
};

/// A write the adapter is to start, on the key-value worker: create the key (it is absent as far as
/// this node knows) or update it if its revision is still `revision`.
struct AttachWrite {
  std::uint32_t robot_id = 0;
  std::uint64_t epoch = 0;
  bool create = true;
  std::uint64_t revision = 0;  // update only
  bool operator==(const AttachWrite&) const = default;
};

/// A robot whose recorded node changed (from 0: first seen attached).
struct NodeMove {
  std::uint32_t robot_id = 0;
  std::uint32_t from_node = 0;
  std::uint32_t to_node = 0;
  bool operator==(const NodeMove&) const = default;
};

struct AttachRegistryConfig {
  /// Lost compare-and-swaps of one attachment in a row before the registry waits retry_after_us.
  int max_conflicts = 5;
  /// The wait before a failed write (time-out, no connection) or a run of conflicts is tried again.
  std::int64_t retry_after_us = 500'000;
  /// Robots the registry keeps records of (the bucket may hold more; they are counted and ignored).
  std::size_t max_robots = 100'000;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

struct AttachCounters {
  std::uint64_t writes_started = 0, won = 0, conflicts = 0, failures = 0;
  std::uint64_t lost = 0;             // attachments of this node that another node's record superseded
  std::uint64_t refused_hellos = 0;   // hellos of an attachment older than the recorded one
  std::uint64_t records_ignored = 0;  // over max_robots
};

class AttachRegistry {
 public:
  /// Validates the configuration (std::invalid_argument). own_node: this node's id (> 0).
  AttachRegistry(std::uint32_t own_node, const AttachRegistryConfig& config);

  /// Whether a robot's hello with this epoch may be accepted here: not when the bucket records a
  /// newer attachment (a higher epoch, or the same epoch at another node) or this node had a newer
  /// one of the robot. A refusal is counted.
  [[nodiscard]] bool admits(std::uint32_t robot_id, std::uint64_t epoch);
  /// The robot's hello was accepted here: its attachment is to be recorded (due_writes), unless the
  /// same attachment already is.
  void on_attached(std::uint32_t robot_id, std::uint64_t epoch, std::int64_t now_us);
  /// The robot's session here ended by itself (expired): no more writes, nothing to supersede.
  void on_detached(std::uint32_t robot_id);

  /// The writes to start now: at most one in flight per robot. A robot found superseded instead is
  /// reported by take_superseded.
  std::vector<AttachWrite> due_writes(std::int64_t now_us);
  /// Results of a write of due_writes: it took (the value's new revision); it lost the
  /// compare-and-swap (`current`: the record as read again, nothing when the key is absent); it
  /// failed without an answer (time-out, no connection).
  void on_write_done(const AttachWrite& write, std::uint64_t revision, std::int64_t now_us);
  void on_write_conflict(const AttachWrite& write, std::optional<AttachRecord> current, std::int64_t now_us);
  void on_write_failed(const AttachWrite& write, std::int64_t now_us);

  /// A value of the bucket, from its watch (nothing: the key was deleted or purged). Older
  /// revisions than the one known are ignored.
  void on_record(std::uint32_t robot_id, std::optional<AttachRecord> record);

  /// Robots this node must stop acting for now (each reported once), and the robots whose recorded
  /// node changed since the last call.
  std::vector<std::uint32_t> take_superseded();
  std::vector<NodeMove> take_moves();

  [[nodiscard]] std::optional<AttachRecord> record(std::uint32_t robot_id) const;
  /// The robot is attached here (its hello was accepted) and not superseded.
  [[nodiscard]] bool attached_here(std::uint32_t robot_id) const { return local_.contains(robot_id); }
  /// The robot's recorded node (0: none known).
  [[nodiscard]] std::uint32_t node_of(std::uint32_t robot_id) const;
  [[nodiscard]] const std::map<std::uint32_t, AttachRecord>& records() const { return records_; }
  [[nodiscard]] const AttachCounters& counters() const { return counters_; }
  [[nodiscard]] std::uint32_t own_node() const { return own_; }

 private:
  enum class WriteState : std::uint8_t { due, in_flight, recorded };
  struct Local {
    std::uint64_t epoch = 0;
    WriteState state = WriteState::due;
    int conflicts = 0;
    std::int64_t retry_at_us = 0;
  };
  /// Keeps `record` unless an equal or newer revision is known; reports a change of node.
  void learn(std::uint32_t robot_id, const AttachRecord& record);
  /// Whether `record` (of another node or a newer attachment) supersedes the local attachment.
  [[nodiscard]] bool supersedes(const AttachRecord& record, const Local& local) const;
  void supersede(std::uint32_t robot_id);
  /// The write's attachment is still the robot's local one.
  [[nodiscard]] Local* current(const AttachWrite& write);

  std::uint32_t own_;
  AttachRegistryConfig config_;
  std::map<std::uint32_t, AttachRecord> records_;
  std::map<std::uint32_t, Local> local_;
  std::map<std::uint32_t, std::uint64_t> last_epoch_here_;  // refuses a late hello of an older attachment
  std::vector<std::uint32_t> superseded_;
  std::vector<NodeMove> moves_;
  AttachCounters counters_;
};

}  // namespace fogbot::server::cluster
