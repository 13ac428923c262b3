// The simulated phone camera on the robot's chassis: a pinhole camera that renders the pickup scene
// (tagged box, table, carrier, floor and wall) with OpenCV, fast enough for a simulation running 50x
// real time with the camera at 15 Hz. See docs/camera.md for the design, the parameters and their
// sources.
//
// Frames and conventions
//   World frame: x forward, y left, z up (metres). Camera frame: OpenCV optical (x right, y down,
//   z forward). Pixels: OpenCV's pixel-centre convention, pixel (0, 0) is centred at (0.0, 0.0), so a
//   640x480 image spans [-0.5, 639.5] x [-0.5, 479.5] and its centre is (319.5, 239.5). libapriltag
//   reports pixel centres at +0.5 (its pixel (0, 0) is centred at (0.5, 0.5)): subtract 0.5 from a
//   libapriltag detection to compare it with project_tag().
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "common/camera_model.hpp"
#include "sim/camera/camera_realism.hpp"
#include "sim/scene_geometry.hpp"

namespace fogbot::sim {

/// The camera's intrinsics and lens distortion: the project's one camera model (common/camera_model.hpp),
/// by default the phone camera's (scene_geometry.hpp) without distortion. With distortion the
/// renderer draws the image the lens makes (docs/camera.md, "Realism"). Validated by CameraRenderer.
using CameraIntrinsics = camera::CameraModel;

/// A rigid transform parent_from_child: p_parent = rotation * p_child + translation_m.
struct Pose3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();

  static Pose3 identity() { return Pose3{}; }
  /// The point p_child expressed in the parent frame.
  Eigen::Vector3d transform(const Eigen::Vector3d& point_child) const {
    return rotation * point_child + translation_m;
  }
  /// child_from_parent.
  Pose3 inverse() const {
    Pose3 result;
    result.rotation = rotation.transpose();
    result.translation_m = -(result.rotation * translation_m);
    return result;
  }
  /// Composition: (a_from_b * b_from_c) = a_from_c.
  Pose3 operator*(const Pose3& child_from_grandchild) const {
    Pose3 result;
    result.rotation = rotation * child_from_grandchild.rotation;
    result.translation_m = rotation * child_from_grandchild.translation_m + translation_m;
    return result;
  }
};

/// Rotation body_from_optical for a camera looking along the body's +x axis (body x forward, y left,
/// z up; optical x right, y down, z forward). world_from_camera = world_from_body * {this, offset}.
Eigen::Matrix3d forward_left_up_from_optical();

/// Renderer configuration. Validated in the CameraRenderer constructor.
struct CameraConfig {
  CameraIntrinsics intrinsics;
  double noise_sigma = 2.0;    ///< sensor noise, grey levels (standard deviation), [0, 50]
  double blur_px = 0.0;        ///< Gaussian blur sigma in pixels (defocus), [0, 10]; 0 = none
  double exposure_gain = 1.0;  ///< multiplies scene radiance before 8-bit saturation, (0, 8]
  bool color = false;          ///< false: CV_8UC1 (what detection uses); true: CV_8UC3 BGR
  uint64_t seed = 1;           ///< seeds the noise offsets; same seed + same calls = same frames
  double near_plane_m = 0.02;  ///< geometry closer than this to the camera is clipped, (0, 1]
  /// The precomputed background (an environment map, see docs/camera.md) is drawn for a camera at
  /// this height above the floor, with the wall this far ahead of it.
  double background_camera_height_m = 0.5;  ///< (0, 10]
  double background_wall_distance_m = 4.0;  ///< (0.5, 100]
  /// Motion blur, uneven lighting, auto exposure, distractors: all off by default (camera_realism.hpp).
  CameraRealism realism{};
};

/// The camera's own motion during a frame's exposure, in the camera (optical) frame: what motion
/// blur smears the image along (CameraRealism::exposure_time_s).
struct CameraMotion {
  Eigen::Vector3d linear_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_radps = Eigen::Vector3d::Zero();
};

/// The box as the camera sees it. The box frame is at the box's geometric centre; size_m is its full
/// extent along the box's x, y, z axes. The tag (a tag36h11 bitmap with its 1-cell white border, so
/// the printed square is 10/8 of tag_size_m) is centred on the face whose outward normal is the box's
/// -x axis, upright with the box's +z: seen from outside that face, the tag's right is the box's -y.
struct BoxView {
  Pose3 world_from_box;
  Eigen::Vector3d size_m = Eigen::Vector3d::Constant(scene::kBoxSizeM);
  int tag_id = scene::kTagId;             ///< tag36h11 id, [0, 586]
  double tag_size_m = scene::kTagSizeM;   ///< black square edge, libapriltag convention
  double albedo = 0.62;       ///< cardboard reflectance of the faces, (0, 1]
};

/// A table: a top slab on four legs. The frame is at the centre of the top surface (z up); size_m is
/// the top's length (x), width (y) and the table's height (z, top surface to floor). By default the
/// scene's table top (scene_geometry.hpp) at a common table's height.
struct TableView {
  Pose3 world_from_table;
  Eigen::Vector3d size_m{scene::kTableLengthM, scene::kTableWidthM, 0.75};
  double top_thickness_m = scene::kTableTopThicknessM;
  double leg_width_m = 0.05;
};

/// A person carrying the box: a legs cylinder, a torso cylinder and a head sphere. The frame is at the
/// person's feet (centre of the standing footprint, z up).
struct PersonView {
  Pose3 world_from_person;
  double height_m = 1.75;
  double radius_m = 0.20;  ///< torso radius
};

