/*
 * tool.c - exit codes, messages, flag and value parsing shared by the tools.
 */
#include "tool.h"
#include "kernel.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fxdewarp/config.h"
#include "fxdewarp/io.h"
#include "fxdewarp/status.h"

const char tool_exit_codes_help[] =
    "EXIT CODES\n"
    "  0  success\n"
    "  1  usage error (bad flag or value)\n"
    "  2  map file missing, unreadable or invalid (the message gives the fxd status)\n"
    "  3  input unreadable or malformed, including a truncated stream (the\n"
    "     message says how many whole frames were written)\n"
    "  4  input does not match the map (size, pixel format, chroma siting)\n"
    "  5  output could not be written (no partial file is left behind)\n"
    "  6  internal error or out of memory\n"
    "  7  capture device failed or vanished mid-stream (fxd-cam)\n"
    "  8  capture device stalled: no frame within --timeout (fxd-cam)\n";

static const char *g_prog = "fxd";
static const char *g_command = "fxd";

void tool_set_name(const char *prog, const char *command)
{
    g_prog = prog;
    g_command = command != NULL ? command : prog;
}

const char *tool_prog(void)
{
    return g_prog;
}

static void vmsg(const char *fmt, va_list ap)
{
    fprintf(stderr, "%s: ", g_prog);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
}

void tool_msg(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmsg(fmt, ap);
    va_end(ap);
}

int tool_usage(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmsg(fmt, ap);
    va_end(ap);
    fprintf(stderr, "Try '%s --help'.\n", g_command);
    return TOOL_EXIT_USAGE;
}

int tool_fail(int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmsg(fmt, ap);
    va_end(ap);
    return code;
}

int tool_exit_for_input(int status)
{
    switch (status) {
    case FXD_OK: return TOOL_EXIT_OK;
    case FXD_E_NOMEM: case FXD_E_OVERFLOW: case FXD_E_ARG: return TOOL_EXIT_INTERNAL;
    default: return TOOL_EXIT_INPUT;
    }
}

int tool_exit_for_output(int status)
{
    switch (status) {
    case FXD_OK: return TOOL_EXIT_OK;
    case FXD_E_NOMEM: case FXD_E_ARG: return TOOL_EXIT_INTERNAL;
    default: return TOOL_EXIT_OUTPUT;
    }
}

/* ---- Flags ---------------------------------------------------------------- */

void tool_args_init(tool_args *a, int argc, char **argv, int first)
{
    a->argc = argc;
    a->argv = argv;
    a->next = first;
    a->positional_only = 0;
}

int tool_args_next(tool_args *a, const tool_flag *flags, const char **value)
{
    const char *arg;
    const tool_flag *f;

    *value = NULL;
    if (a->next >= a->argc)
        return TOOL_ARG_END;
    arg = a->argv[a->next++];

    if (a->positional_only || arg[0] != '-' || arg[1] == '\0') {
        *value = arg;
        return TOOL_ARG_POSITIONAL;
    }
    if (strcmp(arg, "--") == 0) {
        a->positional_only = 1;
        return tool_args_next(a, flags, value);
    }

    if (arg[1] == '-') {
        const char *name = arg + 2;
        const char *eq = strchr(name, '=');
        size_t n = eq != NULL ? (size_t)(eq - name) : strlen(name);
        for (f = flags; f->name != NULL; f++) {
            if (strlen(f->name) == n && strncmp(f->name, name, n) == 0)
                break;
        }
        if (f->name == NULL) {
            tool_usage("unknown option '--%.*s'", (int)n, name);
            return TOOL_ARG_BAD;
        }
        if (!f->takes_value) {
            if (eq != NULL) {
                tool_usage("option '--%s' takes no value", f->name);
                return TOOL_ARG_BAD;
            }
            return f->id;
        }
        if (eq != NULL) {
            *value = eq + 1;
            return f->id;
        }
        if (a->next >= a->argc) {
            tool_usage("option '--%s' needs a value", f->name);
            return TOOL_ARG_BAD;
        }
        *value = a->argv[a->next++];
        return f->id;
    }

    /* Short option: "-o VALUE" or "-oVALUE"; flags without values alone. */
    for (f = flags; f->name != NULL; f++) {
        if (f->short_name != 0 && f->short_name == arg[1])
            break;
    }
    if (f->name == NULL) {
        tool_usage("unknown option '%s'", arg);
        return TOOL_ARG_BAD;
    }
    if (!f->takes_value) {
        if (arg[2] != '\0') {
            tool_usage("unknown option '%s'", arg);
            return TOOL_ARG_BAD;
        }
        return f->id;
    }
    if (arg[2] != '\0') {
        *value = arg + 2;
        return f->id;
    }
    if (a->next >= a->argc) {
        tool_usage("option '-%c' needs a value", f->short_name);
        return TOOL_ARG_BAD;
    }
    *value = a->argv[a->next++];
    return f->id;
}

