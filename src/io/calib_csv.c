/*
 * calib_csv.c - the CSV tables of the calibration (docs/calib.md): control
 * points, plane segments and matched photo points, parsed from memory with
 * line-numbered errors. Parsing only: the photogrammetry is src/model's.
 *
 *   # units: object=mm image=mm pitch=0.006
 *   id,X,Y,Z,x,z,role
 *   P01,-2000.0,3000.0,500.0,-3.2561,1.0023,control
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/calibfile.h"
#include "fxdewarp/status.h"
#include "io/calib_internal.h"
#include "io/text_internal.h"

#define MAX_FIELDS 8

static const char *const image_unit_names[] = { "none", "px", "mm" };
static const char *const object_unit_names[] = { "none", "mm", "cm", "m" };

const char *fxd_calib_image_unit_name(fxd_calib_image_unit u)
{
    return (unsigned)u < 3 ? image_unit_names[u] : "?";
}

const char *fxd_calib_object_unit_name(fxd_calib_object_unit u)
{
    return (unsigned)u < 4 ? object_unit_names[u] : "?";
}

/* The words of units 1.. (0 is none). */
static int unit_of(const char *s, size_t n, const char *const *names, int count)
{
    int u;
    for (u = 1; u < count; u++)
        if (fxdi_text_word_is(s, n, names[u]))
            return u;
    return -1;
}

int fxdi_calib_image_unit(const char *s, size_t n)
{
    return unit_of(s, n, image_unit_names, 3);
}

int fxdi_calib_object_unit(const char *s, size_t n)
{
    return unit_of(s, n, object_unit_names, 4);
}

int fxdi_calib_word(const char *s, size_t n, size_t *i, size_t *end)
{
    size_t j;
    while (*i < n && (fxdi_text_blank(s[*i]) || s[*i] == ','))
        (*i)++;
    if (*i == n)
        return 0;
    for (j = *i; j < n && !fxdi_text_blank(s[j]) && s[j] != ','; j++)
        ;
    *end = j;
    return 1;
}

double fxd_calib_object_unit_metres(fxd_calib_object_unit u)
{
    switch (u) {
    case FXD_OBJECT_UNIT_MM: return 1e-3;
    case FXD_OBJECT_UNIT_CM: return 1e-2;
    case FXD_OBJECT_UNIT_M: return 1.0;
    default: return 0;
    }
}

/* Column layouts, by kind. */
static const char *const cols_points[] = { "id", "X", "Y", "Z", "x", "z", "role", NULL };
static const char *const cols_segments[] = { "id", "kind", "length", "x1", "z1", "x2", "z2", NULL };
static const char *const cols_matches[] = { "id", "x1", "z1", "x2", "z2", NULL };

typedef struct field {
    const char *s;
    size_t n;
} field;

/* Splits s[0..n) at commas into trimmed fields; -1 when more than max. */
static int split(const char *s, size_t n, field *f, int max)
{
    int k = 0;
    size_t i = 0, start = 0;
    for (;;) {
        if (i == n || s[i] == ',') {
            if (k == max)
                return -1;
            f[k].s = s + start;
            f[k].n = i - start;
            fxdi_text_trim(&f[k].s, &f[k].n);
            k++;
            if (i == n)
                break;
            start = i + 1;
        }
        i++;
    }
    return k;
}

/* ---- The units directive ----------------------------------------------------- */

