/*
 * test_calib.c - the Li & Li photogrammetry (src/model/calib.c,
 * calib_plane.c) and its text files (src/io/calib_csv.c, calib_coeffs.c):
 * exact recovery from synthetic control fields generated independently
 * (tests/common/calib_synth.h), the principal point of the l
 * coefficients, check-point errors with noise (the paper's Table 1,
 * printed), lens export and the maps of recovered and true lenses, forward
 * intersection, plane measurement, degenerate input, and every parser
 * rejection with its line.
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

#include "fxdewarp/calib.h"
#include "fxdewarp/calibfile.h"
#include "fxdewarp/lensfile.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

#include "common/calib_synth.h"
#include "common/check.h"

#define PITCH 0.006 /* mm per pixel: 36 x 24 mm on 6000 x 4000 */

/* ---- Helpers -------------------------------------------------------------------- */

/* Photo points of the field in camera k; all inside the frame and the sphere. */
static void make_points(const cs_cam *c, double X[CS_POINTS][3], fxd_calib_point *p, cs_rng *noise_rng,
                        double noise)
{
    int i;
    for (i = 0; i < CS_POINTS; i++) {
        double x, z;
        assert_true(cs_photo(c, X[i], &x, &z));
        assert_true(fabs(x) < CS_FRAME_X && fabs(z) < CS_FRAME_Z && hypot(x, z) < c->f);
        p[i].X = X[i][0];
        p[i].Y = X[i][1];
        p[i].Z = X[i][2];
        p[i].x = x + (noise_rng ? noise * cs_gauss(noise_rng) : 0);
        p[i].z = z + (noise_rng ? noise * cs_gauss(noise_rng) : 0);
    }
}

/* Largest difference of the normalised projection matrices of l and lt
 * (P / |P|, sign fixed), i.e. the relative error of the l coefficients. */
static double l_error(const double *l, const double *lt)
{
    double P[12], Q[12], np = 0, nq = 0, worst = 0;
    int j;
    for (j = 0; j < 4; j++) {
        P[j] = -l[j];
        P[4 + j] = -l[4 + j];
        Q[j] = -lt[j];
        Q[4 + j] = -lt[4 + j];
    }
    for (j = 0; j < 3; j++) {
        P[8 + j] = l[8 + j];
        Q[8 + j] = lt[8 + j];
    }
    P[11] = Q[11] = 1;
    for (j = 0; j < 12; j++) {
        np += P[j] * P[j];
        nq += Q[j] * Q[j];
    }
    for (j = 0; j < 12; j++)
        worst = fmax(worst, fabs(P[j] / sqrt(np) - Q[j] / sqrt(nq)));
    return worst;
}

/* Distortion error normalised by f (k1 f^2, ..., p2 f) */
static double dist_error(const double *d, const double *dt, double f)
{
    double w = 0, sc[5] = { f * f, pow(f, 4), pow(f, 6), f, f };
    int j;
    for (j = 0; j < 5; j++)
        w = fmax(w, fabs(d[j] - dt[j]) * sc[j]);
    return w;
}

/* ---- Sphere, principal point, camera ---------------------------------------------- */

static void test_sphere(void **state)
{
    double x, z, xp, zp;
    (void)state;
    assert_int_equal(fxd_calib_tangent(7.5, 3, -4, &x, &z), FXD_OK);
    ASSERT_NEAR(x, 7.5 * 3 / sqrt(56.25 - 25), 1e-14);
    ASSERT_NEAR(z, 7.5 * -4 / sqrt(56.25 - 25), 1e-14);
    assert_int_equal(fxd_calib_photo(7.5, x, z, &xp, &zp), FXD_OK);
    ASSERT_NEAR(xp, 3, 1e-14);
    ASSERT_NEAR(zp, -4, 1e-14);
    assert_int_equal(fxd_calib_tangent(7.5, 4.5, 6, &x, &z), FXD_E_MODEL); /* r' = f */
    assert_int_equal(fxd_calib_tangent(7.5, 7.6, 0, &x, &z), FXD_E_MODEL);
    assert_int_equal(fxd_calib_tangent(7.5, NAN, 0, &x, &z), FXD_E_MODEL);
    assert_int_equal(fxd_calib_tangent(0, 1, 0, &x, &z), FXD_E_MODEL);
    assert_int_equal(fxd_calib_photo(-1, 1, 0, &xp, &zp), FXD_E_MODEL);
}

/* x0, z0 of the equations x + L/D = 0: x0 = -(l1 l9 + l2 l10 + l3 l11) / |l9..11|^2
 * (the classic DLT, x = L/D, has a plus sign), and the rest of K, R, C. */
static void test_principal_point(void **state)
{
    cs_cam c;
    double l[11], x0, z0;
    fxd_calib_coeffs co;
    fxd_calib_camera cam;
    int i, sign;
    (void)state;
    cs_cam_make(&c, 16, 120, -300, 450, 0.2, -0.15, 0.1);
    c.x0 = 0.37;
    c.z0 = -0.21;
    c.cx = 16.2;
    c.cz = 15.9;
    sign = cs_cam_l(&c, l);
    assert_int_equal(fxd_calib_principal_point(l, &x0, &z0), FXD_OK);
    ASSERT_NEAR(x0, 0.37, 1e-13);
    ASSERT_NEAR(z0, -0.21, 1e-13);
    ASSERT_NEAR(x0, -(l[0] * l[8] + l[1] * l[9] + l[2] * l[10]) /
                        (l[8] * l[8] + l[9] * l[9] + l[10] * l[10]), 1e-15);
    memset(&co, 0, sizeof co);
    co.method = FXD_CALIB_FDLT;
    co.f = 16;
    memcpy(co.l, l, sizeof l);
    co.depth_sign = sign;
    assert_int_equal(fxd_calib_camera_from(&co, &cam), FXD_OK);
    ASSERT_NEAR(cam.x0, 0.37, 1e-12);
    ASSERT_NEAR(cam.z0, -0.21, 1e-12);
    ASSERT_NEAR(cam.cx, 16.2, 1e-12);
    ASSERT_NEAR(cam.cz, 15.9, 1e-12);
    ASSERT_NEAR(cam.skew, 0, 1e-12);
    ASSERT_NEAR(cam.det_r, 1, 0);
    for (i = 0; i < 9; i++)
        ASSERT_NEAR(cam.R[i], c.R[i], 1e-13);
    for (i = 0; i < 3; i++)
        ASSERT_NEAR(cam.C[i], c.C[i], 1e-9);
    /* the wrong depth sign turns the camera around (R's third row flips) */
    co.depth_sign = -sign;
    assert_int_equal(fxd_calib_camera_from(&co, &cam), FXD_OK);
    ASSERT_NEAR(cam.R[8], -c.R[8], 1e-13);
    /* invalid */
    co.depth_sign = 0;
    assert_int_equal(fxd_calib_camera_from(&co, &cam), FXD_E_MODEL);
    co.depth_sign = sign;
    co.l[8] = co.l[9] = co.l[10] = 0;
    assert_int_equal(fxd_calib_coeffs_check(&co), FXD_E_MODEL);
}

/* fxd_calib_project with the true coefficients is the generator. */
static void test_project_is_the_model(void **state)
{
    cs_rng rng = { 7 };
    double X[CS_POINTS][3];
    cs_cam c[2];
    fxd_calib_coeffs co;
    int i, k, m;
    (void)state;
    cs_field(&rng, X);
    cs_stations(c, 7.5, 1000);
    for (m = 0; m < 2; m++) {
        for (k = 0; k < 2; k++) {
            memset(&co, 0, sizeof co);
            if (m) {
                cs_distort(&c[k], 1);
                c[k].x0 = 0.05;
                c[k].z0 = -0.03;
            }
            co.method = m ? FXD_CALIB_FDDLT : FXD_CALIB_FDLT;
            co.f = 7.5;
            co.depth_sign = cs_cam_l(&c[k], co.l);
            memcpy(co.dist, c[k].dist, sizeof co.dist);
            for (i = 0; i < CS_POINTS; i++) {
                double x, z, xp, zp, xi, zi, r[3];
                assert_true(cs_photo(&c[k], X[i], &x, &z));
                assert_int_equal(fxd_calib_project(&co, X[i][0], X[i][1], X[i][2], &xp, &zp), FXD_OK);
                ASSERT_NEAR(xp, x, 1e-12);
                ASSERT_NEAR(zp, z, 1e-12);
                /* and the ideal point of the photo point is the pinhole's */
                assert_int_equal(fxd_calib_ideal(&co, x, z, &xi, &zi), FXD_OK);
                cs_ray(&c[k], X[i], r);
                ASSERT_NEAR(xi, c[k].cx * r[0] / r[2] + c[k].x0, 1e-11);
                ASSERT_NEAR(zi, c[k].cz * r[1] / r[2] + c[k].z0, 1e-11);
            }
            /* a point behind the camera has no image */
            {
                double xp, zp, B[3] = { c[k].C[0], c[k].C[1] - 1000, c[k].C[2] };
                assert_int_equal(fxd_calib_project(&co, B[0], B[1], B[2], &xp, &zp), FXD_E_MODEL);
            }
        }
    }
}

/* ---- Exact recovery --------------------------------------------------------------- */

