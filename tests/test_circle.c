/*
 * test_circle.c - image-circle detection (src/model/circle.c): the fast
 * method of Li, Fei and Yang and the robust sub-pixel one on frames of the
 * synthetic scene with a known lens (clean, noise, vignetting, a bright
 * object touching the circle, a sensor cropping it), the point fit, the
 * lens and lens file of a detection, and the frames without a circle.
 * Prints the table of both methods' errors that docs/lens.md quotes.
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
#include "fxdewarp/circle.h"
#include "fxdewarp/lensfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

/* The robust method's target: centre and radius within this. */
#define TARGET_PX 0.5

/* ---- Synthetic frames -------------------------------------------------------- */

enum { C_NOISE = 1, C_VIGNETTE = 2, C_BLOB = 4, C_CROP = 8 };

#define NOISE_SIGMA 8.0     /* gray levels, the same on R, G and B (so on luma) */
#define VIGNETTE 0.75       /* brightness 1 - 0.75 (r/R)^2: a quarter at the rim */
#define CROP 0.2            /* of the diameter, cut at the top and at the bottom */

/* A frame and the circle it holds. */
typedef struct frame {
    uint8_t *buf;           /* the rendered frame (owned) */
    const uint8_t *rgb;     /* first row of the (possibly cropped) frame */
    uint32_t w, h;
    size_t stride;
    double cx, cy, r;       /* the truth, in the frame */
} frame;

static double gauss(tu_rng *g)
{
    double u = tu_rng_unit(g), v = tu_rng_unit(g);
    if (u < 1e-12)
        u = 1e-12;
    return sqrt(-2 * log(u)) * cos(2 * M_PI * v);
}

static uint8_t clamp8(double v)
{
    return (uint8_t)(v <= 0 ? 0 : v >= 255 ? 255 : v + 0.5);
}

/* Render the scene through an equidistant 200-degree lens whose circle has
 * radius r at (cx, cy) in a w x h frame. */
static void render(frame *f, uint32_t w, uint32_t h, double cx, double cy, double r,
                   fxd_projection proj, double fov, unsigned ss)
{
    fxd_lens L;
    memset(f, 0, sizeof *f);
    assert_int_equal(fxd_lens_init_circle(&L, proj, w, h, cx, cy, r, fov), FXD_OK);
    f->stride = (size_t)w * 3;
    f->buf = malloc(f->stride * h);
    assert_non_null(f->buf);
    assert_int_equal(fxd_scene_render_rgb(&L, ss, f->buf, f->stride), FXD_OK);
    f->rgb = f->buf;
    f->w = w;
    f->h = h;
    f->cx = cx;
    f->cy = cy;
    f->r = r;
}

/* A copy of `src` under the conditions in `flags` (the blob at angle
 * blob_deg, clockwise from +x on screen). */
static void degrade(const frame *src, frame *f, unsigned flags, double blob_deg, uint64_t seed)
{
    double R = src->r, bx = src->cx + (R + R / 22.5) * cos(blob_deg * DEG),
           by = src->cy + (R + R / 22.5) * sin(blob_deg * DEG), br = R / 15;
    uint32_t x, y, y0 = 0;
    tu_rng g;
    *f = *src;
    f->buf = malloc(src->stride * src->h);
    assert_non_null(f->buf);
    memcpy(f->buf, src->rgb, src->stride * src->h);
    tu_rng_seed(&g, seed);
    for (y = 0; y < src->h; y++)
        for (x = 0; x < src->w; x++) {
            uint8_t *p = f->buf + (size_t)y * src->stride + 3 * (size_t)x;
            double rr = hypot(x - src->cx, y - src->cy);
            unsigned k;
            if (flags & C_VIGNETTE) {
                double v = fmax(0, 1 - VIGNETTE * (rr / R) * (rr / R));
                for (k = 0; k < 3; k++)
                    p[k] = clamp8(p[k] * v);
            }
            /* A bright object outside the circle, touching its edge. */
            if ((flags & C_BLOB) && rr > R + 0.5 && hypot(x - bx, y - by) < br)
                p[0] = p[1] = p[2] = 235;
            if (flags & C_NOISE) {
                double n = NOISE_SIGMA * gauss(&g);
                for (k = 0; k < 3; k++)
                    p[k] = clamp8(p[k] + n);
            }
        }
    f->rgb = f->buf;
    if (flags & C_CROP) {
        /* A sensor 1.2 R tall, cutting 20% of the diameter top and bottom. */
        y0 = (uint32_t)lround(src->cy - (1 - 2 * CROP) * R);
        f->h = (uint32_t)lround(2 * (1 - 2 * CROP) * R);
        assert_true(y0 + f->h <= src->h);
        f->rgb = f->buf + (size_t)y0 * f->stride;
        f->cy = src->cy - y0;
    }
}

