/*
 * mapgen.c - build a v1 map file in memory from a coordinate function.
 *
 * Layout written (see mapfile.h): 64-byte header, section table at 64,
 * then the sections in table order: full-resolution map, chroma map (when
 * a siting is given), TEXT (when text is given). Each section starts at a
 * multiple of FXD_MAP_SECTION_ALIGN; the gaps and the tail up to the file
 * size (also a multiple) are zero. Every field is stored byte by byte,
 * little-endian.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/model.h"
#include "fxdewarp/status.h"
#include "mapgen_internal.h" /* put_u16/u24/u32, align_up, siting_offset */

#define MAX_SECTIONS 3u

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

/* Bytes per entry (local: the core's table may not be linked in). */
static unsigned efmt_size(unsigned efmt)
{
    return efmt == FXD_EFMT_COORD_U16 ? 4u : efmt == FXD_EFMT_COORD_U24 ? 6u : 12u;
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

typedef struct section {
    uint32_t type, plane, flags;
    uint64_t offset, size;
    uint32_t width, height;     /* output plane (entries) */
    uint32_t src_w, src_h;      /* source plane it reads */
    unsigned efmt, esize;
    double ox, oy;              /* chroma site offset in luma pixels */
    unsigned ky;                /* chroma rows: 2 luma rows a chroma row (4:2:0), 1 (4:2:2) */
} section;

/* Write one entry at p: (qx, qy) in Q.F, or the invalid marker. */
static void put_entry(uint8_t *p, unsigned efmt, unsigned frac_bits, int valid,
                      uint32_t qx, uint32_t qy)
{
    uint32_t one = 1u << frac_bits, fx, fy;
    switch (efmt) {
    case FXD_EFMT_COORD_U16:
        put_u16(p, valid ? qx : 0xFFFFu);
        put_u16(p + 2, valid ? qy : 0xFFFFu);
        break;
    case FXD_EFMT_COORD_U24:
        put_u24(p, valid ? qx : 0xFFFFFFu);
        put_u24(p + 3, valid ? qy : 0xFFFFFFu);
        break;
    default: /* FXD_EFMT_WEIGHTS_U16: weights Q0.2F, sum 2^(2F) */
        if (!valid) {
            put_u16(p, 0xFFFFu);
            put_u16(p + 2, 0xFFFFu);
            memset(p + 4, 0, 8);
            break;
        }
        fx = qx & (one - 1);
        fy = qy & (one - 1);
        put_u16(p, qx >> frac_bits);
        put_u16(p + 2, qy >> frac_bits);
        put_u16(p + 4, (one - fx) * (one - fy)); /* w00: (x0,   y0) */
        put_u16(p + 6, fx * (one - fy));         /* w01: (x0+1, y0) */
        put_u16(p + 8, (one - fx) * fy);         /* w10: (x0,   y0+1) */
        put_u16(p + 10, fx * fy);                /* w11: (x0+1, y0+1) */
        break;
    }
}

/* Fill a map section's entries, row-major. Output site (i, j) of the plane
 * is full-resolution position (2i + ox, ky j + oy) for chroma, (i, j) for the
 * full plane; the source position comes back in full-resolution pixels and
 * is mapped onto the section's source plane the same way. */
static void fill_map(uint8_t *p, const section *s, int chroma, unsigned frac_bits,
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
            put_entry(p, s->efmt, frac_bits, ok, qx, qy);
            p += s->esize;
        }
    }
}

