/*
 * viewargs.c - the view flags shared by the tools: flag handling, the
 * combinations they allow, the defaults and the messages. The views
 * themselves are the library's (model.h).
 */
#include "viewargs.h"

#include <stdio.h>
#include <string.h>

#include "fxdewarp/status.h"

#include "tool.h"

#define PI 3.14159265358979323846
#define RAD (PI / 180.0)

/* The view flags given: bit k for flag TOOL_VF_VIEW + k (tool_flag_once). */
#define VA_BIT(id) (1u << ((id) - TOOL_VF_VIEW))
enum {
    VA_TYPE = VA_BIT(TOOL_VF_VIEW), VA_MOUNT = VA_BIT(TOOL_VF_MOUNT), VA_PAN = VA_BIT(TOOL_VF_PAN),
    VA_TILT = VA_BIT(TOOL_VF_TILT), VA_ROLL = VA_BIT(TOOL_VF_ROLL), VA_HFOV = VA_BIT(TOOL_VF_HFOV),
    VA_VF = VA_BIT(TOOL_VF_VIEW_FOCAL), VA_AZ = VA_BIT(TOOL_VF_AZIMUTH),
    VA_EL = VA_BIT(TOOL_VF_ELEVATION), VA_VMAP = VA_BIT(TOOL_VF_VMAP),
    VA_LON = VA_BIT(TOOL_VF_LON), VA_LAT = VA_BIT(TOOL_VF_LAT), VA_FIT = VA_BIT(TOOL_VF_FIT),
    VA_CAP = VA_BIT(TOOL_VF_FIT_CAP), VA_QUAD = VA_BIT(TOOL_VF_QUAD),
    VA_DUAL = VA_BIT(TOOL_VF_DUAL)
};
static const char *const view_flag_names[] = {
    "--view", "--mount", "--pan", "--tilt", "--roll", "--hfov", "--view-focal", "--azimuth",
    "--elevation", "--vmap", "--lon", "--lat", "--fit", "--fit-cap", "--quad", "--dual"
};

const char *const tool_mount_names[] = { "wall", "ceiling", "floor", NULL };
static const char *const view_type_names[] = { "perspective", "panorama", "equirect", NULL };
static const char *const vmap_names[] = { "angle", "tan", NULL };

void tool_view_args_init(tool_view_args *va)
{
    memset(va, 0, sizeof *va);
    va->type = FXD_VIEW_PERSPECTIVE;
    va->mount = FXD_MOUNT_WALL;
    va->hfov = 90.0;
    va->vmap = FXD_VMAP_TAN;
    va->fit_cap = 80.0;
}

int tool_view_flag(tool_view_args *va, int id, const char *v)
{
    int c;
    if (id == TOOL_VF_OUT) { /* the size, not a view flag proper: given again, it wins */
        va->have_out = 1;
        return tool_parse_size("--out", v, &va->ow, &va->oh);
    }
    c = tool_flag_once(id, TOOL_VF_VIEW, view_flag_names,
                       sizeof view_flag_names / sizeof view_flag_names[0], &va->have);
    if (c != 0)
        return c;
    switch (id) {
    case TOOL_VF_VIEW:
        if ((c = tool_parse_choice("--view", v, view_type_names)) < 0)
            return TOOL_EXIT_USAGE;
        va->type = fxd_view_type_from_name(view_type_names[c]);
        return 0;
    case TOOL_VF_MOUNT:
        if ((c = tool_parse_choice("--mount", v, tool_mount_names)) < 0)
            return TOOL_EXIT_USAGE;
        va->mount = fxd_mount_from_name(tool_mount_names[c]);
        return 0;
    case TOOL_VF_PAN: return tool_parse_angle("--pan", v, &va->pan);
    case TOOL_VF_TILT: return tool_parse_angle("--tilt", v, &va->tilt);
    case TOOL_VF_ROLL: return tool_parse_angle("--roll", v, &va->roll);
    case TOOL_VF_HFOV: return tool_parse_angle("--hfov", v, &va->hfov);
    case TOOL_VF_VIEW_FOCAL: return tool_parse_pixels("--view-focal", v, &va->view_f);
    case TOOL_VF_AZIMUTH: return tool_parse_angle_pair("--azimuth", v, &va->az0, &va->az1);
    case TOOL_VF_ELEVATION:
        return tool_parse_angle_pair("--elevation", v, &va->el_lo, &va->el_hi);
    case TOOL_VF_VMAP:
        if ((c = tool_parse_choice("--vmap", v, vmap_names)) < 0)
            return TOOL_EXIT_USAGE;
        va->vmap = fxd_vmap_from_name(vmap_names[c]);
        return 0;
    case TOOL_VF_LON: return tool_parse_angle_pair("--lon", v, &va->lon0, &va->lon1);
    case TOOL_VF_LAT: return tool_parse_angle_pair("--lat", v, &va->lat_lo, &va->lat_hi);
    case TOOL_VF_FIT: return tool_parse_number("--fit", v, &va->fit);
    case TOOL_VF_FIT_CAP: return tool_parse_angle("--fit-cap", v, &va->fit_cap);
    default: return 0; /* --quad, --dual */
    }
}

