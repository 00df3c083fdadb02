/*
 * test_tools.c - end-to-end tests of fxd-map and fxd-apply.
 *
 * The tools are run as processes (posix_spawnp) from $FXD_BIN, under the
 * optional $FXD_RUNNER prefix (split on spaces, e.g. "qemu-aarch64 -L
 * /usr/aarch64-linux-gnu"), in a fresh mkdtemp directory. Their outputs
 * are checked with the library itself: maps with fxd_map_open, images and
 * streams decoded by src/io and compared byte for byte with
 * fxd_remap_frame applied in this process.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fxdewarp/image.h"
#include "fxdewarp/io.h"
#include "fxdewarp/lensfile.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"

#include "common/run.h"

/* The tools' row-band thread pool, tested in this process too (it is tool
 * code, outside the library, so it is compiled in here). */
#include "fxdewarp/model.h"
#include "../tools/common/bands.c"

#define PATH_LEN TR_PATH_LEN  /* a file in the test directory */

#define g_dir (tr_suite.dir)

/* ---- Files and processes (tests/common/run.c) ------------------------------ */

/* Path of `name` in the test directory (8 rotating buffers). */
static const char *P(const char *name)
{
    return tr_path(g_dir, name);
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Whole file, NUL-terminated (the NUL not counted in *len). */
static uint8_t *slurp(const char *path, size_t *len)
{
    return (uint8_t *)tr_slurp(path, len);
}

static void spit(const char *path, const void *data, size_t len)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    assert_int_equal(fwrite(data, 1, len, fp), len);
    assert_int_equal(fclose(fp), 0);
}

static void spit_str(const char *path, const char *s)
{
    spit(path, s, strlen(s));
}

/* 1 when stderr of the last run contains `s`. */
static int err_has(const char *s)
{
    char *t = (char *)slurp(P("stderr.txt"), NULL);
    int r = t != NULL && strstr(t, s) != NULL;
    if (!r)
        fprintf(stderr, "  (stderr was: %s; wanted '%s')\n", t ? t : "(none)", s);
    free(t);
    return r;
}

static int file_has(const char *path, const char *s)
{
    return tr_file_has(path, s);
}

/* Run tool with arguments (NULL-terminated). stdin from `in` (NULL:
 * /dev/null), stdout to `out` (NULL: stdout.txt), stderr to stderr.txt.
 * Returns the exit status, or 128 + signal. */
#define run_tool tr_run

/* Entries of directory `dir` whose names contain ".tmp." (atomic-write
 * leftovers), plus, with `all`, every entry. */
static int count_entries(const char *dir, int all)
{
    return tr_count_entries(dir, all);
}

/* 1 when files a and b hold the same bytes (and both exist). */
static int same_bytes(const char *a, const char *b)
{
    size_t la, lb;
    uint8_t *x = slurp(a, &la), *y = slurp(b, &lb);
    int r = x != NULL && y != NULL && la == lb && memcmp(x, y, la) == 0;
    if (!r)
        fprintf(stderr, "  (%s and %s differ)\n", a, b);
    free(x);
    free(y);
    return r;
}

/* Run `cat in | tool ARGS... > out` through sh: stdin a real pipe. The
 * tool's exit status (the pipeline's). */
static int run_piped(const char *in, const char *out, const char *tool, ...)
{
    const char *argv[TR_MAX_ARGS + 24];
    char toolpath[PATH_LEN];
    const char *x;
    va_list ap;
    int n = 0;
    argv[n++] = "sh";
    argv[n++] = "-c";
    argv[n++] = "cat \"$0\" | \"$@\"";
    argv[n++] = in;
    n = tr_tool_argv(&tr_suite, argv, n, toolpath, tool);
    va_start(ap, tool);
    while ((x = va_arg(ap, const char *)) != NULL && n < TR_MAX_ARGS + 22)
        argv[n++] = x;
    va_end(ap);
    argv[n] = NULL;
    return tr_wait(tr_spawn(argv, "/dev/null", out, P("stderr.txt")), 0);
}

/* ---- Library-side helpers ------------------------------------------------- */

typedef struct loaded_map {
    uint8_t *buf;
    size_t len;
    fxd_map map;
} loaded_map;

static void load_map(loaded_map *m, const char *path)
{
    assert_int_equal(fxd_file_read(path, (size_t)1 << 30, &m->buf, &m->len), FXD_OK);
    assert_int_equal(fxd_map_open(&m->map, m->buf, m->len), FXD_OK);
}

static void free_map(loaded_map *m)
{
    free(m->buf);
    m->buf = NULL;
}

/* Image at `out_path` equals the in-process remap of `in_path` through the
 * map, in the same pixel format, with fill `fill` (NULL: default). */
static void check_image_remap(const char *map_path, const char *in_path, const char *out_path,
                              const fxd_fill *fill)
{
    loaded_map m;
    fxd_host_image in, out, ref;
    fxd_image iv, rv;
    fxd_const_image cs;

    load_map(&m, map_path);
    assert_int_equal(fxd_image_load(in_path, &in), FXD_OK);
    assert_int_equal(fxd_image_load(out_path, &out), FXD_OK);
    assert_int_equal(out.width, m.map.out_width);
    assert_int_equal(out.height, m.map.out_height);
    assert_int_equal(out.fmt, in.fmt);
    assert_int_equal(fxd_host_image_alloc(&ref, in.fmt, m.map.out_width, m.map.out_height),
                     FXD_OK);
    iv = fxd_host_image_view(&in);
    cs = fxd_image_const(&iv);
    rv = fxd_host_image_view(&ref);
    assert_int_equal(fxd_remap_frame(&m.map, &cs, &rv, fill), FXD_OK);
    assert_int_equal(out.stride, ref.stride);
    assert_memory_equal(out.data, ref.data, ref.stride * ref.height);
    fxd_host_image_free(&in);
    fxd_host_image_free(&out);
    fxd_host_image_free(&ref);
    free_map(&m);
}

/* The frame stamp fxd-map render writes: min(16, W/4) bits, MSB first, as
 * 4x4 blocks along the top edge; read from luma at (4i+1, 1). */
static unsigned read_stamp(const uint8_t *y, uint32_t w)
{
    unsigned bits = w / 4u > 16u ? 16u : (unsigned)(w / 4u), i, v = 0;
    for (i = 0; i < bits; i++)
        v = (v << 1) | (y[w + 4u * i + 1u] > 128u ? 1u : 0u);
    return v;
}

/* Check a dewarped stream against the input stream: header, frame count,
 * stamps of the input, and each output frame against the in-process remap
 * with fxd-apply's default stream fill, video-range black (Y 16, U = V =
 * 128; for Cmono too, where fxd_fill_default(GRAY8) would be 0). */
static void check_stream_remap(const char *map_path, const char *in_path, const char *out_path,
                               unsigned expect_frames, fxd_y4m_chroma chroma)
{
    loaded_map m;
    FILE *fi, *fo;
    fxd_y4m_reader ri, ro;
    uint8_t *ib, *ob, *rb;
    unsigned k;
    fxd_pixfmt fmt = fxd_y4m_pixfmt(chroma);
    const fxd_fill video_black = {{16, 128, 128, 0}};

    load_map(&m, map_path);
    fi = fopen(in_path, "rb");
    fo = fopen(out_path, "rb");
    assert_non_null(fi);
    assert_non_null(fo);
    assert_int_equal(fxd_y4m_reader_open(&ri, fi), FXD_OK);
    assert_int_equal(fxd_y4m_reader_open(&ro, fo), FXD_OK);
    assert_int_equal(ri.hdr.chroma, chroma);
    assert_int_equal(ro.hdr.chroma, chroma);
    assert_int_equal(ri.hdr.width, m.map.src_width);
    assert_int_equal(ri.hdr.height, m.map.src_height);
    assert_int_equal(ro.hdr.width, m.map.out_width);
    assert_int_equal(ro.hdr.height, m.map.out_height);
    assert_int_equal(ro.hdr.fps_num, ri.hdr.fps_num);
    assert_int_equal(ro.hdr.fps_den, ri.hdr.fps_den);
    assert_int_equal(ro.hdr.interlace, ri.hdr.interlace);
    assert_int_equal(ro.hdr.aspect_num, ri.hdr.aspect_num);
    assert_string_equal(ro.hdr.extra, ri.hdr.extra);

    ib = malloc(ri.frame_bytes);
    ob = malloc(ro.frame_bytes);
    rb = malloc(ro.frame_bytes);
    assert_non_null(ib);
    assert_non_null(ob);
    assert_non_null(rb);
    for (k = 0; k < expect_frames; k++) {
        fxd_image si, di;
        fxd_const_image cs;
        assert_int_equal(fxd_y4m_read_frame(&ri, ib), FXD_OK);
        assert_int_equal(fxd_y4m_read_frame(&ro, ob), FXD_OK);
        assert_int_equal(read_stamp(ib, ri.hdr.width), k);   /* input order */
        assert_int_equal(fxd_image_wrap_packed(&si, fmt, ri.hdr.width, ri.hdr.height, ib),
                         FXD_OK);
        assert_int_equal(fxd_image_wrap_packed(&di, fmt, ro.hdr.width, ro.hdr.height, rb),
                         FXD_OK);
        cs = fxd_image_const(&si);
        assert_int_equal(fxd_remap_frame(&m.map, &cs, &di, &video_black), FXD_OK);
        assert_memory_equal(ob, rb, ro.frame_bytes);           /* output frame k */
    }
    assert_int_equal(fxd_y4m_read_frame(&ri, ib), FXD_E_EOF);
    assert_int_equal(fxd_y4m_read_frame(&ro, ob), FXD_E_EOF);
    free(ib);
    free(ob);
    free(rb);
    fclose(fi);
    fclose(fo);
    free_map(&m);
}

/* ---- Setup ---------------------------------------------------------------- */

static int group_setup(void **state)
{
    (void)state;
    return tr_suite_setup("fxd-test-tools");
}

/* ---- Tests ---------------------------------------------------------------- */

static void test_help_and_usage(void **state)
{
    static const char *const subs[] = { "gen", "info", "render" };
    unsigned i;
    (void)state;
    TR_NEED_BIN();
    for (i = 0; i < 3; i++) {
        assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-map", subs[i], "--help", NULL), 0);
        assert_true(file_has(P("help.txt"), "EXIT CODES"));
        assert_true(file_has(P("help.txt"), "Example"));
        assert_true(file_has(P("help.txt"), "  5  output could not be written"));
    }
    assert_true(file_has(P("help.txt"), "--ss N"));
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-map", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "--view-focal"));
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-apply", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "EXIT CODES"));
    assert_true(file_has(P("help.txt"), "--fill"));
    assert_true(file_has(P("help.txt"), "yuv4mpegpipe"));

    /* usage errors: exit 1 */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "--bogus", NULL), 1);
    assert_true(err_has("--bogus"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("u.fxdmap"), "--src",
                              "96by64", "--out", "32x32", NULL), 1);
    assert_true(err_has("96by64"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("u.fxdmap"), "--src",
                              "96x64", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("u.fxdmap"), "--src",
                              "96x64", "--out", "32x32", "--kind", "weights", "--frac", "8",
                              NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("u.fxdmap"), "--src",
                              "96x64", "--out", "32x32", "--proj", "rectilinear", "--fov",
                              "180", NULL), 1);
    assert_false(exists(P("u.fxdmap")));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "frobnicate", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-i", P("x.ppm"), NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("x.fxdmap"), "--fill", "1,2",
                              NULL), 1);
}

static void test_gen_info(void **state)
{
    loaded_map m;
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("gi.fxdmap"), "--src",
                              "96x64", "--fov", "185", "--out", "48x32", "--hfov", "100",
                              "--chroma", "jpeg", NULL), 0);
    assert_true(err_has("48x32"));
    assert_true(err_has("bytes per output pixel"));
    assert_true(err_has("valid"));
    load_map(&m, P("gi.fxdmap"));
    assert_int_equal(m.map.out_width, 48);
    assert_int_equal(m.map.out_height, 32);
    assert_int_equal(m.map.src_width, 96);
    assert_int_equal(m.map.src_height, 64);
    assert_int_equal(m.map.chroma_siting, FXD_SITING_CENTER);
    assert_int_equal(m.map.chroma.type, FXD_SECT_COORD);
    assert_int_equal(m.map.full.frac_bits, 8);
    assert_non_null(m.map.text);
    free_map(&m);

    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("gi.fxdmap"), NULL), 0);
    assert_true(file_has(P("info.txt"), "output: 48x32"));
    assert_true(file_has(P("info.txt"), "source: 96x64"));
    assert_true(file_has(P("info.txt"), "chroma siting: jpeg"));
    assert_true(file_has(P("info.txt"), "type coord"));
    assert_true(file_has(P("info.txt"), "plane chroma"));
    assert_true(file_has(P("info.txt"), "24x16 entries"));
    assert_true(file_has(P("info.txt"), "tool: fxd-map "));
    assert_true(file_has(P("info.txt"), "command: fxd-map gen -o "));
    assert_true(file_has(P("info.txt"), "lens: equidistant"));
    assert_true(file_has(P("info.txt"), "view: perspective"));
    assert_true(file_has(P("info.txt"), "kind: coord"));

    /* gen is the default subcommand; weights kind and formats */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "-o", P("gw.fxdmap"), "--src", "96x64",
                              "--out", "40x30", "--kind", "weights", "--frac", "6",
                              "--proj", "equisolid", "--focal", "30", "--center", "47,31.5",
                              NULL), 0);
    load_map(&m, P("gw.fxdmap"));
    assert_int_equal(m.map.full.type, FXD_SECT_WEIGHTS);
    assert_int_equal(m.map.full.frac_bits, 6);
    assert_int_equal(m.map.chroma.type, 0);
    free_map(&m);
    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("gw.fxdmap"), NULL), 0);
    assert_true(file_has(P("info.txt"), "u16 weights"));
    assert_true(file_has(P("info.txt"), "lens: equisolid"));

    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("g16.fxdmap"), "--src",
                              "96x64", "--out", "40x30", "--format", "u16", "--frac", "7",
                              "--view-focal", "25", NULL), 0);
    load_map(&m, P("g16.fxdmap"));
    assert_int_equal(m.map.full.entry_format, FXD_EFMT_COORD_U16);
    free_map(&m);

    /* info on a missing file and on a non-map */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "info", P("nope.fxdmap"), NULL), 2);
    {
        static const char junk[] = "hello, world: this is not a map file, although it is "
                                   "longer than a map header of 64 bytes.";
        spit(P("notamap.bin"), junk, sizeof junk - 1);
    }
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "info", P("notamap.bin"), NULL), 2);
    assert_true(err_has("status -"));
}

