/*
 * fxd-apply - dewarp images and Y4M streams through a map.
 *
 *   fxd-apply -m view.fxdmap [-i IN | IN] [-o OUT]
 *
 * The input kind is taken from its first byte ('Y' of "YUV4MPEG2", 'P' of
 * P5/P6, 0x89 of the PNG signature), peeked with getc/ungetc so that stdin
 * works without seeking; --src-format yuyv|uyvy reads raw packed 4:2:2
 * frames instead (a camera's V4L2 dump, ffmpeg's rawvideo yuyv422/uyvy422). Images are read whole; streams frame by frame.
 * The remapping is fxd_remap over row bands (tools/common/bands.c: one
 * band per thread, --threads, the same bytes for any count); files are
 * src/io's. A thin tool.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fxdewarp/image.h"
#include "fxdewarp/io.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"

#include "common/bands.h"
#include "common/kernel.h"
#include "common/pixconv.h"
#include "common/tool.h"

/* Largest image file read whole. */
#if SIZE_MAX > 0xFFFFFFFFu
#define IMAGE_FILE_MAX ((size_t)1 << 34)
#else
#define IMAGE_FILE_MAX ((size_t)1 << 30)
#endif

#define PROGRESS_PERIOD 0.25 /* seconds between tty status updates */

static const char help_text[] =
    "Usage: fxd-apply -m MAP [-i IN | IN] [-o OUT] [--src-format yuyv|uyvy]\n"
    "                 [--fill V0,V1,V2[,V3]] [--threads N] [--kernel K] [--quiet]\n"
    "\n"
    "Dewarp an image or a Y4M video stream through a map made by fxd-map.\n"
    "\n"
    "  -m, --map MAP        the map file (required)\n"
    "  -i, --input IN       input file, '-' for stdin (default '-')\n"
    "  IN                   the same, as an argument (IN or '-'); one input only:\n"
    "                       -i IN or IN, not both, and not two arguments\n"
    "  -o, --output OUT     output file, '-' for stdout (default '-')\n"
    "  --src-format FMT     yuyv or uyvy: the input is raw packed 4:2:2 frames\n"
    "                       (4 * ceil(W/2) bytes a row, H rows, back to back, no\n"
    "                       header), remapped natively; the output is raw frames of\n"
    "                       the same format at the map's output size. The map needs\n"
    "                       a 4:2:2 chroma plane (fxd-map gen --chroma 422). With an\n"
    "                       odd output width each row's last, unpaired Y byte is the\n"
    "                       fill Y.\n"
    "  --fill V0,V1,V2[,V3] values (0..255) for output pixels with no source:\n"
    "                       R,G,B[,A] for images (gray uses V0), Y,U,V for Y4M\n"
    "                       and raw 4:2:2 (Cmono uses V0)\n"
    "                       (default black: images 0,0,0 with alpha 255, gray 0;\n"
    "                       Y4M, Cmono included, and raw 4:2:2 16,128,128)\n"
    "  --threads N          remap each image or frame as N row bands on N threads\n"
    "                       (1..256, default 1); the output is the same for any N\n"
    TOOL_KERNEL_HELP
    "  -q, --quiet          no status or summary on stderr (errors still print)\n"
    "  -h, --help           this help\n"
    "\n"
    "Input kind is detected from the content:\n"
    "  YUV4MPEG2            a Y4M stream, BT.601 video range (Cmono too: its Y\n"
    "                       black is 16): Cmono frames are remapped as gray,\n"
    "                       C420jpeg / C420mpeg2 / C420paldv (and bare C420 =\n"
    "                       jpeg) as I420. A 4:2:0 stream needs a map made with\n"
    "                       the same chroma siting (fxd-map --chroma jpeg|mpeg2|\n"
    "                       paldv). The output stream keeps the input's header\n"
    "                       tags (rate, aspect, interlace, X tags) with W and H\n"
    "                       set to the map's output size.\n"
    "  PNG, P5 (PGM), P6    an image: gray, RGB or RGBA (PNG needs a build with\n"
    "                       libpng). Its size must be the map's source size.\n"
    "Image output format follows OUT: .png keeps the pixel format, .pgm is gray\n"
    "(BT.601 luma), anything else (and '-') is PGM/PPM (RGBA loses alpha).\n"
    "Files are written atomically: a temporary beside OUT renamed into place,\n"
    "so a failed run leaves no partial file and an existing OUT untouched.\n"
    "\n"
    "For a stream, a status line (frames, fps) is updated on stderr when it is\n"
    "a terminal; at the end: 'fxd-apply: N frames in, N frames out, X.X fps'.\n"
    "\n"
    "Examples:\n"
    "  fxd-apply -m view.fxdmap -i fisheye.png -o view.png\n"
    "  fxd-apply -m view.fxdmap fisheye.png -o view.png\n"
    "  fxd-apply -m view.fxdmap -i clip.y4m -o view.y4m --threads 2\n"
    "  fxd-map gen --src 1280x960 --fov 180 --out 1280x720 --chroma 422 -o cam.fxdmap\n"
    "  fxd-apply -m cam.fxdmap --src-format yuyv -i cam.yuyv -o view.yuyv\n"
    "  ffmpeg -i in.mp4 -pix_fmt yuyv422 -f rawvideo - | fxd-apply -m cam.fxdmap \\\n"
    "    --src-format yuyv | ffmpeg -f rawvideo -pix_fmt yuyv422 -s 1280x720 -i - out.mp4\n"
    "  fxd-map --src 1920x1080 --fov 180 --out 1280x720 --chroma mpeg2 -o v.fxdmap\n"
    "  ffmpeg -i in.mp4 -pix_fmt yuv420p -f yuv4mpegpipe - \\\n"
    "    | fxd-apply -m v.fxdmap - -o - | ffmpeg -f yuv4mpegpipe -i - out.mp4\n"
    "\n";

