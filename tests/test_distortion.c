/*
 * test_distortion.c - distortion models (src/model/distortion.c) and their
 * use in fxd_lens: the formulas of docs/lens.md, forward o inverse on each
 * model's domain, folds, lenses wider than 180 degrees, aspect and skew.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

#include "common/check.h"

/* Field by field: the struct has padding. */
static void assert_lens_equal(const fxd_lens *a, const fxd_lens *b)
{
    unsigned i;
    assert_int_equal(a->proj, b->proj);
    assert_true(a->cx == b->cx && a->cy == b->cy && a->f == b->f && a->fov == b->fov);
    assert_int_equal(a->width, b->width);
    assert_int_equal(a->height, b->height);
    assert_true(a->fy == b->fy && a->skew == b->skew);
    assert_int_equal(a->dist.model, b->dist.model);
    assert_int_equal(a->dist.n, b->dist.n);
    for (i = 0; i < FXD_DIST_MAX_COEFFS; i++)
        assert_true(a->dist.c[i] == b->dist.c[i]);
}

static fxd_distortion mkdist(fxd_distortion_model m, const double *c, unsigned n)
{
    fxd_distortion d;
    assert_int_equal(fxd_distortion_init(&d, m, c, n), FXD_OK);
    return d;
}

/* A typical cv::fisheye calibration (monotonic to well past 100 degrees). */
static const double kb_c[4] = { 0.0254, -0.0067, 0.0011, -0.00012 };
/* A pinhole lens: barrel distortion with tangential and rational terms. */
static const double cv5_c[5] = { -0.28, 0.09, 0.0011, -0.0007, -0.012 };
static const double cv14_c[14] = { -0.21, 0.05, 0.0009, -0.0006, -0.004, 0.02, -0.003, 0.0005,
                                   0.0012, -0.0004, -0.0009, 0.0003, 0.011, -0.008 };
static const double li_c[5] = { 0.031, -0.0042, 0.0003, 0.0012, -0.0009 };
/* li-li-tangent: the calibration suites' strong FDDLT correction with a
 * principal point off the centre and K / f not the identity; a mild one
 * with the principal point only */
static const double lt10_c[10] = { 0.2, -0.02, 0, 4e-3, -2e-3, 0.04, -0.02, 1.003, 0.997, 0.002 };
static const double lt7_c[7] = { 0.031, -0.0042, 0.0003, 0.0012, -0.0009, 0.05, -0.03 };

/* ---- Names, init ---------------------------------------------------------- */

static void test_names_init(void **state)
{
    fxd_distortion d;
    double c[14] = { 0 }, nanc[4] = { 0, NAN, 0, 0 };
    unsigned n;
    (void)state;
    assert_string_equal(fxd_distortion_name(FXD_DIST_KANNALA_BRANDT), "kannala-brandt");
    assert_string_equal(fxd_distortion_name(FXD_DIST_OPENCV), "opencv");
    assert_string_equal(fxd_distortion_name(FXD_DIST_LI_LI), "li-li");
    assert_string_equal(fxd_distortion_name(FXD_DIST_NONE), "none");
    assert_string_equal(fxd_distortion_name((fxd_distortion_model)9), "?");
    assert_int_equal(fxd_distortion_from_name("li-li"), FXD_DIST_LI_LI);
    assert_int_equal(fxd_distortion_from_name("fisheye"), -1);
    assert_int_equal(fxd_distortion_from_name(NULL), -1);
    for (n = 0; n <= 14; n++) {
        int cv_ok = n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
        assert_int_equal(fxd_distortion_init(&d, FXD_DIST_OPENCV, c, n), cv_ok ? FXD_OK : FXD_E_MODEL);
        assert_int_equal(fxd_distortion_init(&d, FXD_DIST_KANNALA_BRANDT, c, n), n == 4 ? FXD_OK : FXD_E_MODEL);
        assert_int_equal(fxd_distortion_init(&d, FXD_DIST_LI_LI, c, n), n == 5 ? FXD_OK : FXD_E_MODEL);
        assert_int_equal(fxd_distortion_init(&d, FXD_DIST_NONE, c, n), n == 0 ? FXD_OK : FXD_E_MODEL);
        c[7] = c[8] = 1; /* ax, az of li-li-tangent */
        assert_int_equal(fxd_distortion_init(&d, FXD_DIST_LI_LI_TANGENT, c, n),
                         n == 5 || n == 7 || n == 10 ? FXD_OK : FXD_E_MODEL);
        c[7] = c[8] = 0;
    }
    assert_string_equal(fxd_distortion_name(FXD_DIST_LI_LI_TANGENT), "li-li-tangent");
    assert_int_equal(fxd_distortion_from_name("li-li-tangent"), FXD_DIST_LI_LI_TANGENT);
    /* li-li-tangent: ax and az must be positive, every coefficient finite */
    {
        double t[10];
        memcpy(t, lt10_c, sizeof t);
        t[7] = 0;
        assert_int_equal(fxd_distortion_init(&d, FXD_DIST_LI_LI_TANGENT, t, 10), FXD_E_MODEL);
        t[7] = 1;
        t[8] = -1;
        assert_int_equal(fxd_distortion_init(&d, FXD_DIST_LI_LI_TANGENT, t, 10), FXD_E_MODEL);
        t[8] = 1;
        t[5] = NAN;
        assert_int_equal(fxd_distortion_init(&d, FXD_DIST_LI_LI_TANGENT, t, 10), FXD_E_MODEL);
        t[5] = INFINITY;
        assert_int_equal(fxd_distortion_init(&d, FXD_DIST_LI_LI_TANGENT, t, 7), FXD_E_MODEL);
        /* a hand-built struct with ax <= 0 is refused by the check too */
        d = mkdist(FXD_DIST_LI_LI_TANGENT, lt10_c, 10);
        d.c[7] = -1.003;
        assert_int_equal(fxd_distortion_check(&d, FXD_PROJ_ORTHOGRAPHIC, 0.5, NULL), FXD_E_MODEL);
        d.c[7] = 1.003;
        d.n = 7; /* ax az as past n */
        assert_int_equal(fxd_distortion_check(&d, FXD_PROJ_ORTHOGRAPHIC, 0.5, NULL), FXD_E_MODEL);
    }
    assert_int_equal(fxd_distortion_init(&d, FXD_DIST_KANNALA_BRANDT, nanc, 4), FXD_E_MODEL);
    nanc[1] = INFINITY;
    assert_int_equal(fxd_distortion_init(&d, FXD_DIST_KANNALA_BRANDT, nanc, 4), FXD_E_MODEL);
    assert_int_equal(fxd_distortion_init(&d, (fxd_distortion_model)7, c, 4), FXD_E_MODEL);
    assert_int_equal(fxd_distortion_init(NULL, FXD_DIST_KANNALA_BRANDT, c, 4), FXD_E_ARG);
    assert_int_equal(fxd_distortion_init(&d, FXD_DIST_KANNALA_BRANDT, NULL, 4), FXD_E_ARG);
    assert_int_equal(fxd_distortion_init(&d, FXD_DIST_NONE, NULL, 0), FXD_OK);
    /* coefficients past n must stay zero in a hand-built struct */
    d = mkdist(FXD_DIST_OPENCV, cv5_c, 5);
    d.c[7] = 0.1;
    assert_int_equal(fxd_distortion_check(&d, FXD_PROJ_RECTILINEAR, 0.5, NULL), FXD_E_MODEL);
}

