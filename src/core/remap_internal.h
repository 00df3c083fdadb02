/*
 * remap_internal.h - interfaces between the core's own files (not public).
 */
#ifndef FXD_CORE_REMAP_INTERNAL_H
#define FXD_CORE_REMAP_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "fxdewarp/config.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/remap.h"

/* Output layouts of a row: lane 0 is a row of nch interleaved channels
 * (a plane of GRAY8, NV12's UV, RGB24, RGBA...); lane 1 + L is lane L of a
 * packed 4:2:2 row, which fills and reads only its own bytes.
 *
 * Packed 4:2:2 lanes. A YUYV or UYVY frame is remapped as two sample lanes
 * of one plane: the luma lane (one sample a pixel, a pixel every 2 bytes)
 * through the map's full plane, the chroma lane (U at +0 and V at +2 of a
 * chroma column, a column every 4 bytes) through its 4:2:2 chroma plane.
 * Lane L = 2 uv + off (uv 0 luma, 1 chroma) starts at byte `off` of a row:
 * YUYV luma 0, chroma 1; UYVY luma 1, chroma 0. Pixel x of source row y is
 * at src[y ss + 2x + off], chroma column c at src[y ss + 4c + off] (U) and
 * 2 bytes after it (V); output pixel i at d[2i + off], column i at
 * d[4i + off] and d[4i + off + 2]. The SIMD path (plan.c) reads a lane
 * as a plane of 2 (luma) or 4 (chroma) interleaved channels from the
 * plane's first byte (so every read stays inside the plane's
 * (sh - 1) ss + 2 sw or 4 sw bytes), remaps a chunk of it with the
 * architecture's planar kernel into a buffer, and merges the lane's bytes
 * into the output row with the architecture's merge (below), leaving the
 * other lane's bytes as they were. */

/* The scalar reference (remap_ref.c): n dense entries at e (mp's entry
 * format, frac_bits, weight_bits) into n pixels of nch channels at d, or of
 * 4:2:2 lane L at the row d (src and d the plane's and the row's first
 * byte, not the lane's). Every valid entry's 2x2 block lies inside the
 * source plane (the validator's guarantee). */
void fxdi_ref_row(const fxd_map_plane *mp, const uint8_t *e, uint32_t n, const uint8_t *src,
                  size_t ss, uint8_t *d, unsigned nch, const uint8_t *fill);
/* (fxdi_ref_lane: not in a build without 4:2:2, FXD_NO_422.) */
void fxdi_ref_lane(const fxd_map_plane *mp, const uint8_t *e, uint32_t n, const uint8_t *src,
                   size_t ss, uint8_t *d, unsigned lane, const uint8_t *fill);

/* The kernels a plan binds (plan.c): one architecture's row and mesh
 * kernels and its packed 4:2:2 lane merge; NULL is the scalar reference.
 * merge(d, t, bytes, off): d's bytes of parity off from t, the others kept,
 * `bytes` a multiple of merge_bytes. */
struct fxdi_kernel_set;
struct fxdi_mesh_set;
typedef struct fxdi_kernels {
    fxd_kernel id;
    const char *name;
    const struct fxdi_kernel_set *rows;
    const struct fxdi_mesh_set *mesh;
    void (*merge)(uint8_t *d, const uint8_t *t, size_t bytes, unsigned off);
    unsigned merge_bytes;
} fxdi_kernels;

/* Kernel k's set (FXD_KERNEL_AUTO: the fastest this build and CPU offer);
 * NULL when this build or CPU lacks it. */
const fxdi_kernels *fxdi_kernels_get(fxd_kernel k);

/* The set of the process default (fxd_remap_set_kernel), which the calls
 * that take no plan (fxd_remap, fxd_remap_plane_u8, fxd_remap_tile) bind
 * once per call. */
const fxdi_kernels *fxdi_kernels_default(void);

