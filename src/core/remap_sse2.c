/*
 * remap_sse2.c - SSE2 row kernels of the dense map kinds (x86-64 baseline).
 *
 * Bit-exact with the scalar reference in remap_ref.c; remap_internal.h has
 * the kernel contract. SSE2 has no byte shuffle and no gather: the entries
 * are decoded and the source pairs loaded in scalar code (x86-64 has the
 * integer registers to spare), packed four 16-bit words to a 64-bit
 * register, and the arithmetic runs on eight 16-bit words at a time, one
 * per output sample (pixel and channel): one channel 8 pixels a step, two
 * 4, three and four 2 (words R G B - / R G B A).
 *
 * Per word: tt = p00 | p01 << 8 and tb = p10 | p11 << 8 (the sample's
 * channel of the 2x2 block), fx, fy, an invalid mask.
 *
 * Coordinates (F = 5..8, a compile-time constant in every instance):
 *   top = p00 (2^F - fx) + p01 fx, bot likewise: 16-bit products, exact
 *   (< 2^16, unsigned); then with D = bot - top
 *   out = (acc + 2^(2F-1)) >> 2F = (top + 2^(F-1) + floor(D fy / 2^F)) >> F
 * (nested floor division; checked exhaustively for F = 5..7), where
 *   F <= 6: floor(D fy / 2^F) = mulhi_epi16(2D, fy << (15 - F))     |2D| < 2^15
 *   F = 7:  = mulhi_epu16(D + 2^15, fy << 9) - (fy << 8)             |D| < 2^15
 *   F = 8:  acc' = madd_epi16((top - 2^15, bot - 2^15), (256 - fy, fy))
 *           = acc - 2^23 in 32-bit lanes, out = (acc' + 2^23 + 2^15) >> 16.
 * Stored weights (n = 2F <= 14): acc = w00 p00 + w01 p01 + w10 p10 + w11 p11
 * (Q8.n, < 2^22) by two madd_epi16, out = (acc + 2^(n-1)) >> n.
 */
#include "remap_internal.h"

#if FXDI_HAVE_SSE2

#include <emmintrin.h>
#include <string.h>

#if defined(__GNUC__)
#define FXDI_INLINE static inline __attribute__((always_inline))
#else
#define FXDI_INLINE static inline
#endif

#define SET16(v) _mm_set1_epi16((short)(v))
#define SET32(v) _mm_set1_epi32((int)(v))

static inline uint32_t ld16(const uint8_t *p)
{
    uint16_t v;
    memcpy(&v, p, 2);
    return v;
}

static inline uint32_t ld32(const uint8_t *p)
{
    uint32_t v;
    memcpy(&v, p, 4);
    return v;
}

static inline uint64_t ld64(const uint8_t *p)
{
    uint64_t v;
    memcpy(&v, p, 8);
    return v;
}

static inline uint32_t ld24(const uint8_t *p)
{
    return ld16(p) | (uint32_t)p[2] << 16;
}

/* Eight words from two 64-bit registers (four words each, word 0 low). */
FXDI_INLINE __m128i words8(uint64_t lo, uint64_t hi)
{
    return _mm_unpacklo_epi64(_mm_cvtsi64_si128((long long)lo), _mm_cvtsi64_si128((long long)hi));
}

/* ---- Arithmetic ------------------------------------------------------------------ */

