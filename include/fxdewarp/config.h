/*
 * fxdewarp/config.h - build-time knobs of the integer core.
 *
 * Every knob is an #ifndef so a firmware build can set it with -D or by
 * including its own definitions first. Nothing here needs changing for a
 * host build.
 */
#ifndef FXDEWARP_CONFIG_H
#define FXDEWARP_CONFIG_H

/* Library version, reported by fxd_version(). */
#define FXD_VERSION_MAJOR 0
#define FXD_VERSION_MINOR 1
#define FXD_VERSION_PATCH 0
#define FXD_VERSION_STRING "0.1.0"

/* Alignment, in bytes, that fxd_map_open() requires of a map buffer.
 * Sections inside a map file are aligned to FXD_MAP_SECTION_ALIGN from the
 * start of the file, so an aligned buffer gives aligned sections. */
#ifndef FXD_MAP_ALIGN
#define FXD_MAP_ALIGN 16u
#endif

/* Largest source or output dimension the core accepts, in pixels. 16384
 * keeps every size product below 2^31 per plane row and every coordinate
 * (at 8 fraction bits) inside 24 bits. */
#ifndef FXD_MAX_DIM
#define FXD_MAX_DIM 16384u
#endif

/* Output pixels of a mesh map row generated at a time (src/core/mesh.c):
 * the positions of a chunk go into FXD_MESH_CHUNK * 6 bytes of stack as
 * dense entries for the row kernels. A multiple of 16 keeps the SIMD
 * kernels on their fast path. */
#ifndef FXD_MESH_CHUNK
#define FXD_MESH_CHUNK 32u
#endif

/* Output pixels of a tile or slice-mode row moved at a time
 * (src/core/tile.c): a chunk's entries, moved by the source rectangle's
 * origin, go into FXD_TILE_CHUNK * 12 bytes of stack, and a ring buffer's
 * passes (plan.h) take as much again and FXD_TILE_CHUNK * 8 more. Larger
 * chunks mean fewer kernel calls; the default is 32 for an -Os build and
 * 128 otherwise. */
#ifndef FXD_TILE_CHUNK
#if defined(__OPTIMIZE_SIZE__)
#define FXD_TILE_CHUNK 32u
#else
#define FXD_TILE_CHUNK 128u
#endif
#endif

/* The traversal a plan takes (fxdewarp/plan.h): whole output rows while
 * the source rows one band of the slice table reads (all planes, at their
 * strides) fit FXD_PLAN_CACHE bytes, else output blocks of FXD_PLAN_BLOCK_W
 * x FXD_PLAN_BLOCK_H pixels (even sizes), whose source footprint is a
 * small part of those rows. Rows read a dense map in one stream, which
 * blocks break up, so blocks pay only where the rows' source would miss
 * the last-level cache and the TLB: a 360-degree panorama in RGBA, whose
 * every output row is a circle through the whole fisheye frame
 * (docs/architecture.md gives the figures). Not in a small build
 * (FXD_SMALL_CODE): rows. */
#ifndef FXD_PLAN_CACHE
#define FXD_PLAN_CACHE (8u * 1024u * 1024u)
#endif
#ifndef FXD_PLAN_BLOCK_W
#define FXD_PLAN_BLOCK_W 384u
#endif
#ifndef FXD_PLAN_BLOCK_H
#define FXD_PLAN_BLOCK_H 384u
#endif

/* 1: fxd_status_str() has the texts of the statuses only the host layers
 * return (FXD_E_NOMEM, FXD_E_IO, FXD_E_PARSE, FXD_E_EOF, FXD_E_TRUNCATED,
 * FXD_E_MODEL, FXD_E_SITING); 0: it calls them "unknown status", which
 * saves their bytes where those layers cannot be (a freestanding build
 * links the core alone). The default follows __STDC_HOSTED__. */
#ifndef FXD_HOST_TEXTS
#if defined(__STDC_HOSTED__) && __STDC_HOSTED__ == 0
#define FXD_HOST_TEXTS 0
#else
#define FXD_HOST_TEXTS 1
#endif
#endif

/* 1: smallest code where speed and size part ways, the same bytes out
 * (the mesh position generator keeps one clamping loop per entry format
 * instead of a clamp-free copy for stretches that need no clamp). The
 * default follows the compiler's -Os (__OPTIMIZE_SIZE__). */
