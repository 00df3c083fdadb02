/*
 * test_tiles.c - tile plans (TILES sections) and the tile-by-tile path.
 *
 * Every map kind (dense coordinates u16 and u24, stored weights, mesh),
 * every pixel format, lens maps with invalid areas and maps of random
 * positions, many tile sizes, every row kernel the build and CPU have:
 * the frame remapped tile by tile, each tile from its own source buffer
 * of exactly the rectangle's size (so the sanitizer build catches a read
 * outside it), equals fxd_remap_frame() byte for byte. Then: the plan's
 * rectangles are the tight footprints (checked against a footprint the
 * test computes itself), one tampered field per validation status, every
 * truncation, the argument checks, the largest source tile of case A
 * with 64 x 32 output tiles, and fxd-map's --tile-plan and tiles command.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/run.h"
#include "common/testutil.h"
#include "fxdewarp/io.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/mesh.h"
#include "fxdewarp/model.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- Maps under test ------------------------------------------------------ */

enum { K_COORD16, K_COORD24, K_WEIGHTS, K_MESH, K_MESH_S2, K_KINDS };

/* Random source positions, a fixed function of (u, v), some invalid. */
typedef struct rnd_ctx {
    uint32_t sw, sh, seed;
} rnd_ctx;

static uint32_t hash3(uint32_t a, uint32_t b, uint32_t c)
{
    uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u ^ c * 0xC2B2AE3Du;
    h ^= h >> 15;
    h *= 0x2C1B3C6Du;
    h ^= h >> 12;
    return h;
}

static int rnd_fn(void *ctx, double u, double v, double *sx, double *sy)
{
    const rnd_ctx *c = ctx;
    uint32_t iu = (uint32_t)(u * 4.0 + 8.0), iv = (uint32_t)(v * 4.0 + 8.0);
    uint32_t h = hash3(iu, iv, c->seed);
    if (h % 7u == 0u)
        return 0;
    /* Mostly a smooth warp, sometimes a jump anywhere in the frame. */
    if (h % 5u == 0u) {
        *sx = (double)(hash3(h, 1, c->seed) % (c->sw * 16u)) / 16.0 - 0.4;
        *sy = (double)(hash3(h, 2, c->seed) % (c->sh * 16u)) / 16.0 - 0.4;
    } else {
        *sx = 0.5 * u + 0.1 * v + 3.3;
        *sy = 0.2 * u + 0.7 * v + 1.9;
    }
    return 1;
}

typedef struct lens_case {
    fxd_lens lens;
    fxd_view view;
} lens_case;

static void lens_case_init(lens_case *c, uint32_t sw, uint32_t sh, double radius,
                           uint32_t ow, uint32_t oh, double hfov_deg, double yaw_deg)
{
    assert_int_equal(fxd_lens_init_circle(&c->lens, FXD_PROJ_EQUIDISTANT, sw, sh,
                                          (sw - 1) / 2.0, (sh - 1) / 2.0, radius, M_PI),
                     FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&c->view, ow, oh, hfov_deg * M_PI / 180),
                     FXD_OK);
    assert_int_equal(fxd_view_orient(&c->view, FXD_MOUNT_WALL, yaw_deg * M_PI / 180,
                                     -0.2, 0.1),
                     FXD_OK);
}

/* A map of kind k, with chroma when `chroma`: from a lens (lens != NULL)
 * or from random positions. */
static uint8_t *make_map(int k, int chroma, const lens_case *lc, uint32_t ow, uint32_t oh,
                         uint32_t sw, uint32_t sh, uint32_t seed, size_t *len)
{
    uint8_t *buf = NULL;
    rnd_ctx rc;
    fxd_lens_view lv;
    fxd_coord_fn fn = lc != NULL ? fxd_lens_view_coord : rnd_fn;
    void *ctx;
    rc.sw = sw;
    rc.sh = sh;
    rc.seed = seed;
    lv.lens = lc != NULL ? &lc->lens : NULL;
    lv.view = lc != NULL ? &lc->view : NULL;
    ctx = lc != NULL ? (void *)&lv : (void *)&rc;
    if (k == K_MESH || k == K_MESH_S2) {
        fxd_mesh_opts o = fxd_mesh_opts_default();
        o.siting = chroma ? FXD_SITING_CENTER : FXD_SITING_NONE;
        if (k == K_MESH_S2) {
            o.step = 2;
            o.frac_bits = 5;
            o.vertex_format = FXD_EFMT_VERTEX_S24;
        }
        assert_int_equal(fxd_mapgen_mesh(ow, oh, sw, sh, fn, ctx, &o, &buf, len, NULL), FXD_OK);
    } else {
        fxd_mapgen_opts o = fxd_mapgen_opts_default();
        o.siting = chroma ? FXD_SITING_LEFT : FXD_SITING_NONE;
        o.frac_bits = k == K_COORD16 ? 5u : k == K_WEIGHTS ? 6u : 8u;
        o.kind = k == K_WEIGHTS ? FXD_KIND_WEIGHTS : FXD_KIND_COORD;
        if (k == K_COORD24)
            o.entry_format = FXD_EFMT_COORD_U24;
        assert_int_equal(fxd_mapgen_build(ow, oh, sw, sh, fn, ctx, &o, &buf, len), FXD_OK);
    }
    return buf;
}

static uint8_t *with_tiles(const uint8_t *map, size_t len, uint32_t tw, uint32_t th,
                           size_t *tlen)
{
    uint8_t *t = NULL;
    assert_int_equal(fxd_map_add_tiles(map, len, tw, th, &t, tlen), FXD_OK);
    return t;
}

/* ---- The tile loop -------------------------------------------------------- */

/* Remap the whole frame tile by tile: each tile's source copied into its
 * own exactly sized buffer (rows padded by `pad` bytes). */
