/*
 * test_views.c - view orientation (mount, pan, tilt, roll), panoramas,
 * equirect views, layouts and the perspective fit (src/model/view.c,
 * layout.c, fit.c). Conventions: include/fxdewarp/model.h, docs/views.md.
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
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"

#include "common/check.h"

/* |a - b| <= tol, printing both values on failure. */

static void normalize(double r[3])
{
    double n = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    r[0] /= n;
    r[1] /= n;
    r[2] /= n;
}

/* The unit lens ray of output position (u, v). */
static void unit_ray(const fxd_view *V, double u, double v, double r[3])
{
    assert_int_equal(fxd_view_ray(V, u, v, r), 1);
    normalize(r);
}

static void assert_ray(const fxd_view *V, double u, double v, double x, double y, double z,
                       double tol)
{
    double r[3];
    unit_ray(V, u, v, r);
    ASSERT_NEAR(r[0], x, tol);
    ASSERT_NEAR(r[1], y, tol);
    ASSERT_NEAR(r[2], z, tol);
}

/* Angle between the lens axis and a ray. */
static double off_axis(const double r[3])
{
    return atan2(hypot(r[0], r[1]), r[2]);
}

/* ---- Orientation ------------------------------------------------------------ */

static void test_names(void **state)
{
    unsigned i;
    (void)state;
    for (i = 0; i < 3; i++) {
        assert_int_equal(fxd_mount_from_name(fxd_mount_name((fxd_mount)i)), (int)i);
        assert_int_equal(fxd_view_type_from_name(fxd_view_type_name((fxd_view_type)i)), (int)i);
    }
    for (i = 0; i < 2; i++)
        assert_int_equal(fxd_vmap_from_name(fxd_vmap_name((fxd_vmap)i)), (int)i);
    assert_string_equal(fxd_mount_name(FXD_MOUNT_CEILING), "ceiling");
    assert_string_equal(fxd_vmap_name(FXD_VMAP_TAN), "tan");
    assert_string_equal(fxd_view_type_name(FXD_VIEW_EQUIRECT), "equirect");
    assert_string_equal(fxd_mount_name((fxd_mount)7), "?");
    assert_int_equal(fxd_mount_from_name("roof"), -1);
    assert_int_equal(fxd_vmap_from_name(NULL), -1);
    assert_int_equal(fxd_view_type_from_name("fisheye"), -1);
}

static void test_mount_matrix(void **state)
{
    double m[9];
    static const double wall[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    static const double ceil_[9] = { 1, 0, 0, 0, 0, 1, 0, -1, 0 };
    static const double floor_[9] = { 1, 0, 0, 0, 0, -1, 0, 1, 0 };
    unsigned i;
    (void)state;
    assert_int_equal(fxd_mount_matrix(FXD_MOUNT_WALL, m), FXD_OK);
    for (i = 0; i < 9; i++)
        ASSERT_NEAR(m[i], wall[i], 0);
    /* Ceiling: the lens axis (0,0,1) points down, world (0,1,0); the top of
     * the image (0,-1,0) faces world forward (0,0,1). Exact entries. */
    assert_int_equal(fxd_mount_matrix(FXD_MOUNT_CEILING, m), FXD_OK);
    for (i = 0; i < 9; i++)
        ASSERT_NEAR(m[i], ceil_[i], 0);
    assert_int_equal(fxd_mount_matrix(FXD_MOUNT_FLOOR, m), FXD_OK);
    for (i = 0; i < 9; i++)
        ASSERT_NEAR(m[i], floor_[i], 0);
    assert_int_equal(fxd_mount_matrix((fxd_mount)3, m), FXD_E_MODEL);
    assert_int_equal(fxd_mount_matrix(FXD_MOUNT_WALL, NULL), FXD_E_ARG);
}

/* Yaw turns right about the vertical: yaw 90 looks along +x. */
static void test_orient_yaw(void **state)
{
    fxd_view V;
    double r[3];
    (void)state;
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 640, 480, 90 * DEG), FXD_OK);
    assert_int_equal(V.rotated, 0);
    assert_ray(&V, 319.5, 239.5, 0, 0, 1, 0);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 90 * DEG, 0, 0), FXD_OK);
    assert_int_equal(V.rotated, 1);
    assert_ray(&V, 319.5, 239.5, 1, 0, 0, 1e-15);
    /* Its left edge (45 degrees left) looks halfway between +x and +z. */
    assert_ray(&V, -0.5, 239.5, sqrt(0.5), 0, sqrt(0.5), 1e-12);
    /* Its top row looks up (y < 0) whatever the pan. */
    unit_ray(&V, 319.5, 0, r);
    assert_true(r[1] < -0.5);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, -90 * DEG, 0, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, -1, 0, 0, 1e-15);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 180 * DEG, 0, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, 0, 0, -1, 1e-15);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 30 * DEG, 0, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, sin(30 * DEG), 0, cos(30 * DEG), 1e-15);
    /* Panning keeps the horizon level: the centre row stays at y = 0. */
    unit_ray(&V, 5, 239.5, r);
    ASSERT_NEAR(r[1], 0, 1e-15);
    unit_ray(&V, 630, 239.5, r);
    ASSERT_NEAR(r[1], 0, 1e-15);
    /* Back to all zeros: the identity, not applied. */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 0, 0, 0), FXD_OK);
    assert_int_equal(V.rotated, 0);
}

/* Pitch tilts up (positive) relative to the horizon, after the pan. */
static void test_orient_pitch(void **state)
{
    fxd_view V;
    double r[3];
    unsigned k;
    (void)state;
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 640, 480, 90 * DEG), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 0, 30 * DEG, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, 0, -sin(30 * DEG), cos(30 * DEG), 1e-15);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 0, -30 * DEG, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, 0, sin(30 * DEG), cos(30 * DEG), 1e-15);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 0, 90 * DEG, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, 0, -1, 0, 1e-15);
    /* Pan 90 then tilt 30 up: up in the plane of +x (pitch is not about lens x). */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 90 * DEG, 30 * DEG, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, cos(30 * DEG), -sin(30 * DEG), 0, 1e-15);
    /* Pan 60, tilt -20: the centre column stays in the vertical plane of
     * azimuth 60 degrees (no roll of the horizon). */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 60 * DEG, -20 * DEG, 0), FXD_OK);
    for (k = 0; k < 5; k++) {
        unit_ray(&V, 319.5, 10.0 + 100 * k, r);
        ASSERT_NEAR(atan2(r[0], r[2]), 60 * DEG, 1e-12);
    }
    unit_ray(&V, 319.5, 239.5, r);
    ASSERT_NEAR(asin(-r[1]), -20 * DEG, 1e-12);
}

/* Roll turns the camera clockwise (seen from behind): the picture turns
 * counter-clockwise. */
static void test_orient_roll(void **state)
{
    fxd_view V;
    double r[3], up[3] = { 0, -0.1, 1 }, u = 0, v = 0;
    (void)state;
    assert_int_equal(fxd_view_init_perspective(&V, 640, 480, 300), FXD_OK);
    /* Unrolled: a direction above the axis is above the centre. */
    assert_int_equal(fxd_view_project(&V, up, &u, &v), 1);
    ASSERT_NEAR(u, 319.5, 1e-12);
    ASSERT_NEAR(v, 239.5 - 30, 1e-12);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 0, 0, 90 * DEG), FXD_OK);
    /* The camera's right points down now. */
    unit_ray(&V, 329.5, 239.5, r);
    ASSERT_NEAR(r[0], 0, 1e-15);
    assert_true(r[1] > 0.03);
    /* "Up" in the world shows left of the centre: turned counter-clockwise. */
    assert_int_equal(fxd_view_project(&V, up, &u, &v), 1);
    ASSERT_NEAR(u, 319.5 - 30, 1e-12);
    ASSERT_NEAR(v, 239.5, 1e-12);
    /* A small roll turns the picture by that angle. */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 0, 0, 10 * DEG), FXD_OK);
    assert_int_equal(fxd_view_project(&V, up, &u, &v), 1);
    ASSERT_NEAR(atan2(-(u - 319.5), -(v - 239.5)), 10 * DEG, 1e-12);
    /* The axis does not move with roll. */
    assert_ray(&V, 319.5, 239.5, 0, 0, 1, 1e-15);
    /* Yaw, pitch, roll together: roll is applied first, about the view's axis. */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 40 * DEG, 25 * DEG, 15 * DEG), FXD_OK);
    assert_ray(&V, 319.5, 239.5, sin(40 * DEG) * cos(25 * DEG), -sin(25 * DEG),
               cos(40 * DEG) * cos(25 * DEG), 1e-15);
}

