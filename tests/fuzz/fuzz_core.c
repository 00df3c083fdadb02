/*
 * fuzz_core.c - libFuzzer harness for the integer core as a whole: a
 * fuzzed map (fxd_map_open) applied to an image of the map's size in a
 * fuzzed format, with fuzzed strides and row bands, through every row
 * kernel this build and CPU have (fxd_remap, fxd_remap_frame,
 * fxd_remap_plane_u8, fxd_remap_tile).
 *
 * Input: FUZZ_CORE_PARAMS bytes of parameters (below), then the map. The
 * harness recomputes the map's CRCs (fuzz_mapfix.h) before opening it,
 * so the reader's semantic checks and the kernels see fuzzed maps. Every
 * plane is its own heap block of exactly (rows - 1) * stride + row bytes,
 * so AddressSanitizer catches a read or write outside any image.
 *
 * With a tile plan, every tile through fxd_remap_tile from and into
 * buffers of exactly its rectangles must give the whole frame's bytes.
 *
 * Promises checked: a remap of a valid band returns FXD_OK (for a format
 * with chroma planes FXD_OK or FXD_E_FORMAT, as the map's chroma plane
 * decides; FXD_OK for 4:2:0 with a 4:2:0 chroma plane), writes nothing outside the band's
 * rows (luma [y0, y1), chroma [ceil(y0/2), ceil(y1/2))) nor in the padding
 * of a row, and every kernel gives the scalar reference's bytes; a call
 * with a wrong size or a short stride fails with its code and writes
 * nothing.
 *
 * Parameters: p[0] map fixes beyond the CRCs (FUZZ_FIX_SIZE, _MAGIC);
 * p[1] pixel format; p[2], p[3] source and destination stride padding
 * (3 bits plane 0, 3 bits the chroma planes); p[4..5], p[6..7] the band;
 * p[8] plane_u8: channels (bits 0-1), chroma plane (bit 2), whole frame
 * (bit 3), the error calls (bit 4); p[9..10] the plane_u8 band; p[11]
 * fill values; p[12..15] the pixel seed.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/image.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"
#include "fuzz_mapfix.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FUZZ_CORE_PARAMS 16u
#define IMAGE_BYTES_MAX ((size_t)4 << 20) /* source + destination, all planes */
#define PAT 0xA5u                         /* what the destination holds before a call */

static const fxd_kernel kernels[] = { FXD_KERNEL_SCALAR, FXD_KERNEL_SSE2, FXD_KERNEL_AVX2,
                                      FXD_KERNEL_NEON };

static const size_t pads[8] = { 0, 0, 1, 2, 3, 5, 16, 61 };

typedef struct plane_buf {
    uint32_t w, h;       /* samples per row (groups of bpp bytes), rows */
    size_t row, stride, bytes;
    uint8_t *p;
} plane_buf;

static void plane_geom(plane_buf *b, uint32_t w, uint32_t h, unsigned bpp, size_t pad)
{
    b->w = w;
    b->h = h;
    b->row = (size_t)w * bpp;
    b->stride = b->row + pad;
    b->bytes = (size_t)(h - 1u) * b->stride + b->row;
    b->p = NULL;
}

static uint32_t xs32(uint32_t *s)
{
    uint32_t x = *s;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return *s = x;
}

static void fill_random(uint8_t *p, size_t n, uint32_t *seed)
{
    size_t i;
    for (i = 0; i < n; i++)
        p[i] = (uint8_t)(xs32(seed) >> 24);
}

/* Everything of plane b outside rows [r0, r1) and every row's padding
 * still holds PAT. */
static void check_untouched(const plane_buf *b, uint32_t r0, uint32_t r1)
{
    uint32_t y;
    size_t i;
    for (y = 0; y < b->h; y++) {
        const uint8_t *r = b->p + (size_t)y * b->stride;
        size_t from = (y >= r0 && y < r1) ? b->row : 0;
        size_t to = y + 1u < b->h ? b->stride : b->row;
        for (i = from; i < to; i++)
            if (r[i] != PAT)
                abort();
    }
}

/* The pixel formats of this build: 1 .. pixfmt_count(). */
static unsigned pixfmt_count(void)
{
    static unsigned n;
    if (n == 0u)
        while (fxd_pixfmt_planes((fxd_pixfmt)(n + 1u)) != 0u)
            n++;
    return n;
}

