/*
 * src/io/v4l2.c - V4L2 capture and output through libv4l2 (see fxdewarp/v4l2.h).
 * Device I/O only: formats, buffers, frames. No geometry.
 */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <libv4l2.h>
#include <linux/videodev2.h>

#include "fxdewarp/status.h"
#include "fxdewarp/v4l2.h"

/* v4l2_ioctl, retried on EINTR (a signal between frames is not an error
 * of the request). EAGAIN and the rest are returned. */
static int xioctl(int fd, unsigned long req, void *arg)
{
    int r;
    do {
        r = v4l2_ioctl(fd, req, arg);
    } while (r == -1 && errno == EINTR);
    return r;
}

const char *fxd_v4l2_fourcc_str(uint32_t fourcc, char buf[5])
{
    unsigned i;
    for (i = 0; i < 4; i++) {
        char ch = (char)((fourcc >> (8 * i)) & 0xFFu);
        buf[i] = (ch >= 32 && ch < 127) ? ch : '?';
    }
    buf[4] = '\0';
    return buf;
}

static void copy_str(char *dst, size_t n, const uint8_t *src, size_t srcn)
{
    size_t i;
    for (i = 0; i + 1 < n && i < srcn && src[i] != 0; i++)
        dst[i] = (src[i] >= 32 && src[i] < 127) ? (char)src[i] : '?';
    dst[i] = '\0';
}

/* Open `path` through libv4l2 and check with VIDIOC_QUERYCAP that it
 * streams and has capability `need` (capture or output): FXD_OK with *fd
 * and *cap set, or a status with *fd = -1 (errno kept for FXD_E_IO). */
static int open_device(const char *path, uint32_t need, int *fd, struct v4l2_capability *cap)
{
    uint32_t caps;
    int e;
    *fd = v4l2_open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (*fd < 0) {
        *fd = -1;
        return FXD_E_IO;
    }
    memset(cap, 0, sizeof *cap);
    if (xioctl(*fd, VIDIOC_QUERYCAP, cap) != 0) {
        e = errno;
        v4l2_close(*fd);
        *fd = -1;
        errno = e;
        return FXD_E_IO;
    }
    caps = (cap->capabilities & V4L2_CAP_DEVICE_CAPS) ? cap->device_caps : cap->capabilities;
    if (!(caps & need) || !(caps & V4L2_CAP_STREAMING)) {
        v4l2_close(*fd);
        *fd = -1;
        return FXD_E_UNSUPPORTED;
    }
    return FXD_OK;
}

int fxd_v4l2_open(fxd_v4l2_cam *c, const char *path)
{
    struct v4l2_capability cap;
    int st;

    if (c == NULL || path == NULL)
        return FXD_E_ARG;
    memset(c, 0, sizeof *c);
    c->dev = path;
    st = open_device(path, V4L2_CAP_VIDEO_CAPTURE, &c->fd, &cap);
    if (st != FXD_OK)
        return st;
    copy_str(c->driver, sizeof c->driver, cap.driver, sizeof cap.driver);
    copy_str(c->card, sizeof c->card, cap.card, sizeof cap.card);
    copy_str(c->bus, sizeof c->bus, cap.bus_info, sizeof cap.bus_info);
    return FXD_OK;
}

/* 1 when the device itself (not libv4l2's emulation) lists `fourcc`. */
static int has_native(int fd, uint32_t fourcc)
{
    struct v4l2_fmtdesc d;
    unsigned i;
    for (i = 0; i < 64; i++) {
        memset(&d, 0, sizeof d);
        d.index = i;
        d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        if (xioctl(fd, VIDIOC_ENUM_FMT, &d) != 0)
            return 0;
        if (d.pixelformat == fourcc && !(d.flags & V4L2_FMT_FLAG_EMULATED))
            return 1;
    }
    return 0;
}

/* libv4l2 hides a device's own formats when it takes all of them to need
 * conversion (an NV12-only sensor then lists YU12, RGB3 and BGR3 only).
 * Look at the device with conversion disabled and, when it streams
 * `fourcc` itself, use that descriptor instead: 1 when c->fd now has it. */
