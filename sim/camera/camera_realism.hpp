// What makes the simulated camera look like a real one, besides the lens distortion of its model
// (CameraIntrinsics' k1..k3, p1, p2) and its sensor noise (CameraConfig::noise_sigma): motion blur
// from the robot's own motion during the exposure, uneven lighting (vignetting and a gradient),
// light changes that the camera's auto exposure follows with a lag, and a cluttered background with
// tag-like distractors. Every effect is off by default (the clean renderer of the existing tests);
// camera_preset() turns them on together, camera_effect() one at a time (fogbot-bench-vision).
// Seeded: the same seed and the same calls give the same frames. docs/camera.md, "Realism".
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace fogbot::sim {

/// The effects' parameters. Validated by CameraRenderer (problem() names the field).
struct CameraRealism {
  /// Shutter time: the image smears along the camera's own image motion over it (set per frame with
  /// CameraRenderer::set_camera_motion). [0, 0.1] s; 0: no motion blur.
  double exposure_time_s = 0;
  /// Brightness at the image corners falls to 1 - vignetting (cos^4-like falloff), [0, 0.9].
  double vignetting = 0;
  /// Brightness varies linearly by +-light_gradient across the image, in a seeded direction, [0, 0.9].
  double light_gradient = 0;
  /// The room's light steps by a seeded factor in [1 - light_step, 1 + light_step] ...
  double light_step = 0;  ///< [0, 0.9]
  /// ... at seeded intervals of mean light_step_interval_s, (0.1, 600] s.
  double light_step_interval_s = 5;
  /// The camera's auto exposure brings the image back to its level with this time constant, [0, 10] s;
  /// 0: no auto exposure (a step stays).
  double auto_exposure_s = 0;
  /// Time between frames, for the light steps and the auto exposure, (0, 1] s.
  double frame_period_s = 1.0 / 15.0;
  /// Tag-like squares on the walls: black-bordered 6x6 bit patterns that are no tag36h11 code
  /// (at least 4 bits from every code in every rotation), [0, 64] ...
  int distractors = 0;
  /// ... of which this many are valid tag36h11 tags of ids other than exclude_tag_id.
  int valid_distractors = 0;
  int exclude_tag_id = 0;  ///< the box's tag: never drawn as a distractor

  /// Nullptr when usable, else a sentence naming the first bad field.
  [[nodiscard]] const char* problem() const;
  bool operator==(const CameraRealism&) const = default;
};

struct CameraConfig;

/// The camera presets of the scenes and programs (fogbot-edge --camera-realism).
enum class CameraPreset : std::uint8_t {
  clean,      ///< the renderer's defaults: pinhole, noise 2, nothing else
  realistic,  ///< every effect at once (camera_effect below, all of them)
};
const char* to_string(CameraPreset preset);
/// "clean" or "real"; nothing for another name.
std::optional<CameraPreset> parse_camera_preset(std::string_view name);

/// One effect of the realistic preset, for measuring each alone.
enum class CameraEffect : std::uint8_t {
  noise,        ///< sensor noise 4 grey levels (a phone indoors) instead of 2
  motion_blur,  ///< a 12 ms exposure
  lighting,     ///< vignetting 0.35, gradient 0.2, light steps of +-35 % every 4 s, auto exposure 0.5 s
  distortion,   ///< a webcam's barrel distortion: k1 -0.20, k2 0.06, p1 0.0008, p2 -0.0005
  clutter,      ///< 12 tag-like distractors on the walls, 2 of them valid tags of other ids
};
inline constexpr CameraEffect kAllCameraEffects[] = {CameraEffect::noise, CameraEffect::motion_blur,
                                                     CameraEffect::lighting, CameraEffect::distortion,
                                                     CameraEffect::clutter};
const char* to_string(CameraEffect effect);

/// `config` with one effect of the realistic preset turned on (the rest unchanged).
CameraConfig with_camera_effect(CameraConfig config, CameraEffect effect);
/// `config` with a preset's effects (clean: unchanged). `box_tag_id` is kept out of the distractors.
CameraConfig with_camera_preset(CameraConfig config, CameraPreset preset, int box_tag_id = 0);

}  // namespace fogbot::sim
