#include "sim/camera/painter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "sim/camera/background.hpp"
#include "sim/camera/geometry.hpp"

namespace fogbot::sim::camera_internal {
namespace {

constexpr double kAmbient = 0.55;
constexpr double kDiffuse = 0.45;
constexpr double kPaperReflectance = 0.90;
constexpr double kInkReflectance = 0.05;
constexpr int kCylinderSides = 16;

const Eigen::Vector3d& light_direction_world() {
  static const Eigen::Vector3d direction = Eigen::Vector3d(-0.5, 0.3, 0.8).normalized();
  return direction;
}

double lambert(const Eigen::Vector3d& normal_world) {
  return kAmbient + kDiffuse * std::max(0.0, normal_world.dot(light_direction_world()));
}

bool finite_positive(double value) { return std::isfinite(value) && value > 0.0; }

bool finite_pose(const Pose3& pose) { return pose.rotation.allFinite() && pose.translation_m.allFinite(); }

// A colour for a surface of the given BGR reflectance and shading, in the frame's channel layout.
cv::Scalar surface_colour(const cv::Vec3d& reflectance_bgr, double shade, double gain, bool color) {
  const double scale = kWhiteRadianceLevels * shade * gain;
  if (color) {
    return {std::min(255.0, reflectance_bgr[0] * scale), std::min(255.0, reflectance_bgr[1] * scale),
            std::min(255.0, reflectance_bgr[2] * scale)};
  }
  // ITU-R BT.601 luma, as cv::cvtColor(BGR2GRAY) computes it for the background.
  const double luma = 0.114 * reflectance_bgr[0] + 0.587 * reflectance_bgr[1] + 0.299 * reflectance_bgr[2];
  return cv::Scalar::all(std::min(255.0, luma * scale));
}

const cv::Vec3d kCardboardTint{0.66, 0.95, 1.20};  // times BoxView::albedo: a brown of luma ~1
const cv::Vec3d kWoodBgr{0.22, 0.36, 0.52};
const cv::Vec3d kShirtBgr{0.62, 0.34, 0.18};
const cv::Vec3d kTrousersBgr{0.16, 0.14, 0.13};
const cv::Vec3d kSkinBgr{0.50, 0.60, 0.80};

// One piece of the scene for the painter's ordering.
enum class PieceKind { kBox, kTableTop, kTableLeg, kPersonLegs, kPersonTorso, kPersonHead };

struct Piece {
  PieceKind kind;
  int index = 0;           // which table leg
  double z_min_m = 0.0;    // world vertical extent
  double z_max_m = 0.0;
  double distance_m = 0.0; // camera to the piece's centre
};

// True when `first` must be painted before `second`. Pieces whose vertical extents are separated by a
// horizontal plane: the one on the camera's side of the plane can hide the other, never the reverse,
// so it is painted last. Other pieces: farther first.
bool paint_before(const Piece& first, const Piece& second, double camera_z_m) {
  constexpr double kTolerance = 0.01;  // resting contacts interpenetrate by millimetres
  if (first.z_max_m <= second.z_min_m + kTolerance) {  // first below second
    return camera_z_m >= first.z_max_m;
  }
  if (second.z_max_m <= first.z_min_m + kTolerance) {  // first above second
    return camera_z_m < second.z_max_m;
  }
  return first.distance_m > second.distance_m;
}

// Painter's order for a handful of pieces: repeatedly take a piece that nothing remaining must precede
// (the farthest such piece); on a cycle, the farthest piece.
std::vector<Piece> painter_order(std::vector<Piece> pieces, double camera_z_m) {
  std::vector<Piece> ordered;
  ordered.reserve(pieces.size());
  while (!pieces.empty()) {
    std::size_t chosen = pieces.size();
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      bool free = true;
      for (std::size_t j = 0; j < pieces.size() && free; ++j) {
        free = (i == j) || !paint_before(pieces[j], pieces[i], camera_z_m);
      }
      if (free && (chosen == pieces.size() || pieces[i].distance_m > pieces[chosen].distance_m)) {
        chosen = i;
      }
    }
    if (chosen == pieces.size()) {
      chosen = 0;
      for (std::size_t i = 1; i < pieces.size(); ++i) {
        if (pieces[i].distance_m > pieces[chosen].distance_m) {
          chosen = i;
        }
      }
    }
    ordered.push_back(pieces[chosen]);
    pieces.erase(pieces.begin() + static_cast<std::ptrdiff_t>(chosen));
  }
  return ordered;
}

// World vertical extent of a cuboid given by its centre and half extents in an object frame.
void vertical_extent(const Pose3& world_from_object, const Eigen::Vector3d& centre, const Eigen::Vector3d& half,
                     double& z_min, double& z_max) {
  const double centre_z = world_from_object.transform(centre).z();
  const double reach = (world_from_object.rotation.row(2).cwiseAbs().transpose().cwiseProduct(half)).sum();
  z_min = centre_z - reach;
  z_max = centre_z + reach;
}

bool valid_box(const BoxView& box, int code_count) {
  return finite_pose(box.world_from_box) && box.size_m.allFinite() && (box.size_m.array() > 0.0).all() &&
         finite_positive(box.tag_size_m) && box.tag_id >= 0 && box.tag_id < code_count &&
         finite_positive(box.albedo) && box.albedo <= 1.0;
}

bool valid_table(const TableView& table) {
  return finite_pose(table.world_from_table) && table.size_m.allFinite() && (table.size_m.array() > 0.0).all() &&
         finite_positive(table.top_thickness_m) && table.top_thickness_m <= table.size_m.z() &&
         finite_positive(table.leg_width_m) && 2.0 * table.leg_width_m <= std::min(table.size_m.x(), table.size_m.y());
}

bool valid_person(const PersonView& person) {
  return finite_pose(person.world_from_person) && std::isfinite(person.height_m) && person.height_m >= 0.3 &&
         person.height_m <= 3.0 && std::isfinite(person.radius_m) && person.radius_m >= 0.05 && person.radius_m <= 1.0;
}

struct DrawContext {
  const CameraConfig& config;
  double exposure_gain;
  const Pose3& camera_from_world;
  cv::Mat& canvas;
  cv::Rect dirty;  // union of the pixels drawn over the background

