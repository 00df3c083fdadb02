/*
 * test_cam.c - end-to-end tests of fxd-cam with simulated capture and
 * output devices going through the real libv4l2.
 *
 * libv4l2 loads plugins only from its compiled-in directory, so every
 * fxd-cam run is
 *
 *   unshare -m sh -c 'mount --bind PLUGDIR LIBV4L2_PLUGIN_DIR && exec [RUNNER] fxd-cam ...'
 *
 * with PLUGDIR a temporary directory holding the fake plugins
 * (tests/v4l2fake/fake_capture.c and fake_output.c, built beside this
 * test) and a copy of the system's libv4l-mplane.so. That needs root (CI
 * has it); otherwise every test is reported skipped, with the reason
 * printed. In a cross build every tool (fxd-map, fxd-apply, fxd-cam)
 * runs under $FXD_RUNNER (qemu-user), LIBV4L2_PLUGIN_DIR is the target
 * libv4l2's (FXD_V4L2_PLUGIN_DIR, from the target's pkg-config), and the
 * waits that only guard against hangs, and the stall deadline, are
 * tr_slowdown() times longer.
 *
 * A device is a regular file whose text header tells the plugin its
 * formats, size, frames (a Y4M made by fxd-map render) and faults; an
 * output device ("FXDOUT") records every frame queued to it. The outputs
 * are compared byte for byte with fxd-apply run on the same frames: for
 * YUYV the plugin repeats each chroma row on both luma rows, so libv4l2's
 * YUYV -> YU12 conversion delivers exactly the Y4M's frames. The live
 * pan/tilt/zoom tests compare with the mesh maps fxd-map gen makes of
 * the same lens and views, and check that every frame is wholly one
 * view's, the switch at the frame fxd-cam names.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "fxdewarp/io.h"
#include "fxdewarp/status.h"

#include "common/run.h"

#ifndef FXD_V4L2_PLUGIN_DIR
#define FXD_V4L2_PLUGIN_DIR "/usr/lib/x86_64-linux-gnu/libv4l/plugins"
#endif

#define PATH_LEN 1024
#define MAX_ARGS 64

static char g_plug[600];
static int g_slow = 1; /* tr_slowdown(): 10 under a runner */
static char g_skip[PATH_LEN + 128];   /* non-empty: why every test is skipped */

static const char *P(const char *name)
{
    return tr_p(name);
}

static uint8_t *slurp(const char *path, size_t *len)
{
    uint8_t *buf = NULL;
    size_t n = 0;
    if (fxd_file_read(path, (size_t)1 << 30, &buf, &n) != FXD_OK)
        return NULL;
    if (len)
        *len = n;
    return buf;
}

static int file_has(const char *path, const char *s)
{
    size_t n = 0;
    uint8_t *t = slurp(path, &n);
    char *z;
    int r = 0;
    if (t != NULL && (z = malloc(n + 1)) != NULL) {
        memcpy(z, t, n);
        z[n] = 0;
        r = strstr(z, s) != NULL;
        if (!r)
            fprintf(stderr, "  (%s was: %s; wanted '%s')\n", path, z, s);
        free(z);
    }
    free(t);
    return r;
}

/* 1 when `path` contains `s`, silently (for polling). */
static int file_contains(const char *path, const char *s)
{
    size_t n = 0;
    uint8_t *t = slurp(path, &n);
    size_t k, m = strlen(s);
    int r = 0;
    for (k = 0; t != NULL && !r && k + m <= n; k++)
        r = memcmp(t + k, s, m) == 0;
    free(t);
    return r;
}

static int err_has(const char *s)
{
    return file_has(P("stderr.txt"), s);
}

/* Spawn argv with stdout to `out` (NULL: stdout.txt) and stderr to stderr.txt. */
static pid_t spawn(const char *const *argv, const char *out)
{
    return tr_spawn(argv, "/dev/null", out ? out : P("stdout.txt"), P("stderr.txt"));
}

/* Every run has a hard limit, so a tool that hangs fails its test instead
 * of hanging the suite: after WAIT_LIMIT_MS (times g_slow under a runner)
 * the process is killed. */
#define WAIT_LIMIT_MS 60000

static int wait_status(pid_t pid)
{
    return tr_wait(pid, WAIT_LIMIT_MS * g_slow);
}

/* A tool of FXD_BIN, under the runner (fxd-map, fxd-apply). */
static int run_tool(const char *tool, ...)
{
    va_list ap;
    pid_t pid;
    va_start(ap, tool);
    pid = tr_spawn_tool_v(&tr_suite, NULL, NULL, NULL, tool, ap);
    va_end(ap);
    return wait_status(pid);
}

/* fxd-cam (under the runner) with the fake plugins mounted, in a private
 * mount namespace, stdin from `in` (NULL: /dev/null). The pid is that of
 * fxd-cam (or its runner) once sh has exec'd it. */
static pid_t spawn_cam_v(const char *in, va_list ap)
{
    static char path[TR_PATH_LEN];
    const char *argv[MAX_ARGS + 24];
    const char *a;
    int n = 0;
    argv[n++] = "unshare";
    argv[n++] = "-m";
    argv[n++] = "sh";
    argv[n++] = "-c";
    argv[n++] = "mount --bind \"$0\" " FXD_V4L2_PLUGIN_DIR " && exec \"$@\"";
    argv[n++] = g_plug;
    n = tr_tool_argv(&tr_suite, argv, n, path, "fxd-cam");
    while ((a = va_arg(ap, const char *)) != NULL && n < MAX_ARGS + 22)
        argv[n++] = a;
    argv[n] = NULL;
    return tr_spawn(argv, in ? in : "/dev/null", P("stdout.txt"), P("stderr.txt"));
}

static pid_t spawn_cam(const char *first, ...)
{
    va_list ap;
    pid_t pid;
    (void)first; /* always NULL-led: keeps the variadic form */
    va_start(ap, first);
    pid = spawn_cam_v(NULL, ap);
    va_end(ap);
    return pid;
}

/* The same with stdin from the file `in`. */
static pid_t spawn_cam_in(const char *in, ...)
{
    va_list ap;
    pid_t pid;
    va_start(ap, in);
    pid = spawn_cam_v(in, ap);
    va_end(ap);
    return pid;
}

#define RUN_CAM(...) wait_status(spawn_cam(NULL, __VA_ARGS__, (const char *)NULL))

/* A fake device file: header lines after the magic. */
static const char *make_dev(const char *name, const char *fmt, ...)
{
    const char *path = P(name);
    FILE *fp = fopen(path, "wb");
    va_list ap;
    assert_non_null(fp);
    fputs("FXDFAKE\n", fp);
    va_start(ap, fmt);
    vfprintf(fp, fmt, ap);
    va_end(ap);
    fputc('\n', fp);
    assert_int_equal(fclose(fp), 0);
    return path;
}

/* ---- Y4M comparison ---------------------------------------------------------- */

typedef struct frames {
    fxd_y4m_header hdr;
    size_t frame_bytes;
    unsigned n;
    uint8_t *data;
    size_t tail;  /* bytes after the last whole frame */
} frames;

