/*
 * test_mapwrite.c - the map writer (fxdewarp/mapwrite.h): maps of every
 * kind written with it and opened with fxd_map_open, field by field
 * against what was written; the worked example of docs/mapfile.md; the
 * span and tile encodings; and every error status of every call.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/testutil.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/mapwrite.h"
#include "fxdewarp/mesh.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"

static uint32_t get16(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8;
}

static uint32_t get24(const uint8_t *p)
{
    return get16(p) | (uint32_t)p[2] << 16;
}

static uint32_t get32(const uint8_t *p)
{
    return get16(p) | get16(p + 2) << 16;
}

/* Size, write, (fill,) finish: the file in a fresh aligned buffer. */
static uint8_t *write_map(fxd_map_writer *w, size_t *len)
{
    void *mem = NULL;
    assert_int_equal(fxd_mapw_size(w, len), FXD_OK);
    assert_int_equal(*len, w->size);
    assert_int_equal(*len % FXD_MAP_SECTION_ALIGN, 0);
    assert_int_equal(posix_memalign(&mem, FXD_MAP_ALIGN, *len), 0);
    memset(mem, 0xA5, *len); /* the writer must clear what it does not fill */
    assert_int_equal(fxd_mapw_write(w, mem, *len), FXD_OK);
    return mem;
}

/* Every descriptor and the header as the writer described them. */
static void check_layout(const fxd_map *m, const fxd_map_writer *w, size_t len)
{
    uint32_t i;
    uint64_t end = FXD_MAP_HEADER_SIZE + (uint64_t)w->section_count * FXD_MAP_SECTION_ENTRY_SIZE;
    assert_int_equal(m->size, len);
    assert_int_equal(m->version_major, FXD_MAP_VERSION_MAJOR);
    assert_int_equal(m->version_minor, w->version_minor);
    assert_int_equal(m->out_width, w->out_width);
    assert_int_equal(m->out_height, w->out_height);
    assert_int_equal(m->src_width, w->src_width);
    assert_int_equal(m->src_height, w->src_height);
    assert_int_equal(m->chroma_siting, w->chroma_siting);
    assert_int_equal(m->section_count, w->section_count);
    assert_int_equal(m->section_table, FXD_MAP_HEADER_SIZE);
    for (i = 0; i < w->section_count; i++) {
        fxd_map_section s;
        const fxd_map_section *d = &w->sect[i].desc;
        assert_int_equal(fxd_map_section_get(m, i, &s), FXD_OK);
        assert_int_equal(s.type, d->type);
        assert_int_equal(s.plane, d->plane);
        assert_int_equal(s.flags, d->flags);
        assert_int_equal(s.offset, d->offset);
        assert_int_equal(s.size, d->size);
        assert_int_equal(s.width, d->width);
        assert_int_equal(s.height, d->height);
        assert_int_equal(s.frac_bits, d->frac_bits);
        assert_int_equal(s.weight_bits, d->weight_bits);
        assert_int_equal(s.entry_format, d->entry_format);
        assert_int_equal(s.entry_size, d->entry_size);
        /* each section at the next multiple of 16 */
        assert_int_equal(s.offset, (end + 15u) & ~(uint64_t)15u);
        assert_ptr_equal(fxd_mapw_payload(w, i), m->base + s.offset);
        end = (uint64_t)s.offset + s.size;
    }
    assert_int_equal(len, (end + 15u) & ~(uint64_t)15u);
    assert_null(fxd_mapw_payload(w, w->section_count));
}

/* ---- Dense maps -------------------------------------------------------------- */

/* A deterministic valid position of plane entry i (and marker holes). */
static int dense_pos(uint32_t i, uint32_t sw, uint32_t sh, unsigned F, uint32_t *qx,
                     uint32_t *qy)
{
    const uint32_t xmax = ((sw - 1u) << F) - 1u, ymax = ((sh - 1u) << F) - 1u;
    *qx = (i * 2654435761u) % (xmax + 1u);
    *qy = (i * 40503u + 7u) % (ymax + 1u);
    return i % 7u != 3u;
}

static void fill_dense(uint8_t *p, const fxd_map_section *d, uint32_t sw, uint32_t sh)
{
    uint32_t i, qx, qy;
    for (i = 0; i < d->width * d->height; i++) {
        int ok = dense_pos(i, sw, sh, d->frac_bits, &qx, &qy);
        fxd_map_put_entry(p + (size_t)i * d->entry_size, d->entry_format, d->frac_bits, ok, qx,
                          qy);
    }
}

/* The entries of an opened dense plane against dense_pos. */
static void check_dense(const fxd_map_plane *mp)
{
    const unsigned F = mp->frac_bits;
    uint32_t i, qx, qy;
    for (i = 0; i < mp->width * mp->height; i++) {
        const uint8_t *e = mp->entries + (size_t)i * mp->entry_size;
        int ok = dense_pos(i, mp->src_width, mp->src_height, F, &qx, &qy);
        if (mp->entry_format == FXD_EFMT_COORD_U16) {
            assert_int_equal(get16(e), ok ? qx : 0xFFFFu);
            assert_int_equal(get16(e + 2), ok ? qy : 0xFFFFu);
        } else if (mp->entry_format == FXD_EFMT_COORD_U24) {
            assert_int_equal(get24(e), ok ? qx : 0xFFFFFFu);
            assert_int_equal(get24(e + 3), ok ? qy : 0xFFFFFFu);
        } else {
            uint32_t one = 1u << F, fx = qx & (one - 1u), fy = qy & (one - 1u);
            assert_int_equal(get16(e), ok ? qx >> F : 0xFFFFu);
            assert_int_equal(get16(e + 2), ok ? qy >> F : 0xFFFFu);
            assert_int_equal(get16(e + 4), ok ? (one - fx) * (one - fy) : 0u);
            assert_int_equal(get16(e + 6), ok ? fx * (one - fy) : 0u);
            assert_int_equal(get16(e + 8), ok ? (one - fx) * fy : 0u);
            assert_int_equal(get16(e + 10), ok ? fx * fy : 0u);
        }
    }
}

