/*
 * distortion.c - lens distortion on the normalised plane (focal length 1,
 * origin at the optical centre, x right, y down), composable with every
 * projection P (r = P(theta) for f = 1):
 *
 *   Kannala-Brandt (cv::fisheye)  r_d = P(t) (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8)
 *   OpenCV pinhole distortion     Brown-Conrady + rational + thin prism + tilt,
 *                                 on the ideal point P(t) (ca, sa)
 *   Li & Li eq. 19 (a correction) ideal = d + delta(d), p1 on r^2 + 2x^2
 *   Li & Li on the tangent plane  the FDDLT of their eq. 17-20: the same
 *                                 correction of the distorted point's tangent
 *                                 point tan(P^-1(|d|)) about (x0, z0), then
 *                                 A^-1 (the principal distances and skew)
 *
 * With P = equidistant the first is cv::fisheye's model, with P =
 * rectilinear the second is cv::projectPoints' / initUndistortRectifyMap's.
 * The inverses are Newton's method: bracketed with bisection in 1-D (the
 * radial part), damped by step halving in 2-D. docs/lens.md states every
 * convention.
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

#define CHECK_STEPS 2048    /* radial samples of the one-to-one check */
#define CHECK_SUB 64        /* sub-samples when a fold hides between two samples */
#define CHECK_RINGS 256     /* rings x spokes of the 2-D Jacobian check */
#define CHECK_SPOKES 72
#define LI_MARGIN 1.05      /* Li-Li: the check covers corrected radii to 1.05 x the field edge */
#define EDGE_SLACK 1e-12    /* relative slack on the field-edge radius */
#define NEWTON2_ITER 60
#define NEWTON2_HALVINGS 40
#define NEWTON2_ACCEPT 1e-12 /* largest residual (normalised units, relative) a 2-D solve returns */

/* OpenCV coefficient slots (cv::distCoeffs order). */
enum { CV_K1, CV_K2, CV_P1, CV_P2, CV_K3, CV_K4, CV_K5, CV_K6, CV_S1, CV_S2, CV_S3, CV_S4, CV_TX, CV_TY };
/* Li-Li slots (the tangent model adds x0 z0 ax az as). */
enum { LI_K1, LI_K2, LI_K3, LI_P1, LI_P2, LT_X0, LT_Z0, LT_AX, LT_AZ, LT_AS };

static const char *const dist_names[] = { "none", "kannala-brandt", "opencv", "li-li",
                                          "li-li-tangent" };
#define DIST_COUNT (sizeof dist_names / sizeof dist_names[0])

const char *fxd_distortion_name(fxd_distortion_model m)
{
    return (unsigned)m < DIST_COUNT ? dist_names[m] : "?";
}

int fxd_distortion_from_name(const char *name)
{
    unsigned i;
    if (!name)
        return -1;
    for (i = 0; i < DIST_COUNT; i++)
        if (strcmp(name, dist_names[i]) == 0)
            return (int)i;
    return -1;
}

static int count_ok(fxd_distortion_model m, unsigned n)
{
    switch (m) {
    case FXD_DIST_NONE: return n == 0;
    case FXD_DIST_KANNALA_BRANDT: return n == 4;
    case FXD_DIST_OPENCV: return n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
    case FXD_DIST_LI_LI: return n == 5;
    case FXD_DIST_LI_LI_TANGENT: return n == 5 || n == 7 || n == 10;
    default: return 0;
    }
}

/* Model, count, finite coefficients, zeros past n. */
static int dist_valid(const fxd_distortion *d)
{
    unsigned i;
    if (!count_ok(d->model, d->n))
        return 0;
    for (i = 0; i < FXD_DIST_MAX_COEFFS; i++)
        if (!isfinite(d->c[i]) || (i >= d->n && d->c[i] != 0))
            return 0;
    if (d->model == FXD_DIST_LI_LI_TANGENT && d->n == 10 && !(d->c[LT_AX] > 0 && d->c[LT_AZ] > 0))
        return 0;
    return 1;
}

int fxd_distortion_init(fxd_distortion *d, fxd_distortion_model m, const double *c, unsigned n)
{
    unsigned i;
    if (!d || (n > 0 && !c))
        return FXD_E_ARG;
    if (!count_ok(m, n))
        return FXD_E_MODEL;
    for (i = 0; i < n; i++)
        if (!isfinite(c[i]))
            return FXD_E_MODEL;
    if (m == FXD_DIST_LI_LI_TANGENT && n == 10 && !(c[LT_AX] > 0 && c[LT_AZ] > 0))
        return FXD_E_MODEL;
    memset(d, 0, sizeof *d);
    d->model = m;
    d->n = n;
    for (i = 0; i < n; i++)
        d->c[i] = c[i];
    return FXD_OK;
}

/* ---- Projections for f = 1, and their slopes ----------------------------- */

static double proj_r(fxd_projection p, double t)
{
    switch (p) {
    case FXD_PROJ_EQUIDISTANT: return t;
    case FXD_PROJ_EQUISOLID: return 2.0 * sin(t / 2);
    case FXD_PROJ_STEREOGRAPHIC: return 2.0 * tan(t / 2);
    case FXD_PROJ_ORTHOGRAPHIC: return sin(t);
    default: return tan(t); /* rectilinear */
    }
}