static int parse_units(const char *s, size_t n, unsigned line, fxd_calib_units *u,
                       fxd_text_error *err)
{
    size_t i = 0, j;
    int seen[4] = { 0, 0, 0, 0 };
    char echo[64];
    memset(u, 0, sizeof *u);
    u->line = line;
    while (fxdi_calib_word(s, n, &i, &j)) {
        size_t eq, kn, vn;
        const char *k, *v;
        int unit;
        for (eq = i; eq < j && s[eq] != '='; eq++)
            ;
        fxdi_text_echo(echo, sizeof echo, s + i, j - i);
        if (eq == j) {
            fxdi_text_err(err, FXD_E_PARSE, line, "units: '%s' is not key=value", echo);
            return 0;
        }
        k = s + i;
        kn = eq - i;
        v = s + eq + 1;
        vn = j - eq - 1;
        if (fxdi_text_word_is(k, kn, "object")) {
            if (seen[0]++)
                goto dup;
            if ((unit = fxdi_calib_object_unit(v, vn)) < 0) {
                fxdi_text_err(err, FXD_E_PARSE, line, "units: object unit '%s' (mm, cm or m)", echo);
                return 0;
            }
            u->object = (fxd_calib_object_unit)unit;
        } else if (fxdi_text_word_is(k, kn, "image")) {
            if (seen[1]++)
                goto dup;
            if ((unit = fxdi_calib_image_unit(v, vn)) < 0) {
                fxdi_text_err(err, FXD_E_PARSE, line, "units: image unit '%s' (px or mm)", echo);
                return 0;
            }
            u->image = (fxd_calib_image_unit)unit;
        } else if (fxdi_text_word_is(k, kn, "pitch")) {
            double p;
            size_t pn = vn;
            if (seen[2]++)
                goto dup;
            if (pn > 2 && memcmp(v + pn - 2, "mm", 2) == 0)
                pn -= 2;
            if (fxdi_text_number(v, pn, &p) != 1) {
                fxdi_text_err(err, FXD_E_PARSE, line, "units: pitch '%s' is not a number", echo);
                return 0;
            }
            if (!(p > 0 && p <= 10)) {
                fxdi_text_err(err, FXD_E_MODEL, line, "units: pitch %g mm is outside (0, 10]", p);
                return 0;
            }
            u->pitch = p;
        } else if (fxdi_text_word_is(k, kn, "origin")) {
            if (seen[3]++)
                goto dup;
            if (fxdi_text_word_is(v, vn, "center") || fxdi_text_word_is(v, vn, "centre"))
                u->origin = FXD_ORIGIN_CENTER;
            else if (fxdi_text_word_is(v, vn, "corner"))
                u->origin = FXD_ORIGIN_CORNER;
            else {
                fxdi_text_err(err, FXD_E_PARSE, line, "units: origin '%s' (center or corner)", echo);
                return 0;
            }
        } else {
            fxdi_text_err(err, FXD_E_PARSE, line,
                          "units: unknown key in '%s' (object, image, pitch, origin)", echo);
            return 0;
        }
        i = j;
        continue;
    dup:
        fxdi_text_err(err, FXD_E_PARSE, line, "units: '%s' given twice", echo);
        return 0;
    }
    if (u->origin == FXD_ORIGIN_CORNER && u->image == FXD_IMAGE_UNIT_MM) {
        fxdi_text_err(err, FXD_E_PARSE, line, "units: origin=corner needs image=px");
        return 0;
    }
    return 1;
}

/* ---- Values -------------------------------------------------------------------- */

static int id_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '-' || c == '.' || c == ':' || c == '+' || c == '/';
}

static int take_id(const field *f, unsigned line, char *id, fxd_text_error *err)
{
    size_t i;
    char echo[64];
    fxdi_text_echo(echo, sizeof echo, f->s, f->n);
    if (f->n == 0) {
        fxdi_text_err(err, FXD_E_PARSE, line, "empty id");
        return 0;
    }
    if (f->n >= FXD_CALIB_ID_MAX) {
        fxdi_text_err(err, FXD_E_PARSE, line, "id '%s' is longer than %u bytes", echo,
                      FXD_CALIB_ID_MAX - 1);
        return 0;
    }
    for (i = 0; i < f->n; i++)
        if (!id_char(f->s[i])) {
            fxdi_text_err(err, FXD_E_PARSE, line,
                          "id '%s': only letters, digits and _ - . : + / are allowed", echo);
            return 0;
        }
    memcpy(id, f->s, f->n);
    id[f->n] = 0;
    return 1;
}

