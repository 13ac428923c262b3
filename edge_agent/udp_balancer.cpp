#include "edge_agent/udp_balancer.hpp"

#include <cmath>

#include "edge_agent/wire_mapping.hpp"

namespace fogbot::edge {

UdpBalancer::UdpBalancer(transport::asio::io_context& io, const UdpBalancerConfig& config)
    : config_(config), assembler_(protocol::AssemblerConfig{}) {
  keys_.add(config.key.id, protocol::PeerRole::low_level, config.key.key);
  endpoint_ = std::make_unique<transport::Endpoint>(
      io, config.bind, keys_, config.key.id, [this](const protocol::Packet& p, const transport::udp::endpoint&) {
        const std::int64_t now = transport::now_us();
        if (const auto* s = std::get_if<protocol::BalancerState>(&p.message)) {
          RobotReport r;
          r.time_us = now;
          copy_motion(*s, r);
          r.fell = s->fell;
          r.arm_phase = s->arm_phase;
          r.box_grasped = s->box_grasped;
          report_ = r;
          last_state_us_ = now;
          ++states_;
          fell_ = fell_ || s->fell;
          peak_lean_rad_ = std::max(peak_lean_rad_, std::abs(static_cast<double>(s->lean_rad)));
        } else if (const auto* f = std::get_if<protocol::FrameFragment>(&p.message)) {
          if (assembler_.add(*f, now) == protocol::FrameAssembler::Result::complete) {
            const auto frame = assembler_.frame();
            // The controller's capture time is on its clock; on one machine (CI) both are the same
            // monotonic clock. Over a real link the arrival time bounds it from above.
            // Quality 0: the controller encoded it, at a quality the edge does not know or set.
            frame_ = CameraImage{std::min(frame.info.capture_time_us, now), frame.info.width_px, frame.info.height_px, 0,
                                 {frame.bytes.begin(), frame.bytes.end()}};
          }
        }
      });
}

void UdpBalancer::command(const BalancerSetpoint& setpoint, std::int64_t now_us) {
  last_now_us_ = now_us;
  protocol::BalancerCommand m{setpoint.setpoint.linear_mps, setpoint.setpoint.yaw_rate_radps, setpoint.setpoint.height_m,
                              to_wire(setpoint.arm.request), setpoint.arm.seq};
  endpoint_->send(config_.peer, config_.key.key, m);
}

std::optional<CameraImage> UdpBalancer::take_frame() {
  auto f = std::move(frame_);
  frame_.reset();
  return f;
}

bool UdpBalancer::connected() const { return states_ > 0 && last_now_us_ - last_state_us_ < config_.silence_us; }

nlohmann::json UdpBalancer::truth() const {
  return {{"fell", fell_}, {"peak_lean_rad", peak_lean_rad_}, {"link_states", states_}};
}

}  // namespace fogbot::edge