/* One map row (mp->width entries at e) into one output row through the
 * kernels k: lane 0, nch channels, or 4:2:2 lane - 1 (see above). */
void fxdi_row(const fxdi_kernels *k, const fxd_map_plane *mp, const uint8_t *e,
              const uint8_t *src, size_t ss, uint8_t *d, unsigned nch, unsigned lane,
              const uint8_t *fill);

/* Slice mode's source (plan.h): source rows [first, last] (full-plane
 * rows; 4:2:0 chroma rows [first/2, last/2]) held by a buffer of n rows
 * (n/2 for 4:2:0 chroma) whose row s (s/2) holds row `first`, the rows
 * after it following, wrapping from buffer row n - 1 to row 0: a line
 * buffer is s = 0, n = last - first + 1; a ring of N rows holding row y at
 * y mod N is s = first mod N, n = N. src->data[] are the buffer's row 0.
 * need: the rows the band reads (fxd_plan_band_rows), inside [first,
 * last]; need[0] > need[1] when none. */
typedef struct fxdi_window {
    uint32_t first, last, n, s;
    uint32_t need[2];
} fxdi_window;

/* Output rows [y0, y1) of a frame (remap.c): every map plane over its image
 * planes, 4:2:0 chroma rows [ceil(y0/2), ceil(y1/2)), packed 4:2:2 as two
 * lanes, through the kernels k. The caller has checked map, images and
 * band as fxd_remap() documents; fill holds the format's fill values.
 * bw: 0, or the frame is walked in output blocks of bw x bh (full-plane
 * pixels; even, for the chroma planes' halves). w:
 * NULL, or src is slice mode's window or ring w (positions moved by its
 * first row: the mesh path, or the tile path where a band reads across a
 * ring's end). */
void fxdi_plan_rows(const fxdi_kernels *k, const fxd_map *map, const fxd_const_image *src,
                    const fxd_image *dst, const uint8_t *fill, uint32_t y0, uint32_t y1,
                    const fxdi_window *w, uint32_t bw, uint32_t bh);

/* Output rectangle o of one map plane in layout (nch, lane) (remap.c):
 * dst is the plane's first row, o in its pixels; whole rows (o->x 0,
 * o->w the plane's width) in a small build. */
struct fxd_rect;
void fxdi_run_plane(const fxdi_kernels *k, const fxd_map_plane *mp, unsigned nch, unsigned lane,
                    const uint8_t *src, size_t ss, uint8_t *dst, size_t ds, const uint8_t *fill,
                    const struct fxd_rect *o);

/* fxd_remap()'s checks of a frame and a band (remap.c), in this order:
 * FXD_E_ARG (NULL, a map without a full plane), FXD_E_FORMAT (formats
 * differ, or the map lacks the chroma the format needs), FXD_E_SIZE,
 * FXD_E_ARG (bad band, a NULL plane), FXD_E_STRIDE. window: src is slice
 * mode's buffer, whose height its caller checks. */
int fxdi_check_frame(const fxd_map *map, const fxd_const_image *src, const fxd_image *dst,
                     uint32_t y0, uint32_t y1, int window);

/* Output rectangle o of plane mp into dst (pitch ds; dst is o's first
 * pixel) in layout (nch, lane) from the buffer src (pitch ss) that holds
 * source rectangle r of the plane (tile.c): positions moved by r's origin,
 * the same row dispatch. Every valid pixel of o must read inside r (a
 * tile plan's guarantee, or a window the slice table covers). */
struct fxd_rect;
/* g: r's rows held by a ring of g->n rows from its row g->s (see
 * fxdi_window; src then is the ring's row 0), or NULL. */
typedef struct fxdi_ring {
    uint32_t n, s;
} fxdi_ring;
void fxdi_tile_plane(const fxdi_kernels *k, const fxd_map_plane *mp, unsigned nch,
                     unsigned lane, const uint8_t *src, size_t ss, uint8_t *dst, size_t ds,
                     const uint8_t *fill, const struct fxd_rect *o, const struct fxd_rect *r,
                     const fxdi_ring *g);

