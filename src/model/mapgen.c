/*
 * mapgen.c - build a dense v1 map file in memory from a coordinate function.
 *
 * The sections, in this order: full-resolution map, chroma map (when a
 * siting is given), TEXT (when text is given). The model computes each
 * entry's source position in floating point and quantises it; the core's
 * map writer (fxdewarp/mapwrite.h) lays the file out, encodes the entries
 * and stores the CRCs.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/mapwrite.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"
#include "mapgen_internal.h" /* siting_offset, siting_ky, siting_plane */

/* ---- Quantisation --------------------------------------------------------- */

/* Rounds half away from zero (C99 round()); x * 2^F is exact in double. */
int fxd_quantize_coord(double x, uint32_t n, unsigned frac_bits, uint32_t *q)
{
    uint64_t qmax;
    double v;
    if (!q || n < 2 || frac_bits > 24)
        return 0;
    if (!(x >= -0.5 && x <= (double)n - 0.5)) /* also rejects NaN */
        return 0;
    qmax = ((uint64_t)(n - 1) << frac_bits) - 1; /* keeps q >> F <= n - 2 */
    if (qmax > UINT32_MAX)
        return 0;
    v = round(ldexp(x, (int)frac_bits));
    if (v <= 0)
        *q = 0;
    else if (v >= (double)qmax)
        *q = (uint32_t)qmax;
    else
        *q = (uint32_t)v;
    return 1;
}

/* ---- Options ------------------------------------------------------------- */

fxd_mapgen_opts fxd_mapgen_opts_default(void)
{
    fxd_mapgen_opts o;
    memset(&o, 0, sizeof o);
    o.kind = FXD_KIND_COORD;
    o.frac_bits = 8;
    o.siting = FXD_SITING_NONE;
    o.entry_format = 0;
    o.text = NULL;
    return o;
}

/* Largest Q.F coordinate on a source plane of n samples. */
static uint64_t coord_max(uint32_t n, unsigned frac_bits)
{
    return ((uint64_t)(n - 1) << frac_bits) - 1;
}

/* Entry format of one map section: the requested one, or the smallest that
 * holds the source plane's coordinates (all-ones stays free as the marker). */
static int pick_format(const fxd_mapgen_opts *o, uint32_t sw, uint32_t sh, unsigned *efmt)
{
    int u16_fits = coord_max(sw, o->frac_bits) < 0xFFFFu && coord_max(sh, o->frac_bits) < 0xFFFFu;
    if (o->kind == FXD_KIND_WEIGHTS) {
        *efmt = FXD_EFMT_WEIGHTS_U16; /* x0, y0 <= FXD_MAX_DIM - 2 always fit */
        return FXD_OK;
    }
    if (o->entry_format == 0) {
        *efmt = u16_fits ? FXD_EFMT_COORD_U16 : FXD_EFMT_COORD_U24;
        return FXD_OK;
    }
    if (o->entry_format == FXD_EFMT_COORD_U16 && !u16_fits)
        return FXD_E_MODEL;
    *efmt = o->entry_format; /* U24: <= 16383 * 2^8 - 1 < 0xFFFFFF */
    return FXD_OK;
}

static int check_opts(const fxd_mapgen_opts *o, size_t *text_len)
{
    size_t i, n = 0;
    if (o->kind == FXD_KIND_COORD) {
        if (o->frac_bits < FXD_FRAC_MIN || o->frac_bits > FXD_FRAC_MAX)
            return FXD_E_ARG;
        if (o->entry_format != 0 && o->entry_format != FXD_EFMT_COORD_U16 &&
            o->entry_format != FXD_EFMT_COORD_U24)
            return FXD_E_ARG;
    } else if (o->kind == FXD_KIND_WEIGHTS) {
        if (o->frac_bits < FXD_FRAC_MIN || o->frac_bits > 7)
            return FXD_E_ARG;
        if (o->entry_format != 0 && o->entry_format != FXD_EFMT_WEIGHTS_U16)
            return FXD_E_ARG;
    } else {
        return FXD_E_ARG;
    }
    if (!siting_valid(o->siting))
        return FXD_E_ARG;
    if (o->text) {
        n = strlen(o->text);
        for (i = 0; i < n; i++) {
            unsigned char c = (unsigned char)o->text[i];
            if (c < 0x20 && c != '\n' && c != '\t')
                return FXD_E_ARG;
        }
    }
    *text_len = n;
    return FXD_OK;
}

/* ---- Sections ------------------------------------------------------------ */

/* One map plane to fill: its geometry, and where the writer put it. */
typedef struct plane_fill {
    uint32_t width, height;     /* output plane (entries) */
    uint32_t src_w, src_h;      /* source plane it reads */
    unsigned efmt, esize;
    double ox, oy;              /* chroma site offset in luma pixels */
    unsigned ky;                /* chroma rows: 2 luma rows a chroma row (4:2:0), 1 (4:2:2) */
} plane_fill;

/* Fill a map section's entries, row-major. Output site (i, j) of the plane
 * is full-resolution position (2i + ox, ky j + oy) for chroma, (i, j) for the
 * full plane; the source position comes back in full-resolution pixels and
 * is mapped onto the section's source plane the same way. */