static void band(const uint8_t *p, uint32_t h, uint32_t *y0, uint32_t *y1)
{
    uint32_t a = (uint32_t)p[0] | (uint32_t)p[1] << 8, b = (uint32_t)p[2] | (uint32_t)p[3] << 8;
    *y0 = a % h;
    *y1 = *y0 + 1u + b % (h - *y0);
}

static int alloc_planes(plane_buf *b, unsigned n)
{
    unsigned i;
    for (i = 0; i < n; i++) {
        b[i].p = malloc(b[i].bytes);
        if (b[i].p == NULL)
            return -1;
    }
    return 0;
}

static void free_planes(plane_buf *b, unsigned n)
{
    unsigned i;
    for (i = 0; i < n; i++) {
        free(b[i].p);
        b[i].p = NULL;
    }
}

#define TILES_MAX 256u /* tiles remapped per input */

/* A map with a tile plan (fxdewarp/tile.h): every tile, remapped with
 * fxd_remap_tile from a buffer of exactly its source rectangle (copied out
 * of the frame) into a buffer of exactly its output rectangle, gives the
 * bytes of the whole-frame remap `ref` there. */
static void run_tiles(const fxd_map *m, fxd_pixfmt fmt, const plane_buf *sb, uint8_t *const *ref,
                      const plane_buf *db, const fxd_fill *fill)
{
    const unsigned np = fxd_pixfmt_planes(fmt);
    uint32_t t, n = m->full.tiles_x * m->full.tiles_y;
    if (m->full.tiles == NULL || fmt > FXD_PIX_I420 || (np > 1u && m->chroma.tiles == NULL))
        return;
    if (n > TILES_MAX)
        n = TILES_MAX;
    for (t = 0; t < n; t++) {
        fxd_rect o[FXD_MAX_PLANES], r[FXD_MAX_PLANES];
        plane_buf st[FXD_MAX_PLANES], dt[FXD_MAX_PLANES];
        fxd_const_image src;
        fxd_image dst;
        unsigned i;
        uint32_t y;
        memset(&src, 0, sizeof src);
        memset(&dst, 0, sizeof dst);
        src.fmt = dst.fmt = fmt;
        for (i = 0; i < np; i++) {
            const unsigned bpp = fxd_pixfmt_plane_bpp(fmt, i);
            if (fxd_map_tile(m, i == 0 ? FXD_PLANE_FULL : FXD_PLANE_CHROMA, t, &o[i], &r[i]) !=
                FXD_OK)
                abort();
            if (o[i].w == 0u || o[i].h == 0u || o[i].x + o[i].w > db[i].w ||
                o[i].y + o[i].h > db[i].h || r[i].x + r[i].w > sb[i].w || r[i].y + r[i].h > sb[i].h)
                abort();
            plane_geom(&dt[i], o[i].w, o[i].h, bpp, 0);
            dt[i].p = malloc(dt[i].bytes);
            st[i].p = NULL;
            if (dt[i].p == NULL)
                abort();
            memset(dt[i].p, PAT, dt[i].bytes);
            if (r[i].w != 0u) {
                plane_geom(&st[i], r[i].w, r[i].h, bpp, 0);
                st[i].p = malloc(st[i].bytes);
                if (st[i].p == NULL)
                    abort();
                for (y = 0; y < r[i].h; y++)
                    memcpy(st[i].p + (size_t)y * st[i].stride,
                           sb[i].p + (size_t)(r[i].y + y) * sb[i].stride + (size_t)r[i].x * bpp,
                           st[i].row);
                src.stride[i] = st[i].stride;
            }
            src.data[i] = st[i].p;
            dst.data[i] = dt[i].p;
            dst.stride[i] = dt[i].stride;
        }
        src.width = r[0].w;
        src.height = r[0].h;
        dst.width = o[0].w;
        dst.height = o[0].h;
        if (fxd_remap_tile(m, t, &src, &dst, fill) != FXD_OK)
            abort();
        for (i = 0; i < np; i++) {
            const unsigned bpp = fxd_pixfmt_plane_bpp(fmt, i);
            for (y = 0; y < o[i].h; y++)
                if (memcmp(dt[i].p + (size_t)y * dt[i].stride,
                           ref[i] + (size_t)(o[i].y + y) * db[i].stride + (size_t)o[i].x * bpp,
                           dt[i].row) != 0)
                    abort();
            free(dt[i].p);
            free(st[i].p);
        }
    }
}

