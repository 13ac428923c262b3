#include "edge_agent/box_clear_record.hpp"

#include <cmath>

namespace fogbot::edge {

void BoxClearRecord::on_step(double clear_s, double clear_max_s, std::int64_t now_us) {
  const std::optional<std::int64_t> previous_start_us = current_start_us_;
  // A new interval: the box left its support in this step, or touched one and left it again (the
  // count restarted below its previous value).
  if (clear_s <= 0) {
    current_start_us_.reset();
  } else if (!current_start_us_ || clear_s < clear_s_) {
    current_start_us_ = now_us - std::llround(clear_s * 1e6);
  }
  clear_s_ = clear_s;
  if (clear_max_s > longest_s_) {
    longest_s_ = clear_max_s;
    // The record belongs to the interval under way if that one holds it, else to the interval that
    // ended within this step (which began within it too when none was under way before).
    if (current_start_us_ && clear_s >= clear_max_s) {
      longest_start_us_ = current_start_us_;
    } else {
      longest_start_us_ = previous_start_us.value_or(now_us - std::llround(clear_max_s * 1e6));
    }
  }
}

}  // namespace fogbot::edge