static void exact_case(double f, double B, double dscale, double x0, int method, double *lerr,
                       double *derr, double *rms)
{
    cs_rng rng = { 11 };
    double X[CS_POINTS][3], lt[11];
    cs_cam c[2];
    fxd_calib_point p[CS_POINTS];
    fxd_calib_result r;
    fxd_calib_error e;
    int k;
    cs_field(&rng, X);
    cs_stations(c, f, B);
    *lerr = *derr = *rms = 0;
    for (k = 0; k < 2; k++) {
        int sign;
        cs_distort(&c[k], dscale);
        c[k].x0 = x0;
        c[k].z0 = -x0 / 2;
        make_points(&c[k], X, p, NULL, 0);
        sign = cs_cam_l(&c[k], lt);
        assert_int_equal(fxd_calib_solve(p, CS_POINTS, f, (fxd_calib_method)method, NULL, &r, NULL, &e),
                         FXD_OK);
        /* the object origin is 14 mm from camera 1's principal plane, so
         * only an exact fit need have the true depth sign */
        if (r.rms / f < 1e-12)
            assert_int_equal(r.c.depth_sign, sign);
        assert_int_equal(r.n, CS_POINTS);
        *lerr = fmax(*lerr, l_error(r.c.l, lt));
        *derr = fmax(*derr, dist_error(r.c.dist, c[k].dist, f));
        *rms = fmax(*rms, r.rms / f);
    }
}

static void test_exact_fdlt(void **state)
{
    double le, de, rms;
    (void)state;
    exact_case(7.5, 1000, 0, 0, FXD_CALIB_FDLT, &le, &de, &rms);
    assert_true(le < 1e-8 && rms < 1e-12);
    exact_case(16, 2000, 0, 0, FXD_CALIB_FDLT, &le, &de, &rms);
    assert_true(le < 1e-8 && rms < 1e-12);
    /* a principal point off the nominal centre is part of the 11 unknowns */
    exact_case(16, 1000, 0, 0.4, FXD_CALIB_FDLT, &le, &de, &rms);
    assert_true(le < 1e-8 && rms < 1e-12);
    /* FDDLT on undistorted data: l exact and no distortion */
    exact_case(7.5, 2000, 0, 0, FXD_CALIB_FDDLT, &le, &de, &rms);
    assert_true(le < 1e-8 && de < 1e-8 && rms < 1e-12);
    print_message("exact FDLT / FDDLT without distortion: l to %.2g relative\n", le);
}

static void test_exact_fddlt(void **state)
{
    double le, de, rms, fle, fde, frms;
    (void)state;
    exact_case(7.5, 1000, 1, 0, FXD_CALIB_FDDLT, &le, &de, &rms);
    assert_true(le < 1e-8 && de < 1e-8 && rms < 1e-12);
    exact_case(16, 2000, 1, 0, FXD_CALIB_FDDLT, &le, &de, &rms);
    assert_true(le < 1e-8 && de < 1e-8 && rms < 1e-12);
    /* the correction about a principal point that is not the centre */
    exact_case(7.5, 2000, 1, 0.3, FXD_CALIB_FDDLT, &le, &de, &rms);
    assert_true(le < 1e-8 && de < 1e-8 && rms < 1e-12);
    print_message("exact FDDLT: l to %.2g relative, k1 f^2 .. p2 f to %.2g\n", le, de);
    /* FDLT cannot fit it */
    exact_case(7.5, 1000, 1, 0, FXD_CALIB_FDLT, &fle, &fde, &frms);
    assert_true(frms > 1e-3);
}

/* FDDLT-photo recovers an orthographic fxd_lens with li-li distortion
 * exactly (that is what it is for). */
static void lens_points(const fxd_lens *L, const cs_cam *c, double X[CS_POINTS][3],
                        fxd_calib_point *p, cs_rng *noise_rng, double noise)
{
    int i;
    for (i = 0; i < CS_POINTS; i++) {
        double r[3], sx, sy;
        cs_ray(c, X[i], r);
        assert_true(fxd_lens_project(L, r, &sx, &sy));
        p[i].X = X[i][0];
        p[i].Y = X[i][1];
        p[i].Z = X[i][2];
        p[i].x = (sx - L->cx) * PITCH + (noise_rng ? noise * cs_gauss(noise_rng) : 0);
        p[i].z = (sy - L->cy) * PITCH + (noise_rng ? noise * cs_gauss(noise_rng) : 0);
    }
}

static void true_lens(fxd_lens *L, double f, double scale)
{
    double k[5] = { 0.2 * scale, -0.02 * scale, 0, 4e-3 * scale, -2e-3 * scale };
    fxd_distortion d;
    assert_int_equal(fxd_lens_init_intrinsics(L, FXD_PROJ_ORTHOGRAPHIC, 6000, 4000, f / PITCH,
                                              f / PITCH, 2999.5, 1999.5, 0, 150 * DEG), FXD_OK);
    assert_int_equal(fxd_distortion_init(&d, FXD_DIST_LI_LI, k, 5), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(L, &d, NULL), FXD_OK);
}

static void test_exact_fddlt_photo(void **state)
{
    cs_rng rng = { 3 };
    double X[CS_POINTS][3], lt[11];
    cs_cam c[2];
    fxd_lens L;
    fxd_calib_point p[CS_POINTS];
    fxd_calib_result r;
    fxd_calib_error e;
    int k, j;
    (void)state;
    cs_field(&rng, X);
    cs_stations(c, 7.5, 1000);
    true_lens(&L, 7.5, 1);
    for (k = 0; k < 2; k++) {
        lens_points(&L, &c[k], X, p, NULL, 0);
        cs_cam_l(&c[k], lt);
        assert_int_equal(fxd_calib_solve(p, CS_POINTS, 7.5, FXD_CALIB_FDDLT_PHOTO, NULL, &r, NULL, &e),
                         FXD_OK);
        assert_true(l_error(r.c.l, lt) < 1e-8);
        for (j = 0; j < 5; j++)
            ASSERT_NEAR(r.c.dist[j] * pow(7.5, j == 0 ? 2 : j == 1 ? 4 : j == 2 ? 6 : 1), L.dist.c[j],
                        1e-8);
        assert_true(r.rms < 1e-12);
    }
}

/* ---- Degenerate input --------------------------------------------------------------- */

static void test_degenerate(void **state)
{
    cs_rng rng = { 5 };
    double X[CS_POINTS][3];
    cs_cam c[2];
    fxd_calib_point p[CS_POINTS], q[CS_POINTS];
    fxd_calib_result r;
    fxd_calib_error e;
    double resid[2 * CS_POINTS];
    int i;
    (void)state;
    cs_field(&rng, X);
    cs_stations(c, 7.5, 1000);
    make_points(&c[0], X, p, NULL, 0);
    /* too few */
    assert_int_equal(fxd_calib_solve(p, 5, 7.5, FXD_CALIB_FDLT, NULL, &r, NULL, &e), FXD_E_MODEL);
    assert_non_null(strstr(e.message, "at least 6"));
    assert_int_equal(fxd_calib_solve(p, 7, 7.5, FXD_CALIB_FDDLT, NULL, &r, NULL, &e), FXD_E_MODEL);
    assert_non_null(strstr(e.message, "at least 8"));
    assert_int_equal(fxd_calib_solve(p, 6, 7.5, FXD_CALIB_FDLT, NULL, &r, NULL, &e), FXD_OK);
    /* coplanar control: every point on Y = 4 m */
    for (i = 0; i < CS_POINTS; i++) {
        double P[3] = { X[i][0], 4000, X[i][2] };
        q[i] = p[i];
        q[i].Y = 4000;
        assert_true(cs_photo(&c[0], P, &q[i].x, &q[i].z));
    }
    assert_int_equal(fxd_calib_solve(q, CS_POINTS, 7.5, FXD_CALIB_FDLT, NULL, &r, NULL, &e), FXD_E_MODEL);
    assert_non_null(strstr(e.message, "coplanar"));
    assert_int_equal(e.index, -1);
    /* tilted plane, not axis-aligned: still coplanar */
    for (i = 0; i < CS_POINTS; i++) {
        double P[3] = { X[i][0], 4000 + 0.3 * X[i][0] - 0.2 * X[i][2], X[i][2] };
        q[i].Y = P[1];
        assert_true(cs_photo(&c[0], P, &q[i].x, &q[i].z));
    }
    assert_int_equal(fxd_calib_solve(q, CS_POINTS, 7.5, FXD_CALIB_FDDLT, NULL, &r, NULL, &e), FXD_E_MODEL);
    assert_non_null(strstr(e.message, "coplanar"));
    /* collinear */
    for (i = 0; i < CS_POINTS; i++) {
        double P[3] = { 100.0 * i - 3000, 3000 + 20.0 * i, 5.0 * i };
        q[i].X = P[0];
        q[i].Y = P[1];
        q[i].Z = P[2];
        assert_true(cs_photo(&c[0], P, &q[i].x, &q[i].z));
    }
    assert_int_equal(fxd_calib_solve(q, CS_POINTS, 7.5, FXD_CALIB_FDLT, NULL, &r, NULL, &e), FXD_E_MODEL);
    assert_non_null(strstr(e.message, "collinear"));
    /* a point outside the sphere: its index */
    memcpy(q, p, sizeof q);
    q[17].x = 6.0;
    q[17].z = 4.5; /* 36 + 20.25 = 56.25 = f^2 */
    assert_int_equal(fxd_calib_solve(q, CS_POINTS, 7.5, FXD_CALIB_FDLT, NULL, &r, resid, &e), FXD_E_MODEL);
    assert_int_equal(e.index, 17);
    assert_non_null(strstr(e.message, "outside the sphere"));
    /* not finite */
    memcpy(q, p, sizeof q);
    q[3].Y = NAN;
    assert_int_equal(fxd_calib_solve(q, CS_POINTS, 7.5, FXD_CALIB_FDDLT, NULL, &r, NULL, &e), FXD_E_MODEL);
    assert_int_equal(e.index, 3);
    q[3].Y = INFINITY;
    assert_int_equal(fxd_calib_solve(q, CS_POINTS, 7.5, FXD_CALIB_FDDLT, NULL, &r, NULL, &e), FXD_E_MODEL);
    /* a singular system: six points that are only three (each twice) */
    for (i = 0; i < 8; i++)
        q[i] = p[i % 4];
    assert_int_equal(fxd_calib_solve(q, 8, 7.5, FXD_CALIB_FDLT, NULL, &r, NULL, &e), FXD_E_MODEL);
    /* bad focal length, bad arguments */
    assert_int_equal(fxd_calib_solve(p, CS_POINTS, 0, FXD_CALIB_FDLT, NULL, &r, NULL, &e), FXD_E_MODEL);
    assert_int_equal(fxd_calib_solve(p, CS_POINTS, NAN, FXD_CALIB_FDLT, NULL, &r, NULL, &e), FXD_E_MODEL);
    assert_int_equal(fxd_calib_solve(NULL, CS_POINTS, 7.5, FXD_CALIB_FDLT, NULL, &r, NULL, &e), FXD_E_ARG);
    assert_int_equal(fxd_calib_solve(p, CS_POINTS, 7.5, (fxd_calib_method)7, NULL, &r, NULL, &e), FXD_E_ARG);
    /* the object origin in the camera's principal plane: the l form is undefined */
    for (i = 0; i < CS_POINTS; i++) {
        q[i] = p[i];
        q[i].X -= c[0].C[0];
        q[i].Y -= c[0].C[1];
        q[i].Z -= c[0].C[2];
    }
    assert_int_equal(fxd_calib_solve(q, CS_POINTS, 7.5, FXD_CALIB_FDLT, NULL, &r, NULL, &e), FXD_E_MODEL);
    assert_non_null(strstr(e.message, "principal plane"));
    /* whatever fails, nothing is NaN: a successful solve has finite output */
    assert_int_equal(fxd_calib_solve(p, CS_POINTS, 7.5, FXD_CALIB_FDDLT, NULL, &r, resid, &e), FXD_OK);
    for (i = 0; i < 11; i++)
        assert_true(isfinite(r.c.l[i]));
    for (i = 0; i < 2 * CS_POINTS; i++)
        assert_true(isfinite(resid[i]));
}

