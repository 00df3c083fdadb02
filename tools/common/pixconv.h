/*
 * tools/common/pixconv.h - I/O-side pixel glue for the tools: colour
 * conversions between the formats files carry (integer BT.601), and the
 * frame stamp of synthetic streams. No geometry.
 */
#ifndef FXD_TOOL_PIXCONV_H
#define FXD_TOOL_PIXCONV_H

#include <stddef.h>
#include <stdint.h>

#include "fxdewarp/image.h"
#include "fxdewarp/mapfile.h"

/**
 * RGB (nch = 3) or RGBA (nch = 4, alpha ignored) to GRAY8, BT.601 luma in
 * full range: Y = (77 R + 150 G + 29 B + 128) >> 8 (weights Q0.8, sum 256).
 */
void pix_rgb_to_gray8(const uint8_t *src, size_t src_stride, unsigned nch,
                      uint8_t *dst, size_t dst_stride, uint32_t w, uint32_t h);

/** RGBA to RGB24: drops alpha. */
void pix_rgba_to_rgb24(const uint8_t *src, size_t src_stride,
                       uint8_t *dst, size_t dst_stride, uint32_t w, uint32_t h);

/**
 * Packed RGB24 (stride w*3) to BT.601 video-range Y (luma only, for Cmono):
 *   Y = ((66 R + 129 G + 25 B + 128) >> 8) + 16
 */
void pix_rgb24_to_y(const uint8_t *rgb, uint32_t w, uint32_t h, uint8_t *y);

/**
 * Packed RGB24 (stride w*3) to a packed I420 frame (Y, then U, then V, each
 * chroma plane ceil(w/2) x ceil(h/2)), BT.601 video range:
 *   Y = ((66 R + 129 G + 25 B + 128) >> 8) + 16
 *   U = ((-38 R - 74 G + 112 B + 128) >> 8) + 128
 *   V = ((112 R - 94 G - 18 B + 128) >> 8) + 128
 * Chroma is filtered at the sample sites of `siting`, with edge replication
 * past the frame (odd sizes): CENTER (C420jpeg) averages the 2x2 block;
 * LEFT (C420mpeg2) uses taps 1 2 1 over columns 2i-1, 2i, 2i+1 and averages
 * rows 2j, 2j+1; TOPLEFT (C420paldv) uses 1 2 1 taps on both axes. The sums
 * of the unrounded per-pixel terms are rounded once, so a flat area gives
 * exactly the per-pixel formula.
 */
void pix_rgb24_to_i420(const uint8_t *rgb, uint32_t w, uint32_t h,
                       fxd_chroma_siting siting, uint8_t *yuv);

/**
 * Black of a BT.601 video-range frame, whatever its pixel format: Y = 16,
 * U = V = 128 (v[3] 0). Every stream the tools carry is video range: Y4M
 * (Cmono as well as 4:2:0: pix_rgb24_to_y), raw YUYV/UYVY, and a camera's
 * NV12, YU12, GREY, YUYV or UYVY. fxd_fill_default() differs only for
 * GRAY8, where it gives 0, the black of a full-range gray image (PGM, PNG).
 */
fxd_fill pix_fill_video(void);

/** Bits the frame stamp holds on a frame of width w (at most 16). */
unsigned pix_stamp_bits(uint32_t w);

/**
 * Stamp `value` into packed RGB24 rows 0..3 as pix_stamp_bits(w) blocks of
 * 4 x 4 pixels, most significant bit first from x = 0: white for 1, black
 * for 0. Read it back from luma at (4 i + 1, 1) with a threshold of 128.
 */
void pix_stamp_rgb24(uint8_t *rgb, uint32_t w, uint32_t h, unsigned value);

#define PIX_STAMP_BLOCK 4u

#endif /* FXD_TOOL_PIXCONV_H */
