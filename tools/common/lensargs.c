/*
 * lensargs.c - the lens flags shared by the tools: flag handling, the
 * combinations they allow, and the messages. The lens itself is the
 * library's (model.h, lensfile.h).
 */
#include "lensargs.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/io.h"
#include "fxdewarp/status.h"

#include "tool.h"

#define PI 3.14159265358979323846
#define DEG (180.0 / PI)

const char tool_lens_help[] =
    "Lens (the fisheye source): a lens file, or the model by flags:\n"
    "  --lens FILE          a lens description file (docs/lens.md), as 'fxd-map lens\n"
    "                       write' or 'fxd-map lens import' make it; it gives the\n"
    "                       whole lens, so no other lens flag goes with it\n"
    "                       (e.g. --lens cam.fxdlens)\n"
    "  --src WxH            source frame size in pixels (required without --lens)\n"
    "  --proj NAME          equidistant (default), equisolid, stereographic,\n"
    "                       orthographic or rectilinear (e.g. --proj equisolid)\n"
    "  --fov DEG|fit        lens field of view, full angle (default 180; units deg or\n"
    "                       rad may follow the number, e.g. 3.1416rad); 'fit': the\n"
    "                       smallest field whose image covers the whole frame, inside\n"
    "                       any fold of --dist (needs --focal or --fx/--fy)\n"
    "  --radius R           image circle radius in pixels, where the ray at fov/2\n"
    "                       lands (default min(W,H)/2; e.g. --radius 940)\n"
    "  --focal F            lens focal length in pixels (instead of --radius;\n"
    "                       e.g. --focal 612.4)\n"
    "  --fx FX --fy FY      focal lengths along x and y in pixels, OpenCV's K[0][0]\n"
    "                       and K[1][1] (instead of --focal; e.g. --fx 612.4 --fy 611.9)\n"
    "  --skew A             skew alpha, cv::fisheye's: K[0][1] = fx A (default 0;\n"
    "                       with --focal or --fx/--fy; e.g. --skew 0.0021)\n"
    "  --center CX,CY|auto  optical centre in pixels (default ((W-1)/2,(H-1)/2);\n"
    "                       pixel (i,j) is centred at x=i, y=j; e.g. --center 961.2,538.7);\n"
    "                       auto: the centre of the image circle found in --frame\n"
    "                       (fxd_circle_detect, robust), and its radius as --radius\n"
    "                       unless --radius, --focal or --fx/--fy is given\n"
    "  --frame IMAGE        a frame from the camera (PNG, PGM, PPM): --center auto\n"
    "                       finds the image circle in it (and 'fxd-map preview' draws\n"
    "                       on it); --src defaults to its size (e.g. --frame cam.png)\n"
    "  --dist MODEL:C1,C2,...  distortion model and its coefficients in the model's\n"
    "                       order (docs/lens.md): kannala-brandt:k1,k2,k3,k4 (cv::fisheye),\n"
    "                       opencv:k1,k2,p1,p2[,k3[,k4,k5,k6[,s1,s2,s3,s4[,taux,tauy]]]]\n"
    "                       (4, 5, 8, 12 or 14), li-li:k1,k2,k3,p1,p2, or none; needs\n"
    "                       --focal or --fx/--fy, not --radius; a distortion that folds\n"
    "                       back inside the field is refused with the widest --fov it\n"
    "                       allows (e.g. --dist kannala-brandt:0.0254,-0.0067,0.0011,-0.00012)\n";

/* The model flags given: bit k for flag TOOL_LF_SRC + k (tool_flag_once). */
#define LA_BIT(id) (1u << ((id) - TOOL_LF_SRC))
enum {
    LA_SRC = LA_BIT(TOOL_LF_SRC), LA_PROJ = LA_BIT(TOOL_LF_PROJ), LA_FOV = LA_BIT(TOOL_LF_FOV),
    LA_RADIUS = LA_BIT(TOOL_LF_RADIUS), LA_FOCAL = LA_BIT(TOOL_LF_FOCAL),
    LA_FX = LA_BIT(TOOL_LF_FX), LA_FY = LA_BIT(TOOL_LF_FY), LA_SKEW = LA_BIT(TOOL_LF_SKEW),
    LA_CENTER = LA_BIT(TOOL_LF_CENTER), LA_DIST = LA_BIT(TOOL_LF_DIST)
};
static const char *const model_flag_names[] = {
    "--src", "--proj", "--fov", "--radius", "--focal", "--fx", "--fy", "--skew", "--center",
    "--dist"
};

