#pragma once
// What a relay node's fleet part measured and counted beyond its pure parts' own counters: the
// key-value operations' latencies as the relay sees them (from being queued on the network thread
// to the result back there) and the cnats call alone, the slowest operations with their time (a
// stall after the loss of a NATS server shows there), and the refusals of bad input. Plain data.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "server/cluster/signed_record.hpp"
#include "server/report_samples.hpp"

namespace fogbot::server::cluster {

/// One kind of key-value operation of one bucket: how it ended, and how long it took.
struct KvFigures {
  std::uint64_t ok = 0, not_found = 0, conflict = 0, failed = 0, refused = 0;
  ReportSamples call_us;  // the cnats call
  ReportSamples seen_us;  // queued on the network thread -> result handled there
  /// The longest time operations failed in a row: from the first failure's queueing to the next
  /// success's (JetStream electing a stream leader after the loss of a server shows here).
  std::int64_t failing_since_us = -1;
  std::int64_t longest_failing_us = 0;
  std::string last_error;
};

/// An operation slower than FleetMeasurements::kSlowUs, when it ended.
struct SlowKvOp {
  double t_s = 0;  // since the node started
  std::string bucket, kind, status;
  std::int64_t seen_us = 0;
};

struct FleetMeasurements {
  static constexpr std::int64_t kSlowUs = 100'000;
  static constexpr std::size_t kMaxSlow = 200;

  std::int64_t start_us = 0;
  std::array<KvFigures, 2> writes;  // per Bucket: create, update, put, erase
  std::array<KvFigures, 2> reads;   // per Bucket: get
  std::vector<SlowKvOp> slow;
  std::array<std::uint64_t, kRecordRejects> record_rejects{};
  std::uint64_t bad_keys = 0;          // watch values of keys that are not r<ROBOT>
  std::uint64_t wrong_record = 0;      // a record of another kind or robot than its key says
  std::uint64_t subject_mismatch = 0;  // an envelope about another robot than its subject's
  std::uint64_t relay_moved_sent = 0;
  std::uint64_t checkpoints_unreadable = 0, encode_failed = 0, restore_failed = 0, adopt_refused = 0;
  std::string last_restore_error;  // the field decode_checkpoint refused, or "robot_id"
  std::uint64_t superseded = 0;
};

}  // namespace fogbot::server::cluster
