/*
 * lens_write.c - fxd-map lens write: the lens the flags describe as a lens
 * file (fxd_lensfile_write), checked as the reader checks it.
 */
#include <stdio.h>
#include <string.h>

#include "fxdewarp/lensfile.h"
#include "fxdewarp/model.h"

#include "../common/lensargs.h"
#include "../common/tool.h"
#include "map.h"

enum { F_PROVENANCE = 1 };

static const tool_flag lens_write_flags[] = {
    TOOL_OUTPUT_FLAG, TOOL_HELP_FLAG,
    { "provenance", 0, 1, F_PROVENANCE }, TOOL_LENS_FLAGS,
    { NULL, 0, 0, 0 }
};

typedef struct lens_write_args {
    const char *out_path, *prov_arg;
} lens_write_args;

static int lens_write_flag(void *ctx, int id, const char *v)
{
    lens_write_args *w = ctx;
    switch (id) {
    case F_PROVENANCE: w->prov_arg = v; return 0;
    default: return -1;
    }
}

/* "KIND text": the source word, then optional free text. */
static int parse_provenance(const char *v, fxd_lens_provenance *prov)
{
    char kind[16];
    size_t n = strcspn(v, " \t"), m;
    const char *t = v + n;
    int s;
    while (*t == ' ' || *t == '\t')
        t++;
    m = strlen(t);
    while (m > 0 && (t[m - 1] == ' ' || t[m - 1] == '\t'))
        m--;
    s = -1;
    if (n < sizeof kind) {
        memcpy(kind, v, n);
        kind[n] = '\0';
        s = fxd_lens_source_from_name(kind);
    }
    if (s < 0)
        return tool_usage("--provenance \"%s\": the first word says how the lens was obtained: "
                          "calibrated, detected, datasheet, opencv or nominal (free text may "
                          "follow)", v);
    if (m >= FXD_LENSFILE_TEXT_MAX)
        return tool_usage("--provenance: the text after '%s' is %lu bytes; a lens file holds "
                          "at most %u", kind, (unsigned long)m,
                          (unsigned)FXD_LENSFILE_TEXT_MAX - 1u);
    memset(prov, 0, sizeof *prov);
    prov->source = (fxd_lens_source)s;
    memcpy(prov->text, t, m);
    prov->text[m] = '\0';
    return 0;
}

int map_lens_write(int argc, char **argv, int first)
{
    lens_write_args w = { NULL, NULL };
    tool_lens_args la;
    tool_cmd cmd = { "fxd-map", "fxd-map lens write", lens_write_flags, map_print_help,
                     map_help_lens_write, &w.out_path, "-o LENS is required",
                     { { lens_write_flag, &w }, { tool_lens_group, &la } } };
    fxd_lens lens;
    fxd_lens_provenance prov;
    int rc;

    tool_lens_args_init(&la);
    if (!tool_cmd_args(&cmd, argc, argv, first, &rc))
        return rc;
    if (!tool_lens_given(&la))
        return tool_usage("which lens? give --src WxH and the lens flags, or --lens FILE");
    if ((rc = tool_lens_build(&la, &lens, &prov)) != 0)
        return rc;
    if (w.prov_arg != NULL && (rc = parse_provenance(w.prov_arg, &prov)) != 0)
        return rc;
    if ((rc = map_write_lens_file(w.out_path, &lens, &prov, TOOL_EXIT_USAGE)) != 0)
        return rc;
    map_lens_summary(w.out_path, &la, &lens, &prov);
    return TOOL_EXIT_OK;
}
