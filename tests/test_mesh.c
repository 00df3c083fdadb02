/*
 * test_mesh.c - mesh maps (format v1.1).
 *
 * The core's mesh output is compared byte for byte with a dense COORD map
 * built from the same positions, which the test computes itself from the
 * vertices with the arithmetic of docs/mapfile.md in 64-bit signed
 * integers (floor division, no wrap-around): random vertices (some far
 * outside the frame, some at the range limits), random spans (several per
 * row, empty rows, full rows), every F, s and vertex format, every pixel
 * format, through every row kernel the build and CPU have. Then: row
 * bands, chunks, reads outside the source, one tampered
 * field per validation status, a lens mesh against the exact model, the
 * choice of s from the tolerance, the size on a 1080p view, the worked
 * example of docs/mapfile.md, and the API's argument checks.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/testutil.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/mesh.h"
#include "fxdewarp/model.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static uint32_t half_up(uint32_t n)
{
    return n / 2u + (n & 1u);
}

static uint32_t grid_dim(uint32_t n, unsigned s)
{
    return ((n + (1u << s) - 1u) >> s) + 1u;
}

/* ---- A mesh described by the test -------------------------------------- */

typedef struct tplane {
    uint32_t w, h, sw, sh, gw, gh;
    unsigned s, vfmt;
    int32_t *v;       /* gh x gw x (x, y), signed Q.F */
    uint32_t *cnt;    /* spans per row */
    uint32_t *spans;  /* pairs, as given to the writer (touching ones included) */
    uint8_t *valid;   /* w x h, what the spans say */
} tplane;

typedef struct tmesh {
    uint32_t ow, oh, sw, sh;
    unsigned F;
    fxd_chroma_siting siting;
    unsigned np;
    tplane p[2];
    uint8_t *buf;
    size_t len;
    fxd_map map;
} tmesh;

static int32_t vlimit(unsigned F)
{
    return (int32_t)1 << (FXD_MESH_RANGE_BITS + F);
}

/* Vertices: an affine map onto the source with jitter; with `wild`, some
 * vertices anywhere in the allowed range, some at its two limits. */
static void random_vertices(tplane *t, unsigned F, tu_rng *r, int wild, int32_t cap)
{
    const double sx = (double)t->sw / (double)t->w, sy = (double)t->sh / (double)t->h;
    const double ax = (0.3 + 1.5 * tu_rng_unit(r)) * sx, ay = (0.3 + 1.5 * tu_rng_unit(r)) * sy;
    const double bx = (tu_rng_unit(r) - 0.5) * 0.4 * sx, by = (tu_rng_unit(r) - 0.5) * 0.4 * sy;
    const double cx = (tu_rng_unit(r) - 0.3) * t->sw, cy = (tu_rng_unit(r) - 0.3) * t->sh;
    const double one = ldexp(1.0, (int)F);
    uint32_t i, j;
    for (j = 0; j < t->gh; j++) {
        for (i = 0; i < t->gw; i++) {
            double u = (double)(i << t->s), v = (double)(j << t->s);
            double x = ax * u + bx * v + cx + (tu_rng_unit(r) - 0.5) * 6.0;
            double y = by * u + ay * v + cy + (tu_rng_unit(r) - 0.5) * 6.0;
            int32_t *p = t->v + 2u * ((size_t)j * t->gw + i);
            double qx = round(x * one), qy = round(y * one);
            p[0] = (int32_t)fmax(fmin(qx, cap - 1.0), -(double)cap);
            p[1] = (int32_t)fmax(fmin(qy, cap - 1.0), -(double)cap);
            if (wild) {
                unsigned k = tu_rng_below(r, 20), c = tu_rng_below(r, 2);
                if (k == 0)
                    p[c] = -cap;
                else if (k == 1)
                    p[c] = cap - 1;
                else if (k == 2)
                    p[c] = (int32_t)((int64_t)tu_rng_below(r, 2u * (uint32_t)cap) - cap);
            }
        }
    }
}

/* Spans of a row: full, empty, or a random run of spans, touching ones
 * sometimes (the writer merges them). */
static void random_spans(tplane *t, tu_rng *r, uint32_t *cap_spans)
{
    uint32_t y, n = 0, cap = 64;
    t->spans = malloc(cap * 2u * sizeof *t->spans);
    t->cnt = calloc(t->h, sizeof *t->cnt);
    t->valid = calloc((size_t)t->w * t->h, 1);
    assert_non_null(t->spans);
    for (y = 0; y < t->h; y++) {
        unsigned mode = tu_rng_below(r, 8);
        uint32_t x = 0;
        for (;;) {
            uint32_t x0, x1;
            if (mode == 0) { /* empty */
                break;
            } else if (mode == 1) { /* full */
                if (x > 0)
                    break;
                x0 = 0;
                x1 = t->w;
            } else {
                x0 = x + (tu_rng_below(r, 4) == 0 ? 0u : tu_rng_below(r, t->w / 3u + 2u));
                if (x0 >= t->w)
                    break;
                x1 = x0 + 1u + tu_rng_below(r, t->w / 2u + 1u);
                if (x1 > t->w)
                    x1 = t->w;
            }
            if (n == cap) {
                cap *= 2;
                t->spans = realloc(t->spans, cap * 2u * sizeof *t->spans);
                assert_non_null(t->spans);
            }
            t->spans[2u * n] = x0;
            t->spans[2u * n + 1u] = x1;
            memset(t->valid + (size_t)y * t->w + x0, 1, x1 - x0);
            n++;
            t->cnt[y]++;
            x = x1;
            if (x >= t->w)
                break;
        }
    }
    *cap_spans = n;
}

static void free_tplane(tplane *t)
{
    free(t->v);
    free(t->cnt);
    free(t->spans);
    free(t->valid);
    memset(t, 0, sizeof *t);
}

static void free_tmesh(tmesh *m)
{
    free_tplane(&m->p[0]);
    free_tplane(&m->p[1]);
    free(m->buf);
    m->buf = NULL;
}

/* A random mesh map: sizes, F, s per plane, vertex format, spans. */
static void make_random_mesh(tmesh *m, tu_rng *r, int chroma, int wild)
{
    fxd_mesh_plane_desc d[2];
    unsigned p;
    int small = tu_rng_below(r, 3) == 0; /* a case for s16 vertices */
    int st;
    memset(m, 0, sizeof *m);
    m->F = small ? 5u : FXD_FRAC_MIN + tu_rng_below(r, 4);
    m->ow = 1u + tu_rng_below(r, 150);
    m->oh = 1u + tu_rng_below(r, 80);
    m->sw = (chroma ? 3u : 2u) + tu_rng_below(r, small ? 120u : 300u);
    m->sh = (chroma ? 3u : 2u) + tu_rng_below(r, small ? 120u : 300u);
    m->siting = chroma ? (fxd_chroma_siting)(1u + tu_rng_below(r, 3)) : FXD_SITING_NONE;
    m->np = chroma ? 2u : 1u;
    for (p = 0; p < m->np; p++) {
        tplane *t = &m->p[p];
        uint32_t ns;
        int32_t cap = small ? 32767 + 1 : vlimit(m->F);
        t->w = p ? half_up(m->ow) : m->ow;
        t->h = p ? half_up(m->oh) : m->oh;
        t->sw = p ? half_up(m->sw) : m->sw;
        t->sh = p ? half_up(m->sh) : m->sh;
        t->s = FXD_MESH_STEP_MIN + tu_rng_below(r, 5);
        t->gw = grid_dim(t->w, t->s);
        t->gh = grid_dim(t->h, t->s);
        t->vfmt = small ? FXD_EFMT_VERTEX_S16 : FXD_EFMT_VERTEX_S24;
        t->v = malloc((size_t)t->gw * t->gh * 2u * sizeof *t->v);
        assert_non_null(t->v);
        random_vertices(t, m->F, r, wild, cap);
        random_spans(t, r, &ns);
        d[p].step = t->s;
        d[p].vertex_format = t->vfmt;
        d[p].vertices = t->v;
        d[p].span_count = t->cnt;
        d[p].spans = t->spans;
    }
    st = fxd_mesh_write(m->ow, m->oh, m->sw, m->sh, m->F, m->siting, &d[0],
                        chroma ? &d[1] : NULL, "made: test_mesh\n", &m->buf, &m->len);
    assert_int_equal(st, FXD_OK);
    st = fxd_map_open(&m->map, m->buf, m->len);
    if (st != FXD_OK)
        print_error("fxd_map_open: %s (%d)\n", fxd_status_str(st), st);
    assert_int_equal(st, FXD_OK);
}