/* ---- Formulas ---------------------------------------------------------------- */

/* Kannala-Brandt on equidistant is cv::fisheye: theta_d = theta (1 + k1 t^2 ...). */
static void test_kb_formula(void **state)
{
    fxd_lens L;
    fxd_distortion d = mkdist(FXD_DIST_KANNALA_BRANDT, kb_c, 4);
    double fx = 402.5, fy = 398.25, cx = 641.3, cy = 479.8, alpha = 0.0021;
    unsigned i;
    (void)state;
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_EQUIDISTANT, 1280, 960, fx, fy, cx, cy, alpha, 190 * DEG), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK);
    for (i = 0; i < 200; i++) {
        double X = sin(i * 0.37) * 3, Y = cos(i * 0.23) * 2, Z = 1.5 - (i % 7) * 0.3; /* some behind */
        double ray[3] = { X, Y, Z }, sx, sy, rho = hypot(X, Y), th = atan2(rho, Z);
        double th2 = th * th, thd, xs, ys;
        if (th > 95 * DEG)
            continue;
        thd = th * (1 + kb_c[0] * th2 + kb_c[1] * th2 * th2 + kb_c[2] * pow(th2, 3) + kb_c[3] * pow(th2, 4));
        xs = thd * X / rho;
        ys = thd * Y / rho;
        assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 1);
        ASSERT_NEAR(sx, fx * (xs + alpha * ys) + cx, 1e-9);
        ASSERT_NEAR(sy, fy * ys + cy, 1e-9);
    }
}

/* The OpenCV pinhole model: x'' = x kr + 2 p1 x y + p2 (r^2 + 2 x^2) + s1 r^2 + s2 r^4 ...,
 * then the tilt, as in cv::projectPoints. */
static void ref_cv(const double *c, double x, double y, double *u, double *v)
{
    double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    double kr = (1 + c[0] * r2 + c[1] * r4 + c[4] * r6) / (1 + c[5] * r2 + c[6] * r4 + c[7] * r6);
    double xd = x * kr + 2 * c[2] * x * y + c[3] * (r2 + 2 * x * x) + c[8] * r2 + c[9] * r4;
    double yd = y * kr + c[2] * (r2 + 2 * y * y) + 2 * c[3] * x * y + c[10] * r2 + c[11] * r4;
    /* tilt: R = Ry(tauY) Rx(tauX); T = [R22 0 -R02; 0 R22 -R12; 0 0 1] R */
    double a = c[12], b = c[13];
    double R[3][3] = { { cos(b), sin(b) * sin(a), -sin(b) * cos(a) },
                       { 0, cos(a), sin(a) },
                       { sin(b), -cos(b) * sin(a), cos(b) * cos(a) } };
    double P[3][3] = { { R[2][2], 0, -R[0][2] }, { 0, R[2][2], -R[1][2] }, { 0, 0, 1 } };
    double T[3][3], w, q[3];
    int i, j, k;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            for (T[i][j] = 0, k = 0; k < 3; k++)
                T[i][j] += P[i][k] * R[k][j];
    for (i = 0; i < 3; i++)
        q[i] = T[i][0] * xd + T[i][1] * yd + T[i][2];
    w = q[2];
    *u = q[0] / w;
    *v = q[1] / w;
}

static void test_opencv_formula(void **state)
{
    static const unsigned lens_n[5] = { 4, 5, 8, 12, 14 };
    unsigned k, i;
    (void)state;
    for (k = 0; k < 5; k++) {
        double c[14] = { 0 };
        fxd_distortion d;
        fxd_lens L;
        memcpy(c, cv14_c, lens_n[k] * sizeof c[0]);
        d = mkdist(FXD_DIST_OPENCV, c, lens_n[k]);
        assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_RECTILINEAR, 1280, 720, 905.1, 903.7, 640.2, 359.1, 0, 100 * DEG), FXD_OK);
        assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK);
        for (i = 0; i < 300; i++) {
            double x = -0.9 + 1.8 * (i % 17) / 16, y = -0.6 + 1.2 * (i / 17) / 17.0, u, v, sx, sy;
            double ray[3];
            ray[0] = x * 2.5;
            ray[1] = y * 2.5;
            ray[2] = 2.5;
            if (atan(hypot(x, y)) > 50 * DEG)
                continue;
            ref_cv(c, x, y, &u, &v);
            assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 1);
            ASSERT_NEAR(sx, 905.1 * u + 640.2, 1e-9);
            ASSERT_NEAR(sy, 903.7 * v + 359.1, 1e-9);
        }
    }
}