FXDI_INLINE __m128i blend8(__m128i tt, __m128i tb, __m128i fx, __m128i fy, const unsigned F)
{
    const __m128i lo8 = SET16(0xFF), nx = _mm_sub_epi16(SET16(1u << F), fx);
    __m128i top = _mm_add_epi16(_mm_mullo_epi16(_mm_and_si128(tt, lo8), nx),
                                _mm_mullo_epi16(_mm_srli_epi16(tt, 8), fx)); /* Q8.F */
    __m128i bot = _mm_add_epi16(_mm_mullo_epi16(_mm_and_si128(tb, lo8), nx),
                                _mm_mullo_epi16(_mm_srli_epi16(tb, 8), fx));
    if (F <= 6u) {
        bot = _mm_sub_epi16(bot, top);
        bot = _mm_mulhi_epi16(_mm_add_epi16(bot, bot), _mm_slli_epi16(fy, (int)(15 - F)));
        return _mm_srli_epi16(_mm_add_epi16(_mm_add_epi16(top, SET16(1u << (F - 1u))), bot), (int)F);
    } else if (F == 7u) {
        bot = _mm_xor_si128(_mm_sub_epi16(bot, top), SET16(0x8000u));
        bot = _mm_sub_epi16(_mm_mulhi_epu16(bot, _mm_slli_epi16(fy, 9)), _mm_slli_epi16(fy, 8));
        return _mm_srli_epi16(_mm_add_epi16(_mm_add_epi16(top, SET16(64)), bot), 7);
    } else {
        const __m128i ny = _mm_sub_epi16(SET16(256), fy), bias = SET32((1 << 23) + (1 << 15));
        __m128i lo, hi;
        top = _mm_xor_si128(top, SET16(0x8000u));                     /* top - 2^15 */
        bot = _mm_xor_si128(bot, SET16(0x8000u));
        lo = _mm_madd_epi16(_mm_unpacklo_epi16(top, bot), _mm_unpacklo_epi16(ny, fy));
        hi = _mm_madd_epi16(_mm_unpackhi_epi16(top, bot), _mm_unpackhi_epi16(ny, fy));
        lo = _mm_srli_epi32(_mm_add_epi32(lo, bias), 16);
        hi = _mm_srli_epi32(_mm_add_epi32(hi, bias), 16);
        return _mm_packs_epi32(lo, hi);
    }
}

/* wt, wb: (w00 | w01 << 16), (w10 | w11 << 16) per word, words 0..3 and 4..7. */
FXDI_INLINE __m128i weights8(__m128i tt, __m128i tb, __m128i wt0, __m128i wt1, __m128i wb0,
                             __m128i wb1, const unsigned nb)
{
    const __m128i z = _mm_setzero_si128(), round = SET32(1u << (nb - 1u));
    /* bytes p00 p01 -> 16-bit pairs (p00, p01) per word */
    __m128i lo = _mm_add_epi32(_mm_madd_epi16(_mm_unpacklo_epi8(tt, z), wt0),
                               _mm_madd_epi16(_mm_unpacklo_epi8(tb, z), wb0)); /* Q8.n */
    __m128i hi = _mm_add_epi32(_mm_madd_epi16(_mm_unpackhi_epi8(tt, z), wt1),
                               _mm_madd_epi16(_mm_unpackhi_epi8(tb, z), wb1));
    lo = _mm_srli_epi32(_mm_add_epi32(lo, round), (int)nb);
    hi = _mm_srli_epi32(_mm_add_epi32(hi, round), (int)nb);
    return _mm_packs_epi32(lo, hi);
}

/* ---- Fetch ---------------------------------------------------------------------- */

/*
 * The words of one pixel at source offset o: (c00 | c01 << 8) per channel,
 * top row in *t, bottom row in *b (nch <= 2: packed into the low 16 nch
 * bits of a register; 3 and 4: four words in an xmm). Every read lies in
 * the plane: one and two channels read exactly the pairs; four reads the
 * 8 bytes of the pair; three reads 8 bytes from p00 (two of the next row,
 * which exists as y0 <= H - 2) and 8 bytes ending at p11.
 */
static inline uint32_t pair2(uint32_t v) /* U0 V0 U1 V1 -> U0 U1 V0 V1 */
{
    return (v & 0xFF0000FFu) | (v >> 8 & 0xFF00u) | (v << 8 & 0xFF0000u);
}

FXDI_INLINE __m128i pair4(uint64_t v) /* R0 G0 B0 A0 R1 G1 B1 A1 -> R0 R1 G0 G1 .. */
{
    __m128i x = _mm_cvtsi64_si128((long long)v);
    return _mm_unpacklo_epi8(x, _mm_srli_si128(x, 4));
}

FXDI_INLINE __m128i pair3(uint64_t v) /* R0 G0 B0 R1 G1 B1 .. -> R0 R1 G0 G1 B0 B1 .. */
{
    __m128i x = _mm_cvtsi64_si128((long long)v);
    return _mm_unpacklo_epi8(x, _mm_srli_si128(x, 3));
}

/* ---- Entry decode --------------------------------------------------------------- */

/* One coordinate entry: 1 and the offset y0 ss + x0 nch, fx, fy; or 0 for
 * an invalid one (offset 0, which every read above keeps inside). */
