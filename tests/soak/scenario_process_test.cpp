// ChildProcess with stand-in programs (/bin/sleep, /bin/sh): spawn, signal, reap, sample memory.
#include "scenario/process.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace fogbot::scenario {
namespace {

using namespace std::chrono_literals;

TEST(ChildProcess, SleepIsKilledBySigtermWhichIsNoCrash) {
  ChildProcess sleeper({"sleep", "/bin/sleep", {"30"}, ""});
  EXPECT_GT(sleeper.pid(), 0);
  EXPECT_TRUE(sleeper.running());
  EXPECT_TRUE(sleeper.sample_memory());
  ASSERT_EQ(sleeper.samples().size(), 1u);
  EXPECT_GT(sleeper.samples()[0].vm_rss_kib, 0);
  auto status = sleeper.terminate(5s);
  EXPECT_TRUE(status.signaled);
  EXPECT_EQ(status.signal, SIGTERM);
  EXPECT_FALSE(is_crash(status, sleeper.sent_signals()));  // we sent SIGTERM
  EXPECT_FALSE(sleeper.sample_memory());                   // gone
}

TEST(ChildProcess, ASignalWeDidNotSendIsACrash) {
  ChildProcess self_killer({"segv", "/bin/sh", {"-c", "kill -SEGV $$"}, ""});
  auto status = self_killer.wait_for(5s);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(status->signaled);
  EXPECT_EQ(status->signal, SIGSEGV);
  EXPECT_TRUE(is_crash(*status, self_killer.sent_signals()));
}

TEST(ChildProcess, ExitCodeAndLogFile) {
  auto log = std::filesystem::temp_directory_path() / ("fogbot-process-test-" + std::to_string(getpid()) + ".log");
  std::filesystem::remove(log);
  {
    ChildProcess p({"sh", "/bin/sh", {"-c", "echo out; echo err >&2; exit 3"}, log.string()});
    auto status = p.wait_for(5s);
    ASSERT_TRUE(status.has_value());
    EXPECT_FALSE(status->signaled);
    EXPECT_EQ(status->code, 3);
    EXPECT_FALSE(is_crash(*status, {}));
  }
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "out\nerr\n");
  std::filesystem::remove(log);
}

TEST(ProcessCpu, ABusyChildAndThisProcessCountTheirCpuAndAReapedOneHasNone) {
  ChildProcess busy({"busy", "/bin/sh", {"-c", "i=0; while [ $i -lt 200000 ]; do i=$((i+1)); done; sleep 30"}, ""});
  const double self_before = self_cpu_seconds();
  volatile double x = 0;
  for (int i = 0; i < 20'000'000; ++i) x = x + 1e-9 * i;
  EXPECT_GT(self_cpu_seconds(), self_before);
  // The child's loop costs it CPU time (well above one clock tick) before it sleeps.
  std::optional<double> child;
  for (int i = 0; i < 200 && (!(child = read_cpu_seconds(busy.pid())) || *child < 0.02); ++i) std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(child.has_value());
  EXPECT_GE(*child, 0.02);
  const pid_t pid = busy.pid();
  busy.terminate(1000ms);  // reaped
  EXPECT_FALSE(read_cpu_seconds(pid).has_value());
}

TEST(ChildProcess, MissingProgramThrows) {
  EXPECT_THROW(ChildProcess({"nothing", "/nonexistent/fogbot-nothing", {}, ""}), std::runtime_error);
}

TEST(ChildProcess, DestructorKillsARunningChild) {
  pid_t pid = 0;
  {
    ChildProcess sleeper({"sleep", "/bin/sleep", {"30"}, ""});
    pid = sleeper.pid();
  }
  EXPECT_NE(::kill(pid, 0), 0);  // reaped: no such process
}

TEST(ChildProcess, WaitForTimesOutOnARunningChild) {
  ChildProcess sleeper({"sleep", "/bin/sleep", {"30"}, ""});
  EXPECT_FALSE(sleeper.wait_for(50ms).has_value());
  sleeper.send_signal(SIGKILL);
  auto status = sleeper.wait_for(5s);
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(status->signal, SIGKILL);
  EXPECT_EQ(sleeper.sent_signals(), std::vector<int>{SIGKILL});
}

}  // namespace
}  // namespace fogbot::scenario