  void fill(const Eigen::Vector3d* corners_world, int count, const cv::Scalar& colour) {
    Polygon3 polygon;
    for (int i = 0; i < count; ++i) {
      polygon.push(camera_from_world.transform(corners_world[i]));
    }
    const Polygon2 screen = to_screen(config.intrinsics, polygon, config.near_plane_m);
    if (screen.empty()) {
      return;
    }
    fill_convex(canvas, screen, colour);
    dirty |= covering_rect(screen, canvas.size(), 1);
  }

  bool faces_camera(const Eigen::Vector3d& point_world, const Eigen::Vector3d& normal_world) const {
    const Eigen::Vector3d camera_position = -(camera_from_world.rotation.transpose() * camera_from_world.translation_m);
    return normal_world.dot(point_world - camera_position) < 0.0;
  }

  // A cuboid given by its centre and half extents in an object frame, visible faces only.
  void cuboid(const Pose3& world_from_object, const Eigen::Vector3d& centre, const Eigen::Vector3d& half,
              const cv::Vec3d& reflectance_bgr) {
    for (int axis = 0; axis < 3; ++axis) {
      for (int sign = -1; sign <= 1; sign += 2) {
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        normal[axis] = sign;
        const int u_axis = (axis + 1) % 3;
        const int v_axis = (axis + 2) % 3;
        std::array<Eigen::Vector3d, 4> corners;
        const double us[4] = {-1, 1, 1, -1};
        const double vs[4] = {-1, -1, 1, 1};
        for (std::size_t i = 0; i < 4; ++i) {
          Eigen::Vector3d local = centre;
          local[axis] = centre[axis] + sign * half[axis];
          local[u_axis] = centre[u_axis] + us[i] * half[u_axis];
          local[v_axis] = centre[v_axis] + vs[i] * half[v_axis];
          corners[i] = world_from_object.transform(local);
        }
        const Eigen::Vector3d normal_world = world_from_object.rotation * normal;
        const Eigen::Vector3d face_centre = world_from_object.transform(centre + half[axis] * normal);
        if (!faces_camera(face_centre, normal_world)) {
          continue;
        }
        fill(corners.data(), 4, surface_colour(reflectance_bgr, lambert(normal_world), exposure_gain, config.color));
      }
    }
  }

