/*
 * mapfile.c - validate a v1 map file in place (docs/mapfile.md).
 *
 * The checks run in the order of the numbered steps of docs/mapfile.md,
 * "Validation", and the first failing step's status is returned; the
 * comments below cite the step numbers.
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
    /* COORD_U16, COORD_U24, WEIGHTS_U16, VERTEX_S16, VERTEX_S24, SPAN_U32 */
    static const uint8_t size[7] = {0, 4, 6, 12, 4, 6, 4};
    return entry_format < 7u ? size[entry_format] : 0u;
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

/* Check every entry of a dense map plane (steps 23 ... 25, entry by
 * entry): an entry is either the invalid marker (all fields all-ones,
 * weights zero) or its 2x2 block lies inside the source plane:
 * x >> F <= sw - 2 and y >> F <= sh - 2. */
static int check_entries(const fxd_map_plane *mp)
{
    const uint8_t *e = mp->entries;
    const unsigned F = mp->frac_bits;
    const uint32_t xmax = mp->src_width - 2u, ymax = mp->src_height - 2u;
    const uint64_t n = (uint64_t)mp->width * mp->height;
    const int u24 = mp->entry_format == FXD_EFMT_COORD_U24;
    /* FXD_EFMT_WEIGHTS_U16: x0, y0 are integer positions, made Q.F */
    const unsigned sh = mp->entry_format == FXD_EFMT_WEIGHTS_U16 ? F : 0u;
    const uint32_t all = (u24 ? 0xFFFFFFu : 0xFFFFu) << sh;
    uint64_t i;

    for (i = 0; i < n; i++, e += mp->entry_size) {
        const uint32_t x = (u24 ? fxdi_le24(e) : fxdi_le16(e)) << sh;
        const uint32_t y = (u24 ? fxdi_le24(e + 3) : fxdi_le16(e + 2)) << sh;
        if (x == all || y == all) {
            if (x != y)
                return FXD_E_MAP_ENTRY; /* step 23 */
            if (mp->entry_format == FXD_EFMT_WEIGHTS_U16 &&
                (fxdi_le16(e + 4) | fxdi_le16(e + 6) | fxdi_le16(e + 8) | fxdi_le16(e + 10)) != 0u)
                return FXD_E_MAP_ENTRY;
            continue;
        }
        if ((x >> F) > xmax || (y >> F) > ymax)
            return FXD_E_MAP_BOUNDS; /* step 24 */
        if (mp->entry_format == FXD_EFMT_WEIGHTS_U16) {
            uint32_t sum = fxdi_le16(e + 4) + fxdi_le16(e + 6) + fxdi_le16(e + 8) +
                           fxdi_le16(e + 10);
            if (sum != (1u << mp->weight_bits))
                return FXD_E_MAP_WEIGHTS; /* step 25 */
        }
    }
    return FXD_OK;
}

/* Validate a dense map section's parameters (step 22 of docs/mapfile.md,
 * "Validation"; its plane's sizes are in mp already) and its entries. */
static int open_map_section(const fxd_map *m, const fxd_map_section *s, fxd_map_plane *mp)
{
    const uint32_t w = mp->width, h = mp->height, sw = mp->src_width, sh = mp->src_height;
    uint32_t all;

    if (s->type == FXD_SECT_COORD) {
        if (s->frac_bits < FXD_FRAC_MIN || s->frac_bits > FXD_FRAC_MAX || s->weight_bits != 0u ||
            (s->entry_format != FXD_EFMT_COORD_U16 && s->entry_format != FXD_EFMT_COORD_U24))
            return FXD_E_MAP_SECTION_PARAM;
    } else {
        if (s->frac_bits < FXD_FRAC_MIN || s->frac_bits > FXD_FRAC_MAX - 1u ||
            s->weight_bits != 2u * s->frac_bits || s->entry_format != FXD_EFMT_WEIGHTS_U16)
            return FXD_E_MAP_SECTION_PARAM;
    }
    if (s->entry_size != fxd_map_entry_size(s->entry_format) || s->width != w || s->height != h ||
        (uint64_t)w * h * s->entry_size != s->size)
        return FXD_E_MAP_SECTION_PARAM;
    /* The all-ones marker must never be a valid coordinate: the largest
     * valid position, (n - 1) * 2^F - 1, stays below it. Stored weights
     * hold whole pixels: x0, y0 < 0xFFFF. */
    if (s->entry_format == FXD_EFMT_WEIGHTS_U16) {
        if (sw > 0xFFFFu || sh > 0xFFFFu)
            return FXD_E_MAP_SECTION_PARAM;
    } else {
        all = s->entry_format == FXD_EFMT_COORD_U24 ? 0xFFFFFFu : 0xFFFFu;
        if (((uint64_t)(sw - 1u) << s->frac_bits) > all ||
            ((uint64_t)(sh - 1u) << s->frac_bits) > all)
            return FXD_E_MAP_SECTION_PARAM;
    }

    mp->type = s->type;
    mp->frac_bits = s->frac_bits;
    mp->weight_bits = s->weight_bits;
    mp->entry_format = s->entry_format;
    mp->entry_size = s->entry_size;
    mp->row_bytes = (size_t)w * s->entry_size;
    mp->entries = m->base + s->offset;
    return check_entries(mp);
}