static void test_render_dewarp_image(void **state)
{
    fxd_host_image img;
    fxd_fill red = {{255, 0, 0, 0}};
    uint8_t *a, *b;
    size_t la, lb;
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("f.ppm"), "--src",
                              "96x64", "--ss", "2", NULL), 0);
    assert_int_equal(fxd_image_load(P("f.ppm"), &img), FXD_OK);
    assert_int_equal(img.fmt, FXD_PIX_RGB24);
    assert_int_equal(img.width, 96);
    assert_int_equal(img.height, 64);
    fxd_host_image_free(&img);

    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("img.fxdmap"), "--src",
                              "96x64", "--out", "40x30", "--hfov", "120", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("img.fxdmap"), "-i", P("f.ppm"),
                              "-o", P("o.ppm"), NULL), 0);
    check_image_remap(P("img.fxdmap"), P("f.ppm"), P("o.ppm"), NULL);

    /* stdin to stdout gives the same bytes */
    assert_int_equal(run_tool(P("f.ppm"), P("o2.ppm"), "fxd-apply", "-m", P("img.fxdmap"),
                              NULL), 0);
    a = slurp(P("o.ppm"), &la);
    b = slurp(P("o2.ppm"), &lb);
    assert_non_null(a);
    assert_non_null(b);
    assert_int_equal(la, lb);
    assert_memory_equal(a, b, la);
    free(a);
    free(b);

    /* gray, and a fill value where the view leaves the lens field */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "--gray", "-o", P("g.pgm"),
                              "--src", "96x64", "--ss", "1", NULL), 0);
    assert_int_equal(fxd_image_load(P("g.pgm"), &img), FXD_OK);
    assert_int_equal(img.fmt, FXD_PIX_GRAY8);
    fxd_host_image_free(&img);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("img.fxdmap"), "-i", P("g.pgm"),
                              "-o", P("og.pgm"), "--quiet", NULL), 0);
    check_image_remap(P("img.fxdmap"), P("g.pgm"), P("og.pgm"), NULL);

    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("wide.fxdmap"), "--src",
                              "96x64", "--fov", "120", "--out", "40x30", "--hfov", "150", NULL),
                     0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("wide.fxdmap"), "-i", P("f.ppm"),
                              "-o", P("ofill.ppm"), "--fill", "255,0,0", NULL), 0);
    check_image_remap(P("wide.fxdmap"), P("f.ppm"), P("ofill.ppm"), &red);

    if (fxd_png_available()) {
        assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("f.png"), "--src",
                                  "96x64", "--ss", "1", NULL), 0);
        assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("img.fxdmap"), "-i",
                                  P("f.png"), "-o", P("o.png"), NULL), 0);
        check_image_remap(P("img.fxdmap"), P("f.png"), P("o.png"), NULL);
    }
}

static void one_siting(const char *tag, const char *map_chroma, fxd_y4m_chroma chroma)
{
    char mapname[64], inname[64], outname[64];
    snprintf(mapname, sizeof mapname, "s_%s.fxdmap", tag);
    snprintf(inname, sizeof inname, "s_%s.y4m", tag);
    snprintf(outname, sizeof outname, "s_%s_out.y4m", tag);

    /* odd sizes on both sides exercise chroma rounding and edge replication */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P(mapname), "--src", "65x49",
                              "--out", "33x25", "--hfov", "110", "--chroma", map_chroma, NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "--y4m", P(inname), "--frames",
                              "5", "--chroma", tag, "--src", "65x49", "--ss", "1", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P(mapname), "-i", P(inname), "-o",
                              P(outname), NULL), 0);
    assert_true(err_has("fxd-apply: 5 frames in, 5 frames out,"));
    assert_true(err_has(" fps"));
    check_stream_remap(P(mapname), P(inname), P(outname), 5, chroma);
}

static void test_y4m_jpeg(void **state)
{
    uint8_t *a, *b;
    size_t la, lb;
    (void)state;
    TR_NEED_BIN();
    one_siting("jpeg", "jpeg", FXD_Y4M_420JPEG);
    /* the pipe path: stdin to stdout, same bytes */
    assert_int_equal(run_tool(P("s_jpeg.y4m"), P("s_jpeg_pipe.y4m"), "fxd-apply", "-m",
                              P("s_jpeg.fxdmap"), NULL), 0);
    a = slurp(P("s_jpeg_out.y4m"), &la);
    b = slurp(P("s_jpeg_pipe.y4m"), &lb);
    assert_non_null(a);
    assert_non_null(b);
    assert_int_equal(la, lb);
    assert_memory_equal(a, b, la);
    free(a);
    free(b);
}

static void test_y4m_mpeg2(void **state)
{
    (void)state;
    TR_NEED_BIN();
    one_siting("mpeg2", "mpeg2", FXD_Y4M_420MPEG2);
}

static void test_y4m_paldv(void **state)
{
    (void)state;
    TR_NEED_BIN();
    one_siting("paldv", "paldv", FXD_Y4M_420PALDV);
}

static void test_y4m_mono(void **state)
{
    (void)state;
    TR_NEED_BIN();
    one_siting("mono", "none", FXD_Y4M_MONO);
}

/* A Cmono stream is video range: an output pixel with no source gets Y 16
 * by default (as the 4:2:0 streams' Y), not the 0 of a gray image. */
static void test_mono_default_fill(void **state)
{
    loaded_map m;
    FILE *fp;
    fxd_y4m_reader r;
    fxd_host_image img;
    fxd_image si, d0, d16;
    fxd_const_image cs;
    const fxd_fill black0 = {{0, 0, 0, 0}}, black16 = {{16, 0, 0, 0}};
    uint8_t *in, *out, *r0, *r16;
    size_t i, nofill = 0;
    (void)state;
    TR_NEED_BIN();
    /* a 150-degree view of a 120-degree lens: the corners have no source */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("mf.fxdmap"), "--src",
                              "64x48", "--fov", "120", "--out", "40x30", "--hfov", "150", NULL),
                     0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "--y4m", P("mf.y4m"), "--frames",
                              "2", "--chroma", "mono", "--src", "64x48", "--ss", "1", "-o",
                              P("mf.pgm"), "--gray", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("mf.fxdmap"), "-i", P("mf.y4m"),
                              "-o", P("mf_out.y4m"), NULL), 0);
    check_stream_remap(P("mf.fxdmap"), P("mf.y4m"), P("mf_out.y4m"), 2, FXD_Y4M_MONO);

    /* the pixels with no source are those where fill 0 and fill 16 differ */
    load_map(&m, P("mf.fxdmap"));
    fp = fopen(P("mf.y4m"), "rb");
    assert_non_null(fp);
    assert_int_equal(fxd_y4m_reader_open(&r, fp), FXD_OK);
    in = malloc(r.frame_bytes);
    assert_non_null(in);
    assert_int_equal(fxd_y4m_read_frame(&r, in), FXD_OK);
    fclose(fp);
    r0 = malloc(40 * 30);
    r16 = malloc(40 * 30);
    out = malloc(40 * 30);
    assert_true(r0 && r16 && out);
    assert_int_equal(fxd_image_wrap_packed(&si, FXD_PIX_GRAY8, 64, 48, in), FXD_OK);
    assert_int_equal(fxd_image_wrap_packed(&d0, FXD_PIX_GRAY8, 40, 30, r0), FXD_OK);
    assert_int_equal(fxd_image_wrap_packed(&d16, FXD_PIX_GRAY8, 40, 30, r16), FXD_OK);
    cs = fxd_image_const(&si);
    assert_int_equal(fxd_remap_frame(&m.map, &cs, &d0, &black0), FXD_OK);
    assert_int_equal(fxd_remap_frame(&m.map, &cs, &d16, &black16), FXD_OK);
    fp = fopen(P("mf_out.y4m"), "rb");
    assert_non_null(fp);
    assert_int_equal(fxd_y4m_reader_open(&r, fp), FXD_OK);
    assert_int_equal(r.hdr.chroma, FXD_Y4M_MONO);
    assert_int_equal(r.frame_bytes, 40 * 30);
    assert_int_equal(fxd_y4m_read_frame(&r, out), FXD_OK);
    fclose(fp);
    for (i = 0; i < 40 * 30; i++) {
        if (r0[i] != r16[i]) {
            nofill++;
            assert_int_equal(out[i], 16);
        }
    }
    assert_true(nofill > 0);
    assert_int_equal(r0[0], 0);    /* the corner has no source */
    assert_int_equal(out[0], 16);
    free_map(&m);

    /* --fill still sets it; a gray image (full range) keeps its black 0 */
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("mf.fxdmap"), "-i", P("mf.y4m"),
                              "-o", P("mf_fill.y4m"), "--fill", "40,128,128", NULL), 0);
    fp = fopen(P("mf_fill.y4m"), "rb");
    assert_non_null(fp);
    assert_int_equal(fxd_y4m_reader_open(&r, fp), FXD_OK);
    assert_int_equal(fxd_y4m_read_frame(&r, out), FXD_OK);
    fclose(fp);
    assert_int_equal(out[0], 40);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("mf.fxdmap"), "-i", P("mf.pgm"),
                              "-o", P("mf_out.pgm"), NULL), 0);
    assert_int_equal(fxd_image_load(P("mf_out.pgm"), &img), FXD_OK);
    assert_int_equal(img.fmt, FXD_PIX_GRAY8);
    assert_int_equal(img.data[0], 0);
    fxd_host_image_free(&img);
    free(in);
    free(out);
    free(r0);
    free(r16);
}

static void test_siting_mismatch(void **state)
{
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("mm_jpeg.fxdmap"), "--src",
                              "64x48", "--out", "32x24", "--chroma", "jpeg", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("mm_none.fxdmap"), "--src",
                              "64x48", "--out", "32x24", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "--y4m", P("mm_mpeg2.y4m"),
                              "--frames", "2", "--chroma", "mpeg2", "--src", "64x48", "--ss", "1",
                              NULL), 0);

    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("mm_jpeg.fxdmap"), "-i",
                              P("mm_mpeg2.y4m"), "-o", P("mm_out.y4m"), NULL), 4);
    assert_true(err_has("C420mpeg2"));
    assert_true(err_has("jpeg"));
    assert_true(err_has("--chroma mpeg2"));
    assert_false(exists(P("mm_out.y4m")));

    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("mm_none.fxdmap"), "-i",
                              P("mm_mpeg2.y4m"), "-o", P("mm_out.y4m"), NULL), 4);
    assert_true(err_has("no chroma"));
    assert_false(exists(P("mm_out.y4m")));

    /* a mismatch leaves an existing output as it was */
    spit_str(P("mm_keep.y4m"), "precious");
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("mm_jpeg.fxdmap"), "-i",
                              P("mm_mpeg2.y4m"), "-o", P("mm_keep.y4m"), NULL), 4);
    assert_true(file_has(P("mm_keep.y4m"), "precious"));
    assert_int_equal(count_entries(g_dir, 0), 0);
}

static void test_size_mismatch(void **state)
{
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("sz.fxdmap"), "--src",
                              "96x64", "--out", "32x24", "--chroma", "jpeg", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("sz.ppm"), "--src",
                              "80x60", "--ss", "1", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("sz.fxdmap"), "-i", P("sz.ppm"),
                              "-o", P("sz_out.ppm"), NULL), 4);
    assert_true(err_has("input is 80x60 but the map expects 96x64"));
    assert_false(exists(P("sz_out.ppm")));

    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "--y4m", P("sz.y4m"), "--frames",
                              "1", "--src", "80x60", "--ss", "1", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("sz.fxdmap"), "-i", P("sz.y4m"),
                              "-o", P("sz_out.y4m"), NULL), 4);
    assert_true(err_has("80x60"));
    assert_false(exists(P("sz_out.y4m")));
}

