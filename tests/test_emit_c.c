/*
 * test_emit_c.c - fxd_map_emit_c: argument and name checks, refusal of a
 * map the core would refuse, the shape of the text, and the real thing:
 * the emitted text compiled by the host C compiler into a small program
 * that links the library, checks the array's alignment, opens it with
 * fxd_map_open, prints OK and writes the bytes back for comparison. The
 * committed example map (examples/example_map.c) is checked to be what
 * the emitter makes of its bytes, and examples/flash_frame.c to run.
 *
 * The compiler is $FXD_HOST_CC or "cc" (make check sets it to the build's
 * own $(CC) and ARCH_CFLAGS, so a cross build compiles for its target), and
 * the programs it builds run under $FXD_RUNNER (qemu-user for a cross
 * build); the library is $FXD_LIB or <test binary>/../lib/libfxdewarp.a;
 * the headers $FXD_INCLUDE or <test binary>/../../../include
 * (build/<triplet>/tests/ in the tree). When that compiler cannot build and
 * run a program with the library, those tests are skipped with the reason
 * printed.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/testutil.h"
#include "fxdewarp/config.h"
#include "fxdewarp/io.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

#define PATH_LEN 1024
#define CMD_LEN 8192

static const char *g_argv0 = "";

/* ---- Maps ------------------------------------------------------------------ */

static int shrink(void *ctx, double u, double v, double *sx, double *sy)
{
    (void)ctx;
    if (u < 0.5 && v < 0.5)
        return 0; /* one invalid pixel */
    *sx = 0.75 * u + 0.6;
    *sy = 0.8 * v + 0.3;
    return 1;
}

/* A small map (9x7 from 12x10) in a 64-byte aligned buffer; free() it. */
static uint8_t *make_map(const char *text, fxd_map_kind kind, fxd_chroma_siting siting,
                         size_t *len)
{
    fxd_mapgen_opts o = fxd_mapgen_opts_default();
    uint8_t *buf = NULL, *copy;
    o.kind = kind;
    o.frac_bits = kind == FXD_KIND_WEIGHTS ? 6u : 8u;
    o.siting = siting;
    o.text = text;
    assert_int_equal(fxd_mapgen_build(9, 7, 12, 10, shrink, NULL, &o, &buf, len), FXD_OK);
    copy = tu_aligned_copy(buf, *len);
    free(buf);
    return copy;
}

static size_t count(const char *hay, const char *needle)
{
    size_t n = 0, k = strlen(needle);
    const char *p = hay;
    while ((p = strstr(p, needle)) != NULL) {
        n++;
        p += k;
    }
    return n;
}

/* ---- Arguments and text ------------------------------------------------------ */

static void emit_rejects_bad_arguments(void **state)
{
    static const char *const bad[] = {
        "", "1map", "map-1", "map 1", "map.c", "int", "const", "sizeof", "bool",
        "__map", "_Map", "caf\xc3\xa9"
    };
    static const char *const good[] = { "map", "_map", "m1", "fxd_example_map", "M", "x_" };
    size_t len, i, n = 1;
    uint8_t *map = make_map(NULL, FXD_KIND_COORD, FXD_SITING_NONE, &len);
    char *out = (char *)&n;
    (void)state;

    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        out = (char *)&n;
        n = 1;
        assert_int_equal(fxd_map_emit_c(bad[i], map, len, &out, &n), FXD_E_ARG);
        assert_null(out);
        assert_int_equal(n, 0);
    }
    assert_int_equal(fxd_map_emit_c(NULL, map, len, &out, &n), FXD_E_ARG);
    assert_int_equal(fxd_map_emit_c("m", NULL, len, &out, &n), FXD_E_ARG);
    assert_int_equal(fxd_map_emit_c("m", map, 0, &out, &n), FXD_E_ARG);
    assert_int_equal(fxd_map_emit_c("m", map, len, NULL, &n), FXD_E_ARG);
    assert_int_equal(fxd_map_emit_c("m", map, len, &out, NULL), FXD_E_ARG);
    assert_null(out);

    for (i = 0; i < sizeof good / sizeof good[0]; i++) {
        assert_int_equal(fxd_map_emit_c(good[i], map, len, &out, &n), FXD_OK);
        assert_non_null(out);
        free(out);
    }
    free(map);
}

