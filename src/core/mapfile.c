/*
 * mapfile.c - validate a v1 map file in place (docs/mapfile.md).
 *
 * Every multi-byte field is read byte-wise little-endian. All size
 * arithmetic is done in uint64_t on values already bounded to 32 bits, so
 * nothing can wrap. The handle points into the caller's buffer.
 */
#include <string.h>

#include "fxdewarp/mapfile.h"
#include "fxdewarp/status.h"
#include "le.h"
#include "tile_internal.h"

unsigned fxd_map_entry_size(unsigned entry_format)
{
    switch (entry_format) {
    case FXD_EFMT_COORD_U16: return 4;
    case FXD_EFMT_COORD_U24: return 6;
    case FXD_EFMT_WEIGHTS_U16: return 12;
    case FXD_EFMT_VERTEX_S16: return 4;
    case FXD_EFMT_VERTEX_S24: return 6;
    case FXD_EFMT_SPAN_U32: return 4;
    default: return 0;
    }
}

static uint32_t half_up(uint32_t n)
{
    return n / 2u + (n & 1u);
}

static void read_section(const uint8_t *d, fxd_map_section *s)
{
    s->type = fxdi_le32(d + FXD_MAP_SOFF_TYPE);
    s->plane = (uint16_t)fxdi_le16(d + FXD_MAP_SOFF_PLANE);
    s->flags = (uint16_t)fxdi_le16(d + FXD_MAP_SOFF_FLAGS);
    s->offset = fxdi_le32(d + FXD_MAP_SOFF_OFFSET);
    s->size = fxdi_le32(d + FXD_MAP_SOFF_SIZE);
    s->width = fxdi_le32(d + FXD_MAP_SOFF_WIDTH);
    s->height = fxdi_le32(d + FXD_MAP_SOFF_HEIGHT);
    s->frac_bits = d[FXD_MAP_SOFF_FRAC];
    s->weight_bits = d[FXD_MAP_SOFF_WBITS];
    s->entry_format = d[FXD_MAP_SOFF_EFMT];
    s->entry_size = d[FXD_MAP_SOFF_ESIZE];
}

/* Check every entry of a dense map plane: an entry is either the invalid
 * marker (all fields all-ones, weights zero) or its 2x2 block lies inside
 * the source plane: x >> F <= sw - 2 and y >> F <= sh - 2. */
static int check_entries(const fxd_map_plane *mp)
{
    const uint8_t *e = mp->entries;
    const unsigned F = mp->frac_bits;
    const uint32_t xmax = mp->src_width - 2u, ymax = mp->src_height - 2u;
    const uint64_t n = (uint64_t)mp->width * mp->height;
    uint64_t i;

    for (i = 0; i < n; i++, e += mp->entry_size) {
        uint32_t x, y, all;
        switch (mp->entry_format) {
        case FXD_EFMT_COORD_U16:
            x = fxdi_le16(e);
            y = fxdi_le16(e + 2);
            all = 0xFFFFu;
            break;
        case FXD_EFMT_COORD_U24:
            x = fxdi_le24(e);
            y = fxdi_le24(e + 3);
            all = 0xFFFFFFu;
            break;
        default: /* FXD_EFMT_WEIGHTS_U16: x0, y0 are integer positions */
            x = fxdi_le16(e) << F;
            y = fxdi_le16(e + 2) << F;
            all = 0xFFFFu << F;
            break;
        }
        if (x == all || y == all) {
            if (x != y)
                return FXD_E_MAP_ENTRY;
            if (mp->entry_format == FXD_EFMT_WEIGHTS_U16 &&
                (fxdi_le16(e + 4) | fxdi_le16(e + 6) | fxdi_le16(e + 8) | fxdi_le16(e + 10)) != 0u)
                return FXD_E_MAP_ENTRY;
            continue;
        }
        if ((x >> F) > xmax || (y >> F) > ymax)
            return FXD_E_MAP_BOUNDS;
        if (mp->entry_format == FXD_EFMT_WEIGHTS_U16) {
            uint32_t sum = fxdi_le16(e + 4) + fxdi_le16(e + 6) + fxdi_le16(e + 8) +
                           fxdi_le16(e + 10);
            if (sum != (1u << mp->weight_bits))
                return FXD_E_MAP_WEIGHTS;
        }
    }
    return FXD_OK;
}

