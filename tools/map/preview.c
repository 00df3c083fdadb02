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

enum {
    F_SCALE = 1, F_DIM, F_GRID, F_BORDER_PX, F_GRID_PX, F_GRID_ALPHA,
    F_MEASURE, F_NO_LEGEND, F_NO_CONTOURS, F_SS
};

static const tool_flag preview_flags[] = {
    TOOL_OUTPUT_FLAG, TOOL_HELP_FLAG, { "scale", 0, 1, F_SCALE },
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
    int rc;
    switch (id) {
    case F_SCALE: p->scale_path = v; return 0;
    case F_DIM:
        rc = tool_parse_number("--dim", v, &p->dim);
        if (rc == 0 && !(p->dim >= 0.0 && p->dim <= 1.0))
            rc = tool_usage("--dim %g: the brightness is 0..1", p->dim);
        return rc;
    case F_GRID: return tool_parse_unsigned("--grid", v, 0, 1024, &p->fo.grid);
    case F_BORDER_PX: return tool_parse_unsigned("--border-px", v, 1, 7, &p->fo.border_px);
    case F_GRID_PX: return tool_parse_unsigned("--grid-px", v, 1, 7, &p->fo.grid_px);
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
    tool_cmd cmd = { "fxd-map", "fxd-map preview", preview_flags, map_print_help,
                     map_help_preview, &p.out_path, NULL,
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
    if ((rc = map_two_outputs(p.out_path, "FOOTPRINT", p.scale_path, "--scale", "SCALE")) != 0)
        return rc;
    if ((p.out_path != NULL && tool_has_ext(p.out_path, ".png") && !fxd_png_available()) ||
        (p.scale_path != NULL && tool_has_ext(p.scale_path, ".png") && !fxd_png_available()))
        return tool_usage("this build has no PNG support; write .ppm");
    if (!va.have_out)
        return tool_usage("--out WxH is required (the output view size)");
    p.so.measure = p.measure == 1 ? FXD_SCALE_MAX : p.measure == 2 ? FXD_SCALE_MIN : FXD_SCALE_AREA;
    if ((rc = map_build_views(&va, &la, &lens, &prov, views, &nviews, &layout, &layout_kind)) != 0)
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
