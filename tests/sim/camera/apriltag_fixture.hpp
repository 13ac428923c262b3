// Test helper: a libapriltag tag36h11 detector over cv::Mat frames, RAII-wrapped.
#pragma once

#include <memory>
#include <vector>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <opencv2/core.hpp>

#include <Eigen/Core>

namespace fogbot::sim::testing {

struct Detection {
  int id = -1;
  int hamming = 0;
  /// Corners in OpenCV's pixel-centre convention: libapriltag's p[i] minus its half-pixel offset.
  std::array<Eigen::Vector2d, 4> corners_px{};
};

class TagDetector {
 public:
  explicit TagDetector(float quad_decimate = 1.0F)
      : family_(tag36h11_create()), detector_(apriltag_detector_create()) {
    apriltag_detector_add_family(detector_.get(), family_.get());
    detector_->quad_decimate = quad_decimate;
    detector_->nthreads = 1;
    detector_->refine_edges = 1;
  }

  /// Detections in the grey frame; libapriltag_offset_px is subtracted from every corner.
  std::vector<Detection> detect(const cv::Mat& grey, double libapriltag_offset_px = 0.5) {
    image_u8_t image{grey.cols, grey.rows, static_cast<int32_t>(grey.step[0]), grey.data};
    zarray_t* detections = apriltag_detector_detect(detector_.get(), &image);
    std::vector<Detection> result;
    for (int i = 0; i < zarray_size(detections); ++i) {
      apriltag_detection_t* detection = nullptr;
      zarray_get(detections, i, &detection);
      Detection out;
      out.id = detection->id;
      out.hamming = detection->hamming;
      for (std::size_t c = 0; c < 4; ++c) {
        out.corners_px[c] = Eigen::Vector2d(detection->p[c][0] - libapriltag_offset_px,
                                            detection->p[c][1] - libapriltag_offset_px);
      }
      result.push_back(out);
    }
    apriltag_detections_destroy(detections);
    return result;
  }

 private:
  struct FamilyDeleter {
    void operator()(apriltag_family_t* family) const { tag36h11_destroy(family); }
  };
  struct DetectorDeleter {
    void operator()(apriltag_detector_t* detector) const { apriltag_detector_destroy(detector); }
  };
  std::unique_ptr<apriltag_family_t, FamilyDeleter> family_;
  std::unique_ptr<apriltag_detector_t, DetectorDeleter> detector_;
};

}  // namespace fogbot::sim::testing
