#pragma once
// The authenticated UDP endpoint every fogbot program uses: one class owns the socket, a fixed receive
// buffer and the protocol Receiver; do_receive() re-arms itself (as in Asio's async UDP echo example).
// It turns bytes into protocol packets and hands them on; it holds no policy.
#include <boost/asio.hpp>

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>

#include "protocol/codec.hpp"
#include "protocol/keys.hpp"
#include "protocol/receiver.hpp"

namespace fogbot::transport {

namespace asio = boost::asio;
using udp = asio::ip::udp;

/// Microseconds of the monotonic clock: the time base of every fogbot process.
inline std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// Wall-clock microseconds: only the first sequence number of a sender is derived from it.
inline std::uint64_t wall_us() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

/// "HOST:PORT" with a numeric IPv4 or IPv6 ([::1]:47100) address. Throws std::invalid_argument.
udp::endpoint parse_endpoint(const std::string& text);
std::string to_string(const udp::endpoint& endpoint);

/// Asks the kernel to time-stamp each datagram as it is queued on `socket` (SO_TIMESTAMPNS). Returns
/// false if the kernel refuses.
bool enable_kernel_receive_time(udp::socket& socket);

struct StampedDatagram {
  std::size_t bytes = 0;
  /// When the kernel queued the datagram, on the now_us() clock; the time of the call if the kernel
  /// gave no stamp.
  std::int64_t kernel_time_us = 0;
};
/// One non-blocking recvmsg on `socket`: the next queued datagram into `buffer` (truncated to it) with
/// its sender and kernel stamp, or nothing when the queue is empty or the call fails.
std::optional<StampedDatagram> receive_stamped(udp::socket& socket, std::span<std::uint8_t> buffer,
                                               udp::endpoint& from);

class Endpoint {
 public:
  /// Called for every accepted packet. `packet`'s frame fragment data views the receive buffer and is
  /// valid only during the call.
  using Handler = std::function<void(const protocol::Packet& packet, const udp::endpoint& from)>;
  /// Called for every rejected datagram (already counted by the receiver).
  using RejectHandler = std::function<void(protocol::Reject reason, const udp::endpoint& from)>;
  /// Consulted on every datagram before it is decoded or its tag checked; false drops it uncounted
  /// by the receiver (the gate counts its own drops). fogbot-server's ingress policer is one.
  using Gate = std::function<bool(std::span<const std::uint8_t> datagram, const udp::endpoint& from)>;

  /// Binds `bind` (port 0: any free port). `receive_keys` must outlive the endpoint.
  Endpoint(asio::io_context& io, const udp::endpoint& bind, const protocol::Keyring& receive_keys,
           std::uint32_t own_id, Handler on_packet, RejectHandler on_reject = {});

  /// Encodes `message` with a fresh header and sends it, tagged with `key`. Returns false (and counts)
  /// when the message does not fit a datagram or the socket refuses it.
  bool send(const udp::endpoint& to, const protocol::Key& key, const protocol::Message& message);
  /// Sends bytes as they are (used by tests and fault injection only).
  void send_raw(const udp::endpoint& to, std::span<const std::uint8_t> bytes);
  /// Installs (or, empty, removes) the gate.
  void set_gate(Gate gate) { gate_ = std::move(gate); }

  [[nodiscard]] udp::endpoint local_endpoint() const { return socket_.local_endpoint(); }
  [[nodiscard]] const protocol::Receiver& receiver() const { return receiver_; }
  [[nodiscard]] std::uint64_t sent() const { return sent_; }
  [[nodiscard]] std::uint64_t send_errors() const { return send_errors_; }
  [[nodiscard]] std::uint32_t own_id() const { return sequencer_.sender_id(); }
  void close();

  /// From now on, receive with the kernel's arrival stamps (enable_kernel_receive_time): during a
  /// handler, receive_time_us() is when the datagram reached the socket, which excludes the time it
  /// waited for this thread. Used by the benchmarks that measure forwarding latency.
  bool use_kernel_receive_time();
  /// During a handler: the kernel's arrival time of the packet being handled (now_us() clock); 0
  /// unless use_kernel_receive_time(), so that the other programs read no clock per datagram.
  [[nodiscard]] std::int64_t receive_time_us() const { return receive_time_us_; }

 private:
  void do_receive();
  void dispatch(std::size_t bytes);

  udp::socket socket_;
  udp::endpoint from_;
  std::array<std::uint8_t, 2048> rx_buffer_{};  // larger than a datagram, so oversized ones are seen
  std::array<std::uint8_t, protocol::kMaxDatagramBytes> tx_buffer_{};
  protocol::Receiver receiver_;
  protocol::Sequencer sequencer_;
  Handler on_packet_;
  RejectHandler on_reject_;
  Gate gate_;
  std::uint64_t sent_ = 0;
  std::uint64_t send_errors_ = 0;
  bool kernel_time_ = false;
  std::int64_t receive_time_us_ = 0;
};

}  // namespace fogbot::transport
