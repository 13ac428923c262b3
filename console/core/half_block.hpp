#pragma once
// Draws a grey camera image into a grid of terminal cells with half-block characters: each cell
// is two vertically stacked pixels, the upper one the foreground of U+2580 and the lower one its
// background, so a W x H cell area shows W x 2H roughly square pixels. The overlays of the paper's
// Fig. (visual servoing) are drawn on top: the detected tag's outline, the green target box and the
// purple vertical centre line.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace fogbot::console {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

namespace overlay_colour {
inline constexpr Rgb tag{255, 64, 64};      // detected tag outline
inline constexpr Rgb target{0, 230, 0};     // the green target box
inline constexpr Rgb centre{170, 60, 230};  // the purple vertical centre line
}  // namespace overlay_colour

inline constexpr char32_t kUpperHalfBlock = U'\u2580';
inline constexpr char32_t kLowerHalfBlock = U'\u2584';

struct GrayImageView {
  int width_px = 0;
  int height_px = 0;
  std::span<const std::uint8_t> pixels;  // row-major, width_px bytes per row
};

struct PointPx {
  double x = 0, y = 0;
};

struct ImageOverlay {
  std::optional<std::array<PointPx, 4>> tag_corners_px;  // image pixels
  std::int32_t tag_id = -1;       // the outlined tag's id (-1: none), for overlays that label it
  double target_centre_x_px = 0;  // the target box, image pixels
  double target_centre_y_px = 0;
  double target_size_px = 0;      // 0: no target box
  bool centre_line = true;
};

/// One terminal cell: glyph ' ' (background only) or U+2580 (upper pixel fg, lower pixel bg).
struct Cell {
  char32_t glyph = U' ';
  Rgb fg;
  Rgb bg;
  bool operator==(const Cell&) const = default;
};

struct CellGrid {
  int cols = 0;
  int rows = 0;
  std::vector<Cell> cells;  // row-major
  [[nodiscard]] const Cell& at(int col, int row) const {
    return cells[static_cast<std::size_t>(row * cols + col)];
  }
};

/// An RGB canvas of the cell area's pixel resolution (cols x 2 rows).
class PixelCanvas {
 public:
  PixelCanvas(int width_px, int height_px);
  void set(int x, int y, Rgb colour);  // ignores points outside
  [[nodiscard]] Rgb get(int x, int y) const;
  void line(PointPx a, PointPx b, Rgb colour);  // Bresenham on rounded end points
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  /// Packs pixel pairs into cells; height must be even.
  [[nodiscard]] CellGrid to_cells() const;

 private:
  int width_, height_;
  std::vector<Rgb> pixels_;
};

/// Renders the image, scaled by area averaging to fit cols x rows cells keeping its aspect ratio,
/// with the overlays. The returned grid may be narrower or shorter than the area; an empty or
/// invalid image (or an area of zero) gives an empty grid.
CellGrid render_half_blocks(const GrayImageView& image, int cols, int rows,
                            const ImageOverlay& overlay);

/// The nearest xterm-256 colour index (6x6x6 cube 16..231 or grey ramp 232..255).
int xterm256_index(Rgb colour);
/// Appends the UTF-8 encoding of a code point.
void append_utf8(char32_t code_point, std::vector<char>& out);

}  // namespace fogbot::console
