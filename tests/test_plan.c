/*
 * test_plan.c - the plan (fxdewarp/plan.h): fxd_plan_run gives fxd_remap's
 * bytes for every map kind, format and kernel; the kernel is the plan's,
 * not the process default's, and two threads with plans of different
 * kernels remap at once; every error; and the slice table: the source rows
 * fxd_plan_band_rows names are exactly the rows a band reads (a source
 * whose other rows are garbage gives the same bytes; a band's rows are its
 * footprint's).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/testutil.h"
#include "fxdewarp/io.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/plan.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"

enum { K_COORD16, K_COORD24, K_WEIGHTS, K_MESH, K_MESH_S2, NKINDS };

static const fxd_kernel kernels[] = {FXD_KERNEL_SCALAR, FXD_KERNEL_SSE2, FXD_KERNEL_AVX2,
                                     FXD_KERNEL_NEON};

typedef struct rnd_ctx {
    uint32_t sw, sh, seed;
} rnd_ctx;

/* A smooth warp with holes, and now and then a jump anywhere. */
static int rnd_fn(void *ctx, double u, double v, double *sx, double *sy)
{
    const rnd_ctx *c = ctx;
    uint32_t h = tu_hash3((uint32_t)(u * 2.0 + 8.0), (uint32_t)(v * 2.0 + 8.0), c->seed);
    if (h % 11u == 0u)
        return 0;
    if (h % 13u == 0u) {
        *sx = (double)(tu_hash3(h, 1, c->seed) % (c->sw * 16u)) / 16.0 - 0.4;
        *sy = (double)(tu_hash3(h, 2, c->seed) % (c->sh * 16u)) / 16.0 - 0.4;
    } else {
        *sx = 0.43 * u + 0.08 * v + 2.3;
        *sy = 0.12 * u + 0.61 * v + 1.4 + 0.002 * u * u;
    }
    return 1;
}

/* A map of kind k with the chroma `siting` (FXD_SITING_NONE, a 4:2:0
 * siting or FXD_SITING_422). */
static uint8_t *make_map(int k, fxd_chroma_siting siting, uint32_t ow, uint32_t oh, uint32_t sw,
                         uint32_t sh, uint32_t seed, size_t *len)
{
    uint8_t *buf = NULL;
    rnd_ctx rc;
    rc.sw = sw;
    rc.sh = sh;
    rc.seed = seed;
    if (k == K_MESH || k == K_MESH_S2) {
        fxd_mesh_opts o = fxd_mesh_opts_default();
        o.siting = siting;
        if (k == K_MESH_S2) {
            o.step = 2;
            o.frac_bits = 5;
            o.vertex_format = FXD_EFMT_VERTEX_S24;
        }
        assert_int_equal(fxd_mapgen_mesh(ow, oh, sw, sh, rnd_fn, &rc, &o, &buf, len, NULL),
                         FXD_OK);
    } else {
        fxd_mapgen_opts o = fxd_mapgen_opts_default();
        o.siting = siting;
        o.frac_bits = k == K_COORD16 ? 5u : k == K_WEIGHTS ? 6u : 8u;
        o.kind = k == K_WEIGHTS ? FXD_KIND_WEIGHTS : FXD_KIND_COORD;
        if (k == K_COORD24)
            o.entry_format = FXD_EFMT_COORD_U24;
        assert_int_equal(fxd_mapgen_build(ow, oh, sw, sh, rnd_fn, &rc, &o, &buf, len), FXD_OK);
    }
    return buf;
}

static fxd_chroma_siting siting_for(fxd_pixfmt fmt, uint32_t i)
{
    if (fmt == FXD_PIX_YUYV || fmt == FXD_PIX_UYVY)
        return FXD_SITING_422;
    if (fmt == FXD_PIX_NV12 || fmt == FXD_PIX_I420)
        return i % 2u ? FXD_SITING_CENTER : FXD_SITING_LEFT;
    return FXD_SITING_NONE;
}

static const fxd_pixfmt formats[] = {FXD_PIX_GRAY8, FXD_PIX_RGB24, FXD_PIX_RGBA, FXD_PIX_NV12,
                                     FXD_PIX_I420, FXD_PIX_YUYV, FXD_PIX_UYVY};
#define NFORMATS (sizeof formats / sizeof formats[0])

static const fxd_const_image *cimg(const tu_image *t, fxd_const_image *c)
{
    *c = fxd_image_const(&t->img);
    return c;
}

/* ---- Same bytes as fxd_remap ----------------------------------------------------- */