const tool_flag tool_help_flags[] = {
    TOOL_HELP_FLAG,
    { NULL, 0, 0, 0 }
};

int tool_cmd_args(const tool_cmd *c, int argc, char **argv, int first, int *exit_code)
{
    tool_args a;
    const char *v, *kernel = NULL;
    int id, rc;
    unsigned g;

    tool_set_name(c->prog, c->command);
    tool_args_init(&a, argc, argv, first);
    while ((id = tool_args_next(&a, c->flags, &v)) != TOOL_ARG_END) {
        if (id == TOOL_ARG_BAD) {
            *exit_code = TOOL_EXIT_USAGE;
            return 0;
        }
        if (id == TOOL_F_HELP) {
            c->help(c->help_text);
            *exit_code = TOOL_EXIT_OK;
            return 0;
        }
        if (id == TOOL_F_OUTPUT && c->output != NULL) {
            *c->output = v;
            continue;
        }
        if (id == TOOL_F_KERNEL) {
            kernel = v;
            continue;
        }
        rc = -1;
        for (g = 0; rc < 0 && g < TOOL_CMD_GROUPS && c->group[g].fn != NULL; g++)
            rc = c->group[g].fn(c->group[g].ctx, id, v);
        if (rc < 0 && id == TOOL_ARG_POSITIONAL)
            rc = tool_usage("unexpected argument '%s'", v);
        else if (rc < 0)
            rc = tool_usage("unexpected option");
        if (rc != 0) {
            *exit_code = rc;
            return 0;
        }
    }
    for (g = 0; g < TOOL_CMD_GROUPS && c->group[g].fn != NULL; g++) {
        const tool_input_arg *in = c->group[g].ctx;
        if (c->group[g].fn == tool_input_group && in->path == NULL && in->need != NULL) {
            *exit_code = tool_usage("%s", in->need);
            return 0;
        }
    }
    if (c->need_output != NULL && c->output != NULL && *c->output == NULL) {
        *exit_code = tool_usage("%s", c->need_output);
        return 0;
    }
    *exit_code = tool_kernel_select(kernel);
    return *exit_code == TOOL_EXIT_OK;
}

int tool_paths_group(void *ctx, int id, const char *value)
{
    tool_paths_arg *pa = ctx;
    if (id != TOOL_ARG_POSITIONAL)
        return -1;
    if (*pa->n == pa->max)
        return tool_usage(pa->too_many, value);
    pa->paths[(*pa->n)++] = value;
    return 0;
}

int tool_flag_once(int id, int first, const char *const *names, unsigned n, unsigned *have)
{
    unsigned bit;
    if (id < first || id - first >= (int)n)
        return -1;
    bit = 1u << (id - first);
    if (*have & bit)
        return tool_usage("%s given twice", names[id - first]);
    *have |= bit;
    return 0;
}

int tool_input_group(void *ctx, int id, const char *value)
{
    tool_input_arg *in = ctx;
    if (id != TOOL_ARG_POSITIONAL)
        return -1;
    if (in->path != NULL)
        return tool_usage("one %s at a time ('%s' and '%s')", in->what, in->path, value);
    in->path = value;
    return 0;
}

/* ---- Values ----------------------------------------------------------------- */

/* Strict unsigned decimal: digits only, no sign, no spaces. */
static int parse_udec(const char *s, const char **end, unsigned long *out)
{
    unsigned long v = 0;
    const char *p = s;
    if (!isdigit((unsigned char)*p))
        return -1;
    while (isdigit((unsigned char)*p)) {
        unsigned d = (unsigned)(*p - '0');
        if (v > (0xFFFFFFFFul - d) / 10u)
            return -1;
        v = v * 10u + d;
        p++;
    }
    *end = p;
    *out = v;
    return 0;
}

