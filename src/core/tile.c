/*
 * tile.c - tile plans (TILES sections, docs/mapfile.md "Tile plans"):
 * the footprint of an output rectangle, the plan's validation, and one
 * tile remapped from a source tile buffer.
 *
 * The tile path gives the bytes of the whole-frame path because it runs
 * the same row dispatch (fxdi_row) on the same positions, moved by
 * the rectangle's origin: a chunk of a tile row is copied into entries on
 * the stack with (x - rx * 2^F, y - ry * 2^F) (whole pixels, the fraction
 * unchanged; x0 - rx, y0 - ry for stored weights; invalid markers kept),
 * and the kernels read the tile buffer as a source plane of the
 * rectangle's size. fxd_map_open() has checked that every valid pixel of
 * a tile reads inside its rectangle, so the kernels' guarantee (the 2x2
 * block inside the source plane) holds for the tile buffer.
 */
#include <string.h>

#include "fxdewarp/mesh.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"
#include "le.h"
#include "remap_internal.h"
#include "spans.h"
#include "tile_internal.h"

#define CHUNK FXD_MESH_CHUNK /* pixels of a tile row per kernel call */

static inline uint32_t min_u32(uint32_t a, uint32_t b)
{
    return a < b ? a : b;
}

/* ---- Footprints ---------------------------------------------------------- */

/* Top-left corners of the 2x2 blocks seen so far: [x0, x1] x [y0, y1]. */
typedef struct bbox {
    uint32_t x0, y0, x1, y1;
} bbox;

static inline void bbox_add(bbox *b, uint32_t x, uint32_t y)
{
    if (x < b->x0)
        b->x0 = x;
    if (x > b->x1)
        b->x1 = x;
    if (y < b->y0)
        b->y0 = y;
    if (y > b->y1)
        b->y1 = y;
}

/* The 2x2 block of a dense entry of a validated plane: 1 and its top-left
 * pixel, or 0 for the invalid marker. */
static inline int dense_block(const fxd_map_plane *mp, const uint8_t *e, uint32_t *bx,
                              uint32_t *by)
{
    const unsigned F = mp->frac_bits;
    switch (mp->entry_format) {
    case FXD_EFMT_COORD_U16:
        if (fxdi_le16(e) == 0xFFFFu)
            return 0;
        *bx = fxdi_le16(e) >> F;
        *by = fxdi_le16(e + 2) >> F;
        return 1;
    case FXD_EFMT_COORD_U24:
        if (fxdi_le24(e) == 0xFFFFFFu)
            return 0;
        *bx = fxdi_le24(e) >> F;
        *by = fxdi_le24(e + 3) >> F;
        return 1;
    default: /* FXD_EFMT_WEIGHTS_U16: integer x0, y0 */
        if (fxdi_le16(e) == 0xFFFFu)
            return 0;
        *bx = fxdi_le16(e);
        *by = fxdi_le16(e + 2);
        return 1;
    }
}

/* The blocks read by pixels [xa, xb) of row y. */
static void row_footprint(const fxd_map_plane *mp, uint32_t y, uint32_t xa, uint32_t xb,
                          bbox *b)
{
    if (mp->type == FXD_SECT_MESH) {
        uint32_t qx[CHUNK], qy[CHUNK], s0, s1, i, n;
        const unsigned F = mp->frac_bits;
        fxdi_span_it it;
        fxdi_span_first(mp, y, &it);
        while (fxdi_span_get(&it, &s0, &s1)) {
            s0 = s0 > xa ? s0 : xa;
            s1 = min_u32(s1, xb);
            for (; s0 < s1; s0 += n) {
                n = min_u32(s1 - s0, CHUNK);
                (void)fxd_mesh_positions(mp, y, s0, n, qx, qy);
                for (i = 0; i < n; i++)
                    bbox_add(b, qx[i] >> F, qy[i] >> F);
            }
        }
    } else {
        const uint8_t *e = mp->entries + (size_t)y * mp->row_bytes + (size_t)xa * mp->entry_size;
        uint32_t x, bx, by;
        for (x = xa; x < xb; x++, e += mp->entry_size)
            if (dense_block(mp, e, &bx, &by))
                bbox_add(b, bx, by);
    }
}

