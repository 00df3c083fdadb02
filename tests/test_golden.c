/*
 * test_golden.c - golden vectors: the committed maps of maps/golden/,
 * applied to fixed inputs, must give the bytes digested in
 * maps/golden/digests.txt, on every architecture and with every kernel
 * (docs/golden.md).
 *
 *   test_golden                 check the committed vectors (make check)
 *   test_golden --write FILE    compute the digests with the scalar kernel
 *                               and write FILE (scripts/make-golden.sh)
 *
 * FXD_GOLDEN_DIR overrides the directory (default maps/golden, relative to
 * the repository root, where the suites run). FXD_GOLDEN_DUMP=DIR writes
 * the inputs and outputs into DIR, to look at or to diff on a target.
 *
 * Inputs are made here by integer code only, so they are the same bytes
 * everywhere: "scene" is the committed scene.ppm resampled (nearest) to the
 * map's source size and converted to each format; "noise" is xorshift32.
 * Neither this file nor the maps use floating point on the way to a digest.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "common/testutil.h"
#include "fxdewarp/image.h"
#include "fxdewarp/io.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"
#ifdef FXD_MESH_STEP_MIN /* mesh maps (format v1.1) in this build */
#include "fxdewarp/mesh.h"
#endif

#define MAX_MAPS 64
#define MAX_RECORDS 2048
#define KEY_LEN 160
#define PATH_LEN 1024

/* Fill for invalid pixels: gray 90; RGB 90,195,60; RGBA 90,195,60,129;
 * NV12/I420/YUYV/UYVY Y 90, U 195, V 60. Not the default, so it shows in
 * digests. */
static const fxd_fill GOLDEN_FILL = {{90, 195, 60, 129}};

static const fxd_pixfmt FORMATS[] = {FXD_PIX_GRAY8, FXD_PIX_RGB24, FXD_PIX_RGBA,
                                     FXD_PIX_NV12, FXD_PIX_I420, FXD_PIX_YUYV, FXD_PIX_UYVY};
#define N_FORMATS (sizeof FORMATS / sizeof FORMATS[0])

enum { IN_SCENE = 0, IN_NOISE = 1, N_INPUTS = 2 };
static const char *const INPUT_NAMES[N_INPUTS] = {"scene", "noise"};

/* ---- Kernels ------------------------------------------------------------ */

/* The kernel selection of remap.h, when this build has it: every kernel is
 * tried, those this build or this CPU lacks answer FXD_E_UNSUPPORTED. AUTO
 * (what applications get) runs last and is reported apart. fxd_kernel is
 * an enum, so its presence is seen through FXD_NO_SIMD, the config.h knob
 * that came with it (FXD_KERNEL_SCALAR in case it is ever a macro). */
#if defined(FXD_KERNEL_SCALAR) || defined(FXD_NO_SIMD)
#define HAVE_KERNEL_SELECT 1
static const struct {
    fxd_kernel id;
    const char *name;
} KERNELS[] = {
    {FXD_KERNEL_SCALAR, "scalar"}, {FXD_KERNEL_SSE2, "sse2"}, {FXD_KERNEL_AVX2, "avx2"},
    {FXD_KERNEL_NEON, "neon"},     {FXD_KERNEL_AUTO, "auto"},
};
#define N_KERNELS (sizeof KERNELS / sizeof KERNELS[0])
static int kernel_select(unsigned i) { return fxd_remap_set_kernel(KERNELS[i].id); }
static int kernel_is_auto(unsigned i) { return KERNELS[i].id == FXD_KERNEL_AUTO; }
static const char *kernel_name(unsigned i) { return KERNELS[i].name; }
static void kernel_reset(void) { (void)fxd_remap_set_kernel(FXD_KERNEL_AUTO); }
static const char *kernel_current(void) { return fxd_remap_kernel_name(); }
#else
#define HAVE_KERNEL_SELECT 0
#define N_KERNELS 1u
static int kernel_select(unsigned i) { (void)i; return FXD_OK; }
static int kernel_is_auto(unsigned i) { (void)i; return 0; }
static const char *kernel_name(unsigned i) { (void)i; return "default"; }
static void kernel_reset(void) {}
static const char *kernel_current(void) { return "default"; }
#endif

static const char *arch_name(void)
{
#if defined(__x86_64__)
    return "x86-64";
#elif defined(__aarch64__)
    return "aarch64";
#elif defined(__arm__) && defined(__ARM_ARCH) && __ARM_ARCH == 7
    return "armv7";
#elif defined(__arm__)
    return "arm";
#elif defined(__i386__)
    return "x86";
#else
    return "an unknown architecture";
#endif
}

/* ---- State ---------------------------------------------------------------- */

typedef struct gmap {
    char name[64];   /* file name, e.g. "coord-u16-f5.fxdmap" */
    char stem[64];   /* without ".fxdmap" */
    uint8_t *buf;
    size_t len;
    fxd_map map;
} gmap;

typedef struct digest {
    uint32_t crc;    /* fxd_crc32 */
    uint64_t fnv;    /* FNV-1a 64 */
} digest;

typedef struct record {
    char key[KEY_LEN];
    digest d;
    int used;
} record;

static struct {
    const char *dir;
    const char *dump;          /* NULL: no dump */
    int writing;               /* --write: record instead of compare */
    gmap maps[MAX_MAPS];
    unsigned nmaps;
    fxd_host_image scene;
    record rec[MAX_RECORDS];   /* digests.txt, or what --write records */
    unsigned nrec;
    unsigned errors;
} G;

static void gerr(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fflush(stderr);
    G.errors++;
}

