#pragma once
// The calibration file: a camera model as a small JSON file with units in every name, written by
// fogbot-calibrate and read by fogbot-edge --camera-model. Example:
//
//   {"format": "fogbot-camera-model", "version": 1,
//    "width_px": 640, "height_px": 480, "fx_px": 612.4, "fy_px": 611.9, "cx_px": 321.2, "cy_px": 238.7,
//    "distortion": {"model": "opencv-plumb-bob", "k1": -0.21, "k2": 0.05, "p1": 0.0004, "p2": -0.0002, "k3": 0.0},
//    "calibration": {"rms_reprojection_px": 0.23, "images_used": 18, "board": "9x6 inner corners, 25 mm squares"}}
//
// "calibration" is a record of how the model was made; readers ignore it.
#include <string>

#include "common/camera_model.hpp"

namespace fogbot::camera {

/// How a model was calibrated, for the file's record.
struct CalibrationRecord {
  double rms_reprojection_px = 0;
  int images_used = 0;
  std::string board;  ///< e.g. "9x6 inner corners, 25 mm squares"
};

/// The file's text for a model (valid or not: the writer does not judge it).
std::string camera_model_json(const CameraModel& model, const CalibrationRecord& record);

/// Reads a model from the file's text. Throws std::invalid_argument naming `origin` (the path) and
/// the field: not JSON, another format or version, a field missing or of the wrong type, or a model
/// that CameraModel::problem() refuses.
CameraModel parse_camera_model(const std::string& text, const std::string& origin);

/// Reads and parses a file (std::invalid_argument: unreadable, or as parse_camera_model).
CameraModel read_camera_model_file(const std::string& path);

/// Writes the file; false (never throws) when it cannot be written.
bool write_camera_model_file(const std::string& path, const CameraModel& model, const CalibrationRecord& record);

}  // namespace fogbot::camera
