// libFuzzer target: the decoder, the receiver's replay window and the frame assembler must never crash,
// read out of bounds or allocate without bound on any input. Run by tests/protocol/fuzz_run.sh.
#include <sodium.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "protocol/frame_assembly.hpp"
#include "protocol/receiver.hpp"

namespace {

constexpr std::uint32_t kSender = 1001;

fogbot::protocol::Key fixed_key() {
  fogbot::protocol::Key key;
  for (std::size_t i = 0; i < key.bytes.size(); ++i) key.bytes[i] = static_cast<std::uint8_t>(i);
  return key;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fogbot::protocol;
  static const Key key = fixed_key();
  static const Keyring ring = [] {
    Keyring r;
    r.add(kSender, PeerRole::robot, key);
    return r;
  }();
  static Receiver receiver(ring);
  static FrameAssembler assembler(AssemblerConfig{});
  static std::uint64_t seq = 0;

  // 1. The raw bytes as a datagram: the unauthenticated paths (almost all stop at the tag).
  (void)receiver.accept(std::span<const std::uint8_t>(data, size));

  // 2. The bytes as the payload of a correctly signed datagram, as a peer holding the key could send:
  //    the first byte picks the type, so the payload decoders see arbitrary input.
  if (size == 0) return 0;
  const std::size_t payload = std::min(size - 1, kMaxPayloadBytes);
  std::uint8_t datagram[kMaxDatagramBytes] = {0x46, 0x42, kVersion, data[0]};
  std::memcpy(datagram + 4, &kSender, 4);
  ++seq;
  std::memcpy(datagram + 8, &seq, 8);
  datagram[24] = static_cast<std::uint8_t>(payload);
  datagram[25] = static_cast<std::uint8_t>(payload >> 8);
  std::memcpy(datagram + kHeaderBytes, data + 1, payload);
  crypto_auth(datagram + kHeaderBytes + payload, datagram, kHeaderBytes + payload, key.bytes.data());
  auto result = receiver.accept(std::span<const std::uint8_t>(datagram, kHeaderBytes + payload + kTagBytes));
  if (result.ok()) {
    if (auto* f = std::get_if<FrameFragment>(&result.packet.message)) {
      (void)assembler.add(*f, static_cast<std::int64_t>(seq));
    }
  }
  return 0;
}
