#pragma once
// The relay's ingress policer (docs/fleet.md, "Rate policing"): a bounded table of token buckets
// keyed by a datagram's source address and port, consulted on every datagram BEFORE it is parsed
// and its tag verified, so that a peer sending far above any legitimate rate costs the node a table
// lookup per datagram, not an HMAC check. Pure: no socket, no clock (every call takes now_us).
//
// Per source, three buckets by the datagram's (unauthenticated) type byte:
// - frames: camera fragments, sized for the largest camera stream a robot sends;
// - control: everything else (hello, telemetry, pong, event, drive, ...), its rate by what the
//   source last authenticated as: a robot (telemetry at 10 or 20 Hz, pongs, events), an operator
//   (drives at up to 200 Hz, --send-hz) or, before any datagram of it authenticated, a stranger;
// - stop reserve: a stop or e-stop takes a control token if there is one and else one of this
//   bucket, which nothing else drains, so a source's own drives or telemetry can never starve its stops.
// Sources not in the table are admitted at a global newcomer rate (a spoofed-source flood cannot
// make every datagram a verify). When the table is full a newcomer evicts the idlest source that
// never authenticated, else the idlest authenticated source idle for at least min_idle_us; if every
// source is authenticated and active, the newcomer is dropped (counted): a live robot's or
// operator's bucket is never evicted by strangers. An evicted source comes back with a full bucket.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

namespace fogbot::server {

/// What a source last authenticated as: picks its control bucket's rate.
enum class PeerClass : std::uint8_t { stranger = 0, robot, operator_console };

/// A datagram's source: address (IPv4 in the first 4 bytes) and port.
struct SourceKey {
  std::array<std::uint8_t, 16> address{};
  std::uint16_t port = 0;
  bool v6 = false;
  friend bool operator==(const SourceKey&, const SourceKey&) = default;
};

struct SourceKeyHash {
  std::size_t operator()(const SourceKey& key) const noexcept;
};

struct BucketRate {
  double per_s = 0;  // tokens refilled a second
  double burst = 0;  // the bucket's size (it starts full)
};

struct PolicerConfig {
  bool enabled = true;
  std::size_t peers = 0;  // sources tracked at most; 0: 4096 (fogbot-server: max(4096, 2 x --max-sessions))
  // A robot sends telemetry at 20 Hz (fogbot-edge; the emulator 10 Hz), pongs at 4 Hz, events
  // and a hello now and then: 200 a second is 10x that.
  BucketRate robot{200, 100};
  // A console drives at up to 200 Hz (--send-hz) plus pongs, list requests and stops: 5x that.
  BucketRate operator_console{1000, 500};
  // A source none of whose datagrams has authenticated yet (a new peer's first hello, or junk).
  BucketRate stranger{100, 50};
  // A robot's camera stream: at most 256 fragments a frame (protocol/frame_assembly.hpp) at 30 fps
  // is 7680 a second, FEC parity included in the 256; 12000 with a burst of three such frames.
  BucketRate frames{12000, 768};
  // Stops and e-stops beyond the control bucket (a console repeats a stop a few times).
  BucketRate stop_reserve{100, 50};
  // New sources a second, over all of them.
  BucketRate newcomers{2000, 1000};
  // An authenticated source is evicted for a newcomer only after this long without a datagram
  // (a robot sends telemetry every 100 ms, an operator is pinged every 250 ms).
  std::int64_t min_idle_us = 2'000'000;

