#pragma once
// Where the session's channel messages go: the MCAP recording and the live Foxglove view each take
// the same JSON record of a message, built once by the SessionPublisher.
#include <cstdint>
#include <memory>
#include <string>

#include "console/core/session_channels.hpp"

namespace fogbot::console {

class SessionSink {
 public:
  virtual ~SessionSink() = default;
  /// Whether the sink wants messages of this channel now (a recording: always; a live view: while a
  /// client is subscribed), so that nobody builds a record nobody takes.
  [[nodiscard]] virtual bool takes(SessionChannel channel) const = 0;
  /// One message: its JSON text, stamped with a wall-clock time in nanoseconds since the epoch.
  virtual void take(SessionChannel channel, std::uint64_t time_ns, const std::shared_ptr<const std::string>& json) = 0;
};

}  // namespace fogbot::console