/* fxd_view_project inverts fxd_view_ray for every view type. */
static void test_project_roundtrip(void **state)
{
    fxd_view V[4];
    unsigned k, i;
    (void)state;
    assert_int_equal(fxd_view_init_perspective(&V[0], 320, 200, 150), FXD_OK);
    V[0].cx = 100.25;
    assert_int_equal(fxd_view_orient(&V[0], FXD_MOUNT_CEILING, 33 * DEG, -50 * DEG, 7 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_panorama(&V[1], 720, 200, -M_PI, M_PI, -80 * DEG, 10 * DEG,
                                            FXD_VMAP_ANGLE), FXD_OK);
    assert_int_equal(fxd_view_orient(&V[1], FXD_MOUNT_FLOOR, 0, 0, 0), FXD_OK);
    assert_int_equal(fxd_view_init_panorama(&V[2], 360, 200, -90 * DEG, 90 * DEG, -60 * DEG,
                                            45 * DEG, FXD_VMAP_TAN), FXD_OK);
    assert_int_equal(fxd_view_init_equirect(&V[3], 300, 300, -90 * DEG, 90 * DEG, -90 * DEG,
                                            90 * DEG), FXD_OK);
    assert_int_equal(fxd_view_orient(&V[3], FXD_MOUNT_WALL, 10 * DEG, 5 * DEG, -3 * DEG), FXD_OK);
    for (k = 0; k < 4; k++) {
        for (i = 0; i < 50; i++) {
            double u = 3.25 + i * (V[k].width - 7.0) / 49, v = 2.5 + (i * 37 % 50) * (V[k].height - 5.0) / 49;
            double r[3], u2 = -1, v2 = -1;
            assert_int_equal(fxd_view_ray(&V[k], u, v, r), 1);
            assert_int_equal(fxd_view_project(&V[k], r, &u2, &v2), 1);
            ASSERT_NEAR(u2, u, 1e-9);
            ASSERT_NEAR(v2, v, 1e-9);
        }
    }
    {   /* Behind a perspective camera, or at a panorama's pole: no position. */
        double back[3] = { 0, 0, -1 }, pole[3] = { 0, -1, 0 }, u, v;
        assert_int_equal(fxd_view_init_perspective(&V[0], 320, 200, 150), FXD_OK);
        assert_int_equal(fxd_view_project(&V[0], back, &u, &v), 0);
        assert_int_equal(fxd_view_project(&V[2], pole, &u, &v), 0);
    }
}

/* Ceiling: pan is about the optical axis; pitch -90 looks along it. */
static void test_mount_ceiling(void **state)
{
    fxd_view V;
    fxd_lens L;
    double r[3], sx, sy;
    unsigned k;
    (void)state;
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 640, 480, 60 * DEG), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_CEILING, 0, -90 * DEG, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, 0, 0, 1, 1e-15);
    /* Level, pan 0: world forward = the top of the fisheye image. */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_CEILING, 0, 0, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, 0, -1, 0, 1e-15);
    /* Pan 90: world right = the right of the image. */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_CEILING, 90 * DEG, 0, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, 1, 0, 0, 1e-15);
    /* Tilted 45 down, the pan sweeps a circle 45 degrees around the axis,
     * its image azimuth advancing with the pan. */
    for (k = 0; k < 12; k++) {
        double yaw = k * 30 * DEG, az;
        assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_CEILING, yaw, -45 * DEG, 0), FXD_OK);
        unit_ray(&V, 319.5, 239.5, r);
        ASSERT_NEAR(off_axis(r), 45 * DEG, 1e-12);
        az = atan2(r[0], -r[1]); /* from the image top, clockwise on screen */
        ASSERT_NEAR(remainder(az - yaw, 2 * M_PI), 0, 1e-12);
        /* The view's top row is farther from the axis (it looks up, towards the horizon). */
        unit_ray(&V, 319.5, 0, r);
        assert_true(off_axis(r) > 60 * DEG);
    }
    /* Through a lens: looking straight down lands on the image centre. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5,
                                          480, 200 * DEG), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_CEILING, 77 * DEG, -90 * DEG, 0), FXD_OK);
    assert_int_equal(fxd_map_point(&L, &V, 319.5, 239.5, &sx, &sy), 1);
    ASSERT_NEAR(sx, 499.5, 1e-9);
    ASSERT_NEAR(sy, 499.5, 1e-9);
    /* Looking at the horizon, pan 0: straight above the centre at 90 degrees. */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_CEILING, 0, 0, 0), FXD_OK);
    assert_int_equal(fxd_map_point(&L, &V, 319.5, 239.5, &sx, &sy), 1);
    ASSERT_NEAR(sx, 499.5, 1e-9);
    ASSERT_NEAR(sy, 499.5 - L.f * M_PI / 2, 1e-9);
}

static void test_mount_floor(void **state)
{
    fxd_view V;
    (void)state;
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 640, 480, 60 * DEG), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_FLOOR, 0, 90 * DEG, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, 0, 0, 1, 1e-15);
    /* Level, pan 0: world forward = the bottom of the fisheye image. */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_FLOOR, 0, 0, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, 0, 1, 0, 1e-15);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_FLOOR, 90 * DEG, 0, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, 1, 0, 0, 1e-15);
    /* Looking at the horizon, the view's top row looks up: towards the axis. */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_FLOOR, 0, 0, 0), FXD_OK);
    {
        double top[3], bot[3];
        unit_ray(&V, 319.5, 0, top);
        unit_ray(&V, 319.5, 479, bot);
        assert_true(off_axis(top) < 70 * DEG);
        assert_true(off_axis(bot) > 110 * DEG);
    }
    /* Wall mount with a tilt: pitch -90 looks at the floor, the bottom of the image. */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 0, -90 * DEG, 0), FXD_OK);
    assert_ray(&V, 319.5, 239.5, 0, 1, 0, 1e-15);
}

/* ---- Panorama and equirect ------------------------------------------------------ */

static void seam_check(const fxd_lens *L, const fxd_view *V)
{
    uint32_t j;
    for (j = 0; j < V->height; j += 7) {
        double ax, ay, bx, by, cx, cy, dx, dy, step, wrap;
        /* The left edge (az0) and the right edge (az0 + 360) are the same ray. */
        assert_int_equal(fxd_map_point(L, V, -0.5, j, &ax, &ay), 1);
        assert_int_equal(fxd_map_point(L, V, V->width - 0.5, j, &bx, &by), 1);
        ASSERT_NEAR(ax, bx, 1e-9);
        ASSERT_NEAR(ay, by, 1e-9);
        /* Columns 0 and W-1 are neighbours like columns 0 and 1. */
        assert_int_equal(fxd_map_point(L, V, 0, j, &ax, &ay), 1);
        assert_int_equal(fxd_map_point(L, V, 1, j, &cx, &cy), 1);
        assert_int_equal(fxd_map_point(L, V, V->width - 1, j, &dx, &dy), 1);
        step = hypot(cx - ax, cy - ay);
        wrap = hypot(dx - ax, dy - ay);
        assert_true(step > 0.01);
        ASSERT_NEAR(wrap / step, 1.0, 1e-6);
    }
}

static void test_panorama_seam(void **state)
{
    fxd_lens L;
    fxd_view V;
    double sx, sy;
    uint32_t i, j, bad = 0;
    (void)state;
    /* 200-degree lens on the ceiling: 360 degrees around, 10 above the horizon. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5,
                                          480, 200 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_panorama(&V, 1440, 240, -M_PI, M_PI, -80 * DEG, 10 * DEG,
                                            FXD_VMAP_ANGLE), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_CEILING, 0, 0, 0), FXD_OK);
    seam_check(&L, &V);
    for (j = 0; j < V.height; j++)
        for (i = 0; i < V.width; i++)
            bad += !fxd_map_point(&L, &V, i, j, &sx, &sy);
    assert_int_equal(bad, 0);
    /* The top edge is 10 degrees above the horizon: 100 off the axis. */
    assert_int_equal(fxd_map_point(&L, &V, 719.5, -0.5, &sx, &sy), 1);
    ASSERT_NEAR(hypot(sx - 499.5, sy - 499.5), L.f * 100 * DEG, 1e-9);
    /* Azimuth 0 (the middle column) is world forward: the image top. */
    ASSERT_NEAR(sx, 499.5, 1e-9);
    assert_true(sy < 499.5);
    /* Azimuth 90 (three quarters across) is the image right. */
    assert_int_equal(fxd_map_point(&L, &V, 1079.5, 100, &sx, &sy), 1);
    assert_true(sx > 499.5 + 100);
    ASSERT_NEAR(sy, 499.5, 1e-9);

    /* The same with the tan mapping, on the floor, and a 180-degree lens. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5,
                                          500, 180 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_panorama(&V, 1000, 300, -M_PI, M_PI, 0, 60 * DEG,
                                            FXD_VMAP_TAN), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_FLOOR, 0, 0, 0), FXD_OK);
    seam_check(&L, &V);
    /* A seam that is not at +-180: azimuth 30 .. 390. */
    assert_int_equal(fxd_view_init_panorama(&V, 1000, 300, 30 * DEG, 390 * DEG, 0, 60 * DEG,
                                            FXD_VMAP_ANGLE), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_FLOOR, 0, 0, 0), FXD_OK);
    seam_check(&L, &V);
}

