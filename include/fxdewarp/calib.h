/*
 * fxdewarp/calib.h - fisheye photogrammetry from control points (host,
 * double precision, no I/O): the Li & Li FDLT and FDDLT calibrations, the
 * forward intersection of two (or more) photos, plane measurement from
 * segments of known length, and the export of a calibration as a lens.
 * docs/calib.md states every convention with the equations.
 *
 * Photo coordinates (x', z'): measured from the nominal image centre, x'
 * to the right, z' down (along the image rows), in any unit (mm or
 * pixels) in which the focal length f is given too. A photo point is a
 * central projection onto a sphere of radius f; its tangent-plane
 * ("planimetric") point is
 *
 *   x = f x' / sqrt(f^2 - x'^2 - z'^2),  z = f z' / sqrt(f^2 - x'^2 - z'^2)   (eq. 1)
 *   x' = f x / sqrt(f^2 + x^2 + z^2),    z' = f z / sqrt(f^2 + x^2 + z^2)     (eq. 6)
 *
 * FDLT (eq. 14-16), object point (X, Y, Z), D = l9 X + l10 Y + l11 Z + 1:
 *
 *   x + (l1 X + l2 Y + l3 Z + l4) / D = 0,  z + (l5 X + l6 Y + l7 Z + l8) / D = 0
 *
 * FDDLT (eq. 17-20) adds the correction of the measured tangent-plane point
 * about the principal point (x0, z0) of the l coefficients, u = x - x0,
 * w = z - z0, r^2 = u^2 + w^2:
 *
 *   x + dx + (l1 X + ...) / D = 0,  dx = u (k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 u^2) + 2 p2 u w
 *   z + dz + (l5 X + ...) / D = 0,  dz = w (k1 r^2 + k2 r^4 + k3 r^6) + p2 (r^2 + 2 w^2) + 2 p1 u w
 *
 *   x0 = -(l1 l9 + l2 l10 + l3 l11) / (l9^2 + l10^2 + l11^2),
 *   z0 = -(l5 l9 + l6 l10 + l7 l11) / (l9^2 + l10^2 + l11^2)
 *
 * (the minus signs come from the "+" in front of the fraction: the classic
 * DLT, x = (L1 X + ...) / D, has them without).
 *
 * FDDLT-photo (our variant, not in the paper) applies the same polynomial
 * to the photo point about the nominal centre instead, (x', z') + d(x', z')
 * = the photo point of the ideal tangent-plane point by eq. 6. That is
 * exactly the li-li correction of an orthographic fxd_lens (docs/lens.md).
 * The paper's FDDLT (and FDLT) is exactly the li-li-tangent correction of
 * an orthographic fxd_lens, which also carries (x0, z0) and K's principal
 * distances and skew: every method's lens export is exact.
 */
#ifndef FXDEWARP_CALIB_H
#define FXDEWARP_CALIB_H

#include <stddef.h>
#include <stdint.h>

#include "fxdewarp/model.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FXD_CALIB_MAX_POINTS 100000u /* control points (or segments) one solve takes */
#define FXD_CALIB_FDLT_MIN 6u        /* 11 unknowns, 2 equations a point */
#define FXD_CALIB_FDDLT_MIN 8u       /* 16 unknowns */

typedef enum fxd_calib_method {
    FXD_CALIB_FDLT = 0,        /* l1..l11 */
    FXD_CALIB_FDDLT = 1,       /* l1..l11, k1 k2 k3 p1 p2 on the tangent plane (the paper) */
    FXD_CALIB_FDDLT_PHOTO = 2  /* the same unknowns, the correction on the photo plane */
} fxd_calib_method;

/** "fdlt", "fddlt", "fddlt-photo"; lookup (-1 if unknown). */
const char *fxd_calib_method_name(fxd_calib_method m);
int fxd_calib_method_from_name(const char *name);

/** What went wrong: a status (FXD_E_ARG, FXD_E_MODEL for degenerate or
 *  out-of-domain input, FXD_E_NOMEM), the index of the offending point or
 *  segment (-1 when it is the whole set) and a NUL-terminated message. */
typedef struct fxd_calib_error {
    int status;
    long index;
    char message[160];
} fxd_calib_error;

/** One control point: object coordinates and its photo coordinates. */
typedef struct fxd_calib_point {
    double X, Y, Z;
    double x, z;        /* x', z' (photo, the unit of f) */
} fxd_calib_point;

