/*
 * test_model.c - projections, lens, view, quantisation, map building and
 * the synthetic scene (src/model).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/mapfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

#include "common/check.h"

/* |a - b| <= tol, printing both values on failure. */

static const fxd_projection all_proj[5] = {
    FXD_PROJ_EQUIDISTANT, FXD_PROJ_EQUISOLID, FXD_PROJ_STEREOGRAPHIC,
    FXD_PROJ_ORTHOGRAPHIC, FXD_PROJ_RECTILINEAR
};

static uint32_t rd16(const uint8_t *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8; }
static uint32_t rd24(const uint8_t *p) { return rd16(p) | (uint32_t)p[2] << 16; }
static uint32_t rd32(const uint8_t *p) { return rd24(p) | (uint32_t)p[3] << 24; }

/* ---- Projections ------------------------------------------------------- */

static void test_projection_names(void **state)
{
    unsigned i;
    (void)state;
    for (i = 0; i < 5; i++)
        assert_int_equal(fxd_projection_from_name(fxd_projection_name(all_proj[i])), (int)all_proj[i]);
    assert_string_equal(fxd_projection_name(FXD_PROJ_EQUISOLID), "equisolid");
    assert_int_equal(fxd_projection_from_name("fisheye"), -1);
    assert_int_equal(fxd_projection_from_name(NULL), -1);
    ASSERT_NEAR(fxd_projection_max_theta(FXD_PROJ_EQUIDISTANT), M_PI, 0);
    ASSERT_NEAR(fxd_projection_max_theta(FXD_PROJ_EQUISOLID), M_PI, 0);
    ASSERT_NEAR(fxd_projection_max_theta(FXD_PROJ_ORTHOGRAPHIC), M_PI / 2, 0);
    assert_true(fxd_projection_max_theta(FXD_PROJ_STEREOGRAPHIC) < M_PI);
    assert_true(fxd_projection_max_theta(FXD_PROJ_STEREOGRAPHIC) > M_PI - 1e-3);
    assert_true(fxd_projection_max_theta(FXD_PROJ_RECTILINEAR) < M_PI / 2);
    assert_true(fxd_projection_max_theta(FXD_PROJ_RECTILINEAR) > M_PI / 2 - 1e-3);
}

/* theta -> r -> theta and r -> theta -> r on a dense grid of each domain. */
static void test_projection_roundtrip(void **state)
{
    static const double fs[3] = { 1.0, 611.15, 1e4 };
    unsigned i, k, n = 20000;
    (void)state;
    for (i = 0; i < 5; i++) {
        fxd_projection p = all_proj[i];
        double tmax = fxd_projection_max_theta(p);
        if (p == FXD_PROJ_ORTHOGRAPHIC)
            tmax = M_PI / 2 - 1e-6; /* theta(r) is ill-conditioned at the rim */
        for (k = 0; k < 3; k++) {
            double f = fs[k], rmax = fxd_projection_forward(p, f, tmax);
            unsigned j;
            for (j = 0; j <= n; j++) {
                double th = tmax * j / n, th2 = -1, r = fxd_projection_forward(p, f, th), r2;
                assert_true(r >= 0);
                assert_int_equal(fxd_projection_inverse(p, f, r, &th2), FXD_OK);
                ASSERT_NEAR(th2, th, 1e-9 * th + 1e-300);
                r = rmax * j / n;
                assert_int_equal(fxd_projection_inverse(p, f, r, &th2), FXD_OK);
                r2 = fxd_projection_forward(p, f, th2);
                ASSERT_NEAR(r2, r, 1e-9 * r + 1e-300);
            }
        }
    }
}

static void test_projection_known(void **state)
{
    double R = 960, f = 2 * R / M_PI, th = -1;
    unsigned i;
    (void)state;
    ASSERT_NEAR(fxd_projection_forward(FXD_PROJ_EQUIDISTANT, f, M_PI / 2), R, 1e-9);
    ASSERT_NEAR(fxd_projection_forward(FXD_PROJ_EQUIDISTANT, 100, 0.3), 30, 1e-12);
    ASSERT_NEAR(fxd_projection_forward(FXD_PROJ_EQUISOLID, 100, M_PI / 2), 100 * sqrt(2.0), 1e-9);
    ASSERT_NEAR(fxd_projection_forward(FXD_PROJ_EQUISOLID, 100, M_PI), 200, 1e-9);
    ASSERT_NEAR(fxd_projection_forward(FXD_PROJ_STEREOGRAPHIC, 100, M_PI / 2), 200, 1e-9);
    ASSERT_NEAR(fxd_projection_forward(FXD_PROJ_ORTHOGRAPHIC, 100, M_PI / 2), 100, 1e-9);
    ASSERT_NEAR(fxd_projection_forward(FXD_PROJ_ORTHOGRAPHIC, 100, M_PI / 6), 50, 1e-9);
    ASSERT_NEAR(fxd_projection_forward(FXD_PROJ_RECTILINEAR, 100, M_PI / 4), 100, 1e-9);
    for (i = 0; i < 5; i++) {
        ASSERT_NEAR(fxd_projection_forward(all_proj[i], 100, 0), 0, 0);
        assert_int_equal(fxd_projection_inverse(all_proj[i], 100, 0, &th), FXD_OK);
        ASSERT_NEAR(th, 0, 0);
    }
    /* The largest radius inverts to the largest angle. */
    assert_int_equal(fxd_projection_inverse(FXD_PROJ_EQUIDISTANT, f, f * M_PI, &th), FXD_OK);
    ASSERT_NEAR(th, M_PI, 1e-12);
    assert_int_equal(fxd_projection_inverse(FXD_PROJ_ORTHOGRAPHIC, 100, 100, &th), FXD_OK);
    ASSERT_NEAR(th, M_PI / 2, 1e-12);
}

static void test_projection_invalid(void **state)
{
    double th = 0;
    unsigned i;
    (void)state;
    for (i = 0; i < 5; i++) {
        assert_int_equal(fxd_projection_inverse(all_proj[i], 100, -1e-9, &th), FXD_E_MODEL);
        assert_int_equal(fxd_projection_inverse(all_proj[i], 0, 10, &th), FXD_E_MODEL);
        assert_int_equal(fxd_projection_inverse(all_proj[i], -5, 10, &th), FXD_E_MODEL);
        assert_int_equal(fxd_projection_inverse(all_proj[i], 100, NAN, &th), FXD_E_MODEL);
        assert_int_equal(fxd_projection_inverse(all_proj[i], 100, INFINITY, &th), FXD_E_MODEL);
        assert_int_equal(fxd_projection_inverse(all_proj[i], 100, 1, NULL), FXD_E_ARG);
        assert_true(fxd_projection_forward(all_proj[i], 100, -0.1) < 0);
        assert_true(fxd_projection_forward(all_proj[i], 0, 0.1) < 0);
        assert_true(fxd_projection_forward(all_proj[i], 100,
                                           fxd_projection_max_theta(all_proj[i]) + 1e-3) < 0);
    }
    assert_int_equal(fxd_projection_inverse(FXD_PROJ_EQUIDISTANT, 100, 100 * M_PI * 1.000001, &th), FXD_E_MODEL);
    assert_int_equal(fxd_projection_inverse(FXD_PROJ_EQUISOLID, 100, 200.001, &th), FXD_E_MODEL);
    assert_int_equal(fxd_projection_inverse(FXD_PROJ_ORTHOGRAPHIC, 100, 100.001, &th), FXD_E_MODEL);
    assert_int_equal(fxd_projection_inverse(FXD_PROJ_RECTILINEAR, 100, 1e12, &th), FXD_E_MODEL);
    assert_int_equal(fxd_projection_inverse((fxd_projection)9, 100, 1, &th), FXD_E_MODEL);
    /* Stereographic and rectilinear have no largest radius short of their pole. */
    assert_int_equal(fxd_projection_inverse(FXD_PROJ_STEREOGRAPHIC, 100, 1e5, &th), FXD_OK);
    assert_int_equal(fxd_projection_inverse(FXD_PROJ_RECTILINEAR, 100, 1e5, &th), FXD_OK);
}

