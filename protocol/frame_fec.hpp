#pragma once
// Reed-Solomon erasure coding of a camera frame's fragments with ISA-L (Intel's storage library):
// the k data shards of a frame (its fragments, the last one zero-padded to the size of the others)
// are extended with m parity shards made with a Cauchy generator matrix over GF(2^8), whose every
// k x k sub-matrix is invertible, so any k of the k + m shards give the frame back (Blomer et al.,
// "An XOR-based erasure-resilient coding scheme", 1995; ISA-L erasure_code.h). Pure: no sockets, no
// clock. Both classes keep their scratch between calls: once the largest frame has been seen, a
// steady stream allocates nothing.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace fogbot::protocol {

/// The most shards (data + parity) of one code word: the Cauchy matrix over GF(2^8) needs distinct
/// non-zero row and column labels.
inline constexpr std::size_t kMaxFecShards = 256;

/// Makes a frame's parity shards.
class FecEncoder {
 public:
  /// Writes `parity_count` parity shards of `shard_bytes` each, shard j at parity[j * shard_bytes],
  /// for `frame` cut into k = ceil(size / shard_bytes) data shards. Returns false and writes
  /// nothing when the frame is empty, shard_bytes is 0, parity_count is 0 or k + parity_count is
  /// over kMaxFecShards.
  bool encode(std::span<const std::uint8_t> frame, std::size_t shard_bytes, std::size_t parity_count,
              std::vector<std::uint8_t>& parity);

 private:
  std::size_t k_ = 0, m_ = 0;          // the code of the tables below
  std::vector<std::uint8_t> matrix_;   // (k + m) x k
  std::vector<std::uint8_t> tables_;   // ISA-L's expanded tables for the parity rows: 32 * k * m
  std::vector<std::uint8_t> last_;     // the last data shard, zero-padded
  std::vector<std::uint8_t*> data_, out_;
};

/// Recovers a frame's missing data shards from any k of its k + m shards.
class FecDecoder {
 public:
  /// shards[i] points at shard i's shard_bytes (data shards 0 .. k-1, then parity shards);
  /// present[i] says whether shard i arrived. Writes every missing data shard in place. Returns
  /// false, writing nothing, when fewer than k shards are present, the sizes disagree, k + m is over
  /// kMaxFecShards, or the sub-matrix does not invert (it always does for a Cauchy code).
  bool recover(std::size_t k, std::size_t m, std::size_t shard_bytes, std::span<std::uint8_t* const> shards,
               std::span<const bool> present);

 private:
  std::size_t k_ = 0, m_ = 0;
  std::vector<std::uint8_t> matrix_;   // (k + m) x k
  std::vector<std::uint8_t> chosen_, inverse_, rows_, tables_;
  std::vector<std::uint8_t*> sources_, outputs_;
};

}  // namespace fogbot::protocol
