/*
 * remap_avx2.c - AVX2 row kernels of the dense coordinate maps (x86-64).
 *
 * Compiled with -mavx2 (the Makefile's per-file flags); plan.c binds
 * it only where CPUID and XGETBV say AVX2 is usable. Bit-exact with the
 * scalar reference in remap_ref.c; remap_internal.h has the kernel contract.
 *
 * Layout: a ymm holds sixteen 16-bit words, one per output sample (pixel
 * and channel); its two 128-bit lanes are independent groups of pixels
 * (pshufb and the source windows work per lane). One channel: 8 pixels a
 * lane, 16 per step. Two: 4 pixels a lane (words U V U V ..), 8 per step.
 * Three and four: 2 pixels a lane (words R G B - / R G B A), two ymm and
 * 8 pixels per step (c34_run).
 *
 * Per word: dx, dy = the sample's source coordinate minus its lane's base
 * corner (bx, by) << F, whose fraction bits are zero (so dx & (2^F - 1) is
 * fx), and the source pairs tt = p00 | p01 << 8, tb = p10 | p11 << 8.
 *
 * Fetch, fast path ("windows"): in a dewarp, neighbouring output pixels
 * read a small source patch. (bx, by) is the smaller corner of the lane's
 * first and last entry; when every x0 - bx <= R (the pairs' bytes then lie
 * in 16 bytes from bx) and y0 - by <= 1, three 16-byte loads at rows by,
 * by + 1, by + 2 hold every byte and pshufb picks the pairs: A, B, C from
 * the three rows; y0 = by takes tt from A and tb from B, y0 = by + 1 takes
 * B and C. y0 - by <= 2 uses four rows and two selections. The windows
 * must lie inside the plane. Anything else (wider spread, invalid entries,
 * the plane's last rows) gathers, with offsets that keep every read inside
 * the plane (see the gather functions). An invalid entry never takes a
 * window: its y0 = (all-ones >> F) >= H - 1, while the windows' rows by ..
 * by + 2 (+ 3) lie inside the plane, so by <= H - 3 (H - 4) and passing
 * y0 - by <= 1 (2) would need y0 <= H - 2.
 *
 * Arithmetic (blend16), exact, F a compile-time constant in every instance:
 * horizontal pass in int16 with _mm256_maddubs_epi16
 *   F <= 6: top = p00 (2^F - fx) + p01 fx                     <= 16320
 *   F = 7:  on p' = p - 128 (weights up to 128 must be the unsigned operand):
 *           top' = top - 2^14                                 in [-2^14, 2^14)
 *   F = 8:  2^F - fx may be 256: top' = (255 - fx) p00' + fx p01' + p00
 *           = top - 32640 (the weights sum to 255)            in [-32640, 32640]
 * vertical pass: with D = bot - top, acc = top 2^F + D fy and
 *   out = (acc + 2^(2F-1)) >> 2F = (top + 2^(F-1) + floor(D fy / 2^F)) >> F
 * (nested floor division; checked exhaustively for F = 5..7), where
 *   F <= 6: floor(D fy / 2^F) = mulhi_epi16(2D, fy << (15 - F))     |2D| < 2^15
 *           and (x + 2^(F-1)) >> F = mulhrs_epi16(x, 2^(15-F)) (0 <= x < 2^15)
 *   F = 7:  = mulhi_epu16(D + 2^15, fy << 9) - (fy << 8)             |D| < 2^15
 *   F = 8:  |D| may reach 2^16: acc' = madd_epi16((top', bot'), (2^F - fy, fy))
 *           = acc - 32640 * 256 in 32-bit lanes, out = (acc' + 2^23) >> 16
 *           = (acc' >> 16) + 128 (arithmetic shift, in [-128, 127] before).
 */
#include "remap_internal.h"

#if FXDI_HAVE_AVX2

#if !defined(__AVX2__)
#error "remap_avx2.c must be compiled with -mavx2 (the Makefile's ARCH_FILE_CFLAGS)"
#endif

#include <immintrin.h>

#if defined(__GNUC__)
#define FXDI_INLINE static inline __attribute__((always_inline))
#else
#define FXDI_INLINE static inline
#endif

/* The map streams from memory: its entries are prefetched this far ahead,
 * non-temporal, so that they do not evict the source rows from L2
 * (docs/simd.md has the measurement). */
#define PF_DIST 1024
#define PF_HINT _MM_HINT_NTA

#define LOADU(p) _mm256_loadu_si256((const __m256i *)(const void *)(p))
#define LOADU2(hi, lo)                                                    \
    _mm256_loadu2_m128i((const __m128i *)(const void *)(hi),             \
                        (const __m128i *)(const void *)(lo))
#define SET16(v) _mm256_set1_epi16((short)(v))
#define SET32(v) _mm256_set1_epi32((int)(v))
/* the same 16 bytes in both lanes */
#define SET8x2(a, b, c, d, e, f, g, h, i, j, k, l, m, n, o, p)                                  \
    _mm256_setr_epi8(a, b, c, d, e, f, g, h, i, j, k, l, m, n, o, p, a, b, c, d, e, f, g, h, i, \
                     j, k, l, m, n, o, p)

static inline uint32_t ld32(const uint8_t *p)
{
    uint32_t v;
    __builtin_memcpy(&v, p, 4);
    return v;
}

static inline uint32_t ld24(const uint8_t *p)
{
    uint16_t v;
    __builtin_memcpy(&v, p, 2);
    return (uint32_t)v | (uint32_t)p[2] << 16;
}

static inline uint32_t min32(uint32_t a, uint32_t b)
{
    return a < b ? a : b;
}

/* ---- Arithmetic ------------------------------------------------------------ */

/* Sixteen results (16-bit, <= 255) from the pairs tt, tb and dx, dy;
 * blend16_raw for F = 8 leaves out the final + 128 (results - 128 in
 * [-128, 127]: the caller's bytes then take ^ 0x80). */
FXDI_INLINE __m256i blend16_any(__m256i tt, __m256i tb, __m256i dx, __m256i dy, const unsigned F,
                                const int raw)
{
    const __m256i mask = SET16((1u << F) - 1u);
    /* (2^F - fx) | fx << 8; F = 8: 255 - fx (= ~fx, fx being dx's low
     * byte), the p00 term is added below */
    const __m256i wx = F == 8u ? _mm256_xor_si256(_mm256_shuffle_epi8(dx, SET8x2(0, 0, 2, 2, 4, 4, 6, 6, 8, 8, 10, 10,
                                                                                 12, 12, 14, 14)),
                                                  SET16(0x00FF))
                               : _mm256_sub_epi16(_mm256_or_si256(_mm256_slli_si256(_mm256_and_si256(dx, mask), 1),
                                                                  SET16(1u << F)),
                                                  _mm256_and_si256(dx, mask));
    __m256i top, bot;
    if (F <= 6u) {
        const __m256i fyq = _mm256_and_si256(_mm256_slli_epi16(dy, (int)(15 - F)),
                                             SET16(((1u << F) - 1u) << (15 - F)));
        top = _mm256_maddubs_epi16(tt, wx);                            /* Q8.F */
        bot = _mm256_maddubs_epi16(tb, wx);
        bot = _mm256_sub_epi16(bot, top);                              /* D */
        bot = _mm256_mulhi_epi16(_mm256_add_epi16(bot, bot), fyq);     /* floor(D fy / 2^F) */
        /* (x + 2^(F-1)) >> F = mulhrs(x, 2^(15-F)) for 0 <= x = top + floor(..) < 2^15 */
        return _mm256_mulhrs_epi16(_mm256_add_epi16(top, bot), SET16(1u << (15 - F)));
    }
    if (F == 8u) {
        /* top'' = (255 - fx) (p00 - 128) + fx (p01 - 128) + p00 = top - 32640,
         * in [-32640, 32640] (the weights sum to 255) */
        const __m256i lo = SET16(0x00FF), fy = _mm256_and_si256(dy, mask);
        const __m256i ny = _mm256_sub_epi16(SET16(256), fy);
        __m256i lo32, hi32;
        top = _mm256_add_epi16(_mm256_maddubs_epi16(wx, _mm256_xor_si256(tt, _mm256_set1_epi8((char)0x80))),
                               _mm256_and_si256(tt, lo));
        bot = _mm256_add_epi16(_mm256_maddubs_epi16(wx, _mm256_xor_si256(tb, _mm256_set1_epi8((char)0x80))),
                               _mm256_and_si256(tb, lo));
        /* acc'' = top'' (256 - fy) + bot'' fy = acc - 32640 * 256, and
         * out = (acc + 2^15) >> 16 = (acc'' + 2^23) >> 16 = (acc'' >> 16) + 128
         * (arithmetic shift; acc'' >> 16 in [-128, 127]) */
        lo32 = _mm256_madd_epi16(_mm256_unpacklo_epi16(top, bot), _mm256_unpacklo_epi16(ny, fy));
        hi32 = _mm256_madd_epi16(_mm256_unpackhi_epi16(top, bot), _mm256_unpackhi_epi16(ny, fy));
        lo32 = _mm256_packs_epi32(_mm256_srai_epi32(lo32, 16), _mm256_srai_epi32(hi32, 16));
        return raw ? lo32 : _mm256_add_epi16(lo32, SET16(128));
    }
    tt = _mm256_xor_si256(tt, _mm256_set1_epi8((char)0x80));          /* p - 128 */
    tb = _mm256_xor_si256(tb, _mm256_set1_epi8((char)0x80));
    top = _mm256_maddubs_epi16(wx, tt);
    bot = _mm256_maddubs_epi16(wx, tb);
    {
        const __m256i fy = _mm256_and_si256(dy, mask);
        bot = _mm256_xor_si256(_mm256_sub_epi16(bot, top), SET16(0x8000u)); /* D + 2^15 */
        bot = _mm256_sub_epi16(_mm256_mulhi_epu16(bot, _mm256_slli_epi16(fy, (int)(16 - F))),
                               _mm256_slli_epi16(fy, (int)(15 - F)));
        return _mm256_srli_epi16(
            _mm256_add_epi16(_mm256_add_epi16(top, SET16((1u << 14) + (1u << 6))), bot), (int)F);
    }
}

FXDI_INLINE __m256i blend16(__m256i tt, __m256i tb, __m256i dx, __m256i dy, const unsigned F)
{
    return blend16_any(tt, tb, dx, dy, F, 0);
}

/* ---- Stores ------------------------------------------------------------------ */

/* The low bytes of the words, in the order `order` picks per lane (8 a
 * lane), lane 0 then lane 1: sixteen bytes. */
FXDI_INLINE void store_2x8(uint8_t *d, __m256i r, __m256i order)
{
    __m256i p = _mm256_shuffle_epi8(r, order);
    _mm_storel_epi64((__m128i *)(void *)d, _mm256_castsi256_si128(p));
    _mm_storel_epi64((__m128i *)(void *)(d + 8), _mm256_extracti128_si256(p, 1));
}

#define ORDER_NATURAL SET8x2(0, 2, 4, 6, 8, 10, 12, 14, -1, -1, -1, -1, -1, -1, -1, -1)
/* two channels: each of a lane's four pixel words twice (dx0 dx0 dx1 dx1 ..) */
#define C2_REP SET8x2(0, 1, 0, 1, 2, 3, 2, 3, 4, 5, 4, 5, 6, 7, 6, 7)
/* one channel, u16 entries: words in the pixel order 0 4 1 5 2 6 3 7 */
#define ORDER_SPLIT SET8x2(0, 4, 8, 12, 2, 6, 10, 14, -1, -1, -1, -1, -1, -1, -1, -1)

/* ---- Window fetch -------------------------------------------------------------- */

typedef struct win_lims {
    size_t lim3, lim4; /* window offsets below these keep 3 (4) 16-byte rows inside the plane */
} win_lims;

static win_lims win_limits(size_t ss, uint32_t sw, uint32_t sh, unsigned nch)
{
    const size_t size = (size_t)(sh - 1u) * ss + (size_t)sw * nch;
    win_lims w;
    w.lim3 = size >= 2 * ss + 16 ? size - 2 * ss - 15 : 0;
    w.lim4 = size >= 3 * ss + 16 ? size - 3 * ss - 15 : 0;
    return w;
}

/* The windows' loads and selections, once win_fetch (below) or a plan
 * has decided that they apply: rows by .. by + 2, by + 3 with rows4. */
