/*
 * gen.c - fxd-map gen: build a map from a lens and a view (or a layout of
 * views), validate it with the map reader and write it atomically, as a
 * map file or as C source (--emit-c), with a tile plan (--tile-plan) if
 * asked. The map is fxd_mapgen_lens / _layout / _mesh's.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/io.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/mesh.h"
#include "fxdewarp/model.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"

#include "../common/lensargs.h"
#include "../common/tool.h"
#include "../common/viewargs.h"
#include "map.h"

enum { F_KIND = 1, F_FRAC, F_CHROMA, F_FORMAT, F_MESH_TOL, F_MESH_STEP, F_EMIT_C, F_TILE_PLAN };

static const tool_flag gen_flags[] = {
    TOOL_OUTPUT_FLAG, TOOL_HELP_FLAG, TOOL_KERNEL_FLAG, TOOL_LENS_FLAGS, TOOL_VIEW_FLAGS,
    { "kind", 0, 1, F_KIND }, { "frac", 0, 1, F_FRAC }, { "chroma", 0, 1, F_CHROMA },
    { "format", 0, 1, F_FORMAT }, { "mesh-tolerance", 0, 1, F_MESH_TOL },
    { "mesh-step", 0, 1, F_MESH_STEP }, { "emit-c", 0, 1, F_EMIT_C },
    { "tile-plan", 0, 1, F_TILE_PLAN },
    { NULL, 0, 0, 0 }
};

/* --kind: the first two are fxd_map_kind values, mesh is fxd_mapgen_mesh_lens. */
#define KIND_MESH 2
static const char *const kind_names[] = { "coord", "weights", "mesh", NULL };
static const char *const siting_names[] = { "none", "jpeg", "mpeg2", "paldv", "422", NULL };
static const fxd_chroma_siting siting_values[] = {
    FXD_SITING_NONE, FXD_SITING_CENTER, FXD_SITING_LEFT, FXD_SITING_TOPLEFT, FXD_SITING_422
};
/* --format: auto, dense entry formats, mesh vertex formats. */
enum { FMT_AUTO, FMT_U16, FMT_U24, FMT_S16, FMT_S24 };
static const char *const format_names[] = { "auto", "u16", "u24", "s16", "s24", NULL };

/* gen's own flags (the lens and view flags are tool_lens_args, tool_view_args). */
typedef struct gen_args {
    const char *out_path, *emit_name;
    uint32_t tile_w, tile_h;         /* --tile-plan; 0: none */
    int have_frac, have_tol, have_step;
    double mesh_tol;
    int kind, siting, format;        /* indices in kind_names, siting_names, format_names */
    unsigned long frac, mesh_step;
} gen_args;

static int gen_flag(void *ctx, int id, const char *v)
{
    gen_args *g = ctx;
    switch (id) {
    case F_KIND: return tool_parse_index("--kind", v, kind_names, &g->kind);
    case F_FRAC:
        g->have_frac = 1;
        return tool_parse_uint("--frac", v, 0, 99, &g->frac);
    case F_CHROMA: return tool_parse_index("--chroma", v, siting_names, &g->siting);
    case F_FORMAT: return tool_parse_index("--format", v, format_names, &g->format);
    case F_MESH_TOL:
        g->have_tol = 1;
        return tool_parse_pixels("--mesh-tolerance", v, &g->mesh_tol);
    case F_MESH_STEP:
        g->have_step = 1;
        return tool_parse_uint("--mesh-step", v, FXD_MESH_STEP_MIN, FXD_MESH_STEP_MAX,
                               &g->mesh_step);
    case F_EMIT_C: g->emit_name = v; return 0;
    case F_TILE_PLAN: return tool_parse_size("--tile-plan", v, &g->tile_w, &g->tile_h);
    default: return -1;
    }
}

/* Output pixels of the full plane whose entry is valid. The library is the
 * one authority on what "invalid" means, so ask it: remap an all-255 source
 * with fill 0. A valid entry interpolates 255 exactly (its weights sum to
 * 2^2F), an invalid one yields the fill. */
