/*
 * remap_neon.c - NEON row kernels of the dense map kinds (aarch64, armv7).
 *
 * Bit-exact with the scalar reference in remap_ref.c; remap_internal.h has
 * the kernel contract. Only intrinsics common to ARMv7 NEON and AArch64.
 * Eight output samples (pixel and channel) a vector: one channel 8 pixels
 * a step, two 4, three and four 8 pixels in 3 and 4 vectors.
 *
 * The source pairs are loaded in scalar code for one and two channels
 * (one 16- or 32-bit load per row, exactly the reference's reads; u16
 * entries decoded and their offsets computed with vector code, other
 * formats in scalar code); three and four channels decode every entry
 * format with vector code and load each pixel's pairs as two 8-byte
 * vectors, transposed to planes (c34_sample).
 *
 * Arithmetic, exact in widening multiplies:
 *   coordinates: top = p00 (2^F - fx) + p01 fx          u16, < 2^16
 *                acc = top (2^F - fy) + bot fy          u32, < 2^24
 *                out = (acc + 2^(2F-1)) >> 2F           vrshrn_n_u32(acc, 2F)
 *   weights:     acc = w00 p00 + w01 p01 + w10 p10 + w11 p11   u32, < 2^22
 *                out = (acc + 2^(n-1)) >> n             vrshrn_n_u32(acc, n)
 * (vrshrn rounds by adding 2^(n-1) before the shift, as the reference.)
 */
#include "remap_internal.h"

#if FXDI_HAVE_NEON

#include <arm_neon.h>
#include <string.h>

#if defined(__GNUC__)
#define FXDI_INLINE static inline __attribute__((always_inline))
#else
#define FXDI_INLINE static inline
#endif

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

static inline uint32_t ld24(const uint8_t *p)
{
    return ld16(p) | (uint32_t)p[2] << 16;
}

/* (acc + 2^(s-1)) >> s narrowed, s a constant of 10..16 */
#define RSHRN(acc, s)                                                  \
    ((s) == 10 ? vrshrn_n_u32(acc, 10) : (s) == 12 ? vrshrn_n_u32(acc, 12) \
     : (s) == 14 ? vrshrn_n_u32(acc, 14) : (s) == 16 ? vrshrn_n_u32(acc, 16) \
     : (s) == 11 ? vrshrn_n_u32(acc, 11) : (s) == 13 ? vrshrn_n_u32(acc, 13) \
     : vrshrn_n_u32(acc, 15))

/* ---- Arithmetic ------------------------------------------------------------------ */

FXDI_INLINE uint8x8_t blend8(uint8x8_t p00, uint8x8_t p01, uint8x8_t p10, uint8x8_t p11,
                             uint16x8_t fx, uint16x8_t fy, const unsigned F)
{
    const uint16x8_t one = vdupq_n_u16((uint16_t)(1u << F));
    const uint16x8_t nx = vsubq_u16(one, fx), ny = vsubq_u16(one, fy);
    const uint16x8_t top = vmlaq_u16(vmulq_u16(vmovl_u8(p00), nx), vmovl_u8(p01), fx); /* Q8.F */
    const uint16x8_t bot = vmlaq_u16(vmulq_u16(vmovl_u8(p10), nx), vmovl_u8(p11), fx);
    const uint32x4_t lo = vmlal_u16(vmull_u16(vget_low_u16(top), vget_low_u16(ny)),
                                    vget_low_u16(bot), vget_low_u16(fy)); /* Q8.2F */
    const uint32x4_t hi = vmlal_u16(vmull_u16(vget_high_u16(top), vget_high_u16(ny)),
                                    vget_high_u16(bot), vget_high_u16(fy));
    return vmovn_u16(vcombine_u16(RSHRN(lo, 2 * F), RSHRN(hi, 2 * F)));
}

/* w00 w01 w10 w11 per sample */
FXDI_INLINE uint8x8_t weights8(uint8x8_t p00, uint8x8_t p01, uint8x8_t p10, uint8x8_t p11,
                               uint16x8_t w00, uint16x8_t w01, uint16x8_t w10, uint16x8_t w11,
                               const unsigned nb)
{
    const uint16x8_t a = vmovl_u8(p00), b = vmovl_u8(p01), c = vmovl_u8(p10), e = vmovl_u8(p11);
    uint32x4_t lo = vmull_u16(vget_low_u16(a), vget_low_u16(w00));
    uint32x4_t hi = vmull_u16(vget_high_u16(a), vget_high_u16(w00));
    lo = vmlal_u16(lo, vget_low_u16(b), vget_low_u16(w01));
    hi = vmlal_u16(hi, vget_high_u16(b), vget_high_u16(w01));
    lo = vmlal_u16(lo, vget_low_u16(c), vget_low_u16(w10));
    hi = vmlal_u16(hi, vget_high_u16(c), vget_high_u16(w10));
    lo = vmlal_u16(lo, vget_low_u16(e), vget_low_u16(w11)); /* Q8.n */
    hi = vmlal_u16(hi, vget_high_u16(e), vget_high_u16(w11));
    return vmovn_u16(vcombine_u16(RSHRN(lo, nb), RSHRN(hi, nb)));
}

