/*
 * image.c - pixel format facts and packed-image helpers.
 */
#include "fxdewarp/image.h"
#include "fxdewarp/status.h"

/* Planes and plane 0's bytes a pixel, by format: NONE, GRAY8, RGB24, RGBA,
 * NV12 (its UV plane: 2), I420, YUYV, UYVY (a 4-byte macropixel). */
static const uint8_t fmt_planes[8] = {0, 1, 1, 1, 2, 3, 1, 1};
static const uint8_t fmt_bpp0[8] = {0, 1, 3, 4, 1, 1, 4, 4};

unsigned fxd_pixfmt_planes(fxd_pixfmt fmt)
{
    return (unsigned)fmt < 8u ? fmt_planes[fmt] : 0u;
}

unsigned fxd_pixfmt_plane_bpp(fxd_pixfmt fmt, unsigned plane)
{
    if (plane >= fxd_pixfmt_planes(fmt))
        return 0;
    return fmt == FXD_PIX_NV12 && plane != 0u ? 2u : plane != 0u ? 1u : fmt_bpp0[fmt];
}

int fxd_pixfmt_is_420(fxd_pixfmt fmt)
{
    return fmt == FXD_PIX_NV12 || fmt == FXD_PIX_I420;
}

int fxd_pixfmt_is_422(fxd_pixfmt fmt)
{
    return fmt == FXD_PIX_YUYV || fmt == FXD_PIX_UYVY;
}

const char *fxd_pixfmt_name(fxd_pixfmt fmt)
{
    /* by format, each NUL-terminated: one block, no pointer table */
    static const char names[] = "?\0gray8\0rgb24\0rgba\0nv12\0i420\0yuyv\0uyvy";
    const char *p = names;
    unsigned i;
    if ((unsigned)fmt >= 8u)
        return names;
    for (i = 0; i < (unsigned)fmt; i++)
        while (*p++ != '\0')
            ;
    return p;
}

fxd_fill fxd_fill_default(fxd_pixfmt fmt)
{
    fxd_fill f = {{0, 0, 0, 0}};
    if (fmt == FXD_PIX_RGBA)
        f.v[3] = 255;
    if (fxd_pixfmt_is_420(fmt) || fxd_pixfmt_is_422(fmt)) {
        f.v[0] = 16;
        f.v[1] = 128;
        f.v[2] = 128;
    }
    return f;
}

void fxd_plane_dims(fxd_pixfmt fmt, unsigned plane, uint32_t w, uint32_t h,
                    uint32_t *pw, uint32_t *ph)
{
    if (plane > 0 && fxd_pixfmt_is_420(fmt)) {
        w = w / 2u + (w & 1u);
        h = h / 2u + (h & 1u);
    }
    if (fxd_pixfmt_is_422(fmt))
        w = w / 2u + (w & 1u); /* macropixels */
    *pw = w;
    *ph = h;
}

size_t fxd_image_packed_size(fxd_pixfmt fmt, uint32_t w, uint32_t h)
{
    unsigned i, n = fxd_pixfmt_planes(fmt);
    size_t total = 0;
    for (i = 0; i < n; i++) {
        uint32_t pw, ph;
        size_t row, plane;
        fxd_plane_dims(fmt, i, w, h, &pw, &ph);
        row = (size_t)pw * fxd_pixfmt_plane_bpp(fmt, i);
        if (ph != 0 && row > (size_t)-1 / ph)
            return 0;
        plane = row * ph;
        if (plane > (size_t)-1 - total)
            return 0;
        total += plane;
    }
    return total;
}

int fxd_image_wrap_packed(fxd_image *img, fxd_pixfmt fmt, uint32_t w, uint32_t h, uint8_t *buf)
{
    unsigned i, n = fxd_pixfmt_planes(fmt);
    uint8_t *p = buf;
    if (img == NULL || buf == NULL)
        return FXD_E_ARG;
    if (n == 0)
        return FXD_E_FORMAT;
    if (fxd_image_packed_size(fmt, w, h) == 0 && w != 0 && h != 0)
        return FXD_E_OVERFLOW;
    img->fmt = fmt;
    img->width = w;
    img->height = h;
    for (i = 0; i < FXD_MAX_PLANES; i++) {
        img->data[i] = NULL;
        img->stride[i] = 0;
    }
    for (i = 0; i < n; i++) {
        uint32_t pw, ph;
        fxd_plane_dims(fmt, i, w, h, &pw, &ph);
        img->data[i] = p;
        img->stride[i] = (size_t)pw * fxd_pixfmt_plane_bpp(fmt, i);
        p += img->stride[i] * ph;
    }
    return FXD_OK;
}

fxd_const_image fxd_image_const(const fxd_image *img)
{
    fxd_const_image c;
    unsigned i;
    c.fmt = img->fmt;
    c.width = img->width;
    c.height = img->height;
    for (i = 0; i < FXD_MAX_PLANES; i++) {
        c.data[i] = img->data[i];
        c.stride[i] = img->stride[i];
    }
    return c;
}
