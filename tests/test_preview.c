/*
 * test_preview.c - previews (src/model/preview.c): footprints of views and
 * layouts drawn where fxd_map_point says, the sampling-scale map against
 * its analytic values, the colour scale and legend, and the errors.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/check.h"
#include "common/testutil.h"
#include "fxdewarp/model.h"
#include "fxdewarp/preview.h"
#include "fxdewarp/status.h"

/* An RGB24 image in a guarded buffer (row pads checked too). */
static void rgb_alloc(tu_image *t, uint32_t w, uint32_t h)
{
    tu_image_alloc(t, FXD_PIX_RGB24, w, h, 5);
}

static void rgb_clear(tu_image *t)
{
    uint32_t y;
    for (y = 0; y < t->img.height; y++)
        memset(t->img.data[0] + y * t->img.stride[0], 0, 3 * (size_t)t->img.width);
}

static const uint8_t *px(const tu_image *t, long x, long y)
{
    return t->img.data[0] + (size_t)y * t->img.stride[0] + 3 * (size_t)x;
}

static int is_rgb(const uint8_t *p, const uint8_t c[3])
{
    return p[0] == c[0] && p[1] == c[1] && p[2] == c[2];
}

/* The pixel whose square holds (x, y). */
static long pix(double x)
{
    return (long)floor(x + 0.5);
}

/* ---- Footprints ------------------------------------------------------------- */

/* Every border point that fxd_map_point finds valid is drawn, in `c`, at
 * its rounded position; returns how many were checked. */
static unsigned check_border(const fxd_lens *L, const fxd_view *V, const tu_image *t,
                             const uint8_t c[3])
{
    double W = V->width, H = V->height, s;
    unsigned n = 0, side;
    for (side = 0; side < 4; side++) {
        double len = side & 1 ? H : W;
        for (s = 0; s <= len; s += 0.37) {
            double u = side == 0 ? -0.5 + s : side == 1 ? W - 0.5 : side == 2 ? W - 0.5 - s : -0.5;
            double v = side == 0 ? -0.5 : side == 1 ? -0.5 + s : side == 2 ? H - 0.5 : H - 0.5 - s;
            double sx, sy;
            int hit = 0, a;
            if (!fxd_map_point(L, V, u, v, &sx, &sy))
                continue;
            /* The pixel holding the point, to 0.001 px (lines are drawn
             * through chords 0.5 px long, within 1e-4 px of the curve). */
            for (a = 0; a < 5 && !hit; a++) {
                double ex = a == 1 ? 1e-3 : a == 2 ? -1e-3 : 0, ey = a == 3 ? 1e-3 : a == 4 ? -1e-3 : 0;
                long x = pix(sx + ex), y = pix(sy + ey);
                hit = x >= 0 && y >= 0 && x < (long)t->img.width && y < (long)t->img.height &&
                      is_rgb(px(t, x, y), c);
            }
            if (!hit)
                print_error("border point (%g, %g) -> (%g, %g): pixel not drawn\n", u, v, sx, sy);
            assert_true(hit);
            n++;
        }
    }
    return n;
}

/* Every pixel of colour c is within 1 px of the border's image. */
static void check_only_border(const fxd_lens *L, const fxd_view *V, const tu_image *t,
                              const uint8_t c[3])
{
    uint32_t x, y;
    unsigned side;
    double *pts = malloc(2 * 4 * 8192 * sizeof *pts), s;
    size_t n = 0, i;
    assert_non_null(pts);
    for (side = 0; side < 4; side++) {
        double len = side & 1 ? V->height : V->width, W = V->width, H = V->height;
        for (s = 0; s <= len && n < 4 * 8192; s += len / 8000) {
            double u = side == 0 ? -0.5 + s : side == 1 ? W - 0.5 : side == 2 ? W - 0.5 - s : -0.5;
            double v = side == 0 ? -0.5 : side == 1 ? -0.5 + s : side == 2 ? H - 0.5 : H - 0.5 - s;
            double ray[3], sx, sy;
            if (fxd_view_ray(V, u, v, ray) && fxd_lens_project(L, ray, &sx, &sy)) {
                pts[2 * n] = sx;
                pts[2 * n + 1] = sy;
                n++;
            }
        }
    }
    for (y = 0; y < t->img.height; y++)
        for (x = 0; x < t->img.width; x++) {
            double best = INFINITY;
            if (!is_rgb(px(t, x, y), c))
                continue;
            for (i = 0; i < n; i++)
                best = fmin(best, fmax(fabs(pts[2 * i] - x), fabs(pts[2 * i + 1] - y)));
            /* 0.5: the curve passes through the pixel's square (0.03: the
             * spacing of the points sampled here). */
            if (!(best <= 0.53))
                print_error("pixel (%u, %u) drawn %g px from the border\n", x, y, best);
            assert_true(best <= 0.53);
        }
    free(pts);
}

