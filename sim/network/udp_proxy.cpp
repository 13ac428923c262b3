#include "sim/network/udp_proxy.hpp"

#include <nlohmann/json.hpp>

#include <charconv>
#include <chrono>
#include <stdexcept>

namespace fogbot::netsim {
namespace {

using boost::asio::ip::udp;

uint64_t back_seed(uint64_t seed) { return seed * 0x9E3779B97F4A7C15ULL + 0x632BE59BD9B4E019ULL; }

nlohmann::json to_json(const DirectionStats& s) {
  return {{"received", s.received},
          {"received_bytes", s.received_bytes},
          {"forwarded", s.forwarded},
          {"forwarded_bytes", s.forwarded_bytes},
          {"lost", s.model.lost},
          {"duplicated", s.model.duplicated},
          {"reordered", s.model.reordered},
          {"out_of_order", s.model.out_of_order},
          {"queue_drops", s.model.queue_drops},
          {"pending_drops", s.pending_drops},
          {"no_client_drops", s.no_client_drops},
          {"send_errors", s.send_errors},
          {"receive_errors", s.receive_errors},
          {"injected", s.injected},
          {"blackholed", s.blackholed},
          {"pending_peak", s.pending_peak}};
}

}  // namespace

udp::endpoint parse_endpoint(std::string_view text) {
  auto fail = [&](const std::string& why) {
    return std::invalid_argument("bad address '" + std::string(text) + "': " + why +
                                 " (expected HOST:PORT, e.g. 127.0.0.1:47100)");
  };
  auto colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0) throw fail("no HOST:PORT");
  std::string_view host = text.substr(0, colon);
  std::string_view port_text = text.substr(colon + 1);
  unsigned port = 0;
  auto [ptr, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc() || ptr != port_text.data() + port_text.size() || port_text.empty() ||
      port > 65535) {
    throw fail("port must be 0..65535");
  }
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  boost::system::error_code error;
  boost::asio::ip::address address;
  if (host == "localhost") {
    address = boost::asio::ip::address_v4::loopback();
  } else {
    address = boost::asio::ip::make_address(std::string(host), error);
    if (error) throw fail("host must be an IP literal or localhost");
  }
  return {address, static_cast<unsigned short>(port)};
}

std::string to_string(const udp::endpoint& endpoint) {
  auto address = endpoint.address();
  std::string host = address.is_v6() ? "[" + address.to_string() + "]" : address.to_string();
  return host + ":" + std::to_string(endpoint.port());
}

std::string_view to_string(Direction direction) {
  return direction == Direction::forward ? "forward" : "back";
}

void validate(const ProxyConfig& config) {
  validate(config.forward);
  validate(config.back);
  if (config.upstream.port() == 0) throw std::invalid_argument("proxy: upstream port must not be 0");
  if (config.max_pending == 0) throw std::invalid_argument("proxy: max_pending must be >= 1");
  if (config.max_datagram_bytes == 0 || config.max_datagram_bytes > 65'535) {
    throw std::invalid_argument("proxy: max_datagram_bytes must be in 1..65535");
  }
  if (config.socket_buffer_bytes < 0) {
    throw std::invalid_argument("proxy: socket_buffer_bytes must be >= 0 (0: system default)");
  }
  if (config.capture_limit > 1'000'000) {
    throw std::invalid_argument("proxy: capture_limit must be <= 1000000");
  }
}

UdpProxy::UdpProxy(boost::asio::io_context& io, const ProxyConfig& config)
    : io_(io),
      config_((validate(config), config)),
      client_socket_(io),
      upstream_socket_(io),
      client_buffer_(config.max_datagram_bytes),
      upstream_buffer_(config.max_datagram_bytes),
      forward_(io, config.forward, config.seed),
      back_(io, config.back, back_seed(config.seed)) {
  client_socket_.open(config_.listen.protocol());
  client_socket_.bind(config_.listen);
  upstream_socket_.open(config_.upstream.protocol());
  // On loopback, bind the upstream side to the loopback address too, so that its local endpoint is
  // the very address the upstream sees as the sender.
  upstream_socket_.bind(config_.upstream.address().is_loopback()
                            ? udp::endpoint(config_.upstream.address(), 0)
                            : udp::endpoint(config_.upstream.protocol(), 0));
  for (auto* socket : {&client_socket_, &upstream_socket_}) {
    socket->non_blocking(true);
    if (config_.socket_buffer_bytes > 0) {
      boost::system::error_code ignored;  // a smaller buffer than asked is not fatal
      socket->set_option(udp::socket::receive_buffer_size(config_.socket_buffer_bytes), ignored);
      socket->set_option(udp::socket::send_buffer_size(config_.socket_buffer_bytes), ignored);
    }
  }
  listen_endpoint_ = client_socket_.local_endpoint();
  upstream_side_endpoint_ = upstream_socket_.local_endpoint();
  receive_client();
  receive_upstream();
}