FXDI_INLINE void win_load(const uint8_t *src, size_t ss, size_t o0, size_t o1, __m256i dx, __m256i dy,
                          __m256i *tt, __m256i *tb, const unsigned F, const unsigned nch, const int rows4)
{
    __m256i lx, ix;
    lx = _mm256_srli_epi16(dx, (int)F);
    /* pshufb index bytes (nch lx + ch, nch lx + nch + ch) */
    if (nch == 1u)
        ix = _mm256_add_epi16(_mm256_shuffle_epi8(lx, SET8x2(0, 0, 2, 2, 4, 4, 6, 6, 8, 8, 10, 10, 12, 12, 14, 14)),
                              SET16(0x0100));
    else if (nch == 2u)
        ix = _mm256_add_epi16(_mm256_mullo_epi16(lx, SET16(2 * 257)), SET32(0x03010200));
    else if (nch == 3u)
        ix = _mm256_add_epi16(_mm256_mullo_epi16(lx, SET16(3 * 257)),
                              _mm256_set1_epi64x(0x0502050204010300LL));
    else
        ix = _mm256_add_epi16(_mm256_mullo_epi16(lx, SET16(4 * 257)),
                              _mm256_set1_epi64x(0x0703060205010400LL));
    {
        const uint8_t *w0 = src + o0, *w1 = src + o1;
        const __m256i m1 = _mm256_cmpgt_epi16(dy, SET16((1u << F) - 1u)); /* y0 >= by + 1 */
        const __m256i a = _mm256_shuffle_epi8(LOADU2(w1, w0), ix);
        const __m256i b = _mm256_shuffle_epi8(LOADU2(w1 + ss, w0 + ss), ix);
        const __m256i c = _mm256_shuffle_epi8(LOADU2(w1 + 2 * ss, w0 + 2 * ss), ix);
        if (!rows4) {
            *tt = _mm256_blendv_epi8(a, b, m1);
            *tb = _mm256_blendv_epi8(b, c, m1);
        } else {
            const __m256i m2 = _mm256_cmpgt_epi16(dy, SET16((2u << F) - 1u)); /* y0 = by + 2 */
            const __m256i e = _mm256_shuffle_epi8(LOADU2(w1 + 3 * ss, w0 + 3 * ss), ix);
            *tt = _mm256_blendv_epi8(_mm256_blendv_epi8(a, b, m1), c, m2);
            *tb = _mm256_blendv_epi8(_mm256_blendv_epi8(b, c, m1), e, m2);
        }
    }
}

/*
 * tt, tb from three or four 16-byte rows at src + o0 (lane 0) and src + o1
 * (lane 1) when every word's x0 - bx <= R and y0 - by <= 1 (2); returns 0
 * (nothing read) otherwise. R = 14, 6, 3, 2 for nch 1, 2, 3, 4: the pair
 * (nch (x0 - bx) + ch, + nch) stays within the 16 bytes.
 */
FXDI_INLINE int win_fetch(const uint8_t *src, size_t ss, const win_lims *wl, size_t o0, size_t o1,
                          __m256i dx, __m256i dy, __m256i *tt, __m256i *tb, const unsigned F,
                          const unsigned nch, const int has_extra, __m256i extra)
{
    const unsigned R = nch == 1u ? 14u : nch == 2u ? 6u : nch == 3u ? 3u : 2u;
    const __m256i limx = SET16(((R + 1u) << F) - 1u);
    __m256i bad = _mm256_or_si256(_mm256_subs_epu16(dx, limx), _mm256_subs_epu16(dy, SET16((2u << F) - 1u)));
    int rows4 = 0;
    if (has_extra) /* more reasons to refuse the windows (nonzero words) */
        bad = _mm256_or_si256(bad, extra);
    if (!(o0 < wl->lim3 && o1 < wl->lim3 && _mm256_testz_si256(bad, bad))) {
        bad = _mm256_or_si256(_mm256_subs_epu16(dx, limx), _mm256_subs_epu16(dy, SET16((3u << F) - 1u)));
        if (has_extra)
            bad = _mm256_or_si256(bad, extra);
        if (!(o0 < wl->lim4 && o1 < wl->lim4 && _mm256_testz_si256(bad, bad)))
            return 0;
        rows4 = 1;
    }
    win_load(src, ss, o0, o1, dx, dy, tt, tb, F, nch, rows4);
    return 1;
}

/* The source rows below a window, four rows down (o + 4 ss, 16 bytes, inside
 * the plane when o + ss < lim4): the next output rows read them, and the
 * hardware prefetcher does not follow a dewarp's curved rows. It pays when
 * the source is out of cache, as it is in a pipeline (docs/simd.md). */
FXDI_INLINE void src_prefetch(const uint8_t *src, size_t ss, const win_lims *wl, size_t o0, size_t o1)
{
    if (o0 + ss < wl->lim4)
        _mm_prefetch((const char *)(src + o0 + 4u * ss), _MM_HINT_T0);
    if (o1 + ss < wl->lim4)
        _mm_prefetch((const char *)(src + o1 + 4u * ss), _MM_HINT_T0);
}

/* ---- Gather fetch ------------------------------------------------------------- */

/*
 * Offsets y0 ss + x0 nch of eight pixels from 32-bit X, Y (Q.F); invalid
 * ones (mask inv) at 0. x0, y0 < 2^14: one 16x16-bit multiply-add.
 */
FXDI_INLINE __m256i gather_offsets(__m256i X, __m256i Y, __m256i inv, size_t ss, unsigned nch,
                                   const unsigned F)
{
    __m256i q = _mm256_or_si256(_mm256_srli_epi32(X, (int)F), _mm256_slli_epi32(_mm256_srli_epi32(Y, (int)F), 16));
    return _mm256_andnot_si256(inv, _mm256_madd_epi16(q, SET32(((uint32_t)ss << 16) | nch)));
}

/*
 * One channel: one 32-bit gather per source row fetches both horizontal
 * neighbours: row y0 at offset o (p00 p01 and two more bytes), row y0 + 1
 * at o + ss - 2 (two bytes before p10 p11). With x0 <= W - 2 and
 * y0 <= H - 2 both words lie inside the plane, the last row's too; invalid
 * pixels gather at offset 0 (bytes 0..3 and ss - 2 .. ss + 1, inside).
 * oa, ob: pixels (0..3 | 8..11) and (4..7 | 12..15); tt, tb in natural
 * order (0..7 | 8..15).
 */
FXDI_INLINE void gather_c1(const uint8_t *src, size_t ss, __m256i oa, __m256i ob, __m256i *tt,
                           __m256i *tb)
{
    const __m256i lo = SET32(0xFFFF);
    const __m256i ta = _mm256_i32gather_epi32((const int *)(const void *)src, oa, 1);
    const __m256i tb_ = _mm256_i32gather_epi32((const int *)(const void *)src, ob, 1);
    const __m256i ba = _mm256_i32gather_epi32((const int *)(const void *)(src + ss - 2), oa, 1);
    const __m256i bb = _mm256_i32gather_epi32((const int *)(const void *)(src + ss - 2), ob, 1);
    *tt = _mm256_packus_epi32(_mm256_and_si256(ta, lo), _mm256_and_si256(tb_, lo));
    *tb = _mm256_packus_epi32(_mm256_srli_epi32(ba, 16), _mm256_srli_epi32(bb, 16));
}

/*
 * Two channels: the 32-bit word at o holds p00 p01 (U V U V) exactly, and
 * at o + ss p10 p11: inside the plane. o: eight pixels (0..3 | 4..7).
 * Three and four: 64-bit gathers of the four pixels of o's dwords 0 1 |
 * 4 5 (the words' lanes: pixels 0 1 | 2 3 of the four). Four: at o
 * and o + ss, exact. Three: at o (p00 p01 and two bytes of the next row,
 * which exists as y0 <= H - 2) and at o + ss - 2 (two bytes before p10).
 * The words come out as (c00 | c01 << 8) per channel, natural order.
 */
FXDI_INLINE void gather_cn(const uint8_t *src, size_t ss, __m256i o, __m256i *tt, __m256i *tb,
                           const unsigned nch)
{
    if (nch == 2u) {
        const __m256i pick = SET8x2(0, 2, 1, 3, 4, 6, 5, 7, 8, 10, 9, 11, 12, 14, 13, 15);
        *tt = _mm256_shuffle_epi8(_mm256_i32gather_epi32((const int *)(const void *)src, o, 1), pick);
        *tb = _mm256_shuffle_epi8(_mm256_i32gather_epi32((const int *)(const void *)(src + ss), o, 1), pick);
    } else {
        /* offsets of pixels 0 1 (lane 0, dwords 0 1) and 2 3 (lane 1) to one xmm */
        const __m128i o4 = _mm256_castsi256_si128(_mm256_permute4x64_epi64(o, 0x08));
        const long long *s0 = (const long long *)(const void *)src;
        if (nch == 4u) {
            const __m256i pick = SET8x2(0, 4, 1, 5, 2, 6, 3, 7, 8, 12, 9, 13, 10, 14, 11, 15);
            *tt = _mm256_shuffle_epi8(_mm256_i32gather_epi64(s0, o4, 1), pick);
            *tb = _mm256_shuffle_epi8(
                _mm256_i32gather_epi64((const long long *)(const void *)(src + ss), o4, 1), pick);
        } else {
            *tt = _mm256_shuffle_epi8(_mm256_i32gather_epi64(s0, o4, 1),
                                      SET8x2(0, 3, 1, 4, 2, 5, 2, 5, 8, 11, 9, 12, 10, 13, 10, 13));
            *tb = _mm256_shuffle_epi8(
                _mm256_i32gather_epi64((const long long *)(const void *)(src + ss - 2), o4, 1),
                SET8x2(2, 5, 3, 6, 4, 7, 4, 7, 10, 13, 11, 14, 12, 15, 12, 15));
        }
    }
}

/* ---- One channel, u16 entries: sixteen pixels ------------------------------------- */

/* The smaller corner of two entries (x | y << 16), fraction bits cleared. */
static inline uint32_t corner_u16(uint32_t a, uint32_t b, uint32_t keep)
{
    return (min32(a & 0xFFFFu, b & 0xFFFFu) & keep) | (min32(a >> 16, b >> 16) & keep) << 16;
}

/*
 * dx = x - bx << F is computed in 16 bits: it wraps when x < bx << F, and
 * then passes the check as a small value if bx << F is within ~15 << F of
 * 2^16 (a pixel far left of its lane's first and last, at a panorama's
 * seam, in a source as wide as the u16 format allows). `wrap` adds the
 * explicit test x >= bx << F (and y >= by << F) for sources that wide:
 * sw + 13 > 2^(16-F); with valid bx <= sw - 2 narrower ones cannot wrap
 * into x - bx <= 14. y cannot: a wrapped dy <= 2 << F needs by >=
 * 2^(16-F) - 3, but the windows need by + 3 <= sh - 1 <= 2^(16-F) - 1.
 */
