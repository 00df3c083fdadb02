/*
 * test_badinput.c - the bad-input matrix of docs/errors.md, one test per row.
 *
 * Each test_st_* function provokes one library status code through the
 * public API and asserts the exact code and its documented text
 * (fxd_status_str). Each test_exit_* function provokes one tool exit code
 * (fxd-map, fxd-apply, fxd-bench, fxd-cam, fxd-calib, run from $FXD_BIN as
 * test_tools does) and asserts the code and the documented message on
 * stderr. test_docs_rows checks that docs/errors.md lists every row with
 * the same text and names its test here.
 *
 * Maps are tampered with and their CRCs recomputed (tu_map_fix_crc), so
 * only the semantic check under test stands in the way. The fixtures are
 * small valid maps of every kind: dense COORD u16 and u24, WEIGHTS, and
 * MESH with SPANS, all with a 4:2:0 chroma plane, and a COORD map without
 * one. Every truncated or tampered copy lives in its own allocation of
 * exactly its length, so a read past it is an ASan error.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include "fxdewarp/image.h"
#include "fxdewarp/io.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/mesh.h"
#include "fxdewarp/model.h"
#include "fxdewarp/plan.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"

#include "common/run.h"
#include "common/testutil.h"

#if defined(__SANITIZE_ADDRESS__)
/* test_st_nomem asks malloc for more than the address space holds: under
 * ASan that must return NULL as glibc does, not abort the suite. */
const char *__asan_default_options(void);
const char *__asan_default_options(void)
{
    return "allocator_may_return_null=1";
}
#define BI_ASAN 1
#else
#define BI_ASAN 0
#endif

#ifndef FXD_V4L2_PLUGIN_DIR
#define FXD_V4L2_PLUGIN_DIR ""
#endif

/* ---- The documented texts (docs/errors.md, "message" column) ------------- */

typedef struct doc_row {
    int code;
    const char *name;
    const char *msg;
    const char *test;
} doc_row;

static const doc_row k_rows[] = {
    { FXD_OK, "FXD_OK", "ok", "test_st_ok" },
    { FXD_E_ARG, "FXD_E_ARG", "invalid argument", "test_st_arg" },
    { FXD_E_SIZE, "FXD_E_SIZE", "image size does not match the map", "test_st_size" },
    { FXD_E_FORMAT, "FXD_E_FORMAT", "pixel format not served by this map", "test_st_format" },
    { FXD_E_ALIGN, "FXD_E_ALIGN", "map buffer misaligned", "test_st_align" },
    { FXD_E_STRIDE, "FXD_E_STRIDE", "stride smaller than a row", "test_st_stride" },
    { FXD_E_OVERFLOW, "FXD_E_OVERFLOW", "size computation overflows", "test_st_overflow" },
    { FXD_E_MAP_TRUNCATED, "FXD_E_MAP_TRUNCATED", "map truncated", "test_st_map_truncated" },
    { FXD_E_MAP_MAGIC, "FXD_E_MAP_MAGIC", "not a map file (bad magic)", "test_st_map_magic" },
    { FXD_E_MAP_VERSION, "FXD_E_MAP_VERSION", "map version not supported", "test_st_map_version" },
    { FXD_E_MAP_HEADER, "FXD_E_MAP_HEADER", "map header field invalid", "test_st_map_header" },
    { FXD_E_MAP_HEADER_CRC, "FXD_E_MAP_HEADER_CRC", "map header checksum mismatch",
      "test_st_map_header_crc" },
    { FXD_E_MAP_CRC, "FXD_E_MAP_CRC", "map payload checksum mismatch", "test_st_map_crc" },
    { FXD_E_MAP_DIMS, "FXD_E_MAP_DIMS", "map dimensions out of range", "test_st_map_dims" },
    { FXD_E_MAP_SECTION_TABLE, "FXD_E_MAP_SECTION_TABLE", "map section table out of range",
      "test_st_map_section_table" },
    { FXD_E_MAP_SECTION_BOUNDS, "FXD_E_MAP_SECTION_BOUNDS",
      "map section outside the file, misaligned or overlapping", "test_st_map_section_bounds" },
    { FXD_E_MAP_SECTION_UNKNOWN, "FXD_E_MAP_SECTION_UNKNOWN",
      "map has an unknown critical section", "test_st_map_section_unknown" },
    { FXD_E_MAP_SECTION_PARAM, "FXD_E_MAP_SECTION_PARAM", "map section parameters invalid",
      "test_st_map_section_param" },
    { FXD_E_MAP_SECTION_DUP, "FXD_E_MAP_SECTION_DUP", "map has two sections for one plane",
      "test_st_map_section_dup" },
    { FXD_E_MAP_NO_LUMA, "FXD_E_MAP_NO_LUMA", "map has no full-resolution plane",
      "test_st_map_no_luma" },
    { FXD_E_MAP_CHROMA, "FXD_E_MAP_CHROMA", "map chroma siting and chroma section disagree",
      "test_st_map_chroma" },
    { FXD_E_MAP_BOUNDS, "FXD_E_MAP_BOUNDS", "map entry reads outside the source",
      "test_st_map_bounds" },
    { FXD_E_MAP_WEIGHTS, "FXD_E_MAP_WEIGHTS", "map weights do not sum to 2^n",
      "test_st_map_weights" },
    { FXD_E_MAP_ENTRY, "FXD_E_MAP_ENTRY", "map entry has a malformed invalid marker",
      "test_st_map_entry" },
    { FXD_E_MAP_TEXT, "FXD_E_MAP_TEXT", "map provenance text malformed", "test_st_map_text" },
    { FXD_E_MAP_MESH_STEP, "FXD_E_MAP_MESH_STEP", "map mesh grid step out of range",
      "test_st_map_mesh_step" },
    { FXD_E_MAP_MESH_GRID, "FXD_E_MAP_MESH_GRID", "map mesh grid does not cover the plane",
      "test_st_map_mesh_grid" },
    { FXD_E_MAP_MESH_VERTEX, "FXD_E_MAP_MESH_VERTEX", "map mesh vertex out of range",
      "test_st_map_mesh_vertex" },
    { FXD_E_MAP_SPAN_RANGE, "FXD_E_MAP_SPAN_RANGE", "map span empty or outside its row",
      "test_st_map_span_range" },
    { FXD_E_MAP_SPAN_ORDER, "FXD_E_MAP_SPAN_ORDER", "map spans of a row unsorted or overlapping",
      "test_st_map_span_order" },
    { FXD_E_MAP_SPAN_INDEX, "FXD_E_MAP_SPAN_INDEX", "map span list offsets inconsistent",
      "test_st_map_span_index" },
    { FXD_E_MAP_MESH_SPANS, "FXD_E_MAP_MESH_SPANS", "map mesh and spans sections do not pair up",
      "test_st_map_mesh_spans" },
    { FXD_E_NOMEM, "FXD_E_NOMEM", "out of memory", "test_st_nomem" },
    { FXD_E_IO, "FXD_E_IO", "I/O error", "test_st_io" },
    { FXD_E_PARSE, "FXD_E_PARSE", "malformed input", "test_st_parse" },
    { FXD_E_EOF, "FXD_E_EOF", "end of stream", "test_st_eof" },
    { FXD_E_TRUNCATED, "FXD_E_TRUNCATED", "input truncated", "test_st_truncated" },
    { FXD_E_UNSUPPORTED, "FXD_E_UNSUPPORTED", "feature not supported", "test_st_unsupported" },
    { FXD_E_MODEL, "FXD_E_MODEL", "lens or view parameter out of range", "test_st_model" },
    { FXD_E_SITING, "FXD_E_SITING", "chroma siting differs from the map's", "test_st_siting" },
    { FXD_E_WINDOW, "FXD_E_WINDOW", "source window lacks rows the band reads", "test_st_window" },
};

#define N_ROWS (sizeof k_rows / sizeof k_rows[0])

static const doc_row *row_of(int code)
{
    size_t i;
    for (i = 0; i < N_ROWS; i++)
        if (k_rows[i].code == code)
            return &k_rows[i];
    return NULL;
}

/* The status is exactly `want` and its text the documented one. `what`
 * names the case in the failure message. */
static void expect_st_at(int got, int want, const char *what, const char *file, int line)
{
    const doc_row *r = row_of(want);
    if (got != want) {
        print_error("%s:%d: %s: got %s (%d), want %s (%d)\n", file, line, what,
                    fxd_status_str(got), got, fxd_status_str(want), want);
        fail();
    }
    assert_non_null(r);
    assert_string_equal(fxd_status_str(got), r->msg);
}
#define EXPECT_ST(got, want, what) expect_st_at((got), (want), (what), __FILE__, __LINE__)

/* ---- Fixture maps ---------------------------------------------------------- */

/* A smooth coordinate function: a shrink with an offset; the top-left
 * output pixel has no source (an invalid marker in every dense map). */
static int coord_fn(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx;
    if (u < 0.5 && v < 0.5)
        return 0;
    *sx = 0.75 * u + 0.6;
    *sy = 0.8 * v + 0.3;
    return 1;
}

enum { FX_U16, FX_U24, FX_WEIGHTS, FX_MESH, FX_GRAY, FX_COUNT };
static const char *const k_fx_name[FX_COUNT] = { "coord u16 + chroma", "coord u24 + chroma",
                                                 "weights + chroma", "mesh + chroma",
                                                 "coord u16, no chroma" };

typedef struct mapbuf {
    uint8_t *b;
    size_t len;
} mapbuf;

static mapbuf g_fx[FX_COUNT];

/* Dense fixtures: 6x4 output from an 8x6 source. */
#define D_OW 6u
#define D_OH 4u
#define D_SW 8u
#define D_SH 6u
/* Mesh fixture: 12x6 output from a 20x10 source, F = 5, s = 2. */
#define M_OW 12u
#define M_OH 6u
#define M_SW 20u
#define M_SH 10u
#define M_F 5u

static mapbuf make_dense(fxd_map_kind kind, unsigned F, unsigned efmt, fxd_chroma_siting siting)
{
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *buf = NULL;
    mapbuf m;
    o.kind = kind;
    o.frac_bits = F;
    o.entry_format = efmt;
    o.siting = siting;
    o.text = "tool: test_badinput\n";
    assert_int_equal(fxd_mapgen_build(D_OW, D_OH, D_SW, D_SH, coord_fn, NULL, &o, &buf, &m.len),
                     FXD_OK);
    m.b = tu_aligned_copy(buf, m.len);
    free(buf);
    return m;
}

/* Mesh fixture: plane 0 with s24 vertices (so the vertex range check can
 * be reached), rows of 2 and 3 spans (a span list of 5 entries), a row of
 * one span and an empty row; plane 1 with s16 vertices, every pixel valid. */
static mapbuf make_mesh(void)
{
    int32_t v0[4 * 3 * 2], v1[3 * 2 * 2];
    static const uint32_t cnt[M_OH] = { 2, 3, 1, 1, 1, 0 };
    static const uint32_t spans[] = { 0, 3, 5, 12, 0, 2, 4, 6, 8, 12, 0, 12, 1, 11, 2, 10 };
    fxd_mesh_plane_desc d0, d1;
    uint32_t i, j;
    uint8_t *buf = NULL;
    mapbuf m;
    for (j = 0; j < 3; j++)
        for (i = 0; i < 4; i++) {
            v0[2 * (j * 4 + i)] = (int32_t)(((4 * i) * 3 + 1) << M_F) / 2;      /* 1.5 x + 0.5 */
            v0[2 * (j * 4 + i) + 1] = (int32_t)(((4 * j) * 7 + 2) << M_F) / 5;  /* 1.4 y + 0.4 */
        }
    for (j = 0; j < 2; j++)
        for (i = 0; i < 3; i++) {
            v1[2 * (j * 3 + i)] = (int32_t)((4 * i * 3 + 1) << M_F) / 2;
            v1[2 * (j * 3 + i) + 1] = (int32_t)((4 * j * 7 + 2) << M_F) / 5;
        }
    d0.step = 2;
    d0.vertex_format = FXD_EFMT_VERTEX_S24;
    d0.vertices = v0;
    d0.span_count = cnt;
    d0.spans = spans;
    d1.step = 2;
    d1.vertex_format = FXD_EFMT_VERTEX_S16;
    d1.vertices = v1;
    d1.span_count = NULL;
    d1.spans = NULL;
    assert_int_equal(fxd_mesh_write(M_OW, M_OH, M_SW, M_SH, M_F, FXD_SITING_CENTER, &d0, &d1,
                                    "tool: test_badinput\n", &buf, &m.len),
                     FXD_OK);
    m.b = tu_aligned_copy(buf, m.len);
    free(buf);
    return m;
}

static int open_st(const uint8_t *b, size_t len)
{
    fxd_map m;
    return fxd_map_open(&m, b, len);
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint32_t get16(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8;
}

static void put24(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
}

#define SECT(i) (FXD_MAP_HEADER_SIZE + (uint32_t)(i) * FXD_MAP_SECTION_ENTRY_SIZE)

/* Descriptor field of section i of fixture f. */
static uint32_t sect32(int f, unsigned i, unsigned field)
{
    return get32(g_fx[f].b + SECT(i) + field);
}

/* Index of the section of `type` and `plane` in fixture f. */
static unsigned find_sect(int f, uint32_t type, uint32_t plane)
{
    uint32_t n = get32(g_fx[f].b + FXD_MAP_OFF_NSECT), i;
    for (i = 0; i < n; i++)
        if (sect32(f, i, FXD_MAP_SOFF_TYPE) == type &&
            (type == FXD_SECT_TEXT || get16(g_fx[f].b + SECT(i) + FXD_MAP_SOFF_PLANE) == plane))
            return i;
    fail_msg("fixture %s has no section of type %u plane %u", k_fx_name[f], (unsigned)type,
             (unsigned)plane);
    return 0;
}

/* Offset of the data of section (type, plane) of fixture f. */
static uint32_t data_off(int f, uint32_t type, uint32_t plane)
{
    return sect32(f, find_sect(f, type, plane), FXD_MAP_SOFF_OFFSET);
}

/* One edit of a copy of fixture f: `bytes` (1, 2, 3 or 4) little-endian
 * bytes of `value` at `off`. */
typedef struct edit {
    const char *what;
    int fx;
    uint32_t off;
    unsigned bytes;
    uint32_t value;
    int fix_crc;
    int expect;
} edit;

static void put_n(uint8_t *p, unsigned bytes, uint32_t v)
{
    switch (bytes) {
    case 1: p[0] = (uint8_t)v; break;
    case 2: tu_put16(p, v); break;
    case 3: put24(p, v); break;
    default: tu_put32(p, v); break;
    }
}

static void run_edits(const edit *e, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        const mapbuf *m = &g_fx[e[i].fx];
        uint8_t *b = tu_aligned_copy(m->b, m->len);
        char what[160];
        assert_true(e[i].off + e[i].bytes <= m->len);
        put_n(b + e[i].off, e[i].bytes, e[i].value);
        if (e[i].fix_crc)
            tu_map_fix_crc(b, m->len);
        snprintf(what, sizeof what, "%s (%s)", e[i].what, k_fx_name[e[i].fx]);
        EXPECT_ST(open_st(b, m->len), e[i].expect, what);
        free(b);
    }
}

#define RUN_EDITS(arr) run_edits((arr), sizeof(arr) / sizeof((arr)[0]))

/* ---- Images ------------------------------------------------------------------ */

static void open_fx(int f, fxd_map *m)
{
    assert_int_equal(fxd_map_open(m, g_fx[f].b, g_fx[f].len), FXD_OK);
}

/* ======================================================================== */
/* Library status codes: one test per row                                   */
/* ======================================================================== */

static void test_st_ok(void **state)
{
    int f;
    (void)state;
    for (f = 0; f < FX_COUNT; f++) {
        fxd_map m;
        tu_image src, dst;
        fxd_const_image cs;
        fxd_pixfmt fmt = f == FX_GRAY ? FXD_PIX_GRAY8 : FXD_PIX_I420;
        tu_rng r;
        EXPECT_ST(fxd_map_open(&m, g_fx[f].b, g_fx[f].len), FXD_OK, k_fx_name[f]);
        /* A buffer longer than the file (a flash partition) is fine too. */
        {
            uint8_t *big = calloc(1, g_fx[f].len + 48), *al;
            assert_non_null(big);
            memcpy(big, g_fx[f].b, g_fx[f].len);
            al = tu_aligned_copy(big, g_fx[f].len + 48);
            EXPECT_ST(open_st(al, g_fx[f].len + 48), FXD_OK, "longer buffer");
            free(al);
            free(big);
        }
        tu_rng_seed(&r, (uint64_t)f + 1u);
        tu_image_alloc(&src, fmt, m.src_width, m.src_height, 3);
        tu_image_randomize(&src, &r);
        tu_image_alloc(&dst, fmt, m.out_width, m.out_height, 5);
        cs = fxd_image_const(&src.img);
        EXPECT_ST(fxd_remap_frame(&m, &cs, &dst.img, NULL), FXD_OK, "remap");
        assert_true(tu_image_guards_ok(&dst));
        tu_image_free(&src);
        tu_image_free(&dst);
    }
}

