// The serial device and the serial balancer over pseudo-terminal pairs in this process: the termios
// settings, exclusive opening, the errors at start-up, frames both ways, corrupted states never
// reported, and a device that closes and comes back. The test plays the controller on the master
// side; the io_context runs in bounded loops until what is awaited has happened.
#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "edge_agent/serial_balancer.hpp"
#include "edge_agent/serial_device.hpp"
#include "fogbot_link/decoder.h"
#include "fogbot_link/messages.h"
#include "sim/serial/byte_stream_faults.hpp"
#include "sim/serial/pseudo_terminal.hpp"

namespace fogbot::edge {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

std::string temp_link(const std::string& name) {
  return (fs::temp_directory_path() / ("fogbot-" + name + "-" + std::to_string(::getpid()))).string();
}

// Runs `io` until `done` or 2 s.
bool run_until(transport::asio::io_context& io, const std::function<bool()>& done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (std::chrono::steady_clock::now() < end) {
    io.poll();
    io.restart();
    if (done()) return true;
    io.run_for(std::chrono::milliseconds(1));
    io.restart();
  }
  return done();
}

/// The controller's end of the cable: reads and decodes commands, writes frames.
struct ControllerEnd {
  explicit ControllerEnd(int master) : fd(master) {
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    fogbot_link_decoder_init(&decoder);
  }
  std::vector<fogbot_link_command> read_commands() {
    std::vector<fogbot_link_command> out;
    std::uint8_t buffer[512];
    for (ssize_t n; (n = ::read(fd, buffer, sizeof buffer)) > 0;) {
      for (ssize_t i = 0; i < n; ++i) {
        fogbot_link_frame f;
        fogbot_link_command m;
        if (fogbot_link_decoder_push(&decoder, buffer[i], &f) == FOGBOT_LINK_FRAME &&
            fogbot_link_unpack_command(f.payload, f.payload_bytes, &m)) {
          out.push_back(m);
        }
      }
    }
    return out;
  }
  void write(const Bytes& bytes) const { ASSERT_EQ(::write(fd, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size())); }
  Bytes state(float linear_mps, std::uint8_t command_state) {
    fogbot_link_state s{};
    s.linear_mps = linear_mps;
    s.height_m = 0.3F;
    s.command_state = command_state;
    Bytes out(FOGBOT_LINK_MAX_WIRE_BYTES);
    out.resize(fogbot_link_encode_state(seq++, &s, out.data(), out.size()));
    return out;
  }
  int fd;
  fogbot_link_decoder decoder{};
  std::uint16_t seq = 0;
};

SerialDeviceConfig device_at(const std::string& path) {
  SerialDeviceConfig c;
  c.path = path;
  return c;
}

TEST(SerialDevice, OpensRawExclusiveAtTheRateAsked) {
  sim::PseudoTerminal pty;
  SerialDeviceConfig config = device_at(pty.slave_path());
  config.baud = 460800;
  const SerialOpenResult first = open_serial_device(config);
  ASSERT_GE(first.fd, 0) << first.error;
  termios tio{};
  ASSERT_EQ(::tcgetattr(first.fd, &tio), 0);
  EXPECT_EQ(tio.c_lflag & (ECHO | ICANON | ISIG | IEXTEN), 0u);  // raw: no echo, no line editing, no signals
  EXPECT_EQ(tio.c_oflag & OPOST, 0u);                             // no output translation
  EXPECT_EQ(tio.c_iflag & (ICRNL | IXON | IXOFF | ISTRIP), 0u);   // nor input translation or XON/XOFF
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_cflag & (PARENB | CSTOPB | CRTSCTS), 0u);       // 8N1, no flow control unless asked
  EXPECT_EQ(tio.c_cflag & (CLOCAL | CREAD), static_cast<tcflag_t>(CLOCAL | CREAD));
  EXPECT_EQ(tio.c_cc[VMIN], 1);
  EXPECT_EQ(::cfgetospeed(&tio), static_cast<speed_t>(B460800));
  EXPECT_EQ(::cfgetispeed(&tio), static_cast<speed_t>(B460800));
  // A second opener is refused while the first holds it, and welcome once it let go.
  const SerialOpenResult second = open_serial_device(config);
  EXPECT_LT(second.fd, 0);
  EXPECT_NE(second.error.find("in use by another process"), std::string::npos) << second.error;
  ::close(first.fd);
  const SerialOpenResult third = open_serial_device(config);
  EXPECT_GE(third.fd, 0) << third.error;
  ::close(third.fd);
}

