#pragma once
// RAII adapter over libapriltag: one apriltag_detector_t with one family, owned by unique_ptrs whose
// deleters are libapriltag's destroy functions.
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "server/vision/detection_types.hpp"
#include "server/vision/detector_config.hpp"

struct apriltag_detector;
struct apriltag_family;

namespace fogbot::server::vision {

namespace detail {
/// Frees a family with the destroy function of its kind (tag36h11_destroy, ...).
struct FamilyDeleter {
  void (*destroy)(apriltag_family*) = nullptr;
  void operator()(apriltag_family* family) const;
};
/// Frees a detector with apriltag_detector_destroy.
struct DetectorDeleter {
  void operator()(apriltag_detector* detector) const;
};
}  // namespace detail

/// Detects tags in 8-bit grey images. Not thread-safe: one instance per thread (libapriltag keeps
/// scratch state in the detector). Each call may use its own decimation.
class TagDetector {
 public:
  /// Validates config (std::invalid_argument) and creates the family and the detector.
  explicit TagDetector(const DetectorConfig& config);
  ~TagDetector();
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;
  TagDetector(TagDetector&&) noexcept;
  TagDetector& operator=(TagDetector&&) noexcept;

  /// Full frame at the configured quad_decimate. gray must be CV_8UC1 (asserted).
  std::vector<TagDetection> detect(const cv::Mat& gray);

  /// Searches only region (clipped to the image) at the given decimation, without copying pixels;
  /// corners are returned in full-image coordinates. An empty region returns nothing.
  std::vector<TagDetection> detect_region(const cv::Mat& gray, const cv::Rect& region, float decimate);

  const DetectorConfig& config() const { return config_; }

 private:
  DetectorConfig config_;
  // Declared before the detector so that it is destroyed after it: the detector refers to the family.
  std::unique_ptr<apriltag_family, detail::FamilyDeleter> family_;
  std::unique_ptr<apriltag_detector, detail::DetectorDeleter> detector_;
};

}  // namespace fogbot::server::vision
