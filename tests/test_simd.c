/*
 * test_simd.c - every SIMD row kernel against the scalar reference, byte
 * for byte: every output width 1..67, every channel count and pixel
 * format, every dense map kind (coordinates F = 5..8 in u16 and u24
 * entries, stored weights F = 5..7), random and smooth maps with invalid
 * entries, odd strides and unaligned pointers. Source planes and map rows
 * end at a PROT_NONE page (and start after one), so a kernel that reads a
 * byte outside them faults; destination rows carry canary bytes.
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
#include <sys/mman.h>
#include <unistd.h>

#include "common/testutil.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"

static const fxd_kernel simd_kernels[] = {FXD_KERNEL_SSE2, FXD_KERNEL_AVX2, FXD_KERNEL_NEON};
static const char *const kernel_names[] = {"auto", "scalar", "sse2", "avx2", "neon"};
#define NKERNELS (sizeof simd_kernels / sizeof simd_kernels[0])

/* ---- Coordinate functions ------------------------------------------------ */

typedef struct coord_ctx {
    int smooth;             /* 0: every position random; 1: an affine warp plus a bend */
    uint32_t src_w, src_h, seed;
    unsigned invalid_per_256;
    double ox, oy, a, b, c, d, bend; /* smooth: sx = ox + a u + b v, sy = oy + c u + d v + bend u^2 */
    double hx, hy, hr;      /* smooth: a hole of invalid pixels */
} coord_ctx;

/* Random: positions over the whole frame and just beyond it (those come
 * out invalid, those in the last half pixel clamped). Smooth: neighbouring
 * output pixels read neighbouring source pixels, as in a dewarp, so the
 * kernels' fast paths run; the frame edges and the hole give invalid
 * entries next to valid ones. */
static int test_coord(void *ctx, double u, double v, double *sx, double *sy)
{
    const coord_ctx *c = ctx;
    uint32_t iu = (uint32_t)(u * 4.0 + 8.5), iv = (uint32_t)(v * 4.0 + 8.5);
    uint32_t h = tu_hash3(iu, iv, c->seed);
    if ((h & 255u) < c->invalid_per_256)
        return 0;
    if (!c->smooth) {
        *sx = -0.6 + (c->src_w + 0.2) * (tu_hash3(iu, iv, c->seed + 1u) / 4294967296.0);
        *sy = -0.6 + (c->src_h + 0.2) * (tu_hash3(iu, iv, c->seed + 2u) / 4294967296.0);
        return 1;
    }
    if ((u - c->hx) * (u - c->hx) + (v - c->hy) * (v - c->hy) < c->hr * c->hr)
        return 0;
    *sx = c->ox + c->a * u + c->b * v;
    *sy = c->oy + c->c * u + c->d * v + c->bend * u * u;
    return 1;
}

static void coord_init(coord_ctx *c, int smooth, uint32_t ow, uint32_t oh, uint32_t sw,
                       uint32_t sh, uint32_t seed, tu_rng *r)
{
    memset(c, 0, sizeof *c);
    c->smooth = smooth;
    c->src_w = sw;
    c->src_h = sh;
    c->seed = seed;
    c->invalid_per_256 = tu_rng_below(r, 4) == 0 ? 0u : tu_rng_below(r, 40);
    if (!smooth)
        return;
    /* scales 0.2 .. 2.4 either way, a rotation or shear (often small,
     * sometimes steep: source rows change within a few pixels), a bend */
    c->a = (0.2 + 2.2 * tu_rng_unit(r)) * (tu_rng_below(r, 4) == 0 ? -1.0 : 1.0);
    c->d = (0.2 + 1.8 * tu_rng_unit(r)) * (tu_rng_below(r, 4) == 0 ? -1.0 : 1.0);
    c->b = 0.3 * (tu_rng_unit(r) - 0.5);
    c->c = (tu_rng_below(r, 3) == 0 ? 0.9 : 0.3) * (tu_rng_unit(r) - 0.5);
    c->bend = tu_rng_below(r, 2) ? 0.004 * (tu_rng_unit(r) - 0.5) : 0.0;
    /* start anywhere, often near an edge, so that some of the map leaves the frame */
    c->ox = (sw + 2.0) * tu_rng_unit(r) - 1.0 - (c->a < 0 ? 0.0 : 0.3 * ow * c->a * tu_rng_unit(r));
    c->oy = (sh + 2.0) * tu_rng_unit(r) - 1.0 - (c->d < 0 ? 0.0 : 0.3 * oh * c->d * tu_rng_unit(r));
    if (c->a < 0)
        c->ox += 0.3 * ow * -c->a * tu_rng_unit(r);
    if (c->d < 0)
        c->oy += 0.3 * oh * -c->d * tu_rng_unit(r);
    if (tu_rng_below(r, 3) == 0) {
        c->hx = ow * tu_rng_unit(r);
        c->hy = oh * tu_rng_unit(r);
        c->hr = 1.0 + 6.0 * tu_rng_unit(r);
    }
}