static void footprint(const fxd_map_plane *mp, const fxd_rect *out, fxd_rect *src)
{
    bbox b;
    uint32_t y;
    b.x0 = b.y0 = UINT32_MAX;
    b.x1 = b.y1 = 0;
    for (y = out->y; y < out->y + out->h; y++)
        row_footprint(mp, y, out->x, out->x + out->w, &b);
    if (b.x0 == UINT32_MAX) {
        src->x = src->y = src->w = src->h = 0;
        return;
    }
    src->x = b.x0;
    src->y = b.y0;
    src->w = b.x1 - b.x0 + 2u;
    src->h = b.y1 - b.y0 + 2u;
}

int fxd_map_plane_footprint(const fxd_map_plane *mp, const fxd_rect *out, fxd_rect *src)
{
    if (mp == NULL || out == NULL || src == NULL || mp->type == 0u || mp->entries == NULL ||
        (mp->type == FXD_SECT_MESH && mp->spans == NULL))
        return FXD_E_ARG;
    if (out->w == 0u || out->h == 0u || out->x >= mp->width || out->w > mp->width - out->x ||
        out->y >= mp->height || out->h > mp->height - out->y)
        return FXD_E_ARG;
    footprint(mp, out, src);
    return FXD_OK;
}

/* ---- The plan -------------------------------------------------------------- */

/* Tile t's output rectangle and stored source rectangle. */
static void tile_rects(const fxd_map_plane *mp, uint32_t t, fxd_rect *out, fxd_rect *src)
{
    const uint8_t *r = mp->tiles + (size_t)t * 8u;
    out->x = (t % mp->tiles_x) * mp->tile_w;
    out->y = (t / mp->tiles_x) * mp->tile_h;
    out->w = min_u32(mp->tile_w, mp->width - out->x);
    out->h = min_u32(mp->tile_h, mp->height - out->y);
    src->x = fxdi_le16(r);
    src->y = fxdi_le16(r + 2);
    src->w = fxdi_le16(r + 4);
    src->h = fxdi_le16(r + 6);
}

int fxdi_tiles_open(const uint8_t *base, const fxd_map_section *s, fxd_map_plane *mp)
{
    const uint8_t *p = base + s->offset;
    uint32_t tw, th, nx, ny, n, t, maxw = 0, maxh = 0;

    if (mp->type == 0u || s->frac_bits != 0u || s->weight_bits != 0u ||
        s->entry_format != FXD_EFMT_RECT_U16 || s->entry_size != 8u ||
        s->size < FXD_TILES_HEAD_SIZE)
        return FXD_E_MAP_TILES_PARAM;
    tw = fxdi_le16(p);
    th = fxdi_le16(p + 2);
    if (tw == 0u || th == 0u || tw > mp->width || th > mp->height)
        return FXD_E_MAP_TILES_PARAM;
    nx = (mp->width + tw - 1u) / tw;
    ny = (mp->height + th - 1u) / th;
    if (s->width != nx || s->height != ny ||
        (uint64_t)nx * ny * 8u + FXD_TILES_HEAD_SIZE != s->size)
        return FXD_E_MAP_TILES_PARAM;
    n = nx * ny;
    for (t = 0; t < n; t++) {
        const uint8_t *r = p + FXD_TILES_HEAD_SIZE + (size_t)t * 8u;
        uint32_t x = fxdi_le16(r), y = fxdi_le16(r + 2), w = fxdi_le16(r + 4),
                 h = fxdi_le16(r + 6);
        if (w == 0u || h == 0u) {
            if ((x | y | w | h) != 0u)
                return FXD_E_MAP_TILES_RECT;
            continue;
        }
        if (w < 2u || h < 2u || x + w > mp->src_width || y + h > mp->src_height)
            return FXD_E_MAP_TILES_RECT;
        maxw = w > maxw ? w : maxw;
        maxh = h > maxh ? h : maxh;
    }
    if (fxdi_le16(p + 4) != maxw || fxdi_le16(p + 6) != maxh)
        return FXD_E_MAP_TILES_PARAM;

    mp->tiles = p + FXD_TILES_HEAD_SIZE;
    mp->tile_w = tw;
    mp->tile_h = th;
    mp->tiles_x = nx;
    mp->tiles_y = ny;
    mp->tile_max_w = maxw;
    mp->tile_max_h = maxh;
    for (t = 0; t < n; t++) {
        fxd_rect o, r, f;
        tile_rects(mp, t, &o, &r);
        footprint(mp, &o, &f);
        if (f.w != 0u && (f.x < r.x || f.y < r.y || f.x + f.w > r.x + r.w ||
                          f.y + f.h > r.y + r.h))
            return FXD_E_MAP_TILES_COVER;
    }
    return FXD_OK;
}