static fxd_const_image frame_image(const frame *f)
{
    fxd_const_image im;
    memset(&im, 0, sizeof im);
    im.fmt = FXD_PIX_RGB24;
    im.width = f->w;
    im.height = f->h;
    im.data[0] = f->rgb;
    im.stride[0] = f->stride;
    return im;
}

/* The frame's luma as a GRAY8 plane (malloc'ed), as fxd-map render --gray. */
static uint8_t *frame_gray(const frame *f)
{
    uint8_t *g = malloc((size_t)f->w * f->h);
    uint32_t x, y;
    assert_non_null(g);
    for (y = 0; y < f->h; y++)
        for (x = 0; x < f->w; x++) {
            const uint8_t *p = f->rgb + (size_t)y * f->stride + 3 * (size_t)x;
            g[(size_t)y * f->w + x] = (uint8_t)((77u * p[0] + 150u * p[1] + 29u * p[2] + 128u) >> 8);
        }
    return g;
}

typedef struct err3 {
    int st;
    double dc, dr;          /* |centre error|, radius error (signed) */
} err3;

static err3 measure(int fast, const fxd_const_image *im, const frame *f, fxd_circle *out)
{
    err3 e;
    fxd_circle c;
    memset(&c, 0, sizeof c);
    e.st = fast ? fxd_circle_detect_fast(im, NULL, &c) : fxd_circle_detect(im, NULL, &c);
    e.dc = hypot(c.cx - f->cx, c.cy - f->cy);
    e.dr = c.radius - f->r;
    if (out)
        *out = c;
    return e;
}

static void assert_target(err3 e, const char *what)
{
    if (e.st != FXD_OK || !(e.dc <= TARGET_PX) || !(fabs(e.dr) <= TARGET_PX))
        print_error("%s: status %d, centre error %.3f px, radius error %.3f px\n", what,
                    e.st, e.dc, e.dr);
    assert_int_equal(e.st, FXD_OK);
    assert_true(e.dc <= TARGET_PX);
    assert_true(fabs(e.dr) <= TARGET_PX);
}

/* ---- The 1920-px cases and the table ---------------------------------------- */

static frame big; /* 1920 x 1920, R = 900, centre (972.87, 951.69) */

static int group_setup(void **state)
{
    (void)state;
    render(&big, 1920, 1920, 959.5 + 13.37, 959.5 - 7.81, 900, FXD_PROJ_EQUIDISTANT,
           200 * DEG, 2);
    return 0;
}

static int group_teardown(void **state)
{
    (void)state;
    free(big.buf);
    return 0;
}

static const struct {
    const char *name;
    unsigned flags;
} cases[] = {
    { "clean", 0 },
    { "noise, sigma 8", C_NOISE },
    { "vignetting, 25% at the rim", C_VIGNETTE },
    { "bright object touching the circle", C_BLOB },
    { "cropped 20% top and bottom", C_CROP },
    { "all four", C_NOISE | C_VIGNETTE | C_BLOB | C_CROP },
};

static void cell(char *buf, size_t n, err3 e)
{
    if (e.st != FXD_OK)
        snprintf(buf, n, "fails (%s) | |", fxd_status_str(e.st));
    else
        snprintf(buf, n, "%.3f | %+.3f", e.dc, e.dr);
}

