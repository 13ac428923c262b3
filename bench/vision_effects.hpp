// fogbot-bench-vision, the realistic camera: recall and corner error (against the renderer's truth, in
// undistorted pixels) under each effect of the realistic preset alone and all together, for the
// server's pipeline (ROI tracking, undistortion with the camera's model) and for plain libapriltag
// (decimate 2, its corners undistorted with the same model) on the same frames.
#pragma once

#include <nlohmann/json.hpp>

namespace fogbot::bench {

struct EffectsOptions {
  int frames = 120;
  int repeats = 3;
  int threads = 1;
  int jpeg_quality = 80;
  double start_m = 6.0;
  double end_m = 0.5;
};

/// Every condition (clean, each effect, all) as one JSON object.
nlohmann::json measure_camera_effects(const EffectsOptions& options);

}  // namespace fogbot::bench
