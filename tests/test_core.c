/*
 * test_core.c - the integer kernels against a float64 bilinear reference,
 * kind equivalence, row bands, fill values, argument errors and guard bytes.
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

#include "common/testutil.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"

/* ---- A deterministic random coordinate function ------------------------ */

typedef struct rand_map {
    uint32_t src_w, src_h;
    uint32_t seed;
    unsigned invalid_per_256; /* share of invalid pixels */
} rand_map;

/* Positions spread over the whole frame, edges included (some beyond the
 * last half pixel, which must come out invalid, some inside it, clamped). */
static int rand_coord(void *ctx, double u, double v, double *sx, double *sy)
{
    const rand_map *rm = ctx;
    uint32_t iu = (uint32_t)(u * 4.0 + 0.5), iv = (uint32_t)(v * 4.0 + 0.5);
    uint32_t h = tu_hash3(iu, iv, rm->seed);
    if ((h & 255u) < rm->invalid_per_256)
        return 0;
    *sx = -0.6 + (rm->src_w + 0.2) * (tu_hash3(iu, iv, rm->seed + 1u) / 4294967296.0);
    *sy = -0.6 + (rm->src_h + 0.2) * (tu_hash3(iu, iv, rm->seed + 2u) / 4294967296.0);
    return 1;
}

typedef struct built_map {
    uint8_t *buf;
    size_t len;
    fxd_map map;
} built_map;

static void build_map(built_map *bm, uint32_t ow, uint32_t oh, uint32_t sw, uint32_t sh,
                      fxd_map_kind kind, unsigned F, fxd_chroma_siting siting, uint32_t seed)
{
    rand_map rm = {sw, sh, seed, 20};
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    int st;
    o.kind = kind;
    o.frac_bits = F;
    o.siting = siting;
    st = fxd_mapgen_build(ow, oh, sw, sh, rand_coord, &rm, &o, &bm->buf, &bm->len);
    assert_int_equal(st, FXD_OK);
    st = fxd_map_open(&bm->map, bm->buf, bm->len);
    if (st != FXD_OK)
        print_error("fxd_map_open: %s (%d)\n", fxd_status_str(st), st);
    assert_int_equal(st, FXD_OK);
}

static void free_map(built_map *bm)
{
    free(bm->buf);
}

/* ---- The float64 reference ---------------------------------------------- */

static uint32_t rd(const uint8_t *p, unsigned n)
{
    uint32_t v = 0;
    while (n--)
        v = v << 8 | p[n];
    return v;
}

typedef struct err_stats {
    double max_abs, sum;
    uint64_t n, invalid;
} err_stats;

/* Compare one output plane with float64 bilinear at the map's quantised
 * coordinates (decoded here independently of the core). */
static void check_plane_ref(const fxd_map_plane *mp, unsigned nch, const uint8_t *src,
                            size_t ss, const uint8_t *dst, size_t ds, const uint8_t *fill,
                            err_stats *es)
{
    uint32_t x, y;
    unsigned c;
    for (y = 0; y < mp->height; y++) {
        for (x = 0; x < mp->width; x++) {
            const uint8_t *e = mp->entries + y * mp->row_bytes + x * mp->entry_size;
            const uint8_t *d = dst + y * ds + x * nch;
            double fx, fy;
            uint32_t x0, y0;
            if (mp->entry_format == FXD_EFMT_WEIGHTS_U16) {
                double one = (double)(1u << mp->weight_bits);
                x0 = rd(e, 2);
                y0 = rd(e + 2, 2);
                if (x0 == 0xFFFFu)
                    goto invalid;
                /* weights are products: w01 + w11 = fx * 2^F * 2^F */
                fx = (rd(e + 6, 2) + rd(e + 10, 2)) / one;
                fy = (rd(e + 8, 2) + rd(e + 10, 2)) / one;
            } else {
                unsigned b = mp->entry_format == FXD_EFMT_COORD_U16 ? 2u : 3u;
                uint32_t qx = rd(e, b), qy = rd(e + b, b);
                double s = (double)(1u << mp->frac_bits);
                if (qx == (b == 2u ? 0xFFFFu : 0xFFFFFFu))
                    goto invalid;
                x0 = qx >> mp->frac_bits;
                y0 = qy >> mp->frac_bits;
                fx = (qx & ((1u << mp->frac_bits) - 1u)) / s;
                fy = (qy & ((1u << mp->frac_bits) - 1u)) / s;
            }
            for (c = 0; c < nch; c++) {
                const uint8_t *p = src + y0 * ss + x0 * nch + c;
                double ref = (1 - fy) * ((1 - fx) * p[0] + fx * p[nch]) +
                             fy * ((1 - fx) * p[ss] + fx * p[ss + nch]);
                double err = d[c] - ref;
                if (fabs(err) > es->max_abs)
                    es->max_abs = fabs(err);
                es->sum += err;
                es->n++;
            }
            continue;
        invalid:
            for (c = 0; c < nch; c++)
                if (d[c] != fill[c]) {
                    print_error("invalid pixel (%u,%u) ch %u = %u, fill %u\n", x, y, c, d[c], fill[c]);
                    fail();
                }
            es->invalid++;
        }
    }
}

