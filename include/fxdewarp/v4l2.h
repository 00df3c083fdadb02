/*
 * fxdewarp/v4l2.h - V4L2 capture and output through libv4l2 (host I/O layer).
 *
 * Opens a capture device with v4l2_open (so libv4l2's format conversion
 * and plugins apply), negotiates a pixel format the core remaps, streams
 * with mmap buffers and hands out dequeued frames as fxd_const_image
 * views. Knows devices, no geometry. Built only where libv4l2 is found
 * (the Makefile's V4L2 block).
 *
 * libv4l2 (1.22) prints "libv4l2: error dequeuing buf: Resource
 * temporarily unavailable" to stderr for every DQBUF that finds no frame;
 * with a device whose poll() is accurate that is rare. fxd_v4l2_wait
 * before fxd_v4l2_dequeue keeps it so.
 *
 * Errors are fxd_status codes. FXD_E_IO leaves errno as the failing call
 * set it, so a caller tells EAGAIN (no frame yet, the device is opened
 * O_NONBLOCK), EINTR, ENODEV / EIO (the device failed or vanished) apart.
 */
#ifndef FXDEWARP_V4L2_H
#define FXDEWARP_V4L2_H

#include <stddef.h>
#include <stdint.h>

#include "fxdewarp/image.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Most mmap buffers a stream uses. */
#define FXD_V4L2_MAX_BUFFERS 32u

/** Where the format of the frames comes from. */
typedef enum fxd_v4l2_path {
    FXD_V4L2_NATIVE = 0,    /* the device delivers the format itself */
    FXD_V4L2_CONVERTED = 1  /* libv4l2 converts from a device format (fourcc in src_fourcc) */
} fxd_v4l2_path;

typedef struct fxd_v4l2_cam {
    int fd;                          /* libv4l2 descriptor, -1 when closed */
    char driver[16], card[32], bus[32];
    const char *dev;                 /* the path given to fxd_v4l2_open (not copied) */
    /* Negotiated format (valid after fxd_v4l2_set_format) */
    uint32_t fourcc;                 /* V4L2_PIX_FMT_NV12, _GREY, _YUV420, _YUYV or _UYVY */
    uint32_t src_fourcc;             /* the device's own format behind a conversion */
    fxd_v4l2_path path;
    fxd_pixfmt fmt;                  /* FXD_PIX_NV12, GRAY8, I420, YUYV or UYVY */
    uint32_t width, height;
    size_t bytesperline, sizeimage;
    uint32_t fps_num, fps_den;       /* frame rate from VIDIOC_G_PARM, 0/0 if unknown */
    /* Streaming state */
    unsigned nbufs;
    void *buf[FXD_V4L2_MAX_BUFFERS];
    size_t buf_len[FXD_V4L2_MAX_BUFFERS];
    int streaming;
} fxd_v4l2_cam;

/** One dequeued frame: give it back with fxd_v4l2_requeue. */
typedef struct fxd_v4l2_frame {
    unsigned index;          /* buffer index */
    uint32_t sequence;       /* driver's frame counter */
    int64_t timestamp_ns;    /* capture time, ns */
    int ts_monotonic;        /* 1: timestamp is CLOCK_MONOTONIC (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) */
    size_t bytesused;
    const uint8_t *data;
} fxd_v4l2_frame;

/** The fourcc as text ("NV12", "GREY", "YU12", "YUYV"; '?' for bytes that
 *  are not printable), written into buf; returns buf. */
const char *fxd_v4l2_fourcc_str(uint32_t fourcc, char buf[5]);

/**
 * Open `path` with v4l2_open(O_RDWR | O_NONBLOCK) and check with
 * VIDIOC_QUERYCAP that it is a streaming video capture device. `path` must
 * stay valid until fxd_v4l2_set_format (which may open it again).
 * @return FXD_OK; FXD_E_IO (open or QUERYCAP failed, errno set: ENOTTY
 *         for a file that is no V4L2 device); FXD_E_UNSUPPORTED (no
 *         capture or no streaming capability). On failure c->fd is -1.
 */
