/*
 * fxd-calib - fisheye photogrammetry from control points (Li & Li):
 *
 *   fxd-calib [solve] PHOTO.csv [PHOTO2.csv] --focal F [--check ID,...]
 *             [--method fdlt|fddlt|fddlt-photo] [--coeffs-out FILE]... [--lens-out FILE]...
 *   fxd-calib intersect A.coeffs B.coeffs MATCHES.csv [-o OUT.csv]
 *   fxd-calib plane SEGMENTS.csv --focal F --size WxH [--lens FILE] [--scale 1:N] -o MAP
 *
 * A thin tool: the CSV and coefficient files are src/io's
 * (fxdewarp/calibfile.h), the photogrammetry src/model's
 * (fxdewarp/calib.h), the lens file and the map the library's. This file
 * converts units, holds check points out, and reports.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/calib.h"
#include "fxdewarp/calibfile.h"
#include "fxdewarp/io.h"
#include "fxdewarp/lensfile.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

#include "common/json.h"
#include "common/tool.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define NMETHODS 3
#define MAX_CHECK_IDS 4096

static const char help_solve[] =
    "Usage: fxd-calib [solve] PHOTO.csv [PHOTO2.csv] --focal F [options]\n"
    "\n"
    "Calibrate one or two fisheye photos from control points with the Li & Li\n"
    "FDLT (11 coefficients) and FDDLT (16: with lens distortion), print the\n"
    "residuals, the parameters and, for check points held out, their errors;\n"
    "write the coefficients and a lens file (docs/calib.md).\n"
    "\n"
    "PHOTO.csv: '# units: object=mm image=px' (or image=mm pitch=0.006, object=m,\n"
    "origin=corner for pixel positions), a header 'id,X,Y,Z,x,z[,role]' and one\n"
    "control point a row; role is control, check or empty. x', z' are measured\n"
    "from the nominal image centre, x' right, z' down (image rows).\n"
    "\n"
    "  --focal F            the focal length (sphere radius): 7.5mm, 1250px, or a\n"
    "                       number in the CSV's image unit (required)\n"
    "  --check ID,ID,...    hold these points out of both calibrations as check\n"
    "                       points (also role=check in the CSV). With two photos\n"
    "                       they are intersected and their errors m_X, m_Y, m_Z and\n"
    "                       m_t = (m_X + m_Y + m_Z) / 3 are reported (the paper's\n"
    "                       Table 1); with one photo, their photo residuals\n"
    "  --method M           fdlt, fddlt (the paper, correction on the tangent\n"
    "                       plane: the lens file's li-li-tangent) or fddlt-photo\n"
    "                       (correction on the photo plane: the lens file's\n"
    "                       li-li): the solution written by --coeffs-out and\n"
    "                       --lens-out (default fddlt)\n"
    "  --coeffs-out FILE    write the coefficients of photo 1 (give it again for\n"
    "                       photo 2) for 'fxd-calib intersect'\n"
    "  --lens-out FILE      write the calibration of photo 1 (again: photo 2) as a\n"
    "                       lens file, orthographic: fdlt and fddlt exactly, with\n"
    "                       li-li-tangent distortion (the correction, principal\n"
    "                       point and principal distances); fddlt-photo with the\n"
    "                       fitted li-li correction and centre; needs --size\n"
    "  --size WxH           the frame in pixels (lens files, origin=corner CSVs)\n"
    "  --pitch MM           pixel pitch in mm (overrides the CSV's pitch=)\n"
    "  --lens-fov DEG       field of the lens file (default: the calibrated field,\n"
    "                       the control points' largest ray angle + 1 deg, doubled)\n"
    "  -q, --quiet          no per-point residuals\n"
    "  -h, --help           this help\n"
    "\n"
    "At least 6 control points (FDLT), 8 (FDDLT), not all on one plane. A point\n"
    "outside the sphere (x'^2 + z'^2 >= f^2), a line that does not parse or a\n"
    "degenerate configuration is an error with the file and line (exit 3).\n"
    "Output files are written atomically.\n"
    "\n"
    "Examples:\n"
    "  fxd-calib left.csv right.csv --focal 7.5mm --check P04,P08,P12 \\\n"
    "            --coeffs-out left.coeffs --coeffs-out right.coeffs\n"
    "  fxd-calib cam.csv --focal 7.5mm --method fddlt-photo --size 6000x4000 \\\n"
    "            --lens-out cam.lens\n"
    "\n";

static const char help_intersect[] =
    "Usage: fxd-calib intersect A.coeffs B.coeffs MATCHES.csv [-o OUT.csv] [--sigma S]\n"
    "\n"
    "Forward intersection: object coordinates of points measured in two\n"
    "calibrated photos, with estimated errors from the residuals and the normal\n"
    "matrix (docs/calib.md).\n"
    "\n"
    "MATCHES.csv: '# units: image=px' (or image=mm, pitch=, origin=corner), a header\n"
    "'id,x1,z1,x2,z2' and a row per point: its photo coordinates in photo A (x1,\n"
    "z1) and photo B (x2, z2).\n"
    "\n"
    "  -o, --output OUT     the result CSV, '-' for stdout (default '-'):\n"
    "                       id,X,Y,Z,m_X,m_Y,m_Z,s0 in the object unit\n"
    "  --sigma S            a-priori photo precision (e.g. 0.01mm, 1.5px) for the\n"
    "                       errors; default: a posteriori from the residuals\n"
    "  --size WxH, --pitch MM  as for solve, when the files do not say\n"
    "  -h, --help           this help\n"
    "\n"
    "Example:\n"
    "  fxd-calib intersect left.coeffs right.coeffs new-points.csv -o new-points-xyz.csv\n"
    "\n";

static const char help_plane[] =
    "Usage: fxd-calib plane SEGMENTS.csv --focal F --size WxH [options] [-o MAP]\n"
    "\n"
    "Plane measurement from one photo (Li & Li, section 3.1): the distance to a\n"
    "plane (a facade) and its orientation (phi, omega) from segments of known\n"
    "length on it, and a metric rectified view of the plane at a chosen scale as\n"
    "a map for fxd-apply (docs/calib.md has the geometry).\n"
    "\n"
    "SEGMENTS.csv: '# units: object=m image=px', a header\n"
    "'id,kind,length,x1,z1,x2,z2' and one segment a row: kind h (horizontal), v\n"
    "(vertical) or any, its known length, the photo coordinates of its ends.\n"
    "\n"
    "  --focal F            focal length (7.5mm, 1250px, or in the CSV's unit)\n"
    "  --size WxH           the photo's frame in pixels (required)\n"
    "  --pitch MM           pixel pitch in mm (for image=mm or a focal in mm)\n"
    "  --lens FILE          a lens file (e.g. from fxd-calib --lens-out) instead of\n"
    "                       the plain orthographic sphere model of --focal\n"
    "  -o, --output MAP     write the rectified view as a map file\n"
    "  --scale 1:N          the view's scale (default 1:200)\n"
    "  --pixel MM           the size of a view pixel at that scale, mm (default\n"
    "                       0.1: at 1:200 a pixel is 20 mm of the plane)\n"
    "  --extent U0,V0,U1,V1 plane rectangle to show, object unit (U right, V up;\n"
    "                       default: the segments' bounding box plus 5%)\n"
    "  --frac N             fraction bits of the map (5..8, default 8)\n"
    "  -h, --help           this help\n"
    "\n"
    "Example:\n"
    "  fxd-calib plane facade.csv --focal 7.5mm --pitch 0.006 --size 6000x4000 \\\n"
    "            --scale 1:200 -o facade.fxdmap\n"
    "  fxd-apply -m facade.fxdmap -i photo.png -o facade.png\n"
    "\n";

static const char exit_notes[] =
    "For fxd-calib, exit code 3 also covers control data that cannot be\n"
    "solved (too few points, coplanar points, a point outside the sphere, a\n"
    "singular system), with the file and line; 4 coefficient files whose\n"
    "object units differ; 2 is not used.\n";

static void print_help(const char *text)
{
    fputs(text, stdout);
    fputs(tool_exit_codes_help, stdout);
    fputs(exit_notes, stdout);
}

/* ---- Values ------------------------------------------------------------------ */