static void check_image_ref(const fxd_map *m, const fxd_image *src, const fxd_image *dst,
                            const fxd_fill *fill, err_stats *es)
{
    unsigned p, np = fxd_pixfmt_planes(src->fmt);
    for (p = 0; p < np; p++) {
        unsigned nch = fxd_pixfmt_plane_bpp(src->fmt, p);
        const uint8_t *f = fill->v + (p == 0 ? 0 : p);
        check_plane_ref(p == 0 ? &m->full : &m->chroma, nch, src->data[p], src->stride[p],
                        dst->data[p], dst->stride[p], f, es);
    }
}

/* ---- Tests ------------------------------------------------------------- */

static void run_reference(fxd_pixfmt fmt, fxd_map_kind kind, unsigned F, uint32_t ow,
                          uint32_t oh, uint32_t sw, uint32_t sh, uint32_t seed)
{
    built_map bm;
    tu_image src, dst;
    tu_rng r;
    err_stats es = {0, 0, 0, 0};
    fxd_const_image cs;
    fxd_fill fill = fxd_fill_default(fmt);
    double mean;

    build_map(&bm, ow, oh, sw, sh, kind, F,
              fxd_pixfmt_is_420(fmt) ? FXD_SITING_CENTER : FXD_SITING_NONE, seed);
    tu_rng_seed(&r, seed);
    tu_image_alloc(&src, fmt, sw, sh, 3);
    tu_image_alloc(&dst, fmt, ow, oh, 5);
    tu_image_randomize(&src, &r);
    cs = fxd_image_const(&src.img);
    assert_int_equal(fxd_remap_frame(&bm.map, &cs, &dst.img, NULL), FXD_OK);
    assert_true(tu_image_guards_ok(&src));
    assert_true(tu_image_guards_ok(&dst));
    check_image_ref(&bm.map, &src.img, &dst.img, &fill, &es);
    mean = es.sum / (double)es.n;
    /* Round half up has a small positive bias from exact ties (about
     * 0.0056 at F = 5, 0.0002 at F = 8); sampling noise is ~0.3/sqrt(n). */
    if (es.max_abs > 0.5 + 1e-9 || fabs(mean) > 0.01)
        print_error("%s kind %d F=%u: max %.4f mean %.5f over %llu samples\n",
                    fxd_pixfmt_name(fmt), (int)kind, F, es.max_abs, mean,
                    (unsigned long long)es.n);
    assert_true(es.max_abs <= 0.5 + 1e-9);
    assert_true(fabs(mean) <= 0.01);
    assert_true(es.invalid > 0); /* the map has invalid pixels and they were checked */
    tu_image_free(&src);
    tu_image_free(&dst);
    free_map(&bm);
}

static void test_reference_gray_coord(void **state)
{
    unsigned F;
    (void)state;
    for (F = FXD_FRAC_MIN; F <= FXD_FRAC_MAX; F++)
        run_reference(FXD_PIX_GRAY8, FXD_KIND_COORD, F, 401, 333, 257, 199, 100u + F);
}

static void test_reference_gray_weights(void **state)
{
    unsigned F;
    (void)state;
    for (F = FXD_FRAC_MIN; F < FXD_FRAC_MAX; F++)
        run_reference(FXD_PIX_GRAY8, FXD_KIND_WEIGHTS, F, 401, 333, 257, 199, 200u + F);
}

static void test_reference_all_formats(void **state)
{
    static const fxd_pixfmt fmts[] = {FXD_PIX_RGB24, FXD_PIX_RGBA, FXD_PIX_NV12, FXD_PIX_I420};
    unsigned i;
    (void)state;
    for (i = 0; i < sizeof fmts / sizeof fmts[0]; i++) {
        run_reference(fmts[i], FXD_KIND_COORD, 8, 251, 163, 241, 151, 300u + i);
        run_reference(fmts[i], FXD_KIND_COORD, 5, 250, 162, 240, 150, 310u + i);
        run_reference(fmts[i], FXD_KIND_WEIGHTS, 7, 251, 163, 241, 151, 320u + i);
    }
}

/* Large sources need the 24-bit entry format; the reference still holds. */
static void test_reference_u24(void **state)
{
    built_map bm;
    (void)state;
    build_map(&bm, 8, 8, 4000, 300, FXD_KIND_COORD, 8, FXD_SITING_NONE, 7);
    assert_int_equal(bm.map.full.entry_format, FXD_EFMT_COORD_U24);
    free_map(&bm);
    run_reference(FXD_PIX_GRAY8, FXD_KIND_COORD, 8, 97, 31, 4000, 40, 8);
    run_reference(FXD_PIX_NV12, FXD_KIND_COORD, 8, 97, 31, 4000, 40, 9);
}