/* ---- With noise: the paper's Table 1 -------------------------------------------------- */

typedef struct table_row {
    double f, B;
    int distorted;
    double m[3][4];    /* per method: m_X m_Y m_Z m_t */
    double est[3][3];  /* RMS of the estimated errors */
    double rms[3];     /* control-point photo RMS, mm */
} table_row;

/* Both photos calibrated from 60 control points (every point but each
 * 4th), the 20 check points intersected. `lens` != NULL: the photos come
 * from that lens instead of the FDDLT model. */
static void table_case(double f, double B, double dscale, const fxd_lens *lens, unsigned seed,
                       int nm, table_row *row)
{
    cs_rng rng = { 1 }, nrng;
    double X[CS_POINTS][3];
    cs_cam c[2];
    fxd_calib_point p[2][CS_POINTS], ctl[CS_POINTS];
    fxd_calib_result r[2][3];
    fxd_calib_error e;
    int k, m, i;
    nrng.s = 0x9E3779B97F4A7C15ull ^ seed;
    cs_field(&rng, X);
    cs_stations(c, f, B);
    memset(row, 0, sizeof *row);
    row->f = f;
    row->B = B;
    row->distorted = dscale > 0;
    for (k = 0; k < 2; k++) {
        int n = 0;
        cs_distort(&c[k], lens ? 0 : dscale);
        if (lens)
            lens_points(lens, &c[k], X, p[k], &nrng, 0.01);
        else
            make_points(&c[k], X, p[k], &nrng, 0.01);
        for (i = 0; i < CS_POINTS; i++)
            if (i % 4)
                ctl[n++] = p[k][i];
        for (m = 0; m < nm; m++) {
            assert_int_equal(fxd_calib_solve(ctl, (size_t)n, f, (fxd_calib_method)m, NULL, &r[k][m],
                                             NULL, &e), FXD_OK);
            row->rms[m] = fmax(row->rms[m], r[k][m].rms);
        }
    }
    for (m = 0; m < nm; m++) {
        double s[3] = { 0, 0, 0 }, es[3] = { 0, 0, 0 };
        int n = 0;
        for (i = 0; i < CS_POINTS; i += 4) {
            const fxd_calib_coeffs *cs[2] = { &r[0][m].c, &r[1][m].c };
            double xz[4] = { p[0][i].x, p[0][i].z, p[1][i].x, p[1][i].z };
            fxd_calib_xyz o;
            assert_int_equal(fxd_calib_intersect(cs, 2, xz, 0, &o, &e), FXD_OK);
            for (k = 0; k < 3; k++) {
                s[k] += (o.X[k] - X[i][k]) * (o.X[k] - X[i][k]);
                es[k] += o.m[k] * o.m[k];
                assert_true(isfinite(o.m[k]) && o.m[k] > 0);
            }
            n++;
        }
        for (k = 0; k < 3; k++) {
            row->m[m][k] = sqrt(s[k] / n);
            row->est[m][k] = sqrt(es[k] / n);
        }
        row->m[m][3] = (row->m[m][0] + row->m[m][1] + row->m[m][2]) / 3;
    }
}

static void test_table1(void **state)
{
    static const double fs[2] = { 7.5, 16 }, Bs[2] = { 1000, 2000 };
    table_row rows[8];
    unsigned a, b, d, n = 0;
    (void)state;
    for (a = 0; a < 2; a++)
        for (b = 0; b < 2; b++)
            for (d = 0; d < 2; d++)
                table_case(fs[a], Bs[b], d ? 1.0 : 0.0, NULL, 100 + n, 2, &rows[n]), n++;
    print_message("Table 1 (synthetic): 80 points, 60 control + 20 check, photo noise 0.01 mm,\n"
                  "check-point errors in mm, m_t = (m_X + m_Y + m_Z) / 3\n");
    print_message("| f (mm) | B (m) | distortion | FDLT m_X | m_Y | m_Z | m_t | FDDLT m_X | m_Y | m_Z | m_t |\n");
    print_message("|---:|---:|:---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (a = 0; a < n; a++) {
        const table_row *t = &rows[a];
        print_message("| %.1f | %.0f | %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |\n",
                      t->f, t->B / 1000, t->distorted ? "yes" : "no", t->m[0][0], t->m[0][1],
                      t->m[0][2], t->m[0][3], t->m[1][0], t->m[1][1], t->m[1][2], t->m[1][3]);
    }
    print_message("estimated (RMS of the intersections' m_X m_Y m_Z; FDLT / FDDLT):\n");
    for (a = 0; a < n; a++) {
        const table_row *t = &rows[a];
        print_message("  f %.1f B %.0f %-3s  %.1f %.1f %.1f / %.1f %.1f %.1f; photo rms %.4f / %.4f mm\n",
                      t->f, t->B / 1000, t->distorted ? "yes" : "no", t->est[0][0], t->est[0][1],
                      t->est[0][2], t->est[1][0], t->est[1][1], t->est[1][2], t->rms[0], t->rms[1]);
    }
    for (a = 0; a < n; a++) {
        const table_row *t = &rows[a];
        /* with distortion FDDLT is clearly better; without, about the same
         * (its five more unknowns cost a little) */
        if (t->distorted)
            assert_true(t->m[1][3] < 0.7 * t->m[0][3]);
        else
            assert_true(t->m[1][3] < 1.3 * t->m[0][3]);
        /* and the photo residuals of the right model are the noise */
        if (!t->distorted)
            assert_true(t->rms[0] < 0.02 && t->rms[1] < 0.02);
        else
            assert_true(t->rms[1] < 0.02 && t->rms[0] > 0.02);
    }
    /* a longer base gives better depth */
    assert_true(rows[2].m[0][1] < rows[0].m[0][1] && rows[3].m[1][1] < rows[1].m[1][1]);
}

/* The same field photographed through an orthographic lens with li-li
 * distortion (the lens file's model): FDDLT-photo is the exact model. */
static void test_table1_lens(void **state)
{
    static const double fs[2] = { 7.5, 16 };
    table_row t;
    fxd_lens L;
    unsigned a;
    (void)state;
    print_message("Table 1b (synthetic, photos through an orthographic li-li lens):\n");
    print_message("| f (mm) | B (m) | FDLT m_t | FDDLT m_t | FDDLT-photo m_X | m_Y | m_Z | m_t |\n");
    print_message("|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (a = 0; a < 2; a++) {
        true_lens(&L, fs[a], 1);
        table_case(fs[a], 2000, 1, &L, 200 + a, 3, &t);
        print_message("| %.1f | %.0f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |\n", t.f, t.B / 1000,
                      t.m[0][3], t.m[1][3], t.m[2][0], t.m[2][1], t.m[2][2], t.m[2][3]);
        assert_true(t.m[2][3] < 0.6 * t.m[0][3]);
        assert_true(t.rms[2] < 0.02);
    }
}

/* ---- Intersection -------------------------------------------------------------------- */

