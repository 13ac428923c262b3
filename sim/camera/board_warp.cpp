#include "sim/camera/board_warp.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "sim/camera/background.hpp"

namespace fogbot::sim::camera_internal {
namespace {

constexpr int kBoardLevels = 7;  // up to 64 texels per square
constexpr std::size_t kMaxCachedBoards = 8;
constexpr double kPaperReflectance = 0.90;
constexpr double kInkReflectance = 0.05;

}  // namespace

bool valid_board(const BoardView& board) {
  return board.world_from_board.rotation.allFinite() && board.world_from_board.translation_m.allFinite() &&
         board.squares_x >= 3 && board.squares_x <= 64 && board.squares_y >= 3 && board.squares_y <= 64 &&
         std::isfinite(board.square_m) && board.square_m > 0.0 && board.square_m <= 1.0;
}

const cv::Mat& BoardTextures::texture(int squares_x, int squares_y, int level) {
  const auto key = std::make_tuple(squares_x, squares_y, level);
  if (const auto it = cache_.find(key); it != cache_.end()) return it->second;
  if (cache_.size() >= kMaxCachedBoards) cache_.clear();
  // One cell per square plus the white margin, then nearest-upsampled to the level.
  cv::Mat cells(squares_y + 2, squares_x + 2, CV_8UC1, cv::Scalar(255));
  for (int y = 0; y < squares_y; ++y) {
    for (int x = 0; x < squares_x; ++x) {
      cells.at<uint8_t>(y + 1, x + 1) = ((x + y) % 2 == 0) ? 0 : 255;
    }
  }
  cv::Mat& out = cache_[key];
  cv::resize(cells, out, cv::Size(cells.cols << level, cells.rows << level), 0, 0, cv::INTER_NEAREST);
  return out;
}

std::vector<Eigen::Vector3d> board_inner_corners(const BoardView& board) {
  std::vector<Eigen::Vector3d> corners;
  for (int j = 1; j < board.squares_y; ++j) {
    for (int i = 1; i < board.squares_x; ++i) {
      corners.emplace_back((i - 0.5 * board.squares_x) * board.square_m, (j - 0.5 * board.squares_y) * board.square_m,
                           0.0);
    }
  }
  return corners;
}

void paint_board(SurfaceCanvas& surfaces, BoardTextures& boards, WarpScratch& scratch, const BoardView& board) {
  const Pose3& world_from_board = board.world_from_board;
  const Eigen::Vector3d normal_world = world_from_board.rotation * Eigen::Vector3d(0.0, 0.0, -1.0);
  if (!surfaces.faces_camera(world_from_board.translation_m, normal_world)) {
    return;
  }
  const Pose3 camera_from_board = surfaces.camera_from_world * world_from_board;
  const PlaneInCamera plane{camera_from_board.translation_m, camera_from_board.rotation.col(0),
                            camera_from_board.rotation.col(1)};
  const double half_x_m = (0.5 * board.squares_x + 1.0) * board.square_m;
  const double half_y_m = (0.5 * board.squares_y + 1.0) * board.square_m;
  Polygon3 paper;
  for (const auto& [sx, sy] : {std::pair{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}}) {
    paper.push(plane.centre + sx * half_x_m * plane.right + sy * half_y_m * plane.down);
  }
  const int level = texture_level(surfaces.config, paper, std::max(board.squares_x, board.squares_y) + 2,
                                  kBoardLevels - 1);
  const cv::Mat& bitmap = boards.texture(board.squares_x, board.squares_y, level);
  const double shade = lambert(normal_world) * surfaces.exposure_gain * kWhiteRadianceLevels;
  const double white = std::min(255.0, kPaperReflectance * shade);
  const double black = std::min(255.0, kInkReflectance * shade);
  bitmap.convertTo(scratch.scaled, CV_8U, (white - black) / 255.0, black);
  warp_onto_plane(surfaces, scratch, scratch.scaled, board.square_m / (1 << level),
                  Eigen::Vector2d(-half_x_m, -half_y_m), plane, paper);
}

}  // namespace fogbot::sim::camera_internal
