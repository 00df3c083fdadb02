/*
 * fxd-bench - throughput and accuracy of the core on the standard cases.
 *
 * For each case and map setting: build the map from the lens model, render
 * the synthetic scene as the source, then run every variant of the setting
 * - each row kernel of the build and CPU at each thread count (row bands
 * over tools/common/bands.c), and cv::remap (INTER_LINEAR, INTER_NEAREST)
 * when the build has OpenCV - interleaved frame by frame, so that machine
 * noise hits them all alike. After warm-up rounds, every frame is timed
 * separately; the report gives the median, p99 and spread of the per-frame
 * time, Mpix/s and ns per output pixel, map bytes, the ratio to OpenCV,
 * the error against float64 bilinear at the exact (unquantised) positions,
 * and with --callgrind the instructions per output pixel, counted by
 * valgrind's callgrind on a re-run of this program (a run of K frames
 * minus a run of 0 frames, so setup cost cancels).
 *
 * Every variant's output is compared with the first one's byte for byte:
 * kernels and thread counts must not change a byte.
 */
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
#include <time.h>
#include <unistd.h>

#include "fxdewarp/io.h"
#include "fxdewarp/model.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"

#include "common/bands.h"
#include "common/json.h"
#include "common/stats.h"
#include "common/tool.h"

#ifndef FXD_HAVE_OPENCV
#define FXD_HAVE_OPENCV 0
#endif
#if FXD_HAVE_OPENCV
#include "bench_opencv.h"
#endif

/* With valgrind's client header, a --callgrind child runs its setup
 * uninstrumented (--instr-atstart=no) and instruments the frames only,
 * which makes it many times faster; without it, everything is counted and
 * the 0-frame run still takes the setup out. */
#if defined(__has_include)
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define BENCH_CG_CLIENT 1
#endif
#endif
#ifndef BENCH_CG_CLIENT
#define BENCH_CG_CLIENT 0
#endif

extern char **environ;

/* The kernel-selection API (fxd_remap_set_kernel, remap.h) came with the
 * FXD_NO_SIMD knob of config.h; without it the core has its scalar
 * kernels only. */
#ifdef FXD_NO_SIMD
#define BENCH_KERNEL_API 1
#else
#define BENCH_KERNEL_API 0
#endif

#define MAX_KERNELS 8
#define MAX_THREADS 64
#define MAX_THREAD_COUNTS 8
#define MAX_VARIANTS (MAX_KERNELS * MAX_THREAD_COUNTS + 2)

typedef struct bench_case {
    const char *name;
    uint32_t sw, sh;  /* fisheye frame */
    double radius;    /* image circle, 180 degrees equidistant */
    uint32_t ow, oh;  /* perspective view */
    double hfov_deg;
} bench_case;

static const bench_case cases[] = {
    {"A", 1920, 1920, 960, 1920, 1080, 120},
    {"B", 1280, 960, 480, 1280, 720, 120},
    {"C", 640, 480, 240, 640, 360, 120},
};
#define NCASES (sizeof cases / sizeof cases[0])

/* Map kinds: the dense ones of fxd_mapgen_build, and mesh maps
 * (fxd_mapgen_mesh_lens, default tolerance) where the library has them. */
#ifdef FXD_MESH_STEP_MAX
#define BENCH_HAVE_MESH 1
#else
#define BENCH_HAVE_MESH 0
#endif
enum { BK_COORD = 0, BK_WEIGHTS = 1, BK_MESH = 2 };
static const char *const kind_names[] = {"coord", "weights", "mesh"};

typedef struct setting {
    fxd_pixfmt fmt;
    int kind;               /* BK_* */
    unsigned frac;
    int case_a_only;
} setting;

static const setting settings[] = {
    {FXD_PIX_GRAY8, BK_COORD, 5, 0},   {FXD_PIX_GRAY8, BK_COORD, 8, 0},
    {FXD_PIX_GRAY8, BK_WEIGHTS, 5, 0}, {FXD_PIX_GRAY8, BK_WEIGHTS, 7, 0},
#if BENCH_HAVE_MESH
    {FXD_PIX_GRAY8, BK_MESH, 8, 0},
#endif
    {FXD_PIX_NV12, BK_COORD, 5, 0},    {FXD_PIX_NV12, BK_COORD, 8, 0},
    {FXD_PIX_NV12, BK_WEIGHTS, 7, 0},
#if BENCH_HAVE_MESH
    {FXD_PIX_NV12, BK_MESH, 8, 0},
#endif
    {FXD_PIX_RGB24, BK_COORD, 5, 1},   {FXD_PIX_RGB24, BK_COORD, 8, 1},
    {FXD_PIX_RGB24, BK_WEIGHTS, 7, 1},
#if BENCH_HAVE_MESH
    {FXD_PIX_RGB24, BK_MESH, 8, 1},
#endif
    {FXD_PIX_RGBA, BK_COORD, 5, 1},    {FXD_PIX_RGBA, BK_COORD, 8, 1},
    {FXD_PIX_RGBA, BK_WEIGHTS, 7, 1},
#if BENCH_HAVE_MESH
    {FXD_PIX_RGBA, BK_MESH, 8, 1},
#endif
};
#define NSETTINGS (sizeof settings / sizeof settings[0])

/* ---- Options -------------------------------------------------------------- */

typedef struct options {
    const char *cases;      /* comma list or NULL (all) */
    const char *only;       /* comma list of setting names or NULL */
    const char *impls;      /* comma list of kernel / cv-* names or NULL */
    const char *json;
    int frames, warmup;
    unsigned threads[MAX_THREAD_COUNTS];
    unsigned nthreads;
    int opencv;             /* 1: compare with OpenCV when built in */
    int accuracy;
    int callgrind;          /* count instructions with valgrind */
    int cg_frames;
    int child;              /* internal: run under valgrind by --callgrind */
    const char *self;       /* this program, for --callgrind */
} options;

/* ---- Kernels ---------------------------------------------------------------- */

typedef struct kernel_slot {
    int id;
    char name[16];
} kernel_slot;

static kernel_slot g_kernels[MAX_KERNELS];
static unsigned g_nkernels;

static void list_kernels(void)
{
#if BENCH_KERNEL_API
    static const fxd_kernel cand[] = {FXD_KERNEL_SCALAR, FXD_KERNEL_SSE2, FXD_KERNEL_AVX2,
                                      FXD_KERNEL_NEON};
    unsigned i;
    g_nkernels = 0;
    for (i = 0; i < sizeof cand / sizeof cand[0] && g_nkernels < MAX_KERNELS; i++) {
        if (fxd_remap_set_kernel(cand[i]) != FXD_OK)
            continue;
        g_kernels[g_nkernels].id = (int)cand[i];
        snprintf(g_kernels[g_nkernels].name, sizeof g_kernels[0].name, "%s",
                 fxd_remap_kernel_name());
        g_nkernels++;
    }
    fxd_remap_set_kernel(FXD_KERNEL_AUTO);
#else
    g_kernels[0].id = 0;
    snprintf(g_kernels[0].name, sizeof g_kernels[0].name, "scalar");
    g_nkernels = 1;
#endif
}

