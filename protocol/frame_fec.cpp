#include "protocol/frame_fec.hpp"

#include <algorithm>
#include <cstring>

#include <isa-l/erasure_code.h>

namespace fogbot::protocol {
namespace {

/// The (k + m) x k Cauchy generator matrix: identity on top, so the data shards are sent as they are.
void cauchy_matrix(std::size_t k, std::size_t m, std::vector<std::uint8_t>& matrix) {
  matrix.resize((k + m) * k);
  gf_gen_cauchy1_matrix(matrix.data(), static_cast<int>(k + m), static_cast<int>(k));
}

}  // namespace

bool FecEncoder::encode(std::span<const std::uint8_t> frame, std::size_t shard_bytes, std::size_t parity_count,
                        std::vector<std::uint8_t>& parity) {
  if (frame.empty() || shard_bytes == 0 || parity_count == 0) return false;
  const std::size_t k = (frame.size() + shard_bytes - 1) / shard_bytes;
  if (k + parity_count > kMaxFecShards) return false;
  if (k != k_ || parity_count != m_) {
    k_ = k;
    m_ = parity_count;
    cauchy_matrix(k, parity_count, matrix_);
    tables_.resize(32 * k * parity_count);
    // The parity rows are the ones below the identity.
    ec_init_tables(static_cast<int>(k), static_cast<int>(parity_count), matrix_.data() + k * k, tables_.data());
  }
  last_.assign(shard_bytes, 0);
  const std::size_t last_begin = (k - 1) * shard_bytes;
  std::memcpy(last_.data(), frame.data() + last_begin, frame.size() - last_begin);
  data_.resize(k);
  // ISA-L takes non-const pointers but only reads the data shards.
  for (std::size_t i = 0; i + 1 < k; ++i) data_[i] = const_cast<std::uint8_t*>(frame.data() + i * shard_bytes);
  data_[k - 1] = last_.data();
  parity.resize(parity_count * shard_bytes);
  out_.resize(parity_count);
  for (std::size_t j = 0; j < parity_count; ++j) out_[j] = parity.data() + j * shard_bytes;
  ec_encode_data(static_cast<int>(shard_bytes), static_cast<int>(k), static_cast<int>(parity_count), tables_.data(),
                 data_.data(), out_.data());
  return true;
}

bool FecDecoder::recover(std::size_t k, std::size_t m, std::size_t shard_bytes, std::span<std::uint8_t* const> shards,
                         std::span<const bool> present) {
  if (k == 0 || shard_bytes == 0 || k + m > kMaxFecShards || shards.size() != k + m || present.size() != k + m) {
    return false;
  }
  if (static_cast<std::size_t>(std::count(present.begin(), present.end(), true)) < k) return false;
  std::size_t missing = 0;
  for (std::size_t i = 0; i < k; ++i) missing += present[i] ? 0 : 1;
  if (missing == 0) return true;
  if (k != k_ || m != m_) {
    k_ = k;
    m_ = m;
    cauchy_matrix(k, m, matrix_);
  }
  // The rows of the first k shards that arrived, and the shards themselves.
  chosen_.resize(k * k);
  sources_.resize(k);
  for (std::size_t i = 0, r = 0; r < k; ++i) {
    if (!present[i]) continue;
    std::memcpy(chosen_.data() + r * k, matrix_.data() + i * k, k);
    sources_[r++] = shards[i];
  }
  inverse_.resize(k * k);
  if (gf_invert_matrix(chosen_.data(), inverse_.data(), static_cast<int>(k)) != 0) return false;
  // Missing data shard d is row d of the inverse applied to the sources.
  rows_.resize(missing * k);
  outputs_.resize(missing);
  for (std::size_t d = 0, r = 0; d < k; ++d) {
    if (present[d]) continue;
    std::memcpy(rows_.data() + r * k, inverse_.data() + d * k, k);
    outputs_[r++] = shards[d];
  }
  tables_.resize(32 * k * missing);
  ec_init_tables(static_cast<int>(k), static_cast<int>(missing), rows_.data(), tables_.data());
  ec_encode_data(static_cast<int>(shard_bytes), static_cast<int>(k), static_cast<int>(missing), tables_.data(),
                 sources_.data(), outputs_.data());
  return true;
}

}  // namespace fogbot::protocol