/* Vertical mappings: constant angle and tan, at known rows. */
static void test_panorama_vmap(void **state)
{
    fxd_view A, T;
    double r[3], lo = -60 * DEG, hi = 20 * DEG;
    unsigned k;
    (void)state;
    assert_int_equal(fxd_view_init_panorama(&A, 400, 101, -90 * DEG, 90 * DEG, lo, hi,
                                            FXD_VMAP_ANGLE), FXD_OK);
    assert_int_equal(fxd_view_init_panorama(&T, 400, 101, -90 * DEG, 90 * DEG, lo, hi,
                                            FXD_VMAP_TAN), FXD_OK);
    assert_int_equal(A.type, FXD_VIEW_PANORAMA);
    for (k = 0; k < 2; k++) {
        const fxd_view *V = k ? &T : &A;
        unit_ray(V, 199.5, -0.5, r);
        ASSERT_NEAR(asin(-r[1]), hi, 1e-12);
        unit_ray(V, 199.5, 100.5, r);
        ASSERT_NEAR(asin(-r[1]), lo, 1e-12);
        /* Left and right edges: azimuth -90 and +90 on a wall mount. */
        unit_ray(V, -0.5, 50, r);
        ASSERT_NEAR(atan2(r[0], r[2]), -90 * DEG, 1e-12);
        unit_ray(V, 399.5, 50, r);
        ASSERT_NEAR(atan2(r[0], r[2]), 90 * DEG, 1e-12);
        unit_ray(V, 299.5, 50, r); /* three quarters across: +45 */
        ASSERT_NEAR(atan2(r[0], r[2]), 45 * DEG, 1e-12);
    }
    /* The middle row (v = 50): the mean angle, or the angle of the mean tan. */
    unit_ray(&A, 10, 50, r);
    ASSERT_NEAR(asin(-r[1]), (lo + hi) / 2, 1e-12);
    unit_ray(&T, 10, 50, r);
    ASSERT_NEAR(asin(-r[1]), atan((tan(lo) + tan(hi)) / 2), 1e-12);
    assert_true(fabs(atan((tan(lo) + tan(hi)) / 2) - (lo + hi) / 2) > 5 * DEG);
    /* Rows are equally spaced in angle (A) or in tan (T). */
    {
        double e[3], t[3];
        for (k = 0; k < 3; k++) {
            unit_ray(&A, 7, 10.0 + 30 * k, r);
            e[k] = asin(-r[1]);
            unit_ray(&T, 7, 10.0 + 30 * k, r);
            t[k] = -r[1] / hypot(r[0], r[2]);
        }
        ASSERT_NEAR(e[1] - e[0], e[2] - e[1], 1e-12);
        ASSERT_NEAR(t[1] - t[0], t[2] - t[1], 1e-12);
    }
    /* A wall-mounted 180-degree lens: the panorama's ends are the circle's sides. */
    {
        fxd_lens L;
        double sx, sy;
        assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5,
                                              499.5, 500, 180 * DEG), FXD_OK);
        assert_int_equal(fxd_view_init_panorama(&A, 400, 100, -90 * DEG, 90 * DEG, -45 * DEG,
                                                45 * DEG, FXD_VMAP_ANGLE), FXD_OK);
        assert_int_equal(fxd_map_point(&L, &A, -0.5, 49.5, &sx, &sy), 1);
        ASSERT_NEAR(sx, -0.5, 1e-9);
        ASSERT_NEAR(sy, 499.5, 1e-9);
        assert_int_equal(fxd_map_point(&L, &A, 399.5, 49.5, &sx, &sy), 1);
        ASSERT_NEAR(sx, 999.5, 1e-9);
        assert_int_equal(fxd_map_point(&L, &A, 199.5, 49.5, &sx, &sy), 1);
        ASSERT_NEAR(sx, 499.5, 1e-9);
        ASSERT_NEAR(sy, 499.5, 1e-9);
        /* Beyond +-90 on a 180-degree wall lens: outside the field. */
        assert_int_equal(fxd_view_init_panorama(&A, 400, 100, -M_PI, M_PI, -45 * DEG, 45 * DEG,
                                                FXD_VMAP_ANGLE), FXD_OK);
        assert_int_equal(fxd_map_point(&L, &A, 10, 49.5, &sx, &sy), 0);
        assert_int_equal(fxd_map_point(&L, &A, 199.5, 49.5, &sx, &sy), 1);
    }
}

static void test_equirect_known(void **state)
{
    fxd_lens L;
    fxd_view V;
    double sx, sy, f, r[3];
    (void)state;
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5,
                                          500, 180 * DEG), FXD_OK);
    f = L.f;
    assert_int_equal(fxd_view_init_equirect(&V, 360, 180, -90 * DEG, 90 * DEG, -90 * DEG,
                                            90 * DEG), FXD_OK);
    assert_int_equal(V.type, FXD_VIEW_EQUIRECT);
    /* (lon, lat) = (0, 0): the lens centre. */
    assert_int_equal(fxd_map_point(&L, &V, 179.5, 89.5, &sx, &sy), 1);
    ASSERT_NEAR(sx, 499.5, 1e-9);
    ASSERT_NEAR(sy, 499.5, 1e-9);
    /* lon -90 at the equator: the circle's left. */
    assert_int_equal(fxd_map_point(&L, &V, -0.5, 89.5, &sx, &sy), 1);
    ASSERT_NEAR(sx, 499.5 - 500, 1e-9);
    ASSERT_NEAR(sy, 499.5, 1e-9);
    /* lat 90 (the top edge): the circle's top, for any longitude. */
    assert_int_equal(fxd_map_point(&L, &V, 37, -0.5, &sx, &sy), 1);
    ASSERT_NEAR(sx, 499.5, 1e-9);
    ASSERT_NEAR(sy, 499.5 - 500, 1e-9);
    /* lon 45, lat 45 (pixel 269.5, 44.5): ray (1/2, -1/sqrt2, 1/2), 60 degrees off the
     * axis, in the image direction (1/2, -1/sqrt2) / (sqrt3/2). */
    unit_ray(&V, 269.5, 44.5, r);
    ASSERT_NEAR(r[0], 0.5, 1e-12);
    ASSERT_NEAR(r[1], -sqrt(0.5), 1e-12);
    ASSERT_NEAR(r[2], 0.5, 1e-12);
    assert_int_equal(fxd_map_point(&L, &V, 269.5, 44.5, &sx, &sy), 1);
    ASSERT_NEAR(sx, 499.5 + f * (M_PI / 3) * 0.5 / (sqrt(3.0) / 2), 1e-9);
    ASSERT_NEAR(sy, 499.5 - f * (M_PI / 3) * sqrt(0.5) / (sqrt(3.0) / 2), 1e-9);
    /* lon -30, lat -20: known by its ray. */
    unit_ray(&V, 119.5, 109.5, r);
    ASSERT_NEAR(r[0], cos(-20 * DEG) * sin(-30 * DEG), 1e-12);
    ASSERT_NEAR(r[1], -sin(-20 * DEG), 1e-12);
    ASSERT_NEAR(r[2], cos(-20 * DEG) * cos(-30 * DEG), 1e-12);
    /* Turned to the right by 90: lon 0 looks along +x. */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 90 * DEG, 0, 0), FXD_OK);
    assert_ray(&V, 179.5, 89.5, 1, 0, 0, 1e-15);
    /* A 200-degree lens shows lon 100 at the equator, a 180 one does not. */
    assert_int_equal(fxd_view_init_equirect(&V, 400, 100, -100 * DEG, 100 * DEG, -45 * DEG,
                                            45 * DEG), FXD_OK);
    assert_int_equal(fxd_map_point(&L, &V, 0, 49.5, &sx, &sy), 0);
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5,
                                          480, 200 * DEG), FXD_OK);
    assert_int_equal(fxd_map_point(&L, &V, 0, 49.5, &sx, &sy), 1);
    ASSERT_NEAR(sx, 499.5 - L.f * (100 * DEG - 0.5 * 200.0 / 400 * DEG), 1e-9);
}

/* ---- Layouts ---------------------------------------------------------------------- */