/** A calibration of one photo, in the caller's units: f and the photo
 *  coordinates in the image unit u, object coordinates in theirs. l has
 *  the units the equations give it; k1 is in u^-2, k2 u^-4, k3 u^-6,
 *  p1 and p2 u^-1. */
typedef struct fxd_calib_coeffs {
    fxd_calib_method method;
    double f;           /* focal length (sphere radius), image unit */
    double l[11];       /* l1..l11 */
    double dist[5];     /* k1 k2 k3 p1 p2; all 0 for FDLT; FDDLT-photo: on x', z' */
    int depth_sign;     /* +1 or -1: the sign of D for points in front of the camera */
} fxd_calib_coeffs;

/** Checks a coefficient set: method, f > 0, finite numbers, FDLT without
 *  distortion, depth_sign +-1, and a camera (l9..l11 not all 0, the 3 x 3
 *  part of the projection invertible). FXD_OK or FXD_E_MODEL. */
int fxd_calib_coeffs_check(const fxd_calib_coeffs *c);

/** Eq. 1: photo -> tangent plane. FXD_E_MODEL when x'^2 + z'^2 >= f^2
 *  (no point of the sphere's front half), f <= 0 or not finite. */
int fxd_calib_tangent(double f, double xp, double zp, double *x, double *z);

/** Eq. 6: tangent plane -> photo. FXD_E_MODEL for f <= 0 or input not finite. */
int fxd_calib_photo(double f, double x, double z, double *xp, double *zp);

/** The principal point (x0, z0) of l, tangent-plane units (formula above). */
int fxd_calib_principal_point(const double l[11], double *x0, double *z0);

/** The FDDLT correction (dx, dz) of point (x, z) about (x0, z0) with
 *  d = k1 k2 k3 p1 p2 (the equations above; FDDLT-photo uses it on
 *  (x', z') about (0, 0)). */
void fxd_calib_correction(const double d[5], double x0, double z0, double x, double z,
                          double *dx, double *dz);

/** The camera the l coefficients describe (the classic DLT decomposition,
 *  the projection matrix P = s [-l1 -l2 -l3 -l4; -l5 .. -l8; l9 l10 l11 1]
 *  = K [R | -R C] with s = depth_sign):
 *   K = [cx skew x0; 0 cz z0; 0 0 1] (tangent-plane units: cx = cz = f and
 *   x0 = z0 = skew = 0 for a camera that is exactly the sphere model), R
 *   (rows: camera x right, y down the image, z forward, in object
 *   coordinates; det R = -1 when the object frame is left-handed), C the
 *   projection centre. */
typedef struct fxd_calib_camera {
    double x0, z0;      /* principal point */
    double cx, cz;      /* principal distances along x and z */
    double skew;        /* K[0][1] */
    double R[9];        /* row-major */
    double C[3];
    double det_r;       /* +1 or -1 */
} fxd_calib_camera;

int fxd_calib_camera_from(const fxd_calib_coeffs *c, fxd_calib_camera *cam);

/** Object point -> photo (x', z') through the calibration (FDDLT: the
 *  correction inverted by damped Newton). FXD_E_MODEL when the point is
 *  behind the camera (s D <= 0), on its principal plane, or the
 *  correction cannot be inverted there. */
int fxd_calib_project(const fxd_calib_coeffs *c, double X, double Y, double Z, double *xp,
                      double *zp);

/** Photo point -> ideal (corrected) tangent-plane point: (x + dx, z + dz)
 *  (FDDLT-photo: eq. 1 of the corrected photo point), the point the l
 *  coefficients project to. FXD_E_MODEL outside the sphere. */
int fxd_calib_ideal(const fxd_calib_coeffs *c, double xp, double zp, double *xi, double *zi);

/** Options of fxd_calib_solve. */
typedef struct fxd_calib_opts {
    unsigned max_iter;  /* FDDLT Gauss-Newton iterations (default 200) */
    double tol;         /* stop when the relative correction is below it (default 1e-13) */
} fxd_calib_opts;

fxd_calib_opts fxd_calib_opts_default(void);

/** What a solve gave. Residuals are measured minus computed photo
 *  coordinates (x', z'), image unit. */