const char *const tool_proj_names[] = {
    "equidistant", "equisolid", "stereographic", "orthographic", "rectilinear", NULL
};

const char *tool_dist_coeff_names(fxd_distortion_model m)
{
    switch (m) {
    case FXD_DIST_KANNALA_BRANDT: return "k1 k2 k3 k4";
    case FXD_DIST_OPENCV: return "k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [taux tauy]]]]";
    case FXD_DIST_LI_LI: return "k1 k2 k3 p1 p2";
    case FXD_DIST_LI_LI_TANGENT: return "k1 k2 k3 p1 p2 [x0 z0 [ax az as]]";
    default: return "none";
    }
}

const char *tool_dist_coeff_counts(fxd_distortion_model m)
{
    switch (m) {
    case FXD_DIST_KANNALA_BRANDT: return "4";
    case FXD_DIST_OPENCV: return "4, 5, 8, 12 or 14";
    case FXD_DIST_LI_LI: return "5";
    case FXD_DIST_LI_LI_TANGENT: return "5, 7 or 10";
    default: return "0";
    }
}

void tool_lens_args_init(tool_lens_args *la)
{
    memset(la, 0, sizeof(*la));
    la->proj = FXD_PROJ_EQUIDISTANT;
    la->fov_deg = 180.0;
    la->dist.model = FXD_DIST_NONE;
}

int tool_lens_group(void *la, int id, const char *v)
{
    return tool_lens_flag(la, id, v);
}

int tool_lens_given(const tool_lens_args *la)
{
    return la->file != NULL || la->have != 0;
}

/* "--dist MODEL:C1,C2,..." (or "none"). */
static int parse_dist(tool_lens_args *la, const char *v)
{
    char name[32];
    const char *colon = strchr(v, ':');
    size_t n = colon != NULL ? (size_t)(colon - v) : strlen(v);
    double c[FXD_DIST_MAX_COEFFS];
    unsigned nc = 0;
    int m, rc;

    if (n >= sizeof name)
        n = sizeof name - 1;
    memcpy(name, v, n);
    name[n] = '\0';
    m = fxd_distortion_from_name(name);
    if (m < 0)
        return tool_usage("--dist: unknown model '%s' (kannala-brandt, opencv, li-li or none; "
                          "e.g. --dist kannala-brandt:0.02,-0.006,0.001,-0.0001)", name);
    if (colon != NULL) {
        rc = tool_parse_numbers("--dist", colon + 1, c, FXD_DIST_MAX_COEFFS, &nc);
        if (rc != 0)
            return rc;
    }
    if (fxd_distortion_init(&la->dist, (fxd_distortion_model)m, c, nc) != FXD_OK) {
        if (m == FXD_DIST_NONE)
            return tool_usage("--dist none takes no coefficients");
        return tool_usage("--dist %s takes %s coefficients (%s), not %u", name,
                          tool_dist_coeff_counts((fxd_distortion_model)m),
                          tool_dist_coeff_names((fxd_distortion_model)m), nc);
    }
    return 0;
}

