#include "sim/camera/paint_order.hpp"

#include <cstddef>

namespace fogbot::sim::camera_internal {

bool paint_before(const Piece& first, const Piece& second, double camera_z_m) {
  constexpr double kTolerance = 0.01;  // resting contacts interpenetrate by millimetres
  if (first.z_max_m <= second.z_min_m + kTolerance) {  // first below second
    return camera_z_m >= first.z_max_m;
  }
  if (second.z_max_m <= first.z_min_m + kTolerance) {  // first above second
    return camera_z_m < second.z_max_m;
  }
  return first.distance_m > second.distance_m;
}

std::vector<Piece> painter_order(std::vector<Piece> pieces, double camera_z_m) {
  std::vector<Piece> ordered;
  ordered.reserve(pieces.size());
  while (!pieces.empty()) {
    std::size_t chosen = pieces.size();
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      bool free = true;
      for (std::size_t j = 0; j < pieces.size() && free; ++j) {
        free = (i == j) || !paint_before(pieces[j], pieces[i], camera_z_m);
      }
      if (free && (chosen == pieces.size() || pieces[i].distance_m > pieces[chosen].distance_m)) {
        chosen = i;
      }
    }
    if (chosen == pieces.size()) {
      chosen = 0;
      for (std::size_t i = 1; i < pieces.size(); ++i) {
        if (pieces[i].distance_m > pieces[chosen].distance_m) {
          chosen = i;
        }
      }
    }
    ordered.push_back(pieces[chosen]);
    pieces.erase(pieces.begin() + static_cast<std::ptrdiff_t>(chosen));
  }
  return ordered;
}

void vertical_extent(const Pose3& world_from_object, const Eigen::Vector3d& centre, const Eigen::Vector3d& half,
                     double& z_min, double& z_max) {
  const double centre_z = world_from_object.transform(centre).z();
  const double reach = (world_from_object.rotation.row(2).cwiseAbs().transpose().cwiseProduct(half)).sum();
  z_min = centre_z - reach;
  z_max = centre_z + reach;
}

}  // namespace fogbot::sim::camera_internal
