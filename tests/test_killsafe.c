/*
 * test_killsafe.c - no lost or half data when a tool is killed.
 *
 * 1. SIGKILL atomicity. fxd-map gen writing a map, fxd-apply writing an
 *    image and fxd-apply writing a Y4M stream to a file are each started
 *    over an existing target and SIGKILLed after a random delay of 0 to
 *    1.25 times the tool's own uninterrupted run time (measured here, so
 *    the same rounds fit qemu and sanitizer builds). After every round the
 *    target must be byte-identical to the old file or to the complete new
 *    one (the output of an uninterrupted run). The only other entries a
 *    kill may leave are the temporaries ".NAME.tmp.XXXXXX" of
 *    docs/errors.md#kill-safety: each must hold a prefix of the new file
 *    and is removed by the test, as a user would. A later run neither
 *    uses nor removes such a leftover, and still replaces the target.
 * 2. Stream cut. A Y4M stream is fed to fxd-apply through a FIFO by a
 *    process that is SIGKILLed after writing a chosen number of bytes
 *    (inside a frame's data, inside its FRAME line, or on a frame
 *    boundary). fxd-apply writing to stdout must report the whole frames
 *    it wrote and its output must be exactly those frames of the
 *    uninterrupted output.
 *
 * Nothing passes or fails on timing: the delays only choose where the
 * kills land, and the number of rounds bounds the suite's time. The
 * random choices come from a fixed seed, printed; FXD_KILLSAFE_SEED and
 * FXD_KILLSAFE_ROUNDS (rounds per writer: 100, or 40 under $FXD_RUNNER)
 * override them.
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
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "common/run.h"

#define DEFAULT_SEED 20261212u
#define DEFAULT_ROUNDS 100u   /* per writer */
#define RUNNER_ROUNDS 40u     /* per writer, under $FXD_RUNNER: each round runs emulated */
#define CUT_ROUNDS 24u

/* The geometry: small enough for qemu, large enough that a kill can land
 * inside the computation, the write and the rename. */
#define SRC "400x400"
#define SRC_W 400u
#define SRC_H 400u
#define OUT "400x300"
#define OUT_W 400u
#define OUT_H 300u
#define CLIP_FRAMES "6"
#define CLIP_NFRAMES 6u

#define g_dir (tr_suite.dir)
static uint64_t g_rng;
static unsigned g_rounds;

static const char *P(const char *name)
{
    return tr_path(g_dir, name);
}

/* splitmix64: reproducible from the printed seed. */
static uint64_t rnd(void)
{
    uint64_t z = (g_rng += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static uint64_t rnd_below(uint64_t n)
{
    return n == 0 ? 0 : rnd() % n;
}

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec / 1e3;
}

static void sleep_us(uint64_t us)
{
    struct timespec ts;
    ts.tv_sec = (time_t)(us / 1000000u);
    ts.tv_nsec = (long)(us % 1000000u) * 1000L;
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
}

/* A tool of $FXD_BIN, started or run to its end (stderr to stderr.txt). */
#define spawn_tool(in, out, ...) tr_start(in, out, NULL, __VA_ARGS__)
#define run_tool tr_run

static void spit(const char *path, const void *data, size_t len)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    assert_int_equal(fwrite(data, 1, len, fp), len);
    assert_int_equal(fclose(fp), 0);
}

typedef struct blob {
    char *data;
    size_t len;
} blob;

static void load(blob *b, const char *path)
{
    b->data = tr_slurp(path, &b->len);
    if (b->data == NULL)
        fprintf(stderr, "  cannot read %s\n", path);
    assert_non_null(b->data);
}

static int same(const blob *b, const char *data, size_t len)
{
    return b->len == len && memcmp(b->data, data, len) == 0;
}

/* ---- The writers ------------------------------------------------------------ */

enum { W_MAP, W_IMAGE, W_STREAM, W_COUNT };