int tool_lens_flag(tool_lens_args *la, int id, const char *v)
{
    int rc;

    if (id == TOOL_LF_FRAME) { /* not a model flag: preview draws on it with --lens too */
        if (la->frame != NULL)
            return tool_usage("one --frame at a time ('%s' and '%s')", la->frame, v);
        la->frame = v;
        return 0;
    }
    if (id == TOOL_LF_LENS) {
        if (la->file != NULL)
            return tool_usage("one --lens at a time ('%s' and '%s')", la->file, v);
        la->file = v;
        return 0;
    }
    rc = tool_flag_once(id, TOOL_LF_SRC, model_flag_names,
                        sizeof model_flag_names / sizeof model_flag_names[0], &la->have);
    if (rc != 0)
        return rc;
    if (la->model_flag == NULL)
        la->model_flag = model_flag_names[id - TOOL_LF_SRC];

    switch (id) {
    case TOOL_LF_SRC:
        return tool_parse_size("--src", v, &la->w, &la->h);
    case TOOL_LF_PROJ: {
        int p = tool_parse_choice("--proj", v, tool_proj_names);
        if (p < 0)
            return TOOL_EXIT_USAGE;
        la->proj = p;
        return 0;
    }
    case TOOL_LF_FOV:
        if (strcmp(v, "fit") == 0) {
            la->fov_fit = 1;
            return 0;
        }
        return tool_parse_angle("--fov", v, &la->fov_deg);
    case TOOL_LF_RADIUS: return tool_parse_pixels("--radius", v, &la->radius);
    case TOOL_LF_FOCAL: return tool_parse_pixels("--focal", v, &la->focal);
    case TOOL_LF_FX: return tool_parse_pixels("--fx", v, &la->fx);
    case TOOL_LF_FY: return tool_parse_pixels("--fy", v, &la->fy);
    case TOOL_LF_SKEW: return tool_parse_number("--skew", v, &la->skew);
    case TOOL_LF_CENTER:
        if (strcmp(v, "auto") == 0) {
            la->center_auto = 1;
            return 0;
        }
        return tool_parse_point("--center", v, &la->cx, &la->cy);
    default: return parse_dist(la, v);
    }
}

int tool_load_frame(const char *path, fxd_host_image *img)
{
    int st = fxd_image_load(path, img);
    if (st == FXD_E_IO)
        return tool_fail(TOOL_EXIT_INPUT, "%s: cannot read: %s", path, strerror(errno));
    if (st != FXD_OK)
        return tool_fail(tool_exit_for_input(st), "%s: not an image this build reads (PNG, "
                         "PGM, PPM): %s (status %d)", path, fxd_status_str(st), st);
    return 0;
}

int tool_detect_circle(const char *name, const fxd_host_image *img, int fast,
                       const fxd_circle_opts *opts, fxd_circle *c)
{
    fxd_image v = fxd_host_image_view(img);
    fxd_const_image cv = fxd_image_const(&v);
    int st = fast ? fxd_circle_detect_fast(&cv, opts, c) : fxd_circle_detect(&cv, opts, c);
    if (st == FXD_OK)
        return 0;
    if (st == FXD_E_NOMEM)
        return tool_fail(TOOL_EXIT_INTERNAL, "%s: out of memory finding the image circle", name);
    if (st == FXD_E_ARG && (img->width < FXD_CIRCLE_MIN_DIM || img->height < FXD_CIRCLE_MIN_DIM))
        return tool_fail(TOOL_EXIT_INPUT, "%s: %ux%u is too small to find an image circle in "
                         "(at least %ux%u)", name, (unsigned)img->width, (unsigned)img->height,
                         (unsigned)FXD_CIRCLE_MIN_DIM, (unsigned)FXD_CIRCLE_MIN_DIM);
    if (st == FXD_E_MODEL)
        return tool_fail(TOOL_EXIT_INPUT, "%s: no image circle found (a bright disc on a dark "
                         "background, seen on enough of its edge)%s", name,
                         fast ? "" : "; try --method fast");
    return tool_fail(st == FXD_E_ARG ? TOOL_EXIT_INTERNAL : TOOL_EXIT_INPUT,
                     "%s: cannot find the image circle: %s (status %d)", name,
                     fxd_status_str(st), st);
}

