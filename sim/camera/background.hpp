// Internal: the precomputed background. The floor and the walls are drawn once into a cylindrical
// environment map (a panorama of the room seen from a camera at a nominal height) and each frame copies
// the window that matches the camera's yaw and pitch. Cheap (one copy per frame) but approximate: no
// parallax as the robot drives and no roll; the objects that matter (tag, box, table, person) are
// rendered with exact geometry on top of it.
#pragma once

#include <memory>

#include <opencv2/core.hpp>

#include "sim/camera/renderer.hpp"

namespace fogbot::sim::camera_internal {

/// Grey level of a white (reflectance 1) surface facing the light at exposure gain 1; the background
/// and the painted objects share this scale.
inline constexpr double kWhiteRadianceLevels = 235.0;

struct BackgroundMaps {
  cv::Mat sharp;    ///< panorama at exposure gain 1, CV_8UC1 or CV_8UC3
  cv::Mat blurred;  ///< sharp blurred with CameraConfig::blur_px (same Mat when blur_px == 0)
  int period_px = 0;  ///< columns per full turn; the map is period_px + width_px wide (wrap copy)
  int margin_px = 0;  ///< rows above and below the level camera's view (pitch range)
};

/// The maps for a configuration, shared between renderers with the same background parameters
/// (process-wide cache of at most four entries, thread safe).
std::shared_ptr<const BackgroundMaps> background_maps(const CameraConfig& config);

/// Copies the background window for world_from_camera into out (which has the frame's size and type),
/// scaled by exposure_gain.
void draw_background(const BackgroundMaps& maps, const CameraIntrinsics& intrinsics,
                     const Pose3& world_from_camera, double exposure_gain, bool blurred, cv::Mat& out);

}  // namespace fogbot::sim::camera_internal