static void path_in(char *out, const char *dir, const char *name)
{
    int k = snprintf(out, PATH_LEN, "%s/%s", dir, name);
    if (k < 0 || k >= PATH_LEN) {
        fprintf(stderr, "golden: path too long: %s/%s\n", dir, name);
        abort();
    }
}

/* ---- Digests -------------------------------------------------------------- */

static digest digest_init(void)
{
    digest d = {0u, 0xCBF29CE484222325ull};
    return d;
}

static void digest_bytes(digest *d, const uint8_t *p, size_t n)
{
    size_t i;
    d->crc = fxd_crc32(d->crc, p, n);
    for (i = 0; i < n; i++) {
        d->fnv ^= p[i];
        d->fnv *= 0x100000001B3ull;
    }
}

/* Over the packed planes: each plane's rows (row bytes only, no stride
 * padding), planes in order. */
static digest digest_image(const fxd_image *img)
{
    digest d = digest_init();
    unsigned p, np = fxd_pixfmt_planes(img->fmt);
    for (p = 0; p < np; p++) {
        uint32_t pw, ph, y;
        size_t row;
        fxd_plane_dims(img->fmt, p, img->width, img->height, &pw, &ph);
        row = (size_t)pw * fxd_pixfmt_plane_bpp(img->fmt, p);
        for (y = 0; y < ph; y++)
            digest_bytes(&d, img->data[p] + y * img->stride[p], row);
    }
    return d;
}

static record *find_record(const char *key)
{
    unsigned i;
    for (i = 0; i < G.nrec; i++)
        if (strcmp(G.rec[i].key, key) == 0)
            return &G.rec[i];
    return NULL;
}

/* Compare a digest with digests.txt, or record it (--write). Returns 1 on
 * a match. */
static int check_digest(const char *key, digest d, const char *kernel)
{
    record *r = find_record(key);
    if (G.writing) {
        if (r != NULL) {
            if (r->d.crc != d.crc || r->d.fnv != d.fnv) {
                gerr("golden: %s computed twice with different results\n", key);
                return 0;
            }
            return 1;
        }
        if (G.nrec == MAX_RECORDS || strlen(key) >= KEY_LEN) {
            gerr("golden: too many records or key too long: %s\n", key);
            return 0;
        }
        r = &G.rec[G.nrec++];
        strcpy(r->key, key);
        r->d = d;
        r->used = 1;
        return 1;
    }
    if (r == NULL) {
        gerr("golden: %s [kernel %s]: no digest in digests.txt (crc32 %08" PRIx32
             " fnv1a64 %016" PRIx64 "); regenerate with make golden?\n", key, kernel, d.crc,
             d.fnv);
        return 0;
    }
    r->used = 1;
    if (r->d.crc != d.crc || r->d.fnv != d.fnv) {
        gerr("golden: MISMATCH %s [kernel %s on %s]: got crc32 %08" PRIx32 " fnv1a64 %016" PRIx64
             ", want crc32 %08" PRIx32 " fnv1a64 %016" PRIx64 "\n", key, kernel, arch_name(),
             d.crc, d.fnv, r->d.crc, r->d.fnv);
        return 0;
    }
    return 1;
}

/* Parse digests.txt: "KEY... CRC32 FNV1A64" lines, '#' comments. */
static int load_digests(const char *path)
{
    uint8_t *buf;
    size_t len, pos = 0;
    unsigned lineno = 0;
    int st = fxd_file_read(path, 1u << 20, &buf, &len);
    if (st != FXD_OK) {
        fprintf(stderr, "golden: cannot read %s: %s\n", path, fxd_status_str(st));
        return -1;
    }
    while (pos < len) {
        char line[KEY_LEN + 64], *tok[8], *end;
        size_t n = 0, k;
        unsigned nt = 0, i;
        record *r;
        lineno++;
        while (pos + n < len && buf[pos + n] != '\n')
            n++;
        if (n >= sizeof line) {
            fprintf(stderr, "golden: %s:%u: line too long\n", path, lineno);
            free(buf);
            return -1;
        }
        memcpy(line, buf + pos, n);
        line[n] = 0;
        pos += n + 1;
        if (line[0] == '#' || line[0] == 0)
            continue;
        for (end = strtok(line, " \t"); end != NULL && nt < 8; end = strtok(NULL, " \t"))
            tok[nt++] = end;
        if (nt < 3 || strlen(tok[nt - 2]) != 8 || strlen(tok[nt - 1]) != 16 ||
            G.nrec == MAX_RECORDS) {
            fprintf(stderr, "golden: %s:%u: malformed line\n", path, lineno);
            free(buf);
            return -1;
        }
        r = &G.rec[G.nrec++];
        r->key[0] = 0;
        for (i = 0, k = 0; i + 2 < nt; i++) {
            size_t tl = strlen(tok[i]);
            if (k + tl + 2 > KEY_LEN) {
                fprintf(stderr, "golden: %s:%u: key too long\n", path, lineno);
                free(buf);
                return -1;
            }
            if (i > 0)
                r->key[k++] = ' ';
            memcpy(r->key + k, tok[i], tl + 1);
            k += tl;
        }
        r->d.crc = (uint32_t)strtoul(tok[nt - 2], &end, 16);
        if (*end != 0) {
            fprintf(stderr, "golden: %s:%u: bad crc32\n", path, lineno);
            free(buf);
            return -1;
        }
        r->d.fnv = (uint64_t)strtoull(tok[nt - 1], &end, 16);
        if (*end != 0) {
            fprintf(stderr, "golden: %s:%u: bad fnv1a64\n", path, lineno);
            free(buf);
            return -1;
        }
        r->used = 0;
    }
    free(buf);
    return 0;
}

