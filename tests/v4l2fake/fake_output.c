/*
 * tests/v4l2fake/fake_output.c - a libv4l2 plugin that emulates a V4L2
 * video output device (a v4l2loopback node, say) over a regular file, for
 * tests/test_cam.c. It records every frame queued to it.
 *
 * Loaded like fake_capture.c (the tests bind-mount a directory with both
 * plugins over libv4l2's plugin directory in a private mount namespace);
 * each plugin claims only files that start with its own magic.
 *
 * A "device" is a regular file starting with a text header (first 4 KiB):
 *
 *   FXDOUT
 *   formats=NV12,YU12,...   output formats, in ENUM_FMT order (first: the default;
 *                           NV12 YU12 GREY YUYV UYVY; default all five)
 *   size=WxH                the one size it takes (default: any)
 *   pad=N                   bytesperline = width + N (N even; default 0)
 *   record=PATH             every queued frame is appended to PATH
 *   caps=output|loopback    output (default): VIDEO_OUTPUT | STREAMING;
 *                           loopback: VIDEO_OUTPUT | VIDEO_CAPTURE | STREAMING,
 *                           as v4l2loopback announces with exclusive_caps=0
 *   fail_at=K errno=E       the K-th QBUF (0-based) and all later ones fail with E
 *
 * libv4l2 (1.22) keeps the plugin that claimed a descriptor for any device
 * and passes every OUTPUT-type request to it unchanged; with the loopback
 * capabilities it also asks for the capture format at open (G_FMT), which
 * is answered with the output's.
 *
 * Buffers are backed by the file as the capture fake's are: REQBUFS
 * ftruncates it, QUERYBUF gives offset FAKE_BASE + i * bufsize, the application
 * mmaps and fills them. QBUF reads the buffer back from the file and
 * appends one record to PATH:
 *
 *   "FXDREC seq=S ts=SEC.USEC flags=F bytes=N\n" then N bytes
 *
 * S, SEC.USEC and F as the application queued them (sequence, timestamp,
 * flags), the N bytes the frame's planes without the row padding (packed
 * NV12, YU12, GREY, YUYV or UYVY). A queued buffer is "displayed" at once: the next
 * DQBUF returns it (oldest first), with the device's own output counter
 * as its sequence.
 */
#include <errno.h>
#include <fcntl.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <unistd.h>

#include <libv4l-plugin.h>
#include <linux/videodev2.h>

#include "fake_common.h"

#define MAX_FMTS 5
#define MAX_BUFS FAKE_MAX_BUFS

typedef struct fakeout {
    uint32_t fmts[MAX_FMTS];
    unsigned nfmts;
    uint32_t size_w, size_h;  /* 0: any */
    uint32_t pad;
    int loopback;
    long fail_at, fail_errno;
    char record[1024];
    /* state */
    uint32_t fourcc, w, h;
    size_t bpl, sizeimage, bufsize;
    struct v4l2_fract tpf;
    unsigned nbufs;
    int state[MAX_BUFS];      /* 0 with the application, 1 queued/done */
    int done[MAX_BUFS];       /* FIFO of displayed buffers */
    unsigned ndone;
    int streaming;
    long queued_total;
    uint32_t out_seq;
    uint8_t *work, *packed;
} fakeout;

/* Layout of fourcc at w x h with bytesperline w + pad. */
static void geometry(const fakeout *f, uint32_t fc, uint32_t w, uint32_t h, size_t *bpl,
                     size_t *size)
{
    int packed = fc == V4L2_PIX_FMT_YUYV || fc == V4L2_PIX_FMT_UYVY;
    size_t b = (packed ? 4u * (((size_t)w + 1u) / 2u) : (size_t)w) + f->pad, ch = (h + 1u) / 2u;
    *bpl = b;
    switch (fc) {
    case V4L2_PIX_FMT_GREY:
    case V4L2_PIX_FMT_YUYV:
    case V4L2_PIX_FMT_UYVY: *size = b * h; break;
    case V4L2_PIX_FMT_NV12: *size = b * h + b * ch; break;
    default: *size = b * h + 2u * ((b + 1u) / 2u) * ch; break; /* YU12 */
    }
}