/* ---- The reference: positions from the vertices, in 64 bits ------------- */

static int64_t floor_shift(int64_t v, unsigned k) /* floor(v / 2^k) */
{
    return v >= 0 ? v >> k : -((-v + ((int64_t)1 << k) - 1) >> k);
}

/* docs/mapfile.md, "Mesh arithmetic": coordinate c (0 x, 1 y) of pixel (x, y). */
static uint32_t ref_coord(const tplane *t, unsigned F, uint32_t x, uint32_t y, unsigned c)
{
    const unsigned s = t->s, h = 2u * s < 15u - F ? 2u * s : 15u - F, r = 2u * s - h;
    const int64_t S = (int64_t)1 << s, a = x & (S - 1), b = y & (S - 1);
    const uint32_t i = x >> s, j = y >> s;
    const int64_t top = ((int64_t)((c ? t->sh : t->sw) - 1u) << F) - 1;
#define VX(ii, jj) ((int64_t)t->v[2u * ((size_t)(jj) * t->gw + (ii)) + c])
    int64_t l0 = VX(i, j) * (S - b) + VX(i, j + 1u) * b;
    int64_t l1 = VX(i + 1u, j) * (S - b) + VX(i + 1u, j + 1u) * b;
#undef VX
    int64_t p, q;
    if (r > 0u) {
        l0 = floor_shift(l0 + ((int64_t)1 << (r - 1u)), r);
        l1 = floor_shift(l1 + ((int64_t)1 << (r - 1u)), r);
    }
    p = l0 * (S - a) + l1 * a;
    q = floor_shift(p + ((int64_t)1 << (h - 1u)), h);
    return (uint32_t)(q < 0 ? 0 : q > top ? top : q);
}

typedef struct ref_ctx {
    const tplane *t;
    unsigned F;
} ref_ctx;

/* The reference positions as a coordinate function: exactly q / 2^F, so the
 * dense writer quantises each back to q. */
static int ref_fn(void *ctx, double u, double v, double *sx, double *sy)
{
    const ref_ctx *rc = ctx;
    uint32_t x = (uint32_t)u, y = (uint32_t)v;
    if (!rc->t->valid[(size_t)y * rc->t->w + x])
        return 0;
    *sx = ldexp((double)ref_coord(rc->t, rc->F, x, y, 0), -(int)rc->F);
    *sy = ldexp((double)ref_coord(rc->t, rc->F, x, y, 1), -(int)rc->F);
    return 1;
}

/* A dense map of one plane (as a full-resolution plane of its own size). */
static uint8_t *dense_of_plane(const tplane *t, unsigned F, fxd_map *dm)
{
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    ref_ctx rc;
    uint8_t *buf = NULL;
    size_t len = 0;
    rc.t = t;
    rc.F = F;
    o.frac_bits = F;
    assert_int_equal(fxd_mapgen_build(t->w, t->h, t->sw, t->sh, ref_fn, &rc, &o, &buf, &len),
                     FXD_OK);
    assert_int_equal(fxd_map_open(dm, buf, len), FXD_OK);
    return buf;
}

/* Expected image: each plane through its dense reference map. */
static void expected_image(const tmesh *m, const fxd_const_image *src, const fxd_image *dst,
                           const fxd_fill *fill)
{
    fxd_map dm[2];
    uint8_t *db[2] = { NULL, NULL };
    unsigned p, n = fxd_pixfmt_planes(src->fmt);
    for (p = 0; p < m->np; p++)
        db[p] = dense_of_plane(&m->p[p], m->F, &dm[p]);
    for (p = 0; p < n; p++) {
        const fxd_map *d = &dm[p == 0u ? 0 : 1];
        assert_int_equal(fxd_remap_plane_u8(&d->full, fxd_pixfmt_plane_bpp(src->fmt, p),
                                            src->data[p], src->stride[p], dst->data[p],
                                            dst->stride[p], fill->v + p, 0, d->full.height),
                         FXD_OK);
    }
    free(db[0]);
    free(db[1]);
}

/* ---- Tests ------------------------------------------------------------------ */

/* The core's positions are the reference's, chunk splits included. */
static void check_positions(const tmesh *m, tu_rng *r)
{
    unsigned p;
    for (p = 0; p < m->np; p++) {
        const tplane *t = &m->p[p];
        const fxd_map_plane *mp = p ? &m->map.chroma : &m->map.full;
        uint32_t *qx = malloc(t->w * sizeof *qx), *qy = malloc(t->w * sizeof *qy);
        uint32_t x, y;
        assert_int_equal(mp->type, FXD_SECT_MESH);
        assert_int_equal(mp->mesh_step, t->s);
        assert_int_equal(mp->grid_width, t->gw);
        assert_int_equal(mp->grid_height, t->gh);
        for (y = 0; y < t->h; y++) {
            uint32_t x0 = 0;
            /* the row in random pieces */
            while (x0 < t->w) {
                uint32_t n = 1u + tu_rng_below(r, t->w - x0);
                assert_int_equal(fxd_mesh_positions(mp, y, x0, n, qx + x0, qy + x0), FXD_OK);
                x0 += n;
            }
            for (x = 0; x < t->w; x++) {
                uint32_t ex = ref_coord(t, m->F, x, y, 0), ey = ref_coord(t, m->F, x, y, 1);
                if (qx[x] != ex || qy[x] != ey)
                    fail_msg("plane %u s %u F %u pixel (%u, %u): core (%u, %u), reference (%u, %u)",
                             p, t->s, m->F, x, y, qx[x], qy[x], ex, ey);
                /* the 2x2 block is inside the source plane */
                assert_true((qx[x] >> m->F) <= t->sw - 2u && (qy[x] >> m->F) <= t->sh - 2u);
            }
        }
        free(qx);
        free(qy);
    }
}

static const fxd_pixfmt all_formats[] = { FXD_PIX_GRAY8, FXD_PIX_RGB24, FXD_PIX_RGBA,
                                          FXD_PIX_NV12, FXD_PIX_I420 };

/* ---- The fused SIMD mesh kernels against the scalar path ------------------- */

/* One plane of n-channel pixels at an odd offset in an exactly sized
 * buffer (reads past it are AddressSanitizer's to catch). */
typedef struct fplane {
    uint8_t *mem, *p;
    size_t ss, len;
} fplane;

static void fplane_alloc(fplane *f, uint32_t w, uint32_t h, unsigned nch, size_t pad, unsigned off,
                         tu_rng *r)
{
    size_t i;
    f->ss = (size_t)w * nch + pad;
    f->len = off + (size_t)(h - 1u) * f->ss + (size_t)w * nch;
    f->mem = malloc(f->len);
    assert_non_null(f->mem);
    for (i = 0; i < f->len; i++)
        f->mem[i] = (uint8_t)tu_rng_u32(r);
    f->p = f->mem + off;
}

/* A one-plane mesh: F, s, vertex format given; sizes, vertices, spans
 * (holes, empty and full rows) random. */