static void test_st_arg(void **state)
{
    fxd_map m;
    tu_image src, dst;
    fxd_const_image cs;
    fxd_map_section sec;
    fxd_host_image hi;
    fxd_y4m_reader yr;
    uint8_t fill[4] = { 0, 0, 0, 0 };
    (void)state;
    EXPECT_ST(fxd_map_open(NULL, g_fx[FX_U16].b, g_fx[FX_U16].len), FXD_E_ARG, "NULL handle");
    EXPECT_ST(fxd_map_open(&m, NULL, 100), FXD_E_ARG, "NULL buffer");
    open_fx(FX_GRAY, &m);
    tu_image_alloc(&src, FXD_PIX_GRAY8, m.src_width, m.src_height, 0);
    tu_image_alloc(&dst, FXD_PIX_GRAY8, m.out_width, m.out_height, 0);
    cs = fxd_image_const(&src.img);
    EXPECT_ST(fxd_remap(&m, &cs, &dst.img, NULL, 2, 2), FXD_E_ARG, "empty band");
    EXPECT_ST(fxd_remap(&m, &cs, &dst.img, NULL, 3, 1), FXD_E_ARG, "reversed band");
    EXPECT_ST(fxd_remap(&m, &cs, &dst.img, NULL, 0, D_OH + 1), FXD_E_ARG, "band too long");
    EXPECT_ST(fxd_remap(NULL, &cs, &dst.img, NULL, 0, 1), FXD_E_ARG, "NULL map");
    EXPECT_ST(fxd_remap(&m, NULL, &dst.img, NULL, 0, 1), FXD_E_ARG, "NULL source");
    EXPECT_ST(fxd_remap_plane_u8(&m.full, 1, src.img.data[0], src.img.stride[0],
                                 dst.img.data[0], dst.img.stride[0], NULL, 0, 1),
              FXD_E_ARG, "plane call without fill");
    EXPECT_ST(fxd_remap_plane_u8(&m.full, 0, src.img.data[0], src.img.stride[0],
                                 dst.img.data[0], dst.img.stride[0], fill, 0, 1),
              FXD_E_ARG, "0 channels");
    EXPECT_ST(fxd_remap_plane_u8(&m.full, 5, src.img.data[0], src.img.stride[0],
                                 dst.img.data[0], dst.img.stride[0], fill, 0, 1),
              FXD_E_ARG, "5 channels");
    EXPECT_ST(fxd_map_section_get(&m, m.section_count, &sec), FXD_E_ARG, "section index");
    EXPECT_ST(fxd_pnm_decode(NULL, 4, &hi), FXD_E_ARG, "NULL PNM buffer");
    EXPECT_ST(fxd_y4m_reader_open(&yr, NULL), FXD_E_ARG, "NULL stream");
    EXPECT_ST(fxd_remap_set_kernel((fxd_kernel)99), FXD_E_ARG, "unknown kernel");
    tu_image_free(&src);
    tu_image_free(&dst);
}

static void test_st_size(void **state)
{
    fxd_map m;
    tu_image src, dst, bad;
    fxd_const_image cs;
    uint8_t *buf = NULL;
    size_t len = 0;
    tr_env env;
    FILE *fp;
    (void)state;
    open_fx(FX_U16, &m);
    tu_image_alloc(&src, FXD_PIX_I420, m.src_width, m.src_height, 0);
    tu_image_alloc(&dst, FXD_PIX_I420, m.out_width, m.out_height, 0);
    /* A source one pixel too wide, an output one row short. */
    tu_image_alloc(&bad, FXD_PIX_I420, m.src_width + 1, m.src_height, 0);
    cs = fxd_image_const(&bad.img);
    EXPECT_ST(fxd_remap_frame(&m, &cs, &dst.img, NULL), FXD_E_SIZE, "source too wide");
    tu_image_free(&bad);
    tu_image_alloc(&bad, FXD_PIX_I420, m.out_width, m.out_height - 1, 0);
    cs = fxd_image_const(&src.img);
    EXPECT_ST(fxd_remap(&m, &cs, &bad.img, NULL, 0, 1), FXD_E_SIZE, "output short");
    tu_image_free(&bad);
    /* A file larger than the caller's limit. */
    assert_int_equal(tr_env_setup(&env, "fxd_badinput_size"), 0);
    fp = fopen(tr_path(env.dir, "f.bin"), "wb");
    assert_non_null(fp);
    assert_int_equal(fwrite("0123456789", 1, 10, fp), 10);
    assert_int_equal(fclose(fp), 0);
    EXPECT_ST(fxd_file_read(tr_path(env.dir, "f.bin"), 9, &buf, &len), FXD_E_SIZE,
              "file above max_len");
    assert_null(buf);
    EXPECT_ST(fxd_file_read(tr_path(env.dir, "f.bin"), 10, &buf, &len), FXD_OK, "at max_len");
    assert_int_equal(len, 10);
    free(buf);
    tr_env_teardown(&env);
    tu_image_free(&src);
    tu_image_free(&dst);
}

static void test_st_format(void **state)
{
    fxd_map m;
    tu_image a, b;
    fxd_const_image cs;
    fxd_image wrap;
    uint8_t px[16], *out = NULL;
    size_t out_len = 0;
    (void)state;
    open_fx(FX_U16, &m);
    tu_image_alloc(&a, FXD_PIX_GRAY8, m.src_width, m.src_height, 0);
    tu_image_alloc(&b, FXD_PIX_RGB24, m.out_width, m.out_height, 0);
    cs = fxd_image_const(&a.img);
    EXPECT_ST(fxd_remap_frame(&m, &cs, &b.img, NULL), FXD_E_FORMAT, "formats differ");
    tu_image_free(&a);
    tu_image_free(&b);
    /* 4:2:0 through a map without a chroma plane. */
    open_fx(FX_GRAY, &m);
    tu_image_alloc(&a, FXD_PIX_NV12, m.src_width, m.src_height, 0);
    tu_image_alloc(&b, FXD_PIX_NV12, m.out_width, m.out_height, 0);
    cs = fxd_image_const(&a.img);
    EXPECT_ST(fxd_remap_frame(&m, &cs, &b.img, NULL), FXD_E_FORMAT, "NV12, no chroma plane");
    cs.fmt = FXD_PIX_NONE;
    b.img.fmt = FXD_PIX_NONE;
    EXPECT_ST(fxd_remap_frame(&m, &cs, &b.img, NULL), FXD_E_FORMAT, "unknown format");
    tu_image_free(&a);
    tu_image_free(&b);
    EXPECT_ST(fxd_image_wrap_packed(&wrap, (fxd_pixfmt)42, 2, 2, px), FXD_E_FORMAT,
              "wrap an unknown format");
    assert_int_equal(fxd_image_wrap_packed(&wrap, FXD_PIX_RGBA, 2, 2, px), FXD_OK);
    EXPECT_ST(fxd_pnm_encode(&wrap, &out, &out_len), FXD_E_FORMAT, "RGBA to PNM");
    assert_null(out);
}

static void test_st_align(void **state)
{
    size_t off;
    (void)state;
    for (off = 1; off < FXD_MAP_ALIGN; off++) {
        void *p = NULL;
        uint8_t *raw;
        assert_int_equal(posix_memalign(&p, 64, g_fx[FX_U16].len + FXD_MAP_ALIGN), 0);
        raw = p;
        memcpy(raw + off, g_fx[FX_U16].b, g_fx[FX_U16].len);
        EXPECT_ST(open_st(raw + off, g_fx[FX_U16].len), FXD_E_ALIGN, "misaligned buffer");
        free(raw);
    }
}

static void test_st_stride(void **state)
{
    fxd_map m;
    tu_image src, dst;
    fxd_const_image cs;
    fxd_image d2;
    (void)state;
    open_fx(FX_U16, &m);
    tu_image_alloc(&src, FXD_PIX_NV12, m.src_width, m.src_height, 0);
    tu_image_alloc(&dst, FXD_PIX_NV12, m.out_width, m.out_height, 0);
    cs = fxd_image_const(&src.img);
    d2 = dst.img;
    d2.stride[0] = m.out_width - 1;
    EXPECT_ST(fxd_remap_frame(&m, &cs, &d2, NULL), FXD_E_STRIDE, "output luma stride");
    d2 = dst.img;
    d2.stride[1] = 2u * ((m.out_width + 1) / 2) - 1;
    EXPECT_ST(fxd_remap_frame(&m, &cs, &d2, NULL), FXD_E_STRIDE, "output UV stride");
    cs.stride[0] = m.src_width - 1;
    EXPECT_ST(fxd_remap_frame(&m, &cs, &dst.img, NULL), FXD_E_STRIDE, "source stride");
    EXPECT_ST(fxd_remap_plane_u8(&m.full, 3, src.img.data[0], 3u * m.src_width - 1,
                                 dst.img.data[0], 3u * m.out_width,
                                 (const uint8_t *)"\0\0\0", 0, 1),
              FXD_E_STRIDE, "plane call source stride");
    tu_image_free(&src);
    tu_image_free(&dst);
}

static void test_st_overflow(void **state)
{
    fxd_image wrap;
    fxd_host_image hi;
    uint8_t px[4];
    (void)state;
    EXPECT_ST(fxd_image_wrap_packed(&wrap, FXD_PIX_RGBA, 0xFFFFFFFFu, 0xFFFFFFFFu, px),
              FXD_E_OVERFLOW, "packed RGBA 2^32 x 2^32");
    assert_int_equal(fxd_image_packed_size(FXD_PIX_I420, 0xFFFFFFFFu, 0xFFFFFFFFu), 0);
    EXPECT_ST(fxd_host_image_alloc(&hi, FXD_PIX_RGBA, 0xFFFFFFFFu, 0xFFFFFFFFu), FXD_E_OVERFLOW,
              "host image 2^32 x 2^32 x 4");
    assert_null(hi.data);
}

/* Every length of every fixture below its file size. */
static void test_st_map_truncated(void **state)
{
    int f;
    (void)state;
    for (f = 0; f < FX_COUNT; f++) {
        size_t len;
        for (len = 0; len < g_fx[f].len; len++) {
            uint8_t *b = tu_aligned_copy(g_fx[f].b, len);
            char what[96];
            snprintf(what, sizeof what, "%s cut to %zu of %zu bytes", k_fx_name[f], len,
                     g_fx[f].len);
            EXPECT_ST(open_st(b, len), FXD_E_MAP_TRUNCATED, what);
            free(b);
        }
    }
    {
        const edit e[] = {
            { "file size one beyond the buffer", FX_MESH, FXD_MAP_OFF_FSIZE, 4,
              (uint32_t)g_fx[FX_MESH].len + 16u, 1, FXD_E_MAP_TRUNCATED },
            { "file size 2^32 - 1", FX_U24, FXD_MAP_OFF_FSIZE, 4, 0xFFFFFFFFu, 1,
              FXD_E_MAP_TRUNCATED },
        };
        RUN_EDITS(e);
    }
}

static void test_st_map_magic(void **state)
{
    unsigned i;
    uint8_t text[128];
    (void)state;
    for (i = 0; i < FXD_MAP_MAGIC_LEN; i++) {
        edit e = { "magic byte", FX_U24, i, 1, 0, 1, FXD_E_MAP_MAGIC };
        e.value = (uint32_t)g_fx[FX_U24].b[i] ^ (i == 0 ? 0x80u : 0x20u); /* 7-bit, case */
        run_edits(&e, 1);
    }
    memset(text, 'x', sizeof text);
    memcpy(text, "P5\n4 4\n255\n", 11);
    {
        uint8_t *b = tu_aligned_copy(text, sizeof text);
        EXPECT_ST(open_st(b, sizeof text), FXD_E_MAP_MAGIC, "a PGM given as a map");
        free(b);
    }
}

static void test_st_map_version(void **state)
{
    const edit e[] = {
        { "major 0", FX_U16, FXD_MAP_OFF_VMAJOR, 2, 0, 1, FXD_E_MAP_VERSION },
        { "major 2", FX_MESH, FXD_MAP_OFF_VMAJOR, 2, 2, 1, FXD_E_MAP_VERSION },
        { "major 0xFFFF", FX_WEIGHTS, FXD_MAP_OFF_VMAJOR, 2, 0xFFFF, 1, FXD_E_MAP_VERSION },
        { "major 2, CRC not fixed (the version comes first)", FX_U24, FXD_MAP_OFF_VMAJOR, 2, 2,
          0, FXD_E_MAP_VERSION },
        { "minor 7 is accepted", FX_U24, FXD_MAP_OFF_VMINOR, 2, 7, 1, FXD_OK },
        { "minor 0xFFFF is accepted", FX_MESH, FXD_MAP_OFF_VMINOR, 2, 0xFFFF, 1, FXD_OK },
    };
    (void)state;
    RUN_EDITS(e);
}

/* Every header field set out of range, CRCs fixed. */
static void test_st_map_header(void **state)
{
    const edit e[] = {
        { "header size 0", FX_U16, FXD_MAP_OFF_HSIZE, 4, 0, 1, FXD_E_MAP_HEADER },
        { "header size 65", FX_U16, FXD_MAP_OFF_HSIZE, 4, 65, 1, FXD_E_MAP_HEADER },
        { "header size 2^32 - 1", FX_MESH, FXD_MAP_OFF_HSIZE, 4, 0xFFFFFFFFu, 1,
          FXD_E_MAP_HEADER },
        { "reserved byte 45", FX_U24, FXD_MAP_OFF_RESERVED0, 1, 1, 1, FXD_E_MAP_HEADER },
        { "reserved byte 46", FX_U24, FXD_MAP_OFF_RESERVED0 + 1, 1, 0x80, 1, FXD_E_MAP_HEADER },
        { "reserved byte 47", FX_U24, FXD_MAP_OFF_RESERVED0 + 2, 1, 0xFF, 1, FXD_E_MAP_HEADER },
        { "flags bit 0", FX_WEIGHTS, FXD_MAP_OFF_FLAGS, 4, 1, 1, FXD_E_MAP_HEADER },
        { "flags bit 31", FX_WEIGHTS, FXD_MAP_OFF_FLAGS, 4, 0x80000000u, 1, FXD_E_MAP_HEADER },
        { "reserved word", FX_MESH, FXD_MAP_OFF_RESERVED1, 4, 1, 1, FXD_E_MAP_HEADER },
        { "siting 4", FX_U16, FXD_MAP_OFF_SITING, 1, 4, 1, FXD_E_MAP_HEADER },
        { "siting 255", FX_GRAY, FXD_MAP_OFF_SITING, 1, 0xFF, 1, FXD_E_MAP_HEADER },
        { "file size 0", FX_U16, FXD_MAP_OFF_FSIZE, 4, 0, 1, FXD_E_MAP_HEADER },
        { "file size 63", FX_MESH, FXD_MAP_OFF_FSIZE, 4, 63, 1, FXD_E_MAP_HEADER },
    };
    (void)state;
    RUN_EDITS(e);
}

/* Every header byte after the magic and the major version changed without
 * the header CRC. */
static void test_st_map_header_crc(void **state)
{
    int f;
    (void)state;
    for (f = 0; f < FX_COUNT; f++) {
        uint32_t off;
        for (off = FXD_MAP_OFF_VMINOR; off < FXD_MAP_HEADER_SIZE; off++) {
            edit e = { "header byte flipped, CRC not fixed", 0, 0, 1, 0, 0,
                       FXD_E_MAP_HEADER_CRC };
            e.fx = f;
            e.off = off;
            e.value = g_fx[f].b[off] ^ 0x01u;
            run_edits(&e, 1);
        }
    }
}

/* Every payload byte changed without the payload CRC. */
static void test_st_map_crc(void **state)
{
    int f;
    (void)state;
    for (f = 0; f < FX_COUNT; f++) {
        size_t off;
        for (off = FXD_MAP_HEADER_SIZE; off < g_fx[f].len; off++) {
            uint8_t *b = tu_aligned_copy(g_fx[f].b, g_fx[f].len);
            b[off] ^= 0x10u;
            EXPECT_ST(open_st(b, g_fx[f].len), FXD_E_MAP_CRC, "payload byte flipped");
            free(b);
        }
    }
}

