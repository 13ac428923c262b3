#include <gtest/gtest.h>

#include <memory>

#include "server/vision/latest_slot.hpp"

namespace fogbot::server::vision {
namespace {

TEST(LatestSlot, EmptySlotGivesNothing) {
  LatestSlot<int> slot;
  EXPECT_TRUE(slot.empty());
  EXPECT_FALSE(slot.take().has_value());
  EXPECT_EQ(slot.replaced(), 0u);
}

TEST(LatestSlot, NewestValueWinsAndReplacementsAreCounted) {
  // put 1, 2, 3 without a take: 2 replacements, take gives 3, then the slot is empty.
  LatestSlot<int> slot;
  EXPECT_FALSE(slot.put(1));
  EXPECT_TRUE(slot.put(2));
  EXPECT_TRUE(slot.put(3));
  EXPECT_EQ(slot.replaced(), 2u);
  EXPECT_EQ(slot.puts(), 3u);
  const auto value = slot.take();
  ASSERT_TRUE(value.has_value());
  EXPECT_EQ(*value, 3);
  EXPECT_TRUE(slot.empty());
  EXPECT_FALSE(slot.take().has_value());
}

TEST(LatestSlot, PutAfterTakeIsNotADrop) {
  // put 1, take, put 2: nothing was replaced.
  LatestSlot<int> slot;
  slot.put(1);
  ASSERT_EQ(slot.take().value_or(-1), 1);
  EXPECT_FALSE(slot.put(2));
  EXPECT_EQ(slot.replaced(), 0u);
  EXPECT_EQ(slot.take().value_or(-1), 2);
}

TEST(LatestSlot, HoldsMoveOnlyValuesAndReleasesTheReplacedOne) {
  // The replaced value is destroyed at once: memory stays bounded by one value.
  LatestSlot<std::unique_ptr<int>> slot;
  slot.put(std::make_unique<int>(10));
  slot.put(std::make_unique<int>(20));
  const auto value = slot.take();
  ASSERT_TRUE(value.has_value());
  EXPECT_EQ(**value, 20);

  LatestSlot<std::shared_ptr<int>> shared_slot;
  auto a = std::make_shared<int>(1);
  const std::weak_ptr<int> watch = a;
  shared_slot.put(std::move(a));
  shared_slot.put(std::make_shared<int>(2));
  EXPECT_TRUE(watch.expired());
}

}  // namespace
}  // namespace fogbot::server::vision