int tool_view_group(void *va, int id, const char *v)
{
    return tool_view_flag(va, id, v);
}

int tool_view_check(tool_view_args *va)
{
    unsigned h = va->have;
    uint32_t ow = va->ow, oh = va->oh;
    const char *tn;
    if ((h & VA_QUAD) && (h & VA_DUAL))
        return tool_usage("give --quad or --dual, not both");
    if ((h & VA_QUAD) && va->type != FXD_VIEW_PERSPECTIVE)
        return tool_usage("--quad makes four perspective views; it does not go with --view %s",
                          view_type_names[va->type]);
    if (h & VA_DUAL) {
        if ((h & VA_TYPE) && va->type != FXD_VIEW_PANORAMA)
            return tool_usage("--dual makes two panoramas; it does not go with --view %s",
                              view_type_names[va->type]);
        va->type = FXD_VIEW_PANORAMA;
    }
    tn = view_type_names[va->type];
    if (va->type != FXD_VIEW_PERSPECTIVE && (h & (VA_HFOV | VA_VF | VA_FIT | VA_CAP)))
        return tool_usage("--%s goes with perspective views, not a %s",
                          (h & VA_HFOV) ? "hfov" : (h & VA_VF) ? "view-focal"
                          : (h & VA_FIT) ? "fit" : "fit-cap", tn);
    if (va->type != FXD_VIEW_PANORAMA && (h & (VA_AZ | VA_EL | VA_VMAP)))
        return tool_usage("--azimuth, --elevation and --vmap go with --view panorama");
    if (va->type != FXD_VIEW_EQUIRECT && (h & (VA_LON | VA_LAT)))
        return tool_usage("--lon and --lat go with --view equirect");
    if ((h & VA_HFOV) && (h & VA_VF))
        return tool_usage("give --hfov or --view-focal, not both");
    if ((h & VA_FIT) && (h & (VA_HFOV | VA_VF)))
        return tool_usage("--fit chooses the view's focal length: no --hfov or --view-focal "
                          "with it");
    if ((h & VA_CAP) && !(h & VA_FIT))
        return tool_usage("--fit-cap goes with --fit");
    if ((h & VA_FIT) && !(va->fit >= 0.0 && va->fit <= 1.0))
        return tool_usage("--fit %g: the balance is 0..1", va->fit);
    if ((h & VA_CAP) && !(va->fit_cap > 0.0 && va->fit_cap < 90.0))
        return tool_usage("--fit-cap %g: must be above 0 and below 90 degrees", va->fit_cap);
    if ((h & VA_VF) && !(va->view_f > 0.0))
        return tool_usage("--view-focal %g: must be above 0", va->view_f);
    if (va->type == FXD_VIEW_PERSPECTIVE && !(h & VA_VF) &&
        !(va->hfov > 0.0 && va->hfov < 180.0))
        return tool_usage("--hfov %g: a perspective view needs 0 < hfov < 180 degrees", va->hfov);
    if ((h & VA_QUAD) && (ow % 2u != 0 || oh % 2u != 0))
        return tool_usage("--quad: --out %ux%u must have even sides (four cells of half "
                          "the size)", (unsigned)ow, (unsigned)oh);
    if ((h & VA_DUAL) && oh % 2u != 0)
        return tool_usage("--dual: --out %ux%u must have an even height (two cells of "
                          "half the height)", (unsigned)ow, (unsigned)oh);
    return 0;
}

static int view_status(int st, const char *what)
{
    if (st == FXD_E_MODEL)
        return tool_usage("%s", what);
    return tool_fail(TOOL_EXIT_INTERNAL, "view setup failed: %s (status %d)",
                     fxd_status_str(st), st);
}

/* One perspective view, panned `pan_deg`. */
static int view_perspective(const tool_view_args *va, const fxd_lens *lens, uint32_t w,
                            uint32_t h, double pan_deg, fxd_view *view)
{
    int st;
    if (va->have & VA_VF)
        st = fxd_view_init_perspective(view, w, h, va->view_f);
    else
        st = fxd_view_init_perspective_hfov(view, w, h, va->hfov * RAD);
    if (st != FXD_OK)
        return view_status(st, "view parameters out of range");
    st = fxd_view_orient(view, (fxd_mount)va->mount, pan_deg * RAD, va->tilt * RAD,
                         va->roll * RAD);
    if (st != FXD_OK)
        return view_status(st, "--pan, --tilt, --roll: out of range");
    if (va->have & VA_FIT) {
        st = fxd_view_fit(view, lens, va->fit, va->fit_cap * RAD);
        if (st != FXD_OK) {
            char m[200];
            snprintf(m, sizeof m, "--fit %g: no zoom fits: the view's axis (pan %g, tilt %g "
                     "deg, mount %s) is outside the lens field or the source frame",
                     va->fit, pan_deg, va->tilt, tool_mount_names[va->mount]);
            return view_status(st, m);
        }
    }
    return 0;
}

