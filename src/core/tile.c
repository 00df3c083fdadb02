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

#define CHUNK FXD_TILE_CHUNK /* pixels of a tile row per kernel call */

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
#if !FXD_NO_MESH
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
        return;
    }
#endif
    {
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

#if FXD_NO_TILES
/* A build without tile plans (config.h) skips TILES sections. */
int fxd_map_tile(const fxd_map *map, unsigned plane, uint32_t t, fxd_rect *out, fxd_rect *src)
{
    (void)map;
    (void)plane;
    (void)t;
    (void)out;
    (void)src;
    return FXD_E_UNSUPPORTED;
}

int fxd_remap_tile(const fxd_map *map, uint32_t t, const fxd_const_image *src,
                   const fxd_image *dst, const fxd_fill *fill)
{
    (void)map;
    (void)t;
    (void)src;
    (void)dst;
    (void)fill;
    return FXD_E_UNSUPPORTED;
}
#else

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

#endif /* FXD_NO_TILES */

/* ---- Remapping a tile ------------------------------------------------------
 * The tile path, which slice mode's window path shares: in a build with
 * either. */
#if !FXD_NO_TILES || !FXD_NO_SLICE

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

/* Rows of the valid entries seen: [lo, hi] (lo > hi: none). */
typedef struct row_range {
    uint32_t lo, hi;
} row_range;

/* n entries at in (esz bytes, coordinates of cb bytes, rows at >> sh)
 * moved by (dx, dy) into out: the coordinates of every entry written
 * (markers kept), the rest of an entry (stored weights) left to the
 * caller; the valid entries' whole-pixel rows added to rr. in may be
 * out. */
#if FXD_SMALL_CODE
static void move_loop(const uint8_t *in, uint8_t *out, uint32_t n, unsigned esz, unsigned cb,
                      unsigned sh, uint32_t dx, uint32_t dy, row_range *rr)
#else
static inline void move_loop(const uint8_t *in, uint8_t *out, uint32_t n, unsigned esz,
                             unsigned cb, unsigned sh, uint32_t dx, uint32_t dy, row_range *rr)
#endif
{
    const uint32_t all = cb == 3u ? 0xFFFFFFu : 0xFFFFu;
    uint32_t i, lo = rr->lo, hi = rr->hi;
#if FXD_LITTLE_ENDIAN && !FXD_SMALL_CODE
    /* x and y as one little-endian word, x in the low cb bytes: valid
     * entries have x >= dx and y >= dy, so nothing borrows across. */
    (void)all;
    if (cb == 3u) {
        const uint64_t d = (uint64_t)dx | ((uint64_t)dy << 24);
        for (i = 0; i < n; i++, in += esz, out += esz) {
            uint32_t w32, row;
            uint16_t w16;
            uint64_t v;
            int ok;
            memcpy(&w32, in, 4); /* two loads, not one through memory */
            memcpy(&w16, in + 4, 2);
            v = (uint64_t)w32 | ((uint64_t)w16 << 32);
            ok = (w32 & 0xFFFFFFu) != 0xFFFFFFu;
            v -= ok ? d : 0u;
            row = ok ? (uint32_t)(v >> 24) >> sh : lo;
            w32 = (uint32_t)v;
            w16 = (uint16_t)(v >> 32);
            memcpy(out, &w32, 4);
            memcpy(out + 4, &w16, 2);
            lo = row < lo ? row : lo;
            hi = ok && row > hi ? row : hi;
        }
    } else {
        const uint32_t d = dx | (dy << 16);
        for (i = 0; i < n; i++, in += esz, out += esz) {
            uint32_t v, row;
            int ok;
            memcpy(&v, in, 4);
            ok = (v & 0xFFFFu) != 0xFFFFu;
            v -= ok ? d : 0u;
            row = ok ? (v >> 16) >> sh : lo;
            memcpy(out, &v, 4);
            lo = row < lo ? row : lo;
            hi = ok && row > hi ? row : hi;
        }
    }
#else
    for (i = 0; i < n; i++, in += esz, out += esz) {
        const uint32_t x = ld_n(in, cb);
        if (x != all) {
            const uint32_t y = ld_n(in + cb, cb) - dy, row = y >> sh;
            st_n(out, x - dx, cb);
            st_n(out + cb, y, cb);
            lo = row < lo ? row : lo;
            hi = row > hi ? row : hi;
        }
    }
#endif
    rr->lo = lo;
    rr->hi = hi;
}

/* n dense entries at e, moved by the rectangle origin (rx, ry), into out
 * (the same entry format): the whole-pixel part of COORD positions (a
 * shift by F), the x0, y0 of stored weights; markers and weights kept.
 * The loop is specialised per entry format; stored weights are copied
 * first. */
static void move_dense(const fxd_map_plane *mp, const uint8_t *e, uint32_t n, uint8_t *out,
                       uint32_t rx, uint32_t ry, row_range *rr)
{
    const unsigned F = mp->frac_bits;
    if (mp->entry_format == FXD_EFMT_WEIGHTS_U16 || !FXD_LITTLE_ENDIAN || FXD_SMALL_CODE)
        memcpy(out, e, (size_t)n * mp->entry_size); /* the weights, the markers */
#if FXD_SMALL_CODE
    {
        const unsigned sh = mp->entry_format == FXD_EFMT_WEIGHTS_U16 ? 0u : F;
        move_loop(e, out, n, mp->entry_size, mp->entry_format == FXD_EFMT_COORD_U24 ? 3u : 2u,
                  sh, rx << sh, ry << sh, rr);
    }
#else
    switch (mp->entry_format) {
    case FXD_EFMT_COORD_U16: move_loop(e, out, n, 4, 2, F, rx << F, ry << F, rr); break;
    case FXD_EFMT_COORD_U24: move_loop(e, out, n, 6, 3, F, rx << F, ry << F, rr); break;
    default: move_loop(e, out, n, 12, 2, 0, rx, ry, rr); break;
    }
#endif
}

#if !FXD_NO_MESH
/* Mesh positions of pixels [x, x + n) of row y, moved by (rx, ry), as
 * COORD entries of format pd->entry_format, their rows added to rr. */
static void move_mesh(const fxd_map_plane *mp, const fxd_map_plane *pd, uint32_t y, uint32_t x,
                      uint32_t n, uint8_t *out, uint32_t rx, uint32_t ry, row_range *rr)
{
    const unsigned F = mp->frac_bits;
    fxdi_mesh_chunk(mp, y, x, n, out, pd->entry_format, rx << F, ry << F);
    move_loop(out, out, n, pd->entry_size, pd->entry_size / 2u, F, 0, 0, rr); /* their rows */
}
#endif

/* ---- Ring buffers ---------------------------------------------------------
 * Slice mode's ring (plan.h): the rectangle's rows are held by a buffer of
 * g->n rows, its first row at buffer row g->s, the next ones after it,
 * wrapping to buffer row 0. With A = n - s rows before the wrap, a block
 * whose rows (relative to the rectangle) are both below A reads at buffer
 * row s + y; both at A or more at buffer row y - A; the row pair A - 1, A
 * straddles the wrap. A chunk's entries are taken in runs on one side,
 * each through the kernel with the base and rows of its side; a
 * straddling block goes through the scalar reference on a 2 x 2 pixel
 * copy. Every pixel gets the arithmetic of the unwrapped source. */

/* The row of an entry's block (relative to the ring's row s), UINT32_MAX
 * for an invalid one. */
static uint32_t ring_row(const fxd_map_plane *pd, const uint8_t *e)
{
    const unsigned cb = pd->entry_format == FXD_EFMT_COORD_U24 ? 3u : 2u;
    if (ld_n(e, cb) == (cb == 3u ? 0xFFFFFFu : 0xFFFFu))
        return UINT32_MAX;
    return ld_n(e + cb, cb) >> (pd->entry_format == FXD_EFMT_WEIGHTS_U16 ? 0u : pd->frac_bits);
}

/* What a tile row part needs: the kernels, the map plane, the dense plane
 * pd over the moved entries in buf, reading the source buffer src (pitch
 * ss) that holds rectangle r (g: held by a ring, or NULL), and the output
 * layout (nch, lane; px bytes a pixel) and fill. */
typedef struct tile_ctx {
    const fxdi_kernels *k;
    const fxd_map_plane *mp;
    fxd_map_plane pd;
    uint8_t *buf;
    const uint8_t *src;
    size_t ss;
    const fxd_rect *r;
    const fxdi_ring *g;
    unsigned nch, lane, px;
    const uint8_t *fill;
} tile_ctx;

/* Entries [i, j) of a ring chunk in c->buf (rows relative to the ring's
 * row s) into d, each through the scalar reference on a 2 x 2 pixel copy
 * of its block from ring rows (s + row) mod n and (s + row + 1) mod n,
 * moved to (0, 0): any block, across the ring's end too. */
static void ring_pixels(tile_ctx *c, uint32_t i, uint32_t j, uint8_t *d)
{
    fxd_map_plane *pd = &c->pd;
    const unsigned esz = pd->entry_size, cb = pd->entry_format == FXD_EFMT_COORD_U24 ? 3u : 2u;
    const unsigned sh = pd->entry_format == FXD_EFMT_WEIGHTS_U16 ? 0u : pd->frac_bits;
    const unsigned px = c->px;
    const uint32_t sw = pd->src_width, h = pd->src_height;
    uint8_t blk[16], e[12];
    pd->width = 1; /* one entry at a time, reading a 2 x 2 pixel plane */
    pd->src_width = pd->src_height = 2;
    for (; i < j; i++) {
        const uint32_t row = ring_row(pd, c->buf + (size_t)i * esz);
        row_range unused = {UINT32_MAX, 0};
        memcpy(e, c->buf + (size_t)i * esz, esz);
        if (row != UINT32_MAX) {
            const uint32_t x = ld_n(e, cb) >> sh, t = (c->g->s + row) % c->g->n;
            const uint8_t *top = c->src + (size_t)x * px;
            memcpy(blk, top + (size_t)t * c->ss, 2u * px);
            memcpy(blk + 2u * px, top + (size_t)(t + 1u < c->g->n ? t + 1u : 0u) * c->ss, 2u * px);
            move_loop(e, e, 1, esz, cb, sh, x << sh, row << sh, &unused);
        }
        fxdi_row(c->k, pd, e, blk, 2u * px, d + (size_t)i * px, c->nch, c->lane, c->fill);
    }
    pd->src_width = sw;
    pd->src_height = h;
}

#if !FXD_SMALL_CODE
/* A chunk of n entries of a ring (rows relative to its row g->s, A = n -
 * s before its end) in runs of entries on one side of the end (invalid
 * ones join any run): a run before it through the kernel from ring row s,
 * one after it through the kernel from ring row 0 (its rows moved up by
 * A, in place), one across it through ring_pixels(). */
static void ring_run(tile_ctx *c, uint32_t n, uint8_t *d)
{
    fxd_map_plane *pd = &c->pd;
    const uint32_t A = c->g->n - c->g->s, h = pd->src_height;
    const unsigned esz = pd->entry_size, cb = pd->entry_format == FXD_EFMT_COORD_U24 ? 3u : 2u;
    const unsigned sh = pd->entry_format == FXD_EFMT_WEIGHTS_U16 ? 0u : pd->frac_bits;
    uint32_t i = 0, j;
    while (i < n) {
        unsigned side = 3u; /* 0 before the end, 1 after it, 2 across it, 3 not yet known */
        uint8_t *e = c->buf + (size_t)i * esz;
        row_range unused = {UINT32_MAX, 0};
        for (j = i; j < n; j++) {
            const uint32_t row = ring_row(pd, c->buf + (size_t)j * esz);
            const unsigned t = row == UINT32_MAX ? 3u : row + 1u < A ? 0u : row >= A ? 1u : 2u;
            if (t != 3u && side != 3u && t != side)
                break;
            side = t != 3u ? t : side;
        }
        pd->width = j - i;
        pd->row_bytes = (size_t)(j - i) * esz;
        pd->src_height = side == 1u ? h - A : A < h ? A : h;
        if (side == 2u)
            ring_pixels(c, i, j, d);
        else {
            if (side == 1u)
                move_loop(e, e, j - i, esz, cb, sh, 0, A << sh, &unused);
            fxdi_row(c->k, pd, e, side == 1u ? c->src : c->src + (size_t)c->g->s * c->ss, c->ss,
                     d + (size_t)i * c->px, c->nch, c->lane, c->fill);
        }
        pd->src_height = h;
        i = j;
    }
}
#endif

/* Pixels [a, b) of row y of the plane (a tile row part) into d. A ring
 * chunk whose blocks all lie before the ring's end runs as from a plain
 * buffer; the others take ring_run() (ring_pixels() in the small build). */
static void tile_run(tile_ctx *c, uint32_t y, uint32_t a, uint32_t b, uint8_t *d)
{
    const fxd_map_plane *mp = c->mp;
    fxd_map_plane *pd = &c->pd;
    const int ring = c->g != NULL && c->g->s != 0u;
    const uint32_t A = ring ? c->g->n - c->g->s : 0u, h = pd->src_height;
    uint32_t n;
    for (; a < b; a += n, d += (size_t)n * c->px) {
        row_range rr = {UINT32_MAX, 0};
        n = min_u32(b - a, CHUNK);
#if !FXD_NO_MESH
        if (mp->type == FXD_SECT_MESH)
            move_mesh(mp, pd, y, a, n, c->buf, c->r->x, c->r->y, &rr);
        else
#endif
            move_dense(mp, mp->entries + (size_t)y * mp->row_bytes + (size_t)a * mp->entry_size,
                       n, c->buf, c->r->x, c->r->y, &rr);
        pd->width = n;
        pd->row_bytes = (size_t)n * pd->entry_size;
        if (ring && rr.lo <= rr.hi && rr.hi + 1u >= A) {
#if FXD_SMALL_CODE
            ring_pixels(c, 0, n, d);
#else
            ring_run(c, n, d);
#endif
            continue;
        }
        if (ring) /* all before the ring's end */
            pd->src_height = A < h ? A : h;
        fxdi_row(c->k, pd, c->buf, ring ? c->src + (size_t)c->g->s * c->ss : c->src, c->ss, d,
                 c->nch, c->lane, c->fill);
        pd->src_height = h;
    }
}

void fxdi_tile_plane(const fxdi_kernels *k, const fxd_map_plane *mp, unsigned nch,
                     unsigned lane, const uint8_t *src, size_t ss, uint8_t *dst, size_t ds,
                     const uint8_t *fill, const fxd_rect *o, const fxd_rect *r,
                     const fxdi_ring *g)
{
    const unsigned px = lane == 0u ? nch : (lane - 1u) >> 1 ? 4u : 2u;
    uint8_t buf[CHUNK * 12u];
    tile_ctx c;
    fxd_map_plane *pd = &c.pd; /* a dense plane over the moved entries in buf, reading the tile */
    uint32_t j;

    c.k = k;
    c.mp = mp;
    c.buf = buf;
    c.src = src;
    c.ss = ss;
    c.r = r;
    c.g = g;
    c.nch = nch;
    c.lane = lane;
    c.px = px;
    c.fill = fill;
    memset(pd, 0, sizeof *pd);
    pd->type = FXD_SECT_COORD;
    pd->height = 1;
    pd->src_width = r->w;
    pd->src_height = r->h;
    pd->frac_bits = mp->frac_bits;
    pd->weight_bits = mp->weight_bits;
    pd->entries = buf;
#if !FXD_NO_MESH
    if (mp->type == FXD_SECT_MESH) {
        pd->entry_format = (uint8_t)fxdi_mesh_chunk_format(pd);
        pd->entry_size = pd->entry_format == FXD_EFMT_COORD_U16 ? 4u : 6u;
        pd->weight_bits = 0;
    } else
#endif
    {
        pd->type = mp->type;
        pd->entry_format = mp->entry_format;
        pd->entry_size = mp->entry_size;
    }

    for (j = 0; j < o->h; j++) {
        const uint32_t y = o->y + j, xb = o->x + o->w;
        uint8_t *d = dst + (size_t)j * ds;
#if !FXD_NO_MESH
        uint32_t s0, s1, end = o->x;
        fxdi_span_it it;
#endif
        if (r->w == 0u) { /* no valid pixel in the tile */
            fxdi_fill_layout(d, o->w, nch, lane, fill);
            continue;
        }
        if (FXD_NO_MESH || mp->type != FXD_SECT_MESH) {
            tile_run(&c, y, o->x, xb, d);
            continue;
        }
#if !FXD_NO_MESH
        fxdi_span_first(mp, y, &it);
        while (fxdi_span_get(&it, &s0, &s1)) {
            s0 = s0 > o->x ? s0 : o->x;
            s1 = min_u32(s1, xb);
            if (s0 >= s1)
                continue;
            fxdi_fill_layout(d + (size_t)(end - o->x) * px, s0 - end, nch, lane, fill);
            tile_run(&c, y, s0, s1, d + (size_t)(s0 - o->x) * px);
            end = s1;
        }
        fxdi_fill_layout(d + (size_t)(end - o->x) * px, xb - end, nch, lane, fill);
#endif
    }
}
#endif /* !FXD_NO_TILES || !FXD_NO_SLICE */

#if !FXD_NO_TILES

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
                        &o[k], &r[k], NULL);
    }
    return FXD_OK;
}

#endif /* !FXD_NO_TILES */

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