  // A vertical cylinder (z from z0 to z1 in the object frame) as a prism, visible faces only.
  void cylinder(const Pose3& world_from_object, double radius_m, double z0_m, double z1_m,
                const cv::Vec3d& reflectance_bgr) {
    std::array<Eigen::Vector3d, kCylinderSides> bottom;
    std::array<Eigen::Vector3d, kCylinderSides> top;
    for (int i = 0; i < kCylinderSides; ++i) {
      const double angle = 2.0 * std::numbers::pi * i / kCylinderSides;
      const Eigen::Vector3d rim(radius_m * std::cos(angle), radius_m * std::sin(angle), 0.0);
      bottom[static_cast<std::size_t>(i)] = world_from_object.transform(rim + Eigen::Vector3d(0, 0, z0_m));
      top[static_cast<std::size_t>(i)] = world_from_object.transform(rim + Eigen::Vector3d(0, 0, z1_m));
    }
    for (int i = 0; i < kCylinderSides; ++i) {
      const auto a = static_cast<std::size_t>(i);
      const auto b = static_cast<std::size_t>((i + 1) % kCylinderSides);
      const double mid_angle = 2.0 * std::numbers::pi * (i + 0.5) / kCylinderSides;
      const Eigen::Vector3d normal_world =
          world_from_object.rotation * Eigen::Vector3d(std::cos(mid_angle), std::sin(mid_angle), 0.0);
      const Eigen::Vector3d face_centre = 0.25 * (bottom[a] + bottom[b] + top[a] + top[b]);
      if (!faces_camera(face_centre, normal_world)) {
        continue;
      }
      const Eigen::Vector3d quad[4] = {bottom[a], bottom[b], top[b], top[a]};
      fill(quad, 4, surface_colour(reflectance_bgr, lambert(normal_world), exposure_gain, config.color));
    }
    for (int cap = 0; cap < 2; ++cap) {
      const Eigen::Vector3d normal_world = world_from_object.rotation * Eigen::Vector3d(0, 0, cap == 0 ? -1.0 : 1.0);
      const auto& rim = cap == 0 ? bottom : top;
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (const auto& point : rim) {
        centre += point / kCylinderSides;
      }
      if (faces_camera(centre, normal_world)) {
        fill(rim.data(), kCylinderSides, surface_colour(reflectance_bgr, lambert(normal_world), exposure_gain, config.color));
      }
    }
  }