/* Li & Li: the correction d -> d + delta(d), with p1 on r^2 + 2x^2 (not OpenCV's 2xy). */
static void test_lili_formula(void **state)
{
    fxd_distortion d = mkdist(FXD_DIST_LI_LI, li_c, 5), cv;
    double cvc[5];
    unsigned i;
    (void)state;
    for (i = 0; i < 100; i++) {
        double x = 0.013 * (double)i - 0.6, z = 0.4 - 0.009 * (double)i, r2 = x * x + z * z;
        double K = li_c[0] * r2 + li_c[1] * r2 * r2 + li_c[2] * r2 * r2 * r2;
        double dx = x * K + li_c[3] * (r2 + 2 * x * x) + 2 * li_c[4] * x * z;
        double dz = z * K + li_c[4] * (r2 + 2 * z * z) + 2 * li_c[3] * x * z;
        double ux = x + dx, uz = z + dz, ru = hypot(ux, uz), th, ca, sa, xd, yd;
        assert_int_equal(fxd_distortion_inverse(&d, FXD_PROJ_EQUIDISTANT, 100 * DEG, x, z, &th, &ca, &sa), FXD_OK);
        ASSERT_NEAR(th, ru, 1e-12); /* equidistant: theta = r */
        ASSERT_NEAR(ca, ux / ru, 1e-12);
        ASSERT_NEAR(sa, uz / ru, 1e-12);
        assert_int_equal(fxd_distortion_forward(&d, FXD_PROJ_EQUIDISTANT, 100 * DEG, th, ca, sa, &xd, &yd), FXD_OK);
        ASSERT_NEAR(xd, x, 1e-13);
        ASSERT_NEAR(yd, z, 1e-13);
    }
    /* The same numbers under OpenCV's name are a different lens: neither is
     * converted into the other. */
    cvc[0] = li_c[0];
    cvc[1] = li_c[1];
    cvc[2] = li_c[3];
    cvc[3] = li_c[4];
    cvc[4] = li_c[2];
    cv = mkdist(FXD_DIST_OPENCV, cvc, 5);
    {
        double xa, ya, xb, yb;
        assert_int_equal(fxd_distortion_forward(&d, FXD_PROJ_RECTILINEAR, 40 * DEG, 30 * DEG, 0.6, 0.8, &xa, &ya), FXD_OK);
        assert_int_equal(fxd_distortion_forward(&cv, FXD_PROJ_RECTILINEAR, 40 * DEG, 30 * DEG, 0.6, 0.8, &xb, &yb), FXD_OK);
        assert_true(fabs(xa - xb) > 1e-3 || fabs(ya - yb) > 1e-3);
    }
}

/* li-li-tangent by the formula of docs/lens.md, orthographic: distorted d
 * -> t = d / sqrt(1 - |d|^2), u = t - (x0, z0), c = u + delta(u),
 * tau = A^-1 c, theta = atan |tau|. */
static void test_lili_tangent_formula(void **state)
{
    const double *c = lt10_c;
    fxd_distortion d = mkdist(FXD_DIST_LI_LI_TANGENT, c, 10), d5;
    unsigned i;
    (void)state;
    for (i = 0; i < 100; i++) {
        double x = 0.011 * (double)i - 0.55, z = 0.45 - 0.0085 * (double)i;
        double h = sqrt(1 - x * x - z * z), tx = x / h, tz = z / h;
        double u = tx - c[5], w = tz - c[6], r2 = u * u + w * w;
        double K = c[0] * r2 + c[1] * r2 * r2 + c[2] * r2 * r2 * r2;
        double cu = u + u * K + c[3] * (r2 + 2 * u * u) + 2 * c[4] * u * w;
        double cw = w + w * K + c[4] * (r2 + 2 * w * w) + 2 * c[3] * u * w;
        double tauz = cw / c[8], taux = (cu - c[9] * tauz) / c[7], rt = hypot(taux, tauz);
        double th, ca, sa, xd, yd;
        assert_int_equal(fxd_distortion_inverse(&d, FXD_PROJ_ORTHOGRAPHIC, 60 * DEG, x, z, &th, &ca, &sa),
                         FXD_OK);
        ASSERT_NEAR(th, atan(rt), 1e-12);
        ASSERT_NEAR(ca, taux / rt, 1e-12);
        ASSERT_NEAR(sa, tauz / rt, 1e-12);
        assert_int_equal(fxd_distortion_forward(&d, FXD_PROJ_ORTHOGRAPHIC, 60 * DEG, th, ca, sa, &xd, &yd),
                         FXD_OK);
        ASSERT_NEAR(xd, x, 1e-13);
        ASSERT_NEAR(yd, z, 1e-13);
    }
    /* the lens axis lands on the photo point of (x0, z0) */
    {
        double xd, yd, q = sqrt(1 + c[5] * c[5] + c[6] * c[6]);
        assert_int_equal(fxd_distortion_forward(&d, FXD_PROJ_ORTHOGRAPHIC, 60 * DEG, 0, 1, 0, &xd, &yd), FXD_OK);
        ASSERT_NEAR(xd, c[5] / q, 1e-15);
        ASSERT_NEAR(yd, c[6] / q, 1e-15);
    }
    /* on a rectilinear lens with 5 coefficients it is li-li itself */
    d5 = mkdist(FXD_DIST_LI_LI_TANGENT, li_c, 5);
    d = mkdist(FXD_DIST_LI_LI, li_c, 5);
    for (i = 0; i < 20; i++) {
        double xa, ya, xb, yb, th = 2.0 * DEG * i;
        assert_int_equal(fxd_distortion_forward(&d5, FXD_PROJ_RECTILINEAR, 40 * DEG, th, 0.6, -0.8, &xa, &ya), FXD_OK);
        assert_int_equal(fxd_distortion_forward(&d, FXD_PROJ_RECTILINEAR, 40 * DEG, th, 0.6, -0.8, &xb, &yb), FXD_OK);
        ASSERT_NEAR(xa, xb, 1e-15);
        ASSERT_NEAR(ya, yb, 1e-15);
    }
    /* no tangent point at or beyond 90 degrees; no field that reaches it */
    {
        double th, ca, sa, xd, yd;
        d = mkdist(FXD_DIST_LI_LI_TANGENT, lt10_c, 10);
        assert_int_equal(fxd_distortion_inverse(&d, FXD_PROJ_ORTHOGRAPHIC, 60 * DEG, 0.8, 0.6, &th, &ca, &sa),
                         FXD_E_MODEL);
        assert_int_equal(fxd_distortion_inverse(&d, FXD_PROJ_ORTHOGRAPHIC, 60 * DEG, 0.9, 0.1, &th, &ca, &sa),
                         FXD_E_MODEL); /* beyond the field */
        assert_int_equal(fxd_distortion_forward(&d, FXD_PROJ_ORTHOGRAPHIC, 90 * DEG, 0.1, 1, 0, &xd, &yd),
                         FXD_E_MODEL);
        assert_int_equal(fxd_distortion_inverse(&d, FXD_PROJ_EQUIDISTANT, 100 * DEG, 0.1, 0, &th, &ca, &sa),
                         FXD_E_MODEL);
    }
}