/* Positions of pixels [x, x + n) of row y of the mesh plane mp, moved by
 * (ox, oy) (Q.F: a window's origin, which holds every block they read),
 * as n COORD entries of format ofmt at e (mesh.c). */
void fxdi_mesh_chunk(const fxd_map_plane *mp, uint32_t y, uint32_t x, uint32_t n, uint8_t *e,
                     unsigned ofmt, uint32_t ox, uint32_t oy);

/* The entry format of mesh chunks reading mp's source plane (src_width x
 * src_height at F = frac_bits): COORD_U16 when every position fits below
 * the all-ones marker, as for dense maps, else COORD_U24. The tile path
 * uses it for a tile's rectangle. */
unsigned fxdi_mesh_chunk_format(const fxd_map_plane *mp);

/* Output rectangle o of a mesh plane (mp->type FXD_SECT_MESH, validated)
 * into dst (its first row, pitch ds) in layout (nch, lane) through the kernels k (mesh.c):
 * the fused mesh kernel where k has one for the layout, else positions
 * generated a chunk of FXD_MESH_CHUNK pixels at a time into COORD entries
 * on the stack, then fxdi_row(); pixels outside the row's spans get
 * `fill`, unread. src holds source rows [wy, wy + wh) of the plane (the
 * whole plane: 0, mp->src_height; slice mode: a window that holds every
 * row the band reads), positions moved up by wy. */
void fxdi_mesh_run(const fxdi_kernels *k, const fxd_map_plane *mp, unsigned nch, unsigned lane,
                   const uint8_t *src, size_t ss, uint8_t *dst, size_t ds, const uint8_t *fill,
                   const struct fxd_rect *o, uint32_t wy, uint32_t wh);

/* ---- SIMD row kernels -----------------------------------------------------
 * One file per architecture (remap_sse2.c, remap_avx2.c, remap_neon.c),
 * each compiled on every target and empty unless its FXDI_HAVE_* is 1.
 * fxdi_row() runs a kernel on the leading n & ~(step - 1) entries of
 * a row and the scalar reference on the rest (libyuv's _Any_ pattern).
 *
 * A row kernel does n entries (n a positive multiple of its step) at `e`
 * into n pixels of nch channels at `d`, reading the source plane at `src`:
 * sw x sh pixels (sw, sh >= 2), row pitch `ss` bytes. `bits` is F for the
 * coordinate formats and the weight bits n = 2F for the stored weights.
 * It reproduces the scalar reference bit for bit, writes the fill value
 * (nch bytes at `fill`) for invalid entries without reading the source for
 * them, and reads nothing outside the n entries, the n pixels of `d` and
 * the plane's (sh - 1) * ss + sw * nch bytes (every valid entry's 2x2
 * block lies inside them). Kernels may assume sw * nch <= ss <=
 * FXDI_SIMD_MAX_STRIDE: offsets y0 * ss + x0 * nch then fit a 16x16-bit
 * multiply-add and 31 bits (x0, y0 < FXD_MAX_DIM); the dispatch takes the
 * scalar path for wider strides. */
#define FXDI_SIMD_MAX_STRIDE 32767u

typedef void (*fxdi_row_fn)(const uint8_t *e, uint32_t n, const uint8_t *src, size_t ss,
                            uint32_t sw, uint32_t sh, uint8_t *d, const uint8_t *fill,
                            unsigned bits);

#define FXDI_ROW_KERNEL(name)                                                                \
    void name(const uint8_t *e, uint32_t n, const uint8_t *src, size_t ss, uint32_t sw,       \
              uint32_t sh, uint8_t *d, const uint8_t *fill, unsigned bits)

/* The kernels of one architecture: [entry format - 1][nch - 1]; a NULL
 * kernel means the scalar path; step is a power of two. */
