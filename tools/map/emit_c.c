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

enum { F_NOTE = 1 };

static const tool_flag emit_flags[] = {
    TOOL_OUTPUT_FLAG, { "note", 0, 1, F_NOTE }, TOOL_HELP_FLAG,
    { NULL, 0, 0, 0 }
};

typedef struct emit_args {
    const char *name, *path, *out_path, *note;
} emit_args;

static int emit_flag(void *ctx, int id, const char *v)
{
    emit_args *e = ctx;
    switch (id) {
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
    tool_cmd cmd = { "fxd-map", "fxd-map emit-c", emit_flags, map_print_help, map_help_emit_c,
                     &e.out_path, NULL, { { emit_flag, &e } } };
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
