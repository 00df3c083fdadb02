/*
 * mapgen_mesh.c - mesh maps (format v1.1, docs/mapfile.md "Mesh maps").
 *
 *   fxd_mesh_write     the file from given vertices and spans
 *   fxd_mapgen_mesh    vertices and spans from a coordinate function, the
 *                      grid step chosen per plane from a tolerance
 *
 * The sections, in this order: MESH and SPANS of plane 0, MESH and SPANS
 * of the chroma plane (with a siting), TEXT (with text). The core's map
 * writer (fxdewarp/mapwrite.h) checks and encodes the vertices and spans
 * and lays the file out.
 *
 * The deviation of a candidate step is measured on the map itself: the
 * candidate is written, opened with fxd_map_open and its positions taken
 * from fxd_mesh_positions, the core's own arithmetic.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/mapwrite.h"
#include "fxdewarp/mesh.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"
#include "mapgen_internal.h"

static uint32_t half_up(uint32_t n)
{
    return n / 2u + (n & 1u);
}

/* Vertices along a side of n pixels: ceil(n / 2^s) + 1. */
static uint32_t grid_dim(uint32_t n, unsigned s)
{
    return ((n + (1u << s) - 1u) >> s) + 1u;
}

static int text_ok(const char *text, size_t *len)
{
    size_t i, n = text != NULL ? strlen(text) : 0u;
    for (i = 0; i < n; i++) {
        unsigned char c = (unsigned char)text[i];
        if (c < 0x20u && c != '\n' && c != '\t')
            return 0;
    }
    *len = n;
    return 1;
}

/* ---- The writer ----------------------------------------------------------- */

int fxd_mesh_write(uint32_t out_w, uint32_t out_h, uint32_t src_w, uint32_t src_h,
                   unsigned frac_bits, fxd_chroma_siting siting,
                   const fxd_mesh_plane_desc *full, const fxd_mesh_plane_desc *chroma,
                   const char *text, uint8_t **out, size_t *out_len)
{
    fxd_map_writer w;
    unsigned np = siting != FXD_SITING_NONE ? 2u : 1u, p;
    size_t text_len = 0, end = 0;
    void *mem = NULL;
    int st;

    if (out == NULL || out_len == NULL)
        return FXD_E_ARG;
    *out = NULL;
    *out_len = 0;
    if (out_w == 0u || out_h == 0u || out_w > FXD_MAX_DIM || out_h > FXD_MAX_DIM ||
        src_w < 2u || src_h < 2u || src_w > FXD_MAX_DIM || src_h > FXD_MAX_DIM ||
        frac_bits < FXD_FRAC_MIN || frac_bits > FXD_FRAC_MAX ||
        !siting_valid(siting) || !text_ok(text, &text_len))
        return FXD_E_ARG;
    if (np == 2u && (half_up(src_w) < 2u || (siting_ky(siting) == 2u && half_up(src_h) < 2u)))
        return FXD_E_ARG;

    st = fxd_mapw_init(&w, out_w, out_h, src_w, src_h, siting);
    for (p = 0; p < np && st == FXD_OK; p++) {
        const fxd_mesh_plane_desc *d = p ? chroma : full;
        const unsigned plane = p ? siting_plane(siting) : FXD_PLANE_FULL;
        if (d == NULL)
            st = FXD_E_ARG;
        if (st == FXD_OK)
            st = fxd_mapw_add_mesh(&w, plane, frac_bits, d->step, d->vertex_format,
                                   d->vertices);
        if (st == FXD_OK)
            st = fxd_mapw_add_spans(&w, plane, d->span_count, d->spans);
    }
    if (st == FXD_OK && text_len > 0u)
        st = fxd_mapw_add_text(&w, text, text_len);
    if (st == FXD_OK)
        st = fxdi_mapw_alloc_write(&w, &mem, &end);
    if (st == FXD_OK)
        st = fxd_mapw_finish(&w);
    if (st != FXD_OK) {
        free(mem);
        return st;
    }
    *out = mem;
    *out_len = end;
    return FXD_OK;
}