static void remap_tiled(const fxd_map *m, const fxd_const_image *src, const fxd_image *dst,
                        size_t pad)
{
    const uint32_t n = m->full.tiles_x * m->full.tiles_y;
    const unsigned np = fxd_pixfmt_planes(src->fmt);
    uint32_t t;
    for (t = 0; t < n; t++) {
        fxd_rect o, r[2];
        fxd_const_image ts;
        fxd_image td;
        uint8_t *mem[FXD_MAX_PLANES] = {NULL, NULL, NULL};
        unsigned p;
        assert_int_equal(fxd_map_tile(m, FXD_PLANE_FULL, t, &o, &r[0]), FXD_OK);
        if (np > 1u)
            assert_int_equal(fxd_map_tile(m, FXD_PLANE_CHROMA, t, NULL, &r[1]), FXD_OK);
        memset(&ts, 0, sizeof ts);
        ts.fmt = src->fmt;
        ts.width = r[0].w;
        ts.height = r[0].h;
        for (p = 0; p < np; p++) {
            const fxd_rect *rp = &r[p == 0u ? 0 : 1];
            const size_t bpp = fxd_pixfmt_plane_bpp(src->fmt, p);
            const size_t row = rp->w * bpp, stride = row + pad;
            uint32_t y;
            if (rp->w == 0u)
                continue;
            mem[p] = malloc(stride * (rp->h - 1u) + row);
            assert_non_null(mem[p]);
            /* row padding the kernels may load but never use: garbage */
            memset(mem[p], 0xC3 ^ (int)(pad * 37u), stride * (rp->h - 1u) + row);
            for (y = 0; y < rp->h; y++)
                memcpy(mem[p] + y * stride,
                       src->data[p] + (size_t)(rp->y + y) * src->stride[p] + rp->x * bpp, row);
            ts.data[p] = mem[p];
            ts.stride[p] = stride;
        }
        assert_int_equal(fxd_image_region(dst, &o, &td), FXD_OK);
        assert_int_equal(fxd_remap_tile(m, t, &ts, &td, NULL), FXD_OK);
        for (p = 0; p < np; p++)
            free(mem[p]);
    }
}

static const fxd_pixfmt formats[] = {FXD_PIX_GRAY8, FXD_PIX_RGB24, FXD_PIX_RGBA, FXD_PIX_NV12,
                                     FXD_PIX_I420};

/* Tiled equals whole frame for one map with a plan, every kernel. */
static void check_map(const uint8_t *map, size_t len, fxd_pixfmt fmt, tu_rng *rng)
{
    fxd_map m;
    tu_image src, whole, tiled;
    int k;
    assert_int_equal(fxd_map_open(&m, map, len), FXD_OK);
    tu_image_alloc(&src, fmt, m.src_width, m.src_height, tu_rng_below(rng, 5));
    tu_image_randomize(&src, rng);
    tu_image_alloc(&whole, fmt, m.out_width, m.out_height, 3);
    tu_image_alloc(&tiled, fmt, m.out_width, m.out_height, 1);
    for (k = FXD_KERNEL_SCALAR; k <= FXD_KERNEL_NEON; k++) {
        fxd_const_image s = fxd_image_const(&src.img);
        if (fxd_remap_set_kernel((fxd_kernel)k) != FXD_OK)
            continue;
        assert_int_equal(fxd_remap_frame(&m, &s, &whole.img, NULL), FXD_OK);
        remap_tiled(&m, &s, &tiled.img, tu_rng_below(rng, 3));
        if (!tu_image_equal(&whole.img, &tiled.img))
            fail_msg("tiled output differs: %s, kernel %s, tiles %ux%u, map %ux%u <- %ux%u",
                     fxd_pixfmt_name(fmt), fxd_remap_kernel_name(), m.full.tile_w,
                     m.full.tile_h, m.out_width, m.out_height, m.src_width, m.src_height);
        assert_true(tu_image_guards_ok(&tiled));
    }
    assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_AUTO), FXD_OK);
    tu_image_free(&src);
    tu_image_free(&whole);
    tu_image_free(&tiled);
}

static void test_tiled_equals_frame(void **state)
{
    tu_rng rng;
    lens_case lc;
    unsigned f, k, src_kind, n = 0;
    (void)state;
    tu_rng_seed(&rng, 51);
    lens_case_init(&lc, 97, 81, 40, 61, 45, 100, 25);
    for (src_kind = 0; src_kind < 2; src_kind++)
        for (k = 0; k < K_KINDS; k++)
            for (f = 0; f < sizeof formats / sizeof formats[0]; f++) {
                const int chroma = fxd_pixfmt_planes(formats[f]) > 1u;
                size_t len, tlen;
                uint8_t *map = make_map((int)k, chroma, src_kind == 0 ? &lc : NULL, 61, 45, 97,
                                        81, 7u + k, &len);
                static const uint32_t sizes[][2] = {{1, 1}, {7, 5}, {16, 16}, {64, 32},
                                                    {61, 45}, {2, 44}, {60, 2}, {8, 4}};
                unsigned i;
                for (i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
                    uint32_t tw = sizes[i][0] < 61u ? sizes[i][0] : 61u;
                    uint32_t th = sizes[i][1] < 45u ? sizes[i][1] : 45u;
                    uint8_t *tm;
                    if (chroma && (tw % 2u != 0u || th % 2u != 0u))
                        continue;
                    tm = with_tiles(map, len, tw, th, &tlen);
                    check_map(tm, tlen, formats[f], &rng);
                    free(tm);
                    n++;
                }
                free(map);
            }
    print_message("  %u maps with plans, tiled = whole frame on every kernel\n", n);
}

/* ---- Tightness ------------------------------------------------------------------ */

