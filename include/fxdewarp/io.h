/*
 * fxdewarp/io.h - host I/O: whole files, PGM/PPM, PNG, Y4M streams.
 * Knows files and streams, no geometry. Returns fxd_status codes; errno is
 * left as the failing call set it for FXD_E_IO.
 */
#ifndef FXDEWARP_IO_H
#define FXDEWARP_IO_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "fxdewarp/image.h"
#include "fxdewarp/mapfile.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Whole files ------------------------------------------------------- */

/** Read a whole file ("-" = stdin) into a malloc'ed buffer aligned to
 *  FXD_MAP_ALIGN (free with free()). Refuses files above max_len (FXD_E_SIZE). */
int fxd_file_read(const char *path, size_t max_len, uint8_t **out, size_t *out_len);

/** Write `len` bytes to `path` atomically: into a temporary file beside the
 *  target (same directory), fsync'ed, then renamed over the target. On any
 *  failure the temporary file is removed and the target is untouched.
 *  path "-" writes to stdout (not atomic). */
int fxd_file_write_atomic(const char *path, const void *data, size_t len);

/** An atomic output file being written: open, write through `fp`, then
 *  commit (rename into place) or abort (remove). */
typedef struct fxd_atomic_file {
    FILE *fp;
    char *tmp_path;   /* NULL for stdout and a device, FIFO or socket (written directly) */
    char *path;
} fxd_atomic_file;

int fxd_atomic_open(fxd_atomic_file *af, const char *path);
int fxd_atomic_commit(fxd_atomic_file *af);  /* flush, fsync, close, rename */
void fxd_atomic_abort(fxd_atomic_file *af);  /* close and remove the temporary */

/* ---- Images: PGM (P5), PPM (P6), PNG ----------------------------------- */

/** A host image owning its pixels: packed rows, stride = width * channels. */
typedef struct fxd_host_image {
    fxd_pixfmt fmt;          /* GRAY8, RGB24 or RGBA */
    uint32_t width, height;
    uint8_t *data;           /* malloc'ed */
    size_t stride;
} fxd_host_image;

int fxd_host_image_alloc(fxd_host_image *img, fxd_pixfmt fmt, uint32_t w, uint32_t h);
void fxd_host_image_free(fxd_host_image *img);
fxd_image fxd_host_image_view(const fxd_host_image *img);

/** Parse a binary PGM (P5) or PPM (P6) with maxval 255 from memory
 *  (comments allowed in the header). FXD_E_PARSE on a malformed header,
 *  FXD_E_TRUNCATED on short pixel data, FXD_E_UNSUPPORTED on maxval != 255. */
int fxd_pnm_decode(const uint8_t *buf, size_t len, fxd_host_image *img);

/** Encode GRAY8 as P5 or RGB24 as P6 into a malloc'ed buffer. */
int fxd_pnm_encode(const fxd_image *img, uint8_t **out, size_t *out_len);

/** 1 when this build reads and writes PNG (libpng). */
int fxd_png_available(void);
int fxd_png_decode(const uint8_t *buf, size_t len, fxd_host_image *img);
int fxd_png_encode(const fxd_image *img, uint8_t **out, size_t *out_len);

/** Read an image file by content (PNG signature, else PNM). */
int fxd_image_load(const char *path, fxd_host_image *img);

/** Write an image file atomically, PNG if the path ends in ".png", else PNM. */
int fxd_image_save(const char *path, const fxd_image *img);

/* ---- Y4M streams ------------------------------------------------------- */

typedef enum fxd_y4m_chroma {
    FXD_Y4M_MONO = 0,       /* Cmono */
    FXD_Y4M_420JPEG = 1,    /* C420jpeg or C420 */
    FXD_Y4M_420MPEG2 = 2,   /* C420mpeg2 */
    FXD_Y4M_420PALDV = 3    /* C420paldv */
} fxd_y4m_chroma;

/** Stream header fields. Unknown tags are kept verbatim in `extra` and
 *  written back, so a pipe preserves them. */
