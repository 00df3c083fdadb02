/*
 * dispatch.c - which kernels run: the architectures this build and CPU
 * offer, the set of kernels a plan binds, and one output row through the
 * bound set (libyuv's _Any_ pattern: a SIMD kernel on the leading multiple
 * of its step, the scalar reference of remap_ref.c on the rest).
 *
 * Nothing here is process state: a plan (plan.c) holds the pointer that
 * fxdi_kernels_get() returns, and every row is given it.
 */
#include "fxdewarp/status.h"
#include "remap_422.h"
#include "remap_internal.h"

static const fxdi_kernels k_scalar = { FXD_KERNEL_SCALAR, "scalar", NULL, NULL, NULL };
#if FXDI_HAVE_SSE2
static const fxdi_kernels k_sse2 = { FXD_KERNEL_SSE2, "sse2", &fxdi_kernels_sse2,
                                     &fxdi_mesh_sse2, &fxdi_kernels_422_sse2 };
#endif
#if FXDI_HAVE_AVX2
static const fxdi_kernels k_avx2 = { FXD_KERNEL_AVX2, "avx2", &fxdi_kernels_avx2,
                                     &fxdi_mesh_avx2, &fxdi_kernels_422_avx2 };
#endif
#if FXDI_HAVE_NEON
static const fxdi_kernels k_neon = { FXD_KERNEL_NEON, "neon", &fxdi_kernels_neon,
                                     &fxdi_mesh_neon, &fxdi_kernels_422_neon };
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
/* The SIMD part of a row: kernel [f][i] of set ks on the leading multiple
 * of its step, under the kernels' conditions (remap_internal.h; a source
 * row of the plane is at least px bytes a pixel); returns how many entries
 * it did (0: all scalar). */
static uint32_t row_simd(const fxdi_kernel_set *ks, unsigned i, unsigned px,
                         const fxd_map_plane *mp, const uint8_t *e, const uint8_t *src,
                         size_t ss, uint8_t *d, const uint8_t *fill)
{
    const unsigned f = (unsigned)mp->entry_format - 1u;
    uint32_t n;
    if (ks == NULL || f > 2u || ks->fn[f][i] == NULL || mp->src_width < 2u ||
        mp->src_height < 2u || ss < (size_t)mp->src_width * px || ss > FXDI_SIMD_MAX_STRIDE)
        return 0;
    n = mp->width & ~(ks->step[f][i] - 1u);
    if (n != 0u)
        ks->fn[f][i](e, n, src, ss, mp->src_width, mp->src_height, d, fill,
                     f == 2u ? mp->weight_bits : mp->frac_bits);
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
    if (lane == 0u)
        done = nch >= 1u && nch <= 4u ? row_simd(k->rows, nch - 1u, nch, mp, e, src, ss, d, fill)
                                      : 0u;
    else
        done = row_simd(k->lanes, lane - 1u, px, mp, e, src, ss, d, fill);
    if (done == mp->width)
        return;
    e += (size_t)done * mp->entry_size;
    d += (size_t)done * px;
#else
    (void)k;
#endif
    if (lane == 0u)
        fxdi_ref_row(mp, e, mp->width - done, src, ss, d, nch, fill);
    else
        fxdi_ref_lane(mp, e, mp->width - done, src, ss, d, lane - 1u, fill);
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