/* The coordinate and stored-weights kinds give the same bytes at equal F. */
static void test_kinds_identical(void **state)
{
    static const fxd_pixfmt fmts[] = {FXD_PIX_GRAY8, FXD_PIX_RGB24, FXD_PIX_RGBA,
                                      FXD_PIX_NV12, FXD_PIX_I420};
    unsigned i, F;
    (void)state;
    for (i = 0; i < sizeof fmts / sizeof fmts[0]; i++) {
        for (F = FXD_FRAC_MIN; F < FXD_FRAC_MAX; F++) {
            built_map a, b;
            tu_image src, da, db;
            tu_rng r;
            fxd_const_image cs;
            fxd_chroma_siting s = fxd_pixfmt_is_420(fmts[i]) ? FXD_SITING_LEFT : FXD_SITING_NONE;
            build_map(&a, 131, 77, 120, 90, FXD_KIND_COORD, F, s, 40u + F);
            build_map(&b, 131, 77, 120, 90, FXD_KIND_WEIGHTS, F, s, 40u + F);
            tu_rng_seed(&r, F * 10u + i);
            tu_image_alloc(&src, fmts[i], 120, 90, 1);
            tu_image_alloc(&da, fmts[i], 131, 77, 0);
            tu_image_alloc(&db, fmts[i], 131, 77, 2);
            tu_image_randomize(&src, &r);
            cs = fxd_image_const(&src.img);
            assert_int_equal(fxd_remap_frame(&a.map, &cs, &da.img, NULL), FXD_OK);
            assert_int_equal(fxd_remap_frame(&b.map, &cs, &db.img, NULL), FXD_OK);
            assert_true(tu_image_equal(&da.img, &db.img));
            assert_true(tu_image_guards_ok(&da) && tu_image_guards_ok(&db) &&
                        tu_image_guards_ok(&src));
            tu_image_free(&src);
            tu_image_free(&da);
            tu_image_free(&db);
            free_map(&a);
            free_map(&b);
        }
    }
}

/* Any partition of the rows into bands gives the whole-frame result. */
static void test_row_bands(void **state)
{
    static const fxd_pixfmt fmts[] = {FXD_PIX_GRAY8, FXD_PIX_NV12, FXD_PIX_I420, FXD_PIX_RGB24};
    unsigned i, trial;
    (void)state;
    for (i = 0; i < sizeof fmts / sizeof fmts[0]; i++) {
        built_map bm;
        tu_image src, whole, banded;
        tu_rng r;
        fxd_const_image cs;
        build_map(&bm, 53, 41, 50, 37, FXD_KIND_COORD, 6, FXD_SITING_TOPLEFT, 77u + i);
        tu_rng_seed(&r, 5u + i);
        tu_image_alloc(&src, fmts[i], 50, 37, 0);
        tu_image_alloc(&whole, fmts[i], 53, 41, 0);
        tu_image_randomize(&src, &r);
        cs = fxd_image_const(&src.img);
        assert_int_equal(fxd_remap_frame(&bm.map, &cs, &whole.img, NULL), FXD_OK);
        for (trial = 0; trial < 20; trial++) {
            uint32_t y = 0;
            tu_image_alloc(&banded, fmts[i], 53, 41, 3);
            while (y < 41) {
                uint32_t y1 = y + 1 + tu_rng_below(&r, 9);
                if (y1 > 41)
                    y1 = 41;
                assert_int_equal(fxd_remap(&bm.map, &cs, &banded.img, NULL, y, y1), FXD_OK);
                assert_true(tu_image_guards_ok(&banded));
                y = y1;
            }
            assert_true(tu_image_equal(&whole.img, &banded.img));
            tu_image_free(&banded);
        }
        tu_image_free(&src);
        tu_image_free(&whole);
        free_map(&bm);
    }
}