static void test_st_map_dims(void **state)
{
    const edit e[] = {
        { "out width 0", FX_U16, FXD_MAP_OFF_OUT_W, 4, 0, 1, FXD_E_MAP_DIMS },
        { "out height 0", FX_MESH, FXD_MAP_OFF_OUT_H, 4, 0, 1, FXD_E_MAP_DIMS },
        { "out width 16385", FX_U24, FXD_MAP_OFF_OUT_W, 4, FXD_MAX_DIM + 1u, 1, FXD_E_MAP_DIMS },
        { "out height 2^32 - 1", FX_WEIGHTS, FXD_MAP_OFF_OUT_H, 4, 0xFFFFFFFFu, 1,
          FXD_E_MAP_DIMS },
        { "src width 1", FX_U16, FXD_MAP_OFF_SRC_W, 4, 1, 1, FXD_E_MAP_DIMS },
        { "src height 0", FX_MESH, FXD_MAP_OFF_SRC_H, 4, 0, 1, FXD_E_MAP_DIMS },
        { "src width 16385", FX_GRAY, FXD_MAP_OFF_SRC_W, 4, FXD_MAX_DIM + 1u, 1, FXD_E_MAP_DIMS },
        { "src height 2^31", FX_U24, FXD_MAP_OFF_SRC_H, 4, 0x80000000u, 1, FXD_E_MAP_DIMS },
    };
    uint8_t *b;
    size_t len = g_fx[FX_U16].len;
    uint32_t e0 = data_off(FX_U16, FXD_SECT_COORD, 0), i;
    (void)state;
    RUN_EDITS(e);
    /* Sizes whose products overflow 32 bits (out 2^16 x 2^16, entries of
     * 4 bytes: 2^34) and 64 bits (2^32 x 2^32 x 6): refused by the range
     * check before any product is formed. */
    {
        b = tu_aligned_copy(g_fx[FX_U16].b, len);
        tu_put32(b + FXD_MAP_OFF_OUT_W, 0x10000u);
        tu_put32(b + FXD_MAP_OFF_OUT_H, 0x10000u);
        tu_put32(b + SECT(0) + FXD_MAP_SOFF_WIDTH, 0x10000u);
        tu_put32(b + SECT(0) + FXD_MAP_SOFF_HEIGHT, 0x10000u);
        tu_map_fix_crc(b, len);
        EXPECT_ST(open_st(b, len), FXD_E_MAP_DIMS, "out 65536 x 65536");
        free(b);
        b = tu_aligned_copy(g_fx[FX_U24].b, g_fx[FX_U24].len);
        tu_put32(b + FXD_MAP_OFF_OUT_W, 0xFFFFFFFFu);
        tu_put32(b + FXD_MAP_OFF_OUT_H, 0xFFFFFFFFu);
        tu_put32(b + FXD_MAP_OFF_SRC_W, 0xFFFFFFFFu);
        tu_put32(b + FXD_MAP_OFF_SRC_H, 0xFFFFFFFFu);
        tu_map_fix_crc(b, g_fx[FX_U24].len);
        EXPECT_ST(open_st(b, g_fx[FX_U24].len), FXD_E_MAP_DIMS, "every size 2^32 - 1");
        free(b);
    }
    /* A 2-pixel-wide source has a 1-pixel chroma plane: with every luma
     * entry invalid (so plane 0 passes), the chroma section is refused. */
    b = tu_aligned_copy(g_fx[FX_U16].b, len);
    for (i = 0; i < D_OW * D_OH; i++)
        tu_put32(b + e0 + 4u * i, 0xFFFFFFFFu);
    tu_put32(b + FXD_MAP_OFF_SRC_W, 2);
    tu_map_fix_crc(b, len);
    EXPECT_ST(open_st(b, len), FXD_E_MAP_DIMS, "chroma source plane 1 pixel wide");
    free(b);
}

static void test_st_map_section_table(void **state)
{
    const edit e[] = {
        { "no sections", FX_U16, FXD_MAP_OFF_NSECT, 4, 0, 1, FXD_E_MAP_SECTION_TABLE },
        { "65 sections", FX_U16, FXD_MAP_OFF_NSECT, 4, FXD_MAX_SECTIONS + 1u, 1,
          FXD_E_MAP_SECTION_TABLE },
        { "2^32 - 1 sections", FX_MESH, FXD_MAP_OFF_NSECT, 4, 0xFFFFFFFFu, 1,
          FXD_E_MAP_SECTION_TABLE },
        { "64 sections: the table runs past the file", FX_U24, FXD_MAP_OFF_NSECT, 4, 64, 1,
          FXD_E_MAP_SECTION_TABLE },
        { "table at 0", FX_U16, FXD_MAP_OFF_SECT_OFF, 4, 0, 1, FXD_E_MAP_SECTION_TABLE },
        { "table inside the header", FX_U16, FXD_MAP_OFF_SECT_OFF, 4, 60, 1,
          FXD_E_MAP_SECTION_TABLE },
        { "table misaligned", FX_WEIGHTS, FXD_MAP_OFF_SECT_OFF, 4, 66, 1,
          FXD_E_MAP_SECTION_TABLE },
        { "table past the file", FX_MESH, FXD_MAP_OFF_SECT_OFF, 4,
          (uint32_t)g_fx[FX_MESH].len, 1, FXD_E_MAP_SECTION_TABLE },
        { "table offset 2^32 - 4", FX_GRAY, FXD_MAP_OFF_SECT_OFF, 4, 0xFFFFFFFCu, 1,
          FXD_E_MAP_SECTION_TABLE },
    };
    (void)state;
    RUN_EDITS(e);
}

static void test_st_map_section_bounds(void **state)
{
    uint32_t off0 = sect32(FX_U24, 0, FXD_MAP_SOFF_OFFSET);
    uint32_t off1 = sect32(FX_U24, 1, FXD_MAP_SOFF_OFFSET);
    uint32_t nm = get32(g_fx[FX_MESH].b + FXD_MAP_OFF_NSECT);
    uint32_t last_off = sect32(FX_MESH, nm - 1, FXD_MAP_SOFF_OFFSET);
    const edit e[] = {
        { "section misaligned by 8", FX_U24, SECT(0) + FXD_MAP_SOFF_OFFSET, 4, off0 + 8u, 1,
          FXD_E_MAP_SECTION_BOUNDS },
        { "section misaligned by 1", FX_MESH, SECT(1) + FXD_MAP_SOFF_OFFSET, 4,
          sect32(FX_MESH, 1, FXD_MAP_SOFF_OFFSET) + 1u, 1, FXD_E_MAP_SECTION_BOUNDS },
        { "section over the table", FX_U24, SECT(0) + FXD_MAP_SOFF_OFFSET, 4, 64, 1,
          FXD_E_MAP_SECTION_BOUNDS },
        { "section overlapping the previous one", FX_U24, SECT(1) + FXD_MAP_SOFF_OFFSET, 4,
          off1 - 16u, 1, FXD_E_MAP_SECTION_BOUNDS },
        { "section at the previous one's offset", FX_MESH, SECT(2) + FXD_MAP_SOFF_OFFSET, 4,
          sect32(FX_MESH, 1, FXD_MAP_SOFF_OFFSET), 1, FXD_E_MAP_SECTION_BOUNDS },
        { "last section one byte past the file", FX_MESH, SECT(nm - 1) + FXD_MAP_SOFF_SIZE, 4,
          (uint32_t)g_fx[FX_MESH].len - last_off + 1u, 1, FXD_E_MAP_SECTION_BOUNDS },
        { "section offset past the file", FX_MESH, SECT(nm - 1) + FXD_MAP_SOFF_OFFSET, 4,
          (uint32_t)g_fx[FX_MESH].len + 16u, 1, FXD_E_MAP_SECTION_BOUNDS },
        { "offset + size wraps 32 bits", FX_GRAY, SECT(1) + FXD_MAP_SOFF_OFFSET, 4, 0xFFFFFFF0u,
          1, FXD_E_MAP_SECTION_BOUNDS },
        { "size 2^32 - 1", FX_GRAY, SECT(0) + FXD_MAP_SOFF_SIZE, 4, 0xFFFFFFFFu, 1,
          FXD_E_MAP_SECTION_BOUNDS },
    };
    size_t len = g_fx[FX_U24].len;
    uint8_t *b, tmp[FXD_MAP_SECTION_ENTRY_SIZE];
    (void)state;
    RUN_EDITS(e);
    /* Sections out of order: the descriptors of the luma and the chroma
     * map swapped (each still describing its own bytes). */
    b = tu_aligned_copy(g_fx[FX_U24].b, len);
    memcpy(tmp, b + SECT(0), sizeof tmp);
    memcpy(b + SECT(0), b + SECT(1), sizeof tmp);
    memcpy(b + SECT(1), tmp, sizeof tmp);
    tu_map_fix_crc(b, len);
    EXPECT_ST(open_st(b, len), FXD_E_MAP_SECTION_BOUNDS, "sections out of order");
    free(b);
    /* The same with the mesh map's MESH and SPANS. */
    len = g_fx[FX_MESH].len;
    b = tu_aligned_copy(g_fx[FX_MESH].b, len);
    memcpy(tmp, b + SECT(0), sizeof tmp);
    memcpy(b + SECT(0), b + SECT(1), sizeof tmp);
    memcpy(b + SECT(1), tmp, sizeof tmp);
    tu_map_fix_crc(b, len);
    EXPECT_ST(open_st(b, len), FXD_E_MAP_SECTION_BOUNDS, "MESH and SPANS out of order");
    free(b);
}

static void test_st_map_section_unknown(void **state)
{
    unsigned tx = find_sect(FX_U16, FXD_SECT_TEXT, 0);
    const edit e[] = {
        { "critical type 99", FX_U16, SECT(0) + FXD_MAP_SOFF_TYPE, 4, 99, 1,
          FXD_E_MAP_SECTION_UNKNOWN },
        { "critical type 0", FX_MESH, SECT(0) + FXD_MAP_SOFF_TYPE, 4, 0, 1,
          FXD_E_MAP_SECTION_UNKNOWN },
        { "critical type 2^32 - 1", FX_WEIGHTS, SECT(1) + FXD_MAP_SOFF_TYPE, 4, 0xFFFFFFFFu, 1,
          FXD_E_MAP_SECTION_UNKNOWN },
        { "TEXT flagged critical", FX_U16, SECT(tx) + FXD_MAP_SOFF_FLAGS, 2,
          FXD_MAP_SECT_CRITICAL, 1, FXD_E_MAP_SECTION_PARAM },
    };
    (void)state;
    RUN_EDITS(e);
    /* Two edits in one copy: TEXT as an unknown type, then critical or not. */
    {
        size_t len = g_fx[FX_U16].len;
        uint8_t *b = tu_aligned_copy(g_fx[FX_U16].b, len);
        tu_put32(b + SECT(tx) + FXD_MAP_SOFF_TYPE, 0x7F);
        tu_put16(b + SECT(tx) + FXD_MAP_SOFF_FLAGS, FXD_MAP_SECT_CRITICAL);
        tu_map_fix_crc(b, len);
        EXPECT_ST(open_st(b, len), FXD_E_MAP_SECTION_UNKNOWN, "critical unknown after maps");
        tu_put16(b + SECT(tx) + FXD_MAP_SOFF_FLAGS, 0);
        tu_map_fix_crc(b, len);
        EXPECT_ST(open_st(b, len), FXD_OK, "an optional unknown section is skipped");
        free(b);
    }
}

static void test_st_map_section_param(void **state)
{
    unsigned tx = find_sect(FX_U24, FXD_SECT_TEXT, 0);
    unsigned ms0 = find_sect(FX_MESH, FXD_SECT_MESH, 0);
    unsigned sp0 = find_sect(FX_MESH, FXD_SECT_SPANS, 0);
    uint32_t c0size = sect32(FX_U16, 0, FXD_MAP_SOFF_SIZE);
    uint32_t spsize = sect32(FX_MESH, sp0, FXD_MAP_SOFF_SIZE);
    const edit e[] = {
        { "unknown flag bit", FX_U16, SECT(0) + FXD_MAP_SOFF_FLAGS, 2, 3, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "flag bit 15 on TEXT", FX_U24, SECT(tx) + FXD_MAP_SOFF_FLAGS, 2, 0x8000, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "reserved word", FX_U16, SECT(0) + FXD_MAP_SOFF_RESERVED, 4, 1, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "plane 3", FX_U16, SECT(0) + FXD_MAP_SOFF_PLANE, 2, 3, 1, FXD_E_MAP_SECTION_PARAM },
        { "plane 0xFFFF", FX_U24, SECT(1) + FXD_MAP_SOFF_PLANE, 2, 0xFFFF, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "chroma plane id on the full-size map", FX_U16, SECT(0) + FXD_MAP_SOFF_PLANE, 2, 1, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "F 4", FX_U16, SECT(0) + FXD_MAP_SOFF_FRAC, 1, 4, 1, FXD_E_MAP_SECTION_PARAM },
        { "F 9", FX_U24, SECT(0) + FXD_MAP_SOFF_FRAC, 1, 9, 1, FXD_E_MAP_SECTION_PARAM },
        { "weight bits on a COORD map", FX_U16, SECT(0) + FXD_MAP_SOFF_WBITS, 1, 10, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "COORD with the weights format", FX_U16, SECT(0) + FXD_MAP_SOFF_EFMT, 1, 3, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "COORD with format 0", FX_U24, SECT(1) + FXD_MAP_SOFF_EFMT, 1, 0, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "COORD with a vertex format", FX_U24, SECT(0) + FXD_MAP_SOFF_EFMT, 1,
          FXD_EFMT_VERTEX_S24, 1, FXD_E_MAP_SECTION_PARAM },
        { "entry size 6 for u16", FX_U16, SECT(0) + FXD_MAP_SOFF_ESIZE, 1, 6, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "width + 1", FX_U16, SECT(0) + FXD_MAP_SOFF_WIDTH, 4, D_OW + 1u, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "chroma height - 1", FX_U24, SECT(1) + FXD_MAP_SOFF_HEIGHT, 4, D_OH / 2u - 1u, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "size - 4", FX_U16, SECT(0) + FXD_MAP_SOFF_SIZE, 4, c0size - 4u, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "TEXT with a width", FX_U24, SECT(tx) + FXD_MAP_SOFF_WIDTH, 4, 1, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "TEXT on plane 1", FX_U24, SECT(tx) + FXD_MAP_SOFF_PLANE, 2, 1, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "TEXT with an entry size", FX_U24, SECT(tx) + FXD_MAP_SOFF_ESIZE, 1, 1, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "WEIGHTS at F = 8", FX_WEIGHTS, SECT(0) + FXD_MAP_SOFF_FRAC, 1, 8, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "WEIGHTS with n != 2F", FX_WEIGHTS, SECT(0) + FXD_MAP_SOFF_WBITS, 1, 11, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "WEIGHTS with a coord format", FX_WEIGHTS, SECT(1) + FXD_MAP_SOFF_EFMT, 1, 1, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "WEIGHTS entry size 4", FX_WEIGHTS, SECT(0) + FXD_MAP_SOFF_ESIZE, 1, 4, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "MESH F 4", FX_MESH, SECT(ms0) + FXD_MAP_SOFF_FRAC, 1, 4, 1, FXD_E_MAP_SECTION_PARAM },
        { "MESH F 9", FX_MESH, SECT(ms0) + FXD_MAP_SOFF_FRAC, 1, 9, 1, FXD_E_MAP_SECTION_PARAM },
        { "MESH with a coord format", FX_MESH, SECT(ms0) + FXD_MAP_SOFF_EFMT, 1, 2, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "MESH s24 with size 4", FX_MESH, SECT(ms0) + FXD_MAP_SOFF_ESIZE, 1, 4, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "MESH plane 3", FX_MESH, SECT(ms0) + FXD_MAP_SOFF_PLANE, 2, 3, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "SPANS F 5", FX_MESH, SECT(sp0) + FXD_MAP_SOFF_FRAC, 1, 5, 1, FXD_E_MAP_SECTION_PARAM },
        { "SPANS s 2", FX_MESH, SECT(sp0) + FXD_MAP_SOFF_WBITS, 1, 2, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "SPANS format 1", FX_MESH, SECT(sp0) + FXD_MAP_SOFF_EFMT, 1, 1, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "SPANS entry size 6", FX_MESH, SECT(sp0) + FXD_MAP_SOFF_ESIZE, 1, 6, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "SPANS width - 1", FX_MESH, SECT(sp0) + FXD_MAP_SOFF_WIDTH, 4, M_OW - 1u, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "SPANS height + 1", FX_MESH, SECT(sp0) + FXD_MAP_SOFF_HEIGHT, 4, M_OH + 1u, 1,
          FXD_E_MAP_SECTION_PARAM },
        { "SPANS size not a multiple of 4", FX_MESH, SECT(sp0) + FXD_MAP_SOFF_SIZE, 4,
          spsize - 1u, 1, FXD_E_MAP_SECTION_PARAM },
        { "SPANS shorter than its row table", FX_MESH, SECT(sp0) + FXD_MAP_SOFF_SIZE, 4,
          4u * (M_OH - 1u), 1, FXD_E_MAP_SECTION_PARAM },
        { "SPANS plane 3", FX_MESH, SECT(sp0) + FXD_MAP_SOFF_PLANE, 2, 3, 1,
          FXD_E_MAP_SECTION_PARAM },
    };
    size_t len = g_fx[FX_U16].len;
    uint8_t *b;
    (void)state;
    RUN_EDITS(e);
    /* u16 entries that cannot hold the source: the u16 fixture is F = 5,
     * (sw - 1) << 5 <= 0xFFFF up to sw = 2048; a 2049 source does not fit. */
    b = tu_aligned_copy(g_fx[FX_U16].b, len);
    tu_put32(b + FXD_MAP_OFF_SRC_W, 2049);
    tu_map_fix_crc(b, len);
    EXPECT_ST(open_st(b, len), FXD_E_MAP_SECTION_PARAM, "u16 entries, 2049-pixel source");
    free(b);
}

