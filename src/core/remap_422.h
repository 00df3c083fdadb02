/*
 * remap_422.h - packed 4:2:2 (YUYV, UYVY) row kernels: the interface
 * between the dispatch (dispatch.c), the scalar reference (remap_ref.c)
 * and the architecture files (internal to the core).
 *
 * A packed 4:2:2 frame is remapped as two sample lanes of one plane: the
 * luma lane (one sample a pixel, a pixel every 2 bytes) through the map's
 * full plane, the chroma lane (U at +0 and V at +2 of a chroma column, a
 * column every 4 bytes) through its 4:2:2 chroma plane. A lane starts at
 * byte `off` of the row: YUYV luma 0, chroma 1; UYVY luma 1, chroma 0.
 *
 * A lane kernel has the fxdi_row_fn signature and the contract of
 * remap_internal.h, with `src` and `d` the plane's and the output row's
 * first byte (not the lane's) and these differences: kernel L = 2 uv + off
 * (uv 0 luma, 1 chroma) does pixel x (luma) of source row y at
 * src[y ss + 2x + off], chroma column c at src[y ss + 4c + off] (U) and
 * 2 bytes after it (V); output pixel i at d[2i + off], column i at
 * d[4i + off] and d[4i + off + 2]. sw x sh is the lane's plane in pixels or
 * columns. It leaves the other lane's bytes as they were (it may read and
 * rewrite them: the two passes of a row run one after the other) and reads
 * the source only inside the plane's (sh - 1) ss + 2 sw (luma) or 4 sw
 * (chroma) bytes: the lane is read as a plane of 2 (4) interleaved
 * channels, every second one discarded.
 */
#ifndef FXD_CORE_REMAP_422_H
#define FXD_CORE_REMAP_422_H

#include "fxdewarp/image.h"
#include "remap_internal.h"

/* The lane kernels of one architecture: [entry format - 1][lane L]; a
 * NULL kernel means the scalar path; step a power of two. */
typedef fxdi_kernel_set fxdi_kernel_set_422;

/* Names: fxdi_remap_row422_<format>_<lane>_<arch>, lane y0 y1 uv0 uv1 (L 0..3). */
#define FXDI_DECLARE_LANES_422(fmt, arch)                   \
    FXDI_ROW_KERNEL(fxdi_remap_row422_##fmt##_y0_##arch);  \
    FXDI_ROW_KERNEL(fxdi_remap_row422_##fmt##_y1_##arch);  \
    FXDI_ROW_KERNEL(fxdi_remap_row422_##fmt##_uv0_##arch); \
    FXDI_ROW_KERNEL(fxdi_remap_row422_##fmt##_uv1_##arch)

#define FXDI_DECLARE_KERNELS_422(arch)                       \
    extern const fxdi_kernel_set_422 fxdi_kernels_422_##arch; \
    FXDI_DECLARE_LANES_422(coord_u16, arch);                 \
    FXDI_DECLARE_LANES_422(coord_u24, arch);                 \
    FXDI_DECLARE_LANES_422(weights, arch)

#if FXDI_HAVE_SSE2
FXDI_DECLARE_KERNELS_422(sse2);
#endif
#if FXDI_HAVE_AVX2
FXDI_DECLARE_KERNELS_422(avx2);
#endif
#if FXDI_HAVE_NEON
FXDI_DECLARE_KERNELS_422(neon);
#endif

#endif /* FXD_CORE_REMAP_422_H */
