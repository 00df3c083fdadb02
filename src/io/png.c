/*
 * png.c - PNG decode and encode through libpng, from and to memory.
 *
 * libpng reports errors by longjmp. Each setjmp sits in a small function
 * whose own locals never change after it; everything that does (buffers,
 * status) lives in a struct owned by the caller, which frees it whatever
 * happened. Built without libpng (FXD_HAVE_PNG unset or 0) every function
 * but fxd_png_available() returns FXD_E_UNSUPPORTED.
 */
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/io.h"
#include "fxdewarp/status.h"

#if defined(FXD_HAVE_PNG) && FXD_HAVE_PNG

#include <png.h>

#define PNG_DIM_MAX 65535u  /* same limit as PNM */

int fxd_png_available(void)
{
    return 1;
}

static void png_err_silent(png_structp png, png_const_charp msg)
{
    (void)msg;
    png_longjmp(png, 1);
}

static void png_warn_silent(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

/* ---- Decode ------------------------------------------------------------- */

typedef struct png_dec {
    const uint8_t *buf;
    size_t len, pos;
    int status;             /* set before png_error() when not a parse error */
    fxd_host_image *img;
    png_bytep *rows;
} png_dec;

static void png_dec_read(png_structp png, png_bytep out, png_size_t n)
{
    png_dec *d = (png_dec *)png_get_io_ptr(png);
    if (n > d->len - d->pos) {
        d->status = FXD_E_TRUNCATED;
        png_error(png, "truncated");
    }
    memcpy(out, d->buf + d->pos, n);
    d->pos += n;
}

static int png_decode_run(png_structp png, png_infop info, png_dec *d)
{
    png_uint_32 w, h, y;
    int depth, ctype, channels;
    fxd_pixfmt fmt;

    if (setjmp(png_jmpbuf(png)))
        return d->status != FXD_OK ? d->status : FXD_E_PARSE;

    png_set_read_fn(png, d, png_dec_read);
    png_set_user_limits(png, PNG_DIM_MAX, PNG_DIM_MAX);
    /* Any checksum error, in critical or ancillary chunks, fails the decode. */
    png_set_crc_action(png, PNG_CRC_ERROR_QUIT, PNG_CRC_ERROR_QUIT);
    png_read_info(png, info);
    png_get_IHDR(png, info, &w, &h, &depth, &ctype, NULL, NULL, NULL);
    /* Refuse, before allocating the image, a file too short to hold it:
     * deflate expands at most 1032:1 (a 258-byte match per 2 bits, after
     * one literal), so the w x h samples at depth bits, channels each,
     * need more than raw / 1032 - 1 bytes of the file. A 100-byte file
     * declaring 64544 x 17944 pixels would otherwise allocate 4.6 GB. */
    if (((uint64_t)w * h * (unsigned)depth * png_get_channels(png, info) + 7u) / 8u / 1032u >
        (uint64_t)d->len)
        return FXD_E_TRUNCATED;

    if (ctype == PNG_COLOR_TYPE_PALETTE)
        png_set_palette_to_rgb(png);
    if (ctype == PNG_COLOR_TYPE_GRAY && depth < 8)
        png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS))
        png_set_tRNS_to_alpha(png);
    if (depth == 16)
        png_set_strip_16(png);
    if (ctype == PNG_COLOR_TYPE_GRAY_ALPHA
        || (ctype == PNG_COLOR_TYPE_GRAY && png_get_valid(png, info, PNG_INFO_tRNS)))
        png_set_gray_to_rgb(png);
    (void)png_set_interlace_handling(png);
    png_read_update_info(png, info);

    channels = png_get_channels(png, info);
    switch (channels) {
    case 1: fmt = FXD_PIX_GRAY8; break;
    case 3: fmt = FXD_PIX_RGB24; break;
    case 4: fmt = FXD_PIX_RGBA; break;
    default: return FXD_E_UNSUPPORTED;
    }
    if (png_get_bit_depth(png, info) != 8)
        return FXD_E_UNSUPPORTED;
    d->status = fxd_host_image_alloc(d->img, fmt, w, h);
    if (d->status != FXD_OK)
        return d->status;
    if (png_get_rowbytes(png, info) != d->img->stride)
        return FXD_E_PARSE;
    /* h <= PNG_DIM_MAX (user limits), so this product cannot overflow. */
    d->rows = (png_bytep *)malloc((size_t)h * sizeof(png_bytep));
    if (d->rows == NULL)
        return FXD_E_NOMEM;
    for (y = 0; y < h; y++)
        d->rows[y] = d->img->data + (size_t)y * d->img->stride;
    png_read_image(png, d->rows);
    png_read_end(png, NULL);   /* checks the chunks after the image data too */
    return FXD_OK;
}