static int count_valid(const fxd_map *map, uint64_t *valid)
{
    const fxd_map_plane *mp = &map->full;
    size_t srcn = (size_t)mp->src_width * mp->src_height;
    size_t dstn = (size_t)mp->width * mp->height, i;
    uint8_t *src = malloc(srcn), *dst = malloc(dstn), fill = 0;
    int st;
    *valid = 0;
    if (src == NULL || dst == NULL) {
        free(src);
        free(dst);
        return FXD_E_NOMEM;
    }
    memset(src, 255, srcn);
    st = fxd_remap_plane_u8(mp, 1, src, mp->src_width, dst, mp->width, &fill, 0, mp->height);
    if (st == FXD_OK) {
        for (i = 0; i < dstn; i++)
            *valid += dst[i] != 0;
    }
    free(src);
    free(dst);
    return st;
}

/* Write the map, or with `emit_name` its C source, to `path`. */
static int write_output(const char *path, const char *emit_name, const uint8_t *buf,
                        size_t len)
{
    char *ctext = NULL;
    size_t clen = 0;
    int st;
    if (emit_name == NULL)
        return tool_write_file(path, buf, len);
    st = fxd_map_emit_c(emit_name, buf, len, &ctext, &clen);
    if (st == FXD_E_ARG)
        return tool_usage("--emit-c %s: not a C identifier a program may define", emit_name);
    return map_write_made(path, st, ctext, clen, "the map as C");
}

/* "s=4 (16-px grid, 121x69 s24 vertices), deviation worst 0.0621 px, mean 0.0299 px" */
static void mesh_plane_summary(char *b, size_t n, const fxd_mesh_plane_stats *ps)
{
    snprintf(b, n, "s=%u (%u-px grid, %ux%u %s vertices), deviation worst %.4f px, mean %.4f px",
             ps->step, 1u << ps->step, (unsigned)ps->grid_width, (unsigned)ps->grid_height,
             ps->vertex_format == FXD_EFMT_VERTEX_S16 ? "s16" : "s24", ps->max_dev,
             ps->mean_dev);
}

/* The provenance text: tool, command, lens, views, kind ("key: value" lines). */
static char *gen_text(int argc, char **argv, const tool_lens_args *la, const fxd_lens *lens,
                      const fxd_lens_provenance *prov, const fxd_view *views, unsigned n,
                      const fxd_layout *layout, const char *layout_kind, const char *kind_line)
{
    char *cmd = tool_join_command(argc, argv), *text;
    char lens_txt[1536], line[512];
    size_t cap, used;
    unsigned k;
    if (cmd == NULL)
        return NULL;
    tool_lens_text(la, lens, prov, lens_txt, sizeof lens_txt);
    cap = strlen(cmd) + strlen(lens_txt) + strlen(kind_line) + (n + 2u) * sizeof line + 64u;
    text = malloc(cap);
    if (text == NULL) {
        free(cmd);
        return NULL;
    }
    used = (size_t)snprintf(text, cap, "tool: fxd-map %s\ncommand: %s\n%s", fxd_version(), cmd,
                            lens_txt);
    free(cmd);
    if (layout_kind != NULL && used < cap)
        used += (size_t)snprintf(text + used, cap - used, "layout: %s, %ux2 cells of %ux%u\n",
                                 layout_kind, layout->count == 4u ? 2u : 1u,
                                 (unsigned)views[0].width, (unsigned)views[0].height);
    for (k = 0; k < n && used < cap; k++) {
        fxd_view_describe(layout_kind != NULL ? &layout->cell[k].view : &views[k], line,
                          sizeof line);
        if (layout_kind != NULL)
            used += (size_t)snprintf(text + used, cap - used, "view: %s; at %u,%u\n", line,
                                     (unsigned)layout->cell[k].x, (unsigned)layout->cell[k].y);
        else
            used += (size_t)snprintf(text + used, cap - used, "view: %s\n", line);
    }
    if (used < cap)
        snprintf(text + used, cap - used, "%s\n", kind_line);
    return text;
}

