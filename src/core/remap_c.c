/*
 * remap_c.c - the scalar reference kernels and the remap entry points.
 *
 * The arithmetic here is the definition every other kernel reproduces to
 * the bit (see remap.h). Q formats: pixels Q8.0; per-axis weights Q0.F
 * (0..2^F, F = 5..8); one horizontal blend Q8.F (< 2^16); the vertical
 * blend Q8.2F (< 2^24); rounded by + 2^(2F-1) >> 2F. Stored weights: Q0.n
 * summing to 2^n (n = 2F <= 14), accumulator Q8.n (< 2^22), rounded by
 * + 2^(n-1) >> n. All in uint32_t.
 */
#include <string.h>

#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"
#include "le.h"
#include "remap_422.h"
#include "remap_internal.h"

/* A freestanding build (-ffreestanding) turns memcpy into a real call;
 * the builtin keeps each entry load a single 16-bit load. */
#if defined(__GNUC__)
#define FXD_MEMCPY __builtin_memcpy
#else
#define FXD_MEMCPY memcpy
#endif

#if FXD_LITTLE_ENDIAN
static inline uint32_t ld16(const uint8_t *p)
{
    uint16_t v;
    FXD_MEMCPY(&v, p, 2);
    return v;
}
#else
#define ld16 fxdi_le16
#endif

/* One output pixel of nch channels from the 2x2 block at s (row pitch ss). */
static inline void blend_coord(uint8_t *d, const uint8_t *s, size_t ss, unsigned nch,
                               uint32_t fx, uint32_t fy, unsigned F)
{
    const uint32_t one = 1u << F;               /* 1.0 in Q0.F */
    const uint32_t round = 1u << (2u * F - 1u); /* 0.5 in Q8.2F */
    unsigned c;
    for (c = 0; c < nch; c++) {
        uint32_t top = s[c] * (one - fx) + s[c + nch] * fx;           /* Q8.F */
        uint32_t bot = s[ss + c] * (one - fx) + s[ss + c + nch] * fx; /* Q8.F */
        uint32_t acc = top * (one - fy) + bot * fy;                   /* Q8.2F */
        d[c] = (uint8_t)((acc + round) >> (2u * F));                  /* Q8.0 */
    }
}

static inline void put_fill(uint8_t *d, const uint8_t *fill, unsigned nch)
{
    unsigned c;
    for (c = 0; c < nch; c++)
        d[c] = fill[c];
}

/* Coordinate map, u16 entries: x, y in Q(16-F).F; invalid = 0xFFFF. */
static inline void row_coord_u16(const uint8_t *e, uint32_t n, const uint8_t *src, size_t ss,
                                 uint8_t *d, unsigned nch, const uint8_t *fill, unsigned F)
{
    const uint32_t mask = (1u << F) - 1u;
    uint32_t i;
    for (i = 0; i < n; i++, e += 4, d += nch) {
        uint32_t x = ld16(e), y = ld16(e + 2);
        if (x == 0xFFFFu) {
            put_fill(d, fill, nch);
            continue;
        }
        blend_coord(d, src + (size_t)(y >> F) * ss + (size_t)(x >> F) * nch, ss, nch,
                    x & mask, y & mask, F);
    }
}

/* Coordinate map, u24 entries: x, y in Q(24-F).F; invalid = 0xFFFFFF. */
static inline void row_coord_u24(const uint8_t *e, uint32_t n, const uint8_t *src, size_t ss,
                                 uint8_t *d, unsigned nch, const uint8_t *fill, unsigned F)
{
    const uint32_t mask = (1u << F) - 1u;
    uint32_t i;
    for (i = 0; i < n; i++, e += 6, d += nch) {
        uint32_t x = fxdi_le24(e), y = fxdi_le24(e + 3);
        if (x == 0xFFFFFFu) {
            put_fill(d, fill, nch);
            continue;
        }
        blend_coord(d, src + (size_t)(y >> F) * ss + (size_t)(x >> F) * nch, ss, nch,
                    x & mask, y & mask, F);
    }
}