static void test_intersect(void **state)
{
    cs_rng rng = { 9 };
    double X[CS_POINTS][3];
    cs_cam c[2];
    fxd_calib_coeffs co[2];
    const fxd_calib_coeffs *cs[3];
    fxd_calib_xyz o;
    fxd_calib_error e;
    int i, k;
    (void)state;
    cs_field(&rng, X);
    cs_stations(c, 16, 1000);
    for (k = 0; k < 2; k++) {
        cs_distort(&c[k], 1);
        memset(&co[k], 0, sizeof co[k]);
        co[k].method = FXD_CALIB_FDDLT;
        co[k].f = 16;
        co[k].depth_sign = cs_cam_l(&c[k], co[k].l);
        memcpy(co[k].dist, c[k].dist, sizeof co[k].dist);
        cs[k] = &co[k];
    }
    for (i = 0; i < CS_POINTS; i++) {
        double xz[4];
        for (k = 0; k < 2; k++)
            assert_true(cs_photo(&c[k], X[i], &xz[2 * k], &xz[2 * k + 1]));
        assert_int_equal(fxd_calib_intersect(cs, 2, xz, 0, &o, &e), FXD_OK);
        for (k = 0; k < 3; k++) {
            ASSERT_NEAR(o.X[k], X[i][k], 1e-8 * 6000);
            assert_true(o.m[k] < 1e-6);
        }
        /* a-priori sigma: errors from the normal matrix alone */
        assert_int_equal(fxd_calib_intersect(cs, 2, xz, 0.01, &o, &e), FXD_OK);
        assert_true(o.sigma0 == 0.01 && o.m[1] > 0 && isfinite(o.m[1]));
    }
    /* the same photo twice: its rays coincide */
    {
        double xz[4];
        cs[1] = &co[0];
        assert_true(cs_photo(&c[0], X[0], &xz[0], &xz[1]));
        xz[2] = xz[0];
        xz[3] = xz[1];
        assert_int_equal(fxd_calib_intersect(cs, 2, xz, 0, &o, &e), FXD_E_MODEL);
        assert_non_null(strstr(e.message, "do not intersect"));
        cs[1] = &co[1];
        xz[2] = 17;  /* outside photo 2's sphere */
        assert_int_equal(fxd_calib_intersect(cs, 2, xz, 0, &o, &e), FXD_E_MODEL);
        assert_int_equal(e.index, 1);
        assert_int_equal(fxd_calib_intersect(cs, 1, xz, 0, &o, &e), FXD_E_MODEL);
    }
}

/* ---- Lens export and maps ------------------------------------------------------------ */

/* Largest distance (px) between the dense Q.8 entries of two maps of one
 * view; *mismatch = pixels valid in one only. */
static double map_diff(const uint8_t *a, size_t alen, const uint8_t *b, size_t blen, unsigned *mismatch,
                       unsigned *valid)
{
    fxd_map ma, mb;
    double worst = 0;
    uint32_t x, y;
    assert_int_equal(fxd_map_open(&ma, a, alen), FXD_OK);
    assert_int_equal(fxd_map_open(&mb, b, blen), FXD_OK);
    assert_int_equal(ma.full.entry_format, FXD_EFMT_COORD_U24);
    assert_int_equal(mb.full.entry_format, FXD_EFMT_COORD_U24);
    *mismatch = *valid = 0;
    for (y = 0; y < ma.out_height; y++)
        for (x = 0; x < ma.out_width; x++) {
            const uint8_t *pa = ma.full.entries + y * ma.full.row_bytes + x * 6;
            const uint8_t *pb = mb.full.entries + y * mb.full.row_bytes + x * 6;
            uint32_t ax = pa[0] | pa[1] << 8 | (uint32_t)pa[2] << 16, ay = pa[3] | pa[4] << 8 | (uint32_t)pa[5] << 16;
            uint32_t bx = pb[0] | pb[1] << 8 | (uint32_t)pb[2] << 16, by = pb[3] | pb[4] << 8 | (uint32_t)pb[5] << 16;
            int va = !(ax == 0xFFFFFF && ay == 0xFFFFFF), vb = !(bx == 0xFFFFFF && by == 0xFFFFFF);
            if (va != vb) {
                (*mismatch)++;
                continue;
            }
            if (!va)
                continue;
            (*valid)++;
            worst = fmax(worst, hypot(((double)ax - bx) / 256, ((double)ay - by) / 256));
        }
    return worst;
}

/* The recovered lens through the lens file (write, parse). */
static void lens_roundtrip(const fxd_lens *in, fxd_lens *out, const char *text, int model)
{
    fxd_lens_provenance prov, p2;
    fxd_text_error te;
    char *t = NULL;
    size_t len = 0;
    prov.source = FXD_LENS_CALIBRATED;
    snprintf(prov.text, sizeof prov.text, "%s", text);
    assert_int_equal(fxd_lensfile_write(in, &prov, &t, &len), FXD_OK);
    assert_int_equal(fxd_lensfile_parse(t, len, out, &p2, &te), FXD_OK);
    assert_int_equal(p2.source, FXD_LENS_CALIBRATED);
    assert_int_equal(out->proj, FXD_PROJ_ORTHOGRAPHIC);
    assert_int_equal(out->dist.model, model);
    free(t);
}

/* Calibrate photo 1 of the field, exact, from the photos of `truth` (a
 * lens) or of `cam` (the FDDLT model of calib_synth.h), and export it. */
static void recover_lens(double f, const fxd_lens *truth, const cs_cam *cam, int method, fxd_lens *out,
                         fxd_calib_lens_fit *fit, double *field)
{
    cs_rng rng = { 21 };
    double X[CS_POINTS][3];
    cs_cam c[2];
    fxd_calib_point p[CS_POINTS];
    fxd_calib_result r;
    fxd_calib_error e;
    fxd_calib_lens_opts o;
    fxd_lens L;
    char prov[128];
    cs_field(&rng, X);
    cs_stations(c, f, 1000);
    if (truth)
        lens_points(truth, &c[0], X, p, NULL, 0);
    else
        make_points(cam, X, p, NULL, 0);
    assert_int_equal(fxd_calib_solve(p, CS_POINTS, f, (fxd_calib_method)method, NULL, &r, NULL, &e), FXD_OK);
    o.pitch = PITCH;
    o.width = 6000;
    o.height = 4000;
    o.cx = 2999.5;
    o.cy = 1999.5;
    o.fov = 2 * (ceil(r.field_max / DEG) + 1) * DEG;
    *field = o.fov;
    assert_int_equal(fxd_calib_to_lens(&r.c, &o, &L, fit, &e), FXD_OK);
    snprintf(prov, sizeof prov, "fxd-calib %s n=%zu rms=%.3gmm", fxd_calib_method_name((fxd_calib_method)method),
             r.n, r.rms);
    lens_roundtrip(&L, out, prov, method == FXD_CALIB_FDDLT_PHOTO ? FXD_DIST_LI_LI : FXD_DIST_LI_LI_TANGENT);
}

/* The camera of calib_synth.h as an orthographic lens with li-li-tangent
 * distortion (cs_tangent_coeffs), 120 degrees. */
static void true_tangent_lens(fxd_lens *L, const cs_cam *c)
{
    double co[10];
    fxd_distortion d;
    cs_tangent_coeffs(c, co);
    assert_int_equal(fxd_lens_init_intrinsics(L, FXD_PROJ_ORTHOGRAPHIC, 6000, 4000, c->f / PITCH,
                                              c->f / PITCH, 2999.5, 1999.5, 0, 120 * DEG), FXD_OK);
    assert_int_equal(fxd_distortion_init(&d, FXD_DIST_LI_LI_TANGENT, co, 10), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(L, &d, NULL), FXD_OK);
}

/* The li-li-tangent lens is the generator's model: its projection of the
 * generator's rays is the generator's photo point (and back), for the
 * suites' distortion with the principal point on and off the centre and
 * principal distances that differ from f. */
static void test_tangent_lens_is_the_model(void **state)
{
    cs_rng rng = { 17 };
    double X[CS_POINTS][3], worst = 0, worst_ray = 0;
    cs_cam c[2];
    fxd_lens L;
    int k, i;
    (void)state;
    cs_field(&rng, X);
    for (k = 0; k < 3; k++) {
        cs_stations(c, k == 2 ? 16 : 7.5, 1000);
        cs_distort(&c[0], 1);
        if (k >= 1) {
            c[0].x0 = 0.3;
            c[0].z0 = -0.15;
        }
        if (k == 2) {
            c[0].cx = 16.04;
            c[0].cz = 15.97;
        }
        true_tangent_lens(&L, &c[0]);
        for (i = 0; i < CS_POINTS; i++) {
            double r[3], xp, zp, sx, sy, back[3], n;
            cs_ray(&c[0], X[i], r);
            assert_true(cs_photo_of_ray(&c[0], r, &xp, &zp));
            assert_true(fxd_lens_project(&L, r, &sx, &sy));
            worst = fmax(worst, hypot(sx - (2999.5 + xp / PITCH), sy - (1999.5 + zp / PITCH)));
            assert_true(fxd_lens_unproject(&L, sx, sy, back));
            n = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
            worst_ray = fmax(worst_ray, fabs(back[0] - r[0] / n) + fabs(back[1] - r[1] / n) +
                                            fabs(back[2] - r[2] / n));
        }
    }
    print_message("li-li-tangent lens vs the generator's FDDLT photos: worst %.2g px, rays back to %.2g\n",
                  worst, worst_ray);
    assert_true(worst < 1e-9 && worst_ray < 1e-12);
}

/* The true FDDLT model as a coordinate function: view ray -> camera -> photo -> pixel. */
typedef struct model_view {
    const cs_cam *cam;
    const fxd_view *view;
    double tx, ty;      /* the fitted lens frame's turn, Rx(tx) Ry(ty) of the camera's */
} model_view;