FXDI_INLINE int coord_entry(const uint8_t *e, const unsigned u24, const unsigned F, size_t ss,
                            unsigned nch, size_t *o, uint32_t *fx, uint32_t *fy)
{
    const uint32_t m = (1u << F) - 1u;
    uint32_t x, y;
    if (u24) {
        x = ld24(e);
        y = ld24(e + 3);
        if (x == 0xFFFFFFu) {
            *o = 0;
            *fx = *fy = 0;
            return 0;
        }
    } else {
        uint32_t v = ld32(e);
        if (v == 0xFFFFFFFFu) {
            *o = 0;
            *fx = *fy = 0;
            return 0;
        }
        x = v & 0xFFFFu;
        y = v >> 16;
    }
    *o = (size_t)(y >> F) * ss + (size_t)(x >> F) * nch;
    *fx = x & m;
    *fy = y & m;
    return 1;
}

/* One stored-weights entry: the offset and the weight pairs. */
FXDI_INLINE int weights_entry(const uint8_t *e, size_t ss, unsigned nch, size_t *o, uint32_t *wt,
                              uint32_t *wb)
{
    uint32_t v = ld32(e);
    if ((v & 0xFFFFu) == 0xFFFFu) {
        *o = 0;
        *wt = *wb = 0;
        return 0;
    }
    *o = (size_t)(v >> 16) * ss + (size_t)(v & 0xFFFFu) * nch;
    *wt = ld32(e + 4);
    *wb = ld32(e + 8);
    return 1;
}

/* ---- Steps of eight words -------------------------------------------------------- */

/*
 * Eight words: 8 / W pixels (W = words a pixel: 1, 2, 4, 4). For each
 * pixel: its words' tt, tb, the weights (fx, fy or the weight pairs), the
 * invalid mask; then the arithmetic, the fill, the store.
 */
FXDI_INLINE void step8(const uint8_t *e, const uint8_t *src, size_t ss, uint8_t *d, __m128i fillw,
                       const unsigned kind, const unsigned nch, const unsigned F)
{
    /* kind 0: coord u16, 1: coord u24, 2: weights */
    const unsigned W = nch <= 2u ? nch : 4u, P = 8u / W, es = kind == 0u ? 4u : kind == 1u ? 6u : 12u;
    uint64_t t64[2] = {0, 0}, b64[2] = {0, 0}, fx64[2] = {0, 0}, fy64[2] = {0, 0}, iv64[2] = {0, 0};
    uint64_t wt64[4] = {0, 0, 0, 0}, wb64[4] = {0, 0, 0, 0};
    __m128i tq[2], bq[2], tt, tb, r, inv;
    unsigned i, c;
#if defined(__GNUC__)
#pragma GCC unroll 8
#endif
    for (i = 0; i < P; i++, e += es) {
        size_t o;
        uint32_t fx, fy, wt, wb;
        const unsigned sh = (i * W % 4u) * 16u, h = i * W / 4u; /* word position */
        int valid;
        if (kind == 2u)
            valid = weights_entry(e, ss, nch, &o, &wt, &wb);
        else
            valid = coord_entry(e, kind, F, ss, nch, &o, &fx, &fy);
        if (nch == 1u) {
            t64[h] |= (uint64_t)ld16(src + o) << sh;
            b64[h] |= (uint64_t)ld16(src + o + ss) << sh;
        } else if (nch == 2u) {
            t64[h] |= (uint64_t)pair2(ld32(src + o)) << sh;
            b64[h] |= (uint64_t)pair2(ld32(src + o + ss)) << sh;
        } else if (nch == 4u) {
            tq[i] = pair4(ld64(src + o));
            bq[i] = pair4(ld64(src + o + ss));
        } else {
            tq[i] = pair3(ld64(src + o));
            bq[i] = pair3(ld64(src + o + ss - 2) >> 16);
        }
#if defined(__GNUC__)
#pragma GCC unroll 4
#endif
        for (c = 0; c < W; c++) {
            const unsigned s = ((i * W + c) % 4u) * 16u;
            if (!valid)
                iv64[h] |= (uint64_t)0xFFFFu << s;
            if (kind == 2u) {
                /* weight pairs: dwords, two a register */
                const unsigned k = (i * W + c) / 2u, s2 = ((i * W + c) % 2u) * 32u;
                wt64[k] |= (uint64_t)wt << s2;
                wb64[k] |= (uint64_t)wb << s2;
            } else {
                fx64[h] |= (uint64_t)fx << s;
                fy64[h] |= (uint64_t)fy << s;
            }
        }
    }
    if (nch <= 2u) {
        tt = words8(t64[0], t64[1]);
        tb = words8(b64[0], b64[1]);
    } else {
        tt = _mm_unpacklo_epi64(tq[0], tq[1]);
        tb = _mm_unpacklo_epi64(bq[0], bq[1]);
    }
    if (kind == 2u)
        r = weights8(tt, tb, words8(wt64[0], wt64[1]), words8(wt64[2], wt64[3]),
                     words8(wb64[0], wb64[1]), words8(wb64[2], wb64[3]), F);
    else
        r = blend8(tt, tb, words8(fx64[0], fx64[1]), words8(fy64[0], fy64[1]), F);
    inv = words8(iv64[0], iv64[1]);
    r = _mm_or_si128(_mm_andnot_si128(inv, r), _mm_and_si128(inv, fillw));
    r = _mm_packus_epi16(r, r);
    if (nch == 3u) {
        /* R G B - R G B - -> six bytes */
        uint64_t v = (uint64_t)_mm_cvtsi128_si64(r);
        uint64_t o6 = (v & 0xFFFFFFu) | (v >> 32 & 0xFFFFFFu) << 24;
        memcpy(d, &o6, 6);
    } else {
        _mm_storel_epi64((__m128i *)(void *)d, r);
    }
}

