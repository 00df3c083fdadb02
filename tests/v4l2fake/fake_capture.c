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
 * offset BASE + i * bufsize, and DQBUF pwrites the frame at its buffer's
 * offset just before handing the buffer out. Frame k of the stream is
 * frame k mod N of the Y4M, converted to the negotiated format (YUYV and
 * UYVY repeat each 4:2:0 chroma row on both luma rows, so libv4l2's YUYV to
 * YU12 conversion, which averages row pairs, gives back the Y4M bytes).
 */
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#include <libv4l-plugin.h>
#include <linux/videodev2.h>

#define HDR_MAX 4096
#define BASE ((off_t)1 << 16)
#define MAX_FMTS 4
#define MAX_BUFS 32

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

static uint32_t fourcc_of(const char *s, size_t n)
{
    if (n == 4 && memcmp(s, "NV12", 4) == 0) return V4L2_PIX_FMT_NV12;
    if (n == 4 && memcmp(s, "GREY", 4) == 0) return V4L2_PIX_FMT_GREY;
    if (n == 4 && memcmp(s, "YUYV", 4) == 0) return V4L2_PIX_FMT_YUYV;
    if (n == 4 && memcmp(s, "UYVY", 4) == 0) return V4L2_PIX_FMT_UYVY;
    if (n == 4 && memcmp(s, "YU12", 4) == 0) return V4L2_PIX_FMT_YUV420;
    return 0;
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

static void *fake_init(int fd)
{
    char hdr[HDR_MAX + 1];
    ssize_t n = pread(fd, hdr, HDR_MAX, 0);
    fake *f;
    char *line, *save = NULL;
    char y4m[1024] = "";

    if (n < 8 || memcmp(hdr, "FXDFAKE\n", 8) != 0)
        return NULL;
    hdr[n] = '\0';
    f = calloc(1, sizeof *f);
    if (f == NULL)
        return NULL;
    f->fail_errno = ENODEV;
    f->gap_at = f->fail_at = f->stall_at = -1;
    for (line = strtok_r(hdr + 8, "\n", &save); line != NULL; line = strtok_r(NULL, "\n", &save)) {
        char *tok, *s2 = NULL;
        for (tok = strtok_r(line, " ", &s2); tok != NULL; tok = strtok_r(NULL, " ", &s2)) {
            unsigned a, b;
            if (strncmp(tok, "formats=", 8) == 0) {
                const char *q = tok + 8;
                while (*q && f->nfmts < MAX_FMTS) {
                    size_t l = strcspn(q, ",");
                    uint32_t fc = fourcc_of(q, l);
                    if (fc)
                        f->fmts[f->nfmts++] = fc;
                    q += l;
                    if (*q == ',')
                        q++;
                }
            } else if (sscanf(tok, "size=%ux%u", &a, &b) == 2) {
                f->w = a;
                f->h = b;
            } else if (strncmp(tok, "y4m=", 4) == 0) {
                snprintf(y4m, sizeof y4m, "%s", tok + 4);
            } else if (strncmp(tok, "interval_us=", 12) == 0) {
                f->interval_us = atol(tok + 12);
            } else if (strncmp(tok, "gap_at=", 7) == 0) {
                f->gap_at = atol(tok + 7);
            } else if (strncmp(tok, "gap=", 4) == 0) {
                f->gap = atol(tok + 4);
            } else if (strncmp(tok, "fail_at=", 8) == 0) {
                f->fail_at = atol(tok + 8);
            } else if (strncmp(tok, "errno=", 6) == 0) {
                f->fail_errno = atol(tok + 6);
            } else if (strncmp(tok, "stall_at=", 9) == 0) {
                f->stall_at = atol(tok + 9);
            }
        }
    }
    if (f->nfmts == 0 || f->w == 0 || f->h == 0 || load_y4m(f, y4m) != 0) {
        fprintf(stderr, "fake_capture: bad device header (formats, size, y4m=%s)\n", y4m);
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

static int fail(int e)
{
    errno = e;
    return -1;
}

static int has_fmt(const fake *f, uint32_t fc)
{
    unsigned i;
    for (i = 0; i < f->nfmts; i++)
        if (f->fmts[i] == fc)
            return 1;
    return 0;
}

static void fill_fmt(fake *f, struct v4l2_format *fmt, uint32_t fc)
{
    size_t bpl, size;
    geometry(f, fc, &bpl, &size);
    memset(&fmt->fmt.pix, 0, sizeof fmt->fmt.pix);
    fmt->fmt.pix.width = f->w;
    fmt->fmt.pix.height = f->h;
    fmt->fmt.pix.pixelformat = fc;
    fmt->fmt.pix.field = V4L2_FIELD_NONE;
    fmt->fmt.pix.bytesperline = (uint32_t)bpl;
    fmt->fmt.pix.sizeimage = (uint32_t)size;
    fmt->fmt.pix.colorspace = V4L2_COLORSPACE_SMPTE170M;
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
        return fail(EINVAL);
    if (f->fail_at >= 0 && f->delivered >= f->fail_at)
        return fail((int)f->fail_errno);
    if (f->stall_at >= 0 && f->delivered >= f->stall_at)
        return fail(EAGAIN);
    if (f->nq == 0)
        return fail(EAGAIN);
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
    if (pwrite(fd, f->work, f->sizeimage, BASE + (off_t)idx * (off_t)f->bufsize) !=
        (ssize_t)f->sizeimage)
        return fail(EIO);
    if (f->gap_at >= 0 && f->delivered == f->gap_at)
        f->seq_extra += (uint32_t)f->gap;
    memset(b, 0, sizeof *b);
    b->index = (uint32_t)idx;
    b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b->memory = V4L2_MEMORY_MMAP;
    b->bytesused = (uint32_t)f->sizeimage;
    b->length = (uint32_t)f->bufsize;
    b->m.offset = (uint32_t)(BASE + (off_t)idx * (off_t)f->bufsize);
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
    case VIDIOC_QUERYCAP: {
        struct v4l2_capability *c = arg;
        memset(c, 0, sizeof *c);
        snprintf((char *)c->driver, sizeof c->driver, "fxdfake");
        snprintf((char *)c->card, sizeof c->card, "fxdewarp fake capture");
        snprintf((char *)c->bus_info, sizeof c->bus_info, "platform:fxdfake");
        c->version = 0x060100;
        c->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
        c->capabilities = c->device_caps | V4L2_CAP_DEVICE_CAPS;
        return 0;
    }
    case VIDIOC_ENUM_FMT: {
        struct v4l2_fmtdesc *d = arg;
        uint32_t i = d->index;
        if (d->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || i >= f->nfmts)
            return fail(EINVAL);
        memset(d, 0, sizeof *d);
        d->index = i;
        d->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        d->pixelformat = f->fmts[i];
        snprintf((char *)d->description, sizeof d->description, "%.4s", (const char *)&f->fmts[i]);
        return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
        struct v4l2_frmsizeenum *s = arg;
        if (s->index != 0 || !has_fmt(f, s->pixel_format))
            return fail(EINVAL);
        s->type = V4L2_FRMSIZE_TYPE_DISCRETE;
        s->discrete.width = f->w;
        s->discrete.height = f->h;
        return 0;
    }
    case VIDIOC_G_FMT: {
        struct v4l2_format *fmt = arg;
        if (fmt->type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
            return fail(EINVAL);
        fill_fmt(f, fmt, f->fourcc);
        return 0;
    }
    case VIDIOC_TRY_FMT:
    case VIDIOC_S_FMT: {
        struct v4l2_format *fmt = arg;
        uint32_t fc;
        if (fmt->type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
            return fail(EINVAL);
        fc = has_fmt(f, fmt->fmt.pix.pixelformat) ? fmt->fmt.pix.pixelformat : f->fmts[0];
        if (req == VIDIOC_S_FMT) {
            if (f->nbufs > 0)
                return fail(EBUSY);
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
            return fail(EINVAL);
        memset(&p->parm, 0, sizeof p->parm);
        p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
        p->parm.capture.timeperframe.numerator = f->interval_us > 0 ? (uint32_t)f->interval_us : 1;
        p->parm.capture.timeperframe.denominator = f->interval_us > 0 ? 1000000u : 30u;
        return 0;
    }
    case VIDIOC_REQBUFS: {
        struct v4l2_requestbuffers *r = arg;
        if (r->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r->memory != V4L2_MEMORY_MMAP)
            return fail(EINVAL);
        if (f->streaming)
            return fail(EBUSY);
        f->nq = 0;
        memset(f->isq, 0, sizeof f->isq);
        if (r->count == 0) {
            f->nbufs = 0;
            return 0;
        }
        if (r->count > MAX_BUFS)
            r->count = MAX_BUFS;
        if (r->count < 2)
            r->count = 2;
        f->bufsize = (f->sizeimage + 4095u) & ~(size_t)4095u;
        if (ftruncate(fd, BASE + (off_t)r->count * (off_t)f->bufsize) != 0)
            return fail(ENOMEM);
        free(f->work);
        f->work = malloc(f->sizeimage);
        if (f->work == NULL)
            return fail(ENOMEM);
        f->nbufs = r->count;
        return 0;
    }
    case VIDIOC_QUERYBUF:
    case VIDIOC_QBUF: {
        struct v4l2_buffer *b = arg;
        uint32_t i = b->index;
        if (b->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || i >= f->nbufs)
            return fail(EINVAL);
        if (req == VIDIOC_QBUF) {
            if (f->isq[i])
                return fail(EINVAL);
            f->isq[i] = 1;
            f->queued[f->nq++] = (int)i;
        }
        b->memory = V4L2_MEMORY_MMAP;
        b->length = (uint32_t)f->bufsize;
        b->m.offset = (uint32_t)(BASE + (off_t)i * (off_t)f->bufsize);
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
            return fail(EINVAL);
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
        return fail(ENOTTY);
    }
}

__attribute__((visibility("default"))) const struct libv4l_dev_ops libv4l2_plugin = {
    .init = fake_init,
    .close = fake_close,
    .ioctl = fake_ioctl,
    .read = NULL,
    .write = NULL,
};
