#pragma once
// A pseudo-terminal pair standing in for a serial cable: the master side is the controller's UART,
// the slave side (/dev/pts/N) the device the edge opens. The slave starts in raw mode, so nothing is
// echoed or translated before the edge configures it, and this object keeps one descriptor of it open,
// so the master does not see the line hang up between the edge's opens. A symlink at a fixed path
// (as udev's /dev/serial/by-id names do) lets a new pair replace an old one: that is a replug.
#include <string>

namespace fogbot::sim {

class PseudoTerminal {
 public:
  /// Opens a pair (openpty). Throws std::runtime_error when the system has none to give.
  PseudoTerminal();
  /// Closes what is still open and removes the symlink, if it still points here.
  ~PseudoTerminal();
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;

  /// The master descriptor, -1 after release_master().
  [[nodiscard]] int master() const { return master_; }
  /// Hands the master descriptor to the caller, who closes it.
  int release_master();
  /// The slave's path, e.g. /dev/pts/5.
  [[nodiscard]] const std::string& slave_path() const { return slave_path_; }
  /// Points a symlink at `path` to the slave, replacing any file there at once (rename). Throws
  /// std::runtime_error when it cannot.
  void link_at(const std::string& path);

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
  std::string link_path_;
};

}  // namespace fogbot::sim
