#pragma once
// Which relay node of a list a client (the edge, the console) talks to, and when it moves on to the
// next (docs/fleet.md): after a silence of the node it talks to (no datagram of it for silence_us,
// counted from the last one or from the move to it), or a while after the node refused its hello.
// The order is the list's, round and round. With one node nothing ever moves: the client keeps
// saying hello to it, as a single-server client does. Pure: every time is an argument.
#include <cstddef>
#include <cstdint>
#include <optional>

namespace fogbot {

/// Why the rotation left a node.
enum class RelayMoveCause : std::uint8_t { silence, refusal };
/// "silence", "refusal".
const char* to_string(RelayMoveCause cause);

struct RelayRotationConfig {
  std::size_t nodes = 1;                // how many relay nodes the list holds
  std::int64_t silence_us = 1'000'000;  // a node silent this long is left (the session's silence)
  /// After a refused hello, this long before moving on (the hello period: one more hello may be
  /// answered differently, and a refusing node is not hammered).
  std::int64_t refusal_wait_us = 500'000;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

class RelayRotation {
 public:
  /// Starts at node 0, silent since now_us. Validates the configuration.
  RelayRotation(const RelayRotationConfig& config, std::int64_t now_us);

  /// A verified datagram of the current node (the caller checked it is that node's).
  void on_heard(std::int64_t now_us);
  /// The current node answered our hello: accepted (a pending move after a refusal is void) or
  /// refused (a move falls due refusal_wait_us after the first refusal).
  void on_hello_result(bool accepted, std::int64_t now_us);
  /// The node moved to when a move falls due now (the next of the list), else nothing. Never moves
  /// with a single node.
  std::optional<std::size_t> tick(std::int64_t now_us);

  [[nodiscard]] std::size_t current() const { return current_; }
  [[nodiscard]] std::uint64_t moves() const { return moves_; }
  /// Why the last move left its node (silence before any move).
  [[nodiscard]] RelayMoveCause last_cause() const { return last_cause_; }
  [[nodiscard]] const RelayRotationConfig& config() const { return config_; }

 private:
  RelayRotationConfig config_;
  std::size_t current_ = 0;
  std::int64_t last_heard_us_;
  std::optional<std::int64_t> refused_at_us_;
  std::uint64_t moves_ = 0;
  RelayMoveCause last_cause_ = RelayMoveCause::silence;
};

}  // namespace fogbot
