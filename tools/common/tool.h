/*
 * tools/common/tool.h - what every fxd-* command-line tool shares: the exit
 * code table, error reporting, a small flag parser and value parsers
 * ("WxH", "x,y", numbers with units, fill lists).
 *
 * Tools are thin: they parse flags, call the library and report. Nothing
 * here is geometry or remapping; see pixconv.h for the I/O-side pixel glue.
 */
#ifndef FXD_TOOL_H
#define FXD_TOOL_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "fxdewarp/image.h"
#include "fxdewarp/mapfile.h"

/* ---- Exit codes (the same table in every tool, --help and docs/tools.md) */

enum tool_exit {
    TOOL_EXIT_OK = 0,        /* success */
    TOOL_EXIT_USAGE = 1,     /* bad flag or value */
    TOOL_EXIT_MAP = 2,       /* map file missing, unreadable or invalid */
    TOOL_EXIT_INPUT = 3,     /* input unreadable or malformed, truncated stream */
    TOOL_EXIT_MISMATCH = 4,  /* input does not match the map (size, format, siting) */
    TOOL_EXIT_OUTPUT = 5,    /* output could not be written */
    TOOL_EXIT_INTERNAL = 6,  /* internal error, out of memory */
    TOOL_EXIT_DEVICE = 7,    /* capture device failed or vanished mid-stream (fxd-cam) */
    TOOL_EXIT_STALL = 8      /* capture device stalled: no frame within the deadline (fxd-cam) */
};

/** The EXIT CODES paragraph every --help ends with. */
extern const char tool_exit_codes_help[];

#if defined(__GNUC__)
#define TOOL_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define TOOL_PRINTF(a, b)
#endif

/* ---- Reporting ---------------------------------------------------------- */

/** Set the program name used as the message prefix ("fxd-map") and the
 *  command named in "Try '... --help'" hints ("fxd-map gen"). */
void tool_set_name(const char *prog, const char *command);
const char *tool_prog(void);

/** Print "prog: message\n" to stderr. */
void tool_msg(const char *fmt, ...) TOOL_PRINTF(1, 2);

/** Print "prog: message" and the --help hint; returns TOOL_EXIT_USAGE. */
int tool_usage(const char *fmt, ...) TOOL_PRINTF(1, 2);

/** Print "prog: message" and return `code` (for `return tool_fail(...)`). */
int tool_fail(int code, const char *fmt, ...) TOOL_PRINTF(2, 3);

/** Exit code for a library status met while reading input (3), except
 *  FXD_E_NOMEM / FXD_E_OVERFLOW / FXD_E_ARG which are internal (6). */
int tool_exit_for_input(int status);

/** Exit code for a library status met while writing output (5), except
 *  FXD_E_NOMEM and FXD_E_ARG (6). */
int tool_exit_for_output(int status);

/* ---- Flag parsing --------------------------------------------------------- */

typedef struct tool_flag {
    const char *name;   /* long name without "--", e.g. "src" */
    char short_name;    /* 'o', or 0 */
    int takes_value;    /* 1: "--name V", "--name=V", "-o V", "-oV" */
    int id;             /* > 0, returned by tool_args_next */
} tool_flag;

typedef struct tool_args {
    int argc;
    char **argv;
    int next;           /* index of the next argument */
    int positional_only;/* set after "--" */
} tool_args;

#define TOOL_ARG_END 0          /* no more arguments */
#define TOOL_ARG_POSITIONAL (-1) /* *value is a positional argument ("-" included) */
#define TOOL_ARG_BAD (-2)       /* unknown flag or missing value; message printed */

void tool_args_init(tool_args *a, int argc, char **argv, int first);

/** Next flag id (with *value for flags that take one), a positional
 *  argument, the end, or TOOL_ARG_BAD (after printing a usage message).
 *  `flags` ends with a zero entry. */
int tool_args_next(tool_args *a, const tool_flag *flags, const char **value);

/* ---- A command's argument loop -------------------------------------------- */

/** One group of a command's flags (its own, the lens flags, the view flags):
 *  takes flag `id` (> 0) with `value` (NULL for a flag without one), or a
 *  positional argument (id TOOL_ARG_POSITIONAL). 0 when taken, -1 when it
 *  is not this group's, else the exit code to return (a message printed). */
