#pragma once
// The relay nodes a client (the edge, the console) may talk to, as its command line gives them:
// `--server H:P[,H:P...]` and `--server-id ID[,ID...]`, the i-th address being the i-th node's
// (docs/fleet.md). One of each is the single-server system.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "protocol/transport/endpoint.hpp"

namespace fogbot::transport {

/// More would only lengthen a failover round; a fleet of this size has other problems.
inline constexpr std::size_t kMaxRelayNodes = 16;

/// One relay node: its sender id (its key file's) and its UDP address.
struct RelayNode {
  std::uint32_t id = 0;
  udp::endpoint address;
};

/// Parses the two comma-separated lists. Throws std::invalid_argument naming the flag at fault: an
/// empty element, a bad address or id (ids are 1..4294967295), a repeated id or address, more than
/// kMaxRelayNodes, or lists of different lengths.
std::vector<RelayNode> parse_relay_nodes(const std::string& addresses, const std::string& ids);
/// The --server-id list alone (the same checks of its ids), for the command line's check.
std::vector<std::uint32_t> parse_relay_node_ids(const std::string& ids);

/// The index of the node whose address is `from`, if any (a handful of comparisons, no formatting).
std::optional<std::size_t> node_at(const std::vector<RelayNode>& nodes, const udp::endpoint& from);
/// The index of the node with sender id `id`, if any.
std::optional<std::size_t> node_with_id(const std::vector<RelayNode>& nodes, std::uint32_t id);

/// "1 127.0.0.1:47100, 2 127.0.0.1:47101" for logs.
std::string to_string(const std::vector<RelayNode>& nodes);

}  // namespace fogbot::transport
