// JsonLinesFile: one record per line, read back as written; an unwritable path is refused.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/json_lines.hpp"

namespace fogbot {
namespace {

TEST(JsonLinesFile, WritesOneRecordPerLine) {
  const auto path = std::filesystem::temp_directory_path() / ("json_lines_" + std::to_string(getpid()) + ".jsonl");
  {
    JsonLinesFile file(path.string());
    file.write({{"t_s", 0.5}, {"kind", "step"}});
    auto sink = file.sink();
    sink({{"t_s", 1.0}, {"nested", {{"x", 2}}}});
  }
  std::ifstream in(path);
  std::vector<nlohmann::json> records;
  for (std::string line; std::getline(in, line);) records.push_back(nlohmann::json::parse(line));
  std::filesystem::remove(path);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0]["kind"], "step");
  EXPECT_DOUBLE_EQ(records[1]["t_s"].get<double>(), 1.0);
  EXPECT_EQ(records[1]["nested"]["x"], 2);
}

TEST(JsonLinesFile, UnwritablePathIsRefusedWithItsName) {
  try {
    JsonLinesFile file("/nonexistent-dir/trace.jsonl");
    ADD_FAILURE() << "opened an unwritable path";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/trace.jsonl"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fogbot
