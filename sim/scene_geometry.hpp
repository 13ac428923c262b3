// The pickup scene's dimensions, the one place they are written down (docs/sim.md): the box and its
// tag, the table, the phone camera's image, the grasp spot. The simulated world's defaults
// (SceneConfig), the renderer's defaults (CameraIntrinsics, BoxView) and the scenes are built from
// these; the cloud IBVS controller is tuned to them. The robot's own dimensions, the camera's mount on
// the chassis among them, are RobotModel's (robot_model.hpp).
// World frame: x forward, y left, z up. Camera frame: OpenCV (x right, y down, z forward).
#pragma once

#include "sim/robot_model.hpp"

namespace fogbot::sim::scene {

/// The robot the scene is laid out for (its default dimensions).
inline constexpr RobotModel kRobot{};

// Box: a 0.30 m cube; the AprilTag (tag36h11, black square 0.16 m) is centred on the face whose
// outward normal is the box's -x axis (the face that looks at the robot).
inline constexpr double kBoxSizeM = 0.30;
inline constexpr double kBoxMassKg = 1.0;
inline constexpr int kTagId = 0;
inline constexpr double kTagSizeM = 0.16;

// Camera: the phone on the chassis front (mounted at RobotModel::camera_x_m, camera_z_m), 640x480,
// fx = fy = 600 px, principal point at the centre (OpenCV pixel-centre convention: 319.5, 239.5).
inline constexpr int kImageWidthPx = 640;
inline constexpr int kImageHeightPx = 480;
inline constexpr double kFocalPx = 600.0;
inline constexpr double kPrincipalXPx = (kImageWidthPx - 1) / 2.0;
inline constexpr double kPrincipalYPx = (kImageHeightPx - 1) / 2.0;
inline constexpr double kCameraRateHz = 15.0;

// Default static scene: robot at the origin facing +x, box centre 2.0 m ahead on a table.
inline constexpr double kBoxStartXM = 2.0;
inline constexpr double kTableLengthM = 0.80;  // along x
inline constexpr double kTableWidthM = 0.60;
inline constexpr double kTableTopThicknessM = 0.04;
// The box's near face stands this far behind the table's near edge.
inline constexpr double kBoxInsetFromTableEdgeM = 0.05;

// Grasp spot: the robot pose from which the hard-coded grasp succeeds. The robot's position (the
// midpoint of its wheel centres, SceneConfig::robot_start) lies kGraspStandoffM behind the box centre,
// facing it, at the middle of the knee range (hip-to-axle height kGraspHeightM). There the tag is
// centred in the image and the camera-to-tag distance is kGraspTagDistanceM, so the tag's side is
// kGraspTagSizePx.
inline constexpr double kGraspKneeRad = 1.65;      // (0.65 + 2.65) / 2, tests/sim/scene_geometry_test.cpp
inline constexpr double kGraspHeightM = 0.339278;  // 0.5 * cos(1.65 / 2), tested likewise
inline constexpr double kGraspTagDistanceM = 0.45;  // camera to tag plane, along the optical axis
// The camera ahead of the wheel axle with the robot upright: the axle is then straight below the hip,
// which is at the chassis's x = 0.
inline constexpr double kCameraForwardM = kRobot.camera_x_m;
inline constexpr double kGraspStandoffM = kCameraForwardM + kGraspTagDistanceM + kBoxSizeM / 2.0;  // 0.70 m
inline constexpr double kGraspTagSizePx = kFocalPx * kTagSizeM / kGraspTagDistanceM;  // 213.3 px
// Box centre height above the floor that puts the tag centre on the image centre at the grasp spot
// with the robot balancing (measured: the camera height, chassis pitch included, at kGraspKneeRad).
inline constexpr double kBoxCentreHeightM = 0.607;
inline constexpr double kTableHeightM = kBoxCentreHeightM - kBoxSizeM / 2.0;  // 0.457 m

// The carrier (a person) stands this far behind the centre of the box it holds (on the box's side
// away from the robot).
inline constexpr double kPersonBehindBoxM = 0.40;

// Grasp tolerances (measured, tests/sim/world_grasp_test.cpp): the grasp still succeeds when the
// box centre is off the spot by up to these amounts, and fails beyond the "out of reach" distance.
// Measured single runs: forward +-0.12, lateral 0.12, height +-0.12 m, yaw 0.35 rad succeeded;
// forward +0.16 m failed.
inline constexpr double kGraspToleranceForwardM = 0.10;
inline constexpr double kGraspToleranceLateralM = 0.08;
inline constexpr double kGraspToleranceHeightM = 0.10;
inline constexpr double kGraspToleranceYawRad = 0.25;
inline constexpr double kGraspOutOfReachM = 0.20;  // box this much farther: the hands close on air

}  // namespace fogbot::sim::scene
