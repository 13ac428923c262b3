#include <gtest/gtest.h>

#include <vector>

#include <nlohmann/json.hpp>

#include "console/foxglove/ws_protocol.hpp"

namespace fogbot::console {
namespace {

TEST(Subprotocol, TakesTheFirstOfOursTheClientOffers) {
  EXPECT_EQ(choose_subprotocol("foxglove.websocket.v1"), kFoxgloveSubprotocol);
  EXPECT_EQ(choose_subprotocol("foxglove.sdk.v1"), kFoxgloveSdkSubprotocol);
  EXPECT_EQ(choose_subprotocol("chat, foxglove.sdk.v1 , foxglove.websocket.v1"), kFoxgloveSdkSubprotocol);
  EXPECT_EQ(choose_subprotocol(" foxglove.websocket.v1,foxglove.sdk.v1"), kFoxgloveSubprotocol);
  EXPECT_FALSE(choose_subprotocol(""));
  EXPECT_FALSE(choose_subprotocol("chat, foxglove.websocket.v2"));
  EXPECT_FALSE(choose_subprotocol("foxglove.websocket.v1x"));
}

TEST(ServerMessages, ServerInfoAdvertiseAndStatusAreTheSpecsJson) {
  ServerInfo info{"fogbot-console", {"clientPublish"}, {"json"}, {{"robot", "1001"}}, "42"};
  const auto j = nlohmann::json::parse(server_info_text(info));
  EXPECT_EQ(j["op"], "serverInfo");
  EXPECT_EQ(j["capabilities"][0], "clientPublish");
  EXPECT_EQ(j["supportedEncodings"][0], "json");
  EXPECT_EQ(j["metadata"]["robot"], "1001");
  EXPECT_EQ(j["sessionId"], "42");
  // No client publishing: no supportedEncodings (the spec sets it only then).
  EXPECT_FALSE(nlohmann::json::parse(server_info_text(ServerInfo{"x", {}, {}, {}, "1"})).contains("supportedEncodings"));

  const std::vector<AdvertisedChannel> channels = {{3, "/robot/camera", "json", "foxglove.CompressedImage", "{}", "jsonschema"}};
  const auto a = nlohmann::json::parse(advertise_text(channels));
  EXPECT_EQ(a["op"], "advertise");
  ASSERT_EQ(a["channels"].size(), 1U);
  EXPECT_EQ(a["channels"][0]["id"], 3);
  EXPECT_EQ(a["channels"][0]["topic"], "/robot/camera");
  EXPECT_EQ(a["channels"][0]["schemaName"], "foxglove.CompressedImage");
  EXPECT_EQ(a["channels"][0]["schemaEncoding"], "jsonschema");

  const auto s = nlohmann::json::parse(status_text(StatusLevel::error, "no channel 99"));
  EXPECT_EQ(s["op"], "status");
  EXPECT_EQ(s["level"], 2);
  EXPECT_EQ(s["message"], "no channel 99");
}

TEST(MessageDataHeader, IsOpcodeThenLittleEndianIdAndTime) {
  const MessageDataHeader h = message_data_header(0x01020304U, 0x1112131415161718ULL);
  const MessageDataHeader expected = {0x01, 0x04, 0x03, 0x02, 0x01, 0x18, 0x17, 0x16, 0x15, 0x14, 0x13, 0x12, 0x11};
  EXPECT_EQ(h, expected);
}

TEST(ClientText, ParsesSubscribeAndUnsubscribe) {
  const auto sub = parse_client_text(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":7,"channelId":1}]})", 16);
  const auto* request = std::get_if<SubscribeRequest>(&sub);
  ASSERT_TRUE(request);
  ASSERT_EQ(request->subscriptions.size(), 2U);
  EXPECT_EQ(request->subscriptions[1].id, 7U);
  EXPECT_EQ(request->subscriptions[1].channel_id, 1U);
  const auto unsub = parse_client_text(R"({"op":"unsubscribe","subscriptionIds":[0,7]})", 16);
  const auto* ids = std::get_if<UnsubscribeRequest>(&unsub);
  ASSERT_TRUE(ids);
  EXPECT_EQ(ids->subscription_ids, (std::vector<std::uint32_t>{0, 7}));
}

TEST(ClientText, ParsesAClientAdvertiseAndUnadvertise) {
  const auto adv = parse_client_text(
      R"({"op":"advertise","channels":[{"id":1,"topic":"/cmd_vel","encoding":"json","schemaName":"geometry_msgs/Twist"}]})", 16);
  const auto* request = std::get_if<ClientAdvertise>(&adv);
  ASSERT_TRUE(request);
  ASSERT_EQ(request->channels.size(), 1U);
  EXPECT_EQ(request->channels[0].topic, "/cmd_vel");
  EXPECT_EQ(request->channels[0].schema_name, "geometry_msgs/Twist");
  const auto unadv = parse_client_text(R"({"op":"unadvertise","channelIds":[1]})", 16);
  ASSERT_TRUE(std::get_if<ClientUnadvertise>(&unadv));
}

TEST(ClientText, BadMessagesAreValuesWithAReason) {
  const auto reason = [](std::string_view text) {
    const auto parsed = parse_client_text(text, 2);
    const auto* bad = std::get_if<BadClientMessage>(&parsed);
    return bad ? bad->reason : std::string("(accepted)");
  };
  EXPECT_EQ(reason("{"), "not a JSON object");
  EXPECT_EQ(reason("[]"), "not a JSON object");
  EXPECT_EQ(reason(R"({"subscriptions":[]})"), "no 'op'");
  EXPECT_EQ(reason(R"({"op":"subscribe"})"), "'subscriptions' must be an array");
  EXPECT_EQ(reason(R"({"op":"subscribe","subscriptions":[1]})"), "a subscription must be an object");
  EXPECT_EQ(reason(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})"),
            "a subscription needs unsigned 32-bit 'id' and 'channelId'");
  EXPECT_EQ(reason(R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})"),
            "a subscription needs unsigned 32-bit 'id' and 'channelId'");
  // Three entries against a bound of two.
  EXPECT_EQ(reason(R"({"op":"unsubscribe","subscriptionIds":[1,2,3]})"), "'subscriptionIds' holds more than 2 entries");
  EXPECT_EQ(reason(R"({"op":"unsubscribe","subscriptionIds":["a"]})"), "'subscriptionIds' must hold unsigned 32-bit ids");
  EXPECT_EQ(reason(R"({"op":"advertise","channels":[{"id":1,"topic":"/x"}]})"),
            "a channel needs 'id', 'topic', 'encoding' and 'schemaName'");
  const auto other = parse_client_text(R"({"op":"getParameters","parameterNames":[]})", 2);
  const auto* unsupported = std::get_if<UnsupportedOp>(&other);
  ASSERT_TRUE(unsupported);
  EXPECT_EQ(unsupported->op, "getParameters");
}

TEST(ClientBinary, ParsesClientMessageData) {
  const std::vector<std::uint8_t> bytes = {0x01, 0x05, 0x00, 0x00, 0x00, '{', '}'};
  const auto parsed = parse_client_binary(bytes);
  const auto* data = std::get_if<ClientMessageData>(&parsed);
  ASSERT_TRUE(data);
  EXPECT_EQ(data->channel_id, 5U);
  ASSERT_EQ(data->payload.size(), 2U);
  EXPECT_EQ(data->payload[0], '{');
}

TEST(ClientBinary, RejectsOtherOpcodesAndShortMessages) {
  const std::vector<std::uint8_t> empty;
  const std::vector<std::uint8_t> service_call = {0x02, 0, 0, 0, 0};
  const std::vector<std::uint8_t> short_header = {0x01, 0x05, 0x00};
  EXPECT_TRUE(std::holds_alternative<BadClientMessage>(parse_client_binary(empty)));
  EXPECT_TRUE(std::holds_alternative<BadClientMessage>(parse_client_binary(service_call)));
  EXPECT_TRUE(std::holds_alternative<BadClientMessage>(parse_client_binary(short_header)));
}

}  // namespace
}  // namespace fogbot::console
