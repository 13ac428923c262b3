#include "protocol/transport/endpoint.hpp"

#include <sys/socket.h>

#include <cstring>
#include <ctime>
#include <stdexcept>

namespace fogbot::transport {

udp::endpoint parse_endpoint(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    throw std::invalid_argument("address '" + text + "' is not HOST:PORT");
  }
  std::string host = text.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const std::string port_text = text.substr(colon + 1);
  std::size_t used = 0;
  unsigned long port = 0;
  try {
    port = std::stoul(port_text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != port_text.size() || port > 65535) throw std::invalid_argument("bad port in '" + text + "'");
  if (host == "localhost") host = "127.0.0.1";
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(host, ec);
  if (ec) throw std::invalid_argument("bad address '" + host + "' in '" + text + "' (a numeric address is needed)");
  return {address, static_cast<unsigned short>(port)};
}

std::string to_string(const udp::endpoint& endpoint) {
  return endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
}

Endpoint::Endpoint(asio::io_context& io, const udp::endpoint& bind, const protocol::Keyring& receive_keys,
                   std::uint32_t own_id, Handler on_packet, RejectHandler on_reject)
    : socket_(io, bind.protocol()),
      receiver_(receive_keys),
      sequencer_(own_id, wall_us()),
      on_packet_(std::move(on_packet)),
      on_reject_(std::move(on_reject)) {
  // A large receive buffer: bursts of camera fragments must not be lost in the kernel (one socket pair lost 64-byte datagrams at about 195 k/s with the default buffer and none with 4 MiB, measured on a 2-core test machine).
  boost::system::error_code ignored;
  socket_.set_option(asio::socket_base::receive_buffer_size(4 * 1024 * 1024), ignored);
  socket_.bind(bind);
  do_receive();
}

bool enable_kernel_receive_time(udp::socket& socket) {
  const int on = 1;
  return setsockopt(socket.native_handle(), SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) == 0;
}

std::optional<StampedDatagram> receive_stamped(udp::socket& socket, std::span<std::uint8_t> buffer,
                                               udp::endpoint& from) {
  iovec iov{buffer.data(), buffer.size()};
  alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(timespec))> control{};
  msghdr msg{};
  msg.msg_name = from.data();
  msg.msg_namelen = static_cast<socklen_t>(from.capacity());
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control.data();
  msg.msg_controllen = control.size();
  const ssize_t n = recvmsg(socket.native_handle(), &msg, MSG_DONTWAIT);
  if (n < 0) return std::nullopt;
  from.resize(msg.msg_namelen);
  StampedDatagram out{static_cast<std::size_t>(n), now_us()};
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMPNS) continue;
    timespec stamp{};
    std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
    // The stamp is on the real-time clock: carried over to the monotonic one by their offset now.
    timespec real_now{};
    clock_gettime(CLOCK_REALTIME, &real_now);
    const std::int64_t age_ns = (real_now.tv_sec - stamp.tv_sec) * 1'000'000'000LL + (real_now.tv_nsec - stamp.tv_nsec);
    out.kernel_time_us = now_us() - age_ns / 1000;
  }
  return out;
}

bool Endpoint::use_kernel_receive_time() {
  if (!enable_kernel_receive_time(socket_)) return false;
  kernel_time_ = true;
  // The receive armed in the constructor would take the next datagram without its stamp: cancel it
  // (its handler sees operation_aborted and stops; no datagram is lost) and arm the stamped one.
  boost::system::error_code ignored;
  socket_.cancel(ignored);
  do_receive();
  return true;
}

void Endpoint::dispatch(std::size_t bytes) {
  const std::span<const std::uint8_t> datagram(rx_buffer_.data(), bytes);
  if (gate_ && !gate_(datagram, from_)) return;
  auto result = receiver_.accept(datagram);
  if (result.ok()) {
    if (on_packet_) on_packet_(result.packet, from_);
  } else if (on_reject_) {
    on_reject_(result.reject, from_);
  }
}

void Endpoint::do_receive() {
  if (kernel_time_) {
    // Wait until readable, then take what is queued with its stamps; a bounded batch, so that the
    // io_context's other work is not held up by one busy socket.
    socket_.async_wait(udp::socket::wait_read, [this](boost::system::error_code ec) {
      if (ec == asio::error::operation_aborted) return;
      for (int i = 0; i < 64 && socket_.is_open(); ++i) {
        const auto got = receive_stamped(socket_, rx_buffer_, from_);
        if (!got) break;
        receive_time_us_ = got->kernel_time_us;
        dispatch(got->bytes);
      }
      if (socket_.is_open()) do_receive();
    });
    return;
  }
  socket_.async_receive_from(asio::buffer(rx_buffer_), from_, [this](boost::system::error_code ec, std::size_t n) {
    if (ec == asio::error::operation_aborted) return;
    if (!ec) dispatch(n);
    // Errors such as ICMP port unreachable on a connected peer are not fatal for a UDP server.
    do_receive();
  });
}

bool Endpoint::send(const udp::endpoint& to, const protocol::Key& key, const protocol::Message& message) {
  const protocol::Header header = sequencer_.next(now_us());
  const std::size_t n = protocol::encode(header, message, key, tx_buffer_);
  if (n == 0) {
    ++send_errors_;
    return false;
  }
  boost::system::error_code ec;
  socket_.send_to(asio::buffer(tx_buffer_.data(), n), to, 0, ec);
  if (ec) {
    ++send_errors_;
    return false;
  }
  ++sent_;
  return true;
}

void Endpoint::send_raw(const udp::endpoint& to, std::span<const std::uint8_t> bytes) {
  boost::system::error_code ec;
  socket_.send_to(asio::buffer(bytes.data(), bytes.size()), to, 0, ec);
}

void Endpoint::close() {
  boost::system::error_code ignored;
  socket_.close(ignored);
}

}  // namespace fogbot::transport