/* A panorama over azimuth a0..a1 degrees. */
static int view_panorama(const tool_view_args *va, uint32_t w, uint32_t h, double a0,
                         double a1, fxd_view *view)
{
    int st = fxd_view_init_panorama(view, w, h, a0 * RAD, a1 * RAD, va->el_lo * RAD,
                                    va->el_hi * RAD, (fxd_vmap)va->vmap);
    if (st != FXD_OK) {
        char m[360];
        snprintf(m, sizeof m, "--view panorama: azimuth %g,%g and elevation %g,%g deg: a "
                 "panorama needs A0 < A1 <= A0 + 360, LO < HI and |elevation| <= 90 (below 90 "
                 "with --vmap tan); give --azimuth A0,A1 and --elevation LO,HI",
                 va->az0, va->az1, va->el_lo, va->el_hi);
        return view_status(st, m);
    }
    st = fxd_view_orient(view, (fxd_mount)va->mount, va->pan * RAD, va->tilt * RAD,
                         va->roll * RAD);
    return st == FXD_OK ? 0 : view_status(st, "--pan, --tilt, --roll: out of range");
}

int tool_view_build(tool_view_args *va, const fxd_lens *lens, fxd_view views[4], unsigned *n,
                    fxd_layout *layout, const char **layout_kind)
{
    uint32_t ow = va->ow, oh = va->oh;
    unsigned k;
    int rc, st;
    *n = 1;
    *layout_kind = NULL;
    if (va->type == FXD_VIEW_PANORAMA) {
        double half = lens->fov / 2.0 / RAD - 90.0; /* the field's edge above the horizon */
        if (!(va->have & VA_AZ)) {
            va->az0 = va->mount == FXD_MOUNT_WALL ? -90.0 : -180.0;
            va->az1 = -va->az0;
        }
        if (!(va->have & VA_EL)) {
            va->el_lo = va->mount == FXD_MOUNT_CEILING ? -60.0
                        : va->mount == FXD_MOUNT_FLOOR ? -half : -45.0;
            va->el_hi = va->mount == FXD_MOUNT_CEILING ? half
                        : va->mount == FXD_MOUNT_FLOOR ? 60.0 : 45.0;
        }
        if (va->have & VA_DUAL) {
            double mid = (va->az0 + va->az1) / 2.0;
            *n = 2;
            *layout_kind = "dual";
            if ((rc = view_panorama(va, ow, oh / 2u, va->az0, mid, &views[0])) != 0 ||
                (rc = view_panorama(va, ow, oh / 2u, mid, va->az1, &views[1])) != 0)
                return rc;
            st = fxd_layout_grid(layout, 1, 2, views, 2);
            return st == FXD_OK ? 0 : view_status(st, "--dual: the layout does not fit");
        }
        return view_panorama(va, ow, oh, va->az0, va->az1, &views[0]);
    }
    if (va->type == FXD_VIEW_EQUIRECT) {
        if (!(va->have & VA_LON)) {
            va->lon0 = -90.0;
            va->lon1 = 90.0;
        }
        if (!(va->have & VA_LAT)) {
            va->lat_lo = -90.0;
            va->lat_hi = 90.0;
        }
        st = fxd_view_init_equirect(&views[0], ow, oh, va->lon0 * RAD, va->lon1 * RAD,
                                    va->lat_lo * RAD, va->lat_hi * RAD);
        if (st != FXD_OK) {
            char m[300];
            snprintf(m, sizeof m, "--view equirect: longitude %g,%g and latitude %g,%g deg: "
                     "it needs L0 < L1 <= L0 + 360, LO < HI and |latitude| <= 90",
                     va->lon0, va->lon1, va->lat_lo, va->lat_hi);
            return view_status(st, m);
        }
        st = fxd_view_orient(&views[0], (fxd_mount)va->mount, va->pan * RAD, va->tilt * RAD,
                             va->roll * RAD);
        return st == FXD_OK ? 0 : view_status(st, "--pan, --tilt, --roll: out of range");
    }
    if (va->have & VA_QUAD) {
        *n = 4;
        *layout_kind = "quad";
        for (k = 0; k < 4; k++) {
            if ((rc = view_perspective(va, lens, ow / 2u, oh / 2u, va->pan + 90.0 * k,
                                       &views[k])) != 0)
                return rc;
        }
        st = fxd_layout_grid(layout, 2, 2, views, 4);
        return st == FXD_OK ? 0 : view_status(st, "--quad: the layout does not fit");
    }
    return view_perspective(va, lens, ow, oh, va->pan, &views[0]);
}
