/*
 * test_mapvalid.c - the validation order of docs/mapfile.md, read from
 * the page itself.
 *
 * test_doc_steps parses the numbered list of the "Validation" section
 * (each step: its number and the one status it names) and runs, for every
 * step, maps that are valid except for a violation of that step: each must
 * get that step's status. Where a later step has another status, a map
 * breaking both must get the earlier step's, and the later violation
 * alone, on the same map, the later step's. Every step needs a case here
 * and every step but the last an order case, so the page and the reader
 * cannot drift apart: renumbering, reordering or adding a step without
 * the reader following (or this table) fails.
 *
 * The maps are small valid maps written with the map writer: dense COORD
 * and WEIGHTS maps with 4:2:0 chroma and tile plans, a mesh map with
 * chroma and tile plans, and a 4:2:2 map; each carries TEXT and a
 * non-critical section of an unknown type. Tampered copies get their CRCs
 * recomputed (but where a step is about a CRC).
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
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

/* ---- The fixtures ---------------------------------------------------------- */

enum { FX_COORD, FX_WEIGHTS, FX_MESH, FX_422, N_FX };

typedef struct fixture {
    uint8_t *b;
    size_t len;
} fixture;

static fixture g_fx[N_FX];

/* Section indexes. Dense fixtures: luma, chroma, TEXT, unknown, luma
 * plan, chroma plan (no plans in FX_422). FX_MESH: MESH, SPANS of plane
 * 0, MESH, SPANS of plane 1, TEXT, unknown, luma plan, chroma plan. */
enum { S_L = 0, S_C = 1, S_T = 2, S_X = 3, S_TL = 4, S_TC = 5 };
enum { S_M0 = 0, S_S0 = 1, S_M1 = 2, S_S1 = 3, S_MT = 4, S_MX = 5, S_MTL = 6, S_MTC = 7 };

#define OW 8u
#define OH 6u
#define SW 12u
#define SH 10u
#define TEXT "tool: test_mapvalid\n"

static uint32_t rd16(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8;
}

static uint32_t rd32(const uint8_t *p)
{
    return rd16(p) | rd16(p + 2) << 16;
}

#define DESC(i) (FXD_MAP_HEADER_SIZE + (i) * FXD_MAP_SECTION_ENTRY_SIZE)

/* Finish the writer's map into an aligned buffer of exactly its size. */
static fixture finish(fxd_map_writer *w, int dense)
{
    fixture f;
    size_t len;
    void *mem = NULL;
    uint32_t k, i;
    assert_int_equal(fxd_mapw_size(w, &len), FXD_OK);
    assert_int_equal(posix_memalign(&mem, 64, len), 0);
    assert_int_equal(fxd_mapw_write(w, mem, len), FXD_OK);
    for (k = 0; dense && k < 2u; k++) {
        const fxd_map_section *d = &w->sect[k].desc;
        uint8_t *p = fxd_mapw_payload(w, k);
        for (i = 0; i < d->width * d->height; i++) {
            /* positions well inside the source plane; entry 5 invalid */
            uint32_t x = (i % d->width) * 32u + 7u + 3u * k, y = (i / d->width) * 32u + 9u;
            fxd_map_put_entry(p + (size_t)i * d->entry_size, d->entry_format, d->frac_bits,
                              i != 5u, x, y);
        }
    }
    assert_int_equal(fxd_mapw_finish(w), FXD_OK);
    f.b = mem;
    f.len = len;
    return f;
}

/* A map with tile plans of 4 x 2 luma tiles, via fxd_map_add_tiles. */
static fixture with_tiles(fixture f)
{
    fixture t;
    uint8_t *out = NULL;
    assert_int_equal(fxd_map_add_tiles(f.b, f.len, 4, 2, &out, &t.len), FXD_OK);
    t.b = tu_aligned_copy(out, t.len);
    free(out);
    free(f.b);
    return t;
}

static void add_tail(fxd_map_writer *w)
{
    fxd_map_section x;
    memset(&x, 0, sizeof x);
    x.type = 200; /* a later minor's optional section: skipped */
    x.size = 3;
    assert_int_equal(fxd_mapw_add_text(w, TEXT, strlen(TEXT)), FXD_OK);
    assert_int_equal(fxd_mapw_add_section(w, &x, "x y"), FXD_OK);
}

static fixture make_dense(unsigned efmt, unsigned siting)
{
    fxd_map_writer w;
    unsigned cp = siting == FXD_SITING_422 ? FXD_PLANE_CHROMA422 : FXD_PLANE_CHROMA;
    assert_int_equal(fxd_mapw_init(&w, OW, OH, SW, SH, siting), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, FXD_PLANE_FULL, efmt, 5), FXD_OK);
    assert_int_equal(fxd_mapw_add_dense(&w, cp, efmt, 5), FXD_OK);
    add_tail(&w);
    return finish(&w, 1);
}