TEST(SerialDevice, HardwareFlowControlOnlyWhenAsked) {
  sim::PseudoTerminal pty;
  SerialDeviceConfig config = device_at(pty.slave_path());
  config.flow = FlowControl::rtscts;
  const SerialOpenResult opened = open_serial_device(config);
  ASSERT_GE(opened.fd, 0) << opened.error;
  termios tio{};
  ASSERT_EQ(::tcgetattr(opened.fd, &tio), 0);
  EXPECT_NE(tio.c_cflag & CRTSCTS, 0u);
  ::close(opened.fd);
}

TEST(SerialDevice, ClearErrorsForAMissingDeviceAndForAFileThatIsNoTerminal) {
  const SerialOpenResult missing = open_serial_device(device_at("/dev/fogbot-no-such-device"));
  EXPECT_LT(missing.fd, 0);
  EXPECT_EQ(missing.error, "/dev/fogbot-no-such-device: no such device");
  const SerialOpenResult null = open_serial_device(device_at("/dev/null"));
  EXPECT_LT(null.fd, 0);
  EXPECT_EQ(null.error, "/dev/null is not a serial device (not a terminal)");
}

TEST(SerialDevice, RatesOutsideTheSupportedSetAreRefusedWithTheReason) {
  SerialDeviceConfig c = device_at("/dev/ttyX");
  for (std::uint32_t baud : supported_bauds()) {
    c.baud = baud;
    EXPECT_NO_THROW(c.validate()) << baud;
  }
  // 10 bits a byte, a 53-byte state frame 200 times a second plus a 39-byte statistics frame each
  // second: 10 * (200 * 53 + 39) = 106390 bit/s, 92 % of 115200.
  EXPECT_DOUBLE_EQ(link_bits_per_second(), 106390.0);
  c.baud = 115200;
  try {
    c.validate();
    ADD_FAILURE() << "115200 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--baud 115200: too slow for the link"), std::string::npos) << e.what();
  }
  c.baud = 12345;
  try {
    c.validate();
    ADD_FAILURE() << "12345 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--baud 12345: not a supported rate; supported: 230400, 460800"),
              std::string::npos)
        << e.what();
  }
  c.baud = 921600;
  c.path.clear();
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

class SerialBalancerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    pty_ = std::make_unique<sim::PseudoTerminal>();
    pty_->link_at(link_);
    controller_ = std::make_unique<ControllerEnd>(pty_->master());
    SerialBalancerConfig config;
    config.device = device_at(link_);
    balancer_ = std::make_unique<SerialBalancer>(io_, config);
  }
  void TearDown() override {
    balancer_.reset();
    pty_.reset();
    ::unlink(link_.c_str());
  }
  // One edge tick at now_us with this set-point.
  void tick(float linear_mps, std::int64_t now_us) {
    balancer_->command(BalancerSetpoint{Setpoint{linear_mps, 0.0F, 0.3F}, ArmCommand{}}, now_us);
    io_.poll();
    io_.restart();
  }
  // The state reaches the balancer (its report shows the speed).
  bool deliver(const Bytes& frame, float linear_mps) {
    controller_->write(frame);
    return run_until(io_, [&] { return balancer_->report() && balancer_->report()->linear_mps == linear_mps; });
  }

  std::string link_ = temp_link("serial-balancer");
  transport::asio::io_context io_;
  std::unique_ptr<sim::PseudoTerminal> pty_;
  std::unique_ptr<ControllerEnd> controller_;
  std::unique_ptr<SerialBalancer> balancer_;
};

TEST_F(SerialBalancerTest, OneCommandFramePerTickAndStatesBecomeTheReport) {
  const std::int64_t t0 = transport::now_us();
  std::vector<fogbot_link_command> got;
  for (int i = 0; i < 10; ++i) {
    tick(0.01F * static_cast<float>(i), t0 + i * 5000);
    ASSERT_TRUE(run_until(io_, [&] {
      for (const auto& c : controller_->read_commands()) got.push_back(c);
      return got.size() == static_cast<std::size_t>(i + 1);
    }));
  }
  EXPECT_EQ(got[7].linear_mps, 0.07F);
  EXPECT_EQ(got[7].height_m, 0.3F);
  EXPECT_FALSE(balancer_->connected());  // nothing heard yet
  ASSERT_TRUE(deliver(controller_->state(0.125F, FOGBOT_LINK_COMMAND_FRESH), 0.125F));
  tick(0, transport::now_us());
  EXPECT_TRUE(balancer_->connected());
  // The controller's lifetime ran out: it does not hear us, so the link is down.
  ASSERT_TRUE(deliver(controller_->state(0.0625F, FOGBOT_LINK_COMMAND_EXPIRED), 0.0625F));
  tick(0, transport::now_us());
  EXPECT_FALSE(balancer_->connected());
  EXPECT_EQ(balancer_->link_report()["down_reason"], "controller_not_hearing");
  EXPECT_EQ(balancer_->link_report()["sent"]["frames"], 12);
}