FXDI_INLINE void c1_u16_16(const uint8_t *e, const uint8_t *src, size_t ss, const win_lims *wl,
                           uint8_t *d, __m256i fill, const unsigned F, const int wrap)
{
    /* va: pixels 0..3 | 8..11, vb: 4..7 | 12..15, x | y << 16 each */
    const __m256i va = LOADU2(e + 32, e), vb = LOADU2(e + 48, e + 16);
    const uint32_t keep = 0xFFFFu << F & 0xFFFFu;
    const uint32_t c0 = corner_u16(ld32(e), ld32(e + 28), keep);
    const uint32_t c1 = corner_u16(ld32(e + 32), ld32(e + 60), keep);
    const size_t o0 = (size_t)(c0 >> (16 + F)) * ss + ((c0 & 0xFFFFu) >> F);
    const size_t o1 = (size_t)(c1 >> (16 + F)) * ss + ((c1 & 0xFFFFu) >> F);
    /* the same corners in vector code (shorter than moving c0, c1 over):
     * pixels 0 | 8 are va's dword 0, pixels 7 | 15 vb's dword 3 */
    const __m256i cb = _mm256_and_si256(
        _mm256_min_epu16(_mm256_shuffle_epi32(va, 0x00), _mm256_shuffle_epi32(vb, 0xFF)), SET16(keep));
    const __m256i da = _mm256_sub_epi16(va, cb), db = _mm256_sub_epi16(vb, cb);
    /* two blends split x and y: pixel order 0 4 1 5 2 6 3 7 per lane */
    const __m256i dx = _mm256_blend_epi16(
        da, _mm256_shuffle_epi8(db, SET8x2(-1, -1, 0, 1, -1, -1, 4, 5, -1, -1, 8, 9, -1, -1, 12, 13)), 0xAA);
    const __m256i dy = _mm256_blend_epi16(
        _mm256_shuffle_epi8(da, SET8x2(2, 3, -1, -1, 6, 7, -1, -1, 10, 11, -1, -1, 14, 15, -1, -1)), db, 0xAA);
    const __m256i below = wrap ? _mm256_or_si256(_mm256_subs_epu16(cb, va), _mm256_subs_epu16(cb, vb))
                               : _mm256_setzero_si256();
    __m256i tt, tb;
    src_prefetch(src, ss, wl, o0, o1);
    if (win_fetch(src, ss, wl, o0, o1, dx, dy, &tt, &tb, F, 1, wrap, below)) {
        store_2x8(d, blend16(tt, tb, dx, dy, F), ORDER_SPLIT);
    } else {
        const __m256i ones = SET32(-1), lo = SET32(0xFFFF);
        const __m256i ia = _mm256_cmpeq_epi32(va, ones), ib = _mm256_cmpeq_epi32(vb, ones);
        const __m256i inv = _mm256_packs_epi32(ia, ib);
        __m256i x, y;
        if (_mm256_movemask_epi8(inv) == -1) {
            store_2x8(d, fill, ORDER_NATURAL);
            return;
        }
        gather_c1(src, ss,
                  gather_offsets(_mm256_and_si256(va, lo), _mm256_srli_epi32(va, 16), ia, ss, 1, F),
                  gather_offsets(_mm256_and_si256(vb, lo), _mm256_srli_epi32(vb, 16), ib, ss, 1, F),
                  &tt, &tb);
        /* the fraction bits, natural order */
        x = _mm256_packus_epi32(_mm256_and_si256(va, lo), _mm256_and_si256(vb, lo));
        y = _mm256_packus_epi32(_mm256_srli_epi32(va, 16), _mm256_srli_epi32(vb, 16));
        store_2x8(d, _mm256_blendv_epi8(blend16(tt, tb, x, y, F), fill, inv), ORDER_NATURAL);
    }
}

/* ---- u24 entries: 32-bit X, Y ---------------------------------------------------- */

/*
 * Eight u24 entries, pixels (0..3 | 8..11) of a step of sixteen, from two
 * loads a lane: at lo (pixels 0 1) and lo + 12 (2 3). `sh1` shifts lane 1's
 * second load back by 4 bytes (read at hi + 8 instead of hi + 12) so the
 * last step's loads end at its last entry.
 */
FXDI_INLINE void u24_decode4x2(const uint8_t *lo, const uint8_t *hi, int sh1, __m256i *X, __m256i *Y)
{
    const __m256i l0 = LOADU2(hi, lo);
    const __m256i l1 = sh1 ? LOADU2(hi + 8, lo + 12) : LOADU2(hi + 12, lo + 12);
    const __m256i mx0 = SET8x2(0, 1, 2, -1, 6, 7, 8, -1, -1, -1, -1, -1, -1, -1, -1, -1);
    const __m256i my0 = SET8x2(3, 4, 5, -1, 9, 10, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1);
    const __m256i mx1 = sh1 ? _mm256_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, 0, 1, 2, -1, 6, 7, 8, -1,
                                               -1, -1, -1, -1, -1, -1, -1, -1, 4, 5, 6, -1, 10, 11, 12, -1)
                            : SET8x2(-1, -1, -1, -1, -1, -1, -1, -1, 0, 1, 2, -1, 6, 7, 8, -1);
    const __m256i my1 = sh1 ? _mm256_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, 3, 4, 5, -1, 9, 10, 11, -1,
                                               -1, -1, -1, -1, -1, -1, -1, -1, 7, 8, 9, -1, 13, 14, 15, -1)
                            : SET8x2(-1, -1, -1, -1, -1, -1, -1, -1, 3, 4, 5, -1, 9, 10, 11, -1);
    *X = _mm256_or_si256(_mm256_shuffle_epi8(l0, mx0), _mm256_shuffle_epi8(l1, mx1));
    *Y = _mm256_or_si256(_mm256_shuffle_epi8(l0, my0), _mm256_shuffle_epi8(l1, my1));
}

/* The smaller corner of two u24 entries, fraction bits cleared. */
static inline void corner_u24(const uint8_t *a, const uint8_t *b, uint32_t keep, uint32_t *bx,
                              uint32_t *by)
{
    *bx = min32(ld24(a), ld24(b)) & keep;
    *by = min32(ld24(a + 3), ld24(b + 3)) & keep;
}

/*
 * Sixteen pixels from 32-bit positions X, Y (Q.F): Xa, Ya pixels 0..3 |
 * 8..11, Xb, Yb 4..7 | 12..15. c1_prep: the lanes' corners and the
 * relative coordinates, and with `mesh` the corners' offsets o0, o1 (else
 * the caller's, from the same corners); c1_run: windows, else gathers
 * (`mesh`: every position valid; otherwise entries may be invalid).
 */
typedef struct c1_block {
    __m256i Xa, Ya, Xb, Yb, dx, dy;
    size_t o0, o1;
} c1_block;

FXDI_INLINE void c1_prep(c1_block *k, size_t ss, const unsigned F, const int mesh)
{
    const uint32_t keep = 0xFFFFFFu << F & 0xFFFFFFu;
    /* the corners in vector code: pixels 0 | 8 are Xa's dword 0, 7 | 15
     * Xb's dword 3 */
    const __m256i cbx = _mm256_and_si256(
        _mm256_min_epu32(_mm256_shuffle_epi32(k->Xa, 0x00), _mm256_shuffle_epi32(k->Xb, 0xFF)), SET32(keep));
    const __m256i cby = _mm256_and_si256(
        _mm256_min_epu32(_mm256_shuffle_epi32(k->Ya, 0x00), _mm256_shuffle_epi32(k->Yb, 0xFF)), SET32(keep));
    if (mesh) {
        const __m256i o = gather_offsets(cbx, cby, _mm256_setzero_si256(), ss, 1, F);
        k->o0 = (uint32_t)_mm256_cvtsi256_si32(o);
        k->o1 = (uint32_t)_mm256_extract_epi32(o, 4);
    }
    /* relative coordinates, saturated to int16: far ones fail the checks */
    k->dx = _mm256_packs_epi32(_mm256_sub_epi32(k->Xa, cbx), _mm256_sub_epi32(k->Xb, cbx));
    k->dy = _mm256_packs_epi32(_mm256_sub_epi32(k->Ya, cby), _mm256_sub_epi32(k->Yb, cby));
}

FXDI_INLINE void c1_run(const c1_block *k, const uint8_t *src, size_t ss, const win_lims *wl, uint8_t *d,
                        __m256i fill, const unsigned F, const int mesh)
{
    __m256i tt, tb;
    if (win_fetch(src, ss, wl, k->o0, k->o1, k->dx, k->dy, &tt, &tb, F, 1, 0, k->dx)) {
        store_2x8(d, blend16(tt, tb, k->dx, k->dy, F), ORDER_NATURAL);
    } else {
        const __m256i all = SET32(0xFFFFFF), lo = SET32(0xFFFF);
        const __m256i ia = mesh ? _mm256_setzero_si256() : _mm256_cmpeq_epi32(k->Xa, all);
        const __m256i ib = mesh ? _mm256_setzero_si256() : _mm256_cmpeq_epi32(k->Xb, all);
        const __m256i inv = _mm256_packs_epi32(ia, ib);
        __m256i r, x, y;
        if (!mesh && _mm256_movemask_epi8(inv) == -1) {
            store_2x8(d, fill, ORDER_NATURAL);
            return;
        }
        gather_c1(src, ss, gather_offsets(k->Xa, k->Ya, ia, ss, 1, F), gather_offsets(k->Xb, k->Yb, ib, ss, 1, F),
                  &tt, &tb);
        x = _mm256_packus_epi32(_mm256_and_si256(k->Xa, lo), _mm256_and_si256(k->Xb, lo));
        y = _mm256_packus_epi32(_mm256_and_si256(k->Ya, lo), _mm256_and_si256(k->Yb, lo));
        r = blend16(tt, tb, x, y, F);
        store_2x8(d, mesh ? r : _mm256_blendv_epi8(r, fill, inv), ORDER_NATURAL);
    }
}

FXDI_INLINE void c1_u24_16(const uint8_t *e, const uint8_t *src, size_t ss, const win_lims *wl,
                           uint8_t *d, __m256i fill, const unsigned F)
{
    const uint32_t keep = 0xFFFFFFu << F & 0xFFFFFFu;
    uint32_t bx0, by0, bx1, by1;
    __m256i Xa, Ya, Xb, Yb;
    u24_decode4x2(e, e + 48, 0, &Xa, &Ya);      /* pixels 0..3 | 8..11 */
    u24_decode4x2(e + 24, e + 72, 1, &Xb, &Yb); /* pixels 4..7 | 12..15 */
    corner_u24(e, e + 42, keep, &bx0, &by0);
    corner_u24(e + 48, e + 90, keep, &bx1, &by1);
    {
        c1_block k;
        k.Xa = Xa;
        k.Ya = Ya;
        k.Xb = Xb;
        k.Yb = Yb;
        k.o0 = (size_t)(by0 >> F) * ss + (bx0 >> F);
        k.o1 = (size_t)(by1 >> F) * ss + (bx1 >> F);
        c1_prep(&k, ss, F, 0);
        src_prefetch(src, ss, wl, k.o0, k.o1);
        c1_run(&k, src, ss, wl, d, fill, F, 0);
    }
}

/* ---- Two, three, four channels ----------------------------------------------------- */

/* Eight u16 or u24 entries to X, Y in pixel order. */
FXDI_INLINE void decode8(const uint8_t *e, const unsigned u24, __m256i *X, __m256i *Y)
{
    if (!u24) {
        const __m256i v = LOADU(e);
        *X = _mm256_and_si256(v, SET32(0xFFFF));
        *Y = _mm256_srli_epi32(v, 16);
    } else {
        /* lanes: pixels 0 1 2 3 (bytes 0..23) | 4 5 6 7 (24..47); lane 1's
         * second load at 32 (not 36) to end at byte 47 */
        const __m256i l0 = LOADU2(e + 24, e), l1 = LOADU2(e + 32, e + 12);
        *X = _mm256_or_si256(
            _mm256_shuffle_epi8(l0, SET8x2(0, 1, 2, -1, 6, 7, 8, -1, -1, -1, -1, -1, -1, -1, -1, -1)),
            _mm256_shuffle_epi8(l1, _mm256_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, 0, 1, 2, -1, 6, 7, 8, -1,
                                                     -1, -1, -1, -1, -1, -1, -1, -1, 4, 5, 6, -1, 10, 11, 12, -1)));
        *Y = _mm256_or_si256(
            _mm256_shuffle_epi8(l0, SET8x2(3, 4, 5, -1, 9, 10, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1)),
            _mm256_shuffle_epi8(l1, _mm256_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, 3, 4, 5, -1, 9, 10, 11, -1,
                                                     -1, -1, -1, -1, -1, -1, -1, -1, 7, 8, 9, -1, 13, 14, 15, -1)));
    }
}

/*
 * Two channels, a step of eight pixels: X, Y (32-bit, pixel order: lane 0
 * the first four), the lanes' corners, and the words' dx, dy (each pixel's
 * value repeated for its channels).
 */