static void read_frames(const char *path, frames *f)
{
    FILE *fp = fopen(path, "rb");
    fxd_y4m_reader r;
    int st;
    memset(f, 0, sizeof *f);
    assert_non_null(fp);
    assert_int_equal(fxd_y4m_reader_open(&r, fp), FXD_OK);
    f->hdr = r.hdr;
    f->frame_bytes = r.frame_bytes;
    for (;;) {
        f->data = realloc(f->data, (f->n + 1) * f->frame_bytes);
        assert_non_null(f->data);
        st = fxd_y4m_read_frame(&r, f->data + f->n * f->frame_bytes);
        if (st != FXD_OK)
            break;
        f->n++;
    }
    if (st == FXD_E_TRUNCATED)
        f->tail = 1;
    else
        assert_int_equal(st, FXD_E_EOF);
    fclose(fp);
}

/* Every frame k of `out` equals frame k mod N of `ref`. */
static void check_frames(const char *out, const char *ref, unsigned expect_n)
{
    frames a, b;
    unsigned k;
    read_frames(out, &a);
    read_frames(ref, &b);
    assert_int_equal(a.tail, 0);
    if (expect_n)
        assert_int_equal(a.n, expect_n);
    assert_true(a.n > 0);
    assert_int_equal(a.hdr.width, b.hdr.width);
    assert_int_equal(a.hdr.height, b.hdr.height);
    assert_int_equal(a.hdr.chroma, b.hdr.chroma);
    assert_int_equal(a.frame_bytes, b.frame_bytes);
    for (k = 0; k < a.n; k++) {
        if (memcmp(a.data + k * a.frame_bytes, b.data + (k % b.n) * b.frame_bytes,
                   a.frame_bytes) != 0)
            fail_msg("%s frame %u differs from %s frame %u", out, k, ref, k % b.n);
    }
    free(a.data);
    free(b.data);
}

/* Numbers of the summary line. */
typedef struct summary {
    unsigned long captured, written, tool, driver, seq0, seq1;
} summary;

static void read_summary(summary *s)
{
    size_t n = 0;
    uint8_t *t = slurp(P("stderr.txt"), &n);
    char *z, *p;
    memset(s, 0, sizeof *s);
    assert_non_null(t);
    z = malloc(n + 1);
    memcpy(z, t, n);
    z[n] = 0;
    p = strstr(z, "frames captured");
    assert_non_null(p);
    while (p > z && p[-1] != '\n')
        p--;
    if (sscanf(p, "fxd-cam: %lu frames captured, %lu written, %lu dropped by the tool, %lu lost "
               "by the driver (sequence %lu..%lu)", &s->captured, &s->written, &s->tool,
               &s->driver, &s->seq0, &s->seq1) != 6)
        fail_msg("summary not parsed: %s", p);
    free(z);
    free(t);
}

#define SKIP_IF_NEEDED() do { if (g_skip[0]) { skip(); } } while (0)

/* ---- Tests --------------------------------------------------------------------- */

static void test_native_nv12(void **state)
{
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("nv12.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s", P("src.y4m"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("nv12.dev"), "-o", P("o1.y4m"),
                             "--frames", "12"), 0);
    assert_true(err_has("NV12 (native)"));
    check_frames(P("o1.y4m"), P("ref.y4m"), 12);
    /* Two threads: the same bytes. */
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("nv12.dev"), "-o", P("o1t.y4m"),
                             "--frames", "7", "--threads", "2", "--buffers", "3"), 0);
    check_frames(P("o1t.y4m"), P("ref.y4m"), 7);
    /* An NV12-only device: libv4l2 lists only its conversions (YU12, RGB);
     * fxd-cam finds the NV12 with conversion disabled and streams it. */
    make_dev("nv12only.dev", "formats=NV12\nsize=192x144\ny4m=%s", P("src.y4m"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("nv12only.dev"), "-o", P("o1n.y4m"),
                             "--frames", "5"), 0);
    assert_true(err_has("NV12 (native)"));
    check_frames(P("o1n.y4m"), P("ref.y4m"), 5);
}

static void test_native_grey(void **state)
{
    frames f;
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("grey.dev", "formats=GREY\nsize=192x144\ny4m=%s", P("gsrc.y4m"));
    assert_int_equal(RUN_CAM("-m", P("g.fxdmap"), "-d", P("grey.dev"), "-o", P("o2.y4m"),
                             "--frames", "6"), 0);
    assert_true(err_has("GREY (native)"));
    check_frames(P("o2.y4m"), P("refg.y4m"), 6);
    /* A pixel with no source (a 150-degree view of a 120-degree lens: the
     * corners) is video-range black, Y 16, as fxd-apply fills Cmono. */
    assert_int_equal(run_tool("fxd-map", "--src", "192x144", "--fov", "120", "--out", "160x120",
                              "--hfov", "150", "-o", P("gw.fxdmap"), (char *)NULL), 0);
    assert_int_equal(run_tool("fxd-apply", "-m", P("gw.fxdmap"), "-i", P("gsrc.y4m"), "-o",
                              P("refgw.y4m"), (char *)NULL), 0);
    assert_int_equal(RUN_CAM("-m", P("gw.fxdmap"), "-d", P("grey.dev"), "-o", P("o2w.y4m"),
                             "--frames", "3"), 0);
    check_frames(P("o2w.y4m"), P("refgw.y4m"), 3);
    read_frames(P("o2w.y4m"), &f);
    assert_int_equal(f.hdr.chroma, FXD_Y4M_MONO);
    assert_int_equal(f.data[0], 16);
    free(f.data);
}

static void test_converted_yuyv(void **state)
{
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("yuyv.dev", "formats=YUYV\nsize=192x144\ny4m=%s", P("src.y4m"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("yuyv.dev"), "-o", P("o3.y4m"),
                             "--frames", "8"), 0);
    assert_true(err_has("YU12 (converted by libv4l2 from YUYV)"));
    check_frames(P("o3.y4m"), P("ref.y4m"), 8);
    /* A map without chroma on a YUYV device: the Y plane of YU12. */
    assert_int_equal(RUN_CAM("-m", P("g.fxdmap"), "-d", P("yuyv.dev"), "-o", P("o3g.y4m"),
                             "--frames", "5"), 0);
    check_frames(P("o3g.y4m"), P("refg.y4m"), 5);
    /* --format grey on a device without GREY: refused (4). */
    assert_int_equal(RUN_CAM("-m", P("g.fxdmap"), "-d", P("yuyv.dev"), "-o", P("x.y4m"),
                             "--format", "grey"), 4);
}

