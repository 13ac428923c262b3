// NatsLink against a real three-server NATS cluster with JetStream (scenario::NatsCluster):
// messages, every key-value operation, the watch, a bounded stop, and the key-value latency as the
// relay sees it, before and after the loss of the NATS server it is connected to.
#include "server/cluster/nats_link.hpp"

#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/percentiles_json.hpp"
#include "protocol/transport/endpoint.hpp"
#include "scenario/nats_cluster.hpp"

namespace fogbot::server::cluster {
namespace {

using namespace std::chrono_literals;

scenario::NatsCluster start_cluster(std::uint32_t seed) {
  scenario::NatsClusterConfig config;
  config.seed = static_cast<std::uint32_t>(::getpid()) * 7 + seed;
  config.name = "linktest";
  return scenario::NatsCluster(config);
}

NatsLinkConfig link_config(const scenario::NatsCluster& nats, int first, const std::string& prefix) {
  NatsLinkConfig c;
  c.servers = nats.url_list(first);
  c.name = "test";
  c.replicas = 3;
  c.attach_bucket = prefix + "_attach";
  c.pickup_bucket = prefix + "_pickup";
  return c;
}

/// What a link's handlers saw, on the test's io thread.
struct Seen {
  std::vector<std::pair<Subscription, std::vector<std::uint8_t>>> messages;
  std::vector<KvResult> results;
  std::vector<KvEntry> watched;
  NatsLinkHandlers handlers() {
    return NatsLinkHandlers{
        [this](const Subscription& on, std::span<const std::uint8_t> b) { messages.emplace_back(on, std::vector(b.begin(), b.end())); },
        [this](KvResult r) { results.push_back(std::move(r)); },
        [this](const KvEntry& e) { watched.push_back(e); }};
  }
};

bool run_until(boost::asio::io_context& io, const std::function<bool()>& done, std::chrono::milliseconds limit = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!done() && std::chrono::steady_clock::now() < deadline) {
    io.run_for(5ms);
    io.restart();
  }
  return done();
}

std::vector<std::uint8_t> bytes(const std::string& text) { return {text.begin(), text.end()}; }

TEST(NatsLink, CarriesMessagesAndEveryKeyValueOperationAndWatchesTheAttachBucket) {
  scenario::NatsCluster nats = start_cluster(1);
  boost::asio::io_context io;
  Seen a_seen, b_seen;
  NatsLink a(io, link_config(nats, 0, "t1"), a_seen.handlers());
  NatsLink b(io, link_config(nats, 1, "t1"), b_seen.handlers());
  ASSERT_TRUE(run_until(io, [&] { return a.stats().buckets_ready && b.stats().buckets_ready; })) << nats.log_tail(0);

  // A message from a to b's subscription (the subscription takes effect on b's thread first).
  const Subscription on{SubjectKind::robot_down, 10};
  b.subscribe("t1.robot.10.down", on);
  ASSERT_TRUE(run_until(io, [&] {
    a.publish("t1.robot.10.down", bytes("drive"), SubjectKind::robot_down);
    io.run_for(20ms);
    return !b_seen.messages.empty();
  }));
  EXPECT_EQ(b_seen.messages[0].first, on);
  EXPECT_EQ(b_seen.messages[0].second, bytes("drive"));
  // Counted by a's publisher thread once cnats' publish call returns, which can be after b has the
  // message (it is written at once): the count follows within moments.
  EXPECT_TRUE(run_until(io, [&] { return a.stats().published[static_cast<std::size_t>(SubjectKind::robot_down)] >= 1u; }, 2s));

  // Create, a second create (conflict, with the value now), update on the right and a wrong revision.
  auto kv = [&](KvRequest r) {
    a_seen.results.clear();
    EXPECT_TRUE(a.kv(std::move(r)));
    EXPECT_TRUE(run_until(io, [&] { return !a_seen.results.empty(); }));
    return a_seen.results.at(0);
  };
  const KvResult created = kv({Bucket::attach, KvOpKind::create, "r10", bytes("one"), 0, 1, 0});
  ASSERT_EQ(created.status, KvStatus::ok) << to_string(created.status);
  EXPECT_EQ(created.tag, 1u);
  const KvResult again = kv({Bucket::attach, KvOpKind::create, "r10", bytes("two"), 0, 2, 0});
  EXPECT_EQ(again.status, KvStatus::conflict);
  ASSERT_TRUE(again.current);
  EXPECT_EQ(again.current->value, bytes("one"));
  EXPECT_EQ(again.current->revision, created.revision);
  const KvResult stale = kv({Bucket::attach, KvOpKind::update, "r10", bytes("three"), created.revision + 100, 3, 0});
  EXPECT_EQ(stale.status, KvStatus::conflict);
  const KvResult updated = kv({Bucket::attach, KvOpKind::update, "r10", bytes("four"), created.revision, 4, 0});
  ASSERT_EQ(updated.status, KvStatus::ok);
  EXPECT_GT(updated.revision, created.revision);
  // The pickup bucket: put, get, delete, get.
  EXPECT_EQ(kv({Bucket::pickup, KvOpKind::put, "r10", bytes("cp"), 0, 5, 0}).status, KvStatus::ok);
  // A get may be answered by a replica (JetStream's direct get) a moment behind the put.
  KvResult read;
  for (int attempt = 0; attempt < 50; ++attempt) {
    read = kv({Bucket::pickup, KvOpKind::get, "r10", {}, 0, 6, 0});
    if (read.status == KvStatus::ok) break;
    io.run_for(20ms);
  }
  ASSERT_EQ(read.status, KvStatus::ok) << read.error;
  EXPECT_EQ(read.current->value, bytes("cp"));
  EXPECT_EQ(kv({Bucket::pickup, KvOpKind::erase, "r10", {}, 0, 7, 0}).status, KvStatus::ok);
  EXPECT_EQ(kv({Bucket::pickup, KvOpKind::get, "r10", {}, 0, 8, 0}).status, KvStatus::not_found);

  // b's watch saw a's attach writes, the last one last.
  ASSERT_TRUE(run_until(io, [&] { return !b_seen.watched.empty() && b_seen.watched.back().value == bytes("four"); }));
  EXPECT_EQ(b_seen.watched.back().key, "r10");
  EXPECT_EQ(b_seen.watched.back().revision, updated.revision);
  a.stop();
  b.stop();
}

TEST(NatsLink, StopsPromptlyEvenWhenTheWholeClusterIsGone) {
  scenario::NatsCluster nats = start_cluster(2);
  boost::asio::io_context io;
  Seen seen;
  NatsLink link(io, link_config(nats, 0, "t2"), seen.handlers());
  ASSERT_TRUE(run_until(io, [&] { return link.stats().buckets_ready; }));
  for (int i = 0; i < 3; ++i) nats.kill(i);
  // Writes that can never be answered, and messages for the reconnect buffer.
  for (int i = 0; i < 10; ++i) {
    link.kv({Bucket::pickup, KvOpKind::put, robot_key(static_cast<std::uint32_t>(i + 1)), bytes("x"), 0, 0, 0});
    link.publish("t2.node.1", bytes("ping"), SubjectKind::node);
  }
  io.run_for(300ms);  // a write is under way, waiting for an answer
  const auto start = std::chrono::steady_clock::now();
  link.stop();
  const auto took = std::chrono::steady_clock::now() - start;
  // Closing the connection cuts a waiting key-value call short: far less than its 2 s time-out.
  EXPECT_LT(took, 1500ms) << std::chrono::duration_cast<std::chrono::milliseconds>(took).count() << " ms";
  io.run_for(50ms);  // posted results after stop are never handed over
}

/// The latency of checkpoint-like writes (5 Hz) as the relay sees them: from being queued on the
/// network thread to the result there. Prints the figures as JSON (docs/fleet.md quotes them).
TEST(NatsLink, KeyValueLatencyAndItsStallAfterTheLossOfTheConnectedServer) {
  scenario::NatsCluster nats = start_cluster(3);
  boost::asio::io_context io;
  Seen seen;
  // The worst case: the server lost is the one the link is connected to and the one that leads the
  // bucket's stream, so that JetStream must elect a new leader before a write can take.
  std::optional<int> leader;
  {
    NatsLink creator(io, link_config(nats, 0, "t3"), seen.handlers());
    ASSERT_TRUE(run_until(io, [&] { return creator.stats().buckets_ready; }));
    ASSERT_TRUE(run_until(io, [&] { return (leader = nats.stream_leader("KV_t3_pickup")).has_value(); }));
  }
  NatsLink link(io, link_config(nats, *leader, "t3"), seen.handlers());
  ASSERT_TRUE(run_until(io, [&] { return link.stats().buckets_ready && link.stats().connected; }));
  EXPECT_EQ(link.stats().connected_url, nats.url(*leader));
  struct Sample {
    std::int64_t queued_us, seen_us;
    KvStatus status;
  };
  std::vector<Sample> samples;
  std::map<std::uint64_t, std::int64_t> queued;
  std::uint64_t tag = 0;
  const std::int64_t start_us = transport::now_us();
  std::int64_t killed_us = 0, next_us = start_us;
  // Until a write queued after the kill took (JetStream's election takes 4 to 9 s or more) and a
  // second more, at most 20 s.
  std::int64_t took_after_kill_us = 0;
  while (transport::now_us() - start_us < 20'000'000 && (took_after_kill_us == 0 || transport::now_us() - took_after_kill_us < 1'000'000)) {
    const std::int64_t now = transport::now_us();
    if (now >= next_us) {
      next_us += 200'000;
      queued[++tag] = now;
      link.kv({Bucket::pickup, KvOpKind::put, "r10", std::vector<std::uint8_t>(2000, 7), 0, tag, now});
    }
    if (killed_us == 0 && now - start_us > 4'000'000) {
      nats.kill(*leader);
      killed_us = transport::now_us();
    }
    io.run_for(5ms);
    io.restart();
    for (const KvResult& r : seen.results) {
      samples.push_back({r.queued_us, transport::now_us() - r.queued_us, r.status});
      if (killed_us != 0 && r.queued_us >= killed_us && r.status == KvStatus::ok && took_after_kill_us == 0) {
        took_after_kill_us = transport::now_us();
      }
    }
    seen.results.clear();
  }
  link.stop();
  auto summarize = [&](bool after) {
    std::vector<double> us;
    std::uint64_t failed = 0;
    for (const Sample& s : samples) {
      const bool answered_after_kill = s.queued_us + s.seen_us >= killed_us;
      if (answered_after_kill != after) continue;
      us.push_back(static_cast<double>(s.seen_us));
      if (s.status != KvStatus::ok) ++failed;
    }
    using stats::Stat;
    nlohmann::json j = stats::to_json(stats::summarize(us), {Stat::median, Stat::p90, Stat::p99, Stat::max}, "_us");
    j["failed"] = failed;
    return j;
  };
  // Writes do not take while JetStream elects a new leader for the bucket's stream (when the lost
  // server led it): from the kill to the first write queued after it that took.
  std::int64_t unavailable_us = -1;
  for (const Sample& s : samples) {
    if (s.queued_us >= killed_us && s.status == KvStatus::ok) {
      unavailable_us = s.queued_us - killed_us;
      break;
    }
  }
  nlohmann::json report{{"before_kill", summarize(false)},
                        {"writes_unavailable_after_kill_ms", unavailable_us / 1000},
                        {"after_kill", summarize(true)},
                        {"killed_leader_of_stream", true},
                        {"reconnects", link.stats().reconnects},
                        {"connected_after", link.stats().connected_url}};
  std::cout << "kv_latency " << report.dump() << std::endl;
  RecordProperty("kv_latency", report.dump());
  EXPECT_GE(link.stats().reconnects, 1u);
  // Every write was answered (done, refused or timed out) within the link's 2 s time-out and a
  // margin: the worker never hangs, whatever JetStream is doing.
  EXPECT_LT(report["after_kill"]["max_us"].get<double>(), 2.5e6);
  EXPECT_GT(report["after_kill"]["count"].get<int>(), 15);  // 5 Hz for at least the 4 s of an election
  EXPECT_GE(unavailable_us, 0) << "no write took after the kill";
  EXPECT_NE(nats.stream_leader("KV_t3_pickup"), leader);  // a new leader was elected
}

}  // namespace
}  // namespace fogbot::server::cluster