enum { F_MAP = 1, F_INPUT, F_OUTPUT, F_FILL, F_THREADS, F_QUIET, F_HELP, F_SRC_FORMAT, F_KERNEL };

static const tool_flag flags[] = {
    { "map", 'm', 1, F_MAP }, { "input", 'i', 1, F_INPUT }, { "output", 'o', 1, F_OUTPUT },
    { "fill", 0, 1, F_FILL }, { "threads", 0, 1, F_THREADS }, { "quiet", 'q', 0, F_QUIET },
    { "help", 'h', 0, F_HELP }, { "src-format", 0, 1, F_SRC_FORMAT },
    { "kernel", 0, 1, F_KERNEL }, { NULL, 0, 0, 0 }
};

typedef struct apply_ctx {
    const char *map_path, *in_path, *out_path;
    fxd_map map;
    uint8_t fill_v[4];
    unsigned fill_n;        /* 0: library default */
    unsigned threads;       /* row bands per frame */
    fxd_pixfmt raw_fmt;     /* --src-format: FXD_PIX_YUYV / _UYVY, or NONE */
    bands_pool *pool;       /* started once, used for every frame */
    int quiet;
} apply_ctx;

static int is_stdio(const char *p)
{
    return strcmp(p, "-") == 0;
}

static const char *in_name(const apply_ctx *c)
{
    return is_stdio(c->in_path) ? "stdin" : c->in_path;
}

static const char *out_name(const apply_ctx *c)
{
    return is_stdio(c->out_path) ? "stdout" : c->out_path;
}

/* The --fill values over `f`, the default: fxd_fill_default() for an
 * image, pix_fill_video() for a stream (a Cmono stream's Y is video range:
 * 16, not the 0 of a gray image). */
static fxd_fill make_fill(const apply_ctx *c, fxd_fill f)
{
    unsigned i;
    for (i = 0; i < c->fill_n; i++)
        f.v[i] = c->fill_v[i];
    return f;
}

static int output_error(const apply_ctx *c, int st, int e)
{
    if (st == FXD_E_IO)
        return tool_fail(TOOL_EXIT_OUTPUT, "%s: cannot write: %s", out_name(c),
                         e == EPIPE ? "output closed (broken pipe)" : strerror(e));
    return tool_fail(tool_exit_for_output(st), "%s: cannot write: %s (status %d)",
                     out_name(c), fxd_status_str(st), st);
}

static int remap_error(int st)
{
    if (st == FXD_E_SIZE || st == FXD_E_FORMAT)
        return tool_fail(TOOL_EXIT_MISMATCH, "input does not match the map: %s (status %d)",
                         fxd_status_str(st), st);
    return tool_fail(TOOL_EXIT_INTERNAL, "remap failed: %s (status %d)",
                     fxd_status_str(st), st);
}

