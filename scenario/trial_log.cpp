#include "scenario/trial_log.hpp"

#include <iostream>
#include <mutex>

namespace fogbot::scenario {
namespace {

std::mutex log_mutex;  // one stderr for every trial of the run

}  // namespace

TrialLog::TrialLog(int trial_index, bool verbose)
    : trial_index_(trial_index), verbose_(verbose), started_(std::chrono::steady_clock::now()) {}

void TrialLog::restart_clock() { started_ = std::chrono::steady_clock::now(); }

double TrialLog::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

void TrialLog::line(const std::string& message) const {
  if (!verbose_) return;
  std::lock_guard lock(log_mutex);
  std::cerr << "fogbot-scenario: trial " << trial_index_ << " t=" << static_cast<int>(elapsed_s() * 10) / 10.0
            << "s: " << message << "\n";
}

}  // namespace fogbot::scenario
