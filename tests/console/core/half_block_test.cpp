#include <gtest/gtest.h>

#include <cmath>

#include "console/core/half_block.hpp"

namespace fogbot::console {
namespace {

TEST(HalfBlock, PacksTwoPixelsPerCell) {
  // A 2x4 image (top rows white, bottom rows black) into 2x2 cells with no overlays: one pixel
  // per canvas pixel; row 0 is white/white (a blank cell with white background), row 1 black.
  const std::vector<std::uint8_t> pixels = {255, 255, 255, 255, 0, 0, 0, 0};
  ImageOverlay overlay;
  overlay.centre_line = false;
  const auto grid = render_half_blocks({2, 4, pixels}, 2, 2, overlay);
  ASSERT_EQ(grid.cols, 2);
  ASSERT_EQ(grid.rows, 2);
  EXPECT_EQ(grid.at(0, 0).glyph, U' ');
  EXPECT_EQ(grid.at(0, 0).bg, (Rgb{255, 255, 255}));
  EXPECT_EQ(grid.at(1, 1).bg, (Rgb{0, 0, 0}));
}

TEST(HalfBlock, DifferentPixelsUseTheUpperHalfBlock) {
  // 1x2 image: top 200, bottom 50 -> one cell, U+2580 with fg 200 and bg 50.
  const std::vector<std::uint8_t> pixels = {200, 50};
  ImageOverlay overlay;
  overlay.centre_line = false;
  const auto grid = render_half_blocks({1, 2, pixels}, 1, 1, overlay);
  ASSERT_EQ(grid.cells.size(), 1U);
  EXPECT_EQ(grid.at(0, 0).glyph, kUpperHalfBlock);
  EXPECT_EQ(grid.at(0, 0).fg, (Rgb{200, 200, 200}));
  EXPECT_EQ(grid.at(0, 0).bg, (Rgb{50, 50, 50}));
}

TEST(HalfBlock, ScalesByAreaAveragingKeepingAspect) {
  // 640x480 into 40x20 cells (40x40 canvas): scale min(40/640, 40/480) = 1/16 -> 40x30 pixels,
  // 15 rows. A uniform 100 image stays 100 everywhere.
  std::vector<std::uint8_t> pixels(640 * 480, 100);
  ImageOverlay overlay;
  overlay.centre_line = false;
  const auto grid = render_half_blocks({640, 480, pixels}, 40, 20, overlay);
  EXPECT_EQ(grid.cols, 40);
  EXPECT_EQ(grid.rows, 15);
  for (const auto& cell : grid.cells) EXPECT_EQ(cell.bg, (Rgb{100, 100, 100}));
}

TEST(HalfBlock, DrawsCentreLineTargetBoxAndTagOutline) {
  // 64x64 black image into 32x16 cells: scale 0.5, canvas 32x32. The centre line at image x 31.5
  // maps to canvas x (31.5 + 0.5) / 2 - 0.5 = 15.5 -> 16 (rounded half away from zero).
  std::vector<std::uint8_t> pixels(64 * 64, 0);
  ImageOverlay overlay;
  overlay.centre_line = true;
  overlay.target_centre_x_px = 31.5;
  overlay.target_centre_y_px = 31.5;
  overlay.target_size_px = 32;  // box from 15.5 to 47.5 image px -> canvas 7.5..23.5 -> 8..24
  overlay.tag_corners_px = std::array<PointPx, 4>{{{1.5, 1.5}, {9.5, 1.5}, {9.5, 9.5}, {1.5, 9.5}}};
  const auto grid = render_half_blocks({64, 64, pixels}, 32, 16, overlay);
  ASSERT_EQ(grid.cols, 32);
  ASSERT_EQ(grid.rows, 16);
  // Centre line pixels: canvas (16, y) for every y; row 1 (canvas rows 2, 3) at col 16 is purple.
  EXPECT_EQ(grid.at(16, 1).fg, overlay_colour::centre);
  EXPECT_EQ(grid.at(16, 1).bg, overlay_colour::centre);
  // Target box top edge at canvas y 8 (cell row 4, upper pixel), from x 8 to 24; col 10 is green.
  EXPECT_EQ(grid.at(10, 4).fg, overlay_colour::target);
  EXPECT_EQ(grid.at(10, 4).glyph, kUpperHalfBlock);
  EXPECT_EQ(grid.at(10, 4).bg, (Rgb{0, 0, 0}));
  // Tag outline: image (1.5..9.5) -> canvas 0.5..4.5 -> 1..5 (lround); top edge y 1: cell row 0,
  // lower pixel, col 3.
  EXPECT_EQ(grid.at(3, 0).bg, overlay_colour::tag);
  // Inside the tag (canvas 3, 3 = cell row 1 lower pixel) stays black.
  EXPECT_EQ(grid.at(3, 1).bg, (Rgb{0, 0, 0}));
}

TEST(HalfBlock, BadInputGivesAnEmptyGrid) {
  const std::vector<std::uint8_t> few = {1, 2, 3};
  EXPECT_TRUE(render_half_blocks({2, 2, few}, 10, 10, {}).cells.empty());  // 3 < 4 pixels
  EXPECT_TRUE(render_half_blocks({0, 2, few}, 10, 10, {}).cells.empty());
  const std::vector<std::uint8_t> ok(4, 0);
  EXPECT_TRUE(render_half_blocks({2, 2, ok}, 0, 10, {}).cells.empty());
}

TEST(PixelCanvas, LineClipsAndIgnoresNonFinite) {
  PixelCanvas canvas(4, 4);
  canvas.line({-100, 1}, {100, 1}, Rgb{1, 2, 3});
  for (int x = 0; x < 4; ++x) EXPECT_EQ(canvas.get(x, 1), (Rgb{1, 2, 3}));
  canvas.line({0, 0}, {1e300, 1e300}, Rgb{9, 9, 9});  // clamped end point: bounded, draws diagonal
  EXPECT_EQ(canvas.get(2, 2), (Rgb{9, 9, 9}));
  canvas.line({std::nan(""), 0}, {1, 1}, Rgb{7, 7, 7});
  EXPECT_EQ(canvas.get(0, 0), (Rgb{9, 9, 9}));
}

TEST(Xterm256, QuantisesCubeAndGrey) {
  EXPECT_EQ(xterm256_index({0, 0, 0}), 16);      // cube black (grey 8 is farther)
  EXPECT_EQ(xterm256_index({255, 0, 0}), 196);   // 16 + 36 * 5
  EXPECT_EQ(xterm256_index({0, 255, 0}), 46);    // 16 + 6 * 5
  EXPECT_EQ(xterm256_index({128, 128, 128}), 244);  // grey ramp: 8 + 10 * 12 = 128
  EXPECT_EQ(xterm256_index({255, 255, 255}), 231);  // cube white
}

TEST(Utf8, EncodesHalfBlocks) {
  std::vector<char> out;
  append_utf8(kUpperHalfBlock, out);
  append_utf8(kLowerHalfBlock, out);
  append_utf8(U'a', out);
  EXPECT_EQ(std::string(out.begin(), out.end()), "\xE2\x96\x80\xE2\x96\x84" "a");
}

}  // namespace
}  // namespace fogbot::console