/* ---- Guarded memory: a PROT_NONE page before and after ---------------------- */

typedef struct gpage {
    uint8_t *base;
    size_t maplen;
    uint8_t *p; /* len bytes ending exactly at the trailing guard page */
    size_t len;
} gpage;

static void gpage_alloc(gpage *g, size_t len)
{
    size_t pg = (size_t)sysconf(_SC_PAGESIZE);
    size_t body = (len + pg - 1) / pg * pg;
    void *m;
    if (body == 0)
        body = pg;
    g->maplen = body + 2 * pg;
    m = mmap(NULL, g->maplen, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    assert_true(m != MAP_FAILED);
    g->base = m;
    assert_int_equal(mprotect(g->base, pg, PROT_NONE), 0);
    assert_int_equal(mprotect(g->base + pg + body, pg, PROT_NONE), 0);
    g->p = g->base + pg + body - len;
    g->len = len;
}

static void gpage_free(gpage *g)
{
    munmap(g->base, g->maplen);
}

/* ---- Maps ------------------------------------------------------------------ */

typedef struct kind_spec {
    fxd_map_kind kind;
    unsigned frac;
    unsigned efmt; /* 0: the smallest that fits */
} kind_spec;

static const kind_spec kinds[] = {
    {FXD_KIND_COORD, 5, 0},   {FXD_KIND_COORD, 6, 0},   {FXD_KIND_COORD, 7, 0},
    {FXD_KIND_COORD, 8, 0},   {FXD_KIND_COORD, 5, FXD_EFMT_COORD_U24},
    {FXD_KIND_COORD, 8, FXD_EFMT_COORD_U24},            {FXD_KIND_WEIGHTS, 5, 0},
    {FXD_KIND_WEIGHTS, 6, 0}, {FXD_KIND_WEIGHTS, 7, 0},
};
#define NKINDS (sizeof kinds / sizeof kinds[0])

typedef struct built {
    uint8_t *buf;
    size_t len;
    fxd_map map;
} built;

static int build(built *b, uint32_t ow, uint32_t oh, uint32_t sw, uint32_t sh, const kind_spec *k,
                 fxd_chroma_siting siting, coord_ctx *c)
{
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    int st;
    o.kind = k->kind;
    o.frac_bits = k->frac;
    o.entry_format = k->efmt;
    o.siting = siting;
    st = fxd_mapgen_build(ow, oh, sw, sh, test_coord, c, &o, &b->buf, &b->len);
    if (st == FXD_E_MODEL) /* F or the entry format cannot hold this source */
        return 0;
    assert_int_equal(st, FXD_OK);
    st = fxd_map_open(&b->map, b->buf, b->len);
    if (st != FXD_OK)
        print_error("fxd_map_open: %s\n", fxd_status_str(st));
    assert_int_equal(st, FXD_OK);
    return 1;
}

/* ---- One plane through every kernel ----------------------------------------- */

static unsigned nkernels_run; /* kernels available here (reported once) */

/*
 * Remaps plane `mp` (its entries copied to a guarded buffer ending at a
 * PROT_NONE page) with nch channels from a guarded random source (odd
 * stride, plane ending at a PROT_NONE page, unaligned start) into guarded
 * destinations with canaries, once per kernel, and compares each SIMD
 * result with the scalar one.
 */
static void check_plane(const fxd_map_plane *mp0, unsigned nch, tu_rng *r, const char *what)
{
    fxd_map_plane mp = *mp0;
    const size_t erows = (size_t)mp.height * mp.row_bytes;
    const size_t spad = tu_rng_below(r, 2) ? 0 : tu_rng_below(r, 9), dpad = 1 + tu_rng_below(r, 7);
    const size_t ss = (size_t)mp.src_width * nch + spad, ds = (size_t)mp.width * nch + dpad;
    const size_t slen = (size_t)(mp.src_height - 1u) * ss + (size_t)mp.src_width * nch;
    const size_t dlen = (size_t)mp.height * ds;
    const uint8_t fill[4] = {(uint8_t)tu_rng_u32(r), (uint8_t)tu_rng_u32(r), (uint8_t)tu_rng_u32(r),
                             (uint8_t)tu_rng_u32(r)};
    gpage ent, src;
    tu_buf ref, out;
    size_t i, k;
    uint32_t y;

    gpage_alloc(&ent, erows);
    memcpy(ent.p, mp.entries, erows);
    mp.entries = ent.p;
    gpage_alloc(&src, slen);
    for (i = 0; i < slen; i++)
        src.p[i] = (uint8_t)tu_rng_u32(r);
    /* destinations start at an odd offset; the row pads are canaries */
    tu_buf_alloc(&ref, dlen + 15, TU_CANARY);
    tu_buf_alloc(&out, dlen + 15, TU_CANARY);

    assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_SCALAR), FXD_OK);
    {
        uint8_t *d = ref.p + 1 + (dlen & 7u);
        assert_int_equal(fxd_remap_plane_u8(&mp, nch, src.p, ss, d, ds, fill, 0, mp.height), FXD_OK);
        for (k = 0; k < NKERNELS; k++) {
            uint8_t *o = out.p + 1 + (dlen & 7u) + (k & 1u);
            if (fxd_remap_set_kernel(simd_kernels[k]) != FXD_OK)
                continue;
            memset(out.p, TU_CANARY, out.len);
            /* the whole plane, then a band of the last rows alone */
            assert_int_equal(fxd_remap_plane_u8(&mp, nch, src.p, ss, o, ds, fill, 0, mp.height),
                             FXD_OK);
            for (y = 0; y < mp.height; y++) {
                const uint8_t *a = d + y * ds, *b = o + y * ds;
                if (memcmp(a, b, (size_t)mp.width * nch) != 0) {
                    size_t x = 0;
                    while (a[x] == b[x])
                        x++;
                    print_error("%s: kernel %s, %s nch %u, %ux%u from %ux%u F=%u efmt %u: row %u "
                                "byte %zu (pixel %zu) is %u, scalar %u\n",
                                what, kernel_names[simd_kernels[k]], mp.type == FXD_SECT_COORD
                                ? "coord" : "weights", nch, mp.width, mp.height, mp.src_width,
                                mp.src_height, mp.frac_bits, mp.entry_format, y, x, x / nch,
                                b[x], a[x]);
                    fail();
                }
                for (i = (size_t)mp.width * nch; i < ds; i++)
                    assert_int_equal(b[i], TU_CANARY);
            }
            assert_true(tu_buf_guards_ok(&out));
            assert_int_equal(fxd_remap_plane_u8(&mp, nch, src.p, ss, o, ds, fill,
                                                mp.height - 1u, mp.height), FXD_OK);
            assert_memory_equal(d + (mp.height - 1u) * ds, o + (mp.height - 1u) * ds,
                                (size_t)mp.width * nch);
        }
    }
    assert_true(tu_buf_guards_ok(&ref));
    assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_AUTO), FXD_OK);
    tu_buf_free(&ref);
    tu_buf_free(&out);
    gpage_free(&src);
    gpage_free(&ent);
}