static void quad_views(fxd_view q[4])
{
    unsigned k;
    for (k = 0; k < 4; k++) {
        assert_int_equal(fxd_view_init_perspective_hfov(&q[k], 320, 240, 70 * DEG), FXD_OK);
        assert_int_equal(fxd_view_orient(&q[k], FXD_MOUNT_CEILING, k * 90 * DEG, -35 * DEG, 0),
                         FXD_OK);
    }
}

static void test_layout_quad(void **state)
{
    fxd_lens L;
    fxd_view q[4];
    fxd_layout *lay = malloc(sizeof *lay);
    double sx, sy, tx, ty, lu, lv;
    unsigned k;
    (void)state;
    assert_non_null(lay);
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5,
                                          480, 200 * DEG), FXD_OK);
    quad_views(q);
    assert_int_equal(fxd_layout_grid(lay, 2, 2, q, 4), FXD_OK);
    assert_int_equal(lay->width, 640);
    assert_int_equal(lay->height, 480);
    assert_int_equal(lay->count, 4);
    /* Each cell maps as its view does, at the local position. */
    for (k = 0; k < 4; k++) {
        double x0 = (k % 2) * 320.0, y0 = (k / 2) * 240.0;
        static const double pts[4][2] = { { 0, 0 }, { 319, 239 }, { 100.5, 17 }, { 160, 120 } };
        unsigned p;
        for (p = 0; p < 4; p++) {
            assert_int_equal(fxd_layout_find(lay, x0 + pts[p][0], y0 + pts[p][1], &lu, &lv), (int)k);
            ASSERT_NEAR(lu, pts[p][0], 0);
            ASSERT_NEAR(lv, pts[p][1], 0);
            assert_int_equal(fxd_layout_map_point(&L, lay, x0 + pts[p][0], y0 + pts[p][1], &sx, &sy), 1);
            assert_int_equal(fxd_map_point(&L, &q[k], pts[p][0], pts[p][1], &tx, &ty), 1);
            ASSERT_NEAR(sx, tx, 0);
            ASSERT_NEAR(sy, ty, 0);
        }
    }
    /* The cells differ: pixel (160, 120) of cells 0 and 1 are 90 degrees apart. */
    assert_int_equal(fxd_layout_map_point(&L, lay, 160, 120, &sx, &sy), 1);
    assert_int_equal(fxd_layout_map_point(&L, lay, 480, 120, &tx, &ty), 1);
    assert_true(hypot(sx - tx, sy - ty) > 100);
    /* Outside the frame: nothing. */
    assert_int_equal(fxd_layout_find(lay, -0.6, 10, &lu, &lv), -1);
    assert_int_equal(fxd_layout_find(lay, 10, 479.6, &lu, &lv), -1);
    assert_int_equal(fxd_layout_find(lay, NAN, 10, &lu, &lv), -1);
    assert_int_equal(fxd_layout_map_point(&L, lay, 640, 10, &sx, &sy), 0);
    /* Boundaries of the half-open pixel squares: 319.5 belongs to the right cell,
     * the frame's right edge to the last pixel. */
    assert_int_equal(fxd_layout_find(lay, 319.49, 10, &lu, &lv), 0);
    assert_int_equal(fxd_layout_find(lay, 319.5, 10, &lu, &lv), 1);
    ASSERT_NEAR(lu, -0.5, 0);
    assert_int_equal(fxd_layout_find(lay, 639.5, 479.5, &lu, &lv), 3);
    ASSERT_NEAR(lu, 319.5, 0);
    ASSERT_NEAR(lv, 239.5, 0);
    /* The adapter is the same function. */
    {
        fxd_lens_layout ll;
        ll.lens = &L;
        ll.layout = lay;
        assert_int_equal(fxd_lens_layout_coord(&ll, 400, 300, &sx, &sy), 1);
        assert_int_equal(fxd_map_point(&L, &q[3], 80, 60, &tx, &ty), 1);
        ASSERT_NEAR(sx, tx, 0);
        ASSERT_NEAR(sy, ty, 0);
    }
    free(lay);
}

/* Pixels in no rectangle are invalid, in the point mapping and in the map. */
static void test_layout_gaps_and_map(void **state)
{
    fxd_lens L;
    fxd_view a, b;
    fxd_layout *lay = malloc(sizeof *lay);
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *buf = NULL, *src, *dst;
    size_t len = 0;
    fxd_map map;
    fxd_image di;
    fxd_const_image si;
    fxd_fill fill;
    double sx, sy;
    uint32_t i, j;
    (void)state;
    assert_non_null(lay);
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 200, 200, 99.5, 99.5, 100,
                                          180 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&a, 40, 30, 60 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_panorama(&b, 50, 20, -60 * DEG, 60 * DEG, -30 * DEG, 30 * DEG,
                                            FXD_VMAP_TAN), FXD_OK);
    assert_int_equal(fxd_layout_init(lay, 100, 60), FXD_OK);
    assert_int_equal(fxd_layout_add(lay, &a, 2, 4), FXD_OK);
    assert_int_equal(fxd_layout_add(lay, &b, 42, 34), FXD_OK); /* touches a's corner: fine */
    assert_int_equal(lay->count, 2);
    /* A gap pixel, a pixel of each cell. */
    assert_int_equal(fxd_layout_map_point(&L, lay, 1, 1, &sx, &sy), 0);
    assert_int_equal(fxd_layout_map_point(&L, lay, 95, 10, &sx, &sy), 0);
    assert_int_equal(fxd_layout_map_point(&L, lay, 21.5, 18.5, &sx, &sy), 1);
    ASSERT_NEAR(sx, 99.5, 1e-9); /* the centre of view a */
    ASSERT_NEAR(sy, 99.5, 1e-9);
    assert_int_equal(fxd_layout_map_point(&L, lay, 66.5, 43.5, &sx, &sy), 1);
    ASSERT_NEAR(sx, 99.5, 1e-9); /* the centre of panorama b */
    ASSERT_NEAR(sy, 99.5, 1e-9);

    /* The map: a white source gives white in the cells and the fill elsewhere. */
    assert_int_equal(fxd_mapgen_layout(&L, lay, &o, &buf, &len), FXD_OK);
    assert_int_equal(fxd_map_open(&map, buf, len), FXD_OK);
    assert_int_equal(map.out_width, 100);
    assert_int_equal(map.out_height, 60);
    src = malloc(200 * 200);
    dst = malloc(100 * 60);
    assert_non_null(src);
    assert_non_null(dst);
    memset(src, 255, 200 * 200);
    memset(dst, 77, 100 * 60);
    assert_int_equal(fxd_image_wrap_packed(&di, FXD_PIX_GRAY8, 100, 60, dst), FXD_OK);
    {
        fxd_image s;
        assert_int_equal(fxd_image_wrap_packed(&s, FXD_PIX_GRAY8, 200, 200, src), FXD_OK);
        si = fxd_image_const(&s);
    }
    fill.v[0] = 9;
    assert_int_equal(fxd_remap_frame(&map, &si, &di, &fill), FXD_OK);
    for (j = 0; j < 60; j++) {
        for (i = 0; i < 100; i++) {
            int in_a = i >= 2 && i < 42 && j >= 4 && j < 34;
            int in_b = i >= 42 && i < 92 && j >= 34 && j < 54;
            int ok = fxd_layout_map_point(&L, lay, i, j, &sx, &sy);
            assert_int_equal(ok, in_a || in_b); /* every cell pixel is in this lens */
            assert_int_equal(dst[j * 100 + i], ok ? 255 : 9);
        }
    }
    free(buf);
    /* One full-frame cell: the same bytes as the plain view's map. */
    {
        uint8_t *b1 = NULL, *b2 = NULL;
        size_t l1 = 0, l2 = 0;
        assert_int_equal(fxd_layout_init(lay, 40, 30), FXD_OK);
        assert_int_equal(fxd_layout_add(lay, &a, 0, 0), FXD_OK);
        assert_int_equal(fxd_mapgen_layout(&L, lay, &o, &b1, &l1), FXD_OK);
        assert_int_equal(fxd_mapgen_lens(&L, &a, &o, &b2, &l2), FXD_OK);
        assert_int_equal(l1, l2);
        assert_memory_equal(b1, b2, l1);
        free(b1);
        free(b2);
    }
    free(src);
    free(dst);
    free(lay);
}

