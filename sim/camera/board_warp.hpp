// Internal: the calibration chessboard (BoardView), printed on white paper with a one-square margin,
// drawn like the tag: a texture pyramid (one to two pixels per texel at the board's nearest corner)
// warped onto its plane (plane_warp.hpp).
#pragma once

#include <map>
#include <tuple>

#include <opencv2/core.hpp>

#include "sim/camera/plane_warp.hpp"
#include "sim/camera/renderer.hpp"

namespace fogbot::sim::camera_internal {

/// True when the board's fields are in range (BoardView's comments) and its pose finite.
bool valid_board(const BoardView& board);

/// Board textures by (squares_x, squares_y, level), at most a few kept.
class BoardTextures {
 public:
  /// The board with its margin at 2^level texels per square: 0 black, 255 white.
  const cv::Mat& texture(int squares_x, int squares_y, int level);

 private:
  std::map<std::tuple<int, int, int>, cv::Mat> cache_;
};

/// Paints the board when its printed side faces the camera.
void paint_board(SurfaceCanvas& surfaces, BoardTextures& boards, WarpScratch& scratch, const BoardView& board);

/// The board's inner corners in the board frame, row by row from the printed top-left.
std::vector<Eigen::Vector3d> board_inner_corners(const BoardView& board);

}  // namespace fogbot::sim::camera_internal
