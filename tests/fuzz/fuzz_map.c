/*
 * fuzz_map.c - libFuzzer harness for the map reader (fxd_map_open,
 * src/core/mapfile.c) and the accessors of an open map: section
 * descriptors (fxd_map_section_get), for mesh planes fxd_mesh_positions
 * and fxd_mesh_row_spans over the rows, and tile plans (fxd_map_tile,
 * fxd_map_plane_footprint).
 *
 * Input: a map file as it is (its first byte is the magic's 0x89), or a
 * mode byte followed by the map. Mode bits: 1 recompute both CRCs
 * (payload, then header, as docs/mapfile.md defines them), 2 first set
 * file_size to the map's length, 4 first write the magic, version 1.x and
 * header_size 64. With mode 7 almost every input reaches the semantic
 * checks, which a random map never does through the CRCs.
 *
 * The map is copied into a 16-byte aligned buffer of exactly its size, so
 * AddressSanitizer reports any read past it. Besides "no crash, no
 * sanitizer report" the harness checks what the reader promises: a failure
 * is a negative status with a name and a zeroed handle; an open map has
 * planes, sections and text inside the buffer, valid dense entries whose
 * 2x2 block lies in the source plane, mesh positions inside the source
 * plane that do not depend on where a run of pixels starts, sorted spans
 * inside their rows, and tile plans whose rectangles lie inside their
 * planes and hold the tiles' footprints.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/mapfile.h"
#include "fxdewarp/mesh.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"
#include "fuzz_mapfix.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MESH_PIXELS_MAX 65536u /* positions computed per plane and input */

static void check_failed(const fxd_map *m, int st)
{
    static const fxd_map zero;
    fxd_map_section s;
    const char *name = fxd_status_str(st);
    if (st >= 0 || name == NULL || !name[0] || memcmp(m, &zero, sizeof zero) != 0)
        abort();
    if (fxd_map_section_get(m, 0, &s) != FXD_E_ARG)
        abort();
}

static int inside(const fxd_map *m, const uint8_t *p, uint64_t n)
{
    return p >= m->base && (uint64_t)(p - m->base) + n <= m->size;
}

static void check_dense(const fxd_map_plane *mp)
{
    const unsigned F = mp->frac_bits;
    uint64_t i, n = (uint64_t)mp->width * mp->height;
    const uint8_t *e = mp->entries;
    for (i = 0; i < n; i++, e += mp->entry_size) {
        uint32_t x, y;
        if (mp->entry_format == FXD_EFMT_COORD_U16) {
            x = (uint32_t)e[0] | (uint32_t)e[1] << 8;
            y = (uint32_t)e[2] | (uint32_t)e[3] << 8;
            if (x == 0xFFFFu && y == 0xFFFFu)
                continue;
            x >>= F;
            y >>= F;
        } else if (mp->entry_format == FXD_EFMT_COORD_U24) {
            x = (uint32_t)e[0] | (uint32_t)e[1] << 8 | (uint32_t)e[2] << 16;
            y = (uint32_t)e[3] | (uint32_t)e[4] << 8 | (uint32_t)e[5] << 16;
            if (x == 0xFFFFFFu && y == 0xFFFFFFu)
                continue;
            x >>= F;
            y >>= F;
        } else {
            uint32_t w = 0;
            unsigned k;
            x = (uint32_t)e[0] | (uint32_t)e[1] << 8;
            y = (uint32_t)e[2] | (uint32_t)e[3] << 8;
            for (k = 0; k < 4; k++)
                w += (uint32_t)e[4 + 2 * k] | (uint32_t)e[5 + 2 * k] << 8;
            if (x == 0xFFFFu && y == 0xFFFFu) {
                if (w != 0u)
                    abort();
                continue;
            }
            if (w != 1u << mp->weight_bits)
                abort();
        }
        if (x + 2u > mp->src_width || y + 2u > mp->src_height)
            abort();
    }
}

