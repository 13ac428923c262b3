#pragma once
// The main loop every fogbot program shares: run the io_context until the node has stopped, stopping
// it on SIGINT or SIGTERM. A node is anything with shutdown() and stopped().
#include <boost/asio.hpp>

#include <chrono>
#include <csignal>

namespace fogbot::transport {

template <typename Node>
void run_until_stopped(boost::asio::io_context& io, Node& node) {
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](boost::system::error_code ec, int) {
    if (!ec) node.shutdown();
  });
  // Polling stopped() lets a node end by itself (--duration-s) while the signal wait stays armed.
  while (!node.stopped()) io.run_for(std::chrono::milliseconds(100));
  signals.cancel();
}

}  // namespace fogbot::transport