static void test_truncated_stream(void **state)
{
    uint8_t *full;
    size_t len, hdr_len, frame_len, cut;
    FILE *fo;
    fxd_y4m_reader r;
    uint8_t *fb;
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("tr.fxdmap"), "--src",
                              "64x48", "--out", "30x20", "--chroma", "jpeg", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "--y4m", P("tr.y4m"), "--frames",
                              "5", "--src", "64x48", "--ss", "1", NULL), 0);
    full = slurp(P("tr.y4m"), &len);
    assert_non_null(full);
    hdr_len = (size_t)((uint8_t *)memchr(full, '\n', len) - full) + 1;
    frame_len = 6 + 64 * 48 + 2 * 32 * 24;
    assert_int_equal(len, hdr_len + 5 * frame_len);
    cut = hdr_len + 2 * frame_len + frame_len / 2;      /* inside frame 3 */
    spit(P("tr_cut.y4m"), full, cut);
    free(full);

    /* to a file: exit 3, frames named, no file, no temporary */
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("tr.fxdmap"), "-i",
                              P("tr_cut.y4m"), "-o", P("tr_out.y4m"), NULL), 3);
    assert_true(err_has("truncated"));
    assert_true(err_has("2 whole frames"));
    assert_false(exists(P("tr_out.y4m")));
    assert_int_equal(count_entries(g_dir, 0), 0);

    /* an existing output is left untouched */
    spit_str(P("tr_keep.y4m"), "precious");
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("tr.fxdmap"), "-i",
                              P("tr_cut.y4m"), "-o", P("tr_keep.y4m"), NULL), 3);
    assert_true(file_has(P("tr_keep.y4m"), "precious"));
    assert_int_equal(count_entries(g_dir, 0), 0);

    /* to stdout: the whole frames were written, then exit 3 */
    assert_int_equal(run_tool(P("tr_cut.y4m"), P("tr_pipe.y4m"), "fxd-apply", "-m",
                              P("tr.fxdmap"), NULL), 3);
    assert_true(err_has("2 whole frames written to stdout"));
    fo = fopen(P("tr_pipe.y4m"), "rb");
    assert_non_null(fo);
    assert_int_equal(fxd_y4m_reader_open(&r, fo), FXD_OK);
    assert_int_equal(r.hdr.width, 30);
    fb = malloc(r.frame_bytes);
    assert_non_null(fb);
    assert_int_equal(fxd_y4m_read_frame(&r, fb), FXD_OK);
    assert_int_equal(fxd_y4m_read_frame(&r, fb), FXD_OK);
    assert_int_equal(fxd_y4m_read_frame(&r, fb), FXD_E_EOF);
    free(fb);
    fclose(fo);

    /* a header alone is a valid empty stream; garbage is not a stream */
    spit_str(P("tr_hdr.y4m"), "YUV4MPEG2 W64 H48 F25:1 C420jpeg\n");
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("tr.fxdmap"), "-i",
                              P("tr_hdr.y4m"), "-o", P("tr_empty.y4m"), NULL), 0);
    assert_true(err_has("0 frames in, 0 frames out"));
    spit_str(P("tr_bad.y4m"), "YUV4MPEG2 W64 Hxx\n");
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("tr.fxdmap"), "-i",
                              P("tr_bad.y4m"), "-o", P("tr_bad_out.y4m"), NULL), 3);
    spit_str(P("tr_junk.bin"), "junk");
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("tr.fxdmap"), "-i",
                              P("tr_junk.bin"), "-o", P("tr_junk_out.ppm"), NULL), 3);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("tr.fxdmap"), "-i",
                              P("does-not-exist.y4m"), NULL), 3);
}

static void test_unwritable_output(void **state)
{
    char sub[PATH_LEN];
    (void)state;
    TR_NEED_BIN();
    snprintf(sub, sizeof sub, "%s/w", g_dir);
    assert_int_equal(mkdir(sub, 0755), 0);
    assert_int_equal(mkdir(P("w/adir"), 0755), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("uw.fxdmap"), "--src",
                              "64x48", "--out", "32x24", "--chroma", "jpeg", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("uw.ppm"), "--y4m",
                              P("uw.y4m"), "--frames", "2", "--src", "64x48", "--ss", "1",
                              NULL), 0);

    /* a directory that does not exist */
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("uw.fxdmap"), "-i", P("uw.ppm"),
                              "-o", P("w/nodir/out.ppm"), NULL), 5);
    assert_true(err_has("w/nodir/out.ppm"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("uw.fxdmap"), "-i", P("uw.y4m"),
                              "-o", P("w/nodir/out.y4m"), NULL), 5);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("w/nodir/x.fxdmap"),
                              "--src", "64x48", "--out", "32x24", NULL), 5);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("w/nodir/x.ppm"),
                              "--src", "64x48", "--ss", "1", NULL), 5);
    /* the target is a directory: nothing may be left behind in w/ */
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("uw.fxdmap"), "-i", P("uw.ppm"),
                              "-o", P("w/adir"), NULL), 5);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("uw.fxdmap"), "-i", P("uw.y4m"),
                              "-o", P("w/adir"), NULL), 5);
    assert_int_equal(count_entries(sub, 1), 1);   /* only adir */
    assert_int_equal(count_entries(P("w/adir"), 1), 0);
    assert_int_equal(count_entries(g_dir, 0), 0);
    /* a full device, when there is one: the write fails mid-way */
    if (exists("/dev/full")) {
        assert_int_equal(run_tool(NULL, "/dev/full", "fxd-apply", "-m", P("uw.fxdmap"), "-i",
                                  P("uw.y4m"), NULL), 5);
        assert_int_equal(run_tool(NULL, "/dev/full", "fxd-apply", "-m", P("uw.fxdmap"), "-i",
                                  P("uw.ppm"), NULL), 5);
    }
}

static void test_corrupt_map(void **state)
{
    uint8_t *m;
    size_t len;
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("cm.fxdmap"), "--src",
                              "64x48", "--out", "32x24", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("cm.ppm"), "--src",
                              "64x48", "--ss", "1", NULL), 0);
    m = slurp(P("cm.fxdmap"), &len);
    assert_non_null(m);
    assert_true(len > 200);

    m[len / 2] ^= 0x40;                                  /* payload byte */
    spit(P("cm_payload.fxdmap"), m, len);
    m[len / 2] ^= 0x40;
    m[FXD_MAP_OFF_OUT_W] ^= 0x01;                       /* header byte */
    spit(P("cm_header.fxdmap"), m, len);
    free(m);

    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "info", P("cm_payload.fxdmap"), NULL), 2);
    assert_true(err_has("invalid map"));
    assert_true(err_has("(status -15)"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "info", P("cm_header.fxdmap"), NULL), 2);
    assert_true(err_has("(status -14)"));

    spit_str(P("cm_keep.ppm"), "precious");
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("cm_payload.fxdmap"), "-i",
                              P("cm.ppm"), "-o", P("cm_keep.ppm"), NULL), 2);
    assert_true(err_has("status -15"));
    assert_true(file_has(P("cm_keep.ppm"), "precious"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("cm_header.fxdmap"), "-i",
                              P("cm.ppm"), "-o", P("cm_out.ppm"), NULL), 2);
    assert_false(exists(P("cm_out.ppm")));
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("missing.fxdmap"), "-i",
                              P("cm.ppm"), "-o", P("cm_out.ppm"), NULL), 2);
    assert_false(exists(P("cm_out.ppm")));
}

/* ---- Row bands over threads (fxd-apply --threads, fxd-bench) -------------- */

/* Files a and b hold the same bytes. */
static void assert_same_file(const char *a, const char *b)
{
    size_t la, lb;
    uint8_t *x = slurp(a, &la), *y = slurp(b, &lb);
    assert_non_null(x);
    assert_non_null(y);
    if (la != lb || memcmp(x, y, la) != 0)
        fprintf(stderr, "  %s and %s differ\n", a, b);
    assert_int_equal(la, lb);
    assert_memory_equal(x, y, la);
    free(x);
    free(y);
}

static const char *const thread_counts[] = { "1", "2", "3", "7" };

/* fxd-apply on `in` through `map` with --threads 1, 2, 3, 7 (and more
 * threads than row pairs): every output is byte for byte the first one. */
static void apply_all_threads(const char *map_path, const char *in_path, const char *tag,
                              const char *ext, char first[PATH_LEN])
{
    char map[PATH_LEN], in[PATH_LEN]; /* P()'s buffers rotate */
    unsigned i;
    snprintf(map, sizeof map, "%s", map_path);
    snprintf(in, sizeof in, "%s", in_path);
    for (i = 0; i < sizeof thread_counts / sizeof thread_counts[0]; i++) {
        char name[96];
        snprintf(name, sizeof name, "th_%s_%s.%s", tag, thread_counts[i], ext);
        assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", map, "-i", in, "-o", P(name),
                                  "--threads", thread_counts[i], "--quiet", NULL), 0);
        if (i == 0)
            snprintf(first, PATH_LEN, "%s", P(name));
        else
            assert_same_file(first, P(name));
    }
}

static void test_threads_image(void **state)
{
    static const struct { const char *out; const char *tag; } sizes[] = {
        { "41x29", "odd" },   /* odd height: the last band ends on an odd row */
        { "40x30", "even" },
        { "37x5", "five" },   /* 3 row pairs: 7 threads run 3 bands */
        { "23x1", "one" },    /* a single row */
    };
    char first[PATH_LEN];
    unsigned i;
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("th.ppm"), "--src",
                              "96x64", "--ss", "1", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "--gray", "-o", P("th.pgm"),
                              "--src", "96x64", "--ss", "1", NULL), 0);
    for (i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        char map[64], tag[32];
        snprintf(map, sizeof map, "th_%s.fxdmap", sizes[i].tag);
        assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P(map), "--src", "96x64",
                                  "--out", sizes[i].out, "--hfov", "130", NULL), 0);
        snprintf(tag, sizeof tag, "%s_rgb", sizes[i].tag);
        apply_all_threads(P(map), P("th.ppm"), tag, "ppm", first);
        check_image_remap(P(map), P("th.ppm"), first, NULL);
        snprintf(tag, sizeof tag, "%s_gray", sizes[i].tag);
        apply_all_threads(P(map), P("th.pgm"), tag, "pgm", first);
        check_image_remap(P(map), P("th.pgm"), first, NULL);
    }
    /* the weights kind and a fill value, through threads too */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("th_w.fxdmap"), "--src",
                              "96x64", "--fov", "120", "--out", "39x27", "--hfov", "150",
                              "--kind", "weights", "--frac", "6", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("th_w.fxdmap"), "-i",
                              P("th.ppm"), "-o", P("th_w1.ppm"), "--fill", "255,0,0", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("th_w.fxdmap"), "-i",
                              P("th.ppm"), "-o", P("th_w7.ppm"), "--fill", "255,0,0",
                              "--threads", "7", NULL), 0);
    assert_same_file(P("th_w1.ppm"), P("th_w7.ppm"));
    {
        fxd_fill red = {{255, 0, 0, 0}};
        check_image_remap(P("th_w.fxdmap"), P("th.ppm"), P("th_w7.ppm"), &red);
    }
    /* stdin to stdout on 3 threads: the same bytes */
    assert_int_equal(run_tool(P("th.ppm"), P("th_pipe.ppm"), "fxd-apply", "-m",
                              P("th_odd.fxdmap"), "--threads", "3", NULL), 0);
    assert_same_file(P("th_odd_rgb_1.ppm"), P("th_pipe.ppm"));

    /* --threads takes 1..256 */
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("th_odd.fxdmap"), "-i",
                              P("th.ppm"), "-o", P("th_bad.ppm"), "--threads", "0", NULL), 1);
    assert_true(err_has("--threads"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("th_odd.fxdmap"), "-i",
                              P("th.ppm"), "-o", P("th_bad.ppm"), "--threads", "257", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("th_odd.fxdmap"), "-i",
                              P("th.ppm"), "-o", P("th_bad.ppm"), "--threads", "two", NULL), 1);
    assert_false(exists(P("th_bad.ppm")));
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-apply", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "--threads N"));
}

static void one_thread_stream(const char *tag, const char *map_chroma, const char *src,
                              const char *out, fxd_y4m_chroma chroma)
{
    char map[64], in[64], mtag[64], first[PATH_LEN];
    snprintf(map, sizeof map, "ts_%s.fxdmap", tag);
    snprintf(in, sizeof in, "ts_%s.y4m", tag);
    snprintf(mtag, sizeof mtag, "s_%s", tag);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P(map), "--src", src, "--out",
                              out, "--hfov", "120", "--chroma", map_chroma, NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "--y4m", P(in), "--frames", "4",
                              "--chroma", tag, "--src", src, "--ss", "1", NULL), 0);
    apply_all_threads(P(map), P(in), mtag, "y4m", first);
    check_stream_remap(P(map), P(in), first, 4, chroma);
}

static void test_threads_stream(void **state)
{
    (void)state;
    TR_NEED_BIN();
    /* odd luma heights: chroma rows ceil(y0/2).. must still tile the plane */
    one_thread_stream("jpeg", "jpeg", "65x49", "33x25", FXD_Y4M_420JPEG);
    one_thread_stream("mpeg2", "mpeg2", "66x50", "35x7", FXD_Y4M_420MPEG2);
    one_thread_stream("mono", "none", "65x49", "31x3", FXD_Y4M_MONO);
    /* a pipe, many frames, 2 threads: same bytes as 1 thread from a file */
    assert_int_equal(run_tool(P("ts_jpeg.y4m"), P("ts_jpeg_pipe.y4m"), "fxd-apply", "-m",
                              P("ts_jpeg.fxdmap"), "--threads", "2", NULL), 0);
    assert_true(err_has("4 frames in, 4 frames out"));
    assert_same_file(P("th_s_jpeg_1.y4m"), P("ts_jpeg_pipe.y4m"));
}

