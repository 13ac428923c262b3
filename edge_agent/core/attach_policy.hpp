#pragma once
// Which relay node the edge obeys (docs/fleet.md, "Who decides what"). The edge is attached to one
// node of its list at a time and admits only that node's datagrams, from that node's address; the
// datagrams of any other node are dropped and counted per node, so two nodes can never drive one
// robot whatever the cluster believes. When the attached node falls silent for the link time-out
// (the robot has stopped by its own liveness by then) or refuses the edge's hello, the edge moves
// to the next node of the list (RelayRotation) with an attachment epoch one higher. The policy
// also keeps the record a test needs to prove the rule held: every attachment (node, epoch, when,
// when the first drive was obeyed through it) and, per node, when its last obeyed command arrived.
//
// Pure: time is an argument; nothing allocates after construction.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "common/relay_rotation.hpp"

namespace fogbot::edge {

/// The relay nodes and how the edge moves between them.
struct AttachConfig {
  /// The nodes' sender ids in the order of the list (--server-id); unique, non-zero, at least one.
  std::vector<uint32_t> node_ids{1};
  int64_t silence_us = 1'000'000;      ///< the link time-out: a node silent this long is left
  int64_t refusal_wait_us = 500'000;   ///< after a refused hello, this long before moving on
  uint64_t first_epoch = 1;            ///< the first attachment's epoch (the edge's start wall time, us)
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// What became of one verified datagram.
enum class Admission : uint8_t {
  obey,           ///< the attached node's, from its address
  other_node,     ///< another node of the list: dropped
  wrong_address,  ///< the attached node's id from an address that is not the node's: dropped
  unknown_node,   ///< a sender that is no node of the list: dropped
};
/// "obey", "other_node", "wrong_address", "unknown_node".
const char* to_string(Admission admission);

/// One attachment: the node, the epoch it was asked with, and its times on the edge clock.
struct Attachment {
  uint32_t node_id = 0;
  uint64_t epoch = 0;
  int64_t started_us = 0;                 ///< the first hello to the node went out
  std::optional<int64_t> accepted_us;     ///< the node accepted the hello
  std::optional<int64_t> first_drive_us;  ///< the first drive obeyed through it: control is back
};

/// What one node of the list sent, as the policy judged it.
struct NodeCounts {
  uint64_t admitted = 0;       ///< datagrams obeyed while the node was attached
  uint64_t other_node = 0;     ///< dropped: the node was not the attached one
  uint64_t wrong_address = 0;  ///< dropped: its id, but not from its address
  uint64_t commands = 0;       ///< commands of it that acted (see on_command_obeyed)
  std::optional<int64_t> last_command_us;  ///< when its last command that acted arrived
};

/// A move to another node: whom to say hello to, with which epoch.
struct AttachMove {
  std::size_t index = 0;
  uint32_t node_id = 0;
  uint64_t epoch = 0;
};

class AttachPolicy {
 public:
  /// Attachment records kept (the latest); older ones are only counted in attachments_total().
  static constexpr std::size_t kMaxAttachments = 256;

  /// Attached to the first node of the list from now_us, with the first epoch. Validates.
  AttachPolicy(const AttachConfig& config, int64_t now_us);

  /// A verified datagram of `sender_id` that came from the address of node `from_node` of the list
  /// (nullopt: no node's address). Only Admission::obey may reach the session or the command unit.
  Admission admit(uint32_t sender_id, std::optional<std::size_t> from_node, int64_t now_us);
  /// The attached node answered the hello (an admitted HelloAck): accepted or refused.
  void on_hello_result(bool accepted, int64_t now_us);
  /// A command of the attached node acted: a drive the command unit accepted (drive = true), or a
  /// stop, e-stop, release, arm or mode request handed to it.
  void on_command_obeyed(bool drive, int64_t now_us);
  /// The move due now, if any (after the attached node's silence, or a while after its refusal).
  /// From then on only the new node is admitted. Never with a single node.
  std::optional<AttachMove> tick(int64_t now_us);

  [[nodiscard]] std::size_t attached() const { return rotation_.current(); }
  [[nodiscard]] uint32_t attached_id() const { return config_.node_ids[rotation_.current()]; }
  /// How many relay nodes the list holds.
  [[nodiscard]] std::size_t nodes() const { return config_.node_ids.size(); }
  [[nodiscard]] uint64_t epoch() const { return epoch_; }
  [[nodiscard]] std::uint64_t moves() const { return rotation_.moves(); }
  /// Why the last move left its node.
  [[nodiscard]] RelayMoveCause last_cause() const { return rotation_.last_cause(); }
  [[nodiscard]] const std::vector<Attachment>& attachments() const { return attachments_; }
  [[nodiscard]] std::uint64_t attachments_total() const { return attachments_total_; }
  [[nodiscard]] const NodeCounts& counts(std::size_t index) const { return counts_.at(index); }
  [[nodiscard]] const AttachConfig& config() const { return config_; }

 private:
  void begin_attachment(int64_t now_us);
  [[nodiscard]] std::optional<std::size_t> index_of(uint32_t sender_id) const;

  AttachConfig config_;
  RelayRotation rotation_;
  uint64_t epoch_;
  std::vector<Attachment> attachments_;  // reserved at construction, the latest kMaxAttachments
  std::uint64_t attachments_total_ = 0;
  std::vector<NodeCounts> counts_;       // one per node of the list
};

}  // namespace fogbot::edge