static void test_drops_add_up(void **state)
{
    summary s;
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("gap.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s\ngap_at=3 gap=2", P("src.y4m"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("gap.dev"), "-o", P("o4.y4m"),
                             "--frames", "10"), 0);
    read_summary(&s);
    assert_int_equal(s.written, 10);
    assert_int_equal(s.captured, s.written + s.tool);
    assert_int_equal(s.driver, 2);
    assert_int_equal(s.seq1 - s.seq0 + 1, s.captured + s.driver);
    check_frames(P("o4.y4m"), P("ref.y4m"), 10);

    /* --drop-late on a device that always has the next frame ready: tool
     * drops, and the numbers still add up. */
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("gap.dev"), "-o", P("o4d.y4m"),
                             "--frames", "5", "--drop-late"), 0);
    read_summary(&s);
    assert_int_equal(s.written, 5);
    assert_true(s.tool > 0);
    assert_int_equal(s.captured, s.written + s.tool);
    assert_int_equal(s.seq1 - s.seq0 + 1, s.captured + s.driver);
}

static void test_size_mismatch(void **state)
{
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("small.dev", "formats=NV12\nsize=160x120\ny4m=%s", P("small.y4m"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("small.dev"), "-o", P("o5.y4m")), 4);
    assert_true(err_has("delivers 160x120"));
    assert_true(err_has("expects 192x144"));
    assert_true(access(P("o5.y4m"), F_OK) != 0);
}

static void test_device_vanishes(void **state)
{
    frames f;
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("fail.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s\nfail_at=6 errno=19",
             P("src.y4m"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("fail.dev"), "-o", P("o6.y4m"),
                             "--frames", "100"), 7);
    assert_true(err_has("device failed or vanished"));
    assert_true(err_has("No such device"));
    assert_true(err_has("6 whole frames written"));
    check_frames(P("o6.y4m"), P("ref.y4m"), 6);
    /* EIO from DQBUF: the same exit status. */
    make_dev("eio.dev", "formats=NV12\nsize=192x144\ny4m=%s\nfail_at=2 errno=5", P("src.y4m"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("eio.dev"), "-o", "-"), 7);
    read_frames(P("stdout.txt"), &f);
    assert_int_equal(f.n, 2);
    assert_int_equal(f.tail, 0);
    free(f.data);
}

static void test_stall_timeout(void **state)
{
    struct timespec t0, t1;
    double dt;
    /* 250 ms natively; under a runner an emulated frame can take longer
     * than that between two dequeues, so the deadline is scaled. */
    int ms = 250 * g_slow;
    char arg[16], msg[64];
    (void)state;
    SKIP_IF_NEEDED();
    snprintf(arg, sizeof arg, "%d", ms);
    snprintf(msg, sizeof msg, "device stalled: no frame for %d ms", ms);
    make_dev("stall.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s\nstall_at=3", P("src.y4m"));
    clock_gettime(CLOCK_MONOTONIC, &t0);
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("stall.dev"), "-o", P("o7.y4m"),
                             "--timeout", arg), 8);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    dt = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    assert_true(dt >= ms / 1000.0);
    assert_true(err_has(msg));
    check_frames(P("o7.y4m"), P("ref.y4m"), 3);
}

static void test_sigint_whole_frames(void **state)
{
    pid_t pid;
    int i, rc;
    summary s;
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("live.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s\ninterval_us=10000",
             P("src.y4m"));
    pid = spawn_cam(NULL, "-m", P("m.fxdmap"), "-d", P("live.dev"), "-o", P("o8.y4m"),
                    "--status", (const char *)NULL);
    assert_true(pid > 0);
    /* Wait for the stream to run (a status line), then interrupt it. */
    for (i = 0; i < 300 * g_slow; i++) {
        struct timespec ts = { 0, 10000000L };
        nanosleep(&ts, NULL);
        if (i > 30 && file_contains(P("stderr.txt"), "fps, drops"))
            break;
    }
    kill(pid, SIGINT);
    rc = wait_status(pid);
    assert_int_equal(rc, 0);
    assert_true(err_has("stopped by SIGINT"));
    read_summary(&s);
    assert_true(s.written > 0);
    check_frames(P("o8.y4m"), P("ref.y4m"), (unsigned)s.written);
}

static void test_snapshot_pgm(void **state)
{
    fxd_host_image img;
    frames f;
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("snap.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s", P("src.y4m"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("snap.dev"), "-o", P("snap.pgm"),
                             "--frames", "3"), 0);
    assert_int_equal(fxd_image_load(P("snap.pgm"), &img), FXD_OK);
    assert_int_equal(img.fmt, FXD_PIX_GRAY8);
    assert_int_equal(img.width, 160);
    assert_int_equal(img.height, 120);
    /* The last frame's luma: frame 2 of the reference. */
    read_frames(P("ref.y4m"), &f);
    assert_memory_equal(img.data, f.data + 2 * f.frame_bytes, 160u * 120u);
    free(f.data);
    fxd_host_image_free(&img);
}

static void test_not_a_device(void **state)
{
    (void)state;
    SKIP_IF_NEEDED();
    assert_int_equal(RUN_CAM("--help"), 0);
    assert_true(file_has(P("stdout.txt"), "EXIT CODES"));
    assert_true(file_has(P("stdout.txt"), "8  capture device stalled"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("src.y4m"), "-o", P("o9.y4m")), 3);
    if (tr_suite.nrunner == 0) {
        assert_true(err_has("not a V4L2 device"));
    } else {
        /* The file is no fake device, so libv4l2 passes VIDIOC_QUERYCAP to
         * the kernel: qemu-user has no V4L2 ioctls and answers ENOSYS
         * itself where the kernel answers ENOTTY ("not a V4L2 device"). */
        print_message("test_not_a_device: under FXD_RUNNER=%s VIDIOC_QUERYCAP on a regular "
                      "file fails with qemu-user's ENOSYS, not the kernel's ENOTTY: checking "
                      "exit 3 and that errno's message instead of 'not a V4L2 device'\n",
                      tr_suite.runner[0]);
        assert_true(err_has("cannot open: Function not implemented"));
    }
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("missing"), "-o", P("o9.y4m")), 3);
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "--buffers", "1"), 1);
}

/* ---- Output device (tests/v4l2fake/fake_output.c) ------------------------------ */

/* The frames the fake output recorded: "FXDREC seq=S ts=SEC.USEC flags=F
 * bytes=N\n" then N bytes each. */
typedef struct records {
    unsigned n;
    uint32_t seq[256];
    long long ts_sec[256];
    unsigned long flags[256];
    size_t bytes;           /* of every frame (they are all one size) */
    uint8_t *data;          /* n * bytes */
} records;

static void read_records(const char *path, records *r)
{
    size_t len = 0, p = 0;
    uint8_t *t = slurp(path, &len);
    memset(r, 0, sizeof *r);
    assert_non_null(t);
    r->data = malloc(len + 1);
    assert_non_null(r->data);
    while (p < len) {
        char line[160];
        const uint8_t *nl = memchr(t + p, '\n', len - p);
        size_t l = nl ? (size_t)(nl - (t + p)) : 0;
        unsigned long seq, flags, bytes;
        long long sec;
        long usec;
        assert_non_null(nl);
        assert_true(l < sizeof line);
        memcpy(line, t + p, l);
        line[l] = 0;
        if (sscanf(line, "FXDREC seq=%lu ts=%lld.%ld flags=%lu bytes=%lu", &seq, &sec, &usec,
                   &flags, &bytes) != 5)
            fail_msg("bad record line '%s'", line);
        p += l + 1;
        assert_true(p + bytes <= len);
        assert_true(r->n < 256);
        if (r->n == 0)
            r->bytes = bytes;
        assert_int_equal(bytes, r->bytes);
        memcpy(r->data + (size_t)r->n * bytes, t + p, bytes);
        r->seq[r->n] = (uint32_t)seq;
        r->ts_sec[r->n] = sec;
        r->flags[r->n] = flags;
        r->n++;
        p += bytes;
    }
    free(t);
}

