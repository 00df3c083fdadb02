/*
 * lensfile.c - the lens description file (docs/lens.md): a parser from
 * memory into fxd_lens and a writer into memory. Parsing only: the lens
 * maths (and the check that a distortion is one to one) is src/model's.
 *
 *   # comment
 *   fxdlens: 1
 *   provenance: calibrated 2024-05 bench rig, 41 views, RMS 0.18 px
 *   projection: equidistant
 *   image_size: 1920x1080
 *   center: 961.2, 538.7
 *   fx: 612.4
 *   fy: 611.9
 *   fov: 200 deg
 *   distortion: kannala-brandt
 *   coefficients: 0.0254 -0.0067 0.0011 -0.00012
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/lensfile.h"
#include "fxdewarp/status.h"
#include "io/text_internal.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define FOCAL_MAX 1e6     /* pixels */
#define SKEW_MAX 1.0
#define COEFF_MAX FXD_LENS_COEFF_MAX

static const char *const source_names[] = { "calibrated", "detected", "datasheet", "opencv",
                                             "nominal" };
#define SOURCE_COUNT (sizeof source_names / sizeof source_names[0])

const char *fxd_lens_source_name(fxd_lens_source s)
{
    return (unsigned)s < SOURCE_COUNT ? source_names[s] : "?";
}

int fxd_lens_source_from_name(const char *name)
{
    unsigned i;
    if (!name)
        return -1;
    for (i = 0; i < SOURCE_COUNT; i++)
        if (strcmp(name, source_names[i]) == 0)
            return (int)i;
    return -1;
}

/* ---- Keys ------------------------------------------------------------------ */

enum {
    K_FXDLENS, K_PROVENANCE, K_PROJECTION, K_IMAGE_SIZE, K_CENTER, K_FOCAL, K_FX, K_FY,
    K_SKEW, K_FOV, K_DISTORTION, K_COEFFICIENTS, K_COUNT
};

static const char *const key_names[K_COUNT] = {
    "fxdlens", "provenance", "projection", "image_size", "center", "focal", "fx", "fy",
    "skew", "fov", "distortion", "coefficients"
};

/* What the parser has read so far. */
typedef struct lf_state {
    unsigned line[K_COUNT]; /* line of each key, 0 = not seen */
    fxd_lens_provenance prov;
    int proj, dist;
    uint32_t w, h;
    double cx, cy, focal, fx, fy, skew, fov;
    double c[FXD_DIST_MAX_COEFFS];
    unsigned nc;
} lf_state;

/* One number, the whole of s[0..n). */
static int parse_num(const char *s, size_t n, unsigned line, const char *what, double lo,
                     double hi, double *v, fxd_text_error *err)
{
    char echo[64];
    int r = fxdi_text_number(s, n, v);
    fxdi_text_echo(echo, sizeof echo, s, n);
    if (r == 0) {
        fxdi_text_err(err, FXD_E_PARSE, line, "%s: '%s' is not a number", what, echo);
        return 0;
    }
    if (r < 0) {
        fxdi_text_err(err, FXD_E_PARSE, line, "%s: '%s' is not a finite number", what, echo);
        return 0;
    }
    if (!(*v >= lo && *v <= hi)) {
        fxdi_text_err(err, FXD_E_MODEL, line, "%s %s is outside [%g, %g]", what, echo, lo, hi);
        return 0;
    }
    return 1;
}

