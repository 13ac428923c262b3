#pragma once
// The console's JSON summary (--report, and stdout with --headless): what the script's expectations
// gave, the link, what was sent, what arrived, and the robot as last heard. docs/console.md lists the
// keys; the scenario harness reads "expectations" and "link.rejected".
#include <array>
#include <cstdint>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "console/core/commands.hpp"
#include "console/core/link_stats.hpp"
#include "console/core/script_run.hpp"
#include "console/core/view.hpp"
#include "console/core/view_quality.hpp"

namespace fogbot::console {

/// Command copies sent, by kind.
class CommandCounts {
 public:
  void add(CommandKind kind) { ++counts_[static_cast<std::size_t>(kind)]; }
  [[nodiscard]] std::uint64_t of(CommandKind kind) const { return counts_[static_cast<std::size_t>(kind)]; }

 private:
  std::array<std::uint64_t, 7> counts_{};  // one per CommandKind
};

/// The relay node the console talks to, and what its moves left.
struct RelayFacts {
  std::uint32_t node_id = 0;                 // the node talked to now
  std::uint64_t moves = 0;                   // moves to the next node of the list
  std::uint64_t other_node_datagrams = 0;    // dropped: from a node not talked to now
  std::uint64_t relay_moved_events = 0;      // the robot's node moved, as our node told us
};

/// Everything the report is made of, gathered by ConsoleApp.
struct ReportInputs {
  const ScriptRun* script;                  // nullptr without a script
  const LinkSnapshot& link;
  const LinkView& link_view;
  std::span<const std::uint64_t> rejects{};  // this console's rejected datagrams, by protocol::Reject
  const CommandCounts& commands;
  std::uint64_t commands_dropped = 0;
  std::uint64_t send_failures = 0;
  RelayFacts relay{};
  std::uint64_t telemetry_received = 0;
  std::uint64_t frames_completed = 0;
  std::uint64_t frames_decoded = 0;
  std::uint64_t frames_undecodable = 0;
  ViewQualitySnapshot view{};  // the camera view's frames received and lost, at the report's time
  ViewAgeSummary view_ages{};  // their ages since taken, on arrival
  const RobotStatus& robot;
  std::string record_path{};
  std::uint64_t recorded_messages = 0;
  std::uint64_t recording_dropped = 0;
  double duration_s = 0;
};

nlohmann::json console_report(const ReportInputs& in);

}  // namespace fogbot::console
