/*
 * test_dense.c - the dense-only core (config.h FXD_DENSE_ONLY), built on
 * the host into build/<target>/dense/ and linked with nothing else:
 *  - the maps it cannot serve are refused with FXD_E_UNSUPPORTED: a mesh
 *    map, a 4:2:2 map; so are packed 4:2:2 frames and slice mode;
 *  - a map with a tile plan opens (TILES is optional), its plan is not
 *    there: fxd_map_tile() and fxd_remap_tile() answer FXD_E_UNSUPPORTED;
 *  - the dense COORD and WEIGHTS maps remap to the bytes of the full core:
 *    the CRC-32 of the output of maps/golden/ on the "noise" input equals
 *    the one in maps/golden/digests.txt (docs/golden.md), which the full
 *    core's test_golden checks against the same file.
 * Run from the source tree (it reads maps/golden/).
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/image.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/plan.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"

#if !FXD_DENSE_ONLY
#error "test_dense is built with -DFXD_DENSE_ONLY=1"
#endif

#define GOLDEN "maps/golden/"

/* The fill of the golden outputs (tests/test_golden.c). */
static const fxd_fill GOLDEN_FILL = {{90, 195, 60, 129}};

/* A whole file in an aligned buffer; *len its size. */
static uint8_t *load(const char *name, size_t *len)
{
    char path[256];
    FILE *f;
    long n;
    void *mem = NULL;
    snprintf(path, sizeof path, GOLDEN "%s", name);
    f = fopen(path, "rb");
    if (f == NULL)
        fail_msg("%s: cannot open (run from the source tree)", path);
    assert_int_equal(fseek(f, 0, SEEK_END), 0);
    n = ftell(f);
    assert_true(n > 0);
    rewind(f);
    assert_int_equal(posix_memalign(&mem, FXD_MAP_ALIGN, (size_t)n + 1u), 0);
    assert_int_equal(fread(mem, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    *len = (size_t)n;
    return mem;
}

static int open_golden(const char *name, fxd_map *m, uint8_t **buf)
{
    size_t len;
    *buf = load(name, &len);
    return fxd_map_open(m, *buf, len);
}

/* The CRC-32 that digests.txt records for a key ("out FILE FORMAT noise"). */
static uint32_t golden_crc(const char *key)
{
    size_t len, k = strlen(key);
    char *t = (char *)load("digests.txt", &len), *p;
    unsigned long crc = 0;
    t[len] = '\0';
    for (p = t; p != NULL && *p != '\0'; p = strchr(p, '\n'), p = p != NULL ? p + 1 : NULL)
        if (strncmp(p, key, k) == 0 && p[k] == ' ' && sscanf(p + k, " %lx", &crc) == 1)
            break;
    if (p == NULL || *p == '\0')
        fail_msg("digests.txt has no line '%s'", key);
    free(t);
    return (uint32_t)crc;
}

/* The golden "noise" input of format fmt, w x h, packed planes: each byte
 * the top 8 bits of a xorshift32 step (13, 17, 5), seeded as docs/golden.md
 * and tests/test_golden.c define it. */
static uint8_t *noise(fxd_pixfmt fmt, uint32_t w, uint32_t h, fxd_image *img)
{
    const size_t n = fxd_image_packed_size(fmt, w, h);
    uint8_t *b = malloc(n);
    uint32_t s = 0x9E3779B9u ^ ((uint32_t)fmt << 28) ^ (w << 14) ^ h;
    size_t i;
    assert_non_null(b);
    if (s == 0)
        s = 1;
    for (i = 0; i < n; i++) {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        b[i] = (uint8_t)(s >> 24);
    }
    assert_int_equal(fxd_image_wrap_packed(img, fmt, w, h, b), FXD_OK);
    return b;
}

static void test_refusals(void **state)
{
    static const char *const unsupported[] = {
        "mesh-s16-f6.fxdmap", "mesh-s24-f8-mpeg2.fxdmap", "mesh-s24-f8-mpeg2-tiles.fxdmap",
        "coord-u16-f8-422.fxdmap", "weights-f5-422.fxdmap", "mesh-s16-f6-422.fxdmap",
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof unsupported / sizeof unsupported[0]; i++) {
        fxd_map m;
        uint8_t *buf;
        const int st = open_golden(unsupported[i], &m, &buf);
        if (st != FXD_E_UNSUPPORTED)
            fail_msg("%s: %s, want FXD_E_UNSUPPORTED", unsupported[i], fxd_status_str(st));
        free(buf);
    }
    assert_string_equal(fxd_status_str(FXD_E_UNSUPPORTED), "feature not supported");
    /* texts of statuses this build never returns are left out */
    assert_string_equal(fxd_status_str(FXD_E_MAP_MESH_GRID), "unknown status");
    assert_string_equal(fxd_status_str(FXD_E_WINDOW), "unknown status");
}

static void test_tiles_and_formats(void **state)
{
    fxd_map m;
    fxd_plan plan;
    fxd_rect o, r;
    fxd_image src, dst;
    fxd_const_image cs;
    uint8_t *buf, *in, *out;
    const size_t st2[3] = {96u * 2u, 0, 0};
    (void)state;
    /* a map with tile plans opens without them */
    assert_int_equal(open_golden("coord-u16-f5-jpeg-tiles.fxdmap", &m, &buf), FXD_OK);
    assert_null(m.full.tiles);
    assert_int_equal(fxd_map_tile(&m, FXD_PLANE_FULL, 0, &o, &r), FXD_E_UNSUPPORTED);
    in = noise(FXD_PIX_GRAY8, m.src_width, m.src_height, &src);
    out = malloc((size_t)m.out_width * m.out_height);
    assert_non_null(out);
    assert_int_equal(fxd_image_wrap_packed(&dst, FXD_PIX_GRAY8, m.out_width, m.out_height, out),
                     FXD_OK);
    cs = fxd_image_const(&src);
    assert_int_equal(fxd_remap_tile(&m, 0, &cs, &dst, NULL), FXD_E_UNSUPPORTED);
    /* packed 4:2:2 frames: refused before anything else is looked at */
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_YUYV, st2, st2, FXD_KERNEL_AUTO),
                     FXD_E_UNSUPPORTED);
    /* slice mode */
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, src.stride, dst.stride,
                                   FXD_KERNEL_AUTO), FXD_OK);
    assert_int_equal(fxd_plan_run_window(&plan, &cs, 0, &dst, NULL, 0, 1), FXD_E_UNSUPPORTED);
    assert_int_equal(fxd_plan_run_ring(&plan, &cs, 0, &dst, NULL, 0, 1), FXD_E_UNSUPPORTED);
    src.fmt = dst.fmt = cs.fmt = FXD_PIX_UYVY;
    assert_int_equal(fxd_remap_frame(&m, &cs, &dst, NULL), FXD_E_UNSUPPORTED);
    free(in);
    free(out);
    free(buf);
}