/* Splits s[0..n) into numbers separated by blanks and/or one comma. */
static int parse_list(const char *s, size_t n, unsigned line, const char *what, double *v,
                      unsigned max, unsigned *count, double lo, double hi, fxd_text_error *err)
{
    size_t i = 0;
    unsigned k = 0;
    while (i < n) {
        size_t j;
        while (i < n && fxdi_text_blank(s[i]))
            i++;
        j = i;
        while (j < n && !fxdi_text_blank(s[j]) && s[j] != ',')
            j++;
        if (j == i) {
            fxdi_text_err(err, FXD_E_PARSE, line, "%s: empty entry in the list", what);
            return 0;
        }
        if (k == max) {
            fxdi_text_err(err, FXD_E_PARSE, line, "%s: more than %u numbers", what, max);
            return 0;
        }
        if (!parse_num(s + i, j - i, line, what, lo, hi, &v[k], err))
            return 0;
        k++;
        i = j;
        while (i < n && fxdi_text_blank(s[i]))
            i++;
        if (i < n && s[i] == ',') {
            i++;
            while (i < n && fxdi_text_blank(s[i]))
                i++;
            if (i == n) {
                fxdi_text_err(err, FXD_E_PARSE, line, "%s: list ends with a comma", what);
                return 0;
            }
        }
    }
    *count = k;
    return 1;
}

/* Reads one "key: value" into st. */
static int take(lf_state *st, int key, const char *v, size_t n, unsigned line, fxd_text_error *err)
{
    char echo[64];
    double tmp[2];
    unsigned cnt;
    fxdi_text_echo(echo, sizeof echo, v, n);
    switch (key) {
    case K_FXDLENS: {
        double ver;
        if (fxdi_text_number(v, n, &ver) != 1 || ver != floor(ver)) {
            fxdi_text_err(err, FXD_E_PARSE, line, "fxdlens: '%s' is not a format version", echo);
            return 0;
        }
        if (ver != FXD_LENSFILE_VERSION) {
            fxdi_text_err(err, FXD_E_UNSUPPORTED, line,
                          "lens file version %s; this reader takes version %d", echo,
                          FXD_LENSFILE_VERSION);
            return 0;
        }
        return 1;
    }
    case K_PROVENANCE: {
        size_t w = 0, rest;
        const char *t;
        char word[16];
        int src;
        while (w < n && !fxdi_text_blank(v[w]))
            w++;
        if (w >= sizeof word) {
            fxdi_text_err(err, FXD_E_PARSE, line,
                          "provenance must start with calibrated, detected, datasheet, opencv or nominal");
            return 0;
        }
        memcpy(word, v, w);
        word[w] = 0;
        src = fxd_lens_source_from_name(word);
        if (src < 0) {
            fxdi_text_err(err, FXD_E_PARSE, line,
                          "provenance must start with calibrated, detected, datasheet, opencv or nominal, not '%s'",
                          echo);
            return 0;
        }
        t = v + w;
        rest = n - w;
        fxdi_text_trim(&t, &rest);
        if (rest >= FXD_LENSFILE_TEXT_MAX) {
            fxdi_text_err(err, FXD_E_PARSE, line, "provenance text longer than %u bytes",
                          FXD_LENSFILE_TEXT_MAX - 1);
            return 0;
        }
        st->prov.source = (fxd_lens_source)src;
        memcpy(st->prov.text, t, rest);
        st->prov.text[rest] = 0;
        return 1;
    }
    case K_PROJECTION:
    case K_DISTORTION: {
        char name[32];
        int id;
        if (n >= sizeof name) {
            fxdi_text_err(err, FXD_E_PARSE, line, "%s: unknown name '%s'", key_names[key], echo);
            return 0;
        }
        memcpy(name, v, n);
        name[n] = 0;
        if (key == K_PROJECTION) {
            id = fxd_projection_from_name(name);
            if (id < 0) {
                fxdi_text_err(err, FXD_E_PARSE, line,
                              "projection: unknown '%s' (equidistant, equisolid, stereographic, orthographic, rectilinear)",
                              echo);
                return 0;
            }
            st->proj = id;
        } else {
            id = fxd_distortion_from_name(name);
            if (id < 0) {
                fxdi_text_err(err, FXD_E_PARSE, line,
                              "distortion: unknown '%s' (none, kannala-brandt, opencv, li-li, li-li-tangent)",
                              echo);
                return 0;
            }
            st->dist = id;
        }
        return 1;
    }
    case K_IMAGE_SIZE: {
        size_t x = 0;
        while (x < n && v[x] != 'x')
            x++;
        if (x == n || !fxdi_text_dim(v, x, &st->w) || !fxdi_text_dim(v + x + 1, n - x - 1, &st->h)) {
            fxdi_text_err(err, FXD_E_PARSE, line,
                          "image_size: '%s' is not WxH with sides 1..%u", echo, FXD_MAX_DIM);
            return 0;
        }
        return 1;
    }
    case K_CENTER:
        if (!parse_list(v, n, line, "center", tmp, 2, &cnt, -2.0 * FXD_MAX_DIM, 3.0 * FXD_MAX_DIM, err))
            return 0;
        if (cnt != 2) {
            fxdi_text_err(err, FXD_E_PARSE, line, "center: '%s' is not 'x, y'", echo);
            return 0;
        }
        st->cx = tmp[0];
        st->cy = tmp[1];
        return 1;
    case K_FOCAL:
    case K_FX:
    case K_FY: {
        double f;
        if (!parse_num(v, n, line, key_names[key], 0, FOCAL_MAX, &f, err))
            return 0;
        if (!(f > 0)) {
            fxdi_text_err(err, FXD_E_MODEL, line, "%s must be above 0 (pixels)", key_names[key]);
            return 0;
        }
        if (key == K_FOCAL)
            st->focal = f;
        else if (key == K_FX)
            st->fx = f;
        else
            st->fy = f;
        return 1;
    }
    case K_SKEW:
        return parse_num(v, n, line, "skew", -SKEW_MAX, SKEW_MAX, &st->skew, err);
    case K_FOV: {
        /* "200", "200 deg", "200deg", "3.49 rad" */
        size_t e = n;
        int rad = 0;
        double a;
        if (n >= 3 && memcmp(v + n - 3, "deg", 3) == 0)
            e = n - 3;
        else if (n >= 3 && memcmp(v + n - 3, "rad", 3) == 0)
            e = n - 3, rad = 1;
        while (e > 0 && fxdi_text_blank(v[e - 1]))
            e--;
        if (!parse_num(v, e, line, "fov", 0, rad ? 2 * M_PI : 360, &a, err))
            return 0;
        if (!(a > 0)) {
            fxdi_text_err(err, FXD_E_MODEL, line, "fov must be above 0");
            return 0;
        }
        st->fov = rad ? a : a * (M_PI / 180);
        return 1;
    }
    case K_COEFFICIENTS:
        return parse_list(v, n, line, "coefficients", st->c, FXD_DIST_MAX_COEFFS, &st->nc,
                          -COEFF_MAX, COEFF_MAX, err);
    }
    return 0;
}