static void emit_refuses_what_the_core_refuses(void **state)
{
    size_t len, n = 7;
    uint8_t *map = make_map(NULL, FXD_KIND_COORD, FXD_SITING_NONE, &len);
    char *out = NULL;
    (void)state;

    assert_int_equal(fxd_map_emit_c("m", map, FXD_MAP_HEADER_SIZE - 1u, &out, &n),
                     FXD_E_MAP_TRUNCATED);
    assert_int_equal(fxd_map_emit_c("m", map, len - 1u, &out, &n), FXD_E_MAP_TRUNCATED);
    map[len - 1u] ^= 0x01u; /* payload byte: CRC mismatch */
    assert_int_equal(fxd_map_emit_c("m", map, len, &out, &n), FXD_E_MAP_CRC);
    assert_null(out);
    assert_int_equal(n, 0);
    map[len - 1u] ^= 0x01u;
    map[0] = 'X';
    assert_int_equal(fxd_map_emit_c("m", map, len, &out, &n), FXD_E_MAP_MAGIC);
    free(map);
}

static void emit_text_shape(void **state)
{
    size_t len, n = 0;
    uint8_t *map = make_map("tool: test\nnote: a */ b\n", FXD_KIND_WEIGHTS,
                            FXD_SITING_CENTER, &len);
    char *out = NULL, want[256];
    (void)state;

    assert_int_equal(fxd_map_emit_c("my_map", map, len, &out, &n), FXD_OK);
    assert_non_null(out);
    assert_int_equal(n, strlen(out));
    assert_non_null(strstr(out, "#include <stdint.h>\n"));
    assert_non_null(strstr(out, "#include <stddef.h>\n"));
    snprintf(want, sizeof want, "const uint8_t my_map[%lu] __attribute__((aligned(%u))) = {\n",
             (unsigned long)len, (unsigned)FXD_MAP_ALIGN);
    assert_non_null(strstr(out, want));
    snprintf(want, sizeof want, "_Alignas(%u) const uint8_t my_map[%lu] = {\n",
             (unsigned)FXD_MAP_ALIGN, (unsigned long)len);
    assert_non_null(strstr(out, want));
    snprintf(want, sizeof want, "\nconst size_t my_map_len = %lu;\n", (unsigned long)len);
    assert_non_null(strstr(out, want));
    snprintf(want, sizeof want, " * %lu bytes, map format v1.0: output 9x7 from a 12x10 source.\n",
             (unsigned long)len);
    assert_non_null(strstr(out, want));
    assert_non_null(strstr(out, "WEIGHTS u16, F = 6"));
    assert_non_null(strstr(out, "chroma planes: 5x4 entries"));
    assert_non_null(strstr(out, " *   tool: test\n"));
    /* The provenance "*" "/" must not end the comment early. */
    assert_non_null(strstr(out, " *   note: a * / b\n"));
    assert_int_equal(count(out, "/*"), count(out, "*/"));
    /* One "0x.." per byte: the first and the last. */
    assert_int_equal(count(out, "0x"), len);
    assert_non_null(strstr(out, "    0x89, 0x46, 0x58, 0x44, 0x4d, 0x41, 0x50, 0x0a,"));
    assert_int_equal(out[n - 1], '\n');

    /* A misaligned copy of the same bytes gives the same text. */
    {
        uint8_t *raw = malloc(len + 1u);
        char *out2 = NULL;
        size_t n2 = 0;
        assert_non_null(raw);
        memcpy(raw + 1, map, len);
        assert_int_equal(fxd_map_emit_c("my_map", raw + 1, len, &out2, &n2), FXD_OK);
        assert_int_equal(n2, n);
        assert_memory_equal(out2, out, n);
        free(out2);
        free(raw);
    }
    free(out);
    free(map);
}

