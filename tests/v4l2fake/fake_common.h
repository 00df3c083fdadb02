/*
 * tests/v4l2fake/fake_common.h - what the fake V4L2 devices of test_cam
 * (fake_capture.c, fake_output.c) share: the device file's text header,
 * format names, and the answers and buffer layout both give alike.
 * fake_common.c is compiled into each plugin (the Makefile's V4L2_FAKE).
 */
#ifndef FXD_FAKE_COMMON_H
#define FXD_FAKE_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include <linux/videodev2.h>

#define FAKE_HDR_MAX 4096          /* the text header: the file's first 4 KiB */
#define FAKE_BASE ((off_t)1 << 16) /* the file offset of buffer 0, after the header */
#define FAKE_MAX_BUFS 32

/** errno = e; -1 (an ioctl's failure). */
int fake_fail(int e);

/** The fourcc of a format name of n bytes (NV12, GREY, YUYV, UYVY, YU12), or 0. */
uint32_t fake_fourcc(const char *s, size_t n);

/** The header of the device file `fd`: its first FAKE_HDR_MAX bytes into
 *  hdr (FAKE_HDR_MAX + 1 bytes), NUL-terminated. The text after the magic
 *  line ("FXDFAKE\n"), or NULL when the file does not start with it. */
char *fake_header(int fd, const char *magic, char *hdr);

/** fn(ctx, tok) for every token of the header text: words separated by
 *  blanks, on lines separated by newlines. `text` is cut up. */
void fake_tokens(char *text, void (*fn)(void *ctx, char *tok), void *ctx);

/** The header tokens both devices have: "formats=NV12,YUYV,..." appends
 *  the known names to fmts (*n of them so far, at most max; unknown names
 *  skipped), "size=WxH" sets *w and *h. 1 when tok was one of them. */
int fake_format_token(const char *tok, uint32_t *fmts, unsigned *n, unsigned max, uint32_t *w,
                      uint32_t *h);

/** A header key with a number, "KEY=N": the key with its '=', and the
 *  offset of the long it sets in the device's struct. */
typedef struct fake_num_key {
    const char *key;
    size_t offset;
} fake_num_key;

/** When tok is "KEY=N" for one of keys (a NULL key ends them), the long
 *  at obj + offset becomes N (atol): 1; else 0. */
int fake_num_token(const char *tok, const fake_num_key *keys, void *obj);

/** 1 when fc is one of fmts[n]. */
int fake_has_fmt(const uint32_t *fmts, unsigned n, uint32_t fc);

/** VIDIOC_QUERYCAP: driver and card names, bus "platform:DRIVER". */
void fake_querycap(struct v4l2_capability *c, const char *driver, const char *card,
                   uint32_t device_caps);

/** VIDIOC_ENUM_FMT of buffer type `type` over fmts[n]: 0, or -1 (EINVAL). */
int fake_enum_fmt(struct v4l2_fmtdesc *d, uint32_t type, const uint32_t *fmts, unsigned n);

/** A progressive SMPTE 170M format of the given layout. */
void fake_pix(struct v4l2_pix_format *p, uint32_t fc, uint32_t w, uint32_t h, size_t bpl,
              size_t sizeimage);

/** VIDIOC_REQBUFS' buffers in the file: r->count clamped to 2..FAKE_MAX_BUFS,
 *  *bufsize sizeimage rounded up to 4 KiB, the file made long enough for
 *  them. 0, or -1 (ENOMEM). */
int fake_alloc_bufs(int fd, struct v4l2_requestbuffers *r, size_t sizeimage, size_t *bufsize);

/** The file offset of buffer i. */
off_t fake_buf_offset(uint32_t i, size_t bufsize);

#endif /* FXD_FAKE_COMMON_H */