static const char *coeff_names(int model)
{
    switch (model) {
    case FXD_DIST_KANNALA_BRANDT: return "k1 k2 k3 k4";
    case FXD_DIST_OPENCV: return "k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [taux tauy]]]]";
    case FXD_DIST_LI_LI: return "k1 k2 k3 p1 p2";
    case FXD_DIST_LI_LI_TANGENT: return "k1 k2 k3 p1 p2 [x0 z0 [ax az as]]";
    default: return "";
    }
}

static const char *coeff_counts(int model)
{
    switch (model) {
    case FXD_DIST_KANNALA_BRANDT: return "4";
    case FXD_DIST_OPENCV: return "4, 5, 8, 12 or 14";
    case FXD_DIST_LI_LI: return "5";
    case FXD_DIST_LI_LI_TANGENT: return "5, 7 or 10";
    default: return "0";
    }
}

/* All keys read: the required ones, their combinations, then the lens. */
static int finish(lf_state *st, unsigned last_line, fxd_lens *lens, fxd_text_error *err)
{
    static const int required[] = { K_PROVENANCE, K_PROJECTION, K_IMAGE_SIZE, K_FOV };
    fxd_lens l;
    fxd_distortion d;
    double fx, fy, cx, cy, fold = -1, maxt;
    unsigned i;
    int st_;
    for (i = 0; i < sizeof required / sizeof required[0]; i++)
        if (!st->line[required[i]]) {
            fxdi_text_err(err, FXD_E_PARSE, last_line, "missing key '%s'", key_names[required[i]]);
            return 0;
        }
    if (st->line[K_FOCAL] && (st->line[K_FX] || st->line[K_FY])) {
        fxdi_text_err(err, FXD_E_PARSE, st->line[K_FX] ? st->line[K_FX] : st->line[K_FY],
                      "give either focal or fx and fy, not both (focal on line %u)", st->line[K_FOCAL]);
        return 0;
    }
    if (!st->line[K_FOCAL] && !(st->line[K_FX] && st->line[K_FY])) {
        fxdi_text_err(err, FXD_E_PARSE, st->line[K_FX] ? st->line[K_FX] : st->line[K_FY] ? st->line[K_FY] : last_line,
                      st->line[K_FX] || st->line[K_FY] ? "fx and fy go together" : "missing key 'focal' (or 'fx' and 'fy')");
        return 0;
    }
    fx = st->line[K_FOCAL] ? st->focal : st->fx;
    fy = st->line[K_FOCAL] ? st->focal : st->fy;
    if (st->line[K_CENTER]) {
        cx = st->cx;
        cy = st->cy;
    } else {
        cx = ((double)st->w - 1) / 2;
        cy = ((double)st->h - 1) / 2;
    }
    maxt = fxd_projection_max_theta((fxd_projection)st->proj);
    if (st->fov / 2 > maxt) {
        fxdi_text_err(err, FXD_E_MODEL, st->line[K_FOV],
                      "fov %.6g deg is beyond the %s projection's %.6g deg", st->fov * 180 / M_PI,
                      fxd_projection_name((fxd_projection)st->proj), 2 * maxt * 180 / M_PI);
        return 0;
    }
    st_ = fxd_lens_init_intrinsics(&l, (fxd_projection)st->proj, st->w, st->h, fx, fy, cx, cy,
                                   st->skew, st->fov);
    if (st_ != FXD_OK) {
        fxdi_text_err(err, FXD_E_MODEL, st->line[K_PROJECTION], "lens parameters out of range (%s)",
                      fxd_status_str(st_));
        return 0;
    }
    if (st->dist == FXD_DIST_NONE) {
        if (st->line[K_COEFFICIENTS]) {
            fxdi_text_err(err, FXD_E_PARSE, st->line[K_COEFFICIENTS],
                          "coefficients without a distortion model (add 'distortion: NAME')");
            return 0;
        }
    } else {
        if (!st->line[K_COEFFICIENTS]) {
            fxdi_text_err(err, FXD_E_PARSE, st->line[K_DISTORTION],
                          "distortion %s needs 'coefficients: %s'", fxd_distortion_name((fxd_distortion_model)st->dist),
                          coeff_names(st->dist));
            return 0;
        }
        if (st->dist == FXD_DIST_LI_LI_TANGENT && st->nc == 10 && !(st->c[7] > 0 && st->c[8] > 0)) {
            fxdi_text_err(err, FXD_E_PARSE, st->line[K_COEFFICIENTS],
                          "li-li-tangent: ax and az (coefficients 8 and 9) must be above 0");
            return 0;
        }
        if (fxd_distortion_init(&d, (fxd_distortion_model)st->dist, st->c, st->nc) != FXD_OK) {
            fxdi_text_err(err, FXD_E_PARSE, st->line[K_COEFFICIENTS],
                          "%s takes %s coefficients (%s), not %u",
                          fxd_distortion_name((fxd_distortion_model)st->dist), coeff_counts(st->dist),
                          coeff_names(st->dist), st->nc);
            return 0;
        }
        st_ = fxd_lens_set_distortion(&l, &d, &fold);
        if (st_ != FXD_OK) {
            if (st->dist == FXD_DIST_LI_LI_TANGENT && st->fov >= M_PI)
                fxdi_text_err(err, FXD_E_MODEL, st->line[K_FOV],
                              "li-li-tangent needs a fov below 180 deg (its tangent plane ends at 90 deg)");
            else if (fold >= 0)
                fxdi_text_err(err, FXD_E_MODEL, st->line[K_COEFFICIENTS],
                              "the distortion folds back at theta = %.4g deg, inside the field (fov/2 = %.4g deg): make fov at most %.4g deg",
                              fold * 180 / M_PI, st->fov * 90 / M_PI, 2 * fold * 180 / M_PI * 0.999);
            else
                fxdi_text_err(err, FXD_E_MODEL, st->line[K_COEFFICIENTS],
                              "distortion coefficients out of the model's domain (%s)", fxd_status_str(st_));
            return 0;
        }
    }
    *lens = l;
    return 1;
}

