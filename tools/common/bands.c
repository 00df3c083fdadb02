/*
 * bands.c - a persistent pthread pool that runs fxd_remap over row bands.
 *
 * One mutex guards the job and the counters. Posting a frame bumps `gen`
 * and broadcasts `go`; worker k (1 .. n-1) runs band k when k < nbands,
 * stores its status and decrements `pending`; the last one signals `done`.
 * The caller runs band 0 meanwhile and then waits for pending == 0, so the
 * job's pointers stay valid while any worker uses them, and a worker never
 * sees a job twice (it remembers the generation it last saw).
 *
 * Frames run through plans (fxdewarp/plan.h: the kernel bound once, the
 * traversal chosen from the map), kept for the last few (map, format,
 * strides, kernel) seen; a plan is made before the frame is posted, so
 * the workers only read it. A frame a plan refuses runs through
 * fxd_remap, which reports what is wrong with it.
 */
#include "bands.h"

#include <pthread.h>
#include <stdlib.h>

#include <string.h>

#include "fxdewarp/mapfile.h"
#include "fxdewarp/plan.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"

/* Plans kept per pool: a tool runs one map and format, a benchmark a few
 * kernels of it in turn. */
#define BANDS_PLANS 4u

typedef struct bands_plan {
    const fxd_map *map;
    const uint8_t *base; /* the map's buffer, size and payload CRC: a map */
    size_t size;         /* rebuilt in place is a new map */
    uint32_t crc;
    fxd_pixfmt fmt;
    size_t ss[FXD_MAX_PLANES], ds[FXD_MAX_PLANES];
    fxd_kernel kernel;   /* the process default it was made for */
    int used;
    fxd_plan plan;
} bands_plan;

typedef struct bands_worker {
    bands_pool *pool;
    unsigned index;         /* band index it runs: 1 .. nthreads-1 */
    pthread_t tid;
} bands_worker;

struct bands_pool {
    unsigned nthreads;      /* the caller included */
    unsigned started;       /* workers running */
    bands_worker *workers;  /* nthreads - 1 */
    int *status;            /* per band, nthreads */
    pthread_mutex_t mu;
    pthread_cond_t go, done;
    unsigned long gen;      /* frames posted */
    unsigned pending;       /* worker bands of the current frame not finished */
    int quit;
    /* the current frame */
    const fxd_map *map;
    const fxd_const_image *src;
    const fxd_image *dst;
    const fxd_fill *fill;
    unsigned nbands;
    const fxd_plan *plan;   /* NULL: fxd_remap */
    bands_plan plans[BANDS_PLANS];
    unsigned next_plan;     /* the slot the next new plan takes */
};

unsigned bands_count(uint32_t height, unsigned nthreads)
{
    uint32_t units = height / 2u + (height & 1u); /* pairs of rows */
    if (nthreads == 0u || units == 0u)
        return 1u;
    return nthreads < units ? nthreads : (unsigned)units;
}

void bands_split(uint32_t height, unsigned nbands, unsigned i, uint32_t *y0, uint32_t *y1)
{
    uint64_t units = height / 2u + (height & 1u);
    uint64_t a, b;
    if (nbands == 0u)
        nbands = 1u;
    a = 2u * (units * i / nbands);
    b = 2u * (units * (i + 1u) / nbands);
    *y0 = (uint32_t)(a < height ? a : height);
    *y1 = (uint32_t)(b < height ? b : height);
}

static int run_band(const bands_pool *p, unsigned i)
{
    uint32_t y0, y1;
    bands_split(p->map->out_height, p->nbands, i, &y0, &y1);
    if (p->plan != NULL)
        return fxd_plan_run(p->plan, p->src, p->dst, p->fill, y0, y1);
    return fxd_remap(p->map, p->src, p->dst, p->fill, y0, y1);
}