/* ---- The host compiler ----------------------------------------------------------- */

typedef struct host {
    char dir[64];
    char cc[256];        /* FXD_HOST_CC: builds programs against the library */
    char run[256];       /* FXD_RUNNER: runs them (qemu-user for a cross build) */
    char lib[PATH_LEN];
    char inc[PATH_LEN];
    char root[PATH_LEN]; /* the source tree (inc/..) */
    const char *san;     /* flags that the library's build needs at link time */
} host;

static int file_exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

/* Paths go into shell commands in single quotes. */
static int shell_safe(const char *s)
{
    return strchr(s, '\'') == NULL && strlen(s) < PATH_LEN - 64;
}

/* out = a + b, or 0 when it does not fit. */
static int join(char *out, size_t n, const char *a, const char *b)
{
    int k = snprintf(out, n, "%s%s", a, b);
    return k > 0 && (size_t)k < n;
}

static void dir_of(char *out, size_t n, const char *path)
{
    const char *slash = strrchr(path, '/');
    if (slash == NULL)
        snprintf(out, n, ".");
    else
        snprintf(out, n, "%.*s", (int)(slash - path), path);
}

static void P(char *out, size_t n, const host *h, const char *name)
{
    int k = snprintf(out, n, "%s/%s", h->dir, name);
    assert_true(k > 0 && (size_t)k < n);
}

static int sh(const char *cmd)
{
    int rc = system(cmd);
    return rc != -1 && WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static void write_file(const char *path, const void *data, size_t len)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    assert_int_equal(fwrite(data, 1, len, fp), len);
    assert_int_equal(fclose(fp), 0);
}

static uint8_t *read_file(const char *path, size_t *len)
{
    uint8_t *buf = NULL;
    assert_int_equal(fxd_file_read(path, (size_t)1 << 26, &buf, len), FXD_OK);
    return buf;
}

static void print_log(const char *path)
{
    size_t len = 0;
    uint8_t *buf = NULL;
    if (fxd_file_read(path, 1u << 16, &buf, &len) == FXD_OK) {
        fprintf(stderr, "---- %s\n%.*s----\n", path, (int)len, (const char *)buf);
        free(buf);
    }
}

/* The last non-empty line of a log file, for a one-line reason. */
static const char *last_line(const char *path, char *out, size_t n)
{
    size_t len = 0, e, b;
    uint8_t *buf = NULL;
    snprintf(out, n, "(no output)");
    if (fxd_file_read(path, 1u << 16, &buf, &len) != FXD_OK)
        return out;
    e = len;
    while (e > 0 && (buf[e - 1] == '\n' || buf[e - 1] == '\r'))
        e--;
    b = e;
    while (b > 0 && buf[b - 1] != '\n')
        b--;
    if (e > b)
        snprintf(out, n, "%.*s", (int)(e - b), (const char *)buf + b);
    free(buf);
    return out;
}

/* Finds the compiler, library and headers, and proves with a probe
 * program that they build and run together. Returns 0 (and prints why)
 * when they do not: the caller skips. */