int fxd_lensfile_parse(const char *text, size_t len, fxd_lens *lens, fxd_lens_provenance *prov,
                       fxd_text_error *err)
{
    lf_state st;
    size_t pos = 0;
    unsigned line = 0;
    int first = 1;
    fxd_lens l;
    fxd_text_error local;
    if (!err)
        err = &local; /* the status of a failed step is read back from it */
    err->status = FXD_OK;
    err->line = 0;
    err->message[0] = 0;
    if (!text || !lens) {
        fxdi_text_err(err, FXD_E_ARG, 0, "no text or no lens");
        return FXD_E_ARG;
    }
    if (len > FXD_LENSFILE_MAX_LEN) {
        fxdi_text_err(err, FXD_E_PARSE, 0, "%zu bytes: a lens file has at most %u", len,
                      FXD_LENSFILE_MAX_LEN);
        return FXD_E_PARSE;
    }
    memset(&st, 0, sizeof st);
    st.dist = FXD_DIST_NONE;
    while (pos < len) {
        const char *v = NULL;
        size_t vn = 0;
        int key, r;
        r = fxdi_text_kv_line(text, len, &pos, &line, 1, key_names, K_COUNT, &key, &v, &vn,
                              err);
        if (r < 0)
            return FXD_E_PARSE;
        if (r == 0)
            continue;
        if (!fxdi_text_kv_check(key, vn, line, key_names, st.line, &first, "lens file",
                                FXD_LENSFILE_VERSION, err))
            return FXD_E_PARSE;
        if (!take(&st, key, v, vn, line, err))
            return err->status;
    }
    if (first) {
        fxdi_text_err(err, FXD_E_PARSE, line, "empty: no 'fxdlens: %d' line", FXD_LENSFILE_VERSION);
        return FXD_E_PARSE;
    }
    if (!finish(&st, line, &l, err))
        return err->status;
    *lens = l;
    if (prov)
        *prov = st.prov;
    return FXD_OK;
}