/* The footprint of one tile, computed here from the map's positions. */
static void ref_footprint(const fxd_map_plane *mp, const fxd_rect *o, fxd_rect *r)
{
    uint32_t x, y, x0 = UINT32_MAX, y0 = UINT32_MAX, x1 = 0, y1 = 0;
    const unsigned F = mp->frac_bits;
    for (y = o->y; y < o->y + o->h; y++)
        for (x = o->x; x < o->x + o->w; x++) {
            uint32_t bx, by;
            if (mp->type == FXD_SECT_MESH) {
                uint32_t xs[256], cnt, s, qx, qy, in = 0;
                assert_int_equal(fxd_mesh_row_spans(mp, y, xs, 128, &cnt), FXD_OK);
                assert_true(cnt <= 128u);
                for (s = 0; s < cnt; s++)
                    in |= x >= xs[2 * s] && x < xs[2 * s + 1];
                if (!in)
                    continue;
                assert_int_equal(fxd_mesh_positions(mp, y, x, 1, &qx, &qy), FXD_OK);
                bx = qx >> F;
                by = qy >> F;
            } else {
                const uint8_t *e = mp->entries + y * mp->row_bytes + x * mp->entry_size;
                uint32_t ex = e[0] | (uint32_t)e[1] << 8, ey = e[2] | (uint32_t)e[3] << 8;
                if (mp->entry_format == FXD_EFMT_COORD_U24) {
                    ex |= (uint32_t)e[2] << 16;
                    ey = e[3] | (uint32_t)e[4] << 8 | (uint32_t)e[5] << 16;
                    if (ex == 0xFFFFFFu)
                        continue;
                } else if (ex == 0xFFFFu) {
                    continue;
                }
                bx = mp->entry_format == FXD_EFMT_WEIGHTS_U16 ? ex : ex >> F;
                by = mp->entry_format == FXD_EFMT_WEIGHTS_U16 ? ey : ey >> F;
            }
            x0 = bx < x0 ? bx : x0;
            y0 = by < y0 ? by : y0;
            x1 = bx > x1 ? bx : x1;
            y1 = by > y1 ? by : y1;
        }
    if (x0 == UINT32_MAX) {
        r->x = r->y = r->w = r->h = 0;
        return;
    }
    r->x = x0;
    r->y = y0;
    r->w = x1 - x0 + 2;
    r->h = y1 - y0 + 2;
}

static void test_plan_is_tight(void **state)
{
    lens_case lc;
    unsigned k, chroma;
    (void)state;
    lens_case_init(&lc, 97, 81, 40, 61, 45, 120, -30);
    for (k = 0; k < K_KINDS; k++)
        for (chroma = 0; chroma < 2; chroma++) {
            size_t len, tlen;
            uint8_t *map = make_map((int)k, (int)chroma, k % 2u ? &lc : NULL, 61, 45, 97, 81,
                                    3u, &len);
            uint8_t *tm = with_tiles(map, len, 8, 6, &tlen);
            fxd_map m;
            unsigned p;
            assert_int_equal(fxd_map_open(&m, tm, tlen), FXD_OK);
            for (p = 0; p <= chroma; p++) {
                const fxd_map_plane *mp = p ? &m.chroma : &m.full;
                uint32_t t, maxw = 0, maxh = 0;
                assert_int_equal(mp->tile_w, p ? 4u : 8u);
                assert_int_equal(mp->tile_h, p ? 3u : 6u);
                for (t = 0; t < mp->tiles_x * mp->tiles_y; t++) {
                    fxd_rect o, r, ref, fp;
                    assert_int_equal(fxd_map_tile(&m, p, t, &o, &r), FXD_OK);
                    ref_footprint(mp, &o, &ref);
                    assert_int_equal(fxd_map_plane_footprint(mp, &o, &fp), FXD_OK);
                    assert_memory_equal(&r, &ref, sizeof r);
                    assert_memory_equal(&fp, &ref, sizeof r);
                    maxw = r.w > maxw ? r.w : maxw;
                    maxh = r.h > maxh ? r.h : maxh;
                }
                assert_int_equal(mp->tile_max_w, maxw);
                assert_int_equal(mp->tile_max_h, maxh);
            }
            free(tm);
            free(map);
        }
}

/* ---- Validation ---------------------------------------------------------------- */

