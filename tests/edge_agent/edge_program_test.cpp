// fogbot-edge's command line: every bad flag or value is refused with its name, before anything runs.
#include "edge_agent/edge_program.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/camera_model_file.hpp"
#include "protocol/keys.hpp"

namespace fogbot::edge {
namespace {

namespace fs = std::filesystem;

class EdgeProgramTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "fogbot-edge-program-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    protocol::write_key_file(path("robot.key"), {1001, protocol::PeerRole::robot, protocol::generate_key()}, false);
    protocol::write_key_file(path("link.key"), {7, protocol::PeerRole::low_level, protocol::generate_key()}, false);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Parses `args` into options_; returns the exit status parse() asks for (nullopt: run on).
  std::optional<int> parse(std::vector<std::string> args) {
    args.insert(args.begin(), "fogbot-edge");
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    program_ = std::make_unique<cli::Program>("fogbot-edge", "test");
    options_ = EdgeOptions{};
    add_edge_options(program_->app, options_);
    out_.str("");
    err_.str("");
    return program_->parse(static_cast<int>(argv.size()), argv.data(), out_, err_);
  }
  // The text build_edge_config() refuses `args` with (empty if it builds).
  std::string refusal(const std::vector<std::string>& args) {
    if (parse(args)) return "parse refused: " + err_.str();
    try {
      build_edge_config(options_);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
  std::unique_ptr<cli::Program> program_;
  EdgeOptions options_;
  std::ostringstream out_, err_;
};

TEST_F(EdgeProgramTest, DefaultsBuildTheDocumentedConfiguration) {
  ASSERT_FALSE(parse({"--key", path("robot.key")}));
  const EdgeProgramConfig config = build_edge_config(options_);
  // One relay node, id 1 at 127.0.0.1:47100: the single-server system.
  ASSERT_EQ(config.node.nodes.size(), 1U);
  EXPECT_EQ(transport::to_string(config.node.nodes[0].address), "127.0.0.1:47100");
  EXPECT_EQ(config.node.nodes[0].id, 1U);
  EXPECT_EQ(config.node.first_epoch, 0U);  // the node takes its start wall time
  EXPECT_EQ(config.node.key.id, 1001U);
  EXPECT_EQ(config.node.core.mode, LivenessMode::adaptive);
  EXPECT_EQ(config.node.core.fixed_window_us, 250'000);
  // The link time-out of 1 s is the session's silence; pings every 250 ms, hellos every 500 ms.
  EXPECT_EQ(config.node.session.silence_us, 1'000'000);
  EXPECT_EQ(config.node.session.ping_period_us, 250'000);
  EXPECT_EQ(config.node.session.hello_period_us, 500'000);
  EXPECT_DOUBLE_EQ(config.node.duration_s, 0);
  EXPECT_TRUE(std::holds_alternative<SimBalancerConfig>(config.balancer));
  EXPECT_FALSE(config.trace_file);
  EXPECT_FALSE(config.node.trace);
}

TEST_F(EdgeProgramTest, TheVideoRateIsOffByDefaultAdaptiveOrFixed) {
  ASSERT_FALSE(parse({"--key", path("robot.key")}));
  EdgeProgramConfig config = build_edge_config(options_);
  EXPECT_EQ(config.node.video.mode, VideoRateMode::off);
  EXPECT_DOUBLE_EQ(config.node.video.control.pacing_headroom, 3.0);  // used only when adaptive
  // Adaptive, with the simulated camera's quality (60) as the ceiling and its 15 Hz.
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--video-rate", "adaptive"}));
  config = build_edge_config(options_);
  EXPECT_EQ(config.node.video.mode, VideoRateMode::adaptive);
  EXPECT_EQ(config.node.video.quality.max_quality, 60);
  EXPECT_DOUBLE_EQ(config.node.video.frame_rate_hz, 15.0);
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--video-rate", "750"}));
  config = build_edge_config(options_);
  EXPECT_EQ(config.node.video.mode, VideoRateMode::fixed);
  EXPECT_DOUBLE_EQ(config.node.video.fixed_kbps, 750.0);
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--video-rate", "off", "--camera-stream", "off"}));
  config = build_edge_config(options_);
  EXPECT_EQ(config.node.video.mode, VideoRateMode::off);
  EXPECT_FALSE(std::get<SimBalancerConfig>(config.balancer).scene.camera);  // no frames at all
  // The pacing headroom as given (1: at the rate).
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--video-pacing-headroom", "1"}));
  EXPECT_DOUBLE_EQ(build_edge_config(options_).node.video.control.pacing_headroom, 1.0);
  // The start paced at the start rate by default, or unpaced until the first sign of a queue.
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--video-rate", "adaptive"}));
  EXPECT_FALSE(build_edge_config(options_).node.video.control.unpaced_start);
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--video-rate", "adaptive", "--video-start", "unpaced"}));
  EXPECT_TRUE(build_edge_config(options_).node.video.control.unpaced_start);
  // No stream and a camera to stream: one of them.
  EXPECT_NE(refusal({"--key", path("robot.key"), "--camera-stream", "off", "--camera", "/dev/video9"}).find("--camera-stream"),
            std::string::npos);
}

TEST_F(EdgeProgramTest, AShortLinkTimeoutPingsTwicePerTimeout) {
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--link-timeout-ms", "100", "--liveness", "fixed", "--window-ms",
                      "100"}));
  const EdgeProgramConfig config = build_edge_config(options_);
  EXPECT_EQ(config.node.session.silence_us, 100'000);
  EXPECT_EQ(config.node.session.ping_period_us, 50'000);  // 100 ms / 2
  EXPECT_EQ(config.node.core.mode, LivenessMode::fixed);
  EXPECT_EQ(config.node.core.fixed_window_us, 100'000);
}

TEST_F(EdgeProgramTest, TheServerFlagsTakeOneNodePerAddressInOrder) {
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--server", "127.0.0.1:47101,127.0.0.1:47102,127.0.0.1:47103",
                      "--server-id", "3,1,2"}));
  const EdgeProgramConfig config = build_edge_config(options_);
  ASSERT_EQ(config.node.nodes.size(), 3U);
  EXPECT_EQ(config.node.nodes[0].id, 3U);
  EXPECT_EQ(transport::to_string(config.node.nodes[0].address), "127.0.0.1:47101");
  EXPECT_EQ(config.node.nodes[2].id, 2U);
  EXPECT_EQ(transport::to_string(config.node.nodes[2].address), "127.0.0.1:47103");
}

TEST_F(EdgeProgramTest, TheUdpBalancerTakesItsPeerAndLinkKey) {
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--balancer", "udp", "--lowlevel", "127.0.0.1:47301",
                      "--lowlevel-key", path("link.key")}));
  const EdgeProgramConfig config = build_edge_config(options_);
  const auto* udp = std::get_if<UdpBalancerConfig>(&config.balancer);
  ASSERT_NE(udp, nullptr);
  EXPECT_EQ(transport::to_string(udp->peer), "127.0.0.1:47301");
  EXPECT_EQ(udp->key.id, 7U);
}