/* ---- Writer ------------------------------------------------------------------ */


static void sb_key_num(fxdi_sbuf *b, const char *key, double v)
{
    fxdi_sb_add(b, key);
    fxdi_sb_add(b, ": ");
    fxdi_sb_num(b, v);
    fxdi_sb_add(b, "\n");
}

/* Provenance text that reads back as itself. */
static int text_ok(const char *t)
{
    size_t i, n = 0;
    while (n < FXD_LENSFILE_TEXT_MAX && t[n])
        n++;
    if (n == FXD_LENSFILE_TEXT_MAX)
        return 0;
    for (i = 0; i < n; i++) {
        unsigned char c = (unsigned char)t[i];
        if ((c < 0x20 && c != '\t') || c == 0x7F)
            return 0;
        if (c == '#' && (i == 0 || fxdi_text_blank(t[i - 1])))
            return 0;
    }
    return n == 0 || (!fxdi_text_blank(t[0]) && !fxdi_text_blank(t[n - 1]));
}

int fxd_lensfile_write(const fxd_lens *lens, const fxd_lens_provenance *prov, char **out,
                       size_t *out_len)
{
    fxd_lens chk;
    fxdi_sbuf b;
    double fy, deg, back;
    char t[64];
    unsigned i;
    if (!lens || !prov || !out || !out_len)
        return FXD_E_ARG;
    if ((unsigned)prov->source >= SOURCE_COUNT || !text_ok(prov->text))
        return FXD_E_ARG;
    fy = lens->fy > 0 ? lens->fy : lens->f;
    /* the lens as the reader would rebuild it */
    if (fxd_lens_init_intrinsics(&chk, lens->proj, lens->width, lens->height, lens->f, fy, lens->cx,
                                 lens->cy, lens->skew, lens->fov) != FXD_OK ||
        fxd_lens_set_distortion(&chk, &lens->dist, NULL) != FXD_OK ||
        !(lens->f <= 1e6 && fy <= 1e6 && fabs(lens->skew) <= SKEW_MAX) ||
        !(lens->cx >= -2.0 * FXD_MAX_DIM && lens->cx <= 3.0 * FXD_MAX_DIM &&
          lens->cy >= -2.0 * FXD_MAX_DIM && lens->cy <= 3.0 * FXD_MAX_DIM) ||
        lens->width > FXD_MAX_DIM || lens->height > FXD_MAX_DIM)
        return FXD_E_MODEL;
    for (i = 0; i < lens->dist.n; i++)
        if (!(fabs(lens->dist.c[i]) <= COEFF_MAX))
            return FXD_E_MODEL;
    memset(&b, 0, sizeof b);
    fxdi_sb_add(&b, "# fxdewarp lens description (docs/lens.md)\n");
    snprintf(t, sizeof t, "fxdlens: %d\n", FXD_LENSFILE_VERSION);
    fxdi_sb_add(&b, t);
    fxdi_sb_add(&b, "provenance: ");
    fxdi_sb_add(&b, fxd_lens_source_name(prov->source));
    if (prov->text[0]) {
        fxdi_sb_add(&b, " ");
        fxdi_sb_add(&b, prov->text);
    }
    fxdi_sb_add(&b, "\nprojection: ");
    fxdi_sb_add(&b, fxd_projection_name(lens->proj));
    snprintf(t, sizeof t, "\nimage_size: %ux%u\ncenter: ", (unsigned)lens->width, (unsigned)lens->height);
    fxdi_sb_add(&b, t);
    fxdi_sb_num(&b, lens->cx);
    fxdi_sb_add(&b, ", ");
    fxdi_sb_num(&b, lens->cy);
    fxdi_sb_add(&b, "\n");
    if (fy == lens->f) {
        sb_key_num(&b, "focal", lens->f);
    } else {
        sb_key_num(&b, "fx", lens->f);
        sb_key_num(&b, "fy", fy);
    }
    if (lens->skew != 0)
        sb_key_num(&b, "skew", lens->skew);
    /* degrees when they read back as the same radians, else radians */
    deg = lens->fov * (180 / M_PI);
    if (fxdi_text_format(t, sizeof t, deg) > 0 && fxdi_text_number(t, strlen(t), &back) == 1 &&
        back * (M_PI / 180) == lens->fov && back <= 360) {
        fxdi_sb_add(&b, "fov: ");
        fxdi_sb_add(&b, t);
        fxdi_sb_add(&b, " deg\n");
    } else {
        fxdi_sb_add(&b, "fov: ");
        fxdi_sb_num(&b, lens->fov);
        fxdi_sb_add(&b, " rad\n");
    }
    if (lens->dist.model != FXD_DIST_NONE) {
        fxdi_sb_add(&b, "distortion: ");
        fxdi_sb_add(&b, fxd_distortion_name(lens->dist.model));
        fxdi_sb_add(&b, "\n# ");
        fxdi_sb_add(&b, coeff_names((int)lens->dist.model));
        fxdi_sb_add(&b, "\ncoefficients:");
        for (i = 0; i < lens->dist.n; i++) {
            fxdi_sb_add(&b, " ");
            fxdi_sb_num(&b, lens->dist.c[i]);
        }
        fxdi_sb_add(&b, "\n");
    }
    if (b.failed) {
        free(b.p);
        return FXD_E_NOMEM;
    }
    *out = b.p;
    *out_len = b.len;
    return FXD_OK;
}