static void test_st_map_section_dup(void **state)
{
    unsigned ms1 = find_sect(FX_MESH, FXD_SECT_MESH, 1);
    unsigned sp1 = find_sect(FX_MESH, FXD_SECT_SPANS, 1);
    const edit e[] = {
        { "two plane-0 COORD maps", FX_U24, SECT(1) + FXD_MAP_SOFF_PLANE, 2, 0, 1,
          FXD_E_MAP_SECTION_DUP },
        { "two plane-0 WEIGHTS maps", FX_WEIGHTS, SECT(1) + FXD_MAP_SOFF_PLANE, 2, 0, 1,
          FXD_E_MAP_SECTION_DUP },
        { "two plane-0 MESH sections", FX_MESH, SECT(ms1) + FXD_MAP_SOFF_PLANE, 2, 0, 1,
          FXD_E_MAP_SECTION_DUP },
        { "two plane-0 SPANS sections", FX_MESH, SECT(sp1) + FXD_MAP_SOFF_PLANE, 2, 0, 1,
          FXD_E_MAP_SECTION_DUP },
    };
    size_t len = g_fx[FX_U24].len;
    uint8_t *b;
    (void)state;
    RUN_EDITS(e);
    /* Two TEXT sections: the chroma map's descriptor turned into an empty
     * TEXT ahead of the real one. */
    b = tu_aligned_copy(g_fx[FX_U24].b, len);
    memset(b + SECT(1), 0, FXD_MAP_SECTION_ENTRY_SIZE);
    tu_put32(b + SECT(1) + FXD_MAP_SOFF_TYPE, FXD_SECT_TEXT);
    tu_put32(b + SECT(1) + FXD_MAP_SOFF_OFFSET, sect32(FX_U24, 1, FXD_MAP_SOFF_OFFSET));
    tu_put32(b + SECT(1) + FXD_MAP_SOFF_SIZE, 0);
    tu_map_fix_crc(b, len);
    EXPECT_ST(open_st(b, len), FXD_E_MAP_SECTION_DUP, "two TEXT sections");
    free(b);
}

static void test_st_map_no_luma(void **state)
{
    const int fx[] = { FX_GRAY, FX_U24, FX_WEIGHTS };
    size_t k;
    (void)state;
    for (k = 0; k < sizeof fx / sizeof fx[0]; k++) {
        size_t len = g_fx[fx[k]].len;
        uint8_t *b = tu_aligned_copy(g_fx[fx[k]].b, len);
        tu_put32(b + SECT(0) + FXD_MAP_SOFF_TYPE, 0x40);
        tu_put16(b + SECT(0) + FXD_MAP_SOFF_FLAGS, 0);
        tu_map_fix_crc(b, len);
        EXPECT_ST(open_st(b, len), FXD_E_MAP_NO_LUMA, "plane-0 map made optional-unknown");
        free(b);
    }
    /* Mesh: MESH and SPANS of plane 0 both made optional-unknown. */
    {
        size_t len = g_fx[FX_MESH].len;
        uint8_t *b = tu_aligned_copy(g_fx[FX_MESH].b, len);
        unsigned i;
        for (i = 0; i < 2; i++) {
            tu_put32(b + SECT(i) + FXD_MAP_SOFF_TYPE, 0x40);
            tu_put16(b + SECT(i) + FXD_MAP_SOFF_FLAGS, 0);
        }
        tu_map_fix_crc(b, len);
        EXPECT_ST(open_st(b, len), FXD_E_MAP_NO_LUMA, "mesh without its plane 0");
        free(b);
    }
}

static void test_st_map_chroma(void **state)
{
    const edit e[] = {
        { "siting none with a chroma COORD map", FX_U16, FXD_MAP_OFF_SITING, 1, 0, 1,
          FXD_E_MAP_CHROMA },
        { "siting none with a chroma WEIGHTS map", FX_WEIGHTS, FXD_MAP_OFF_SITING, 1, 0, 1,
          FXD_E_MAP_CHROMA },
        { "siting none with a chroma MESH", FX_MESH, FXD_MAP_OFF_SITING, 1, 0, 1,
          FXD_E_MAP_CHROMA },
        { "siting centre without a chroma map", FX_GRAY, FXD_MAP_OFF_SITING, 1, 1, 1,
          FXD_E_MAP_CHROMA },
        { "siting top-left without a chroma map", FX_GRAY, FXD_MAP_OFF_SITING, 1, 3, 1,
          FXD_E_MAP_CHROMA },
    };
    (void)state;
    RUN_EDITS(e);
}

/* Entries pointing outside the source, for every dense kind and plane. */
static void test_st_map_bounds(void **state)
{
    uint32_t u16 = data_off(FX_U16, FXD_SECT_COORD, 0), u16c = data_off(FX_U16, FXD_SECT_COORD, 1);
    uint32_t u24 = data_off(FX_U24, FXD_SECT_COORD, 0), u24c = data_off(FX_U24, FXD_SECT_COORD, 1);
    uint32_t w = data_off(FX_WEIGHTS, FXD_SECT_WEIGHTS, 0);
    uint32_t wc = data_off(FX_WEIGHTS, FXD_SECT_WEIGHTS, 1);
    /* F: u16 5, u24 8, weights 6 (make_dense calls in setup). Entry 1 is
     * valid in every plane (entry 0 of plane 0 is the invalid marker). */
    const edit e[] = {
        { "u16 x >> F = W - 1", FX_U16, u16 + 4, 2, (D_SW - 1u) << 5, 1, FXD_E_MAP_BOUNDS },
        { "u16 x >> F = W - 2 (the last valid block)", FX_U16, u16 + 4, 2,
          ((D_SW - 1u) << 5) - 1u, 1, FXD_OK },
        { "u16 y >> F = H - 1", FX_U16, u16 + 6, 2, (D_SH - 1u) << 5, 1, FXD_E_MAP_BOUNDS },
        { "u16 x 0xFFFE", FX_U16, u16 + 4, 2, 0xFFFE, 1, FXD_E_MAP_BOUNDS },
        { "u16 chroma x >> F = W/2 - 1", FX_U16, u16c, 2, (D_SW / 2u - 1u) << 5, 1,
          FXD_E_MAP_BOUNDS },
        { "u24 x >> F = W - 1", FX_U24, u24 + 6, 3, (D_SW - 1u) << 8, 1, FXD_E_MAP_BOUNDS },
        { "u24 y 0xFFFFFE", FX_U24, u24 + 9, 3, 0xFFFFFE, 1, FXD_E_MAP_BOUNDS },
        { "u24 chroma y >> F = H/2 - 1", FX_U24, u24c + 3, 3, (D_SH / 2u - 1u) << 8, 1,
          FXD_E_MAP_BOUNDS },
        { "weights x0 = W - 1", FX_WEIGHTS, w + 12, 2, D_SW - 1u, 1, FXD_E_MAP_BOUNDS },
        { "weights y0 = H - 1", FX_WEIGHTS, w + 14, 2, D_SH - 1u, 1, FXD_E_MAP_BOUNDS },
        { "weights x0 0xFFFE", FX_WEIGHTS, w + 12, 2, 0xFFFE, 1, FXD_E_MAP_BOUNDS },
        { "weights chroma y0 = H/2 - 1", FX_WEIGHTS, wc + 2, 2, D_SH / 2u - 1u, 1,
          FXD_E_MAP_BOUNDS },
    };
    (void)state;
    RUN_EDITS(e);
}

static void test_st_map_weights(void **state)
{
    uint32_t w = data_off(FX_WEIGHTS, FXD_SECT_WEIGHTS, 0);
    uint32_t w00 = get16(g_fx[FX_WEIGHTS].b + w + 12 + 4);
    uint32_t w11 = get16(g_fx[FX_WEIGHTS].b + w + 12 + 10);
    const edit e[] = {
        { "sum 2^n + 1", FX_WEIGHTS, w + 12 + 4, 2, w00 + 1u, 1, FXD_E_MAP_WEIGHTS },
        { "sum 2^n - 1", FX_WEIGHTS, w + 12 + 4, 2, w00 - 1u, 1, FXD_E_MAP_WEIGHTS },
        { "w11 0xFFFF", FX_WEIGHTS, w + 12 + 10, 2, 0xFFFF, 1, FXD_E_MAP_WEIGHTS },
        { "a weight moved between corners keeps the sum", FX_WEIGHTS, w + 12 + 10, 2, w11, 1,
          FXD_OK },
    };
    size_t len = g_fx[FX_WEIGHTS].len;
    uint8_t *b;
    (void)state;
    RUN_EDITS(e);
    /* A valid position with all four weights 0. */
    b = tu_aligned_copy(g_fx[FX_WEIGHTS].b, len);
    memset(b + w + 12 + 4, 0, 8);
    tu_map_fix_crc(b, len);
    EXPECT_ST(open_st(b, len), FXD_E_MAP_WEIGHTS, "all weights 0");
    free(b);
}

static void test_st_map_entry(void **state)
{
    uint32_t u16 = data_off(FX_U16, FXD_SECT_COORD, 0);
    uint32_t u24 = data_off(FX_U24, FXD_SECT_COORD, 0);
    uint32_t w = data_off(FX_WEIGHTS, FXD_SECT_WEIGHTS, 0);
    const edit e[] = {
        { "u16 x all ones only", FX_U16, u16 + 4, 2, 0xFFFF, 1, FXD_E_MAP_ENTRY },
        { "u16 y all ones only", FX_U16, u16 + 6, 2, 0xFFFF, 1, FXD_E_MAP_ENTRY },
        { "u16 marker with y cleared", FX_U16, u16 + 2, 2, 0x0100, 1, FXD_E_MAP_ENTRY },
        { "u24 x all ones only", FX_U24, u24 + 6, 3, 0xFFFFFF, 1, FXD_E_MAP_ENTRY },
        { "u24 marker with x cleared", FX_U24, u24, 3, 0, 1, FXD_E_MAP_ENTRY },
        { "weights marker with w00", FX_WEIGHTS, w + 4, 2, 1, 1, FXD_E_MAP_ENTRY },
        { "weights marker with w11", FX_WEIGHTS, w + 10, 2, 0x8000, 1, FXD_E_MAP_ENTRY },
        { "weights x0 all ones only", FX_WEIGHTS, w + 12, 2, 0xFFFF, 1, FXD_E_MAP_ENTRY },
    };
    (void)state;
    RUN_EDITS(e);
}

static void test_st_map_text(void **state)
{
    uint32_t t = data_off(FX_U24, FXD_SECT_TEXT, 0);
    uint32_t tm = data_off(FX_MESH, FXD_SECT_TEXT, 0);
    const edit e[] = {
        { "NUL", FX_U24, t + 2, 1, 0x00, 1, FXD_E_MAP_TEXT },
        { "0x01", FX_U24, t + 1, 1, 0x01, 1, FXD_E_MAP_TEXT },
        { "CR", FX_U24, t + 3, 1, '\r', 1, FXD_E_MAP_TEXT },
        { "ESC", FX_MESH, tm, 1, 0x1B, 1, FXD_E_MAP_TEXT },
        { "0x1F", FX_MESH, tm + 4, 1, 0x1F, 1, FXD_E_MAP_TEXT },
        { "tab is fine", FX_U24, t + 1, 1, '\t', 1, FXD_OK },
        { "DEL and UTF-8 bytes are fine", FX_U24, t + 1, 2, 0xA97F, 1, FXD_OK },
    };
    (void)state;
    RUN_EDITS(e);
}

static void test_st_map_mesh_step(void **state)
{
    unsigned ms0 = find_sect(FX_MESH, FXD_SECT_MESH, 0), ms1 = find_sect(FX_MESH, FXD_SECT_MESH, 1);
    const edit e[] = {
        { "s 0", FX_MESH, SECT(ms0) + FXD_MAP_SOFF_STEP, 1, 0, 1, FXD_E_MAP_MESH_STEP },
        { "s 1", FX_MESH, SECT(ms0) + FXD_MAP_SOFF_STEP, 1, 1, 1, FXD_E_MAP_MESH_STEP },
        { "s 7", FX_MESH, SECT(ms1) + FXD_MAP_SOFF_STEP, 1, 7, 1, FXD_E_MAP_MESH_STEP },
        { "s 255", FX_MESH, SECT(ms1) + FXD_MAP_SOFF_STEP, 1, 255, 1, FXD_E_MAP_MESH_STEP },
    };
    (void)state;
    RUN_EDITS(e);
}

static void test_st_map_mesh_grid(void **state)
{
    unsigned ms0 = find_sect(FX_MESH, FXD_SECT_MESH, 0), ms1 = find_sect(FX_MESH, FXD_SECT_MESH, 1);
    uint32_t gw = sect32(FX_MESH, ms0, FXD_MAP_SOFF_WIDTH);
    uint32_t gh = sect32(FX_MESH, ms0, FXD_MAP_SOFF_HEIGHT);
    uint32_t sz1 = sect32(FX_MESH, ms1, FXD_MAP_SOFF_SIZE);
    const edit e[] = {
        { "grid one column short", FX_MESH, SECT(ms0) + FXD_MAP_SOFF_WIDTH, 4, gw - 1u, 1,
          FXD_E_MAP_MESH_GRID },
        { "grid one column wide", FX_MESH, SECT(ms0) + FXD_MAP_SOFF_WIDTH, 4, gw + 1u, 1,
          FXD_E_MAP_MESH_GRID },
        { "grid one row short", FX_MESH, SECT(ms0) + FXD_MAP_SOFF_HEIGHT, 4, gh - 1u, 1,
          FXD_E_MAP_MESH_GRID },
        { "grid 2^32 - 1 rows", FX_MESH, SECT(ms0) + FXD_MAP_SOFF_HEIGHT, 4, 0xFFFFFFFFu, 1,
          FXD_E_MAP_MESH_GRID },
        { "chroma grid size - 4", FX_MESH, SECT(ms1) + FXD_MAP_SOFF_SIZE, 4, sz1 - 4u, 1,
          FXD_E_MAP_MESH_GRID },
        { "s 3 with the s = 2 grid", FX_MESH, SECT(ms0) + FXD_MAP_SOFF_STEP, 1, 3, 1,
          FXD_E_MAP_MESH_GRID },
    };
    (void)state;
    RUN_EDITS(e);
}

/* The plane-0 vertices are s24 at F = 5: the range is -2^20 .. 2^20 - 1. */
static void test_st_map_mesh_vertex(void **state)
{
    uint32_t v = data_off(FX_MESH, FXD_SECT_MESH, 0);
    const edit e[] = {
        { "x = 2^20", FX_MESH, v, 3, 1u << 20, 1, FXD_E_MAP_MESH_VERTEX },
        { "x = 2^20 - 1 (the largest)", FX_MESH, v, 3, (1u << 20) - 1u, 1, FXD_OK },
        { "y = -2^20 (the smallest)", FX_MESH, v + 3, 3, 0x1000000u - (1u << 20), 1, FXD_OK },
        { "y = -2^20 - 1", FX_MESH, v + 3, 3, 0x1000000u - (1u << 20) - 1u, 1,
          FXD_E_MAP_MESH_VERTEX },
        { "last vertex x = 2^23 - 1", FX_MESH, v + 6u * (4u * 3u - 1u), 3, 0x7FFFFF, 1,
          FXD_E_MAP_MESH_VERTEX },
        { "last vertex y = -2^23", FX_MESH, v + 6u * (4u * 3u - 1u) + 3u, 3, 0x800000, 1,
          FXD_E_MAP_MESH_VERTEX },
    };
    (void)state;
    RUN_EDITS(e);
}

/* SPANS of plane 0 (12 x 6): rows 0 and 1 in the list (entries 0-1, 2-4),
 * row 2 [0, 12), row 3 [1, 11), row 4 [2, 10), row 5 empty. */
#define SPAN(x0, x1) ((uint32_t)(x0) | (uint32_t)(x1) << 16)
static void test_st_map_span_range(void **state)
{
    uint32_t s = data_off(FX_MESH, FXD_SECT_SPANS, 0), l = s + 4u * M_OH;
    const edit e[] = {
        { "row x0 = x1", FX_MESH, s + 8, 4, SPAN(5, 5), 1, FXD_E_MAP_SPAN_RANGE },
        { "row x0 > x1", FX_MESH, s + 8, 4, SPAN(6, 5), 1, FXD_E_MAP_SPAN_RANGE },
        { "row x1 beyond the row", FX_MESH, s + 12, 4, SPAN(0, M_OW + 1), 1,
          FXD_E_MAP_SPAN_RANGE },
        { "row x1 = 0x7FFF", FX_MESH, s + 16, 4, SPAN(0, 0x7FFF), 1, FXD_E_MAP_SPAN_RANGE },
        { "row 0, x1 (the empty-row exception is 0, 0 only)", FX_MESH, s + 20, 4, SPAN(3, 0),
          1, FXD_E_MAP_SPAN_RANGE },
        { "empty row 0, 0 is fine", FX_MESH, s + 8, 4, 0, 1, FXD_OK },
        { "list x0 = x1", FX_MESH, l, 4, SPAN(2, 2), 1, FXD_E_MAP_SPAN_RANGE },
        { "list last span x1 beyond the row", FX_MESH, l + 4, 4,
          SPAN(5, M_OW + 1) | FXD_SPAN_LAST, 1, FXD_E_MAP_SPAN_RANGE },
        { "list x1 = 0", FX_MESH, l + 8, 4, SPAN(0, 0), 1, FXD_E_MAP_SPAN_RANGE },
    };
    (void)state;
    RUN_EDITS(e);
}

