/*
 * tileplan.c - add a tile plan (TILES sections) to a map file.
 *
 * The map is rewritten: header, section table one or two descriptors
 * longer, the old sections in their order (any old TILES section left
 * out), then a TILES section per plane, each at the next multiple of 16;
 * both CRCs recomputed. Each tile's rectangle is the tight footprint the
 * core computes (fxd_map_plane_footprint), the same function
 * fxd_map_open() checks plans with.
 */
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/model.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"
#include "mapgen_internal.h"

static uint32_t rd32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}

/* The TILES payload of one plane for tw x th output tiles: head + rects. */
static int plane_plan(const fxd_map_plane *mp, uint32_t tw, uint32_t th, uint8_t **out,
                      uint32_t *size, uint32_t *nx, uint32_t *ny)
{
    uint32_t t, n, maxw = 0, maxh = 0;
    uint8_t *p;
    *nx = (mp->width + tw - 1u) / tw;
    *ny = (mp->height + th - 1u) / th;
    n = *nx * *ny;
    *size = FXD_TILES_HEAD_SIZE + 8u * n;
    p = malloc(*size);
    if (p == NULL)
        return FXD_E_NOMEM;
    for (t = 0; t < n; t++) {
        fxd_rect o, r;
        o.x = (t % *nx) * tw;
        o.y = (t / *nx) * th;
        o.w = mp->width - o.x < tw ? mp->width - o.x : tw;
        o.h = mp->height - o.y < th ? mp->height - o.y : th;
        (void)fxd_map_plane_footprint(mp, &o, &r);
        put_u16(p + FXD_TILES_HEAD_SIZE + 8u * t, r.x);
        put_u16(p + FXD_TILES_HEAD_SIZE + 8u * t + 2u, r.y);
        put_u16(p + FXD_TILES_HEAD_SIZE + 8u * t + 4u, r.w);
        put_u16(p + FXD_TILES_HEAD_SIZE + 8u * t + 6u, r.h);
        maxw = r.w > maxw ? r.w : maxw;
        maxh = r.h > maxh ? r.h : maxh;
    }
    put_u16(p, tw);
    put_u16(p + 2, th);
    put_u16(p + 4, maxw);
    put_u16(p + 6, maxh);
    *out = p;
    return FXD_OK;
}

int fxd_map_add_tiles(const uint8_t *map, size_t len, uint32_t tile_w, uint32_t tile_h,
                      uint8_t **out, size_t *out_len)
{
    fxd_map m;
    const fxd_map_plane *planes[2];
    uint8_t *plan[2] = {NULL, NULL}, *buf;
    uint32_t psize[2], pnx[2], pny[2], keep[FXD_MAX_SECTIONS], nkeep = 0, np, i, nsect;
    uint64_t off;
    void *mem;
    int st;

    if (out == NULL || out_len == NULL)
        return FXD_E_ARG;
    *out = NULL;
    *out_len = 0;
    st = fxd_map_open(&m, map, len);
    if (st != FXD_OK)
        return st;
    /* Packed 4:2:2 has no tile plans yet: fxd_remap_tile does not take
     * YUYV/UYVY (and the plans below would name chroma plane 1, not 2). */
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
        uint32_t tw = i == 0u ? tile_w : tile_w / 2u;
        uint32_t th = i == 0u || m.chroma.height == m.full.height ? tile_h : tile_h / 2u;
        st = plane_plan(planes[i], tw, th, &plan[i], &psize[i], &pnx[i], &pny[i]);
        if (st != FXD_OK)
            goto done;
    }
    for (i = 0; i < m.section_count; i++) {
        fxd_map_section s;
        (void)fxd_map_section_get(&m, i, &s);
        if (s.type != FXD_SECT_TILES)
            keep[nkeep++] = i;
    }
    nsect = nkeep + np;
    st = FXD_E_OVERFLOW;
    if (nsect > FXD_MAX_SECTIONS)
        goto done;

    /* Layout: header, table, kept sections, plans. */
    off = align_up(FXD_MAP_HEADER_SIZE + (uint64_t)nsect * FXD_MAP_SECTION_ENTRY_SIZE);
    for (i = 0; i < nkeep; i++) {
        fxd_map_section s;
        (void)fxd_map_section_get(&m, keep[i], &s);
        off = align_up(off + s.size);
    }
    for (i = 0; i < np; i++)
        off = align_up(off + psize[i]);
    if (off > 0xFFFFFFFFu)
        goto done;
    st = FXD_E_NOMEM;
    if (posix_memalign(&mem, FXD_MAP_ALIGN, (size_t)off) != 0)
        goto done;
    buf = mem;
    memset(buf, 0, (size_t)off);
    memcpy(buf, map, FXD_MAP_HEADER_SIZE);
    put_u32(buf + FXD_MAP_OFF_FSIZE, (uint32_t)off);
    put_u32(buf + FXD_MAP_OFF_NSECT, nsect);
    put_u32(buf + FXD_MAP_OFF_SECT_OFF, FXD_MAP_HEADER_SIZE);

    off = align_up(FXD_MAP_HEADER_SIZE + (uint64_t)nsect * FXD_MAP_SECTION_ENTRY_SIZE);
    for (i = 0; i < nsect; i++) {
        uint8_t *d = buf + FXD_MAP_HEADER_SIZE + i * FXD_MAP_SECTION_ENTRY_SIZE;
        if (i < nkeep) {
            const uint8_t *sd = map + m.section_table + keep[i] * FXD_MAP_SECTION_ENTRY_SIZE;
            uint32_t so = rd32(sd + FXD_MAP_SOFF_OFFSET), ssz = rd32(sd + FXD_MAP_SOFF_SIZE);
            memcpy(d, sd, FXD_MAP_SECTION_ENTRY_SIZE);
            put_u32(d + FXD_MAP_SOFF_OFFSET, (uint32_t)off);
            memcpy(buf + off, map + so, ssz);
            off = align_up(off + ssz);
        } else {
            uint32_t k = i - nkeep;
            put_u32(d + FXD_MAP_SOFF_TYPE, FXD_SECT_TILES);
            put_u16(d + FXD_MAP_SOFF_PLANE, k == 0u ? FXD_PLANE_FULL : FXD_PLANE_CHROMA);
            put_u32(d + FXD_MAP_SOFF_OFFSET, (uint32_t)off);
            put_u32(d + FXD_MAP_SOFF_SIZE, psize[k]);
            put_u32(d + FXD_MAP_SOFF_WIDTH, pnx[k]);
            put_u32(d + FXD_MAP_SOFF_HEIGHT, pny[k]);
            d[FXD_MAP_SOFF_EFMT] = FXD_EFMT_RECT_U16;
            d[FXD_MAP_SOFF_ESIZE] = 8;
            memcpy(buf + off, plan[k], psize[k]);
            off = align_up(off + psize[k]);
        }
    }
    put_u32(buf + FXD_MAP_OFF_PAYLOAD_CRC,
            fxd_crc32(0, buf + FXD_MAP_HEADER_SIZE, (size_t)off - FXD_MAP_HEADER_SIZE));
    put_u32(buf + FXD_MAP_OFF_HEADER_CRC, fxd_crc32(0, buf, FXD_MAP_OFF_HEADER_CRC));
    *out = buf;
    *out_len = (size_t)off;
    st = FXD_OK;
done:
    free(plan[0]);
    free(plan[1]);
    return st;
}
