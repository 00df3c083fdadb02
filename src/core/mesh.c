/*
 * mesh.c - mesh planes (map format v1.1): source positions interpolated
 * from a vertex grid. Two paths, bit-exact with each other:
 *  - fused (SIMD builds, where the selected kernel has a mesh kernel for
 *    the channel count): the column stage of a stretch of a row's cells
 *    here, then a mesh row kernel (remap_sse2.c, remap_avx2.c,
 *    remap_neon.c) that generates the positions in registers and samples
 *    the source with them; the pixels of a span before the kernel's first
 *    step and after its last take the chunked path;
 *  - chunked (the reference, packed 4:2:2 lanes, and everything else): a
 *    chunk of a row at a time written as dense COORD entries on the stack
 *    and handed to the dense row dispatch (fxdi_row). fxd_mesh_positions()
 *    returns its positions.
 *
 * The arithmetic is defined in fxdewarp/mesh.h; the Q formats are repeated
 * at every shift below. All lanes are uint32_t. Pixels outside the row's
 * valid spans are filled here and never read.
 */
#include <string.h>

#include "fxdewarp/mesh.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"
#include "le.h"
#include "remap_internal.h"
#include "spans.h"

#if !FXD_NO_MESH
#if FXD_MESH_CHUNK < 1 || FXD_MESH_CHUNK > 4096
#error "FXD_MESH_CHUNK: 1 .. 4096 pixels"
#endif

#if FXD_MAX_DIM > 32767
#error "SPANS entries hold x1 in 15 bits: FXD_MAX_DIM must stay below 32768"
#endif

/* One row's view of the mesh: the two vertex rows around it and the
 * per-plane constants of the arithmetic. */
typedef struct mesh_row {
    const uint8_t *top, *bot; /* vertex rows j = y >> s and j + 1 */
    uint32_t b, nb;           /* vertical weights b = y & (S-1) and S - b, Q0.s */
    uint32_t off;             /* O = 2^(15+F): U = V + O is never negative */
    uint32_t ox, oy;          /* the source window's origin, Q.F (positions moved by it) */
    uint32_t xmax, ymax;      /* largest position, (n - 1) * 2^F - 1, Q.F, less ox, oy */
    uint32_t rnd1, rnd2;      /* 2^(r-1) (0 when r = 0) and 2^(h-1) */
    unsigned s, h, r;         /* step, horizontal extra bits, stage-1 shift */
    unsigned efmt, esz, half; /* vertex format, bytes per vertex, per component */
    uint32_t gw;              /* vertex columns */
} mesh_row;

/* (ox, oy): positions in a window of the source whose origin is pixel
 * (ox >> F, oy >> F) (a tile's rectangle, slice mode's rows): y =
 * clamp(q) - oy computed as clamp'(q - oy), the largest position less oy
 * (x likewise); equal wherever clamp(q) >= oy, which holds for every
 * pixel a window that holds its block serves ((0, 0) is the frame). */
static void mesh_init(const fxd_map_plane *mp, mesh_row *m, uint32_t ox, uint32_t oy)
{
    const unsigned F = mp->frac_bits, s = mp->mesh_step;
    m->s = s;
    m->h = 2u * s < 15u - F ? 2u * s : 15u - F;  /* h = min(2s, 15 - F) */
    m->r = 2u * s - m->h;                         /* r = 2s - h, 0 .. s */
    m->rnd1 = m->r != 0u ? 1u << (m->r - 1u) : 0u;
    m->rnd2 = 1u << (m->h - 1u);
    m->off = 1u << (FXD_MESH_RANGE_BITS + F);
    m->xmax = ((mp->src_width - 1u) << F) - 1u;
    m->ox = ox;
    m->oy = oy;
    m->xmax = m->xmax > ox ? m->xmax - ox : 0u;
    m->ymax = ((mp->src_height - 1u) << F) - 1u;
    m->ymax = m->ymax > oy ? m->ymax - oy : 0u;
    m->efmt = mp->entry_format;
    m->esz = mp->entry_size;
    m->half = mp->entry_size / 2u;
    m->gw = mp->grid_width;
    m->top = m->bot = mp->entries;
    m->b = m->nb = 0;
}

static void mesh_set_row(const fxd_map_plane *mp, mesh_row *m, uint32_t y)
{
    const uint32_t S = 1u << m->s;
    m->top = mp->entries + (size_t)(y >> m->s) * mp->row_bytes;
    m->bot = m->top + mp->row_bytes;
    m->b = y & (S - 1u);
    m->nb = S - m->b;
}