static int native_unconverted(fxd_v4l2_cam *c, uint32_t fourcc)
{
    int fd, lfd;
    if (c->dev == NULL)
        return 0;
    fd = open(c->dev, O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return 0;
    lfd = v4l2_fd_open(fd, V4L2_DISABLE_CONVERSION);
    if (lfd < 0) {
        close(fd);
        return 0;
    }
    if (!has_native(lfd, fourcc)) {
        v4l2_close(lfd);
        return 0;
    }
    v4l2_close(c->fd);
    c->fd = lfd;
    return 1;
}

/* The device's own `fourcc`, through libv4l2's descriptor or without its
 * conversion. */
static int find_native(fxd_v4l2_cam *c, uint32_t fourcc)
{
    return has_native(c->fd, fourcc) || native_unconverted(c, fourcc);
}

static fxd_pixfmt pixfmt_of(uint32_t fourcc)
{
    switch (fourcc) {
    case V4L2_PIX_FMT_NV12: return FXD_PIX_NV12;
    case V4L2_PIX_FMT_GREY: return FXD_PIX_GRAY8;
    case V4L2_PIX_FMT_YUV420: return FXD_PIX_I420;
    case V4L2_PIX_FMT_YUYV: return FXD_PIX_YUYV;
    case V4L2_PIX_FMT_UYVY: return FXD_PIX_UYVY;
    default: return FXD_PIX_NONE;
    }
}

int fxd_v4l2_set_format(fxd_v4l2_cam *c, fxd_pixfmt want, uint32_t w, uint32_t h,
                        uint32_t force)
{
    struct v4l2_format f;
    uint32_t fourcc;
    size_t min_bpl, min_size;

    if (c == NULL || c->fd < 0 || c->streaming)
        return FXD_E_ARG;
    if (force != 0) {
        fourcc = force;
        if (pixfmt_of(fourcc) == FXD_PIX_NONE)
            return FXD_E_FORMAT;
    } else if (want == FXD_PIX_GRAY8) {
        fourcc = find_native(c, V4L2_PIX_FMT_GREY) ? V4L2_PIX_FMT_GREY : V4L2_PIX_FMT_YUV420;
    } else if (want == FXD_PIX_NV12 || want == FXD_PIX_NONE) {
        fourcc = find_native(c, V4L2_PIX_FMT_NV12) ? V4L2_PIX_FMT_NV12 : V4L2_PIX_FMT_YUV420;
    } else if (want == FXD_PIX_I420) {
        fourcc = V4L2_PIX_FMT_YUV420;
    } else if (want == FXD_PIX_YUYV || want == FXD_PIX_UYVY) {
        /* Packed 4:2:2 only as the device's own: libv4l2 converts to 4:2:0
         * and RGB, never to 4:2:2. */
        uint32_t first = want == FXD_PIX_YUYV ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_UYVY;
        uint32_t other = want == FXD_PIX_YUYV ? V4L2_PIX_FMT_UYVY : V4L2_PIX_FMT_YUYV;
        if (find_native(c, first))
            fourcc = first;
        else if (find_native(c, other))
            fourcc = other;
        else
            return FXD_E_FORMAT;
    } else {
        return FXD_E_FORMAT;
    }

    memset(&f, 0, sizeof f);
    f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    f.fmt.pix.width = w;
    f.fmt.pix.height = h;
    f.fmt.pix.pixelformat = fourcc;
    f.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(c->fd, VIDIOC_S_FMT, &f) != 0)
        return FXD_E_IO;
    if (f.fmt.pix.pixelformat != fourcc)
        return FXD_E_FORMAT;
    c->fourcc = fourcc;
    c->fmt = pixfmt_of(fourcc);
    c->width = f.fmt.pix.width;
    c->height = f.fmt.pix.height;
    c->bytesperline = f.fmt.pix.bytesperline ? f.fmt.pix.bytesperline : f.fmt.pix.width;
    c->sizeimage = f.fmt.pix.sizeimage;
    c->path = has_native(c->fd, fourcc) ? FXD_V4L2_NATIVE : FXD_V4L2_CONVERTED;
    c->src_fourcc = fourcc;
    if (c->path == FXD_V4L2_CONVERTED) {
        /* What the device really streams: libv4l2 leaves the driver's
         * format to VIDIOC_G_FMT on its own descriptor, not visible here;
         * report the first device format instead. */
        struct v4l2_fmtdesc d;
        memset(&d, 0, sizeof d);
        d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        if (xioctl(c->fd, VIDIOC_ENUM_FMT, &d) == 0 && !(d.flags & V4L2_FMT_FLAG_EMULATED))
            c->src_fourcc = d.pixelformat;
    }
    {
        struct v4l2_streamparm sp;
        memset(&sp, 0, sizeof sp);
        sp.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        c->fps_num = c->fps_den = 0;
        if (xioctl(c->fd, VIDIOC_G_PARM, &sp) == 0 &&
            sp.parm.capture.timeperframe.numerator != 0 &&
            sp.parm.capture.timeperframe.denominator != 0) {
            c->fps_num = sp.parm.capture.timeperframe.denominator;
            c->fps_den = sp.parm.capture.timeperframe.numerator;
        }
    }
    if (c->width != w || c->height != h)
        return FXD_E_SIZE;
    min_bpl = fxd_pixfmt_is_422(c->fmt) ? 4u * (((size_t)c->width + 1u) / 2u) : c->width;
    if (c->bytesperline < min_bpl)
        return FXD_E_FORMAT;
    min_size = c->bytesperline * c->height;
    if (c->fmt != FXD_PIX_GRAY8 && !fxd_pixfmt_is_422(c->fmt))
        min_size += 2u * ((c->bytesperline + 1u) / 2u) * ((c->height + 1u) / 2u);
    if (c->sizeimage < min_size)
        c->sizeimage = min_size;
    return FXD_OK;
}

