#include "console/core/half_block.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace fogbot::console {

PixelCanvas::PixelCanvas(int width_px, int height_px)
    : width_(std::max(0, width_px)), height_(std::max(0, height_px)),
      pixels_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_)) {}

void PixelCanvas::set(int x, int y, Rgb colour) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
  pixels_[static_cast<std::size_t>(y * width_ + x)] = colour;
}

Rgb PixelCanvas::get(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return {};
  return pixels_[static_cast<std::size_t>(y * width_ + x)];
}

void PixelCanvas::line(PointPx a, PointPx b, Rgb colour) {
  if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y)) {
    return;
  }
  // Clamp far-away end points so that the loop stays bounded for absurd coordinates.
  const auto clampc = [](double v) { return std::clamp(v, -1e4, 1e4); };
  int x0 = static_cast<int>(std::lround(clampc(a.x)));
  int y0 = static_cast<int>(std::lround(clampc(a.y)));
  const int x1 = static_cast<int>(std::lround(clampc(b.x)));
  const int y1 = static_cast<int>(std::lround(clampc(b.y)));
  const int dx = std::abs(x1 - x0);
  const int dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1;
  const int sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    set(x0, y0, colour);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

CellGrid PixelCanvas::to_cells() const {
  CellGrid grid;
  grid.cols = width_;
  grid.rows = height_ / 2;
  grid.cells.resize(static_cast<std::size_t>(grid.cols) * static_cast<std::size_t>(grid.rows));
  for (int row = 0; row < grid.rows; ++row) {
    for (int col = 0; col < grid.cols; ++col) {
      const Rgb top = get(col, 2 * row);
      const Rgb bottom = get(col, 2 * row + 1);
      Cell& cell = grid.cells[static_cast<std::size_t>(row * grid.cols + col)];
      cell.bg = bottom;
      if (top == bottom) {
        cell.glyph = U' ';
        cell.fg = top;
      } else {
        cell.glyph = kUpperHalfBlock;
        cell.fg = top;
      }
    }
  }
  return grid;
}

CellGrid render_half_blocks(const GrayImageView& image, int cols, int rows,
                            const ImageOverlay& overlay) {
  if (image.width_px <= 0 || image.height_px <= 0 || cols <= 0 || rows <= 0 ||
      image.pixels.size() <
          static_cast<std::size_t>(image.width_px) * static_cast<std::size_t>(image.height_px)) {
    return {};
  }
  const double scale = std::min(static_cast<double>(cols) / image.width_px,
                                2.0 * rows / image.height_px);
  const int width = std::clamp(static_cast<int>(std::lround(image.width_px * scale)), 1, cols);
  int height = std::clamp(static_cast<int>(std::lround(image.height_px * scale)), 1, 2 * rows);
  height += height % 2;  // whole cells
  height = std::min(height, 2 * rows);
  PixelCanvas canvas(width, height);
  const double sx = static_cast<double>(image.width_px) / width;
  const double sy = static_cast<double>(image.height_px) / height;
  for (int y = 0; y < height; ++y) {
    const int y0 = static_cast<int>(y * sy);
    const int y1 = std::max(y0 + 1, std::min(image.height_px, static_cast<int>((y + 1) * sy)));
    for (int x = 0; x < width; ++x) {
      const int x0 = static_cast<int>(x * sx);
      const int x1 = std::max(x0 + 1, std::min(image.width_px, static_cast<int>((x + 1) * sx)));
      unsigned sum = 0;
      unsigned count = 0;
      for (int yy = y0; yy < y1; ++yy) {
        for (int xx = x0; xx < x1; ++xx) {
          sum += image.pixels[static_cast<std::size_t>(yy * image.width_px + xx)];
          ++count;
        }
      }
      const auto g = static_cast<std::uint8_t>(sum / count);
      canvas.set(x, y, Rgb{g, g, g});
    }
  }
  // Image pixel coordinates (OpenCV pixel centres) to canvas pixel coordinates.
  const auto to_canvas = [&](PointPx p) {
    return PointPx{(p.x + 0.5) / sx - 0.5, (p.y + 0.5) / sy - 0.5};
  };
  if (overlay.centre_line) {
    const double cx = (image.width_px - 1) / 2.0;
    canvas.line(to_canvas({cx, 0}), to_canvas({cx, image.height_px - 1.0}),
                overlay_colour::centre);
  }
  if (overlay.target_size_px > 0) {
    const double h = overlay.target_size_px / 2;
    const double x = overlay.target_centre_x_px;
    const double y = overlay.target_centre_y_px;
    const PointPx corners[4] = {{x - h, y - h}, {x + h, y - h}, {x + h, y + h}, {x - h, y + h}};
    for (int i = 0; i < 4; ++i) {
      canvas.line(to_canvas(corners[i]), to_canvas(corners[(i + 1) % 4]), overlay_colour::target);
    }
  }
  if (overlay.tag_corners_px) {
    const auto& c = *overlay.tag_corners_px;
    for (std::size_t i = 0; i < 4; ++i) {
      canvas.line(to_canvas(c[i]), to_canvas(c[(i + 1) % 4]), overlay_colour::tag);
    }
  }
  return canvas.to_cells();
}

int xterm256_index(Rgb colour) {
  // Cube levels 0, 95, 135, 175, 215, 255.
  static constexpr int kLevels[6] = {0, 95, 135, 175, 215, 255};
  const auto nearest_level = [](int v) {
    int best = 0;
    for (int i = 1; i < 6; ++i) {
      if (std::abs(kLevels[i] - v) < std::abs(kLevels[best] - v)) best = i;
    }
    return best;
  };
  const int r = nearest_level(colour.r);
  const int g = nearest_level(colour.g);
  const int b = nearest_level(colour.b);
  const auto dist2 = [&](int cr, int cg, int cb) {
    return (cr - colour.r) * (cr - colour.r) + (cg - colour.g) * (cg - colour.g) +
           (cb - colour.b) * (cb - colour.b);
  };
  const int cube_distance = dist2(kLevels[r], kLevels[g], kLevels[b]);
  // Grey ramp: 232 + i is 8 + 10 i.
  const int mean = (colour.r + colour.g + colour.b) / 3;
  const int grey = std::clamp((mean - 8 + 5) / 10, 0, 23);
  const int level = 8 + 10 * grey;
  const int grey_distance = dist2(level, level, level);
  if (grey_distance < cube_distance) return 232 + grey;
  return 16 + 36 * r + 6 * g + b;
}

void append_utf8(char32_t code_point, std::vector<char>& out) {
  const auto c = static_cast<std::uint32_t>(code_point);
  const auto push = [&](std::uint32_t byte) { out.push_back(static_cast<char>(byte)); };
  if (c < 0x80) {
    push(c);
  } else if (c < 0x800) {
    push(0xC0 | (c >> 6));
    push(0x80 | (c & 0x3F));
  } else if (c < 0x10000) {
    push(0xE0 | (c >> 12));
    push(0x80 | ((c >> 6) & 0x3F));
    push(0x80 | (c & 0x3F));
  } else {
    push(0xF0 | (c >> 18));
    push(0x80 | ((c >> 12) & 0x3F));
    push(0x80 | ((c >> 6) & 0x3F));
    push(0x80 | (c & 0x3F));
  }
}

}  // namespace fogbot::console