/* ---- Lens -------------------------------------------------------------- */

static void test_lens_init(void **state)
{
    fxd_lens L;
    (void)state;
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 640, 480, 319.5, 239.5, 200, M_PI), FXD_OK);
    assert_int_equal(L.proj, FXD_PROJ_EQUIDISTANT);
    assert_int_equal(L.width, 640);
    assert_int_equal(L.height, 480);
    ASSERT_NEAR(L.f, 200, 0);
    ASSERT_NEAR(L.cx, 319.5, 0);
    ASSERT_NEAR(L.fov, M_PI, 0);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 640, 480, 0, 0, 0, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 640, 480, 0, 0, -1, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 640, 480, 0, 0, 100, 0), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 640, 480, 0, 0, 100, NAN), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 0, 480, 0, 0, 100, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 640, 0, 0, 0, 100, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 640, 480, NAN, 0, 100, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 640, 480, 0, 0, 100, 2 * M_PI + 1e-9), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 640, 480, 0, 0, 100, 2 * M_PI), FXD_OK);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_ORTHOGRAPHIC, 640, 480, 0, 0, 100, M_PI), FXD_OK);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_ORTHOGRAPHIC, 640, 480, 0, 0, 100, M_PI + 1e-9), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_RECTILINEAR, 640, 480, 0, 0, 100, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_STEREOGRAPHIC, 640, 480, 0, 0, 100, 2 * M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init(&L, (fxd_projection)7, 640, 480, 0, 0, 100, 1), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init(NULL, FXD_PROJ_EQUIDISTANT, 640, 480, 0, 0, 100, 1), FXD_E_ARG);
}

static void test_lens_init_circle(void **state)
{
    fxd_lens L;
    double R = 960, sx = 0, sy = 0, ray[3];
    unsigned i;
    (void)state;
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1920, 1920, 959.5, 959.5, R, M_PI), FXD_OK);
    ASSERT_NEAR(L.f, 2 * R / M_PI, 1e-9);
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUISOLID, 1920, 1920, 959.5, 959.5, R, M_PI), FXD_OK);
    ASSERT_NEAR(L.f, R / sqrt(2.0), 1e-9);
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_RECTILINEAR, 1920, 1920, 959.5, 959.5, R, M_PI / 2), FXD_OK);
    ASSERT_NEAR(L.f, R, 1e-9);
    /* For every projection the field edge lands on the circle. */
    for (i = 0; i < 5; i++) {
        double fov = all_proj[i] == FXD_PROJ_RECTILINEAR ? 100 * DEG : all_proj[i] == FXD_PROJ_ORTHOGRAPHIC ? M_PI : 200 * DEG;
        double half = fov / 2;
        assert_int_equal(fxd_lens_init_circle(&L, all_proj[i], 1920, 1920, 959.5, 959.5, R, fov), FXD_OK);
        ray[0] = sin(half);
        ray[1] = 0;
        ray[2] = cos(half);
        assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 1);
        ASSERT_NEAR(sx, 959.5 + R, 1e-7);
        ASSERT_NEAR(sy, 959.5, 1e-9);
    }
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1920, 1920, 959.5, 959.5, 0, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1920, 1920, 959.5, 959.5, 960, 0), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_ORTHOGRAPHIC, 1920, 1920, 959.5, 959.5, 960, 181 * DEG), FXD_E_MODEL);
    assert_int_equal(fxd_lens_init_circle(NULL, FXD_PROJ_EQUIDISTANT, 1920, 1920, 0, 0, 960, M_PI), FXD_E_ARG);
}

static void test_lens_project_known(void **state)
{
    fxd_lens L;
    double R = 960, c = 959.5, sx = -1, sy = -1, ray[3];
    const double axis[3] = { 0, 0, 1 }, right[3] = { 1, 0, 0 }, down[3] = { 0, 1, 0 };
    const double behind[3] = { 0.1, 0, -1 }, zero[3] = { 0, 0, 0 }, bad[3] = { NAN, 0, 1 };
    (void)state;
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1920, 1920, c, c, R, M_PI), FXD_OK);
    assert_int_equal(fxd_lens_project(&L, axis, &sx, &sy), 1);
    ASSERT_NEAR(sx, c, 0);
    ASSERT_NEAR(sy, c, 0);
    assert_int_equal(fxd_lens_project(&L, right, &sx, &sy), 1);
    ASSERT_NEAR(sx, c + R, 1e-9);
    ASSERT_NEAR(sy, c, 1e-9);
    assert_int_equal(fxd_lens_project(&L, down, &sx, &sy), 1);
    ASSERT_NEAR(sx, c, 1e-9);
    ASSERT_NEAR(sy, c + R, 1e-9);
    /* 45 degrees up-left, any length */
    ray[0] = -3;
    ray[1] = -3;
    ray[2] = 3 * sqrt(2.0);
    assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 1);
    ASSERT_NEAR(sx, c - R / 2 / sqrt(2.0), 1e-9);
    ASSERT_NEAR(sy, c - R / 2 / sqrt(2.0), 1e-9);
    assert_int_equal(fxd_lens_project(&L, behind, &sx, &sy), 0);
    assert_int_equal(fxd_lens_project(&L, zero, &sx, &sy), 0);
    assert_int_equal(fxd_lens_project(&L, bad, &sx, &sy), 0);
    /* A 220 degree lens sees 20 degrees behind the sensor plane. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1920, 1920, c, c, R, 220 * DEG), FXD_OK);
    ray[0] = cos(15 * DEG);
    ray[1] = 0;
    ray[2] = -sin(15 * DEG);
    assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 1);
    ASSERT_NEAR(sx, c + L.f * 105 * DEG, 1e-9);
    ray[2] = -sin(21 * DEG);
    ray[0] = cos(21 * DEG);
    assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 0);
    /* The field edge is sharp: 1e-9 rad beyond fov/2 is out. */
    ray[0] = sin(110 * DEG);
    ray[2] = cos(110 * DEG);
    assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 1);
    ASSERT_NEAR(sx, c + R, 1e-9);
    ray[0] = sin(110 * DEG + 1e-9);
    ray[2] = cos(110 * DEG + 1e-9);
    assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 0);
    /* Unprojecting the circle point gives the ray back. */
    assert_int_equal(fxd_lens_unproject(&L, c + L.f * 105 * DEG, c, ray), 1);
    ASSERT_NEAR(ray[0], cos(15 * DEG), 1e-12);
    ASSERT_NEAR(ray[1], 0, 1e-12);
    ASSERT_NEAR(ray[2], -sin(15 * DEG), 1e-12);
    assert_int_equal(fxd_lens_unproject(&L, c, c, ray), 1);
    ASSERT_NEAR(ray[0], 0, 0);
    ASSERT_NEAR(ray[1], 0, 0);
    ASSERT_NEAR(ray[2], 1, 0);
    assert_int_equal(fxd_lens_unproject(&L, c + L.f * 111 * DEG, c, ray), 0);
}