static void unmap_all(fxd_v4l2_cam *c)
{
    unsigned i;
    for (i = 0; i < c->nbufs; i++) {
        if (c->buf[i] != NULL && c->buf[i] != MAP_FAILED)
            v4l2_munmap(c->buf[i], c->buf_len[i]);
        c->buf[i] = NULL;
        c->buf_len[i] = 0;
    }
    c->nbufs = 0;
}

static void release_bufs(fxd_v4l2_cam *c)
{
    struct v4l2_requestbuffers rb;
    memset(&rb, 0, sizeof rb);
    rb.count = 0;
    rb.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    rb.memory = V4L2_MEMORY_MMAP;
    (void)xioctl(c->fd, VIDIOC_REQBUFS, &rb);
}

int fxd_v4l2_start(fxd_v4l2_cam *c, unsigned nbufs)
{
    struct v4l2_requestbuffers rb;
    enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    unsigned i;
    int e;

    if (c == NULL || c->fd < 0 || c->streaming || nbufs < 2 || nbufs > FXD_V4L2_MAX_BUFFERS)
        return FXD_E_ARG;
    memset(&rb, 0, sizeof rb);
    rb.count = nbufs;
    rb.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    rb.memory = V4L2_MEMORY_MMAP;
    if (xioctl(c->fd, VIDIOC_REQBUFS, &rb) != 0)
        return FXD_E_IO;
    if (rb.count < 2 || rb.count > FXD_V4L2_MAX_BUFFERS) {
        release_bufs(c);
        errno = ENOMEM;
        return FXD_E_IO;
    }
    c->nbufs = rb.count;
    for (i = 0; i < c->nbufs; i++) {
        struct v4l2_buffer b;
        memset(&b, 0, sizeof b);
        b.index = i;
        b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b.memory = V4L2_MEMORY_MMAP;
        if (xioctl(c->fd, VIDIOC_QUERYBUF, &b) != 0)
            goto fail;
        c->buf_len[i] = b.length;
        c->buf[i] = v4l2_mmap(NULL, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, c->fd,
                              (int64_t)b.m.offset);
        if (c->buf[i] == MAP_FAILED) {
            c->buf[i] = NULL;
            goto fail;
        }
    }
    for (i = 0; i < c->nbufs; i++)
        if (fxd_v4l2_requeue(c, i) != FXD_OK)
            goto fail;
    if (xioctl(c->fd, VIDIOC_STREAMON, &type) != 0)
        goto fail;
    c->streaming = 1;
    return FXD_OK;
fail:
    e = errno;
    unmap_all(c);
    release_bufs(c);
    errno = e;
    return FXD_E_IO;
}