static int have_simd(void)
{
    size_t k;
    unsigned n = 0;
    for (k = 0; k < NKERNELS; k++) {
        if (fxd_remap_set_kernel(simd_kernels[k]) == FXD_OK) {
            n++;
        } else if (nkernels_run == 0u) {
            printf("[ note ] kernel %s not available here: skipped\n",
                   kernel_names[simd_kernels[k]]);
        }
    }
    fxd_remap_set_kernel(FXD_KERNEL_AUTO);
    if (n == 0u && nkernels_run == 0u)
        printf("[ note ] no SIMD kernel in this build: nothing to compare\n");
    nkernels_run = n ? n : 1u;
    return n != 0u;
}

/* Every width 1..67, every channel count, every kind, random and smooth. */
static void test_widths(void **state)
{
    tu_rng r;
    uint32_t w;
    size_t k;
    (void)state;
    if (!have_simd())
        skip();
    tu_rng_seed(&r, 1);
    for (w = 1; w <= 67; w++) {
        for (k = 0; k < NKINDS; k++) {
            unsigned nch;
            for (nch = 1; nch <= 4; nch++) {
                int smooth;
                for (smooth = 0; smooth < 2; smooth++) {
                    uint32_t oh = 1 + tu_rng_below(&r, 4);
                    uint32_t sw = 2 + tu_rng_below(&r, smooth ? 60 : 40);
                    uint32_t sh = 2 + tu_rng_below(&r, smooth ? 30 : 12);
                    coord_ctx c;
                    built b;
                    if (kinds[k].efmt == FXD_EFMT_COORD_U24 && tu_rng_below(&r, 4) == 0)
                        sw = 257 + tu_rng_below(&r, 300); /* u24 needed at F = 8 */
                    coord_init(&c, smooth, w, oh, sw, sh, (uint32_t)(w * 131 + k * 7 + nch), &r);
                    if (!build(&b, w, oh, sw, sh, &kinds[k], FXD_SITING_NONE, &c))
                        continue;
                    check_plane(&b.map.full, nch, &r, smooth ? "smooth" : "random");
                    free(b.buf);
                }
            }
        }
    }
}

