#include <gtest/gtest.h>
#include <sodium.h>

#include <cstddef>
#include <cmath>
#include <limits>
#include <tuple>

#include "protocol/codec.hpp"
#include "protocol/frame_assembly.hpp"
#include "protocol/wire.hpp"
#include "tests/protocol/test_support.hpp"

namespace fogbot::protocol {
namespace {

using test::encode_vec;
using test::fixed_key;
using test::ring_with;

constexpr std::uint32_t kSender = 42;

Header header(std::uint64_t seq = 7) { return Header{MessageType::hello, kSender, seq, 123456789}; }

// A calibrated webcam; every value exact in binary32, so that the round trip compares equal.
CameraInfo camera_info() {
  CameraInfo info;
  info.revision = 0xA1B2C3D4;
  camera::CameraModel& k = info.camera.model;
  k.width_px = 640;
  k.height_px = 480;
  k.fx_px = 612.5;
  k.fy_px = 611.75;
  k.cx_px = 321.25;
  k.cy_px = 238.5;
  k.k1 = -0.25;
  k.k2 = 0.0625;
  k.p1 = 0.0009765625;
  k.p2 = -0.00048828125;
  info.camera.pickup = camera::PickupGeometry{0, 0.15625, 200.5, 0.375};  // grasp 612.5 * 0.156 / 200.5 = 0.48 m
  return info;
}

std::vector<Message> one_of_each() {
  Telemetry t;
  t.robot_time_us = 5'000'000;
  t.liveness_state = protocol::LivenessState::active;
  t.active_source = protocol::CommandSource::teleop;
  t.estopped = true;
  t.box_grasped = true;
  t.camera_stopped = true;
  t.linear_mps = 0.25f;
  t.lean_rad = -0.01f;
  t.teleop = SourceLink{41.5f, 100, 2, 1, 0, 3};
  t.rejected = 9;
  Detections d;
  d.frame_id = 77;
  d.capture_time_us = 999;
  d.width_px = 640;
  d.height_px = 480;
  d.detect_ms = 4.5f;
  d.count = 2;
  d.tags[0].id = 3;
  d.tags[0].corners_px = {1, 2, 3, 4, 5, 6, 7, 8};
  d.tags[1].id = 11;
  d.tags[1].size_px = 192.0f;
  static const std::vector<std::uint8_t> jpeg(300, 0xAB);
  FrameFragment f;
  f.frame_id = 5;
  f.capture_time_us = 1000;
  f.width_px = 640;
  f.height_px = 480;
  f.index = 1;
  f.count = 3;
  f.parity = 2;
  f.offset = 300;
  f.total_bytes = 900;
  f.data = jpeg;
  PickupStatus p;
  p.phase = protocol::PickupPhase::align_height;
  p.tag_id = 0;
  p.pickup_id = 0x0123'4567'89AB'CDEFULL;
  p.size_px = 150;
  p.target_size_px = 192;
  p.reason = "aligning height";
  RobotList list;
  list.request_id = 9;
  list.first = 64;
  list.total = 66;
  list.count = 2;
  list.entries[0] = RobotListEntry{100, 2, RobotLinkState::online, 12.5f, 30.0f};
  list.entries[1] = RobotListEntry{101, 0, RobotLinkState::offline, 0.0f, 0.0f};
  return {Hello{PeerRole::robot, 0, "edge-100", 1'700'000'000'000'123ull},
          HelloAck{HelloResult::accepted, 1001, 3000},
          Drive{CommandSource::teleop, true, 300, 0.4f, -0.5f, 0.01f, 99, -5},
          Stop{CommandSource::pickup, 2, 100, 12345},
          EStop{1, 77},
          EStopRelease{0, 78},
          Arm{ArmActionKind::disco, 4},
          Mode{ModeKind::start_pickup, 586, 8},
          t,
          d,
          f,
          Ping{17},
          Pong{17, 100, 250},
          p,
          Event{EventCode::pickup_cancelled_by_operator, "operator drove"},
          BalancerCommand{0.1f, 0.2f, 0.45f, ArmActionKind::grasp, 3},
          BalancerState{10, 0.1f, 0.0f, 0.45f, 0.02f, 0.01f, 1.0f, 2.0f, 0.5f, false, ArmPhase::closing, true},
          ListRequest{9, 64},
          list,
          camera_info(),
          CameraInfoAck{0xC0FFEE},
          CameraFeedback{4'000'000'000u, 390'000'000u, 100'000'000u, StreamRateReport{3'000'000'000u, 45'000}}};
}

TEST(Codec, EveryMessageRoundTrips) {
  const Key key = fixed_key();
  const Keyring ring = ring_with(kSender, key);
  const auto messages = one_of_each();
  // 22 message types, one of each, in MessageType order.
  ASSERT_EQ(messages.size(), 22u);
  for (std::size_t i = 0; i < messages.size(); ++i) {
    const auto bytes = encode_vec(header(), messages[i], key);
    ASSERT_GT(bytes.size(), kHeaderBytes + kTagBytes) << i;
    ASSERT_LE(bytes.size(), kMaxDatagramBytes);
    const DecodeResult r = decode(bytes, ring);
    ASSERT_TRUE(r.ok()) << "message " << i << ": " << to_string(r.reject);
    EXPECT_EQ(static_cast<std::size_t>(r.packet.header.type), i + 1);
    EXPECT_EQ(r.packet.header.sender_id, kSender);
    EXPECT_EQ(r.packet.header.seq, 7u);
    EXPECT_EQ(r.packet.header.send_time_us, 123456789);
    EXPECT_TRUE(r.packet.message == messages[i]) << "message " << i;
  }
}

TEST(Codec, HeaderIsLittleEndianAtDocumentedOffsets) {
  const auto bytes = encode_vec(Header{MessageType::hello, 0x01020304, 0x1122334455667788ull, 0x0A0B}, Ping{1},
                                fixed_key());
  // magic 0x4246 -> 46 42; version 1; type ping = 12; sender 04 03 02 01; seq 88 77 ... 11.
  EXPECT_EQ(bytes[0], 0x46);
  EXPECT_EQ(bytes[1], 0x42);
  EXPECT_EQ(bytes[2], 1);
  EXPECT_EQ(bytes[3], 12);
  EXPECT_EQ(bytes[4], 0x04);
  EXPECT_EQ(bytes[7], 0x01);
  EXPECT_EQ(bytes[8], 0x88);
  EXPECT_EQ(bytes[15], 0x11);
  EXPECT_EQ(bytes[16], 0x0B);
  EXPECT_EQ(bytes[17], 0x0A);
  // payload length 4 (the ping id) at offset 24; datagram = 26 + 4 + 32 = 62 bytes.
  EXPECT_EQ(bytes[24], 4);
  EXPECT_EQ(bytes[25], 0);
  EXPECT_EQ(bytes.size(), 62u);
}

TEST(Codec, LargestFragmentFitsOneDatagram) {
  std::vector<std::uint8_t> data(kMaxFragmentDataBytes, 1);
  FrameFragment f;
  f.count = 1;
  f.total_bytes = static_cast<std::uint32_t>(data.size());
  f.data = data;
  auto bytes = encode_vec(header(), f, fixed_key());
  // 26 header + (30 fragment fields + 1112 data) + 32 tag = 1200 bytes exactly.
  EXPECT_EQ(bytes.size(), kMaxDatagramBytes);
  std::vector<std::uint8_t> too_big(data.size() + 1, 1);
  f.data = too_big;
  f.total_bytes = static_cast<std::uint32_t>(too_big.size());
  std::vector<std::uint8_t> out(kMaxDatagramBytes);
  EXPECT_EQ(encode(header(), f, fixed_key(), out), 0u);
}

class Rejects : public ::testing::Test {
 protected:
  Key key = fixed_key();
  Keyring ring = ring_with(kSender, key);
  std::vector<std::uint8_t> good = encode_vec(header(), Drive{CommandSource::teleop, true, 300, 0.3f, 0, 0, 1, 2}, key);

  Reject verdict(const std::vector<std::uint8_t>& bytes) { return decode(bytes, ring).reject; }
  /// Re-signs a tampered datagram so that the check under test, not the tag, rejects it.
  std::vector<std::uint8_t> resign(std::vector<std::uint8_t> bytes) {
    const std::size_t signed_len = bytes.size() - kTagBytes;
    crypto_auth_hmac(bytes, signed_len);
    return bytes;
  }
  void crypto_auth_hmac(std::vector<std::uint8_t>& bytes, std::size_t signed_len) {
    crypto_auth(bytes.data() + signed_len, bytes.data(), signed_len, key.bytes.data());
  }
};

TEST_F(Rejects, GoodDatagramPasses) { EXPECT_EQ(verdict(good), Reject::none); }

TEST_F(Rejects, Truncated) {
  EXPECT_EQ(verdict({}), Reject::truncated);
  EXPECT_EQ(verdict({good.begin(), good.begin() + 57}), Reject::truncated);  // 26 + 32 - 1
}

TEST_F(Rejects, TooLarge) { EXPECT_EQ(verdict(std::vector<std::uint8_t>(kMaxDatagramBytes + 1, 0)), Reject::too_large); }

TEST_F(Rejects, BadMagic) {
  auto b = good;
  b[0] ^= 0xFF;
  EXPECT_EQ(verdict(b), Reject::bad_magic);
}

TEST_F(Rejects, BadVersion) {
  auto b = good;
  b[2] = 2;
  EXPECT_EQ(verdict(resign(b)), Reject::bad_version);
}

TEST_F(Rejects, UnknownType) {
  auto b = good;
  b[3] = 200;
  EXPECT_EQ(verdict(resign(b)), Reject::unknown_type);
  b[3] = 0;
  EXPECT_EQ(verdict(resign(b)), Reject::unknown_type);
}

TEST_F(Rejects, LengthFieldDisagreesWithDatagram) {
  auto b = good;
  b[24] = static_cast<std::uint8_t>(b[24] + 1);
  EXPECT_EQ(verdict(resign(b)), Reject::bad_length);
}

TEST_F(Rejects, PayloadShorterThanItsType) {
  // A ping payload (4 bytes) relabelled as a drive (32 bytes): signed correctly, still rejected.
  auto b = encode_vec(header(), Ping{1}, key);
  b[3] = static_cast<std::uint8_t>(MessageType::drive);
  EXPECT_EQ(verdict(resign(b)), Reject::bad_length);
}

TEST_F(Rejects, APickupStatusWithoutItsPickupIdIsRefused) {
  // The layout before pickup_id: phase u8, retries u8, tag_id i32, then the floats. Cutting the 8 bytes
  // of pickup_id out (payload offset 6) leaves a payload 8 bytes short of its text: bad_length, as any
  // status cut anywhere in its fixed part.
  PickupStatus status;
  status.pickup_id = 77;
  status.reason = "r";
  const auto full = encode_vec(header(), status, key);
  auto old = full;
  old.erase(old.begin() + static_cast<std::ptrdiff_t>(kHeaderBytes + 6),
            old.begin() + static_cast<std::ptrdiff_t>(kHeaderBytes + 14));
  const std::size_t payload = old.size() - kHeaderBytes - kTagBytes;
  old[24] = static_cast<std::uint8_t>(payload);
  old[25] = static_cast<std::uint8_t>(payload >> 8);
  EXPECT_EQ(verdict(resign(old)), Reject::bad_length);
  const auto decoded = decode(full, ring);
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(std::get<PickupStatus>(decoded.packet.message).pickup_id, 77u);
}

TEST_F(Rejects, CameraFeedbackTakesBothLayoutsAndNothingBetween) {
  // 12 bytes (a server that does not measure the rate) and 20 (with bytes_received and
  // queue_delay_us) decode; 16 or 24 are bad_length.
  const CameraFeedback old_layout{10, 2, 1, {}};
  const CameraFeedback with_rate{10, 2, 1, StreamRateReport{123'456, 7'000}};
  for (const CameraFeedback& m : {old_layout, with_rate}) {
    const auto bytes = encode_vec(header(), m, key);
    EXPECT_EQ(bytes.size(), kHeaderBytes + kTagBytes + (m.rate ? 20u : 12u));
    const DecodeResult r = decode(bytes, ring);
    ASSERT_TRUE(r.ok()) << to_string(r.reject);
    EXPECT_EQ(std::get<CameraFeedback>(r.packet.message), m);
  }
  const auto full = encode_vec(header(), with_rate, key);
  const auto with_payload_bytes = [&](std::size_t n) {
    auto b = full;
    b.resize(kHeaderBytes + n);  // the tag is re-made by resign()
    b.resize(kHeaderBytes + n + kTagBytes, 0);
    b[24] = static_cast<std::uint8_t>(n);
    b[25] = static_cast<std::uint8_t>(n >> 8);
    return resign(b);
  };
  EXPECT_EQ(verdict(with_payload_bytes(16)), Reject::bad_length);
  EXPECT_EQ(verdict(with_payload_bytes(24)), Reject::bad_length);
}

TEST_F(Rejects, UnknownSender) {
  auto b = encode_vec(Header{MessageType::hello, 43, 1, 0}, Ping{1}, key);
  EXPECT_EQ(verdict(b), Reject::unknown_sender);
}

TEST_F(Rejects, BadTag) {
  auto b = good;
  b[30] ^= 1;  // a payload byte: the tag no longer matches
  EXPECT_EQ(verdict(b), Reject::bad_tag);
  auto c = good;
  c.back() ^= 1;  // the tag itself
  EXPECT_EQ(verdict(c), Reject::bad_tag);
  Key other = key;
  other.bytes[0] ^= 1;  // a sender with the wrong key
  EXPECT_EQ(verdict(encode_vec(header(), Ping{1}, other)), Reject::bad_tag);
}

TEST_F(Rejects, BadValues) {
  // NaN velocity, an out-of-range enum, a bool that is neither 0 nor 1, a tag count above 8.
  EXPECT_EQ(verdict(encode_vec(header(), Drive{CommandSource::teleop, true, 1, std::nanf(""), 0, 0, 0, 0}, key)),
            Reject::bad_value);
  EXPECT_EQ(verdict(encode_vec(header(),
                               Drive{CommandSource::teleop, true, 1, std::numeric_limits<float>::infinity(), 0, 0, 0, 0},
                               key)),
            Reject::bad_value);
  auto b = good;
  b[kHeaderBytes] = 9;  // source
  EXPECT_EQ(verdict(resign(b)), Reject::bad_value);
  b = good;
  b[kHeaderBytes + 1] = 2;  // deadman
  EXPECT_EQ(verdict(resign(b)), Reject::bad_value);
  Detections d;
  d.count = 0;
  auto det = encode_vec(header(), d, key);
  det[kHeaderBytes + 4 + 8 + 2 + 2 + 4] = 9;  // count field after frame id, time, size, detect_ms
  EXPECT_EQ(verdict(resign(det)), Reject::bad_value);
}

TEST_F(Rejects, TypedValuesBeyondTheirLastName) {
  // Telemetry payload: robot time (8 bytes), liveness (1), active source (1), flags (1), arm phase (1).
  const auto tel = encode_vec(header(), Telemetry{}, key);
  for (const auto& [offset, value, field] : {std::tuple{8, 6, "liveness state"}, std::tuple{9, 2, "active source"},
                                             std::tuple{11, 8, "arm phase"}}) {
    auto b = tel;
    b[kHeaderBytes + offset] = static_cast<std::uint8_t>(value);
    EXPECT_EQ(verdict(resign(b)), Reject::bad_value) << field;
    b[kHeaderBytes + offset] = static_cast<std::uint8_t>(value - 1);  // the last name is accepted
    EXPECT_EQ(verdict(resign(b)), Reject::none) << field;
  }
  auto none_source = tel;
  none_source[kHeaderBytes + 9] = 0xFF;  // no active source
  const auto decoded = decode(resign(none_source), ring);
  ASSERT_TRUE(decoded.ok());
  EXPECT_FALSE(std::get<Telemetry>(decoded.packet.message).active_source.has_value());

  auto status = encode_vec(header(), PickupStatus{}, key);
  status[kHeaderBytes] = 8;  // one past back_off
  EXPECT_EQ(verdict(resign(status)), Reject::bad_value);
  auto event = encode_vec(header(), Event{}, key);
  event[kHeaderBytes] = static_cast<std::uint8_t>(static_cast<int>(kLastEventCode) + 1);  // u16, low byte first
  EXPECT_EQ(verdict(resign(event)), Reject::bad_value);
  // Balancer command: three floats, then the arm action (0: none, 1..4: an ArmActionKind).
  auto command = encode_vec(header(), BalancerCommand{}, key);
  command[kHeaderBytes + 12] = 5;
  EXPECT_EQ(verdict(resign(command)), Reject::bad_value);
  command[kHeaderBytes + 12] = 4;
  const auto disco = decode(resign(command), ring);
  ASSERT_TRUE(disco.ok());
  EXPECT_EQ(std::get<BalancerCommand>(disco.packet.message).arm_action, ArmActionKind::disco);
}

TEST_F(Rejects, ARobotListNeverClaimsMoreEntriesThanAPageHolds) {
  RobotList list;
  list.count = 0;
  auto b = encode_vec(header(), list, key);
  b[kHeaderBytes + 8] = 65;  // count, after request_id u32, first u16, total u16: one over kMaxListEntries
  EXPECT_EQ(verdict(resign(b)), Reject::bad_value);
  // A full page fits a datagram: 9 bytes + 64 entries of 17 bytes = 1097 <= 1142.
  list.count = kMaxListEntries;
  EXPECT_EQ(verdict(encode_vec(header(), list, key)), Reject::none);
}

TEST_F(Rejects, ACameraInfoTheServerCouldNotUseIsABadValue) {
  // Each is refused by RobotCamera::problem(): a negative focal length, a NaN coefficient, a lens
  // that folds within the image (k1 = -2: see camera_model_test), a principal point outside the
  // image, a target size that puts the grasp 612.5 * 0.156 / 5 = 19 m away.
  const CameraInfo good_info = camera_info();
  EXPECT_EQ(verdict(encode_vec(header(), good_info, key)), Reject::none);
  auto refused = [&](auto change) {
    CameraInfo info = good_info;
    change(info);
    return verdict(encode_vec(header(), info, key));
  };
  EXPECT_EQ(refused([](CameraInfo& i) { i.camera.model.fx_px = -1; }), Reject::bad_value);
  EXPECT_EQ(refused([](CameraInfo& i) { i.camera.model.k2 = std::nan(""); }), Reject::bad_value);
  EXPECT_EQ(refused([](CameraInfo& i) { i.camera.model.k1 = -2; }), Reject::bad_value);
  EXPECT_EQ(refused([](CameraInfo& i) { i.camera.model.cx_px = 1000; }), Reject::bad_value);
  EXPECT_EQ(refused([](CameraInfo& i) { i.camera.pickup.target_size_px = 5; }), Reject::bad_value);
  EXPECT_EQ(refused([](CameraInfo& i) { i.camera.pickup.box_tag_id = 600; }), Reject::bad_value);
  // 60 bytes of payload: one byte short is a length error, not a value error.
  auto b = encode_vec(header(), good_info, key);
  EXPECT_EQ(b[24], 60);
}

TEST_F(Rejects, AModeNamingNoTag36h11TagIsABadValue) {
  // A start names a tag of the family, 0..586, or none (-1); anything else is refused, not clamped.
  for (const std::int32_t id : {-1, 0, 3, 586}) {
    EXPECT_EQ(verdict(encode_vec(header(), Mode{ModeKind::start_pickup, id, 5}, key)), Reject::none) << id;
  }
  for (const std::int32_t id : {-2, 587, 100000}) {
    EXPECT_EQ(verdict(encode_vec(header(), Mode{ModeKind::start_pickup, id, 5}, key)), Reject::bad_value) << id;
  }
}

TEST_F(Rejects, FragmentOutsideItsFrame) {
  std::vector<std::uint8_t> data(10, 1);
  FrameFragment f;
  f.count = 2;
  f.index = 2;  // index must be < count
  f.total_bytes = 20;
  f.data = data;
  EXPECT_EQ(verdict(encode_vec(header(), f, key)), Reject::bad_value);
  f.index = 1;
  f.offset = 15;  // 15 + 10 > 20
  EXPECT_EQ(verdict(encode_vec(header(), f, key)), Reject::bad_value);
}

TEST_F(Rejects, ParityFragmentOutsideItsFrame) {
  std::vector<std::uint8_t> shard(10, 1);
  FrameFragment f;
  f.count = 2;
  f.parity = 2;
  f.total_bytes = 20;
  f.data = shard;
  f.index = 3;  // the last parity fragment: indices 0..3
  EXPECT_EQ(verdict(encode_vec(header(), f, key)), Reject::none);
  f.index = 4;  // past count + parity
  EXPECT_EQ(verdict(encode_vec(header(), f, key)), Reject::bad_value);
  f.index = 2;
  f.offset = 10;  // a parity fragment has offset 0
  EXPECT_EQ(verdict(encode_vec(header(), f, key)), Reject::bad_value);
  f.offset = 0;
  f.total_bytes = 21;  // two shards of 10 bytes cannot hold 21
  EXPECT_EQ(verdict(encode_vec(header(), f, key)), Reject::bad_value);
  f.total_bytes = 20;
  f.parity = kMaxParityFragments + 1;
  EXPECT_EQ(verdict(encode_vec(header(), f, key)), Reject::bad_value);
}

TEST_F(Rejects, OverlongText) {
  auto b = encode_vec(header(), Event{EventCode::info, ""}, key);
  // Claim a 200-byte text in a datagram that carries none.
  b[kHeaderBytes + 2] = 200;
  EXPECT_EQ(verdict(resign(b)), Reject::bad_value);
}

TEST(Codec, PeekSender) {
  const auto b = encode_vec(Header{MessageType::hello, 0xABCD, 1, 0}, Ping{1}, fixed_key());
  std::uint32_t id = 0;
  ASSERT_TRUE(peek_sender(b, id));
  EXPECT_EQ(id, 0xABCDu);
  EXPECT_FALSE(peek_sender(std::span<const std::uint8_t>(b.data(), 10), id));
}

TEST(Codec, PeekTypeReadsTheHeadersTypeWithoutTrustingIt) {
  const auto ping = encode_vec(Header{MessageType::ping, 7, 1, 0}, Ping{1}, fixed_key());
  EXPECT_EQ(peek_type(ping), static_cast<std::uint8_t>(MessageType::ping));
  const auto stop = encode_vec(Header{MessageType::stop, 7, 1, 0}, Stop{}, fixed_key());
  EXPECT_EQ(peek_type(stop), static_cast<std::uint8_t>(MessageType::stop));
  EXPECT_EQ(peek_type(std::span<const std::uint8_t>(stop.data(), 10)), 0);  // shorter than a header
}

TEST(Wire, ReaderNeverReadsPastItsEnd) {
  const std::uint8_t three[3] = {1, 2, 3};
  WireReader r(three);
  EXPECT_EQ(r.get<std::uint16_t>(), 0x0201);
  EXPECT_EQ(r.get<std::uint32_t>(), 0u);  // only one byte left: fails, returns zero
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.get_bytes(1).empty());
}

}  // namespace
}  // namespace fogbot::protocol
