#pragma once
// The longest interval a simulated box was held clear of every support, and when it began on the
// edge's clock: the facts a scenario needs to judge a pickup (held clear for 2 s after its start),
// taken from the world's ground truth after each simulation step. Pure.
#include <cstdint>
#include <optional>

namespace fogbot::edge {

class BoxClearRecord {
 public:
  /// After a step that ended at now_us (edge clock): `clear_s` is how long the box has now been
  /// clear without a break (0: on a support), `clear_max_s` the longest such interval so far (the
  /// world's own record, which also counts an interval that ended within the step).
  void on_step(double clear_s, double clear_max_s, std::int64_t now_us);

  /// The longest interval so far (0 before any).
  [[nodiscard]] double longest_s() const { return longest_s_; }
  /// When it began (edge clock); none before any.
  [[nodiscard]] std::optional<std::int64_t> longest_start_us() const { return longest_start_us_; }

 private:
  double longest_s_ = 0;
  std::optional<std::int64_t> longest_start_us_;
  double clear_s_ = 0;                          // as of the previous step
  std::optional<std::int64_t> current_start_us_;  // the interval under way at the previous step
};

}  // namespace fogbot::edge
