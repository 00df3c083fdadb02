/*
 * fxdewarp/mapwrite.h - writing map files (docs/mapfile.md): the writer
 * beside the reader (fxdewarp/mapfile.h), integer-only and freestanding
 * like it, so the format lives in one place of the core.
 *
 * The caller owns every byte: a writer is a plain struct (about 4 KiB on
 * a 64-bit host, FXD_MAX_SECTIONS descriptors), the file goes into the
 * caller's buffer, and nothing is allocated. Two passes:
 *
 *   1. Describe. fxd_mapw_init() with the frame, then one fxd_mapw_add_*()
 *      per section, in file order (section i is the i-th one added). Each
 *      checks its section as fxd_map_open() will; fxd_mapw_size() checks
 *      that the sections make a map (a plane-0 map, the chroma map the
 *      siting needs, SPANS beside every MESH, tile plans paired) and says
 *      how many bytes the file takes.
 *   2. Write. fxd_mapw_write() into a buffer of that many bytes, aligned to
 *      FXD_MAP_ALIGN: header, section table, every payload the writer was
 *      given (vertices, spans, rectangles, text, copied sections), zero
 *      padding. The entries of dense sections (COORD, WEIGHTS) are the
 *      caller's to fill then, fxd_map_put_entry() into
 *      fxd_mapw_payload(); fxd_mapw_finish() stores the CRCs last.
 *
 * The writer keeps pointers to what the add calls were given (vertices,
 * spans, rectangles, text, payloads) until fxd_mapw_write(): they must stay
 * valid and unchanged until then. What it cannot check without reading
 * the map back (dense entries, a tile plan's coverage) fxd_map_open() of
 * the finished file does.
 *
 * Errors: FXD_E_ARG (NULL, a parameter outside the format, a section that
 * does not fit the frame or the other sections, a call out of order),
 * FXD_E_OVERFLOW (a section beyond FXD_MAX_SECTIONS, a file of 4 GiB or
 * more), FXD_E_ALIGN and FXD_E_SIZE (fxd_mapw_write: the buffer). A failed
 * add changes nothing.
 */
#ifndef FXDEWARP_MAPWRITE_H
#define FXDEWARP_MAPWRITE_H

#include <stddef.h>
#include <stdint.h>

#include "fxdewarp/mapfile.h"
#include "fxdewarp/tile.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Where a section's payload comes from (fxd_map_writer_section.source). */
typedef enum fxd_mapw_source {
    FXD_MAPW_CALLER = 0, /* dense entries: the caller fills them after fxd_mapw_write */
    FXD_MAPW_VERTICES,   /* MESH: int32_t (x, y) pairs, encoded as s16 or s24 */
    FXD_MAPW_SPANS,      /* SPANS: row entries and span list, encoded from span pairs */
    FXD_MAPW_RECTS,      /* TILES: the head, then one fxd_rect a tile as u16 */
    FXD_MAPW_BYTES       /* TEXT and copied sections: the bytes as given */
} fxd_mapw_source;

/** One section being written. Read it freely; fxd_mapw_add_*() fill it. */
typedef struct fxd_map_writer_section {
    fxd_map_section desc;   /* the descriptor as stored (offset: set by the layout) */
    fxd_mapw_source source;
    const void *data;       /* vertices, span pairs, rectangles or bytes; NULL for CALLER */
    const uint32_t *counts; /* SPANS: spans per row (NULL: one span [0, w) a row) */
    uint32_t head[4];       /* TILES: tile_w, tile_h, max_w, max_h */
} fxd_map_writer_section;

/** A map file being written (see above). Create it with fxd_mapw_init(). */
typedef struct fxd_map_writer {
    uint16_t version_minor; /* 0 (FXD_MAP_VERSION_MINOR); 1 once a MESH or SPANS section
                               is added; a caller copying a map may set its minor */
    uint32_t out_width, out_height, src_width, src_height;
    uint8_t chroma_siting;  /* fxd_chroma_siting */
    uint32_t section_count;
    fxd_map_writer_section sect[FXD_MAX_SECTIONS];
    size_t size;            /* the file size, once fxd_mapw_size or fxd_mapw_write ran */
    uint8_t *buf;           /* the buffer given to fxd_mapw_write (NULL before) */
} fxd_map_writer;