TEST_F(EdgeProgramTest, TheSerialBalancerTakesItsDeviceRateAndFlowControl) {
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--balancer", "serial", "--device", "/dev/ttyACM0"}));
  const EdgeProgramConfig defaults = build_edge_config(options_);
  const auto* serial = std::get_if<SerialBalancerConfig>(&defaults.balancer);
  ASSERT_NE(serial, nullptr);
  EXPECT_EQ(serial->device.path, "/dev/ttyACM0");
  EXPECT_EQ(serial->device.baud, 921600U);
  EXPECT_EQ(serial->device.flow, FlowControl::none);
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--balancer", "serial", "--device", "/dev/ttyUSB1", "--baud",
                      "2000000", "--flow", "rtscts"}));
  const EdgeProgramConfig config = build_edge_config(options_);
  serial = std::get_if<SerialBalancerConfig>(&config.balancer);
  ASSERT_NE(serial, nullptr);
  EXPECT_EQ(serial->device.baud, 2000000U);
  EXPECT_EQ(serial->device.flow, FlowControl::rtscts);
}

TEST_F(EdgeProgramTest, AMissingSerialDeviceIsRefusedBeforeAnythingRuns) {
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--balancer", "serial", "--device", path("no-such-tty")}));
  try {
    EdgeProgram program(build_edge_config(options_));
    ADD_FAILURE() << "started without its device";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--device " + path("no-such-tty") + ": no such device");
  }
}

TEST_F(EdgeProgramTest, AFlagGivenTwiceTakesItsLastValue) {
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--duration-s", "5", "--duration-s", "7"}));
  EXPECT_DOUBLE_EQ(options_.duration_s, 7);
}

