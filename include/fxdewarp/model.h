/*
 * fxdewarp/model.h - lens models, output views and map generation (host,
 * double precision). Knows no files: maps are built into memory and the
 * I/O layer writes them.
 *
 * Pixel convention (every tool and map follows it): pixel (i, j) is the
 * sample whose centre is at x = i, y = j. A W x H frame covers
 * [-0.5, W - 0.5] x [-0.5, H - 0.5]; its centre is ((W-1)/2, (H-1)/2).
 * An image circle of radius R centred on the frame touches the frame's
 * outer edges when R = W/2 (so a 180 degree circle filling a 1920-wide
 * frame has R = 960, centre 959.5).
 *
 * Camera axes: x right, y down, z forward along the optical axis. A ray
 * (x, y, z) makes the angle theta = atan2(sqrt(x^2 + y^2), z) with the axis.
 */
#ifndef FXDEWARP_MODEL_H
#define FXDEWARP_MODEL_H

#include <stddef.h>
#include <stdint.h>

#include "fxdewarp/mapfile.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum fxd_projection {
    FXD_PROJ_EQUIDISTANT = 0,   /* r = f theta */
    FXD_PROJ_EQUISOLID = 1,     /* r = 2 f sin(theta / 2) */
    FXD_PROJ_STEREOGRAPHIC = 2, /* r = 2 f tan(theta / 2) */
    FXD_PROJ_ORTHOGRAPHIC = 3,  /* r = f sin(theta) */
    FXD_PROJ_RECTILINEAR = 4    /* r = f tan(theta) */
} fxd_projection;

/** Name ("equidistant", ...) and lookup by name (-1 if unknown). */
const char *fxd_projection_name(fxd_projection p);
int fxd_projection_from_name(const char *name);

/** Largest theta (radians) on which projection p is defined and invertible
 *  (equidistant, equisolid: pi; stereographic: just below pi; orthographic:
 *  pi/2; rectilinear: just below pi/2). */
double fxd_projection_max_theta(fxd_projection p);

/** r = forward(theta) for focal length f (pixels). theta in [0, max_theta]. */
double fxd_projection_forward(fxd_projection p, double f, double theta);

/** theta = inverse(r). FXD_E_MODEL when r has no ray (r < 0, or beyond the
 *  projection's largest radius). */
int fxd_projection_inverse(fxd_projection p, double f, double r, double *theta);

/* ---- Distortion (src/model/distortion.c; conventions in docs/lens.md) ----
 * A distortion model composes with any projection. It works on the
 * normalised plane of the lens (focal length 1, origin at the optical
 * centre, x right, y down): the ideal point of a ray at angle theta and
 * azimuth (ca, sa) is P(theta) (ca, sa), P the projection for f = 1, and
 * the pixel is (cx + f (xd + skew yd), cy + fy yd) for the distorted
 * point (xd, yd). The models never convert into one another. */
typedef enum fxd_distortion_model {
    FXD_DIST_NONE = 0,            /* the ideal projection */
    FXD_DIST_KANNALA_BRANDT = 1,  /* cv::fisheye: r_d = P(theta) (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8),
                                     t = theta; c = k1 k2 k3 k4 (n = 4) */
    FXD_DIST_OPENCV = 2,          /* cv pinhole distortion on the normalised plane: c = k1 k2 p1 p2
                                     [k3 [k4 k5 k6 [s1 s2 s3 s4 [taux tauy]]]] (n = 4, 5, 8, 12, 14) */
    FXD_DIST_LI_LI = 3,           /* Li & Li eq. 19, a correction: ideal = distorted + delta(distorted);
                                     c = k1 k2 k3 p1 p2 (n = 5), p1 on r^2 + 2x^2 */
    FXD_DIST_LI_LI_TANGENT = 4    /* Li & Li eq. 17-20 on the tangent plane (their FDDLT): the
                                     distorted point's tangent point t = tan(P^-1(|d|)) d/|d|,
                                     ideal tangent point of the ray tan(theta) (ca, sa) =
                                     A^-1 (u + delta(u)), u = t - (x0, z0), A = [ax as; 0 az];
                                     c = k1 k2 k3 p1 p2 [x0 z0 [ax az as]] (n = 5, 7, 10;
                                     fewer: x0 = z0 = as = 0, ax = az = 1); theta < 90 deg */
} fxd_distortion_model;

#define FXD_DIST_MAX_COEFFS 14

typedef struct fxd_distortion {
    fxd_distortion_model model;
    unsigned n;                     /* coefficients given (the model's allowed counts) */
    double c[FXD_DIST_MAX_COEFFS];  /* in the model's order; the rest are 0 */
} fxd_distortion;

/** Model names: "none", "kannala-brandt", "opencv", "li-li", "li-li-tangent";
 *  lookup (-1 if unknown). */