static void test_table_1920(void **state)
{
    unsigned k;
    (void)state;
    printf("\n| 1920 x 1920 (cropped: 1920 x 1080), R = 900 | fast: centre error (px) | "
           "fast: radius error (px) | robust: centre error (px) | robust: radius error (px) |"
           "\n|---|---:|---:|---:|---:|\n");
    for (k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        frame f;
        fxd_const_image im;
        fxd_circle c;
        err3 a, b;
        char ca[96], cb[96];
        degrade(&big, &f, cases[k].flags, 200, 1000 + k);
        im = frame_image(&f);
        a = measure(1, &im, &f, NULL);
        b = measure(0, &im, &f, &c);
        cell(ca, sizeof ca, a);
        cell(cb, sizeof cb, b);
        printf("| %s | %s | %s |\n", cases[k].name, ca, cb);
        assert_target(b, cases[k].name);
        /* The robust fit saw what it should: both side arcs, and the top
         * and bottom only when the sensor shows them. */
        assert_true((c.sides & (FXD_CIRCLE_LEFT | FXD_CIRCLE_RIGHT)) ==
                    (FXD_CIRCLE_LEFT | FXD_CIRCLE_RIGHT));
        if (cases[k].flags & C_CROP)
            assert_int_equal(c.sides & (FXD_CIRCLE_TOP | FXD_CIRCLE_BOTTOM), 0);
        else
            assert_int_equal(c.sides, 15);
        assert_true(c.rms < 0.5);
        assert_true(2 * c.inliers >= c.points);
        if (cases[k].flags == 0) {
            /* The fast method is within a pixel on a clean frame. */
            assert_int_equal(a.st, FXD_OK);
            assert_true(a.dc < 1 && fabs(a.dr) < 1);
        }
        free(f.buf);
    }
    fflush(stdout);
}

/* The same frame as GRAY8, RGBA and I420 (the Y plane) gives the same answer. */
static void test_formats(void **state)
{
    frame f;
    fxd_const_image im, g;
    fxd_circle a, b;
    uint8_t *gray, *rgba;
    size_t i, n;
    (void)state;
    render(&f, 512, 400, 250.3, 205.8, 180, FXD_PROJ_EQUISOLID, 190 * DEG, 2);
    im = frame_image(&f);
    n = (size_t)f.w * f.h;
    assert_int_equal(fxd_circle_detect(&im, NULL, &a), FXD_OK);
    gray = frame_gray(&f);
    rgba = malloc(4 * n);
    assert_non_null(rgba);
    for (i = 0; i < n; i++) {
        memcpy(rgba + 4 * i, f.rgb + 3 * i, 3);
        rgba[4 * i + 3] = (uint8_t)(i * 7);
    }
    memset(&g, 0, sizeof g);
    g.fmt = FXD_PIX_GRAY8;
    g.width = f.w;
    g.height = f.h;
    g.data[0] = gray;
    g.stride[0] = f.w;
    assert_int_equal(fxd_circle_detect(&g, NULL, &b), FXD_OK);
    assert_true(a.cx == b.cx && a.cy == b.cy && a.radius == b.radius);
    g.fmt = FXD_PIX_I420; /* the chroma planes are not read */
    assert_int_equal(fxd_circle_detect(&g, NULL, &b), FXD_OK);
    assert_true(a.cx == b.cx && a.cy == b.cy && a.radius == b.radius);
    g.fmt = FXD_PIX_RGBA;
    g.data[0] = rgba;
    g.stride[0] = 4 * (size_t)f.w;
    assert_int_equal(fxd_circle_detect(&g, NULL, &b), FXD_OK);
    assert_true(a.cx == b.cx && a.cy == b.cy && a.radius == b.radius);
    assert_int_equal(fxd_circle_detect_fast(&im, NULL, &a), FXD_OK);
    assert_int_equal(fxd_circle_detect_fast(&g, NULL, &b), FXD_OK);
    assert_true(a.cx == b.cx && a.cy == b.cy && a.radius == b.radius);
    free(gray);
    free(rgba);
    free(f.buf);
}

/* ---- Smaller frames: many lenses, centres and conditions ------------------------ */