static void check_mesh(const fxd_map *m, const fxd_map_plane *mp, uint32_t salt)
{
    const uint32_t w = mp->width, h = mp->height;
    const uint64_t qmax_x = ((uint64_t)(mp->src_width - 1u) << mp->frac_bits) - 1u;
    const uint64_t qmax_y = ((uint64_t)(mp->src_height - 1u) << mp->frac_bits) - 1u;
    uint32_t *qx = malloc(w * sizeof *qx), *qy = malloc(w * sizeof *qy);
    uint32_t *px = malloc(w * sizeof *px), *py = malloc(w * sizeof *py);
    uint32_t *xs = NULL;
    uint32_t y, x, step, count, count2, k;

    if (qx == NULL || qy == NULL || px == NULL || py == NULL)
        abort();
    if (!inside(m, mp->entries, (uint64_t)mp->grid_width * mp->grid_height * mp->entry_size) ||
        !inside(m, mp->spans, (uint64_t)h * 4u) ||
        !inside(m, mp->span_list, (uint64_t)mp->span_list_len * 4u))
        abort();
    /* Out-of-range calls are refused. */
    if (fxd_mesh_positions(mp, h, 0, 1, qx, qy) != FXD_E_ARG ||
        fxd_mesh_positions(mp, 0, w, 1, qx, qy) != FXD_E_ARG ||
        fxd_mesh_positions(mp, 0, 0, w + 1u, qx, qy) != FXD_E_ARG ||
        fxd_mesh_row_spans(mp, h, NULL, 0, &count) != FXD_E_ARG)
        abort();

    /* Spans of every row: sorted, non-empty, apart, inside the row. */
    for (y = 0; y < h; y++) {
        if (fxd_mesh_row_spans(mp, y, NULL, 0, &count) != FXD_OK)
            abort();
        if (count > w / 2u + 1u)
            abort();
        free(xs);
        xs = malloc((2u * count + 1u) * sizeof *xs);
        if (xs == NULL)
            abort();
        if (fxd_mesh_row_spans(mp, y, xs, count, &count2) != FXD_OK || count2 != count)
            abort();
        for (k = 0; k < count; k++)
            if (xs[2 * k] >= xs[2 * k + 1] || xs[2 * k + 1] > w ||
                (k > 0 && xs[2 * k] <= xs[2 * k - 1]))
                abort();
        if (count > 1u) { /* a short buffer gets the first spans, the full count */
            if (fxd_mesh_row_spans(mp, y, px, 1, &count2) != FXD_OK || count2 != count ||
                px[0] != xs[0] || px[1] != xs[1])
                abort();
        }
    }

    /* Positions of a sample of rows: inside the source plane, and a run
     * starting anywhere in the row gives the same positions. */
    step = (uint32_t)(((uint64_t)w * h + MESH_PIXELS_MAX - 1u) / MESH_PIXELS_MAX);
    if (step == 0u)
        step = 1;
    for (y = salt % step; y < h; y += step) {
        uint32_t x0, n;
        if (fxd_mesh_positions(mp, y, 0, w, qx, qy) != FXD_OK)
            abort();
        for (x = 0; x < w; x++)
            if (qx[x] > qmax_x || qy[x] > qmax_y)
                abort();
        x0 = (salt ^ (y * 2654435761u)) % w;
        n = 1u + (salt >> 8) % (w - x0);
        if (fxd_mesh_positions(mp, y, x0, n, px, py) != FXD_OK ||
            memcmp(px, qx + x0, n * sizeof *px) != 0 || memcmp(py, qy + x0, n * sizeof *py) != 0)
            abort();
    }
    free(qx);
    free(qy);
    free(px);
    free(py);
    free(xs);
}

#define TILES_MAX 4096u /* tiles looked at per plane and input */

/* A tile plan (fxdewarp/tile.h): every tile's output rectangle inside the
 * plane, its source rectangle inside the source plane and no larger than
 * the plan's largest, and the tight footprint of a tile inside it. */
