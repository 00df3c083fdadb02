/*
 * test_mapfile.c - the map parser: one status per validation failure (with
 * the CRCs recomputed after tampering, so only the check under test stands
 * in the way), truncation at every length, alignment, read-only in-place
 * use, and the worked example of docs/mapfile.md against the writer.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "common/testutil.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"

/* A smooth, fully valid coordinate function: a shrink with an offset. */
static int shrink(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx;
    *sx = 0.75 * u + 0.6;
    *sy = 0.8 * v + 0.3;
    return 1;
}

/* Same, but the top-left output pixel is invalid. */
static int shrink_hole(void *ctx, double u, double v, double *sx, double *sy)
{
    if (u < 0.5 && v < 0.5)
        return 0;
    return shrink(ctx, u, v, sx, sy);
}

static uint8_t *make_map(fxd_map_kind kind, fxd_chroma_siting siting, const char *text,
                         size_t *len)
{
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *buf = NULL, *copy;
    o.kind = kind;
    o.frac_bits = kind == FXD_KIND_WEIGHTS ? 6u : 8u;
    o.siting = siting;
    o.text = text;
    assert_int_equal(fxd_mapgen_build(6, 4, 8, 6, shrink_hole, NULL, &o, &buf, len), FXD_OK);
    copy = tu_aligned_copy(buf, *len);
    free(buf);
    return copy;
}

static int open_status(const uint8_t *buf, size_t len)
{
    fxd_map m;
    return fxd_map_open(&m, buf, len);
}

#define SECT(i) (FXD_MAP_HEADER_SIZE + (i) * FXD_MAP_SECTION_ENTRY_SIZE)

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* A tampering: offset, width, value; fix CRCs; expected status. */
typedef struct tamper {
    const char *what;
    uint32_t off;
    unsigned bytes;
    uint32_t value;
    int fix_crc;
    int expect;
} tamper;

static void apply_tampers(const tamper *t, size_t n, fxd_map_kind kind)
{
    size_t len, i;
    uint8_t *base = make_map(kind, FXD_SITING_CENTER, "tool: test\n", &len);
    assert_int_equal(open_status(base, len), FXD_OK);
    for (i = 0; i < n; i++) {
        uint8_t *b = tu_aligned_copy(base, len);
        int st;
        if (t[i].bytes == 1)
            b[t[i].off] = (uint8_t)t[i].value;
        else if (t[i].bytes == 2)
            tu_put16(b + t[i].off, t[i].value);
        else
            tu_put32(b + t[i].off, t[i].value);
        if (t[i].fix_crc)
            tu_map_fix_crc(b, len);
        st = open_status(b, len);
        if (st != t[i].expect)
            print_error("%s: got %s (%d), want %s (%d)\n", t[i].what, fxd_status_str(st), st,
                        fxd_status_str(t[i].expect), t[i].expect);
        assert_int_equal(st, t[i].expect);
        free(b);
    }
    free(base);
}