  void sphere(const Eigen::Vector3d& centre_world, double radius_m, const cv::Vec3d& reflectance_bgr) {
    const Eigen::Vector3d centre_camera = camera_from_world.transform(centre_world);
    if (centre_camera.z() - radius_m < config.near_plane_m) {
      return;  // too close to draw as a disc; a head this close fills the view anyway
    }
    const Eigen::Vector2d centre_px = project(config.intrinsics, centre_camera);
    const double radius_px = config.intrinsics.fx_px * radius_m / centre_camera.z();
    const double w = config.intrinsics.width_px;
    const double h = config.intrinsics.height_px;
    if (centre_px.x() + radius_px < -1 || centre_px.x() - radius_px > w || centre_px.y() + radius_px < -1 ||
        centre_px.y() - radius_px > h || radius_px > 4.0 * (w + h)) {
      return;
    }
    // Lit from the light direction on average: the disc gets the shade of a surface facing the camera.
    const Eigen::Vector3d towards_camera_world = -(camera_from_world.rotation.transpose() * centre_camera.normalized());
    constexpr int kShiftBits = 4;
    constexpr double kScale = 1 << kShiftBits;
    cv::circle(canvas, cv::Point(static_cast<int>(std::lround(centre_px.x() * kScale)), static_cast<int>(std::lround(centre_px.y() * kScale))),
               static_cast<int>(std::lround(radius_px * kScale)),
               surface_colour(reflectance_bgr, lambert(towards_camera_world), exposure_gain, config.color), cv::FILLED,
               cv::LINE_AA, kShiftBits);
    const cv::Rect rect(static_cast<int>(std::floor(centre_px.x() - radius_px)) - 1,
                        static_cast<int>(std::floor(centre_px.y() - radius_px)) - 1,
                        static_cast<int>(std::ceil(2.0 * radius_px)) + 3, static_cast<int>(std::ceil(2.0 * radius_px)) + 3);
    dirty |= rect & cv::Rect(0, 0, canvas.cols, canvas.rows);
  }
};


// The tag paper on the box's -x face: the libapriltag bitmap (white border included) padded with one
// texel of white, warped with bilinear sampling into the bounding box of its projection only.
void draw_tag(DrawContext& context, TagTextures& tags, TagScratch& scratch, const BoxView& box) {
  const CameraConfig& config = context.config;
  const CameraIntrinsics& k = config.intrinsics;
  const Pose3 camera_from_box = context.camera_from_world * box.world_from_box;
  const TagFrame tag = tag_frame_in_box(box);
  const Eigen::Vector3d normal_world = box.world_from_box.rotation * Eigen::Vector3d(-1.0, 0.0, 0.0);
  if (!context.faces_camera(box.world_from_box.transform(tag.centre), normal_world)) {
    return;
  }
  const Eigen::Vector3d centre_camera = camera_from_box.transform(tag.centre);
  const Eigen::Vector3d right_camera = camera_from_box.rotation * tag.right;
  const Eigen::Vector3d down_camera = camera_from_box.rotation * tag.down;
  const double cell_m = box.tag_size_m / kTagBlackCells;
  const double paper_half_cells = 0.5 * kTagTotalCells;

  // Pick the level from the projected size of a cell at the paper's corners.
  Polygon3 paper;
  const double corner_signs[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  auto paper_polygon = [&](double half_cells) {
    Polygon3 polygon;
    for (const auto& signs : corner_signs) {
      polygon.push(centre_camera + half_cells * cell_m * (signs[0] * right_camera + signs[1] * down_camera));
    }
    return polygon;
  };
  paper = paper_polygon(paper_half_cells);
  bool all_in_front = true;
  for (int i = 0; i < 4; ++i) {
    all_in_front = all_in_front && paper[i].z() > config.near_plane_m;
  }
  int level = kTagLevels - 1;
  if (all_in_front) {
    const Polygon2 projected = project_polygon(k, paper);
    double shortest_edge_px = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 4; ++i) {
      shortest_edge_px = std::min(shortest_edge_px, (projected[(i + 1) % 4] - projected[i]).norm());
    }
    const double cell_px = shortest_edge_px / kTagTotalCells;
    level = cell_px < 2.0 ? 0 : std::min(kTagLevels - 1, static_cast<int>(std::floor(std::log2(cell_px))));
  }
  const int texels_per_cell = 1 << level;
  const cv::Mat& bitmap = tags.pyramid(box.tag_id).levels[static_cast<std::size_t>(level)];

  // The padded texture covers one more texel each side; its screen footprint bounds the warp.
  const Polygon2 screen = to_screen(k, paper_polygon(paper_half_cells + 1.0 / texels_per_cell), config.near_plane_m);
  const cv::Rect roi = covering_rect(screen, context.canvas.size(), 1);
  if (roi.area() == 0) {
    return;
  }

  // Radiance levels of ink and paper on this face.
  const double shade = lambert(normal_world) * context.exposure_gain * kWhiteRadianceLevels;
  const double white = std::min(255.0, kPaperReflectance * shade);
  const double black = std::min(255.0, kInkReflectance * shade);
  cv::copyMakeBorder(bitmap, scratch.scaled, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar::all(255));
  scratch.scaled.convertTo(scratch.scaled, CV_8U, (white - black) / 255.0, black);
  const cv::Mat* texture = &scratch.scaled;
  if (config.color) {
    cv::cvtColor(scratch.scaled, scratch.colour, cv::COLOR_GRAY2BGR);
    texture = &scratch.colour;
  }

  // Texel (u, v) of the padded texture is centred at cell ((u - 1 + 0.5) / texels_per_cell) from the
  // paper's top-left corner; the plane point is centre + a right + b down with a, b in metres from the
  // tag centre. image ~ K [right down centre] (a, b, 1).
  const double texel_m = cell_m / texels_per_cell;
  const double offset_m = (0.5 - 1.0) * texel_m - paper_half_cells * cell_m;
  Eigen::Matrix3d plane_from_texture;
  plane_from_texture << texel_m, 0.0, offset_m,  //
      0.0, texel_m, offset_m,                     //
      0.0, 0.0, 1.0;
  Eigen::Matrix3d camera_matrix;
  camera_matrix << k.fx_px, 0.0, k.cx_px,  //
      0.0, k.fy_px, k.cy_px,               //
      0.0, 0.0, 1.0;
  Eigen::Matrix3d plane_basis;
  plane_basis.col(0) = right_camera;
  plane_basis.col(1) = down_camera;
  plane_basis.col(2) = centre_camera;
  const Eigen::Matrix3d image_from_texture = camera_matrix * plane_basis * plane_from_texture;
  Eigen::Matrix3d roi_to_image = Eigen::Matrix3d::Identity();
  roi_to_image(0, 2) = roi.x;
  roi_to_image(1, 2) = roi.y;
  const Eigen::Matrix3d texture_from_roi = image_from_texture.inverse() * roi_to_image;
  cv::Mat map(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      map.at<double>(r, c) = texture_from_roi(r, c);
    }
  }
  const int flags = cv::INTER_LINEAR | cv::WARP_INVERSE_MAP;
  cv::Mat target = context.canvas(roi);
  if (all_in_front) {
    // Every pixel's ray meets the paper in front of the camera, so the warp cannot fold.
    cv::warpPerspective(*texture, target, map, roi.size(), flags, cv::BORDER_TRANSPARENT);
  } else {
    // Part of the paper is behind the near plane: rays of some pixels in the box meet the paper's plane
    // behind the camera, so only the clipped polygon's pixels are copied.
    target.copyTo(scratch.patch);
    cv::warpPerspective(*texture, scratch.patch, map, roi.size(), flags, cv::BORDER_TRANSPARENT);
    scratch.mask.create(roi.size(), CV_8UC1);
    scratch.mask.setTo(0);
    std::array<cv::Point, Polygon2::kMaxVertices> points{};
    for (int i = 0; i < screen.count; ++i) {
      points[static_cast<std::size_t>(i)] = cv::Point(static_cast<int>(std::lround((screen[i].x() - roi.x) * 16.0)),
                                                      static_cast<int>(std::lround((screen[i].y() - roi.y) * 16.0)));
    }
    cv::fillConvexPoly(scratch.mask, points.data(), screen.count, cv::Scalar(255), cv::LINE_8, 4);
    scratch.patch.copyTo(target, scratch.mask);
  }
  context.dirty |= roi;
}


}  // namespace

