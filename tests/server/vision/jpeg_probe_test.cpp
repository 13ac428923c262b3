#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "server/vision/jpeg_probe.hpp"

namespace fogbot::server::vision {
namespace {

std::vector<uint8_t> jpeg_of(int width, int height, int channels) {
  cv::Mat image(height, width, channels == 1 ? CV_8UC1 : CV_8UC3, cv::Scalar::all(90));
  std::vector<uint8_t> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, 80});
  return bytes;
}

TEST(JpegProbe, ReadsDimensionsOfRealJpegs) {
  const auto grey = probe_jpeg(jpeg_of(640, 480, 1));
  ASSERT_TRUE(grey.has_value());
  EXPECT_EQ(grey->width_px, 640);
  EXPECT_EQ(grey->height_px, 480);
  EXPECT_EQ(grey->components, 1);
  const auto colour = probe_jpeg(jpeg_of(33, 17, 3));
  ASSERT_TRUE(colour.has_value());
  EXPECT_EQ(colour->width_px, 33);
  EXPECT_EQ(colour->height_px, 17);
  EXPECT_EQ(colour->components, 3);
}

TEST(JpegProbe, AcceptsTrailingZeroPadding) {
  auto bytes = jpeg_of(64, 48, 1);
  bytes.insert(bytes.end(), 7, 0x00);
  EXPECT_TRUE(probe_jpeg(bytes).has_value());
}

TEST(JpegProbe, RejectsTruncatedEmptyAndGarbage) {
  const auto bytes = jpeg_of(64, 48, 1);
  // Cut in half: no EOI at the end.
  EXPECT_FALSE(probe_jpeg(std::span(bytes).first(bytes.size() / 2)).has_value());
  EXPECT_FALSE(probe_jpeg({}).has_value());
  const std::vector<uint8_t> garbage(1000, 0xAB);
  EXPECT_FALSE(probe_jpeg(garbage).has_value());
  // SOI immediately followed by EOI: no frame header.
  const std::vector<uint8_t> soi_eoi{0xFF, 0xD8, 0xFF, 0xD9};
  EXPECT_FALSE(probe_jpeg(soi_eoi).has_value());
  // A segment length running past the end.
  const std::vector<uint8_t> long_segment{0xFF, 0xD8, 0xFF, 0xE0, 0x40, 0x00, 0x00, 0xFF, 0xD9};
  EXPECT_FALSE(probe_jpeg(long_segment).has_value());
  // Scan before frame: SOS with a valid length, then EOI.
  const std::vector<uint8_t> scan_first{0xFF, 0xD8, 0xFF, 0xDA, 0x00, 0x02, 0xFF, 0xD9};
  EXPECT_FALSE(probe_jpeg(scan_first).has_value());
}

TEST(JpegProbe, ReadsAHandMadeHeaderWithHugeDimensions) {
  // SOI, SOF0 (length 11: precision 8, height 0xFFFF, width 0xFFF0, 1 component + 3 bytes), EOI.
  const std::vector<uint8_t> bytes{0xFF, 0xD8, 0xFF, 0xC0, 0x00, 0x0B, 0x08, 0xFF, 0xFF, 0xFF, 0xF0,
                                   0x01, 0x01, 0x11, 0x00, 0xFF, 0xD9};
  const auto info = probe_jpeg(bytes);
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->height_px, 65535);
  EXPECT_EQ(info->width_px, 65520);
  // Zero width is refused.
  auto zero = bytes;
  zero[9] = 0;
  zero[10] = 0;
  EXPECT_FALSE(probe_jpeg(zero).has_value());
}

}  // namespace
}  // namespace fogbot::server::vision
