/*
 * remap.c - the core's public remap API (remap.h, plan.h), argument checks
 * first: the plan (fxd_plan_init checks a map against a format and
 * strides once, binds the kernels plan.c offers, builds the slice table
 * and chooses the traversal), its runs over a frame, a line buffer or a
 * ring, and the calls that take no plan (fxd_remap, fxd_remap_frame,
 * fxd_remap_plane_u8: the process default's kernels bound for one call).
 * The frame walk every entry point shares is here too: which map plane
 * runs on which image plane, in which layout, over which rows or blocks.
 *
 * Calls down only: plan.c for dense rows, mesh.c for mesh planes, tile.c
 * for the window path and the footprints of the slice table.
 */
#include "fxdewarp/plan.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"
#include "remap_internal.h"

/* Packed 4:2:2 (YUYV, UYVY), which a build without it (FXD_NO_422,
 * config.h) refuses in check_format, so none of its paths is compiled. */
#define IS_422(fmt) (!FXD_NO_422 && fxd_pixfmt_is_422(fmt))

void fxdi_run_plane(const fxdi_kernels *k, const fxd_map_plane *mp, unsigned nch, unsigned lane,
                    const uint8_t *src, size_t ss, uint8_t *dst, size_t ds, const uint8_t *fill,
                    const fxd_rect *o)
{
    uint32_t y;
#if FXD_SMALL_CODE
    const fxd_map_plane *part = mp; /* whole rows */
    const size_t at = 0, dat = 0;
#else
    const unsigned px = lane == 0u ? nch : (lane - 1u) >> 1 ? 4u : 2u;
    const size_t at = (size_t)o->x * mp->entry_size, dat = (size_t)o->x * px;
    fxd_map_plane sub = *mp; /* o->w entries of a row, from o->x */
    const fxd_map_plane *part = &sub;
    sub.width = o->w;
#endif
#if !FXD_NO_MESH
    if (mp->type == FXD_SECT_MESH) { /* mesh.c: positions from the vertex grid */
        fxdi_mesh_run(k, mp, nch, lane, src, ss, dst, ds, fill, o, 0, mp->src_height);
        return;
    }
#endif
    for (y = o->y; y < o->y + o->h; y++)
        fxdi_row(k, part, mp->entries + (size_t)y * mp->row_bytes + at, src, ss,
                 dst + (size_t)y * ds + dat, nch, lane, fill);
}

/* Where plane p of a frame of format fmt runs (fxdi_plan_rows): the
 * image plane, the layout, the map plane and its output rows [a, b) for
 * the band [y0, y1). Packed 4:2:2 is two lanes of image plane 0
 * (remap_internal.h, L = 2 uv + off): YUYV Y at +0, U V at +1 +3; UYVY U V
 * at +0 +2, Y at +1. Every other format: image plane p through map plane
 * min(p, 1), 4:2:0 chroma rows [ceil(y0/2), ceil(y1/2)) (bands that
 * partition the luma rows partition the chroma rows). */
typedef struct plane_run {
    const fxd_map_plane *mp;
    unsigned i, sub, nch, lane;
    uint32_t a, b;
} plane_run;

/* The number of plane runs of format fmt. */
static unsigned plane_runs(fxd_pixfmt fmt)
{
    return IS_422(fmt) ? 2u : fxd_pixfmt_planes(fmt);
}

static void plane_at(const fxd_map *map, fxd_pixfmt fmt, unsigned p, uint32_t y0, uint32_t y1,
                     plane_run *r)
{
    const unsigned packed = IS_422(fmt) ? 1u : 0u;
    const unsigned yo = fmt == FXD_PIX_UYVY ? 1u : 0u;
    r->i = packed ? 0u : p;
    r->sub = p != 0u && !packed;
    r->lane = packed ? 1u + 2u * p + (p != 0u ? 1u - yo : yo) : 0u;
    r->nch = packed ? 1u : fxd_pixfmt_plane_bpp(fmt, p);
    r->mp = p != 0u ? &map->chroma : &map->full;
    r->a = r->sub ? y0 / 2u + (y0 & 1u) : y0;
    r->b = r->sub ? y1 / 2u + (y1 & 1u) : y1;
}