/* ---- u16 entries, one and two channels: vector decode ----------------------------- */

/* A 16-bit lane mask (0 or 0xFFFF) to 32 bits, sign-extended. */
FXDI_INLINE uint32x4_t widen_mask(uint16x4_t m)
{
    return vreinterpretq_u32_s32(vmovl_s16(vreinterpret_s16_u16(m)));
}

FXDI_INLINE void step_u16_c1(const uint8_t *e, const uint8_t *src, size_t ss, uint8_t *d,
                             uint8x8_t fill, const unsigned F)
{
    const uint16x8x2_t v = vld2q_u16((const uint16_t *)(const void *)e);
    const uint16x8_t mask = vdupq_n_u16((uint16_t)((1u << F) - 1u));
    const uint16x8_t inv = vceqq_u16(v.val[0], vdupq_n_u16(0xFFFFu));
    const uint16x8_t x0 = vshlq_u16(v.val[0], vdupq_n_s16((int16_t)-(int)F));
    const uint16x8_t y0 = vshlq_u16(v.val[1], vdupq_n_s16((int16_t)-(int)F));
    const uint16x4_t s16 = vdup_n_u16((uint16_t)ss);
    /* offsets y0 ss + x0 (0 for invalid entries) */
    const uint32x4_t olo = vbicq_u32(vaddw_u16(vmull_u16(vget_low_u16(y0), s16), vget_low_u16(x0)),
                                     widen_mask(vget_low_u16(inv)));
    const uint32x4_t ohi = vbicq_u32(vaddw_u16(vmull_u16(vget_high_u16(y0), s16), vget_high_u16(x0)),
                                     widen_mask(vget_high_u16(inv)));
    uint32_t o[8];
    uint16_t t[8], b[8];
    uint16x8_t tt, tb;
    unsigned i;
    vst1q_u32(o, olo);
    vst1q_u32(o + 4, ohi);
    for (i = 0; i < 8u; i++) {
        t[i] = (uint16_t)ld16(src + o[i]);
        b[i] = (uint16_t)ld16(src + o[i] + ss);
    }
    tt = vld1q_u16(t);
    tb = vld1q_u16(b);
    vst1_u8(d, vbsl_u8(vmovn_u16(inv), fill,
                       blend8(vmovn_u16(tt), vshrn_n_u16(tt, 8), vmovn_u16(tb), vshrn_n_u16(tb, 8),
                              vandq_u16(v.val[0], mask), vandq_u16(v.val[1], mask), F)));
}

FXDI_INLINE void step_u16_c2(const uint8_t *e, const uint8_t *src, size_t ss, uint8_t *d,
                             uint8x8_t fill, const unsigned F)
{
    const uint16x4x2_t v = vld2_u16((const uint16_t *)(const void *)e);
    const uint16x4_t mask = vdup_n_u16((uint16_t)((1u << F) - 1u));
    const uint16x4_t inv = vceq_u16(v.val[0], vdup_n_u16(0xFFFFu));
    const uint16x4_t x0 = vshl_u16(v.val[0], vdup_n_s16((int16_t)-(int)F));
    const uint16x4_t y0 = vshl_u16(v.val[1], vdup_n_s16((int16_t)-(int)F));
    /* offsets y0 ss + 2 x0 */
    const uint32x4_t off = vbicq_u32(vaddq_u32(vmull_u16(y0, vdup_n_u16((uint16_t)ss)),
                                               vshll_n_u16(x0, 1)),
                                     widen_mask(inv));
    const uint16x4x2_t fxz = vzip_u16(vand_u16(v.val[0], mask), vand_u16(v.val[0], mask));
    const uint16x4x2_t fyz = vzip_u16(vand_u16(v.val[1], mask), vand_u16(v.val[1], mask));
    const uint16x4x2_t iz = vzip_u16(inv, inv);
    uint32_t o[4], t[4], b[4];
    uint32x4_t tt, tb;
    unsigned i;
    vst1q_u32(o, off);
    for (i = 0; i < 4u; i++) {
        t[i] = ld32(src + o[i]);      /* U00 V00 U01 V01 */
        b[i] = ld32(src + o[i] + ss); /* U10 V10 U11 V11 */
    }
    tt = vld1q_u32(t);
    tb = vld1q_u32(b);
    vst1_u8(d, vbsl_u8(vmovn_u16(vcombine_u16(iz.val[0], iz.val[1])), fill,
                       blend8(vreinterpret_u8_u16(vmovn_u32(tt)), vreinterpret_u8_u16(vshrn_n_u32(tt, 16)),
                              vreinterpret_u8_u16(vmovn_u32(tb)), vreinterpret_u8_u16(vshrn_n_u32(tb, 16)),
                              vcombine_u16(fxz.val[0], fxz.val[1]),
                              vcombine_u16(fyz.val[0], fyz.val[1]), F)));
}