static void test_footprint_border(void **state)
{
    static const uint8_t c[3] = { 255, 0, 255 };
    fxd_lens L;
    fxd_view V;
    tu_image t;
    fxd_footprint_opts o = fxd_footprint_opts_default();
    unsigned n;
    (void)state;
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 400, 400, 199.5, 199.5, 200,
                                          200 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 320, 180, 90 * DEG), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 30 * DEG, -20 * DEG, 5 * DEG), FXD_OK);
    rgb_alloc(&t, 400, 400);
    rgb_clear(&t);
    o.grid = 0;
    assert_int_equal(fxd_preview_footprint(&L, &V, c, &o, &t.img), FXD_OK);
    n = check_border(&L, &V, &t, c);
    assert_true(n > 2000);
    check_only_border(&L, &V, &t, c);
    assert_true(tu_image_guards_ok(&t));

    /* With the grid: the border is still exact, grid pixels are blended
     * (0.6 of the colour on black) and lie on the grid lines. */
    rgb_clear(&t);
    o = fxd_footprint_opts_default();
    assert_int_equal(fxd_preview_footprint(&L, &V, c, &o, &t.img), FXD_OK);
    assert_true(check_border(&L, &V, &t, c) == n);
    {
        static const uint8_t g[3] = { 153, 0, 153 };
        unsigned k, hits = 0, total = 0;
        for (k = 1; k < 8; k++) {
            double u = -0.5 + k * 320.0 / 8, v;
            for (v = 0.3; v < 179; v += 0.5) {
                double sx, sy;
                const uint8_t *p;
                if (!fxd_map_point(&L, &V, u, v, &sx, &sy))
                    continue;
                p = px(&t, pix(sx), pix(sy));
                total++;
                hits += is_rgb(p, g) || is_rgb(p, c) || (p[1] == 0 && p[0] == p[2] && p[0] > 153);
            }
        }
        assert_true(total > 500);
        assert_int_equal(hits, total);
    }
    assert_true(tu_image_guards_ok(&t));
    tu_image_free(&t);
}

/* A view that leaves the lens field and the frame: lines stop at the field
 * edge and are clipped by the frame, nothing is written outside. */
static void test_footprint_clipped(void **state)
{
    static const uint8_t c[3] = { 0, 255, 0 };
    fxd_lens L;
    fxd_view V;
    tu_image t;
    fxd_footprint_opts o = fxd_footprint_opts_default();
    uint32_t x, y;
    unsigned drawn = 0;
    (void)state;
    /* A 180-degree circle of radius 200 cropped by a 400 x 240 sensor. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 400, 240, 199.5, 119.5, 200,
                                          180 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 300, 300, 120 * DEG), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 70 * DEG, 30 * DEG, 0), FXD_OK);
    rgb_alloc(&t, 400, 240);
    rgb_clear(&t);
    o.border_px = 3;
    assert_int_equal(fxd_preview_footprint(&L, &V, c, &o, &t.img), FXD_OK);
    assert_true(tu_image_guards_ok(&t));
    for (y = 0; y < 240; y++)
        for (x = 0; x < 400; x++)
            if (is_rgb(px(&t, x, y), c)) {
                drawn++;
                /* Inside the circle, give or take the 3-px stamp. */
                assert_true(hypot(x - 199.5, y - 119.5) <= 200 + 2);
            }
    assert_true(drawn > 100);
    check_border(&L, &V, &t, c);
    tu_image_free(&t);
}

