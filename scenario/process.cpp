#include "scenario/process.hpp"

#include <fcntl.h>
#include <linux/close_range.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace fogbot::scenario {
namespace {

std::optional<int64_t> field_kib(std::string_view text, std::string_view key) {
  auto at = text.find(key);
  while (at != std::string_view::npos && at != 0 && text[at - 1] != '\n') at = text.find(key, at + 1);
  if (at == std::string_view::npos) return std::nullopt;
  auto rest = text.substr(at + key.size());
  auto first = rest.find_first_not_of(" \t");
  if (first == std::string_view::npos) return std::nullopt;
  rest = rest.substr(first);
  int64_t value = 0;
  auto [ptr, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), value);
  if (ec != std::errc() || value < 0) return std::nullopt;
  return value;
}

constexpr std::size_t kMaxSamples = 20'000;

}  // namespace

bool is_crash(const ExitStatus& status, const std::vector<int>& sent_signals) {
  if (!status.signaled) return false;
  return std::find(sent_signals.begin(), sent_signals.end(), status.signal) == sent_signals.end();
}

std::string describe(const ExitStatus& status) {
  if (!status.signaled) return "exit " + std::to_string(status.code);
  const char* name = sigabbrev_np(status.signal);
  return "signal " + std::to_string(status.signal) + (name ? " (SIG" + std::string(name) + ")" : "");
}

std::optional<MemorySample> parse_proc_status(std::string_view text) {
  auto rss = field_kib(text, "VmRSS:");
  auto hwm = field_kib(text, "VmHWM:");
  if (!rss || !hwm) return std::nullopt;
  MemorySample sample;
  sample.vm_rss_kib = *rss;
  sample.vm_hwm_kib = *hwm;
  return sample;
}

std::optional<MemorySample> read_proc_status(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  return parse_proc_status(text.str());
}

std::optional<double> read_cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto close = text.rfind(')');
  if (close == std::string::npos || close + 2 > text.size()) return std::nullopt;
  std::stringstream fields(text.substr(close + 2));
  std::string f;
  double ticks = 0;
  for (int i = 3; i <= 15 && fields >> f; ++i) {
    if (i >= 14) ticks += std::stod(f);
  }
  return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

double self_cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

ChildProcess::ChildProcess(const SpawnSpec& spec) : name_(spec.name) {
  // Everything the child needs is prepared before fork: after it, only async-signal-safe calls.
  std::vector<std::string> strings;
  strings.push_back(spec.program);
  strings.insert(strings.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (auto& s : strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::string log = spec.log_path.empty() ? "/dev/null" : spec.log_path;
  pid_t parent = getpid();

  int error_pipe[2];
  if (pipe2(error_pipe, O_CLOEXEC) != 0) throw std::runtime_error("pipe2: " + std::string(std::strerror(errno)));
  started_ = std::chrono::steady_clock::now();
  pid_ = fork();
  if (pid_ < 0) {
    int e = errno;
    close(error_pipe[0]);
    close(error_pipe[1]);
    throw std::runtime_error("fork " + spec.name + ": " + std::strerror(e));
  }
  if (pid_ == 0) {
    close(error_pipe[0]);
    setpgid(0, 0);  // our own group: a terminal's ^C reaches the harness only, which stops us
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    // The harness holds sockets and files without close-on-exec (Asio opens sockets without it);
    // mark every descriptor above stderr close-on-exec so that children inherit none of them.
    if (close_range(3, ~0U, CLOSE_RANGE_CLOEXEC) != 0) {
      for (int fd = 3; fd < 4096; ++fd) fcntl(fd, F_SETFD, FD_CLOEXEC);
    }
    int in = open("/dev/null", O_RDONLY);
    int out = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (in >= 0) {
      dup2(in, 0);
      if (in > 2) close(in);
    }
    if (out >= 0) {
      dup2(out, 1);
      dup2(out, 2);
      if (out > 2) close(out);
    }
    execv(argv[0], argv.data());
    int e = errno;
    ssize_t ignored = write(error_pipe[1], &e, sizeof e);
    (void)ignored;
    _exit(127);
  }
  close(error_pipe[1]);
  int child_errno = 0;
  ssize_t n = read(error_pipe[0], &child_errno, sizeof child_errno);
  close(error_pipe[0]);
  if (n == static_cast<ssize_t>(sizeof child_errno)) {
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    throw std::runtime_error("cannot execute " + spec.program + " (" + spec.name +
                             "): " + std::strerror(child_errno));
  }
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !exit_) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
}

void ChildProcess::send_signal(int signal_number) {
  if (pid_ <= 0 || poll()) return;
  sent_signals_.push_back(signal_number);
  ::kill(pid_, signal_number);
}

std::optional<ExitStatus> ChildProcess::poll() {
  if (exit_ || pid_ <= 0) return exit_;
  int status = 0;
  pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    ExitStatus e;
    if (WIFSIGNALED(status)) {
      e.signaled = true;
      e.signal = WTERMSIG(status);
    } else {
      e.code = WEXITSTATUS(status);
    }
    exit_ = e;
  }
  return exit_;
}

std::optional<ExitStatus> ChildProcess::wait_for(std::chrono::milliseconds timeout) {
  auto end = std::chrono::steady_clock::now() + timeout;
  while (!poll()) {
    if (std::chrono::steady_clock::now() >= end) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return exit_;
}

ExitStatus ChildProcess::terminate(std::chrono::milliseconds grace) {
  if (auto e = poll()) return *e;
  send_signal(SIGTERM);
  if (auto e = wait_for(grace)) return *e;
  send_signal(SIGKILL);
  if (auto e = wait_for(std::chrono::seconds(5))) return *e;
  return ExitStatus{true, 0, SIGKILL};  // unreachable in practice: SIGKILL cannot be caught
}

bool ChildProcess::sample_memory() {
  if (poll()) return false;
  auto sample = read_proc_status(pid_);
  if (!sample) return false;
  sample->at_s = age_s();
  if (samples_.size() >= kMaxSamples) {
    // Bounded: keep every other sample, which halves the rate but keeps the whole run's shape.
    std::vector<MemorySample> kept;
    for (std::size_t i = 0; i < samples_.size(); i += 2) kept.push_back(samples_[i]);
    samples_ = std::move(kept);
  }
  samples_.push_back(*sample);
  return true;
}

double ChildProcess::age_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

}  // namespace fogbot::scenario