static double proj_dr(fxd_projection p, double t)
{
    double c;
    switch (p) {
    case FXD_PROJ_EQUIDISTANT: return 1.0;
    case FXD_PROJ_EQUISOLID: return cos(t / 2);
    case FXD_PROJ_STEREOGRAPHIC: c = cos(t / 2); return 1.0 / (c * c);
    case FXD_PROJ_ORTHOGRAPHIC: return cos(t);
    default: c = cos(t); return 1.0 / (c * c); /* rectilinear */
    }
}

/* theta of radius r (f = 1) clamped to [0, tmax]; 0 when r is beyond the
 * field by more than the slack. */
static int proj_theta(fxd_projection p, double r, double tmax, double *theta)
{
    double t;
    if (!(r >= 0))
        return 0;
    if (fxd_projection_inverse(p, 1.0, r, &t) != FXD_OK) {
        /* beyond the projection's largest radius: only the slack may pass */
        if (!(r <= proj_r(p, tmax) * (1 + EDGE_SLACK)))
            return 0;
        t = tmax;
    }
    if (t > tmax) {
        if (!(r <= proj_r(p, tmax) * (1 + EDGE_SLACK)))
            return 0;
        t = tmax;
    }
    *theta = t;
    return 1;
}

/* ---- 1-D: bracketed Newton ---------------------------------------------- */

/* An increasing radial function: value, and slope in *dg. */
typedef double (*radial_fn)(const void *ctx, double t, double *dg);

/* Solves g(t) = target on [lo, hi] where g(lo) <= target <= g(hi). Newton
 * steps that would leave the bracket, or that do not halve the step before
 * last, become bisections (Numerical Recipes' rtsafe), so it always
 * converges; Newton makes it quadratic near the root. */
static double solve_radial(radial_fn g, const void *ctx, double target, double lo, double hi,
                           double t)
{
    double dg, h, dx = hi - lo, dxold = dx;
    int i;
    if (!(t > lo && t < hi))
        t = 0.5 * (lo + hi);
    h = g(ctx, t, &dg) - target;
    for (i = 0; i < 200; i++) {
        if (h == 0)
            return t;
        if (h < 0)
            lo = t;
        else
            hi = t;
        if (!(dg > 0) || !isfinite(h) || ((t - hi) * dg - h) * ((t - lo) * dg - h) > 0 ||
            fabs(2 * h) > fabs(dxold * dg)) {
            dxold = dx;
            dx = 0.5 * (hi - lo);
            if (lo + dx == lo || lo + dx == hi)
                return lo + dx;
            t = lo + dx;
        } else {
            double prev = t;
            dxold = dx;
            dx = h / dg;
            t -= dx;
            if (t == prev)
                return t;
        }
        if (fabs(dx) <= DBL_EPSILON * fabs(t) * 0.5 || hi - lo <= DBL_EPSILON * fabs(t))
            return t;
        h = g(ctx, t, &dg) - target;
    }
    return t;
}

/* ---- Kannala-Brandt ------------------------------------------------------ */

typedef struct kb_ctx {
    const double *k;
    fxd_projection p;
} kb_ctx;

/* r_d(t) = P(t) (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8) and its slope. */
static double kb_g(const void *vctx, double t, double *dg)
{
    const kb_ctx *c = (const kb_ctx *)vctx;
    const double *k = c->k;
    double t2 = t * t;
    double poly = 1 + k[0] * t2 + k[1] * t2 * t2 + k[2] * t2 * t2 * t2 + k[3] * t2 * t2 * t2 * t2;
    double dpoly = t * (2 * k[0] + t2 * (4 * k[1] + t2 * (6 * k[2] + t2 * 8 * k[3])));
    double r = proj_r(c->p, t);
    if (dg)
        *dg = proj_dr(c->p, t) * poly + r * dpoly;
    return r * poly;
}

/* ---- OpenCV pinhole distortion ------------------------------------------- */

/* (x, y) -> (xd, yd) as cv::projectPoints / initUndistortRectifyMap before
 * the tilt; J (may be NULL) = d(xd, yd)/d(x, y), row-major. Returns 0 when
 * the rational denominator is not positive. */
