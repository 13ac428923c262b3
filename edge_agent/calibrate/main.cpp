// fogbot-calibrate: a camera's intrinsics and distortion from chessboard views, from a folder of
// images or a live device, written as the model file fogbot-edge --camera-model reads
// (docs/hardware.md, "Calibrate the camera"). Prints a JSON summary with the RMS reprojection error.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "common/camera_model_file.hpp"
#include "common/cli.hpp"
#include "common/cli_checks.hpp"
#include "edge_agent/calibrate/calibration.hpp"

namespace {

using namespace fogbot;
namespace fs = std::filesystem;

struct Flags {
  std::string images, device, board = "9x6", out;
  double square_mm = 25, every_s = 1.0;
  int frames = 20, min_views = 10;
  bool k3 = false;
};

struct Views {
  std::vector<std::vector<cv::Point2f>> corners;
  cv::Size size{0, 0};
  std::vector<std::string> rejected;  // "name: why"
};

void add_view(Views& views, const cv::Mat& grey, const edge::BoardSpec& board, const std::string& name) {
  if (views.size.area() > 0 && grey.size() != views.size) {
    views.rejected.push_back(name + ": another image size");
    return;
  }
  auto corners = edge::find_board(grey, board);
  if (!corners) {
    views.rejected.push_back(name + ": no whole board");
    return;
  }
  views.size = grey.size();
  views.corners.push_back(std::move(*corners));
}

Views from_folder(const std::string& folder, const edge::BoardSpec& board) {
  if (!fs::is_directory(folder)) throw std::invalid_argument("--images: " + folder + " is not a folder");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (entry.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp")) {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::invalid_argument("--images: no .png, .jpg or .bmp images in " + folder);
  Views views;
  for (const auto& file : files) {
    const cv::Mat grey = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    if (grey.empty()) {
      views.rejected.push_back(file.filename().string() + ": unreadable");
      continue;
    }
    add_view(views, grey, board, file.filename().string());
  }
  return views;
}

// Keeps a view with the whole board at most every every_s, until `frames` are kept or the source
// ends; the user moves the board between them.
Views from_device(const std::string& source, int frames, double every_s, const edge::BoardSpec& board) {
  cv::VideoCapture capture;
  const bool index = !source.empty() && source.find_first_not_of("0123456789") == std::string::npos;
  if (!(index ? capture.open(std::stoi(source)) : capture.open(source))) {
    throw std::invalid_argument("--device: " + source + " cannot be opened");
  }
  Views views;
  auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
  cv::Mat frame, grey;
  int read = 0;
  while (static_cast<int>(views.corners.size()) < frames && capture.read(frame) && !frame.empty()) {
    ++read;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last).count() < every_s) continue;
    if (frame.channels() == 1) {
      grey = frame;
    } else {
      cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    }
    const std::size_t before = views.corners.size();
    add_view(views, grey, board, "frame " + std::to_string(read));
    if (views.corners.size() > before) {
      last = now;
      std::cerr << "fogbot-calibrate: view " << views.corners.size() << " of " << frames << "\n";
    }
  }
  if (read == 0) throw std::invalid_argument("--device: " + source + " yields no frame");
  return views;
}

}  // namespace

int main(int argc, char** argv) {
  cli::Program program("fogbot-calibrate",
                       "Calibrates a camera from views of a printed chessboard (OpenCV: findChessboardCorners,\n"
                       "calibrateCamera) and writes its intrinsics and distortion for fogbot-edge --camera-model.\n"
                       "Hold the board at different distances, tilts and places in the image, corners included.");
  Flags f;
  auto* images = program.app.add_option("--images", f.images, "a folder of board images (.png, .jpg, .bmp)");
  auto* device = program.app.add_option("--device", f.device, "or a live camera: /dev/video0, 0, or a video file");
  images->excludes(device);
  program.app.add_option("--frames", f.frames, "with --device: views to keep")->check(CLI::Range(3, 500));
  program.app.add_option("--every-s", f.every_s, "with --device: at most one view per this many seconds")
      ->check(CLI::Range(0.0, 60.0));
  program.app.add_option("--board", f.board, "inner corners of the board, COLSxROWS (a 10x7-square board is 9x6)");
  program.app.add_option("--square-mm", f.square_mm, "the printed square's side, millimetres")->check(CLI::Range(1.0, 1000.0));
  program.app.add_option("--min-views", f.min_views, "views with the whole board needed")->check(CLI::Range(3, 500));
  program.app.add_flag("--k3", f.k3, "fit k3 too (wide-angle lenses); by default it is held at 0");
  program.app.add_option("--out", f.out, "the model file to write (JSON)")->required()->check(cli::writable_file());
  if (const auto status = program.parse(argc, argv)) return *status;

  edge::CalibrationResult result;
  Views views;
  edge::BoardSpec board;
  try {
    char x = 0, rest = 0;
    if (std::sscanf(f.board.c_str(), "%d%c%d%c", &board.inner_x, &x, &board.inner_y, &rest) != 3 || x != 'x') {
      throw std::invalid_argument("--board: COLSxROWS of inner corners, e.g. 9x6, not '" + f.board + "'");
    }
    board.square_m = f.square_mm / 1000.0;
    board.validate();
    if (f.images.empty() == f.device.empty()) throw std::invalid_argument("give --images FOLDER or --device SOURCE");
    views = f.images.empty() ? from_device(f.device, f.frames, f.every_s, board) : from_folder(f.images, board);
    if (static_cast<int>(views.corners.size()) < f.min_views) {
      throw std::invalid_argument("the whole board was found in " + std::to_string(views.corners.size()) +
                                  " views, fewer than --min-views " + std::to_string(f.min_views) +
                                  " (is --board the count of inner corners?)");
    }
    result = edge::calibrate(views.corners, views.size, board, f.k3);
  } catch (const std::exception& e) {
    return program.refuse(e);
  }
  if (!camera::write_camera_model_file(f.out, result.model,
                                       camera::CalibrationRecord{result.rms_reprojection_px, result.views,
                                                                 board.describe()})) {
    std::cerr << "fogbot-calibrate: cannot write " << f.out << "\n";
    return 1;
  }
  const camera::CameraModel& m = result.model;
  nlohmann::ordered_json summary{{"program", "fogbot-calibrate"},
                                 {"out", f.out},
                                 {"views", result.views},
                                 {"rejected", views.rejected},
                                 {"rms_reprojection_px", result.rms_reprojection_px},
                                 {"width_px", m.width_px},
                                 {"height_px", m.height_px},
                                 {"fx_px", m.fx_px},
                                 {"fy_px", m.fy_px},
                                 {"cx_px", m.cx_px},
                                 {"cy_px", m.cy_px},
                                 {"k1", m.k1},
                                 {"k2", m.k2},
                                 {"p1", m.p1},
                                 {"p2", m.p2},
                                 {"k3", m.k3}};
  std::cout << summary.dump(2) << "\n";
  return 0;
}