static void test_run_matches_remap(void **state)
{
    tu_rng r;
    uint32_t i;
    (void)state;
    tu_rng_seed(&r, 14);
    for (i = 0; i < 70; i++) {
        const fxd_pixfmt fmt = formats[i % NFORMATS];
        const int kind = (int)((i / NFORMATS) % NKINDS);
        const uint32_t ow = 2u * (3u + tu_rng_below(&r, 30)), oh = 2u + tu_rng_below(&r, 40);
        const uint32_t sw = 2u * (4u + tu_rng_below(&r, 25)), sh = 4u + tu_rng_below(&r, 40);
        size_t len;
        uint8_t *buf = make_map(kind, siting_for(fmt, i), ow, oh, sw, sh, i, &len);
        fxd_map m;
        tu_image src, ref, out;
        fxd_const_image cs;
        size_t k;
        assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
        tu_image_alloc(&src, fmt, sw, sh, tu_rng_below(&r, 9));
        tu_image_randomize(&src, &r);
        tu_image_alloc(&ref, fmt, ow, oh, tu_rng_below(&r, 5));
        tu_image_alloc(&out, fmt, ow, oh, tu_rng_below(&r, 5));
        assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_SCALAR), FXD_OK);
        assert_int_equal(fxd_remap_frame(&m, cimg(&src, &cs), &ref.img, NULL), FXD_OK);
        for (k = 0; k < sizeof kernels / sizeof kernels[0]; k++) {
            fxd_plan plan;
            uint32_t y0, y1;
            int st = fxd_plan_init(&plan, &m, fmt, src.img.stride, out.img.stride, kernels[k]);
            if (st == FXD_E_UNSUPPORTED)
                continue; /* not on this build or CPU */
            assert_int_equal(st, FXD_OK);
            assert_int_equal(plan.kernel, kernels[k]);
            /* whole rows, or blocks of any even size (plan.h): the same bytes */
            if (i % 3u != 0u) {
                plan.block_w = 2u * (1u + tu_rng_below(&r, 12));
                plan.block_h = 2u * (1u + tu_rng_below(&r, 8));
            }
            tu_image_randomize(&out, &r);
            /* random bands that partition the frame */
            for (y0 = 0; y0 < oh; y0 = y1) {
                y1 = y0 + 1u + tu_rng_below(&r, 9);
                if (y1 > oh)
                    y1 = oh;
                assert_int_equal(fxd_plan_run(&plan, cimg(&src, &cs), &out.img, NULL, y0, y1),
                                 FXD_OK);
            }
            if (!tu_image_equal(&ref.img, &out.img))
                fail_msg("map %u (%s, kind %d, %ux%u from %ux%u): kernel %s, blocks %ux%u differs",
                         i, fxd_pixfmt_name(fmt), kind, ow, oh, sw, sh,
                         fxd_plan_kernel_name(&plan), plan.block_w, plan.block_h);
            assert_true(tu_image_guards_ok(&out));
        }
        assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_AUTO), FXD_OK);
        tu_image_free(&src);
        tu_image_free(&ref);
        tu_image_free(&out);
        free(buf);
    }
}

/* ---- The plan's kernel, not the process's ---------------------------------------- */

typedef struct job {
    const fxd_plan *plan;
    const fxd_const_image *src;
    fxd_image *dst;
    int rounds, status;
} job;

static void *run_job(void *arg)
{
    job *j = arg;
    int i;
    for (i = 0; i < j->rounds && j->status == FXD_OK; i++)
        j->status = fxd_plan_run(j->plan, j->src, j->dst, NULL, 0, j->dst->height);
    return NULL;
}

static void test_plan_kernel_is_its_own(void **state)
{
    size_t len;
    uint8_t *buf = make_map(K_MESH, FXD_SITING_CENTER, 190, 77, 150, 120, 3, &len);
    fxd_map m;
    tu_image src, ref, a, b;
    fxd_const_image cs;
    fxd_plan pa, pb;
    fxd_kernel fast = FXD_KERNEL_SCALAR;
    job ja, jb;
    pthread_t ta, tb;
    tu_rng r;
    size_t k;
    (void)state;
    tu_rng_seed(&r, 5);
    assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
    tu_image_alloc(&src, FXD_PIX_NV12, 150, 120, 3);
    tu_image_randomize(&src, &r);
    tu_image_alloc(&ref, FXD_PIX_NV12, 190, 77, 0);
    tu_image_alloc(&a, FXD_PIX_NV12, 190, 77, 0);
    tu_image_alloc(&b, FXD_PIX_NV12, 190, 77, 0);
    for (k = 1; k < sizeof kernels / sizeof kernels[0]; k++)
        if (fxd_plan_init(&pa, &m, FXD_PIX_NV12, src.img.stride, a.img.stride, kernels[k]) ==
            FXD_OK)
            fast = kernels[k];
    assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_SCALAR), FXD_OK);
    assert_int_equal(fxd_remap_frame(&m, cimg(&src, &cs), &ref.img, NULL), FXD_OK);
    assert_int_equal(fxd_plan_init(&pa, &m, FXD_PIX_NV12, src.img.stride, a.img.stride, fast),
                     FXD_OK);
    assert_int_equal(fxd_plan_init(&pb, &m, FXD_PIX_NV12, src.img.stride, b.img.stride,
                                   FXD_KERNEL_SCALAR),
                     FXD_OK);
    /* the process default changes; the plans do not */
    assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_AUTO), FXD_OK);
    assert_int_equal(pa.kernel, fast);
    assert_int_equal(pb.kernel, FXD_KERNEL_SCALAR);
    assert_string_equal(fxd_plan_kernel_name(&pb), "scalar");
    ja.plan = &pa;
    jb.plan = &pb;
    ja.src = jb.src = &cs;
    ja.dst = &a.img;
    jb.dst = &b.img;
    ja.rounds = jb.rounds = 20;
    ja.status = jb.status = FXD_OK;
    assert_int_equal(pthread_create(&ta, NULL, run_job, &ja), 0);
    assert_int_equal(pthread_create(&tb, NULL, run_job, &jb), 0);
    assert_int_equal(pthread_join(ta, NULL), 0);
    assert_int_equal(pthread_join(tb, NULL), 0);
    assert_int_equal(ja.status, FXD_OK);
    assert_int_equal(jb.status, FXD_OK);
    assert_true(tu_image_equal(&ref.img, &a.img));
    assert_true(tu_image_equal(&ref.img, &b.img));
    tu_image_free(&src);
    tu_image_free(&ref);
    tu_image_free(&a);
    tu_image_free(&b);
    free(buf);
}