/* ---- From a coordinate function --------------------------------------------- */

fxd_mesh_opts fxd_mesh_opts_default(void)
{
    fxd_mesh_opts o;
    memset(&o, 0, sizeof o);
    o.frac_bits = 8;
    o.tolerance = 0.1;
    o.step = 0;
    o.siting = FXD_SITING_NONE;
    o.vertex_format = 0;
    o.text = NULL;
    o.vertex_fn = NULL;
    o.vertex_ctx = NULL;
    return o;
}

/* One plane: its exact mapping at every pixel, validity, spans, and the
 * vertices of the step being tried. */
typedef struct mplane {
    uint32_t w, h, sw, sh;
    int chroma;
    double ox, oy;           /* chroma site offset, luma pixels */
    unsigned ky;             /* luma rows a chroma row: 2 (4:2:0), 1 (4:2:2) */
    uint8_t *valid;          /* w x h */
    double *pos;             /* w x h x 2: exact position, clamped as a dense map does */
    uint32_t *span_count;    /* h */
    uint32_t *spans;         /* pairs */
    uint64_t nvalid;
    uint32_t nspans;
    int32_t *vert;           /* vertices of the current step */
    uint32_t extrapolated;
    fxd_mesh_plane_desc desc;
} mplane;

static void free_plane(mplane *m)
{
    free(m->valid);
    free(m->pos);
    free(m->span_count);
    free(m->spans);
    free(m->vert);
    memset(m, 0, sizeof *m);
}

/* The model at output site (u, v) of the plane, mapped onto the plane's
 * source (chroma: luma site (2u + ox, ky v + oy), source ((sx - ox)/2,
 * (sy - oy)/ky)). */
static int model_at(const mplane *m, fxd_coord_fn fn, void *ctx, double u, double v,
                    double *sx, double *sy)
{
    if (m->chroma) {
        u = 2.0 * u + m->ox;
        v = (double)m->ky * v + m->oy;
    }
    if (fn(ctx, u, v, sx, sy) != 1 || !isfinite(*sx) || !isfinite(*sy))
        return 0;
    if (m->chroma) {
        *sx = (*sx - m->ox) / 2;
        *sy = (*sy - m->oy) / m->ky;
    }
    return 1;
}

/* Validity exactly as fxd_mapgen_build decides it; spans from it. */
static int exact_plane(mplane *m, fxd_coord_fn fn, void *ctx, unsigned F)
{
    const size_t n = (size_t)m->w * m->h;
    const double xhi = (double)(m->sw - 1u) - ldexp(1.0, -(int)F);
    const double yhi = (double)(m->sh - 1u) - ldexp(1.0, -(int)F);
    uint32_t x, y, ns = 0, cap = 0;

    m->valid = malloc(n);
    m->pos = malloc(n * 2u * sizeof *m->pos);
    m->span_count = calloc(m->h, sizeof *m->span_count);
    if (m->valid == NULL || m->pos == NULL || m->span_count == NULL)
        return FXD_E_NOMEM;
    for (y = 0; y < m->h; y++) {
        int run = 0;
        for (x = 0; x < m->w; x++) {
            size_t k = (size_t)y * m->w + x;
            double sx = 0, sy = 0;
            uint32_t q;
            int ok = model_at(m, fn, ctx, x, y, &sx, &sy) &&
                     fxd_quantize_coord(sx, m->sw, F, &q) && fxd_quantize_coord(sy, m->sh, F, &q);
            m->valid[k] = (uint8_t)ok;
            m->pos[2u * k] = ok ? fmin(fmax(sx, 0.0), xhi) : 0.0;
            m->pos[2u * k + 1u] = ok ? fmin(fmax(sy, 0.0), yhi) : 0.0;
            if (ok && !run) { /* a span starts */
                if (ns + 1u > cap) {
                    uint32_t nc = cap ? 2u * cap : 1024u;
                    uint32_t *np = realloc(m->spans, (size_t)nc * 2u * sizeof *np);
                    if (np == NULL)
                        return FXD_E_NOMEM;
                    m->spans = np;
                    cap = nc;
                }
                m->spans[2u * ns] = x;
                m->span_count[y]++;
            }
            if (!ok && run)
                m->spans[2u * ns++ + 1u] = x;
            run = ok;
            m->nvalid += (uint64_t)ok;
        }
        if (run)
            m->spans[2u * ns++ + 1u] = m->w;
    }
    m->nspans = ns;
    return FXD_OK;
}

