/*
 * run.c - see run.h.
 */
#include "run.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

int tr_env_setup(tr_env *e, const char *prefix)
{
    const char *tmp = getenv("TMPDIR");
    const char *runner = getenv("FXD_RUNNER");
    e->bin = getenv("FXD_BIN");
    e->runner_buf = NULL;
    snprintf(e->dir, sizeof e->dir, "%s/%s-XXXXXX",
             tmp != NULL && tmp[0] != '\0' ? tmp : "/tmp", prefix);
    if (mkdtemp(e->dir) == NULL) {
        fprintf(stderr, "mkdtemp %s: %s\n", e->dir, strerror(errno));
        return -1;
    }
    e->nrunner = 0;
    if (runner != NULL && runner[0] != '\0') {
        char *tok;
        e->runner_buf = strdup(runner);
        if (e->runner_buf == NULL)
            return -1;
        for (tok = strtok(e->runner_buf, " \t"); tok != NULL && e->nrunner < 15;
             tok = strtok(NULL, " \t"))
            e->runner[e->nrunner++] = tok;
    }
    return 0;
}

void tr_env_teardown(tr_env *e)
{
    if (getenv("FXD_KEEP_TEST_DIR") == NULL)
        tr_remove_tree(e->dir);
    else
        fprintf(stderr, "test directory kept: %s\n", e->dir);
    free(e->runner_buf);
    e->runner_buf = NULL;
}

const char *tr_path(const char *dir, const char *name)
{
    static char bufs[8][TR_PATH_LEN];
    static unsigned k;
    char *b = bufs[k++ & 7u];
    snprintf(b, TR_PATH_LEN, "%s/%s", dir, name);
    return b;
}

/* With $FXD_TOOL_WRAPPER set, a copy of argv with its words inserted
 * before the first argument that names a tool of $FXD_BIN; NULL when
 * there is nothing to wrap (or no memory: the run is then unwrapped). */
static const char **wrap_tool_argv(const char *const *argv, char **buf)
{
    const char *wrap = getenv("FXD_TOOL_WRAPPER");
    const char *bin = getenv("FXD_BIN");
    const char **nv;
    size_t blen, n = 0, i, k = 0, t;
    char *tok;
    *buf = NULL;
    if (wrap == NULL || wrap[0] == '\0' || bin == NULL || bin[0] == '\0')
        return NULL;
    blen = strlen(bin);
    while (argv[n] != NULL)
        n++;
    for (t = 0; t < n; t++)
        if (strncmp(argv[t], bin, blen) == 0 && argv[t][blen] == '/')
            break;
    if (t == n)
        return NULL;
    *buf = strdup(wrap);
    nv = (const char **)malloc((n + strlen(wrap) / 2 + 2) * sizeof *nv);
    if (*buf == NULL || nv == NULL) {
        free(*buf);
        free(nv);
        *buf = NULL;
        return NULL;
    }
    for (i = 0; i < t; i++)
        nv[k++] = argv[i];
    for (tok = strtok(*buf, " \t"); tok != NULL; tok = strtok(NULL, " \t"))
        nv[k++] = tok;
    for (i = t; i < n; i++)
        nv[k++] = argv[i];
    nv[k] = NULL;
    return nv;
}

pid_t tr_spawn(const char *const *argv, const char *in, const char *out, const char *err)
{
    posix_spawn_file_actions_t fa;
    pid_t pid;
    int rc;
    char *wrap_buf;
    const char **wrapped = wrap_tool_argv(argv, &wrap_buf);
    if (wrapped != NULL)
        argv = wrapped;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, in, O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, out, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    rc = posix_spawnp(&pid, argv[0], &fa, NULL, (char *const *)argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0)
        fprintf(stderr, "  cannot start %s: %s\n", argv[0], strerror(rc));
    free(wrapped);
    free(wrap_buf);
    return rc != 0 ? -1 : pid;
}

int tr_wait(pid_t pid, int limit_ms)
{
    int status, waited = 0;
    if (pid < 0)
        return -1;
    if (limit_ms <= 0) {
        while (waitpid(pid, &status, 0) < 0)
            if (errno != EINTR)
                return -1;
    } else {
        for (;;) {
            pid_t r = waitpid(pid, &status, WNOHANG);
            if (r == pid)
                break;
            if (r < 0 && errno != EINTR)
                return -1;
            if (waited >= limit_ms) {
                fprintf(stderr, "  pid %d still running after %d ms: killed\n", (int)pid,
                        waited);
                kill(pid, SIGKILL);
                while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
                    ;
                return -2;
            }
            usleep(10000);
            waited += 10;
        }
    }
    if (WIFEXITED(status))
        return WEXITSTATUS(status);
    if (WIFSIGNALED(status))
        return 128 + WTERMSIG(status);
    return -1;
}