typedef int (*tool_flag_fn)(void *ctx, int id, const char *value);

typedef struct tool_flag_group {
    tool_flag_fn fn;    /* NULL ends the list */
    void *ctx;
} tool_flag_group;

#define TOOL_CMD_GROUPS 4

/* The flags every command has, with ids between a tool's own (from 1) and
 * the lens flags' (lensargs.h). */
enum { TOOL_F_HELP = 900, TOOL_F_OUTPUT, TOOL_F_KERNEL };
#define TOOL_HELP_FLAG { "help", 'h', 0, TOOL_F_HELP }
#define TOOL_OUTPUT_FLAG { "output", 'o', 1, TOOL_F_OUTPUT }
/* --kernel K (kernel.h): in the table of a command that remaps */
#define TOOL_KERNEL_FLAG { "kernel", 0, 1, TOOL_F_KERNEL }

/** The flag table of a command that has no flag but --help. */
extern const tool_flag tool_help_flags[];

typedef struct tool_cmd {
    const char *prog;       /* "fxd-map": the message prefix (tool_set_name) */
    const char *command;    /* "fxd-map gen": named in "Try '... --help'" */
    const tool_flag *flags; /* every flag of the command (TOOL_HELP_FLAG, and
                               TOOL_OUTPUT_FLAG with `output`), zero entry last */
    void (*help)(const char *text); /* prints the help text for --help */
    const char *help_text;
    const char **output;    /* where -o's value goes (given again, the last), or NULL */
    const char *need_output; /* the usage message when -o is required and missing, or NULL */
    tool_flag_group group[TOOL_CMD_GROUPS]; /* asked in order, the first that takes it */
} tool_cmd;

/**
 * The argument loop of every command: sets the tool's name, then takes
 * --help, -o and --kernel (selected at the end, or FXD_KERNEL without the
 * flag: kernel.h), and hands every other flag and positional argument of
 * argv[first..] to c->group in order. At the end, a required input
 * (tool_input_group) or -o that is missing is a usage error, the input
 * first. Returns 1 when the command goes on; else 0 with *exit_code the
 * code to return now: 0 after printing the help, 1 for an unknown flag, a
 * missing value, a positional argument no group takes ("unexpected
 * argument 'X'"), a flag no group takes or a missing input or -o, or a
 * group's own code.
 */
int tool_cmd_args(const tool_cmd *c, int argc, char **argv, int first, int *exit_code);

/** Flags that may be given once each, ids first .. first + n - 1, bits
 *  0 .. n - 1 of *have, names[k] the name of flag first + k ("--pan"):
 *  marks flag `id` given. -1 when it is none of them, 0, or after a usage
 *  message ("--pan given twice") 1. */
int tool_flag_once(int id, int first, const char *const *names, unsigned n, unsigned *have);

/** The one input argument of a command (a map, a frame, a lens file). */
typedef struct tool_input_arg {
    const char *what;   /* "map file": for "one map file at a time ('A' and 'B')" */
    const char *need;   /* the usage message when it is required and missing, or NULL */
    const char *path;   /* the argument, or NULL */
} tool_input_arg;

/** A flag group (ctx: a tool_input_arg) that takes one positional argument. */
int tool_input_group(void *ctx, int id, const char *value);

/** A command's positional arguments, up to `max` of them. */
typedef struct tool_paths_arg {
    const char **paths;     /* room for max */
    unsigned *n;            /* how many so far */
    unsigned max;
    const char *too_many;   /* the usage message for one more, its "%s" the argument */
} tool_paths_arg;

/** A flag group (ctx: a tool_paths_arg) that takes the positional arguments. */
int tool_paths_group(void *ctx, int id, const char *value);

/* ---- Value parsers: return 0 on success, else print a usage message and
 *      return TOOL_EXIT_USAGE. `what` names the flag ("--src"). ---------- */

/** "WxH" (or "WXH"), each 1..FXD_MAX_DIM. */
int tool_parse_size(const char *what, const char *s, uint32_t *w, uint32_t *h);

