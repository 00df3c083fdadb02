/*
 * remap_422.c - packed 4:2:2 (YUYV, UYVY): the scalar reference of the
 * lane kernels (remap_422.h), their dispatch, mesh planes and the
 * fxd_remap() branch of the two formats.
 *
 * The arithmetic gives the bytes of remap_c.c, per sample (see remap.h):
 * pixels Q8.0; per-axis weights Q0.F; the bilinear sum Q8.2F (< 2^24),
 * rounded by + 2^(2F-1) >> 2F; stored weights Q0.n summing to 2^n,
 * accumulator Q8.n, + 2^(n-1) >> n (row_lane has the one exact
 * rewriting). Only the addressing differs: a luma sample every 2 bytes, a
 * chroma column every 4 bytes with V 2 bytes after U. So a packed frame
 * remapped here equals its planar 4:2:2 unpacking remapped plane by plane
 * with the same map planes, repacked (tests/test_core.c checks it).
 */

#include "fxdewarp/mesh.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"
#include "le.h"
#include "remap_422.h"

static void put_fill(uint8_t *d, const uint8_t *fill, unsigned uv)
{
    d[0] = fill[0];
    if (uv)
        d[2] = fill[1];
}

/*
 * The scalar lane kernel, every entry format in one loop (one function:
 * the core's code budget on a Cortex-M4). uv 0: the luma lane, a pixel
 * every 2 bytes, one sample; uv 1: the chroma lane, a column every 4
 * bytes, U at +0 and V at +2. A coordinate entry's per-axis weights
 * fx, fy (Q0.F) become the four products w00 = (2^F - fx)(2^F - fy),
 * w01 = fx (2^F - fy), w10 = (2^F - fx) fy, w11 = fx fy (Q0.2F, <= 2^16),
 * so acc = sum w_ij p_ij (Q8.2F, < 2^24) is exactly remap.h's
 * top (2^F - fy) + bot fy expanded, and (acc + 2^(2F-1)) >> 2F its bytes.
 * Stored weights are used as they are: Q0.n, acc Q8.n, + 2^(n-1) >> n.
 */
static void row_lane(const uint8_t *e, uint32_t n, const uint8_t *src, size_t ss, uint8_t *d,
                     unsigned uv, const uint8_t *fill, unsigned efmt, unsigned F, unsigned nb)
{
    const unsigned ps = uv ? 4u : 2u;
    const unsigned es = efmt == FXD_EFMT_COORD_U16 ? 4u : efmt == FXD_EFMT_COORD_U24 ? 6u : 12u;
    const uint32_t one = 1u << F, mask = one - 1u;
    const unsigned sh = efmt == FXD_EFMT_WEIGHTS_U16 ? nb : 2u * F; /* Q8.sh accumulator */
    uint32_t i;
    unsigned c;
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
            put_fill(d, fill, uv);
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
        for (c = 0; c <= 2u * uv; c += 2u) {
            uint32_t acc = s[c] * w00 + s[c + ps] * w01 + s[ss + c] * w10 +
                           s[ss + c + ps] * w11;                 /* Q8.sh */
            d[c] = (uint8_t)((acc + (1u << (sh - 1u))) >> sh); /* Q8.0, round half up */
        }
    }
}

#if FXDI_HAVE_SSE2 || FXDI_HAVE_AVX2 || FXDI_HAVE_NEON
/* The SIMD part of a lane row: the selected kernel on the leading multiple
 * of its step; returns how many entries it did (0: all scalar). */
static uint32_t row422_simd(const fxd_map_plane *mp, const uint8_t *e, const uint8_t *src,
                            size_t ss, uint8_t *d, unsigned uv, unsigned off,
                            const uint8_t *fill)
{
    const fxdi_kernel_set_422 *ks;
    const unsigned f = (unsigned)mp->entry_format - 1u, L = 2u * uv + off;
    uint32_t n;
    switch (fxd_remap_kernel()) {
#if FXDI_HAVE_SSE2
    case FXD_KERNEL_SSE2: ks = &fxdi_kernels_422_sse2; break;
#endif
#if FXDI_HAVE_AVX2
    case FXD_KERNEL_AVX2: ks = &fxdi_kernels_422_avx2; break;
#endif
#if FXDI_HAVE_NEON
    case FXD_KERNEL_NEON: ks = &fxdi_kernels_422_neon; break;
#endif
    default: return 0;
    }
    if (f > 2u || ks->fn[f][L] == NULL || mp->src_width < 2u || mp->src_height < 2u ||
        ss < (size_t)mp->src_width * (uv ? 4u : 2u) || ss > FXDI_SIMD_MAX_STRIDE)
        return 0;
    n = mp->width & ~(ks->step[f][L] - 1u);
    if (n != 0u)
        ks->fn[f][L](e, n, src, ss, mp->src_width, mp->src_height, d, fill,
                     f == 2u ? mp->weight_bits : mp->frac_bits);
    return n;
}
#endif

/* One lane row (mp->width entries at e) of the plane at src into the
 * output row d: SIMD on the leading entries, the scalar reference on the
 * rest. uv: 0 luma lane, 1 chroma lane; off: the lane's first byte. */
