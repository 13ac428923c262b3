#include <gtest/gtest.h>

#include <sodium.h>

#include <vector>

#include "protocol/cluster_envelope.hpp"
#include "tests/protocol/test_support.hpp"

namespace fogbot::protocol {
namespace {

constexpr std::uint32_t kNode = 2;
constexpr std::uint32_t kRobot = 100;
constexpr std::uint32_t kOperator = 200;

struct Fixture {
  Key node_key = test::fixed_key();
  Key robot_key = [] {
    Key k = test::fixed_key();
    k.bytes[0] ^= 0x55;
    return k;
  }();
  Keyring ring = [&] {
    Keyring r;
    r.add(kNode, PeerRole::server, node_key);
    r.add(kRobot, PeerRole::robot, robot_key);
    return r;
  }();

  std::vector<std::uint8_t> encode(const Message& m, std::uint64_t seq = 10, std::uint32_t sender = kNode,
                                   const Key* key = nullptr) const {
    std::vector<std::uint8_t> out(kMaxEnvelopeBytes);
    out.resize(encode_envelope(Header{MessageType::hello, sender, seq, 5'000}, kRobot, kOperator, m,
                               key ? *key : node_key, out));
    return out;
  }
  static std::vector<std::uint8_t> resign(std::vector<std::uint8_t> bytes, const Key& key) {
    const std::size_t signed_len = bytes.size() - kTagBytes;
    crypto_auth(bytes.data() + signed_len, bytes.data(), signed_len, key.bytes.data());
    return bytes;
  }
};

TEST(ClusterEnvelope, CarriesTheMessageWithItsRobotAndPeer) {
  Fixture f;
  const Drive drive{CommandSource::teleop, true, 500, 0.3f, 0.1f, 0, 77, 123'456};
  const auto bytes = f.encode(drive);
  // 34 header bytes + 32 drive bytes + 32 tag bytes.
  ASSERT_EQ(bytes.size(), kEnvelopeHeaderBytes + 32 + kTagBytes);
  EXPECT_EQ(bytes[0], 0x46);  // 'F'
  EXPECT_EQ(bytes[1], 0x43);  // 'C'
  const auto r = decode_envelope(bytes, f.ring);
  ASSERT_TRUE(r.ok()) << to_string(r.reject);
  EXPECT_EQ(r.envelope.header.sender_id, kNode);
  EXPECT_EQ(r.envelope.header.seq, 10u);
  EXPECT_EQ(r.envelope.header.send_time_us, 5'000);
  EXPECT_EQ(r.envelope.robot_id, kRobot);
  EXPECT_EQ(r.envelope.peer_id, kOperator);
  EXPECT_EQ(r.envelope.header.type, MessageType::drive);
  EXPECT_TRUE(r.envelope.message == Message{drive});
}

TEST(ClusterEnvelope, ALargestCameraFragmentFits) {
  Fixture f;
  const std::vector<std::uint8_t> data(kMaxPayloadBytes - 30, 7);  // a full fragment's data (30 bytes of fields)
  FrameFragment frag;
  frag.count = 1;
  frag.total_bytes = static_cast<std::uint32_t>(data.size());
  frag.data = data;
  const auto bytes = f.encode(frag);
  EXPECT_EQ(bytes.size(), kMaxEnvelopeBytes);
  EXPECT_TRUE(decode_envelope(bytes, f.ring).ok());
}

TEST(ClusterEnvelope, OnlyANodeKeyMaySignOne) {
  Fixture f;
  // Signed correctly with the robot's own key and naming the robot as sender: still refused, so a
  // robot (or an operator) can never speak for a relay node on the cluster.
  const auto bytes = f.encode(Ping{1}, 10, kRobot, &f.robot_key);
  EXPECT_EQ(decode_envelope(bytes, f.ring).reject, Reject::unknown_sender);
  EXPECT_EQ(decode_envelope(f.encode(Ping{1}, 10, 9), f.ring).reject, Reject::unknown_sender);  // no key
}

TEST(ClusterEnvelope, TamperingAndConfusionWithDatagramsAreRejected) {
  Fixture f;
  auto bytes = f.encode(Ping{1});
  auto robot_changed = bytes;
  robot_changed[26] ^= 1;  // the robot id is under the tag
  EXPECT_EQ(decode_envelope(robot_changed, f.ring).reject, Reject::bad_tag);
  // A datagram is not an envelope, and an envelope is not a datagram.
  const auto datagram =
      test::encode_vec(Header{MessageType::hello, kNode, 1, 0}, Drive{CommandSource::teleop, true, 1, 0, 0, 0, 1, 0}, f.node_key);
  EXPECT_EQ(decode_envelope(datagram, f.ring).reject, Reject::bad_magic);
  EXPECT_EQ(decode(bytes, f.ring).reject, Reject::bad_magic);
  EXPECT_EQ(decode_envelope({bytes.begin(), bytes.begin() + 40}, f.ring).reject, Reject::truncated);
  auto longer = bytes;
  longer[32] = static_cast<std::uint8_t>(longer[32] + 1);  // payload length, after the 32 bytes before it
  EXPECT_EQ(decode_envelope(Fixture::resign(longer, f.node_key), f.ring).reject, Reject::bad_length);
  auto bad_type = bytes;
  bad_type[3] = 99;
  EXPECT_EQ(decode_envelope(Fixture::resign(bad_type, f.node_key), f.ring).reject, Reject::unknown_type);
}

TEST(ClusterEnvelope, TheReceiverRefusesReplaysPerNodeAndCountsEveryReject) {
  Fixture f;
  EnvelopeReceiver receiver(f.ring);
  const auto first = f.encode(Ping{1}, 2000);
  EXPECT_TRUE(receiver.accept(first).ok());
  EXPECT_EQ(receiver.accept(first).reject, Reject::replay);
  EXPECT_TRUE(receiver.accept(f.encode(Ping{2}, 1999)).ok());  // reordered inside the window: once
  EXPECT_EQ(receiver.accept(f.encode(Ping{3}, 30)).reject, Reject::too_old);  // 1970 behind: outside 1024
  EXPECT_EQ(receiver.accept(std::vector<std::uint8_t>(10, 0)).reject, Reject::truncated);
  EXPECT_EQ(receiver.accepted(), 2u);
  EXPECT_EQ(receiver.rejects()[static_cast<std::size_t>(Reject::replay)], 1u);
  EXPECT_EQ(receiver.rejects()[static_cast<std::size_t>(Reject::too_old)], 1u);
  EXPECT_EQ(receiver.rejects()[static_cast<std::size_t>(Reject::truncated)], 1u);
}

}  // namespace
}  // namespace fogbot::protocol
