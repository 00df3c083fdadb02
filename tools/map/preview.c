/*
 * preview.c - fxd-map preview: pictures of what a view (or a layout) does
 * to the fisheye frame: its footprint on the frame (fxd_preview_footprint,
 * _footprint_layout) and the scale map of the output (fxd_preview_scale).
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "fxdewarp/image.h"
#include "fxdewarp/io.h"
#include "fxdewarp/model.h"
#include "fxdewarp/preview.h"
#include "fxdewarp/status.h"

#include "../common/lensargs.h"
#include "../common/viewargs.h"
#include "../common/tool.h"
#include "map.h"

static const char help_preview[] =
    "Usage: fxd-map preview [-o FOOTPRINT] [--scale SCALE] --out WxH [lens flags]\n"
    "                       [view flags] [preview flags]\n"
    "\n"
    "Pictures of what a view (or a --quad or --dual layout) does to the fisheye\n"
    "frame, with the view flags of 'fxd-map gen' (docs/views.md):\n"
    "  the footprint: the frame (--frame IMAGE, the lens's size; else the test\n"
    "    scene rendered through the lens on the view's --mount), dimmed, with\n"
    "    the image of each view's border and grid drawn on it, each cell of a\n"
    "    layout in its own colour (fxd_preview_footprint, _footprint_layout);\n"
    "  the scale map: the output, each pixel coloured by how many source pixels\n"
    "    one output pixel spans, blue where the view magnifies (soft), red where\n"
    "    it decimates (aliasing), white at 1, black without a source\n"
    "    (fxd_preview_scale); the range goes to stderr.\n"
    "At least one of -o and --scale is needed.\n"
    "\n"
    "  -o, --output FOOTPRINT  the footprint image: .png (if built with libpng),\n"
    "                       .ppm, '-' for PPM on stdout\n"
    "  --scale SCALE        the scale map image (e.g. --scale scale.png)\n"
    "  --dim D              footprint: background brightness, 0..1 (default 0.6)\n"
    "  --grid N             footprint: grid lines every 1/N of the view (default 8;\n"
    "                       0 or 1: the border only; e.g. --grid 4)\n"
    "  --border-px N        footprint: border line width, 1..7 px (default 1)\n"
    "  --grid-px N          footprint: grid line width, 1..7 px (default 1)\n"
    "  --grid-alpha A       footprint: grid opacity, above 0 and at most 1 (default\n"
    "                       0.6; e.g. --grid-alpha 0.75)\n"
    "  --measure M          scale map: area (default, sqrt |det J|), max (the most\n"
    "                       decimated direction) or min (the most magnified)\n"
    "  --no-legend          scale map: no colour ramp along the bottom\n"
    "  --no-contours        scale map: no darkened lines at 1/4, 1/2, 1, 2, 4\n"
    "  --ss N               the test scene's supersampling (1..16, default 1)\n"
    "  -h, --help           this help\n"
    "\n"
    "%s"
    "\n"
    TOOL_VIEW_HELP
    "\n"
    "Examples:\n"
    "  fxd-map preview -o where.png --src 960x960 --fov 200 --mount ceiling --quad \\\n"
    "          --out 960x540 --hfov 90 --tilt -30 --border-px 3 --grid-alpha 0.75 --dim 0.7\n"
    "  fxd-map preview -o where.png --scale scale.png --lens cam.fxdlens \\\n"
    "          --frame frame.png --out 1280x720 --pan 30 --fit 0\n"
    "  fxd-map preview --scale scale.ppm --src 1920x1920 --out 1920x1080 --hfov 150 \\\n"
    "          --measure max --no-legend --no-contours\n"
    "  fxd-map preview -o pano.png --src 640x640 --fov 200 --mount ceiling \\\n"
    "          --view panorama --out 960x210 --azimuth -180,180 --elevation -50,10 \\\n"
    "          --vmap tan --grid 4 --grid-px 2 --ss 2\n"
    "  fxd-map preview -o dual.png --src 640x640 --proj equisolid --fov 200 \\\n"
    "          --radius 300 --mount floor --dual --out 960x420 --vmap angle\n"
    "  fxd-map preview -o eq.png --src 960x960 --focal 275 --fov 200 --view equirect \\\n"
    "          --out 640x576 --lon -100,100 --lat -90,90\n"
    "  fxd-map preview -o kb.png --src 1920x1080 --fx 612.4 --fy 611.9 --skew 0.0021 \\\n"
    "          --center 961.2,538.7 --dist kannala-brandt:0.0254,-0.0067,0.0011,-0.00012 \\\n"
    "          --fov 200 --out 1280x720 --fit 1 --fit-cap 70 --roll 5\n"
    "  fxd-map preview -o zoom.png --center auto --frame frame.png --fov 190 \\\n"
    "          --out 640x480 --view-focal 800 --tilt 10\n"
    "\n";

enum {
    F_OUTPUT = 1, F_HELP, F_SCALE, F_DIM, F_GRID, F_BORDER_PX, F_GRID_PX, F_GRID_ALPHA,
    F_MEASURE, F_NO_LEGEND, F_NO_CONTOURS, F_SS
};

static const tool_flag preview_flags[] = {
    { "output", 'o', 1, F_OUTPUT }, { "help", 'h', 0, F_HELP }, { "scale", 0, 1, F_SCALE },
    TOOL_LENS_FLAGS, TOOL_VIEW_FLAGS,
    { "dim", 0, 1, F_DIM }, { "grid", 0, 1, F_GRID }, { "border-px", 0, 1, F_BORDER_PX },
    { "grid-px", 0, 1, F_GRID_PX }, { "grid-alpha", 0, 1, F_GRID_ALPHA },
    { "measure", 0, 1, F_MEASURE }, { "no-legend", 0, 0, F_NO_LEGEND },
    { "no-contours", 0, 0, F_NO_CONTOURS }, { "ss", 0, 1, F_SS },
    { NULL, 0, 0, 0 }
};

static const char *const measure_names[] = { "area", "max", "min", NULL };

typedef struct preview_args {
    const char *out_path, *scale_path;
    unsigned long ss;
    double dim;
    int measure;                 /* measure_names */
    fxd_footprint_opts fo;
    fxd_scale_opts so;
} preview_args;