/* ---- Any format and channel count: scalar decode ------------------------------------ */

/*
 * Eight pixels of nch channels (8 nch samples, nch vectors). The reads are
 * the reference's: p[c], p[c + nch], p[ss + c], p[ss + c + nch] from the
 * block's top-left byte p, nothing for invalid entries.
 * kind 0: coord u16, 1: coord u24, 2: stored weights (bits = n).
 */
FXDI_INLINE void step_any(const uint8_t *e, const uint8_t *src, size_t ss, uint8_t *d,
                          const uint8_t *fill, const unsigned kind, const unsigned nch,
                          const unsigned bits)
{
    const unsigned es = kind == 0u ? 4u : kind == 1u ? 6u : 12u;
    uint8_t p00[32], p01[32], p10[32], p11[32], iv[32];
    uint16_t fx[32], fy[32], w[4][32];
    unsigned i, c, k;
    for (i = 0; i < 8u; i++, e += es) {
        uint32_t x, y, valid;
        const uint8_t *s;
        if (kind == 2u) {
            x = ld16(e);
            y = ld16(e + 2);
            valid = x != 0xFFFFu;
        } else if (kind == 1u) {
            x = ld24(e);
            y = ld24(e + 3);
            valid = x != 0xFFFFFFu;
        } else {
            x = ld16(e);
            y = ld16(e + 2);
            valid = x != 0xFFFFu;
        }
        if (kind != 2u) {
            s = src + (size_t)(y >> bits) * ss + (size_t)(x >> bits) * nch;
            x &= (1u << bits) - 1u;
            y &= (1u << bits) - 1u;
        } else {
            s = src + (size_t)y * ss + (size_t)x * nch;
        }
        for (c = 0; c < nch; c++) {
            k = i * nch + c;
            iv[k] = valid ? 0u : 0xFFu;
            fx[k] = (uint16_t)x;
            fy[k] = (uint16_t)y;
            if (valid) {
                p00[k] = s[c];
                p01[k] = s[c + nch];
                p10[k] = s[ss + c];
                p11[k] = s[ss + c + nch];
                if (kind == 2u) {
                    w[0][k] = (uint16_t)ld16(e + 4);
                    w[1][k] = (uint16_t)ld16(e + 6);
                    w[2][k] = (uint16_t)ld16(e + 8);
                    w[3][k] = (uint16_t)ld16(e + 10);
                }
            } else {
                p00[k] = p01[k] = p10[k] = p11[k] = 0;
                w[0][k] = w[1][k] = w[2][k] = w[3][k] = 0;
            }
        }
    }
    for (k = 0; k < nch; k++) {
        uint8_t f[8];
        uint8x8_t r;
        for (i = 0; i < 8u; i++)
            f[i] = fill[(k * 8u + i) % nch];
        if (kind == 2u) {
            uint16_t wk[32];
            for (i = 0; i < 8u; i++) {
                wk[i] = w[0][8 * k + i];
                wk[8 + i] = w[1][8 * k + i];
                wk[16 + i] = w[2][8 * k + i];
                wk[24 + i] = w[3][8 * k + i];
            }
            r = weights8(vld1_u8(p00 + 8 * k), vld1_u8(p01 + 8 * k), vld1_u8(p10 + 8 * k),
                         vld1_u8(p11 + 8 * k), vld1q_u16(wk), vld1q_u16(wk + 8), vld1q_u16(wk + 16),
                         vld1q_u16(wk + 24), bits);
        } else {
            r = blend8(vld1_u8(p00 + 8 * k), vld1_u8(p01 + 8 * k), vld1_u8(p10 + 8 * k),
                       vld1_u8(p11 + 8 * k), vld1q_u16(fx + 8 * k), vld1q_u16(fy + 8 * k), bits);
        }
        vst1_u8(d + 8 * k, vbsl_u8(vld1_u8(iv + 8 * k), vld1_u8(f), r));
    }
}