/* ---- forward o inverse ---------------------------------------------------- */

typedef struct rt_case {
    const char *name;
    fxd_projection proj;
    fxd_distortion_model model;
    const double *c;
    unsigned n;
    double fov;
    double skew;
} rt_case;

static const rt_case rt_cases[] = {
    { "kb equidistant 200", FXD_PROJ_EQUIDISTANT, FXD_DIST_KANNALA_BRANDT, kb_c, 4, 200 * DEG, 0.0015 },
    { "kb equisolid 180", FXD_PROJ_EQUISOLID, FXD_DIST_KANNALA_BRANDT, kb_c, 4, 180 * DEG, 0 },
    { "kb stereographic 170", FXD_PROJ_STEREOGRAPHIC, FXD_DIST_KANNALA_BRANDT, kb_c, 4, 170 * DEG, 0 },
    { "kb rectilinear 120", FXD_PROJ_RECTILINEAR, FXD_DIST_KANNALA_BRANDT, kb_c, 4, 120 * DEG, 0 },
    { "opencv5 rectilinear 100", FXD_PROJ_RECTILINEAR, FXD_DIST_OPENCV, cv5_c, 5, 100 * DEG, 0 },
    { "opencv14 rectilinear 90", FXD_PROJ_RECTILINEAR, FXD_DIST_OPENCV, cv14_c, 14, 90 * DEG, 0 },
    { "opencv14 equidistant 120", FXD_PROJ_EQUIDISTANT, FXD_DIST_OPENCV, cv14_c, 14, 120 * DEG, 0 },
    { "li-li equidistant 200", FXD_PROJ_EQUIDISTANT, FXD_DIST_LI_LI, li_c, 5, 200 * DEG, 0 },
    { "li-li rectilinear 110", FXD_PROJ_RECTILINEAR, FXD_DIST_LI_LI, li_c, 5, 110 * DEG, 0 },
    { "li-li-tangent ortho 120", FXD_PROJ_ORTHOGRAPHIC, FXD_DIST_LI_LI_TANGENT, lt10_c, 10, 120 * DEG, 0 },
    { "li-li-tangent ortho 5 140", FXD_PROJ_ORTHOGRAPHIC, FXD_DIST_LI_LI_TANGENT, li_c, 5, 140 * DEG, 0.002 },
    { "li-li-tangent equisolid 150", FXD_PROJ_EQUISOLID, FXD_DIST_LI_LI_TANGENT, lt7_c, 7, 150 * DEG, 0 },
    { "li-li-tangent rectilinear 100", FXD_PROJ_RECTILINEAR, FXD_DIST_LI_LI_TANGENT, lt10_c, 10, 100 * DEG, 0 },
    { "none aspect", FXD_PROJ_EQUISOLID, FXD_DIST_NONE, NULL, 0, 190 * DEG, 0.01 },
};

static void test_roundtrip(void **state)
{
    unsigned k;
    (void)state;
    for (k = 0; k < sizeof rt_cases / sizeof rt_cases[0]; k++) {
        const rt_case *tc = &rt_cases[k];
        fxd_distortion d = mkdist(tc->model, tc->c, tc->n);
        fxd_lens L;
        double worst_px = 0, worst_ray = 0, edge = 0;
        unsigned a, b, n = 60, ninside = 0;
        assert_int_equal(fxd_lens_init_intrinsics(&L, tc->proj, 1600, 1200, 410.0, 402.5, 799.3, 600.6, tc->skew, tc->fov), FXD_OK);
        assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK);
        /* rays on an (azimuth, angle) grid up to the field edge */
        for (b = 0; b <= n; b++) {
            for (a = 0; a < n; a++) {
                double th = (tc->fov / 2) * b / n, ph = 2 * M_PI * a / n + 0.1;
                double ray[3] = { sin(th) * cos(ph), sin(th) * sin(ph), cos(th) }, r2[3], sx, sy, sx2, sy2, e;
                assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 1);
                assert_true(isfinite(sx) && isfinite(sy));
                if (b == n)
                    edge = fmax(edge, hypot(sx - L.cx, sy - L.cy));
                assert_int_equal(fxd_lens_unproject(&L, sx, sy, r2), 1);
                e = fmax(fabs(r2[0] - ray[0]), fmax(fabs(r2[1] - ray[1]), fabs(r2[2] - ray[2])));
                worst_ray = fmax(worst_ray, e);
                /* forward o inverse at the image point */
                assert_int_equal(fxd_lens_project(&L, r2, &sx2, &sy2), 1);
                worst_px = fmax(worst_px, hypot(sx2 - sx, sy2 - sy));
            }
        }
        /* image points on a grid: inverse then forward */
        for (b = 0; b <= n; b++) {
            for (a = 0; a <= n; a++) {
                double x = L.cx + (2.0 * a / n - 1) * edge * 1.1, y = L.cy + (2.0 * b / n - 1) * edge * 1.1;
                double ray[3], sx, sy;
                if (!fxd_lens_unproject(&L, x, y, ray))
                    continue;
                ninside++;
                assert_true(fabs(ray[0] * ray[0] + ray[1] * ray[1] + ray[2] * ray[2] - 1) < 1e-12);
                assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 1);
                worst_px = fmax(worst_px, hypot(sx - x, sy - y));
            }
        }
        print_message("  %-26s forward o inverse: %.2e px, ray %.2e, %u image points\n", tc->name,
                      worst_px, worst_ray, ninside);
        assert_true(ninside > 1000);
        assert_true(worst_px <= 1e-9);
        assert_true(worst_ray <= 1e-9);
    }
}

