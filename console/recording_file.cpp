#include "console/recording_file.hpp"

#include <stdexcept>

namespace fogbot::console {

RecordingFile::RecordingFile(const std::string& path, std::uint64_t max_bytes) : path_(path) {
  if (path_.empty()) return;
  file_.open(path_, std::ios::binary | std::ios::trunc);
  if (!file_) throw std::runtime_error("cannot write " + path_);
  recorder_ = std::make_unique<SessionRecorder>(file_, "fogbot-console", max_bytes);
}

RecordingFile::~RecordingFile() { close(); }

bool RecordingFile::takes(SessionChannel) const { return recorder_ != nullptr; }

void RecordingFile::take(SessionChannel channel, std::uint64_t time_ns, const std::shared_ptr<const std::string>& json) {
  if (recorder_ && json) recorder_->record(channel, time_ns, *json);
}

void RecordingFile::close() {
  if (!recorder_) return;
  messages_ = recorder_->messages();
  dropped_ = recorder_->dropped();
  recorder_->finish();
  file_.close();
  recorder_.reset();
}

std::uint64_t RecordingFile::messages() const { return recorder_ ? recorder_->messages() : messages_; }
std::uint64_t RecordingFile::dropped() const { return recorder_ ? recorder_->dropped() : dropped_; }

}  // namespace fogbot::console