/* Larger smooth maps: long rows run the kernels' main loops in every
 * fast-path case (window spread, rows, mirrored, invalid holes). */
static void test_smooth_large(void **state)
{
    tu_rng r;
    unsigned trial;
    (void)state;
    if (!have_simd())
        skip();
    tu_rng_seed(&r, 2);
    for (trial = 0; trial < 60; trial++) {
        const kind_spec *k = &kinds[trial % NKINDS];
        unsigned nch = 1 + (trial / NKINDS) % 4;
        uint32_t ow = 100 + tu_rng_below(&r, 200), oh = 2 + tu_rng_below(&r, 6);
        uint32_t sw = 20 + tu_rng_below(&r, 400), sh = 10 + tu_rng_below(&r, 100);
        coord_ctx c;
        built b;
        coord_init(&c, 1, ow, oh, sw, sh, 1000u + trial, &r);
        if (!build(&b, ow, oh, sw, sh, k, FXD_SITING_NONE, &c))
            continue;
        check_plane(&b.map.full, nch, &r, "smooth-large");
        free(b.buf);
    }
}

/* The widest sources each entry format allows: u16 at F = 8 holds up to
 * 256 pixels, so invalid entries (0xFFFF) sit next to the largest valid
 * coordinates; u24 past 2048. */
static void test_edges(void **state)
{
    static const struct { uint32_t sw, sh; unsigned F; unsigned efmt; } cases[] = {
        {256, 256, 8, FXD_EFMT_COORD_U16}, {256, 40, 8, FXD_EFMT_COORD_U16},
        {512, 30, 7, FXD_EFMT_COORD_U16},  {243, 20, 8, FXD_EFMT_COORD_U16},
        {2048, 6, 5, FXD_EFMT_COORD_U16},  {3000, 8, 8, FXD_EFMT_COORD_U24},
        {2, 2, 5, FXD_EFMT_COORD_U16},     {3, 2, 8, FXD_EFMT_COORD_U24},
    };
    tu_rng r;
    size_t i;
    unsigned trial;
    (void)state;
    if (!have_simd())
        skip();
    tu_rng_seed(&r, 3);
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        for (trial = 0; trial < 12; trial++) {
            kind_spec k = {FXD_KIND_COORD, cases[i].F, cases[i].efmt};
            uint32_t ow = 40 + tu_rng_below(&r, 60), oh = 3;
            coord_ctx c;
            built b;
            coord_init(&c, trial % 3 != 0, ow, oh, cases[i].sw, cases[i].sh, 77u + trial, &r);
            if (c.smooth) {
                /* aim at the bottom-right corner, with a hole there */
                c.ox = cases[i].sw - 1.0 - (c.a > 0 ? ow * c.a * 0.5 : 0.0);
                c.oy = cases[i].sh - 1.5 - (c.d > 0 ? oh * c.d : 0.0);
                c.hx = ow * 0.6;
                c.hy = 1.0;
                c.hr = 2.5;
            }
            if (!build(&b, ow, oh, cases[i].sw, cases[i].sh, &k, FXD_SITING_NONE, &c))
                continue;
            assert_int_equal(b.map.full.entry_format, cases[i].efmt);
            check_plane(&b.map.full, 1 + trial % 4, &r, "edge");
            free(b.buf);
        }
    }
}

/* Blocks of 16 output pixels (one output row each) at every corner of
 * small sources, spread 0..15 pixels wide and over 0..3 rows, rising and
 * falling: the window fast paths at the very end of the plane. */
typedef struct scan_ctx {
    uint32_t sw, sh;
    unsigned variant;
} scan_ctx;

static int scan_coord(void *ctx, double u, double v, double *sx, double *sy)
{
    const scan_ctx *c = ctx;
    uint32_t row = (uint32_t)(v + 0.5), col = (uint32_t)(u + 0.5);
    uint32_t nb = (c->sw - 1u) * (c->sh - 1u);
    uint32_t b = row % nb, spread = (row / nb * 2u + (c->variant & 1u)) % 16u, pat = c->variant % 4u;
    double bx = (double)(b % (c->sw - 1u)), by = (double)(b / (c->sw - 1u));
    double t = (col % 16u) / 15.0;
    if (col >= 16u)
        return 0;
    *sx = pat & 1u ? bx + spread * (1.0 - t) : bx + spread * t;
    *sx += 0.05 + 0.3 * t;
    *sy = by + 0.1 + (pat < 2u ? 0.0 : pat == 2u ? (col % 8u >= 4u ? 1.0 : 0.0) : 1.9 * (col % 8u) / 7.0);
    if (pat == 1u && (col % 8u) >= 5u)
        *sy += 1.0;
    return 1;
}