static void test_dense_roundtrip(void **state)
{
    static const struct {
        unsigned siting, efmt, F;
        uint32_t ow, oh, sw, sh;
    } c[] = {
        {FXD_SITING_NONE, FXD_EFMT_COORD_U16, 5, 7, 5, 11, 9},
        {FXD_SITING_CENTER, FXD_EFMT_COORD_U16, 8, 13, 7, 20, 11},
        {FXD_SITING_LEFT, FXD_EFMT_COORD_U24, 8, 9, 9, 300, 260},
        {FXD_SITING_TOPLEFT, FXD_EFMT_WEIGHTS_U16, 7, 5, 3, 8, 6},
        {FXD_SITING_422, FXD_EFMT_COORD_U16, 6, 11, 4, 3, 2},
        {FXD_SITING_422, FXD_EFMT_WEIGHTS_U16, 5, 1, 1, 3, 2},
        {FXD_SITING_NONE, FXD_EFMT_COORD_U24, 5, 1, 1, 2, 2},
    };
    const char text[] = "tool: test_mapwrite\n\tindented: yes\n";
    size_t k;
    (void)state;
    for (k = 0; k < sizeof c / sizeof c[0]; k++) {
        fxd_map_writer w;
        fxd_map m;
        size_t len;
        uint8_t *b;
        unsigned chroma = c[k].siting == FXD_SITING_422 ? FXD_PLANE_CHROMA422 : FXD_PLANE_CHROMA;
        assert_int_equal(fxd_mapw_init(&w, c[k].ow, c[k].oh, c[k].sw, c[k].sh, c[k].siting),
                         FXD_OK);
        assert_int_equal(fxd_mapw_add_dense(&w, FXD_PLANE_FULL, c[k].efmt, c[k].F), FXD_OK);
        if (c[k].siting != FXD_SITING_NONE)
            assert_int_equal(fxd_mapw_add_dense(&w, chroma, c[k].efmt, c[k].F), FXD_OK);
        assert_int_equal(fxd_mapw_add_text(&w, text, k % 2u ? strlen(text) : 0u), FXD_OK);
        b = write_map(&w, &len);
        fill_dense(fxd_mapw_payload(&w, 0), &w.sect[0].desc, c[k].sw, c[k].sh);
        if (c[k].siting != FXD_SITING_NONE)
            fill_dense(fxd_mapw_payload(&w, 1), &w.sect[1].desc, (c[k].sw + 1u) / 2u,
                       c[k].siting == FXD_SITING_422 ? c[k].sh : (c[k].sh + 1u) / 2u);
        /* not sealed yet */
        assert_int_equal(fxd_map_open(&m, b, len), FXD_E_MAP_HEADER_CRC);
        assert_int_equal(fxd_mapw_finish(&w), FXD_OK);
        assert_int_equal(fxd_map_open(&m, b, len), FXD_OK);
        check_layout(&m, &w, len);
        assert_int_equal(w.version_minor, FXD_MAP_VERSION_MINOR);
        assert_int_equal(m.full.width, c[k].ow);
        assert_int_equal(m.full.height, c[k].oh);
        assert_int_equal(m.full.entry_format, c[k].efmt);
        assert_int_equal(m.full.frac_bits, c[k].F);
        assert_int_equal(m.full.weight_bits, c[k].efmt == FXD_EFMT_WEIGHTS_U16 ? 2u * c[k].F : 0u);
        check_dense(&m.full);
        if (c[k].siting != FXD_SITING_NONE) {
            assert_int_equal(m.chroma.type, w.sect[1].desc.type);
            assert_int_equal(m.chroma.width, (c[k].ow + 1u) / 2u);
            check_dense(&m.chroma);
        } else {
            assert_int_equal(m.chroma.type, 0);
        }
        assert_non_null(m.text);
        assert_int_equal(m.text_len, k % 2u ? strlen(text) : 0u);
        assert_memory_equal(m.text, text, m.text_len);
        free(b);
    }
}

/* The bytes fxd_map_put_entry stores. */
static void test_put_entry(void **state)
{
    uint8_t e[12];
    (void)state;
    fxd_map_put_entry(e, FXD_EFMT_COORD_U16, 5, 1, 0x1234, 0xFFFE);
    assert_int_equal(get16(e), 0x1234);
    assert_int_equal(get16(e + 2), 0xFFFE);
    fxd_map_put_entry(e, FXD_EFMT_COORD_U16, 5, 0, 1, 2);
    assert_int_equal(get32(e), 0xFFFFFFFFu);
    fxd_map_put_entry(e, FXD_EFMT_COORD_U24, 8, 1, 0xABCDEF, 0x123456);
    assert_int_equal(get24(e), 0xABCDEF);
    assert_int_equal(get24(e + 3), 0x123456);
    fxd_map_put_entry(e, FXD_EFMT_COORD_U24, 8, 0, 5, 6);
    assert_int_equal(get24(e), 0xFFFFFF);
    assert_int_equal(get24(e + 3), 0xFFFFFF);
    /* (3.25, 2.5) at F = 5: x0 3, y0 2, fx 8, fy 16 of 32 */
    fxd_map_put_entry(e, FXD_EFMT_WEIGHTS_U16, 5, 1, 3u * 32u + 8u, 2u * 32u + 16u);
    assert_int_equal(get16(e), 3);
    assert_int_equal(get16(e + 2), 2);
    assert_int_equal(get16(e + 4), 24 * 16);
    assert_int_equal(get16(e + 6), 8 * 16);
    assert_int_equal(get16(e + 8), 24 * 16);
    assert_int_equal(get16(e + 10), 8 * 16);
    memset(e, 0x55, sizeof e);
    fxd_map_put_entry(e, FXD_EFMT_WEIGHTS_U16, 7, 0, 3, 3);
    assert_int_equal(get32(e), 0xFFFFFFFFu);
    assert_int_equal(get32(e + 4) | get32(e + 8), 0);
}

/* ---- The worked example of docs/mapfile.md ----------------------------------- */

