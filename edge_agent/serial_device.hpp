#pragma once
// Opening a serial device for the balancer link (docs/balancer_link.md, "The serial link"): the one
// place that knows termios. The device is opened non-blocking and exclusively (an advisory flock,
// which holds for root too, and TIOCEXCL, which keeps other openers out of the tty), in raw mode
// (cfmakeraw: no echo, no line editing, no character translation), 8 data bits, no parity, one stop
// bit, modem control lines ignored (CLOCAL), hardware flow control only when asked, software flow
// control off, at a baud rate from supported_bauds(), which is read back to check the driver took
// it. Errors are values with a sentence for the operator.
#include <cstdint>
#include <span>
#include <string>

namespace fogbot::edge {

enum class FlowControl : std::uint8_t { none, rtscts };

/// "none" or "rtscts".
const char* to_string(FlowControl flow);

struct SerialDeviceConfig {
  std::string path;
  std::uint32_t baud = 921600;
  FlowControl flow = FlowControl::none;
  /// Throws std::invalid_argument naming --device or --baud: an empty path, or a rate outside
  /// supported_bauds() (with the reason: not a termios rate, or too slow for the link).
  void validate() const;
};

/// The rates fogbot-edge accepts: the Linux termios rates at which the controller's 200 Hz state
/// stream uses at most half the line (so 230400 and up; 115200 would be 92 % full).
std::span<const std::uint32_t> supported_bauds();

/// The bits per second the link needs in its busier direction (controller -> host: a state frame
/// every 5 ms and a statistics frame every second, 10 bits per byte on an 8N1 line).
double link_bits_per_second();

/// An open device, or why not.
struct SerialOpenResult {
  int fd = -1;        ///< >= 0: the caller owns it
  std::string error;  ///< when fd < 0: a sentence naming the device
  int errno_value = 0;
};

/// Opens and configures the device (validated configuration). Never blocks; on failure nothing is
/// left open.
SerialOpenResult open_serial_device(const SerialDeviceConfig& config);

}  // namespace fogbot::edge