static int preview_flag(void *ctx, int id, const char *v)
{
    preview_args *p = ctx;
    unsigned long n;
    int rc;
    switch (id) {
    case F_OUTPUT: p->out_path = v; return 0;
    case F_SCALE: p->scale_path = v; return 0;
    case F_DIM:
        rc = tool_parse_number("--dim", v, &p->dim);
        if (rc == 0 && !(p->dim >= 0.0 && p->dim <= 1.0))
            rc = tool_usage("--dim %g: the brightness is 0..1", p->dim);
        return rc;
    case F_GRID:
        if ((rc = tool_parse_uint("--grid", v, 0, 1024, &n)) == 0)
            p->fo.grid = (unsigned)n;
        return rc;
    case F_BORDER_PX:
        if ((rc = tool_parse_uint("--border-px", v, 1, 7, &n)) == 0)
            p->fo.border_px = (unsigned)n;
        return rc;
    case F_GRID_PX:
        if ((rc = tool_parse_uint("--grid-px", v, 1, 7, &n)) == 0)
            p->fo.grid_px = (unsigned)n;
        return rc;
    case F_GRID_ALPHA:
        rc = tool_parse_number("--grid-alpha", v, &p->fo.grid_alpha);
        if (rc == 0 && !(p->fo.grid_alpha > 0.0 && p->fo.grid_alpha <= 1.0))
            rc = tool_usage("--grid-alpha %g: above 0 and at most 1", p->fo.grid_alpha);
        return rc;
    case F_MEASURE: return tool_parse_index("--measure", v, measure_names, &p->measure);
    case F_NO_LEGEND: p->so.legend = 0; return 0;
    case F_NO_CONTOURS: p->so.contours = 0; return 0;
    case F_SS: return tool_parse_uint("--ss", v, 1, 16, &p->ss);
    default: return -1;
    }
}