void fxdi_plan_rows(const fxdi_kernels *k, const fxd_map *map, const fxd_const_image *src,
                    const fxd_image *dst, const uint8_t *fill, uint32_t y0, uint32_t y1,
                    const fxdi_window *w, uint32_t bw, uint32_t bh)
{
    const unsigned n = plane_runs(src->fmt);
    unsigned p;
    for (p = 0; p < n; p++) {
        plane_run r;
        fxd_rect o, h;
        fxdi_ring g;
        const uint8_t *base;
        plane_at(map, src->fmt, p, y0, y1, &r);
        if (r.a >= r.b)
            continue;
        if (w == NULL && FXD_SMALL_CODE) { /* whole rows */
            (void)bh;
            o.x = 0;
            o.w = r.mp->width;
            o.y = r.a;
            o.h = r.b - r.a;
            fxdi_run_plane(k, r.mp, r.nch, r.lane, src->data[r.i], src->stride[r.i],
                           dst->data[r.i], dst->stride[r.i], fill + p, &o);
            continue;
        }
        if (w == NULL) {
            /* blocks (chroma planes: half as wide, 4:2:0 half as tall) or whole rows */
            const uint32_t pw = r.mp->width, bx = bw == 0u ? pw : p != 0u ? bw / 2u : bw;
            const uint32_t by = bw == 0u ? r.b - r.a : r.sub ? bh / 2u : bh;
            for (o.y = r.a; o.y < r.b; o.y += o.h) {
                o.h = r.b - o.y < by ? r.b - o.y : by;
                for (o.x = 0; o.x < pw; o.x += o.w) {
                    o.w = pw - o.x < bx ? pw - o.x : bx;
                    fxdi_run_plane(k, r.mp, r.nch, r.lane, src->data[r.i], src->stride[r.i],
                                   dst->data[r.i], dst->stride[r.i], fill + p, &o);
                }
            }
            continue;
        }
#if FXD_NO_SLICE
        (void)h;
        (void)g;
        (void)base;
#else
        o.x = h.x = 0;
        o.w = r.mp->width;
        h.w = r.mp->src_width;
        o.y = r.a;
        o.h = r.b - r.a;
        h.y = r.sub ? w->first / 2u : w->first;
        h.h = (r.sub ? w->last / 2u : w->last) - h.y + 1u;
        g.n = r.sub ? w->n / 2u : w->n;
        g.s = r.sub ? w->s / 2u : w->s;
        base = src->data[r.i];
        if (!FXD_SMALL_CODE && g.s != 0u && w->need[0] <= w->need[1]) {
            /* the rows the band reads, relative to the window's first */
            const uint32_t r0 = (r.sub ? w->need[0] / 2u : w->need[0]) - h.y;
            const uint32_t r1 = (r.sub ? w->need[1] / 2u : w->need[1]) - h.y, A = g.n - g.s;
            if (r1 < A) { /* all before the ring's end: a line buffer from ring row s */
                base += (size_t)g.s * src->stride[r.i];
                h.h = h.h < A ? h.h : A;
                g.s = 0;
            } else if (r0 >= A) { /* all after it: a line buffer from ring row 0 */
                h.y += A;
                h.h -= A;
                g.s = 0;
            }
        }
#if !FXD_NO_MESH
        if (!FXD_SMALL_CODE && r.mp->type == FXD_SECT_MESH && g.s == 0u)
            /* positions moved in the mesh path, where the fused kernels run */
            fxdi_mesh_run(k, r.mp, r.nch, r.lane, base, src->stride[r.i], dst->data[r.i],
                          dst->stride[r.i], fill + p, &o, h.y, h.h);
        else
#endif
            fxdi_tile_plane(k, r.mp, r.nch, r.lane, base, src->stride[r.i],
                            dst->data[r.i] + (size_t)r.a * dst->stride[r.i], dst->stride[r.i],
                            fill + p, &o, &h, &g);
#endif
    }
}

