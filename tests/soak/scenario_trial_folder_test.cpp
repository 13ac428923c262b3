// The trial folder: made fresh and marked, an earlier one replaced only when the harness made it.
#include "scenario/trial_folder.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <stdexcept>
#include <string>

namespace fogbot::scenario {
namespace {

namespace fs = std::filesystem;

class TrialFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("fogbot-trial-folder-test-" + std::to_string(getpid()));
    fs::remove_all(root_);
    work_ = root_ / "work";
  }
  void TearDown() override { fs::remove_all(root_); }

  static void write(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
  }

  fs::path root_, work_;
};

TEST_F(TrialFolder, IsMadeWithTheWorkDirAndHoldsOnlyItsMark) {
  const fs::path folder = prepare_trial_folder(work_, 3);
  EXPECT_EQ(folder, work_ / "trial-3");
  EXPECT_EQ(trial_folder(work_, 3), folder);
  EXPECT_TRUE(fs::is_directory(folder));
  EXPECT_TRUE(fs::is_regular_file(folder / kTrialFolderMark));
  EXPECT_EQ(std::distance(fs::directory_iterator(folder), fs::directory_iterator()), 1);
}

TEST_F(TrialFolder, AFolderItMadeIsReplacedWithEverythingInIt) {
  const fs::path folder = prepare_trial_folder(work_, 0);
  write(folder / "keys" / "robot-10.key", "key");
  write(folder / "server-2.json", "{}");
  prepare_trial_folder(work_, 0);
  EXPECT_FALSE(fs::exists(folder / "keys"));
  EXPECT_FALSE(fs::exists(folder / "server-2.json"));
  EXPECT_TRUE(fs::exists(folder / kTrialFolderMark));
}

TEST_F(TrialFolder, OnlyTheTrialsOwnFolderIsTouched) {
  write(work_ / "trial-1" / "server.json", "{}");
  write(work_ / "report.json", "{}");
  prepare_trial_folder(work_, 0);
  prepare_trial_folder(work_, 0);
  EXPECT_TRUE(fs::exists(work_ / "trial-1" / "server.json"));
  EXPECT_TRUE(fs::exists(work_ / "report.json"));
}

TEST_F(TrialFolder, AFolderWithoutTheMarkIsLeftAlone) {
  write(work_ / "trial-0" / "precious.txt", "a user's file");
  try {
    prepare_trial_folder(work_, 0);
    FAIL() << "no refusal";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("was not made by fogbot-scenario"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("--work-dir"), std::string::npos) << error.what();
  }
  EXPECT_TRUE(fs::exists(work_ / "trial-0" / "precious.txt"));
}

TEST_F(TrialFolder, AFileOrALinkInItsPlaceIsLeftAloneEvenWhenTheLinkLeadsToAMarkedFolder) {
  write(work_ / "trial-0", "a file");
  EXPECT_THROW(prepare_trial_folder(work_, 0), std::runtime_error);
  EXPECT_TRUE(fs::is_regular_file(work_ / "trial-0"));
  // trial-1 -> elsewhere, a folder that even carries the mark: the link is not followed.
  write(root_ / "elsewhere" / kTrialFolderMark, "");
  write(root_ / "elsewhere" / "precious.txt", "a user's file");
  fs::create_directory_symlink(root_ / "elsewhere", work_ / "trial-1");
  EXPECT_THROW(prepare_trial_folder(work_, 1), std::runtime_error);
  EXPECT_TRUE(fs::is_symlink(work_ / "trial-1"));
  EXPECT_TRUE(fs::exists(root_ / "elsewhere" / "precious.txt"));
}

TEST_F(TrialFolder, ALinkInsideAReplacedFolderIsRemovedButNotFollowed) {
  write(root_ / "elsewhere" / "precious.txt", "a user's file");
  const fs::path folder = prepare_trial_folder(work_, 0);
  fs::create_directory_symlink(root_ / "elsewhere", folder / "link");
  prepare_trial_folder(work_, 0);
  EXPECT_FALSE(fs::exists(fs::symlink_status(folder / "link")));
  EXPECT_TRUE(fs::exists(root_ / "elsewhere" / "precious.txt"));
}

}  // namespace
}  // namespace fogbot::scenario
