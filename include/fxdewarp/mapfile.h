/*
 * fxdewarp/mapfile.h - the map file format (v1) and its in-place reader.
 *
 * docs/mapfile.md specifies the format byte by byte. In short: a 64-byte
 * little-endian header, a table of 32-byte section descriptors, and the
 * sections, each starting at a multiple of FXD_MAP_SECTION_ALIGN bytes.
 *
 * fxd_map_open() validates a map where it lies (flash, mmap, a buffer) and
 * fills an fxd_map handle that points into that buffer: no copy, no
 * allocation. The buffer must stay valid and unchanged while the handle is
 * used. Every field and every entry is checked once, there; the kernels
 * then trust the handle.
 */
#ifndef FXDEWARP_MAPFILE_H
#define FXDEWARP_MAPFILE_H

#include <stddef.h>
#include <stdint.h>

#include "fxdewarp/config.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Format constants ------------------------------------------------- */

#define FXD_MAP_MAGIC_0 0x89u /* bytes 0..7: 89 'F' 'X' 'D' 'M' 'A' 'P' 0A */
#define FXD_MAP_MAGIC "\x89" "FXDMAP\n"
#define FXD_MAP_MAGIC_LEN 8u
#define FXD_MAP_VERSION_MAJOR 1u
#define FXD_MAP_VERSION_MINOR 0u      /* files with dense sections only (v1.0) */
#define FXD_MAP_VERSION_MINOR_MESH 1u /* files with MESH and SPANS sections (v1.1) */
#define FXD_MAP_HEADER_SIZE 64u
#define FXD_MAP_SECTION_ENTRY_SIZE 32u
#define FXD_MAP_SECTION_ALIGN 16u

/* Header field offsets (all little-endian) */
#define FXD_MAP_OFF_MAGIC 0u          /* 8 bytes */
#define FXD_MAP_OFF_VMAJOR 8u         /* u16 */
#define FXD_MAP_OFF_VMINOR 10u        /* u16 */
#define FXD_MAP_OFF_HSIZE 12u         /* u32, = 64 */
#define FXD_MAP_OFF_FSIZE 16u         /* u32, total file size */
#define FXD_MAP_OFF_OUT_W 20u         /* u32 */
#define FXD_MAP_OFF_OUT_H 24u         /* u32 */
#define FXD_MAP_OFF_SRC_W 28u         /* u32 */
#define FXD_MAP_OFF_SRC_H 32u         /* u32 */
#define FXD_MAP_OFF_NSECT 36u         /* u32 */
#define FXD_MAP_OFF_SECT_OFF 40u      /* u32, = 64 in v1 writers */
#define FXD_MAP_OFF_SITING 44u        /* u8, fxd_chroma_siting */
#define FXD_MAP_OFF_RESERVED0 45u     /* 3 bytes, 0 */
#define FXD_MAP_OFF_FLAGS 48u         /* u32, 0 in v1 */
#define FXD_MAP_OFF_PAYLOAD_CRC 52u   /* u32, CRC-32 of bytes [64, file size) */
#define FXD_MAP_OFF_RESERVED1 56u     /* u32, 0 */
#define FXD_MAP_OFF_HEADER_CRC 60u    /* u32, CRC-32 of bytes [0, 60) */

/* Section descriptor field offsets, relative to the descriptor */
#define FXD_MAP_SOFF_TYPE 0u      /* u32, fxd_map_section_type */
#define FXD_MAP_SOFF_PLANE 4u     /* u16, fxd_map_plane_id */
#define FXD_MAP_SOFF_FLAGS 6u     /* u16, FXD_MAP_SECT_CRITICAL */
#define FXD_MAP_SOFF_OFFSET 8u    /* u32, from the start of the file */
#define FXD_MAP_SOFF_SIZE 12u     /* u32, bytes */
#define FXD_MAP_SOFF_WIDTH 16u    /* u32, entries per row (map sections) */
#define FXD_MAP_SOFF_HEIGHT 20u   /* u32, rows (map sections) */
#define FXD_MAP_SOFF_FRAC 24u     /* u8, fraction bits F of coordinates */
#define FXD_MAP_SOFF_WBITS 25u    /* u8, weight bits n (weights kind), else 0 */
#define FXD_MAP_SOFF_STEP 25u     /* u8, MESH sections: s, a vertex every 2^s pixels */
#define FXD_MAP_SOFF_EFMT 26u     /* u8, fxd_map_entry_format */
#define FXD_MAP_SOFF_ESIZE 27u    /* u8, bytes per entry */
#define FXD_MAP_SOFF_RESERVED 28u /* u32, 0 */

#define FXD_MAP_SECT_CRITICAL 0x0001u /* a reader that does not know the type must refuse the map */

