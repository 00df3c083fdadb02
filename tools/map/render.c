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

static const char help_render[] =
    "Usage: fxd-map render [-o IMAGE] [--y4m FILE --frames N --chroma C]\n"
    "                      --src WxH [lens flags] | --lens FILE [--mount M]\n"
    "\n"
    "Render the built-in test scene (a checkerboard room with coloured walls\n"
    "and a numbered floor) through a lens: synthetic fisheye input for\n"
    "fxd-apply. At least one of -o and --y4m is needed.\n"
    "\n"
    "  -o, --output IMAGE   image to write: .png (if built with libpng), .ppm,\n"
    "                       .pgm (gray), '-' for PNM on stdout\n"
    "  --mount M            where the camera is in the room: wall (default: looking\n"
    "                       at the red wall), ceiling (looking down at the floor, the\n"
    "                       red wall at the top of the image) or floor (looking up)\n"
    "                       (e.g. --mount ceiling)\n"
    "  --ss N               supersampling, N x N rays per pixel (1..16, default 3)\n"
    "  --gray               write gray (BT.601 luma Y = (77R+150G+29B+128)>>8)\n"
    "  --y4m FILE           also (or only) write a Y4M stream ('-' for stdout)\n"
    "  --frames N           frames in the stream (default 25); the frames are the\n"
    "                       same picture, each stamped with its number: a 16-bit\n"
    "                       code, most significant bit first, as 4x4 white (1) or\n"
    "                       black (0) blocks along the top-left edge\n"
    "  --chroma C           stream chroma: jpeg (C420jpeg, default), mpeg2\n"
    "                       (C420mpeg2), paldv (C420paldv) or mono (Cmono)\n"
    "\n"
    "%s"
    "  -h, --help           this help\n"
    "\n"
    "Y4M frames are BT.601 video range, 25 fps, progressive, square pixels:\n"
    "  Y = ((66R+129G+25B+128)>>8)+16, U = ((-38R-74G+112B+128)>>8)+128,\n"
    "  V = ((112R-94G-18B+128)>>8)+128, chroma filtered at the tag's sample sites\n"
    "  (jpeg: 2x2 mean; mpeg2: 1-2-1 across columns, mean of two rows; paldv:\n"
    "  1-2-1 both ways), edges replicated.\n"
    "\n"
    "Examples:\n"
    "  fxd-map render -o fisheye.ppm --src 1920x1920 --fov 180\n"
    "  fxd-map render -o ceiling.png --src 640x640 --fov 200 --mount ceiling\n"
    "  fxd-map render -o cam.pgm --lens cam.fxdlens --ss 2 --gray\n"
    "  fxd-map render --y4m clip.y4m --frames 50 --chroma mpeg2 --src 1280x960\n"
    "  fxd-map render -o kb.ppm --src 1920x1080 --fx 612.4 --fy 611.9 --skew 0.0021 \\\n"
    "          --center 961.2,538.7 --dist kannala-brandt:0.0254,-0.0067,0.0011,-0.00012 \\\n"
    "          --fov fit --proj equidistant\n"
    "  fxd-map render -o wide.ppm --src 1920x1080 --proj equisolid --fov 190 --radius 1000\n"
    "  fxd-map render -o tele.ppm --src 640x480 --proj rectilinear --focal 500 --fov 90\n"
    "  fxd-map render -o like-cam.ppm --center auto --frame frame.png --fov 190\n"
    "\n";

enum { F_OUTPUT = 1, F_HELP, F_MOUNT, F_SS, F_GRAY, F_Y4M, F_FRAMES, F_CHROMA };

static const tool_flag render_flags[] = {
    { "output", 'o', 1, F_OUTPUT }, { "help", 'h', 0, F_HELP },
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
    case F_OUTPUT: r->out_path = v; return 0;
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
    hdr.fps_num = 25;
    hdr.fps_den = 1;
    hdr.aspect_num = 1;
    hdr.aspect_den = 1;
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
    tool_cmd cmd = { "fxd-map", "fxd-map render", render_flags, F_HELP, map_print_help,
                     help_render, { { render_flag, &r }, { tool_lens_group, &la } } };
    int rc, st;
    fxd_lens lens;
    fxd_lens_provenance prov;
    fxd_host_image rgb, g;
    fxd_image view;

    tool_lens_args_init(&la);
    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;
    if (r.out_path == NULL && r.y4m_path == NULL)
        return tool_usage("nothing to write: give -o IMAGE and/or --y4m FILE");
    if (r.out_path != NULL && r.y4m_path != NULL && strcmp(r.out_path, "-") == 0 &&
        strcmp(r.y4m_path, "-") == 0)
        return tool_usage("-o and --y4m cannot both write to stdout");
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
