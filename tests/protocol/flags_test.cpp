#include <gtest/gtest.h>

#include <sstream>

#include "protocol/flags.hpp"

namespace fogbot::protocol {
namespace {

struct Args {
  std::vector<std::string> text;
  std::vector<char*> argv;
  explicit Args(std::vector<std::string> t) : text(std::move(t)) {
    for (auto& s : text) argv.push_back(s.data());
  }
  int argc() { return static_cast<int>(argv.size()); }
};

class FlagsTest : public ::testing::Test {
 protected:
  std::string name = "x";
  double rate = 5;
  std::int64_t count = 3;
  std::uint32_t id = 7;
  bool verbose = false;
  Flags flags{"prog", "A test program."};
  std::ostringstream out, err;
  void SetUp() override {
    flags.add("name", &name, "a name");
    flags.add("rate-hz", &rate, "a rate");
    flags.add("count", &count, "a count");
    flags.add("id", &id, "an id");
    flags.add("verbose", &verbose, "talk more");
  }
  Flags::Outcome run(std::vector<std::string> a) {
    a.insert(a.begin(), "prog");
    Args args(a);
    return flags.parse(args.argc(), args.argv.data(), out, err);
  }
};

TEST_F(FlagsTest, ParsesBothForms) {
  EXPECT_EQ(run({"--name", "y", "--rate-hz=2.5", "--count", "-4", "--id", "9", "--verbose"}), Flags::Outcome::run);
  EXPECT_EQ(name, "y");
  EXPECT_DOUBLE_EQ(rate, 2.5);
  EXPECT_EQ(count, -4);
  EXPECT_EQ(id, 9u);
  EXPECT_TRUE(verbose);
}

TEST_F(FlagsTest, HelpListsEveryFlagWithDefaults) {
  EXPECT_EQ(run({"--help"}), Flags::Outcome::help);
  for (const char* f : {"--name", "--rate-hz", "--count", "--id", "--verbose", "(default 5)", "A test program."}) {
    EXPECT_NE(out.str().find(f), std::string::npos) << f;
  }
  EXPECT_EQ(Flags::exit_status(Flags::Outcome::help), 0);
}

TEST_F(FlagsTest, BadFlagsAreErrors) {
  EXPECT_EQ(run({"--nope"}), Flags::Outcome::error);
  EXPECT_NE(err.str().find("unknown flag --nope"), std::string::npos);
  EXPECT_EQ(run({"--rate-hz", "fast"}), Flags::Outcome::error);
  EXPECT_EQ(run({"--rate-hz", "nan"}), Flags::Outcome::error);
  EXPECT_EQ(run({"--id", "-1"}), Flags::Outcome::error);
  EXPECT_EQ(run({"--count"}), Flags::Outcome::error);
  EXPECT_EQ(run({"--verbose=yes"}), Flags::Outcome::error);
  EXPECT_EQ(run({"stray"}), Flags::Outcome::error);
  EXPECT_EQ(Flags::exit_status(Flags::Outcome::error), 2);
}

}  // namespace
}  // namespace fogbot::protocol
