/*
 * fxd-cam - dewarp a live V4L2 camera through a map, or through a live
 * pan/tilt/zoom view.
 *
 *   fxd-cam -m view.fxdmap [-d /dev/video0] [-o OUT.y4m|-|OUT.pgm|/dev/video10]
 *   fxd-cam --lens cam.fxdlens --out 1280x720 [--pan D ...] [--ptz -|FIFO] ...
 *
 * Capture is src/io/v4l2.c (libv4l2: the device's own NV12 or GREY when it
 * has them, else libv4l2 converts to YU12); every dequeued frame is
 * remapped over row bands (tools/common/bands.c) and written as Y4M, as
 * PGM/PPM snapshots, or into the buffers of a V4L2 output device (a
 * v4l2loopback node: a corrected virtual camera). The loop never blocks in
 * the driver: the devices are non-blocking, poll() is only a hint, and the
 * tool's own deadline (--timeout) decides that a device has stalled.
 *
 * With a lens instead of a map file, the map is a mesh built here
 * (fxd_mapgen_mesh_lens) for a perspective view; pan/tilt/zoom command
 * lines (tools/common/ptz.c) read from stdin or a FIFO between frames
 * change the view. A worker thread rebuilds the mesh, and the new map is
 * swapped in only at a frame boundary: every frame is remapped, all its
 * bands, through one map. A thin tool: the library owns capture, maps and
 * remapping.
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#include "fxdewarp/image.h"
#include "fxdewarp/io.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"
#include "fxdewarp/v4l2.h"

#include "common/bands.h"
#include "common/kernel.h"
#include "common/lensargs.h"
#include "common/pixconv.h"
#include "common/ptz.h"
#include "common/tool.h"

#define PROGRESS_PERIOD 0.5 /* seconds between status lines */
#define PI 3.14159265358979323846
#define RAD (PI / 180.0)
#define V4L2_MAJOR 81u      /* the character-device major of video4linux nodes */

static const char help_text[] =
    "Usage: fxd-cam -m MAP [-d DEV] [-o OUT] [options]\n"
    "       fxd-cam --lens FILE --out WxH [view flags] [--ptz -|FIFO] [-d DEV] [-o OUT] [options]\n"
    "\n"
    "Dewarp a live V4L2 capture device through a map made by fxd-map, or\n"
    "through a perspective view of a lens, steered live by pan/tilt/zoom\n"
    "commands.\n"
    "\n"
    "  -m, --map MAP        the map file; its source size must be the camera's\n"
    "                       frame size (or give a lens and a view, below)\n"
    "  -d, --device DEV     capture device (default /dev/video0), opened through\n"
    "                       libv4l2, non-blocking\n"
    "  -o, --output OUT     '-' (default): Y4M to stdout.\n"
    "                       A V4L2 output device (a character device of the video4linux\n"
    "                       major 81, such as a v4l2loopback node /dev/video10, or any\n"
    "                       path as v4l2:PATH): every frame is queued to it, in the\n"
    "                       capture's format (NV12, YU12, GREY, YUYV or UYVY), with\n"
    "                       the capture's sequence number and timestamp.\n"
    "                       FILE.pgm, FILE.ppm or FILE.png: a snapshot of the last\n"
    "                       frame (PGM: luma; PPM, PNG: colour), written atomically.\n"
    "                       A name with one %d or %0Nd (snap%04d.ppm): a snapshot\n"
    "                       series, one file per --snapshot-every N frames, each\n"
    "                       written atomically, named by the frame number (0, N, 2N...).\n"
    "                       Any other FILE: a Y4M stream, written atomically (renamed\n"
    "                       into place at the end, whole frames only); for a 4:2:2\n"
    "                       map raw YUYV or UYVY frames (Y4M has no packed 4:2:2)\n"
    "  --snapshot-every N   with a %d name: write every Nth frame (default 1)\n"
    "  --frames N           stop after N frames written (default 0: until SIGINT/SIGTERM)\n"
    "  --buffers N          mmap buffers to request, capture and output (2..32, default 4)\n"
    "  --threads N          remap each frame as N row bands on N threads (1..256)\n"
    TOOL_KERNEL_HELP
    "  --timeout MS         no frame for MS milliseconds: the device has stalled,\n"
    "                       exit 8; an output device that keeps every buffer for MS\n"
    "                       milliseconds: exit 5 (default 2000; 0 waits forever)\n"
    "  --format F           auto (default), nv12, grey, yu12, yuyv or uyvy: the format\n"
    "                       to ask for. auto takes the device's NV12 (maps with 4:2:0\n"
    "                       chroma) or GREY (maps without) if it has them, else YU12\n"
    "                       converted by libv4l2 (a map without chroma then uses its\n"
    "                       Y plane); for a map with 4:2:2 chroma (fxd-map --chroma\n"
    "                       422) the device's own YUYV, else UYVY, remapped natively\n"
    "  --fill V0,V1,V2      Y,U,V (0..255) for output pixels with no source\n"
    "                       (default 16,128,128, video-range black; gray: Y 16)\n"
    "  --drop-late          when a newer frame is already waiting, skip the older\n"
    "                       one (counted as a tool drop) to keep latency low\n"
    "  --status             print the status line even when stderr is no terminal\n"
    "  -q, --quiet          no status or summary on stderr (errors still print)\n"
    "  -h, --help           this help\n"
    "\n"
    "Live view (instead of -m; the same lens flags as fxd-map, and its\n"
    "perspective view flags):\n"
    "  --out WxH            the view's size in pixels (required)\n"
    "  --mount M            wall (default), ceiling or floor\n"
    "  --pan DEG, --tilt DEG, --roll DEG   the view's start orientation (default 0)\n"
    "  --hfov DEG           its start horizontal field of view (default 90)\n"
    "  --view-focal F       or its focal length in pixels\n"
    "  --chroma S           none, jpeg, mpeg2 (default: most NV12 sensors), paldv or\n"
    "                       422 (YUYV/UYVY cameras): the map's chroma (none: gray)\n"
    "  --mesh-tolerance PX  the mesh's largest deviation from the model (default 0.1)\n"
    "  --ptz SRC            read pan/tilt/zoom commands from SRC: '-' (stdin) or a\n"
    "                       FIFO (mkfifo), one per line:\n"
    "                         pan D | tilt D | roll D    turn by D degrees\n"
    "                         zoom Z                     zoom in by the factor Z\n"
    "                         hfov D                     set the field of view\n"
    "                         set pan=D tilt=D roll=D hfov=D   set any of them\n"
    "                         reset                      the start view again\n"
    "                       A worker thread rebuilds the mesh; the new map takes over\n"
    "                       at a frame boundary (a frame never mixes two maps) and\n"
    "                       stderr says from which frame on. A bad command is\n"
    "                       reported on stderr and ignored; the stream goes on.\n"
    "\n"
    "Y4M output is Cmono for a map without chroma, else C420jpeg, C420mpeg2 or\n"
    "C420paldv after the map's chroma siting (make the map with the camera's\n"
    "siting: fxd-map --chroma mpeg2 for most NV12 sensors). The status line and\n"
    "the summary give frames, fps, driver drops (gaps in the driver's sequence\n"
    "numbers: frames the device lost), tool drops (--drop-late), processing time\n"
    "per frame (dequeue to written), latency (capture timestamp to written) and,\n"
    "for a live view, the last mesh rebuild time:\n"
    "frames captured = written + tool drops; sequence span = captured + driver drops.\n"
    "SIGINT or SIGTERM ends the stream after the frame in hand is written whole;\n"
    "the exit status is then 0. On exit 7 or 8 the whole frames written so far\n"
    "are kept (a Y4M file is committed; the message says how many).\n"
    "\n"
    "Examples:\n"
    "  fxd-map --src 1280x960 --fov 180 --out 1280x720 --chroma mpeg2 -o v.fxdmap\n"
    "  fxd-cam -m v.fxdmap -d /dev/video0 -o clip.y4m --frames 300 --threads 2\n"
    "  fxd-cam -m v.fxdmap | ffplay -f yuv4mpegpipe -i -\n"
    "  fxd-cam -m v.fxdmap -o /dev/video10          # modprobe v4l2loopback video_nr=10\n"
    "  fxd-cam -m v.fxdmap -o snap%04d.ppm --snapshot-every 30 --frames 300\n"
    "  mkfifo ptz; fxd-cam --lens cam.fxdlens --out 1280x720 --ptz ptz -o /dev/video10 &\n"
    "  echo 'pan 15' > ptz; echo 'zoom 2' > ptz\n"
    "\n";