int tool_parse_size(const char *what, const char *s, uint32_t *w, uint32_t *h)
{
    const char *p;
    unsigned long a, b;
    if (parse_udec(s, &p, &a) != 0 || (*p != 'x' && *p != 'X') ||
        parse_udec(p + 1, &p, &b) != 0 || *p != '\0')
        return tool_usage("%s: '%s' is not a size WxH (e.g. 1920x1080)", what, s);
    if (a < 1 || b < 1 || a > FXD_MAX_DIM || b > FXD_MAX_DIM)
        return tool_usage("%s: %s is out of range (each side 1..%u)", what, s,
                          (unsigned)FXD_MAX_DIM);
    *w = (uint32_t)a;
    *h = (uint32_t)b;
    return 0;
}

int tool_parse_uint(const char *what, const char *s, unsigned long lo, unsigned long hi,
                    unsigned long *out)
{
    const char *p;
    unsigned long v;
    if (parse_udec(s, &p, &v) != 0 || *p != '\0')
        return tool_usage("%s: '%s' is not a whole number", what, s);
    if (v < lo || v > hi)
        return tool_usage("%s: %lu is out of range (%lu..%lu)", what, v, lo, hi);
    *out = v;
    return 0;
}

/* A finite number; *rest points after it. */
static int parse_number(const char *s, const char **rest, double *out)
{
    char *end;
    double v;
    if (*s == '\0' || isspace((unsigned char)*s))
        return -1;
    errno = 0;
    v = strtod(s, &end);
    if (end == s || errno == ERANGE || !isfinite(v))
        return -1;
    /* strtod accepts "inf", "nan" and hex floats; only plain decimals here. */
    {
        const char *q;
        for (q = s; q < end; q++) {
            if (!isdigit((unsigned char)*q) && *q != '.' && *q != '-' && *q != '+' &&
                *q != 'e' && *q != 'E')
                return -1;
        }
    }
    *rest = end;
    *out = v;
    return 0;
}

int tool_parse_pixels(const char *what, const char *s, double *out)
{
    const char *rest;
    double v;
    if (parse_number(s, &rest, &v) != 0 || (*rest != '\0' && strcmp(rest, "px") != 0))
        return tool_usage("%s: '%s' is not a number of pixels", what, s);
    *out = v;
    return 0;
}

int tool_parse_angle(const char *what, const char *s, double *out_deg)
{
    const char *rest;
    double v;
    if (parse_number(s, &rest, &v) != 0)
        return tool_usage("%s: '%s' is not an angle (degrees, e.g. 180 or 180deg or 3.1416rad)",
                          what, s);
    if (*rest == '\0' || strcmp(rest, "deg") == 0 || strcmp(rest, "d") == 0)
        *out_deg = v;
    else if (strcmp(rest, "rad") == 0)
        *out_deg = v * (180.0 / 3.14159265358979323846);
    else
        return tool_usage("%s: unknown angle unit '%s' (use deg or rad)", what, rest);
    return 0;
}

int tool_parse_number(const char *what, const char *s, double *out)
{
    const char *rest;
    double v;
    if (parse_number(s, &rest, &v) != 0 || *rest != '\0')
        return tool_usage("%s: '%s' is not a number", what, s);
    *out = v;
    return 0;
}

int tool_parse_numbers(const char *what, const char *s, double *out, unsigned max,
                       unsigned *count)
{
    const char *p = s;
    unsigned n = 0;
    for (;;) {
        double v;
        if (n == max)
            return tool_usage("%s: '%s' has more than %u numbers", what, s, max);
        if (parse_number(p, &p, &v) != 0 || (*p != ',' && *p != '\0'))
            return tool_usage("%s: '%s' is not a list of numbers separated by commas", what, s);
        out[n++] = v;
        if (*p == '\0')
            break;
        p++;
    }
    *count = n;
    return 0;
}

/* An angle at s, ended by `stop` or the end: degrees into *deg, or -1. */
static int parse_angle_at(const char *s, char stop, const char **end, double *deg)
{
    const char *rest, *e;
    double v;
    size_t n;
    if (parse_number(s, &rest, &v) != 0)
        return -1;
    e = strchr(rest, stop);
    if (e == NULL)
        e = rest + strlen(rest);
    n = (size_t)(e - rest);
    if (n == 0 || (n == 3 && strncmp(rest, "deg", 3) == 0) || (n == 1 && rest[0] == 'd'))
        *deg = v;
    else if (n == 3 && strncmp(rest, "rad", 3) == 0)
        *deg = v * (180.0 / 3.14159265358979323846);
    else
        return -1;
    *end = e;
    return 0;
}