/* The pool in this process: band boundaries, and every thread count on
 * odd sizes giving fxd_remap_frame's bytes, on pools used at once after
 * they start (workers that start late must still take the first frame). */
static void test_bands_pool(void **state)
{
    static const fxd_pixfmt fmts[] = { FXD_PIX_GRAY8, FXD_PIX_RGB24, FXD_PIX_NV12, FXD_PIX_I420 };
    static const uint32_t heights[] = { 1, 2, 3, 5, 23 };
    uint32_t h, y0, y1, prev;
    unsigned n, i, f, k;
    bands_pool *pool;
    (void)state;

    for (h = 1; h <= 41; h++) {
        for (n = 1; n <= 9; n++) {
            unsigned nb = bands_count(h, n);
            assert_true(nb >= 1 && nb <= n && nb <= (h + 1) / 2);
            for (i = 0, prev = 0; i < nb; i++) {
                bands_split(h, nb, i, &y0, &y1);
                assert_int_equal(y0, prev);
                assert_true(y1 > y0);
                assert_true(y0 % 2 == 0);
                assert_true(y1 % 2 == 0 || y1 == h);
                prev = y1;
            }
            assert_int_equal(prev, h);
        }
    }
    assert_int_equal(bands_create(&pool, 0), FXD_E_ARG);
    assert_null(pool);
    assert_int_equal(bands_create(&pool, BANDS_MAX_THREADS + 1), FXD_E_ARG);
    assert_int_equal(bands_create(NULL, 2), FXD_E_ARG);
    bands_destroy(NULL);

    for (k = 0; k < sizeof heights / sizeof heights[0]; k++) {
        fxd_lens lens;
        fxd_view view;
        fxd_mapgen_opts o = fxd_mapgen_opts_default();
        uint8_t *mb;
        size_t ml;
        fxd_map map;
        assert_int_equal(fxd_lens_init_circle(&lens, FXD_PROJ_EQUIDISTANT, 61, 47, 30, 23, 23,
                                              3.14159265358979), FXD_OK);
        assert_int_equal(fxd_view_init_perspective_hfov(&view, 37, heights[k], 2.0), FXD_OK);
        o.siting = FXD_SITING_CENTER;
        o.frac_bits = 6;
        assert_int_equal(fxd_mapgen_lens(&lens, &view, &o, &mb, &ml), FXD_OK);
        assert_int_equal(fxd_map_open(&map, mb, ml), FXD_OK);
        for (f = 0; f < sizeof fmts / sizeof fmts[0]; f++) {
            size_t sl = fxd_image_packed_size(fmts[f], 61, 47);
            size_t dl = fxd_image_packed_size(fmts[f], 37, heights[k]);
            uint8_t *sb = malloc(sl), *ref = malloc(dl), *out = malloc(dl);
            fxd_image si, ri, oi;
            fxd_const_image cs;
            size_t q;
            assert_non_null(sb);
            assert_non_null(ref);
            assert_non_null(out);
            for (q = 0; q < sl; q++)
                sb[q] = (uint8_t)((q * 2654435761u) >> 13);
            assert_int_equal(fxd_image_wrap_packed(&si, fmts[f], 61, 47, sb), FXD_OK);
            assert_int_equal(fxd_image_wrap_packed(&ri, fmts[f], 37, heights[k], ref), FXD_OK);
            assert_int_equal(fxd_image_wrap_packed(&oi, fmts[f], 37, heights[k], out), FXD_OK);
            cs = fxd_image_const(&si);
            assert_int_equal(fxd_remap_frame(&map, &cs, &ri, NULL), FXD_OK);
            for (n = 1; n <= 8; n++) {
                unsigned rep;
                for (rep = 0; rep < (n == 2 || n == 7 ? 10u : 1u); rep++) {
                    memset(out, 0xA5, dl);
                    assert_int_equal(bands_create(&pool, n), FXD_OK);
                    assert_int_equal(bands_threads(pool), n);
                    assert_int_equal(bands_remap(pool, &map, &cs, &oi, NULL), FXD_OK);
                    assert_memory_equal(out, ref, dl);
                    memset(out, 0xA5, dl);
                    assert_int_equal(bands_remap(pool, &map, &cs, &oi, NULL), FXD_OK);
                    assert_memory_equal(out, ref, dl);
                    bands_destroy(pool);
                }
            }
            /* an error reaches the caller, from every band alike */
            assert_int_equal(bands_create(&pool, 3), FXD_OK);
            oi.fmt = fmts[f] == FXD_PIX_GRAY8 ? FXD_PIX_RGB24 : FXD_PIX_GRAY8;
            assert_int_equal(bands_remap(pool, &map, &cs, &oi, NULL), FXD_E_FORMAT);
            assert_int_equal(bands_remap(pool, NULL, &cs, &oi, NULL), FXD_E_ARG);
            assert_int_equal(bands_remap(NULL, &map, &cs, &oi, NULL), FXD_E_ARG);
            bands_destroy(pool);
            free(sb);
            free(ref);
            free(out);
        }
        free(mb);
    }
}

/* fxd-bench runs a small case end to end: every kernel of this build and
 * CPU on 1 and 2 threads must give the same bytes (it fails otherwise),
 * and the JSON is written. */
static void test_bench_smoke(void **state)
{
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-bench", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "--callgrind"));
    assert_true(file_has(P("help.txt"), "EXIT CODES"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-bench", "--only", "bogus", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-bench", "--threads", "0", NULL), 1);
    assert_int_equal(run_tool(NULL, P("bench.txt"), "fxd-bench", "--case", "C", "--only",
                              "gray8-coord-F8,nv12-weights-F7", "--frames", "2", "--warmup",
                              "1", "--threads", "1,2,3", "--no-accuracy", "--json",
                              P("bench.json"), NULL), 0);
    assert_true(file_has(P("bench.txt"), "nv12-weights-F7"));
    assert_true(file_has(P("bench.json"), "\"results\": ["));
    assert_true(file_has(P("bench.json"), "\"setting\": \"gray8-coord-F8\""));
    assert_true(file_has(P("bench.json"), "\"threads\": 3"));
    assert_true(file_has(P("bench.json"), "\"case\": \"C\", \"standard\": true"));
    assert_false(file_has(P("bench.json"), "\"case\": \"P360\""));
    assert_int_equal(count_entries(g_dir, 0), 0);
}

/* The cases beyond the standard ones: --help lists each with the
 * fxd-map gen flags of its map, and one of them runs end to end in RGBA
 * with its accuracy (one frame: a smoke test, never a speed figure). */
static void test_bench_cases(void **state)
{
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-bench", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "P360   1920x1920 equidistant 180 deg on a ceiling"));
    assert_true(file_has(P("help.txt"), "--mount ceiling --view panorama --azimuth -180,180"));
    assert_true(file_has(P("help.txt"), "--elevation -90,0 --vmap angle --out 3016x960"));
    assert_true(file_has(P("help.txt"), "P180 "));
    assert_true(file_has(P("help.txt"), "EQR "));
    assert_true(file_has(P("help.txt"), "--mount ceiling --quad --tilt -30 --hfov 90"));
    assert_true(file_has(P("help.txt"), "--proj equisolid --fov 200 --radius 960"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-bench", "--case", "P361", NULL), 1);
    assert_int_equal(run_tool(NULL, P("bench.txt"), "fxd-bench", "--case", "P360", "--only",
                              "rgba-coord-F8", "--impl", "scalar", "--no-opencv", "--threads",
                              "1", "--frames", "1", "--warmup", "0", "--json", P("bench.json"),
                              NULL), 0);
    assert_true(file_has(P("bench.txt"), "case P360: "));
    assert_true(file_has(P("bench.json"), "\"case\": \"P360\", \"standard\": false"));
    assert_true(file_has(P("bench.json"), "\"src\": [1920, 1920], \"out\": [3016, 960]"));
    assert_true(file_has(P("bench.json"), "\"setting\": \"rgba-coord-F8\""));
    assert_true(file_has(P("bench.json"), "\"noise_psnr_db\": "));
    assert_int_equal(count_entries(g_dir, 0), 0);
}

/* fxd-map gen --kind mesh, info of a mesh map, emit-c, gen --emit-c; a
 * mesh map through fxd-apply gives the dense map's image within a few
 * gray levels (the positions differ by the mesh deviation). */
static void test_mesh_and_emit_c(void **state)
{
    loaded_map m;
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-map", "emit-c", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "EXIT CODES"));
    assert_true(file_has(P("help.txt"), "Example"));
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-map", "gen", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "--mesh-tolerance PX"));
    assert_true(file_has(P("help.txt"), "--emit-c NAME"));

    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("mesh.fxdmap"), "--src",
                              "320x240", "--out", "160x90", "--hfov", "90", "--kind", "mesh",
                              "--chroma", "jpeg", NULL), 0);
    assert_true(err_has("mesh map, F=8; full plane s="));
    assert_true(err_has("deviation worst "));
    assert_true(err_has("tolerance 0.1 px"));
    assert_true(err_has("of the "));
    assert_true(err_has("dense coord map"));
    load_map(&m, P("mesh.fxdmap"));
    assert_int_equal(m.map.version_minor, 1);
    assert_int_equal(m.map.full.type, FXD_SECT_MESH);
    assert_int_equal(m.map.chroma.type, FXD_SECT_MESH);
    assert_non_null(m.map.full.spans);
    free_map(&m);
    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("mesh.fxdmap"), NULL), 0);
    assert_true(file_has(P("info.txt"), "format version: 1.1"));
    assert_true(file_has(P("info.txt"), "type mesh (4), plane full"));
    assert_true(file_has(P("info.txt"), "type spans (5), plane chroma"));
    assert_true(file_has(P("info.txt"), "vertex format s"));
    assert_true(file_has(P("info.txt"), "80x45 pixels"));
    assert_true(file_has(P("info.txt"), "kind: mesh, frac 8, chroma jpeg, format auto, tolerance 0.1 px"));

    /* a forced step, a tolerance no step meets, flags that do not go together */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("m5.fxdmap"), "--src",
                              "320x240", "--out", "160x90", "--kind", "mesh", "--mesh-step",
                              "5", NULL), 0);
    assert_true(err_has("s=5 (32-px grid"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("mt.fxdmap"), "--src",
                              "320x240", "--out", "160x90", "--hfov", "150", "--kind", "mesh",
                              "--mesh-tolerance", "1e-6", NULL), 1);
    assert_true(err_has("no grid step keeps the full plane within --mesh-tolerance"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("mx.fxdmap"), "--src",
                              "320x240", "--out", "160x90", "--mesh-step", "4", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("mx.fxdmap"), "--src",
                              "320x240", "--out", "160x90", "--kind", "mesh", "--mesh-step",
                              "7", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("mx.fxdmap"), "--src",
                              "320x240", "--out", "160x90", "--kind", "mesh", "--mesh-step",
                              "3", "--mesh-tolerance", "0.2", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("mx.fxdmap"), "--src",
                              "320x240", "--out", "160x90", "--kind", "mesh", "--format",
                              "u24", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("mx.fxdmap"), "--src",
                              "320x240", "--out", "160x90", "--format", "s24", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("mx.fxdmap"), "--src",
                              "320x240", "--out", "160x90", "--kind", "mesh", "--format",
                              "s16", NULL), 1);
    assert_true(err_has("s16"));

    /* a mesh map dewarps like the dense one */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("mf.ppm"), "--src",
                              "320x240", "--ss", "1", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("md.fxdmap"), "--src",
                              "320x240", "--out", "160x90", "--hfov", "90", "--chroma", "jpeg",
                              NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("mesh.fxdmap"), "-i", P("mf.ppm"),
                              "-o", P("mo.ppm"), NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("md.fxdmap"), "-i", P("mf.ppm"),
                              "-o", P("mdo.ppm"), NULL), 0);
    {
        size_t la, lb, i, big = 0;
        uint8_t *a = slurp(P("mo.ppm"), &la), *b = slurp(P("mdo.ppm"), &lb);
        assert_non_null(a);
        assert_non_null(b);
        assert_int_equal(la, lb);
        for (i = 0; i < la; i++)
            big += (a[i] > b[i] ? a[i] - b[i] : b[i] - a[i]) > 48;
        assert_true(big * 200 < la); /* edges of the checkerboard move by < 0.1 px */
        free(a);
        free(b);
    }

    /* emit-c */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "emit-c", "my_mesh", P("mesh.fxdmap"),
                              "-o", P("mesh.c"), "--note", "made by test_tools", NULL), 0);
    assert_true(file_has(P("mesh.c"), "/* made by test_tools */\n/*\n * my_mesh - "));
    assert_true(file_has(P("mesh.c"), "map format v1.1"));
    assert_true(file_has(P("mesh.c"), "const size_t my_mesh_len = "));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "emit-c", "int", P("mesh.fxdmap"), "-o",
                              P("bad.c"), NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "emit-c", "ok", P("mesh.fxdmap"), "-o",
                              P("bad.c"), "--note", "a */ b", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "emit-c", "ok", P("mesh.fxdmap"), NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "emit-c", "ok", P("nope.fxdmap"), "-o",
                              P("bad.c"), NULL), 2);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("gen.c"), "--src", "64x48",
                              "--out", "32x24", "--emit-c", "gen_map", NULL), 0);
    assert_true(err_has("(as C source)"));
    assert_true(file_has(P("gen.c"), "const uint8_t gen_map["));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("gen2.c"), "--src", "64x48",
                              "--out", "32x24", "--emit-c", "2bad", NULL), 1);
    assert_int_equal(count_entries(g_dir, 0), 0);
}