int tr_tool_argv(const tr_env *e, const char **argv, int n, char *toolpath, const char *tool)
{
    int i;
    for (i = 0; i < e->nrunner; i++)
        argv[n++] = e->runner[i];
    snprintf(toolpath, TR_PATH_LEN, "%s/%s", e->bin != NULL ? e->bin : ".", tool);
    argv[n++] = toolpath;
    return n;
}

int tr_slowdown(const tr_env *e)
{
    return e->nrunner > 0 ? 10 : 1;
}

pid_t tr_spawn_tool_v(const tr_env *e, const char *in, const char *out, const char *err,
                      const char *tool, va_list ap)
{
    const char *argv[TR_MAX_ARGS + 20];
    char toolpath[TR_PATH_LEN];
    const char *a;
    int n = 0, i;
    for (i = 0; i < e->nrunner; i++)
        argv[n++] = e->runner[i];
    snprintf(toolpath, sizeof toolpath, "%s/%s", e->bin, tool);
    argv[n++] = toolpath;
    while ((a = va_arg(ap, const char *)) != NULL && n < TR_MAX_ARGS + 18)
        argv[n++] = a;
    argv[n] = NULL;
    return tr_spawn(argv, in != NULL ? in : "/dev/null",
                    out != NULL ? out : tr_path(e->dir, "stdout.txt"),
                    err != NULL ? err : tr_path(e->dir, "stderr.txt"));
}

int tr_run_tool_v(const tr_env *e, const char *in, const char *out, const char *tool,
                  va_list ap)
{
    return tr_wait(tr_spawn_tool_v(e, in, out, NULL, tool, ap), 0);
}

tr_env tr_suite;

int tr_suite_setup(const char *prefix)
{
    return tr_env_setup(&tr_suite, prefix);
}

int tr_suite_teardown(void **state)
{
    (void)state;
    tr_env_teardown(&tr_suite);
    return 0;
}

int tr_have_bin(void)
{
    if (tr_suite.bin != NULL && tr_suite.bin[0] != '\0')
        return 1;
    fprintf(stderr, "FXD_BIN not set: run through 'make check'\n");
    return 0;
}

const char *tr_p(const char *name)
{
    return tr_path(tr_suite.dir, name);
}

int tr_run(const char *in, const char *out, const char *tool, ...)
{
    va_list ap;
    int rc;
    va_start(ap, tool);
    rc = tr_run_tool_v(&tr_suite, in, out, tool, ap);
    va_end(ap);
    return rc;
}

pid_t tr_start(const char *in, const char *out, const char *err, const char *tool, ...)
{
    va_list ap;
    pid_t pid;
    va_start(ap, tool);
    pid = tr_spawn_tool_v(&tr_suite, in, out, err, tool, ap);
    va_end(ap);
    return pid;
}

char *tr_slurp(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    char *buf = NULL;
    size_t cap = 0, n = 0;
    if (fp == NULL)
        return NULL;
    for (;;) {
        size_t got;
        if (n + 4097 > cap) {
            char *nb;
            cap = (cap + 4097) * 2;
            nb = realloc(buf, cap);
            if (nb == NULL) {
                free(buf);
                fclose(fp);
                return NULL;
            }
            buf = nb;
        }
        got = fread(buf + n, 1, 4096, fp);
        n += got;
        if (got == 0)
            break;
    }
    fclose(fp);
    buf[n] = 0;
    if (len != NULL)
        *len = n;
    return buf;
}

int tr_file_has(const char *path, const char *s)
{
    char *t = tr_slurp(path, NULL);
    int r = t != NULL && strstr(t, s) != NULL;
    if (!r)
        fprintf(stderr, "  (%s was: %s; wanted '%s')\n", path, t ? t : "(none)", s);
    free(t);
    return r;
}

int tr_count_entries(const char *dir, int all)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int n = 0;
    if (d == NULL)
        return -1;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        if (all || strstr(e->d_name, ".tmp.") != NULL)
            n++;
    }
    closedir(d);
    return n;
}

void tr_remove_tree(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0)
        return;
    if (S_ISDIR(st.st_mode)) {
        DIR *d = opendir(path);
        struct dirent *e;
        if (d != NULL) {
            while ((e = readdir(d)) != NULL) {
                char sub[TR_PATH_LEN];
                if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
                    continue;
                snprintf(sub, sizeof sub, "%s/%s", path, e->d_name);
                tr_remove_tree(sub);
            }
            closedir(d);
        }
        rmdir(path);
    } else {
        unlink(path);
    }
}