int tool_parse_angle_pair(const char *what, const char *s, double *a0, double *a1)
{
    const char *p;
    if (parse_angle_at(s, ',', &p, a0) != 0 || *p != ',' ||
        parse_angle_at(p + 1, '\0', &p, a1) != 0 || *p != '\0')
        return tool_usage("%s: '%s' is not a pair of angles A0,A1 (degrees, e.g. -90,90)",
                          what, s);
    return 0;
}

int tool_parse_point(const char *what, const char *s, double *x, double *y)
{
    const char *rest;
    double a, b;
    if (parse_number(s, &rest, &a) != 0)
        goto bad;
    if (strncmp(rest, "px", 2) == 0)
        rest += 2;
    if (*rest != ',')
        goto bad;
    if (parse_number(rest + 1, &rest, &b) != 0)
        goto bad;
    if (*rest != '\0' && strcmp(rest, "px") != 0)
        goto bad;
    *x = a;
    *y = b;
    return 0;
bad:
    return tool_usage("%s: '%s' is not a point x,y (e.g. 959.5,959.5)", what, s);
}

int tool_parse_fill(const char *what, const char *s, uint8_t v[4], unsigned *count)
{
    const char *p = s;
    unsigned n = 0;
    for (;;) {
        unsigned long x;
        if (n == 4 || parse_udec(p, &p, &x) != 0 || x > 255)
            goto bad;
        v[n++] = (uint8_t)x;
        if (*p == '\0')
            break;
        if (*p != ',')
            goto bad;
        p++;
    }
    if (n < 3)
        goto bad;
    *count = n;
    return 0;
bad:
    return tool_usage("%s: '%s' is not a fill v0,v1,v2[,v3] of values 0..255", what, s);
}

int tool_parse_choice(const char *what, const char *s, const char *const *names)
{
    int i;
    char list[256];
    size_t used = 0;
    for (i = 0; names[i] != NULL; i++) {
        if (strcmp(s, names[i]) == 0)
            return i;
    }
    list[0] = '\0';
    for (i = 0; names[i] != NULL; i++) {
        int k = snprintf(list + used, sizeof list - used, "%s%s", i ? "|" : "", names[i]);
        if (k < 0 || (size_t)k >= sizeof list - used)
            break;
        used += (size_t)k;
    }
    tool_usage("%s: '%s' is not one of %s", what, s, list);
    return -1;
}

int tool_parse_unsigned(const char *what, const char *s, unsigned lo, unsigned hi,
                        unsigned *out)
{
    unsigned long v;
    int rc = tool_parse_uint(what, s, lo, hi, &v);
    if (rc == 0)
        *out = (unsigned)v;
    return rc;
}

int tool_parse_index(const char *what, const char *s, const char *const *names, int *index)
{
    int i = tool_parse_choice(what, s, names);
    if (i < 0)
        return TOOL_EXIT_USAGE;
    *index = i;
    return 0;
}

/* ---- Helpers ---------------------------------------------------------------- */

int tool_has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), m = strlen(ext), i;
    if (n < m)
        return 0;
    for (i = 0; i < m; i++) {
        if (tolower((unsigned char)path[n - m + i]) != tolower((unsigned char)ext[i]))
            return 0;
    }
    return 1;
}

const char *tool_siting_name(unsigned siting)
{
    switch (siting) {
    case FXD_SITING_NONE: return "none";
    case FXD_SITING_CENTER: return "jpeg";
    case FXD_SITING_LEFT: return "mpeg2";
    case FXD_SITING_TOPLEFT: return "paldv";
    case FXD_SITING_422: return "422";
    default: return "unknown";
    }
}

const char *tool_entry_format_name(unsigned efmt)
{
    switch (efmt) {
    case FXD_EFMT_COORD_U16: return "u16 coord";
    case FXD_EFMT_COORD_U24: return "u24 coord";
    case FXD_EFMT_WEIGHTS_U16: return "u16 weights";
    case FXD_EFMT_VERTEX_S16: return "s16 vertex";
    case FXD_EFMT_VERTEX_S24: return "s24 vertex";
    case FXD_EFMT_SPAN_U32: return "u32 span";
    default: return "none";
    }
}

