#include "server/vision/detector_config.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fogbot::server::vision {

const std::vector<std::string>& supported_families() {
  static const std::vector<std::string> families{"tag36h11", "tag25h9", "tag16h5", "tagStandard41h12",
                                                 "tagCircle21h7"};
  return families;
}

namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("DetectorConfig: ") + what);
}

}  // namespace

void DetectorConfig::validate() const {
  const auto& families = supported_families();
  require(std::find(families.begin(), families.end(), family) != families.end(),
          "family must be one of tag36h11, tag25h9, tag16h5, tagStandard41h12, tagCircle21h7");
  require(std::isfinite(quad_decimate) && quad_decimate >= 1.0f && quad_decimate <= 8.0f,
          "quad_decimate must be in [1, 8]");
  require(threads >= 1 && threads <= 16, "threads must be in [1, 16]");
  require(std::isfinite(decode_sharpening) && decode_sharpening >= 0.0 && decode_sharpening <= 4.0,
          "decode_sharpening must be in [0, 4]");
  require(std::isfinite(quad_sigma) && quad_sigma >= 0.0f && quad_sigma <= 4.0f,
          "quad_sigma must be in [0, 4]");
  require(max_hamming >= 0 && max_hamming <= 2, "max_hamming must be in [0, 2]");
  require(std::isfinite(roi_decimate) && roi_decimate >= 1.0f && roi_decimate <= 8.0f,
          "roi_decimate must be in [1, 8]");
  require(std::isfinite(roi_decimate_above_px) && roi_decimate_above_px > 0.0f,
          "roi_decimate_above_px must be positive");
  require(std::isfinite(roi_margin_fraction) && roi_margin_fraction >= 0.0f && roi_margin_fraction <= 4.0f,
          "roi_margin_fraction must be in [0, 4]");
  require(roi_min_margin_px >= 0 && roi_min_margin_px <= 512, "roi_min_margin_px must be in [0, 512]");
  require(full_search_every_frames >= 0, "full_search_every_frames must be >= 0");
  require(track_max_age_us > 0, "track_max_age_us must be positive");
  require(track_max_missed_frames >= 0 && track_max_missed_frames <= 100, "track_max_missed_frames must be in [0, 100]");
  require(std::isfinite(track_max_jump_sizes) && track_max_jump_sizes > 0.0f, "track_max_jump_sizes must be positive");
  require(acquire_bands >= 0 && acquire_bands <= 16, "acquire_bands must be in [0, 16]");
  require(acquire_band_overlap_px >= 0 && acquire_band_overlap_px <= 1024,
          "acquire_band_overlap_px must be in [0, 1024]");
  require(max_jpeg_bytes >= 16, "max_jpeg_bytes must be at least 16");
  require(max_width_px >= 16 && max_width_px <= 16384, "max_width_px must be in [16, 16384]");
  require(max_height_px >= 16 && max_height_px <= 16384, "max_height_px must be in [16, 16384]");
  require(max_tags_per_frame >= 1 && max_tags_per_frame <= 1024, "max_tags_per_frame must be in [1, 1024]");
}

}  // namespace fogbot::server::vision