static void make_fused_mesh(tmesh *m, tu_rng *r, unsigned F, unsigned s, unsigned vfmt, uint32_t ow,
                            uint32_t oh)
{
    fxd_mesh_plane_desc d;
    tplane *t = &m->p[0];
    /* s16 vertices span +-2^(15-F) pixels: sources within them */
    const uint32_t smax = vfmt == FXD_EFMT_VERTEX_S16 ? (F >= 7u ? 100u : 250u) : 400u;
    uint32_t ns;
    memset(m, 0, sizeof *m);
    m->F = F;
    m->ow = ow;
    m->oh = oh;
    m->sw = 2u + tu_rng_below(r, smax - 1u);
    m->sh = 2u + tu_rng_below(r, tu_rng_below(r, 4) == 0 ? 4u : smax - 1u);
    m->np = 1;
    t->w = ow;
    t->h = oh;
    t->sw = m->sw;
    t->sh = m->sh;
    t->s = s;
    t->gw = grid_dim(ow, s);
    t->gh = grid_dim(oh, s);
    t->vfmt = vfmt;
    t->v = malloc((size_t)t->gw * t->gh * 2u * sizeof *t->v);
    assert_non_null(t->v);
    if (tu_rng_below(r, 2) == 0) {
        random_vertices(t, F, r, tu_rng_below(r, 4) == 0,
                        vfmt == FXD_EFMT_VERTEX_S16 ? 32768 : vlimit(F));
    } else {
        /* every position inside the source, no clamp needed (the kernels'
         * fast paths): a sheared grid over [0.2, n - 1.2] with jitter */
        const double one = ldexp(1.0, (int)F), ux = (double)(t->gw - 1u) * (double)(1u << s);
        const double uy = (double)(t->gh - 1u) * (double)(1u << s) + 1.0;
        const double shx = 0.2 * tu_rng_unit(r), shy = 0.2 * tu_rng_unit(r) - 0.1;
        uint32_t i, j;
        for (j = 0; j < t->gh; j++) {
            for (i = 0; i < t->gw; i++) {
                const double u = (double)i * (double)(1u << s) / (ux + 1.0);
                const double v = (double)j * (double)(1u << s) / uy;
                const double x = 0.2 + ((double)m->sw - 1.4) * ((1.0 - shx) * u + shx * v) +
                                 0.2 * (tu_rng_unit(r) - 0.5);
                const double y = 0.2 + ((double)m->sh - 1.4) * (0.1 + 0.8 * v + shy * u) +
                                 0.2 * (tu_rng_unit(r) - 0.5);
                int32_t *p = t->v + 2u * ((size_t)j * t->gw + i);
                p[0] = (int32_t)floor(fmin(fmax(x, 0.0), (double)m->sw - 1.2) * one);
                p[1] = (int32_t)floor(fmin(fmax(y, 0.0), (double)m->sh - 1.2) * one);
            }
        }
    }
    random_spans(t, r, &ns);
    d.step = s;
    d.vertex_format = vfmt;
    d.vertices = t->v;
    d.span_count = t->cnt;
    d.spans = t->spans;
    assert_int_equal(fxd_mesh_write(ow, oh, m->sw, m->sh, F, FXD_SITING_NONE, &d, NULL,
                                    "made: test_mesh\n", &m->buf, &m->len),
                     FXD_OK);
    assert_int_equal(fxd_map_open(&m->map, m->buf, m->len), FXD_OK);
}

/*
 * Every SIMD kernel of the build and CPU (its fused mesh kernels, their
 * leading and trailing pixels on the chunked path) against
 * FXD_KERNEL_SCALAR, by memcmp of whole destination buffers (row pads
 * included): every F, s, vertex format and channel count, output widths
 * 1..67 and wider rows (several stretches, vertex rows ending mid-vector),
 * odd strides and offsets, random bands, spans with holes.
 */
static void test_fused_matches_scalar(void **state)
{
    static const fxd_kernel simd[] = { FXD_KERNEL_SSE2, FXD_KERNEL_AVX2, FXD_KERNEL_NEON };
    tu_rng r;
    unsigned iter, ran = 0;
    (void)state;
    tu_rng_seed(&r, 20261212);
    for (iter = 0; iter < 4u * 5u * 2u * 4u * 3u; iter++) {
        const unsigned F = 5u + iter % 4u, s = 2u + iter / 4u % 5u;
        const unsigned vfmt = iter / 20u % 2u ? FXD_EFMT_VERTEX_S24 : FXD_EFMT_VERTEX_S16;
        const unsigned nch = 1u + iter / 40u % 4u;
        const uint32_t ow = iter % 7u == 6u ? 68u + tu_rng_below(&r, 2400) : 1u + iter / 4u % 67u;
        const uint32_t oh = 1u + tu_rng_below(&r, 9);
        const uint8_t fill[4] = { 16, 128, 128, 255 };
        tmesh m;
        fplane src, ref, out;
        unsigned k;
        uint32_t y0, y1, y;
        make_fused_mesh(&m, &r, F, s, vfmt, ow, oh);
        fplane_alloc(&src, m.sw, m.sh, nch, tu_rng_below(&r, 5), 1u + tu_rng_below(&r, 3), &r);
        fplane_alloc(&ref, ow, oh, nch, 1u + tu_rng_below(&r, 3), tu_rng_below(&r, 2), &r);
        out.mem = malloc(ref.len);
        assert_non_null(out.mem);
        y0 = tu_rng_below(&r, oh);
        y1 = y0 + 1u + tu_rng_below(&r, oh - y0);
        assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_SCALAR), FXD_OK);
        assert_int_equal(fxd_remap_plane_u8(&m.map.full, nch, src.p, src.ss, ref.p, ref.ss, fill,
                                            y0, y1),
                         FXD_OK);
        for (k = 0; k < sizeof simd / sizeof simd[0]; k++) {
            if (fxd_remap_set_kernel(simd[k]) != FXD_OK)
                continue;
            /* the same starting bytes as the reference's buffer had */
            memcpy(out.mem, ref.mem, ref.len);
            for (y = y0; y < y1; y++) /* and the rows to write scrambled */
                memset(out.mem + (ref.p - ref.mem) + (size_t)y * ref.ss, 0x5A, (size_t)ow * nch);
            assert_int_equal(fxd_remap_plane_u8(&m.map.full, nch, src.p, src.ss,
                                                out.mem + (ref.p - ref.mem), ref.ss, fill, y0, y1),
                             FXD_OK);
            if (memcmp(out.mem, ref.mem, ref.len) != 0)
                fail_msg("%s: F %u s %u %s nch %u %ux%u from %ux%u, rows %u..%u: differs",
                         fxd_remap_kernel_name(), F, s, vfmt == FXD_EFMT_VERTEX_S16 ? "s16" : "s24",
                         nch, ow, oh, m.sw, m.sh, y0, y1);
            ran++;
        }
        free(src.mem);
        free(ref.mem);
        free(out.mem);
        free_tmesh(&m);
    }
    assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_AUTO), FXD_OK);
    if (ran == 0u)
        print_message("no SIMD kernel in this build: nothing compared\n");
}

static void test_matches_dense_reference(void **state)
{
    static const fxd_kernel kernels[] = { FXD_KERNEL_SCALAR, FXD_KERNEL_SSE2, FXD_KERNEL_AVX2,
                                          FXD_KERNEL_NEON };
    tu_rng r;
    unsigned k, kn;
    (void)state;
    tu_rng_seed(&r, 0x3E5F1u);
    for (k = 0; k < 80; k++) {
        fxd_pixfmt fmt = all_formats[k % 5u];
        int chroma = fxd_pixfmt_is_420(fmt);
        fxd_fill fill = { { 11, 22, 33, 44 } };
        tmesh m;
        tu_image src, got, want;
        fxd_const_image cs;
        make_random_mesh(&m, &r, chroma, k % 3u == 0u);
        check_positions(&m, &r);
        tu_image_alloc(&src, fmt, m.sw, m.sh, 7);
        tu_image_randomize(&src, &r);
        tu_image_alloc(&got, fmt, m.ow, m.oh, 5);
        tu_image_alloc(&want, fmt, m.ow, m.oh, 5);
        cs = fxd_image_const(&src.img);
        /* the reference through the scalar kernel; the mesh through each */
        assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_SCALAR), FXD_OK);
        expected_image(&m, &cs, &want.img, &fill);
        for (kn = 0; kn < sizeof kernels / sizeof kernels[0]; kn++) {
            if (fxd_remap_set_kernel(kernels[kn]) != FXD_OK)
                continue; /* not in this build or CPU */
            assert_int_equal(fxd_remap(&m.map, &cs, &got.img, &fill, 0, m.oh), FXD_OK);
            if (!tu_image_equal(&got.img, &want.img))
                fail_msg("case %u (%s, %ux%u from %ux%u, F %u, s %u/%u), kernel %s: mesh and "
                         "dense differ", k, fxd_pixfmt_name(fmt), m.ow, m.oh, m.sw, m.sh, m.F,
                         m.p[0].s, m.p[1].s, fxd_remap_kernel_name());
        }
        assert_int_equal(fxd_remap_set_kernel(FXD_KERNEL_AUTO), FXD_OK);
        assert_true(tu_image_guards_ok(&got));
        assert_true(tu_image_guards_ok(&src));
        tu_image_free(&src);
        tu_image_free(&got);
        tu_image_free(&want);
        free_tmesh(&m);
    }
}