/* ---- Three and four channels: eight pixels a step, planar -------------------------------
 *
 * Eight pixels' positions (X0: pixels 0..3, X1: 4..7) or stored-weights
 * entries give eight source offsets; each pixel's pairs come in two 8-byte
 * loads: four channels p00 p01 at o and p10 p11 at o + ss, exactly; three
 * channels p00 p01 and two more bytes at o (the next row's, which exists
 * as y0 <= H - 2) and two bytes before p10 p11 at o + ss - 2. Invalid
 * entries read at offset 0 (inside the plane: sh >= 2, ss >= 2 nch), their
 * results replaced by the fill. An 8 x 8 byte transpose of the eight loads
 * makes byte j of every pixel one vector, so channel c's p00 .. p11 are
 * planes of eight pixels sharing the pixels' fx, fy (or weights); the
 * results go out through vst3 / vst4.
 */

/* r[i] byte j -> r[j] byte i */
FXDI_INLINE void transpose8(uint8x8_t *r)
{
    const uint8x8x2_t a0 = vtrn_u8(r[0], r[1]), a1 = vtrn_u8(r[2], r[3]);
    const uint8x8x2_t a2 = vtrn_u8(r[4], r[5]), a3 = vtrn_u8(r[6], r[7]);
    const uint16x4x2_t b0 = vtrn_u16(vreinterpret_u16_u8(a0.val[0]), vreinterpret_u16_u8(a1.val[0]));
    const uint16x4x2_t b1 = vtrn_u16(vreinterpret_u16_u8(a0.val[1]), vreinterpret_u16_u8(a1.val[1]));
    const uint16x4x2_t b2 = vtrn_u16(vreinterpret_u16_u8(a2.val[0]), vreinterpret_u16_u8(a3.val[0]));
    const uint16x4x2_t b3 = vtrn_u16(vreinterpret_u16_u8(a2.val[1]), vreinterpret_u16_u8(a3.val[1]));
    const uint32x2x2_t c0 = vtrn_u32(vreinterpret_u32_u16(b0.val[0]), vreinterpret_u32_u16(b2.val[0]));
    const uint32x2x2_t c1 = vtrn_u32(vreinterpret_u32_u16(b1.val[0]), vreinterpret_u32_u16(b3.val[0]));
    const uint32x2x2_t c2 = vtrn_u32(vreinterpret_u32_u16(b0.val[1]), vreinterpret_u32_u16(b2.val[1]));
    const uint32x2x2_t c3 = vtrn_u32(vreinterpret_u32_u16(b1.val[1]), vreinterpret_u32_u16(b3.val[1]));
    r[0] = vreinterpret_u8_u32(c0.val[0]);
    r[1] = vreinterpret_u8_u32(c1.val[0]);
    r[2] = vreinterpret_u8_u32(c2.val[0]);
    r[3] = vreinterpret_u8_u32(c3.val[0]);
    r[4] = vreinterpret_u8_u32(c0.val[1]);
    r[5] = vreinterpret_u8_u32(c1.val[1]);
    r[6] = vreinterpret_u8_u32(c2.val[1]);
    r[7] = vreinterpret_u8_u32(c3.val[1]);
}

/* The eight pixels at the offsets o into d. fx, fy: Q0.F (coordinates,
 * F = bits) or, with w (stored weights, n = bits), the weights
 * w[0..3] = w00 w01 w10 w11 per pixel; inv: the invalid pixels (or NULL:
 * none). */
FXDI_INLINE void c34_sample(const uint32_t *o, uint16x8_t fx, uint16x8_t fy, const uint16x8_t *w,
                            const uint8x8_t *inv, const uint8_t *src, size_t ss, uint8_t *d,
                            const uint8_t *fill, const unsigned nch, const unsigned bits)
{
    const size_t bo = nch == 3u ? ss - 2u : ss, bs = nch == 3u ? 2u : 0u;
    uint8x8_t t[8], b[8], r[4];
    unsigned i;
    for (i = 0; i < 8u; i++) {
        t[i] = vld1_u8(src + o[i]);
        b[i] = vld1_u8(src + o[i] + bo);
    }
    transpose8(t);
    transpose8(b);
    for (i = 0; i < nch; i++) {
        r[i] = w != NULL ? weights8(t[i], t[i + nch], b[i + bs], b[i + bs + nch], w[0], w[1], w[2], w[3], bits)
                         : blend8(t[i], t[i + nch], b[i + bs], b[i + bs + nch], fx, fy, bits);
        if (inv != NULL)
            r[i] = vbsl_u8(*inv, vdup_n_u8(fill[i]), r[i]);
    }
    if (nch == 3u) {
        uint8x8x3_t v;
        v.val[0] = r[0];
        v.val[1] = r[1];
        v.val[2] = r[2];
        vst3_u8(d, v);
    } else {
        uint8x8x4_t v;
        v.val[0] = r[0];
        v.val[1] = r[1];
        v.val[2] = r[2];
        v.val[3] = r[3];
        vst4_u8(d, v);
    }
}