/* A dual 180-degree panorama: two halves stacked, continuous at the cut. */
static void test_layout_dual_panorama(void **state)
{
    fxd_lens L;
    fxd_view h[2];
    fxd_layout *lay = malloc(sizeof *lay);
    double ax, ay, bx, by;
    uint32_t j;
    (void)state;
    assert_non_null(lay);
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5,
                                          500, 180 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_panorama(&h[0], 800, 200, -M_PI, 0, -70 * DEG, 0,
                                            FXD_VMAP_ANGLE), FXD_OK);
    assert_int_equal(fxd_view_init_panorama(&h[1], 800, 200, 0, M_PI, -70 * DEG, 0,
                                            FXD_VMAP_ANGLE), FXD_OK);
    assert_int_equal(fxd_view_orient(&h[0], FXD_MOUNT_CEILING, 0, 0, 0), FXD_OK);
    assert_int_equal(fxd_view_orient(&h[1], FXD_MOUNT_CEILING, 0, 0, 0), FXD_OK);
    assert_int_equal(fxd_layout_grid(lay, 1, 2, h, 2), FXD_OK);
    assert_int_equal(lay->width, 800);
    assert_int_equal(lay->height, 400);
    for (j = 0; j < 200; j += 13) {
        /* The top half's right edge is the bottom half's left edge ... */
        assert_int_equal(fxd_layout_map_point(&L, lay, 799.4999, j, &ax, &ay), 1);
        assert_int_equal(fxd_layout_map_point(&L, lay, -0.5, 200.0 + j, &bx, &by), 1);
        ASSERT_NEAR(ax, bx, 1e-3);
        ASSERT_NEAR(ay, by, 1e-3);
        /* ... and the bottom's right edge the top's left edge. */
        assert_int_equal(fxd_layout_map_point(&L, lay, 799.4999, 200.0 + j, &ax, &ay), 1);
        assert_int_equal(fxd_layout_map_point(&L, lay, -0.5, j, &bx, &by), 1);
        ASSERT_NEAR(ax, bx, 1e-3);
        ASSERT_NEAR(ay, by, 1e-3);
    }
    free(lay);
}

static void test_layout_invalid(void **state)
{
    fxd_view a, b, q[4];
    fxd_layout *lay = malloc(sizeof *lay);
    unsigned k;
    (void)state;
    assert_non_null(lay);
    assert_int_equal(fxd_view_init_perspective(&a, 40, 30, 50), FXD_OK);
    assert_int_equal(fxd_view_init_perspective(&b, 41, 30, 50), FXD_OK);
    assert_int_equal(fxd_layout_init(lay, 0, 10), FXD_E_MODEL);
    assert_int_equal(fxd_layout_init(lay, 10, 0), FXD_E_MODEL);
    assert_int_equal(fxd_layout_init(NULL, 10, 10), FXD_E_ARG);
    assert_int_equal(fxd_layout_init(lay, 100, 100), FXD_OK);
    /* Out of the frame. */
    assert_int_equal(fxd_layout_add(lay, &a, 61, 0), FXD_E_MODEL);
    assert_int_equal(fxd_layout_add(lay, &a, 0, 71), FXD_E_MODEL);
    assert_int_equal(fxd_layout_add(lay, &a, UINT32_MAX, 0), FXD_E_MODEL);
    assert_int_equal(fxd_layout_add(lay, &a, 60, 70), FXD_OK); /* exactly fits */
    /* Overlapping, by one pixel either way. */
    assert_int_equal(fxd_layout_add(lay, &a, 21, 41), FXD_E_MODEL);
    assert_int_equal(fxd_layout_add(lay, &a, 99 - 39, 41), FXD_E_MODEL);
    assert_int_equal(fxd_layout_add(lay, &a, 20, 40), FXD_OK); /* touches: fine */
    assert_int_equal(lay->count, 2);
    /* A zero-size or unknown view, NULLs. */
    b.width = 0;
    assert_int_equal(fxd_layout_add(lay, &b, 0, 0), FXD_E_MODEL);
    b.width = 10;
    b.type = (fxd_view_type)9;
    assert_int_equal(fxd_layout_add(lay, &b, 0, 0), FXD_E_MODEL);
    assert_int_equal(fxd_layout_add(lay, NULL, 0, 0), FXD_E_ARG);
    assert_int_equal(fxd_layout_add(NULL, &a, 0, 0), FXD_E_ARG);
    /* Full. */
    assert_int_equal(fxd_view_init_perspective(&b, 1, 1, 50), FXD_OK);
    assert_int_equal(fxd_layout_init(lay, 100, 100), FXD_OK);
    for (k = 0; k < FXD_LAYOUT_MAX; k++)
        assert_int_equal(fxd_layout_add(lay, &b, k, 99), FXD_OK);
    assert_int_equal(fxd_layout_add(lay, &b, 50, 50), FXD_E_ARG);
    /* Grids: sizes must agree, n = cols * rows. */
    assert_int_equal(fxd_view_init_perspective(&b, 41, 30, 50), FXD_OK);
    q[0] = q[1] = q[2] = a;
    q[3] = b;
    assert_int_equal(fxd_layout_grid(lay, 2, 2, q, 4), FXD_E_MODEL);
    q[3] = a;
    assert_int_equal(fxd_layout_grid(lay, 2, 2, q, 3), FXD_E_MODEL);
    assert_int_equal(fxd_layout_grid(lay, 0, 2, q, 0), FXD_E_MODEL);
    assert_int_equal(fxd_layout_grid(lay, 2, 2, NULL, 4), FXD_E_ARG);
    assert_int_equal(fxd_layout_grid(lay, 4, 1, q, 4), FXD_OK);
    assert_int_equal(lay->width, 160);
    assert_int_equal(lay->height, 30);
    {
        fxd_lens L;
        uint8_t *buf = NULL;
        size_t len = 0;
        double sx, sy;
        assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 100, 100, 49.5, 49.5, 50,
                                              180 * DEG), FXD_OK);
        assert_int_equal(fxd_mapgen_layout(NULL, lay, NULL, &buf, &len), FXD_E_ARG);
        assert_int_equal(fxd_mapgen_layout(&L, NULL, NULL, &buf, &len), FXD_E_ARG);
        assert_int_equal(fxd_lens_layout_coord(NULL, 1, 1, &sx, &sy), 0);
    }
    free(lay);
}

/* ---- Fit ------------------------------------------------------------------------- */

static unsigned count_invalid(const fxd_lens *L, const fxd_view *V)
{
    uint32_t i, j;
    unsigned bad = 0;
    double sx, sy;
    for (j = 0; j < V->height; j++)
        for (i = 0; i < V->width; i++)
            bad += !fxd_map_point(L, V, i, j, &sx, &sy);
    return bad;
}

/* Balance 0: no invalid output pixel, and f0 is the limit. */
static void test_fit_balance0(void **state)
{
    fxd_lens L;
    fxd_view V;
    double f0 = 0, f1 = 0, fcap;
    (void)state;
    /* A 180-degree circle cropped by a 16:9 sensor; a view tilted down 20. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 960, 540, 479.5, 269.5, 480,
                                          180 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective(&V, 320, 240, 100), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 0, -20 * DEG, 0), FXD_OK);
    assert_int_equal(fxd_view_fit(&V, &L, 0, 0), FXD_OK);
    assert_int_equal(fxd_view_fit_limits(&V, &L, 0, &f0, &f1), FXD_OK);
    ASSERT_NEAR(V.f, f0, 0);
    assert_true(f1 < f0);
    assert_int_equal(count_invalid(&L, &V), 0);
    V.f = f0 * (1 - 1e-6);
    assert_true(count_invalid(&L, &V) > 0);

    /* A 200-degree lens, a view panned 70 degrees: the field's edge binds. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5,
                                          480, 200 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective(&V, 400, 300, 100), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 70 * DEG, 10 * DEG, 5 * DEG), FXD_OK);
    assert_int_equal(fxd_view_fit(&V, &L, 0, 0), FXD_OK);
    f0 = V.f;
    assert_int_equal(count_invalid(&L, &V), 0);
    V.f = f0 * (1 - 1e-6);
    assert_true(count_invalid(&L, &V) > 0);

    /* Looking along the axis of that lens, every ray within 90 degrees is
     * valid: the cap binds (the frame's corners 80 degrees off the axis). */
    assert_int_equal(fxd_view_init_perspective(&V, 400, 300, 100), FXD_OK);
    assert_int_equal(fxd_view_fit(&V, &L, 0, 0), FXD_OK);
    fcap = hypot(200, 150) / tan(FXD_FIT_MAX_THETA);
    ASSERT_NEAR(V.f, fcap, 1e-9 * fcap);
    assert_int_equal(count_invalid(&L, &V), 0);
    /* A smaller cap zooms in. */
    assert_int_equal(fxd_view_fit(&V, &L, 0, 45 * DEG), FXD_OK);
    ASSERT_NEAR(V.f, hypot(200, 150), 1e-9 * fcap);
}

/* A valid region with a hole: a 360-degree lens whose outer ring the frame
 * crops, seen by a view aimed 30 degrees from straight behind. The border
 * is valid long before the inside is; balance 0 still leaves no invalid
 * pixel. */