static void select_kernel(int id)
{
#if BENCH_KERNEL_API
    fxd_remap_set_kernel((fxd_kernel)id);
#else
    (void)id;
#endif
}

/* ---- Small helpers ---------------------------------------------------------- */

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static double cpu_s(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0)
        return 0.0;
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* 1 when `name` is in the comma-separated `list` (NULL or "all": everything). */
static int in_list(const char *list, const char *name)
{
    size_t n = strlen(name);
    const char *p = list;
    if (list == NULL || strcmp(list, "all") == 0)
        return 1;
    while (*p) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (len == n && strncmp(p, name, n) == 0)
            return 1;
        if (!e)
            break;
        p = e + 1;
    }
    return 0;
}

static void setting_name(const setting *s, char *buf, size_t n)
{
    snprintf(buf, n, "%s-%s-F%u", fxd_pixfmt_name(s->fmt), kind_names[s->kind], s->frac);
}

/* BT.601 luma of the rendered scene, integer. */
static void rgb_to_gray(const uint8_t *rgb, uint8_t *g, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++, rgb += 3)
        g[i] = (uint8_t)((77u * rgb[0] + 150u * rgb[1] + 29u * rgb[2] + 128u) >> 8);
}

static void fill_noise(uint8_t *p, size_t n, uint32_t seed)
{
    size_t i;
    for (i = 0; i < n; i++) {
        seed = seed * 1664525u + 1013904223u;
        p[i] = (uint8_t)(seed >> 24);
    }
}

/* ---- Results -------------------------------------------------------------- */

typedef struct row {
    const char *cs;
    char setting[32];
    const char *fmt, *kind;
    unsigned frac;
    char impl[16];          /* kernel name, "cv-linear" or "cv-nearest" */
    int is_cv;
    unsigned threads;
    int frames;
    stats_summary st;
    double mpix, ns_px, cpu_wall;
    size_t map_bytes;
    double bytes_px;
    int have_acc;
    fxd_accuracy acc, acc_noise;
    double vs_cv, vs_cv_paired; /* fxd 1 thread: time / OpenCV linear time; 0: none */
    double vs_1t;           /* speedup over the same kernel on 1 thread; 0: none */
    double ir_px;           /* instructions per output pixel; < 0: not counted */
    size_t diff_bytes;      /* OpenCV rows: output bytes that differ from fxdewarp's */
    unsigned diff_max;      /* and the largest difference */
} row;

typedef struct rows {
    row *r;
    size_t n, cap;
} rows;

static row *rows_add(rows *R)
{
    if (R->n == R->cap) {
        size_t cap = R->cap ? R->cap * 2 : 64;
        row *nr = realloc(R->r, cap * sizeof *nr);
        if (nr == NULL)
            return NULL;
        R->r = nr;
        R->cap = cap;
    }
    memset(&R->r[R->n], 0, sizeof R->r[0]);
    R->r[R->n].ir_px = -1.0;
    return &R->r[R->n++];
}

/* ---- Variants of one setting -------------------------------------------- */

enum { V_FXD = 0, V_CV_LINEAR = 1, V_CV_NEAREST = 2 };

typedef struct variant {
    int type;
    int kernel;             /* V_FXD: kernel id */
    char name[16];
    unsigned threads;
    bands_pool *pool;       /* V_FXD */
    uint8_t *buf;
    fxd_image dst;
    double *t, cpu, wall;
} variant;

typedef struct case_ctx {
    const bench_case *bc;
    fxd_lens lens;
    fxd_view view;
    uint8_t *rgb, *gray;    /* the source scene */
    bands_pool *pools[MAX_THREAD_COUNTS];
#if FXD_HAVE_OPENCV
    bench_cv *cv;
#endif
} case_ctx;

static int run_frame(const fxd_map *map, const fxd_const_image *cs, variant *v, void *cvctx,
                     const fxd_fill *fill, double *dt)
{
    double t0, t1, c0, c1;
    int st;
    (void)cvctx;
    (void)fill;
    if (v->type == V_FXD)
        select_kernel(v->kernel);
    c0 = cpu_s();
    t0 = now_s();
    if (v->type == V_FXD) {
        st = bands_remap(v->pool, map, cs, &v->dst, NULL);
    } else {
#if FXD_HAVE_OPENCV
        st = bench_cv_remap((bench_cv *)cvctx, v->type == V_CV_NEAREST, cs, &v->dst, fill);
#else
        st = FXD_E_UNSUPPORTED;
#endif
    }
    t1 = now_s();
    c1 = cpu_s();
    v->cpu += c1 - c0;
    v->wall += t1 - t0;
    *dt = t1 - t0;
    return st;
}

/* Exact source positions for OpenCV's float maps, from the model: luma
 * (out_w x out_h) and centred 4:2:0 chroma sites, as fxd_mapgen_build does
 * (site (i, j) at luma (2i + 0.5, 2j + 0.5), source divided back). */
#if FXD_HAVE_OPENCV
static int make_cv(case_ctx *cc)
{
    const bench_case *bc = cc->bc;
    uint32_t cw = (bc->ow + 1) / 2, ch = (bc->oh + 1) / 2, i, j;
    size_t n = (size_t)bc->ow * bc->oh, nc = (size_t)cw * ch;
    float *mx = malloc(n * sizeof *mx), *my = malloc(n * sizeof *my);
    float *cx = malloc(nc * sizeof *cx), *cy = malloc(nc * sizeof *cy);
    int st = FXD_E_NOMEM;
    if (mx && my && cx && cy) {
        for (j = 0; j < bc->oh; j++) {
            for (i = 0; i < bc->ow; i++) {
                double sx, sy;
                size_t k = (size_t)j * bc->ow + i;
                if (fxd_map_point(&cc->lens, &cc->view, i, j, &sx, &sy) != 1)
                    sx = sy = -1000.0;
                mx[k] = (float)sx;
                my[k] = (float)sy;
            }
        }
        for (j = 0; j < ch; j++) {
            for (i = 0; i < cw; i++) {
                double sx, sy;
                size_t k = (size_t)j * cw + i;
                if (fxd_map_point(&cc->lens, &cc->view, 2.0 * i + 0.5, 2.0 * j + 0.5, &sx,
                                  &sy) == 1) {
                    sx = (sx - 0.5) / 2;
                    sy = (sy - 0.5) / 2;
                } else {
                    sx = sy = -1000.0;
                }
                cx[k] = (float)sx;
                cy[k] = (float)sy;
            }
        }
        st = bench_cv_create(&cc->cv, bc->ow, bc->oh, mx, my, cw, ch, cx, cy);
    }
    free(mx);
    free(my);
    free(cx);
    free(cy);
    return st;
}
#endif

static void variant_free(variant *v)
{
    free(v->buf);
    free(v->t);
    v->buf = NULL;
    v->t = NULL;
}

static int do_callgrind(const options *o, const case_ctx *cc, const char *sname,
                        const char *impl, double *ir_px);

