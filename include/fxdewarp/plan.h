/*
 * fxdewarp/plan.h - plan once, remap many: a map bound to a pixel format,
 * strides and a kernel (integer only, no heap).
 *
 * fxd_plan_init() does, once, everything a frame needs that does not
 * depend on the pixels: it checks the map against the format and the
 * strides, binds the kernels (row, mesh and packed 4:2:2 lane functions of
 * one architecture, or the scalar reference), and records which source
 * rows each band of output rows reads. fxd_plan_run() then does only the
 * per-pixel work. A plan holds no pointer to pixels and is never written
 * by fxd_plan_run(): threads may share one plan, or use plans with
 * different kernels at the same time (no process state is read).
 *
 * Slice mode (ISP pipelines, a frame processed as it arrives): the plan's
 * band table answers fxd_plan_band_rows(), which source rows an output band
 * needs, without walking the map. A caller can start a band as soon as
 * those rows have arrived and release rows that no later band needs.
 */
#ifndef FXDEWARP_PLAN_H
#define FXDEWARP_PLAN_H

#include <stddef.h>
#include <stdint.h>

#include "fxdewarp/image.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/remap.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Bands of the slice table: output rows are grouped into at most this many
 *  bands of plan->band_h rows (a power of two). */
#define FXD_PLAN_BANDS 128u

/**
 * A plan: caller-owned memory of sizeof(fxd_plan) bytes (a compile-time
 * constant), filled by fxd_plan_init(). Every field but block_w and
 * block_h is read-only for the caller; `map` must stay valid (and
 * unmoved) while the plan is used.
 */
typedef struct fxd_plan {
    const fxd_map *map;
    const void *kernels;                 /* the bound kernel set (internal) */
    fxd_pixfmt fmt;
    fxd_kernel kernel;                   /* the kernel bound, never FXD_KERNEL_AUTO */
    size_t src_stride[FXD_MAX_PLANES];   /* the strides planned for (planes of fmt) */
    size_t dst_stride[FXD_MAX_PLANES];
    uint32_t band_h;                     /* output rows per band, a power of two */
    /* The traversal fxd_plan_run() takes (docs/architecture.md): output
     * blocks of block_w x block_h pixels, left to right in rows of blocks
     * within the band run, when a band's source rows would not stay in
     * cache (FXD_PLAN_CACHE, config.h); block_w 0: whole rows, top to
     * bottom. The one pair of fields a caller may change (0, or even sizes
     * of at least 2; a small build walks rows): the bytes are the same. */
    uint32_t block_w, block_h;
    uint32_t nbands;                     /* ceil(out_height / band_h) <= FXD_PLAN_BANDS */
    /* Source rows band b (output rows [b band_h, (b + 1) band_h)) reads, in
     * rows of the full (luma) plane, all planes together: a 4:2:0 chroma
     * row c counts as luma rows 2c and 2c + 1. first > last: none. */
    uint16_t band_first[FXD_PLAN_BANDS];
    uint16_t band_last[FXD_PLAN_BANDS];
} fxd_plan;

/**
 * Plan remapping frames of format `fmt` through `map`.
 * @param plan        caller-owned, filled on FXD_OK (left unspecified otherwise)
 * @param map         handle from fxd_map_open
 * @param fmt         the pixel format of source and output frames
 * @param src_stride  row pitch in bytes of each plane of the source frames
 *                    (fxd_pixfmt_planes(fmt) entries are read)
 * @param dst_stride  the same for the output frames
 * @param kernel      FXD_KERNEL_AUTO for the fastest this build and CPU offer
 * @return FXD_OK; FXD_E_ARG (NULL, no map); FXD_E_FORMAT (an unknown format,
 *         a 4:2:0 format with a map that has no 4:2:0 chroma section,
 *         YUYV/UYVY with one that has no 4:2:2 chroma section);
 *         FXD_E_STRIDE (a stride below a row's bytes); FXD_E_UNSUPPORTED
 *         (this build or CPU lacks `kernel`, or a SIMD kernel is asked for
 *         with a stride above 32767 bytes, which only the scalar kernel
 *         addresses: FXD_KERNEL_AUTO then binds the scalar one, and
 *         plan->kernel says so); FXD_E_ARG for an unknown kernel value.
 *         The band table is one walk of the map (for a mesh, its positions).
 */