static void test_st_map_span_order(void **state)
{
    uint32_t l = data_off(FX_MESH, FXD_SECT_SPANS, 0) + 4u * M_OH;
    const edit e[] = {
        { "touching spans", FX_MESH, l + 4, 4, SPAN(3, 12) | FXD_SPAN_LAST, 1,
          FXD_E_MAP_SPAN_ORDER },
        { "overlapping spans", FX_MESH, l + 4, 4, SPAN(2, 12) | FXD_SPAN_LAST, 1,
          FXD_E_MAP_SPAN_ORDER },
        { "spans in reverse order", FX_MESH, l + 12, 4, SPAN(0, 1), 1, FXD_E_MAP_SPAN_ORDER },
        { "third span before the second", FX_MESH, l + 16, 4, SPAN(3, 4) | FXD_SPAN_LAST, 1,
          FXD_E_MAP_SPAN_ORDER },
    };
    (void)state;
    RUN_EDITS(e);
}

/* SPANS lists that lie. */
static void test_st_map_span_index(void **state)
{
    unsigned sp0 = find_sect(FX_MESH, FXD_SECT_SPANS, 0);
    uint32_t s = data_off(FX_MESH, FXD_SECT_SPANS, 0), l = s + 4u * M_OH;
    uint32_t spsize = sect32(FX_MESH, sp0, FXD_MAP_SOFF_SIZE);
    const edit e[] = {
        { "first list row starts at 1", FX_MESH, s, 4, FXD_SPAN_MULTI | 1u, 1,
          FXD_E_MAP_SPAN_INDEX },
        { "second list row starts at 3 (a gap)", FX_MESH, s + 4, 4, FXD_SPAN_MULTI | 3u, 1,
          FXD_E_MAP_SPAN_INDEX },
        { "second list row starts at 1 (overlap)", FX_MESH, s + 4, 4, FXD_SPAN_MULTI | 1u, 1,
          FXD_E_MAP_SPAN_INDEX },
        { "a list of one span", FX_MESH, l, 4, SPAN(0, 3) | FXD_SPAN_LAST, 1,
          FXD_E_MAP_SPAN_INDEX },
        { "last span not marked: the list runs past the end", FX_MESH, l + 16, 4, SPAN(8, 12),
          1, FXD_E_MAP_SPAN_INDEX },
        { "a third row claims list entries that are not there", FX_MESH, s + 8, 4,
          FXD_SPAN_MULTI | 5u, 1, FXD_E_MAP_SPAN_INDEX },
        { "index 2^31 - 1", FX_MESH, s + 4, 4, 0xFFFFFFFFu, 1, FXD_E_MAP_SPAN_INDEX },
        { "list shortened by one entry", FX_MESH, SECT(sp0) + FXD_MAP_SOFF_SIZE, 4, spsize - 4u,
          1, FXD_E_MAP_SPAN_INDEX },
        { "an unused list entry (the padding counted in)", FX_MESH,
          SECT(sp0) + FXD_MAP_SOFF_SIZE, 4, spsize + 4u, 1, FXD_E_MAP_SPAN_INDEX },
    };
    (void)state;
    /* The padding after the SPANS section must hold the extra entry. */
    assert_true(spsize % 16u != 0u);
    RUN_EDITS(e);
}

static void test_st_map_mesh_spans(void **state)
{
    unsigned sp0 = find_sect(FX_MESH, FXD_SECT_SPANS, 0);
    unsigned sp1 = find_sect(FX_MESH, FXD_SECT_SPANS, 1);
    unsigned ms1 = find_sect(FX_MESH, FXD_SECT_MESH, 1);
    size_t len = g_fx[FX_MESH].len;
    unsigned k;
    const unsigned which[3] = { sp0, sp1, ms1 };
    const char *what[3] = { "plane-0 MESH without SPANS", "plane-1 MESH without SPANS",
                            "plane-1 SPANS without MESH" };
    (void)state;
    for (k = 0; k < 3; k++) {
        uint8_t *b = tu_aligned_copy(g_fx[FX_MESH].b, len);
        tu_put32(b + SECT(which[k]) + FXD_MAP_SOFF_TYPE, 0x40);
        tu_put16(b + SECT(which[k]) + FXD_MAP_SOFF_FLAGS, 0);
        tu_map_fix_crc(b, len);
        EXPECT_ST(open_st(b, len), FXD_E_MAP_MESH_SPANS, what[k]);
        free(b);
    }
}

static void test_st_nomem(void **state)
{
    fxd_host_image hi;
    /* More bytes than PTRDIFF_MAX but no size_t overflow: glibc's malloc
     * refuses it outright (as does ASan with allocator_may_return_null). */
    uint32_t w = 0xFFFFFFFFu, h = (uint32_t)((size_t)PTRDIFF_MAX / w + 1u);
    (void)state;
    assert_true((size_t)w <= (size_t)-1 / h);
    EXPECT_ST(fxd_host_image_alloc(&hi, FXD_PIX_GRAY8, w, h), FXD_E_NOMEM,
              "host image above PTRDIFF_MAX");
    assert_null(hi.data);
}

static void test_st_io(void **state)
{
    tr_env env;
    uint8_t *buf = (uint8_t *)"x";
    size_t len = 7;
    fxd_host_image hi;
    fxd_image img;
    uint8_t px[4] = { 1, 2, 3, 4 };
    (void)state;
    assert_int_equal(tr_env_setup(&env, "fxd_badinput_io"), 0);
    errno = 0;
    EXPECT_ST(fxd_file_read(tr_path(env.dir, "missing"), 1024, &buf, &len), FXD_E_IO,
              "read a missing file");
    assert_int_equal(errno, ENOENT);
    assert_null(buf);
    EXPECT_ST(fxd_file_write_atomic(tr_path(env.dir, "no/such/dir/f"), "abc", 3), FXD_E_IO,
              "write into a missing directory");
    assert_int_equal(mkdir(tr_path(env.dir, "d"), 0755), 0);
    EXPECT_ST(fxd_file_write_atomic(tr_path(env.dir, "d"), "abc", 3), FXD_E_IO,
              "write over a directory");
    EXPECT_ST(fxd_image_load(tr_path(env.dir, "missing.png"), &hi), FXD_E_IO,
              "load a missing image");
    assert_int_equal(fxd_image_wrap_packed(&img, FXD_PIX_GRAY8, 2, 2, px), FXD_OK);
    EXPECT_ST(fxd_image_save(tr_path(env.dir, "d"), &img), FXD_E_IO, "save over a directory");
    /* No temporary is left behind by any of them. */
    assert_int_equal(tr_count_entries(env.dir, 0), 0);
    assert_int_equal(tr_count_entries(tr_path(env.dir, "d"), 1), 0);
    /* A full device as the target: written directly (never replaced by a
     * renamed file), so the write fails. A node of /dev/full's device in
     * the test directory, so that a regression cannot replace /dev/full. */
    if (mknod(tr_path(env.dir, "full"), S_IFCHR | 0666, makedev(1, 7)) == 0) {
        struct stat st;
        EXPECT_ST(fxd_file_write_atomic(tr_path(env.dir, "full"), "abc", 3), FXD_E_IO,
                  "a full device");
        assert_int_equal(errno, ENOSPC);
        assert_int_equal(stat(tr_path(env.dir, "full"), &st), 0);
        assert_true(S_ISCHR(st.st_mode));
        assert_int_equal(tr_count_entries(env.dir, 0), 0);
    } else {
        print_message("test_st_io: mknod not permitted: the full-device row not run\n");
    }
    tr_env_teardown(&env);
}

/* ---- Streams and images in memory ------------------------------------------ */

/* A Y4M stream of `n` frames of w x h C420jpeg (or mono), frame k filled
 * with k + 1; returned malloc'ed with its length and the offset where each
 * frame's FRAME line starts (offs[n] = the total). */
static uint8_t *make_y4m(uint32_t w, uint32_t h, int mono, unsigned n, size_t *len,
                         size_t *offs)
{
    char hdr[128];
    size_t fb = fxd_image_packed_size(mono ? FXD_PIX_GRAY8 : FXD_PIX_I420, w, h), p;
    int k = snprintf(hdr, sizeof hdr, "YUV4MPEG2 W%u H%u F25:1 Ip A1:1 C%s\n", (unsigned)w,
                     (unsigned)h, mono ? "mono" : "420jpeg");
    uint8_t *b = malloc((size_t)k + n * (6 + fb));
    unsigned i;
    assert_non_null(b);
    memcpy(b, hdr, (size_t)k);
    p = (size_t)k;
    for (i = 0; i < n; i++) {
        size_t j;
        if (offs)
            offs[i] = p;
        memcpy(b + p, "FRAME\n", 6);
        p += 6;
        for (j = 0; j < fb; j++)
            b[p + j] = (uint8_t)(i * 40u + 16u + (j % 97u));
        p += fb;
    }
    if (offs)
        offs[n] = p;
    *len = p;
    return b;
}

static FILE *mem_stream(const uint8_t *b, size_t n)
{
    FILE *fp = tmpfile();
    assert_non_null(fp);
    if (n)
        assert_int_equal(fwrite(b, 1, n, fp), n);
    rewind(fp);
    return fp;
}

static void test_st_parse(void **state)
{
    static const char *const pnm_bad[] = {
        "P5\n4 x\n255\n", "P9\n4 4\n255\n", "P5\n0 4\n255\n", "P5\n4 4\n0\n",
        "P5\n4 4\n65536\n", "P5 4 4 255x", "Q5\n4 4\n255\n", "P54 4 255\n",
        "P5\n-4 4\n255\n", "P6\n4 70000\n255\n",
    };
    static const char *const y4m_bad[] = {
        "YUV4MPEG3 W4 H4\n", "YUV4MPEG2 H4\n", "YUV4MPEG2 W4\n", "YUV4MPEG2 W0 H4\n",
        "YUV4MPEG2 W16385 H4\n", "YUV4MPEG2 W4 H4 W4\n", "YUV4MPEG2 W4x H4\n",
        "YUV4MPEG2 W4 H4 Ix\n", "YUV4MPEG2 W4 H4 F25\n", "YUV4MPEG2W4 H4\n",
        "YUV4MPEG2 W4 H4 \x01\n", "YUV4MPEG2 W99999999999 H4\n",
    };
    size_t i;
    fxd_host_image hi;
    fxd_y4m_reader r;
    (void)state;
    for (i = 0; i < sizeof pnm_bad / sizeof pnm_bad[0]; i++) {
        uint8_t buf[128];
        size_t n = strlen(pnm_bad[i]);
        memset(buf, 0x55, sizeof buf);
        memcpy(buf, pnm_bad[i], n);
        EXPECT_ST(fxd_pnm_decode(buf, sizeof buf, &hi), FXD_E_PARSE, pnm_bad[i]);
        assert_null(hi.data);
    }
    for (i = 0; i < sizeof y4m_bad / sizeof y4m_bad[0]; i++) {
        FILE *fp = mem_stream((const uint8_t *)y4m_bad[i], strlen(y4m_bad[i]));
        EXPECT_ST(fxd_y4m_reader_open(&r, fp), FXD_E_PARSE, y4m_bad[i]);
        fclose(fp);
    }
    /* A bad FRAME line after one good frame. */
    {
        size_t len, offs[3];
        uint8_t *b = make_y4m(4, 4, 0, 2, &len, offs), *fr = malloc(24);
        FILE *fp;
        assert_non_null(fr);
        memcpy(b + offs[1], "FRAMX\n", 6);
        fp = mem_stream(b, len);
        assert_int_equal(fxd_y4m_reader_open(&r, fp), FXD_OK);
        assert_int_equal(fxd_y4m_read_frame(&r, fr), FXD_OK);
        EXPECT_ST(fxd_y4m_read_frame(&r, fr), FXD_E_PARSE, "FRAMX");
        assert_int_equal(r.frames, 1);
        fclose(fp);
        free(fr);
        free(b);
    }
    /* A PNG whose chunk CRCs do not match, in IHDR and in IDAT. */
    if (fxd_png_available()) {
        fxd_image img;
        uint8_t px[3 * 8 * 8], *png = NULL;
        size_t plen = 0, k;
        for (i = 0; i < sizeof px; i++)
            px[i] = (uint8_t)(i * 7u);
        assert_int_equal(fxd_image_wrap_packed(&img, FXD_PIX_RGB24, 8, 8, px), FXD_OK);
        assert_int_equal(fxd_png_encode(&img, &png, &plen), FXD_OK);
        assert_int_equal(fxd_png_decode(png, plen, &hi), FXD_OK);
        fxd_host_image_free(&hi);
        /* IHDR: 8 signature bytes, length, type, 13 data bytes, CRC at 29. */
        png[29] ^= 0x01u;
        EXPECT_ST(fxd_png_decode(png, plen, &hi), FXD_E_PARSE, "PNG IHDR CRC");
        assert_null(hi.data);
        png[29] ^= 0x01u;
        /* The first byte of IDAT's data (chunk after IHDR at 33). */
        for (k = 33; k + 8 < plen; ) {
            uint32_t n = (uint32_t)png[k] << 24 | (uint32_t)png[k + 1] << 16 |
                         (uint32_t)png[k + 2] << 8 | png[k + 3];
            if (memcmp(png + k + 4, "IDAT", 4) == 0) {
                png[k + 8 + n] ^= 0x80u; /* its CRC */
                break;
            }
            k += 12u + n;
        }
        assert_true(k + 8 < plen);
        EXPECT_ST(fxd_png_decode(png, plen, &hi), FXD_E_PARSE, "PNG IDAT CRC");
        free(png);
        /* Not a PNG at all behind the signature check of fxd_png_decode. */
        EXPECT_ST(fxd_png_decode((const uint8_t *)"GIF89a..........", 16, &hi), FXD_E_PARSE,
                  "GIF given as PNG");
    } else {
        print_message("test_st_parse: this build has no libpng: PNG rows not run\n");
    }
}

static void test_st_eof(void **state)
{
    size_t len, offs[3];
    uint8_t *b = make_y4m(6, 4, 0, 2, &len, offs), *fr;
    fxd_y4m_reader r;
    FILE *fp;
    (void)state;
    fp = mem_stream(b, len);
    assert_int_equal(fxd_y4m_reader_open(&r, fp), FXD_OK);
    fr = malloc(r.frame_bytes);
    assert_non_null(fr);
    assert_int_equal(fxd_y4m_read_frame(&r, fr), FXD_OK);
    assert_int_equal(fxd_y4m_read_frame(&r, fr), FXD_OK);
    EXPECT_ST(fxd_y4m_read_frame(&r, fr), FXD_E_EOF, "after the last frame");
    EXPECT_ST(fxd_y4m_read_frame(&r, fr), FXD_E_EOF, "again");
    assert_int_equal(r.frames, 2);
    fclose(fp);
    /* A header and no frame at all. */
    fp = mem_stream(b, offs[0]);
    assert_int_equal(fxd_y4m_reader_open(&r, fp), FXD_OK);
    EXPECT_ST(fxd_y4m_read_frame(&r, fr), FXD_E_EOF, "a stream of no frames");
    fclose(fp);
    free(fr);
    free(b);
}

/* A Y4M stream cut at every length: inside the header, inside a FRAME line
 * and inside the frame data; and images with short pixel data. */
static void test_st_truncated(void **state)
{
    size_t len, offs[4], cut;
    uint8_t *b = make_y4m(6, 4, 0, 3, &len, offs), *fr;
    fxd_y4m_reader r;
    fxd_host_image hi;
    (void)state;
    fr = malloc(len);
    assert_non_null(fr);
    for (cut = 0; cut < len; cut++) {
        FILE *fp = mem_stream(b, cut);
        int st = fxd_y4m_reader_open(&r, fp);
        char what[64];
        unsigned whole = 0;
        snprintf(what, sizeof what, "stream cut at %zu of %zu", cut, len);
        if (cut < offs[0]) {
            EXPECT_ST(st, FXD_E_TRUNCATED, what);
            fclose(fp);
            continue;
        }
        assert_int_equal(st, FXD_OK);
        for (;;) {
            st = fxd_y4m_read_frame(&r, fr);
            if (st != FXD_OK)
                break;
            whole++;
        }
        /* A cut exactly between frames is a clean end. */
        if (cut == offs[0] || cut == offs[1] || cut == offs[2])
            EXPECT_ST(st, FXD_E_EOF, what);
        else
            EXPECT_ST(st, FXD_E_TRUNCATED, what);
        assert_int_equal(whole, cut >= offs[2] ? 2u : cut >= offs[1] ? 1u : 0u);
        assert_int_equal(r.frames, whole);
        fclose(fp);
    }
    free(fr);
    free(b);
    /* PNM: a header ending early, pixel data one byte short. */
    {
        static const char *const heads[] = { "P", "P5", "P5\n", "P5\n4", "P5\n4 4", "P5\n4 4\n",
                                             "P5\n4 4\n255", "P5 # comment" };
        uint8_t buf[64];
        size_t i;
        for (i = 0; i < sizeof heads / sizeof heads[0]; i++) {
            uint8_t *c = tu_aligned_copy(heads[i], strlen(heads[i]));
            EXPECT_ST(fxd_pnm_decode(c, strlen(heads[i]), &hi), FXD_E_TRUNCATED, heads[i]);
            free(c);
        }
        memcpy(buf, "P5\n4 4\n255\n", 11);
        memset(buf + 11, 9, 16);
        EXPECT_ST(fxd_pnm_decode(buf, 11 + 15, &hi), FXD_E_TRUNCATED, "PGM one byte short");
        EXPECT_ST(fxd_pnm_decode(buf, 11 + 16, &hi), FXD_OK, "PGM whole");
        fxd_host_image_free(&hi);
    }
    /* PNG cut at every length. */
    if (fxd_png_available()) {
        fxd_image img;
        uint8_t px[6 * 5], *png = NULL;
        size_t plen = 0, i;
        for (i = 0; i < sizeof px; i++)
            px[i] = (uint8_t)(i * 13u);
        assert_int_equal(fxd_image_wrap_packed(&img, FXD_PIX_GRAY8, 6, 5, px), FXD_OK);
        assert_int_equal(fxd_png_encode(&img, &png, &plen), FXD_OK);
        for (cut = 1; cut < plen; cut++) {
            uint8_t *c = tu_aligned_copy(png, cut);
            char what[48];
            snprintf(what, sizeof what, "PNG cut at %zu of %zu", cut, plen);
            EXPECT_ST(fxd_png_decode(c, cut, &hi), FXD_E_TRUNCATED, what);
            assert_null(hi.data);
            free(c);
        }
        free(png);
    }
}

