/*
 * tileplan.c - add a tile plan (TILES sections) to a map file.
 *
 * The map is rewritten: its sections in their order (any old TILES
 * section left out), then a TILES section per plane; the core's map
 * writer (fxdewarp/mapwrite.h) lays the new file out, encodes the plans
 * and stores the CRCs. Each tile's rectangle is the tight footprint the
 * core computes (fxd_map_plane_footprint), the same function
 * fxd_map_open() checks plans with.
 */
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/mapwrite.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"
#include "mapgen_internal.h"

/* The source rectangles of one plane's tw x th output tiles, raster order. */
static int plane_plan(const fxd_map_plane *mp, uint32_t tw, uint32_t th, fxd_rect **out)
{
    const uint32_t nx = (mp->width + tw - 1u) / tw, ny = (mp->height + th - 1u) / th;
    uint32_t t;
    fxd_rect *r = malloc((size_t)nx * ny * sizeof *r);
    if (r == NULL)
        return FXD_E_NOMEM;
    for (t = 0; t < nx * ny; t++) {
        fxd_rect o;
        o.x = (t % nx) * tw;
        o.y = (t / nx) * th;
        o.w = mp->width - o.x < tw ? mp->width - o.x : tw;
        o.h = mp->height - o.y < th ? mp->height - o.y : th;
        (void)fxd_map_plane_footprint(mp, &o, &r[t]);
    }
    *out = r;
    return FXD_OK;
}

int fxd_map_add_tiles(const uint8_t *map, size_t len, uint32_t tile_w, uint32_t tile_h,
                      uint8_t **out, size_t *out_len)
{
    fxd_map m;
    fxd_map_writer w;
    const fxd_map_plane *planes[2];
    fxd_rect *plan[2] = {NULL, NULL};
    uint32_t tw[2], th[2], np, i;
    size_t end = 0;
    void *mem = NULL;
    int st;

    if (out == NULL || out_len == NULL)
        return FXD_E_ARG;
    *out = NULL;
    *out_len = 0;
    st = fxd_map_open(&m, map, len);
    if (st != FXD_OK)
        return st;
    /* Packed 4:2:2 has no tile plans yet: fxd_remap_tile does not take
     * YUYV/UYVY. */
    if (FXD_SITING_IS_422(m.chroma_siting))
        return FXD_E_UNSUPPORTED;
    planes[0] = &m.full;
    planes[1] = &m.chroma;
    np = m.chroma.type != 0u ? 2u : 1u;
    if (tile_w == 0u || tile_h == 0u || tile_w > m.out_width || tile_h > m.out_height ||
        tile_w > 0xFFFFu || tile_h > 0xFFFFu)
        return FXD_E_ARG;
    /* The chroma tile is the luma tile subsampled as the chroma plane is. */
    if (np == 2u && (tile_w % 2u != 0u ||
                     (m.chroma.height != m.full.height && tile_h % 2u != 0u)))
        return FXD_E_ARG;

    for (i = 0; i < np; i++) {
        tw[i] = i == 0u ? tile_w : tile_w / 2u;
        th[i] = i == 0u || m.chroma.height == m.full.height ? tile_h : tile_h / 2u;
        st = plane_plan(planes[i], tw[i], th[i], &plan[i]);
        if (st != FXD_OK)
            goto done;
    }

    /* The map's sections as they are, but an old plan; then the plans. */
    st = fxd_mapw_init(&w, m.out_width, m.out_height, m.src_width, m.src_height,
                       m.chroma_siting);
    if (st == FXD_OK)
        w.version_minor = m.version_minor;
    for (i = 0; st == FXD_OK && i < m.section_count; i++) {
        fxd_map_section s;
        (void)fxd_map_section_get(&m, i, &s);
        if (s.type != FXD_SECT_TILES)
            st = fxd_mapw_add_section(&w, &s, m.base + s.offset);
    }
    for (i = 0; st == FXD_OK && i < np; i++)
        st = fxd_mapw_add_tiles(&w, i == 0u ? FXD_PLANE_FULL : FXD_PLANE_CHROMA, tw[i], th[i],
                                plan[i]);
    if (st == FXD_OK)
        st = fxdi_mapw_alloc_write(&w, &mem, &end);
    if (st == FXD_OK)
        st = fxd_mapw_finish(&w);
    if (st == FXD_OK) {
        *out = mem;
        *out_len = end;
        mem = NULL;
    }
done:
    free(mem);
    free(plan[0]);
    free(plan[1]);
    return st;
}
