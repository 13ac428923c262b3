#pragma once
// A file of JSON lines (one record per line), the --trace output of fogbot-server and fogbot-edge.
#include <fstream>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

namespace fogbot {

class JsonLinesFile {
 public:
  /// Opens (truncates) path; throws std::invalid_argument "cannot write PATH" when it cannot.
  explicit JsonLinesFile(const std::string& path);
  void write(const nlohmann::json& record);
  /// A callable that writes to this file; valid while the file lives.
  std::function<void(const nlohmann::json&)> sink() {
    return [this](const nlohmann::json& record) { write(record); };
  }

 private:
  std::ofstream out_;
};

}  // namespace fogbot