/* Both worked examples, written with the writer from their tables. */
static void test_worked_examples(void **state)
{
    uint8_t doc[512], *b;
    size_t n, len;
    fxd_map_writer w;
    fxd_map m;
    uint8_t *e;
    /* mesh example: 3 x 2 vertices, spans [1,6) / [0,2) [3,6) / [0,6) */
    static const int32_t v[12] = {16, 8, 176, 8, 336, 8, 16, 136, 176, 136, 336, 136};
    static const uint32_t cnt[3] = {1, 2, 1}, sp[8] = {1, 6, 0, 2, 3, 6, 0, 6};
    (void)state;

    n = tu_doc_hexdump("<!-- example-begin -->", "<!-- example-end -->", doc, sizeof doc);
    if (n == 0) {
        print_message("docs/mapfile.md not found from the working directory\n");
        skip();
    }
    assert_int_equal(fxd_mapw_init(&w, 2, 2, 4, 3, FXD_SITING_NONE), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, FXD_PLANE_FULL, FXD_EFMT_COORD_U16, 5), FXD_OK);
    assert_int_equal(fxd_mapw_add_text(&w, "made: example\n", 14), FXD_OK);
    b = write_map(&w, &len);
    e = fxd_mapw_payload(&w, 0);
    fxd_map_put_entry(e, FXD_EFMT_COORD_U16, 5, 0, 0, 0);
    fxd_map_put_entry(e + 4, FXD_EFMT_COORD_U16, 5, 1, 56, 8);
    fxd_map_put_entry(e + 8, FXD_EFMT_COORD_U16, 5, 1, 16, 40);
    fxd_map_put_entry(e + 12, FXD_EFMT_COORD_U16, 5, 1, 56, 40);
    assert_int_equal(fxd_mapw_finish(&w), FXD_OK);
    assert_int_equal(len, n);
    assert_memory_equal(b, doc, n);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_OK);
    free(b);

    n = tu_doc_hexdump("<!-- mesh-example-begin -->", "<!-- mesh-example-end -->", doc, sizeof doc);
    assert_int_equal(fxd_mapw_init(&w, 6, 3, 8, 6, FXD_SITING_NONE), FXD_OK);
    assert_int_equal(fxd_mapw_add_mesh(&w, FXD_PLANE_FULL, 5, 2, FXD_EFMT_VERTEX_S16, v), FXD_OK);
    assert_int_equal(fxd_mapw_add_spans(&w, FXD_PLANE_FULL, cnt, sp), FXD_OK);
    assert_int_equal(fxd_mapw_add_text(&w, "made: mesh example\n", 19), FXD_OK);
    b = write_map(&w, &len);
    assert_int_equal(fxd_mapw_finish(&w), FXD_OK);
    assert_int_equal(len, n);
    assert_memory_equal(b, doc, n);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_OK);
    free(b);
}

/* ---- Mesh maps ----------------------------------------------------------------- */

static uint32_t grid(uint32_t n, unsigned s)
{
    return ((n + (1u << s) - 1u) >> s) + 1u;
}

/* The spans of an opened plane's row y, as merged pairs. */
static uint32_t row_of(const fxd_map_plane *mp, uint32_t y, uint32_t *out)
{
    uint32_t e = get32(mp->spans + 4u * y), n = 0;
    if ((e & FXD_SPAN_MULTI) == 0u) {
        if (e == 0u)
            return 0;
        out[0] = e & 0xFFFFu;
        out[1] = e >> 16;
        return 1;
    }
    e &= ~FXD_SPAN_MULTI;
    for (;; e++) {
        uint32_t l = get32(mp->span_list + 4u * e);
        out[2u * n] = l & 0xFFFFu;
        out[2u * n + 1u] = (l >> 16) & 0x7FFFu;
        n++;
        if (l & FXD_SPAN_LAST)
            break;
    }
    return n;
}

static void test_mesh_roundtrip(void **state)
{
    /* luma 23 x 9 at s = 2, chroma 12 x 5 (4:2:0) or 12 x 9 (4:2:2) at s = 3 */
    static const unsigned sitings[] = {FXD_SITING_CENTER, FXD_SITING_422};
    /* rows: whole, empty, two touching (merged to one), three with gaps,
     * touching then a gap (two after merging), a one-pixel span at the end */
    static const uint32_t cnt[9] = {1, 0, 2, 3, 3, 1, 0, 1, 2};
    static const uint32_t sp[] = {0, 23, /* row 1 empty */ 0, 5, 5, 12, 0, 1, 3, 4, 20, 23,
                                  2, 4, 4, 6, 8, 9, 22, 23, 0, 23, 1, 2, 3, 4};
    static const uint32_t want[9][7] = {{1, 0, 23}, {0}, {1, 0, 12}, {3, 0, 1, 3, 4, 20, 23},
                                        {2, 2, 6, 8, 9}, {1, 22, 23}, {0}, {1, 0, 23},
                                        {2, 1, 2, 3, 4}};
    size_t k;
    (void)state;
    for (k = 0; k < 2; k++) {
        const unsigned si = sitings[k], cp = si == FXD_SITING_422 ? 2u : 1u;
        const uint32_t ch = si == FXD_SITING_422 ? 9u : 5u;
        const uint32_t g0 = grid(23, 2) * grid(9, 2), g1 = grid(12, 3) * grid(ch, 3);
        int32_t *v0 = malloc(2u * g0 * sizeof *v0), *v1 = malloc(2u * g1 * sizeof *v1);
        fxd_map_writer w;
        fxd_map m;
        uint32_t i, y, got[16];
        size_t len;
        uint8_t *b;
        for (i = 0; i < 2u * g0; i++)
            v0[i] = (int32_t)(i * 97u % 6000u) - 1500; /* beyond the source both ways */
        for (i = 0; i < 2u * g1; i++)
            v1[i] = (int32_t)(i * 31u % 5000u) - 2000;
        v1[0] = (1 << 21) - 1; /* s24 at F = 6: the range's ends */
        v1[1] = -(1 << 21);
        assert_int_equal(fxd_mapw_init(&w, 23, 9, 40, 30, si), FXD_OK);
        assert_int_equal(fxd_mapw_add_mesh(&w, 0, 6, 2, FXD_EFMT_VERTEX_S16, v0), FXD_OK);
        assert_int_equal(w.version_minor, FXD_MAP_VERSION_MINOR_MESH);
        assert_int_equal(fxd_mapw_add_spans(&w, 0, cnt, sp), FXD_OK);
        assert_int_equal(fxd_mapw_add_spans(&w, cp, NULL, NULL), FXD_OK); /* SPANS first */
        assert_int_equal(fxd_mapw_add_mesh(&w, cp, 6, 3, FXD_EFMT_VERTEX_S24, v1), FXD_OK);
        b = write_map(&w, &len);
        assert_int_equal(fxd_mapw_finish(&w), FXD_OK);
        assert_int_equal(fxd_map_open(&m, b, len), FXD_OK);
        check_layout(&m, &w, len);
        assert_int_equal(m.full.type, FXD_SECT_MESH);
        assert_int_equal(m.full.mesh_step, 2);
        assert_int_equal(m.full.grid_width, grid(23, 2));
        assert_int_equal(m.full.grid_height, grid(9, 2));
        assert_int_equal(m.chroma.mesh_step, 3);
        assert_int_equal(m.chroma.height, ch);
        for (i = 0; i < 2u * g0; i++)
            assert_int_equal((int16_t)get16(m.full.entries + 2u * i), v0[i]);
        for (i = 0; i < 2u * g1; i++) {
            int32_t c = (int32_t)(get24(m.chroma.entries + 3u * i) ^ 0x800000u) - 0x800000;
            assert_int_equal(c, v1[i]);
        }
        for (y = 0; y < 9; y++) {
            uint32_t n = row_of(&m.full, y, got);
            assert_int_equal(n, want[y][0]);
            assert_memory_equal(got, &want[y][1], 2u * n * sizeof got[0]);
        }
        assert_int_equal(m.full.span_list_len, 3 + 2 + 2); /* rows 3, 4 and 8 */
        assert_int_equal(m.chroma.span_list_len, 0);
        for (y = 0; y < ch; y++) {
            assert_int_equal(row_of(&m.chroma, y, got), 1);
            assert_int_equal(got[0], 0);
            assert_int_equal(got[1], 12);
        }
        free(b);
        free(v0);
        free(v1);
    }
}