FXDI_INLINE void c2_decode(const uint8_t *e, const unsigned u24, const unsigned F, size_t ss, __m256i *X,
                           __m256i *Y, size_t *o0, size_t *o1, __m256i *dx, __m256i *dy)
{
    const unsigned P = 4u, es = u24 ? 6u : 4u;
    const uint32_t all = u24 ? 0xFFFFFFu : 0xFFFFu, keep = all << F & all;
    uint32_t bx0, by0, bx1, by1;
    __m256i p;
    decode8(e, u24, X, Y);
    if (u24) {
        corner_u24(e, e + (P - 1u) * es, keep, &bx0, &by0);
        corner_u24(e + P * es, e + (2u * P - 1u) * es, keep, &bx1, &by1);
    } else {
        uint32_t c0 = corner_u16(ld32(e), ld32(e + (P - 1u) * es), keep);
        uint32_t c1 = corner_u16(ld32(e + P * es), ld32(e + (2u * P - 1u) * es), keep);
        bx0 = c0 & 0xFFFFu;
        by0 = c0 >> 16;
        bx1 = c1 & 0xFFFFu;
        by1 = c1 >> 16;
    }
    *o0 = (size_t)(by0 >> F) * ss + (size_t)(bx0 >> F) * 2u;
    *o1 = (size_t)(by1 >> F) * ss + (size_t)(bx1 >> F) * 2u;
    /* (dx, dy) saturated to int16, dwords of pixels -> words of samples */
    p = _mm256_packs_epi32(
        _mm256_sub_epi32(*X, _mm256_set_m128i(_mm_set1_epi32((int)bx1), _mm_set1_epi32((int)bx0))),
        _mm256_sub_epi32(*Y, _mm256_set_m128i(_mm_set1_epi32((int)by1), _mm_set1_epi32((int)by0))));
    /* p per lane: words dx0 dx1 dx2 dx3 dy0 dy1 dy2 dy3 */
    *dx = _mm256_shuffle_epi8(p, C2_REP);
    *dy = _mm256_shuffle_epi8(p, _mm256_add_epi8(C2_REP, _mm256_set1_epi8(8)));
}

FXDI_INLINE void c2_step(const uint8_t *e, const uint8_t *src, size_t ss, const win_lims *wl,
                         uint8_t *d, __m256i fill, const unsigned u24, const unsigned F)
{
    __m256i X, Y, dx, dy, tt, tb, r;
    size_t o0, o1;
    c2_decode(e, u24, F, ss, &X, &Y, &o0, &o1, &dx, &dy);
    src_prefetch(src, ss, wl, o0, o1);
    if (win_fetch(src, ss, wl, o0, o1, dx, dy, &tt, &tb, F, 2, 0, dx)) {
        r = blend16(tt, tb, dx, dy, F);
    } else {
        const __m256i inv32 = _mm256_cmpeq_epi32(X, SET32(u24 ? 0xFFFFFFu : 0xFFFFu));
        /* the pixels' invalid masks and fraction bits, repeated per channel */
        const __m256i p = _mm256_packs_epi32(_mm256_and_si256(X, SET32(0x7FFF)), _mm256_and_si256(Y, SET32(0x7FFF)));
        const __m256i i16 = _mm256_packs_epi32(inv32, inv32);
        const __m256i rep = C2_REP;
        const __m256i inv = _mm256_shuffle_epi8(i16, rep);
        gather_cn(src, ss, gather_offsets(X, Y, inv32, ss, 2, F), &tt, &tb, 2);
        dx = _mm256_shuffle_epi8(p, rep);
        dy = _mm256_shuffle_epi8(p, _mm256_add_epi8(rep, _mm256_set1_epi8(8)));
        r = _mm256_blendv_epi8(blend16(tt, tb, dx, dy, F), fill, inv);
    }
    store_2x8(d, r, ORDER_NATURAL);
}

/* ---- Three and four channels: eight pixels a step ------------------------------------
 *
 * X, Y: eight 32-bit positions (Q.F) in pixel order (lane 0 pixels 0..3,
 * lane 1 4..7). They make two ymm of words, A (pixels 0 1 | 4 5) and B
 * (2 3 | 6 7), both in-lane picks of X's lanes, so that packing A's and
 * B's results gives the 32 bytes (RGBA) of the eight pixels in order. A
 * lane of A or B is a pair of pixels; its corner is the smaller of the
 * pair's positions, fraction bits cleared, computed for the four pairs at
 * once in 32-bit lanes (no 16-bit wrap to guard against). When every
 * pair's pixels lie within R of the corner in x (R as win_fetch's: 3 for
 * three channels, 2 for four), within 1 in y, every entry is valid and
 * every pair's three window rows lie inside the plane, both halves take
 * three-row windows at once; otherwise each half goes through win_fetch
 * (three or four rows) or the gathers, as the four-pixel code did. The
 * results of F = 8 are kept 128 below (blend16_any raw) and the bytes take
 * ^ 0x80 after a signed pack.
 *
 * F = 0 is the stored weights: X, Y are whole pixels (the fetch code works
 * unchanged with no fraction bits), and the arithmetic is c34_weights'.
 */
typedef struct c34_wts {
    __m256i wt, wb; /* per pixel, pixel order: w00 | w01 << 16, w10 | w11 << 16 (Q0.n) */
    __m256i rnd;    /* 2^(n-1) */
    __m128i nb;     /* n */
} c34_wts;

FXDI_INLINE __m256i c34_rep(const int half)
{
    /* words of pixel P repeated four times, pixels 0 1 (A) or 2 3 (B) of a
     * lane's four dx words */
    return half ? SET8x2(4, 5, 4, 5, 4, 5, 4, 5, 6, 7, 6, 7, 6, 7, 6, 7)
                : SET8x2(0, 1, 0, 1, 0, 1, 0, 1, 2, 3, 2, 3, 2, 3, 2, 3);
}

/*
 * Stored weights, one half: the bytes (c00, c01) of a lane's eight words
 * widened to 16-bit pairs, four words (one pixel) at a time, times that
 * pixel's weight pairs (pmaddwd: Q8.n, < 2^22), + 2^(n-1) >> n. The pixel
 * of a lane's first four words is dword 0 (A) or 2 (B) of that lane of the
 * weights, its second's dword 1 or 3.
 */
FXDI_INLINE __m256i c34_weights(__m256i tt, __m256i tb, const c34_wts *w, const int half)
{
    const __m256i z = _mm256_setzero_si256();
    const __m256i t0 = half ? _mm256_shuffle_epi32(w->wt, 0xAA) : _mm256_shuffle_epi32(w->wt, 0x00);
    const __m256i t1 = half ? _mm256_shuffle_epi32(w->wt, 0xFF) : _mm256_shuffle_epi32(w->wt, 0x55);
    const __m256i b0 = half ? _mm256_shuffle_epi32(w->wb, 0xAA) : _mm256_shuffle_epi32(w->wb, 0x00);
    const __m256i b1 = half ? _mm256_shuffle_epi32(w->wb, 0xFF) : _mm256_shuffle_epi32(w->wb, 0x55);
    __m256i lo = _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpacklo_epi8(tt, z), t0),
                                  _mm256_madd_epi16(_mm256_unpacklo_epi8(tb, z), b0));
    __m256i hi = _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpackhi_epi8(tt, z), t1),
                                  _mm256_madd_epi16(_mm256_unpackhi_epi8(tb, z), b1));
    lo = _mm256_srl_epi32(_mm256_add_epi32(lo, w->rnd), w->nb);
    hi = _mm256_srl_epi32(_mm256_add_epi32(hi, w->rnd), w->nb);
    return _mm256_packs_epi32(lo, hi);
}

/* A half's results (F = 8: raw). */
FXDI_INLINE __m256i c34_blend(__m256i tt, __m256i tb, __m256i dx, __m256i dy, const c34_wts *w,
                              const int half, const unsigned F)
{
    return F == 0u ? c34_weights(tt, tb, w, half) : blend16_any(tt, tb, dx, dy, F, 1);
}

/* 32 bytes of eight 4-byte pixels into d: RGBA as they are; three channels
 * drop each fourth byte and store 24 bytes. */
FXDI_INLINE void c34_store(uint8_t *d, __m256i p, const unsigned nch)
{
    if (nch == 4u) {
        _mm256_storeu_si256((__m256i *)(void *)d, p);
    } else {
        p = _mm256_shuffle_epi8(p, SET8x2(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1));
        p = _mm256_permutevar8x32_epi32(p, _mm256_setr_epi32(0, 1, 2, 4, 5, 6, 7, 7));
        _mm_storeu_si128((__m128i *)(void *)d, _mm256_castsi256_si128(p));
        _mm_storel_epi64((__m128i *)(void *)(d + 16), _mm256_extracti128_si256(p, 1));
    }
}

/* The results of A and B (F = 8: raw) to the bytes in pixel order. */
FXDI_INLINE __m256i c34_pack(__m256i ra, __m256i rb, const unsigned F)
{
    return F == 8u ? _mm256_xor_si256(_mm256_packs_epi16(ra, rb), _mm256_set1_epi8((char)0x80))
                   : _mm256_packus_epi16(ra, rb);
}

/* One half (A: half 0, B: 1) away from the fast path: windows of three or
 * four rows, else gathers; invalid words get fillw (mesh: none are). */
FXDI_INLINE __m256i c34_half(const uint8_t *src, size_t ss, const win_lims *wl, __m256i X, __m256i Y,
                             __m256i o, __m256i dxy, __m256i inv16, __m256i inv32, __m256i fillw,
                             const c34_wts *w, const int half, const unsigned nch, const unsigned F,
                             const int mesh)
{
    const __m256i rep = c34_rep(half), rep8 = _mm256_add_epi8(rep, _mm256_set1_epi8(8));
    const __m256i inv = _mm256_shuffle_epi8(inv16, rep);
    __m256i dx = _mm256_shuffle_epi8(dxy, rep), dy = _mm256_shuffle_epi8(dxy, rep8), tt, tb, r;
    /* (the lane index of an extract must be a constant for clang) */
    const size_t o0 = (uint32_t)(half ? _mm256_extract_epi32(o, 2) : _mm256_extract_epi32(o, 0));
    const size_t o1 = (uint32_t)(half ? _mm256_extract_epi32(o, 6) : _mm256_extract_epi32(o, 4));
    if (!win_fetch(src, ss, wl, o0, o1, dx, dy, &tt, &tb, F, nch, !mesh, inv)) {
        /* gather_cn reads the pixels of dwords 0 1 | 4 5 */
        const __m256i og = gather_offsets(X, Y, inv32, ss, nch, F);
        const __m256i f = _mm256_packs_epi32(_mm256_and_si256(X, SET32(0x7FFF)), _mm256_and_si256(Y, SET32(0x7FFF)));
        gather_cn(src, ss, half ? _mm256_shuffle_epi32(og, 0xEE) : og, &tt, &tb, nch);
        dx = _mm256_shuffle_epi8(f, rep);
        dy = _mm256_shuffle_epi8(f, rep8);
    }
    r = c34_blend(tt, tb, dx, dy, w, half, F);
    return mesh ? r : _mm256_blendv_epi8(r, fillw, inv);
}

/* Eight pixels from X, Y into d; inv32: the invalid entries' dwords (mesh:
 * none). fillb: the fill's bytes as eight 4-byte pixels; fillw: its words
 * as the blend leaves them (F = 8: minus 128); w: the weights (F = 0). */
