#include <gtest/gtest.h>

#include <array>

#include "console/console_report.hpp"
#include "protocol/codec.hpp"
#include "tests/console/core/script_fixtures.hpp"

namespace fogbot::console {
namespace {

TEST(ConsoleReport, HasEveryKeyTheHarnessAndTheDocsName) {
  const LinkSnapshot link;
  LinkView link_view;
  link_view.session_up = true;
  std::array<std::uint64_t, protocol::kRejectReasons> rejects{};
  rejects[static_cast<std::size_t>(protocol::Reject::bad_tag)] = 4;
  CommandCounts commands;
  commands.add(CommandKind::stop);
  commands.add(CommandKind::stop);
  commands.add(CommandKind::stop);
  RobotStatus robot;
  const nlohmann::json r = console_report(ReportInputs{
      .script = nullptr, .link = link, .link_view = link_view, .rejects = rejects, .commands = commands,
      .robot = robot});
  for (const char* key : {"expectations", "script", "link", "commands", "telemetry_received", "frames", "robot",
                          "recording", "duration_s"}) {
    EXPECT_TRUE(r.contains(key)) << key;
  }
  EXPECT_EQ(r["script"]["state"], "none");
  EXPECT_EQ(r["expectations"]["failed"], 0);
  EXPECT_EQ(r["link"]["session_up"], true);
  EXPECT_EQ(r["link"]["rejected"].size(), 1U);  // only the reasons that happened
  EXPECT_EQ(r["link"]["rejected"][protocol::to_string(protocol::Reject::bad_tag)], 4);
  EXPECT_EQ(r["commands"]["sent"]["stop"], 3);
  EXPECT_EQ(r["commands"]["sent"]["drive"], 0);
  EXPECT_EQ(r["commands"]["sent"].size(), 7U);  // one per command kind
  for (const char* key : {"rtt_median_ms", "rtt_p99_ms", "loss", "health", "window_ms", "edge_rejects"}) {
    EXPECT_TRUE(r["link"].contains(key)) << key;
  }
}

TEST(ConsoleReport, TakesTheScriptsResultsAndVerdict) {
  // "expect fell" fails at once; the run is finished with 0 passed, 1 failed.
  ScriptRun run(parse_ok("expect fell\n"), ScriptRunConfig{}, 0);
  RobotStatus status;
  status.telemetry_seen = true;
  run.tick(0, true, status);
  const LinkSnapshot link;
  const LinkView link_view;
  const CommandCounts commands;
  const nlohmann::json r = console_report(ReportInputs{
      .script = &run, .link = link, .link_view = link_view, .rejects = {}, .commands = commands, .robot = status});
  EXPECT_EQ(r["script"]["state"], "finished");
  EXPECT_EQ(r["expectations"]["passed"], 0);
  EXPECT_EQ(r["expectations"]["failed"], 1);
  ASSERT_EQ(r["expectations"]["results"].size(), 1U);
  EXPECT_EQ(r["expectations"]["results"][0]["line"], 1);
  EXPECT_EQ(r["expectations"]["results"][0]["passed"], false);
}

}  // namespace
}  // namespace fogbot::console