enum { F_MAP = 1, F_DEVICE, F_OUTPUT, F_FRAMES, F_BUFFERS, F_THREADS, F_TIMEOUT, F_FORMAT,
       F_FILL, F_DROP_LATE, F_STATUS, F_QUIET, F_HELP, F_SNAP_EVERY, F_OUT, F_MOUNT, F_PAN,
       F_TILT, F_ROLL, F_HFOV, F_VIEW_FOCAL, F_CHROMA, F_MESH_TOL, F_PTZ, F_KERNEL };

static const tool_flag flags[] = {
    { "map", 'm', 1, F_MAP }, { "device", 'd', 1, F_DEVICE }, { "output", 'o', 1, F_OUTPUT },
    { "kernel", 0, 1, F_KERNEL },
    { "frames", 0, 1, F_FRAMES }, { "buffers", 0, 1, F_BUFFERS }, { "threads", 0, 1, F_THREADS },
    { "timeout", 0, 1, F_TIMEOUT }, { "format", 0, 1, F_FORMAT }, { "fill", 0, 1, F_FILL },
    { "drop-late", 0, 0, F_DROP_LATE }, { "status", 0, 0, F_STATUS }, { "quiet", 'q', 0, F_QUIET },
    { "help", 'h', 0, F_HELP }, { "snapshot-every", 0, 1, F_SNAP_EVERY },
    { "out", 0, 1, F_OUT }, { "mount", 0, 1, F_MOUNT }, { "pan", 0, 1, F_PAN },
    { "tilt", 0, 1, F_TILT }, { "roll", 0, 1, F_ROLL }, { "hfov", 0, 1, F_HFOV },
    { "view-focal", 0, 1, F_VIEW_FOCAL }, { "chroma", 0, 1, F_CHROMA },
    { "mesh-tolerance", 0, 1, F_MESH_TOL }, { "ptz", 0, 1, F_PTZ },
    TOOL_LENS_FLAGS,
    { NULL, 0, 0, 0 }
};

static const char *const format_names[] = { "auto", "nv12", "grey", "yu12", "yuyv", "uyvy",
                                             NULL };
static const uint32_t format_fourcc[] = {
    0, 0x3231564Eu /* NV12 */, 0x59455247u /* GREY */, 0x32315559u /* YU12 */,
    0x56595559u /* YUYV */, 0x59565955u /* UYVY */
};
static const char *const mount_names[] = { "wall", "ceiling", "floor", NULL };
static const char *const siting_names[] = { "none", "jpeg", "mpeg2", "paldv", "422", NULL };
static const fxd_chroma_siting siting_values[] = {
    FXD_SITING_NONE, FXD_SITING_CENTER, FXD_SITING_LEFT, FXD_SITING_TOPLEFT, FXD_SITING_422
};

static volatile sig_atomic_t g_stop;

static void on_signal(int sig)
{
    g_stop = sig;
}

typedef struct stats {
    uint64_t captured, written, tool_drops, driver_drops;
    uint32_t first_seq, last_seq;
    int have_seq;
    double proc_sum, proc_max, lat_sum, lat_max;
    uint64_t lat_n;
    double t0, last_status;
    int shown;
} stats;

/* ---- Live view: the mesh, its worker thread, the command lines ------------- */

typedef struct live {
    /* Fixed after setup (the worker reads them) */
    fxd_lens lens;
    uint32_t w, h;
    fxd_mount mount;
    fxd_mesh_opts mopts;
    ptz_view home;
    /* The map in use (main thread only) */
    fxd_map map;
    uint8_t *buf;
    ptz_view built;          /* the view of `map` */
    ptz_view target;         /* what the commands asked for */
    /* Worker: one request, one result at a time, under mu */
    pthread_t th;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int sync_init, started, quit, busy, have_req, have_res, quiet;
    ptz_view req;
    int res_st;
    ptz_view res_view;
    uint8_t *res_buf;
    fxd_map res_map;
    double res_ms, res_cpu_ms;
    /* Figures */
    unsigned long rebuilds;
    double last_ms, max_ms, sum_ms;
    /* Commands */
    int cmd_fd, cmd_close, cmd_eof;
    char line[PTZ_LINE_MAX + 2];
    size_t line_n;
    int line_long;
    unsigned long line_no, bad_cmds;
} live;

/* CPU time of the calling thread, seconds (0 where the clock is missing). */
static double thread_cpu_now(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0)
        return 0.0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Build the mesh map of view v. Returns an fxd status; *ms the time taken,
 * *cpu_ms the CPU time of it (less than *ms when the cores are busy). */
static int live_build(const live *L, const ptz_view *v, uint8_t **buf, fxd_map *map, double *ms,
                      double *cpu_ms)
{
    fxd_view view;
    size_t len = 0;
    double t0 = tool_now(), c0 = thread_cpu_now();
    int st;
    *buf = NULL;
    st = fxd_view_init_perspective_hfov(&view, L->w, L->h, v->hfov * RAD);
    if (st == FXD_OK)
        st = fxd_view_orient(&view, L->mount, v->pan * RAD, v->tilt * RAD, v->roll * RAD);
    if (st == FXD_OK)
        st = fxd_mapgen_mesh_lens(&L->lens, &view, &L->mopts, buf, &len, NULL);
    if (st == FXD_OK)
        st = fxd_map_open(map, *buf, len);
    if (st != FXD_OK) {
        free(*buf);
        *buf = NULL;
    }
    *ms = (tool_now() - t0) * 1e3;
    *cpu_ms = (thread_cpu_now() - c0) * 1e3;
    return st;
}

static void *live_worker(void *arg)
{
    live *L = arg;
    pthread_mutex_lock(&L->mu);
    for (;;) {
        ptz_view v;
        uint8_t *buf;
        fxd_map map;
        double ms, cpu_ms;
        int st;
        while (!L->quit && !L->have_req)
            pthread_cond_wait(&L->cv, &L->mu);
        if (L->quit)
            break;
        v = L->req;
        L->have_req = 0;
        pthread_mutex_unlock(&L->mu);
        st = live_build(L, &v, &buf, &map, &ms, &cpu_ms);
        pthread_mutex_lock(&L->mu);
        L->res_cpu_ms = cpu_ms;
        L->res_st = st;
        L->res_view = v;
        L->res_buf = buf;
        L->res_map = map;
        L->res_ms = ms;
        L->have_res = 1;
        L->busy = 0;
    }
    pthread_mutex_unlock(&L->mu);
    return NULL;
}

static void live_report_view(const char *what, const ptz_view *v, uint64_t frame, double ms,
                             double cpu_ms)
{
    tool_msg("%s pan %g tilt %g roll %g hfov %g from frame %llu (mesh rebuilt in %.1f ms, "
             "%.1f ms CPU)", what, v->pan, v->tilt, v->roll, v->hfov, (unsigned long long)frame,
             ms, cpu_ms);
}