/* fxd_remap (or fxd_remap_frame) through every kernel. */
static void run_remap(const fxd_map *m, const uint8_t *p, uint32_t seed)
{
    const fxd_pixfmt fmt = (fxd_pixfmt)(1u + p[1] % pixfmt_count());
    const unsigned np = fxd_pixfmt_planes(fmt);
    /* Formats with a chroma plane need a map with a matching one. */
    const int plain = fmt == FXD_PIX_GRAY8 || fmt == FXD_PIX_RGB24 || fmt == FXD_PIX_RGBA;
    int expect = plain || (fxd_pixfmt_is_420(fmt) && m->chroma.type != 0u &&
                           m->chroma.height < m->full.height) ? FXD_OK : -1;
    const int whole = (p[8] & 8u) != 0;
    plane_buf sb[FXD_MAX_PLANES], db[FXD_MAX_PLANES];
    uint8_t *ref[FXD_MAX_PLANES] = { NULL, NULL, NULL };
    fxd_const_image src;
    fxd_image dst;
    fxd_fill fill;
    uint32_t y0, y1, pw, ph;
    size_t total = 0;
    unsigned i, k;
    int have_ref = 0;

    memset(&src, 0, sizeof src);
    memset(&dst, 0, sizeof dst);
    for (i = 0; i < np; i++) {
        unsigned bpp = fxd_pixfmt_plane_bpp(fmt, i);
        fxd_plane_dims(fmt, i, m->src_width, m->src_height, &pw, &ph);
        plane_geom(&sb[i], pw, ph, bpp, pads[i == 0 ? p[2] & 7u : (p[2] >> 3) & 7u]);
        fxd_plane_dims(fmt, i, m->out_width, m->out_height, &pw, &ph);
        plane_geom(&db[i], pw, ph, bpp, pads[i == 0 ? p[3] & 7u : (p[3] >> 3) & 7u]);
        total += sb[i].bytes + db[i].bytes;
    }
    if (total > IMAGE_BYTES_MAX)
        return;
    if (alloc_planes(sb, np) != 0 || alloc_planes(db, np) != 0)
        abort();
    src.fmt = dst.fmt = fmt;
    src.width = m->src_width;
    src.height = m->src_height;
    dst.width = m->out_width;
    dst.height = m->out_height;
    for (i = 0; i < np; i++) {
        fill_random(sb[i].p, sb[i].bytes, &seed);
        src.data[i] = sb[i].p;
        src.stride[i] = sb[i].stride;
        dst.data[i] = db[i].p;
        dst.stride[i] = db[i].stride;
    }
    fill.v[0] = p[11];
    fill.v[1] = (uint8_t)(p[11] * 7u);
    fill.v[2] = (uint8_t)(p[11] ^ 0x5Au);
    fill.v[3] = (uint8_t)~p[11];
    if (whole) {
        y0 = 0;
        y1 = m->out_height;
    } else {
        band(p + 4, m->out_height, &y0, &y1);
    }

    if ((p[8] & 16u) && expect == FXD_OK && fmt <= FXD_PIX_I420) { /* must fail, write nothing */
        fxd_const_image bad = src;
        fxd_image badd = dst;
        memset(db[0].p, PAT, db[0].bytes);
        bad.width++;
        if (fxd_remap(m, &bad, &dst, NULL, y0, y1) != FXD_E_SIZE)
            abort();
        badd.stride[0] = db[0].row - 1u;
        if (db[0].row > 1u &&
            fxd_remap(m, &src, &badd, NULL, y0, y1) != FXD_E_STRIDE)
            abort();
        if (fxd_remap(m, &src, &dst, NULL, y1, y1) != FXD_E_ARG ||
            fxd_remap(m, &src, &dst, NULL, 0, m->out_height + 1u) != FXD_E_ARG)
            abort();
        check_untouched(&db[0], 0, 0);
    }

    for (k = 0; k < sizeof kernels / sizeof kernels[0]; k++) {
        int st;
        if (fxd_remap_set_kernel(kernels[k]) != FXD_OK)
            continue;
        for (i = 0; i < np; i++)
            memset(db[i].p, PAT, db[i].bytes);
        st = whole ? fxd_remap_frame(m, &src, &dst, &fill)
                   : fxd_remap(m, &src, &dst, (p[11] & 1u) ? NULL : &fill, y0, y1);
        if (expect == -1 && (st == FXD_OK || st == FXD_E_FORMAT))
            expect = st; /* a chroma format: the map decides, the same for every kernel */
        if (st != expect)
            abort();
        if (st != FXD_OK)
            break;
        if (!have_ref) {
            for (i = 0; i < np; i++) { /* subsampled chroma rows: [ceil(y0/2), ceil(y1/2)) */
                const int half = db[i].h < db[0].h;
                uint32_t r0 = half ? y0 / 2u + (y0 & 1u) : y0;
                uint32_t r1 = half ? y1 / 2u + (y1 & 1u) : y1;
                check_untouched(&db[i], r0, r1);
                ref[i] = malloc(db[i].bytes);
                if (ref[i] == NULL)
                    abort();
                memcpy(ref[i], db[i].p, db[i].bytes);
            }
            have_ref = 1;
        } else {
            for (i = 0; i < np; i++)
                if (memcmp(ref[i], db[i].p, db[i].bytes) != 0)
                    abort();
        }
    }
    (void)fxd_remap_set_kernel(FXD_KERNEL_AUTO);
    if (have_ref && whole)
        run_tiles(m, fmt, sb, ref, db, &fill);
    for (i = 0; i < np; i++)
        free(ref[i]);
    free_planes(sb, np);
    free_planes(db, np);
}

