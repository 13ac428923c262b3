#include "sim/serial/pseudo_terminal.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace fogbot::sim {

PseudoTerminal::PseudoTerminal() {
  std::array<char, 128> name{};
  termios raw{};
  ::cfmakeraw(&raw);
  if (::openpty(&master_, &slave_, name.data(), &raw, nullptr) != 0) {
    throw std::runtime_error(std::string("openpty: ") + std::strerror(errno));
  }
  ::fcntl(master_, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave_, F_SETFD, FD_CLOEXEC);
  slave_path_ = name.data();
}

PseudoTerminal::~PseudoTerminal() {
  // The link goes with the device, unless a newer pair has taken the path over.
  if (!link_path_.empty()) {
    std::array<char, 256> target{};
    const ssize_t n = ::readlink(link_path_.c_str(), target.data(), target.size() - 1);
    if (n > 0 && slave_path_ == std::string(target.data(), static_cast<std::size_t>(n))) ::unlink(link_path_.c_str());
  }
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
}

int PseudoTerminal::release_master() {
  const int fd = master_;
  master_ = -1;
  return fd;
}

void PseudoTerminal::link_at(const std::string& path) {
  const std::string temporary = path + ".new";
  ::unlink(temporary.c_str());
  if (::symlink(slave_path_.c_str(), temporary.c_str()) != 0 || ::rename(temporary.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(temporary.c_str());
    throw std::runtime_error("cannot link " + path + " to " + slave_path_ + ": " + std::strerror(e));
  }
  link_path_ = path;
}

}  // namespace fogbot::sim
