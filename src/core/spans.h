/*
 * spans.h - reading a validated SPANS section, and filling runs of
 * invalid pixels (internal to the core: mesh planes and tile plans).
 */
#ifndef FXD_CORE_SPANS_H
#define FXD_CORE_SPANS_H

#include <stdint.h>

#include "fxdewarp/mapfile.h"
#include "le.h"

/* Span iteration over a validated SPANS row: fxdi_span_first(), then
 * fxdi_span_get() until it returns 0. A row without a valid pixel yields
 * the empty span [0, 0). */
typedef struct fxdi_span_it {
    const uint8_t *next; /* next list entry; NULL for a one-span row */
    uint32_t e;          /* the entry fxdi_span_get() decodes next */
    int more;
} fxdi_span_it;

static inline void fxdi_span_first(const fxd_map_plane *mp, uint32_t y, fxdi_span_it *it)
{
    uint32_t e = fxdi_le32(mp->spans + (size_t)y * 4u);
    it->next = 0;
    if ((e & FXD_SPAN_MULTI) != 0u) {
        it->next = mp->span_list + (size_t)(e & ~FXD_SPAN_MULTI) * 4u;
        e = fxdi_le32(it->next);
        it->next += 4;
    }
    it->e = e;
    it->more = 1;
}

static inline int fxdi_span_get(fxdi_span_it *it, uint32_t *x0, uint32_t *x1)
{
    if (!it->more)
        return 0;
    *x0 = it->e & 0xFFFFu;
    *x1 = (it->e >> 16) & 0x7FFFu;
    if (it->next != 0 && (it->e & FXD_SPAN_LAST) == 0u) {
        it->e = fxdi_le32(it->next);
        it->next += 4;
    } else {
        it->more = 0;
    }
    return 1;
}

/* n pixels of nch channels, each set to fill[0..nch-1]. */
static inline void fxdi_fill_run(uint8_t *d, uint32_t n, unsigned nch, const uint8_t *fill)
{
    uint32_t i;
    unsigned c;
    for (i = 0; i < n; i++, d += nch)
        for (c = 0; c < nch; c++)
            d[c] = fill[c];
}

/* n pixels of output layout (nch, lane) (remap_internal.h) set to fill:
 * nch channels, or a 4:2:2 lane's samples (fill[0], and fill[1] for V). */
static inline void fxdi_fill_layout(uint8_t *d, uint32_t n, unsigned nch, unsigned lane,
                                    const uint8_t *fill)
{
    uint32_t i;
    const unsigned uv = (lane - 1u) >> 1, px = uv ? 4u : 2u;
    if (lane == 0u) {
        fxdi_fill_run(d, n, nch, fill);
        return;
    }
    d += (lane - 1u) & 1u;
    for (i = 0; i < n; i++, d += px) {
        d[0] = fill[0];
        if (uv)
            d[2] = fill[1];
    }
}

#endif /* FXD_CORE_SPANS_H */
