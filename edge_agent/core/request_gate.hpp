#pragma once
// Which copies of the one-shot requests act. Arm and mode requests arrive as several copies sharing
// their author's origin_seq (the sender repeats them against loss; the server repeats a grasp until
// the arms move), so only a request with a new origin_seq acts. An arm action never starts while the
// e-stop is latched, and the e-stop drops the request the balancer has not started yet.
//
// Pure and allocation-free; the CommandUnit composes it and acts on its answers.

#include <cstdint>
#include <optional>

#include "edge_agent/core/types.hpp"

namespace fogbot::edge {

class RequestGate {
 public:
  /// One copy of an arm request. True when it acts: its origin_seq differs from that of the last
  /// request that acted and the e-stop is not latched. A copy refused during an e-stop is not
  /// remembered, so a repeat of the same request may act after the release.
  bool on_arm(ArmRequest request, uint64_t origin_seq, bool estop_latched);
  /// The e-stop latched: the balancer is asked for no action from now on (an action already under
  /// way is the balancer's to finish; a request it has not started yet is dropped).
  void drop_arm_request();
  /// One copy of a start-pickup request. True for the first copy of a request (a new origin_seq).
  bool on_start_pickup(uint64_t origin_seq);

  /// What the balancer is asked for: the latest arm request that acted (none after an e-stop),
  /// with a sequence number that changes once per request that acted.
  ArmCommand arm_command() const { return arm_; }

 private:
  ArmCommand arm_{};
  std::optional<uint64_t> last_arm_origin_seq_;
  std::optional<uint64_t> last_start_origin_seq_;
};

}  // namespace fogbot::edge