#if !FXD_NO_MESH
/* A MESH section (v1.1, steps 26 ... 29): grid step s in the weight-bits
 * byte, F, signed vertices; the grid covers the plane with one vertex to
 * spare each way, and every vertex lies within +-2^15 pixels, which keeps
 * the arithmetic of fxdewarp/mesh.h inside 32 bits. */
static int open_mesh_section(const fxd_map *m, const fxd_map_section *s, fxd_map_plane *mp)
{
    const uint32_t w = mp->width, h = mp->height;
    uint32_t gw, gh, i, n;
    unsigned step = s->weight_bits, F = s->frac_bits;
    int32_t lim;
    const uint8_t *v;

    if (F < FXD_FRAC_MIN || F > FXD_FRAC_MAX ||
        (s->entry_format != FXD_EFMT_VERTEX_S16 && s->entry_format != FXD_EFMT_VERTEX_S24) ||
        s->entry_size != fxd_map_entry_size(s->entry_format) ||
        ((uint64_t)(mp->src_width - 1u) << F) > 0xFFFFFFu ||
        ((uint64_t)(mp->src_height - 1u) << F) > 0xFFFFFFu)
        return FXD_E_MAP_SECTION_PARAM;
    if (step < FXD_MESH_STEP_MIN || step > FXD_MESH_STEP_MAX)
        return FXD_E_MAP_MESH_STEP; /* step 27 */
    gw = ((w + (1u << step) - 1u) >> step) + 1u; /* ceil(w / 2^s) + 1 */
    gh = ((h + (1u << step) - 1u) >> step) + 1u;
    if (s->width != gw || s->height != gh || (uint64_t)gw * gh * s->entry_size != s->size)
        return FXD_E_MAP_MESH_GRID; /* step 28 */

    mp->type = FXD_SECT_MESH;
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
                return FXD_E_MAP_MESH_VERTEX; /* step 29 */
        }
    }
    return FXD_OK;
}

/* A SPANS section (v1.1, steps 31 ... 37): `height` row entries, then the
 * span list of the rows with two or more spans. Every span is non-empty
 * and inside the row, the spans of a row sorted with gaps between them,
 * and the list used exactly once, in row order, without gaps. */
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
                return FXD_E_MAP_SPAN_RANGE; /* step 31 */
            continue;
        }
        if ((e & ~FXD_SPAN_MULTI) != next)
            return FXD_E_MAP_SPAN_INDEX; /* step 32 */
        for (k = 0;; k++) {
            if (next >= nl)
                return FXD_E_MAP_SPAN_INDEX; /* step 33: the row's list runs past the end */
            e = fxdi_le32(list + (size_t)next * 4u);
            next++;
            x0 = e & 0xFFFFu;
            x1 = (e >> 16) & 0x7FFFu;
            if (x0 >= x1 || x1 > w)
                return FXD_E_MAP_SPAN_RANGE; /* step 34 */
            if (k > 0u && x0 <= prev)
                return FXD_E_MAP_SPAN_ORDER; /* step 35 */
            prev = x1;
            if ((e & FXD_SPAN_LAST) != 0u)
                break;
        }
        if (k == 0u)
            return FXD_E_MAP_SPAN_INDEX; /* step 36: one span belongs in the row entry */
    }
    return next == nl ? FXD_OK : FXD_E_MAP_SPAN_INDEX; /* step 37 */
}