static void test_fit_hole(void **state)
{
    fxd_lens L;
    fxd_view V;
    double fcap;
    uint32_t i, j;
    int border_bad = 0;
    (void)state;
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5,
                                          530, 360 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective(&V, 200, 150, 100), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 150 * DEG, 0, 0), FXD_OK);
    fcap = hypot(100, 75) / tan(FXD_FIT_MAX_THETA);
    V.f = fcap * 1.5;
    for (j = 0; j < V.height; j++)
        for (i = 0; i < V.width; i += (j == 0 || j == V.height - 1) ? 1 : V.width - 1) {
            double sx, sy;
            border_bad += !fxd_map_point(&L, &V, i, j, &sx, &sy);
        }
    assert_int_equal(border_bad, 0);
    assert_true(count_invalid(&L, &V) > 0);
    assert_int_equal(fxd_view_fit(&V, &L, 0, 0), FXD_OK);
    assert_true(V.f > fcap * 5);
    assert_int_equal(count_invalid(&L, &V), 0);
}

/* How far (pixels) the valid rays within max_theta of the view's axis reach
 * outside the output frame (negative: all inside, by that margin). The rays
 * sampled: the field's edge and the source frame's edges exactly (where
 * they are valid), and a grid of source points. */
static double max_overshoot(const fxd_lens *L, const fxd_view *V, double max_theta)
{
    double worst = -INFINITY, ax[3], sx, sy;
    unsigned k, n = 7200, pass;
    assert_int_equal(fxd_view_ray(V, V->cx, V->cy, ax), 1);
    normalize(ax);
    for (pass = 0; pass < 3; pass++) {
        unsigned m = pass == 0 ? n : pass == 1 ? 2 * (L->width + L->height) * 4 : 200 * 200;
        for (k = 0; k < m; k++) {
            double r[3], u, v, o;
            if (pass == 0) { /* the field's edge */
                double a = 2 * M_PI * k / m, t = L->fov / 2;
                r[0] = sin(t) * cos(a);
                r[1] = sin(t) * sin(a);
                r[2] = cos(t);
                if (!fxd_lens_project(L, r, &sx, &sy) || !fxd_lens_in_frame(L, sx, sy))
                    continue;
            } else {
                if (pass == 1) { /* the frame's edges, every quarter pixel */
                    double w = L->width, h = L->height, p = k / 4.0;
                    if (p < w) { sx = p - 0.5; sy = -0.5; }
                    else if (p < 2 * w) { sx = p - w - 0.5; sy = h - 0.5; }
                    else if (p < 2 * w + h) { sx = -0.5; sy = p - 2 * w - 0.5; }
                    else { sx = w - 0.5; sy = p - 2 * w - h - 0.5; }
                } else { /* a grid over the frame */
                    sx = (k % 200 + 0.5) * L->width / 200.0 - 0.5;
                    sy = (k / 200 + 0.5) * L->height / 200.0 - 0.5;
                }
                if (!fxd_lens_unproject(L, sx, sy, r))
                    continue;
            }
            normalize(r);
            if (acos(fmin(1, ax[0] * r[0] + ax[1] * r[1] + ax[2] * r[2])) > max_theta)
                continue;
            assert_int_equal(fxd_view_project(V, r, &u, &v), 1);
            o = fmax(fmax(-0.5 - u, u - (V->width - 0.5)), fmax(-0.5 - v, v - (V->height - 0.5)));
            worst = fmax(worst, o);
        }
    }
    return worst;
}

/* Balance 1: the whole field is visible. */
static void test_fit_balance1(void **state)
{
    fxd_lens L;
    fxd_view V;
    double f0, f1, sx, sy;
    (void)state;
    /* A 120-degree lens: the whole circle shows, touching the frame. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 800, 800, 399.5, 399.5, 380,
                                          120 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective(&V, 640, 480, 100), FXD_OK);
    assert_int_equal(fxd_view_fit(&V, &L, 1, 0), FXD_OK);
    f1 = V.f;
    /* The circle is 60 degrees off the axis: its top and bottom touch the frame. */
    ASSERT_NEAR(f1, 240 / tan(60 * DEG), 1e-6);
    ASSERT_NEAR(max_overshoot(&L, &V, M_PI / 2), 0, 1e-6);
    V.f = f1 * (1 + 1e-4);
    assert_true(max_overshoot(&L, &V, M_PI / 2) > 1e-3);
    /* Balance 0 crops: no invalid pixel, f0 > f1; 0.5 halfway. */
    assert_int_equal(fxd_view_fit(&V, &L, 0, 0), FXD_OK);
    f0 = V.f;
    assert_true(f0 > f1 * 1.2);
    assert_int_equal(count_invalid(&L, &V), 0);
    assert_int_equal(fxd_view_fit(&V, &L, 0.5, 0), FXD_OK);
    ASSERT_NEAR(V.f, (f0 + f1) / 2, 1e-9 * f0);
    V.f = f1;
    assert_true(count_invalid(&L, &V) > 0); /* the corners outside the circle */
    /* In pixels: the circle's top at the frame's top edge. */
    assert_int_equal(fxd_map_point(&L, &V, 319.5, -0.5 + 1e-6, &sx, &sy), 1);
    ASSERT_NEAR(hypot(sx - 399.5, sy - 399.5), 380, 1e-4);
    assert_int_equal(fxd_map_point(&L, &V, 319.5, -0.5 - 1e-6, &sx, &sy), 0);

    /* The same lens, the view panned 15 degrees and rolled: still whole (the
     * field reaches 75 degrees off the view's axis, inside the cap). */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 15 * DEG, 0, 30 * DEG), FXD_OK);
    assert_int_equal(fxd_view_fit(&V, &L, 1, 0), FXD_OK);
    assert_true(max_overshoot(&L, &V, M_PI / 2) <= 1e-6);
    assert_true(max_overshoot(&L, &V, M_PI / 2) > -1e-3); /* and touches */
    V.f *= 1 + 1e-4;
    assert_true(max_overshoot(&L, &V, M_PI / 2) > 1e-3);
    /* Panned 25, the field reaches 85 degrees off the axis: the cap cuts it. */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 25 * DEG, 0, 30 * DEG), FXD_OK);
    assert_int_equal(fxd_view_fit(&V, &L, 1, 0), FXD_OK);
    assert_true(max_overshoot(&L, &V, FXD_FIT_MAX_THETA) <= 1e-6);
    assert_true(max_overshoot(&L, &V, M_PI / 2) > 1);

    /* A 180-degree lens: whole up to the 80-degree cap, which binds on the
     * short side. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5,
                                          500, 180 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective(&V, 640, 480, 100), FXD_OK);
    assert_int_equal(fxd_view_fit(&V, &L, 1, 0), FXD_OK);
    ASSERT_NEAR(V.f, 240 / tan(FXD_FIT_MAX_THETA), 1e-6);
    assert_true(max_overshoot(&L, &V, FXD_FIT_MAX_THETA) <= 1e-6);
    assert_int_equal(fxd_view_fit(&V, &L, 1, 50 * DEG), FXD_OK);
    ASSERT_NEAR(V.f, 240 / tan(50 * DEG), 1e-6);

    /* A full-frame 180-degree lens (the circle beyond the 16:9 sensor on all
     * sides; the sensor's corners 74 degrees off the axis), a view panned 5
     * and tilted 3: the sensor's edges bind, and the whole frame shows. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 560, 499.5, 279.5,
                                          700, 180 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective(&V, 640, 360, 100), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 5 * DEG, 3 * DEG, 0), FXD_OK);
    assert_int_equal(fxd_view_fit_limits(&V, &L, 0, &f0, &f1), FXD_OK);
    assert_true(f1 < f0);
    assert_true(f1 > 320 / tan(FXD_FIT_MAX_THETA) * 1.2); /* not the cap */
    V.f = f1;
    assert_true(max_overshoot(&L, &V, M_PI / 2) <= 1e-6);
    assert_true(max_overshoot(&L, &V, M_PI / 2) > -1e-2);
    V.f = f1 * (1 + 1e-4);
    assert_true(max_overshoot(&L, &V, M_PI / 2) > 1e-3);
    /* Every corner of the sensor is visible at balance 1. */
    V.f = f1;
    {
        unsigned c;
        for (c = 0; c < 4; c++) {
            double r[3], u, v;
            assert_int_equal(fxd_lens_unproject(&L, (c & 1) ? 999.5 : -0.5, (c & 2) ? 559.5 : -0.5, r), 1);
            assert_int_equal(fxd_view_project(&V, r, &u, &v), 1);
            assert_true(u >= -0.5 - 1e-6 && u <= 639.5 + 1e-6 && v >= -0.5 - 1e-6 && v <= 359.5 + 1e-6);
        }
    }
    V.f = f0;
    assert_int_equal(count_invalid(&L, &V), 0);
}

/* ---- End to end: the scene seen by a mounted lens, dewarped ---------------- */