static void test_header_fields(void **state)
{
    const tamper t[] = {
        {"magic", 1, 1, 'f', 0, FXD_E_MAP_MAGIC},
        {"version major", FXD_MAP_OFF_VMAJOR, 2, 2, 1, FXD_E_MAP_VERSION},
        {"version minor is accepted", FXD_MAP_OFF_VMINOR, 2, 7, 1, FXD_OK},
        {"header crc", FXD_MAP_OFF_HEADER_CRC, 1, 0x5A, 0, FXD_E_MAP_HEADER_CRC},
        {"out width changed, crc not fixed", FXD_MAP_OFF_OUT_W, 4, 7, 0, FXD_E_MAP_HEADER_CRC},
        {"header size", FXD_MAP_OFF_HSIZE, 4, 65, 1, FXD_E_MAP_HEADER},
        {"reserved byte", FXD_MAP_OFF_RESERVED0 + 1, 1, 1, 1, FXD_E_MAP_HEADER},
        {"flags", FXD_MAP_OFF_FLAGS, 4, 1, 1, FXD_E_MAP_HEADER},
        {"reserved word", FXD_MAP_OFF_RESERVED1, 4, 1, 1, FXD_E_MAP_HEADER},
        {"siting", FXD_MAP_OFF_SITING, 1, 4, 1, FXD_E_MAP_HEADER},
        {"file size below header", FXD_MAP_OFF_FSIZE, 4, 10, 1, FXD_E_MAP_HEADER},
        {"file size beyond buffer", FXD_MAP_OFF_FSIZE, 4, 1u << 20, 1, FXD_E_MAP_TRUNCATED},
        {"payload crc", FXD_MAP_OFF_PAYLOAD_CRC, 1, 0x33, 0, FXD_E_MAP_HEADER_CRC},
        {"out width 0", FXD_MAP_OFF_OUT_W, 4, 0, 1, FXD_E_MAP_DIMS},
        {"out height huge", FXD_MAP_OFF_OUT_H, 4, FXD_MAX_DIM + 1, 1, FXD_E_MAP_DIMS},
        {"src width 1", FXD_MAP_OFF_SRC_W, 4, 1, 1, FXD_E_MAP_DIMS},
        {"src height huge", FXD_MAP_OFF_SRC_H, 4, 0x80000000u, 1, FXD_E_MAP_DIMS},
        {"no sections", FXD_MAP_OFF_NSECT, 4, 0, 1, FXD_E_MAP_SECTION_TABLE},
        {"too many sections", FXD_MAP_OFF_NSECT, 4, FXD_MAX_SECTIONS + 1, 1, FXD_E_MAP_SECTION_TABLE},
        {"table count overflows file", FXD_MAP_OFF_NSECT, 4, 60, 1, FXD_E_MAP_SECTION_TABLE},
        {"table inside header", FXD_MAP_OFF_SECT_OFF, 4, 32, 1, FXD_E_MAP_SECTION_TABLE},
        {"table misaligned", FXD_MAP_OFF_SECT_OFF, 4, 66, 1, FXD_E_MAP_SECTION_TABLE},
        {"table beyond file", FXD_MAP_OFF_SECT_OFF, 4, 0xFFFFFFF0u, 1, FXD_E_MAP_SECTION_TABLE},
    };
    (void)state;
    apply_tampers(t, sizeof t / sizeof t[0], FXD_KIND_COORD);
}