int fxd_png_decode(const uint8_t *buf, size_t len, fxd_host_image *img)
{
    png_structp png;
    png_infop info;
    png_dec d;
    int rc;

    if (img == NULL)
        return FXD_E_ARG;
    memset(img, 0, sizeof(*img));
    if (buf == NULL)
        return FXD_E_ARG;
    if (len < 8 || png_sig_cmp(buf, 0, 8) != 0)
        return len < 8 && len > 0 && png_sig_cmp(buf, 0, len) == 0
            ? FXD_E_TRUNCATED : FXD_E_PARSE;

    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, png_err_silent, png_warn_silent);
    if (png == NULL)
        return FXD_E_NOMEM;
    info = png_create_info_struct(png);
    if (info == NULL) {
        png_destroy_read_struct(&png, NULL, NULL);
        return FXD_E_NOMEM;
    }
    d.buf = buf;
    d.len = len;
    d.pos = 0;
    d.status = FXD_OK;
    d.img = img;
    d.rows = NULL;
    rc = png_decode_run(png, info, &d);
    png_destroy_read_struct(&png, &info, NULL);
    free(d.rows);
    if (rc != FXD_OK)
        fxd_host_image_free(img);
    return rc;
}

/* ---- Encode ------------------------------------------------------------- */

typedef struct png_enc {
    uint8_t *buf;
    size_t len, cap;
    int status;
} png_enc;

static void png_enc_write(png_structp png, png_bytep data, png_size_t n)
{
    png_enc *e = (png_enc *)png_get_io_ptr(png);
    if (n > e->cap - e->len) {
        size_t ncap = e->cap != 0 ? e->cap : 4096;
        uint8_t *nbuf;
        while (n > ncap - e->len) {
            if (ncap > (size_t)-1 / 2) {
                e->status = FXD_E_OVERFLOW;
                png_error(png, "overflow");
            }
            ncap *= 2;
        }
        nbuf = (uint8_t *)realloc(e->buf, ncap);
        if (nbuf == NULL) {
            e->status = FXD_E_NOMEM;
            png_error(png, "nomem");
        }
        e->buf = nbuf;
        e->cap = ncap;
    }
    memcpy(e->buf + e->len, data, n);
    e->len += n;
}

static void png_enc_flush(png_structp png)
{
    (void)png;
}

static int png_encode_run(png_structp png, png_infop info, const fxd_image *img,
                          int ctype, png_enc *e)
{
    uint32_t y;

    if (setjmp(png_jmpbuf(png)))
        return e->status != FXD_OK ? e->status : FXD_E_ARG;

    png_set_write_fn(png, e, png_enc_write, png_enc_flush);
    png_set_IHDR(png, info, img->width, img->height, 8, ctype, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (y = 0; y < img->height; y++)
        png_write_row(png, img->data[0] + (size_t)y * img->stride[0]);
    png_write_end(png, NULL);
    return FXD_OK;
}

int fxd_png_encode(const fxd_image *img, uint8_t **out, size_t *out_len)
{
    png_structp png;
    png_infop info;
    png_enc e;
    int ctype, rc;
    size_t ch;

    if (out == NULL || out_len == NULL)
        return FXD_E_ARG;
    *out = NULL;
    *out_len = 0;
    if (img == NULL)
        return FXD_E_ARG;
    switch (img->fmt) {
    case FXD_PIX_GRAY8: ctype = PNG_COLOR_TYPE_GRAY; ch = 1; break;
    case FXD_PIX_RGB24: ctype = PNG_COLOR_TYPE_RGB; ch = 3; break;
    case FXD_PIX_RGBA: ctype = PNG_COLOR_TYPE_RGB_ALPHA; ch = 4; break;
    default: return FXD_E_FORMAT;
    }
    if (img->data[0] == NULL)
        return FXD_E_ARG;
    if (img->width == 0 || img->height == 0
        || img->width > PNG_DIM_MAX || img->height > PNG_DIM_MAX)
        return FXD_E_SIZE;
    if (img->stride[0] < (size_t)img->width * ch)
        return FXD_E_STRIDE;

    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, png_err_silent, png_warn_silent);
    if (png == NULL)
        return FXD_E_NOMEM;
    info = png_create_info_struct(png);
    if (info == NULL) {
        png_destroy_write_struct(&png, NULL);
        return FXD_E_NOMEM;
    }
    e.buf = NULL;
    e.len = 0;
    e.cap = 0;
    e.status = FXD_OK;
    rc = png_encode_run(png, info, img, ctype, &e);
    png_destroy_write_struct(&png, &info);
    if (rc != FXD_OK) {
        free(e.buf);
        return rc;
    }
    *out = e.buf;
    *out_len = e.len;
    return FXD_OK;
}

#else /* no libpng */

int fxd_png_available(void)
{
    return 0;
}

int fxd_png_decode(const uint8_t *buf, size_t len, fxd_host_image *img)
{
    (void)buf;
    (void)len;
    if (img != NULL)
        memset(img, 0, sizeof(*img));
    return FXD_E_UNSUPPORTED;
}

int fxd_png_encode(const fxd_image *img, uint8_t **out, size_t *out_len)
{
    (void)img;
    if (out != NULL)
        *out = NULL;
    if (out_len != NULL)
        *out_len = 0;
    return FXD_E_UNSUPPORTED;
}

#endif
