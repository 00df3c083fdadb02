/*
 * status.c - status texts and the version.
 */
#include "fxdewarp/config.h"
#include "fxdewarp/status.h"

/* The texts of statuses 0, -1, -2, ... in order, each NUL-terminated; an
 * empty one for a value no status has. One block of bytes: no pointer
 * table, no padding between the texts. HOST(): a status only the host
 * layers (src/io, src/model) return, whose text a build without them
 * leaves out (FXD_HOST_TEXTS, config.h). */
#if FXD_HOST_TEXTS
#define HOST(text) text
#else
#define HOST(text) ""
#endif
/* MESH(), TILES(), P422(), SLICE(): the statuses only a feature returns,
 * whose texts a build without it (config.h) leaves out. */
#if FXD_NO_MESH
#define MESH(text) ""
#else
#define MESH(text) text
#endif
#if FXD_NO_TILES
#define TILES(text) ""
#else
#define TILES(text) text
#endif
#if FXD_NO_422
#define P422(text) ""
#else
#define P422(text) text
#endif
#if FXD_NO_SLICE
#define SLICE(text) ""
#else
#define SLICE(text) text
#endif
static const char texts[] =
    "ok\0" /* FXD_OK */
    "invalid argument\0" /* FXD_E_ARG */
    "image size does not match the map\0" /* FXD_E_SIZE */
    "pixel format not served by this map\0" /* FXD_E_FORMAT */
    "map buffer misaligned\0" /* FXD_E_ALIGN */
    "stride smaller than a row\0" /* FXD_E_STRIDE */
    "size computation overflows\0" /* FXD_E_OVERFLOW */
    "\0" /* -7: unused */
    "\0" /* -8: unused */
    "\0" /* -9: unused */
    "map truncated\0" /* FXD_E_MAP_TRUNCATED */
    "not a map file (bad magic)\0" /* FXD_E_MAP_MAGIC */
    "map version not supported\0" /* FXD_E_MAP_VERSION */
    "map header field invalid\0" /* FXD_E_MAP_HEADER */
    "map header checksum mismatch\0" /* FXD_E_MAP_HEADER_CRC */
    "map payload checksum mismatch\0" /* FXD_E_MAP_CRC */
    "map dimensions out of range\0" /* FXD_E_MAP_DIMS */
    "map section table out of range\0" /* FXD_E_MAP_SECTION_TABLE */
    "map section outside the file, misaligned or overlapping\0" /* FXD_E_MAP_SECTION_BOUNDS */
    "map has an unknown critical section\0" /* FXD_E_MAP_SECTION_UNKNOWN */
    "map section parameters invalid\0" /* FXD_E_MAP_SECTION_PARAM */
    "map has two sections for one plane\0" /* FXD_E_MAP_SECTION_DUP */
    "map has no full-resolution plane\0" /* FXD_E_MAP_NO_LUMA */
    "map chroma siting and chroma section disagree\0" /* FXD_E_MAP_CHROMA */
    "map entry reads outside the source\0" /* FXD_E_MAP_BOUNDS */
    "map weights do not sum to 2^n\0" /* FXD_E_MAP_WEIGHTS */
    "map entry has a malformed invalid marker\0" /* FXD_E_MAP_ENTRY */
    "map provenance text malformed\0" /* FXD_E_MAP_TEXT */
    MESH("map mesh grid step out of range") "\0" /* FXD_E_MAP_MESH_STEP */
    MESH("map mesh grid does not cover the plane") "\0" /* FXD_E_MAP_MESH_GRID */
    MESH("map mesh vertex out of range") "\0" /* FXD_E_MAP_MESH_VERTEX */
    MESH("map span empty or outside its row") "\0" /* FXD_E_MAP_SPAN_RANGE */
    MESH("map spans of a row unsorted or overlapping") "\0" /* FXD_E_MAP_SPAN_ORDER */
    MESH("map span list offsets inconsistent") "\0" /* FXD_E_MAP_SPAN_INDEX */
    MESH("map mesh and spans sections do not pair up") "\0" /* FXD_E_MAP_MESH_SPANS */
    TILES("map tile plan parameters invalid") "\0" /* FXD_E_MAP_TILES_PARAM */
    TILES("map tile source rectangle outside the source") "\0" /* FXD_E_MAP_TILES_RECT */
    TILES("map tile reads outside its source rectangle") "\0" /* FXD_E_MAP_TILES_COVER */
    P422("map chroma plane layout (4:2:0 or 4:2:2) differs from its siting") "\0" /* FXD_E_MAP_CHROMA_PLANE */
    "\0" /* -39: unused */
    HOST("out of memory") "\0" /* FXD_E_NOMEM */
    HOST("I/O error") "\0" /* FXD_E_IO */
    HOST("malformed input") "\0" /* FXD_E_PARSE */
    HOST("end of stream") "\0" /* FXD_E_EOF */
    HOST("input truncated") "\0" /* FXD_E_TRUNCATED */
    "feature not supported\0" /* FXD_E_UNSUPPORTED */
    HOST("lens or view parameter out of range") "\0" /* FXD_E_MODEL */
    HOST("chroma siting differs from the map's") "\0" /* FXD_E_SITING */
    SLICE("source window lacks rows the band reads") "\0" /* FXD_E_WINDOW */;

const char *fxd_status_str(int status)
{
    const char *p = texts;
    int i;
    if (status > 0 || status < -48)
        return "unknown status";
    for (i = 0; i < -status; i++)
        while (*p++ != '\0')
            ;
    return *p != '\0' ? p : "unknown status";
}

const char *fxd_version(void)
{
    return FXD_VERSION_STRING;
}