/* ---- Lens files and views (fxd-map lens, gen --lens, view flags) -------------- */

/* The map sections other than TEXT of two map files are the same bytes:
 * the same map, whatever its provenance says. */
static void assert_same_map_sections(const char *a_path, const char *b_path)
{
    loaded_map a, b;
    uint32_t i;
    load_map(&a, a_path);
    load_map(&b, b_path);
    assert_int_equal(a.map.section_count, b.map.section_count);
    assert_int_equal(a.map.out_width, b.map.out_width);
    assert_int_equal(a.map.out_height, b.map.out_height);
    assert_int_equal(a.map.src_width, b.map.src_width);
    assert_int_equal(a.map.src_height, b.map.src_height);
    for (i = 0; i < a.map.section_count; i++) {
        fxd_map_section sa, sb;
        assert_int_equal(fxd_map_section_get(&a.map, i, &sa), FXD_OK);
        assert_int_equal(fxd_map_section_get(&b.map, i, &sb), FXD_OK);
        assert_int_equal(sa.type, sb.type);
        if (sa.type == FXD_SECT_TEXT)
            continue;
        assert_int_equal(sa.size, sb.size);
        assert_memory_equal(a.buf + sa.offset, b.buf + sb.offset, sa.size);
    }
    free_map(&a);
    free_map(&b);
}

/* 1 when stderr of the last run does not contain `s`. */
static int err_lacks(const char *s)
{
    char *t = (char *)slurp(P("stderr.txt"), NULL);
    int r = t != NULL && strstr(t, s) == NULL;
    if (!r)
        fprintf(stderr, "  (stderr was: %s; did not want '%s')\n", t ? t : "(none)", s);
    free(t);
    return r;
}

/* Number of times `s` occurs in the file. */
static unsigned file_count(const char *path, const char *s)
{
    char *t = (char *)slurp(path, NULL), *p;
    unsigned n = 0;
    if (t == NULL)
        return 0;
    for (p = strstr(t, s); p != NULL; p = strstr(p + 1, s))
        n++;
    free(t);
    return n;
}

#define KB_LENS "--src", "160x120", "--fx", "61.5", "--fy", "61.25", "--skew", "0.002", \
                "--center", "80.25,59.75", "--fov", "190", "--dist",                      \
                "kannala-brandt:0.0254,-0.0067,0.0011,-0.00012"

static void test_lens_write_roundtrip(void **state)
{
    static const double kb[4] = { 0.0254, -0.0067, 0.0011, -0.00012 };
    fxd_lens want, got;
    fxd_distortion d;
    fxd_lens_provenance prov;
    fxd_text_error err;
    fxd_host_image a, b;
    uint8_t *txt;
    size_t len;
    (void)state;
    TR_NEED_BIN();

    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "write", "-o", P("kb.fxdlens"),
                              KB_LENS, "--provenance", "calibrated test rig, RMS 0.2 px",
                              NULL), 0);
    assert_true(err_has("wrote "));
    assert_true(file_has(P("kb.fxdlens"), "provenance: calibrated test rig, RMS 0.2 px\n"));
    assert_true(file_has(P("kb.fxdlens"), "distortion: kannala-brandt\n"));
    /* the file holds exactly the lens the library builds from those numbers */
    txt = slurp(P("kb.fxdlens"), &len);
    assert_non_null(txt);
    assert_int_equal(fxd_lensfile_parse((const char *)txt, len, &got, &prov, &err), FXD_OK);
    free(txt);
    assert_int_equal(prov.source, FXD_LENS_CALIBRATED);
    assert_string_equal(prov.text, "test rig, RMS 0.2 px");
    assert_int_equal(fxd_lens_init_intrinsics(&want, FXD_PROJ_EQUIDISTANT, 160, 120, 61.5, 61.25,
                                              80.25, 59.75, 0.002, 190 * (3.14159265358979323846 / 180.0)),
                     FXD_OK);
    assert_int_equal(fxd_distortion_init(&d, FXD_DIST_KANNALA_BRANDT, kb, 4), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(&want, &d, NULL), FXD_OK);
    assert_true(got.f == want.f && got.fy == want.fy && got.cx == want.cx &&
                got.cy == want.cy && got.skew == want.skew && got.fov == want.fov);
    assert_int_equal(got.dist.model, FXD_DIST_KANNALA_BRANDT);
    assert_memory_equal(got.dist.c, want.dist.c, sizeof want.dist.c);

    /* gen --lens makes the map the flags make, byte for byte */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("kb_file.fxdmap"), "--lens",
                              P("kb.fxdlens"), "--out", "64x48", "--hfov", "100", "--chroma",
                              "jpeg", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("kb_flags.fxdmap"), KB_LENS,
                              "--out", "64x48", "--hfov", "100", "--chroma", "jpeg", NULL), 0);
    assert_same_map_sections(P("kb_file.fxdmap"), P("kb_flags.fxdmap"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("kbm_file.fxdmap"), "--lens",
                              P("kb.fxdlens"), "--out", "64x48", "--kind", "mesh",
                              "--mesh-tolerance", "0.5", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("kbm_flags.fxdmap"), KB_LENS,
                              "--out", "64x48", "--kind", "mesh", "--mesh-tolerance", "0.5",
                              NULL), 0);
    assert_same_map_sections(P("kbm_file.fxdmap"), P("kbm_flags.fxdmap"));
    /* and records the file and its provenance */
    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("kb_file.fxdmap"), NULL),
                     0);
    assert_true(file_has(P("info.txt"), "lens-file: "));
    assert_true(file_has(P("info.txt"), "kb.fxdlens\n"));
    assert_true(file_has(P("info.txt"), "lens-provenance: calibrated test rig, RMS 0.2 px\n"));
    assert_true(file_has(P("info.txt"), "distortion kannala-brandt 0.0254,-0.0067,0.0011,-0.00012"));

    /* the plain lens flags, radius and all, round-trip too */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "write", "-o", P("eq.fxdlens"),
                              "--src", "96x64", "--proj", "equisolid", "--fov", "185", "--radius",
                              "30.5", "--center", "47,31.5", NULL), 0);
    assert_true(file_has(P("eq.fxdlens"), "provenance: nominal\n"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("eq_file.fxdmap"), "--lens",
                              P("eq.fxdlens"), "--out", "40x30", "--kind", "weights", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("eq_flags.fxdmap"), "--src",
                              "96x64", "--proj", "equisolid", "--fov", "185", "--radius", "30.5",
                              "--center", "47,31.5", "--out", "40x30", "--kind", "weights", NULL),
                     0);
    assert_same_map_sections(P("eq_file.fxdmap"), P("eq_flags.fxdmap"));

    /* render --lens renders the same frame as the flags */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("kb_file.ppm"), "--lens",
                              P("kb.fxdlens"), "--ss", "1", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("kb_flags.ppm"), KB_LENS,
                              "--ss", "1", NULL), 0);
    assert_int_equal(fxd_image_load(P("kb_file.ppm"), &a), FXD_OK);
    assert_int_equal(fxd_image_load(P("kb_flags.ppm"), &b), FXD_OK);
    assert_int_equal(a.width, 160);
    assert_int_equal(a.height, 120);
    assert_memory_equal(a.data, b.data, a.stride * a.height);
    fxd_host_image_free(&a);
    fxd_host_image_free(&b);

    /* lens info prints the fields */
    assert_int_equal(run_tool(NULL, P("linfo.txt"), "fxd-map", "lens", "info", P("kb.fxdlens"),
                              NULL), 0);
    assert_true(file_has(P("linfo.txt"), "provenance: calibrated test rig, RMS 0.2 px\n"));
    assert_true(file_has(P("linfo.txt"), "projection: equidistant\n"));
    assert_true(file_has(P("linfo.txt"), "image size: 160x120\n"));
    assert_true(file_has(P("linfo.txt"), "center: 80.25, 59.75 px\n"));
    assert_true(file_has(P("linfo.txt"), "focal: fx 61.5 px, fy 61.25 px\n"));
    assert_true(file_has(P("linfo.txt"), "skew: 0.002\n"));
    assert_true(file_has(P("linfo.txt"), "fov: 190 deg\n"));
    assert_true(file_has(P("linfo.txt"), "distortion: kannala-brandt (k1 k2 k3 k4): 0.0254 -0.0067 0.0011 -0.00012\n"));
    assert_true(file_has(P("linfo.txt"), "max fov: "));
    assert_true(file_has(P("linfo.txt"), "field edge: "));

    /* lens write --lens copies a file with a new provenance */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "write", "-o", P("kb2.fxdlens"),
                              "--lens", P("kb.fxdlens"), "--provenance", "datasheet", NULL), 0);
    assert_true(file_has(P("kb2.fxdlens"), "provenance: datasheet\n"));
    assert_true(file_has(P("kb2.fxdlens"), "coefficients: 0.0254 -0.0067 0.0011 -0.00012\n"));
    assert_int_equal(count_entries(g_dir, 0), 0);
}

static void test_lens_errors(void **state)
{
    (void)state;
    TR_NEED_BIN();
    /* a bad lens file: exit 3 and FILE:LINE: message, from every subcommand */
    spit_str(P("bad.fxdlens"), "fxdlens: 1\nprovenance: nominal\nprojection: equidistant\n"
                               "image_size: 640x480\nfocal: 300\nfov: 180 deg\nfov: 190 deg\n");
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--lens",
                              P("bad.fxdlens"), "--out", "64x48", NULL), 3);
    assert_true(err_has("bad.fxdlens:7: duplicate key 'fov' (first on line 6)"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("x.ppm"), "--lens",
                              P("bad.fxdlens"), NULL), 3);
    assert_true(err_has("bad.fxdlens:7: "));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "info", P("bad.fxdlens"), NULL), 3);
    assert_true(err_has("bad.fxdlens:7: "));
    spit_str(P("fold.fxdlens"), "fxdlens: 1\nprovenance: nominal\nprojection: equidistant\n"
                                "image_size: 640x480\nfocal: 300\nfov: 200 deg\n"
                                "distortion: kannala-brandt\ncoefficients: -0.3 0.01 0 0\n");
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--lens",
                              P("fold.fxdlens"), "--out", "64x48", NULL), 3);
    assert_true(err_has("fold.fxdlens:8: the distortion folds back"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--lens",
                              P("nope.fxdlens"), "--out", "64x48", NULL), 3);
    assert_true(err_has("nope.fxdlens: cannot read the lens file"));
    assert_false(exists(P("x.fxdmap")));

    /* a distortion that folds inside the field: exit 1, where, and the widest --fov */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "640x480", "--focal", "300", "--fov", "200", "--dist",
                              "kannala-brandt:-0.3,0.01,0,0", "--out", "64x48", NULL), 1);
    assert_true(err_has("the distortion folds back at θ = 62.5 deg"));
    assert_true(err_has("use --fov ≤ 124.9 deg"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "write", "-o", P("x.fxdlens"),
                              "--src", "640x480", "--focal", "300", "--fov", "200", "--dist",
                              "kannala-brandt:-0.3,0.01,0,0", NULL), 1);
    assert_true(err_has("folds back"));
    /* within it, and --fov fit inside the fold */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("ok.fxdmap"), "--src",
                              "640x480", "--focal", "300", "--fov", "124", "--dist",
                              "kannala-brandt:-0.3,0.01,0,0", "--out", "64x48", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("ok.fxdmap"), "--src",
                              "640x480", "--focal", "300", "--fov", "fit", "--dist",
                              "kannala-brandt:-0.3,0.01,0,0", "--out", "64x48", NULL), 0);
    assert_true(err_has("124.8"));

    /* flags that do not go together, values out of range: exit 1 */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--lens",
                              P("fold.fxdlens"), "--focal", "300", "--out", "64x48", NULL), 1);
    assert_true(err_has("--focal does not go with it"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "640x480", "--radius", "300", "--dist", "opencv:0.1,0,0,0", "--out",
                              "64x48", NULL), 1);
    assert_true(err_has("--radius does not go with --dist"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "640x480", "--focal", "300", "--dist", "opencv:0.1,0,0", "--out",
                              "64x48", NULL), 1);
    assert_true(err_has("takes 4, 5, 8, 12 or 14 coefficients"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "640x480", "--focal", "300", "--dist", "bogus:1", "--out", "64x48",
                              NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "640x480", "--fx", "300", "--out", "64x48", NULL), 1);
    assert_true(err_has("--fx and --fy go together"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "640x480", "--fov", "fit", "--out", "64x48", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "write", "-o", P("x.fxdlens"),
                              "--src", "640x480", "--provenance", "guessed", NULL), 1);
    assert_true(err_has("calibrated, detected, datasheet, opencv or nominal"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "write", "-o", P("x.fxdlens"),
                              "--src", "640x480", "--provenance", "nominal a # b", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "write", "--src", "640x480", NULL),
                     1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "frob", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "write", "-o",
                              P("nodir/x.fxdlens"), "--src", "640x480", NULL), 5);
    assert_false(exists(P("x.fxdmap")));
    assert_false(exists(P("x.fxdlens")));
    assert_int_equal(count_entries(g_dir, 0), 0);
}

