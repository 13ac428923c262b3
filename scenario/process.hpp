#pragma once
// Child processes of the harness: spawn with output to a log file, send signals (remembered, so
// that an exit by another signal counts as a crash), reap without blocking, and sample memory
// from /proc/PID/status.

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scenario/stats.hpp"

namespace fogbot::scenario {

/// How a process ended.
struct ExitStatus {
  bool signaled = false;  ///< ended by a signal (then `signal`), else exited (then `code`)
  int code = 0;
  int signal = 0;
};

/// A crash: ended by a signal the harness did not send.
bool is_crash(const ExitStatus& status, const std::vector<int>& sent_signals);

/// "exit 0", "exit 3", "signal 9 (SIGKILL)".
std::string describe(const ExitStatus& status);

/// VmRSS and VmHWM (kB) from the text of /proc/PID/status; nullopt when either is missing.
std::optional<MemorySample> parse_proc_status(std::string_view text);

/// Reads /proc/PID/status; nullopt when the process is gone or the file lacks the fields.
std::optional<MemorySample> read_proc_status(pid_t pid);

/// utime + stime of a process in seconds (fields 14 and 15 of /proc/PID/stat, after the command's
/// parenthesised name); nullopt when it is gone. For the benches' CPU per robot.
std::optional<double> read_cpu_seconds(pid_t pid);

/// This process's own utime + stime in seconds.
double self_cpu_seconds();

struct SpawnSpec {
  std::string name;               ///< for logs and reports ("server", "edge#2")
  std::string program;            ///< path to the executable
  std::vector<std::string> args;  ///< arguments after the program name
  std::string log_path;           ///< stdout and stderr go here (appended); empty: /dev/null
};

/// One child process. Not copyable; the destructor kills (SIGKILL) and reaps a child still running.
class ChildProcess {
 public:
  /// fork + exec; the child gets stdin from /dev/null, its own process group, and SIGKILL if the
  /// harness dies. Throws std::runtime_error when fork fails or the program cannot be executed
  /// (exec failure is reported back through a close-on-exec pipe).
  explicit ChildProcess(const SpawnSpec& spec);
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();

  const std::string& name() const { return name_; }
  pid_t pid() const { return pid_; }

  /// Sends a signal (remembered for is_crash) unless the child has been reaped.
  void send_signal(int signal_number);
  const std::vector<int>& sent_signals() const { return sent_signals_; }

  /// Reaps the child if it has ended (never blocks). Returns its status once it ended.
  std::optional<ExitStatus> poll();
  bool running() { return !poll().has_value(); }

  /// Polls every 10 ms until the child ends or the timeout passes.
  std::optional<ExitStatus> wait_for(std::chrono::milliseconds timeout);

  /// SIGTERM, wait up to `grace`, then SIGKILL and wait. Returns the final status.
  ExitStatus terminate(std::chrono::milliseconds grace);

  /// Samples memory into samples() (call it periodically); false when the child has ended.
  bool sample_memory();
  const std::vector<MemorySample>& samples() const { return samples_; }

  /// Seconds since the spawn.
  double age_s() const;

 private:
  std::string name_;
  pid_t pid_ = -1;
  std::optional<ExitStatus> exit_;
  std::vector<int> sent_signals_;
  std::vector<MemorySample> samples_;
  std::chrono::steady_clock::time_point started_;
};

}  // namespace fogbot::scenario