typedef struct writer {
    const char *name;
    const char *subdir;     /* its own directory: nothing else in it */
    const char *target;     /* file name in subdir */
    blob old_file, new_file;
    double typical_us;      /* median of three uninterrupted runs */
} writer;

static writer g_w[W_COUNT] = {
    { "fxd-map gen", "map", "view.fxdmap", { NULL, 0 }, { NULL, 0 }, 0 },
    { "fxd-apply image", "image", "view.ppm", { NULL, 0 }, { NULL, 0 }, 0 },
    { "fxd-apply stream", "stream", "view.y4m", { NULL, 0 }, { NULL, 0 }, 0 },
};

static char g_target[W_COUNT][TR_PATH_LEN];
static char g_wdir[W_COUNT][TR_DIR_LEN + 16];

/* Start writer k on `out` with the new map (or, old != 0, the old one). */
static pid_t spawn_writer(int k, const char *out, int old)
{
    const char *map = old ? P("old.fxdmap") : P("new.fxdmap");
    switch (k) {
    case W_MAP:
        return spawn_tool(NULL, NULL, "fxd-map", "gen", "--src", SRC, "--fov", "180",
                          "--out", OUT, "--hfov", old ? "90" : "120", "--chroma", "jpeg",
                          "-o", out, (const char *)NULL);
    case W_IMAGE:
        return spawn_tool(NULL, NULL, "fxd-apply", "-q", "-m", map, "-i", P("fisheye.ppm"),
                          "-o", out, (const char *)NULL);
    default:
        return spawn_tool(NULL, NULL, "fxd-apply", "-q", "-m", map, "-i", P("clip.y4m"),
                          "-o", out, (const char *)NULL);
    }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void put_old(int k)
{
    spit(g_target[k], g_w[k].old_file.data, g_w[k].old_file.len);
}

/* Every entry of writer k's directory but the target must be one of its
 * temporaries holding a prefix of the new file; they are removed. The
 * number of temporaries, or -1 after a failed check. */
static int sweep_leftovers(int k)
{
    char prefix[TR_PATH_LEN];
    DIR *d = opendir(g_wdir[k]);
    struct dirent *e;
    int n = 0, bad = 0;
    assert_non_null(d);
    snprintf(prefix, sizeof prefix, ".%s.tmp.", g_w[k].target);
    while ((e = readdir(d)) != NULL) {
        const char *path;
        blob b;
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0 ||
            strcmp(e->d_name, g_w[k].target) == 0)
            continue;
        path = tr_path(g_wdir[k], e->d_name);
        if (strncmp(e->d_name, prefix, strlen(prefix)) != 0 ||
            strlen(e->d_name) != strlen(prefix) + 6) {
            fprintf(stderr, "  %s: unexpected entry %s\n", g_w[k].name, e->d_name);
            bad = 1;
            continue;
        }
        b.data = tr_slurp(path, &b.len);
        if (b.data == NULL || b.len > g_w[k].new_file.len ||
            memcmp(b.data, g_w[k].new_file.data, b.len) != 0) {
            fprintf(stderr, "  %s: temporary %s (%zu bytes) is not a prefix of the new file\n",
                    g_w[k].name, e->d_name, b.data != NULL ? b.len : (size_t)0);
            bad = 1;
        }
        free(b.data);
        unlink(path);
        n++;
    }
    closedir(d);
    return bad ? -1 : n;
}

/* ---- Setup ------------------------------------------------------------------ */

