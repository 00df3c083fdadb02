/*
 * mapgen_internal.h - what the map generators of src/model share (not
 * public): the chroma geometry of a siting. mapgen.c makes the dense kinds,
 * mapgen_mesh.c the mesh kind; the core's map writer (fxdewarp/mapwrite.h)
 * writes the files.
 */
#ifndef FXD_MODEL_MAPGEN_INTERNAL_H
#define FXD_MODEL_MAPGEN_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "fxdewarp/mapfile.h"

/* Luma position of chroma sample (0, 0) for a siting (docs/mapfile.md,
 * "4:2:0 chroma"): chroma sample (i, j) sits at (2i + ox, ky j + oy), with
 * ky = siting_ky(): 2 for 4:2:0, 1 for 4:2:2 (co-sited: ox = oy = 0). */
static inline void siting_offset(fxd_chroma_siting siting, double *ox, double *oy)
{
    *ox = siting == FXD_SITING_CENTER ? 0.5 : 0.0;
    *oy = siting == FXD_SITING_TOPLEFT || siting == FXD_SITING_422 ? 0.0 : 0.5;
}

/* Vertical subsampling of a siting's chroma plane: 1 (4:2:2) or 2. */
static inline unsigned siting_ky(fxd_chroma_siting siting)
{
    return siting == FXD_SITING_422 ? 1u : 2u;
}

/* A siting a map generator accepts: NONE, the three 4:2:0 ones, 4:2:2. */
static inline int siting_valid(fxd_chroma_siting siting)
{
    return (unsigned)siting <= FXD_SITING_TOPLEFT || siting == FXD_SITING_422;
}

/* The chroma plane id of a siting's sections. */
static inline uint32_t siting_plane(fxd_chroma_siting siting)
{
    return siting == FXD_SITING_422 ? FXD_PLANE_CHROMA422 : FXD_PLANE_CHROMA;
}

/* The map w describes laid out in a new buffer (mapgen.c): its size from
 * the writer, a buffer aligned to FXD_MAP_ALIGN (*mem, free() it; NULL on
 * failure), the header and sections written; the caller fills the
 * payloads and calls fxd_mapw_finish. FXD_OK, the writer's status or
 * FXD_E_NOMEM. */
struct fxd_map_writer;
int fxdi_mapw_alloc_write(struct fxd_map_writer *w, void **mem, size_t *len);

#endif /* FXD_MODEL_MAPGEN_INTERNAL_H */