typedef enum fxd_map_section_type {
    FXD_SECT_TEXT = 1,     /* provenance: UTF-8 "key: value" lines (not critical) */
    FXD_SECT_COORD = 2,    /* dense coordinate map (critical) */
    FXD_SECT_WEIGHTS = 3,  /* dense stored-weights map (critical) */
    FXD_SECT_MESH = 4,     /* v1.1: vertex grid, a vertex every 2^s pixels (critical) */
    FXD_SECT_SPANS = 5,    /* v1.1: valid pixels of each row of a mesh plane (critical) */
    FXD_SECT_TILES = 6     /* tile plan: per output tile, the source rectangle it reads
                              (not critical: a reader that predates it remaps whole frames) */
} fxd_map_section_type;

typedef enum fxd_map_plane_id {
    FXD_PLANE_FULL = 0,    /* luma, gray or RGB: the full-resolution plane */
    FXD_PLANE_CHROMA = 1,  /* 4:2:0 chroma planes: ceil(W/2) x ceil(H/2) */
    FXD_PLANE_CHROMA422 = 2 /* 4:2:2 chroma planes: ceil(W/2) x H (siting FXD_SITING_422) */
} fxd_map_plane_id;

typedef enum fxd_map_entry_format {
    FXD_EFMT_COORD_U16 = 1, /* 4 bytes: u16 x, u16 y, unsigned Q(16-F).F; invalid: both 0xFFFF */
    FXD_EFMT_COORD_U24 = 2, /* 6 bytes: u24 x, u24 y, unsigned Q(24-F).F; invalid: both 0xFFFFFF */
    FXD_EFMT_WEIGHTS_U16 = 3, /* 12 bytes: u16 x0, u16 y0, u16 w00, w01, w10, w11 (sum 2^n);
                                 invalid: x0 = y0 = 0xFFFF and all weights 0 */
    FXD_EFMT_VERTEX_S16 = 4,  /* MESH, 4 bytes: s16 x, s16 y, signed Q.F, two's complement */
    FXD_EFMT_VERTEX_S24 = 5,  /* MESH, 6 bytes: s24 x, s24 y, signed Q.F, two's complement */
    FXD_EFMT_SPAN_U32 = 6,    /* SPANS, 4 bytes a row entry or list entry (docs/mapfile.md) */
    FXD_EFMT_RECT_U16 = 7     /* TILES, 8 bytes: u16 x, y, w, h of a source rectangle */
} fxd_map_entry_format;

/** Chroma sample siting of 4:2:0 maps, as the Y4M tags name it. */
typedef enum fxd_chroma_siting {
    FXD_SITING_NONE = 0,    /* no chroma section */
    FXD_SITING_CENTER = 1,  /* C420jpeg: chroma between the four luma samples */
    FXD_SITING_LEFT = 2,    /* C420mpeg2: co-sited with even luma columns, between rows */
    FXD_SITING_TOPLEFT = 3, /* C420paldv: co-sited with even luma columns and rows */
    /* 4:2:2 (bit 4 set: chroma on every row; low bits: the horizontal
     * siting, LEFT): co-sited with even luma columns, a chroma plane id
     * FXD_PLANE_CHROMA422 of ceil(W/2) x H entries (Y4M C422) */
    FXD_SITING_422 = 0x12
} fxd_chroma_siting;

/** 1 for FXD_SITING_422 (a 4:2:2 chroma plane), 0 otherwise. */
#define FXD_SITING_IS_422(s) ((unsigned)(s) == (unsigned)FXD_SITING_422)

#define FXD_FRAC_MIN 5u
#define FXD_FRAC_MAX 8u

/* Mesh maps (v1.1, docs/mapfile.md "Mesh maps"): a vertex every 2^s output
 * pixels, s in [FXD_MESH_STEP_MIN, FXD_MESH_STEP_MAX]; vertices are signed
 * Q.F source positions within +-2^FXD_MESH_RANGE_BITS pixels:
 * -2^(15+F) <= v <= 2^(15+F) - 1. */
#define FXD_MESH_STEP_MIN 2u
#define FXD_MESH_STEP_MAX 6u
#define FXD_MESH_RANGE_BITS 15u

/* SPANS entries (u32). A row entry with FXD_SPAN_MULTI clear holds the
 * row's only span: x0 in bits 0..15, x1 in bits 16..30 (x0 = x1 = 0: no
 * valid pixel). With FXD_SPAN_MULTI set, bits 0..30 index the row's first
 * entry in the span list; list entries hold x0 and x1 the same way and
 * FXD_SPAN_LAST marks the row's last span. */
#define FXD_SPAN_MULTI 0x80000000u
#define FXD_SPAN_LAST 0x80000000u

/* TILES sections: an 8-byte head (u16 tile_w, tile_h, max_w, max_h: the
 * output tile size and the largest source rectangle), then tiles_x *
 * tiles_y rectangles in raster order (docs/mapfile.md, "Tile plans"). */
