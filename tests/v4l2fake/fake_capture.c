/*
 * tests/v4l2fake/fake_capture.c - a libv4l2 plugin that emulates a V4L2
 * capture device over a regular file, for tests/test_cam.c.
 *
 * libv4l2 loads every *.so of its compiled-in plugin directory and offers
 * each descriptor v4l2_open opens to the plugins' init(fd); the first that
 * returns non-NULL owns it, and libv4l2 then sends it every ioctl. The
 * tests bind-mount a directory holding this plugin (and a copy of the
 * system's libv4l-mplane.so) over that directory in a private mount
 * namespace (unshare -m), so nothing outside the test sees it.
 *
 * A "device" is a regular file starting with a text header (first 4 KiB):
 *
 *   FXDFAKE
 *   formats=NV12,YUYV      device formats, in ENUM_FMT order (NV12 GREY YUYV UYVY YU12)
 *   size=WxH               the one frame size the sensor has
 *   y4m=PATH               frames (8-bit C420* or Cmono Y4M of WxH), looped
 *   interval_us=N          frame period: DQBUF waits until the frame is due (as if
 *                          poll() had; 0: always due)
 *   gap_at=K gap=G         before the K-th delivered frame (0-based) the
 *                          sequence number jumps by G (G frames the "driver" lost)
 *   fail_at=K errno=E      the K-th DQBUF and all later ones fail with E (19 ENODEV)
 *   stall_at=K             from the K-th DQBUF on, EAGAIN forever
 *
 * libv4l2 maps the buffers with mmap on the descriptor itself, so the
 * plugin backs them with the file: REQBUFS ftruncates it, QUERYBUF gives
 * offset FAKE_BASE + i * bufsize, and DQBUF pwrites the frame at its buffer's
 * offset just before handing the buffer out. Frame k of the stream is
 * frame k mod N of the Y4M, converted to the negotiated format (YUYV and
 * UYVY repeat each 4:2:0 chroma row on both luma rows, so libv4l2's YUYV to
 * YU12 conversion, which averages row pairs, gives back the Y4M bytes).
 */
#include <errno.h>
#include <fcntl.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#include <libv4l-plugin.h>
#include <linux/videodev2.h>

#include "fake_common.h"

#define MAX_FMTS 4
#define MAX_BUFS FAKE_MAX_BUFS

typedef struct fake {
    uint32_t fmts[MAX_FMTS];
    unsigned nfmts;
    uint32_t w, h;
    long interval_us;
    long gap_at, gap, fail_at, fail_errno, stall_at;
    uint8_t *frames;      /* I420 (or mono) frames of the Y4M */
    size_t frame_bytes;
    unsigned nframes;
    int mono;
    /* state */
    uint32_t fourcc;
    size_t bpl, sizeimage, bufsize;
    unsigned nbufs;
    int queued[MAX_BUFS];   /* FIFO of buffer indexes */
    unsigned nq;
    int isq[MAX_BUFS];
    int streaming;
    long delivered, dq_calls;
    uint32_t seq_extra;
    int64_t next_ns;
    uint8_t *work;
} fake;

static int64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static void geometry(fake *f, uint32_t fourcc, size_t *bpl, size_t *size)
{
    size_t cw = (f->w + 1u) / 2u, ch = (f->h + 1u) / 2u;
    switch (fourcc) {
    case V4L2_PIX_FMT_YUYV:
    case V4L2_PIX_FMT_UYVY: *bpl = (size_t)f->w * 2u; *size = *bpl * f->h; break;
    case V4L2_PIX_FMT_GREY: *bpl = f->w; *size = (size_t)f->w * f->h; break;
    case V4L2_PIX_FMT_NV12: *bpl = f->w; *size = (size_t)f->w * f->h + 2u * cw * ch; break;
    default: *bpl = f->w; *size = (size_t)f->w * f->h + 2u * cw * ch; break;
    }
}