/* The normalised-plane API directly, KB at the fold's doorstep. */
static void test_inverse_near_fold(void **state)
{
    /* theta_d = theta - 0.3 theta^3: slope 1 - 0.9 theta^2, zero at 1.0541 rad */
    static const double c[4] = { -0.3, 0, 0, 0 };
    fxd_distortion d = mkdist(FXD_DIST_KANNALA_BRANDT, c, 4);
    double tf = 1 / sqrt(0.9), tmax = tf - 1e-4, th, ca, sa, xd, yd;
    unsigned i;
    (void)state;
    assert_int_equal(fxd_distortion_check(&d, FXD_PROJ_EQUIDISTANT, tmax, NULL), FXD_OK);
    for (i = 0; i <= 1000; i++) {
        double t = tmax * i / 1000;
        assert_int_equal(fxd_distortion_forward(&d, FXD_PROJ_EQUIDISTANT, tmax, t, 0.8, -0.6, &xd, &yd), FXD_OK);
        assert_int_equal(fxd_distortion_inverse(&d, FXD_PROJ_EQUIDISTANT, tmax, xd, yd, &th, &ca, &sa), FXD_OK);
        /* the slope is tiny at the edge, so theta is ill-conditioned there;
         * the image point is not */
        assert_int_equal(fxd_distortion_forward(&d, FXD_PROJ_EQUIDISTANT, tmax, th, ca, sa, &ca, &sa), FXD_OK);
        ASSERT_NEAR(ca, xd, 1e-14);
        ASSERT_NEAR(sa, yd, 1e-14);
    }
    /* past the edge radius: no ray */
    assert_int_equal(fxd_distortion_forward(&d, FXD_PROJ_EQUIDISTANT, tmax, tmax, 1, 0, &xd, &yd), FXD_OK);
    assert_int_equal(fxd_distortion_inverse(&d, FXD_PROJ_EQUIDISTANT, tmax, xd * 1.0001, 0, &th, &ca, &sa), FXD_E_MODEL);
    assert_int_equal(fxd_distortion_inverse(&d, FXD_PROJ_EQUIDISTANT, tmax, NAN, 0, &th, &ca, &sa), FXD_E_MODEL);
    assert_int_equal(fxd_distortion_inverse(&d, FXD_PROJ_EQUIDISTANT, tmax, 0, 0, &th, &ca, &sa), FXD_OK);
    ASSERT_NEAR(th, 0, 0);
    ASSERT_NEAR(ca, 1, 0);
    assert_int_equal(fxd_distortion_inverse(&d, FXD_PROJ_EQUIDISTANT, tmax, 0, 0, NULL, &ca, &sa), FXD_E_ARG);
    assert_int_equal(fxd_distortion_forward(&d, FXD_PROJ_EQUIDISTANT, tmax, tmax + 1e-6, 1, 0, &xd, &yd), FXD_E_MODEL);
    assert_int_equal(fxd_distortion_forward(&d, FXD_PROJ_EQUIDISTANT, tmax, -1e-6, 1, 0, &xd, &yd), FXD_E_MODEL);
    assert_int_equal(fxd_distortion_forward(&d, FXD_PROJ_EQUIDISTANT, 4, 0.1, 1, 0, &xd, &yd), FXD_E_MODEL);
    assert_int_equal(fxd_distortion_forward(NULL, FXD_PROJ_EQUIDISTANT, 1, 0.1, 1, 0, &xd, &yd), FXD_E_ARG);
}

/* ---- Folds ---------------------------------------------------------------------- */