/* ---- Errors ------------------------------------------------------------------------ */

static void test_errors(void **state)
{
    size_t len, len422;
    uint8_t *buf = make_map(K_COORD16, FXD_SITING_NONE, 20, 10, 30, 20, 1, &len);
    uint8_t *b422 = make_map(K_COORD24, FXD_SITING_422, 20, 10, 30, 20, 2, &len422);
    fxd_map m, m422, empty;
    fxd_plan plan;
    tu_image src, dst, nv;
    fxd_const_image cs, cn;
    const size_t ss[3] = {30, 0, 0}, ds[3] = {20, 0, 0}, small[3] = {29, 0, 0}, dsmall[3] = {19, 0, 0};
    (void)state;
    assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
    assert_int_equal(fxd_map_open(&m422, b422, len422), FXD_OK);
    memset(&empty, 0, sizeof empty);
    assert_int_equal(fxd_plan_init(NULL, &m, FXD_PIX_GRAY8, ss, ds, 0), FXD_E_ARG);
    assert_int_equal(fxd_plan_init(&plan, NULL, FXD_PIX_GRAY8, ss, ds, 0), FXD_E_ARG);
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, NULL, ds, 0), FXD_E_ARG);
    assert_int_equal(fxd_plan_init(&plan, &empty, FXD_PIX_GRAY8, ss, ds, 0), FXD_E_ARG);
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_NONE, ss, ds, 0), FXD_E_FORMAT);
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_NV12, ss, ds, 0), FXD_E_FORMAT);
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_YUYV, ss, ds, 0), FXD_E_FORMAT);
    assert_int_equal(fxd_plan_init(&plan, &m422, FXD_PIX_I420, ss, ds, 0), FXD_E_FORMAT);
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, small, ds, 0), FXD_E_STRIDE);
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, ss, dsmall, 0), FXD_E_STRIDE);
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_RGB24, ss, ds, 0), FXD_E_STRIDE);
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, ss, ds, (fxd_kernel)77), FXD_E_ARG);
#if !defined(__x86_64__)
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, ss, ds, FXD_KERNEL_AVX2),
                     FXD_E_UNSUPPORTED);
#endif
#if !defined(__aarch64__) && !defined(__ARM_NEON)
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, ss, ds, FXD_KERNEL_NEON),
                     FXD_E_UNSUPPORTED);
#endif

    {
        /* a stride the SIMD kernels cannot address: scalar, and said so */
        const size_t wide[3] = {40000, 0, 0};
        size_t k;
        assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, wide, ds, FXD_KERNEL_AUTO), FXD_OK);
        assert_int_equal(plan.kernel, FXD_KERNEL_SCALAR);
        for (k = 1; k < sizeof kernels / sizeof kernels[0]; k++) {
            int st = fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, wide, ds, kernels[k]);
            assert_int_equal(st, FXD_E_UNSUPPORTED);
        }
    }
    tu_image_alloc(&src, FXD_PIX_GRAY8, 30, 20, 2);
    tu_image_alloc(&dst, FXD_PIX_GRAY8, 20, 10, 2);
    tu_image_alloc(&nv, FXD_PIX_NV12, 30, 20, 2);
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, src.img.stride, dst.img.stride,
                                   FXD_KERNEL_AUTO),
                     FXD_OK);
    assert_int_not_equal(plan.kernel, FXD_KERNEL_AUTO);
    assert_int_equal(fxd_plan_run(NULL, cimg(&src, &cs), &dst.img, NULL, 0, 10), FXD_E_ARG);
    assert_int_equal(fxd_plan_run(&plan, NULL, &dst.img, NULL, 0, 10), FXD_E_ARG);
    assert_int_equal(fxd_plan_run(&plan, cimg(&src, &cs), &dst.img, NULL, 5, 5), FXD_E_ARG);
    assert_int_equal(fxd_plan_run(&plan, cimg(&src, &cs), &dst.img, NULL, 0, 11), FXD_E_ARG);
    assert_int_equal(fxd_plan_run(&plan, cimg(&nv, &cn), &dst.img, NULL, 0, 10), FXD_E_FORMAT);
    dst.img.width = 19;
    assert_int_equal(fxd_plan_run(&plan, cimg(&src, &cs), &dst.img, NULL, 0, 10), FXD_E_SIZE);
    dst.img.width = 20;
    dst.img.stride[0]++; /* not the planned stride */
    assert_int_equal(fxd_plan_run(&plan, cimg(&src, &cs), &dst.img, NULL, 0, 10), FXD_E_STRIDE);
    dst.img.stride[0]--;
    assert_int_equal(fxd_plan_run(&plan, cimg(&src, &cs), &dst.img, NULL, 0, 10), FXD_OK);
    {
        uint32_t first, last;
        assert_int_equal(fxd_plan_band_rows(&plan, 3, 3, &first, &last), FXD_E_ARG);
        assert_int_equal(fxd_plan_band_rows(&plan, 0, 11, &first, &last), FXD_E_ARG);
        assert_int_equal(fxd_plan_band_rows(&plan, 0, 10, NULL, &last), FXD_E_ARG);
        assert_int_equal(fxd_plan_band_rows(NULL, 0, 10, &first, &last), FXD_E_ARG);
    }
    tu_image_free(&src);
    tu_image_free(&dst);
    tu_image_free(&nv);
    free(buf);
    free(b422);
}

