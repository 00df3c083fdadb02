/*
 * remap_ref.c - the scalar reference: all of the core's pixel arithmetic,
 * for every pixel layout. Every SIMD kernel (remap_sse2.c, remap_avx2.c,
 * remap_neon.c) reproduces these bytes to the bit; the dispatch
 * (plan.c) runs them on what a kernel leaves of a row, and on whole
 * rows where no kernel applies.
 *
 * Q formats (see remap.h): pixels Q8.0; per-axis weights Q0.F (0..2^F,
 * F = 5..8); one horizontal blend Q8.F (< 2^16); the vertical blend Q8.2F
 * (< 2^24); rounded by + 2^(2F-1) >> 2F. Stored weights: Q0.n summing to
 * 2^n (n = 2F <= 14), accumulator Q8.n (< 2^22), rounded by
 * + 2^(n-1) >> n. All in uint32_t.
 *
 * Packed 4:2:2 (YUYV, UYVY) lanes give the planar bytes per sample: only
 * the addressing differs (a luma sample every 2 bytes, a chroma column
 * every 4 bytes with V 2 bytes after U), so a packed frame remapped here
 * equals its planar 4:2:2 unpacking remapped plane by plane, repacked
 * (tests/test_core.c checks it).
 */
#include "le.h"
#include "remap_internal.h"

/*
 * The scalar kernel: one loop for every entry format and every layout. A
 * pixel is `ps` bytes; its samples are at bytes 0, cs, 2 cs, ... below ce
 * (planar nch channels: ps = nch, cs = 1, ce = nch; a packed 4:2:2 lane:
 * luma ps = 2, chroma ps = 4 with U at +0 and V at +2, cs = 2). Sample j of
 * an invalid pixel gets fill[j].
 *
 * A coordinate entry (x, y) in Q.F splits into the block (x >> F, y >> F)
 * and the per-axis weights fx, fy (Q0.F), which become the four products
 *   w00 = (2^F - fx)(2^F - fy)   w01 = fx (2^F - fy)
 *   w10 = (2^F - fx) fy          w11 = fx fy            (Q0.2F, <= 2^16)
 * so acc = sum w_ij p_ij (Q8.2F, < 2^24) is exactly remap.h's
 *   top = p00 (2^F - fx) + p01 fx,  bot = p10 (2^F - fx) + p11 fx   (Q8.F)
 *   acc = top (2^F - fy) + bot fy                                   (Q8.2F)
 * expanded (integers, nothing rounded in between), and
 * (acc + 2^(2F-1)) >> 2F its bytes (Q8.0, round half up). Stored weights
 * are used as they are: u16 x0, y0, then w00 w01 w10 w11 in Q0.n summing
 * to 2^n, acc Q8.n (< 2^22), + 2^(n-1) >> n. The invalid marker is an
 * all-ones x: 0xFFFF (u16 entries), 0xFFFFFF (u24).
 */
static inline void ref_loop(const uint8_t *e, uint32_t n, const uint8_t *src, size_t ss,
                            uint8_t *d, unsigned ps, unsigned cs, unsigned ce,
                            const uint8_t *fill, unsigned efmt, unsigned F, unsigned nb)
{
    const unsigned es = efmt == FXD_EFMT_COORD_U16 ? 4u : efmt == FXD_EFMT_COORD_U24 ? 6u : 12u;
    const uint32_t one = 1u << F, mask = one - 1u;
    const unsigned sh = efmt == FXD_EFMT_WEIGHTS_U16 ? nb : 2u * F; /* Q8.sh accumulator */
    uint32_t i;
    unsigned c, j;
    for (i = 0; i < n; i++, e += es, d += ps) {
        uint32_t x, y, w00, w01, w10, w11;
        const uint8_t *s;
        if (efmt == FXD_EFMT_COORD_U24) {
            x = fxdi_le24(e);
            y = fxdi_le24(e + 3);
        } else {
            x = fxdi_le16(e);
            y = fxdi_le16(e + 2);
        }
        if (x == (efmt == FXD_EFMT_COORD_U24 ? 0xFFFFFFu : 0xFFFFu)) { /* invalid */
            for (c = 0, j = 0; c < ce; c += cs, j++)
                d[c] = fill[j];
            continue;
        }
        if (efmt == FXD_EFMT_WEIGHTS_U16) { /* x0, y0 and Q0.n weights */
            w00 = fxdi_le16(e + 4);
            w01 = fxdi_le16(e + 6);
            w10 = fxdi_le16(e + 8);
            w11 = fxdi_le16(e + 10);
        } else {                            /* Q.F position: block and Q0.F weights */
            const uint32_t fx = x & mask, fy = y & mask;
            x >>= F;
            y >>= F;
            w00 = (one - fx) * (one - fy);  /* Q0.2F */
            w01 = fx * (one - fy);
            w10 = (one - fx) * fy;
            w11 = fx * fy;
        }
        s = src + (size_t)y * ss + (size_t)x * ps;
        for (c = 0; c < ce; c += cs) {
            uint32_t acc = s[c] * w00 + s[c + ps] * w01 + s[ss + c] * w10 +
                           s[ss + c + ps] * w11;                 /* Q8.sh */
            d[c] = (uint8_t)((acc + (1u << (sh - 1u))) >> sh); /* Q8.0, round half up */
        }
    }
}

/* n entries of a dense row (mp's entry format) into n pixels of nch
 * channels. Unless FXD_SMALL_CODE, the switches let the compiler
 * specialise the loop for a constant entry format and channel count. */
void fxdi_ref_row(const fxd_map_plane *mp, const uint8_t *e, uint32_t n, const uint8_t *src,
                  size_t ss, uint8_t *d, unsigned nch, const uint8_t *fill)
{
    const unsigned f = mp->entry_format, F = mp->frac_bits, nb = mp->weight_bits;
#if FXD_SMALL_CODE
    ref_loop(e, n, src, ss, d, nch, 1, nch, fill, f, F, nb);
#else
#define FXD_REF_NCH(fmt)                                                          \
    switch (nch) {                                                                \
    case 1: ref_loop(e, n, src, ss, d, 1, 1, 1, fill, fmt, F, nb); break;         \
    case 2: ref_loop(e, n, src, ss, d, 2, 1, 2, fill, fmt, F, nb); break;         \
    case 3: ref_loop(e, n, src, ss, d, 3, 1, 3, fill, fmt, F, nb); break;         \
    default: ref_loop(e, n, src, ss, d, 4, 1, 4, fill, fmt, F, nb); break;        \
    }
    switch (f) {
    case FXD_EFMT_COORD_U16: FXD_REF_NCH(FXD_EFMT_COORD_U16) break;
    case FXD_EFMT_COORD_U24: FXD_REF_NCH(FXD_EFMT_COORD_U24) break;
    default: FXD_REF_NCH(FXD_EFMT_WEIGHTS_U16) break;
    }
#undef FXD_REF_NCH
#endif
}

#if !FXD_NO_422
/* The same for 4:2:2 lane L = 2 uv + off (remap_internal.h): src and d are the
 * plane's and the row's first byte, the lane starts `off` bytes in. */
void fxdi_ref_lane(const fxd_map_plane *mp, const uint8_t *e, uint32_t n, const uint8_t *src,
                   size_t ss, uint8_t *d, unsigned lane, const uint8_t *fill)
{
    const unsigned uv = lane >> 1, off = lane & 1u;
    ref_loop(e, n, src + off, ss, d + off, uv ? 4u : 2u, 2, uv ? 3u : 1u, fill,
             mp->entry_format, mp->frac_bits, mp->weight_bits);
}
#endif
