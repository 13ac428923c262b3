#include "common/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace fogbot::camera {
namespace {

bool finite_positive(double value) { return std::isfinite(value) && value > 0.0; }

bool within(double value, double bound) { return std::isfinite(value) && std::abs(value) <= bound; }

double radial_scale(const CameraModel& m, double r2) { return 1.0 + r2 * (m.k1 + r2 * (m.k2 + r2 * m.k3)); }

// The largest distorted normalised radius in the image: at one of its corners.
double image_corner_radius(const CameraModel& m) {
  double radius = 0;
  for (const double u : {-0.5, m.width_px - 0.5}) {
    for (const double v : {-0.5, m.height_px - 0.5}) {
      radius = std::max(radius, std::hypot((u - m.cx_px) / m.fx_px, (v - m.cy_px) / m.fy_px));
    }
  }
  return radius;
}

// The radial part r_d = r s(r^2) must grow with r until it passes the image's corner radius;
// otherwise two undistorted radii map to one pixel and the image folds. d(r_d)/dr = 1 + 3 k1 r^2 +
// 5 k2 r^4 + 7 k3 r^6. Tangential terms are small against it for the bounds above and are left out.
bool folds_within_image(const CameraModel& m) {
  if (m.k1 == 0 && m.k2 == 0 && m.k3 == 0) return false;
  const double corner = image_corner_radius(m);
  constexpr int kSteps = 4000;
  const double r_max = 4.0 * corner + 1.0;  // beyond this the lens would bend more than 75 degrees
  for (int i = 1; i <= kSteps; ++i) {
    const double r = r_max * i / kSteps;
    const double r2 = r * r;
    const double slope = 1.0 + r2 * (3.0 * m.k1 + r2 * (5.0 * m.k2 + r2 * 7.0 * m.k3));
    if (!(slope > 0.0)) return true;
    if (r * radial_scale(m, r2) >= corner) return false;
  }
  return true;  // never reached the corners: the lens maps them nowhere
}

}  // namespace

const char* CameraModel::problem() const {
  if (width_px < kMinImageSidePx || width_px > kMaxImageSidePx || height_px < kMinImageSidePx ||
      height_px > kMaxImageSidePx) {
    return "width_px and height_px must be in [16, 8192]";
  }
  if (!finite_positive(fx_px) || !finite_positive(fy_px) || fx_px > kMaxFocalPx || fy_px > kMaxFocalPx) {
    return "fx_px and fy_px must be finite, positive and at most 1e5";
  }
  if (!std::isfinite(cx_px) || !std::isfinite(cy_px) || cx_px < -0.5 || cx_px > width_px - 0.5 || cy_px < -0.5 ||
      cy_px > height_px - 0.5) {
    return "the principal point (cx_px, cy_px) must lie inside the image";
  }
  if (!within(k1, kMaxRadialCoefficient) || !within(k2, kMaxRadialCoefficient) ||
      !within(k3, kMaxRadialCoefficient)) {
    return "k1, k2 and k3 must be finite and at most 50 in magnitude";
  }
  if (!within(p1, kMaxTangentialCoefficient) || !within(p2, kMaxTangentialCoefficient)) {
    return "p1 and p2 must be finite and at most 1 in magnitude";
  }
  if (folds_within_image(*this)) return "the distortion (k1, k2, k3) folds back within the image";
  return nullptr;
}

void CameraModel::validate() const {
  if (const char* why = problem()) throw std::invalid_argument(std::string("CameraModel: ") + why);
}

bool CameraModel::distorted() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }

CameraModel CameraModel::pinhole() const {
  CameraModel out = *this;
  out.k1 = out.k2 = out.p1 = out.p2 = out.k3 = 0;
  return out;
}

