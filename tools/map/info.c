/*
 * info.c - fxd-map info: validate a map file with the library's reader
 * (fxd_map_open) and print its header, sections, tile plans and
 * provenance text.
 */
#include <stdio.h>
#include <stdlib.h>

#include "fxdewarp/mapfile.h"
#include "fxdewarp/mesh.h"
#include "fxdewarp/model.h"
#include "fxdewarp/plan.h"
#include "fxdewarp/status.h"

#include "../common/tool.h"
#include "map.h"

static const char *section_type_name(uint32_t t)
{
    switch (t) {
    case FXD_SECT_TEXT: return "text";
    case FXD_SECT_COORD: return "coord";
    case FXD_SECT_WEIGHTS: return "weights";
    case FXD_SECT_MESH: return "mesh";
    case FXD_SECT_SPANS: return "spans";
    case FXD_SECT_TILES: return "tiles";
    default: return "unknown";
    }
}

static const char *siting_long_name(unsigned s)
{
    switch (s) {
    case FXD_SITING_NONE: return "none (no chroma plane)";
    case FXD_SITING_CENTER: return "jpeg (C420jpeg, centred)";
    case FXD_SITING_LEFT: return "mpeg2 (C420mpeg2, left)";
    case FXD_SITING_TOPLEFT: return "paldv (C420paldv, top-left)";
    case FXD_SITING_422: return "422 (4:2:2: YUYV, UYVY, C422; co-sited with even columns, every row)";
    default: return "unknown";
    }
}

/* Slice mode (plan.h): the plan's band table for the map's own format
 * (gray, NV12 for 4:2:0 chroma, YUYV for 4:2:2), and the ring a sensor
 * delivering INFO_SLICE rows at a time needs (fxd_slice_ring_rows). */
#define INFO_SLICE 16u

static void print_slices(const fxd_map *map)
{
    const fxd_pixfmt fmt = FXD_SITING_IS_422(map->chroma_siting) ? FXD_PIX_YUYV
                           : map->chroma.type != 0u               ? FXD_PIX_NV12
                                                                  : FXD_PIX_GRAY8;
    size_t ss[FXD_MAX_PLANES] = {0, 0, 0}, ds[FXD_MAX_PLANES] = {0, 0, 0};
    fxd_plan plan;
    uint32_t ring, window;
    unsigned p;
    for (p = 0; p < fxd_pixfmt_planes(fmt); p++) {
        uint32_t w, h;
        fxd_plane_dims(fmt, p, map->src_width, map->src_height, &w, &h);
        ss[p] = (size_t)w * fxd_pixfmt_plane_bpp(fmt, p);
        fxd_plane_dims(fmt, p, map->out_width, map->out_height, &w, &h);
        ds[p] = (size_t)w * fxd_pixfmt_plane_bpp(fmt, p);
    }
    if (fxd_plan_init(&plan, map, fmt, ss, ds, FXD_KERNEL_SCALAR) != FXD_OK ||
        fxd_slice_ring_rows(&plan, INFO_SLICE, &ring, &window) != FXD_OK) {
        printf("slice mode: not planned\n");
        return;
    }
    printf("slice mode (%s): %u bands of %u output rows; a sensor delivering %u-row slices "
           "needs a ring of %u source rows (of %u; tallest band window %u rows)\n",
           fxd_pixfmt_name(fmt), (unsigned)plan.nbands, (unsigned)plan.band_h, INFO_SLICE,
           (unsigned)ring, (unsigned)map->src_height, (unsigned)window);
}

