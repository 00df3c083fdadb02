/*
 * tools/common/viewargs.h - the view flags of the tools that make views of
 * a lens (fxd-map gen and preview): the output size, one view (perspective,
 * panorama, equirect) on a mount, or a layout of views (--quad, --dual).
 *
 * Thin like lensargs.h: the views and layouts are the library's
 * (fxd_view_init_*, fxd_view_orient, fxd_view_fit, fxd_layout_grid); here
 * are the flags, their combinations, the defaults that depend on the lens,
 * and the messages.
 */
#ifndef FXD_TOOL_VIEWARGS_H
#define FXD_TOOL_VIEWARGS_H

#include <stdint.h>

#include "fxdewarp/model.h"

/* Flag ids, above any tool's own and the lens flags' (tool_flag.id). */
enum tool_view_flag_id {
    TOOL_VF_OUT = 1100, TOOL_VF_VIEW, TOOL_VF_MOUNT, TOOL_VF_PAN, TOOL_VF_TILT, TOOL_VF_ROLL,
    TOOL_VF_HFOV, TOOL_VF_VIEW_FOCAL, TOOL_VF_AZIMUTH, TOOL_VF_ELEVATION, TOOL_VF_VMAP,
    TOOL_VF_LON, TOOL_VF_LAT, TOOL_VF_FIT, TOOL_VF_FIT_CAP, TOOL_VF_QUAD, TOOL_VF_DUAL
};

/** The view flags, for a tool's tool_flag table (put them before its end entry). */
#define TOOL_VIEW_FLAGS                                                                      \
    { "out", 0, 1, TOOL_VF_OUT }, { "hfov", 0, 1, TOOL_VF_HFOV },                             \
    { "view-focal", 0, 1, TOOL_VF_VIEW_FOCAL }, { "view", 0, 1, TOOL_VF_VIEW },               \
    { "mount", 0, 1, TOOL_VF_MOUNT }, { "pan", 0, 1, TOOL_VF_PAN },                           \
    { "tilt", 0, 1, TOOL_VF_TILT }, { "roll", 0, 1, TOOL_VF_ROLL },                           \
    { "azimuth", 0, 1, TOOL_VF_AZIMUTH }, { "elevation", 0, 1, TOOL_VF_ELEVATION },           \
    { "vmap", 0, 1, TOOL_VF_VMAP }, { "lon", 0, 1, TOOL_VF_LON }, { "lat", 0, 1, TOOL_VF_LAT }, \
    { "fit", 0, 1, TOOL_VF_FIT }, { "fit-cap", 0, 1, TOOL_VF_FIT_CAP },                       \
    { "quad", 0, 0, TOOL_VF_QUAD }, { "dual", 0, 0, TOOL_VF_DUAL }

/** The --help paragraph of the view flags (a string literal, for help texts
 *  built at compile time). */