/* A vertex component (signed, two's complement) plus O: UQ16.F, < 2^(16+F).
 * The additions wrap modulo 2^32 and land on V + O, which validation keeps
 * in [0, 2^(16+F)). */
static inline uint32_t ld_vertex(const uint8_t *p, unsigned efmt, uint32_t off)
{
    if (efmt == FXD_EFMT_VERTEX_S16)
        return (fxdi_le16(p) ^ 0x8000u) + off - 0x8000u;
    return (fxdi_le24(p) ^ 0x800000u) + off - 0x800000u;
}

/* Stage 1 for vertex column i, component at byte c of a vertex:
 * L = U(i, j) * (S - b) + U(i, j+1) * b, UQ16.(F+s) (< 2^30), then
 * L' = (L + 2^(r-1)) >> r, UQ16.(F+h-s). */
static inline uint32_t column(const mesh_row *m, uint32_t i, unsigned c)
{
    const size_t o = (size_t)i * m->esz + c;
    uint32_t l = ld_vertex(m->top + o, m->efmt, m->off) * m->nb +
                 ld_vertex(m->bot + o, m->efmt, m->off) * m->b; /* UQ16.(F+s) */
    return (l + m->rnd1) >> m->r;                               /* UQ16.(F+h-s) */
}

/* Stores of COORD entries: byte-wise, or, on a little-endian target, one
 * 32-bit store (u16 entries) or a 32-bit and a 16-bit one (u24). The
 * builtin keeps them single stores in a freestanding build. */
#if defined(__GNUC__)
#define FXD_MESH_MEMCPY __builtin_memcpy
#else
#define FXD_MESH_MEMCPY memcpy
#endif

static inline void put_u16_pair(uint8_t *e, uint32_t qx, uint32_t qy)
{
#if FXD_LITTLE_ENDIAN
    uint32_t w = qx | qy << 16;
    FXD_MESH_MEMCPY(e, &w, 4);
#else
    e[0] = (uint8_t)qx;
    e[1] = (uint8_t)(qx >> 8);
    e[2] = (uint8_t)qy;
    e[3] = (uint8_t)(qy >> 8);
#endif
}

static inline void put_u24_pair(uint8_t *e, uint32_t qx, uint32_t qy)
{
#if FXD_LITTLE_ENDIAN
    uint32_t w = qx | qy << 24;
    uint16_t t = (uint16_t)(qy >> 8);
    FXD_MESH_MEMCPY(e, &w, 4);
    FXD_MESH_MEMCPY(e + 4, &t, 2);
#else
    e[0] = (uint8_t)qx;
    e[1] = (uint8_t)(qx >> 8);
    e[2] = (uint8_t)(qx >> 16);
    e[3] = (uint8_t)qy;
    e[4] = (uint8_t)(qy >> 8);
    e[5] = (uint8_t)(qy >> 16);
#endif
}

#if FXD_SMALL_CODE
/* One store for both entry formats (esz 4: u16, 6: u24). */
#define put_pair(e, qx, qy) (esz == 4u ? put_u16_pair(e, qx, qy) : put_u24_pair(e, qx, qy))
#endif

/* One stretch of pixels inside a cell: P steps by (dx, dy); round
 * (+ 2^(h-1) >> h, UQ16.F offset by O), remove O (wrapping above the
 * largest position when q < O), clamp (CLAMP 1), store. */
#define FXD_MESH_RUN(put, esz, CLAMP)                                          \
    for (k = 0; k < run; k++, e += (esz)) {                                    \
        uint32_t qx = ((px + rnd2) >> h) - offx, qy = ((py + rnd2) >> h) - offy; \
        if ((CLAMP) && qx > xmax)                                              \
            qx = (qx & 0x80000000u) != 0u ? 0u : xmax;                         \
        if ((CLAMP) && qy > ymax)                                              \
            qy = (qy & 0x80000000u) != 0u ? 0u : ymax;                         \
        put(e, qx, qy);                                                        \
        px += dx;                                                              \
        py += dy;                                                              \
    }

/* Position P, UQ16.(F+h), rounded and unoffset by o, within [0, max]? */
#define FXD_MESH_IN(P, o, max) (((((P) + rnd2) >> h) - (o)) <= (max))

/* Stage 2: positions of pixels x .. x + n - 1 of the row as COORD entries
 * (ofmt U16 or U24) at e. P(a) = L'(i) * 2^s + a * (L'(i+1) - L'(i)),
 * UQ16.(F+h) (< 2^31), stepped by the difference modulo 2^32; stepping S
 * times from a = 0 lands exactly on L'(i+1) * 2^s, the next cell's start. */
