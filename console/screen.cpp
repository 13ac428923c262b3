#include "console/screen.hpp"

#include <ncursesw/curses.h>

#include <algorithm>
#include <clocale>
#include <cstring>
#include <langinfo.h>
#include <cmath>
#include <cstdio>
#include <string>

#include "console/core/keyboard.hpp"

namespace fogbot::console {
namespace {

enum Pair : short { kGreen = 1, kYellow = 2, kRed = 3, kCyan = 4, kAlarm = 5, kMagenta = 6 };

/// Writes text clipped to a panel row; ncurses must never wrap into the next panel.
void put(const Rect& r, int row, const std::string& text, int attributes = 0) {
  if (row < 0 || row >= r.height || r.width <= 2) return;
  const int width = r.width - 2;
  std::string clipped = text.substr(0, static_cast<std::size_t>(width));
  if (attributes != 0) attron(attributes);
  mvaddnstr(r.y + row, r.x + 1, clipped.c_str(), width);
  if (attributes != 0) attroff(attributes);
}

/// Box-drawing strings: Unicode in a UTF-8 locale, ASCII otherwise (curses' ACS line drawing shows
/// as letters in some terminals and in tmux captures).
struct BoxChars {
  const char* horizontal;
  const char* vertical;
  const char* corners[4];  // upper left, upper right, lower left, lower right
};
const BoxChars kUnicodeBox{"\u2500", "\u2502", {"\u250C", "\u2510", "\u2514", "\u2518"}};
const BoxChars kAsciiBox{"-", "|", {"+", "+", "+", "+"}};
const BoxChars* g_box = &kAsciiBox;

void frame(const Rect& r, const char* title) {
  if (r.width < 4 || r.height < 2) return;
  const BoxChars& b = *g_box;
  attron(COLOR_PAIR(kCyan));
  for (int x = r.x + 1; x < r.x + r.width - 1; ++x) {
    mvaddstr(r.y, x, b.horizontal);
    mvaddstr(r.y + r.height - 1, x, b.horizontal);
  }
  for (int y = r.y + 1; y < r.y + r.height - 1; ++y) {
    mvaddstr(y, r.x, b.vertical);
    mvaddstr(y, r.x + r.width - 1, b.vertical);
  }
  mvaddstr(r.y, r.x, b.corners[0]);
  mvaddstr(r.y, r.x + r.width - 1, b.corners[1]);
  mvaddstr(r.y + r.height - 1, r.x, b.corners[2]);
  mvaddstr(r.y + r.height - 1, r.x + r.width - 1, b.corners[3]);
  mvaddnstr(r.y, r.x + 2, title, r.width - 4);
  attroff(COLOR_PAIR(kCyan));
}

std::string format(const char* fmt, double a, double b = 0, double c = 0) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, fmt, a, b, c);
  return buffer;
}

int health_colour(LinkHealth health) {
  switch (health) {
    case LinkHealth::good: return COLOR_PAIR(kGreen);
    case LinkHealth::degraded: return COLOR_PAIR(kYellow) | A_BOLD;
    case LinkHealth::lost: return COLOR_PAIR(kRed) | A_BOLD;
    case LinkHealth::unknown: return COLOR_PAIR(kYellow);
  }
  return 0;
}

}  // namespace

Screen::Screen(bool colour) {
  std::setlocale(LC_ALL, "");
  utf8_ = std::strcmp(nl_langinfo(CODESET), "UTF-8") == 0;
  g_box = utf8_ ? &kUnicodeBox : &kAsciiBox;
  initscr();
  cbreak();
  noecho();
  keypad(stdscr, TRUE);
  nodelay(stdscr, TRUE);
  curs_set(0);
  if (colour && has_colors()) {
    start_color();
    use_default_colors();
    colours_ = COLORS >= 256 ? 256 : 8;
    init_pair(kGreen, COLOR_GREEN, -1);
    init_pair(kYellow, COLOR_YELLOW, -1);
    init_pair(kRed, COLOR_RED, -1);
    init_pair(kCyan, COLOR_CYAN, -1);
    init_pair(kAlarm, COLOR_WHITE, COLOR_RED);
    init_pair(kMagenta, COLOR_MAGENTA, -1);
    max_pairs_ = static_cast<short>(std::min(COLOR_PAIRS - 1, 32767));
  }
}

Screen::~Screen() {
  curs_set(1);
  endwin();
}