static fixture make_mesh(void)
{
    /* plane 0: 8 x 6 at s = 2, 3 x 3 vertices; plane 1: 4 x 3, 2 x 2 */
    static int32_t v0[18], v1[8];
    /* rows: [0,8) / [0,2) [3,5) [6,8) / [1,7) / [0,3) [4,8) / none / [2,8) */
    static const uint32_t c0[6] = {1, 3, 1, 2, 0, 1};
    static const uint32_t p0[] = {0, 8, 0, 2, 3, 5, 6, 8, 1, 7, 0, 3, 4, 8, 2, 8};
    /* rows: [0,4) / [0,1) [2,4) / [1,3) */
    static const uint32_t c1[3] = {1, 2, 1};
    static const uint32_t p1[] = {0, 4, 0, 1, 2, 4, 1, 3};
    fxd_map_writer w;
    uint32_t i;
    for (i = 0; i < 9u; i++) {
        v0[2u * i] = (int32_t)((i % 3u) * 4u * 64u + 40u);
        v0[2u * i + 1u] = (int32_t)((i / 3u) * 4u * 64u + 20u);
    }
    for (i = 0; i < 4u; i++) {
        v1[2u * i] = (int32_t)((i % 2u) * 4u * 64u + 30u);
        v1[2u * i + 1u] = (int32_t)((i / 2u) * 4u * 64u + 25u);
    }
    assert_int_equal(fxd_mapw_init(&w, OW, OH, SW, SH, FXD_SITING_CENTER), FXD_OK);
    assert_int_equal(fxd_mapw_add_mesh(&w, 0, 6, 2, FXD_EFMT_VERTEX_S24, v0), FXD_OK);
    assert_int_equal(fxd_mapw_add_spans(&w, 0, c0, p0), FXD_OK);
    assert_int_equal(fxd_mapw_add_mesh(&w, 1, 6, 2, FXD_EFMT_VERTEX_S24, v1), FXD_OK);
    assert_int_equal(fxd_mapw_add_spans(&w, 1, c1, p1), FXD_OK);
    add_tail(&w);
    return finish(&w, 0);
}

/* ---- Edits ------------------------------------------------------------------- */

/* A copy of a fixture under edit, and how it is handed to fxd_map_open. */
typedef struct work {
    int fx;
    uint8_t *mem, *b; /* b: the map, 16-aligned in mem (or 1 byte past) */
    size_t len;       /* bytes given to fxd_map_open */
    int null_map, null_buf, misalign;
} work;

/* An edit: called before the CRCs are recomputed (post 0) and after (1). */
typedef void (*edit_fn)(work *w, int post);

static uint8_t *desc(work *w, unsigned i)
{
    return w->b + DESC(i);
}

static uint8_t *payload(work *w, unsigned i)
{
    return w->b + rd32(desc(w, i) + FXD_MAP_SOFF_OFFSET);
}

static void put16(uint8_t *p, uint32_t v)
{
    tu_put16(p, v);
}

static void put32(uint8_t *p, uint32_t v)
{
    tu_put32(p, v);
}

/* Section i becomes an optional section of an unknown type: skipped. */
static void to_unknown(work *w, unsigned i)
{
    put32(desc(w, i) + FXD_MAP_SOFF_TYPE, 0x40);
    put16(desc(w, i) + FXD_MAP_SOFF_FLAGS, 0);
}

static unsigned dense_esize(work *w)
{
    return w->fx == FX_WEIGHTS ? 12u : 4u;
}

/* dense entry k of section s: x (whole pixels for WEIGHTS, Q.5 otherwise) */
static void set_entry_x(work *w, unsigned s, unsigned k, uint32_t x)
{
    put16(payload(w, s) + k * dense_esize(w), x);
}

#define PRE if (post) return
#define POST if (!post) return