TEST_F(EdgeProgramTest, BadFlagsAndValuesExitTwoNamingTheFlag) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{}, "--key"},
      {{"--key", "k", "--no-such-flag"}, "no-such-flag"},
      {{"--key", "k", "--window-ms", "5"}, "--window-ms"},
      {{"--key", "k", "--window-ms", "6000"}, "--window-ms"},
      {{"--key", "k", "--link-timeout-ms", "20"}, "--link-timeout-ms"},
      {{"--key", "k", "--link-timeout-ms", "soon"}, "--link-timeout-ms"},
      {{"--key", "k", "--duration-s", "-1"}, "--duration-s"},
      {{"--key", "k", "--liveness", "psychic"}, "--liveness"},
      {{"--key", "k", "--balancer", "hydraulic"}, "--balancer"},
      {{"--key", "k", "--server-id", "-3"}, "--server-id"},
      {{"--key", "k", "--flow", "xonxoff"}, "--flow"},
      {{"--key", "k", "--baud", "fast"}, "--baud"},
      {{"--key", "k", "--server-id", "1,0"}, "--server-id: '0' is not an id in 1..4294967295"},
      {{"--key", "k", "--server-id", "1,1"}, "--server-id: id 1 is repeated"},
      {{"--key", "k", "--server-id", "1,"}, "--server-id: an empty element"},
      {{"--key", "k", "--video-rate", "fast"}, "--video-rate"},
      {{"--key", "k", "--video-rate", "8"}, "--video-rate"},
      {{"--key", "k", "--video-pacing-headroom", "0.5"}, "--video-pacing-headroom"},
      {{"--key", "k", "--video-pacing-headroom", "9"}, "--video-pacing-headroom"},
      {{"--key", "k", "--video-start", "slow"}, "--video-start"},
      {{"--key", "k", "--camera-stream", "maybe"}, "--camera-stream"},
      {{"--key", "k", "--balance-law", "lqr"}, "--balance-law: balance law must be cascade or state_feedback, not 'lqr'"},
  };
  for (const auto& [args, flag] : cases) {
    EXPECT_EQ(parse(args), 2) << args.size();
    EXPECT_NE(err_.str().find(flag), std::string::npos) << err_.str();
  }
}

TEST_F(EdgeProgramTest, RefusedConfigurationsNameTheFlagOrFile) {
  const std::string key = path("robot.key");
  EXPECT_NE(refusal({"--key", path("missing.key")}).find("--key: cannot read key file"), std::string::npos);
  EXPECT_NE(refusal({"--key", path("link.key")}).find("is not a robot key"), std::string::npos);
  EXPECT_NE(refusal({"--key", key, "--balancer", "udp"}).find("--balancer udp needs --lowlevel-key"), std::string::npos);
  EXPECT_NE(refusal({"--key", key, "--balancer", "udp", "--lowlevel-key", key}).find("--lowlevel-key"),
            std::string::npos);
  EXPECT_NE(refusal({"--key", key, "--balancer", "udp", "--lowlevel-key", path("link.key"), "--lowlevel", "x"})
                .find("--lowlevel"),
            std::string::npos);
  EXPECT_NE(refusal({"--key", key, "--server", "localhost"}).find("--server"), std::string::npos);
  EXPECT_EQ(refusal({"--key", key, "--server", "127.0.0.1:1,127.0.0.1:2"}),
            "--server-id: 1 id(s) for 2 address(es) in --server");
  EXPECT_EQ(refusal({"--key", key, "--server", "127.0.0.1:1,127.0.0.1:1", "--server-id", "1,2"}),
            "--server: address 127.0.0.1:1 is repeated");
  EXPECT_NE(refusal({"--key", key, "--bind", "1.2.3.4"}).find("--bind"), std::string::npos);
  EXPECT_NE(refusal({"--key", key, "--scene", "moon"}).find("--scene"), std::string::npos);
  EXPECT_NE(refusal({"--key", key, "--balancer", "serial"}).find("--device: a serial device path is needed"),
            std::string::npos);
  EXPECT_NE(refusal({"--key", key, "--balancer", "serial", "--device", "/dev/ttyACM0", "--baud", "115200"})
                .find("--baud 115200: too slow for the link"),
            std::string::npos);
  EXPECT_NE(refusal({"--key", key, "--balancer", "serial", "--device", "/dev/ttyACM0", "--baud", "12345"})
                .find("--baud 12345: not a supported rate"),
            std::string::npos);
  EXPECT_NE(refusal({"--key", key, "--trace", path("no/such/dir/trace.jsonl")}).find("--trace"), std::string::npos);
  // A key file others can read is refused, with the fix in the message.
  fs::permissions(key, fs::perms::group_read | fs::perms::others_read, fs::perm_options::add);
  EXPECT_NE(refusal({"--key", key}).find("chmod 600"), std::string::npos);
}

TEST_F(EdgeProgramTest, TheBalanceLawFlagReachesTheSimulatedRobot) {
  ASSERT_FALSE(parse({"--key", path("robot.key")}));
  EXPECT_EQ(std::get<SimBalancerConfig>(build_edge_config(options_).balancer).scene.controller.law,
            sim::BalanceConfig{}.law);
  for (const sim::BalanceLaw law : {sim::BalanceLaw::cascade, sim::BalanceLaw::state_feedback}) {
    ASSERT_FALSE(parse({"--key", path("robot.key"), "--scene", "empty", "--balance-law", sim::to_string(law)}));
    EXPECT_EQ(std::get<SimBalancerConfig>(build_edge_config(options_).balancer).scene.controller.law, law);
  }
}