std::vector<int> Screen::read_keys() {
  std::vector<int> keys;
  for (int n = 0; n < 64; ++n) {
    const int c = getch();
    if (c == ERR) break;
    switch (c) {
      case KEY_UP: keys.push_back(key::up); break;
      case KEY_DOWN: keys.push_back(key::down); break;
      case KEY_LEFT: keys.push_back(key::left); break;
      case KEY_RIGHT: keys.push_back(key::right); break;
      case KEY_PPAGE: keys.push_back(key::page_up); break;
      case KEY_NPAGE: keys.push_back(key::page_down); break;
      case KEY_RESIZE: break;  // the next draw lays out for the new size
      default:
        if (c >= 0 && c < 256) keys.push_back(c);
        break;
    }
  }
  return keys;
}

std::pair<int, int> Screen::camera_cells() const {
  const Layout layout = compute_layout(COLS, LINES);
  if (layout.camera.width < 4 || layout.camera.height < 3) return {0, 0};
  return {layout.camera.width - 2, layout.camera.height - 2};
}

short Screen::pair_for(int fg, int bg) {
  const auto key = static_cast<std::uint32_t>(fg) << 16 | static_cast<std::uint32_t>(bg);
  const auto it = pairs_.find(key);
  if (it != pairs_.end()) return it->second;
  if (next_pair_ >= max_pairs_) {
    // Out of pairs: start over (the picture is redrawn in full every frame).
    pairs_.clear();
    next_pair_ = 16;
  }
  const short pair = next_pair_++;
  init_pair(pair, static_cast<short>(fg), static_cast<short>(bg));
  pairs_[key] = pair;
  return pair;
}

void Screen::draw_camera(const ConsoleView& view, const Rect& area) {
  frame(area, view.camera_title.c_str());
  const CellGrid& grid = view.camera;
  if (grid.cells.empty()) return;
  const int x0 = area.x + 1 + std::max(0, (area.width - 2 - grid.cols) / 2);
  const int y0 = area.y + 1;
  const int rows = std::min(grid.rows, area.height - 2);
  const int cols = std::min(grid.cols, area.width - 2);
  static const char kShades[] = " .:-=+*#%@";
  for (int row = 0; row < rows; ++row) {
    for (int col = 0; col < cols; ++col) {
      const Cell& cell = grid.at(col, row);
      if (colours_ == 256 && utf8_) {
        const short pair = pair_for(xterm256_index(cell.fg), xterm256_index(cell.bg));
        attron(COLOR_PAIR(pair));
        // U+2580 upper half block in UTF-8, or a blank showing the background.
        mvaddstr(y0 + row, x0 + col, cell.glyph == kUpperHalfBlock ? "\xE2\x96\x80" : " ");
        attroff(COLOR_PAIR(pair));
      } else {
        // Few colours: shade characters by brightness; overlays in the basic colours.
        const auto is = [&](Rgb c) { return cell.fg == c || cell.bg == c; };
        if (is(overlay_colour::target)) {
          mvaddch(y0 + row, x0 + col, '#' | COLOR_PAIR(kGreen));
        } else if (is(overlay_colour::centre)) {
          mvaddch(y0 + row, x0 + col, '|' | COLOR_PAIR(kMagenta));
        } else if (is(overlay_colour::tag)) {
          mvaddch(y0 + row, x0 + col, 'o' | COLOR_PAIR(kRed));
        } else {
          const int level = (cell.fg.r + cell.bg.r) / 2;
          mvaddch(y0 + row, x0 + col, static_cast<chtype>(kShades[level * 9 / 255]));
        }
      }
    }
  }
}