#define TOOL_VIEW_HELP \
    "View (the output; docs/views.md has the conventions):\n" \
    "  --out WxH            output size in pixels (required; with --quad or --dual,\n" \
    "                       the whole frame)\n" \
    "  --view TYPE          perspective (default: pan, tilt and zoom), panorama (a\n" \
    "                       cylinder about the world vertical) or equirect (longitude\n" \
    "                       x latitude) (e.g. --view panorama)\n" \
    "  --mount M            wall (default: the optical axis level), ceiling (looking\n" \
    "                       down) or floor (looking up) (e.g. --mount ceiling)\n" \
    "  --pan DEG            turn the view right about the world vertical; on a ceiling\n" \
    "                       or floor mount that is about the optical axis (default 0;\n" \
    "                       e.g. --pan 45)\n" \
    "  --tilt DEG           look up (above 0) or down from the horizon (default 0;\n" \
    "                       e.g. --tilt -20)\n" \
    "  --roll DEG           turn the camera clockwise about its axis, so the picture\n" \
    "                       turns counter-clockwise (default 0; e.g. --roll 5)\n" \
    "Perspective views:\n" \
    "  --hfov DEG           horizontal field of view (default 90; below 180)\n" \
    "  --view-focal F       view focal length in pixels instead of --hfov (zoom;\n" \
    "                       e.g. --view-focal 800)\n" \
    "  --fit BALANCE        zoom to the lens instead of --hfov/--view-focal, as\n" \
    "                       OpenCV's balance: 0 is the widest view without invalid\n" \
    "                       pixels, 1 the narrowest that shows the whole field (up to\n" \
    "                       --fit-cap off the axis), between them linear in the focal\n" \
    "                       length (0..1; e.g. --fit 0)\n" \
    "  --fit-cap DEG        with --fit: the largest angle off the view's axis that\n" \
    "                       counts as field (default 80; below 90; e.g. --fit-cap 70)\n" \
    "  --quad               four views in a 2x2 grid, each half the --out size, panned\n" \
    "                       --pan + 0, 90, 180 and 270 degrees, with the same tilt,\n" \
    "                       roll and zoom (--out sides even)\n" \
    "Panoramas (--view panorama):\n" \
    "  --azimuth A0,A1      pan angles at the left and right edges (default -180,180\n" \
    "                       on a ceiling or floor mount, -90,90 on a wall)\n" \
    "  --elevation LO,HI    elevation at the bottom and top edges, up positive\n" \
    "                       (default: ceiling -60,fov/2-90; floor 90-fov/2,60;\n" \
    "                       wall -45,45; e.g. --elevation -50,10)\n" \
    "  --vmap angle|tan     rows linear in the elevation (angle) or in its tangent\n" \
    "                       (tan, default: a true cylinder, vertical lines stay\n" \
    "                       straight) (e.g. --vmap angle)\n" \
    "  --dual               two panoramas splitting the azimuth range at its middle,\n" \
    "                       each W x H/2, stacked: the first half on top (H even)\n" \
    "Equirect views (--view equirect):\n" \
    "  --lon L0,L1          longitude at the left and right edges (default -90,90)\n" \
    "  --lat LO,HI          latitude at the bottom and top edges (default -90,90)\n" \
    "Angles are degrees unless rad follows (e.g. --pan 0.785rad).\n"

/** The mounts' names in fxd_mount order, NULL last (--mount). */
extern const char *const tool_mount_names[];

typedef struct tool_view_args {
    unsigned have;               /* VA_* bits of viewargs.c */
    int have_out;                /* --out given */
    uint32_t ow, oh;             /* --out */
    int type;                    /* fxd_view_type */
    int mount;                   /* fxd_mount */
    double pan, tilt, roll;      /* degrees */
    double hfov, view_f;         /* --hfov (degrees), --view-focal */
    double az0, az1, el_lo, el_hi; /* degrees */
    int vmap;                    /* fxd_vmap */
    double lon0, lon1, lat_lo, lat_hi; /* degrees */
    double fit, fit_cap;         /* --fit balance, --fit-cap degrees */
} tool_view_args;

void tool_view_args_init(tool_view_args *va);

/** Handle flag `id` with value `v`: -1 when it is no view flag, 0 when
 *  taken, else the exit code (a usage message was printed). */
int tool_view_flag(tool_view_args *va, int id, const char *v);

/** tool_view_flag as a flag group of a tool_cmd (ctx: the tool_view_args). */
int tool_view_group(void *va, int id, const char *v);

/** The flags that go with one view type only, and the layouts' sizes:
 *  0, or 1 after a usage message. Call it once --out is known. */
int tool_view_check(tool_view_args *va);

/**
 * Up to four views (*n of them) of `lens` and, for --quad and --dual, their
 * layout (*layout_kind "quad" or "dual", else NULL), of the --out size.
 * 0, or after printing why 1 (views the lens or the values do not allow)
 * or 6.
 */
int tool_view_build(tool_view_args *va, const fxd_lens *lens, fxd_view views[4], unsigned *n,
                    fxd_layout *layout, const char **layout_kind);

#endif /* FXD_TOOL_VIEWARGS_H */