static void header_token(void *ctx, char *tok)
{
    static const fake_num_key num_keys[] = {
        { "fail_at=", offsetof(fakeout, fail_at) }, { "errno=", offsetof(fakeout, fail_errno) },
        { NULL, 0 }
    };
    fakeout *f = ctx;
    if (fake_format_token(tok, f->fmts, &f->nfmts, MAX_FMTS, &f->size_w, &f->size_h))
        return;
    if (strncmp(tok, "pad=", 4) == 0)
        f->pad = (uint32_t)atol(tok + 4) & ~1u;
    else if (strncmp(tok, "record=", 7) == 0)
        snprintf(f->record, sizeof f->record, "%s", tok + 7);
    else if (strcmp(tok, "caps=loopback") == 0)
        f->loopback = 1;
    else
        fake_num_token(tok, num_keys, f);
}

static void *fo_init(int fd)
{
    char hdr[FAKE_HDR_MAX + 1], *text;
    fakeout *f;

    if ((text = fake_header(fd, "FXDOUT\n", hdr)) == NULL)
        return NULL;
    f = calloc(1, sizeof *f);
    if (f == NULL)
        return NULL;
    f->fail_at = -1;
    f->fail_errno = EIO;
    fake_tokens(text, header_token, f);
    if (f->nfmts == 0) {
        f->fmts[0] = V4L2_PIX_FMT_NV12;
        f->fmts[1] = V4L2_PIX_FMT_YUV420;
        f->fmts[2] = V4L2_PIX_FMT_GREY;
        f->fmts[3] = V4L2_PIX_FMT_YUYV;
        f->fmts[4] = V4L2_PIX_FMT_UYVY;
        f->nfmts = 5;
    }
    f->fourcc = f->fmts[0];
    f->w = f->size_w ? f->size_w : 640;
    f->h = f->size_h ? f->size_h : 480;
    geometry(f, f->fourcc, f->w, f->h, &f->bpl, &f->sizeimage);
    f->tpf.numerator = 1;
    f->tpf.denominator = 30;
    return f;
}

static void fo_close(void *priv)
{
    fakeout *f = priv;
    if (f == NULL)
        return;
    free(f->work);
    free(f->packed);
    free(f);
}

static int has_fmt(const fakeout *f, uint32_t fc)
{
    return fake_has_fmt(f->fmts, f->nfmts, fc);
}

static void fill_pix(const fakeout *f, struct v4l2_pix_format *p, uint32_t fc, uint32_t w,
                     uint32_t h)
{
    size_t bpl, size;
    geometry(f, fc, w, h, &bpl, &size);
    fake_pix(p, fc, w, h, bpl, size);
}

/* The planes of buffer data `d` without row padding into f->packed; bytes. */
static size_t pack(fakeout *f, const uint8_t *d)
{
    size_t W = f->w, H = f->h, cw = (W + 1) / 2, ch = (H + 1) / 2, y, o = 0;
    size_t b = f->bpl, cb = (b + 1) / 2;
    if (f->fourcc == V4L2_PIX_FMT_YUYV || f->fourcc == V4L2_PIX_FMT_UYVY) {
        for (y = 0; y < H; y++, o += 4 * cw)
            memcpy(f->packed + o, d + y * b, 4 * cw);
        return o;
    }
    for (y = 0; y < H; y++, o += W)
        memcpy(f->packed + o, d + y * b, W);
    if (f->fourcc == V4L2_PIX_FMT_GREY)
        return o;
    if (f->fourcc == V4L2_PIX_FMT_NV12) {
        for (y = 0; y < ch; y++, o += 2 * cw)
            memcpy(f->packed + o, d + H * b + y * b, 2 * cw);
        return o;
    }
    for (y = 0; y < ch; y++, o += cw)
        memcpy(f->packed + o, d + H * b + y * cb, cw);
    for (y = 0; y < ch; y++, o += cw)
        memcpy(f->packed + o, d + H * b + ch * cb + y * cb, cw);
    return o;
}