/* fxd_mesh_write is the writer's: the same bytes through both. */
static void test_mesh_write_is_the_writer(void **state)
{
    int32_t v[2 * 12];
    uint32_t cnt[6] = {1, 3, 0, 2, 1, 2};
    const uint32_t sp[] = {0, 12, 0, 2, 2, 5, 7, 9, 1, 3, 4, 12, 3, 4, 0, 1, 5, 12};
    fxd_mesh_plane_desc d = {2, FXD_EFMT_VERTEX_S16, v, cnt, sp};
    fxd_map_writer w;
    uint8_t *a = NULL, *b;
    size_t la = 0, lb;
    unsigned i;
    (void)state;
    for (i = 0; i < 24; i++)
        v[i] = (int32_t)(i * 37u % 900u) - 100;
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_NONE, &d, NULL, "t: x\n", &a, &la),
                     FXD_OK);
    assert_int_equal(fxd_mapw_init(&w, 12, 6, 20, 10, FXD_SITING_NONE), FXD_OK);
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 5, 2, FXD_EFMT_VERTEX_S16, v), FXD_OK);
    assert_int_equal(fxd_mapw_add_spans(&w, 0, cnt, sp), FXD_OK);
    assert_int_equal(fxd_mapw_add_text(&w, "t: x\n", 5), FXD_OK);
    b = write_map(&w, &lb);
    assert_int_equal(fxd_mapw_finish(&w), FXD_OK);
    assert_int_equal(la, lb);
    assert_memory_equal(a, b, la);
    free(a);
    free(b);
}

/* ---- Tile plans and copied sections -------------------------------------------- */

static int shrink_hole(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx;
    if (u < 0.5 && v < 0.5)
        return 0;
    *sx = 0.75 * u + 0.6;
    *sy = 0.8 * v + 0.3;
    return 1;
}

/* The source rectangles of a plane's tiles, as fxd_map_add_tiles makes them. */
static fxd_rect *plan_of(const fxd_map_plane *mp, uint32_t tw, uint32_t th)
{
    uint32_t nx = (mp->width + tw - 1u) / tw, ny = (mp->height + th - 1u) / th, t;
    fxd_rect *r = calloc((size_t)nx * ny, sizeof *r);
    assert_non_null(r);
    for (t = 0; t < nx * ny; t++) {
        fxd_rect o;
        o.x = t % nx * tw;
        o.y = t / nx * th;
        o.w = mp->width - o.x < tw ? mp->width - o.x : tw;
        o.h = mp->height - o.y < th ? mp->height - o.y : th;
        assert_int_equal(fxd_map_plane_footprint(mp, &o, &r[t]), FXD_OK);
    }
    return r;
}

/* A map copied section by section with a plan added: the bytes of
 * fxd_map_add_tiles; its plan opens and reads back. */
static void test_tiles_roundtrip(void **state)
{
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *gen = NULL, *src, *ref = NULL, *b;
    size_t glen, rlen, len;
    fxd_map m0, m;
    fxd_map_writer w;
    fxd_rect *r0, *r1;
    uint32_t i, t;
    (void)state;
    o.siting = FXD_SITING_CENTER;
    o.text = "tool: test\n";
    assert_int_equal(fxd_mapgen_build(13, 9, 16, 12, shrink_hole, NULL, &o, &gen, &glen), FXD_OK);
    src = tu_aligned_copy(gen, glen);
    free(gen);
    src[FXD_MAP_OFF_VMINOR] = 3; /* a later minor: kept */
    tu_map_fix_crc(src, glen);
    assert_int_equal(fxd_map_open(&m0, src, glen), FXD_OK);
    assert_int_equal(fxd_map_add_tiles(src, glen, 4, 6, &ref, &rlen), FXD_OK);

    r0 = plan_of(&m0.full, 4, 6);
    r1 = plan_of(&m0.chroma, 2, 3);
    assert_int_equal(fxd_mapw_init(&w, 13, 9, 16, 12, FXD_SITING_CENTER), FXD_OK);
    w.version_minor = m0.version_minor;
    for (i = 0; i < m0.section_count; i++) {
        fxd_map_section s;
        assert_int_equal(fxd_map_section_get(&m0, i, &s), FXD_OK);
        assert_int_equal(fxd_mapw_add_section(&w, &s, src + s.offset), FXD_OK);
    }
    assert_int_equal(fxd_mapw_add_tiles(&w, FXD_PLANE_FULL, 4, 6, r0), FXD_OK);
    assert_int_equal(fxd_mapw_add_tiles(&w, FXD_PLANE_CHROMA, 2, 3, r1), FXD_OK);
    b = write_map(&w, &len);
    assert_int_equal(fxd_mapw_finish(&w), FXD_OK);
    assert_int_equal(len, rlen);
    assert_memory_equal(b, ref, len);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_OK);
    check_layout(&m, &w, len);
    assert_int_equal(m.version_minor, 3);
    assert_int_equal(m.full.tile_w, 4);
    assert_int_equal(m.full.tile_h, 6);
    assert_int_equal(m.full.tiles_x, 4);
    assert_int_equal(m.full.tiles_y, 2);
    assert_int_equal(m.chroma.tiles_x, 4);
    for (t = 0; t < 8; t++) {
        fxd_rect out, in;
        assert_int_equal(fxd_map_tile(&m, FXD_PLANE_FULL, t, &out, &in), FXD_OK);
        assert_memory_equal(&in, &r0[t], sizeof in);
        assert_true(in.w <= m.full.tile_max_w && in.h <= m.full.tile_max_h);
        assert_int_equal(fxd_map_tile(&m, FXD_PLANE_CHROMA, t, &out, &in), FXD_OK);
        assert_memory_equal(&in, &r1[t], sizeof in);
    }
    /* the plan's head: the largest rectangle */
    {
        uint32_t mw = 0, mh = 0;
        for (t = 0; t < 8; t++) {
            mw = r0[t].w > mw ? r0[t].w : mw;
            mh = r0[t].h > mh ? r0[t].h : mh;
        }
        assert_int_equal(m.full.tile_max_w, mw);
        assert_int_equal(m.full.tile_max_h, mh);
    }
    free(b);
    free(ref);
    free(r0);
    free(r1);
    free(src);
}

