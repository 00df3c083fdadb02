/*
 * tools/map/map.h - what the subcommands of fxd-map share. Each subcommand
 * is one file of tools/map/ (gen.c, info.c, ...), their help texts are
 * help.c, and tools/fxd-map.c picks one by name. The flags are read by
 * tool_cmd_args (tools/common/tool.c) with the lens and view flag groups
 * of tools/common/lensargs.c and viewargs.c.
 */
#ifndef FXD_TOOL_MAP_H
#define FXD_TOOL_MAP_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "fxdewarp/lensfile.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/model.h"

#include "../common/lensargs.h"
#include "../common/viewargs.h"

#define PI 3.14159265358979323846
#define RAD (PI / 180.0)

/* The subcommands: argv[first..] are their arguments; each returns the
 * exit code (tool.h). */
int map_gen(int argc, char **argv, int first);
int map_info(int argc, char **argv, int first);
int map_tiles(int argc, char **argv, int first);
int map_emit_c(int argc, char **argv, int first);
int map_render(int argc, char **argv, int first);
int map_lens_write(int argc, char **argv, int first);
int map_lens_import(int argc, char **argv, int first);
int map_lens_info(int argc, char **argv, int first);
int map_detect(int argc, char **argv, int first);
int map_preview(int argc, char **argv, int first);

/* The help texts (help.c): 'fxd-map --help' prints the overview, then
 * gen's; 'fxd-map lens --help' the lens commands'. */
extern const char map_help_main[], map_help_gen[], map_help_info[], map_help_emit_c[],
    map_help_tiles[], map_help_render[], map_help_lens[], map_help_lens_write[],
    map_help_lens_import[], map_help_lens_info[], map_help_detect[], map_help_preview[];

/** Print a help text with the lens flags' paragraph in place of its "%s",
 *  then the exit codes (a tool_cmd's help). */
void map_print_help(const char *text);

/* ---- What several subcommands do alike ------------------------------------- */

/** The view flags' combinations (tool_view_check), the lens
 *  (tool_lens_build), then its views (tool_view_build): 0 or the exit code. */
int map_build_views(tool_view_args *va, tool_lens_args *la, fxd_lens *lens,
                    fxd_lens_provenance *prov, fxd_view views[4], unsigned *n,
                    fxd_layout *layout, const char **layout_kind);

/** A command with two outputs, -o OUT_NAME and OTHER_FLAG OTHER_NAME: at
 *  least one, and not both on stdout. 0, or 1 after the usage message. */
int map_two_outputs(const char *out, const char *out_name, const char *other,
                    const char *other_flag, const char *other_name);

/** Open a map this command made with the reader, before it is written
 *  (defence in depth): 0, or after freeing buf 6 ("internal error: WHAT
 *  does not validate: ..."). */
int map_reopen(fxd_map *map, uint8_t *buf, size_t len, const char *what);

/** Write text[len], which a library writer made with status `st`, to path
 *  and free it: 0, 5, or 6 for a writer that failed ("cannot write WHAT:
 *  ..."). */
int map_write_made(const char *path, int st, char *text, size_t len, const char *what);

/* ---- Tile plans (gen --tile-plan, tiles, info) ---------------------------- */

/** The refusal of a tile plan for a packed 4:2:2 map: 1 after the message. */
int map_no_plan_422(void);

/** Replace *buf (a built or loaded map, malloc'ed) by the map with a tile
 *  plan of tw x th output tiles. 0, or after printing why 1 or 6; *buf is
 *  then freed and NULL. */
int map_add_plan(uint8_t **buf, size_t *len, uint32_t tw, uint32_t th);

/** One line a plane with a tile plan: "PREFIXfull-plane tile plan 64x32:
 *  30x34 tiles (...), largest source tile 70x56 (3920 px), the tiles read
 *  1.230 x the source plane per frame". */
void map_print_plans(FILE *f, const char *prefix, const fxd_map *map);

/* ---- Lens files (lens write, lens import, detect) -------------------------- */

/** Write `lens` as a lens file; `bad_lens_exit` is the exit code when the
 *  lens cannot be stored (its values beyond the file's ranges). */
int map_write_lens_file(const char *path, const fxd_lens *lens,
                        const fxd_lens_provenance *prov, int bad_lens_exit);

/** "fxd-map: wrote PATH: LENS; provenance KIND text" on stderr. */
void map_lens_summary(const char *path, const tool_lens_args *la, const fxd_lens *lens,
                      const fxd_lens_provenance *prov);

#endif /* FXD_TOOL_MAP_H */