static int open_spans_section(const fxd_map *m, const fxd_map_section *s, fxd_map_plane *mp)
{
    const uint32_t h = mp->height;
    if (s->frac_bits != 0u || s->weight_bits != 0u || s->entry_format != FXD_EFMT_SPAN_U32 ||
        s->entry_size != 4u || s->width != mp->width || s->height != h || s->size % 4u != 0u ||
        s->size / 4u < h)
        return FXD_E_MAP_SECTION_PARAM;
    mp->spans = m->base + s->offset;
    mp->span_list = mp->spans + (size_t)h * 4u;
    mp->span_list_len = s->size / 4u - h;
    return check_spans(mp->spans, h, mp->span_list, mp->span_list_len, mp->width);
}
#endif /* !FXD_NO_MESH */

static int check_text(const uint8_t *t, uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; i++)
        if (t[i] < 0x20u && t[i] != '\n' && t[i] != '\t')
            return FXD_E_MAP_TEXT;
    return FXD_OK;
}

/* The plane of a COORD, WEIGHTS, MESH or SPANS section (steps 18 ... 21):
 * 0, or the chroma plane the siting names (1 for 4:2:0, 2 for 4:2:2); no
 * second map or second SPANS for it. Fills the plane's sizes. */
static int open_plane(fxd_map *m, const fxd_map_section *s, fxd_map_plane **out)
{
    const int is422 = !FXD_NO_422 && FXD_SITING_IS_422(m->chroma_siting);
    fxd_map_plane *mp = s->plane != FXD_PLANE_FULL ? &m->chroma : &m->full;

    if (s->plane > FXD_PLANE_CHROMA422 || (s->plane == FXD_PLANE_CHROMA422 && !is422))
        return FXD_E_MAP_SECTION_PARAM; /* step 18 */
    if (s->plane == FXD_PLANE_CHROMA && is422)
        return FXD_E_MAP_CHROMA_PLANE; /* step 19 */
    if (s->plane == FXD_PLANE_CHROMA && m->chroma_siting == FXD_SITING_NONE)
        return FXD_E_MAP_CHROMA; /* step 20 */
    if (s->type == FXD_SECT_SPANS ? mp->spans != NULL : mp->type != 0u)
        return FXD_E_MAP_SECTION_DUP; /* step 21 */
    /* Chroma: half width; 4:2:0 half height too (step 10 keeps the source
     * plane at 2 x 2 or more). */
    mp->width = m->out_width;
    mp->height = m->out_height;
    mp->src_width = m->src_width;
    mp->src_height = m->src_height;
    if (s->plane != FXD_PLANE_FULL) {
        mp->width = half_up(mp->width);
        mp->src_width = half_up(mp->src_width);
        if (!is422) {
            mp->height = half_up(mp->height);
            mp->src_height = half_up(mp->src_height);
        }
    }
    *out = mp;
    return FXD_OK;
}

