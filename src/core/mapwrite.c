/*
 * mapwrite.c - write a v1 map file into the caller's buffer
 * (docs/mapfile.md; fxdewarp/mapwrite.h). The reader is mapfile.c.
 *
 * Every multi-byte field is stored byte-wise little-endian. Sizes are
 * computed in uint64_t from 32-bit fields and checked against 2^32 before
 * they are stored, so nothing wraps. Not part of what a camera links: the
 * firmware size budget leaves this file out (docs/firmware.md), its own
 * check keeps it freestanding.
 */
#include <string.h>

#include "fxdewarp/mapwrite.h"
#include "fxdewarp/status.h"
#include "le.h"

/* ---- Little-endian stores and layout ---------------------------------- */

static void put16(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static void put24(uint8_t *p, uint32_t v)
{
    put16(p, v);
    p[2] = (uint8_t)(v >> 16);
}

static void put32(uint8_t *p, uint32_t v)
{
    put16(p, v);
    put16(p + 2, v >> 16);
}

/* The next multiple of FXD_MAP_SECTION_ALIGN. */
static uint64_t align_up(uint64_t v)
{
    return (v + (FXD_MAP_SECTION_ALIGN - 1u)) & ~(uint64_t)(FXD_MAP_SECTION_ALIGN - 1u);
}

static uint32_t half_up(uint32_t n)
{
    return n / 2u + (n & 1u);
}

/* ---- The frame ---------------------------------------------------------- */

int fxd_mapw_init(fxd_map_writer *w, uint32_t out_w, uint32_t out_h, uint32_t src_w,
                  uint32_t src_h, unsigned siting)
{
    if (w == NULL || out_w == 0u || out_h == 0u || out_w > FXD_MAX_DIM || out_h > FXD_MAX_DIM ||
        src_w < 2u || src_h < 2u || src_w > FXD_MAX_DIM || src_h > FXD_MAX_DIM ||
        (siting > FXD_SITING_TOPLEFT && !FXD_SITING_IS_422(siting)))
        return FXD_E_ARG;
    /* a chroma source plane is 2 x 2 or more (docs/mapfile.md, step 10) */
    if (siting != FXD_SITING_NONE && (src_w < 3u || (src_h < 3u && !FXD_SITING_IS_422(siting))))
        return FXD_E_ARG;
    memset(w, 0, sizeof *w);
    w->version_minor = FXD_MAP_VERSION_MINOR;
    w->out_width = out_w;
    w->out_height = out_h;
    w->src_width = src_w;
    w->src_height = src_h;
    w->chroma_siting = (uint8_t)siting;
    return FXD_OK;
}

/* A plane id the siting allows, and the plane's output and source sizes. */
typedef struct plane_dims {
    uint32_t w, h, sw, sh;
} plane_dims;

static int get_plane(const fxd_map_writer *w, unsigned plane, plane_dims *d)
{
    const int is422 = FXD_SITING_IS_422(w->chroma_siting);
    d->w = w->out_width;
    d->h = w->out_height;
    d->sw = w->src_width;
    d->sh = w->src_height;
    if (plane == FXD_PLANE_FULL)
        return FXD_OK;
    if (w->chroma_siting == FXD_SITING_NONE ||
        plane != (is422 ? (unsigned)FXD_PLANE_CHROMA422 : (unsigned)FXD_PLANE_CHROMA))
        return FXD_E_ARG;
    d->w = half_up(d->w);
    d->sw = half_up(d->sw);
    if (!is422) {
        d->h = half_up(d->h);
        d->sh = half_up(d->sh);
    }
    return FXD_OK;
}

/* The next section slot, its descriptor started; NULL when the table is full. */
static fxd_map_writer_section *new_section(fxd_map_writer *w, uint32_t type, unsigned plane,
                                           uint16_t flags)
{
    fxd_map_writer_section *s;
    if (w->section_count >= FXD_MAX_SECTIONS)
        return NULL;
    s = &w->sect[w->section_count];
    memset(s, 0, sizeof *s);
    s->desc.type = type;
    s->desc.plane = (uint16_t)plane;
    s->desc.flags = flags;
    return s;
}

/* ---- Sections ----------------------------------------------------------- */

int fxd_mapw_add_dense(fxd_map_writer *w, unsigned plane, unsigned entry_format,
                       unsigned frac_bits)
{
    fxd_map_writer_section *s;
    plane_dims d;
    uint64_t bytes, all;
    unsigned esize = fxd_map_entry_size(entry_format);
    const int weights = entry_format == FXD_EFMT_WEIGHTS_U16;

    if (w == NULL || get_plane(w, plane, &d) != FXD_OK || frac_bits < FXD_FRAC_MIN ||
        frac_bits > (weights ? FXD_FRAC_MAX - 1u : FXD_FRAC_MAX))
        return FXD_E_ARG;
    if (weights) {
        if (d.sw > 0xFFFFu || d.sh > 0xFFFFu) /* x0, y0 below the marker */
            return FXD_E_ARG;
    } else {
        if (entry_format != FXD_EFMT_COORD_U16 && entry_format != FXD_EFMT_COORD_U24)
            return FXD_E_ARG;
        /* the marker stays above the largest valid position, (n - 1) 2^F - 1 */
        all = entry_format == FXD_EFMT_COORD_U24 ? 0xFFFFFFu : 0xFFFFu;
        if (((uint64_t)(d.sw - 1u) << frac_bits) > all ||
            ((uint64_t)(d.sh - 1u) << frac_bits) > all)
            return FXD_E_ARG;
    }
    bytes = (uint64_t)d.w * d.h * esize;
    if (bytes > 0xFFFFFFFFu)
        return FXD_E_OVERFLOW;
    s = new_section(w, weights ? FXD_SECT_WEIGHTS : FXD_SECT_COORD, plane, FXD_MAP_SECT_CRITICAL);
    if (s == NULL)
        return FXD_E_OVERFLOW;
    s->desc.size = (uint32_t)bytes;
    s->desc.width = d.w;
    s->desc.height = d.h;
    s->desc.frac_bits = (uint8_t)frac_bits;
    s->desc.weight_bits = (uint8_t)(weights ? 2u * frac_bits : 0u);
    s->desc.entry_format = (uint8_t)entry_format;
    s->desc.entry_size = (uint8_t)esize;
    s->source = FXD_MAPW_CALLER;
    w->section_count++;
    return FXD_OK;
}

/* Vertices along a side of n pixels: ceil(n / 2^s) + 1. */
static uint32_t grid_dim(uint32_t n, unsigned s)
{
    return ((n + (1u << s) - 1u) >> s) + 1u;
}

int fxd_mapw_add_mesh(fxd_map_writer *w, unsigned plane, unsigned frac_bits, unsigned step,
                      unsigned vertex_format, const int32_t *vertices)
{
    fxd_map_writer_section *s;
    plane_dims d;
    uint32_t gw, gh, k, n;
    int32_t lo, hi;

    if (w == NULL || vertices == NULL || get_plane(w, plane, &d) != FXD_OK ||
        frac_bits < FXD_FRAC_MIN || frac_bits > FXD_FRAC_MAX || step < FXD_MESH_STEP_MIN ||
        step > FXD_MESH_STEP_MAX ||
        (vertex_format != FXD_EFMT_VERTEX_S16 && vertex_format != FXD_EFMT_VERTEX_S24) ||
        ((uint64_t)(d.sw - 1u) << frac_bits) > 0xFFFFFFu ||
        ((uint64_t)(d.sh - 1u) << frac_bits) > 0xFFFFFFu)
        return FXD_E_ARG;
    /* -2^(15+F) <= v <= 2^(15+F) - 1, and an s16 vertex within 16 bits */
    hi = ((int32_t)1 << (FXD_MESH_RANGE_BITS + frac_bits)) - 1;
    lo = -hi - 1;
    if (vertex_format == FXD_EFMT_VERTEX_S16) {
        hi = 32767;
        lo = -32768;
    }
    gw = grid_dim(d.w, step);
    gh = grid_dim(d.h, step);
    n = 2u * gw * gh; /* < 2 * 4098^2: no wrap */
    for (k = 0; k < n; k++)
        if (vertices[k] < lo || vertices[k] > hi)
            return FXD_E_ARG;
    s = new_section(w, FXD_SECT_MESH, plane, FXD_MAP_SECT_CRITICAL);
    if (s == NULL)
        return FXD_E_OVERFLOW;
    s->desc.entry_format = (uint8_t)vertex_format;
    s->desc.entry_size = (uint8_t)fxd_map_entry_size(vertex_format);
    s->desc.size = gw * gh * s->desc.entry_size;
    s->desc.width = gw;
    s->desc.height = gh;
    s->desc.frac_bits = (uint8_t)frac_bits;
    s->desc.weight_bits = (uint8_t)step; /* FXD_MAP_SOFF_STEP */
    s->source = FXD_MAPW_VERTICES;
    s->data = vertices;
    if (w->version_minor < FXD_MAP_VERSION_MINOR_MESH)
        w->version_minor = FXD_MAP_VERSION_MINOR_MESH;
    w->section_count++;
    return FXD_OK;
}

/* One row's spans, n pairs at sp, touching ones merged: returns the count
 * of merged spans (0xFFFFFFFF for a span empty, outside [0, w) or out of
 * order). With `list`, a row of two or more writes them there as list
 * entries, the last with FXD_SPAN_LAST; *one gets a lone span's row entry. */
static uint32_t row_spans(const uint32_t *sp, uint32_t n, uint32_t w, uint8_t *list,
                          uint32_t *one)
{
    uint32_t i, m = 0, x0 = 0, x1 = 0;
    for (i = 0; i < n; i++) {
        uint32_t a = sp[2u * i], b = sp[2u * i + 1u];
        if (a >= b || b > w || (m > 0u && a < x1))
            return 0xFFFFFFFFu;
        if (m > 0u && a == x1) { /* touching: one span */
            x1 = b;
            continue;
        }
        if (m > 0u && list != NULL) {
            put32(list, x0 | x1 << 16);
            list += 4;
        }
        x0 = a;
        x1 = b;
        m++;
    }
    if (m > 1u && list != NULL)
        put32(list, x0 | x1 << 16 | FXD_SPAN_LAST);
    *one = m == 1u ? (x0 | x1 << 16) : 0u;
    return m;
}

int fxd_mapw_add_spans(fxd_map_writer *w, unsigned plane, const uint32_t *span_count,
                       const uint32_t *spans)
{
    fxd_map_writer_section *s;
    plane_dims d;
    uint64_t at = 0, list = 0, bytes;
    uint32_t y, one;

    if (w == NULL || get_plane(w, plane, &d) != FXD_OK)
        return FXD_E_ARG;
    if (span_count != NULL) {
        for (y = 0; y < d.h; y++) {
            uint32_t n = span_count[y], m;
            if (spans == NULL && n > 0u)
                return FXD_E_ARG;
            m = n > 0u ? row_spans(spans + 2u * at, n, d.w, NULL, &one) : 0u;
            if (m == 0xFFFFFFFFu)
                return FXD_E_ARG;
            at += n;
            list += m > 1u ? m : 0u;
        }
    }
    bytes = 4u * ((uint64_t)d.h + list);
    if (bytes > 0xFFFFFFFFu)
        return FXD_E_OVERFLOW;
    s = new_section(w, FXD_SECT_SPANS, plane, FXD_MAP_SECT_CRITICAL);
    if (s == NULL)
        return FXD_E_OVERFLOW;
    s->desc.size = (uint32_t)bytes;
    s->desc.width = d.w;
    s->desc.height = d.h;
    s->desc.entry_format = FXD_EFMT_SPAN_U32;
    s->desc.entry_size = 4;
    s->source = FXD_MAPW_SPANS;
    s->data = spans;
    s->counts = span_count;
    if (w->version_minor < FXD_MAP_VERSION_MINOR_MESH)
        w->version_minor = FXD_MAP_VERSION_MINOR_MESH;
    w->section_count++;
    return FXD_OK;
}

int fxd_mapw_add_text(fxd_map_writer *w, const char *text, size_t len)
{
    fxd_map_writer_section *s;
    size_t i;
    if (w == NULL || (text == NULL && len > 0u))
        return FXD_E_ARG;
    if (((uint64_t)len >> 16) >> 16 != 0u) /* 4 GiB or more (a 64-bit size_t) */
        return FXD_E_OVERFLOW;
    for (i = 0; i < len; i++) {
        unsigned char c = (unsigned char)text[i];
        if (c < 0x20u && c != '\n' && c != '\t')
            return FXD_E_ARG;
    }
    s = new_section(w, FXD_SECT_TEXT, 0, 0);
    if (s == NULL)
        return FXD_E_OVERFLOW;
    s->desc.size = (uint32_t)len;
    s->source = FXD_MAPW_BYTES;
    s->data = text;
    w->section_count++;
    return FXD_OK;
}

int fxd_mapw_add_tiles(fxd_map_writer *w, unsigned plane, uint32_t tile_w, uint32_t tile_h,
                       const fxd_rect *rects)
{
    fxd_map_writer_section *s;
    plane_dims d;
    uint32_t nx, ny, t, maxw = 0, maxh = 0;

    if (w == NULL || rects == NULL || get_plane(w, plane, &d) != FXD_OK || tile_w == 0u ||
        tile_h == 0u || tile_w > d.w || tile_h > d.h)
        return FXD_E_ARG;
    nx = (d.w + tile_w - 1u) / tile_w;
    ny = (d.h + tile_h - 1u) / tile_h;
    for (t = 0; t < nx * ny; t++) {
        const fxd_rect *r = &rects[t];
        if (r->w == 0u && r->h == 0u && r->x == 0u && r->y == 0u)
            continue; /* a tile without a valid pixel */
        if (r->w < 2u || r->h < 2u || r->x > d.sw || r->w > d.sw - r->x || r->y > d.sh ||
            r->h > d.sh - r->y)
            return FXD_E_ARG;
        maxw = r->w > maxw ? r->w : maxw;
        maxh = r->h > maxh ? r->h : maxh;
    }
    s = new_section(w, FXD_SECT_TILES, plane, 0);
    if (s == NULL)
        return FXD_E_OVERFLOW;
    s->desc.size = FXD_TILES_HEAD_SIZE + 8u * nx * ny; /* <= 8 + 8 * 16384^2 */
    s->desc.width = nx;
    s->desc.height = ny;
    s->desc.entry_format = FXD_EFMT_RECT_U16;
    s->desc.entry_size = 8;
    s->source = FXD_MAPW_RECTS;
    s->data = rects;
    s->head[0] = tile_w;
    s->head[1] = tile_h;
    s->head[2] = maxw;
    s->head[3] = maxh;
    w->section_count++;
    return FXD_OK;
}

int fxd_mapw_add_section(fxd_map_writer *w, const fxd_map_section *desc, const void *payload)
{
    fxd_map_writer_section *s;
    if (w == NULL || desc == NULL || (payload == NULL && desc->size > 0u) ||
        (desc->flags & ~FXD_MAP_SECT_CRITICAL) != 0u)
        return FXD_E_ARG;
    s = new_section(w, desc->type, desc->plane, desc->flags);
    if (s == NULL)
        return FXD_E_OVERFLOW;
    s->desc = *desc;
    s->desc.offset = 0;
    s->source = FXD_MAPW_BYTES;
    s->data = payload;
    if (desc->type == FXD_SECT_TILES && desc->size >= FXD_TILES_HEAD_SIZE) {
        const uint8_t *h = (const uint8_t *)payload;
        s->head[0] = fxdi_le16(h);
        s->head[1] = fxdi_le16(h + 2);
        s->head[2] = fxdi_le16(h + 4);
        s->head[3] = fxdi_le16(h + 6);
    }
    w->section_count++;
    return FXD_OK;
}

/* ---- The map as a whole -------------------------------------------------- */

/* The rules between sections (docs/mapfile.md, steps 16, 21, 39 ... 42 and
 * 47), on every known section however it was added. */
static int check_set(const fxd_map_writer *w)
{
    uint32_t map[2] = {0, 0}, i;
    unsigned spans[2] = {0, 0}, text = 0, p;
    const fxd_map_writer_section *plan[2] = {NULL, NULL};

    for (i = 0; i < w->section_count; i++) {
        const fxd_map_writer_section *s = &w->sect[i];
        p = s->desc.plane != FXD_PLANE_FULL;
        switch (s->desc.type) {
        case FXD_SECT_TEXT:
            if (text++ != 0u)
                return FXD_E_ARG;
            break;
        case FXD_SECT_COORD:
        case FXD_SECT_WEIGHTS:
        case FXD_SECT_MESH:
            if (map[p] != 0u)
                return FXD_E_ARG;
            map[p] = s->desc.type;
            break;
        case FXD_SECT_SPANS:
            if (spans[p]++ != 0u)
                return FXD_E_ARG;
            break;
        case FXD_SECT_TILES:
            if (plan[p] != NULL)
                return FXD_E_ARG;
            plan[p] = s;
            break;
        default:
            break;
        }
    }
    if (map[0] == 0u || (w->chroma_siting != FXD_SITING_NONE) != (map[1] != 0u))
        return FXD_E_ARG;
    for (p = 0; p < 2u; p++)
        if ((map[p] == FXD_SECT_MESH) != (spans[p] != 0u) || (plan[p] != NULL && map[p] == 0u))
            return FXD_E_ARG;
    if (map[1] != 0u && (plan[0] != NULL || plan[1] != NULL)) {
        /* the chroma tile is the luma tile subsampled like the chroma plane */
        const uint32_t sy = FXD_SITING_IS_422(w->chroma_siting) ? 1u : 2u;
        if (plan[0] == NULL || plan[1] == NULL || plan[0]->head[0] % 2u != 0u ||
            plan[0]->head[1] % sy != 0u || plan[1]->head[0] != plan[0]->head[0] / 2u ||
            plan[1]->head[1] != plan[0]->head[1] / sy ||
            plan[1]->desc.width != plan[0]->desc.width ||
            plan[1]->desc.height != plan[0]->desc.height)
            return FXD_E_ARG;
    }
    return FXD_OK;
}

int fxd_mapw_size(fxd_map_writer *w, size_t *size)
{
    uint64_t end;
    uint32_t i;
    int st;
    if (w == NULL || size == NULL)
        return FXD_E_ARG;
    if ((st = check_set(w)) != FXD_OK)
        return st;
    end = FXD_MAP_HEADER_SIZE + (uint64_t)w->section_count * FXD_MAP_SECTION_ENTRY_SIZE;
    for (i = 0; i < w->section_count; i++) {
        end = align_up(end);
        if (end > 0xFFFFFFFFu)
            return FXD_E_OVERFLOW;
        w->sect[i].desc.offset = (uint32_t)end;
        end += w->sect[i].desc.size;
    }
    end = align_up(end);
    if (end > 0xFFFFFFFFu || end > (uint64_t)SIZE_MAX)
        return FXD_E_OVERFLOW;
    w->size = (size_t)end;
    *size = w->size;
    return FXD_OK;
}

/* SPANS payload: h row entries, then the span list. */
static void put_spans(uint8_t *p, const fxd_map_writer_section *s)
{
    const uint32_t h = s->desc.height, wd = s->desc.width;
    uint8_t *list = p + (size_t)h * 4u;
    uint32_t y, k = 0; /* list entries written */
    size_t at = 0;     /* span pairs read */
    for (y = 0; y < h; y++, p += 4) {
        uint32_t n = s->counts != NULL ? s->counts[y] : 1u, m, one;
        const uint32_t whole[2] = {0, wd};
        m = n == 0u ? 0u
            : row_spans(s->counts != NULL ? (const uint32_t *)s->data + 2u * at : whole, n, wd,
                        list + (size_t)k * 4u, &one);
        at += s->counts != NULL ? n : 0u;
        if (m > 1u) {
            put32(p, FXD_SPAN_MULTI | k);
            k += m;
        } else {
            put32(p, m == 1u ? one : 0u);
        }
    }
}

static void put_vertices(uint8_t *p, const fxd_map_writer_section *s)
{
    const int32_t *v = (const int32_t *)s->data;
    const uint32_t n = 2u * s->desc.width * s->desc.height;
    uint32_t k;
    for (k = 0; k < n; k++) {
        uint32_t u = (uint32_t)v[k]; /* two's complement */
        if (s->desc.entry_format == FXD_EFMT_VERTEX_S16) {
            put16(p, u & 0xFFFFu);
            p += 2;
        } else {
            put24(p, u & 0xFFFFFFu);
            p += 3;
        }
    }
}

static void put_rects(uint8_t *p, const fxd_map_writer_section *s)
{
    const fxd_rect *r = (const fxd_rect *)s->data;
    const uint32_t n = s->desc.width * s->desc.height;
    uint32_t t, k;
    for (k = 0; k < 4u; k++)
        put16(p + 2u * k, s->head[k]);
    for (t = 0, p += FXD_TILES_HEAD_SIZE; t < n; t++, p += 8) {
        put16(p, r[t].x);
        put16(p + 2, r[t].y);
        put16(p + 4, r[t].w);
        put16(p + 6, r[t].h);
    }
}

int fxd_mapw_write(fxd_map_writer *w, void *buf, size_t cap)
{
    uint8_t *b = (uint8_t *)buf, *d;
    size_t size;
    uint32_t i;
    int st;

    if (w == NULL || buf == NULL)
        return FXD_E_ARG;
    if ((st = fxd_mapw_size(w, &size)) != FXD_OK)
        return st;
    if ((uintptr_t)buf % FXD_MAP_ALIGN != 0u)
        return FXD_E_ALIGN;
    if (cap < size)
        return FXD_E_SIZE;
    memset(b, 0, size);
    memcpy(b + FXD_MAP_OFF_MAGIC, FXD_MAP_MAGIC, FXD_MAP_MAGIC_LEN);
    put16(b + FXD_MAP_OFF_VMAJOR, FXD_MAP_VERSION_MAJOR);
    put16(b + FXD_MAP_OFF_VMINOR, w->version_minor);
    put32(b + FXD_MAP_OFF_HSIZE, FXD_MAP_HEADER_SIZE);
    put32(b + FXD_MAP_OFF_FSIZE, (uint32_t)size);
    put32(b + FXD_MAP_OFF_OUT_W, w->out_width);
    put32(b + FXD_MAP_OFF_OUT_H, w->out_height);
    put32(b + FXD_MAP_OFF_SRC_W, w->src_width);
    put32(b + FXD_MAP_OFF_SRC_H, w->src_height);
    put32(b + FXD_MAP_OFF_NSECT, w->section_count);
    put32(b + FXD_MAP_OFF_SECT_OFF, FXD_MAP_HEADER_SIZE);
    b[FXD_MAP_OFF_SITING] = w->chroma_siting;
    for (i = 0; i < w->section_count; i++) {
        const fxd_map_writer_section *s = &w->sect[i];
        uint8_t *at = b + s->desc.offset;
        d = b + FXD_MAP_HEADER_SIZE + i * FXD_MAP_SECTION_ENTRY_SIZE;
        put32(d + FXD_MAP_SOFF_TYPE, s->desc.type);
        put16(d + FXD_MAP_SOFF_PLANE, s->desc.plane);
        put16(d + FXD_MAP_SOFF_FLAGS, s->desc.flags);
        put32(d + FXD_MAP_SOFF_OFFSET, s->desc.offset);
        put32(d + FXD_MAP_SOFF_SIZE, s->desc.size);
        put32(d + FXD_MAP_SOFF_WIDTH, s->desc.width);
        put32(d + FXD_MAP_SOFF_HEIGHT, s->desc.height);
        d[FXD_MAP_SOFF_FRAC] = s->desc.frac_bits;
        d[FXD_MAP_SOFF_WBITS] = s->desc.weight_bits;
        d[FXD_MAP_SOFF_EFMT] = s->desc.entry_format;
        d[FXD_MAP_SOFF_ESIZE] = s->desc.entry_size;
        switch (s->source) {
        case FXD_MAPW_VERTICES:
            put_vertices(at, s);
            break;
        case FXD_MAPW_SPANS:
            put_spans(at, s);
            break;
        case FXD_MAPW_RECTS:
            put_rects(at, s);
            break;
        case FXD_MAPW_BYTES:
            if (s->desc.size > 0u)
                memcpy(at, s->data, s->desc.size);
            break;
        default: /* FXD_MAPW_CALLER: the caller's entries */
            break;
        }
    }
    w->buf = b;
    return FXD_OK;
}

uint8_t *fxd_mapw_payload(const fxd_map_writer *w, uint32_t index)
{
    if (w == NULL || w->buf == NULL || index >= w->section_count)
        return NULL;
    return w->buf + w->sect[index].desc.offset;
}

int fxd_mapw_finish(fxd_map_writer *w)
{
    if (w == NULL || w->buf == NULL)
        return FXD_E_ARG;
    put32(w->buf + FXD_MAP_OFF_PAYLOAD_CRC,
          fxd_crc32(0, w->buf + FXD_MAP_HEADER_SIZE, w->size - FXD_MAP_HEADER_SIZE));
    put32(w->buf + FXD_MAP_OFF_HEADER_CRC, fxd_crc32(0, w->buf, FXD_MAP_OFF_HEADER_CRC));
    return FXD_OK;
}

/* ---- Dense entries --------------------------------------------------------- */

void fxd_map_put_entry(uint8_t *entry, unsigned entry_format, unsigned frac_bits, int valid,
                       uint32_t qx, uint32_t qy)
{
    const uint32_t one = 1u << frac_bits;
    uint32_t fx, fy;
    switch (entry_format) {
    case FXD_EFMT_COORD_U16:
        put16(entry, valid ? qx : 0xFFFFu);
        put16(entry + 2, valid ? qy : 0xFFFFu);
        break;
    case FXD_EFMT_COORD_U24:
        put24(entry, valid ? qx : 0xFFFFFFu);
        put24(entry + 3, valid ? qy : 0xFFFFFFu);
        break;
    default: /* FXD_EFMT_WEIGHTS_U16: weights Q0.2F, sum 2^(2F) */
        if (!valid) {
            put16(entry, 0xFFFFu);
            put16(entry + 2, 0xFFFFu);
            memset(entry + 4, 0, 8);
            break;
        }
        fx = qx & (one - 1u);
        fy = qy & (one - 1u);
        put16(entry, qx >> frac_bits);
        put16(entry + 2, qy >> frac_bits);
        put16(entry + 4, (one - fx) * (one - fy)); /* w00: (x0,   y0) */
        put16(entry + 6, fx * (one - fy));         /* w01: (x0+1, y0) */
        put16(entry + 8, (one - fx) * fy);         /* w10: (x0,   y0+1) */
        put16(entry + 10, fx * fy);                /* w11: (x0+1, y0+1) */
        break;
    }
}