typedef struct fxd_calib_result {
    fxd_calib_coeffs c;
    size_t n;           /* points used */
    unsigned iterations;/* FDLT: reweighting rounds; FDDLT: Gauss-Newton steps */
    double rms;         /* sqrt(sum(vx^2 + vz^2) / n): RMS residual length */
    double rms_x, rms_z;/* per coordinate */
    double sigma0;      /* sqrt(sum(vx^2 + vz^2) / (2n - u)), u = 11 or 16; 0 when 2n = u */
    double max_resid;   /* largest residual length */
    double theta_max;   /* largest photo angle of the points, asin(sqrt(x'^2 + z'^2) / f), radians */
    double field_max;   /* largest angle between the camera axis and a point's ray in the
                           solution (K^-1 of its ideal point), radians: the calibrated field */
} fxd_calib_result;

/**
 * Calibrate one photo from n control points with known focal length f.
 * FDLT: the linear system of eq. 14-16 multiplied by D, with Hartley
 * normalisation of object and tangent-plane coordinates, solved by QR and
 * SVD (its null vector); the rows are then reweighted by 1/D and by the
 * Jacobian of eq. 6 (so the residuals are photo residuals) and solved
 * again until the solution stops changing. FDDLT: starts from the FDLT
 * solution and zero distortion and minimises the photo residuals over the
 * 16 unknowns by Levenberg-Marquardt (each step a QR of the Jacobian, no
 * normal equations) until the corrections vanish; FDDLT-photo likewise.
 * @param resid  optional, 2n doubles: (vx, vz) of each point
 * @return FXD_OK; FXD_E_ARG (NULL, n above FXD_CALIB_MAX_POINTS);
 *         FXD_E_MODEL with err->index for a point outside the sphere or not
 *         finite, and with index -1 for fewer than FXD_CALIB_FDLT_MIN /
 *         FXD_CALIB_FDDLT_MIN points, coplanar or collinear control
 *         points, points on both sides of the camera, a singular system,
 *         or a solve that does not converge.
 */
int fxd_calib_solve(const fxd_calib_point *pts, size_t n, double f, fxd_calib_method method,
                    const fxd_calib_opts *opts, fxd_calib_result *res, double *resid,
                    fxd_calib_error *err);

/* ---- Forward intersection (§3.2) -------------------------------------------- */

/** Object point from its photo points in `count` calibrated photos (2 or
 *  more): each photo gives two linear equations in (X, Y, Z) from its
 *  ideal point; solved by least squares with the rows weighted by 1/D and
 *  the Jacobian of eq. 6 (so residuals are photo residuals), iterated.
 *  Errors: m = s0 sqrt(diag((A^T A)^-1)), with s0 = sigma_apriori when it
 *  is above 0, else the a-posteriori sqrt(v^T v / (2 count - 3)).
 *  xz holds (x'_k, z'_k) per photo, in the unit of that photo's f.
 *  FXD_E_MODEL for a point outside a sphere, rays that do not intersect
 *  (a singular system) or count < 2. */
typedef struct fxd_calib_xyz {
    double X[3];        /* X, Y, Z */
    double m[3];        /* estimated errors mX, mY, mZ */
    double sigma0;      /* the s0 used */
    double resid_rms;   /* RMS photo residual of the photos, image unit */
} fxd_calib_xyz;

int fxd_calib_intersect(const fxd_calib_coeffs *const *photos, unsigned count,
                        const double *xz, double sigma_apriori, fxd_calib_xyz *out,
                        fxd_calib_error *err);

/* ---- Export as a lens ------------------------------------------------------------ */

/** How the photo coordinates sit on the sensor: pixel = centre + (x', z') /
 *  pitch. */
typedef struct fxd_calib_lens_opts {
    double pitch;            /* image unit per pixel (1 when the image unit is px) */
    uint32_t width, height;  /* the sensor frame, pixels */
    double cx, cy;           /* the nominal image centre, pixels (usually ((W-1)/2, (H-1)/2)) */
    double fov;              /* full field of the lens and of the fit, radians, in (0, pi) */
} fxd_calib_lens_opts;

/** What fxd_calib_to_lens fitted. */
typedef struct fxd_calib_lens_fit {
    double max_px, rms_px;   /* deviation of the lens from the calibration, pixels */
    unsigned samples;
    double turn_x, turn_y;   /* the lens frame is Rx(turn_x) Ry(turn_y) of K's camera frame, radians */
} fxd_calib_lens_fit;

