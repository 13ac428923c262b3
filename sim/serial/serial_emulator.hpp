#pragma once
// fogbot-serial-emulator: the robot's firmware on a host. The fogbot_link C library runs exactly as it
// would on the microcontroller (firmware/examples/ has that main), behind a pseudo-terminal, with the
// simulated robot (sim::World and its balance controller) as the balance loop: the edge opens the
// pty's slave as `fogbot-edge --balancer serial --device PATH` and drives the simulated robot through
// the real serial code path (docs/balancer_link.md, "The serial link").
//
// unplug() closes the pty (the edge sees the device hang up) and removes its link; plug_in() makes a
// new pair and points the link at it, as a USB adapter pulled and put back would. The robot runs on
// throughout: unplugged, the library's command lifetime brings it to rest.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "fogbot_link/controller.h"
#include "protocol/transport/endpoint.hpp"
#include "protocol/transport/fixed_tick.hpp"
#include "sim/serial/byte_stream_faults.hpp"
#include "sim/serial/pseudo_terminal.hpp"
#include "sim/world.hpp"

namespace fogbot::sim {

struct SerialEmulatorConfig {
  std::string link_path;  ///< a symlink to the pty's slave kept here ("" : none, use the printed path)
  SceneConfig scene;
  double duration_s = 0;                ///< 0: until SIGINT or SIGTERM
  std::uint32_t command_lifetime_us = 200'000;
  double fault_rate = 0;                ///< faults on the bytes each way (ByteStreamFaults), [0, 1]
  std::uint64_t seed = 0;               ///< of the faults
  std::int64_t tick_us = 5000;          ///< the balance loop's 200 Hz
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

class SerialEmulator {
 public:
  /// Opens the pty (printing its path on stdout) and starts the balance loop. Throws
  /// std::invalid_argument for a bad configuration, std::runtime_error when no pty can be had.
  SerialEmulator(transport::asio::io_context& io, const SerialEmulatorConfig& config);
  ~SerialEmulator();
  /// Stops the balance loop and closes the pty; the io_context then runs out of work.
  void shutdown();
  [[nodiscard]] bool stopped() const { return stopping_; }
  /// Closes the pty: the cable is pulled.
  void unplug();
  /// A new pty behind the same link: the cable is back.
  void plug_in();
  [[nodiscard]] bool plugged() const { return pty_ != nullptr; }
  /// The --report summary: the library's counters, lifetime expiries, falls, the speed at exit.
  [[nodiscard]] nlohmann::json report() const;
  /// The current (or last) pty's slave, e.g. /dev/pts/5.
  [[nodiscard]] const std::string& slave_path() const { return slave_path_; }

 private:
  void open_pty();
  void start_read();
  void tick(std::int64_t now_us);
  void write(const std::uint8_t* bytes, std::size_t n);
  [[nodiscard]] std::uint32_t controller_time(std::int64_t now_us) const {
    return static_cast<std::uint32_t>(static_cast<std::uint64_t>(now_us - start_us_) & 0xFFFFFFFFu);
  }

  SerialEmulatorConfig config_;
  std::unique_ptr<World> world_;
  fogbot_controller controller_{};
  std::unique_ptr<PseudoTerminal> pty_;
  transport::asio::posix::stream_descriptor master_;
  std::uint64_t generation_ = 0;
  std::array<std::uint8_t, 512> rx_{};
  std::array<std::uint8_t, 2 * 256> tx_{};  // one tick's frames, after faults
  bool writing_ = false;
  ByteStreamFaults tx_faults_, rx_faults_;
  std::string slave_path_;
  std::int64_t start_us_ = 0, last_tick_us_ = 0;
  std::uint8_t last_command_state_ = FOGBOT_LINK_COMMAND_NONE;
  std::uint64_t unplugs_ = 0, write_skips_ = 0, bytes_sent_ = 0, bytes_received_ = 0;
  bool fell_ = false;
  double peak_lean_rad_ = 0;
  bool stopping_ = false;
  transport::FixedTick tick_;  // last: it starts ticking once everything above exists
};

/// The program: builds the emulator, toggles the cable on SIGUSR1, runs until done or signalled,
/// writes the report. Returns the exit status (1 if the robot fell).
int run_serial_emulator(const SerialEmulatorConfig& config, const std::string& report_path);

}  // namespace fogbot::sim