/* ---- The slice table ------------------------------------------------------------- */

/* Rows [first, last] of src kept, every other row overwritten with noise:
 * what a band may find in a line buffer beyond the rows it was promised.
 * A 4:2:0 chroma row c stays when luma row 2c does. */
static void keep_rows(const tu_image *src, tu_image *win, uint32_t first, uint32_t last, tu_rng *r)
{
    const unsigned np = fxd_pixfmt_planes(src->img.fmt);
    const int sub = fxd_pixfmt_is_420(src->img.fmt);
    unsigned p;
    uint32_t y, h, x;
    for (p = 0; p < np; p++) {
        uint32_t pw, ph;
        size_t row;
        fxd_plane_dims(src->img.fmt, p, src->img.width, src->img.height, &pw, &ph);
        row = (size_t)pw * fxd_pixfmt_plane_bpp(src->img.fmt, p);
        h = ph;
        for (y = 0; y < h; y++) {
            const uint32_t ly = p != 0u && sub ? 2u * y : y;
            uint8_t *d = win->img.data[p] + (size_t)y * win->img.stride[p];
            if (ly >= first && ly <= last)
                memcpy(d, src->img.data[p] + (size_t)y * src->img.stride[p], row);
            else
                for (x = 0; x < row; x++)
                    d[x] = (uint8_t)tu_rng_u32(r);
        }
    }
}

static void test_band_rows(void **state)
{
    tu_rng r;
    uint32_t i;
    (void)state;
    tu_rng_seed(&r, 77);
    for (i = 0; i < 42; i++) {
        const fxd_pixfmt fmt = formats[i % NFORMATS];
        const int kind = (int)((i / 3u) % NKINDS);
        const uint32_t ow = 2u * (4u + tu_rng_below(&r, 40)), oh = 20u + tu_rng_below(&r, 300);
        const uint32_t sw = 2u * (8u + tu_rng_below(&r, 30)), sh = 8u + tu_rng_below(&r, 200);
        size_t len;
        uint8_t *buf = make_map(kind, siting_for(fmt, i), ow, oh, sw, sh, 100u + i, &len);
        fxd_map m;
        fxd_plan plan;
        tu_image src, win, ref, out;
        fxd_const_image cs, cw;
        uint32_t y0;
        assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
        tu_image_alloc(&src, fmt, sw, sh, 1);
        tu_image_randomize(&src, &r);
        tu_image_alloc(&win, fmt, sw, sh, 1);
        tu_image_alloc(&ref, fmt, ow, oh, 0);
        tu_image_alloc(&out, fmt, ow, oh, 0);
        assert_int_equal(fxd_plan_init(&plan, &m, fmt, src.img.stride, out.img.stride,
                                       FXD_KERNEL_AUTO),
                         FXD_OK);
        assert_true(plan.band_h >= 1u && (plan.band_h & (plan.band_h - 1u)) == 0u);
        assert_true(plan.nbands <= FXD_PLAN_BANDS);
        assert_true(plan.nbands * plan.band_h >= oh && (plan.nbands - 1u) * plan.band_h < oh);
        assert_int_equal(fxd_plan_run(&plan, cimg(&src, &cs), &ref.img, NULL, 0, oh), FXD_OK);
        for (y0 = 0; y0 < oh; y0 += plan.band_h) {
            const uint32_t y1 = y0 + plan.band_h < oh ? y0 + plan.band_h : oh;
            uint32_t first, last;
            fxd_rect o, fr;
            assert_int_equal(fxd_plan_band_rows(&plan, y0, y1, &first, &last), FXD_OK);
            /* exactly the full plane's footprint, widened by the chroma's */
            o.x = 0;
            o.w = ow;
            o.y = y0;
            o.h = y1 - y0;
            assert_int_equal(fxd_map_plane_footprint(&m.full, &o, &fr), FXD_OK);
            if (fr.h != 0u) {
                assert_true(first <= fr.y);
                assert_true(last >= fr.y + fr.h - 1u);
            }
            if (first <= last) {
                assert_true(last < sh);
            } else {
                assert_int_equal(fr.h, 0);
            }
            /* enough: the band's bytes from a source holding only those rows */
            keep_rows(&src, &win, first, last, &r);
            assert_int_equal(fxd_plan_run(&plan, cimg(&win, &cw), &out.img, NULL, y0, y1),
                             FXD_OK);
        }
        if (!tu_image_equal(&ref.img, &out.img))
            fail_msg("map %u (%s, kind %d): a band read a row outside its band_rows", i,
                     fxd_pixfmt_name(fmt), kind);
        /* a band of several table bands is their union */
        if (plan.nbands >= 3u) {
            uint32_t f1, l1, f2, l2, f, l;
            assert_int_equal(fxd_plan_band_rows(&plan, 0, plan.band_h, &f1, &l1), FXD_OK);
            assert_int_equal(fxd_plan_band_rows(&plan, plan.band_h, 2u * plan.band_h, &f2, &l2),
                             FXD_OK);
            assert_int_equal(fxd_plan_band_rows(&plan, 0, 2u * plan.band_h, &f, &l), FXD_OK);
            if (f1 <= l1 && f2 <= l2) {
                assert_int_equal(f, f1 < f2 ? f1 : f2);
                assert_int_equal(l, l1 > l2 ? l1 : l2);
            }
        }
        tu_image_free(&src);
        tu_image_free(&win);
        tu_image_free(&ref);
        tu_image_free(&out);
        free(buf);
    }
}