/* The format has room for a plane-2 plan of a 4:2:2 map (docs/mapfile.md,
 * "Tile plans"): the writer writes one and the reader takes it, though
 * fxd_map_add_tiles makes none yet. */
static void test_tiles_422(void **state)
{
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *gen = NULL, *src, *b;
    size_t glen, len;
    fxd_map m0, m;
    fxd_map_writer w;
    fxd_rect *r0, *r1;
    uint32_t i;
    (void)state;
    o.siting = FXD_SITING_422;
    assert_int_equal(fxd_mapgen_build(12, 7, 16, 12, shrink_hole, NULL, &o, &gen, &glen), FXD_OK);
    src = tu_aligned_copy(gen, glen);
    free(gen);
    assert_int_equal(fxd_map_open(&m0, src, glen), FXD_OK);
    r0 = plan_of(&m0.full, 4, 3);
    r1 = plan_of(&m0.chroma, 2, 3);
    assert_int_equal(fxd_mapw_init(&w, 12, 7, 16, 12, FXD_SITING_422), FXD_OK);
    for (i = 0; i < m0.section_count; i++) {
        fxd_map_section s;
        assert_int_equal(fxd_map_section_get(&m0, i, &s), FXD_OK);
        assert_int_equal(fxd_mapw_add_section(&w, &s, src + s.offset), FXD_OK);
    }
    assert_int_equal(fxd_mapw_add_tiles(&w, FXD_PLANE_CHROMA, 2, 3, r1), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_tiles(&w, FXD_PLANE_CHROMA422, 2, 3, r1), FXD_OK);
    assert_int_equal(fxd_mapw_add_tiles(&w, FXD_PLANE_FULL, 4, 3, r0), FXD_OK);
    b = write_map(&w, &len);
    assert_int_equal(fxd_mapw_finish(&w), FXD_OK);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_OK);
    assert_int_equal(m.chroma.tile_w, 2);
    assert_int_equal(m.chroma.tile_h, 3);
    assert_int_equal(m.chroma.tiles_y, 3);
    free(b);
    free(r0);
    free(r1);
    free(src);
}

/* ---- Every error status -------------------------------------------------------- */

static void test_init_errors(void **state)
{
    fxd_map_writer w;
    (void)state;
    assert_int_equal(fxd_mapw_init(NULL, 4, 4, 4, 4, 0), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 0, 4, 4, 4, 0), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 0, 4, 4, 0), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, FXD_MAX_DIM + 1u, 4, 4, 4, 0), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, FXD_MAX_DIM + 1u, 4, 4, 0), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 1, 4, 0), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 4, 1, 0), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, FXD_MAX_DIM + 1u, 4, 0), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 4, FXD_MAX_DIM + 1u, 0), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 4, 4, 4), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 4, 4, 0x13), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 2, 4, FXD_SITING_CENTER), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 4, 2, FXD_SITING_TOPLEFT), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 2, 4, FXD_SITING_422), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 3, 2, FXD_SITING_422), FXD_OK);
    assert_int_equal(fxd_mapw_init(&w, 1, 1, 2, 2, 0), FXD_OK);
    assert_int_equal(fxd_mapw_init(&w, FXD_MAX_DIM, FXD_MAX_DIM, FXD_MAX_DIM, FXD_MAX_DIM, 3),
                     FXD_OK);
}

/* A plane's ids: 0, or the siting's chroma plane. */
static void test_plane_errors(void **state)
{
    fxd_map_writer w;
    const uint32_t none[1] = {0};
    static const int32_t v[2 * 16] = {0};
    const fxd_rect r[4] = {{0, 0, 0, 0}};
    (void)state;
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 8, 8, FXD_SITING_NONE), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, 1, FXD_EFMT_COORD_U16, 5), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_mesh(&w, 1, 5, 2, FXD_EFMT_VERTEX_S16, v), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_spans(&w, 1, NULL, NULL), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_tiles(&w, 1, 2, 2, r), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 8, 8, FXD_SITING_CENTER), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, 2, FXD_EFMT_COORD_U16, 5), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_dense(&w, 3, FXD_EFMT_COORD_U16, 5), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_spans(&w, 2, none, NULL), FXD_E_ARG);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 8, 8, FXD_SITING_422), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, 1, FXD_EFMT_COORD_U16, 5), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_mesh(&w, 1, 5, 2, FXD_EFMT_VERTEX_S16, v), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_dense(&w, 2, FXD_EFMT_COORD_U16, 5), FXD_OK);
    assert_int_equal(w.section_count, 1);
}