const char *fxd_distortion_name(fxd_distortion_model m);
int fxd_distortion_from_name(const char *name);

/** Fill `d` with model m and coefficients c[0..n-1]. FXD_E_MODEL on an unknown
 *  model, a count the model does not take (KB: 4; OpenCV: 4, 5, 8, 12, 14;
 *  Li-Li: 5; Li-Li tangent: 5, 7, 10; none: 0) or a coefficient that is not finite
 *  (Li-Li tangent also: ax <= 0 or az <= 0). c may be NULL when n = 0. */
int fxd_distortion_init(fxd_distortion *d, fxd_distortion_model m, const double *c, unsigned n);

/** Ray at angle theta (radians, in [0, theta_max]) and unit azimuth (ca, sa)
 *  -> distorted point on the normalised plane. FXD_E_MODEL when there is no
 *  such point (Li-Li: the correction could not be inverted inside the field). */
int fxd_distortion_forward(const fxd_distortion *d, fxd_projection p, double theta_max,
                           double theta, double ca, double sa, double *xd, double *yd);

/** Inverse of fxd_distortion_forward: distorted normalised point -> angle
 *  theta in [0, theta_max] and unit azimuth (1, 0 on the axis). Newton's
 *  method, bracketed (1-D, with bisection) or damped (2-D, halving steps).
 *  FXD_E_MODEL when the point has no ray inside theta_max. */
int fxd_distortion_inverse(const fxd_distortion *d, fxd_projection p, double theta_max,
                           double xd, double yd, double *theta, double *ca, double *sa);

/** Checks that `d` on projection p maps the field [0, theta_max] one to one
 *  (radial part strictly increasing, Jacobian positive, rational and tilt
 *  denominators positive). FXD_E_MODEL if not, with *fold_theta (may be NULL)
 *  = the smallest field angle where it folds back, or -1 when the
 *  coefficients themselves are invalid. */
int fxd_distortion_check(const fxd_distortion *d, fxd_projection p, double theta_max,
                         double *fold_theta);

/** A lens on a sensor: projection, centre, focal length, field of view,
 *  and (since 0.2) aspect, skew and distortion. A struct whose new fields
 *  are zero behaves exactly as a 0.1 lens. */
typedef struct fxd_lens {
    fxd_projection proj;
    double cx, cy;          /* optical centre, pixels (pixel-centre convention) */
    double f;               /* focal length, pixels (along x: OpenCV's fx) */
    double fov;             /* full field of view, radians (rays with theta > fov/2 are invalid) */
    uint32_t width, height; /* sensor frame size */
    double fy;              /* focal length along y, pixels; 0 = f (square pixels) */
    double skew;            /* cv::fisheye alpha (K[0][1] = f skew); 0 = none */
    fxd_distortion dist;    /* FXD_DIST_NONE: the ideal projection */
} fxd_lens;

/** Place a lens by its focal length. FXD_E_MODEL on f <= 0, fov <= 0 or
 *  fov/2 beyond the projection's domain, or a zero frame size. */
int fxd_lens_init(fxd_lens *lens, fxd_projection proj, uint32_t width, uint32_t height,
                  double cx, double cy, double f, double fov);

/** Place a lens by its image circle: f is chosen so that the ray at fov/2
 *  lands on the circle of `radius` (equidistant 180 degrees: f = 2r/pi). */
int fxd_lens_init_circle(fxd_lens *lens, fxd_projection proj, uint32_t width, uint32_t height,
                         double cx, double cy, double radius, double fov);

/** Place a lens by an OpenCV-style camera matrix K = [fx, fx skew, cx; 0, fy, cy;
 *  0, 0, 1] (fx = f; skew is cv::fisheye's alpha). No distortion. FXD_E_MODEL
 *  as fxd_lens_init, and on fy <= 0 or a skew that is not finite. */
int fxd_lens_init_intrinsics(fxd_lens *lens, fxd_projection proj, uint32_t width,
                             uint32_t height, double fx, double fy, double cx, double cy,
                             double skew, double fov);

/** Give the lens a distortion model (a copy of *d; NULL = none), checked with
 *  fxd_distortion_check over the lens's field. On FXD_E_MODEL the lens is
 *  unchanged and *fold_theta (may be NULL) says where it folds (-1: bad
 *  coefficients). Call it again after changing fov or proj. */
int fxd_lens_set_distortion(fxd_lens *lens, const fxd_distortion *d, double *fold_theta);

/** Largest full field (radians) that proj and the lens's distortion map one
 *  to one: 2 x the projection's max_theta, or just inside the first fold.
 *  lens->dist may have been assigned directly (not yet checked): this is how
 *  a caller learns which fov to give fxd_lens_set_distortion. */
double fxd_lens_max_fov(const fxd_lens *lens);

