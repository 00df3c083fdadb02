/*
 * tiles.c - fxd-map tiles: add a tile plan to a map (or replace the one it
 * has; fxd_map_add_tiles) and write the new map atomically.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/mapfile.h"
#include "fxdewarp/status.h"

#include "../common/tool.h"
#include "map.h"

enum { F_TILE_PLAN = 1 };

static const tool_flag tiles_flags[] = {
    TOOL_OUTPUT_FLAG, { "tile-plan", 0, 1, F_TILE_PLAN }, TOOL_HELP_FLAG,
    { NULL, 0, 0, 0 }
};

typedef struct tiles_args {
    const char *out_path;
    uint32_t tw, th;
} tiles_args;

static int tiles_flag(void *ctx, int id, const char *v)
{
    tiles_args *t = ctx;
    switch (id) {
    case F_TILE_PLAN: return tool_parse_size("--tile-plan", v, &t->tw, &t->th);
    default: return -1;
    }
}

int map_tiles(int argc, char **argv, int first)
{
    tiles_args t = { NULL, 0, 0 };
    tool_input_arg in = { "map", NULL, NULL };
    tool_cmd cmd = { "fxd-map", "fxd-map tiles", tiles_flags, map_print_help, map_help_tiles,
                     &t.out_path, NULL, { { tiles_flag, &t }, { tool_input_group, &in } } };
    fxd_map map;
    uint8_t *buf;
    size_t len;
    int rc;

    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;
    if (in.path == NULL || t.out_path == NULL || t.tw == 0u)
        return tool_usage("which map, tile size and output? (fxd-map tiles MAP --tile-plan "
                          "WxH -o OUT)");
    rc = tool_load_map(in.path, &map, &buf, &len);
    if (rc != TOOL_EXIT_OK)
        return rc;
    if (FXD_SITING_IS_422(map.chroma_siting)) {
        free(buf);
        return map_no_plan_422();
    }
    rc = map_add_plan(&buf, &len, t.tw, t.th);
    if (rc != TOOL_EXIT_OK)
        return rc;
    if ((rc = map_reopen(&map, buf, len, "the map with its plan")) != 0)
        return rc;
    rc = tool_write_file(t.out_path, buf, len);
    if (rc == TOOL_EXIT_OK) {
        fprintf(stderr, "fxd-map: wrote %s: %lu bytes\n",
                strcmp(t.out_path, "-") == 0 ? "stdout" : t.out_path, (unsigned long)len);
        map_print_plans(stderr, "fxd-map: ", &map);
    }
    free(buf);
    return rc;
}
