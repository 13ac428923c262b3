// Internal: the tag paper on the box's -x face: the libapriltag bitmap (white border included) padded
// with one texel of white, from the pyramid level whose texels are one to two pixels wide, warped with
// bilinear sampling into the bounding box of its projection only (a full-frame warp costs several
// times more).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sim/camera/plane_warp.hpp"
#include "sim/camera/renderer.hpp"
#include "sim/camera/surface_canvas.hpp"
#include "sim/camera/tag_texture.hpp"

namespace fogbot::sim::camera_internal {

/// The tag on the box's -x face, in the box frame: its centre and the unit vectors of the tag
/// image's axes (right and down as seen upright from outside the face).
struct TagFrame {
  Eigen::Vector3d centre;
  Eigen::Vector3d right;
  Eigen::Vector3d down;
};
TagFrame tag_frame_in_box(const BoxView& box);

using TagScratch = WarpScratch;

/// Paints the box's tag when its face looks at the camera (the box's faces already painted).
void paint_tag(SurfaceCanvas& surfaces, TagTextures& tags, TagScratch& scratch, const BoxView& box);

}  // namespace fogbot::sim::camera_internal
