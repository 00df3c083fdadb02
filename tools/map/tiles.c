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

static const char help_tiles[] =
    "Usage: fxd-map tiles MAP --tile-plan WxH -o OUT\n"
    "\n"
    "Add a tile plan to a map (or replace the one it has) and write the new map\n"
    "atomically. A tile plan cuts the output into WxH tiles (the last column\n"
    "and row may be smaller) and stores, for each tile and each plane, the\n"
    "source rectangle it reads, 2x2 interpolation neighbours included: the\n"
    "tight bounding box. Firmware that processes a frame tile by tile copies\n"
    "that rectangle into a small buffer (DMA into SRAM) and remaps the tile\n"
    "from it with fxd_remap_tile(), getting the bytes of the whole-frame path.\n"
    "The plan's largest rectangle is the buffer size a tile needs. A map with\n"
    "a chroma plane needs even W and H (the chroma tile is W/2 x H/2). A packed\n"
    "4:2:2 map (fxd-map gen --chroma 422) has no tile plans yet: refused, exit 1.\n"
    "Readers that predate tile plans skip them. docs/mapfile.md, \"Tile plans\".\n"
    "\n"
    "  --tile-plan WxH      output tile size (required)\n"
    "  -o, --output OUT     the map to write ('-' for stdout; may be MAP itself)\n"
    "  -h, --help           this help\n"
    "\n"
    "Example:\n"
    "  fxd-map tiles view.fxdmap --tile-plan 64x32 -o view-tiles.fxdmap\n"
    "\n";

enum { F_OUTPUT = 1, F_HELP, F_TILE_PLAN };

static const tool_flag tiles_flags[] = {
    { "output", 'o', 1, F_OUTPUT }, { "tile-plan", 0, 1, F_TILE_PLAN },
    { "help", 'h', 0, F_HELP },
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
    case F_OUTPUT: t->out_path = v; return 0;
    case F_TILE_PLAN: return tool_parse_size("--tile-plan", v, &t->tw, &t->th);
    default: return -1;
    }
}

int map_tiles(int argc, char **argv, int first)
{
    tiles_args t = { NULL, 0, 0 };
    tool_input_arg in = { "map", NULL };
    tool_cmd cmd = { "fxd-map", "fxd-map tiles", tiles_flags, F_HELP, map_print_help,
                     help_tiles, { { tiles_flag, &t }, { tool_input_group, &in } } };
    uint8_t *buf;
    size_t len;
    fxd_map map;
    int rc, st;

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
    st = fxd_map_open(&map, buf, len);
    if (st != FXD_OK) {
        free(buf);
        return tool_fail(TOOL_EXIT_INTERNAL, "internal error: the map with its plan does not "
                         "validate: %s (status %d)", fxd_status_str(st), st);
    }
    rc = tool_write_file(t.out_path, buf, len);
    if (rc == TOOL_EXIT_OK) {
        fprintf(stderr, "fxd-map: wrote %s: %lu bytes\n",
                strcmp(t.out_path, "-") == 0 ? "stdout" : t.out_path, (unsigned long)len);
        map_print_plans(stderr, "fxd-map: ", &map);
    }
    free(buf);
    return rc;
}