static void gen_chunk(const mesh_row *m, uint32_t x, uint32_t n, uint8_t *e, unsigned ofmt)
{
    const uint32_t S = 1u << m->s, rnd2 = m->rnd2, offx = m->off + m->ox, offy = m->off + m->oy;
    const uint32_t xmax = m->xmax, ymax = m->ymax;
    const unsigned cy = m->half, h = m->h;
#if FXD_SMALL_CODE
    const unsigned esz = ofmt == FXD_EFMT_COORD_U16 ? 4u : 6u;
#endif
    uint32_t i = x >> m->s, a = x & (S - 1u);
    uint32_t lx = column(m, i, 0), ly = column(m, i, cy);
    uint32_t dx = column(m, i + 1u, 0) - lx, dy = column(m, i + 1u, cy) - ly;
    uint32_t px = (lx << m->s) + a * dx, py = (ly << m->s) + a * dy; /* UQ16.(F+h) */

    for (;;) {
        uint32_t run = S - a < n ? S - a : n, k;
        /* P is linear along the stretch and q monotonic in P: when both
         * ends need no clamp, no pixel between them does. */
        const uint32_t ex = px + (run - 1u) * dx, ey = py + (run - 1u) * dy;
        const int inside = !FXD_SMALL_CODE && FXD_MESH_IN(px, offx, xmax) &&
                           FXD_MESH_IN(ex, offx, xmax) && FXD_MESH_IN(py, offy, ymax) &&
                           FXD_MESH_IN(ey, offy, ymax);
#if FXD_SMALL_CODE
        (void)inside;
        FXD_MESH_RUN(put_pair, esz, 1)
#else
        if (ofmt == FXD_EFMT_COORD_U16) {
            if (inside)
                FXD_MESH_RUN(put_u16_pair, 4u, 0)
            else
                FXD_MESH_RUN(put_u16_pair, 4u, 1)
        } else {
            if (inside)
                FXD_MESH_RUN(put_u24_pair, 6u, 0)
            else
                FXD_MESH_RUN(put_u24_pair, 6u, 1)
        }
#endif
        n -= run;
        if (n == 0u)
            break;
        /* the next cell: L'(i) becomes the old L'(i+1); px, py are there */
        a = 0;
        i++;
        lx += dx;
        ly += dy;
        dx = column(m, i + 1u, 0) - lx;
        dy = column(m, i + 1u, cy) - ly;
    }
}
#undef FXD_MESH_RUN
#undef FXD_MESH_IN

unsigned fxdi_mesh_chunk_format(const fxd_map_plane *mp)
{
    return ((mp->src_width - 1u) << mp->frac_bits) <= 0xFFFFu &&
                   ((mp->src_height - 1u) << mp->frac_bits) <= 0xFFFFu
               ? (unsigned)FXD_EFMT_COORD_U16
               : (unsigned)FXD_EFMT_COORD_U24;
}

/* The chunked path: positions of pixels [x0, x1) of the row a chunk at a
 * time as COORD entries in buf, then the dense row kernel. */
static void run_chunked(const fxdi_kernels *k, const mesh_row *m, fxd_map_plane *chunk,
                        uint8_t *buf, uint32_t x0, uint32_t x1, const uint8_t *src, size_t ss,
                        uint8_t *d, unsigned nch, unsigned lane, const uint8_t *fill)
{
    const unsigned px = lane == 0u ? nch : (lane - 1u) >> 1 ? 4u : 2u;
    while (x0 < x1) {
        uint32_t n = x1 - x0 < FXD_MESH_CHUNK ? x1 - x0 : FXD_MESH_CHUNK;
        gen_chunk(m, x0, n, buf, chunk->entry_format);
        chunk->width = n;
        chunk->row_bytes = (size_t)n * chunk->entry_size;
        fxdi_row(k, chunk, buf, src, ss, d + (size_t)x0 * px, nch, lane, fill);
        x0 += n;
    }
}

#if FXDI_HAVE_SSE2 || FXDI_HAVE_AVX2 || FXDI_HAVE_NEON
/* The fused path (remap_internal.h, "Mesh row kernels"): a kernel call
 * does at most FXDI_MESH_STRETCH pixels, whose cells' column stage is on
 * the stack (6 x FXDI_MESH_NCOL x 4 bytes, 6.4 KB; SIMD builds only). */