static int record(fakeout *f, int fd, const struct v4l2_buffer *b)
{
    FILE *fp;
    size_t n;
    int ok;
    if (pread(fd, f->work, f->sizeimage, fake_buf_offset(b->index, f->bufsize)) !=
        (ssize_t)f->sizeimage)
        return -1;
    if (f->record[0] == '\0')
        return 0;
    n = pack(f, f->work);
    fp = fopen(f->record, "ab");
    if (fp == NULL)
        return -1;
    fprintf(fp, "FXDREC seq=%lu ts=%lld.%06ld flags=%lu bytes=%lu\n", (unsigned long)b->sequence,
            (long long)b->timestamp.tv_sec, (long)b->timestamp.tv_usec, (unsigned long)b->flags,
            (unsigned long)n);
    ok = fwrite(f->packed, 1, n, fp) == n;
    ok = fclose(fp) == 0 && ok;
    return ok ? 0 : -1;
}

static int fo_ioctl(void *priv, int fd, unsigned long req, void *arg)
{
    fakeout *f = priv;
    switch (req) {
    case VIDIOC_QUERYCAP:
        fake_querycap(arg, "fxdfakeout", "fxdewarp fake output",
                      V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING |
                          (f->loopback ? V4L2_CAP_VIDEO_CAPTURE : 0u));
        return 0;
    case VIDIOC_ENUM_FMT:
        return fake_enum_fmt(arg, V4L2_BUF_TYPE_VIDEO_OUTPUT, f->fmts, f->nfmts);
    case VIDIOC_G_FMT: {
        /* The capture side (libv4l2 asks at open) sees what is written. */
        struct v4l2_format *fmt = arg;
        if (fmt->type != V4L2_BUF_TYPE_VIDEO_OUTPUT && fmt->type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
            return fake_fail(EINVAL);
        fill_pix(f, &fmt->fmt.pix, f->fourcc, f->w, f->h);
        return 0;
    }
    case VIDIOC_TRY_FMT:
    case VIDIOC_S_FMT: {
        struct v4l2_format *fmt = arg;
        uint32_t fc, w, h;
        if (fmt->type != V4L2_BUF_TYPE_VIDEO_OUTPUT)
            return fake_fail(EINVAL);
        fc = has_fmt(f, fmt->fmt.pix.pixelformat) ? fmt->fmt.pix.pixelformat : f->fmts[0];
        w = f->size_w ? f->size_w : fmt->fmt.pix.width;
        h = f->size_h ? f->size_h : fmt->fmt.pix.height;
        if (w == 0 || h == 0 || w > 8192 || h > 8192)
            return fake_fail(EINVAL);
        if (req == VIDIOC_S_FMT) {
            if (f->nbufs > 0)
                return fake_fail(EBUSY);
            f->fourcc = fc;
            f->w = w;
            f->h = h;
            geometry(f, fc, w, h, &f->bpl, &f->sizeimage);
        }
        fill_pix(f, &fmt->fmt.pix, fc, w, h);
        return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
        struct v4l2_streamparm *p = arg;
        if (p->type != V4L2_BUF_TYPE_VIDEO_OUTPUT)
            return fake_fail(EINVAL);
        if (req == VIDIOC_S_PARM && p->parm.output.timeperframe.numerator != 0 &&
            p->parm.output.timeperframe.denominator != 0)
            f->tpf = p->parm.output.timeperframe;
        memset(&p->parm, 0, sizeof p->parm);
        p->parm.output.capability = V4L2_CAP_TIMEPERFRAME;
        p->parm.output.timeperframe = f->tpf;
        return 0;
    }
    case VIDIOC_REQBUFS: {
        struct v4l2_requestbuffers *r = arg;
        if (r->type != V4L2_BUF_TYPE_VIDEO_OUTPUT || r->memory != V4L2_MEMORY_MMAP)
            return fake_fail(EINVAL);
        if (f->streaming)
            return fake_fail(EBUSY);
        memset(f->state, 0, sizeof f->state);
        f->ndone = 0;
        if (r->count == 0) {
            f->nbufs = 0;
            return 0;
        }
        if (fake_alloc_bufs(fd, r, f->sizeimage, &f->bufsize) != 0)
            return -1;
        free(f->work);
        free(f->packed);
        f->work = malloc(f->sizeimage);
        f->packed = malloc(f->sizeimage);
        if (f->work == NULL || f->packed == NULL)
            return fake_fail(ENOMEM);
        f->nbufs = r->count;
        return 0;
    }
    case VIDIOC_QUERYBUF: {
        struct v4l2_buffer *b = arg;
        uint32_t i = b->index;
        if (b->type != V4L2_BUF_TYPE_VIDEO_OUTPUT || i >= f->nbufs)
            return fake_fail(EINVAL);
        b->memory = V4L2_MEMORY_MMAP;
        b->length = (uint32_t)f->bufsize;
        b->m.offset = (uint32_t)fake_buf_offset(i, f->bufsize);
        b->flags = f->state[i] ? V4L2_BUF_FLAG_QUEUED : 0u;
        b->bytesused = 0;
        return 0;
    }
    case VIDIOC_QBUF: {
        struct v4l2_buffer *b = arg;
        uint32_t i = b->index;
        if (b->type != V4L2_BUF_TYPE_VIDEO_OUTPUT || b->memory != V4L2_MEMORY_MMAP ||
            i >= f->nbufs || f->state[i])
            return fake_fail(EINVAL);
        if (f->fail_at >= 0 && f->queued_total >= f->fail_at)
            return fake_fail((int)f->fail_errno);
        if (b->bytesused != 0 && b->bytesused < f->sizeimage)
            return fake_fail(EINVAL);
        if (record(f, fd, b) != 0)
            return fake_fail(EIO);
        f->queued_total++;
        f->state[i] = 1;
        f->done[f->ndone++] = (int)i;
        b->flags |= V4L2_BUF_FLAG_QUEUED;
        return 0;
    }
    case VIDIOC_DQBUF: {
        struct v4l2_buffer *b = arg;
        unsigned k;
        int idx;
        if (b->type != V4L2_BUF_TYPE_VIDEO_OUTPUT)
            return fake_fail(EINVAL);
        if (f->ndone == 0)
            return fake_fail(EAGAIN);
        idx = f->done[0];
        for (k = 1; k < f->ndone; k++)
            f->done[k - 1] = f->done[k];
        f->ndone--;
        f->state[idx] = 0;
        memset(b, 0, sizeof *b);
        b->index = (uint32_t)idx;
        b->type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        b->memory = V4L2_MEMORY_MMAP;
        b->length = (uint32_t)f->bufsize;
        b->m.offset = (uint32_t)fake_buf_offset((uint32_t)idx, f->bufsize);
        b->flags = V4L2_BUF_FLAG_DONE;
        b->sequence = f->out_seq++;
        return 0;
    }
    case VIDIOC_STREAMON:
    case VIDIOC_STREAMOFF: {
        const int *type = arg;
        if (*type != V4L2_BUF_TYPE_VIDEO_OUTPUT)
            return fake_fail(EINVAL);
        if (req == VIDIOC_STREAMON) {
            if (f->nbufs == 0)
                return fake_fail(EINVAL);
            f->streaming = 1;
        } else {
            f->streaming = 0;
            f->ndone = 0;
            memset(f->state, 0, sizeof f->state);
        }
        return 0;
    }
    default:
        return fake_fail(ENOTTY);
    }
}

__attribute__((visibility("default"))) const struct libv4l_dev_ops libv4l2_plugin = {
    .init = fo_init,
    .close = fo_close,
    .ioctl = fo_ioctl,
    .read = NULL,
    .write = NULL,
};
