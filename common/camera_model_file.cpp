#include "common/camera_model_file.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace fogbot::camera {
namespace {

constexpr const char* kFormat = "fogbot-camera-model";
constexpr int kVersion = 1;

[[noreturn]] void refuse(const std::string& origin, const std::string& why) {
  throw std::invalid_argument(origin + ": " + why);
}

double number(const nlohmann::json& object, const char* key, const std::string& origin) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number()) refuse(origin, std::string("\"") + key + "\" must be a number");
  return it->get<double>();
}

int integer(const nlohmann::json& object, const char* key, const std::string& origin) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number_integer()) refuse(origin, std::string("\"") + key + "\" must be an integer");
  const auto value = it->get<long long>();
  if (value < 0 || value > kMaxImageSidePx) refuse(origin, std::string("\"") + key + "\" is out of range");
  return static_cast<int>(value);
}

}  // namespace

std::string camera_model_json(const CameraModel& m, const CalibrationRecord& record) {
  nlohmann::ordered_json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["width_px"] = m.width_px;
  j["height_px"] = m.height_px;
  j["fx_px"] = m.fx_px;
  j["fy_px"] = m.fy_px;
  j["cx_px"] = m.cx_px;
  j["cy_px"] = m.cy_px;
  j["distortion"] = {{"model", "opencv-plumb-bob"}, {"k1", m.k1}, {"k2", m.k2}, {"p1", m.p1}, {"p2", m.p2}, {"k3", m.k3}};
  j["calibration"] = {{"rms_reprojection_px", record.rms_reprojection_px},
                      {"images_used", record.images_used},
                      {"board", record.board}};
  return j.dump(2) + "\n";
}

CameraModel parse_camera_model(const std::string& text, const std::string& origin) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) refuse(origin, "not a JSON object");
  if (j.value("format", std::string()) != kFormat) refuse(origin, std::string("\"format\" must be \"") + kFormat + "\"");
  if (!j.contains("version") || j["version"] != kVersion) refuse(origin, "\"version\" must be 1");
  CameraModel m;
  m.width_px = integer(j, "width_px", origin);
  m.height_px = integer(j, "height_px", origin);
  m.fx_px = number(j, "fx_px", origin);
  m.fy_px = number(j, "fy_px", origin);
  m.cx_px = number(j, "cx_px", origin);
  m.cy_px = number(j, "cy_px", origin);
  const auto d = j.find("distortion");
  if (d == j.end() || !d->is_object()) refuse(origin, "\"distortion\" must be an object");
  if (d->value("model", std::string()) != "opencv-plumb-bob") {
    refuse(origin, "\"distortion\".\"model\" must be \"opencv-plumb-bob\"");
  }
  m.k1 = number(*d, "k1", origin);
  m.k2 = number(*d, "k2", origin);
  m.p1 = number(*d, "p1", origin);
  m.p2 = number(*d, "p2", origin);
  m.k3 = number(*d, "k3", origin);
  if (const char* why = m.problem()) refuse(origin, why);
  return m;
}

CameraModel read_camera_model_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) refuse(path, "cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return parse_camera_model(text.str(), path);
}

bool write_camera_model_file(const std::string& path, const CameraModel& model, const CalibrationRecord& record) {
  std::ofstream out(path);
  if (!out) return false;
  out << camera_model_json(model, record);
  return static_cast<bool>(out.flush());
}

}  // namespace fogbot::camera
