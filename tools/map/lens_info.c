/*
 * lens_info.c - fxd-map lens info: read a lens file (fxd_lensfile_parse) and
 * print its fields, the widest field of view it allows and where the rays
 * at fov/2 land.
 */
#include <math.h>
#include <stdio.h>

#include "fxdewarp/lensfile.h"
#include "fxdewarp/model.h"

#include "../common/lensargs.h"
#include "../common/tool.h"
#include "map.h"

int map_lens_info(int argc, char **argv, int first)
{
    tool_input_arg in = { "lens file", "which lens file? (fxd-map lens info LENS)", NULL };
    tool_cmd cmd = { "fxd-map", "fxd-map lens info", tool_help_flags, map_print_help,
                     map_help_lens_info, NULL, NULL, { { tool_input_group, &in } } };
    fxd_lens lens;
    fxd_lens_provenance prov;
    double fy, half, ex[3], ey[3], sx, sy, rx = -1.0, ry = -1.0;
    unsigned i;
    int rc;

    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;
    if ((rc = tool_lens_read(in.path, &lens, &prov)) != 0)
        return rc;

    fy = lens.fy > 0.0 ? lens.fy : lens.f;
    half = lens.fov / 2.0;
    ex[0] = sin(half), ex[1] = 0.0, ex[2] = cos(half);
    ey[0] = 0.0, ey[1] = sin(half), ey[2] = cos(half);
    if (fxd_lens_project(&lens, ex, &sx, &sy))
        rx = hypot(sx - lens.cx, sy - lens.cy);
    if (fxd_lens_project(&lens, ey, &sx, &sy))
        ry = hypot(sx - lens.cx, sy - lens.cy);

    printf("file: %s\n", in.path);
    printf("provenance: %s%s%s\n", fxd_lens_source_name(prov.source), prov.text[0] ? " " : "",
           prov.text);
    printf("projection: %s\n", fxd_projection_name(lens.proj));
    printf("image size: %ux%u\n", (unsigned)lens.width, (unsigned)lens.height);
    printf("center: %.10g, %.10g px\n", lens.cx, lens.cy);
    if (fy == lens.f)
        printf("focal: %.10g px\n", lens.f);
    else
        printf("focal: fx %.10g px, fy %.10g px\n", lens.f, fy);
    printf("skew: %.10g\n", lens.skew);
    printf("fov: %.10g deg\n", lens.fov / RAD);
    if (lens.dist.model == FXD_DIST_NONE) {
        printf("distortion: none\n");
    } else {
        printf("distortion: %s (%s):", fxd_distortion_name(lens.dist.model),
               tool_dist_coeff_names(lens.dist.model));
        for (i = 0; i < lens.dist.n; i++)
            printf(" %.10g", lens.dist.c[i]);
        printf("\n");
    }
    printf("max fov: %.6g deg (the widest field the projection and the distortion map one "
           "to one)\n", fxd_lens_max_fov(&lens) / RAD);
    if (rx >= 0.0 && ry >= 0.0)
        printf("field edge: the rays at fov/2 land %.6g px (along x) and %.6g px (along y) "
               "from the centre\n", rx, ry);
    if (fflush(stdout) != 0 || ferror(stdout))
        return tool_fail(TOOL_EXIT_OUTPUT, "cannot write to stdout");
    return TOOL_EXIT_OK;
}