static void test_lens_import(void **state)
{
    static const char yml[] =
        "%YAML:1.0\n"
        "---\n"
        "image_width: 320\n"
        "image_height: 240\n"
        "camera_matrix: !!opencv-matrix\n"
        "   rows: 3\n"
        "   cols: 3\n"
        "   dt: d\n"
        "   data: [ 150., 0., 159.5, 0., 150., 119.5, 0., 0., 1. ]\n"
        "distortion_coefficients: !!opencv-matrix\n"
        "   rows: 4\n"
        "   cols: 1\n"
        "   dt: d\n"
        "   data: [ 0.02, -0.006, 0.001, -0.0001 ]\n";
    loaded_map m;
    (void)state;
    TR_NEED_BIN();
    spit_str(P("calib.yml"), yml);
    /* 4 coefficients fit both models: the file does not say which */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "import", P("calib.yml"), "-o",
                              P("cv.fxdlens"), NULL), 3);
    assert_true(err_has("calib.yml:10: 4 coefficients fit both"));
    assert_true(err_has("--fisheye or --pinhole"));
    assert_false(exists(P("cv.fxdlens")));

    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "import", P("calib.yml"), "-o",
                              P("cv.fxdlens"), "--fisheye", NULL), 0);
    assert_true(file_has(P("cv.fxdlens"), "provenance: opencv cv::fisheye"));
    assert_true(file_has(P("cv.fxdlens"), "projection: equidistant\n"));
    assert_true(file_has(P("cv.fxdlens"), "image_size: 320x240\n"));
    assert_true(file_has(P("cv.fxdlens"), "focal: 150\n"));
    assert_true(file_has(P("cv.fxdlens"), "coefficients: 0.02 -0.006 0.001 -0.0001\n"));
    assert_int_equal(run_tool(NULL, P("linfo.txt"), "fxd-map", "lens", "info", P("cv.fxdlens"),
                              NULL), 0);
    assert_true(file_has(P("linfo.txt"), "provenance: opencv "));
    assert_true(file_has(P("linfo.txt"), "distortion: kannala-brandt"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("cv.fxdmap"), "--lens",
                              P("cv.fxdlens"), "--out", "80x60", "--fit", "0", NULL), 0);
    assert_true(err_has("100.0% of output pixels valid"));
    load_map(&m, P("cv.fxdmap"));
    assert_int_equal(m.map.src_width, 320);
    assert_int_equal(m.map.src_height, 240);
    free_map(&m);

    /* the pinhole reading, another size and field */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "import", P("calib.yml"), "-o",
                              P("ph.fxdlens"), "--pinhole", "--src", "640x480", "--fov", "100",
                              NULL), 0);
    assert_true(file_has(P("ph.fxdlens"), "projection: rectilinear\n"));
    assert_true(file_has(P("ph.fxdlens"), "image_size: 640x480\n"));
    assert_true(file_has(P("ph.fxdlens"), "fov: 100 deg\n"));
    assert_true(file_has(P("ph.fxdlens"), "distortion: opencv\n"));

    /* errors: the line (3), an unreadable file (3), an unwritable output (5) */
    spit_str(P("bad.yml"), "%YAML:1.0\n---\ncamera_matrix: [ 1, 2 ]\n");
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "import", P("bad.yml"), "-o",
                              P("x.fxdlens"), NULL), 3);
    assert_true(err_has("bad.yml:3: camera_matrix: 2 numbers, expected 9"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "import", P("nope.yml"), "-o",
                              P("x.fxdlens"), NULL), 3);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "import", P("calib.yml"), "-o",
                              P("nodir/x.fxdlens"), "--fisheye", NULL), 5);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "import", P("calib.yml"), "-o",
                              P("x.fxdlens"), "--fisheye", "--pinhole", NULL), 1);
    assert_false(exists(P("x.fxdlens")));
    assert_int_equal(count_entries(g_dir, 0), 0);
}

static void test_views(void **state)
{
    loaded_map m;
    (void)state;
    TR_NEED_BIN();
    /* perspective, panned, tilted and rolled on a wall */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("ptz.fxdmap"), "--src",
                              "96x96", "--fov", "200", "--out", "48x32", "--hfov", "80", "--pan",
                              "45", "--tilt", "-20", "--roll", "5", NULL), 0);
    assert_true(err_has("48x32 perspective view"));
    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("ptz.fxdmap"), NULL), 0);
    assert_true(file_has(P("info.txt"),
                         "view: perspective, out 48x32, f 28.602"));
    assert_true(file_has(P("info.txt"), "mount wall, yaw 45 pitch -20 roll 5 deg\n"));
    /* a 360-degree panorama of a ceiling lens, the defaults */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("pano.fxdmap"), "--src",
                              "96x96", "--fov", "200", "--mount", "ceiling", "--view", "panorama",
                              "--out", "96x24", NULL), 0);
    assert_true(err_has("96x24 panorama view"));
    assert_true(err_has("100.0% of output pixels valid"));
    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("pano.fxdmap"), NULL), 0);
    assert_true(file_has(P("info.txt"), "view: panorama, out 96x24, azimuth -180..180 deg, "
                                        "elevation -60..10 deg, vmap tan, mount ceiling"));
    /* given angles, the floor, angle mapping */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("pano2.fxdmap"), "--src",
                              "96x96", "--fov", "190", "--mount", "floor", "--view", "panorama",
                              "--out", "64x16", "--azimuth", "-90,90", "--vmap", "angle", NULL),
                     0);
    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("pano2.fxdmap"), NULL), 0);
    assert_true(file_has(P("info.txt"), "azimuth -90..90 deg, elevation -5..60 deg, vmap angle, "
                                        "mount floor"));
    /* equirect */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("eq.fxdmap"), "--src",
                              "96x96", "--fov", "200", "--view", "equirect", "--out", "50x40",
                              "--lon", "-100,100", "--lat", "-1.5rad,1.5rad", "--chroma", "jpeg",
                              NULL), 0);
    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("eq.fxdmap"), NULL), 0);
    assert_true(file_has(P("info.txt"), "view: equirect, out 50x40, longitude -100..100 deg, "
                                        "latitude -85.94"));
    load_map(&m, P("eq.fxdmap"));
    assert_int_equal(m.map.out_width, 50);
    assert_int_equal(m.map.chroma.type, FXD_SECT_COORD);
    free_map(&m);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("eqm.fxdmap"), "--src",
                              "96x96", "--fov", "200", "--view", "equirect", "--out", "64x48",
                              "--kind", "mesh", "--mesh-tolerance", "1", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "info", P("eqm.fxdmap"), NULL), 0);

    /* render --mount ceiling is the library's picture of that mount */
    {
        fxd_lens lens;
        fxd_host_image img;
        uint8_t *ref;
        assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("ceil.ppm"), "--src",
                                  "64x48", "--fov", "200", "--mount", "ceiling", "--ss", "2",
                                  NULL), 0);
        assert_int_equal(fxd_image_load(P("ceil.ppm"), &img), FXD_OK);
        assert_int_equal(fxd_lens_init_circle(&lens, FXD_PROJ_EQUIDISTANT, 64, 48, 31.5, 23.5, 24,
                                              200 * (3.14159265358979323846 / 180.0)),
                         FXD_OK);
        ref = malloc(64 * 48 * 3);
        assert_non_null(ref);
        assert_int_equal(fxd_scene_render_rgb_mount(&lens, FXD_MOUNT_CEILING, 2, ref, 64 * 3),
                         FXD_OK);
        assert_memory_equal(img.data, ref, 64 * 48 * 3);
        assert_int_equal(fxd_scene_render_rgb_mount(&lens, FXD_MOUNT_WALL, 2, ref, 64 * 3),
                         FXD_OK);
        assert_true(memcmp(img.data, ref, 64 * 48 * 3) != 0);
        free(ref);
        fxd_host_image_free(&img);
    }

    /* flags of one view type with another, and bad values: exit 1 */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "96x96", "--view", "panorama", "--hfov", "90", "--out", "64x16",
                              NULL), 1);
    assert_true(err_has("--hfov goes with perspective views"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "96x96", "--lon", "-90,90", "--out", "64x16", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "96x96", "--view", "equirect", "--azimuth", "-90,90", "--out",
                              "64x16", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "96x96", "--fit", "0", "--hfov", "90", "--out", "64x16", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "96x96", "--fit-cap", "70", "--out", "64x16", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "96x96", "--fit", "1.5", "--out", "64x16", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "96x96", "--mount", "sky", "--out", "64x16", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "96x96", "--view", "panorama", "--azimuth", "90,-90", "--out",
                              "64x16", NULL), 1);
    assert_true(err_has("a panorama needs A0 < A1"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "96x96", "--view", "panorama", "--elevation", "-60", "--out",
                              "64x16", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "96x96", "--pan", "10", "--pan", "20", "--out", "64x16", NULL), 1);
    assert_false(exists(P("x.fxdmap")));
}

static void test_quad_dual_fit(void **state)
{
    loaded_map m;
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("qc.ppm"), "--src",
                              "128x128", "--fov", "200", "--mount", "ceiling", "--ss", "1", NULL),
                     0);
    /* a quad: four cells of half the size, panned 0, 90, 180, 270 */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("quad.fxdmap"), "--src",
                              "128x128", "--fov", "200", "--mount", "ceiling", "--quad", "--out",
                              "160x90", "--hfov", "90", "--tilt", "-30", "--pan", "10", NULL), 0);
    assert_true(err_has("160x90 quad layout of 4 perspective views of 80x45"));
    assert_true(err_has("100.0% of output pixels valid"));
    load_map(&m, P("quad.fxdmap"));
    assert_int_equal(m.map.out_width, 160);
    assert_int_equal(m.map.out_height, 90);
    free_map(&m);
    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("quad.fxdmap"), NULL), 0);
    assert_true(file_has(P("info.txt"), "layout: quad, 2x2 cells of 80x45\n"));
    assert_int_equal(file_count(P("info.txt"), "  view: perspective, out 80x45"), 4);
    assert_true(file_has(P("info.txt"), "yaw 10 pitch -30 roll 0 deg; at 0,0\n"));
    assert_true(file_has(P("info.txt"), "yaw 100 pitch -30 roll 0 deg; at 80,0\n"));
    assert_true(file_has(P("info.txt"), "yaw 190 pitch -30 roll 0 deg; at 0,45\n"));
    assert_true(file_has(P("info.txt"), "yaw 280 pitch -30 roll 0 deg; at 80,45\n"));
    /* its top-right cell is the single view panned 100 degrees */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("q1.fxdmap"), "--src",
                              "128x128", "--fov", "200", "--mount", "ceiling", "--out", "80x45",
                              "--hfov", "90", "--tilt", "-30", "--pan", "100", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("quad.fxdmap"), "-i", P("qc.ppm"),
                              "-o", P("quad.ppm"), NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("q1.fxdmap"), "-i", P("qc.ppm"),
                              "-o", P("q1.ppm"), NULL), 0);
    {
        fxd_host_image q, one;
        uint32_t y;
        assert_int_equal(fxd_image_load(P("quad.ppm"), &q), FXD_OK);
        assert_int_equal(fxd_image_load(P("q1.ppm"), &one), FXD_OK);
        for (y = 0; y < 45; y++)
            assert_memory_equal(q.data + y * q.stride + 80 * 3, one.data + y * one.stride,
                                80 * 3);
        fxd_host_image_free(&q);
        fxd_host_image_free(&one);
    }
    /* a dual panorama: two cells of W x H/2, the azimuth range split */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("dual.fxdmap"), "--src",
                              "128x128", "--fov", "200", "--mount", "ceiling", "--dual", "--out",
                              "128x64", "--chroma", "mpeg2", NULL), 0);
    assert_true(err_has("128x64 dual layout of 2 panorama views of 128x32"));
    load_map(&m, P("dual.fxdmap"));
    assert_int_equal(m.map.out_width, 128);
    assert_int_equal(m.map.out_height, 64);
    assert_int_equal(m.map.chroma_siting, FXD_SITING_LEFT);
    free_map(&m);
    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("dual.fxdmap"), NULL), 0);
    assert_true(file_has(P("info.txt"), "layout: dual, 1x2 cells of 128x32\n"));
    assert_true(file_has(P("info.txt"), "view: panorama, out 128x32, azimuth -180..0 deg"));
    assert_true(file_has(P("info.txt"), "; at 0,0\n"));
    assert_true(file_has(P("info.txt"), "view: panorama, out 128x32, azimuth 0..180 deg"));
    assert_true(file_has(P("info.txt"), "; at 0,32\n"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("dual2.fxdmap"), "--src",
                              "128x128", "--fov", "200", "--mount", "floor", "--view", "panorama",
                              "--dual", "--out", "96x40", "--azimuth", "-90,90", NULL), 0);
    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("dual2.fxdmap"), NULL), 0);
    assert_true(file_has(P("info.txt"), "azimuth -90..0 deg"));
    assert_true(file_has(P("info.txt"), "azimuth 0..90 deg"));
    /* layouts that cannot be: odd sizes, the wrong view type, both at once */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "128x128", "--quad", "--out", "161x90", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "128x128", "--dual", "--out", "128x63", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "128x128", "--quad", "--view", "panorama", "--out", "128x64", NULL),
                     1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "128x128", "--dual", "--view", "equirect", "--out", "128x64", NULL),
                     1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "128x128", "--dual", "--quad", "--out", "128x64", NULL), 1);
    /* a mesh of a layout interpolates across its seams: refused, with the reason */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "128x128", "--fov", "200", "--mount", "ceiling", "--quad", "--out",
                              "160x90", "--kind", "mesh", NULL), 1);
    assert_true(err_has("seams"));
    assert_false(exists(P("x.fxdmap")));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("qm.fxdmap"), "--src",
                              "128x128", "--fov", "200", "--mount", "ceiling", "--quad", "--out",
                              "160x90", "--kind", "mesh", "--mesh-step", "3", NULL), 0);
    assert_true(err_has("warning: the mesh interpolates across the seams"));
    load_map(&m, P("qm.fxdmap"));
    assert_int_equal(m.map.full.type, FXD_SECT_MESH);
    free_map(&m);

    /* --fit 0: no invalid pixel, also where the plain view has some */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("wide.fxdmap"), "--src",
                              "160x120", "--fov", "120", "--out", "80x60", "--hfov", "150", NULL),
                     0);
    assert_true(err_has("% of output pixels valid"));
    assert_true(err_lacks("100.0% of output pixels valid"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("fit0.fxdmap"), "--src",
                              "160x120", "--fov", "120", "--out", "80x60", "--fit", "0", NULL), 0);
    assert_true(err_has("100.0% of output pixels valid"));
    /* balance 1 shows the whole 120-degree field: a border of invalid pixels */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("fit1w.fxdmap"), "--src",
                              "160x120", "--fov", "120", "--out", "80x60", "--fit", "1", NULL), 0);
    assert_true(err_has("% of output pixels valid"));
    assert_true(err_lacks("100.0% of output pixels valid"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("fit0t.fxdmap"), "--src",
                              "160x160", "--fov", "200", "--mount", "ceiling", "--pan", "30",
                              "--tilt", "-45", "--out", "64x36", "--fit", "0", "--kind", "mesh",
                              "--mesh-tolerance", "1", NULL), 0);
    assert_true(err_has("100.0% of output pixels valid"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("fitq.fxdmap"), "--src",
                              "160x160", "--fov", "200", "--mount", "ceiling", "--tilt", "-40",
                              "--quad", "--out", "128x72", "--fit", "0", NULL), 0);
    assert_true(err_has("100.0% of output pixels valid"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("fit1.fxdmap"), "--src",
                              "160x120", "--fov", "180", "--out", "80x60", "--fit", "1",
                              "--fit-cap", "60", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "info", P("fit1.fxdmap"), NULL), 0);
    assert_int_equal(count_entries(g_dir, 0), 0);
}