/* At a frame boundary: take a finished map, and hand the worker the view
 * the commands ask for when it differs from the one in use. `frame` is
 * the number of the frame about to be remapped. */
static void live_boundary(live *L, uint64_t frame)
{
    pthread_mutex_lock(&L->mu);
    if (L->have_res) {
        L->have_res = 0;
        if (L->res_st == FXD_OK) {
            free(L->buf);
            L->buf = L->res_buf;
            L->map = L->res_map;
            L->built = L->res_view;
            L->rebuilds++;
            L->last_ms = L->res_ms;
            L->sum_ms += L->res_ms;
            if (L->res_ms > L->max_ms)
                L->max_ms = L->res_ms;
            if (!L->quiet)
                live_report_view("view", &L->built, frame, L->res_ms, L->res_cpu_ms);
        } else {
            tool_msg("ptz: view pan %g tilt %g roll %g hfov %g: no map (%s, status %d); "
                     "the view stays", L->res_view.pan, L->res_view.tilt, L->res_view.roll,
                     L->res_view.hfov, fxd_status_str(L->res_st), L->res_st);
            L->target = L->built;
        }
    }
    if (!L->busy && !ptz_same(&L->target, &L->built)) {
        L->req = L->target;
        L->have_req = 1;
        L->busy = 1;
        pthread_cond_signal(&L->cv);
    }
    pthread_mutex_unlock(&L->mu);
}

static void live_line(live *L, const char *s, size_t n)
{
    ptz_cmd c;
    char msg[128];
    int st;
    L->line_no++;
    st = ptz_parse(s, n, &c, msg, sizeof msg);
    if (st == FXD_OK)
        st = ptz_apply(&L->home, &L->target, &c, msg, sizeof msg);
    if (st != FXD_OK) {
        char shown[64];
        size_t i, k = 0;
        for (i = 0; i < n && k + 4 < sizeof shown; i++)
            shown[k++] = (s[i] >= 32 && s[i] < 127) ? s[i] : '?';
        if (i < n) {
            shown[k++] = '.';
            shown[k++] = '.';
            shown[k++] = '.';
        }
        shown[k] = '\0';
        L->bad_cmds++;
        tool_msg("ptz: line %lu '%s': %s (status %d); ignored", L->line_no, shown, msg, st);
    }
}

/* Read what the command source has (never blocks) and run whole lines. */
static void live_poll_commands(live *L)
{
    char chunk[512];
    int guard;
    if (L->cmd_fd < 0 || L->cmd_eof)
        return;
    for (guard = 0; guard < 64; guard++) {
        struct pollfd p;
        ssize_t r, i;
        p.fd = L->cmd_fd;
        p.events = POLLIN;
        p.revents = 0;
        if (poll(&p, 1, 0) <= 0 || !(p.revents & (POLLIN | POLLHUP)))
            return;
        r = read(L->cmd_fd, chunk, sizeof chunk);
        if (r < 0 && (errno == EINTR || errno == EAGAIN))
            return;
        if (r <= 0) {
            if (L->line_n > 0 && !L->line_long)
                live_line(L, L->line, L->line_n);
            L->line_n = 0;
            L->cmd_eof = 1;
            return;
        }
        for (i = 0; i < r; i++) {
            char ch = chunk[i];
            if (ch == '\n') {
                if (L->line_long) {
                    L->line_no++;
                    L->bad_cmds++;
                    tool_msg("ptz: line %lu: longer than %u bytes (status %d); ignored",
                             L->line_no, PTZ_LINE_MAX, FXD_E_PARSE);
                } else {
                    live_line(L, L->line, L->line_n);
                }
                L->line_n = 0;
                L->line_long = 0;
            } else if (L->line_n < PTZ_LINE_MAX + 1) {
                L->line[L->line_n++] = ch;
            } else {
                L->line_long = 1;
            }
        }
    }
}

static void live_free(live *L)
{
    if (L->started) {
        pthread_mutex_lock(&L->mu);
        L->quit = 1;
        pthread_cond_signal(&L->cv);
        pthread_mutex_unlock(&L->mu);
        pthread_join(L->th, NULL);
        L->started = 0;
    }
    if (L->have_res) {
        free(L->res_buf);
        L->have_res = 0;
    }
    if (L->sync_init) {
        pthread_mutex_destroy(&L->mu);
        pthread_cond_destroy(&L->cv);
        L->sync_init = 0;
    }
    free(L->buf);
    L->buf = NULL;
    if (L->cmd_close && L->cmd_fd >= 0)
        close(L->cmd_fd);
    L->cmd_fd = -1;
}

/* ---- Status ------------------------------------------------------------------ */

/* V4L2 timestamps flagged TIMESTAMP_MONOTONIC are CLOCK_MONOTONIC, the
 * clock of tool_now(). */
static double mono_now_ns_to_s(int64_t ns)
{
    return (double)ns / 1e9;
}

static void status_line(stats *s, const live *L, int force, int tty)
{
    double now = tool_now(), dt = now - s->t0;
    char rb[48] = "";
    if (!force || now - s->last_status < PROGRESS_PERIOD)
        return;
    s->last_status = now;
    if (L != NULL)
        snprintf(rb, sizeof rb, ", rebuild %.1f ms", L->last_ms);
    fprintf(stderr, "%sfxd-cam: %llu frames, %.1f fps, drops driver %llu tool %llu, "
            "proc %.2f ms, latency %.2f ms%s%s",
            tty ? "\r" : "", (unsigned long long)s->written, dt > 0 ? (double)s->written / dt : 0.0,
            (unsigned long long)s->driver_drops, (unsigned long long)s->tool_drops,
            s->written ? 1e3 * s->proc_sum / (double)s->written : 0.0,
            s->lat_n ? 1e3 * s->lat_sum / (double)s->lat_n : 0.0, rb, tty ? "   " : "\n");
    s->shown = tty;
}

static void status_break(stats *s)
{
    if (s->shown) {
        fputc('\n', stderr);
        s->shown = 0;
    }
}

static void summary(stats *s, const live *L, const char *why)
{
    double dt = tool_now() - s->t0;
    status_break(s);
    fprintf(stderr, "fxd-cam: %llu frames captured, %llu written, %llu dropped by the tool, "
            "%llu lost by the driver", (unsigned long long)s->captured,
            (unsigned long long)s->written, (unsigned long long)s->tool_drops,
            (unsigned long long)s->driver_drops);
    if (s->have_seq)
        fprintf(stderr, " (sequence %lu..%lu)", (unsigned long)s->first_seq,
                (unsigned long)s->last_seq);
    fprintf(stderr, "; %.1f fps; processing %.2f ms/frame (max %.2f)",
            dt > 0 ? (double)s->written / dt : 0.0,
            s->written ? 1e3 * s->proc_sum / (double)s->written : 0.0, 1e3 * s->proc_max);
    if (s->lat_n)
        fprintf(stderr, "; latency %.2f ms (max %.2f)", 1e3 * s->lat_sum / (double)s->lat_n,
                1e3 * s->lat_max);
    if (L != NULL) {
        fprintf(stderr, "; %lu view change%s", L->rebuilds, L->rebuilds == 1 ? "" : "s");
        if (L->rebuilds)
            fprintf(stderr, ", mesh rebuild %.1f ms (max %.1f)",
                    L->sum_ms / (double)L->rebuilds, L->max_ms);
        if (L->bad_cmds)
            fprintf(stderr, ", %lu bad command%s ignored", L->bad_cmds,
                    L->bad_cmds == 1 ? "" : "s");
    }
    fprintf(stderr, "%s%s\n", why ? "; " : "", why ? why : "");
}