/* A map that reads nothing: every band's rows are empty. */
static int nowhere(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx;
    (void)u;
    (void)v;
    (void)sx;
    (void)sy;
    return 0;
}

static void test_band_rows_empty(void **state)
{
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *buf = NULL;
    size_t len;
    fxd_map m;
    fxd_plan plan;
    const size_t ss[3] = {16, 0, 0}, ds[3] = {12, 0, 0};
    uint32_t first, last;
    (void)state;
    assert_int_equal(fxd_mapgen_build(12, 9, 16, 8, nowhere, NULL, &o, &buf, &len), FXD_OK);
    assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, ss, ds, FXD_KERNEL_SCALAR), FXD_OK);
    assert_int_equal(fxd_plan_band_rows(&plan, 0, 9, &first, &last), FXD_OK);
    assert_true(first > last);
    free(buf);
}

/* ---- Windows and rings ------------------------------------------------------ */

/* A window of src's rows [first, last] (4:2:0 chroma rows [first/2,
 * last/2]) in exactly sized heap blocks, so a read outside it is caught
 * (ASan, valgrind); strides as src's. */
typedef struct window {
    fxd_const_image img;
    uint8_t *mem[FXD_MAX_PLANES];
} window;

static void window_make(window *w, const tu_image *src, uint32_t first, uint32_t last)
{
    const fxd_pixfmt fmt = src->img.fmt;
    const unsigned np = fxd_pixfmt_planes(fmt);
    unsigned p;
    memset(w, 0, sizeof *w);
    w->img.fmt = fmt;
    w->img.width = src->img.width;
    w->img.height = last - first + 1u;
    for (p = 0; p < np; p++) {
        const int sub = p != 0u && fxd_pixfmt_is_420(fmt);
        const uint32_t r0 = sub ? first / 2u : first, r1 = sub ? last / 2u : last;
        uint32_t pw, ph;
        size_t row, ss = src->img.stride[p];
        fxd_plane_dims(fmt, p, src->img.width, src->img.height, &pw, &ph);
        row = (size_t)pw * fxd_pixfmt_plane_bpp(fmt, p);
        w->mem[p] = malloc(ss * (r1 - r0) + row);
        assert_non_null(w->mem[p]);
        memcpy(w->mem[p], src->img.data[p] + (size_t)r0 * ss, ss * (r1 - r0) + row);
        w->img.data[p] = w->mem[p];
        w->img.stride[p] = ss;
    }
}

static void window_free(window *w)
{
    unsigned p;
    for (p = 0; p < FXD_MAX_PLANES; p++)
        free(w->mem[p]);
}