static void test_folds(void **state)
{
    static const double kb[4] = { -0.3, 0, 0, 0 };
    static const double cvk[5] = { -0.5, 0, 0, 0, 0 };
    static const double lik[5] = { -0.2, 0, 0, 0, 0 };
    static const double cvden[8] = { 0, 0, 0, 0, 0, -1.0, 0, 0 }; /* 1 - r^2 = 0 at r = 1 */
    static const double cvtan[5] = { 0, 0, 0.4, 0, 0 };
    fxd_distortion d;
    fxd_lens L, L0;
    double fold = 0;
    (void)state;
    /* KB: slope 1 - 0.9 t^2 vanishes at t = 1/sqrt(0.9) = 60.4 degrees */
    d = mkdist(FXD_DIST_KANNALA_BRANDT, kb, 4);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5, 300, 180 * DEG), FXD_OK);
    L0 = L;
    assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_E_MODEL);
    ASSERT_NEAR(fold, 1 / sqrt(0.9), 1e-9);
    assert_lens_equal(&L, &L0); /* unchanged */
    print_message("  KB k1 = -0.3 folds at %.6f deg\n", fold / DEG);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5, 300, 120 * DEG), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_OK);
    ASSERT_NEAR(fold, -1, 0);
    ASSERT_NEAR(fxd_lens_max_fov(&L), 2 * (1 / sqrt(0.9)), 2e-3 * 2);
    assert_true(fxd_lens_max_fov(&L) < 2 / sqrt(0.9));
    /* OpenCV on rectilinear: rho = r (1 - r^2/2), slope 0 at r = sqrt(2/3) */
    d = mkdist(FXD_DIST_OPENCV, cvk, 5);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_RECTILINEAR, 1000, 1000, 499.5, 499.5, 300, 100 * DEG), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_E_MODEL);
    ASSERT_NEAR(fold, atan(sqrt(2.0 / 3)), 1e-9);
    /* a rational denominator that reaches zero at r = 1 (45 degrees) */
    d = mkdist(FXD_DIST_OPENCV, cvden, 8);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_E_MODEL);
    assert_true(fold > 0 && fold <= 45 * DEG + 1e-9);
    /* tangential terms whose Jacobian turns negative */
    d = mkdist(FXD_DIST_OPENCV, cvtan, 5);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_E_MODEL);
    assert_true(fold > 0 && fold <= 50 * DEG);
    print_message("  OpenCV p1 = 0.4 folds by %.3f deg\n", fold / DEG);
    /* Li-Li: rho = r (1 - 0.2 r^2) peaks at r = 1.29, rho = 0.861: a field
     * beyond 0.861 rad cannot be reached */
    d = mkdist(FXD_DIST_LI_LI, lik, 5);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5, 300, 120 * DEG), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_E_MODEL);
    ASSERT_NEAR(fold, sqrt(1 / 0.6) * (1 - 0.2 / 0.6), 1e-6);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5, 300, 80 * DEG), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_OK);
    /* li-li-tangent, the same polynomial on the tangent plane: the
     * corrected radius peaks at 0.861, so tan(theta) cannot pass it:
     * theta = atan(0.861); with A = 2 I (ax = az = 2) atan(0.861 / 2) */
    {
        double lt[10] = { -0.2, 0, 0, 0, 0, 0.01, -0.02, 1, 1, 0 }, rho = sqrt(1 / 0.6) * (1 - 0.2 / 0.6);
        fxd_lens L2;
        d = mkdist(FXD_DIST_LI_LI_TANGENT, lt, 10);
        assert_int_equal(fxd_lens_init(&L, FXD_PROJ_ORTHOGRAPHIC, 1000, 1000, 499.5, 499.5, 300, 100 * DEG), FXD_OK);
        L0 = L;
        assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_E_MODEL);
        ASSERT_NEAR(fold, atan(rho), 1e-6);
        assert_lens_equal(&L, &L0);
        print_message("  li-li-tangent k1 = -0.2 folds at %.6f deg\n", fold / DEG);
        L2 = L;
        L2.dist = d;
        assert_true(fxd_lens_max_fov(&L2) <= 2 * atan(rho) && fxd_lens_max_fov(&L2) > 2 * atan(rho) * 0.94);
        assert_int_equal(fxd_lens_init(&L, FXD_PROJ_ORTHOGRAPHIC, 1000, 1000, 499.5, 499.5, 300, 70 * DEG), FXD_OK);
        assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_OK);
        lt[7] = lt[8] = 2;
        d = mkdist(FXD_DIST_LI_LI_TANGENT, lt, 10);
        assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_E_MODEL);
        ASSERT_NEAR(fold, atan(rho / 2), 1e-6);
        /* tangential terms whose Jacobian turns negative */
        lt[7] = lt[8] = 1;
        lt[0] = 0;
        lt[3] = 0.4;
        d = mkdist(FXD_DIST_LI_LI_TANGENT, lt, 10);
        assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_E_MODEL);
        assert_true(fold > 0 && fold <= 35 * DEG);
        print_message("  li-li-tangent p1 = 0.4 folds by %.3f deg\n", fold / DEG);
        /* the tangent plane ends at 90 degrees: a 200-degree lens cannot have it */
        d = mkdist(FXD_DIST_LI_LI_TANGENT, li_c, 5);
        assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5, 300, 200 * DEG), FXD_OK);
        assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_E_MODEL);
        ASSERT_NEAR(fold, 90 * DEG, 1e-15);
        L2 = L;
        L2.dist = d;
        assert_true(fxd_lens_max_fov(&L2) < M_PI && fxd_lens_max_fov(&L2) > 179 * DEG);
        assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5, 300, 80 * DEG), FXD_OK);
    }
    d = mkdist(FXD_DIST_LI_LI, lik, 5);
    /* bad arguments */
    assert_int_equal(fxd_lens_set_distortion(NULL, &d, &fold), FXD_E_ARG);
    d.n = 3;
    assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_E_MODEL);
    ASSERT_NEAR(fold, -1, 0);
    d.n = 5;
    d.c[1] = NAN;
    assert_int_equal(fxd_lens_set_distortion(&L, &d, &fold), FXD_E_MODEL);
    assert_int_equal(fxd_distortion_check(&d, FXD_PROJ_EQUIDISTANT, 1.0, &fold), FXD_E_MODEL);
    assert_int_equal(fxd_distortion_check(NULL, FXD_PROJ_EQUIDISTANT, 1.0, &fold), FXD_E_ARG);
    d = mkdist(FXD_DIST_LI_LI, li_c, 5);
    assert_int_equal(fxd_distortion_check(&d, FXD_PROJ_ORTHOGRAPHIC, M_PI / 2 + 1e-6, &fold), FXD_E_MODEL);
    assert_int_equal(fxd_distortion_check(&d, (fxd_projection)8, 1.0, &fold), FXD_E_MODEL);
    /* NULL removes the distortion */
    assert_int_equal(fxd_lens_set_distortion(&L, NULL, &fold), FXD_OK);
    assert_int_equal(L.dist.model, FXD_DIST_NONE);
}

/* ---- Lenses wider than 180 degrees ------------------------------------------ */