/* steps 1 ... 3 */
static void e_map_null(work *w, int post) { PRE; w->null_map = 1; }
static void e_buf_null(work *w, int post) { PRE; w->null_buf = 1; }
static void e_misalign(work *w, int post) { PRE; w->misalign = 1; }
static void e_len63(work *w, int post) { PRE; w->len = 63; }
/* steps 4 ... 9 */
static void e_magic(work *w, int post) { PRE; w->b[1] = 'f'; }
static void e_version(work *w, int post) { PRE; put16(w->b + FXD_MAP_OFF_VMAJOR, 2); }
static void e_header_crc(work *w, int post) { POST; w->b[FXD_MAP_OFF_OUT_W] ^= 1u; }
static void e_header_size(work *w, int post) { PRE; put32(w->b + FXD_MAP_OFF_HSIZE, 65); }
static void e_siting4(work *w, int post) { PRE; w->b[FXD_MAP_OFF_SITING] = 4; }
static void e_hflags(work *w, int post) { PRE; put32(w->b + FXD_MAP_OFF_FLAGS, 1); }
static void e_reserved0(work *w, int post) { PRE; w->b[FXD_MAP_OFF_RESERVED0 + 2] = 1; }
static void e_fsize10(work *w, int post) { PRE; put32(w->b + FXD_MAP_OFF_FSIZE, 10); }
static void e_fsize_long(work *w, int post)
{
    PRE;
    put32(w->b + FXD_MAP_OFF_FSIZE, (uint32_t)w->len + 16u);
}
static void e_payload_crc(work *w, int post) { POST; w->b[w->len - 1u] ^= 0x40u; }
/* steps 10, 11 */
static void e_out_w0(work *w, int post) { PRE; put32(w->b + FXD_MAP_OFF_OUT_W, 0); }
static void e_src_w2(work *w, int post) { PRE; put32(w->b + FXD_MAP_OFF_SRC_W, 2); }
static void e_src_h2(work *w, int post) { PRE; put32(w->b + FXD_MAP_OFF_SRC_H, 2); }
static void e_nsect0(work *w, int post) { PRE; put32(w->b + FXD_MAP_OFF_NSECT, 0); }
static void e_nsect65(work *w, int post) { PRE; put32(w->b + FXD_MAP_OFF_NSECT, 65); }
/* steps 12 ... 14 */
static void e_s0_misaligned(work *w, int post)
{
    PRE;
    put32(desc(w, 0) + FXD_MAP_SOFF_OFFSET, rd32(desc(w, 0) + FXD_MAP_SOFF_OFFSET) + 8u);
}
static void e_s0_reserved(work *w, int post) { PRE; put32(desc(w, 0) + FXD_MAP_SOFF_RESERVED, 1); }
static void e_s0_flag2(work *w, int post) { PRE; put16(desc(w, 0) + FXD_MAP_SOFF_FLAGS, 3); }
static void e_s0_not_critical(work *w, int post) { PRE; put16(desc(w, 0) + FXD_MAP_SOFF_FLAGS, 0); }
static void e_s1_not_critical(work *w, int post) { PRE; put16(desc(w, 1) + FXD_MAP_SOFF_FLAGS, 0); }
static void e_text_critical(work *w, int post)
{
    PRE;
    put16(desc(w, w->fx == FX_MESH ? S_MT : S_T) + FXD_MAP_SOFF_FLAGS, FXD_MAP_SECT_CRITICAL);
}
static void e_tiles_critical(work *w, int post)
{
    PRE;
    put16(desc(w, w->fx == FX_MESH ? S_MTL : S_TL) + FXD_MAP_SOFF_FLAGS, FXD_MAP_SECT_CRITICAL);
}
static void e_s0_type99(work *w, int post) { PRE; put32(desc(w, 0) + FXD_MAP_SOFF_TYPE, 99); }
static void e_text_type99(work *w, int post)
{
    PRE;
    put32(desc(w, S_T) + FXD_MAP_SOFF_TYPE, 99);
    put16(desc(w, S_T) + FXD_MAP_SOFF_FLAGS, FXD_MAP_SECT_CRITICAL);
}
/* steps 15 ... 17 */
static void e_text_width(work *w, int post) { PRE; put32(desc(w, S_T) + FXD_MAP_SOFF_WIDTH, 1); }
static void e_x_is_text(work *w, int post) { PRE; put32(desc(w, S_X) + FXD_MAP_SOFF_TYPE, 1); }
static void e_text_ctrl(work *w, int post) { PRE; payload(w, S_T)[4] = 0x01; }
/* steps 18 ... 21 */
static void e_luma_plane3(work *w, int post) { PRE; put16(desc(w, S_L) + FXD_MAP_SOFF_PLANE, 3); }
static void e_chroma_plane2(work *w, int post) { PRE; put16(desc(w, S_C) + FXD_MAP_SOFF_PLANE, 2); }
static void e_chroma_plane1(work *w, int post) { PRE; put16(desc(w, S_C) + FXD_MAP_SOFF_PLANE, 1); }
static void e_chroma_plane0(work *w, int post) { PRE; put16(desc(w, S_C) + FXD_MAP_SOFF_PLANE, 0); }
static void e_siting0(work *w, int post) { PRE; w->b[FXD_MAP_OFF_SITING] = 0; }
static void e_spans1_plane0(work *w, int post) { PRE; put16(desc(w, S_S1) + FXD_MAP_SOFF_PLANE, 0); }
/* the unknown section becomes a second chroma COORD map: as the siting's
 * chroma plane (a duplicate), or with the other chroma plane id */