static int cv_distort(const double *c, double x, double y, double *xd, double *yd, double J[4])
{
    double x2 = x * x, y2 = y * y, r2 = x2 + y2, xy2 = 2 * x * y;
    double num = 1 + ((c[CV_K3] * r2 + c[CV_K2]) * r2 + c[CV_K1]) * r2;
    double den = 1 + ((c[CV_K6] * r2 + c[CV_K5]) * r2 + c[CV_K4]) * r2;
    double kr;
    if (!(den > 0))
        return 0;
    kr = num / den;
    *xd = x * kr + c[CV_P1] * xy2 + c[CV_P2] * (r2 + 2 * x2) + c[CV_S1] * r2 + c[CV_S2] * r2 * r2;
    *yd = y * kr + c[CV_P1] * (r2 + 2 * y2) + c[CV_P2] * xy2 + c[CV_S3] * r2 + c[CV_S4] * r2 * r2;
    if (J) {
        double dnum = c[CV_K1] + r2 * (2 * c[CV_K2] + 3 * c[CV_K3] * r2);
        double dden = c[CV_K4] + r2 * (2 * c[CV_K5] + 3 * c[CV_K6] * r2);
        double dkr = (dnum * den - num * dden) / (den * den); /* d kr / d r2 */
        double sx = c[CV_S1] + 2 * c[CV_S2] * r2, sy = c[CV_S3] + 2 * c[CV_S4] * r2;
        J[0] = kr + 2 * x2 * dkr + 2 * c[CV_P1] * y + 6 * c[CV_P2] * x + 2 * x * sx;
        J[1] = 2 * x * y * dkr + 2 * c[CV_P1] * x + 2 * c[CV_P2] * y + 2 * y * sx;
        J[2] = 2 * x * y * dkr + 2 * c[CV_P1] * x + 2 * c[CV_P2] * y + 2 * x * sy;
        J[3] = kr + 2 * y2 * dkr + 6 * c[CV_P1] * y + 2 * c[CV_P2] * x + 2 * y * sy;
    }
    return 1;
}

static int cv_nonradial(const double *c)
{
    return c[CV_P1] != 0 || c[CV_P2] != 0 || c[CV_S1] != 0 || c[CV_S2] != 0 ||
           c[CV_S3] != 0 || c[CV_S4] != 0;
}

static int cv_tilted(const double *c)
{
    return c[CV_TX] != 0 || c[CV_TY] != 0;
}

/* OpenCV's computeTiltProjectionMatrix(tauX, tauY): T = projZ * rotY * rotX. */
static void cv_tilt_matrix(const double *c, double T[9])
{
    double cx = cos(c[CV_TX]), sx = sin(c[CV_TX]), cy = cos(c[CV_TY]), sy = sin(c[CV_TY]);
    /* rotXY = rotY * rotX, rotX = [1 0 0; 0 cx sx; 0 -sx cx], rotY = [cy 0 -sy; 0 1 0; sy 0 cy] */
    double R[9] = { cy, sy * sx, -sy * cx, 0, cx, sx, sy, -cy * sx, cy * cx };
    /* projZ = [R22 0 -R02; 0 R22 -R12; 0 0 1] */
    T[0] = R[8] * R[0] - R[2] * R[6];
    T[1] = R[8] * R[1] - R[2] * R[7];
    T[2] = R[8] * R[2] - R[2] * R[8];
    T[3] = R[8] * R[3] - R[5] * R[6];
    T[4] = R[8] * R[4] - R[5] * R[7];
    T[5] = R[8] * R[5] - R[5] * R[8];
    T[6] = R[6];
    T[7] = R[7];
    T[8] = R[8];
}

/* Applies the 3x3 homography H to (x, y); 0 when w <= 0 (behind the sensor). */
static int homog(const double H[9], double x, double y, double *u, double *v)
{
    double w = H[6] * x + H[7] * y + H[8];
    if (!(w > 0))
        return 0;
    *u = (H[0] * x + H[1] * y + H[2]) / w;
    *v = (H[3] * x + H[4] * y + H[5]) / w;
    return 1;
}

static int inv3(const double A[9], double B[9])
{
    double det = A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
                 A[2] * (A[3] * A[7] - A[4] * A[6]);
    if (!(fabs(det) > 0) || !isfinite(det))
        return 0;
    B[0] = (A[4] * A[8] - A[5] * A[7]) / det;
    B[1] = (A[2] * A[7] - A[1] * A[8]) / det;
    B[2] = (A[1] * A[5] - A[2] * A[4]) / det;
    B[3] = (A[5] * A[6] - A[3] * A[8]) / det;
    B[4] = (A[0] * A[8] - A[2] * A[6]) / det;
    B[5] = (A[2] * A[3] - A[0] * A[5]) / det;
    B[6] = (A[3] * A[7] - A[4] * A[6]) / det;
    B[7] = (A[1] * A[6] - A[0] * A[7]) / det;
    B[8] = (A[0] * A[4] - A[1] * A[3]) / det;
    return 1;
}

/* Radial part of the OpenCV model in theta: g(t) = rho(P(t)), rho(r) = r kr(r). */
typedef struct cvr_ctx {
    const double *c;
    fxd_projection p;
    int in_theta; /* 1: argument theta; 0: argument r */
} cvr_ctx;

static double cv_rho(const double *c, double r, double *drho)
{
    double r2 = r * r;
    double num = 1 + ((c[CV_K3] * r2 + c[CV_K2]) * r2 + c[CV_K1]) * r2;
    double den = 1 + ((c[CV_K6] * r2 + c[CV_K5]) * r2 + c[CV_K4]) * r2;
    double dnum = r * (2 * c[CV_K1] + r2 * (4 * c[CV_K2] + 6 * c[CV_K3] * r2)); /* d num / dr */
    double dden = r * (2 * c[CV_K4] + r2 * (4 * c[CV_K5] + 6 * c[CV_K6] * r2));
    if (!(den > 0)) {
        if (drho)
            *drho = NAN;
        return NAN;
    }
    if (drho)
        *drho = num / den + r * (dnum * den - num * dden) / (den * den);
    return r * num / den;
}