static uint32_t rd32(const uint8_t *p)
{
    return p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* The descriptor of the TILES section of `plane`. */
static uint8_t *tiles_desc(uint8_t *map, unsigned plane)
{
    uint32_t n = rd32(map + FXD_MAP_OFF_NSECT), i;
    for (i = 0; i < n; i++) {
        uint8_t *d = map + rd32(map + FXD_MAP_OFF_SECT_OFF) + 32u * i;
        if (rd32(d) == FXD_SECT_TILES && (d[4] | d[5] << 8) == (int)plane)
            return d;
    }
    fail_msg("no TILES section for plane %u", plane);
    return NULL;
}

typedef struct tamper {
    const char *what;
    int chroma;
    int expect;
    void (*apply)(uint8_t *map, const fxd_map *m);
} tamper;

/* Offsets inside the luma plan: head at h, rectangle of tile t at h + 8 + 8t. */
static uint8_t *head(uint8_t *map)
{
    return map + rd32(tiles_desc(map, 0) + FXD_MAP_SOFF_OFFSET);
}

/* A tile whose rectangle is not empty (the first). */
static uint8_t *busy_rect(uint8_t *map, const fxd_map *m)
{
    uint32_t t;
    for (t = 0; t < m->full.tiles_x * m->full.tiles_y; t++) {
        uint8_t *r = head(map) + 8u + 8u * t;
        if (r[4] | r[5])
            return r;
    }
    fail_msg("no busy tile");
    return NULL;
}

static uint8_t *empty_rect(uint8_t *map, const fxd_map *m)
{
    uint32_t t;
    for (t = 0; t < m->full.tiles_x * m->full.tiles_y; t++) {
        uint8_t *r = head(map) + 8u + 8u * t;
        if (!(r[4] | r[5]))
            return r;
    }
    fail_msg("no empty tile");
    return NULL;
}

static void t_tile_w0(uint8_t *b, const fxd_map *m) { (void)m; tu_put16(head(b), 0); }
static void t_tile_big(uint8_t *b, const fxd_map *m) { tu_put16(head(b), m->out_width + 1u); }
static void t_grid(uint8_t *b, const fxd_map *m)
{
    (void)m;
    tu_put32(tiles_desc(b, 0) + FXD_MAP_SOFF_WIDTH, rd32(tiles_desc(b, 0) + FXD_MAP_SOFF_WIDTH) + 1u);
}
static void t_size(uint8_t *b, const fxd_map *m)
{
    (void)m;
    tu_put32(tiles_desc(b, 0) + FXD_MAP_SOFF_SIZE, rd32(tiles_desc(b, 0) + FXD_MAP_SOFF_SIZE) - 8u);
}
static void t_format(uint8_t *b, const fxd_map *m) { (void)m; tiles_desc(b, 0)[FXD_MAP_SOFF_EFMT] = 6; }
static void t_max(uint8_t *b, const fxd_map *m) { tu_put16(head(b) + 4, m->full.tile_max_w + 1u); }
static void t_shrink_left(uint8_t *b, const fxd_map *m)
{
    uint8_t *r = busy_rect(b, m);
    tu_put16(r, (r[0] | r[1] << 8) + 1u);
    tu_put16(r + 4, (r[4] | r[5] << 8) - 1u);
}
static void t_shrink_bottom(uint8_t *b, const fxd_map *m)
{
    uint8_t *r = busy_rect(b, m);
    tu_put16(r + 6, (r[6] | r[7] << 8) - 1u);
}
static void t_empty_busy(uint8_t *b, const fxd_map *m)
{
    uint8_t *r = busy_rect(b, m);
    memset(r, 0, 8);
}
static void t_outside(uint8_t *b, const fxd_map *m)
{
    uint8_t *r = busy_rect(b, m);
    tu_put16(r + 4, m->src_width - (r[0] | r[1] << 8) + 1u);
}
static void t_narrow(uint8_t *b, const fxd_map *m) { tu_put16(empty_rect(b, m) + 4, 1); tu_put16(empty_rect(b, m) + 6, 1); }
static void t_empty_origin(uint8_t *b, const fxd_map *m) { tu_put16(empty_rect(b, m), 3); }
static void t_half_empty(uint8_t *b, const fxd_map *m) { tu_put16(empty_rect(b, m) + 4, 4); }
static void t_plane3(uint8_t *b, const fxd_map *m) { (void)m; tu_put16(tiles_desc(b, 0) + FXD_MAP_SOFF_PLANE, 3); }
static void t_dup(uint8_t *b, const fxd_map *m) { (void)m; tu_put16(tiles_desc(b, 1) + FXD_MAP_SOFF_PLANE, 0); }
static void t_chroma_size(uint8_t *b, const fxd_map *m)
{
    uint8_t *d = tiles_desc(b, 1);
    (void)m;
    tu_put16(b + rd32(d + FXD_MAP_SOFF_OFFSET) + 2, m->chroma.tile_h + 1u);
}
static void t_chroma_gone(uint8_t *b, const fxd_map *m)
{
    (void)m;
    tu_put32(tiles_desc(b, 1), 99); /* an unknown optional section: skipped */
}

static void test_validation(void **state)
{
    static const tamper tampers[] = {
        {"tile width 0", 0, FXD_E_MAP_TILES_PARAM, t_tile_w0},
        {"tile wider than the output", 0, FXD_E_MAP_TILES_PARAM, t_tile_big},
        {"grid width", 0, FXD_E_MAP_TILES_PARAM, t_grid},
        {"section size", 0, FXD_E_MAP_TILES_PARAM, t_size},
        {"entry format", 0, FXD_E_MAP_TILES_PARAM, t_format},
        {"largest rectangle", 0, FXD_E_MAP_TILES_PARAM, t_max},
        {"rectangle one pixel short on the left", 0, FXD_E_MAP_TILES_COVER, t_shrink_left},
        {"rectangle one pixel short at the bottom", 0, FXD_E_MAP_TILES_COVER, t_shrink_bottom},
        {"busy tile with an empty rectangle", 0, FXD_E_MAP_TILES_COVER, t_empty_busy},
        {"rectangle past the source", 0, FXD_E_MAP_TILES_RECT, t_outside},
        {"1 x 1 rectangle", 0, FXD_E_MAP_TILES_RECT, t_narrow},
        {"empty rectangle with an origin", 0, FXD_E_MAP_TILES_RECT, t_empty_origin},
        {"rectangle of width 4, height 0", 0, FXD_E_MAP_TILES_RECT, t_half_empty},
        {"plane 3", 0, FXD_E_MAP_SECTION_PARAM, t_plane3},
        {"two plans for plane 0", 1, FXD_E_MAP_SECTION_DUP, t_dup},
        {"chroma tile not the luma tile halved", 1, FXD_E_MAP_TILES_PARAM, t_chroma_size},
        {"luma plan without the chroma plan", 1, FXD_E_MAP_TILES_PARAM, t_chroma_gone},
    };
    lens_case lc;
    unsigned i;
    (void)state;
    lens_case_init(&lc, 97, 81, 40, 61, 45, 150, 60);
    for (i = 0; i < sizeof tampers / sizeof tampers[0]; i++) {
        const tamper *t = &tampers[i];
        size_t len, tlen;
        uint8_t *map = make_map(K_COORD16, t->chroma, &lc, 61, 45, 97, 81, 1, &len);
        uint8_t *tm = with_tiles(map, len, 8, 6, &tlen);
        fxd_map m, bad;
        assert_int_equal(fxd_map_open(&m, tm, tlen), FXD_OK);
        t->apply(tm, &m);
        tu_map_fix_crc(tm, tlen);
        if (fxd_map_open(&bad, tm, tlen) != t->expect)
            fail_msg("%s: status %d, expected %d", t->what, fxd_map_open(&bad, tm, tlen),
                     t->expect);
        free(tm);
        free(map);
    }
}

/* A plan for a plane without a map section. */
static void test_plan_without_plane(void **state)
{
    size_t len, tlen;
    lens_case lc;
    uint8_t *map, *tm;
    fxd_map m;
    (void)state;
    lens_case_init(&lc, 97, 81, 40, 61, 45, 100, 0);
    map = make_map(K_COORD16, 0, &lc, 61, 45, 97, 81, 1, &len);
    tm = with_tiles(map, len, 8, 6, &tlen);
    tu_put16(tiles_desc(tm, 0) + FXD_MAP_SOFF_PLANE, 1);
    tu_map_fix_crc(tm, tlen);
    assert_int_equal(fxd_map_open(&m, tm, tlen), FXD_E_MAP_TILES_PARAM);
    free(tm);
    free(map);
}

static void test_truncated(void **state)
{
    size_t len, tlen, n;
    lens_case lc;
    uint8_t *map, *tm;
    (void)state;
    lens_case_init(&lc, 33, 29, 14, 21, 15, 100, 10);
    map = make_map(K_MESH, 1, &lc, 21, 15, 33, 29, 1, &len);
    tm = with_tiles(map, len, 6, 4, &tlen);
    for (n = 0; n < tlen; n++) {
        fxd_map m;
        uint8_t *c = tu_aligned_copy(tm, n ? n : 1);
        assert_int_equal(fxd_map_open(&m, c, n), FXD_E_MAP_TRUNCATED);
        free(c);
    }
    free(tm);
    free(map);
}

/* An old plan is replaced; text and every map section are kept; a plan is
 * optional for an older reader: the section is not critical. */
static void test_replace_and_keep(void **state)
{
    size_t len, l1, l2, l3;
    lens_case lc;
    uint8_t *map, *a, *b, *c;
    fxd_map m0, m;
    fxd_map_section s;
    uint32_t i, tiles = 0;
    (void)state;
    lens_case_init(&lc, 97, 81, 40, 61, 45, 100, 0);
    map = make_map(K_WEIGHTS, 1, &lc, 61, 45, 97, 81, 1, &len);
    a = with_tiles(map, len, 16, 8, &l1);
    b = with_tiles(a, l1, 4, 2, &l2);
    c = with_tiles(map, len, 4, 2, &l3);
    assert_int_equal(l2, l3);
    assert_memory_equal(b, c, l2);
    assert_int_equal(fxd_map_open(&m0, map, len), FXD_OK);
    assert_int_equal(fxd_map_open(&m, b, l2), FXD_OK);
    assert_int_equal(m.section_count, m0.section_count + 2u);
    for (i = 0; i < m.section_count; i++) {
        assert_int_equal(fxd_map_section_get(&m, i, &s), FXD_OK);
        if (s.type == FXD_SECT_TILES) {
            tiles++;
            assert_int_equal(s.flags & FXD_MAP_SECT_CRITICAL, 0);
        }
    }
    assert_int_equal(tiles, 2);
    assert_int_equal(m.full.tile_w, 4);
    assert_int_equal(m.chroma.tile_w, 2);
    assert_int_equal(m.chroma.tile_h, 1);
    assert_int_equal(m.text_len, m0.text_len);
    assert_int_equal(m.full.width * m.full.height, m0.full.width * m0.full.height);
    assert_memory_equal(m.full.entries, m0.full.entries, m0.full.row_bytes * m0.full.height);
    assert_memory_equal(m.chroma.entries, m0.chroma.entries,
                        m0.chroma.row_bytes * m0.chroma.height);
    free(a);
    assert_int_equal(fxd_map_add_tiles(map, len, 3, 2, &a, &l1), FXD_E_ARG); /* odd, chroma */
    assert_null(a);
    free(b);
    free(c);
    free(map);
}

/* ---- Arguments ------------------------------------------------------------------ */

static void test_arguments(void **state)
{
    size_t len, tlen;
    lens_case lc;
    uint8_t *map, *tm, *out = NULL;
    fxd_map m, plain;
    tu_image src, dst;
    fxd_const_image ts;
    fxd_image td, reg;
    fxd_rect o, r, bad;
    uint32_t t;
    (void)state;
    lens_case_init(&lc, 97, 81, 40, 61, 45, 100, 0);
    map = make_map(K_COORD24, 1, &lc, 61, 45, 97, 81, 1, &len);
    tm = with_tiles(map, len, 16, 8, &tlen);
    assert_int_equal(fxd_map_open(&m, tm, tlen), FXD_OK);
    assert_int_equal(fxd_map_open(&plain, map, len), FXD_OK);

    assert_int_equal(fxd_map_add_tiles(map, len, 0, 8, &out, &tlen), FXD_E_ARG);
    assert_int_equal(fxd_map_add_tiles(map, len, 62, 8, &out, &tlen), FXD_E_ARG);
    assert_int_equal(fxd_map_add_tiles(map, len, 16, 46, &out, &tlen), FXD_E_ARG);
    assert_int_equal(fxd_map_add_tiles(map, 10, 16, 8, &out, &tlen), FXD_E_MAP_TRUNCATED);
    assert_null(out);
    /* packed 4:2:2 has no tile plans (yet): refused, not a map that
     * fxd_map_open would refuse */
    {
        fxd_mapgen_opts go = fxd_mapgen_opts_default();
        fxd_lens_view lv;
        uint8_t *m422 = NULL;
        size_t l422 = 0;
        lv.lens = &lc.lens;
        lv.view = &lc.view;
        go.siting = FXD_SITING_422;
        assert_int_equal(fxd_mapgen_build(61, 45, 97, 81, fxd_lens_view_coord, &lv, &go, &m422,
                                          &l422), FXD_OK);
        assert_int_equal(fxd_map_add_tiles(m422, l422, 16, 8, &out, &tlen), FXD_E_UNSUPPORTED);
        assert_null(out);
        free(m422);
    }

    /* the busiest tile in the middle */
    t = m.full.tiles_x * (m.full.tiles_y / 2u) + m.full.tiles_x / 2u;
    assert_int_equal(fxd_map_tile(&m, 0, t, &o, &r), FXD_OK);
    assert_true(r.w >= 2u);
    assert_int_equal(fxd_map_tile(&m, 2, t, &o, &r), FXD_E_ARG);
    assert_int_equal(fxd_map_tile(&m, 0, m.full.tiles_x * m.full.tiles_y, &o, &r), FXD_E_ARG);
    assert_int_equal(fxd_map_tile(&plain, 0, 0, &o, &r), FXD_E_ARG);
    assert_int_equal(fxd_map_tile(NULL, 0, 0, &o, &r), FXD_E_ARG);
    assert_int_equal(fxd_map_tile(&m, 0, t, &o, &r), FXD_OK);

    tu_image_alloc(&src, FXD_PIX_GRAY8, r.w, r.h, 0);
    tu_image_alloc(&dst, FXD_PIX_GRAY8, o.w, o.h, 0);
    ts = fxd_image_const(&src.img);
    td = dst.img;
    assert_int_equal(fxd_remap_tile(&m, t, &ts, &td, NULL), FXD_OK);
    assert_int_equal(fxd_remap_tile(&plain, t, &ts, &td, NULL), FXD_E_ARG);
    assert_int_equal(fxd_remap_tile(NULL, t, &ts, &td, NULL), FXD_E_ARG);
    assert_int_equal(fxd_remap_tile(&m, 1000000, &ts, &td, NULL), FXD_E_ARG);
    ts.width++;
    assert_int_equal(fxd_remap_tile(&m, t, &ts, &td, NULL), FXD_E_SIZE);
    ts.width--;
    td.height--;
    assert_int_equal(fxd_remap_tile(&m, t, &ts, &td, NULL), FXD_E_SIZE);
    td.height++;
    ts.stride[0]--;
    assert_int_equal(fxd_remap_tile(&m, t, &ts, &td, NULL), FXD_E_STRIDE);
    ts.stride[0]++;
    td.stride[0]--;
    assert_int_equal(fxd_remap_tile(&m, t, &ts, &td, NULL), FXD_E_STRIDE);
    td.stride[0]++;
    ts.data[0] = NULL;
    assert_int_equal(fxd_remap_tile(&m, t, &ts, &td, NULL), FXD_E_ARG);
    ts.data[0] = src.img.data[0];
    ts.fmt = FXD_PIX_RGB24;
    assert_int_equal(fxd_remap_tile(&m, t, &ts, &td, NULL), FXD_E_FORMAT);
    ts.fmt = FXD_PIX_NONE;
    td.fmt = FXD_PIX_NONE;
    assert_int_equal(fxd_remap_tile(&m, t, &ts, &td, NULL), FXD_E_FORMAT);
    assert_true(tu_image_guards_ok(&dst));
    tu_image_free(&src);
    tu_image_free(&dst);

    /* A 4:2:0 frame needs the chroma plan; a gray map cannot serve it. */
    {
        uint8_t *gm = make_map(K_COORD16, 0, &lc, 61, 45, 97, 81, 1, &len), *gt;
        fxd_map g;
        gt = with_tiles(gm, len, 16, 8, &tlen);
        assert_int_equal(fxd_map_open(&g, gt, tlen), FXD_OK);
        tu_image_alloc(&src, FXD_PIX_NV12, r.w, r.h, 0);
        tu_image_alloc(&dst, FXD_PIX_NV12, o.w, o.h, 0);
        ts = fxd_image_const(&src.img);
        assert_int_equal(fxd_remap_tile(&g, t, &ts, &dst.img, NULL), FXD_E_FORMAT);
        tu_image_free(&src);
        tu_image_free(&dst);
        free(gt);
        free(gm);
    }

    /* Footprints and regions */
    bad.x = 60;
    bad.y = 0;
    bad.w = 2;
    bad.h = 1;
    assert_int_equal(fxd_map_plane_footprint(&m.full, &bad, &r), FXD_E_ARG);
    bad.w = 0;
    assert_int_equal(fxd_map_plane_footprint(&m.full, &bad, &r), FXD_E_ARG);
    assert_int_equal(fxd_map_plane_footprint(NULL, &o, &r), FXD_E_ARG);
    tu_image_alloc(&dst, FXD_PIX_I420, 10, 8, 0);
    bad.x = 2;
    bad.y = 2;
    bad.w = 8;
    bad.h = 6;
    assert_int_equal(fxd_image_region(&dst.img, &bad, &reg), FXD_OK);
    assert_ptr_equal(reg.data[0], dst.img.data[0] + 2 * dst.img.stride[0] + 2);
    assert_ptr_equal(reg.data[2], dst.img.data[2] + 1 * dst.img.stride[2] + 1);
    assert_int_equal(reg.width, 8);
    bad.x = 1;
    assert_int_equal(fxd_image_region(&dst.img, &bad, &reg), FXD_E_ARG); /* odd, 4:2:0 */
    bad.x = 2;
    bad.w = 9;
    assert_int_equal(fxd_image_region(&dst.img, &bad, &reg), FXD_E_ARG);
    tu_image_free(&dst);
    free(tm);
    free(map);
}

/* ---- Case A ---------------------------------------------------------------------- */

static void test_case_a(void **state)
{
    lens_case lc;
    unsigned kind;
    tu_rng rng;
    (void)state;
    tu_rng_seed(&rng, 5);
    assert_int_equal(fxd_lens_init_circle(&lc.lens, FXD_PROJ_EQUIDISTANT, 1920, 1920, 959.5,
                                          959.5, 960, M_PI),
                     FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&lc.view, 1920, 1080, 120 * M_PI / 180),
                     FXD_OK);
    for (kind = 0; kind < 2; kind++) {
        size_t len, tlen;
        uint8_t *map = NULL, *tm;
        fxd_map m;
        uint32_t t, n;
        uint64_t area = 0;
        if (kind == 0) {
            fxd_mapgen_opts o = fxd_mapgen_opts_default();
            o.siting = FXD_SITING_LEFT;
            assert_int_equal(fxd_mapgen_lens(&lc.lens, &lc.view, &o, &map, &len), FXD_OK);
        } else {
            fxd_mesh_opts o = fxd_mesh_opts_default();
            o.siting = FXD_SITING_LEFT;
            assert_int_equal(fxd_mapgen_mesh_lens(&lc.lens, &lc.view, &o, &map, &len, NULL),
                             FXD_OK);
        }
        tm = with_tiles(map, len, 64, 32, &tlen);
        assert_int_equal(fxd_map_open(&m, tm, tlen), FXD_OK);
        n = m.full.tiles_x * m.full.tiles_y;
        assert_int_equal(n, 30u * 34u);
        for (t = 0; t < n; t++) {
            fxd_rect o, r;
            assert_int_equal(fxd_map_tile(&m, 0, t, &o, &r), FXD_OK);
            area += (uint64_t)r.w * r.h;
        }
        print_message("  case A %s, 64x32 tiles: %u tiles, largest source tile %ux%u "
                      "(%u bytes gray), chroma %ux%u; source read per frame %.2f x the "
                      "source frame; plan %u bytes\n",
                      kind ? "mesh F8" : "coord F8", n, m.full.tile_max_w, m.full.tile_max_h,
                      m.full.tile_max_w * m.full.tile_max_h, m.chroma.tile_max_w,
                      m.chroma.tile_max_h, (double)area / (1920.0 * 1920.0),
                      (unsigned)(tlen - len));
        /* The corners of a 120-degree view stretch the most: a 64 x 32 tile
         * there reads about 70 x 56 source pixels; a tile never needs more
         * than a small multiple of its own size. */
        assert_true(m.full.tile_max_w >= 64u && m.full.tile_max_w <= 256u);
        assert_true(m.full.tile_max_h >= 32u && m.full.tile_max_h <= 256u);
        if (kind == 0)
            check_map(tm, tlen, FXD_PIX_NV12, &rng);
        free(tm);
        free(map);
    }
}