#define FXD_TILES_HEAD_SIZE 8u

/* ---- The validated handle ---------------------------------------------- */

/** One map plane inside a validated map. `entries` points into the
 *  map buffer; row r starts at entries + r * row_bytes. A dense plane has
 *  width x height entries; a mesh plane (type FXD_SECT_MESH) has
 *  grid_height rows of grid_width vertices there (entry_format
 *  FXD_EFMT_VERTEX_*, frac_bits F of vertices and positions alike), and
 *  its valid pixels in `spans`. */
typedef struct fxd_map_plane {
    uint32_t type;          /* FXD_SECT_COORD, _WEIGHTS or _MESH; 0 when absent */
    uint32_t width, height; /* output plane size (entries) */
    uint32_t src_width, src_height; /* the source plane it reads */
    uint8_t frac_bits;      /* F */
    uint8_t weight_bits;    /* n (weights kind) */
    uint8_t entry_format;   /* fxd_map_entry_format */
    uint8_t entry_size;     /* bytes */
    size_t row_bytes;
    const uint8_t *entries;
    /* Mesh planes only (0 / NULL otherwise) */
    uint8_t mesh_step;      /* s: vertex (i, j) is output pixel (i * 2^s, j * 2^s) */
    uint32_t grid_width, grid_height; /* ceil(width / 2^s) + 1, ceil(height / 2^s) + 1 */
    const uint8_t *spans;   /* SPANS row table: height u32 row entries */
    const uint8_t *span_list; /* SPANS list: span_list_len u32 entries (rows of 2+ spans) */
    uint32_t span_list_len;
    /* Tile plan (TILES section; tiles NULL when there is none) */
    const uint8_t *tiles;   /* tiles_x * tiles_y rectangles (FXD_EFMT_RECT_U16) */
    uint32_t tile_w, tile_h; /* output tile size; the last column and row may be smaller */
    uint32_t tiles_x, tiles_y; /* ceil(width / tile_w), ceil(height / tile_h) */
    uint32_t tile_max_w, tile_max_h; /* the largest source rectangle: what a tile buffer holds */
} fxd_map_plane;

/** A map validated in place. Plain struct: read its fields freely, but
 *  create it only with fxd_map_open(). */
typedef struct fxd_map {
    const uint8_t *base;    /* the buffer given to fxd_map_open */
    size_t size;            /* the file size declared by the header */
    uint16_t version_major, version_minor;
    uint32_t out_width, out_height;
    uint32_t src_width, src_height;
    uint8_t chroma_siting;  /* fxd_chroma_siting */
    uint32_t section_count;
    uint32_t section_table; /* offset of the section table */
    fxd_map_plane full;     /* plane 0 (always present) */
    fxd_map_plane chroma;   /* 4:2:0 chroma, or 4:2:2 with FXD_SITING_422 (type 0 when absent) */
    const char *text;       /* provenance text, NOT NUL-terminated; NULL if none */
    size_t text_len;
} fxd_map;

/** A section descriptor as stored in the table. */
typedef struct fxd_map_section {
    uint32_t type;
    uint16_t plane, flags;
    uint32_t offset, size;
    uint32_t width, height;
    uint8_t frac_bits, weight_bits, entry_format, entry_size;
} fxd_map_section;

/**
 * Validate a map file in place and fill `map`.
 * @param map  handle to fill (caller-owned); zeroed on failure
 * @param buf  the map bytes, aligned to FXD_MAP_ALIGN; read-only is fine
 * @param len  bytes available at buf; may exceed the file size (a flash
 *             partition), never fall short of it
 * Checks, in the order of the numbered steps of docs/mapfile.md
 * ("Validation"): length, magic, version, header CRC, header fields,
 * declared size, payload CRC, dimensions, section table, each section
 * (bounds, flags, plane, parameters, then every map entry: bounds, invalid
 * markers, weight sums; every mesh vertex: range; every span: range,
 * order, list offsets), the planes present, and every tile plan (each
 * tile's valid pixels read inside its rectangle: fxdewarp/tile.h).
 * @return FXD_OK or the distinct FXD_E_* code of the first failing step.
 */
int fxd_map_open(fxd_map *map, const void *buf, size_t len);

/** Read section descriptor `i` of a validated map. FXD_E_ARG if i is out of range. */
int fxd_map_section_get(const fxd_map *map, uint32_t i, fxd_map_section *out);

/** Bytes per entry of an entry format (0 if unknown). */
unsigned fxd_map_entry_size(unsigned entry_format);

/** CRC-32 (ISO-HDLC: reflected, polynomial 0xEDB88320, init and xorout
 *  0xFFFFFFFF, as zlib's crc32). Chain calls by passing the last result as
 *  `crc`; start with 0. */
uint32_t fxd_crc32(uint32_t crc, const void *data, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* FXDEWARP_MAPFILE_H */