static void test_add_errors(void **state)
{
    fxd_map_writer w;
    int32_t v[2 * 9];
    const uint32_t one[2] = {1, 1};
    fxd_rect r[4];
    fxd_map_section d;
    unsigned i;
    (void)state;
    memset(v, 0, sizeof v);
    memset(r, 0, sizeof r);
    /* dense */
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 2100, 300, FXD_SITING_NONE), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(NULL, 0, FXD_EFMT_COORD_U16, 5), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 4), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U24, 9), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_WEIGHTS_U16, 8), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, 0, 5), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_VERTEX_S16, 5), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_RECT_U16, 5), FXD_E_ARG);
    /* u16 at F = 5 holds sources up to 2048 columns: 2099 * 32 > 0xFFFF */
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 5), FXD_E_ARG);
    assert_int_equal(w.section_count, 0);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U24, 8), FXD_OK);
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 2048, 300, FXD_SITING_NONE), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 5), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_WEIGHTS_U16, 7), FXD_OK);

    /* mesh: 4 x 4 at s = 2 is a 2 x 2 grid... of 3 x 3 vertices */
    assert_int_equal(fxd_mapw_init(&w, 8, 8, 20, 20, FXD_SITING_NONE), FXD_OK);
    assert_int_equal(fxd_mapw_add_mesh(NULL, 0, 5, 2, FXD_EFMT_VERTEX_S16, v), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 5, 2, FXD_EFMT_VERTEX_S16, NULL), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 4, 2, FXD_EFMT_VERTEX_S16, v), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 9, 2, FXD_EFMT_VERTEX_S24, v), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 5, 1, FXD_EFMT_VERTEX_S16, v), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 5, 7, FXD_EFMT_VERTEX_S16, v), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 5, 2, FXD_EFMT_COORD_U16, v), FXD_E_ARG);
    v[17] = 32768;
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 5, 2, FXD_EFMT_VERTEX_S16, v), FXD_E_ARG);
    v[17] = -32769;
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 5, 2, FXD_EFMT_VERTEX_S16, v), FXD_E_ARG);
    v[17] = 1 << 20; /* s24 at F = 5: -2^20 ... 2^20 - 1 */
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 5, 2, FXD_EFMT_VERTEX_S24, v), FXD_E_ARG);
    v[17] = -(1 << 20) - 1;
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 5, 2, FXD_EFMT_VERTEX_S24, v), FXD_E_ARG);
    assert_int_equal(w.section_count, 0);
    v[17] = -(1 << 20);
    v[16] = (1 << 20) - 1;
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 5, 2, FXD_EFMT_VERTEX_S24, v), FXD_OK);

    /* spans of an 8-pixel row */
    {
        static const struct { uint32_t n, s[6]; } bad[] = {
            {1, {3, 3}}, {1, {4, 3}}, {1, {0, 9}}, {2, {0, 4, 3, 6}}, {2, {4, 6, 0, 2}},
            {3, {0, 2, 3, 5, 4, 8}},
        };
        uint32_t cnt[8];
        for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            memset(cnt, 0, sizeof cnt);
            cnt[5] = bad[i].n;
            assert_int_equal(fxd_mapw_add_spans(&w, 0, cnt, bad[i].s), FXD_E_ARG);
        }
        assert_int_equal(fxd_mapw_add_spans(NULL, 0, NULL, NULL), FXD_E_ARG);
        memset(cnt, 0, sizeof cnt);
        cnt[2] = 1;
        assert_int_equal(fxd_mapw_add_spans(&w, 0, cnt, NULL), FXD_E_ARG);
        cnt[2] = 0;
        assert_int_equal(fxd_mapw_add_spans(&w, 0, cnt, NULL), FXD_OK); /* nothing to read */
        assert_int_equal(w.sect[1].desc.size, 4u * 8u);
    }

    /* text */
    assert_int_equal(fxd_mapw_add_text(NULL, "a", 1), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_text(&w, NULL, 1), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_text(&w, "a\001b", 3), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_text(&w, "a\rb", 3), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_text(&w, "a\0b", 3), FXD_E_ARG);
    if (sizeof(size_t) > 4u) /* never read: the length is refused first */
        assert_int_equal(fxd_mapw_add_text(&w, "a", (size_t)((uint64_t)1 << 32)), FXD_E_OVERFLOW);
    assert_int_equal(fxd_mapw_add_text(&w, "\xC3\xA9\t\n", 4), FXD_OK);

    /* tiles of the 8 x 8 plane, from a 20 x 20 source */
    r[0].w = r[0].h = 2;
    assert_int_equal(fxd_mapw_add_tiles(NULL, 0, 4, 4, r), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_tiles(&w, 0, 4, 4, NULL), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_tiles(&w, 0, 0, 4, r), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_tiles(&w, 0, 4, 0, r), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_tiles(&w, 0, 9, 4, r), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_tiles(&w, 0, 4, 9, r), FXD_E_ARG);
    {
        static const fxd_rect badr[] = {{0, 0, 1, 4}, {0, 0, 4, 1}, {19, 0, 2, 2}, {0, 18, 2, 3},
                                        {1, 0, 0, 0}, {0, 0, 0, 2}, {0xFFFFFFFFu, 0, 2, 2},
                                        {2, 0, 0xFFFFFFFFu, 2}};
        for (i = 0; i < sizeof badr / sizeof badr[0]; i++) {
            r[3] = badr[i];
            assert_int_equal(fxd_mapw_add_tiles(&w, 0, 4, 4, r), FXD_E_ARG);
        }
        r[3].x = 18;
        r[3].y = 0;
        r[3].w = 2;
        r[3].h = 20;
        assert_int_equal(fxd_mapw_add_tiles(&w, 0, 4, 4, r), FXD_OK);
        assert_int_equal(w.sect[w.section_count - 1u].head[2], 2);
        assert_int_equal(w.sect[w.section_count - 1u].head[3], 20);
    }

    /* a section as it is */
    memset(&d, 0, sizeof d);
    d.type = 77;
    d.size = 2;
    assert_int_equal(fxd_mapw_add_section(NULL, &d, one), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_section(&w, NULL, one), FXD_E_ARG);
    assert_int_equal(fxd_mapw_add_section(&w, &d, NULL), FXD_E_ARG);
    d.flags = 2;
    assert_int_equal(fxd_mapw_add_section(&w, &d, one), FXD_E_ARG);
    d.flags = FXD_MAP_SECT_CRITICAL;
    assert_int_equal(fxd_mapw_add_section(&w, &d, one), FXD_OK);
    d.size = 0;
    assert_int_equal(fxd_mapw_add_section(&w, &d, NULL), FXD_OK);
}