static int load_y4m(fake *f, const char *path)
{
    FILE *fp = fopen(path, "rb");
    char line[512];
    unsigned w = 0, h = 0;
    size_t cap = 0;
    char *p;
    if (fp == NULL || fgets(line, sizeof line, fp) == NULL || strncmp(line, "YUV4MPEG2", 9) != 0) {
        if (fp) fclose(fp);
        return -1;
    }
    for (p = strtok(line + 9, " \n"); p != NULL; p = strtok(NULL, " \n")) {
        if (p[0] == 'W') w = (unsigned)atoi(p + 1);
        else if (p[0] == 'H') h = (unsigned)atoi(p + 1);
        else if (p[0] == 'C') f->mono = strcmp(p, "Cmono") == 0;
    }
    if (w != f->w || h != f->h) {
        fprintf(stderr, "fake_capture: %s is %ux%u, device is %ux%u\n", path, w, h,
                (unsigned)f->w, (unsigned)f->h);
        fclose(fp);
        return -1;
    }
    f->frame_bytes = (size_t)w * h + (f->mono ? 0u : 2u * ((w + 1u) / 2u) * ((h + 1u) / 2u));
    for (;;) {
        if (fgets(line, sizeof line, fp) == NULL || strncmp(line, "FRAME", 5) != 0)
            break;
        if ((size_t)(f->nframes + 1) * f->frame_bytes > cap) {
            uint8_t *nb;
            cap = (size_t)(f->nframes + 8) * f->frame_bytes;
            nb = realloc(f->frames, cap);
            if (nb == NULL)
                break;
            f->frames = nb;
        }
        if (fread(f->frames + (size_t)f->nframes * f->frame_bytes, 1, f->frame_bytes, fp) !=
            f->frame_bytes)
            break;
        f->nframes++;
    }
    fclose(fp);
    return f->nframes > 0 ? 0 : -1;
}

/* The header's tokens, while fake_init reads it. */
typedef struct header_ctx {
    fake *f;
    char y4m[1024];
} header_ctx;

static void header_token(void *ctx, char *tok)
{
    static const fake_num_key num_keys[] = {
        { "interval_us=", offsetof(fake, interval_us) }, { "gap_at=", offsetof(fake, gap_at) },
        { "gap=", offsetof(fake, gap) }, { "fail_at=", offsetof(fake, fail_at) },
        { "errno=", offsetof(fake, fail_errno) }, { "stall_at=", offsetof(fake, stall_at) },
        { NULL, 0 }
    };
    header_ctx *hc = ctx;
    fake *f = hc->f;
    if (fake_format_token(tok, f->fmts, &f->nfmts, MAX_FMTS, &f->w, &f->h))
        return;
    if (strncmp(tok, "y4m=", 4) == 0)
        snprintf(hc->y4m, sizeof hc->y4m, "%s", tok + 4);
    else
        fake_num_token(tok, num_keys, f);
}

static void *fake_init(int fd)
{
    char hdr[FAKE_HDR_MAX + 1], *text;
    header_ctx hc;
    fake *f;

    if ((text = fake_header(fd, "FXDFAKE\n", hdr)) == NULL)
        return NULL;
    f = calloc(1, sizeof *f);
    if (f == NULL)
        return NULL;
    f->fail_errno = ENODEV;
    f->gap_at = f->fail_at = f->stall_at = -1;
    hc.f = f;
    hc.y4m[0] = '\0';
    fake_tokens(text, header_token, &hc);
    if (f->nfmts == 0 || f->w == 0 || f->h == 0 || load_y4m(f, hc.y4m) != 0) {
        fprintf(stderr, "fake_capture: bad device header (formats, size, y4m=%s)\n", hc.y4m);
        free(f->frames);
        free(f);
        return NULL;
    }
    f->fourcc = f->fmts[0];
    geometry(f, f->fourcc, &f->bpl, &f->sizeimage);
    return f;
}

static void fake_close(void *priv)
{
    fake *f = priv;
    if (f == NULL)
        return;
    free(f->frames);
    free(f->work);
    free(f);
}

static int has_fmt(const fake *f, uint32_t fc)
{
    return fake_has_fmt(f->fmts, f->nfmts, fc);
}

static void fill_fmt(fake *f, struct v4l2_format *fmt, uint32_t fc)
{
    size_t bpl, size;
    geometry(f, fc, &bpl, &size);
    fake_pix(&fmt->fmt.pix, fc, f->w, f->h, bpl, size);
}