static void test_wide_200(void **state)
{
    const fxd_projection projs[3] = { FXD_PROJ_EQUIDISTANT, FXD_PROJ_EQUISOLID, FXD_PROJ_EQUIDISTANT };
    unsigned k, a, b;
    (void)state;
    for (k = 0; k < 3; k++) {
        fxd_lens L;
        assert_int_equal(fxd_lens_init_circle(&L, projs[k], 1000, 1000, 499.5, 499.5, 500, 200 * DEG), FXD_OK);
        if (k == 2) {
            fxd_distortion d = mkdist(FXD_DIST_KANNALA_BRANDT, kb_c, 4);
            assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK);
        }
        for (a = 0; a < 36; a++) {
            double ph = 2 * M_PI * a / 36, prev = -1;
            for (b = 0; b <= 400; b++) {
                double th = 100 * DEG * b / 400;
                double ray[3] = { sin(th) * cos(ph), sin(th) * sin(ph), cos(th) }, sx, sy, r, back[3];
                assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 1);
                assert_true(isfinite(sx) && isfinite(sy));
                r = hypot(sx - L.cx, sy - L.cy);
                /* radius grows with theta: nothing wraps back towards the centre */
                assert_true(r > prev);
                prev = r;
                /* and points along the ray's azimuth */
                if (b > 0)
                    ASSERT_NEAR((sx - L.cx) * cos(ph) + (sy - L.cy) * sin(ph), r, 1e-9 * (1 + r));
                assert_true(fxd_lens_in_frame(&L, sx, sy) || r > 499);
                assert_int_equal(fxd_lens_unproject(&L, sx, sy, back), 1);
                ASSERT_NEAR(back[2], cos(th), 1e-12);
                if (th > M_PI / 2 + 1e-9)
                    assert_true(back[2] < 0);
            }
            /* 1e-6 rad past the edge is out */
            {
                double th = 100 * DEG + 1e-6, sx, sy;
                double ray[3] = { sin(th) * cos(ph), sin(th) * sin(ph), cos(th) };
                assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 0);
            }
        }
    }
}

/* A map of a 200 degree KB lens through a coordinate function that looks
 * sideways and back (an equirectangular strip, theta up to 100 degrees):
 * every entry valid, columns in order. */
typedef struct strip_ctx {
    const fxd_lens *lens;
    uint32_t w, h;
} strip_ctx;

static int strip_coord(void *vctx, double u, double v, double *sx, double *sy)
{
    const strip_ctx *c = (const strip_ctx *)vctx;
    double ph = 2 * M_PI * (u + 0.5) / c->w, th = 100 * DEG * (v + 0.5) / c->h;
    double ray[3] = { sin(th) * cos(ph), sin(th) * sin(ph), cos(th) };
    return fxd_lens_project(c->lens, ray, sx, sy) && fxd_lens_in_frame(c->lens, *sx, *sy);
}

static void test_wide_map(void **state)
{
    fxd_lens L;
    fxd_distortion d = mkdist(FXD_DIST_KANNALA_BRANDT, kb_c, 4);
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    strip_ctx c;
    uint8_t *m = NULL;
    size_t len = 0;
    fxd_map map;
    uint32_t u, v;
    double maxr;
    (void)state;
    /* the circle inside the frame with a pixel to spare */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 640, 640, 319.5, 319.5, 300, 200 * DEG), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK);
    {
        double ray[3] = { sin(100 * DEG), 0, cos(100 * DEG) }, sx, sy;
        assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 1);
        maxr = sx - L.cx;
        assert_true(maxr < 319); /* KB widens this lens a little */
    }
    c.lens = &L;
    c.w = 360;
    c.h = 100;
    assert_int_equal(fxd_mapgen_build(c.w, c.h, 640, 640, strip_coord, &c, &o, &m, &len), FXD_OK);
    assert_int_equal(fxd_map_open(&map, m, len), FXD_OK);
    for (v = 0; v < c.h; v++) {
        for (u = 0; u < c.w; u++) {
            double sx, sy;
            assert_int_equal(strip_coord(&c, u, v, &sx, &sy), 1);
            assert_true(hypot(sx - L.cx, sy - L.cy) <= maxr + 1e-9);
        }
    }
    free(m);
}

/* ---- Aspect, skew, compatibility ------------------------------------------- */

