/*
 * tile_internal.h - what mapfile.c needs of tile.c (internal to the core).
 */
#ifndef FXD_CORE_TILE_INTERNAL_H
#define FXD_CORE_TILE_INTERNAL_H

#include <stdint.h>

#include "fxdewarp/mapfile.h"

/* (Only in a build with tile plans, config.h FXD_NO_TILES.) Validate the TILES section `s` of plane `mp` (its map section, spans
 * included, already validated) and fill mp's tile fields: head, grid,
 * rectangles inside the source plane, and every tile's footprint inside
 * its rectangle. Returns FXD_OK or FXD_E_MAP_TILES_*. */
int fxdi_tiles_open(const uint8_t *base, const fxd_map_section *s, fxd_map_plane *mp);

/* A map's luma and chroma plans agree: both or neither, the chroma tile
 * the luma tile subsampled as the chroma plane is, the same grid. */
int fxdi_tiles_pair(const fxd_map *m);

#endif /* FXD_CORE_TILE_INTERNAL_H */