/* Validate a dense map section's parameters and fill its plane handle. */
static int open_map_section(const fxd_map *m, const fxd_map_section *s, fxd_map_plane *mp)
{
    uint32_t w = m->out_width, h = m->out_height;
    uint32_t sw = m->src_width, sh = m->src_height;
    uint32_t need_fmt, all;
    uint64_t bytes;

    if (s->plane == FXD_PLANE_CHROMA || s->plane == FXD_PLANE_CHROMA422) {
        w = half_up(w);
        sw = half_up(sw);
        if (s->plane == FXD_PLANE_CHROMA) {
            h = half_up(h);
            sh = half_up(sh);
        }
        if (sw < 2u || sh < 2u)
            return FXD_E_MAP_DIMS;
    } else if (s->plane != FXD_PLANE_FULL) {
        return FXD_E_MAP_SECTION_PARAM;
    }
    if (s->type == FXD_SECT_COORD) {
        if (s->frac_bits < FXD_FRAC_MIN || s->frac_bits > FXD_FRAC_MAX || s->weight_bits != 0u ||
            (s->entry_format != FXD_EFMT_COORD_U16 && s->entry_format != FXD_EFMT_COORD_U24))
            return FXD_E_MAP_SECTION_PARAM;
        need_fmt = s->entry_format;
    } else {
        if (s->frac_bits < FXD_FRAC_MIN || s->frac_bits > FXD_FRAC_MAX - 1u ||
            s->weight_bits != 2u * s->frac_bits || s->entry_format != FXD_EFMT_WEIGHTS_U16)
            return FXD_E_MAP_SECTION_PARAM;
        need_fmt = FXD_EFMT_WEIGHTS_U16;
    }
    if (s->entry_size != fxd_map_entry_size(need_fmt) || s->width != w || s->height != h)
        return FXD_E_MAP_SECTION_PARAM;
    bytes = (uint64_t)w * h * s->entry_size;
    if (bytes != s->size)
        return FXD_E_MAP_SECTION_PARAM;
    /* The all-ones marker must never be a valid coordinate: the largest
     * valid position, (n - 1) * 2^F - 1, stays below it. */
    all = need_fmt == FXD_EFMT_COORD_U24 ? 0xFFFFFFu : 0xFFFFu;
    if (need_fmt != FXD_EFMT_WEIGHTS_U16 &&
        (((uint64_t)(sw - 1u) << s->frac_bits) > all ||
         ((uint64_t)(sh - 1u) << s->frac_bits) > all))
        return FXD_E_MAP_SECTION_PARAM;
    if (need_fmt == FXD_EFMT_WEIGHTS_U16 && (sw > 0xFFFFu || sh > 0xFFFFu))
        return FXD_E_MAP_SECTION_PARAM;

    mp->type = s->type;
    mp->width = w;
    mp->height = h;
    mp->src_width = sw;
    mp->src_height = sh;
    mp->frac_bits = s->frac_bits;
    mp->weight_bits = s->weight_bits;
    mp->entry_format = s->entry_format;
    mp->entry_size = s->entry_size;
    mp->row_bytes = (size_t)w * s->entry_size;
    mp->entries = m->base + s->offset;
    return check_entries(mp);
}

/* The plane a map section describes: output and source plane sizes. */
static int plane_dims(const fxd_map *m, uint16_t plane, uint32_t *w, uint32_t *h,
                      uint32_t *sw, uint32_t *sh)
{
    *w = m->out_width;
    *h = m->out_height;
    *sw = m->src_width;
    *sh = m->src_height;
    if (plane == FXD_PLANE_CHROMA || plane == FXD_PLANE_CHROMA422) {
        *w = half_up(*w); /* 4:2:2 (plane 2): half width, every row */
        *sw = half_up(*sw);
        if (plane == FXD_PLANE_CHROMA) {
            *h = half_up(*h);
            *sh = half_up(*sh);
        }
        if (*sw < 2u || *sh < 2u)
            return FXD_E_MAP_DIMS;
    } else if (plane != FXD_PLANE_FULL) {
        return FXD_E_MAP_SECTION_PARAM;
    }
    return FXD_OK;
}