UdpProxy::~UdpProxy() {
  boost::system::error_code ignored;
  client_socket_.close(ignored);
  upstream_socket_.close(ignored);
  forward_.timer.cancel();
  back_.timer.cancel();
}

int64_t UdpProxy::now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void UdpProxy::stop() {
  boost::asio::post(io_, [this] {
    std::lock_guard lock(mutex_);
    if (stopped_) return;
    stopped_ = true;
    boost::system::error_code ignored;
    client_socket_.close(ignored);
    upstream_socket_.close(ignored);
    for (Lane* l : {&forward_, &back_}) {
      l->timer.cancel();
      l->armed = false;
      l->queue = {};
      l->stats.pending = 0;
    }
  });
}

void UdpProxy::receive_client() {
  client_socket_.async_receive_from(
      boost::asio::buffer(client_buffer_), client_sender_,
      [this](const boost::system::error_code& error, std::size_t size) {
        if (error == boost::asio::error::operation_aborted) return;
        std::lock_guard lock(mutex_);
        if (stopped_) return;
        if (error) {
          ++forward_.stats.receive_errors;
        } else {
          last_client_ = client_sender_;
          ++forward_.stats.received;
          forward_.stats.received_bytes += size;
          capture(Direction::forward, client_buffer_.data(), size);
          admit(Direction::forward,
                std::vector<uint8_t>(client_buffer_.begin(),
                                     client_buffer_.begin() + static_cast<std::ptrdiff_t>(size)),
                true, false);
        }
        receive_client();
      });
}

void UdpProxy::receive_upstream() {
  upstream_socket_.async_receive_from(
      boost::asio::buffer(upstream_buffer_), upstream_sender_,
      [this](const boost::system::error_code& error, std::size_t size) {
        if (error == boost::asio::error::operation_aborted) return;
        std::lock_guard lock(mutex_);
        if (stopped_) return;
        if (error) {
          // Linux reports an ICMP port-unreachable from an earlier send here (upstream down).
          ++back_.stats.receive_errors;
        } else {
          ++back_.stats.received;
          back_.stats.received_bytes += size;
          capture(Direction::back, upstream_buffer_.data(), size);
          if (!last_client_) {
            ++back_.stats.no_client_drops;
          } else {
            admit(Direction::back,
                  std::vector<uint8_t>(upstream_buffer_.begin(),
                                       upstream_buffer_.begin() + static_cast<std::ptrdiff_t>(size)),
                  true, false);
          }
        }
        receive_upstream();
      });
}

void UdpProxy::inject(Direction direction, std::vector<uint8_t> bytes, bool impaired) {
  boost::asio::post(io_, [this, direction, impaired, bytes = std::move(bytes)]() mutable {
    std::lock_guard lock(mutex_);
    if (stopped_) return;
    if (direction == Direction::back && !last_client_) {
      ++back_.stats.no_client_drops;
      return;
    }
    admit(direction, std::move(bytes), impaired, true);
  });
}

void UdpProxy::admit(Direction direction, std::vector<uint8_t> bytes, bool impaired, bool injected) {
  Lane& l = lane(direction);
  if (injected) ++l.stats.injected;
  if (l.paused && !injected) {
    ++l.stats.blackholed;
    return;
  }
  if (!impaired) {
    send_now(direction, bytes);
    return;
  }
  int64_t now = now_us();
  auto fate = l.impairment.on_send(now, bytes.size());
  l.stats.model = l.impairment.stats();
  for (int copy = 0; copy < fate.copies; ++copy) {
    int64_t at_us = fate.deliver_us[static_cast<std::size_t>(copy)];
    if (at_us <= now && l.queue.empty()) {
      send_now(direction, bytes);  // no delay and nothing queued ahead: no timer round trip
      continue;
    }
    if (l.queue.size() >= config_.max_pending) {
      ++l.stats.pending_drops;
      continue;
    }
    bool last_copy = copy + 1 == fate.copies;
    l.queue.push(Pending{at_us, sequence_++, last_copy ? std::move(bytes) : bytes});
    l.stats.pending = l.queue.size();
    l.stats.pending_peak = std::max(l.stats.pending_peak, l.stats.pending);
    if (!l.armed || at_us < l.armed_us) arm(direction, at_us);
  }
}