/* Pixels outside the spans get the fill value, whatever the source holds. */
static void test_spans_fill(void **state)
{
    tu_rng r;
    unsigned k;
    (void)state;
    tu_rng_seed(&r, 77);
    for (k = 0; k < 20; k++) {
        tmesh m;
        tu_image src, dst;
        fxd_const_image cs;
        fxd_fill fill = { { 1, 2, 3, 4 } };
        uint32_t x, y, cnt;
        make_random_mesh(&m, &r, 0, 1);
        tu_image_alloc(&src, FXD_PIX_RGBA, m.sw, m.sh, 0);
        tu_image_randomize(&src, &r);
        tu_image_alloc(&dst, FXD_PIX_RGBA, m.ow, m.oh, 3);
        cs = fxd_image_const(&src.img);
        assert_int_equal(fxd_remap_frame(&m.map, &cs, &dst.img, &fill), FXD_OK);
        for (y = 0; y < m.oh; y++) {
            uint32_t xs[2 * 200], n;
            assert_int_equal(fxd_mesh_row_spans(&m.map.full, y, NULL, 0, &cnt), FXD_OK);
            assert_true(cnt <= 200u);
            assert_int_equal(fxd_mesh_row_spans(&m.map.full, y, xs, cnt, &n), FXD_OK);
            assert_int_equal(n, cnt);
            for (x = 0; x < m.ow; x++) {
                const uint8_t *d = dst.img.data[0] + y * dst.img.stride[0] + 4u * x;
                int in = 0;
                uint32_t i;
                for (i = 0; i < n; i++)
                    in |= x >= xs[2 * i] && x < xs[2 * i + 1];
                assert_int_equal(in, m.p[0].valid[(size_t)y * m.ow + x]);
                if (!in)
                    assert_memory_equal(d, fill.v, 4);
            }
        }
        assert_true(tu_image_guards_ok(&dst));
        tu_image_free(&src);
        tu_image_free(&dst);
        free_tmesh(&m);
    }
}

/* Bands in any split give the whole frame's bytes (chroma rows
 * [ceil(y0/2), ceil(y1/2)) per band). */
static void test_banding(void **state)
{
    tu_rng r;
    unsigned k;
    (void)state;
    tu_rng_seed(&r, 4242);
    for (k = 0; k < 24; k++) {
        fxd_pixfmt fmt = all_formats[k % 5u];
        tmesh m;
        tu_image src, whole, banded;
        fxd_const_image cs;
        uint32_t y0 = 0;
        make_random_mesh(&m, &r, fxd_pixfmt_is_420(fmt), k % 2u);
        tu_image_alloc(&src, fmt, m.sw, m.sh, 0);
        tu_image_randomize(&src, &r);
        tu_image_alloc(&whole, fmt, m.ow, m.oh, 2);
        tu_image_alloc(&banded, fmt, m.ow, m.oh, 2);
        cs = fxd_image_const(&src.img);
        assert_int_equal(fxd_remap_frame(&m.map, &cs, &whole.img, NULL), FXD_OK);
        while (y0 < m.oh) {
            uint32_t y1 = y0 + 1u + tu_rng_below(&r, tu_rng_below(&r, 2) ? 3u : m.oh);
            if (y1 > m.oh)
                y1 = m.oh;
            assert_int_equal(fxd_remap(&m.map, &cs, &banded.img, NULL, y0, y1), FXD_OK);
            y0 = y1;
        }
        assert_true(tu_image_equal(&whole.img, &banded.img));
        assert_true(tu_image_guards_ok(&banded));
        tu_image_free(&src);
        tu_image_free(&whole);
        tu_image_free(&banded);
        free_tmesh(&m);
    }
}

/* Vertices at the range limits and far outside: every read stays in the
 * source. A constant source (77) in a guarded buffer whose row pads and
 * guards hold another value (0xA5) must give 77 at every valid pixel;
 * then the same in exactly-sized buffers (AddressSanitizer's check). */
static void test_no_read_outside(void **state)
{
    tu_rng r;
    unsigned k, p;
    (void)state;
    tu_rng_seed(&r, 99);
    for (k = 0; k < 30; k++) {
        fxd_pixfmt fmt = all_formats[k % 5u];
        tmesh m;
        tu_image src, dst;
        fxd_const_image cs;
        fxd_image tight_src, tight_dst;
        uint8_t *ts, *td;
        size_t ns, nd;
        uint32_t i;
        make_random_mesh(&m, &r, fxd_pixfmt_is_420(fmt), 1);
        /* push more vertices to the limits */
        for (p = 0; p < m.np; p++)
            for (i = 0; i < 2u * m.p[p].gw * m.p[p].gh; i += 3u)
                m.p[p].v[i] = (i & 4u) ? vlimit(m.F) - 1 : -vlimit(m.F);
        if (m.p[0].vfmt == FXD_EFMT_VERTEX_S16)
            for (p = 0; p < m.np; p++)
                for (i = 0; i < 2u * m.p[p].gw * m.p[p].gh; i++)
                    m.p[p].v[i] = m.p[p].v[i] > 32767 ? 32767 : m.p[p].v[i] < -32768 ? -32768 : m.p[p].v[i];
        {
            fxd_mesh_plane_desc d[2];
            for (p = 0; p < m.np; p++) {
                d[p].step = m.p[p].s;
                d[p].vertex_format = m.p[p].vfmt;
                d[p].vertices = m.p[p].v;
                d[p].span_count = m.p[p].cnt;
                d[p].spans = m.p[p].spans;
            }
            free(m.buf);
            assert_int_equal(fxd_mesh_write(m.ow, m.oh, m.sw, m.sh, m.F, m.siting, &d[0],
                                            m.np > 1u ? &d[1] : NULL, NULL, &m.buf, &m.len),
                             FXD_OK);
            assert_int_equal(fxd_map_open(&m.map, m.buf, m.len), FXD_OK);
        }
        check_positions(&m, &r);
        tu_image_alloc(&src, fmt, m.sw, m.sh, 9);
        for (p = 0; p < fxd_pixfmt_planes(fmt); p++) {
            uint32_t pw, ph, y;
            fxd_plane_dims(fmt, p, m.sw, m.sh, &pw, &ph);
            for (y = 0; y < ph; y++)
                memset(src.img.data[p] + y * src.img.stride[p], 77,
                       (size_t)pw * fxd_pixfmt_plane_bpp(fmt, p));
        }
        tu_image_alloc(&dst, fmt, m.ow, m.oh, 4);
        cs = fxd_image_const(&src.img);
        {
            fxd_fill fill = { { 5, 5, 5, 5 } };
            assert_int_equal(fxd_remap_frame(&m.map, &cs, &dst.img, &fill), FXD_OK);
            for (p = 0; p < fxd_pixfmt_planes(fmt); p++) {
                const tplane *t = &m.p[p ? 1 : 0];
                unsigned nch = fxd_pixfmt_plane_bpp(fmt, p), c;
                uint32_t x, y;
                for (y = 0; y < t->h; y++)
                    for (x = 0; x < t->w; x++)
                        for (c = 0; c < nch; c++)
                            assert_int_equal(dst.img.data[p][y * dst.img.stride[p] + x * nch + c],
                                             t->valid[(size_t)y * t->w + x] ? 77 : 5);
            }
        }
        assert_true(tu_image_guards_ok(&dst));
        /* exactly-sized buffers */
        ns = fxd_image_packed_size(fmt, m.sw, m.sh);
        nd = fxd_image_packed_size(fmt, m.ow, m.oh);
        ts = malloc(ns);
        td = malloc(nd);
        assert_non_null(ts);
        assert_non_null(td);
        memset(ts, 77, ns);
        assert_int_equal(fxd_image_wrap_packed(&tight_src, fmt, m.sw, m.sh, ts), FXD_OK);
        assert_int_equal(fxd_image_wrap_packed(&tight_dst, fmt, m.ow, m.oh, td), FXD_OK);
        cs = fxd_image_const(&tight_src);
        assert_int_equal(fxd_remap_frame(&m.map, &cs, &tight_dst, NULL), FXD_OK);
        free(ts);
        free(td);
        tu_image_free(&src);
        tu_image_free(&dst);
        free_tmesh(&m);
    }
}