static void test_window_bounds(void **state)
{
    tu_rng r;
    uint32_t sw, sh;
    unsigned variant = 0, F;
    (void)state;
    if (!have_simd())
        skip();
    tu_rng_seed(&r, 6);
    for (sw = 2; sw <= 34; sw += 1 + sw / 8) {
        for (sh = 2; sh <= 7; sh++) {
            for (F = 5; F <= 8; F++, variant++) {
                scan_ctx c = {sw, sh, variant};
                fxd_mapgen_opts o = fxd_mapgen_opts_default();
                uint32_t oh = (sw - 1) * (sh - 1) * 8;
                built b;
                o.frac_bits = F;
                assert_int_equal(fxd_mapgen_build(16, oh, sw, sh, scan_coord, &c, &o, &b.buf, &b.len),
                                 FXD_OK);
                assert_int_equal(fxd_map_open(&b.map, b.buf, b.len), FXD_OK);
                check_plane(&b.map.full, 1 + (variant / 4u + sw) % 4u, &r, "window-bounds");
                free(b.buf);
            }
        }
    }
}

/* Seams: x (or y) jumps from the far end of the source back to 0 inside a
 * block, as in a 360-degree panorama, with sources as wide (tall) as the
 * u16 entries allow, so that a kernel comparing 16-bit differences would
 * see a jump of ~2^16 as a small step. */
typedef struct seam_ctx {
    uint32_t sw, sh;
    double a, ox, oy;
    int vertical, spikes;
} seam_ctx;

static int seam_coord(void *ctx, double u, double v, double *sx, double *sy)
{
    const seam_ctx *c = ctx;
    double t = c->ox + c->a * u;
    double span = c->vertical ? c->sh - 1.0 : c->sw - 1.0;
    uint32_t iu = (uint32_t)(u + 0.5);
    t = fmod(t, span);
    /* or spikes: blocks at the far end (x0 = W - 2) with a few pixels in the
     * middle at the other (x0 = 0 or 1) */
    if (c->spikes) {
        t = span - 0.9 + 0.08 * ((iu * 7u) % 10u);
        if (iu % 8u >= 2u && iu % 8u <= 4u && (iu / 8u) % 3u != 2u)
            t = 0.3 * (iu % 5u);
    }
    if (c->vertical) {
        *sy = t;
        *sx = c->oy + 0.3 * v + 0.01 * u;
    } else {
        *sx = t;
        *sy = c->oy + 0.7 * v + 0.05 * u;
    }
    return 1;
}

static void test_seams(void **state)
{
    static const struct { uint32_t sw, sh; unsigned F; int vertical; } cases[] = {
        {256, 12, 8, 0}, {255, 12, 8, 0}, {250, 12, 8, 0}, {244, 12, 8, 0}, {243, 12, 8, 0},
        {1024, 10, 6, 0}, {1011, 10, 6, 0}, {512, 9, 7, 0},
        {2048, 9, 5, 0}, {14, 256, 8, 1}, {20, 255, 8, 1}, {16, 1024, 6, 1},
    };
    tu_rng r;
    size_t i;
    unsigned trial;
    (void)state;
    if (!have_simd())
        skip();
    tu_rng_seed(&r, 7);
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        for (trial = 0; trial < 8; trial++) {
            seam_ctx c;
            fxd_mapgen_opts o = fxd_mapgen_opts_default();
            uint32_t ow = 64 + tu_rng_below(&r, 64), oh = 4;
            built b;
            c.sw = cases[i].sw;
            c.sh = cases[i].sh;
            c.vertical = cases[i].vertical;
            c.spikes = trial & 1u;
            c.a = (c.spikes ? 0.05 : 0.3) + 1.2 * tu_rng_unit(&r);
            c.ox = (c.vertical ? c.sh : c.sw) - 1.0 - ow * c.a * (0.1 + 0.5 * tu_rng_unit(&r));
            if (c.ox < 0)
                c.ox = 0.5;
            c.oy = 0.2 + (c.vertical ? (c.sw - 4.0) : (c.sh - 4.0)) * tu_rng_unit(&r);
            o.frac_bits = cases[i].F;
            o.entry_format = FXD_EFMT_COORD_U16;
            assert_int_equal(fxd_mapgen_build(ow, oh, c.sw, c.sh, seam_coord, &c, &o, &b.buf, &b.len),
                             FXD_OK);
            assert_int_equal(fxd_map_open(&b.map, b.buf, b.len), FXD_OK);
            check_plane(&b.map.full, 1 + (trial / 2u) % 4u, &r, "seam");
            free(b.buf);
        }
    }
}