#define FXDI_MESH_NCOL (FXDI_MESH_STRETCH / 4u + 2u + FXDI_MESH_PAD)

/* The same through an architecture's vectorised column stage. */
static void mesh_cols_simd(const mesh_row *m, fxdi_mesh_cols_fn fn, uint32_t i0, uint32_t nc,
                           uint32_t *col)
{
    uint32_t lx[FXDI_MESH_NCOL], ly[FXDI_MESH_NCOL];
    fxdi_mesh_stage st;
    st.vb = m->b;
    st.nvb = m->nb;
    st.off = m->off;
    st.rnd1 = m->rnd1;
    st.bias = m->rnd2 - (m->off << m->h);
    st.r = m->r;
    st.s = m->s;
    st.esz = m->esz;
    st.avail = m->gw - i0;
    fn(m->top + (size_t)i0 * m->esz, m->bot + (size_t)i0 * m->esz, nc, &st, lx, ly, col,
       col + FXDI_MESH_NCOL, col + 2u * FXDI_MESH_NCOL, col + 3u * FXDI_MESH_NCOL);
    if ((m->ox | m->oy) != 0u) { /* the biases less ox << h, oy << h (mesh_init) */
        uint32_t k, *bx = col, *by = col + 2u * FXDI_MESH_NCOL;
        for (k = 0; k < nc; k++) {
            bx[k] -= m->ox << m->h;
            by[k] -= m->oy << m->h;
        }
    }
}

/* The column stage of cells i0 .. i0 + nc - 1, as the kernels take it:
 * b = (L'(i) << s) + 2^(h-1) - (O << h), d = L'(i+1) - L'(i), both modulo
 * 2^32 (UQ16.(F+h) before the offset), then FXDI_MESH_PAD zeros. */
static void mesh_cols(const mesh_row *m, uint32_t i0, uint32_t nc, uint32_t *col)
{
    uint32_t *bx = col, *dx = col + FXDI_MESH_NCOL, *by = dx + FXDI_MESH_NCOL,
             *dy = by + FXDI_MESH_NCOL;
    const uint32_t bias = m->rnd2 - (m->off << m->h);
    uint32_t k, lx = column(m, i0, 0), ly = column(m, i0, m->half);
    for (k = 0; k < nc; k++) {
        const uint32_t nx = column(m, i0 + k + 1u, 0), ny = column(m, i0 + k + 1u, m->half);
        bx[k] = (lx << m->s) + bias - (m->ox << m->h);
        by[k] = (ly << m->s) + bias - (m->oy << m->h);
        dx[k] = nx - lx;
        dy[k] = ny - ly;
        lx = nx;
        ly = ny;
    }
    for (; k < nc + FXDI_MESH_PAD; k++)
        bx[k] = dx[k] = by[k] = dy[k] = 0;
}

/* Pixels [x0, x1) of the row: the leading pixels up to a multiple of the
 * kernel's step and the trailing ones past the last multiple take the
 * chunked path, the rest the kernel, FXDI_MESH_STRETCH pixels a call. */
static void run_fused(const fxdi_kernels *k, const mesh_row *m, fxdi_mesh_fn fn, uint32_t step,
                      fxdi_mesh_cols_fn cfn, fxd_map_plane *chunk, uint8_t *buf, uint32_t x0,
                      uint32_t x1, const uint8_t *src, size_t ss, uint8_t *d, unsigned nch,
                      const uint8_t *fill)
{
    uint32_t col[4u * FXDI_MESH_NCOL];
    fxdi_mesh_cols c;
    uint32_t a = (x0 + step - 1u) & ~(step - 1u), b;
    if (a >= x1) {
        run_chunked(k, m, chunk, buf, x0, x1, src, ss, d, nch, 0, fill);
        return;
    }
    b = a + ((x1 - a) & ~(step - 1u));
    run_chunked(k, m, chunk, buf, x0, a, src, ss, d, nch, 0, fill);
    c.bx = col;
    c.dx = col + FXDI_MESH_NCOL;
    c.by = col + 2u * FXDI_MESH_NCOL;
    c.dy = col + 3u * FXDI_MESH_NCOL;
    c.xmax = m->xmax;
    c.ymax = m->ymax;
    c.s = m->s;
    c.h = m->h;
    c.F = chunk->frac_bits;
    while (a < b) {
        const uint32_t n = b - a < FXDI_MESH_STRETCH ? b - a : FXDI_MESH_STRETCH;
        const uint32_t i0 = a >> m->s, nc = ((a + n - 1u) >> m->s) - i0 + 1u;
        c.i0 = i0;
        if (cfn != NULL)
            mesh_cols_simd(m, cfn, i0, nc, col);
        else
            mesh_cols(m, i0, nc, col);
        fn(&c, a, n, src, ss, chunk->src_width, chunk->src_height, d + (size_t)a * nch);
        a += n;
    }
    run_chunked(k, m, chunk, buf, b, x1, src, ss, d, nch, 0, fill);
}
#endif