/* Packed NV12 (W x H) to packed I420 in place of `out`. */
static void nv12_packed_to_i420(const uint8_t *in, unsigned W, unsigned H, uint8_t *out)
{
    unsigned cw = (W + 1) / 2, ch = (H + 1) / 2, i;
    memcpy(out, in, (size_t)W * H);
    for (i = 0; i < cw * ch; i++) {
        out[(size_t)W * H + i] = in[(size_t)W * H + 2 * i];
        out[(size_t)W * H + cw * ch + i] = in[(size_t)W * H + 2 * i + 1];
    }
}

/* Sequence number of the k-th frame of a device with gap_at=3 gap=2, and back. */
static uint32_t gap_seq(unsigned k)
{
    return k >= 3 ? k + 2u : k;
}

static unsigned gap_index(uint32_t seq)
{
    return seq >= 5 ? seq - 2u : seq;
}

/* Every recorded frame equals reference frame (delivered index mod N) of
 * `ref`; nv12: the records are NV12. The sequence numbers are the
 * capture's (gap device: gap_seq). */
static void check_records(const records *r, const char *ref, int nv12, int gap)
{
    frames b;
    unsigned k;
    uint8_t *tmp;
    read_frames(ref, &b);
    assert_int_equal(r->bytes, b.frame_bytes);
    tmp = malloc(b.frame_bytes);
    assert_non_null(tmp);
    for (k = 0; k < r->n; k++) {
        const uint8_t *rec = r->data + (size_t)k * r->bytes;
        unsigned idx = gap ? gap_index(r->seq[k]) : r->seq[k];
        if (k > 0)
            assert_true(r->seq[k] > r->seq[k - 1]);
        assert_true(r->ts_sec[k] > 0);                           /* the capture time */
        assert_true((r->flags[k] & 0xE000u) == 0x4000u);         /* TIMESTAMP_COPY */
        if (nv12) {
            nv12_packed_to_i420(rec, b.hdr.width, b.hdr.height, tmp);
            rec = tmp;
        }
        if (memcmp(rec, b.data + (size_t)(idx % b.n) * b.frame_bytes, b.frame_bytes) != 0)
            fail_msg("output frame %u (sequence %u) differs from %s frame %u", k,
                     (unsigned)r->seq[k], ref, idx % b.n);
    }
    free(tmp);
    free(b.data);
}

/* A fake output device file: its header lines after the magic. */
static const char *make_out(const char *name, const char *fmt, ...)
{
    const char *path = P(name);
    FILE *fp = fopen(path, "wb");
    va_list ap;
    assert_non_null(fp);
    fputs("FXDOUT\n", fp);
    va_start(ap, fmt);
    vfprintf(fp, fmt, ap);
    va_end(ap);
    fputc('\n', fp);
    assert_int_equal(fclose(fp), 0);
    return path;
}

static const char *v4l2_arg(const char *path)
{
    static char buf[4][PATH_LEN + 8];
    static unsigned i;
    char *b = buf[i++ % 4];
    snprintf(b, PATH_LEN + 8, "v4l2:%s", path);
    return b;
}

static void test_output_device(void **state)
{
    records r;
    summary s;
    unsigned k;
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("ogap.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s\ngap_at=3 gap=2", P("src.y4m"));
    make_out("out1.dev", "record=%s", P("rec1.bin"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("ogap.dev"), "-o",
                             v4l2_arg(P("out1.dev")), "--frames", "10"), 0);
    assert_true(err_has("output "));
    assert_true(err_has("(fxdewarp fake output, fxdfakeout): 160x120 NV12"));
    assert_true(err_has("10 frames queued to"));
    read_summary(&s);
    read_records(P("rec1.bin"), &r);
    /* frames in = out + counted drops; the sequence numbers carried through */
    assert_int_equal(r.n, s.written);
    assert_int_equal(s.captured, s.written + s.tool);
    assert_int_equal(r.n, 10);
    assert_int_equal(s.driver, 2);
    for (k = 0; k < r.n; k++)
        assert_int_equal(r.seq[k], gap_seq(k));
    check_records(&r, P("ref.y4m"), 1, 1);
    free(r.data);
}

static void test_output_device_formats(void **state)
{
    records r;
    summary s;
    (void)state;
    SKIP_IF_NEEDED();
    /* A loopback-style node (capture and output capabilities), rows padded,
     * two threads, three buffers: the same frames. */
    make_dev("o2.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s", P("src.y4m"));
    make_out("out2.dev", "caps=loopback pad=32 record=%s", P("rec2.bin"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("o2.dev"), "-o",
                             v4l2_arg(P("out2.dev")), "--frames", "7", "--threads", "2",
                             "--buffers", "3"), 0);
    read_records(P("rec2.bin"), &r);
    assert_int_equal(r.n, 7);
    check_records(&r, P("ref.y4m"), 1, 0);
    free(r.data);
    /* YUYV converted by libv4l2: YU12 to the output. */
    make_dev("o3.dev", "formats=YUYV\nsize=192x144\ny4m=%s", P("src.y4m"));
    make_out("out3.dev", "record=%s", P("rec3.bin"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("o3.dev"), "-o",
                             v4l2_arg(P("out3.dev")), "--frames", "6"), 0);
    assert_true(err_has("160x120 YU12"));
    read_records(P("rec3.bin"), &r);
    assert_int_equal(r.n, 6);
    check_records(&r, P("ref.y4m"), 0, 0);
    free(r.data);
    /* A gray map: GREY. */
    make_dev("o4.dev", "formats=GREY\nsize=192x144\ny4m=%s", P("gsrc.y4m"));
    make_out("out4.dev", "pad=6 record=%s", P("rec4.bin"));
    assert_int_equal(RUN_CAM("-m", P("g.fxdmap"), "-d", P("o4.dev"), "-o",
                             v4l2_arg(P("out4.dev")), "--frames", "5"), 0);
    assert_true(err_has("160x120 GREY"));
    read_records(P("rec4.bin"), &r);
    assert_int_equal(r.n, 5);
    check_records(&r, P("refg.y4m"), 0, 0);
    free(r.data);
    /* --drop-late: frames in = frames out + tool drops, each output frame
     * the dewarp of the frame its sequence number names. */
    make_dev("o5.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s\ngap_at=3 gap=2", P("src.y4m"));
    make_out("out5.dev", "record=%s", P("rec5.bin"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("o5.dev"), "-o",
                             v4l2_arg(P("out5.dev")), "--frames", "6", "--drop-late"), 0);
    read_summary(&s);
    read_records(P("rec5.bin"), &r);
    assert_int_equal(r.n, 6);
    assert_int_equal(s.written, 6);
    assert_true(s.tool > 0);
    assert_int_equal(s.captured, r.n + s.tool);
    assert_int_equal(s.seq1 - s.seq0 + 1, s.captured + s.driver);
    check_records(&r, P("ref.y4m"), 1, 1);
    free(r.data);
}