static int write_digests(const char *path)
{
    char tmp[PATH_LEN];
    unsigned i, pass;
    FILE *fp;
    int k = snprintf(tmp, sizeof tmp, "%s.tmp", path);
    if (k < 0 || (size_t)k >= sizeof tmp || (fp = fopen(tmp, "w")) == NULL) {
        fprintf(stderr, "golden: cannot write %s\n", path);
        return -1;
    }
    fprintf(fp,
            "# fxdewarp golden digests: written by scripts/make-golden.sh (make golden), checked\n"
            "# by tests/test_golden.c; see docs/golden.md. Do not edit.\n"
            "# Each line: KEY... CRC32 FNV1A64, both over the bytes named by the key:\n"
            "#   map FILE BYTES                the committed map file, whole\n"
            "#   input NAME FORMAT WxH         an input image, packed planes\n"
            "#   out FILE FORMAT INPUT         FILE applied to INPUT, packed planes\n"
            "# CRC32: ISO-HDLC (fxd_crc32). FNV1A64: offset basis cbf29ce484222325,\n"
            "# prime 100000001b3. Packed planes: each plane's rows without padding,\n"
            "# planes in order (NV12: Y, UV; I420: Y, U, V).\n");
    for (pass = 0; pass < 3; pass++) {
        static const char *const kinds[3] = {"map ", "input ", "out "};
        for (i = 0; i < G.nrec; i++)
            if (strncmp(G.rec[i].key, kinds[pass], strlen(kinds[pass])) == 0)
                fprintf(fp, "%s %08" PRIx32 " %016" PRIx64 "\n", G.rec[i].key, G.rec[i].d.crc,
                        G.rec[i].d.fnv);
    }
    if (fclose(fp) != 0 || rename(tmp, path) != 0) {
        fprintf(stderr, "golden: cannot write %s\n", path);
        remove(tmp);
        return -1;
    }
    return 0;
}

/* ---- Dumps ------------------------------------------------------------------ */

static void dump_file(const char *name, const char *head, const fxd_image *img)
{
    char path[PATH_LEN];
    unsigned p, np = fxd_pixfmt_planes(img->fmt);
    FILE *fp;
    if (G.dump == NULL)
        return;
    if (mkdir(G.dump, 0777) != 0 && errno != EEXIST) {
        gerr("golden: cannot create %s\n", G.dump);
        return;
    }
    path_in(path, G.dump, name);
    if ((fp = fopen(path, "wb")) == NULL) {
        gerr("golden: cannot write %s\n", path);
        return;
    }
    if (head != NULL)
        fputs(head, fp);
    for (p = 0; p < np; p++) {
        uint32_t pw, ph, y;
        fxd_plane_dims(img->fmt, p, img->width, img->height, &pw, &ph);
        for (y = 0; y < ph; y++)
            fwrite(img->data[p] + y * img->stride[p], 1,
                   (size_t)pw * fxd_pixfmt_plane_bpp(img->fmt, p), fp);
    }
    if (fclose(fp) != 0)
        gerr("golden: cannot write %s\n", path);
}

static const char *y4m_tag(unsigned siting)
{
    return siting == FXD_SITING_LEFT ? "C420mpeg2"
         : siting == FXD_SITING_TOPLEFT ? "C420paldv" : "C420jpeg";
}

/* ---- Inputs ------------------------------------------------------------------ */

/* xorshift32 (Marsaglia 13, 17, 5); each byte is the top 8 bits of a step. */
static uint32_t xorshift32(uint32_t *s)
{
    uint32_t x = *s;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return *s = x;
}

static const uint8_t *scene_px(uint32_t x, uint32_t y, uint32_t w, uint32_t h)
{
    uint32_t sx = (uint32_t)((uint64_t)x * G.scene.width / w);
    uint32_t sy = (uint32_t)((uint64_t)y * G.scene.height / h);
    return G.scene.data + sy * G.scene.stride + sx * 3u;
}

/* BT.601: gray as fxd-map render --gray; Y, U, V video range as its Y4M
 * frames (the +32768 keeps the shifted value non-negative: >> of a negative
 * int is implementation-defined in C). */
static uint8_t luma_full(const uint8_t *p) { return (uint8_t)((77u * p[0] + 150u * p[1] + 29u * p[2] + 128u) >> 8); }
static uint8_t luma_video(const uint8_t *p) { return (uint8_t)(((66u * p[0] + 129u * p[1] + 25u * p[2] + 128u) >> 8) + 16u); }