/* A band writes only its own rows (and its chroma rows). */
static void test_band_writes_only_its_rows(void **state)
{
    built_map bm;
    tu_image src, dst;
    fxd_const_image cs;
    tu_rng r;
    uint32_t x, y;
    (void)state;
    build_map(&bm, 20, 10, 20, 10, FXD_KIND_COORD, 8, FXD_SITING_CENTER, 3);
    tu_rng_seed(&r, 1);
    tu_image_alloc(&src, FXD_PIX_I420, 20, 10, 0);
    tu_image_alloc(&dst, FXD_PIX_I420, 20, 10, 0);
    tu_image_randomize(&src, &r);
    for (y = 0; y < 10; y++)
        memset(dst.img.data[0] + y * dst.img.stride[0], 0xEE, 20);
    for (y = 0; y < 5; y++) {
        memset(dst.img.data[1] + y * dst.img.stride[1], 0xEE, 10);
        memset(dst.img.data[2] + y * dst.img.stride[2], 0xEE, 10);
    }
    cs = fxd_image_const(&src.img);
    assert_int_equal(fxd_remap(&bm.map, &cs, &dst.img, NULL, 3, 6), FXD_OK);
    for (y = 0; y < 10; y++) {
        int untouched = 1;
        for (x = 0; x < 20; x++)
            untouched &= dst.img.data[0][y * dst.img.stride[0] + x] == 0xEE;
        if (y >= 3 && y < 6)
            assert_false(untouched);
        else
            assert_true(untouched);
    }
    /* chroma rows ceil(3/2) = 2 .. ceil(6/2) = 3: only row 2 */
    for (y = 0; y < 5; y++) {
        int untouched = 1;
        for (x = 0; x < 10; x++)
            untouched &= dst.img.data[1][y * dst.img.stride[1] + x] == 0xEE &&
                         dst.img.data[2][y * dst.img.stride[2] + x] == 0xEE;
        if (y == 2)
            assert_false(untouched);
        else
            assert_true(untouched);
    }
    tu_image_free(&src);
    tu_image_free(&dst);
    free_map(&bm);
}

static int all_invalid(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx; (void)u; (void)v; (void)sx; (void)sy;
    return 0;
}

static void test_fill_values(void **state)
{
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *buf;
    size_t len;
    fxd_map m;
    tu_image src, dst;
    fxd_const_image cs;
    fxd_fill f = {{1, 2, 3, 4}};
    uint32_t x;
    (void)state;
    o.siting = FXD_SITING_CENTER;
    assert_int_equal(fxd_mapgen_build(9, 7, 9, 7, all_invalid, NULL, &o, &buf, &len), FXD_OK);
    assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
    tu_image_alloc(&src, FXD_PIX_NV12, 9, 7, 0);
    tu_image_alloc(&dst, FXD_PIX_NV12, 9, 7, 0);
    cs = fxd_image_const(&src.img);
    assert_int_equal(fxd_remap_frame(&m, &cs, &dst.img, NULL), FXD_OK);
    assert_int_equal(dst.img.data[0][0], 16);
    assert_int_equal(dst.img.data[1][0], 128);
    assert_int_equal(dst.img.data[1][1], 128);
    assert_int_equal(fxd_remap_frame(&m, &cs, &dst.img, &f), FXD_OK);
    for (x = 0; x < 9; x++)
        assert_int_equal(dst.img.data[0][6 * dst.img.stride[0] + x], 1);
    for (x = 0; x < 5; x++) {
        assert_int_equal(dst.img.data[1][3 * dst.img.stride[1] + 2 * x], 2);
        assert_int_equal(dst.img.data[1][3 * dst.img.stride[1] + 2 * x + 1], 3);
    }
    assert_true(tu_image_guards_ok(&dst));
    tu_image_free(&src);
    tu_image_free(&dst);
    free(buf);
    assert_int_equal(fxd_fill_default(FXD_PIX_GRAY8).v[0], 0);
    assert_int_equal(fxd_fill_default(FXD_PIX_RGBA).v[3], 255);
    assert_int_equal(fxd_fill_default(FXD_PIX_I420).v[2], 128);
}

