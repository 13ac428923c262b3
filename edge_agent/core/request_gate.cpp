#include "edge_agent/core/request_gate.hpp"

namespace fogbot::edge {

bool RequestGate::on_arm(ArmRequest request, uint64_t origin_seq, bool estop_latched) {
  if (estop_latched || request == ArmRequest::none || last_arm_origin_seq_ == origin_seq) return false;
  last_arm_origin_seq_ = origin_seq;
  arm_.request = request;
  ++arm_.seq;
  return true;
}

void RequestGate::drop_arm_request() { arm_.request = ArmRequest::none; }

bool RequestGate::on_start_pickup(uint64_t origin_seq) {
  if (last_start_origin_seq_ == origin_seq) return false;
  last_start_origin_seq_ = origin_seq;
  return true;
}

}  // namespace fogbot::edge