void UdpProxy::arm(Direction direction, int64_t at_us) {
  Lane& l = lane(direction);
  l.armed = true;
  l.armed_us = at_us;
  uint64_t generation = ++l.generation;
  l.timer.expires_at(std::chrono::steady_clock::time_point(std::chrono::microseconds(at_us)));
  l.timer.async_wait([this, direction, generation](const boost::system::error_code& error) {
    if (error == boost::asio::error::operation_aborted) return;
    std::lock_guard lock(mutex_);
    Lane& current = lane(direction);
    if (stopped_ || generation != current.generation) return;  // superseded by an earlier deadline
    current.armed = false;
    on_timer(direction);
  });
}

void UdpProxy::on_timer(Direction direction) {
  Lane& l = lane(direction);
  int64_t now = now_us();
  while (!l.queue.empty() && l.queue.top().deliver_us <= now) {
    send_now(direction, l.queue.top().bytes);
    l.queue.pop();
  }
  l.stats.pending = l.queue.size();
  if (!l.queue.empty()) arm(direction, l.queue.top().deliver_us);
}

void UdpProxy::send_now(Direction direction, const std::vector<uint8_t>& bytes) {
  Lane& l = lane(direction);
  boost::system::error_code error;
  if (direction == Direction::forward) {
    upstream_socket_.send_to(boost::asio::buffer(bytes), config_.upstream, 0, error);
  } else if (last_client_) {
    client_socket_.send_to(boost::asio::buffer(bytes), *last_client_, 0, error);
  } else {
    ++l.stats.no_client_drops;
    return;
  }
  if (error) {
    ++l.stats.send_errors;
    return;
  }
  ++l.stats.forwarded;
  l.stats.forwarded_bytes += bytes.size();
}

void UdpProxy::capture(Direction direction, const uint8_t* data, std::size_t size) {
  if (config_.capture_limit == 0) return;
  Captured entry{direction, now_us(), std::vector<uint8_t>(data, data + size)};
  if (captures_.size() < config_.capture_limit) {
    captures_.push_back(std::move(entry));
  } else {
    captures_[capture_next_] = std::move(entry);
  }
  capture_next_ = (capture_next_ + 1) % config_.capture_limit;
}

std::optional<udp::endpoint> UdpProxy::last_client() const {
  std::lock_guard lock(mutex_);
  return last_client_;
}

void UdpProxy::set_paused(Direction direction, bool paused) {
  std::lock_guard lock(mutex_);
  lane(direction).paused = paused;
}

DirectionStats UdpProxy::stats(Direction direction) const {
  std::lock_guard lock(mutex_);
  return direction == Direction::forward ? forward_.stats : back_.stats;
}

std::vector<Captured> UdpProxy::captured() const {
  std::lock_guard lock(mutex_);
  if (captures_.size() < config_.capture_limit) return captures_;
  std::vector<Captured> ordered;
  ordered.reserve(captures_.size());
  for (std::size_t i = 0; i < captures_.size(); ++i) {
    ordered.push_back(captures_[(capture_next_ + i) % captures_.size()]);
  }
  return ordered;
}

std::string UdpProxy::report_json() const {
  DirectionStats forward = stats(Direction::forward);
  DirectionStats back = stats(Direction::back);
  nlohmann::json report = {{"listen", to_string(listen_endpoint_)},
                           {"upstream", to_string(config_.upstream)},
                           {"seed", config_.seed},
                           {"profile_forward", describe(config_.forward)},
                           {"profile_back", describe(config_.back)},
                           {"forward", to_json(forward)},
                           {"back", to_json(back)}};
  return report.dump(2);
}

}  // namespace fogbot::netsim
