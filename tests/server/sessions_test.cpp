// SessionTable's per-datagram refresh: the overload without an address (used when a datagram comes
// from the address the server already has) refreshes the session and leaves its address alone.
#include <gtest/gtest.h>

#include "server/sessions.hpp"

namespace fogbot::server {
namespace {

class SessionsHeard : public ::testing::Test {
 protected:
  SessionsHeard() : table_(keys(), AccessList{}, 8, 1'000'000) {}
  static const protocol::Keyring& keys() {
    static const protocol::Keyring ring = [] {
      protocol::Keyring k;
      k.add(10, protocol::PeerRole::robot, protocol::generate_key());
      return k;
    }();
    return ring;
  }
  SessionTable table_;
};

TEST_F(SessionsHeard, WithoutAnAddressRefreshesAndKeepsTheAddress) {
  ASSERT_EQ(table_.hello(10, protocol::Hello{protocol::PeerRole::robot, 0, "r"}, PeerAddress{"127.0.0.1:4000"}, 100),
            protocol::HelloResult::accepted);
  Session* s = table_.heard(10, 250);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->address, PeerAddress{"127.0.0.1:4000"});
  EXPECT_EQ(s->last_heard_us, 250);
  EXPECT_EQ(s->datagrams, 2u);  // the hello and this datagram
  // Silent for the timeout after the refresh at 250 us, not after the hello: expires after 1 000 250 us.
  EXPECT_TRUE(table_.expire(1'000'250).empty());
  EXPECT_EQ(table_.expire(1'000'251).size(), 1u);
}

TEST_F(SessionsHeard, WithANewAddressMovesTheSession) {
  table_.hello(10, protocol::Hello{protocol::PeerRole::robot, 0, "r"}, PeerAddress{"127.0.0.1:4000"}, 100);
  Session* s = table_.heard(10, PeerAddress{"127.0.0.1:4001"}, 200);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->address, PeerAddress{"127.0.0.1:4001"});
}

TEST_F(SessionsHeard, UnknownPeerIsNotRegistered) {
  EXPECT_EQ(table_.heard(10, 100), nullptr);  // no hello yet
  EXPECT_EQ(table_.heard(99, 100), nullptr);  // no key at all
  EXPECT_EQ(table_.size(), 0u);
}

}  // namespace
}  // namespace fogbot::server
