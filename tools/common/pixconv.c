/*
 * pixconv.c - integer BT.601 conversions and the frame stamp (tool glue).
 */
#include "pixconv.h"

void pix_rgb_to_gray8(const uint8_t *src, size_t src_stride, unsigned nch,
                      uint8_t *dst, size_t dst_stride, uint32_t w, uint32_t h)
{
    uint32_t x, y;
    for (y = 0; y < h; y++) {
        const uint8_t *s = src + (size_t)y * src_stride;
        uint8_t *d = dst + (size_t)y * dst_stride;
        for (x = 0; x < w; x++, s += nch) {
            /* weights Q0.8 (77 + 150 + 29 = 256), rounded by +128 >> 8 */
            d[x] = (uint8_t)((77u * s[0] + 150u * s[1] + 29u * s[2] + 128u) >> 8);
        }
    }
}

void pix_rgba_to_rgb24(const uint8_t *src, size_t src_stride,
                       uint8_t *dst, size_t dst_stride, uint32_t w, uint32_t h)
{
    uint32_t x, y;
    for (y = 0; y < h; y++) {
        const uint8_t *s = src + (size_t)y * src_stride;
        uint8_t *d = dst + (size_t)y * dst_stride;
        for (x = 0; x < w; x++) {
            d[3 * x + 0] = s[4 * x + 0];
            d[3 * x + 1] = s[4 * x + 1];
            d[3 * x + 2] = s[4 * x + 2];
        }
    }
}

fxd_fill pix_fill_video(void)
{
    fxd_fill f = {{16, 128, 128, 0}};
    return f;
}

static uint8_t luma_video(const uint8_t *p)
{
    /* Q0.8 weights, +128 >> 8, then the video-range offset 16 */
    return (uint8_t)(((66u * p[0] + 129u * p[1] + 25u * p[2] + 128u) >> 8) + 16u);
}

void pix_rgb24_to_y(const uint8_t *rgb, uint32_t w, uint32_t h, uint8_t *y)
{
    size_t i, n = (size_t)w * h;
    for (i = 0; i < n; i++)
        y[i] = luma_video(rgb + 3 * i);
}

/* Unrounded chroma terms of the pixel at (x, y), coordinates replicated at
 * the edges: su = -38 R - 74 G + 112 B, sv = 112 R - 94 G - 18 B (Q8.8,
 * each within +-28560). */
static void chroma_terms(const uint8_t *rgb, uint32_t w, uint32_t h, long x, long y,
                         long *su, long *sv)
{
    const uint8_t *p;
    if (x < 0) x = 0;
    if (y < 0) y = 0;
    if (x > (long)w - 1) x = (long)w - 1;
    if (y > (long)h - 1) y = (long)h - 1;
    p = rgb + ((size_t)y * w + (size_t)x) * 3u;
    *su = -38L * p[0] - 74L * p[1] + 112L * p[2];
    *sv = 112L * p[0] - 94L * p[1] - 18L * p[2];
}

void pix_rgb24_to_i420(const uint8_t *rgb, uint32_t w, uint32_t h,
                       fxd_chroma_siting siting, uint8_t *yuv)
{
    static const long tap2[3] = {0, 1, 1}; /* offsets -1, 0, +1 */
    static const long tap3[3] = {1, 2, 1};
    uint32_t cw = w / 2u + (w & 1u), ch = h / 2u + (h & 1u);
    uint8_t *u = yuv + (size_t)w * h;
    uint8_t *v = u + (size_t)cw * ch;
    const long *hx = siting == FXD_SITING_LEFT || siting == FXD_SITING_TOPLEFT ? tap3 : tap2;
    const long *vy = siting == FXD_SITING_TOPLEFT ? tap3 : tap2;
    /* CENTER: 2 x 2 taps offsets (0, +1); LEFT: horizontal (-1, 0, +1) with
     * 1 2 1; TOPLEFT: both axes 1 2 1. Sum of weights W = 4, 8 or 16. */
    unsigned shift = 8u + (hx == tap3 ? 2u : 1u) + (vy == tap3 ? 2u : 1u);
    long wsum = 1L << (shift - 8u);
    uint32_t i, j;

    pix_rgb24_to_y(rgb, w, h, yuv);
    for (j = 0; j < ch; j++) {
        for (i = 0; i < cw; i++) {
            long au = 0, av = 0;
            int dx, dy;
            for (dy = -1; dy <= 1; dy++) {
                for (dx = -1; dx <= 1; dx++) {
                    long wgt = hx[dx + 1] * vy[dy + 1], su, sv;
                    if (wgt == 0)
                        continue;
                    chroma_terms(rgb, w, h, 2L * i + dx, 2L * j + dy, &su, &sv);
                    au += wgt * su;
                    av += wgt * sv;
                }
            }
            /* (sum + W * (128 + 32768)) >> (8 + log2 W) equals
             * ((s + 128) >> 8) + 128 for a flat area, and stays
             * non-negative (|s| <= 28560), so no signed shift. */
            u[(size_t)j * cw + i] = (uint8_t)((au + wsum * 32896L) >> shift);
            v[(size_t)j * cw + i] = (uint8_t)((av + wsum * 32896L) >> shift);
        }
    }
}

unsigned pix_stamp_bits(uint32_t w)
{
    uint32_t n = w / PIX_STAMP_BLOCK;
    return n > 16u ? 16u : (unsigned)n;
}

void pix_stamp_rgb24(uint8_t *rgb, uint32_t w, uint32_t h, unsigned value)
{
    unsigned bits = pix_stamp_bits(w), b;
    uint32_t x, y;
    for (b = 0; b < bits; b++) {
        uint8_t c = (value >> (bits - 1u - b)) & 1u ? 255u : 0u;
        for (y = 0; y < PIX_STAMP_BLOCK && y < h; y++) {
            uint8_t *row = rgb + (size_t)y * w * 3u;
            for (x = b * PIX_STAMP_BLOCK; x < (b + 1u) * PIX_STAMP_BLOCK; x++) {
                row[3 * x + 0] = c;
                row[3 * x + 1] = c;
                row[3 * x + 2] = c;
            }
        }
    }
}
