#include "server/server_trace.hpp"

namespace fogbot::server {
namespace {

nlohmann::json stamp(const TraceClock& clock, std::uint32_t robot_id, const char* kind) {
  return {{"t_s", static_cast<double>(clock.now_us - clock.start_us) * 1e-6},
          {"mono_s", static_cast<double>(clock.now_us) * 1e-6},
          {"robot", robot_id},
          {"kind", kind}};
}

}  // namespace

nlohmann::json detection_record(const TraceClock& clock, std::uint32_t robot_id, const vision::DetectionResult& result,
                                const ibvs::Features& f) {
  nlohmann::json record = stamp(clock, robot_id, "detection");
  record.update({{"frame", result.frame_id},
                 {"age_ms", static_cast<double>(clock.now_us - f.capture_us) / 1000.0},
                 {"tags", result.tags.size()},
                 {"visible", f.visible},
                 {"x_px", f.centre_x_px},
                 {"y_px", f.centre_y_px},
                 {"size_px", f.size_px},
                 {"off_normal_deg", f.off_normal_rad ? nlohmann::json(*f.off_normal_rad * 180.0 / M_PI) : nlohmann::json()},
                 {"total_ms", result.timings.total_ms}});
  return record;
}

nlohmann::json step_record(const TraceClock& clock, const StepRecord& record, const CameraCounts& camera) {
  const ibvs::PickupStatus& st = record.step.status;
  const ibvs::PickupCommand& cmd = record.step.command;
  nlohmann::json out = stamp(clock, record.robot_id, "step");
  out.update({{"phase", ibvs::to_string(st.phase)},
              {"reason", st.reason},
              {"size_px", st.size_px},
              {"x_px", st.centre_x_px},
              {"y_px", st.centre_y_px},
              {"linear_mps", cmd.linear_mps},
              {"yaw_rate_radps", cmd.yaw_rate_radps},
              {"height_rate_mps", cmd.height_rate_mps},
              {"grasp", cmd.grasp},
              {"lambda", st.lambda_used},
              {"steer_x_px", st.steer_x_px},
              {"delay_s", st.delay_s},
              {"target_speed_mps", st.target_speed_mps},
              {"frames", camera.frames},
              {"frames_evicted", camera.assembly.evicted_incomplete},
              {"fragments_outdated", camera.assembly.outdated},
              {"clock_offset_ms", static_cast<double>(record.clock_offset_us) / 1000.0},
              {"min_rtt_ms", static_cast<double>(record.min_rtt_us) / 1000.0}});
  return out;
}

}  // namespace fogbot::server
