#include "console/session_publisher.hpp"

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>

#include "console/core/session_records.hpp"
#include "console/message_records.hpp"

namespace fogbot::console {

std::uint64_t wall_clock_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

SessionPublisher::SessionPublisher(WallClock clock, std::int64_t link_period_us)
    : clock_(std::move(clock)), link_period_us_(link_period_us) {
  if (link_period_us_ <= 0) throw std::invalid_argument("SessionPublisher: link_period_us must be positive");
  if (!clock_) throw std::invalid_argument("SessionPublisher: a clock is needed");
}

void SessionPublisher::add_sink(SessionSink* sink) {
  if (sink) sinks_.push_back(sink);
}

template <typename Build>
void SessionPublisher::emit(SessionChannel channel, std::uint64_t time_ns, Build&& build) {
  std::shared_ptr<const std::string> json;
  for (SessionSink* sink : sinks_) {
    if (!sink->takes(channel)) continue;
    if (!json) json = std::make_shared<const std::string>(build().dump());
    sink->take(channel, time_ns, json);
  }
}

void SessionPublisher::telemetry(const protocol::Telemetry& t) {
  const std::uint64_t time_ns = clock_();
  emit(SessionChannel::telemetry, time_ns, [&] { return telemetry_record(t); });
  emit(SessionChannel::pose, time_ns, [&] { return pose_record(t, time_ns); });
}

void SessionPublisher::pickup(const protocol::PickupStatus& p) {
  emit(SessionChannel::pickup, clock_(), [&] { return pickup_record(p); });
}

void SessionPublisher::detections(const protocol::Detections& d) {
  emit(SessionChannel::detections, clock_(), [&] { return detections_record(d); });
}

void SessionPublisher::robot_event(const protocol::Event& e) {
  const std::uint64_t time_ns = clock_();
  emit(SessionChannel::log, time_ns, [&] { return event_record(e, time_ns); });
}

void SessionPublisher::console_event(std::string_view text) {
  const std::uint64_t time_ns = clock_();
  emit(SessionChannel::log, time_ns, [&] { return log_record(time_ns, LogLevel::info, text, "console"); });
}

void SessionPublisher::command(const Command& command) {
  emit(SessionChannel::command, clock_(), [&] { return command_record(command); });
}

void SessionPublisher::camera(std::span<const std::uint8_t> jpeg, int width_px, int height_px,
                              const ImageOverlay& overlay) {
  const std::uint64_t time_ns = clock_();
  emit(SessionChannel::camera, time_ns, [&] { return compressed_image_record(time_ns, "camera", jpeg); });
  emit(SessionChannel::annotations, time_ns,
       [&] { return image_annotations_record(time_ns, overlay, width_px, height_px); });
}

void SessionPublisher::link(const LinkView& link, std::int64_t now_us) {
  if (link_sent_ && now_us < next_link_us_) return;
  link_sent_ = true;
  next_link_us_ = now_us + link_period_us_;
  emit(SessionChannel::link, clock_(), [&] { return link_record(link); });
}

}  // namespace fogbot::console