/* Run one setting: every selected variant, interleaved; append rows. */
static int run_setting(const options *o, case_ctx *cc, const setting *s, rows *R)
{
    const bench_case *bc = cc->bc;
    fxd_mapgen_opts mo = fxd_mapgen_opts_default();
    fxd_lens_view lv;
    uint8_t *map_buf = NULL, *src_buf = NULL;
    size_t map_len = 0, src_len, dst_len, i, npx = (size_t)bc->ow * bc->oh;
    fxd_map map;
    fxd_image src;
    fxd_const_image cs;
    fxd_fill fill = fxd_fill_default(s->fmt);
    variant v[MAX_VARIANTS];
    unsigned nv = 0, k, ti;
    double *scratch = NULL;
    void *cvctx = NULL;
    const variant *bad = NULL;
    char sname[32];
    int st = FXD_OK, r, frames = o->frames;
    size_t first_row = R->n;

    lv.lens = &cc->lens;
    lv.view = &cc->view;
    setting_name(s, sname, sizeof sname);
    memset(v, 0, sizeof v);
#if FXD_HAVE_OPENCV
    cvctx = cc->cv;
#endif

    /* Variants: kernels x thread counts, then OpenCV. */
    for (k = 0; k < g_nkernels; k++) {
        if (!in_list(o->impls, g_kernels[k].name))
            continue;
        for (ti = 0; ti < o->nthreads; ti++) {
            variant *x = &v[nv++];
            x->type = V_FXD;
            x->kernel = g_kernels[k].id;
            snprintf(x->name, sizeof x->name, "%s", g_kernels[k].name);
            x->threads = o->threads[ti];
            x->pool = cc->pools[ti];
        }
    }
    if (cvctx != NULL && s->fmt != FXD_PIX_I420) {
        if (in_list(o->impls, "cv-linear")) {
            v[nv].type = V_CV_LINEAR;
            snprintf(v[nv].name, sizeof v[0].name, "cv-linear");
            v[nv++].threads = 1;
        }
        if (in_list(o->impls, "cv-nearest")) {
            v[nv].type = V_CV_NEAREST;
            snprintf(v[nv].name, sizeof v[0].name, "cv-nearest");
            v[nv++].threads = 1;
        }
    }
    if (nv == 0)
        return FXD_OK;

    mo.kind = s->kind == BK_WEIGHTS ? FXD_KIND_WEIGHTS : FXD_KIND_COORD;
    mo.frac_bits = s->frac;
    mo.siting = fxd_pixfmt_is_420(s->fmt) ? FXD_SITING_CENTER : FXD_SITING_NONE;
    if (s->kind == BK_MESH) {
#if BENCH_HAVE_MESH
        fxd_mesh_opts mesh = fxd_mesh_opts_default();
        mesh.frac_bits = s->frac;
        mesh.siting = mo.siting;
        st = fxd_mapgen_mesh_lens(&cc->lens, &cc->view, &mesh, &map_buf, &map_len, NULL);
#else
        st = FXD_E_UNSUPPORTED;
#endif
    } else {
        st = fxd_mapgen_lens(&cc->lens, &cc->view, &mo, &map_buf, &map_len);
    }
    if (st != FXD_OK || (st = fxd_map_open(&map, map_buf, map_len)) != FXD_OK) {
        tool_msg("%s %s: map: %s", bc->name, sname, fxd_status_str(st));
        free(map_buf);
        return st;
    }
    src_len = fxd_image_packed_size(s->fmt, bc->sw, bc->sh);
    dst_len = fxd_image_packed_size(s->fmt, bc->ow, bc->oh);
    src_buf = malloc(src_len);
    scratch = malloc(sizeof *scratch * (size_t)(frames > 0 ? frames : 1));
    if (src_buf == NULL || scratch == NULL) {
        st = FXD_E_NOMEM;
        goto out;
    }
    for (k = 0; k < nv; k++) {
        v[k].buf = malloc(dst_len);
        v[k].t = malloc(sizeof *v[k].t * (size_t)(frames > 0 ? frames : 1));
        if (v[k].buf == NULL || v[k].t == NULL) {
            st = FXD_E_NOMEM;
            goto out;
        }
        memset(v[k].buf, 0x55, dst_len);
        fxd_image_wrap_packed(&v[k].dst, s->fmt, bc->ow, bc->oh, v[k].buf);
    }
    fxd_image_wrap_packed(&src, s->fmt, bc->sw, bc->sh, src_buf);
    if (o->child) {
        fill_noise(src_buf, src_len, 777u);
    } else if (s->fmt == FXD_PIX_RGB24) {
        memcpy(src_buf, cc->rgb, src_len);
    } else if (s->fmt == FXD_PIX_RGBA) { /* the scene, alpha a pattern */
        for (i = 0; i < (size_t)bc->sw * bc->sh; i++) {
            memcpy(src_buf + 4 * i, cc->rgb + 3 * i, 3);
            src_buf[4 * i + 3] = (uint8_t)(96u + (i * 37u) % 64u);
        }
    } else {
        memcpy(src_buf, cc->gray, (size_t)bc->sw * bc->sh);
        for (i = (size_t)bc->sw * bc->sh; i < src_len; i++)
            src_buf[i] = (uint8_t)(96u + (i * 37u) % 64u);
    }
    cs = fxd_image_const(&src);

    /* Warm-up rounds, then timed rounds; round r starts at variant r mod nv
     * so that every variant takes every place in the order equally. */
    for (r = 0; r < o->warmup; r++) {
        for (k = 0; k < nv; k++) {
            double dt;
            bad = &v[k];
            if ((st = run_frame(&map, &cs, &v[k], cvctx, &fill, &dt)) != FXD_OK)
                goto frame_fail;
        }
    }
    for (k = 0; k < nv; k++)
        v[k].cpu = v[k].wall = 0;
#if BENCH_CG_CLIENT
    if (o->child)
        CALLGRIND_START_INSTRUMENTATION;
#endif
    for (r = 0; r < frames; r++) {
        unsigned j;
        for (j = 0; j < nv; j++) {
            variant *x = &v[((unsigned)r + j) % nv];
            bad = x;
            if ((st = run_frame(&map, &cs, x, cvctx, &fill, &x->t[r])) != FXD_OK)
                goto frame_fail;
        }
    }
#if BENCH_CG_CLIENT
    if (o->child)
        CALLGRIND_STOP_INSTRUMENTATION;
#endif
    if (o->child)
        goto out;

    /* No kernel and no thread count may change a byte. */
    for (k = 1; k < nv; k++) {
        if (v[k].type == V_FXD && memcmp(v[k].buf, v[0].buf, dst_len) != 0) {
            tool_msg("%s %s: %s on %u threads differs from %s on %u threads", bc->name, sname,
                     v[k].name, v[k].threads, v[0].name, v[0].threads);
            st = FXD_E_ARG;
            goto out;
        }
    }

    for (k = 0; k < nv; k++) {
        row *w = rows_add(R);
        if (w == NULL) {
            st = FXD_E_NOMEM;
            goto out;
        }
        w->cs = bc->name;
        snprintf(w->setting, sizeof w->setting, "%s", sname);
        w->fmt = fxd_pixfmt_name(s->fmt);
        w->kind = kind_names[s->kind];
        w->frac = s->frac;
        snprintf(w->impl, sizeof w->impl, "%s", v[k].name);
        w->is_cv = v[k].type != V_FXD;
        w->threads = v[k].threads;
        w->frames = frames;
        stats_summarize(v[k].t, (size_t)frames, scratch, &w->st);
        w->mpix = (double)npx / w->st.median / 1e6;
        w->ns_px = w->st.median * 1e9 / (double)npx;
        w->cpu_wall = v[k].wall > 0 ? v[k].cpu / v[k].wall : 0;
#if FXD_HAVE_OPENCV
        w->map_bytes = w->is_cv ? bench_cv_map_bytes(cc->cv, v[k].type == V_CV_NEAREST, s->fmt)
                                : map_len;
#else
        w->map_bytes = map_len;
#endif
        w->bytes_px = (double)w->map_bytes / (double)npx;
        if (w->is_cv && v[0].type == V_FXD) {
            for (i = 0; i < dst_len; i++) {
                unsigned d = (unsigned)abs((int)v[k].buf[i] - (int)v[0].buf[i]);
                if (d != 0) {
                    w->diff_bytes++;
                    if (d > w->diff_max)
                        w->diff_max = d;
                }
            }
        }
    }

    /* Ratios: fxd on 1 thread against OpenCV linear (ratio of medians, and
     * the median of the per-round ratios), fxd on N threads against 1. */
    for (k = 0; k < nv; k++) {
        row *w = &R->r[first_row + k];
        unsigned j;
        if (v[k].type != V_FXD)
            continue;
        for (j = 0; j < nv; j++) {
            row *u = &R->r[first_row + j];
            if (v[j].type == V_CV_LINEAR && v[k].threads == 1) {
                int q;
                w->vs_cv = w->st.median / u->st.median;
                for (q = 0; q < frames; q++)
                    scratch[q] = v[k].t[q] / v[j].t[q];
                stats_sort(scratch, (size_t)frames);
                w->vs_cv_paired = stats_percentile(scratch, (size_t)frames, 0.5);
            }
            if (v[j].type == V_FXD && v[j].kernel == v[k].kernel && v[j].threads == 1 &&
                v[k].threads != 1)
                w->vs_1t = u->st.median / w->st.median;
        }
    }

    /* Accuracy (GRAY8): the first fxd variant and OpenCV, on the scene,
     * then again on uniform noise. */
    if (o->accuracy && s->fmt == FXD_PIX_GRAY8) {
        for (k = 0; k < nv; k++) {
            if (k == 0 || v[k].type != V_FXD)
                fxd_accuracy_measure(bc->ow, bc->oh, fxd_lens_view_coord, &lv, 1, src.data[0],
                                     src.stride[0], bc->sw, bc->sh, v[k].dst.data[0],
                                     v[k].dst.stride[0], &R->r[first_row + k].acc);
        }
        fill_noise(src_buf, src_len, 12345u);
        for (k = 0; k < nv; k++) {
            double dt;
            if (k != 0 && v[k].type == V_FXD)
                continue;
            bad = &v[k];
            if ((st = run_frame(&map, &cs, &v[k], cvctx, &fill, &dt)) != FXD_OK)
                goto frame_fail;
            fxd_accuracy_measure(bc->ow, bc->oh, fxd_lens_view_coord, &lv, 1, src.data[0],
                                 src.stride[0], bc->sw, bc->sh, v[k].dst.data[0],
                                 v[k].dst.stride[0], &R->r[first_row + k].acc_noise);
            R->r[first_row + k].have_acc = 1;
        }
    }

    /* Instructions per pixel: each implementation once, 1 thread. */
    if (o->callgrind) {
        for (k = 0; k < nv; k++) {
            row *w = &R->r[first_row + k];
            size_t j;
            if (w->ir_px >= 0 || w->threads != 1)
                continue;
            if (w->is_cv) {
                /* OpenCV's count depends on the case and format only. */
                for (j = 0; j < first_row; j++) {
                    const row *u = &R->r[j];
                    if (u->is_cv && u->ir_px >= 0 && u->cs == w->cs && u->fmt == w->fmt &&
                        strcmp(u->impl, w->impl) == 0) {
                        w->ir_px = u->ir_px;
                        break;
                    }
                }
                if (w->ir_px >= 0)
                    continue;
            }
            st = do_callgrind(o, cc, sname, w->impl, &w->ir_px);
            if (st != FXD_OK)
                goto out;
            for (j = first_row; j < R->n; j++) {
                if (strcmp(R->r[j].impl, w->impl) == 0 && R->r[j].threads == 1)
                    R->r[j].ir_px = w->ir_px;
            }
        }
    }
    goto out;

frame_fail:
    tool_msg("%s %s: %s on %u threads: %s (status %d)", bc->name, sname,
             bad ? bad->name : "?", bad ? bad->threads : 0u, fxd_status_str(st), st);
out:
    for (k = 0; k < nv; k++)
        variant_free(&v[k]);
    free(scratch);
    free(src_buf);
    free(map_buf);
    return st;
}