/* --center auto: the circle in --frame gives the centre (and the radius). */
static int center_from_frame(tool_lens_args *la)
{
    fxd_host_image img;
    int rc;
    if (la->frame == NULL)
        return tool_usage("--center auto finds the image circle in a frame from the camera: "
                          "give --frame IMAGE");
    if ((rc = tool_load_frame(la->frame, &img)) != 0)
        return rc;
    if (!(la->have & LA_SRC)) {
        la->have |= LA_SRC;
        la->w = img.width;
        la->h = img.height;
    } else if (img.width != la->w || img.height != la->h) {
        rc = tool_fail(TOOL_EXIT_MISMATCH, "%s is %ux%u but --src is %ux%u", la->frame,
                       (unsigned)img.width, (unsigned)img.height, (unsigned)la->w,
                       (unsigned)la->h);
        fxd_host_image_free(&img);
        return rc;
    }
    rc = tool_detect_circle(la->frame, &img, 0, NULL, &la->circle);
    fxd_host_image_free(&img);
    if (rc != 0)
        return rc;
    la->have_circle = 1;
    la->have |= LA_CENTER;
    la->cx = la->circle.cx;
    la->cy = la->circle.cy;
    if (!(la->have & (LA_RADIUS | LA_FOCAL | LA_FX | LA_FY))) {
        la->have |= LA_RADIUS;
        la->radius = la->circle.radius;
    }
    return 0;
}

int tool_lens_read(const char *path, fxd_lens *lens, fxd_lens_provenance *prov)
{
    const char *name = strcmp(path, "-") == 0 ? "stdin" : path;
    fxd_text_error err;
    uint8_t *buf = NULL;
    size_t len = 0;
    int st = fxd_file_read(path, FXD_LENSFILE_MAX_LEN, &buf, &len);

    if (st == FXD_E_IO)
        return tool_fail(TOOL_EXIT_INPUT, "%s: cannot read the lens file: %s", name,
                         strerror(errno));
    if (st == FXD_E_SIZE)
        return tool_fail(TOOL_EXIT_INPUT, "%s: not a lens file: larger than %u bytes", name,
                         (unsigned)FXD_LENSFILE_MAX_LEN);
    if (st != FXD_OK)
        return tool_fail(tool_exit_for_input(st), "%s: cannot read the lens file: %s (status %d)",
                         name, fxd_status_str(st), st);
    st = fxd_lensfile_parse((const char *)buf, len, lens, prov, &err);
    free(buf);
    if (st == FXD_OK)
        return 0;
    if (st == FXD_E_NOMEM || st == FXD_E_ARG)
        return tool_fail(TOOL_EXIT_INTERNAL, "%s: %s (status %d)", name, err.message, st);
    if (err.line > 0)
        return tool_fail(TOOL_EXIT_INPUT, "%s:%u: %s", name, err.line, err.message);
    return tool_fail(TOOL_EXIT_INPUT, "%s: %s", name, err.message);
}

/* The fov message of a projection's domain (fxd_projection_max_theta). */
static int fov_out_of_range(const tool_lens_args *la)
{
    fxd_projection p = (fxd_projection)la->proj;
    double maxfov = 2.0 * fxd_projection_max_theta(p) * DEG;
    return tool_usage("--fov %g: the %s projection takes a field above 0 and %s %g degrees",
                      la->fov_deg, tool_proj_names[la->proj],
                      p == FXD_PROJ_STEREOGRAPHIC || p == FXD_PROJ_RECTILINEAR ? "less than"
                                                                               : "at most",
                      p == FXD_PROJ_STEREOGRAPHIC ? 360.0
                      : p == FXD_PROJ_RECTILINEAR ? 180.0 : maxfov);
}

static int lens_status(int st, const char *what)
{
    if (st == FXD_E_MODEL)
        return tool_usage("%s out of range (%s)", what, fxd_status_str(st));
    return tool_fail(TOOL_EXIT_INTERNAL, "lens setup failed: %s (status %d)",
                     fxd_status_str(st), st);
}

