#include "edge_agent/core/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "edge_agent/core/command_unit.hpp"

namespace fogbot::edge {
namespace {

TEST(EdgeConfig, DefaultsAreValid) {
  EXPECT_NO_THROW(EdgeConfig{}.validate());
  EXPECT_NO_THROW(CommandUnit{EdgeConfig{}});
  EXPECT_EQ(EdgeConfig{}.mode, LivenessMode::adaptive);
  EXPECT_EQ(EdgeConfig{}.fixed_window_us, 250000);
  EXPECT_EQ(EdgeConfig{}.tick_us, 5000);
}

// Each mutation must be rejected by CommandUnit's constructor with a message naming the field.
struct BadCase {
  const char* field;
  std::function<void(EdgeConfig&)> mutate;
};

TEST(EdgeConfig, RejectsBadFields) {
  const std::vector<BadCase> cases = {
      {"tick_us", [](EdgeConfig& c) { c.tick_us = 0; }},
      {"tick_us", [](EdgeConfig& c) { c.tick_us = 200000; }},
      {"fixed_window_us", [](EdgeConfig& c) { c.fixed_window_us = 5000; }},
      {"max_future_us", [](EdgeConfig& c) { c.max_future_us = -1; }},
      {"mode", [](EdgeConfig& c) { c.mode = static_cast<LivenessMode>(7); }},
      {"linear.accel", [](EdgeConfig& c) { c.linear.normal.accel = 0.0; }},
      {"linear.decel", [](EdgeConfig& c) { c.linear.normal.decel = 0.5; }},  // < accel 1.0
      {"yaw.decel_jerk", [](EdgeConfig& c) { c.yaw.normal.decel_jerk = 1.0; }},  // < jerk 10
      {"linear.jerk", [](EdgeConfig& c) { c.linear.normal.jerk = std::nan(""); }},
      {"linear.estop_decel", [](EdgeConfig& c) { c.linear.estop_decel = 1.0; }},  // < decel 2
      {"height_rate.estop_jerk", [](EdgeConfig& c) { c.height_rate.estop_jerk = 1.0; }},
      {"yaw.max_abs", [](EdgeConfig& c) { c.yaw.max_abs = -1.0; }},
      {"height.min_m", [](EdgeConfig& c) { c.height.min_m = 0.7; }},
      {"height.start_m", [](EdgeConfig& c) { c.height.start_m = 0.2; }},
      {"adaptive.model_budget_fraction", [](EdgeConfig& c) { c.adaptive.model_budget_fraction = 0.0; }},
      {"adaptive.model_budget_fraction", [](EdgeConfig& c) { c.adaptive.model_budget_fraction = 1.5; }},
      {"adaptive.period_gain", [](EdgeConfig& c) { c.adaptive.period_gain = 0.0; }},
      {"adaptive.delay_gain", [](EdgeConfig& c) { c.adaptive.delay_gain = std::nan(""); }},
      {"adaptive.loss_memory_us", [](EdgeConfig& c) { c.adaptive.loss_memory_us = -1.0; }},
      {"adaptive.loss_memory_us", [](EdgeConfig& c) { c.adaptive.loss_memory_us = std::nan(""); }},
      {"adaptive.min_spread_us", [](EdgeConfig& c) { c.adaptive.min_spread_us = -1.0; }},
      {"adaptive.spread_confidence_z", [](EdgeConfig& c) { c.adaptive.spread_confidence_z = -1.0; }},
      {"adaptive.loss_gain_fast", [](EdgeConfig& c) { c.adaptive.loss_gain_fast = c.adaptive.loss_gain / 2; }},
      {"adaptive.prior_half_life_slots", [](EdgeConfig& c) { c.adaptive.prior_half_life_slots = 0.0; }},
      {"adaptive.prior_burst_count", [](EdgeConfig& c) { c.adaptive.prior_burst_count = 0.0; }},
      {"adaptive.refresh_packets", [](EdgeConfig& c) { c.adaptive.refresh_packets = 0; }},
      {"adaptive.outlier_factor", [](EdgeConfig& c) { c.adaptive.outlier_factor = 1.0; }},
      {"adaptive.max_seq_gap", [](EdgeConfig& c) { c.adaptive.max_seq_gap = 0; }},
      {"adaptive.outage_us", [](EdgeConfig& c) { c.adaptive.outage_us = 0; }},
      {"adaptive.warmup_samples", [](EdgeConfig& c) { c.adaptive.warmup_samples = 0; }},
      {"adaptive.min_tolerated_losses", [](EdgeConfig& c) { c.adaptive.min_tolerated_losses = -1.0; }},
      {"adaptive.false_stop_budget_per_s", [](EdgeConfig& c) { c.adaptive.false_stop_budget_per_s = 0.0; }},
      {"adaptive.prior_burst_length", [](EdgeConfig& c) { c.adaptive.prior_burst_length = 0.5; }},
      {"floor_us", [](EdgeConfig& c) { c.adaptive.windows[0].floor_us = 0; }},
      {"initial_us", [](EdgeConfig& c) { c.adaptive.windows[1].initial_us = 2000000; }},  // > ceiling
      {"floors must be longer than one tick", [](EdgeConfig& c) { c.adaptive.windows[0].floor_us = 5000; }},
      {"input_epsilon", [](EdgeConfig& c) { c.input_epsilon = 0.5; }},
  };
  for (const BadCase& bad : cases) {
    EdgeConfig config;
    bad.mutate(config);
    try {
      CommandUnit unit(config);
      ADD_FAILURE() << "accepted bad " << bad.field;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(bad.field), std::string::npos)
          << "message '" << error.what() << "' does not name " << bad.field;
    }
  }
}

}  // namespace
}  // namespace fogbot::edge