/* ---- The plan ------------------------------------------------------------------- */

/* Source rows [*lo, *hi] (full-plane rows) that output rows [y0, y1) of
 * plane mp read, widened to include them; `scale` 2 for a 4:2:0 chroma
 * plane (its rows are luma row pairs, and its output rows are [ceil(y0/2),
 * ceil(y1/2))), else 1. */
static void band_add(const fxd_map_plane *mp, unsigned scale, uint32_t y0, uint32_t y1,
                     uint32_t src_h, uint32_t *lo, uint32_t *hi)
{
    fxd_rect o, r;
    uint32_t a, b;
    if (scale == 2u) {
        y0 = y0 / 2u + (y0 & 1u);
        y1 = y1 / 2u + (y1 & 1u);
    }
    if (y0 >= y1 || y1 > mp->height)
        return;
    o.x = 0;
    o.w = mp->width;
    o.y = y0;
    o.h = y1 - y0;
    if (fxd_map_plane_footprint(mp, &o, &r) != FXD_OK || r.h == 0u)
        return;
    a = r.y * scale;
    b = (r.y + r.h) * scale - 1u;
    if (b >= src_h)
        b = src_h - 1u;
    if (a < *lo)
        *lo = a;
    if (b > *hi)
        *hi = b;
}

/* The map has what format fmt needs: FXD_OK or FXD_E_FORMAT
 * (FXD_E_UNSUPPORTED: a format this build leaves out). */
static int check_format(const fxd_map *map, fxd_pixfmt fmt)
{
    if (fxd_pixfmt_planes(fmt) == 0u)
        return FXD_E_FORMAT;
    if (FXD_NO_422 && fxd_pixfmt_is_422(fmt))
        return FXD_E_UNSUPPORTED; /* a build without packed 4:2:2 */
    if (fxd_pixfmt_is_420(fmt) &&
        (map->chroma.type == 0u || FXD_SITING_IS_422(map->chroma_siting)))
        return FXD_E_FORMAT;
    /* (fxd_map_open gives a 4:2:2 siting a ceil(W/2) x H plane-2 chroma map) */
    if (IS_422(fmt) &&
        (map->chroma.type == 0u || !FXD_SITING_IS_422(map->chroma_siting)))
        return FXD_E_FORMAT;
    return FXD_OK;
}

/* Strides of every plane of fmt at least a row's bytes: FXD_OK or
 * FXD_E_STRIDE. Packed 4:2:2: 4 bytes a chroma column, ceil(W/2) columns. */
static int check_strides(const fxd_map *map, fxd_pixfmt fmt, const size_t *ss, const size_t *ds)
{
    const int packed = IS_422(fmt);
    unsigned p, np = fxd_pixfmt_planes(fmt);
    for (p = 0; p < np; p++) {
        const fxd_map_plane *mp = p == 0u && !packed ? &map->full : &map->chroma;
        const size_t bpp = packed ? 4u : fxd_pixfmt_plane_bpp(fmt, p);
        if (ss[p] < (size_t)mp->src_width * bpp || ds[p] < (size_t)mp->width * bpp)
            return FXD_E_STRIDE;
    }
    return FXD_OK;
}

int fxdi_check_frame(const fxd_map *map, const fxd_const_image *src, const fxd_image *dst,
                     uint32_t y0, uint32_t y1, int window)
{
    unsigned p, np;
    int st;
    if (map == NULL || src == NULL || dst == NULL || map->full.type == 0u)
        return FXD_E_ARG;
    if (src->fmt != dst->fmt)
        return FXD_E_FORMAT;
    st = check_format(map, src->fmt);
    if (st != FXD_OK)
        return st;
    if (src->width != map->src_width || (!window && src->height != map->src_height) ||
        dst->width != map->out_width || dst->height != map->out_height)
        return FXD_E_SIZE;
    if (y0 >= y1 || y1 > map->out_height)
        return FXD_E_ARG;
    np = fxd_pixfmt_planes(src->fmt);
    for (p = 0; p < np; p++)
        if (src->data[p] == NULL || dst->data[p] == NULL)
            return FXD_E_ARG;
    return check_strides(map, src->fmt, src->stride, dst->stride);
}

