/*
 * render.c - fxd-map render: the built-in test scene through a lens
 * (fxd_scene_render_rgb_mount), as an image and/or a Y4M stream whose
 * frames are stamped with their numbers: synthetic input for fxd-apply.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/image.h"
#include "fxdewarp/io.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

#include "../common/lensargs.h"
#include "../common/pixconv.h"
#include "../common/viewargs.h"
#include "../common/tool.h"
#include "map.h"

enum { F_MOUNT = 1, F_SS, F_GRAY, F_Y4M, F_FRAMES, F_CHROMA };

static const tool_flag render_flags[] = {
    TOOL_OUTPUT_FLAG, TOOL_HELP_FLAG,
    TOOL_LENS_FLAGS, { "mount", 0, 1, F_MOUNT }, { "ss", 0, 1, F_SS }, { "gray", 0, 0, F_GRAY },
    { "y4m", 0, 1, F_Y4M }, { "frames", 0, 1, F_FRAMES }, { "chroma", 0, 1, F_CHROMA },
    { NULL, 0, 0, 0 }
};

static const char *const y4m_chroma_names[] = { "mono", "jpeg", "mpeg2", "paldv", NULL };
static const fxd_y4m_chroma y4m_chroma_values[] = {
    FXD_Y4M_MONO, FXD_Y4M_420JPEG, FXD_Y4M_420MPEG2, FXD_Y4M_420PALDV
};

typedef struct render_args {
    const char *out_path, *y4m_path;
    unsigned long ss, frames;
    int gray, chroma, mount;    /* chroma: y4m_chroma_names; mount: tool_mount_names */
} render_args;

static int render_flag(void *ctx, int id, const char *v)
{
    render_args *r = ctx;
    switch (id) {
    case F_SS: return tool_parse_uint("--ss", v, 1, 16, &r->ss);
    case F_GRAY: r->gray = 1; return 0;
    case F_Y4M: r->y4m_path = v; return 0;
    case F_FRAMES: return tool_parse_uint("--frames", v, 0, 1000000, &r->frames);
    case F_CHROMA: return tool_parse_index("--chroma", v, y4m_chroma_names, &r->chroma);
    case F_MOUNT: return tool_parse_index("--mount", v, tool_mount_names, &r->mount);
    default: return -1;
    }
}

static int render_y4m(const char *path, const fxd_host_image *rgb, unsigned long frames,
                      fxd_y4m_chroma chroma)
{
    fxd_y4m_header hdr;
    fxd_y4m_writer w;
    fxd_atomic_file af;
    fxd_pixfmt fmt = fxd_y4m_pixfmt(chroma);
    uint32_t W = rgb->width, H = rgb->height;
    size_t rgbn = (size_t)W * H * 3u, fbytes = fxd_image_packed_size(fmt, W, H);
    uint8_t *work = malloc(rgbn), *frame = malloc(fbytes ? fbytes : 1);
    unsigned long k;
    int st, e;

    if (work == NULL || frame == NULL || fbytes == 0) {
        free(work);
        free(frame);
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
    }
    memset(&hdr, 0, sizeof hdr);
    hdr.width = W;
    hdr.height = H;
    hdr.fps_num = 25; /* 25 fps, square pixels, progressive */
    hdr.fps_den = hdr.aspect_num = hdr.aspect_den = 1;
    hdr.interlace = 'p';
    hdr.chroma = chroma;

    st = fxd_atomic_open(&af, path);
    if (st != FXD_OK) {
        e = errno;
        free(work);
        free(frame);
        return tool_write_error(path, st, e);
    }
    st = fxd_y4m_writer_open(&w, af.fp, &hdr);
    for (k = 0; st == FXD_OK && k < frames; k++) {
        memcpy(work, rgb->data, rgbn);
        pix_stamp_rgb24(work, W, H, (unsigned)k);
        if (fmt == FXD_PIX_GRAY8)
            pix_rgb24_to_y(work, W, H, frame);
        else
            pix_rgb24_to_i420(work, W, H, fxd_y4m_siting(chroma), frame);
        st = fxd_y4m_write_frame(&w, frame);
    }
    e = errno;
    free(work);
    free(frame);
    if (st != FXD_OK) {
        fxd_atomic_abort(&af);
        return tool_write_error(path, st, e);
    }
    st = fxd_atomic_commit(&af);
    if (st != FXD_OK)
        return tool_write_error(path, st, errno);
    return TOOL_EXIT_OK;
}

int map_render(int argc, char **argv, int first)
{
    render_args r = { NULL, NULL, 3, 25, 0, 1, 0 };
    tool_lens_args la;
    tool_cmd cmd = { "fxd-map", "fxd-map render", render_flags, map_print_help, map_help_render,
                     &r.out_path, NULL, { { render_flag, &r }, { tool_lens_group, &la } } };
    int rc, st;
    fxd_lens lens;
    fxd_lens_provenance prov;
    fxd_host_image rgb, g;
    fxd_image view;

    tool_lens_args_init(&la);
    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;
    if ((rc = map_two_outputs(r.out_path, "IMAGE", r.y4m_path, "--y4m", "FILE")) != 0)
        return rc;
    if (r.out_path != NULL && tool_has_ext(r.out_path, ".png") && !fxd_png_available())
        return tool_usage("%s: this build has no PNG support; write .ppm or .pgm", r.out_path);
    if ((rc = tool_lens_build(&la, &lens, &prov)) != 0)
        return rc;

    st = fxd_host_image_alloc(&rgb, FXD_PIX_RGB24, lens.width, lens.height);
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "cannot allocate a %ux%u image: %s",
                         (unsigned)lens.width, (unsigned)lens.height, fxd_status_str(st));
    st = fxd_scene_render_rgb_mount(&lens,
                                    (fxd_mount)fxd_mount_from_name(tool_mount_names[r.mount]),
                                    (unsigned)r.ss, rgb.data, rgb.stride);
    if (st != FXD_OK) {
        fxd_host_image_free(&rgb);
        return tool_fail(TOOL_EXIT_INTERNAL, "rendering failed: %s (status %d)",
                         fxd_status_str(st), st);
    }

    rc = TOOL_EXIT_OK;
    if (r.out_path != NULL) {
        if (r.gray || tool_has_ext(r.out_path, ".pgm")) {
            st = fxd_host_image_alloc(&g, FXD_PIX_GRAY8, lens.width, lens.height);
            if (st != FXD_OK) {
                fxd_host_image_free(&rgb);
                return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
            }
            pix_rgb_to_gray8(rgb.data, rgb.stride, 3, g.data, g.stride, lens.width,
                             lens.height);
            view = fxd_host_image_view(&g);
            st = fxd_image_save(r.out_path, &view);
            fxd_host_image_free(&g);
        } else {
            view = fxd_host_image_view(&rgb);
            st = fxd_image_save(r.out_path, &view);
        }
        if (st != FXD_OK)
            rc = tool_write_error(r.out_path, st, errno);
    }
    if (rc == TOOL_EXIT_OK && r.y4m_path != NULL)
        rc = render_y4m(r.y4m_path, &rgb, r.frames, y4m_chroma_values[r.chroma]);
    fxd_host_image_free(&rgb);
    return rc;
}