/* A finite plain decimal; *rest after it. */
static int num_prefix(const char *s, const char **rest, double *v)
{
    char *end;
    const char *q;
    if (!*s)
        return -1;
    for (q = s; *q && (strchr("+-.eE", *q) || (*q >= '0' && *q <= '9')); q++)
        ;
    if (q == s)
        return -1;
    errno = 0;
    *v = strtod(s, &end);
    if (end != q || errno == ERANGE || !isfinite(*v))
        return -1;
    *rest = end;
    return 0;
}

/* A length: "7.5mm", "1250px" or a plain number (unit NONE). */
static int parse_length(const char *what, const char *s, double *v, fxd_calib_image_unit *unit)
{
    const char *rest;
    if (num_prefix(s, &rest, v) != 0 || !(*v > 0))
        return tool_usage("%s: '%s' is not a positive length (e.g. 7.5mm or 1250px)", what, s);
    if (*rest == 0)
        *unit = FXD_IMAGE_UNIT_NONE;
    else if (strcmp(rest, "mm") == 0)
        *unit = FXD_IMAGE_UNIT_MM;
    else if (strcmp(rest, "px") == 0)
        *unit = FXD_IMAGE_UNIT_PX;
    else
        return tool_usage("%s: unknown unit '%s' (mm or px)", what, rest);
    return 0;
}

static int parse_plain(const char *what, const char *s, double lo, double hi, double *v)
{
    const char *rest;
    if (num_prefix(s, &rest, v) != 0 || *rest || !(*v >= lo && *v <= hi))
        return tool_usage("%s: '%s' is not a number in [%g, %g]", what, s, lo, hi);
    return 0;
}

/* A length given as (v, unit) in image unit `to` (pitch mm/px, 0 unknown). */
static int convert_length(const char *what, double v, fxd_calib_image_unit from,
                          fxd_calib_image_unit to, double pitch, double *out)
{
    if (from == FXD_IMAGE_UNIT_NONE || from == to) {
        *out = v;
        return 0;
    }
    if (!(pitch > 0))
        return tool_usage("%s in %s with photo coordinates in %s needs the pixel pitch "
                          "(pitch= in the CSV's units line, or --pitch)",
                          what, fxd_calib_image_unit_name(from), fxd_calib_image_unit_name(to));
    *out = from == FXD_IMAGE_UNIT_MM ? v / pitch : v * pitch;
    return 0;
}

/* ---- Files ------------------------------------------------------------------- */

/* ---- The photo's frame ------------------------------------------------------ */

/* The flags of the photo's frame that every subcommand takes: --size and
 * --pitch, and (solve, plane) --focal. Their ids are above the
 * subcommands' own. */
enum { F_FOCAL = 100, F_SIZE, F_PITCH };
#define FRAME_FLAGS { "size", 0, 1, F_SIZE }, { "pitch", 0, 1, F_PITCH }
#define FOCAL_FLAG { "focal", 0, 1, F_FOCAL }

typedef struct frame_args {
    double focal;                    /* --focal, 0: not given */
    fxd_calib_image_unit focal_unit;
    uint32_t w, h;                   /* --size, 0: not given */
    double pitch;                    /* --pitch, mm per pixel, 0: not given */
} frame_args;

static int frame_flag(void *ctx, int id, const char *v)
{
    frame_args *fr = ctx;
    switch (id) {
    case F_FOCAL: return parse_length("--focal", v, &fr->focal, &fr->focal_unit);
    case F_SIZE: return tool_parse_size("--size", v, &fr->w, &fr->h);
    case F_PITCH: return parse_plain("--pitch", v, 1e-6, 10, &fr->pitch);
    default: return -1;
    }
}

static int read_text(const char *path, size_t max, char **out, size_t *len)
{
    uint8_t *buf = NULL;
    int st = fxd_file_read(path, max, &buf, len);
    if (st == FXD_E_IO)
        return tool_fail(TOOL_EXIT_INPUT, "%s: cannot read: %s", path, strerror(errno));
    if (st == FXD_E_SIZE)
        return tool_fail(TOOL_EXIT_INPUT, "%s: larger than %zu bytes", path, max);
    if (st != FXD_OK)
        return tool_fail(tool_exit_for_input(st), "%s: cannot read: %s (status %d)", path,
                         fxd_status_str(st), st);
    *out = (char *)buf;
    return TOOL_EXIT_OK;
}

static int load_csv(const char *path, fxd_calib_csv *csv, fxd_calib_csv_kind want)
{
    static const char *const kinds[] = { "control points (id,X,Y,Z,x,z[,role])",
                                         "segments (id,kind,length,x1,z1,x2,z2)",
                                         "matched points (id,x1,z1,x2,z2)" };
    char *text = NULL;
    size_t len = 0;
    fxd_text_error e;
    int rc = read_text(path, FXD_CALIB_CSV_MAX_LEN, &text, &len), st;
    if (rc != TOOL_EXIT_OK)
        return rc;
    st = fxd_calib_csv_parse(text, len, csv, &e);
    free(text);
    if (st != FXD_OK) {
        if (e.line)
            return tool_fail(tool_exit_for_input(st), "%s: line %u: %s", path, e.line, e.message);
        return tool_fail(tool_exit_for_input(st), "%s: %s", path, e.message);
    }
    if (csv->kind != want) {
        fxd_calib_csv_free(csv);
        return tool_fail(TOOL_EXIT_INPUT, "%s: a table of %s, not of %s", path, kinds[csv->kind],
                         kinds[want]);
    }
    return TOOL_EXIT_OK;
}

/* Photo coordinates of a CSV in its own unit, from the nominal centre. */
static int photo_xz(const fxd_calib_units *u, uint32_t w, uint32_t h, double x, double z,
                    double *xp, double *zp)
{
    if (u->origin == FXD_ORIGIN_CORNER) {
        if (w == 0)
            return -1;
        *xp = x - ((double)w - 1) / 2;
        *zp = z - ((double)h - 1) / 2;
    } else {
        *xp = x;
        *zp = z;
    }
    return 0;
}

/* ---- solve ------------------------------------------------------------------- */

typedef struct photo {
    const char *path;
    fxd_calib_csv csv;
    double f;                 /* in the CSV's image unit */
    double pitch;             /* mm per pixel, 0 unknown */
    double obj_scale;         /* object coordinates times this are photo 1's unit */
    size_t nctl, nchk;
    fxd_calib_point *ctl, *chk;
    const fxd_calib_row **ctl_row, **chk_row;
    fxd_calib_result res[NMETHODS];
    int solved[NMETHODS];
    double *resid[NMETHODS];
} photo;

static void photo_free(photo *p)
{
    int m;
    fxd_calib_csv_free(&p->csv);
    free(p->ctl);
    free(p->chk);
    free(p->ctl_row);
    free(p->chk_row);
    for (m = 0; m < NMETHODS; m++)
        free(p->resid[m]);
}

static const char *method_label(int m)
{
    static const char *const l[] = { "FDLT", "FDDLT", "FDDLT-photo" };
    return l[m];
}

static int id_listed(const char *id, char **ids, unsigned n)
{
    unsigned i;
    for (i = 0; i < n; i++)
        if (strcmp(ids[i], id) == 0)
            return 1;
    return 0;
}

static const fxd_calib_row *find_row(const photo *p, const char *id)
{
    size_t i;
    for (i = 0; i < p->nchk; i++)
        if (strcmp(p->chk_row[i]->id, id) == 0)
            return p->chk_row[i];
    return NULL;
}