/* Image point -> ray -> image point, and ray -> point -> ray, for each projection. */
static void test_lens_roundtrip(void **state)
{
    unsigned i, a, b, n = 40;
    (void)state;
    for (i = 0; i < 5; i++) {
        fxd_lens L;
        double fov = all_proj[i] == FXD_PROJ_RECTILINEAR ? 150 * DEG :
                     all_proj[i] == FXD_PROJ_ORTHOGRAPHIC ? 170 * DEG : 230 * DEG;
        double R = 500;
        assert_int_equal(fxd_lens_init_circle(&L, all_proj[i], 1001, 1001, 500, 500, R, fov), FXD_OK);
        for (b = 0; b <= n; b++) {
            for (a = 0; a <= n; a++) {
                double x = 500 - R + 2 * R * a / n + 0.37, y = 500 - R + 2 * R * b / n - 0.21;
                double ray[3], sx, sy, len, th = 2 * M_PI * a / n, el = (fov / 2) * b / n;
                double dir[3], ray2[3];
                int in = hypot(x - 500, y - 500) <= R;
                assert_int_equal(fxd_lens_unproject(&L, x, y, ray), in);
                if (in) {
                    len = sqrt(ray[0] * ray[0] + ray[1] * ray[1] + ray[2] * ray[2]);
                    ASSERT_NEAR(len, 1, 1e-12);
                    assert_int_equal(fxd_lens_project(&L, ray, &sx, &sy), 1);
                    ASSERT_NEAR(sx, x, 1e-6);
                    ASSERT_NEAR(sy, y, 1e-6);
                }
                /* rays on a (azimuth, elevation) grid, scaled by 7 */
                dir[0] = 7 * sin(el) * cos(th);
                dir[1] = 7 * sin(el) * sin(th);
                dir[2] = 7 * cos(el);
                assert_int_equal(fxd_lens_project(&L, dir, &sx, &sy), 1);
                assert_int_equal(fxd_lens_unproject(&L, sx, sy, ray2), 1);
                ASSERT_NEAR(ray2[0], dir[0] / 7, 1e-9);
                ASSERT_NEAR(ray2[1], dir[1] / 7, 1e-9);
                ASSERT_NEAR(ray2[2], dir[2] / 7, 1e-9);
            }
        }
    }
}

static void test_lens_in_frame(void **state)
{
    fxd_lens L;
    (void)state;
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 8, 6, 3.5, 2.5, 2, M_PI), FXD_OK);
    assert_int_equal(fxd_lens_in_frame(&L, -0.5, -0.5), 1);
    assert_int_equal(fxd_lens_in_frame(&L, 7.5, 5.5), 1);
    assert_int_equal(fxd_lens_in_frame(&L, 3, 2), 1);
    assert_int_equal(fxd_lens_in_frame(&L, -0.5000001, 0), 0);
    assert_int_equal(fxd_lens_in_frame(&L, 0, -0.5000001), 0);
    assert_int_equal(fxd_lens_in_frame(&L, 7.5000001, 0), 0);
    assert_int_equal(fxd_lens_in_frame(&L, 0, 5.5000001), 0);
    assert_int_equal(fxd_lens_in_frame(&L, NAN, 0), 0);
}

/* ---- View ---------------------------------------------------------------- */

static void test_view(void **state)
{
    fxd_view V;
    double ray[3], hfov = 120 * DEG, ang;
    (void)state;
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 1920, 1080, hfov), FXD_OK);
    ASSERT_NEAR(V.f, 960 / tan(hfov / 2), 1e-9);
    ASSERT_NEAR(V.cx, 959.5, 0);
    ASSERT_NEAR(V.cy, 539.5, 0);
    assert_int_equal(V.width, 1920);
    assert_int_equal(V.height, 1080);
    /* Centre pixel looks down the axis. */
    assert_int_equal(fxd_view_ray(&V, 959.5, 539.5, ray), 1);
    ASSERT_NEAR(ray[0], 0, 0);
    ASSERT_NEAR(ray[1], 0, 0);
    assert_true(ray[2] > 0);
    /* The frame's left and right edges are hfov/2 off the axis. */
    assert_int_equal(fxd_view_ray(&V, -0.5, 539.5, ray), 1);
    ang = atan2(hypot(ray[0], ray[1]), ray[2]);
    ASSERT_NEAR(ang, hfov / 2, 1e-12);
    assert_true(ray[0] < 0);
    assert_int_equal(fxd_view_ray(&V, 1919.5, 539.5, ray), 1);
    ang = atan2(hypot(ray[0], ray[1]), ray[2]);
    ASSERT_NEAR(ang, hfov / 2, 1e-12);
    assert_int_equal(fxd_view_ray(&V, 959.5, 0, ray), 1);
    assert_true(ray[1] < 0); /* y down: top row looks up */

    assert_int_equal(fxd_view_init_perspective(&V, 640, 480, 300), FXD_OK);
    ASSERT_NEAR(V.f, 300, 0);
    ASSERT_NEAR(V.cx, 319.5, 0);
    ASSERT_NEAR(V.cy, 239.5, 0);
    assert_int_equal(fxd_view_ray(&V, 329.5, 229.5, ray), 1);
    ASSERT_NEAR(ray[0] / ray[2], 10.0 / 300, 1e-15);
    ASSERT_NEAR(ray[1] / ray[2], -10.0 / 300, 1e-15);

    assert_int_equal(fxd_view_init_perspective(&V, 640, 480, 0), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_perspective(&V, 0, 480, 300), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_perspective(&V, 640, 0, 300), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 640, 480, M_PI), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 640, 480, 0), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 640, 480, -1), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_perspective(NULL, 640, 480, 300), FXD_E_ARG);
}