int fxd_v4l2_open(fxd_v4l2_cam *c, const char *path);

/**
 * Negotiate a format for frames of `want` (GRAY8, NV12 or I420; FXD_PIX_NONE
 * is NV12-or-I420) at w x h. The device's own NV12 or GREY is taken when
 * its VIDIOC_ENUM_FMT lists it (not emulated); otherwise YU12 (I420) is
 * asked for and libv4l2 converts (a GRAY8 request then uses the Y plane
 * of the YU12 frames). `want` YUYV or UYVY (packed 4:2:2, for maps with a
 * 4:2:2 chroma plane) takes the device's own YUYV or UYVY, that one
 * first: libv4l2 has no conversion to 4:2:2. `force` (a V4L2 fourcc, 0
 * for automatic) asks for exactly that format.
 * @return FXD_OK; FXD_E_SIZE when the device delivers another size (c's
 *         width and height then tell which); FXD_E_FORMAT when no usable
 *         format is offered; FXD_E_IO (S_FMT failed, errno set).
 */
int fxd_v4l2_set_format(fxd_v4l2_cam *c, fxd_pixfmt want, uint32_t w, uint32_t h,
                        uint32_t force);

/**
 * Request `nbufs` mmap buffers (the driver may grant fewer, at least 2),
 * map them with v4l2_mmap, queue them all and start streaming.
 * @return FXD_OK; FXD_E_ARG (nbufs outside 2..FXD_V4L2_MAX_BUFFERS);
 *         FXD_E_IO (errno set). On failure nothing stays mapped.
 */
int fxd_v4l2_start(fxd_v4l2_cam *c, unsigned nbufs);

/**
 * Dequeue the oldest filled buffer (VIDIOC_DQBUF, never blocks).
 * @return FXD_OK; FXD_E_IO with errno EAGAIN (no frame ready), EINTR, or
 *         the device's error (ENODEV, EIO, ...).
 */
int fxd_v4l2_dequeue(fxd_v4l2_cam *c, fxd_v4l2_frame *f);

/** Give buffer `index` back to the driver (VIDIOC_QBUF). FXD_OK or FXD_E_IO. */
int fxd_v4l2_requeue(fxd_v4l2_cam *c, unsigned index);

/**
 * Wait up to timeout_ms for the device to be readable (poll on the
 * descriptor). Returns 1 ready, 0 timed out, -1 error (errno; EINTR for a
 * signal). Readiness is a hint only: a dequeue may still say EAGAIN.
 */
int fxd_v4l2_wait(const fxd_v4l2_cam *c, int timeout_ms);

/** Wrap a dequeued frame as an image of c->fmt (or GRAY8 when `gray` is
 *  set: the Y plane only). FXD_E_SIZE when bytesused is short;
 *  FXD_E_FORMAT for `gray` on packed 4:2:2 frames. */
int fxd_v4l2_frame_image(const fxd_v4l2_cam *c, const fxd_v4l2_frame *f, int gray,
                         fxd_const_image *img);

/** Stream off, unmap and release the buffers. Safe to call twice; errors
 *  of a vanished device are ignored (returns the first one). */
int fxd_v4l2_stop(fxd_v4l2_cam *c);

/** fxd_v4l2_stop, then v4l2_close. c->fd becomes -1. */
void fxd_v4l2_close(fxd_v4l2_cam *c);

/* ---- Output devices (V4L2_BUF_TYPE_VIDEO_OUTPUT) ---------------------------
 * A video output node, e.g. a v4l2loopback device that other programs open
 * as a camera. Opened with v4l2_open too (libv4l2 passes an output node's
 * requests through to the driver, or to a plugin that claimed it), fed
 * with mmap buffers: acquire a free buffer, write the frame into it (the
 * image points into the mapping, strides as the driver set them), queue
 * it with the capture frame's sequence number and timestamp. */