/**
 * The calibration as an fxd_lens: orthographic projection (eq. 6 is the
 * orthographic fisheye, r = f sin theta), focal length fx = f / pitch, in
 * the frame of the camera of fxd_calib_camera_from (only K is used).
 * FDLT and FDDLT: the nominal centre, fy = fx, no skew, and the li-li-tangent
 * distortion (docs/lens.md) with k1 f^2 .. p2 f, (x0, z0) / f and K's
 * principal distances and skew / f: the calibration itself, exact, no turn.
 * FDDLT-photo: the centre, li-li coefficients, fy and skew that best
 * reproduce the calibration's rays over the field `fov` (Gauss-Newton over
 * photo points along 64 spokes), with the lens frame allowed a small turn
 * against the camera (a principal point off the centre is, to first order,
 * a turned camera); exact when K = f I, else a fit. *fit (may be NULL)
 * says how close, over photo points along 64 spokes of the field.
 * FXD_E_MODEL when the fitted distortion folds inside the field or the
 * options are out of range.
 */
int fxd_calib_to_lens(const fxd_calib_coeffs *c, const fxd_calib_lens_opts *opts,
                      fxd_lens *lens, fxd_calib_lens_fit *fit, fxd_calib_error *err);

/* ---- Plane measurement (§3.1) ----------------------------------------------------
 * A single photo of a plane (a facade), the camera looking at it roughly
 * perpendicularly. Lens frame: x right, y down, z forward (fxd_lens).
 * Plane frame: X along the plane to the right, Y down the plane, Z along
 * its normal away from the camera; the plane is Z = d. A lens ray r maps
 * to R r in the plane frame, R = Ry(phi) Rx(omega) (model.h's rotations:
 * omega > 0 is the camera pitched up, phi > 0 turned right; kappa, the
 * roll about the axis, is 0). Plane (metric) coordinates of the ray:
 * U = d (Rr)_x / (Rr)_z (right), V = -d (Rr)_y / (Rr)_z (up); the origin
 * is the foot of the perpendicular from the projection centre.
 */
typedef struct fxd_plane_pose {
    double d;           /* distance to the plane, object unit */
    double phi, omega;  /* radians */
} fxd_plane_pose;

typedef enum fxd_plane_kind {
    FXD_SEG_ANY = 0,    /* a length only */
    FXD_SEG_H = 1,      /* horizontal on the plane */
    FXD_SEG_V = 2       /* vertical on the plane */
} fxd_plane_kind;

/** A segment between two photo points (as lens rays, any length) of known length. */
typedef struct fxd_plane_segment {
    fxd_plane_kind kind;
    double length;      /* object unit, > 0 */
    double a[3], b[3];  /* the end points' rays, lens frame */
} fxd_plane_segment;

typedef struct fxd_plane_result {
    fxd_plane_pose pose;
    double sigma[3];    /* estimated errors of d, phi, omega (a posteriori; 0 with 3 segments) */
    double rms;         /* RMS length residual, object unit */
    unsigned iterations;
} fxd_plane_result;

/** Ray -> plane coordinates (U, V). FXD_E_MODEL when the ray does not
 *  meet the plane in front of the camera. */
int fxd_plane_point(const fxd_plane_pose *p, const double ray[3], double *U, double *V);

/** Plane coordinates -> lens ray (unit length). */
int fxd_plane_ray(const fxd_plane_pose *p, double U, double V, double ray[3]);

/**
 * d, phi, omega from n >= 3 segments: Levenberg-Marquardt on the length
 * residuals, from d = median(length / length at d = 1, phi = omega = 0).
 * @param resid  optional, n doubles: measured (computed) minus known length
 * @return FXD_OK; FXD_E_MODEL with err->index for a bad segment (length
 *         <= 0, a ray not finite or not in front, both ends on one ray),
 *         with -1 for fewer than 3 segments, segments that do not
 *         determine the orientation (a singular system) or no convergence.
 */
int fxd_plane_solve(const fxd_plane_segment *segs, size_t n, fxd_plane_result *res,
                    double *resid, fxd_calib_error *err);

/** fxd_coord_fn context for a rectified view of the plane: output pixel
 *  (u, v) is plane point U = u0 + (u + 0.5) step, V = v0 - (v + 0.5) step
 *  (u0, v0: the top-left corner of the view), seen through `lens`. */
typedef struct fxd_plane_view {
    const fxd_lens *lens;
    fxd_plane_pose pose;
    double u0, v0, step;
} fxd_plane_view;

int fxd_plane_view_coord(void *ctx, double u, double v, double *sx, double *sy);

#ifdef __cplusplus
}
#endif

#endif /* FXDEWARP_CALIB_H */
