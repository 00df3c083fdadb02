/*
 * spans.h - reading a validated SPANS section, and filling runs of
 * invalid pixels (internal to the core: mesh planes and tile plans).
 */
#ifndef FXD_CORE_SPANS_H
#define FXD_CORE_SPANS_H

#include <stdint.h>

#include "fxdewarp/mapfile.h"

/* Span iteration over a validated SPANS row: fxdi_span_first(), then
 * fxdi_span_get() until it returns 0. A row without a valid pixel yields
 * the empty span [0, 0). (mesh.c) */
typedef struct fxdi_span_it {
    const uint8_t *next; /* next list entry; NULL for a one-span row */
    uint32_t e;          /* the entry fxdi_span_get() decodes next */
    int more;
} fxdi_span_it;

void fxdi_span_first(const fxd_map_plane *mp, uint32_t y, fxdi_span_it *it);
int fxdi_span_get(fxdi_span_it *it, uint32_t *x0, uint32_t *x1);

/* n pixels of output layout (nch, lane) (remap_internal.h) set to fill:
 * nch channels, or a 4:2:2 lane's samples (fill[0], and fill[1] for V).
 * (mesh.c) */
void fxdi_fill_layout(uint8_t *d, uint32_t n, unsigned nch, unsigned lane, const uint8_t *fill);

#endif /* FXD_CORE_SPANS_H */