static void x_as_coord(work *w, unsigned plane)
{
    put32(desc(w, S_X) + FXD_MAP_SOFF_TYPE, FXD_SECT_COORD);
    put16(desc(w, S_X) + FXD_MAP_SOFF_FLAGS, FXD_MAP_SECT_CRITICAL);
    put16(desc(w, S_X) + FXD_MAP_SOFF_PLANE, plane);
}
static void e_x_chroma_dup(work *w, int post) { PRE; x_as_coord(w, w->fx == FX_422 ? 2u : 1u); }
static void e_x_chroma_other(work *w, int post) { PRE; x_as_coord(w, w->fx == FX_422 ? 1u : 2u); }
/* step 22 */
static void e_luma_f4(work *w, int post) { PRE; desc(w, S_L)[FXD_MAP_SOFF_FRAC] = 4; }
static void e_luma_width(work *w, int post) { PRE; put32(desc(w, S_L) + FXD_MAP_SOFF_WIDTH, OW - 1u); }
static void e_src_w2100(work *w, int post) { PRE; put32(w->b + FXD_MAP_OFF_SRC_W, 2100); }
static void e_weights_f8(work *w, int post)
{
    PRE;
    desc(w, S_L)[FXD_MAP_SOFF_FRAC] = 8;
    desc(w, S_L)[FXD_MAP_SOFF_WBITS] = 16;
}
/* steps 23 ... 25: entry 1 partial marker, entry 0 or 2 out of bounds */
static void e_partial1(work *w, int post) { PRE; set_entry_x(w, S_L, 1, 0xFFFFu); }
static void e_chroma_partial1(work *w, int post) { PRE; set_entry_x(w, S_C, 1, 0xFFFFu); }
static void e_marker_weight(work *w, int post) { PRE; put16(payload(w, S_L) + 5u * 12u + 6u, 1); }
static void e_bounds0(work *w, int post)
{
    PRE;
    set_entry_x(w, S_L, 0, w->fx == FX_WEIGHTS ? SW - 1u : (SW - 1u) << 5);
}
static void e_bounds2(work *w, int post)
{
    PRE;
    set_entry_x(w, S_L, 2, w->fx == FX_WEIGHTS ? SW - 1u : (SW - 1u) << 5);
}
static void e_weights_sum1(work *w, int post)
{
    uint8_t *e;
    PRE;
    e = payload(w, S_L) + 12u;
    put16(e + 4, rd16(e + 4) + 1u);
}
static void e_chroma_unknown(work *w, int post) { PRE; to_unknown(w, S_C); }
static void e_luma_unknown(work *w, int post) { PRE; to_unknown(w, S_L); }
/* steps 26 ... 29: the plane-0 MESH */
static void e_mesh_f4(work *w, int post) { PRE; desc(w, S_M0)[FXD_MAP_SOFF_FRAC] = 4; }
static void e_mesh_s16_size(work *w, int post) { PRE; desc(w, S_M0)[FXD_MAP_SOFF_ESIZE] = 4; }
static void e_mesh_step7(work *w, int post) { PRE; desc(w, S_M0)[FXD_MAP_SOFF_STEP] = 7; }
static void e_mesh_width(work *w, int post) { PRE; put32(desc(w, S_M0) + FXD_MAP_SOFF_WIDTH, 4); }
static void e_mesh_vertex(work *w, int post)
{
    PRE;
    payload(w, S_M0)[9] = 0x00; /* vertex 1's y = 2^21: one past the range at F = 6 */
    payload(w, S_M0)[10] = 0x00;
    payload(w, S_M0)[11] = 0x20;
}
/* steps 30 ... 37: the plane-0 SPANS. List: row 1 at 0 ... 2, row 3 at 3, 4. */
static uint8_t *row(work *w, unsigned y)
{
    return payload(w, S_S0) + 4u * y;
}
static uint8_t *list(work *w, unsigned k)
{
    return payload(w, S_S0) + 4u * (OH + k);
}
static void e_spans_f1(work *w, int post) { PRE; desc(w, S_S0)[FXD_MAP_SOFF_FRAC] = 1; }
static void e_row0_range(work *w, int post) { PRE; put32(row(w, 0), 5u | 4u << 16); }
static void e_row2_range(work *w, int post) { PRE; put32(row(w, 2), 1u | 9u << 16); }
static void e_row1_index(work *w, int post) { PRE; put32(row(w, 1), FXD_SPAN_MULTI | 1u); }
static void e_list0_range(work *w, int post) { PRE; put32(list(w, 0), 0u | 9u << 16); }
static void e_list1_order(work *w, int post) { PRE; put32(list(w, 1), 1u | 5u << 16); }
static void e_past_end(work *w, int post) { PRE; put32(list(w, 4), 4u | 8u << 16); }
static void e_one_span_list(work *w, int post) { PRE; put32(list(w, 3), 0u | 3u << 16 | FXD_SPAN_LAST); }
static void e_list_unused(work *w, int post) { PRE; put32(row(w, 3), 0u | 3u << 16); }
/* steps 38, 39 */
static unsigned plan(work *w, int chroma)
{
    return w->fx == FX_MESH ? (chroma ? S_MTC : S_MTL) : (chroma ? S_TC : S_TL);
}
static void e_plan_plane3(work *w, int post) { PRE; put16(desc(w, plan(w, 0)) + FXD_MAP_SOFF_PLANE, 3); }
static void e_cplan_plane0(work *w, int post) { PRE; put16(desc(w, plan(w, 1)) + FXD_MAP_SOFF_PLANE, 0); }
/* steps 40 ... 42 */
static void e_mesh0_unknown(work *w, int post) { PRE; to_unknown(w, S_M0); }
static void e_spans1_unknown(work *w, int post) { PRE; to_unknown(w, S_S1); }
static void e_chroma_plan_unknown(work *w, int post) { PRE; to_unknown(w, plan(w, 1)); }
/* steps 43 ... 47 */
static void e_plan_f1(work *w, int post) { PRE; desc(w, plan(w, 0))[FXD_MAP_SOFF_FRAC] = 1; }
static void e_cplan_f1(work *w, int post) { PRE; desc(w, plan(w, 1))[FXD_MAP_SOFF_FRAC] = 1; }
static void e_plan_tile0(work *w, int post) { PRE; put16(payload(w, plan(w, 0)), 0); }
static void e_cplan_plane2(work *w, int post) { PRE; put16(desc(w, plan(w, 1)) + FXD_MAP_SOFF_PLANE, 2); }
static void e_plan_grid(work *w, int post)
{
    PRE;
    put32(desc(w, plan(w, 0)) + FXD_MAP_SOFF_WIDTH, rd32(desc(w, plan(w, 0)) + FXD_MAP_SOFF_WIDTH) + 1u);
}
/* the first non-empty rectangle of a plan */
static uint8_t *rect(work *w, int chroma)
{
    uint8_t *p = payload(w, plan(w, chroma)) + FXD_TILES_HEAD_SIZE;
    while (rd16(p + 4) == 0u)
        p += 8;
    return p;
}
static void e_rect_w1(work *w, int post) { PRE; put16(rect(w, 0) + 4, 1); }
static void e_crect_w1(work *w, int post) { PRE; put16(rect(w, 1) + 4, 1); }
static void e_plan_max(work *w, int post)
{
    PRE;
    put16(payload(w, plan(w, 0)) + 4, rd16(payload(w, plan(w, 0)) + 4) + 1u);
}
/* A rectangle one column short (tight rectangles: its last column is
 * read), one whose width another rectangle has too, so max_w stays right. */