static void test_detect_preview(void **state)
{
    fxd_lens lens;
    fxd_lens_provenance prov;
    fxd_text_error err;
    fxd_host_image img, bg;
    uint8_t *txt;
    size_t len, i, diff = 0;
    (void)state;
    TR_NEED_BIN();
    /* a 190-degree lens whose circle (radius 90) sits off-centre in the frame */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("circ.ppm"), "--src",
                              "256x200", "--fov", "190", "--radius", "90", "--center",
                              "130.25,97.5", "--ss", "2", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "detect", P("circ.ppm"), "-o",
                              P("det.fxdlens"), "--fov", "190", NULL), 0);
    assert_true(err_has("image circle, robust fit: centre 130."));
    txt = slurp(P("det.fxdlens"), &len);
    assert_non_null(txt);
    assert_int_equal(fxd_lensfile_parse((const char *)txt, len, &lens, &prov, &err), FXD_OK);
    free(txt);
    assert_int_equal(prov.source, FXD_LENS_DETECTED);
    assert_non_null(strstr(prov.text, "robust fit"));
    assert_int_equal(lens.width, 256);
    assert_int_equal(lens.height, 200);
    assert_true(fabs(lens.cx - 130.25) < 0.25 && fabs(lens.cy - 97.5) < 0.25);
    assert_true(fabs(lens.fov - 190 * (3.14159265358979323846 / 180.0)) < 1e-12);
    assert_true(fabs(lens.f * (95 * (3.14159265358979323846 / 180.0)) - 90) < 0.5);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "detect", P("circ.ppm"), "-o",
                              P("detf.fxdlens"), "--method", "fast", "--threshold", "20",
                              "--proj", "equisolid", NULL), 0);
    assert_true(file_has(P("detf.fxdlens"), "provenance: detected image circle, fast"));
    assert_true(file_has(P("detf.fxdlens"), "projection: equisolid\n"));
    /* no circle (3), bad flags (1) */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("dark.ppm"), "--src",
                              "64x64", "--fov", "10", "--radius", "0.5", "--ss", "1", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "detect", P("dark.ppm"), "-o",
                              P("x.fxdlens"), NULL), 3);
    assert_true(err_has("no image circle found"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "detect", P("nope.ppm"), "-o",
                              P("x.fxdlens"), NULL), 3);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "detect", P("circ.ppm"), "-o",
                              P("x.fxdlens"), "--threshold", "20", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "detect", P("circ.ppm"), "-o",
                              P("x.fxdlens"), "--proj", "orthographic", "--fov", "190", NULL), 1);
    assert_false(exists(P("x.fxdlens")));

    /* gen --center auto: the lens of the circle found in --frame */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("auto.fxdmap"), "--center",
                              "auto", "--frame", P("circ.ppm"), "--fov", "190", "--out", "64x48",
                              NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("det.fxdmap"), "--lens",
                              P("det.fxdlens"), "--out", "64x48", NULL), 0);
    assert_same_map_sections(P("auto.fxdmap"), P("det.fxdmap"));
    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("auto.fxdmap"), NULL),
                     0);
    assert_true(file_has(P("info.txt"), "lens-circle: "));
    assert_true(file_has(P("info.txt"), "circ.ppm: image circle, robust fit: centre 130."));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "lens", "write", "-o", P("auto.fxdlens"),
                              "--center", "auto", "--frame", P("circ.ppm"), "--fov", "190", NULL),
                     0);
    assert_true(file_has(P("auto.fxdlens"), "provenance: detected image circle, robust fit"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--center",
                              "auto", "--out", "64x48", NULL), 1);
    assert_true(err_has("--frame IMAGE"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "128x100", "--center", "auto", "--frame", P("circ.ppm"), "--out",
                              "64x48", NULL), 4);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--src",
                              "256x200", "--frame", P("circ.ppm"), "--out", "64x48", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("x.fxdmap"), "--center",
                              "auto", "--frame", P("dark.ppm"), "--out", "64x48", NULL), 3);
    assert_false(exists(P("x.fxdmap")));

    /* preview: the footprint on the frame, the scale map of the view */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "preview", "-o", P("fp.ppm"), "--scale",
                              P("sc.ppm"), "--lens", P("det.fxdlens"), "--frame", P("circ.ppm"),
                              "--out", "96x64", "--pan", "20", "--hfov", "100", "--dim", "0.5",
                              NULL), 0);
    assert_true(err_has("footprint of the 96x64 perspective view"));
    assert_true(err_has("area scale "));
    assert_int_equal(fxd_image_load(P("fp.ppm"), &img), FXD_OK);
    assert_int_equal(fxd_image_load(P("circ.ppm"), &bg), FXD_OK);
    assert_int_equal(img.width, 256);
    assert_int_equal(img.height, 200);
    for (i = 0; i < img.stride * img.height; i++) /* dimmed to half, lines drawn */
        diff += img.data[i] != (uint8_t)((bg.data[i] + 1) / 2) &&
                img.data[i] != (uint8_t)(bg.data[i] / 2);
    assert_true(diff > 200);
    assert_true(diff * 4 < img.stride * img.height);
    fxd_host_image_free(&img);
    fxd_host_image_free(&bg);
    assert_int_equal(fxd_image_load(P("sc.ppm"), &img), FXD_OK);
    assert_int_equal(img.width, 96);
    assert_int_equal(img.height, 64);
    fxd_host_image_free(&img);
    /* a layout on the rendered scene, other scale measures */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "preview", "-o", P("fq.ppm"), "--scale",
                              P("sq.ppm"), "--src", "128x128", "--fov", "200", "--mount",
                              "ceiling", "--quad", "--out", "128x72", "--tilt", "-30",
                              "--measure", "max", "--no-legend", "--grid", "4", "--border-px",
                              "3", NULL), 0);
    assert_true(err_has("footprint of the 128x72 quad layout on the 128x128 test scene"));
    assert_true(err_has("max scale "));
    assert_int_equal(fxd_image_load(P("sq.ppm"), &img), FXD_OK);
    assert_int_equal(img.width, 128);
    assert_int_equal(img.height, 72);
    fxd_host_image_free(&img);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "preview", "--scale", P("sd.ppm"), "--src",
                              "128x128", "--fov", "200", "--mount", "floor", "--dual", "--out",
                              "128x64", "--measure", "min", "--no-contours", NULL), 0);
    /* flags: nothing to write, bad values, a frame of another size */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "preview", "--src", "128x128", "--out",
                              "64x48", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "preview", "-o", P("x.ppm"), "--src",
                              "128x128", "--out", "64x48", "--border-px", "9", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "preview", "-o", P("x.ppm"), "--src",
                              "128x128", "--out", "64x48", "--dim", "2", NULL), 1);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "preview", "-o", P("x.ppm"), "--src",
                              "128x128", "--frame", P("circ.ppm"), "--out", "64x48", NULL), 4);
    assert_false(exists(P("x.ppm")));
    assert_int_equal(count_entries(g_dir, 0), 0);
}

/* Every flag a subcommand's --help lists appears in one of its examples. */
static void help_flags_have_examples(const char *sub1, const char *sub2)
{
    char *t, *ex, *p;
    if (sub2 != NULL)
        assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-map", sub1, sub2, "--help", NULL), 0);
    else
        assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-map", sub1, "--help", NULL), 0);
    t = (char *)slurp(P("help.txt"), NULL);
    assert_non_null(t);
    assert_non_null(strstr(t, "EXIT CODES"));
    ex = strstr(t, "\nExample");
    assert_non_null(ex);
    *ex++ = '\0';
    for (p = t; (p = strstr(p, "\n  -")) != NULL; p++) {
        char flag[40];
        const char *q = p + 3, *s;
        size_t n;
        int found = 0;
        if (strncmp(q, "o, ", 3) == 0 || strncmp(q, "h, ", 3) == 0)
            q += 3;
        if (q[0] != '-' || q[1] != '-')
            continue;
        for (;;) { /* each --flag at the start of the line ("--fx FX --fy FY") */
            n = strspn(q + 2, "abcdefghijklmnopqrstuvwxyz0123456789-") + 2;
            if (n >= sizeof flag)
                break;
            memcpy(flag, q, n);
            flag[n] = '\0';
            if (strcmp(flag, "--help") != 0) {
                found = 0;
                for (s = strstr(ex, flag); s != NULL; s = strstr(s + 1, flag))
                    if (s[n] == ' ' || s[n] == '=' || s[n] == '\n')
                        found = 1;
                if (!found)
                    fprintf(stderr, "  fxd-map %s %s --help: %s is in no example\n", sub1,
                            sub2 ? sub2 : "", flag);
                assert_true(found);
            }
            q = strstr(q + n, " --");
            if (q == NULL || q > strchr(p + 1, '\n'))
                break;
            q++;
        }
    }
    free(t);
}

static void test_lens_view_help(void **state)
{
    (void)state;
    TR_NEED_BIN();
    help_flags_have_examples("gen", NULL);
    help_flags_have_examples("render", NULL);
    help_flags_have_examples("emit-c", NULL);
    help_flags_have_examples("lens", "write");
    help_flags_have_examples("lens", "import");
    help_flags_have_examples("lens", "info");
    help_flags_have_examples("detect", NULL);
    help_flags_have_examples("preview", NULL);
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-map", "lens", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "fxd-map lens import"));
    assert_true(file_has(P("help.txt"), "EXIT CODES"));
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-map", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "fxd-map lens write"));
    assert_true(file_has(P("help.txt"), "--lens FILE"));
    assert_true(file_has(P("help.txt"), "--quad"));
}

/* ---- packed 4:2:2 ------------------------------------------------------------
 * fxd-map gen --chroma 422 (dense and mesh), fxd-map info, and fxd-apply
 * --src-format yuyv|uyvy on raw frames, compared with the in-process remap. */
static void check_raw422(const char *map_path, fxd_pixfmt fmt, const char *in_path,
                         const char *out_path, unsigned frames, const fxd_fill *fill)
{
    loaded_map m;
    size_t ilen, olen, ib, ob;
    uint8_t *in, *out, *ref;
    unsigned f;
    load_map(&m, map_path);
    ib = fxd_image_packed_size(fmt, m.map.src_width, m.map.src_height);
    ob = fxd_image_packed_size(fmt, m.map.out_width, m.map.out_height);
    in = slurp(in_path, &ilen);
    out = slurp(out_path, &olen);
    assert_int_equal(ilen, ib * frames);
    assert_int_equal(olen, ob * frames);
    ref = malloc(ob);
    assert_non_null(ref);
    for (f = 0; f < frames; f++) {
        fxd_image si, di;
        fxd_const_image cs;
        fxd_fill def = fxd_fill_default(fmt);
        const fxd_fill *use = fill != NULL ? fill : &def;
        memset(ref, use->v[0], ob); /* the tool's unpaired Y of an odd width */
        assert_int_equal(fxd_image_wrap_packed(&si, fmt, m.map.src_width, m.map.src_height,
                                               in + f * ib), FXD_OK);
        assert_int_equal(fxd_image_wrap_packed(&di, fmt, m.map.out_width, m.map.out_height, ref),
                         FXD_OK);
        cs = fxd_image_const(&si);
        assert_int_equal(fxd_remap_frame(&m.map, &cs, &di, use), FXD_OK);
        assert_memory_equal(ref, out + f * ob, ob);
    }
    free(ref);
    free(in);
    free(out);
    free_map(&m);
}

