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

static const char help_main[] =
    "Usage: fxd-map [gen] -o MAP --src WxH --out WxH [options]   build a map\n"
    "       fxd-map [gen] -o MAP --lens FILE --out WxH [options] the same, from a lens file\n"
    "       fxd-map info MAP                                     inspect a map\n"
    "       fxd-map emit-c NAME MAP -o OUT.c                     a map as C source\n"
    "       fxd-map tiles MAP --tile-plan WxH -o OUT             add a tile plan\n"
    "       fxd-map render -o IMAGE | --y4m FILE --src WxH [...]  synthetic fisheye input\n"
    "       fxd-map lens write -o LENS [lens flags]              a lens file from flags\n"
    "       fxd-map lens import CALIB.yml -o LENS [...]          a lens file from OpenCV\n"
    "       fxd-map lens info LENS                               inspect a lens file\n"
    "       fxd-map detect IMAGE -o LENS [...]                   a lens file from a frame\n"
    "       fxd-map preview -o IMAGE --out WxH [...]             where a view looks\n"
    "\n"
    "Run 'fxd-map gen --help', 'fxd-map info --help', 'fxd-map emit-c --help',\n"
    "'fxd-map tiles --help',\n"
    "'fxd-map render --help', 'fxd-map lens --help', 'fxd-map detect --help' or\n"
    "'fxd-map preview --help' for the flags of each subcommand. Without a\n"
    "subcommand name, 'gen' is meant.\n"
    "\n"
    "Examples:\n"
    "  fxd-map -o view.fxdmap --src 1920x1920 --fov 180 --out 1280x720 --hfov 90\n"
    "  fxd-map -o mesh.fxdmap --src 1920x1920 --out 1920x1080 --hfov 120 --kind mesh\n"
    "  fxd-map lens import calib.yml -o cam.fxdlens\n"
    "  fxd-map -o cam.fxdmap --lens cam.fxdlens --out 1280x720 --fit 0\n"
    "  fxd-map detect frame.png -o cam.fxdlens --fov 190\n"
    "  fxd-map preview -o where.png --lens cam.fxdlens --frame frame.png --out 1280x720 --quad\n"
    "\n";

static const char help_lens[] =
    "Usage: fxd-map lens write -o LENS [lens flags] [--provenance \"KIND text\"]\n"
    "       fxd-map lens import CALIB.yml|CALIB.json -o LENS [--fisheye|--pinhole]\n"
    "                           [--src WxH] [--fov DEG|fit]\n"
    "       fxd-map lens info LENS\n"
    "\n"
    "Lens description files (docs/lens.md): the one way every tool names a\n"
    "lens (--lens FILE). Run 'fxd-map lens write --help', 'fxd-map lens import\n"
    "--help' or 'fxd-map lens info --help' for the flags of each.\n"
    "\n"
    "Examples:\n"
    "  fxd-map lens write -o cam.fxdlens --src 1920x1080 --focal 612 --fov 200 \\\n"
    "          --provenance \"datasheet Acme F200, nominal figures\"\n"
    "  fxd-map lens import calib.yml -o cam.fxdlens\n"
    "  fxd-map lens info cam.fxdlens\n"
    "\n";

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
        map_print_help(help_lens);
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
        fputs(help_main, stderr);
        return TOOL_EXIT_USAGE;
    }
    sub = argv[1];
    if ((s = find_sub(subs, sizeof subs / sizeof subs[0], sub)) != NULL)
        return s->run(argc, argv, 2);
    if (is_help(sub)) {
        fputs(help_main, stdout);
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