/* ---- Validation: one tampered field per status --------------------------- */

#define SECT(i) (FXD_MAP_HEADER_SIZE + (i) * FXD_MAP_SECTION_ENTRY_SIZE)

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* A fixed mesh map: 12x6 output from 20x10, F = 5, siting centre; plane 0
 * s = 2 (s24 vertices), plane 1 (6x3) s = 2 (s16). Spans of plane 0:
 * row 0 [0,12), row 1 two spans [1,4) [6,9) (list 0, 1), row 2 empty,
 * row 3 three spans [0,2) [3,5) [7,12) (list 2..4), rows 4, 5 [2,10). */
static uint8_t *fixed_map(size_t *len)
{
    static const uint32_t cnt0[6] = { 1, 2, 0, 3, 1, 1 };
    static const uint32_t sp0[] = { 0, 12, 1, 4, 6, 9, 0, 2, 3, 5, 7, 12, 2, 10, 2, 10 };
    int32_t v0[4 * 3 * 2], v1[3 * 2 * 2];
    fxd_mesh_plane_desc d0, d1;
    uint8_t *buf = NULL;
    unsigned i;
    for (i = 0; i < 12; i++) {
        v0[2 * i] = (int32_t)(i % 4u) * 4 * 32 * 3 / 2 + 16;
        v0[2 * i + 1] = (int32_t)(i / 4u) * 4 * 32 + 8;
    }
    for (i = 0; i < 6; i++) {
        v1[2 * i] = (int32_t)(i % 3u) * 4 * 32 + 8;
        v1[2 * i + 1] = (int32_t)(i / 3u) * 2 * 32 + 4;
    }
    d0.step = 2;
    d0.vertex_format = FXD_EFMT_VERTEX_S24;
    d0.vertices = v0;
    d0.span_count = cnt0;
    d0.spans = sp0;
    d1.step = 2;
    d1.vertex_format = FXD_EFMT_VERTEX_S16;
    d1.vertices = v1;
    d1.span_count = NULL;
    d1.spans = NULL;
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_CENTER, &d0, &d1, "t: x\n",
                                    &buf, len),
                     FXD_OK);
    return buf;
}

typedef struct tamper {
    const char *what;
    uint32_t off;
    unsigned bytes;
    uint32_t value;
    int expect;
} tamper;

static void apply_tampers(const tamper *t, size_t n)
{
    size_t len, i;
    uint8_t *base = fixed_map(&len);
    fxd_map m;
    assert_int_equal(fxd_map_open(&m, base, len), FXD_OK);
    for (i = 0; i < n; i++) {
        uint8_t *b = tu_aligned_copy(base, len);
        int st;
        if (t[i].bytes == 1)
            b[t[i].off] = (uint8_t)t[i].value;
        else if (t[i].bytes == 2)
            tu_put16(b + t[i].off, t[i].value);
        else if (t[i].bytes == 3) {
            b[t[i].off] = (uint8_t)t[i].value;
            b[t[i].off + 1] = (uint8_t)(t[i].value >> 8);
            b[t[i].off + 2] = (uint8_t)(t[i].value >> 16);
        } else
            tu_put32(b + t[i].off, t[i].value);
        tu_map_fix_crc(b, len);
        st = fxd_map_open(&m, b, len);
        if (st != t[i].expect)
            print_error("%s: got %s (%d), want %s (%d)\n", t[i].what, fxd_status_str(st), st,
                        fxd_status_str(t[i].expect), t[i].expect);
        assert_int_equal(st, t[i].expect);
        free(b);
    }
    free(base);
}

static void test_validation(void **state)
{
    size_t len;
    uint8_t *b = fixed_map(&len);
    const uint32_t m0 = get32(b + SECT(0) + FXD_MAP_SOFF_OFFSET);
    const uint32_t s0 = get32(b + SECT(1) + FXD_MAP_SOFF_OFFSET);
    const uint32_t m1 = get32(b + SECT(2) + FXD_MAP_SOFF_OFFSET);
    const uint32_t l0 = s0 + 6u * 4u; /* plane 0's span list */
    const uint32_t lim5 = 1u << 20;   /* 2^(15+F), F = 5 */
    const tamper t[] = {
        {"as written", 0, 1, 0x89, FXD_OK},
        {"version 1.1", FXD_MAP_OFF_VMINOR, 2, FXD_MAP_VERSION_MINOR_MESH, FXD_OK},
        /* parameters */
        {"step 1", SECT(0) + FXD_MAP_SOFF_STEP, 1, 1, FXD_E_MAP_MESH_STEP},
        {"step 7", SECT(2) + FXD_MAP_SOFF_STEP, 1, 7, FXD_E_MAP_MESH_STEP},
        {"grid width", SECT(0) + FXD_MAP_SOFF_WIDTH, 4, 5, FXD_E_MAP_MESH_GRID},
        {"grid height", SECT(2) + FXD_MAP_SOFF_HEIGHT, 4, 3, FXD_E_MAP_MESH_GRID},
        {"mesh size", SECT(0) + FXD_MAP_SOFF_SIZE, 4, 4 * 3 * 6 - 6, FXD_E_MAP_MESH_GRID},
        {"grid of another step", SECT(0) + FXD_MAP_SOFF_STEP, 1, 3, FXD_E_MAP_MESH_GRID},
        {"mesh F 4", SECT(0) + FXD_MAP_SOFF_FRAC, 1, 4, FXD_E_MAP_SECTION_PARAM},
        {"mesh F 9", SECT(2) + FXD_MAP_SOFF_FRAC, 1, 9, FXD_E_MAP_SECTION_PARAM},
        {"mesh entry format", SECT(0) + FXD_MAP_SOFF_EFMT, 1, FXD_EFMT_COORD_U24, FXD_E_MAP_SECTION_PARAM},
        {"mesh entry size", SECT(0) + FXD_MAP_SOFF_ESIZE, 1, 4, FXD_E_MAP_SECTION_PARAM},
        {"mesh plane 2", SECT(0) + FXD_MAP_SOFF_PLANE, 2, 2, FXD_E_MAP_SECTION_PARAM},
        /* vertex range (plane 0: s24, F = 5) */
        {"vertex x at +2^20 - 1", m0, 3, lim5 - 1u, FXD_OK},
        {"vertex x at +2^20", m0, 3, lim5, FXD_E_MAP_MESH_VERTEX},
        {"vertex y at -2^20", m0 + 3, 3, 0x1000000u - lim5, FXD_OK},
        {"vertex y at -2^20 - 1", m0 + 3, 3, 0x1000000u - lim5 - 1u, FXD_E_MAP_MESH_VERTEX},
        {"last vertex at -2^23", m0 + 4 * 3 * 6 - 3, 3, 0x800000u, FXD_E_MAP_MESH_VERTEX},
        {"s16 vertex anywhere", m1, 2, 0x8000u, FXD_OK},
        /* spans: parameters */
        {"spans entry format", SECT(1) + FXD_MAP_SOFF_EFMT, 1, FXD_EFMT_COORD_U16, FXD_E_MAP_SECTION_PARAM},
        {"spans width", SECT(1) + FXD_MAP_SOFF_WIDTH, 4, 11, FXD_E_MAP_SECTION_PARAM},
        {"spans height", SECT(3) + FXD_MAP_SOFF_HEIGHT, 4, 4, FXD_E_MAP_SECTION_PARAM},
        {"spans size not a multiple of 4", SECT(1) + FXD_MAP_SOFF_SIZE, 4, 6 * 4 + 5 * 4 - 2, FXD_E_MAP_SECTION_PARAM},
        {"spans size below the rows", SECT(3) + FXD_MAP_SOFF_SIZE, 4, 2 * 4, FXD_E_MAP_SECTION_PARAM},
        {"spans F", SECT(1) + FXD_MAP_SOFF_FRAC, 1, 5, FXD_E_MAP_SECTION_PARAM},
        /* spans: ranges */
        {"row span past the row", s0, 4, 0u | 13u << 16, FXD_E_MAP_SPAN_RANGE},
        {"row span reversed", s0, 4, 5u | 4u << 16, FXD_E_MAP_SPAN_RANGE},
        {"row span empty, not 0", s0, 4, 4u | 4u << 16, FXD_E_MAP_SPAN_RANGE},
        {"row span whole row", s0 + 8, 4, 0u | 12u << 16, FXD_OK},
        {"row emptied", s0, 4, 0, FXD_OK},
        {"list span past the row", l0 + 4, 4, 6u | 13u << 16 | FXD_SPAN_LAST, FXD_E_MAP_SPAN_RANGE},
        {"list span empty", l0, 4, 2u | 2u << 16, FXD_E_MAP_SPAN_RANGE},
        /* spans: order */
        {"list spans overlap", l0 + 4, 4, 3u | 9u << 16 | FXD_SPAN_LAST, FXD_E_MAP_SPAN_ORDER},
        {"list spans touch", l0 + 4, 4, 4u | 9u << 16 | FXD_SPAN_LAST, FXD_E_MAP_SPAN_ORDER},
        {"list spans swapped", l0, 4, 6u | 9u << 16, FXD_E_MAP_SPAN_ORDER},
        /* spans: offsets */
        {"row index skips", s0 + 4, 4, FXD_SPAN_MULTI | 1u, FXD_E_MAP_SPAN_INDEX},
        {"second row reuses the list", s0 + 12, 4, FXD_SPAN_MULTI | 0u, FXD_E_MAP_SPAN_INDEX},
        {"row without its last flag", l0 + 4, 4, 6u | 9u << 16, FXD_E_MAP_SPAN_ORDER},
        {"last row runs off the list", l0 + 16, 4, 7u | 12u << 16, FXD_E_MAP_SPAN_INDEX},
        {"one-span list", l0, 4, 1u | 4u << 16 | FXD_SPAN_LAST, FXD_E_MAP_SPAN_INDEX},
        {"list tail unused", s0 + 12, 4, 3u | 5u << 16, FXD_E_MAP_SPAN_INDEX},
        /* pairing and duplicates */
        {"chroma mesh not flagged critical", SECT(2) + FXD_MAP_SOFF_FLAGS, 2, 0, FXD_E_MAP_SECTION_PARAM},
        {"chroma mesh an optional unknown", SECT(2) + FXD_MAP_SOFF_TYPE, 4, 1000, FXD_E_MAP_SECTION_UNKNOWN},
        {"spans an unknown type", SECT(1) + FXD_MAP_SOFF_TYPE, 4, 1000, FXD_E_MAP_SECTION_UNKNOWN},
        {"two meshes for plane 0", SECT(2) + FXD_MAP_SOFF_PLANE, 2, 0, FXD_E_MAP_SECTION_DUP},
        {"two spans for plane 0", SECT(3) + FXD_MAP_SOFF_PLANE, 2, 0, FXD_E_MAP_SECTION_DUP},
        {"siting none", FXD_MAP_OFF_SITING, 1, 0, FXD_E_MAP_CHROMA},
    };
    (void)state;
    free(b);
    apply_tampers(t, sizeof t / sizeof t[0]);
}

