/*
 * calib_coeffs.c - the coefficient file of a calibrated photo
 * (docs/calib.md): what fxd-calib --coeffs-out writes and fxd-calib
 * intersect reads. "key: value" lines like the lens file.
 *
 *   fxdcoeffs: 1
 *   method: fddlt
 *   image_unit: mm
 *   object_unit: mm
 *   focal: 7.5
 *   pitch: 0.006
 *   image_size: 6000x4000
 *   depth_sign: 1
 *   l: l1 l2 l3 l4 l5 l6 l7 l8 l9 l10 l11
 *   distortion: k1 k2 k3 p1 p2
 *   points: 60
 *   rms: 0.0098
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/calibfile.h"
#include "fxdewarp/status.h"
#include "io/calib_internal.h"
#include "io/text_internal.h"

enum {
    K_VERSION, K_METHOD, K_IMAGE_UNIT, K_OBJECT_UNIT, K_FOCAL, K_PITCH, K_SIZE, K_SIGN, K_L,
    K_DIST, K_POINTS, K_RMS, K_COUNT
};

static const char *const key_names[K_COUNT] = {
    "fxdcoeffs", "method", "image_unit", "object_unit", "focal", "pitch", "image_size",
    "depth_sign", "l", "distortion", "points", "rms"
};

/* Numbers separated by blanks (or one comma), exactly `want` of them. */
static int take_list(const char *s, size_t n, unsigned line, const char *what, double *v,
                     unsigned want, fxd_text_error *err)
{
    size_t i = 0, j;
    unsigned k = 0;
    while (fxdi_calib_word(s, n, &i, &j)) {
        int r;
        if (k == want) {
            fxdi_text_err(err, FXD_E_PARSE, line, "%s: more than %u numbers", what, want);
            return 0;
        }
        r = fxdi_text_number(s + i, j - i, &v[k]);
        if (r != 1) {
            char echo[64];
            fxdi_text_echo(echo, sizeof echo, s + i, j - i);
            fxdi_text_err(err, FXD_E_PARSE, line, "%s: '%s' is not a %snumber", what, echo,
                          r < 0 ? "finite " : "");
            return 0;
        }
        k++;
        i = j;
    }
    if (k != want) {
        fxdi_text_err(err, FXD_E_PARSE, line, "%s takes %u numbers, not %u", what, want, k);
        return 0;
    }
    return 1;
}