static int check_size(const apply_ctx *c, uint32_t w, uint32_t h)
{
    if (w != c->map.src_width || h != c->map.src_height)
        return tool_fail(TOOL_EXIT_MISMATCH, "input is %ux%u but the map expects %ux%u",
                         (unsigned)w, (unsigned)h, (unsigned)c->map.src_width,
                         (unsigned)c->map.src_height);
    return TOOL_EXIT_OK;
}

/* ---- Images ------------------------------------------------------------------ */

static const uint8_t png_sig[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n' };

static int apply_image(apply_ctx *c, FILE *fp)
{
    uint8_t *buf = NULL;
    size_t len = 0;
    fxd_host_image in, out, conv;
    fxd_image view;
    fxd_const_image src;
    fxd_fill fill;
    int st, rc, is_png;

    /* Whole input in memory. A named file is read by fxd_file_read; stdin,
     * already peeked through stdio, by reading the rest of the FILE. */
    if (fp == stdin) {
        st = tool_read_stream(fp, IMAGE_FILE_MAX, &buf, &len);
    } else {
        fclose(fp);
        st = fxd_file_read(c->in_path, IMAGE_FILE_MAX, &buf, &len);
    }
    if (st != FXD_OK) {
        if (st == FXD_E_IO)
            return tool_fail(TOOL_EXIT_INPUT, "%s: cannot read: %s", in_name(c), strerror(errno));
        return tool_fail(tool_exit_for_input(st), "%s: cannot read: %s (status %d)",
                         in_name(c), fxd_status_str(st), st);
    }

    is_png = len >= sizeof png_sig && memcmp(buf, png_sig, sizeof png_sig) == 0;
    st = is_png ? fxd_png_decode(buf, len, &in) : fxd_pnm_decode(buf, len, &in);
    free(buf);
    if (st != FXD_OK) {
        if (st == FXD_E_UNSUPPORTED && is_png && !fxd_png_available())
            return tool_fail(TOOL_EXIT_INPUT, "%s: PNG input needs a build with libpng",
                             in_name(c));
        return tool_fail(tool_exit_for_input(st), "%s: cannot decode %s image: %s (status %d)",
                         in_name(c), is_png ? "PNG" : "PGM/PPM", fxd_status_str(st), st);
    }
    if ((rc = check_size(c, in.width, in.height)) != TOOL_EXIT_OK) {
        fxd_host_image_free(&in);
        return rc;
    }

    st = fxd_host_image_alloc(&out, in.fmt, c->map.out_width, c->map.out_height);
    if (st != FXD_OK) {
        fxd_host_image_free(&in);
        return tool_fail(TOOL_EXIT_INTERNAL, "cannot allocate the output: %s",
                         fxd_status_str(st));
    }
    view = fxd_host_image_view(&in);
    src = fxd_image_const(&view);
    view = fxd_host_image_view(&out);
    fill = make_fill(c, fxd_fill_default(in.fmt));
    st = bands_remap(c->pool, &c->map, &src, &view, &fill);
    fxd_host_image_free(&in);
    if (st != FXD_OK) {
        fxd_host_image_free(&out);
        return remap_error(st);
    }

    /* Output format by extension: .png as is, .pgm gray, else PNM (RGBA
     * loses its alpha, since PNM has none). */
    memset(&conv, 0, sizeof conv);
    if (!tool_has_ext(c->out_path, ".png") &&
        (out.fmt == FXD_PIX_RGBA || (out.fmt != FXD_PIX_GRAY8 && tool_has_ext(c->out_path, ".pgm")))) {
        int to_gray = tool_has_ext(c->out_path, ".pgm");
        st = fxd_host_image_alloc(&conv, to_gray ? FXD_PIX_GRAY8 : FXD_PIX_RGB24,
                                  out.width, out.height);
        if (st != FXD_OK) {
            fxd_host_image_free(&out);
            return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
        }
        if (to_gray)
            pix_rgb_to_gray8(out.data, out.stride, out.fmt == FXD_PIX_RGBA ? 4u : 3u,
                             conv.data, conv.stride, out.width, out.height);
        else
            pix_rgba_to_rgb24(out.data, out.stride, conv.data, conv.stride,
                              out.width, out.height);
        view = fxd_host_image_view(&conv);
    }
    st = fxd_image_save(c->out_path, &view);
    rc = st == FXD_OK ? TOOL_EXIT_OK : output_error(c, st, errno);
    if (rc == TOOL_EXIT_OK && !c->quiet)
        fprintf(stderr, "fxd-apply: %s %ux%u %s -> %s %ux%u\n", in_name(c),
                (unsigned)c->map.src_width, (unsigned)c->map.src_height, fxd_pixfmt_name(out.fmt), out_name(c),
                (unsigned)view.width, (unsigned)view.height);
    fxd_host_image_free(&conv);
    fxd_host_image_free(&out);
    return rc;
}

/* ---- Streams ----------------------------------------------------------------- */

typedef struct progress {
    int tty, shown, quiet;
    double t0, last;
} progress;

static void progress_tick(progress *p, uint64_t frames)
{
    double now;
    if (p->quiet || !p->tty)
        return;
    now = tool_now();
    if (now - p->last < PROGRESS_PERIOD)
        return;
    p->last = now;
    fprintf(stderr, "\rfxd-apply: %llu frames, %.1f fps   ", (unsigned long long)frames,
            now > p->t0 ? (double)frames / (now - p->t0) : 0.0);
    p->shown = 1;
}

/* End a status line before any other message. */
static void progress_break(progress *p)
{
    if (p->shown) {
        fputc('\n', stderr);
        p->shown = 0;
    }
}

static void progress_summary(progress *p, uint64_t in, uint64_t out)
{
    double dt = tool_now() - p->t0;
    if (p->quiet)
        return;
    if (p->shown)
        fputc('\r', stderr);
    fprintf(stderr, "fxd-apply: %llu frames in, %llu frames out, %.1f fps%s\n",
            (unsigned long long)in, (unsigned long long)out,
            dt > 0 ? (double)out / dt : 0.0, p->shown ? "      " : "");
    p->shown = 0;
}

static void progress_start(progress *p, const apply_ctx *c)
{
    memset(p, 0, sizeof *p);
    p->quiet = c->quiet;
    p->tty = isatty(fileno(stderr));
    p->t0 = p->last = tool_now();
}

/* One frame of a stream through the map: ibuf (the map's source size) into
 * obuf (its output size), both packed `fmt`. 0, or after ending the status
 * line and saying why 4 (the frame does not match the map) or 6. */
static int remap_frame(const apply_ctx *c, progress *pg, fxd_pixfmt fmt, uint8_t *ibuf,
                       uint8_t *obuf, const fxd_fill *fill)
{
    fxd_image si, di;
    fxd_const_image cs;
    int st;
    if (fxd_image_wrap_packed(&si, fmt, c->map.src_width, c->map.src_height, ibuf) != FXD_OK ||
        fxd_image_wrap_packed(&di, fmt, c->map.out_width, c->map.out_height, obuf) != FXD_OK) {
        progress_break(pg);
        return tool_fail(TOOL_EXIT_INTERNAL, "internal error wrapping a frame");
    }
    cs = fxd_image_const(&si);
    st = bands_remap(c->pool, &c->map, &cs, &di, fill);
    if (st == FXD_OK)
        return TOOL_EXIT_OK;
    progress_break(pg);
    return remap_error(st);
}

/* The end of a stream: after a failure (rc) the output is removed, else
 * committed, and the summary printed. The exit code. */
static int finish_stream(const apply_ctx *c, fxd_atomic_file *af, progress *pg, int rc,
                         uint64_t in_frames, uint64_t out_frames)
{
    int st;
    if (rc != TOOL_EXIT_OK) {
        fxd_atomic_abort(af);
        return rc;
    }
    st = fxd_atomic_commit(af);
    if (st != FXD_OK) {
        progress_break(pg);
        return output_error(c, st, errno);
    }
    progress_summary(pg, in_frames, out_frames);
    return TOOL_EXIT_OK;
}

static int apply_y4m(apply_ctx *c, FILE *fp)
{
    fxd_y4m_reader r;
    fxd_y4m_writer w;
    fxd_y4m_header oh;
    fxd_atomic_file af;
    fxd_pixfmt fmt;
    fxd_fill fill;
    progress pg;
    uint8_t *ibuf = NULL, *obuf = NULL;
    uint64_t out_frames = 0;
    int st, rc = TOOL_EXIT_OK, e;

    st = fxd_y4m_reader_open(&r, fp);
    if (st != FXD_OK) {
        if (st == FXD_E_IO)
            return tool_fail(TOOL_EXIT_INPUT, "%s: cannot read: %s", in_name(c), strerror(errno));
        if (st == FXD_E_UNSUPPORTED)
            return tool_fail(TOOL_EXIT_INPUT, "%s: Y4M stream not supported: only Cmono and "
                             "8-bit C420 (jpeg, mpeg2, paldv) are (status %d)", in_name(c), st);
        return tool_fail(tool_exit_for_input(st), "%s: bad Y4M stream header: %s (status %d)",
                         in_name(c), fxd_status_str(st), st);
    }
    if ((rc = check_size(c, r.hdr.width, r.hdr.height)) != TOOL_EXIT_OK)
        return rc;
    fmt = fxd_y4m_pixfmt(r.hdr.chroma);
    if (fmt == FXD_PIX_I420) {
        fxd_chroma_siting need = fxd_y4m_siting(r.hdr.chroma);
        const char *need_name = tool_siting_name(need);
        if (c->map.chroma.type == 0)
            return tool_fail(TOOL_EXIT_MISMATCH, "stream is C%s but the map has no chroma "
                             "plane; regenerate with fxd-map --chroma %s",
                             fxd_y4m_chroma_tag(r.hdr.chroma), need_name);
        if (c->map.chroma_siting != need)
            return tool_fail(TOOL_EXIT_MISMATCH, "stream is C%s but the map's chroma siting "
                             "is %s; regenerate with fxd-map --chroma %s",
                             fxd_y4m_chroma_tag(r.hdr.chroma),
                             tool_siting_name(c->map.chroma_siting), need_name);
    }

    oh = r.hdr;
    oh.width = c->map.out_width;
    oh.height = c->map.out_height;
    fill = make_fill(c, pix_fill_video());

    st = fxd_atomic_open(&af, c->out_path);
    if (st != FXD_OK)
        return output_error(c, st, errno);
    st = fxd_y4m_writer_open(&w, af.fp, &oh);
    if (st != FXD_OK) {
        e = errno;
        fxd_atomic_abort(&af);
        return output_error(c, st, e);
    }
    ibuf = malloc(r.frame_bytes);
    obuf = malloc(w.frame_bytes);
    if (ibuf == NULL || obuf == NULL) {
        fxd_atomic_abort(&af);
        free(ibuf);
        free(obuf);
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
    }

    progress_start(&pg, c);

    for (;;) {
        st = fxd_y4m_read_frame(&r, ibuf);
        if (st == FXD_E_EOF)
            break;
        if (st != FXD_OK) {
            e = errno;
            progress_break(&pg);
            if (st == FXD_E_TRUNCATED) {
                if (af.tmp_path == NULL)
                    rc = tool_fail(TOOL_EXIT_INPUT, "%s: stream truncated inside frame %llu: "
                                   "%llu whole frames written to %s", in_name(c),
                                   (unsigned long long)r.frames + 1,
                                   (unsigned long long)out_frames, out_name(c));
                else
                    rc = tool_fail(TOOL_EXIT_INPUT, "%s: stream truncated inside frame %llu: "
                                   "%llu whole frames were written, then discarded: %s is "
                                   "left as it was", in_name(c),
                                   (unsigned long long)r.frames + 1,
                                   (unsigned long long)out_frames, c->out_path);
            } else if (st == FXD_E_IO) {
                rc = tool_fail(TOOL_EXIT_INPUT, "%s: read error in frame %llu: %s (%llu whole "
                               "frames written)", in_name(c), (unsigned long long)r.frames + 1,
                               strerror(e), (unsigned long long)out_frames);
            } else {
                rc = tool_fail(tool_exit_for_input(st), "%s: bad FRAME header at frame %llu: "
                               "%s (status %d; %llu whole frames written)", in_name(c),
                               (unsigned long long)r.frames + 1, fxd_status_str(st), st,
                               (unsigned long long)out_frames);
            }
            break;
        }
        if ((rc = remap_frame(c, &pg, fmt, ibuf, obuf, &fill)) != TOOL_EXIT_OK)
            break;
        st = fxd_y4m_write_frame(&w, obuf);
        if (st != FXD_OK) {
            e = errno;
            progress_break(&pg);
            rc = output_error(c, st, e);
            break;
        }
        out_frames++;
        progress_tick(&pg, out_frames);
    }
    free(ibuf);
    free(obuf);
    return finish_stream(c, &af, &pg, rc, r.frames, out_frames);
}

/* ---- Raw packed 4:2:2 frames ---------------------------------------------------- */

static const char *const raw_names[] = { "yuyv", "uyvy", NULL };
static const fxd_pixfmt raw_values[] = { FXD_PIX_YUYV, FXD_PIX_UYVY };

static int apply_raw(apply_ctx *c, FILE *fp)
{
    const fxd_pixfmt fmt = c->raw_fmt;
    const size_t ib = fxd_image_packed_size(fmt, c->map.src_width, c->map.src_height);
    const size_t ob = fxd_image_packed_size(fmt, c->map.out_width, c->map.out_height);
    fxd_atomic_file af;
    fxd_fill fill;
    progress pg;
    uint8_t *ibuf, *obuf;
    uint64_t in_frames = 0, out_frames = 0;
    int st, rc = TOOL_EXIT_OK, e;

    if (c->map.chroma.type == 0u || !FXD_SITING_IS_422(c->map.chroma_siting))
        return tool_fail(TOOL_EXIT_MISMATCH, "%s input needs a map with a 4:2:2 chroma plane "
                         "but this one has %s; regenerate with fxd-map gen --chroma 422",
                         fxd_pixfmt_name(fmt), c->map.chroma.type == 0u ? "no chroma plane"
                         : "a 4:2:0 one");
    if (ib == 0u || ob == 0u)
        return tool_fail(TOOL_EXIT_INTERNAL, "frame size overflows");
    fill = make_fill(c, pix_fill_video());
    ibuf = malloc(ib);
    obuf = malloc(ob);
    if (ibuf == NULL || obuf == NULL) {
        free(ibuf);
        free(obuf);
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
    }
    memset(obuf, fill.v[0], ob); /* the core leaves an odd width's unpaired Y as it was */
    st = fxd_atomic_open(&af, c->out_path);
    if (st != FXD_OK) {
        e = errno;
        free(ibuf);
        free(obuf);
        return output_error(c, st, e);
    }
    progress_start(&pg, c);

    for (;;) {
        size_t got = fread(ibuf, 1, ib, fp);
        if (got == 0u && !ferror(fp))
            break;
        if (got != ib) {
            e = errno;
            progress_break(&pg);
            if (ferror(fp))
                rc = tool_fail(TOOL_EXIT_INPUT, "%s: read error in frame %llu: %s (%llu whole "
                               "frames written)", in_name(c), (unsigned long long)in_frames + 1,
                               strerror(e), (unsigned long long)out_frames);
            else
                rc = tool_fail(TOOL_EXIT_INPUT, "%s: input ends inside frame %llu (%lu of %lu "
                               "bytes): not whole %ux%u %s frames; %s", in_name(c),
                               (unsigned long long)in_frames + 1, (unsigned long)got,
                               (unsigned long)ib, (unsigned)c->map.src_width,
                               (unsigned)c->map.src_height, fxd_pixfmt_name(fmt),
                               af.tmp_path == NULL ? "the whole frames before it were written"
                                                   : "nothing written");
            break;
        }
        in_frames++;
        if ((rc = remap_frame(c, &pg, fmt, ibuf, obuf, &fill)) != TOOL_EXIT_OK)
            break;
        if (fwrite(obuf, 1, ob, af.fp) != ob) {
            e = errno;
            progress_break(&pg);
            rc = output_error(c, FXD_E_IO, e);
            break;
        }
        out_frames++;
        progress_tick(&pg, out_frames);
    }
    free(ibuf);
    free(obuf);
    return finish_stream(c, &af, &pg, rc, in_frames, out_frames);
}

/* ---- main ---------------------------------------------------------------------- */

int main(int argc, char **argv)
{
    apply_ctx c;
    tool_args a;
    const char *v, *in_flag = NULL, *in_arg = NULL, *kernel = NULL;
    uint8_t *mapbuf = NULL;
    size_t maplen;
    FILE *fp;
    int id, rc, ch;

    tool_set_name("fxd-apply", "fxd-apply");
    memset(&c, 0, sizeof c);
    c.out_path = "-";
    c.threads = 1;
    tool_args_init(&a, argc, argv, 1);
    while ((id = tool_args_next(&a, flags, &v)) != TOOL_ARG_END) {
        switch (id) {
        case TOOL_ARG_BAD: return TOOL_EXIT_USAGE;
        case TOOL_ARG_POSITIONAL:
            if (in_arg != NULL)
                return tool_usage("one input only, but '%s' and '%s' are both input arguments",
                                  in_arg, v);
            in_arg = v;
            break;
        case F_HELP:
            fputs(help_text, stdout);
            fputs(tool_exit_codes_help, stdout);
            return TOOL_EXIT_OK;
        case F_MAP: c.map_path = v; break;
        case F_INPUT: in_flag = v; break;
        case F_OUTPUT: c.out_path = v; break;
        case F_QUIET: c.quiet = 1; break;
        case F_KERNEL: kernel = v; break;
        case F_SRC_FORMAT: {
            int k = tool_parse_choice("--src-format", v, raw_names);
            if (k < 0)
                return TOOL_EXIT_USAGE;
            c.raw_fmt = raw_values[k];
            break;
        }
        case F_FILL:
            if ((rc = tool_parse_fill("--fill", v, c.fill_v, &c.fill_n)) != 0)
                return rc;
            break;
        case F_THREADS: {
            unsigned long n;
            if ((rc = tool_parse_uint("--threads", v, 1, BANDS_MAX_THREADS, &n)) != 0)
                return rc;
            c.threads = (unsigned)n;
            break;
        }
        default: return tool_usage("unexpected option");
        }
    }
    if (in_flag != NULL && in_arg != NULL)
        return tool_usage("one input only, but it is given twice: -i '%s' and the argument "
                          "'%s' (give -i IN or IN)", in_flag, in_arg);
    c.in_path = in_arg != NULL ? in_arg : in_flag != NULL ? in_flag : "-";
    if (c.map_path == NULL)
        return tool_usage("-m MAP is required");
    if ((rc = tool_kernel_select(kernel)) != TOOL_EXIT_OK)
        return rc;
    if (c.out_path[0] == '\0' || c.in_path[0] == '\0')
        return tool_usage("empty file name");
    if (tool_has_ext(c.out_path, ".png") && !fxd_png_available())
        return tool_usage("%s: this build has no PNG support", c.out_path);

    /* A closed pipe downstream is reported (exit 5), not a silent death. */
    signal(SIGPIPE, SIG_IGN);

    rc = tool_load_map(c.map_path, &c.map, &mapbuf, &maplen);
    if (rc != TOOL_EXIT_OK)
        return rc;
    if (bands_create(&c.pool, c.threads) != FXD_OK) {
        free(mapbuf);
        return tool_fail(TOOL_EXIT_INTERNAL, "cannot start %u threads", c.threads);
    }

    if (is_stdio(c.in_path)) {
        fp = stdin;
    } else {
        fp = fopen(c.in_path, "rb");
        if (fp == NULL) {
            rc = tool_fail(TOOL_EXIT_INPUT, "%s: cannot open: %s", c.in_path, strerror(errno));
            bands_destroy(c.pool);
            free(mapbuf);
            return rc;
        }
    }

    /* Peek one byte: C guarantees one ungetc, enough to tell the kinds. */
    ch = getc(fp);
    if (ch == EOF) {
        rc = ferror(fp) ? tool_fail(TOOL_EXIT_INPUT, "%s: cannot read: %s", in_name(&c),
                                    strerror(errno))
                        : tool_fail(TOOL_EXIT_INPUT, "%s: input is empty", in_name(&c));
        if (fp != stdin)
            fclose(fp);
    } else {
        ungetc(ch, fp);
        if (c.raw_fmt != FXD_PIX_NONE) {
            rc = apply_raw(&c, fp);
            if (fp != stdin)
                fclose(fp);
        } else if (ch == 'Y') {
            rc = apply_y4m(&c, fp);
            if (fp != stdin)
                fclose(fp);
        } else if (ch == 'P' || ch == 0x89) {
            rc = apply_image(&c, fp);  /* consumes fp */
        } else {
            rc = tool_fail(TOOL_EXIT_INPUT, "%s: not a Y4M stream or a PNG, PGM or PPM image "
                           "(first byte 0x%02x)", in_name(&c), (unsigned)ch);
            if (fp != stdin)
                fclose(fp);
        }
    }
    bands_destroy(c.pool);
    free(mapbuf);
    return rc;
}