/*
 * One and two channels, u16 entries: the fraction bits, invalid masks and
 * source offsets of 8 (4) entries in vector code, the pair loads scalar.
 */
FXDI_INLINE void step8_u16_c12(const uint8_t *e, const uint8_t *src, size_t ss, uint8_t *d,
                               __m128i fillw, const unsigned nch, const unsigned F)
{
    const __m128i ones = SET32(0xFFFFFFFFu), m = SET32((1u << F) - 1u);
    const __m128i mul = SET32(((uint32_t)ss << 16) | nch);
    __m128i tt, tb, fx, fy, inv, r;
    uint32_t o[8];
    if (nch == 1u) {
        const __m128i va = _mm_loadu_si128((const __m128i *)(const void *)e);
        const __m128i vb = _mm_loadu_si128((const __m128i *)(const void *)(e + 16));
        const __m128i ia = _mm_cmpeq_epi32(va, ones), ib = _mm_cmpeq_epi32(vb, ones);
        uint64_t t0, t1, b0, b1;
        _mm_storeu_si128((__m128i *)(void *)o,
                         _mm_andnot_si128(ia, _mm_madd_epi16(_mm_srli_epi16(va, (int)F), mul)));
        _mm_storeu_si128((__m128i *)(void *)(o + 4),
                         _mm_andnot_si128(ib, _mm_madd_epi16(_mm_srli_epi16(vb, (int)F), mul)));
        fx = _mm_packs_epi32(_mm_and_si128(va, m), _mm_and_si128(vb, m));
        fy = _mm_packs_epi32(_mm_and_si128(_mm_srli_epi32(va, 16), m),
                             _mm_and_si128(_mm_srli_epi32(vb, 16), m));
        inv = _mm_packs_epi32(ia, ib);
        t0 = ld16(src + o[0]) | ld16(src + o[1]) << 16 | (uint64_t)ld16(src + o[2]) << 32 |
             (uint64_t)ld16(src + o[3]) << 48;
        t1 = ld16(src + o[4]) | ld16(src + o[5]) << 16 | (uint64_t)ld16(src + o[6]) << 32 |
             (uint64_t)ld16(src + o[7]) << 48;
        src += ss;
        b0 = ld16(src + o[0]) | ld16(src + o[1]) << 16 | (uint64_t)ld16(src + o[2]) << 32 |
             (uint64_t)ld16(src + o[3]) << 48;
        b1 = ld16(src + o[4]) | ld16(src + o[5]) << 16 | (uint64_t)ld16(src + o[6]) << 32 |
             (uint64_t)ld16(src + o[7]) << 48;
        tt = words8(t0, t1);
        tb = words8(b0, b1);
    } else {
        const __m128i v = _mm_loadu_si128((const __m128i *)(const void *)e);
        const __m128i fx1 = _mm_and_si128(v, m), fy1 = _mm_and_si128(_mm_srli_epi32(v, 16), m);
        inv = _mm_cmpeq_epi32(v, ones);
        _mm_storeu_si128((__m128i *)(void *)o,
                         _mm_andnot_si128(inv, _mm_madd_epi16(_mm_srli_epi16(v, (int)F), mul)));
        fx = _mm_or_si128(fx1, _mm_slli_epi32(fx1, 16)); /* each pixel's weight for U and V */
        fy = _mm_or_si128(fy1, _mm_slli_epi32(fy1, 16));
        tt = words8(pair2(ld32(src + o[0])) | (uint64_t)pair2(ld32(src + o[1])) << 32,
                    pair2(ld32(src + o[2])) | (uint64_t)pair2(ld32(src + o[3])) << 32);
        src += ss;
        tb = words8(pair2(ld32(src + o[0])) | (uint64_t)pair2(ld32(src + o[1])) << 32,
                    pair2(ld32(src + o[2])) | (uint64_t)pair2(ld32(src + o[3])) << 32);
    }
    r = blend8(tt, tb, fx, fy, F);
    r = _mm_or_si128(_mm_andnot_si128(inv, r), _mm_and_si128(inv, fillw));
    _mm_storel_epi64((__m128i *)(void *)d, _mm_packus_epi16(r, r));
}