static void e_rect_short(work *w, int post)
{
    uint8_t *h, *r = NULL;
    uint32_t n, t, u;
    PRE;
    h = payload(w, plan(w, 0)) + FXD_TILES_HEAD_SIZE;
    n = rd32(desc(w, plan(w, 0)) + FXD_MAP_SOFF_WIDTH) *
        rd32(desc(w, plan(w, 0)) + FXD_MAP_SOFF_HEIGHT);
    for (t = 0; t < n && r == NULL; t++)
        for (u = t + 1u; u < n && r == NULL; u++)
            if (rd16(h + 8u * t + 4u) >= 3u && rd16(h + 8u * t + 4u) == rd16(h + 8u * u + 4u))
                r = h + 8u * t;
    assert_non_null(r);
    put16(r + 4, rd16(r + 4) - 1u);
}

/* ---- Running a case ------------------------------------------------------------ */

static int run_edits(int fx, edit_fn a, edit_fn b)
{
    const fixture *f = &g_fx[fx];
    work w;
    fxd_map m;
    int st;
    memset(&w, 0, sizeof w);
    w.fx = fx;
    assert_int_equal(posix_memalign((void **)&w.mem, 64, f->len + 64), 0);
    w.b = w.mem + 16;
    memcpy(w.b, f->b, f->len);
    w.len = f->len;
    /* the later violation first, so the step's own edit may refine it */
    if (b != NULL)
        b(&w, 0);
    if (a != NULL)
        a(&w, 0);
    tu_map_fix_crc(w.b, f->len);
    if (b != NULL)
        b(&w, 1);
    if (a != NULL)
        a(&w, 1);
    if (w.misalign) {
        memmove(w.mem + 17, w.b, f->len);
        w.b = w.mem + 17;
    }
    st = fxd_map_open(w.null_map ? NULL : &m, w.null_buf ? NULL : w.b, w.len);
    free(w.mem);
    return st;
}

/* A case: a violation of `step` (edit a) on fixture fx; with `later`, also
 * one of that later step (edit b, made first; alone it must give that
 * step's status). */
typedef struct vcase {
    unsigned step;
    int fx;
    edit_fn a;
    unsigned later;
    edit_fn b;
    const char *what;
} vcase;

