#include "sim/emulator/frame_recording.hpp"

#include <array>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "protocol/payload.hpp"
#include "protocol/wire.hpp"

namespace fogbot::sim {
namespace {

constexpr std::array<std::uint8_t, 8> kMagic{'F', 'B', 'C', 'A', 'M', 'R', 'E', 'C'};
constexpr std::size_t kCameraInfoMaxBytes = 256;

std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const std::uint8_t b : bytes) {
    h ^= b;
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// Nullptr when `jpeg` looks like a whole JPEG (SOI first, EOI last), else why not.
const char* jpeg_problem(std::span<const std::uint8_t> jpeg) {
  if (jpeg.empty()) return "is empty";
  if (jpeg.size() > kMaxRecordedFrameBytes) return "is larger than the fragmenter sends (256 fragments)";
  if (jpeg.size() < 4 || jpeg[0] != 0xFF || jpeg[1] != 0xD8) return "does not start with a JPEG SOI marker";
  if (jpeg[jpeg.size() - 2] != 0xFF || jpeg[jpeg.size() - 1] != 0xD9) return "does not end with a JPEG EOI marker";
  return nullptr;
}

[[noreturn]] void refuse(const std::string& why) { throw std::invalid_argument("frame recording: " + why); }

}  // namespace

void FrameRecording::validate() const {
  if (width_px < camera::kMinImageSidePx || width_px > camera::kMaxImageSidePx ||
      height_px < camera::kMinImageSidePx || height_px > camera::kMaxImageSidePx) {
    refuse("width_px and height_px must be 16..8192");
  }
  if (frame_period_us < 1'000 || frame_period_us > 10'000'000) refuse("frame_period_us must be 1 ms..10 s");
  if (const char* p = camera_info.camera.problem()) refuse(std::string("camera_info: ") + p);
  if (frames.empty() || frames.size() > kMaxRecordedFrames) {
    refuse("frame_count must be 1.." + std::to_string(kMaxRecordedFrames));
  }
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (i > 0 && frames[i].capture_offset_us < frames[i - 1].capture_offset_us) {
      refuse("frame " + std::to_string(i) + ": capture_offset_us decreases");
    }
    if (const char* p = jpeg_problem(frames[i].jpeg)) refuse("frame " + std::to_string(i) + " " + p);
  }
}

std::vector<std::uint8_t> encode_recording(const FrameRecording& recording) {
  recording.validate();
  std::size_t size = kMagic.size() + 2 + 4 + 4 + 2 + kCameraInfoMaxBytes + 4 + 8;
  for (const RecordedFrame& f : recording.frames) size += 8 + f.jpeg.size();
  std::vector<std::uint8_t> out(size);
  protocol::WireWriter w(out);
  w.put_bytes(kMagic);
  w.put(kRecordingVersion);
  w.put(recording.width_px);
  w.put(recording.height_px);
  w.put(recording.frame_period_us);
  std::array<std::uint8_t, kCameraInfoMaxBytes> info{};
  protocol::WireWriter info_writer(info);
  protocol::write_payload(info_writer, protocol::Message{recording.camera_info});
  if (!info_writer.ok()) throw std::logic_error("frame recording: the CameraInfo payload does not fit");
  w.put(static_cast<std::uint16_t>(info_writer.size()));
  w.put_bytes(std::span<const std::uint8_t>(info).first(info_writer.size()));
  w.put(static_cast<std::uint32_t>(recording.frames.size()));
  for (const RecordedFrame& f : recording.frames) {
    w.put(f.capture_offset_us);
    w.put(static_cast<std::uint32_t>(f.jpeg.size()));
    w.put_bytes(f.jpeg);
  }
  w.put(fnv1a64(std::span<const std::uint8_t>(out).first(w.size())));
  if (!w.ok()) throw std::logic_error("frame recording: the encoder's size is wrong");
  out.resize(w.size());
  return out;
}

FrameRecording decode_recording(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kMagic.size() || std::memcmp(bytes.data(), kMagic.data(), kMagic.size()) != 0) {
    refuse("not a fogbot frame recording (no FBCAMREC magic)");
  }
  protocol::WireReader r(bytes.subspan(kMagic.size()));
  const auto version = r.get<std::uint16_t>();
  if (r.ok() && version != kRecordingVersion) {
    refuse("version " + std::to_string(version) + " (this build reads version " + std::to_string(kRecordingVersion) + ")");
  }
  // The checksum first: a damaged file is reported as damaged, not as whatever field the damage hit.
  if (bytes.size() < kMagic.size() + 8 + 2) refuse("truncated");
  const std::size_t body = bytes.size() - 8;
  protocol::WireReader sum_reader(bytes.subspan(body));
  if (sum_reader.get<std::uint64_t>() != fnv1a64(bytes.first(body))) {
    refuse("checksum mismatch (the file is damaged or truncated)");
  }
  protocol::WireReader in(bytes.subspan(kMagic.size() + 2, body - kMagic.size() - 2));
  FrameRecording rec;
  rec.width_px = in.get<std::uint16_t>();
  rec.height_px = in.get<std::uint16_t>();
  rec.frame_period_us = in.get<std::uint32_t>();
  const auto info_bytes = in.get<std::uint16_t>();
  protocol::WireReader info_reader(in.get_bytes(info_bytes));
  if (!in.ok()) refuse("truncated in the header");
  protocol::Message info;
  if (const protocol::Reject why = protocol::read_payload(protocol::MessageType::camera_info, info_reader, info);
      why != protocol::Reject::none) {
    refuse(std::string("camera_info refused by the protocol's decoder: ") + protocol::to_string(why));
  }
  rec.camera_info = std::get<protocol::CameraInfo>(info);
  const auto count = in.get<std::uint32_t>();
  if (!in.ok()) refuse("truncated in the header");
  if (count == 0 || count > kMaxRecordedFrames) refuse("frame_count must be 1.." + std::to_string(kMaxRecordedFrames));
  rec.frames.resize(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    rec.frames[i].capture_offset_us = in.get<std::uint32_t>();
    const auto size = in.get<std::uint32_t>();
    if (in.ok() && size > kMaxRecordedFrameBytes) refuse("frame " + std::to_string(i) + " is larger than the fragmenter sends");
    const auto jpeg = in.get_bytes(size);
    if (!in.ok()) refuse("truncated in frame " + std::to_string(i));
    rec.frames[i].jpeg.assign(jpeg.begin(), jpeg.end());
  }
  if (in.remaining() != 0) refuse(std::to_string(in.remaining()) + " bytes after the last frame");
  rec.validate();
  return rec;
}

FrameRecording load_recording(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::invalid_argument("frame recording: cannot open " + path.string());
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  try {
    return decode_recording(bytes);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path.string() + ": " + e.what());
  }
}

void save_recording(const std::filesystem::path& path, const FrameRecording& recording) {
  const std::vector<std::uint8_t> bytes = encode_recording(recording);
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!file) throw std::runtime_error("frame recording: cannot write " + path.string());
}

}  // namespace fogbot::sim