/* Every argument error has its status, and nothing is written. */
static void test_argument_errors(void **state)
{
    built_map bm, gray;
    tu_image src, dst, small, rgb;
    fxd_const_image cs, csmall, crgb;
    fxd_image bad;
    uint32_t y;
    int untouched = 1;
    (void)state;
    build_map(&bm, 16, 12, 20, 14, FXD_KIND_COORD, 8, FXD_SITING_CENTER, 9);
    build_map(&gray, 16, 12, 20, 14, FXD_KIND_COORD, 8, FXD_SITING_NONE, 9);
    tu_image_alloc(&src, FXD_PIX_I420, 20, 14, 0);
    tu_image_alloc(&dst, FXD_PIX_I420, 16, 12, 0);
    tu_image_alloc(&small, FXD_PIX_I420, 19, 14, 0);
    tu_image_alloc(&rgb, FXD_PIX_RGB24, 20, 14, 0);
    for (y = 0; y < 12; y++)
        memset(dst.img.data[0] + y * dst.img.stride[0], 0xEE, 16);
    cs = fxd_image_const(&src.img);
    csmall = fxd_image_const(&small.img);
    crgb = fxd_image_const(&rgb.img);

    assert_int_equal(fxd_remap(NULL, &cs, &dst.img, NULL, 0, 12), FXD_E_ARG);
    assert_int_equal(fxd_remap(&bm.map, NULL, &dst.img, NULL, 0, 12), FXD_E_ARG);
    assert_int_equal(fxd_remap(&bm.map, &cs, NULL, NULL, 0, 12), FXD_E_ARG);
    assert_int_equal(fxd_remap(&bm.map, &cs, &dst.img, NULL, 5, 5), FXD_E_ARG);
    assert_int_equal(fxd_remap(&bm.map, &cs, &dst.img, NULL, 6, 5), FXD_E_ARG);
    assert_int_equal(fxd_remap(&bm.map, &cs, &dst.img, NULL, 0, 13), FXD_E_ARG);
    assert_int_equal(fxd_remap(&bm.map, &csmall, &dst.img, NULL, 0, 12), FXD_E_SIZE);
    assert_int_equal(fxd_remap(&bm.map, &crgb, &dst.img, NULL, 0, 12), FXD_E_FORMAT);
    assert_int_equal(fxd_remap(&gray.map, &cs, &dst.img, NULL, 0, 12), FXD_E_FORMAT);
    bad = dst.img;
    bad.stride[1] = 7; /* chroma row is 8 bytes */
    assert_int_equal(fxd_remap(&bm.map, &cs, &bad, NULL, 0, 12), FXD_E_STRIDE);
    bad = dst.img;
    bad.data[2] = NULL;
    assert_int_equal(fxd_remap(&bm.map, &cs, &bad, NULL, 0, 12), FXD_E_ARG);
    bad = dst.img;
    bad.fmt = FXD_PIX_NONE;
    assert_int_equal(fxd_remap(&bm.map, &cs, &bad, NULL, 0, 12), FXD_E_FORMAT);
    for (y = 0; y < 12; y++) {
        uint32_t x;
        for (x = 0; x < 16; x++)
            untouched &= dst.img.data[0][y * dst.img.stride[0] + x] == 0xEE;
    }
    assert_true(untouched);
    assert_int_equal(fxd_remap_plane_u8(&bm.map.full, 5, src.img.data[0], 20, dst.img.data[0],
                                        16, (const uint8_t *)"\0", 0, 1), FXD_E_ARG);
    assert_int_equal(fxd_remap_plane_u8(&bm.map.full, 1, src.img.data[0], 20, dst.img.data[0],
                                        16, NULL, 0, 1), FXD_E_ARG);
    assert_int_equal(fxd_remap_plane_u8(&bm.map.full, 1, src.img.data[0], 19, dst.img.data[0],
                                        16, (const uint8_t *)"\0", 0, 1), FXD_E_STRIDE);
    assert_int_equal(fxd_remap_plane_u8(&bm.map.full, 1, src.img.data[0], 20, dst.img.data[0],
                                        16, (const uint8_t *)"\0", 0, 1), FXD_OK);
    tu_image_free(&src);
    tu_image_free(&dst);
    tu_image_free(&small);
    tu_image_free(&rgb);
    free_map(&bm);
    free_map(&gray);
}

/* Status strings exist for every code and are distinct. */
static void test_status_strings(void **state)
{
    int a, b;
    (void)state;
    for (a = -70; a <= 0; a++) {
        const char *sa = fxd_status_str(a);
        assert_non_null(sa);
        if (strcmp(sa, "unknown status") == 0)
            continue;
        for (b = a + 1; b <= 0; b++)
            assert_string_not_equal(sa, fxd_status_str(b));
    }
    assert_string_equal(fxd_status_str(FXD_E_MAP_CRC), "map payload checksum mismatch");
    assert_string_equal(fxd_version(), FXD_VERSION_STRING);
}

/* ---- packed 4:2:2 ---------------------------------------------------------
 * The reference of a packed frame: unpack it to planar 4:2:2 (Y sw x sh,
 * U and V ceil(sw/2) x sh), remap the planes one by one with the map's
 * full and 4:2:2 chroma planes (fxd_remap_plane_u8, the planar path), repack.
 * The native YUYV / UYVY path must give exactly those bytes. */

typedef struct packed422 {
    uint8_t *p;
    size_t stride;
    uint32_t w, h, cw;
} packed422;

static void p422_alloc(packed422 *pk, uint32_t w, uint32_t h, size_t pad, uint8_t init)
{
    pk->w = w;
    pk->h = h;
    pk->cw = (w + 1u) / 2u;
    pk->stride = 4u * (size_t)pk->cw + pad;
    pk->p = malloc(pk->stride * h);
    assert_non_null(pk->p);
    memset(pk->p, init, pk->stride * h);
}

/* byte offsets of Y (pixel x) and U (column c; V is 2 after it) */
static size_t p422_y(fxd_pixfmt f, uint32_t x)
{
    return 2u * (size_t)x + (f == FXD_PIX_UYVY ? 1u : 0u);
}

static size_t p422_u(fxd_pixfmt f, uint32_t c)
{
    return 4u * (size_t)c + (f == FXD_PIX_UYVY ? 0u : 1u);
}

/* Expected output through the planar path; dst starts as `out` was
 * (for the padding byte of an odd width). */