#ifndef FXD_SMALL_CODE
#if defined(__OPTIMIZE_SIZE__)
#define FXD_SMALL_CODE 1
#else
#define FXD_SMALL_CODE 0
#endif
#endif

/* The features a core may leave out, for the smallest firmware (each 0,
 * the full core, by default; docs/firmware.md, "Configurations", gives
 * the sizes). A feature left out is refused with FXD_E_UNSUPPORTED, never
 * run wrong: a map that needs it does not open, a call that needs it
 * returns that status.
 *
 * FXD_DENSE_ONLY 1: a dense-only core, the four below set to 1 unless
 * they are set already (dense COORD and WEIGHTS maps, planar and 4:2:0
 * frames, whole-frame and row-band remaps, plans). */
#ifndef FXD_DENSE_ONLY
#define FXD_DENSE_ONLY 0
#endif

/* 1: no mesh maps (mesh.c keeps its two public functions, which return
 * FXD_E_UNSUPPORTED). fxd_map_open() refuses a MESH or SPANS section with
 * FXD_E_UNSUPPORTED after the section's steps 12 ... 14 of docs/mapfile.md,
 * "Validation", so no mesh plane reaches a remap. */
#ifndef FXD_NO_MESH
#define FXD_NO_MESH FXD_DENSE_ONLY
#endif

/* 1: no tile plans. fxd_map_open() skips TILES sections (they are
 * optional: steps 38, 39 and 43 ... 47 do not run), fxd_map_tile() and
 * fxd_remap_tile() return FXD_E_UNSUPPORTED. fxd_map_plane_footprint()
 * and the image regions (tile.h) stay. */
#ifndef FXD_NO_TILES
#define FXD_NO_TILES FXD_DENSE_ONLY
#endif

/* 1: no packed 4:2:2 (YUYV, UYVY) and no 4:2:2 chroma maps. fxd_map_open()
 * refuses a 4:2:2 siting (0x12) with FXD_E_UNSUPPORTED after step 11;
 * fxd_plan_init(), fxd_remap() and fxd_remap_frame() refuse a YUYV or
 * UYVY frame with FXD_E_UNSUPPORTED (where the full core checks the
 * format, before the sizes). The format facts of image.h stay. */
#ifndef FXD_NO_422
#define FXD_NO_422 FXD_DENSE_ONLY
#endif

/* 1: no slice mode: fxd_plan_run_window() and fxd_plan_run_ring() return
 * FXD_E_UNSUPPORTED (their path, the window path of tile.c, is left out
 * with the tile plans'). fxd_plan_band_rows() stays, so a caller can
 * still learn which source rows a band reads. */
#ifndef FXD_NO_SLICE
#define FXD_NO_SLICE FXD_DENSE_ONLY
#endif

/* Largest number of sections a map may declare. */
#ifndef FXD_MAX_SECTIONS
#define FXD_MAX_SECTIONS 64u
#endif

/* 1: build the scalar kernels only (the SIMD files compile to nothing and
 * fxd_remap_set_kernel() offers FXD_KERNEL_SCALAR alone). 0: SSE2 and AVX2
 * on x86-64 (AVX2 chosen at run time), NEON on aarch64 and on armv7 built
 * with -mfpu=neon*. The default is 1 for a freestanding build
 * (-ffreestanding: the firmware build, which lists the scalar files only)
 * and 0 otherwise; a bare-metal build that compiles src/core/remap_neon.c
 * too can set -DFXD_NO_SIMD=0. */
#ifndef FXD_NO_SIMD
#if defined(__STDC_HOSTED__) && __STDC_HOSTED__ == 0
#define FXD_NO_SIMD 1
#else
#define FXD_NO_SIMD 0
#endif
#endif

/* 1 when the target is little-endian: map entries are then loaded with a
 * plain memcpy into a native integer; 0 assembles them byte by byte. */
#ifndef FXD_LITTLE_ENDIAN
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define FXD_LITTLE_ENDIAN 1
#else
#define FXD_LITTLE_ENDIAN 0
#endif
#else
#define FXD_LITTLE_ENDIAN 0
#endif
#endif

#endif /* FXDEWARP_CONFIG_H */