TEST_F(SerialBalancerTest, CorruptedStatesAreCountedAndNeverReported) {
  ASSERT_TRUE(deliver(controller_->state(0.1F, FOGBOT_LINK_COMMAND_FRESH), 0.1F));
  // 200 states of 0.5 m/s, each hit by a fault. A fault may leave a frame whole (a dropped delimiter,
  // noise between frames); then it arrives as sent. Whatever arrives must be a state as sent: the
  // report shows 0.1 or 0.5, never a value a corrupted frame would carry.
  sim::ByteStreamFaults faults(sim::ByteFaultConfig{1.0, 32, 3});
  for (int i = 0; i < 200; ++i) {
    const Bytes bad = faults.apply(controller_->state(0.5F, FOGBOT_LINK_COMMAND_FRESH));
    if (bad.empty()) continue;  // truncated to nothing
    controller_->write(bad);
    const auto before = balancer_->link_report()["received"]["bytes"].get<std::uint64_t>();
    run_until(io_, [&] { return balancer_->link_report()["received"]["bytes"].get<std::uint64_t>() > before; });
    const float shown = static_cast<float>(balancer_->report()->linear_mps);
    ASSERT_TRUE(shown == 0.1F || shown == 0.5F) << shown << " after frame " << i;
  }
  // Then a clean one: the link recovers at the next frame.
  ASSERT_TRUE(deliver(controller_->state(0.2F, FOGBOT_LINK_COMMAND_FRESH), 0.2F));
  const auto r = balancer_->link_report()["received"];
  EXPECT_GT(r["crc_errors"].get<int>() + r["framing_errors"].get<int>(), 100) << r.dump();
  // Every frame sent is either taken or counted as dropped by the next good frame's sequence number.
  EXPECT_EQ(r["frames"].get<int>() + r["drops"].get<int>(), 202) << r.dump();
  EXPECT_GT(r["resyncs"].get<int>(), 0) << r.dump();
}

TEST_F(SerialBalancerTest, ADeviceThatClosesIsReportedDownAndReopenedWhenItIsBack) {
  ASSERT_TRUE(deliver(controller_->state(0.1F, FOGBOT_LINK_COMMAND_FRESH), 0.1F));
  tick(0, transport::now_us());
  ASSERT_TRUE(balancer_->connected());
  // Unplugged: the pty goes, and its link with it.
  controller_.reset();
  pty_.reset();
  ASSERT_TRUE(run_until(io_, [&] { return balancer_->link_report()["closes"] == 1; }));
  tick(0, transport::now_us());
  EXPECT_FALSE(balancer_->connected());
  EXPECT_EQ(balancer_->link_report()["down_reason"], "device_closed");
  // Ticks while it is away try again every 200 ms and fail without stopping anything.
  const std::int64_t t = transport::now_us();
  tick(0, t + 250'000);
  tick(0, t + 300'000);  // not due
  EXPECT_EQ(balancer_->link_report()["reopen_attempts"], 1);
  // Plugged in again: a new pty behind the same path.
  pty_ = std::make_unique<sim::PseudoTerminal>();
  pty_->link_at(link_);
  controller_ = std::make_unique<ControllerEnd>(pty_->master());
  tick(0, t + 450'000);
  EXPECT_EQ(balancer_->link_report()["reopens"], 1);
  ASSERT_TRUE(deliver(controller_->state(0.3F, FOGBOT_LINK_COMMAND_FRESH), 0.3F));
  balancer_->command(BalancerSetpoint{}, transport::now_us());
  EXPECT_TRUE(balancer_->connected());
  EXPECT_TRUE(run_until(io_, [&] { return !controller_->read_commands().empty(); }));
}

TEST(SerialBalancer, AMissingDeviceIsRefusedAtStartUpNamingTheFlag) {
  transport::asio::io_context io;
  SerialBalancerConfig config;
  config.device = device_at("/dev/fogbot-no-such-device");
  try {
    SerialBalancer balancer(io, config);
    ADD_FAILURE() << "opened a missing device";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--device /dev/fogbot-no-such-device: no such device");
  }
}

}  // namespace
}  // namespace fogbot::edge
