#pragma once
// Configuration of the server's AprilTag pipeline. Defaults follow libapriltag 3.3 (apriltag.c:
// quad_decimate 2.0, nthreads 1, refine_edges on, decode_sharpening 0.25); docs/vision.md gives the
// source of every other figure.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace fogbot::server::vision {

/// Tag families this build can create (libapriltag's own constructors).
const std::vector<std::string>& supported_families();

/// Detector and pipeline settings. The constructors of TagDetector, FramePipeline and DetectionWorker
/// call validate(), which throws std::invalid_argument naming the offending field.
struct DetectorConfig {
  std::string family = "tag36h11";
  float quad_decimate = 2.0f;  // full-frame search decimation, 1 .. 8
  int threads = 1;             // libapriltag worker threads, 1 .. 16
  bool refine_edges = true;
  double decode_sharpening = 0.25;  // 0 .. 4
  float quad_sigma = 0.0f;          // Gaussian blur before quad detection, 0 .. 4
  int max_hamming = 2;              // bits corrected when decoding, 0 .. 2 (3 costs too much memory)

  // Region of interest tracking. When a tag was seen in the last frame, only a window around its
  // predicted position is searched, at roi_decimate (full resolution by default, so that far tags of
  // 16 px are found; decimate 2 loses tags under about 24 to 48 px, docs/vision.md). A tag predicted
  // larger than roi_decimate_above_px is searched at quad_decimate instead: big tags survive it and it
  // costs a quarter.
  bool use_roi = true;
  float roi_decimate = 1.0f;             // 1 .. 8
  float roi_decimate_above_px = 64.0f;   // > 0
  float roi_margin_fraction = 0.6f;      // margin on each side, as a fraction of the tag size, 0 .. 4
  int roi_min_margin_px = 16;            // at least this many pixels of margin, 0 .. 512
  int full_search_every_frames = 15;     // at most this many ROI-only frames in a row (new tags); 0 = no limit
  int64_t track_max_age_us = 500'000;    // a track older than this predicts nothing, > 0
  int track_max_missed_frames = 2;       // frames a tracked tag may be missing and still be searched, 0 .. 100
  float track_max_jump_sizes = 2.0f;     // a detection this many tag sizes off its prediction restarts the track

  // Acquisition of far tags while nothing is tracked: besides the decimated full-frame search, one of
  // acquire_bands horizontal bands is searched at full resolution each frame (rotating), so that a
  // 16 px tag is found within acquire_bands frames at a bounded cost per frame. 0 disables.
  int acquire_bands = 3;           // 0 .. 16
  int acquire_band_overlap_px = 48;  // overlap between bands (larger than the tags they are for)

  // Input bounds: frames are rejected (counted) beyond these, before the decoder allocates.
  std::size_t max_jpeg_bytes = 4u << 20;
  int max_width_px = 4096;
  int max_height_px = 4096;
  std::size_t max_tags_per_frame = 8;  // the protocol's kMaxTagsPerFrame

  /// Throws std::invalid_argument with a message naming the field when a value is out of range.
  void validate() const;
};

}  // namespace fogbot::server::vision