FXDI_INLINE void row_loop(const uint8_t *e, uint32_t n, const uint8_t *src, size_t ss, uint8_t *d,
                          const uint8_t *fill, const unsigned kind, const unsigned nch,
                          const unsigned F)
{
    const unsigned W = nch <= 2u ? nch : 4u, P = 8u / W, es = kind == 0u ? 4u : kind == 1u ? 6u : 12u;
    uint64_t f = 0;
    __m128i fillw;
    uint32_t i;
    unsigned c;
    /* the fill value of each word: one channel f0 f0 f0 f0, two U V U V,
     * three R G B 0, four R G B A */
    for (c = 0; c < 4u; c++)
        f |= (uint64_t)(nch == 3u && c == 3u ? 0u : fill[c % nch]) << (16u * c);
    fillw = words8(f, f);
    for (i = 0; i < n; i += P, e += P * es, d += P * nch) {
        /* the map streams from memory: fetch it ahead, non-temporal, so it
         * does not evict the source rows from the caches */
        _mm_prefetch((const char *)(e + 1024), _MM_HINT_NTA);
        if (kind == 0u && nch <= 2u)
            step8_u16_c12(e, src, ss, d, fillw, nch, F);
        else
            step8(e, src, ss, d, fillw, kind, nch, F);
    }
}

#define DISPATCH_F(kind, nch, b5, b6, b7, b8)                                           \
    switch (bits) {                                                                     \
    case b5: row_loop(e, n, src, ss, d, fill, kind, nch, b5); break;                    \
    case b6: row_loop(e, n, src, ss, d, fill, kind, nch, b6); break;                    \
    case b7: row_loop(e, n, src, ss, d, fill, kind, nch, b7); break;                    \
    default: row_loop(e, n, src, ss, d, fill, kind, nch, b8); break;                    \
    }

#define COORD_KERNEL(name, u24, nch)                                                    \
    FXDI_ROW_KERNEL(name)                                                               \
    {                                                                                   \
        (void)sw;                                                                       \
        (void)sh;                                                                       \
        DISPATCH_F(u24, nch, 5, 6, 7, 8)                                                \
    }

#define WEIGHTS_KERNEL(name, nch)                                                       \
    FXDI_ROW_KERNEL(name)                                                               \
    {                                                                                   \
        (void)sw;                                                                       \
        (void)sh;                                                                       \
        DISPATCH_F(2, nch, 10, 12, 14, 14)                                              \
    }