static void row422(const fxd_map_plane *mp, const uint8_t *e, const uint8_t *src, size_t ss,
                   uint8_t *d, unsigned uv, unsigned off, const uint8_t *fill)
{
    uint32_t n = mp->width;
    src += off;
    d += off;
#if FXDI_HAVE_SSE2 || FXDI_HAVE_AVX2 || FXDI_HAVE_NEON
    {
        uint32_t done = row422_simd(mp, e, src - off, ss, d - off, uv, off, fill);
        if (done == n)
            return;
        n -= done;
        e += (size_t)done * mp->entry_size;
        d += (size_t)done * (uv ? 4u : 2u);
    }
#endif
    row_lane(e, n, src, ss, d, uv, fill, mp->entry_format, mp->frac_bits, mp->weight_bits);
}

/* Row y of a mesh lane: positions of FXD_MESH_CHUNK pixels at a time
 * (fxd_mesh_positions, the mesh arithmetic of mesh.h) into COORD u24
 * entries on the stack, pixels outside the row's spans (mapfile.h, SPANS:
 * a row entry or a list of entries, sorted) marked invalid (filled, never
 * read), then the dense lane row. Positions are clamped to (n - 1) 2^F - 1
 * < 2^24 - 1: never the invalid marker. */
static void mesh_row(const fxd_map_plane *mp, uint32_t y, const uint8_t *src, size_t ss,
                     uint8_t *d, unsigned uv, unsigned off, const uint8_t *fill)
{
    uint8_t ent[FXD_MESH_CHUNK * 6u];
    uint32_t qx[FXD_MESH_CHUNK], qy[FXD_MESH_CHUNK];
    fxd_map_plane cp = *mp;
    const uint8_t *sp = mp->spans + (size_t)y * 4u;
    uint32_t e = fxdi_le32(sp), x, i;
    int more = 0; /* list entries after the current span */
    if ((e & FXD_SPAN_MULTI) != 0u) {
        sp = mp->span_list + (size_t)(e & ~FXD_SPAN_MULTI) * 4u;
        e = fxdi_le32(sp);
        sp += 4;
        more = (e & FXD_SPAN_LAST) == 0u;
    }
    cp.entry_format = FXD_EFMT_COORD_U24;
    cp.entry_size = 6;
    for (x = 0; x < mp->width; x += cp.width) {
        cp.width = mp->width - x < FXD_MESH_CHUNK ? mp->width - x : FXD_MESH_CHUNK;
        (void)fxd_mesh_positions(mp, y, x, cp.width, qx, qy);
        for (i = 0; i < cp.width; i++) {
            uint8_t *p = ent + (size_t)i * 6u;
            unsigned k;
            while (more && x + i >= ((e >> 16) & 0x7FFFu)) { /* past this span: the next */
                e = fxdi_le32(sp);
                sp += 4;
                more = (e & FXD_SPAN_LAST) == 0u;
            }
            if (x + i < (e & 0xFFFFu) || x + i >= ((e >> 16) & 0x7FFFu))
                qx[i] = qy[i] = 0xFFFFFFu; /* outside the spans */
            for (k = 0; k < 3u; k++) {
                p[k] = (uint8_t)(qx[i] >> (8u * k));
                p[3u + k] = (uint8_t)(qy[i] >> (8u * k));
            }
        }
        row422(&cp, ent, src, ss, d + (size_t)x * (uv ? 4u : 2u), uv, off, fill);
    }
}

static void run_lane(const fxd_map_plane *mp, const uint8_t *src, size_t ss, uint8_t *dst,
                     size_t ds, unsigned uv, unsigned off, const uint8_t *fill, uint32_t y0,
                     uint32_t y1)
{
    uint32_t y;
    for (y = y0; y < y1; y++) {
        if (mp->type == FXD_SECT_MESH)
            mesh_row(mp, y, src, ss, dst + (size_t)y * ds, uv, off, fill);
        else
            row422(mp, mp->entries + (size_t)y * mp->row_bytes, src, ss, dst + (size_t)y * ds,
                   uv, off, fill);
    }
}

int fxdi_remap_packed422(const fxd_map *map, const fxd_const_image *src, const fxd_image *dst,
                         const fxd_fill *fill, uint32_t y0, uint32_t y1)
{
    /* YUYV: Y at +0, U V at +1 +3; UYVY: U V at +0 +2, Y at +1. */
    const unsigned yo = src->fmt == FXD_PIX_UYVY ? 1u : 0u, co = 1u - yo;
    const fxd_map_plane *cm = &map->chroma;
    fxd_fill f;
    uint8_t cf[2];

    /* (fxd_map_open gives a 4:2:2 siting a ceil(W/2) x H plane-2 chroma map) */
    if (cm->type == 0u || !FXD_SITING_IS_422(map->chroma_siting))
        return FXD_E_FORMAT;
    if (src->data[0] == NULL || dst->data[0] == NULL)
        return FXD_E_ARG;
    /* 4 * ceil(W/2) bytes a row: the chroma plane's width in columns */
    if (src->stride[0] < (size_t)cm->src_width * 4u || dst->stride[0] < (size_t)cm->width * 4u)
        return FXD_E_STRIDE;
    f = fill != NULL ? *fill : fxd_fill_default(src->fmt);
    cf[0] = f.v[1];
    cf[1] = f.v[2];
    run_lane(&map->full, src->data[0], src->stride[0], dst->data[0], dst->stride[0], 0,
             yo, f.v, y0, y1);
    run_lane(cm, src->data[0], src->stride[0], dst->data[0], dst->stride[0], 1, co,
             cf, y0, y1);
    return FXD_OK;
}
