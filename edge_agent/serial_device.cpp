#include "edge_agent/serial_device.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "fogbot_link/frame.h"

namespace fogbot::edge {
namespace {

struct Rate {
  std::uint32_t baud;
  speed_t speed;
};

// Every termios rate from 230400 up that Linux names.
constexpr std::array<Rate, 13> kRates{{{230400, B230400},
                                       {460800, B460800},
                                       {500000, B500000},
                                       {576000, B576000},
                                       {921600, B921600},
                                       {1000000, B1000000},
                                       {1152000, B1152000},
                                       {1500000, B1500000},
                                       {2000000, B2000000},
                                       {2500000, B2500000},
                                       {3000000, B3000000},
                                       {3500000, B3500000},
                                       {4000000, B4000000}}};

constexpr std::array<std::uint32_t, kRates.size()> kBauds = [] {
  std::array<std::uint32_t, kRates.size()> out{};
  for (std::size_t i = 0; i < kRates.size(); ++i) out[i] = kRates[i].baud;
  return out;
}();

// The slower rates a user might try, to say why they are refused.
constexpr std::array<std::uint32_t, 9> kTooSlow{1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 200000};

std::string list_bauds() {
  std::string out;
  for (std::uint32_t b : kBauds) out += (out.empty() ? "" : ", ") + std::to_string(b);
  return out;
}

SerialOpenResult failure(int fd, const std::string& what) {
  const int e = errno;
  if (fd >= 0) ::close(fd);
  return SerialOpenResult{-1, what, e};
}

}  // namespace

const char* to_string(FlowControl flow) {
  switch (flow) {
    case FlowControl::none: return "none";
    case FlowControl::rtscts: return "rtscts";
  }
  return "none";
}

std::span<const std::uint32_t> supported_bauds() { return kBauds; }

double link_bits_per_second() {
  const auto state = static_cast<double>(fogbot_link_wire_bytes(FOGBOT_LINK_TYPE_STATE));
  const auto stats = static_cast<double>(fogbot_link_wire_bytes(FOGBOT_LINK_TYPE_STATS));
  return 10.0 * (200.0 * state + stats);
}

void SerialDeviceConfig::validate() const {
  if (path.empty()) throw std::invalid_argument("--device: a serial device path is needed with --balancer serial");
  if (std::find(kBauds.begin(), kBauds.end(), baud) != kBauds.end()) return;
  const std::string rate = "--baud " + std::to_string(baud) + ": ";
  if (std::find(kTooSlow.begin(), kTooSlow.end(), baud) != kTooSlow.end()) {
    throw std::invalid_argument(rate + "too slow for the link (the 200 Hz state needs " +
                                std::to_string(static_cast<int>(link_bits_per_second())) +
                                " bit/s, at most half the line); supported: " + list_bauds());
  }
  throw std::invalid_argument(rate + "not a supported rate; supported: " + list_bauds());
}

SerialOpenResult open_serial_device(const SerialDeviceConfig& config) {
  const std::string& path = config.path;
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    std::string why = std::strerror(e);
    if (e == ENOENT) why = "no such device";
    if (e == EACCES) why = "permission denied (is the user in the device's group, e.g. dialout?)";
    return SerialOpenResult{-1, path + ": " + why, e};
  }
  if (!::isatty(fd)) return failure(fd, path + " is not a serial device (not a terminal)");
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    return failure(fd, path + " is in use by another process (" + std::strerror(errno) + ")");
  }
  if (::ioctl(fd, TIOCEXCL) != 0) return failure(fd, path + ": cannot open exclusively (" + std::strerror(errno) + ")");
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) return failure(fd, path + ": cannot read its settings (" + std::strerror(errno) + ")");
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | HUPCL);
  if (config.flow == FlowControl::rtscts) {
    tio.c_cflag |= CRTSCTS;
  } else {
    tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS);
  }
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  // VMIN 1: with O_NONBLOCK an empty line reads as EAGAIN (Asio then waits for it); VMIN 0 would read
  // as 0 bytes, which is end of file.
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  const auto rate = std::find_if(kRates.begin(), kRates.end(), [&](const Rate& r) { return r.baud == config.baud; });
  if (rate == kRates.end()) return failure(fd, "--baud " + std::to_string(config.baud) + ": not a supported rate");
  if (::cfsetispeed(&tio, rate->speed) != 0 || ::cfsetospeed(&tio, rate->speed) != 0) {
    return failure(fd, path + ": cannot set " + std::to_string(config.baud) + " baud");
  }
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    return failure(fd, path + ": cannot configure it (" + std::strerror(errno) + ")");
  }
  termios check{};
  if (::tcgetattr(fd, &check) != 0 || ::cfgetospeed(&check) != rate->speed || ::cfgetispeed(&check) != rate->speed) {
    return failure(fd, path + " does not take " + std::to_string(config.baud) + " baud");
  }
  if (config.flow == FlowControl::rtscts && (check.c_cflag & CRTSCTS) == 0) {
    return failure(fd, path + " does not do RTS/CTS flow control");
  }
  // Bytes left over from before (a previous run, the boot of the controller) are not ours.
  ::tcflush(fd, TCIOFLUSH);
  return SerialOpenResult{fd, {}, 0};
}

}  // namespace fogbot::edge