typedef struct fxd_v4l2_out {
    int fd;                          /* libv4l2 descriptor, -1 when closed */
    char driver[16], card[32];
    /* Negotiated format (valid after fxd_v4l2_out_set_format) */
    uint32_t fourcc;                 /* V4L2_PIX_FMT_NV12, _YUV420, _GREY, _YUYV or _UYVY */
    fxd_pixfmt fmt;                  /* FXD_PIX_NV12, I420, GRAY8, YUYV or UYVY */
    uint32_t width, height;
    size_t bytesperline, sizeimage;
    /* Streaming state */
    unsigned nbufs;
    void *buf[FXD_V4L2_MAX_BUFFERS];
    size_t buf_len[FXD_V4L2_MAX_BUFFERS];
    int queued[FXD_V4L2_MAX_BUFFERS]; /* 1: with the driver */
    int streaming;
    uint64_t frames;                 /* buffers queued so far */
} fxd_v4l2_out;

/**
 * Open `path` with v4l2_open(O_RDWR | O_NONBLOCK) and check with
 * VIDIOC_QUERYCAP that it is a streaming video output device.
 * @return FXD_OK; FXD_E_IO (errno set; ENOTTY: no V4L2 device);
 *         FXD_E_UNSUPPORTED (no VIDEO_OUTPUT or no STREAMING capability).
 *         On failure o->fd is -1.
 */
int fxd_v4l2_out_open(fxd_v4l2_out *o, const char *path);

/**
 * VIDIOC_S_FMT on the output queue: `fmt` (NV12 -> NV12, I420 -> YU12,
 * GRAY8 -> GREY, YUYV -> YUYV, UYVY -> UYVY) at w x h, progressive; then VIDIOC_S_PARM with the frame
 * period fps_den / fps_num when fps_num is not 0 (a driver without it is
 * fine).
 * @return FXD_OK; FXD_E_FORMAT (a format the driver replaced by another,
 *         or one it cannot hold: bytesperline or sizeimage too small);
 *         FXD_E_SIZE (the driver set another size: o's width and height
 *         tell which); FXD_E_IO (S_FMT failed, errno set).
 */
int fxd_v4l2_out_set_format(fxd_v4l2_out *o, fxd_pixfmt fmt, uint32_t w, uint32_t h,
                            uint32_t fps_num, uint32_t fps_den);

/**
 * Request `nbufs` mmap output buffers (the driver may grant 2..
 * FXD_V4L2_MAX_BUFFERS) and map them. Streaming starts with the first
 * queued frame. @return FXD_OK; FXD_E_ARG; FXD_E_IO (errno set).
 */
int fxd_v4l2_out_start(fxd_v4l2_out *o, unsigned nbufs);

/**
 * A buffer to write the next frame into: one never queued, else one the
 * driver is done with (VIDIOC_DQBUF, never blocks). *img views it in o->fmt
 * with the driver's strides.
 * @return FXD_OK; FXD_E_IO with errno EAGAIN (every buffer is still with
 *         the driver: wait with fxd_v4l2_out_wait), or the driver's error.
 */
int fxd_v4l2_out_acquire(fxd_v4l2_out *o, unsigned *index, fxd_image *img);

/**
 * Queue buffer `index` (VIDIOC_QBUF, bytesused = sizeimage) with the
 * capture frame's `sequence` and `timestamp_ns` (flag
 * V4L2_BUF_FLAG_TIMESTAMP_COPY: the time is the capture's, carried
 * through; drivers that number frames themselves replace the sequence).
 * The first one also starts streaming (VIDIOC_STREAMON).
 * @return FXD_OK; FXD_E_ARG; FXD_E_IO (errno set).
 */
int fxd_v4l2_out_queue(fxd_v4l2_out *o, unsigned index, uint32_t sequence,
                       int64_t timestamp_ns);

/** Wait up to timeout_ms for the output to take a buffer back (poll
 *  POLLOUT): 1 ready, 0 timed out, -1 error (errno). A hint only. */
int fxd_v4l2_out_wait(const fxd_v4l2_out *o, int timeout_ms);

/** Stream off, unmap, release the buffers and v4l2_close. Safe to call
 *  twice; o->fd becomes -1. */
void fxd_v4l2_out_close(fxd_v4l2_out *o);

#ifdef __cplusplus
}
#endif

#endif /* FXDEWARP_V4L2_H */