static void make_input(tu_image *t, int which, fxd_pixfmt fmt, uint32_t w, uint32_t h)
{
    unsigned p, np = fxd_pixfmt_planes(fmt);
    uint32_t x, y;
    tu_image_alloc(t, fmt, w, h, 3);
    if (which == IN_NOISE) {
        uint32_t s = 0x9E3779B9u ^ ((uint32_t)fmt << 28) ^ (w << 14) ^ h;
        if (s == 0)
            s = 1;
        for (p = 0; p < np; p++) {
            uint32_t pw, ph;
            size_t row, i;
            fxd_plane_dims(fmt, p, w, h, &pw, &ph);
            row = (size_t)pw * fxd_pixfmt_plane_bpp(fmt, p);
            for (y = 0; y < ph; y++)
                for (i = 0; i < row; i++)
                    t->img.data[p][y * t->img.stride[p] + i] = (uint8_t)(xorshift32(&s) >> 24);
        }
        return;
    }
    for (y = 0; y < h; y++) {
        for (x = 0; x < w; x++) {
            const uint8_t *s = scene_px(x, y, w, h);
            uint8_t *d0 = t->img.data[0] + y * t->img.stride[0];
            switch (fmt) {
            case FXD_PIX_GRAY8: d0[x] = luma_full(s); break;
            case FXD_PIX_RGB24: memcpy(d0 + 3 * x, s, 3); break;
            case FXD_PIX_RGBA:
                memcpy(d0 + 4 * x, s, 3);
                d0[4 * x + 3] = (uint8_t)(x * 7u + y * 13u); /* a ramp with wrap edges */
                break;
            default: d0[x] = luma_video(s); break;
            }
        }
    }
    if (fxd_pixfmt_is_422(fmt)) { /* packed: Y at 2x (+1 UYVY), U V of pixels 2c, 2c + 1;
                                   * an odd width's unpaired Y stays 0 (tu_image_alloc) */
        const size_t yo = fmt == FXD_PIX_UYVY ? 1u : 0u, co = 1u - yo;
        for (y = 0; y < h; y++) {
            uint8_t *d0 = t->img.data[0] + y * t->img.stride[0];
            for (x = 0; x < w; x++)
                d0[2 * x + yo] = luma_video(scene_px(x, y, w, h));
            for (x = 0; 2 * x < w; x++) {
                uint32_t m[3], c, n = 2 * x + 1 < w ? 2u : 1u;
                const uint8_t *a = scene_px(2 * x, y, w, h);
                const uint8_t *b = n == 2u ? scene_px(2 * x + 1, y, w, h) : a;
                for (c = 0; c < 3; c++)
                    m[c] = (a[c] + b[c] + 1u) / 2u;
                d0[4 * x + co] = (uint8_t)((112u * m[2] + 128u + 32768u - 38u * m[0] - 74u * m[1]) >> 8);
                d0[4 * x + co + 2] = (uint8_t)((112u * m[0] + 128u + 32768u - 94u * m[1] - 18u * m[2]) >> 8);
            }
        }
    }
    if (fxd_pixfmt_is_420(fmt)) {
        uint32_t cw, chh;
        fxd_plane_dims(fmt, 1, w, h, &cw, &chh);
        for (y = 0; y < chh; y++) {
            for (x = 0; x < cw; x++) {
                uint32_t sum[3] = {0, 0, 0}, n = 0, dx, dy, c, m[3];
                uint8_t u, v;
                for (dy = 0; dy < 2; dy++)
                    for (dx = 0; dx < 2; dx++)
                        if (2 * x + dx < w && 2 * y + dy < h) {
                            const uint8_t *s = scene_px(2 * x + dx, 2 * y + dy, w, h);
                            for (c = 0; c < 3; c++)
                                sum[c] += s[c];
                            n++;
                        }
                for (c = 0; c < 3; c++)
                    m[c] = (sum[c] + n / 2) / n;
                u = (uint8_t)((112u * m[2] + 128u + 32768u - 38u * m[0] - 74u * m[1]) >> 8);
                v = (uint8_t)((112u * m[0] + 128u + 32768u - 94u * m[1] - 18u * m[2]) >> 8);
                if (fmt == FXD_PIX_NV12) {
                    t->img.data[1][y * t->img.stride[1] + 2 * x] = u;
                    t->img.data[1][y * t->img.stride[1] + 2 * x + 1] = v;
                } else {
                    t->img.data[1][y * t->img.stride[1] + x] = u;
                    t->img.data[2][y * t->img.stride[2] + x] = v;
                }
            }
        }
    }
}

/* ---- Loading ------------------------------------------------------------------- */

static int cmp_names(const void *a, const void *b)
{
    return strcmp(((const gmap *)a)->name, ((const gmap *)b)->name);
}

static int load_all(void)
{
    char path[PATH_LEN];
    uint8_t *buf;
    size_t len;
    DIR *d;
    struct dirent *e;
    unsigned i;
    int st;

    G.dir = getenv("FXD_GOLDEN_DIR");
    if (G.dir == NULL || G.dir[0] == 0)
        G.dir = "maps/golden";
    G.dump = getenv("FXD_GOLDEN_DUMP");
    if (G.dump != NULL && G.dump[0] == 0)
        G.dump = NULL;

    path_in(path, G.dir, "scene.ppm");
    if ((st = fxd_file_read(path, 1u << 20, &buf, &len)) != FXD_OK) {
        fprintf(stderr, "golden: %s: %s (the suites run from the repository root)\n", path,
                fxd_status_str(st));
        return -1;
    }
    st = fxd_pnm_decode(buf, len, &G.scene);
    free(buf);
    if (st != FXD_OK || G.scene.fmt != FXD_PIX_RGB24) {
        fprintf(stderr, "golden: %s: %s\n", path, st != FXD_OK ? fxd_status_str(st) : "not an RGB PPM");
        return -1;
    }

    if ((d = opendir(G.dir)) == NULL) {
        fprintf(stderr, "golden: cannot open %s\n", G.dir);
        return -1;
    }
    while ((e = readdir(d)) != NULL) {
        size_t n = strlen(e->d_name);
        gmap *gm;
        if (n <= 7 || strcmp(e->d_name + n - 7, ".fxdmap") != 0)
            continue;
        if (G.nmaps == MAX_MAPS || n >= sizeof G.maps[0].name) {
            fprintf(stderr, "golden: too many maps or name too long: %s\n", e->d_name);
            closedir(d);
            return -1;
        }
        gm = &G.maps[G.nmaps++];
        memcpy(gm->name, e->d_name, n + 1);
        memcpy(gm->stem, e->d_name, n - 7);
        gm->stem[n - 7] = 0;
    }
    closedir(d);
    qsort(G.maps, G.nmaps, sizeof G.maps[0], cmp_names);
    for (i = 0; i < G.nmaps; i++) {
        gmap *gm = &G.maps[i];
        path_in(path, G.dir, gm->name);
        if ((st = fxd_file_read(path, 1u << 24, &gm->buf, &gm->len)) != FXD_OK ||
            (st = fxd_map_open(&gm->map, gm->buf, gm->len)) != FXD_OK) {
            fprintf(stderr, "golden: %s: %s (%d)\n", path, fxd_status_str(st), st);
            return -1;
        }
    }
    if (G.nmaps == 0) {
        fprintf(stderr, "golden: no maps in %s\n", G.dir);
        return -1;
    }
    return 0;
}