static void test_st_unsupported(void **state)
{
    static const char *const pnm[] = { "P5\n4 4\n65535\n", "P6\n4 4\n15\n", "P2\n4 4\n255\n",
                                       "P1\n4 4\n", "P3\n4 4\n255\n", "P4\n4 4\n",
                                       "P7\nWIDTH 4\n" };
    static const char *const y4m[] = { "YUV4MPEG2 W4 H4 C422\n", "YUV4MPEG2 W4 H4 C444\n",
                                       "YUV4MPEG2 W4 H4 Cmono16\n", "YUV4MPEG2 W4 H4 C420p10\n",
                                       "YUV4MPEG2 W4 H4 C411\n" };
    size_t i;
    fxd_host_image hi;
    fxd_y4m_reader r;
    int unsupported = 0;
    (void)state;
    for (i = 0; i < sizeof pnm / sizeof pnm[0]; i++) {
        uint8_t buf[160];
        memset(buf, 7, sizeof buf);
        memcpy(buf, pnm[i], strlen(pnm[i]));
        EXPECT_ST(fxd_pnm_decode(buf, sizeof buf, &hi), FXD_E_UNSUPPORTED, pnm[i]);
    }
    for (i = 0; i < sizeof y4m / sizeof y4m[0]; i++) {
        FILE *fp = mem_stream((const uint8_t *)y4m[i], strlen(y4m[i]));
        EXPECT_ST(fxd_y4m_reader_open(&r, fp), FXD_E_UNSUPPORTED, y4m[i]);
        fclose(fp);
    }
    /* A kernel this build or CPU lacks: on any target one of SSE2 and NEON. */
    if (fxd_remap_set_kernel(FXD_KERNEL_NEON) == FXD_E_UNSUPPORTED)
        unsupported++;
    if (fxd_remap_set_kernel(FXD_KERNEL_SSE2) == FXD_E_UNSUPPORTED)
        unsupported++;
    assert_true(unsupported >= 1);
    EXPECT_ST(fxd_remap_set_kernel(fxd_remap_kernel() == FXD_KERNEL_NEON ? FXD_KERNEL_SSE2
                                                                          : FXD_KERNEL_NEON),
              FXD_E_UNSUPPORTED, "absent kernel");
    assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_AUTO), FXD_OK);
    if (!fxd_png_available()) {
        static const uint8_t sig[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n' };
        EXPECT_ST(fxd_png_decode(sig, sizeof sig, &hi), FXD_E_UNSUPPORTED, "no libpng");
    }
    /* A tile plan for a packed 4:2:2 map: none yet. */
    {
        mapbuf m = make_dense(FXD_KIND_COORD, 5, FXD_EFMT_COORD_U16, FXD_SITING_422);
        uint8_t *t = NULL;
        size_t tl = 0;
        EXPECT_ST(fxd_map_add_tiles(m.b, m.len, 4, 2, &t, &tl), FXD_E_UNSUPPORTED,
                  "4:2:2 tile plan");
        assert_null(t);
        free(m.b);
    }
}

static void test_st_model(void **state)
{
    fxd_lens lens;
    fxd_view view;
    (void)state;
    EXPECT_ST(fxd_lens_init(&lens, FXD_PROJ_EQUIDISTANT, 64, 64, 31.5, 31.5, 0.0, 3.0),
              FXD_E_MODEL, "focal length 0");
    EXPECT_ST(fxd_lens_init(&lens, FXD_PROJ_EQUIDISTANT, 64, 64, 31.5, 31.5, -5.0, 3.0),
              FXD_E_MODEL, "focal length < 0");
    EXPECT_ST(fxd_lens_init(&lens, FXD_PROJ_ORTHOGRAPHIC, 64, 64, 31.5, 31.5, 20.0, 3.5),
              FXD_E_MODEL, "orthographic field beyond 180 degrees");
    EXPECT_ST(fxd_view_init_perspective_hfov(&view, 64, 48, 3.14159265358979323846),
              FXD_E_MODEL, "perspective hfov 180 degrees");
    EXPECT_ST(fxd_view_init_perspective(&view, 64, 48, -1.0), FXD_E_MODEL,
              "perspective focal length < 0");
}

/* No library function returns FXD_E_SITING: a stream whose chroma siting
 * differs from the map's is refused by fxd-apply and fxd-cam themselves
 * (exit 4, test_exit_4_mismatch). The text is still the documented one. */
static void test_st_siting(void **state)
{
    (void)state;
    assert_string_equal(fxd_status_str(FXD_E_SITING), row_of(FXD_E_SITING)->msg);
    /* Every siting a Y4M tag names differs from the others. */
    assert_int_not_equal(fxd_y4m_siting(FXD_Y4M_420JPEG), fxd_y4m_siting(FXD_Y4M_420MPEG2));
    assert_int_not_equal(fxd_y4m_siting(FXD_Y4M_420MPEG2), fxd_y4m_siting(FXD_Y4M_420PALDV));
    assert_int_equal(fxd_y4m_siting(FXD_Y4M_MONO), FXD_SITING_NONE);
}

/* A slice-mode window one row short of what the band reads: refused, the
 * output untouched. */
static int st_window_fn(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx;
    *sx = u * 0.5 + 1.0;
    *sy = v * 0.5 + 2.0;
    return 1;
}

static void test_st_window(void **state)
{
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *buf = NULL, *src, *dst;
    size_t len;
    fxd_map m;
    fxd_plan plan;
    const size_t ss[3] = {40, 0, 0}, ds[3] = {32, 0, 0};
    fxd_const_image win;
    fxd_image out;
    uint32_t first, last, k;
    (void)state;
    assert_int_equal(fxd_mapgen_build(32, 32, 40, 40, st_window_fn, NULL, &o, &buf, &len), FXD_OK);
    assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, ss, ds, FXD_KERNEL_SCALAR), FXD_OK);
    assert_int_equal(fxd_plan_band_rows(&plan, 0, 32, &first, &last), FXD_OK);
    assert_true(first < last);
    src = calloc(40, 40);
    dst = malloc(32 * 32);
    assert_non_null(src);
    assert_non_null(dst);
    memset(dst, 0x77, 32 * 32);
    memset(&win, 0, sizeof win);
    win.fmt = out.fmt = FXD_PIX_GRAY8;
    win.width = 40;
    win.height = last - first; /* one row short */
    win.data[0] = src + (size_t)first * 40;
    win.stride[0] = 40;
    out.width = out.height = 32;
    out.data[0] = dst;
    out.stride[0] = 32;
    EXPECT_ST(fxd_plan_run_window(&plan, &win, first, &out, NULL, 0, 32), FXD_E_WINDOW,
              "window missing the band's last row");
    for (k = 0; k < 32u * 32u; k++)
        assert_int_equal(dst[k], 0x77);
    win.height++;
    assert_int_equal(fxd_plan_run_window(&plan, &win, first, &out, NULL, 0, 32), FXD_OK);
    /* a ring whose oldest row is one past the band's first */
    memset(dst, 0x77, 32 * 32);
    win.height = 40;
    win.data[0] = src;
    EXPECT_ST(fxd_plan_run_ring(&plan, &win, first + 1u, &out, NULL, 0, 32), FXD_E_WINDOW,
              "ring lacking the band's first row");
    for (k = 0; k < 32u * 32u; k++)
        assert_int_equal(dst[k], 0x77);
    free(src);
    free(dst);
    free(buf);
}

/* ======================================================================== */
/* Tool exit codes: one test per row                                        */
/* ======================================================================== */

static int g_env_ok;

static const char *P(const char *name)
{
    return tr_p(name);
}

#define run_tool tr_run

/* 1 when the last run's stderr contains `s` (else says what it held). */
static int err_has(const char *s)
{
    return tr_file_has(P("stderr.txt"), s);
}

static int have_tool(const char *name)
{
    char path[TR_PATH_LEN];
    snprintf(path, sizeof path, "%s/%s", tr_suite.bin ? tr_suite.bin : ".", name);
    return access(path, X_OK) == 0;
}

static void spit(const char *path, const void *data, size_t len)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    if (len)
        assert_int_equal(fwrite(data, 1, len, fp), len);
    assert_int_equal(fclose(fp), 0);
}

static void spit_str(const char *path, const char *s)
{
    spit(path, s, strlen(s));
}

/* Tool fixtures, written once: a 48x36 -> 32x24 coord map with C420jpeg
 * chroma ("map.fxdmap"), the same without chroma ("gray.fxdmap"), a
 * 3-frame C420jpeg stream of 48x36 ("in.y4m") and a 48x36 PGM ("in.pgm"). */
#define T_SW 48u
#define T_SH 36u
#define T_OW 32u
#define T_OH 24u

static int tool_coord_fn(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx;
    *sx = 1.3 * u + 3.0;
    *sy = 1.2 * v + 2.5;
    return u > 1.5 || v > 1.5;
}

static void write_tool_map(const char *name, fxd_chroma_siting siting)
{
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *buf = NULL;
    size_t len = 0;
    o.siting = siting;
    o.text = "tool: test_badinput\n";
    assert_int_equal(fxd_mapgen_build(T_OW, T_OH, T_SW, T_SH, tool_coord_fn, NULL, &o, &buf,
                                      &len), FXD_OK);
    assert_int_equal(fxd_file_write_atomic(P(name), buf, len), FXD_OK);
    free(buf);
}

static size_t g_y4m_offs[4], g_y4m_len;
static uint8_t *g_y4m;

static void tool_fixtures(void)
{
    static int done;
    uint8_t pgm[16 + T_SW * T_SH];
    int k;
    if (done)
        return;
    write_tool_map("map.fxdmap", FXD_SITING_CENTER);
    write_tool_map("gray.fxdmap", FXD_SITING_NONE);
    g_y4m = make_y4m(T_SW, T_SH, 0, 3, &g_y4m_len, g_y4m_offs);
    spit(P("in.y4m"), g_y4m, g_y4m_len);
    k = snprintf((char *)pgm, 16, "P5\n%u %u\n255\n", T_SW, T_SH);
    memset(pgm + k, 100, T_SW * T_SH);
    spit(P("in.pgm"), pgm, (size_t)k + T_SW * T_SH);
    done = 1;
}

#define NEED_TOOLS()                                                                   \
    do {                                                                               \
        if (!g_env_ok) {                                                               \
            print_message("skipped: FXD_BIN is not set or the test directory failed\n"); \
            skip();                                                                    \
        }                                                                              \
        tool_fixtures();                                                               \
    } while (0)

/* The output stream holds exactly `n` whole frames, each the in-process
 * remap of input frame k through map.fxdmap. */
static void check_stream_frames(const char *path, unsigned n)
{
    uint8_t *mb = NULL, *ib, *ob, *rb;
    size_t ml = 0;
    fxd_map m;
    FILE *fo = fopen(path, "rb"), *fi = mem_stream(g_y4m, g_y4m_len);
    fxd_y4m_reader ro, ri;
    unsigned k;
    assert_non_null(fo);
    assert_int_equal(fxd_file_read(P("map.fxdmap"), 1u << 20, &mb, &ml), FXD_OK);
    assert_int_equal(fxd_map_open(&m, mb, ml), FXD_OK);
    assert_int_equal(fxd_y4m_reader_open(&ro, fo), FXD_OK);
    assert_int_equal(fxd_y4m_reader_open(&ri, fi), FXD_OK);
    assert_int_equal(ro.hdr.width, T_OW);
    assert_int_equal(ro.hdr.height, T_OH);
    ib = malloc(ri.frame_bytes);
    ob = malloc(ro.frame_bytes);
    rb = malloc(ro.frame_bytes);
    assert_true(ib && ob && rb);
    for (k = 0; k < n; k++) {
        fxd_image si, di;
        fxd_const_image cs;
        assert_int_equal(fxd_y4m_read_frame(&ri, ib), FXD_OK);
        assert_int_equal(fxd_y4m_read_frame(&ro, ob), FXD_OK);
        assert_int_equal(fxd_image_wrap_packed(&si, FXD_PIX_I420, T_SW, T_SH, ib), FXD_OK);
        assert_int_equal(fxd_image_wrap_packed(&di, FXD_PIX_I420, T_OW, T_OH, rb), FXD_OK);
        cs = fxd_image_const(&si);
        assert_int_equal(fxd_remap_frame(&m, &cs, &di, NULL), FXD_OK);
        assert_memory_equal(ob, rb, ro.frame_bytes);
    }
    /* Nothing after the last whole frame, not even a FRAME line. */
    assert_int_equal(fxd_y4m_read_frame(&ro, ob), FXD_E_EOF);
    free(ib);
    free(ob);
    free(rb);
    free(mb);
    fclose(fo);
    fclose(fi);
}

static void test_exit_0_success(void **state)
{
    (void)state;
    NEED_TOOLS();
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "info", P("map.fxdmap"), (char *)NULL), 0);
    assert_true(tr_file_has(P("stdout.txt"), "output: 32x24"));
    assert_int_equal(run_tool(NULL, P("out0.y4m"), "fxd-apply", "-m", P("map.fxdmap"), "-i",
                              P("in.y4m"), (char *)NULL), 0);
    assert_true(err_has("fxd-apply: 3 frames in, 3 frames out"));
    check_stream_frames(P("out0.y4m"), 3);
    /* A device as -o (as /dev/null) is written, never replaced by a file. */
    if (mknod(P("null"), S_IFCHR | 0666, makedev(1, 3)) == 0) {
        struct stat st;
        assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("map.fxdmap"), "-i",
                                  P("in.y4m"), "-o", P("null"), (char *)NULL), 0);
        assert_true(err_has("fxd-apply: 3 frames in, 3 frames out"));
        assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("gray.fxdmap"), "-i",
                                  P("in.pgm"), "-o", P("null"), (char *)NULL), 0);
        assert_int_equal(stat(P("null"), &st), 0);
        assert_true(S_ISCHR(st.st_mode));
        assert_int_equal(unlink(P("null")), 0);
    }
    assert_int_equal(run_tool(NULL, NULL, "fxd-calib", "--help", (char *)NULL), 0);
    assert_true(tr_file_has(P("stdout.txt"), "EXIT CODES"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-bench", "--case", "C", "--only", "gray8-coord-F5",
                              "--impl", "scalar", "--threads", "1", "--frames", "1", "--warmup",
                              "0", "--no-opencv", "--no-accuracy", (char *)NULL), 0);
    if (have_tool("fxd-cam")) {
        assert_int_equal(run_tool(NULL, NULL, "fxd-cam", "--help", (char *)NULL), 0);
        assert_true(tr_file_has(P("stdout.txt"), "8  capture device stalled"));
    }
}

static void test_exit_1_usage(void **state)
{
    static const char *const tools[] = { "fxd-map", "fxd-apply", "fxd-bench", "fxd-calib",
                                         "fxd-cam" };
    size_t i;
    (void)state;
    NEED_TOOLS();
    for (i = 0; i < sizeof tools / sizeof tools[0]; i++) {
        if (!have_tool(tools[i]))
            continue;
        assert_int_equal(run_tool(NULL, NULL, tools[i], "--no-such-flag", (char *)NULL), 1);
        assert_true(err_has("unknown option '--no-such-flag'"));
        assert_true(err_has("--help'."));
    }
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "--src", "12x", "--out", "8x8", "-o",
                              P("u.fxdmap"), (char *)NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-i", P("in.y4m"), (char *)NULL), 1);
    assert_true(err_has("-m MAP is required"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("map.fxdmap"), "--threads", "0",
                              (char *)NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("map.fxdmap"), "-i", P("in.y4m"),
                              P("in.pgm"), "-o", P("u.y4m"), (char *)NULL), 1);
    assert_true(err_has("one input only, but it is given twice: -i '"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("map.fxdmap"), P("in.y4m"),
                              P("in.pgm"), "-o", P("u.y4m"), (char *)NULL), 1);
    assert_true(err_has("in.pgm' are both input arguments"));
    assert_true(access(P("u.y4m"), F_OK) != 0);
    /* a tile plan for a packed 4:2:2 map, made or added: none yet */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "--src", "48x36", "--out", "32x24",
                              "--chroma", "422", "--tile-plan", "16x8", "-o", P("u.fxdmap"),
                              (char *)NULL), 1);
    assert_true(err_has("fxd-map: --tile-plan: packed 4:2:2 maps (--chroma 422) have no tile "
                        "plans yet"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "--src", "48x36", "--out", "32x24",
                              "--chroma", "422", "-o", P("u422.fxdmap"), (char *)NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "tiles", P("u422.fxdmap"), "--tile-plan",
                              "16x8", "-o", P("u.fxdmap"), (char *)NULL), 1);
    assert_true(err_has("fxd-map: --tile-plan: packed 4:2:2 maps (--chroma 422) have no tile "
                        "plans yet"));
    assert_true(access(P("u.fxdmap"), F_OK) != 0);
    assert_int_equal(unlink(P("u422.fxdmap")), 0);
    assert_int_equal(tr_count_entries(tr_suite.dir, 0), 0);
}