TagFrame tag_frame_in_box(const BoxView& box) {
  return {Eigen::Vector3d(-0.5 * box.size_m.x(), 0.0, 0.0), Eigen::Vector3d(0.0, -1.0, 0.0),
          Eigen::Vector3d(0.0, 0.0, -1.0)};
}

cv::Rect paint_scene(const CameraConfig& config, double exposure_gain, const Pose3& world_from_camera,
                     const SceneView& scene, TagTextures& tags, TagScratch& scratch, cv::Mat& canvas,
                     InvalidObjects& invalid) {
  const Pose3 camera_from_world = world_from_camera.inverse();
  DrawContext context{config, exposure_gain, camera_from_world, canvas, cv::Rect()};
  const Eigen::Vector3d camera_position = world_from_camera.translation_m;
  std::vector<Piece> pieces;
  const bool box_ok = scene.box && valid_box(*scene.box, tags.code_count());
  const bool table_ok = scene.table && valid_table(*scene.table);
  const bool person_ok = scene.person && valid_person(*scene.person);
  invalid.box = scene.box && !box_ok;
  invalid.table = scene.table && !table_ok;
  invalid.person = scene.person && !person_ok;

  auto add_cuboid_piece = [&](PieceKind kind, int index, const Pose3& world_from_object, const Eigen::Vector3d& centre,
                              const Eigen::Vector3d& half) {
    Piece piece{kind, index, 0.0, 0.0, (world_from_object.transform(centre) - camera_position).norm()};
    vertical_extent(world_from_object, centre, half, piece.z_min_m, piece.z_max_m);
    pieces.push_back(piece);
  };
  // Table pieces: the top slab and four legs, in the table frame (origin at the top surface's centre).
  auto table_top_geometry = [](const TableView& table, Eigen::Vector3d& centre, Eigen::Vector3d& half) {
    half = Eigen::Vector3d(0.5 * table.size_m.x(), 0.5 * table.size_m.y(), 0.5 * table.top_thickness_m);
    centre = Eigen::Vector3d(0, 0, -0.5 * table.top_thickness_m);
  };
  auto table_leg_geometry = [](const TableView& table, int leg, Eigen::Vector3d& centre, Eigen::Vector3d& half) {
    const double leg_height = table.size_m.z() - table.top_thickness_m;
    half = Eigen::Vector3d(0.5 * table.leg_width_m, 0.5 * table.leg_width_m, 0.5 * leg_height);
    const double x = (leg & 1) ? 0.5 * table.size_m.x() - half.x() : -0.5 * table.size_m.x() + half.x();
    const double y = (leg & 2) ? 0.5 * table.size_m.y() - half.y() : -0.5 * table.size_m.y() + half.y();
    centre = Eigen::Vector3d(x, y, -table.top_thickness_m - 0.5 * leg_height);
  };
  if (box_ok) {
    add_cuboid_piece(PieceKind::kBox, 0, scene.box->world_from_box, Eigen::Vector3d::Zero(), 0.5 * scene.box->size_m);
  }
  if (table_ok) {
    Eigen::Vector3d centre;
    Eigen::Vector3d half;
    table_top_geometry(*scene.table, centre, half);
    add_cuboid_piece(PieceKind::kTableTop, 0, scene.table->world_from_table, centre, half);
    for (int leg = 0; leg < 4; ++leg) {
      table_leg_geometry(*scene.table, leg, centre, half);
      add_cuboid_piece(PieceKind::kTableLeg, leg, scene.table->world_from_table, centre, half);
    }
  }
  // Person: legs to 47 % of the height, torso to 82 %, head of radius 6.5 % centred at 88.5 %.
  const double legs_top = 0.47;
  const double torso_top = 0.82;
  const double head_centre = 0.885;
  const double head_radius = 0.065;
  if (person_ok) {
    const PersonView& person = *scene.person;
    const double h = person.height_m;
    const double r = person.radius_m;
    add_cuboid_piece(PieceKind::kPersonLegs, 0, person.world_from_person, Eigen::Vector3d(0, 0, 0.5 * legs_top * h),
                     Eigen::Vector3d(0.75 * r, 0.75 * r, 0.5 * legs_top * h));
    add_cuboid_piece(PieceKind::kPersonTorso, 0, person.world_from_person,
                     Eigen::Vector3d(0, 0, 0.5 * (legs_top + torso_top) * h),
                     Eigen::Vector3d(r, r, 0.5 * (torso_top - legs_top) * h));
    add_cuboid_piece(PieceKind::kPersonHead, 0, person.world_from_person, Eigen::Vector3d(0, 0, head_centre * h),
                     Eigen::Vector3d::Constant(head_radius * h));
  }

  for (const Piece& piece : painter_order(std::move(pieces), camera_position.z())) {
    switch (piece.kind) {
      case PieceKind::kBox: {
        const BoxView& box = *scene.box;
        context.cuboid(box.world_from_box, Eigen::Vector3d::Zero(), 0.5 * box.size_m, box.albedo * kCardboardTint);
        draw_tag(context, tags, scratch, box);
        break;
      }
      case PieceKind::kTableTop:
      case PieceKind::kTableLeg: {
        Eigen::Vector3d centre;
        Eigen::Vector3d half;
        if (piece.kind == PieceKind::kTableTop) {
          table_top_geometry(*scene.table, centre, half);
        } else {
          table_leg_geometry(*scene.table, piece.index, centre, half);
        }
        context.cuboid(scene.table->world_from_table, centre, half, kWoodBgr);
        break;
      }
      case PieceKind::kPersonLegs:
        context.cylinder(scene.person->world_from_person, 0.75 * scene.person->radius_m, 0.0,
                         legs_top * scene.person->height_m, kTrousersBgr);
        break;
      case PieceKind::kPersonTorso:
        context.cylinder(scene.person->world_from_person, scene.person->radius_m, legs_top * scene.person->height_m,
                         torso_top * scene.person->height_m, kShirtBgr);
        break;
      case PieceKind::kPersonHead:
        context.sphere(scene.person->world_from_person.transform(Eigen::Vector3d(0, 0, head_centre * scene.person->height_m)),
                       head_radius * scene.person->height_m, kSkinBgr);
        break;
    }
  }

  return context.dirty;
}

}  // namespace fogbot::sim::camera_internal
