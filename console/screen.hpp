#pragma once
// The ncurses screen: a thin adapter that draws a ConsoleView into compute_layout()'s panels and
// reads keys without blocking. Only screen.cpp includes curses.
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "console/core/view.hpp"

namespace fogbot::console {

class Screen {
 public:
  /// Takes over the terminal (initscr); `colour` false forces monochrome.
  explicit Screen(bool colour);
  ~Screen();  // endwin: the terminal is left sane
  Screen(const Screen&) = delete;
  Screen& operator=(const Screen&) = delete;

  /// Keys typed since the last call, as console key codes (console/core/keyboard.hpp), at most 64.
  std::vector<int> read_keys();
  /// Redraws everything.
  void draw(const ConsoleView& view);
  /// The camera panel's inside in cells (0, 0 when the terminal is too small for it).
  [[nodiscard]] std::pair<int, int> camera_cells() const;
  [[nodiscard]] int colours() const { return colours_; }

 private:
  void draw_camera(const ConsoleView& view, const Rect& area);
  short pair_for(int fg, int bg);

  int colours_ = 0;  // 0 mono, 8, or 256
  bool utf8_ = false;
  std::map<std::uint32_t, short> pairs_;
  short next_pair_ = 16;
  short max_pairs_ = 0;
};

}  // namespace fogbot::console
