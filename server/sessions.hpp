#pragma once
// The relay's registry of robots and operators: who is connected from where, which operator may drive
// which robot (the access list), and when a silent session expires. Pure: time is an argument, and the
// table is bounded in size.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "protocol/clock_sync.hpp"
#include "protocol/keys.hpp"
#include "protocol/messages.hpp"

namespace fogbot::server {

/// Which operator may drive which robot. Text format, one rule a line, '#' comments:
///   allow OPERATOR_ID ROBOT_ID     (either may be '*')
/// An empty list allows every operator to drive every robot.
class AccessList {
 public:
  /// Throws std::invalid_argument naming the line and the reason.
  static AccessList parse(const std::string& text, const std::string& origin);
  [[nodiscard]] bool allows(std::uint32_t operator_id, std::uint32_t robot_id) const;
  [[nodiscard]] std::size_t rules() const { return rules_.size(); }

 private:
  struct Rule {
    std::optional<std::uint32_t> op, robot;  // nullopt: any
  };
  std::vector<Rule> rules_;
};

/// A peer's address as the table sees it (kept opaque so that the table needs no socket types).
struct PeerAddress {
  std::string text;
  bool operator==(const PeerAddress&) const = default;
};

/// One registered robot or operator: plain data, copyable, so that it can be handed to another server.
struct Session {
  std::uint32_t id = 0;
  protocol::PeerRole role = protocol::PeerRole::robot;
  PeerAddress address;
  std::uint32_t bound_robot = 0;  // operators: the robot they drive (0: none)
  bool sent_teleop = false;       // operators: a drive or stop of theirs reached the robot
  std::int64_t opened_us = 0;
  std::int64_t last_heard_us = 0;
  protocol::ClockSync clock;
  std::uint64_t datagrams = 0;
};

class SessionTable {
 public:
  SessionTable(const protocol::Keyring& keys, AccessList acl, std::size_t max_sessions, std::int64_t timeout_us);

  /// A verified hello: opens or refreshes the session. Operators are bound to the robot they ask for
  /// when the access list allows it.
  protocol::HelloResult hello(std::uint32_t id, const protocol::Hello& hello, const PeerAddress& from, std::int64_t now_us);
  /// Any other verified datagram of a registered peer: refreshes it (and its address, which may change
  /// behind NAT). Returns the session, or nullptr when the peer has not said hello.
  Session* heard(std::uint32_t id, const PeerAddress& from, std::int64_t now_us);
  /// The same for a datagram from the address the session already has: nothing to format or copy,
  /// which keeps the relay's per-datagram path free of string work.
  Session* heard(std::uint32_t id, std::int64_t now_us);
  [[nodiscard]] Session* find(std::uint32_t id);
  [[nodiscard]] const Session* find(std::uint32_t id) const;
  /// Calls visit(session) for each operator currently bound to robot_id, in id order. Allocates
  /// nothing: it runs for every datagram a robot sends.
  template <typename Visit>
  void for_each_operator_of(std::uint32_t robot_id, Visit&& visit) const {
    for (const auto& [id, s] : sessions_) {
      if (s.role == protocol::PeerRole::operator_console && s.bound_robot == robot_id) visit(s);
    }
  }
  [[nodiscard]] bool has_operators(std::uint32_t robot_id) const;
  /// Takes over a session another server had (a robot handed over with its operators): refused
  /// (false) when the key file or the access list would not have accepted its hello, or the table is
  /// full. An existing session of that id is replaced.
  bool adopt(const Session& session);
  /// Ends a session at once (its robot is attached to another relay node). False: there was none.
  bool remove(std::uint32_t id) { return sessions_.erase(id) > 0; }
  /// Removes sessions silent for longer than the timeout; returns them (for reporting).
  std::vector<Session> expire(std::int64_t now_us);
  [[nodiscard]] std::size_t size() const { return sessions_.size(); }
  [[nodiscard]] const AccessList& access_list() const { return acl_; }
  [[nodiscard]] std::int64_t timeout_us() const { return timeout_us_; }
  [[nodiscard]] const std::map<std::uint32_t, Session>& all() const { return sessions_; }

 private:
  const protocol::Keyring* keys_;
  /// Whether the key file and the access list let `id` register as `role` (bound to bound_robot).
  [[nodiscard]] protocol::HelloResult admits(std::uint32_t id, protocol::PeerRole role, std::uint32_t bound_robot) const;

  AccessList acl_;
  std::size_t max_sessions_;
  std::int64_t timeout_us_;
  std::map<std::uint32_t, Session> sessions_;
};

}  // namespace fogbot::server
