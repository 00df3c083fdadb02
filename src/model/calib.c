/*
 * calib.c - the Li & Li fisheye photogrammetry (fxdewarp/calib.h,
 * docs/calib.md): FDLT and FDDLT from control points, forward
 * intersection, and the export of a calibration as an fxd_lens.
 *
 * Internally everything is normalised: tangent-plane and photo coordinates
 * are divided by f (the sphere has radius 1), object coordinates are
 * moved to their centroid and scaled to a mean distance of sqrt(3)
 * (Hartley), and the FDLT system's image side is normalised once more to
 * a mean distance of sqrt(2). The l coefficients of the normalised
 * problem ("l_n", P34 = 1 at the centroid, which is in front of the
 * camera) are converted back to the caller's units at the end.
 */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/calib.h"
#include "fxdewarp/status.h"
#include "model/calib_internal.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define FDLT_ROUNDS 40          /* reweighting rounds at most */
#define FDLT_TOL 1e-14          /* relative change that ends them */
#define PLANAR_RATIO 1e-7       /* smallest / largest spread of the object points */
#define NULL_RATIO 1e-10        /* second-smallest / largest singular value of the FDLT system */
#define JAC_RCOND 1e-13         /* rank test of Jacobians (column-scaled) */
#define NEWTON_ITER 50
#define NEWTON_TOL 1e-15
#define ORIGIN_RATIO 1e-9       /* |D at the object origin| / |D at the points| below it: no l-form */
#define LM_MAX_REJECT 30

static const char *const method_names[] = { "fdlt", "fddlt", "fddlt-photo" };

const char *fxd_calib_method_name(fxd_calib_method m)
{
    return (unsigned)m < 3 ? method_names[m] : "?";
}

int fxd_calib_method_from_name(const char *name)
{
    int i;
    if (!name)
        return -1;
    for (i = 0; i < 3; i++)
        if (strcmp(name, method_names[i]) == 0)
            return i;
    return -1;
}