static int group_setup(void **state)
{
    const char *s = getenv("FXD_KILLSAFE_SEED");
    const char *r = getenv("FXD_KILLSAFE_ROUNDS");
    const char *runner = getenv("FXD_RUNNER");
    unsigned long seed = s != NULL && s[0] != '\0' ? strtoul(s, NULL, 0) : DEFAULT_SEED;
    int k;
    (void)state;
    g_rng = (uint64_t)seed;
    g_rounds = r != NULL && r[0] != '\0' ? (unsigned)strtoul(r, NULL, 0)
               : runner != NULL && runner[0] != '\0' ? RUNNER_ROUNDS : DEFAULT_ROUNDS;
    if (g_rounds == 0)
        g_rounds = 1;
    fprintf(stderr, "test_killsafe: seed %lu (FXD_KILLSAFE_SEED), %u rounds per writer "
            "(FXD_KILLSAFE_ROUNDS)\n", seed, g_rounds);
    if (tr_suite_setup("fxd-test-killsafe") != 0)
        return -1;
    for (k = 0; k < W_COUNT; k++) {
        if (snprintf(g_wdir[k], sizeof g_wdir[k], "%s/%s", g_dir, g_w[k].subdir) >=
                (int)sizeof g_wdir[k] ||
            snprintf(g_target[k], sizeof g_target[k], "%s/%s", g_wdir[k], g_w[k].target) >=
                (int)sizeof g_target[k] ||
            mkdir(g_wdir[k], 0755) != 0)
            return -1;
    }
    return 0;
}

static int group_teardown(void **state)
{
    int k;
    for (k = 0; k < W_COUNT; k++) {
        free(g_w[k].old_file.data);
        free(g_w[k].new_file.data);
    }
    return tr_suite_teardown(state);
}

/* The inputs, the old and the new output of every writer, and its
 * typical run time. Runs first; the other tests need it. */
static void test_references(void **state)
{
    int k, i;
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "--src", SRC, "--fov", "180",
                              "-o", P("fisheye.ppm"), (const char *)NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "--src", SRC, "--fov", "180",
                              "--y4m", P("clip.y4m"), "--frames", CLIP_FRAMES, "--chroma",
                              "jpeg", (const char *)NULL), 0);
    /* the maps fxd-apply uses: the old one first (the map writer's old file) */
    assert_int_equal(tr_wait(spawn_writer(W_MAP, P("old.fxdmap"), 1), 0), 0);
    assert_int_equal(tr_wait(spawn_writer(W_MAP, P("new.fxdmap"), 0), 0), 0);
    /* written where the rounds write: a map records its command line */
    for (k = 0; k < W_COUNT; k++) {
        double t[3];
        assert_int_equal(tr_wait(spawn_writer(k, g_target[k], 1), 0), 0);
        load(&g_w[k].old_file, g_target[k]);
        for (i = 0; i < 3; i++) {
            double t0 = now_us();
            blob b;
            assert_int_equal(tr_wait(spawn_writer(k, g_target[k], 0), 0), 0);
            t[i] = now_us() - t0;
            load(&b, g_target[k]);
            if (i == 0) {
                g_w[k].new_file = b;
            } else {
                assert_true(same(&g_w[k].new_file, b.data, b.len)); /* deterministic */
                free(b.data);
            }
        }
        assert_false(same(&g_w[k].old_file, g_w[k].new_file.data, g_w[k].new_file.len));
        qsort(t, 3, sizeof t[0], cmp_double);
        g_w[k].typical_us = t[1];
        fprintf(stderr, "  %s: old %zu bytes, new %zu bytes, typical run %.1f ms\n",
                g_w[k].name, g_w[k].old_file.len, g_w[k].new_file.len, t[1] / 1000.0);
    }
}

/* ---- 1. SIGKILL at random points ---------------------------------------------- */

