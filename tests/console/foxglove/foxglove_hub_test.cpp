#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "console/foxglove/foxglove_hub.hpp"

namespace fogbot::console {
namespace {

// Channel ids are the table's order + 1: command 1, telemetry 2, ..., camera 8, annotations 9.
constexpr std::uint32_t kTelemetry = 2;
constexpr std::uint32_t kCamera = 8;

FoxgloveHubConfig config(bool publish = false) {
  FoxgloveHubConfig c;
  c.metadata = {{"robot", "1001"}};
  c.session_id = "7";
  if (publish) c.publish_schemas = {"geometry_msgs/Twist"};
  c.max_clients = 2;
  c.queue.max_frames = 8;
  c.queue.max_bytes = 64 * 1024;
  c.stall_timeout_us = 1'000'000;
  return c;
}

// Everything queued for a client, written at once.
std::vector<OutgoingFrame> drain(FoxgloveHub& hub, FoxgloveClientId id, std::int64_t now_us = 0) {
  std::vector<OutgoingFrame> frames;
  while (auto frame = hub.begin_write(id, now_us)) {
    frames.push_back(*frame);
    hub.end_write(id);
  }
  return frames;
}

nlohmann::json text_of(const OutgoingFrame& frame) { return nlohmann::json::parse(*frame.payload); }

std::shared_ptr<const std::string> payload(const char* text) { return std::make_shared<const std::string>(text); }

TEST(FoxgloveHub, ANewClientGetsServerInfoThenEveryChannel) {
  FoxgloveHub hub(config());
  const auto id = hub.connect();
  ASSERT_TRUE(id);
  const auto frames = drain(hub, *id);
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_TRUE(frames[0].text);
  const auto info = text_of(frames[0]);
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["metadata"]["robot"], "1001");
  EXPECT_TRUE(info["capabilities"].empty());  // no clientPublish without publish schemas
  const auto advertise = text_of(frames[1]);
  EXPECT_EQ(advertise["op"], "advertise");
  ASSERT_EQ(advertise["channels"].size(), kSessionChannelCount);
  for (std::size_t i = 0; i < kSessionChannelCount; ++i) {
    const auto& channel = advertise["channels"][i];
    EXPECT_EQ(channel["id"], i + 1);
    EXPECT_EQ(channel["topic"], channel_spec(kSessionChannels[i]).topic);
    EXPECT_EQ(channel["schemaName"], channel_spec(kSessionChannels[i]).schema_name);
    EXPECT_EQ(channel["schema"], channel_schema(kSessionChannels[i]));
    EXPECT_EQ(channel["encoding"], "json");
  }
}

TEST(FoxgloveHub, PublishesOnlyToSubscribersWithTheirSubscriptionIds) {
  FoxgloveHub hub(config());
  const auto a = *hub.connect();
  const auto b = *hub.connect();
  drain(hub, a);
  drain(hub, b);
  EXPECT_FALSE(hub.subscribed(SessionChannel::telemetry));
  hub.on_text(a, R"({"op":"subscribe","subscriptions":[{"id":40,"channelId":2}]})");
  EXPECT_TRUE(hub.subscribed(SessionChannel::telemetry));
  EXPECT_FALSE(hub.subscribed(SessionChannel::camera));
  hub.publish(SessionChannel::telemetry, 0x0102030405060708ULL, payload("{\"v\":1}"));
  hub.publish(SessionChannel::camera, 1, payload("{}"));  // nobody subscribed: nothing queued
  const auto to_a = drain(hub, a);
  ASSERT_EQ(to_a.size(), 1U);
  EXPECT_FALSE(to_a[0].text);
  EXPECT_EQ(to_a[0].header, message_data_header(40, 0x0102030405060708ULL));
  EXPECT_EQ(*to_a[0].payload, "{\"v\":1}");
  EXPECT_TRUE(drain(hub, b).empty());
  // Unsubscribed: nothing more, and nobody is subscribed any more.
  hub.on_text(a, R"({"op":"unsubscribe","subscriptionIds":[40]})");
  EXPECT_FALSE(hub.subscribed(SessionChannel::telemetry));
  hub.publish(SessionChannel::telemetry, 2, payload("{}"));
  EXPECT_TRUE(drain(hub, a).empty());
  EXPECT_EQ(hub.counters().messages_published, 1U);
}

TEST(FoxgloveHub, BadSubscriptionsAreAnsweredWithAStatusAndCounted) {
  FoxgloveHub hub(config());
  const auto id = *hub.connect();
  drain(hub, id);
  hub.on_text(id, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99}]})");  // no channel 99
  hub.on_text(id, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2},{"id":1,"channelId":3}]})");
  hub.on_text(id, R"({"op":"subscribe","subscriptions":[{"id":2,"channelId":2}]})");  // channel 2 again
  hub.on_text(id, "not json");
  hub.on_text(id, R"({"op":"getParameters"})");
  const auto frames = drain(hub, id);
  ASSERT_EQ(frames.size(), 5U);
  for (const auto& f : frames) EXPECT_EQ(text_of(f)["op"], "status");
  EXPECT_EQ(text_of(frames[0])["message"], "no channel 99");
  EXPECT_EQ(text_of(frames[1])["message"], "subscription id 1 is in use");
  EXPECT_EQ(text_of(frames[2])["message"], "channel 2 is already subscribed");
  EXPECT_EQ(text_of(frames[4])["message"], "operation getParameters is not supported");
  EXPECT_EQ(hub.counters().bad_requests, 5U);
  // The one good subscription of the second request stands.
  EXPECT_TRUE(hub.subscribed(SessionChannel::telemetry));
}

