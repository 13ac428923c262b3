#include "console/core/recording.hpp"

namespace fogbot::console {

SessionRecorder::SessionRecorder(std::ostream& out, std::string library, std::uint64_t max_bytes)
    : writer_(out, "", library), max_bytes_(max_bytes) {
  for (const SessionChannel channel : kSessionChannels) {
    const ChannelSpec& spec = channel_spec(channel);
    const auto schema = writer_.add_schema(spec.schema_name, kChannelSchemaEncoding, channel_schema(channel));
    channel_ids_[channel_index(channel)] = writer_.add_channel(schema, spec.topic, kChannelMessageEncoding);
  }
}

McapResult SessionRecorder::record(SessionChannel channel, std::uint64_t time_ns, std::string_view json) {
  if (writer_.bytes_written() >= max_bytes_) {
    ++dropped_;
    return McapResult::too_many;
  }
  return writer_.write_message(channel_ids_[channel_index(channel)], time_ns, json);
}

}  // namespace fogbot::console
