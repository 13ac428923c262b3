#pragma once
// Pickups brought to each state a checkpoint must carry (every phase, grasp supervision, each
// TagSearch state, the final status being repeated), and what both the original and the restored
// session are fed afterwards. Shared by the round-trip and the time-shift tests.
#include <algorithm>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "tests/server/checkpoint_rig.hpp"

namespace fogbot::server::testing {

struct CheckpointScenario {
  std::string name;
  PickupSessionConfig config;
  std::function<void(SessionRig&)> reach;                    // from a fresh rig to the state to checkpoint
  std::function<void(const PickupCheckpoint&)> expect;       // checks the state reached
  std::function<PickupStep(SessionRig&, int)> next;          // period k after the checkpoint
  int periods = 30;
};

/// Frames without the tag, one before each step, until the phase is lost.
inline void lose(SessionRig& rig) {
  for (int k = 0; k < 8 && rig.status().phase != ibvs::Phase::lost; ++k) {
    rig.no_frame();
    rig.step();
  }
  ASSERT_EQ(rig.status().phase, ibvs::Phase::lost);
}

inline void reach_grasp(SessionRig& rig) {
  rig.start();
  for (int k = 0; k < 12 && rig.status().phase != ibvs::Phase::grasp; ++k) rig.tick(319.5, 239.5, 192);
  ASSERT_EQ(rig.status().phase, ibvs::Phase::grasp);
}

template <class Alternative>
bool searching_as(const PickupCheckpoint& c) {
  return c.controller.phase == ibvs::Phase::lost && std::holds_alternative<Alternative>(c.controller.search);
}

inline std::vector<CheckpointScenario> checkpoint_scenarios() {
  using ibvs::Phase;
  using ibvs::TagSearch;
  using protocol::ArmPhase;
  const PickupSessionConfig plain = plain_session_config();
  std::vector<CheckpointScenario> s;

  s.push_back({"approach, a frame pending", plain,
               [](SessionRig& r) {
                 r.start();
                 r.tick(379.5, 239.5, 96);
                 r.tick(369.5, 239.5, 110);
                 r.frame(365, 239.5, 118);  // arrived, not yet stepped
               },
               [](const PickupCheckpoint& c) {
                 EXPECT_EQ(c.controller.phase, Phase::approach);
                 EXPECT_EQ(c.controller.pending_count, 1u);
               },
               [](SessionRig& r, int k) {
                 return r.tick(std::max(319.5, 359.5 - 2.0 * k), 239.5, std::min(192.0, 120.0 + 4.0 * k));
               },
               40});
  s.push_back({"approach with prediction, a moving tag", PickupSessionConfig{},
               [](SessionRig& r) {
                 r.start();
                 for (int k = 0; k < 5; ++k) r.tick(239.5 + 20.0 * k, 239.5, 96);
               },
               [](const PickupCheckpoint& c) {
                 EXPECT_EQ(c.controller.phase, Phase::approach);
                 EXPECT_TRUE(c.controller.estimator.tracker.axes[0].initialised);
               },
               [](SessionRig& r, int k) {
                 r.odom_heading_rad = -0.02F * static_cast<float>(k);
                 if (k < 8) return r.tick(339.5 + 30.0 * k, 239.5, 96 + k);
                 r.no_frame();
                 return r.step();
               },
               30});
  s.push_back({"align_height", plain,
               [](SessionRig& r) {
                 r.start();
                 r.tick(319.5, 279.5, 192);
               },
               [](const PickupCheckpoint& c) { EXPECT_EQ(c.controller.phase, Phase::align_height); },
               [](SessionRig& r, int k) { return r.tick(319.5, std::max(239.5, 274.5 - 5.0 * k), 192); }, 30});
  s.push_back({"grasp, the arms moving", plain,
               [](SessionRig& r) {
                 reach_grasp(r);
                 r.arms = ArmPhase::moving;
                 r.tick(319.5, 239.5, 192);
               },
               [](const PickupCheckpoint& c) {
                 EXPECT_EQ(c.controller.phase, Phase::grasp);
                 EXPECT_TRUE(c.grasp_sent && c.grasp_acted);
               },
               [](SessionRig& r, int k) {
                 // Hands closing at 3 (the moved check ends), holding the box at 6: done, then the
                 // outcome repeated for 2 s.
                 r.arms = k < 3 ? ArmPhase::moving : k < 6 ? ArmPhase::closing : ArmPhase::holding;
                 r.grasped = k >= 6;
                 return r.tick(319.5 + (k >= 3 ? 30.0 : 0.0), 239.5, 192);
               },
               20});
  s.push_back({"grasp, the request not yet acted on, then a failed grasp", plain,
               [](SessionRig& r) { reach_grasp(r); },
               [](const PickupCheckpoint& c) {
                 EXPECT_EQ(c.controller.phase, Phase::grasp);
                 EXPECT_TRUE(c.grasp_sent && !c.grasp_acted);
               },
               [](SessionRig& r, int k) {
                 r.arms = k < 3 ? ArmPhase::idle : k < 6 ? ArmPhase::moving : k == 6 ? ArmPhase::failed : ArmPhase::idle;
                 r.odom_x_m = k > 6 ? -0.04F * static_cast<float>(k - 6) : 0.0F;
                 return r.tick(319.5, 239.5, 192);
               },
               30});
  s.push_back({"back_off after the box moved", plain,
               [](SessionRig& r) {
                 reach_grasp(r);
                 r.tick(360, 239.5, 192);
                 r.tick(360, 239.5, 192);
               },
               [](const PickupCheckpoint& c) {
                 EXPECT_EQ(c.controller.phase, Phase::back_off);
                 EXPECT_EQ(c.controller.grasp.retries, 1);
                 EXPECT_TRUE(c.controller.status.last_failure_code.has_value());
               },
               [](SessionRig& r, int k) {
                 r.odom_x_m = -0.03F * static_cast<float>(k + 1);
                 return r.tick(319.5, 239.5, 192);
               },
               30});
  s.push_back({"done, the outcome repeated", plain,
               [](SessionRig& r) {
                 reach_grasp(r);
                 r.arms = ArmPhase::holding;
                 r.grasped = true;
                 r.tick(319.5, 239.5, 192);
                 r.tick(319.5, 239.5, 192);
               },
               [](const PickupCheckpoint& c) {
                 EXPECT_FALSE(c.active);
                 EXPECT_TRUE(c.final_status.has_value());
                 EXPECT_EQ(c.controller.phase, Phase::done);
               },
               [](SessionRig& r, int) { return r.tick(319.5, 239.5, 192); }, 15});
  s.push_back({"lost: scanning for a tag never seen", plain,
               [](SessionRig& r) {
                 r.start();
                 for (int k = 0; k < 12; ++k) {
                   r.no_frame();
                   r.step();
                 }
               },
               [](const PickupCheckpoint& c) { EXPECT_TRUE(searching_as<TagSearch::Scanning>(c)); },
               [](SessionRig& r, int k) {
                 if (k >= 5) return r.tick(339.5, 239.5, 150);
                 r.no_frame();
                 return r.step();
               },
               25});
  s.push_back({"lost: waiting out an occlusion", plain,
               [](SessionRig& r) {
                 r.start();
                 for (int k = 0; k < 5; ++k) r.tick(289.5, 239.5, 120);
                 lose(r);
               },
               [](const PickupCheckpoint& c) { EXPECT_TRUE(searching_as<TagSearch::OcclusionWait>(c)); },
               [](SessionRig& r, int k) {
                 // The wait ends: reverse and turn left (30 px left of the target, 120 px).
                 r.odom_x_m = -0.05F * static_cast<float>(k);
                 r.odom_heading_rad = 0.05F * static_cast<float>(k);
                 if (k >= 16) return r.tick(300, 239.5, 110);
                 r.no_frame();
                 return r.step();
               },
               25});
  s.push_back({"lost: reversing from a tag too close", plain,
               [](SessionRig& r) {
                 r.start();
                 for (int k = 0; k < 5; ++k) r.tick(319.5, 239.5, 288);
                 lose(r);
               },
               [](const PickupCheckpoint& c) { EXPECT_TRUE(searching_as<TagSearch::Reversing>(c)); },
               [](SessionRig& r, int k) {
                 r.odom_x_m = -0.1F * static_cast<float>(k + 1);
                 r.odom_heading_rad = k > 10 ? 0.1F * static_cast<float>(k - 10) : 0.0F;
                 r.no_frame();
                 return r.step();
               },
               30});
  s.push_back({"lost: sweeping toward the side the tag left by", plain,
               [](SessionRig& r) {
                 r.start();
                 for (int k = 0; k < 5; ++k) r.tick(600, 239.5, 96);
                 lose(r);
               },
               [](const PickupCheckpoint& c) {
                 ASSERT_TRUE(searching_as<TagSearch::Sweeping>(c));
                 EXPECT_FALSE(std::get<TagSearch::Sweeping>(c.controller.search).reversing_from.has_value());
               },
               [](SessionRig& r, int k) {
                 r.odom_heading_rad = -0.1F * static_cast<float>(k);
                 if (k >= 10) return r.tick(560 - 5.0 * (k - 10), 239.5, 96 + 4.0 * (k - 10));
                 r.no_frame();
                 return r.step();
               },
               30});
  s.push_back({"lost: sweeping and reversing", plain,
               [](SessionRig& r) {
                 r.start();
                 for (int k = 0; k < 5; ++k) r.tick(560, 239.5, 200);
                 lose(r);
               },
               [](const PickupCheckpoint& c) {
                 ASSERT_TRUE(searching_as<TagSearch::Sweeping>(c));
                 EXPECT_TRUE(std::get<TagSearch::Sweeping>(c.controller.search).reversing_from.has_value());
               },
               [](SessionRig& r, int k) {
                 r.odom_x_m = -0.08F * static_cast<float>(k + 1);
                 r.odom_heading_rad = -0.1F * static_cast<float>(k);
                 r.no_frame();
                 return r.step();
               },
               30});
  s.push_back({"lost: driving back in front of the tag", plain,
               [](SessionRig& r) {
                 // Lost by the right edge: the sweep turns right to -1 rad, back across to +1 rad,
                 // and then, the tag's place known, drives back in front of it.
                 r.start();
                 for (int k = 0; k < 5; ++k) r.tick(600, 239.5, 96);
                 lose(r);
                 for (int k = 1; k <= 32; ++k) {
                   r.odom_heading_rad = k <= 11 ? -0.1F * static_cast<float>(k) : -1.1F + 0.1F * static_cast<float>(k - 11);
                   r.no_frame();
                   r.step();
                 }
               },
               [](const PickupCheckpoint& c) { EXPECT_TRUE(searching_as<TagSearch::Returning>(c)); },
               [](SessionRig& r, int k) {
                 r.odom_heading_rad = 1.0F - 0.1F * static_cast<float>(k);
                 r.odom_x_m = 0.05F * static_cast<float>(k);
                 if (k >= 12) return r.tick(339.5, 239.5, 90);
                 r.no_frame();
                 return r.step();
               },
               25});
  s.push_back({"lost: blind, no frames at all", plain,
               [](SessionRig& r) {
                 r.start();
                 for (int k = 0; k < 5; ++k) r.tick(620, 239.5, 60);
                 lose(r);
                 for (int k = 0; k < 9; ++k) r.step();  // 1.8 s without frames
               },
               [](const PickupCheckpoint& c) { EXPECT_TRUE(searching_as<TagSearch::Blind>(c)); },
               [](SessionRig& r, int k) {
                 r.odom_heading_rad = -0.1F * static_cast<float>(k);
                 if (k < 3) return r.step();
                 if (k >= 10) return r.tick(600, 239.5, 70);
                 r.no_frame();  // frames are back: the search begins again
                 return r.step();
               },
               30});
  return s;
}

/// Brings a rig to the scenario's state, restores a copy from its checkpoint (shifted by delta_us)
/// and checks that both, fed the scenario's inputs, do the same for every period.
inline void expect_resumes_alike(const CheckpointScenario& s, std::int64_t delta_us) {
  SCOPED_TRACE(s.name);
  SessionRig a(s.config);
  s.reach(a);
  s.expect(a.session.checkpoint());
  SessionRig b = restored(a, delta_us);
  // The restored session holds what the original did, moved by delta_us.
  RobotCheckpoint expected = checkpoint_of(a);
  ASSERT_TRUE(shift_times(expected, delta_us));
  EXPECT_EQ(encode_checkpoint(checkpoint_of(b)), encode_checkpoint(expected));
  int sent = 0;
  for (int k = 0; k < s.periods; ++k) {
    const PickupStep pa = s.next(a, k);
    const PickupStep pb = s.next(b, k);
    expect_same_step(pa, pb, a, b, k, delta_us);
    sent += static_cast<int>(a.out.to_robot.size() + a.out.to_operators.size());
  }
  EXPECT_GE(sent, s.periods / 2) << "the session sent (almost) nothing to compare";
}

}  // namespace fogbot::server::testing