static double cvr_g(const void *vctx, double t, double *dg)
{
    const cvr_ctx *c = (const cvr_ctx *)vctx;
    double r = c->in_theta ? proj_r(c->p, t) : t, drho, g;
    g = cv_rho(c->c, r, &drho);
    if (dg)
        *dg = c->in_theta ? drho * proj_dr(c->p, t) : drho;
    return g;
}

/* ---- Li & Li ----------------------------------------------------------------- */

/* u = d + delta(d) (their eq. 19 with x0 = z0 = 0, z along the image y);
 * J = du/dd, row-major. */
static void li_correct(const double *c, double a, double b, double *u, double *v, double J[4])
{
    double a2 = a * a, b2 = b * b, r2 = a2 + b2;
    double K = r2 * (c[LI_K1] + r2 * (c[LI_K2] + r2 * c[LI_K3]));
    *u = a + a * K + c[LI_P1] * (r2 + 2 * a2) + 2 * c[LI_P2] * a * b;
    *v = b + b * K + c[LI_P2] * (r2 + 2 * b2) + 2 * c[LI_P1] * a * b;
    if (J) {
        double dK = c[LI_K1] + r2 * (2 * c[LI_K2] + 3 * c[LI_K3] * r2); /* dK / d r2 */
        J[0] = 1 + K + 2 * a2 * dK + 6 * c[LI_P1] * a + 2 * c[LI_P2] * b;
        J[1] = 2 * a * b * dK + 2 * c[LI_P1] * b + 2 * c[LI_P2] * a;
        J[2] = 2 * a * b * dK + 2 * c[LI_P2] * a + 2 * c[LI_P1] * b;
        J[3] = 1 + K + 2 * b2 * dK + 6 * c[LI_P2] * b + 2 * c[LI_P1] * a;
    }
}

/* Radial part: rho(r) = r (1 + k1 r^2 + k2 r^4 + k3 r^6). */
static double li_rho(const void *vctx, double r, double *drho)
{
    const double *c = (const double *)vctx;
    double r2 = r * r;
    if (drho)
        *drho = 1 + r2 * (3 * c[LI_K1] + r2 * (5 * c[LI_K2] + 7 * c[LI_K3] * r2));
    return r * (1 + r2 * (c[LI_K1] + r2 * (c[LI_K2] + r2 * c[LI_K3])));
}

/* ---- 2-D: damped Newton ---------------------------------------------------- */

/* A map of the plane with its Jacobian; 0 where it is undefined. */
typedef int (*plane_fn)(const double *c, double x, double y, double *u, double *v, double J[4]);

static int cv_plane(const double *c, double x, double y, double *u, double *v, double J[4])
{
    return cv_distort(c, x, y, u, v, J);
}

static int li_plane(const double *c, double x, double y, double *u, double *v, double J[4])
{
    li_correct(c, x, y, u, v, J);
    return isfinite(*u) && isfinite(*v);
}

/* Solves F(x, y) = (tu, tv) from (*px, *py), keeping |(x, y)| <= rlim: a full
 * Newton step when it lowers the residual, else halved until it does. */
static int solve_plane(plane_fn F, const double *c, double tu, double tv, double rlim,
                       double *px, double *py)
{
    double x = *px, y = *py, u, v, J[4], e, scale = 1 + hypot(tu, tv);
    int it, k;
    if (!F(c, x, y, &u, &v, J))
        return 0;
    e = hypot(u - tu, v - tv);
    for (it = 0; it < NEWTON2_ITER && e > 2 * DBL_EPSILON * scale; it++) {
        double det = J[0] * J[3] - J[1] * J[2], dx, dy, lam = 1;
        if (!(fabs(det) > 0) || !isfinite(det))
            return 0;
        dx = -((u - tu) * J[3] - (v - tv) * J[1]) / det;
        dy = -((v - tv) * J[0] - (u - tu) * J[2]) / det;
        for (k = 0; k < NEWTON2_HALVINGS; k++, lam *= 0.5) {
            double xn = x + lam * dx, yn = y + lam * dy, un, vn, Jn[4], en;
            if (hypot(xn, yn) <= rlim && F(c, xn, yn, &un, &vn, Jn) &&
                (en = hypot(un - tu, vn - tv)) < e) {
                x = xn;
                y = yn;
                u = un;
                v = vn;
                memcpy(J, Jn, sizeof Jn);
                e = en;
                break;
            }
        }
        if (k == NEWTON2_HALVINGS)
            break; /* no step lowers the residual: at the rounding floor */
    }
    if (!(e <= NEWTON2_ACCEPT * scale))
        return 0;
    *px = x;
    *py = y;
    return 1;
}

static double fold_between(radial_fn g, const void *ctx, double a, double b);

/* ---- Li-Li: the distorted radius the field edge needs ------------------------ */

/* Smallest R with rho(R) >= target, rho increasing on [0, R] (sampled);
 * 0 and *fold = the radius of the fold when rho turns first. */