static void print_params(const photo *p, int m)
{
    const fxd_calib_result *r = &p->res[m];
    const char *u = fxd_calib_image_unit_name(p->csv.units.image);
    const char *ou = fxd_calib_object_unit_name(p->csv.units.object);
    fxd_calib_camera cam;
    int i;
    printf("  %-11s rms %.6g %s (x %.6g, z %.6g), sigma0 %.6g %s, largest %.6g %s; %u %s\n",
           method_label(m), r->rms, u, r->rms_x, r->rms_z, r->sigma0, u, r->max_resid, u,
           r->iterations, m == 0 ? "rounds" : "iterations");
    printf("              l1..l11:");
    for (i = 0; i < 11; i++)
        printf(" %.10g", r->c.l[i]);
    printf("\n");
    if (m != 0)
        printf("              k1 k2 k3 p1 p2 (%s plane, %s): %.10g %.10g %.10g %.10g %.10g\n",
               m == 1 ? "tangent" : "photo", u, r->c.dist[0], r->c.dist[1], r->c.dist[2],
               r->c.dist[3], r->c.dist[4]);
    if (fxd_calib_camera_from(&r->c, &cam) == FXD_OK) {
        printf("              principal point x0 %.6g z0 %.6g %s; principal distance %.8g x, "
               "%.8g z %s; skew %.3g\n",
               cam.x0, cam.z0, u, cam.cx, cam.cz, u, cam.skew);
        printf("              projection centre %.6g %.6g %.6g %s; axis %.6f %.6f %.6f; "
               "field %.2f deg\n",
               cam.C[0], cam.C[1], cam.C[2], ou, cam.R[6], cam.R[7], cam.R[8],
               r->field_max * 180 / M_PI);
    }
}

typedef struct solve_args {
    const char *paths[2];
    unsigned nphotos;
    frame_args fr;            /* --focal, --size, --pitch */
    char *check_buf;
    char *check_ids[MAX_CHECK_IDS];
    unsigned ncheck;
    int method;
    const char *coeffs_out[2], *lens_out[2];
    unsigned ncoeffs, nlens;
    double lens_fov;          /* degrees, 0 default */
    int quiet;
} solve_args;

/* Reads, converts and splits one photo's points. */
static int photo_load(photo *p, const char *path, const solve_args *a, char **chkset,
                      unsigned nchk)
{
    size_t i;
    int rc;
    memset(p, 0, sizeof *p);
    p->path = path;
    if ((rc = load_csv(path, &p->csv, FXD_CSV_POINTS)) != TOOL_EXIT_OK)
        return rc;
    p->pitch = a->fr.pitch > 0 ? a->fr.pitch : p->csv.units.pitch;
    if ((rc = convert_length("--focal", a->fr.focal, a->fr.focal_unit, p->csv.units.image, p->pitch,
                             &p->f)) != 0)
        return rc;
    if (p->csv.units.origin == FXD_ORIGIN_CORNER && a->fr.w == 0)
        return tool_usage("%s: origin=corner (pixel positions) needs --size WxH", path);
    p->ctl = malloc(p->csv.n * sizeof *p->ctl);
    p->chk = malloc(p->csv.n * sizeof *p->chk);
    p->ctl_row = malloc(p->csv.n * sizeof *p->ctl_row);
    p->chk_row = malloc(p->csv.n * sizeof *p->chk_row);
    if (!p->ctl || !p->chk || !p->ctl_row || !p->chk_row)
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
    for (i = 0; i < p->csv.n; i++) {
        const fxd_calib_row *r = &p->csv.rows[i];
        fxd_calib_point pt;
        int check = r->tag == FXD_ROLE_CHECK || id_listed(r->id, chkset, nchk);
        pt.X = r->v[0];
        pt.Y = r->v[1];
        pt.Z = r->v[2];
        photo_xz(&p->csv.units, a->fr.w, a->fr.h, r->v[3], r->v[4], &pt.x, &pt.z);
        if (check) {
            p->chk_row[p->nchk] = r;
            p->chk[p->nchk++] = pt;
        } else {
            p->ctl_row[p->nctl] = r;
            p->ctl[p->nctl++] = pt;
        }
    }
    return TOOL_EXIT_OK;
}

/* Solves method m of photo p; on a degenerate input reports it with the
 * line. `soft`: a method the user did not ask for, skipped with a note. */
static int photo_solve(photo *p, int m, int soft)
{
    fxd_calib_error e;
    int st;
    p->resid[m] = malloc((p->nctl ? p->nctl : 1) * 2 * sizeof(double));
    if (!p->resid[m])
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
    st = fxd_calib_solve(p->ctl, p->nctl, p->f, (fxd_calib_method)m, NULL, &p->res[m],
                         p->resid[m], &e);
    if (st == FXD_E_NOMEM)
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
    if (st != FXD_OK) {
        char msg[512];
        if (e.index >= 0 && (size_t)e.index < p->nctl)
            snprintf(msg, sizeof msg, "%s: line %u: point %s: %s: %s", p->path,
                     p->ctl_row[e.index]->line, p->ctl_row[e.index]->id, method_label(m), e.message);
        else
            snprintf(msg, sizeof msg, "%s: %s with %zu control points: %s", p->path, method_label(m),
                     p->nctl, e.message);
        if (soft) {
            fprintf(stderr, "fxd-calib: note: %s skipped: %s\n", method_label(m), msg);
            return TOOL_EXIT_OK;
        }
        return tool_fail(TOOL_EXIT_INPUT, "%s", msg);
    }
    p->solved[m] = 1;
    return TOOL_EXIT_OK;
}

static void print_residuals(const photo *p, const int *mlist, int nm)
{
    const char *u = fxd_calib_image_unit_name(p->csv.units.image);
    size_t i;
    int k;
    printf("  residuals, measured - computed (%s)\n  %-10s %-7s", u, "id", "role");
    for (k = 0; k < nm; k++)
        if (p->solved[mlist[k]])
            printf(" %11s-vx %11s-vz", method_label(mlist[k]), method_label(mlist[k]));
    printf("\n");
    for (i = 0; i < p->nctl; i++) {
        printf("  %-10s %-7s", p->ctl_row[i]->id, "control");
        for (k = 0; k < nm; k++)
            if (p->solved[mlist[k]])
                printf(" %14.6g %14.6g", p->resid[mlist[k]][2 * i], p->resid[mlist[k]][2 * i + 1]);
        printf("\n");
    }
    for (i = 0; i < p->nchk; i++) {
        printf("  %-10s %-7s", p->chk_row[i]->id, "check");
        for (k = 0; k < nm; k++) {
            double x, z;
            if (!p->solved[mlist[k]])
                continue;
            if (fxd_calib_project(&p->res[mlist[k]].c, p->chk[i].X, p->chk[i].Y, p->chk[i].Z, &x,
                                  &z) == FXD_OK)
                printf(" %14.6g %14.6g", p->chk[i].x - x, p->chk[i].z - z);
            else
                printf(" %14s %14s", "no image", "");
        }
        printf("\n");
    }
}

/* RMS image-space residual of the check points (-1 when one has no image). */
static double check_rms(const photo *p, int m)
{
    double s = 0, x, z;
    size_t i;
    for (i = 0; i < p->nchk; i++) {
        if (fxd_calib_project(&p->res[m].c, p->chk[i].X, p->chk[i].Y, p->chk[i].Z, &x, &z) !=
            FXD_OK)
            return -1;
        s += (p->chk[i].x - x) * (p->chk[i].x - x) + (p->chk[i].z - z) * (p->chk[i].z - z);
    }
    return sqrt(s / (double)p->nchk);
}