static void test_section_fields(void **state)
{
    const tamper t[] = {
        {"section misaligned", SECT(0) + FXD_MAP_SOFF_OFFSET, 4, 0xA8, 1, FXD_E_MAP_SECTION_BOUNDS},
        {"section over the table", SECT(0) + FXD_MAP_SOFF_OFFSET, 4, 64, 1, FXD_E_MAP_SECTION_BOUNDS},
        {"section beyond file", SECT(2) + FXD_MAP_SOFF_SIZE, 4, 0xFFFFFFF0u, 1, FXD_E_MAP_SECTION_BOUNDS},
        {"sections overlap", SECT(1) + FXD_MAP_SOFF_OFFSET, 4, 0xA0, 1, FXD_E_MAP_SECTION_BOUNDS},
        {"unknown flag bit", SECT(0) + FXD_MAP_SOFF_FLAGS, 2, 3, 1, FXD_E_MAP_SECTION_PARAM},
        {"reserved word", SECT(0) + FXD_MAP_SOFF_RESERVED, 4, 1, 1, FXD_E_MAP_SECTION_PARAM},
        {"plane 2", SECT(0) + FXD_MAP_SOFF_PLANE, 2, 2, 1, FXD_E_MAP_SECTION_PARAM},
        {"frac 4", SECT(0) + FXD_MAP_SOFF_FRAC, 1, 4, 1, FXD_E_MAP_SECTION_PARAM},
        {"frac 9", SECT(0) + FXD_MAP_SOFF_FRAC, 1, 9, 1, FXD_E_MAP_SECTION_PARAM},
        {"weight bits on coord", SECT(0) + FXD_MAP_SOFF_WBITS, 1, 16, 1, FXD_E_MAP_SECTION_PARAM},
        {"entry format", SECT(0) + FXD_MAP_SOFF_EFMT, 1, 3, 1, FXD_E_MAP_SECTION_PARAM},
        {"entry size", SECT(0) + FXD_MAP_SOFF_ESIZE, 1, 6, 1, FXD_E_MAP_SECTION_PARAM},
        {"width", SECT(0) + FXD_MAP_SOFF_WIDTH, 4, 5, 1, FXD_E_MAP_SECTION_PARAM},
        {"height", SECT(1) + FXD_MAP_SOFF_HEIGHT, 4, 3, 1, FXD_E_MAP_SECTION_PARAM},
        {"size", SECT(0) + FXD_MAP_SOFF_SIZE, 4, 92, 1, FXD_E_MAP_SECTION_PARAM},
        {"text with params", SECT(2) + FXD_MAP_SOFF_WIDTH, 4, 1, 1, FXD_E_MAP_SECTION_PARAM},
        {"two full planes", SECT(1) + FXD_MAP_SOFF_PLANE, 2, 0, 1, FXD_E_MAP_SECTION_DUP},
        {"chroma plane of full size", SECT(0) + FXD_MAP_SOFF_PLANE, 2, 1, 1, FXD_E_MAP_SECTION_PARAM},
        {"siting none with chroma", FXD_MAP_OFF_SITING, 1, 0, 1, FXD_E_MAP_CHROMA},
    };
    (void)state;
    apply_tampers(t, sizeof t / sizeof t[0], FXD_KIND_COORD);
}

/* Sections of a later minor version: skipped unless marked critical. */
static void test_unknown_sections(void **state)
{
    size_t len;
    uint8_t *b = make_map(FXD_KIND_COORD, FXD_SITING_CENTER, "x: y\n", &len);
    fxd_map m;
    (void)state;
    /* the text section becomes an optional unknown type */
    tu_put32(b + SECT(2) + FXD_MAP_SOFF_TYPE, 1000);
    tu_map_fix_crc(b, len);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_OK);
    assert_null(m.text);
    tu_put16(b + SECT(2) + FXD_MAP_SOFF_FLAGS, FXD_MAP_SECT_CRITICAL);
    tu_map_fix_crc(b, len);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_E_MAP_SECTION_UNKNOWN);
    /* the full-resolution map becomes an optional unknown type */
    tu_put16(b + SECT(2) + FXD_MAP_SOFF_FLAGS, 0);
    tu_put32(b + SECT(0) + FXD_MAP_SOFF_TYPE, 1000);
    tu_put16(b + SECT(0) + FXD_MAP_SOFF_FLAGS, 0);
    tu_map_fix_crc(b, len);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_E_MAP_NO_LUMA);
    free(b);
}

/* Entries: bounds, malformed markers, weight sums; text bytes. */
static void test_entries(void **state)
{
    size_t len;
    uint8_t *base = make_map(FXD_KIND_COORD, FXD_SITING_CENTER, "tool: test\n", &len);
    uint32_t e0 = get32(base + SECT(0) + FXD_MAP_SOFF_OFFSET);
    uint32_t c0 = get32(base + SECT(1) + FXD_MAP_SOFF_OFFSET);
    uint32_t t0 = get32(base + SECT(2) + FXD_MAP_SOFF_OFFSET);
    const tamper t[] = {
        {"first entry is the invalid marker", e0, 4, 0xFFFFFFFFu, 1, FXD_OK},
        {"x block leaves the source", e0 + 4, 2, 7u << 8, 1, FXD_E_MAP_BOUNDS},
        {"x last valid", e0 + 4, 2, (7u << 8) - 1u, 1, FXD_OK},
        {"y block leaves the source", e0 + 6, 2, 5u << 8, 1, FXD_E_MAP_BOUNDS},
        {"payload byte flipped", t0, 1, 'X', 0, FXD_E_MAP_CRC},
        {"chroma y leaves its plane", c0 + 6, 2, 3u << 8, 1, FXD_E_MAP_BOUNDS},
        {"partial marker", e0 + 4, 2, 0xFFFF, 1, FXD_E_MAP_ENTRY},
        {"partial marker y", e0 + 2, 2, 0x0100, 1, FXD_E_MAP_ENTRY},
        {"text control byte", t0 + 1, 1, 0x01, 1, FXD_E_MAP_TEXT},
        {"text tab and utf-8 ok", t0 + 1, 1, 0xC3, 1, FXD_OK},
    };
    (void)state;
    free(base);
    apply_tampers(t, sizeof t / sizeof t[0], FXD_KIND_COORD);
}