/* fxd_remap_plane_u8 on one map plane with 1..4 channels, every kernel. */
static void run_plane(const fxd_map *m, const uint8_t *p, uint32_t seed)
{
    const fxd_map_plane *mp = (p[8] & 4u) && m->chroma.type != 0u ? &m->chroma : &m->full;
    const unsigned nch = 1u + (p[8] & 3u);
    plane_buf sb, db;
    uint8_t *ref = NULL, fill[4];
    uint32_t y0, y1;
    unsigned k;

    plane_geom(&sb, mp->src_width, mp->src_height, nch, pads[(p[2] >> 5) & 7u]);
    plane_geom(&db, mp->width, mp->height, nch, pads[(p[3] >> 5) & 7u]);
    if (sb.bytes + db.bytes > IMAGE_BYTES_MAX)
        return;
    if (alloc_planes(&sb, 1) != 0 || alloc_planes(&db, 1) != 0)
        abort();
    fill_random(sb.p, sb.bytes, &seed);
    fill_random(fill, sizeof fill, &seed);
    p += 9;
    y0 = ((uint32_t)p[0] | (uint32_t)p[1] << 8) % mp->height;
    y1 = y0 + 1u + (uint32_t)p[1] % (mp->height - y0);
    if (fxd_remap_plane_u8(mp, nch, sb.p, sb.stride, db.p, db.stride, NULL, y0, y1) != FXD_E_ARG ||
        fxd_remap_plane_u8(mp, nch, sb.p, sb.row - 1u, db.p, db.stride, fill, y0, y1) !=
            FXD_E_STRIDE ||
        fxd_remap_plane_u8(mp, 5, sb.p, sb.stride, db.p, db.stride, fill, y0, y1) != FXD_E_ARG)
        abort();
    for (k = 0; k < sizeof kernels / sizeof kernels[0]; k++) {
        if (fxd_remap_set_kernel(kernels[k]) != FXD_OK)
            continue;
        memset(db.p, PAT, db.bytes);
        if (fxd_remap_plane_u8(mp, nch, sb.p, sb.stride, db.p, db.stride, fill, y0, y1) != FXD_OK)
            abort();
        if (ref == NULL) {
            check_untouched(&db, y0, y1);
            ref = malloc(db.bytes);
            if (ref == NULL)
                abort();
            memcpy(ref, db.p, db.bytes);
        } else if (memcmp(ref, db.p, db.bytes) != 0) {
            abort();
        }
    }
    (void)fxd_remap_set_kernel(FXD_KERNEL_AUTO);
    free(ref);
    free_planes(&sb, 1);
    free_planes(&db, 1);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *p = data;
    uint8_t *buf = NULL;
    fxd_map m;
    size_t n;
    uint32_t seed;

    if (size < FUZZ_CORE_PARAMS)
        return 0;
    n = size - FUZZ_CORE_PARAMS;
    if (posix_memalign((void **)&buf, FXD_MAP_ALIGN, n ? n : 1) != 0)
        return 0;
    if (n)
        memcpy(buf, data + FUZZ_CORE_PARAMS, n);
    fuzz_map_fix(buf, n, FUZZ_FIX_CRC | (p[0] & (FUZZ_FIX_SIZE | FUZZ_FIX_MAGIC)));
    if (fxd_map_open(&m, buf, n) == FXD_OK) {
        seed = fuzz_get32(p + 12) | 1u;
        run_remap(&m, p, seed);
        run_plane(&m, p, seed ^ 0x9E3779B9u);
    }
    free(buf);
    return 0;
}