/* Two tamperings at once, for the pairing status and the v1.0 reader. */
static void test_validation_pairing(void **state)
{
    size_t len;
    uint8_t *b = fixed_map(&len);
    fxd_map m;
    (void)state;
    /* the chroma mesh becomes an optional unknown section: its spans stay */
    tu_put32(b + SECT(2) + FXD_MAP_SOFF_TYPE, 1000);
    tu_put16(b + SECT(2) + FXD_MAP_SOFF_FLAGS, 0);
    tu_map_fix_crc(b, len);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_E_MAP_MESH_SPANS);
    free(b);
    /* plane 0's spans become an optional unknown section: a mesh alone */
    b = fixed_map(&len);
    tu_put32(b + SECT(1) + FXD_MAP_SOFF_TYPE, 1000);
    tu_put16(b + SECT(1) + FXD_MAP_SOFF_FLAGS, 0);
    tu_map_fix_crc(b, len);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_E_MAP_MESH_SPANS);
    free(b);
    /* what a v1.0 reader sees: critical sections of types it does not know */
    b = fixed_map(&len);
    assert_int_equal(b[FXD_MAP_OFF_VMINOR], 1);
    assert_int_equal(get32(b + SECT(0) + FXD_MAP_SOFF_TYPE), FXD_SECT_MESH);
    assert_int_equal(b[SECT(0) + FXD_MAP_SOFF_FLAGS] & FXD_MAP_SECT_CRITICAL, FXD_MAP_SECT_CRITICAL);
    assert_int_equal(b[SECT(1) + FXD_MAP_SOFF_FLAGS] & FXD_MAP_SECT_CRITICAL, FXD_MAP_SECT_CRITICAL);
    tu_put32(b + SECT(0) + FXD_MAP_SOFF_TYPE, 1004);
    tu_map_fix_crc(b, len);
    assert_int_equal(fxd_map_open(&m, b, len), FXD_E_MAP_SECTION_UNKNOWN);
    free(b);
    /* every status has its own text */
    {
        static const int codes[] = { FXD_E_MAP_MESH_STEP, FXD_E_MAP_MESH_GRID,
                                     FXD_E_MAP_MESH_VERTEX, FXD_E_MAP_SPAN_RANGE,
                                     FXD_E_MAP_SPAN_ORDER, FXD_E_MAP_SPAN_INDEX,
                                     FXD_E_MAP_MESH_SPANS };
        unsigned i, j;
        for (i = 0; i < sizeof codes / sizeof codes[0]; i++) {
            assert_string_not_equal(fxd_status_str(codes[i]), "unknown status");
            for (j = 0; j < i; j++)
                assert_string_not_equal(fxd_status_str(codes[i]), fxd_status_str(codes[j]));
        }
    }
}

/* Every truncation of a mesh map is refused as truncated. */
static void test_truncated(void **state)
{
    size_t len, n;
    uint8_t *b = fixed_map(&len);
    fxd_map m;
    (void)state;
    for (n = 0; n < len; n++) {
        uint8_t *c = tu_aligned_copy(b, n);
        assert_int_equal(fxd_map_open(&m, c, n), FXD_E_MAP_TRUNCATED);
        free(c);
    }
    free(b);
}

/* ---- Lens meshes ------------------------------------------------------------ */

typedef struct lens_case {
    fxd_lens lens;
    fxd_view view;
} lens_case;

static void lens_case_init(lens_case *c, uint32_t sw, uint32_t sh, double radius, double fov_deg,
                           uint32_t ow, uint32_t oh, double hfov_deg)
{
    assert_int_equal(fxd_lens_init_circle(&c->lens, FXD_PROJ_EQUIDISTANT, sw, sh, (sw - 1) / 2.0,
                                          (sh - 1) / 2.0, radius, fov_deg * M_PI / 180),
                     FXD_OK);
    assert_int_equal(fxd_view_init_perspective_hfov(&c->view, ow, oh, hfov_deg * M_PI / 180),
                     FXD_OK);
}

/* Worst distance of the core's positions from the exact model (clamped
 * as a dense map clamps), over the valid pixels; and the valid pixels are
 * exactly the dense map's. */
static double lens_check(const lens_case *c, const uint8_t *mesh, size_t mlen, unsigned F)
{
    fxd_map mm, dm;
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *dense = NULL, *s255, *a, *b;
    size_t dlen;
    const uint32_t w = c->view.width, h = c->view.height;
    const uint32_t sw = c->lens.width, sh = c->lens.height;
    uint32_t *qx = malloc(w * sizeof *qx), *qy = malloc(w * sizeof *qy), x, y;
    double worst = 0, unit = ldexp(1.0, -(int)F);
    uint8_t zero = 0;

    assert_int_equal(fxd_map_open(&mm, mesh, mlen), FXD_OK);
    o.frac_bits = F;
    assert_int_equal(fxd_mapgen_lens(&c->lens, &c->view, &o, &dense, &dlen), FXD_OK);
    assert_int_equal(fxd_map_open(&dm, dense, dlen), FXD_OK);
    s255 = malloc((size_t)sw * sh);
    a = malloc((size_t)w * h);
    b = malloc((size_t)w * h);
    memset(s255, 255, (size_t)sw * sh);
    assert_int_equal(fxd_remap_plane_u8(&mm.full, 1, s255, sw, a, w, &zero, 0, h), FXD_OK);
    assert_int_equal(fxd_remap_plane_u8(&dm.full, 1, s255, sw, b, w, &zero, 0, h), FXD_OK);
    assert_memory_equal(a, b, (size_t)w * h); /* the same valid pixels */
    for (y = 0; y < h; y++) {
        assert_int_equal(fxd_mesh_positions(&mm.full, y, 0, w, qx, qy), FXD_OK);
        for (x = 0; x < w; x++) {
            double ex, ey, d;
            if (!fxd_map_point(&c->lens, &c->view, x, y, &ex, &ey))
                continue;
            ex = fmin(fmax(ex, 0.0), sw - 1 - unit);
            ey = fmin(fmax(ey, 0.0), sh - 1 - unit);
            d = hypot(qx[x] * unit - ex, qy[x] * unit - ey);
            if (d > worst)
                worst = d;
        }
    }
    free(qx);
    free(qy);
    free(s255);
    free(a);
    free(b);
    free(dense);
    return worst;
}

