#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "console/foxglove/client_queue.hpp"

namespace fogbot::console {
namespace {

// Binary frames carry a 13-byte header: a frame with a 987-byte payload is 1000 bytes.
OutgoingFrame frame(FrameLane lane, std::size_t payload_bytes = 987, char fill = 'x') {
  return OutgoingFrame{lane, false, {}, std::make_shared<const std::string>(payload_bytes, fill)};
}

ClientQueueConfig small() {
  ClientQueueConfig config;
  config.max_frames = 8;
  config.max_bytes = 64 * 1024;
  config.max_images = 2;
  return config;
}

TEST(ClientQueue, WritesInOrderOneAtATime) {
  ClientQueue queue(small());
  EXPECT_TRUE(queue.push(frame(FrameLane::telemetry, 987, 'a')));
  EXPECT_TRUE(queue.push(frame(FrameLane::telemetry, 987, 'b')));
  EXPECT_EQ(queue.bytes(), 2000U);
  const auto first = queue.begin_write(10);
  ASSERT_TRUE(first);
  EXPECT_EQ((*first->payload)[0], 'a');
  EXPECT_TRUE(queue.writing());
  EXPECT_EQ(queue.write_started_us(), 10);
  EXPECT_FALSE(queue.begin_write(11));  // one write at a time
  queue.end_write();
  EXPECT_EQ(queue.written(), 1U);
  const auto second = queue.begin_write(12);
  ASSERT_TRUE(second);
  EXPECT_EQ((*second->payload)[0], 'b');
  queue.end_write();
  EXPECT_FALSE(queue.begin_write(13));
  EXPECT_EQ(queue.bytes(), 0U);
}

TEST(ClientQueue, ANewerImageReplacesTheOldestBeyondMaxImages) {
  ClientQueue queue(small());
  queue.push(frame(FrameLane::image, 987, '1'));
  queue.push(frame(FrameLane::image, 987, '2'));
  queue.push(frame(FrameLane::image, 987, '3'));  // the third: image 1 goes
  EXPECT_EQ(queue.images_dropped(), 1U);
  EXPECT_EQ(queue.frames(), 2U);
  EXPECT_EQ((*queue.begin_write(0)->payload)[0], '2');
}

TEST(ClientQueue, ImagesAreDroppedBeforeTelemetry) {
  ClientQueueConfig config = small();
  config.max_images = 3;
  ClientQueue queue(config);
  // 8 frames at most: 3 images and 5 telemetry fill it; 3 more telemetry frames push out the
  // 3 images (oldest first), then one more pushes out the oldest telemetry.
  for (int i = 0; i < 3; ++i) queue.push(frame(FrameLane::image));
  for (int i = 0; i < 5; ++i) queue.push(frame(FrameLane::telemetry, 987, static_cast<char>('a' + i)));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(queue.push(frame(FrameLane::telemetry)));
  EXPECT_EQ(queue.images_dropped(), 3U);
  EXPECT_EQ(queue.telemetry_dropped(), 0U);
  EXPECT_TRUE(queue.push(frame(FrameLane::telemetry)));
  EXPECT_EQ(queue.telemetry_dropped(), 1U);
  EXPECT_EQ(queue.frames(), 8U);
  EXPECT_EQ((*queue.begin_write(0)->payload)[0], 'b');  // 'a' was the oldest telemetry
}

TEST(ClientQueue, AnImageIntoAQueueFullOfTelemetryIsItselfDropped) {
  ClientQueue queue(small());
  for (int i = 0; i < 8; ++i) queue.push(frame(FrameLane::telemetry));
  EXPECT_FALSE(queue.push(frame(FrameLane::image)));
  EXPECT_EQ(queue.images_dropped(), 1U);
  EXPECT_EQ(queue.telemetry_dropped(), 0U);
  EXPECT_EQ(queue.frames(), 8U);
}

TEST(ClientQueue, TheByteBoundCountsToo) {
  ClientQueue queue(small());
  // 64 KiB = 65536 bytes: two 30000-byte telemetry frames fit (60000), a third does not, so the
  // oldest goes.
  queue.push(frame(FrameLane::telemetry, 29'987));
  queue.push(frame(FrameLane::telemetry, 29'987));
  EXPECT_TRUE(queue.push(frame(FrameLane::telemetry, 29'987)));
  EXPECT_EQ(queue.telemetry_dropped(), 1U);
  EXPECT_EQ(queue.bytes(), 60'000U);
}

TEST(ClientQueue, TheFrameBeingWrittenIsNeverDropped) {
  ClientQueue queue(small());
  queue.push(frame(FrameLane::image, 987, 'w'));
  const auto writing = queue.begin_write(0);
  ASSERT_TRUE(writing);
  EXPECT_EQ((*writing->payload)[0], 'w');
  // Two more images are allowed besides the one on its way; the fourth drops the oldest queued one.
  queue.push(frame(FrameLane::image, 987, '1'));
  queue.push(frame(FrameLane::image, 987, '2'));
  queue.push(frame(FrameLane::image, 987, '3'));
  EXPECT_EQ(queue.images_dropped(), 1U);
  EXPECT_FALSE(queue.begin_write(0));  // the write of 'w' is still under way
  EXPECT_EQ(queue.frames(), 3U);       // 'w', '2' and '3'
  queue.end_write();
  EXPECT_EQ((*queue.begin_write(1)->payload)[0], '2');
}

TEST(ClientQueue, ControlFramesAreNeverDropped) {
  ClientQueue queue(small());
  for (int i = 0; i < 8; ++i) queue.push(frame(FrameLane::telemetry));
  EXPECT_TRUE(queue.push(OutgoingFrame{FrameLane::control, true, {}, std::make_shared<const std::string>("{}")}));
  // It goes in over the bound (a connection has two, queued before anything else) and takes
  // nothing out.
  EXPECT_EQ(queue.telemetry_dropped(), 0U);
  EXPECT_EQ(queue.frames(), 9U);
}

TEST(ClientQueue, TextFramesHaveNoHeader) {
  const OutgoingFrame text{FrameLane::control, true, {}, std::make_shared<const std::string>("abc")};
  EXPECT_EQ(text.bytes(), 3U);
  EXPECT_EQ(frame(FrameLane::telemetry, 3).bytes(), 16U);  // 13 + 3
}

TEST(ClientQueue, RefusesABadConfiguration) {
  ClientQueueConfig config = small();
  config.max_frames = 2;
  EXPECT_THROW(ClientQueue{config}, std::invalid_argument);
  config = small();
  config.max_bytes = 1000;
  EXPECT_THROW(ClientQueue{config}, std::invalid_argument);
  config = small();
  config.max_images = 0;
  EXPECT_THROW(ClientQueue{config}, std::invalid_argument);
  config = small();
  config.max_images = 8;
  EXPECT_THROW(ClientQueue{config}, std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::console
