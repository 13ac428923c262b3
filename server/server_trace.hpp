#pragma once
// The records of fogbot-server --trace (docs/design.md, "Traces"): one JSON object per detection
// result and per cloud-controller step of an active pickup. Pure: times are arguments.
#include <cstdint>

#include <nlohmann/json.hpp>

#include "protocol/frame_assembly.hpp"
#include "server/relay.hpp"
#include "server/vision/detection_types.hpp"

namespace fogbot::server {

/// Times of a record: t_s since the server started, mono_s on the monotonic clock.
struct TraceClock {
  std::int64_t start_us = 0;
  std::int64_t now_us = 0;
};

/// A robot's camera figures at a step, from the adapter's frame assembly.
struct CameraCounts {
  std::uint64_t frames = 0;  // whole frames assembled
  protocol::FrameAssembler::Stats assembly;
};

/// kind "detection": what the detector found and what the controller was given.
nlohmann::json detection_record(const TraceClock& clock, std::uint32_t robot_id, const vision::DetectionResult& result,
                                const ibvs::Features& features);

/// kind "step": the controller's phase, estimate and command, with the link and camera figures.
nlohmann::json step_record(const TraceClock& clock, const StepRecord& step, const CameraCounts& camera);

}  // namespace fogbot::server
