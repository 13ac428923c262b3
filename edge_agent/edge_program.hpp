#pragma once
// fogbot-edge as a program: its flags, the configuration built from them, and the run. main() parses
// (fogbot::cli), builds with build_edge_config(), constructs an EdgeProgram and runs it; any flag or
// value that cannot run is refused before anything starts (exit 2).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "common/cli.hpp"
#include "common/json_lines.hpp"
#include "edge_agent/edge_camera_options.hpp"
#include "edge_agent/edge_node.hpp"
#include "edge_agent/serial_balancer.hpp"
#include "edge_agent/sim_balancer.hpp"
#include "edge_agent/udp_balancer.hpp"

namespace fogbot::edge {

/// The command line as given, every flag at its default until parsed.
struct EdgeOptions {
  std::string server = "127.0.0.1:47100";  // H:P[,H:P...]: the relay nodes in order
  std::string bind = "127.0.0.1:0";
  std::string key_path;
  std::string server_id = "1";  // ID[,ID...]: the i-th is the i-th node's sender id
  std::string balancer = "sim";
  std::string scene = "static";
  std::uint64_t seed = 0;
  std::string balance_law;  ///< with --balancer sim: the simulated robot's balance law (empty: its default)
  std::string lowlevel = "127.0.0.1:47300";
  std::string lowlevel_key_path;
  std::string device;
  std::uint32_t baud = 921600;
  std::string flow = "none";
  std::string liveness = "adaptive";
  double window_ms = 250;
  double link_timeout_ms = 1000;
  double duration_s = 0;
  std::string fec = "on";  // --fec: parity on camera frames
  std::string video_rate = "off";      // --video-rate: adaptive, off or a fixed kbit/s
  double video_pacing_headroom = 3.0;  // --video-pacing-headroom: RateControlConfig::pacing_headroom
  std::string video_start = "paced";  // --video-start: RateControlConfig::unpaced_start
  std::string report_path;
  std::string trace_path;
  EdgeCameraOptions camera;  // the camera flags, in their own block (edge_camera_options.hpp)
};

/// Adds every fogbot-edge flag to `app`, bound to `options`, with the checks that need no file.
void add_edge_options(CLI::App& app, EdgeOptions& options);

/// Everything fogbot-edge runs with.
struct EdgeProgramConfig {
  EdgeNodeConfig node;
  std::variant<SimBalancerConfig, UdpBalancerConfig, SerialBalancerConfig> balancer;
  std::optional<CameraCaptureConfig> camera;  // --camera: frames from a real camera
  std::string report_path;                  // empty: no report
  std::shared_ptr<JsonLinesFile> trace_file;  // node.trace writes here; null: no trace
};

/// Reads the key files, parses the addresses, makes the scene, checks the serial device's settings
/// (not the device: EdgeProgram opens it) and validates the command unit's configuration. Throws std::invalid_argument (or std::runtime_error for a key file) with the flag
/// or file at fault in its text.
EdgeProgramConfig build_edge_config(const EdgeOptions& options);

/// The balancer backend and the node on one io_context.
class EdgeProgram {
 public:
  /// Binds the sockets and opens the serial device. Throws std::invalid_argument on a configuration
  /// that cannot start (an address in use, a missing or busy device).
  explicit EdgeProgram(EdgeProgramConfig config);
  ~EdgeProgram();
  /// Runs until --duration-s or SIGINT/SIGTERM, then writes the report. Returns the exit status.
  int run();

 private:
  EdgeProgramConfig config_;
  transport::asio::io_context io_;
  std::unique_ptr<Balancer> balancer_;
  std::unique_ptr<CameraCapture> camera_;
  std::unique_ptr<EdgeNode> node_;
};

}  // namespace fogbot::edge