static int save_image(const char *path, const fxd_host_image *img)
{
    fxd_image v = fxd_host_image_view(img);
    int st = fxd_image_save(path, &v);
    return st == FXD_OK ? 0 : tool_write_error(path, st, errno);
}

/* The footprint's background: --frame, dimmed, or the scene through the lens. */
static int preview_background(const tool_lens_args *la, const fxd_lens *lens, int mount,
                              unsigned ss, double dim, fxd_host_image *canvas)
{
    fxd_host_image src;
    fxd_image sv, cv;
    fxd_const_image cs;
    int rc, st;
    memset(&src, 0, sizeof src);
    if (la->frame != NULL) {
        if ((rc = tool_load_frame(la->frame, &src)) != 0)
            return rc;
        if (src.width != lens->width || src.height != lens->height) {
            rc = tool_fail(TOOL_EXIT_MISMATCH, "%s is %ux%u but the lens is %ux%u", la->frame,
                           (unsigned)src.width, (unsigned)src.height, (unsigned)lens->width,
                           (unsigned)lens->height);
            fxd_host_image_free(&src);
            return rc;
        }
    } else {
        st = fxd_host_image_alloc(&src, FXD_PIX_RGB24, lens->width, lens->height);
        if (st == FXD_OK)
            st = fxd_scene_render_rgb_mount(lens, (fxd_mount)mount, ss, src.data, src.stride);
        if (st != FXD_OK) {
            if (src.data != NULL)
                fxd_host_image_free(&src);
            return tool_fail(TOOL_EXIT_INTERNAL, "rendering the scene failed: %s (status %d)",
                             fxd_status_str(st), st);
        }
    }
    sv = fxd_host_image_view(&src);
    cs = fxd_image_const(&sv);
    cv = fxd_host_image_view(canvas);
    st = fxd_preview_background(&cs, dim, &cv);
    fxd_host_image_free(&src);
    if (st == FXD_E_FORMAT)
        return tool_fail(TOOL_EXIT_INPUT, "%s: a pixel format the preview cannot draw on",
                         la->frame);
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "preview background failed: %s (status %d)",
                         fxd_status_str(st), st);
    return 0;
}