static void free_all(void)
{
    unsigned i;
    for (i = 0; i < G.nmaps; i++)
        free(G.maps[i].buf);
    fxd_host_image_free(&G.scene);
    memset(&G, 0, sizeof G);
}

/* ---- The vectors ------------------------------------------------------------------ */

/* 4:2:0 formats need a 4:2:0 chroma plane, YUYV and UYVY a 4:2:2 one. */
static int map_serves(const gmap *gm, fxd_pixfmt fmt)
{
    const int c422 = gm->map.chroma.type != 0 && FXD_SITING_IS_422(gm->map.chroma_siting);
    if (fxd_pixfmt_is_422(fmt))
        return c422;
    return !fxd_pixfmt_is_420(fmt) || (gm->map.chroma.type != 0 && !c422);
}

static void prefill(const fxd_image *img, uint8_t v)
{
    unsigned p, np = fxd_pixfmt_planes(img->fmt);
    for (p = 0; p < np; p++) {
        uint32_t pw, ph, y;
        fxd_plane_dims(img->fmt, p, img->width, img->height, &pw, &ph);
        for (y = 0; y < ph; y++) {
            memset(img->data[p] + y * img->stride[p], v, (size_t)pw * fxd_pixfmt_plane_bpp(img->fmt, p));
            /* packed 4:2:2, odd width: the core never changes the last
             * macropixel's unpaired Y; it holds the fill Y, as fxd-apply's */
            if (fxd_pixfmt_is_422(img->fmt) && (img->width & 1u))
                img->data[p][y * img->stride[p] + 4u * pw - (img->fmt == FXD_PIX_YUYV ? 2u : 1u)] =
                    GOLDEN_FILL.v[0];
        }
    }
}

/* Bands of 1, 2, 3, 5, 7 rows, repeating: odd and even starts, so chroma
 * rows are split at both parities. */
static int remap_banded(const fxd_map *m, const fxd_const_image *src, const fxd_image *dst)
{
    static const uint32_t sizes[] = {1, 2, 3, 5, 7};
    uint32_t y = 0, k = 0;
    while (y < m->out_height) {
        uint32_t y1 = y + sizes[k++ % 5];
        int st;
        if (y1 > m->out_height)
            y1 = m->out_height;
        if ((st = fxd_remap(m, src, dst, &GOLDEN_FILL, y, y1)) != FXD_OK)
            return st;
        y = y1;
    }
    return FXD_OK;
}

/* A map with a tile plan, tile by tile (fxd_remap_tile), each tile's
 * source copied into a buffer of just its rectangle. Returns a status. */
static int remap_tiled(const fxd_map *m, const fxd_const_image *src, const fxd_image *dst)
{
    const unsigned np = fxd_pixfmt_planes(src->fmt);
    uint32_t t;
    int st = FXD_OK;
    for (t = 0; t < m->full.tiles_x * m->full.tiles_y && st == FXD_OK; t++) {
        fxd_rect o, r[2];
        fxd_const_image ts;
        fxd_image td;
        uint8_t *mem[FXD_MAX_PLANES] = {NULL, NULL, NULL};
        unsigned p;
        memset(&ts, 0, sizeof ts);
        if ((st = fxd_map_tile(m, FXD_PLANE_FULL, t, &o, &r[0])) != FXD_OK ||
            (np > 1u && (st = fxd_map_tile(m, FXD_PLANE_CHROMA, t, NULL, &r[1])) != FXD_OK) ||
            (st = fxd_image_region(dst, &o, &td)) != FXD_OK)
            break;
        ts.fmt = src->fmt;
        ts.width = r[0].w;
        ts.height = r[0].h;
        for (p = 0; p < np; p++) {
            const fxd_rect *rp = &r[p == 0u ? 0 : 1];
            const size_t row = rp->w * fxd_pixfmt_plane_bpp(src->fmt, p);
            uint32_t y;
            if (rp->w == 0u)
                continue;
            if ((mem[p] = malloc(row * rp->h)) == NULL)
                return FXD_E_NOMEM;
            for (y = 0; y < rp->h; y++)
                memcpy(mem[p] + y * row, src->data[p] + (size_t)(rp->y + y) * src->stride[p] +
                       (size_t)rp->x * fxd_pixfmt_plane_bpp(src->fmt, p), row);
            ts.data[p] = mem[p];
            ts.stride[p] = row;
        }
        st = fxd_remap_tile(m, t, &ts, &td, &GOLDEN_FILL);
        for (p = 0; p < np; p++)
            free(mem[p]);
    }
    return st;
}

static int tiles_serve(const fxd_map *m, fxd_pixfmt fmt)
{
    return m->full.tiles != NULL &&
           (fmt == FXD_PIX_GRAY8 || fmt == FXD_PIX_RGB24 || fmt == FXD_PIX_RGBA ||
            fmt == FXD_PIX_NV12 || fmt == FXD_PIX_I420);
}