int fxdi_tiles_pair(const fxd_map *m)
{
    const fxd_map_plane *l = &m->full, *c = &m->chroma;
    uint32_t sy;
    if (c->type == 0u || (l->tiles == NULL && c->tiles == NULL))
        return FXD_OK;
    if (l->tiles == NULL || c->tiles == NULL)
        return FXD_E_MAP_TILES_PARAM;
    sy = c->height == l->height ? 1u : 2u; /* 4:2:2 chroma keeps every row */
    if (l->tile_w % 2u != 0u || l->tile_h % sy != 0u || c->tile_w != l->tile_w / 2u ||
        c->tile_h != l->tile_h / sy || c->tiles_x != l->tiles_x || c->tiles_y != l->tiles_y)
        return FXD_E_MAP_TILES_PARAM;
    return FXD_OK;
}

static const fxd_map_plane *plan_plane(const fxd_map *map, unsigned plane)
{
    const fxd_map_plane *mp;
    if (map == NULL || plane > FXD_PLANE_CHROMA)
        return NULL;
    mp = plane == FXD_PLANE_CHROMA ? &map->chroma : &map->full;
    return mp->tiles != NULL ? mp : NULL;
}

int fxd_map_tile(const fxd_map *map, unsigned plane, uint32_t t, fxd_rect *out, fxd_rect *src)
{
    const fxd_map_plane *mp = plan_plane(map, plane);
    fxd_rect o, s;
    if (mp == NULL || t >= mp->tiles_x * mp->tiles_y)
        return FXD_E_ARG;
    tile_rects(mp, t, &o, &s);
    if (out != NULL)
        *out = o;
    if (src != NULL)
        *src = s;
    return FXD_OK;
}

/* ---- Remapping a tile ------------------------------------------------------ */

/* Little-endian coordinates of cb bytes (2 or 3). */
static inline uint32_t ld_n(const uint8_t *p, unsigned cb)
{
    return cb == 2u ? fxdi_le16(p) : fxdi_le24(p);
}

static inline void st_n(uint8_t *p, uint32_t v, unsigned cb)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    if (cb == 3u)
        p[2] = (uint8_t)(v >> 16);
}

/* n dense entries at e, moved by the rectangle origin (rx, ry), into out
 * (the same entry format): the whole-pixel part of COORD positions (a
 * shift by F), the x0, y0 of stored weights; markers and weights kept. */
static void move_dense(const fxd_map_plane *mp, const uint8_t *e, uint32_t n, uint8_t *out,
                       uint32_t rx, uint32_t ry)
{
    const unsigned esz = mp->entry_size;
    const unsigned cb = mp->entry_format == FXD_EFMT_COORD_U24 ? 3u : 2u;
    const unsigned sh = mp->entry_format == FXD_EFMT_WEIGHTS_U16 ? 0u : mp->frac_bits;
    const uint32_t all = cb == 3u ? 0xFFFFFFu : 0xFFFFu;
    uint32_t i;
    for (i = 0; i < n; i++, e += esz, out += esz) {
        uint32_t x = ld_n(e, cb), y = ld_n(e + cb, cb);
        memcpy(out, e, esz);
        if (x != all) {
            st_n(out, x - (rx << sh), cb);
            st_n(out + cb, y - (ry << sh), cb);
        }
    }
}

/* Mesh positions of pixels [x, x + n) of row y, moved by (rx, ry), as
 * COORD entries of format pd->entry_format. */
static void move_mesh(const fxd_map_plane *mp, const fxd_map_plane *pd, uint32_t y, uint32_t x,
                      uint32_t n, uint8_t *out, uint32_t rx, uint32_t ry)
{
    uint32_t qx[CHUNK], qy[CHUNK], i;
    const unsigned cb = pd->entry_format == FXD_EFMT_COORD_U16 ? 2u : 3u;
    (void)fxd_mesh_positions(mp, y, x, n, qx, qy);
    for (i = 0; i < n; i++, out += 2u * cb) {
        st_n(out, qx[i] - (rx << mp->frac_bits), cb);
        st_n(out + cb, qy[i] - (ry << mp->frac_bits), cb);
    }
}