/** Set the lens's fov to the smallest field whose image covers the whole
 *  frame (its border, corners included), but at most fxd_lens_max_fov().
 *  For a fisheye whose circle sits inside the frame that is the largest
 *  field the model is one to one on. FXD_E_MODEL if no field fits. Usual
 *  order: lens.dist = d; fxd_lens_fit_fov(&lens); fxd_lens_set_distortion(&lens, &d, &fold). */
int fxd_lens_fit_fov(fxd_lens *lens);

/** Project a ray (any length) into the lens image. Returns 1 and sets
 *  (*sx, *sy) when the ray is inside the field of view, else 0. Does not
 *  check the frame: see fxd_lens_in_frame. */
int fxd_lens_project(const fxd_lens *lens, const double ray[3], double *sx, double *sy);

/** Unproject an image point into a unit ray. Returns 1 if the point has a ray
 *  inside the field of view, else 0. */
int fxd_lens_unproject(const fxd_lens *lens, double sx, double sy, double ray[3]);

/** 1 when (x, y) lies inside the frame, [-0.5, W-0.5] x [-0.5, H-0.5]. */
int fxd_lens_in_frame(const fxd_lens *lens, double x, double y);

/* ---- Views ---------------------------------------------------------------
 * A view says which ray each output pixel looks along (docs/views.md has
 * the conventions with pictures and worked examples). Three frames, all
 * with x right, y down, z forward:
 *
 *   lens frame   the camera axes above (z along the optical axis);
 *   world frame  X right, Y down (gravity), Z forward and level: the lens
 *                frame of a camera on a wall looking at the horizon;
 *   view frame   the virtual camera's own axes.
 *
 * The mount M turns lens rays into world rays (world = M lens):
 *   wall     M = I          the axis is level, pointing at +Z;
 *   ceiling  M = Rx(-90deg) the axis points down (+Y), the top of the
 *                           fisheye image (-y) faces world forward (+Z);
 *   floor    M = Rx(+90deg) the axis points up (-Y), the bottom of the
 *                           fisheye image (+y) faces world forward (+Z).
 * The view's orientation turns view rays into world rays:
 *   world = Ry(yaw) Rx(pitch) Rz(roll) view, so that
 *   lens ray = M^T Ry(yaw) Rx(pitch) Rz(roll) view ray,
 * with right-handed rotations Rx(a) = [1 0 0; 0 c -s; 0 s c],
 * Ry(a) = [c 0 s; 0 1 0; -s 0 c], Rz(a) = [c -s 0; s c 0; 0 0 1]:
 *   yaw (pan)    about the world vertical Y, applied last; positive turns
 *                right: yaw 90deg looks along +X;
 *   pitch (tilt) about the panned camera's x axis; positive looks up
 *                (pitch 90deg looks along -Y), relative to the horizon;
 *   roll         about the view's own axis, applied first; positive turns
 *                the camera clockwise as seen from behind it, so the
 *                picture turns counter-clockwise.
 * Angles are radians. A ceiling-mounted camera pans about its optical axis.
 */

typedef enum fxd_view_type {
    FXD_VIEW_PERSPECTIVE = 0, /* rectilinear virtual camera (pan, tilt, zoom) */
    FXD_VIEW_PANORAMA = 1,    /* cylinder about the world vertical axis */
    FXD_VIEW_EQUIRECT = 2     /* longitude / latitude grid */
} fxd_view_type;

typedef enum fxd_mount {
    FXD_MOUNT_WALL = 0,       /* looking horizontally (the default) */
    FXD_MOUNT_CEILING = 1,    /* looking down */
    FXD_MOUNT_FLOOR = 2       /* looking up */
} fxd_mount;

/** Vertical mapping of a panorama. */
typedef enum fxd_vmap {
    FXD_VMAP_ANGLE = 0,       /* elevation linear in the row (constant angle, equirect-like) */
    FXD_VMAP_TAN = 1          /* tan(elevation) linear in the row (a true cylinder) */
} fxd_vmap;

/** An output view: which ray each output pixel looks along. Make one with
 *  an fxd_view_init_* function (which sets every field), then optionally
 *  fxd_view_orient. */
typedef struct fxd_view {
    fxd_view_type type;
    uint32_t width, height;
    double f;               /* perspective focal length f', pixels (zoom); 0 otherwise */
    double cx, cy;          /* perspective principal point, default ((W-1)/2, (H-1)/2) */
    /* Panorama and equirect: angles (radians) at the frame's outer edges. */
    double az0, az1;        /* azimuth / longitude at u = -0.5 (left) and u = W - 0.5 (right) */
    double el_lo, el_hi;    /* elevation / latitude at v = H - 0.5 (bottom) and v = -0.5 (top) */
    fxd_vmap vmap;          /* panorama vertical mapping (equirect: FXD_VMAP_ANGLE) */
    /* Orientation (fxd_view_orient; init: wall mount, all angles 0). */
    fxd_mount mount;
    double yaw, pitch, roll; /* radians */
    int rotated;            /* 0: rot is the identity and is not applied */
    double rot[9];          /* lens ray = rot * view-frame ray (row-major) */
} fxd_view;

