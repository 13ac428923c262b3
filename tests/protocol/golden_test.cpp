// Golden byte vectors: the exact datagrams of docs/protocol.md. Changing the wire format must change
// this file and the document together. The test reads the vectors from docs/protocol.md itself.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "tests/protocol/test_support.hpp"

#ifndef FOGBOT_SOURCE_DIR
#error "FOGBOT_SOURCE_DIR must be defined"
#endif

namespace fogbot::protocol {
namespace {

const Header kHeader{MessageType::hello, 1001, 0x0102030405060708ull, 1'000'000};

std::map<std::string, std::vector<std::uint8_t>> golden_messages() {
  const Key key = test::fixed_key();
  return {
      {"drive", test::encode_vec(kHeader, Drive{CommandSource::teleop, true, 300, 0.5f, -0.25f, 0.0f, 42, 999'000}, key)},
      {"stop", test::encode_vec(kHeader, Stop{CommandSource::teleop, 1, 43, 999'500}, key)},
      {"ping", test::encode_vec(kHeader, Ping{7}, key)},
      {"event", test::encode_vec(kHeader, Event{EventCode::estop_latched, "e-stop"}, key)},
  };
}

std::map<std::string, std::string> vectors_in_doc() {
  std::ifstream in(std::string(FOGBOT_SOURCE_DIR) + "/docs/protocol.md");
  std::stringstream text;
  text << in.rdbuf();
  // Lines of the form:  golden <name>: <hex>
  std::regex line(R"(golden ([a-z_]+): ([0-9a-f]+))");
  std::map<std::string, std::string> found;
  const std::string s = text.str();
  for (std::sregex_iterator it(s.begin(), s.end(), line), end; it != end; ++it) found[(*it)[1]] = (*it)[2];
  return found;
}

TEST(Golden, DocumentedVectorsMatchTheEncoder) {
  const auto doc = vectors_in_doc();
  const auto ours = golden_messages();
  ASSERT_EQ(doc.size(), ours.size()) << "docs/protocol.md must list one golden line per vector";
  for (const auto& [name, bytes] : ours) {
    ASSERT_TRUE(doc.count(name)) << "docs/protocol.md lacks 'golden " << name << ":'";
    EXPECT_EQ(doc.at(name), test::to_hex(bytes)) << name;
  }
}

TEST(Golden, DocumentedVectorsDecode) {
  const Keyring ring = test::ring_with(1001, test::fixed_key());
  for (const auto& [name, hex] : vectors_in_doc()) {
    std::vector<std::uint8_t> bytes;
    for (std::size_t i = 0; i + 1 < hex.size(); i += 2) {
      bytes.push_back(static_cast<std::uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
    }
    EXPECT_TRUE(decode(bytes, ring).ok()) << name;
  }
}

}  // namespace
}  // namespace fogbot::protocol
