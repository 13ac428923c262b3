#include <gtest/gtest.h>

#include "console/core/view.hpp"

namespace fogbot::console {
namespace {

void expect_inside(const Rect& outer, const Rect& inner, const char* name) {
  if (inner.empty()) return;
  EXPECT_TRUE(outer.contains(inner)) << name;
}

TEST(Layout, EveryPanelFitsAt80x24) {
  const auto l = compute_layout(80, 24);
  const Rect screen{0, 0, 80, 24};
  EXPECT_FALSE(l.too_small);
  for (const auto& [rect, name] : {std::pair{l.title, "title"}, {l.link, "link"},
                                   {l.robot, "robot"}, {l.pickup, "pickup"}, {l.camera, "camera"},
                                   {l.events, "events"}, {l.help, "help"}}) {
    expect_inside(screen, rect, name);
  }
  // Link 7 rows, robot 7, pickup 6 below a title line: 1 + 20 = 21, events the last 3 rows.
  EXPECT_EQ(l.link.height, 7);
  EXPECT_EQ(l.robot.height, 7);
  EXPECT_EQ(l.pickup.height, 6);
  EXPECT_EQ(l.events.y, 21);
  EXPECT_EQ(l.events.height, 3);
  EXPECT_GE(l.camera.width, 40);  // 80 - 38
  EXPECT_GE(l.camera.height, 16);
  const Rect panels[] = {l.title, l.link, l.robot, l.pickup, l.camera, l.events};
  for (std::size_t i = 0; i < 6; ++i) {
    for (std::size_t j = i + 1; j < 6; ++j) EXPECT_FALSE(panels[i].overlaps(panels[j])) << i << j;
  }
}

TEST(Layout, LargerTerminalsGrowTheCameraAndEvents) {
  const auto small = compute_layout(80, 24);
  const auto big = compute_layout(200, 60);
  EXPECT_GT(big.camera.width, small.camera.width);
  EXPECT_GT(big.camera.height, 2 * small.camera.height);  // 49 rows against 20
  EXPECT_GT(big.events.height, small.events.height);
  EXPECT_TRUE((Rect{0, 0, 200, 60}).contains(big.events));
}

TEST(Layout, TinyTerminalIsFlaggedAndStaysInBounds) {
  const auto l = compute_layout(40, 10);
  EXPECT_TRUE(l.too_small);
  EXPECT_TRUE(l.camera.empty());
  EXPECT_LE(l.link.y + l.link.height, 10);
  EXPECT_GE(l.robot.height, 0);
  const auto zero = compute_layout(0, 0);
  EXPECT_TRUE(zero.too_small);
}

TEST(ConsoleView, EventsAreBounded) {
  ConsoleView view;
  for (int i = 0; i < 100; ++i) view.add_event("event " + std::to_string(i));
  EXPECT_EQ(view.events.size(), ConsoleView::kMaxEvents);
  EXPECT_EQ(view.events.back(), "event 99");
}

TEST(LinkWarning, SaysWhatIsWrong) {
  LinkSnapshot s;
  s.health = LinkHealth::good;
  EXPECT_EQ(link_warning(s), "");
  s.health = LinkHealth::lost;
  EXPECT_EQ(link_warning(s), "LINK LOST");
  s.health = LinkHealth::degraded;
  s.loss = 0.12;
  s.rtt_p99_ms = 350;
  s.silence_ms = 40;
  EXPECT_EQ(link_warning(s), "LINK DEGRADED: loss 12% p99 350 ms silent 40 ms");
}

TEST(RelayMoveLine, NamesTheRobotTheNodesAndTheCause) {
  EXPECT_EQ(relay_move_line(10, 1, "silence", 2, "127.0.0.1:47101"),
            "relay moved: robot 10 now via node 2 at 127.0.0.1:47101 (left node 1: silence)");
}

TEST(LinkHealthEvent, SpeaksOnChangesOnly) {
  LinkSnapshot s;
  s.health = LinkHealth::good;
  EXPECT_FALSE(link_health_event(LinkHealth::unknown, s));  // the first good is no news
  EXPECT_FALSE(link_health_event(LinkHealth::good, s));     // no change
  s.health = LinkHealth::lost;
  EXPECT_EQ(link_health_event(LinkHealth::good, s), "LINK LOST: nothing from the server");
  s.health = LinkHealth::good;
  EXPECT_EQ(link_health_event(LinkHealth::lost, s), "link good again");
  s.health = LinkHealth::degraded;
  s.loss = 0.12;
  s.rtt_p99_ms = 350;
  s.silence_ms = 40;
  EXPECT_EQ(link_health_event(LinkHealth::good, s), "LINK DEGRADED: loss 12% p99 350 ms silent 40 ms");
}

}  // namespace
}  // namespace fogbot::console