static int write_coeffs(const photo *p, int m, const solve_args *a, const char *path)
{
    fxd_calib_coeffs_file cf;
    char *text = NULL;
    size_t len = 0;
    int st, rc;
    memset(&cf, 0, sizeof cf);
    cf.c = p->res[m].c;
    cf.image = p->csv.units.image;
    cf.object = p->csv.units.object;
    cf.pitch = p->pitch;
    cf.width = a->fr.w;
    cf.height = a->fr.h;
    cf.points = (unsigned)p->nctl;
    cf.rms = p->res[m].rms;
    st = fxd_calib_coeffs_write(&cf, &text, &len);
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "cannot format the coefficients: %s (status %d)", fxd_status_str(st), st);
    rc = tool_write_file(path, text, len);
    free(text);
    if (rc == TOOL_EXIT_OK)
        fprintf(stderr, "fxd-calib: wrote %s (%s coefficients of %s)\n", path, method_label(m),
                p->path);
    return rc;
}

static int write_lens(const photo *p, int m, const solve_args *a, const char *path)
{
    fxd_calib_lens_opts o;
    fxd_calib_lens_fit fit;
    fxd_calib_error e;
    fxd_lens lens;
    fxd_lens_provenance prov;
    char *text = NULL;
    size_t len = 0;
    double fov_deg;
    int st, rc;
    if (p->csv.units.image == FXD_IMAGE_UNIT_MM && !(p->pitch > 0))
        return tool_usage("--lens-out: %s has photo coordinates in mm: give the pixel pitch "
                          "(pitch= in its units line, or --pitch)", p->path);
    fov_deg = a->lens_fov > 0 ? a->lens_fov
                              : fmin(179.0, 2 * ceil(p->res[m].field_max * 180 / M_PI + 1));
    o.pitch = p->csv.units.image == FXD_IMAGE_UNIT_MM ? p->pitch : 1.0;
    o.width = a->fr.w;
    o.height = a->fr.h;
    o.cx = ((double)a->fr.w - 1) / 2;
    o.cy = ((double)a->fr.h - 1) / 2;
    o.fov = fov_deg * M_PI / 180;
    st = fxd_calib_to_lens(&p->res[m].c, &o, &lens, &fit, &e);
    if (st == FXD_E_NOMEM)
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INPUT, "%s: no lens for the %s calibration over %.4g deg: %s",
                         p->path, method_label(m), fov_deg, e.message);
    prov.source = FXD_LENS_CALIBRATED;
    snprintf(prov.text, sizeof prov.text,
             "fxd-calib %s n=%zu rms=%.3g%s fov=%.4gdeg fit=%.3gpx", method_label(m), p->nctl,
             p->res[m].rms, fxd_calib_image_unit_name(p->csv.units.image), fov_deg, fit.max_px);
    st = fxd_lensfile_write(&lens, &prov, &text, &len);
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "cannot format the lens file: %s (status %d)",
                         fxd_status_str(st), st);
    rc = tool_write_file(path, text, len);
    free(text);
    if (rc != TOOL_EXIT_OK)
        return rc;
    if (lens.dist.model == FXD_DIST_LI_LI_TANGENT)
        fprintf(stderr,
                "fxd-calib: wrote %s: orthographic, f %.6g px, centre %.3f,%.3f, li-li-tangent "
                "%.4g %.4g %.4g %.4g %.4g, principal point %.4g,%.4g, principal distances %.6g "
                "%.6g, skew %.3g (/ f), fov %.4g deg; deviates from the %s calibration by %.3g px "
                "at most (rms %.3g px)\n",
                path, lens.f, lens.cx, lens.cy, lens.dist.c[0], lens.dist.c[1], lens.dist.c[2],
                lens.dist.c[3], lens.dist.c[4], lens.dist.n >= 7 ? lens.dist.c[5] : 0.0,
                lens.dist.n >= 7 ? lens.dist.c[6] : 0.0, lens.dist.n >= 10 ? lens.dist.c[7] : 1.0,
                lens.dist.n >= 10 ? lens.dist.c[8] : 1.0, lens.dist.c[9], fov_deg,
                method_label(m), fit.max_px, fit.rms_px);
    else
        fprintf(stderr,
                "fxd-calib: wrote %s: orthographic, fx %.6g fy %.6g px, skew %.3g, centre %.3f,%.3f, "
                "li-li %.4g %.4g %.4g %.4g %.4g, fov %.4g deg, frame turned %.3g,%.3g deg from the "
                "DLT camera; deviates from the %s calibration by %.3g px at most (rms %.3g px)\n",
                path, lens.f, lens.fy > 0 ? lens.fy : lens.f, lens.skew, lens.cx, lens.cy,
                lens.dist.c[0], lens.dist.c[1], lens.dist.c[2], lens.dist.c[3], lens.dist.c[4],
                fov_deg, fit.turn_x * 180 / M_PI, fit.turn_y * 180 / M_PI, method_label(m),
                fit.max_px, fit.rms_px);
    return TOOL_EXIT_OK;
}

/* 3D check errors of method m: RMS over the check points of both photos. */
static int check_3d(photo *ph, int m, double mxyz[3], double est[3], unsigned *count)
{
    double s[3] = { 0, 0, 0 }, es[3] = { 0, 0, 0 };
    unsigned n = 0, k;
    size_t i;
    for (i = 0; i < ph[0].nchk; i++) {
        const fxd_calib_row *r2 = find_row(&ph[1], ph[0].chk_row[i]->id);
        const fxd_calib_coeffs *cs[2];
        double xz[4], X2[3];
        fxd_calib_xyz o;
        fxd_calib_error e;
        size_t j;
        if (!r2)
            continue;
        for (j = 0; j < ph[1].nchk; j++)
            if (ph[1].chk_row[j] == r2)
                break;
        cs[0] = &ph[0].res[m].c;
        cs[1] = &ph[1].res[m].c;
        xz[0] = ph[0].chk[i].x;
        xz[1] = ph[0].chk[i].z;
        xz[2] = ph[1].chk[j].x;
        xz[3] = ph[1].chk[j].z;
        if (fxd_calib_intersect(cs, 2, xz, 0, &o, &e) != FXD_OK)
            return tool_fail(TOOL_EXIT_INPUT, "check point %s (%s line %u): %s: %s",
                             ph[0].chk_row[i]->id, ph[0].path, ph[0].chk_row[i]->line,
                             method_label(m), e.message);
        X2[0] = ph[0].chk[i].X;
        X2[1] = ph[0].chk[i].Y;
        X2[2] = ph[0].chk[i].Z;
        for (k = 0; k < 3; k++) {
            s[k] += (o.X[k] - X2[k]) * (o.X[k] - X2[k]);
            es[k] += o.m[k] * o.m[k];
        }
        n++;
    }
    *count = n;
    for (k = 0; k < 3 && n; k++) {
        mxyz[k] = sqrt(s[k] / n);
        est[k] = sqrt(es[k] / n);
    }
    return TOOL_EXIT_OK;
}

enum { S_CHECK = 1, S_METHOD, S_COEFFS, S_LENS, S_FOV, S_QUIET };

static const tool_flag solve_flags[] = {
    FOCAL_FLAG, { "check", 0, 1, S_CHECK }, { "method", 0, 1, S_METHOD },
    { "coeffs-out", 0, 1, S_COEFFS }, { "lens-out", 0, 1, S_LENS }, FRAME_FLAGS,
    { "lens-fov", 0, 1, S_FOV }, { "quiet", 'q', 0, S_QUIET }, TOOL_HELP_FLAG,
    { NULL, 0, 0, 0 }
};

static const char *const solve_methods[] = { "fdlt", "fddlt", "fddlt-photo", NULL };