/* ---- Callgrind ------------------------------------------------------------ */

/* Start `argv` with stdout to /dev/null and stderr to `errlog`. */
static int spawn(const char *const *argv, const char *errlog, pid_t *pid)
{
    posix_spawn_file_actions_t fa;
    int rc;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, errlog, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    rc = posix_spawnp(pid, argv[0], &fa, NULL, (char *const *)argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    return rc;
}

static int wait_ok(pid_t pid)
{
    int status;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR)
            return 0;
    }
    return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

/* The event total of a callgrind.out file: its "totals:" line, else its
 * "summary:" line. (With --instr-atstart=no callgrind writes "summary: 0"
 * and the real count in "totals:"; with everything instrumented they agree.) */
static int read_total(const char *path, unsigned long long *total)
{
    FILE *fp = fopen(path, "r");
    char line[512];
    unsigned long long v, summary = 0;
    int have_summary = 0, have_totals = 0;
    if (fp == NULL)
        return 0;
    while (fgets(line, sizeof line, fp) != NULL) {
        if (sscanf(line, "totals: %llu", &v) == 1) {
            *total = v;
            have_totals = 1;
        } else if (sscanf(line, "summary: %llu", &v) == 1) {
            summary = v;
            have_summary = 1;
        }
    }
    fclose(fp);
    if (!have_totals && have_summary)
        *total = summary;
    return have_totals || have_summary;
}

static void show_file(const char *path)
{
    FILE *fp = fopen(path, "r");
    char line[512];
    if (fp == NULL)
        return;
    while (fgets(line, sizeof line, fp) != NULL)
        fputs(line, stderr);
    fclose(fp);
}

static char g_cg_dir[512];

/* Instructions per output pixel of `impl` on one setting: this program
 * under callgrind with K timed frames, minus the same with 0 frames; both
 * runs start together (they count, so running them side by side is fine). */