/* Pixels [a, b) of row y of the plane (a tile row part), into d, in
 * layout (nch, lane), px bytes a pixel. */
static void tile_run(const fxdi_kernels *k, const fxd_map_plane *mp, fxd_map_plane *pd,
                     uint8_t *buf, uint32_t y, uint32_t a, uint32_t b, const fxd_rect *r,
                     const uint8_t *src, size_t ss, uint8_t *d, unsigned nch, unsigned lane,
                     unsigned px, const uint8_t *fill)
{
    uint32_t n;
    for (; a < b; a += n, d += (size_t)n * px) {
        n = min_u32(b - a, CHUNK);
        if (mp->type == FXD_SECT_MESH)
            move_mesh(mp, pd, y, a, n, buf, r->x, r->y);
        else
            move_dense(mp, mp->entries + (size_t)y * mp->row_bytes + (size_t)a * mp->entry_size,
                       n, buf, r->x, r->y);
        pd->width = n;
        pd->row_bytes = (size_t)n * pd->entry_size;
        fxdi_row(k, pd, buf, src, ss, d, nch, lane, fill);
    }
}

void fxdi_tile_plane(const fxdi_kernels *k, const fxd_map_plane *mp, unsigned nch,
                     unsigned lane, const uint8_t *src, size_t ss, uint8_t *dst, size_t ds,
                     const uint8_t *fill, const fxd_rect *o, const fxd_rect *r)
{
    const unsigned px = lane == 0u ? nch : (lane - 1u) >> 1 ? 4u : 2u;
    uint8_t buf[CHUNK * 12u];
    fxd_map_plane pd; /* a dense plane over the moved entries in buf, reading the tile */
    uint32_t j;

    memset(&pd, 0, sizeof pd);
    pd.type = FXD_SECT_COORD;
    pd.height = 1;
    pd.src_width = r->w;
    pd.src_height = r->h;
    pd.frac_bits = mp->frac_bits;
    pd.weight_bits = mp->weight_bits;
    pd.entries = buf;
    if (mp->type == FXD_SECT_MESH) {
        pd.entry_format = (uint8_t)fxdi_mesh_chunk_format(&pd);
        pd.entry_size = pd.entry_format == FXD_EFMT_COORD_U16 ? 4u : 6u;
        pd.weight_bits = 0;
    } else {
        pd.type = mp->type;
        pd.entry_format = mp->entry_format;
        pd.entry_size = mp->entry_size;
    }

    for (j = 0; j < o->h; j++) {
        const uint32_t y = o->y + j, xb = o->x + o->w;
        uint8_t *d = dst + (size_t)j * ds;
        uint32_t s0, s1, end = o->x;
        fxdi_span_it it;
        if (r->w == 0u) { /* no valid pixel in the tile */
            fxdi_fill_layout(d, o->w, nch, lane, fill);
            continue;
        }
        if (mp->type != FXD_SECT_MESH) {
            tile_run(k, mp, &pd, buf, y, o->x, xb, r, src, ss, d, nch, lane, px, fill);
            continue;
        }
        fxdi_span_first(mp, y, &it);
        while (fxdi_span_get(&it, &s0, &s1)) {
            s0 = s0 > o->x ? s0 : o->x;
            s1 = min_u32(s1, xb);
            if (s0 >= s1)
                continue;
            fxdi_fill_layout(d + (size_t)(end - o->x) * px, s0 - end, nch, lane, fill);
            tile_run(k, mp, &pd, buf, y, s0, s1, r, src, ss, d + (size_t)(s0 - o->x) * px, nch,
                     lane, px, fill);
            end = s1;
        }
        fxdi_fill_layout(d + (size_t)(end - o->x) * px, xb - end, nch, lane, fill);
    }
}

