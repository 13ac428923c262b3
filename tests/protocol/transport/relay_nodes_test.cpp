// The relay node lists of --server and --server-id: the i-th address is the i-th node.
#include <gtest/gtest.h>

#include <stdexcept>

#include "protocol/transport/relay_nodes.hpp"

namespace fogbot::transport {
namespace {

// The message of what `parse_relay_nodes(addresses, ids)` throws ("" when it does not throw).
std::string refusal(const std::string& addresses, const std::string& ids) {
  try {
    parse_relay_nodes(addresses, ids);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RelayNodes, OneOfEachIsTheSingleServer) {
  const auto nodes = parse_relay_nodes("127.0.0.1:47100", "1");
  ASSERT_EQ(nodes.size(), 1u);
  EXPECT_EQ(nodes[0].id, 1u);
  EXPECT_EQ(nodes[0].address, parse_endpoint("127.0.0.1:47100"));
}

TEST(RelayNodes, TheIthAddressIsTheIthNode) {
  const auto nodes = parse_relay_nodes("127.0.0.1:47100,[::1]:47101,10.0.0.3:9", "7,3,4294967295");
  ASSERT_EQ(nodes.size(), 3u);
  EXPECT_EQ(nodes[1].id, 3u);
  EXPECT_EQ(nodes[1].address, parse_endpoint("[::1]:47101"));
  EXPECT_EQ(nodes[2].id, 4294967295u);
  EXPECT_EQ(node_at(nodes, parse_endpoint("10.0.0.3:9")), std::optional<std::size_t>(2));
  EXPECT_EQ(node_at(nodes, parse_endpoint("10.0.0.3:10")), std::nullopt);
  EXPECT_EQ(node_with_id(nodes, 7), std::optional<std::size_t>(0));
  EXPECT_EQ(node_with_id(nodes, 8), std::nullopt);
  EXPECT_EQ(to_string(nodes), "7 127.0.0.1:47100, 3 ::1:47101, 4294967295 10.0.0.3:9");
}

TEST(RelayNodes, RefusalsNameTheFlagAndTheReason) {
  EXPECT_EQ(refusal("127.0.0.1:1,127.0.0.1:2", "1"), "--server-id: 1 id(s) for 2 address(es) in --server");
  EXPECT_EQ(refusal("127.0.0.1:1", "1,2"), "--server-id: 2 id(s) for 1 address(es) in --server");
  EXPECT_EQ(refusal("127.0.0.1:1,,127.0.0.1:2", "1,2,3"), "--server: an empty element in '127.0.0.1:1,,127.0.0.1:2'");
  EXPECT_EQ(refusal("127.0.0.1:1,", "1"), "--server: an empty element in '127.0.0.1:1,'");
  EXPECT_EQ(refusal("", "1"), "--server: an empty element in ''");
  EXPECT_EQ(refusal("127.0.0.1:1", "0"), "--server-id: '0' is not an id in 1..4294967295");
  EXPECT_EQ(refusal("127.0.0.1:1", "-1"), "--server-id: '-1' is not an id in 1..4294967295");
  EXPECT_EQ(refusal("127.0.0.1:1", "4294967296"), "--server-id: '4294967296' is not an id in 1..4294967295");
  EXPECT_EQ(refusal("127.0.0.1:1", "1x"), "--server-id: '1x' is not an id in 1..4294967295");
  EXPECT_EQ(refusal("127.0.0.1:1,127.0.0.1:2", "5,5"), "--server-id: id 5 is repeated");
  EXPECT_EQ(refusal("127.0.0.1:1,127.0.0.1:1", "5,6"), "--server: address 127.0.0.1:1 is repeated");
  EXPECT_NE(refusal("host-name:1", "1").find("--server: bad address 'host-name'"), std::string::npos);
  EXPECT_NE(refusal("127.0.0.1:99999", "1").find("--server: bad port"), std::string::npos);
}

TEST(RelayNodes, AtMostSixteenNodes) {
  std::string addresses, ids;
  for (int i = 1; i <= 17; ++i) {
    if (i > 1) {
      addresses.push_back(',');
      ids.push_back(',');
    }
    addresses.append("127.0.0.1:").append(std::to_string(1000 + i));
    ids.append(std::to_string(i));
  }
  EXPECT_EQ(refusal(addresses, ids), "--server: more than 16 relay nodes");
  // 16 of each are fine: drop the 17th.
  addresses.resize(addresses.rfind(','));
  ids.resize(ids.rfind(','));
  EXPECT_EQ(parse_relay_nodes(addresses, ids).size(), 16u);
}

}  // namespace
}  // namespace fogbot::transport