FXDI_INLINE void c34_run(__m256i X, __m256i Y, __m256i inv32, const c34_wts *w, const uint8_t *src,
                         size_t ss, const win_lims *wl, uint8_t *d, __m256i fillb, __m256i fillw,
                         const unsigned nch, const unsigned F, const int mesh)
{
    const unsigned R = nch == 3u ? 3u : 2u;
    const __m256i keep = SET32(0xFFFFFFu << F & 0xFFFFFFu);
    const __m256i cx = _mm256_and_si256(_mm256_min_epu32(X, _mm256_shuffle_epi32(X, 0xB1)), keep);
    const __m256i cy = _mm256_and_si256(_mm256_min_epu32(Y, _mm256_shuffle_epi32(Y, 0xB1)), keep);
    const __m256i rx = _mm256_sub_epi32(X, cx), ry = _mm256_sub_epi32(Y, cy);
    /* the pairs' window offsets (dwords 0 2 4 6; an invalid pair's is
     * garbage, never used) */
    const __m256i o = gather_offsets(cx, cy, _mm256_setzero_si256(), ss, nch, F);
    /* words rx0..rx3 ry0..ry3 | rx4..rx7 ry4..ry7, saturated (rx, ry >= 0);
     * the windows' limits x0 - bx <= R, y0 - by <= 1 in one test */
    const __m256i dxy = _mm256_packs_epi32(rx, ry);
    const long long lx = (long long)((((R + 1u) << F) - 1u) * 0x0001000100010001ull);
    const long long ly = (long long)(((2u << F) - 1u) * 0x0001000100010001ull);
    const size_t a0 = (uint32_t)_mm256_cvtsi256_si32(o);
    __m256i bad = _mm256_or_si256(_mm256_subs_epu16(dxy, _mm256_setr_epi64x(lx, ly, lx, ly)),
                                  _mm256_cmpgt_epi32(o, SET32((uint32_t)wl->lim3 - 1u)));
    if (!mesh)
        bad = _mm256_or_si256(bad, inv32);
    /* one prefetch a step (src_prefetch's row): in a dewarp a step's
     * pixels span less than a cache line of the source, so the steps'
     * first pairs reach every line */
    if (a0 + ss < wl->lim4)
        _mm_prefetch((const char *)(src + a0 + 4u * ss), _MM_HINT_T0);
    if (__builtin_expect(_mm256_testz_si256(bad, bad), 1)) {
        const __m256i ra = c34_rep(0), rb = c34_rep(1), e8 = _mm256_set1_epi8(8);
        const size_t a1 = (uint32_t)_mm256_extract_epi32(o, 4);
        const size_t b0 = (uint32_t)_mm256_extract_epi32(o, 2), b1 = (uint32_t)_mm256_extract_epi32(o, 6);
        const __m256i dxa = _mm256_shuffle_epi8(dxy, ra), dya = _mm256_shuffle_epi8(dxy, _mm256_add_epi8(ra, e8));
        const __m256i dxb = _mm256_shuffle_epi8(dxy, rb), dyb = _mm256_shuffle_epi8(dxy, _mm256_add_epi8(rb, e8));
        __m256i tta, tba, ttb, tbb;
        win_load(src, ss, a0, a1, dxa, dya, &tta, &tba, F, nch, 0);
        win_load(src, ss, b0, b1, dxb, dyb, &ttb, &tbb, F, nch, 0);
        c34_store(d, c34_pack(c34_blend(tta, tba, dxa, dya, w, 0, F), c34_blend(ttb, tbb, dxb, dyb, w, 1, F), F),
                  nch);
    } else {
        const __m256i inv16 = _mm256_packs_epi32(inv32, inv32);
        if (!mesh && _mm256_movemask_epi8(inv32) == -1) {
            c34_store(d, fillb, nch);
            return;
        }
        c34_store(d,
                  c34_pack(c34_half(src, ss, wl, X, Y, o, dxy, inv16, inv32, fillw, w, 0, nch, F, mesh),
                           c34_half(src, ss, wl, X, Y, o, dxy, inv16, inv32, fillw, w, 1, nch, F, mesh), F),
                  nch);
    }
}

/* The fill as c34_run takes it. */
FXDI_INLINE void c34_fill(const uint8_t *fv, const unsigned nch, const unsigned F, __m256i *fb, __m256i *fw)
{
    const uint32_t a = nch == 4u ? fv[3] : 0u;
    const int k = F == 8u ? 128 : 0;
    *fb = SET32((uint32_t)fv[0] | (uint32_t)fv[1] << 8 | (uint32_t)fv[2] << 16 | a << 24);
    *fw = _mm256_set1_epi64x((long long)((uint64_t)(uint16_t)(fv[0] - k) | (uint64_t)(uint16_t)(fv[1] - k) << 16 |
                                         (uint64_t)(uint16_t)(fv[2] - k) << 32 |
                                         (uint64_t)(uint16_t)((int)a - k) << 48));
}

/* Eight stored-weights entries (96 bytes, three loads): field f of entry j
 * is dword 3j + f, in load (3j + f) / 8 at (3j + f) mod 8; the slots mod 8
 * of one field are distinct, so two blends gather each field and vpermd
 * puts it in pixel order. */
