/*
 * fxdewarp/image.h - plain image descriptors shared by every layer.
 *
 * An image is up to three planes, each a pointer and a stride in bytes.
 * The library never owns pixel memory. Plane layout per format:
 *
 *   GRAY8  plane 0: W x H, 1 byte per pixel
 *   RGB24  plane 0: W x H, 3 bytes per pixel, R G B
 *   RGBA   plane 0: W x H, 4 bytes per pixel, R G B A
 *   NV12   plane 0: Y, W x H; plane 1: interleaved U V, ceil(W/2) x ceil(H/2) pairs
 *   I420   plane 0: Y, W x H; plane 1: U and plane 2: V, each ceil(W/2) x ceil(H/2)
 *   YUYV   plane 0: packed 4:2:2, ceil(W/2) macropixels of 4 bytes Y0 U Y1 V a row
 *   UYVY   plane 0: packed 4:2:2, ceil(W/2) macropixels of 4 bytes U Y0 V Y1 a row
 *
 * Packed 4:2:2: pixel x has its Y at byte 2x (YUYV) or 2x + 1 (UYVY);
 * chroma column c = x / 2 (co-sited with luma column 2c) its U, V at bytes
 * 4c + 1, 4c + 3 (YUYV) or 4c, 4c + 2 (UYVY). A row holds 4 * ceil(W/2)
 * bytes: with an odd W the last macropixel's second Y is padding, which
 * the core leaves as it was (never computed nor used).
 */
#ifndef FXDEWARP_IMAGE_H
#define FXDEWARP_IMAGE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum fxd_pixfmt {
    FXD_PIX_NONE = 0,
    FXD_PIX_GRAY8 = 1,
    FXD_PIX_RGB24 = 2,
    FXD_PIX_RGBA = 3,
    FXD_PIX_NV12 = 4,
    FXD_PIX_I420 = 5,
    FXD_PIX_YUYV = 6,   /* packed 4:2:2, Y0 U Y1 V (V4L2 YUYV, YUY2) */
    FXD_PIX_UYVY = 7    /* packed 4:2:2, U Y0 V Y1 (V4L2 UYVY) */
} fxd_pixfmt;

#define FXD_MAX_PLANES 3

/** A writable image. data[i] and stride[i] for i >= fxd_pixfmt_planes(fmt) are ignored. */
typedef struct fxd_image {
    fxd_pixfmt fmt;
    uint32_t width, height;          /* luma / full-resolution size in pixels */
    uint8_t *data[FXD_MAX_PLANES];
    size_t stride[FXD_MAX_PLANES];   /* bytes from one row to the next */
} fxd_image;

/** A read-only image (a source frame). */
typedef struct fxd_const_image {
    fxd_pixfmt fmt;
    uint32_t width, height;
    const uint8_t *data[FXD_MAX_PLANES];
    size_t stride[FXD_MAX_PLANES];
} fxd_const_image;

/** Fill values for output pixels whose source is invalid.
 *  GRAY8: v[0]. RGB24: v[0..2] = R, G, B. RGBA: v[0..3]. NV12 and I420:
 *  v[0] = Y, v[1] = U (Cb), v[2] = V (Cr); YUYV and UYVY likewise. */
typedef struct fxd_fill {
    uint8_t v[4];
} fxd_fill;

/** Number of planes of a format (0 for an unknown one). */
unsigned fxd_pixfmt_planes(fxd_pixfmt fmt);

/** Bytes per sample group of plane `plane` (1, 2 for NV12's UV, 3, 4; YUYV
 *  and UYVY: 4, one macropixel of two pixels); 0 if none. */
unsigned fxd_pixfmt_plane_bpp(fxd_pixfmt fmt, unsigned plane);

/** 1 when the format carries subsampled 4:2:0 chroma planes. */
int fxd_pixfmt_is_420(fxd_pixfmt fmt);

/** 1 for the packed 4:2:2 formats (YUYV, UYVY): they need a map with a
 *  4:2:2 chroma plane (siting FXD_SITING_422). */
int fxd_pixfmt_is_422(fxd_pixfmt fmt);

/** Short name ("gray8", "rgb24", "rgba", "nv12", "i420", "yuyv", "uyvy"), or "?" */
const char *fxd_pixfmt_name(fxd_pixfmt fmt);

/** Default fill: black. GRAY8 0; RGB24 0,0,0; RGBA 0,0,0,255; NV12, I420,
 *  YUYV and UYVY video range Y=16, U=V=128. */
fxd_fill fxd_fill_default(fxd_pixfmt fmt);

/** Width and height of plane `plane` for an image of w x h (chroma: ceil(w/2) x
 *  ceil(h/2)); YUYV and UYVY: ceil(w/2) macropixels x h. */
void fxd_plane_dims(fxd_pixfmt fmt, unsigned plane, uint32_t w, uint32_t h,
                    uint32_t *pw, uint32_t *ph);

/** Bytes needed for a tightly packed image (strides = row bytes, planes
 *  consecutive); 0 on overflow or unknown format. */
size_t fxd_image_packed_size(fxd_pixfmt fmt, uint32_t w, uint32_t h);

/** Describe a tightly packed image at `buf` (as Y4M and raw files store it).
 *  FXD_E_ARG on NULL, FXD_E_FORMAT on an unknown format, FXD_E_OVERFLOW. */
int fxd_image_wrap_packed(fxd_image *img, fxd_pixfmt fmt, uint32_t w, uint32_t h, uint8_t *buf);

/** A read-only view of a writable image. */
fxd_const_image fxd_image_const(const fxd_image *img);

#ifdef __cplusplus
}
#endif

#endif /* FXDEWARP_IMAGE_H */