/* ---- fxd-map ------------------------------------------------------------------- */

/* A tool of $FXD_BIN, stdin from /dev/null, stdout to `out`. */
#define run_tool(...) tr_run(NULL, __VA_ARGS__)

static void test_tool(void **state)
{
    const char *d = tr_suite.dir;
    char a[TR_PATH_LEN], b[TR_PATH_LEN], c[TR_PATH_LEN], info[TR_PATH_LEN], err[TR_PATH_LEN];
    char x[TR_PATH_LEN], bad[TR_PATH_LEN], missing[TR_PATH_LEN];
    uint8_t *buf;
    size_t len;
    fxd_map m;
    (void)state;
    if (tr_suite.bin == NULL)
        skip();
    snprintf(a, sizeof a, "%s/a.fxdmap", d);
    snprintf(b, sizeof b, "%s/b.fxdmap", d);
    snprintf(c, sizeof c, "%s/c.fxdmap", d);
    snprintf(x, sizeof x, "%s/x.fxdmap", d);
    snprintf(info, sizeof info, "%s/info.txt", d);
    snprintf(err, sizeof err, "%s/stderr.txt", d);
    snprintf(bad, sizeof bad, "%s/no/such/dir.fxdmap", d);
    snprintf(missing, sizeof missing, "%s/missing.fxdmap", d);
    assert_int_equal(run_tool(NULL, "fxd-map", "gen", "-o", a, "--src", "96x72", "--fov", "160",
                              "--radius", "40", "--out", "35x25", "--hfov", "150", "--chroma",
                              "jpeg", NULL),
                     0);
    assert_int_equal(run_tool(NULL, "fxd-map", "tiles", a, "--tile-plan", "8x6", "-o", b, NULL),
                     0);
    assert_true(tr_file_has(err, "full-plane tile plan 8x6: 5x5 tiles"));
    assert_true(tr_file_has(err, "chroma tile plan 4x3: 5x5 tiles"));
    assert_int_equal(run_tool(info, "fxd-map", "info", b, NULL), 0);
    assert_true(tr_file_has(info, "type tiles (6), plane full (0), flags 0x0000"));
    assert_true(tr_file_has(info, "type tiles (6), plane chroma (1)"));
    assert_true(tr_file_has(info, "full-plane tile plan 8x6"));
    assert_int_equal(fxd_file_read(b, 1u << 20, &buf, &len), FXD_OK);
    assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
    assert_int_equal(m.full.tile_w, 8);
    assert_int_equal(m.chroma.tile_h, 3);
    free(buf);
    /* gen adds a plan itself; a second plan replaces the first */
    assert_int_equal(run_tool(NULL, "fxd-map", "gen", "-o", c, "--src", "96x72", "--fov", "160",
                              "--radius", "40", "--out", "35x25", "--tile-plan", "35x25", NULL),
                     0);
    assert_true(tr_file_has(err, "full-plane tile plan 35x25: 1x1 tiles"));
    assert_int_equal(run_tool(NULL, "fxd-map", "tiles", c, "--tile-plan", "2x2", "-o", c, NULL),
                     0);
    assert_int_equal(run_tool(info, "fxd-map", "info", c, NULL), 0);
    assert_true(tr_file_has(info, "full-plane tile plan 2x2: 18x13 tiles"));
    /* errors: odd with chroma and too large (usage), bad map, unwritable output */
    assert_int_equal(run_tool(NULL, "fxd-map", "tiles", a, "--tile-plan", "7x6", "-o",
                              x, NULL),
                     1);
    assert_true(tr_file_has(err, "even sides"));
    assert_int_equal(run_tool(NULL, "fxd-map", "tiles", a, "--tile-plan", "36x2", "-o",
                              x, NULL),
                     1);
    assert_int_equal(run_tool(NULL, "fxd-map", "tiles", a, "-o", x, NULL),
                     1);
    assert_int_equal(run_tool(NULL, "fxd-map", "tiles", missing,
                              "--tile-plan", "8x6", "-o", x, NULL),
                     2);
    assert_int_equal(run_tool(NULL, "fxd-map", "tiles", a, "--tile-plan", "8x6", "-o",
                              bad, NULL),
                     5);
    assert_int_equal(run_tool(NULL, "fxd-map", "gen", "-o", x, "--src",
                              "96x72", "--out", "35x25", "--chroma", "jpeg", "--tile-plan",
                              "5x6", NULL),
                     1);
    assert_int_equal(tr_count_entries(d, 0), 0); /* no temporary left behind */
    assert_int_equal(access(x, F_OK), -1);
}