int tool_lens_build(tool_lens_args *la, fxd_lens *lens, fxd_lens_provenance *prov)
{
    fxd_projection p = (fxd_projection)la->proj;
    unsigned h = la->have;
    int have_f = (h & (LA_FOCAL | LA_FX | LA_FY)) != 0;
    double fov = la->fov_deg * (PI / 180.0), fx, fy, fold = -1;
    int st;

    memset(prov, 0, sizeof *prov);
    prov->source = FXD_LENS_NOMINAL;
    if (la->frame != NULL && !la->frame_ok && !la->center_auto)
        return tool_usage("--frame goes with --center auto");
    if (la->file != NULL) {
        if (la->model_flag != NULL)
            return tool_usage("--lens %s describes the whole lens: %s does not go with it",
                              la->file, la->model_flag);
        return tool_lens_read(la->file, lens, prov);
    }

    if (la->center_auto) {
        int rc = center_from_frame(la);
        if (rc != 0)
            return rc;
        prov->source = FXD_LENS_DETECTED;
        fxd_circle_describe(&la->circle, prov->text, sizeof prov->text);
        h = la->have;
        have_f = (h & (LA_FOCAL | LA_FX | LA_FY)) != 0;
    }
    if (!(h & LA_SRC))
        return tool_usage("--src WxH is required (the fisheye frame size), or --lens FILE");
    if ((h & LA_RADIUS) && have_f)
        return tool_usage("give one of --radius, --focal and --fx/--fy");
    if ((h & LA_FOCAL) && (h & (LA_FX | LA_FY)))
        return tool_usage("give --focal or --fx and --fy, not both");
    if ((h & (LA_FX | LA_FY)) && (h & (LA_FX | LA_FY)) != (LA_FX | LA_FY))
        return tool_usage("--fx and --fy go together (--focal F for square pixels)");
    if ((h & LA_DIST) && (h & LA_RADIUS))
        return tool_usage("--radius does not go with --dist: where the ray at fov/2 lands "
                          "depends on the distortion; give --focal or --fx and --fy");
    if ((h & LA_DIST) && !have_f)
        return tool_usage("--dist needs the focal length: --focal F, or --fx FX --fy FY");
    if (la->fov_fit && !have_f)
        return tool_usage("--fov fit needs the focal length (--focal, or --fx and --fy): "
                          "with --radius the field sets the focal length");
    if ((h & LA_SKEW) && !have_f)
        return tool_usage("--skew goes with --focal or --fx and --fy");
    if (!la->fov_fit && (!(la->fov_deg > 0.0) || fov / 2.0 > fxd_projection_max_theta(p)))
        return fov_out_of_range(la);
    if (la->fov_fit)
        fov = 2.0 * fxd_projection_max_theta(p); /* fitted below */
    if (!(h & LA_CENTER)) {
        la->cx = ((double)la->w - 1.0) / 2.0;
        la->cy = ((double)la->h - 1.0) / 2.0;
    }

    if (!have_f) {
        if (!(h & LA_RADIUS))
            la->radius = (double)(la->w < la->h ? la->w : la->h) / 2.0;
        if (!(la->radius > 0.0))
            return tool_usage("--radius %g: must be above 0", la->radius);
        st = fxd_lens_init_circle(lens, p, la->w, la->h, la->cx, la->cy, la->radius, fov);
        return st == FXD_OK ? 0 : lens_status(st, "lens parameters");
    }

    fx = (h & LA_FOCAL) ? la->focal : la->fx;
    fy = (h & LA_FOCAL) ? la->focal : la->fy;
    if (!(fx > 0.0))
        return tool_usage("%s %g: must be above 0", (h & LA_FOCAL) ? "--focal" : "--fx", fx);
    if (!(fy > 0.0))
        return tool_usage("--fy %g: must be above 0", fy);
    st = fxd_lens_init_intrinsics(lens, p, la->w, la->h, fx, fy, la->cx, la->cy, la->skew, fov);
    if (st != FXD_OK)
        return lens_status(st, "lens parameters");

    if (la->fov_fit) {
        lens->dist = la->dist; /* the field is fitted inside the distortion's folds */
        st = fxd_lens_fit_fov(lens);
        if (st != FXD_OK) {
            double maxfov = fxd_lens_max_fov(lens) * DEG;
            if (st != FXD_E_MODEL)
                return lens_status(st, "--fov fit");
            if (maxfov > 0.0)
                return tool_usage("--fov fit: no field of view up to %.4g deg (the widest this "
                                  "lens maps one to one) fits the frame; give --fov DEG",
                                  maxfov);
            return tool_usage("--fov fit: no field of view fits this lens and frame; give "
                              "--fov DEG");
        }
        lens->dist.model = FXD_DIST_NONE; /* set and checked below */
    }
    if (h & LA_DIST) {
        st = fxd_lens_set_distortion(lens, &la->dist, &fold);
        if (st == FXD_E_MODEL && fold >= 0.0) {
            fxd_lens probe = *lens;
            probe.dist = la->dist;
            return tool_usage("--dist %s: the distortion folds back at θ = %.4g deg, inside "
                              "the field (fov/2 = %.4g deg); use --fov ≤ %.4g deg (or --fov fit)",
                              fxd_distortion_name(la->dist.model), fold * DEG,
                              lens->fov / 2.0 * DEG, fxd_lens_max_fov(&probe) * DEG);
        }
        if (st == FXD_E_MODEL)
            return tool_usage("--dist %s: the coefficients are outside the model's domain",
                              fxd_distortion_name(la->dist.model));
        if (st != FXD_OK)
            return lens_status(st, "--dist");
    }
    return 0;
}