/* A MESH section (v1.1): grid step s in the weight-bits byte, F, signed
 * vertices; the grid covers the plane with one vertex to spare each way,
 * and every vertex lies within +-2^15 pixels, which keeps the arithmetic of
 * fxdewarp/mesh.h inside 32 bits. */
static int open_mesh_section(const fxd_map *m, const fxd_map_section *s, fxd_map_plane *mp)
{
    uint32_t w, h, sw, sh, gw, gh, i, n;
    unsigned step = s->weight_bits, F = s->frac_bits;
    int32_t lim;
    const uint8_t *v;
    int st = plane_dims(m, s->plane, &w, &h, &sw, &sh);

    if (st != FXD_OK)
        return st;
    if (F < FXD_FRAC_MIN || F > FXD_FRAC_MAX ||
        (s->entry_format != FXD_EFMT_VERTEX_S16 && s->entry_format != FXD_EFMT_VERTEX_S24) ||
        s->entry_size != fxd_map_entry_size(s->entry_format) ||
        ((uint64_t)(sw - 1u) << F) > 0xFFFFFFu || ((uint64_t)(sh - 1u) << F) > 0xFFFFFFu)
        return FXD_E_MAP_SECTION_PARAM;
    if (step < FXD_MESH_STEP_MIN || step > FXD_MESH_STEP_MAX)
        return FXD_E_MAP_MESH_STEP;
    gw = ((w + (1u << step) - 1u) >> step) + 1u; /* ceil(w / 2^s) + 1 */
    gh = ((h + (1u << step) - 1u) >> step) + 1u;
    if (s->width != gw || s->height != gh || (uint64_t)gw * gh * s->entry_size != s->size)
        return FXD_E_MAP_MESH_GRID;

    mp->type = FXD_SECT_MESH;
    mp->width = w;
    mp->height = h;
    mp->src_width = sw;
    mp->src_height = sh;
    mp->frac_bits = (uint8_t)F;
    mp->weight_bits = 0;
    mp->entry_format = s->entry_format;
    mp->entry_size = s->entry_size;
    mp->row_bytes = (size_t)gw * s->entry_size;
    mp->entries = m->base + s->offset;
    mp->mesh_step = (uint8_t)step;
    mp->grid_width = gw;
    mp->grid_height = gh;

    /* -2^(15+F) <= v <= 2^(15+F) - 1; an s16 vertex always is. */
    lim = (int32_t)1 << (FXD_MESH_RANGE_BITS + F);
    n = 2u * gw * gh;
    v = mp->entries;
    if (s->entry_format == FXD_EFMT_VERTEX_S24) {
        for (i = 0; i < n; i++, v += 3) {
            int32_t c = (int32_t)(fxdi_le24(v) ^ 0x800000u) - 0x800000;
            if (c < -lim || c >= lim)
                return FXD_E_MAP_MESH_VERTEX;
        }
    }
    return FXD_OK;
}

/* A SPANS section (v1.1): `height` row entries, then the span list of the
 * rows with two or more spans. Every span is non-empty and inside the row,
 * the spans of a row sorted with gaps between them, and the list used
 * exactly once, in row order, without gaps. */