int fxd_v4l2_dequeue(fxd_v4l2_cam *c, fxd_v4l2_frame *f)
{
    struct v4l2_buffer b;
    if (c == NULL || f == NULL || !c->streaming)
        return FXD_E_ARG;
    memset(&b, 0, sizeof b);
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (v4l2_ioctl(c->fd, VIDIOC_DQBUF, &b) != 0)
        return FXD_E_IO;  /* EINTR too: the caller's loop decides */
    if (b.index >= c->nbufs) {
        errno = EIO;
        return FXD_E_IO;
    }
    f->index = b.index;
    f->sequence = b.sequence;
    f->timestamp_ns = (int64_t)b.timestamp.tv_sec * 1000000000 + (int64_t)b.timestamp.tv_usec * 1000;
    f->ts_monotonic = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    f->bytesused = b.bytesused ? b.bytesused : c->buf_len[b.index];
    if (f->bytesused > c->buf_len[b.index])
        f->bytesused = c->buf_len[b.index];
    f->data = c->buf[b.index];
    return FXD_OK;
}

int fxd_v4l2_requeue(fxd_v4l2_cam *c, unsigned index)
{
    struct v4l2_buffer b;
    if (c == NULL || index >= c->nbufs)
        return FXD_E_ARG;
    memset(&b, 0, sizeof b);
    b.index = index;
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    return xioctl(c->fd, VIDIOC_QBUF, &b) == 0 ? FXD_OK : FXD_E_IO;
}

int fxd_v4l2_wait(const fxd_v4l2_cam *c, int timeout_ms)
{
    struct pollfd p;
    int r;
    if (c == NULL || c->fd < 0) {
        errno = EBADF;
        return -1;
    }
    p.fd = c->fd;
    p.events = POLLIN;
    p.revents = 0;
    r = poll(&p, 1, timeout_ms);
    if (r < 0)
        return -1;
    return r > 0 ? 1 : 0;
}

int fxd_v4l2_frame_image(const fxd_v4l2_cam *c, const fxd_v4l2_frame *f, int gray,
                         fxd_const_image *img)
{
    size_t bpl, ysize, need, cbpl, ch;
    if (c == NULL || f == NULL || img == NULL)
        return FXD_E_ARG;
    memset(img, 0, sizeof *img);
    bpl = c->bytesperline;
    ysize = bpl * c->height;
    ch = (c->height + 1u) / 2u;
    cbpl = c->fmt == FXD_PIX_NV12 ? bpl : (bpl + 1u) / 2u;
    need = ysize;
    if (!gray && c->fmt == FXD_PIX_NV12)
        need += cbpl * ch;
    else if (!gray && c->fmt == FXD_PIX_I420)
        need += 2u * cbpl * ch;
    if (fxd_pixfmt_is_422(c->fmt) && gray)
        return FXD_E_FORMAT;  /* packed: no Y plane to take alone */
    if (f->bytesused < need)
        return FXD_E_SIZE;
    img->width = c->width;
    img->height = c->height;
    img->data[0] = f->data;
    img->stride[0] = bpl;
    if (fxd_pixfmt_is_422(c->fmt)) {
        img->fmt = c->fmt;
        return FXD_OK;
    }
    if (gray || c->fmt == FXD_PIX_GRAY8) {
        img->fmt = FXD_PIX_GRAY8;
        return FXD_OK;
    }
    img->fmt = c->fmt;
    img->data[1] = f->data + ysize;
    img->stride[1] = cbpl;
    if (c->fmt == FXD_PIX_I420) {
        img->data[2] = f->data + ysize + cbpl * ch;
        img->stride[2] = cbpl;
    }
    return FXD_OK;
}

