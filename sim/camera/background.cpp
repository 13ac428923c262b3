#include "sim/camera/background.hpp"

#include "sim/camera/tag_texture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <list>
#include <mutex>
#include <numbers>
#include <tuple>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace fogbot::sim::camera_internal {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kPitchRangeRad = 30.0 * std::numbers::pi / 180.0;
constexpr double kWallHeightM = 2.7;
constexpr double kTileM = 0.5;
constexpr double kGroutM = 0.008;

double hash01(int64_t x, int64_t y, uint64_t seed) {
  uint64_t h = seed ^ 0x9E3779B97F4A7C15ULL;
  h ^= static_cast<uint64_t>(x) * 0xBF58476D1CE4E5B9ULL;
  h = (h ^ (h >> 31)) * 0x94D049BB133111EBULL;
  h ^= static_cast<uint64_t>(y) * 0xD6E8FEB86659FD93ULL;
  h = (h ^ (h >> 29)) * 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 32;
  return static_cast<double>(h & 0xFFFFFFULL) / static_cast<double>(0x1000000ULL);
}

// Smooth value noise in [0, 1]; x wraps with period_cells when period_cells > 0.
double value_noise(double x, double y, uint64_t seed, int64_t period_cells = 0) {
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  int64_t ix = static_cast<int64_t>(fx);
  const int64_t iy = static_cast<int64_t>(fy);
  double tx = x - fx;
  double ty = y - fy;
  tx = tx * tx * (3.0 - 2.0 * tx);
  ty = ty * ty * (3.0 - 2.0 * ty);
  int64_t ix1 = ix + 1;
  if (period_cells > 0) {
    ix = ((ix % period_cells) + period_cells) % period_cells;
    ix1 = ((ix1 % period_cells) + period_cells) % period_cells;
  }
  const double a = hash01(ix, iy, seed);
  const double b = hash01(ix1, iy, seed);
  const double c = hash01(ix, iy + 1, seed);
  const double d = hash01(ix1, iy + 1, seed);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

struct WallPanel {  // a poster or a door on the cylindrical wall, in (arc length, height)
  double s0_m, s1_m, z0_m, z1_m;
  cv::Vec3d reflectance_bgr;
};

std::vector<WallPanel> make_panels(double circumference_m, uint64_t seed) {
  std::vector<WallPanel> panels;
  const int count = 9;
  const double slot_m = circumference_m / count;
  for (int i = 0; i < count; ++i) {
    const double r0 = hash01(i, 1, seed);
    const double r1 = hash01(i, 2, seed);
    const double r2 = hash01(i, 3, seed);
    const double start = i * slot_m + 0.1 * slot_m;
    if (i % 3 == 0) {  // a door
      const double width = std::min(0.9, 0.7 * slot_m);
      panels.push_back({start, start + width, 0.0, 2.05, {0.22, 0.32, 0.45}});
    } else {  // a poster
      const double width = std::min(0.4 + 0.6 * r0, 0.75 * slot_m);
      const double bottom = 0.9 + 0.5 * r1;
      const double height = 0.4 + 0.6 * r2;
      panels.push_back({start, start + width, bottom, bottom + height,
                        {0.2 + 0.6 * r2, 0.2 + 0.6 * r0, 0.2 + 0.6 * r1}});
    }
  }
  return panels;
}

struct WallSticker {  // a tag-like distractor on the wall: its printed square's lower-left corner
  double s0_m, z0_m, size_m;
  cv::Mat bitmap;  // 10x10 cells, 0 black, 255 white
};

std::vector<WallSticker> make_stickers(const CameraRealism& realism, double circumference_m, uint64_t seed) {
  std::vector<WallSticker> stickers;
  if (realism.distractors <= 0) return stickers;
  const std::vector<cv::Mat> patterns =
      distractor_patterns(realism.distractors, realism.valid_distractors, realism.exclude_tag_id, seed);
  for (std::size_t i = 0; i < patterns.size(); ++i) {
    const auto n = static_cast<int64_t>(i);
    const double size_m = 0.18 + 0.17 * hash01(n, 11, seed);
    stickers.push_back({circumference_m * hash01(n, 12, seed), 0.3 + 1.5 * hash01(n, 13, seed), size_m, patterns[i]});
  }
  return stickers;
}

// Reflectance (BGR) seen along the direction (cos az, sin az, t) from the nominal camera.
cv::Vec3d scene_reflectance(double cos_az, double sin_az, double az, double t, double camera_height_m,
                            double wall_distance_m, double focal_px, const std::vector<WallPanel>& panels,
                            const std::vector<WallSticker>& stickers, uint64_t seed) {
  if (t < 0.0 && camera_height_m / -t < wall_distance_m) {
    const double range_m = camera_height_m / -t;
    const double gx = range_m * cos_az;
    const double gy = range_m * sin_az;
    // Radial size of one pixel on the floor: fine detail fades where it would alias.
    const double footprint_m = range_m * range_m / (camera_height_m * focal_px) + 1e-6;
    const double detail = std::clamp(1.0 - footprint_m / 0.03, 0.0, 1.0);
    const double tile_x = std::floor(gx / kTileM);
    const double tile_y = std::floor(gy / kTileM);
    double value = 0.52 + 0.10 * (hash01(static_cast<int64_t>(tile_x), static_cast<int64_t>(tile_y), seed) - 0.5);
    value += 0.10 * (value_noise(gx * 2.0, gy * 2.0, seed + 1) - 0.5);
    value += 0.08 * detail * (value_noise(gx * 25.0, gy * 25.0, seed + 2) - 0.5);
    const double dx = std::abs(gx - kTileM * std::round(gx / kTileM));
    const double dy = std::abs(gy - kTileM * std::round(gy / kTileM));
    const double distance_m = std::min(dx, dy);
    const double coverage = std::clamp((0.5 * (kGroutM + footprint_m) - distance_m) / footprint_m, 0.0, 1.0) *
                            std::min(1.0, kGroutM / footprint_m);
    value = value * (1.0 - coverage) + 0.25 * coverage;
    return {0.80 * value, 0.90 * value, 1.0 * value};
  }
  const double wall_z_m = camera_height_m + t * wall_distance_m;
  if (wall_z_m >= kWallHeightM) {  // ceiling
    const double range_m = (kWallHeightM - camera_height_m) / t;
    const double value = 0.80 + 0.04 * (value_noise(range_m * cos_az, range_m * sin_az, seed + 3) - 0.5);
    return {value, value, value};
  }
  const double circumference_m = kTwoPi * wall_distance_m;
  double s_m = std::fmod(az * wall_distance_m, circumference_m);
  if (s_m < 0.0) {
    s_m += circumference_m;
  }
  if (wall_z_m < 0.10) {  // skirting board
    return {0.30, 0.32, 0.34};
  }
  for (const WallSticker& sticker : stickers) {
    if (s_m >= sticker.s0_m && s_m < sticker.s0_m + sticker.size_m && wall_z_m >= sticker.z0_m &&
        wall_z_m < sticker.z0_m + sticker.size_m) {
      // Arc length grows to the image's left: the printed column counts from the other end.
      const int column = std::min(9, static_cast<int>((sticker.s0_m + sticker.size_m - s_m) / sticker.size_m * 10.0));
      const int row = std::min(9, static_cast<int>((sticker.z0_m + sticker.size_m - wall_z_m) / sticker.size_m * 10.0));
      const double value = sticker.bitmap.at<uint8_t>(row, column) != 0 ? 0.90 : 0.05;
      return {value, value, value};
    }
  }
  for (const WallPanel& panel : panels) {
    if (s_m >= panel.s0_m && s_m < panel.s1_m && wall_z_m >= panel.z0_m && wall_z_m < panel.z1_m) {
      const double texture = 0.9 + 0.2 * value_noise(s_m * 8.0, wall_z_m * 8.0, seed + 4);
      return panel.reflectance_bgr * texture;
    }
  }
  const auto period_cells = static_cast<int64_t>(std::lround(circumference_m * 1.5));
  const double paint = 0.74 + 0.08 * (value_noise(s_m * 1.5, wall_z_m * 1.5, seed + 5, period_cells) - 0.5);
  return {0.92 * paint, 0.97 * paint, 1.0 * paint};
}

std::shared_ptr<const BackgroundMaps> build(const CameraConfig& config) {
  const CameraIntrinsics& k = config.intrinsics;
  auto maps = std::make_shared<BackgroundMaps>();
  // The map is evaluated at half resolution and upsampled bilinearly: four times cheaper to build,
  // and the upsampling is the anti-aliasing of its hard edges (grout lines, posters, doors).
  const int half_period = static_cast<int>(std::lround(std::numbers::pi * k.fx_px));
  maps->period_px = 2 * half_period;
  maps->margin_px = static_cast<int>(std::ceil(k.fy_px * std::tan(kPitchRangeRad)));
  const int rows = k.height_px + 2 * maps->margin_px;
  const int cols = maps->period_px + k.width_px;
  const uint64_t seed = config.seed * 0x2545F4914F6CDD1DULL + 7;
  const std::vector<WallPanel> panels = make_panels(kTwoPi * config.background_wall_distance_m, seed);
  const std::vector<WallSticker> stickers =
      make_stickers(config.realism, kTwoPi * config.background_wall_distance_m, seed);

  // Half-resolution column j (one extra each side for the upsampling) is full-resolution column
  // u = 2 j + 0.5, which looks at azimuth -2 pi u / period (azimuth grows to the left).
  const int half_cols = half_period + 2;
  const int half_rows = rows / 2 + 2;
  std::vector<double> cos_az(static_cast<std::size_t>(half_cols));
  std::vector<double> sin_az(cos_az.size());
  std::vector<double> az(cos_az.size());
  for (int column = 0; column < half_cols; ++column) {
    const auto index = static_cast<std::size_t>(column);
    az[index] = -kTwoPi * (2.0 * (column - 1) + 0.5) / maps->period_px;
    cos_az[index] = std::cos(az[index]);
    sin_az[index] = std::sin(az[index]);
  }
  cv::Mat half(half_rows, half_cols, CV_8UC3);
  for (int r = 0; r < half_rows; ++r) {
    const double t = (k.cy_px + maps->margin_px - (2.0 * r + 0.5)) / k.fy_px;
    auto* row = half.ptr<cv::Vec3b>(r);
    for (int column = 0; column < half_cols; ++column) {
      const auto index = static_cast<std::size_t>(column);
      const cv::Vec3d reflectance =
          scene_reflectance(cos_az[index], sin_az[index], az[index], t, config.background_camera_height_m,
                            config.background_wall_distance_m, 0.5 * k.fx_px, panels, stickers, seed);
      row[column] = cv::Vec3b(cv::saturate_cast<uint8_t>(reflectance[0] * kWhiteRadianceLevels),
                              cv::saturate_cast<uint8_t>(reflectance[1] * kWhiteRadianceLevels),
                              cv::saturate_cast<uint8_t>(reflectance[2] * kWhiteRadianceLevels));
    }
  }
  cv::Mat upsampled;
  cv::resize(half, upsampled, cv::Size(2 * half_cols, 2 * half_rows), 0.0, 0.0, cv::INTER_LINEAR);
  // Half column 1 (j = 0) lands on upsampled x = 2.5, i.e. full column u = 0 is upsampled column 2.
  cv::Mat colour(rows, cols, CV_8UC3);
  upsampled(cv::Rect(2, 0, maps->period_px, rows)).copyTo(colour(cv::Rect(0, 0, maps->period_px, rows)));
  colour(cv::Rect(0, 0, k.width_px, rows)).copyTo(colour(cv::Rect(maps->period_px, 0, k.width_px, rows)));
  if (config.color) {
    maps->sharp = colour;
  } else {
    cv::cvtColor(colour, maps->sharp, cv::COLOR_BGR2GRAY);
  }
  if (config.blur_px > 0.0) {
    cv::GaussianBlur(maps->sharp, maps->blurred, cv::Size(0, 0), config.blur_px);
  } else {
    maps->blurred = maps->sharp;
  }
  return maps;
}

using Key = std::tuple<int, int, double, double, double, double, bool, double, double, double, uint64_t, int, int, int>;

Key key_of(const CameraConfig& config) {
  const CameraIntrinsics& k = config.intrinsics;
  return {k.width_px,
          k.height_px,
          k.fx_px,
          k.fy_px,
          k.cx_px,
          k.cy_px,
          config.color,
          config.blur_px,
          config.background_camera_height_m,
          config.background_wall_distance_m,
          config.seed,
          config.realism.distractors,
          config.realism.valid_distractors,
          config.realism.exclude_tag_id};
}

}  // namespace