static const vcase k_cases[] = {
    {1, FX_COORD, e_map_null, 2, e_misalign, "map NULL"},
    {1, FX_COORD, e_buf_null, 3, e_len63, "buf NULL"},
    {2, FX_COORD, e_misalign, 3, e_len63, "buffer 1 byte past 16"},
    {3, FX_COORD, e_len63, 4, e_magic, "63 bytes"},
    {4, FX_COORD, e_magic, 5, e_version, "magic"},
    {5, FX_COORD, e_version, 6, e_header_crc, "version 2"},
    {6, FX_COORD, e_header_crc, 7, e_header_size, "header byte changed after the CRC"},
    {7, FX_COORD, e_header_size, 8, e_fsize_long, "header size 65"},
    {7, FX_MESH, e_siting4, 9, e_payload_crc, "siting 4"},
    {7, FX_COORD, e_hflags, 0, NULL, "header flags"},
    {7, FX_WEIGHTS, e_reserved0, 0, NULL, "reserved byte"},
    {7, FX_422, e_fsize10, 0, NULL, "file size 10"},
    {8, FX_COORD, e_fsize_long, 9, e_payload_crc, "file size past the buffer"},
    {9, FX_COORD, e_payload_crc, 10, e_out_w0, "payload byte changed after the CRC"},
    {10, FX_COORD, e_out_w0, 11, e_nsect0, "out width 0"},
    /* a 2-wide source's luma entries also leave it (step 24): DIMS first */
    {10, FX_422, e_src_w2, 11, e_nsect0, "4:2:2, source width 2"},
    {10, FX_COORD, e_src_h2, 0, NULL, "4:2:0, source height 2"},
    {11, FX_COORD, e_nsect0, 12, e_s0_misaligned, "no sections"},
    {11, FX_MESH, e_nsect65, 0, NULL, "65 sections"},
    {12, FX_COORD, e_s0_misaligned, 13, e_s0_reserved, "section at 8 past 16"},
    {13, FX_COORD, e_s0_reserved, 14, e_s0_type99, "reserved word"},
    {13, FX_WEIGHTS, e_s0_flag2, 0, NULL, "flag bit 1"},
    {13, FX_COORD, e_s0_not_critical, 0, NULL, "COORD not critical"},
    {13, FX_WEIGHTS, e_s1_not_critical, 0, NULL, "WEIGHTS not critical"},
    {13, FX_MESH, e_s0_not_critical, 0, NULL, "MESH not critical"},
    {13, FX_MESH, e_s1_not_critical, 0, NULL, "SPANS not critical"},
    {13, FX_422, e_text_critical, 0, NULL, "TEXT critical"},
    {13, FX_MESH, e_tiles_critical, 0, NULL, "TILES critical"},
    {14, FX_COORD, e_text_type99, 44, e_rect_w1, "critical type 99"},
    {15, FX_COORD, e_text_width, 17, e_text_ctrl, "TEXT with a width"},
    {16, FX_COORD, e_x_is_text, 44, e_rect_w1, "second TEXT"},
    {17, FX_COORD, e_text_ctrl, 44, e_rect_w1, "TEXT control byte"},
    {18, FX_COORD, e_luma_plane3, 23, e_partial1, "plane 3"},
    {18, FX_COORD, e_chroma_plane2, 23, e_chroma_partial1, "4:2:0 chroma as plane 2"},
    /* a second chroma map with the wrong plane id: the plane first */
    {18, FX_COORD, e_x_chroma_other, 21, e_x_chroma_dup, "a second 4:2:0 chroma map as plane 2"},
    {19, FX_422, e_chroma_plane1, 23, e_chroma_partial1, "4:2:2 chroma as plane 1"},
    {19, FX_422, e_x_chroma_other, 21, e_x_chroma_dup, "a second 4:2:2 chroma map as plane 1"},
    {20, FX_COORD, e_siting0, 23, e_chroma_partial1, "plane 1 with siting 0"},
    /* its width is not plane 0's either (step 22): DUP first */
    {21, FX_COORD, e_chroma_plane0, 23, e_chroma_partial1, "chroma COORD relabelled plane 0"},
    {21, FX_MESH, e_spans1_plane0, 0, NULL, "chroma SPANS relabelled plane 0"},
    {22, FX_COORD, e_luma_f4, 23, e_partial1, "F 4"},
    {22, FX_COORD, e_luma_width, 0, NULL, "width not the plane's"},
    {22, FX_COORD, e_src_w2100, 0, NULL, "COORD_U16 cannot hold a 2100-wide source at F 5"},
    {22, FX_WEIGHTS, e_weights_f8, 0, NULL, "WEIGHTS at F 8"},
    {23, FX_COORD, e_partial1, 24, e_bounds2, "one coordinate all ones"},
    {23, FX_WEIGHTS, e_marker_weight, 0, NULL, "WEIGHTS marker with a weight"},
    {24, FX_COORD, e_bounds0, 0, NULL, "x >> F = W - 1"},
    {24, FX_WEIGHTS, e_bounds0, 25, e_weights_sum1, "x0 = W - 1"},
    {25, FX_WEIGHTS, e_weights_sum1, 42, e_chroma_unknown, "weights sum 2^n + 1"},
    {26, FX_MESH, e_mesh_f4, 27, e_mesh_step7, "MESH F 4"},
    {26, FX_MESH, e_mesh_s16_size, 0, NULL, "MESH s24 of 4 bytes"},
    {27, FX_MESH, e_mesh_step7, 28, e_mesh_width, "s 7"},
    {28, FX_MESH, e_mesh_width, 29, e_mesh_vertex, "grid 4 wide"},
    {29, FX_MESH, e_mesh_vertex, 30, e_spans_f1, "vertex at 2^(15+F)"},
    {30, FX_MESH, e_spans_f1, 31, e_row0_range, "SPANS F 1"},
    {31, FX_MESH, e_row0_range, 32, e_row1_index, "row span [5, 4)"},
    {32, FX_MESH, e_row1_index, 34, e_list0_range, "first list row at 1"},
    {33, FX_MESH, e_past_end, 44, e_rect_w1, "last list without its last flag"},
    {34, FX_MESH, e_list0_range, 35, e_list1_order, "list span past the row"},
    {35, FX_MESH, e_list1_order, 37, e_list_unused, "list spans overlap"},
    {36, FX_MESH, e_one_span_list, 44, e_rect_w1, "a list of one span"},
    {37, FX_MESH, e_list_unused, 41, e_spans1_unknown, "list entries unused"},
    {38, FX_COORD, e_plan_plane3, 43, e_plan_f1, "plan for plane 3"},
    {39, FX_COORD, e_cplan_plane0, 43, e_cplan_f1, "two plans for plane 0"},
    {40, FX_422, e_luma_unknown, 42, e_chroma_unknown, "no plane-0 map"},
    {40, FX_MESH, e_mesh0_unknown, 41, e_spans1_unknown, "no plane-0 MESH, its SPANS left"},
    {41, FX_MESH, e_spans1_unknown, 43, e_cplan_f1, "chroma MESH without SPANS"},
    {42, FX_422, e_chroma_unknown, 0, NULL, "siting without a chroma map"},
    {42, FX_COORD, e_chroma_unknown, 44, e_rect_w1, "siting without a chroma map, its plan left"},
    {43, FX_COORD, e_cplan_plane2, 44, e_crect_w1, "4:2:0 chroma plan as plane 2"},
    {43, FX_COORD, e_plan_f1, 44, e_rect_w1, "plan F 1"},
    {43, FX_MESH, e_plan_tile0, 0, NULL, "tile width 0"},
    {43, FX_WEIGHTS, e_plan_grid, 0, NULL, "plan grid one too wide"},
    {44, FX_COORD, e_rect_w1, 45, e_plan_max, "rectangle 1 wide"},
    {45, FX_COORD, e_plan_max, 46, e_rect_short, "max_w one too large"},
    {46, FX_COORD, e_rect_short, 47, e_chroma_plan_unknown, "rectangle one column short"},
    {46, FX_MESH, e_rect_short, 0, NULL, "mesh plan rectangle one column short"},
    {47, FX_COORD, e_chroma_plan_unknown, 0, NULL, "luma plan alone"},
};
#define N_CASES (sizeof k_cases / sizeof k_cases[0])

/* Where steps run entry by entry (or row by row), the earlier entry
 * decides, whatever the step numbers: step, the edit decides. */
static const vcase k_loop_cases[] = {
    {24, FX_COORD, e_bounds0, 23, e_partial1, "entry 0 out of bounds, entry 1 partial"},
    {32, FX_MESH, e_row1_index, 31, e_row2_range, "row 1 index, row 2 range"},
};

