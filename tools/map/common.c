/*
 * common.c - what several subcommands of fxd-map share: the help printer,
 * tile plans (gen --tile-plan, tiles, info) and the lens file writer (lens
 * write, lens import, detect).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/lensfile.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"

#include "../common/lensargs.h"
#include "../common/tool.h"
#include "../common/viewargs.h"
#include "map.h"

int map_write_made(const char *path, int st, char *text, size_t len, const char *what)
{
    int rc;
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "cannot write %s: %s (status %d)", what,
                         fxd_status_str(st), st);
    rc = tool_write_file(path, text, len);
    free(text);
    return rc;
}

int map_reopen(fxd_map *map, uint8_t *buf, size_t len, const char *what)
{
    int st = fxd_map_open(map, buf, len);
    if (st == FXD_OK)
        return 0;
    free(buf);
    return tool_fail(TOOL_EXIT_INTERNAL, "internal error: %s does not validate: %s (status %d)",
                     what, fxd_status_str(st), st);
}

int map_two_outputs(const char *out, const char *out_name, const char *other,
                    const char *other_flag, const char *other_name)
{
    if (out == NULL && other == NULL)
        return tool_usage("nothing to write: give -o %s and/or %s %s", out_name, other_flag,
                          other_name);
    if (out != NULL && other != NULL && strcmp(out, "-") == 0 && strcmp(other, "-") == 0)
        return tool_usage("-o and %s cannot both write to stdout", other_flag);
    return 0;
}

int map_build_views(tool_view_args *va, tool_lens_args *la, fxd_lens *lens,
                    fxd_lens_provenance *prov, fxd_view views[4], unsigned *n,
                    fxd_layout *layout, const char **layout_kind)
{
    int rc;
    if ((rc = tool_view_check(va)) != 0 || (rc = tool_lens_build(la, lens, prov)) != 0)
        return rc;
    return tool_view_build(va, lens, views, n, layout, layout_kind);
}

/* A help text, the lens flags paragraph in place of its "%s", and the exit codes. */
void map_print_help(const char *text)
{
    const char *at = strstr(text, "%s");
    if (at != NULL) {
        fwrite(text, 1, (size_t)(at - text), stdout);
        fputs(tool_lens_help, stdout);
        text = at + 2;
    }
    fputs(text, stdout);
    fputs(tool_exit_codes_help, stdout);
}

/* "tile plan 64x32: 30x34 tiles, largest source tile 70x56 (3920 px), reads
 * 1.23 x the source plane per frame" for each plane that has a plan. */
void map_print_plans(FILE *f, const char *prefix, const fxd_map *map)
{
    unsigned p;
    for (p = 0; p < 2u; p++) {
        const fxd_map_plane *mp = p ? &map->chroma : &map->full;
        uint64_t area = 0;
        uint32_t t, empty = 0;
        if (mp->tiles == NULL)
            continue;
        for (t = 0; t < mp->tiles_x * mp->tiles_y; t++) {
            fxd_rect o, r;
            if (fxd_map_tile(map, p, t, &o, &r) != FXD_OK)
                break;
            area += (uint64_t)r.w * r.h;
            empty += r.w == 0u;
        }
        fprintf(f, "%s%s tile plan %ux%u: %ux%u tiles (%u without a valid pixel), largest "
                   "source tile %ux%u (%lu px), the tiles read %.3f x the source plane per "
                   "frame\n",
                prefix, p ? "chroma" : "full-plane", (unsigned)mp->tile_w, (unsigned)mp->tile_h,
                (unsigned)mp->tiles_x, (unsigned)mp->tiles_y, (unsigned)empty,
                (unsigned)mp->tile_max_w, (unsigned)mp->tile_max_h,
                (unsigned long)mp->tile_max_w * mp->tile_max_h,
                (double)area / ((double)mp->src_width * mp->src_height));
    }
}

/* gen --chroma 422 --tile-plan and tiles on a 4:2:2 map: refused up front
 * (exit 1), as fxd_map_add_tiles refuses them (FXD_E_UNSUPPORTED). */
int map_no_plan_422(void)
{
    return tool_usage("--tile-plan: packed 4:2:2 maps (--chroma 422) have no tile plans yet");
}

/* Replace *buf (a built or loaded map) by the map with a tile plan of
 * tw x th output tiles. */
int map_add_plan(uint8_t **buf, size_t *len, uint32_t tw, uint32_t th)
{
    uint8_t *tb = NULL;
    size_t tl = 0;
    int st = fxd_map_add_tiles(*buf, *len, tw, th, &tb, &tl);
    if (st == FXD_E_UNSUPPORTED) {
        free(*buf);
        *buf = NULL;
        return map_no_plan_422();
    }
    if (st == FXD_E_ARG) {
        fxd_map m;
        int chroma = fxd_map_open(&m, *buf, *len) == FXD_OK && m.chroma.type != 0u;
        free(*buf);
        *buf = NULL;
        return tool_usage("--tile-plan %ux%u: the tile must be 1x1 up to the output size%s",
                          (unsigned)tw, (unsigned)th,
                          chroma ? ", with even sides for a map with chroma" : "");
    }
    free(*buf);
    *buf = NULL;
    if (st == FXD_E_NOMEM)
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory building the tile plan");
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "building the tile plan failed: %s (status %d)",
                         fxd_status_str(st), st);
    *buf = tb;
    *len = tl;
    return TOOL_EXIT_OK;
}

/* Write `lens` as a lens file; `bad_lens_exit` is the exit code when the
 * lens cannot be stored (its values beyond the file's ranges). */
int map_write_lens_file(const char *path, const fxd_lens *lens,
                        const fxd_lens_provenance *prov, int bad_lens_exit)
{
    char *text = NULL;
    size_t len = 0;
    int st = fxd_lensfile_write(lens, prov, &text, &len);
    if (st == FXD_E_ARG)
        return tool_usage("--provenance: the text may hold no control byte and no '#' "
                          "after a blank (a lens file would read it as a comment)");
    if (st == FXD_E_MODEL)
        return tool_fail(bad_lens_exit, "this lens cannot be stored in a lens file: a value "
                         "is beyond the file's ranges (docs/lens.md, \"Keys\")");
    return map_write_made(path, st, text, len, "the lens file");
}

void map_lens_summary(const char *path, const tool_lens_args *la, const fxd_lens *lens,
                      const fxd_lens_provenance *prov)
{
    char desc[1024];
    tool_lens_describe(la, lens, desc, sizeof desc);
    fprintf(stderr, "fxd-map: wrote %s: %s; provenance %s%s%s\n",
            strcmp(path, "-") == 0 ? "stdout" : path, desc, fxd_lens_source_name(prov->source),
            prov->text[0] ? " " : "", prov->text);
}