/* Steps 12 ... 47 of docs/mapfile.md, "Validation". */
static int open_sections(fxd_map *m)
{
    const uint64_t table_end = (uint64_t)m->section_table +
                               (uint64_t)m->section_count * FXD_MAP_SECTION_ENTRY_SIZE;
    uint64_t prev_end = table_end;
    uint32_t i;
#if !FXD_NO_TILES
    fxd_map_section tiles[2]; /* TILES of the full and the chroma plane, checked last */
    unsigned have_tiles = 0, p;
#endif
    int st;

    for (i = 0; i < m->section_count; i++) {
        fxd_map_section s;
        fxd_map_plane *mp;
        read_section(m->base + m->section_table + i * FXD_MAP_SECTION_ENTRY_SIZE, &s);
        if (s.offset % FXD_MAP_SECTION_ALIGN != 0u || s.offset < prev_end ||
            (uint64_t)s.offset + s.size > m->size)
            return FXD_E_MAP_SECTION_BOUNDS; /* step 12 */
        prev_end = (uint64_t)s.offset + s.size;
        /* Step 13. Known types: CRITICAL on the map sections (COORD ...
         * SPANS, types 2 ... 5), not on TEXT and TILES. */
        if ((s.flags & ~FXD_MAP_SECT_CRITICAL) != 0u ||
            fxdi_le32(m->base + m->section_table + i * FXD_MAP_SECTION_ENTRY_SIZE +
                      FXD_MAP_SOFF_RESERVED) != 0u ||
            (s.type >= FXD_SECT_TEXT && s.type <= FXD_SECT_TILES &&
             (s.flags != 0u) != (s.type >= FXD_SECT_COORD && s.type <= FXD_SECT_SPANS)))
            return FXD_E_MAP_SECTION_PARAM;

        switch (s.type) {
        case FXD_SECT_TEXT: /* steps 15 ... 17 */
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
#if FXD_NO_MESH
        case FXD_SECT_MESH: /* a build without mesh maps (config.h) */
        case FXD_SECT_SPANS:
            return FXD_E_UNSUPPORTED;
#endif
        case FXD_SECT_COORD:
        case FXD_SECT_WEIGHTS:
#if !FXD_NO_MESH
        case FXD_SECT_MESH:
        case FXD_SECT_SPANS:
#endif
            if ((st = open_plane(m, &s, &mp)) != FXD_OK)
                return st;
#if FXD_NO_MESH
            st = open_map_section(m, &s, mp);
#else
            st = s.type == FXD_SECT_MESH    ? open_mesh_section(m, &s, mp)
                 : s.type == FXD_SECT_SPANS ? open_spans_section(m, &s, mp)
                                            : open_map_section(m, &s, mp);
#endif
            if (st != FXD_OK)
                return st;
            break;
#if FXD_NO_TILES
        case FXD_SECT_TILES: /* optional: skipped by a build without tile plans */
            break;
#else
        case FXD_SECT_TILES: /* steps 38, 39; the plan in 43 ... 46 */
            p = s.plane == FXD_PLANE_FULL ? 0u : 1u;
            if (s.plane > FXD_PLANE_CHROMA422)
                return FXD_E_MAP_SECTION_PARAM;
            if ((have_tiles & (1u << p)) != 0u)
                return FXD_E_MAP_SECTION_DUP;
            have_tiles |= 1u << p;
            tiles[p] = s;
            break;
#endif
        default:
            if (s.flags & FXD_MAP_SECT_CRITICAL)
                return FXD_E_MAP_SECTION_UNKNOWN; /* step 14 */
            break; /* an optional section of a later minor version: skipped */
        }
    }
    if (m->full.type == 0u)
        return FXD_E_MAP_NO_LUMA; /* step 40 */
#if !FXD_NO_MESH
    /* Step 41: a mesh plane has its spans, and only a mesh plane has spans. */
    if ((m->full.type == FXD_SECT_MESH) != (m->full.spans != NULL) ||
        (m->chroma.type == FXD_SECT_MESH) != (m->chroma.spans != NULL))
        return FXD_E_MAP_MESH_SPANS;
#endif
    if (m->chroma_siting != FXD_SITING_NONE && m->chroma.type == 0u)
        return FXD_E_MAP_CHROMA; /* step 42 */
#if FXD_NO_TILES
    return FXD_OK;
#else
    /* Steps 43 ... 47, the tile plans last: they are checked against their planes' maps. A
     * chroma plan names the siting's chroma plane; without a chroma map
     * fxdi_tiles_open refuses it. */
    for (p = 0; p < 2u; p++) {
        if ((have_tiles & (1u << p)) == 0u)
            continue;
        if (p == 1u && tiles[1].plane != (FXD_SITING_IS_422(m->chroma_siting)
                                              ? FXD_PLANE_CHROMA422 : FXD_PLANE_CHROMA))
            return FXD_E_MAP_TILES_PARAM;
        st = fxdi_tiles_open(m->base, &tiles[p], p == 1u ? &m->chroma : &m->full);
        if (st != FXD_OK)
            return st;
    }
    return fxdi_tiles_pair(m); /* step 47 */
#endif
}

