// Internal: tag36h11 bitmaps from libapriltag, kept as a small pyramid of nearest-neighbour upsampled
// textures so the warp can pick the level whose texels are one to two image pixels wide (bilinear
// sampling then gives an edge ramp about one pixel wide centred on the true edge, at any distance).
#pragma once

#include <array>
#include <cstdint>
#include <list>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

struct apriltag_family;

namespace fogbot::sim::camera_internal {

/// Cells across the printed tag36h11 square, white border included (libapriltag total_width).
inline constexpr int kTagTotalCells = 10;
/// Cells across the black square (libapriltag width_at_border): tag_size_m spans these.
inline constexpr int kTagBlackCells = 8;
/// Pyramid levels: level l has 2^l texels per cell.
inline constexpr int kTagLevels = 7;

struct TagPyramid {
  int tag_id = -1;
  std::array<cv::Mat, kTagLevels> levels;  ///< CV_8UC1, 0 (black) or 255 (white), 10 * 2^l square
};

/// Owns the tag36h11 family and a bounded cache of pyramids (most recently used first).
class TagTextures {
 public:
  static constexpr std::size_t kMaxCachedTags = 8;

  TagTextures();
  ~TagTextures();
  TagTextures(const TagTextures&) = delete;
  TagTextures& operator=(const TagTextures&) = delete;

  /// Number of codes in tag36h11 (587).
  int code_count() const;
  /// The pyramid for tag_id, which must be in [0, code_count()).
  const TagPyramid& pyramid(int tag_id);

 private:
  struct FamilyDeleter {
    void operator()(apriltag_family* family) const;
  };
  std::unique_ptr<apriltag_family, FamilyDeleter> family_;
  std::list<TagPyramid> cache_;
};

/// Tag-like wall stickers for the cluttered background (CameraRealism::distractors): `count` 10x10
/// CV_8UC1 bitmaps (0 black, 255 white) with tag36h11's white and black borders, the first `valid` of
/// them codes of seeded ids other than exclude_id, the others random 6x6 bits at least 4 bits away
/// from every tag36h11 code in every rotation (so a detector correcting 2 bits decodes none of them).
std::vector<cv::Mat> distractor_patterns(int count, int valid, int exclude_id, uint64_t seed);

}  // namespace fogbot::sim::camera_internal