/* All entries invalid, and every source byte at its extremes. */
static void test_invalid_and_extremes(void **state)
{
    tu_rng r;
    size_t k;
    (void)state;
    if (!have_simd())
        skip();
    tu_rng_seed(&r, 4);
    for (k = 0; k < NKINDS; k++) {
        unsigned nch;
        for (nch = 1; nch <= 4; nch++) {
            coord_ctx c;
            built b;
            coord_init(&c, 1, 45, 3, 50, 20, 5u, &r);
            c.invalid_per_256 = 256;
            if (!build(&b, 45, 3, 50, 20, &kinds[k], FXD_SITING_NONE, &c))
                continue;
            check_plane(&b.map.full, nch, &r, "all-invalid");
            free(b.buf);
        }
    }
}

/* Whole frames through fxd_remap: every pixel format (chroma planes of
 * NV12 and I420 included), padded rows, every kernel equal to scalar. */
static void test_formats(void **state)
{
    static const fxd_pixfmt fmts[] = {FXD_PIX_GRAY8, FXD_PIX_RGB24, FXD_PIX_RGBA, FXD_PIX_NV12,
                                      FXD_PIX_I420};
    tu_rng r;
    size_t f, k, kk;
    (void)state;
    if (!have_simd())
        skip();
    tu_rng_seed(&r, 5);
    for (f = 0; f < sizeof fmts / sizeof fmts[0]; f++) {
        for (k = 0; k < NKINDS; k++) {
            int smooth;
            for (smooth = 0; smooth < 2; smooth++) {
                uint32_t ow = 33 + tu_rng_below(&r, 70), oh = 3 + tu_rng_below(&r, 8);
                uint32_t sw = 30 + tu_rng_below(&r, 90), sh = 10 + tu_rng_below(&r, 40);
                fxd_chroma_siting s = fxd_pixfmt_is_420(fmts[f]) ? FXD_SITING_CENTER : FXD_SITING_NONE;
                coord_ctx c;
                built b;
                tu_image src, ref, out;
                fxd_const_image cs;
                coord_init(&c, smooth, ow, oh, sw, sh, (uint32_t)(f * 10 + k), &r);
                if (!build(&b, ow, oh, sw, sh, &kinds[k], s, &c))
                    continue;
                tu_image_alloc(&src, fmts[f], sw, sh, tu_rng_below(&r, 5));
                tu_image_alloc(&ref, fmts[f], ow, oh, 1 + tu_rng_below(&r, 5));
                tu_image_randomize(&src, &r);
                cs = fxd_image_const(&src.img);
                assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_SCALAR), FXD_OK);
                assert_int_equal(fxd_remap_frame(&b.map, &cs, &ref.img, NULL), FXD_OK);
                for (kk = 0; kk < NKERNELS; kk++) {
                    if (fxd_remap_set_kernel(simd_kernels[kk]) != FXD_OK)
                        continue;
                    tu_image_alloc(&out, fmts[f], ow, oh, 1 + kk);
                    assert_int_equal(fxd_remap_frame(&b.map, &cs, &out.img, NULL), FXD_OK);
                    if (!tu_image_equal(&ref.img, &out.img))
                        print_error("format %s kind %zu smooth %d kernel %s differs\n",
                                    fxd_pixfmt_name(fmts[f]), k, smooth,
                                    kernel_names[simd_kernels[kk]]);
                    assert_true(tu_image_equal(&ref.img, &out.img));
                    assert_true(tu_image_guards_ok(&out));
                    tu_image_free(&out);
                }
                assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_AUTO), FXD_OK);
                assert_true(tu_image_guards_ok(&src) && tu_image_guards_ok(&ref));
                tu_image_free(&src);
                tu_image_free(&ref);
                free(b.buf);
            }
        }
    }
}

/* The selection API: AUTO resolves to an available kernel, scalar always
 * works, unknown values are refused, unavailable kernels leave the
 * selection as it was. */