static int li_reach(const double *c, double target, double *R, double *fold)
{
    double lo = 0, hi = target > 0 ? target : 1, dr, g;
    int i, j;
    for (i = 0; i < 200; i++) {
        double prev = li_rho(c, lo, NULL), prev_r = lo;
        for (j = 1; j <= CHECK_STEPS / 8; j++) {
            double r = lo + (hi - lo) * j / (CHECK_STEPS / 8);
            g = li_rho(c, r, &dr);
            if (!(dr > 0) || !(g > prev) || !isfinite(g)) {
                *fold = dr > 0 ? r : fold_between(li_rho, c, prev_r, r);
                return 0;
            }
            prev_r = r;
            if (g >= target) {
                *R = r;
                return 1;
            }
            prev = g;
        }
        lo = hi;
        hi *= 1.5;
    }
    *fold = hi;
    return 0;
}

/* ---- Li-Li: undoing the correction ------------------------------------------- */

/* (a, b) with (a, b) + delta(a, b) = (r ca, r sa): the radial root first
 * (the bracket grows from r until rho reaches r), then the full correction
 * from there. 0 when it cannot be inverted. */
static int li_uncorrect(const double *c, double r, double ca, double sa, double *pa, double *pb)
{
    double x = r * ca, y = r * sa, a, b, rd = 0, hi = r, dr = 1;
    int i;
    if (r > 0) {
        for (i = 0; i < 200; i++) {
            double g = li_rho(c, hi, &dr);
            if (!isfinite(g) || !(dr > 0))
                return 0;
            if (g >= r)
                break;
            hi *= 1.25;
        }
        if (i == 200)
            return 0;
        rd = solve_radial(li_rho, c, r, 0, hi, r);
    }
    a = rd * ca;
    b = rd * sa;
    if ((c[LI_P1] != 0 || c[LI_P2] != 0) &&
        !solve_plane(li_plane, c, x, y, 2 * hi + 1e-3, &a, &b))
        return 0;
    *pa = a;
    *pb = b;
    return 1;
}

/* ---- Li-Li on the tangent plane ------------------------------------------------ */

#define LT_HALF_PI 1.5707963267948966

/* The tangent model's principal point and A = [ax as; 0 az] (identity and
 * (0, 0) when the coefficients stop before them). */
typedef struct lt_par {
    double x0, z0, ax, az, as;
} lt_par;

static void lt_par_of(const fxd_distortion *d, lt_par *q)
{
    q->x0 = d->c[LT_X0];
    q->z0 = d->c[LT_Z0];
    q->ax = d->n >= 10 ? d->c[LT_AX] : 1.0;
    q->az = d->n >= 10 ? d->c[LT_AZ] : 1.0;
    q->as = d->c[LT_AS];
}

/* Largest singular value of A: |A tau| <= smax |tau|. */
static double lt_smax(const lt_par *q)
{
    double T = q->ax * q->ax + q->as * q->as + q->az * q->az, D = q->ax * q->az;
    return sqrt(0.5 * (T + sqrt(fmax(0, T * T - 4 * D * D))));
}

/* Tangent point (a, b) -> the point of the same ray on the projection's
 * plane (orthographic: t / sqrt(1 + |t|^2)). */
static void lt_plane_of(fxd_projection p, double a, double b, double *x, double *y)
{
    double rt = hypot(a, b), s;
    if (p == FXD_PROJ_ORTHOGRAPHIC)
        s = 1 / sqrt(1 + rt * rt);
    else if (p == FXD_PROJ_RECTILINEAR || rt == 0)
        s = 1;
    else
        s = proj_r(p, atan(rt)) / rt;
    *x = s * a;
    *y = s * b;
}

/* Point on the projection's plane -> its tangent point (orthographic:
 * d / sqrt(1 - |d|^2)); 0 at or beyond 90 degrees. */
static int lt_tangent_of(fxd_projection p, double x, double y, double *a, double *b)
{
    double r = hypot(x, y), s, t;
    if (p == FXD_PROJ_ORTHOGRAPHIC) {
        double h = (1 - r) * (1 + r);
        if (!(h > 0))
            return 0;
        s = 1 / sqrt(h);
    } else if (p == FXD_PROJ_RECTILINEAR || r == 0) {
        s = 1;
    } else {
        if (fxd_projection_inverse(p, 1.0, r, &t) != FXD_OK || !(t < LT_HALF_PI))
            return 0;
        s = tan(t) / r;
    }
    *a = s * x;
    *b = s * y;
    return isfinite(*a) && isfinite(*b);
}

/* ---- Forward and inverse ---------------------------------------------------- */

static int theta_ok(fxd_projection p, double tmax)
{
    return fxd_projection_forward(p, 1.0, 0.0) == 0 && tmax >= 0 &&
           tmax <= fxd_projection_max_theta(p);
}