/** Unsigned integer in [lo, hi]. */
int tool_parse_uint(const char *what, const char *s, unsigned long lo, unsigned long hi,
                    unsigned long *out);

/** A finite number, optionally followed by "px". */
int tool_parse_pixels(const char *what, const char *s, double *out);

/** An angle: degrees by default, or with a unit "deg", "d" or "rad".
 *  *out_deg receives degrees. */
int tool_parse_angle(const char *what, const char *s, double *out_deg);

/** A finite decimal number without a unit. */
int tool_parse_number(const char *what, const char *s, double *out);

/** "c1,c2,...": 1..max finite decimal numbers separated by commas;
 *  *count receives how many. */
int tool_parse_numbers(const char *what, const char *s, double *out, unsigned max,
                       unsigned *count);

/** "A0,A1": two angles, each in degrees or with a unit as tool_parse_angle
 *  ("-90,90", "-1.5rad,1.5rad"); *a0, *a1 receive degrees. */
int tool_parse_angle_pair(const char *what, const char *s, double *a0, double *a1);

/** "x,y": two numbers (each optionally with "px"). */
int tool_parse_point(const char *what, const char *s, double *x, double *y);

/** "v0,v1,v2[,v3]", each 0..255. *count receives 3 or 4. */
int tool_parse_fill(const char *what, const char *s, uint8_t v[4], unsigned *count);

/** Index of `s` in the NULL-terminated `names`, or print a usage message
 *  listing them and return -1. */
int tool_parse_choice(const char *what, const char *s, const char *const *names);

/** tool_parse_uint into an unsigned (hi at most UINT_MAX). */
int tool_parse_unsigned(const char *what, const char *s, unsigned lo, unsigned hi,
                        unsigned *out);

/** tool_parse_choice into *index: 0, or 1 after the usage message. */
int tool_parse_index(const char *what, const char *s, const char *const *names, int *index);

/* ---- Small helpers -------------------------------------------------------- */

/** 1 when `path` ends in `ext` (".png"), case-insensitively. */
int tool_has_ext(const char *path, const char *ext);

/** Y4M-style name of a map chroma siting: "none", "jpeg", "mpeg2", "paldv", "422". */
const char *tool_siting_name(unsigned siting);

/** Name of a map entry format ("u16 coord", "u24 coord", "u16 weights",
 *  "s16 vertex", "s24 vertex", "u32 span"). */
const char *tool_entry_format_name(unsigned efmt);

/** Join argv into one line, shell-quoted where needed, for provenance text.
 *  argv[0] is reduced to its base name; control bytes become '?'.
 *  Returns a malloc'ed string or NULL. */
char *tool_join_command(int argc, char **argv);

/** Write `len` bytes to `path` atomically (fxd_file_write_atomic; "-":
 *  stdout). 0, or after printing why 5 (6 for memory or an argument). */
int tool_write_file(const char *path, const void *buf, size_t len);

/** The message and exit code of a failed write of `path`: status `st`,
 *  errno `e` (for FXD_E_IO): 5, or 6 for memory or an argument. */
int tool_write_error(const char *path, int st, int e);

/** Read a whole map file (path) and validate it with fxd_map_open. On
 *  failure prints the reason (with fxd_status_str and the number) and
 *  returns TOOL_EXIT_MAP or TOOL_EXIT_INTERNAL; *buf is then NULL.
 *  On success the caller frees *buf after the last use of *map. */
int tool_load_map(const char *path, fxd_map *map, uint8_t **buf, size_t *len);

/** Read the rest of `fp` into a malloc'ed buffer (free with free()). For
 *  stdin after a peek with getc/ungetc: fxd_file_read("-") reads file
 *  descriptor 0 directly and would miss bytes held in stdio's buffer.
 *  FXD_OK, FXD_E_IO (errno set), FXD_E_SIZE above max_len, FXD_E_NOMEM. */
int tool_read_stream(FILE *fp, size_t max_len, uint8_t **out, size_t *out_len);

/** Seconds from a monotonic clock. */
double tool_now(void);

#endif /* FXD_TOOL_H */