static void test_sweep(void **state)
{
    static const fxd_projection projs[4] = { FXD_PROJ_EQUIDISTANT, FXD_PROJ_EQUISOLID,
                                             FXD_PROJ_STEREOGRAPHIC, FXD_PROJ_ORTHOGRAPHIC };
    tu_rng g;
    unsigned k;
    double worst_c = 0, worst_r = 0;
    (void)state;
    tu_rng_seed(&g, 77);
    for (k = 0; k < 24; k++) {
        uint32_t w = 320 + 32 * tu_rng_below(&g, 8), h = 320 + 32 * tu_rng_below(&g, 6);
        unsigned flags = k < 16 ? k : tu_rng_below(&g, 16), ss = 1 + (k & 1);
        double m = (w < h ? w : h), r = m * (0.36 + 0.1 * tu_rng_unit(&g));
        double cx = (w - 1) / 2.0 + (tu_rng_unit(&g) - 0.5) * 30;
        double cy = (h - 1) / 2.0 + (tu_rng_unit(&g) - 0.5) * 30;
        fxd_projection p = projs[k % 4];
        /* Not 180 degrees with this scene (but orthographic, which ends there):
         * its grid line at theta = 90 degrees is a dark ring, f x 0.0075 px
         * wide, just inside the rim (docs/lens.md). */
        double fov = p == FXD_PROJ_ORTHOGRAPHIC ? 180 * DEG : (185 + 5 * (k % 4)) * DEG;
        frame base, f;
        fxd_const_image im;
        err3 e;
        char what[160];
        if (flags & C_CROP)
            h = (uint32_t)ceil(2 * r + 40); /* room for the crop's window */
        cy = (h - 1) / 2.0 + (tu_rng_unit(&g) - 0.5) * 16;
        render(&base, w, h, cx, cy, r, p, fov, ss);
        degrade(&base, &f, flags, 360 * tu_rng_unit(&g), 5000 + k);
        im = frame_image(&f);
        e = measure(0, &im, &f, NULL);
        snprintf(what, sizeof what, "case %u: %ux%u %s %.0f deg, R %.2f at %.2f,%.2f, "
                 "flags %u, ss %u", k, (unsigned)f.w, (unsigned)f.h, fxd_projection_name(p),
                 fov / DEG, r, f.cx, f.cy, flags, ss);
        assert_target(e, what);
        worst_c = fmax(worst_c, e.dc);
        worst_r = fmax(worst_r, fabs(e.dr));
        free(base.buf);
        free(f.buf);
    }
    printf("sweep: 24 frames of 320..544 px, worst centre error %.3f px, radius %.3f px\n",
           worst_c, worst_r);
}

/* The frame fxd-map render makes: the circle touches all four sides, only
 * the corners are dark. */
static void test_touching(void **state)
{
    frame f;
    fxd_const_image im;
    err3 e;
    fxd_circle c;
    (void)state;
    render(&f, 480, 480, 239.5, 239.5, 240, FXD_PROJ_EQUIDISTANT, 190 * DEG, 2);
    im = frame_image(&f);
    e = measure(0, &im, &f, &c);
    assert_target(e, "touching");
    /* The fast method sees no side: the frame bounds the disc on all four. */
    assert_int_equal(fxd_circle_detect_fast(&im, NULL, &c), FXD_E_MODEL);
    free(f.buf);
}

/* Circles whose centre lies beyond the frame: the rays of the second pass
 * start outside and are sampled where they cross the frame. */
static void test_centre_outside(void **state)
{
    static const double c[3][3] = { { 700.3, 240.7, 300 }, { -30.2, 200.4, 350 },
                                    { 320.5, 520.2, 300 } };
    unsigned k;
    (void)state;
    for (k = 0; k < 3; k++) {
        frame f;
        fxd_const_image im;
        fxd_circle out;
        err3 e;
        render(&f, 640, 480, c[k][0], c[k][1], c[k][2], FXD_PROJ_EQUIDISTANT, 200 * DEG, 2);
        im = frame_image(&f);
        e = measure(0, &im, &f, &out);
        assert_target(e, "centre outside the frame");
        free(f.buf);
    }
}

