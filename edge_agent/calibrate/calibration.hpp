#pragma once
// Camera calibration from chessboard views (OpenCV's calib3d: findChessboardCorners, cornerSubPix,
// calibrateCamera; Zhang's method with the Brown-Conrady distortion), into the project's camera model.
// fogbot-calibrate runs it on a folder of images or a live device and writes the model file that
// fogbot-edge --camera-model sends to the server.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common/camera_model.hpp"

namespace fogbot::edge {

/// The printed chessboard: its inner corners (squares - 1 each way) and the square's side.
struct BoardSpec {
  int inner_x = 9;
  int inner_y = 6;
  double square_m = 0.025;
  /// Throws std::invalid_argument naming the field: 2..64 inner corners each way, square in (0, 1] m.
  void validate() const;
  /// "9x6 inner corners, 25 mm squares".
  [[nodiscard]] std::string describe() const;
};

/// The board's inner corners in one grey image, refined to sub-pixel (cornerSubPix), row by row; or
/// nothing when the whole board is not found.
std::optional<std::vector<cv::Point2f>> find_board(const cv::Mat& grey, const BoardSpec& board);

/// The calibration and how well it fits.
struct CalibrationResult {
  camera::CameraModel model;
  double rms_reprojection_px = 0;  ///< over every corner of every view
  int views = 0;
};

/// Calibrates from views of one board in images of one size. estimate_k3: fit k3 too (wide lenses;
/// otherwise it is held at 0, which keeps ordinary lenses from over-fitting). Throws
/// std::invalid_argument for fewer than 3 views, or when the fit gives a model that
/// CameraModel::problem() refuses.
CalibrationResult calibrate(const std::vector<std::vector<cv::Point2f>>& views, cv::Size image_size,
                            const BoardSpec& board, bool estimate_k3 = false);

}  // namespace fogbot::edge
