/*
 * calib_synth.h - synthetic control fields for the calibration suites
 * (test_calib.c, test_calib_tool.c), written independently of
 * src/model/calib.c so that a convention error there cannot hide behind
 * the same error here.
 *
 * The field is the paper's indoor test site in spirit: 80 points spread
 * in depth (X -3..3 m, Y 2.5..6 m ahead, Z -1.5..1.5 m), two camera
 * stations B apart on the X axis looking along +Y (camera x = +X, y = -Z,
 * z = +Y) turned by a few degrees, a 36 x 24 mm frame. A photo point is
 * the camera's ray through K = [cx 0 x0; 0 cz z0; 0 0 1] (the tangent
 * plane), the FDDLT correction undone by fixed-point iteration, and eq. 6:
 * the paper's model, the correction on the tangent plane (cs_tangent_coeffs
 * gives the same camera as an fxd_lens's li-li-tangent distortion).
 * All static: a header for two suites (CS_UNUSED keeps -Wunused-function
 * quiet for what one suite does not call).
 */
#ifndef FXD_CALIB_SYNTH_H
#define FXD_CALIB_SYNTH_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#if defined(__GNUC__)
#define CS_UNUSED __attribute__((unused))
#else
#define CS_UNUSED
#endif

#define CS_POINTS 80
#define CS_FRAME_X 18.0 /* half the 36 x 24 mm frame */
#define CS_FRAME_Z 12.0

typedef struct cs_cam {
    double f;           /* mm */
    double R[9];        /* rows: camera axes in object coordinates */
    double C[3];        /* projection centre, mm */
    double x0, z0;      /* tangent-plane principal point, mm */
    double cx, cz;      /* principal distances, mm */
    double dist[5];     /* k1 k2 k3 p1 p2 on the tangent plane, mm units */
} cs_cam;

/* xorshift64*: deterministic on every machine */
typedef struct cs_rng {
    uint64_t s;
} cs_rng;

CS_UNUSED static double cs_unit(cs_rng *r)
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    return (double)((r->s * 2685821657736338717ull) >> 11) / 9007199254740992.0;
}

CS_UNUSED static double cs_gauss(cs_rng *r)
{
    double u = cs_unit(r), v = cs_unit(r);
    if (u < 1e-300)
        u = 1e-300;
    return sqrt(-2 * log(u)) * cos(2 * M_PI * v);
}

CS_UNUSED static void cs_mul3(const double A[9], const double B[9], double C[9])
{
    int i, j, k;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double s = 0;
            for (k = 0; k < 3; k++)
                s += A[i * 3 + k] * B[k * 3 + j];
            C[i * 3 + j] = s;
        }
}

/* A sphere-model camera at (cx, cy, cz) looking along +Y, turned by yaw
 * (about -Z... the vertical), pitch and roll (radians, small). */
CS_UNUSED static void cs_cam_make(cs_cam *c, double f, double X, double Y, double Z, double yaw,
                        double pitch, double roll)
{
    const double base[9] = { 1, 0, 0, 0, 0, -1, 0, 1, 0 };
    double cy = cos(yaw), sy = sin(yaw), cp = cos(pitch), sp = sin(pitch), cr = cos(roll),
           sr = sin(roll);
    double Ry[9] = { cy, 0, sy, 0, 1, 0, -sy, 0, cy }, Rx[9] = { 1, 0, 0, 0, cp, -sp, 0, sp, cp },
           Rz[9] = { cr, -sr, 0, sr, cr, 0, 0, 0, 1 }, T[9], U[9];
    memset(c, 0, sizeof *c);
    c->f = f;
    c->cx = c->cz = f;
    c->C[0] = X;
    c->C[1] = Y;
    c->C[2] = Z;
    cs_mul3(Rx, Ry, T);
    cs_mul3(Rz, T, U);
    cs_mul3(U, base, c->R);
}

/* The correction, k1 .. p2 with p1 on r^2 + 2u^2 (eq. 19). */
CS_UNUSED static void cs_corr(const double *d, double x0, double z0, double x, double z, double *dx,
                    double *dz)
{
    double u = x - x0, w = z - z0, r2 = u * u + w * w, K = r2 * (d[0] + r2 * (d[1] + r2 * d[2]));
    *dx = u * K + d[3] * (r2 + 2 * u * u) + 2 * d[4] * u * w;
    *dz = w * K + d[4] * (r2 + 2 * w * w) + 2 * d[3] * u * w;
}

/* Camera-frame ray of object point X. */
CS_UNUSED static void cs_ray(const cs_cam *c, const double X[3], double r[3])
{
    double v[3];
    int i;
    for (i = 0; i < 3; i++)
        v[i] = X[i] - c->C[i];
    for (i = 0; i < 3; i++)
        r[i] = c->R[i * 3] * v[0] + c->R[i * 3 + 1] * v[1] + c->R[i * 3 + 2] * v[2];
}