static void test_map_point(void **state)
{
    fxd_lens L;
    fxd_view V;
    double sx = 0, sy = 0;
    (void)state;
    /* A 1920x1080 sensor crops the top and bottom of a 1920-wide circle. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1920, 1080, 959.5, 539.5, 960, M_PI), FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 640, 480, 170 * DEG), FXD_OK);
    assert_int_equal(fxd_map_point(&L, &V, 319.5, 239.5, &sx, &sy), 1);
    ASSERT_NEAR(sx, 959.5, 1e-12);
    ASSERT_NEAR(sy, 539.5, 1e-12);
    /* Straight right at the frame edge: in the field (85 degrees) and the frame. */
    assert_int_equal(fxd_map_point(&L, &V, 639.5, 239.5, &sx, &sy), 1);
    ASSERT_NEAR(sx, 959.5 + L.f * 85 * DEG, 1e-9);
    /* Straight up: the same angle, but beyond the frame's top. */
    assert_int_equal(fxd_view_init_perspective(&V, 640, 640, V.f), FXD_OK);
    assert_int_equal(fxd_map_point(&L, &V, 319.5, -0.5, &sx, &sy), 0);
    /* A narrow lens: the view's corners are outside its field. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1920, 1920, 959.5, 959.5, 960, 120 * DEG), FXD_OK);
    assert_int_equal(fxd_map_point(&L, &V, 0, 0, &sx, &sy), 0);
    assert_int_equal(fxd_map_point(&L, &V, 319.5, 319.5, &sx, &sy), 1);
}

/* ---- Quantisation -------------------------------------------------------- */

static void test_quantize(void **state)
{
    uint32_t q = 12345;
    (void)state;
    assert_int_equal(fxd_quantize_coord(-0.5, 7, 8, &q), 1);
    assert_int_equal(q, 0);
    assert_int_equal(fxd_quantize_coord(-0.2, 7, 8, &q), 1);
    assert_int_equal(q, 0);
    assert_int_equal(fxd_quantize_coord(-0.51, 7, 8, &q), 0);
    assert_int_equal(fxd_quantize_coord(6.5, 7, 8, &q), 1);
    assert_int_equal(q, 6 * 256 - 1);
    assert_int_equal(fxd_quantize_coord(6.0, 7, 8, &q), 1);
    assert_int_equal(q, 6 * 256 - 1);
    assert_int_equal(fxd_quantize_coord(6.0 - 1.0 / 256, 7, 8, &q), 1);
    assert_int_equal(q, 6 * 256 - 1);
    assert_int_equal(fxd_quantize_coord(6.0 - 2.0 / 256, 7, 8, &q), 1);
    assert_int_equal(q, 6 * 256 - 2);
    assert_int_equal(fxd_quantize_coord(6.5000001, 7, 8, &q), 0);
    assert_int_equal(fxd_quantize_coord(3.0, 7, 8, &q), 1);
    assert_int_equal(q, 768);
    /* rounding: nearest, halves away from zero */
    assert_int_equal(fxd_quantize_coord(1.49 / 256, 7, 8, &q), 1);
    assert_int_equal(q, 1);
    assert_int_equal(fxd_quantize_coord(1.5 / 256, 7, 8, &q), 1);
    assert_int_equal(q, 2);
    assert_int_equal(fxd_quantize_coord(2.5 / 256, 7, 8, &q), 1);
    assert_int_equal(q, 3);
    assert_int_equal(fxd_quantize_coord(2.51 / 32, 7, 5, &q), 1);
    assert_int_equal(q, 3);
    assert_int_equal(fxd_quantize_coord(1.0 + 17.5 / 32, 7, 5, &q), 1);
    assert_int_equal(q, 32 + 18);
    assert_int_equal(fxd_quantize_coord(1.0 + 17.4999 / 32, 7, 5, &q), 1);
    assert_int_equal(q, 32 + 17);
    /* n = 2: one 2x2 block; F = 5 limit 31 */
    assert_int_equal(fxd_quantize_coord(1.5, 2, 5, &q), 1);
    assert_int_equal(q, 31);
    assert_int_equal(fxd_quantize_coord(0.5, 2, 5, &q), 1);
    assert_int_equal(q, 16);
    assert_int_equal(fxd_quantize_coord(0.0, 1, 8, &q), 0);
    assert_int_equal(fxd_quantize_coord(NAN, 7, 8, &q), 0);
    assert_int_equal(fxd_quantize_coord(INFINITY, 7, 8, &q), 0);
    assert_int_equal(fxd_quantize_coord(1.0, 7, 8, NULL), 0);
    /* large planes */
    assert_int_equal(fxd_quantize_coord(16383.5, 16384, 8, &q), 1);
    assert_int_equal(q, 16383u * 256 - 1);
}

/* ---- Map building -------------------------------------------------------- */

/* A hand-made coordinate function: sx = ax * u + bx, sy = ay * v + by,
 * except that (inv_u, inv_v) says invalid and (far_u, far_v) returns a
 * point left of the frame. Counts its calls. */
typedef struct lin_fn {
    double ax, bx, ay, by;
    double inv_u, inv_v, far_u, far_v;
    unsigned calls;
} lin_fn;

static int lin_coord(void *ctx, double u, double v, double *sx, double *sy)
{
    lin_fn *l = (lin_fn *)ctx;
    l->calls++;
    if (u == l->inv_u && v == l->inv_v)
        return 0;
    *sx = l->ax * u + l->bx;
    *sy = l->ay * v + l->by;
    if (u == l->far_u && v == l->far_v)
        *sx = -0.75;
    return 1;
}

/* Expected quantised coordinate, computed independently of the library. */
static int expect_q(double x, uint32_t n, unsigned F, uint32_t *q)
{
    double s = x * (double)(1u << F), lim = (double)((n - 1) << F) - 1;
    if (x < -0.5 || x > n - 0.5)
        return 0;
    s = s < 0 ? 0 : floor(s + 0.5);
    *q = (uint32_t)(s > lim ? lim : s);
    return 1;
}

/* Checks the header fields and both CRCs; returns the section count. */
static uint32_t check_header(const uint8_t *m, size_t len, uint32_t ow, uint32_t oh,
                             uint32_t sw, uint32_t sh, unsigned siting)
{
    size_t i;
    assert_int_equal((uintptr_t)m % FXD_MAP_ALIGN, 0);
    assert_int_equal(len % 16, 0);
    assert_memory_equal(m, "\x89" "FXDMAP\n", 8);
    assert_int_equal(rd16(m + 8), 1);
    assert_int_equal(rd16(m + 10), 0);
    assert_int_equal(rd32(m + 12), 64);
    assert_int_equal(rd32(m + 16), len);
    assert_int_equal(rd32(m + 20), ow);
    assert_int_equal(rd32(m + 24), oh);
    assert_int_equal(rd32(m + 28), sw);
    assert_int_equal(rd32(m + 32), sh);
    assert_int_equal(rd32(m + 40), 64);
    assert_int_equal(m[44], siting);
    for (i = 45; i < 52; i++)
        assert_int_equal(m[i], 0); /* reserved bytes, flags */
    assert_int_equal(rd32(m + 56), 0);
    assert_int_equal(rd32(m + 52), fxd_crc32(0, m + 64, len - 64));
    assert_int_equal(rd32(m + 60), fxd_crc32(0, m, 60));
    return rd32(m + 36);
}

/* Checks a section descriptor; returns its offset. */
static uint32_t check_desc(const uint8_t *m, uint32_t k, uint32_t type, uint32_t plane,
                           uint32_t flags, uint32_t size, uint32_t w, uint32_t h, unsigned F,
                           unsigned wbits, unsigned efmt, unsigned esize)
{
    const uint8_t *d = m + 64 + 32 * k;
    uint32_t off = rd32(d + 8);
    assert_int_equal(rd32(d + 0), type);
    assert_int_equal(rd16(d + 4), plane);
    assert_int_equal(rd16(d + 6), flags);
    assert_int_equal(off % 16, 0);
    assert_int_equal(rd32(d + 12), size);
    assert_int_equal(rd32(d + 16), w);
    assert_int_equal(rd32(d + 20), h);
    assert_int_equal(d[24], F);
    assert_int_equal(d[25], wbits);
    assert_int_equal(d[26], efmt);
    assert_int_equal(d[27], esize);
    assert_int_equal(rd32(d + 28), 0);
    return off;
}

/* Bytes in [a, b) are all zero. */
static void check_zero(const uint8_t *m, size_t a, size_t b)
{
    for (; a < b; a++)
        assert_int_equal(m[a], 0);
}

static void test_mapgen_tiny(void **state)
{
    lin_fn l = { 1.5, 0.25, 2.0, 0.3, 1, 1, 0, 2, 0 };
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *m = NULL;
    size_t len = 0;
    uint32_t off, i, j;
    (void)state;
    assert_int_equal(o.kind, FXD_KIND_COORD);
    assert_int_equal(o.frac_bits, 8);
    assert_int_equal(o.siting, FXD_SITING_NONE);
    assert_int_equal(o.entry_format, 0);
    assert_null(o.text);
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_OK);
    assert_non_null(m);
    assert_int_equal(l.calls, 15);
    /* 64 header + 32 table, 60 bytes of entries, padded to 160 */
    assert_int_equal(len, 160);
    assert_int_equal(check_header(m, len, 5, 3, 7, 6, 0), 1);
    off = check_desc(m, 0, FXD_SECT_COORD, 0, FXD_MAP_SECT_CRITICAL, 60, 5, 3, 8, 0, FXD_EFMT_COORD_U16, 4);
    assert_int_equal(off, 96);
    check_zero(m, 156, 160);
    for (j = 0; j < 3; j++) {
        for (i = 0; i < 5; i++) {
            const uint8_t *e = m + off + 4 * (j * 5 + i);
            uint32_t qx, qy;
            int ok = !(i == 1 && j == 1) && !(i == 0 && j == 2) &&
                     expect_q(1.5 * i + 0.25, 7, 8, &qx) && expect_q(2.0 * j + 0.3, 6, 8, &qy);
            if (!ok) {
                assert_int_equal(rd16(e), 0xFFFF);
                assert_int_equal(rd16(e + 2), 0xFFFF);
            } else {
                assert_int_equal(rd16(e), qx);
                assert_int_equal(rd16(e + 2), qy);
            }
        }
    }
    /* Hand-checked entries: (0,0) = (0.25, 0.3) -> (64, 77); (4,1): x = 6.25
     * clamps to 1535, y = 2.3 -> 589; (2,2): y = 4.3 -> 1101; row 2 col 4
     * would be y = 4.3 and x = 6.25 -> (1535, 1101). */
    assert_int_equal(rd16(m + off), 64);
    assert_int_equal(rd16(m + off + 2), 77);
    assert_int_equal(rd16(m + off + 4 * 9), 1535);
    assert_int_equal(rd16(m + off + 4 * 9 + 2), 589);
    assert_int_equal(rd16(m + off + 4 * 12), 2 * 384 + 64);
    assert_int_equal(rd16(m + off + 4 * 12 + 2), 1101);
    assert_int_equal(rd16(m + off + 4 * 6), 0xFFFF);   /* (1,1): fn invalid */
    assert_int_equal(rd16(m + off + 4 * 10), 0xFFFF);  /* (0,2): left of the frame */
    free(m);

    /* NULL options are the defaults: the same bytes. */
    {
        uint8_t *m2 = NULL;
        size_t len2 = 0;
        uint8_t *m1 = NULL;
        size_t len1 = 0;
        assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m1, &len1), FXD_OK);
        assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, NULL, &m2, &len2), FXD_OK);
        assert_int_equal(len1, len2);
        assert_memory_equal(m1, m2, len1);
        free(m1);
        free(m2);
    }
}

