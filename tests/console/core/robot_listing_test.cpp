// fogbot-console --list's decisions: whom to ask, which page, when to start over, when to give up;
// and the table it prints.
#include "console/core/robot_listing.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace fogbot::console {
namespace {

ListQueryConfig two_nodes() {
  ListQueryConfig c;
  c.nodes = 2;
  c.answer_timeout_us = 1'000'000;
  c.resend_us = 250'000;
  c.max_restarts = 3;
  return c;
}

RobotRow row(std::uint32_t robot, std::uint32_t node) { return RobotRow{robot, node, "online", 12.5, 40}; }

// A page of `count` rows for robots first+1 .. first+count.
ListPage page(std::uint32_t request_id, std::uint16_t first, std::uint16_t total, std::uint16_t count) {
  ListPage p{request_id, first, total, {}};
  for (std::uint16_t i = 0; i < count; ++i) p.rows.push_back(row(first + i + 1u, 2));
  return p;
}

TEST(ListQuery, AsksOnlyOnceTheNodeAcceptedThenPageAfterPage) {
  ListQuery q(two_nodes(), 100, 0);
  EXPECT_FALSE(q.tick(0).request);  // not registered yet
  q.on_heard(10'000);
  q.on_hello_result(true, "", 10'000);
  ListStep s = q.tick(20'000);
  ASSERT_TRUE(s.request);
  EXPECT_EQ(*s.request, (PageRequest{100, 0}));
  // 100 robots, 64 a page: the first page holds 0..63, then 64 is asked for at once.
  q.on_page(page(100, 0, 100, 64), 30'000);
  s = q.tick(40'000);
  ASSERT_TRUE(s.request);
  EXPECT_EQ(*s.request, (PageRequest{100, 64}));
  EXPECT_FALSE(s.done);
  q.on_page(page(100, 64, 100, 36), 50'000);
  s = q.tick(60'000);
  EXPECT_TRUE(s.done);
  EXPECT_FALSE(s.request);
  ASSERT_EQ(q.rows().size(), 100u);
  EXPECT_EQ(q.rows()[0].robot_id, 1u);
  EXPECT_EQ(q.rows()[99].robot_id, 100u);
}

TEST(ListQuery, AnEmptyFleetIsACompleteList) {
  ListQuery q(two_nodes(), 1, 0);
  q.on_heard(0);
  q.on_hello_result(true, "", 0);
  ASSERT_TRUE(q.tick(0).request);
  q.on_page(page(1, 0, 0, 0), 5'000);
  EXPECT_TRUE(q.tick(10'000).done);
  EXPECT_TRUE(q.rows().empty());
}

TEST(ListQuery, ALostAnswerIsAskedForAgainAfterTheResendTime) {
  ListQuery q(two_nodes(), 7, 0);
  q.on_heard(0);
  q.on_hello_result(true, "", 0);
  ASSERT_TRUE(q.tick(0).request);
  q.on_heard(100'000);  // pongs keep coming, the page does not
  EXPECT_FALSE(q.tick(249'999).request);
  const ListStep s = q.tick(250'000);
  ASSERT_TRUE(s.request);
  EXPECT_EQ(*s.request, (PageRequest{7, 0}));
}

TEST(ListQuery, PagesOfAnOlderRequestAreIgnored) {
  ListQuery q(two_nodes(), 7, 0);
  q.on_heard(0);
  q.on_hello_result(true, "", 0);
  q.tick(0);
  q.on_page(page(6, 0, 1, 1), 1'000);
  EXPECT_FALSE(q.complete());
}

TEST(ListQuery, AListThatChangesWhilePagingStartsOverWithANewRequest) {
  ListQuery q(two_nodes(), 7, 0);
  q.on_heard(0);
  q.on_hello_result(true, "", 0);
  q.tick(0);
  q.on_page(page(7, 0, 100, 64), 1'000);
  q.on_page(page(7, 64, 101, 37), 2'000);  // a robot came in between
  const ListStep s = q.tick(3'000);
  ASSERT_TRUE(s.request);
  EXPECT_EQ(*s.request, (PageRequest{8, 0}));
  EXPECT_FALSE(q.complete());
}

TEST(ListQuery, OutOfStartOversItTakesTheNewestTotal) {
  ListQueryConfig c = two_nodes();
  c.max_restarts = 0;
  ListQuery q(c, 7, 0);
  q.on_heard(0);
  q.on_hello_result(true, "", 0);
  q.tick(0);
  q.on_page(page(7, 0, 3, 2), 1'000);
  q.on_page(page(7, 2, 2, 0), 2'000);  // the third robot left: the list is the two rows held
  EXPECT_TRUE(q.tick(3'000).done);
  EXPECT_EQ(q.rows().size(), 2u);
}

TEST(ListQuery, ARefusingNodeIsGivenUpAndTheNextAsked) {
  ListQuery q(two_nodes(), 7, 0);
  q.on_heard(5'000);
  q.on_hello_result(false, "robot_unknown", 5'000);
  ListStep s = q.tick(10'000);
  ASSERT_TRUE(s.move_to);
  EXPECT_EQ(*s.move_to, 1u);
  EXPECT_FALSE(s.gave_up);
  ASSERT_EQ(q.failures().size(), 1u);
  EXPECT_EQ(q.failures()[0], (NodeFailure{0, "refused (robot_unknown)"}));
  // Node 1 is asked with a new request id.
  q.on_heard(20'000);
  q.on_hello_result(true, "", 20'000);
  s = q.tick(30'000);
  ASSERT_TRUE(s.request);
  EXPECT_EQ(s.request->request_id, 8u);
}

TEST(ListQuery, WhenNoNodeAnswersItGivesUp) {
  ListQuery q(two_nodes(), 7, 0);
  // Node 0 never answers: given up 1 s after the start; node 1 answers and falls silent.
  EXPECT_FALSE(q.tick(1'000'000).move_to);
  ASSERT_TRUE(q.tick(1'000'001).move_to);
  q.on_heard(1'100'000);
  q.on_hello_result(true, "", 1'100'000);
  EXPECT_FALSE(q.tick(2'100'000).gave_up);
  const ListStep s = q.tick(2'100'001);
  EXPECT_TRUE(s.gave_up);
  EXPECT_FALSE(s.move_to);
  ASSERT_EQ(q.failures().size(), 2u);
  EXPECT_EQ(q.failures()[0], (NodeFailure{0, "no answer"}));
  EXPECT_EQ(q.failures()[1], (NodeFailure{1, "fell silent"}));
  EXPECT_TRUE(q.tick(5'000'000).gave_up);  // and stays given up
}

TEST(ListQuery, ASingleNodeIsAskedOnce) {
  ListQueryConfig c = two_nodes();
  c.nodes = 1;
  ListQuery q(c, 7, 0);
  EXPECT_TRUE(q.tick(1'000'001).gave_up);
}

TEST(ListQuery, RefusesABadConfiguration) {
  ListQueryConfig c = two_nodes();
  c.nodes = 0;
  EXPECT_THROW(ListQuery(c, 1, 0), std::invalid_argument);
  c = two_nodes();
  c.answer_timeout_us = 0;
  EXPECT_THROW(ListQuery(c, 1, 0), std::invalid_argument);
  c = two_nodes();
  c.resend_us = -1;
  EXPECT_THROW(ListQuery(c, 1, 0), std::invalid_argument);
  c = two_nodes();
  c.max_restarts = -1;
  EXPECT_THROW(ListQuery(c, 1, 0), std::invalid_argument);
}

TEST(RobotTable, OneLinePerRobotWithDashesForOneAttachedNowhere) {
  const std::vector<RobotRow> rows{RobotRow{10, 2, "online", 12.34, 45}, RobotRow{11, 0, "offline", 0, 0}};
  EXPECT_EQ(format_robot_table(rows),
            "robot       node        state    rtt_ms  last heard\n"
            "10          2           online     12.3  0.04 s ago\n"
            "11          -           offline       -  -\n");
}

}  // namespace
}  // namespace fogbot::console
