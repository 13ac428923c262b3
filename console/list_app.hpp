#pragma once
// fogbot-console --list: registers with a relay node as an operator bound to no robot (robot id 0),
// asks it for the fleet's robots (ListRequest pages) and prints the table on stdout. The decisions
// are ListQuery's (console/core/robot_listing.hpp); this is the socket, the tick and the mapping of
// the wire messages. Exit status: 0 with the table printed, 1 when no node answered.
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>

#include "console/console_config.hpp"
#include "console/core/robot_listing.hpp"
#include "protocol/keys.hpp"
#include "protocol/session_keeper.hpp"
#include "protocol/transport/endpoint.hpp"
#include "protocol/transport/fixed_tick.hpp"

namespace fogbot::console {

class ListApp {
 public:
  /// Opens the socket and starts the tick; `out` gets the table, `err` the progress and failures.
  ListApp(transport::asio::io_context& io, const ConsoleConfig& config, std::ostream& out, std::ostream& err);
  /// Ends the run (a signal): nothing is printed, the status is 1.
  void shutdown();
  [[nodiscard]] bool stopped() const { return stopped_; }
  /// 0: the table was printed; 1: no node answered (or interrupted).
  [[nodiscard]] int exit_status() const { return status_; }

 private:
  void on_packet(const protocol::Packet& packet, const transport::udp::endpoint& from);
  void tick(std::int64_t now_us);
  void send(const protocol::Message& message);
  void finish(int status);
  [[nodiscard]] const transport::RelayNode& node() const { return config_.nodes[query_.current()]; }

  ConsoleConfig config_;
  std::ostream& out_;
  std::ostream& err_;
  protocol::Keyring keys_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  ListQuery query_;
  protocol::SessionKeeper session_;
  bool stopped_ = false;
  int status_ = 1;
  std::optional<transport::FixedTick> tick_;  // last: it calls into everything above
};

}  // namespace fogbot::console