static void test_window(void **state)
{
    tu_rng r;
    uint32_t i;
    (void)state;
    tu_rng_seed(&r, 31);
    for (i = 0; i < 35; i++) {
        const fxd_pixfmt fmt = formats[i % NFORMATS];
        const int kind = (int)((i / NFORMATS) % NKINDS);
        const uint32_t ow = 2u * (4u + tu_rng_below(&r, 40)), oh = 20u + tu_rng_below(&r, 300);
        const uint32_t sw = 2u * (8u + tu_rng_below(&r, 30)), sh = 8u + tu_rng_below(&r, 200);
        size_t len;
        uint8_t *buf = make_map(kind, siting_for(fmt, i), ow, oh, sw, sh, 300u + i, &len);
        fxd_map m;
        fxd_plan plan;
        tu_image src, ref, out;
        fxd_const_image cs;
        uint32_t y0, bad = 0;
        assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
        tu_image_alloc(&src, fmt, sw, sh, 2);
        tu_image_randomize(&src, &r);
        tu_image_alloc(&ref, fmt, ow, oh, 0);
        tu_image_alloc(&out, fmt, ow, oh, 0);
        assert_int_equal(fxd_plan_init(&plan, &m, fmt, src.img.stride, out.img.stride,
                                       FXD_KERNEL_AUTO),
                         FXD_OK);
        assert_int_equal(fxd_plan_run(&plan, cimg(&src, &cs), &ref.img, NULL, 0, oh), FXD_OK);
        tu_image_randomize(&out, &r);
        for (y0 = 0; y0 < oh; y0 += plan.band_h) {
            const uint32_t y1 = y0 + plan.band_h < oh ? y0 + plan.band_h : oh;
            uint32_t first, last;
            window w;
            assert_int_equal(fxd_plan_band_rows(&plan, y0, y1, &first, &last), FXD_OK);
            if (first > last) { /* reads nothing: any one row will do */
                first = 0;
                last = 0;
            }
            if (fxd_pixfmt_is_420(fmt))
                first &= ~1u;
            window_make(&w, &src, first, last);
            assert_int_equal(fxd_plan_run_window(&plan, &w.img, first, &out.img, NULL, y0, y1),
                             FXD_OK);
            /* one row short at either end: refused, nothing written */
            if (last > first + 1u && !bad) {
                tu_image before;
                window s;
                tu_image_alloc(&before, fmt, ow, oh, 0);
                memcpy(before.buf.p, out.buf.p, out.buf.len);
                window_make(&s, &src, first, last - 1u);
                assert_int_equal(fxd_plan_run_window(&plan, &s.img, first, &out.img, NULL, y0,
                                                     y1),
                                 FXD_E_WINDOW);
                window_free(&s);
                if (!fxd_pixfmt_is_420(fmt)) {
                    window_make(&s, &src, first + 1u, last);
                    assert_int_equal(fxd_plan_run_window(&plan, &s.img, first + 1u, &out.img,
                                                         NULL, y0, y1),
                                     FXD_E_WINDOW);
                    window_free(&s);
                }
                assert_memory_equal(before.buf.p, out.buf.p, out.buf.len);
                tu_image_free(&before);
                bad = 1;
            }
            window_free(&w);
        }
        if (!tu_image_equal(&ref.img, &out.img))
            fail_msg("map %u (%s, kind %d): the windowed bands differ from the frame", i,
                     fxd_pixfmt_name(fmt), kind);
        tu_image_free(&src);
        tu_image_free(&ref);
        tu_image_free(&out);
        free(buf);
    }
}

static void test_window_errors(void **state)
{
    size_t len;
    uint8_t *buf = make_map(K_COORD16, FXD_SITING_CENTER, 20, 10, 30, 20, 1, &len);
    fxd_map m;
    fxd_plan plan;
    tu_image src, dst;
    fxd_const_image cs, w;
    (void)state;
    assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
    tu_image_alloc(&src, FXD_PIX_NV12, 30, 20, 0);
    tu_image_alloc(&dst, FXD_PIX_NV12, 20, 10, 0);
    assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_NV12, src.img.stride, dst.img.stride,
                                   FXD_KERNEL_SCALAR),
                     FXD_OK);
    w = *cimg(&src, &cs);
    assert_int_equal(fxd_plan_run_window(NULL, &w, 0, &dst.img, NULL, 0, 10), FXD_E_ARG);
    assert_int_equal(fxd_plan_run_window(&plan, NULL, 0, &dst.img, NULL, 0, 10), FXD_E_ARG);
    assert_int_equal(fxd_plan_run_window(&plan, &w, 0, &dst.img, NULL, 0, 10), FXD_OK);
    assert_int_equal(fxd_plan_run_window(&plan, &w, 1, &dst.img, NULL, 0, 10), FXD_E_SIZE);
    w.height = 4;
    assert_int_equal(fxd_plan_run_window(&plan, &w, 3, &dst.img, NULL, 0, 10), FXD_E_ARG);
    assert_int_equal(fxd_plan_run_window(&plan, &w, 20, &dst.img, NULL, 0, 10), FXD_E_SIZE);
    w.width = 29;
    assert_int_equal(fxd_plan_run_window(&plan, &w, 0, &dst.img, NULL, 0, 10), FXD_E_SIZE);
    w.width = 30;
    w.fmt = FXD_PIX_I420;
    assert_int_equal(fxd_plan_run_window(&plan, &w, 0, &dst.img, NULL, 0, 10), FXD_E_FORMAT);
    /* the same through a ring */
    w = *cimg(&src, &cs);
    assert_int_equal(fxd_plan_run_ring(NULL, &w, 0, &dst.img, NULL, 0, 10), FXD_E_ARG);
    assert_int_equal(fxd_plan_run_ring(&plan, NULL, 0, &dst.img, NULL, 0, 10), FXD_E_ARG);
    assert_int_equal(fxd_plan_run_ring(&plan, &w, 0, &dst.img, NULL, 0, 10), FXD_OK);
    /* a ring whose oldest row is past the first the band reads */
    assert_int_equal(fxd_plan_run_ring(&plan, &w, 2, &dst.img, NULL, 0, 1), FXD_E_WINDOW);
    assert_int_equal(fxd_plan_run_ring(&plan, &w, 20, &dst.img, NULL, 0, 10), FXD_E_SIZE);
    assert_int_equal(fxd_plan_run_ring(&plan, &w, 1, &dst.img, NULL, 0, 10), FXD_E_ARG);
    w.height = 7; /* a 4:2:0 ring of an odd height */
    assert_int_equal(fxd_plan_run_ring(&plan, &w, 0, &dst.img, NULL, 0, 10), FXD_E_ARG);
    w.height = 20;
    w.width = 29;
    assert_int_equal(fxd_plan_run_ring(&plan, &w, 0, &dst.img, NULL, 0, 10), FXD_E_SIZE);
    assert_string_equal(fxd_status_str(FXD_E_WINDOW), "source window lacks rows the band reads");
    tu_image_free(&src);
    tu_image_free(&dst);
    free(buf);
}