/// A flat chessboard (a calibration target): squares_x by squares_y squares of square_m, the
/// top-left one black, on white paper with a margin of one square. The frame is at the board's
/// centre; the board lies in its x-y plane (x to the right of the printed board, y down), its
/// printed side facing the frame's -z. Drawn over everything else (calibration scenes hold nothing
/// in front of it).
struct BoardView {
  Pose3 world_from_board;
  int squares_x = 10;  ///< [3, 64]; the inner corners are (squares_x - 1) x (squares_y - 1)
  int squares_y = 7;   ///< [3, 64]
  double square_m = 0.03;  ///< (0, 1]
};

/// Everything in view besides the static floor and wall.
struct SceneView {
  std::optional<BoxView> box;
  std::optional<TableView> table;
  std::optional<BoxView> second_box;      ///< another tagged box (SceneConfig::second_box)
  std::optional<TableView> second_table;  ///< the second box's table
  std::optional<PersonView> person;
  std::optional<BoardView> board;
};

/// Ground-truth projection of the tag's black square.
/// Corner order is libapriltag's detection order p[0..3]: looking at the upright tag, bottom-left,
/// bottom-right, top-right, top-left (counter-clockwise on screen). Verified against libapriltag in
/// tests/sim/camera/renderer_detection_test.cpp.
/// corners_px are pinhole projections: with lens distortion they are where the corners lie in the
/// undistorted image (the pixels a detection is compared in after undistortion); distorted_px are
/// where they appear in the rendered (distorted) image.
struct TagCorners {
  bool in_front = false;  ///< all four corners lie beyond the near plane (else corners_px are NaN)
  bool in_image = false;  ///< in_front and all four distorted corners lie inside the image
  std::array<Eigen::Vector2d, 4> corners_px{};
  std::array<Eigen::Vector2d, 4> distorted_px{};
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  ///< projection of the tag's centre
};

/// A rendered frame with its capture time.
struct CameraFrame {
  cv::Mat image;               ///< CV_8UC1, or CV_8UC3 (BGR) when CameraConfig::color
  int64_t capture_time_us = 0; ///< monotonic time the caller passed to capture()
  uint64_t sequence = 0;       ///< 0, 1, 2, ... per renderer
};

/// Counters of scene objects skipped because their geometry was invalid (non-finite or non-positive
/// sizes, tag id out of range), and of camera poses that were not finite (the frame is then black);
/// rendering never throws after construction.
struct RenderCounters {
  uint64_t frames = 0;
  uint64_t invalid_camera_poses = 0;
  uint64_t invalid_boxes = 0;
  uint64_t invalid_tables = 0;
  uint64_t invalid_people = 0;
  uint64_t invalid_boards = 0;
};

/// Renders the scene from a camera pose. Not thread safe (one renderer per thread); the constructor
/// precomputes the background (~0.2 s of CPU, shared between renderers with the same intrinsics and
/// seed) and the noise texture; render() then costs well under a millisecond at 640x480.
class CameraRenderer {
 public:
  /// Throws std::invalid_argument on a bad configuration.
  explicit CameraRenderer(const CameraConfig& config);
  ~CameraRenderer();
  CameraRenderer(const CameraRenderer&) = delete;
  CameraRenderer& operator=(const CameraRenderer&) = delete;
  CameraRenderer(CameraRenderer&&) noexcept;
  CameraRenderer& operator=(CameraRenderer&&) noexcept;

  /// A new image of the scene seen from world_from_camera (camera frame: OpenCV optical).
  cv::Mat render(const Pose3& world_from_camera, const SceneView& scene);
  /// As render(), into `image` (reallocated only if its size or type differ), so a caller can reuse it.
  void render_into(cv::Mat& image, const Pose3& world_from_camera, const SceneView& scene);
  /// render() stamped with the caller's monotonic capture time and a sequence number.
  CameraFrame capture(int64_t now_us, const Pose3& world_from_camera, const SceneView& scene);

  /// Ground-truth pixel corners of the box's tag (order: see TagCorners).
  TagCorners project_tag(const Pose3& world_from_camera, const BoxView& box) const;

  /// Exposure changes at run time (auto-exposure steps, lighting changes); gain in (0, 8], else
  /// std::invalid_argument.
  void set_exposure_gain(double exposure_gain);
  /// The camera's motion during the next frames' exposure (motion blur); a non-finite motion counts
  /// as none.
  void set_camera_motion(const CameraMotion& motion);
  /// The inner corners of a board in the rendered (distorted) image, row by row from the printed
  /// top-left (OpenCV's findChessboardCorners order for an upright board); empty when a corner is
  /// not in front of the camera or the board is invalid.
  std::vector<Eigen::Vector2d> project_board(const Pose3& world_from_camera, const BoardView& board) const;

  const CameraConfig& config() const { return config_; }
  const RenderCounters& counters() const { return counters_; }

 private:
  struct Impl;
  CameraConfig config_;
  RenderCounters counters_;
  std::unique_ptr<Impl> impl_;
};

/// Pinhole projection of a point in the camera frame (OpenCV optical): u = fx x / z + cx,
/// v = fy y / z + cy. Returns NaN coordinates when z <= 0 (the point is not in front of the camera).
Eigen::Vector2d project(const CameraIntrinsics& intrinsics, const Eigen::Vector3d& point_camera);

/// Writes an 8-bit grey or BGR image as PNG (debug helper for fogbot-sim --dump-frames). Returns false
/// (never throws) when the image is empty, of another type, or the file cannot be written.
bool write_png(const cv::Mat& image, const std::string& path);

}  // namespace fogbot::sim