static void test_footprint_layout(void **state)
{
    static fxd_layout lay;
    fxd_lens L;
    fxd_view q[4];
    tu_image t;
    fxd_footprint_opts o = fxd_footprint_opts_default();
    unsigned k;
    (void)state;
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 480, 480, 239.5, 239.5, 240,
                                          200 * DEG), FXD_OK);
    for (k = 0; k < 4; k++) {
        assert_int_equal(fxd_view_init_perspective_hfov(&q[k], 200, 120, 50 * DEG), FXD_OK);
        assert_int_equal(fxd_view_orient(&q[k], FXD_MOUNT_CEILING, k * 90 * DEG, -30 * DEG, 0),
                         FXD_OK);
    }
    assert_int_equal(fxd_layout_grid(&lay, 2, 2, q, 4), FXD_OK);
    rgb_alloc(&t, 480, 480);
    rgb_clear(&t);
    o.grid = 0;
    assert_int_equal(fxd_preview_footprint_layout(&L, &lay, &o, &t.img), FXD_OK);
    for (k = 0; k < 4; k++) {
        uint8_t c[3];
        fxd_preview_palette(k, c);
        assert_true(check_border(&L, &lay.cell[k].view, &t, c) > 500);
    }
    /* The palette's colours differ. */
    for (k = 0; k < 8; k++) {
        uint8_t a[3], b[3];
        unsigned j;
        fxd_preview_palette(k, a);
        fxd_preview_palette(k + 8, b);
        assert_memory_equal(a, b, 3);
        for (j = 0; j < k; j++) {
            fxd_preview_palette(j, b);
            assert_true(memcmp(a, b, 3) != 0);
        }
    }
    assert_true(tu_image_guards_ok(&t));
    tu_image_free(&t);
}

static void test_background(void **state)
{
    uint8_t gray[6 * 4], rgba[6 * 4 * 4];
    fxd_const_image s;
    tu_image t;
    unsigned i;
    (void)state;
    for (i = 0; i < sizeof gray; i++)
        gray[i] = (uint8_t)(i * 10);
    for (i = 0; i < sizeof rgba; i++)
        rgba[i] = (uint8_t)(i * 3);
    memset(&s, 0, sizeof s);
    s.fmt = FXD_PIX_GRAY8;
    s.width = 6;
    s.height = 4;
    s.data[0] = gray;
    s.stride[0] = 6;
    rgb_alloc(&t, 6, 4);
    assert_int_equal(fxd_preview_background(&s, 1, &t.img), FXD_OK);
    for (i = 0; i < 24; i++) {
        const uint8_t *p = px(&t, i % 6, i / 6);
        assert_true(p[0] == gray[i] && p[1] == gray[i] && p[2] == gray[i]);
    }
    assert_int_equal(fxd_preview_background(&s, 0.5, &t.img), FXD_OK);
    assert_int_equal(px(&t, 5, 3)[1], 115); /* 230 x 0.5 */
    assert_int_equal(px(&t, 1, 0)[2], 5);
    s.fmt = FXD_PIX_RGBA;
    s.data[0] = rgba;
    s.stride[0] = 24;
    assert_int_equal(fxd_preview_background(&s, 1, &t.img), FXD_OK);
    assert_true(px(&t, 2, 1)[0] == rgba[24 + 8] && px(&t, 2, 1)[2] == rgba[24 + 10]);
    assert_true(tu_image_guards_ok(&t));
    /* Errors. */
    assert_int_equal(fxd_preview_background(&s, 1.5, &t.img), FXD_E_ARG);
    assert_int_equal(fxd_preview_background(&s, NAN, &t.img), FXD_E_ARG);
    assert_int_equal(fxd_preview_background(NULL, 1, &t.img), FXD_E_ARG);
    s.stride[0] = 23;
    assert_int_equal(fxd_preview_background(&s, 1, &t.img), FXD_E_STRIDE);
    s.stride[0] = 24;
    s.width = 5;
    assert_int_equal(fxd_preview_background(&s, 1, &t.img), FXD_E_SIZE);
    s.width = 6;
    s.fmt = FXD_PIX_NONE;
    assert_int_equal(fxd_preview_background(&s, 1, &t.img), FXD_E_FORMAT);
    tu_image_free(&t);
}