/* ---- The fast method, exactly --------------------------------------------------- */

/* A crisp disc of pixels with (x - 100)^2 + (y - 80)^2 <= 50.2^2: the
 * extreme columns 50 and 150 hold rows 76..84, the first three met are
 * 76, 77, 78; the extreme rows 30 and 130 hold columns 96..104. */
static void test_fast_exact(void **state)
{
    uint8_t *img = calloc(200, 170);
    fxd_const_image im;
    fxd_circle c;
    fxd_circle_opts o = fxd_circle_opts_default();
    int x, y;
    (void)state;
    assert_non_null(img);
    for (y = 0; y < 170; y++)
        for (x = 0; x < 200; x++)
            if ((x - 100) * (x - 100) + (y - 80) * (y - 80) <= 2520)
                img[y * 200 + x] = 200;
    memset(&im, 0, sizeof im);
    im.fmt = FXD_PIX_GRAY8;
    im.width = 200;
    im.height = 170;
    im.data[0] = img;
    im.stride[0] = 200;
    assert_int_equal(fxd_circle_detect_fast(&im, NULL, &c), FXD_OK);
    assert_true(c.cx == 100 && c.cy == 80 && c.radius == 50.5);
    assert_int_equal(c.sides, 15);
    assert_int_equal(c.points, 12);
    assert_int_equal(c.method, FXD_CIRCLE_FAST);
    assert_int_equal(c.width, 200);
    /* The threshold is strict: 200 is not above 200. */
    o.threshold = 200;
    assert_int_equal(fxd_circle_detect_fast(&im, &o, &c), FXD_E_MODEL);
    o.threshold = 199;
    assert_int_equal(fxd_circle_detect_fast(&im, &o, &c), FXD_OK);
    /* Rows 40..129 only: the top and the bottom are the frame's. cy is
     * then the mean of the six side pixels, rows 76..78 less 40. */
    im.data[0] = img + 40 * 200;
    im.height = 90;
    assert_int_equal(fxd_circle_detect_fast(&im, NULL, &c), FXD_OK);
    assert_true(c.cx == 100 && c.cy == 37 && c.radius == 50.5);
    assert_int_equal(c.sides, FXD_CIRCLE_LEFT | FXD_CIRCLE_RIGHT);
    free(img);
}

/* ---- The point fit -------------------------------------------------------------- */