static int do_callgrind(const options *o, const case_ctx *cc, const char *sname,
                        const char *impl, double *ir_px)
{
    char out[2][600], log[2][600], fr[2][16], cgout[2][1280];
    const char *argv[2][24];
    pid_t pid[2];
    unsigned long long tot[2] = {0, 0};
    int i, ok = 1;

    for (i = 0; i < 2; i++) {
        int n = 0;
        snprintf(out[i], sizeof out[i], "%s/callgrind.%d.out", g_cg_dir, i);
        snprintf(log[i], sizeof log[i], "%s/callgrind.%d.log", g_cg_dir, i);
        snprintf(cgout[i], sizeof cgout[i], "--callgrind-out-file=%s", out[i]);
        snprintf(fr[i], sizeof fr[i], "%d", i == 0 ? o->cg_frames : 0);
        argv[i][n++] = "valgrind";
        argv[i][n++] = "--tool=callgrind";
        argv[i][n++] = "-q";
        if (BENCH_CG_CLIENT)
            argv[i][n++] = "--instr-atstart=no";
        argv[i][n++] = cgout[i];
        argv[i][n++] = o->self;
        argv[i][n++] = "--callgrind-child";
        argv[i][n++] = "--case";
        argv[i][n++] = cc->bc->name;
        argv[i][n++] = "--only";
        argv[i][n++] = sname;
        argv[i][n++] = "--impl";
        argv[i][n++] = impl;
        argv[i][n++] = "--frames";
        argv[i][n++] = fr[i];
        argv[i][n] = NULL;
        if (spawn(argv[i], log[i], &pid[i]) != 0) {
            tool_msg("cannot start valgrind: %s", strerror(errno));
            if (i == 1)
                wait_ok(pid[0]);
            return FXD_E_IO;
        }
    }
    for (i = 0; i < 2; i++) {
        if (!wait_ok(pid[i]) || !read_total(out[i], &tot[i])) {
            tool_msg("callgrind run of %s %s %s (%s frames) failed:", cc->bc->name, sname, impl,
                     fr[i]);
            show_file(log[i]);
            ok = 0;
        }
    }
    for (i = 0; i < 2; i++) {
        unlink(out[i]);
        unlink(log[i]);
    }
    if (!ok)
        return FXD_E_IO;
    *ir_px = ((double)tot[0] - (double)tot[1]) /
             ((double)o->cg_frames * (double)cc->bc->ow * (double)cc->bc->oh);
    return FXD_OK;
}

/* ---- Output ------------------------------------------------------------- */

static void print_case_header(const case_ctx *cc)
{
    const bench_case *bc = cc->bc;
    printf("\ncase %s: %ux%u equidistant 180 deg fisheye, circle radius %.0f, centred -> "
           "%ux%u perspective, %.0f deg hfov (%u output px)\n",
           bc->name, (unsigned)bc->sw, (unsigned)bc->sh, bc->radius, (unsigned)bc->ow,
           (unsigned)bc->oh, bc->hfov_deg, (unsigned)(bc->ow * bc->oh));
    printf("%-16s %-10s %3s %9s %9s %6s %5s %8s %7s %6s %6s %5s %10s %5s  %-20s %-12s\n",
           "setting", "impl", "thr", "median_ms", "p99_ms", "p99/md", "iqr%", "Mpix/s",
           "ns/px", "Ir/px", "fxd/cv", "xthr", "map_bytes", "B/px", "scene PSNR max mean",
           "noise PSNR max");
}

static void fmt_opt(char *buf, size_t n, double v, const char *f)
{
    if (v > 0)
        snprintf(buf, n, f, v);
    else
        snprintf(buf, n, "-");
}

static void print_row(const row *r)
{
    char ir[16], cv[16], xt[16];
    fmt_opt(ir, sizeof ir, r->ir_px, "%.1f");
    fmt_opt(cv, sizeof cv, r->vs_cv, "%.2f");
    fmt_opt(xt, sizeof xt, r->vs_1t, "%.2f");
    if (r->ir_px == 0)
        snprintf(ir, sizeof ir, "0");
    printf("%-16s %-10s %3u %9.3f %9.3f %6.2f %5.1f %8.1f %7.3f %6s %6s %5s %10zu %5.2f", r->setting,
           r->impl, r->threads, r->st.median * 1e3, r->st.p99 * 1e3, r->st.p99 / r->st.median,
           (r->st.p75 - r->st.p25) / r->st.median * 100, r->mpix, r->ns_px, ir, cv, xt,
           r->map_bytes, r->bytes_px);
    if (r->have_acc)
        printf("  %6.2f %4.1f %+7.4f  %6.2f %4.1f", r->acc.psnr, r->acc.max_abs, r->acc.mean,
               r->acc_noise.psnr, r->acc_noise.max_abs);
    printf("\n");
}

static void json_acc(tbuf *j, const char *pre, const fxd_accuracy *a)
{
    char k[64];
    snprintf(k, sizeof k, "%spsnr_db", pre);
    json_num(j, k, a->psnr, "%.3f");
    snprintf(k, sizeof k, "%smax_err", pre);
    json_num(j, k, a->max_abs, "%.4f");
    snprintf(k, sizeof k, "%smean_err", pre);
    json_num(j, k, a->mean, "%.6f");
    snprintf(k, sizeof k, "%smean_abs_err", pre);
    json_num(j, k, a->mean_abs, "%.6f");
}

/* The 1-minute load average, or -1. */
static double loadavg(void)
{
    FILE *fp = fopen("/proc/loadavg", "r");
    double l = -1;
    if (fp != NULL) {
        if (fscanf(fp, "%lf", &l) != 1)
            l = -1;
        fclose(fp);
    }
    return l;
}

static double g_load0, g_load1;

static void cpu_model(char *buf, size_t n)
{
    FILE *fp = fopen("/proc/cpuinfo", "r");
    char line[512];
    snprintf(buf, n, "?");
    if (fp == NULL)
        return;
    while (fgets(line, sizeof line, fp) != NULL) {
        char *c = strchr(line, ':');
        if (c != NULL && strncmp(line, "model name", 10) == 0) {
            size_t k;
            c++;
            while (*c == ' ' || *c == '\t')
                c++;
            snprintf(buf, n, "%s", c);
            for (k = 0; buf[k]; k++) {
                if (buf[k] == '\n' || buf[k] == '"' || buf[k] == '\\' ||
                    (unsigned char)buf[k] < 0x20)
                    buf[k] = buf[k] == '\n' ? '\0' : ' ';
            }
            break;
        }
    }
    fclose(fp);
}

