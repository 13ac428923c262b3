/* CRC-32C (Castagnoli), the integrity check of every fogbot serial frame.
 *
 * Parameters (the "CRC-32/ISCSI" entry of the catalogue of parametrised CRC algorithms): width 32,
 * polynomial 0x1EDC6F41, initial value 0xFFFFFFFF, input and output reflected, final XOR
 * 0xFFFFFFFF; the check value of the nine ASCII bytes "123456789" is 0xE3069283.
 * Table driven four bits at a time: a 64-byte table in read-only memory, no allocation. */
#ifndef FOGBOT_LINK_CRC32C_H
#define FOGBOT_LINK_CRC32C_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** The CRC-32C of `bytes` (n may be 0; bytes may then be NULL). */
uint32_t fogbot_link_crc32c(const uint8_t *bytes, size_t n);

/** Continues a CRC over more bytes: crc32c(a then b) == update(crc32c(a), b). */
uint32_t fogbot_link_crc32c_update(uint32_t crc, const uint8_t *bytes, size_t n);

#ifdef __cplusplus
}
#endif

#endif