static void test_output_device_errors(void **state)
{
    records r;
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("o6.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s", P("src.y4m"));
    /* QBUF fails mid-stream: exit 5, the frames before it were delivered. */
    make_out("out6.dev", "fail_at=3 errno=5 record=%s", P("rec6.bin"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("o6.dev"), "-o",
                             v4l2_arg(P("out6.dev")), "--frames", "10"), 5);
    assert_true(err_has("output device failed: VIDIOC_QBUF: Input/output error"));
    read_records(P("rec6.bin"), &r);
    assert_int_equal(r.n, 3);
    free(r.data);
    /* A node of another size only: refused before streaming (5). */
    make_out("out7.dev", "size=320x240 record=%s", P("rec7.bin"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("o6.dev"), "-o",
                             v4l2_arg(P("out7.dev")), "--frames", "3"), 5);
    assert_true(err_has("does not take 160x120 NV12 (it offers 320x240 NV12)"));
    assert_true(access(P("rec7.bin"), F_OK) != 0);
    /* A capture device as the output: not an output device (5). */
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("o6.dev"), "-o",
                             v4l2_arg(P("o6.dev")), "--frames", "3"), 5);
    assert_true(err_has("not a streaming video output device"));
    /* A plain file as the output device: no V4L2 device (5). */
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("o6.dev"), "-o",
                             v4l2_arg(P("src.y4m")), "--frames", "3"), 5);
    assert_true(err_has("cannot open the output device"));
}

/* ---- Native packed 4:2:2 ---------------------------------------------------------- */

/* The frames of `y4m` (4:2:0) as the fake device streams them in YUYV or
 * UYVY (each chroma row on both luma rows), raw, into `out`. */
static void y4m_to_packed422(const char *y4m, int uyvy, const char *out)
{
    frames f;
    FILE *fp;
    unsigned k, x, y, W, H, cw;
    uint8_t *row;
    read_frames(y4m, &f);
    W = f.hdr.width;
    H = f.hdr.height;
    cw = (W + 1) / 2;
    row = malloc(4u * cw);
    fp = fopen(out, "wb");
    assert_non_null(row);
    assert_non_null(fp);
    for (k = 0; k < f.n; k++) {
        const uint8_t *Y = f.data + (size_t)k * f.frame_bytes, *U = Y + W * H,
                      *V = U + cw * ((H + 1) / 2);
        for (y = 0; y < H; y++) {
            for (x = 0; x < cw; x++) {
                uint8_t y0 = Y[y * W + 2 * x], y1 = Y[y * W + (2 * x + 1 < W ? 2 * x + 1 : 2 * x)];
                uint8_t u = U[(y / 2) * cw + x], v = V[(y / 2) * cw + x];
                uint8_t *m = row + 4 * x;
                m[0] = uyvy ? u : y0;
                m[1] = uyvy ? y0 : u;
                m[2] = uyvy ? v : y1;
                m[3] = uyvy ? y1 : v;
            }
            assert_int_equal(fwrite(row, 1, 4u * cw, fp), 4u * cw);
        }
    }
    assert_int_equal(fclose(fp), 0);
    free(row);
    free(f.data);
}

/* Raw frames of `out` (frame_bytes each) equal frames k mod N of `ref`. */
static void check_raw(const char *out, const char *ref, size_t frame_bytes, unsigned expect_n)
{
    size_t na = 0, nb = 0;
    uint8_t *a = slurp(out, &na), *b = slurp(ref, &nb);
    unsigned k, n;
    assert_non_null(a);
    assert_non_null(b);
    assert_int_equal(na % frame_bytes, 0);
    assert_int_equal(nb % frame_bytes, 0);
    n = (unsigned)(na / frame_bytes);
    assert_int_equal(n, expect_n);
    for (k = 0; k < n; k++)
        if (memcmp(a + (size_t)k * frame_bytes, b + (size_t)(k % (nb / frame_bytes)) * frame_bytes,
                   frame_bytes) != 0)
            fail_msg("%s frame %u differs from %s", out, k, ref);
    free(a);
    free(b);
}

static void test_native_yuyv(void **state)
{
    records r;
    size_t fb = 160u * 120u * 2u;
    unsigned k;
    (void)state;
    SKIP_IF_NEEDED();
    y4m_to_packed422(P("src.y4m"), 0, P("src.yuyv"));
    y4m_to_packed422(P("src.y4m"), 1, P("src.uyvy"));
    assert_int_equal(run_tool("fxd-apply", "-m", P("m422.fxdmap"), "--src-format", "yuyv", "-i",
                              P("src.yuyv"), "-o", P("ref422.yuyv"), (char *)NULL), 0);
    assert_int_equal(run_tool("fxd-apply", "-m", P("m422.fxdmap"), "--src-format", "uyvy", "-i",
                              P("src.uyvy"), "-o", P("ref422.uyvy"), (char *)NULL), 0);
    /* The device's own YUYV, remapped natively: raw frames out. */
    make_dev("y422.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s", P("src.y4m"));
    assert_int_equal(RUN_CAM("-m", P("m422.fxdmap"), "-d", P("y422.dev"), "-o", P("o422.yuyv"),
                             "--frames", "7", "--threads", "2"), 0);
    assert_true(err_has("192x144 YUYV (native) -> 160x120 4:2:2, 2 threads"));
    check_raw(P("o422.yuyv"), P("ref422.yuyv"), fb, 7);
    /* UYVY likewise, to an output device in UYVY. */
    make_dev("u422.dev", "formats=UYVY,NV12\nsize=192x144\ny4m=%s", P("src.y4m"));
    make_out("out422.dev", "pad=8 record=%s", P("rec422.bin"));
    assert_int_equal(RUN_CAM("-m", P("m422.fxdmap"), "-d", P("u422.dev"), "-o",
                             v4l2_arg(P("out422.dev")), "--frames", "6"), 0);
    assert_true(err_has("192x144 UYVY (native) -> 160x120 4:2:2"));
    assert_true(err_has("160x120 UYVY, 4 buffers"));
    read_records(P("rec422.bin"), &r);
    assert_int_equal(r.n, 6);
    assert_int_equal(r.bytes, fb);
    {
        uint8_t *ref = slurp(P("ref422.uyvy"), NULL);
        assert_non_null(ref);
        for (k = 0; k < r.n; k++) {
            assert_int_equal(r.seq[k], k);
            assert_memory_equal(r.data + (size_t)k * fb, ref + (size_t)(k % 5) * fb, fb);
        }
        free(ref);
    }
    free(r.data);
    /* A 4:2:2 map on a device without packed 4:2:2 of its own, a 4:2:0 map
     * on YUYV frames asked for: refused (4). */
    make_dev("n422.dev", "formats=NV12,YU12\nsize=192x144\ny4m=%s", P("src.y4m"));
    assert_int_equal(RUN_CAM("-m", P("m422.fxdmap"), "-d", P("n422.dev"), "-o", P("x.yuyv")), 4);
    assert_true(err_has("has no YUYV or UYVY of its own"));
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("y422.dev"), "-o", P("x.y4m"),
                             "--format", "yuyv"), 4);
    assert_true(err_has("YUYV frames need a map with 4:2:2 chroma"));
}

