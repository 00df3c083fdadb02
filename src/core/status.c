/*
 * status.c - status texts and the version.
 */
#include "fxdewarp/config.h"
#include "fxdewarp/status.h"

const char *fxd_status_str(int status)
{
    switch (status) {
    case FXD_OK: return "ok";
    case FXD_E_ARG: return "invalid argument";
    case FXD_E_SIZE: return "image size does not match the map";
    case FXD_E_FORMAT: return "pixel format not served by this map";
    case FXD_E_ALIGN: return "map buffer misaligned";
    case FXD_E_STRIDE: return "stride smaller than a row";
    case FXD_E_OVERFLOW: return "size computation overflows";
    case FXD_E_MAP_TRUNCATED: return "map truncated";
    case FXD_E_MAP_MAGIC: return "not a map file (bad magic)";
    case FXD_E_MAP_VERSION: return "map version not supported";
    case FXD_E_MAP_HEADER: return "map header field invalid";
    case FXD_E_MAP_HEADER_CRC: return "map header checksum mismatch";
    case FXD_E_MAP_CRC: return "map payload checksum mismatch";
    case FXD_E_MAP_DIMS: return "map dimensions out of range";
    case FXD_E_MAP_SECTION_TABLE: return "map section table out of range";
    case FXD_E_MAP_SECTION_BOUNDS: return "map section outside the file, misaligned or overlapping";
    case FXD_E_MAP_SECTION_UNKNOWN: return "map has an unknown critical section";
    case FXD_E_MAP_SECTION_PARAM: return "map section parameters invalid";
    case FXD_E_MAP_SECTION_DUP: return "map has two sections for one plane";
    case FXD_E_MAP_NO_LUMA: return "map has no full-resolution plane";
    case FXD_E_MAP_CHROMA: return "map chroma siting and chroma section disagree";
    case FXD_E_MAP_BOUNDS: return "map entry reads outside the source";
    case FXD_E_MAP_WEIGHTS: return "map weights do not sum to 2^n";
    case FXD_E_MAP_ENTRY: return "map entry has a malformed invalid marker";
    case FXD_E_MAP_TEXT: return "map provenance text malformed";
    case FXD_E_MAP_MESH_STEP: return "map mesh grid step out of range";
    case FXD_E_MAP_MESH_GRID: return "map mesh grid does not cover the plane";
    case FXD_E_MAP_MESH_VERTEX: return "map mesh vertex out of range";
    case FXD_E_MAP_SPAN_RANGE: return "map span empty or outside its row";
    case FXD_E_MAP_SPAN_ORDER: return "map spans of a row unsorted or overlapping";
    case FXD_E_MAP_SPAN_INDEX: return "map span list offsets inconsistent";
    case FXD_E_MAP_MESH_SPANS: return "map mesh and spans sections do not pair up";
    case FXD_E_MAP_TILES_PARAM: return "map tile plan parameters invalid";
    case FXD_E_MAP_TILES_RECT: return "map tile source rectangle outside the source";
    case FXD_E_MAP_TILES_COVER: return "map tile reads outside its source rectangle";
    case FXD_E_MAP_CHROMA_PLANE: return "map chroma plane layout (4:2:0 or 4:2:2) differs from its siting";
    case FXD_E_NOMEM: return "out of memory";
    case FXD_E_IO: return "I/O error";
    case FXD_E_PARSE: return "malformed input";
    case FXD_E_EOF: return "end of stream";
    case FXD_E_TRUNCATED: return "input truncated";
    case FXD_E_UNSUPPORTED: return "feature not supported";
    case FXD_E_MODEL: return "lens or view parameter out of range";
    case FXD_E_SITING: return "chroma siting differs from the map's";
    case FXD_E_WINDOW: return "source window lacks rows the band reads";
    default: return "unknown status";
    }
}

const char *fxd_version(void)
{
    return FXD_VERSION_STRING;
}
