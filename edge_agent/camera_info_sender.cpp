#include "edge_agent/camera_info_sender.hpp"

#include "protocol/payload.hpp"

#include <array>
#include <bit>
#include <span>
#include <variant>
#include <stdexcept>
#include <string>

namespace fogbot::edge {
namespace {

// The camera as the wire carries it (binary32), which is what the server will judge.
// The camera as the server will decode it: through the wire's own payload layout (binary32 floats).
// (Rounding each field with a double -> float -> double cast instead was undone by GCC 12.2's SLP
// vectorizer at -O2 and -O3.)
std::optional<camera::RobotCamera> as_on_the_wire(const camera::RobotCamera& c) {
  std::array<std::uint8_t, protocol::kMaxPayloadBytes> buffer{};
  protocol::WireWriter writer(buffer);
  protocol::write_payload(writer, protocol::CameraInfo{0, c});
  protocol::WireReader reader(std::span<const std::uint8_t>(buffer.data(), writer.size()));
  protocol::Message decoded;
  if (!writer.ok() || protocol::read_payload(protocol::MessageType::camera_info, reader, decoded) != protocol::Reject::none) {
    return std::nullopt;
  }
  return std::get<protocol::CameraInfo>(decoded).camera;
}

}  // namespace

std::uint32_t camera_revision(const camera::RobotCamera& c) {
  std::uint32_t hash = 2166136261U;
  auto mix = [&](std::uint32_t word) {
    for (int i = 0; i < 4; ++i) {
      hash ^= (word >> (8 * i)) & 0xFFU;
      hash *= 16777619U;
    }
  };
  mix(static_cast<std::uint32_t>(c.model.width_px));
  mix(static_cast<std::uint32_t>(c.model.height_px));
  for (double v : {c.model.fx_px, c.model.fy_px, c.model.cx_px, c.model.cy_px, c.model.k1, c.model.k2, c.model.p1,
                   c.model.p2, c.model.k3, c.pickup.tag_size_m, c.pickup.target_size_px, c.pickup.grasp_height_m}) {
    mix(std::bit_cast<std::uint32_t>(static_cast<float>(v)));
  }
  mix(static_cast<std::uint32_t>(c.pickup.box_tag_id));
  return hash;
}

CameraInfoSender::CameraInfoSender(const camera::RobotCamera& camera, std::int64_t period_us)
    : period_us_(period_us) {
  const std::optional<camera::RobotCamera> wire = as_on_the_wire(camera);
  if (!wire) {
    const char* why = camera.problem();
    throw std::invalid_argument(std::string("camera: ") + (why ? why : "refused by the wire's decoder"));
  }
  if (period_us <= 0) throw std::invalid_argument("camera info period must be > 0");
  info_ = protocol::CameraInfo{camera_revision(*wire), *wire};
}

void CameraInfoSender::on_registered(std::int64_t now_us) {
  registered_ = true;
  acknowledged_ = false;
  next_us_ = now_us;
}

std::optional<protocol::CameraInfo> CameraInfoSender::due(std::int64_t now_us) {
  if (!registered_ || acknowledged_ || now_us < next_us_) return std::nullopt;
  next_us_ = now_us + period_us_;
  ++sent_;
  return info_;
}

bool CameraInfoSender::on_ack(const protocol::CameraInfoAck& ack) {
  if (ack.revision != info_.revision) return false;
  acknowledged_ = true;
  return true;
}

}  // namespace fogbot::edge