/* One map, one format, one input, with the selected kernel: the input's
 * digest, the whole frame's digest, and the banded frame equal to it.
 * Returns 1 when all three hold. */
static int run_vector(const gmap *gm, fxd_pixfmt fmt, int input, const char *kernel)
{
    const fxd_map *m = &gm->map;
    tu_image src, dst, band;
    fxd_const_image cs;
    char key[KEY_LEN], name[PATH_LEN];
    int ok = 1, st;
    digest dg;

    make_input(&src, input, fmt, m->src_width, m->src_height);
    snprintf(key, sizeof key, "input %s %s %ux%u", INPUT_NAMES[input], fxd_pixfmt_name(fmt),
             (unsigned)m->src_width, (unsigned)m->src_height);
    ok &= check_digest(key, digest_image(&src.img), kernel);
    cs = fxd_image_const(&src.img);

    /* different prefills: a pixel left unwritten makes the two differ */
    tu_image_alloc(&dst, fmt, m->out_width, m->out_height, 5);
    tu_image_alloc(&band, fmt, m->out_width, m->out_height, 1);
    prefill(&dst.img, 0xEE);
    prefill(&band.img, 0x11);
    snprintf(key, sizeof key, "out %s %s %s", gm->name, fxd_pixfmt_name(fmt), INPUT_NAMES[input]);
    if ((st = fxd_remap_frame(m, &cs, &dst.img, &GOLDEN_FILL)) != FXD_OK) {
        gerr("golden: %s [kernel %s]: fxd_remap_frame: %s\n", key, kernel, fxd_status_str(st));
        ok = 0;
    } else if ((st = remap_banded(m, &cs, &band.img)) != FXD_OK) {
        gerr("golden: %s [kernel %s]: fxd_remap (bands): %s\n", key, kernel, fxd_status_str(st));
        ok = 0;
    } else {
        dg = digest_image(&dst.img);
        if (!check_digest(key, dg, kernel))
            ok = 0;
        if (!tu_image_equal(&dst.img, &band.img)) {
            gerr("golden: %s [kernel %s]: row bands differ from the whole frame\n", key, kernel);
            ok = 0;
        }
        if (tiles_serve(m, fmt)) { /* the tile plan's path gives the same bytes */
            prefill(&band.img, 0x33);
            if ((st = remap_tiled(m, &cs, &band.img)) != FXD_OK) {
                gerr("golden: %s [kernel %s]: fxd_remap_tile: %s\n", key, kernel,
                     fxd_status_str(st));
                ok = 0;
            } else if (!tu_image_equal(&dst.img, &band.img)) {
                gerr("golden: %s [kernel %s]: tiles differ from the whole frame\n", key, kernel);
                ok = 0;
            }
        }
        if (!tu_image_guards_ok(&src) || !tu_image_guards_ok(&dst) || !tu_image_guards_ok(&band)) {
            gerr("golden: %s [kernel %s]: write outside the image\n", key, kernel);
            ok = 0;
        }
        if (G.dump != NULL && (G.writing || !ok)) {
            snprintf(name, sizeof name, "out-%s.%s.%s%s%s.raw", gm->stem, INPUT_NAMES[input],
                     fxd_pixfmt_name(fmt), G.writing ? "" : ".", G.writing ? "" : kernel);
            dump_file(name, NULL, &dst.img);
        }
    }
    if (G.dump != NULL && input == IN_SCENE && fxd_pixfmt_is_422(fmt)) {
        /* raw frames, for fxd-apply --src-format (scripts/make-golden.sh) */
        snprintf(name, sizeof name, "in-%s.scene.%s", gm->stem, fxd_pixfmt_name(fmt));
        dump_file(name, NULL, &src.img);
    }
    if (G.dump != NULL && input == IN_SCENE &&
        (fmt == FXD_PIX_RGB24 || (fmt == FXD_PIX_I420 && m->chroma.type != 0))) {
        char head[128];
        if (fmt == FXD_PIX_RGB24)
            snprintf(head, sizeof head, "P6\n%u %u\n255\n", (unsigned)m->src_width,
                     (unsigned)m->src_height);
        else
            snprintf(head, sizeof head, "YUV4MPEG2 W%u H%u F25:1 Ip A1:1 %s\nFRAME\n",
                     (unsigned)m->src_width, (unsigned)m->src_height, y4m_tag(m->chroma_siting));
        snprintf(name, sizeof name, "in-%s.scene.%s", gm->stem, fmt == FXD_PIX_RGB24 ? "ppm" : "y4m");
        dump_file(name, head, &src.img);
    }
    tu_image_free(&src);
    tu_image_free(&dst);
    tu_image_free(&band);
    return ok;
}

/* The map files themselves, so a regenerated map without new digests (or
 * a damaged checkout) is named as such rather than as a core mismatch. */
static void check_map_files(void)
{
    unsigned i;
    for (i = 0; i < G.nmaps; i++) {
        char key[KEY_LEN];
        digest d = digest_init();
        digest_bytes(&d, G.maps[i].buf, G.maps[i].len);
        snprintf(key, sizeof key, "map %s %zu", G.maps[i].name, G.maps[i].len);
        check_digest(key, d, "none");
    }
}

/* Every vector with kernel k; returns the number that passed, *total the
 * number run. */
static unsigned run_all(unsigned k, unsigned *total)
{
    unsigned i, f, in, passed = 0, n = 0;
    for (i = 0; i < G.nmaps; i++) {
        for (f = 0; f < N_FORMATS; f++) {
            if (!map_serves(&G.maps[i], FORMATS[f]))
                continue;
            for (in = 0; in < N_INPUTS; in++) {
                n++;
                passed += (unsigned)run_vector(&G.maps[i], FORMATS[f], (int)in, kernel_name(k));
            }
        }
    }
    *total = n;
    return passed;
}

