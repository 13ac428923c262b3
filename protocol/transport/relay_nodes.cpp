#include "protocol/transport/relay_nodes.hpp"

#include <limits>
#include <stdexcept>

namespace fogbot::transport {
namespace {

std::vector<std::string> split(const std::string& text, const char* flag) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    const std::string part = text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    if (part.empty()) throw std::invalid_argument(std::string(flag) + ": an empty element in '" + text + "'");
    parts.push_back(part);
    if (parts.size() > kMaxRelayNodes) {
      throw std::invalid_argument(std::string(flag) + ": more than " + std::to_string(kMaxRelayNodes) + " relay nodes");
    }
    if (comma == std::string::npos) return parts;
    begin = comma + 1;
  }
}

std::uint32_t parse_id(const std::string& text) {
  const bool digits = !text.empty() && text.size() <= 10 && text.find_first_not_of("0123456789") == std::string::npos;
  const unsigned long long value = digits ? std::stoull(text) : 0;
  if (!digits || value == 0 || value > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("--server-id: '" + text + "' is not an id in 1..4294967295");
  }
  return static_cast<std::uint32_t>(value);
}

}  // namespace

std::vector<std::uint32_t> parse_relay_node_ids(const std::string& ids) {
  std::vector<std::uint32_t> parsed;
  for (const std::string& text : split(ids, "--server-id")) {
    const std::uint32_t id = parse_id(text);
    for (const std::uint32_t seen : parsed) {
      if (seen == id) throw std::invalid_argument("--server-id: id " + text + " is repeated");
    }
    parsed.push_back(id);
  }
  return parsed;
}

std::vector<RelayNode> parse_relay_nodes(const std::string& addresses, const std::string& ids) {
  const std::vector<std::string> address_texts = split(addresses, "--server");
  const std::vector<std::uint32_t> node_ids = parse_relay_node_ids(ids);
  if (address_texts.size() != node_ids.size()) {
    throw std::invalid_argument("--server-id: " + std::to_string(node_ids.size()) + " id(s) for " +
                                std::to_string(address_texts.size()) + " address(es) in --server");
  }
  std::vector<RelayNode> nodes;
  for (std::size_t i = 0; i < address_texts.size(); ++i) {
    RelayNode node;
    try {
      node.address = parse_endpoint(address_texts[i]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--server: ") + e.what());
    }
    node.id = node_ids[i];
    if (node_at(nodes, node.address)) {
      throw std::invalid_argument("--server: address " + address_texts[i] + " is repeated");
    }
    nodes.push_back(node);
  }
  return nodes;
}

std::optional<std::size_t> node_at(const std::vector<RelayNode>& nodes, const udp::endpoint& from) {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].address == from) return i;
  }
  return std::nullopt;
}

std::optional<std::size_t> node_with_id(const std::vector<RelayNode>& nodes, std::uint32_t id) {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].id == id) return i;
  }
  return std::nullopt;
}

std::string to_string(const std::vector<RelayNode>& nodes) {
  std::string text;
  for (const RelayNode& node : nodes) {
    if (!text.empty()) text += ", ";
    text += std::to_string(node.id) + " " + to_string(node.address);
  }
  return text;
}

}  // namespace fogbot::transport
