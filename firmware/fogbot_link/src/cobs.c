/* COBS encoder and decoder (see cobs.h). A code byte k (1..255) says: k - 1 data bytes follow, then a
 * zero, except after a code of 255 (a full run of 254 with no zero) or at the end of the block. */
#include "fogbot_link/cobs.h"

size_t fogbot_link_cobs_max_encoded(size_t n) { return n + 1u + n / 254u; }

size_t fogbot_link_cobs_encode(const uint8_t *in, size_t n, uint8_t *out, size_t cap) {
  size_t i;
  size_t write = 1;   /* next free byte of out */
  size_t code_at = 0; /* where the open run's code byte goes */
  uint8_t code = 1;   /* the open run's length + 1 */
  int run_open = 1;
  if (cap < fogbot_link_cobs_max_encoded(n)) return 0;
  for (i = 0; i < n; ++i) {
    if (in[i] == 0) {
      out[code_at] = code;
      code_at = write++;
      code = 1;
    } else {
      out[write++] = in[i];
      if (++code == 0xFF) {
        /* A full run of 254 closes without a zero; a new run opens only if more data follows. */
        out[code_at] = code;
        code = 1;
        code_at = write;
        run_open = i + 1 < n;
        if (run_open) ++write;
      }
    }
  }
  if (run_open) out[code_at] = code;
  return write;
}

long fogbot_link_cobs_decode(const uint8_t *in, size_t n, uint8_t *out, size_t cap) {
  size_t read = 0;
  size_t write = 0;
  if (n == 0) return -1;
  while (read < n) {
    const uint8_t code = in[read++];
    size_t i;
    if (code == 0) return -1;
    if (read + (size_t)(code - 1) > n) return -1;
    for (i = 1; i < code; ++i) {
      const uint8_t b = in[read++];
      if (b == 0) return -1;
      if (write >= cap) return -1;
      out[write++] = b;
    }
    /* A zero follows every run except a full one (code 255) and the last. */
    if (code != 0xFF && read < n) {
      if (write >= cap) return -1;
      out[write++] = 0;
    }
  }
  return (long)write;
}