int fxd_distortion_forward(const fxd_distortion *d, fxd_projection p, double theta_max,
                           double theta, double ca, double sa, double *xd, double *yd)
{
    double r, x, y;
    if (!d || !xd || !yd)
        return FXD_E_ARG;
    if (!dist_valid(d) || !theta_ok(p, theta_max) || !(theta >= 0) ||
        !(theta <= theta_max + 1e-12) || !isfinite(ca) || !isfinite(sa))
        return FXD_E_MODEL;
    theta = fmin(theta, theta_max);
    r = proj_r(p, theta);
    x = r * ca;
    y = r * sa;
    switch (d->model) {
    case FXD_DIST_NONE:
        *xd = x;
        *yd = y;
        return FXD_OK;
    case FXD_DIST_KANNALA_BRANDT: {
        kb_ctx kc;
        double rd;
        kc.k = d->c;
        kc.p = p;
        rd = kb_g(&kc, theta, NULL);
        *xd = rd * ca;
        *yd = rd * sa;
        return FXD_OK;
    }
    case FXD_DIST_OPENCV: {
        double u, v;
        if (!cv_distort(d->c, x, y, &u, &v, NULL))
            return FXD_E_MODEL;
        if (cv_tilted(d->c)) {
            double T[9];
            cv_tilt_matrix(d->c, T);
            if (!homog(T, u, v, &u, &v))
                return FXD_E_MODEL;
        }
        *xd = u;
        *yd = v;
        return FXD_OK;
    }
    case FXD_DIST_LI_LI: {
        /* find d with d + delta(d) = (x, y) */
        double a, b;
        if (!li_uncorrect(d->c, r, ca, sa, &a, &b))
            return FXD_E_MODEL;
        *xd = a;
        *yd = b;
        return FXD_OK;
    }
    case FXD_DIST_LI_LI_TANGENT: {
        /* the ray's tangent point tau, the corrected point A tau, u with
         * u + delta(u) = A tau, the measured tangent point t = t0 + u and
         * its point on the projection's plane */
        lt_par q;
        double tr, cu, cv, rc, a, b;
        if (!(theta_max < LT_HALF_PI))
            return FXD_E_MODEL;
        lt_par_of(d, &q);
        tr = tan(theta);
        cu = q.ax * tr * ca + q.as * tr * sa;
        cv = q.az * tr * sa;
        rc = hypot(cu, cv);
        if (!li_uncorrect(d->c, rc, rc > 0 ? cu / rc : 1.0, rc > 0 ? cv / rc : 0.0, &a, &b))
            return FXD_E_MODEL;
        lt_plane_of(p, a + q.x0, b + q.z0, xd, yd);
        return isfinite(*xd) && isfinite(*yd) ? FXD_OK : FXD_E_MODEL;
    }
    }
    return FXD_E_MODEL;
}

