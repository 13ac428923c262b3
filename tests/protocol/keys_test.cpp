#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "protocol/keys.hpp"

namespace fogbot::protocol {
namespace {

namespace fs = std::filesystem;

class KeyFiles : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("fogbot-keys-" + std::to_string(::getpid()) + "-" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
};

TEST_F(KeyFiles, WriteThenReadRoundTrips) {
  KeyFile f{1001, PeerRole::operator_console, generate_key()};
  write_key_file(dir / "op.key", f, false);
  struct stat st {};
  ASSERT_EQ(::stat((dir / "op.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const KeyFile back = read_key_file(dir / "op.key");
  EXPECT_EQ(back.id, 1001u);
  EXPECT_EQ(back.role, PeerRole::operator_console);
  EXPECT_EQ(back.key.bytes, f.key.bytes);
}

TEST_F(KeyFiles, RefusesToOverwrite) {
  KeyFile f{1, PeerRole::robot, generate_key()};
  write_key_file(dir / "r.key", f, false);
  EXPECT_THROW(write_key_file(dir / "r.key", f, false), std::runtime_error);
  EXPECT_NO_THROW(write_key_file(dir / "r.key", f, true));
}

TEST_F(KeyFiles, RefusesFilesReadableByOthers) {
  write_key_file(dir / "r.key", KeyFile{1, PeerRole::robot, generate_key()}, false);
  fs::permissions(dir / "r.key", fs::perms::group_read, fs::perm_options::add);
  try {
    read_key_file(dir / "r.key");
    FAIL() << "a group-readable key was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("chmod 600"), std::string::npos) << e.what();
  }
}

TEST_F(KeyFiles, DirectoryLoadsEveryKeyAndRejectsDuplicates) {
  write_key_file(dir / "a.key", KeyFile{1, PeerRole::robot, generate_key()}, false);
  write_key_file(dir / "b.key", KeyFile{2, PeerRole::operator_console, generate_key()}, false);
  const Keyring ring = Keyring::load_directory(dir);
  EXPECT_EQ(ring.size(), 2u);
  EXPECT_EQ(ring.role_of(2), PeerRole::operator_console);
  EXPECT_EQ(ring.find(3), nullptr);
  write_key_file(dir / "c.key", KeyFile{2, PeerRole::robot, generate_key()}, false);
  EXPECT_THROW(Keyring::load_directory(dir), std::runtime_error);
}

TEST(KeyText, ErrorsNameTheLineAndNeverEchoTheKey) {
  const std::string secretish(64, 'z');  // not hex
  try {
    parse_key_file("id 5\nrole robot\nkey " + secretish + "\n", "k.key");
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("k.key:3"), std::string::npos) << what;
    EXPECT_EQ(what.find(secretish), std::string::npos) << what;
  }
  EXPECT_THROW(parse_key_file("id 0\nrole robot\nkey " + std::string(64, 'a'), "k"), std::invalid_argument);
  EXPECT_THROW(parse_key_file("id 5\nrole pilot\nkey " + std::string(64, 'a'), "k"), std::invalid_argument);
  EXPECT_THROW(parse_key_file("id 5\nrole robot\n", "k"), std::invalid_argument);
  EXPECT_THROW(parse_key_file("id 5\nrole robot\nkey abc\n", "k"), std::invalid_argument);
  EXPECT_THROW(parse_key_file("colour blue\n", "k"), std::invalid_argument);
  EXPECT_NO_THROW(parse_key_file("# c\nid 5\nrole robot\nkey " + std::string(64, 'a') + "\n", "k"));
}

TEST(Keys, GeneratedKeysDiffer) { EXPECT_NE(generate_key().bytes, generate_key().bytes); }

}  // namespace
}  // namespace fogbot::protocol