COORD_KERNEL(fxdi_remap_row_coord_u16_c1_sse2, 0, 1)
COORD_KERNEL(fxdi_remap_row_coord_u16_c2_sse2, 0, 2)
COORD_KERNEL(fxdi_remap_row_coord_u16_c3_sse2, 0, 3)
COORD_KERNEL(fxdi_remap_row_coord_u16_c4_sse2, 0, 4)
COORD_KERNEL(fxdi_remap_row_coord_u24_c1_sse2, 1, 1)
COORD_KERNEL(fxdi_remap_row_coord_u24_c2_sse2, 1, 2)
COORD_KERNEL(fxdi_remap_row_coord_u24_c3_sse2, 1, 3)
COORD_KERNEL(fxdi_remap_row_coord_u24_c4_sse2, 1, 4)
WEIGHTS_KERNEL(fxdi_remap_row_weights_c1_sse2, 1)
WEIGHTS_KERNEL(fxdi_remap_row_weights_c2_sse2, 2)
WEIGHTS_KERNEL(fxdi_remap_row_weights_c3_sse2, 3)
WEIGHTS_KERNEL(fxdi_remap_row_weights_c4_sse2, 4)

const fxdi_kernel_set fxdi_kernels_sse2 = {
    "sse2",
    {{fxdi_remap_row_coord_u16_c1_sse2, fxdi_remap_row_coord_u16_c2_sse2,
      fxdi_remap_row_coord_u16_c3_sse2, fxdi_remap_row_coord_u16_c4_sse2},
     {fxdi_remap_row_coord_u24_c1_sse2, fxdi_remap_row_coord_u24_c2_sse2,
      fxdi_remap_row_coord_u24_c3_sse2, fxdi_remap_row_coord_u24_c4_sse2},
     {fxdi_remap_row_weights_c1_sse2, fxdi_remap_row_weights_c2_sse2,
      fxdi_remap_row_weights_c3_sse2, fxdi_remap_row_weights_c4_sse2}},
    {{8, 4, 2, 2}, {8, 4, 2, 2}, {8, 4, 2, 2}},
};


/* ---- Mesh maps: the fused kernels ---------------------------------------------------
 * remap_internal.h ("Mesh row kernels"): positions generated in registers
 * from the row's column stage and sampled at once, no entries in memory.
 * A group of four pixels x .. x + 3 (x a multiple of 4, so one cell, 4 | S)
 * has P = b + a d + k d, k = 0..3: b + a d in scalar code (modulo 2^32),
 * k d = (d & [0 -1 0 -1]) + (2d & [0 0 -1 -1]) (SSE2 has no 32-bit
 * multiply), the arithmetic shift by h, the clamp to [0, max] by masks (no
 * 32-bit min/max either). Then, as the dense kernels: the offsets y0 ss +
 * x0 nch by madd, the fraction bits, the pairs fetched in scalar code, the
 * arithmetic of blend8. Steps: 8 pixels (one channel), 4 (two, three,
 * four).
 */

typedef struct mesh_sse2 {
    __m128i m1, m2;   /* the lanes' k d masks */
    __m128i xmax, ymax;
    __m128i h;        /* shift count */
    __m128i mul;      /* (ss << 16) | nch */
} mesh_sse2;

FXDI_INLINE __m128i mesh_clamp(__m128i p, __m128i maxv)
{
    const __m128i gt = _mm_cmpgt_epi32(p, maxv);
    p = _mm_andnot_si128(_mm_srai_epi32(p, 31), p); /* max(p, 0) */
    return _mm_or_si128(_mm_and_si128(gt, maxv), _mm_andnot_si128(gt, p));
}

/* Four positions of one axis, pixels x .. x + 3 of cell k at a. */
FXDI_INLINE __m128i mesh_pos4(const uint32_t *b, const uint32_t *dd, uint32_t k, uint32_t a,
                              const mesh_sse2 *g, __m128i maxv)
{
    const __m128i D = SET32(dd[k]);
    const __m128i kd = _mm_add_epi32(_mm_and_si128(D, g->m1), _mm_and_si128(_mm_add_epi32(D, D), g->m2));
    const __m128i p = _mm_add_epi32(SET32(b[k] + a * dd[k]), kd);
    return mesh_clamp(_mm_sra_epi32(p, g->h), maxv);
}