/* ---- Pixels ------------------------------------------------------------------ */

/* NV12 rows (Y, then interleaved UV) to a packed I420 frame. */
static void nv12_to_i420(const fxd_image *src, uint8_t *dst)
{
    uint32_t W = src->width, H = src->height, cw = (W + 1u) / 2u, ch = (H + 1u) / 2u, x, y;
    uint8_t *u = dst + (size_t)W * H, *v = u + (size_t)cw * ch;
    for (y = 0; y < H; y++)
        memcpy(dst + (size_t)y * W, src->data[0] + y * src->stride[0], W);
    for (y = 0; y < ch; y++) {
        const uint8_t *row = src->data[1] + y * src->stride[1];
        for (x = 0; x < cw; x++) {
            u[(size_t)y * cw + x] = row[2u * x];
            v[(size_t)y * cw + x] = row[2u * x + 1u];
        }
    }
}

static uint8_t clip8(int v)
{
    return (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
}

/* Y, U, V of pixel (x, y) of a packed frame of fmt: GRAY8 (U = V = 128),
 * I420 (each chroma sample covers its 2x2 luma block), YUYV or UYVY (each
 * chroma sample its two pixels of a row). */
static void yuv_at(fxd_pixfmt fmt, const uint8_t *f, uint32_t W, uint32_t H, uint32_t x,
                   uint32_t y, int *Y, int *U, int *V)
{
    size_t cw = (W + 1u) / 2u, ch = (H + 1u) / 2u;
    if (fmt == FXD_PIX_YUYV || fmt == FXD_PIX_UYVY) {
        const uint8_t *m = f + (size_t)y * 4u * cw + 4u * (x / 2u);
        int uy = fmt == FXD_PIX_UYVY;
        *Y = m[(uy ? 1u : 0u) + 2u * (x & 1u)];
        *U = m[uy ? 0 : 1];
        *V = m[uy ? 2 : 3];
        return;
    }
    *Y = f[(size_t)y * W + x];
    if (fmt == FXD_PIX_GRAY8) {
        *U = *V = 128;
        return;
    }
    *U = f[(size_t)W * H + (y / 2u) * cw + x / 2u];
    *V = f[(size_t)W * H + cw * ch + (y / 2u) * cw + x / 2u];
}

/* A packed frame (yuv_at's formats) to RGB24 for a colour snapshot:
 * BT.601 video range, coefficients Q8 (1.164 = 298/256, 1.596 = 409/256,
 * 0.391 = 100/256, 0.813 = 208/256, 2.018 = 516/256), rounded by
 * +128 >> 8. Or, `luma_only`, the Y samples as GRAY8 (a PGM snapshot). */
static void frame_to_snapshot(fxd_pixfmt fmt, const uint8_t *f, uint32_t W, uint32_t H,
                              int luma_only, uint8_t *out)
{
    uint32_t x, y;
    for (y = 0; y < H; y++) {
        for (x = 0; x < W; x++) {
            int Y, U, V, c, d, e;
            uint8_t *o;
            yuv_at(fmt, f, W, H, x, y, &Y, &U, &V);
            if (luma_only) {
                out[(size_t)y * W + x] = (uint8_t)Y;
                continue;
            }
            c = 298 * (Y - 16);
            d = U - 128;
            e = V - 128;
            o = out + ((size_t)y * W + x) * 3u;
            o[0] = clip8((c + 409 * e + 128) >> 8);
            o[1] = clip8((c - 100 * d - 208 * e + 128) >> 8);
            o[2] = clip8((c + 516 * d + 128) >> 8);
        }
    }
}

static fxd_y4m_chroma y4m_chroma_for(unsigned siting)
{
    switch (siting) {
    case FXD_SITING_LEFT: return FXD_Y4M_420MPEG2;
    case FXD_SITING_TOPLEFT: return FXD_Y4M_420PALDV;
    default: return FXD_Y4M_420JPEG;
    }
}

/* ---- Options, outputs ---------------------------------------------------------- */

typedef enum out_kind {
    OUT_Y4M = 0,     /* stdout or a file */
    OUT_SNAP = 1,    /* the last frame, PGM/PPM/PNG */
    OUT_SERIES = 2,  /* one snapshot every N frames */
    OUT_DEVICE = 3   /* a V4L2 output device */
} out_kind;

typedef struct cam_opts {
    const char *map_path, *dev, *out, *ptz;
    unsigned long frames, buffers, threads, timeout_ms, snap_every;
    int format, quiet, drop_late, status, have_snap_every;
    uint8_t fill_v[4];
    unsigned fill_n;
    /* live view */
    tool_lens_args la;
    int have_out, have_vf, have_hfov, mount, chroma, have_mesh_tol;
    uint32_t ow, oh;
    double pan, tilt, roll, hfov, view_f, mesh_tol;
} cam_opts;

/* Snapshot series names: prefix, one %d or %0Nd, suffix (no other '%'). */
typedef struct series {
    char pre[512], suf[128];
    unsigned width;
} series;

static int series_parse(const char *name, series *sr)
{
    const char *p = strchr(name, '%'), *q;
    size_t n;
    unsigned w = 0;
    if (p == NULL)
        return -1;
    q = p + 1;
    if (*q == '0')
        q++;
    while (*q >= '0' && *q <= '9' && w < 100)
        w = w * 10u + (unsigned)(*q++ - '0');
    if (*q != 'd' || strchr(q + 1, '%') != NULL || w > 20)
        return -1;
    n = (size_t)(p - name);
    if (n >= sizeof sr->pre || strlen(q + 1) >= sizeof sr->suf)
        return -1;
    memcpy(sr->pre, name, n);
    sr->pre[n] = '\0';
    snprintf(sr->suf, sizeof sr->suf, "%s", q + 1);
    sr->width = w;
    return 0;
}

static void series_name(const series *sr, unsigned long long k, char *buf, size_t n)
{
    snprintf(buf, n, "%s%0*llu%s", sr->pre, (int)sr->width, k, sr->suf);
}

static int write_fail(const char *out, int st, int e)
{
    if (st == FXD_E_IO)
        return tool_fail(TOOL_EXIT_OUTPUT, "%s: cannot write: %s", out,
                         e == EPIPE ? "output closed (broken pipe)" : strerror(e));
    return tool_fail(tool_exit_for_output(st), "%s: cannot write: %s (status %d)", out,
                     fxd_status_str(st), st);
}

static void sleep_ms(long ms)
{
    struct timespec ts;
    ts.tv_sec = ms / 1000;
    ts.tv_nsec = (ms % 1000) * 1000000L;
    nanosleep(&ts, NULL);
}

/* Where -o goes. *dev_path: the device path of OUT_DEVICE. */
static out_kind out_kind_of(const char *out, const char **dev_path)
{
    struct stat st;
    *dev_path = out;
    if (strcmp(out, "-") == 0)
        return OUT_Y4M;
    if (strncmp(out, "v4l2:", 5) == 0) {
        *dev_path = out + 5;
        return OUT_DEVICE;
    }
    if (stat(out, &st) == 0 && S_ISCHR(st.st_mode) && major(st.st_rdev) == V4L2_MAJOR)
        return OUT_DEVICE;
    if (strchr(out, '%') != NULL)
        return OUT_SERIES;
    if (tool_has_ext(out, ".pgm") || tool_has_ext(out, ".ppm") || tool_has_ext(out, ".png"))
        return OUT_SNAP;
    return OUT_Y4M;
}

/* Save frame `packed` (frame_to_snapshot's formats) as a PGM (luma) or a
 * colour image (PPM, PNG); `work` holds W x H x 3 bytes. */
static int save_snapshot(const char *path, fxd_pixfmt fmt, const uint8_t *packed, uint32_t W,
                         uint32_t H, uint8_t *work)
{
    fxd_image img;
    int pgm = tool_has_ext(path, ".pgm");
    frame_to_snapshot(fmt, packed, W, H, pgm, work);
    (void)fxd_image_wrap_packed(&img, pgm ? FXD_PIX_GRAY8 : FXD_PIX_RGB24, W, H, work);
    return fxd_image_save(path, &img);
}

/* Open the --ptz source: stdin, or a FIFO (read-write, so writers may come
 * and go), or a file read to its end. 0 or an exit code. */
static int open_ptz(live *L, const char *src)
{
    struct stat st;
    L->cmd_fd = -1;
    if (src == NULL)
        return 0;
    if (strcmp(src, "-") == 0) {
        L->cmd_fd = 0;
        return 0;
    }
    if (stat(src, &st) == 0 && S_ISFIFO(st.st_mode))
        L->cmd_fd = open(src, O_RDWR | O_CLOEXEC);
    else
        L->cmd_fd = open(src, O_RDONLY | O_CLOEXEC);
    if (L->cmd_fd < 0)
        return tool_fail(TOOL_EXIT_INPUT, "--ptz %s: cannot open: %s", src, strerror(errno));
    L->cmd_close = 1;
    return 0;
}

/* The live view: lens, first map, worker, command source. 0 or an exit code. */
static int live_setup(cam_opts *o, live *L)
{
    fxd_lens_provenance prov;
    int rc, st;
    double ms, cpu_ms;
    rc = tool_lens_build(&o->la, &L->lens, &prov);
    if (rc != 0)
        return rc;
    L->w = o->ow;
    L->h = o->oh;
    L->mount = (fxd_mount)o->mount;
    L->mopts = fxd_mesh_opts_default();
    L->mopts.siting = siting_values[o->chroma];
    L->mopts.tolerance = o->mesh_tol;
    L->home.pan = o->pan;
    L->home.tilt = o->tilt;
    L->home.roll = o->roll;
    L->home.hfov = o->have_vf ? 2.0 * atan((double)o->ow / 2.0 / o->view_f) / RAD : o->hfov;
    if (!(L->home.hfov >= PTZ_HFOV_MIN && L->home.hfov <= PTZ_HFOV_MAX))
        return tool_usage("the view's field of view %g: must be %g..%g degrees", L->home.hfov,
                          PTZ_HFOV_MIN, PTZ_HFOV_MAX);
    if (!(fabs(L->home.tilt) <= PTZ_TILT_MAX))
        return tool_usage("--tilt %g: at most %g degrees either way", L->home.tilt, PTZ_TILT_MAX);
    st = live_build(L, &L->home, &L->buf, &L->map, &ms, &cpu_ms);
    if (st == FXD_E_MODEL)
        return tool_usage("the view (pan %g, tilt %g, roll %g, hfov %g) cannot be built for "
                          "this lens (status %d)", L->home.pan, L->home.tilt, L->home.roll,
                          L->home.hfov, st);
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "mesh map: %s (status %d)", fxd_status_str(st), st);
    L->built = L->target = L->home;
    L->last_ms = ms;
    if (pthread_mutex_init(&L->mu, NULL) != 0)
        return tool_fail(TOOL_EXIT_INTERNAL, "cannot start the map worker");
    if (pthread_cond_init(&L->cv, NULL) != 0) {
        pthread_mutex_destroy(&L->mu);
        return tool_fail(TOOL_EXIT_INTERNAL, "cannot start the map worker");
    }
    L->sync_init = 1;
    L->quiet = o->quiet;
    if (pthread_create(&L->th, NULL, live_worker, L) != 0)
        return tool_fail(TOOL_EXIT_INTERNAL, "cannot start the map worker");
    L->started = 1;
    if (!o->quiet)
        live_report_view("view", &L->home, 0, ms, cpu_ms);
    return open_ptz(L, o->ptz);
}