/* A view that crosses the lens field's edge (extrapolated vertices), at the
 * default tolerance: the mesh keeps within it, measured independently. */
static void test_lens_accuracy(void **state)
{
    static const struct { uint32_t sw, sh; double radius, fov; uint32_t ow, oh; double hfov; } k[] = {
        { 640, 640, 320, 180, 480, 270, 120 },
        { 640, 480, 230, 120, 400, 300, 130 }, /* the field's edge inside the view */
        { 500, 400, 260, 190, 321, 203, 100 },
    };
    unsigned i;
    (void)state;
    for (i = 0; i < sizeof k / sizeof k[0]; i++) {
        lens_case c;
        fxd_mesh_opts o = fxd_mesh_opts_default();
        fxd_mesh_stats st;
        uint8_t *buf;
        size_t len;
        double worst;
        lens_case_init(&c, k[i].sw, k[i].sh, k[i].radius, k[i].fov, k[i].ow, k[i].oh, k[i].hfov);
        assert_int_equal(fxd_mapgen_mesh_lens(&c.lens, &c.view, &o, &buf, &len, &st), FXD_OK);
        assert_true(st.within_tolerance);
        worst = lens_check(&c, buf, len, o.frac_bits);
        if (!(worst <= o.tolerance + 1e-9) || fabs(worst - st.plane[0].max_dev) > 1e-9)
            fail_msg("case %u: worst %.6f px (generator says %.6f), tolerance %.3f", i, worst,
                     st.plane[0].max_dev, o.tolerance);
        assert_true(st.plane[0].mean_dev <= st.plane[0].max_dev);
        if (i == 1)
            assert_true(st.plane[0].extrapolated > 0u && st.plane[0].valid < (uint64_t)k[i].ow * k[i].oh);
        free(buf);
    }
}

/* s is the largest step whose worst deviation is within the tolerance. */
static void test_step_selection(void **state)
{
    static const double tols[] = { 1e-6, 0.02, 0.05, 0.1, 0.25, 0.6, 5.0 };
    lens_case c;
    double dev[FXD_MESH_STEP_MAX + 1];
    unsigned s, i;
    (void)state;
    lens_case_init(&c, 800, 800, 400, 180, 480, 270, 120);
    for (s = FXD_MESH_STEP_MIN; s <= FXD_MESH_STEP_MAX; s++) {
        fxd_mesh_opts o = fxd_mesh_opts_default();
        fxd_mesh_stats st;
        uint8_t *buf;
        size_t len;
        o.step = s;
        assert_int_equal(fxd_mapgen_mesh_lens(&c.lens, &c.view, &o, &buf, &len, &st), FXD_OK);
        assert_int_equal(st.plane[0].step, s);
        dev[s] = st.plane[0].max_dev;
        assert_true(fabs(lens_check(&c, buf, len, 8) - dev[s]) < 1e-9);
        free(buf);
    }
    assert_true(dev[2] < dev[4] && dev[4] < dev[6]);
    for (i = 0; i < sizeof tols / sizeof tols[0]; i++) {
        fxd_mesh_opts o = fxd_mesh_opts_default();
        fxd_mesh_stats st;
        uint8_t *buf;
        size_t len;
        unsigned want = FXD_MESH_STEP_MIN;
        for (s = FXD_MESH_STEP_MAX; s >= FXD_MESH_STEP_MIN; s--)
            if (dev[s] <= tols[i]) {
                want = s;
                break;
            }
        o.tolerance = tols[i];
        assert_int_equal(fxd_mapgen_mesh_lens(&c.lens, &c.view, &o, &buf, &len, &st), FXD_OK);
        if (st.plane[0].step != want)
            fail_msg("tolerance %g: s = %u, want %u", tols[i], st.plane[0].step, want);
        assert_int_equal(st.within_tolerance, dev[want] <= tols[i]);
        assert_true(fabs(st.plane[0].max_dev - dev[want]) < 1e-12);
        free(buf);
    }
}

/* Case A: 1920x1920 equidistant 180-degree fisheye (radius 960) to a
 * 1920x1080 perspective view, 120 degrees across: a 16-pixel grid deviates
 * about 0.06 px, and the mesh map with its spans takes at most 1% of the
 * dense coordinate map (F = 8, u24), gray and with 4:2:0 chroma. */
static void test_case_a_size(void **state)
{
    lens_case c;
    unsigned chroma;
    (void)state;
    lens_case_init(&c, 1920, 1920, 960, 180, 1920, 1080, 120);
    for (chroma = 0; chroma < 2; chroma++) {
        fxd_mesh_opts o = fxd_mesh_opts_default();
        fxd_mesh_stats st;
        uint8_t *buf;
        size_t len, dense_luma = 1920u * 1080u * 6u;
        fxd_map m;
        o.siting = chroma ? FXD_SITING_CENTER : FXD_SITING_NONE;
        assert_int_equal(fxd_mapgen_mesh_lens(&c.lens, &c.view, &o, &buf, &len, &st), FXD_OK);
        assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
        print_message("  case A%s: %zu bytes (%.3f%% of %zu), s = %u, worst %.4f px, mean %.4f px",
                      chroma ? " + chroma" : "", len, 100.0 * (double)len / (double)st.dense_bytes,
                      st.dense_bytes, st.plane[0].step, st.plane[0].max_dev, st.plane[0].mean_dev);
        if (chroma)
            print_message("; chroma s = %u, worst %.4f, mean %.4f", st.plane[1].step,
                          st.plane[1].max_dev, st.plane[1].mean_dev);
        print_message("\n");
        assert_true(st.within_tolerance);
        assert_int_equal(st.plane[0].step, 4);
        assert_true(st.plane[0].max_dev > 0.04 && st.plane[0].max_dev < 0.08);
        assert_true(st.dense_bytes >= dense_luma);
        assert_true(len * 100u <= st.dense_bytes);
        assert_int_equal(st.bytes, len);
        assert_int_equal(m.version_minor, 1);
        free(buf);
    }
}

/* ---- The worked example of docs/mapfile.md --------------------------------- */

/* The example: a 6x3 output of an 8x6 source, F = 5, s = 2. The model
 * sends (u, v) to (1.25u + 0.5, v + 0.25) everywhere (the vertices), but
 * output pixels (0, 0) and (2, 1) have no source. */
static int mesh_example_fn(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx;
    *sx = 1.25 * u + 0.5;
    *sy = v + 0.25;
    return !((u == 0 && v == 0) || (u == 2 && v == 1));
}

static int mesh_example_vertex(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx;
    *sx = 1.25 * u + 0.5;
    *sy = v + 0.25;
    return 1;
}

static void test_worked_example(void **state)
{
    uint8_t doc[1024], *buf;
    size_t n, len;
    fxd_mesh_opts o = fxd_mesh_opts_default();
    fxd_mesh_stats st;
    fxd_map m;
    uint32_t qx[6], qy[6];
    (void)state;
    o.frac_bits = 5;
    o.step = 2;
    o.text = "made: mesh example\n";
    o.vertex_fn = mesh_example_vertex;
    assert_int_equal(fxd_mapgen_mesh(6, 3, 8, 6, mesh_example_fn, NULL, &o, &buf, &len, &st),
                     FXD_OK);
    n = tu_doc_hexdump("<!-- mesh-example-begin -->", "<!-- mesh-example-end -->", doc, sizeof doc);
    if (n != len || memcmp(doc, buf, len) != 0) {
        size_t i;
        print_error("writer output (%zu bytes) differs from docs/mapfile.md (%zu bytes):\n", len, n);
        for (i = 0; i < len; i++)
            print_error("%02X%s", buf[i], i % 16 == 15 ? "\n" : " ");
        print_error("\n");
    }
    assert_int_equal(n, len);
    assert_memory_equal(doc, buf, len);
    assert_int_equal(fxd_map_open(&m, buf, len), FXD_OK);
    /* pixel (5, 1): (1.25 * 5 + 0.5, 1.25) = (6.75, 1.25), i.e. (216, 40) */
    assert_int_equal(fxd_mesh_positions(&m.full, 1, 0, 6, qx, qy), FXD_OK);
    assert_int_equal(qx[5], 216);
    assert_int_equal(qy[5], 40);
    free(buf);
}