/** Perspective view with focal length f' in pixels (centre at the frame centre). */
int fxd_view_init_perspective(fxd_view *view, uint32_t width, uint32_t height, double f);

/** Perspective view given its horizontal field of view (radians, < pi):
 *  f' = (W/2) / tan(hfov/2). */
int fxd_view_init_perspective_hfov(fxd_view *view, uint32_t width, uint32_t height, double hfov);

/**
 * Cylindrical panorama about the world vertical axis. Column u looks at
 * azimuth az0 + (u + 0.5) / W * (az1 - az0) (the pan angle: 0 is world
 * forward, increasing to the right); row v at elevation (up positive)
 *   FXD_VMAP_ANGLE: el = el_hi - (v + 0.5) / H * (el_hi - el_lo)
 *   FXD_VMAP_TAN:   tan el = tan el_hi - (v + 0.5) / H * (tan el_hi - tan el_lo).
 * A ceiling or floor mount sees all 360 degrees (az -pi..pi); a wall mount
 * sees the half in front (-pi/2..pi/2) with a 180 degree lens. The
 * orientation (fxd_view_orient) turns the cylinder; yaw adds to azimuth.
 * @return FXD_OK; FXD_E_ARG (NULL); FXD_E_MODEL: zero size, angles not
 *         finite, az1 <= az0 or az1 - az0 > 2 pi, el_hi <= el_lo, |el| > pi/2
 *         (FXD_VMAP_TAN: |el| must stay below pi/2), unknown vmap
 */
int fxd_view_init_panorama(fxd_view *view, uint32_t width, uint32_t height, double az0,
                           double az1, double el_lo, double el_hi, fxd_vmap vmap);

/** Equirectangular view: longitude lon0..lon1 across (left to right),
 *  latitude lat_hi..lat_lo down (top to bottom), both linear in the pixel;
 *  longitude and latitude are azimuth and elevation of the view frame, so
 *  (0, 0) is the view's forward axis. The same geometry as a panorama with
 *  FXD_VMAP_ANGLE; lat may reach the poles (+-pi/2). Errors as there. */
int fxd_view_init_equirect(fxd_view *view, uint32_t width, uint32_t height, double lon0,
                           double lon1, double lat_lo, double lat_hi);

/** Set the mount and the pan/tilt/roll of any view (conventions above);
 *  replaces an earlier orientation. FXD_E_MODEL on an unknown mount or an
 *  angle that is not finite; FXD_E_ARG on NULL. */
int fxd_view_orient(fxd_view *view, fxd_mount mount, double yaw, double pitch, double roll);

/** The mount rotation M (world ray = M * lens ray), row-major. FXD_E_MODEL
 *  for an unknown mount. */
int fxd_mount_matrix(fxd_mount mount, double m[9]);

/** Names ("wall", "ceiling", "floor"; "angle", "tan"; "perspective",
 *  "panorama", "equirect") and lookup by name (-1 if unknown). */
const char *fxd_mount_name(fxd_mount m);
int fxd_mount_from_name(const char *name);
const char *fxd_vmap_name(fxd_vmap m);
int fxd_vmap_from_name(const char *name);
const char *fxd_view_type_name(fxd_view_type t);
int fxd_view_type_from_name(const char *name);

/** Ray (lens frame, any length) of output position (u, v) (may be
 *  fractional, e.g. chroma sites, or outside the frame: the mapping is
 *  extended smoothly). Returns 1 if the view defines a ray there. */
int fxd_view_ray(const fxd_view *view, double u, double v, double ray[3]);

/** The inverse: output position of a lens-frame ray. Returns 1 and sets
 *  (*u, *v), possibly outside the frame, when the view has a position for
 *  the ray (perspective: in front of the virtual camera; panorama and
 *  equirect: off the poles, azimuth taken within pi of the range's centre). */
int fxd_view_project(const fxd_view *view, const double ray[3], double *u, double *v);

/** Source position of output position (u, v): the view's ray through the
 *  lens. Returns 1 if valid (in the field and inside the source frame). */
int fxd_map_point(const fxd_lens *lens, const fxd_view *view, double u, double v,
                  double *sx, double *sy);

/** One line describing the view for a map's provenance text, e.g.
 *  "perspective, out 1280x720, f 640 px (hfov 90 deg), mount wall, yaw 30
 *  pitch -10 roll 0 deg" (no newline). Returns snprintf's count. */
int fxd_view_describe(const fxd_view *view, char *buf, size_t size);