/* ---- The stream ------------------------------------------------------------------ */

static int run(cam_opts *o)
{
    fxd_map filemap;
    const fxd_map *map;
    uint8_t *mapbuf = NULL, *obuf = NULL, *tbuf = NULL, *rgb = NULL;
    size_t maplen, obytes = 0;
    bands_pool *pool = NULL;
    fxd_v4l2_cam cam;
    fxd_v4l2_out vout;
    fxd_pixfmt want, ofmt = FXD_PIX_NONE;
    fxd_fill fill;
    fxd_image dst;
    fxd_y4m_header oh;
    fxd_y4m_writer w;
    fxd_atomic_file af;
    live L, *live_p = NULL;
    series sr;
    const char *dev_out = NULL;
    out_kind kind = out_kind_of(o->out, &dev_out);
    int to_stdout = strcmp(o->out, "-") == 0;
    int have_out = 0, raw_out = 0, gray, is422, st, rc, e, tty;
    const char *out_name = to_stdout ? "stdout" : o->out;
    const char *why = NULL;
    stats s;
    char f4[5], f4b[5];
    unsigned i;
    uint32_t OW, OH;

    memset(&cam, 0, sizeof cam);
    memset(&vout, 0, sizeof vout);
    memset(&s, 0, sizeof s);
    memset(&L, 0, sizeof L);
    memset(&af, 0, sizeof af);
    memset(&dst, 0, sizeof dst);
    cam.fd = -1;
    vout.fd = -1;
    L.cmd_fd = -1;
    if (kind == OUT_SERIES && series_parse(o->out, &sr) != 0)
        return tool_usage("-o %s: a snapshot series name has one %%d or %%0Nd and no other '%%'",
                          o->out);
    if (kind == OUT_SERIES && !(tool_has_ext(o->out, ".pgm") || tool_has_ext(o->out, ".ppm") ||
                                tool_has_ext(o->out, ".png")))
        return tool_usage("-o %s: a snapshot series ends in .pgm, .ppm or .png", o->out);
    if (o->have_snap_every && kind != OUT_SERIES)
        return tool_usage("--snapshot-every goes with a snapshot series (-o NAME%%04d.ppm)");

    if (o->map_path != NULL) {
        rc = tool_load_map(o->map_path, &filemap, &mapbuf, &maplen);
        if (rc != TOOL_EXIT_OK)
            return rc;
        map = &filemap;
    } else {
        rc = live_setup(o, &L);
        if (rc != 0) {
            live_free(&L);
            return rc;
        }
        live_p = &L;
        map = &L.map;
    }
    OW = map->out_width;
    OH = map->out_height;
    gray = map->chroma.type == 0;
    is422 = !gray && FXD_SITING_IS_422(map->chroma_siting);
    want = gray ? FXD_PIX_GRAY8 : is422 ? FXD_PIX_YUYV : FXD_PIX_NV12;
    if (bands_create(&pool, (unsigned)o->threads) != FXD_OK) {
        rc = tool_fail(TOOL_EXIT_INTERNAL, "cannot start %lu threads", o->threads);
        goto done;
    }

    st = fxd_v4l2_open(&cam, o->dev);
    if (st != FXD_OK) {
        e = errno;
        if (st == FXD_E_UNSUPPORTED)
            rc = tool_fail(TOOL_EXIT_INPUT, "%s: not a streaming video capture device", o->dev);
        else if (e == ENOTTY || e == EINVAL)
            rc = tool_fail(TOOL_EXIT_INPUT, "%s: not a V4L2 device (VIDIOC_QUERYCAP: %s)",
                           o->dev, strerror(e));
        else
            rc = tool_fail(TOOL_EXIT_INPUT, "%s: cannot open: %s", o->dev, strerror(e));
        goto done;
    }
    st = fxd_v4l2_set_format(&cam, want, map->src_width, map->src_height,
                             format_fourcc[o->format]);
    if (st == FXD_E_SIZE) {
        rc = tool_fail(TOOL_EXIT_MISMATCH, "%s: the device delivers %ux%u %s frames but the map "
                       "expects %ux%u source frames", o->dev, (unsigned)cam.width,
                       (unsigned)cam.height, fxd_v4l2_fourcc_str(cam.fourcc, f4),
                       (unsigned)map->src_width, (unsigned)map->src_height);
        goto done;
    }
    if (st == FXD_E_FORMAT) {
        rc = is422 ? tool_fail(TOOL_EXIT_MISMATCH, "%s: the map has a 4:2:2 chroma plane but "
                               "the device has no YUYV or UYVY of its own (libv4l2 converts "
                               "to 4:2:0 only: use a 4:2:0 map)", o->dev)
                   : tool_fail(TOOL_EXIT_MISMATCH, "%s: the device offers no format this map "
                               "can use (NV12, GREY, or YU12 through libv4l2)", o->dev);
        goto done;
    }
    if (st != FXD_OK) {
        rc = tool_fail(TOOL_EXIT_INPUT, "%s: cannot set the format: %s", o->dev, strerror(errno));
        goto done;
    }
    if (!gray && cam.fmt == FXD_PIX_GRAY8) {
        rc = tool_fail(TOOL_EXIT_MISMATCH, "%s: GREY frames but the map has a chroma plane; "
                       "use a map without chroma (fxd-map --chroma none)", o->dev);
        goto done;
    }
    if (is422 != fxd_pixfmt_is_422(cam.fmt)) {
        rc = tool_fail(TOOL_EXIT_MISMATCH, "%s: %s frames need a map with %s chroma (fxd-map "
                       "--chroma %s)", o->dev, fxd_v4l2_fourcc_str(cam.fourcc, f4),
                       is422 ? "4:2:0" : "4:2:2", is422 ? "mpeg2" : "422");
        goto done;
    }
    ofmt = gray ? FXD_PIX_GRAY8 : cam.fmt;
    if (!o->quiet)
        fprintf(stderr, "fxd-cam: %s (%s, %s): %ux%u %s%s%s%s -> %ux%u %s, %u thread%s\n",
                o->dev, cam.card, cam.driver, (unsigned)cam.width, (unsigned)cam.height,
                fxd_v4l2_fourcc_str(cam.fourcc, f4),
                cam.path == FXD_V4L2_CONVERTED ? " (converted by libv4l2 from " : " (native)",
                cam.path == FXD_V4L2_CONVERTED ? fxd_v4l2_fourcc_str(cam.src_fourcc, f4b) : "",
                cam.path == FXD_V4L2_CONVERTED ? ")" : "", (unsigned)OW, (unsigned)OH,
                gray ? "gray" : is422 ? "4:2:2" : "4:2:0", (unsigned)o->threads,
                o->threads == 1 ? "" : "s");

    fill = pix_fill_video(); /* GREY too: its Y is video range, as the snapshots take it */
    for (i = 0; i < o->fill_n && i < 3; i++)
        fill.v[i] = o->fill_v[i];

    if (kind == OUT_DEVICE) {
        /* Frames are remapped straight into the output buffers. */
        st = fxd_v4l2_out_open(&vout, dev_out);
        if (st != FXD_OK) {
            e = errno;
            rc = st == FXD_E_UNSUPPORTED
                     ? tool_fail(TOOL_EXIT_OUTPUT, "%s: not a streaming video output device",
                                 dev_out)
                     : tool_fail(TOOL_EXIT_OUTPUT, "%s: cannot open the output device: %s",
                                 dev_out, strerror(e));
            goto done;
        }
        st = fxd_v4l2_out_set_format(&vout, ofmt, OW, OH, cam.fps_num, cam.fps_den);
        if (st != FXD_OK) {
            e = errno;
            rc = st == FXD_E_IO
                     ? tool_fail(TOOL_EXIT_OUTPUT, "%s: cannot set the output format: %s",
                                 dev_out, strerror(e))
                     : tool_fail(TOOL_EXIT_OUTPUT, "%s: the output device does not take %ux%u %s "
                                 "(it offers %ux%u %s)", dev_out, (unsigned)OW, (unsigned)OH,
                                 fxd_v4l2_fourcc_str(cam.fmt == ofmt ? cam.fourcc
                                                     : 0x59455247u /* GREY */, f4b),
                                 (unsigned)vout.width, (unsigned)vout.height,
                                 fxd_v4l2_fourcc_str(vout.fourcc, f4));
            goto done;
        }
        st = fxd_v4l2_out_start(&vout, (unsigned)o->buffers);
        if (st != FXD_OK) {
            rc = tool_fail(TOOL_EXIT_OUTPUT, "%s: cannot get %lu output buffers: %s", dev_out,
                           o->buffers, strerror(errno));
            goto done;
        }
        if (!o->quiet)
            fprintf(stderr, "fxd-cam: output %s (%s, %s): %ux%u %s, %u buffers\n", dev_out,
                    vout.card, vout.driver, (unsigned)vout.width, (unsigned)vout.height,
                    fxd_v4l2_fourcc_str(vout.fourcc, f4), vout.nbufs);
    } else {
        /* The remap target: the packed output frame itself, except NV12,
         * remapped into a second buffer and deinterleaved into it. */
        obytes = fxd_image_packed_size(ofmt, OW, OH);
        obuf = malloc(obytes ? obytes : 1);
        tbuf = ofmt == FXD_PIX_NV12 ? malloc(obytes ? obytes : 1) : obuf;
        if (kind == OUT_SNAP || kind == OUT_SERIES)
            rgb = malloc((size_t)OW * OH * 3u);
        if (obuf == NULL || tbuf == NULL ||
            ((kind == OUT_SNAP || kind == OUT_SERIES) && rgb == NULL) ||
            fxd_image_wrap_packed(&dst, ofmt, OW, OH, tbuf) != FXD_OK) {
            rc = tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
            goto done;
        }
    }

    if (kind == OUT_Y4M) {
        st = fxd_atomic_open(&af, o->out);
        if (st != FXD_OK) {
            rc = write_fail(out_name, st, errno);
            goto done;
        }
    }
    if (kind == OUT_Y4M && is422) {
        /* Y4M has no packed 4:2:2: raw frames, as fxd-apply --src-format writes */
        raw_out = 1;
        have_out = 1;
    } else if (kind == OUT_Y4M) {
        memset(&oh, 0, sizeof oh);
        oh.width = OW;
        oh.height = OH;
        oh.fps_num = cam.fps_num ? cam.fps_num : 30;
        oh.fps_den = cam.fps_num ? cam.fps_den : 1;
        oh.aspect_num = oh.aspect_den = 1;
        oh.interlace = 'p';
        oh.chroma = gray ? FXD_Y4M_MONO : y4m_chroma_for(map->chroma_siting);
        st = fxd_y4m_writer_open(&w, af.fp, &oh);
        if (st != FXD_OK) {
            e = errno;
            fxd_atomic_abort(&af);
            rc = write_fail(out_name, st, e);
            goto done;
        }
        have_out = 1;
    }

    st = fxd_v4l2_start(&cam, (unsigned)o->buffers);
    if (st != FXD_OK) {
        rc = tool_fail(TOOL_EXIT_INPUT, "%s: cannot start streaming with %lu buffers: %s",
                       o->dev, o->buffers, strerror(errno));
        goto done_out;
    }

    memset(&s, 0, sizeof s);
    tty = isatty(fileno(stderr));
    s.t0 = s.last_status = tool_now();
    {
        double last_frame = tool_now();
        long backoff_ms = 1;
        while (!g_stop && (o->frames == 0 || s.written < o->frames)) {
            fxd_v4l2_frame fr, newer;
            unsigned skips, oidx = 0;
            fxd_const_image src;
            double t_deq, t_done;

            if (live_p != NULL)
                live_poll_commands(live_p);
            st = fxd_v4l2_dequeue(&cam, &fr);
            if (st != FXD_OK) {
                double now;
                e = errno;
                if (e == EINTR)
                    continue;
                if (e != EAGAIN) {
                    status_break(&s);
                    rc = tool_fail(TOOL_EXIT_DEVICE, "%s: device failed or vanished: "
                                   "VIDIOC_DQBUF: %s", o->dev, strerror(e));
                    why = "stopped: device failed";
                    break;
                }
                now = tool_now();
                if (o->timeout_ms > 0 && (now - last_frame) * 1e3 >= (double)o->timeout_ms) {
                    status_break(&s);
                    rc = tool_fail(TOOL_EXIT_STALL, "%s: device stalled: no frame for %lu ms",
                                   o->dev, o->timeout_ms);
                    why = "stopped: device stalled";
                    break;
                }
                /* poll() is only a hint (a regular file or a confused driver is
                 * always "ready"): after a ready-but-EAGAIN, sleep, 1 ms
                 * doubling to 16 ms, so the deadline still decides. */
                if (fxd_v4l2_wait(&cam, 20) != 0 && !g_stop) {
                    sleep_ms(backoff_ms);
                    if (backoff_ms < 16)
                        backoff_ms *= 2;
                }
                continue;
            }
            t_deq = tool_now();
            last_frame = t_deq;
            backoff_ms = 1;
            for (skips = 0;; skips++) {
                uint32_t gap;
                s.captured++;
                if (s.have_seq) {
                    gap = fr.sequence - s.last_seq - 1u;
                    if (gap < 0x80000000u)
                        s.driver_drops += gap;
                } else {
                    s.first_seq = fr.sequence;
                    s.have_seq = 1;
                }
                s.last_seq = fr.sequence;
                /* Only frames already waiting count as late: at most the
                 * other buffers' worth, so a device that always has a
                 * frame ready cannot keep the loop here. */
                if (!o->drop_late || skips + 1u >= cam.nbufs ||
                    fxd_v4l2_dequeue(&cam, &newer) != FXD_OK)
                    break;
                /* A newer frame is waiting: skip this one. */
                (void)fxd_v4l2_requeue(&cam, fr.index);
                s.tool_drops++;
                fr = newer;
                t_deq = tool_now();
            }

            /* The frame boundary: a new map of the live view takes over here,
             * before any band of this frame runs. */
            if (live_p != NULL) {
                live_boundary(live_p, s.written);
                map = &live_p->map;
            }
            if (kind == OUT_DEVICE) {
                /* A free output buffer, waiting up to --timeout for one. */
                double t_wait = tool_now();
                for (;;) {
                    st = fxd_v4l2_out_acquire(&vout, &oidx, &dst);
                    if (st == FXD_OK || errno != EAGAIN || g_stop)
                        break;
                    if (o->timeout_ms > 0 &&
                        (tool_now() - t_wait) * 1e3 >= (double)o->timeout_ms) {
                        errno = ETIMEDOUT;
                        break;
                    }
                    if (fxd_v4l2_out_wait(&vout, 20) != 0)
                        sleep_ms(1);
                }
                if (st != FXD_OK) {
                    e = errno;
                    (void)fxd_v4l2_requeue(&cam, fr.index);
                    if (g_stop && e == EAGAIN) {
                        s.tool_drops++;  /* captured, never written: the counts add up */
                        break;
                    }
                    status_break(&s);
                    rc = e == ETIMEDOUT
                             ? tool_fail(TOOL_EXIT_OUTPUT, "%s: output device stalled: no "
                                         "buffer back for %lu ms", dev_out, o->timeout_ms)
                             : tool_fail(TOOL_EXIT_OUTPUT, "%s: output device failed: "
                                         "VIDIOC_DQBUF: %s", dev_out, strerror(e));
                    why = "stopped: output device failed";
                    break;
                }
            }
            st = fxd_v4l2_frame_image(&cam, &fr, gray, &src);
            if (st == FXD_OK)
                st = bands_remap(pool, map, &src, &dst, &fill);
            /* The source is done with: back to the driver now. A failed
             * QBUF shows again at the next DQBUF, which reports it. */
            (void)fxd_v4l2_requeue(&cam, fr.index);
            if (st != FXD_OK) {
                status_break(&s);
                rc = st == FXD_E_SIZE
                         ? tool_fail(TOOL_EXIT_INPUT, "%s: short frame (%lu bytes)", o->dev,
                                     (unsigned long)fr.bytesused)
                         : tool_fail(TOOL_EXIT_INTERNAL, "remap failed: %s (status %d)",
                                     fxd_status_str(st), st);
                break;
            }
            if (kind == OUT_DEVICE) {
                st = fxd_v4l2_out_queue(&vout, oidx, fr.sequence, fr.timestamp_ns);
                if (st != FXD_OK) {
                    e = errno;
                    status_break(&s);
                    rc = tool_fail(TOOL_EXIT_OUTPUT, "%s: output device failed: VIDIOC_QBUF: "
                                   "%s", dev_out, strerror(e));
                    why = "stopped: output device failed";
                    break;
                }
            } else if (ofmt == FXD_PIX_NV12) {
                nv12_to_i420(&dst, obuf);
            }
            if (have_out) {
                if (raw_out)
                    st = fwrite(obuf, 1, obytes, af.fp) == obytes ? FXD_OK : FXD_E_IO;
                else
                    st = fxd_y4m_write_frame(&w, obuf);
                if (st == FXD_OK && fflush(af.fp) != 0)
                    st = FXD_E_IO;
                if (st != FXD_OK) {
                    e = errno;
                    status_break(&s);
                    rc = write_fail(out_name, st, e);
                    break;
                }
            }
            if (kind == OUT_SERIES && s.written % o->snap_every == 0) {
                char name[700];
                series_name(&sr, (unsigned long long)s.written, name, sizeof name);
                st = save_snapshot(name, gray ? FXD_PIX_GRAY8 : is422 ? ofmt : FXD_PIX_I420,
                                   obuf, OW, OH, rgb);
                if (st != FXD_OK) {
                    e = errno;
                    status_break(&s);
                    rc = write_fail(name, st, e);
                    break;
                }
            }
            t_done = tool_now();
            s.written++;
            s.proc_sum += t_done - t_deq;
            if (t_done - t_deq > s.proc_max)
                s.proc_max = t_done - t_deq;
            if (fr.ts_monotonic) {
                double lat = t_done - mono_now_ns_to_s(fr.timestamp_ns);
                if (lat >= 0) {
                    s.lat_sum += lat;
                    s.lat_n++;
                    if (lat > s.lat_max)
                        s.lat_max = lat;
                }
            }
            if (!o->quiet)
                status_line(&s, live_p, o->status || tty, tty);
        }
    }
    if (g_stop && rc == TOOL_EXIT_OK)
        why = g_stop == SIGINT ? "stopped by SIGINT" : "stopped by SIGTERM";
    (void)fxd_v4l2_stop(&cam);

done_out:
    if (have_out) {
        /* Whole frames only were written; they are kept on exit 7 and 8. */
        if (rc == TOOL_EXIT_OK || rc == TOOL_EXIT_DEVICE || rc == TOOL_EXIT_STALL) {
            st = fxd_atomic_commit(&af);
            if (st != FXD_OK && rc == TOOL_EXIT_OK)
                rc = write_fail(out_name, st, errno);
            else if (rc != TOOL_EXIT_OK && st == FXD_OK)
                tool_msg("%llu whole frames written to %s", (unsigned long long)s.written,
                         out_name);
        } else {
            fxd_atomic_abort(&af);
        }
    } else if (kind == OUT_SNAP && rc == TOOL_EXIT_OK) {
        if (s.written > 0) {
            st = save_snapshot(o->out, gray ? FXD_PIX_GRAY8 : is422 ? ofmt : FXD_PIX_I420,
                               obuf, OW, OH, rgb);
            if (st != FXD_OK)
                rc = write_fail(out_name, st, errno);
        } else {
            rc = tool_fail(TOOL_EXIT_INPUT, "no frame captured: %s not written", o->out);
        }
    } else if (kind == OUT_DEVICE && !o->quiet && vout.fd >= 0 &&
               (rc == TOOL_EXIT_OK || rc == TOOL_EXIT_DEVICE || rc == TOOL_EXIT_STALL)) {
        tool_msg("%llu frames queued to %s", (unsigned long long)vout.frames, dev_out);
    }
    if (!o->quiet && cam.fd >= 0 && (rc == TOOL_EXIT_OK || rc == TOOL_EXIT_DEVICE ||
                                     rc == TOOL_EXIT_STALL))
        summary(&s, live_p, why);
done:
    if (tbuf != obuf)
        free(tbuf);
    free(obuf);
    free(rgb);
    fxd_v4l2_out_close(&vout);
    fxd_v4l2_close(&cam);
    bands_destroy(pool);
    if (live_p != NULL)
        live_free(live_p);
    free(mapbuf);
    return rc;
}