/* ---- Snapshots ------------------------------------------------------------------ */

static uint8_t clip(int v)
{
    return (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
}

/* The documented conversion of a snapshot: BT.601 video range, each chroma
 * sample over its 2x2 block. */
static void check_ppm_of(const char *ppm, const uint8_t *i420, unsigned W, unsigned H)
{
    fxd_host_image img;
    unsigned x, y, cw = (W + 1) / 2, ch = (H + 1) / 2;
    assert_int_equal(fxd_image_load(ppm, &img), FXD_OK);
    assert_int_equal(img.fmt, FXD_PIX_RGB24);
    assert_int_equal(img.width, W);
    assert_int_equal(img.height, H);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            int c = 298 * (i420[y * W + x] - 16);
            int d = i420[W * H + (y / 2) * cw + x / 2] - 128;
            int e = i420[W * H + cw * ch + (y / 2) * cw + x / 2] - 128;
            const uint8_t *p = img.data + y * img.stride + 3 * x;
            if (p[0] != clip((c + 409 * e + 128) >> 8) ||
                p[1] != clip((c - 100 * d - 208 * e + 128) >> 8) ||
                p[2] != clip((c + 516 * d + 128) >> 8))
                fail_msg("%s pixel %u,%u", ppm, x, y);
        }
    fxd_host_image_free(&img);
}

static void test_snapshot_series(void **state)
{
    frames f;
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("ser.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s", P("src.y4m"));
    assert_int_equal(mkdir(P("snaps"), 0755), 0);
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("ser.dev"), "-o",
                             P("snaps/s%03d.ppm"), "--snapshot-every", "2", "--frames", "5"), 0);
    read_frames(P("ref.y4m"), &f);
    check_ppm_of(P("snaps/s000.ppm"), f.data, 160, 120);
    check_ppm_of(P("snaps/s002.ppm"), f.data + 2 * f.frame_bytes, 160, 120);
    check_ppm_of(P("snaps/s004.ppm"), f.data + 4 * f.frame_bytes, 160, 120);
    assert_true(access(P("snaps/s001.ppm"), F_OK) != 0);
    assert_int_equal(tr_count_entries(P("snaps"), 1), 3); /* no temporaries left */
    /* One colour snapshot of the last frame. */
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("ser.dev"), "-o", P("last.ppm"),
                             "--frames", "4"), 0);
    check_ppm_of(P("last.ppm"), f.data + 3 * f.frame_bytes, 160, 120);
    free(f.data);
    /* Names and flags that do not go together. */
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("ser.dev"), "-o", P("x%d%d.ppm")), 1);
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("ser.dev"), "-o", P("x%s.ppm")), 1);
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("ser.dev"), "-o", P("x%d.y4m")), 1);
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "-d", P("ser.dev"), "-o", P("x.ppm"),
                             "--snapshot-every", "3"), 1);
}

/* ---- Live pan/tilt/zoom -------------------------------------------------------- */

/* Poll `path` until it holds `s`; 0 when it did within the limit. */
static int wait_for(const char *path, const char *s, pid_t pid)
{
    int i;
    for (i = 0; i < 3000 * g_slow; i++) {
        struct timespec ts = { 0, 10000000L };
        if (file_contains(path, s))
            return 0;
        if (pid > 0 && waitpid(pid, NULL, WNOHANG) == pid)
            return file_contains(path, s) ? 0 : -1;
        nanosleep(&ts, NULL);
    }
    return -1;
}

/* Poll stderr until a --status line ("N frames, F fps, drops ...") follows
 * the first `s` in it: the stream went on after that point. The output
 * file itself cannot be watched, it appears (atomically) only at the
 * end. 0 when it did within the limit. */
static int wait_status_after(const char *s, pid_t pid)
{
    int i, done = 0;
    for (i = 0; i < 3000 * g_slow && !done; i++) {
        struct timespec ts = { 0, 10000000L };
        char *t = tr_slurp(P("stderr.txt"), NULL);
        const char *p = t != NULL ? strstr(t, s) : NULL;
        done = p != NULL && strstr(p, "fps, drops") != NULL;
        free(t);
        if (!done && pid > 0 && waitpid(pid, NULL, WNOHANG) == pid)
            break;
        if (!done)
            nanosleep(&ts, NULL);
    }
    if (!done)
        fprintf(stderr, "  no status line after '%s' in %s\n", s, P("stderr.txt"));
    return done ? 0 : -1;
}

/* Frame number N of the stderr line "view pan P ... from frame N". */
static unsigned long view_from_frame(const char *view)
{
    size_t n = 0;
    uint8_t *t = slurp(P("stderr.txt"), &n);
    char *z, *p;
    unsigned long k = 0;
    assert_non_null(t);
    z = malloc(n + 1);
    assert_non_null(z);
    memcpy(z, t, n);
    z[n] = 0;
    p = strstr(z, view);
    if (p == NULL || (p = strstr(p, "from frame ")) == NULL ||
        sscanf(p, "from frame %lu", &k) != 1)
        fail_msg("no '%s ... from frame N' in stderr: %s", view, z);
    free(z);
    free(t);
    return k;
}

/* Every frame of `out` is, whole, the old or the new view's dewarp of its
 * input frame (k mod 5): old before frame `from`, new from it on. */
static void check_switch(const char *out, const char *ref_old, const char *ref_new,
                         unsigned long from)
{
    frames a, o, n;
    unsigned k;
    read_frames(out, &a);
    read_frames(ref_old, &o);
    read_frames(ref_new, &n);
    assert_int_equal(a.tail, 0);
    assert_int_equal(a.frame_bytes, o.frame_bytes);
    assert_int_equal(a.frame_bytes, n.frame_bytes);
    assert_true(from > 0);
    assert_true(a.n > from);
    for (k = 0; k < a.n; k++) {
        const uint8_t *f = a.data + (size_t)k * a.frame_bytes;
        int is_old = memcmp(f, o.data + (size_t)(k % o.n) * o.frame_bytes, a.frame_bytes) == 0;
        int is_new = memcmp(f, n.data + (size_t)(k % n.n) * n.frame_bytes, a.frame_bytes) == 0;
        if (!is_old && !is_new)
            fail_msg("frame %u is neither view's dewarp of its input: two maps mixed?", k);
        if (k < from && !is_old)
            fail_msg("frame %u is the new view before frame %lu", k, from);
        if (k >= from && !is_new)
            fail_msg("frame %u is not the new view (from frame %lu on)", k, from);
    }
    free(a.data);
    free(o.data);
    free(n.data);
}