static void test_exit_2_map(void **state)
{
    uint8_t *b = NULL;
    size_t len = 0;
    (void)state;
    NEED_TOOLS();
    /* A flipped payload byte: the message carries the status. */
    assert_int_equal(fxd_file_read(P("map.fxdmap"), 1u << 20, &b, &len), FXD_OK);
    b[len - 1] ^= 0x01;
    spit(P("flip.fxdmap"), b, len);
    assert_int_equal(run_tool(P("in.y4m"), P("out2.y4m"), "fxd-apply", "-m", P("flip.fxdmap"),
                              (char *)NULL), 2);
    assert_true(err_has("invalid map: map payload checksum mismatch (status -15)"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "info", P("flip.fxdmap"), (char *)NULL), 2);
    assert_true(err_has("invalid map: map payload checksum mismatch (status -15)"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "emit-c", "m", P("flip.fxdmap"), "-o",
                              P("m.c"), (char *)NULL), 2);
    assert_true(access(P("m.c"), F_OK) != 0);
    /* A tampered sizes field with the CRCs recomputed: the semantic check. */
    b[len - 1] ^= 0x01;
    tu_put32(b + FXD_MAP_OFF_SRC_W, 1);
    tu_map_fix_crc(b, len);
    spit(P("dims.fxdmap"), b, len);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "info", P("dims.fxdmap"), (char *)NULL), 2);
    assert_true(err_has("invalid map: map dimensions out of range (status -16)"));
    /* Truncated, missing. */
    spit(P("cut.fxdmap"), b, len / 2);
    assert_int_equal(run_tool(P("in.y4m"), NULL, "fxd-apply", "-m", P("cut.fxdmap"),
                              (char *)NULL), 2);
    assert_true(err_has("invalid map: map truncated (status -10)"));
    assert_int_equal(run_tool(P("in.y4m"), NULL, "fxd-apply", "-m", P("missing.fxdmap"),
                              (char *)NULL), 2);
    assert_true(err_has("cannot read map: No such file or directory"));
    if (have_tool("fxd-cam")) {
        assert_int_equal(run_tool(NULL, NULL, "fxd-cam", "-m", P("flip.fxdmap"), "-d",
                                  P("in.y4m"), "-o", P("c2.y4m"), (char *)NULL), 2);
        assert_true(err_has("(status -15)"));
    }
    {
        /* Nothing reached stdout (the redirect the test made) for a bad map. */
        size_t n = 1;
        char *t = tr_slurp(P("out2.y4m"), &n);
        assert_non_null(t);
        assert_int_equal(n, 0);
        free(t);
    }
    free(b);
}

/* Exit 3: input unreadable or malformed; the truncated-stream rows. */
static void test_exit_3_input(void **state)
{
    uint8_t buf[256];
    (void)state;
    NEED_TOOLS();
    /* Cut inside frame 3, to stdout: the two whole frames are there. */
    spit(P("cut.y4m"), g_y4m, g_y4m_offs[2] + 6 + 100);
    assert_int_equal(run_tool(P("cut.y4m"), P("out3.y4m"), "fxd-apply", "-m", P("map.fxdmap"),
                              (char *)NULL), 3);
    assert_true(err_has("fxd-apply: stdin: stream truncated inside frame 3: 2 whole frames "
                        "written to stdout"));
    check_stream_frames(P("out3.y4m"), 2);
    /* Cut inside the FRAME line of frame 2. */
    spit(P("cutline.y4m"), g_y4m, g_y4m_offs[1] + 3);
    assert_int_equal(run_tool(NULL, P("out3b.y4m"), "fxd-apply", "-m", P("map.fxdmap"), "-i",
                              P("cutline.y4m"), "-o", "-", (char *)NULL), 3);
    assert_true(err_has("stream truncated inside frame 2: 1 whole frames written to stdout"));
    check_stream_frames(P("out3b.y4m"), 1);
    /* To a file: the frames are discarded and an existing target kept. */
    spit_str(P("keep.y4m"), "old contents\n");
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("map.fxdmap"), "-i", P("cut.y4m"),
                              "-o", P("keep.y4m"), (char *)NULL), 3);
    assert_true(err_has("stream truncated inside frame 3: 2 whole frames were written, then "
                        "discarded: "));
    assert_true(err_has("keep.y4m is left as it was"));
    assert_true(tr_file_has(P("keep.y4m"), "old contents\n"));
    assert_int_equal(tr_count_entries(tr_suite.dir, 0), 0);
    /* Cut inside the stream header. */
    spit(P("cuthdr.y4m"), g_y4m, 12);
    assert_int_equal(run_tool(P("cuthdr.y4m"), P("out3c.y4m"), "fxd-apply", "-m",
                              P("map.fxdmap"), (char *)NULL), 3);
    assert_true(err_has("stdin: bad Y4M stream header: input truncated (status -44)"));
    /* A bad FRAME line after one frame. */
    {
        uint8_t *c = malloc(g_y4m_len);
        assert_non_null(c);
        memcpy(c, g_y4m, g_y4m_len);
        memcpy(c + g_y4m_offs[1], "FRAMX\n", 6);
        spit(P("badframe.y4m"), c, g_y4m_len);
        free(c);
    }
    assert_int_equal(run_tool(P("badframe.y4m"), P("out3d.y4m"), "fxd-apply", "-m",
                              P("map.fxdmap"), (char *)NULL), 3);
    assert_true(err_has("bad FRAME header at frame 2: malformed input (status -42; 1 whole "
                        "frames written)"));
    check_stream_frames(P("out3d.y4m"), 1);
    /* Y4M 4:2:2, a PNM with a bad header, maxval 65535, a bad first byte. */
    spit_str(P("c422.y4m"), "YUV4MPEG2 W48 H36 C422\nFRAME\n");
    assert_int_equal(run_tool(P("c422.y4m"), NULL, "fxd-apply", "-m", P("map.fxdmap"),
                              (char *)NULL), 3);
    assert_true(err_has("Y4M stream not supported"));
    spit_str(P("bad.pgm"), "P5\n48 x36\n255\n");
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("gray.fxdmap"), "-i",
                              P("bad.pgm"), "-o", P("o.pgm"), (char *)NULL), 3);
    assert_true(err_has("cannot decode PGM/PPM image: malformed input (status -42)"));
    memset(buf, 0, sizeof buf);
    memcpy(buf, "P5\n48 36\n65535\n", 15);
    spit(P("deep.pgm"), buf, sizeof buf);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("gray.fxdmap"), "-i",
                              P("deep.pgm"), "-o", P("o.pgm"), (char *)NULL), 3);
    assert_true(err_has("cannot decode PGM/PPM image: feature not supported (status -45)"));
    spit(P("short.pgm"), "P5\n48 36\n255\n\x01\x02", 15);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("gray.fxdmap"), "-i",
                              P("short.pgm"), "-o", P("o.pgm"), (char *)NULL), 3);
    assert_true(err_has("cannot decode PGM/PPM image: input truncated (status -44)"));
    spit_str(P("gif.bin"), "GIF89a");
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("gray.fxdmap"), "-i",
                              P("gif.bin"), "-o", P("o.pgm"), (char *)NULL), 3);
    assert_true(err_has("not a Y4M stream or a PNG, PGM or PPM image (first byte 0x47)"));
    spit(P("empty.bin"), "", 0);
    assert_int_equal(run_tool(P("empty.bin"), NULL, "fxd-apply", "-m", P("gray.fxdmap"),
                              (char *)NULL), 3);
    assert_true(err_has("stdin: input is empty"));
    assert_true(access(P("o.pgm"), F_OK) != 0);
    /* A PNG with a bad chunk CRC. */
    if (fxd_png_available()) {
        fxd_image img;
        uint8_t *png = NULL, px[T_SW * T_SH];
        size_t plen = 0;
        memset(px, 50, sizeof px);
        assert_int_equal(fxd_image_wrap_packed(&img, FXD_PIX_GRAY8, T_SW, T_SH, px), FXD_OK);
        assert_int_equal(fxd_png_encode(&img, &png, &plen), FXD_OK);
        png[29] ^= 0x04u; /* the IHDR CRC */
        spit(P("badcrc.png"), png, plen);
        free(png);
        assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("gray.fxdmap"), "-i",
                                  P("badcrc.png"), "-o", P("o.pgm"), (char *)NULL), 3);
        assert_true(err_has("cannot decode PNG image: malformed input (status -42)"));
    }
    /* The other tools: a lens file that is not one, a CSV that is not one,
     * a capture device that is a regular file. */
    spit_str(P("bad.fxdlens"), "fxdlens 1\nprojection: fisheye-ish\n");
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "--lens", P("bad.fxdlens"), "--out",
                              "16x16", "-o", P("l.fxdmap"), (char *)NULL), 3);
    assert_true(err_has("bad.fxdlens:"));
    spit_str(P("bad.csv"), "this is not a table\n");
    assert_int_equal(run_tool(NULL, NULL, "fxd-calib", P("bad.csv"), "--focal", "7.5mm",
                              (char *)NULL), 3);
    assert_true(err_has("bad.csv"));
    if (have_tool("fxd-cam")) {
        assert_int_equal(run_tool(NULL, NULL, "fxd-cam", "-m", P("map.fxdmap"), "-d",
                                  P("in.y4m"), "-o", P("c3.y4m"), (char *)NULL), 3);
        /* Under qemu-user VIDIOC_QUERYCAP fails with qemu's ENOSYS (it has
         * no V4L2 ioctls), not the kernel's ENOTTY. */
        assert_true(err_has(tr_suite.nrunner == 0 ? "not a V4L2 device"
                                               : "cannot open: Function not implemented"));
        assert_true(access(P("c3.y4m"), F_OK) != 0);
    }
}

/* Exit 4: a frame of the wrong size, a siting mismatch. */
static void test_exit_4_mismatch(void **state)
{
    size_t len;
    uint8_t *b;
    (void)state;
    NEED_TOOLS();
    b = make_y4m(T_SW - 2, T_SH, 0, 2, &len, NULL);
    spit(P("small.y4m"), b, len);
    free(b);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("map.fxdmap"), "-i",
                              P("small.y4m"), "-o", P("o4.y4m"), (char *)NULL), 4);
    assert_true(err_has("fxd-apply: input is 46x36 but the map expects 48x36"));
    assert_true(access(P("o4.y4m"), F_OK) != 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("map.fxdmap"), "-i", P("in.pgm"),
                              "-o", P("o4.pgm"), (char *)NULL), 0);
    {
        uint8_t pgm[32 + 40 * 36];
        int k = snprintf((char *)pgm, 32, "P5\n40 36\n255\n");
        memset(pgm + k, 1, 40 * 36);
        spit(P("small.pgm"), pgm, (size_t)k + 40 * 36);
    }
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("map.fxdmap"), "-i",
                              P("small.pgm"), "-o", P("o4b.pgm"), (char *)NULL), 4);
    assert_true(err_has("input is 40x36 but the map expects 48x36"));
    /* Siting: a C420mpeg2 stream through a jpeg map; a 4:2:0 stream through
     * a map without chroma. */
    b = make_y4m(T_SW, T_SH, 0, 1, &len, NULL);
    {
        char *s = strstr((char *)b, "C420jpeg");
        assert_non_null(s);
        memcpy(s, "C420    ", 8); /* bare C420 counts as jpeg: still fine */
        spit(P("c420.y4m"), b, len);
    }
    free(b);
    assert_int_equal(run_tool(P("c420.y4m"), P("o4c.y4m"), "fxd-apply", "-m", P("map.fxdmap"),
                              (char *)NULL), 0);
    {
        char hdr[96];
        int k = snprintf(hdr, sizeof hdr, "YUV4MPEG2 W%u H%u C420mpeg2\n", T_SW, T_SH);
        spit(P("mpeg2.y4m"), hdr, (size_t)k);
    }
    assert_int_equal(run_tool(P("mpeg2.y4m"), P("o4d.y4m"), "fxd-apply", "-m", P("map.fxdmap"),
                              (char *)NULL), 4);
    assert_true(err_has("stream is C420mpeg2 but the map's chroma siting is jpeg; regenerate "
                        "with fxd-map --chroma mpeg2"));
    assert_int_equal(run_tool(P("in.y4m"), P("o4e.y4m"), "fxd-apply", "-m", P("gray.fxdmap"),
                              (char *)NULL), 4);
    assert_true(err_has("stream is C420jpeg but the map has no chroma plane; regenerate with "
                        "fxd-map --chroma jpeg"));
    /* fxd-map: a --frame whose size is not --src's. */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "--src", "64x64", "--frame",
                              P("in.pgm"), "--center", "auto", "--out", "16x16", "-o",
                              P("f.fxdmap"), (char *)NULL), 4);
    assert_true(access(P("f.fxdmap"), F_OK) != 0);
}

/* Exit 5: output cannot be written; nothing partial is left behind. */
static void test_exit_5_output(void **state)
{
    (void)state;
    NEED_TOOLS();
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("map.fxdmap"), "-i", P("in.y4m"),
                              "-o", P("nodir/o.y4m"), (char *)NULL), 5);
    assert_true(err_has("nodir/o.y4m: cannot write"));
    assert_int_equal(mkdir(P("adir"), 0755), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("gray.fxdmap"), "-i",
                              P("in.pgm"), "-o", P("adir"), (char *)NULL), 5);
    assert_true(err_has("cannot write"));
    assert_int_equal(tr_count_entries(P("adir"), 1), 0);
    if (access("/dev/full", W_OK) == 0) {
        assert_int_equal(run_tool(NULL, "/dev/full", "fxd-apply", "-m", P("map.fxdmap"), "-i",
                                  P("in.y4m"), (char *)NULL), 5);
        assert_true(err_has("stdout: cannot write: No space left on device"));
    }
    if (mknod(P("full"), S_IFCHR | 0666, makedev(1, 7)) == 0) {
        struct stat st;
        assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("gray.fxdmap"), "-i",
                                  P("in.pgm"), "-o", P("full"), (char *)NULL), 5);
        assert_true(err_has("full: cannot write: No space left on device"));
        assert_int_equal(stat(P("full"), &st), 0);
        assert_true(S_ISCHR(st.st_mode));
        assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("map.fxdmap"), "-i",
                                  P("in.y4m"), "-o", P("full"), (char *)NULL), 5);
        assert_int_equal(stat(P("full"), &st), 0);
        assert_true(S_ISCHR(st.st_mode));
        assert_int_equal(unlink(P("full")), 0);
    }
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "--src", "64x64", "--out", "16x16",
                              "-o", P("nodir/m.fxdmap"), (char *)NULL), 5);
    assert_true(err_has("cannot write"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-bench", "--case", "C", "--only",
                              "gray8-coord-F5", "--impl", "scalar", "--threads", "1", "--frames",
                              "1", "--warmup", "0", "--no-opencv", "--no-accuracy", "--json",
                              P("nodir/b.json"), (char *)NULL), 5);
    assert_int_equal(tr_count_entries(tr_suite.dir, 0), 0);
}

/* A 16384 x 16384 mesh map with C420jpeg chroma of a 64 x 64 source: small
 * as a file (s = 6), but fxd-apply's output frame is 384 MiB. */
static void write_huge_mesh(const char *name)
{
    enum { W = 16384, S = 6, GW = W / 64 + 1, CW = W / 2 / 64 + 1 };
    int32_t *v0 = malloc(sizeof(int32_t) * 2u * GW * GW);
    int32_t *v1 = malloc(sizeof(int32_t) * 2u * CW * CW);
    fxd_mesh_plane_desc d0, d1;
    uint8_t *buf = NULL;
    size_t len = 0, i;
    assert_true(v0 && v1);
    for (i = 0; i < 2u * GW * GW; i++)
        v0[i] = 10 << 5;
    for (i = 0; i < 2u * CW * CW; i++)
        v1[i] = 5 << 5;
    d0.step = S;
    d0.vertex_format = FXD_EFMT_VERTEX_S16;
    d0.vertices = v0;
    d0.span_count = NULL;
    d0.spans = NULL;
    d1 = d0;
    d1.vertices = v1;
    assert_int_equal(fxd_mesh_write(W, W, 64, 64, 5, FXD_SITING_CENTER, &d0, &d1, NULL, &buf,
                                    &len), FXD_OK);
    assert_int_equal(fxd_file_write_atomic(P(name), buf, len), FXD_OK);
    free(buf);
    free(v0);
    free(v1);
}

