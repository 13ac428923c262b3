#include "console/foxglove/ws_protocol.hpp"

#include <limits>

#include <nlohmann/json.hpp>

namespace fogbot::console {
namespace {

using nlohmann::json;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::optional<std::uint32_t> u32_field(const json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number_unsigned()) return std::nullopt;
  const auto value = it->get<std::uint64_t>();
  if (value > std::numeric_limits<std::uint32_t>::max()) return std::nullopt;
  return static_cast<std::uint32_t>(value);
}

std::optional<std::string> string_field(const json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_string()) return std::nullopt;
  return it->get<std::string>();
}

// The array `key` of object, at most max_items long; nullptr otherwise, with the reason.
const json* bounded_array(const json& object, const char* key, std::size_t max_items, std::string& reason) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_array()) {
    reason = std::string("'") + key + "' must be an array";
    return nullptr;
  }
  if (it->size() > max_items) {
    reason = std::string("'") + key + "' holds more than " + std::to_string(max_items) + " entries";
    return nullptr;
  }
  return &*it;
}

ClientText ids_request(const json& message, const char* key, std::size_t max_items, bool unsubscribe) {
  std::string reason;
  const json* ids = bounded_array(message, key, max_items, reason);
  if (!ids) return BadClientMessage{reason};
  std::vector<std::uint32_t> out;
  for (const json& id : *ids) {
    if (!id.is_number_unsigned() || id.get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max()) {
      return BadClientMessage{std::string("'") + key + "' must hold unsigned 32-bit ids"};
    }
    out.push_back(static_cast<std::uint32_t>(id.get<std::uint64_t>()));
  }
  if (unsubscribe) return UnsubscribeRequest{std::move(out)};
  return ClientUnadvertise{std::move(out)};
}

}  // namespace

std::optional<std::string_view> choose_subprotocol(std::string_view offered) {
  while (!offered.empty()) {
    const auto comma = offered.find(',');
    const std::string_view one = trim(offered.substr(0, comma));
    if (one == kFoxgloveSubprotocol) return kFoxgloveSubprotocol;
    if (one == kFoxgloveSdkSubprotocol) return kFoxgloveSdkSubprotocol;
    if (comma == std::string_view::npos) break;
    offered.remove_prefix(comma + 1);
  }
  return std::nullopt;
}

std::string server_info_text(const ServerInfo& info) {
  json j = {{"op", "serverInfo"},
            {"name", info.name},
            {"capabilities", info.capabilities},
            {"metadata", info.metadata},
            {"sessionId", info.session_id}};
  if (!info.supported_encodings.empty()) j["supportedEncodings"] = info.supported_encodings;
  return j.dump();
}

std::string advertise_text(std::span<const AdvertisedChannel> channels) {
  json list = json::array();
  for (const AdvertisedChannel& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  }
  return json{{"op", "advertise"}, {"channels", std::move(list)}}.dump();
}

std::string status_text(StatusLevel level, std::string_view message) {
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", std::string(message)}}.dump();
}

MessageDataHeader message_data_header(std::uint32_t subscription_id, std::uint64_t time_ns) {
  MessageDataHeader header{};
  header[0] = 0x01;
  for (std::size_t i = 0; i < 4; ++i) header[1 + i] = static_cast<std::uint8_t>(subscription_id >> (8 * i));
  for (std::size_t i = 0; i < 8; ++i) header[5 + i] = static_cast<std::uint8_t>(time_ns >> (8 * i));
  return header;
}

ClientText parse_client_text(std::string_view text, std::size_t max_items) {
  const json message = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (message.is_discarded() || !message.is_object()) return BadClientMessage{"not a JSON object"};
  const auto op = string_field(message, "op");
  if (!op) return BadClientMessage{"no 'op'"};
  std::string reason;
  if (*op == "subscribe") {
    const json* list = bounded_array(message, "subscriptions", max_items, reason);
    if (!list) return BadClientMessage{reason};
    SubscribeRequest request;
    for (const json& entry : *list) {
      if (!entry.is_object()) return BadClientMessage{"a subscription must be an object"};
      const auto id = u32_field(entry, "id");
      const auto channel = u32_field(entry, "channelId");
      if (!id || !channel) return BadClientMessage{"a subscription needs unsigned 32-bit 'id' and 'channelId'"};
      request.subscriptions.push_back({*id, *channel});
    }
    return request;
  }
  if (*op == "unsubscribe") return ids_request(message, "subscriptionIds", max_items, true);
  if (*op == "advertise") {
    const json* list = bounded_array(message, "channels", max_items, reason);
    if (!list) return BadClientMessage{reason};
    ClientAdvertise request;
    for (const json& entry : *list) {
      if (!entry.is_object()) return BadClientMessage{"a channel must be an object"};
      const auto id = u32_field(entry, "id");
      auto topic = string_field(entry, "topic");
      auto encoding = string_field(entry, "encoding");
      auto schema_name = string_field(entry, "schemaName");
      if (!id || !topic || !encoding || !schema_name) {
        return BadClientMessage{"a channel needs 'id', 'topic', 'encoding' and 'schemaName'"};
      }
      request.channels.push_back({*id, std::move(*topic), std::move(*encoding), std::move(*schema_name)});
    }
    return request;
  }
  if (*op == "unadvertise") return ids_request(message, "channelIds", max_items, false);
  return UnsupportedOp{*op};
}

ClientBinary parse_client_binary(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return BadClientMessage{"empty binary message"};
  if (bytes[0] != 0x01) return BadClientMessage{"unsupported binary opcode " + std::to_string(bytes[0])};
  if (bytes.size() < 5) return BadClientMessage{"client message data shorter than its header"};
  std::uint32_t channel = 0;
  for (std::size_t i = 0; i < 4; ++i) channel |= static_cast<std::uint32_t>(bytes[1 + i]) << (8 * i);
  return ClientMessageData{channel, bytes.subspan(5)};
}

}  // namespace fogbot::console