static void test_footprint_errors(void **state)
{
    static const uint8_t c[3] = { 1, 2, 3 };
    fxd_lens L;
    fxd_view V;
    tu_image t, g;
    fxd_footprint_opts o;
    (void)state;
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 64, 48, 31.5, 23.5, 24,
                                          180 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 32, 24, 90 * DEG), FXD_OK);
    rgb_alloc(&t, 64, 48);
    assert_int_equal(fxd_preview_footprint(NULL, &V, c, NULL, &t.img), FXD_E_ARG);
    assert_int_equal(fxd_preview_footprint(&L, NULL, c, NULL, &t.img), FXD_E_ARG);
    assert_int_equal(fxd_preview_footprint(&L, &V, NULL, NULL, &t.img), FXD_E_ARG);
    assert_int_equal(fxd_preview_footprint(&L, &V, c, NULL, NULL), FXD_E_ARG);
    o = fxd_footprint_opts_default();
    o.border_px = 0;
    assert_int_equal(fxd_preview_footprint(&L, &V, c, &o, &t.img), FXD_E_ARG);
    o = fxd_footprint_opts_default();
    o.grid_alpha = 0;
    assert_int_equal(fxd_preview_footprint(&L, &V, c, &o, &t.img), FXD_E_ARG);
    o = fxd_footprint_opts_default();
    o.max_step = 1.5;
    assert_int_equal(fxd_preview_footprint(&L, &V, c, &o, &t.img), FXD_E_ARG);
    /* The canvas must be the lens frame, RGB24. */
    L.width = 65;
    assert_int_equal(fxd_preview_footprint(&L, &V, c, NULL, &t.img), FXD_E_SIZE);
    L.width = 64;
    tu_image_alloc(&g, FXD_PIX_GRAY8, 64, 48, 0);
    assert_int_equal(fxd_preview_footprint(&L, &V, c, NULL, &g.img), FXD_E_FORMAT);
    tu_image_free(&g);
    t.img.stride[0] = 100;
    assert_int_equal(fxd_preview_footprint(&L, &V, c, NULL, &t.img), FXD_E_STRIDE);
    t.img.stride[0] = 64 * 3 + 5;
    V.width = 0;
    assert_int_equal(fxd_preview_footprint(&L, &V, c, NULL, &t.img), FXD_E_MODEL);
    V.width = 32;
    assert_int_equal(fxd_preview_footprint(&L, &V, c, NULL, &t.img), FXD_OK);
    assert_int_equal(fxd_preview_footprint_layout(&L, NULL, NULL, &t.img), FXD_E_ARG);
    assert_true(tu_image_guards_ok(&t));
    tu_image_free(&t);
}

/* ---- Sampling scale -------------------------------------------------------------- */

/* A 120-degree perspective view along the axis of an equidistant lens:
 * at distance rho from the view's principal point the ray is
 * theta = atan(rho / f') off the axis, landing at r = f theta, so
 *   radial stretch      dr / drho = f f' / (f'^2 + rho^2)
 *   tangential stretch  r / rho   = f atan(rho / f') / rho   (f / f' at rho = 0). */
static void analytic(double f, double fv, double rho, double *s_rad, double *s_tan)
{
    *s_rad = f * fv / (fv * fv + rho * rho);
    *s_tan = rho > 0 ? f * atan(rho / fv) / rho : f / fv;
}