int fxd_distortion_inverse(const fxd_distortion *d, fxd_projection p, double theta_max,
                           double xd, double yd, double *theta, double *ca, double *sa)
{
    double x = xd, y = yd, r, t;
    if (!d || !theta || !ca || !sa)
        return FXD_E_ARG;
    if (!dist_valid(d) || !theta_ok(p, theta_max) || !isfinite(xd) || !isfinite(yd))
        return FXD_E_MODEL;
    switch (d->model) {
    case FXD_DIST_NONE:
        break;
    case FXD_DIST_KANNALA_BRANDT: {
        kb_ctx kc;
        double rd = hypot(xd, yd), gmax, t0;
        kc.k = d->c;
        kc.p = p;
        gmax = kb_g(&kc, theta_max, NULL);
        if (!(rd <= gmax * (1 + EDGE_SLACK)))
            return FXD_E_MODEL;
        if (rd >= gmax) {
            t = theta_max;
        } else if (rd == 0) {
            t = 0;
        } else {
            if (fxd_projection_inverse(p, 1.0, rd, &t0) != FXD_OK)
                t0 = 0.5 * theta_max;
            t = solve_radial(kb_g, &kc, rd, 0, theta_max, t0);
        }
        *theta = t;
        *ca = rd > 0 ? xd / rd : 1.0;
        *sa = rd > 0 ? yd / rd : 0.0;
        return FXD_OK;
    }
    case FXD_DIST_OPENCV: {
        cvr_ctx rc;
        double rmax = proj_r(p, theta_max), rd, gmax, ru, rlim;
        if (cv_tilted(d->c)) {
            double T[9], Ti[9];
            cv_tilt_matrix(d->c, T);
            if (!inv3(T, Ti) || !homog(Ti, xd, yd, &xd, &yd))
                return FXD_E_MODEL;
        }
        rc.c = d->c;
        rc.p = p;
        rc.in_theta = 0;
        rd = hypot(xd, yd);
        gmax = cvr_g(&rc, rmax, NULL);
        if (!isfinite(gmax))
            return FXD_E_MODEL;
        if (!cv_nonradial(d->c) && !(rd <= gmax * (1 + EDGE_SLACK)))
            return FXD_E_MODEL;
        if (rd >= gmax)
            ru = rmax;
        else if (rd == 0)
            ru = 0;
        else
            ru = solve_radial(cvr_g, &rc, rd, 0, rmax, rd);
        x = rd > 0 ? ru * xd / rd : 0;
        y = rd > 0 ? ru * yd / rd : 0;
        rlim = rmax * 1.5 + 1e-3;
        if (cv_nonradial(d->c) && !solve_plane(cv_plane, d->c, xd, yd, rlim, &x, &y))
            return FXD_E_MODEL;
        break;
    }
    case FXD_DIST_LI_LI: {
        double u, v, a, b, ra, ca2, sa2;
        li_correct(d->c, xd, yd, &u, &v, NULL);
        if (!isfinite(u) || !isfinite(v))
            return FXD_E_MODEL;
        ra = hypot(u, v);
        if (!proj_theta(p, ra, theta_max, &t))
            return FXD_E_MODEL;
        ca2 = ra > 0 ? u / ra : 1.0;
        sa2 = ra > 0 ? v / ra : 0.0;
        /* d must be the image of its ray, not a point past a fold of the
         * correction that happens to land in the field */
        if (fxd_distortion_forward(d, p, theta_max, t, ca2, sa2, &a, &b) != FXD_OK ||
            !(hypot(a - xd, b - yd) <= 1e-9 * (1 + hypot(xd, yd))))
            return FXD_E_MODEL;
        *theta = t;
        *ca = ca2;
        *sa = sa2;
        return FXD_OK;
    }
    case FXD_DIST_LI_LI_TANGENT: {
        /* closed form: t, u + delta(u), A^-1; then, as for li-li, the point
         * must be the image of its ray (not past a fold) */
        lt_par q;
        double a, b, u, v, tx, tz, rt, ca2, sa2, fx, fz;
        if (!(theta_max < LT_HALF_PI) || !lt_tangent_of(p, xd, yd, &a, &b))
            return FXD_E_MODEL;
        lt_par_of(d, &q);
        li_correct(d->c, a - q.x0, b - q.z0, &u, &v, NULL);
        tz = v / q.az;
        tx = (u - q.as * tz) / q.ax;
        rt = hypot(tx, tz);
        if (!isfinite(rt) || !(rt <= tan(theta_max) * (1 + EDGE_SLACK)))
            return FXD_E_MODEL;
        t = fmin(atan(rt), theta_max);
        ca2 = rt > 0 ? tx / rt : 1.0;
        sa2 = rt > 0 ? tz / rt : 0.0;
        if (fxd_distortion_forward(d, p, theta_max, t, ca2, sa2, &fx, &fz) != FXD_OK ||
            !(hypot(fx - xd, fz - yd) <= 1e-9 * (1 + hypot(xd, yd))))
            return FXD_E_MODEL;
        *theta = t;
        *ca = ca2;
        *sa = sa2;
        return FXD_OK;
    }
    default:
        return FXD_E_MODEL;
    }
    r = hypot(x, y);
    if (!proj_theta(p, r, theta_max, &t))
        return FXD_E_MODEL;
    *theta = t;
    *ca = r > 0 ? x / r : 1.0;
    *sa = r > 0 ? y / r : 0.0;
    return FXD_OK;
}

/* ---- One-to-one check ---------------------------------------------------------- */

/* Finds where slope of g first turns non-positive in (a, b] (g' > 0 at a). */
static double fold_between(radial_fn g, const void *ctx, double a, double b)
{
    double dg;
    int i;
    for (i = 0; i < 80; i++) {
        double m = 0.5 * (a + b);
        g(ctx, m, &dg);
        if (dg > 0)
            a = m;
        else
            b = m;
    }
    return b;
}

/* g increasing on [0, tmax]: slope > 0 at every sample below tmax, values
 * increasing sample to sample. 0 and *fold (argument units) if not. */
static int radial_increasing(radial_fn g, const void *ctx, double tmax, double *fold)
{
    double prev, prev_t = 0, dg;
    int i, j;
    prev = g(ctx, 0, &dg);
    if (!(dg > 0) || !isfinite(prev)) {
        *fold = 0;
        return 0;
    }
    for (i = 1; i <= CHECK_STEPS; i++) {
        double t = tmax * i / CHECK_STEPS, v = g(ctx, t, &dg);
        int bad_slope = i < CHECK_STEPS && !(dg > 0);
        if (bad_slope || !(v > prev) || !isfinite(v)) {
            if (!bad_slope) {
                /* the slope turned between two samples: find the sub-sample */
                for (j = 1; j <= CHECK_SUB; j++) {
                    double s = prev_t + (t - prev_t) * j / CHECK_SUB;
                    g(ctx, s, &dg);
                    if (!(dg > 0)) {
                        t = s;
                        break;
                    }
                    prev_t = s;
                }
            }
            *fold = fold_between(g, ctx, prev_t, t);
            return 0;
        }
        prev = v;
        prev_t = t;
    }
    return 1;
}

/* det J > 0 on rings of radius rad(j) (j = 1..CHECK_RINGS); 0 and *ring. */
static int plane_positive(plane_fn F, const double *c, const double *radii, int *ring)
{
    int j, k;
    for (j = 1; j <= CHECK_RINGS; j++) {
        for (k = 0; k < CHECK_SPOKES; k++) {
            double ang = 2 * 3.14159265358979323846 * k / CHECK_SPOKES, u, v, J[4];
            double x = radii[j] * cos(ang), y = radii[j] * sin(ang);
            if (!F(c, x, y, &u, &v, J) || !(J[0] * J[3] - J[1] * J[2] > 0)) {
                *ring = j;
                return 0;
            }
        }
    }
    return 1;
}