/* The offsets and the fraction bits of four pixels. */
FXDI_INLINE void mesh_decode4(__m128i X, __m128i Y, const mesh_sse2 *g, const unsigned F, uint32_t *o,
                              __m128i *fx, __m128i *fy)
{
    const __m128i q = _mm_or_si128(_mm_srli_epi32(X, (int)F), _mm_slli_epi32(_mm_srli_epi32(Y, (int)F), 16));
    _mm_storeu_si128((__m128i *)(void *)o, _mm_madd_epi16(q, g->mul));
    *fx = _mm_and_si128(X, SET32((1u << F) - 1u));
    *fy = _mm_and_si128(Y, SET32((1u << F) - 1u));
}

FXDI_INLINE void mesh_loop_sse2(const fxdi_mesh_cols *c, uint32_t x, uint32_t n, const uint8_t *src,
                                size_t ss, uint8_t *d, const unsigned nch, const unsigned F)
{
    const uint32_t m = (1u << c->s) - 1u, end = x + n;
    const unsigned step = nch == 1u ? 8u : 4u;
    mesh_sse2 g;
    g.m1 = _mm_setr_epi32(0, -1, 0, -1);
    g.m2 = _mm_setr_epi32(0, 0, -1, -1);
    g.xmax = SET32(c->xmax);
    g.ymax = SET32(c->ymax);
    g.h = _mm_cvtsi32_si128((int)c->h);
    g.mul = SET32(((uint32_t)ss << 16) | nch);
    for (; x < end; x += step, d += step * nch) {
        const uint32_t k = (x >> c->s) - c->i0, a = x & m;
        uint32_t o[8];
        __m128i fx, fy, tt, tb, r;
        mesh_decode4(mesh_pos4(c->bx, c->dx, k, a, &g, g.xmax), mesh_pos4(c->by, c->dy, k, a, &g, g.ymax),
                     &g, F, o, &fx, &fy);
        if (nch == 1u) {
            /* the second group: pixels x + 4 .. x + 7, the same cell */
            const uint32_t k1 = ((x + 4u) >> c->s) - c->i0, a1 = (x + 4u) & m;
            const uint8_t *s1 = src + ss;
            __m128i fx1, fy1;
            uint64_t t0, t1, b0, b1;
            mesh_decode4(mesh_pos4(c->bx, c->dx, k1, a1, &g, g.xmax),
                         mesh_pos4(c->by, c->dy, k1, a1, &g, g.ymax), &g, F, o + 4, &fx1, &fy1);
            fx = _mm_packs_epi32(fx, fx1);
            fy = _mm_packs_epi32(fy, fy1);
            t0 = ld16(src + o[0]) | ld16(src + o[1]) << 16 | (uint64_t)ld16(src + o[2]) << 32 |
                 (uint64_t)ld16(src + o[3]) << 48;
            t1 = ld16(src + o[4]) | ld16(src + o[5]) << 16 | (uint64_t)ld16(src + o[6]) << 32 |
                 (uint64_t)ld16(src + o[7]) << 48;
            b0 = ld16(s1 + o[0]) | ld16(s1 + o[1]) << 16 | (uint64_t)ld16(s1 + o[2]) << 32 |
                 (uint64_t)ld16(s1 + o[3]) << 48;
            b1 = ld16(s1 + o[4]) | ld16(s1 + o[5]) << 16 | (uint64_t)ld16(s1 + o[6]) << 32 |
                 (uint64_t)ld16(s1 + o[7]) << 48;
            r = blend8(words8(t0, t1), words8(b0, b1), fx, fy, F);
            _mm_storel_epi64((__m128i *)(void *)d, _mm_packus_epi16(r, r));
        } else if (nch == 2u) {
            const uint8_t *s1 = src + ss;
            tt = words8(pair2(ld32(src + o[0])) | (uint64_t)pair2(ld32(src + o[1])) << 32,
                        pair2(ld32(src + o[2])) | (uint64_t)pair2(ld32(src + o[3])) << 32);
            tb = words8(pair2(ld32(s1 + o[0])) | (uint64_t)pair2(ld32(s1 + o[1])) << 32,
                        pair2(ld32(s1 + o[2])) | (uint64_t)pair2(ld32(s1 + o[3])) << 32);
            /* each pixel's weight for U and V */
            r = blend8(tt, tb, _mm_or_si128(fx, _mm_slli_epi32(fx, 16)), _mm_or_si128(fy, _mm_slli_epi32(fy, 16)),
                       F);
            _mm_storel_epi64((__m128i *)(void *)d, _mm_packus_epi16(r, r));
        } else {
            /* two pixels (eight words R G B - / R G B A) at a time */
            uint32_t f[8];
            unsigned i;
            _mm_storeu_si128((__m128i *)(void *)f, fx);
            _mm_storeu_si128((__m128i *)(void *)(f + 4), fy);
            for (i = 0; i < 4u; i += 2u) {
                const uint64_t rep = 0x0001000100010001u;
                const __m128i wx = words8(f[i] * rep, f[i + 1u] * rep);
                const __m128i wy = words8(f[4u + i] * rep, f[5u + i] * rep);
                if (nch == 4u) {
                    tt = _mm_unpacklo_epi64(pair4(ld64(src + o[i])), pair4(ld64(src + o[i + 1u])));
                    tb = _mm_unpacklo_epi64(pair4(ld64(src + o[i] + ss)), pair4(ld64(src + o[i + 1u] + ss)));
                    r = blend8(tt, tb, wx, wy, F);
                    r = _mm_packus_epi16(r, r);
                    _mm_storel_epi64((__m128i *)(void *)(d + 4u * i), r);
                } else {
                    uint64_t v, o6;
                    tt = _mm_unpacklo_epi64(pair3(ld64(src + o[i])), pair3(ld64(src + o[i + 1u])));
                    tb = _mm_unpacklo_epi64(pair3(ld64(src + o[i] + ss - 2) >> 16),
                                            pair3(ld64(src + o[i + 1u] + ss - 2) >> 16));
                    r = blend8(tt, tb, wx, wy, F);
                    r = _mm_packus_epi16(r, r);
                    v = (uint64_t)_mm_cvtsi128_si64(r);
                    o6 = (v & 0xFFFFFFu) | (v >> 32 & 0xFFFFFFu) << 24;
                    memcpy(d + 3u * i, &o6, 6);
                }
            }
        }
    }
}