/* The world ray of view pixel (u, v) as docs/views.md defines it, computed
 * here independently of view.c: the view-frame ray, then
 * world = Ry(yaw) Rx(pitch) Rz(roll) view (the mount does not appear). */
static void world_ray(const fxd_view *V, double u, double v, double w[3])
{
    double r[3], t[3], c, s;
    if (V->type == FXD_VIEW_PERSPECTIVE) {
        r[0] = u - V->cx;
        r[1] = v - V->cy;
        r[2] = V->f;
    } else {
        double az = V->az0 + (u + 0.5) / V->width * (V->az1 - V->az0);
        double b = (v + 0.5) / V->height, el;
        if (V->vmap == FXD_VMAP_TAN)
            el = atan(tan(V->el_hi) + b * (tan(V->el_lo) - tan(V->el_hi)));
        else
            el = V->el_hi + b * (V->el_lo - V->el_hi);
        r[0] = cos(el) * sin(az);
        r[1] = -sin(el);
        r[2] = cos(el) * cos(az);
    }
    c = cos(V->roll), s = sin(V->roll); /* Rz: x towards y */
    t[0] = c * r[0] - s * r[1];
    t[1] = s * r[0] + c * r[1];
    t[2] = r[2];
    c = cos(V->pitch), s = sin(V->pitch); /* Rx: z towards -y (up) */
    r[0] = t[0];
    r[1] = c * t[1] - s * t[2];
    r[2] = s * t[1] + c * t[2];
    c = cos(V->yaw), s = sin(V->yaw); /* Ry: z towards x (right) */
    w[0] = c * r[0] + s * r[2];
    w[1] = r[1];
    w[2] = -s * r[0] + c * r[2];
}

/* The share (percent) of valid output pixels whose colour is more than 48
 * levels (in some channel) from the scene's colour along the pixel's
 * intended world ray, and the same against the mirrored world ray (x
 * negated). Only pixels on the scene's edges and grid lines should differ. The source is the scene rendered through L
 * mounted as the views say; a wrong mount, sign or order shows as a large
 * error. */
static void scene_error(const fxd_lens *L, const fxd_layout *lay, const uint8_t *src,
                        double *err, double *err_mirror)
{
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *buf = NULL, *dst;
    size_t len = 0, n = 0;
    fxd_map map;
    fxd_image di, si0;
    fxd_const_image si;
    double e = 0, em = 0;
    uint32_t i, j, w = lay->width, h = lay->height;
    assert_int_equal(fxd_mapgen_layout(L, lay, &o, &buf, &len), FXD_OK);
    assert_int_equal(fxd_map_open(&map, buf, len), FXD_OK);
    dst = malloc((size_t)w * h * 3);
    assert_non_null(dst);
    assert_int_equal(fxd_image_wrap_packed(&di, FXD_PIX_RGB24, w, h, dst), FXD_OK);
    assert_int_equal(fxd_image_wrap_packed(&si0, FXD_PIX_RGB24, L->width, L->height,
                                           (uint8_t *)(uintptr_t)src), FXD_OK);
    si = fxd_image_const(&si0);
    assert_int_equal(fxd_remap_frame(&map, &si, &di, NULL), FXD_OK);
    for (j = 0; j < h; j++) {
        for (i = 0; i < w; i++) {
            double lu, lv, wr[3], c[3], sx, sy;
            int k = fxd_layout_find(lay, i, j, &lu, &lv), ch;
            if (k < 0 || !fxd_map_point(L, &lay->cell[k].view, lu, lv, &sx, &sy))
                continue;
            double d = 0, dm = 0;
            world_ray(&lay->cell[k].view, lu, lv, wr);
            fxd_scene_color(wr, c);
            for (ch = 0; ch < 3; ch++)
                d = fmax(d, fabs(dst[3 * ((size_t)j * w + i) + ch] - 255 * c[ch]));
            wr[0] = -wr[0];
            fxd_scene_color(wr, c);
            for (ch = 0; ch < 3; ch++)
                dm = fmax(dm, fabs(dst[3 * ((size_t)j * w + i) + ch] - 255 * c[ch]));
            e += d > 48;
            em += dm > 48;
            n++;
        }
    }
    assert_true(n > (size_t)w * h / 2);
    *err = 100 * e / n;
    *err_mirror = 100 * em / n;
    free(dst);
    free(buf);
}

static void test_scene_mounted(void **state)
{
    fxd_lens L;
    fxd_view V, q[4];
    fxd_layout *lay = malloc(sizeof *lay);
    uint8_t *a, *b;
    double e, em;
    unsigned k;
    (void)state;
    assert_non_null(lay);
    /* A wall mount renders what fxd_scene_render_rgb does. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 64, 48, 31.5, 23.5, 32,
                                          200 * DEG), FXD_OK);
    a = malloc(64 * 48 * 3);
    b = malloc(64 * 48 * 3);
    assert_non_null(a);
    assert_non_null(b);
    assert_int_equal(fxd_scene_render_rgb(&L, 2, a, 64 * 3), FXD_OK);
    assert_int_equal(fxd_scene_render_rgb_mount(&L, FXD_MOUNT_WALL, 2, b, 64 * 3), FXD_OK);
    assert_memory_equal(a, b, 64 * 48 * 3);
    assert_int_equal(fxd_scene_render_rgb_mount(&L, FXD_MOUNT_CEILING, 2, b, 64 * 3), FXD_OK);
    assert_memory_not_equal(a, b, 64 * 48 * 3);
    assert_int_equal(fxd_scene_render_rgb_mount(&L, (fxd_mount)3, 2, b, 64 * 3), FXD_E_MODEL);
    assert_int_equal(fxd_scene_render_rgb_mount(&L, FXD_MOUNT_WALL, 0, b, 64 * 3), FXD_E_ARG);
    assert_int_equal(fxd_scene_render_rgb_mount(NULL, FXD_MOUNT_WALL, 1, b, 64 * 3), FXD_E_ARG);
    free(a);
    free(b);

    /* A 200-degree lens on the ceiling: a 360 panorama and a quad of
     * panned views show the room as the scene has it, not mirrored. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 400, 400, 199.5, 199.5, 200,
                                          200 * DEG), FXD_OK);
    a = malloc(400 * 400 * 3);
    assert_non_null(a);
    assert_int_equal(fxd_scene_render_rgb_mount(&L, FXD_MOUNT_CEILING, 2, a, 400 * 3), FXD_OK);
    assert_int_equal(fxd_view_init_panorama(&V, 480, 100, -M_PI, M_PI, -60 * DEG, 10 * DEG,
                                            FXD_VMAP_TAN), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_CEILING, 0, 0, 0), FXD_OK);
    assert_int_equal(fxd_layout_init(lay, 480, 100), FXD_OK);
    assert_int_equal(fxd_layout_add(lay, &V, 0, 0), FXD_OK);
    scene_error(&L, lay, a, &e, &em);
    print_message("ceiling panorama: %.1f%% wrong pixels, mirrored %.1f%%\n", e, em);
    assert_true(e < 25);
    assert_true(em > 60);
    for (k = 0; k < 4; k++) {
        assert_int_equal(fxd_view_init_perspective_hfov(&q[k], 160, 120, 80 * DEG), FXD_OK);
        assert_int_equal(fxd_view_orient(&q[k], FXD_MOUNT_CEILING, (45.0 + 90 * k) * DEG,
                                         -30 * DEG, 0), FXD_OK);
    }
    assert_int_equal(fxd_layout_grid(lay, 2, 2, q, 4), FXD_OK);
    scene_error(&L, lay, a, &e, &em);
    print_message("ceiling quad: %.1f%% wrong pixels, mirrored %.1f%%\n", e, em);
    assert_true(e < 25);
    assert_true(em > 60);
    /* Read with the wrong mount, the same picture is wrong. */
    {
        fxd_layout *wrong = malloc(sizeof *wrong);
        assert_non_null(wrong);
        assert_int_equal(fxd_view_orient(&q[0], FXD_MOUNT_FLOOR, 45 * DEG, 30 * DEG, 0), FXD_OK);
        assert_int_equal(fxd_layout_init(wrong, 160, 120), FXD_OK);
        assert_int_equal(fxd_layout_add(wrong, &q[0], 0, 0), FXD_OK);
        scene_error(&L, wrong, a, &e, &em);
        print_message("ceiling picture, floor view: %.1f%% wrong pixels\n", e);
        assert_true(e > 35);
        free(wrong);
    }
    /* The floor mount, with its own render. */
    assert_int_equal(fxd_scene_render_rgb_mount(&L, FXD_MOUNT_FLOOR, 2, a, 400 * 3), FXD_OK);
    assert_int_equal(fxd_view_init_panorama(&V, 480, 100, -M_PI, M_PI, -10 * DEG, 60 * DEG,
                                            FXD_VMAP_ANGLE), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_FLOOR, 0, 0, 0), FXD_OK);
    assert_int_equal(fxd_layout_init(lay, 480, 100), FXD_OK);
    assert_int_equal(fxd_layout_add(lay, &V, 0, 0), FXD_OK);
    scene_error(&L, lay, a, &e, &em);
    print_message("floor panorama: %.1f%% wrong pixels, mirrored %.1f%%\n", e, em);
    assert_true(e < 25);
    assert_true(em > 60);
    free(a);
    free(lay);
}