/* Stored weights: u16 x0, y0, then w00 w01 w10 w11 in Q0.n; invalid x0 = 0xFFFF. */
static inline void row_weights(const uint8_t *e, uint32_t n, const uint8_t *src, size_t ss,
                               uint8_t *d, unsigned nch, const uint8_t *fill, unsigned nb)
{
    const uint32_t round = 1u << (nb - 1u); /* 0.5 in Q8.n */
    uint32_t i;
    unsigned c;
    for (i = 0; i < n; i++, e += 12, d += nch) {
        uint32_t x = ld16(e), y = ld16(e + 2);
        uint32_t w00, w01, w10, w11;
        const uint8_t *s;
        if (x == 0xFFFFu) {
            put_fill(d, fill, nch);
            continue;
        }
        w00 = ld16(e + 4);
        w01 = ld16(e + 6);
        w10 = ld16(e + 8);
        w11 = ld16(e + 10);
        s = src + (size_t)y * ss + (size_t)x * nch;
        for (c = 0; c < nch; c++) {
            uint32_t acc = s[c] * w00 + s[c + nch] * w01 + s[ss + c] * w10 +
                           s[ss + c + nch] * w11; /* Q8.n */
            d[c] = (uint8_t)((acc + round) >> nb);
        }
    }
}

/* ---- Kernel selection ------------------------------------------------------
 * One int of process state (see remap.h): written by fxd_remap_set_kernel,
 * read once per row. FXD_KERNEL_AUTO resolves on every read, so nothing is
 * cached and nothing is written behind the caller's back. */
static int kernel_sel = FXD_KERNEL_AUTO;

#if FXDI_HAVE_AVX2
/* CPUID AVX2 and the OS's YMM state (XGETBV): libgcc's and compiler-rt's
 * __builtin_cpu_supports check both. __builtin_cpu_init does the CPUID
 * once (a constructor normally has; it returns at once after). */
static int cpu_has_avx2(void)
{
#if defined(__GNUC__)
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") ? 1 : 0;
#else
    return 0;
#endif
}
#endif

static int kernel_available(int k)
{
    switch (k) {
    case FXD_KERNEL_SCALAR: return 1;
#if FXDI_HAVE_SSE2
    case FXD_KERNEL_SSE2: return 1;
#endif
#if FXDI_HAVE_AVX2
    case FXD_KERNEL_AVX2: return cpu_has_avx2();
#endif
#if FXDI_HAVE_NEON
    case FXD_KERNEL_NEON: return 1;
#endif
    default: return 0;
    }
}

static int kernel_resolve(int k)
{
    if (k != FXD_KERNEL_AUTO)
        return k;
#if FXDI_HAVE_AVX2
    if (cpu_has_avx2())
        return FXD_KERNEL_AVX2;
#endif
#if FXDI_HAVE_SSE2
    return FXD_KERNEL_SSE2;
#elif FXDI_HAVE_NEON
    return FXD_KERNEL_NEON;
#else
    return FXD_KERNEL_SCALAR;
#endif
}

int fxd_remap_set_kernel(fxd_kernel k)
{
    switch (k) {
    case FXD_KERNEL_AUTO:
        break;
    case FXD_KERNEL_SCALAR:
    case FXD_KERNEL_SSE2:
    case FXD_KERNEL_AVX2:
    case FXD_KERNEL_NEON:
        if (!kernel_available((int)k))
            return FXD_E_UNSUPPORTED;
        break;
    default:
        return FXD_E_ARG;
    }
    kernel_sel = (int)k;
    return FXD_OK;
}

fxd_kernel fxd_remap_kernel(void)
{
    return (fxd_kernel)kernel_resolve(kernel_sel);
}

const char *fxd_remap_kernel_name(void)
{
    switch (kernel_resolve(kernel_sel)) {
    case FXD_KERNEL_SSE2: return "sse2";
    case FXD_KERNEL_AVX2: return "avx2";
    case FXD_KERNEL_NEON: return "neon";
    default: return "scalar";
    }
}

const fxdi_mesh_set *fxdi_mesh_kernels(void)
{
    switch (kernel_resolve(kernel_sel)) {
#if FXDI_HAVE_SSE2
    case FXD_KERNEL_SSE2: return &fxdi_mesh_sse2;
#endif
#if FXDI_HAVE_AVX2
    case FXD_KERNEL_AVX2: return &fxdi_mesh_avx2;
#endif
#if FXDI_HAVE_NEON
    case FXD_KERNEL_NEON: return &fxdi_mesh_neon;
#endif
    default: return NULL;
    }
}