/* ---- Fitting a perspective view to the lens ------------------------------
 * For a perspective view of a given size, principal point and orientation,
 * the two ends of the zoom range (f' in pixels; a larger f' zooms in):
 *
 *   f0 (balance 0, no invalid border): the smallest f' at which every
 *      output pixel centre is valid (fxd_map_point: in the lens field and
 *      inside the source frame) and no point of the output frame (its
 *      corners are at -0.5 and W-0.5, H-0.5) looks more than max_theta off
 *      the view axis;
 *   f1 (balance 1, the whole field visible): the largest f' at which every
 *      valid ray within max_theta of the view axis lands inside the output
 *      frame [-0.5, W-0.5] x [-0.5, H-0.5]. A perspective view cannot show
 *      rays 90 degrees off its axis, so max_theta caps "the whole field";
 *      a lens whose field ends before the cap is seen whole.
 *
 * and fxd_view_fit sets f' = (1 - balance) f0 + balance f1, linear in f'
 * as OpenCV's fisheye::estimateNewCameraMatrixForUndistortRectify. f1 <= f0.
 * The search (bisection on f' over the output's border pixels, then a check
 * of every pixel; bisection on the angle along 4 (W + H) directions, then a
 * refinement around the tightest one) assumes the valid rays form a region
 * star-shaped about the view axis, as a lens field cropped by the frame does.
 * max_theta: radians in (0, pi/2); 0 selects FXD_FIT_MAX_THETA.
 */
#define FXD_FIT_MAX_THETA 1.3962634015954636 /* 80 degrees */

/** f0 and f1 above for `view` (a perspective view; its f is not used).
 *  FXD_E_MODEL when the view is not perspective, its axis is outside the
 *  lens field or frame, or max_theta is out of range; FXD_E_ARG on NULL. */
int fxd_view_fit_limits(const fxd_view *view, const fxd_lens *lens, double max_theta,
                        double *f0, double *f1);

/** Set view->f from balance in [0, 1] (FXD_E_MODEL outside or NaN), as above. */
int fxd_view_fit(fxd_view *view, const fxd_lens *lens, double balance, double max_theta);

/* ---- Layouts: several views in one output frame ---------------------------
 * A layout places views in non-overlapping rectangles of one output frame:
 * cell k covers pixels x_k .. x_k + W_k - 1, y_k .. y_k + H_k - 1 (W_k x H_k
 * is the cell view's size), and a pixel (i, j) there maps as pixel
 * (i - x_k, j - y_k) of that view. Pixels in no cell are invalid (fill).
 * A fractional position (a chroma site) belongs to the cell of the pixel
 * whose square [i - 0.5, i + 0.5) x [j - 0.5, j + 0.5) holds it (on the
 * frame's right or bottom edge: the last pixel) and uses the same offset;
 * put cells on even coordinates so no 4:2:0 chroma sample straddles two.
 */
#define FXD_LAYOUT_MAX 16

typedef struct fxd_layout_cell {
    fxd_view view;          /* a copy; its width x height is the cell's size */
    uint32_t x, y;          /* top-left pixel of the cell in the output frame */
} fxd_layout_cell;

typedef struct fxd_layout {
    uint32_t width, height; /* the output frame */
    unsigned count;
    fxd_layout_cell cell[FXD_LAYOUT_MAX];
} fxd_layout;

/** An empty layout of width x height (FXD_E_MODEL on a zero size). */
int fxd_layout_init(fxd_layout *layout, uint32_t width, uint32_t height);

/** Add a copy of `view` with its top-left pixel at (x, y). FXD_E_MODEL when
 *  the rectangle leaves the frame or overlaps a cell already added;
 *  FXD_E_ARG on NULL or when FXD_LAYOUT_MAX cells are there. */
int fxd_layout_add(fxd_layout *layout, const fxd_view *view, uint32_t x, uint32_t y);

/** A cols x rows grid of n = cols * rows views of one size, row-major
 *  (a quad: 2 x 2; a dual panorama: 1 x 2, stacked). The frame is
 *  (cols W) x (rows H). FXD_E_MODEL when the sizes differ or n is wrong. */
int fxd_layout_grid(fxd_layout *layout, unsigned cols, unsigned rows, const fxd_view *views,
                    unsigned n);

/** The cell holding output position (u, v): its index (and the position
 *  in the cell's view in *lu, *lv), or -1 when none does. */
int fxd_layout_find(const fxd_layout *layout, double u, double v, double *lu, double *lv);

/** fxd_map_point through a layout: 1 if (u, v) is in a cell and its view's
 *  ray is valid in the lens. */
int fxd_layout_map_point(const fxd_lens *lens, const fxd_layout *layout, double u, double v,
                         double *sx, double *sy);

/* ---- Map building ------------------------------------------------------ */