int fxd_mapgen_build(uint32_t out_w, uint32_t out_h, uint32_t src_w, uint32_t src_h,
                     fxd_coord_fn fn, void *ctx, const fxd_mapgen_opts *opts,
                     uint8_t **out, size_t *out_len)
{
    fxd_mapgen_opts o = opts ? *opts : fxd_mapgen_opts_default();
    section sec[MAX_SECTIONS];
    uint32_t nsect = 0, k;
    size_t text_len = 0;
    uint64_t end;
    void *mem;
    uint8_t *buf;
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

    memset(sec, 0, sizeof sec);
    /* Full-resolution map, then chroma. */
    for (k = 0; k < (o.siting != FXD_SITING_NONE ? 2u : 1u); k++) {
        section *s = &sec[nsect++];
        s->type = o.kind == FXD_KIND_WEIGHTS ? FXD_SECT_WEIGHTS : FXD_SECT_COORD;
        s->plane = k ? siting_plane(o.siting) : FXD_PLANE_FULL;
        s->flags = FXD_MAP_SECT_CRITICAL;
        s->ky = k ? siting_ky(o.siting) : 1u;
        s->width = k ? (out_w + 1) / 2 : out_w;
        s->height = k && s->ky == 2u ? (out_h + 1) / 2 : out_h;
        s->src_w = k ? (src_w + 1) / 2 : src_w;
        s->src_h = k && s->ky == 2u ? (src_h + 1) / 2 : src_h;
        if ((st = pick_format(&o, s->src_w, s->src_h, &s->efmt)) != FXD_OK)
            return st;
        s->esize = efmt_size(s->efmt);
        s->size = (uint64_t)s->width * s->height * s->esize;
        if (k)
            siting_offset(o.siting, &s->ox, &s->oy);
    }
    if (text_len > 0) {
        section *s = &sec[nsect++];
        s->type = FXD_SECT_TEXT;
        s->plane = 0;
        s->flags = 0;
        s->size = text_len;
    }

    /* Offsets: first section after the table, each at the next multiple of 16. */
    end = FXD_MAP_HEADER_SIZE + (uint64_t)nsect * FXD_MAP_SECTION_ENTRY_SIZE;
    for (k = 0; k < nsect; k++) {
        sec[k].offset = align_up(end);
        end = sec[k].offset + sec[k].size;
    }
    end = align_up(end);
    if (end > UINT32_MAX || end > SIZE_MAX)
        return FXD_E_OVERFLOW;

    if (posix_memalign(&mem, FXD_MAP_ALIGN, (size_t)end) != 0)
        return FXD_E_NOMEM;
    buf = (uint8_t *)mem;
    memset(buf, 0, (size_t)end);

    /* Header (the CRCs last). */
    memcpy(buf + FXD_MAP_OFF_MAGIC, FXD_MAP_MAGIC, FXD_MAP_MAGIC_LEN);
    put_u16(buf + FXD_MAP_OFF_VMAJOR, FXD_MAP_VERSION_MAJOR);
    put_u16(buf + FXD_MAP_OFF_VMINOR, FXD_MAP_VERSION_MINOR);
    put_u32(buf + FXD_MAP_OFF_HSIZE, FXD_MAP_HEADER_SIZE);
    put_u32(buf + FXD_MAP_OFF_FSIZE, (uint32_t)end);
    put_u32(buf + FXD_MAP_OFF_OUT_W, out_w);
    put_u32(buf + FXD_MAP_OFF_OUT_H, out_h);
    put_u32(buf + FXD_MAP_OFF_SRC_W, src_w);
    put_u32(buf + FXD_MAP_OFF_SRC_H, src_h);
    put_u32(buf + FXD_MAP_OFF_NSECT, nsect);
    put_u32(buf + FXD_MAP_OFF_SECT_OFF, FXD_MAP_HEADER_SIZE);
    buf[FXD_MAP_OFF_SITING] = (uint8_t)o.siting;
    put_u32(buf + FXD_MAP_OFF_FLAGS, 0);
    put_u32(buf + FXD_MAP_OFF_RESERVED1, 0);

    /* Section table and sections. */
    for (k = 0; k < nsect; k++) {
        const section *s = &sec[k];
        uint8_t *d = buf + FXD_MAP_HEADER_SIZE + k * FXD_MAP_SECTION_ENTRY_SIZE;
        int is_map = s->type != FXD_SECT_TEXT;
        put_u32(d + FXD_MAP_SOFF_TYPE, s->type);
        put_u16(d + FXD_MAP_SOFF_PLANE, s->plane);
        put_u16(d + FXD_MAP_SOFF_FLAGS, s->flags);
        put_u32(d + FXD_MAP_SOFF_OFFSET, (uint32_t)s->offset);
        put_u32(d + FXD_MAP_SOFF_SIZE, (uint32_t)s->size);
        if (is_map) {
            put_u32(d + FXD_MAP_SOFF_WIDTH, s->width);
            put_u32(d + FXD_MAP_SOFF_HEIGHT, s->height);
            d[FXD_MAP_SOFF_FRAC] = (uint8_t)o.frac_bits;
            d[FXD_MAP_SOFF_WBITS] = (uint8_t)(s->type == FXD_SECT_WEIGHTS ? 2 * o.frac_bits : 0);
            d[FXD_MAP_SOFF_EFMT] = (uint8_t)s->efmt;
            d[FXD_MAP_SOFF_ESIZE] = (uint8_t)s->esize;
            fill_map(buf + s->offset, s, s->plane != FXD_PLANE_FULL, o.frac_bits, fn, ctx);
        } else {
            memcpy(buf + s->offset, o.text, text_len);
        }
    }

    put_u32(buf + FXD_MAP_OFF_PAYLOAD_CRC,
            fxd_crc32(0, buf + FXD_MAP_HEADER_SIZE, (size_t)end - FXD_MAP_HEADER_SIZE));
    put_u32(buf + FXD_MAP_OFF_HEADER_CRC, fxd_crc32(0, buf, FXD_MAP_OFF_HEADER_CRC));
    *out = buf;
    *out_len = (size_t)end;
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
