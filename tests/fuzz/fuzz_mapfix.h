/*
 * fuzz_mapfix.h - make fuzzed map bytes pass the map reader's framing
 * checks, so that fuzzing reaches the section and entry checks and the
 * kernels (fuzz_map.c, fuzz_core.c). docs/mapfile.md: payload_crc at 52 is
 * the CRC-32 of bytes [64, file_size), header_crc at 60 the CRC-32 of bytes
 * [0, 60) computed after payload_crc is stored.
 */
#ifndef FXD_FUZZ_MAPFIX_H
#define FXD_FUZZ_MAPFIX_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "fxdewarp/mapfile.h"

#define FUZZ_FIX_CRC 1u     /* recompute payload_crc and header_crc */
#define FUZZ_FIX_SIZE 2u    /* file_size = the buffer's length (before the CRCs) */
#define FUZZ_FIX_MAGIC 4u   /* magic, version_major 1, header_size 64 */

static inline void fuzz_put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static inline uint32_t fuzz_get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Applies the FUZZ_FIX_* bits of `mode` to the n bytes at b (nothing when
 * n is below a header). */
static inline void fuzz_map_fix(uint8_t *b, size_t n, unsigned mode)
{
    uint32_t fsize;
    if (n < FXD_MAP_HEADER_SIZE)
        return;
    if (mode & FUZZ_FIX_MAGIC) {
        memcpy(b + FXD_MAP_OFF_MAGIC, FXD_MAP_MAGIC, FXD_MAP_MAGIC_LEN);
        b[FXD_MAP_OFF_VMAJOR] = FXD_MAP_VERSION_MAJOR;
        b[FXD_MAP_OFF_VMAJOR + 1] = 0;
        fuzz_put32(b + FXD_MAP_OFF_HSIZE, FXD_MAP_HEADER_SIZE);
    }
    if (mode & FUZZ_FIX_SIZE)
        fuzz_put32(b + FXD_MAP_OFF_FSIZE, (uint32_t)n);
    if (mode & FUZZ_FIX_CRC) {
        fsize = fuzz_get32(b + FXD_MAP_OFF_FSIZE);
        if (fsize >= FXD_MAP_HEADER_SIZE && fsize <= n)
            fuzz_put32(b + FXD_MAP_OFF_PAYLOAD_CRC,
                       fxd_crc32(0, b + FXD_MAP_HEADER_SIZE, fsize - FXD_MAP_HEADER_SIZE));
        fuzz_put32(b + FXD_MAP_OFF_HEADER_CRC, fxd_crc32(0, b, FXD_MAP_OFF_HEADER_CRC));
    }
}

#endif
