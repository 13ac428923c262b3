// fogbot-netem's command line (sim/network/netem_cli.hpp): values, the back profile's default, and
// every bad flag or value refused with exit status 2 and its reason.
#include "sim/network/netem_cli.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace fogbot::netsim {
namespace {

struct Parsed {
  std::optional<int> status;
  std::string out, err;
};

Parsed parse(NetemCommandLine& command_line, std::vector<const char*> args) {
  args.insert(args.begin(), "fogbot-netem");
  std::ostringstream out, err;
  Parsed p;
  p.status = command_line.parse(static_cast<int>(args.size()), args.data(), out, err);
  p.out = out.str();
  p.err = err.str();
  return p;
}

TEST(NetemArgs, ParsesFlagsAndDefaultsTheBackProfile) {
  NetemCommandLine command_line;
  ASSERT_EQ(parse(command_line, {"--listen", "127.0.0.1:9000", "--upstream", "127.0.0.1:9001", "--profile",
                                 "lte-bad", "--seed", "7", "--report", "r.json"})
                .status,
            std::nullopt);
  const NetemOptions& options = command_line.options();
  EXPECT_EQ(options.listen, "127.0.0.1:9000");
  EXPECT_DOUBLE_EQ(options.forward.delay_ms, 150);
  EXPECT_DOUBLE_EQ(options.back.delay_ms, 150);  // --profile-back defaults to --profile
  EXPECT_EQ(options.back_spec, "lte-bad");
  EXPECT_EQ(options.seed, 7u);
  EXPECT_EQ(options.report_path.value_or(""), "r.json");
  NetemCommandLine split;
  ASSERT_EQ(parse(split, {"--profile", "lan", "--profile-back", "delay=5"}).status, std::nullopt);
  EXPECT_DOUBLE_EQ(split.options().back.delay_ms, 5);
  NetemCommandLine defaults;
  ASSERT_EQ(parse(defaults, {}).status, std::nullopt);
  EXPECT_EQ(defaults.options().listen, "127.0.0.1:47101");
  EXPECT_EQ(defaults.options().upstream, "127.0.0.1:47100");
  EXPECT_EQ(defaults.options().max_pending, 20'000u);
  EXPECT_FALSE(defaults.options().report_path.has_value());
}

TEST(NetemArgs, HelpListsTheFlagsAndThePresets) {
  NetemCommandLine command_line;
  const Parsed p = parse(command_line, {"--help"});
  EXPECT_EQ(p.status, 0);
  for (const char* text : {"--listen", "127.0.0.1:47101", "--upstream", "--profile-back", "--seed", "--max-pending",
                           "20000", "--report", "lte-bad", "satellite-ish"}) {
    EXPECT_NE(p.out.find(text), std::string::npos) << text;
  }
}

TEST(NetemArgs, BadFlagsAreUsageErrors) {
  using Args = std::vector<const char*>;
  for (const Args& args : {Args{"--bogus"}, Args{"--listen"}, Args{"--listen", "nowhere"},
                           Args{"--upstream", "127.0.0.1:0"}, Args{"--profile", "lte-worse"},
                           Args{"--seed", "-3"}, Args{"--seed", "x"}, Args{"--max-pending", "0"},
                           Args{"--max-pending", "-1"}, Args{"--report", "/nonexistent/dir/r.json"}}) {
    NetemCommandLine command_line;
    const Parsed p = parse(command_line, args);
    EXPECT_EQ(p.status, 2) << args[0];
    EXPECT_NE(p.err.find(args[0]), std::string::npos) << p.err;  // the reason names the flag
  }
}

}  // namespace
}  // namespace fogbot::netsim