TEST(FoxgloveHub, RefusesClientsBeyondItsLimit) {
  FoxgloveHub hub(config());
  EXPECT_TRUE(hub.connect());
  const auto second = hub.connect();
  EXPECT_TRUE(second);
  EXPECT_FALSE(hub.connect());
  EXPECT_EQ(hub.counters().clients_refused, 1U);
  hub.disconnect(*second);
  EXPECT_TRUE(hub.connect());
  EXPECT_EQ(hub.clients(), 2U);
}

TEST(FoxgloveHub, AClientThatStopsReadingLosesImagesFirstThenIsNamedStalled) {
  FoxgloveHub hub(config());
  const auto slow = *hub.connect();
  const auto fast = *hub.connect();
  drain(hub, slow);
  drain(hub, fast);
  const std::string subscribe = R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2},{"id":2,"channelId":8}]})";
  hub.on_text(slow, subscribe);
  hub.on_text(fast, subscribe);
  // The slow client's write begins at 0 and never ends. 8 frames at most: one being written, then
  // 10 rounds of telemetry + image. Max 2 images queued: each later image drops the oldest, and
  // once the queue is full the images go before any telemetry.
  hub.publish(SessionChannel::telemetry, 0, payload("{}"));
  ASSERT_TRUE(hub.begin_write(slow, 0));
  for (int i = 0; i < 10; ++i) {
    hub.publish(SessionChannel::telemetry, 0, payload("{}"));
    hub.publish(SessionChannel::camera, 0, payload("{\"data\":\"\"}"));
    EXPECT_EQ(drain(hub, fast, 0).size(), i == 0 ? 3U : 2U);  // the fast client reads it all
  }
  EXPECT_GE(hub.images_dropped(), 8U);
  // 1 being written + 10 telemetry > 8 frames: telemetry was dropped too, but only once no image
  // was left to drop.
  EXPECT_GT(hub.telemetry_dropped(), 0U);
  // At 1 s the write has been under way for exactly the time-out: not yet stalled; just after, it is.
  EXPECT_TRUE(hub.stalled(1'000'000).empty());
  const auto stalled = hub.stalled(1'000'001);
  ASSERT_EQ(stalled.size(), 1U);
  EXPECT_EQ(stalled[0], slow);
  EXPECT_EQ(hub.counters().clients_stalled, 1U);
  hub.stalled(1'000'002);
  EXPECT_EQ(hub.counters().clients_stalled, 1U);  // counted once
  // Its drops stay in the totals after it goes.
  const std::uint64_t images = hub.images_dropped();
  hub.disconnect(slow);
  EXPECT_EQ(hub.images_dropped(), images);
  EXPECT_TRUE(hub.stalled(2'000'000).empty());
}