int map_preview(int argc, char **argv, int first)
{
    preview_args p;
    tool_lens_args la;
    tool_view_args va;
    tool_cmd cmd = { "fxd-map", "fxd-map preview", preview_flags, F_HELP, map_print_help,
                     help_preview,
                     { { preview_flag, &p }, { tool_view_group, &va }, { tool_lens_group, &la } } };
    const char *layout_kind = NULL;
    unsigned nviews = 0;
    int rc, st;
    fxd_scale_stats stats;
    fxd_lens lens;
    fxd_lens_provenance prov;
    fxd_view views[4];
    static fxd_layout layout;
    fxd_lens_view lv;
    fxd_lens_layout ll;
    fxd_host_image img;
    fxd_image iv;

    p.out_path = NULL;
    p.scale_path = NULL;
    p.ss = 1;
    p.dim = 0.6;
    p.measure = 0;
    p.fo = fxd_footprint_opts_default();
    p.so = fxd_scale_opts_default();
    tool_lens_args_init(&la);
    la.frame_ok = 1;
    tool_view_args_init(&va);
    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;
    if (p.out_path == NULL && p.scale_path == NULL)
        return tool_usage("nothing to write: give -o FOOTPRINT and/or --scale SCALE");
    if (p.out_path != NULL && p.scale_path != NULL && strcmp(p.out_path, "-") == 0 &&
        strcmp(p.scale_path, "-") == 0)
        return tool_usage("-o and --scale cannot both write to stdout");
    if ((p.out_path != NULL && tool_has_ext(p.out_path, ".png") && !fxd_png_available()) ||
        (p.scale_path != NULL && tool_has_ext(p.scale_path, ".png") && !fxd_png_available()))
        return tool_usage("this build has no PNG support; write .ppm");
    if (!va.have_out)
        return tool_usage("--out WxH is required (the output view size)");
    p.so.measure = p.measure == 1 ? FXD_SCALE_MAX : p.measure == 2 ? FXD_SCALE_MIN : FXD_SCALE_AREA;
    if ((rc = tool_view_check(&va)) != 0)
        return rc;
    if ((rc = tool_lens_build(&la, &lens, &prov)) != 0)
        return rc;
    if ((rc = tool_view_build(&va, &lens, views, &nviews, &layout, &layout_kind)) != 0)
        return rc;

    if (p.out_path != NULL) {
        uint8_t rgb[3];
        st = fxd_host_image_alloc(&img, FXD_PIX_RGB24, lens.width, lens.height);
        if (st != FXD_OK)
            return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
        rc = preview_background(&la, &lens, va.mount, (unsigned)p.ss, p.dim, &img);
        if (rc == 0) {
            iv = fxd_host_image_view(&img);
            fxd_preview_palette(0, rgb);
            st = layout_kind != NULL ? fxd_preview_footprint_layout(&lens, &layout, &p.fo, &iv)
                                     : fxd_preview_footprint(&lens, &views[0], rgb, &p.fo, &iv);
            rc = st == FXD_OK ? save_image(p.out_path, &img)
                              : tool_fail(TOOL_EXIT_INTERNAL, "drawing the footprint failed: "
                                          "%s (status %d)", fxd_status_str(st), st);
        }
        fxd_host_image_free(&img);
        if (rc != 0)
            return rc;
        fprintf(stderr, "fxd-map: wrote %s: the footprint of the %ux%u %s%s on the %ux%u %s\n",
                strcmp(p.out_path, "-") == 0 ? "stdout" : p.out_path, (unsigned)va.ow,
                (unsigned)va.oh,
                layout_kind != NULL ? layout_kind : fxd_view_type_name(views[0].type),
                layout_kind != NULL ? " layout" : " view", (unsigned)lens.width,
                (unsigned)lens.height, la.frame != NULL ? la.frame : "test scene");
    }
    if (p.scale_path != NULL) {
        fxd_coord_fn fn = layout_kind != NULL ? fxd_lens_layout_coord : fxd_lens_view_coord;
        void *ctx = layout_kind != NULL ? (void *)&ll : (void *)&lv;
        lv.lens = &lens;
        lv.view = &views[0];
        ll.lens = &lens;
        ll.layout = &layout;
        st = fxd_host_image_alloc(&img, FXD_PIX_RGB24, va.ow, va.oh);
        if (st != FXD_OK)
            return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
        iv = fxd_host_image_view(&img);
        st = fxd_preview_scale(va.ow, va.oh, fn, ctx, &p.so, &iv, &stats);
        rc = st == FXD_OK ? save_image(p.scale_path, &img)
                          : tool_fail(TOOL_EXIT_INTERNAL, "the scale map failed: %s (status %d)",
                                      fxd_status_str(st), st);
        fxd_host_image_free(&img);
        if (rc != 0)
            return rc;
        if (stats.valid > 0)
            fprintf(stderr, "fxd-map: wrote %s: %s scale %.3g..%.3g source px per output px; "
                    "%.1f%% of the valid pixels magnified (below 1), %.1f%% decimated (above "
                    "1)\n", strcmp(p.scale_path, "-") == 0 ? "stdout" : p.scale_path,
                    measure_names[p.measure], stats.min, stats.max,
                    100.0 * (double)stats.magnified / (double)stats.valid,
                    100.0 * (double)stats.decimated / (double)stats.valid);
        else
            fprintf(stderr, "fxd-map: wrote %s: no output pixel has a source\n",
                    strcmp(p.scale_path, "-") == 0 ? "stdout" : p.scale_path);
    }
    return TOOL_EXIT_OK;
}