static int model_coord(void *ctx, double u, double v, double *sx, double *sy)
{
    const model_view *mv = (const model_view *)ctx;
    double rl[3], ray[3], xp, zp, cx = cos(mv->tx), sx_ = sin(mv->tx), cy = cos(mv->ty), sy_ = sin(mv->ty);
    /* camera ray = (Rx Ry)^T lens ray */
    const double R[9] = { cy, 0, sy_, sx_ * sy_, cx, -sx_ * cy, -cx * sy_, sx_, cx * cy };
    if (!fxd_view_ray(mv->view, u, v, rl))
        return 0;
    ray[0] = R[0] * rl[0] + R[3] * rl[1] + R[6] * rl[2];
    ray[1] = R[1] * rl[0] + R[4] * rl[1] + R[7] * rl[2];
    ray[2] = R[2] * rl[0] + R[5] * rl[1] + R[8] * rl[2];
    if (!(ray[2] > 0) || !cs_photo_of_ray(mv->cam, ray, &xp, &zp))
        return 0;
    *sx = 2999.5 + xp / PITCH;
    *sy = 1999.5 + zp / PITCH;
    return *sx >= -0.5 && *sx <= 5999.5 && *sy >= -0.5 && *sy <= 3999.5;
}

static void test_lens_export(void **state)
{
    fxd_lens Lt, Lr;
    fxd_view view;
    fxd_calib_lens_fit fit;
    fxd_mapgen_opts mo = fxd_mapgen_opts_default();
    uint8_t *ma = NULL, *mb = NULL;
    size_t la = 0, lb = 0;
    unsigned mis, valid;
    double d, field;
    cs_cam c[2];
    model_view mv;
    int k;
    (void)state;
    /* a view over the calibrated field: 90 deg across, 51 deg to the corners */
    assert_int_equal(fxd_view_init_perspective_hfov(&view, 640, 480, 90 * DEG), FXD_OK);

    /* 1: FDDLT-photo from a distorted orthographic li-li lens: the lens comes back */
    true_lens(&Lt, 7.5, 1);
    recover_lens(7.5, &Lt, NULL, FXD_CALIB_FDDLT_PHOTO, &Lr, &fit, &field);
    assert_true(fit.max_px < 1e-6);
    assert_int_equal(fxd_mapgen_lens(&Lt, &view, &mo, &ma, &la), FXD_OK);
    assert_int_equal(fxd_mapgen_lens(&Lr, &view, &mo, &mb, &lb), FXD_OK);
    d = map_diff(ma, la, mb, lb, &mis, &valid);
    print_message("FDDLT-photo lens vs true li-li lens: %u px compared, worst %.4f px, fit %.2g px\n", valid,
                  d, fit.max_px);
    assert_true(d <= 0.1 && mis == 0 && valid == 640u * 480u);
    free(ma);
    free(mb);

    /* 2: FDLT from an undistorted orthographic lens */
    true_lens(&Lt, 16, 0);
    recover_lens(16, &Lt, NULL, FXD_CALIB_FDLT, &Lr, &fit, &field);
    assert_int_equal(fxd_mapgen_lens(&Lt, &view, &mo, &ma, &la), FXD_OK);
    assert_int_equal(fxd_mapgen_lens(&Lr, &view, &mo, &mb, &lb), FXD_OK);
    d = map_diff(ma, la, mb, lb, &mis, &valid);
    print_message("FDLT lens vs true lens (16 mm): %u px compared, worst %.4f px, fit %.2g px\n", valid, d,
                  fit.max_px);
    assert_true(d <= 0.1 && mis == 0 && valid > 0 && fit.max_px < 1e-6);
    free(ma);
    free(mb);

    /* 3: the paper's FDDLT from its own model (calib_synth.h: the
     * correction on the tangent plane), the suites' full distortion, the
     * principal point on the centre and 0.3 mm off it: the li-li-tangent
     * lens is the calibration, against the model's own coordinate function
     * and against the true li-li-tangent lens */
    for (k = 0; k < 2; k++) {
        double d2;
        unsigned mis2, valid2;
        cs_stations(c, 7.5, 1000);
        cs_distort(&c[0], 1);
        c[0].x0 = k ? 0.3 : 0;
        c[0].z0 = k ? -0.15 : 0;
        recover_lens(7.5, NULL, &c[0], FXD_CALIB_FDDLT, &Lr, &fit, &field);
        assert_true(fit.max_px < 1e-6 && fit.turn_x == 0 && fit.turn_y == 0);
        mv.cam = &c[0];
        mv.view = &view;
        mv.tx = mv.ty = 0;
        assert_int_equal(fxd_mapgen_build(640, 480, 6000, 4000, model_coord, &mv, &mo, &ma, &la), FXD_OK);
        assert_int_equal(fxd_mapgen_lens(&Lr, &view, &mo, &mb, &lb), FXD_OK);
        d = map_diff(ma, la, mb, lb, &mis, &valid);
        free(ma);
        true_tangent_lens(&Lt, &c[0]);
        assert_int_equal(fxd_mapgen_lens(&Lt, &view, &mo, &ma, &la), FXD_OK);
        d2 = map_diff(ma, la, mb, lb, &mis2, &valid2);
        print_message("FDDLT lens (li-li-tangent, principal point %.2f,%.2f mm) vs its model: %u px, worst "
                      "%.4f px; vs the true lens: worst %.4f px; fit %.2g px over the field (%.0f deg)\n",
                      c[0].x0, c[0].z0, valid, d, d2, fit.max_px, field / DEG);
        assert_true(d <= 0.1 && mis == 0 && valid == 640u * 480u);
        assert_true(d2 <= 0.1 && mis2 == 0 && valid2 == 640u * 480u);
        free(ma);
        free(mb);
    }
}

/* Noisy photos (0.01 mm, 1.7 px) through a distorted lens, FDDLT-photo:
 * the recovered lens in its recovered orientation against the true one,
 * over the view: the calibration's accuracy in pixels. */
typedef struct oriented {
    const fxd_lens *truth;
    const cs_cam *cam;
    const fxd_view *view;
    double M[9];        /* lens ray -> true camera ray */
} oriented;

static int oriented_coord(void *ctx, double u, double v, double *sx, double *sy)
{
    const oriented *o = (const oriented *)ctx;
    double rl[3], r[3];
    int i;
    if (!fxd_view_ray(o->view, u, v, rl))
        return 0;
    for (i = 0; i < 3; i++)
        r[i] = o->M[i * 3] * rl[0] + o->M[i * 3 + 1] * rl[1] + o->M[i * 3 + 2] * rl[2];
    return fxd_lens_project(o->truth, r, sx, sy) && fxd_lens_in_frame(o->truth, *sx, *sy);
}