/* ---- Arguments ---------------------------------------------------------------- */

static int big_fn(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx;
    *sx = 100.0 * u + 50.0;
    *sy = 100.0 * v + 50.0;
    return 1;
}

static void test_arguments(void **state)
{
    size_t len;
    uint8_t *b = fixed_map(&len), *out = NULL;
    fxd_map m;
    uint32_t q[4], cnt, sp[4];
    int32_t v[4 * 3 * 2];
    uint32_t one[6] = { 1, 1, 1, 1, 1, 1 }, bad[12];
    fxd_mesh_plane_desc d;
    fxd_mesh_opts o = fxd_mesh_opts_default();
    unsigned i;
    (void)state;
    assert_int_equal(fxd_map_open(&m, b, len), FXD_OK);
    assert_int_equal(fxd_mesh_positions(NULL, 0, 0, 1, q, q + 2), FXD_E_ARG);
    assert_int_equal(fxd_mesh_positions(&m.full, 6, 0, 1, q, q + 2), FXD_E_ARG);
    assert_int_equal(fxd_mesh_positions(&m.full, 0, 12, 1, q, q + 2), FXD_E_ARG);
    assert_int_equal(fxd_mesh_positions(&m.full, 0, 11, 2, q, q + 2), FXD_E_ARG);
    assert_int_equal(fxd_mesh_positions(&m.full, 0, 11, 1, NULL, q), FXD_E_ARG);
    assert_int_equal(fxd_mesh_positions(&m.full, 0, 12, 0, q, q + 2), FXD_OK);
    assert_int_equal(fxd_mesh_row_spans(&m.full, 6, sp, 2, &cnt), FXD_E_ARG);
    assert_int_equal(fxd_mesh_row_spans(&m.full, 0, NULL, 2, &cnt), FXD_E_ARG);
    assert_int_equal(fxd_mesh_row_spans(&m.full, 0, sp, 2, NULL), FXD_E_ARG);
    assert_int_equal(fxd_mesh_row_spans(&m.full, 3, sp, 2, &cnt), FXD_OK);
    assert_int_equal(cnt, 3);
    assert_int_equal(sp[0], 0);
    assert_int_equal(sp[3], 5);
    assert_int_equal(fxd_mesh_row_spans(&m.full, 2, sp, 2, &cnt), FXD_OK);
    assert_int_equal(cnt, 0);
    assert_int_equal(m.full.span_list_len, 5);
    free(b);

    /* the writer refuses what the reader would */
    for (i = 0; i < 24; i++)
        v[i] = 10;
    d.step = 2;
    d.vertex_format = FXD_EFMT_VERTEX_S16;
    d.vertices = v;
    d.span_count = NULL;
    d.spans = NULL;
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_NONE, &d, NULL, NULL, &out, &len), FXD_OK);
    free(out);
    d.step = 7;
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_NONE, &d, NULL, NULL, &out, &len), FXD_E_ARG);
    d.step = 2;
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 4, FXD_SITING_NONE, &d, NULL, NULL, &out, &len), FXD_E_ARG);
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_CENTER, &d, NULL, NULL, &out, &len), FXD_E_ARG);
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_NONE, &d, NULL, "a\001", &out, &len), FXD_E_ARG);
    v[5] = 40000; /* beyond s16 */
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_NONE, &d, NULL, NULL, &out, &len), FXD_E_ARG);
    d.vertex_format = FXD_EFMT_VERTEX_S24;
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_NONE, &d, NULL, NULL, &out, &len), FXD_OK);
    free(out);
    v[5] = 1 << 20; /* beyond 2^(15+F) */
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_NONE, &d, NULL, NULL, &out, &len), FXD_E_ARG);
    v[5] = 10;
    d.span_count = one;
    for (i = 0; i < 6; i++) {
        bad[2 * i] = 2;
        bad[2 * i + 1] = 5;
    }
    d.spans = bad;
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_NONE, &d, NULL, NULL, &out, &len), FXD_OK);
    free(out);
    bad[5] = 13; /* past the row */
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_NONE, &d, NULL, NULL, &out, &len), FXD_E_ARG);
    bad[5] = 2; /* empty */
    assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_NONE, &d, NULL, NULL, &out, &len), FXD_E_ARG);
    {
        uint32_t two[6] = { 2, 0, 0, 0, 0, 0 };
        uint32_t ov[4] = { 3, 6, 5, 8 }, touch[4] = { 3, 6, 6, 8 };
        d.span_count = two;
        d.spans = ov; /* overlapping */
        assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_NONE, &d, NULL, NULL, &out, &len), FXD_E_ARG);
        d.spans = touch; /* touching: merged into one */
        assert_int_equal(fxd_mesh_write(12, 6, 20, 10, 5, FXD_SITING_NONE, &d, NULL, NULL, &out, &len), FXD_OK);
        assert_int_equal(fxd_map_open(&m, out, len), FXD_OK);
        assert_int_equal(fxd_mesh_row_spans(&m.full, 0, sp, 2, &cnt), FXD_OK);
        assert_int_equal(cnt, 1);
        assert_int_equal(sp[0], 3);
        assert_int_equal(sp[1], 8);
        assert_int_equal(m.full.span_list_len, 0);
        free(out);
    }

    /* the builder's options */
    o.frac_bits = 9;
    assert_int_equal(fxd_mapgen_mesh(8, 8, 8, 8, mesh_example_vertex, NULL, &o, &out, &len, NULL), FXD_E_ARG);
    o = fxd_mesh_opts_default();
    o.step = 1;
    assert_int_equal(fxd_mapgen_mesh(8, 8, 8, 8, mesh_example_vertex, NULL, &o, &out, &len, NULL), FXD_E_ARG);
    o = fxd_mesh_opts_default();
    o.tolerance = NAN;
    assert_int_equal(fxd_mapgen_mesh(8, 8, 8, 8, mesh_example_vertex, NULL, &o, &out, &len, NULL), FXD_E_ARG);
    o = fxd_mesh_opts_default();
    assert_int_equal(fxd_mapgen_mesh(8, 8, 8, 8, NULL, NULL, &o, &out, &len, NULL), FXD_E_ARG);
    o.vertex_format = FXD_EFMT_VERTEX_S16; /* 900 px at F = 8 is beyond s16 */
    assert_int_equal(fxd_mapgen_mesh(8, 8, 1000, 1000, big_fn, NULL, &o, &out, &len, NULL),
                     FXD_E_MODEL);
    assert_null(out);
    /* a dense map is still v1.0 */
    {
        fxd_mapgen_opts dopt = fxd_mapgen_opts_default();
        assert_int_equal(fxd_mapgen_build(4, 4, 8, 8, mesh_example_vertex, NULL, &dopt, &out, &len), FXD_OK);
        assert_int_equal(out[FXD_MAP_OFF_VMINOR], 0);
        free(out);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matches_dense_reference),
        cmocka_unit_test(test_fused_matches_scalar),
        cmocka_unit_test(test_spans_fill),
        cmocka_unit_test(test_banding),
        cmocka_unit_test(test_no_read_outside),
        cmocka_unit_test(test_validation),
        cmocka_unit_test(test_validation_pairing),
        cmocka_unit_test(test_truncated),
        cmocka_unit_test(test_lens_accuracy),
        cmocka_unit_test(test_step_selection),
        cmocka_unit_test(test_case_a_size),
        cmocka_unit_test(test_worked_example),
        cmocka_unit_test(test_arguments),
    };
    return cmocka_run_group_tests_name("mesh", tests, NULL, NULL);
}