void tool_lens_describe(const tool_lens_args *la, const fxd_lens *lens, char *buf, size_t n)
{
    double fy = lens->fy > 0.0 ? lens->fy : lens->f;
    size_t k;
    unsigned i, h = la != NULL && la->file == NULL ? la->have : 0u;
    int w;

    if (n == 0)
        return;
    w = snprintf(buf, n, "%s, src %ux%u, fov %.9g deg, ", fxd_projection_name(lens->proj),
                 (unsigned)lens->width, (unsigned)lens->height,
                 la != NULL && la->file == NULL && !la->fov_fit ? la->fov_deg
                                                                : lens->fov * DEG);
    k = w > 0 ? (size_t)w : 0u;
    if (k < n && la != NULL && la->file == NULL && !(h & (LA_FOCAL | LA_FX)))
        w = snprintf(buf + k, n - k, "radius %.9g px (f %.9g px)", la->radius, lens->f);
    else if (k < n && (h & LA_FOCAL))
        w = snprintf(buf + k, n - k, "focal %.9g px (f %.9g px)", la->focal, lens->f);
    else if (k < n && fy == lens->f)
        w = snprintf(buf + k, n - k, "f %.9g px", lens->f);
    else if (k < n)
        w = snprintf(buf + k, n - k, "fx %.9g fy %.9g px", lens->f, fy);
    k += w > 0 ? (size_t)w : 0u;
    if (k < n && lens->skew != 0.0) {
        w = snprintf(buf + k, n - k, ", skew %.9g", lens->skew);
        k += w > 0 ? (size_t)w : 0u;
    }
    if (k < n) {
        w = snprintf(buf + k, n - k, ", center %.9g,%.9g", lens->cx, lens->cy);
        k += w > 0 ? (size_t)w : 0u;
    }
    if (k < n && lens->dist.model != FXD_DIST_NONE) {
        w = snprintf(buf + k, n - k, ", distortion %s", fxd_distortion_name(lens->dist.model));
        k += w > 0 ? (size_t)w : 0u;
        for (i = 0; i < lens->dist.n && k < n; i++) {
            w = snprintf(buf + k, n - k, "%s%.15g", i ? "," : " ", lens->dist.c[i]);
            k += w > 0 ? (size_t)w : 0u;
        }
    }
}

void tool_lens_text(const tool_lens_args *la, const fxd_lens *lens,
                    const fxd_lens_provenance *prov, char *buf, size_t n)
{
    char desc[768], circ[256];
    tool_lens_describe(la, lens, desc, sizeof desc);
    if (la != NULL && la->have_circle) {
        fxd_circle_describe(&la->circle, circ, sizeof circ);
        snprintf(buf, n, "lens: %s\nlens-circle: %s: %s\n", desc, la->frame, circ);
        return;
    }
    if (la != NULL && la->file != NULL)
        snprintf(buf, n, "lens: %s\nlens-file: %s\nlens-provenance: %s%s%s\n", desc, la->file,
                 fxd_lens_source_name(prov->source), prov->text[0] ? " " : "", prov->text);
    else
        snprintf(buf, n, "lens: %s\n", desc);
}
