/* The stream decoder: bytes in, one verdict per delimited frame out. It keeps one frame's bytes (a
 * fixed buffer inside the struct), so a frame that is cut, merged with its neighbour or buried in
 * noise costs that frame only: the decoder starts afresh at every 0x00. Every discarded frame is
 * counted by its reason, sequence gaps are counted as drops, and a return to good frames after
 * discarded ones is counted as a resync. */
#ifndef FOGBOT_LINK_DECODER_H
#define FOGBOT_LINK_DECODER_H

#include <stddef.h>
#include <stdint.h>

#include "fogbot_link/frame.h"

#ifdef __cplusplus
extern "C" {
#endif

/** What one byte completed. Everything but FRAME and the two quiet ones is a discarded frame. */
typedef enum fogbot_link_verdict {
  FOGBOT_LINK_PENDING = 0,     /* the byte was stored (or skipped in an oversize frame) */
  FOGBOT_LINK_EMPTY = 1,       /* a delimiter with nothing before it: ignored, not an error */
  FOGBOT_LINK_FRAME = 2,       /* a good frame: see the fogbot_link_frame filled in */
  FOGBOT_LINK_CRC_ERROR = 3,   /* well stuffed, but the CRC does not match */
  FOGBOT_LINK_FRAMING_ERROR = 4, /* bad stuffing, or shorter than a header and a CRC */
  FOGBOT_LINK_OVERSIZE = 5,    /* more bytes than the largest frame before the delimiter */
  FOGBOT_LINK_BAD_VERSION = 6, /* the CRC matches, the version is not ours */
  FOGBOT_LINK_BAD_TYPE = 7     /* the CRC matches, the type is unknown or its length wrong */
} fogbot_link_verdict;

/** The decoder's counters. They wrap at 2^32. */
typedef struct fogbot_link_counters {
  uint32_t bytes;          /* every byte fed */
  uint32_t frames;         /* good frames */
  uint32_t crc_errors;
  uint32_t framing_errors; /* FRAMING_ERROR and OVERSIZE */
  uint32_t bad_frames;     /* BAD_VERSION and BAD_TYPE: intact, but not for us */
  uint32_t drops;          /* frames missing by sequence number between good frames */
  uint32_t seq_restarts;   /* the sequence went backwards: the sender restarted */
  uint32_t resyncs;        /* good frames that followed discarded ones */
} fogbot_link_counters;

/** One direction's decoder. Initialise with fogbot_link_decoder_init; plain data, copyable. */
typedef struct fogbot_link_decoder {
  uint8_t stuffed[FOGBOT_LINK_MAX_WIRE_BYTES]; /* the frame's bytes so far, still stuffed */
  uint8_t frame[FOGBOT_LINK_MAX_FRAME_BYTES];  /* the last frame, unstuffed */
  size_t length;
  int overflowed;    /* this frame ran past the buffer: skip to the delimiter */
  int out_of_step;   /* a frame was discarded since the last good one */
  int have_seq;      /* a good frame has been seen: next_seq is meaningful */
  uint16_t next_seq;
  fogbot_link_counters counters;
} fogbot_link_decoder;

/** Resets the decoder: no bytes held, counters zero. */
void fogbot_link_decoder_init(fogbot_link_decoder *decoder);

/** Feeds one byte. On FOGBOT_LINK_FRAME `*frame` describes the frame (its payload points into the
 * decoder until the next call); otherwise `*frame` is untouched. */
fogbot_link_verdict fogbot_link_decoder_push(fogbot_link_decoder *decoder, uint8_t byte, fogbot_link_frame *frame);

#ifdef __cplusplus
}
#endif

#endif
