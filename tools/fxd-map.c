/*
 * fxd-map - make, inspect and test maps and lenses.
 *
 *   fxd-map [gen] -o view.fxdmap --src WxH | --lens FILE --out WxH [lens, view, map flags]
 *   fxd-map info FILE
 *   fxd-map emit-c NAME FILE -o OUT.c
 *   fxd-map tiles FILE --tile-plan WxH -o OUT
 *   fxd-map render -o fisheye.ppm | --y4m FILE [lens flags] [--mount M]
 *   fxd-map lens write -o LENS [lens flags] [--provenance "KIND text"]
 *   fxd-map lens import CALIB.yml|json -o LENS [--fisheye|--pinhole] [--src WxH] [--fov DEG|fit]
 *   fxd-map lens info LENS
 *   fxd-map detect IMAGE -o LENS [--proj P] [--fov DEG] [--method fast|robust]
 *   fxd-map preview [-o FOOTPRINT] [--scale SCALE] --out WxH [lens, view flags]
 *
 * A thin tool: the geometry is fxd_lens / fxd_view / fxd_layout /
 * fxd_mapgen_* (the lens and view flags are tools/common/lensargs.c and
 * viewargs.c), the image circle fxd_circle_*, the pictures fxd_preview_*,
 * the file formats fxd_map_open, fxd_lensfile_*, fxd_opencv_*, C source
 * fxd_map_emit_c, the scene fxd_scene_render_rgb_mount, the files src/io.
 * What is here picks the subcommand; each is one file of tools/map/
 * (map.h), its flag handling and reporting.
 */
#include <stdio.h>
#include <string.h>

#include "fxdewarp/status.h"

#include "common/tool.h"
#include "map/map.h"

typedef struct subcommand {
    const char *name;
    int (*run)(int argc, char **argv, int first);
} subcommand;

/* The entry of `name` in subs[n], or NULL. */
static const subcommand *find_sub(const subcommand *subs, size_t n, const char *name)
{
    size_t k;
    for (k = 0; k < n; k++) {
        if (strcmp(subs[k].name, name) == 0)
            return &subs[k];
    }
    return NULL;
}

static int is_help(const char *arg)
{
    return strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0;
}

static int map_lens(int argc, char **argv, int first)
{
    static const subcommand lens_subs[] = {
        { "write", map_lens_write }, { "import", map_lens_import }, { "info", map_lens_info }
    };
    const char *sub = first < argc ? argv[first] : NULL;
    const subcommand *s;
    tool_set_name("fxd-map", "fxd-map lens");
    if (sub == NULL)
        return tool_usage("which lens command? write, import or info");
    if ((s = find_sub(lens_subs, sizeof lens_subs / sizeof lens_subs[0], sub)) != NULL)
        return s->run(argc, argv, first + 1);
    if (is_help(sub)) {
        map_print_help(map_help_lens);
        return TOOL_EXIT_OK;
    }
    return tool_usage("unknown lens command '%s' (write, import or info)", sub);
}

int main(int argc, char **argv)
{
    static const subcommand subs[] = {
        { "gen", map_gen }, { "info", map_info }, { "render", map_render },
        { "tiles", map_tiles }, { "emit-c", map_emit_c }, { "lens", map_lens },
        { "detect", map_detect }, { "preview", map_preview }
    };
    const subcommand *s;
    const char *sub;

    tool_set_name("fxd-map", "fxd-map");
    if (argc < 2) {
        fputs(map_help_main, stderr);
        return TOOL_EXIT_USAGE;
    }
    sub = argv[1];
    if ((s = find_sub(subs, sizeof subs / sizeof subs[0], sub)) != NULL)
        return s->run(argc, argv, 2);
    if (is_help(sub)) {
        fputs(map_help_main, stdout);
        map_print_help(map_help_gen);
        return TOOL_EXIT_OK;
    }
    if (strcmp(sub, "--version") == 0) {
        printf("fxd-map %s\n", fxd_version());
        return TOOL_EXIT_OK;
    }
    if (sub[0] != '-')
        return tool_usage("unknown subcommand '%s' (gen, info, emit-c, render, lens, "
                          "detect or preview)", sub);
    return map_gen(argc, argv, 1); /* no subcommand name: gen */
}
