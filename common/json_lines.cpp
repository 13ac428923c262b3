#include "common/json_lines.hpp"

#include <stdexcept>

namespace fogbot {

JsonLinesFile::JsonLinesFile(const std::string& path) : out_(path) {
  if (!out_) throw std::invalid_argument("cannot write " + path);
}

void JsonLinesFile::write(const nlohmann::json& record) { out_ << record.dump() << '\n'; }

}  // namespace fogbot