int fxd_remap_tile(const fxd_map *map, uint32_t t, const fxd_const_image *src,
                   const fxd_image *dst, const fxd_fill *fill)
{
    fxd_rect o[2], r[2];
    unsigned np, p;
    fxd_fill f;
    const fxdi_kernels *ks;

    if (map == NULL || src == NULL || dst == NULL || map->full.type == 0u ||
        map->full.tiles == NULL)
        return FXD_E_ARG;
    np = fxd_pixfmt_planes(src->fmt); /* packed 4:2:2 has no tile path */
    if (np == 0u || src->fmt != dst->fmt || fxd_pixfmt_is_422(src->fmt))
        return FXD_E_FORMAT;
    if (np > 1u && map->chroma.type == 0u)
        return FXD_E_FORMAT;
    if (np > 1u && map->chroma.tiles == NULL)
        return FXD_E_ARG;
    if (t >= map->full.tiles_x * map->full.tiles_y)
        return FXD_E_ARG;
    tile_rects(&map->full, t, &o[0], &r[0]);
    if (np > 1u)
        tile_rects(&map->chroma, t, &o[1], &r[1]);
    if (dst->width != o[0].w || dst->height != o[0].h || src->width != r[0].w ||
        src->height != r[0].h)
        return FXD_E_SIZE;
    for (p = 0; p < np; p++) {
        const unsigned k = p == 0u ? 0u : 1u;
        const size_t bpp = fxd_pixfmt_plane_bpp(src->fmt, p);
        if (dst->data[p] == NULL || (r[k].w != 0u && src->data[p] == NULL))
            return FXD_E_ARG;
        if (dst->stride[p] < o[k].w * bpp || (r[k].w != 0u && src->stride[p] < r[k].w * bpp))
            return FXD_E_STRIDE;
    }
    f = fill != NULL ? *fill : fxd_fill_default(src->fmt);
    ks = fxdi_kernels_default();
    /* image plane p through map plane min(p, 1), fill values from f.v[p] */
    for (p = 0; p < np; p++) {
        const unsigned k = p == 0u ? 0u : 1u;
        fxdi_tile_plane(ks, k ? &map->chroma : &map->full, fxd_pixfmt_plane_bpp(src->fmt, p), 0,
                        src->data[p], src->stride[p], dst->data[p], dst->stride[p], f.v + p,
                        &o[k], &r[k]);
    }
    return FXD_OK;
}

/* ---- Image regions ------------------------------------------------------ */

/* Byte offsets of rectangle r's origin in each plane of an image. */
static int region_offsets(fxd_pixfmt fmt, uint32_t w, uint32_t h, const size_t *stride,
                          const fxd_rect *r, size_t *off)
{
    const unsigned np = fxd_pixfmt_planes(fmt);
    unsigned p, sub;
    if (np == 0u)
        return FXD_E_FORMAT;
    if (r == NULL || r->w == 0u || r->h == 0u || r->x >= w || r->w > w - r->x || r->y >= h ||
        r->h > h - r->y)
        return FXD_E_ARG;
    /* chroma subsampled horizontally (4:2:0, packed 4:2:2): an even origin */
    if ((np > 1u || fxd_pixfmt_is_422(fmt)) && ((r->x | (np > 1u ? r->y : 0u)) & 1u) != 0u)
        return FXD_E_ARG;
    for (p = 0; p < np; p++) {
        sub = p > 0u ? 1u : 0u;
        off[p] = (size_t)(r->y >> sub) * stride[p] +
                 (size_t)(r->x >> sub) * fxd_pixfmt_plane_bpp(fmt, p);
    }
    return FXD_OK;
}

int fxd_const_image_region(const fxd_const_image *img, const fxd_rect *r, fxd_const_image *out)
{
    size_t off[FXD_MAX_PLANES] = {0, 0, 0};
    unsigned p;
    int st;
    if (img == NULL || out == NULL)
        return FXD_E_ARG;
    st = region_offsets(img->fmt, img->width, img->height, img->stride, r, off);
    if (st != FXD_OK)
        return st;
    *out = *img;
    out->width = r->w;
    out->height = r->h;
    for (p = 0; p < fxd_pixfmt_planes(img->fmt); p++) {
        if (img->data[p] == NULL)
            return FXD_E_ARG;
        out->data[p] = img->data[p] + off[p];
    }
    return FXD_OK;
}

int fxd_image_region(const fxd_image *img, const fxd_rect *r, fxd_image *out)
{
    fxd_const_image c, v;
    unsigned p;
    int st;
    if (img == NULL || out == NULL)
        return FXD_E_ARG;
    c = fxd_image_const(img);
    st = fxd_const_image_region(&c, r, &v);
    if (st != FXD_OK)
        return st;
    *out = *img;
    out->width = v.width;
    out->height = v.height;
    for (p = 0; p < fxd_pixfmt_planes(img->fmt); p++)
        out->data[p] = img->data[p] + (v.data[p] - c.data[p]);
    return FXD_OK;
}