std::shared_ptr<const BackgroundMaps> background_maps(const CameraConfig& config) {
  static std::mutex mutex;
  static std::list<std::pair<Key, std::shared_ptr<const BackgroundMaps>>> cache;
  constexpr std::size_t kMaxEntries = 4;
  const Key key = key_of(config);
  {
    const std::lock_guard<std::mutex> lock(mutex);
    for (const auto& entry : cache) {
      if (entry.first == key) {
        return entry.second;
      }
    }
  }
  std::shared_ptr<const BackgroundMaps> maps = build(config);
  const std::lock_guard<std::mutex> lock(mutex);
  cache.emplace_front(key, maps);
  if (cache.size() > kMaxEntries) {
    cache.pop_back();
  }
  return maps;
}

void draw_background(const BackgroundMaps& maps, const CameraIntrinsics& intrinsics,
                     const Pose3& world_from_camera, double exposure_gain, bool blurred, cv::Mat& out) {
  const Eigen::Vector3d optical_axis = world_from_camera.rotation.col(2);
  const double yaw_rad = std::atan2(optical_axis.y(), optical_axis.x());
  const double pitch_rad = std::asin(std::clamp(optical_axis.z(), -1.0, 1.0));
  // Image column x sees azimuth yaw - (x - cx) / fx; map column u sees -2 pi u / period.
  const double left = -intrinsics.cx_px - yaw_rad * maps.period_px / kTwoPi;
  int u0 = static_cast<int>(std::lround(left)) % maps.period_px;
  if (u0 < 0) {
    u0 += maps.period_px;
  }
  const double pitch_shift_px = intrinsics.fy_px * std::tan(std::clamp(pitch_rad, -kPitchRangeRad, kPitchRangeRad));
  const int v0 = std::clamp(maps.margin_px - static_cast<int>(std::lround(pitch_shift_px)), 0, 2 * maps.margin_px);
  const cv::Mat& source = blurred ? maps.blurred : maps.sharp;
  const cv::Mat window = source(cv::Rect(u0, v0, intrinsics.width_px, intrinsics.height_px));
  if (exposure_gain == 1.0) {
    window.copyTo(out);
  } else {
    window.convertTo(out, -1, exposure_gain, 0.0);
  }
}

}  // namespace fogbot::sim::camera_internal
