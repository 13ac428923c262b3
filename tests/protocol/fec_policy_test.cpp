#include <gtest/gtest.h>

#include <stdexcept>

#include "protocol/fec_policy.hpp"

namespace fogbot::protocol {
namespace {

TEST(FecPolicy, BinomialTailByHand) {
  // 1 data + 1 parity, loss 0.5: lost only if both are: 0.25.
  EXPECT_NEAR(unrecoverable_probability(1, 1, 0.5), 0.25, 1e-12);
  // 2 data, no parity, loss 0.1: 1 - 0.9^2 = 0.19.
  EXPECT_NEAR(unrecoverable_probability(2, 0, 0.1), 0.19, 1e-12);
  // 10 data + 2 parity, loss 0.1: 1 - [0.9^12 + 12 * 0.1 * 0.9^11 + 66 * 0.01 * 0.9^10]
  //   = 1 - [0.282430 + 0.376573 + 0.230128] = 0.110869.
  EXPECT_NEAR(unrecoverable_probability(10, 2, 0.1), 0.110869, 1e-6);
  EXPECT_EQ(unrecoverable_probability(10, 0, 0.0), 0.0);
  EXPECT_EQ(unrecoverable_probability(10, 5, 1.0), 1.0);
}

TEST(FecPolicy, BurstyLossByHand) {
  // 1 data + 1 parity, loss 0.1 in runs of 2: lost if the first is (0.1, stationary) and the chain
  // stays bad (1 - 1/2): 0.05, five times the independent 0.01.
  EXPECT_NEAR(unrecoverable_probability(1, 1, 0.1, 2.0), 0.05, 1e-12);
  EXPECT_NEAR(unrecoverable_probability(1, 1, 0.1, -1.0), 0.01, 1e-12);
  // A burst of 1 / (1 - loss) is independent loss: the chain's bad state lasts as long as a run of
  // independent losses.
  EXPECT_NEAR(unrecoverable_probability(10, 3, 0.1, 1.0 / 0.9), unrecoverable_probability(10, 3, 0.1), 1e-12);
  // 2 data + 1 parity (three fragments), loss 0.1 in runs of 2: to_good = 0.5, to_bad = 0.1/0.9 * 0.5
  // = 1/18. Lost if two or three are: B B B 0.1 * 0.5 * 0.5 = 0.025; B B G 0.1 * 0.5 * 0.5 = 0.025;
  // B G B 0.1 * 0.5 * 1/18 = 0.0027778; G B B 0.9 * 1/18 * 0.5 = 0.025. Sum 0.0777778.
  EXPECT_NEAR(unrecoverable_probability(2, 1, 0.1, 2.0), 0.0777778, 1e-6);
}

TEST(FecPolicy, LteBadBurstsNeedAboutOneParityPerDataFragment) {
  // lte-bad: 10 % lost in runs of 3.33 on average. With a 1 % target, 10 data fragments need 12
  // parity (the tail is 0.0178 at 10, 0.0132 at 11, 0.00977 at 12), where independent loss would
  // need 4 (0.0342 at 3, 0.00923 at 4).
  FecPolicyConfig c;
  c.unrecoverable_target = 0.01;
  EXPECT_NEAR(unrecoverable_probability(10, 10, 0.1, 3.33), 0.0178, 2e-4);
  EXPECT_NEAR(unrecoverable_probability(10, 11, 0.1, 3.33), 0.0132, 2e-4);
  EXPECT_NEAR(unrecoverable_probability(10, 12, 0.1, 3.33), 0.00977, 2e-4);
  EXPECT_EQ(parity_for(10, 0.1, 3.33, c), 12u);
  EXPECT_EQ(parity_for(10, 0.1, -1.0, c), 4u);
  // The default 0.5 % needs 15 (0.00533 at 14, 0.00393 at 15).
  EXPECT_NEAR(unrecoverable_probability(10, 15, 0.1, 3.33), 0.00393, 1e-4);
  EXPECT_EQ(parity_for(10, 0.1, 3.33, FecPolicyConfig{}), 15u);
}

TEST(FecPolicy, FewestParityBelowTheTarget) {
  FecPolicyConfig c;
  c.unrecoverable_target = 0.01;
  c.min_parity = 0;
  // Loss 0: no parity. Loss 0.1 with 10 data (n = 10 + m): the tail is 0.1109 at m = 2, 0.0342 at
  // 3, 0.00923 at 4, so m = 4 is the first below 1 %; a 0.5 % target needs m = 5 (0.00225).
  EXPECT_EQ(parity_for(10, 0.0, -1, c), 0u);
  EXPECT_NEAR(unrecoverable_probability(10, 3, 0.1), 0.0342, 1e-4);
  EXPECT_NEAR(unrecoverable_probability(10, 4, 0.1), 0.00923, 1e-5);
  EXPECT_EQ(parity_for(10, 0.1, -1, c), 4u);
  FecPolicyConfig tighter = c;
  tighter.unrecoverable_target = 0.005;
  EXPECT_EQ(parity_for(10, 0.1, -1, tighter), 5u);
  EXPECT_LE(unrecoverable_probability(10, parity_for(10, 0.1, -1, c), 0.1), c.unrecoverable_target);
  EXPECT_GT(unrecoverable_probability(10, parity_for(10, 0.1, -1, c) - 1u, 0.1), c.unrecoverable_target);
  // More loss, more parity, never fewer.
  std::uint8_t last = 0;
  for (double loss = 0.0; loss <= 0.3; loss += 0.01) {
    const std::uint8_t m = parity_for(10, loss, -1, c);
    EXPECT_GE(m, last) << loss;
    last = m;
  }
}

TEST(FecPolicy, CappedAndStartsFromTheInitialParity) {
  FecPolicyConfig c;
  c.max_parity = 6;
  c.max_overhead = 0.5;
  c.initial_parity = 2;
  EXPECT_EQ(parity_for(10, 0.9, -1, c), 5u);  // half of 10 data fragments, under max_parity 6
  EXPECT_EQ(parity_for(20, 0.9, -1, c), 6u);  // max_parity
  EXPECT_EQ(parity_for(1, 0.9, -1, c), 1u);   // ceil(0.5 * 1)
  EXPECT_EQ(parity_for(10, -1.0, -1, c), 2u); // nothing measured yet
  EXPECT_EQ(parity_for(0, 0.5, -1, c), 0u);   // no frame, no parity
}

TEST(FecPolicy, AnyLossGetsTheLeastParity) {
  const FecPolicyConfig c;  // min_parity 2
  // Loss 0.0002 with 10 data: 0 parity would already meet 0.5 % (1 - 0.9998^10 = 0.0020), but the
  // link loses something: 2. No loss at all: none.
  EXPECT_NEAR(unrecoverable_probability(10, 0, 0.0002), 0.0020, 1e-4);
  EXPECT_LT(unrecoverable_probability(10, 0, 0.0002), c.unrecoverable_target);
  EXPECT_EQ(parity_for(10, 0.0002, -1, c), 2u);
  EXPECT_EQ(parity_for(10, 0.0, -1, c), 0u);
  // Never above the cap: 1 data fragment at max_overhead 0.5 allows ceil(0.5) = 1.
  FecPolicyConfig small = c;
  small.max_overhead = 0.5;
  EXPECT_EQ(parity_for(1, 0.001, -1, small), 1u);
}

TEST(FecPolicy, BadConfigRejected) {
  FecPolicyConfig c;
  c.unrecoverable_target = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = FecPolicyConfig{};
  c.max_parity = 33;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = FecPolicyConfig{};
  c.initial_parity = static_cast<std::uint8_t>(c.max_parity + 1);
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = FecPolicyConfig{};
  c.min_parity = static_cast<std::uint8_t>(c.max_parity + 1);
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = FecPolicyConfig{};
  c.max_overhead = -0.1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  EXPECT_NO_THROW(FecPolicyConfig{}.validate());
}

}  // namespace
}  // namespace fogbot::protocol