/* solve's own flags. */
static int solve_flag(void *ctx, int id, const char *v)
{
    solve_args *a = ctx;
    char *t;
    switch (id) {
    case S_CHECK:
        free(a->check_buf);
        a->check_buf = strdup(v);
        if (!a->check_buf)
            return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
        a->ncheck = 0;
        for (t = strtok(a->check_buf, ","); t; t = strtok(NULL, ",")) {
            if (a->ncheck == MAX_CHECK_IDS)
                return tool_usage("--check: more than %d ids", MAX_CHECK_IDS);
            a->check_ids[a->ncheck++] = t;
        }
        if (a->ncheck == 0)
            return tool_usage("--check: no ids in '%s'", v);
        return 0;
    case S_METHOD: return tool_parse_index("--method", v, solve_methods, &a->method);
    case S_COEFFS:
        if (a->ncoeffs == 2)
            return tool_usage("--coeffs-out: at most one a photo (two)");
        a->coeffs_out[a->ncoeffs++] = v;
        return 0;
    case S_LENS:
        if (a->nlens == 2)
            return tool_usage("--lens-out: at most one a photo (two)");
        a->lens_out[a->nlens++] = v;
        return 0;
    case S_FOV: return parse_plain("--lens-fov", v, 1, 179, &a->lens_fov);
    case S_QUIET: a->quiet = 1; return 0;
    default: return -1;
    }
}

static int cmd_solve(int argc, char **argv, int first)
{
    solve_args a;
    tool_paths_arg photos = { a.paths, &a.nphotos, 2,
                              "at most two photos (CSV files), not '%s' as well" };
    tool_cmd cmd = { "fxd-calib", "fxd-calib solve", solve_flags, print_help, help_solve, NULL,
                     NULL,
                     { { solve_flag, &a }, { frame_flag, &a.fr }, { tool_paths_group, &photos } } };
    photo ph[2];
    int rc = TOOL_EXIT_OK, k, mlist[NMETHODS], nm = 0;
    unsigned i;
    memset(&a, 0, sizeof a);
    memset(ph, 0, sizeof ph);
    a.method = FXD_CALIB_FDDLT;
    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;
    if (a.nphotos == 0)
        return tool_usage("no photo: give the control points' CSV file");
    if (!(a.fr.focal > 0))
        return tool_usage("--focal is required (e.g. --focal 7.5mm)");
    if (a.ncoeffs > a.nphotos || a.nlens > a.nphotos)
        return tool_usage("more --coeffs-out or --lens-out files than photos");
    if (a.nlens > 0 && a.fr.w == 0)
        return tool_usage("--lens-out needs --size WxH (the frame in pixels)");

    for (i = 0; i < a.nphotos; i++)
        if ((rc = photo_load(&ph[i], a.paths[i], &a, a.check_ids, a.ncheck)) != TOOL_EXIT_OK)
            goto done;
    /* a check point in one photo is a check point in both */
    if (a.nphotos == 2) {
        for (k = 0; k < 2 && rc == TOOL_EXIT_OK; k++) {
            photo *p = &ph[k], *o = &ph[1 - k];
            size_t j = 0;
            while (j < p->nctl) {
                if (find_row(o, p->ctl_row[j]->id)) {
                    p->chk_row[p->nchk] = p->ctl_row[j];
                    p->chk[p->nchk++] = p->ctl[j];
                    memmove(p->ctl_row + j, p->ctl_row + j + 1, (p->nctl - j - 1) * sizeof *p->ctl_row);
                    memmove(p->ctl + j, p->ctl + j + 1, (p->nctl - j - 1) * sizeof *p->ctl);
                    p->nctl--;
                } else {
                    j++;
                }
            }
        }
        if (ph[0].csv.units.object != ph[1].csv.units.object)
            fprintf(stderr, "fxd-calib: note: the photos' object units differ (%s, %s): photo 2's "
                    "object coordinates are converted to %s for the check points\n",
                    fxd_calib_object_unit_name(ph[0].csv.units.object),
                    fxd_calib_object_unit_name(ph[1].csv.units.object),
                    fxd_calib_object_unit_name(ph[0].csv.units.object));
    }
    for (i = 0; i < a.ncheck; i++) {
        int found = 0;
        for (k = 0; k < (int)a.nphotos; k++)
            if (find_row(&ph[k], a.check_ids[i]))
                found = 1;
        if (!found) {
            rc = tool_usage("--check: no point '%s' in %s", a.check_ids[i],
                            a.nphotos == 2 ? "either photo" : a.paths[0]);
            goto done;
        }
    }

    mlist[nm++] = FXD_CALIB_FDLT;
    mlist[nm++] = FXD_CALIB_FDDLT;
    if (a.method == FXD_CALIB_FDDLT_PHOTO)
        mlist[nm++] = FXD_CALIB_FDDLT_PHOTO;
    for (i = 0; i < a.nphotos; i++) {
        photo *p = &ph[i];
        for (k = 0; k < nm; k++)
            if ((rc = photo_solve(p, mlist[k], mlist[k] != a.method)) != TOOL_EXIT_OK)
                goto done;
        printf("photo %u: %s: %zu control points, %zu check points; f %.8g %s, object unit %s\n",
               i + 1, p->path, p->nctl, p->nchk, p->f, fxd_calib_image_unit_name(p->csv.units.image),
               fxd_calib_object_unit_name(p->csv.units.object));
        for (k = 0; k < nm; k++)
            if (p->solved[mlist[k]])
                print_params(p, mlist[k]);
        if (!a.quiet)
            print_residuals(p, mlist, nm);
        if (p->nchk > 0) {
            printf("  check points in photo %u (image space, %s):", i + 1,
                   fxd_calib_image_unit_name(p->csv.units.image));
            for (k = 0; k < nm; k++) {
                double c;
                if (!p->solved[mlist[k]])
                    continue;
                c = check_rms(p, mlist[k]);
                if (c < 0)
                    printf(" %s: a point has no image;", method_label(mlist[k]));
                else
                    printf(" %s rms %.6g;", method_label(mlist[k]), c);
            }
            printf("\n");
        }
        printf("\n");
    }
    if (a.nphotos == 2) {
        double scale = fxd_calib_object_unit_metres(ph[1].csv.units.object) /
                       fxd_calib_object_unit_metres(ph[0].csv.units.object);
        fxd_calib_camera c1, c2;
        double base = -1;
        size_t j;
        const char *ou = fxd_calib_object_unit_name(ph[0].csv.units.object);
        for (j = 0; j < ph[1].nchk; j++) {
            ph[1].chk[j].X *= scale;
            ph[1].chk[j].Y *= scale;
            ph[1].chk[j].Z *= scale;
        }
        if (fxd_calib_camera_from(&ph[0].res[a.method].c, &c1) == FXD_OK &&
            fxd_calib_camera_from(&ph[1].res[a.method].c, &c2) == FXD_OK)
            base = sqrt((c1.C[0] - c2.C[0] * scale) * (c1.C[0] - c2.C[0] * scale) +
                        (c1.C[1] - c2.C[1] * scale) * (c1.C[1] - c2.C[1] * scale) +
                        (c1.C[2] - c2.C[2] * scale) * (c1.C[2] - c2.C[2] * scale));
        printf("base (%s projection centres): %.6g %s\n", method_label(a.method), base, ou);
        if (ph[0].nchk > 0) {
            unsigned cnt = 0;
            printf("check points intersected from photos 1 and 2 (%s); measured errors, and the "
                   "RMS of the estimated ones:\n", ou);
            printf("  %-11s %10s %10s %10s %10s   %10s %10s %10s\n", "method", "m_X", "m_Y", "m_Z",
                   "m_t", "est m_X", "est m_Y", "est m_Z");
            for (k = 0; k < nm; k++) {
                double mx[3] = { 0, 0, 0 }, es[3] = { 0, 0, 0 };
                if (!ph[0].solved[mlist[k]] || !ph[1].solved[mlist[k]])
                    continue;
                if ((rc = check_3d(ph, mlist[k], mx, es, &cnt)) != TOOL_EXIT_OK)
                    goto done;
                printf("  %-11s %10.4f %10.4f %10.4f %10.4f   %10.4f %10.4f %10.4f\n",
                       method_label(mlist[k]), mx[0], mx[1], mx[2], (mx[0] + mx[1] + mx[2]) / 3,
                       es[0], es[1], es[2]);
            }
            printf("  (%u check points in both photos)\n", cnt);
        }
    }
    for (i = 0; i < a.ncoeffs && rc == TOOL_EXIT_OK; i++)
        rc = write_coeffs(&ph[i], a.method, &a, a.coeffs_out[i]);
    for (i = 0; i < a.nlens && rc == TOOL_EXIT_OK; i++)
        rc = write_lens(&ph[i], a.method, &a, a.lens_out[i]);
done:
    for (i = 0; i < 2; i++)
        photo_free(&ph[i]);
    free(a.check_buf);
    return rc;
}