Point2 distort_normalized(const CameraModel& m, Point2 p) {
  const double r2 = p.x * p.x + p.y * p.y;
  const double s = radial_scale(m, r2);
  return {p.x * s + 2.0 * m.p1 * p.x * p.y + m.p2 * (r2 + 2.0 * p.x * p.x),
          p.y * s + m.p1 * (r2 + 2.0 * p.y * p.y) + 2.0 * m.p2 * p.x * p.y};
}

Point2 undistort_normalized(const CameraModel& m, Point2 d) {
  if (!m.distorted()) return d;
  Point2 p = d;
  for (int i = 0; i < 100; ++i) {
    const double r2 = p.x * p.x + p.y * p.y;
    const double s = radial_scale(m, r2);
    const double dx = 2.0 * m.p1 * p.x * p.y + m.p2 * (r2 + 2.0 * p.x * p.x);
    const double dy = m.p1 * (r2 + 2.0 * p.y * p.y) + 2.0 * m.p2 * p.x * p.y;
    const Point2 next{(d.x - dx) / s, (d.y - dy) / s};
    const double step = std::abs(next.x - p.x) + std::abs(next.y - p.y);
    p = next;
    if (step < 1e-12) break;
  }
  return p;
}

Point2 distort_pixel(const CameraModel& m, Point2 px) {
  const Point2 d = distort_normalized(m, {(px.x - m.cx_px) / m.fx_px, (px.y - m.cy_px) / m.fy_px});
  return {d.x * m.fx_px + m.cx_px, d.y * m.fy_px + m.cy_px};
}

Point2 undistort_pixel(const CameraModel& m, Point2 px) {
  const Point2 u = undistort_normalized(m, {(px.x - m.cx_px) / m.fx_px, (px.y - m.cy_px) / m.fy_px});
  return {u.x * m.fx_px + m.cx_px, u.y * m.fy_px + m.cy_px};
}

const char* PickupGeometry::problem(const CameraModel& camera) const {
  if (box_tag_id < -1 || box_tag_id > 586) return "box_tag_id must be -1 (any) or a tag36h11 id, 0..586";
  if (!finite_positive(tag_size_m) || tag_size_m > 2.0) return "tag_size_m must be in (0, 2] metres";
  if (!finite_positive(target_size_px) || target_size_px >= std::min(camera.width_px, camera.height_px)) {
    return "target_size_px must be positive and smaller than the image's shorter side";
  }
  const double distance_m = grasp_distance_m(camera);
  if (!(distance_m >= 0.1 && distance_m <= 5.0)) {
    return "the grasp distance fx_px * tag_size_m / target_size_px must be in [0.1, 5] metres";
  }
  if (!std::isfinite(grasp_height_m) || grasp_height_m < 0.0 || grasp_height_m > 3.0) {
    return "grasp_height_m must be in [0, 3] metres";
  }
  return nullptr;
}

void PickupGeometry::validate(const CameraModel& camera) const {
  if (const char* why = problem(camera)) throw std::invalid_argument(std::string("PickupGeometry: ") + why);
}

double PickupGeometry::grasp_distance_m(const CameraModel& camera) const {
  return camera.fx_px * tag_size_m / target_size_px;
}

const char* RobotCamera::problem() const {
  if (const char* why = model.problem()) return why;
  return pickup.problem(model);
}

std::string describe(const RobotCamera& c) {
  char text[320];
  const CameraModel& m = c.model;
  std::snprintf(text, sizeof text,
                "%dx%d f %.2f/%.2f px c %.2f/%.2f px k1 %.4g k2 %.4g p1 %.4g p2 %.4g k3 %.4g; tag %d of %.3f m, "
                "%.1f px at the grasp spot (%.3f m), grasp height %.3f m",
                m.width_px, m.height_px, m.fx_px, m.fy_px, m.cx_px, m.cy_px, m.k1, m.k2, m.p1, m.p2, m.k3,
                c.pickup.box_tag_id, c.pickup.tag_size_m, c.pickup.target_size_px, c.pickup.grasp_distance_m(m),
                c.pickup.grasp_height_m);
  return text;
}

}  // namespace fogbot::camera
