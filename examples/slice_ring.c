/*
 * slice_ring.c - slice mode as an ISP pipeline runs it: a sensor delivers
 * a frame SLICE rows at a time into a ring buffer, and each band of the
 * output is remapped as soon as the source rows it reads have arrived.
 *
 *   slice_ring MAP [SLICE]      (GRAY8; SLICE defaults to 16 rows)
 *
 * The ring holds N rows, the fewest the plan's slice table allows
 * (fxd_slice_ring_rows): the sensor writes source row r over ring row
 * r mod N, and fxd_plan_run_ring() reads the ring modulo N, so a band may
 * read across its end. The result is checked against the whole frame
 * remapped at once, and the ring's size printed beside the frame's. Exit
 * 0 when the bytes agree, 1 when they differ, 2 on a bad argument or map.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/io.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/plan.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"

/* The sensor's frame: any pattern will do. */
static uint8_t pixel(uint32_t x, uint32_t y)
{
    return (uint8_t)((x * 7u) ^ (y * 13u) ^ ((x * y) >> 5));
}

int main(int argc, char **argv)
{
    uint8_t *file = NULL, *frame, *ring, *whole, *out;
    size_t len, ss, ds;
    uint32_t slice = argc > 2 ? (uint32_t)strtoul(argv[2], NULL, 10) : 16u;
    uint32_t N, M, arrived = 0, next = 0, x, y, bands_run = 0;
    fxd_map map;
    fxd_plan plan;
    fxd_const_image src, rg;
    fxd_image dst;
    int st;

    if (argc < 2 || argc > 3 || slice == 0u) {
        fprintf(stderr, "usage: slice_ring MAP [SLICE]\n");
        return 2;
    }
    st = fxd_file_read(argv[1], (size_t)1 << 30, &file, &len);
    if (st == FXD_OK)
        st = fxd_map_open(&map, file, len);
    if (st != FXD_OK) {
        fprintf(stderr, "slice_ring: %s: %s\n", argv[1], fxd_status_str(st));
        free(file);
        return 2;
    }
    ss = map.src_width;
    ds = map.out_width;
    st = fxd_plan_init(&plan, &map, FXD_PIX_GRAY8, &ss, &ds, FXD_KERNEL_AUTO);
    if (st == FXD_OK)
        st = fxd_slice_ring_rows(&plan, slice, &N, &M);
    if (st != FXD_OK) {
        fprintf(stderr, "slice_ring: %s\n", fxd_status_str(st));
        free(file);
        return 2;
    }
    if (N == 0u)
        N = 1u; /* a map that reads nothing */
    frame = malloc(ss * map.src_height);
    ring = malloc(ss * N);
    whole = malloc(ds * map.out_height);
    out = malloc(ds * map.out_height);
    if (frame == NULL || ring == NULL || whole == NULL || out == NULL) {
        fprintf(stderr, "slice_ring: out of memory\n");
        return 2;
    }
    for (y = 0; y < map.src_height; y++)
        for (x = 0; x < map.src_width; x++)
            frame[y * ss + x] = pixel(x, y);

    /* the reference: the whole frame at once */
    memset(&src, 0, sizeof src);
    src.fmt = FXD_PIX_GRAY8;
    src.width = map.src_width;
    src.height = map.src_height;
    src.data[0] = frame;
    src.stride[0] = ss;
    memset(&dst, 0, sizeof dst);
    dst.fmt = FXD_PIX_GRAY8;
    dst.width = map.out_width;
    dst.height = map.out_height;
    dst.data[0] = whole;
    dst.stride[0] = ds;
    if (fxd_plan_run(&plan, &src, &dst, NULL, 0, map.out_height) != FXD_OK)
        return 2;

    /* the pipeline: a slice arrives, every band whose rows are in runs */
    dst.data[0] = out;
    memset(ring, 0, ss * N);
    rg = src;
    rg.height = N;
    rg.data[0] = ring;
    while (next < plan.nbands) {
        const uint32_t to = map.src_height - arrived < slice ? map.src_height : arrived + slice;
        for (; arrived < to; arrived++) /* the sensor's DMA */
            memcpy(ring + (size_t)(arrived % N) * ss, frame + (size_t)arrived * ss, ss);
        while (next < plan.nbands) {
            const uint32_t y0 = next * plan.band_h;
            const uint32_t y1 = y0 + plan.band_h < map.out_height ? y0 + plan.band_h
                                                                   : map.out_height;
            uint32_t first, last;
            (void)fxd_plan_band_rows(&plan, y0, y1, &first, &last);
            if (first <= last && last >= arrived)
                break; /* wait for the next slice */
            /* the ring holds the last N rows that arrived */
            st = fxd_plan_run_ring(&plan, &rg, arrived > N ? arrived - N : 0u, &dst, NULL, y0,
                                   y1);
            if (st != FXD_OK) {
                fprintf(stderr, "slice_ring: band %u: %s\n", next, fxd_status_str(st));
                return 2;
            }
            next++;
            bands_run++;
        }
    }
    st = memcmp(whole, out, ds * map.out_height) == 0 ? 0 : 1;
    printf("slice_ring: %ux%u -> %ux%u, %u bands of %u rows (kernel %s), %u-row slices: "
           "ring %u of %u source rows (%.1f%%; tallest band window %u): %s\n",
           map.src_width, map.src_height, map.out_width, map.out_height, bands_run, plan.band_h,
           fxd_plan_kernel_name(&plan), slice, N, map.src_height, 100.0 * N / map.src_height, M,
           st == 0 ? "the same bytes as the whole frame" : "DIFFERS from the whole frame");
    free(frame);
    free(ring);
    free(whole);
    free(out);
    free(file);
    return st;
}
