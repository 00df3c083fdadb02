/*
 * detect.c - fxd-map detect: find the image circle in a frame from the
 * camera (fxd_circle_detect, _fast) and write the lens it implies
 * (fxd_circle_to_lens) as a lens file.
 */
#include <stdio.h>
#include <string.h>

#include "fxdewarp/circle.h"
#include "fxdewarp/io.h"
#include "fxdewarp/lensfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

#include "../common/lensargs.h"
#include "../common/tool.h"
#include "map.h"

enum { F_PROJ = 1, F_FOV, F_METHOD, F_THRESHOLD };

static const tool_flag detect_flags[] = {
    TOOL_OUTPUT_FLAG, TOOL_HELP_FLAG, { "proj", 0, 1, F_PROJ }, { "fov", 0, 1, F_FOV },
    { "method", 0, 1, F_METHOD }, { "threshold", 0, 1, F_THRESHOLD },
    { NULL, 0, 0, 0 }
};

static const char *const method_names[] = { "fast", "robust", NULL };

typedef struct detect_args {
    const char *out_path;
    double fov_deg;
    unsigned long thr;
    int proj, method, have_thr;  /* proj: fxd_projection; method: method_names */
} detect_args;

static int detect_flag(void *ctx, int id, const char *v)
{
    detect_args *d = ctx;
    switch (id) {
    case F_PROJ:
        if (tool_parse_index("--proj", v, tool_proj_names, &d->proj) != 0)
            return TOOL_EXIT_USAGE;
        d->proj = fxd_projection_from_name(tool_proj_names[d->proj]);
        return 0;
    case F_FOV: return tool_parse_angle("--fov", v, &d->fov_deg);
    case F_METHOD: return tool_parse_index("--method", v, method_names, &d->method);
    case F_THRESHOLD:
        d->have_thr = 1;
        return tool_parse_uint("--threshold", v, 0, 254, &d->thr);
    default: return -1;
    }
}

int map_detect(int argc, char **argv, int first)
{
    detect_args d = { NULL, 180.0, 0, FXD_PROJ_EQUIDISTANT, 1, 0 };
    tool_input_arg in = { "frame", "which frame? (fxd-map detect IMAGE -o LENS)", NULL };
    tool_cmd cmd = { "fxd-map", "fxd-map detect", detect_flags, map_print_help, map_help_detect,
                     &d.out_path, "-o LENS is required",
                     { { detect_flag, &d }, { tool_input_group, &in } } };
    fxd_circle_opts co = fxd_circle_opts_default();
    fxd_host_image img;
    fxd_circle c;
    fxd_lens lens;
    fxd_lens_provenance prov;
    int rc, st;
    char desc[256];

    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;
    if (d.have_thr && d.method != 0)
        return tool_usage("--threshold goes with --method fast");
    if (!(d.fov_deg > 0.0) ||
        d.fov_deg * RAD / 2.0 > fxd_projection_max_theta((fxd_projection)d.proj))
        return tool_usage("--fov %g: out of the %s projection's range", d.fov_deg,
                          fxd_projection_name((fxd_projection)d.proj));
    co.threshold = (unsigned)(d.have_thr ? d.thr : co.threshold);

    if ((rc = tool_load_frame(in.path, &img)) != 0)
        return rc;
    rc = tool_detect_circle(in.path, &img, d.method == 0, &co, &c);
    fxd_host_image_free(&img);
    if (rc != 0)
        return rc;
    st = fxd_circle_to_lens(&c, (fxd_projection)d.proj, d.fov_deg * RAD, &lens);
    if (st == FXD_E_MODEL)
        return tool_usage("the circle found (centre %g,%g, radius %g px) makes no %s lens of "
                          "%g degrees", c.cx, c.cy, c.radius,
                          fxd_projection_name((fxd_projection)d.proj), d.fov_deg);
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "lens setup failed: %s (status %d)",
                         fxd_status_str(st), st);
    memset(&prov, 0, sizeof prov);
    prov.source = FXD_LENS_DETECTED;
    fxd_circle_describe(&c, desc, sizeof desc);
    snprintf(prov.text, sizeof prov.text, "%s", desc);
    fprintf(stderr, "fxd-map: %s: %s\n", in.path, desc);
    if ((rc = map_write_lens_file(d.out_path, &lens, &prov, TOOL_EXIT_INPUT)) != 0)
        return rc;
    map_lens_summary(d.out_path, NULL, &lens, &prov);
    return TOOL_EXIT_OK;
}
