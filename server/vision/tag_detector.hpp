#pragma once
// RAII adapter over libapriltag: one apriltag_detector_t with one family. The detector is owned by a
// unique_ptr whose deleter is libapriltag's destroy function; the family, with its decode table, is
// shared by every detector of the same family and correction bits (live_decode_tables()).
#include <cstddef>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "server/vision/detection_types.hpp"
#include "server/vision/detector_config.hpp"

struct apriltag_detector;
struct apriltag_family;

namespace fogbot::server::vision {

namespace detail {
/// Frees a detector with apriltag_detector_destroy, after detaching its (shared) family.
struct DetectorDeleter {
  void operator()(apriltag_detector* detector) const;
};
}  // namespace detail

/// How many decode tables (one per family and max_hamming) are alive in this process. Every
/// TagDetector of the same family and max_hamming shares one table, read-only: tag36h11 at 2 bits
/// is a 36 MB table that takes about 0.1 s of CPU to build, which each robot's detector would
/// otherwise build again (and hold) for itself.
std::size_t live_decode_tables();

/// Builds (or finds) the decode table of `config`'s family and correction bits and keeps it alive as
/// long as the returned handle lives. The server holds one from start-up: built at a robot's first
/// frame instead, by a thread at the workers' idle priority, the build delayed the relay's commands
/// by milliseconds (the kernel let that new thread run out its time slice). Throws
/// std::invalid_argument for an invalid config.
std::shared_ptr<const void> hold_decode_table(const DetectorConfig& config);

/// Detects tags in 8-bit grey images. Not thread-safe: one instance per thread (libapriltag keeps
/// scratch state in the detector). Each call may use its own decimation.
class TagDetector {
 public:
  /// Validates config (std::invalid_argument) and creates the detector; the family and its decode
  /// table are built by the first detector of their kind and shared with the later ones.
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
  std::shared_ptr<apriltag_family> family_;
  std::unique_ptr<apriltag_detector, detail::DetectorDeleter> detector_;
};

}  // namespace fogbot::server::vision
