/*
 * tools/common/lensargs.h - the lens flags of every tool that needs a
 * lens (fxd-map gen, render and lens write so far): either a lens
 * description file (--lens FILE, docs/lens.md), the one way every tool
 * names a measured lens, or the model given by flags (--src, --proj, --fov,
 * --radius, --focal, --fx/--fy, --skew, --center, --dist).
 *
 * Thin like the rest of the tools: the lens is built and checked by the
 * library (fxd_lens_init_*, fxd_distortion_init, fxd_lens_set_distortion,
 * fxd_lens_fit_fov, fxd_lensfile_parse); here are the flags, their
 * combinations and the messages.
 */
#ifndef FXD_TOOL_LENSARGS_H
#define FXD_TOOL_LENSARGS_H

#include <stddef.h>
#include <stdint.h>

#include "fxdewarp/circle.h"
#include "fxdewarp/io.h"
#include "fxdewarp/lensfile.h"
#include "fxdewarp/model.h"

/* Flag ids, above any tool's own (tool_flag.id). */
enum tool_lens_flag_id {
    TOOL_LF_LENS = 1000, TOOL_LF_SRC, TOOL_LF_PROJ, TOOL_LF_FOV, TOOL_LF_RADIUS,
    TOOL_LF_FOCAL, TOOL_LF_FX, TOOL_LF_FY, TOOL_LF_SKEW, TOOL_LF_CENTER, TOOL_LF_DIST,
    TOOL_LF_FRAME
};

/** The lens flags, for a tool's tool_flag table (put them before its end entry). */
#define TOOL_LENS_FLAGS                                                                      \
    { "lens", 0, 1, TOOL_LF_LENS }, { "src", 0, 1, TOOL_LF_SRC },                             \
    { "proj", 0, 1, TOOL_LF_PROJ }, { "fov", 0, 1, TOOL_LF_FOV },                             \
    { "radius", 0, 1, TOOL_LF_RADIUS }, { "focal", 0, 1, TOOL_LF_FOCAL },                     \
    { "fx", 0, 1, TOOL_LF_FX }, { "fy", 0, 1, TOOL_LF_FY }, { "skew", 0, 1, TOOL_LF_SKEW },   \
    { "center", 0, 1, TOOL_LF_CENTER }, { "dist", 0, 1, TOOL_LF_DIST },                       \
    { "frame", 0, 1, TOOL_LF_FRAME }

/** The --help paragraph of the lens flags. */
extern const char tool_lens_help[];

typedef struct tool_lens_args {
    const char *file;           /* --lens FILE, or NULL */
    const char *model_flag;     /* the first model flag given ("--src"), or NULL */
    unsigned have;              /* LA_* bits of lensargs.c */
    int proj;                   /* fxd_projection */
    uint32_t w, h;
    double fov_deg;             /* --fov (default 180) */
    int fov_fit;                /* --fov fit */
    double radius, focal, fx, fy, skew, cx, cy;
    fxd_distortion dist;        /* --dist */
    int center_auto;            /* --center auto: the image circle's centre in --frame */
    const char *frame;          /* --frame IMAGE, a frame from the camera, or NULL */
    int frame_ok;               /* set by a tool that uses --frame itself (a preview's
                                   background): then it needs no --center auto */
    int have_circle;            /* set by tool_lens_build for --center auto */
    fxd_circle circle;          /* the circle found in the frame */
} tool_lens_args;

void tool_lens_args_init(tool_lens_args *la);

/** Handle flag `id` with value `v`: -1 when it is no lens flag, 0 when
 *  taken, else the exit code (a usage message was printed). */
int tool_lens_flag(tool_lens_args *la, int id, const char *v);

/** tool_lens_flag as a flag group of a tool_cmd (ctx: the tool_lens_args). */
int tool_lens_group(void *la, int id, const char *v);

/** The projections' names in fxd_projection order, NULL last (--proj). */
extern const char *const tool_proj_names[];

/** 1 when any lens flag (--lens included) was given. */
int tool_lens_given(const tool_lens_args *la);

/**
 * Build the lens the flags describe, or read the --lens file. *prov gets
 * the file's provenance, or "nominal" with no text for a lens from flags.
 * Returns 0, or an exit code after printing why: 1 for flags that do not
 * go together or values out of range (a distortion that folds inside the
 * field says where, and the widest --fov it allows), 3 for a lens file
 * that cannot be read or is not valid ("FILE:LINE: message"), 6 internal.
 */
int tool_lens_build(tool_lens_args *la, fxd_lens *lens, fxd_lens_provenance *prov);

/** Read an image file (PNG, PGM, PPM) for image-circle detection or as a
 *  preview background. 0, or 3 (6 for memory) after printing why. */
int tool_load_frame(const char *path, fxd_host_image *img);

/** Find the image circle in `img` (fxd_circle_detect_fast for `fast`, else
 *  fxd_circle_detect). 0, or 3 ("IMAGE: no image circle found ...") or 6
 *  after printing why; `name` names the image in messages. */
int tool_detect_circle(const char *name, const fxd_host_image *img, int fast,
                       const fxd_circle_opts *opts, fxd_circle *c);

/** Read and parse a lens file ("-": stdin). 0, or 3 ("FILE:LINE: message")
 *  or 6 after printing why. */
int tool_lens_read(const char *path, fxd_lens *lens, fxd_lens_provenance *prov);

/** One line describing the lens, for provenance text and summaries, e.g.
 *  "equidistant, src 1920x1920, fov 180 deg, radius 960 px (f 611.154981
 *  px), center 959.5,959.5" (la may be NULL: the lens alone). */
void tool_lens_describe(const tool_lens_args *la, const fxd_lens *lens, char *buf, size_t n);

/** The "key: value" lines a map's text block records about the lens:
 *  "lens: ..." and, for --lens, "lens-file: FILE" and "lens-provenance:
 *  KIND text", for --center auto "lens-circle: FRAME: ..." (the circle
 *  found). Each line ends with a newline. */
void tool_lens_text(const tool_lens_args *la, const fxd_lens *lens,
                    const fxd_lens_provenance *prov, char *buf, size_t n);

/** Coefficient names of a distortion model ("k1 k2 k3 k4") and the counts
 *  it takes ("4, 5, 8, 12 or 14"), for messages. */
const char *tool_dist_coeff_names(fxd_distortion_model m);
const char *tool_dist_coeff_counts(fxd_distortion_model m);

#endif /* FXD_TOOL_LENSARGS_H */
