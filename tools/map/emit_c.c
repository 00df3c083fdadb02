/*
 * emit_c.c - fxd-map emit-c: a map file as C source for a firmware build
 * (fxd_map_emit_c), validated first.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/mapfile.h"
#include "fxdewarp/status.h"

#include "../common/tool.h"
#include "map.h"

static const char help_emit_c[] =
    "Usage: fxd-map emit-c NAME MAP -o OUT.c [--note TEXT]\n"
    "\n"
    "Write a map file as C source for a firmware build: a header comment (size,\n"
    "dimensions, planes, provenance text, how to use it), then\n"
    "  const uint8_t NAME[LEN] (aligned to 16 bytes) = { ... };\n"
    "  const size_t NAME_len = LEN;\n"
    "so the map stays in flash and fxd_map_open() validates it where it lies.\n"
    "The map is validated first; an invalid one is refused with exit code 2.\n"
    "\n"
    "  NAME                 C identifier of the array: [A-Za-z_][A-Za-z0-9_]*, not a\n"
    "                       C keyword, not starting with '__' or '_' and a capital\n"
    "  MAP                  the map file ('-' for stdin)\n"
    "  -o, --output OUT.c   the C file to write ('-' for stdout) (required)\n"
    "  --note TEXT          one line put first as a comment, e.g. the command that\n"
    "                       regenerates the file (no newline, no '*/')\n"
    "  -h, --help           this help\n"
    "\n"
    "Examples:\n"
    "  fxd-map emit-c my_view_map view.fxdmap -o my_view_map.c\n"
    "  fxd-map emit-c my_view_map view.fxdmap -o my_view_map.c --note 'make maps'\n"
    "\n";

enum { F_OUTPUT = 1, F_NOTE, F_HELP };

static const tool_flag emit_flags[] = {
    { "output", 'o', 1, F_OUTPUT }, { "note", 0, 1, F_NOTE }, { "help", 'h', 0, F_HELP },
    { NULL, 0, 0, 0 }
};

typedef struct emit_args {
    const char *name, *path, *out_path, *note;
} emit_args;

static int emit_flag(void *ctx, int id, const char *v)
{
    emit_args *e = ctx;
    switch (id) {
    case F_OUTPUT: e->out_path = v; return 0;
    case F_NOTE: e->note = v; return 0;
    case TOOL_ARG_POSITIONAL:
        if (e->name == NULL)
            e->name = v;
        else if (e->path == NULL)
            e->path = v;
        else
            return tool_usage("unexpected argument '%s' (fxd-map emit-c NAME MAP -o OUT.c)", v);
        return 0;
    default: return -1;
    }
}

int map_emit_c(int argc, char **argv, int first)
{
    emit_args e = { NULL, NULL, NULL, NULL };
    tool_cmd cmd = { "fxd-map", "fxd-map emit-c", emit_flags, F_HELP, map_print_help,
                     help_emit_c, { { emit_flag, &e } } };
    fxd_map map;
    uint8_t *buf;
    size_t len, clen = 0, all_len;
    char *ctext = NULL, *all;
    int rc, st;

    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;
    if (e.name == NULL || e.path == NULL)
        return tool_usage("which name and map? (fxd-map emit-c NAME MAP -o OUT.c)");
    if (e.out_path == NULL)
        return tool_usage("-o OUT.c is required");
    if (e.note != NULL && (strstr(e.note, "*/") != NULL || strchr(e.note, '\n') != NULL))
        return tool_usage("--note: one line without \"*/\"");
    rc = tool_load_map(e.path, &map, &buf, &len);
    if (rc != TOOL_EXIT_OK)
        return rc;
    st = fxd_map_emit_c(e.name, buf, len, &ctext, &clen);
    free(buf);
    if (st == FXD_E_ARG)
        return tool_usage("'%s' is not a C identifier a program may define", e.name);
    if (st != FXD_OK)
        return tool_fail(st == FXD_E_NOMEM ? TOOL_EXIT_INTERNAL : TOOL_EXIT_MAP,
                         "%s: cannot write as C: %s (status %d)", e.path, fxd_status_str(st), st);
    all = ctext;
    all_len = clen;
    if (e.note != NULL) {
        all_len = strlen(e.note) + clen + 8u;
        all = malloc(all_len);
        if (all == NULL) {
            free(ctext);
            return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
        }
        all_len = (size_t)snprintf(all, all_len, "/* %s */\n%s", e.note, ctext);
        free(ctext);
    }
    rc = tool_write_file(e.out_path, all, all_len);
    free(all);
    return rc;
}