/* The table holds FXD_MAX_SECTIONS; one more is FXD_E_OVERFLOW for every add. */
static void test_table_full(void **state)
{
    fxd_map_writer w;
    fxd_map_section d;
    static const int32_t v[2 * 4] = {0};
    const fxd_rect r[1] = {{0, 0, 0, 0}};
    unsigned i;
    (void)state;
    memset(&d, 0, sizeof d);
    d.type = 200;
    assert_int_equal(fxd_mapw_init(&w, 4, 4, 4, 4, FXD_SITING_NONE), FXD_OK);
    for (i = 0; i < FXD_MAX_SECTIONS; i++)
        assert_int_equal(fxd_mapw_add_section(&w, &d, NULL), FXD_OK);
    assert_int_equal(fxd_mapw_add_section(&w, &d, NULL), FXD_E_OVERFLOW);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 5), FXD_E_OVERFLOW);
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 5, 2, FXD_EFMT_VERTEX_S16, v), FXD_E_OVERFLOW);
    assert_int_equal(fxd_mapw_add_spans(&w, 0, NULL, NULL), FXD_E_OVERFLOW);
    assert_int_equal(fxd_mapw_add_text(&w, "", 0), FXD_E_OVERFLOW);
    assert_int_equal(fxd_mapw_add_tiles(&w, 0, 4, 4, r), FXD_E_OVERFLOW);
    assert_int_equal(w.section_count, FXD_MAX_SECTIONS);
}

/* The rules between sections: fxd_mapw_size and fxd_mapw_write refuse. */
static void test_set_errors(void **state)
{
    static const int32_t v[2 * 9] = {0};
    fxd_map_writer w;
    fxd_map_section d;
    const fxd_rect r[16] = {{0, 0, 0, 0}};
    uint8_t buf[64];
    size_t size;
    unsigned k;
    (void)state;
    assert_int_equal(fxd_mapw_size(NULL, &size), FXD_E_ARG);
    for (k = 0;; k++) {
        int ok = 1;
        switch (k) {
        case 0: /* nothing */
            assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_NONE), FXD_OK);
            break;
        case 1: /* TEXT only */
            assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_NONE), FXD_OK);
            ok = fxd_mapw_add_text(&w, "a", 1) == FXD_OK;
            break;
        case 2: /* a siting without a chroma map */
            assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_CENTER), FXD_OK);
            ok = fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 5) == FXD_OK;
            break;
        case 3: /* a chroma map (copied) without a siting */
            assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_NONE), FXD_OK);
            ok = fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 5) == FXD_OK;
            d = w.sect[0].desc;
            d.plane = 1;
            d.size = 0; /* an empty payload will do: the set is refused first */
            ok = ok && fxd_mapw_add_section(&w, &d, NULL) == FXD_OK;
            break;
        case 4: /* two maps for plane 0 */
            assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_NONE), FXD_OK);
            ok = fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 5) == FXD_OK &&
                 fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U24, 5) == FXD_OK;
            break;
        case 5: /* a MESH without SPANS */
            assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_NONE), FXD_OK);
            ok = fxd_mapw_add_mesh(&w, 0, 5, 2, FXD_EFMT_VERTEX_S16, v) == FXD_OK;
            break;
        case 6: /* SPANS beside a dense map */
            assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_NONE), FXD_OK);
            ok = fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 5) == FXD_OK &&
                 fxd_mapw_add_spans(&w, 0, NULL, NULL) == FXD_OK;
            break;
        case 7: /* two SPANS for plane 0 */
            assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_NONE), FXD_OK);
            ok = fxd_mapw_add_mesh(&w, 0, 5, 2, FXD_EFMT_VERTEX_S16, v) == FXD_OK &&
                 fxd_mapw_add_spans(&w, 0, NULL, NULL) == FXD_OK &&
                 fxd_mapw_add_spans(&w, 0, NULL, NULL) == FXD_OK;
            break;
        case 8: /* two TEXT */
            assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_NONE), FXD_OK);
            ok = fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 5) == FXD_OK &&
                 fxd_mapw_add_text(&w, "a", 1) == FXD_OK && fxd_mapw_add_text(&w, "", 0) == FXD_OK;
            break;
        case 9: /* two plans for plane 0 */
            assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_NONE), FXD_OK);
            ok = fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 5) == FXD_OK &&
                 fxd_mapw_add_tiles(&w, 0, 4, 4, r) == FXD_OK &&
                 fxd_mapw_add_tiles(&w, 0, 8, 8, r) == FXD_OK;
            break;
        case 10: /* a plan for a plane without a map */
            assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_NONE), FXD_OK);
            ok = fxd_mapw_add_tiles(&w, 0, 4, 4, r) == FXD_OK;
            break;
        case 11: /* with a chroma map: a luma plan alone */
        case 12: /* a chroma plan alone */
        case 13: /* an odd luma tile */
        case 14: /* a chroma tile other than the luma tile halved */
        case 15: /* grids that differ */
            assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_CENTER), FXD_OK);
            ok = fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 5) == FXD_OK &&
                 fxd_mapw_add_dense(&w, 1, FXD_EFMT_COORD_U16, 5) == FXD_OK;
            if (k != 12)
                ok = ok && fxd_mapw_add_tiles(&w, 0, k == 13 ? 3u : 4u, 4, r) == FXD_OK;
            if (k == 12 || k == 14)
                ok = ok && fxd_mapw_add_tiles(&w, 1, 2, 1, r) == FXD_OK;
            if (k == 13)
                ok = ok && fxd_mapw_add_tiles(&w, 1, 1, 2, r) == FXD_OK;
            if (k == 15) { /* a copied chroma plan of 2 x 2 tiles with a 3 x 2 grid */
                static const uint8_t head[8 + 6 * 8] = {2, 0, 2, 0};
                memset(&d, 0, sizeof d);
                d.type = FXD_SECT_TILES;
                d.plane = 1;
                d.width = 3;
                d.height = 2;
                d.entry_format = FXD_EFMT_RECT_U16;
                d.entry_size = 8;
                d.size = sizeof head;
                ok = ok && fxd_mapw_add_section(&w, &d, head) == FXD_OK;
            }
            break;
        default:
            ok = -1;
            break;
        }
        if (ok < 0)
            break;
        assert_true(ok);
        if (fxd_mapw_size(&w, &size) != FXD_E_ARG)
            fail_msg("case %u: fxd_mapw_size accepted the sections", k);
        assert_int_equal(fxd_mapw_write(&w, buf, sizeof buf), FXD_E_ARG);
    }
    /* the paired plans of case 15, with the grid left alone, are fine */
    assert_int_equal(fxd_mapw_init(&w, 8, 8, 8, 8, FXD_SITING_CENTER), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 5), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, 1, FXD_EFMT_COORD_U16, 5), FXD_OK);
    assert_int_equal(fxd_mapw_add_tiles(&w, 1, 2, 2, r), FXD_OK);
    assert_int_equal(fxd_mapw_add_tiles(&w, 0, 4, 4, r), FXD_OK);
    assert_int_equal(fxd_mapw_size(&w, &size), FXD_OK);
}