typedef enum fxd_map_kind {
    FXD_KIND_COORD = 0,     /* dense coordinate map */
    FXD_KIND_WEIGHTS = 1    /* dense stored-weights map (F <= 7) */
} fxd_map_kind;

typedef struct fxd_mapgen_opts {
    fxd_map_kind kind;
    unsigned frac_bits;     /* 5..8 (weights kind: 5..7) */
    fxd_chroma_siting siting; /* FXD_SITING_NONE: no chroma section; a 4:2:0 siting: a
                                 ceil(W/2) x ceil(H/2) chroma plane (plane 1);
                                 FXD_SITING_422: ceil(W/2) x H (plane 2, YUYV/UYVY) */
    unsigned entry_format;  /* 0: the smallest that fits; else an fxd_map_entry_format */
    const char *text;       /* provenance text (may be NULL); "key: value" lines */
} fxd_mapgen_opts;

/** Defaults: coordinate kind, F = 8, no chroma, automatic entry format, no text. */
fxd_mapgen_opts fxd_mapgen_opts_default(void);

/** Source-coordinate function: the exact (unquantised) source position of
 *  output position (u, v) of the full-resolution plane. Returns 1 if valid. */
typedef int (*fxd_coord_fn)(void *ctx, double u, double v, double *sx, double *sy);

/**
 * Build a map file in memory from any coordinate function (the lens and
 * view path below, tests' random maps, later views). Quantises each
 * coordinate once, with rounding; clamps positions within the last half
 * pixel of the frame so the 2x2 block stays inside; marks the rest invalid.
 * Chroma entries are computed from `fn` at the chroma sample sites.
 * @param out  receives a malloc'ed buffer (free() it), aligned to FXD_MAP_ALIGN
 * @return FXD_OK, FXD_E_ARG, FXD_E_MODEL (F or format cannot hold the source
 *         size), FXD_E_OVERFLOW, FXD_E_NOMEM
 */
int fxd_mapgen_build(uint32_t out_w, uint32_t out_h, uint32_t src_w, uint32_t src_h,
                     fxd_coord_fn fn, void *ctx, const fxd_mapgen_opts *opts,
                     uint8_t **out, size_t *out_len);

/** fxd_mapgen_build with fxd_map_point(lens, view) as the coordinate function. */
int fxd_mapgen_lens(const fxd_lens *lens, const fxd_view *view, const fxd_mapgen_opts *opts,
                    uint8_t **out, size_t *out_len);

/** Quantise one coordinate as the map builder does: returns 1 and sets *q
 *  (Q.F) when -0.5 <= x <= n - 0.5, else 0. Clamps to [0, (n-1)*2^F - 1]. */
int fxd_quantize_coord(double x, uint32_t n, unsigned frac_bits, uint32_t *q);

/* ---- Mesh maps (format v1.1) --------------------------------------------
 * A vertex every 2^s output pixels instead of an entry per pixel, the
 * positions between them interpolated by the core (fxdewarp/mesh.h), and
 * the valid pixels of each row as spans (docs/mapfile.md, "Mesh maps").
 */

/** One plane of a mesh map given explicitly, for fxd_mesh_write(). */
typedef struct fxd_mesh_plane_desc {
    unsigned step;              /* s, 2..6: vertex (i, j) is output pixel (i 2^s, j 2^s) */
    unsigned vertex_format;     /* FXD_EFMT_VERTEX_S16 or FXD_EFMT_VERTEX_S24 */
    const int32_t *vertices;    /* grid rows of grid columns (x, y) pairs, signed Q.F of
                                   the plane's source (grid: ceil(h/2^s)+1 x ceil(w/2^s)+1) */
    const uint32_t *span_count; /* spans of each row of the plane; NULL: every pixel valid */
    const uint32_t *spans;      /* the rows' spans in row order, half-open [x0, x1) pairs,
                                   sorted, not overlapping (touching ones are merged) */
} fxd_mesh_plane_desc;

/**
 * Write a mesh map file (v1.1) from given vertices and spans: MESH and
 * SPANS sections for plane 0, for plane 1 too when `siting` is not NONE
 * (then `chroma` describes the ceil(W/2) x ceil(H/2) plane reading the
 * ceil(sw/2) x ceil(sh/2) source chroma plane; with FXD_SITING_422 the
 * ceil(W/2) x H plane 2 reading ceil(sw/2) x sh), then TEXT if `text` is set.
 * @param out  receives a malloc'ed buffer aligned to FXD_MAP_ALIGN (free() it)
 * @return FXD_OK; FXD_E_ARG (sizes, F outside 5..8, s outside 2..6, a
 *         vertex outside +-2^(15+F) or its format, spans out of order or
 *         range, bad text); FXD_E_OVERFLOW; FXD_E_NOMEM
 */
