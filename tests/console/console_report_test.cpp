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

TEST(ConsoleReport, CarriesTheViewsFramesLossAndAges) {
  // Two views taken 100 and 140 ms before they arrived, one lost: received 2, lost 1; ages by
  // nearest rank of {100, 140}: median 100, p90 140.
  ViewQuality quality;
  quality.on_frame(1'100'000, 1'000'000);
  quality.on_lost(1'150'000, 1);
  quality.on_frame(1'340'000, 1'200'000);
  const LinkSnapshot link;
  const LinkView link_view;
  const CommandCounts commands;
  const RobotStatus robot;
  nlohmann::json r = console_report(ReportInputs{.script = nullptr, .link = link, .link_view = link_view,
                                                 .commands = commands, .frames_completed = 3, .frames_decoded = 2,
                                                 .view = quality.snapshot(1'400'000),
                                                 .view_ages = quality.arrival_ages(), .robot = robot});
  EXPECT_EQ(r["view"]["received"], 2);
  EXPECT_EQ(r["view"]["lost"], 1);
  EXPECT_EQ(r["view"]["window_lost"], 1);
  EXPECT_EQ(r["view"]["age_on_arrival"]["samples"], 2);
  EXPECT_DOUBLE_EQ(r["view"]["age_on_arrival"]["median_ms"].get<double>(), 100);
  EXPECT_DOUBLE_EQ(r["view"]["age_on_arrival"]["p90_ms"].get<double>(), 140);
  // Without any capture time the ages are null, not zeros.
  r = console_report(ReportInputs{.script = nullptr, .link = link, .link_view = link_view, .commands = commands,
                                  .robot = robot});
  EXPECT_TRUE(r["view"]["age_on_arrival"].is_null());
  EXPECT_EQ(r["view"]["received"], 0);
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