static int take_num(const field *f, unsigned line, const char *col, double *v,
                    fxd_text_error *err)
{
    char echo[64];
    int r;
    fxdi_text_echo(echo, sizeof echo, f->s, f->n);
    if (f->n == 0) {
        fxdi_text_err(err, FXD_E_PARSE, line, "column %s is empty", col);
        return 0;
    }
    r = fxdi_text_number(f->s, f->n, v);
    if (r == 0) {
        fxdi_text_err(err, FXD_E_PARSE, line, "column %s: '%s' is not a number", col, echo);
        return 0;
    }
    if (r < 0 || !(fabs(*v) <= FXD_CALIB_COORD_MAX)) {
        fxdi_text_err(err, FXD_E_MODEL, line, "column %s: '%s' is beyond +-%g", col, echo,
                      FXD_CALIB_COORD_MAX);
        return 0;
    }
    return 1;
}

/* ---- Duplicate ids --------------------------------------------------------------- */

static int cmp_row(const void *a, const void *b)
{
    const fxd_calib_row *x = *(const fxd_calib_row *const *)a, *y = *(const fxd_calib_row *const *)b;
    int c = strcmp(x->id, y->id);
    if (c)
        return c;
    return x->line < y->line ? -1 : x->line > y->line;
}

static int check_unique(const fxd_calib_csv *csv, fxd_text_error *err)
{
    const fxd_calib_row **p;
    size_t i;
    unsigned bad = 0, first = 0;
    const char *id = NULL;
    if (csv->n < 2)
        return 1;
    p = (const fxd_calib_row **)malloc(csv->n * sizeof *p);
    if (!p) {
        fxdi_text_err(err, FXD_E_NOMEM, 0, "out of memory");
        return 0;
    }
    for (i = 0; i < csv->n; i++)
        p[i] = &csv->rows[i];
    qsort(p, csv->n, sizeof *p, cmp_row);
    for (i = 1; i < csv->n; i++)
        if (strcmp(p[i]->id, p[i - 1]->id) == 0 && (bad == 0 || p[i]->line < bad)) {
            bad = p[i]->line;
            first = p[i - 1]->line;
            id = p[i]->id;
        }
    if (bad) {
        fxdi_text_err(err, FXD_E_PARSE, bad, "duplicate id '%s' (first on line %u)", id, first);
        free(p);
        return 0;
    }
    free(p);
    return 1;
}

/* ---- The table ----------------------------------------------------------------------- */

void fxd_calib_csv_free(fxd_calib_csv *csv)
{
    if (!csv)
        return;
    free(csv->rows);
    csv->rows = NULL;
    csv->n = 0;
}