/* A sensor delivering `slice` rows at a time into a ring of N rows (N
 * from fxd_slice_ring_rows, plus `extra`; even for 4:2:0): luma row y goes
 * to ring row y mod N, 4:2:0 chroma row c to chroma ring row c mod N/2 as
 * its second luma row arrives. Each band runs, through fxd_plan_run_ring,
 * as soon as its rows are in; the rest of the ring holds rows overwritten
 * or not yet written. */
static void ring_run(const fxd_map *m, fxd_pixfmt fmt, fxd_kernel kernel, uint32_t slice,
                     uint32_t extra, const tu_image *src, const tu_image *ref,
                     uint32_t *ring_rows)
{
    const unsigned np = fxd_pixfmt_planes(fmt);
    const int c420 = fxd_pixfmt_is_420(fmt);
    const uint32_t h = m->src_height;
    fxd_plan plan;
    tu_image out;
    uint32_t N, M, arrived = 0, next = 0;
    uint8_t *ring[FXD_MAX_PLANES] = {NULL, NULL, NULL};
    fxd_const_image w;
    unsigned p;
    tu_image_alloc(&out, fmt, m->out_width, m->out_height, 0);
    assert_int_equal(fxd_plan_init(&plan, m, fmt, src->img.stride, out.img.stride, kernel),
                     FXD_OK);
    assert_int_equal(fxd_slice_ring_rows(&plan, slice, &N, &M), FXD_OK);
    assert_true(N >= M);
    assert_true(N <= h);
    *ring_rows = N;
    N += extra;
    if (c420)
        N += N & 1u;
    memset(&w, 0, sizeof w);
    w.fmt = fmt;
    w.width = m->src_width;
    w.height = N;
    for (p = 0; p < np; p++) {
        const size_t bytes = src->img.stride[p] * (p != 0u && c420 ? N / 2u : N);
        ring[p] = malloc(bytes);
        assert_non_null(ring[p]);
        memset(ring[p], 0x5A, bytes);
        w.data[p] = ring[p];
        w.stride[p] = src->img.stride[p];
    }
    while (next < plan.nbands) {
        const uint32_t to = h - arrived < slice ? h : arrived + slice;
        for (; arrived < to; arrived++)
            for (p = 0; p < np; p++) {
                const size_t ss = src->img.stride[p];
                const int sub = p != 0u && c420;
                const uint32_t row = sub ? arrived / 2u : arrived, n = sub ? N / 2u : N;
                if (sub && (arrived & 1u) == 0u && arrived + 1u < h)
                    continue; /* the chroma row comes with its second luma row */
                memcpy(ring[p] + (size_t)(row % n) * ss, src->img.data[p] + (size_t)row * ss,
                       ss);
            }
        while (next < plan.nbands) {
            const uint32_t y0 = next * plan.band_h;
            const uint32_t y1 = y0 + plan.band_h < m->out_height ? y0 + plan.band_h
                                                                   : m->out_height;
            uint32_t first, last, oldest = arrived > N ? arrived - N : 0u;
            assert_int_equal(fxd_plan_band_rows(&plan, y0, y1, &first, &last), FXD_OK);
            if (first <= last && last >= arrived)
                break; /* its rows are not all in */
            if (c420)
                oldest += oldest & 1u;
            assert_int_equal(fxd_plan_run_ring(&plan, &w, oldest, &out.img, NULL, y0, y1),
                             FXD_OK);
            /* a ring one row shorter than the band's reach is refused */
            if (first <= last && first > 0u && !c420)
                assert_int_equal(fxd_plan_run_ring(&plan, &w, first + 1u > last ? last : first + 1u,
                                                   &out.img, NULL, y0, y1),
                                 FXD_E_WINDOW);
            next++;
        }
    }
    if (!tu_image_equal(&ref->img, &out.img))
        fail_msg("%s (%s), %u-row slices, ring %u rows: the output differs from the frame's",
                 fxd_pixfmt_name(fmt), fxd_plan_kernel_name(&plan), slice, N);
    for (p = 0; p < np; p++)
        free(ring[p]);
    tu_image_free(&out);
}