/* Offsets y0 ss + x0 nch of four pixels (x0, y0 whole pixels), 0 where
 * inv. */
FXDI_INLINE uint32x4_t offsets4(uint32x4_t x0, uint32x4_t y0, uint32x4_t inv, size_t ss, unsigned nch)
{
    return vbicq_u32(vmlaq_n_u32(vmulq_n_u32(x0, nch), y0, (uint32_t)ss), inv);
}

/* Eight entries (kind 0: coord u16, 1: coord u24, 2: stored weights). */
FXDI_INLINE void step_c34(const uint8_t *e, const uint8_t *src, size_t ss, uint8_t *d, const uint8_t *fill,
                          const unsigned kind, const unsigned nch, const unsigned bits)
{
    uint32x4_t x[2], y[2], iv[2];
    uint16x8_t w[4];
    uint32_t o[8];
    unsigned h;
    uint8x8_t inv;
    if (kind == 2u) {
        /* x0 | y0 << 16, w00 | w01 << 16, w10 | w11 << 16 */
        const uint32x4x3_t a = vld3q_u32((const uint32_t *)(const void *)e);
        const uint32x4x3_t c = vld3q_u32((const uint32_t *)(const void *)(e + 48));
        x[0] = vandq_u32(a.val[0], vdupq_n_u32(0xFFFFu));
        x[1] = vandq_u32(c.val[0], vdupq_n_u32(0xFFFFu));
        y[0] = vshrq_n_u32(a.val[0], 16);
        y[1] = vshrq_n_u32(c.val[0], 16);
        w[0] = vcombine_u16(vmovn_u32(a.val[1]), vmovn_u32(c.val[1]));
        w[1] = vcombine_u16(vshrn_n_u32(a.val[1], 16), vshrn_n_u32(c.val[1], 16));
        w[2] = vcombine_u16(vmovn_u32(a.val[2]), vmovn_u32(c.val[2]));
        w[3] = vcombine_u16(vshrn_n_u32(a.val[2], 16), vshrn_n_u32(c.val[2], 16));
    } else if (kind == 1u) {
        /* u16 words x[15:0], x[23:16] | y[7:0] << 8, y[23:8] */
        const uint16x8x3_t v = vld3q_u16((const uint16_t *)(const void *)e);
        const uint16x8_t m = vandq_u16(v.val[1], vdupq_n_u16(0xFFu)), yl = vshrq_n_u16(v.val[1], 8);
        x[0] = vorrq_u32(vmovl_u16(vget_low_u16(v.val[0])), vshll_n_u16(vget_low_u16(m), 16));
        x[1] = vorrq_u32(vmovl_u16(vget_high_u16(v.val[0])), vshll_n_u16(vget_high_u16(m), 16));
        y[0] = vorrq_u32(vmovl_u16(vget_low_u16(yl)), vshll_n_u16(vget_low_u16(v.val[2]), 8));
        y[1] = vorrq_u32(vmovl_u16(vget_high_u16(yl)), vshll_n_u16(vget_high_u16(v.val[2]), 8));
    } else {
        const uint16x8x2_t v = vld2q_u16((const uint16_t *)(const void *)e);
        x[0] = vmovl_u16(vget_low_u16(v.val[0]));
        x[1] = vmovl_u16(vget_high_u16(v.val[0]));
        y[0] = vmovl_u16(vget_low_u16(v.val[1]));
        y[1] = vmovl_u16(vget_high_u16(v.val[1]));
    }
    for (h = 0; h < 2u; h++) {
        const int32x4_t sh = vdupq_n_s32(kind == 2u ? 0 : -(int)bits);
        iv[h] = vceqq_u32(x[h], vdupq_n_u32(kind == 1u ? 0xFFFFFFu : 0xFFFFu));
        vst1q_u32(o + 4 * h, offsets4(vshlq_u32(x[h], sh), vshlq_u32(y[h], sh), iv[h], ss, nch));
    }
    inv = vmovn_u16(vcombine_u16(vmovn_u32(iv[0]), vmovn_u32(iv[1])));
    if (kind == 2u) {
        c34_sample(o, w[0], w[0], w, &inv, src, ss, d, fill, nch, bits);
    } else {
        const uint32x4_t m = vdupq_n_u32((1u << bits) - 1u);
        c34_sample(o, vcombine_u16(vmovn_u32(vandq_u32(x[0], m)), vmovn_u32(vandq_u32(x[1], m))),
                   vcombine_u16(vmovn_u32(vandq_u32(y[0], m)), vmovn_u32(vandq_u32(y[1], m))), NULL, &inv, src,
                   ss, d, fill, nch, bits);
    }
}