/* Fill the vertices the model has no value for from known neighbours, a
 * ring at a time: the mean of the linear extrapolations 2 v1 - v2 along
 * the four grid directions where both v1 and v2 are known, else the mean
 * of the known direct neighbours. `gen` is 0 for model values, -1 for
 * unknown, and the pass number that filled a vertex. */
static void extrapolate(double *val, int *gen, uint32_t gw, uint32_t gh)
{
    static const int dir[4][2] = { { -1, 0 }, { 1, 0 }, { 0, -1 }, { 0, 1 } };
    int pass;
    for (pass = 1;; pass++) {
        uint32_t i, j, filled = 0, missing = 0;
        for (j = 0; j < gh; j++) {
            for (i = 0; i < gw; i++) {
                size_t k = (size_t)j * gw + i;
                double lin[2] = { 0, 0 }, con[2] = { 0, 0 };
                unsigned nl = 0, nc = 0, d;
                if (gen[k] >= 0)
                    continue;
                missing++;
                for (d = 0; d < 4u; d++) {
                    long i1 = (long)i + dir[d][0], j1 = (long)j + dir[d][1];
                    long i2 = i1 + dir[d][0], j2 = j1 + dir[d][1];
                    size_t k1, k2;
                    if (i1 < 0 || j1 < 0 || i1 >= (long)gw || j1 >= (long)gh)
                        continue;
                    k1 = (size_t)j1 * gw + (size_t)i1;
                    if (gen[k1] < 0 || gen[k1] >= pass)
                        continue;
                    if (i2 >= 0 && j2 >= 0 && i2 < (long)gw && j2 < (long)gh &&
                        gen[k2 = (size_t)j2 * gw + (size_t)i2] >= 0 && gen[k2] < pass) {
                        lin[0] += 2 * val[2u * k1] - val[2u * k2];
                        lin[1] += 2 * val[2u * k1 + 1u] - val[2u * k2 + 1u];
                        nl++;
                    } else {
                        con[0] += val[2u * k1];
                        con[1] += val[2u * k1 + 1u];
                        nc++;
                    }
                }
                if (nl > 0u) {
                    val[2u * k] = lin[0] / nl;
                    val[2u * k + 1u] = lin[1] / nl;
                } else if (nc > 0u) {
                    val[2u * k] = con[0] / nc;
                    val[2u * k + 1u] = con[1] / nc;
                } else {
                    continue;
                }
                gen[k] = pass;
                filled++;
            }
        }
        if (missing == 0u || filled == 0u)
            break;
    }
}

