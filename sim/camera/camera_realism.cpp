#include "sim/camera/camera_realism.hpp"

#include <cmath>

#include "sim/camera/renderer.hpp"

namespace fogbot::sim {
namespace {

bool in_range(double value, double lo, double hi) { return std::isfinite(value) && value >= lo && value <= hi; }

}  // namespace

const char* CameraRealism::problem() const {
  if (!in_range(exposure_time_s, 0.0, 0.1)) return "exposure_time_s must be in [0, 0.1] seconds";
  if (!in_range(vignetting, 0.0, 0.9)) return "vignetting must be in [0, 0.9]";
  if (!in_range(light_gradient, 0.0, 0.9)) return "light_gradient must be in [0, 0.9]";
  if (!in_range(light_step, 0.0, 0.9)) return "light_step must be in [0, 0.9]";
  if (!in_range(light_step_interval_s, 0.1, 600.0)) return "light_step_interval_s must be in [0.1, 600] seconds";
  if (!in_range(auto_exposure_s, 0.0, 10.0)) return "auto_exposure_s must be in [0, 10] seconds";
  if (!(std::isfinite(frame_period_s) && frame_period_s > 0.0 && frame_period_s <= 1.0)) {
    return "frame_period_s must be in (0, 1] seconds";
  }
  if (distractors < 0 || distractors > 64) return "distractors must be in [0, 64]";
  if (valid_distractors < 0 || valid_distractors > distractors) return "valid_distractors must be in [0, distractors]";
  if (exclude_tag_id < -1 || exclude_tag_id > 586) return "exclude_tag_id must be -1 or a tag36h11 id, 0..586";
  return nullptr;
}

const char* to_string(CameraPreset preset) {
  switch (preset) {
    case CameraPreset::clean: return "clean";
    case CameraPreset::realistic: return "real";
  }
  return "unknown";
}

std::optional<CameraPreset> parse_camera_preset(std::string_view name) {
  if (name == "clean") return CameraPreset::clean;
  if (name == "real") return CameraPreset::realistic;
  return std::nullopt;
}

const char* to_string(CameraEffect effect) {
  switch (effect) {
    case CameraEffect::noise: return "noise";
    case CameraEffect::motion_blur: return "motion_blur";
    case CameraEffect::lighting: return "lighting";
    case CameraEffect::distortion: return "distortion";
    case CameraEffect::clutter: return "clutter";
  }
  return "unknown";
}

CameraConfig with_camera_effect(CameraConfig config, CameraEffect effect) {
  CameraRealism& r = config.realism;
  switch (effect) {
    case CameraEffect::noise:
      config.noise_sigma = 4.0;
      break;
    case CameraEffect::motion_blur:
      r.exposure_time_s = 0.012;
      break;
    case CameraEffect::lighting:
      r.vignetting = 0.35;
      r.light_gradient = 0.2;
      r.light_step = 0.35;
      r.light_step_interval_s = 4.0;
      r.auto_exposure_s = 0.5;
      break;
    case CameraEffect::distortion:
      config.intrinsics.k1 = -0.20;
      config.intrinsics.k2 = 0.06;
      config.intrinsics.p1 = 0.0008;
      config.intrinsics.p2 = -0.0005;
      config.intrinsics.k3 = 0.0;
      break;
    case CameraEffect::clutter:
      r.distractors = 12;
      r.valid_distractors = 2;
      break;
  }
  return config;
}

CameraConfig with_camera_preset(CameraConfig config, CameraPreset preset, int box_tag_id) {
  if (preset == CameraPreset::clean) return config;
  for (const CameraEffect effect : kAllCameraEffects) config = with_camera_effect(config, effect);
  config.realism.exclude_tag_id = box_tag_id;
  return config;
}

}  // namespace fogbot::sim