/**
 * Start a map of out_w x out_h output pixels reading src_w x src_h, with a
 * chroma plane as `siting` says (FXD_SITING_NONE: none; 1 ... 3: 4:2:0,
 * plane 1 of ceil(W/2) x ceil(H/2); FXD_SITING_422: plane 2 of
 * ceil(W/2) x H).
 * @return FXD_OK; FXD_E_ARG (w NULL, an output side outside 1 ... FXD_MAX_DIM,
 *         a source side outside 2 ... FXD_MAX_DIM, an unknown siting, a source
 *         chroma plane below 2 x 2)
 */
int fxd_mapw_init(fxd_map_writer *w, uint32_t out_w, uint32_t out_h, uint32_t src_w,
                  uint32_t src_h, unsigned siting);

/**
 * Add a dense map section for `plane` (FXD_PLANE_FULL or the siting's
 * chroma plane), CRITICAL: COORD for FXD_EFMT_COORD_U16 / _U24 (F 5 ... 8),
 * WEIGHTS for FXD_EFMT_WEIGHTS_U16 (F 5 ... 7, n = 2F). Its entries are
 * written after fxd_mapw_write(), with fxd_map_put_entry().
 * @return FXD_OK; FXD_E_ARG (plane, format, F, a COORD format whose
 *         invalid marker a valid position of the source plane would reach:
 *         (n - 1) * 2^F above 0xFFFF for U16); FXD_E_OVERFLOW
 */
int fxd_mapw_add_dense(fxd_map_writer *w, unsigned plane, unsigned entry_format,
                       unsigned frac_bits);

/**
 * Add a MESH section for `plane`, CRITICAL: a vertex every 2^step output
 * pixels (step 2 ... 6), signed Q.F vertices (F 5 ... 8) in vertex_format
 * FXD_EFMT_VERTEX_S16 or _S24. `vertices` holds grid_h rows of grid_w (x, y)
 * pairs, grid_w = ceil(w / 2^step) + 1 and grid_h = ceil(h / 2^step) + 1
 * for the plane's w x h pixels; each within -2^(15+F) ... 2^(15+F) - 1 and,
 * for S16, within -32768 ... 32767. Sets version_minor to 1 at least.
 * @return FXD_OK; FXD_E_ARG (plane, F, step, format, vertices NULL or out of
 *         range, a source plane the core's COORD_U24 chunks cannot address);
 *         FXD_E_OVERFLOW
 */
int fxd_mapw_add_mesh(fxd_map_writer *w, unsigned plane, unsigned frac_bits, unsigned step,
                      unsigned vertex_format, const int32_t *vertices);

/**
 * Add a SPANS section for `plane`, CRITICAL: the valid pixels of each of
 * the plane's h rows. span_count[y] spans for row y, taken in row order
 * from `spans` as half-open [x0, x1) pairs, sorted, 0 <= x0 < x1 <= w, not
 * overlapping; touching ones are merged. span_count NULL: every pixel is
 * valid (one span [0, w) a row; spans unused). Sets version_minor to 1 at
 * least.
 * @return FXD_OK; FXD_E_ARG (plane, a span empty, out of its row, unsorted
 *         or overlapping, spans NULL with spans to read); FXD_E_OVERFLOW
 */
int fxd_mapw_add_spans(fxd_map_writer *w, unsigned plane, const uint32_t *span_count,
                       const uint32_t *spans);

/**
 * Add a TEXT section, not critical: `len` bytes of provenance text ("key:
 * value" lines), no byte below 0x20 but tab and newline, no NUL. At most
 * one a map.
 * @return FXD_OK; FXD_E_ARG (text NULL with len > 0, a control byte);
 *         FXD_E_OVERFLOW (also len of 4 GiB or more)
 */
int fxd_mapw_add_text(fxd_map_writer *w, const char *text, size_t len);

