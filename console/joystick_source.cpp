#include "console/joystick_source.hpp"

#include <fcntl.h>
#include <linux/joystick.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace fogbot::console {

// The core parser's layout must be the kernel's.
static_assert(sizeof(js_event) == kJsEventBytes);
static_assert(JS_EVENT_BUTTON == kJsEventButton && JS_EVENT_AXIS == kJsEventAxis &&
              JS_EVENT_INIT == kJsEventInit);

namespace {
constexpr std::size_t kMaxReplayBytes = 16 * 1024 * 1024;
}

JoystickSource::JoystickSource(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    throw std::runtime_error("joystick " + path + ": " + std::strerror(errno));
  }
  if (S_ISCHR(info.st_mode)) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK);
    if (fd_ < 0) throw std::runtime_error("joystick " + path + ": " + std::strerror(errno));
    return;
  }
  replay_ = true;
  if (static_cast<std::size_t>(info.st_size) > kMaxReplayBytes) {
    throw std::runtime_error("joystick replay " + path + " is larger than 16 MiB");
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("joystick replay " + path + ": cannot open");
  const std::vector<char> bytes((std::istreambuf_iterator<char>(file)),
                                std::istreambuf_iterator<char>());
  if (bytes.size() % kJsEventBytes != 0) {
    throw std::runtime_error("joystick replay " + path + ": size is not a multiple of 8 bytes");
  }
  parser_.feed(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()),
               events_);
}

JoystickSource::~JoystickSource() {
  if (fd_ >= 0) ::close(fd_);
}

std::vector<JsEvent> JoystickSource::poll(std::int64_t now_us) {
  std::vector<JsEvent> out;
  if (!replay_) {
    std::array<std::uint8_t, 64 * kJsEventBytes> buffer{};
    for (int n = 0; n < 8; ++n) {  // bounded: at most 512 events a tick
      const ssize_t got = ::read(fd_, buffer.data(), buffer.size());
      if (got <= 0) {
        if (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK) ++read_errors_;
        break;
      }
      parser_.feed(std::span(buffer.data(), static_cast<std::size_t>(got)), out);
    }
    return out;
  }
  if (!started_) {
    started_ = true;
    start_us_ = now_us;
    for (const auto& e : events_) {
      if ((e.type & kJsEventInit) == 0) {
        first_time_ms_ = e.time_ms;
        break;
      }
    }
  }
  while (next_ < events_.size()) {
    const JsEvent& e = events_[next_];
    const bool init = (e.type & kJsEventInit) != 0;
    // Timestamps before the first one (a non-monotonic recording) are due at once.
    const std::int64_t offset_ms =
        e.time_ms >= first_time_ms_ ? static_cast<std::int64_t>(e.time_ms - first_time_ms_) : 0;
    const std::int64_t due_us = start_us_ + offset_ms * 1000;
    if (!init && due_us > now_us) break;
    out.push_back(e);
    ++next_;
  }
  return out;
}

}  // namespace fogbot::console
