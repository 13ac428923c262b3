/* Consistent Overhead Byte Stuffing (Cheshire and Baker, 1999): rewrites a block of bytes so that it
 * contains no 0x00, which then delimits frames on a byte stream. A block of n bytes grows by one byte
 * per started run of 254 non-zero bytes, so a block under 254 bytes grows by exactly one.
 * Buffer to buffer; no allocation. */
#ifndef FOGBOT_LINK_COBS_H
#define FOGBOT_LINK_COBS_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** The largest encoded size of n bytes: n + 1 + n / 254. */
size_t fogbot_link_cobs_max_encoded(size_t n);

/** Encodes `in` (n bytes, any values) into `out` (capacity `cap`), without a delimiter. Returns the
 * encoded length, or 0 when it does not fit. */
size_t fogbot_link_cobs_encode(const uint8_t *in, size_t n, uint8_t *out, size_t cap);

/** Decodes `in` (n bytes, none of them 0x00, the delimiter already removed) into `out` (capacity
 * `cap`). Returns the decoded length, or -1 for a malformed block (a 0x00 inside, a code byte
 * pointing past the end, n == 0) or one that does not fit. */
long fogbot_link_cobs_decode(const uint8_t *in, size_t n, uint8_t *out, size_t cap);

#ifdef __cplusplus
}
#endif

#endif