/* ---- intersect ----------------------------------------------------------------- */

static int load_coeffs(const char *path, fxd_calib_coeffs_file *cf)
{
    char *text = NULL;
    size_t len = 0;
    fxd_text_error e;
    int rc = read_text(path, FXD_CALIB_COEFFS_MAX_LEN, &text, &len), st;
    if (rc != TOOL_EXIT_OK)
        return rc;
    st = fxd_calib_coeffs_parse(text, len, cf, &e);
    free(text);
    if (st != FXD_OK)
        return tool_fail(tool_exit_for_input(st), "%s: line %u: %s", path, e.line, e.message);
    return TOOL_EXIT_OK;
}

enum { I_SIGMA = 1 };

static const tool_flag intersect_flags[] = {
    TOOL_OUTPUT_FLAG, { "sigma", 0, 1, I_SIGMA }, FRAME_FLAGS, TOOL_HELP_FLAG,
    { NULL, 0, 0, 0 }
};

typedef struct intersect_args {
    const char *pos[3], *out;        /* the two coefficient files, the matches; -o */
    unsigned npos;
    double sigma;
    fxd_calib_image_unit sigma_unit;
    frame_args fr;                   /* --size, --pitch */
} intersect_args;

static int intersect_flag(void *ctx, int id, const char *v)
{
    intersect_args *ia = ctx;
    if (id != I_SIGMA)
        return -1;
    return parse_length("--sigma", v, &ia->sigma, &ia->sigma_unit);
}

static int cmd_intersect(int argc, char **argv, int first)
{
    intersect_args ia;
    tool_paths_arg pos = { ia.pos, &ia.npos, 3, "too many arguments: '%s'" };
    tool_cmd cmd = { "fxd-calib", "fxd-calib intersect", intersect_flags, print_help,
                     help_intersect, &ia.out, NULL,
                     { { intersect_flag, &ia }, { frame_flag, &ia.fr },
                       { tool_paths_group, &pos } } };
    unsigned k;
    double conv[2][3]; /* per photo: scale, centre x, centre z */
    fxd_calib_coeffs_file cf[2];
    fxd_calib_csv csv;
    tbuf tb;
    int rc;
    size_t i;
    memset(&ia, 0, sizeof ia);
    ia.out = "-";
    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;
    if (ia.npos != 3)
        return tool_usage("give two coefficient files and the matched points' CSV");
    for (k = 0; k < 2; k++)
        if ((rc = load_coeffs(ia.pos[k], &cf[k])) != TOOL_EXIT_OK)
            return rc;
    if (cf[0].object != cf[1].object)
        return tool_fail(TOOL_EXIT_MISMATCH, "%s is in %s and %s in %s: calibrate both photos "
                         "with one object unit", ia.pos[0],
                         fxd_calib_object_unit_name(cf[0].object), ia.pos[1],
                         fxd_calib_object_unit_name(cf[1].object));
    if ((rc = load_csv(ia.pos[2], &csv, FXD_CSV_MATCHES)) != TOOL_EXIT_OK)
        return rc;
    /* x_coeffs = scale * (x_csv - centre) */
    for (k = 0; k < 2; k++) {
        double p = ia.fr.pitch > 0 ? ia.fr.pitch
                   : csv.units.pitch > 0 ? csv.units.pitch : cf[k].pitch;
        uint32_t fw = ia.fr.w ? ia.fr.w : cf[k].width, fh = ia.fr.w ? ia.fr.h : cf[k].height;
        conv[k][1] = conv[k][2] = 0;
        if (csv.units.origin == FXD_ORIGIN_CORNER) {
            if (fw == 0) {
                fxd_calib_csv_free(&csv);
                return tool_usage("%s: origin=corner needs the frame size (--size, or image_size "
                                  "in %s)", ia.pos[2], ia.pos[k]);
            }
            conv[k][1] = ((double)fw - 1) / 2;
            conv[k][2] = ((double)fh - 1) / 2;
        }
        if (csv.units.image == cf[k].image) {
            conv[k][0] = 1;
        } else if (!(p > 0)) {
            fxd_calib_csv_free(&csv);
            return tool_usage("%s is in %s and %s in %s: give the pixel pitch (--pitch)", ia.pos[2],
                              fxd_calib_image_unit_name(csv.units.image), ia.pos[k],
                              fxd_calib_image_unit_name(cf[k].image));
        } else {
            conv[k][0] = csv.units.image == FXD_IMAGE_UNIT_PX ? p : 1 / p;
        }
    }
    if (ia.sigma > 0 &&
        (rc = convert_length("--sigma", ia.sigma, ia.sigma_unit, cf[0].image,
                             ia.fr.pitch > 0 ? ia.fr.pitch : cf[0].pitch, &ia.sigma)) != 0) {
        fxd_calib_csv_free(&csv);
        return rc;
    }
    memset(&tb, 0, sizeof tb);
    tbuf_printf(&tb, "# fxd-calib intersect: %s, %s (docs/calib.md); s0 in %s\n", ia.pos[0],
                ia.pos[1], fxd_calib_image_unit_name(cf[0].image));
    tbuf_printf(&tb, "# units: object=%s\nid,X,Y,Z,m_X,m_Y,m_Z,s0\n",
                fxd_calib_object_unit_name(cf[0].object));
    for (i = 0; i < csv.n; i++) {
        const fxd_calib_row *r = &csv.rows[i];
        const fxd_calib_coeffs *cs[2] = { &cf[0].c, &cf[1].c };
        double xz[4];
        fxd_calib_xyz o;
        fxd_calib_error e;
        int st;
        for (k = 0; k < 2; k++) {
            xz[2 * k] = conv[k][0] * (r->v[2 * k] - conv[k][1]);
            xz[2 * k + 1] = conv[k][0] * (r->v[2 * k + 1] - conv[k][2]);
        }
        st = fxd_calib_intersect(cs, 2, xz, ia.sigma, &o, &e);
        if (st != FXD_OK) {
            rc = tool_fail(TOOL_EXIT_INPUT, "%s: line %u: point %s: %s", ia.pos[2], r->line, r->id,
                           e.message);
            tbuf_free(&tb);
            fxd_calib_csv_free(&csv);
            return rc;
        }
        tbuf_printf(&tb, "%s,%.10g,%.10g,%.10g,%.6g,%.6g,%.6g,%.6g\n", r->id, o.X[0], o.X[1],
                    o.X[2], o.m[0], o.m[1], o.m[2], o.sigma0);
    }
    if (tb.bad) {
        tbuf_free(&tb);
        fxd_calib_csv_free(&csv);
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
    }
    rc = tool_write_file(ia.out, tb.p, tb.len);
    if (rc == TOOL_EXIT_OK && strcmp(ia.out, "-") != 0)
        fprintf(stderr, "fxd-calib: wrote %s: %zu points\n", ia.out, csv.n);
    tbuf_free(&tb);
    fxd_calib_csv_free(&csv);
    return rc;
}

/* ---- plane ---------------------------------------------------------------------- */

enum { P_LENS = 1, P_SCALE, P_PIXEL, P_EXTENT, P_FRAC };

