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

protocol::HelloResult SessionTable::hello(std::uint32_t id, const protocol::Hello& hello, const PeerAddress& from,
                                          std::int64_t now_us) {
  const auto role = keys_->role_of(id);
  // The key file decides the role; a robot key cannot register as an operator or the other way round.
  if (!role || *role != hello.role ||
      (hello.role != protocol::PeerRole::robot && hello.role != protocol::PeerRole::operator_console)) {
    return protocol::HelloResult::not_allowed;
  }
  std::uint32_t bound = 0;
  if (hello.role == protocol::PeerRole::operator_console) {
    if (keys_->role_of(hello.robot_id) != protocol::PeerRole::robot) return protocol::HelloResult::robot_unknown;
    if (!acl_.allows(id, hello.robot_id)) return protocol::HelloResult::not_allowed;
    bound = hello.robot_id;
  }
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

std::vector<Session*> SessionTable::operators_of(std::uint32_t robot_id) {
  std::vector<Session*> out;
  for (auto& [id, s] : sessions_) {
    if (s.role == protocol::PeerRole::operator_console && s.bound_robot == robot_id) out.push_back(&s);
  }
  return out;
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