static void test_selection(void **state)
{
    size_t k;
    (void)state;
    assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_SCALAR), FXD_OK);
    assert_int_equal(fxd_remap_kernel(), FXD_KERNEL_SCALAR);
    assert_string_equal(fxd_remap_kernel_name(), "scalar");
    for (k = 0; k < NKERNELS; k++) {
        int st = fxd_remap_set_kernel(simd_kernels[k]);
        if (st == FXD_OK) {
            assert_int_equal(fxd_remap_kernel(), simd_kernels[k]);
            assert_string_equal(fxd_remap_kernel_name(), kernel_names[simd_kernels[k]]);
            assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_SCALAR), FXD_OK);
        } else {
            assert_int_equal(st, FXD_E_UNSUPPORTED);
            assert_int_equal(fxd_remap_kernel(), FXD_KERNEL_SCALAR);
        }
    }
    assert_int_equal(fxd_remap_set_kernel((fxd_kernel)99), FXD_E_ARG);
    assert_int_equal(fxd_remap_set_kernel((fxd_kernel)-1), FXD_E_ARG);
    assert_int_equal(fxd_remap_kernel(), FXD_KERNEL_SCALAR);
    assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_AUTO), FXD_OK);
    assert_true(fxd_remap_kernel() != FXD_KERNEL_AUTO);
    printf("[ note ] FXD_KERNEL_AUTO selects %s here\n", fxd_remap_kernel_name());
}


/* ---- packed 4:2:2 ------------------------------------------------------------
 * YUYV and UYVY frames through fxd_remap: every SIMD kernel against the
 * scalar one, byte for byte, over whole packed rows (both lanes and, for
 * an odd width, the last macropixel's padding byte, which must keep its canary).
 * The source plane ends at a PROT_NONE page, rows have odd pads, the
 * destinations odd offsets and canaries. Every map kind, dense and mesh.
 */
static void check_packed(const fxd_map *map, fxd_pixfmt fmt, tu_rng *r, const char *what)
{
    const uint32_t sw = map->src_width, sh = map->src_height, ow = map->out_width,
                   oh = map->out_height;
    const size_t srow = 4u * (size_t)((sw + 1u) / 2u), drow = 4u * (size_t)((ow + 1u) / 2u);
    const size_t ss = srow + (tu_rng_below(r, 2) ? 0 : 1 + 2 * tu_rng_below(r, 5));
    const size_t ds = drow + 1 + tu_rng_below(r, 7);
    const size_t slen = (size_t)(sh - 1u) * ss + srow, dlen = (size_t)oh * ds;
    fxd_fill fill;
    gpage src;
    tu_buf ref, out;
    fxd_const_image cs;
    fxd_image di;
    size_t i, k;
    uint32_t y, y0;

    for (i = 0; i < 3; i++)
        fill.v[i] = (uint8_t)tu_rng_u32(r);
    fill.v[3] = 0;
    gpage_alloc(&src, slen);
    for (i = 0; i < slen; i++)
        src.p[i] = (uint8_t)tu_rng_u32(r);
    memset(&cs, 0, sizeof cs);
    cs.fmt = fmt;
    cs.width = sw;
    cs.height = sh;
    cs.data[0] = src.p;
    cs.stride[0] = ss;
    tu_buf_alloc(&ref, dlen + 15, TU_CANARY);
    tu_buf_alloc(&out, dlen + 15, TU_CANARY);
    memset(&di, 0, sizeof di);
    di.fmt = fmt;
    di.width = ow;
    di.height = oh;
    di.stride[0] = ds;
    di.data[0] = ref.p + 1 + (dlen & 7u);

    assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_SCALAR), FXD_OK);
    assert_int_equal(fxd_remap(map, &cs, &di, &fill, 0, oh), FXD_OK);
    for (y = 0; y < oh; y++) {
        for (i = drow; i < ds; i++)
            assert_int_equal(di.data[0][y * ds + i], TU_CANARY);
        if (ow & 1u) /* the padding Y of the last macropixel: untouched */
            assert_int_equal(di.data[0][y * ds + drow - (fmt == FXD_PIX_YUYV ? 2u : 1u)],
                             TU_CANARY);
    }
    for (k = 0; k < NKERNELS; k++) {
        const uint8_t *a = di.data[0];
        fxd_image dk = di;
        if (fxd_remap_set_kernel(simd_kernels[k]) != FXD_OK)
            continue;
        memset(out.p, TU_CANARY, out.len);
        dk.data[0] = out.p + 1 + (dlen & 7u) + (k & 1u);
        /* two bands: [0, y0) and [y0, oh) */
        y0 = oh > 1u ? 1u + tu_rng_below(r, oh - 1u) : oh;
        assert_int_equal(fxd_remap(map, &cs, &dk, &fill, 0, y0), FXD_OK);
        if (y0 < oh)
            assert_int_equal(fxd_remap(map, &cs, &dk, &fill, y0, oh), FXD_OK);
        for (y = 0; y < oh; y++) {
            const uint8_t *b = dk.data[0] + y * ds;
            if (memcmp(a + y * ds, b, ds) != 0) {
                size_t x = 0;
                while (a[y * ds + x] == b[x])
                    x++;
                print_error("%s: kernel %s, %s %s F=%u efmt %u/%u, %ux%u from %ux%u: row %u "
                            "byte %zu is %u, scalar %u\n",
                            what, kernel_names[simd_kernels[k]], fxd_pixfmt_name(fmt),
                            map->full.type == FXD_SECT_MESH ? "mesh"
                            : map->full.type == FXD_SECT_COORD ? "coord" : "weights",
                            map->full.frac_bits, map->full.entry_format, map->chroma.entry_format,
                            ow, oh, sw, sh, y, x, b[x], a[y * ds + x]);
                fail();
            }
        }
        assert_true(tu_buf_guards_ok(&out));
    }
    assert_true(tu_buf_guards_ok(&ref));
    assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_AUTO), FXD_OK);
    tu_buf_free(&ref);
    tu_buf_free(&out);
    gpage_free(&src);
}