static void test_ring(void **state)
{
    tu_rng r;
    uint32_t i;
    (void)state;
    tu_rng_seed(&r, 8);
    for (i = 0; i < 42; i++) {
        const fxd_pixfmt fmt = formats[i % NFORMATS];
        const int kind = (int)(i % NKINDS);
        const fxd_kernel kernel = (i / NFORMATS) % 2u ? FXD_KERNEL_SCALAR : FXD_KERNEL_AUTO;
        const uint32_t ow = 2u * (8u + tu_rng_below(&r, 30)), oh = 40u + tu_rng_below(&r, 200);
        const uint32_t sw = 2u * (8u + tu_rng_below(&r, 30)), sh = 30u + tu_rng_below(&r, 200);
        const uint32_t slice = 1u + tu_rng_below(&r, 20), extra = tu_rng_below(&r, 3) * 7u;
        size_t len;
        uint8_t *buf = make_map(kind, siting_for(fmt, i), ow, oh, sw, sh, 500u + i, &len);
        fxd_map m;
        tu_image src, ref;
        fxd_const_image cs;
        uint32_t n;
        assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
        tu_image_alloc(&src, fmt, sw, sh, 0);
        tu_image_randomize(&src, &r);
        tu_image_alloc(&ref, fmt, ow, oh, 0);
        assert_int_equal(fxd_remap_frame(&m, cimg(&src, &cs), &ref.img, NULL), FXD_OK);
        ring_run(&m, fmt, kernel, slice, extra, &src, &ref, &n);
        tu_image_free(&src);
        tu_image_free(&ref);
        free(buf);
    }
}

/* examples/slice_ring on a lens map (FXD_BIN: the tools' directory; the
 * example is in ../examples; FXD_RUNNER runs target binaries). */
static void test_example(void **state)
{
    const char *bin = getenv("FXD_BIN"), *runner = getenv("FXD_RUNNER");
    char dir[] = "/tmp/fxd-plan-XXXXXX", path[512], cmd[2048], line[512] = "";
    fxd_lens lens;
    fxd_view view;
    fxd_mesh_opts o = fxd_mesh_opts_default();
    uint8_t *buf = NULL;
    size_t len;
    FILE *fp;
    int rc;
    (void)state;
    if (bin == NULL || bin[0] == '\0') {
        print_message("skipped: FXD_BIN is not set (run through make check)\n");
        skip();
    }
    assert_int_equal(fxd_lens_init_circle(&lens, FXD_PROJ_EQUIDISTANT, 640, 640, 319.5, 319.5,
                                          320.0, 3.14159265358979323846),
                     FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&view, 640, 360, 2.0944), FXD_OK);
    assert_int_equal(fxd_mapgen_mesh_lens(&lens, &view, &o, &buf, &len, NULL), FXD_OK);
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/view.fxdmap", dir);
    assert_int_equal(fxd_file_write_atomic(path, buf, len), FXD_OK);
    snprintf(cmd, sizeof cmd, "%s '%s/../examples/slice_ring' '%s' 16 2>&1",
             runner != NULL ? runner : "", bin, path);
    fp = popen(cmd, "r");
    assert_non_null(fp);
    if (fgets(line, sizeof line, fp) == NULL)
        line[0] = '\0';
    rc = pclose(fp);
    print_message("%s", line);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(line, "the same bytes as the whole frame"));
    /* fxd-map info reports the same ring for 16-row slices */
    {
        fxd_map m;
        fxd_plan plan;
        const size_t ss[3] = {640, 0, 0}, ds[3] = {640, 0, 0};
        uint32_t n, w;
        char want[160];
        assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
        assert_int_equal(fxd_plan_init(&plan, &m, FXD_PIX_GRAY8, ss, ds, FXD_KERNEL_SCALAR),
                         FXD_OK);
        assert_int_equal(fxd_slice_ring_rows(&plan, 16, &n, &w), FXD_OK);
        snprintf(want, sizeof want, "16-row slices needs a ring of %u source rows (of 640; "
                 "tallest band window %u rows)", n, w);
        snprintf(cmd, sizeof cmd, "%s '%s/fxd-map' info '%s' 2>&1", runner != NULL ? runner : "",
                 bin, path);
        fp = popen(cmd, "r");
        assert_non_null(fp);
        rc = 0;
        while (fgets(line, sizeof line, fp) != NULL)
            if (strstr(line, "slice mode (gray8)") != NULL && strstr(line, want) != NULL)
                rc = 1;
        assert_int_equal(pclose(fp), 0);
        if (!rc)
            fail_msg("fxd-map info has no line with '%s'", want);
    }
    unlink(path);
    rmdir(dir);
    free(buf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_run_matches_remap),
        cmocka_unit_test(test_plan_kernel_is_its_own),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_band_rows),
        cmocka_unit_test(test_band_rows_empty),
        cmocka_unit_test(test_window),
        cmocka_unit_test(test_window_errors),
        cmocka_unit_test(test_ring),
        cmocka_unit_test(test_example),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