static void test_fit_points(void **state)
{
    double xy[2 * 400];
    fxd_circle c;
    tu_rng g;
    unsigned i;
    (void)state;
    tu_rng_seed(&g, 3);
    /* 300 points on a circle, 100 outliers: exact. */
    for (i = 0; i < 400; i++) {
        double a = 2 * M_PI * tu_rng_unit(&g);
        if (i < 300) {
            xy[2 * i] = 12.3 + 77.7 * cos(a);
            xy[2 * i + 1] = -4.5 + 77.7 * sin(a);
        } else { /* anywhere but within 2 px of the circle */
            double r = 77.7 + (tu_rng_below(&g, 2) ? 1 : -1) * (2 + 60 * tu_rng_unit(&g));
            xy[2 * i] = 12.3 + r * cos(a);
            xy[2 * i + 1] = -4.5 + r * sin(a);
        }
    }
    assert_int_equal(fxd_circle_fit_points(xy, 400, 1.5, &c), FXD_OK);
    ASSERT_NEAR(c.cx, 12.3, 1e-9);
    ASSERT_NEAR(c.cy, -4.5, 1e-9);
    ASSERT_NEAR(c.radius, 77.7, 1e-9);
    assert_int_equal(c.inliers, 300);
    assert_int_equal(c.points, 400);
    assert_int_equal(c.sides, 15);
    assert_true(c.rms < 1e-9);
    /* Two 40-degree arcs, left and right, with 0.1 px noise. */
    for (i = 0; i < 200; i++) {
        double a = (i < 100 ? 0 : M_PI) + (tu_rng_unit(&g) - 0.5) * 80 * DEG;
        double r = 500 + 0.1 * gauss(&g);
        xy[2 * i] = 960.25 + r * cos(a);
        xy[2 * i + 1] = 540.75 + r * sin(a);
    }
    assert_int_equal(fxd_circle_fit_points(xy, 200, 1.5, &c), FXD_OK);
    ASSERT_NEAR(c.cx, 960.25, 0.05);
    ASSERT_NEAR(c.cy, 540.75, 0.2);
    ASSERT_NEAR(c.radius, 500, 0.05);
    assert_int_equal(c.sides, FXD_CIRCLE_LEFT | FXD_CIRCLE_RIGHT);
    /* Collinear points have no circle; too few points, a NaN, a bad band. */
    for (i = 0; i < 50; i++) {
        xy[2 * i] = i;
        xy[2 * i + 1] = 2.0 * i + 1;
    }
    assert_int_equal(fxd_circle_fit_points(xy, 50, 1.5, &c), FXD_E_MODEL);
    assert_int_equal(fxd_circle_fit_points(xy, 2, 1.5, &c), FXD_E_ARG);
    assert_int_equal(fxd_circle_fit_points(xy, 50, 0, &c), FXD_E_ARG);
    assert_int_equal(fxd_circle_fit_points(xy, 50, NAN, &c), FXD_E_ARG);
    assert_int_equal(fxd_circle_fit_points(NULL, 50, 1.5, &c), FXD_E_ARG);
    assert_int_equal(fxd_circle_fit_points(xy, 50, 1.5, NULL), FXD_E_ARG);
    xy[7] = NAN;
    assert_int_equal(fxd_circle_fit_points(xy, 50, 1.5, &c), FXD_E_ARG);
}

/* ---- The lens and the lens file of a detection ------------------------------------- */

static void test_lens_file(void **state)
{
    fxd_const_image im = frame_image(&big);
    fxd_circle c;
    fxd_lens L, L2, truth;
    fxd_lens_provenance prov, prov2;
    fxd_text_error err;
    char *text = NULL;
    size_t len = 0;
    int n;
    (void)state;
    assert_int_equal(fxd_circle_detect(&im, NULL, &c), FXD_OK);
    /* An equidistant 180-degree lens: f = 2 r / pi. */
    assert_int_equal(fxd_circle_to_lens(&c, FXD_PROJ_EQUIDISTANT, M_PI, &L), FXD_OK);
    ASSERT_NEAR(L.f, 2 * c.radius / M_PI, 1e-12);
    /* The lens the frame was rendered with: 200 degrees. */
    assert_int_equal(fxd_lens_init_circle(&truth, FXD_PROJ_EQUIDISTANT, 1920, 1920, big.cx,
                                          big.cy, big.r, 200 * DEG), FXD_OK);
    assert_int_equal(fxd_circle_to_lens(&c, FXD_PROJ_EQUIDISTANT, 200 * DEG, &L), FXD_OK);
    ASSERT_NEAR(L.f, truth.f, TARGET_PX / (100 * DEG));
    ASSERT_NEAR(L.cx, truth.cx, TARGET_PX);
    ASSERT_NEAR(L.cy, truth.cy, TARGET_PX);
    assert_int_equal(L.width, 1920);
    assert_int_equal(L.height, 1920);
    /* The lens file says how it was obtained. */
    memset(&prov, 0, sizeof prov);
    prov.source = FXD_LENS_DETECTED;
    n = fxd_circle_describe(&c, prov.text, sizeof prov.text);
    assert_true(n > 0 && (size_t)n < sizeof prov.text);
    assert_non_null(strstr(prov.text, "image circle, robust fit: centre "));
    assert_null(strchr(prov.text, '#'));
    assert_int_equal(fxd_lensfile_write(&L, &prov, &text, &len), FXD_OK);
    assert_non_null(strstr(text, "provenance: detected image circle, robust fit"));
    assert_int_equal(fxd_lensfile_parse(text, len, &L2, &prov2, &err), FXD_OK);
    assert_int_equal(prov2.source, FXD_LENS_DETECTED);
    assert_string_equal(prov2.text, prov.text);
    assert_true(L2.cx == L.cx && L2.cy == L.cy && L2.f == L.f && L2.fov == L.fov);
    printf("lens file of the clean 1920 frame:\n%s", text);
    free(text);
    /* The fast method's description; a NULL circle. */
    assert_int_equal(fxd_circle_detect_fast(&im, NULL, &c), FXD_OK);
    assert_true(fxd_circle_describe(&c, prov.text, sizeof prov.text) > 0);
    assert_non_null(strstr(prov.text, "fast scan"));
    assert_int_equal(fxd_circle_describe(NULL, prov.text, sizeof prov.text), -1);
    assert_string_equal(prov.text, "");
    /* Errors of the lens. */
    assert_int_equal(fxd_circle_to_lens(NULL, FXD_PROJ_EQUIDISTANT, M_PI, &L), FXD_E_ARG);
    assert_int_equal(fxd_circle_to_lens(&c, FXD_PROJ_EQUIDISTANT, M_PI, NULL), FXD_E_ARG);
    assert_int_equal(fxd_circle_to_lens(&c, FXD_PROJ_RECTILINEAR, M_PI, &L), FXD_E_MODEL);
    assert_int_equal(fxd_circle_to_lens(&c, FXD_PROJ_EQUIDISTANT, 0, &L), FXD_E_MODEL);
}