static int parse_row(fxd_calib_csv *csv, const field *f, int nf, int ncols, unsigned line,
                     fxd_calib_row *row, fxd_text_error *err)
{
    const char *const *cols = csv->kind == FXD_CSV_POINTS ? cols_points
                              : csv->kind == FXD_CSV_SEGMENTS ? cols_segments
                                                              : cols_matches;
    int k;
    if (nf != ncols) {
        fxdi_text_err(err, FXD_E_PARSE, line, "%d fields, the header has %d", nf, ncols);
        return 0;
    }
    memset(row, 0, sizeof *row);
    row->line = line;
    if (!take_id(&f[0], line, row->id, err))
        return 0;
    switch (csv->kind) {
    case FXD_CSV_POINTS:
        for (k = 1; k <= 5; k++)
            if (!take_num(&f[k], line, cols[k], &row->v[k - 1], err))
                return 0;
        row->tag = FXD_ROLE_ANY;
        if (ncols == 7) {
            if (f[6].n == 0)
                row->tag = FXD_ROLE_ANY;
            else if (fxdi_text_word_is(f[6].s, f[6].n, "control"))
                row->tag = FXD_ROLE_CONTROL;
            else if (fxdi_text_word_is(f[6].s, f[6].n, "check"))
                row->tag = FXD_ROLE_CHECK;
            else {
                char echo[64];
                fxdi_text_echo(echo, sizeof echo, f[6].s, f[6].n);
                fxdi_text_err(err, FXD_E_PARSE, line, "role '%s' (control, check or empty)", echo);
                return 0;
            }
        }
        return 1;
    case FXD_CSV_SEGMENTS:
        if (fxdi_text_word_is(f[1].s, f[1].n, "h"))
            row->tag = FXD_SEG_H;
        else if (fxdi_text_word_is(f[1].s, f[1].n, "v"))
            row->tag = FXD_SEG_V;
        else if (fxdi_text_word_is(f[1].s, f[1].n, "any"))
            row->tag = FXD_SEG_ANY;
        else {
            char echo[64];
            fxdi_text_echo(echo, sizeof echo, f[1].s, f[1].n);
            fxdi_text_err(err, FXD_E_PARSE, line, "kind '%s' (h, v or any)", echo);
            return 0;
        }
        for (k = 2; k <= 6; k++)
            if (!take_num(&f[k], line, cols[k], &row->v[k - 2], err))
                return 0;
        if (!(row->v[0] > 0)) {
            fxdi_text_err(err, FXD_E_MODEL, line, "length must be above 0");
            return 0;
        }
        return 1;
    case FXD_CSV_MATCHES:
        for (k = 1; k <= 4; k++)
            if (!take_num(&f[k], line, cols[k], &row->v[k - 1], err))
                return 0;
        return 1;
    }
    return 0;
}

/* Which layout a header row is; the column count in *ncols. */
static int parse_header(const field *f, int nf, unsigned line, fxd_calib_csv_kind *kind,
                        int *ncols, fxd_text_error *err)
{
    static const char *const *const layouts[] = { cols_points, cols_segments, cols_matches };
    unsigned k;
    for (k = 0; k < 3; k++) {
        const char *const *c = layouts[k];
        int n = 0, i, match = 1;
        while (c[n])
            n++;
        if (nf != n && !(k == 0 && nf == n - 1))
            continue;
        for (i = 0; i < nf; i++)
            if (!fxdi_text_word_is(f[i].s, f[i].n, c[i]))
                match = 0;
        if (match) {
            *kind = (fxd_calib_csv_kind)k;
            *ncols = nf;
            return 1;
        }
    }
    fxdi_text_err(err, FXD_E_PARSE, line,
                  "not a header row: expected 'id,X,Y,Z,x,z[,role]' (control points), "
                  "'id,kind,length,x1,z1,x2,z2' (segments) or 'id,x1,z1,x2,z2' (matches)");
    return 0;
}

