/*
 * run.h - process, temporary-directory and file helpers shared by the
 * suites that run the tools (test_tools, test_calib_tool, test_cam) and
 * by test_io.
 */
#ifndef FXD_TEST_RUN_H
#define FXD_TEST_RUN_H

#include <stdarg.h>
#include <stddef.h>
#include <sys/types.h>

#define TR_MAX_ARGS 64
#define TR_DIR_LEN 512   /* the test directory's path */
#define TR_PATH_LEN 1024 /* a file in it: TR_DIR_LEN plus a short name */

/* A suite's test directory, tool directory ($FXD_BIN) and the optional
 * $FXD_RUNNER prefix (split on spaces and tabs, at most 15 words). */
typedef struct tr_env {
    char dir[TR_DIR_LEN];
    const char *bin;
    char *runner_buf;
    char *runner[16];
    int nrunner;
} tr_env;

/* Reads FXD_BIN and FXD_RUNNER and makes $TMPDIR/<prefix>-XXXXXX (TMPDIR
 * unset or empty: /tmp). 0, or -1 with a message. */
int tr_env_setup(tr_env *e, const char *prefix);
/* Removes the directory (unless FXD_KEEP_TEST_DIR is set) and frees. */
void tr_env_teardown(tr_env *e);

/* "dir/name" in one of 8 rotating buffers of TR_PATH_LEN. */
const char *tr_path(const char *dir, const char *name);

/* Spawn argv[0] (PATH search) with stdin from `in`, stdout to `out` and
 * stderr to `err` (each opened by path). The pid, or -1 with a message.
 * With $FXD_TOOL_WRAPPER set (words split on spaces and tabs, e.g.
 * "valgrind --error-exitcode=99 -q"), they are inserted before the first
 * argument that is a tool of $FXD_BIN ("$FXD_BIN/..."), wherever it is in
 * argv: a tool run through unshare/sh is wrapped too. */
pid_t tr_spawn(const char *const *argv, const char *in, const char *out, const char *err);
/* Wait for pid: its exit status, or 128 + signal, or -1. With limit_ms > 0
 * the process is killed after that long and -2 returned. pid < 0: -1. */
int tr_wait(pid_t pid, int limit_ms);

/* Appends the runner prefix and "e->bin/tool" (formatted into `toolpath`,
 * TR_PATH_LEN bytes) to argv at index n, for a command line that starts a
 * tool through another program (unshare, sh); the new count. argv needs
 * room for e->nrunner + 1 more entries. */
int tr_tool_argv(const tr_env *e, const char **argv, int n, char *toolpath, const char *tool);
/* How much longer to allow a tool under a runner (qemu-user) for waits
 * that only guard against hangs or poll for output: 1 natively, 10 with
 * $FXD_RUNNER set. Never used to relax what a test asserts. */
int tr_slowdown(const tr_env *e);

/* Run e->bin/tool under the runner prefix with the NULL-terminated
 * arguments in ap; stdin from `in` (NULL: /dev/null), stdout to `out`
 * (NULL: dir/stdout.txt), stderr to dir/stderr.txt. Waits without limit. */
int tr_run_tool_v(const tr_env *e, const char *in, const char *out, const char *tool,
                  va_list ap);
/* The same without waiting: the pid (of the runner when there is one), or
 * -1. `err` NULL: dir/stderr.txt. */
pid_t tr_spawn_tool_v(const tr_env *e, const char *in, const char *out, const char *err,
                      const char *tool, va_list ap);

/* ---- The suite's environment -------------------------------------------------
 * A suite that runs the tools keeps its one tr_env here: its group setup
 * calls tr_suite_setup, its group teardown is (or calls) tr_suite_teardown,
 * and the helpers below need no env argument. */
extern tr_env tr_suite;

/* tr_env_setup(&tr_suite, prefix): 0, or -1 with a message. */
int tr_suite_setup(const char *prefix);
/* A cmocka group teardown: tr_env_teardown(&tr_suite); 0. */
int tr_suite_teardown(void **state);
/* 1 when $FXD_BIN is set; else 0, saying so on stderr. */
int tr_have_bin(void);
/* Skips the running test (cmocka's skip(), so include cmocka.h first)
 * when $FXD_BIN is not set: the suite runs through 'make check'. */
#define TR_NEED_BIN()            \
    do {                         \
        if (!tr_have_bin())      \
            skip();              \
    } while (0)
/* "dir/name" in the suite's test directory (tr_path). */
const char *tr_p(const char *name);
/* tr_run_tool_v and tr_spawn_tool_v on tr_suite, the tool's arguments
 * after `tool`, NULL-terminated. */
int tr_run(const char *in, const char *out, const char *tool, ...);
pid_t tr_start(const char *in, const char *out, const char *err, const char *tool, ...);

/* Whole file, NUL-terminated (the NUL not counted in *len); NULL on failure. */
char *tr_slurp(const char *path, size_t *len);
/* 1 when the file contains `s`; else 0, telling stderr what it held. */
int tr_file_has(const char *path, const char *s);
/* Entries of `dir` whose names contain ".tmp." (atomic-write leftovers),
 * plus, with `all`, every entry; -1 when it cannot be opened. */
int tr_count_entries(const char *dir, int all);
/* rm -rf, not following symbolic links. */
void tr_remove_tree(const char *path);

#endif