static int open_fifo_writer(const char *path)
{
    int i, fd = -1;
    for (i = 0; i < 2000 * g_slow && fd < 0; i++) {
        struct timespec ts = { 0, 5000000L };
        fd = open(path, O_WRONLY | O_NONBLOCK);
        if (fd < 0)
            nanosleep(&ts, NULL);
    }
    return fd;
}

static void put(int fd, const char *s)
{
    assert_int_equal(write(fd, s, strlen(s)), (ssize_t)strlen(s));
}

static void test_ptz_fifo(void **state)
{
    pid_t pid;
    int fd, rc;
    summary s;
    unsigned long from;
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("ptz.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s\ninterval_us=10000",
             P("src.y4m"));
    assert_int_equal(mkfifo(P("ptz.fifo"), 0600), 0);
    pid = spawn_cam(NULL, "--lens", P("cam.fxdlens"), "--out", "160x120", "-d", P("ptz.dev"),
                    "-o", P("p1.y4m"), "--ptz", P("ptz.fifo"), "--threads", "2", "--status",
                    (const char *)NULL);
    assert_true(pid > 0);
    fd = open_fifo_writer(P("ptz.fifo"));
    assert_true(fd >= 0);
    /* The stream runs on the start view; then pan 10 degrees right. */
    assert_int_equal(wait_for(P("stderr.txt"), "fps, drops", pid), 0);
    put(fd, "pan 10\n");
    assert_int_equal(wait_for(P("stderr.txt"), "view pan 10 tilt 0 roll 0 hfov 90 from frame",
                              pid), 0);
    /* Bad commands are reported and ignored: the stream goes on. */
    put(fd, "bogus 3\nzoom 0\n");
    assert_int_equal(wait_for(P("stderr.txt"), "'zoom 0'", pid), 0);
    assert_int_equal(wait_for(P("stderr.txt"), ", rebuild ", pid), 0);
    /* more frames after the errors */
    assert_int_equal(wait_status_after("'zoom 0'", pid), 0);
    close(fd);
    kill(pid, SIGINT);
    rc = wait_status(pid);
    assert_int_equal(rc, 0);
    assert_true(err_has("ptz: line 2 'bogus 3': unknown command"));
    assert_true(err_has("ptz: line 3 'zoom 0': zoom 0: the factor must be"));
    assert_true(err_has("(status -42); ignored"));
    assert_true(err_has("(status -46); ignored"));
    assert_true(err_has("mesh rebuilt in "));
    assert_true(err_has("1 view change, mesh rebuild "));
    assert_true(err_has("2 bad commands ignored"));
    read_summary(&s);
    assert_int_equal(s.tool, 0);
    assert_int_equal(s.driver, 0);
    from = view_from_frame("view pan 10 tilt 0");
    check_switch(P("p1.y4m"), P("refp0.y4m"), P("refp10.y4m"), from);
}

static void test_ptz_stdin(void **state)
{
    pid_t pid;
    int rc;
    unsigned long from;
    FILE *fp;
    (void)state;
    SKIP_IF_NEEDED();
    make_dev("ptz2.dev", "formats=NV12,YUYV\nsize=192x144\ny4m=%s\ninterval_us=10000",
             P("src.y4m"));
    fp = fopen(P("cmds.txt"), "wb");
    assert_non_null(fp);
    fputs("# commands\n\nfly 3\npan 1 2\nset pan=10 tilt=-5\ntilt -90\n", fp);
    assert_int_equal(fclose(fp), 0);
    /* From stdin. */
    pid = spawn_cam_in(P("cmds.txt"), "--lens", P("cam.fxdlens"), "--out", "160x120", "-d",
                       P("ptz2.dev"), "-o", P("p2.y4m"), "--ptz", "-", "--status",
                       (const char *)NULL);
    assert_true(pid > 0);
    assert_int_equal(wait_for(P("stderr.txt"), "view pan 10 tilt -5 roll 0 hfov 90 from frame",
                              pid), 0);
    assert_int_equal(wait_for(P("stderr.txt"), "'tilt -90'", pid), 0);
    assert_int_equal(wait_status_after("'tilt -90'", pid), 0);
    kill(pid, SIGINT);
    rc = wait_status(pid);
    assert_int_equal(rc, 0);
    assert_true(err_has("ptz: line 3 'fly 3': unknown command"));
    assert_true(err_has("ptz: line 4 'pan 1 2': one number only"));
    assert_true(err_has("ptz: line 6 'tilt -90': tilt -95: the view would look beyond 90"));
    assert_true(err_has("3 bad commands ignored"));
    {
        summary s;
        read_summary(&s);
        assert_int_equal(s.tool, 0);   /* frame k is input frame k mod 5 */
        assert_int_equal(s.driver, 0);
    }
    from = view_from_frame("view pan 10 tilt -5");
    check_switch(P("p2.y4m"), P("refp0.y4m"), P("refp10t5.y4m"), from);
    /* Flags that do not go together. */
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "--lens", P("cam.fxdlens"), "--out",
                             "160x120"), 1);
    assert_int_equal(RUN_CAM("-m", P("m.fxdmap"), "--ptz", "-"), 1);
    assert_int_equal(RUN_CAM("--lens", P("cam.fxdlens"), "-d", P("ptz2.dev")), 1);
    assert_int_equal(RUN_CAM("--lens", P("cam.fxdlens"), "--out", "160x120", "--hfov", "60",
                             "--view-focal", "100"), 1);
    assert_int_equal(RUN_CAM("--lens", P("cam.fxdlens"), "--out", "160x120", "-d",
                             P("ptz2.dev"), "--ptz", P("missing.fifo")), 3);
}

/* ---- Setup --------------------------------------------------------------------- */

static int copy_file(const char *from, const char *to)
{
    size_t n;
    uint8_t *b = slurp(from, &n);
    int r;
    if (b == NULL)
        return -1;
    r = fxd_file_write_atomic(to, b, n) == FXD_OK ? 0 : -1;
    free(b);
    return r;
}