#if FXDI_HAVE_SSE2 || FXDI_HAVE_AVX2 || FXDI_HAVE_NEON
/* The SIMD part of a row: runs the selected kernel on the leading multiple
 * of its step and returns how many entries it did (0: all scalar). */
static uint32_t remap_row_simd(const fxd_map_plane *mp, const uint8_t *e, const uint8_t *src,
                               size_t ss, uint8_t *d, unsigned nch, const uint8_t *fill)
{
    const fxdi_kernel_set *ks;
    unsigned f = (unsigned)mp->entry_format - 1u;
    uint32_t n;
    switch (kernel_resolve(kernel_sel)) {
#if FXDI_HAVE_SSE2
    case FXD_KERNEL_SSE2: ks = &fxdi_kernels_sse2; break;
#endif
#if FXDI_HAVE_AVX2
    case FXD_KERNEL_AVX2: ks = &fxdi_kernels_avx2; break;
#endif
#if FXDI_HAVE_NEON
    case FXD_KERNEL_NEON: ks = &fxdi_kernels_neon; break;
#endif
    default: return 0;
    }
    if (f > 2u || nch < 1u || nch > 4u || ks->fn[f][nch - 1u] == NULL || mp->src_width < 2u ||
        mp->src_height < 2u || ss < (size_t)mp->src_width * nch || ss > FXDI_SIMD_MAX_STRIDE)
        return 0;
    n = mp->width & ~(ks->step[f][nch - 1u] - 1u);
    if (n != 0u)
        ks->fn[f][nch - 1u](e, n, src, ss, mp->src_width, mp->src_height, d, fill,
                            f == 2u ? mp->weight_bits : mp->frac_bits);
    return n;
}
#endif

/* One map row into one output row: a SIMD kernel on the leading entries,
 * the scalar reference on the rest (all of them without SIMD). The switch
 * on nch lets the compiler specialise each inline kernel for a constant
 * channel count. */
void fxdi_remap_row(const fxd_map_plane *mp, const uint8_t *e, const uint8_t *src, size_t ss,
                    uint8_t *d, unsigned nch, const uint8_t *fill)
{
    uint32_t n = mp->width;
    const unsigned F = mp->frac_bits;
#if FXDI_HAVE_SSE2 || FXDI_HAVE_AVX2 || FXDI_HAVE_NEON
    {
        uint32_t done = remap_row_simd(mp, e, src, ss, d, nch, fill);
        if (done == n)
            return;
        n -= done;
        e += (size_t)done * mp->entry_size;
        d += (size_t)done * nch;
    }
#endif
#define FXD_ROW_CASES(kernel, arg)                                         \
    switch (nch) {                                                         \
    case 1: kernel(e, n, src, ss, d, 1, fill, arg); break;                 \
    case 2: kernel(e, n, src, ss, d, 2, fill, arg); break;                 \
    case 3: kernel(e, n, src, ss, d, 3, fill, arg); break;                 \
    default: kernel(e, n, src, ss, d, 4, fill, arg); break;                \
    }
    switch (mp->entry_format) {
    case FXD_EFMT_COORD_U16: FXD_ROW_CASES(row_coord_u16, F) break;
    case FXD_EFMT_COORD_U24: FXD_ROW_CASES(row_coord_u24, F) break;
    default: FXD_ROW_CASES(row_weights, mp->weight_bits) break;
    }
#undef FXD_ROW_CASES
}

static int check_plane(const fxd_map_plane *mp, unsigned nch, const uint8_t *src,
                       size_t src_stride, const uint8_t *dst, size_t dst_stride)
{
    if (mp == NULL || mp->type == 0u || mp->entries == NULL || src == NULL || dst == NULL ||
        nch == 0u || nch > 4u)
        return FXD_E_ARG;
    if (src_stride < (size_t)mp->src_width * nch || dst_stride < (size_t)mp->width * nch)
        return FXD_E_STRIDE;
    return FXD_OK;
}