int main(int argc, char **argv)
{
    cam_opts o;
    tool_args a;
    const char *v, *kernel = NULL;
    struct sigaction sa;
    int id, rc, c;

    tool_set_name("fxd-cam", "fxd-cam");
    memset(&o, 0, sizeof o);
    o.dev = "/dev/video0";
    o.out = "-";
    o.buffers = 4;
    o.threads = 1;
    o.timeout_ms = 2000;
    o.snap_every = 1;
    o.hfov = 90.0;
    o.mesh_tol = 0.1;
    o.chroma = 2; /* mpeg2 */
    tool_lens_args_init(&o.la);
    tool_args_init(&a, argc, argv, 1);
    while ((id = tool_args_next(&a, flags, &v)) != TOOL_ARG_END) {
        rc = 0;
        if (id > 0 && (rc = tool_lens_flag(&o.la, id, v)) >= 0) {
            if (rc != 0)
                return rc;
            continue;
        }
        rc = 0;
        switch (id) {
        case TOOL_ARG_BAD: return TOOL_EXIT_USAGE;
        case TOOL_ARG_POSITIONAL:
            /* No input argument: '-' cannot be a camera, and a device path
             * alone would not say whether it is the capture or the output. */
            return tool_usage("unexpected argument '%s' (the capture device is -d DEV, the "
                              "output -o OUT)", v);
        case F_HELP:
            fputs(help_text, stdout);
            fputs(tool_lens_help, stdout);
            fputs("\n", stdout);
            fputs(tool_exit_codes_help, stdout);
            return TOOL_EXIT_OK;
        case F_MAP: o.map_path = v; break;
        case F_DEVICE: o.dev = v; break;
        case F_OUTPUT: o.out = v; break;
        case F_FRAMES: rc = tool_parse_uint("--frames", v, 0, 4000000000ul, &o.frames); break;
        case F_BUFFERS: rc = tool_parse_uint("--buffers", v, 2, FXD_V4L2_MAX_BUFFERS, &o.buffers); break;
        case F_THREADS: rc = tool_parse_uint("--threads", v, 1, BANDS_MAX_THREADS, &o.threads); break;
        case F_KERNEL: kernel = v; break;
        case F_TIMEOUT: rc = tool_parse_uint("--timeout", v, 0, 86400000ul, &o.timeout_ms); break;
        case F_SNAP_EVERY:
            rc = tool_parse_uint("--snapshot-every", v, 1, 4000000000ul, &o.snap_every);
            o.have_snap_every = 1;
            break;
        case F_FORMAT:
            o.format = tool_parse_choice("--format", v, format_names);
            if (o.format < 0)
                return TOOL_EXIT_USAGE;
            break;
        case F_FILL: rc = tool_parse_fill("--fill", v, o.fill_v, &o.fill_n); break;
        case F_DROP_LATE: o.drop_late = 1; break;
        case F_STATUS: o.status = 1; break;
        case F_QUIET: o.quiet = 1; break;
        case F_OUT:
            rc = tool_parse_size("--out", v, &o.ow, &o.oh);
            o.have_out = 1;
            break;
        case F_MOUNT:
            if ((c = tool_parse_choice("--mount", v, mount_names)) < 0)
                return TOOL_EXIT_USAGE;
            o.mount = fxd_mount_from_name(mount_names[c]);
            break;
        case F_PAN: rc = tool_parse_angle("--pan", v, &o.pan); break;
        case F_TILT: rc = tool_parse_angle("--tilt", v, &o.tilt); break;
        case F_ROLL: rc = tool_parse_angle("--roll", v, &o.roll); break;
        case F_HFOV:
            rc = tool_parse_angle("--hfov", v, &o.hfov);
            o.have_hfov = 1;
            break;
        case F_VIEW_FOCAL:
            rc = tool_parse_pixels("--view-focal", v, &o.view_f);
            o.have_vf = 1;
            if (rc == 0 && !(o.view_f > 0.0))
                return tool_usage("--view-focal %g: must be above 0", o.view_f);
            break;
        case F_CHROMA:
            if ((o.chroma = tool_parse_choice("--chroma", v, siting_names)) < 0)
                return TOOL_EXIT_USAGE;
            break;
        case F_MESH_TOL:
            rc = tool_parse_pixels("--mesh-tolerance", v, &o.mesh_tol);
            if (rc == 0 && !(o.mesh_tol > 0.0 && o.mesh_tol < 1e6))
                return tool_usage("--mesh-tolerance %g: must be above 0 pixels", o.mesh_tol);
            break;
        case F_PTZ: o.ptz = v; break;
        default: return tool_usage("unexpected option");
        }
        if (rc != 0)
            return rc;
    }
    if ((rc = tool_kernel_select(kernel)) != TOOL_EXIT_OK)
        return rc;
    if (o.map_path != NULL && tool_lens_given(&o.la))
        return tool_usage("give -m MAP or a lens (--lens FILE or lens flags), not both");
    if (o.map_path == NULL && !tool_lens_given(&o.la))
        return tool_usage("-m MAP, or a lens and a view (--lens FILE --out WxH), is required");
    if (o.map_path != NULL && (o.have_out || o.ptz != NULL || o.have_hfov || o.have_vf ||
                               o.pan != 0.0 || o.tilt != 0.0 || o.roll != 0.0))
        return tool_usage("the view flags and --ptz make a live view from a lens: they do not "
                          "go with -m MAP");
    if (o.map_path == NULL && !o.have_out)
        return tool_usage("a live view needs --out WxH");
    if (o.have_hfov && o.have_vf)
        return tool_usage("give --hfov or --view-focal, not both");
    if (o.out[0] == '\0' || o.dev[0] == '\0' || (o.ptz != NULL && o.ptz[0] == '\0'))
        return tool_usage("empty file name");

    signal(SIGPIPE, SIG_IGN);
    /* SA_RESTART: a write interrupted by the signal is resumed, so the frame
     * in hand is written whole; poll() returns EINTR regardless. */
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    return run(&o);
}