static int check_spans(const uint8_t *rows, uint32_t h, const uint8_t *list, uint32_t nl,
                       uint32_t w)
{
    uint32_t y, next = 0; /* the first list entry no row has used yet */
    for (y = 0; y < h; y++) {
        uint32_t e = fxdi_le32(rows + (size_t)y * 4u), x0, x1, k, prev = 0;
        if ((e & FXD_SPAN_MULTI) == 0u) {
            x0 = e & 0xFFFFu;
            x1 = e >> 16;
            if ((x0 >= x1 || x1 > w) && e != 0u)
                return FXD_E_MAP_SPAN_RANGE;
            continue;
        }
        if ((e & ~FXD_SPAN_MULTI) != next)
            return FXD_E_MAP_SPAN_INDEX;
        for (k = 0;; k++) {
            if (next >= nl)
                return FXD_E_MAP_SPAN_INDEX; /* the row's list runs past the end */
            e = fxdi_le32(list + (size_t)next * 4u);
            next++;
            x0 = e & 0xFFFFu;
            x1 = (e >> 16) & 0x7FFFu;
            if (x0 >= x1 || x1 > w)
                return FXD_E_MAP_SPAN_RANGE;
            if (k > 0u && x0 <= prev)
                return FXD_E_MAP_SPAN_ORDER;
            prev = x1;
            if ((e & FXD_SPAN_LAST) != 0u)
                break;
        }
        if (k == 0u)
            return FXD_E_MAP_SPAN_INDEX; /* one span belongs in the row entry */
    }
    return next == nl ? FXD_OK : FXD_E_MAP_SPAN_INDEX;
}

static int open_spans_section(const fxd_map *m, const fxd_map_section *s, fxd_map_plane *mp)
{
    uint32_t w, h, sw, sh;
    int st = plane_dims(m, s->plane, &w, &h, &sw, &sh);
    if (st != FXD_OK)
        return st;
    if (mp->spans != NULL)
        return FXD_E_MAP_SECTION_DUP;
    if (s->frac_bits != 0u || s->weight_bits != 0u || s->entry_format != FXD_EFMT_SPAN_U32 ||
        s->entry_size != 4u || s->width != w || s->height != h || s->size % 4u != 0u ||
        s->size / 4u < h)
        return FXD_E_MAP_SECTION_PARAM;
    mp->spans = m->base + s->offset;
    mp->span_list = mp->spans + (size_t)h * 4u;
    mp->span_list_len = s->size / 4u - h;
    return check_spans(mp->spans, h, mp->span_list, mp->span_list_len, w);
}

static int is_chroma_id(unsigned plane)
{
    return plane == FXD_PLANE_CHROMA || plane == FXD_PLANE_CHROMA422;
}

/* A chroma section's plane id against the header siting: plane 2 belongs
 * to 4:2:2 maps only (elsewhere it is an invalid plane, as it was before
 * 4:2:2 existed), and a 4:2:2 map has no plane 1. */
static int check_chroma_id(const fxd_map *m, unsigned plane)
{
    if (plane == FXD_PLANE_CHROMA422 && !FXD_SITING_IS_422(m->chroma_siting))
        return FXD_E_MAP_SECTION_PARAM;
    if (plane == FXD_PLANE_CHROMA && FXD_SITING_IS_422(m->chroma_siting))
        return FXD_E_MAP_CHROMA_PLANE;
    return FXD_OK;
}

static int check_text(const uint8_t *t, uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; i++)
        if (t[i] < 0x20u && t[i] != '\n' && t[i] != '\t')
            return FXD_E_MAP_TEXT;
    return FXD_OK;
}