FXDI_INLINE void wts_decode8(const uint8_t *e, __m256i *X, __m256i *Y, c34_wts *w)
{
    const __m256i l0 = LOADU(e), l1 = LOADU(e + 32), l2 = LOADU(e + 64);
    const __m256i xy = _mm256_permutevar8x32_epi32(
        _mm256_blend_epi32(_mm256_blend_epi32(l0, l1, 0x92), l2, 0x24), _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
    w->wt = _mm256_permutevar8x32_epi32(_mm256_blend_epi32(_mm256_blend_epi32(l0, l1, 0x24), l2, 0x49),
                                        _mm256_setr_epi32(1, 4, 7, 2, 5, 0, 3, 6));
    w->wb = _mm256_permutevar8x32_epi32(_mm256_blend_epi32(_mm256_blend_epi32(l0, l1, 0x49), l2, 0x92),
                                        _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
    *X = _mm256_and_si256(xy, SET32(0xFFFF));
    *Y = _mm256_srli_epi32(xy, 16);
}

/* A row: u16 or u24 coordinates at F, or stored weights (kind 2, F = 0,
 * nb their bits). */
FXDI_INLINE void c34_loop(const uint8_t *e, uint32_t n, const uint8_t *src, size_t ss, uint32_t sw,
                          uint32_t sh, uint8_t *d, const uint8_t *fillv, const unsigned kind,
                          const unsigned nch, const unsigned F, unsigned nb)
{
    const win_lims wl = win_limits(ss, sw, sh, nch);
    const unsigned es = kind == 0u ? 4u : kind == 1u ? 6u : 12u;
    const __m256i all = SET32(kind == 1u ? 0xFFFFFFu : 0xFFFFu);
    __m256i fb, fw;
    c34_wts w;
    uint32_t i;
    c34_fill(fillv, nch, F, &fb, &fw);
    w.wt = w.wb = _mm256_setzero_si256();
    w.rnd = SET32(kind == 2u ? 1u << (nb - 1u) : 0u);
    w.nb = _mm_cvtsi32_si128((int)nb);
    for (i = 0; i < n; i += 8, e += 8 * es, d += 8 * nch) {
        __m256i X, Y;
        _mm_prefetch((const char *)(e + PF_DIST), PF_HINT);
        if (kind == 2u) {
            _mm_prefetch((const char *)(e + PF_DIST + 64), PF_HINT);
            wts_decode8(e, &X, &Y, &w);
        } else {
            decode8(e, kind, &X, &Y);
        }
        c34_run(X, Y, _mm256_cmpeq_epi32(X, all), &w, src, ss, &wl, d, fb, fw, nch, F, 0);
    }
}

/* ---- Row loops and kernels ------------------------------------------------------------ */

FXDI_INLINE void c1_loop(const uint8_t *e, uint32_t n, const uint8_t *src, size_t ss, uint32_t sw,
                         uint32_t sh, uint8_t *d, uint8_t fillv, const unsigned u24, const unsigned F,
                         const int wrap)
{
    const win_lims wl = win_limits(ss, sw, sh, 1);
    const __m256i fill = SET16(fillv);
    const size_t es = u24 ? 6u : 4u;
    uint32_t i;
    for (i = 0; i < n; i += 16, e += 16 * es, d += 16) {
        _mm_prefetch((const char *)(e + PF_DIST), PF_HINT);
        if (u24)
            c1_u24_16(e, src, ss, &wl, d, fill, F);
        else
            c1_u16_16(e, src, ss, &wl, d, fill, F, wrap);
    }
}

FXDI_INLINE void c2_loop(const uint8_t *e, uint32_t n, const uint8_t *src, size_t ss, uint32_t sw,
                         uint32_t sh, uint8_t *d, const uint8_t *fillv, const unsigned u24,
                         const unsigned F)
{
    const win_lims wl = win_limits(ss, sw, sh, 2);
    const unsigned es = u24 ? 6u : 4u;
    const __m256i fill = SET32((uint32_t)fillv[0] | (uint32_t)fillv[1] << 16);
    uint32_t i;
    for (i = 0; i < n; i += 8, e += 8 * es, d += 16) {
        _mm_prefetch((const char *)(e + PF_DIST), PF_HINT);
        c2_step(e, src, ss, &wl, d, fill, u24, F);
    }
}

#define DISPATCH_F(call_5, call_6, call_7, call_8) \
    switch (bits) {                                \
    case 5: call_5; break;                         \
    case 6: call_6; break;                         \
    case 7: call_7; break;                         \
    default: call_8; break;                        \
    }

/* u16 sources near the format's limit need the wrap test (c1_u16_16) */
#define C1_WRAP(F) (sw + 13u > 1u << (16 - F))
#define C1_LOOP(u24, F)                                                                 \
    do {                                                                                \
        if (!u24 && C1_WRAP(F))                                                         \
            c1_loop(e, n, src, ss, sw, sh, d, fill[0], u24, F, 1);                      \
        else                                                                            \
            c1_loop(e, n, src, ss, sw, sh, d, fill[0], u24, F, 0);                      \
    } while (0)
#define C1_KERNEL(name, u24)                                                            \
    FXDI_ROW_KERNEL(name)                                                               \
    {                                                                                   \
        DISPATCH_F(C1_LOOP(u24, 5), C1_LOOP(u24, 6), C1_LOOP(u24, 7), C1_LOOP(u24, 8))  \
    }

#define C2_KERNEL(name, u24)                                                            \
    FXDI_ROW_KERNEL(name)                                                               \
    {                                                                                   \
        DISPATCH_F(c2_loop(e, n, src, ss, sw, sh, d, fill, u24, 5),                     \
                   c2_loop(e, n, src, ss, sw, sh, d, fill, u24, 6),                     \
                   c2_loop(e, n, src, ss, sw, sh, d, fill, u24, 7),                     \
                   c2_loop(e, n, src, ss, sw, sh, d, fill, u24, 8))                     \
    }
#define C34_KERNEL(name, u24, nch)                                                      \
    FXDI_ROW_KERNEL(name)                                                               \
    {                                                                                   \
        DISPATCH_F(c34_loop(e, n, src, ss, sw, sh, d, fill, u24, nch, 5, 0),            \
                   c34_loop(e, n, src, ss, sw, sh, d, fill, u24, nch, 6, 0),            \
                   c34_loop(e, n, src, ss, sw, sh, d, fill, u24, nch, 7, 0),            \
                   c34_loop(e, n, src, ss, sw, sh, d, fill, u24, nch, 8, 0))            \
    }
#define C34_WEIGHTS_KERNEL(name, nch)                                                   \
    FXDI_ROW_KERNEL(name)                                                               \
    {                                                                                   \
        c34_loop(e, n, src, ss, sw, sh, d, fill, 2, nch, 0, bits);                      \
    }

C1_KERNEL(fxdi_remap_row_coord_u16_c1_avx2, 0)
C1_KERNEL(fxdi_remap_row_coord_u24_c1_avx2, 1)
C2_KERNEL(fxdi_remap_row_coord_u16_c2_avx2, 0)
C2_KERNEL(fxdi_remap_row_coord_u24_c2_avx2, 1)
C34_KERNEL(fxdi_remap_row_coord_u16_c3_avx2, 0, 3)
C34_KERNEL(fxdi_remap_row_coord_u24_c3_avx2, 1, 3)
C34_KERNEL(fxdi_remap_row_coord_u16_c4_avx2, 0, 4)
C34_KERNEL(fxdi_remap_row_coord_u24_c4_avx2, 1, 4)
C34_WEIGHTS_KERNEL(fxdi_remap_row_weights_c3_avx2, 3)
C34_WEIGHTS_KERNEL(fxdi_remap_row_weights_c4_avx2, 4)

/* The stored weights of one and two channels run the SSE2 kernels: AVX2
 * adds nothing to their scalar fetch (12 bytes of map per pixel; the
 * gathers are slower). Three and four share c34_run's windows. */
const fxdi_kernel_set fxdi_kernels_avx2 = {
    "avx2",
    {{fxdi_remap_row_coord_u16_c1_avx2, fxdi_remap_row_coord_u16_c2_avx2,
      fxdi_remap_row_coord_u16_c3_avx2, fxdi_remap_row_coord_u16_c4_avx2},
     {fxdi_remap_row_coord_u24_c1_avx2, fxdi_remap_row_coord_u24_c2_avx2,
      fxdi_remap_row_coord_u24_c3_avx2, fxdi_remap_row_coord_u24_c4_avx2},
     {fxdi_remap_row_weights_c1_sse2, fxdi_remap_row_weights_c2_sse2,
      fxdi_remap_row_weights_c3_avx2, fxdi_remap_row_weights_c4_avx2}},
    {{16, 8, 8, 8}, {16, 8, 8, 8}, {8, 4, 8, 8}},
};


/* ---- Mesh maps: the fused kernels ---------------------------------------------------
 * remap_internal.h ("Mesh row kernels"): positions generated in registers
 * from the row's column stage and sampled at once, no entries in memory.
 * A vector's lanes are pixels x + KL (KL: the lanes' pixel offsets in the
 * step, x a multiple of the step). Each group of four lanes lies in one
 * cell (4 | S); lane L is in cell (x >> s) + (KL >> s) at a = (x & (S-1))
 * + (KL & (S-1)) (one of the terms is 0), so with k = (x >> s) - i0
 *   pos = clamp((b[k + (KL >> s)] + a d[k + (KL >> s)]) >>a h, 0, max)
 * with b, d picked per lane by vpermd (a broadcast when S covers the
 * step), the product in vpmulld (modulo 2^32, as the scalar stepping),
 * the arithmetic shift and the clamp in signed 32-bit lanes. Then the
 * dense kernels' fetch (windows, else gathers) and arithmetic; corners
 * from the vector positions. Steps: 16 pixels (one channel), 8 (two), 4
 * (three, four). mesh_cols_avx2: the column stage, eight columns a vector.
 */

/* The lanes' cell offsets and in-cell offsets for pixel offsets kl. */
typedef struct mesh_lanes {
    __m256i idx, ka;
} mesh_lanes;

static mesh_lanes mesh_lanes_of(__m256i kl, unsigned s)
{
    mesh_lanes l;
    l.idx = _mm256_srli_epi32(kl, (int)s);
    l.ka = _mm256_and_si256(kl, SET32((1u << s) - 1u));
    return l;
}

/* Eight positions of one axis: b, d at cell k, lanes' a = a0 + ka. */
FXDI_INLINE __m256i mesh_pos(const uint32_t *b, const uint32_t *dd, uint32_t k, __m256i a0,
                             const mesh_lanes *l, __m128i h, __m256i maxv)
{
    const __m256i B = _mm256_permutevar8x32_epi32(LOADU(b + k), l->idx);
    const __m256i D = _mm256_permutevar8x32_epi32(LOADU(dd + k), l->idx);
    __m256i p = _mm256_add_epi32(B, _mm256_mullo_epi32(_mm256_add_epi32(a0, l->ka), D));
    p = _mm256_sra_epi32(p, h); /* q - O, signed */
    return _mm256_min_epi32(_mm256_max_epi32(p, _mm256_setzero_si256()), maxv);
}

/* The same in one cell (S covers the step): the lanes' a are a0 + kl, one
 * b + a0 d broadcast (scalar, modulo 2^32) plus kl d (vpmulld); *pb gets
 * the lanes four pixels further (kl + 4) when pb is not NULL. */
FXDI_INLINE __m256i mesh_pos_bc(const uint32_t *b, const uint32_t *dd, uint32_t k, uint32_t a0,
                                __m256i kl, __m128i h, __m256i maxv, __m256i *pb)
{
    const __m256i D = SET32(dd[k]), z = _mm256_setzero_si256();
    const __m256i p = _mm256_add_epi32(SET32(b[k] + a0 * dd[k]), _mm256_mullo_epi32(kl, D));
    if (pb != NULL)
        *pb = _mm256_min_epi32(
            _mm256_max_epi32(_mm256_sra_epi32(_mm256_add_epi32(p, _mm256_slli_epi32(D, 2)), h), z), maxv);
    return _mm256_min_epi32(_mm256_max_epi32(_mm256_sra_epi32(p, h), z), maxv);
}

/* The positions of the sixteen pixels at x, and their corners. */
FXDI_INLINE void mesh_c1_gen(const fxdi_mesh_cols *c, uint32_t x, const mesh_lanes *la, const mesh_lanes *lb,
                             __m256i kla, __m128i h, __m256i xmax, __m256i ymax, size_t ss, c1_block *k,
                             const unsigned F, const int bc)
{
    const uint32_t i = (x >> c->s) - c->i0, a = x & ((1u << c->s) - 1u);
    if (bc) {
        k->Xa = mesh_pos_bc(c->bx, c->dx, i, a, kla, h, xmax, &k->Xb);
        k->Ya = mesh_pos_bc(c->by, c->dy, i, a, kla, h, ymax, &k->Yb);
    } else {
        const __m256i a0 = SET32(a);
        k->Xa = mesh_pos(c->bx, c->dx, i, a0, la, h, xmax);
        k->Ya = mesh_pos(c->by, c->dy, i, a0, la, h, ymax);
        k->Xb = mesh_pos(c->bx, c->dx, i, a0, lb, h, xmax);
        k->Yb = mesh_pos(c->by, c->dy, i, a0, lb, h, ymax);
    }
    c1_prep(k, ss, F, 1);
}

/* One step: positions, corners, fetch. (No software pipelining of the
 * next step's positions: the steps are throughput-bound, not
 * latency-bound; docs/simd.md lists the variants measured.) */
FXDI_INLINE void mesh_c1_loop(const fxdi_mesh_cols *c, uint32_t x, uint32_t n, const uint8_t *src,
                              size_t ss, uint32_t sw, uint32_t sh, uint8_t *d, const unsigned F,
                              const int bc)
{
    const win_lims wl = win_limits(ss, sw, sh, 1);
    const __m256i kla = _mm256_setr_epi32(0, 1, 2, 3, 8, 9, 10, 11);
    const mesh_lanes la = mesh_lanes_of(kla, c->s);
    const mesh_lanes lb = mesh_lanes_of(_mm256_setr_epi32(4, 5, 6, 7, 12, 13, 14, 15), c->s);
    const __m128i h = _mm_cvtsi32_si128((int)c->h);
    const __m256i xmax = SET32(c->xmax), ymax = SET32(c->ymax);
    const uint32_t end = x + n;
    c1_block k;
    for (; x < end; x += 16, d += 16) {
        mesh_c1_gen(c, x, &la, &lb, kla, h, xmax, ymax, ss, &k, F, bc);
        c1_run(&k, src, ss, &wl, d, _mm256_setzero_si256(), F, 1);
    }
}

/* One or two channels, the step inside one cell (S >= 16, S >= 8): a plan
 * of the stretch first, eight steps a vector (lane j: step j, from the
 * cells' b and d: b + a d at the step's first pixel), then a lean loop over
 * it. Per step the plan has d, the lanes' corners, from the ends of each
 * lane of P pixels (P = 8 for one channel, 4 for two: pixels 0, P - 1 and
 * P, 2P - 1; the positions are linear in a cell, so the ends bound the
 * lane), their offsets, whether the plan's path takes the step (no
 * position needs the clamp: the ends' b + a d, unsigned, at most
 * min(2^31 - 1, (max << h) + 2^h - 1) on both axes; the x ends less than R
 * pixels apart (R as win_fetch's; a little stricter than its test, which
 * the general code still applies); the whole-pixel y span <= 1 for three
 * window rows, 2 for four; the rows inside the plane), and the lanes'
 * bases with the corner taken off before the shift,
 * q_L = b + L P d - (c_L << (F + h)) modulo 2^32 (the corner is a multiple
 * of 2^h there), so (q_L + t d) >> h is the window's relative coordinate of
 * the lane's pixel t. The loop (mesh_plan_loop) then does
 * positions (no clamp, a logical shift: b + a d has its top bit clear),
 * windows, blend and store; the steps it does not take go through the
 * general code (mesh_c1_gen and c1_run, mesh_cn_gen and mesh_cn_run); the
 * plan's gain is in docs/simd.md. With a step a cell (s = 4,
 * s = 3) h is a constant: min(2s, 15 - F) is 8 (7 for F = 8) and 6. */
#define PLAN_STEPS (FXDI_MESH_STRETCH / 8u) /* steps of 8 pixels or more */

typedef struct mesh_plan {
    uint32_t qx0[PLAN_STEPS + 8], qx1[PLAN_STEPS + 8], qy0[PLAN_STEPS + 8], qy1[PLAN_STEPS + 8];
    uint32_t o0[PLAN_STEPS + 8], o1[PLAN_STEPS + 8], dx[PLAN_STEPS + 8], dy[PLAN_STEPS + 8];
    uint8_t fit[PLAN_STEPS / 8 + 1], fit3[PLAN_STEPS / 8 + 1];
} mesh_plan;

/* The plan of `steps` steps from pixel x (a multiple of the step, 16 or 8
 * pixels: nch 1 or 2); one_cell: s is the step's bits, so step j is cell
 * j from x's and a = 0. */
FXDI_INLINE void mesh_plan_make(const fxdi_mesh_cols *c, uint32_t x, uint32_t steps, size_t ss,
                                const win_lims *wl, mesh_plan *pl, const unsigned F, const unsigned nch,
                                const int one_cell)
{
    /* lanes of P = 8 pixels (one channel) or 4 (two); R as win_fetch's */
    const unsigned lb = nch == 1u ? 3u : 2u, sb = nch == 1u ? 4u : 3u, s = c->s, h = c->h;
    const __m128i fh = _mm_cvtsi32_si128((int)(F + h));
    const __m128i sv = _mm_cvtsi32_si128((int)s);
    const __m256i ssv = SET32((uint32_t)ss), l3 = SET32((uint32_t)wl->lim3), l4 = SET32((uint32_t)wl->lim4);
    const __m256i r1 = SET32(1), r2 = SET32(2);
    /* R << (F + h): a lane whose ends differ by this much or more is refused */
    const __m256i rxl = SET32((nch == 1u ? 14u : 6u) << (F + h));
    const __m256i keep = SET32(~((1u << (F + h)) - 1u));
    const uint64_t tx = ((uint64_t)c->xmax << h) + (1u << h) - 1u, ty = ((uint64_t)c->ymax << h) + (1u << h) - 1u;
    const __m256i limx = SET32(tx < 0x7FFFFFFFu ? (uint32_t)tx : 0x7FFFFFFFu);
    const __m256i limy = SET32(ty < 0x7FFFFFFFu ? (uint32_t)ty : 0x7FFFFFFFu);
    const __m256i qstep = _mm256_slli_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), (int)sb);
    uint32_t j;
    for (j = 0; j < steps; j += 8) {
        const uint32_t xj = x + (j << sb), kf = (xj >> s) - c->i0;
        __m256i bx = LOADU(c->bx + kf), dx = LOADU(c->dx + kf);
        __m256i by = LOADU(c->by + kf), dy = LOADU(c->dy + kf);
        if (!one_cell) { /* steps j .. j + 7 lie in cells kf .. kf + 4 */
            const __m256i xs = _mm256_add_epi32(SET32(xj), qstep);
            const __m256i idx = _mm256_sub_epi32(_mm256_srl_epi32(xs, sv), SET32(xj >> s));
            const __m256i av = _mm256_and_si256(xs, SET32((1u << s) - 1u));
            dx = _mm256_permutevar8x32_epi32(dx, idx);
            dy = _mm256_permutevar8x32_epi32(dy, idx);
            bx = _mm256_add_epi32(_mm256_permutevar8x32_epi32(bx, idx), _mm256_mullo_epi32(av, dx));
            by = _mm256_add_epi32(_mm256_permutevar8x32_epi32(by, idx), _mm256_mullo_epi32(av, dy));
        }
        {
            const __m256i bx8 = _mm256_add_epi32(bx, _mm256_slli_epi32(dx, (int)lb)); /* b + P d */
            const __m256i by8 = _mm256_add_epi32(by, _mm256_slli_epi32(dy, (int)lb));
            const __m256i dx7 = _mm256_sub_epi32(_mm256_slli_epi32(dx, (int)lb), dx);   /* (P - 1) d */
            const __m256i dy7 = _mm256_sub_epi32(_mm256_slli_epi32(dy, (int)lb), dy);
            const __m256i ex = _mm256_add_epi32(bx, dx7), fx = _mm256_add_epi32(bx8, dx7);
            const __m256i ey = _mm256_add_epi32(by, dy7), fy = _mm256_add_epi32(by8, dy7);
            /* each lane's smaller and larger end, before the shift (the
             * shifts are monotonic) */
            const __m256i nx0 = _mm256_min_epu32(bx, ex), mx0 = _mm256_max_epu32(bx, ex);
            const __m256i nx1 = _mm256_min_epu32(bx8, fx), mx1 = _mm256_max_epu32(bx8, fx);
            const __m256i ny0 = _mm256_min_epu32(by, ey), my0 = _mm256_max_epu32(by, ey);
            const __m256i ny1 = _mm256_min_epu32(by8, fy), my1 = _mm256_max_epu32(by8, fy);
            /* no clamp needed on either axis: the larger ends within the limits */
            const __m256i mx = _mm256_max_epu32(mx0, mx1), my = _mm256_max_epu32(my0, my1);
            const __m256i inr = _mm256_and_si256(_mm256_cmpeq_epi32(_mm256_min_epu32(mx, limx), mx),
                                                 _mm256_cmpeq_epi32(_mm256_min_epu32(my, limy), my));
            /* corners, whole pixels: the smaller end >> (h + F) */
            const __m256i cx0 = _mm256_srl_epi32(nx0, fh), cx1 = _mm256_srl_epi32(nx1, fh);
            const __m256i cy0 = _mm256_srl_epi32(ny0, fh), cy1 = _mm256_srl_epi32(ny1, fh);
            /* x: the lane spans under R pixels (then its whole pixels
             * differ by at most R; a wider lane takes the general code,
             * which may still use the windows); y exactly */
            const __m256i sx = _mm256_max_epu32(_mm256_sub_epi32(mx0, nx0), _mm256_sub_epi32(mx1, nx1));
            const __m256i sy = _mm256_max_epi32(_mm256_sub_epi32(_mm256_srl_epi32(my0, fh), cy0),
                                                _mm256_sub_epi32(_mm256_srl_epi32(my1, fh), cy1));
            const __m256i o0 = _mm256_add_epi32(_mm256_mullo_epi32(cy0, ssv), _mm256_slli_epi32(cx0, (int)nch - 1));
            const __m256i o1 = _mm256_add_epi32(_mm256_mullo_epi32(cy1, ssv), _mm256_slli_epi32(cx1, (int)nch - 1));
            const __m256i omax = _mm256_max_epi32(o0, o1); /* offsets < 2^31 when inr */
            const __m256i far = _mm256_or_si256(_mm256_cmpeq_epi32(_mm256_max_epu32(sx, rxl), sx),
                                                _mm256_cmpgt_epi32(sy, r2));
            const __m256i in4 = _mm256_and_si256(inr, _mm256_andnot_si256(far, _mm256_cmpgt_epi32(l4, omax)));
            const __m256i in3 = _mm256_andnot_si256(_mm256_cmpgt_epi32(sy, r1), _mm256_cmpgt_epi32(l3, omax));
            /* q_L = b_L - (c_L << (F + h)): the smaller end with its low F + h bits cleared */
            _mm256_storeu_si256((__m256i *)(void *)(pl->qx0 + j), _mm256_sub_epi32(bx, _mm256_and_si256(nx0, keep)));
            _mm256_storeu_si256((__m256i *)(void *)(pl->qx1 + j), _mm256_sub_epi32(bx8, _mm256_and_si256(nx1, keep)));
            _mm256_storeu_si256((__m256i *)(void *)(pl->qy0 + j), _mm256_sub_epi32(by, _mm256_and_si256(ny0, keep)));
            _mm256_storeu_si256((__m256i *)(void *)(pl->qy1 + j), _mm256_sub_epi32(by8, _mm256_and_si256(ny1, keep)));
            _mm256_storeu_si256((__m256i *)(void *)(pl->o0 + j), o0);
            _mm256_storeu_si256((__m256i *)(void *)(pl->o1 + j), o1);
            _mm256_storeu_si256((__m256i *)(void *)(pl->dx + j), dx);
            _mm256_storeu_si256((__m256i *)(void *)(pl->dy + j), dy);
            pl->fit[j / 8u] = (uint8_t)_mm256_movemask_ps(_mm256_castsi256_ps(in4));
            pl->fit3[j / 8u] = (uint8_t)_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_and_si256(in4, in3)));
        }
    }
}