static int shell_safe(unsigned char c)
{
    return isalnum(c) || strchr("_./:=,+-@%^", c) != NULL || c >= 0x80;
}

char *tool_join_command(int argc, char **argv)
{
    size_t cap = 1;
    int i;
    char *out, *p;

    for (i = 0; i < argc; i++)
        cap += 3 + 4 * strlen(argv[i]); /* worst case: every byte "'\''" */
    out = malloc(cap);
    if (out == NULL)
        return NULL;
    p = out;
    for (i = 0; i < argc; i++) {
        const char *a = argv[i];
        const unsigned char *q;
        int quote = a[0] == '\0';
        if (i == 0) {
            const char *slash = strrchr(a, '/');
            if (slash != NULL && slash[1] != '\0')
                a = slash + 1;
        } else {
            *p++ = ' ';
        }
        for (q = (const unsigned char *)a; *q; q++) {
            if (!shell_safe(*q))
                quote = 1;
        }
        if (quote)
            *p++ = '\'';
        for (q = (const unsigned char *)a; *q; q++) {
            if (*q < 0x20 || *q == 0x7F) {
                *p++ = '?';
            } else if (*q == '\'' && quote) {
                memcpy(p, "'\\''", 4);
                p += 4;
            } else {
                *p++ = (char)*q;
            }
        }
        if (quote)
            *p++ = '\'';
    }
    *p = '\0';
    return out;
}

int tool_write_error(const char *path, int st, int e)
{
    if (st == FXD_E_IO)
        return tool_fail(TOOL_EXIT_OUTPUT, "%s: cannot write: %s", path, strerror(e));
    return tool_fail(tool_exit_for_output(st), "%s: cannot write: %s (status %d)", path,
                     fxd_status_str(st), st);
}

int tool_write_file(const char *path, const void *buf, size_t len)
{
    int st = fxd_file_write_atomic(path, buf, len), e = errno;
    return st == FXD_OK ? TOOL_EXIT_OK : tool_write_error(path, st, e);
}

int tool_load_map(const char *path, fxd_map *map, uint8_t **buf, size_t *len)
{
    /* A map's declared size is a u32. */
    size_t max = (size_t)-1 > 0xFFFFFFFFu ? (size_t)0xFFFFFFFFu : (size_t)-1;
    int st;
    *buf = NULL;
    *len = 0;
    st = fxd_file_read(path, max, buf, len);
    if (st != FXD_OK) {
        if (st == FXD_E_NOMEM)
            return tool_fail(TOOL_EXIT_INTERNAL, "%s: out of memory reading the map", path);
        if (st == FXD_E_IO)
            return tool_fail(TOOL_EXIT_MAP, "%s: cannot read map: %s", path, strerror(errno));
        return tool_fail(TOOL_EXIT_MAP, "%s: cannot read map: %s (status %d)", path,
                         fxd_status_str(st), st);
    }
    st = fxd_map_open(map, *buf, *len);
    if (st != FXD_OK) {
        free(*buf);
        *buf = NULL;
        return tool_fail(TOOL_EXIT_MAP, "%s: invalid map: %s (status %d)", path,
                         fxd_status_str(st), st);
    }
    return TOOL_EXIT_OK;
}

int tool_read_stream(FILE *fp, size_t max_len, uint8_t **out, size_t *out_len)
{
    size_t cap = 64 * 1024, len = 0;
    uint8_t *buf = malloc(cap);
    *out = NULL;
    *out_len = 0;
    if (buf == NULL)
        return FXD_E_NOMEM;
    for (;;) {
        size_t n;
        if (len == cap) {
            uint8_t *nb;
            if (cap > max_len || cap > (size_t)-1 / 2) {
                free(buf);
                return FXD_E_SIZE;
            }
            nb = realloc(buf, cap * 2);
            if (nb == NULL) {
                free(buf);
                return FXD_E_NOMEM;
            }
            buf = nb;
            cap *= 2;
        }
        n = fread(buf + len, 1, cap - len, fp);
        len += n;
        if (len > max_len) {
            free(buf);
            return FXD_E_SIZE;
        }
        if (n == 0) {
            if (ferror(fp)) {
                int e = errno;
                free(buf);
                errno = e;
                return FXD_E_IO;
            }
            break;
        }
    }
    *out = buf;
    *out_len = len;
    return FXD_OK;
}

double tool_now(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0)
        return 0.0;
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}