int fxd_plan_init(fxd_plan *plan, const fxd_map *map, fxd_pixfmt fmt, const size_t *src_stride,
                  const size_t *dst_stride, fxd_kernel kernel)
{
    const fxdi_kernels *k;
    unsigned np, p;
    uint32_t b, span = 0;
    uint64_t rowbytes = 0;
    int st;

    if (plan == NULL || map == NULL || src_stride == NULL || dst_stride == NULL ||
        map->full.type == 0u)
        return FXD_E_ARG;
    st = check_format(map, fmt);
    if (st == FXD_OK)
        st = check_strides(map, fmt, src_stride, dst_stride);
    if (st != FXD_OK)
        return st;
    if ((unsigned)kernel > (unsigned)FXD_KERNEL_NEON) /* AUTO 0 ... NEON 4 */
        return FXD_E_ARG;
    k = fxdi_kernels_get(kernel);
    if (k == NULL)
        return FXD_E_UNSUPPORTED;
    np = fxd_pixfmt_planes(fmt);
    /* The SIMD kernels address rows with 16-bit multiply-adds: above
     * FXDI_SIMD_MAX_STRIDE bytes only the scalar kernel runs, and the plan
     * says so (AUTO binds it; an explicit SIMD kernel is refused). */
#if FXDI_HAVE_SSE2 || FXDI_HAVE_AVX2 || FXDI_HAVE_NEON
    for (p = 0; p < np; p++)
        if (k->id != FXD_KERNEL_SCALAR &&
            (src_stride[p] > FXDI_SIMD_MAX_STRIDE || dst_stride[p] > FXDI_SIMD_MAX_STRIDE)) {
            if (kernel != FXD_KERNEL_AUTO)
                return FXD_E_UNSUPPORTED;
            k = fxdi_kernels_get(FXD_KERNEL_SCALAR);
        }
#endif

    plan->map = map;
    plan->kernels = k;
    plan->fmt = fmt;
    plan->kernel = k->id;
    for (p = 0; p < FXD_MAX_PLANES; p++) {
        plan->src_stride[p] = p < np ? src_stride[p] : 0u;
        plan->dst_stride[p] = p < np ? dst_stride[p] : 0u;
    }
    plan->band_h = 1;
    while (plan->band_h * FXD_PLAN_BANDS < map->out_height)
        plan->band_h <<= 1;
    plan->nbands = (map->out_height + plan->band_h - 1u) / plan->band_h;
    for (b = 0; b < plan->nbands; b++) {
        const uint32_t y0 = b * plan->band_h;
        const uint32_t y1 = y0 + plan->band_h < map->out_height ? y0 + plan->band_h
                                                                : map->out_height;
        uint32_t lo = UINT32_MAX, hi = 0;
        band_add(&map->full, 1, y0, y1, map->src_height, &lo, &hi);
        if (np > 1u || IS_422(fmt))
            band_add(&map->chroma, fxd_pixfmt_is_420(fmt) ? 2u : 1u, y0, y1, map->src_height,
                     &lo, &hi);
        plan->band_first[b] = (uint16_t)(lo == UINT32_MAX ? 1u : lo);
        plan->band_last[b] = (uint16_t)(lo == UINT32_MAX ? 0u : hi);
        if (!FXD_SMALL_CODE && lo != UINT32_MAX && hi - lo + 1u > span)
            span = hi - lo + 1u;
    }
    /* The traversal: whole rows while the source rows a band reads fit
     * FXD_PLAN_CACHE bytes, else blocks (a small build: rows). */
    plan->block_w = plan->block_h = 0;
#if !FXD_SMALL_CODE
    for (p = 0; p < np; p++)
        rowbytes += src_stride[p];
    if ((uint64_t)span * rowbytes > FXD_PLAN_CACHE && map->out_width > FXD_PLAN_BLOCK_W) {
        plan->block_w = FXD_PLAN_BLOCK_W;
        plan->block_h = FXD_PLAN_BLOCK_H;
    }
#else
    (void)span;
    (void)rowbytes;
#endif
    return FXD_OK;
}