  /// Throws std::invalid_argument naming the field and the reason.
  void validate() const;
};

/// "on" (the defaults), "off", or comma-separated KEY=VALUE overriding the defaults: peers, robot_hz,
/// robot_burst, operator_hz, operator_burst, stranger_hz, stranger_burst, frames_hz, frames_burst,
/// stop_hz, stop_burst, newcomer_hz, newcomer_burst, min_idle_ms. Throws std::invalid_argument naming the item and the reason; the result is validated.
PolicerConfig parse_policer_config(const std::string& text, PolicerConfig base = {});

/// Why a datagram was dropped (or passed).
enum class PoliceVerdict : std::uint8_t {
  pass = 0,
  control_rate,  // the source's control bucket (robot, operator or stranger rate) was empty
  frames_rate,   // the source's camera-fragment bucket was empty
  stop_rate,     // a stop with both the control bucket and the stop reserve empty
  newcomers,     // a new source while the global newcomer budget was empty
  table_full,    // a new source while every tracked source was authenticated and active
  count_
};
inline constexpr std::size_t kPoliceVerdicts = static_cast<std::size_t>(PoliceVerdict::count_);
const char* to_string(PoliceVerdict verdict);

class IngressPolicer {
 public:
  struct Counts {
    std::uint64_t passed = 0;
    std::array<std::uint64_t, kPoliceVerdicts> dropped{};  // indexed by PoliceVerdict (pass unused)
    std::uint64_t evicted_unauthenticated = 0, evicted_idle = 0;
    std::uint64_t policed_sources = 0;  // table entries that dropped at least one datagram
    std::uint64_t log_lines = 0, log_lines_suppressed = 0;
  };

  /// Validates `config` (std::invalid_argument). Allocates the whole table here.
  explicit IngressPolicer(const PolicerConfig& config);

  struct Decision {
    PoliceVerdict verdict = PoliceVerdict::pass;
    /// Set on the first drop of a source's table entry, when the log budget allows a line: the
    /// caller logs it (once per policed source, at most ~1 line a second overall).
    bool log = false;
    [[nodiscard]] bool pass() const { return verdict == PoliceVerdict::pass; }
  };
  /// One datagram from `source` whose 4th byte (the header's type, not yet authenticated) is
  /// `type_byte` (0 when the datagram is shorter). Always passes when disabled.
  Decision admit(const SourceKey& source, std::uint8_t type_byte, std::int64_t now_us);
  /// The datagram last passed by admit() was authenticated as `peer` (robot or operator; a server
  /// counts as an operator): its source's control bucket takes that rate, and a newcomer evicts it
  /// only when idle. Call it before the next admit().
  void authenticated_last(PeerClass peer);

  [[nodiscard]] const Counts& counts() const { return counts_; }
  [[nodiscard]] std::size_t tracked() const { return index_.size(); }
  [[nodiscard]] const PolicerConfig& config() const { return config_; }
  [[nodiscard]] nlohmann::json report() const;

 private:
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  struct Bucket {
    double tokens = 0;
    std::int64_t at_us = 0;
  };
  struct Entry {
    SourceKey key;
    Bucket control, frames, stop;
    std::int64_t last_us = 0;
    std::uint32_t prev = kNone, next = kNone;  // in its recency list, most recent first
    PeerClass peer = PeerClass::stranger;
    bool policed = false;
    [[nodiscard]] bool authenticated() const { return peer != PeerClass::stranger; }
  };
  struct List {
    std::uint32_t head = kNone, tail = kNone;
  };

  static bool take(Bucket& bucket, const BucketRate& rate, std::int64_t now_us);
  static Bucket full(const BucketRate& rate, std::int64_t now_us) { return Bucket{rate.burst, now_us}; }
  void unlink(std::uint32_t slot);
  void push_front(std::uint32_t slot);
  List& list_of(const Entry& entry) { return entry.authenticated() ? known_ : strangers_; }
  [[nodiscard]] const BucketRate& control_rate(PeerClass peer) const;
  /// A free slot for a newcomer, evicting if needed; kNone when nothing may be evicted.
  std::uint32_t make_room(std::int64_t now_us);
  bool log_allowed(std::int64_t now_us);

  PolicerConfig config_;
  std::vector<Entry> entries_;
  std::vector<std::uint32_t> free_;
  std::unordered_map<SourceKey, std::uint32_t, SourceKeyHash> index_;
  List strangers_, known_;
  Bucket newcomers_;
  Bucket log_budget_;
  std::uint32_t last_passed_ = kNone;
  Counts counts_;
};

}  // namespace fogbot::server
