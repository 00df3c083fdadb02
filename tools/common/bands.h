/*
 * tools/common/bands.h - one frame over N threads, as row bands.
 *
 * The core starts no thread: it offers the row-band entry point
 * fxd_remap(map, src, dst, fill, y0, y1), and by its contract the bytes of
 * an output row depend only on the map and the source, never on the band
 * that wrote it (for 4:2:0, chroma rows [ceil(y0/2), ceil(y1/2)) are done,
 * so bands that partition the luma rows partition the chroma rows). This
 * pool is the tools' side of that: N - 1 worker threads, created once,
 * that wait on a condition variable until a frame is posted; the calling
 * thread does band 0 itself and then waits for the others. No thread is
 * created, and nothing is allocated, per frame.
 *
 * Band boundaries are even rows (bands_split), so every band does the same
 * number of chroma rows as luma rows / 2, and there are never more bands
 * than ceil(height / 2): a 5-row frame on 7 threads runs 3 bands.
 */
#ifndef FXD_TOOL_BANDS_H
#define FXD_TOOL_BANDS_H

#include <stdint.h>

#include "fxdewarp/image.h"
#include "fxdewarp/mapfile.h"

/** Most threads a pool takes. */
#define BANDS_MAX_THREADS 256u

typedef struct bands_pool bands_pool;

/**
 * Start a pool for `nthreads` threads in all (the caller counts as one, so
 * nthreads - 1 workers are started; 1 starts none).
 * @return FXD_OK; FXD_E_ARG (NULL, nthreads 0 or above BANDS_MAX_THREADS),
 *         FXD_E_NOMEM (allocation or pthread_create failed; errno-free).
 *         On failure *out is NULL and nothing is left running.
 */
int bands_create(bands_pool **out, unsigned nthreads);

/** Stop and join the workers, free the pool. NULL is fine. Not while a
 *  frame is running (the pool is used by one thread at a time). */
void bands_destroy(bands_pool *p);

/** Threads of the pool (the caller included). */
unsigned bands_threads(const bands_pool *p);

/**
 * Rows [*y0, *y1) of band `i` of `nbands` over `height` rows: boundaries
 * at even rows, as equal as even rows allow. Bands 0..nbands-1 partition
 * [0, height) when nbands <= bands_count(height, nbands).
 */
void bands_split(uint32_t height, unsigned nbands, unsigned i, uint32_t *y0, uint32_t *y1);

/** Bands used for `height` rows on `nthreads` threads: min(nthreads, ceil(height / 2)),
 *  at least 1. */
unsigned bands_count(uint32_t height, unsigned nthreads);

/**
 * Remap the whole frame over the pool's bands (arguments as fxd_remap's,
 * fill NULL for the default), concurrently, and return when every band
 * is done: through a plan of the map, format and strides with the process
 * default kernel (kept for the next frames), or fxd_remap where no plan
 * takes the frame. The same bytes either way.
 * @return FXD_OK, or the status of the lowest-numbered band that failed
 *         (FXD_E_ARG for a NULL pool or map).
 */
int bands_remap(bands_pool *p, const fxd_map *map, const fxd_const_image *src,
                const fxd_image *dst, const fxd_fill *fill);

#endif /* FXD_TOOL_BANDS_H */
