// The world's behaviour fingerprint (world_trace.hpp): equal for equal seeds in one process, every
// run reaches what it is meant to exercise, and a different seed or scene changes it.
#include <stdexcept>

#include <gtest/gtest.h>

#include "tests/sim/world_trace.hpp"

namespace fogbot::sim::trace {
namespace {

TEST(WorldTrace, SameSeedSameFingerprintInEveryScene) {
  // Two worlds with one seed, run one after the other in one process, hash bit-identically: each
  // world keeps its own random generators and ODE's global one (World::step saves and restores it).
  for (const std::string& scene : scene_names()) {
    const TraceHashes first = run_trace(scene, 3, 6.0);
    const TraceHashes second = run_trace(scene, 3, 6.0);
    EXPECT_EQ(first, second) << to_string(first) << "\n" << to_string(second);
    // 6 s at 15 Hz: frames at 0, 66.7 ms, ... 5.933 s = 90 frames; the 6 steps of the pattern take
    // 30 ms, so 6 s are 200 patterns = 1200 steps.
    EXPECT_EQ(first.frames_rendered, 90u) << scene;
    EXPECT_EQ(first.steps, 1200u) << scene;
  }
}

TEST(WorldTrace, ScriptsReachTheGraspAidAndThePushes) {
  // table: the grasp starts at 1 s and the hands close by about 1 + 1.5 + 1.0 = 3.5 s; carrier: the
  // person arrives at the spot at about 2 s, the grasp starts at 3.5 s and closes by about 6 s.
  // Random pushes every 1..2 s (table) and 0.8..1.6 s (floor), plus one explicit push at 3 s (table).
  const TraceHashes table = run_trace("table", 1, 7.0);
  EXPECT_EQ(table.attachments, 1u) << to_string(table);
  EXPECT_GE(table.pushes, 4u);
  const TraceHashes carrier = run_trace("carrier", 1, 7.0);
  EXPECT_EQ(carrier.attachments, 1u) << to_string(carrier);
  EXPECT_GE(run_trace("floor", 1, 4.0).pushes, 2u);
  EXPECT_EQ(run_trace("external", 1, 4.0).pushes, 0u);
}

TEST(WorldTrace, SeedAndSceneChangeTheFingerprint) {
  const TraceHashes a = run_trace("floor", 1, 3.0);
  const TraceHashes b = run_trace("floor", 2, 3.0);
  EXPECT_NE(a.truth, b.truth);
  EXPECT_NE(a.sensors, b.sensors);
  EXPECT_NE(a.frames, b.frames);  // the camera noise is seeded too
  EXPECT_NE(run_trace("table", 1, 3.0).truth, run_trace("carrier", 1, 3.0).truth);
  EXPECT_THROW(run_trace("moon", 1, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::sim::trace