static void p422_reference(const fxd_map *m, fxd_pixfmt f, const packed422 *src,
                           const fxd_fill *fill, packed422 *dst)
{
    const uint32_t scw = src->cw, dcw = dst->cw;
    uint8_t *sy = malloc((size_t)src->w * src->h), *su = malloc((size_t)scw * src->h);
    uint8_t *sv = malloc((size_t)scw * src->h), *dy = malloc((size_t)dst->w * dst->h);
    uint8_t *du = malloc((size_t)dcw * dst->h), *dv = malloc((size_t)dcw * dst->h);
    uint32_t x, y;
    assert_true(sy && su && sv && dy && du && dv);
    for (y = 0; y < src->h; y++) {
        const uint8_t *r = src->p + y * src->stride;
        for (x = 0; x < src->w; x++)
            sy[y * src->w + x] = r[p422_y(f, x)];
        for (x = 0; x < scw; x++) {
            su[y * scw + x] = r[p422_u(f, x)];
            sv[y * scw + x] = r[p422_u(f, x) + 2u];
        }
    }
    assert_int_equal(fxd_remap_plane_u8(&m->full, 1, sy, src->w, dy, dst->w, &fill->v[0], 0,
                                        dst->h), FXD_OK);
    assert_int_equal(m->chroma.width, dcw);
    assert_int_equal(m->chroma.height, dst->h);
    assert_int_equal(fxd_remap_plane_u8(&m->chroma, 1, su, scw, du, dcw, &fill->v[1], 0, dst->h),
                     FXD_OK);
    assert_int_equal(fxd_remap_plane_u8(&m->chroma, 1, sv, scw, dv, dcw, &fill->v[2], 0, dst->h),
                     FXD_OK);
    for (y = 0; y < dst->h; y++) {
        uint8_t *r = dst->p + y * dst->stride;
        for (x = 0; x < dst->w; x++)
            r[p422_y(f, x)] = dy[y * dst->w + x];
        for (x = 0; x < dcw; x++) {
            r[p422_u(f, x)] = du[y * dcw + x];
            r[p422_u(f, x) + 2u] = dv[y * dcw + x];
        }
    }
    free(sy), free(su), free(sv), free(dy), free(du), free(dv);
}

/* A smooth warp for mesh maps: a scale, a shift, a bend, a hole. */
typedef struct smooth_map {
    double ax, ay, ox, oy, bend;
    uint32_t ow, oh;
} smooth_map;

static int smooth_coord(void *ctx, double u, double v, double *sx, double *sy)
{
    const smooth_map *m = ctx;
    double du = u - 0.5 * m->ow, dv = v - 0.5 * m->oh;
    if (du * du + dv * dv < 4.0)
        return 0;
    *sx = m->ox + m->ax * u + 0.1 * v;
    *sy = m->oy + m->ay * v + m->bend * du * du;
    return 1;
}

static void p422_case(fxd_pixfmt f, const fxd_map *m, tu_rng *r, fxd_kernel k)
{
    packed422 src, out, ref;
    fxd_const_image cs;
    fxd_image di;
    fxd_fill fill = {{(uint8_t)tu_rng_u32(r), (uint8_t)tu_rng_u32(r), (uint8_t)tu_rng_u32(r), 0}};
    size_t i;
    uint32_t y0;
    p422_alloc(&src, m->src_width, m->src_height, tu_rng_below(r, 5), 0);
    for (i = 0; i < src.stride * src.h; i++)
        src.p[i] = (uint8_t)tu_rng_u32(r);
    p422_alloc(&out, m->out_width, m->out_height, tu_rng_below(r, 5), 0x5A);
    p422_alloc(&ref, m->out_width, m->out_height, out.stride - 4u * out.cw, 0x5A);
    p422_reference(m, f, &src, &fill, &ref);
    memset(&cs, 0, sizeof cs);
    memset(&di, 0, sizeof di);
    cs.fmt = di.fmt = f;
    cs.width = src.w;
    cs.height = src.h;
    cs.data[0] = src.p;
    cs.stride[0] = src.stride;
    di.width = out.w;
    di.height = out.h;
    di.data[0] = out.p;
    di.stride[0] = out.stride;
    assert_int_equal(fxd_remap_set_kernel(k), FXD_OK);
    /* two bands: luma and chroma rows are the same rows */
    y0 = tu_rng_below(r, out.h);
    if (y0 > 0u)
        assert_int_equal(fxd_remap(m, &cs, &di, &fill, 0, y0), FXD_OK);
    assert_int_equal(fxd_remap(m, &cs, &di, &fill, y0, out.h), FXD_OK);
    assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_AUTO), FXD_OK);
    assert_memory_equal(out.p, ref.p, out.stride * out.h);
    free(src.p);
    free(out.p);
    free(ref.p);
}

