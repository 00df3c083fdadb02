/*
 * slice.c - sizing slice mode (model.h): how many source rows a ring
 * buffer needs for a plan's slice table (fxdewarp/plan.h) and a sensor's
 * slice height. A design-time question, answered on the host.
 */
#include "fxdewarp/model.h"
#include "fxdewarp/plan.h"
#include "fxdewarp/status.h"

int fxd_slice_ring_rows(const fxd_plan *plan, uint32_t slice, uint32_t *ring, uint32_t *window)
{
    uint32_t arrived = 0, keep = 0, next = 0, most = 0, tall = 0, b, h;
    if (plan == NULL || plan->map == NULL || ring == NULL || window == NULL || slice == 0u)
        return FXD_E_ARG;
    h = plan->map->src_height;
    for (b = 0; b < plan->nbands; b++)
        if (plan->band_first[b] <= plan->band_last[b] &&
            plan->band_last[b] - plan->band_first[b] + 1u > tall)
            tall = plan->band_last[b] - plan->band_first[b] + 1u;
    while (next < plan->nbands) {
        /* a slice arrives while rows [keep, arrived) are held */
        arrived = h - arrived < slice ? h : arrived + slice;
        if (arrived - keep > most)
            most = arrived - keep;
        /* every band whose rows are all there runs, in order */
        while (next < plan->nbands && (plan->band_first[next] > plan->band_last[next] ||
                                       plan->band_last[next] < arrived))
            next++;
        /* rows below every later band's first are freed */
        keep = arrived;
        for (b = next; b < plan->nbands; b++)
            if (plan->band_first[b] <= plan->band_last[b] && plan->band_first[b] < keep)
                keep = plan->band_first[b];
    }
    *ring = most;
    *window = tall;
    return FXD_OK;
}
