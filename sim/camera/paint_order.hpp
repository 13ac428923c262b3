// Internal: the painter's order of the scene's pieces (box, table top and legs, the person's legs,
// torso and head). Pieces whose vertical extents a horizontal plane separates are ordered by the
// camera's side of that plane; others farther first. Pure geometry, no drawing.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "sim/camera/renderer.hpp"

namespace fogbot::sim::camera_internal {

enum class PieceKind { kBox, kTableTop, kTableLeg, kPersonLegs, kPersonTorso, kPersonHead };

/// One piece of the scene for the painter's ordering.
struct Piece {
  PieceKind kind;
  int index = 0;            ///< which table leg
  double z_min_m = 0.0;     ///< world vertical extent
  double z_max_m = 0.0;
  double distance_m = 0.0;  ///< camera to the piece's centre
};

/// True when `first` must be painted before `second`, for a camera at height camera_z_m. Pieces whose
/// vertical extents are separated by a horizontal plane: the one on the camera's side of the plane can
/// hide the other, never the reverse, so it is painted last. Other pieces: farther first.
bool paint_before(const Piece& first, const Piece& second, double camera_z_m);

/// Painter's order for a handful of pieces: repeatedly take a piece that nothing remaining must precede
/// (the farthest such piece); on a cycle, the farthest piece.
std::vector<Piece> painter_order(std::vector<Piece> pieces, double camera_z_m);

/// World vertical extent [z_min, z_max] of a cuboid given by its centre and half extents in an object
/// frame.
void vertical_extent(const Pose3& world_from_object, const Eigen::Vector3d& centre, const Eigen::Vector3d& half,
                     double& z_min, double& z_max);

}  // namespace fogbot::sim::camera_internal
