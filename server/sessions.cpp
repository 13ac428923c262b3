#include "server/sessions.hpp"

#include <sstream>
#include <stdexcept>

namespace fogbot::server {
namespace {

std::optional<std::uint32_t> parse_id(const std::string& text, bool& ok) {
  ok = true;
  if (text == "*") return std::nullopt;
  try {
    std::size_t used = 0;
    const unsigned long v = std::stoul(text, &used);
    if (used == text.size() && v > 0 && v <= 0xFFFFFFFFul) return static_cast<std::uint32_t>(v);
  } catch (const std::exception&) {
  }
  ok = false;
  return std::nullopt;
}

}  // namespace

AccessList AccessList::parse(const std::string& text, const std::string& origin) {
  AccessList acl;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string verb, op, robot, extra;
    if (!(words >> verb)) continue;
    auto fail = [&](const std::string& why) {
      throw std::invalid_argument(origin + ":" + std::to_string(n) + ": " + why);
    };
    if (verb != "allow") fail("expected 'allow OPERATOR_ID ROBOT_ID', got '" + verb + "'");
    if (!(words >> op >> robot) || (words >> extra)) fail("expected 'allow OPERATOR_ID ROBOT_ID'");
    bool ok_op = false, ok_robot = false;
    Rule rule{parse_id(op, ok_op), parse_id(robot, ok_robot)};
    if (!ok_op) fail("operator id '" + op + "' is not a number or '*'");
    if (!ok_robot) fail("robot id '" + robot + "' is not a number or '*'");
    acl.rules_.push_back(rule);
  }
  return acl;
}

bool AccessList::allows(std::uint32_t operator_id, std::uint32_t robot_id) const {
  if (rules_.empty()) return true;
  for (const auto& r : rules_) {
    if ((!r.op || *r.op == operator_id) && (!r.robot || *r.robot == robot_id)) return true;
  }
  return false;
}

SessionTable::SessionTable(const protocol::Keyring& keys, AccessList acl, std::size_t max_sessions,
                           std::int64_t timeout_us)
    : keys_(&keys), acl_(std::move(acl)), max_sessions_(max_sessions), timeout_us_(timeout_us) {
  if (max_sessions == 0) throw std::invalid_argument("max sessions must be > 0");
  if (timeout_us <= 0) throw std::invalid_argument("session timeout must be > 0");
}

protocol::HelloResult SessionTable::admits(std::uint32_t id, protocol::PeerRole role, std::uint32_t bound_robot) const {
  const auto key_role = keys_->role_of(id);
  // The key file decides the role; a robot key cannot register as an operator or the other way round.
  if (!key_role || *key_role != role ||
      (role != protocol::PeerRole::robot && role != protocol::PeerRole::operator_console)) {
    return protocol::HelloResult::not_allowed;
  }
  if (role == protocol::PeerRole::operator_console) {
    if (keys_->role_of(bound_robot) != protocol::PeerRole::robot) return protocol::HelloResult::robot_unknown;
    if (!acl_.allows(id, bound_robot)) return protocol::HelloResult::not_allowed;
  }
  return protocol::HelloResult::accepted;
}

protocol::HelloResult SessionTable::hello(std::uint32_t id, const protocol::Hello& hello, const PeerAddress& from,
                                          std::int64_t now_us) {
  const std::uint32_t bound = hello.role == protocol::PeerRole::operator_console ? hello.robot_id : 0;
  if (const auto admitted = admits(id, hello.role, bound); admitted != protocol::HelloResult::accepted) return admitted;
  auto it = sessions_.find(id);
  if (it == sessions_.end()) {
    if (sessions_.size() >= max_sessions_) return protocol::HelloResult::full;
    Session s;
    s.id = id;
    s.role = hello.role;
    s.opened_us = now_us;
    it = sessions_.emplace(id, std::move(s)).first;
  }
  it->second.address = from;
  it->second.bound_robot = bound;
  it->second.last_heard_us = now_us;
  ++it->second.datagrams;
  return protocol::HelloResult::accepted;
}

Session* SessionTable::heard(std::uint32_t id, const PeerAddress& from, std::int64_t now_us) {
  auto it = sessions_.find(id);
  if (it == sessions_.end()) return nullptr;
  it->second.address = from;
  it->second.last_heard_us = now_us;
  ++it->second.datagrams;
  return &it->second;
}

Session* SessionTable::heard(std::uint32_t id, std::int64_t now_us) {
  auto it = sessions_.find(id);
  if (it == sessions_.end()) return nullptr;
  it->second.last_heard_us = now_us;
  ++it->second.datagrams;
  return &it->second;
}

Session* SessionTable::find(std::uint32_t id) {
  auto it = sessions_.find(id);
  return it == sessions_.end() ? nullptr : &it->second;
}

const Session* SessionTable::find(std::uint32_t id) const {
  auto it = sessions_.find(id);
  return it == sessions_.end() ? nullptr : &it->second;
}

bool SessionTable::has_operators(std::uint32_t robot_id) const {
  bool any = false;
  for_each_operator_of(robot_id, [&](const Session&) { any = true; });
  return any;
}

bool SessionTable::adopt(const Session& session) {
  const std::uint32_t bound = session.role == protocol::PeerRole::operator_console ? session.bound_robot : 0;
  if (session.id == 0 || admits(session.id, session.role, bound) != protocol::HelloResult::accepted) return false;
  if (!sessions_.contains(session.id) && sessions_.size() >= max_sessions_) return false;
  Session adopted = session;
  adopted.bound_robot = bound;
  sessions_.insert_or_assign(session.id, std::move(adopted));
  return true;
}

std::vector<Session> SessionTable::expire(std::int64_t now_us) {
  std::vector<Session> gone;
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    if (now_us - it->second.last_heard_us > timeout_us_) {
      gone.push_back(it->second);
      it = sessions_.erase(it);
    } else {
      ++it;
    }
  }
  return gone;
}

}  // namespace fogbot::server