static int cv_tilt_positive(const double *c, fxd_projection p, double tmax, double *fold)
{
    double T[9], det;
    int j, k;
    cv_tilt_matrix(c, T);
    det = T[0] * (T[4] * T[8] - T[5] * T[7]) - T[1] * (T[3] * T[8] - T[5] * T[6]) +
          T[2] * (T[3] * T[7] - T[4] * T[6]);
    if (!(det > 0)) {
        *fold = -1;
        return 0;
    }
    for (j = 1; j <= CHECK_RINGS; j++) {
        double t = tmax * j / CHECK_RINGS, r = proj_r(p, t);
        for (k = 0; k < CHECK_SPOKES; k++) {
            double ang = 2 * 3.14159265358979323846 * k / CHECK_SPOKES, u, v;
            if (!cv_distort(c, r * cos(ang), r * sin(ang), &u, &v, NULL) ||
                !(T[6] * u + T[7] * v + T[8] > 0)) {
                *fold = t;
                return 0;
            }
        }
    }
    return 1;
}

/* The li-li correction is one to one where its corrected radii reach
 * `target`: the radial part increasing up to the radius R that gets there,
 * the Jacobian positive on the disc of radius R. 0 if not, with *g = the
 * corrected radius at the fold (>= 0). */
static int li_disc_ok(const double *c, double target, double *g)
{
    double R, fold = 0, radii[CHECK_RINGS + 1];
    int j, ring;
    if (!li_reach(c, target, &R, &fold)) {
        *g = fmax(li_rho(c, fold, NULL), 0);
        return 0;
    }
    for (j = 0; j <= CHECK_RINGS; j++)
        radii[j] = R * j / CHECK_RINGS;
    if (!plane_positive(li_plane, c, radii, &ring)) {
        *g = fmax(li_rho(c, radii[ring], NULL), 0);
        return 0;
    }
    return 1;
}

int fxd_distortion_check(const fxd_distortion *d, fxd_projection p, double theta_max,
                         double *fold_theta)
{
    double fold = -1, dummy;
    if (!fold_theta)
        fold_theta = &dummy;
    *fold_theta = -1;
    if (!d)
        return FXD_E_ARG;
    if (!dist_valid(d) || !theta_ok(p, theta_max) || !(theta_max > 0))
        return FXD_E_MODEL;
    switch (d->model) {
    case FXD_DIST_NONE:
        return FXD_OK;
    case FXD_DIST_KANNALA_BRANDT: {
        kb_ctx kc;
        kc.k = d->c;
        kc.p = p;
        if (!radial_increasing(kb_g, &kc, theta_max, &fold)) {
            *fold_theta = fold;
            return FXD_E_MODEL;
        }
        return FXD_OK;
    }
    case FXD_DIST_OPENCV: {
        cvr_ctx rc;
        rc.c = d->c;
        rc.p = p;
        rc.in_theta = 1;
        if (!radial_increasing(cvr_g, &rc, theta_max, &fold)) {
            *fold_theta = fold;
            return FXD_E_MODEL;
        }
        if (cv_nonradial(d->c)) {
            double radii[CHECK_RINGS + 1];
            int j, ring;
            for (j = 0; j <= CHECK_RINGS; j++)
                radii[j] = proj_r(p, theta_max * j / CHECK_RINGS);
            if (!plane_positive(cv_plane, d->c, radii, &ring)) {
                *fold_theta = theta_max * ring / CHECK_RINGS;
                return FXD_E_MODEL;
            }
        }
        if (cv_tilted(d->c) && !cv_tilt_positive(d->c, p, theta_max, &fold)) {
            *fold_theta = fold;
            return FXD_E_MODEL;
        }
        return FXD_OK;
    }
    case FXD_DIST_LI_LI: {
        /* a fold at corrected radius g, as a field angle */
        double rmax = proj_r(p, theta_max), g, t;
        if (!li_disc_ok(d->c, rmax * LI_MARGIN, &g)) {
            *fold_theta = proj_theta(p, fmin(g, rmax), theta_max, &t) ? t : theta_max;
            return FXD_E_MODEL;
        }
        return FXD_OK;
    }
    case FXD_DIST_LI_LI_TANGENT: {
        /* the field's rays have corrected points A tau with |A tau| <=
         * smax tan(theta_max): the li-li check on that disc (u = t - t0);
         * a fold at corrected radius g is first met by the ray at
         * atan(g / smax). The tangent plane ends at 90 degrees. */
        lt_par q;
        double smax, g;
        if (!(theta_max < LT_HALF_PI)) {
            *fold_theta = LT_HALF_PI;
            return FXD_E_MODEL;
        }
        lt_par_of(d, &q);
        smax = lt_smax(&q);
        if (!li_disc_ok(d->c, smax * tan(theta_max) * LI_MARGIN, &g)) {
            *fold_theta = fmin(atan(g / smax), theta_max);
            return FXD_E_MODEL;
        }
        return FXD_OK;
    }
    }
    return FXD_E_MODEL;
}
