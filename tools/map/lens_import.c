/*
 * lens_import.c - fxd-map lens import: an OpenCV calibration (YAML or JSON
 * cv::FileStorage; fxd_opencv_parse, fxd_opencv_to_lens) as a lens file.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/io.h"
#include "fxdewarp/lensfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

#include "../common/tool.h"
#include "map.h"

enum { F_FISHEYE = 1, F_PINHOLE, F_SRC, F_FOV };

static const tool_flag lens_import_flags[] = {
    TOOL_OUTPUT_FLAG, TOOL_HELP_FLAG,
    { "fisheye", 0, 0, F_FISHEYE }, { "pinhole", 0, 0, F_PINHOLE },
    { "src", 0, 1, F_SRC }, { "fov", 0, 1, F_FOV },
    { NULL, 0, 0, 0 }
};

typedef struct lens_import_args {
    const char *out_path;
    fxd_opencv_import_opts o;
    int have_fov;
} lens_import_args;

static int lens_import_flag(void *ctx, int id, const char *v)
{
    lens_import_args *li = ctx;
    double fov_deg = 0.0;
    int rc;
    switch (id) {
    case F_FISHEYE:
    case F_PINHOLE:
        if (li->o.model >= 0)
            return tool_usage("give --fisheye or --pinhole, once");
        li->o.model = id == F_FISHEYE ? 1 : 0;
        return 0;
    case F_SRC: return tool_parse_size("--src", v, &li->o.width, &li->o.height);
    case F_FOV:
        if (li->have_fov++)
            return tool_usage("--fov given twice");
        if (strcmp(v, "fit") == 0)
            return 0;
        rc = tool_parse_angle("--fov", v, &fov_deg);
        if (rc == 0 && !(fov_deg > 0.0 && fov_deg <= 360.0))
            rc = tool_usage("--fov %g: a field of view is above 0 and at most 360 degrees (or "
                            "fit)", fov_deg);
        li->o.fov = fov_deg * RAD;
        return rc;
    default: return -1;
    }
}

/* An error of fxd_opencv_parse / fxd_opencv_to_lens: "CALIB:LINE: message". */
static int text_error(const char *name, const fxd_text_error *err)
{
    if (err->status == FXD_E_NOMEM || err->status == FXD_E_ARG)
        return tool_fail(TOOL_EXIT_INTERNAL, "%s: %s (status %d)", name, err->message,
                         err->status);
    if (err->line > 0)
        return tool_fail(TOOL_EXIT_INPUT, "%s:%u: %s", name, err->line, err->message);
    return tool_fail(TOOL_EXIT_INPUT, "%s: %s", name, err->message);
}

int map_lens_import(int argc, char **argv, int first)
{
    lens_import_args li;
    tool_input_arg in = { "calibration file",
                          "which calibration? (fxd-map lens import CALIB.yml -o LENS)", NULL };
    tool_cmd cmd = { "fxd-map", "fxd-map lens import", lens_import_flags, map_print_help,
                     map_help_lens_import, &li.out_path, "-o LENS is required",
                     { { lens_import_flag, &li }, { tool_input_group, &in } } };
    const char *name;
    fxd_opencv_calib cal;
    fxd_text_error err;
    fxd_lens lens;
    fxd_lens_provenance prov;
    uint8_t *buf = NULL;
    size_t len = 0;
    int rc, st;

    li.out_path = NULL;
    li.o = fxd_opencv_import_opts_default();
    li.have_fov = 0;
    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;
    name = strcmp(in.path, "-") == 0 ? "stdin" : in.path;

    st = fxd_file_read(in.path, FXD_OPENCV_MAX_LEN, &buf, &len);
    if (st == FXD_E_IO)
        return tool_fail(TOOL_EXIT_INPUT, "%s: cannot read: %s", name, strerror(errno));
    if (st == FXD_E_SIZE)
        return tool_fail(TOOL_EXIT_INPUT, "%s: larger than the %u bytes the importer reads",
                         name, (unsigned)FXD_OPENCV_MAX_LEN);
    if (st != FXD_OK)
        return tool_fail(tool_exit_for_input(st), "%s: cannot read: %s (status %d)", name,
                         fxd_status_str(st), st);
    st = fxd_opencv_parse((const char *)buf, len, &cal, &err);
    free(buf);
    if (st != FXD_OK)
        return text_error(name, &err);
    st = fxd_opencv_to_lens(&cal, &li.o, &lens, &prov, &err);
    if (st != FXD_OK) {
        rc = text_error(name, &err);
        if (st == FXD_E_PARSE && cal.nd == 4 && cal.fisheye < 0 && li.o.model < 0)
            tool_msg("give --fisheye or --pinhole to say which model the calibration used");
        return rc;
    }
    if ((rc = map_write_lens_file(li.out_path, &lens, &prov, TOOL_EXIT_INPUT)) != 0)
        return rc;
    map_lens_summary(li.out_path, NULL, &lens, &prov);
    return TOOL_EXIT_OK;
}