static void test_lens_export_noisy(void **state)
{
    cs_rng rng = { 21 }, nrng = { 99 };
    double X[CS_POINTS][3], T[9], Rt[9], d;
    cs_cam c[2];
    fxd_lens Lt, Lr;
    fxd_calib_point p[CS_POINTS];
    fxd_calib_result r;
    fxd_calib_error e;
    fxd_calib_lens_opts o;
    fxd_calib_lens_fit fit;
    fxd_calib_camera cam;
    fxd_view view;
    fxd_mapgen_opts mo = fxd_mapgen_opts_default();
    oriented oc;
    uint8_t *ma = NULL, *mb = NULL;
    size_t la = 0, lb = 0;
    unsigned mis, valid;
    int i, j, k;
    (void)state;
    cs_field(&rng, X);
    cs_stations(c, 7.5, 1000);
    true_lens(&Lt, 7.5, 1);
    lens_points(&Lt, &c[0], X, p, &nrng, 0.01);
    assert_int_equal(fxd_calib_solve(p, CS_POINTS, 7.5, FXD_CALIB_FDDLT_PHOTO, NULL, &r, NULL, &e), FXD_OK);
    assert_int_equal(fxd_calib_camera_from(&r.c, &cam), FXD_OK);
    o.pitch = PITCH;
    o.width = 6000;
    o.height = 4000;
    o.cx = 2999.5;
    o.cy = 1999.5;
    o.fov = 2 * (ceil(r.field_max / DEG) + 1) * DEG;
    assert_int_equal(fxd_calib_to_lens(&r.c, &o, &Lr, &fit, &e), FXD_OK);
    /* lens ray -> K's camera ray (turn^T) -> object (R^T) -> true camera (R_true) */
    {
        double cx = cos(fit.turn_x), sx = sin(fit.turn_x), cy = cos(fit.turn_y), sy = sin(fit.turn_y);
        const double turn[9] = { cy, 0, sy, sx * sy, cx, -sx * cy, -cx * sy, sx, cx * cy };
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                double s1 = 0;
                for (k = 0; k < 3; k++)
                    s1 += cam.R[k * 3 + i] * turn[j * 3 + k]; /* R^T turn^T */
                T[i * 3 + j] = s1;
            }
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                double s1 = 0;
                for (k = 0; k < 3; k++)
                    s1 += c[0].R[i * 3 + k] * T[k * 3 + j];
                Rt[i * 3 + j] = s1;
            }
    }
    memcpy(oc.M, Rt, sizeof Rt);
    oc.truth = &Lt;
    oc.cam = &c[0];
    oc.view = &view;
    assert_int_equal(fxd_view_init_perspective_hfov(&view, 640, 480, 80 * DEG), FXD_OK);
    assert_int_equal(fxd_mapgen_build(640, 480, 6000, 4000, oriented_coord, &oc, &mo, &ma, &la), FXD_OK);
    assert_int_equal(fxd_mapgen_lens(&Lr, &view, &mo, &mb, &lb), FXD_OK);
    d = map_diff(ma, la, mb, lb, &mis, &valid);
    print_message("noisy photos (0.01 mm = 1.7 px), FDDLT-photo: rms %.4f mm; the lens fits the "
                  "calibration to %.2f px; the calibrated lens and orientation vs the truth: worst %.2f px "
                  "over an 80 deg view\n", r.rms, fit.max_px, d);
    assert_true(mis == 0 && valid == 640u * 480u);
    assert_true(fit.max_px < 1.0 && d < 6.0);
    free(ma);
    free(mb);

    /* the paper's FDDLT on noisy photos of its own model: K is not f I,
     * and the li-li-tangent lens is still the calibration itself */
    cs_distort(&c[0], 1);
    make_points(&c[0], X, p, &nrng, 0.01);
    assert_int_equal(fxd_calib_solve(p, CS_POINTS, 7.5, FXD_CALIB_FDDLT, NULL, &r, NULL, &e), FXD_OK);
    assert_int_equal(fxd_calib_camera_from(&r.c, &cam), FXD_OK);
    o.fov = 2 * (ceil(r.field_max / DEG) + 1) * DEG;
    assert_int_equal(fxd_calib_to_lens(&r.c, &o, &Lr, &fit, &e), FXD_OK);
    assert_int_equal(Lr.dist.model, FXD_DIST_LI_LI_TANGENT);
    assert_int_equal(Lr.dist.n, 10);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double s1 = 0;
            for (k = 0; k < 3; k++)
                s1 += c[0].R[i * 3 + k] * cam.R[j * 3 + k]; /* R_true R^T */
            oc.M[i * 3 + j] = s1;
        }
    true_tangent_lens(&Lt, &c[0]);
    assert_int_equal(fxd_mapgen_build(640, 480, 6000, 4000, oriented_coord, &oc, &mo, &ma, &la), FXD_OK);
    assert_int_equal(fxd_mapgen_lens(&Lr, &view, &mo, &mb, &lb), FXD_OK);
    d = map_diff(ma, la, mb, lb, &mis, &valid);
    print_message("noisy photos, FDDLT: rms %.4f mm, K/f = [%.5f %.2g %.5f; 0 %.5f %.5f]; the lens "
                  "follows the calibration to %.2g px; the calibrated lens and orientation vs the "
                  "truth: worst %.2f px over an 80 deg view\n", r.rms, cam.cx / 7.5, cam.skew / 7.5,
                  cam.x0 / 7.5, cam.cz / 7.5, cam.z0 / 7.5, fit.max_px, d);
    assert_true(mis == 0 && valid == 640u * 480u);
    assert_true(fit.max_px < 1e-6 && fit.turn_x == 0 && fit.turn_y == 0 && d < 6.0);
    free(ma);
    free(mb);
}

/* ---- Plane measurement ---------------------------------------------------------------- */

typedef struct facade {
    fxd_lens lens;
    fxd_plane_pose pose;
    fxd_plane_segment seg[12];
    double end[12][4];   /* U0 V0 U1 V1 */
    size_t n;
} facade;

/* A 24 x 14 m facade 18 m away, the camera turned 4 deg right and pitched 3
 * deg down; photo points through a 7.5 mm orthographic lens. */
static void make_facade(facade *fc, double noise_px, cs_rng *rng)
{
    static const double ends[12][4] = {
        { -11, -1, -3, -1 }, { 1, -1, 11, -1 }, { -10, 4, 10, 4 }, { -9, 9, -1, 9 },
        { 2, 9, 11, 9 },     { -6, 12, 6, 12 }, { -10, -1, -10, 12 }, { -4, 0, -4, 10 },
        { 0, -1, 0, 12 },    { 5, 1, 5, 11 },   { 10, -1, 10, 12 },  { -8, 2, 7, 11 }
    };
    size_t i;
    int k;
    memset(fc, 0, sizeof *fc);
    assert_int_equal(fxd_lens_init(&fc->lens, FXD_PROJ_ORTHOGRAPHIC, 6000, 4000, 2999.5, 1999.5,
                                   7.5 / PITCH, M_PI), FXD_OK);
    fc->pose.d = 18;
    fc->pose.phi = 4 * DEG;
    fc->pose.omega = -3 * DEG;
    fc->n = 12;
    for (i = 0; i < fc->n; i++) {
        memcpy(fc->end[i], ends[i], sizeof ends[i]);
        fc->seg[i].kind = i < 6 ? FXD_SEG_H : i < 11 ? FXD_SEG_V : FXD_SEG_ANY;
        fc->seg[i].length = hypot(ends[i][2] - ends[i][0], ends[i][3] - ends[i][1]);
        for (k = 0; k < 2; k++) {
            double ray[3], sx, sy, *out = k ? fc->seg[i].b : fc->seg[i].a;
            assert_int_equal(fxd_plane_ray(&fc->pose, ends[i][2 * k], ends[i][2 * k + 1], ray), FXD_OK);
            assert_true(fxd_lens_project(&fc->lens, ray, &sx, &sy));
            assert_true(fxd_lens_in_frame(&fc->lens, sx, sy));
            if (rng) {
                sx += noise_px * cs_gauss(rng);
                sy += noise_px * cs_gauss(rng);
            }
            assert_true(fxd_lens_unproject(&fc->lens, sx, sy, out));
        }
    }
}

static void test_plane(void **state)
{
    facade fc;
    fxd_plane_result r;
    fxd_calib_error e;
    double resid[12], U, V, ray[3];
    cs_rng rng = { 77 };
    size_t i;
    (void)state;
    /* the geometry: the ray through the plane's origin is its normal */
    fc.pose.d = 10;
    fc.pose.phi = 0.1;
    fc.pose.omega = -0.2;
    assert_int_equal(fxd_plane_ray(&fc.pose, 0, 0, ray), FXD_OK);
    /* R^T (0, 0, 1), R = Ry(phi) Rx(omega): (-sin phi, cos phi sin omega, cos phi cos omega) */
    ASSERT_NEAR(ray[0], -sin(0.1), 1e-15);
    ASSERT_NEAR(ray[1], cos(0.1) * sin(-0.2), 1e-15);
    ASSERT_NEAR(ray[2], cos(0.1) * cos(-0.2), 1e-15);
    assert_int_equal(fxd_plane_point(&fc.pose, ray, &U, &V), FXD_OK);
    ASSERT_NEAR(U, 0, 1e-12);
    ASSERT_NEAR(V, 0, 1e-12);
    {
        /* omega > 0: the axis looks up, so it meets the plane above its origin */
        double axis[3] = { 0, 0, 1 };
        fc.pose.phi = 0;
        fc.pose.omega = 5 * DEG;
        assert_int_equal(fxd_plane_point(&fc.pose, axis, &U, &V), FXD_OK);
        ASSERT_NEAR(V, 10 * tan(5 * DEG), 1e-12);
        ASSERT_NEAR(U, 0, 1e-12);
        fc.pose.phi = 5 * DEG;
        fc.pose.omega = 0;
        assert_int_equal(fxd_plane_point(&fc.pose, axis, &U, &V), FXD_OK);
        ASSERT_NEAR(U, 10 * tan(5 * DEG), 1e-12); /* phi > 0: turned right */
        axis[2] = -1;
        assert_int_equal(fxd_plane_point(&fc.pose, axis, &U, &V), FXD_E_MODEL);
    }
    /* exact */
    make_facade(&fc, 0, NULL);
    assert_int_equal(fxd_plane_solve(fc.seg, fc.n, &r, resid, &e), FXD_OK);
    ASSERT_NEAR(r.pose.d, 18, 1e-9);
    ASSERT_NEAR(r.pose.phi, 4 * DEG, 1e-10);
    ASSERT_NEAR(r.pose.omega, -3 * DEG, 1e-10);
    assert_true(r.rms < 1e-9);
    for (i = 0; i < fc.n; i++) {
        assert_int_equal(fxd_plane_point(&r.pose, fc.seg[i].a, &U, &V), FXD_OK);
        ASSERT_NEAR(U, fc.end[i][0], 1e-8);
        ASSERT_NEAR(V, fc.end[i][1], 1e-8);
    }
    /* 0.5 px noise: close, and the errors are estimated */
    make_facade(&fc, 0.5, &rng);
    assert_int_equal(fxd_plane_solve(fc.seg, fc.n, &r, resid, &e), FXD_OK);
    print_message("plane with 0.5 px noise: d %.4f m (+- %.4f), phi %.3f deg (+- %.3f), omega %.3f deg "
                  "(+- %.3f), rms %.4f m\n", r.pose.d, r.sigma[0], r.pose.phi / DEG, r.sigma[1] / DEG,
                  r.pose.omega / DEG, r.sigma[2] / DEG, r.rms);
    ASSERT_NEAR(r.pose.d, 18, 0.1);
    ASSERT_NEAR(r.pose.phi, 4 * DEG, 1 * DEG);
    ASSERT_NEAR(r.pose.omega, -3 * DEG, 1 * DEG);
    assert_true(r.sigma[0] > 0 && r.sigma[1] > 0 && r.sigma[2] > 0 && r.rms > 0);
    /* degenerate */
    make_facade(&fc, 0, NULL);
    assert_int_equal(fxd_plane_solve(fc.seg, 2, &r, NULL, &e), FXD_E_MODEL);
    assert_non_null(strstr(e.message, "at least 3"));
    {
        fxd_plane_segment same[4];
        for (i = 0; i < 4; i++)
            same[i] = fc.seg[0];
        assert_int_equal(fxd_plane_solve(same, 4, &r, NULL, &e), FXD_E_MODEL);
        assert_non_null(strstr(e.message, "determine"));
        same[2].length = 0;
        assert_int_equal(fxd_plane_solve(same, 4, &r, NULL, &e), FXD_E_MODEL);
        assert_int_equal(e.index, 2);
        same[2] = fc.seg[0];
        memcpy(same[1].b, same[1].a, sizeof same[1].a);
        assert_int_equal(fxd_plane_solve(same, 4, &r, NULL, &e), FXD_E_MODEL);
        assert_int_equal(e.index, 1);
        same[1] = fc.seg[0];
        same[3].a[2] = -1; /* looking away */
        same[3].a[0] = same[3].a[1] = 0;
        assert_int_equal(fxd_plane_solve(same, 4, &r, NULL, &e), FXD_E_MODEL);
        assert_int_equal(e.index, 3);
        same[3].a[0] = NAN;
        assert_int_equal(fxd_plane_solve(same, 4, &r, NULL, &e), FXD_E_MODEL);
    }
}