static void test_aspect_skew(void **state)
{
    fxd_lens L, L2;
    double sx, sy, ray[3];
    const double right[3] = { 1, 0, 1 }, down[3] = { 0, 1, 1 };
    (void)state;
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_EQUIDISTANT, 800, 600, 300, 240, 399.5, 299.5, 0, 180 * DEG), FXD_OK);
    ASSERT_NEAR(L.f, 300, 0);
    ASSERT_NEAR(L.fy, 240, 0);
    assert_int_equal(fxd_lens_project(&L, right, &sx, &sy), 1);
    ASSERT_NEAR(sx, 399.5 + 300 * M_PI / 4, 1e-9);
    ASSERT_NEAR(sy, 299.5, 1e-12);
    assert_int_equal(fxd_lens_project(&L, down, &sx, &sy), 1);
    ASSERT_NEAR(sx, 399.5, 1e-12);
    ASSERT_NEAR(sy, 299.5 + 240 * M_PI / 4, 1e-9);
    assert_int_equal(fxd_lens_unproject(&L, 399.5, 299.5 + 240 * M_PI / 4, ray), 1);
    ASSERT_NEAR(ray[0], 0, 1e-15);
    ASSERT_NEAR(ray[1], sin(M_PI / 4), 1e-12);
    /* skew: x shifts by f skew yd */
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_EQUIDISTANT, 800, 600, 300, 300, 399.5, 299.5, 0.01, 180 * DEG), FXD_OK);
    assert_int_equal(fxd_lens_project(&L, down, &sx, &sy), 1);
    ASSERT_NEAR(sx, 399.5 + 300 * 0.01 * M_PI / 4, 1e-9);
    /* A lens with fy = f, no skew and no distortion is the 0.1 lens, bit
     * for bit; fy = 0 (a zeroed struct) means fy = f. */
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_EQUISOLID, 800, 600, 310, 310, 399.5, 299.5, 0, 190 * DEG), FXD_OK);
    assert_int_equal(fxd_lens_init(&L2, FXD_PROJ_EQUISOLID, 800, 600, 399.5, 299.5, 310, 190 * DEG), FXD_OK);
    assert_lens_equal(&L, &L2);
    L2.fy = 0;
    {
        unsigned i;
        for (i = 0; i < 100; i++) {
            double r[3] = { sin(i * 0.1), cos(i * 0.3), 0.5 - 0.01 * i }, a1, b1, a2, b2;
            int v1 = fxd_lens_project(&L, r, &a1, &b1), v2 = fxd_lens_project(&L2, r, &a2, &b2);
            assert_int_equal(v1, v2);
            if (v1) {
                assert_true(a1 == a2 && b1 == b2);
            }
        }
    }
    /* A zero KB polynomial is the ideal lens (through the general path). */
    {
        static const double z4[4] = { 0, 0, 0, 0 };
        fxd_distortion d = mkdist(FXD_DIST_KANNALA_BRANDT, z4, 4);
        unsigned i;
        L2 = L;
        assert_int_equal(fxd_lens_set_distortion(&L2, &d, NULL), FXD_OK);
        for (i = 0; i < 100; i++) {
            double r[3] = { sin(i * 0.1), cos(i * 0.3), 0.5 - 0.01 * i }, a1, b1, a2, b2;
            int v1 = fxd_lens_project(&L, r, &a1, &b1), v2 = fxd_lens_project(&L2, r, &a2, &b2);
            assert_int_equal(v1, v2);
            if (v1) {
                ASSERT_NEAR(a1, a2, 1e-9);
                ASSERT_NEAR(b1, b2, 1e-9);
            }
        }
    }
    /* invalid intrinsics */
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_EQUIDISTANT, 800, 600, 300, 0, 399.5, 299.5, 0, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_EQUIDISTANT, 800, 600, 300, -3, 399.5, 299.5, 0, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_EQUIDISTANT, 800, 600, 300, NAN, 399.5, 299.5, 0, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_EQUIDISTANT, 800, 600, 300, 300, 399.5, 299.5, INFINITY, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_EQUIDISTANT, 800, 600, 0, 300, 399.5, 299.5, 0, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_RECTILINEAR, 800, 600, 300, 300, 399.5, 299.5, 0, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init_intrinsics(NULL, FXD_PROJ_EQUIDISTANT, 800, 600, 300, 300, 399.5, 299.5, 0, M_PI), FXD_E_ARG);
}

/* The map path (fxd_map_point) uses the distortion. */
static void test_map_point_distorted(void **state)
{
    fxd_lens L;
    fxd_view V;
    fxd_distortion d = mkdist(FXD_DIST_OPENCV, cv5_c, 5);
    double sx, sy;
    (void)state;
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_RECTILINEAR, 1280, 720, 900, 900, 639.5, 359.5, 0, 110 * DEG), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK);
    assert_int_equal(fxd_view_init_perspective(&V, 640, 360, 450), FXD_OK);
    assert_int_equal(fxd_map_point(&L, &V, 619.5, 179.5, &sx, &sy), 1);
    {
        /* output x = 619.5 -> ray (300, 0, 450): normalised x = 300/450 */
        double x = 300.0 / 450, u, v, c14[14] = { 0 };
        memcpy(c14, cv5_c, sizeof cv5_c);
        ref_cv(c14, x, 0, &u, &v);
        ASSERT_NEAR(sx, 900 * u + 639.5, 1e-9);
        ASSERT_NEAR(sy, 900 * v + 359.5, 1e-9);
    }
}

/* fxd_lens_fit_fov: the field that covers the frame. */
static void test_fit_fov(void **state)
{
    fxd_lens L;
    fxd_distortion d = mkdist(FXD_DIST_OPENCV, cv5_c, 5);
    static const double kb[4] = { -0.3, 0, 0, 0 };
    double need;
    (void)state;
    /* an undistorted pinhole: the corner's angle */
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_RECTILINEAR, 1280, 720, 639.5, 359.5, 600, 10 * DEG), FXD_OK);
    assert_int_equal(fxd_lens_fit_fov(&L), FXD_OK);
    need = atan(hypot(640, 360) / 600);
    ASSERT_NEAR(L.fov, 2 * need, 1e-9);
    /* with barrel distortion the corner sees further */
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_RECTILINEAR, 1280, 720, 639.5, 359.5, 600, 10 * DEG), FXD_OK);
    L.dist = d;
    assert_int_equal(fxd_lens_fit_fov(&L), FXD_OK);
    assert_true(L.fov > 2 * need);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK);
    /* a fisheye whose fold comes first: just inside the fold */
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 2000, 2000, 999.5, 999.5, 300, 10 * DEG), FXD_OK);
    L.dist = mkdist(FXD_DIST_KANNALA_BRANDT, kb, 4);
    assert_int_equal(fxd_lens_fit_fov(&L), FXD_OK);
    assert_true(L.fov < 2 / sqrt(0.9) && L.fov > 2 / sqrt(0.9) * 0.99);
    assert_int_equal(fxd_lens_set_distortion(&L, &L.dist, NULL), FXD_OK);
    assert_int_equal(fxd_lens_fit_fov(NULL), FXD_E_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names_init),
        cmocka_unit_test(test_kb_formula),
        cmocka_unit_test(test_opencv_formula),
        cmocka_unit_test(test_lili_formula),
        cmocka_unit_test(test_lili_tangent_formula),
        cmocka_unit_test(test_roundtrip),
        cmocka_unit_test(test_inverse_near_fold),
        cmocka_unit_test(test_folds),
        cmocka_unit_test(test_wide_200),
        cmocka_unit_test(test_wide_map),
        cmocka_unit_test(test_aspect_skew),
        cmocka_unit_test(test_map_point_distorted),
        cmocka_unit_test(test_fit_fov),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
