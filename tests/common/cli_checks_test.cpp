// Checks of command-line values (common/cli_checks.hpp): output paths, in a fresh temporary folder,
// and unsigned integers.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "common/cli.hpp"
#include "common/cli_checks.hpp"

namespace fogbot::cli {
namespace {

namespace fs = std::filesystem;

struct TempFolder {
  TempFolder() {
    std::string pattern = (fs::temp_directory_path() / "fogbot-cli-paths-XXXXXX").string();
    path = ::mkdtemp(pattern.data());
  }
  ~TempFolder() { fs::remove_all(path); }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
  fs::path path;
};

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(CliChecks, AFileInAnExistingFolderCanBeWrittenNotOneInAMissingFolderOrAFolder) {
  TempFolder temp;
  EXPECT_EQ(why_not_writable_file(temp / "report.json"), "");
  EXPECT_TRUE(contains(why_not_writable_file(temp / "missing/report.json"), "does not exist"));
  EXPECT_TRUE(contains(why_not_writable_file(temp.path.string()), "is a folder"));
  EXPECT_EQ(why_not_writable_file(""), "empty path");
  std::ofstream(temp / "old.json") << "{}";
  EXPECT_EQ(why_not_writable_file(temp / "old.json"), "");  // overwritten
  EXPECT_TRUE(fs::exists(temp / "old.json"));
  EXPECT_FALSE(fs::exists(temp / "report.json"));  // the check creates nothing
}

TEST(CliChecks, ReadOnlyFilesAndFoldersAreRefused) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes anywhere";
  TempFolder temp;
  std::ofstream(temp / "locked.json") << "{}";
  ::chmod((temp / "locked.json").c_str(), 0444);
  EXPECT_TRUE(contains(why_not_writable_file(temp / "locked.json"), "not writable"));
  fs::create_directory(temp / "locked");
  ::chmod((temp / "locked").c_str(), 0555);
  EXPECT_TRUE(contains(why_not_writable_file(temp / "locked/report.json"), "not writable"));
  EXPECT_TRUE(contains(why_not_writable_directory(temp / "locked/frames/a"), "not writable"));
  ::chmod((temp / "locked").c_str(), 0755);
}

TEST(CliChecks, AFolderExistsOrCanBeCreatedUnderAnExistingOne) {
  TempFolder temp;
  EXPECT_EQ(why_not_writable_directory(temp.path.string()), "");
  EXPECT_EQ(why_not_writable_directory(temp / "frames/run1"), "");
  EXPECT_FALSE(fs::exists(temp / "frames"));
  std::ofstream(temp / "file") << "x";
  EXPECT_TRUE(contains(why_not_writable_directory(temp / "file"), "is not a folder"));
  EXPECT_TRUE(contains(why_not_writable_directory(temp / "file/frames"), "is not a folder"));
}

TEST(CliChecks, AsValidatorsTheyMakeABadValueThatNamesTheFlag) {
  Program program("prog", "A test program.");
  std::string report, frames;
  program.app.add_option("--report", report, "report")->check(writable_file());
  program.app.add_option("--frames", frames, "frames")->check(writable_directory());
  const char* args[] = {"prog", "--report", "/nonexistent/dir/x.json"};
  std::ostringstream out, err;
  EXPECT_EQ(program.parse(3, args, out, err), kBadUsage);
  EXPECT_TRUE(contains(err.str(), "--report")) << err.str();
  EXPECT_TRUE(contains(err.str(), "/nonexistent/dir does not exist")) << err.str();
}

TEST(CliChecks, AnUnsignedOptionRefusesAMinusSign) {
  // Without the check CLI11 reads "-3" as 2^64 - 3 = 18446744073709551613.
  for (const char* text : {"-3", "-0"}) {
    Program program("prog", "A test program.");
    uint64_t seed = 1;
    program.app.add_option("--seed", seed, "seed")->check(not_negative());
    const char* args[] = {"prog", "--seed", text};
    std::ostringstream out, err;
    EXPECT_EQ(program.parse(3, args, out, err), kBadUsage) << text;
    EXPECT_TRUE(contains(err.str(), "--seed: must not be negative")) << err.str();
  }
  Program program("prog", "A test program.");
  uint64_t seed = 1;
  program.app.add_option("--seed", seed, "seed")->check(not_negative());
  const char* args[] = {"prog", "--seed", "18446744073709551615"};
  std::ostringstream out, err;
  EXPECT_EQ(program.parse(3, args, out, err), std::nullopt);
  EXPECT_EQ(seed, 18446744073709551615ULL);
}

TEST(CliChecks, AValueIsCheckedByItsOwnersParserAndRefusedInItsWords) {
  const auto parse = [](const std::string& text) {
    if (text != "good") throw std::invalid_argument("'" + text + "' is not good");
  };
  Program program("prog", "A test program.");
  std::string value;
  program.app.add_option("--value", value, "value")->check(parsed_by(parse, "GOOD"));
  const char* bad[] = {"prog", "--value", "bad"};
  std::ostringstream out, err;
  EXPECT_EQ(program.parse(3, bad, out, err), kBadUsage);
  EXPECT_TRUE(contains(err.str(), "--value: 'bad' is not good")) << err.str();
  Program again("prog", "A test program.");
  again.app.add_option("--value", value, "value")->check(parsed_by(parse, "GOOD"));
  const char* good[] = {"prog", "--value", "good"};
  EXPECT_EQ(again.parse(3, good, out, err), std::nullopt);
  EXPECT_EQ(value, "good");
}

}  // namespace
}  // namespace fogbot::cli
