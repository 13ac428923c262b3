#include "sim/camera/tag_texture.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <random>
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

namespace {

// The 6x6 data bits of a 10x10 bitmap (rows 2..7, columns 2..7), row-major from the top-left.
uint64_t data_bits(const cv::Mat& bitmap) {
  uint64_t bits = 0;
  for (int r = 2; r < 8; ++r) {
    for (int c = 2; c < 8; ++c) bits = (bits << 1) | (bitmap.at<uint8_t>(r, c) != 0 ? 1U : 0U);
  }
  return bits;
}

// The 36 bits turned by a quarter: the bit at (r, c) moves to (c, 5 - r).
uint64_t quarter_turn(uint64_t bits) {
  uint64_t out = 0;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      const uint64_t bit = (bits >> (35 - (6 * r + c))) & 1U;
      out |= bit << (35 - (6 * c + (5 - r)));
    }
  }
  return out;
}

cv::Mat bordered(uint64_t bits) {
  cv::Mat bitmap(kTagTotalCells, kTagTotalCells, CV_8UC1, cv::Scalar(255));
  bitmap(cv::Rect(1, 1, 8, 8)).setTo(0);
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      if ((bits >> (35 - (6 * r + c))) & 1U) bitmap.at<uint8_t>(r + 2, c + 2) = 255;
    }
  }
  return bitmap;
}

}  // namespace

std::vector<cv::Mat> distractor_patterns(int count, int valid, int exclude_id, uint64_t seed) {
  TagTextures textures;
  std::vector<uint64_t> codes;  // every code in every rotation
  for (int id = 0; id < textures.code_count(); ++id) {
    uint64_t bits = data_bits(textures.pyramid(id).levels[0]);
    for (int turn = 0; turn < 4; ++turn, bits = quarter_turn(bits)) codes.push_back(bits);
  }
  std::mt19937_64 rng(seed ^ 0x3C6EF372FE94F82BULL);
  std::vector<cv::Mat> out;
  for (int i = 0; i < count && i < valid; ++i) {
    int id = exclude_id;
    while (id == exclude_id) id = std::uniform_int_distribution<int>(0, textures.code_count() - 1)(rng);
    out.push_back(textures.pyramid(id).levels[0].clone());
  }
  while (static_cast<int>(out.size()) < count) {
    const uint64_t bits = rng() & ((uint64_t{1} << 36) - 1);
    const bool near_a_code = std::any_of(codes.begin(), codes.end(),
                                         [bits](uint64_t code) { return std::popcount(code ^ bits) < 4; });
    if (!near_a_code) out.push_back(bordered(bits));
  }
  return out;
}

}  // namespace fogbot::sim::camera_internal