static void test_scale_analytic(void **state)
{
    fxd_lens L;
    fxd_view V;
    fxd_lens_view lv;
    double f, fv, J[4], s, smax, smin, sr, st;
    tu_image t;
    fxd_scale_stats stats;
    tu_rng g;
    unsigned k;
    (void)state;
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 960, 960, 479.5, 479.5, 480,
                                          180 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 640, 360, 120 * DEG), FXD_OK);
    f = 2 * 480 / M_PI;            /* 305.6 px per radian */
    fv = 320 / tan(60 * DEG);      /* 184.8 px */
    ASSERT_NEAR(V.f, fv, 1e-9);
    lv.lens = &L;
    lv.view = &V;
    /* The centre: J = (f / f') I, every measure f / f' = 1.654. */
    assert_int_equal(fxd_sampling_jacobian(fxd_lens_view_coord, &lv, V.cx, V.cy, FXD_SCALE_STEP, J), 1);
    ASSERT_NEAR(J[0], f / fv, 1e-7);
    ASSERT_NEAR(J[3], f / fv, 1e-7);
    ASSERT_NEAR(J[1], 0, 1e-7);
    ASSERT_NEAR(J[2], 0, 1e-7);
    assert_int_equal(fxd_sampling_scale(fxd_lens_view_coord, &lv, V.cx, V.cy, FXD_SCALE_AREA, &s), 1);
    ASSERT_NEAR(s, f / fv, 1e-7);
    ASSERT_NEAR(f / fv, 1.6540, 1e-4);
    /* Anywhere: the radial and tangential stretches are the singular values. */
    tu_rng_seed(&g, 5);
    for (k = 0; k < 200; k++) {
        double u = tu_rng_unit(&g) * 639, v = tu_rng_unit(&g) * 359;
        double rho = hypot(u - V.cx, v - V.cy);
        analytic(f, fv, rho, &sr, &st);
        assert_int_equal(fxd_sampling_scale(fxd_lens_view_coord, &lv, u, v, FXD_SCALE_MAX, &smax), 1);
        assert_int_equal(fxd_sampling_scale(fxd_lens_view_coord, &lv, u, v, FXD_SCALE_MIN, &smin), 1);
        assert_int_equal(fxd_sampling_scale(fxd_lens_view_coord, &lv, u, v, FXD_SCALE_AREA, &s), 1);
        ASSERT_NEAR(smax, fmax(sr, st), 1e-6);
        ASSERT_NEAR(smin, fmin(sr, st), 1e-6);
        ASSERT_NEAR(s, sqrt(sr * st), 1e-6);
    }
    /* The corner magnifies, radially most: rho = 367 px, 63 degrees off the axis. */
    analytic(f, fv, hypot(V.cx, V.cy), &sr, &st);
    assert_true(sr < 0.4 && st > 0.9 && st < 1);

    /* The map: each pixel is the colour of its scale (away from contours and
     * the legend), and the statistics add up. */
    rgb_alloc(&t, 640, 360);
    assert_int_equal(fxd_preview_scale(640, 360, fxd_lens_view_coord, &lv, NULL, &t.img, &stats),
                     FXD_OK);
    assert_true(tu_image_guards_ok(&t));
    assert_int_equal(stats.valid, 640 * 360);
    assert_int_equal(stats.magnified + stats.decimated, stats.valid);
    analytic(f, fv, hypot(319.5, 179.5), &sr, &st);
    ASSERT_NEAR(stats.min, sqrt(sr * st), 1e-3);
    analytic(f, fv, 0.5 * sqrt(2.0), &sr, &st);
    ASSERT_NEAR(stats.max, sqrt(sr * st), 1e-6);
    for (k = 0; k < 200; k++) {
        uint32_t i = tu_rng_below(&g, 640), j = tu_rng_below(&g, 300);
        uint8_t want[3];
        const uint8_t *p = px(&t, i, j);
        analytic(f, fv, hypot(i - V.cx, j - V.cy), &sr, &st);
        fxd_scale_color(sqrt(sr * st), want);
        if (p[0] == want[0] / 2 && p[1] == want[1] / 2 && p[2] == want[2] / 2)
            continue; /* a contour pixel */
        assert_true(abs(p[0] - want[0]) <= 1 && abs(p[1] - want[1]) <= 1 &&
                    abs(p[2] - want[2]) <= 1);
    }
    /* Contours: along the row v = 180 (0.5 below the centre), a pixel whose
     * floor(log2 scale) differs from its left neighbour's is darkened. */
    {
        fxd_scale_opts o = fxd_scale_opts_default();
        unsigned dark = 0;
        uint32_t i;
        o.legend = 0;
        assert_int_equal(fxd_preview_scale(640, 360, fxd_lens_view_coord, &lv, &o, &t.img, NULL),
                         FXD_OK);
        for (i = 1; i < 640; i++) {
            double a, b;
            uint8_t want[3];
            const uint8_t *p = px(&t, i, 180);
            analytic(f, fv, hypot(i - 1 - V.cx, 0.5), &sr, &st);
            a = sqrt(sr * st);
            analytic(f, fv, hypot(i - V.cx, 0.5), &sr, &st);
            b = sqrt(sr * st);
            if (floor(log2(a)) == floor(log2(b)))
                continue;
            fxd_scale_color(b, want);
            assert_true(abs(p[0] - want[0] / 2) <= 1 && abs(p[1] - want[1] / 2) <= 1 &&
                        abs(p[2] - want[2] / 2) <= 1);
            dark++;
        }
        assert_int_equal(dark, 2); /* 1.65 at the centre, 0.64 at the ends: 1 is crossed twice */
    }
    tu_image_free(&t);
}