int fxd_v4l2_stop(fxd_v4l2_cam *c)
{
    enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    int st = FXD_OK, e = 0;
    if (c == NULL || c->fd < 0)
        return FXD_OK;
    if (c->streaming) {
        if (xioctl(c->fd, VIDIOC_STREAMOFF, &type) != 0) {
            st = FXD_E_IO;
            e = errno;
        }
        c->streaming = 0;
    }
    if (c->nbufs > 0) {
        unmap_all(c);
        release_bufs(c);
    }
    if (st != FXD_OK)
        errno = e;
    return st;
}

void fxd_v4l2_close(fxd_v4l2_cam *c)
{
    if (c == NULL || c->fd < 0)
        return;
    (void)fxd_v4l2_stop(c);
    v4l2_close(c->fd);
    c->fd = -1;
}

/* ---- Output devices ------------------------------------------------------- */

int fxd_v4l2_out_open(fxd_v4l2_out *o, const char *path)
{
    struct v4l2_capability cap;
    int st;

    if (o == NULL || path == NULL)
        return FXD_E_ARG;
    memset(o, 0, sizeof *o);
    st = open_device(path, V4L2_CAP_VIDEO_OUTPUT, &o->fd, &cap);
    if (st != FXD_OK)
        return st;
    copy_str(o->driver, sizeof o->driver, cap.driver, sizeof cap.driver);
    copy_str(o->card, sizeof o->card, cap.card, sizeof cap.card);
    return FXD_OK;
}

/* Bytes of a frame of fmt at h rows of bpl bytes (chroma rows of bpl for
 * NV12, of ceil(bpl / 2) for I420: the V4L2 single-plane layouts; packed
 * 4:2:2 and GREY: one plane). */
static size_t out_frame_size(fxd_pixfmt fmt, size_t bpl, uint32_t h)
{
    size_t ch = ((size_t)h + 1u) / 2u;
    switch (fmt) {
    case FXD_PIX_GRAY8:
    case FXD_PIX_YUYV:
    case FXD_PIX_UYVY: return bpl * h;
    case FXD_PIX_NV12: return bpl * h + bpl * ch;
    default: return bpl * h + 2u * ((bpl + 1u) / 2u) * ch;
    }
}

