#pragma once
// The console's screen as pure data (ConsoleView) and its layout. The ncurses adapter draws a
// ConsoleView into the rectangles compute_layout() gives; nothing here knows about curses.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "console/core/commands.hpp"
#include "console/core/half_block.hpp"
#include "console/core/link_stats.hpp"
#include "console/core/robot_status.hpp"

namespace fogbot::console {

struct LinkView {
  LinkSnapshot stats;
  double window_ms = 0;          // the edge's current liveness window for teleop
  std::uint32_t auth_rejects = 0;  // datagrams the edge rejected
  std::uint64_t local_rejects = 0; // datagrams this console rejected
  bool session_up = false;       // hello acknowledged
  std::string server;
};

struct RobotView {
  RobotStatus status;
  std::string input = "keyboard";  // keyboard, joystick, script
  double speed_scale = 0;
  bool latched_mode = false;
  std::int32_t pickup_tag = -1;    // the tag the key `p` names (-1: any, the largest in view)
  bool estop_latched = false;      // our own latch (what we send)
  DriveSetpoint sent;              // what this tick sends
  bool driving = false;
};

struct PickupView {
  bool active = false;
  std::string phase;
  std::int32_t tag_id = -1;
  double size_px = 0;
  double target_size_px = 0;
  double error_x_px = 0;
  double error_y_px = 0;
  double elapsed_s = 0;
  std::string reason;
};

struct ConsoleView {
  static constexpr std::size_t kMaxEvents = 32;
  LinkView link;
  RobotView robot;
  PickupView pickup;
  CellGrid camera;
  std::string camera_title = " camera: no frame ";  // camera_title(): the view's age and loss
  std::deque<std::string> events;  // newest last, at most kMaxEvents
  bool show_help = false;
  std::string script;  // the script's progress line, if playing

  void add_event(std::string text);
};

/// A warning for the operator when the link degrades, empty when it is good.
std::string link_warning(const LinkSnapshot& stats);

/// The event line for a change of link health from `before` to `now.health`: lost, degraded (the
/// warning), or good again (but not the first good after unknown). nullopt when nothing changed.
std::optional<std::string> link_health_event(LinkHealth before, const LinkSnapshot& now);

/// The event line when the console itself moves to another relay node: which node it left and why
/// (`cause`: "silence" or "refusal"), and where it talks now.
std::string relay_move_line(std::uint32_t robot_id, std::uint32_t left_node, const std::string& cause,
                            std::uint32_t node, const std::string& address);

struct Rect {
  int x = 0, y = 0, width = 0, height = 0;
  [[nodiscard]] bool empty() const { return width <= 0 || height <= 0; }
  [[nodiscard]] bool contains(const Rect& r) const {
    return r.x >= x && r.y >= y && r.x + r.width <= x + width && r.y + r.height <= y + height;
  }
  [[nodiscard]] bool overlaps(const Rect& r) const {
    return !empty() && !r.empty() && r.x < x + width && x < r.x + r.width && r.y < y + height &&
           y < r.y + r.height;
  }
};

struct Layout {
  Rect title;   // one line
  Rect link;
  Rect robot;
  Rect pickup;
  Rect camera;  // may be empty on a tiny terminal
  Rect events;
  Rect help;    // the overlay (drawn over the others)
  bool too_small = false;  // below 80x24: a compact single column
};

/// The panels for a terminal of cols x rows. At 80x24 every panel is visible; larger terminals give
/// the camera and the event list the extra space.
Layout compute_layout(int cols, int rows);

}  // namespace fogbot::console
