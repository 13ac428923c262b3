#include "server/detect/detect_job.hpp"

#include <sodium.h>

#include <cstring>
#include <stdexcept>
#include <tuple>

#include "protocol/wire.hpp"
#include "server/checkpoint/roi_layout.hpp"

namespace fogbot::server::detect {
namespace {

using checkpoint::CheckpointReader;
using checkpoint::CheckpointWriter;
using checkpoint::kMaxCount;
using checkpoint::Ref;

// magic u16, version u8, node_id u32: what is read before the tag is checked.
constexpr std::size_t kPreambleBytes = 7;
// Everything but the JPEG: the fields, the camera model, a full ROI state (18 + 8 + 64 * 81 bytes)
// and a reply's full tag list (64 * 129 bytes) fit in it.
constexpr std::size_t kFieldBytes = 16 * 1024;
constexpr int kMaxSidePx = 65535;

template <class Io>
void point(Io& io, const char* field, Ref<Io, cv::Point2f> p) {
  io.finite(field, p.x);
  io.finite(field, p.y);
}

template <class Io>
void camera_model(Io& io, Ref<Io, camera::CameraModel> m) {
  io.finite("camera.fx_px", m.fx_px);
  io.finite("camera.fy_px", m.fy_px);
  io.finite("camera.cx_px", m.cx_px);
  io.finite("camera.cy_px", m.cy_px);
  io.integer("camera.width_px", m.width_px, 0, kMaxSidePx);
  io.integer("camera.height_px", m.height_px, 0, kMaxSidePx);
  io.finite("camera.k1", m.k1);
  io.finite("camera.k2", m.k2);
  io.finite("camera.p1", m.p1);
  io.finite("camera.p2", m.p2);
  io.finite("camera.k3", m.k3);
}

// The settings a job carries (version 2), in this order; the ranges are checked after reading by
// DetectorConfig::validate().
template <class Io>
void detector_settings(Io& io, Ref<Io, vision::DetectorConfig> d) {
  io.finite("job.detector.quad_decimate", d.quad_decimate);
  io.flag("job.detector.refine_edges", d.refine_edges);
  io.finite("job.detector.decode_sharpening", d.decode_sharpening);
  io.finite("job.detector.quad_sigma", d.quad_sigma);
  io.integer("job.detector.max_hamming", d.max_hamming, 0, 2);
  io.flag("job.detector.use_roi", d.use_roi);
  io.finite("job.detector.roi_decimate", d.roi_decimate);
  io.finite("job.detector.roi_decimate_above_px", d.roi_decimate_above_px);
  io.finite("job.detector.roi_margin_fraction", d.roi_margin_fraction);
  io.integer("job.detector.roi_min_margin_px", d.roi_min_margin_px, 0, 512);
  io.integer("job.detector.full_search_every_frames", d.full_search_every_frames, 0, kMaxCount);
  io.duration("job.detector.track_max_age_us", d.track_max_age_us);
  io.integer("job.detector.track_max_missed_frames", d.track_max_missed_frames, 0, 100);
  io.finite("job.detector.track_max_jump_sizes", d.track_max_jump_sizes);
  io.integer("job.detector.acquire_bands", d.acquire_bands, 0, 16);
  io.integer("job.detector.acquire_band_overlap_px", d.acquire_band_overlap_px, 0, kMaxSidePx);
  io.count("job.detector.max_tags_per_frame", d.max_tags_per_frame, kMaxReplyTags);
}

template <class Io>
void job_fields(Io& io, Ref<Io, DetectJob> job, std::uint8_t version) {
  io.unsigned64("job.job_id", job.job_id);
  io.unsigned32("job.robot_id", job.robot_id);
  io.unsigned32("job.frame_id", job.frame_id);
  io.time("job.capture_us", job.capture_us);
  io.time("job.sent_us", job.sent_us);
  io.duration("job.budget_us", job.budget_us);
  camera_model(io, job.camera);
  if (version >= 2) {
    bool has_detector = job.detector.has_value();
    io.flag("job.has_detector", has_detector);
    if constexpr (Io::reading) {
      if (has_detector) job.detector.emplace();
    }
    if (has_detector) detector_settings(io, *job.detector);
  }
  checkpoint::layout(io, job.tracking);
}

template <class Io>
void tag(Io& io, Ref<Io, vision::TagDetection> t) {
  io.integer("tag.id", t.id, INT32_MIN, INT32_MAX);
  for (auto& corner : t.corners_px) point(io, "tag.corner_px", corner);
  point(io, "tag.centre_px", t.centre_px);
  io.finite("tag.size_px", t.size_px);
  io.finite("tag.decision_margin", t.decision_margin);
  io.integer("tag.hamming", t.hamming, 0, 64);
  for (auto& corner : t.undistorted.corners_px) point(io, "tag.undistorted.corner_px", corner);
  point(io, "tag.undistorted.centre_px", t.undistorted.centre_px);
  io.finite("tag.undistorted.size_px", t.undistorted.size_px);
}

template <class Io>
void reply_fields(Io& io, Ref<Io, DetectReply> reply) {
  io.unsigned64("reply.job_id", reply.job_id);
  io.unsigned32("reply.robot_id", reply.robot_id);
  io.unsigned32("reply.worker_id", reply.worker_id);
  io.enumeration("reply.status", reply.status, DetectStatus::bad_camera);
  io.enumeration("reply.frame_error", reply.frame_error, vision::FrameError::decode_failed);
  auto& r = reply.result;
  io.unsigned32("reply.frame_id", r.frame_id);
  io.time("reply.capture_us", r.capture_us);
  io.integer("reply.width_px", r.width_px, 0, kMaxSidePx);
  io.integer("reply.height_px", r.height_px, 0, kMaxSidePx);
  std::size_t n = r.tags.size();
  io.count("reply.tag_count", n, kMaxReplyTags);
  if constexpr (Io::reading) r.tags.assign(n, vision::TagDetection{});  // n is checked against the capacity
  for (auto& t : r.tags) tag(io, t);
  io.finite("reply.decode_ms", r.timings.decode_ms);
  io.finite("reply.detect_ms", r.timings.detect_ms);
  io.finite("reply.total_ms", r.timings.total_ms);
  io.flag("reply.used_roi", r.timings.used_roi);
  io.flag("reply.used_full_fallback", r.timings.used_full_fallback);
  io.integer("reply.detector_calls", r.timings.detector_calls, 0, kMaxCount);
  checkpoint::layout(io, reply.tracking);
}

void put_preamble(std::vector<std::uint8_t>& out, std::uint16_t magic, std::uint8_t version, std::uint32_t node_id) {
  protocol::WireWriter w(std::span<std::uint8_t>(out.data(), kPreambleBytes));
  w.put(magic);
  w.put(version);
  w.put(node_id);
}

void sign(std::vector<std::uint8_t>& out, const protocol::Key& key) {
  const std::size_t signed_len = out.size();
  out.resize(signed_len + protocol::kTagBytes);
  crypto_auth(out.data() + signed_len, out.data(), signed_len, key.bytes.data());
}

// The checks before the fields are read: size, magic, version (oldest_version..newest_version, the
// one read goes to `version`), the sender's key and the tag.
template <class T>
std::span<const std::uint8_t> authenticate(std::span<const std::uint8_t> bytes, std::uint16_t magic,
                                           std::uint8_t oldest_version, std::uint8_t newest_version,
                                           const protocol::Keyring& keys, Decoded<T>& out, std::uint32_t& node_id,
                                           std::uint8_t& version) {
  if (bytes.size() < kPreambleBytes + protocol::kTagBytes) {
    out.reject = DetectReject::truncated;
    return {};
  }
  protocol::WireReader r(bytes.first(kPreambleBytes));
  const auto got_magic = r.get<std::uint16_t>();
  version = r.get<std::uint8_t>();
  node_id = r.get<std::uint32_t>();
  if (got_magic != magic) {
    out.reject = DetectReject::bad_magic;
    return {};
  }
  if (version < oldest_version || version > newest_version) {
    out.reject = DetectReject::bad_version;
    return {};
  }
  const protocol::Key* key = keys.find(node_id);
  if (key == nullptr || keys.role_of(node_id) != protocol::PeerRole::server) {
    out.reject = DetectReject::unknown_sender;
    return {};
  }
  const std::size_t signed_len = bytes.size() - protocol::kTagBytes;
  if (crypto_auth_verify(bytes.data() + signed_len, bytes.data(), signed_len, key->bytes.data()) != 0) {
    out.reject = DetectReject::bad_tag;
    return {};
  }
  return bytes.subspan(kPreambleBytes, signed_len - kPreambleBytes);
}

template <class T>
void take_refusal(const CheckpointReader& in, Decoded<T>& out) {
  out.reject = in.error() == CheckpointError::truncated ? DetectReject::truncated : DetectReject::bad_value;
  out.field = in.field();
}

}  // namespace

std::string jobs_subject(const std::string& prefix) { return prefix + ".detect.jobs"; }
std::string workers_queue_group(const std::string& prefix) { return prefix + "-detectors"; }
std::string reply_subject(const std::string& prefix, std::uint32_t node_id) {
  return prefix + ".detect.reply." + std::to_string(node_id);
}

const char* to_string(DetectStatus status) {
  switch (status) {
    case DetectStatus::ok: return "ok";
    case DetectStatus::frame_rejected: return "frame_rejected";
    case DetectStatus::bad_camera: return "bad_camera";
  }
  return "unknown";
}

const char* to_string(DetectReject reject) {
  switch (reject) {
    case DetectReject::none: return "none";
    case DetectReject::truncated: return "truncated";
    case DetectReject::bad_magic: return "bad_magic";
    case DetectReject::bad_version: return "bad_version";
    case DetectReject::unknown_sender: return "unknown_sender";
    case DetectReject::bad_tag: return "bad_tag";
    case DetectReject::bad_value: return "bad_value";
    case DetectReject::count_: break;
  }
  return "unknown";
}

bool same_job_settings(const vision::DetectorConfig& a, const vision::DetectorConfig& b) {
  const auto fields = [](const vision::DetectorConfig& d) {
    return std::tie(d.quad_decimate, d.refine_edges, d.decode_sharpening, d.quad_sigma, d.max_hamming, d.use_roi,
                    d.roi_decimate, d.roi_decimate_above_px, d.roi_margin_fraction, d.roi_min_margin_px,
                    d.full_search_every_frames, d.track_max_age_us, d.track_max_missed_frames, d.track_max_jump_sizes,
                    d.acquire_bands, d.acquire_band_overlap_px, d.max_tags_per_frame);
  };
  return fields(a) == fields(b);
}

vision::DetectorConfig with_job_settings(const vision::DetectorConfig& base, const vision::DetectorConfig& job) {
  vision::DetectorConfig out = job;
  out.family = base.family;
  out.threads = base.threads;
  out.max_jpeg_bytes = base.max_jpeg_bytes;
  out.max_width_px = base.max_width_px;
  out.max_height_px = base.max_height_px;
  return out;
}

std::vector<std::uint8_t> encode_job(const DetectJob& job, const protocol::Key& node_key, std::uint8_t version) {
  if (job.jpeg.size() > kMaxJobJpegBytes || version < 1 || version > kJobVersion) return {};
  std::vector<std::uint8_t> out(kPreambleBytes + kFieldBytes);
  put_preamble(out, kJobMagic, version, job.node_id);
  CheckpointWriter w(std::span<std::uint8_t>(out).subspan(kPreambleBytes));
  job_fields(w, job, version);
  const auto jpeg_bytes = static_cast<std::uint32_t>(job.jpeg.size());
  w.unsigned32("job.jpeg_bytes", jpeg_bytes);
  if (!w.ok()) return {};
  out.resize(kPreambleBytes + w.size());
  out.insert(out.end(), job.jpeg.begin(), job.jpeg.end());
  sign(out, node_key);
  return out;
}

Decoded<DetectJob> decode_job(std::span<const std::uint8_t> bytes, const protocol::Keyring& keys) {
  Decoded<DetectJob> out;
  std::uint8_t version = 0;
  const auto body = authenticate(bytes, kJobMagic, 1, kJobVersion, keys, out, out.value.node_id, version);
  if (!out.ok()) return out;
  CheckpointReader in(body);
  job_fields(in, out.value, version);
  std::uint32_t jpeg_bytes = 0;
  in.unsigned32("job.jpeg_bytes", jpeg_bytes);
  if (!in.ok()) {
    take_refusal(in, out);
    return out;
  }
  if (out.value.detector) {
    try {
      out.value.detector->validate();
    } catch (const std::invalid_argument&) {
      out.reject = DetectReject::bad_value;
      out.field = "job.detector";
      return out;
    }
  }
  if (jpeg_bytes > kMaxJobJpegBytes || jpeg_bytes != in.remaining()) {
    out.reject = jpeg_bytes > in.remaining() ? DetectReject::truncated : DetectReject::bad_value;
    out.field = "job.jpeg_bytes";
    return out;
  }
  const auto jpeg = body.last(jpeg_bytes);
  out.value.jpeg.assign(jpeg.begin(), jpeg.end());
  return out;
}

std::vector<std::uint8_t> encode_reply(const DetectReply& reply, const protocol::Key& node_key) {
  std::vector<std::uint8_t> out(kPreambleBytes + kFieldBytes);
  put_preamble(out, kReplyMagic, kReplyVersion, reply.node_id);
  CheckpointWriter w(std::span<std::uint8_t>(out).subspan(kPreambleBytes));
  reply_fields(w, reply);
  if (!w.ok()) return {};
  out.resize(kPreambleBytes + w.size());
  sign(out, node_key);
  return out;
}

Decoded<DetectReply> decode_reply(std::span<const std::uint8_t> bytes, const protocol::Keyring& keys) {
  Decoded<DetectReply> out;
  std::uint8_t version = 0;
  const auto body = authenticate(bytes, kReplyMagic, kReplyVersion, kReplyVersion, keys, out, out.value.node_id, version);
  if (!out.ok()) return out;
  CheckpointReader in(body);
  reply_fields(in, out.value);
  if (!in.ok()) {
    take_refusal(in, out);
  } else if (in.remaining() != 0) {
    out.reject = DetectReject::bad_value;
    out.field = "reply.trailing_bytes";
  }
  return out;
}

}  // namespace fogbot::server::detect