/* Vertices of step s, rounded to Q.F and kept inside the mesh range. */
static int make_vertices(mplane *m, unsigned s, unsigned F, fxd_coord_fn vfn, void *vctx,
                         unsigned want_fmt)
{
    const uint32_t gw = grid_dim(m->w, s), gh = grid_dim(m->h, s);
    const size_t nv = (size_t)gw * gh;
    const double lim = ldexp(1.0, (int)(FXD_MESH_RANGE_BITS + F));
    double *val = malloc(nv * 2u * sizeof *val);
    int *gen = malloc(nv * sizeof *gen);
    uint32_t i, j, known = 0;
    int fits16 = 1;
    size_t k;

    free(m->vert);
    m->vert = malloc(nv * 2u * sizeof *m->vert);
    if (val == NULL || gen == NULL || m->vert == NULL) {
        free(val);
        free(gen);
        return FXD_E_NOMEM;
    }
    for (j = 0; j < gh; j++) {
        for (i = 0; i < gw; i++) {
            k = (size_t)j * gw + i;
            gen[k] = model_at(m, vfn, vctx, (double)(i << s), (double)(j << s), &val[2u * k],
                              &val[2u * k + 1u])
                         ? 0
                         : -1;
            known += gen[k] == 0;
        }
    }
    m->extrapolated = (uint32_t)(nv - known);
    if (known == 0u) { /* no model value anywhere: the source centre */
        for (k = 0; k < nv; k++) {
            val[2u * k] = (m->sw - 1) / 2.0;
            val[2u * k + 1u] = (m->sh - 1) / 2.0;
        }
    } else if (known < nv) {
        extrapolate(val, gen, gw, gh);
    }
    for (k = 0; k < 2u * nv; k++) {
        double q = round(ldexp(val[k], (int)F));
        if (!(q >= -lim)) /* also NaN */
            q = -lim;
        if (q > lim - 1)
            q = lim - 1;
        m->vert[k] = (int32_t)q;
        fits16 = fits16 && q >= -32768.0 && q <= 32767.0;
    }
    free(val);
    free(gen);
    m->desc.step = s;
    m->desc.vertex_format = want_fmt != 0u ? want_fmt
                            : fits16      ? (unsigned)FXD_EFMT_VERTEX_S16
                                          : (unsigned)FXD_EFMT_VERTEX_S24;
    m->desc.vertices = m->vert;
    m->desc.span_count = m->span_count;
    m->desc.spans = m->spans;
    if (want_fmt == FXD_EFMT_VERTEX_S16 && !fits16)
        return FXD_E_MODEL;
    return FXD_OK;
}

/* Worst and mean distance between the core's positions and the exact ones
 * over the plane's valid pixels. */
static int deviation(const fxd_map_plane *mp, const mplane *m, double *worst, double *mean)
{
    uint32_t *qx = malloc((size_t)m->w * sizeof *qx), *qy = malloc((size_t)m->w * sizeof *qy);
    const double unit = ldexp(1.0, -(int)mp->frac_bits);
    double sum = 0, mx = 0;
    uint32_t x, y;
    if (qx == NULL || qy == NULL) {
        free(qx);
        free(qy);
        return FXD_E_NOMEM;
    }
    for (y = 0; y < m->h; y++) {
        const uint8_t *v = m->valid + (size_t)y * m->w;
        const double *p = m->pos + (size_t)y * m->w * 2u;
        if (fxd_mesh_positions(mp, y, 0, m->w, qx, qy) != FXD_OK)
            break;
        for (x = 0; x < m->w; x++) {
            double dx, dy, d;
            if (!v[x])
                continue;
            dx = qx[x] * unit - p[2u * x];
            dy = qy[x] * unit - p[2u * x + 1u];
            d = sqrt(dx * dx + dy * dy);
            sum += d;
            if (d > mx)
                mx = d;
        }
    }
    free(qx);
    free(qy);
    *worst = mx;
    *mean = m->nvalid > 0u ? sum / (double)m->nvalid : 0.0;
    return FXD_OK;
}

/* Size of the dense coordinate map fxd_mapgen_build writes for the same
 * sizes, F, siting and text (its automatic entry format: u16 where it
 * holds the source plane, else u24), as the writer lays it out; 0 if it
 * cannot be written. */