static void kill_rounds(int k)
{
    writer *w = &g_w[k];
    unsigned round, finished = 0, killed_old = 0, killed_new = 0, leftovers = 0;
    uint64_t span = (uint64_t)(w->typical_us * 1.25) + 1;
    blob b, fake;
    char fake_path[TR_PATH_LEN];
    assert_non_null(w->new_file.data);   /* test_references ran */
    for (round = 0; round < g_rounds; round++) {
        uint64_t delay = rnd_below(span);
        pid_t pid;
        int rc, is_old, is_new, n;
        put_old(k);
        pid = spawn_writer(k, g_target[k], 0);
        assert_true(pid > 0);
        sleep_us(delay);
        kill(pid, SIGKILL);
        rc = tr_wait(pid, 0);
        load(&b, g_target[k]);
        is_old = same(&w->old_file, b.data, b.len);
        is_new = same(&w->new_file, b.data, b.len);
        free(b.data);
        if ((!is_old && !is_new) || (rc != 0 && rc != 128 + SIGKILL) || (rc == 0 && !is_new))
            fprintf(stderr, "  %s round %u (delay %llu us): exit %d, target %s\n", w->name,
                    round, (unsigned long long)delay, rc,
                    is_new ? "new" : is_old ? "old" : "neither old nor new");
        assert_true(is_old || is_new);
        assert_true(rc == 0 || rc == 128 + SIGKILL);
        if (rc == 0)
            assert_true(is_new);
        n = sweep_leftovers(k);
        assert_true(n >= 0 && n <= 1);
        leftovers += (unsigned)n;
        if (rc == 0)
            finished++;
        else if (is_new)
            killed_new++;
        else
            killed_old++;
    }
    fprintf(stderr, "  %s: %u rounds: %u finished, %u killed leaving the old file, %u killed "
            "after the rename; %u temporaries left by kills\n", w->name, g_rounds, finished,
            killed_old, killed_new, leftovers);

    /* A leftover temporary (here one made by hand, holding half of the new
     * file) is neither used nor removed by the next run. */
    put_old(k);
    snprintf(fake_path, sizeof fake_path, "%s/.%s.tmp.AbC123", g_wdir[k], w->target);
    spit(fake_path, w->new_file.data, w->new_file.len / 2);
    assert_int_equal(tr_wait(spawn_writer(k, g_target[k], 0), 0), 0);
    load(&b, g_target[k]);
    assert_true(same(&w->new_file, b.data, b.len));
    free(b.data);
    load(&fake, fake_path);
    assert_true(fake.len == w->new_file.len / 2 &&
                memcmp(fake.data, w->new_file.data, fake.len) == 0);
    free(fake.data);
    assert_int_equal(sweep_leftovers(k), 1);
}

static void test_kill_map(void **state)
{
    (void)state;
    TR_NEED_BIN();
    kill_rounds(W_MAP);
}

static void test_kill_image(void **state)
{
    (void)state;
    TR_NEED_BIN();
    kill_rounds(W_IMAGE);
}

static void test_kill_stream(void **state)
{
    (void)state;
    TR_NEED_BIN();
    kill_rounds(W_STREAM);
}

/* ---- 2. A stream cut mid-frame by a killed producer ---------------------------- */

/* Fork a producer that writes the first `n` bytes of `data` into the FIFO,
 * tells the parent through `sync_fd`, and waits to be killed. */
static pid_t start_producer(const char *fifo, const char *data, size_t n, int *sync_rd)
{
    int p[2];
    pid_t pid;
    assert_int_equal(pipe(p), 0);
    assert_int_equal(fcntl(p[0], F_SETFD, FD_CLOEXEC), 0);
    assert_int_equal(fcntl(p[1], F_SETFD, FD_CLOEXEC), 0);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int fd;
        size_t done = 0;
        close(p[0]);
        fd = open(fifo, O_WRONLY);
        if (fd < 0)
            _exit(1);
        while (done < n) {
            ssize_t w = write(fd, data + done, n - done);
            if (w < 0 && errno == EINTR)
                continue;
            if (w <= 0)
                _exit(1);
            done += (size_t)w;
        }
        if (write(p[1], "k", 1) != 1)
            _exit(1);
        for (;;)
            pause();
    }
    close(p[1]);
    *sync_rd = p[0];
    return pid;
}

static size_t line_end(const char *data, size_t len, size_t at)
{
    const char *nl = memchr(data + at, '\n', len - at);
    assert_non_null(nl);
    return (size_t)(nl - data) + 1;
}