static int open_map(fxd_map *m, const uint8_t *b, size_t len)
{
    uint32_t fsize, i;

    if (len < FXD_MAP_HEADER_SIZE)
        return FXD_E_MAP_TRUNCATED; /* step 3 */
    for (i = 0; i < FXD_MAP_MAGIC_LEN; i++)
        if (b[i] != (uint8_t)FXD_MAP_MAGIC[i])
            return FXD_E_MAP_MAGIC; /* step 4 */
    m->version_major = (uint16_t)fxdi_le16(b + FXD_MAP_OFF_VMAJOR);
    m->version_minor = (uint16_t)fxdi_le16(b + FXD_MAP_OFF_VMINOR);
    if (m->version_major != FXD_MAP_VERSION_MAJOR)
        return FXD_E_MAP_VERSION; /* step 5 */
    if (fxd_crc32(0, b, FXD_MAP_OFF_HEADER_CRC) != fxdi_le32(b + FXD_MAP_OFF_HEADER_CRC))
        return FXD_E_MAP_HEADER_CRC; /* step 6 */
    if (fxdi_le32(b + FXD_MAP_OFF_HSIZE) != FXD_MAP_HEADER_SIZE ||
        (b[FXD_MAP_OFF_RESERVED0] | b[FXD_MAP_OFF_RESERVED0 + 1] | b[FXD_MAP_OFF_RESERVED0 + 2]) != 0u ||
        fxdi_le32(b + FXD_MAP_OFF_FLAGS) != 0u || fxdi_le32(b + FXD_MAP_OFF_RESERVED1) != 0u ||
        (b[FXD_MAP_OFF_SITING] > FXD_SITING_TOPLEFT && !FXD_SITING_IS_422(b[FXD_MAP_OFF_SITING])))
        return FXD_E_MAP_HEADER; /* step 7 */
    fsize = fxdi_le32(b + FXD_MAP_OFF_FSIZE);
    if (fsize < FXD_MAP_HEADER_SIZE)
        return FXD_E_MAP_HEADER; /* step 7 */
    if (fsize > len)
        return FXD_E_MAP_TRUNCATED; /* step 8 */
    if (fxd_crc32(0, b + FXD_MAP_HEADER_SIZE, fsize - FXD_MAP_HEADER_SIZE) !=
        fxdi_le32(b + FXD_MAP_OFF_PAYLOAD_CRC))
        return FXD_E_MAP_CRC; /* step 9 */

    m->base = b;
    m->size = fsize;
    m->out_width = fxdi_le32(b + FXD_MAP_OFF_OUT_W);
    m->out_height = fxdi_le32(b + FXD_MAP_OFF_OUT_H);
    m->src_width = fxdi_le32(b + FXD_MAP_OFF_SRC_W);
    m->src_height = fxdi_le32(b + FXD_MAP_OFF_SRC_H);
    m->chroma_siting = b[FXD_MAP_OFF_SITING];
    if (m->out_width == 0u || m->out_height == 0u || m->out_width > FXD_MAX_DIM ||
        m->out_height > FXD_MAX_DIM || m->src_width < 2u || m->src_height < 2u ||
        m->src_width > FXD_MAX_DIM || m->src_height > FXD_MAX_DIM ||
        (m->chroma_siting != FXD_SITING_NONE &&
         (m->src_width < 3u || (m->src_height < 3u && !FXD_SITING_IS_422(m->chroma_siting)))))
        return FXD_E_MAP_DIMS; /* step 10: a chroma source plane is 2 x 2 or more */

    m->section_count = fxdi_le32(b + FXD_MAP_OFF_NSECT);
    m->section_table = fxdi_le32(b + FXD_MAP_OFF_SECT_OFF);
    if (m->section_count == 0u || m->section_count > FXD_MAX_SECTIONS ||
        m->section_table < FXD_MAP_HEADER_SIZE || m->section_table % 4u != 0u ||
        (uint64_t)m->section_table + (uint64_t)m->section_count * FXD_MAP_SECTION_ENTRY_SIZE > fsize)
        return FXD_E_MAP_SECTION_TABLE; /* step 11 */
    if (FXD_NO_422 && FXD_SITING_IS_422(m->chroma_siting))
        return FXD_E_UNSUPPORTED; /* a build without 4:2:2 (config.h), after step 11 */
    return open_sections(m);
}

int fxd_map_open(fxd_map *map, const void *buf, size_t len)
{
    int st;
    if (map == NULL)
        return FXD_E_ARG; /* step 1 */
    memset(map, 0, sizeof *map);
    if (buf == NULL)
        return FXD_E_ARG; /* step 1 */
    if ((uintptr_t)buf % FXD_MAP_ALIGN != 0u)
        return FXD_E_ALIGN; /* step 2 */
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
