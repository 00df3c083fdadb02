/*
 * testutil.h - helpers shared by the cmocka suites: a deterministic PRNG,
 * guarded buffers with canary bytes, and map tampering with CRC repair.
 */
#ifndef FXD_TESTUTIL_H
#define FXD_TESTUTIL_H

#include <stddef.h>
#include <stdint.h>

#include "fxdewarp/image.h"

/* xorshift64* - deterministic across machines */
typedef struct tu_rng { uint64_t s; } tu_rng;
void tu_rng_seed(tu_rng *r, uint64_t seed);
uint32_t tu_rng_u32(tu_rng *r);
uint32_t tu_rng_below(tu_rng *r, uint32_t n); /* 0..n-1 */
double tu_rng_unit(tu_rng *r);                /* [0, 1) */

/* A fixed mix of three words (a hash), for random but reproducible
 * functions of a position: the suites' random maps. */
uint32_t tu_hash3(uint32_t a, uint32_t b, uint32_t c);

/* The bytes of a hex dump in docs/mapfile.md between the lines holding
 * `begin` and `end` (lines "OFFSET: HH HH ... note", 16 bytes at most a
 * line), found from the working directory or one or two levels below the
 * tree. 0 when the page is not found; (size_t)-1 when the dump holds more
 * than cap bytes. */
size_t tu_doc_hexdump(const char *begin, const char *end, uint8_t *out, size_t cap);

/* A buffer with TU_GUARD canary bytes before and after its `len` bytes. */
#define TU_GUARD 64
typedef struct tu_buf { uint8_t *raw; uint8_t *p; size_t len; } tu_buf;
void tu_buf_alloc(tu_buf *b, size_t len, uint8_t fill);
int tu_buf_guards_ok(const tu_buf *b);     /* 1 when all canaries are intact */
void tu_buf_free(tu_buf *b);

/* An image in a guarded buffer: planes packed, each row padded by `pad`
 * bytes (the pad is written with a canary value and checked too). */
typedef struct tu_image { tu_buf buf; fxd_image img; size_t pad; } tu_image;
void tu_image_alloc(tu_image *t, fxd_pixfmt fmt, uint32_t w, uint32_t h, size_t pad);
void tu_image_randomize(tu_image *t, tu_rng *r);
int tu_image_guards_ok(const tu_image *t);  /* canaries and row pads intact */
int tu_image_equal(const fxd_image *a, const fxd_image *b); /* pixel rows only */
void tu_image_free(tu_image *t);

#define TU_CANARY 0xA5

/* Recompute a map file's payload and header CRCs after tampering. */
void tu_map_fix_crc(uint8_t *map, size_t len);

/* Little-endian stores for tampering. */
void tu_put16(uint8_t *p, uint32_t v);
void tu_put32(uint8_t *p, uint32_t v);

/* A copy of `len` bytes in a buffer aligned to 64 bytes (free with free()). */
uint8_t *tu_aligned_copy(const void *src, size_t len);

#endif