typedef struct fxd_y4m_header {
    uint32_t width, height;
    uint32_t fps_num, fps_den;     /* F tag, 0:0 if absent */
    uint32_t aspect_num, aspect_den; /* A tag, 0:0 if absent */
    char interlace;                /* I tag: 'p', 't', 'b', 'm' or '?' (0 if absent) */
    fxd_y4m_chroma chroma;
    char extra[256];               /* other tags, space-separated, e.g. "XYSCSS=420JPEG" */
} fxd_y4m_header;

/** The map chroma siting a Y4M chroma tag needs (NONE for mono). */
fxd_chroma_siting fxd_y4m_siting(fxd_y4m_chroma c);
/** Pixel format frames are read into: GRAY8 for mono, I420 for 4:2:0. */
fxd_pixfmt fxd_y4m_pixfmt(fxd_y4m_chroma c);
const char *fxd_y4m_chroma_tag(fxd_y4m_chroma c); /* "mono", "420jpeg", ... */

typedef struct fxd_y4m_reader {
    FILE *fp;
    fxd_y4m_header hdr;
    size_t frame_bytes;
    uint64_t frames;          /* whole frames read so far */
} fxd_y4m_reader;

/** Read and parse the stream header. FXD_E_PARSE on a malformed header,
 *  FXD_E_UNSUPPORTED on a chroma mode other than mono / 4:2:0. */
int fxd_y4m_reader_open(fxd_y4m_reader *r, FILE *fp);

/** Read the next frame into `buf` (frame_bytes, packed planes).
 *  FXD_OK, FXD_E_EOF at a clean end, FXD_E_TRUNCATED if the stream ends
 *  inside a frame or its FRAME line, FXD_E_PARSE on a bad FRAME line. */
int fxd_y4m_read_frame(fxd_y4m_reader *r, uint8_t *buf);

typedef struct fxd_y4m_writer {
    FILE *fp;
    fxd_y4m_header hdr;
    size_t frame_bytes;
    uint64_t frames;
} fxd_y4m_writer;

int fxd_y4m_writer_open(fxd_y4m_writer *w, FILE *fp, const fxd_y4m_header *hdr);
/** Write one frame of packed planes (frame_bytes). FXD_E_IO on failure. */
int fxd_y4m_write_frame(fxd_y4m_writer *w, const uint8_t *buf);

/* ---- Maps as C source (firmware) ---------------------------------------- */

/**
 * A map file as C source, for a firmware that keeps its map in flash
 * (docs/firmware.md). The text holds a header comment (size, the map's
 * dimensions, entry formats and provenance text, how to use it),
 * `#include <stddef.h>` and `<stdint.h>`, and
 *
 *   const uint8_t NAME[len] __attribute__((aligned(FXD_MAP_ALIGN))) = { ... };
 *   const size_t NAME_len = len;
 *
 * with _Alignas (C11) and __declspec(align) (MSVC) alternatives under #if,
 * and a note for compilers that have neither (C99 cannot align an object).
 * The bytes are checked with fxd_map_open() first (from an aligned copy if
 * `map` is not aligned), so only a map the core accepts is emitted.
 * @param name  C identifier of the array: [A-Za-z_][A-Za-z0-9_]*, not a C
 *              keyword, not reserved (no leading "__" or "_" + capital)
 * @param out   receives the malloc'ed, NUL-terminated text (free() it)
 * @param out_len  its length, the NUL not counted
 * @return FXD_OK; FXD_E_ARG (NULL, len 0, invalid name), FXD_E_SIZE (len
 *         above 2^32 - 1), the FXD_E_MAP_* code of a map fxd_map_open()
 *         refuses, FXD_E_NOMEM, FXD_E_OVERFLOW. On failure *out is NULL.
 */
int fxd_map_emit_c(const char *name, const uint8_t *map, size_t len, char **out,
                   size_t *out_len);

#ifdef __cplusplus
}
#endif

#endif /* FXDEWARP_IO_H */