static const tool_flag plane_flags[] = {
    FOCAL_FLAG, FRAME_FLAGS, { "lens", 0, 1, P_LENS }, TOOL_OUTPUT_FLAG,
    { "scale", 0, 1, P_SCALE }, { "pixel", 0, 1, P_PIXEL }, { "extent", 0, 1, P_EXTENT },
    { "frac", 0, 1, P_FRAC }, TOOL_HELP_FLAG, { NULL, 0, 0, 0 }
};

typedef struct plane_args {
    const char *path, *lens_path, *out; /* the segments CSV, --lens, -o */
    double scale, pixel_mm, ext[4];
    unsigned long frac;
    int have_extent;
    frame_args fr;                      /* --focal, --size, --pitch */
} plane_args;

static int plane_flag(void *ctx, int id, const char *v)
{
    plane_args *pa = ctx;
    const char *p = v;
    int k;
    switch (id) {
    case P_LENS: pa->lens_path = v; return 0;
    case P_SCALE:
        if (strncmp(v, "1:", 2) == 0)
            p = v + 2;
        return parse_plain("--scale", p, 1e-3, 1e7, &pa->scale);
    case P_PIXEL: return parse_plain("--pixel", v, 1e-4, 100, &pa->pixel_mm);
    case P_EXTENT:
        for (k = 0; k < 4; k++) {
            const char *rest;
            if (num_prefix(p, &rest, &pa->ext[k]) != 0 || (k < 3 ? *rest != ',' : *rest != 0))
                return tool_usage("--extent: '%s' is not U0,V0,U1,V1", v);
            p = rest + 1;
        }
        if (!(pa->ext[2] > pa->ext[0]) || !(pa->ext[3] > pa->ext[1]))
            return tool_usage("--extent: U1 must exceed U0 and V1 exceed V0");
        pa->have_extent = 1;
        return 0;
    case P_FRAC: return tool_parse_uint("--frac", v, 5, 8, &pa->frac);
    default: return -1;
    }
}