/* ---- Row loops and kernels ------------------------------------------------------------ */

FXDI_INLINE void row_loop(const uint8_t *e, uint32_t n, const uint8_t *src, size_t ss, uint8_t *d,
                          const uint8_t *fill, const unsigned kind, const unsigned nch,
                          const unsigned bits)
{
    const unsigned es = kind == 0u ? 4u : kind == 1u ? 6u : 12u;
    const unsigned P = kind == 0u && nch == 2u ? 4u : 8u; /* pixels a step */
    uint8_t f8[8];
    uint8x8_t fill8;
    uint32_t i;
    for (i = 0; i < 8u; i++)
        f8[i] = fill[i % nch];
    fill8 = vld1_u8(f8);
    for (i = 0; i < n; i += P, e += P * es, d += P * nch) {
#if defined(__GNUC__)
        __builtin_prefetch(e + 1024, 0, 0); /* the map streams: ahead, non-temporal */
#endif
        if (kind == 0u && nch == 1u)
            step_u16_c1(e, src, ss, d, fill8, bits);
        else if (kind == 0u && nch == 2u)
            step_u16_c2(e, src, ss, d, fill8, bits);
        else if (nch >= 3u)
            step_c34(e, src, ss, d, fill, kind, nch, bits);
        else
            step_any(e, src, ss, d, fill, kind, nch, bits);
    }
}

#define DISPATCH(kind, nch, b5, b6, b7, b8)                                              \
    switch (bits) {                                                                      \
    case b5: row_loop(e, n, src, ss, d, fill, kind, nch, b5); break;                     \
    case b6: row_loop(e, n, src, ss, d, fill, kind, nch, b6); break;                     \
    case b7: row_loop(e, n, src, ss, d, fill, kind, nch, b7); break;                     \
    default: row_loop(e, n, src, ss, d, fill, kind, nch, b8); break;                     \
    }

#define COORD_KERNEL(name, u24, nch)                                                     \
    FXDI_ROW_KERNEL(name)                                                                \
    {                                                                                    \
        (void)sw;                                                                        \
        (void)sh;                                                                        \
        DISPATCH(u24, nch, 5, 6, 7, 8)                                                   \
    }

#define WEIGHTS_KERNEL(name, nch)                                                        \
    FXDI_ROW_KERNEL(name)                                                                \
    {                                                                                    \
        (void)sw;                                                                        \
        (void)sh;                                                                        \
        DISPATCH(2, nch, 10, 12, 14, 14)                                                 \
    }

COORD_KERNEL(fxdi_remap_row_coord_u16_c1_neon, 0, 1)
COORD_KERNEL(fxdi_remap_row_coord_u16_c2_neon, 0, 2)
COORD_KERNEL(fxdi_remap_row_coord_u16_c3_neon, 0, 3)
COORD_KERNEL(fxdi_remap_row_coord_u16_c4_neon, 0, 4)
COORD_KERNEL(fxdi_remap_row_coord_u24_c1_neon, 1, 1)
COORD_KERNEL(fxdi_remap_row_coord_u24_c2_neon, 1, 2)
COORD_KERNEL(fxdi_remap_row_coord_u24_c3_neon, 1, 3)
COORD_KERNEL(fxdi_remap_row_coord_u24_c4_neon, 1, 4)
WEIGHTS_KERNEL(fxdi_remap_row_weights_c1_neon, 1)
WEIGHTS_KERNEL(fxdi_remap_row_weights_c2_neon, 2)
WEIGHTS_KERNEL(fxdi_remap_row_weights_c3_neon, 3)
WEIGHTS_KERNEL(fxdi_remap_row_weights_c4_neon, 4)

