/*
 * replay.c - a harness without libFuzzer: main() feeds files through the
 * harness's LLVMFuzzerTestOneInput, so every harness is also built by the
 * project's compiler (gcc, the cross compilers, SANITIZE=1) and `make
 * check` replays the committed inputs.
 *
 * Built once per harness, with FXD_FUZZ_NAME the harness name ("fuzz_map").
 * Without arguments it is a cmocka suite of two tests: every file of
 * tests/fuzz/seeds/NAME (there must be at least one) and every file of
 * tests/fuzz/regress/NAME (the inputs fuzzing found; none is fine). The
 * directory tests/fuzz can be moved with FXD_FUZZ_DIR. With arguments it
 * replays those files and directories instead. A harness reports a broken
 * promise by abort(), which names the input being replayed.
 * FXD_FUZZ_VERBOSE=1 prints every file before it runs.
 */
#include <dirent.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#ifndef FXD_FUZZ_NAME
#error "build with -DFXD_FUZZ_NAME=\"fuzz_NAME\""
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define REPLAY_MAX_FILE ((size_t)16 << 20) /* larger than any libFuzzer input we keep */

static char current[1024]; /* the input being replayed, for the signal handler */

static void on_fatal(int sig)
{
    static const char pre[] = "replay: fatal signal while replaying ";
    ssize_t r;
    r = write(2, pre, sizeof pre - 1);
    r = write(2, current, strlen(current));
    r = write(2, "\n", 1);
    (void)r;
    signal(sig, SIG_DFL);
    raise(sig);
}

/* Replays one regular file: 1 when replayed, 0 when not a regular file,
 * -1 when unreadable. */
static int replay_file(const char *path)
{
    struct stat sb;
    FILE *fp;
    uint8_t *buf;
    size_t n;
    if (stat(path, &sb) != 0)
        return -1;
    if (!S_ISREG(sb.st_mode))
        return 0;
    if ((size_t)sb.st_size > REPLAY_MAX_FILE)
        return -1;
    fp = fopen(path, "rb");
    if (fp == NULL)
        return -1;
    /* An exactly sized copy, so that ASan sees any read past the input. */
    n = (size_t)sb.st_size;
    buf = malloc(n ? n : 1);
    if (buf == NULL || fread(buf, 1, n, fp) != n) {
        free(buf);
        fclose(fp);
        return -1;
    }
    fclose(fp);
    snprintf(current, sizeof current, "%s", path);
    if (getenv("FXD_FUZZ_VERBOSE") != NULL)
        fprintf(stderr, "replay %s\n", path);
    (void)LLVMFuzzerTestOneInput(buf, n);
    free(buf);
    return 1;
}

/* Replays a file, or every file of a directory (not recursive). The number
 * replayed, -1 when something could not be read, -2 when `path` is absent. */
static int replay_path(const char *path)
{
    struct stat sb;
    DIR *d;
    struct dirent *de;
    int count = 0;
    if (stat(path, &sb) != 0)
        return -2;
    if (!S_ISDIR(sb.st_mode))
        return replay_file(path);
    d = opendir(path);
    if (d == NULL)
        return -1;
    while ((de = readdir(d)) != NULL) {
        char p[1024];
        int r;
        if (de->d_name[0] == '.')
            continue;
        if ((size_t)snprintf(p, sizeof p, "%s/%s", path, de->d_name) >= sizeof p) {
            closedir(d);
            return -1;
        }
        r = replay_file(p);
        if (r < 0) {
            fprintf(stderr, "replay: cannot read %s\n", p);
            closedir(d);
            return -1;
        }
        count += r;
    }
    closedir(d);
    return count;
}

static const char *fuzz_dir(void)
{
    const char *d = getenv("FXD_FUZZ_DIR");
    return d != NULL && d[0] ? d : "tests/fuzz";
}

static void test_seeds(void **state)
{
    char p[1024];
    int n;
    (void)state;
    snprintf(p, sizeof p, "%s/seeds/%s", fuzz_dir(), FXD_FUZZ_NAME);
    n = replay_path(p);
    print_message("%s: %d seed inputs from %s\n", FXD_FUZZ_NAME, n, p);
    assert_true(n > 0);
}

static void test_regressions(void **state)
{
    char p[1024];
    int n;
    (void)state;
    snprintf(p, sizeof p, "%s/regress/%s", fuzz_dir(), FXD_FUZZ_NAME);
    n = replay_path(p);
    if (n == -2)
        n = 0; /* nothing found yet for this harness */
    print_message("%s: %d regression inputs from %s\n", FXD_FUZZ_NAME, n, p);
    assert_true(n >= 0);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_seeds),
        cmocka_unit_test(test_regressions),
    };
    int i, total = 0;
    signal(SIGABRT, on_fatal);
    signal(SIGSEGV, on_fatal);
    signal(SIGBUS, on_fatal);
    signal(SIGFPE, on_fatal);
    if (argc < 2)
        return cmocka_run_group_tests_name(FXD_FUZZ_NAME, tests, NULL, NULL);
    for (i = 1; i < argc; i++) {
        int n = replay_path(argv[i]);
        if (n < 0) {
            fprintf(stderr, "replay: cannot read %s\n", argv[i]);
            return 2;
        }
        total += n;
    }
    printf("%s: %d inputs replayed\n", FXD_FUZZ_NAME, total);
    return 0;
}