static int host_setup(host *h)
{
    const char *env;
    char bindir[PATH_LEN], src[PATH_LEN], cmd[CMD_LEN], log[PATH_LEN], line[256];
    static const char probe[] =
        "#include <stdio.h>\n#include \"fxdewarp/mapfile.h\"\n"
        "int main(void) { printf(\"%s\\n\", fxd_crc32(0, \"123456789\", 9) == 0xCBF43926u ? "
        "\"OK\" : \"BAD\"); return 0; }\n";

    memset(h, 0, sizeof *h);
    env = getenv("FXD_HOST_CC");
    snprintf(h->cc, sizeof h->cc, "%s", env != NULL && env[0] != '\0' ? env : "cc");
    env = getenv("FXD_RUNNER");
    snprintf(h->run, sizeof h->run, "%s", env != NULL ? env : "");
    dir_of(bindir, sizeof bindir, g_argv0);
    env = getenv("FXD_LIB");
    if (env != NULL && env[0] != '\0')
        snprintf(h->lib, sizeof h->lib, "%s", env);
    else
        assert_true(join(h->lib, sizeof h->lib, bindir, "/../lib/libfxdewarp.a"));
    env = getenv("FXD_INCLUDE");
    if (env != NULL && env[0] != '\0')
        snprintf(h->inc, sizeof h->inc, "%s", env);
    else
        assert_true(join(h->inc, sizeof h->inc, bindir, "/../../../include"));
    assert_true(join(h->root, sizeof h->root, h->inc, "/.."));
#if defined(__SANITIZE_ADDRESS__)
    h->san = "-fsanitize=address,undefined";
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
    h->san = "-fsanitize=address,undefined";
#endif
#endif
    if (h->san == NULL)
        h->san = "";

    assert_true(join(src, sizeof src, h->inc, "/fxdewarp/mapfile.h"));
    if (!file_exists(h->lib) || !file_exists(src)) {
        printf("[  SKIP    ] no library or headers at %s, %s (set FXD_LIB, FXD_INCLUDE)\n",
               h->lib, h->inc);
        return 0;
    }
    if (!shell_safe(h->lib) || !shell_safe(h->inc) || strchr(h->cc, '\'') != NULL ||
        strchr(h->run, '\'') != NULL) {
        printf("[  SKIP    ] paths with a quote: %s, %s\n", h->lib, h->inc);
        return 0;
    }
    snprintf(cmd, sizeof cmd, "set -- %s; command -v \"$1\" >/dev/null 2>&1", h->cc);
    if (sh(cmd) != 0) {
        printf("[  SKIP    ] no host C compiler '%s' (set FXD_HOST_CC)\n", h->cc);
        return 0;
    }
    snprintf(h->dir, sizeof h->dir, "/tmp/fxd-emitc-XXXXXX");
    assert_non_null(mkdtemp(h->dir));

    P(src, sizeof src, h, "probe.c");
    write_file(src, probe, sizeof probe - 1u);
    P(log, sizeof log, h, "probe.log");
    snprintf(cmd, sizeof cmd,
             "%s -std=c99 %s -I'%s' -o '%s/probe' '%s' '%s' -lm >'%s' 2>&1 && "
             "%s '%s/probe' >>'%s' 2>&1 && grep -q '^OK$' '%s'",
             h->cc, h->san, h->inc, h->dir, src, h->lib, log, h->run, h->dir, log, log);
    if (sh(cmd) != 0) {
        printf("[  SKIP    ] the host compiler '%s' cannot build and run a program with %s "
               "(no host compiler, or a cross build): %s\n", h->cc, h->lib, last_line(log, line,
                                                                                 sizeof line));
        return 0;
    }
    return 1;
}

static void host_cleanup(host *h)
{
    static const char *const names[] = {
        "probe.c", "probe", "probe.log", "map.c", "main.c", "prog", "cc.log", "run.log",
        "out.bin", "map11.o", "map99.o", "dump.c", "dump", "ex.bin", "example", "ex.log"
    };
    char p[PATH_LEN];
    size_t i;
    if (h->dir[0] == '\0')
        return;
    for (i = 0; i < sizeof names / sizeof names[0]; i++) {
        P(p, sizeof p, h, names[i]);
        unlink(p);
    }
    rmdir(h->dir);
}

/* ---- The emitted array, compiled ----------------------------------------------------- */