const fxdi_kernel_set fxdi_kernels_neon = {
    "neon",
    {{fxdi_remap_row_coord_u16_c1_neon, fxdi_remap_row_coord_u16_c2_neon,
      fxdi_remap_row_coord_u16_c3_neon, fxdi_remap_row_coord_u16_c4_neon},
     {fxdi_remap_row_coord_u24_c1_neon, fxdi_remap_row_coord_u24_c2_neon,
      fxdi_remap_row_coord_u24_c3_neon, fxdi_remap_row_coord_u24_c4_neon},
     {fxdi_remap_row_weights_c1_neon, fxdi_remap_row_weights_c2_neon,
      fxdi_remap_row_weights_c3_neon, fxdi_remap_row_weights_c4_neon}},
    {{8, 4, 8, 8}, {8, 8, 8, 8}, {8, 8, 8, 8}},
};


/* ---- Mesh maps: the fused kernels ---------------------------------------------------
 * remap_internal.h ("Mesh row kernels"): positions generated in registers
 * from the row's column stage and sampled at once, no entries in memory.
 * A group of four pixels x .. x + 3 (x a multiple of 4: one cell, 4 | S)
 * has P = (b + a d) + k d, k = 0..3 (vmlaq_u32, modulo 2^32), then the
 * arithmetic shift by h (vshlq_s32 by -h) and the clamp (vmaxq_s32,
 * vminq_s32). The offsets y0 ss + x0 nch in vector code, the pairs
 * fetched as the dense kernels do (c34_sample for three and four
 * channels), the arithmetic of blend8. Steps: 8 pixels (one, three, four
 * channels), 4 (two).
 */

typedef struct mesh_neon {
    int32x4_t h;        /* -h */
    int32x4_t xmax, ymax;
    uint32x4_t k;       /* 0 1 2 3 */
} mesh_neon;

/* Four positions of one axis, pixels x .. x + 3 of cell k at a. */
FXDI_INLINE uint32x4_t mesh_pos4(const uint32_t *b, const uint32_t *dd, uint32_t k, uint32_t a,
                                 const mesh_neon *g, int32x4_t maxv)
{
    const uint32x4_t p = vmlaq_u32(vdupq_n_u32(b[k] + a * dd[k]), g->k, vdupq_n_u32(dd[k]));
    const int32x4_t q = vshlq_s32(vreinterpretq_s32_u32(p), g->h);
    return vreinterpretq_u32_s32(vminq_s32(vmaxq_s32(q, vdupq_n_s32(0)), maxv));
}

/* Positions of the group of four pixels at x into X, Y. */
FXDI_INLINE void mesh_group(const fxdi_mesh_cols *c, uint32_t x, const mesh_neon *g, uint32x4_t *X,
                            uint32x4_t *Y)
{
    const uint32_t k = (x >> c->s) - c->i0, a = x & ((1u << c->s) - 1u);
    *X = mesh_pos4(c->bx, c->dx, k, a, g, g->xmax);
    *Y = mesh_pos4(c->by, c->dy, k, a, g, g->ymax);
}

/* Offsets y0 ss + x0 nch of four pixels. */
FXDI_INLINE uint32x4_t mesh_offsets(uint32x4_t X, uint32x4_t Y, size_t ss, unsigned nch, const unsigned F)
{
    const int32x4_t sh = vdupq_n_s32(-(int)F);
    return vmlaq_n_u32(vmulq_n_u32(vshlq_u32(X, sh), nch), vshlq_u32(Y, sh), (uint32_t)ss);
}