static void run_plane(const fxd_map_plane *mp, unsigned nch, const uint8_t *src,
                      size_t src_stride, uint8_t *dst, size_t dst_stride,
                      const uint8_t *fill, uint32_t y0, uint32_t y1)
{
    uint32_t y;
    if (mp->type == FXD_SECT_MESH) { /* mesh.c: positions from the vertex grid */
        fxdi_mesh_run(mp, nch, src, src_stride, dst, dst_stride, fill, y0, y1);
        return;
    }
    for (y = y0; y < y1; y++)
        fxdi_remap_row(mp, mp->entries + (size_t)y * mp->row_bytes, src, src_stride,
                  dst + (size_t)y * dst_stride, nch, fill);
}

int fxd_remap_plane_u8(const fxd_map_plane *mp, unsigned nch,
                       const uint8_t *src, size_t src_stride,
                       uint8_t *dst, size_t dst_stride,
                       const uint8_t *fill, uint32_t y0, uint32_t y1)
{
    int st = check_plane(mp, nch, src, src_stride, dst, dst_stride);
    if (st != FXD_OK)
        return st;
    if (fill == NULL || y0 >= y1 || y1 > mp->height)
        return FXD_E_ARG;
    run_plane(mp, nch, src, src_stride, dst, dst_stride, fill, y0, y1);
    return FXD_OK;
}

int fxd_remap(const fxd_map *map, const fxd_const_image *src, const fxd_image *dst,
              const fxd_fill *fill, uint32_t y0, uint32_t y1)
{
    fxd_fill f;
    unsigned np, p;
    uint32_t cy0, cy1;
    int st;

    if (map == NULL || src == NULL || dst == NULL || map->full.type == 0u)
        return FXD_E_ARG;
    np = fxd_pixfmt_planes(src->fmt);
    if (np == 0u || src->fmt != dst->fmt)
        return FXD_E_FORMAT;
    if (fxd_pixfmt_is_420(src->fmt) &&
        (map->chroma.type == 0u || FXD_SITING_IS_422(map->chroma_siting)))
        return FXD_E_FORMAT;
    if (src->width != map->src_width || src->height != map->src_height ||
        dst->width != map->out_width || dst->height != map->out_height)
        return FXD_E_SIZE;
    if (y0 >= y1 || y1 > map->out_height)
        return FXD_E_ARG;
    if (fxd_pixfmt_is_422(src->fmt)) /* packed 4:2:2: remap_422.c */
        return fxdi_remap_packed422(map, src, dst, fill, y0, y1);
    for (p = 0; p < np; p++) {
        const fxd_map_plane *mp = p == 0u ? &map->full : &map->chroma;
        st = check_plane(mp, fxd_pixfmt_plane_bpp(src->fmt, p), src->data[p], src->stride[p],
                         dst->data[p], dst->stride[p]);
        if (st != FXD_OK)
            return st;
    }
    f = fill != NULL ? *fill : fxd_fill_default(src->fmt);

    run_plane(&map->full, fxd_pixfmt_plane_bpp(src->fmt, 0), src->data[0], src->stride[0],
              dst->data[0], dst->stride[0], f.v, y0, y1);
    /* Chroma rows [ceil(y0/2), ceil(y1/2)): bands that partition the luma
     * rows partition the chroma rows. */
    cy0 = y0 / 2u + (y0 & 1u);
    cy1 = y1 / 2u + (y1 & 1u);
    if (cy0 >= cy1)
        return FXD_OK;
    if (src->fmt == FXD_PIX_NV12) {
        run_plane(&map->chroma, 2, src->data[1], src->stride[1], dst->data[1], dst->stride[1],
                  f.v + 1, cy0, cy1);
    } else if (src->fmt == FXD_PIX_I420) {
        for (p = 1; p < 3u; p++)
            run_plane(&map->chroma, 1, src->data[p], src->stride[p], dst->data[p],
                      dst->stride[p], f.v + p, cy0, cy1);
    }
    return FXD_OK;
}

int fxd_remap_frame(const fxd_map *map, const fxd_const_image *src, const fxd_image *dst,
                    const fxd_fill *fill)
{
    if (map == NULL)
        return FXD_E_ARG;
    return fxd_remap(map, src, dst, fill, 0, map->out_height);
}