static void test_packed422_apply(void **state)
{
    loaded_map m;
    size_t n = fxd_image_packed_size(FXD_PIX_YUYV, 61, 40) * 3u, i;
    uint8_t *raw = malloc(n);
    uint32_t x = 12345u;
    fxd_fill fill = {{200, 30, 220, 0}};
    (void)state;
    TR_NEED_BIN();
    assert_non_null(raw);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("p422.fxdmap"), "--src",
                              "61x40", "--fov", "185", "--out", "47x30", "--hfov", "100",
                              "--chroma", "422", NULL), 0);
    assert_true(err_has("chroma plane for 422"));
    load_map(&m, P("p422.fxdmap"));
    assert_int_equal(m.map.chroma_siting, FXD_SITING_422);
    assert_int_equal(m.map.chroma.width, 24);
    assert_int_equal(m.map.chroma.height, 30);
    assert_int_equal(m.map.chroma.src_width, 31);
    assert_int_equal(m.map.chroma.src_height, 40);
    free_map(&m);
    assert_int_equal(run_tool(NULL, P("info.txt"), "fxd-map", "info", P("p422.fxdmap"), NULL), 0);
    assert_true(file_has(P("info.txt"), "chroma siting: 422"));
    assert_true(file_has(P("info.txt"), "plane chroma 4:2:2 (2)"));
    assert_true(file_has(P("info.txt"), "24x30 entries"));
    assert_true(file_has(P("info.txt"), "chroma 422"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("p422m.fxdmap"), "--src",
                              "61x40", "--fov", "185", "--out", "47x30", "--hfov", "100",
                              "--chroma", "422", "--kind", "mesh", "--mesh-tolerance", "2", NULL),
                     0);
    load_map(&m, P("p422m.fxdmap"));
    assert_int_equal(m.map.chroma.type, FXD_SECT_MESH);
    assert_int_equal(m.map.chroma.height, 30);
    free_map(&m);

    for (i = 0; i < n; i++) {
        x ^= x << 13, x ^= x >> 17, x ^= x << 5;
        raw[i] = (uint8_t)(x >> 24);
    }
    spit(P("in.yuyv"), raw, n);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("p422.fxdmap"), "--src-format",
                              "yuyv", "-i", P("in.yuyv"), "-o", P("out.yuyv"), NULL), 0);
    assert_true(err_has("3 frames in, 3 frames out"));
    check_raw422(P("p422.fxdmap"), FXD_PIX_YUYV, P("in.yuyv"), P("out.yuyv"), 3, NULL);
    /* UYVY on stdin, a fill, three threads; the mesh map */
    assert_int_equal(run_tool(P("in.yuyv"), P("out.uyvy"), "fxd-apply", "-m", P("p422m.fxdmap"),
                              "--src-format", "uyvy", "--fill", "200,30,220", "--threads", "3",
                              NULL), 0);
    check_raw422(P("p422m.fxdmap"), FXD_PIX_UYVY, P("in.yuyv"), P("out.uyvy"), 3, &fill);
    /* a 4:2:0 map, a truncated frame, an unknown format */
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("p420.fxdmap"), "--src",
                              "61x40", "--out", "47x30", "--chroma", "jpeg", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("p420.fxdmap"), "--src-format",
                              "yuyv", "-i", P("in.yuyv"), "-o", P("bad.yuyv"), NULL), 4);
    assert_true(err_has("--chroma 422"));
    assert_false(exists(P("bad.yuyv")));
    spit(P("short.yuyv"), raw, n - 7u);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("p422.fxdmap"), "--src-format",
                              "yuyv", "-i", P("short.yuyv"), "-o", P("bad.yuyv"), NULL), 3);
    assert_true(err_has("inside frame 3"));
    assert_false(exists(P("bad.yuyv")));
    assert_int_equal(count_entries(g_dir, 0), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("p422.fxdmap"), "--src-format",
                              "i422", "-i", P("in.yuyv"), NULL), 1);
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-apply", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "--src-format"));
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-map", "gen", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "422: a 4:2:2 chroma plane"));
    free(raw);
}

/* fxd-apply takes its input as -i IN or as the one argument IN ('-' for
 * stdin, as ffmpeg users type it): the same bytes either way; -i with an
 * argument, or two arguments, is a usage error. */
/* --kernel K and FXD_KERNEL: every kernel this build and CPU have gives the
 * scalar kernel's bytes; an unknown one, or one the build lacks, is a usage
 * error that names the ones it has; the flag wins over the variable. */
static void test_kernel_flag(void **state)
{
    static const char *const names[] = {"scalar", "sse2", "avx2", "neon"};
    size_t k;
    int have = 0;
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("kf.ppm"), "--src",
                              "96x96", "--ss", "1", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("kf.fxdmap"), "--src",
                              "96x96", "--out", "70x50", "--hfov", "120", NULL),
                     0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("kf.fxdmap"), P("kf.ppm"),
                              "--kernel", "scalar", "-o", P("kf_scalar.ppm"), NULL), 0);
    for (k = 1; k < sizeof names / sizeof names[0]; k++) {
        char out[64];
        int rc;
        snprintf(out, sizeof out, "kf_%s.ppm", names[k]);
        rc = run_tool(NULL, NULL, "fxd-apply", "-m", P("kf.fxdmap"), P("kf.ppm"), "--kernel",
                      names[k], "-o", P(out), NULL);
        if (rc == 1) {
            assert_true(err_has("is not in this build or CPU (it has: scalar"));
            assert_false(exists(P(out)));
            continue;
        }
        assert_int_equal(rc, 0);
        assert_true(same_bytes(P("kf_scalar.ppm"), P(out)));
        have++;
        /* the same through the environment */
        assert_int_equal(setenv("FXD_KERNEL", names[k], 1), 0);
        rc = run_tool(NULL, NULL, "fxd-apply", "-m", P("kf.fxdmap"), P("kf.ppm"), "-o",
                      P("kf_env.ppm"), NULL);
        assert_int_equal(unsetenv("FXD_KERNEL"), 0);
        assert_int_equal(rc, 0);
        assert_true(same_bytes(P("kf_scalar.ppm"), P("kf_env.ppm")));
    }
    print_message("kernels beside scalar in this build and CPU: %d\n", have);
    /* unknown: exit 1, named, nothing written; the flag wins over FXD_KERNEL */
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("kf.fxdmap"), P("kf.ppm"),
                              "--kernel", "avx9", "-o", P("kf_bad.ppm"), NULL), 1);
    assert_true(err_has("fxd-apply: --kernel: unknown kernel 'avx9'"));
    assert_false(exists(P("kf_bad.ppm")));
    assert_int_equal(setenv("FXD_KERNEL", "bogus", 1), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("kf.fxdmap"), P("kf.ppm"), "-o",
                              P("kf_bad.ppm"), NULL), 1);
    assert_true(err_has("FXD_KERNEL: unknown kernel 'bogus'"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("kf.fxdmap"), P("kf.ppm"),
                              "--kernel", "scalar", "-o", P("kf_flag.ppm"), NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("kf2.fxdmap"), "--src",
                              "96x96", "--out", "70x50", NULL), 1);
    assert_true(err_has("FXD_KERNEL: unknown kernel 'bogus'"));
    assert_int_equal(unsetenv("FXD_KERNEL"), 0);
    assert_true(same_bytes(P("kf_scalar.ppm"), P("kf_flag.ppm")));
    assert_false(exists(P("kf_bad.ppm")));
    /* every remapping tool says so in its help */
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-apply", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "--kernel K"));
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-bench", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "--kernel K"));
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-map", "gen", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "--kernel K"));
}

static void test_positional_input(void **state)
{
    (void)state;
    TR_NEED_BIN();
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "render", "-o", P("pi.ppm"), "--src",
                              "64x48", "--ss", "1", "--y4m", P("pi.y4m"), "--frames", "3",
                              "--chroma", "mpeg2", NULL), 0);
    assert_int_equal(run_tool(NULL, NULL, "fxd-map", "gen", "-o", P("pi.fxdmap"), "--src",
                              "64x48", "--out", "40x30", "--hfov", "120", "--chroma", "mpeg2",
                              NULL), 0);

    /* an image: -i IN, IN after the flags, IN before them */
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("pi.fxdmap"), "-i", P("pi.ppm"),
                              "-o", P("pi_i.ppm"), NULL), 0);
    check_image_remap(P("pi.fxdmap"), P("pi.ppm"), P("pi_i.ppm"), NULL);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("pi.fxdmap"), P("pi.ppm"), "-o",
                              P("pi_pos.ppm"), NULL), 0);
    assert_true(same_bytes(P("pi_i.ppm"), P("pi_pos.ppm")));
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", P("pi.ppm"), "-m", P("pi.fxdmap"), "-o",
                              P("pi_pos2.ppm"), NULL), 0);
    assert_true(same_bytes(P("pi_i.ppm"), P("pi_pos2.ppm")));

    /* a Y4M stream: -i IN -o OUT, IN -o OUT, and '-' -o '-' through a pipe */
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("pi.fxdmap"), "-i", P("pi.y4m"),
                              "-o", P("pi_i.y4m"), NULL), 0);
    check_stream_remap(P("pi.fxdmap"), P("pi.y4m"), P("pi_i.y4m"), 3, FXD_Y4M_420MPEG2);
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("pi.fxdmap"), P("pi.y4m"), "-o",
                              P("pi_pos.y4m"), NULL), 0);
    assert_true(same_bytes(P("pi_i.y4m"), P("pi_pos.y4m")));
    assert_int_equal(run_piped(P("pi.y4m"), P("pi_dash.y4m"), "fxd-apply", "-m", P("pi.fxdmap"),
                               "-", "-o", "-", NULL), 0);
    assert_true(err_has("fxd-apply: 3 frames in, 3 frames out"));
    assert_true(same_bytes(P("pi_i.y4m"), P("pi_dash.y4m")));
    /* '-i -' as before, and '-' after '--' */
    assert_int_equal(run_piped(P("pi.y4m"), P("pi_idash.y4m"), "fxd-apply", "-m",
                               P("pi.fxdmap"), "-i", "-", "-o", "-", NULL), 0);
    assert_true(same_bytes(P("pi_i.y4m"), P("pi_idash.y4m")));
    assert_int_equal(run_piped(P("pi.y4m"), P("pi_ddash.y4m"), "fxd-apply", "-m",
                               P("pi.fxdmap"), "-o", "-", "--", "-", NULL), 0);
    assert_true(same_bytes(P("pi_i.y4m"), P("pi_ddash.y4m")));

    /* -i and an argument (in either order), two arguments: exit 1, why, no output */
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("pi.fxdmap"), "-i", P("pi.y4m"),
                              P("pi.ppm"), "-o", P("pi_bad.y4m"), NULL), 1);
    assert_true(err_has("fxd-apply: one input only, but it is given twice: -i '"));
    assert_true(err_has("pi.y4m' and the argument '"));
    assert_true(err_has("Try 'fxd-apply --help'."));
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("pi.fxdmap"), "-", "-i",
                              P("pi.y4m"), "-o", P("pi_bad.y4m"), NULL), 1);
    assert_true(err_has("given twice"));
    assert_int_equal(run_tool(NULL, NULL, "fxd-apply", "-m", P("pi.fxdmap"), P("pi.y4m"),
                              P("pi.ppm"), "-o", P("pi_bad.y4m"), NULL), 1);
    assert_true(err_has("fxd-apply: one input only, but '"));
    assert_true(err_has("are both input arguments"));
    assert_true(err_has("Try 'fxd-apply --help'."));
    assert_false(exists(P("pi_bad.y4m")));
    assert_int_equal(count_entries(g_dir, 0), 0);

    /* the help says so */
    assert_int_equal(run_tool(NULL, P("help.txt"), "fxd-apply", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "[-i IN | IN]"));
    assert_true(file_has(P("help.txt"), "fxd-apply -m v.fxdmap - -o -"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_help_and_usage),
        cmocka_unit_test(test_gen_info),
        cmocka_unit_test(test_render_dewarp_image),
        cmocka_unit_test(test_y4m_jpeg),
        cmocka_unit_test(test_y4m_mpeg2),
        cmocka_unit_test(test_y4m_paldv),
        cmocka_unit_test(test_y4m_mono),
        cmocka_unit_test(test_mono_default_fill),
        cmocka_unit_test(test_siting_mismatch),
        cmocka_unit_test(test_size_mismatch),
        cmocka_unit_test(test_truncated_stream),
        cmocka_unit_test(test_unwritable_output),
        cmocka_unit_test(test_corrupt_map),
        cmocka_unit_test(test_mesh_and_emit_c),
        cmocka_unit_test(test_bands_pool),
        cmocka_unit_test(test_threads_image),
        cmocka_unit_test(test_threads_stream),
        cmocka_unit_test(test_bench_smoke),
        cmocka_unit_test(test_bench_cases),
        cmocka_unit_test(test_lens_write_roundtrip),
        cmocka_unit_test(test_lens_errors),
        cmocka_unit_test(test_lens_import),
        cmocka_unit_test(test_views),
        cmocka_unit_test(test_quad_dual_fit),
        cmocka_unit_test(test_detect_preview),
        cmocka_unit_test(test_lens_view_help),
        cmocka_unit_test(test_packed422_apply),
        cmocka_unit_test(test_positional_input),
        cmocka_unit_test(test_kernel_flag),
    };
    return cmocka_run_group_tests_name("tools", tests, group_setup, tr_suite_teardown);
}