#define MESH_SSE2_KERNEL(name, nch)                                           \
    static FXDI_MESH_KERNEL(name)                                             \
    {                                                                         \
        (void)sw;                                                             \
        (void)sh;                                                             \
        switch (c->F) {                                                       \
        case 5: mesh_loop_sse2(c, x, n, src, ss, d, nch, 5); break;           \
        case 6: mesh_loop_sse2(c, x, n, src, ss, d, nch, 6); break;           \
        case 7: mesh_loop_sse2(c, x, n, src, ss, d, nch, 7); break;           \
        default: mesh_loop_sse2(c, x, n, src, ss, d, nch, 8); break;          \
        }                                                                     \
    }

MESH_SSE2_KERNEL(mesh_c1_sse2, 1u)
MESH_SSE2_KERNEL(mesh_c2_sse2, 2u)
MESH_SSE2_KERNEL(mesh_c3_sse2, 3u)
MESH_SSE2_KERNEL(mesh_c4_sse2, 4u)
#undef MESH_SSE2_KERNEL

const fxdi_mesh_set fxdi_mesh_sse2 = {
    {mesh_c1_sse2, mesh_c2_sse2, mesh_c3_sse2, mesh_c4_sse2},
    {8, 4, 4, 4},
    NULL,
};
/* ---- end of the mesh kernels ------------------------------------------------------- */

#else
typedef int fxdi_remap_sse2_empty; /* ISO C wants a declaration in every file */
#endif

/* ---- packed 4:2:2 ------------------------------------------------------------------
 * The lane merge of remap_internal.h ("Packed 4:2:2 lanes"): d's bytes of
 * parity off (0 even, 1 odd) from t, 16 at a time, the others kept. */
#if FXDI_HAVE_SSE2

void fxdi_merge_lane_sse2(uint8_t *d, const uint8_t *t, size_t bytes, unsigned off)
{
    const __m128i m = SET16(off ? 0xFF00u : 0x00FFu);
    size_t i;
    for (i = 0; i < bytes; i += 16) {
        const __m128i a = _mm_loadu_si128((const __m128i *)(const void *)(t + i));
        const __m128i b = _mm_loadu_si128((const __m128i *)(const void *)(d + i));
        _mm_storeu_si128((__m128i *)(void *)(d + i),
                         _mm_or_si128(_mm_and_si128(a, m), _mm_andnot_si128(m, b)));
    }
}

#endif /* FXDI_HAVE_SSE2: packed 4:2:2 */
