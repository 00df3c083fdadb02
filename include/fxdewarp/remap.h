/*
 * fxdewarp/remap.h - apply a validated map to an image (integer only).
 *
 * Arithmetic (the scalar reference, reproduced bit for bit by every SIMD
 * kernel): a source position (x, y) in unsigned fixed point with F
 * fraction bits (5 <= F <= 8) splits into the top-left neighbour
 * (x >> F, y >> F) and per-axis weights fx = x & (2^F - 1), fy likewise.
 * With p00 p01 / p10 p11 the 2x2 block (Q8.0):
 *
 *   top = p00 * (2^F - fx) + p01 * fx              Q8.F   (exact, < 2^16)
 *   bot = p10 * (2^F - fx) + p11 * fx              Q8.F
 *   acc = top * (2^F - fy) + bot * fy              Q8.2F  (exact, < 2^24)
 *   out = (acc + 2^(2F-1)) >> 2F                   Q8.0, round half up
 *
 * which equals sum(w_ij * p_ij) with w_ij the products of the per-axis
 * weights: a stored-weights map with n = 2F gives identical bytes. A mesh
 * plane (map format v1.1) computes (x, y) from its vertices as
 * fxdewarp/mesh.h defines, then samples the same way.
 *
 * Every call is a row band [y0, y1) of the output, so a caller can split a
 * frame over cores or DMA tiles. For 4:2:0 formats the chroma rows done
 * are [ceil(y0/2), ceil(y1/2)): bands that partition the luma rows
 * partition the chroma rows too. Packed 4:2:2 (YUYV, UYVY) has no
 * vertical subsampling: a band is the same rows for luma and chroma. The core starts no thread and allocates
 * nothing.
 */
#ifndef FXDEWARP_REMAP_H
#define FXDEWARP_REMAP_H

#include <stdint.h>

#include "fxdewarp/image.h"
#include "fxdewarp/mapfile.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Remap rows [y0, y1) of `dst` from `src` through `map`.
 * @param map   handle from fxd_map_open (read-only)
 * @param src   source frame: format equal to dst's, size map->src_width x src_height
 * @param dst   output frame: size map->out_width x out_height; only rows
 *              [y0, y1) (and their chroma rows) are written
 * @param fill  fill values for invalid output pixels; NULL for fxd_fill_default()
 * @param y0,y1 output row band, 0 <= y0 < y1 <= out_height
 * @return FXD_OK; FXD_E_ARG (NULL, bad band), FXD_E_FORMAT (formats differ, or
 *         a 4:2:0 image with a map that has no 4:2:0 chroma section, a
 *         YUYV/UYVY image with one that has no 4:2:2 chroma section), FXD_E_SIZE
 *         (sizes differ from the map's), FXD_E_STRIDE (stride below a row).
 *         Nothing is written unless FXD_OK is returned.
 */
int fxd_remap(const fxd_map *map, const fxd_const_image *src, const fxd_image *dst,
              const fxd_fill *fill, uint32_t y0, uint32_t y1);

/** Whole-frame convenience: fxd_remap(map, src, dst, fill, 0, out_height). */
int fxd_remap_frame(const fxd_map *map, const fxd_const_image *src, const fxd_image *dst,
                    const fxd_fill *fill);

/**
 * Remap one plane with `nch` interleaved 8-bit channels (1 gray/Y/U/V,
 * 2 NV12 UV, 3 RGB24, 4 RGBA) through one map plane. Rows [y0, y1) of the
 * map plane. The format-named functions of fxd_remap() are built on it.
 * fill holds nch values. Same errors as fxd_remap().
 */
int fxd_remap_plane_u8(const fxd_map_plane *mp, unsigned nch,
                       const uint8_t *src, size_t src_stride,
                       uint8_t *dst, size_t dst_stride,
                       const uint8_t *fill, uint32_t y0, uint32_t y1);

/* ---- Kernel selection ---------------------------------------------------
 * The dense map kinds run through SIMD row kernels where the build and the
 * CPU have them (SSE2 and AVX2 on x86-64, AVX2 detected at run time; NEON
 * on aarch64 and armv7 with NEON), on the leading multiple of the kernel's
 * step of each row, and through the scalar reference on the rest. Every
 * kernel gives exactly the bytes of the scalar one. FXD_NO_SIMD (config.h)
 * builds the scalar kernels only.
 *
 * A plan (fxdewarp/plan.h) binds its own kernel once, at fxd_plan_init():
 * that is the way to choose a kernel per pipeline or per thread. The calls
 * here that take no plan (fxd_remap, fxd_remap_frame, fxd_remap_plane_u8,
 * fxd_remap_tile) use the process default below, one int, FXD_KERNEL_AUTO
 * until changed, read once per call. Set it before starting the threads
 * that remap without plans; changing it while another thread is inside
 * such a call is a data race, though the call still gets a correct kernel.
 *
 * The SIMD kernels address source and output rows with 16-bit multiply-adds,
 * so a plane whose stride exceeds 32767 bytes (an RGBA row above 8191
 * pixels) runs the scalar kernel: a plan reports it (plan->kernel), the
 * calls without a plan take it silently.
 */
typedef enum fxd_kernel {
    FXD_KERNEL_AUTO = 0,   /* the fastest kernel this build and CPU offer (default) */
    FXD_KERNEL_SCALAR = 1, /* the C reference, everywhere */
    FXD_KERNEL_SSE2 = 2,   /* x86-64 */
    FXD_KERNEL_AVX2 = 3,   /* x86-64 with AVX2 (CPUID and OS support checked) */
    FXD_KERNEL_NEON = 4    /* aarch64, armv7 built with NEON */
} fxd_kernel;

/**
 * Select the kernels of every later remap call that takes no plan.
 * @return FXD_OK; FXD_E_UNSUPPORTED when this build or CPU lacks kernel k
 *         (the selection is then unchanged); FXD_E_ARG for an unknown value.
 */
int fxd_remap_set_kernel(fxd_kernel k);

/** The kernel remap calls use now: the selection with FXD_KERNEL_AUTO
 *  resolved (never FXD_KERNEL_AUTO). */
fxd_kernel fxd_remap_kernel(void);

/** Name of fxd_remap_kernel(): "scalar", "sse2", "avx2" or "neon". */
const char *fxd_remap_kernel_name(void);

#ifdef __cplusplus
}
#endif

#endif /* FXDEWARP_REMAP_H */
