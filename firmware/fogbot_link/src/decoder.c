/* The stream decoder (see decoder.h). Checks in order: stuffing, length, CRC, version, type and its
 * length; only a frame that passes all of them reaches the sequence accounting. */
#include "fogbot_link/decoder.h"

#include <string.h>

#include "fogbot_link/cobs.h"
#include "fogbot_link/crc32c.h"

void fogbot_link_decoder_init(fogbot_link_decoder *decoder) { memset(decoder, 0, sizeof *decoder); }

static fogbot_link_verdict discard(fogbot_link_decoder *decoder, fogbot_link_verdict verdict) {
  fogbot_link_counters *c = &decoder->counters;
  switch (verdict) {
    case FOGBOT_LINK_CRC_ERROR: ++c->crc_errors; break;
    case FOGBOT_LINK_FRAMING_ERROR:
    case FOGBOT_LINK_OVERSIZE: ++c->framing_errors; break;
    case FOGBOT_LINK_BAD_VERSION:
    case FOGBOT_LINK_BAD_TYPE: ++c->bad_frames; break;
    case FOGBOT_LINK_PENDING:
    case FOGBOT_LINK_EMPTY:
    case FOGBOT_LINK_FRAME: break;
  }
  decoder->out_of_step = 1;
  return verdict;
}

static uint32_t read_u32(const uint8_t *p) {
  return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* Judges the stuffed bytes collected before a delimiter. */
static fogbot_link_verdict finish(fogbot_link_decoder *decoder, fogbot_link_frame *frame) {
  fogbot_link_counters *c = &decoder->counters;
  long decoded;
  size_t length;
  size_t body;
  uint16_t seq;
  decoded = fogbot_link_cobs_decode(decoder->stuffed, decoder->length, decoder->frame, sizeof decoder->frame);
  if (decoded < 0) return discard(decoder, FOGBOT_LINK_FRAMING_ERROR);
  length = (size_t)decoded;
  if (length < FOGBOT_LINK_HEADER_BYTES + FOGBOT_LINK_CRC_BYTES) return discard(decoder, FOGBOT_LINK_FRAMING_ERROR);
  body = length - FOGBOT_LINK_CRC_BYTES;
  if (fogbot_link_crc32c(decoder->frame, body) != read_u32(decoder->frame + body)) {
    return discard(decoder, FOGBOT_LINK_CRC_ERROR);
  }
  if (decoder->frame[0] != FOGBOT_LINK_VERSION) return discard(decoder, FOGBOT_LINK_BAD_VERSION);
  if (fogbot_link_payload_bytes(decoder->frame[1]) == 0 ||
      fogbot_link_payload_bytes(decoder->frame[1]) != body - FOGBOT_LINK_HEADER_BYTES) {
    return discard(decoder, FOGBOT_LINK_BAD_TYPE);
  }
  seq = (uint16_t)(decoder->frame[2] | (decoder->frame[3] << 8));
  if (decoder->have_seq) {
    const uint16_t gap = (uint16_t)(seq - decoder->next_seq);
    if (gap < 0x8000u) {
      c->drops += gap;
    } else {
      ++c->seq_restarts;
    }
  }
  decoder->have_seq = 1;
  decoder->next_seq = (uint16_t)(seq + 1u);
  if (decoder->out_of_step) {
    ++c->resyncs;
    decoder->out_of_step = 0;
  }
  ++c->frames;
  frame->type = decoder->frame[1];
  frame->seq = seq;
  frame->payload = decoder->frame + FOGBOT_LINK_HEADER_BYTES;
  frame->payload_bytes = body - FOGBOT_LINK_HEADER_BYTES;
  return FOGBOT_LINK_FRAME;
}

fogbot_link_verdict fogbot_link_decoder_push(fogbot_link_decoder *decoder, uint8_t byte, fogbot_link_frame *frame) {
  ++decoder->counters.bytes;
  if (byte != 0) {
    if (decoder->length < sizeof decoder->stuffed) {
      decoder->stuffed[decoder->length++] = byte;
    } else {
      decoder->overflowed = 1;
    }
    return FOGBOT_LINK_PENDING;
  }
  if (decoder->overflowed) {
    decoder->overflowed = 0;
    decoder->length = 0;
    return discard(decoder, FOGBOT_LINK_OVERSIZE);
  }
  if (decoder->length == 0) return FOGBOT_LINK_EMPTY;
  {
    const fogbot_link_verdict verdict = finish(decoder, frame);
    decoder->length = 0;
    return verdict;
  }
}
