#include "server/vision/tag_detector.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagStandard41h12.h>

#include <cassert>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>

namespace fogbot::server::vision {

namespace {

// libapriltag puts the centre of pixel (i, j) at (i + 0.5, j + 0.5) (its decimation rescales with
// (p - 0.5) * d + 0.5); OpenCV puts it at (i, j). Subtracting 0.5 takes the median corner error from
// about 0.7 px to under 0.1 px (libapriltag's pixel-centre convention, docs/references.md; corner_accuracy in tests/server/vision).
constexpr double kApriltagToOpenCvPx = -0.5;

// Below this, libapriltag finds nothing useful and its decimation would produce empty images.
constexpr int kMinRegionSidePx = 16;

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

constexpr FamilyEntry kFamilies[] = {
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
};

// Owns the zarray returned by apriltag_detector_detect, and the detections inside it.
struct DetectionsDeleter {
  void operator()(zarray_t* detections) const { apriltag_detections_destroy(detections); }
};

float distance(const cv::Point2f& a, const cv::Point2f& b) {
  return static_cast<float>(std::hypot(a.x - b.x, a.y - b.y));
}

// The decode tables in use, by family and max_hamming. A table lives as long as a detector uses it;
// the lock is held while one is built, so that detectors created at once build it once.
struct DecodeTables {
  std::mutex mutex;
  std::map<std::pair<std::string, int>, std::weak_ptr<apriltag_family>> tables;
};
DecodeTables& decode_tables() {
  static DecodeTables tables;
  return tables;
}

// libapriltag hangs a family's decode table on the family (family->impl) and builds it only if
// there is none yet (apriltag_detector_add_family_bits), so detectors can share one family. A
// detector frees the table when it is destroyed with the family attached (clear_families): ours are
// detached first (DetectorDeleter), and the table is freed here, with the family, by the last owner.
std::shared_ptr<apriltag_family> shared_family(const FamilyEntry& entry, int max_hamming) {
  DecodeTables& all = decode_tables();
  const std::lock_guard lock(all.mutex);
  auto& slot = all.tables[{entry.name, max_hamming}];
  if (auto alive = slot.lock()) return alive;
  apriltag_family_t* family = entry.create();
  if (family == nullptr) throw std::runtime_error(std::string("TagDetector: cannot create family ") + entry.name);
  const auto destroy = entry.destroy;
  std::shared_ptr<apriltag_family> owned(family, [destroy](apriltag_family_t* f) {
    apriltag_detector_t* scratch = apriltag_detector_create();
    apriltag_detector_remove_family(scratch, f);  // frees f->impl, the decode table
    apriltag_detector_destroy(scratch);
    destroy(f);
  });
  const std::unique_ptr<apriltag_detector, detail::DetectorDeleter> builder(apriltag_detector_create());
  if (!builder) throw std::runtime_error("TagDetector: apriltag_detector_create failed");
  apriltag_detector_add_family_bits(builder.get(), family, max_hamming);  // builds the table
  slot = owned;
  return owned;
}

// The validated config's family, with its decode table.
std::shared_ptr<apriltag_family> family_for(const DetectorConfig& config) {
  config.validate();
  for (const auto& entry : kFamilies) {
    if (config.family == entry.name) return shared_family(entry, config.max_hamming);
  }
  throw std::invalid_argument("TagDetector: cannot create family " + config.family);
}

}  // namespace

std::size_t live_decode_tables() {
  DecodeTables& all = decode_tables();
  const std::lock_guard lock(all.mutex);
  std::size_t n = 0;
  for (const auto& [key, table] : all.tables) n += table.expired() ? 0 : 1;
  return n;
}

std::shared_ptr<const void> hold_decode_table(const DetectorConfig& config) { return family_for(config); }

void detail::DetectorDeleter::operator()(apriltag_detector* detector) const {
  if (detector == nullptr) return;
  // Detached first: destroying a detector with its families attached would free their decode tables,
  // which other detectors share. Frees the detector and its worker pool.
  zarray_clear(detector->tag_families);
  apriltag_detector_destroy(detector);
}

TagDetector::TagDetector(const DetectorConfig& config) : config_(config), family_(family_for(config_)) {
  // The caller owns the detector: freed by detector_'s deleter (apriltag_detector_destroy).
  detector_.reset(apriltag_detector_create());
  if (!detector_) throw std::runtime_error("TagDetector: apriltag_detector_create failed");
  // The detector keeps a pointer to the family but does not own it; the family's table is built
  // already, so adding it builds nothing.
  apriltag_detector_add_family_bits(detector_.get(), family_.get(), config_.max_hamming);
  detector_->quad_decimate = config_.quad_decimate;
  detector_->quad_sigma = config_.quad_sigma;
  detector_->nthreads = config_.threads;
  detector_->refine_edges = config_.refine_edges;
  detector_->decode_sharpening = config_.decode_sharpening;
  detector_->debug = false;
}

TagDetector::~TagDetector() = default;
TagDetector::TagDetector(TagDetector&&) noexcept = default;
TagDetector& TagDetector::operator=(TagDetector&&) noexcept = default;

std::vector<TagDetection> TagDetector::detect(const cv::Mat& gray) {
  return detect_region(gray, cv::Rect(0, 0, gray.cols, gray.rows), config_.quad_decimate);
}

std::vector<TagDetection> TagDetector::detect_region(const cv::Mat& gray, const cv::Rect& region,
                                                     float decimate) {
  assert(gray.type() == CV_8UC1);
  assert(detector_ && family_);
  std::vector<TagDetection> out;
  const cv::Rect clipped = region & cv::Rect(0, 0, gray.cols, gray.rows);
  if (clipped.width < kMinRegionSidePx || clipped.height < kMinRegionSidePx) return out;
  if (!(decimate >= 1.0f && decimate <= 8.0f)) decimate = config_.quad_decimate;

  // A view of the caller's pixels, as example/opencv_demo.cc does, but with the Mat's stride so that a
  // sub-rectangle needs no copy. libapriltag reads buf and never writes it (it copies before blurring
  // or decimating), so passing the const Mat's data is safe. The view owns nothing.
  image_u8_t view{.width = clipped.width,
                  .height = clipped.height,
                  .stride = static_cast<int32_t>(gray.step[0]),
                  .buf = gray.data + static_cast<std::size_t>(clipped.y) * gray.step[0] +
                         static_cast<std::size_t>(clipped.x)};

  detector_->quad_decimate = decimate;
  // The returned array and every detection in it belong to us: freed by DetectionsDeleter.
  const std::unique_ptr<zarray_t, DetectionsDeleter> detections(apriltag_detector_detect(detector_.get(), &view));
  detector_->quad_decimate = config_.quad_decimate;
  if (!detections) return out;

  const int count = zarray_size(detections.get());
  out.reserve(static_cast<std::size_t>(count));
  const double offset_x = clipped.x + kApriltagToOpenCvPx;
  const double offset_y = clipped.y + kApriltagToOpenCvPx;
  for (int i = 0; i < count; ++i) {
    apriltag_detection_t* det = nullptr;  // borrowed from the array
    zarray_get(detections.get(), i, &det);
    TagDetection tag;
    tag.id = det->id;
    tag.hamming = det->hamming;
    tag.decision_margin = det->decision_margin;
    for (std::size_t k = 0; k < 4; ++k) {
      tag.corners_px[k] = cv::Point2f(static_cast<float>(det->p[k][0] + offset_x),
                                      static_cast<float>(det->p[k][1] + offset_y));
    }
    tag.centre_px = cv::Point2f(static_cast<float>(det->c[0] + offset_x), static_cast<float>(det->c[1] + offset_y));
    float perimeter = 0;
    for (std::size_t k = 0; k < 4; ++k) perimeter += distance(tag.corners_px[k], tag.corners_px[(k + 1) % 4]);
    tag.size_px = perimeter / 4.0f;
    out.push_back(tag);
  }
  return out;
}

}  // namespace fogbot::server::vision