/* ---- Tests -------------------------------------------------------------------------- */

static int group_setup(void **state)
{
    char path[PATH_LEN];
    (void)state;
    if (load_all() != 0)
        return -1;
    path_in(path, G.dir, "digests.txt");
    return load_digests(path);
}

static int group_teardown(void **state)
{
    (void)state;
    kernel_reset();
    free_all();
    return 0;
}

/* The set covers what it claims to (docs/golden.md): every entry format
 * and kind at the fraction bits named, each chroma siting, maps with and
 * without chroma, invalid and valid pixels in every lens map, the worked
 * example, and u24 entries that really use their third byte. */
enum {
    C_U16_F5 = 1, C_U16_F8 = 2, C_U24_F8 = 4, C_W_F5 = 8, C_W_F7 = 16,
    C_ALL = 31
};

static uint32_t rd_le(const uint8_t *p, unsigned n)
{
    uint32_t v = 0;
    while (n--)
        v = v << 8 | p[n];
    return v;
}

static unsigned plane_class(const fxd_map_plane *mp)
{
    if (mp->entry_format == FXD_EFMT_COORD_U16 && mp->frac_bits == 5) return C_U16_F5;
    if (mp->entry_format == FXD_EFMT_COORD_U16 && mp->frac_bits == 8) return C_U16_F8;
    if (mp->entry_format == FXD_EFMT_COORD_U24 && mp->frac_bits == 8) return C_U24_F8;
    if (mp->entry_format == FXD_EFMT_WEIGHTS_U16 && mp->frac_bits == 5) return C_W_F5;
    if (mp->entry_format == FXD_EFMT_WEIGHTS_U16 && mp->frac_bits == 7) return C_W_F7;
    return 0;
}

/* Counts invalid pixels; *big set when an x or y needs more than 16 bits. */
static uint32_t plane_invalid(const fxd_map_plane *mp, int *big)
{
    uint32_t x, y, inv = 0;
#ifdef FXD_MESH_STEP_MIN
    if (mp->type == FXD_SECT_MESH) {
        for (y = 0; y < mp->height; y++) {
            uint32_t xs[64], count, k, valid = 0;
            assert_int_equal(fxd_mesh_row_spans(mp, y, xs, 32, &count), FXD_OK);
            assert_true(count <= 32);
            for (k = 0; k < count; k++)
                valid += xs[2 * k + 1] - xs[2 * k];
            inv += mp->width - valid;
        }
        return inv;
    }
#endif
    for (y = 0; y < mp->height; y++) {
        for (x = 0; x < mp->width; x++) {
            const uint8_t *e = mp->entries + y * mp->row_bytes + x * mp->entry_size;
            if (mp->entry_format == FXD_EFMT_COORD_U24) {
                uint32_t qx = rd_le(e, 3), qy = rd_le(e + 3, 3);
                if (qx == 0xFFFFFFu)
                    inv++;
                else if (qx > 0xFFFFu || qy > 0xFFFFu)
                    *big = 1;
            } else if (rd_le(e, 2) == 0xFFFFu) {
                inv++;
            }
        }
    }
    return inv;
}

/* Mesh maps: both vertex formats, with and without chroma, and the three
 * cases r = 2s - min(2s, 15 - F) = 0, 1, >= 2 of the interpolation's
 * rounding (mesh.h). */
enum {
    M_S16 = 1, M_S24 = 2, M_R0 = 4, M_R1 = 8, M_R2 = 16, M_PLAIN = 32, M_CHROMA = 64,
    M_ALL = 127
};

static unsigned mesh_class(const fxd_map *m)
{
    unsigned c = 0;
#ifdef FXD_MESH_STEP_MIN
    const fxd_map_plane *mp = &m->full;
    unsigned s2 = 2u * mp->mesh_step, h = 15u - mp->frac_bits, r;
    if (mp->type != FXD_SECT_MESH)
        return 0;
    r = s2 > h ? s2 - h : 0;
    c |= mp->entry_format == FXD_EFMT_VERTEX_S16 ? M_S16 : 0;
    c |= mp->entry_format == FXD_EFMT_VERTEX_S24 ? M_S24 : 0;
    c |= r == 0 ? M_R0 : r == 1 ? M_R1 : M_R2;
    c |= m->chroma.type != 0 ? M_CHROMA : M_PLAIN;
#else
    (void)m;
#endif
    return c;
}

static void test_set_complete(void **state)
{
    unsigned i, plain = 0, chroma = 0, sitings = 0, example = 0, mesh = 0;
    int big = 0;
    (void)state;
    for (i = 0; i < G.nmaps; i++) {
        const fxd_map *m = &G.maps[i].map;
        unsigned c = plane_class(&m->full);
        mesh |= mesh_class(m);
        uint32_t inv = plane_invalid(&m->full, &big), n = m->out_width * m->out_height;
        if (m->out_width == 2 && m->out_height == 2 && m->src_width == 4 && m->src_height == 3) {
            example = inv == 1;
            continue;
        }
        if (inv == 0 || inv == n) {
            print_error("%s: %u of %u pixels invalid: a golden lens map needs both\n",
                        G.maps[i].name, (unsigned)inv, (unsigned)n);
            fail();
        }
        if (m->chroma.type != 0) {
            uint32_t cinv = plane_invalid(&m->chroma, &big);
            assert_true(cinv > 0 && cinv < m->chroma.width * m->chroma.height);
            assert_int_equal(plane_class(&m->chroma), c);
            chroma |= c;
            sitings |= 1u << m->chroma_siting;
        } else {
            plain |= c;
        }
    }
#ifdef FXD_MESH_STEP_MIN
    const unsigned mesh_want = M_ALL;
#else
    const unsigned mesh_want = 0;
#endif
    if (plain != C_ALL || chroma != C_ALL || sitings != (0xEu | 1u << FXD_SITING_422) ||
        !example || !big || mesh != mesh_want) {
        print_error("golden set incomplete: plain %#x chroma %#x (want %#x), sitings %#x "
                    "(want 0x4000e), example %u, u24 above 16 bits %d, mesh %#x (want %#x)\n",
                    plain, chroma, C_ALL, sitings, example, big, mesh, mesh_want);
        fail();
    }
}