/* Bit j of a plan's step mask. */
static inline unsigned plan_bit(const uint8_t *m, uint32_t j)
{
    return ((unsigned)m[j / 8u] >> (j & 7u)) & 1u;
}

/* Step j of a plan: d of both axes (ddx, ddy) broadcast, and the lanes'
 * bases plus t d for t = 0..3 in each lane (before the shift). */
FXDI_INLINE void plan_pos(const mesh_plan *pl, uint32_t j, uint32_t ddx, uint32_t ddy, __m256i *ax,
                          __m256i *ay, __m256i *DX, __m256i *DY)
{
    const __m256i k03 = _mm256_setr_epi32(0, 1, 2, 3, 0, 1, 2, 3);
    const __m256i qx = _mm256_set_m128i(_mm_set1_epi32((int)pl->qx1[j]), _mm_set1_epi32((int)pl->qx0[j]));
    const __m256i qy = _mm256_set_m128i(_mm_set1_epi32((int)pl->qy1[j]), _mm_set1_epi32((int)pl->qy0[j]));
    *DX = SET32(ddx);
    *DY = SET32(ddy);
    *ax = _mm256_add_epi32(qx, _mm256_mullo_epi32(k03, *DX));
    *ay = _mm256_add_epi32(qy, _mm256_mullo_epi32(k03, *DY));
}

/* Step j of a plan from the words' relative coordinates rx, ry: the
 * prefetch, the windows the plan chose, the blend and the store. */
FXDI_INLINE void plan_sample(const mesh_plan *pl, uint32_t j, const uint8_t *src, size_t ss,
                             const win_lims *wl, __m256i rx, __m256i ry, uint8_t *d, const unsigned F,
                             const unsigned nch)
{
    __m256i tt, tb;
    src_prefetch(src, ss, wl, pl->o0[j], pl->o1[j]);
    win_load(src, ss, pl->o0[j], pl->o1[j], rx, ry, &tt, &tb, F, nch, !plan_bit(pl->fit3, j));
    if (F == 8u) { /* the + 128 on the bytes, with a constant the blend has anyway */
        const __m256i p = _mm256_xor_si256(_mm256_shuffle_epi8(blend16_any(tt, tb, rx, ry, F, 1), ORDER_NATURAL),
                                           _mm256_set1_epi8((char)0x80));
        _mm_storel_epi64((__m128i *)(void *)d, _mm256_castsi256_si128(p));
        _mm_storel_epi64((__m128i *)(void *)(d + 8), _mm256_extracti128_si256(p, 1));
    } else {
        store_2x8(d, blend16(tt, tb, rx, ry, F), ORDER_NATURAL);
    }
}

/* Eight pixels of two channels from X, Y (pixel order).
 * mesh_cn_prep: corners, their offsets, the words' relative coordinates;
 * mesh_cn_run: windows, else gathers. */
typedef struct cn_block {
    __m256i X, Y, dx, dy;
    size_t o0, o1;
} cn_block;

FXDI_INLINE void mesh_cn_prep(cn_block *k, size_t ss, const unsigned F)
{
    const uint32_t keep = 0xFFFFFFu << F & 0xFFFFFFu;
    /* each lane's last pixel */
    const __m256i lx = _mm256_shuffle_epi32(k->X, 0xFF), ly = _mm256_shuffle_epi32(k->Y, 0xFF);
    const __m256i rep = C2_REP;
    const __m256i cbx = _mm256_and_si256(
        _mm256_min_epu32(_mm256_shuffle_epi32(k->X, 0x00), lx), SET32(keep));
    const __m256i cby = _mm256_and_si256(
        _mm256_min_epu32(_mm256_shuffle_epi32(k->Y, 0x00), ly), SET32(keep));
    const __m256i o = gather_offsets(cbx, cby, _mm256_setzero_si256(), ss, 2, F);
    /* (dx, dy) saturated to int16, words dx0..dx3 dy0..dy3 a lane, then
     * each pixel's repeated for its channels */
    const __m256i p = _mm256_packs_epi32(_mm256_sub_epi32(k->X, cbx), _mm256_sub_epi32(k->Y, cby));
    k->o0 = (uint32_t)_mm256_cvtsi256_si32(o);
    k->o1 = (uint32_t)_mm256_extract_epi32(o, 4);
    k->dx = _mm256_shuffle_epi8(p, rep);
    k->dy = _mm256_shuffle_epi8(p, _mm256_add_epi8(rep, _mm256_set1_epi8(8)));
}

FXDI_INLINE void mesh_cn_run(const cn_block *k, const uint8_t *src, size_t ss, const win_lims *wl, uint8_t *d,
                             const unsigned F)
{
    __m256i tt, tb, dx = k->dx, dy = k->dy;
    if (!win_fetch(src, ss, wl, k->o0, k->o1, dx, dy, &tt, &tb, F, 2, 0, dx)) {
        const __m256i f = _mm256_packs_epi32(_mm256_and_si256(k->X, SET32(0x7FFF)),
                                             _mm256_and_si256(k->Y, SET32(0x7FFF)));
        gather_cn(src, ss, gather_offsets(k->X, k->Y, _mm256_setzero_si256(), ss, 2, F), &tt, &tb, 2);
        dx = _mm256_shuffle_epi8(f, C2_REP);
        dy = _mm256_shuffle_epi8(f, _mm256_add_epi8(C2_REP, _mm256_set1_epi8(8)));
    }
    store_2x8(d, blend16(tt, tb, dx, dy, F), ORDER_NATURAL);
}

/* The positions of the eight pixels at x (lanes kl: 0..7). */
FXDI_INLINE void mesh_xy(const fxdi_mesh_cols *c, uint32_t x, const mesh_lanes *l, __m256i kl, __m128i h,
                         __m256i xmax, __m256i ymax, __m256i *X, __m256i *Y, const int bc)
{
    const uint32_t i = (x >> c->s) - c->i0, a = x & ((1u << c->s) - 1u);
    if (bc) {
        *X = mesh_pos_bc(c->bx, c->dx, i, a, kl, h, xmax, NULL);
        *Y = mesh_pos_bc(c->by, c->dy, i, a, kl, h, ymax, NULL);
    } else {
        const __m256i a0 = SET32(a);
        *X = mesh_pos(c->bx, c->dx, i, a0, l, h, xmax);
        *Y = mesh_pos(c->by, c->dy, i, a0, l, h, ymax);
    }
}

/* The same and their corners (two channels). */
FXDI_INLINE void mesh_cn_gen(const fxdi_mesh_cols *c, uint32_t x, const mesh_lanes *l, __m256i kl, __m128i h,
                             __m256i xmax, __m256i ymax, size_t ss, cn_block *k, const unsigned F, const int bc)
{
    mesh_xy(c, x, l, kl, h, xmax, ymax, &k->X, &k->Y, bc);
    mesh_cn_prep(k, ss, F);
}

/* Eight pixels a step, as mesh_c1_loop: two channels through mesh_cn_run,
 * three and four through c34_run. */
FXDI_INLINE void mesh_cn_loop(const fxdi_mesh_cols *c, uint32_t x, uint32_t n, const uint8_t *src,
                              size_t ss, uint32_t sw, uint32_t sh, uint8_t *d, const unsigned nch,
                              const unsigned F, const int bc)
{
    const win_lims wl = win_limits(ss, sw, sh, nch);
    const __m256i kl = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), z = _mm256_setzero_si256();
    const mesh_lanes l = mesh_lanes_of(kl, c->s);
    const __m128i h = _mm_cvtsi32_si128((int)c->h);
    const __m256i xmax = SET32(c->xmax), ymax = SET32(c->ymax);
    const uint32_t end = x + n;
    for (; x < end; x += 8, d += 8 * nch) {
        if (nch == 2u) {
            cn_block k;
            mesh_cn_gen(c, x, &l, kl, h, xmax, ymax, ss, &k, F, bc);
            src_prefetch(src, ss, &wl, k.o0, k.o1);
            mesh_cn_run(&k, src, ss, &wl, d, F);
        } else {
            __m256i X, Y;
            mesh_xy(c, x, &l, kl, h, xmax, ymax, &X, &Y, bc);
            c34_run(X, Y, z, NULL, src, ss, &wl, d, z, z, nch, F, 1);
        }
    }
}

/* The plan's loop (see mesh_plan_make): one channel with S = 16, two with
 * S = 8; the words of two channels as mesh_cn_prep makes them. */