/* Camera-frame ray -> photo (x', z'), mm. 0 behind the camera. */
CS_UNUSED static int cs_photo_of_ray(const cs_cam *c, const double r[3], double *xp, double *zp)
{
    double xi, zi, x, z, rho;
    int it;
    if (!(r[2] > 0))
        return 0;
    xi = c->cx * r[0] / r[2] + c->x0;
    zi = c->cz * r[1] / r[2] + c->z0;
    x = xi;
    z = zi;
    for (it = 0; it < 1000; it++) { /* x + dx(x) = xi by fixed point */
        double dx, dz, xn, zn;
        cs_corr(c->dist, c->x0, c->z0, x, z, &dx, &dz);
        xn = xi - dx;
        zn = zi - dz;
        if (fabs(xn - x) + fabs(zn - z) <= 1e-16 * (1 + fabs(x) + fabs(z))) {
            x = xn;
            z = zn;
            break;
        }
        x = xn;
        z = zn;
    }
    rho = sqrt(c->f * c->f + x * x + z * z);
    *xp = c->f * x / rho;
    *zp = c->f * z / rho;
    return 1;
}

CS_UNUSED static int cs_photo(const cs_cam *c, const double X[3], double *xp, double *zp)
{
    double r[3];
    cs_ray(c, X, r);
    return cs_photo_of_ray(c, r, xp, zp);
}

/* The true l1..l11 and depth sign: P = K [R | -R C], l = -P1/P34 ... */
CS_UNUSED static int cs_cam_l(const cs_cam *c, double l[11])
{
    double K[9] = { c->cx, 0, c->x0, 0, c->cz, c->z0, 0, 0, 1 }, KR[9], P[12];
    int i, j;
    cs_mul3(K, c->R, KR);
    for (i = 0; i < 3; i++) {
        double t = 0;
        for (j = 0; j < 3; j++) {
            P[i * 4 + j] = KR[i * 3 + j];
            t -= KR[i * 3 + j] * c->C[j];
        }
        P[i * 4 + 3] = t;
    }
    for (j = 0; j < 4; j++) {
        l[j] = -P[j] / P[11];
        l[4 + j] = -P[4 + j] / P[11];
    }
    for (j = 0; j < 3; j++)
        l[8 + j] = P[8 + j] / P[11];
    return P[11] > 0 ? 1 : -1;
}

/* The 80 object points (mm). */
CS_UNUSED static void cs_field(cs_rng *r, double X[CS_POINTS][3])
{
    int i;
    for (i = 0; i < CS_POINTS; i++) {
        X[i][0] = -3000 + 6000 * cs_unit(r);
        X[i][1] = 2500 + 3500 * cs_unit(r);
        X[i][2] = -1500 + 3000 * cs_unit(r);
    }
}

/* The two stations of a base B (mm) at focal length f (mm). */
CS_UNUSED static void cs_stations(cs_cam cam[2], double f, double B)
{
    cs_cam_make(&cam[0], f, -B / 2, 0, 0, 0.03, 0.02, 0.01);
    cs_cam_make(&cam[1], f, B / 2, 0, 0, -0.04, 0.015, -0.012);
}

/* The "with distortion" coefficients of the suites: normalised by f
 * (k1 f^2 = 0.2, k2 f^4 = -0.02, k3 = 0, p1 f = 4e-3, p2 f = -2e-3),
 * times `scale`. At the field's edge (55 deg) the photo moves by about
 * 0.09 f, the order of an equisolid lens's difference from the
 * orthographic model. */
CS_UNUSED static void cs_distort(cs_cam *c, double scale)
{
    double f = c->f, f2 = f * f;
    c->dist[0] = scale * 0.2 / f2;
    c->dist[1] = scale * -0.02 / (f2 * f2);
    c->dist[2] = 0;
    c->dist[3] = scale * 4e-3 / f;
    c->dist[4] = scale * -2e-3 / f;
}

/* The camera as the li-li-tangent distortion of an orthographic fxd_lens
 * (docs/lens.md) of focal length f: k1 f^2, k2 f^4, k3 f^6, p1 f, p2 f,
 * x0 / f, z0 / f, cx / f, cz / f and the skew 0 (written from the
 * definitions here, not from src/model/calib.c). */
CS_UNUSED static void cs_tangent_coeffs(const cs_cam *c, double co[10])
{
    double f = c->f, f2 = f * f;
    co[0] = c->dist[0] * f2;
    co[1] = c->dist[1] * f2 * f2;
    co[2] = c->dist[2] * f2 * f2 * f2;
    co[3] = c->dist[3] * f;
    co[4] = c->dist[4] * f;
    co[5] = c->x0 / f;
    co[6] = c->z0 / f;
    co[7] = c->cx / f;
    co[8] = c->cz / f;
    co[9] = 0;
}

#endif