int fxd_plan_init(fxd_plan *plan, const fxd_map *map, fxd_pixfmt fmt, const size_t *src_stride,
                  const size_t *dst_stride, fxd_kernel kernel);

/**
 * Remap output rows [y0, y1) (and their chroma rows, as fxd_remap() does)
 * through the plan: fxd_remap()'s bytes, with the plan's kernel.
 * @return FXD_OK; FXD_E_ARG (NULL, a NULL plane, bad band); FXD_E_FORMAT
 *         (src or dst format is not the plan's); FXD_E_SIZE (sizes differ
 *         from the map's); FXD_E_STRIDE (a stride is not the planned one).
 *         Nothing is written unless FXD_OK is returned.
 */
int fxd_plan_run(const fxd_plan *plan, const fxd_const_image *src, const fxd_image *dst,
                 const fxd_fill *fill, uint32_t y0, uint32_t y1);

/**
 * Source rows that output rows [y0, y1) read (all planes, in full-plane
 * rows), from the band table: exact when y0 and y1 are multiples of
 * plan->band_h (y1 may be out_height), the rows of the bands they touch
 * otherwise. *first > *last when they read no source row (all fill).
 * @return FXD_OK; FXD_E_ARG (NULL, y0 >= y1, y1 > out_height).
 */
int fxd_plan_band_rows(const fxd_plan *plan, uint32_t y0, uint32_t y1, uint32_t *first,
                       uint32_t *last);

/**
 * Slice mode, a line buffer: remap output rows [y0, y1) from a window of
 * the source that holds only its rows [first, first + win->height - 1],
 * in order. The same bytes as fxd_plan_run() on the whole frame, for
 * every map kind and format.
 * @param win    width = the map's source width, height = the rows it holds;
 *               data[p] is the window's first row of plane p: source row
 *               `first`, for 4:2:0 chroma row first / 2 (first even); the
 *               strides are the planned ones
 * @param first  the full-plane source row of the window's first row
 * @return fxd_plan_run()'s statuses; FXD_E_SIZE (the window is not the
 *         source's width or leaves it); FXD_E_ARG (an odd `first` with 4:2:0);
 *         FXD_E_WINDOW (the window lacks rows fxd_plan_band_rows() names for
 *         the band). Nothing is written unless FXD_OK is returned.
 */
int fxd_plan_run_window(const fxd_plan *plan, const fxd_const_image *win, uint32_t first,
                        const fxd_image *dst, const fxd_fill *fill, uint32_t y0, uint32_t y1);

/**
 * Slice mode, a ring buffer: remap output rows [y0, y1) from a ring of
 * N = ring->height rows that holds source row y at ring row y mod N (a
 * sensor's DMA writing each row over the oldest), addressed modulo N: a
 * band may read across the ring's end. The ring holds the source rows
 * [first, first + N - 1] (those below the source's height); rows a band
 * needs (fxd_plan_band_rows()) must be among them. The same bytes as
 * fxd_plan_run() on the whole frame, for every map kind and format.
 * Blocks that lie across the ring's end (rows N - 1 and 0) are read
 * through the scalar reference, pixel by pixel; all others by the plan's
 * kernel.
 * @param ring   width = the map's source width, height = N (any N >= 1;
 *               even for 4:2:0, whose chroma ring is N/2 rows holding
 *               chroma row c at c mod N/2); data[p] is the ring's row 0 of
 *               plane p; the strides are the planned ones
 * @param first  the oldest source row the ring holds
 * @return fxd_plan_run()'s statuses; FXD_E_SIZE (not the source's width,
 *         or `first` past the source); FXD_E_ARG (an odd `first` or N with
 *         4:2:0); FXD_E_WINDOW (the band reads a row outside [first,
 *         first + N - 1]). Nothing is written unless FXD_OK is returned.
 */
int fxd_plan_run_ring(const fxd_plan *plan, const fxd_const_image *ring, uint32_t first,
                      const fxd_image *dst, const fxd_fill *fill, uint32_t y0, uint32_t y1);

/** Name of the plan's kernel: "scalar", "sse2", "avx2" or "neon". */
const char *fxd_plan_kernel_name(const fxd_plan *plan);

#ifdef __cplusplus
}
#endif

#endif /* FXDEWARP_PLAN_H */
