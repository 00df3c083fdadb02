/*
 * fxdewarp/status.h - the one status enum of the library.
 *
 * Every function that can fail returns an fxd_status: FXD_OK (0) or a
 * negative code that names the failure. There is no global error state.
 * The values are part of the ABI and never renumbered; new codes are added
 * at free numbers. docs/errors.md lists what triggers each one.
 */
#ifndef FXDEWARP_STATUS_H
#define FXDEWARP_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum fxd_status {
    FXD_OK = 0,

    /* Arguments and images (-1 .. -9) */
    FXD_E_ARG = -1,          /* NULL pointer, empty or reversed row band, bad option */
    FXD_E_SIZE = -2,         /* image size does not match the map */
    FXD_E_FORMAT = -3,       /* pixel format unknown, or not served by this map */
    FXD_E_ALIGN = -4,        /* map buffer not aligned to FXD_MAP_ALIGN */
    FXD_E_STRIDE = -5,       /* stride smaller than a row, or planes overlapping */
    FXD_E_OVERFLOW = -6,     /* a size computation would overflow */

    /* Map file validation (-10 .. -39), one code per failure */
    FXD_E_MAP_TRUNCATED = -10,      /* buffer shorter than the header or the declared file size */
    FXD_E_MAP_MAGIC = -11,          /* not a map file */
    FXD_E_MAP_VERSION = -12,        /* major version not supported */
    FXD_E_MAP_HEADER = -13,         /* header size, reserved byte or flag invalid */
    FXD_E_MAP_HEADER_CRC = -14,     /* header checksum mismatch */
    FXD_E_MAP_CRC = -15,            /* payload checksum mismatch */
    FXD_E_MAP_DIMS = -16,           /* a width or height is 0, too small or above FXD_MAX_DIM */
    FXD_E_MAP_SECTION_TABLE = -17,  /* section count or table offset out of range */
    FXD_E_MAP_SECTION_BOUNDS = -18, /* section outside the file, misaligned, overlapping or out of order */
    FXD_E_MAP_SECTION_UNKNOWN = -19,/* a critical section of a type this reader does not know */
    FXD_E_MAP_SECTION_PARAM = -20,  /* section fraction bits, entry format, size or dimensions invalid */
    FXD_E_MAP_SECTION_DUP = -21,    /* two map sections for the same plane */
    FXD_E_MAP_NO_LUMA = -22,        /* no map section for the full-resolution plane */
    FXD_E_MAP_CHROMA = -23,         /* chroma siting and chroma section disagree */
    FXD_E_MAP_BOUNDS = -24,         /* an entry's 2x2 neighbourhood leaves the source plane */
    FXD_E_MAP_WEIGHTS = -25,        /* stored weights do not sum to 2^weight_bits */
    FXD_E_MAP_ENTRY = -26,          /* malformed invalid marker (partial all-ones entry) */
    FXD_E_MAP_TEXT = -27,           /* provenance text holds a NUL or control byte */
    FXD_E_MAP_MESH_STEP = -28,      /* mesh grid step s outside 2..6 */
    FXD_E_MAP_MESH_GRID = -29,      /* mesh grid is not ceil(w/2^s)+1 x ceil(h/2^s)+1 vertices, or its size differs */
    FXD_E_MAP_MESH_VERTEX = -30,    /* a mesh vertex beyond +-2^15 pixels (its arithmetic would leave 32 bits) */
    FXD_E_MAP_SPAN_RANGE = -31,     /* a valid span is empty, reversed or leaves its row */
    FXD_E_MAP_SPAN_ORDER = -32,     /* the spans of a row are unsorted, overlapping or touching */
    FXD_E_MAP_SPAN_INDEX = -33,     /* span list offsets inconsistent (gap, overlap, overrun, a 1-span list) */
    FXD_E_MAP_MESH_SPANS = -34,     /* a mesh plane without its SPANS section, or SPANS without a mesh */
    FXD_E_MAP_TILES_PARAM = -35,    /* a tile plan's tile size, grid, size or plane pairing invalid */
    FXD_E_MAP_TILES_RECT = -36,     /* a tile's source rectangle malformed or outside the source plane */
    FXD_E_MAP_TILES_COVER = -37,    /* a tile reads outside its source rectangle */
    FXD_E_MAP_CHROMA_PLANE = -38,   /* chroma plane id does not match the header siting (4:2:0 vs 4:2:2) */

    /* Host layers: model, I/O, tools (-40 .. -69) */
    FXD_E_NOMEM = -40,       /* allocation failed (host layers only; the core never allocates) */
    FXD_E_IO = -41,          /* read, write, rename or close failed (see errno) */
    FXD_E_PARSE = -42,       /* malformed image, stream or text file */
    FXD_E_EOF = -43,         /* end of stream (not an error for a loop that reads frames) */
    FXD_E_TRUNCATED = -44,   /* stream or file ends inside a frame or a header */
    FXD_E_UNSUPPORTED = -45, /* valid input using a feature this build does not support */
    FXD_E_MODEL = -46,       /* lens or view parameters outside their domain */
    FXD_E_SITING = -47,      /* stream chroma siting differs from the map's */
    FXD_E_WINDOW = -48       /* a source window lacks rows the output band reads */
} fxd_status;

/** Short, constant, human-readable text for a status (never NULL). */
const char *fxd_status_str(int status);

/** Library version string, "MAJOR.MINOR.PATCH". */
const char *fxd_version(void);

#ifdef __cplusplus
}
#endif

#endif /* FXDEWARP_STATUS_H */