FXDI_INLINE void mesh_plan_loop(const fxdi_mesh_cols *c, uint32_t x, uint32_t n, const uint8_t *src,
                                size_t ss, uint32_t sw, uint32_t sh, uint8_t *d, const unsigned F,
                                const unsigned nch, const int one_cell)
{
    const unsigned sb = nch == 1u ? 4u : 3u, step = 1u << sb;
    /* one_cell: h = min(2s, 15 - F) is 8 (7 for F = 8) with s = 4, 6 with s = 3 */
    const int H = nch == 1u ? (F <= 7u ? 8 : 7) : 6;
    const win_lims wl = win_limits(ss, sw, sh, nch);
    const __m256i rep = C2_REP, rep8 = _mm256_add_epi8(rep, _mm256_set1_epi8(8));
    const __m128i hv = _mm_cvtsi32_si128((int)c->h);
    const uint32_t steps = n >> sb;
    mesh_plan pl;
    uint32_t j;
    mesh_plan_make(c, x, steps, ss, &wl, &pl, F, nch, one_cell);
#define PLAN_SHIFT(v) (one_cell ? _mm256_srli_epi32(v, H) : _mm256_srl_epi32(v, hv))
    for (j = 0; j < steps; j++, x += step, d += 16) {
        if (__builtin_expect(plan_bit(pl.fit, j), 1)) {
            __m256i ax, ay, DX, DY, p;
            plan_pos(&pl, j, pl.dx[j], pl.dy[j], &ax, &ay, &DX, &DY);
            if (nch == 1u) {
                plan_sample(&pl, j, src, ss, &wl,
                            _mm256_packs_epi32(PLAN_SHIFT(ax), PLAN_SHIFT(_mm256_add_epi32(ax, _mm256_slli_epi32(DX, 2)))),
                            _mm256_packs_epi32(PLAN_SHIFT(ay), PLAN_SHIFT(_mm256_add_epi32(ay, _mm256_slli_epi32(DY, 2)))),
                            d, F, 1);
            } else {
                p = _mm256_packs_epi32(PLAN_SHIFT(ax), PLAN_SHIFT(ay));
                plan_sample(&pl, j, src, ss, &wl, _mm256_shuffle_epi8(p, rep), _mm256_shuffle_epi8(p, rep8), d, F, 2);
            }
        } else if (nch == 1u) {
            const mesh_lanes la = mesh_lanes_of(_mm256_setr_epi32(0, 1, 2, 3, 8, 9, 10, 11), c->s);
            const mesh_lanes lb = mesh_lanes_of(_mm256_setr_epi32(4, 5, 6, 7, 12, 13, 14, 15), c->s);
            c1_block kb;
            mesh_c1_gen(c, x, &la, &lb, _mm256_setr_epi32(0, 1, 2, 3, 8, 9, 10, 11), hv, SET32(c->xmax),
                        SET32(c->ymax), ss, &kb, F, 1);
            c1_run(&kb, src, ss, &wl, d, _mm256_setzero_si256(), F, 1);
        } else {
            const __m256i kl = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
            const mesh_lanes l = mesh_lanes_of(kl, c->s);
            cn_block kb;
            mesh_cn_gen(c, x, &l, kl, hv, SET32(c->xmax), SET32(c->ymax), ss, &kb, F, 1);
            mesh_cn_run(&kb, src, ss, &wl, d, F);
        }
    }
#undef PLAN_SHIFT
}

/* bc: the step lies in one cell (S >= step), b and d broadcast */
#define MESH_LOOP(call, F, stepbits)      \
    do {                                  \
        if (c->s >= (stepbits))           \
            call(F, 1);                   \
        else                              \
            call(F, 0);                   \
    } while (0)
#define MESH_DISPATCH(call, stepbits)                  \
    switch (c->F) {                                    \
    case 5: MESH_LOOP(call, 5, stepbits); break;       \
    case 6: MESH_LOOP(call, 6, stepbits); break;       \
    case 7: MESH_LOOP(call, 7, stepbits); break;       \
    default: MESH_LOOP(call, 8, stepbits); break;      \
    }

#define MESH_C1(F, bc)                                          \
    do {                                                        \
        if ((bc) && c->s == 4u)                                 \
            mesh_plan_loop(c, x, n, src, ss, sw, sh, d, F, 1, 1); \
        else if (bc)                                            \
            mesh_plan_loop(c, x, n, src, ss, sw, sh, d, F, 1, 0); \
        else                                                    \
            mesh_c1_loop(c, x, n, src, ss, sw, sh, d, F, bc);   \
    } while (0)
#define MESH_C2(F, bc)                                           \
    do {                                                         \
        if ((bc) && c->s == 3u)                                  \
            mesh_plan_loop(c, x, n, src, ss, sw, sh, d, F, 2, 1); \
        else if (bc)                                             \
            mesh_plan_loop(c, x, n, src, ss, sw, sh, d, F, 2, 0); \
        else                                                     \
            mesh_cn_loop(c, x, n, src, ss, sw, sh, d, 2, F, bc); \
    } while (0)
#define MESH_C3(F, bc) mesh_cn_loop(c, x, n, src, ss, sw, sh, d, 3, F, bc)
#define MESH_C4(F, bc) mesh_cn_loop(c, x, n, src, ss, sw, sh, d, 4, F, bc)

static FXDI_MESH_KERNEL(mesh_c1_avx2)
{
    MESH_DISPATCH(MESH_C1, 4u)
}
static FXDI_MESH_KERNEL(mesh_c2_avx2)
{
    MESH_DISPATCH(MESH_C2, 3u)
}
static FXDI_MESH_KERNEL(mesh_c3_avx2)
{
    MESH_DISPATCH(MESH_C3, 3u)
}
static FXDI_MESH_KERNEL(mesh_c4_avx2)
{
    MESH_DISPATCH(MESH_C4, 3u)
}

/* Eight vertices' U = V + O of both axes: S16 sign-extended from the
 * 16-bit halves; S24 (48 bytes, 24 a lane from two loads) shuffled into the
 * top three bytes of each dword and shifted back arithmetically. */
FXDI_INLINE void mesh_vertices8(const uint8_t *p, unsigned esz, __m256i off, __m256i *ux, __m256i *uy)
{
    if (esz == 4u) {
        const __m256i v = LOADU(p);
        *ux = _mm256_add_epi32(_mm256_srai_epi32(_mm256_slli_epi32(v, 16), 16), off);
        *uy = _mm256_add_epi32(_mm256_srai_epi32(v, 16), off);
    } else {
        const __m256i l0 = LOADU2(p + 24, p), l1 = LOADU2(p + 32, p + 8);
        const __m256i x = _mm256_or_si256(
            _mm256_shuffle_epi8(l0, SET8x2(-1, 0, 1, 2, -1, 6, 7, 8, -1, 12, 13, 14, -1, -1, -1, -1)),
            _mm256_shuffle_epi8(l1, SET8x2(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 10, 11, 12)));
        const __m256i y = _mm256_or_si256(
            _mm256_shuffle_epi8(l0, SET8x2(-1, 3, 4, 5, -1, 9, 10, 11, -1, -1, -1, -1, -1, -1, -1, -1)),
            _mm256_shuffle_epi8(l1, SET8x2(-1, -1, -1, -1, -1, -1, -1, -1, -1, 7, 8, 9, -1, 13, 14, 15)));
        *ux = _mm256_add_epi32(_mm256_srai_epi32(x, 8), off);
        *uy = _mm256_add_epi32(_mm256_srai_epi32(y, 8), off);
    }
}

/* One vertex's U = V + O, scalar. */
static inline void mesh_vertex1(const uint8_t *p, unsigned esz, uint32_t off, uint32_t *ux, uint32_t *uy)
{
    if (esz == 4u) {
        uint32_t t;
        __builtin_memcpy(&t, p, 4);
        *ux = (uint32_t)(int32_t)(int16_t)(t & 0xFFFFu) + off;
        *uy = (uint32_t)(int32_t)(int16_t)(t >> 16) + off;
    } else {
        *ux = (ld24(p) ^ 0x800000u) + off - 0x800000u;
        *uy = (ld24(p + 3) ^ 0x800000u) + off - 0x800000u;
    }
}

/* The column stage, eight columns a step: L = U(top) (S - b) + U(bot) b
 * (vpmulld, < 2^30), L' = (L + rnd1) >> r; the last columns scalar (the
 * vertex rows may end there). Then b = (L' << s) + bias, d = L'(i+1) -
 * L'(i). */
static void mesh_cols_avx2(const uint8_t *top, const uint8_t *bot, uint32_t nc,
                           const fxdi_mesh_stage *st, uint32_t *lx, uint32_t *ly, uint32_t *bx,
                           uint32_t *dx, uint32_t *by, uint32_t *dy)
{
    const __m256i off = SET32(st->off), nvb = SET32(st->nvb), vb = SET32(st->vb), rnd = SET32(st->rnd1);
    const __m256i bias = SET32(st->bias);
    const __m128i r = _mm_cvtsi32_si128((int)st->r), s = _mm_cvtsi32_si128((int)st->s);
    const unsigned esz = st->esz;
    uint32_t k;
    /* vector steps while the vertex rows have the eight columns */
    for (k = 0; k <= nc && k + 8u <= st->avail; k += 8) {
        __m256i tx, ty, ux, uy;
        if (esz == 4u) {
            mesh_vertices8(top + 4u * k, 4u, off, &tx, &ty);
            mesh_vertices8(bot + 4u * k, 4u, off, &ux, &uy);
        } else {
            mesh_vertices8(top + 6u * k, 6u, off, &tx, &ty);
            mesh_vertices8(bot + 6u * k, 6u, off, &ux, &uy);
        }
        tx = _mm256_add_epi32(_mm256_mullo_epi32(tx, nvb), _mm256_mullo_epi32(ux, vb));
        ty = _mm256_add_epi32(_mm256_mullo_epi32(ty, nvb), _mm256_mullo_epi32(uy, vb));
        _mm256_storeu_si256((__m256i *)(void *)(lx + k), _mm256_srl_epi32(_mm256_add_epi32(tx, rnd), r));
        _mm256_storeu_si256((__m256i *)(void *)(ly + k), _mm256_srl_epi32(_mm256_add_epi32(ty, rnd), r));
    }
    for (; k <= nc; k++) {
        uint32_t tx, ty, ux, uy;
        mesh_vertex1(top + esz * k, esz, st->off, &tx, &ty);
        mesh_vertex1(bot + esz * k, esz, st->off, &ux, &uy);
        lx[k] = (tx * st->nvb + ux * st->vb + st->rnd1) >> st->r;
        ly[k] = (ty * st->nvb + uy * st->vb + st->rnd1) >> st->r;
    }
    for (; k < nc + 1u + FXDI_MESH_PAD; k++)
        lx[k] = ly[k] = 0;
    for (k = 0; k < nc; k += 8) {
        const __m256i x0 = LOADU(lx + k), x1 = LOADU(lx + k + 1u);
        const __m256i y0 = LOADU(ly + k), y1 = LOADU(ly + k + 1u);
        _mm256_storeu_si256((__m256i *)(void *)(bx + k), _mm256_add_epi32(_mm256_sll_epi32(x0, s), bias));
        _mm256_storeu_si256((__m256i *)(void *)(dx + k), _mm256_sub_epi32(x1, x0));
        _mm256_storeu_si256((__m256i *)(void *)(by + k), _mm256_add_epi32(_mm256_sll_epi32(y0, s), bias));
        _mm256_storeu_si256((__m256i *)(void *)(dy + k), _mm256_sub_epi32(y1, y0));
    }
    for (k = nc; k < nc + FXDI_MESH_PAD; k++)
        bx[k] = dx[k] = by[k] = dy[k] = 0;
}

const fxdi_mesh_set fxdi_mesh_avx2 = {
    {mesh_c1_avx2, mesh_c2_avx2, mesh_c3_avx2, mesh_c4_avx2},
    {16, 8, 8, 8},
    mesh_cols_avx2,
};
#undef MESH_C1
#undef MESH_C2
#undef MESH_C3
#undef MESH_C4
#undef MESH_DISPATCH
#undef MESH_LOOP
/* ---- end of the mesh kernels ------------------------------------------------------- */

#else
typedef int fxdi_remap_avx2_empty; /* ISO C wants a declaration in every file */
#endif

/* ---- packed 4:2:2 ------------------------------------------------------------------
 * The lane merge of remap_internal.h ("Packed 4:2:2 lanes"): d's bytes of
 * parity off (0 even, 1 odd) from t, 32 at a time, the others kept. */
#if FXDI_HAVE_AVX2

void fxdi_merge_lane_avx2(uint8_t *d, const uint8_t *t, size_t bytes, unsigned off)
{
    const __m256i m = SET16(off ? 0xFF00u : 0x00FFu);
    size_t i;
    for (i = 0; i < bytes; i += 32)
        _mm256_storeu_si256((__m256i *)(void *)(d + i),
                            _mm256_blendv_epi8(LOADU(d + i), LOADU(t + i), m));
}

#endif /* FXDI_HAVE_AVX2: packed 4:2:2 */