static void test_scale_color_legend(void **state)
{
    static const double s[5] = { 0.25, 0.5, 1, 2, 4 };
    static const uint8_t want[5][3] = {
        { 5, 48, 97 }, { 67, 147, 195 }, { 247, 247, 247 }, { 214, 96, 77 }, { 103, 0, 31 }
    };
    fxd_lens L;
    fxd_view V;
    fxd_lens_view lv;
    tu_image t;
    fxd_scale_opts o = fxd_scale_opts_default();
    uint8_t c[3], d[3];
    unsigned k;
    (void)state;
    for (k = 0; k < 5; k++) {
        fxd_scale_color(s[k], c);
        assert_memory_equal(c, want[k], 3);
    }
    fxd_scale_color(0.01, c);
    assert_memory_equal(c, want[0], 3);
    fxd_scale_color(100, c);
    assert_memory_equal(c, want[4], 3);
    fxd_scale_color(sqrt(2.0), c); /* halfway from white to red */
    assert_true(abs(c[0] - 231) <= 1 && abs(c[1] - 172) <= 1 && abs(c[2] - 162) <= 1);
    fxd_scale_color(0, c);
    assert_true(c[0] == 0 && c[1] == 0 && c[2] == 0);
    fxd_scale_color(NAN, c);
    assert_true(c[0] == 0 && c[1] == 0 && c[2] == 0);
    fxd_scale_color(INFINITY, c);
    assert_true(c[0] == 0 && c[1] == 0 && c[2] == 0);

    /* The legend: a dark bar H / 8 tall with the ramp from 1/4 to 4. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 400, 400, 199.5, 199.5, 200,
                                          180 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 240, 160, 90 * DEG), FXD_OK);
    lv.lens = &L;
    lv.view = &V;
    rgb_alloc(&t, 240, 160);
    assert_int_equal(fxd_preview_scale(240, 160, fxd_lens_view_coord, &lv, &o, &t.img, NULL),
                     FXD_OK);
    {
        static const uint8_t bar[3] = { 40, 40, 40 };
        long hb = 160 / 8, y0 = 160 - hb, x0 = 240 / 12, x1 = 239 - 240 / 12;
        assert_true(is_rgb(px(&t, 0, 159), bar));
        assert_true(is_rgb(px(&t, 239, y0), bar));
        assert_true(is_rgb(px(&t, x0, y0 + 3), want[0]));
        assert_true(is_rgb(px(&t, x1, y0 + 3), want[4]));
        {
            const uint8_t *m = px(&t, (x0 + x1) / 2, y0 + 3); /* log2 -0.01: nearly white */
            assert_true(m[0] >= 243 && m[1] >= 243 && m[2] >= 243);
        }
        assert_false(is_rgb(px(&t, 120, y0 - 1), bar));
    }
    /* Without it, the bottom row is the map; too small a frame has none. */
    o.legend = 0;
    o.contours = 0;
    assert_int_equal(fxd_preview_scale(240, 160, fxd_lens_view_coord, &lv, &o, &t.img, NULL),
                     FXD_OK);
    {
        double sc;
        assert_int_equal(fxd_sampling_scale(fxd_lens_view_coord, &lv, 5, 159, FXD_SCALE_AREA, &sc), 1);
        fxd_scale_color(sc, d);
        assert_true(is_rgb(px(&t, 5, 159), d));
    }
    assert_true(tu_image_guards_ok(&t));
    tu_image_free(&t);
    rgb_alloc(&t, 90, 60);
    o = fxd_scale_opts_default();
    V.width = 90;
    V.height = 60;
    assert_int_equal(fxd_preview_scale(90, 60, fxd_lens_view_coord, &lv, &o, &t.img, NULL), FXD_OK);
    {
        static const uint8_t bar[3] = { 40, 40, 40 };
        assert_false(is_rgb(px(&t, 45, 59), bar)); /* under 96 x 64: no legend */
    }
    tu_image_free(&t);
}