static int take(fxd_calib_coeffs_file *cf, int key, const char *v, size_t n, unsigned line,
                fxd_text_error *err)
{
    char echo[64];
    double x;
    int u;
    fxdi_text_echo(echo, sizeof echo, v, n);
    switch (key) {
    case K_VERSION:
        if (fxdi_text_number(v, n, &x) != 1 || x != floor(x)) {
            fxdi_text_err(err, FXD_E_PARSE, line, "fxdcoeffs: '%s' is not a format version", echo);
            return 0;
        }
        if (x != FXD_CALIB_COEFFS_VERSION) {
            fxdi_text_err(err, FXD_E_UNSUPPORTED, line,
                          "coefficient file version %s; this reader takes version %d", echo,
                          FXD_CALIB_COEFFS_VERSION);
            return 0;
        }
        return 1;
    case K_METHOD:
        if (fxdi_text_word_is(v, n, "fdlt"))
            cf->c.method = FXD_CALIB_FDLT;
        else if (fxdi_text_word_is(v, n, "fddlt"))
            cf->c.method = FXD_CALIB_FDDLT;
        else if (fxdi_text_word_is(v, n, "fddlt-photo"))
            cf->c.method = FXD_CALIB_FDDLT_PHOTO;
        else {
            fxdi_text_err(err, FXD_E_PARSE, line, "method: '%s' (fdlt, fddlt or fddlt-photo)", echo);
            return 0;
        }
        return 1;
    case K_IMAGE_UNIT:
        if ((u = fxdi_calib_image_unit(v, n)) < 0) {
            fxdi_text_err(err, FXD_E_PARSE, line, "image_unit: '%s' (px or mm)", echo);
            return 0;
        }
        cf->image = (fxd_calib_image_unit)u;
        return 1;
    case K_OBJECT_UNIT:
        if ((u = fxdi_calib_object_unit(v, n)) < 0) {
            fxdi_text_err(err, FXD_E_PARSE, line, "object_unit: '%s' (mm, cm or m)", echo);
            return 0;
        }
        cf->object = (fxd_calib_object_unit)u;
        return 1;
    case K_FOCAL:
    case K_PITCH:
    case K_RMS:
        if (!take_list(v, n, line, key_names[key], &x, 1, err))
            return 0;
        if (key == K_RMS ? !(x >= 0) : !(x > 0)) {
            fxdi_text_err(err, FXD_E_MODEL, line, "%s must be %s 0", key_names[key],
                          key == K_RMS ? "at least" : "above");
            return 0;
        }
        if (key == K_FOCAL)
            cf->c.f = x;
        else if (key == K_PITCH)
            cf->pitch = x;
        else
            cf->rms = x;
        return 1;
    case K_SIZE: {
        size_t k = 0;
        while (k < n && v[k] != 'x')
            k++;
        if (k == n || !fxdi_text_dim(v, k, &cf->width) || !fxdi_text_dim(v + k + 1, n - k - 1, &cf->height)) {
            fxdi_text_err(err, FXD_E_PARSE, line, "image_size: '%s' is not WxH with sides 1..%u",
                          echo, FXD_MAX_DIM);
            return 0;
        }
        return 1;
    }
    case K_SIGN:
        if (fxdi_text_word_is(v, n, "1") || fxdi_text_word_is(v, n, "+1"))
            cf->c.depth_sign = 1;
        else if (fxdi_text_word_is(v, n, "-1"))
            cf->c.depth_sign = -1;
        else {
            fxdi_text_err(err, FXD_E_PARSE, line, "depth_sign: '%s' (1 or -1)", echo);
            return 0;
        }
        return 1;
    case K_L:
        return take_list(v, n, line, "l", cf->c.l, 11, err);
    case K_DIST:
        return take_list(v, n, line, "distortion", cf->c.dist, 5, err);
    case K_POINTS: {
        uint32_t p = 0;
        size_t i;
        if (n == 0 || n > 9) {
            fxdi_text_err(err, FXD_E_PARSE, line, "points: '%s' is not a count", echo);
            return 0;
        }
        for (i = 0; i < n; i++) {
            if (v[i] < '0' || v[i] > '9') {
                fxdi_text_err(err, FXD_E_PARSE, line, "points: '%s' is not a count", echo);
                return 0;
            }
            p = p * 10 + (uint32_t)(v[i] - '0');
        }
        cf->points = p;
        return 1;
    }
    }
    return 0;
}

int fxd_calib_coeffs_parse(const char *text, size_t len, fxd_calib_coeffs_file *out,
                           fxd_text_error *err)
{
    fxd_calib_coeffs_file cf;
    fxd_text_error local;
    unsigned seen[K_COUNT], line = 0;
    size_t pos = 0;
    int first = 1;
    if (!err)
        err = &local;
    err->status = FXD_OK;
    err->line = 0;
    err->message[0] = 0;
    if (!text || !out) {
        fxdi_text_err(err, FXD_E_ARG, 0, "no text or no output");
        return FXD_E_ARG;
    }
    if (len > FXD_CALIB_COEFFS_MAX_LEN) {
        fxdi_text_err(err, FXD_E_PARSE, 0, "%zu bytes: a coefficient file has at most %u", len,
                      FXD_CALIB_COEFFS_MAX_LEN);
        return FXD_E_PARSE;
    }
    memset(&cf, 0, sizeof cf);
    memset(seen, 0, sizeof seen);
    cf.c.depth_sign = 1;
    cf.rms = -1;
    while (pos < len) {
        const char *v = NULL;
        size_t vn = 0;
        int key, r;
        r = fxdi_text_kv_line(text, len, &pos, &line, 0, key_names, K_COUNT, &key, &v, &vn,
                              err);
        if (r < 0)
            return FXD_E_PARSE;
        if (r == 0)
            continue;
        if (!fxdi_text_kv_check(key, vn, line, key_names, seen, &first, "coefficient file",
                                FXD_CALIB_COEFFS_VERSION, err))
            return FXD_E_PARSE;
        if (!take(&cf, key, v, vn, line, err))
            return err->status;
    }
    if (first) {
        fxdi_text_err(err, FXD_E_PARSE, line, "empty: no 'fxdcoeffs: %d' line", FXD_CALIB_COEFFS_VERSION);
        return FXD_E_PARSE;
    }
    {
        static const int required[] = { K_METHOD, K_IMAGE_UNIT, K_OBJECT_UNIT, K_FOCAL, K_L };
        unsigned r;
        for (r = 0; r < sizeof required / sizeof required[0]; r++)
            if (!seen[required[r]]) {
                fxdi_text_err(err, FXD_E_PARSE, line, "missing key '%s'", key_names[required[r]]);
                return FXD_E_PARSE;
            }
    }
    if (cf.c.method != FXD_CALIB_FDLT && !seen[K_DIST]) {
        fxdi_text_err(err, FXD_E_PARSE, seen[K_METHOD], "method %s needs 'distortion: k1 k2 k3 p1 p2'",
                      fxd_calib_method_name(cf.c.method));
        return FXD_E_PARSE;
    }
    if (cf.c.method == FXD_CALIB_FDLT && seen[K_DIST]) {
        fxdi_text_err(err, FXD_E_PARSE, seen[K_DIST], "method fdlt has no distortion");
        return FXD_E_PARSE;
    }
    if (fxd_calib_coeffs_check(&cf.c) != FXD_OK) {
        fxdi_text_err(err, FXD_E_MODEL, seen[K_L], "the coefficients do not describe a camera");
        return FXD_E_MODEL;
    }
    *out = cf;
    return FXD_OK;
}