/* The checks of fxd_plan_run (w NULL) and of slice mode: src is the
 * whole source, or a buffer of `rows` rows holding source rows from
 * `first` on (w filled: a line buffer when ring is 0, a ring of `rows`
 * rows holding row y at y mod rows otherwise). */
static int plan_check(const fxd_plan *plan, const fxd_const_image *src, uint32_t first, int ring,
                      fxdi_window *w, const fxd_image *dst, uint32_t y0, uint32_t y1)
{
    const fxd_map *map;
    unsigned p;
    int st;
    if (plan == NULL || plan->map == NULL || src == NULL)
        return FXD_E_ARG;
    map = plan->map;
    if (src->fmt != plan->fmt)
        return FXD_E_FORMAT;
    if (w != NULL && (src->width != map->src_width || src->height == 0u ||
                      first >= map->src_height || (!ring && src->height > map->src_height - first)))
        return FXD_E_SIZE;
    st = fxdi_check_frame(map, src, dst, y0, y1, w != NULL);
    if (st != FXD_OK)
        return st;
    for (p = 0; p < FXD_MAX_PLANES; p++)
        if (plan->src_stride[p] != 0u &&
            (src->stride[p] != plan->src_stride[p] || dst->stride[p] != plan->dst_stride[p]))
            return FXD_E_STRIDE;
    if (w == NULL)
        return FXD_OK;
    /* a 4:2:0 buffer starts on a chroma row, and a 4:2:0 ring holds whole ones */
    if (fxd_pixfmt_is_420(plan->fmt) && ((first | (ring ? src->height : 0u)) & 1u) != 0u)
        return FXD_E_ARG;
    w->first = first;
    w->last = src->height - 1u < map->src_height - 1u - first ? first + src->height - 1u
                                                               : map->src_height - 1u;
    w->n = src->height;
    w->s = ring ? first % src->height : 0u;
    (void)fxd_plan_band_rows(plan, y0, y1, &w->need[0], &w->need[1]);
    if (w->need[0] <= w->need[1] && (w->need[0] < w->first || w->need[1] > w->last))
        return FXD_E_WINDOW;
    return FXD_OK;
}

/* Every plan run: the whole source (ring < 0), a line buffer (0) or a
 * ring (1). */
static int plan_go(const fxd_plan *plan, const fxd_const_image *src, uint32_t first, int ring,
                   const fxd_image *dst, const fxd_fill *fill, uint32_t y0, uint32_t y1)
{
    fxdi_window w;
    fxd_fill f;
    const int st = plan_check(plan, src, first, ring > 0, ring < 0 ? NULL : &w, dst, y0, y1);
    if (st != FXD_OK)
        return st;
    f = fill != NULL ? *fill : fxd_fill_default(plan->fmt);
    fxdi_plan_rows((const fxdi_kernels *)plan->kernels, plan->map, src, dst, f.v, y0, y1,
                   ring < 0 ? NULL : &w, plan->block_w, plan->block_h);
    return FXD_OK;
}

int fxd_plan_run(const fxd_plan *plan, const fxd_const_image *src, const fxd_image *dst,
                 const fxd_fill *fill, uint32_t y0, uint32_t y1)
{
    return plan_go(plan, src, 0, -1, dst, fill, y0, y1);
}

/* Slice mode: a line buffer (0) or a ring (1); FXD_E_UNSUPPORTED in a
 * build without it (FXD_NO_SLICE, config.h). */