static void test_weight_entries(void **state)
{
    size_t len;
    uint8_t *base = make_map(FXD_KIND_WEIGHTS, FXD_SITING_CENTER, "tool: test\n", &len);
    uint32_t e0 = get32(base + SECT(0) + FXD_MAP_SOFF_OFFSET);
    uint32_t w = get32(base + e0 + 12 + 4) & 0xFFFFu;
    const tamper t[] = {
        {"weights sum off by one", e0 + 12 + 4, 2, w + 1u, 1, FXD_E_MAP_WEIGHTS},
        {"weights marker with weight", e0 + 4, 2, 1, 1, FXD_E_MAP_ENTRY},
        {"weights x0 leaves the source", e0 + 12, 2, 7, 1, FXD_E_MAP_BOUNDS},
        {"weights frac 8", SECT(0) + FXD_MAP_SOFF_FRAC, 1, 8, 1, FXD_E_MAP_SECTION_PARAM},
        {"weights bits not 2F", SECT(0) + FXD_MAP_SOFF_WBITS, 1, 11, 1, FXD_E_MAP_SECTION_PARAM},
    };
    (void)state;
    assert_int_equal(open_status(base, len), FXD_OK);
    free(base);
    apply_tampers(t, sizeof t / sizeof t[0], FXD_KIND_WEIGHTS);
}

/* Every length short of the file is FXD_E_MAP_TRUNCATED; extra bytes are fine. */
static void test_truncated_every_length(void **state)
{
    size_t len, n;
    uint8_t *b = make_map(FXD_KIND_COORD, FXD_SITING_LEFT, "tool: test\n", &len);
    uint8_t *big;
    (void)state;
    for (n = 0; n < len; n++) {
        uint8_t *c = tu_aligned_copy(b, n);
        int st = open_status(c, n);
        if (st != FXD_E_MAP_TRUNCATED)
            print_error("length %zu: %s\n", n, fxd_status_str(st));
        assert_int_equal(st, FXD_E_MAP_TRUNCATED);
        free(c);
    }
    big = calloc(1, len + 100);
    memcpy(big, b, len);
    free(b);
    b = tu_aligned_copy(big, len + 100);
    assert_int_equal(open_status(b, len + 100), FXD_OK);
    free(big);
    free(b);
}

static void test_arguments_and_alignment(void **state)
{
    size_t len;
    uint8_t *b = make_map(FXD_KIND_COORD, FXD_SITING_NONE, NULL, &len);
    uint8_t *mis;
    fxd_map m;
    fxd_map_section s;
    (void)state;
    assert_int_equal(fxd_map_open(NULL, b, len), FXD_E_ARG);
    assert_int_equal(fxd_map_open(&m, NULL, len), FXD_E_ARG);
    mis = malloc(len + FXD_MAP_ALIGN);
    {
        uint8_t *p = mis;
        while (((uintptr_t)p % FXD_MAP_ALIGN) != 1u)
            p++;
        memcpy(p, b, len);
        assert_int_equal(fxd_map_open(&m, p, len), FXD_E_ALIGN);
        assert_null(m.base);
    }
    free(mis);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_OK);
    assert_int_equal(m.section_count, 1);
    assert_int_equal(fxd_map_section_get(&m, 0, &s), FXD_OK);
    assert_int_equal(s.type, FXD_SECT_COORD);
    assert_int_equal(s.width, 6);
    assert_int_equal(s.frac_bits, 8);
    assert_int_equal(fxd_map_section_get(&m, 1, &s), FXD_E_ARG);
    assert_int_equal(fxd_map_entry_size(FXD_EFMT_COORD_U24), 6);
    assert_int_equal(fxd_map_entry_size(77), 0);
    free(b);
}