static int setup(void **state)
{
    char fake[PATH_LEN - 128], dst[PATH_LEN];
    const char *fb = getenv("FXD_V4L2FAKE");
    struct stat st;
    char *s;
    (void)state;

    if (tr_suite_setup("fxd_test_cam") != 0)
        return -1;
    if (tr_suite.bin == NULL)
        tr_suite.bin = "build/bin";
    g_slow = tr_slowdown(&tr_suite);
    if (geteuid() != 0) {
        snprintf(g_skip, sizeof g_skip, "needs root: the fake device's libv4l2 plugin is "
                 "bind-mounted over %s in a private mount namespace (unshare -m)",
                 FXD_V4L2_PLUGIN_DIR);
        goto skipped;
    }
    if (stat(FXD_V4L2_PLUGIN_DIR, &st) != 0 || !S_ISDIR(st.st_mode)) {
        snprintf(g_skip, sizeof g_skip, "libv4l2's plugin directory %s does not exist",
                 FXD_V4L2_PLUGIN_DIR);
        goto skipped;
    }
    if (fb != NULL)
        snprintf(fake, sizeof fake, "%.800s", fb);
    else
        snprintf(fake, sizeof fake, "%.800s/../tests/v4l2fake/fake_capture.so", tr_suite.bin);
    if (access(fake, R_OK) != 0) {
        snprintf(g_skip, sizeof g_skip, "the fake capture plugin %s was not built", fake);
        goto skipped;
    }
    snprintf(g_plug, sizeof g_plug, "%s/plugins", tr_suite.dir);
    if (mkdir(g_plug, 0755) != 0)
        return -1;
    snprintf(dst, sizeof dst, "%s/fake_capture.so", g_plug);
    if (copy_file(fake, dst) != 0)
        return -1;
    {
        /* The output fake sits beside the capture fake. */
        char outfake[PATH_LEN];
        const char *slash = strrchr(fake, '/');
        snprintf(outfake, sizeof outfake, "%.*s/fake_output.so",
                 slash ? (int)(slash - fake) : 1, slash ? fake : ".");
        snprintf(dst, sizeof dst, "%s/fake_output.so", g_plug);
        if (access(outfake, R_OK) != 0) {
            snprintf(g_skip, sizeof g_skip, "the fake output plugin %s was not built", outfake);
            goto skipped;
        }
        if (copy_file(outfake, dst) != 0)
            return -1;
    }
    snprintf(dst, sizeof dst, "%s/libv4l-mplane.so", g_plug);
    (void)copy_file(FXD_V4L2_PLUGIN_DIR "/libv4l-mplane.so", dst); /* keep the system's plugin */
    {
        const char *argv[] = { "unshare", "-m", "sh", "-c",
                               "mount --bind \"$0\" " FXD_V4L2_PLUGIN_DIR, g_plug, NULL };
        if (wait_status(spawn(argv, NULL)) != 0) {
            snprintf(g_skip, sizeof g_skip, "unshare -m / mount --bind does not work here "
                     "(a container without CAP_SYS_ADMIN?)");
            goto skipped;
        }
    }

    /* Frames and maps: a 192x144 fisheye (C420mpeg2 and mono), views of it,
     * and the references fxd-apply makes from the same frames. */
    if (run_tool("fxd-map", "render", "--y4m", P("src.y4m"), "--frames", "5", "--chroma",
                 "mpeg2", "--src", "192x144", "--fov", "180", "--ss", "1", (char *)NULL) != 0 ||
        run_tool("fxd-map", "render", "--y4m", P("gsrc.y4m"), "--frames", "5", "--chroma",
                 "mono", "--src", "192x144", "--fov", "180", "--ss", "1", (char *)NULL) != 0 ||
        run_tool("fxd-map", "render", "--y4m", P("small.y4m"), "--frames", "2", "--src",
                 "160x120", "--fov", "180", "--ss", "1", (char *)NULL) != 0 ||
        run_tool("fxd-map", "--src", "192x144", "--fov", "180", "--out", "160x120", "--chroma",
                 "mpeg2", "-o", P("m.fxdmap"), (char *)NULL) != 0 ||
        run_tool("fxd-map", "--src", "192x144", "--fov", "180", "--out", "160x120", "-o",
                 P("g.fxdmap"), (char *)NULL) != 0 ||
        run_tool("fxd-map", "--src", "192x144", "--fov", "180", "--out", "160x120", "--chroma",
                 "422", "-o", P("m422.fxdmap"), (char *)NULL) != 0 ||
        run_tool("fxd-apply", "-m", P("m.fxdmap"), "-i", P("src.y4m"), "-o", P("ref.y4m"),
                 (char *)NULL) != 0 ||
        run_tool("fxd-apply", "-m", P("g.fxdmap"), "-i", P("gsrc.y4m"), "-o", P("refg.y4m"),
                 (char *)NULL) != 0 ||
        /* The live view's lens, and the mesh maps fxd-map makes of its views */
        run_tool("fxd-map", "lens", "write", "--src", "192x144", "--fov", "180", "-o",
                 P("cam.fxdlens"), (char *)NULL) != 0 ||
        run_tool("fxd-map", "gen", "--lens", P("cam.fxdlens"), "--out", "160x120", "--kind",
                 "mesh", "--chroma", "mpeg2", "-o", P("p0.fxdmap"), (char *)NULL) != 0 ||
        run_tool("fxd-map", "gen", "--lens", P("cam.fxdlens"), "--out", "160x120", "--kind",
                 "mesh", "--chroma", "mpeg2", "--pan", "10", "-o", P("p10.fxdmap"),
                 (char *)NULL) != 0 ||
        run_tool("fxd-map", "gen", "--lens", P("cam.fxdlens"), "--out", "160x120", "--kind",
                 "mesh", "--chroma", "mpeg2", "--pan", "10", "--tilt", "-5", "-o",
                 P("p10t5.fxdmap"), (char *)NULL) != 0 ||
        run_tool("fxd-apply", "-m", P("p0.fxdmap"), "-i", P("src.y4m"), "-o", P("refp0.y4m"),
                 (char *)NULL) != 0 ||
        run_tool("fxd-apply", "-m", P("p10.fxdmap"), "-i", P("src.y4m"), "-o", P("refp10.y4m"),
                 (char *)NULL) != 0 ||
        run_tool("fxd-apply", "-m", P("p10t5.fxdmap"), "-i", P("src.y4m"), "-o",
                 P("refp10t5.y4m"), (char *)NULL) != 0) {
        fprintf(stderr, "test_cam: fixture commands failed (FXD_BIN=%s%s%s); the last one "
                "said:\n", tr_suite.bin, tr_suite.nrunner > 0 ? ", FXD_RUNNER=" : "",
                tr_suite.nrunner > 0 ? tr_suite.runner[0] : "");
        fputs((s = tr_slurp(P("stderr.txt"), NULL)) != NULL ? s : "(nothing)\n", stderr);
        free(s);
        return -1;
    }
    return 0;
skipped:
    printf("test_cam: SKIPPED: %s\n", g_skip);
    fflush(stdout);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_native_nv12),
        cmocka_unit_test(test_native_grey),
        cmocka_unit_test(test_converted_yuyv),
        cmocka_unit_test(test_drops_add_up),
        cmocka_unit_test(test_size_mismatch),
        cmocka_unit_test(test_device_vanishes),
        cmocka_unit_test(test_stall_timeout),
        cmocka_unit_test(test_sigint_whole_frames),
        cmocka_unit_test(test_snapshot_pgm),
        cmocka_unit_test(test_not_a_device),
        cmocka_unit_test(test_output_device),
        cmocka_unit_test(test_output_device_formats),
        cmocka_unit_test(test_output_device_errors),
        cmocka_unit_test(test_native_yuyv),
        cmocka_unit_test(test_snapshot_series),
        cmocka_unit_test(test_ptz_fifo),
        cmocka_unit_test(test_ptz_stdin),
    };
    return cmocka_run_group_tests(tests, setup, tr_suite_teardown);
}