/* Frame k in the current format into f->work. */
static void render(fake *f, long k, uint8_t *out)
{
    const uint8_t *src = f->frames + (size_t)(k % f->nframes) * f->frame_bytes;
    size_t W = f->w, H = f->h, cw = (W + 1) / 2, ch = (H + 1) / 2, x, y;
    const uint8_t *U = f->mono ? NULL : src + W * H, *V = f->mono ? NULL : src + W * H + cw * ch;
    switch (f->fourcc) {
    case V4L2_PIX_FMT_GREY:
        memcpy(out, src, W * H);
        break;
    case V4L2_PIX_FMT_NV12:
        memcpy(out, src, W * H);
        for (y = 0; y < ch; y++)
            for (x = 0; x < cw; x++) {
                out[W * H + y * W + 2 * x] = U ? U[y * cw + x] : 128;
                out[W * H + y * W + 2 * x + 1] = V ? V[y * cw + x] : 128;
            }
        break;
    case V4L2_PIX_FMT_YUYV:
    case V4L2_PIX_FMT_UYVY: {
        /* byte offsets of Y0 U Y1 V in a macropixel */
        int uy = f->fourcc == V4L2_PIX_FMT_UYVY;
        size_t oy0 = uy ? 1 : 0, ou = uy ? 0 : 1, oy1 = uy ? 3 : 2, ov = uy ? 2 : 3;
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x += 2) {
                uint8_t *o = out + y * W * 2 + x * 2;
                o[oy0] = src[y * W + x];
                o[ou] = U ? U[(y / 2) * cw + x / 2] : 128;
                o[oy1] = x + 1 < W ? src[y * W + x + 1] : src[y * W + x];
                o[ov] = V ? V[(y / 2) * cw + x / 2] : 128;
            }
        break;
    }
    default: /* YU12 */
        memcpy(out, src, W * H);
        if (U) {
            memcpy(out + W * H, U, 2 * cw * ch);
        } else {
            memset(out + W * H, 128, 2 * cw * ch);
        }
        break;
    }
}

static int dqbuf(fake *f, int fd, struct v4l2_buffer *b)
{
    long k = f->dq_calls;
    int idx;
    int64_t t;
    unsigned i;

    if (!f->streaming)
        return fake_fail(EINVAL);
    if (f->fail_at >= 0 && f->delivered >= f->fail_at)
        return fake_fail((int)f->fail_errno);
    if (f->stall_at >= 0 && f->delivered >= f->stall_at)
        return fake_fail(EAGAIN);
    if (f->nq == 0)
        return fake_fail(EAGAIN);
    t = now_ns();
    if (f->interval_us > 0 && t < f->next_ns) {
        /* A real device would not be readable yet, and poll() would have
         * waited; a regular file always polls readable, so wait here, as
         * if poll() had (no EAGAIN: libv4l2 logs each one to stderr). */
        while ((t = now_ns()) < f->next_ns) {
            struct timespec ts = { 0, (long)(f->next_ns - t) };
            nanosleep(&ts, NULL);
        }
    }
    (void)k;
    f->dq_calls++;
    idx = f->queued[0];
    for (i = 1; i < f->nq; i++)
        f->queued[i - 1] = f->queued[i];
    f->nq--;
    f->isq[idx] = 0;
    render(f, f->delivered, f->work);
    if (pwrite(fd, f->work, f->sizeimage, fake_buf_offset((uint32_t)idx, f->bufsize)) !=
        (ssize_t)f->sizeimage)
        return fake_fail(EIO);
    if (f->gap_at >= 0 && f->delivered == f->gap_at)
        f->seq_extra += (uint32_t)f->gap;
    memset(b, 0, sizeof *b);
    b->index = (uint32_t)idx;
    b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b->memory = V4L2_MEMORY_MMAP;
    b->bytesused = (uint32_t)f->sizeimage;
    b->length = (uint32_t)f->bufsize;
    b->m.offset = (uint32_t)fake_buf_offset((uint32_t)idx, f->bufsize);
    b->field = V4L2_FIELD_NONE;
    b->flags = V4L2_BUF_FLAG_DONE | V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    t = now_ns();
    b->timestamp.tv_sec = (time_t)(t / 1000000000);
    b->timestamp.tv_usec = (suseconds_t)((t % 1000000000) / 1000);
    b->sequence = (uint32_t)f->delivered + f->seq_extra;
    f->delivered++;
    if (f->interval_us > 0)
        f->next_ns += (int64_t)f->interval_us * 1000;
    return 0;
}