void fxdi_mesh_run(const fxdi_kernels *k, const fxd_map_plane *mp, unsigned nch, unsigned lane,
                   const uint8_t *src, size_t ss, uint8_t *dst, size_t ds, const uint8_t *fill,
                   const fxd_rect *o, uint32_t wy, uint32_t wh)
{
    const unsigned px = lane == 0u ? nch : (lane - 1u) >> 1 ? 4u : 2u;
    uint8_t buf[FXD_MESH_CHUNK * 6u];
    fxd_map_plane chunk; /* a dense COORD plane describing buf */
    mesh_row m;
    uint32_t y;
    const unsigned ofmt = fxdi_mesh_chunk_format(mp);
#if FXDI_HAVE_SSE2 || FXDI_HAVE_AVX2 || FXDI_HAVE_NEON
    /* the fused kernel (planar layouts), under the row kernels' conditions */
    const fxdi_mesh_set *ms = k->mesh;
    fxdi_mesh_fn fn = NULL;
    uint32_t step = 1;
    if (ms != NULL && lane == 0u && nch >= 1u && nch <= 4u && ms->fn[nch - 1u] != NULL &&
        mp->src_width >= 2u && wh >= 2u && ss >= (size_t)mp->src_width * nch &&
        ss <= FXDI_SIMD_MAX_STRIDE) {
        fn = ms->fn[nch - 1u];
        step = ms->step[nch - 1u];
    }
#endif

    mesh_init(mp, &m, 0, wy << mp->frac_bits);
    memset(&chunk, 0, sizeof chunk);
    chunk.type = FXD_SECT_COORD;
    chunk.height = 1;
    chunk.src_width = mp->src_width;
    chunk.src_height = wh;
    chunk.frac_bits = mp->frac_bits;
    chunk.entry_format = (uint8_t)ofmt;
    chunk.entry_size = (uint8_t)(ofmt == FXD_EFMT_COORD_U16 ? 4u : 6u);
    chunk.entries = buf;

    for (y = o->y; y < o->y + o->h; y++) {
        uint8_t *d = dst + (size_t)y * ds;
#if FXD_SMALL_CODE /* whole rows */
        const uint32_t xb = mp->width;
        uint32_t x0, x1, end = 0;
#else
        const uint32_t xb = o->x + o->w;
        uint32_t x0, x1, end = o->x;
#endif
        fxdi_span_it it;
        mesh_set_row(mp, &m, y);
        fxdi_span_first(mp, y, &it);
        while (fxdi_span_get(&it, &x0, &x1)) {
#if !FXD_SMALL_CODE /* (a small build: whole rows) */
            x0 = x0 > end ? x0 : end; /* the span's part inside [o->x, xb) */
            x1 = x1 < xb ? x1 : xb;
            if (x0 >= x1)
                continue;
#endif
            fxdi_fill_layout(d + (size_t)end * px, x0 - end, nch, lane, fill);
#if FXDI_HAVE_SSE2 || FXDI_HAVE_AVX2 || FXDI_HAVE_NEON
            if (fn != NULL)
                run_fused(k, &m, fn, step, ms->cols, &chunk, buf, x0, x1, src, ss, d, nch,
                          fill);
            else
#endif
                run_chunked(k, &m, &chunk, buf, x0, x1, src, ss, d, nch, lane, fill);
            end = x1;
        }
        fxdi_fill_layout(d + (size_t)end * px, xb - end, nch, lane, fill);
    }
}

void fxdi_mesh_chunk(const fxd_map_plane *mp, uint32_t y, uint32_t x, uint32_t n, uint8_t *e,
                     unsigned ofmt, uint32_t ox, uint32_t oy)
{
    mesh_row m;
    mesh_init(mp, &m, ox, oy);
    mesh_set_row(mp, &m, y);
    gen_chunk(&m, x, n, e, ofmt);
}