static void test_mapgen_u24(void **state)
{
    lin_fn l = { 40.0, 3.0 + 5.0 / 256, 60.0, 0.5, -1, -1, 2, 1, 0 };
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *m = NULL;
    size_t len = 0;
    uint32_t off, i, j;
    (void)state;
    /* 299 * 256 > 0xFFFF: automatic picks U24 */
    assert_int_equal(fxd_mapgen_build(5, 3, 300, 200, lin_coord, &l, &o, &m, &len), FXD_OK);
    assert_int_equal(len, 96 + 96);
    assert_int_equal(check_header(m, len, 5, 3, 300, 200, 0), 1);
    off = check_desc(m, 0, FXD_SECT_COORD, 0, 1, 90, 5, 3, 8, 0, FXD_EFMT_COORD_U24, 6);
    check_zero(m, off + 90, len);
    for (j = 0; j < 3; j++) {
        for (i = 0; i < 5; i++) {
            const uint8_t *e = m + off + 6 * (j * 5 + i);
            uint32_t qx = 0, qy = 0;
            int ok = !(i == 2 && j == 1) && expect_q(40.0 * i + 3.0 + 5.0 / 256, 300, 8, &qx) &&
                     expect_q(60.0 * j + 0.5, 200, 8, &qy);
            assert_int_equal(rd24(e), ok ? qx : 0xFFFFFFu);
            assert_int_equal(rd24(e + 3), ok ? qy : 0xFFFFFFu);
        }
    }
    /* (4, 2): x = 163.0195 -> 41733 = 0x00A305, bytes 05 A3 00 */
    assert_int_equal(m[off + 6 * 14 + 0], 0x05);
    assert_int_equal(m[off + 6 * 14 + 1], 0xA3);
    assert_int_equal(m[off + 6 * 14 + 2], 0x00);
    free(m);

    /* Explicit U16 cannot hold 300 columns at F = 8, can at F = 5. */
    o.entry_format = FXD_EFMT_COORD_U16;
    assert_int_equal(fxd_mapgen_build(5, 3, 300, 200, lin_coord, &l, &o, &m, &len), FXD_E_MODEL);
    assert_null(m);
    o.frac_bits = 5;
    assert_int_equal(fxd_mapgen_build(5, 3, 300, 200, lin_coord, &l, &o, &m, &len), FXD_OK);
    check_desc(m, 0, FXD_SECT_COORD, 0, 1, 60, 5, 3, 5, 0, FXD_EFMT_COORD_U16, 4);
    free(m);
    /* Explicit U24 on a small source. */
    o.entry_format = FXD_EFMT_COORD_U24;
    o.frac_bits = 8;
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_OK);
    check_desc(m, 0, FXD_SECT_COORD, 0, 1, 90, 5, 3, 8, 0, FXD_EFMT_COORD_U24, 6);
    free(m);
}

/* The U16 limit: (n - 1) * 2^F - 1 must stay below 0xFFFF. */
static void test_mapgen_u16_limit(void **state)
{
    static const struct { uint32_t w, h; unsigned F, efmt; } cases[] = {
        { 256, 10, 8, FXD_EFMT_COORD_U16 }, { 257, 10, 8, FXD_EFMT_COORD_U24 },
        { 10, 256, 8, FXD_EFMT_COORD_U16 }, { 10, 257, 8, FXD_EFMT_COORD_U24 },
        { 2048, 2048, 5, FXD_EFMT_COORD_U16 }, { 2049, 100, 5, FXD_EFMT_COORD_U24 },
        { 1920, 1080, 5, FXD_EFMT_COORD_U16 }, { 1920, 1080, 6, FXD_EFMT_COORD_U24 }
    };
    lin_fn l = { 1, 0, 1, 0, -1, -1, -1, -1, 0 };
    unsigned k;
    (void)state;
    for (k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        fxd_mapgen_opts o = fxd_mapgen_opts_default();
        uint8_t *m = NULL;
        size_t len = 0;
        o.frac_bits = cases[k].F;
        assert_int_equal(fxd_mapgen_build(4, 2, cases[k].w, cases[k].h, lin_coord, &l, &o, &m, &len), FXD_OK);
        assert_int_equal(m[64 + 26], cases[k].efmt);
        free(m);
        o.entry_format = FXD_EFMT_COORD_U16;
        assert_int_equal(fxd_mapgen_build(4, 2, cases[k].w, cases[k].h, lin_coord, &l, &o, &m, &len),
                         cases[k].efmt == FXD_EFMT_COORD_U16 ? FXD_OK : FXD_E_MODEL);
        free(m);
    }
}

static void test_mapgen_weights(void **state)
{
    lin_fn l = { 1.3, 0.1, 1.7, 0.45, 3, 0, -1, -1, 0 };
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    unsigned F;
    (void)state;
    o.kind = FXD_KIND_WEIGHTS;
    for (F = 5; F <= 7; F++) {
        uint8_t *m = NULL;
        size_t len = 0;
        uint32_t off, i, j, one = 1u << F;
        o.frac_bits = F;
        assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_OK);
        assert_int_equal(len, 96 + 180 + 12);
        assert_int_equal(check_header(m, len, 5, 3, 7, 6, 0), 1);
        off = check_desc(m, 0, FXD_SECT_WEIGHTS, 0, 1, 180, 5, 3, F, 2 * F, FXD_EFMT_WEIGHTS_U16, 12);
        check_zero(m, off + 180, len);
        for (j = 0; j < 3; j++) {
            for (i = 0; i < 5; i++) {
                const uint8_t *e = m + off + 12 * (j * 5 + i);
                uint32_t qx, qy, fx, fy;
                int ok = !(i == 3 && j == 0) && expect_q(1.3 * i + 0.1, 7, F, &qx) &&
                         expect_q(1.7 * j + 0.45, 6, F, &qy);
                if (!ok) {
                    assert_int_equal(rd16(e), 0xFFFF);
                    assert_int_equal(rd16(e + 2), 0xFFFF);
                    assert_int_equal(rd32(e + 4) | rd32(e + 8), 0);
                    continue;
                }
                fx = qx & (one - 1);
                fy = qy & (one - 1);
                assert_int_equal(rd16(e), qx >> F);
                assert_int_equal(rd16(e + 2), qy >> F);
                assert_true(rd16(e) <= 5 && rd16(e + 2) <= 4);
                assert_int_equal(rd16(e + 4), (one - fx) * (one - fy));
                assert_int_equal(rd16(e + 6), fx * (one - fy));
                assert_int_equal(rd16(e + 8), (one - fx) * fy);
                assert_int_equal(rd16(e + 10), fx * fy);
                assert_int_equal(rd16(e + 4) + rd16(e + 6) + rd16(e + 8) + rd16(e + 10), 1u << (2 * F));
            }
        }
        /* (0,0) at F = 7: x = 0.1 -> q 13, y = 0.45 -> q 58 */
        if (F == 7) {
            assert_int_equal(rd16(m + off + 4), (128 - 13) * (128 - 58));
            assert_int_equal(rd16(m + off + 10), 13 * 58);
        }
        free(m);
    }
    {
        uint8_t *m = NULL;
        size_t len = 0;
        o.frac_bits = 8;
        assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
        o.frac_bits = 4;
        assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
        o.frac_bits = 6;
        o.entry_format = FXD_EFMT_COORD_U16;
        assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
        o.entry_format = FXD_EFMT_WEIGHTS_U16;
        assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_OK);
        free(m);
    }
}