/* Map `name` on the noise input in format fmt: whole frame through a
 * plan, and in two row bands without one, each with the golden bytes. */
static void golden_case(const char *name, fxd_pixfmt fmt)
{
    fxd_map m;
    fxd_plan plan;
    fxd_image src, dst;
    fxd_const_image cs;
    uint8_t *buf, *in, *out;
    size_t n;
    char key[128];
    uint32_t want, half;
    assert_int_equal(open_golden(name, &m, &buf), FXD_OK);
    in = noise(fmt, m.src_width, m.src_height, &src);
    cs = fxd_image_const(&src);
    n = fxd_image_packed_size(fmt, m.out_width, m.out_height);
    out = malloc(n);
    assert_non_null(out);
    assert_int_equal(fxd_image_wrap_packed(&dst, fmt, m.out_width, m.out_height, out), FXD_OK);
    snprintf(key, sizeof key, "out %s %s noise", name, fxd_pixfmt_name(fmt));
    want = golden_crc(key);

    memset(out, 0, n);
    assert_int_equal(fxd_plan_init(&plan, &m, fmt, src.stride, dst.stride, FXD_KERNEL_AUTO),
                     FXD_OK);
    assert_int_equal(fxd_plan_run(&plan, &cs, &dst, &GOLDEN_FILL, 0, m.out_height), FXD_OK);
    if (fxd_crc32(0, out, n) != want)
        fail_msg("%s: plan output crc32 %08x, golden %08x", key, (unsigned)fxd_crc32(0, out, n),
                 (unsigned)want);

    memset(out, 0, n);
    half = m.out_height / 2u;
    assert_int_equal(fxd_remap(&m, &cs, &dst, &GOLDEN_FILL, 0, half), FXD_OK);
    assert_int_equal(fxd_remap(&m, &cs, &dst, &GOLDEN_FILL, half, m.out_height), FXD_OK);
    if (fxd_crc32(0, out, n) != want)
        fail_msg("%s: banded output crc32 %08x, golden %08x", key,
                 (unsigned)fxd_crc32(0, out, n), (unsigned)want);
    free(in);
    free(out);
    free(buf);
}

static void test_golden_dense(void **state)
{
    (void)state;
    golden_case("coord-u16-f8.fxdmap", FXD_PIX_GRAY8);
    golden_case("coord-u16-f8.fxdmap", FXD_PIX_RGBA);
    golden_case("coord-u24-f8.fxdmap", FXD_PIX_RGB24);
    golden_case("weights-f7.fxdmap", FXD_PIX_GRAY8);
    golden_case("weights-f5.fxdmap", FXD_PIX_RGB24);
    golden_case("weights-f7-mpeg2.fxdmap", FXD_PIX_NV12);
    golden_case("coord-u24-f8-paldv.fxdmap", FXD_PIX_I420);
    golden_case("coord-u16-f5-jpeg-tiles.fxdmap", FXD_PIX_I420);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_tiles_and_formats),
        cmocka_unit_test(test_golden_dense),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