static uint64_t dense_size(uint32_t ow, uint32_t oh, uint32_t sw, uint32_t sh, unsigned F,
                           fxd_chroma_siting siting, const char *text, size_t text_len)
{
    fxd_map_writer w;
    unsigned np = siting != FXD_SITING_NONE ? 2u : 1u, p;
    size_t size = 0;
    int st = fxd_mapw_init(&w, ow, oh, sw, sh, siting);
    for (p = 0; p < np && st == FXD_OK; p++) {
        const unsigned plane = p ? siting_plane(siting) : FXD_PLANE_FULL;
        if (fxd_mapw_add_dense(&w, plane, FXD_EFMT_COORD_U16, F) != FXD_OK)
            st = fxd_mapw_add_dense(&w, plane, FXD_EFMT_COORD_U24, F);
    }
    if (st == FXD_OK && text_len > 0u)
        st = fxd_mapw_add_text(&w, text, text_len);
    if (st == FXD_OK)
        st = fxd_mapw_size(&w, &size);
    return st == FXD_OK ? size : 0u;
}

int fxd_mapgen_mesh(uint32_t out_w, uint32_t out_h, uint32_t src_w, uint32_t src_h,
                    fxd_coord_fn fn, void *ctx, const fxd_mesh_opts *opts,
                    uint8_t **out, size_t *out_len, fxd_mesh_stats *stats)
{
    fxd_mesh_opts o = opts != NULL ? *opts : fxd_mesh_opts_default();
    fxd_coord_fn vfn = o.vertex_fn != NULL ? o.vertex_fn : fn;
    void *vctx = o.vertex_fn != NULL ? o.vertex_ctx : ctx;
    fxd_mesh_stats st_local, *S = stats != NULL ? stats : &st_local;
    mplane pl[2];
    unsigned np, p;
    size_t text_len = 0;
    int st = FXD_OK;

    if (out == NULL || out_len == NULL || fn == NULL)
        return FXD_E_ARG;
    *out = NULL;
    *out_len = 0;
    memset(S, 0, sizeof *S);
    memset(pl, 0, sizeof pl);
    if (o.frac_bits < FXD_FRAC_MIN || o.frac_bits > FXD_FRAC_MAX ||
        (o.step != 0u && (o.step < FXD_MESH_STEP_MIN || o.step > FXD_MESH_STEP_MAX)) ||
        !(o.tolerance >= 0) || !siting_valid(o.siting) ||
        (o.vertex_format != 0u && o.vertex_format != FXD_EFMT_VERTEX_S16 &&
         o.vertex_format != FXD_EFMT_VERTEX_S24) ||
        !text_ok(o.text, &text_len) || out_w == 0u || out_h == 0u || out_w > FXD_MAX_DIM ||
        out_h > FXD_MAX_DIM || src_w < 2u || src_h < 2u || src_w > FXD_MAX_DIM ||
        src_h > FXD_MAX_DIM)
        return FXD_E_ARG;
    np = o.siting != FXD_SITING_NONE ? 2u : 1u;
    if (np == 2u && (half_up(src_w) < 2u || (siting_ky(o.siting) == 2u && half_up(src_h) < 2u)))
        return FXD_E_ARG;

    S->planes = np;
    S->within_tolerance = 1;
    for (p = 0; p < np && st == FXD_OK; p++) {
        mplane *m = &pl[p];
        fxd_mesh_plane_stats *ps = &S->plane[p];
        unsigned s, lo = o.step ? o.step : FXD_MESH_STEP_MIN, hi = o.step ? o.step : FXD_MESH_STEP_MAX;
        m->chroma = p == 1u;
        m->ky = p ? siting_ky(o.siting) : 1u;
        m->w = p ? half_up(out_w) : out_w;
        m->h = m->ky == 2u ? half_up(out_h) : out_h;
        m->sw = p ? half_up(src_w) : src_w;
        m->sh = m->ky == 2u ? half_up(src_h) : src_h;
        if (m->chroma)
            siting_offset(o.siting, &m->ox, &m->oy);
        if ((st = exact_plane(m, fn, ctx, o.frac_bits)) != FXD_OK)
            break;
        for (s = 0; s <= FXD_MESH_STEP_MAX; s++)
            ps->dev_by_step[s] = -1;
        /* The largest s within the tolerance: try from the top. */
        for (s = hi; s >= lo; s--) {
            uint8_t *buf = NULL;
            size_t len = 0;
            fxd_map map;
            double worst = 0, mean = 0;
            if ((st = make_vertices(m, s, o.frac_bits, vfn, vctx, o.vertex_format)) != FXD_OK)
                break;
            st = fxd_mesh_write(out_w, out_h, src_w, src_h, o.frac_bits,
                                p ? o.siting : FXD_SITING_NONE, &pl[0].desc,
                                p ? &m->desc : NULL, NULL, &buf, &len);
            if (st == FXD_OK && (st = fxd_map_open(&map, buf, len)) != FXD_OK)
                st = FXD_E_ARG; /* cannot happen: the writer checks what the reader does */
            if (st == FXD_OK)
                st = deviation(p ? &map.chroma : &map.full, m, &worst, &mean);
            free(buf);
            if (st != FXD_OK)
                break;
            ps->dev_by_step[s] = worst;
            ps->step = s;
            ps->max_dev = worst;
            ps->mean_dev = mean;
            if (o.step != 0u || worst <= o.tolerance)
                break;
            if (s == lo) {
                S->within_tolerance = 0;
                break;
            }
        }
        if (st != FXD_OK)
            break;
        ps->grid_width = grid_dim(m->w, ps->step);
        ps->grid_height = grid_dim(m->h, ps->step);
        ps->vertex_format = m->desc.vertex_format;
        ps->extrapolated = m->extrapolated;
        ps->valid = m->nvalid;
        ps->spans = m->nspans;
    }

    if (st == FXD_OK)
        st = fxd_mesh_write(out_w, out_h, src_w, src_h, o.frac_bits, o.siting, &pl[0].desc,
                            np == 2u ? &pl[1].desc : NULL, o.text, out, out_len);
    if (st == FXD_OK) {
        fxd_map map;
        fxd_map_section sec;
        uint32_t k;
        if (fxd_map_open(&map, *out, *out_len) == FXD_OK) {
            for (k = 0; k < map.section_count; k++) {
                if (fxd_map_section_get(&map, k, &sec) != FXD_OK || sec.plane > 1u)
                    continue;
                if (sec.type == FXD_SECT_MESH)
                    S->plane[sec.plane].mesh_bytes = sec.size;
                else if (sec.type == FXD_SECT_SPANS)
                    S->plane[sec.plane].span_bytes = sec.size;
            }
            S->plane[0].span_list = map.full.span_list_len;
            S->plane[1].span_list = map.chroma.span_list_len;
        }
        S->bytes = *out_len;
        S->dense_bytes = (size_t)dense_size(out_w, out_h, src_w, src_h, o.frac_bits, o.siting,
                                            o.text, text_len);
    }
    free_plane(&pl[0]);
    free_plane(&pl[1]);
    return st;
}

/* ---- Lens and view ------------------------------------------------------- */

/* The view's ray through the lens, inside the field, wherever it lands. */
static int lens_view_vertex(void *ctx, double u, double v, double *sx, double *sy)
{
    const fxd_lens_view *lv = (const fxd_lens_view *)ctx;
    double ray[3];
    return fxd_view_ray(lv->view, u, v, ray) && fxd_lens_project(lv->lens, ray, sx, sy);
}

int fxd_mapgen_mesh_lens(const fxd_lens *lens, const fxd_view *view,
                         const fxd_mesh_opts *opts, uint8_t **out, size_t *out_len,
                         fxd_mesh_stats *stats)
{
    fxd_mesh_opts o = opts != NULL ? *opts : fxd_mesh_opts_default();
    fxd_lens_view lv;
    if (lens == NULL || view == NULL)
        return FXD_E_ARG;
    lv.lens = lens;
    lv.view = view;
    o.vertex_fn = lens_view_vertex;
    o.vertex_ctx = &lv;
    return fxd_mapgen_mesh(view->width, view->height, lens->width, lens->height,
                           fxd_lens_view_coord, &lv, &o, out, out_len, stats);
}
