#pragma once
// The in-process balancer backend: the ODE simulation of sim/, stepped in step with the edge's clock,
// its camera rendered at its own rate and JPEG-encoded for the uplink. Its truth() reports what only
// a simulation knows, for a scenario to judge: falls, the peak lean, the longest interval the box was
// held clear of every support with the time it began on the edge's run clock, and the path driven
// before the first grasp with the time it takes at the edge's speed limits.
#include <memory>

#include "edge_agent/balancer.hpp"
#include "edge_agent/box_clear_record.hpp"
#include "edge_agent/jpeg_encoder.hpp"
#include "edge_agent/path_at_limit.hpp"
#include "sim/lowlevel/scenes.hpp"
#include "sim/world.hpp"

namespace fogbot::edge {

struct SimBalancerConfig {
  sim::SceneConfig scene;
  int jpeg_quality = 60;  // 640x480 at q60 is about 10 fragments: fewer to lose on a lossy link
  double max_step_s = 0.05;  // a stalled process never makes the physics jump further than this
  /// The edge's speed limits, the yardstick of the approach's time (truth "approach").
  SpeedLimits limits;
};

class SimBalancer final : public Balancer {
 public:
  explicit SimBalancer(const SimBalancerConfig& config);
  [[nodiscard]] HeightRange height_range() const override;
  void command(const BalancerSetpoint& setpoint, std::int64_t now_us) override;
  [[nodiscard]] std::optional<RobotReport> report() const override;
  std::optional<CameraImage> take_frame() override;
  void set_jpeg_quality(int quality) override { encoder_.set_quality(quality); }
  [[nodiscard]] nlohmann::json truth() const override;

  sim::World& world() { return *world_; }

 private:
  SimBalancerConfig config_;
  std::unique_ptr<sim::World> world_;
  std::int64_t first_now_us_ = -1;  // the edge's first tick: the start of its run clock
  std::int64_t last_now_us_ = -1;
  std::int64_t sim_to_edge_us_ = 0;
  std::uint32_t last_arm_seq_ = 0;
  JpegEncoder encoder_;
  double peak_lean_rad_ = 0;
  bool fell_ = false;
  BoxClearRecord box_clear_;
  PathAtLimit approach_;  // the path from the first tick to the first grasp
  std::optional<std::int64_t> grasp_start_us_;
};

}  // namespace fogbot::edge