void Screen::draw(const ConsoleView& view) {
  erase();
  const Layout layout = compute_layout(COLS, LINES);
  // Title line with the link warning.
  const std::string warning = link_warning(view.link.stats);
  std::string title = " fogbot-console  " + view.link.server + "  input " + view.robot.input +
                      "  h: help  q: quit";
  mvaddnstr(0, 0, title.c_str(), COLS);
  if (!warning.empty()) {
    const int x = std::max(0, COLS - static_cast<int>(warning.size()) - 2);
    attron(COLOR_PAIR(kAlarm) | A_BOLD);
    mvaddnstr(0, x, (" " + warning + " ").c_str(), COLS - x);
    attroff(COLOR_PAIR(kAlarm) | A_BOLD);
  }

  const LinkSnapshot& s = view.link.stats;
  frame(layout.link, " link ");
  put(layout.link, 1, format("RTT median %.1f ms  p99 %.1f ms", s.rtt_median_ms, s.rtt_p99_ms));
  put(layout.link, 2, format("jitter %.1f ms  loss %.1f %%", s.jitter_ms, s.loss * 100.0));
  put(layout.link, 3,
      "window " + format("%.0f ms", view.link.window_ms) + "  " +
          (view.robot.status.liveness.empty() ? "-" : view.robot.status.liveness));
  put(layout.link, 4, format("auth rejects edge %.0f  here %.0f", view.link.auth_rejects,
                             static_cast<double>(view.link.local_rejects)));
  put(layout.link, 5,
      std::string("health ") + to_string(s.health) +
          (view.link.session_up ? "  session up" : "  no session"),
      health_colour(s.health));

  const RobotStatus& r = view.robot.status;
  frame(layout.robot, " robot ");
  put(layout.robot, 1, "mode " + (r.mode.empty() ? std::string("-") : r.mode) + "  liveness " +
                           (r.liveness.empty() ? std::string("-") : r.liveness));
  const bool estop = r.estopped || view.robot.estop_latched;
  put(layout.robot, 2,
      std::string("E-STOP ") + (r.estopped ? "LATCHED" : "off") +
          (view.robot.estop_latched ? "  (sending)" : ""),
      estop ? COLOR_PAIR(kAlarm) | A_BOLD : COLOR_PAIR(kGreen));
  put(layout.robot, 3, format("v %+.2f m/s  yaw %+.2f rad/s", r.linear_mps, r.yaw_rate_radps));
  put(layout.robot, 4,
      format("height %.3f m  lean %+.1f deg", r.height_m, r.lean_rad * 180.0 / M_PI),
      r.fell ? COLOR_PAIR(kRed) | A_BOLD : 0);
  put(layout.robot, 5,
      format("send %+.2f %+.2f x%.1f", view.robot.sent.linear_mps, view.robot.sent.yaw_rate_radps,
             view.robot.speed_scale) +
          (view.robot.latched_mode ? " latched" : " held") +
          (view.robot.pickup_tag >= 0 ? " p:tag " + std::to_string(view.robot.pickup_tag) : "") +
          (view.robot.driving ? " DRIVE" : ""),
      view.robot.driving ? COLOR_PAIR(kGreen) | A_BOLD : 0);

  const PickupView& p = view.pickup;
  frame(layout.pickup, " automatic pickup ");
  put(layout.pickup, 1, "phase " + (p.phase.empty() ? std::string("-") : p.phase) +
                            "  tag " + (p.tag_id >= 0 ? std::to_string(p.tag_id) : "-") + "  " +
                            to_string(r.pickup),
      p.active ? COLOR_PAIR(kGreen) | A_BOLD : 0);
  put(layout.pickup, 2, format("size %.0f / target %.0f px  %.1f s", p.size_px, p.target_size_px,
                               p.elapsed_s));
  put(layout.pickup, 3, format("centring error x %+.1f y %+.1f px", p.error_x_px, p.error_y_px));
  put(layout.pickup, 4, p.reason);

  if (!layout.camera.empty()) draw_camera(view, layout.camera);

  if (!layout.events.empty()) {
    const Rect& e = layout.events;
    const int shown = std::min<int>(e.height, static_cast<int>(view.events.size()));
    for (int i = 0; i < shown; ++i) {
      const auto& line = view.events[view.events.size() - static_cast<std::size_t>(shown - i)];
      mvaddnstr(e.y + i, e.x, line.c_str(), e.width);
    }
    if (!view.script.empty() && e.height > 0) {
      const int x = std::max(0, e.width - static_cast<int>(view.script.size()) - 1);
      attron(COLOR_PAIR(kCyan));
      mvaddnstr(e.y + e.height - 1, x, view.script.c_str(), e.width - x);
      attroff(COLOR_PAIR(kCyan));
    }
  }

  if (view.show_help) {
    const Rect& h = layout.help;
    for (int row = 0; row < h.height; ++row) mvhline(h.y + row, h.x, ' ', h.width);
    frame(h, " keys (h to close) ");
    int row = 1;
    for (const auto& binding : key_bindings()) {
      char line[128];
      std::snprintf(line, sizeof line, "%-16s %s", binding.keys.c_str(), binding.help.c_str());
      put(h, row++, line);
    }
  }
  refresh();
}

}  // namespace fogbot::console
