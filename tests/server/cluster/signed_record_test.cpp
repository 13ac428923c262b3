// SignedRecord: the bucket values, signed by the writing node's own key.
#include "server/cluster/signed_record.hpp"

#include <gtest/gtest.h>

namespace fogbot::server::cluster {
namespace {

constexpr std::uint32_t kNode = 2, kRobotKeyId = 10;

struct Keys {
  protocol::Key node = protocol::generate_key();
  protocol::Key robot = protocol::generate_key();
  protocol::Keyring ring = [&] {
    protocol::Keyring r;
    r.add(kNode, protocol::PeerRole::server, node);
    r.add(kRobotKeyId, protocol::PeerRole::robot, robot);
    return r;
  }();
};

SignedRecord checkpoint() { return SignedRecord{RecordKind::checkpoint, kNode, 10, 1234, 1'700'000'000'000'000, 55'000, {1, 2, 3, 4}}; }

TEST(SignedRecord, RoundTripsWithItsPayload) {
  Keys k;
  const auto bytes = encode_record(checkpoint(), k.node);
  // 40 header bytes + 4 payload bytes + 32 tag bytes.
  EXPECT_EQ(bytes.size(), kRecordHeaderBytes + 4 + protocol::kTagBytes);
  EXPECT_EQ(kRecordHeaderBytes, 40u);
  const RecordResult r = decode_record(bytes, k.ring);
  ASSERT_TRUE(r.ok()) << to_string(r.reject);
  EXPECT_EQ(r.record, checkpoint());
}

TEST(SignedRecord, RefusesTamperedTruncatedAndMislabelledValues) {
  Keys k;
  const auto good = encode_record(checkpoint(), k.node);
  auto tampered = good;
  tampered[kRecordHeaderBytes] ^= 1;  // a payload byte
  EXPECT_EQ(decode_record(tampered, k.ring).reject, RecordReject::bad_tag);
  EXPECT_EQ(decode_record(std::span(good).first(10), k.ring).reject, RecordReject::truncated);
  auto longer = good;
  longer.push_back(0);
  EXPECT_EQ(decode_record(longer, k.ring).reject, RecordReject::bad_length);
  auto magic = good;
  magic[0] ^= 0xFF;
  EXPECT_EQ(decode_record(magic, k.ring).reject, RecordReject::bad_magic);
  auto version = good;
  version[2] = 9;
  EXPECT_EQ(decode_record(version, k.ring).reject, RecordReject::bad_version);
  auto kind = good;
  kind[3] = 7;
  EXPECT_EQ(decode_record(kind, k.ring).reject, RecordReject::bad_kind);
}

TEST(SignedRecord, OnlyANodeKeyMaySign) {
  Keys k;
  SignedRecord as_robot = checkpoint();
  as_robot.node_id = kRobotKeyId;  // a robot's key is no node's
  EXPECT_EQ(decode_record(encode_record(as_robot, k.robot), k.ring).reject, RecordReject::unknown_node);
  SignedRecord unknown = checkpoint();
  unknown.node_id = 99;
  EXPECT_EQ(decode_record(encode_record(unknown, k.node), k.ring).reject, RecordReject::unknown_node);
}

TEST(SignedRecord, RefusesAPayloadOverTheBound) {
  Keys k;
  SignedRecord big = checkpoint();
  big.payload.resize(kMaxRecordPayloadBytes + 1);
  EXPECT_THROW(encode_record(big, k.node), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::server::cluster