/* ---- Frames without a circle, and bad arguments -------------------------------------- */

static fxd_const_image gray_image(const uint8_t *p, uint32_t w, uint32_t h)
{
    fxd_const_image im;
    memset(&im, 0, sizeof im);
    im.fmt = FXD_PIX_GRAY8;
    im.width = w;
    im.height = h;
    im.data[0] = p;
    im.stride[0] = w;
    return im;
}

static void both_fail(const fxd_const_image *im, int robust_st, int fast_st, const char *what)
{
    fxd_circle c;
    int a = fxd_circle_detect(im, NULL, &c), b = fxd_circle_detect_fast(im, NULL, &c);
    if (a != robust_st || b != fast_st)
        print_error("%s: robust %d (want %d), fast %d (want %d)\n", what, a, robust_st, b,
                    fast_st);
    assert_int_equal(a, robust_st);
    assert_int_equal(b, fast_st);
}

static void test_no_circle(void **state)
{
    enum { W = 320, H = 240 };
    uint8_t *p = malloc(W * H);
    fxd_const_image im = gray_image(p, W, H);
    fxd_lens L;
    frame f;
    tu_rng g;
    unsigned i, x, y;
    (void)state;
    assert_non_null(p);
    memset(p, 0, W * H);
    both_fail(&im, FXD_E_MODEL, FXD_E_MODEL, "black");
    memset(p, 12, W * H); /* dark gray, at the fast threshold's dark side */
    both_fail(&im, FXD_E_MODEL, FXD_E_MODEL, "dark gray");
    memset(p, 200, W * H);
    both_fail(&im, FXD_E_MODEL, FXD_E_MODEL, "white");
    tu_rng_seed(&g, 9);
    for (i = 0; i < W * H; i++)
        p[i] = (uint8_t)tu_rng_u32(&g);
    both_fail(&im, FXD_E_MODEL, FXD_E_MODEL, "random bytes");
    /* A bright square on black: edges, but no circle. The fast method
     * cannot tell (it measures any bright blob), the robust one can. */
    memset(p, 0, W * H);
    for (y = 40; y < 200; y++)
        for (x = 80; x < 240; x++)
            p[y * W + x] = 180;
    both_fail(&im, FXD_E_MODEL, FXD_OK, "square");
    /* A horizontal gradient. */
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++)
            p[y * W + x] = (uint8_t)(x * 255 / (W - 1));
    both_fail(&im, FXD_E_MODEL, FXD_E_MODEL, "gradient");
    free(p);
    /* A perspective camera: the scene fills the frame. */
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_RECTILINEAR, 320, 240, 159.5, 119.5, 130,
                                   170 * DEG), FXD_OK);
    f.stride = 320 * 3;
    f.buf = malloc(f.stride * 240);
    assert_non_null(f.buf);
    assert_int_equal(fxd_scene_render_rgb(&L, 1, f.buf, f.stride), FXD_OK);
    f.rgb = f.buf;
    f.w = 320;
    f.h = 240;
    im = frame_image(&f);
    both_fail(&im, FXD_E_MODEL, FXD_E_MODEL, "perspective frame");
    free(f.buf);
}