TEST(FoxgloveHub, WithoutPublishSchemasAClientMayNotAdvertise) {
  FoxgloveHub hub(config(false));
  const auto id = *hub.connect();
  drain(hub, id);
  hub.on_text(id, R"({"op":"advertise","channels":[{"id":1,"topic":"/cmd_vel","encoding":"json","schemaName":"geometry_msgs/Twist"}]})");
  const std::vector<std::uint8_t> message = {0x01, 1, 0, 0, 0, '{', '}'};
  EXPECT_FALSE(hub.on_binary(id, message));
  const auto frames = drain(hub, id);
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_NE(text_of(frames[0])["message"].get<std::string>().find("--foxglove-teleop"), std::string::npos);
  EXPECT_EQ(text_of(frames[1])["message"], "client channel 1 was not advertised");
}

TEST(FoxgloveHub, TakesPublishesOnAnAdvertisedChannelOfAnAcceptedSchema) {
  FoxgloveHub hub(config(true));
  const auto id = *hub.connect();
  const auto info = text_of(drain(hub, id)[0]);
  EXPECT_EQ(info["capabilities"][0], "clientPublish");
  EXPECT_EQ(info["supportedEncodings"][0], "json");
  hub.on_text(id, R"({"op":"advertise","channels":[
      {"id":1,"topic":"/cmd_vel","encoding":"json","schemaName":"geometry_msgs/Twist"},
      {"id":2,"topic":"/other","encoding":"json","schemaName":"std_msgs/String"},
      {"id":3,"topic":"/cmd_vel_cdr","encoding":"cdr","schemaName":"geometry_msgs/Twist"}]})");
  EXPECT_EQ(drain(hub, id).size(), 2U);  // two refusals: the schema, the encoding
  const std::vector<std::uint8_t> twist = {0x01, 1, 0, 0, 0, '{', '}'};
  const auto published = hub.on_binary(id, twist);
  ASSERT_TRUE(published);
  EXPECT_EQ(published->topic, "/cmd_vel");
  EXPECT_EQ(published->schema_name, "geometry_msgs/Twist");
  EXPECT_EQ(published->payload.size(), 2U);
  EXPECT_EQ(hub.counters().publishes_received, 1U);
  const std::vector<std::uint8_t> other = {0x01, 2, 0, 0, 0, '{', '}'};
  EXPECT_FALSE(hub.on_binary(id, other));
  // Unadvertised: no longer taken.
  hub.on_text(id, R"({"op":"unadvertise","channelIds":[1]})");
  EXPECT_FALSE(hub.on_binary(id, twist));
}

TEST(FoxgloveHub, UnknownClientsAreIgnored) {
  FoxgloveHub hub(config());
  hub.on_text(99, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2}]})");
  EXPECT_FALSE(hub.subscribed(SessionChannel::telemetry));
  EXPECT_FALSE(hub.begin_write(99, 0));
  hub.end_write(99);
  hub.disconnect(99);
  EXPECT_EQ(hub.clients(), 0U);
}

TEST(FoxgloveHub, RefusesABadConfiguration) {
  FoxgloveHubConfig c = config();
  c.max_clients = 0;
  EXPECT_THROW(FoxgloveHub{c}, std::invalid_argument);
  c = config();
  c.max_subscriptions = 3;  // fewer than the channels
  EXPECT_THROW(FoxgloveHub{c}, std::invalid_argument);
  c = config();
  c.stall_timeout_us = 0;
  EXPECT_THROW(FoxgloveHub{c}, std::invalid_argument);
  c = config();
  c.queue.max_images = 0;
  EXPECT_THROW(FoxgloveHub{c}, std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::console