static int fail(fxd_calib_error *e, int status, long index, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static int fail(fxd_calib_error *e, int status, long index, const char *fmt, ...)
{
    va_list ap;
    if (e) {
        e->status = status;
        e->index = index;
        va_start(ap, fmt);
        vsnprintf(e->message, sizeof e->message, fmt, ap);
        va_end(ap);
    }
    return status;
}

static void ok(fxd_calib_error *e)
{
    if (e) {
        e->status = FXD_OK;
        e->index = -1;
        e->message[0] = 0;
    }
}

/* ---- Sphere and tangent plane (f = 1) ---------------------------------------- */

/* eq. 1 normalised: photo q -> tangent t. 0 outside the sphere. */
static int tan_of(double qx, double qz, double *tx, double *tz)
{
    double h = 1 - qx * qx - qz * qz, s;
    if (!(h > 0) || !isfinite(h))
        return 0;
    s = 1 / sqrt(h);
    *tx = qx * s;
    *tz = qz * s;
    return isfinite(*tx) && isfinite(*tz);
}

/* eq. 6 normalised, with its Jacobian J (dq/dt, row-major) if J != NULL. */
static void photo_of(double tx, double tz, double *qx, double *qz, double J[4])
{
    double rho2 = 1 + tx * tx + tz * tz, rho = sqrt(rho2), s = 1 / rho;
    *qx = tx * s;
    *qz = tz * s;
    if (J) {
        double c = s / rho2;
        J[0] = s - tx * tx * c;
        J[1] = -tx * tz * c;
        J[2] = J[1];
        J[3] = s - tz * tz * c;
    }
}

int fxd_calib_tangent(double f, double xp, double zp, double *x, double *z)
{
    double tx, tz;
    if (!x || !z)
        return FXD_E_ARG;
    if (!(f > 0) || !isfinite(f) || !isfinite(xp) || !isfinite(zp) ||
        !tan_of(xp / f, zp / f, &tx, &tz))
        return FXD_E_MODEL;
    *x = f * tx;
    *z = f * tz;
    return isfinite(*x) && isfinite(*z) ? FXD_OK : FXD_E_MODEL;
}

int fxd_calib_photo(double f, double x, double z, double *xp, double *zp)
{
    double qx, qz;
    if (!xp || !zp)
        return FXD_E_ARG;
    if (!(f > 0) || !isfinite(f) || !isfinite(x / f) || !isfinite(z / f))
        return FXD_E_MODEL;
    photo_of(x / f, z / f, &qx, &qz, NULL);
    *xp = f * qx;
    *zp = f * qz;
    return FXD_OK;
}

/* ---- The correction (eq. 19) ---------------------------------------------------- */

/* (dx, dz) at (x, z) about (x0, z0); J (d delta / d(x, z)) if not NULL. */
static void correction(const double *d, double x0, double z0, double x, double z, double *dx,
                       double *dz, double J[4])
{
    double u = x - x0, w = z - z0, r2 = u * u + w * w;
    double K = r2 * (d[0] + r2 * (d[1] + r2 * d[2]));
    *dx = u * K + d[3] * (r2 + 2 * u * u) + 2 * d[4] * u * w;
    *dz = w * K + d[4] * (r2 + 2 * w * w) + 2 * d[3] * u * w;
    if (J) {
        double dK = d[0] + r2 * (2 * d[1] + 3 * d[2] * r2);
        J[0] = K + 2 * u * u * dK + 6 * d[3] * u + 2 * d[4] * w;
        J[1] = 2 * u * w * dK + 2 * d[3] * w + 2 * d[4] * u;
        J[2] = 2 * u * w * dK + 2 * d[4] * u + 2 * d[3] * w;
        J[3] = K + 2 * w * w * dK + 6 * d[4] * w + 2 * d[3] * u;
    }
}

void fxd_calib_correction(const double d[5], double x0, double z0, double x, double z,
                          double *dx, double *dz)
{
    correction(d, x0, z0, x, z, dx, dz, NULL);
}

/* d(delta)/d(k1 k2 k3 p1 p2): B[0..4] for dx, B[5..9] for dz. */
static void correction_basis(double x0, double z0, double x, double z, double B[10])
{
    double u = x - x0, w = z - z0, r2 = u * u + w * w;
    B[0] = u * r2;
    B[1] = u * r2 * r2;
    B[2] = u * r2 * r2 * r2;
    B[3] = r2 + 2 * u * u;
    B[4] = 2 * u * w;
    B[5] = w * r2;
    B[6] = w * r2 * r2;
    B[7] = w * r2 * r2 * r2;
    B[8] = 2 * u * w;
    B[9] = r2 + 2 * w * w;
}

static int pp_of(const double *l, double *x0, double *z0)
{
    double S = l[8] * l[8] + l[9] * l[9] + l[10] * l[10];
    if (!(S > 0) || !isfinite(S))
        return 0;
    *x0 = -(l[0] * l[8] + l[1] * l[9] + l[2] * l[10]) / S;
    *z0 = -(l[4] * l[8] + l[5] * l[9] + l[6] * l[10]) / S;
    return isfinite(*x0) && isfinite(*z0);
}

int fxd_calib_principal_point(const double l[11], double *x0, double *z0)
{
    if (!l || !x0 || !z0)
        return FXD_E_ARG;
    return pp_of(l, x0, z0) ? FXD_OK : FXD_E_MODEL;
}

/* Solves t + delta(t) = ti (damped Newton from ti - delta(ti)); J (may be
 * NULL) gets I + d(delta)/dt at the root. 0 when it does not converge. */
static int uncorrect(const double *d, double x0, double z0, double tix, double tiz,
                     double *tx, double *tz, double Jout[4])
{
    double x, z, dx, dz, J[4], e, scale = 1 + hypot(tix, tiz);
    int it, k;
    correction(d, x0, z0, tix, tiz, &dx, &dz, NULL);
    x = tix - dx;
    z = tiz - dz;
    if (!isfinite(x) || !isfinite(z)) {
        x = tix;
        z = tiz;
    }
    correction(d, x0, z0, x, z, &dx, &dz, J);
    e = hypot(x + dx - tix, z + dz - tiz);
    for (it = 0; it < NEWTON_ITER && e > NEWTON_TOL * scale; it++) {
        double a = 1 + J[0], b = J[1], c = J[2], dd = 1 + J[3], det = a * dd - b * c;
        double rx = x + dx - tix, rz = z + dz - tiz, sx, sz, lam = 1;
        if (!(fabs(det) > 0) || !isfinite(det))
            return 0;
        sx = -(dd * rx - b * rz) / det;
        sz = -(a * rz - c * rx) / det;
        for (k = 0; k < 40; k++, lam *= 0.5) {
            double xn = x + lam * sx, zn = z + lam * sz, dxn, dzn, Jn[4], en;
            correction(d, x0, z0, xn, zn, &dxn, &dzn, Jn);
            en = hypot(xn + dxn - tix, zn + dzn - tiz);
            if (en < e) {
                x = xn;
                z = zn;
                dx = dxn;
                dz = dzn;
                memcpy(J, Jn, sizeof J);
                e = en;
                break;
            }
        }
        if (k == 40)
            break;
    }
    if (!(e <= 1e-12 * scale))
        return 0;
    /* a root past a fold of the correction is not the image of the ray */
    if (!((1 + J[0]) * (1 + J[3]) - J[1] * J[2] > 0))
        return 0;
    *tx = x;
    *tz = z;
    if (Jout) {
        Jout[0] = 1 + J[0];
        Jout[1] = J[1];
        Jout[2] = J[2];
        Jout[3] = 1 + J[3];
    }
    return 1;
}

/* ---- Coefficients ------------------------------------------------------------------- */

/* P = s [-l1 -l2 -l3 -l4; -l5 -l6 -l7 -l8; l9 l10 l11 1] (row-major 3 x 4). */
static void p_of_l(const double *l, double s, double P[12])
{
    int j;
    for (j = 0; j < 4; j++) {
        P[j] = -s * l[j];
        P[4 + j] = -s * l[4 + j];
    }
    P[8] = s * l[8];
    P[9] = s * l[9];
    P[10] = s * l[10];
    P[11] = s;
}

static double det3(const double *M, int stride)
{
    const double *a = M, *b = M + stride, *c = M + 2 * stride;
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
}

int fxd_calib_coeffs_check(const fxd_calib_coeffs *c)
{
    double P[12], x0, z0, nm = 0;
    int i;
    if (!c)
        return FXD_E_ARG;
    if ((unsigned)c->method > FXD_CALIB_FDDLT_PHOTO || !(c->f > 0) || !isfinite(c->f) ||
        (c->depth_sign != 1 && c->depth_sign != -1))
        return FXD_E_MODEL;
    for (i = 0; i < 11; i++)
        if (!isfinite(c->l[i]))
            return FXD_E_MODEL;
    for (i = 0; i < 5; i++)
        if (!isfinite(c->dist[i]) || (c->method == FXD_CALIB_FDLT && c->dist[i] != 0))
            return FXD_E_MODEL;
    {
        /* the coefficients normalised by f must be numbers too */
        double f2 = c->f * c->f, dn[5];
        dn[0] = c->dist[0] * f2;
        dn[1] = c->dist[1] * f2 * f2;
        dn[2] = c->dist[2] * f2 * f2 * f2;
        dn[3] = c->dist[3] * c->f;
        dn[4] = c->dist[4] * c->f;
        for (i = 0; i < 5; i++)
            if (!isfinite(dn[i]))
                return FXD_E_MODEL;
    }
    if (!pp_of(c->l, &x0, &z0))
        return FXD_E_MODEL;
    p_of_l(c->l, 1, P);
    for (i = 0; i < 12; i++)
        if (i % 4 != 3)
            nm = fmax(nm, fabs(P[i]));
    {
        double M[9], d;
        int r, k;
        for (r = 0; r < 3; r++)
            for (k = 0; k < 3; k++)
                M[r * 3 + k] = P[r * 4 + k] / nm;
        d = det3(M, 3);
        if (!(fabs(d) > 1e-300) || !isfinite(d))
            return FXD_E_MODEL;
    }
    return FXD_OK;
}

int fxd_calib_camera_from(const fxd_calib_coeffs *c, fxd_calib_camera *cam)
{
    double P[12], M1[3], M2[3], M3[3], n3, rho, r1[3], r2[3], r3[3], m2[3], m1[3], sk;
    double Mi[9], M[9], det, p4[3];
    int i, st;
    if (!c || !cam)
        return FXD_E_ARG;
    if ((st = fxd_calib_coeffs_check(c)) != FXD_OK)
        return st;
    p_of_l(c->l, c->depth_sign, P);
    for (i = 0; i < 3; i++) {
        M1[i] = P[i];
        M2[i] = P[4 + i];
        M3[i] = P[8 + i];
    }
    n3 = sqrt(M3[0] * M3[0] + M3[1] * M3[1] + M3[2] * M3[2]);
    rho = 1 / n3;
    for (i = 0; i < 3; i++)
        r3[i] = M3[i] * rho;
    cam->x0 = rho * (M1[0] * r3[0] + M1[1] * r3[1] + M1[2] * r3[2]);
    cam->z0 = rho * (M2[0] * r3[0] + M2[1] * r3[1] + M2[2] * r3[2]);
    for (i = 0; i < 3; i++)
        m2[i] = rho * M2[i] - cam->z0 * r3[i];
    cam->cz = sqrt(m2[0] * m2[0] + m2[1] * m2[1] + m2[2] * m2[2]);
    if (!(cam->cz > 0))
        return FXD_E_MODEL;
    for (i = 0; i < 3; i++)
        r2[i] = m2[i] / cam->cz;
    sk = rho * (M1[0] * r2[0] + M1[1] * r2[1] + M1[2] * r2[2]);
    for (i = 0; i < 3; i++)
        m1[i] = rho * M1[i] - cam->x0 * r3[i] - sk * r2[i];
    cam->cx = sqrt(m1[0] * m1[0] + m1[1] * m1[1] + m1[2] * m1[2]);
    if (!(cam->cx > 0))
        return FXD_E_MODEL;
    cam->skew = sk;
    for (i = 0; i < 3; i++) {
        r1[i] = m1[i] / cam->cx;
        cam->R[i] = r1[i];
        cam->R[3 + i] = r2[i];
        cam->R[6 + i] = r3[i];
    }
    cam->det_r = det3(cam->R, 3) >= 0 ? 1.0 : -1.0;
    /* C = -M^-1 p4 */
    for (i = 0; i < 3; i++) {
        M[i] = M1[i];
        M[3 + i] = M2[i];
        M[6 + i] = M3[i];
    }
    p4[0] = P[3];
    p4[1] = P[7];
    p4[2] = P[11];
    det = det3(M, 3);
    if (!(fabs(det) > 0) || !isfinite(det))
        return FXD_E_MODEL;
    Mi[0] = (M[4] * M[8] - M[5] * M[7]) / det;
    Mi[1] = (M[2] * M[7] - M[1] * M[8]) / det;
    Mi[2] = (M[1] * M[5] - M[2] * M[4]) / det;
    Mi[3] = (M[5] * M[6] - M[3] * M[8]) / det;
    Mi[4] = (M[0] * M[8] - M[2] * M[6]) / det;
    Mi[5] = (M[2] * M[3] - M[0] * M[5]) / det;
    Mi[6] = (M[3] * M[7] - M[4] * M[6]) / det;
    Mi[7] = (M[1] * M[6] - M[0] * M[7]) / det;
    Mi[8] = (M[0] * M[4] - M[1] * M[3]) / det;
    for (i = 0; i < 3; i++)
        cam->C[i] = -(Mi[i * 3] * p4[0] + Mi[i * 3 + 1] * p4[1] + Mi[i * 3 + 2] * p4[2]);
    for (i = 0; i < 9; i++)
        if (!isfinite(cam->R[i]))
            return FXD_E_MODEL;
    if (!isfinite(cam->x0) || !isfinite(cam->z0) || !isfinite(cam->cx) || !isfinite(cam->cz) ||
        !isfinite(cam->skew))
        return FXD_E_MODEL;
    return isfinite(cam->C[0]) && isfinite(cam->C[1]) && isfinite(cam->C[2]) ? FXD_OK
                                                                              : FXD_E_MODEL;
}

/* Distortion coefficients normalised by f (k1 f^2, k2 f^4, k3 f^6, p1 f, p2 f). */
static void dist_norm(const fxd_calib_coeffs *c, double dn[5])
{
    double f = c->f, f2 = f * f;
    dn[0] = c->dist[0] * f2;
    dn[1] = c->dist[1] * f2 * f2;
    dn[2] = c->dist[2] * f2 * f2 * f2;
    dn[3] = c->dist[3] * f;
    dn[4] = c->dist[4] * f;
}

int fxd_calib_project(const fxd_calib_coeffs *c, double X, double Y, double Z, double *xp,
                      double *zp)
{
    const double *l;
    double D, tix, tiz, tx, tz, qx, qz, dn[5], x0, z0;
    int st;
    if (!c || !xp || !zp)
        return FXD_E_ARG;
    if ((st = fxd_calib_coeffs_check(c)) != FXD_OK)
        return st;
    if (!isfinite(X) || !isfinite(Y) || !isfinite(Z))
        return FXD_E_MODEL;
    l = c->l;
    D = l[8] * X + l[9] * Y + l[10] * Z + 1;
    if (!(c->depth_sign * D > 0))
        return FXD_E_MODEL;
    tix = -(l[0] * X + l[1] * Y + l[2] * Z + l[3]) / D / c->f;
    tiz = -(l[4] * X + l[5] * Y + l[6] * Z + l[7]) / D / c->f;
    if (!isfinite(tix) || !isfinite(tiz))
        return FXD_E_MODEL;
    dist_norm(c, dn);
    if (c->method == FXD_CALIB_FDDLT) {
        pp_of(l, &x0, &z0);
        if (!uncorrect(dn, x0 / c->f, z0 / c->f, tix, tiz, &tx, &tz, NULL))
            return FXD_E_MODEL;
        photo_of(tx, tz, &qx, &qz, NULL);
    } else if (c->method == FXD_CALIB_FDDLT_PHOTO) {
        double cx, cz;
        photo_of(tix, tiz, &cx, &cz, NULL);
        if (!uncorrect(dn, 0, 0, cx, cz, &qx, &qz, NULL))
            return FXD_E_MODEL;
    } else {
        photo_of(tix, tiz, &qx, &qz, NULL);
    }
    *xp = qx * c->f;
    *zp = qz * c->f;
    return isfinite(*xp) && isfinite(*zp) ? FXD_OK : FXD_E_MODEL;
}

static double inv2(const double A[4], double B[4])
{
    double det = A[0] * A[3] - A[1] * A[2];
    B[0] = A[3] / det;
    B[1] = -A[1] / det;
    B[2] = -A[2] / det;
    B[3] = A[0] / det;
    return det;
}

static void mul2(const double A[4], const double B[4], double C[4])
{
    double c0 = A[0] * B[0] + A[1] * B[2], c1 = A[0] * B[1] + A[1] * B[3];
    double c2 = A[2] * B[0] + A[3] * B[2], c3 = A[2] * B[1] + A[3] * B[3];
    C[0] = c0;
    C[1] = c1;
    C[2] = c2;
    C[3] = c3;
}

/* Normalised ideal point of normalised photo q; W (may be NULL) = the photo
 * error per ideal-point error (d q / d ideal). */
static int ideal_n(const fxd_calib_coeffs *c, const double *dn, double x0n, double z0n,
                   double qx, double qz, double *ix, double *iz, double Wout[4])
{
    double tx, tz, dx = 0, dz = 0, J[4] = { 0, 0, 0, 0 }, J6[4], px, pz, A[4], Ai[4];
    if (c->method == FXD_CALIB_FDDLT_PHOTO) {
        /* q + delta(q) on the photo plane, then eq. 1 */
        correction(dn, 0, 0, qx, qz, &dx, &dz, J);
        if (!tan_of(qx + dx, qz + dz, &tx, &tz))
            return 0;
        *ix = tx;
        *iz = tz;
        if (Wout) {
            /* dq = (I + J)^-1 J6(t) dt */
            A[0] = 1 + J[0];
            A[1] = J[1];
            A[2] = J[2];
            A[3] = 1 + J[3];
            if (!(fabs(inv2(A, Ai)) > 0))
                return 0;
            photo_of(tx, tz, &px, &pz, J6);
            mul2(Ai, J6, Wout);
        }
        return isfinite(*ix) && isfinite(*iz);
    }
    if (!tan_of(qx, qz, &tx, &tz))
        return 0;
    if (c->method == FXD_CALIB_FDDLT)
        correction(dn, x0n, z0n, tx, tz, &dx, &dz, J);
    *ix = tx + dx;
    *iz = tz + dz;
    if (Wout) {
        /* dq = J6(t) (I + J)^-1 d ideal */
        A[0] = 1 + J[0];
        A[1] = J[1];
        A[2] = J[2];
        A[3] = 1 + J[3];
        if (!(fabs(inv2(A, Ai)) > 0))
            return 0;
        photo_of(tx, tz, &px, &pz, J6);
        mul2(J6, Ai, Wout);
    }
    return isfinite(*ix) && isfinite(*iz);
}

int fxd_calib_ideal(const fxd_calib_coeffs *c, double xp, double zp, double *xi, double *zi)
{
    double dn[5], x0, z0, ix, iz;
    int st;
    if (!c || !xi || !zi)
        return FXD_E_ARG;
    if ((st = fxd_calib_coeffs_check(c)) != FXD_OK)
        return st;
    dist_norm(c, dn);
    pp_of(c->l, &x0, &z0);
    if (!isfinite(xp) || !isfinite(zp) ||
        !ideal_n(c, dn, x0 / c->f, z0 / c->f, xp / c->f, zp / c->f, &ix, &iz, NULL))
        return FXD_E_MODEL;
    *xi = ix * c->f;
    *zi = iz * c->f;
    return isfinite(*xi) && isfinite(*zi) ? FXD_OK : FXD_E_MODEL;
}

/* ---- Solving ------------------------------------------------------------------------ */

fxd_calib_opts fxd_calib_opts_default(void)
{
    fxd_calib_opts o;
    o.max_iter = 200;
    o.tol = 1e-13;
    return o;
}

/* The normalised problem. */
typedef struct norm_pts {
    size_t n;
    double *Xn;         /* 3n: a (X - c) */
    double *q;          /* 2n: photo / f */
    double *t;          /* 2n: eq. 1 of q */
    double c[3], a;     /* object normalisation */
    int photo;          /* FDDLT-photo: the correction on the photo plane */
} norm_pts;

static void norm_free(norm_pts *np)
{
    free(np->Xn);
    free(np->q);
    free(np->t);
}

/* Checks the points and normalises them. */
static int normalise(const fxd_calib_point *pts, size_t n, double f, norm_pts *np,
                     fxd_calib_error *err)
{
    size_t i;
    double s = 0, sv[3], v[3];
    fxdi_lsq q3;
    memset(np, 0, sizeof *np);
    np->n = n;
    np->Xn = (double *)malloc(3 * n * sizeof(double));
    np->q = (double *)malloc(2 * n * sizeof(double));
    np->t = (double *)malloc(2 * n * sizeof(double));
    if (!np->Xn || !np->q || !np->t) {
        norm_free(np);
        return fail(err, FXD_E_NOMEM, -1, "out of memory");
    }
    for (i = 0; i < n; i++) {
        const fxd_calib_point *p = &pts[i];
        double r2;
        if (!isfinite(p->X) || !isfinite(p->Y) || !isfinite(p->Z) || !isfinite(p->x) ||
            !isfinite(p->z)) {
            norm_free(np);
            return fail(err, FXD_E_MODEL, (long)i, "a coordinate is not a finite number");
        }
        np->q[2 * i] = p->x / f;
        np->q[2 * i + 1] = p->z / f;
        r2 = np->q[2 * i] * np->q[2 * i] + np->q[2 * i + 1] * np->q[2 * i + 1];
        if (!(r2 < 1) || !tan_of(np->q[2 * i], np->q[2 * i + 1], &np->t[2 * i], &np->t[2 * i + 1])) {
            norm_free(np);
            return fail(err, FXD_E_MODEL, (long)i,
                        "photo point (%.6g, %.6g) is outside the sphere: x'^2 + z'^2 = %.6g f^2 >= f^2",
                        p->x, p->z, r2);
        }
        np->c[0] += p->X;
        np->c[1] += p->Y;
        np->c[2] += p->Z;
    }
    for (i = 0; i < 3; i++)
        np->c[i] /= (double)n;
    for (i = 0; i < n; i++) {
        double d0 = pts[i].X - np->c[0], d1 = pts[i].Y - np->c[1], d2 = pts[i].Z - np->c[2];
        s += sqrt(d0 * d0 + d1 * d1 + d2 * d2);
    }
    s /= (double)n;
    if (!(s > 0) || !isfinite(s)) {
        norm_free(np);
        return fail(err, FXD_E_MODEL, -1, "all control points are at one place");
    }
    np->a = sqrt(3.0) / s;
    fxdi_lsq_init(&q3, 3);
    for (i = 0; i < n; i++) {
        double *X = np->Xn + 3 * i;
        X[0] = np->a * (pts[i].X - np->c[0]);
        X[1] = np->a * (pts[i].Y - np->c[1]);
        X[2] = np->a * (pts[i].Z - np->c[2]);
        fxdi_lsq_add(&q3, X, 0);
    }
    fxdi_lsq_null(&q3, v, sv);
    if (!(sv[1] > PLANAR_RATIO * sv[0])) {
        norm_free(np);
        return fail(err, FXD_E_MODEL, -1, "the control points are collinear");
    }
    if (!(sv[2] > PLANAR_RATIO * sv[0])) {
        norm_free(np);
        return fail(err, FXD_E_MODEL, -1,
                    "the control points are coplanar (spread %.3g of %.3g): the 3D DLT needs "
                    "points off one plane", sv[2], sv[0]);
    }
    return FXD_OK;
}

/* Normalised l (l_n) -> caller's l, f and depth sign. */
static int denormalise(const norm_pts *np, const double *ln, double f, fxd_calib_coeffs *c,
                       fxd_calib_error *err)
{
    double Pn[12], P[12], T[16], dmax = 0;
    size_t i;
    int r, k, j;
    p_of_l(ln, 1, Pn);
    memset(T, 0, sizeof T);
    for (i = 0; i < 3; i++) {
        T[i * 4 + i] = np->a;
        T[i * 4 + 3] = -np->a * np->c[i];
    }
    T[15] = 1;
    for (r = 0; r < 3; r++)
        for (k = 0; k < 4; k++) {
            double s = 0;
            for (j = 0; j < 4; j++)
                s += Pn[r * 4 + j] * T[j * 4 + k];
            P[r * 4 + k] = (r < 2 ? f : 1.0) * s;
        }
    /* D of the points (normalised) is P3 . X~ (> 0); at the origin it is P[11] */
    for (i = 0; i < np->n; i++) {
        const double *X = np->Xn + 3 * i;
        dmax = fmax(dmax, fabs(Pn[8] * X[0] + Pn[9] * X[1] + Pn[10] * X[2] + Pn[11]));
    }
    if (!(fabs(P[11]) > ORIGIN_RATIO * dmax))
        return fail(err, FXD_E_MODEL, -1,
                    "the object origin lies in the camera's principal plane, where the l "
                    "coefficients are undefined: move the origin of the object coordinates");
    for (j = 0; j < 4; j++) {
        c->l[j] = -P[j] / P[11];
        c->l[4 + j] = -P[4 + j] / P[11];
    }
    c->l[8] = P[8] / P[11];
    c->l[9] = P[9] / P[11];
    c->l[10] = P[10] / P[11];
    c->depth_sign = P[11] > 0 ? 1 : -1;
    c->f = f;
    for (j = 0; j < 11; j++)
        if (!isfinite(c->l[j]))
            return fail(err, FXD_E_MODEL, -1, "the solution is not finite");
    return FXD_OK;
}

/* Homogeneous P (3 x 4) -> l_n with P34 = 1; every point must have D > 0. */
static int l_of_p(const norm_pts *np, const double *P, double *ln, fxd_calib_error *err)
{
    double s = P[11], dmax = 0;
    size_t i;
    int j;
    for (i = 0; i < np->n; i++) {
        const double *X = np->Xn + 3 * i;
        dmax = fmax(dmax, fabs(P[8] * X[0] + P[9] * X[1] + P[10] * X[2] + P[11]));
    }
    if (!(fabs(s) > 1e-12 * dmax))
        return fail(err, FXD_E_MODEL, -1,
                    "the control points lie on both sides of the camera's principal plane");
    for (j = 0; j < 4; j++) {
        ln[j] = -P[j] / s;
        ln[4 + j] = -P[4 + j] / s;
    }
    ln[8] = P[8] / s;
    ln[9] = P[9] / s;
    ln[10] = P[10] / s;
    for (i = 0; i < np->n; i++) {
        const double *X = np->Xn + 3 * i;
        if (!(ln[8] * X[0] + ln[9] * X[1] + ln[10] * X[2] + 1 > 0))
            return fail(err, FXD_E_MODEL, (long)i,
                        "the control points lie on both sides of the camera's principal plane");
    }
    return FXD_OK;
}

/* FDLT on the normalised points: l_n. */
static int fdlt_n(const norm_pts *np, double *ln, unsigned *rounds, fxd_calib_error *err)
{
    double ct[2] = { 0, 0 }, sd = 0, s, P[12], Pp[12], prev[11], sv[12];
    size_t i;
    unsigned round;
    int st, have_prev = 0;
    for (i = 0; i < np->n; i++) {
        ct[0] += np->t[2 * i];
        ct[1] += np->t[2 * i + 1];
    }
    ct[0] /= (double)np->n;
    ct[1] /= (double)np->n;
    for (i = 0; i < np->n; i++)
        sd += hypot(np->t[2 * i] - ct[0], np->t[2 * i + 1] - ct[1]);
    sd /= (double)np->n;
    if (!(sd > 0))
        return fail(err, FXD_E_MODEL, -1, "all photo points are at one place");
    s = sqrt(2.0) / sd;
    for (round = 0; round < FDLT_ROUNDS; round++) {
        fxdi_lsq q;
        double v[12], change = 0, big = 0;
        int j;
        fxdi_lsq_init(&q, 12);
        for (i = 0; i < np->n; i++) {
            const double *X = np->Xn + 3 * i;
            double Xh[4] = { X[0], X[1], X[2], 1 }, tx = s * (np->t[2 * i] - ct[0]),
                   tz = s * (np->t[2 * i + 1] - ct[1]), w = 1, W[4] = { 1, 0, 0, 1 };
            double ex[12], ez[12], a[12], b[12];
            if (have_prev) {
                double qx, qz, D = Pp[8] * X[0] + Pp[9] * X[1] + Pp[10] * X[2] + Pp[11];
                if (!(fabs(D) > 0))
                    return fail(err, FXD_E_MODEL, (long)i, "the point lies in the camera's principal plane");
                w = 1 / D;
                photo_of(np->t[2 * i], np->t[2 * i + 1], &qx, &qz, W);
            }
            for (j = 0; j < 4; j++) {
                ex[j] = -Xh[j];
                ex[4 + j] = 0;
                ex[8 + j] = tx * Xh[j];
                ez[j] = 0;
                ez[4 + j] = -Xh[j];
                ez[8 + j] = tz * Xh[j];
            }
            for (j = 0; j < 12; j++) {
                a[j] = w * (W[0] * ex[j] + W[1] * ez[j]);
                b[j] = w * (W[2] * ex[j] + W[3] * ez[j]);
            }
            fxdi_lsq_add(&q, a, 0);
            fxdi_lsq_add(&q, b, 0);
        }
        if ((st = fxdi_lsq_null(&q, v, sv)) != FXD_OK)
            return fail(err, FXD_E_MODEL, -1, "the FDLT system is not finite");
        if (!(sv[10] > NULL_RATIO * sv[0]))
            return fail(err, FXD_E_MODEL, -1,
                        "the FDLT system is singular (singular values %.3g .. %.3g): the "
                        "control points do not determine the camera", sv[0], sv[10]);
        /* P' in the image-normalised frame -> P in the f-normalised one:
         * P = H^-1 P', H^-1 = [1/s 0 ct0; 0 1/s ct1; 0 0 1] */
        for (j = 0; j < 4; j++) {
            P[j] = v[j] / s + ct[0] * v[8 + j];
            P[4 + j] = v[4 + j] / s + ct[1] * v[8 + j];
            P[8 + j] = v[8 + j];
        }
        /* keep the scale and sign that the weights were made with */
        memcpy(Pp, v, sizeof Pp);
        if ((st = l_of_p(np, P, ln, err)) != FXD_OK)
            return st;
        if (have_prev) {
            for (j = 0; j < 11; j++) {
                change = fmax(change, fabs(ln[j] - prev[j]));
                big = fmax(big, fabs(ln[j]));
            }
        }
        memcpy(prev, ln, sizeof prev);
        if (have_prev && change <= FDLT_TOL * big)
            break;
        have_prev = 1;
    }
    *rounds = round + 1;
    return FXD_OK;
}

/* ---- FDDLT: Levenberg-Marquardt on the photo residuals ------------------------------ */

#define NPAR 16

/* Photo prediction of point i for parameters th (l_n[11], dn[5]); with
 * A != NULL also the 2 x 16 Jacobian d(photo)/d(th). 0 when the point has
 * no image (behind, or past a fold of the correction). */
static int predict(const norm_pts *np, size_t i, const double *th, double *px, double *pz,
                   double *A)
{
    const double *X = np->Xn + 3 * i, *l = th, *d = th + 11;
    const double Xh[4] = { X[0], X[1], X[2], 1 };
    double D = l[8] * X[0] + l[9] * X[1] + l[10] * X[2] + 1, Ax, Az, tix, tiz, x0, z0, tx, tz;
    double Jc[4], Jci[4], J6[4], qx, qz, G[2 * NPAR], M[4], B[10];
    int j;
    if (!(D > 0) || !pp_of(l, &x0, &z0))
        return 0;
    Ax = l[0] * X[0] + l[1] * X[1] + l[2] * X[2] + l[3];
    Az = l[4] * X[0] + l[5] * X[1] + l[6] * X[2] + l[7];
    tix = -Ax / D;
    tiz = -Az / D;
    if (np->photo) {
        /* ideal -> eq. 6 -> the photo point q with q + delta(q) = that */
        double cx, cz;
        photo_of(tix, tiz, &cx, &cz, J6);
        if (!uncorrect(d, 0, 0, cx, cz, &qx, &qz, Jc))
            return 0;
    } else {
        if (!uncorrect(d, x0, z0, tix, tiz, &tx, &tz, Jc))
            return 0;
        photo_of(tx, tz, &qx, &qz, J6);
    }
    *px = qx;
    *pz = qz;
    if (!isfinite(qx) || !isfinite(qz))
        return 0;
    if (!A)
        return 1;
    memset(G, 0, sizeof G);
    /* G = d(ideal)/dl, for l: -(X~)/D and -t (X)/D */
    for (j = 0; j < 4; j++) {
        G[j] = -Xh[j] / D;
        G[NPAR + 4 + j] = -Xh[j] / D;
    }
    for (j = 0; j < 3; j++) {
        G[8 + j] = -tix * X[j] / D;
        G[NPAR + 8 + j] = -tiz * X[j] / D;
    }
    if (!(fabs(inv2(Jc, Jci)) > 0))
        return 0;
    if (np->photo) {
        /* (I + Jd) dq = J6(ti) d(ideal) - basis dk */
        double H[2 * NPAR];
        for (j = 0; j < 11; j++) {
            H[j] = J6[0] * G[j] + J6[1] * G[NPAR + j];
            H[NPAR + j] = J6[2] * G[j] + J6[3] * G[NPAR + j];
        }
        correction_basis(0, 0, qx, qz, B);
        for (j = 0; j < 5; j++) {
            H[11 + j] = -B[j];
            H[NPAR + 11 + j] = -B[5 + j];
        }
        for (j = 0; j < NPAR; j++) {
            A[j] = Jci[0] * H[j] + Jci[1] * H[NPAR + j];
            A[NPAR + j] = Jci[2] * H[j] + Jci[3] * H[NPAR + j];
        }
        return 1;
    }
    {
        /* the principal point's part: d(delta)/d(x0, z0) = -(Jc - I) at t */
        double S = l[8] * l[8] + l[9] * l[9] + l[10] * l[10], dx0[11], dz0[11], dc[4];
        memset(dx0, 0, sizeof dx0);
        memset(dz0, 0, sizeof dz0);
        for (j = 0; j < 3; j++) {
            dx0[j] = -l[8 + j] / S;
            dz0[4 + j] = -l[8 + j] / S;
            dx0[8 + j] = (-l[j] - 2 * l[8 + j] * x0) / S;
            dz0[8 + j] = (-l[4 + j] - 2 * l[8 + j] * z0) / S;
        }
        dc[0] = -(Jc[0] - 1);
        dc[1] = -Jc[1];
        dc[2] = -Jc[2];
        dc[3] = -(Jc[3] - 1);
        for (j = 0; j < 11; j++) {
            G[j] -= dc[0] * dx0[j] + dc[1] * dz0[j];
            G[NPAR + j] -= dc[2] * dx0[j] + dc[3] * dz0[j];
        }
    }
    correction_basis(x0, z0, tx, tz, B);
    for (j = 0; j < 5; j++) {
        G[11 + j] = -B[j];
        G[NPAR + 11 + j] = -B[5 + j];
    }
    /* d(photo)/d(th) = J6 (I + Jdelta)^-1 G */
    mul2(J6, Jci, M);
    for (j = 0; j < NPAR; j++) {
        A[j] = M[0] * G[j] + M[1] * G[NPAR + j];
        A[NPAR + j] = M[2] * G[j] + M[3] * G[NPAR + j];
    }
    return 1;
}

/* Sum of squared photo residuals; -1 when a point has no image. */
static double cost_of(const norm_pts *np, const double *th)
{
    double c = 0, px, pz;
    size_t i;
    for (i = 0; i < np->n; i++) {
        if (!predict(np, i, th, &px, &pz, NULL))
            return -1;
        c += (np->q[2 * i] - px) * (np->q[2 * i] - px) +
             (np->q[2 * i + 1] - pz) * (np->q[2 * i + 1] - pz);
    }
    return c;
}

static int fddlt_n(const norm_pts *np, double *th, const fxd_calib_opts *o, unsigned *iters,
                   fxd_calib_error *err)
{
    double cost = cost_of(np, th), lambda = 1e-3;
    unsigned it;
    int converged = 0;
    if (cost < 0)
        return fail(err, FXD_E_MODEL, -1, "the FDLT start has a point without an image");
    for (it = 0; it < o->max_iter && !converged; it++) {
        fxdi_lsq q;
        double A[2 * NPAR], cn[NPAR], px, pz;
        size_t i;
        unsigned j, rej;
        fxdi_lsq_init(&q, NPAR);
        for (i = 0; i < np->n; i++) {
            if (!predict(np, i, th, &px, &pz, A))
                return fail(err, FXD_E_MODEL, (long)i, "the point has no image during the FDDLT solve");
            fxdi_lsq_add(&q, A, np->q[2 * i] - px);
            fxdi_lsq_add(&q, A + NPAR, np->q[2 * i + 1] - pz);
        }
        for (j = 0; j < NPAR; j++) {
            unsigned r;
            double s = 0;
            for (r = 0; r <= j; r++)
                s += q.R[r * NPAR + j] * q.R[r * NPAR + j];
            cn[j] = sqrt(s);
            if (!(cn[j] > 0) || !isfinite(cn[j]))
                return fail(err, FXD_E_MODEL, -1, "the FDDLT system is singular: a parameter has no effect");
        }
        for (rej = 0; rej < LM_MAX_REJECT; rej++) {
            fxdi_lsq qd = q;
            double delta[NPAR], tn[NPAR], cnew, dn2 = 0, tn2 = 0;
            double row[NPAR];
            for (j = 0; j < NPAR; j++) {
                memset(row, 0, sizeof row);
                row[j] = sqrt(lambda) * cn[j];
                fxdi_lsq_add(&qd, row, 0);
            }
            if (fxdi_lsq_solve(&qd, 1e-300, delta, NULL, NULL) != FXD_OK) {
                lambda *= 10;
                continue;
            }
            for (j = 0; j < NPAR; j++) {
                tn[j] = th[j] + delta[j];
                dn2 += (delta[j] * cn[j]) * (delta[j] * cn[j]);
                tn2 += (th[j] * cn[j]) * (th[j] * cn[j]);
            }
            cnew = cost_of(np, tn);
            if (cnew >= 0 && cnew <= cost) {
                memcpy(th, tn, sizeof tn);
                if (sqrt(dn2) <= o->tol * (sqrt(tn2) + o->tol) || cnew == cost ||
                    cost - cnew <= 1e-15 * cost)
                    converged = 1;
                cost = cnew;
                lambda = fmax(lambda / 10, 1e-12);
                break;
            }
            if (sqrt(dn2) <= o->tol * (sqrt(tn2) + o->tol)) {
                converged = 1; /* no step lowers the cost: at the rounding floor */
                break;
            }
            lambda *= 10;
        }
        if (rej == LM_MAX_REJECT)
            break;
    }
    *iters = it;
    if (!converged)
        return fail(err, FXD_E_MODEL, -1, "the FDDLT solve did not converge in %u iterations", it);
    /* rank at the solution: are the 16 unknowns determined? */
    {
        fxdi_lsq q;
        double A[2 * NPAR], px, pz, x[NPAR], cond = 0;
        size_t i;
        fxdi_lsq_init(&q, NPAR);
        for (i = 0; i < np->n; i++) {
            if (!predict(np, i, th, &px, &pz, A))
                return fail(err, FXD_E_MODEL, (long)i, "the point has no image in the FDDLT solution");
            fxdi_lsq_add(&q, A, 0);
            fxdi_lsq_add(&q, A + NPAR, 0);
        }
        if (fxdi_lsq_solve(&q, JAC_RCOND, x, NULL, &cond) != FXD_OK)
            return fail(err, FXD_E_MODEL, -1,
                        "the FDDLT system is singular (condition %.3g): the control points do "
                        "not determine the distortion", cond);
    }
    return FXD_OK;
}

int fxd_calib_solve(const fxd_calib_point *pts, size_t n, double f, fxd_calib_method method,
                    const fxd_calib_opts *opts, fxd_calib_result *res, double *resid,
                    fxd_calib_error *err)
{
    fxd_calib_opts o = opts ? *opts : fxd_calib_opts_default();
    norm_pts np;
    double th[NPAR], ss = 0, sx = 0, sz = 0, mx = 0, tmax = 0;
    fxd_calib_result r;
    unsigned need = method != FXD_CALIB_FDLT ? FXD_CALIB_FDDLT_MIN : FXD_CALIB_FDLT_MIN, u;
    size_t i;
    int st;
    ok(err);
    if (!pts || !res)
        return fail(err, FXD_E_ARG, -1, "no points or no result");
    if ((unsigned)method > FXD_CALIB_FDDLT_PHOTO)
        return fail(err, FXD_E_ARG, -1, "unknown method");
    if (n > FXD_CALIB_MAX_POINTS)
        return fail(err, FXD_E_ARG, -1, "%zu points: at most %u", n, FXD_CALIB_MAX_POINTS);
    if (!(f > 0) || !isfinite(f))
        return fail(err, FXD_E_MODEL, -1, "the focal length must be above 0");
    if (o.max_iter == 0 || !(o.tol > 0))
        return fail(err, FXD_E_ARG, -1, "bad options");
    if (n < need)
        return fail(err, FXD_E_MODEL, -1, "%s needs at least %u control points, not %zu",
                    method != FXD_CALIB_FDLT ? "FDDLT" : "FDLT", need, n);
    if ((st = normalise(pts, n, f, &np, err)) != FXD_OK)
        return st;
    memset(&r, 0, sizeof r);
    memset(th, 0, sizeof th);
    np.photo = method == FXD_CALIB_FDDLT_PHOTO;
    st = fdlt_n(&np, th, &r.iterations, err);
    if (st == FXD_OK && method != FXD_CALIB_FDLT) {
        unsigned it = 0;
        st = fddlt_n(&np, th, &o, &it, err);
        r.iterations = it;
    }
    if (st != FXD_OK) {
        norm_free(&np);
        return st;
    }
    r.c.method = method;
    st = denormalise(&np, th, f, &r.c, err);
    if (st == FXD_OK) {
        double f2 = f * f;
        if (method != FXD_CALIB_FDLT) {
            r.c.dist[0] = th[11] / f2;
            r.c.dist[1] = th[12] / (f2 * f2);
            r.c.dist[2] = th[13] / (f2 * f2 * f2);
            r.c.dist[3] = th[14] / f;
            r.c.dist[4] = th[15] / f;
        }
        if (fxd_calib_coeffs_check(&r.c) != FXD_OK)
            st = fail(err, FXD_E_MODEL, -1, "the solution is not a camera");
    }
    /* residuals: measured minus the normalised model, times f */
    for (i = 0; st == FXD_OK && i < n; i++) {
        double px, pz, vx, vz;
        if (!predict(&np, i, th, &px, &pz, NULL)) {
            st = fail(err, FXD_E_MODEL, (long)i, "the point has no image in the solution");
            break;
        }
        vx = (np.q[2 * i] - px) * f;
        vz = (np.q[2 * i + 1] - pz) * f;
        if (resid) {
            resid[2 * i] = vx;
            resid[2 * i + 1] = vz;
        }
        sx += vx * vx;
        sz += vz * vz;
        ss += vx * vx + vz * vz;
        mx = fmax(mx, hypot(vx, vz));
        tmax = fmax(tmax, asin(fmin(1.0, hypot(np.q[2 * i], np.q[2 * i + 1]))));
    }
    norm_free(&np);
    if (st != FXD_OK)
        return st;
    {
        fxd_calib_camera cam;
        if (fxd_calib_camera_from(&r.c, &cam) != FXD_OK)
            return fail(err, FXD_E_MODEL, -1, "the solution is not a camera");
        for (i = 0; i < n; i++) {
            double xi, zi, ry, rx;
            if (fxd_calib_ideal(&r.c, pts[i].x, pts[i].z, &xi, &zi) != FXD_OK)
                return fail(err, FXD_E_MODEL, (long)i, "the point has no ray in the solution");
            ry = (zi - cam.z0) / cam.cz;
            rx = (xi - cam.x0 - cam.skew * ry) / cam.cx;
            r.field_max = fmax(r.field_max, atan(hypot(rx, ry)));
        }
    }
    u = method != FXD_CALIB_FDLT ? 16u : 11u;
    r.n = n;
    r.rms = sqrt(ss / (double)n);
    r.rms_x = sqrt(sx / (double)n);
    r.rms_z = sqrt(sz / (double)n);
    r.sigma0 = 2 * n > u ? sqrt(ss / (double)(2 * n - u)) : 0;
    r.max_resid = mx;
    r.theta_max = tmax;
    *res = r;
    return FXD_OK;
}

/* ---- Forward intersection ------------------------------------------------------------ */

#define INTERSECT_ROUNDS 8

int fxd_calib_intersect(const fxd_calib_coeffs *const *photos, unsigned count,
                        const double *xz, double sigma_apriori, fxd_calib_xyz *out,
                        fxd_calib_error *err)
{
    double X[3] = { 0, 0, 0 }, cov[9], ideal[64][2], W[64][4], dn[5], x0, z0;
    unsigned k, round;
    int have = 0, st;
    fxdi_lsq q;
    ok(err);
    if (!photos || !xz || !out)
        return fail(err, FXD_E_ARG, -1, "no photos or no output");
    if (count < 2 || count > 64)
        return fail(err, FXD_E_MODEL, -1, "forward intersection needs 2 to 64 photos, not %u", count);
    if (!(sigma_apriori >= 0) || !isfinite(sigma_apriori))
        return fail(err, FXD_E_ARG, -1, "bad a-priori sigma");
    for (k = 0; k < count; k++) {
        const fxd_calib_coeffs *c = photos[k];
        double ix, iz;
        if (!c || fxd_calib_coeffs_check(c) != FXD_OK)
            return fail(err, FXD_E_MODEL, (long)k, "photo %u: invalid coefficients", k + 1);
        dist_norm(c, dn);
        pp_of(c->l, &x0, &z0);
        if (!isfinite(xz[2 * k]) || !isfinite(xz[2 * k + 1]) ||
            !ideal_n(c, dn, x0 / c->f, z0 / c->f, xz[2 * k] / c->f, xz[2 * k + 1] / c->f, &ix, &iz,
                     W[k]))
            return fail(err, FXD_E_MODEL, (long)k,
                        "photo %u: point (%.6g, %.6g) is outside the sphere (x'^2 + z'^2 >= f^2)",
                        k + 1, xz[2 * k], xz[2 * k + 1]);
        ideal[k][0] = ix * c->f;
        ideal[k][1] = iz * c->f;
    }
    for (round = 0; round < INTERSECT_ROUNDS; round++) {
        double Xn[3];
        fxdi_lsq_init(&q, 3);
        for (k = 0; k < count; k++) {
            const double *l = photos[k]->l;
            double ix = ideal[k][0], iz = ideal[k][1], w = 1, ax[3], az[3], bx, bz, a[3], b[3];
            int j;
            if (have) {
                double D = l[8] * X[0] + l[9] * X[1] + l[10] * X[2] + 1;
                if (!(fabs(D) > 0))
                    return fail(err, FXD_E_MODEL, (long)k, "photo %u: the point lies in its principal plane", k + 1);
                w = 1 / D;
            }
            /* (l1 + x l9) X + (l2 + x l10) Y + (l3 + x l11) Z = -(l4 + x) */
            for (j = 0; j < 3; j++) {
                ax[j] = l[j] + ix * l[8 + j];
                az[j] = l[4 + j] + iz * l[8 + j];
            }
            bx = -(l[3] + ix);
            bz = -(l[7] + iz);
            /* w: tangent-plane residuals; W (photo per ideal-point, times f
             * back to the image unit of this photo): photo residuals */
            for (j = 0; j < 3; j++) {
                a[j] = w * (W[k][0] * ax[j] + W[k][1] * az[j]);
                b[j] = w * (W[k][2] * ax[j] + W[k][3] * az[j]);
            }
            fxdi_lsq_add(&q, a, w * (W[k][0] * bx + W[k][1] * bz));
            fxdi_lsq_add(&q, b, w * (W[k][2] * bx + W[k][3] * bz));
        }
        st = fxdi_lsq_solve(&q, 1e-12, Xn, cov, NULL);
        if (st != FXD_OK)
            return fail(err, FXD_E_MODEL, -1, "the rays do not intersect (a singular system)");
        if (have && fabs(Xn[0] - X[0]) + fabs(Xn[1] - X[1]) + fabs(Xn[2] - X[2]) <=
                        1e-15 * (fabs(Xn[0]) + fabs(Xn[1]) + fabs(Xn[2]))) {
            memcpy(X, Xn, sizeof X);
            break;
        }
        memcpy(X, Xn, sizeof X);
        have = 1;
    }
    /* residuals (photo units) and errors */
    {
        double vv = q.rss, s0;
        int j;
        unsigned dof = 2 * count - 3;
        s0 = sigma_apriori > 0 ? sigma_apriori : sqrt(vv / dof);
        for (j = 0; j < 3; j++) {
            out->X[j] = X[j];
            out->m[j] = s0 * sqrt(fmax(cov[j * 3 + j], 0));
        }
        out->sigma0 = s0;
        out->resid_rms = sqrt(vv / count);
        for (j = 0; j < 3; j++)
            if (!isfinite(out->X[j]) || !isfinite(out->m[j]))
                return fail(err, FXD_E_MODEL, -1, "the intersection is not finite");
    }
    return FXD_OK;
}

/* ---- Export as a lens ------------------------------------------------------------------ */

#define FIT_STEPS 1024 /* radial steps of a spoke (the field edge is found to 1/FIT_STEPS) */
#define FIT_KEEP 32    /* every FIT_KEEP-th step is a fit sample */
#define FIT_SPOKES 64
#define FIT_ITER 50
#define FIT_PAR 11     /* e_x e_z k1 k2 k3 p1 p2 b a tx ty */

static void mat3v(const double M[9], const double v[3], double o[3])
{
    o[0] = M[0] * v[0] + M[1] * v[1] + M[2] * v[2];
    o[1] = M[3] * v[0] + M[4] * v[1] + M[5] * v[2];
    o[2] = M[6] * v[0] + M[7] * v[1] + M[8] * v[2];
}

/* R = Rx(tx) Ry(ty) and its derivatives by tx and ty. */
static void turn(double tx, double ty, double R[9], double Rtx[9], double Rty[9])
{
    double cx = cos(tx), sx = sin(tx), cy = cos(ty), sy = sin(ty);
    /* Rx = [1 0 0; 0 cx -sx; 0 sx cx], Ry = [cy 0 sy; 0 1 0; -sy 0 cy] */
    R[0] = cy;       R[1] = 0;   R[2] = sy;
    R[3] = sx * sy;  R[4] = cx;  R[5] = -sx * cy;
    R[6] = -cx * sy; R[7] = sx;  R[8] = cx * cy;
    if (!Rtx || !Rty)
        return;
    Rtx[0] = 0;        Rtx[1] = 0;   Rtx[2] = 0;
    Rtx[3] = cx * sy;  Rtx[4] = -sx; Rtx[5] = -cx * cy;
    Rtx[6] = sx * sy;  Rtx[7] = cx;  Rtx[8] = -sx * cy;
    Rty[0] = -sy;      Rty[1] = 0;   Rty[2] = cy;
    Rty[3] = sx * cy;  Rty[4] = 0;   Rty[5] = sx * sy;
    Rty[6] = -cx * cy; Rty[7] = 0;   Rty[8] = -cx * sy;
}

/* li-li correction (distortion.c's, about the origin) with its Jacobian. */
static void lili(const double *c, double a, double b, double *u, double *v, double J[4])
{
    correction(c, 0, 0, a, b, u, v, J);
    *u += a;
    *v += b;
    J[0] += 1;
    J[3] += 1;
}

int fxd_calib_to_lens(const fxd_calib_coeffs *c, const fxd_calib_lens_opts *opts,
                      fxd_lens *lens, fxd_calib_lens_fit *fit, fxd_calib_error *err)
{
    fxd_calib_camera cam;
    double Kn[6], dn[5], x0n, z0n, fpx, par[FIT_PAR] = { 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0 }, half;
    double (*smp)[4];
    unsigned ns = 0, used, j, k, it;
    fxd_lens L;
    fxd_distortion d;
    double fold = -1, sum2 = 0, worst = 0;
    int st;
    ok(err);
    if (!c || !opts || !lens)
        return fail(err, FXD_E_ARG, -1, "no coefficients, options or lens");
    if ((st = fxd_calib_camera_from(c, &cam)) != FXD_OK)
        return fail(err, st, -1, "the coefficients are not a camera");
    if (!(opts->pitch > 0) || !isfinite(opts->pitch) || !(opts->fov > 0) || !(opts->fov < M_PI) ||
        opts->width == 0 || opts->height == 0 || !isfinite(opts->cx) || !isfinite(opts->cy))
        return fail(err, FXD_E_MODEL, -1, "lens options out of range");
    fpx = c->f / opts->pitch;
    half = opts->fov / 2;
    /* K / f: ray = K^-1 (t, 1) in f-normalised tangent units */
    Kn[0] = cam.cx / c->f;
    Kn[1] = cam.skew / c->f;
    Kn[2] = cam.x0 / c->f;
    Kn[3] = cam.cz / c->f;
    Kn[4] = cam.z0 / c->f;
    dist_norm(c, dn);
    x0n = cam.x0 / c->f;
    z0n = cam.z0 / c->f;
    smp = (double (*)[4])malloc((FIT_SPOKES * (FIT_STEPS / FIT_KEEP) + 1) * sizeof *smp);
    if (!smp)
        return fail(err, FXD_E_NOMEM, -1, "out of memory");
    /* samples: photo point q (normalised) -> the orthographic point of its
     * ray, outward along each spoke while the ray stays inside the field
     * (the correction moves rays, so the photo radius of the field's edge
     * is not sin(fov / 2)) and the ray angle keeps growing */
    for (k = 0; k < FIT_SPOKES; k++) {
        double al = 2 * M_PI * k / FIT_SPOKES, prev = -1, rmax = sin(fmin(1.45 * half, 0.499 * M_PI));
        for (j = k ? 1 : 0; j <= FIT_STEPS; j++) {
            double rho = rmax * j / FIT_STEPS, qx = rho * cos(al), qz = rho * sin(al);
            double tx, tz, ry, rx, nr, th;
            if (!ideal_n(c, dn, x0n, z0n, qx, qz, &tx, &tz, NULL))
                break;
            /* K^-1 (tx, tz, 1) */
            ry = (tz - Kn[4]) / Kn[3];
            rx = (tx - Kn[2] - Kn[1] * ry) / Kn[0];
            nr = sqrt(rx * rx + ry * ry + 1);
            th = acos(1 / nr);
            if (!isfinite(nr) || th > half || th < prev)
                break;
            prev = th;
            if (j % FIT_KEEP)
                continue;
            smp[ns][0] = qx;
            smp[ns][1] = qz;
            smp[ns][2] = rx / nr;
            smp[ns][3] = ry / nr;
            ns++;
        }
    }
    if (ns < 50) {
        free(smp);
        return fail(err, FXD_E_MODEL, -1, "the field has no samples");
    }
    if (c->method != FXD_CALIB_FDDLT_PHOTO) {
        /* FDLT and FDDLT: the li-li-tangent lens is the calibration itself
         * (docs/lens.md): distorted point = photo point / f, its tangent
         * point (eq. 1) corrected about (x0, z0), then K^-1; no fit */
        double tc[10];
        unsigned n;
        tc[0] = dn[0];
        tc[1] = dn[1];
        tc[2] = dn[2];
        tc[3] = dn[3];
        tc[4] = dn[4];
        tc[5] = x0n;
        tc[6] = z0n;
        tc[7] = Kn[0];
        tc[8] = Kn[3];
        tc[9] = Kn[1];
        n = tc[7] != 1 || tc[8] != 1 || tc[9] != 0 ? 10 : tc[5] != 0 || tc[6] != 0 ? 7 : 5;
        st = fxd_lens_init(&L, FXD_PROJ_ORTHOGRAPHIC, opts->width, opts->height, opts->cx,
                           opts->cy, fpx, opts->fov);
        if (st == FXD_OK)
            st = fxd_distortion_init(&d, FXD_DIST_LI_LI_TANGENT, tc, n);
        if (st != FXD_OK) {
            free(smp);
            return fail(err, FXD_E_MODEL, -1, "the lens is out of range (%s)", fxd_status_str(st));
        }
        goto check;
    }
    /* Gauss-Newton on the centre offset e (/ f), k1 k2 k3 p1 p2, the aspect
     * b (fy = f (1 + b)), the skew a and a small turn (tx about x, ty about
     * y) of the lens frame against K's camera frame, which absorb a K that
     * is not f I (a principal point off the centre is, to first order, a
     * turned camera):
     *   d = (q_x - e_x - a d_z, (q_z - e_z) / (1 + b)),
     *   d + delta(d) = (x, y) of Rx(tx) Ry(ty) ray */
    for (it = 0; it < FIT_ITER; it++) {
        fxdi_lsq q;
        double step[FIT_PAR], big = 0, sz = 0, R[9], Rx_[9], Ry_[9];
        unsigned i;
        turn(par[9], par[10], R, Rx_, Ry_);
        fxdi_lsq_init(&q, FIT_PAR);
        for (i = 0; i < ns; i++) {
            double s1 = 1 + par[7], dz = (smp[i][1] - par[1]) / s1, dx = smp[i][0] - par[0] - par[8] * dz;
            double u, v, J[4], B[10], D[2][4], rx[FIT_PAR], rz[FIT_PAR], ray[3], tg[3], ta[3], tb[3];
            ray[0] = smp[i][2];
            ray[1] = smp[i][3];
            ray[2] = sqrt(fmax(0, 1 - ray[0] * ray[0] - ray[1] * ray[1]));
            mat3v(R, ray, tg);
            mat3v(Rx_, ray, ta);
            mat3v(Ry_, ray, tb);
            lili(par + 2, dx, dz, &u, &v, J);
            correction_basis(0, 0, dx, dz, B);
            /* d(d)/d(e_x, e_z, b, a) */
            D[0][0] = -1;
            D[1][0] = 0;
            D[0][1] = par[8] / s1;
            D[1][1] = -1 / s1;
            D[0][2] = par[8] * dz / s1;
            D[1][2] = -dz / s1;
            D[0][3] = -dz;
            D[1][3] = 0;
            for (j = 0; j < 4; j++) {
                unsigned col = j < 2 ? j : j + 5;
                rx[col] = J[0] * D[0][j] + J[1] * D[1][j];
                rz[col] = J[2] * D[0][j] + J[3] * D[1][j];
            }
            for (j = 0; j < 5; j++) {
                rx[2 + j] = B[j];
                rz[2 + j] = B[5 + j];
            }
            rx[9] = -ta[0];
            rz[9] = -ta[1];
            rx[10] = -tb[0];
            rz[10] = -tb[1];
            fxdi_lsq_add(&q, rx, tg[0] - u);
            fxdi_lsq_add(&q, rz, tg[1] - v);
        }
        if (fxdi_lsq_solve(&q, 1e-14, step, NULL, NULL) != FXD_OK) {
            free(smp);
            return fail(err, FXD_E_MODEL, -1, "the lens fit is singular");
        }
        for (j = 0; j < FIT_PAR; j++) {
            par[j] += step[j];
            sz = fmax(sz, fabs(step[j]));
            big = fmax(big, fabs(par[j]));
        }
        if (sz <= 1e-15 * (big + 1e-3))
            break;
    }
    for (j = 0; j < FIT_PAR; j++)
        if (!isfinite(par[j])) {
            free(smp);
            return fail(err, FXD_E_MODEL, -1, "the lens fit is not finite");
        }
    if (!(par[7] > -0.5 && par[7] < 1) || !(fabs(par[8]) < 0.5)) {
        free(smp);
        return fail(err, FXD_E_MODEL, -1,
                    "the calibration is far from the sphere model (aspect %.3g, skew %.3g): no lens",
                    1 + par[7], par[8]);
    }
    st = fxd_lens_init_intrinsics(&L, FXD_PROJ_ORTHOGRAPHIC, opts->width, opts->height, fpx,
                                  fpx * (1 + par[7]), opts->cx + par[0] * fpx,
                                  opts->cy + par[1] * fpx, par[8], opts->fov);
    if (st != FXD_OK) {
        free(smp);
        return fail(err, FXD_E_MODEL, -1, "the lens is out of range (%s)", fxd_status_str(st));
    }
    fxd_distortion_init(&d, FXD_DIST_LI_LI, par + 2, 5);
check:
    st = fxd_lens_set_distortion(&L, &d, &fold);
    if (st != FXD_OK) {
        free(smp);
        if (fold >= 0)
            return fail(err, FXD_E_MODEL, -1,
                        "the %s correction folds back at theta = %.4g deg, inside the "
                        "field (fov/2 = %.4g deg): use a smaller field",
                        fxd_distortion_name(d.model), fold * 180 / M_PI, half * 180 / M_PI);
        return fail(err, FXD_E_MODEL, -1, "the %s coefficients are invalid",
                    fxd_distortion_name(d.model));
    }
    /* how far the lens is from the calibration, in pixels, over the rays
     * that the turn leaves inside the lens's field */
    used = 0;
    for (k = 0; k < ns; k++) {
        double ray[3], sx, sy, ex, ey, dd;
        double r0[3], R[9];
        r0[0] = smp[k][2];
        r0[1] = smp[k][3];
        r0[2] = sqrt(fmax(0, 1 - r0[0] * r0[0] - r0[1] * r0[1]));
        turn(par[9], par[10], R, NULL, NULL);
        mat3v(R, r0, ray);
        if (atan2(hypot(ray[0], ray[1]), ray[2]) > half)
            continue;
        used++;
        if (!fxd_lens_project(&L, ray, &sx, &sy)) {
            free(smp);
            return fail(err, FXD_E_MODEL, -1, "the lens has no image of a calibrated ray");
        }
        ex = sx - (opts->cx + smp[k][0] * fpx);
        ey = sy - (opts->cy + smp[k][1] * fpx);
        dd = ex * ex + ey * ey;
        sum2 += dd;
        worst = fmax(worst, sqrt(dd));
    }
    free(smp);
    if (fit) {
        fit->max_px = worst;
        fit->rms_px = used ? sqrt(sum2 / used) : 0;
        fit->samples = used;
        fit->turn_x = par[9];
        fit->turn_y = par[10];
    }
    *lens = L;
    return FXD_OK;
}