int fxd_mesh_write(uint32_t out_w, uint32_t out_h, uint32_t src_w, uint32_t src_h,
                   unsigned frac_bits, fxd_chroma_siting siting,
                   const fxd_mesh_plane_desc *full, const fxd_mesh_plane_desc *chroma,
                   const char *text, uint8_t **out, size_t *out_len);

typedef struct fxd_mesh_opts {
    unsigned frac_bits;       /* F of vertices and positions, 5..8 (default 8) */
    double tolerance;         /* pixels (default 0.1): choose, per plane, the largest s in
                                 2..6 whose worst deviation stays within it */
    unsigned step;            /* 0 (default): choose from the tolerance; 2..6: use this s */
    fxd_chroma_siting siting; /* FXD_SITING_NONE (default): no chroma plane; 4:2:0 sitings
                                 or FXD_SITING_422 as fxd_mapgen_opts */
    unsigned vertex_format;   /* 0 (default): the smallest that holds the plane's vertices;
                                 else FXD_EFMT_VERTEX_S16 or _S24 */
    const char *text;         /* provenance text (may be NULL) */
    /* Optional: the model's source position at the vertices, where `fn`
     * may answer 0 (outside the frame) though the model has a value; the
     * last vertex row and column lie beyond the output frame. NULL: fn. */
    fxd_coord_fn vertex_fn;
    void *vertex_ctx;
} fxd_mesh_opts;

/** Defaults: F = 8, tolerance 0.1 px, s chosen, no chroma, automatic vertex format. */
fxd_mesh_opts fxd_mesh_opts_default(void);

/** What fxd_mapgen_mesh built, per plane. Deviations are in pixels of the
 *  plane's source, over its valid pixels: the distance between the position
 *  the core computes (fxd_mesh_positions) and the exact one, the latter
 *  clamped into [0, n - 1 - 2^-F] per axis as the dense map clamps it. */
typedef struct fxd_mesh_plane_stats {
    unsigned step;            /* s chosen (or forced) */
    uint32_t grid_width, grid_height;
    unsigned vertex_format;
    uint32_t extrapolated;    /* vertices where the model had no value */
    uint64_t valid;           /* valid output pixels */
    uint32_t spans;           /* spans over all rows */
    uint32_t span_list;       /* entries in the span list (rows with 2+ spans) */
    size_t mesh_bytes, span_bytes; /* section sizes */
    double max_dev, mean_dev; /* of the chosen s */
    double dev_by_step[FXD_MESH_STEP_MAX + 1]; /* worst deviation of each s tried; -1 if not */
} fxd_mesh_plane_stats;

typedef struct fxd_mesh_stats {
    unsigned planes;          /* 1, or 2 with chroma */
    fxd_mesh_plane_stats plane[2];
    int within_tolerance;     /* every plane's max_dev <= tolerance */
    size_t bytes;             /* the file */
    size_t dense_bytes;       /* the file fxd_mapgen_build writes for the same sizes, F,
                                 siting and text (coordinate kind, automatic format) */
} fxd_mesh_stats;

/**
 * Build a mesh map from any coordinate function. Validity is exactly the
 * dense map's, per pixel: `fn` answers 1 and fxd_quantize_coord accepts
 * both coordinates (chroma: at the chroma sites); it becomes the SPANS.
 * Vertices are the model's positions at the vertex sites (opts->vertex_fn,
 * else fn), rounded to Q.F; where the model has none, they are
 * extrapolated from valid neighbours. Each plane gets the largest s whose
 * worst deviation is within opts->tolerance, or s = 2 with
 * stats->within_tolerance = 0 when none is; opts->step forces s.
 * @param stats  optional (may be NULL)
 * @return as fxd_mesh_write; FXD_E_ARG also for a bad option
 */
int fxd_mapgen_mesh(uint32_t out_w, uint32_t out_h, uint32_t src_w, uint32_t src_h,
                    fxd_coord_fn fn, void *ctx, const fxd_mesh_opts *opts,
                    uint8_t **out, size_t *out_len, fxd_mesh_stats *stats);

/** fxd_mapgen_mesh for a lens and a view; vertices come from the view's
 *  ray through the lens, inside the field of view, also where the ray
 *  lands outside the frame (opts->vertex_fn is ignored). */
int fxd_mapgen_mesh_lens(const fxd_lens *lens, const fxd_view *view,
                         const fxd_mesh_opts *opts, uint8_t **out, size_t *out_len,
                         fxd_mesh_stats *stats);

/* ---- Accuracy ---------------------------------------------------------- */

/** Error of a dewarped plane against float64 bilinear interpolation of the
 *  source at the exact (unquantised) positions given by `fn`. */
typedef struct fxd_accuracy {
    double max_abs;   /* largest |out - ref|, gray levels */
    double mean;      /* mean signed error (bias) */
    double mean_abs;  /* mean |error| */
    double psnr;      /* dB, 255 peak; INFINITY when exact */
    uint64_t samples; /* valid samples compared */
} fxd_accuracy;