typedef struct fxdi_kernel_set {
    const char *name;
    fxdi_row_fn fn[3][4];
    uint32_t step[3][4];
} fxdi_kernel_set;

#if !FXD_NO_SIMD && FXD_LITTLE_ENDIAN && (defined(__x86_64__) || defined(_M_X64))
#define FXDI_HAVE_SSE2 1
/* remap_avx2.c is compiled with -mavx2 (the Makefile's per-file flags);
 * plan.c binds it only where CPUID and XGETBV say AVX2 is usable. */
#define FXDI_HAVE_AVX2 1
#else
#define FXDI_HAVE_SSE2 0
#define FXDI_HAVE_AVX2 0
#endif

#if !FXD_NO_SIMD && FXD_LITTLE_ENDIAN && (defined(__ARM_NEON) || defined(__ARM_NEON__))
#define FXDI_HAVE_NEON 1
#else
#define FXDI_HAVE_NEON 0
#endif

/* Every kernel an architecture may define; each file's table says which
 * it has. */
#define FXDI_DECLARE_KERNELS(arch)                       \
    extern const fxdi_kernel_set fxdi_kernels_##arch;    \
    FXDI_ROW_KERNEL(fxdi_remap_row_coord_u16_c1_##arch); \
    FXDI_ROW_KERNEL(fxdi_remap_row_coord_u16_c2_##arch); \
    FXDI_ROW_KERNEL(fxdi_remap_row_coord_u16_c3_##arch); \
    FXDI_ROW_KERNEL(fxdi_remap_row_coord_u16_c4_##arch); \
    FXDI_ROW_KERNEL(fxdi_remap_row_coord_u24_c1_##arch); \
    FXDI_ROW_KERNEL(fxdi_remap_row_coord_u24_c2_##arch); \
    FXDI_ROW_KERNEL(fxdi_remap_row_coord_u24_c3_##arch); \
    FXDI_ROW_KERNEL(fxdi_remap_row_coord_u24_c4_##arch); \
    FXDI_ROW_KERNEL(fxdi_remap_row_weights_c1_##arch);   \
    FXDI_ROW_KERNEL(fxdi_remap_row_weights_c2_##arch);   \
    FXDI_ROW_KERNEL(fxdi_remap_row_weights_c3_##arch);   \
    FXDI_ROW_KERNEL(fxdi_remap_row_weights_c4_##arch)

#define FXDI_DECLARE_MERGE(arch) \
    void fxdi_merge_lane_##arch(uint8_t *d, const uint8_t *t, size_t bytes, unsigned off)

#if FXDI_HAVE_SSE2
FXDI_DECLARE_KERNELS(sse2);
FXDI_DECLARE_MERGE(sse2);
#endif
#if FXDI_HAVE_AVX2
FXDI_DECLARE_KERNELS(avx2);
FXDI_DECLARE_MERGE(avx2);
#endif
#if FXDI_HAVE_NEON
FXDI_DECLARE_KERNELS(neon);
FXDI_DECLARE_MERGE(neon);
#endif

/* ---- Mesh row kernels -------------------------------------------------------
 * The fused mesh path (mesh.c): a kernel generates the positions of a
 * stretch of a mesh row in registers and samples the source with them, no
 * entries in memory. mesh.c computes the column stage of the stretch's
 * cells (mesh.h: L'(i) for x and y) once, as
 *   b[k] = (L'(i) << s) + 2^(h-1) - (O << h)    mod 2^32
 *   d[k] = L'(i + 1) - L'(i)                     mod 2^32
 * for cell i = i0 + k. Pixel x = (i << s) + a then has, in a signed
 * 32-bit lane,
 *   pos = clamp((int32_t)(b[k] + a * d[k]) >> h, 0, max)   (arithmetic shift)
 * which is mesh.h's q - O clamped: b + a d is P + 2^(h-1) - (O << h) modulo
 * 2^32, whose true value lies in [-(O << h), (O << h) + 2^(h-1)), inside
 * int32 (O << h <= 2^30), and O << h is a multiple of 2^h.
 *
 * A kernel does pixels x .. x + n - 1 (x a multiple of its step, n a
 * positive multiple of it) into d (n pixels of nch channels), reading only
 * the source plane (sw x sh, pitch ss; the same limits as the row kernels:
 * sw, sh >= 2, sw * nch <= ss <= FXDI_SIMD_MAX_STRIDE) and b, d at k = 0 ..
 * ((x + n - 1) >> s) - i0 + FXDI_MESH_PAD - 1 (vector loads past the
 * stretch's last cell read the padding). Bit-exact with the scalar path. */
#define FXDI_MESH_PAD 8u
/* The most pixels a mesh kernel call does (n <= FXDI_MESH_STRETCH). */
#define FXDI_MESH_STRETCH 1024u

typedef struct fxdi_mesh_cols {
    const uint32_t *bx, *dx, *by, *dy; /* per cell, from cell i0 */
    uint32_t i0;                       /* the first cell */
    uint32_t xmax, ymax;               /* largest positions, Q.F */
    unsigned s, h, F;                  /* step bits, row accumulator extra bits, fraction bits */
} fxdi_mesh_cols;

typedef void (*fxdi_mesh_fn)(const fxdi_mesh_cols *c, uint32_t x, uint32_t n, const uint8_t *src,
                             size_t ss, uint32_t sw, uint32_t sh, uint8_t *d);

#define FXDI_MESH_KERNEL(name)                                                              \
    void name(const fxdi_mesh_cols *c, uint32_t x, uint32_t n, const uint8_t *src, size_t ss, \
              uint32_t sw, uint32_t sh, uint8_t *d)

/* The column stage, vectorised (optional): L'(i) of columns 0 .. nc of
 * the vertex rows top, bot (column 0 first; S16 or S24 vertices, esz 4 or
 * 6 bytes), then b, d of cells 0 .. nc - 1 as above and FXDI_MESH_PAD zeros
 * after them; lx, ly: scratch of nc + 1 + FXDI_MESH_PAD words each.
 * L = U(top) (S - vb) + U(bot) vb, L' = (L + rnd1) >> r (mesh.h). */
typedef struct fxdi_mesh_stage {
    uint32_t vb, nvb;   /* the row's vertical weights b and S - b, Q0.s */
    uint32_t off, rnd1; /* O = 2^(15+F); 2^(r-1) or 0 */
    uint32_t bias;      /* 2^(h-1) - (O << h), modulo 2^32 */
    unsigned r, s, esz;
    uint32_t avail;     /* vertex columns the rows have from column 0 (> nc) */
} fxdi_mesh_stage;

typedef void (*fxdi_mesh_cols_fn)(const uint8_t *top, const uint8_t *bot, uint32_t nc,
                                  const fxdi_mesh_stage *st, uint32_t *lx, uint32_t *ly,
                                  uint32_t *bx, uint32_t *dx, uint32_t *by, uint32_t *dy);

/* One architecture's mesh kernels by channel count ([nch - 1]; NULL: the
 * chunked path of COORD entries); step a power of two, <= 16; cols NULL:
 * the scalar column stage. */
typedef struct fxdi_mesh_set {
    fxdi_mesh_fn fn[4];
    uint32_t step[4];
    fxdi_mesh_cols_fn cols;
} fxdi_mesh_set;

#if FXDI_HAVE_SSE2
extern const fxdi_mesh_set fxdi_mesh_sse2;
#endif
#if FXDI_HAVE_AVX2
extern const fxdi_mesh_set fxdi_mesh_avx2;
#endif
#if FXDI_HAVE_NEON
extern const fxdi_mesh_set fxdi_mesh_neon;
#endif

#endif /* FXD_CORE_REMAP_INTERNAL_H */
