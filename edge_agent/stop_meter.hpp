#pragma once
// Measures how fast the robot stops: from the moment a stop was caused (the stop's send time, or the
// last command's send time when the window expired) to the start of the ramp-down and to zero velocity.
// Pure: the edge node feeds it tick outputs and command times.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "edge_agent/core/types.hpp"

namespace fogbot::edge {

class StopMeter {
 public:
  static constexpr std::size_t kMaxSamples = 100000;  // per cause; further samples are counted only

  /// The origin time (edge clock) of the newest accepted drive command and of an explicit stop.
  void on_command_sent(std::int64_t sent_us) { last_command_sent_us_ = sent_us; }
  void on_stop_sent(std::int64_t sent_us) { stop_sent_us_ = sent_us; }
  /// One tick: events raised and the set-point that resulted.
  void on_tick(const TickOutput& out, std::int64_t now_us);

  struct Sample {
    double to_ramp_ms = 0;
    double to_zero_ms = -1;  // -1 while the robot has not reached zero yet
  };
  [[nodiscard]] const std::map<std::string, std::vector<Sample>>& samples() const { return samples_; }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_; }

 private:
  struct Open {
    std::string cause;
    std::int64_t origin_us = 0;
  };
  void begin(const std::string& cause, std::int64_t origin_us, std::int64_t now_us, bool moving);

  std::int64_t last_command_sent_us_ = 0;
  std::int64_t stop_sent_us_ = 0;
  bool open_ = false;
  Open current_;
  std::map<std::string, std::vector<Sample>> samples_;
  std::uint64_t dropped_ = 0;
  bool was_moving_ = false;
};

}  // namespace fogbot::edge