FXDI_INLINE void mesh_loop_neon(const fxdi_mesh_cols *c, uint32_t x, uint32_t n, const uint8_t *src,
                                size_t ss, uint8_t *d, const unsigned nch, const unsigned F)
{
    static const uint32_t k4[4] = {0, 1, 2, 3};
    const uint32_t end = x + n, step = nch == 2u ? 4u : 8u;
    const uint32x4_t fm = vdupq_n_u32((1u << F) - 1u);
    mesh_neon g;
    g.h = vdupq_n_s32(-(int)c->h);
    g.xmax = vdupq_n_s32((int32_t)c->xmax);
    g.ymax = vdupq_n_s32((int32_t)c->ymax);
    g.k = vld1q_u32(k4);
    for (; x < end; x += step, d += step * nch) {
        uint32x4_t X0, Y0, X1, Y1;
        uint32_t o[8];
        unsigned i;
        mesh_group(c, x, &g, &X0, &Y0);
        vst1q_u32(o, mesh_offsets(X0, Y0, ss, nch, F));
        if (nch == 2u) {
            const uint16x4_t fx = vmovn_u32(vandq_u32(X0, fm)), fy = vmovn_u32(vandq_u32(Y0, fm));
            const uint16x4x2_t fxz = vzip_u16(fx, fx), fyz = vzip_u16(fy, fy);
            uint32_t t[4], b[4];
            uint32x4_t tt, tb;
            for (i = 0; i < 4u; i++) {
                t[i] = ld32(src + o[i]);      /* U00 V00 U01 V01 */
                b[i] = ld32(src + o[i] + ss); /* U10 V10 U11 V11 */
            }
            tt = vld1q_u32(t);
            tb = vld1q_u32(b);
            vst1_u8(d, blend8(vreinterpret_u8_u16(vmovn_u32(tt)), vreinterpret_u8_u16(vshrn_n_u32(tt, 16)),
                              vreinterpret_u8_u16(vmovn_u32(tb)), vreinterpret_u8_u16(vshrn_n_u32(tb, 16)),
                              vcombine_u16(fxz.val[0], fxz.val[1]), vcombine_u16(fyz.val[0], fyz.val[1]), F));
            continue;
        }
        mesh_group(c, x + 4u, &g, &X1, &Y1);
        vst1q_u32(o + 4, mesh_offsets(X1, Y1, ss, nch, F));
        if (nch == 1u) {
            uint16_t t[8], b[8];
            uint16x8_t tt, tb;
            for (i = 0; i < 8u; i++) {
                t[i] = (uint16_t)ld16(src + o[i]);
                b[i] = (uint16_t)ld16(src + o[i] + ss);
            }
            tt = vld1q_u16(t);
            tb = vld1q_u16(b);
            vst1_u8(d, blend8(vmovn_u16(tt), vshrn_n_u16(tt, 8), vmovn_u16(tb), vshrn_n_u16(tb, 8),
                              vcombine_u16(vmovn_u32(vandq_u32(X0, fm)), vmovn_u32(vandq_u32(X1, fm))),
                              vcombine_u16(vmovn_u32(vandq_u32(Y0, fm)), vmovn_u32(vandq_u32(Y1, fm))), F));
        } else {
            c34_sample(o, vcombine_u16(vmovn_u32(vandq_u32(X0, fm)), vmovn_u32(vandq_u32(X1, fm))),
                       vcombine_u16(vmovn_u32(vandq_u32(Y0, fm)), vmovn_u32(vandq_u32(Y1, fm))), NULL, NULL, src,
                       ss, d, NULL, nch, F);
        }
    }
}

#define MESH_NEON_KERNEL(name, nch)                                           \
    static FXDI_MESH_KERNEL(name)                                             \
    {                                                                         \
        (void)sw;                                                             \
        (void)sh;                                                             \
        switch (c->F) {                                                       \
        case 5: mesh_loop_neon(c, x, n, src, ss, d, nch, 5); break;           \
        case 6: mesh_loop_neon(c, x, n, src, ss, d, nch, 6); break;           \
        case 7: mesh_loop_neon(c, x, n, src, ss, d, nch, 7); break;           \
        default: mesh_loop_neon(c, x, n, src, ss, d, nch, 8); break;          \
        }                                                                     \
    }

MESH_NEON_KERNEL(mesh_c1_neon, 1u)
MESH_NEON_KERNEL(mesh_c2_neon, 2u)
MESH_NEON_KERNEL(mesh_c3_neon, 3u)
MESH_NEON_KERNEL(mesh_c4_neon, 4u)
#undef MESH_NEON_KERNEL

const fxdi_mesh_set fxdi_mesh_neon = {
    {mesh_c1_neon, mesh_c2_neon, mesh_c3_neon, mesh_c4_neon},
    {8, 4, 8, 8},
    NULL,
};
/* ---- end of the mesh kernels ------------------------------------------------------- */

#else
typedef int fxdi_remap_neon_empty; /* ISO C wants a declaration in every file */
#endif

/* ---- packed 4:2:2 ------------------------------------------------------------------
 * The lane merge of remap_internal.h ("Packed 4:2:2 lanes"): d's bytes of
 * parity off (0 even, 1 odd) from t, 16 at a time (vbsl), the others kept. */
#if FXDI_HAVE_NEON

void fxdi_merge_lane_neon(uint8_t *d, const uint8_t *t, size_t bytes, unsigned off)
{
    const uint8x16_t m = vreinterpretq_u8_u16(vdupq_n_u16(off ? 0xFF00u : 0x00FFu));
    size_t i;
    for (i = 0; i < bytes; i += 16)
        vst1q_u8(d + i, vbslq_u8(m, vld1q_u8(t + i), vld1q_u8(d + i)));
}

#endif /* FXDI_HAVE_NEON: packed 4:2:2 */
