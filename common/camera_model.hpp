#pragma once
// The one definition of a robot camera's geometry: pinhole intrinsics and lens distortion (OpenCV's
// five-coefficient "plumb bob" model, Brown-Conrady), and the pickup geometry the cloud controller
// needs with it (the box's tag, the tag's size at the grasp spot, the grasp height). The simulator's
// renderer draws through it (sim::CameraIntrinsics), the calibration file stores it
// (camera_model_file.hpp), the edge sends it at registration (protocol::CameraInfo), and the server
// keeps it per robot, undistorting tag corners with it before the IBVS controller sees them (which
// takes the same type with no distortion). Defaults are the simulated phone camera
// (sim/scene_geometry.hpp; tests/sim/scene_geometry_test.cpp ties the two).
//
// Pixels follow OpenCV's pixel-centre convention: pixel (0, 0) is centred at (0, 0). Normalised
// coordinates are x = (u - cx) / fx, y = (v - cy) / fy; the distortion maps undistorted normalised
// (x, y) to distorted (x_d, y_d) with r^2 = x^2 + y^2:
//   x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)
//   y_d = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y
// Pure: no OpenCV, no allocation.
#include <string>

namespace fogbot::camera {

/// Bounds every owner of a model checks (the renderer, the calibration file, the decoder, the server).
inline constexpr int kMinImageSidePx = 16;
inline constexpr int kMaxImageSidePx = 8192;
inline constexpr double kMaxFocalPx = 1e5;
inline constexpr double kMaxRadialCoefficient = 50.0;  ///< |k1|, |k2|, |k3|
inline constexpr double kMaxTangentialCoefficient = 1.0;  ///< |p1|, |p2|

/// A point in pixels or in normalised image coordinates.
struct Point2 {
  double x = 0;
  double y = 0;
};

/// Intrinsics and distortion of one camera (units in the names; the coefficients have none).
struct CameraModel {
  double fx_px = 600;
  double fy_px = 600;
  double cx_px = 319.5;  ///< principal point, OpenCV pixel-centre convention
  double cy_px = 239.5;
  int width_px = 640;
  int height_px = 480;
  double k1 = 0;
  double k2 = 0;
  double p1 = 0;
  double p2 = 0;
  double k3 = 0;

  /// Nullptr when the model is usable, else a sentence naming the first bad field: sizes in
  /// [16, 8192], focal lengths finite in (0, 1e5], the principal point inside the image, coefficients
  /// finite within the bounds above, and a distortion that does not fold back within the image (the
  /// distorted radius keeps growing out to the farthest image corner, so every pixel has one
  /// undistorted position).
  [[nodiscard]] const char* problem() const;
  /// Throws std::invalid_argument("CameraModel: " + problem()) when problem() is not null.
  void validate() const;
  /// Any distortion coefficient is not zero.
  [[nodiscard]] bool distorted() const;
  /// The same intrinsics without distortion: what undistorted pixels are in.
  [[nodiscard]] CameraModel pinhole() const;
  bool operator==(const CameraModel&) const = default;
};

/// Undistorted normalised coordinates -> distorted normalised coordinates (the formula above).
Point2 distort_normalized(const CameraModel& model, Point2 normalized);
/// The inverse, by fixed-point iteration (as OpenCV's undistortPoints, but iterated to 1e-12 or 100
/// steps): exact to well under 1e-6 px inside the image of a model that problem() accepts.
Point2 undistort_normalized(const CameraModel& model, Point2 distorted);
/// Where a pinhole (undistorted) pixel of this camera lands in its distorted image.
Point2 distort_pixel(const CameraModel& model, Point2 pinhole_px);
/// The pinhole (undistorted) pixel of a distorted image's pixel.
Point2 undistort_pixel(const CameraModel& model, Point2 distorted_px);

/// What the cloud controller needs of a robot besides its camera: which tag the box carries, its
/// size, the size it has in the (undistorted) image at the grasp spot, and the body height the
/// robot grasps at. The defaults are the simulated robot's (sim/scene_geometry.hpp: a 0.16 m tag
/// seen from 0.45 m at 600 px is 213.3 px; hip-to-axle 0.339 m at the middle of the knee range).
struct PickupGeometry {
  int box_tag_id = -1;              ///< -1: the first tag seen after the start; else 0..586 (tag36h11)
  double tag_size_m = 0.16;         ///< the tag's black square, libapriltag's convention
  double target_size_px = 600.0 * 0.16 / 0.45;  ///< the tag's side in the image at the grasp spot
  double grasp_height_m = 0.339278;  ///< hip-to-axle height of the grasp

  /// Nullptr when usable with `camera`, else a sentence naming the field: tag id in [-1, 586], tag
  /// size in (0, 2] m, the target size positive and below the image's shorter side, the grasp
  /// distance it implies (fx * tag / target) in [0.1, 5] m, the grasp height in [0, 3] m.
  [[nodiscard]] const char* problem(const CameraModel& camera) const;
  /// Throws std::invalid_argument("PickupGeometry: " + problem(camera)) when it is not null.
  void validate(const CameraModel& camera) const;
  /// The grasp distance the target size implies: fx * tag_size_m / target_size_px.
  [[nodiscard]] double grasp_distance_m(const CameraModel& camera) const;
  bool operator==(const PickupGeometry&) const = default;
};

/// A robot's camera and pickup geometry as one value: what the edge tells the server.
struct RobotCamera {
  CameraModel model;
  PickupGeometry pickup;
  /// Nullptr when both parts are usable together, else the first problem.
  [[nodiscard]] const char* problem() const;
  bool operator==(const RobotCamera&) const = default;
};

/// One line for logs and reports: "640x480 f 600.0/600.0 c 319.5/239.5 k1 0 ... tag 0.16 m ...".
std::string describe(const RobotCamera& camera);

}  // namespace fogbot::camera