/* The chroma plane of each siting: sites, dimensions, coordinates. */
static void test_mapgen_chroma(void **state)
{
    static const fxd_chroma_siting sitings[3] = { FXD_SITING_CENTER, FXD_SITING_LEFT, FXD_SITING_TOPLEFT };
    static const double oxs[3] = { 0.5, 0.0, 0.0 }, oys[3] = { 0.5, 0.5, 0.0 };
    unsigned k;
    (void)state;
    for (k = 0; k < 3; k++) {
        /* sx = 0.9 u + 0.7, sy = 1.1 v + 0.2; chroma site (i, j) is luma
         * (2i + ox, 2j + oy); the result goes back to chroma by (s - o) / 2. */
        lin_fn l = { 0.9, 0.7, 1.1, 0.2, -1, -1, -1, -1, 0 };
        fxd_mapgen_opts o = fxd_mapgen_opts_default();
        uint8_t *m = NULL;
        size_t len = 0;
        uint32_t off0, off1, i, j;
        double ox = oxs[k], oy = oys[k];
        o.siting = sitings[k];
        o.frac_bits = 6;
        l.inv_u = 2 * 1 + ox; /* chroma site (1, 0) invalid */
        l.inv_v = 0 + oy;
        assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_OK);
        assert_int_equal(l.calls, 15 + 6);
        assert_int_equal(check_header(m, len, 5, 3, 7, 6, sitings[k]), 2);
        off0 = check_desc(m, 0, FXD_SECT_COORD, 0, 1, 60, 5, 3, 6, 0, FXD_EFMT_COORD_U16, 4);
        off1 = check_desc(m, 1, FXD_SECT_COORD, 1, 1, 24, 3, 2, 6, 0, FXD_EFMT_COORD_U16, 4);
        assert_int_equal(off0, 128);
        assert_int_equal(off1, 192); /* 128 + 60 rounded up to 16 */
        assert_int_equal(len, 224);
        check_zero(m, 188, 192);
        check_zero(m, 216, 224);
        for (j = 0; j < 2; j++) {
            for (i = 0; i < 3; i++) {
                const uint8_t *e = m + off1 + 4 * (j * 3 + i);
                double u = 2.0 * i + ox, v = 2.0 * j + oy;
                double cx = (0.9 * u + 0.7 - ox) / 2, cy = (1.1 * v + 0.2 - oy) / 2;
                uint32_t qx = 0, qy = 0;
                int ok = !(i == 1 && j == 0) && expect_q(cx, 4, 6, &qx) && expect_q(cy, 3, 6, &qy);
                assert_int_equal(rd16(e), ok ? qx : 0xFFFF);
                assert_int_equal(rd16(e + 2), ok ? qy : 0xFFFF);
            }
        }
        /* Hand-checked chroma (0, 0): CENTER cx = (0.45 + 0.7 - 0.5)/2 = 0.325
         * -> 20.8 -> 21; LEFT/TOPLEFT cx = 0.35 -> 22.4 -> 22. */
        assert_int_equal(rd16(m + off1), k == 0 ? 21 : 22);
        free(m);
    }
    /* Odd sizes: chroma is ceil(w/2) x ceil(h/2); the source chroma plane of
     * a 3-wide source is 2 wide, of a 2-wide one 1: refused. */
    {
        lin_fn l = { 0.1, 0.0, 0.1, 0.0, -1, -1, -1, -1, 0 };
        fxd_mapgen_opts o = fxd_mapgen_opts_default();
        uint8_t *m = NULL;
        size_t len = 0;
        o.siting = FXD_SITING_CENTER;
        assert_int_equal(fxd_mapgen_build(7, 1, 3, 3, lin_coord, &l, &o, &m, &len), FXD_OK);
        check_desc(m, 1, FXD_SECT_COORD, 1, 1, 16, 4, 1, 8, 0, FXD_EFMT_COORD_U16, 4);
        free(m);
        assert_int_equal(fxd_mapgen_build(7, 1, 2, 3, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
        assert_int_equal(fxd_mapgen_build(7, 1, 3, 2, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
    }
}

static void test_mapgen_text(void **state)
{
    static const char text[] = "tool: test_model\nlens: equidistant\tfov 180\n";
    lin_fn l = { 1, 0, 1, 0, -1, -1, -1, -1, 0 };
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *m = NULL;
    size_t len = 0, n = strlen(text);
    uint32_t off;
    (void)state;
    o.text = text;
    o.siting = FXD_SITING_LEFT;
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_OK);
    assert_int_equal(check_header(m, len, 5, 3, 7, 6, FXD_SITING_LEFT), 3);
    assert_int_equal(check_desc(m, 0, FXD_SECT_COORD, 0, 1, 60, 5, 3, 8, 0, 1, 4), 160);
    assert_int_equal(check_desc(m, 1, FXD_SECT_COORD, 1, 1, 24, 3, 2, 8, 0, 1, 4), 224);
    off = check_desc(m, 2, FXD_SECT_TEXT, 0, 0, (uint32_t)n, 0, 0, 0, 0, 0, 0);
    assert_int_equal(off, 256);
    assert_memory_equal(m + off, text, n);
    assert_int_equal(len, (off + n + 15) / 16 * 16);
    check_zero(m, off + n, len);
    free(m);
    /* Empty text: no section. */
    o.text = "";
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_OK);
    assert_int_equal(rd32(m + 36), 2);
    free(m);
    /* UTF-8 is fine; control bytes are not. */
    o.text = "lens: \xc3\xa9quidistant";
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_OK);
    free(m);
    m = NULL;
    o.text = "a\rb";
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
    o.text = "a\x1b[0m";
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
    assert_null(m);
}

static void test_mapgen_args(void **state)
{
    lin_fn l = { 1, 0, 1, 0, -1, -1, -1, -1, 0 };
    fxd_mapgen_opts o = fxd_mapgen_opts_default(), b;
    uint8_t *m = NULL;
    size_t len = 0;
    (void)state;
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, NULL, &l, &o, &m, &len), FXD_E_ARG);
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, NULL, &len), FXD_E_ARG);
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &o, &m, NULL), FXD_E_ARG);
    assert_int_equal(fxd_mapgen_build(0, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
    assert_int_equal(fxd_mapgen_build(5, 0, 7, 6, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
    assert_int_equal(fxd_mapgen_build(5, 3, 1, 6, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 1, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
    assert_int_equal(fxd_mapgen_build(FXD_MAX_DIM + 1, 3, 7, 6, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
    assert_int_equal(fxd_mapgen_build(5, 3, FXD_MAX_DIM + 1, 6, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
    assert_int_equal(fxd_mapgen_build(5, 3, 7, FXD_MAX_DIM + 1, lin_coord, &l, &o, &m, &len), FXD_E_ARG);
    b = o;
    b.frac_bits = 4;
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &b, &m, &len), FXD_E_ARG);
    b.frac_bits = 9;
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &b, &m, &len), FXD_E_ARG);
    b = o;
    b.kind = (fxd_map_kind)2;
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &b, &m, &len), FXD_E_ARG);
    b = o;
    b.siting = (fxd_chroma_siting)4;
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &b, &m, &len), FXD_E_ARG);
    b = o;
    b.entry_format = FXD_EFMT_WEIGHTS_U16;
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &b, &m, &len), FXD_E_ARG);
    b.entry_format = 9;
    assert_int_equal(fxd_mapgen_build(5, 3, 7, 6, lin_coord, &l, &b, &m, &len), FXD_E_ARG);
    assert_null(m);
    /* The extremes are accepted: 2 x 2 source, 16384 x 1 output. */
    assert_int_equal(fxd_mapgen_build(FXD_MAX_DIM, 1, 2, 2, lin_coord, &l, &o, &m, &len), FXD_OK);
    free(m);
    {
        fxd_lens L;
        fxd_view V;
        assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 64, 64, 31.5, 31.5, 32, M_PI), FXD_OK);
        assert_int_equal(fxd_view_init_perspective_hfov(&V, 32, 16, 90 * DEG), FXD_OK);
        assert_int_equal(fxd_mapgen_lens(NULL, &V, &o, &m, &len), FXD_E_ARG);
        assert_int_equal(fxd_mapgen_lens(&L, NULL, &o, &m, &len), FXD_E_ARG);
    }
}

