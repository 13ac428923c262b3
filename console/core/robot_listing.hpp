#pragma once
// fogbot-console --list (docs/fleet.md): ask a relay node for the fleet's robots, page by page, and
// print them as a table. ListQuery decides whom to ask and what: it tries the nodes of the list in
// turn (a node that refuses, does not answer, or falls silent is given up), asks for the pages one
// after the other (again after a while when an answer is lost), starts over when the list changed
// while it paged, and says when the list is complete or no node answered. Pure: every time is an
// argument; the adapter (console/list_app.*) does the sockets.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fogbot::console {

/// One robot of the fleet as its relay node last saw it.
struct RobotRow {
  std::uint32_t robot_id = 0;
  std::uint32_t node_id = 0;  ///< the node it is attached to; 0: none
  std::string state;          ///< "online", "silent" or "offline"
  double rtt_ms = 0;          ///< the node's smoothed round trip to it
  double heard_age_ms = 0;    ///< since the node last heard it
};

/// One page of the list as a node answered it: rows[0] is entry `first` of `total`.
struct ListPage {
  std::uint32_t request_id = 0;
  std::uint16_t first = 0;
  std::uint16_t total = 0;
  std::vector<RobotRow> rows;
};

/// A page to ask for (a protocol::ListRequest).
struct PageRequest {
  std::uint32_t request_id = 0;
  std::uint16_t first = 0;
  bool operator==(const PageRequest&) const = default;
};

struct ListQueryConfig {
  std::size_t nodes = 1;                       ///< relay nodes on the list
  std::int64_t answer_timeout_us = 1'000'000;  ///< a node silent this long (or never heard) is given up
  std::int64_t resend_us = 250'000;            ///< an unanswered page request goes out again after this
  int max_restarts = 3;                        ///< start-overs after the list changed while paging
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// A node given up, and why ("refused (not_allowed)", "no answer", "fell silent").
struct NodeFailure {
  std::size_t index = 0;
  std::string why;
  bool operator==(const NodeFailure&) const = default;
};

/// What a tick asks the adapter to do.
struct ListStep {
  std::optional<std::size_t> move_to;   ///< talk to this node of the list from now on (hello again)
  std::optional<PageRequest> request;   ///< send this request to the current node
  bool done = false;                    ///< the list is complete: print rows()
  bool gave_up = false;                 ///< every node was given up: failures() says why
};

class ListQuery {
 public:
  /// Asks node 0 first. Request ids count up from `first_request_id` (one per node and start-over).
  ListQuery(const ListQueryConfig& config, std::uint32_t first_request_id, std::int64_t now_us);

  /// A verified datagram of the current node.
  void on_heard(std::int64_t now_us);
  /// The current node's answer to our hello; `why` names a refusal ("robot_unknown").
  void on_hello_result(bool accepted, const std::string& why, std::int64_t now_us);
  /// A page from the current node. Pages of an older request are ignored.
  void on_page(const ListPage& page, std::int64_t now_us);
  /// What to do now.
  ListStep tick(std::int64_t now_us);

  [[nodiscard]] bool complete() const;
  /// The list, ordered as the node gave it (by robot id); complete when done.
  [[nodiscard]] const std::vector<RobotRow>& rows() const { return rows_; }
  /// The nodes given up so far, in order.
  [[nodiscard]] const std::vector<NodeFailure>& failures() const { return failures_; }
  [[nodiscard]] std::size_t current() const { return current_; }
  [[nodiscard]] std::uint32_t request_id() const { return request_id_; }

 private:
  void start_over(std::int64_t now_us);
  void give_up(const std::string& why, ListStep& step, std::int64_t now_us);

  ListQueryConfig config_;
  std::size_t current_ = 0;
  std::size_t tried_ = 1;  // nodes asked so far, the current one included
  std::uint32_t request_id_;
  int restarts_ = 0;
  std::int64_t attempt_started_us_;
  std::int64_t last_heard_us_ = 0;
  bool heard_ = false;
  bool accepted_ = false;
  std::optional<std::string> refused_;
  bool gave_up_ = false;
  std::optional<std::uint16_t> total_;
  std::vector<RobotRow> rows_;
  std::vector<bool> filled_;
  std::optional<std::int64_t> last_request_us_;
  std::vector<NodeFailure> failures_;
};

/// The table fogbot-console --list prints: a header, then one line per robot (robot, node, state,
/// round trip, last heard), "-" where a robot attached nowhere has no value.
std::string format_robot_table(const std::vector<RobotRow>& rows);

}  // namespace fogbot::console