static uint32_t le32_at(const uint8_t *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

/* The plan of this frame's map, format, strides and the process default
 * kernel: a kept one, or a new one in the next slot; NULL when no plan
 * takes the frame. */
static const fxd_plan *frame_plan(bands_pool *p, const fxd_map *map, const fxd_const_image *src,
                                  const fxd_image *dst)
{
    const fxd_kernel k = fxd_remap_kernel();
    const unsigned np = fxd_pixfmt_planes(src->fmt);
    bands_plan key, *b;
    unsigned i;
    if (map->base == NULL || map->size < FXD_MAP_HEADER_SIZE || np == 0u ||
        np > FXD_MAX_PLANES || dst->fmt != src->fmt)
        return NULL;
    memset(&key, 0, sizeof key);
    key.map = map;
    key.base = map->base;
    key.size = map->size;
    key.crc = le32_at(map->base + FXD_MAP_OFF_PAYLOAD_CRC);
    key.fmt = src->fmt;
    key.kernel = k;
    for (i = 0; i < np; i++) {
        key.ss[i] = src->stride[i];
        key.ds[i] = dst->stride[i];
    }
    for (i = 0; i < BANDS_PLANS; i++) {
        b = &p->plans[i];
        if (b->used && b->map == key.map && b->base == key.base && b->size == key.size &&
            b->crc == key.crc && b->fmt == key.fmt && b->kernel == key.kernel &&
            memcmp(b->ss, key.ss, sizeof key.ss) == 0 && memcmp(b->ds, key.ds, sizeof key.ds) == 0)
            return &b->plan;
    }
    b = &p->plans[p->next_plan];
    *b = key;
    /* a SIMD default the strides do not allow: AUTO binds the scalar kernel, as fxd_remap does */
    if (fxd_plan_init(&b->plan, map, src->fmt, key.ss, key.ds, k) != FXD_OK &&
        fxd_plan_init(&b->plan, map, src->fmt, key.ss, key.ds, FXD_KERNEL_AUTO) != FXD_OK)
        return NULL;
    b->used = 1;
    p->next_plan = (p->next_plan + 1u) % BANDS_PLANS;
    return &b->plan;
}

static void *worker_main(void *arg)
{
    bands_worker *w = arg;
    bands_pool *p = w->pool;
    /* Frames posted before this thread got here are still its to do: the
     * pool starts at generation 0, so that is where every worker starts. */
    unsigned long seen = 0;

    pthread_mutex_lock(&p->mu);
    for (;;) {
        while (p->gen == seen && !p->quit)
            pthread_cond_wait(&p->go, &p->mu);
        if (p->quit)
            break;
        seen = p->gen;
        if (w->index < p->nbands) {
            int st;
            pthread_mutex_unlock(&p->mu);
            st = run_band(p, w->index); /* the job is fixed until pending == 0 */
            pthread_mutex_lock(&p->mu);
            p->status[w->index] = st;
            if (--p->pending == 0u)
                pthread_cond_signal(&p->done);
        }
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

void bands_destroy(bands_pool *p)
{
    unsigned i;
    if (p == NULL)
        return;
    pthread_mutex_lock(&p->mu);
    p->quit = 1;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    for (i = 0; i < p->started; i++)
        pthread_join(p->workers[i].tid, NULL);
    pthread_cond_destroy(&p->done);
    pthread_cond_destroy(&p->go);
    pthread_mutex_destroy(&p->mu);
    free(p->workers);
    free(p->status);
    free(p);
}

int bands_create(bands_pool **out, unsigned nthreads)
{
    bands_pool *p;
    unsigned i;

    if (out == NULL)
        return FXD_E_ARG;
    *out = NULL;
    if (nthreads == 0u || nthreads > BANDS_MAX_THREADS)
        return FXD_E_ARG;
    p = calloc(1, sizeof *p);
    if (p == NULL)
        return FXD_E_NOMEM;
    p->nthreads = nthreads;
    p->status = calloc(nthreads, sizeof *p->status);
    p->workers = nthreads > 1u ? calloc(nthreads - 1u, sizeof *p->workers) : NULL;
    if (p->status == NULL || (nthreads > 1u && p->workers == NULL)) {
        free(p->status);
        free(p->workers);
        free(p);
        return FXD_E_NOMEM;
    }
    if (pthread_mutex_init(&p->mu, NULL) != 0) {
        free(p->status);
        free(p->workers);
        free(p);
        return FXD_E_NOMEM;
    }
    if (pthread_cond_init(&p->go, NULL) != 0) {
        pthread_mutex_destroy(&p->mu);
        free(p->status);
        free(p->workers);
        free(p);
        return FXD_E_NOMEM;
    }
    if (pthread_cond_init(&p->done, NULL) != 0) {
        pthread_cond_destroy(&p->go);
        pthread_mutex_destroy(&p->mu);
        free(p->status);
        free(p->workers);
        free(p);
        return FXD_E_NOMEM;
    }
    for (i = 0; i + 1u < nthreads; i++) {
        bands_worker *w = &p->workers[i];
        w->pool = p;
        w->index = i + 1u;
        if (pthread_create(&w->tid, NULL, worker_main, w) != 0) {
            bands_destroy(p); /* joins the ones started */
            return FXD_E_NOMEM;
        }
        p->started++;
    }
    *out = p;
    return FXD_OK;
}

unsigned bands_threads(const bands_pool *p)
{
    return p != NULL ? p->nthreads : 0u;
}

int bands_remap(bands_pool *p, const fxd_map *map, const fxd_const_image *src,
                const fxd_image *dst, const fxd_fill *fill)
{
    unsigned nb, i;

    if (p == NULL || map == NULL)
        return FXD_E_ARG;
    p->plan = src != NULL && dst != NULL ? frame_plan(p, map, src, dst) : NULL;
    nb = bands_count(map->out_height, p->nthreads);
    if (nb == 1u)
        return p->plan != NULL ? fxd_plan_run(p->plan, src, dst, fill, 0, map->out_height)
                               : fxd_remap(map, src, dst, fill, 0, map->out_height);

    pthread_mutex_lock(&p->mu);
    p->map = map;
    p->src = src;
    p->dst = dst;
    p->fill = fill;
    p->nbands = nb;
    p->pending = nb - 1u;
    p->gen++;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);

    p->status[0] = run_band(p, 0);

    pthread_mutex_lock(&p->mu);
    while (p->pending != 0u)
        pthread_cond_wait(&p->done, &p->mu);
    pthread_mutex_unlock(&p->mu);

    for (i = 0; i < nb; i++) {
        if (p->status[i] != FXD_OK)
            return p->status[i];
    }
    return FXD_OK;
}