/* Pixels without a source are black and not counted; a layout's cells
 * keep their own scales up to their edges. */
static void test_scale_invalid_layout(void **state)
{
    static fxd_layout lay;
    fxd_lens L;
    fxd_view V, q[2];
    fxd_lens_view lv;
    fxd_lens_layout ll;
    tu_image t;
    fxd_scale_stats st;
    uint32_t i, j;
    uint64_t valid = 0;
    (void)state;
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 400, 400, 199.5, 199.5, 200,
                                          180 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_equirect(&V, 200, 100, -120 * DEG, 120 * DEG, -90 * DEG,
                                            90 * DEG), FXD_OK);
    lv.lens = &L;
    lv.view = &V;
    rgb_alloc(&t, 200, 100);
    assert_int_equal(fxd_preview_scale(200, 100, fxd_lens_view_coord, &lv, NULL, &t.img, &st),
                     FXD_OK);
    for (j = 0; j < 100; j++)
        for (i = 0; i < 200; i++) {
            double sx, sy;
            int ok = fxd_map_point(&L, &V, i, j, &sx, &sy);
            valid += (uint64_t)ok;
            if (!ok && j < 100 - 12) {
                const uint8_t *p = px(&t, i, j);
                assert_true(p[0] == 0 && p[1] == 0 && p[2] == 0);
            }
        }
    assert_true(st.valid >= valid && st.valid <= valid + 400); /* one-sided at the edges */
    assert_true(st.valid < 200 * 100);
    assert_true(st.min > 0 && st.min <= st.max);
    tu_image_free(&t);

    /* Two cells: a wide and a narrow view side by side. */
    assert_int_equal(fxd_view_init_perspective_hfov(&q[0], 100, 80, 120 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&q[1], 100, 80, 40 * DEG), FXD_OK);
    assert_int_equal(fxd_layout_grid(&lay, 2, 1, q, 2), FXD_OK);
    ll.lens = &L;
    ll.layout = &lay;
    for (j = 0; j < 80; j += 7) {
        for (i = 98; i < 102; i++) {
            double a, b;
            lv.view = &q[i / 100];
            assert_int_equal(fxd_sampling_scale(fxd_lens_layout_coord, &ll, i, j, FXD_SCALE_AREA, &a), 1);
            assert_int_equal(fxd_sampling_scale(fxd_lens_view_coord, &lv, i % 100, j, FXD_SCALE_AREA, &b), 1);
            ASSERT_NEAR(a, b, 1e-9);
        }
    }
    rgb_alloc(&t, 200, 80);
    assert_int_equal(fxd_preview_scale(200, 80, fxd_lens_layout_coord, &ll, NULL, &t.img, &st),
                     FXD_OK);
    assert_int_equal(st.valid, 200 * 80);
    assert_true(st.magnified > 0 && st.decimated > 0);
    tu_image_free(&t);
}

static void test_singular_values(void **state)
{
    double J[4], a, b, th = 0.7;
    (void)state;
    J[0] = 3; J[1] = 0; J[2] = 0; J[3] = -2;
    fxd_singular_values2(J, &a, &b);
    ASSERT_NEAR(a, 3, 1e-15);
    ASSERT_NEAR(b, 2, 1e-15);
    /* A rotation times diag(5, 0.5) times another rotation. */
    J[0] = cos(th) * 5 * cos(0.2) - sin(th) * 0.5 * sin(0.2);
    J[1] = -cos(th) * 5 * sin(0.2) - sin(th) * 0.5 * cos(0.2);
    J[2] = sin(th) * 5 * cos(0.2) + cos(th) * 0.5 * sin(0.2);
    J[3] = -sin(th) * 5 * sin(0.2) + cos(th) * 0.5 * cos(0.2);
    fxd_singular_values2(J, &a, &b);
    ASSERT_NEAR(a, 5, 1e-12);
    ASSERT_NEAR(b, 0.5, 1e-12);
    /* [1 2; 3 4]: J^T J has eigenvalues 15 +- sqrt(221). */
    J[0] = 1; J[1] = 2; J[2] = 3; J[3] = 4;
    fxd_singular_values2(J, &a, &b);
    ASSERT_NEAR(a, sqrt(15 + sqrt(221.0)), 1e-12);
    ASSERT_NEAR(b, sqrt(15 - sqrt(221.0)), 1e-12);
    ASSERT_NEAR(a * b, 2, 1e-12); /* |det| */
    fxd_singular_values2(J, NULL, NULL);
}