/* 4 GiB or more: FXD_E_OVERFLOW from the layout, before any byte. */
static void test_size_overflow(void **state)
{
    fxd_map_writer w;
    fxd_map_section d;
    size_t size = 7;
    (void)state;
    /* 16384^2 stored weights (3 GiB), the chroma plane's (768 MiB) and a
     * copied section of 256 MiB (its bytes are not read before the write) */
    memset(&d, 0, sizeof d);
    d.type = 99;
    d.size = 1u << 28;
    assert_int_equal(fxd_mapw_init(&w, FXD_MAX_DIM, FXD_MAX_DIM, 256, 256, FXD_SITING_CENTER),
                     FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_WEIGHTS_U16, 5), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, 1, FXD_EFMT_WEIGHTS_U16, 5), FXD_OK);
    assert_int_equal(fxd_mapw_size(&w, &size), FXD_OK); /* 3.75 GiB + 128 bytes */
    assert_int_equal(size, 128u + 12u * ((uint64_t)FXD_MAX_DIM * FXD_MAX_DIM * 5u / 4u));
    assert_int_equal(fxd_mapw_add_section(&w, &d, &w), FXD_OK);
    size = 7;
    assert_int_equal(fxd_mapw_size(&w, &size), FXD_E_OVERFLOW);
    assert_int_equal(size, 7);
    assert_int_equal(fxd_mapw_write(&w, &w, 1), FXD_E_OVERFLOW);
    /* below: the plane-0 map alone (3 GiB + 96 bytes) */
    assert_int_equal(fxd_mapw_init(&w, FXD_MAX_DIM, FXD_MAX_DIM, 256, 256, FXD_SITING_NONE),
                     FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_WEIGHTS_U16, 5), FXD_OK);
    assert_int_equal(fxd_mapw_size(&w, &size), FXD_OK);
    assert_int_equal(size, 96u + (uint64_t)FXD_MAX_DIM * FXD_MAX_DIM * 12u);
    assert_int_equal(w.sect[0].desc.offset, 96);
}

/* fxd_mapw_write's buffer; fxd_mapw_payload and fxd_mapw_finish before it. */
static void test_write_errors(void **state)
{
    fxd_map_writer w;
    uint8_t *mem;
    size_t size;
    fxd_map m;
    (void)state;
    assert_int_equal(fxd_mapw_init(&w, 3, 2, 4, 4, FXD_SITING_NONE), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, 0, FXD_EFMT_COORD_U16, 5), FXD_OK);
    assert_null(fxd_mapw_payload(&w, 0));
    assert_null(fxd_mapw_payload(NULL, 0));
    assert_int_equal(fxd_mapw_finish(&w), FXD_E_ARG);
    assert_int_equal(fxd_mapw_finish(NULL), FXD_E_ARG);
    assert_int_equal(fxd_mapw_size(&w, NULL), FXD_E_ARG);
    assert_int_equal(fxd_mapw_size(&w, &size), FXD_OK);
    assert_int_equal(size, 128); /* header, one descriptor, 24 bytes at 96, padding */
    assert_int_equal(posix_memalign((void **)&mem, 64, size + 16), 0);
    assert_int_equal(fxd_mapw_write(NULL, mem, size), FXD_E_ARG);
    assert_int_equal(fxd_mapw_write(&w, NULL, size), FXD_E_ARG);
    assert_int_equal(fxd_mapw_write(&w, mem + 1, size), FXD_E_ALIGN);
    assert_int_equal(fxd_mapw_write(&w, mem + 8, size), FXD_E_ALIGN);
    assert_int_equal(fxd_mapw_write(&w, mem, size - 1), FXD_E_SIZE);
    assert_null(fxd_mapw_payload(&w, 0));
    /* a longer buffer is fine; the file is its size */
    assert_int_equal(fxd_mapw_write(&w, mem + 16, size), FXD_OK);
    assert_ptr_equal(fxd_mapw_payload(&w, 0), mem + 16 + 96);
    assert_int_equal(fxd_mapw_finish(&w), FXD_OK);
    assert_int_equal(fxd_map_open(&m, mem + 16, size), FXD_OK); /* every entry (0, 0) */
    assert_int_equal(get32(mem + 16 + FXD_MAP_OFF_FSIZE), size);
    free(mem);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dense_roundtrip),
        cmocka_unit_test(test_put_entry),
        cmocka_unit_test(test_worked_examples),
        cmocka_unit_test(test_mesh_roundtrip),
        cmocka_unit_test(test_mesh_write_is_the_writer),
        cmocka_unit_test(test_tiles_roundtrip),
        cmocka_unit_test(test_tiles_422),
        cmocka_unit_test(test_init_errors),
        cmocka_unit_test(test_plane_errors),
        cmocka_unit_test(test_add_errors),
        cmocka_unit_test(test_table_full),
        cmocka_unit_test(test_set_errors),
        cmocka_unit_test(test_size_overflow),
        cmocka_unit_test(test_write_errors),
    };
    return cmocka_run_group_tests_name("mapwrite", tests, NULL, NULL);
}
