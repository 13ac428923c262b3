#pragma once
// What the operator's camera view is worth: how old the frame on screen is since the robot's camera
// TOOK it, and how many of the view's frames were lost over the last few seconds. The age is on the
// console's clock: the server stamps each view with the capture time converted to its own clock
// (through its clock sync with the robot) and the console converts that to its own (through its
// clock sync with the server), so the age carries the error of both offsets (docs/camera.md,
// "The operator's view"). Lost: a view frame of which fragments arrived but that was never completed
// (evicted or aged out), or that arrived whole and did not decode. A view of which nothing arrived is
// not seen. Pure: every time is passed in; bounded memory.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace fogbot::console {

struct ViewQualityConfig {
  std::int64_t window_us = 5'000'000;  // the loss is over this many last microseconds
  void validate() const;               // throws std::invalid_argument
};

struct ViewQualitySnapshot {
  std::uint64_t received = 0;  // view frames completed (and decoded, where the console decodes), ever
  std::uint64_t lost = 0;      // view frames lost, ever
  std::uint64_t window_received = 0, window_lost = 0;  // over the window
  double window_lost_share = 0;  // window_lost / (window_received + window_lost), 0 without any
  bool have_frame = false;       // a frame is on screen
  std::optional<double> age_ms;  // of the frame on screen since it was taken; nullopt: no capture time
  double since_arrival_ms = 0;   // of the frame on screen since it arrived here
};

/// Median, p90 and p99 of the frames' ages when they arrived (taken to completed), over the last
/// kAgeSamples frames that had a capture time.
struct ViewAgeSummary {
  std::size_t samples = 0;
  double median_ms = 0, p90_ms = 0, p99_ms = 0, max_ms = 0;
};

class ViewQuality {
 public:
  static constexpr std::size_t kEvents = 512;      // window events kept (a 5 s window at 100 Hz)
  static constexpr std::size_t kAgeSamples = 1024;  // arrival ages kept for the summary

  explicit ViewQuality(ViewQualityConfig config = {});  // throws std::invalid_argument

  /// A view frame arrived whole at now_us and is now on screen; taken_us is its capture time on our
  /// clock, nullopt when the view carried none (the server had not synced the robot's clock).
  void on_frame(std::int64_t now_us, std::optional<std::int64_t> taken_us);
  /// `frames` view frames were found lost at now_us.
  void on_lost(std::int64_t now_us, std::uint64_t frames);

  [[nodiscard]] ViewQualitySnapshot snapshot(std::int64_t now_us) const;
  [[nodiscard]] ViewAgeSummary arrival_ages() const;

 private:
  struct Event {
    std::int64_t time_us = 0;
    bool lost = false;
  };
  void push(std::int64_t now_us, bool lost);

  ViewQualityConfig config_;
  std::array<Event, kEvents> events_{};
  std::size_t event_next_ = 0, event_count_ = 0;
  std::array<double, kAgeSamples> ages_ms_{};
  std::size_t age_next_ = 0, age_count_ = 0;
  std::uint64_t received_ = 0, lost_ = 0;
  bool have_frame_ = false;
  std::int64_t frame_arrival_us_ = 0;
  std::optional<std::int64_t> frame_taken_us_;
};

/// The camera panel's title: " camera 120 ms, 3 % lost " (the age since taken, the window's loss);
/// " camera ? ms, 3 % lost, arrived 80 ms ago " without a capture time; " camera: no frame " before
/// the first. Ages of 10 s and more in seconds (" camera 12.3 s, ..."), negative ages (a clock offset
/// error larger than the path's delay) as 0.
std::string camera_title(const ViewQualitySnapshot& view);

}  // namespace fogbot::console
