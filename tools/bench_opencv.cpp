/*
 * bench_opencv.cpp - cv::remap with fixed-point maps, behind a C interface
 * (bench_opencv.h), for fxd-bench's comparison. Benchmark only.
 */
#include "bench_opencv.h"

#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "fxdewarp/status.h"

struct bench_cv {
    cv::Mat lin1, lin2; /* luma: CV_16SC2 integer parts, CV_16UC1 fraction index */
    cv::Mat nn1;        /* luma: CV_16SC2 rounded */
    cv::Mat clin1, clin2, cnn1; /* chroma, when given */
};

static void report(const char *what, const std::exception &e)
{
    std::fprintf(stderr, "fxd-bench: OpenCV %s: %s\n", what, e.what());
}

extern "C" const char *bench_cv_version(void)
{
    return CV_VERSION;
}

extern "C" const char *bench_cv_parallel_framework(void)
{
    static std::string line;
    try {
        if (line.empty()) {
            const std::string &bi = cv::getBuildInformation();
            std::string::size_type p = bi.find("Parallel framework:");
            if (p == std::string::npos)
                return "?";
            p += sizeof "Parallel framework:" - 1;
            p = bi.find_first_not_of(' ', p);
            std::string::size_type e = bi.find('\n', p);
            line = bi.substr(p, e == std::string::npos ? std::string::npos : e - p);
        }
        return line.c_str();
    } catch (const std::exception &e) {
        report("getBuildInformation", e);
        return "?";
    }
}

extern "C" int bench_cv_single_thread(void)
{
    try {
        cv::setNumThreads(0);
        return cv::getNumThreads();
    } catch (const std::exception &e) {
        report("setNumThreads", e);
        return -1;
    }
}

static void make_maps(int w, int h, const float *mx, const float *my, cv::Mat &lin1,
                      cv::Mat &lin2, cv::Mat &nn1)
{
    /* Header-only views of the caller's float maps; convertMaps copies. */
    cv::Mat fx(h, w, CV_32FC1, const_cast<float *>(mx));
    cv::Mat fy(h, w, CV_32FC1, const_cast<float *>(my));
    cv::convertMaps(fx, fy, lin1, lin2, CV_16SC2, false);
    cv::convertMaps(fx, fy, nn1, cv::noArray(), CV_16SC2, true);
}

extern "C" int bench_cv_create(bench_cv **out, uint32_t out_w, uint32_t out_h,
                               const float *mapx, const float *mapy, uint32_t cw, uint32_t ch,
                               const float *cmapx, const float *cmapy)
{
    if (out == NULL)
        return FXD_E_ARG;
    *out = NULL;
    if (mapx == NULL || mapy == NULL || out_w == 0 || out_h == 0 || out_w > 32767 ||
        out_h > 32767 || ((cmapx == NULL) != (cmapy == NULL)))
        return FXD_E_ARG;
    bench_cv *cv = new (std::nothrow) bench_cv;
    if (cv == NULL)
        return FXD_E_NOMEM;
    try {
        make_maps((int)out_w, (int)out_h, mapx, mapy, cv->lin1, cv->lin2, cv->nn1);
        if (cmapx != NULL && cw > 0 && ch > 0)
            make_maps((int)cw, (int)ch, cmapx, cmapy, cv->clin1, cv->clin2, cv->cnn1);
    } catch (const std::bad_alloc &) {
        delete cv;
        return FXD_E_NOMEM;
    } catch (const std::exception &e) {
        report("convertMaps", e);
        delete cv;
        return FXD_E_UNSUPPORTED;
    }
    *out = cv;
    return FXD_OK;
}

/* One plane: nch interleaved 8-bit channels. */
static int remap_plane(const cv::Mat &m1, const cv::Mat &m2, int nearest, const uint8_t *src,
                       size_t src_stride, uint32_t sw, uint32_t sh, uint8_t *dst,
                       size_t dst_stride, uint32_t dw, uint32_t dh, int nch,
                       const uint8_t *fill)
{
    const int type = CV_MAKETYPE(CV_8U, nch);
    if ((uint32_t)m1.cols != dw || (uint32_t)m1.rows != dh)
        return FXD_E_SIZE;
    cv::Mat s((int)sh, (int)sw, type, const_cast<uint8_t *>(src), src_stride);
    cv::Mat d((int)dh, (int)dw, type, dst, dst_stride);
    cv::Scalar border(fill[0], nch > 1 ? fill[1] : 0, nch > 2 ? fill[2] : 0, nch > 3 ? fill[3] : 0);
    if (nearest)
        cv::remap(s, d, m1, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, border);
    else
        cv::remap(s, d, m1, m2, cv::INTER_LINEAR, cv::BORDER_CONSTANT, border);
    /* remap create()s its output: same size and type keep our buffer. */
    return d.data == dst ? FXD_OK : FXD_E_ARG;
}

extern "C" int bench_cv_remap(bench_cv *cv, int nearest, const fxd_const_image *src,
                              const fxd_image *dst, const fxd_fill *fill)
{
    if (cv == NULL || src == NULL || dst == NULL || fill == NULL || src->fmt != dst->fmt)
        return FXD_E_ARG;
    const cv::Mat &m1 = nearest ? cv->nn1 : cv->lin1;
    try {
        switch (src->fmt) {
        case FXD_PIX_GRAY8:
        case FXD_PIX_RGB24:
        case FXD_PIX_RGBA:
            return remap_plane(m1, cv->lin2, nearest, src->data[0], src->stride[0], src->width,
                               src->height, dst->data[0], dst->stride[0], dst->width,
                               dst->height, (int)fxd_pixfmt_plane_bpp(src->fmt, 0), fill->v);
        case FXD_PIX_NV12: {
            if (cv->lin1.empty() || cv->clin1.empty())
                return FXD_E_FORMAT;
            int st = remap_plane(m1, cv->lin2, nearest, src->data[0], src->stride[0],
                                 src->width, src->height, dst->data[0], dst->stride[0],
                                 dst->width, dst->height, 1, fill->v);
            if (st != FXD_OK)
                return st;
            return remap_plane(nearest ? cv->cnn1 : cv->clin1, cv->clin2, nearest, src->data[1],
                               src->stride[1], (src->width + 1) / 2, (src->height + 1) / 2,
                               dst->data[1], dst->stride[1], (dst->width + 1) / 2,
                               (dst->height + 1) / 2, 2, fill->v + 1);
        }
        default:
            return FXD_E_FORMAT;
        }
    } catch (const std::bad_alloc &) {
        return FXD_E_NOMEM;
    } catch (const std::exception &e) {
        report("remap", e);
        return FXD_E_UNSUPPORTED;
    }
}

static size_t mat_bytes(const cv::Mat &m)
{
    return m.empty() ? 0 : m.total() * m.elemSize();
}

extern "C" size_t bench_cv_map_bytes(const bench_cv *cv, int nearest, fxd_pixfmt fmt)
{
    size_t luma, chroma;
    if (cv == NULL)
        return 0;
    luma = nearest ? mat_bytes(cv->nn1) : mat_bytes(cv->lin1) + mat_bytes(cv->lin2);
    chroma = nearest ? mat_bytes(cv->cnn1) : mat_bytes(cv->clin1) + mat_bytes(cv->clin2);
    switch (fmt) {
    case FXD_PIX_GRAY8:
    case FXD_PIX_RGB24:
    case FXD_PIX_RGBA: return luma;
    case FXD_PIX_NV12: return luma + chroma;
    default: return 0;
    }
}

extern "C" void bench_cv_destroy(bench_cv *cv)
{
    delete cv;
}