/* A map in read-only memory is validated and used where it lies. */
static void test_read_only_in_place(void **state)
{
    size_t len, pg = (size_t)sysconf(_SC_PAGESIZE), maplen;
    uint8_t *b = make_map(FXD_KIND_COORD, FXD_SITING_CENTER, "ro: yes\n", &len);
    uint8_t *ro;
    fxd_map m;
    uint8_t src[8 * 6 + 2 * 4 * 3], dst[6 * 4 + 2 * 3 * 2];
    fxd_image si, di;
    fxd_const_image cs;
    unsigned i;
    (void)state;
    maplen = (len + pg - 1) / pg * pg;
    ro = mmap(NULL, maplen, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    assert_true(ro != MAP_FAILED);
    memcpy(ro, b, len);
    assert_int_equal(mprotect(ro, maplen, PROT_READ), 0);
    assert_int_equal(fxd_map_open(&m, ro, len), FXD_OK);
    assert_ptr_equal(m.base, ro);
    assert_true(m.full.entries > ro && m.full.entries < ro + len);
    assert_true(m.chroma.entries > m.full.entries && m.chroma.entries < ro + len);
    assert_true((const uint8_t *)m.text > ro && (const uint8_t *)m.text < ro + len);
    assert_int_equal(m.text_len, 8);
    for (i = 0; i < sizeof src; i++)
        src[i] = (uint8_t)(i * 7u);
    assert_int_equal(fxd_image_wrap_packed(&si, FXD_PIX_I420, 8, 6, src), FXD_OK);
    assert_int_equal(fxd_image_wrap_packed(&di, FXD_PIX_I420, 6, 4, dst), FXD_OK);
    cs = fxd_image_const(&si);
    assert_int_equal(fxd_remap_frame(&m, &cs, &di, NULL), FXD_OK);
    assert_int_equal(dst[0], 16); /* the hole */
    assert_int_equal(munmap(ro, maplen), 0);
    free(b);
}

static void test_crc32_known_values(void **state)
{
    (void)state;
    assert_int_equal(fxd_crc32(0, "123456789", 9), 0xCBF43926u);
    assert_int_equal(fxd_crc32(0, "", 0), 0);
    assert_int_equal(fxd_crc32(fxd_crc32(0, "1234", 4), "56789", 5), 0xCBF43926u);
}

/* ---- The worked example of docs/mapfile.md ------------------------------ */

/* The example: a 2x2 output from a 4x3 source, F = 5, coordinate kind with
 * u16 entries; output pixel (0,0) has no source. */
static int example_fn(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx;
    if (u == 0 && v == 0)
        return 0;
    *sx = 1.25 * u + 0.5;
    *sy = v + 0.25;
    return 1;
}

static void test_worked_example(void **state)
{
    uint8_t doc[512], *buf;
    size_t n, len;
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    fxd_map m;
    (void)state;
    o.frac_bits = 5;
    o.text = "made: example\n";
    assert_int_equal(fxd_mapgen_build(2, 2, 4, 3, example_fn, NULL, &o, &buf, &len), FXD_OK);
    n = tu_doc_hexdump("<!-- example-begin -->", "<!-- example-end -->", doc, sizeof doc);
    if (n != len || memcmp(doc, buf, len) != 0) {
        size_t i;
        print_error("writer output (%zu bytes) differs from docs/mapfile.md (%zu bytes):\n", len, n);
        for (i = 0; i < len; i++)
            print_error("%02x%s", buf[i], i % 16 == 15 ? "\n" : " ");
        print_error("\n");
    }
    assert_int_equal(n, len);
    assert_memory_equal(doc, buf, len);
    assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
    free(buf);
}

/* ---- 4:2:2 chroma planes ----------------------------------------------------
 * Siting FXD_SITING_422 (0x12) with a plane 2 chroma section of ceil(W/2)
 * x H entries reading ceil(sw/2) x sh; plane ids and sitings must agree:
 * plane 1 in a 4:2:2 map is FXD_E_MAP_CHROMA_PLANE, plane 2 elsewhere the
 * invalid plane it always was (FXD_E_MAP_SECTION_PARAM). */
static void tamper_map(const uint8_t *base, size_t len, const tamper *t, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        uint8_t *b = tu_aligned_copy(base, len);
        int st;
        if (t[i].bytes == 1)
            b[t[i].off] = (uint8_t)t[i].value;
        else if (t[i].bytes == 2)
            tu_put16(b + t[i].off, t[i].value);
        else
            tu_put32(b + t[i].off, t[i].value);
        if (t[i].fix_crc)
            tu_map_fix_crc(b, len);
        st = open_status(b, len);
        if (st != t[i].expect)
            print_error("%s: got %s (%d), want %s (%d)\n", t[i].what, fxd_status_str(st), st,
                        fxd_status_str(t[i].expect), t[i].expect);
        assert_int_equal(st, t[i].expect);
        free(b);
    }
}