static void test_packed422_planar_reference(void **state)
{
    static const fxd_pixfmt fmts[2] = {FXD_PIX_YUYV, FXD_PIX_UYVY};
    static const uint32_t sizes[][4] = {
        {1, 1, 3, 2}, {2, 3, 4, 2}, {7, 5, 9, 6}, {16, 4, 33, 7}, {33, 9, 40, 21}, {64, 3, 101, 17},
    };
    tu_rng r;
    size_t f, s;
    unsigned kind;
    (void)state;
    tu_rng_seed(&r, 4220);
    for (f = 0; f < 2; f++) {
        for (s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
            const uint32_t ow = sizes[s][0], oh = sizes[s][1], sw = sizes[s][2], sh = sizes[s][3];
            for (kind = 0; kind < 3; kind++) {
                built_map bm;
                fxd_map_kind mk = kind == 1u ? FXD_KIND_WEIGHTS : FXD_KIND_COORD;
                build_map(&bm, ow, oh, sw, sh, mk, kind == 2u ? 5u : 7u, FXD_SITING_422,
                          (uint32_t)(s * 7 + kind));
                assert_int_equal(bm.map.chroma_siting, FXD_SITING_422);
                p422_case(fmts[f], &bm.map, &r, FXD_KERNEL_SCALAR);
                p422_case(fmts[f], &bm.map, &r, FXD_KERNEL_AUTO);
                free_map(&bm);
            }
            { /* mesh: smooth warp, step 2..4 */
                smooth_map sm = {0.7 + 0.1 * (double)s, 0.8, 0.3, 0.2, 0.01, ow, oh};
                fxd_mesh_opts o = fxd_mesh_opts_default();
                uint8_t *buf = NULL;
                size_t len = 0;
                fxd_map m;
                o.siting = FXD_SITING_422;
                o.step = 2u + (unsigned)(s % 3u);
                o.frac_bits = 6u + (unsigned)f;
                assert_int_equal(fxd_mapgen_mesh(ow, oh, sw, sh, smooth_coord, &sm, &o, &buf, &len,
                                                 NULL), FXD_OK);
                assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
                assert_int_equal(m.chroma.type, FXD_SECT_MESH);
                p422_case(fmts[f], &m, &r, FXD_KERNEL_SCALAR);
                p422_case(fmts[f], &m, &r, FXD_KERNEL_AUTO);
                free(buf);
            }
        }
    }
}

