#include "sim/camera/painter.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "sim/camera/paint_order.hpp"
#include "sim/camera/surface_canvas.hpp"

namespace fogbot::sim::camera_internal {
namespace {

const cv::Vec3d kCardboardTint{0.66, 0.95, 1.20};  // times BoxView::albedo: a brown of luma ~1
const cv::Vec3d kWoodBgr{0.22, 0.36, 0.52};
const cv::Vec3d kShirtBgr{0.62, 0.34, 0.18};
const cv::Vec3d kTrousersBgr{0.16, 0.14, 0.13};
const cv::Vec3d kSkinBgr{0.50, 0.60, 0.80};

bool finite_positive(double value) { return std::isfinite(value) && value > 0.0; }

bool finite_pose(const Pose3& pose) { return pose.rotation.allFinite() && pose.translation_m.allFinite(); }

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

}  // namespace

cv::Rect paint_scene(const CameraConfig& config, double exposure_gain, const Pose3& world_from_camera,
                     const SceneView& scene, PaintResources& resources, cv::Mat& canvas, InvalidObjects& invalid) {
  TagTextures& tags = resources.tags;
  const Pose3 camera_from_world = world_from_camera.inverse();
  SurfaceCanvas surfaces{config, exposure_gain, camera_from_world, canvas, cv::Rect()};
  const Eigen::Vector3d camera_position = world_from_camera.translation_m;
  std::vector<Piece> pieces;
  // Boxes and tables by index: 0 the box (and its table), 1 the second box (and its table).
  const std::array<const std::optional<BoxView>*, 2> boxes{&scene.box, &scene.second_box};
  const std::array<const std::optional<TableView>*, 2> tables{&scene.table, &scene.second_table};
  std::array<bool, 2> box_ok{};
  std::array<bool, 2> table_ok{};
  for (std::size_t i = 0; i < 2; ++i) {
    box_ok[i] = boxes[i]->has_value() && valid_box(**boxes[i], tags.code_count());
    table_ok[i] = tables[i]->has_value() && valid_table(**tables[i]);
    invalid.box = invalid.box || (boxes[i]->has_value() && !box_ok[i]);
    invalid.table = invalid.table || (tables[i]->has_value() && !table_ok[i]);
  }
  const bool person_ok = scene.person && valid_person(*scene.person);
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
  // A table leg's piece index is leg + 4 * the table's index.
  for (std::size_t i = 0; i < 2; ++i) {
    const int index = static_cast<int>(i);
    if (box_ok[i]) {
      const BoxView& box = **boxes[i];
      add_cuboid_piece(PieceKind::kBox, index, box.world_from_box, Eigen::Vector3d::Zero(), 0.5 * box.size_m);
    }
    if (table_ok[i]) {
      const TableView& table = **tables[i];
      Eigen::Vector3d centre;
      Eigen::Vector3d half;
      table_top_geometry(table, centre, half);
      add_cuboid_piece(PieceKind::kTableTop, index, table.world_from_table, centre, half);
      for (int leg = 0; leg < 4; ++leg) {
        table_leg_geometry(table, leg, centre, half);
        add_cuboid_piece(PieceKind::kTableLeg, leg + 4 * index, table.world_from_table, centre, half);
      }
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
        const BoxView& box = **boxes[static_cast<std::size_t>(piece.index)];
        surfaces.cuboid(box.world_from_box, Eigen::Vector3d::Zero(), 0.5 * box.size_m, box.albedo * kCardboardTint);
        paint_tag(surfaces, tags, resources.scratch, box);
        break;
      }
      case PieceKind::kTableTop:
      case PieceKind::kTableLeg: {
        Eigen::Vector3d centre;
        Eigen::Vector3d half;
        const int table_index = piece.kind == PieceKind::kTableTop ? piece.index : piece.index / 4;
        const TableView& table = **tables[static_cast<std::size_t>(table_index)];
        if (piece.kind == PieceKind::kTableTop) {
          table_top_geometry(table, centre, half);
        } else {
          table_leg_geometry(table, piece.index % 4, centre, half);
        }
        surfaces.cuboid(table.world_from_table, centre, half, kWoodBgr);
        break;
      }
      case PieceKind::kPersonLegs:
        surfaces.cylinder(scene.person->world_from_person, 0.75 * scene.person->radius_m, 0.0,
                         legs_top * scene.person->height_m, kTrousersBgr);
        break;
      case PieceKind::kPersonTorso:
        surfaces.cylinder(scene.person->world_from_person, scene.person->radius_m, legs_top * scene.person->height_m,
                         torso_top * scene.person->height_m, kShirtBgr);
        break;
      case PieceKind::kPersonHead:
        surfaces.sphere(scene.person->world_from_person.transform(Eigen::Vector3d(0, 0, head_centre * scene.person->height_m)),
                       head_radius * scene.person->height_m, kSkinBgr);
        break;
    }
  }

  if (scene.board) {
    invalid.board = !valid_board(*scene.board);
    if (!invalid.board) paint_board(surfaces, resources.boards, resources.scratch, *scene.board);
  }
  return surfaces.dirty;
}

}  // namespace fogbot::sim::camera_internal