static int open_sections(fxd_map *m)
{
    const uint64_t table_end = (uint64_t)m->section_table +
                               (uint64_t)m->section_count * FXD_MAP_SECTION_ENTRY_SIZE;
    uint64_t prev_end = table_end;
    uint32_t i;
    unsigned chroma_id = 0; /* plane id of the chroma sections seen */
    fxd_map_section tiles[2]; /* TILES of the full and the chroma plane, checked last */
    unsigned have_tiles = 0, p;
    int st;

    for (i = 0; i < m->section_count; i++) {
        fxd_map_section s;
        read_section(m->base + m->section_table + i * FXD_MAP_SECTION_ENTRY_SIZE, &s);
        if (s.offset % FXD_MAP_SECTION_ALIGN != 0u || s.offset < prev_end ||
            (uint64_t)s.offset + s.size > m->size)
            return FXD_E_MAP_SECTION_BOUNDS;
        prev_end = (uint64_t)s.offset + s.size;
        if ((s.flags & ~FXD_MAP_SECT_CRITICAL) != 0u ||
            fxdi_le32(m->base + m->section_table + i * FXD_MAP_SECTION_ENTRY_SIZE +
                      FXD_MAP_SOFF_RESERVED) != 0u)
            return FXD_E_MAP_SECTION_PARAM;

        switch (s.type) {
        case FXD_SECT_TEXT:
            if (s.plane != 0u || s.width != 0u || s.height != 0u || s.frac_bits != 0u ||
                s.weight_bits != 0u || s.entry_format != 0u || s.entry_size != 0u)
                return FXD_E_MAP_SECTION_PARAM;
            if (m->text != NULL)
                return FXD_E_MAP_SECTION_DUP;
            st = check_text(m->base + s.offset, s.size);
            if (st != FXD_OK)
                return st;
            m->text = (const char *)(m->base + s.offset);
            m->text_len = s.size;
            break;
        case FXD_SECT_COORD:
        case FXD_SECT_WEIGHTS:
        case FXD_SECT_MESH: {
            fxd_map_plane *mp = s.plane != FXD_PLANE_FULL ? &m->chroma : &m->full;
            if (s.plane <= FXD_PLANE_CHROMA422 && mp->type != 0u)
                return FXD_E_MAP_SECTION_DUP;
            if (is_chroma_id(s.plane)) {
                if ((st = check_chroma_id(m, s.plane)) != FXD_OK)
                    return st;
                chroma_id = s.plane;
            }
            st = s.type == FXD_SECT_MESH ? open_mesh_section(m, &s, mp)
                                         : open_map_section(m, &s, mp);
            if (st != FXD_OK)
                return st;
            break;
        }
        case FXD_SECT_SPANS:
            if (is_chroma_id(s.plane)) {
                if ((st = check_chroma_id(m, s.plane)) != FXD_OK)
                    return st;
                chroma_id = s.plane;
            }
            st = open_spans_section(m, &s, s.plane != FXD_PLANE_FULL ? &m->chroma : &m->full);
            if (st != FXD_OK)
                return st;
            break;
        case FXD_SECT_TILES:
            p = s.plane == FXD_PLANE_FULL ? 0u : 1u;
            if (s.plane != FXD_PLANE_FULL && !is_chroma_id(s.plane))
                return FXD_E_MAP_SECTION_PARAM;
            if ((have_tiles & (1u << p)) != 0u)
                return FXD_E_MAP_SECTION_DUP;
            have_tiles |= 1u << p;
            tiles[p] = s;
            break;
        default:
            if (s.flags & FXD_MAP_SECT_CRITICAL)
                return FXD_E_MAP_SECTION_UNKNOWN;
            break; /* an optional section of a later minor version: skipped */
        }
    }
    if (m->full.type == 0u)
        return FXD_E_MAP_NO_LUMA;
    /* A mesh plane has its spans, and only a mesh plane has spans. */
    if ((m->full.type == FXD_SECT_MESH) != (m->full.spans != NULL) ||
        (m->chroma.type == FXD_SECT_MESH) != (m->chroma.spans != NULL))
        return FXD_E_MAP_MESH_SPANS;
    if ((m->chroma_siting == FXD_SITING_NONE) != (m->chroma.type == 0u))
        return FXD_E_MAP_CHROMA;
    /* Tile plans last: they are checked against their planes' maps. */
    for (p = 0; p < 2u; p++) {
        if ((have_tiles & (1u << p)) == 0u)
            continue;
        if (p == 1u && tiles[1].plane != chroma_id)
            return FXD_E_MAP_TILES_PARAM; /* a plan for a chroma plane the map has not */
        st = fxdi_tiles_open(m->base, &tiles[p], p == 1u ? &m->chroma : &m->full);
        if (st != FXD_OK)
            return st;
    }
    return fxdi_tiles_pair(m);
}

