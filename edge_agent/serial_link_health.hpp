#pragma once
// The edge's judgement of its serial balancer link (docs/balancer_link.md, "The serial link"): whether
// the link is up, why not, when to try a closed device again, and when to warn that bytes arrive but
// no frame decodes (a baud rate that does not match the controller's looks like that). Pure: the
// SerialBalancer adapter reports what happened, with the time, and asks.
//
// Up means: the device is open, a good state frame arrived within silence_us, and the newest one says
// the controller is following our commands (command_state fresh). A controller that reports its
// command lifetime expired does not hear us, whatever we hear from it.
#include <cstdint>
#include <string>

namespace fogbot::edge {

struct SerialLinkConfig {
  std::int64_t silence_us = 200'000;           ///< no good state this long: down
  std::int64_t reopen_period_us = 200'000;     ///< a closed device is tried again this often
  std::int64_t garbage_warning_us = 1'000'000; ///< bytes but no good frame this long: warn once
  /// Throws std::invalid_argument unless every period is > 0.
  void validate() const;
};

/// Why the link is not up.
enum class SerialLinkDown : std::uint8_t {
  none,                    ///< it is up
  device_closed,           ///< the device closed (read error, hang-up, unplugged) and is not back
  never_heard,             ///< open, but no good state frame yet
  silent,                  ///< no good state frame within silence_us
  controller_not_hearing,  ///< the controller reports its command lifetime expired (or no command yet)
};

/// "none", "device_closed", "never_heard", "silent", "controller_not_hearing".
const char* to_string(SerialLinkDown why);

class SerialLinkHealth {
 public:
  /// Validates the configuration. The device starts open (the adapter opens it before it starts).
  explicit SerialLinkHealth(const SerialLinkConfig& config);

  /// The device was opened again.
  void on_opened(std::int64_t now_us);
  /// The device closed; the first retry is due reopen_period_us later.
  void on_closed(std::int64_t now_us);
  /// Bytes were read.
  void on_bytes(std::int64_t now_us);
  /// A good state frame arrived; `controller_following` is its command_state == fresh.
  void on_state(bool controller_following, std::int64_t now_us);
  /// Any good frame arrived (state or statistics).
  void on_frame(std::int64_t now_us);

  /// Whether the link is up at now_us, and why not.
  [[nodiscard]] SerialLinkDown why_down(std::int64_t now_us) const;
  [[nodiscard]] bool connected(std::int64_t now_us) const { return why_down(now_us) == SerialLinkDown::none; }
  [[nodiscard]] bool device_open() const { return open_; }

  /// True when the closed device should be tried now (and then not again for reopen_period_us).
  bool reopen_due(std::int64_t now_us);
  /// True once per episode of bytes arriving without a good frame for garbage_warning_us.
  bool garbage_warning_due(std::int64_t now_us);

  struct Counters {
    std::uint64_t closes = 0, reopen_attempts = 0, reopens = 0, garbage_warnings = 0;
  };
  [[nodiscard]] const Counters& counters() const { return counters_; }

 private:
  SerialLinkConfig config_;
  bool open_ = true;
  bool heard_ = false;
  bool following_ = false;
  std::int64_t last_state_us_ = 0;
  std::int64_t next_reopen_us_ = 0;
  bool bytes_since_frame_ = false;
  std::int64_t first_unframed_byte_us_ = 0;
  bool warned_ = false;
  Counters counters_;
};

}  // namespace fogbot::edge