/* The rectified view: a plane point's output pixel reads its photo pixel. */
static void test_plane_map(void **state)
{
    facade fc;
    fxd_plane_view pv;
    fxd_mapgen_opts mo = fxd_mapgen_opts_default();
    uint8_t *buf = NULL;
    size_t len = 0, i;
    fxd_map map;
    uint32_t valid = 0, x, y;
    (void)state;
    make_facade(&fc, 0, NULL);
    pv.lens = &fc.lens;
    pv.pose = fc.pose;
    pv.u0 = -12;
    pv.v0 = 13;
    pv.step = 0.04; /* 1:200 at 0.2 mm pixels */
    assert_int_equal(fxd_mapgen_build(600, 400, 6000, 4000, fxd_plane_view_coord, &pv, &mo, &buf, &len),
                     FXD_OK);
    assert_int_equal(fxd_map_open(&map, buf, len), FXD_OK);
    for (i = 0; i < fc.n; i++) {
        double u = (fc.end[i][0] - pv.u0) / pv.step - 0.5, v = (pv.v0 - fc.end[i][1]) / pv.step - 0.5;
        double sx, sy, ray[3], ex, ey;
        assert_true(fxd_plane_view_coord(&pv, u, v, &sx, &sy));
        assert_int_equal(fxd_plane_ray(&fc.pose, fc.end[i][0], fc.end[i][1], ray), FXD_OK);
        assert_true(fxd_lens_project(&fc.lens, ray, &ex, &ey));
        ASSERT_NEAR(sx, ex, 1e-6);
        ASSERT_NEAR(sy, ey, 1e-6);
    }
    for (y = 0; y < map.out_height; y++)
        for (x = 0; x < map.out_width; x++) {
            const uint8_t *p = map.full.entries + y * map.full.row_bytes + x * map.full.entry_size;
            valid += !(p[0] == 0xFF && p[1] == 0xFF && p[2] == 0xFF && p[3] == 0xFF);
        }
    assert_true(valid == 600u * 400u); /* the facade is in view */
    free(buf);
}

/* ---- CSV tables --------------------------------------------------------------------------- */

static int parse_csv(const char *t, fxd_calib_csv *c, fxd_text_error *e)
{
    return fxd_calib_csv_parse(t, strlen(t), c, e);
}

static void test_csv_points(void **state)
{
    fxd_calib_csv c;
    fxd_text_error e;
    const char *t =
        "\xEF\xBB\xBF# a control field\r\n"
        "# units: object=mm image=mm pitch=0.006\r\n"
        "\r\n"
        "id, X, Y, Z, x, z, role\r\n"
        "P01,-2000.5,3000,500,-3.2561,1.0023,control\r\n"
        "P02, 1e3 , 4000.25 , -0.5e2 , .5, -1.,check\r\n"
        "P-3.a,0,5000,0,0,0,\n";
    (void)state;
    assert_int_equal(parse_csv(t, &c, &e), FXD_OK);
    assert_int_equal(c.kind, FXD_CSV_POINTS);
    assert_int_equal(c.n, 3);
    assert_int_equal(c.units.image, FXD_IMAGE_UNIT_MM);
    assert_int_equal(c.units.object, FXD_OBJECT_UNIT_MM);
    assert_true(c.units.pitch == 0.006);
    assert_int_equal(c.units.line, 2);
    assert_string_equal(c.rows[0].id, "P01");
    assert_int_equal(c.rows[0].line, 5);
    assert_true(c.rows[0].v[0] == -2000.5 && c.rows[0].v[3] == -3.2561 && c.rows[0].v[4] == 1.0023);
    assert_int_equal(c.rows[0].tag, FXD_ROLE_CONTROL);
    assert_true(c.rows[1].v[0] == 1000 && c.rows[1].v[2] == -50 && c.rows[1].v[3] == 0.5 && c.rows[1].v[4] == -1);
    assert_int_equal(c.rows[1].tag, FXD_ROLE_CHECK);
    assert_string_equal(c.rows[2].id, "P-3.a");
    assert_int_equal(c.rows[2].tag, FXD_ROLE_ANY);
    fxd_calib_csv_free(&c);
    /* without the role column, in pixels from the corner, object in metres */
    assert_int_equal(parse_csv("# units: image=px object=m origin=corner\nid,X,Y,Z,x,z\na,1,2,3,4,5\n",
                               &c, &e), FXD_OK);
    assert_int_equal(c.units.origin, FXD_ORIGIN_CORNER);
    assert_int_equal(c.units.object, FXD_OBJECT_UNIT_M);
    assert_true(fxd_calib_object_unit_metres(c.units.object) == 1.0);
    fxd_calib_csv_free(&c);
}

static void test_csv_other_kinds(void **state)
{
    fxd_calib_csv c;
    fxd_text_error e;
    (void)state;
    assert_int_equal(parse_csv("# units: object=m image=px\nid,kind,length,x1,z1,x2,z2\n"
                               "w1,h,12.5,-100,20,300,22\nw2,v,3,0,0,1,200\nd,any,1,0,0,5,5\n", &c, &e), FXD_OK);
    assert_int_equal(c.kind, FXD_CSV_SEGMENTS);
    assert_int_equal(c.n, 3);
    assert_int_equal(c.rows[0].tag, FXD_SEG_H);
    assert_int_equal(c.rows[1].tag, FXD_SEG_V);
    assert_int_equal(c.rows[2].tag, FXD_SEG_ANY);
    assert_true(c.rows[0].v[0] == 12.5 && c.rows[0].v[4] == 22);
    fxd_calib_csv_free(&c);
    assert_int_equal(parse_csv("# units: image=px\nid,x1,z1,x2,z2\nq,1,2,3,4\n", &c, &e), FXD_OK);
    assert_int_equal(c.kind, FXD_CSV_MATCHES);
    assert_true(c.rows[0].v[3] == 4);
    fxd_calib_csv_free(&c);
}

