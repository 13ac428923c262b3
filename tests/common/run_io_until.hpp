#pragma once
// Runs an io_context until a condition holds or a generous deadline passes (the deadline only bounds
// a hang; tests assert on the condition). For the tests that drive real endpoints on loopback.
#include <chrono>
#include <functional>

#include "protocol/transport/endpoint.hpp"

namespace fogbot::testing {

inline bool run_io_until(transport::asio::io_context& io, const std::function<bool()>& done,
                         std::chrono::milliseconds deadline = std::chrono::seconds(10)) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (!done() && std::chrono::steady_clock::now() < end) {
    io.run_for(std::chrono::milliseconds(10));
    io.restart();
  }
  return done();
}

}  // namespace fogbot::testing