static int slice_go(const fxd_plan *plan, const fxd_const_image *src, uint32_t first, int ring,
                    const fxd_image *dst, const fxd_fill *fill, uint32_t y0, uint32_t y1)
{
#if FXD_NO_SLICE
    (void)plan;
    (void)src;
    (void)first;
    (void)ring;
    (void)dst;
    (void)fill;
    (void)y0;
    (void)y1;
    return FXD_E_UNSUPPORTED;
#else
    return plan_go(plan, src, first, ring, dst, fill, y0, y1);
#endif
}

int fxd_plan_run_window(const fxd_plan *plan, const fxd_const_image *win, uint32_t first,
                        const fxd_image *dst, const fxd_fill *fill, uint32_t y0, uint32_t y1)
{
    return slice_go(plan, win, first, 0, dst, fill, y0, y1);
}

int fxd_plan_run_ring(const fxd_plan *plan, const fxd_const_image *ring, uint32_t first,
                      const fxd_image *dst, const fxd_fill *fill, uint32_t y0, uint32_t y1)
{
    return slice_go(plan, ring, first, 1, dst, fill, y0, y1);
}

int fxd_plan_band_rows(const fxd_plan *plan, uint32_t y0, uint32_t y1, uint32_t *first,
                       uint32_t *last)
{
    uint32_t b, lo = UINT32_MAX, hi = 0;
    if (plan == NULL || plan->map == NULL || first == NULL || last == NULL || y0 >= y1 ||
        y1 > plan->map->out_height)
        return FXD_E_ARG;
    for (b = y0 / plan->band_h; b <= (y1 - 1u) / plan->band_h; b++) {
        if (plan->band_first[b] > plan->band_last[b])
            continue;
        if (plan->band_first[b] < lo)
            lo = plan->band_first[b];
        if (plan->band_last[b] > hi)
            hi = plan->band_last[b];
    }
    *first = lo == UINT32_MAX ? 1u : lo;
    *last = lo == UINT32_MAX ? 0u : hi;
    return FXD_OK;
}

const char *fxd_plan_kernel_name(const fxd_plan *plan)
{
    return plan != NULL && plan->kernels != NULL ? ((const fxdi_kernels *)plan->kernels)->name
                                                 : "none";
}

/* ---- Without a plan -------------------------------------------------------- */

int fxd_remap_plane_u8(const fxd_map_plane *mp, unsigned nch,
                       const uint8_t *src, size_t src_stride,
                       uint8_t *dst, size_t dst_stride,
                       const uint8_t *fill, uint32_t y0, uint32_t y1)
{
    fxd_rect o;
    if (mp == NULL || mp->type == 0u || mp->entries == NULL || src == NULL || dst == NULL ||
        nch == 0u || nch > 4u)
        return FXD_E_ARG;
    if (src_stride < (size_t)mp->src_width * nch || dst_stride < (size_t)mp->width * nch)
        return FXD_E_STRIDE;
    if (fill == NULL || y0 >= y1 || y1 > mp->height)
        return FXD_E_ARG;
    o.x = 0;
    o.y = y0;
    o.w = mp->width;
    o.h = y1 - y0;
    fxdi_run_plane(fxdi_kernels_default(), mp, nch, 0, src, src_stride, dst, dst_stride, fill,
                   &o);
    return FXD_OK;
}

int fxd_remap(const fxd_map *map, const fxd_const_image *src, const fxd_image *dst,
              const fxd_fill *fill, uint32_t y0, uint32_t y1)
{
    fxd_fill f;
    int st = fxdi_check_frame(map, src, dst, y0, y1, 0);
    if (st != FXD_OK)
        return st;
    f = fill != NULL ? *fill : fxd_fill_default(src->fmt);
    fxdi_plan_rows(fxdi_kernels_default(), map, src, dst, f.v, y0, y1, NULL, 0, 0);
    return FXD_OK;
}

int fxd_remap_frame(const fxd_map *map, const fxd_const_image *src, const fxd_image *dst,
                    const fxd_fill *fill)
{
    if (map == NULL)
        return FXD_E_ARG;
    return fxd_remap(map, src, dst, fill, 0, map->out_height);
}