/* Every width 1..67, both byte orders, every dense kind, random and smooth. */
static void test_packed422_widths(void **state)
{
    tu_rng r;
    uint32_t w;
    size_t k;
    (void)state;
    if (!have_simd())
        skip();
    tu_rng_seed(&r, 422);
    for (w = 1; w <= 67; w++) {
        for (k = 0; k < NKINDS; k++) {
            int smooth;
            for (smooth = 0; smooth < 2; smooth++) {
                uint32_t oh = 1 + tu_rng_below(&r, 4);
                uint32_t sw = 3 + tu_rng_below(&r, smooth ? 80 : 40);
                uint32_t sh = 2 + tu_rng_below(&r, smooth ? 30 : 12);
                fxd_pixfmt fmt = (w + k + (unsigned)smooth) % 2u ? FXD_PIX_YUYV : FXD_PIX_UYVY;
                coord_ctx c;
                built b;
                if (kinds[k].efmt == FXD_EFMT_COORD_U24 && tu_rng_below(&r, 4) == 0)
                    sw = 513 + tu_rng_below(&r, 300); /* u24 needed at F = 8, chroma too */
                coord_init(&c, smooth, w, oh, sw, sh, (uint32_t)(w * 17 + k * 3 + 1), &r);
                if (!build(&b, w, oh, sw, sh, &kinds[k], FXD_SITING_422, &c))
                    continue;
                check_packed(&b.map, fmt, &r, smooth ? "422 smooth" : "422 random");
                free(b.buf);
            }
        }
    }
}

/* Mesh maps with a 4:2:2 chroma plane: every step and F, both byte orders,
 * widths that end mid-chunk, rows with holes (several spans). */
static void test_packed422_mesh(void **state)
{
    tu_rng r;
    unsigned trial;
    (void)state;
    if (!have_simd())
        skip();
    tu_rng_seed(&r, 4222);
    for (trial = 0; trial < 40; trial++) {
        fxd_mesh_opts o = fxd_mesh_opts_default();
        uint32_t ow = 1 + tu_rng_below(&r, 150), oh = 1 + tu_rng_below(&r, 9);
        uint32_t sw = 3 + tu_rng_below(&r, 200), sh = 2 + tu_rng_below(&r, 60);
        coord_ctx c;
        built b;
        coord_init(&c, 1, ow, oh, sw, sh, 900u + trial, &r);
        c.invalid_per_256 = 0; /* a mesh wants a smooth field: holes only */
        o.frac_bits = 5u + trial % 4u;
        o.step = 2u + trial % 5u;
        o.siting = FXD_SITING_422;
        assert_int_equal(fxd_mapgen_mesh(ow, oh, sw, sh, test_coord, &c, &o, &b.buf, &b.len, NULL),
                         FXD_OK);
        assert_int_equal(fxd_map_open(&b.map, b.buf, b.len), FXD_OK);
        assert_int_equal(b.map.chroma.type, FXD_SECT_MESH);
        check_packed(&b.map, trial % 2u ? FXD_PIX_YUYV : FXD_PIX_UYVY, &r, "422 mesh");
        free(b.buf);
    }
}


int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_selection),
        cmocka_unit_test(test_widths),
        cmocka_unit_test(test_smooth_large),
        cmocka_unit_test(test_edges),
        cmocka_unit_test(test_window_bounds),
        cmocka_unit_test(test_seams),
        cmocka_unit_test(test_invalid_and_extremes),
        cmocka_unit_test(test_formats),
        cmocka_unit_test(test_packed422_widths),
        cmocka_unit_test(test_packed422_mesh),
    };
    return cmocka_run_group_tests_name("simd", tests, NULL, NULL);
}