static const char prog_main[] =
    "#include <stdint.h>\n#include <stdio.h>\n"
    "#include \"fxdewarp/mapfile.h\"\n#include \"fxdewarp/status.h\"\n"
    "extern const uint8_t test_map[];\nextern const size_t test_map_len;\n"
    "int main(int argc, char **argv)\n{\n"
    "    fxd_map m;\n    FILE *fp;\n    int st;\n"
    "    if (argc != 2) return 2;\n"
    "    if ((uintptr_t)test_map % FXD_MAP_ALIGN != 0u) { printf(\"MISALIGNED %p\\n\", "
    "(const void *)test_map); return 3; }\n"
    "    st = fxd_map_open(&m, test_map, test_map_len);\n"
    "    if (st != FXD_OK) { printf(\"OPEN %s\\n\", fxd_status_str(st)); return 4; }\n"
    "    fp = fopen(argv[1], \"wb\");\n"
    "    if (fp == NULL || fwrite(test_map, 1, test_map_len, fp) != test_map_len || fclose(fp) != 0)"
    " return 5;\n"
    "    printf(\"OK %lu %lux%lu\\n\", (unsigned long)test_map_len, (unsigned long)m.out_width,"
    " (unsigned long)m.out_height);\n"
    "    return 0;\n}\n";

static host h; /* the two tests that compile share the teardown */

static int host_teardown(void **state)
{
    (void)state;
    host_cleanup(&h);
    memset(&h, 0, sizeof h);
    return 0;
}

static void emit_compiles_links_and_opens(void **state)
{
    char mapc[PATH_LEN], mainc[PATH_LEN], log[PATH_LEN], runlog[PATH_LEN], bin[PATH_LEN];
    char cmd[CMD_LEN];
    char *text = NULL;
    uint8_t *map, *back, *runout;
    size_t len, text_len, back_len, run_len;
    (void)state;

    if (!host_setup(&h))
        skip();
    map = make_map("tool: test_emit_c\n", FXD_KIND_COORD, FXD_SITING_LEFT, &len);
    assert_int_equal(fxd_map_emit_c("test_map", map, len, &text, &text_len), FXD_OK);
    P(mapc, sizeof mapc, &h, "map.c");
    P(mainc, sizeof mainc, &h, "main.c");
    P(log, sizeof log, &h, "cc.log");
    P(runlog, sizeof runlog, &h, "run.log");
    P(bin, sizeof bin, &h, "out.bin");
    write_file(mapc, text, text_len);
    write_file(mainc, prog_main, sizeof prog_main - 1u);

    /* The emitted file alone, strictly, as C99 (the GNU branch) and as C11
     * with __GNUC__ undefined (the _Alignas branch). */
    snprintf(cmd, sizeof cmd,
             "%s -std=c99 -pedantic -Wall -Wextra -Werror -c '%s' -o '%s/map99.o' >'%s' 2>&1 && "
             "%s -std=c11 -pedantic -Wall -Wextra -U__GNUC__ -U__clang__ -c '%s' -o '%s/map11.o' "
             ">>'%s' 2>&1",
             h.cc, mapc, h.dir, log, h.cc, mapc, h.dir, log);
    if (sh(cmd) != 0)
        print_log(log);
    assert_int_equal(sh(cmd), 0);

    /* The program: link the library, open the array, write it back. */
    snprintf(cmd, sizeof cmd,
             "%s -std=c99 %s -Wall -Wextra -I'%s' -o '%s/prog' '%s' '%s' '%s' -lm >'%s' 2>&1",
             h.cc, h.san, h.inc, h.dir, mainc, mapc, h.lib, log);
    if (sh(cmd) != 0)
        print_log(log);
    assert_int_equal(sh(cmd), 0);
    snprintf(cmd, sizeof cmd, "%s '%s/prog' '%s' >'%s' 2>&1", h.run, h.dir, bin, runlog);
    if (sh(cmd) != 0)
        print_log(runlog);
    assert_int_equal(sh(cmd), 0);

    runout = read_file(runlog, &run_len);
    assert_true(run_len >= 3 && memcmp(runout, "OK ", 3) == 0);
    {
        char want[64];
        snprintf(want, sizeof want, "OK %lu 9x7\n", (unsigned long)len);
        assert_int_equal(run_len, strlen(want));
        assert_memory_equal(runout, want, run_len);
    }
    back = read_file(bin, &back_len);
    assert_int_equal(back_len, len);
    assert_memory_equal(back, map, len);

    free(runout);
    free(back);
    free(text);
    free(map);
}

