#include <gtest/gtest.h>

#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "console/core/session_channels.hpp"

namespace fogbot::console {
namespace {

TEST(SessionChannels, TheTableIsInEnumOrderWithUniqueTopics) {
  std::set<std::string> topics;
  for (std::size_t i = 0; i < kSessionChannels.size(); ++i) {
    EXPECT_EQ(channel_index(kSessionChannels[i]), i);
    EXPECT_TRUE(topics.insert(channel_spec(kSessionChannels[i]).topic).second) << channel_spec(kSessionChannels[i]).topic;
  }
  EXPECT_EQ(topics.size(), kSessionChannelCount);
}

TEST(SessionChannels, EverySchemaIsAnObjectSchemaTitledWithItsName) {
  for (const SessionChannel channel : kSessionChannels) {
    const auto schema = nlohmann::json::parse(channel_schema(channel));
    EXPECT_EQ(schema["type"], "object");
    EXPECT_EQ(schema["title"], channel_spec(channel).schema_name);
    EXPECT_FALSE(schema["properties"].empty()) << channel_spec(channel).topic;
  }
}

TEST(SessionChannels, TheFoxgloveChannelsUseFoxglovesSchemas) {
  EXPECT_STREQ(channel_spec(SessionChannel::camera).schema_name, "foxglove.CompressedImage");
  EXPECT_STREQ(channel_spec(SessionChannel::annotations).schema_name, "foxglove.ImageAnnotations");
  EXPECT_STREQ(channel_spec(SessionChannel::pose).schema_name, "foxglove.FrameTransform");
  EXPECT_STREQ(channel_spec(SessionChannel::log).schema_name, "foxglove.Log");
  const auto image = nlohmann::json::parse(channel_schema(SessionChannel::camera));
  EXPECT_EQ(image["properties"]["data"]["contentEncoding"], "base64");
}

TEST(SessionChannels, OnlyTheCameraIsAnImage) {
  for (const SessionChannel channel : kSessionChannels) {
    EXPECT_EQ(channel_spec(channel).image, channel == SessionChannel::camera) << channel_spec(channel).topic;
  }
}

}  // namespace
}  // namespace fogbot::console