/**
 * Add a TILES section (a tile plan, not critical) for `plane`: output
 * tiles of tile_w x tile_h pixels of the plane (1 ... its width, height),
 * tiles_x = ceil(w / tile_w) by tiles_y = ceil(h / tile_h) of them, and
 * rects[t] the source rectangle tile t (raster order) reads: all zero for
 * a tile without a valid pixel, else at least 2 x 2 and inside the source
 * plane. max_w and max_h are computed. The plan's plane needs a map, and
 * with a chroma map both planes need a plan, the chroma tile the luma one
 * subsampled like the chroma plane (fxd_mapw_size checks). Whether each
 * tile's rectangle covers what it reads, fxd_map_open() checks.
 * @return FXD_OK; FXD_E_ARG (plane, tile size, rects NULL, a rectangle
 *         malformed or outside the source plane); FXD_E_OVERFLOW
 */
int fxd_mapw_add_tiles(fxd_map_writer *w, unsigned plane, uint32_t tile_w, uint32_t tile_h,
                       const fxd_rect *rects);

/**
 * Add a section as it is, from another map (fxd_map_section_get and the
 * bytes at its offset): its descriptor but the offset, and desc->size bytes
 * of payload copied. Only the flags are checked (bits other than
 * FXD_MAP_SECT_CRITICAL: FXD_E_ARG); the rules between sections
 * (fxd_mapw_size) and fxd_map_open() of the result check the rest.
 * @return FXD_OK; FXD_E_ARG (NULL, a flag); FXD_E_OVERFLOW
 */
int fxd_mapw_add_section(fxd_map_writer *w, const fxd_map_section *desc, const void *payload);

/**
 * Check the sections as a whole and lay the file out: the table at 64,
 * each section at the next multiple of FXD_MAP_SECTION_ALIGN after the
 * previous one, the file padded to a multiple too.
 * @param size  receives the file size in bytes (also in w->size)
 * @return FXD_OK; FXD_E_ARG (no plane-0 map, a chroma map without a siting
 *         or a siting without one, two maps or two SPANS for a plane, two
 *         TEXT or two plans for a plane, a MESH without SPANS or SPANS
 *         without a MESH, a plan for a plane without a map, plans not
 *         paired); FXD_E_OVERFLOW (4 GiB or more, or above SIZE_MAX)
 */
int fxd_mapw_size(fxd_map_writer *w, size_t *size);

/**
 * Write the file into buf: everything but the dense entries (left zero:
 * the caller's) and the two CRCs (fxd_mapw_finish). `buf` stays the
 * writer's until fxd_mapw_finish.
 * @param buf  aligned to FXD_MAP_ALIGN, at least the fxd_mapw_size bytes
 * @param cap  bytes at buf
 * @return FXD_OK; fxd_mapw_size's errors; FXD_E_ARG (NULL); FXD_E_ALIGN;
 *         FXD_E_SIZE (cap below the file size)
 */
int fxd_mapw_write(fxd_map_writer *w, void *buf, size_t cap);

/** Where section `index`'s payload starts in the buffer given to
 *  fxd_mapw_write (row r of a dense section at + r * width * entry_size);
 *  NULL before fxd_mapw_write or for an index out of range. */
uint8_t *fxd_mapw_payload(const fxd_map_writer *w, uint32_t index);

/**
 * Seal the file: payload_crc, then header_crc (docs/mapfile.md). Call it
 * last, after the dense entries are in.
 * @return FXD_OK; FXD_E_ARG (NULL, or fxd_mapw_write has not run)
 */
int fxd_mapw_finish(fxd_map_writer *w);

/**
 * Encode one dense entry at `entry` in entry_format (FXD_EFMT_COORD_U16,
 * _U24 or _WEIGHTS_U16) with F = frac_bits: the source position (qx, qy)
 * in Q.F when `valid`, else the invalid marker. WEIGHTS entries get the
 * top-left neighbour (qx >> F, qy >> F) and the exact products of the
 * per-axis weights, w00 = (2^F - fx)(2^F - fy) ... w11 = fx fy, Q0.2F (so
 * a WEIGHTS map gives the bytes of the COORD map at the same F). A valid
 * position must be one the format holds for the plane, at most
 * (n - 1) * 2^F - 1 per axis: fxd_map_open() refuses the map otherwise.
 */
void fxd_map_put_entry(uint8_t *entry, unsigned entry_format, unsigned frac_bits, int valid,
                       uint32_t qx, uint32_t qy);

#ifdef __cplusplus
}
#endif

#endif /* FXDEWARP_MAPWRITE_H */
