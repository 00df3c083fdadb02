/*
 * tools/bench_opencv.h - cv::remap as fxd-bench's yardstick (C interface).
 *
 * Built only when the Makefile finds OpenCV (pkg-config opencv4), from
 * tools/bench_opencv.cpp, and linked into fxd-bench only; fxd-bench then
 * has FXD_HAVE_OPENCV=1. Nothing else in the project depends on OpenCV.
 *
 * The maps are made the way an OpenCV user would make them: float maps of
 * the exact source coordinates (computed by the caller from the fxdewarp
 * model, fxd_map_point) converted once with cv::convertMaps to the
 * fixed-point CV_16SC2 (+ CV_16UC1 fraction index) pair for INTER_LINEAR,
 * and to a rounded CV_16SC2 map alone for INTER_NEAREST. Frames run
 * cv::remap with BORDER_CONSTANT straight into the caller's buffers.
 * No C++ exception crosses this interface: failures come back as
 * fxd_status codes, with OpenCV's message on stderr.
 */
#ifndef FXD_BENCH_OPENCV_H
#define FXD_BENCH_OPENCV_H

#include <stddef.h>
#include <stdint.h>

#include "fxdewarp/image.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bench_cv bench_cv;

/** OpenCV's version string, e.g. "4.6.0". */
const char *bench_cv_version(void);

/** The parallel framework OpenCV was built with (the "Parallel framework"
 *  line of cv::getBuildInformation(), e.g. "TBB (ver 2021.8 ...)"), or "?". */
const char *bench_cv_parallel_framework(void);

/**
 * Make OpenCV run every call in the calling thread: cv::setNumThreads(0),
 * which in OpenCV 4.x (parallel.cpp) takes parallel_for_ down its
 * sequential path, as 1 also does. Returns cv::getNumThreads() afterwards
 * (for the record: with the TBB backend it still says the CPU count after
 * setNumThreads(0), yet nothing runs in parallel; fxd-bench checks the
 * process CPU time against the wall time of the OpenCV frames).
 */
int bench_cv_single_thread(void);

/**
 * Build the maps for an output of out_w x out_h: mapx/mapy are the exact
 * source coordinates of each output pixel (row-major, out_w * out_h
 * floats; an invalid pixel holds a coordinate far outside the source, so
 * BORDER_CONSTANT fills it). cmapx/cmapy are the same for the 4:2:0
 * chroma plane (cw x ch, in chroma-plane coordinates), or NULL.
 * @return FXD_OK, FXD_E_ARG, FXD_E_NOMEM, FXD_E_UNSUPPORTED (an OpenCV error)
 */
int bench_cv_create(bench_cv **out, uint32_t out_w, uint32_t out_h, const float *mapx,
                    const float *mapy, uint32_t cw, uint32_t ch, const float *cmapx,
                    const float *cmapy);

/**
 * One frame through cv::remap, INTER_LINEAR (nearest = 0) or INTER_NEAREST
 * (nearest = 1), BORDER_CONSTANT with `fill`. GRAY8, RGB24 and RGBA remap
 * plane 0 (CV_8UC1 / CV_8UC3 / CV_8UC4); NV12 remaps the Y plane (CV_8UC1, full map) and
 * the UV plane (CV_8UC2, the chroma map), as an OpenCV user would. dst's
 * buffers are written in place (never reallocated).
 * @return FXD_OK, FXD_E_ARG, FXD_E_FORMAT (other formats, or NV12 without
 *         a chroma map), FXD_E_UNSUPPORTED (an OpenCV error)
 */
int bench_cv_remap(bench_cv *cv, int nearest, const fxd_const_image *src, const fxd_image *dst,
                   const fxd_fill *fill);

/** Bytes of the maps a frame of `fmt` reads (linear: map1 + map2 of each
 *  plane; nearest: map1), 0 for a format bench_cv_remap refuses. */
size_t bench_cv_map_bytes(const bench_cv *cv, int nearest, fxd_pixfmt fmt);

void bench_cv_destroy(bench_cv *cv);

#ifdef __cplusplus
}
#endif

#endif /* FXD_BENCH_OPENCV_H */
