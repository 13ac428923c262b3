// The edge tells the server its camera after every registration, until acknowledged.
#include "edge_agent/camera_info_sender.hpp"

#include <iomanip>
#include <stdexcept>

#include <gtest/gtest.h>

namespace fogbot::edge {
namespace {

TEST(CameraInfoSender, SendsEveryPeriodAfterRegistrationUntilItsRevisionIsAcknowledged) {
  CameraInfoSender sender(camera::RobotCamera{}, 250'000);
  EXPECT_FALSE(sender.due(0));  // not registered yet: nothing
  sender.on_registered(1'000'000);
  ASSERT_TRUE(sender.due(1'000'000));
  EXPECT_FALSE(sender.due(1'249'999));  // one period: 250 ms
  ASSERT_TRUE(sender.due(1'250'000));
  EXPECT_FALSE(sender.on_ack(protocol::CameraInfoAck{sender.info().revision + 1}));  // another revision
  EXPECT_TRUE(sender.due(1'500'000));
  EXPECT_TRUE(sender.on_ack(protocol::CameraInfoAck{sender.info().revision}));
  EXPECT_TRUE(sender.acknowledged());
  EXPECT_FALSE(sender.due(9'000'000));
  EXPECT_EQ(sender.sent(), 3u);
  // A new registration (the link came back, another relay node): again until acknowledged.
  sender.on_registered(10'000'000);
  EXPECT_FALSE(sender.acknowledged());
  EXPECT_TRUE(sender.due(10'000'000));
}

TEST(CameraInfoSender, TheRevisionFollowsTheContentsAndABadCameraIsRefused) {
  camera::RobotCamera a;
  camera::RobotCamera b = a;
  b.model.k1 = -0.1;
  EXPECT_EQ(camera_revision(a), camera_revision(camera::RobotCamera{}));
  EXPECT_NE(camera_revision(a), camera_revision(b));
  b.pickup.box_tag_id = 3;
  EXPECT_NE(camera_revision(a), camera_revision(b));
  camera::RobotCamera bad;
  bad.model.fx_px = 0;
  EXPECT_THROW(CameraInfoSender{bad}, std::invalid_argument);
  EXPECT_THROW(CameraInfoSender(camera::RobotCamera{}, 0), std::invalid_argument);
  // What is sent is what the wire carries (binary32): 0.16 becomes 0.1599999964...
  const CameraInfoSender sender{camera::RobotCamera{}};
  EXPECT_EQ(sender.info().camera.pickup.tag_size_m, static_cast<double>(0.16F)) << std::setprecision(17) << sender.info().camera.pickup.tag_size_m;
}

}  // namespace
}  // namespace fogbot::edge
