/*
 * fxdewarp/tile.h - tile plans: remapping a frame tile by tile from a
 * small source buffer (an SRAM filled by DMA), integer only.
 *
 * A map may carry, per plane, a TILES section (docs/mapfile.md, "Tile
 * plans"): the output plane cut into tiles of tile_w x tile_h pixels in
 * raster order (the last column and row of tiles may be smaller) and, for
 * each tile, the source rectangle it reads, 2x2 interpolation neighbours
 * included. fxd_map_open() checks that every valid output pixel of every
 * tile reads inside its tile's rectangle, so a firmware loop can be
 *
 *     for (t = 0; t < plan->tiles_x * plan->tiles_y; t++) {
 *         fxd_map_tile(map, FXD_PLANE_FULL, t, &out, &in);
 *         dma_copy_2d(sram, in.w, frame + in.y * pitch + in.x, pitch, in.h);
 *         (wrap sram as src, the output tile as dst)
 *         fxd_remap_tile(map, t, &src, &dst, NULL);
 *     }
 *
 * and produces exactly the bytes of fxd_remap_frame(): the tile path
 * subtracts the rectangle's origin from each source position, keeping the
 * fraction, and runs the same row kernels. A tile with no valid pixel has
 * an empty rectangle (0, 0, 0, 0) and reads nothing.
 */
#ifndef FXDEWARP_TILE_H
#define FXDEWARP_TILE_H

#include <stdint.h>

#include "fxdewarp/image.h"
#include "fxdewarp/mapfile.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A rectangle of a plane, in pixels: [x, x + w) x [y, y + h). */
typedef struct fxd_rect {
    uint32_t x, y, w, h;
} fxd_rect;

/**
 * The tight source rectangle that output rectangle `out` of plane `mp`
 * reads: the bounding box of the 2x2 blocks of its valid pixels (an empty
 * rectangle, all zero, when it has none). Works on every plane kind; a
 * mesh plane's positions are generated as the kernels generate them. The
 * host tools build tile plans with it; fxd_map_open() checks plans with it.
 * @return FXD_OK; FXD_E_ARG when mp has no map or `out` leaves the plane.
 */
int fxd_map_plane_footprint(const fxd_map_plane *mp, const fxd_rect *out, fxd_rect *src);

/**
 * Tile t (raster order, 0 <= t < tiles_x * tiles_y) of a plane's plan:
 * its output rectangle in the plane and the source rectangle it reads.
 * @param plane FXD_PLANE_FULL or FXD_PLANE_CHROMA
 * @return FXD_OK; FXD_E_ARG when the plane has no tile plan or t is out of range.
 */
int fxd_map_tile(const fxd_map *map, unsigned plane, uint32_t t, fxd_rect *out, fxd_rect *src);

/**
 * Remap tile t of a map that has a tile plan.
 * @param src  the source tile buffer: src->fmt = dst->fmt, src->width x
 *             src->height = the full plane's source rectangle of tile t;
 *             plane p holds plane p's source rectangle (fxd_map_tile) at
 *             data[p] with row pitch stride[p]. Nothing is read for an
 *             empty rectangle (data may then be NULL).
 * @param dst  the output tile: dst->width x dst->height = tile t's output
 *             rectangle; its planes as fxd_plane_dims() gives them (for
 *             4:2:0, the chroma tile). fxd_image_region() makes one that
 *             lies inside a whole output frame.
 * @param fill fill values for invalid pixels; NULL for fxd_fill_default()
 * @return FXD_OK; FXD_E_ARG (NULL, t out of range, no tile plan for a
 *         plane the format needs), FXD_E_FORMAT (formats differ, unknown,
 *         packed 4:2:2, which has no tile path yet), FXD_E_SIZE (a size other
 *         than the plan's), FXD_E_STRIDE. Nothing is written unless FXD_OK.
 */
int fxd_remap_tile(const fxd_map *map, uint32_t t, const fxd_const_image *src,
                   const fxd_image *dst, const fxd_fill *fill);

/**
 * A view of rectangle r of `img` (no copy): out's planes point into img's,
 * with img's strides. For 4:2:0 formats r.x and r.y must be even, for
 * packed 4:2:2 r.x.
 * @return FXD_OK; FXD_E_ARG (NULL, r outside the image or empty, an odd
 *         origin where chroma is subsampled), FXD_E_FORMAT (unknown format).
 */
int fxd_image_region(const fxd_image *img, const fxd_rect *r, fxd_image *out);

/** fxd_image_region for a read-only image. */
int fxd_const_image_region(const fxd_const_image *img, const fxd_rect *r, fxd_const_image *out);

#ifdef __cplusplus
}
#endif

#endif /* FXDEWARP_TILE_H */