int fxd_v4l2_out_set_format(fxd_v4l2_out *o, fxd_pixfmt fmt, uint32_t w, uint32_t h,
                            uint32_t fps_num, uint32_t fps_den)
{
    struct v4l2_format f;
    uint32_t fourcc;
    size_t min_bpl;

    if (o == NULL || o->fd < 0 || o->nbufs > 0 || w == 0 || h == 0)
        return FXD_E_ARG;
    switch (fmt) {
    case FXD_PIX_NV12: fourcc = V4L2_PIX_FMT_NV12; break;
    case FXD_PIX_I420: fourcc = V4L2_PIX_FMT_YUV420; break;
    case FXD_PIX_GRAY8: fourcc = V4L2_PIX_FMT_GREY; break;
    case FXD_PIX_YUYV: fourcc = V4L2_PIX_FMT_YUYV; break;
    case FXD_PIX_UYVY: fourcc = V4L2_PIX_FMT_UYVY; break;
    default: return FXD_E_FORMAT;
    }
    min_bpl = fxd_pixfmt_is_422(fmt) ? 4u * (((size_t)w + 1u) / 2u) : w;
    memset(&f, 0, sizeof f);
    f.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    f.fmt.pix.width = w;
    f.fmt.pix.height = h;
    f.fmt.pix.pixelformat = fourcc;
    f.fmt.pix.field = V4L2_FIELD_NONE;
    f.fmt.pix.bytesperline = (uint32_t)min_bpl;
    f.fmt.pix.sizeimage = (uint32_t)out_frame_size(fmt, min_bpl, h);
    f.fmt.pix.colorspace = V4L2_COLORSPACE_SMPTE170M;
    if (xioctl(o->fd, VIDIOC_S_FMT, &f) != 0)
        return FXD_E_IO;
    o->width = f.fmt.pix.width;
    o->height = f.fmt.pix.height;
    o->fourcc = f.fmt.pix.pixelformat;
    if (o->fourcc != fourcc)
        return FXD_E_FORMAT;
    o->fmt = fmt;
    if (o->width != w || o->height != h)
        return FXD_E_SIZE;
    o->bytesperline = f.fmt.pix.bytesperline ? f.fmt.pix.bytesperline : min_bpl;
    if (o->bytesperline < min_bpl || (fmt == FXD_PIX_I420 && o->bytesperline % 2u != 0))
        return FXD_E_FORMAT;
    o->sizeimage = out_frame_size(fmt, o->bytesperline, h);
    if (f.fmt.pix.sizeimage != 0 && f.fmt.pix.sizeimage < o->sizeimage)
        return FXD_E_FORMAT;
    if (fps_num != 0 && fps_den != 0) {
        struct v4l2_streamparm sp;
        memset(&sp, 0, sizeof sp);
        sp.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        sp.parm.output.timeperframe.numerator = fps_den;
        sp.parm.output.timeperframe.denominator = fps_num;
        (void)xioctl(o->fd, VIDIOC_S_PARM, &sp); /* optional for a driver */
    }
    return FXD_OK;
}

static void out_release(fxd_v4l2_out *o)
{
    struct v4l2_requestbuffers rb;
    unsigned i;
    for (i = 0; i < o->nbufs; i++) {
        if (o->buf[i] != NULL && o->buf[i] != MAP_FAILED)
            v4l2_munmap(o->buf[i], o->buf_len[i]);
        o->buf[i] = NULL;
        o->buf_len[i] = 0;
        o->queued[i] = 0;
    }
    o->nbufs = 0;
    memset(&rb, 0, sizeof rb);
    rb.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    rb.memory = V4L2_MEMORY_MMAP;
    (void)xioctl(o->fd, VIDIOC_REQBUFS, &rb);
}

int fxd_v4l2_out_start(fxd_v4l2_out *o, unsigned nbufs)
{
    struct v4l2_requestbuffers rb;
    unsigned i;
    int e;

    if (o == NULL || o->fd < 0 || o->nbufs > 0 || o->sizeimage == 0 || nbufs < 2 ||
        nbufs > FXD_V4L2_MAX_BUFFERS)
        return FXD_E_ARG;
    memset(&rb, 0, sizeof rb);
    rb.count = nbufs;
    rb.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    rb.memory = V4L2_MEMORY_MMAP;
    if (xioctl(o->fd, VIDIOC_REQBUFS, &rb) != 0)
        return FXD_E_IO;
    if (rb.count < 2 || rb.count > FXD_V4L2_MAX_BUFFERS) {
        o->nbufs = 0;
        out_release(o);
        errno = ENOMEM;
        return FXD_E_IO;
    }
    o->nbufs = rb.count;
    for (i = 0; i < o->nbufs; i++) {
        struct v4l2_buffer b;
        memset(&b, 0, sizeof b);
        b.index = i;
        b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        b.memory = V4L2_MEMORY_MMAP;
        if (xioctl(o->fd, VIDIOC_QUERYBUF, &b) != 0)
            goto fail;
        if (b.length < o->sizeimage) {
            errno = EINVAL;
            goto fail;
        }
        o->buf_len[i] = b.length;
        o->buf[i] = v4l2_mmap(NULL, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, o->fd,
                              (int64_t)b.m.offset);
        if (o->buf[i] == MAP_FAILED) {
            o->buf[i] = NULL;
            goto fail;
        }
        o->queued[i] = 0;
    }
    return FXD_OK;
fail:
    e = errno;
    out_release(o);
    errno = e;
    return FXD_E_IO;
}