static int write_json(const options *o, const rows *R, int cv_threads)
{
    tbuf j = {NULL, 0, 0, 0};
    char cpu[128];
    size_t i;
    unsigned k;
    int st;

    cpu_model(cpu, sizeof cpu);
    tbuf_printf(&j, "{\n  \"tool\": \"fxd-bench %s\",\n  \"cpu\": \"%s\",\n  \"online_cpus\": %ld",
            fxd_version(), cpu, sysconf(_SC_NPROCESSORS_ONLN));
    json_num(&j, "loadavg_start", g_load0, "%.2f");
    json_num(&j, "loadavg_end", g_load1, "%.2f");
    tbuf_printf(&j, ",\n  \"frames\": %d,\n  \"warmup\": %d,\n  \"threads\": [", o->frames, o->warmup);
    for (k = 0; k < o->nthreads; k++)
        tbuf_printf(&j, "%s%u", k ? ", " : "", o->threads[k]);
    tbuf_printf(&j, "],\n  \"kernels\": [");
    for (k = 0; k < g_nkernels; k++)
        tbuf_printf(&j, "%s\"%s\"", k ? ", " : "", g_kernels[k].name);
    tbuf_printf(&j, "],\n  \"kernel_api\": %s,\n", BENCH_KERNEL_API ? "true" : "false");
    tbuf_printf(&j, "  \"percentiles\": \"nearest rank\",\n  \"interleaved\": true,\n");
#if FXD_HAVE_OPENCV
    if (o->opencv)
        tbuf_printf(&j, "  \"opencv\": {\"version\": \"%s\", \"parallel_framework\": \"%s\", "
                    "\"set_num_threads\": 0, \"get_num_threads_after\": %d, "
                    "\"maps\": \"CV_16SC2 + CV_16UC1 from convertMaps (linear), CV_16SC2 "
                    "rounded (nearest)\", \"border\": \"BORDER_CONSTANT\"},\n",
                bench_cv_version(), bench_cv_parallel_framework(), cv_threads);
    else
        tbuf_printf(&j, "  \"opencv\": null,\n");
#else
    (void)cv_threads;
    tbuf_printf(&j, "  \"opencv\": null,\n");
#endif
    if (o->callgrind)
        tbuf_printf(&j, "  \"callgrind_frames\": %d,\n", o->cg_frames);
    else
        tbuf_printf(&j, "  \"callgrind_frames\": null,\n");
    tbuf_printf(&j, "  \"cases\": [");
    for (k = 0; k < NCASES; k++)
        tbuf_printf(&j, "%s\n    {\"case\": \"%s\", \"src\": [%u, %u], \"radius\": %.1f, "
                    "\"projection\": \"equidistant\", \"fov_deg\": 180, \"out\": [%u, %u], "
                    "\"hfov_deg\": %.1f, \"output_px\": %u}",
                k ? "," : "", cases[k].name, (unsigned)cases[k].sw, (unsigned)cases[k].sh,
                cases[k].radius, (unsigned)cases[k].ow, (unsigned)cases[k].oh,
                cases[k].hfov_deg, (unsigned)(cases[k].ow * cases[k].oh));
    tbuf_printf(&j, "\n  ],\n  \"results\": [\n");
    for (i = 0; i < R->n; i++) {
        const row *r = &R->r[i];
        tbuf_printf(&j, "    {\"case\": \"%s\", \"setting\": \"%s\", \"format\": \"%s\", "
                    "\"kind\": \"%s\", \"frac_bits\": %u, \"impl\": \"%s\", \"library\": \"%s\", "
                    "\"threads\": %u, \"frames\": %d",
                r->cs, r->setting, r->fmt, r->kind, r->frac, r->impl,
                r->is_cv ? "opencv" : "fxdewarp", r->threads, r->frames);
        json_num(&j, "median_ms", r->st.median * 1e3, "%.4f");
        json_num(&j, "p99_ms", r->st.p99 * 1e3, "%.4f");
        json_num(&j, "p99_over_median", r->st.p99 / r->st.median, "%.4f");
        json_num(&j, "min_ms", r->st.min * 1e3, "%.4f");
        json_num(&j, "p25_ms", r->st.p25 * 1e3, "%.4f");
        json_num(&j, "p75_ms", r->st.p75 * 1e3, "%.4f");
        json_num(&j, "max_ms", r->st.max * 1e3, "%.4f");
        json_num(&j, "mean_ms", r->st.mean * 1e3, "%.4f");
        json_num(&j, "stddev_ms", r->st.sd * 1e3, "%.4f");
        json_num(&j, "iqr_over_median", (r->st.p75 - r->st.p25) / r->st.median, "%.4f");
        json_num(&j, "mpix_s", r->mpix, "%.2f");
        json_num(&j, "ns_per_px", r->ns_px, "%.4f");
        json_num(&j, "cpu_over_wall", r->cpu_wall, "%.3f");
        tbuf_printf(&j, ", \"map_bytes\": %zu", r->map_bytes);
        json_num(&j, "map_bytes_per_px", r->bytes_px, "%.4f");
        if (r->vs_cv > 0) {
            json_num(&j, "time_over_opencv_linear", r->vs_cv, "%.4f");
            json_num(&j, "time_over_opencv_linear_paired", r->vs_cv_paired, "%.4f");
        }
        if (r->vs_1t > 0)
            json_num(&j, "speedup_over_1_thread", r->vs_1t, "%.4f");
        if (r->ir_px >= 0)
            json_num(&j, "instructions_per_px", r->ir_px, "%.3f");
        if (r->is_cv)
            tbuf_printf(&j, ", \"bytes_differing_from_fxdewarp\": %zu, \"max_difference\": %u",
                    r->diff_bytes, r->diff_max);
        if (r->have_acc) {
            json_acc(&j, "", &r->acc);
            json_acc(&j, "noise_", &r->acc_noise);
        }
        tbuf_printf(&j, "}%s\n", i + 1 < R->n ? "," : "");
    }
    tbuf_printf(&j, "  ]\n}\n");
    if (j.bad) {
        tbuf_free(&j);
        return FXD_E_NOMEM;
    }
    st = fxd_file_write_atomic(o->json, j.p, j.len);
    tbuf_free(&j);
    return st;
}

/* ---- main ------------------------------------------------------------------ */

static const char help_text[] =
    "Usage: fxd-bench [--case LIST] [--only LIST] [--impl LIST | --kernel K] [--threads LIST]\n"
    "                 [--frames N] [--warmup N] [--no-opencv] [--no-accuracy]\n"
    "                 [--callgrind] [--callgrind-frames K] [--json FILE]\n"
    "\n"
    "Times the core on the standard cases. Each map setting runs every variant -\n"
    "each row kernel of this build and CPU at each thread count (row bands over\n"
    "a thread pool), and OpenCV's cv::remap (INTER_LINEAR and INTER_NEAREST,\n"
    "CV_16SC2 fixed-point maps, one thread) when built with OpenCV - interleaved\n"
    "frame by frame after warm-up rounds, every frame timed on its own. Prints\n"
    "median, p99 and spread of the per-frame time, Mpix/s, ns per output pixel,\n"
    "map bytes, the time ratio to OpenCV linear, the speed-up over 1 thread and\n"
    "the error against float64 bilinear at the exact positions (gray8). Every\n"
    "variant's output must equal the first one's byte for byte.\n"
    "  A  equidistant 180 deg fisheye 1920x1920 (radius 960) -> 1920x1080, 120 deg hfov\n"
    "  B  1280x960 (radius 480) -> 1280x720;  C  640x480 (radius 240) -> 640x360\n"
    "\n"
    "  --case LIST         cases, e.g. A or A,C (default: all)\n"
    "  --only LIST         settings, e.g. gray8-coord-F8,nv12-weights-F7 (default: all:\n"
    "                      gray8 and nv12 coord F5 F8, weights F7 (and F5 for gray8),\n"
    "                      mesh F8 (default tolerance, when the library has mesh maps),\n"
    "                      and on case A rgb24 and rgba coord F5 F8, weights F7, mesh F8)\n"
    "  --impl LIST         kernels (scalar, sse2, avx2, neon: those the build and CPU\n"
    "                      have) and cv-linear, cv-nearest (default: all)\n"
    "  --kernel K          only kernel K's variants (as --impl K: scalar, sse2,\n"
    "                      avx2 or neon; also FXD_KERNEL=K); not with --impl\n"
    "  --threads LIST      thread counts of the fxdewarp variants (default 1,2)\n"
    "  --frames N          timed frames per variant (default 200)\n"
    "  --warmup N          untimed rounds first (default 10)\n"
    "  --no-opencv         leave OpenCV out even when built in\n"
    "  --no-accuracy       skip the accuracy measurement\n"
    "  --callgrind         also count instructions per output pixel: re-runs this\n"
    "                      program under valgrind --tool=callgrind with K frames and\n"
    "                      with 0 frames per setting and implementation (1 thread) and\n"
    "                      divides the difference by K x output pixels (native builds)\n"
    "  --callgrind-frames K  frames of the counted run (default 3)\n"
    "  --json FILE         also write every figure as JSON (atomically)\n"
    "\n"
    "Columns: p99/md = p99 / median; iqr% = (p75 - p25) / median; fxd/cv = median\n"
    "time over OpenCV linear's (1 thread; below 1: fxdewarp is faster); xthr =\n"
    "speed-up over the same kernel on 1 thread; Ir/px = instructions per output\n"
    "pixel (NV12: per luma pixel, chroma included). Percentiles are nearest-rank.\n"
    "\n"
    "Examples:\n"
    "  fxd-bench --case A --frames 500 --json bench.json\n"
    "  fxd-bench --case A --only gray8-coord-F5 --frames 1000 --threads 1\n"
    "  fxd-bench --case C --callgrind --no-accuracy --frames 50\n"
    "\n";