/* ---- Invalid parameters -------------------------------------------------------- */

static void test_invalid(void **state)
{
    fxd_view V;
    fxd_lens L;
    double f0, f1, r[3], u, v;
    (void)state;
    /* Perspective: zero size, f, fov >= 180. */
    assert_int_equal(fxd_view_init_perspective(&V, 0, 10, 100), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_perspective(&V, 10, 10, NAN), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_perspective(&V, 10, 10, INFINITY), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 10, 10, 180 * DEG), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 10, 10, 200 * DEG), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 10, 10, NAN), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 10, 10, 179 * DEG), FXD_OK);
    /* Orientation: NaN or infinite angles, unknown mount. */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, NAN, 0, 0), FXD_E_MODEL);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 0, NAN, 0), FXD_E_MODEL);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 0, 0, INFINITY), FXD_E_MODEL);
    assert_int_equal(fxd_view_orient(&V, (fxd_mount)3, 0, 0, 0), FXD_E_MODEL);
    assert_int_equal(fxd_view_orient(NULL, FXD_MOUNT_WALL, 0, 0, 0), FXD_E_ARG);
    assert_int_equal(V.rotated, 0); /* failed calls change nothing */
    /* Panorama and equirect ranges. */
    assert_int_equal(fxd_view_init_panorama(&V, 0, 10, -1, 1, -1, 1, FXD_VMAP_ANGLE), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_panorama(&V, 10, 0, -1, 1, -1, 1, FXD_VMAP_ANGLE), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_panorama(&V, 10, 10, 1, -1, -1, 1, FXD_VMAP_ANGLE), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_panorama(&V, 10, 10, -1, 1, 1, -1, FXD_VMAP_ANGLE), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_panorama(&V, 10, 10, -1, 1, 0.5, 0.5, FXD_VMAP_ANGLE), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_panorama(&V, 10, 10, -M_PI, M_PI + 1e-3, -1, 1, FXD_VMAP_ANGLE), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_panorama(&V, 10, 10, NAN, 1, -1, 1, FXD_VMAP_ANGLE), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_panorama(&V, 10, 10, -1, 1, -1, NAN, FXD_VMAP_ANGLE), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_panorama(&V, 10, 10, -1, 1, -1, 1, (fxd_vmap)2), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_panorama(&V, 10, 10, -1, 1, -M_PI / 2, 0, FXD_VMAP_TAN), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_panorama(&V, 10, 10, -1, 1, -M_PI / 2, 0, FXD_VMAP_ANGLE), FXD_OK);
    assert_int_equal(fxd_view_init_panorama(&V, 10, 10, -1, 1, -1, 1.6, FXD_VMAP_ANGLE), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_panorama(NULL, 10, 10, -1, 1, -1, 1, FXD_VMAP_ANGLE), FXD_E_ARG);
    assert_int_equal(fxd_view_init_equirect(&V, 10, 10, -1, 1, -1.6, 1), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_equirect(&V, 10, 10, -4, 4, -1, 1), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_equirect(&V, 10, 10, -M_PI, M_PI, -M_PI / 2, M_PI / 2), FXD_OK);
    assert_int_equal(fxd_view_init_equirect(NULL, 10, 10, -1, 1, -1, 1), FXD_E_ARG);
    /* Rays of a bad view: none. */
    V.type = (fxd_view_type)5;
    assert_int_equal(fxd_view_ray(&V, 1, 1, r), 0);
    assert_int_equal(fxd_view_project(&V, r, &u, &v), 0);
    assert_int_equal(fxd_view_ray(NULL, 1, 1, r), 0);
    /* Fit: balance outside [0, 1], a view that is not perspective, an axis
     * outside the field, a cap out of range, NULLs. */
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1000, 1000, 499.5, 499.5,
                                          500, 180 * DEG), FXD_OK);
    assert_int_equal(fxd_view_init_perspective(&V, 64, 48, 100), FXD_OK);
    assert_int_equal(fxd_view_fit(&V, &L, -0.01, 0), FXD_E_MODEL);
    assert_int_equal(fxd_view_fit(&V, &L, 1.01, 0), FXD_E_MODEL);
    assert_int_equal(fxd_view_fit(&V, &L, NAN, 0), FXD_E_MODEL);
    assert_int_equal(fxd_view_fit(&V, &L, 0, 90 * DEG), FXD_E_MODEL);
    assert_int_equal(fxd_view_fit(&V, &L, 0, -1), FXD_E_MODEL);
    assert_int_equal(fxd_view_fit(&V, NULL, 0, 0), FXD_E_ARG);
    assert_int_equal(fxd_view_fit(NULL, &L, 0, 0), FXD_E_ARG);
    assert_int_equal(fxd_view_fit_limits(&V, &L, 0, NULL, &f1), FXD_E_ARG);
    ASSERT_NEAR(V.f, 100, 0); /* unchanged */
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_WALL, 120 * DEG, 0, 0), FXD_OK);
    assert_int_equal(fxd_view_fit_limits(&V, &L, 0, &f0, &f1), FXD_E_MODEL);
    assert_int_equal(fxd_view_init_panorama(&V, 64, 48, -1, 1, -1, 1, FXD_VMAP_ANGLE), FXD_OK);
    assert_int_equal(fxd_view_fit(&V, &L, 0, 0), FXD_E_MODEL);
    /* A principal point outside the frame. */
    assert_int_equal(fxd_view_init_perspective(&V, 64, 48, 100), FXD_OK);
    V.cx = -1;
    assert_int_equal(fxd_view_fit(&V, &L, 0, 0), FXD_E_MODEL);
}

/* Describing a view for the map's text. */
static void test_describe(void **state)
{
    fxd_view V;
    char buf[256];
    (void)state;
    assert_int_equal(fxd_view_init_perspective_hfov(&V, 1280, 720, 90 * DEG), FXD_OK);
    assert_int_equal(fxd_view_orient(&V, FXD_MOUNT_CEILING, 30 * DEG, -45 * DEG, 0), FXD_OK);
    assert_true(fxd_view_describe(&V, buf, sizeof buf) > 0);
    assert_non_null(strstr(buf, "perspective, out 1280x720, f 640 px (hfov 90 deg)"));
    assert_non_null(strstr(buf, "mount ceiling, yaw 30 pitch -45 roll 0 deg"));
    assert_int_equal(fxd_view_init_panorama(&V, 1440, 240, -M_PI, M_PI, -80 * DEG, 10 * DEG,
                                            FXD_VMAP_TAN), FXD_OK);
    assert_true(fxd_view_describe(&V, buf, sizeof buf) > 0);
    assert_non_null(strstr(buf, "panorama, out 1440x240, azimuth -180..180 deg, elevation -80..10 deg, vmap tan"));
    assert_int_equal(fxd_view_init_equirect(&V, 360, 180, -M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2), FXD_OK);
    assert_true(fxd_view_describe(&V, buf, sizeof buf) > 0);
    assert_non_null(strstr(buf, "equirect, out 360x180, longitude -90..90 deg, latitude -90..90 deg, mount wall"));
    V.width = 0;
    assert_int_equal(fxd_view_describe(&V, buf, sizeof buf), -1);
    assert_string_equal(buf, "");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_mount_matrix),
        cmocka_unit_test(test_orient_yaw),
        cmocka_unit_test(test_orient_pitch),
        cmocka_unit_test(test_orient_roll),
        cmocka_unit_test(test_project_roundtrip),
        cmocka_unit_test(test_mount_ceiling),
        cmocka_unit_test(test_mount_floor),
        cmocka_unit_test(test_panorama_seam),
        cmocka_unit_test(test_panorama_vmap),
        cmocka_unit_test(test_equirect_known),
        cmocka_unit_test(test_layout_quad),
        cmocka_unit_test(test_layout_gaps_and_map),
        cmocka_unit_test(test_layout_dual_panorama),
        cmocka_unit_test(test_layout_invalid),
        cmocka_unit_test(test_fit_balance0),
        cmocka_unit_test(test_fit_balance1),
        cmocka_unit_test(test_fit_hole),
        cmocka_unit_test(test_scene_mounted),
        cmocka_unit_test(test_invalid),
        cmocka_unit_test(test_describe),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