static void test_csv_errors(void **state)
{
    static const struct {
        const char *text;
        int status;
        unsigned line;
        const char *msg;
    } cases[] = {
        { "id,X,Y,Z,x,z\na,1,2,3,4,5\n", FXD_E_PARSE, 2, "no '# units:' line" },
        { "# units: object=mm\nid,X,Y,Z,x,z\na,1,2,3,4,5\n", FXD_E_PARSE, 1, "image=px or image=mm is missing" },
        { "# units: image=px\nid,X,Y,Z,x,z\na,1,2,3,4,5\n", FXD_E_PARSE, 1, "object=mm, cm or m is missing" },
        { "# units: object=ft image=px\n", FXD_E_PARSE, 1, "object unit 'object=ft'" },
        { "# units: object=mm image=in\n", FXD_E_PARSE, 1, "image unit" },
        { "# units: object=mm image=mm pitch=-1\n", FXD_E_MODEL, 1, "pitch" },
        { "# units: object=mm image=mm pitch=abc\n", FXD_E_PARSE, 1, "not a number" },
        { "# units: object=mm image=px colour=red\n", FXD_E_PARSE, 1, "unknown key" },
        { "# units: object=mm image=px image=mm\n", FXD_E_PARSE, 1, "given twice" },
        { "# units: object=mm image=mm origin=corner\n", FXD_E_PARSE, 1, "origin=corner needs image=px" },
        { "# units: object=mm image=px\n# units: object=m image=px\n", FXD_E_PARSE, 2, "second units line" },
        { "# units: object=mm image=px\nid,X,Y,Z\n", FXD_E_PARSE, 2, "not a header row" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\n", FXD_E_PARSE, 2, "no data rows" },
        { "# units: object=mm image=px\n", FXD_E_PARSE, 1, "no header row" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,4\n", FXD_E_PARSE, 3, "5 fields, the header has 6" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,4,5,6,7,8,9\n", FXD_E_PARSE, 3, "more than" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,4,5\nb,1,two,3,4,5\n", FXD_E_PARSE, 4,
          "column Y: 'two' is not a number" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,nan,4,5\n", FXD_E_PARSE, 3, "column Z: 'nan'" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,inf,5\n", FXD_E_PARSE, 3, "column x" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,4,1e999\n", FXD_E_MODEL, 3, "beyond" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,4,2e9\n", FXD_E_MODEL, 3, "beyond" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,4,0x10\n", FXD_E_PARSE, 3, "not a number" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,,5\n", FXD_E_PARSE, 3, "column x is empty" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\n,1,2,3,4,5\n", FXD_E_PARSE, 3, "empty id" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na b,1,2,3,4,5\n", FXD_E_PARSE, 3, "only letters" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\nabcdefghijklmnopqrstuvwxyz0123456,1,2,3,4,5\n", FXD_E_PARSE,
          3, "longer than 31" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,4,5\nb,1,2,3,4,5\na,1,2,3,4,5\n", FXD_E_PARSE, 5,
          "duplicate id 'a' (first on line 3)" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z,role\na,1,2,3,4,5,maybe\n", FXD_E_PARSE, 3, "role 'maybe'" },
        { "# units: object=mm image=px\nid,kind,length,x1,z1,x2,z2\na,d,1,2,3,4,5\n", FXD_E_PARSE, 3, "kind 'd'" },
        { "# units: object=mm image=px\nid,kind,length,x1,z1,x2,z2\na,h,0,2,3,4,5\n", FXD_E_MODEL, 3,
          "length must be above 0" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,4,5\x01\n", FXD_E_PARSE, 3, "control byte 0x01" },
        { "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,4,5\n\x7F\n", FXD_E_PARSE, 4, "control byte 0x7F" },
    };
    unsigned i;
    (void)state;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        fxd_calib_csv c;
        fxd_text_error e;
        int st = parse_csv(cases[i].text, &c, &e);
        if (st != cases[i].status || e.line != cases[i].line || !strstr(e.message, cases[i].msg))
            print_error("case %u: status %d line %u '%s' (wanted %d, %u, '%s')\n", i, st, e.line,
                        e.message, cases[i].status, cases[i].line, cases[i].msg);
        assert_int_equal(st, cases[i].status);
        assert_int_equal(e.status, st);
        assert_int_equal(e.line, cases[i].line);
        assert_non_null(strstr(e.message, cases[i].msg));
        assert_null(c.rows);
        assert_int_equal(c.n, 0);
    }
    /* a line that is too long, and a file that is */
    {
        char *big = malloc(FXD_CALIB_CSV_MAX_LEN + 2);
        fxd_calib_csv c;
        fxd_text_error e;
        assert_non_null(big);
        strcpy(big, "# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,4,5");
        memset(big + strlen(big), '0', 2000);
        big[strlen("# units: object=mm image=px\nid,X,Y,Z,x,z\na,1,2,3,4,5") + 2000] = 0;
        assert_int_equal(parse_csv(big, &c, &e), FXD_E_PARSE);
        assert_int_equal(e.line, 3);
        assert_non_null(strstr(e.message, "longer than 1024"));
        assert_int_equal(fxd_calib_csv_parse(big, FXD_CALIB_CSV_MAX_LEN + 1, &c, &e), FXD_E_PARSE);
        assert_int_equal(e.line, 0);
        free(big);
    }
    {
        fxd_calib_csv c;
        assert_int_equal(fxd_calib_csv_parse(NULL, 0, &c, NULL), FXD_E_ARG);
        assert_int_equal(fxd_calib_csv_parse("", 0, NULL, NULL), FXD_E_ARG);
    }
}

/* ---- Coefficient files ---------------------------------------------------------------------- */

static void test_coeffs_file(void **state)
{
    cs_cam c[2];
    fxd_calib_coeffs_file cf, back;
    fxd_text_error e;
    char *t = NULL;
    size_t len = 0;
    int i;
    (void)state;
    cs_stations(c, 7.5, 1000);
    cs_distort(&c[0], 1);
    memset(&cf, 0, sizeof cf);
    cf.c.method = FXD_CALIB_FDDLT;
    cf.c.f = 7.5;
    cf.c.depth_sign = cs_cam_l(&c[0], cf.c.l);
    memcpy(cf.c.dist, c[0].dist, sizeof cf.c.dist);
    cf.image = FXD_IMAGE_UNIT_MM;
    cf.object = FXD_OBJECT_UNIT_MM;
    cf.pitch = 0.006;
    cf.width = 6000;
    cf.height = 4000;
    cf.points = 60;
    cf.rms = 0.0101;
    assert_int_equal(fxd_calib_coeffs_write(&cf, &t, &len), FXD_OK);
    assert_int_equal(strlen(t), len);
    assert_int_equal(fxd_calib_coeffs_parse(t, len, &back, &e), FXD_OK);
    assert_int_equal(back.c.method, FXD_CALIB_FDDLT);
    assert_true(back.c.f == 7.5 && back.pitch == 0.006 && back.width == 6000 && back.height == 4000);
    assert_int_equal(back.c.depth_sign, cf.c.depth_sign);
    for (i = 0; i < 11; i++)
        assert_true(back.c.l[i] == cf.c.l[i]); /* bit for bit */
    for (i = 0; i < 5; i++)
        assert_true(back.c.dist[i] == cf.c.dist[i]);
    assert_true(back.rms == 0.0101 && back.points == 60);
    free(t);
    /* the minimal form */
    {
        const char *m = "fxdcoeffs: 1\nmethod: fdlt\nimage_unit: px\nobject_unit: m\nfocal: 1250\n"
                        "l = 1 0 0 0, 0 0 1 0 0 1 0   # comment\n";
        assert_int_equal(fxd_calib_coeffs_parse(m, strlen(m), &back, &e), FXD_OK);
        assert_int_equal(back.c.depth_sign, 1);
        assert_true(back.rms == -1 && back.pitch == 0 && back.width == 0);
    }
    /* errors with their lines */
    {
        static const struct {
            const char *text;
            unsigned line;
            const char *msg;
        } bad[] = {
            { "method: fdlt\n", 1, "first key must be 'fxdcoeffs: 1'" },
            { "fxdcoeffs: 2\n", 1, "version 2" },
            { "fxdcoeffs: 1\nmethod: dlt\n", 2, "method: 'dlt'" },
            { "fxdcoeffs: 1\nmethod: fdlt\nmethod: fdlt\n", 3, "duplicate key 'method' (first on line 2)" },
            { "fxdcoeffs: 1\ncolour: red\n", 2, "unknown key 'colour'" },
            { "fxdcoeffs: 1\nfocal: -7\n", 2, "focal must be above 0" },
            { "fxdcoeffs: 1\nl: 1 2 3\n", 2, "l takes 11 numbers, not 3" },
            { "fxdcoeffs: 1\nl: 1 2 3 4 5 6 7 8 9 10 11 12\n", 2, "more than 11" },
            { "fxdcoeffs: 1\nl: 1 2 3 4 5 6 7 8 9 10 nan\n", 2, "'nan' is not a number" },
            { "fxdcoeffs: 1\ndepth_sign: 0\n", 2, "depth_sign" },
            { "fxdcoeffs: 1\nimage_size: 0x10\n", 2, "image_size" },
            { "fxdcoeffs: 1\nmethod: fdlt\nimage_unit: px\nobject_unit: m\nfocal: 1\n", 5, "missing key 'l'" },
            { "fxdcoeffs: 1\nmethod: fddlt\nimage_unit: px\nobject_unit: m\nfocal: 1\nl: 1 0 0 0 0 0 1 0 0 1 0\n",
              2, "needs 'distortion" },
            { "fxdcoeffs: 1\nmethod: fdlt\nimage_unit: px\nobject_unit: m\nfocal: 1\nl: 1 0 0 0 0 0 1 0 0 1 0\n"
              "distortion: 0 0 0 0 0\n", 7, "no distortion" },
            { "fxdcoeffs: 1\nmethod: fdlt\nimage_unit: px\nobject_unit: m\nfocal: 1\nl: 0 0 0 0 0 0 0 0 0 0 0\n",
              6, "do not describe a camera" },
            { "fxdcoeffs: 1\nfocal 7\n", 2, "expected 'key: value'" },
        };
        unsigned k;
        for (k = 0; k < sizeof bad / sizeof bad[0]; k++) {
            int st = fxd_calib_coeffs_parse(bad[k].text, strlen(bad[k].text), &back, &e);
            if (st == FXD_OK || e.line != bad[k].line || !strstr(e.message, bad[k].msg))
                print_error("case %u: status %d line %u '%s'\n", k, st, e.line, e.message);
            assert_true(st < 0);
            assert_int_equal(e.line, bad[k].line);
            assert_non_null(strstr(e.message, bad[k].msg));
        }
    }
    /* the writer refuses what the reader would */
    cf.c.f = -1;
    assert_int_equal(fxd_calib_coeffs_write(&cf, &t, &len), FXD_E_MODEL);
    cf.c.f = 7.5;
    cf.object = FXD_OBJECT_UNIT_NONE;
    assert_int_equal(fxd_calib_coeffs_write(&cf, &t, &len), FXD_E_MODEL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere),
        cmocka_unit_test(test_principal_point),
        cmocka_unit_test(test_project_is_the_model),
        cmocka_unit_test(test_exact_fdlt),
        cmocka_unit_test(test_exact_fddlt),
        cmocka_unit_test(test_exact_fddlt_photo),
        cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_table1),
        cmocka_unit_test(test_table1_lens),
        cmocka_unit_test(test_intersect),
        cmocka_unit_test(test_tangent_lens_is_the_model),
        cmocka_unit_test(test_lens_export),
        cmocka_unit_test(test_lens_export_noisy),
        cmocka_unit_test(test_plane),
        cmocka_unit_test(test_plane_map),
        cmocka_unit_test(test_csv_points),
        cmocka_unit_test(test_csv_other_kinds),
        cmocka_unit_test(test_csv_errors),
        cmocka_unit_test(test_coeffs_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
