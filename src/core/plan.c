/*
 * plan.c - what a plan binds and how a row runs through it: the kernel sets
 * of the architectures this build and CPU offer (fxdi_kernels_get), the
 * process default that the calls without a plan bind, and one output row
 * through a bound set (fxdi_row; libyuv's _Any_ pattern: a SIMD kernel on
 * the leading multiple of its step, the scalar reference of remap_ref.c
 * on the rest).
 *
 * Nothing here but the process default is process state: a plan
 * (remap.c) holds the pointer that fxdi_kernels_get() returns, and every
 * row is given it. Calls down only: remap_ref.c and remap_<arch>.c; mesh.c
 * and tile.c call here, never the other way round.
 */
#include "fxdewarp/status.h"
#include "remap_internal.h"

static const fxdi_kernels k_scalar = { FXD_KERNEL_SCALAR, "scalar", NULL, NULL, NULL, 0 };
#if FXDI_HAVE_SSE2
static const fxdi_kernels k_sse2 = { FXD_KERNEL_SSE2, "sse2", &fxdi_kernels_sse2,
                                     &fxdi_mesh_sse2, fxdi_merge_lane_sse2, 16 };
#endif
#if FXDI_HAVE_AVX2
static const fxdi_kernels k_avx2 = { FXD_KERNEL_AVX2, "avx2", &fxdi_kernels_avx2,
                                     &fxdi_mesh_avx2, fxdi_merge_lane_avx2, 32 };
#endif
#if FXDI_HAVE_NEON
static const fxdi_kernels k_neon = { FXD_KERNEL_NEON, "neon", &fxdi_kernels_neon,
                                     &fxdi_mesh_neon, fxdi_merge_lane_neon, 16 };
#endif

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

const fxdi_kernels *fxdi_kernels_get(fxd_kernel k)
{
    switch (k) {
    case FXD_KERNEL_AUTO:
#if FXDI_HAVE_AVX2
        if (cpu_has_avx2())
            return &k_avx2;
#endif
#if FXDI_HAVE_SSE2
        return &k_sse2;
#elif FXDI_HAVE_NEON
        return &k_neon;
#else
        return &k_scalar;
#endif
    case FXD_KERNEL_SCALAR: return &k_scalar;
#if FXDI_HAVE_SSE2
    case FXD_KERNEL_SSE2: return &k_sse2;
#endif
#if FXDI_HAVE_AVX2
    case FXD_KERNEL_AVX2: return cpu_has_avx2() ? &k_avx2 : NULL;
#endif
#if FXDI_HAVE_NEON
    case FXD_KERNEL_NEON: return &k_neon;
#endif
    default: return NULL;
    }
}

#if FXDI_HAVE_SSE2 || FXDI_HAVE_AVX2 || FXDI_HAVE_NEON
/* The SIMD part of a row: the planar kernel of k for nch channels on the
 * leading multiple of its step (at least `min_step`), under the kernels'
 * conditions (remap_internal.h); returns how many entries it did (0: all
 * scalar) and the kernel in *fn. */
static uint32_t simd_part(const fxdi_kernels *k, unsigned nch, uint32_t min_step,
                          const fxd_map_plane *mp, size_t ss, fxdi_row_fn *fn)
{
    const unsigned f = (unsigned)mp->entry_format - 1u;
    uint32_t step;
    if (k->rows == NULL || f > 2u || k->rows->fn[f][nch - 1u] == NULL || mp->src_width < 2u ||
        mp->src_height < 2u || ss < (size_t)mp->src_width * nch || ss > FXDI_SIMD_MAX_STRIDE)
        return 0;
    *fn = k->rows->fn[f][nch - 1u];
    step = k->rows->step[f][nch - 1u];
    if (step < min_step)
        step = min_step;
    return mp->width & ~(step - 1u);
}

/* A packed 4:2:2 lane, L = 2 uv + off: the lane read as a plane of 2 or 4
 * channels, LANE_CHUNK pixels (columns) at a time through the planar
 * kernel into a buffer, its bytes merged into the output row. */
#define LANE_CHUNK 64u /* at most 256 bytes of stack; a multiple of every step */