/* Decode a coordinate entry (U16 or U24): 1 when valid. */
static int decode_coord(const uint8_t *e, unsigned efmt, uint32_t *x, uint32_t *y)
{
    if (efmt == FXD_EFMT_COORD_U16) {
        *x = rd16(e);
        *y = rd16(e + 2);
        if (*x == 0xFFFF || *y == 0xFFFF) {
            assert_int_equal(*x, 0xFFFF);
            assert_int_equal(*y, 0xFFFF);
            return 0;
        }
    } else {
        *x = rd24(e);
        *y = rd24(e + 3);
        if (*x == 0xFFFFFF || *y == 0xFFFFFF) {
            assert_int_equal(*x, 0xFFFFFF);
            assert_int_equal(*y, 0xFFFFFF);
            return 0;
        }
    }
    return 1;
}

/* Lens maps: every valid entry's 2x2 block inside the source, entries
 * within half a step of fxd_map_point, validity equal to fxd_map_point's,
 * and the core's parser accepts the file. */
static void check_lens_map(const fxd_lens *L, const fxd_view *V, const fxd_mapgen_opts *o,
                           unsigned *nvalid, unsigned *ninvalid)
{
    uint8_t *m = NULL;
    size_t len = 0;
    uint32_t off, w, h, i, j, sw = L->width, sh = L->height, F = o->frac_bits;
    unsigned efmt, esize;
    fxd_map map;
    assert_int_equal(fxd_mapgen_lens(L, V, o, &m, &len), FXD_OK);
    assert_int_equal(check_header(m, len, V->width, V->height, sw, sh, o->siting),
                     o->siting ? 2u : 1u);
    off = rd32(m + 64 + 8);
    w = rd32(m + 64 + 16);
    h = rd32(m + 64 + 20);
    efmt = m[64 + 26];
    esize = m[64 + 27];
    assert_int_equal(w, V->width);
    assert_int_equal(h, V->height);
    *nvalid = *ninvalid = 0;
    for (j = 0; j < h; j++) {
        for (i = 0; i < w; i++) {
            const uint8_t *e = m + off + (size_t)esize * (j * w + i);
            uint32_t x, y;
            double sx = 0, sy = 0, step = 1.0 / (1u << F);
            int ok = fxd_map_point(L, V, i, j, &sx, &sy);
            if (!decode_coord(e, efmt, &x, &y)) {
                assert_int_equal(ok, 0);
                ++*ninvalid;
                continue;
            }
            assert_int_equal(ok, 1);
            ++*nvalid;
            assert_true((x >> F) <= sw - 2);
            assert_true((y >> F) <= sh - 2);
            /* Within half a step, unless clamped into the frame. */
            if (sx >= 0 && sx <= sw - 1 - step)
                ASSERT_NEAR(x * step, sx, 0.5 * step + 1e-9);
            if (sy >= 0 && sy <= sh - 1 - step)
                ASSERT_NEAR(y * step, sy, 0.5 * step + 1e-9);
        }
    }
    if (o->siting) {
        uint32_t off1 = rd32(m + 96 + 8), cw = rd32(m + 96 + 16), ch = rd32(m + 96 + 20);
        unsigned cf = m[96 + 26], cs = m[96 + 27];
        assert_int_equal(cw, (V->width + 1) / 2);
        assert_int_equal(ch, (V->height + 1) / 2);
        for (j = 0; j < ch; j++)
            for (i = 0; i < cw; i++) {
                uint32_t x, y;
                if (decode_coord(m + off1 + (size_t)cs * (j * cw + i), cf, &x, &y)) {
                    assert_true((x >> F) <= (sw + 1) / 2 - 2);
                    assert_true((y >> F) <= (sh + 1) / 2 - 2);
                }
            }
    }
    assert_int_equal(fxd_map_open(&map, m, len), FXD_OK);
    free(m);
}