int map_info(int argc, char **argv, int first)
{
    tool_input_arg in = { "map file", "which map? (fxd-map info MAP)", NULL };
    tool_cmd cmd = { "fxd-map", "fxd-map info", tool_help_flags, map_print_help, map_help_info,
                     NULL, NULL, { { tool_input_group, &in } } };
    fxd_map map;
    uint8_t *buf;
    size_t len;
    uint32_t i;
    int rc;

    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;
    rc = tool_load_map(in.path, &map, &buf, &len);
    if (rc != TOOL_EXIT_OK)
        return rc;

    printf("file: %s (%lu bytes, %lu declared)\n", in.path, (unsigned long)len,
           (unsigned long)map.size);
    printf("format version: %u.%u\n", (unsigned)map.version_major, (unsigned)map.version_minor);
    printf("output: %ux%u\n", (unsigned)map.out_width, (unsigned)map.out_height);
    printf("source: %ux%u\n", (unsigned)map.src_width, (unsigned)map.src_height);
    printf("chroma siting: %s\n", siting_long_name(map.chroma_siting));
    printf("sections: %u (table at offset %u)\n", (unsigned)map.section_count,
           (unsigned)map.section_table);
    for (i = 0; i < map.section_count; i++) {
        fxd_map_section s;
        if (fxd_map_section_get(&map, i, &s) != FXD_OK)
            continue;
        printf("  [%u] type %s (%u), plane %s (%u), flags 0x%04x%s\n",
               (unsigned)i, section_type_name(s.type), (unsigned)s.type,
               s.plane == FXD_PLANE_FULL ? "full" : s.plane == FXD_PLANE_CHROMA ? "chroma"
               : s.plane == FXD_PLANE_CHROMA422 ? "chroma 4:2:2" : "?",
               (unsigned)s.plane, (unsigned)s.flags,
               (s.flags & FXD_MAP_SECT_CRITICAL) ? " (critical)" : "");
        printf("      offset %u, size %u bytes\n", (unsigned)s.offset, (unsigned)s.size);
        if (s.type == FXD_SECT_COORD || s.type == FXD_SECT_WEIGHTS)
            printf("      %ux%u entries, F=%u, n=%u, entry format %s (%u), %u bytes per entry\n",
                   (unsigned)s.width, (unsigned)s.height, (unsigned)s.frac_bits,
                   (unsigned)s.weight_bits, tool_entry_format_name(s.entry_format),
                   (unsigned)s.entry_format, (unsigned)s.entry_size);
        if (s.type == FXD_SECT_MESH)
            printf("      %ux%u vertices, s=%u (a vertex every %u pixels), F=%u, vertex format "
                   "%s (%u), %u bytes per vertex\n",
                   (unsigned)s.width, (unsigned)s.height, (unsigned)s.weight_bits,
                   1u << (s.weight_bits & 31u), (unsigned)s.frac_bits,
                   tool_entry_format_name(s.entry_format), (unsigned)s.entry_format,
                   (unsigned)s.entry_size);
        if (s.type == FXD_SECT_SPANS && s.plane <= FXD_PLANE_CHROMA422) {
            const fxd_map_plane *mp = s.plane != FXD_PLANE_FULL ? &map.chroma : &map.full;
            uint64_t npix = 0, nspans = 0;
            uint32_t y, xs[2], cnt, rows_multi = 0, rows_empty = 0;
            for (y = 0; y < mp->height; y++) {
                uint32_t k, *all;
                if (fxd_mesh_row_spans(mp, y, NULL, 0, &cnt) != FXD_OK)
                    break;
                nspans += cnt;
                rows_multi += cnt > 1u;
                rows_empty += cnt == 0u;
                all = cnt > 1u ? malloc((size_t)cnt * 2u * sizeof *all) : xs;
                if (all == NULL || fxd_mesh_row_spans(mp, y, all, cnt, &cnt) != FXD_OK) {
                    if (all != xs)
                        free(all);
                    break;
                }
                for (k = 0; k < cnt; k++)
                    npix += all[2u * k + 1u] - all[2u * k];
                if (all != xs)
                    free(all);
            }
            printf("      %ux%u pixels, %lu spans (%u rows with several, %u without any), "
                   "%u in the span list; %.1f%% of the pixels valid\n",
                   (unsigned)s.width, (unsigned)s.height, (unsigned long)nspans,
                   (unsigned)rows_multi, (unsigned)rows_empty, (unsigned)mp->span_list_len,
                   100.0 * (double)npix / ((double)s.width * s.height));
        }
    }
    map_print_plans(stdout, "", &map);
    print_slices(&map);
    if (map.text != NULL && map.text_len > 0) {
        size_t start = 0, k;
        printf("provenance:\n");
        for (k = 0; k <= map.text_len; k++) {
            if (k == map.text_len || map.text[k] == '\n') {
                if (k > start || k < map.text_len)
                    printf("  %.*s\n", (int)(k - start), map.text + start);
                start = k + 1;
            }
        }
    } else {
        printf("provenance: none\n");
    }
    free(buf);
    if (fflush(stdout) != 0 || ferror(stdout))
        return tool_fail(TOOL_EXIT_OUTPUT, "cannot write to stdout");
    return TOOL_EXIT_OK;
}