static int open_map(fxd_map *m, const uint8_t *b, size_t len)
{
    uint32_t fsize, i;

    if (len < FXD_MAP_HEADER_SIZE)
        return FXD_E_MAP_TRUNCATED;
    for (i = 0; i < FXD_MAP_MAGIC_LEN; i++)
        if (b[i] != (uint8_t)FXD_MAP_MAGIC[i])
            return FXD_E_MAP_MAGIC;
    m->version_major = (uint16_t)fxdi_le16(b + FXD_MAP_OFF_VMAJOR);
    m->version_minor = (uint16_t)fxdi_le16(b + FXD_MAP_OFF_VMINOR);
    if (m->version_major != FXD_MAP_VERSION_MAJOR)
        return FXD_E_MAP_VERSION;
    if (fxd_crc32(0, b, FXD_MAP_OFF_HEADER_CRC) != fxdi_le32(b + FXD_MAP_OFF_HEADER_CRC))
        return FXD_E_MAP_HEADER_CRC;
    if (fxdi_le32(b + FXD_MAP_OFF_HSIZE) != FXD_MAP_HEADER_SIZE ||
        (b[FXD_MAP_OFF_RESERVED0] | b[FXD_MAP_OFF_RESERVED0 + 1] | b[FXD_MAP_OFF_RESERVED0 + 2]) != 0u ||
        fxdi_le32(b + FXD_MAP_OFF_FLAGS) != 0u || fxdi_le32(b + FXD_MAP_OFF_RESERVED1) != 0u ||
        (b[FXD_MAP_OFF_SITING] > FXD_SITING_TOPLEFT && !FXD_SITING_IS_422(b[FXD_MAP_OFF_SITING])))
        return FXD_E_MAP_HEADER;
    fsize = fxdi_le32(b + FXD_MAP_OFF_FSIZE);
    if (fsize < FXD_MAP_HEADER_SIZE)
        return FXD_E_MAP_HEADER;
    if (fsize > len)
        return FXD_E_MAP_TRUNCATED;
    if (fxd_crc32(0, b + FXD_MAP_HEADER_SIZE, fsize - FXD_MAP_HEADER_SIZE) !=
        fxdi_le32(b + FXD_MAP_OFF_PAYLOAD_CRC))
        return FXD_E_MAP_CRC;

    m->base = b;
    m->size = fsize;
    m->out_width = fxdi_le32(b + FXD_MAP_OFF_OUT_W);
    m->out_height = fxdi_le32(b + FXD_MAP_OFF_OUT_H);
    m->src_width = fxdi_le32(b + FXD_MAP_OFF_SRC_W);
    m->src_height = fxdi_le32(b + FXD_MAP_OFF_SRC_H);
    m->chroma_siting = b[FXD_MAP_OFF_SITING];
    if (m->out_width == 0u || m->out_height == 0u || m->out_width > FXD_MAX_DIM ||
        m->out_height > FXD_MAX_DIM || m->src_width < 2u || m->src_height < 2u ||
        m->src_width > FXD_MAX_DIM || m->src_height > FXD_MAX_DIM)
        return FXD_E_MAP_DIMS;

    m->section_count = fxdi_le32(b + FXD_MAP_OFF_NSECT);
    m->section_table = fxdi_le32(b + FXD_MAP_OFF_SECT_OFF);
    if (m->section_count == 0u || m->section_count > FXD_MAX_SECTIONS ||
        m->section_table < FXD_MAP_HEADER_SIZE || m->section_table % 4u != 0u ||
        (uint64_t)m->section_table + (uint64_t)m->section_count * FXD_MAP_SECTION_ENTRY_SIZE > fsize)
        return FXD_E_MAP_SECTION_TABLE;
    return open_sections(m);
}

int fxd_map_open(fxd_map *map, const void *buf, size_t len)
{
    int st;
    if (map == NULL)
        return FXD_E_ARG;
    memset(map, 0, sizeof *map);
    if (buf == NULL)
        return FXD_E_ARG;
    if ((uintptr_t)buf % FXD_MAP_ALIGN != 0u)
        return FXD_E_ALIGN;
    st = open_map(map, (const uint8_t *)buf, len);
    if (st != FXD_OK)
        memset(map, 0, sizeof *map);
    return st;
}

int fxd_map_section_get(const fxd_map *map, uint32_t i, fxd_map_section *out)
{
    if (map == NULL || out == NULL || map->base == NULL || i >= map->section_count)
        return FXD_E_ARG;
    read_section(map->base + map->section_table + i * FXD_MAP_SECTION_ENTRY_SIZE, out);
    return FXD_OK;
}