static void check_tiles(const fxd_map *m, const fxd_map_plane *mp, unsigned plane, uint32_t salt)
{
    uint32_t t, n = mp->tiles_x * mp->tiles_y;
    fxd_rect o, r, f;
    if (mp->tiles == NULL)
        return;
    if (mp->tile_w == 0u || mp->tile_h == 0u || mp->tiles_x == 0u || mp->tiles_y == 0u ||
        !inside(m, mp->tiles, (uint64_t)n * 8u) ||
        fxd_map_tile(m, plane, n, &o, &r) != FXD_E_ARG)
        abort();
    for (t = 0; t < n && t < TILES_MAX; t++) {
        if (fxd_map_tile(m, plane, t, &o, &r) != FXD_OK)
            abort();
        if (o.w == 0u || o.h == 0u || o.x + o.w > mp->width || o.y + o.h > mp->height ||
            r.x + r.w > mp->src_width || r.y + r.h > mp->src_height || r.w > mp->tile_max_w ||
            r.h > mp->tile_max_h || (r.w == 0u) != (r.h == 0u))
            abort();
        if (t == salt % n) { /* the validator's promise, checked once more */
            if (fxd_map_plane_footprint(mp, &o, &f) != FXD_OK)
                abort();
            if (f.w != 0u && (f.x < r.x || f.y < r.y || f.x + f.w > r.x + r.w ||
                              f.y + f.h > r.y + r.h))
                abort();
        }
    }
}

static void check_plane(const fxd_map *m, const fxd_map_plane *mp, uint32_t salt)
{
    if (mp->type == 0u)
        return;
    if (mp->width == 0u || mp->height == 0u || mp->src_width < 2u || mp->src_height < 2u ||
        mp->frac_bits < FXD_FRAC_MIN || mp->frac_bits > FXD_FRAC_MAX)
        abort();
    if (mp->type == FXD_SECT_MESH) {
        check_mesh(m, mp, salt);
        return;
    }
    if (mp->type != FXD_SECT_COORD && mp->type != FXD_SECT_WEIGHTS)
        abort();
    if (!inside(m, mp->entries, (uint64_t)mp->row_bytes * mp->height) ||
        mp->row_bytes != (size_t)mp->width * mp->entry_size)
        abort();
    check_dense(mp);
}

static void check_open(const fxd_map *m, size_t len, uint32_t salt)
{
    fxd_map_section s;
    uint32_t i;
    if (m->size > len || m->size < FXD_MAP_HEADER_SIZE || m->version_major != 1u ||
        m->out_width == 0u || m->out_height == 0u || m->src_width < 2u || m->src_height < 2u ||
        m->full.type == 0u || m->full.width != m->out_width || m->full.height != m->out_height ||
        (m->chroma_siting == FXD_SITING_NONE) != (m->chroma.type == 0u))
        abort();
    if (m->text != NULL && !inside(m, (const uint8_t *)m->text, m->text_len))
        abort();
    for (i = 0; i < m->section_count; i++) {
        if (fxd_map_section_get(m, i, &s) != FXD_OK)
            abort();
        if ((uint64_t)s.offset + s.size > m->size || s.offset % FXD_MAP_SECTION_ALIGN != 0u)
            abort();
    }
    if (fxd_map_section_get(m, m->section_count, &s) != FXD_E_ARG ||
        fxd_map_section_get(m, 0, NULL) != FXD_E_ARG)
        abort();
    check_plane(m, &m->full, salt);
    check_plane(m, &m->chroma, salt * 31u + 7u);
    check_tiles(m, &m->full, FXD_PLANE_FULL, salt);
    if (m->chroma.type != 0u)
        check_tiles(m, &m->chroma, FXD_PLANE_CHROMA, salt);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fxd_map m;
    uint8_t *buf = NULL;
    unsigned mode = 0;
    uint32_t salt = 0;
    size_t n, i;
    int st;

    if (size > 0 && data[0] != FXD_MAP_MAGIC_0) {
        mode = data[0];
        data++;
        size--;
    }
    n = size;
    if (posix_memalign((void **)&buf, FXD_MAP_ALIGN, n ? n : 1) != 0)
        return 0;
    if (n)
        memcpy(buf, data, n);
    fuzz_map_fix(buf, n, mode);
    for (i = 0; i < n; i++)
        salt = salt * 33u + buf[i];

    st = fxd_map_open(&m, buf, n);
    if (st != FXD_OK) {
        check_failed(&m, st);
    } else {
        check_open(&m, n, salt);
        /* The same bytes one byte off alignment are refused as such. */
        if (n > 1u && fxd_map_open(&m, buf + 1, n - 1u) != FXD_E_ALIGN)
            abort();
    }
    if (fxd_map_open(NULL, buf, n) != FXD_E_ARG || fxd_map_open(&m, NULL, n) != FXD_E_ARG)
        abort();
    free(buf);
    return 0;
}