static void test_stream_cut(void **state)
{
    const size_t in_fb = SRC_W * SRC_H + 2 * ((SRC_W + 1) / 2) * ((SRC_H + 1) / 2);
    const size_t out_fb = OUT_W * OUT_H + 2 * ((OUT_W + 1) / 2) * ((OUT_H + 1) / 2);
    blob clip, ref;
    size_t in_hdr, out_hdr, i;
    char fifo[TR_PATH_LEN];   /* not a rotating tr_path buffer: used every round */
    unsigned round;
    (void)state;
    TR_NEED_BIN();
    assert_non_null(g_w[W_STREAM].new_file.data);   /* test_references ran */
    load(&clip, P("clip.y4m"));
    ref = g_w[W_STREAM].new_file;
    in_hdr = line_end(clip.data, clip.len, 0);
    out_hdr = line_end(ref.data, ref.len, 0);
    assert_int_equal(clip.len, in_hdr + CLIP_NFRAMES * (6 + in_fb));
    assert_int_equal(ref.len, out_hdr + CLIP_NFRAMES * (6 + out_fb));
    for (i = 0; i < CLIP_NFRAMES; i++) {
        assert_memory_equal(clip.data + in_hdr + i * (6 + in_fb), "FRAME\n", 6);
        assert_memory_equal(ref.data + out_hdr + i * (6 + out_fb), "FRAME\n", 6);
    }
    snprintf(fifo, sizeof fifo, "%s", P("cut.fifo"));
    assert_int_equal(mkfifo(fifo, 0600), 0);

    for (round = 0; round < CUT_ROUNDS; round++) {
        /* whole frames k, then `part` bytes of frame k + 1: the first
         * rounds on the edges (boundary, inside FRAME, just after it, one
         * byte short), then random */
        static const size_t edge[4] = { 0, 3, 6, (size_t)-1 };
        size_t k = (size_t)rnd_below(CLIP_NFRAMES), part, cut;
        pid_t prod, tool;
        int sync_rd, rc, st;
        char c, want[96];
        blob out;
        if (round < 4)
            part = edge[round] == (size_t)-1 ? 6 + in_fb - 1 : edge[round];
        else
            part = (size_t)rnd_below(6 + in_fb);
        cut = in_hdr + k * (6 + in_fb) + part;
        prod = start_producer(fifo, clip.data, cut, &sync_rd);
        tool = spawn_tool(fifo, P("cut.y4m"), "fxd-apply", "-m", P("new.fxdmap"),
                          (const char *)NULL);
        assert_true(tool > 0);
        /* the producer has written everything (or died): kill it mid-frame */
        while (read(sync_rd, &c, 1) < 0 && errno == EINTR)
            ;
        close(sync_rd);
        kill(prod, SIGKILL);
        while (waitpid(prod, &st, 0) < 0 && errno == EINTR)
            ;
        assert_true(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
        rc = tr_wait(tool, 0);
        if (part == 0) {
            assert_int_equal(rc, 0);
            snprintf(want, sizeof want, "%zu frames in, %zu frames out", k, k);
        } else {
            assert_int_equal(rc, 3);
            snprintf(want, sizeof want, "truncated inside frame %zu: %zu whole frames "
                     "written to stdout", k + 1, k);
        }
        assert_true(tr_file_has(P("stderr.txt"), want));
        load(&out, P("cut.y4m"));
        if (out.len != out_hdr + k * (6 + out_fb))
            fprintf(stderr, "  cut round %u: %zu whole frames + %zu bytes: output %zu bytes\n",
                    round, k, part, out.len);
        assert_int_equal(out.len, out_hdr + k * (6 + out_fb));
        assert_memory_equal(out.data, ref.data, out.len);
        free(out.data);
    }
    fprintf(stderr, "  stream cut: %u producers killed mid-stream, every output exactly its "
            "whole frames\n", CUT_ROUNDS);
    unlink(fifo);
    free(clip.data);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_references),
        cmocka_unit_test(test_kill_map),
        cmocka_unit_test(test_kill_image),
        cmocka_unit_test(test_kill_stream),
        cmocka_unit_test(test_stream_cut),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