int fxd_calib_csv_parse(const char *text, size_t len, fxd_calib_csv *csv, fxd_text_error *err)
{
    fxd_calib_csv t;
    fxd_text_error local;
    size_t pos = 0, cap = 0;
    unsigned line = 0;
    int have_header = 0, ncols = 0;
    if (!err)
        err = &local;
    err->status = FXD_OK;
    err->line = 0;
    err->message[0] = 0;
    if (!csv) {
        fxdi_text_err(err, FXD_E_ARG, 0, "no output");
        return FXD_E_ARG;
    }
    memset(csv, 0, sizeof *csv);
    if (!text) {
        fxdi_text_err(err, FXD_E_ARG, 0, "no text");
        return FXD_E_ARG;
    }
    if (len > FXD_CALIB_CSV_MAX_LEN) {
        fxdi_text_err(err, FXD_E_PARSE, 0, "%zu bytes: a CSV table has at most %u", len,
                      FXD_CALIB_CSV_MAX_LEN);
        return FXD_E_PARSE;
    }
    memset(&t, 0, sizeof t);
    if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0)
        pos = 3; /* a UTF-8 byte order mark, as spreadsheets write */
    while (pos < len) {
        const char *s = text + pos;
        size_t n = 0, i;
        field f[MAX_FIELDS];
        int nf;
        line++;
        while (pos + n < len && text[pos + n] != '\n')
            n++;
        pos += n + (pos + n < len);
        if (n > 0 && s[n - 1] == '\r')
            n--;
        if (n > FXD_CALIB_CSV_LINE_MAX) {
            fxdi_text_err(err, FXD_E_PARSE, line, "line longer than %u bytes", FXD_CALIB_CSV_LINE_MAX);
            goto fail;
        }
        for (i = 0; i < n; i++) {
            unsigned char c = (unsigned char)s[i];
            if ((c < 0x20 && c != '\t') || c == 0x7F) {
                fxdi_text_err(err, FXD_E_PARSE, line, "control byte 0x%02X at column %zu", c, i + 1);
                goto fail;
            }
        }
        fxdi_text_trim(&s, &n);
        if (n == 0)
            continue;
        if (s[0] == '#') {
            const char *d = s + 1;
            size_t dn = n - 1;
            fxdi_text_trim(&d, &dn);
            if (dn >= 5 && memcmp(d, "units", 5) == 0) {
                const char *v = d + 5;
                size_t vn = dn - 5;
                fxdi_text_trim(&v, &vn);
                if (vn > 0 && v[0] == ':') {
                    if (t.units.line) {
                        fxdi_text_err(err, FXD_E_PARSE, line, "a second units line (first on line %u)",
                                      t.units.line);
                        goto fail;
                    }
                    v++;
                    vn--;
                    fxdi_text_trim(&v, &vn);
                    if (!parse_units(v, vn, line, &t.units, err))
                        goto fail;
                }
            }
            continue;
        }
        nf = split(s, n, f, MAX_FIELDS);
        if (!have_header) {
            if (nf < 0 || !parse_header(f, nf, line, &t.kind, &ncols, err)) {
                if (nf < 0)
                    fxdi_text_err(err, FXD_E_PARSE, line, "not a header row: too many columns");
                goto fail;
            }
            have_header = 1;
            continue;
        }
        if (nf < 0) {
            fxdi_text_err(err, FXD_E_PARSE, line, "more than %d fields, the header has %d",
                          MAX_FIELDS, ncols);
            goto fail;
        }
        if (t.n == FXD_CALIB_CSV_MAX_ROWS) {
            fxdi_text_err(err, FXD_E_PARSE, line, "more than %u data rows", FXD_CALIB_CSV_MAX_ROWS);
            goto fail;
        }
        if (t.n == cap) {
            size_t nc = cap ? cap * 2 : 64;
            fxd_calib_row *r = (fxd_calib_row *)realloc(t.rows, nc * sizeof *r);
            if (!r) {
                fxdi_text_err(err, FXD_E_NOMEM, line, "out of memory");
                goto fail;
            }
            t.rows = r;
            cap = nc;
        }
        if (!parse_row(&t, f, nf, ncols, line, &t.rows[t.n], err))
            goto fail;
        t.n++;
    }
    if (!have_header) {
        fxdi_text_err(err, FXD_E_PARSE, line, "no header row (e.g. 'id,X,Y,Z,x,z')");
        goto fail;
    }
    if (!t.units.line) {
        fxdi_text_err(err, FXD_E_PARSE, line,
                      "no '# units:' line (e.g. '# units: object=mm image=px')");
        goto fail;
    }
    if (t.units.image == FXD_IMAGE_UNIT_NONE) {
        fxdi_text_err(err, FXD_E_PARSE, t.units.line, "units: image=px or image=mm is missing");
        goto fail;
    }
    if (t.kind != FXD_CSV_MATCHES && t.units.object == FXD_OBJECT_UNIT_NONE) {
        fxdi_text_err(err, FXD_E_PARSE, t.units.line, "units: object=mm, cm or m is missing");
        goto fail;
    }
    if (t.n == 0) {
        fxdi_text_err(err, FXD_E_PARSE, line, "no data rows");
        goto fail;
    }
    if (!check_unique(&t, err))
        goto fail;
    *csv = t;
    return FXD_OK;
fail:
    free(t.rows);
    return err->status != FXD_OK ? err->status : FXD_E_PARSE;
}
