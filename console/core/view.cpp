#include "console/core/view.hpp"

#include <algorithm>
#include <cstdio>

namespace fogbot::console {

void ConsoleView::add_event(std::string text) {
  events.push_back(std::move(text));
  while (events.size() > kMaxEvents) events.pop_front();
}

std::string link_warning(const LinkSnapshot& stats) {
  char buffer[96];
  switch (stats.health) {
    case LinkHealth::unknown: return "NO LINK YET";
    case LinkHealth::lost: return "LINK LOST";
    case LinkHealth::good: return "";
    case LinkHealth::degraded:
      std::snprintf(buffer, sizeof buffer, "LINK DEGRADED: loss %.0f%% p99 %.0f ms silent %.0f ms",
                    stats.loss * 100.0, stats.rtt_p99_ms, stats.silence_ms);
      return buffer;
  }
  return "";
}

std::optional<std::string> link_health_event(LinkHealth before, const LinkSnapshot& now) {
  if (now.health == before) return std::nullopt;
  switch (now.health) {
    case LinkHealth::lost: return "LINK LOST: nothing from the server";
    case LinkHealth::degraded: return link_warning(now);
    case LinkHealth::good:
      if (before == LinkHealth::unknown) return std::nullopt;
      return "link good again";
    case LinkHealth::unknown: return std::nullopt;
  }
  return std::nullopt;
}

std::string relay_move_line(std::uint32_t robot_id, std::uint32_t left_node, const std::string& cause,
                            std::uint32_t node, const std::string& address) {
  std::string line = "relay moved: robot " + std::to_string(robot_id) + " now via node " + std::to_string(node);
  line += " at " + address + " (left node " + std::to_string(left_node) + ": " + cause + ")";
  return line;
}

Layout compute_layout(int cols, int rows) {
  Layout l;
  cols = std::max(cols, 1);
  rows = std::max(rows, 1);
  l.too_small = cols < 80 || rows < 24;
  l.title = Rect{0, 0, cols, 1};
  // Left text column: link (7 rows), robot (7), pickup (6); 38 columns at 80x24.
  const int text_width = std::min(cols, std::max(38, cols / 3));
  const int link_h = 7, robot_h = 7, pickup_h = 6;
  l.link = Rect{0, 1, text_width, std::min(link_h, rows - 1)};
  l.robot = Rect{0, 1 + link_h, text_width, std::clamp(rows - 1 - link_h, 0, robot_h)};
  l.pickup = Rect{0, 1 + link_h + robot_h, text_width,
                  std::clamp(rows - 1 - link_h - robot_h, 0, pickup_h)};
  const int left_bottom = 1 + link_h + robot_h + pickup_h;  // 21
  // Events: below the text column, and across the bottom under the camera.
  const int events_h = std::max(rows - left_bottom, 0);
  if (cols - text_width >= 20) {
    // Camera to the right of the text column, events below everything; a taller terminal gives
    // the camera most of the extra rows and the event list a sixth.
    const int camera_h = std::max(rows - 1 - std::clamp(rows / 6, 3, 12), 0);
    l.camera = Rect{text_width, 1, cols - text_width, camera_h};
    const int ev_y = std::max(left_bottom, 1 + camera_h);
    l.events = Rect{0, ev_y, cols, std::max(rows - ev_y, 0)};
  } else {
    l.camera = Rect{};
    l.events = Rect{0, left_bottom, cols, events_h};
  }
  const int help_w = std::min(cols, 56);
  const int help_h = std::min(rows, 16);
  l.help = Rect{(cols - help_w) / 2, (rows - help_h) / 2, help_w, help_h};
  return l;
}

}  // namespace fogbot::console
