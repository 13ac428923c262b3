#include "edge_agent/calibrate/calibration.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace fogbot::edge {

void BoardSpec::validate() const {
  if (inner_x < 2 || inner_x > 64 || inner_y < 2 || inner_y > 64) {
    throw std::invalid_argument("board: inner corners must be 2..64 each way");
  }
  if (!(std::isfinite(square_m) && square_m > 0 && square_m <= 1.0)) {
    throw std::invalid_argument("board: the square must be in (0, 1000] mm");
  }
}

std::string BoardSpec::describe() const {
  char text[96];
  std::snprintf(text, sizeof text, "%dx%d inner corners, %.1f mm squares", inner_x, inner_y, square_m * 1000.0);
  return text;
}

std::optional<std::vector<cv::Point2f>> find_board(const cv::Mat& grey, const BoardSpec& board) {
  if (grey.empty() || grey.type() != CV_8UC1) return std::nullopt;
  std::vector<cv::Point2f> corners;
  const cv::Size pattern(board.inner_x, board.inner_y);
  if (!cv::findChessboardCorners(grey, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return std::nullopt;
  }
  // An 11x11 window: inside one square of any board that findChessboardCorners finds reliably.
  cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-3));
  return corners;
}

CalibrationResult calibrate(const std::vector<std::vector<cv::Point2f>>& views, cv::Size image_size,
                            const BoardSpec& board, bool estimate_k3) {
  board.validate();
  if (views.size() < 3) throw std::invalid_argument("calibration needs at least 3 views of the board");
  std::vector<cv::Point3f> object;
  for (int y = 0; y < board.inner_y; ++y) {
    for (int x = 0; x < board.inner_x; ++x) {
      object.emplace_back(static_cast<float>(x * board.square_m), static_cast<float>(y * board.square_m), 0.0F);
    }
  }
  const std::vector<std::vector<cv::Point3f>> objects(views.size(), object);
  cv::Mat k, d;
  std::vector<cv::Mat> rotations, translations;
  const int flags = estimate_k3 ? 0 : cv::CALIB_FIX_K3;
  const double rms = cv::calibrateCamera(objects, views, image_size, k, d, rotations, translations, flags,
                                         cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  CalibrationResult result;
  camera::CameraModel& m = result.model;
  m.width_px = image_size.width;
  m.height_px = image_size.height;
  m.fx_px = k.at<double>(0, 0);
  m.fy_px = k.at<double>(1, 1);
  m.cx_px = k.at<double>(0, 2);
  m.cy_px = k.at<double>(1, 2);
  m.k1 = d.at<double>(0);
  m.k2 = d.at<double>(1);
  m.p1 = d.at<double>(2);
  m.p2 = d.at<double>(3);
  m.k3 = d.total() > 4 ? d.at<double>(4) : 0.0;
  result.rms_reprojection_px = rms;
  result.views = static_cast<int>(views.size());
  if (const char* why = m.problem()) throw std::invalid_argument(std::string("the calibration is unusable: ") + why);
  return result;
}

}  // namespace fogbot::edge