TEST_F(EdgeProgramTest, HelpListsEveryFlag) {
  EXPECT_EQ(parse({"--help"}), 0);
  for (const char* flag : {"--server", "--bind", "--key", "--server-id", "--balancer", "--scene", "--seed", "--lowlevel",
                           "--lowlevel-key", "--device", "--baud", "--flow", "--liveness", "--window-ms", "--link-timeout-ms", "--duration-s",
                           "--report", "--trace", "--video-rate", "--video-pacing-headroom", "--video-start", "--camera-stream", "--balance-law"}) {
    EXPECT_NE(out_.str().find(flag), std::string::npos) << flag;
  }
}

TEST_F(EdgeProgramTest, TheSimulatedRobotTellsItsCameraAndTheRealisticPresetReachesTheScene) {
  ASSERT_FALSE(parse({"--key", path("robot.key")}));
  EdgeProgramConfig config = build_edge_config(options_);
  ASSERT_TRUE(config.node.camera_info.has_value());
  const camera::RobotCamera& c = *config.node.camera_info;
  EXPECT_EQ(c.model, camera::CameraModel{});  // the simulated phone camera
  EXPECT_EQ(c.pickup.box_tag_id, 0);          // the scene's tag
  EXPECT_NEAR(c.pickup.target_size_px, 600 * 0.16 / 0.45, 1e-9);
  EXPECT_FALSE(config.camera.has_value());
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--camera-realism", "real"}));
  config = build_edge_config(options_);
  const auto& scene = std::get<SimBalancerConfig>(config.balancer).scene;
  EXPECT_TRUE(scene.camera_config.intrinsics.distorted());
  EXPECT_GT(scene.camera_config.realism.exposure_time_s, 0);
  EXPECT_DOUBLE_EQ(scene.camera_config.realism.frame_period_s, 1.0 / scene.camera_rate_hz);
  // The server is told the distorting model the frames are rendered through.
  EXPECT_EQ(config.node.camera_info->model, scene.camera_config.intrinsics);
}

TEST_F(EdgeProgramTest, ARealCameraTakesItsModelFileAndGeometry) {
  camera::CameraModel lens;
  lens.fx_px = lens.fy_px = 500;
  lens.k1 = -0.1;
  ASSERT_TRUE(camera::write_camera_model_file(path("cam.json"), lens, {}));
  ASSERT_FALSE(parse({"--key", path("robot.key"), "--balancer", "udp", "--lowlevel-key", path("link.key"), "--camera",
                      path("frames/%04d.png"), "--camera-model", path("cam.json"), "--tag-size-m", "0.1",
                      "--grasp-distance-m", "0.5", "--camera-rate-hz", "10"}));
  const EdgeProgramConfig config = build_edge_config(options_);
  ASSERT_TRUE(config.camera.has_value());
  EXPECT_EQ(config.camera->source, path("frames/%04d.png"));
  EXPECT_EQ(config.camera->rate_hz, 10);
  EXPECT_EQ(config.node.camera_info->model, lens);
  EXPECT_EQ(config.node.camera_info->pickup.box_tag_id, -1);  // no scene: any tag
  EXPECT_NEAR(config.node.camera_info->pickup.target_size_px, 100, 1e-9);  // 500 * 0.1 / 0.5
}

TEST_F(EdgeProgramTest, CameraFlagsTheServerCouldNotUseAreRefusedByName) {
  const std::string key = path("robot.key");
  EXPECT_NE(refusal({"--key", key, "--camera-model", path("none.json")}).find("none.json: cannot be read"),
            std::string::npos);
  std::ofstream(path("bad.json")) << "{\"format\": \"fogbot-camera-model\", \"version\": 1}";
  EXPECT_NE(refusal({"--key", key, "--camera-model", path("bad.json")}).find("width_px"), std::string::npos);
  EXPECT_NE(refusal({"--key", key, "--balancer", "udp", "--lowlevel-key", path("link.key"), "--camera-realism", "real"})
                .find("--camera-realism real needs the simulated camera"),
            std::string::npos);
  EXPECT_NE(refusal({"--key", key, "--camera", "0", "--camera-size", "640by480"}).find("--camera-size"),
            std::string::npos);
  // A 640x480 model asked for 320x240 frames: the server would undistort with the wrong intrinsics.
  EXPECT_NE(refusal({"--key", key, "--camera", "0", "--camera-size", "320x240"}).find("the camera model is 640x480"),
            std::string::npos);
  // 600 * 0.16 / 0.1 = 960 px: more than the image.
  EXPECT_NE(refusal({"--key", key, "--grasp-distance-m", "0.1"}).find("target_size_px"), std::string::npos);
}

}  // namespace
}  // namespace fogbot::edge