static void test_arguments(void **state)
{
    uint8_t p[64 * 64];
    fxd_const_image im = gray_image(p, 64, 64);
    fxd_circle_opts o;
    fxd_circle c;
    (void)state;
    memset(p, 0, sizeof p);
    assert_int_equal(fxd_circle_detect(NULL, NULL, &c), FXD_E_ARG);
    assert_int_equal(fxd_circle_detect(&im, NULL, NULL), FXD_E_ARG);
    assert_int_equal(fxd_circle_detect_fast(NULL, NULL, &c), FXD_E_ARG);
    assert_int_equal(fxd_circle_detect_fast(&im, NULL, NULL), FXD_E_ARG);
    /* Too small a frame. */
    im.width = FXD_CIRCLE_MIN_DIM - 1;
    assert_int_equal(fxd_circle_detect(&im, NULL, &c), FXD_E_ARG);
    assert_int_equal(fxd_circle_detect_fast(&im, NULL, &c), FXD_E_ARG);
    im.width = 64;
    im.height = 4;
    assert_int_equal(fxd_circle_detect(&im, NULL, &c), FXD_E_ARG);
    im.height = 0;
    assert_int_equal(fxd_circle_detect_fast(&im, NULL, &c), FXD_E_ARG);
    im.height = 64;
    /* Formats, strides, pointers. */
    im.fmt = FXD_PIX_NONE;
    assert_int_equal(fxd_circle_detect(&im, NULL, &c), FXD_E_FORMAT);
    assert_int_equal(fxd_circle_detect_fast(&im, NULL, &c), FXD_E_FORMAT);
    im.fmt = FXD_PIX_RGB24; /* stride 64 < 3 x 64 */
    assert_int_equal(fxd_circle_detect(&im, NULL, &c), FXD_E_STRIDE);
    assert_int_equal(fxd_circle_detect_fast(&im, NULL, &c), FXD_E_STRIDE);
    im.fmt = FXD_PIX_GRAY8;
    im.data[0] = NULL;
    assert_int_equal(fxd_circle_detect(&im, NULL, &c), FXD_E_ARG);
    im.data[0] = p;
    /* Options. */
    o = fxd_circle_opts_default();
    assert_int_equal(o.threshold, 32);
    assert_int_equal(o.rays, 720);
    o.rays = 15;
    assert_int_equal(fxd_circle_detect(&im, &o, &c), FXD_E_ARG);
    o = fxd_circle_opts_default();
    o.passes = 0;
    assert_int_equal(fxd_circle_detect(&im, &o, &c), FXD_E_ARG);
    o = fxd_circle_opts_default();
    o.inlier_px = 0;
    assert_int_equal(fxd_circle_detect(&im, &o, &c), FXD_E_ARG);
    o = fxd_circle_opts_default();
    o.threshold = 255;
    assert_int_equal(fxd_circle_detect_fast(&im, &o, &c), FXD_E_ARG);
    /* A valid call on the black frame: no circle. */
    o = fxd_circle_opts_default();
    assert_int_equal(fxd_circle_detect(&im, &o, &c), FXD_E_MODEL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table_1920),
        cmocka_unit_test(test_formats),
        cmocka_unit_test(test_sweep),
        cmocka_unit_test(test_touching),
        cmocka_unit_test(test_centre_outside),
        cmocka_unit_test(test_fast_exact),
        cmocka_unit_test(test_fit_points),
        cmocka_unit_test(test_lens_file),
        cmocka_unit_test(test_no_circle),
        cmocka_unit_test(test_arguments),
    };
    return cmocka_run_group_tests_name("circle", tests, group_setup, group_teardown);
}
