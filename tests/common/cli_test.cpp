#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <vector>

#include "common/cli.hpp"

namespace fogbot::cli {
namespace {

struct Parsed {
  std::optional<int> status;
  std::string out, err;
};

Parsed parse(Program& program, std::vector<const char*> args) {
  args.insert(args.begin(), "prog");
  std::ostringstream out, err;
  Parsed p;
  p.status = program.parse(static_cast<int>(args.size()), args.data(), out, err);
  p.out = out.str();
  p.err = err.str();
  return p;
}

struct Fixture {
  Program program{"prog", "A test program."};
  double rate_hz = 5;
  std::string name = "none";
  bool quiet = false;
  Fixture() {
    program.app.add_option("--rate-hz", rate_hz, "loop rate")->check(CLI::Range(0.5, 50.0));
    program.app.add_option("--name", name, "a name");
    program.app.add_flag("--quiet", quiet, "say less");
  }
};

TEST(Program, ValuesInBothSpellingsAndSwitches) {
  Fixture f;
  const auto p = parse(f.program, {"--rate-hz", "10", "--name=robot", "--quiet"});
  EXPECT_FALSE(p.status.has_value());
  EXPECT_DOUBLE_EQ(f.rate_hz, 10);
  EXPECT_EQ(f.name, "robot");
  EXPECT_TRUE(f.quiet);
}

TEST(Program, HelpListsEveryOptionWithItsDefaultAndExitsZero) {
  Fixture f;
  const auto p = parse(f.program, {"--help"});
  ASSERT_EQ(p.status, 0);
  EXPECT_NE(p.out.find("A test program."), std::string::npos);
  for (const char* text : {"--rate-hz", "loop rate", "5", "--name", "none", "--quiet"}) {
    EXPECT_NE(p.out.find(text), std::string::npos) << text;
  }
}

TEST(Program, AnUnknownFlagABadNumberAndAValueOutOfRangeExitTwoNamingTheFlag) {
  for (const auto& [args, named] : std::vector<std::pair<std::vector<const char*>, std::string>>{
           {{"--no-such-flag"}, "--no-such-flag"},
           {{"--rate-hz", "fast"}, "--rate-hz"},
           {{"--rate-hz", "100"}, "--rate-hz"},
           {{"--rate-hz"}, "--rate-hz"}}) {
    Fixture f;
    const auto p = parse(f.program, args);
    ASSERT_EQ(p.status, kBadUsage) << named;
    EXPECT_NE(p.err.find(named), std::string::npos) << p.err;
    EXPECT_EQ(p.err.rfind("prog: ", 0), 0u) << p.err;  // the program's name first
  }
}

TEST(Program, AnUnknownFlagIsNamedBeforeAMissingRequiredOne) {
  Program program("prog", "");
  std::string key;
  program.app.add_option("--key", key, "the key")->required();
  auto p = parse(program, {"--kye", "x"});
  ASSERT_EQ(p.status, kBadUsage);
  EXPECT_NE(p.err.find("--kye"), std::string::npos) << p.err;
  Program second("prog", "");
  second.app.add_option("--key", key, "the key")->required();
  p = parse(second, {});
  ASSERT_EQ(p.status, kBadUsage);
  EXPECT_NE(p.err.find("--key is required"), std::string::npos) << p.err;
}

TEST(Program, ARefusedConfigurationExitsTwoWithItsReason) {
  Program program("prog", "");
  std::ostringstream err;
  EXPECT_EQ(program.refuse(std::invalid_argument("--keys is required"), err), kBadUsage);
  EXPECT_EQ(err.str(), "prog: --keys is required\n");
}

}  // namespace
}  // namespace fogbot::cli