enum {
    F_CASE = 1, F_ONLY, F_IMPL, F_THREADS, F_FRAMES, F_WARMUP, F_NO_OPENCV, F_NO_ACC,
    F_CALLGRIND, F_CG_FRAMES, F_JSON, F_CHILD, F_HELP, F_KERNEL
};

static const tool_flag flags[] = {
    {"case", 0, 1, F_CASE},          {"only", 0, 1, F_ONLY},
    {"impl", 0, 1, F_IMPL},          {"threads", 0, 1, F_THREADS},
    {"frames", 0, 1, F_FRAMES},      {"warmup", 0, 1, F_WARMUP},
    {"no-opencv", 0, 0, F_NO_OPENCV}, {"no-accuracy", 0, 0, F_NO_ACC},
    {"callgrind", 0, 0, F_CALLGRIND}, {"callgrind-frames", 0, 1, F_CG_FRAMES},
    {"json", 0, 1, F_JSON},          {"callgrind-child", 0, 0, F_CHILD},
    {"help", 'h', 0, F_HELP},        {"kernel", 0, 1, F_KERNEL},
    {NULL, 0, 0, 0}};

static int parse_threads(const char *s, options *o)
{
    const char *p = s;
    o->nthreads = 0;
    for (;;) {
        char num[16];
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        unsigned long v;
        if (len == 0 || len >= sizeof num || o->nthreads == MAX_THREAD_COUNTS)
            return tool_usage("--threads: '%s' is not a list of up to %d counts", s,
                              MAX_THREAD_COUNTS);
        memcpy(num, p, len);
        num[len] = '\0';
        if (tool_parse_uint("--threads", num, 1, MAX_THREADS, &v) != 0)
            return TOOL_EXIT_USAGE;
        o->threads[o->nthreads++] = (unsigned)v;
        if (!e)
            break;
        p = e + 1;
    }
    return 0;
}

static int check_list(const char *what, const char *list, const char *const *names, size_t n)
{
    const char *p = list;
    if (strcmp(list, "all") == 0)
        return 0;
    for (;;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p), i;
        for (i = 0; i < n; i++) {
            if (strlen(names[i]) == len && strncmp(names[i], p, len) == 0)
                break;
        }
        if (i == n)
            return tool_usage("%s: '%.*s' is not known here", what, (int)len, p);
        if (!e)
            return 0;
        p = e + 1;
    }
}