/* ---- The steps of docs/mapfile.md ------------------------------------------------ */

typedef struct status_name {
    const char *name;
    int code;
} status_name;

static const status_name k_names[] = {
    {"FXD_E_ARG", FXD_E_ARG}, {"FXD_E_ALIGN", FXD_E_ALIGN},
    {"FXD_E_MAP_TRUNCATED", FXD_E_MAP_TRUNCATED}, {"FXD_E_MAP_MAGIC", FXD_E_MAP_MAGIC},
    {"FXD_E_MAP_VERSION", FXD_E_MAP_VERSION}, {"FXD_E_MAP_HEADER", FXD_E_MAP_HEADER},
    {"FXD_E_MAP_HEADER_CRC", FXD_E_MAP_HEADER_CRC}, {"FXD_E_MAP_CRC", FXD_E_MAP_CRC},
    {"FXD_E_MAP_DIMS", FXD_E_MAP_DIMS}, {"FXD_E_MAP_SECTION_TABLE", FXD_E_MAP_SECTION_TABLE},
    {"FXD_E_MAP_SECTION_BOUNDS", FXD_E_MAP_SECTION_BOUNDS},
    {"FXD_E_MAP_SECTION_UNKNOWN", FXD_E_MAP_SECTION_UNKNOWN},
    {"FXD_E_MAP_SECTION_PARAM", FXD_E_MAP_SECTION_PARAM},
    {"FXD_E_MAP_SECTION_DUP", FXD_E_MAP_SECTION_DUP}, {"FXD_E_MAP_NO_LUMA", FXD_E_MAP_NO_LUMA},
    {"FXD_E_MAP_CHROMA", FXD_E_MAP_CHROMA}, {"FXD_E_MAP_BOUNDS", FXD_E_MAP_BOUNDS},
    {"FXD_E_MAP_WEIGHTS", FXD_E_MAP_WEIGHTS}, {"FXD_E_MAP_ENTRY", FXD_E_MAP_ENTRY},
    {"FXD_E_MAP_TEXT", FXD_E_MAP_TEXT}, {"FXD_E_MAP_MESH_STEP", FXD_E_MAP_MESH_STEP},
    {"FXD_E_MAP_MESH_GRID", FXD_E_MAP_MESH_GRID}, {"FXD_E_MAP_MESH_VERTEX", FXD_E_MAP_MESH_VERTEX},
    {"FXD_E_MAP_SPAN_RANGE", FXD_E_MAP_SPAN_RANGE}, {"FXD_E_MAP_SPAN_ORDER", FXD_E_MAP_SPAN_ORDER},
    {"FXD_E_MAP_SPAN_INDEX", FXD_E_MAP_SPAN_INDEX}, {"FXD_E_MAP_MESH_SPANS", FXD_E_MAP_MESH_SPANS},
    {"FXD_E_MAP_TILES_PARAM", FXD_E_MAP_TILES_PARAM},
    {"FXD_E_MAP_TILES_RECT", FXD_E_MAP_TILES_RECT},
    {"FXD_E_MAP_TILES_COVER", FXD_E_MAP_TILES_COVER},
    {"FXD_E_MAP_CHROMA_PLANE", FXD_E_MAP_CHROMA_PLANE},
};

#define MAX_STEPS 100

static char *read_mapfile_md(void)
{
    static const char *const pre[] = {"", "../", "../../", "../../../"};
    size_t i;
    for (i = 0; i < sizeof pre / sizeof pre[0]; i++) {
        char path[256];
        FILE *fp;
        char *t;
        long n;
        snprintf(path, sizeof path, "%sdocs/mapfile.md", pre[i]);
        fp = fopen(path, "rb");
        if (fp == NULL)
            continue;
        fseek(fp, 0, SEEK_END);
        n = ftell(fp);
        fseek(fp, 0, SEEK_SET);
        t = malloc((size_t)n + 1u);
        assert_non_null(t);
        assert_int_equal(fread(t, 1, (size_t)n, fp), (size_t)n);
        t[n] = '\0';
        fclose(fp);
        return t;
    }
    return NULL;
}

/* The status a step's text names: exactly one (1 for none). */
static int step_status(unsigned num, const char *s, const char *end)
{
    const char *name;
    int code = 1;
    while ((name = strstr(s, "FXD_E_")) != NULL && name < end) {
        size_t k, len = strspn(name, "ABCDEFGHIJKLMNOPQRSTUVWXYZ_0123456789");
        int found = 0;
        for (k = 0; k < sizeof k_names / sizeof k_names[0]; k++) {
            if (strlen(k_names[k].name) != len || strncmp(k_names[k].name, name, len) != 0)
                continue;
            if (code != 1 && code != k_names[k].code)
                fail_msg("docs/mapfile.md, Validation: step %u names two statuses", num);
            code = k_names[k].code;
            found = 1;
        }
        if (!found)
            fail_msg("docs/mapfile.md, Validation: step %u names an unknown status %.*s", num,
                     (int)len, name);
        s = name + len;
    }
    if (code == 1)
        fail_msg("docs/mapfile.md, Validation: step %u names no status", num);
    return code;
}

/* The steps of the Validation section: status[n] of step n = 1 ... *count.
 * A step is a line "N. ..." and the lines after it that are empty or
 * indented, up to the next line that starts in column 0. */