int map_gen(int argc, char **argv, int first)
{
    gen_args g;
    tool_lens_args la;
    tool_view_args va;
    tool_cmd cmd = { "fxd-map", "fxd-map gen", gen_flags, map_print_help, map_help_gen,
                     &g.out_path, "-o MAP is required",
                     { { gen_flag, &g }, { tool_view_group, &va }, { tool_lens_group, &la } } };
    const char *layout_kind = NULL;
    unsigned nviews = 0;
    fxd_lens lens;
    fxd_lens_provenance prov;
    fxd_view views[4];
    static fxd_layout layout;
    fxd_lens_layout ll;
    fxd_mapgen_opts opts;
    fxd_mesh_opts mopts;
    fxd_mesh_stats ms;
    fxd_map map;
    uint8_t *buf = NULL;
    size_t len = 0;
    uint64_t valid = 0;
    char *text = NULL, kind_line[160], mesh_txt[64] = "", what[96], srcdesc[96];
    int rc, st;

    memset(&g, 0, sizeof g);
    g.mesh_tol = 0.1;
    g.kind = FXD_KIND_COORD;
    g.format = FMT_AUTO;
    g.frac = 8;
    tool_lens_args_init(&la);
    tool_view_args_init(&va);
    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;

    if (!va.have_out)
        return tool_usage("--out WxH is required (the output view size)");
    if (g.kind == FXD_KIND_WEIGHTS && !g.have_frac)
        g.frac = 7;
    if (g.kind == FXD_KIND_WEIGHTS && (g.frac < FXD_FRAC_MIN || g.frac > 7))
        return tool_usage("--frac %lu: the weights kind takes 5..7", g.frac);
    if (g.frac < FXD_FRAC_MIN || g.frac > FXD_FRAC_MAX)
        return tool_usage("--frac %lu: must be %u..%u", g.frac, (unsigned)FXD_FRAC_MIN,
                          (unsigned)FXD_FRAC_MAX);
    if (g.kind == FXD_KIND_WEIGHTS && g.format != FMT_AUTO && g.format != FMT_U16)
        return tool_usage("--format %s: the weights kind has only u16 entries",
                          format_names[g.format]);
    if (g.kind == FXD_KIND_COORD && (g.format == FMT_S16 || g.format == FMT_S24))
        return tool_usage("--format %s: a vertex format, for --kind mesh (coord: u16 or u24)",
                          format_names[g.format]);
    if (g.kind == KIND_MESH && (g.format == FMT_U16 || g.format == FMT_U24))
        return tool_usage("--format %s: the mesh kind takes vertex formats s16 or s24",
                          format_names[g.format]);
    if ((g.have_tol || g.have_step) && g.kind != KIND_MESH)
        return tool_usage("--mesh-tolerance and --mesh-step go with --kind mesh");
    if (g.tile_w != 0u && FXD_SITING_IS_422(siting_values[g.siting]))
        return map_no_plan_422();
    if (g.have_tol && g.have_step)
        return tool_usage("give --mesh-tolerance or --mesh-step, not both");
    if (g.have_tol && !(g.mesh_tol > 0.0 && g.mesh_tol < 1e6))
        return tool_usage("--mesh-tolerance %g: must be above 0 pixels", g.mesh_tol);
    if ((rc = map_build_views(&va, &la, &lens, &prov, views, &nviews, &layout, &layout_kind)) != 0)
        return rc;

    /* Provenance */
    if (g.kind == KIND_MESH) {
        if (g.have_step)
            snprintf(mesh_txt, sizeof mesh_txt, ", step %lu", g.mesh_step);
        else
            snprintf(mesh_txt, sizeof mesh_txt, ", tolerance %.9g px", g.mesh_tol);
    }
    snprintf(kind_line, sizeof kind_line, "kind: %s, frac %lu, chroma %s, format %s%s",
             kind_names[g.kind], g.frac, siting_names[g.siting], format_names[g.format], mesh_txt);
    text = gen_text(argc, argv, &la, &lens, &prov, views, nviews, &layout, layout_kind,
                    kind_line);
    if (text == NULL)
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");

    ll.lens = &lens;
    ll.layout = &layout;
    if (g.kind == KIND_MESH) {
        mopts = fxd_mesh_opts_default();
        mopts.frac_bits = (unsigned)g.frac;
        mopts.siting = siting_values[g.siting];
        mopts.tolerance = g.mesh_tol;
        mopts.step = g.have_step ? (unsigned)g.mesh_step : 0u;
        mopts.vertex_format = g.format == FMT_S16   ? (unsigned)FXD_EFMT_VERTEX_S16
                              : g.format == FMT_S24 ? (unsigned)FXD_EFMT_VERTEX_S24
                                                  : 0u;
        mopts.text = text;
        if (layout_kind != NULL)
            st = fxd_mapgen_mesh(layout.width, layout.height, lens.width, lens.height,
                                 fxd_lens_layout_coord, &ll, &mopts, &buf, &len, &ms);
        else
            st = fxd_mapgen_mesh_lens(&lens, &views[0], &mopts, &buf, &len, &ms);
        if (st == FXD_E_MODEL) {
            free(text);
            return tool_usage("cannot build this map: %s (status %d): --format s16 cannot "
                              "hold vertices of a %ux%u source at --frac %lu (try --format "
                              "auto or s24, or fewer --frac bits)", fxd_status_str(st), st,
                              (unsigned)lens.width, (unsigned)lens.height, g.frac);
        }
    } else {
        opts = fxd_mapgen_opts_default();
        opts.kind = (fxd_map_kind)g.kind;
        opts.frac_bits = (unsigned)g.frac;
        opts.siting = siting_values[g.siting];
        opts.entry_format = g.format == FMT_AUTO ? 0u
                            : g.kind == FXD_KIND_WEIGHTS ? (unsigned)FXD_EFMT_WEIGHTS_U16
                            : g.format == FMT_U16 ? (unsigned)FXD_EFMT_COORD_U16
                                                : (unsigned)FXD_EFMT_COORD_U24;
        opts.text = text;
        if (layout_kind != NULL)
            st = fxd_mapgen_layout(&lens, &layout, &opts, &buf, &len);
        else
            st = fxd_mapgen_lens(&lens, &views[0], &opts, &buf, &len);
        if (st == FXD_E_MODEL) {
            free(text);
            return tool_usage("cannot build this map: %s (status %d): --format %s with "
                              "--frac %lu cannot address a %ux%u source (try --format auto "
                              "or u24, or fewer --frac bits)", fxd_status_str(st), st,
                              format_names[g.format], g.frac, (unsigned)lens.width,
                              (unsigned)lens.height);
        }
    }
    free(text);
    if (st == FXD_E_OVERFLOW)
        return tool_usage("map too large: %s (status %d)", fxd_status_str(st), st);
    if (st == FXD_E_NOMEM)
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory building the map");
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "building the map failed: %s (status %d)",
                         fxd_status_str(st), st);
    if (g.kind == KIND_MESH && !ms.within_tolerance) {
        unsigned p = ms.plane[0].max_dev > g.mesh_tol ? 0u : 1u;
        free(buf);
        if (layout_kind != NULL)
            return tool_usage("no grid step keeps the %s plane within --mesh-tolerance %g px "
                              "(s=2 deviates %.4f px at worst): a mesh map has one vertex "
                              "grid, which in a %s layout interpolates across the seams "
                              "between the cells, where the source position jumps; use "
                              "--kind coord (or force --mesh-step and accept wrong pixels "
                              "along the seams)", p ? "chroma" : "full", g.mesh_tol,
                              ms.plane[p].max_dev, layout_kind);
        return tool_usage("no grid step keeps the %s plane within --mesh-tolerance %g px "
                          "(s=2 deviates %.4f px at worst): raise the tolerance, force "
                          "--mesh-step, or use --kind coord",
                          p ? "chroma" : "full", g.mesh_tol, ms.plane[p].max_dev);
    }
    if (g.kind == KIND_MESH && layout_kind != NULL && g.have_step &&
        (ms.plane[0].max_dev > g.mesh_tol || (ms.planes > 1u && ms.plane[1].max_dev > g.mesh_tol)))
        tool_msg("warning: the mesh interpolates across the seams of the %s layout: "
                 "positions there are off by up to %.4g px (--kind coord has no seams)",
                 layout_kind, ms.plane[0].max_dev > ms.plane[1].max_dev || ms.planes < 2u
                                  ? ms.plane[0].max_dev : ms.plane[1].max_dev);

    if (g.tile_w != 0u) {
        rc = map_add_plan(&buf, &len, g.tile_w, g.tile_h);
        if (rc != TOOL_EXIT_OK)
            return rc;
    }

    /* Defence in depth: what we write must pass the reader. */
    if ((rc = map_reopen(&map, buf, len, "the built map")) != 0)
        return rc;
    st = count_valid(&map, &valid);
    if (st != FXD_OK) {
        free(buf);
        return tool_fail(TOOL_EXIT_INTERNAL, "internal error counting valid pixels: %s (status %d)",
                         fxd_status_str(st), st);
    }

    rc = write_output(g.out_path, g.emit_name, buf, len);
    if (rc != TOOL_EXIT_OK) {
        free(buf);
        return rc;
    }

    if (layout_kind != NULL)
        snprintf(what, sizeof what, "%s layout of %u %s views of %ux%u", layout_kind, nviews,
                 fxd_view_type_name(views[0].type), (unsigned)views[0].width,
                 (unsigned)views[0].height);
    else
        snprintf(what, sizeof what, "%s view", fxd_view_type_name(views[0].type));
    snprintf(srcdesc, sizeof srcdesc, "%ux%u %s %.6g-degree source", (unsigned)lens.width,
             (unsigned)lens.height, fxd_projection_name(lens.proj), lens.fov / RAD);
    {
        double px = (double)map.out_width * map.out_height;
        const char *where = strcmp(g.out_path, "-") == 0 ? "stdout" : g.out_path;
        const char *as_c = g.emit_name != NULL ? " (as C source)" : "";
        if (g.kind == KIND_MESH) {
            char p0[160], p1[160] = "";
            mesh_plane_summary(p0, sizeof p0, &ms.plane[0]);
            if (ms.planes > 1u)
                mesh_plane_summary(p1, sizeof p1, &ms.plane[1]);
            fprintf(stderr,
                    "fxd-map: wrote %s%s: %ux%u %s of a %s; mesh map, "
                    "F=%u; full plane %s%s%s%s%s; %s; %lu bytes, %.2f%% of the %lu-byte "
                    "dense coord map; %.1f%% of output pixels valid.\n",
                    where, as_c, (unsigned)map.out_width, (unsigned)map.out_height, what,
                    srcdesc, (unsigned)map.full.frac_bits, p0,
                    ms.planes > 1u ? (FXD_SITING_IS_422(map.chroma_siting)
                                      ? "; chroma plane for " : "; chroma plane for C420")
                                   : "",
                    ms.planes > 1u ? tool_siting_name(map.chroma_siting) : "",
                    ms.planes > 1u ? " " : "", p1, mesh_txt + 2, (unsigned long)len,
                    100.0 * (double)len / (double)ms.dense_bytes,
                    (unsigned long)ms.dense_bytes, 100.0 * (double)valid / px);
        } else {
            char nbits[16] = "";
            if (map.full.type == FXD_SECT_WEIGHTS)
                snprintf(nbits, sizeof nbits, ", n=%u", (unsigned)map.full.weight_bits);
            fprintf(stderr,
                    "fxd-map: wrote %s%s: %ux%u %s of a %s; %s map, "
                    "F=%u%s, %s entries%s%s; %lu bytes, %.2f bytes per output pixel; "
                    "%.1f%% of output pixels valid.\n",
                    where, as_c, (unsigned)map.out_width, (unsigned)map.out_height, what,
                    srcdesc, kind_names[g.kind], (unsigned)map.full.frac_bits, nbits,
                    tool_entry_format_name(map.full.entry_format),
                    map.chroma.type == 0 ? ""
                    : FXD_SITING_IS_422(map.chroma_siting) ? ", chroma plane for "
                                                           : ", chroma plane for C420",
                    map.chroma.type != 0 ? tool_siting_name(map.chroma_siting) : "",
                    (unsigned long)len, (double)len / px, 100.0 * (double)valid / px);
        }
    }
    if (map.full.tiles != NULL)
        map_print_plans(stderr, "fxd-map: ", &map);
    free(buf);
    return TOOL_EXIT_OK;
}