/** Compare `dst` (out_w x out_h, nch interleaved channels) with the
 *  reference. Pixels that `fn` marks invalid are skipped. */
int fxd_accuracy_measure(uint32_t out_w, uint32_t out_h, fxd_coord_fn fn, void *ctx,
                         unsigned nch, const uint8_t *src, size_t src_stride,
                         uint32_t src_w, uint32_t src_h, const uint8_t *dst,
                         size_t dst_stride, fxd_accuracy *acc);

/** fxd_coord_fn adapter for a lens and a view: ctx points to this. */
typedef struct fxd_lens_view {
    const fxd_lens *lens;
    const fxd_view *view;
} fxd_lens_view;
int fxd_lens_view_coord(void *ctx, double u, double v, double *sx, double *sy);

/** fxd_coord_fn adapter for a lens and a layout: ctx points to this. */
typedef struct fxd_lens_layout {
    const fxd_lens *lens;
    const fxd_layout *layout;
} fxd_lens_layout;
int fxd_lens_layout_coord(void *ctx, double u, double v, double *sx, double *sy);

/** fxd_mapgen_build of a layout's whole frame through the lens. */
int fxd_mapgen_layout(const fxd_lens *lens, const fxd_layout *layout,
                      const fxd_mapgen_opts *opts, uint8_t **out, size_t *out_len);

/* ---- Slice mode (sizing; the core's plan.h runs it) ------------------------ */

struct fxd_plan;

/**
 * The smallest ring buffer, in source rows, that lets a sensor delivering
 * `slice` rows at a time (in order, top to bottom) feed every band of the
 * plan's slice table as soon as its rows have arrived, rows freed once no
 * later band reads them (the slice being written counts as held): the
 * height of fxd_plan_run_ring()'s ring. A line buffer that keeps every
 * band's window contiguous (docs/architecture.md) adds window - 1 rows.
 * @param ring    the ring's rows: the most rows held at once
 * @param window  the tallest band window (fxd_plan_band_rows() of one band)
 * @return FXD_OK; FXD_E_ARG (NULL, slice 0).
 */
int fxd_slice_ring_rows(const struct fxd_plan *plan, uint32_t slice, uint32_t *ring,
                        uint32_t *window);

/* ---- Tile plans ------------------------------------------------------------ */

/**
 * Add a tile plan (fxdewarp/tile.h, docs/mapfile.md "Tile plans") to a map
 * file: output tiles of tile_w x tile_h pixels, a TILES section for the
 * full plane and, when the map has one, the chroma plane (tile_w / 2 x
 * tile_h / 2 for 4:2:0: even sizes needed then), each tile's rectangle its
 * tight footprint (fxd_map_plane_footprint). A plan already in the map is
 * replaced; every other section is kept as it is.
 * @param map  a valid map, aligned to FXD_MAP_ALIGN
 * @param out  receives a malloc'ed buffer (free() it), aligned to FXD_MAP_ALIGN
 * @return FXD_OK; fxd_map_open's status for a bad map; FXD_E_UNSUPPORTED
 *         for a packed 4:2:2 map (siting FXD_SITING_422: no tile plans
 *         yet); FXD_E_ARG (tile size 0, above the output size or odd with
 *         chroma); FXD_E_OVERFLOW; FXD_E_NOMEM
 */
int fxd_map_add_tiles(const uint8_t *map, size_t len, uint32_t tile_w, uint32_t tile_h,
                      uint8_t **out, size_t *out_len);

/* ---- Synthetic scene --------------------------------------------------- */

/** Render the built-in test scene (a checkerboard room with coloured walls
 *  and a numbered floor) through `lens` into a packed RGB24 buffer of
 *  lens->width x lens->height, supersampled ss x ss per pixel (ss >= 1).
 *  Pixels outside the field of view are black. */
int fxd_scene_render_rgb(const fxd_lens *lens, unsigned ss, uint8_t *rgb, size_t stride);

/** fxd_scene_render_rgb with the lens mounted in the room: the room's axes
 *  are the world frame of the views (floor at y = +1, the red wall at
 *  z = +1), and a lens ray r sees the scene along M r (fxd_mount_matrix).
 *  FXD_MOUNT_WALL gives fxd_scene_render_rgb's picture. FXD_E_MODEL on an
 *  unknown mount. */
int fxd_scene_render_rgb_mount(const fxd_lens *lens, fxd_mount mount, unsigned ss,
                               uint8_t *rgb, size_t stride);

/** The scene's exact colour along a ray (for tests and references). */
void fxd_scene_color(const double ray[3], double rgb[3]);

#ifdef __cplusplus
}
#endif

#endif /* FXDEWARP_MODEL_H */
