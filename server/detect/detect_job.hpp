#pragma once
// The messages between a relay node and the fleet's detection workers (docs/fleet.md, "Detection
// workers"): a job (one camera frame with what its detection needs: the robot's camera model and the
// search state of its ROI tracking) and its reply (the detections and the search state after the
// frame). Both are signed with the key of the node that sent the job (a key file of role `server`),
// as cluster envelopes are: a worker holds the fleet's node keys, so adding a worker needs no node
// configuration. Pure: no sockets, no clock. Decoding never reads out of bounds, sizes nothing from
// an unchecked count, and names the field it refuses.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/camera_model.hpp"
#include "protocol/keys.hpp"
#include "server/checkpoint/checkpoint_io.hpp"
#include "server/vision/detection_types.hpp"
#include "server/vision/detector_config.hpp"
#include "server/vision/frame_pipeline.hpp"

namespace fogbot::server::detect {

inline constexpr std::uint16_t kJobMagic = 0x4A46;    // bytes 'F' 'J'
inline constexpr std::uint16_t kReplyMagic = 0x5246;  // bytes 'F' 'R'
/// Jobs are at version 2 (the node's detector settings travel in the job); a worker still reads
/// version 1 jobs (no settings: it uses its own). Replies are at version 1.
inline constexpr std::uint8_t kJobVersion = 2;
inline constexpr std::uint8_t kReplyVersion = 1;
/// The largest JPEG a job carries (the detector's own max_jpeg_bytes default), and the most tags a
/// reply carries (vision::kMaxRoiTracks: more than any DetectorConfig::max_tags_per_frame in use).
inline constexpr std::size_t kMaxJobJpegBytes = 4u << 20;
inline constexpr std::size_t kMaxReplyTags = 64;

/// The subject every node publishes its jobs on, and the queue group every worker holds on it: NATS
/// gives each job to one worker of the group, so any number of workers share the jobs with no
/// configuration ("<prefix>.detect.jobs", "<prefix>-detectors").
std::string jobs_subject(const std::string& prefix);
std::string workers_queue_group(const std::string& prefix);
/// Where a worker sends node N's replies: "<prefix>.detect.reply.<N>".
std::string reply_subject(const std::string& prefix, std::uint32_t node_id);

/// One frame to detect in.
struct DetectJob {
  std::uint32_t node_id = 0;  // the sending node: its key signs the job and the reply
  std::uint64_t job_id = 0;   // unique per node, increasing (the reply names it)
  std::uint32_t robot_id = 0;
  std::uint32_t frame_id = 0;
  std::int64_t capture_us = 0;  // the robot's clock, passed through
  /// When the node sent the job (its monotonic clock) and how long it waits for the reply: a worker
  /// that takes the job later than that (JobAges) drops it rather than spend a core on a frame its
  /// node has given up on.
  std::int64_t sent_us = 0;
  std::int64_t budget_us = 0;
  camera::CameraModel camera;
  /// The sending node's detector settings, the ones that decide what a frame gives (decimation,
  /// edge refinement, sharpening, blur, hamming, the ROI and acquisition parameters, tags per
  /// frame); the worker uses them in place of its own. Not carried: the family (tag36h11 on both),
  /// the libapriltag threads and the input bounds, which are the worker's own. None in a version 1
  /// job, or from a node that sends none.
  std::optional<vision::DetectorConfig> detector;
  vision::TrackingState tracking;  // the robot's search state before this frame
  std::vector<std::uint8_t> jpeg;
};

/// Whether two detector configurations agree on every setting a job carries.
bool same_job_settings(const vision::DetectorConfig& a, const vision::DetectorConfig& b);
/// `base` (a worker's own configuration) with the settings of `job` in place of its own.
vision::DetectorConfig with_job_settings(const vision::DetectorConfig& base, const vision::DetectorConfig& job);

/// What a worker made of a job.
enum class DetectStatus : std::uint8_t {
  ok = 0,           // detected (possibly no tag)
  frame_rejected,   // the pipeline refused the frame (`frame_error` says why); tracking unchanged
  bad_camera,       // the job's camera model is unusable; tracking unchanged
};
const char* to_string(DetectStatus status);

struct DetectReply {
  std::uint32_t node_id = 0;
  std::uint64_t job_id = 0;
  std::uint32_t robot_id = 0;
  std::uint32_t worker_id = 0;  // which worker answered (for the report)
  DetectStatus status = DetectStatus::ok;
  vision::FrameError frame_error = vision::FrameError::none;
  vision::DetectionResult result;  // frame_id and capture_us as in the job
  vision::TrackingState tracking;  // the search state after the frame
};

/// Why bytes were not a job or a reply.
enum class DetectReject : std::uint8_t {
  none = 0,
  truncated,       // shorter than a header and tag, or ending inside a field
  bad_magic,       // not this kind of message
  bad_version,
  unknown_sender,  // no key of role `server` for the node id
  bad_tag,         // authentication failed
  bad_value,       // a field out of its range, a count beyond its capacity, trailing bytes
  count_
};
inline constexpr std::size_t kDetectRejectReasons = static_cast<std::size_t>(DetectReject::count_);
const char* to_string(DetectReject reject);

template <class T>
struct Decoded {
  DetectReject reject = DetectReject::none;
  const char* field = "";  // the refused field for bad_value and truncated
  T value;
  [[nodiscard]] bool ok() const { return reject == DetectReject::none; }
};

/// The signed bytes of a job, under the key of job.node_id. Empty when a field is beyond its
/// capacity (a JPEG over kMaxJobJpegBytes, more ROI tracks than vision::kMaxRoiTracks). `version`
/// 1 writes the old layout, without the detector settings (for the tests of old jobs).
std::vector<std::uint8_t> encode_job(const DetectJob& job, const protocol::Key& node_key,
                                     std::uint8_t version = kJobVersion);
/// Parses and authenticates a job (version 1 or 2) with the sending node's key from `keys`. Settings
/// that DetectorConfig::validate() refuses are bad_value, field "job.detector".
Decoded<DetectJob> decode_job(std::span<const std::uint8_t> bytes, const protocol::Keyring& keys);

/// The signed bytes of a reply, under the key of reply.node_id (empty beyond a capacity).
std::vector<std::uint8_t> encode_reply(const DetectReply& reply, const protocol::Key& node_key);
/// Parses and authenticates a reply. A node passes only its own key: a reply for another node is
/// unknown_sender.
Decoded<DetectReply> decode_reply(std::span<const std::uint8_t> bytes, const protocol::Keyring& keys);

}  // namespace fogbot::server::detect