int main(int argc, char **argv)
{
    static char self[4096];
    options o;
    tool_args a;
    const char *v, *kernel = NULL;
    rows R = {NULL, 0, 0};
    unsigned long u;
    int id, rc = TOOL_EXIT_OK, cv_threads = -1;
    size_t c, s, printed = 0;

    tool_set_name("fxd-bench", "fxd-bench");
    memset(&o, 0, sizeof o);
    o.frames = 200;
    o.warmup = 10;
    o.threads[0] = 1;
    o.threads[1] = 2;
    o.nthreads = 2;
    o.opencv = FXD_HAVE_OPENCV;
    o.accuracy = 1;
    o.cg_frames = 3;
    tool_args_init(&a, argc, argv, 1);
    while ((id = tool_args_next(&a, flags, &v)) != TOOL_ARG_END) {
        switch (id) {
        case TOOL_ARG_BAD: return TOOL_EXIT_USAGE;
        case TOOL_ARG_POSITIONAL: return tool_usage("unexpected argument '%s'", v);
        case F_HELP:
            fputs(help_text, stdout);
            fputs(tool_exit_codes_help, stdout);
            return TOOL_EXIT_OK;
        case F_CASE: o.cases = v; break;
        case F_ONLY: o.only = v; break;
        case F_IMPL: o.impls = v; break;
        case F_KERNEL: kernel = v; break;
        case F_THREADS:
            if (parse_threads(v, &o) != 0)
                return TOOL_EXIT_USAGE;
            break;
        case F_FRAMES:
            if (tool_parse_uint("--frames", v, 0, 1000000, &u) != 0)
                return TOOL_EXIT_USAGE;
            o.frames = (int)u;
            break;
        case F_WARMUP:
            if (tool_parse_uint("--warmup", v, 0, 1000000, &u) != 0)
                return TOOL_EXIT_USAGE;
            o.warmup = (int)u;
            break;
        case F_CG_FRAMES:
            if (tool_parse_uint("--callgrind-frames", v, 1, 1000, &u) != 0)
                return TOOL_EXIT_USAGE;
            o.cg_frames = (int)u;
            break;
        case F_NO_OPENCV: o.opencv = 0; break;
        case F_NO_ACC: o.accuracy = 0; break;
        case F_CALLGRIND: o.callgrind = 1; break;
        case F_JSON: o.json = v; break;
        case F_CHILD: o.child = 1; break;
        default: return tool_usage("unexpected option");
        }
    }
    /* --kernel K (or FXD_KERNEL): the fxdewarp variants run K alone */
    if (kernel == NULL)
        kernel = getenv("FXD_KERNEL");
    if (kernel != NULL && kernel[0] != '\0' && strcmp(kernel, "auto") != 0) {
        if (o.impls != NULL)
            return tool_usage("give --impl LIST or --kernel K (FXD_KERNEL), not both");
        o.impls = kernel;
    }
    list_kernels();
    {
        static const char *const case_names[] = {"A", "B", "C"};
        const char *impl_names[MAX_KERNELS + 2];
        const char *set_names[NSETTINGS];
        static char set_buf[NSETTINGS][32];
        size_t k;
        for (k = 0; k < g_nkernels; k++)
            impl_names[k] = g_kernels[k].name;
        impl_names[k++] = "cv-linear";
        impl_names[k++] = "cv-nearest";
        for (s = 0; s < NSETTINGS; s++) {
            setting_name(&settings[s], set_buf[s], sizeof set_buf[s]);
            set_names[s] = set_buf[s];
        }
        if ((o.cases && check_list("--case", o.cases, case_names, 3) != 0) ||
            (o.only && check_list("--only", o.only, set_names, NSETTINGS) != 0) ||
            (o.impls && check_list("--impl", o.impls, impl_names, k) != 0))
            return TOOL_EXIT_USAGE;
    }
    if (o.frames < 1 && !o.child)
        return tool_usage("--frames: at least 1");
    if (o.child) {
        /* Counted by callgrind: only the frames differ between the two runs
         * (one untimed frame first, so one-time work is in both). */
        o.warmup = 1;
        o.accuracy = 0;
        o.callgrind = 0;
        o.json = NULL;
        o.threads[0] = 1;
        o.nthreads = 1;
        o.opencv = o.impls != NULL && strncmp(o.impls, "cv-", 3) == 0 ? FXD_HAVE_OPENCV : 0;
    }
    if (o.callgrind) {
        const char *argv_v[] = {"valgrind", "--version", NULL};
        char logp[600];
        const char *tmp = getenv("TMPDIR");
        pid_t pid;
        ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
        if (strchr(argv[0], '/') != NULL || n <= 0) {
            snprintf(self, sizeof self, "%s", argv[0]);
        } else {
            self[n] = '\0';
        }
        o.self = self;
        snprintf(g_cg_dir, sizeof g_cg_dir, "%s/fxd-bench-cg-XXXXXX",
                 tmp != NULL && tmp[0] != '\0' ? tmp : "/tmp");
        if (mkdtemp(g_cg_dir) == NULL)
            return tool_fail(TOOL_EXIT_INTERNAL, "%s: %s", g_cg_dir, strerror(errno));
        snprintf(logp, sizeof logp, "%s/version.log", g_cg_dir);
        if (spawn(argv_v, logp, &pid) != 0 || !wait_ok(pid)) {
            unlink(logp);
            rmdir(g_cg_dir);
            return tool_usage("--callgrind needs valgrind on PATH");
        }
        unlink(logp);
    }
#if FXD_HAVE_OPENCV
    if (o.opencv)
        cv_threads = bench_cv_single_thread();
#endif

    g_load0 = loadavg();
    if (!o.child) {
        printf("fxd-bench %s: kernels", fxd_version());
        for (c = 0; c < g_nkernels; c++)
            printf(" %s", g_kernels[c].name);
        printf("%s; threads", BENCH_KERNEL_API ? "" : " (no kernel selection API)");
        for (c = 0; c < o.nthreads; c++)
            printf(" %u", o.threads[c]);
#if FXD_HAVE_OPENCV
        if (o.opencv)
            printf("; OpenCV %s (%s), cv::setNumThreads(0): 1 thread", bench_cv_version(),
                   bench_cv_parallel_framework());
        else
            printf("; OpenCV off");
#else
        printf("; OpenCV not built in");
#endif
        printf("\n%d timed frames per variant after %d warm-up rounds, variants interleaved "
               "frame by frame%s\n",
               o.frames, o.warmup, o.callgrind ? "; Ir/px from callgrind" : "");
        fflush(stdout);
    }

    for (c = 0; c < NCASES && rc == TOOL_EXIT_OK; c++) {
        case_ctx cc;
        unsigned t;
        int any = 0;
        memset(&cc, 0, sizeof cc);
        cc.bc = &cases[c];
        if (!in_list(o.cases, cc.bc->name))
            continue;
        for (s = 0; s < NSETTINGS; s++) {
            char sn[32];
            setting_name(&settings[s], sn, sizeof sn);
            if (in_list(o.only, sn) && !(settings[s].case_a_only && cc.bc->name[0] != 'A'))
                any = 1;
        }
        if (!any)
            continue;
        if (fxd_lens_init_circle(&cc.lens, FXD_PROJ_EQUIDISTANT, cc.bc->sw, cc.bc->sh,
                                 (cc.bc->sw - 1) / 2.0, (cc.bc->sh - 1) / 2.0, cc.bc->radius,
                                 M_PI) != FXD_OK ||
            fxd_view_init_perspective_hfov(&cc.view, cc.bc->ow, cc.bc->oh,
                                           cc.bc->hfov_deg * M_PI / 180) != FXD_OK) {
            rc = tool_fail(TOOL_EXIT_INTERNAL, "case %s: lens or view refused", cc.bc->name);
            break;
        }
        for (t = 0; t < o.nthreads; t++) {
            if (bands_create(&cc.pools[t], o.threads[t]) != FXD_OK) {
                rc = tool_fail(TOOL_EXIT_INTERNAL, "cannot start %u threads", o.threads[t]);
                break;
            }
        }
        if (rc == TOOL_EXIT_OK && !o.child) {
            cc.rgb = malloc((size_t)cc.bc->sw * cc.bc->sh * 3);
            cc.gray = malloc((size_t)cc.bc->sw * cc.bc->sh);
            if (cc.rgb == NULL || cc.gray == NULL) {
                rc = tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
            } else {
                fxd_scene_render_rgb(&cc.lens, 2, cc.rgb, (size_t)cc.bc->sw * 3);
                rgb_to_gray(cc.rgb, cc.gray, (size_t)cc.bc->sw * cc.bc->sh);
            }
        }
#if FXD_HAVE_OPENCV
        if (rc == TOOL_EXIT_OK && o.opencv && make_cv(&cc) != FXD_OK)
            rc = tool_fail(TOOL_EXIT_INTERNAL, "case %s: OpenCV maps failed", cc.bc->name);
#endif
        if (rc == TOOL_EXIT_OK && !o.child)
            print_case_header(&cc);
        for (s = 0; s < NSETTINGS && rc == TOOL_EXIT_OK; s++) {
            char sn[32];
            setting_name(&settings[s], sn, sizeof sn);
            if (!in_list(o.only, sn) || (settings[s].case_a_only && cc.bc->name[0] != 'A'))
                continue;
            if (run_setting(&o, &cc, &settings[s], &R) != FXD_OK) {
                rc = TOOL_EXIT_INTERNAL;
                break;
            }
            for (; printed < R.n; printed++)
                print_row(&R.r[printed]);
            fflush(stdout);
        }
#if FXD_HAVE_OPENCV
        bench_cv_destroy(cc.cv);
#endif
        for (t = 0; t < o.nthreads; t++)
            bands_destroy(cc.pools[t]);
        free(cc.rgb);
        free(cc.gray);
    }
    if (o.callgrind)
        rmdir(g_cg_dir);
    g_load1 = loadavg();
    if (!o.child && rc == TOOL_EXIT_OK)
        printf("\nload average (1 min): %.2f at the start, %.2f at the end\n", g_load0, g_load1);
    if (rc == TOOL_EXIT_OK && o.json && write_json(&o, &R, cv_threads) != FXD_OK)
        rc = tool_fail(TOOL_EXIT_OUTPUT, "%s: cannot write the JSON: %s", o.json,
                       strerror(errno));
    free(R.r);
    return rc;
}