static int fake_ioctl(void *priv, int fd, unsigned long req, void *arg)
{
    fake *f = priv;
    switch (req) {
    case VIDIOC_QUERYCAP:
        fake_querycap(arg, "fxdfake", "fxdewarp fake capture",
                      V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING);
        return 0;
    case VIDIOC_ENUM_FMT:
        return fake_enum_fmt(arg, V4L2_BUF_TYPE_VIDEO_CAPTURE, f->fmts, f->nfmts);
    case VIDIOC_ENUM_FRAMESIZES: {
        struct v4l2_frmsizeenum *s = arg;
        if (s->index != 0 || !has_fmt(f, s->pixel_format))
            return fake_fail(EINVAL);
        s->type = V4L2_FRMSIZE_TYPE_DISCRETE;
        s->discrete.width = f->w;
        s->discrete.height = f->h;
        return 0;
    }
    case VIDIOC_G_FMT: {
        struct v4l2_format *fmt = arg;
        if (fmt->type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
            return fake_fail(EINVAL);
        fill_fmt(f, fmt, f->fourcc);
        return 0;
    }
    case VIDIOC_TRY_FMT:
    case VIDIOC_S_FMT: {
        struct v4l2_format *fmt = arg;
        uint32_t fc;
        if (fmt->type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
            return fake_fail(EINVAL);
        fc = has_fmt(f, fmt->fmt.pix.pixelformat) ? fmt->fmt.pix.pixelformat : f->fmts[0];
        if (req == VIDIOC_S_FMT) {
            if (f->nbufs > 0)
                return fake_fail(EBUSY);
            f->fourcc = fc;
            geometry(f, fc, &f->bpl, &f->sizeimage);
        }
        fill_fmt(f, fmt, fc);
        return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
        struct v4l2_streamparm *p = arg;
        if (p->type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
            return fake_fail(EINVAL);
        memset(&p->parm, 0, sizeof p->parm);
        p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
        p->parm.capture.timeperframe.numerator = f->interval_us > 0 ? (uint32_t)f->interval_us : 1;
        p->parm.capture.timeperframe.denominator = f->interval_us > 0 ? 1000000u : 30u;
        return 0;
    }
    case VIDIOC_REQBUFS: {
        struct v4l2_requestbuffers *r = arg;
        if (r->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r->memory != V4L2_MEMORY_MMAP)
            return fake_fail(EINVAL);
        if (f->streaming)
            return fake_fail(EBUSY);
        f->nq = 0;
        memset(f->isq, 0, sizeof f->isq);
        if (r->count == 0) {
            f->nbufs = 0;
            return 0;
        }
        if (fake_alloc_bufs(fd, r, f->sizeimage, &f->bufsize) != 0)
            return -1;
        free(f->work);
        f->work = malloc(f->sizeimage);
        if (f->work == NULL)
            return fake_fail(ENOMEM);
        f->nbufs = r->count;
        return 0;
    }
    case VIDIOC_QUERYBUF:
    case VIDIOC_QBUF: {
        struct v4l2_buffer *b = arg;
        uint32_t i = b->index;
        if (b->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || i >= f->nbufs)
            return fake_fail(EINVAL);
        if (req == VIDIOC_QBUF) {
            if (f->isq[i])
                return fake_fail(EINVAL);
            f->isq[i] = 1;
            f->queued[f->nq++] = (int)i;
        }
        b->memory = V4L2_MEMORY_MMAP;
        b->length = (uint32_t)f->bufsize;
        b->m.offset = (uint32_t)fake_buf_offset(i, f->bufsize);
        /* No V4L2_BUF_FLAG_MAPPED: the plugin cannot see munmap, and
         * libv4l2 refuses REQBUFS(0) while QUERYBUF says mapped. */
        b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | (f->isq[i] ? V4L2_BUF_FLAG_QUEUED : 0u);
        b->bytesused = req == VIDIOC_QUERYBUF ? 0u : b->bytesused;
        return 0;
    }
    case VIDIOC_DQBUF:
        return dqbuf(f, fd, arg);
    case VIDIOC_STREAMON:
        if (f->nbufs == 0)
            return fake_fail(EINVAL);
        if (!f->streaming) {
            f->streaming = 1;
            f->next_ns = now_ns();
        }
        return 0;
    case VIDIOC_STREAMOFF:
        f->streaming = 0;
        f->nq = 0;
        memset(f->isq, 0, sizeof f->isq);
        return 0;
    default:
        return fake_fail(ENOTTY);
    }
}

__attribute__((visibility("default"))) const struct libv4l_dev_ops libv4l2_plugin = {
    .init = fake_init,
    .close = fake_close,
    .ioctl = fake_ioctl,
    .read = NULL,
    .write = NULL,
};
