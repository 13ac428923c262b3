#include "sim/camera/tag_texture.hpp"

#include <cassert>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <opencv2/imgproc.hpp>

namespace fogbot::sim::camera_internal {

void TagTextures::FamilyDeleter::operator()(apriltag_family* family) const {
  tag36h11_destroy(family);
}

TagTextures::TagTextures() : family_(tag36h11_create()) {
  if (!family_ || static_cast<int>(family_->total_width) != kTagTotalCells ||
      static_cast<int>(family_->width_at_border) != kTagBlackCells) {
    throw std::runtime_error("libapriltag tag36h11 family has an unexpected layout");
  }
}

TagTextures::~TagTextures() = default;

int TagTextures::code_count() const { return static_cast<int>(family_->ncodes); }

const TagPyramid& TagTextures::pyramid(int tag_id) {
  assert(tag_id >= 0 && tag_id < code_count());
  for (auto it = cache_.begin(); it != cache_.end(); ++it) {
    if (it->tag_id == tag_id) {
      cache_.splice(cache_.begin(), cache_, it);
      return cache_.front();
    }
  }
  // apriltag_to_image returns a new image (total_width square, 0 or 255) that we must destroy.
  image_u8_t* bitmap = apriltag_to_image(family_.get(), tag_id);
  cv::Mat base(kTagTotalCells, kTagTotalCells, CV_8UC1);
  for (int row = 0; row < kTagTotalCells; ++row) {
    std::memcpy(base.ptr<uint8_t>(row), bitmap->buf + static_cast<std::ptrdiff_t>(row) * bitmap->stride,
                static_cast<std::size_t>(kTagTotalCells));
  }
  // Debian's libapriltag 3.3 does not export image_u8_destroy; it frees the pixel buffer and the
  // struct, both calloc'ed by image_u8_create, which is what we do.
  std::free(bitmap->buf);
  std::free(bitmap);

  TagPyramid pyramid;
  pyramid.tag_id = tag_id;
  for (int level = 0; level < kTagLevels; ++level) {
    const int texels = kTagTotalCells << level;
    cv::resize(base, pyramid.levels[static_cast<std::size_t>(level)], cv::Size(texels, texels), 0, 0,
               cv::INTER_NEAREST);
  }
  cache_.push_front(std::move(pyramid));
  if (cache_.size() > kMaxCachedTags) {
    cache_.pop_back();
  }
  return cache_.front();
}

}  // namespace fogbot::sim::camera_internal
