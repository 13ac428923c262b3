#pragma once
// A UDP impairment proxy: datagrams that arrive at the listen address are forwarded to the upstream
// address through one Impairment, and the upstream's replies go back to the last client address
// through a second Impairment. Delivery runs on a bounded timer queue, so every datagram leaves at
// the time its Fate says. One class owns both sockets and re-arms its own receives (the Asio UDP
// echo example's shape); all work runs on the io_context it was given.
//
// The proxy can also keep a bounded capture of the datagrams it saw, and inject datagrams into
// either direction, which the scenario harness uses for replay and garbage faults.

// Boost 1.74 asio/awaitable.hpp uses std::exchange without including <utility> (fails in C++20).
#include <utility>

#include <boost/asio.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <queue>
#include <string>
#include <string_view>
#include <vector>

#include "sim/network/impairment.hpp"

namespace fogbot::netsim {

/// Parses "HOST:PORT" (an IPv4 or bracketed IPv6 literal, or "localhost") into an endpoint. Throws
/// std::invalid_argument with the offending text.
boost::asio::ip::udp::endpoint parse_endpoint(std::string_view text);

/// "127.0.0.1:47100".
std::string to_string(const boost::asio::ip::udp::endpoint& endpoint);

/// Which way a datagram travels through the proxy.
enum class Direction { forward, back };  ///< forward: client -> upstream; back: upstream -> client

std::string_view to_string(Direction direction);

struct ProxyConfig {
  boost::asio::ip::udp::endpoint listen;    ///< where clients send (port 0: any free port)
  boost::asio::ip::udp::endpoint upstream;  ///< where datagrams are forwarded
  Profile forward;                          ///< client -> upstream impairment
  Profile back;                             ///< upstream -> client impairment
  uint64_t seed = 1;                        ///< forward uses seed, back a seed derived from it
  std::size_t max_pending = 20'000;         ///< datagrams waiting on the timer queue, per direction
  std::size_t max_datagram_bytes = 65'507;  ///< receive buffer size (the largest UDP/IPv4 payload)
  int socket_buffer_bytes = 4 << 20;        ///< SO_RCVBUF and SO_SNDBUF (smaller ones lose datagrams in loopback bursts)
  std::size_t capture_limit = 0;            ///< datagrams kept for replay (0: no capture)
};

/// Throws std::invalid_argument for a bad profile, zero bounds or a zero upstream port.
void validate(const ProxyConfig& config);

/// Counters of one direction.
struct DirectionStats {
  Impairment::Stats model{};     ///< what the impairment decided
  uint64_t received = 0;         ///< datagrams read from the socket
  uint64_t received_bytes = 0;
  uint64_t forwarded = 0;        ///< datagrams written to the socket
  uint64_t forwarded_bytes = 0;
  uint64_t pending_drops = 0;    ///< dropped because the timer queue was full
  uint64_t no_client_drops = 0;  ///< back direction: a reply arrived before any client spoke
  uint64_t send_errors = 0;      ///< the socket refused a datagram (e.g. would block)
  uint64_t receive_errors = 0;   ///< receive completed with an error (re-armed)
  uint64_t injected = 0;         ///< datagrams added by inject()
  uint64_t blackholed = 0;       ///< dropped while the direction was paused
  std::size_t pending = 0;       ///< datagrams on the timer queue now
  std::size_t pending_peak = 0;
};

/// One captured datagram.
struct Captured {
  Direction direction;
  int64_t at_us;  ///< steady clock microseconds when it arrived at the proxy
  std::vector<uint8_t> bytes;
};

class UdpProxy {
 public:
  /// Binds both sockets (throws boost::system::system_error if the listen address is taken) and
  /// validates the config (throws std::invalid_argument). Receiving starts at once.
  UdpProxy(boost::asio::io_context& io, const ProxyConfig& config);
  UdpProxy(const UdpProxy&) = delete;
  UdpProxy& operator=(const UdpProxy&) = delete;
  ~UdpProxy();

  /// Closes the sockets and drops what is pending. Safe from any thread, idempotent.
  void stop();

  /// The bound listen address (with the real port when the config asked for port 0).
  boost::asio::ip::udp::endpoint listen_endpoint() const { return listen_endpoint_; }
  /// The local address of the socket that talks to the upstream.
  boost::asio::ip::udp::endpoint upstream_side_endpoint() const { return upstream_side_endpoint_; }

  /// The address replies go to (the last client that sent), if any client spoke yet.
  std::optional<boost::asio::ip::udp::endpoint> last_client() const;

  /// While paused, datagrams of that direction are read and dropped (counted as blackholed): a cut
  /// link. Safe from any thread.
  void set_paused(Direction direction, bool paused);

  /// Counters; safe from any thread.
  DirectionStats stats(Direction direction) const;

  /// The captured datagrams, oldest first (at most capture_limit; the oldest are dropped).
  std::vector<Captured> captured() const;

  /// Sends `bytes` as if it had arrived in `direction` (forward: from the upstream-side socket to
  /// the upstream, e.g. a replayed capture that looks like the real client; back: to the last
  /// client). It goes through the impairment when `impaired`, else out at once. Safe from any thread.
  void inject(Direction direction, std::vector<uint8_t> bytes, bool impaired = false);

  /// JSON summary: addresses, profiles (describe()), and both directions' counters.
  std::string report_json() const;

 private:
  struct Pending {
    int64_t deliver_us;
    uint64_t sequence;  // keeps equal times in send order
    std::vector<uint8_t> bytes;
    bool operator>(const Pending& other) const {
      return deliver_us != other.deliver_us ? deliver_us > other.deliver_us : sequence > other.sequence;
    }
  };
  struct Lane {
    Lane(boost::asio::io_context& io, const Profile& profile, uint64_t seed)
        : impairment(profile, seed), timer(io) {}
    Impairment impairment;
    boost::asio::steady_timer timer;
    std::priority_queue<Pending, std::vector<Pending>, std::greater<>> queue;
    bool armed = false;
    bool paused = false;
    int64_t armed_us = 0;
    uint64_t generation = 0;
    DirectionStats stats;
  };

  static int64_t now_us();
  void receive_client();
  void receive_upstream();
  void admit(Direction direction, std::vector<uint8_t> bytes, bool impaired, bool injected);
  void arm(Direction direction, int64_t at_us);
  void on_timer(Direction direction);
  void send_now(Direction direction, const std::vector<uint8_t>& bytes);
  void capture(Direction direction, const uint8_t* data, std::size_t size);
  Lane& lane(Direction direction) { return direction == Direction::forward ? forward_ : back_; }

  boost::asio::io_context& io_;
  ProxyConfig config_;
  boost::asio::ip::udp::socket client_socket_;
  boost::asio::ip::udp::socket upstream_socket_;
  boost::asio::ip::udp::endpoint listen_endpoint_;
  boost::asio::ip::udp::endpoint upstream_side_endpoint_;
  std::vector<uint8_t> client_buffer_;
  std::vector<uint8_t> upstream_buffer_;
  boost::asio::ip::udp::endpoint client_sender_;
  boost::asio::ip::udp::endpoint upstream_sender_;
  std::optional<boost::asio::ip::udp::endpoint> last_client_;

  mutable std::mutex mutex_;  // guards everything below and the lanes' queues and stats
  Lane forward_;
  Lane back_;
  uint64_t sequence_ = 0;
  bool stopped_ = false;
  std::vector<Captured> captures_;  // ring of capture_limit entries
  std::size_t capture_next_ = 0;
};

}  // namespace fogbot::netsim