/* Exit 6: out of memory, provoked for real: the address space of the tool
 * is limited (ulimit -v) below its 384 MiB output frame; under ASan, whose
 * shadow memory needs more address space than any such limit, ASan's own
 * allocation limit does it. Not under a cross runner (qemu reserves the
 * guest's address space up front). */
static void test_exit_6_internal(void **state)
{
    const char *runner = getenv("FXD_RUNNER");
    size_t len;
    uint8_t *b;
    char tool[TR_PATH_LEN];
    pid_t pid;
    int rc;
    (void)state;
    NEED_TOOLS();
    if (runner != NULL && runner[0] != '\0') {
        print_message("test_exit_6_internal: skipped under FXD_RUNNER=%s: an address-space "
                      "limit does not apply to the emulated process\n", runner);
        skip();
    }
    write_huge_mesh("huge.fxdmap");
    b = make_y4m(64, 64, 0, 1, &len, NULL);
    spit(P("in64.y4m"), b, len);
    free(b);
    snprintf(tool, sizeof tool, "%s/fxd-apply", tr_suite.bin);
    {
        const char *argv[] = {
            "sh", "-c",
            BI_ASAN ? "ASAN_OPTIONS=allocator_may_return_null=1:max_allocation_size_mb=256 "
                      "exec \"$0\" \"$@\""
                    : "ulimit -v 262144 && exec \"$0\" \"$@\"",
            tool, "-m", P("huge.fxdmap"), "-i", P("in64.y4m"), "-o", P("o6.y4m"), NULL
        };
        pid = tr_spawn(argv, "/dev/null", P("stdout.txt"), P("stderr.txt"));
        rc = tr_wait(pid, 0);
    }
    assert_int_equal(rc, 6);
    assert_true(err_has("fxd-apply: out of memory"));
    assert_true(access(P("o6.y4m"), F_OK) != 0);
    assert_int_equal(tr_count_entries(tr_suite.dir, 0), 0);
    /* Without the limit the same run works (the map itself is fine). */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "info", P("huge.fxdmap"), (char *)NULL), 0);
}

/* ---- fxd-cam with the fake capture device (as test_cam: root, libv4l2's
 * plugin directory bind-mounted in a private mount namespace) ------------- */

static char g_cam_skip[TR_PATH_LEN];
static char g_plug[TR_PATH_LEN];

static int cam_ready(void)
{
    static int checked;
    char fake[TR_PATH_LEN];
    struct stat st;
    if (checked)
        return g_cam_skip[0] == '\0';
    checked = 1;
    if (!have_tool("fxd-cam")) {
        snprintf(g_cam_skip, sizeof g_cam_skip, "fxd-cam is not built (no libv4l2)");
        return 0;
    }
    if (geteuid() != 0 || FXD_V4L2_PLUGIN_DIR[0] == '\0' ||
        stat(FXD_V4L2_PLUGIN_DIR, &st) != 0 || !S_ISDIR(st.st_mode)) {
        snprintf(g_cam_skip, sizeof g_cam_skip, "needs root and libv4l2's plugin directory "
                 "'%s' to mount the fake capture device", FXD_V4L2_PLUGIN_DIR);
        return 0;
    }
    snprintf(fake, sizeof fake, "%.900s/../tests/v4l2fake/fake_capture.so", tr_suite.bin);
    if (access(fake, R_OK) != 0) {
        snprintf(g_cam_skip, sizeof g_cam_skip, "the fake capture plugin %.900s is not built",
                 fake);
        return 0;
    }
    snprintf(g_plug, sizeof g_plug, "%s/plugins", tr_suite.dir);
    if (mkdir(g_plug, 0755) != 0)
        return 0;
    {
        size_t n;
        char *so = tr_slurp(fake, &n);
        char dst[TR_PATH_LEN + 32];
        snprintf(dst, sizeof dst, "%s/fake_capture.so", g_plug);
        if (so == NULL || fxd_file_write_atomic(dst, so, n) != FXD_OK) {
            free(so);
            snprintf(g_cam_skip, sizeof g_cam_skip, "cannot copy the fake plugin");
            return 0;
        }
        free(so);
    }
    {
        const char *argv[] = { "unshare", "-m", "sh", "-c",
                               "mount --bind \"$0\" " FXD_V4L2_PLUGIN_DIR, g_plug, NULL };
        if (tr_wait(tr_spawn(argv, "/dev/null", P("stdout.txt"), P("stderr.txt")), 0) != 0) {
            snprintf(g_cam_skip, sizeof g_cam_skip, "unshare -m / mount --bind does not work");
            return 0;
        }
    }
    return 1;
}

/* fxd-cam (under the runner, if any) on fake device `dev` (a file of
 * "FXDFAKE" header lines). */
static int run_cam(const char *dev_lines, const char *out, const char *timeout)
{
    char tool[TR_PATH_LEN];
    const char *argv[40];
    int n = 0;
    spit_str(P("cam.dev"), dev_lines);
    argv[n++] = "unshare";
    argv[n++] = "-m";
    argv[n++] = "sh";
    argv[n++] = "-c";
    argv[n++] = "mount --bind \"$0\" " FXD_V4L2_PLUGIN_DIR " && exec \"$@\"";
    argv[n++] = g_plug;
    n = tr_tool_argv(&tr_suite, argv, n, tool, "fxd-cam");
    argv[n++] = "-m";
    argv[n++] = P("map.fxdmap");
    argv[n++] = "-d";
    argv[n++] = P("cam.dev");
    argv[n++] = "-o";
    argv[n++] = out;
    argv[n++] = timeout ? "--timeout" : NULL;
    argv[n++] = timeout;
    argv[n] = NULL;
    return tr_wait(tr_spawn(argv, "/dev/null", P("stdout.txt"), P("stderr.txt")),
                   120000 * tr_slowdown(&tr_suite));
}

#define NEED_CAM()                                                               \
    do {                                                                         \
        NEED_TOOLS();                                                            \
        if (!cam_ready()) {                                                      \
            print_message("skipped: %s (test_cam covers the row where it can)\n", \
                          g_cam_skip);                                           \
            skip();                                                              \
        }                                                                        \
    } while (0)

static void cam_dev(char *buf, size_t n, const char *fault)
{
    snprintf(buf, n, "FXDFAKE\nformats=NV12,YUYV\nsize=%ux%u\ny4m=%s\n%s\n", T_SW, T_SH,
             P("in.y4m"), fault);
}

/* Exit 7: the device fails mid-stream (ENODEV from VIDIOC_DQBUF after 2
 * frames); the whole frames written are kept and counted. */
static void test_exit_7_device(void **state)
{
    char dev[TR_PATH_LEN + 128];
    (void)state;
    NEED_CAM();
    cam_dev(dev, sizeof dev, "fail_at=2 errno=19");
    assert_int_equal(run_cam(dev, P("c7.y4m"), NULL), 7);
    assert_true(err_has("device failed or vanished: VIDIOC_DQBUF: No such device"));
    assert_true(err_has("2 whole frames written"));
    {
        FILE *fp = fopen(P("c7.y4m"), "rb");
        fxd_y4m_reader r;
        uint8_t *fr;
        unsigned n = 0;
        assert_non_null(fp);
        assert_int_equal(fxd_y4m_reader_open(&r, fp), FXD_OK);
        fr = malloc(r.frame_bytes);
        assert_non_null(fr);
        while (fxd_y4m_read_frame(&r, fr) == FXD_OK)
            n++;
        assert_int_equal(n, 2);
        free(fr);
        fclose(fp);
    }
}

/* Exit 8: the device stops delivering frames after 1 (no timing asserted:
 * only the exit code, the message and the frame kept). --timeout 100, or
 * tr_slowdown() times that under a runner, where one emulated frame alone
 * can use up the native deadline. */
static void test_exit_8_stall(void **state)
{
    char dev[TR_PATH_LEN + 128], ms[16], msg[64];
    (void)state;
    NEED_CAM();
    snprintf(ms, sizeof ms, "%d", 100 * tr_slowdown(&tr_suite));
    snprintf(msg, sizeof msg, "device stalled: no frame for %s ms", ms);
    cam_dev(dev, sizeof dev, "stall_at=1");
    assert_int_equal(run_cam(dev, P("c8.y4m"), ms), 8);
    assert_true(err_has(msg));
    assert_true(access(P("c8.y4m"), F_OK) == 0);
}

/* ---- Random tampering: whatever a map says, nothing leaves the source ------------ */

/* Deterministic random edits of 1 to 4 bytes after the header (descriptors,
 * entries, vertices, spans, text), CRCs recomputed: fxd_map_open answers
 * FXD_OK or one of the documented map codes, and an accepted map remaps
 * a source held in an allocation of exactly its size (so an over-read is
 * an ASan error) into a guarded output whose canaries stay intact. */
static void test_map_random_tampering(void **state)
{
    tu_rng r;
    unsigned iter, accepted = 0;
    (void)state;
    tu_rng_seed(&r, 0xBAD1);
    for (iter = 0; iter < 6000; iter++) {
        int f = (int)tu_rng_below(&r, FX_COUNT), st;
        size_t len = g_fx[f].len;
        uint8_t *b = tu_aligned_copy(g_fx[f].b, len);
        unsigned k, n = 1 + tu_rng_below(&r, 4);
        fxd_map m;
        for (k = 0; k < n; k++) {
            size_t off = FXD_MAP_HEADER_SIZE +
                         tu_rng_below(&r, (uint32_t)(len - FXD_MAP_HEADER_SIZE));
            switch (tu_rng_below(&r, 4)) {
            case 0: b[off] ^= (uint8_t)(1u << tu_rng_below(&r, 8)); break;
            case 1: b[off] = 0xFF; break;
            case 2: b[off] = 0; break;
            default: b[off] = (uint8_t)(b[off] + 1u); break;
            }
        }
        tu_map_fix_crc(b, len);
        st = fxd_map_open(&m, b, len);
        if (st != FXD_OK) {
            if (row_of(st) == NULL && !(st <= -10 && st >= -39))
                fail_msg("tampered %s: undocumented status %d", k_fx_name[f], st);
            free(b);
            continue;
        }
        accepted++;
        {
            fxd_pixfmt fmt = m.chroma.type != 0 ? FXD_PIX_I420 : FXD_PIX_GRAY8;
            size_t ssz = fxd_image_packed_size(fmt, m.src_width, m.src_height);
            uint8_t *sbuf = malloc(ssz);
            fxd_image si;
            fxd_const_image cs;
            tu_image dst;
            assert_non_null(sbuf);
            memset(sbuf, 0x3C, ssz);
            assert_int_equal(fxd_image_wrap_packed(&si, fmt, m.src_width, m.src_height, sbuf),
                             FXD_OK);
            cs = fxd_image_const(&si);
            tu_image_alloc(&dst, fmt, m.out_width, m.out_height, 3);
            assert_int_equal(fxd_remap_frame(&m, &cs, &dst.img, NULL), FXD_OK);
            assert_true(tu_image_guards_ok(&dst));
            tu_image_free(&dst);
            free(sbuf);
        }
        free(b);
    }
    print_message("test_map_random_tampering: %u of 6000 tampered maps accepted and remapped\n",
                  accepted);
}

/* ---- docs/errors.md ------------------------------------------------------------ */

static char *read_doc(const char *name)
{
    static const char *const pre[] = { "", "../", "../../", "../../../" };
    char path[256];
    size_t i;
    for (i = 0; i < sizeof pre / sizeof pre[0]; i++) {
        char *t;
        snprintf(path, sizeof path, "%sdocs/%s", pre[i], name);
        t = tr_slurp(path, NULL);
        if (t != NULL)
            return t;
    }
    return NULL;
}

/* Every status row: its line names the code, the message and its test;
 * every exit row names its test. */
static void test_docs_rows(void **state)
{
    char *doc = read_doc("errors.md");
    size_t i;
    static const char *const exits[] = { "test_exit_0_success", "test_exit_1_usage",
                                         "test_exit_2_map", "test_exit_3_input",
                                         "test_exit_4_mismatch", "test_exit_5_output",
                                         "test_exit_6_internal", "test_exit_7_device",
                                         "test_exit_8_stall" };
    (void)state;
    if (doc == NULL) {
        print_message("test_docs_rows: docs/errors.md not found from the working directory\n");
        skip();
    }
    for (i = 0; i < N_ROWS; i++) {
        char name[64], msg[128];
        const char *p, *eol;
        snprintf(name, sizeof name, "| `%s` |", k_rows[i].name);
        p = strstr(doc, name);
        if (p == NULL)
            fail_msg("docs/errors.md has no row for %s", k_rows[i].name);
        eol = strchr(p, '\n');
        snprintf(msg, sizeof msg, "\"%s\"", k_rows[i].msg);
        {
            size_t n = eol ? (size_t)(eol - p) : strlen(p);
            char *line = malloc(n + 1);
            assert_non_null(line);
            memcpy(line, p, n);
            line[n] = '\0';
            if (strstr(line, msg) == NULL)
                fail_msg("row %s lacks the message %s", k_rows[i].name, msg);
            if (strstr(line, k_rows[i].test) == NULL)
                fail_msg("row %s does not name %s", k_rows[i].name, k_rows[i].test);
            free(line);
        }
        assert_string_equal(fxd_status_str(k_rows[i].code), k_rows[i].msg);
    }
    for (i = 0; i < sizeof exits / sizeof exits[0]; i++)
        if (strstr(doc, exits[i]) == NULL)
            fail_msg("docs/errors.md does not name %s", exits[i]);
    free(doc);
}

/* ---- Setup ------------------------------------------------------------------------ */

static int setup(void **state)
{
    (void)state;
    g_fx[FX_U16] = make_dense(FXD_KIND_COORD, 5, FXD_EFMT_COORD_U16, FXD_SITING_CENTER);
    g_fx[FX_U24] = make_dense(FXD_KIND_COORD, 8, FXD_EFMT_COORD_U24, FXD_SITING_CENTER);
    g_fx[FX_WEIGHTS] = make_dense(FXD_KIND_WEIGHTS, 6, 0, FXD_SITING_CENTER);
    g_fx[FX_MESH] = make_mesh();
    g_fx[FX_GRAY] = make_dense(FXD_KIND_COORD, 5, FXD_EFMT_COORD_U16, FXD_SITING_NONE);
    g_env_ok = tr_suite_setup("fxd_test_badinput") == 0 && tr_suite.bin != NULL;
    return 0;
}

static int teardown(void **state)
{
    int f;
    for (f = 0; f < FX_COUNT; f++)
        free(g_fx[f].b);
    free(g_y4m);
    return tr_suite_teardown(state);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_st_ok),
        cmocka_unit_test(test_st_arg),
        cmocka_unit_test(test_st_size),
        cmocka_unit_test(test_st_format),
        cmocka_unit_test(test_st_align),
        cmocka_unit_test(test_st_stride),
        cmocka_unit_test(test_st_overflow),
        cmocka_unit_test(test_st_map_truncated),
        cmocka_unit_test(test_st_map_magic),
        cmocka_unit_test(test_st_map_version),
        cmocka_unit_test(test_st_map_header),
        cmocka_unit_test(test_st_map_header_crc),
        cmocka_unit_test(test_st_map_crc),
        cmocka_unit_test(test_st_map_dims),
        cmocka_unit_test(test_st_map_section_table),
        cmocka_unit_test(test_st_map_section_bounds),
        cmocka_unit_test(test_st_map_section_unknown),
        cmocka_unit_test(test_st_map_section_param),
        cmocka_unit_test(test_st_map_section_dup),
        cmocka_unit_test(test_st_map_no_luma),
        cmocka_unit_test(test_st_map_chroma),
        cmocka_unit_test(test_st_map_bounds),
        cmocka_unit_test(test_st_map_weights),
        cmocka_unit_test(test_st_map_entry),
        cmocka_unit_test(test_st_map_text),
        cmocka_unit_test(test_st_map_mesh_step),
        cmocka_unit_test(test_st_map_mesh_grid),
        cmocka_unit_test(test_st_map_mesh_vertex),
        cmocka_unit_test(test_st_map_span_range),
        cmocka_unit_test(test_st_map_span_order),
        cmocka_unit_test(test_st_map_span_index),
        cmocka_unit_test(test_st_map_mesh_spans),
        cmocka_unit_test(test_st_nomem),
        cmocka_unit_test(test_st_io),
        cmocka_unit_test(test_st_parse),
        cmocka_unit_test(test_st_eof),
        cmocka_unit_test(test_st_truncated),
        cmocka_unit_test(test_st_unsupported),
        cmocka_unit_test(test_st_model),
        cmocka_unit_test(test_st_siting),
        cmocka_unit_test(test_st_window),
        cmocka_unit_test(test_exit_0_success),
        cmocka_unit_test(test_exit_1_usage),
        cmocka_unit_test(test_exit_2_map),
        cmocka_unit_test(test_exit_3_input),
        cmocka_unit_test(test_exit_4_mismatch),
        cmocka_unit_test(test_exit_5_output),
        cmocka_unit_test(test_exit_6_internal),
        cmocka_unit_test(test_exit_7_device),
        cmocka_unit_test(test_exit_8_stall),
        cmocka_unit_test(test_map_random_tampering),
        cmocka_unit_test(test_docs_rows),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
