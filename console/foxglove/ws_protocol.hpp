#pragma once
// The Foxglove WebSocket protocol (foxglove/ws-protocol, docs/spec.md: subprotocol
// foxglove.websocket.v1, which newer Foxglove bridges offer as foxglove.sdk.v1) as values: the
// server's JSON messages, the binary Message Data header, and the client's messages parsed into
// typed requests. A client's bad message is a value (BadClientMessage), never an exception. Pure:
// no sockets.
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace fogbot::console {

inline constexpr std::string_view kFoxgloveSubprotocol = "foxglove.websocket.v1";
inline constexpr std::string_view kFoxgloveSdkSubprotocol = "foxglove.sdk.v1";

/// The subprotocol to answer a client's Sec-WebSocket-Protocol header with (a comma-separated list,
/// in the client's order of preference): the first of ours it offers; nullopt when it offers none.
std::optional<std::string_view> choose_subprotocol(std::string_view offered);

/// One server channel as Advertise lists it.
struct AdvertisedChannel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;
  std::string schema_name;
  std::string schema;
  std::string schema_encoding;
};

struct ServerInfo {
  std::string name;
  std::vector<std::string> capabilities;         // "clientPublish" when clients may publish
  std::vector<std::string> supported_encodings;  // the encodings clients may publish in
  std::map<std::string, std::string> metadata;
  std::string session_id;
};

/// Status levels of the protocol's Status message.
enum class StatusLevel : std::uint8_t { info = 0, warning = 1, error = 2 };

std::string server_info_text(const ServerInfo& info);
std::string advertise_text(std::span<const AdvertisedChannel> channels);
std::string status_text(StatusLevel level, std::string_view message);

/// The binary Message Data header: opcode 0x01, u32 subscription id, u64 timestamp in ns, both
/// little-endian; the payload follows it.
inline constexpr std::size_t kMessageDataHeaderBytes = 13;
using MessageDataHeader = std::array<std::uint8_t, kMessageDataHeaderBytes>;
MessageDataHeader message_data_header(std::uint32_t subscription_id, std::uint64_t time_ns);

struct Subscription {
  std::uint32_t id = 0;
  std::uint32_t channel_id = 0;
};
struct SubscribeRequest {
  std::vector<Subscription> subscriptions;
};
struct UnsubscribeRequest {
  std::vector<std::uint32_t> subscription_ids;
};
/// A channel a client advertises to publish on (with the clientPublish capability).
struct ClientChannel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;
  std::string schema_name;
};
struct ClientAdvertise {
  std::vector<ClientChannel> channels;
};
struct ClientUnadvertise {
  std::vector<std::uint32_t> channel_ids;
};
/// An operation of the protocol this server does not offer (parameters, services, ...).
struct UnsupportedOp {
  std::string op;
};
/// Client Message Data: what a client publishes on one of its channels. payload views the input.
struct ClientMessageData {
  std::uint32_t channel_id = 0;
  std::span<const std::uint8_t> payload;
};
struct BadClientMessage {
  std::string reason;
};

using ClientText =
    std::variant<SubscribeRequest, UnsubscribeRequest, ClientAdvertise, ClientUnadvertise, UnsupportedOp, BadClientMessage>;
using ClientBinary = std::variant<ClientMessageData, BadClientMessage>;

/// A client's text message. More than max_items entries in one request is a bad message (a bound
/// on what one message can make the server hold).
ClientText parse_client_text(std::string_view text, std::size_t max_items);
/// A client's binary message (only Client Message Data, opcode 0x01, is accepted).
ClientBinary parse_client_binary(std::span<const std::uint8_t> bytes);

}  // namespace fogbot::console