static int invalid_fn(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx;
    *sx = u;
    *sy = v;
    return u < 3; /* valid only left of u = 3 */
}

static void test_scale_errors(void **state)
{
    fxd_scale_opts o = fxd_scale_opts_default();
    tu_image t, g;
    double J[4], s;
    fxd_scale_stats st;
    (void)state;
    rgb_alloc(&t, 8, 8);
    assert_int_equal(fxd_preview_scale(8, 8, NULL, NULL, NULL, &t.img, NULL), FXD_E_ARG);
    assert_int_equal(fxd_preview_scale(8, 8, invalid_fn, NULL, NULL, NULL, NULL), FXD_E_ARG);
    assert_int_equal(fxd_preview_scale(9, 8, invalid_fn, NULL, NULL, &t.img, NULL), FXD_E_SIZE);
    assert_int_equal(fxd_preview_scale(0, 0, invalid_fn, NULL, NULL, &t.img, NULL), FXD_E_SIZE);
    o.step = 0;
    assert_int_equal(fxd_preview_scale(8, 8, invalid_fn, NULL, &o, &t.img, NULL), FXD_E_ARG);
    o = fxd_scale_opts_default();
    o.measure = (fxd_scale_measure)7;
    assert_int_equal(fxd_preview_scale(8, 8, invalid_fn, NULL, &o, &t.img, NULL), FXD_E_ARG);
    tu_image_alloc(&g, FXD_PIX_GRAY8, 8, 8, 0);
    assert_int_equal(fxd_preview_scale(8, 8, invalid_fn, NULL, NULL, &g.img, NULL), FXD_E_FORMAT);
    tu_image_free(&g);
    /* The identity where valid: scale 1 (neither magnified nor decimated);
     * u = 2 has only its left side: one-sided along u. */
    assert_int_equal(fxd_preview_scale(8, 8, invalid_fn, NULL, NULL, &t.img, &st), FXD_OK);
    assert_int_equal(st.valid, 3 * 8);
    assert_int_equal(st.magnified + st.decimated, 0);
    ASSERT_NEAR(st.min, 1, 1e-12);
    assert_true(px(&t, 3, 0)[0] == 0 && px(&t, 7, 7)[1] == 0);
    assert_true(tu_image_guards_ok(&t));
    assert_int_equal(fxd_sampling_jacobian(invalid_fn, NULL, 2.995, 0, 0.01, J), 1);
    ASSERT_NEAR(J[0], 1, 1e-12);
    assert_int_equal(fxd_sampling_jacobian(invalid_fn, NULL, 5, 0, 0.01, J), 0);
    assert_int_equal(fxd_sampling_jacobian(invalid_fn, NULL, 0, 0, 0, J), 0);
    assert_int_equal(fxd_sampling_jacobian(invalid_fn, NULL, 0, 0, NAN, J), 0);
    assert_int_equal(fxd_sampling_jacobian(NULL, NULL, 0, 0, 0.1, J), 0);
    assert_int_equal(fxd_sampling_scale(invalid_fn, NULL, 0, 0, (fxd_scale_measure)3, &s), 0);
    assert_int_equal(fxd_sampling_scale(invalid_fn, NULL, 0, 0, FXD_SCALE_MAX, NULL), 0);
    tu_image_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_footprint_border),
        cmocka_unit_test(test_footprint_clipped),
        cmocka_unit_test(test_footprint_layout),
        cmocka_unit_test(test_background),
        cmocka_unit_test(test_footprint_errors),
        cmocka_unit_test(test_scale_analytic),
        cmocka_unit_test(test_scale_color_legend),
        cmocka_unit_test(test_scale_invalid_layout),
        cmocka_unit_test(test_singular_values),
        cmocka_unit_test(test_scale_errors),
    };
    return cmocka_run_group_tests_name("preview", tests, NULL, NULL);
}