static void test_mapgen_lens(void **state)
{
    fxd_lens L;
    fxd_view V;
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    unsigned nv = 0, ni = 0;
    (void)state;
    /* 480x480 180-degree equidistant -> 480x270 perspective, 120 degrees
     * (the 1920 case scaled by 1/4): everything valid. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 480, 480, 239.5, 239.5, 240, M_PI), FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 480, 270, 120 * DEG), FXD_OK);
    check_lens_map(&L, &V, &o, &nv, &ni);
    assert_int_equal(nv, 480 * 270);
    assert_int_equal(ni, 0);
    /* A 170-degree view through a 1080-high crop: the top and bottom leave
     * the frame, the corners the field. Chroma too. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 480, 270, 239.5, 134.5, 240, M_PI), FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 321, 241, 170 * DEG), FXD_OK);
    o.siting = FXD_SITING_CENTER;
    check_lens_map(&L, &V, &o, &nv, &ni);
    assert_true(nv > 1000);
    assert_true(ni > 1000);
    /* Equisolid 200 degrees, F = 5 (U16) and a stereographic lens. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUISOLID, 400, 400, 199.5, 199.5, 200, 200 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 200, 100, 150 * DEG), FXD_OK);
    o.frac_bits = 5;
    o.siting = FXD_SITING_TOPLEFT;
    check_lens_map(&L, &V, &o, &nv, &ni);
    assert_int_equal(ni, 0);
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_STEREOGRAPHIC, 401, 300, 200, 149.5, 200, 160 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 200, 100, 170 * DEG), FXD_OK);
    o.frac_bits = 7;
    o.siting = FXD_SITING_NONE;
    check_lens_map(&L, &V, &o, &nv, &ni);
    assert_true(nv > 0 && ni > 0);
}

/* Weights and text maps open in the core as well. */
static void test_mapgen_core_opens(void **state)
{
    lin_fn l = { 1.3, 0.1, 1.7, 0.45, 3, 0, 0, 2, 0 };
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    fxd_map map;
    uint8_t *m = NULL;
    size_t len = 0;
    unsigned s;
    (void)state;
    o.text = "made by: test_model\n";
    for (s = 0; s <= 3; s++) {
        o.siting = (fxd_chroma_siting)s;
        o.kind = FXD_KIND_WEIGHTS;
        o.frac_bits = 7;
        assert_int_equal(fxd_mapgen_build(9, 5, 7, 6, lin_coord, &l, &o, &m, &len), FXD_OK);
        assert_int_equal(fxd_map_open(&map, m, len), FXD_OK);
        assert_int_equal(map.text_len, strlen(o.text));
        free(m);
        o.kind = FXD_KIND_COORD;
        o.frac_bits = 8;
        assert_int_equal(fxd_mapgen_build(9, 5, 7, 6, lin_coord, &l, &o, &m, &len), FXD_OK);
        assert_int_equal(fxd_map_open(&map, m, len), FXD_OK);
        free(m);
    }
}

/* ---- Scene --------------------------------------------------------------- */

static void test_scene_color(void **state)
{
    double c[3], d[3], ray[3];
    int x, y, z, k, nonblack = 0, differs = 0;
    (void)state;
    /* Every direction has a colour in [0, 1], behind included. */
    for (z = -2; z <= 2; z++)
        for (y = -2; y <= 2; y++)
            for (x = -2; x <= 2; x++) {
                ray[0] = x + 0.13;
                ray[1] = y + 0.29;
                ray[2] = z + 0.41;
                fxd_scene_color(ray, c);
                for (k = 0; k < 3; k++)
                    assert_true(c[k] >= 0 && c[k] <= 1);
                nonblack += c[0] + c[1] + c[2] > 0.3;
            }
    assert_true(nonblack > 100);
    /* Neighbouring squares of the front wall differ; so do walls. */
    ray[0] = 0.125 + 0.06;
    ray[1] = 0.125 + 0.06;
    ray[2] = 1;
    fxd_scene_color(ray, c);
    ray[0] += 0.25;
    fxd_scene_color(ray, d);
    differs += fabs(c[0] - d[0]) + fabs(c[1] - d[1]) + fabs(c[2] - d[2]) > 0.3;
    ray[0] = 0.31;
    ray[1] = 0.19;
    ray[2] = -1; /* back wall */
    fxd_scene_color(ray, d);
    differs += fabs(c[0] - d[0]) + fabs(c[1] - d[1]) + fabs(c[2] - d[2]) > 0.1;
    assert_int_equal(differs, 2);
    /* The floor (y = +1) is numbered 0..63 from the far left corner
     * (x = -1, z = +1), row by row towards the camera; square 0 is light. */
    ray[0] = -1 + 0.8 / 4; /* square 0, clear of grid lines and digits */
    ray[1] = 1;
    ray[2] = 1 - 0.8 / 4;
    fxd_scene_color(ray, c);
    ASSERT_NEAR(c[0], 0.86, 1e-12);
    ASSERT_NEAR(c[1], 0.79, 1e-12);
    ASSERT_NEAR(c[2], 0.64, 1e-12);
    ray[0] = -1 + 0.4 / 4; /* top-left stroke of its "0" */
    ray[2] = 1 - 0.3 / 4;
    fxd_scene_color(ray, c);
    assert_true(c[0] < 0.2 && c[1] < 0.2 && c[2] < 0.2);
    ray[0] = -1 + 0.5 / 4; /* the hole in the "0" */
    ray[2] = 1 - 0.5 / 4;
    fxd_scene_color(ray, c);
    ASSERT_NEAR(c[0], 0.86, 1e-12);
    ray[0] = -1 + 1.8 / 4; /* square 1: dark */
    ray[2] = 1 - 0.8 / 4;
    fxd_scene_color(ray, c);
    ASSERT_NEAR(c[0], 0.46, 1e-12);
    /* Ray length does not matter. */
    ray[0] = 0.3;
    ray[1] = -0.7;
    ray[2] = 0.2;
    fxd_scene_color(ray, c);
    ray[0] *= 5;
    ray[1] *= 5;
    ray[2] *= 5;
    fxd_scene_color(ray, d);
    assert_memory_equal(c, d, sizeof c);
    ray[0] = ray[1] = ray[2] = 0;
    fxd_scene_color(ray, c); /* no direction: black, no NaN */
    assert_true(c[0] == 0 && c[1] == 0 && c[2] == 0);
}

static void test_scene_render(void **state)
{
    fxd_lens L;
    enum { N = 64 };
    uint8_t *a = malloc(N * N * 3 + 16), *b = malloc(N * N * 3 + 16);
    double ray[3], c[3];
    (void)state;
    assert_non_null(a);
    assert_non_null(b);
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, N, N, 31.5, 31.5, 32, M_PI), FXD_OK);
    assert_int_equal(fxd_scene_render_rgb(&L, 3, a, N * 3), FXD_OK);
    assert_int_equal(fxd_scene_render_rgb(&L, 3, b, N * 3), FXD_OK);
    assert_memory_equal(a, b, N * N * 3);
    /* Corners are outside the circle: black. */
    assert_int_equal(a[0] | a[1] | a[2], 0);
    assert_int_equal(a[3 * (N * N - 1)] | a[3 * (N * N - 1) + 2], 0);
    /* ss = 1 gives the scene colour of each pixel centre's ray. */
    assert_int_equal(fxd_scene_render_rgb(&L, 1, b, N * 3), FXD_OK);
    {
        int i, j, k, inside = 0;
        for (j = 0; j < N; j++)
            for (i = 0; i < N; i++) {
                const uint8_t *px = b + 3 * (j * N + i);
                if (!fxd_lens_unproject(&L, i, j, ray)) {
                    assert_int_equal(px[0] | px[1] | px[2], 0);
                    continue;
                }
                inside++;
                fxd_scene_color(ray, c);
                for (k = 0; k < 3; k++)
                    assert_int_equal(px[k], (int)(c[k] * 255 + 0.5));
            }
        assert_true(inside > N * N / 2);
    }
    /* Supersampling averages: a 3x3 pixel is close to the mean of its
     * sub-pixel colours, and edge pixels of the circle are dimmed. */
    {
        double acc = 0;
        int a2, b2;
        for (b2 = 0; b2 < 3; b2++)
            for (a2 = 0; a2 < 3; a2++) {
                assert_int_equal(fxd_lens_unproject(&L, 45 - 0.5 + (a2 + 0.5) / 3,
                                                    12 - 0.5 + (b2 + 0.5) / 3, ray), 1);
                fxd_scene_color(ray, c);
                acc += c[1];
            }
        ASSERT_NEAR(a[3 * (12 * N + 45) + 1], acc / 9 * 255, 0.5 + 1e-9);
    }
    free(a);
    free(b);
    assert_int_equal(fxd_scene_render_rgb(&L, 0, NULL, N * 3), FXD_E_ARG);
}

static void test_scene_render_args(void **state)
{
    fxd_lens L;
    enum { W = 21, H = 9, S = W * 3 + 5 };
    uint8_t buf[S * H];
    uint32_t j, k;
    (void)state;
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUISOLID, W, H, 10, 4, 10, 200 * DEG), FXD_OK);
    memset(buf, 0x5A, sizeof buf);
    assert_int_equal(fxd_scene_render_rgb(&L, 2, buf, S), FXD_OK);
    for (j = 0; j < H; j++)
        for (k = W * 3; k < S; k++)
            assert_int_equal(buf[j * S + k], 0x5A);
    assert_int_equal(fxd_scene_render_rgb(&L, 0, buf, S), FXD_E_ARG);
    assert_int_equal(fxd_scene_render_rgb(&L, 2, buf, W * 3 - 1), FXD_E_ARG);
    assert_int_equal(fxd_scene_render_rgb(NULL, 2, buf, S), FXD_E_ARG);
    assert_int_equal(fxd_scene_render_rgb(&L, 2, NULL, S), FXD_E_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_projection_names),
        cmocka_unit_test(test_projection_roundtrip),
        cmocka_unit_test(test_projection_known),
        cmocka_unit_test(test_projection_invalid),
        cmocka_unit_test(test_lens_init),
        cmocka_unit_test(test_lens_init_circle),
        cmocka_unit_test(test_lens_project_known),
        cmocka_unit_test(test_lens_roundtrip),
        cmocka_unit_test(test_lens_in_frame),
        cmocka_unit_test(test_view),
        cmocka_unit_test(test_map_point),
        cmocka_unit_test(test_quantize),
        cmocka_unit_test(test_mapgen_tiny),
        cmocka_unit_test(test_mapgen_u24),
        cmocka_unit_test(test_mapgen_u16_limit),
        cmocka_unit_test(test_mapgen_weights),
        cmocka_unit_test(test_mapgen_chroma),
        cmocka_unit_test(test_mapgen_text),
        cmocka_unit_test(test_mapgen_args),
        cmocka_unit_test(test_mapgen_lens),
        cmocka_unit_test(test_mapgen_core_opens),
        cmocka_unit_test(test_scene_color),
        cmocka_unit_test(test_scene_render),
        cmocka_unit_test(test_scene_render_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