static void fill_map(uint8_t *p, const plane_fill *s, int chroma, unsigned frac_bits,
                     fxd_coord_fn fn, void *ctx)
{
    uint32_t i, j, qx = 0, qy = 0;
    double sx, sy;
    for (j = 0; j < s->height; j++) {
        for (i = 0; i < s->width; i++) {
            double u = i, v = j;
            int ok;
            if (chroma) {
                u = 2.0 * i + s->ox;
                v = (double)s->ky * j + s->oy;
            }
            ok = fn(ctx, u, v, &sx, &sy) == 1;
            if (ok && chroma) {
                sx = (sx - s->ox) / 2;
                sy = (sy - s->oy) / s->ky;
            }
            ok = ok && fxd_quantize_coord(sx, s->src_w, frac_bits, &qx) &&
                 fxd_quantize_coord(sy, s->src_h, frac_bits, &qy);
            fxd_map_put_entry(p, s->efmt, frac_bits, ok, qx, qy);
            p += s->esize;
        }
    }
}

int fxd_mapgen_build(uint32_t out_w, uint32_t out_h, uint32_t src_w, uint32_t src_h,
                     fxd_coord_fn fn, void *ctx, const fxd_mapgen_opts *opts,
                     uint8_t **out, size_t *out_len)
{
    fxd_mapgen_opts o = opts ? *opts : fxd_mapgen_opts_default();
    plane_fill pl[2];
    fxd_map_writer w;
    uint32_t np, k;
    size_t text_len = 0, end = 0;
    void *mem = NULL;
    int st;

    if (!fn || !out || !out_len)
        return FXD_E_ARG;
    *out = NULL;
    *out_len = 0;
    if ((st = check_opts(&o, &text_len)) != FXD_OK)
        return st;
    if (out_w == 0 || out_h == 0 || out_w > FXD_MAX_DIM || out_h > FXD_MAX_DIM ||
        src_w < 2 || src_h < 2 || src_w > FXD_MAX_DIM || src_h > FXD_MAX_DIM)
        return FXD_E_ARG;
    if (o.siting != FXD_SITING_NONE &&
        ((src_w + 1) / 2 < 2 || (siting_ky(o.siting) == 2u && (src_h + 1) / 2 < 2)))
        return FXD_E_ARG; /* chroma source plane below 2 x 2 */

    memset(pl, 0, sizeof pl);
    np = o.siting != FXD_SITING_NONE ? 2u : 1u;
    /* Full-resolution map, then chroma. */
    for (k = 0; k < np; k++) {
        plane_fill *s = &pl[k];
        s->ky = k ? siting_ky(o.siting) : 1u;
        s->width = k ? (out_w + 1) / 2 : out_w;
        s->height = k && s->ky == 2u ? (out_h + 1) / 2 : out_h;
        s->src_w = k ? (src_w + 1) / 2 : src_w;
        s->src_h = k && s->ky == 2u ? (src_h + 1) / 2 : src_h;
        if ((st = pick_format(&o, s->src_w, s->src_h, &s->efmt)) != FXD_OK)
            return st;
        s->esize = fxd_map_entry_size(s->efmt);
        if (k)
            siting_offset(o.siting, &s->ox, &s->oy);
    }

    st = fxd_mapw_init(&w, out_w, out_h, src_w, src_h, o.siting);
    for (k = 0; st == FXD_OK && k < np; k++)
        st = fxd_mapw_add_dense(&w, k ? siting_plane(o.siting) : FXD_PLANE_FULL, pl[k].efmt,
                                o.frac_bits);
    if (st == FXD_OK && text_len > 0)
        st = fxd_mapw_add_text(&w, o.text, text_len);
    if (st == FXD_OK)
        st = fxdi_mapw_alloc_write(&w, &mem, &end);
    if (st == FXD_OK) {
        for (k = 0; k < np; k++)
            fill_map(fxd_mapw_payload(&w, k), &pl[k], k != 0, o.frac_bits, fn, ctx);
        st = fxd_mapw_finish(&w);
    }
    if (st != FXD_OK) {
        free(mem);
        return st;
    }
    *out = mem;
    *out_len = end;
    return FXD_OK;
}

/* ---- Lens and view ------------------------------------------------------- */

int fxd_mapgen_lens(const fxd_lens *lens, const fxd_view *view, const fxd_mapgen_opts *opts,
                    uint8_t **out, size_t *out_len)
{
    fxd_lens_view lv; /* fxd_lens_view_coord: accuracy.c */
    if (!lens || !view)
        return FXD_E_ARG;
    lv.lens = lens;
    lv.view = view;
    return fxd_mapgen_build(view->width, view->height, lens->width, lens->height,
                            fxd_lens_view_coord, &lv, opts, out, out_len);
}

int fxdi_mapw_alloc_write(fxd_map_writer *w, void **mem, size_t *len)
{
    int st = fxd_mapw_size(w, len);
    *mem = NULL;
    if (st != FXD_OK)
        return st;
    if (posix_memalign(mem, FXD_MAP_ALIGN, *len) != 0) {
        *mem = NULL;
        return FXD_E_NOMEM;
    }
    return fxd_mapw_write(w, *mem, *len);
}
