/* The fogbot serial frame: what one message looks like on the byte stream (docs/balancer_link.md,
 * "The serial link", has the layout byte by byte).
 *
 *   0x00 | COBS( version u8 | type u8 | seq u16 | payload | CRC-32C u32 ) | 0x00
 *
 * Multi-byte fields are little-endian. The CRC-32C covers version, type, seq and payload. Each frame
 * starts and ends with the 0x00 delimiter, so noise on an idle line between two frames ends at the
 * next frame's leading delimiter and costs no frame; back-to-back frames show an empty frame (two
 * delimiters) in between, which a decoder skips. */
#ifndef FOGBOT_LINK_FRAME_H
#define FOGBOT_LINK_FRAME_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum {
  FOGBOT_LINK_VERSION = 1,
  FOGBOT_LINK_HEADER_BYTES = 4, /* version, type, seq */
  FOGBOT_LINK_CRC_BYTES = 4,
  FOGBOT_LINK_MAX_PAYLOAD_BYTES = 48,
  /* A frame before stuffing: header, payload, CRC. */
  FOGBOT_LINK_MAX_FRAME_BYTES = FOGBOT_LINK_HEADER_BYTES + FOGBOT_LINK_MAX_PAYLOAD_BYTES + FOGBOT_LINK_CRC_BYTES,
  /* On the wire: the leading delimiter, COBS (one byte more for a block under 254 bytes), the
   * trailing delimiter. */
  FOGBOT_LINK_MAX_WIRE_BYTES = FOGBOT_LINK_MAX_FRAME_BYTES + 3
};

/* The message types and their payload sizes (messages.h lays the payloads out). */
enum {
  FOGBOT_LINK_TYPE_COMMAND = 1, /* host -> controller, every host tick (200 Hz) */
  FOGBOT_LINK_TYPE_STATE = 2,   /* controller -> host, every balance tick (200 Hz) */
  FOGBOT_LINK_TYPE_STATS = 3    /* controller -> host, once a second: the controller's link counters */
};
enum {
  FOGBOT_LINK_COMMAND_BYTES = 17,
  FOGBOT_LINK_STATE_BYTES = 42,
  FOGBOT_LINK_STATS_BYTES = 28
};

/** The payload size a type must have, or 0 for a type this version does not know. */
size_t fogbot_link_payload_bytes(uint8_t type);

/** The bytes a frame of this type takes on the wire (both delimiters included), or 0 for an unknown
 * type. */
size_t fogbot_link_wire_bytes(uint8_t type);

/** Builds the wire bytes of one frame into `out` (capacity `cap`, FOGBOT_LINK_MAX_WIRE_BYTES is
 * always enough): both delimiters included. Returns the number of bytes to send, or 0 when the type
 * is unknown, n is not its payload size, or `out` is too small. */
size_t fogbot_link_build_frame(uint8_t type, uint16_t seq, const uint8_t *payload, size_t n, uint8_t *out,
                               size_t cap);

/** A frame the decoder accepted. `payload` points into the decoder and stays valid until the decoder
 * is fed its next byte. */
typedef struct fogbot_link_frame {
  uint8_t type;
  uint16_t seq;
  const uint8_t *payload;
  size_t payload_bytes;
} fogbot_link_frame;

#ifdef __cplusplus
}
#endif

#endif