static void out_image(const fxd_v4l2_out *o, unsigned i, fxd_image *img)
{
    uint8_t *d = o->buf[i];
    size_t bpl = o->bytesperline, cbpl = (bpl + 1u) / 2u, ch = ((size_t)o->height + 1u) / 2u;
    memset(img, 0, sizeof *img);
    img->fmt = o->fmt;
    img->width = o->width;
    img->height = o->height;
    img->data[0] = d;
    img->stride[0] = bpl;
    if (o->fmt == FXD_PIX_NV12) {
        img->data[1] = d + bpl * o->height;
        img->stride[1] = bpl;
    } else if (o->fmt == FXD_PIX_I420) {
        img->data[1] = d + bpl * o->height;
        img->stride[1] = cbpl;
        img->data[2] = img->data[1] + cbpl * ch;
        img->stride[2] = cbpl;
    }
}

int fxd_v4l2_out_acquire(fxd_v4l2_out *o, unsigned *index, fxd_image *img)
{
    struct v4l2_buffer b;
    unsigned i;
    if (o == NULL || index == NULL || img == NULL || o->nbufs == 0)
        return FXD_E_ARG;
    for (i = 0; i < o->nbufs; i++) {
        if (!o->queued[i]) {
            *index = i;
            out_image(o, i, img);
            return FXD_OK;
        }
    }
    memset(&b, 0, sizeof b);
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(o->fd, VIDIOC_DQBUF, &b) != 0)
        return FXD_E_IO;
    if (b.index >= o->nbufs) {
        errno = EIO;
        return FXD_E_IO;
    }
    o->queued[b.index] = 0;
    *index = b.index;
    out_image(o, b.index, img);
    return FXD_OK;
}

int fxd_v4l2_out_queue(fxd_v4l2_out *o, unsigned index, uint32_t sequence,
                       int64_t timestamp_ns)
{
    struct v4l2_buffer b;
    enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    if (o == NULL || index >= o->nbufs || o->queued[index])
        return FXD_E_ARG;
    memset(&b, 0, sizeof b);
    b.index = index;
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    b.bytesused = (uint32_t)o->sizeimage;
    b.field = V4L2_FIELD_NONE;
    b.sequence = sequence;
    b.flags = V4L2_BUF_FLAG_TIMESTAMP_COPY;
    if (timestamp_ns < 0)
        timestamp_ns = 0;
    b.timestamp.tv_sec = (time_t)(timestamp_ns / 1000000000);
    b.timestamp.tv_usec = (suseconds_t)((timestamp_ns % 1000000000) / 1000);
    if (xioctl(o->fd, VIDIOC_QBUF, &b) != 0)
        return FXD_E_IO;
    o->queued[index] = 1;
    o->frames++;
    if (!o->streaming) {
        if (xioctl(o->fd, VIDIOC_STREAMON, &type) != 0)
            return FXD_E_IO;
        o->streaming = 1;
    }
    return FXD_OK;
}

int fxd_v4l2_out_wait(const fxd_v4l2_out *o, int timeout_ms)
{
    struct pollfd p;
    int r;
    if (o == NULL || o->fd < 0) {
        errno = EBADF;
        return -1;
    }
    p.fd = o->fd;
    p.events = POLLOUT;
    p.revents = 0;
    r = poll(&p, 1, timeout_ms);
    if (r < 0)
        return -1;
    return r > 0 ? 1 : 0;
}

void fxd_v4l2_out_close(fxd_v4l2_out *o)
{
    enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    if (o == NULL || o->fd < 0)
        return;
    if (o->streaming) {
        (void)xioctl(o->fd, VIDIOC_STREAMOFF, &type);
        o->streaming = 0;
    }
    if (o->nbufs > 0)
        out_release(o);
    v4l2_close(o->fd);
    o->fd = -1;
}