/* ---- Writer ------------------------------------------------------------------------ */


static void sb_list(fxdi_sbuf *b, const char *key, const double *v, unsigned n)
{
    unsigned i;
    fxdi_sb_add(b, key);
    fxdi_sb_add(b, ":");
    for (i = 0; i < n; i++) {
        fxdi_sb_add(b, " ");
        fxdi_sb_num(b, v[i]);
    }
    fxdi_sb_add(b, "\n");
}

int fxd_calib_coeffs_write(const fxd_calib_coeffs_file *cf, char **out, size_t *out_len)
{
    fxdi_sbuf b;
    char t[96];
    if (!cf || !out || !out_len)
        return FXD_E_ARG;
    if (fxd_calib_coeffs_check(&cf->c) != FXD_OK ||
        (cf->image != FXD_IMAGE_UNIT_PX && cf->image != FXD_IMAGE_UNIT_MM) ||
        fxd_calib_object_unit_metres(cf->object) == 0 || !(cf->pitch >= 0) || !isfinite(cf->pitch) ||
        (cf->width == 0) != (cf->height == 0) || cf->width > FXD_MAX_DIM ||
        cf->height > FXD_MAX_DIM || !isfinite(cf->rms))
        return FXD_E_MODEL;
    memset(&b, 0, sizeof b);
    fxdi_sb_add(&b, "# fxd-calib coefficients of one photo (docs/calib.md)\n");
    snprintf(t, sizeof t, "fxdcoeffs: %d\nmethod: %s\nimage_unit: %s\nobject_unit: %s\n",
             FXD_CALIB_COEFFS_VERSION, fxd_calib_method_name(cf->c.method),
             fxd_calib_image_unit_name(cf->image), fxd_calib_object_unit_name(cf->object));
    fxdi_sb_add(&b, t);
    sb_list(&b, "focal", &cf->c.f, 1);
    if (cf->pitch > 0)
        sb_list(&b, "pitch", &cf->pitch, 1);
    if (cf->width) {
        snprintf(t, sizeof t, "image_size: %ux%u\n", (unsigned)cf->width, (unsigned)cf->height);
        fxdi_sb_add(&b, t);
    }
    fxdi_sb_add(&b, cf->c.depth_sign > 0 ? "depth_sign: 1\n" : "depth_sign: -1\n");
    fxdi_sb_add(&b, "# l1 .. l11: x + (l1 X + l2 Y + l3 Z + l4) / (l9 X + l10 Y + l11 Z + 1) = 0, z likewise\n");
    sb_list(&b, "l", cf->c.l, 11);
    if (cf->c.method != FXD_CALIB_FDLT) {
        fxdi_sb_add(&b, cf->c.method == FXD_CALIB_FDDLT
                       ? "# k1 k2 k3 p1 p2 on the tangent plane (image unit: k1 per unit^2, k2 ^4, k3 ^6, p1 p2 per unit)\n"
                       : "# k1 k2 k3 p1 p2 on the photo plane (image unit: k1 per unit^2, k2 ^4, k3 ^6, p1 p2 per unit)\n");
        sb_list(&b, "distortion", cf->c.dist, 5);
    }
    if (cf->points) {
        snprintf(t, sizeof t, "points: %u\n", cf->points);
        fxdi_sb_add(&b, t);
    }
    if (cf->rms >= 0)
        sb_list(&b, "rms", &cf->rms, 1);
    if (b.failed) {
        free(b.p);
        return FXD_E_NOMEM;
    }
    *out = b.p;
    *out_len = b.len;
    return FXD_OK;
}