/* Formats, helpers, and the errors of the packed path. */
static void test_packed422_errors(void **state)
{
    built_map m422, m420, gray;
    packed422 src, out;
    fxd_const_image cs;
    fxd_image di;
    fxd_fill f;
    uint32_t pw, ph;
    (void)state;
    assert_int_equal(fxd_pixfmt_planes(FXD_PIX_YUYV), 1);
    assert_int_equal(fxd_pixfmt_plane_bpp(FXD_PIX_UYVY, 0), 4);
    assert_int_equal(fxd_pixfmt_plane_bpp(FXD_PIX_UYVY, 1), 0);
    assert_true(fxd_pixfmt_is_422(FXD_PIX_YUYV) && fxd_pixfmt_is_422(FXD_PIX_UYVY));
    assert_false(fxd_pixfmt_is_422(FXD_PIX_NV12) || fxd_pixfmt_is_420(FXD_PIX_YUYV));
    assert_string_equal(fxd_pixfmt_name(FXD_PIX_YUYV), "yuyv");
    assert_string_equal(fxd_pixfmt_name(FXD_PIX_UYVY), "uyvy");
    f = fxd_fill_default(FXD_PIX_UYVY);
    assert_int_equal(f.v[0], 16);
    assert_int_equal(f.v[1], 128);
    assert_int_equal(f.v[2], 128);
    fxd_plane_dims(FXD_PIX_YUYV, 0, 7, 5, &pw, &ph);
    assert_int_equal(pw, 4);
    assert_int_equal(ph, 5);
    assert_int_equal(fxd_image_packed_size(FXD_PIX_YUYV, 7, 5), 80);
    assert_int_equal(fxd_image_packed_size(FXD_PIX_UYVY, 8, 5), 80);

    build_map(&m422, 9, 4, 12, 6, FXD_KIND_COORD, 8, FXD_SITING_422, 1);
    build_map(&m420, 9, 4, 12, 6, FXD_KIND_COORD, 8, FXD_SITING_CENTER, 1);
    build_map(&gray, 9, 4, 12, 6, FXD_KIND_COORD, 8, FXD_SITING_NONE, 1);
    assert_int_equal(m422.map.chroma.width, 5);
    assert_int_equal(m422.map.chroma.height, 4);
    assert_int_equal(m422.map.chroma.src_width, 6);
    assert_int_equal(m422.map.chroma.src_height, 6);
    p422_alloc(&src, 12, 6, 0, 0);
    p422_alloc(&out, 9, 4, 0, 0x5A);
    memset(&cs, 0, sizeof cs);
    memset(&di, 0, sizeof di);
    cs.fmt = di.fmt = FXD_PIX_YUYV;
    cs.width = 12;
    cs.height = 6;
    cs.data[0] = src.p;
    cs.stride[0] = src.stride;
    di.width = 9;
    di.height = 4;
    di.data[0] = out.p;
    di.stride[0] = out.stride;
    assert_int_equal(fxd_remap_frame(&m422.map, &cs, &di, NULL), FXD_OK);
    /* a 4:2:0 map or none does not serve YUYV; a 4:2:2 map does not serve NV12 */
    assert_int_equal(fxd_remap_frame(&m420.map, &cs, &di, NULL), FXD_E_FORMAT);
    assert_int_equal(fxd_remap_frame(&gray.map, &cs, &di, NULL), FXD_E_FORMAT);
    {
        tu_image a, b;
        fxd_const_image ca;
        tu_image_alloc(&a, FXD_PIX_NV12, 12, 6, 0);
        tu_image_alloc(&b, FXD_PIX_NV12, 9, 4, 0);
        ca = fxd_image_const(&a.img);
        assert_int_equal(fxd_remap_frame(&m422.map, &ca, &b.img, NULL), FXD_E_FORMAT);
        assert_int_equal(fxd_remap_frame(&m420.map, &ca, &b.img, NULL), FXD_OK);
        tu_image_free(&a);
        tu_image_free(&b);
    }
    /* a GRAY8 frame uses the luma plane of a 4:2:2 map */
    {
        tu_image a, b;
        fxd_const_image ca;
        tu_image_alloc(&a, FXD_PIX_GRAY8, 12, 6, 0);
        tu_image_alloc(&b, FXD_PIX_GRAY8, 9, 4, 0);
        ca = fxd_image_const(&a.img);
        assert_int_equal(fxd_remap_frame(&m422.map, &ca, &b.img, NULL), FXD_OK);
        tu_image_free(&a);
        tu_image_free(&b);
    }
    /* strides below 4 * ceil(W/2), NULL planes, formats that differ, bands */
    di.stride[0] = 4u * 5u - 1u;
    assert_int_equal(fxd_remap_frame(&m422.map, &cs, &di, NULL), FXD_E_STRIDE);
    di.stride[0] = out.stride;
    cs.stride[0] = 4u * 6u - 1u;
    assert_int_equal(fxd_remap_frame(&m422.map, &cs, &di, NULL), FXD_E_STRIDE);
    cs.stride[0] = src.stride;
    cs.data[0] = NULL;
    assert_int_equal(fxd_remap_frame(&m422.map, &cs, &di, NULL), FXD_E_ARG);
    cs.data[0] = src.p;
    cs.fmt = FXD_PIX_UYVY;
    assert_int_equal(fxd_remap_frame(&m422.map, &cs, &di, NULL), FXD_E_FORMAT);
    cs.fmt = FXD_PIX_YUYV;
    assert_int_equal(fxd_remap(&m422.map, &cs, &di, NULL, 2, 2), FXD_E_ARG);
    assert_int_equal(fxd_remap(&m422.map, &cs, &di, NULL, 0, 5), FXD_E_ARG);
    di.width = 8;
    assert_int_equal(fxd_remap_frame(&m422.map, &cs, &di, NULL), FXD_E_SIZE);
    di.width = 9;
    /* the default fill of an all-invalid map: Y 16, U V 128 */
    {
        rand_map rm = {12, 6, 3, 256};
        fxd_mapgen_opts o = fxd_mapgen_opts_default();
        built_map inv;
        uint32_t x;
        o.siting = FXD_SITING_422;
        assert_int_equal(fxd_mapgen_build(9, 4, 12, 6, rand_coord, &rm, &o, &inv.buf, &inv.len),
                         FXD_OK);
        assert_int_equal(fxd_map_open(&inv.map, inv.buf, inv.len), FXD_OK);
        memset(out.p, 0x5A, out.stride * out.h);
        assert_int_equal(fxd_remap(&inv.map, &cs, &di, NULL, 1, 3), FXD_OK);
        for (x = 0; x < 20u; x++) {
            assert_int_equal(out.p[x], 0x5A);                 /* row 0: not in the band */
            assert_int_equal(out.p[out.stride + x], x == 18u ? 0x5A /* padding Y */
                             : x % 2u == 0u ? 16 : 128);
            assert_int_equal(out.p[3 * out.stride + x], 0x5A); /* row 3 */
        }
        free_map(&inv);
    }
    free(src.p);
    free(out.p);
    free_map(&m422);
    free_map(&m420);
    free_map(&gray);
}


int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reference_gray_coord),
        cmocka_unit_test(test_reference_gray_weights),
        cmocka_unit_test(test_reference_all_formats),
        cmocka_unit_test(test_reference_u24),
        cmocka_unit_test(test_kinds_identical),
        cmocka_unit_test(test_row_bands),
        cmocka_unit_test(test_band_writes_only_its_rows),
        cmocka_unit_test(test_fill_values),
        cmocka_unit_test(test_argument_errors),
        cmocka_unit_test(test_status_strings),
        cmocka_unit_test(test_packed422_planar_reference),
        cmocka_unit_test(test_packed422_errors),
    };
    return cmocka_run_group_tests_name("core", tests, NULL, NULL);
}