void fxdi_span_first(const fxd_map_plane *mp, uint32_t y, fxdi_span_it *it)
{
    uint32_t e = fxdi_le32(mp->spans + (size_t)y * 4u);
    it->next = 0;
    if ((e & FXD_SPAN_MULTI) != 0u) {
        it->next = mp->span_list + (size_t)(e & ~FXD_SPAN_MULTI) * 4u;
        e = fxdi_le32(it->next);
        it->next += 4;
    }
    it->e = e;
    it->more = 1;
}

int fxdi_span_get(fxdi_span_it *it, uint32_t *x0, uint32_t *x1)
{
    if (!it->more)
        return 0;
    *x0 = it->e & 0xFFFFu;
    *x1 = (it->e >> 16) & 0x7FFFu;
    if (it->next != 0 && (it->e & FXD_SPAN_LAST) == 0u) {
        it->e = fxdi_le32(it->next);
        it->next += 4;
    } else {
        it->more = 0;
    }
    return 1;
}

#endif /* !FXD_NO_MESH */

/* (the tile and window paths fill through it too) */
#if !FXD_NO_MESH || !FXD_NO_TILES || !FXD_NO_SLICE
void fxdi_fill_layout(uint8_t *d, uint32_t n, unsigned nch, unsigned lane, const uint8_t *fill)
{
    /* a 4:2:2 lane: its samples at +0 (and +2 for V) of each 2- or 4-byte pixel */
    const unsigned uv = (lane - 1u) >> 1, px = lane == 0u ? nch : uv ? 4u : 2u;
    const unsigned ns = lane == 0u ? nch : uv ? 2u : 1u, step = lane == 0u ? 1u : 2u;
    uint32_t i;
    unsigned c;
    if (lane != 0u)
        d += (lane - 1u) & 1u;
    for (i = 0; i < n; i++, d += px)
        for (c = 0; c < ns; c++)
            d[c * step] = fill[c];
}

#endif

#if FXD_NO_MESH
/* A build without mesh maps (config.h) opens no mesh plane. */
int fxd_mesh_positions(const fxd_map_plane *mp, uint32_t y, uint32_t x0, uint32_t n,
                       uint32_t *qx, uint32_t *qy)
{
    (void)mp;
    (void)y;
    (void)x0;
    (void)n;
    (void)qx;
    (void)qy;
    return FXD_E_UNSUPPORTED;
}

int fxd_mesh_row_spans(const fxd_map_plane *mp, uint32_t y, uint32_t *xs, uint32_t max,
                       uint32_t *count)
{
    (void)mp;
    (void)y;
    (void)xs;
    (void)max;
    (void)count;
    return FXD_E_UNSUPPORTED;
}
#else
int fxd_mesh_positions(const fxd_map_plane *mp, uint32_t y, uint32_t x0, uint32_t n,
                       uint32_t *qx, uint32_t *qy)
{
    uint8_t buf[FXD_MESH_CHUNK * 6u];
    mesh_row m;
    uint32_t k;
    if (mp == NULL || mp->type != FXD_SECT_MESH || mp->entries == NULL || qx == NULL ||
        qy == NULL || y >= mp->height || x0 > mp->width || n > mp->width - x0)
        return FXD_E_ARG;
    mesh_init(mp, &m, 0, 0);
    mesh_set_row(mp, &m, y);
    while (n > 0u) {
        uint32_t c = n < FXD_MESH_CHUNK ? n : FXD_MESH_CHUNK;
        gen_chunk(&m, x0, c, buf, FXD_EFMT_COORD_U24);
        for (k = 0; k < c; k++) {
            *qx++ = fxdi_le24(buf + 6u * k);
            *qy++ = fxdi_le24(buf + 6u * k + 3u);
        }
        x0 += c;
        n -= c;
    }
    return FXD_OK;
}

int fxd_mesh_row_spans(const fxd_map_plane *mp, uint32_t y, uint32_t *xs, uint32_t max,
                       uint32_t *count)
{
    uint32_t x0, x1, n = 0;
    fxdi_span_it it;
    if (mp == NULL || mp->type != FXD_SECT_MESH || mp->spans == NULL || count == NULL ||
        y >= mp->height || (xs == NULL && max != 0u))
        return FXD_E_ARG;
    fxdi_span_first(mp, y, &it);
    while (fxdi_span_get(&it, &x0, &x1)) {
        if (x0 == x1)
            continue; /* the empty row */
        if (n < max) {
            xs[2u * n] = x0;
            xs[2u * n + 1u] = x1;
        }
        n++;
    }
    *count = n;
    return FXD_OK;
}
#endif /* FXD_NO_MESH */
