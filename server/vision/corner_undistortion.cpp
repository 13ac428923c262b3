#include "server/vision/corner_undistortion.hpp"

#include <cmath>

#include <opencv2/calib3d.hpp>

namespace fogbot::server::vision {

CornerUndistortion::CornerUndistortion(const camera::CameraModel& model) : model_(model) { model_.validate(); }

UndistortedTag pinhole_geometry(const std::array<cv::Point2f, 4>& c) {
  UndistortedTag out;
  out.corners_px = c;
  double perimeter = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const cv::Point2f edge = c[(i + 1) % 4] - c[i];
    perimeter += std::hypot(edge.x, edge.y);
  }
  out.size_px = static_cast<float>(perimeter / 4.0);
  // A square's centre is where its diagonals cross, under any perspective: p = c0 + t (c2 - c0) with
  // t from the cross product against the other diagonal.
  const cv::Point2d a(c[0]), b(c[2]), p(c[1]), q(c[3]);
  const cv::Point2d r = b - a, s = q - p;
  const double denominator = r.x * s.y - r.y * s.x;
  if (std::abs(denominator) < 1e-9) {
    out.centre_px = 0.25F * (c[0] + c[1] + c[2] + c[3]);
  } else {
    const double t = ((p.x - a.x) * s.y - (p.y - a.y) * s.x) / denominator;
    out.centre_px = cv::Point2f(a + t * r);
  }
  return out;
}

void CornerUndistortion::apply(std::vector<TagDetection>& tags) const {
  if (!model_.distorted()) {
    for (TagDetection& tag : tags) {
      tag.undistorted = UndistortedTag{tag.corners_px, tag.centre_px, tag.size_px};
    }
    return;
  }
  const cv::Matx33d k(model_.fx_px, 0, model_.cx_px, 0, model_.fy_px, model_.cy_px, 0, 0, 1);
  const cv::Vec<double, 5> d(model_.k1, model_.k2, model_.p1, model_.p2, model_.k3);
  for (TagDetection& tag : tags) {
    std::array<cv::Point2f, 4> out{};
    const cv::Mat source(4, 1, CV_32FC2, tag.corners_px.data());
    cv::Mat target(4, 1, CV_32FC2, out.data());
    // P = K: the result is in the pinhole image of the same intrinsics. 5 iterations (the default)
    // leave about 0.1 px near the image corners of a webcam's barrel; these converge to 1e-6 px.
    cv::undistortPoints(source, target, k, d, cv::noArray(), k,
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-9));
    tag.undistorted = pinhole_geometry(out);
  }
}

}  // namespace fogbot::server::vision