/* fxd-map gen --chroma 422 --tile-plan and fxd-map tiles on a 4:2:2 map:
 * a usage error (exit 1) saying why, no output, not the internal error
 * (exit 6) of a plan the reader refuses. */
static void test_tool_no_422_plan(void **state)
{
    static const char why[] =
        "fxd-map: --tile-plan: packed 4:2:2 maps (--chroma 422) have no tile plans yet";
    static const char *const names[4] = { "p422.fxdmap", "x422.fxdmap", "stderr.txt",
                                          "help.txt" };
    char paths[4][TR_PATH_LEN];
    const char *m = paths[0], *x = paths[1], *err = paths[2], *help = paths[3];
    unsigned i;
    (void)state;
    if (tr_suite.bin == NULL)
        skip();
    for (i = 0; i < 4; i++)
        snprintf(paths[i], TR_PATH_LEN, "%s/%s", tr_suite.dir, names[i]);
    assert_int_equal(run_tool(NULL, "fxd-map", "gen", "-o", x, "--src", "64x48", "--out",
                              "32x16", "--chroma", "422", "--tile-plan", "16x8", NULL),
                     1);
    assert_true(tr_file_has(err, why));
    assert_true(tr_file_has(err, "Try 'fxd-map gen --help'."));
    assert_int_equal(run_tool(NULL, "fxd-map", "gen", "-o", x, "--src", "64x48", "--out",
                              "32x16", "--chroma", "422", "--kind", "mesh", "--mesh-step", "3",
                              "--tile-plan", "16x8", NULL),
                     1);
    assert_true(tr_file_has(err, why));
    assert_int_equal(access(x, F_OK), -1);

    assert_int_equal(run_tool(NULL, "fxd-map", "gen", "-o", m, "--src", "64x48", "--out",
                              "32x16", "--chroma", "422", NULL),
                     0);
    assert_int_equal(run_tool(NULL, "fxd-map", "tiles", m, "--tile-plan", "16x8", "-o", x, NULL),
                     1);
    assert_true(tr_file_has(err, why));
    assert_true(tr_file_has(err, "Try 'fxd-map tiles --help'."));
    assert_int_equal(access(x, F_OK), -1);
    /* -o the map itself: left as it was */
    assert_int_equal(run_tool(NULL, "fxd-map", "tiles", m, "--tile-plan", "16x8", "-o", m, NULL),
                     1);
    assert_int_equal(run_tool(NULL, "fxd-map", "info", m, NULL), 0);
    assert_int_equal(tr_count_entries(tr_suite.dir, 0), 0);

    assert_int_equal(run_tool(help, "fxd-map", "tiles", "--help", NULL), 0);
    assert_true(tr_file_has(help, "4:2:2 map (fxd-map gen --chroma 422) has no tile plans yet"));
    assert_int_equal(run_tool(help, "fxd-map", "gen", "--help", NULL), 0);
    assert_true(tr_file_has(help, "packed 4:2:2 maps, --chroma 422, have no"));
}

static int group_setup(void **state)
{
    (void)state;
    return tr_suite_setup("fxd-test-tiles");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tiled_equals_frame),
        cmocka_unit_test(test_plan_is_tight),
        cmocka_unit_test(test_validation),
        cmocka_unit_test(test_plan_without_plane),
        cmocka_unit_test(test_truncated),
        cmocka_unit_test(test_replace_and_keep),
        cmocka_unit_test(test_arguments),
        cmocka_unit_test(test_case_a),
        cmocka_unit_test(test_tool),
        cmocka_unit_test(test_tool_no_422_plan),
    };
    return cmocka_run_group_tests_name("tiles", tests, group_setup, tr_suite_teardown);
}
