// EdgeNode's trace record, one every 100 ms (docs/design.md, "Traces"): what the edge decided, and
// the balancer's truth, on the run clock and the monotonic clock that every program's trace shares.
#include "edge_agent/edge_node.hpp"

namespace fogbot::edge {

void EdgeNode::write_trace(const TickOutput& out, std::int64_t t) {
  nlohmann::json record = {{"t_s", run_s(t)},
                           {"mono_s", static_cast<double>(t) * 1e-6},
                           {"link_up", session_.hearing()},
                           {"balancer_up", balancer_up_},
                           {"node", attach_.attached_id()},
                           {"liveness", to_string(out.state)},
                           {"source", out.active_source ? to_string(*out.active_source) : "none"},
                           {"linear_mps", out.setpoint.linear_mps},
                           {"yaw_rate_radps", out.setpoint.yaw_rate_radps},
                           {"height_m", out.setpoint.height_m},
                           {"pickup_active", out.pickup_active},
                           {"frames_sent", counters_.frames_sent}};
  // The drives that arrived since the last record: [origin seq, mono_s of arrival, age ms as judged].
  record["drives"] = trace_drives_;
  trace_drives_.clear();
  if (auto r = balancer_.report()) record["arm_phase"] = protocol::to_string(r->arm_phase);
  nlohmann::json truth = balancer_.truth();
  if (!truth.empty()) record["truth"] = std::move(truth);
  config_.trace(record);
}

}  // namespace fogbot::edge
