/*
 * fuzz_y4m.c - libFuzzer harness for the Y4M stream reader
 * (fxd_y4m_reader_open and fxd_y4m_read_frame, src/io/y4m.c) on a memory
 * stream (fmemopen) over the input: the header, then frames until the
 * stream ends or fails.
 *
 * Promises checked: an accepted header has a size within 1..16384, a
 * known chroma mode and frame_bytes equal to its packed I420 or GRAY8
 * size; the writer writes it back (a pipe keeps its tags) (open_memstream) and the reader reads
 * that to the same fields. Frames are counted; the loop ends with
 * FXD_E_EOF at a frame boundary or FXD_E_TRUNCATED / FXD_E_PARSE, never
 * with more frames than the bytes hold.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/io.h"
#include "fxdewarp/status.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FRAME_BUF_MAX ((size_t)1 << 22) /* frames larger than this and the input are not read */
#define FRAMES_MAX 64u

static void check_roundtrip(const fxd_y4m_header *h)
{
    fxd_y4m_writer w;
    fxd_y4m_reader r;
    char *text = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&text, &len);
    if (fp == NULL)
        return;
    if (fxd_y4m_writer_open(&w, fp, h) != FXD_OK)
        abort(); /* a header the reader accepts is one the writer writes back */
    if (fclose(fp) != 0) {
        free(text);
        return;
    }
    fp = fmemopen(text, len, "rb");
    if (fp == NULL)
        abort();
    if (fxd_y4m_reader_open(&r, fp) != FXD_OK || r.hdr.width != h->width ||
        r.hdr.height != h->height || r.hdr.chroma != h->chroma || r.hdr.fps_num != h->fps_num ||
        r.hdr.fps_den != h->fps_den || r.hdr.aspect_num != h->aspect_num ||
        r.hdr.aspect_den != h->aspect_den || r.hdr.interlace != h->interlace ||
        strcmp(r.hdr.extra, h->extra) != 0)
        abort();
    fclose(fp);
    free(text);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fxd_y4m_reader r;
    uint8_t *copy, *frame;
    FILE *fp;
    size_t fb;
    unsigned i;
    int st;

    if (size == 0)
        return 0; /* fmemopen refuses an empty buffer */
    copy = malloc(size);
    if (copy == NULL)
        return 0;
    memcpy(copy, data, size);
    fp = fmemopen(copy, size, "rb");
    if (fp == NULL) {
        free(copy);
        return 0;
    }
    st = fxd_y4m_reader_open(&r, fp);
    if (st != FXD_OK) {
        if (st >= 0 || !fxd_status_str(st)[0])
            abort();
        fclose(fp);
        free(copy);
        return 0;
    }
    if (r.hdr.width == 0 || r.hdr.width > 16384u || r.hdr.height == 0 ||
        r.hdr.height > 16384u || fxd_y4m_pixfmt(r.hdr.chroma) == FXD_PIX_NONE ||
        r.frame_bytes != fxd_image_packed_size(fxd_y4m_pixfmt(r.hdr.chroma), r.hdr.width,
                                               r.hdr.height) ||
        !memchr(r.hdr.extra, 0, sizeof r.hdr.extra))
        abort();
    check_roundtrip(&r.hdr);

    fb = r.frame_bytes;
    if (fb <= FRAME_BUF_MAX || fb <= size) {
        frame = malloc(fb);
        if (frame == NULL)
            abort();
        for (i = 0; i < FRAMES_MAX; i++) {
            st = fxd_y4m_read_frame(&r, frame);
            if (st != FXD_OK)
                break;
        }
        if (st != FXD_OK && st != FXD_E_EOF && st != FXD_E_TRUNCATED && st != FXD_E_PARSE)
            abort();
        if (r.frames != i || r.frames * (uint64_t)(fb + 6u) > size)
            abort();
        free(frame);
    }
    fclose(fp);
    free(copy);
    return 0;
}
