#include "console/foxglove/foxglove_hub.hpp"

#include <algorithm>
#include <stdexcept>

namespace fogbot::console {
namespace {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

std::vector<AdvertisedChannel> session_channels_advertised() {
  std::vector<AdvertisedChannel> channels;
  for (const SessionChannel channel : kSessionChannels) {
    const ChannelSpec& spec = channel_spec(channel);
    channels.push_back({FoxgloveHub::channel_id(channel), spec.topic, kChannelMessageEncoding, spec.schema_name,
                        channel_schema(channel), kChannelSchemaEncoding});
  }
  return channels;
}

}  // namespace

void FoxgloveHubConfig::validate() const {
  if (max_clients < 1) throw std::invalid_argument("FoxgloveHubConfig: max_clients must be at least 1");
  if (max_subscriptions < kSessionChannelCount) {
    throw std::invalid_argument("FoxgloveHubConfig: max_subscriptions must cover every channel");
  }
  if (max_client_channels < 1) throw std::invalid_argument("FoxgloveHubConfig: max_client_channels must be at least 1");
  if (stall_timeout_us <= 0) throw std::invalid_argument("FoxgloveHubConfig: stall_timeout_us must be positive");
  queue.validate();
}

FoxgloveHub::FoxgloveHub(FoxgloveHubConfig config) : config_(std::move(config)) {
  config_.validate();
  ServerInfo info;
  info.name = config_.name;
  info.metadata = config_.metadata;
  info.session_id = config_.session_id;
  if (!config_.publish_schemas.empty()) {
    info.capabilities.push_back("clientPublish");
    info.supported_encodings.push_back(kChannelMessageEncoding);
  }
  server_info_ = std::make_shared<const std::string>(server_info_text(info));
  advertise_ = std::make_shared<const std::string>(advertise_text(session_channels_advertised()));
}

std::optional<FoxgloveClientId> FoxgloveHub::connect() {
  if (clients_.size() >= config_.max_clients) {
    ++counters_.clients_refused;
    return std::nullopt;
  }
  const FoxgloveClientId id = next_id_++;
  Client& client = clients_.emplace(id, Client(config_.queue)).first->second;
  client.queue.push(OutgoingFrame{FrameLane::control, true, {}, server_info_});
  client.queue.push(OutgoingFrame{FrameLane::control, true, {}, advertise_});
  ++counters_.clients_accepted;
  return id;
}

void FoxgloveHub::disconnect(FoxgloveClientId id) {
  const auto it = clients_.find(id);
  if (it == clients_.end()) return;
  for (const auto& [sub, channel] : it->second.subscriptions) --subscribers_[channel_index(channel)];
  counters_.images_dropped_closed += it->second.queue.images_dropped();
  counters_.telemetry_dropped_closed += it->second.queue.telemetry_dropped();
  clients_.erase(it);
}

void FoxgloveHub::queue_text(Client& client, FrameLane lane, std::string text) {
  client.queue.push(OutgoingFrame{lane, true, {}, std::make_shared<const std::string>(std::move(text))});
}

void FoxgloveHub::refuse(Client& client, const std::string& reason) {
  ++counters_.bad_requests;
  // A status is telemetry-class: a client that floods bad requests and never reads loses them.
  queue_text(client, FrameLane::telemetry, status_text(StatusLevel::error, reason));
}

void FoxgloveHub::subscribe(Client& client, const SubscribeRequest& request) {
  for (const Subscription& s : request.subscriptions) {
    if (s.channel_id < 1 || s.channel_id > kSessionChannelCount) {
      refuse(client, "no channel " + std::to_string(s.channel_id));
      continue;
    }
    const SessionChannel channel = kSessionChannels[s.channel_id - 1];
    if (client.subscriptions.contains(s.id)) {
      refuse(client, "subscription id " + std::to_string(s.id) + " is in use");
      continue;
    }
    const bool already = std::any_of(client.subscriptions.begin(), client.subscriptions.end(),
                                      [&](const auto& entry) { return entry.second == channel; });
    if (already) {
      refuse(client, "channel " + std::to_string(s.channel_id) + " is already subscribed");
      continue;
    }
    if (client.subscriptions.size() >= config_.max_subscriptions) {
      refuse(client, "too many subscriptions");
      continue;
    }
    client.subscriptions.emplace(s.id, channel);
    ++subscribers_[channel_index(channel)];
  }
}

void FoxgloveHub::advertise(Client& client, const ClientAdvertise& request) {
  if (config_.publish_schemas.empty()) {
    refuse(client, "this server takes no client messages (fogbot-console --foxglove-teleop)");
    return;
  }
  for (const ClientChannel& channel : request.channels) {
    if (channel.encoding != kChannelMessageEncoding) {
      refuse(client, "channel " + channel.topic + ": encoding must be json");
      continue;
    }
    const auto& accepted = config_.publish_schemas;
    if (std::find(accepted.begin(), accepted.end(), channel.schema_name) == accepted.end()) {
      refuse(client, "channel " + channel.topic + ": schema " + channel.schema_name + " is not taken");
      continue;
    }
    if (!client.channels.contains(channel.id) && client.channels.size() >= config_.max_client_channels) {
      refuse(client, "too many client channels");
      continue;
    }
    client.channels.insert_or_assign(channel.id, channel);
  }
}

void FoxgloveHub::on_text(FoxgloveClientId id, std::string_view text) {
  const auto it = clients_.find(id);
  if (it == clients_.end()) return;
  Client& client = it->second;
  const std::size_t max_items = std::max(config_.max_subscriptions, config_.max_client_channels);
  std::visit(Overloaded{
                 [&](const SubscribeRequest& r) { subscribe(client, r); },
                 [&](const UnsubscribeRequest& r) {
                   for (const std::uint32_t sub : r.subscription_ids) {
                     const auto found = client.subscriptions.find(sub);
                     if (found == client.subscriptions.end()) continue;  // the spec lets a client be late
                     --subscribers_[channel_index(found->second)];
                     client.subscriptions.erase(found);
                   }
                 },
                 [&](const ClientAdvertise& r) { advertise(client, r); },
                 [&](const ClientUnadvertise& r) {
                   for (const std::uint32_t channel : r.channel_ids) client.channels.erase(channel);
                 },
                 [&](const UnsupportedOp& r) { refuse(client, "operation " + r.op + " is not supported"); },
                 [&](const BadClientMessage& r) { refuse(client, r.reason); },
             },
             parse_client_text(text, max_items));
}

std::optional<ClientPublish> FoxgloveHub::on_binary(FoxgloveClientId id, std::span<const std::uint8_t> bytes) {
  const auto it = clients_.find(id);
  if (it == clients_.end()) return std::nullopt;
  Client& client = it->second;
  const ClientBinary message = parse_client_binary(bytes);
  if (const auto* bad = std::get_if<BadClientMessage>(&message)) {
    refuse(client, bad->reason);
    return std::nullopt;
  }
  const auto& data = std::get<ClientMessageData>(message);
  const auto channel = client.channels.find(data.channel_id);
  if (channel == client.channels.end()) {
    refuse(client, "client channel " + std::to_string(data.channel_id) + " was not advertised");
    return std::nullopt;
  }
  ++counters_.publishes_received;
  return ClientPublish{channel->second.topic, channel->second.schema_name, data.payload};
}

bool FoxgloveHub::subscribed(SessionChannel channel) const { return subscribers_[channel_index(channel)] > 0; }

void FoxgloveHub::publish(SessionChannel channel, std::uint64_t time_ns,
                          const std::shared_ptr<const std::string>& payload) {
  if (!subscribed(channel)) return;
  ++counters_.messages_published;
  const FrameLane lane = channel_spec(channel).image ? FrameLane::image : FrameLane::telemetry;
  for (auto& [id, client] : clients_) {
    for (const auto& [sub, subscribed_channel] : client.subscriptions) {
      if (subscribed_channel != channel) continue;
      if (client.queue.push(OutgoingFrame{lane, false, message_data_header(sub, time_ns), payload})) {
        ++counters_.frames_queued;
      }
    }
  }
}

std::optional<OutgoingFrame> FoxgloveHub::begin_write(FoxgloveClientId id, std::int64_t now_us) {
  const auto it = clients_.find(id);
  if (it == clients_.end()) return std::nullopt;
  return it->second.queue.begin_write(now_us);
}

void FoxgloveHub::end_write(FoxgloveClientId id) {
  if (const auto it = clients_.find(id); it != clients_.end()) it->second.queue.end_write();
}

std::vector<FoxgloveClientId> FoxgloveHub::stalled(std::int64_t now_us) {
  std::vector<FoxgloveClientId> out;
  for (auto& [id, client] : clients_) {
    if (!client.queue.writing() || now_us - client.queue.write_started_us() <= config_.stall_timeout_us) continue;
    out.push_back(id);
    if (!client.stall_counted) {
      client.stall_counted = true;
      ++counters_.clients_stalled;
    }
  }
  return out;
}

std::uint64_t FoxgloveHub::images_dropped() const {
  std::uint64_t total = counters_.images_dropped_closed;
  for (const auto& [id, client] : clients_) total += client.queue.images_dropped();
  return total;
}

std::uint64_t FoxgloveHub::telemetry_dropped() const {
  std::uint64_t total = counters_.telemetry_dropped_closed;
  for (const auto& [id, client] : clients_) total += client.queue.telemetry_dropped();
  return total;
}

}  // namespace fogbot::console