static void parse_steps(const char *doc, int *status, unsigned *count)
{
    const char *p = strstr(doc, "\n## Validation\n"), *end, *step = NULL;
    unsigned n = 0;
    assert_non_null(p);
    p += strlen("\n## Validation\n");
    end = strstr(p, "\n## ");
    if (end == NULL)
        end = p + strlen(p);
    for (; p < end; p = strchr(p, '\n') + 1) {
        const char *q = p;
        unsigned num = 0;
        if (*p == ' ' || *p == '\n')
            continue; /* inside a step, or between paragraphs */
        if (step != NULL) {
            status[n] = step_status(n, step, p);
            step = NULL;
        }
        while (*q >= '0' && *q <= '9')
            num = num * 10u + (unsigned)(*q++ - '0');
        if (q == p || q[0] != '.' || q[1] != ' ')
            continue; /* a paragraph between the steps */
        if (num != n + 1u)
            fail_msg("docs/mapfile.md, Validation: step %u follows step %u", num, n);
        assert_true(num < MAX_STEPS);
        n = num;
        step = p;
    }
    if (step != NULL)
        status[n] = step_status(n, step, end);
    *count = n;
}

static void run_case(const vcase *c, const int *status, int want)
{
    int st = run_edits(c->fx, c->a, c->b);
    if (st != want)
        fail_msg("step %u (%s%s): got %s (%d), want %s (%d)", c->step, c->what,
                 c->later ? ", with a violation of a later step" : "", fxd_status_str(st), st,
                 fxd_status_str(want), want);
    if (c->later != 0u) {
        st = run_edits(c->fx, c->b, NULL);
        if (st != status[c->later])
            fail_msg("step %u (%s): the violation of step %u alone gives %s, not its %s", c->step,
                     c->what, c->later, fxd_status_str(st), fxd_status_str(status[c->later]));
    }
}

static void test_doc_steps(void **state)
{
    char *doc = read_mapfile_md();
    int status[MAX_STEPS];
    unsigned n = 0, i, s;
    (void)state;
    if (doc == NULL) {
        print_message("test_doc_steps: docs/mapfile.md not found from the working directory\n");
        skip();
    }
    memset(status, 0, sizeof status);
    parse_steps(doc, status, &n);
    free(doc);
    assert_true(n >= 40u);
    for (i = 0; i < N_CASES; i++) {
        const vcase *c = &k_cases[i];
        if (c->step == 0u || c->step > n || c->later > n)
            fail_msg("case '%s' names step %u (later %u); docs/mapfile.md has %u", c->what,
                     c->step, c->later, n);
        if (c->later != 0u && (c->later <= c->step || status[c->later] == status[c->step]))
            fail_msg("case '%s': step %u is not a later step with another status than %u",
                     c->what, c->later, c->step);
        /* a case alone, then with its later violation */
        {
            vcase alone = *c;
            alone.later = 0;
            alone.b = NULL;
            run_case(&alone, status, status[c->step]);
        }
        if (c->later != 0u)
            run_case(c, status, status[c->step]);
    }
    for (s = 1; s <= n; s++) {
        int single = 0, order = 0;
        for (i = 0; i < N_CASES; i++) {
            single += k_cases[i].step == s;
            order += k_cases[i].step == s && k_cases[i].later != 0u;
        }
        if (!single)
            fail_msg("step %u of docs/mapfile.md has no case in tests/test_mapvalid.c", s);
        if (!order && s < n)
            fail_msg("step %u of docs/mapfile.md has no case with a later step", s);
    }
    for (i = 0; i < sizeof k_loop_cases / sizeof k_loop_cases[0]; i++) {
        const vcase *c = &k_loop_cases[i];
        int st = run_edits(c->fx, c->a, c->b);
        assert_true(c->step <= n && c->later <= n);
        if (st != status[c->step])
            fail_msg("%s: got %s, want step %u's %s (the earlier entry decides)", c->what,
                     fxd_status_str(st), c->step, fxd_status_str(status[c->step]));
    }
}

/* Every fixture is valid as written. */
static void test_fixtures_valid(void **state)
{
    unsigned k;
    (void)state;
    for (k = 0; k < N_FX; k++) {
        fxd_map m;
        assert_int_equal(fxd_map_open(&m, g_fx[k].b, g_fx[k].len), FXD_OK);
        assert_non_null(m.text);
    }
    assert_int_equal(run_edits(FX_MESH, NULL, NULL), FXD_OK);
    {
        fxd_map m;
        assert_int_equal(fxd_map_open(&m, g_fx[FX_MESH].b, g_fx[FX_MESH].len), FXD_OK);
        assert_int_equal(m.full.span_list_len, 5); /* rows 1 and 3 */
        assert_non_null(m.full.tiles);
        assert_non_null(m.chroma.tiles);
    }
}

static int setup(void **state)
{
    (void)state;
    g_fx[FX_COORD] = with_tiles(make_dense(FXD_EFMT_COORD_U16, FXD_SITING_CENTER));
    g_fx[FX_WEIGHTS] = with_tiles(make_dense(FXD_EFMT_WEIGHTS_U16, FXD_SITING_CENTER));
    g_fx[FX_MESH] = with_tiles(make_mesh());
    g_fx[FX_422] = make_dense(FXD_EFMT_COORD_U16, FXD_SITING_422);
    return 0;
}

static int teardown(void **state)
{
    unsigned k;
    (void)state;
    for (k = 0; k < N_FX; k++)
        free(g_fx[k].b);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fixtures_valid),
        cmocka_unit_test(test_doc_steps),
    };
    return cmocka_run_group_tests_name("mapvalid", tests, setup, teardown);
}