static void test_chroma422(void **state)
{
    const tamper dense[] = {
        {"4:2:2 map opens", FXD_MAP_OFF_VMINOR, 2, 0, 1, FXD_OK},
        /* plane 2 outside a 4:2:2 map is an invalid plane, as before 4:2:2 */
        {"4:2:0 siting on a plane 2 chroma", FXD_MAP_OFF_SITING, 1, FXD_SITING_LEFT, 1,
         FXD_E_MAP_SECTION_PARAM},
        {"siting none with a 4:2:2 chroma", FXD_MAP_OFF_SITING, 1, 0, 1, FXD_E_MAP_SECTION_PARAM},
        {"siting 0x13", FXD_MAP_OFF_SITING, 1, 0x13, 1, FXD_E_MAP_HEADER},
        {"siting 0x02 | 0x20", FXD_MAP_OFF_SITING, 1, 0x22, 1, FXD_E_MAP_HEADER},
        {"plane 1 in a 4:2:2 map", SECT(1) + FXD_MAP_SOFF_PLANE, 2, 1, 1, FXD_E_MAP_CHROMA_PLANE},
        {"plane 3", SECT(1) + FXD_MAP_SOFF_PLANE, 2, 3, 1, FXD_E_MAP_SECTION_PARAM},
        {"4:2:2 chroma, half height", SECT(1) + FXD_MAP_SOFF_HEIGHT, 4, 2, 1,
         FXD_E_MAP_SECTION_PARAM},
        {"4:2:2 chroma, full width", SECT(1) + FXD_MAP_SOFF_WIDTH, 4, 6, 1, FXD_E_MAP_SECTION_PARAM},
        {"luma as plane 2", SECT(0) + FXD_MAP_SOFF_PLANE, 2, 2, 1, FXD_E_MAP_SECTION_PARAM},
    };
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    fxd_mesh_opts mo = fxd_mesh_opts_default();
    uint8_t *buf = NULL, *b, *b420;
    size_t len, len420;
    fxd_map m;
    (void)state;

    o.siting = FXD_SITING_422;
    o.text = "tool: test\n";
    assert_int_equal(fxd_mapgen_build(6, 4, 8, 6, shrink_hole, NULL, &o, &buf, &len), FXD_OK);
    b = tu_aligned_copy(buf, len);
    free(buf);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_OK);
    assert_int_equal(m.chroma_siting, FXD_SITING_422);
    assert_int_equal(m.version_minor, FXD_MAP_VERSION_MINOR);
    assert_int_equal(m.chroma.width, 3);
    assert_int_equal(m.chroma.height, 4);
    assert_int_equal(m.chroma.src_width, 4);
    assert_int_equal(m.chroma.src_height, 6);
    {
        fxd_map_section sec;
        assert_int_equal(fxd_map_section_get(&m, 1, &sec), FXD_OK);
        assert_int_equal(sec.plane, FXD_PLANE_CHROMA422);
    }
    /* chroma site (i, j) is luma site (2i, j), source ((sx)/2, sy): entry (1, 1)
     * holds ((0.75 * 2 + 0.6) / 2, 0.8 + 0.3) in Q.8 */
    {
        const uint8_t *e = m.chroma.entries + m.chroma.row_bytes + m.chroma.entry_size;
        assert_int_equal(e[0] | e[1] << 8, 269);  /* 1.05 * 256 = 268.8 */
        assert_int_equal(e[2] | e[3] << 8, 282);  /* 1.1 * 256 = 281.6 */
    }
    tamper_map(b, len, dense, sizeof dense / sizeof dense[0]);
    /* a 4:2:0 map with the 4:2:2 siting: refused, not misread */
    b420 = make_map(FXD_KIND_COORD, FXD_SITING_CENTER, "tool: test\n", &len420);
    {
        const tamper t[] = {
            {"4:2:2 siting on a plane 1 chroma", FXD_MAP_OFF_SITING, 1, FXD_SITING_422, 1,
             FXD_E_MAP_CHROMA_PLANE},
        };
        tamper_map(b420, len420, t, 1);
    }
    free(b420);
    free(b);

    /* mesh: MESH and SPANS of the chroma plane must both be plane 2 */
    mo.siting = FXD_SITING_422;
    mo.step = 2;
    assert_int_equal(fxd_mapgen_mesh(6, 4, 8, 6, shrink_hole, NULL, &mo, &buf, &len, NULL), FXD_OK);
    b = tu_aligned_copy(buf, len);
    free(buf);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_OK);
    assert_int_equal(m.chroma.type, FXD_SECT_MESH);
    assert_int_equal(m.chroma.height, 4);
    assert_int_equal(m.version_minor, FXD_MAP_VERSION_MINOR_MESH);
    {
        const tamper t[] = {
            {"chroma SPANS as plane 1", SECT(3) + FXD_MAP_SOFF_PLANE, 2, 1, 1, FXD_E_MAP_CHROMA_PLANE},
            {"chroma MESH as plane 1", SECT(2) + FXD_MAP_SOFF_PLANE, 2, 1, 1, FXD_E_MAP_CHROMA_PLANE},
            {"4:2:0 siting on a 4:2:2 mesh", FXD_MAP_OFF_SITING, 1, FXD_SITING_CENTER, 1,
             FXD_E_MAP_SECTION_PARAM},
        };
        tamper_map(b, len, t, sizeof t / sizeof t[0]);
    }
    free(b);

    /* generators: a source narrower than 3 has no 4:2:2 chroma plane */
    assert_int_equal(fxd_mapgen_build(6, 4, 2, 6, shrink_hole, NULL, &o, &buf, &len), FXD_E_ARG);
    /* one source row is too few for luma anyway; two are enough for 4:2:2 */
    assert_int_equal(fxd_mapgen_build(6, 4, 8, 2, shrink_hole, NULL, &o, &buf, &len), FXD_OK);
    free(buf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc32_known_values),
        cmocka_unit_test(test_header_fields),
        cmocka_unit_test(test_section_fields),
        cmocka_unit_test(test_unknown_sections),
        cmocka_unit_test(test_entries),
        cmocka_unit_test(test_weight_entries),
        cmocka_unit_test(test_truncated_every_length),
        cmocka_unit_test(test_arguments_and_alignment),
        cmocka_unit_test(test_read_only_in_place),
        cmocka_unit_test(test_worked_example),
        cmocka_unit_test(test_chroma422),
    };
    return cmocka_run_group_tests_name("mapfile", tests, NULL, NULL);
}