static uint32_t lane_simd(const fxdi_kernels *k, const fxd_map_plane *mp, const uint8_t *e,
                          const uint8_t *src, size_t ss, uint8_t *d, unsigned L,
                          const uint8_t *fill)
{
    const unsigned uv = L >> 1, off = L & 1u, nch = uv ? 4u : 2u;
    const unsigned bits = mp->entry_format == FXD_EFMT_WEIGHTS_U16 ? mp->weight_bits
                                                                    : mp->frac_bits;
    uint8_t tmp[LANE_CHUNK * 4u], f4[4];
    fxdi_row_fn fn = NULL;
    uint32_t i, m, n;
    if (k->merge == NULL)
        return 0;
    n = simd_part(k, nch, k->merge_bytes / nch, mp, ss, &fn);
    f4[0] = f4[1] = f4[2] = f4[3] = fill[0]; /* the lane's channels: Y, or U at off, V at off + 2 */
    if (uv)
        f4[off + 2u] = fill[1];
    for (i = 0; i < n; i += m) {
        m = n - i < LANE_CHUNK ? n - i : LANE_CHUNK;
        fn(e + (size_t)i * mp->entry_size, m, src, ss, mp->src_width, mp->src_height, tmp, f4,
           bits);
        k->merge(d + (size_t)i * nch, tmp, (size_t)m * nch, off);
    }
    return n;
}
#endif

void fxdi_row(const fxdi_kernels *k, const fxd_map_plane *mp, const uint8_t *e,
              const uint8_t *src, size_t ss, uint8_t *d, unsigned nch, unsigned lane,
              const uint8_t *fill)
{
    uint32_t done = 0;
#if FXDI_HAVE_SSE2 || FXDI_HAVE_AVX2 || FXDI_HAVE_NEON
    /* bytes a pixel (a chroma column) of the output row and the source row */
    const unsigned px = lane == 0u ? nch : (lane - 1u) >> 1 ? 4u : 2u;
    if (lane != 0u) {
        done = lane_simd(k, mp, e, src, ss, d, lane - 1u, fill);
    } else if (nch >= 1u && nch <= 4u) {
        fxdi_row_fn fn = NULL;
        done = simd_part(k, nch, 1, mp, ss, &fn);
        if (done != 0u)
            fn(e, done, src, ss, mp->src_width, mp->src_height, d, fill,
               mp->entry_format == FXD_EFMT_WEIGHTS_U16 ? mp->weight_bits : mp->frac_bits);
    }
    if (done == mp->width)
        return;
    e += (size_t)done * mp->entry_size;
    d += (size_t)done * px;
#else
    (void)k;
#endif
#if FXD_NO_422
    (void)lane; /* always 0 */
#else
    if (lane != 0u) {
        fxdi_ref_lane(mp, e, mp->width - done, src, ss, d, lane - 1u, fill);
        return;
    }
#endif
    fxdi_ref_row(mp, e, mp->width - done, src, ss, d, nch, fill); /* lane 0 */
}

/* ---- The process default ----------------------------------------------------
 * One int (see remap.h): written by fxd_remap_set_kernel, read once per
 * call by the functions that take no plan. FXD_KERNEL_AUTO resolves on
 * every read, so nothing is cached behind the caller's back. */
static int kernel_sel = FXD_KERNEL_AUTO;

const fxdi_kernels *fxdi_kernels_default(void)
{
    const fxdi_kernels *k = fxdi_kernels_get((fxd_kernel)kernel_sel);
    return k != NULL ? k : &k_scalar;
}

int fxd_remap_set_kernel(fxd_kernel k)
{
    if (k == FXD_KERNEL_AUTO || fxdi_kernels_get(k) != NULL) {
        kernel_sel = (int)k;
        return FXD_OK;
    }
    return k == FXD_KERNEL_SCALAR || k == FXD_KERNEL_SSE2 || k == FXD_KERNEL_AVX2 ||
                   k == FXD_KERNEL_NEON
               ? FXD_E_UNSUPPORTED
               : FXD_E_ARG;
}

fxd_kernel fxd_remap_kernel(void)
{
    return fxdi_kernels_default()->id;
}

const char *fxd_remap_kernel_name(void)
{
    return fxdi_kernels_default()->name;
}