/* A map without chroma refuses the 4:2:0 formats (so "the formats it
 * serves" is what the core says, not a guess of this file). */
static void test_served_formats(void **state)
{
    unsigned i, f;
    (void)state;
    for (i = 0; i < G.nmaps; i++) {
        const fxd_map *m = &G.maps[i].map;
        for (f = 0; f < N_FORMATS; f++) {
            tu_image src, dst;
            fxd_const_image cs;
            int st;
            tu_image_alloc(&src, FORMATS[f], m->src_width, m->src_height, 0);
            tu_image_alloc(&dst, FORMATS[f], m->out_width, m->out_height, 0);
            cs = fxd_image_const(&src.img);
            st = fxd_remap_frame(m, &cs, &dst.img, &GOLDEN_FILL);
            assert_int_equal(st, map_serves(&G.maps[i], FORMATS[f]) ? FXD_OK : FXD_E_FORMAT);
            tu_image_free(&src);
            tu_image_free(&dst);
        }
    }
}

static void test_map_files(void **state)
{
    (void)state;
    G.errors = 0;
    check_map_files();
    assert_int_equal(G.errors, 0);
}

static void test_vectors(void **state)
{
    char ran[128] = "", auto_name[32] = "";
    unsigned k, nk = 0, total = 0, failed = 0, auto_ok = 0;
    (void)state;
    G.errors = 0;
    for (k = 0; k < N_KERNELS; k++) {
        unsigned passed, n;
        int st = kernel_select(k);
        if (st == FXD_E_UNSUPPORTED) {
            print_message("golden: kernel %s: not available on %s, skipped\n", kernel_name(k),
                          arch_name());
            continue;
        }
        if (st != FXD_OK) {
            print_error("golden: selecting kernel %s: %s\n", kernel_name(k), fxd_status_str(st));
            failed++;
            continue;
        }
        passed = run_all(k, &n);
        total = n;
        print_message("golden: kernel %s: %u of %u vectors passed\n", kernel_name(k), passed, n);
        if (passed != n)
            failed++;
        if (kernel_is_auto(k)) {
            auto_ok = passed == n;
            snprintf(auto_name, sizeof auto_name, "%s", kernel_current());
            continue;
        }
        if (passed == n) {
            snprintf(ran + strlen(ran), sizeof ran - strlen(ran), "%s%s", nk ? ", " : "",
                     kernel_name(k));
            nk++;
        }
    }
    kernel_reset();
    /* every line of digests.txt was used: none is stale */
    for (k = 0; k < G.nrec; k++)
        if (!G.rec[k].used)
            gerr("golden: digests.txt line '%s' matches no committed vector\n", G.rec[k].key);
    if (failed == 0 && G.errors == 0) {
        printf("golden: %u vectors x %u kernel%s (%s%s) passed on %s%s%s%s\n", total, nk,
               nk == 1 ? "" : "s", ran, HAVE_KERNEL_SELECT ? "" : "; no kernel selection in this build",
               arch_name(), auto_ok ? ", and with FXD_KERNEL_AUTO (= " : "",
               auto_ok ? auto_name : "", auto_ok ? ")" : "");
        fflush(stdout);
    }
    if (failed != 0 || G.errors != 0)
        print_error("golden: FAILED on %s; FXD_GOLDEN_DUMP=DIR writes the inputs and the "
                    "failing outputs (docs/golden.md)\n", arch_name());
    assert_int_equal(failed, 0);
    assert_int_equal(G.errors, 0);
    assert_true(nk > 0);
}

/* ---- --write ---------------------------------------------------------------------- */

static int write_mode(const char *path)
{
    unsigned n, passed;
    unsigned k = 0;
    int st;
    G.writing = 1;
    if (load_all() != 0)
        return 1;
    G.writing = 1;
    /* the scalar reference (the first kernel) defines the digests */
    if ((st = kernel_select(k)) != FXD_OK) {
        fprintf(stderr, "golden: selecting kernel %s: %s\n", kernel_name(k), fxd_status_str(st));
        return 1;
    }
    check_map_files();
    passed = run_all(k, &n);
    kernel_reset();
    if (passed != n || G.errors != 0 || write_digests(path) != 0)
        return 1;
    printf("golden: wrote %s: %u maps, %u vectors (kernel %s on %s)\n", path, G.nmaps, n,
           kernel_name(k), arch_name());
    free_all();
    return 0;
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_set_complete),
        cmocka_unit_test(test_served_formats),
        cmocka_unit_test(test_map_files),
        cmocka_unit_test(test_vectors),
    };
    if (argc == 3 && strcmp(argv[1], "--write") == 0)
        return write_mode(argv[2]);
    if (argc != 1) {
        fprintf(stderr, "usage: %s [--write DIGESTS]\n", argv[0]);
        return 2;
    }
    return cmocka_run_group_tests_name("golden", tests, group_setup, group_teardown);
}