static int cmd_plane(int argc, char **argv, int first)
{
    plane_args pa;
    unsigned npaths = 0;
    tool_paths_arg segs_csv = { &pa.path, &npaths, 1, "one segments CSV, not '%s' as well" };
    tool_cmd tc = { "fxd-calib", "fxd-calib plane", plane_flags, print_help, help_plane,
                    &pa.out, NULL,
                    { { plane_flag, &pa }, { frame_flag, &pa.fr },
                      { tool_paths_group, &segs_csv } } };
    double f, fpx;
    double ppx; /* image unit per pixel */
    uint32_t ow, oh;
    int rc, st;
    fxd_calib_csv csv;
    fxd_lens lens;
    fxd_plane_segment *segs = NULL;
    fxd_plane_result res;
    fxd_calib_error e;
    double *resid = NULL, step, mpu;
    size_t i;
    memset(&pa, 0, sizeof pa);
    pa.scale = 200;
    pa.pixel_mm = 0.1;
    pa.frac = 8;
    if (!tool_cmd_args(&tc, argc, argv, first, &rc))
        return rc;
    if (!pa.path)
        return tool_usage("no segments CSV");
    if (pa.fr.w == 0 && !pa.lens_path)
        return tool_usage("--size WxH (the photo's frame) is required");
    if (!pa.lens_path && !(pa.fr.focal > 0))
        return tool_usage("--focal is required (or --lens)");
    if ((rc = load_csv(pa.path, &csv, FXD_CSV_SEGMENTS)) != TOOL_EXIT_OK)
        return rc;
    if (pa.fr.pitch == 0)
        pa.fr.pitch = csv.units.pitch;
    /* the lens: from a file, or the sphere model (orthographic, nominal centre) */
    if (pa.lens_path) {
        char *text = NULL;
        size_t len = 0;
        fxd_text_error te;
        if ((rc = read_text(pa.lens_path, FXD_LENSFILE_MAX_LEN, &text, &len)) != TOOL_EXIT_OK)
            goto done_csv;
        st = fxd_lensfile_parse(text, len, &lens, NULL, &te);
        free(text);
        if (st != FXD_OK) {
            rc = tool_fail(tool_exit_for_input(st), "%s: line %u: %s", pa.lens_path, te.line,
                           te.message);
            goto done_csv;
        }
        if (pa.fr.w && (pa.fr.w != lens.width || pa.fr.h != lens.height)) {
            rc = tool_fail(TOOL_EXIT_MISMATCH, "--size %ux%u but %s is for %ux%u",
                           (unsigned)pa.fr.w, (unsigned)pa.fr.h, pa.lens_path,
                           (unsigned)lens.width, (unsigned)lens.height);
            goto done_csv;
        }
        pa.fr.w = lens.width;
        pa.fr.h = lens.height;
    }
    ppx = csv.units.image == FXD_IMAGE_UNIT_MM ? pa.fr.pitch : 1.0;
    if (csv.units.image == FXD_IMAGE_UNIT_MM && !(pa.fr.pitch > 0)) {
        rc = tool_usage("%s has photo coordinates in mm: give the pixel pitch (pitch= or --pitch)",
                        pa.path);
        goto done_csv;
    }
    if (!pa.lens_path) {
        if ((rc = convert_length("--focal", pa.fr.focal, pa.fr.focal_unit, csv.units.image,
                                 pa.fr.pitch, &f)) != 0)
            goto done_csv;
        fpx = f / ppx;
        st = fxd_lens_init(&lens, FXD_PROJ_ORTHOGRAPHIC, pa.fr.w, pa.fr.h,
                           ((double)pa.fr.w - 1) / 2, ((double)pa.fr.h - 1) / 2, fpx, M_PI);
        if (st != FXD_OK) {
            rc = tool_usage("--focal %g: no lens (%s)", pa.fr.focal, fxd_status_str(st));
            goto done_csv;
        }
    }
    segs = calloc(csv.n, sizeof *segs);
    resid = calloc(csv.n, sizeof *resid);
    if (!segs || !resid) {
        rc = tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
        goto done;
    }
    for (i = 0; i < csv.n; i++) {
        const fxd_calib_row *r = &csv.rows[i];
        int k;
        segs[i].kind = (fxd_plane_kind)r->tag;
        segs[i].length = r->v[0];
        for (k = 0; k < 2; k++) {
            double xp = 0, zp = 0, sx, sy, *ray = k ? segs[i].b : segs[i].a;
            photo_xz(&csv.units, pa.fr.w, pa.fr.h, r->v[1 + 2 * k], r->v[2 + 2 * k], &xp, &zp);
            sx = ((double)pa.fr.w - 1) / 2 + xp / ppx;
            sy = ((double)pa.fr.h - 1) / 2 + zp / ppx;
            if (!fxd_lens_unproject(&lens, sx, sy, ray)) {
                rc = tool_fail(TOOL_EXIT_INPUT, "%s: line %u: segment %s: end %d (pixel %.6g, %.6g) "
                               "has no ray in the lens (outside its field or the sphere)",
                               pa.path, r->line, r->id, k + 1, sx, sy);
                goto done;
            }
        }
    }
    st = fxd_plane_solve(segs, csv.n, &res, resid, &e);
    if (st == FXD_E_NOMEM) {
        rc = tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
        goto done;
    }
    if (st != FXD_OK) {
        if (e.index >= 0)
            rc = tool_fail(TOOL_EXIT_INPUT, "%s: line %u: segment %s: %s", pa.path,
                           csv.rows[e.index].line, csv.rows[e.index].id, e.message);
        else
            rc = tool_fail(TOOL_EXIT_INPUT, "%s: %s", pa.path, e.message);
        goto done;
    }
    {
        const char *ou = fxd_calib_object_unit_name(csv.units.object);
        printf("plane from %zu segments of %s: distance %.6g %s (+- %.3g), phi %.4f deg (+- %.3g), "
               "omega %.4f deg (+- %.3g); rms length residual %.4g %s, %u iterations\n",
               csv.n, pa.path, res.pose.d, ou, res.sigma[0], res.pose.phi * 180 / M_PI,
               res.sigma[1] * 180 / M_PI, res.pose.omega * 180 / M_PI, res.sigma[2] * 180 / M_PI,
               res.rms, ou, res.iterations);
        printf("  %-10s %-4s %12s %12s %12s %10s\n", "id", "kind", "known", "measured", "residual",
               "tilt(deg)");
        for (i = 0; i < csv.n; i++) {
            double ua, va, ub, vb, tilt = 0;
            fxd_plane_point(&res.pose, segs[i].a, &ua, &va);
            fxd_plane_point(&res.pose, segs[i].b, &ub, &vb);
            /* the direction's deviation from horizontal (h) or vertical (v) */
            if (segs[i].kind == FXD_SEG_H)
                tilt = atan2(vb - va, ub - ua);
            else if (segs[i].kind == FXD_SEG_V)
                tilt = atan2(-(ub - ua), vb - va);
            if (tilt > M_PI / 2)
                tilt -= M_PI;
            if (tilt < -M_PI / 2)
                tilt += M_PI;
            printf("  %-10s %-4s %12.6g %12.6g %12.4g %10.3f\n", csv.rows[i].id,
                   segs[i].kind == FXD_SEG_H ? "h" : segs[i].kind == FXD_SEG_V ? "v" : "any",
                   segs[i].length, segs[i].length + resid[i], resid[i],
                   segs[i].kind == FXD_SEG_ANY ? 0.0 : tilt * 180 / M_PI);
            if (!pa.have_extent) {
                double u0 = fmin(ua, ub), u1 = fmax(ua, ub), v0 = fmin(va, vb), v1 = fmax(va, vb);
                if (i == 0) {
                    pa.ext[0] = u0;
                    pa.ext[1] = v0;
                    pa.ext[2] = u1;
                    pa.ext[3] = v1;
                } else {
                    pa.ext[0] = fmin(pa.ext[0], u0);
                    pa.ext[1] = fmin(pa.ext[1], v0);
                    pa.ext[2] = fmax(pa.ext[2], u1);
                    pa.ext[3] = fmax(pa.ext[3], v1);
                }
            }
        }
    }
    if (!pa.out) {
        rc = TOOL_EXIT_OK;
        goto done;
    }
    if (!pa.have_extent) {
        double mu = 0.05 * (pa.ext[2] - pa.ext[0]), mv = 0.05 * (pa.ext[3] - pa.ext[1]);
        double m = fmax(mu, mv);
        pa.ext[0] -= m;
        pa.ext[2] += m;
        pa.ext[1] -= m;
        pa.ext[3] += m;
    }
    mpu = fxd_calib_object_unit_metres(csv.units.object);
    step = pa.scale * pa.pixel_mm * 1e-3 / mpu; /* object units per view pixel */
    {
        double fw = ceil((pa.ext[2] - pa.ext[0]) / step - 1e-9);
        double fh = ceil((pa.ext[3] - pa.ext[1]) / step - 1e-9);
        if (!(fw >= 1 && fh >= 1 && fw <= FXD_MAX_DIM && fh <= FXD_MAX_DIM)) {
            rc = tool_usage("the view would be %.0fx%.0f pixels (1..%u each): change --scale, "
                            "--pixel or --extent", fw, fh, (unsigned)FXD_MAX_DIM);
            goto done;
        }
        ow = (uint32_t)fw;
        oh = (uint32_t)fh;
    }
    {
        fxd_plane_view pv;
        fxd_mapgen_opts mo = fxd_mapgen_opts_default();
        char *cmd = tool_join_command(argc, argv), text[1024];
        uint8_t *buf = NULL;
        size_t len = 0, valid = 0, total = (size_t)ow * oh, yy, xx;
        fxd_map map;
        pv.lens = &lens;
        pv.pose = res.pose;
        pv.u0 = pa.ext[0];
        pv.v0 = pa.ext[3];
        pv.step = step;
        snprintf(text, sizeof text,
                 "tool: fxd-calib %s\ncommand: %s\nplane: distance %.6g %s, phi %.6g deg, omega %.6g "
                 "deg, from %zu segments (rms %.3g)\nview: plane U %.6g..%.6g V %.6g..%.6g %s, "
                 "scale 1:%g, pixel %g mm (%.6g %s per pixel)\n",
                 fxd_version(), cmd ? cmd : "?", res.pose.d,
                 fxd_calib_object_unit_name(csv.units.object), res.pose.phi * 180 / M_PI,
                 res.pose.omega * 180 / M_PI, csv.n, res.rms, pa.ext[0], pa.ext[0] + ow * step,
                 pa.ext[3] - oh * step, pa.ext[3], fxd_calib_object_unit_name(csv.units.object),
                 pa.scale, pa.pixel_mm, step, fxd_calib_object_unit_name(csv.units.object));
        free(cmd);
        mo.frac_bits = (unsigned)pa.frac;
        mo.text = text;
        st = fxd_mapgen_build(ow, oh, pa.fr.w, pa.fr.h, fxd_plane_view_coord, &pv, &mo, &buf, &len);
        if (st != FXD_OK) {
            rc = tool_fail(TOOL_EXIT_INTERNAL, "cannot build the map: %s (status %d)", fxd_status_str(st), st);
            goto done;
        }
        st = fxd_map_open(&map, buf, len);
        if (st != FXD_OK) {
            free(buf);
            rc = tool_fail(TOOL_EXIT_INTERNAL, "the map does not validate: %s (status %d)",
                           fxd_status_str(st), st);
            goto done;
        }
        /* valid entries: not the all-ones marker */
        for (yy = 0; yy < oh; yy++) {
            const uint8_t *row = map.full.entries + yy * map.full.row_bytes;
            for (xx = 0; xx < ow; xx++) {
                const uint8_t *en = row + xx * map.full.entry_size;
                size_t b, ones = 1;
                for (b = 0; b < map.full.entry_size; b++)
                    ones &= en[b] == 0xFF;
                valid += !ones;
            }
        }
        rc = tool_write_file(pa.out, buf, len);
        free(buf);
        if (rc == TOOL_EXIT_OK)
            fprintf(stderr,
                    "fxd-calib: wrote %s: %ux%u view of the plane at 1:%g (%.6g %s per pixel), "
                    "U %.6g..%.6g, V %.6g..%.6g; %.1f%% of output pixels valid\n",
                    pa.out, (unsigned)ow, (unsigned)oh, pa.scale, step,
                    fxd_calib_object_unit_name(csv.units.object), pa.ext[0], pa.ext[0] + ow * step,
                    pa.ext[3] - oh * step, pa.ext[3], 100.0 * (double)valid / (double)total);
    }
done:
    free(segs);
    free(resid);
done_csv:
    fxd_calib_csv_free(&csv);
    return rc;
}

int main(int argc, char **argv)
{
    tool_set_name("fxd-calib", "fxd-calib");
    if (argc >= 2 && strcmp(argv[1], "intersect") == 0)
        return cmd_intersect(argc, argv, 2);
    if (argc >= 2 && strcmp(argv[1], "plane") == 0)
        return cmd_plane(argc, argv, 2);
    if (argc >= 2 && strcmp(argv[1], "solve") == 0)
        return cmd_solve(argc, argv, 2);
    if (argc >= 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
        fputs("fxd-calib: fisheye photogrammetry from control points (Li & Li)\n"
              "  fxd-calib [solve] PHOTO.csv [PHOTO2.csv] --focal F ...   calibrate (FDLT, FDDLT)\n"
              "  fxd-calib intersect A.coeffs B.coeffs MATCHES.csv ...     forward intersection\n"
              "  fxd-calib plane SEGMENTS.csv --focal F --size WxH ...     plane measurement\n"
              "'fxd-calib SUBCOMMAND --help' for each.\n\n", stdout);
        print_help(help_solve);
        return TOOL_EXIT_OK;
    }
    return cmd_solve(argc, argv, 1);
}
