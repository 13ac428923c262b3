// Link profiles (sim/network/profile.hpp): validation, presets, the spec's text form.
#include "sim/network/profile.hpp"

#include <gtest/gtest.h>

#include "sim/network/impairment.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace fogbot::netsim {
namespace {

TEST(ProfileValidate, AcceptsDefaultsAndEveryPreset) {
  EXPECT_NO_THROW(validate(Profile{}));
  for (auto name : preset_names()) EXPECT_NO_THROW(validate(preset(name))) << name;
}

TEST(ProfileValidate, RejectsOutOfRangeValues) {
  auto rejects = [](auto mutate) {
    Profile p;
    mutate(p);
    EXPECT_THROW(validate(p), std::invalid_argument);
    EXPECT_THROW(Impairment(p, 1), std::invalid_argument);
  };
  rejects([](Profile& p) { p.delay_ms = -1; });
  rejects([](Profile& p) { p.delay_ms = std::nan(""); });
  rejects([](Profile& p) { p.jitter_ms = std::numeric_limits<double>::infinity(); });
  rejects([](Profile& p) { p.delay_ms = 4e6; });  // over one hour
  rejects([](Profile& p) { p.loss_pct = 100.5; });
  rejects([](Profile& p) { p.loss_correlation_pct = -3; });
  rejects([](Profile& p) { p.duplicate_pct = 101; });
  rejects([](Profile& p) { p.ge_p_pct = 200; });
  rejects([](Profile& p) { p.ge_k_pct = -0.1; });
  rejects([](Profile& p) { p.rate_kbps = 0.5; });  // below 1 kbit/s but not 0
  rejects([](Profile& p) { p.rate_kbps = -10; });
  rejects([](Profile& p) { p.queue_limit_packets = 0; });
  rejects([](Profile& p) { p.distribution = static_cast<Distribution>(17); });
}

TEST(ProfileValidate, RejectsInconsistentCombinations) {
  Profile reorder_without_delay;
  reorder_without_delay.reorder_pct = 10;  // netem refuses this too
  EXPECT_THROW(validate(reorder_without_delay), std::invalid_argument);

  Profile both_loss_models;
  both_loss_models.loss_pct = 1;
  both_loss_models.gilbert_elliott = true;
  EXPECT_THROW(validate(both_loss_models), std::invalid_argument);
}

TEST(Preset, MatchesTheNetworksTable) {
  // docs/netsim.md "Presets".
  EXPECT_DOUBLE_EQ(preset("lan").delay_ms, 0.2);
  EXPECT_DOUBLE_EQ(preset("lan").jitter_ms, 0.1);
  EXPECT_DOUBLE_EQ(preset("lan").loss_pct, 0);
  EXPECT_DOUBLE_EQ(preset("wifi").delay_ms, 20);
  EXPECT_TRUE(preset("wifi").gilbert_elliott);
  auto lte = preset("lte");
  EXPECT_GE(lte.delay_ms, 40);
  EXPECT_LE(lte.delay_ms, 60);
  EXPECT_DOUBLE_EQ(lte.jitter_ms, 20);
  EXPECT_GE(lte.loss_pct, 1);
  EXPECT_LE(lte.loss_pct, 2);
  auto bad = preset("lte-bad");
  EXPECT_DOUBLE_EQ(bad.delay_ms, 150);
  EXPECT_DOUBLE_EQ(bad.jitter_ms, 60);
  EXPECT_TRUE(bad.gilbert_elliott);
  // Stationary Gilbert-Elliott loss with 1-h = 100 %, 1-k = 0: p / (p + r) = 10 %.
  EXPECT_NEAR(bad.ge_p_pct / (bad.ge_p_pct + bad.ge_r_pct), 0.10, 1e-9);
  EXPECT_GT(bad.reorder_pct, 0);
  EXPECT_DOUBLE_EQ(preset("satellite-ish").delay_ms, 600);
  EXPECT_DOUBLE_EQ(preset("satellite-ish").loss_pct, 0.2);
}

TEST(Preset, UnknownNameThrows) {
  EXPECT_THROW(preset("5g"), std::invalid_argument);
  EXPECT_THROW(preset(""), std::invalid_argument);
  EXPECT_THROW(preset("LTE"), std::invalid_argument);  // names are case sensitive
}

TEST(ParseProfile, PresetNameAndCustomValues) {
  EXPECT_DOUBLE_EQ(parse_profile("lte-bad").delay_ms, 150);
  auto p = parse_profile("delay=40,jitter=20,loss=1.5,loss_correlation=25,duplicate=1,reorder=3,"
                         "rate=800,queue=50,distribution=pareto");
  EXPECT_DOUBLE_EQ(p.delay_ms, 40);
  EXPECT_DOUBLE_EQ(p.jitter_ms, 20);
  EXPECT_DOUBLE_EQ(p.loss_pct, 1.5);
  EXPECT_DOUBLE_EQ(p.loss_correlation_pct, 25);
  EXPECT_DOUBLE_EQ(p.duplicate_pct, 1);
  EXPECT_DOUBLE_EQ(p.reorder_pct, 3);
  EXPECT_DOUBLE_EQ(p.rate_kbps, 800);
  EXPECT_EQ(p.queue_limit_packets, 50u);
  EXPECT_EQ(p.distribution, Distribution::pareto);
}

TEST(ParseProfile, UnitsAndOverridesOfAPreset) {
  // 0.04 s = 40 ms; 2 mbit = 2000 kbit/s; 1.5 % = 1.5.
  auto p = parse_profile(" lte , delay=0.04s, jitter=5000us, loss=1.5%, rate=2mbit ");
  EXPECT_DOUBLE_EQ(p.delay_ms, 40);
  EXPECT_DOUBLE_EQ(p.jitter_ms, 5);
  EXPECT_DOUBLE_EQ(p.loss_pct, 1.5);
  EXPECT_DOUBLE_EQ(p.loss_correlation_pct, 25);  // kept from the lte preset
  EXPECT_DOUBLE_EQ(p.rate_kbps, 2000);
  // Setting random loss on a Gilbert-Elliott preset switches the model; ge_* switches it back.
  EXPECT_FALSE(parse_profile("lte-bad,loss=5").gilbert_elliott);
  auto ge = parse_profile("lte,ge_p=1,ge_r=20");
  EXPECT_TRUE(ge.gilbert_elliott);
  EXPECT_DOUBLE_EQ(ge.loss_pct, 0);
  EXPECT_DOUBLE_EQ(ge.ge_h_pct, 100);  // default 1-h
}

TEST(ParseProfile, RejectsBadSpecs) {
  for (const char* spec : {"", "  ", "delay=", "delay=abc", "delay=40x", "lossy=3", "delay=40,lte",
                           "delay=40,,jitter=1", "loss=120", "reorder=5", "queue=0", "queue=2.5",
                           "distribution=cauchy", "nosuchpreset", "delay=-1"}) {
    EXPECT_THROW(parse_profile(spec), std::invalid_argument) << spec;
  }
}

TEST(ParseProfile, DescribeRoundTrips) {
  for (auto name : preset_names()) {
    Profile p = preset(name);
    Profile q = parse_profile(describe(p));
    EXPECT_EQ(describe(q), describe(p)) << name;
    EXPECT_DOUBLE_EQ(q.ge_p_pct, p.ge_p_pct) << name;  // shortest round-trip formatting is exact
  }
}

}  // namespace
}  // namespace fogbot::netsim
