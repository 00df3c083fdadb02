/*
 * remap.c - the remap entry points that take no plan (remap.h): each checks
 * its arguments as remap.h documents, binds the process default's kernels
 * (dispatch.c) for this one call, and walks the frame as a plan would
 * (plan.c). The bytes are the scalar reference's (remap_ref.c).
 */
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"
#include "remap_internal.h"

int fxd_remap_plane_u8(const fxd_map_plane *mp, unsigned nch,
                       const uint8_t *src, size_t src_stride,
                       uint8_t *dst, size_t dst_stride,
                       const uint8_t *fill, uint32_t y0, uint32_t y1)
{
    fxd_rect o;
    if (mp == NULL || mp->type == 0u || mp->entries == NULL || src == NULL || dst == NULL ||
        nch == 0u || nch > 4u)
        return FXD_E_ARG;
    if (src_stride < (size_t)mp->src_width * nch || dst_stride < (size_t)mp->width * nch)
        return FXD_E_STRIDE;
    if (fill == NULL || y0 >= y1 || y1 > mp->height)
        return FXD_E_ARG;
    o.x = 0;
    o.y = y0;
    o.w = mp->width;
    o.h = y1 - y0;
    fxdi_run_plane(fxdi_kernels_default(), mp, nch, 0, src, src_stride, dst, dst_stride, fill,
                   &o);
    return FXD_OK;
}

int fxd_remap(const fxd_map *map, const fxd_const_image *src, const fxd_image *dst,
              const fxd_fill *fill, uint32_t y0, uint32_t y1)
{
    fxd_fill f;
    int st = fxdi_check_frame(map, src, dst, y0, y1, 0);
    if (st != FXD_OK)
        return st;
    f = fill != NULL ? *fill : fxd_fill_default(src->fmt);
    fxdi_plan_rows(fxdi_kernels_default(), map, src, dst, f.v, y0, y1, NULL, 0, 0);
    return FXD_OK;
}

int fxd_remap_frame(const fxd_map *map, const fxd_const_image *src, const fxd_image *dst,
                    const fxd_fill *fill)
{
    if (map == NULL)
        return FXD_E_ARG;
    return fxd_remap(map, src, dst, fill, 0, map->out_height);
}