/* ---- The committed example ------------------------------------------------------------ */

static const char dump_main[] =
    "#include <stddef.h>\n#include <stdint.h>\n#include <stdio.h>\n"
    "extern const uint8_t fxd_example_map[];\nextern const size_t fxd_example_map_len;\n"
    "int main(int argc, char **argv)\n{\n"
    "    FILE *fp = argc == 2 ? fopen(argv[1], \"wb\") : NULL;\n"
    "    if (fp == NULL || fwrite(fxd_example_map, 1, fxd_example_map_len, fp) != "
    "fxd_example_map_len || fclose(fp) != 0) return 1;\n"
    "    return 0;\n}\n";

static void example_is_current_and_runs(void **state)
{
    char exmap[PATH_LEN], exmain[PATH_LEN], dumpc[PATH_LEN], log[PATH_LEN], bin[PATH_LEN];
    char cmd[CMD_LEN];
    uint8_t *bytes, *file;
    char *text = NULL;
    size_t len, file_len, text_len, body;
    (void)state;

    if (!host_setup(&h))
        skip();
    assert_true(join(exmap, sizeof exmap, h.root, "/examples/example_map.c"));
    assert_true(join(exmain, sizeof exmain, h.root, "/examples/flash_frame.c"));
    if (!file_exists(exmap) || !file_exists(exmain)) {
        printf("[  SKIP    ] no %s or %s\n", exmap, exmain);
        skip();
    }
    P(dumpc, sizeof dumpc, &h, "dump.c");
    P(log, sizeof log, &h, "ex.log");
    P(bin, sizeof bin, &h, "ex.bin");
    write_file(dumpc, dump_main, sizeof dump_main - 1u);

    /* The array's bytes, through a compiled program. */
    snprintf(cmd, sizeof cmd,
             "%s -std=c99 -Wall -Wextra -o '%s/dump' '%s' '%s' >'%s' 2>&1 && %s '%s/dump' '%s' >>'%s' 2>&1",
             h.cc, h.dir, dumpc, exmap, log, h.run, h.dir, bin, log);
    if (sh(cmd) != 0)
        print_log(log);
    assert_int_equal(sh(cmd), 0);
    bytes = read_file(bin, &len);

    /* The committed file is the emitter's text for those bytes, after its
     * first line (the command that regenerates it). */
    assert_int_equal(fxd_map_emit_c("fxd_example_map", bytes, len, &text, &text_len), FXD_OK);
    file = read_file(exmap, &file_len);
    for (body = 0; body < file_len && file[body] != '\n'; body++)
        ;
    assert_true(body < file_len);
    body++;
    assert_memory_equal(file, "/* ", 3);
    if (file_len - body != text_len || memcmp(file + body, text, text_len) != 0)
        fail_msg("examples/example_map.c is not what fxd_map_emit_c writes today: "
                 "run 'make example-map' and commit the result");

    /* The example itself, on the host: main returns FXD_OK. */
    snprintf(cmd, sizeof cmd,
             "%s -std=c99 %s -Wall -Wextra -Werror -I'%s' -o '%s/example' '%s' '%s' '%s' -lm "
             ">'%s' 2>&1 && %s '%s/example' >>'%s' 2>&1",
             h.cc, h.san, h.inc, h.dir, exmain, exmap, h.lib, log, h.run, h.dir, log);
    if (sh(cmd) != 0)
        print_log(log);
    assert_int_equal(sh(cmd), 0);

    free(text);
    free(file);
    free(bytes);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(emit_rejects_bad_arguments),
        cmocka_unit_test(emit_refuses_what_the_core_refuses),
        cmocka_unit_test(emit_text_shape),
        cmocka_unit_test_teardown(emit_compiles_links_and_opens, host_teardown),
        cmocka_unit_test_teardown(example_is_current_and_runs, host_teardown),
    };
    (void)argc;
    if (argv[0] != NULL)
        g_argv0 = argv[0];
    return cmocka_run_group_tests(tests, NULL, NULL);
}
