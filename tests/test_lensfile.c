/*
 * test_lensfile.c - lens description files (src/io/lensfile.c) and the
 * import of OpenCV calibrations (src/io/opencv_import.c): the documented
 * example, exact round trips, and every rejection with its line.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/lensfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

#include "common/check.h"

#define FXD_E_OK_SENTINEL 1 /* a case that must succeed */

static int parse_str(const char *t, fxd_lens *L, fxd_lens_provenance *p, fxd_text_error *e)
{
    return fxd_lensfile_parse(t, strlen(t), L, p, e);
}

/* Field-by-field (the struct has padding). */
static void assert_lens_equal(const fxd_lens *a, const fxd_lens *b)
{
    unsigned i;
    assert_int_equal(a->proj, b->proj);
    assert_true(a->cx == b->cx && a->cy == b->cy && a->f == b->f && a->fov == b->fov);
    assert_int_equal(a->width, b->width);
    assert_int_equal(a->height, b->height);
    assert_true((a->fy > 0 ? a->fy : a->f) == (b->fy > 0 ? b->fy : b->f));
    assert_true(a->skew == b->skew);
    assert_int_equal(a->dist.model, b->dist.model);
    assert_int_equal(a->dist.n, b->dist.n);
    for (i = 0; i < FXD_DIST_MAX_COEFFS; i++)
        assert_true(a->dist.c[i] == b->dist.c[i]);
}

/* ---- The documented example (docs/lens.md) -------------------------------- */

static const char example[] =
    "# A 200-degree fisheye on a 1920x1080 sensor\n"
    "fxdlens: 1\n"
    "provenance: calibrated 2024-05 bench rig, 41 views, RMS 0.18 px\n"
    "projection: equidistant\n"
    "image_size: 1920x1080\n"
    "center: 961.2, 538.7\n"
    "fx: 612.4\n"
    "fy: 611.9\n"
    "fov: 200 deg\n"
    "distortion: kannala-brandt\n"
    "# k1 k2 k3 k4\n"
    "coefficients: 0.0254 -0.0067 0.0011 -0.00012\n";

static void test_example(void **state)
{
    fxd_lens L;
    fxd_lens_provenance p;
    fxd_text_error e;
    (void)state;
    assert_int_equal(parse_str(example, &L, &p, &e), FXD_OK);
    assert_int_equal(e.status, FXD_OK);
    assert_int_equal(L.proj, FXD_PROJ_EQUIDISTANT);
    assert_int_equal(L.width, 1920);
    assert_int_equal(L.height, 1080);
    ASSERT_NEAR(L.cx, 961.2, 0);
    ASSERT_NEAR(L.cy, 538.7, 0);
    ASSERT_NEAR(L.f, 612.4, 0);
    ASSERT_NEAR(L.fy, 611.9, 0);
    ASSERT_NEAR(L.skew, 0, 0);
    ASSERT_NEAR(L.fov, 200 * DEG, 1e-15);
    assert_int_equal(L.dist.model, FXD_DIST_KANNALA_BRANDT);
    assert_int_equal(L.dist.n, 4);
    ASSERT_NEAR(L.dist.c[3], -0.00012, 0);
    assert_int_equal(p.source, FXD_LENS_CALIBRATED);
    assert_string_equal(p.text, "2024-05 bench rig, 41 views, RMS 0.18 px");
    assert_string_equal(fxd_lens_source_name(FXD_LENS_OPENCV), "opencv");
    assert_int_equal(fxd_lens_source_from_name("datasheet"), FXD_LENS_DATASHEET);
    assert_int_equal(fxd_lens_source_from_name("guess"), -1);
    assert_string_equal(fxd_lens_source_name((fxd_lens_source)9), "?");
}

/* '=' separators, CRLF, blanks, trailing comments, '#' inside text, default
 * centre, focal, radians, lenses without distortion. */
static void test_syntax_variants(void **state)
{
    fxd_lens L;
    fxd_lens_provenance p;
    fxd_text_error e;
    static const char t[] =
        "  fxdlens = 1   # version\r\n"
        "\r\n"
        "\t# comment\n"
        "provenance=datasheet  Acme rig#3 lens   # trailing comment\r\n"
        "projection :equisolid\n"
        "image_size: 1280x960\n"
        "focal: 400\n"
        "fov: 3.3161255787892263rad\n";
    (void)state;
    assert_int_equal(parse_str(t, &L, &p, &e), FXD_OK);
    assert_int_equal(L.proj, FXD_PROJ_EQUISOLID);
    ASSERT_NEAR(L.cx, 639.5, 0);
    ASSERT_NEAR(L.cy, 479.5, 0);
    ASSERT_NEAR(L.f, 400, 0);
    ASSERT_NEAR(L.fy, 400, 0);
    ASSERT_NEAR(L.fov, 3.3161255787892263, 0);
    assert_int_equal(L.dist.model, FXD_DIST_NONE);
    assert_int_equal(p.source, FXD_LENS_DATASHEET);
    assert_string_equal(p.text, "Acme rig#3 lens");
    /* without a trailing newline; provenance without text; "200deg" */
    assert_int_equal(parse_str("fxdlens: 1\nprovenance: nominal\nprojection: equidistant\n"
                               "image_size: 100x100\nfocal: 30\nfov: 200deg", &L, &p, &e), FXD_OK);
    assert_string_equal(p.text, "");
    ASSERT_NEAR(L.fov, 200 * DEG, 1e-15);
    /* not NUL-terminated: only len bytes count */
    {
        char buf[sizeof example + 16];
        size_t n = strlen(example);
        memcpy(buf, example, n);
        memcpy(buf + n, "garbage: 1", 10);
        assert_int_equal(fxd_lensfile_parse(buf, n, &L, NULL, NULL), FXD_OK);
        assert_int_equal(fxd_lensfile_parse(buf, n + 10, &L, NULL, &e), FXD_E_PARSE);
        assert_int_equal(e.line, 13);
    }
}

/* ---- Round trips -------------------------------------------------------------- */

static void roundtrip(const fxd_lens *L, const fxd_lens_provenance *p)
{
    char *t = NULL, *t2 = NULL;
    size_t n = 0, n2 = 0;
    fxd_lens L2;
    fxd_lens_provenance p2;
    fxd_text_error e;
    assert_int_equal(fxd_lensfile_write(L, p, &t, &n), FXD_OK);
    assert_int_equal(strlen(t), n);
    if (fxd_lensfile_parse(t, n, &L2, &p2, &e) != FXD_OK)
        print_error("line %u: %s\n%s", e.line, e.message, t);
    assert_int_equal(e.status, FXD_OK);
    assert_lens_equal(L, &L2);
    assert_int_equal(p2.source, p->source);
    assert_string_equal(p2.text, p->text);
    /* and writing it again gives the same text */
    assert_int_equal(fxd_lensfile_write(&L2, &p2, &t2, &n2), FXD_OK);
    assert_int_equal(n, n2);
    assert_memory_equal(t, t2, n);
    free(t);
    free(t2);
}

static void test_roundtrip(void **state)
{
    static const double kb[4] = { 0.0254, -0.0067, 0.0011, -0.00012 };
    static const double cv14[14] = { -0.21, 0.05, 0.0009, -0.0006, -0.004, 0.02, -0.003, 0.0005,
                                     0.0012, -0.0004, -0.0009, 0.0003, 0.011, -0.008 };
    static const double cv5[5] = { -0.28, 0.09, 0.0011, -0.0007, -0.012 };
    static const double li[5] = { 0.031, -0.0042, 0.0003, 0.0012, -0.0009 };
    fxd_lens L;
    fxd_distortion d;
    fxd_lens_provenance p;
    unsigned i;
    (void)state;
    memset(&p, 0, sizeof p);
    p.source = FXD_LENS_CALIBRATED;
    strcpy(p.text, "unit test: 0.1 + 0.2, rig#3 \"quoted\" = x: y");
    assert_int_equal(fxd_lens_init_circle(&L, FXD_PROJ_EQUIDISTANT, 1920, 1920, 959.5, 959.5, 960, M_PI), FXD_OK);
    roundtrip(&L, &p); /* f = 2 * 960 / pi: 17 digits */
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_EQUIDISTANT, 1920, 1080, 612.4, 611.9, 0.1 + 0.2, 538.7,
                                              0.0021, 200 * DEG), FXD_OK);
    assert_int_equal(fxd_distortion_init(&d, FXD_DIST_KANNALA_BRANDT, kb, 4), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK);
    p.source = FXD_LENS_OPENCV;
    roundtrip(&L, &p);
    /* an fov whose degrees do not read back: written in radians */
    L.fov = 3.0000000000000004;
    roundtrip(&L, &p);
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_RECTILINEAR, 1280, 1024, 1000, 1003, 650.1, 510.7, 0, 100 * DEG), FXD_OK);
    assert_int_equal(fxd_distortion_init(&d, FXD_DIST_OPENCV, cv14, 14), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK);
    p.text[0] = 0;
    p.source = FXD_LENS_NOMINAL;
    roundtrip(&L, &p);
    for (i = 4; i <= 5; i++) {
        assert_int_equal(fxd_distortion_init(&d, FXD_DIST_OPENCV, cv5, i), FXD_OK);
        assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK);
        roundtrip(&L, &p);
    }
    assert_int_equal(fxd_lens_init_intrinsics(&L, FXD_PROJ_STEREOGRAPHIC, 16384, 1, 1e-3 * 3, 7e5, -2.0 * 16384, 3.0 * 16384, -1, 1e-9), FXD_OK);
    roundtrip(&L, &p);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUISOLID, 640, 480, 319.5, 239.5, 200, 2 * M_PI), FXD_OK);
    assert_int_equal(fxd_distortion_init(&d, FXD_DIST_LI_LI, li, 5), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK); /* a 360 degree lens */
    roundtrip(&L, &p);
    L.fov = 190 * DEG;
    assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK);
    p.source = FXD_LENS_DETECTED;
    roundtrip(&L, &p);
    /* a tab and non-ASCII bytes inside the text (found by fuzz_lensfile) */
    strcpy(p.text, "bench\trig \xc3\xa9t\xc3\xa9");
    roundtrip(&L, &p);
    /* li-li-tangent (an FDDLT calibration) with 10, 7 and 5 coefficients */
    {
        static const double lt[10] = { 0.19999999999999474, -0.019999999999984273, -1.1342742203518883e-14,
                                       0.003999999999999979, -0.0020000000000001067, 0.04000000000000003,
                                       -0.020000000000000535, 0.9986912, 0.99822, 1.7e-3 };
        unsigned n;
        for (n = 5; n <= 10; n += n == 5 ? 2 : 3) {
            assert_int_equal(fxd_lens_init(&L, FXD_PROJ_ORTHOGRAPHIC, 6000, 4000, 2999.5, 1999.5, 1250,
                                           102 * DEG), FXD_OK);
            assert_int_equal(fxd_distortion_init(&d, FXD_DIST_LI_LI_TANGENT, lt, n), FXD_OK);
            assert_int_equal(fxd_lens_set_distortion(&L, &d, NULL), FXD_OK);
            strcpy(p.text, "fxd-calib FDDLT n=80 rms=8.73e-16mm fov=102deg fit=1.02e-12px");
            p.source = FXD_LENS_CALIBRATED;
            roundtrip(&L, &p);
        }
    }
}

/* A li-li-tangent lens file as written by hand. */
static void test_parse_tangent(void **state)
{
    static const char text[] =
        "fxdlens: 1\n"
        "provenance: calibrated fxd-calib FDDLT\n"
        "projection: orthographic\n"
        "image_size: 6000x4000\n"
        "focal: 1250\n"
        "fov: 110\n"
        "distortion: li-li-tangent\n"
        "# k1 k2 k3 p1 p2 x0 z0 ax az as\n"
        "coefficients: 0.2, -0.02, 0, 0.004, -0.002, 0.04, -0.02, 1.001, 0.999, 0.0005\n";
    fxd_lens L;
    fxd_lens_provenance p;
    fxd_text_error e;
    (void)state;
    assert_int_equal(fxd_lensfile_parse(text, strlen(text), &L, &p, &e), FXD_OK);
    assert_int_equal(L.proj, FXD_PROJ_ORTHOGRAPHIC);
    assert_int_equal(L.dist.model, FXD_DIST_LI_LI_TANGENT);
    assert_int_equal(L.dist.n, 10);
    ASSERT_NEAR(L.dist.c[0], 0.2, 0);
    ASSERT_NEAR(L.dist.c[5], 0.04, 0);
    ASSERT_NEAR(L.dist.c[7], 1.001, 0);
    ASSERT_NEAR(L.dist.c[9], 0.0005, 0);
    ASSERT_NEAR(L.cx, 2999.5, 0);
}

static void test_write_errors(void **state)
{
    fxd_lens L;
    fxd_lens_provenance p;
    char *t = NULL;
    size_t n = 0;
    (void)state;
    memset(&p, 0, sizeof p);
    assert_int_equal(fxd_lens_init(&L, FXD_PROJ_EQUIDISTANT, 640, 480, 319.5, 239.5, 200, M_PI), FXD_OK);
    assert_int_equal(fxd_lensfile_write(&L, &p, NULL, &n), FXD_E_ARG);
    assert_int_equal(fxd_lensfile_write(NULL, &p, &t, &n), FXD_E_ARG);
    assert_int_equal(fxd_lensfile_write(&L, NULL, &t, &n), FXD_E_ARG);
    strcpy(p.text, "two\nlines");
    assert_int_equal(fxd_lensfile_write(&L, &p, &t, &n), FXD_E_ARG);
    strcpy(p.text, "ends in a # comment");
    assert_int_equal(fxd_lensfile_write(&L, &p, &t, &n), FXD_E_ARG);
    strcpy(p.text, " leading blank");
    assert_int_equal(fxd_lensfile_write(&L, &p, &t, &n), FXD_E_ARG);
    memset(p.text, 'a', sizeof p.text); /* no NUL */
    assert_int_equal(fxd_lensfile_write(&L, &p, &t, &n), FXD_E_ARG);
    p.text[0] = 0;
    p.source = (fxd_lens_source)17;
    assert_int_equal(fxd_lensfile_write(&L, &p, &t, &n), FXD_E_ARG);
    p.source = FXD_LENS_NOMINAL;
    L.f = -1;
    assert_int_equal(fxd_lensfile_write(&L, &p, &t, &n), FXD_E_MODEL);
    L.f = 200;
    L.fov = NAN;
    assert_int_equal(fxd_lensfile_write(&L, &p, &t, &n), FXD_E_MODEL);
    L.fov = M_PI;
    L.dist.model = FXD_DIST_KANNALA_BRANDT; /* n = 0: invalid */
    assert_int_equal(fxd_lensfile_write(&L, &p, &t, &n), FXD_E_MODEL);
    L.dist.model = FXD_DIST_NONE;
    L.width = 20000;
    assert_int_equal(fxd_lensfile_write(&L, &p, &t, &n), FXD_E_MODEL);
    assert_null(t);
}

/* ---- Rejections ------------------------------------------------------------------ */

#define HEAD "fxdlens: 1\nprovenance: nominal\n"
#define BODY "projection: equidistant\nimage_size: 640x480\nfocal: 200\nfov: 180\n"
#define ORTHO "projection: orthographic\nimage_size: 640x480\nfocal: 200\nfov: 120\n"

typedef struct bad_case {
    const char *text;
    int status;
    unsigned line;
    const char *msg; /* a substring of the message */
} bad_case;

static const bad_case bad[] = {
    { "", FXD_E_PARSE, 0, "empty" },
    { "# only a comment\n\n", FXD_E_PARSE, 2, "empty" },
    { "projection: equidistant\n", FXD_E_PARSE, 1, "first key must be 'fxdlens: 1'" },
    { "fxdlens: 2\n", FXD_E_UNSUPPORTED, 1, "version 2" },
    { "fxdlens: 1.5\n", FXD_E_PARSE, 1, "not a format version" },
    { "fxdlens: one\n", FXD_E_PARSE, 1, "not a format version" },
    { HEAD BODY "lens: wide\n", FXD_E_PARSE, 7, "unknown key 'lens'" },
    { HEAD BODY "Focal: 3\n", FXD_E_PARSE, 7, "expected 'key: value'" },
    { HEAD BODY "fov: 190\n", FXD_E_PARSE, 7, "duplicate key 'fov' (first on line 6)" },
    { HEAD "projection equidistant\n", FXD_E_PARSE, 3, "expected 'key: value'" },
    { HEAD ": equidistant\n", FXD_E_PARSE, 3, "expected 'key: value'" },
    { HEAD "projection:\n", FXD_E_PARSE, 3, "has no value" },
    { HEAD "projection: # comment only\n", FXD_E_PARSE, 3, "has no value" },
    { HEAD "projection: fisheye\n", FXD_E_PARSE, 3, "unknown 'fisheye'" },
    { HEAD "image_size: 640 x 480\n", FXD_E_PARSE, 3, "WxH" },
    { HEAD "image_size: 0x480\n", FXD_E_PARSE, 3, "WxH" },
    { HEAD "image_size: 16385x480\n", FXD_E_PARSE, 3, "WxH" },
    { HEAD "image_size: 640x\n", FXD_E_PARSE, 3, "WxH" },
    { HEAD "image_size: -640x480\n", FXD_E_PARSE, 3, "WxH" },
    { HEAD "center: 1\n", FXD_E_PARSE, 3, "center" },
    { HEAD "center: 1, 2, 3\n", FXD_E_PARSE, 3, "more than 2" },
    { HEAD "center: 1,\n", FXD_E_PARSE, 3, "ends with a comma" },
    { HEAD "center: 1,,2\n", FXD_E_PARSE, 3, "empty entry" },
    { HEAD "center: 1e9, 2\n", FXD_E_MODEL, 3, "outside" },
    { HEAD "focal: nan\n", FXD_E_PARSE, 3, "'nan' is not a number" },
    { HEAD "focal: inf\n", FXD_E_PARSE, 3, "not a number" },
    { HEAD "focal: 1e999\n", FXD_E_PARSE, 3, "not a finite number" },
    { HEAD "focal: 0x10\n", FXD_E_PARSE, 3, "not a number" },
    { HEAD "focal: 1.5.2\n", FXD_E_PARSE, 3, "not a number" },
    { HEAD "focal: 0\n", FXD_E_MODEL, 3, "above 0" },
    { HEAD "focal: -200\n", FXD_E_MODEL, 3, "outside" },
    { HEAD "focal: 2e6\n", FXD_E_MODEL, 3, "outside" },
    { HEAD "skew: 1.5\n", FXD_E_MODEL, 3, "outside" },
    { HEAD "fov: 0\n", FXD_E_MODEL, 3, "above 0" },
    { HEAD "fov: 361\n", FXD_E_MODEL, 3, "outside" },
    { HEAD "fov: 7 rad\n", FXD_E_MODEL, 3, "outside" },
    { HEAD "fov: 180 degrees\n", FXD_E_PARSE, 3, "not a number" },
    { HEAD "distortion: brown\n", FXD_E_PARSE, 3, "unknown 'brown'" },
    { HEAD "coefficients: 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15\n", FXD_E_PARSE, 3, "more than 14" },
    { HEAD "coefficients: 0.1 abc\n", FXD_E_PARSE, 3, "'abc' is not a number" },
    { HEAD "coefficients: 1e7\n", FXD_E_MODEL, 3, "outside" },
    { "fxdlens: 1\nprovenance: guessed it\n", FXD_E_PARSE, 2, "not 'guessed it'" },
    { "fxdlens: 1\nprovenance: calibratedXXXXXXXXXXXXXXXXXX\n", FXD_E_PARSE, 2, "must start with" },
    { "fxdlens: 1\n" BODY, FXD_E_PARSE, 5, "missing key 'provenance'" },
    { HEAD "projection: equidistant\nimage_size: 640x480\nfocal: 200\n", FXD_E_PARSE, 5, "missing key 'fov'" },
    { HEAD "projection: equidistant\nimage_size: 640x480\nfov: 180\n", FXD_E_PARSE, 5, "missing key 'focal'" },
    { HEAD "projection: equidistant\nfocal: 200\nfov: 180\n", FXD_E_PARSE, 5, "missing key 'image_size'" },
    { HEAD "image_size: 640x480\nfocal: 200\nfov: 180\n", FXD_E_PARSE, 5, "missing key 'projection'" },
    { HEAD BODY "fx: 200\nfy: 200\n", FXD_E_PARSE, 7, "either focal or fx and fy" },
    { HEAD "projection: equidistant\nimage_size: 640x480\nfx: 200\nfov: 180\n", FXD_E_PARSE, 5, "fx and fy go together" },
    { HEAD "projection: rectilinear\nimage_size: 640x480\nfocal: 200\nfov: 180\n", FXD_E_MODEL, 6, "beyond the rectilinear" },
    { HEAD "projection: orthographic\nimage_size: 640x480\nfocal: 200\nfov: 190\n", FXD_E_MODEL, 6, "beyond the orthographic" },
    { HEAD BODY "coefficients: 0.1 0 0 0\n", FXD_E_PARSE, 7, "without a distortion model" },
    { HEAD BODY "distortion: kannala-brandt\n", FXD_E_PARSE, 7, "needs 'coefficients: k1 k2 k3 k4'" },
    { HEAD BODY "distortion: kannala-brandt\ncoefficients: 0.1 0.2\n", FXD_E_PARSE, 8, "takes 4 coefficients" },
    { HEAD BODY "distortion: opencv\ncoefficients: 0.1 0.2 0 0 0 0\n", FXD_E_PARSE, 8, "4, 5, 8, 12 or 14" },
    { HEAD BODY "distortion: li-li\ncoefficients: 0.1 0.2 0 0\n", FXD_E_PARSE, 8, "takes 5" },
    { HEAD BODY "distortion: li-li-tangent\ncoefficients: 0.1 0 0 0 0\n", FXD_E_MODEL, 6,
      "li-li-tangent needs a fov below 180 deg" },
    { HEAD ORTHO "distortion: li-li-tangent\ncoefficients: 0.1 0.2 0 0 0 0\n", FXD_E_PARSE, 8,
      "li-li-tangent takes 5, 7 or 10 coefficients (k1 k2 k3 p1 p2 [x0 z0 [ax az as]]), not 6" },
    { HEAD ORTHO "distortion: li-li-tangent\ncoefficients: 0.1 0 0 0 0 0 0 0 1 0\n", FXD_E_PARSE, 8,
      "ax and az (coefficients 8 and 9) must be above 0" },
    { HEAD ORTHO "distortion: li-li-tangent\ncoefficients: 0.1 0 0 0 0 0 0 1 -1 0\n", FXD_E_PARSE, 8,
      "must be above 0" },
    { HEAD ORTHO "distortion: li-li-tangent\ncoefficients: -0.2 0 0 0 0\n", FXD_E_MODEL, 8,
      "folds back at theta = 40.72 deg" },
    { HEAD ORTHO "distortion: li-li-tangent\ncoefficients: 0.1 0 0 nan 0\n", FXD_E_PARSE, 8, "" },
    { HEAD ORTHO "distortion: li-li-tangents\n", FXD_E_PARSE, 7, "li-li, li-li-tangent)" },
    { HEAD BODY "distortion: kannala-brandt\ncoefficients: -0.3 0 0 0\n", FXD_E_MODEL, 8, "folds back at theta = 60.4 deg" },
    { HEAD BODY "distortion: none\ncoefficients: 0\n", FXD_E_PARSE, 8, "without a distortion model" },
    { HEAD "projection: equidistant\x01\n", FXD_E_PARSE, 3, "control byte 0x01" },
    { HEAD "projection: equi\x7f" "distant\n", FXD_E_PARSE, 3, "control byte 0x7F" },
};

static void test_rejections(void **state)
{
    unsigned k;
    (void)state;
    for (k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        fxd_lens L, L0;
        fxd_lens_provenance p, p0;
        fxd_text_error e;
        int st;
        memset(&L, 0x5A, sizeof L);
        memset(&p, 0x5A, sizeof p);
        memcpy(&L0, &L, sizeof L); /* bytes, padding included */
        memcpy(&p0, &p, sizeof p);
        st = parse_str(bad[k].text, &L, &p, &e);
        if (st != bad[k].status || e.line != bad[k].line || !strstr(e.message, bad[k].msg))
            print_error("case %u: status %d line %u '%s'; expected %d line %u '%s'\n", k, st, e.line,
                        e.message, bad[k].status, bad[k].line, bad[k].msg);
        assert_int_equal(st, bad[k].status);
        assert_int_equal(e.status, bad[k].status);
        assert_int_equal(e.line, bad[k].line);
        assert_non_null(strstr(e.message, bad[k].msg));
        assert_memory_equal(&L, &L0, sizeof L); /* untouched on failure */
        assert_memory_equal(&p, &p0, sizeof p);
        /* and without an error struct, the same status */
        assert_int_equal(parse_str(bad[k].text, &L, NULL, NULL), bad[k].status);
    }
    print_message("  %u malformed lens files rejected with their line\n", k);
}

static void test_limits(void **state)
{
    fxd_lens L;
    fxd_text_error e;
    char *big;
    size_t n;
    (void)state;
    /* a NUL byte: the line it is on */
    {
        static const char t[] = HEAD "projection: equi\0distant\n";
        assert_int_equal(fxd_lensfile_parse(t, sizeof t - 1, &L, NULL, &e), FXD_E_PARSE);
        assert_int_equal(e.line, 3);
        assert_non_null(strstr(e.message, "control byte 0x00"));
    }
    /* a line of 1025 bytes */
    big = (char *)malloc(FXD_LENSFILE_MAX_LEN + 2);
    assert_non_null(big);
    n = (size_t)sprintf(big, HEAD "provenance: ");
    memset(big + n, 'a', 1100);
    big[n + 1100] = '\n';
    assert_int_equal(fxd_lensfile_parse(big, n + 1101, &L, NULL, &e), FXD_E_PARSE);
    assert_int_equal(e.line, 3);
    assert_non_null(strstr(e.message, "longer than 1024"));
    /* provenance text longer than 255 bytes */
    n = (size_t)sprintf(big, "fxdlens: 1\nprovenance: nominal ");
    memset(big + n, 'a', 300);
    big[n + 300] = '\n';
    assert_int_equal(fxd_lensfile_parse(big, n + 301, &L, NULL, &e), FXD_E_PARSE);
    assert_int_equal(e.line, 2);
    assert_non_null(strstr(e.message, "longer than 255"));
    /* a file above 64 KiB, even of comments */
    memset(big, '#', FXD_LENSFILE_MAX_LEN + 1);
    assert_int_equal(fxd_lensfile_parse(big, FXD_LENSFILE_MAX_LEN + 1, &L, NULL, &e), FXD_E_PARSE);
    assert_int_equal(e.line, 0);
    free(big);
    assert_int_equal(fxd_lensfile_parse(NULL, 0, &L, NULL, &e), FXD_E_ARG);
    assert_int_equal(fxd_lensfile_parse(example, strlen(example), NULL, NULL, &e), FXD_E_ARG);
}

/* ---- OpenCV import ------------------------------------------------------------------- */

/* As cv::FileStorage writes it (OpenCV's camera_calibration tutorial). */
static const char cv_yaml[] =
    "%YAML:1.0\n"
    "---\n"
    "calibration_time: \"Wed 08 May 2024 10:21:17 AM CEST\"\n"
    "nr_of_frames: 25\n"
    "image_width: 640\n"
    "image_height: 480\n"
    "board_width: 9\n"
    "board_height: 6\n"
    "square_size: 50.\n"
    "# flags:  +fix_principal_point +zero_tangent_dist\n"
    "flags: 12\n"
    "fisheye_model: 0\n"
    "camera_matrix: !!opencv-matrix\n"
    "   rows: 3\n"
    "   cols: 3\n"
    "   dt: d\n"
    "   data: [ 6.5746697944293521e+02, 0., 3.1950000000000000e+02, 0.,\n"
    "       6.5746697944293521e+02, 2.3950000000000000e+02, 0., 0., 1. ]\n"
    "distortion_coefficients: !!opencv-matrix\n"
    "   rows: 5\n"
    "   cols: 1\n"
    "   dt: d\n"
    "   data: [ -4.1802327176423804e-01, 5.0715244063187526e-01, 0., 0.,\n"
    "       -5.7843597214487474e-01 ]\n"
    "avg_reprojection_error: 3.9239202339324643e-01\n"
    "per_view_reprojection_errors: !!opencv-matrix\n"
    "   rows: 2\n"
    "   cols: 1\n"
    "   dt: f\n"
    "   data: [ 3.49119902e-01, 4.52335417e-01 ]\n"
    "extrinsic_parameters: !!opencv-matrix\n"
    "   rows: 2\n"
    "   cols: 6\n"
    "   dt: d\n"
    "   data: [ -1.3e-01, 2.4e-01, -3.0e+00, -9.0e+01, -1.3e+02, 5.5e+02,\n"
    "       1.1e-01, 1.9e-01, -3.1e+00, -8.0e+01, -1.2e+02, 5.0e+02 ]\n"
    "rvecs:\n"
    "   - [ 1., 2., 3. ]\n"
    "   - [ 4., 5., 6. ]\n";

static const char cv_json_fisheye[] =
    "{\n"
    "    \"image_width\": 1920,\n"
    "    \"image_height\": 1080,\n"
    "    \"distortion_model\": \"fisheye\",\n"
    "    \"K\": {\n"
    "        \"type_id\": \"opencv-matrix\",\n"
    "        \"rows\": 3,\n"
    "        \"cols\": 3,\n"
    "        \"dt\": \"d\",\n"
    "        \"data\": [ 6.1240000000000000e+02, 1.2860400000000000e+00, 9.6120000000000005e+02, 0.,\n"
    "            6.1190000000000000e+02, 5.3870000000000005e+02, 0., 0., 1. ]\n"
    "    },\n"
    "    \"D\": {\n"
    "        \"type_id\": \"opencv-matrix\",\n"
    "        \"rows\": 4,\n"
    "        \"cols\": 1,\n"
    "        \"dt\": \"d\",\n"
    "        \"data\": [ 2.5399999999999999e-02, -6.7000000000000002e-03,\n"
    "            1.1000000000000001e-03, -1.2000000000000000e-04 ]\n"
    "    },\n"
    "    \"views\": [ { \"r\": [ 1, 2, 3 ], \"ok\": true, \"note\": \"a \\\"quoted\\\" \\u00e9\" }, null ],\n"
    "    \"square_size\": 25.0\n"
    "    // flags: +fix_k3 (FileStorage writes comments so)\n"
    "    ,\n"
    "    \"rms\": 1.8e-01\n"
    "}\n";

static void test_opencv_yaml(void **state)
{
    fxd_opencv_calib c;
    fxd_lens L, L2;
    fxd_lens_provenance p;
    fxd_text_error e;
    char *t = NULL;
    size_t n = 0;
    (void)state;
    assert_int_equal(fxd_opencv_parse(cv_yaml, strlen(cv_yaml), &c, &e), FXD_OK);
    ASSERT_NEAR(c.K[0], 6.5746697944293521e+02, 0);
    ASSERT_NEAR(c.K[2], 3.1950000000000000e+02, 0);
    ASSERT_NEAR(c.K[5], 2.3950000000000000e+02, 0);
    ASSERT_NEAR(c.K[8], 1, 0);
    assert_int_equal(c.nd, 5);
    ASSERT_NEAR(c.D[4], -5.7843597214487474e-01, 0);
    assert_int_equal(c.width, 640);
    assert_int_equal(c.height, 480);
    assert_int_equal(c.fisheye, 0);
    assert_int_equal(c.json, 0);
    assert_int_equal(c.line_k, 13);
    assert_int_equal(c.line_d, 19);
    assert_int_equal(fxd_opencv_to_lens(&c, NULL, &L, &p, &e), FXD_OK);
    assert_int_equal(L.proj, FXD_PROJ_RECTILINEAR);
    assert_int_equal(L.dist.model, FXD_DIST_OPENCV);
    assert_int_equal(L.dist.n, 5);
    assert_int_equal(p.source, FXD_LENS_OPENCV);
    /* the fitted field reaches the corners: 31.3 deg off the axis for the
     * ideal lens, further with this barrel distortion */
    assert_true(L.fov / 2 > 33 * DEG && L.fov / 2 < 40 * DEG);
    {
        double ray[3];
        assert_int_equal(fxd_lens_unproject(&L, -0.5, -0.5, ray), 1);
        assert_int_equal(fxd_lens_unproject(&L, 639.5, 479.5, ray), 1);
    }
    /* into a lens file and back */
    assert_int_equal(fxd_lensfile_write(&L, &p, &t, &n), FXD_OK);
    assert_int_equal(fxd_lensfile_parse(t, n, &L2, NULL, &e), FXD_OK);
    assert_lens_equal(&L, &L2);
    free(t);
    /* the caller sets the field and the size */
    {
        fxd_opencv_import_opts o = fxd_opencv_import_opts_default();
        o.fov = 60 * DEG;
        o.width = 1280;
        o.height = 960;
        assert_int_equal(fxd_opencv_to_lens(&c, &o, &L, NULL, &e), FXD_OK);
        ASSERT_NEAR(L.fov, 60 * DEG, 0);
        assert_int_equal(L.width, 1280);
        o.model = 1; /* contradicts fisheye_model: 0 */
        assert_int_equal(fxd_opencv_to_lens(&c, &o, &L, NULL, &e), FXD_E_PARSE);
        assert_non_null(strstr(e.message, "the file says pinhole"));
        o.model = 0;
        o.fov = 179.99 * DEG; /* folds before that */
        assert_int_equal(fxd_opencv_to_lens(&c, &o, &L, NULL, &e), FXD_E_MODEL);
        assert_int_equal(e.line, 19);
        assert_non_null(strstr(e.message, "folds back at theta"));
    }
}

static void test_opencv_json(void **state)
{
    fxd_opencv_calib c;
    fxd_lens L;
    fxd_lens_provenance p;
    fxd_text_error e;
    (void)state;
    assert_int_equal(fxd_opencv_parse(cv_json_fisheye, strlen(cv_json_fisheye), &c, &e), FXD_OK);
    assert_int_equal(c.json, 1);
    assert_int_equal(c.fisheye, 1);
    assert_int_equal(c.nd, 4);
    assert_int_equal(c.line_k, 5);
    ASSERT_NEAR(c.D[3], -1.2e-4, 0);
    assert_int_equal(fxd_opencv_to_lens(&c, NULL, &L, &p, &e), FXD_OK);
    assert_int_equal(L.proj, FXD_PROJ_EQUIDISTANT);
    assert_int_equal(L.dist.model, FXD_DIST_KANNALA_BRANDT);
    ASSERT_NEAR(L.skew, 1.28604 / 612.4, 1e-15);
    ASSERT_NEAR(L.fy, 611.9, 0);
    assert_non_null(strstr(p.text, "cv::fisheye"));
    assert_non_null(strstr(p.text, "JSON"));
    /* 4 coefficients and no flag: ambiguous until the caller says */
    {
        const char *t = "{ \"K\": [ 500, 0, 320, 0, 500, 240, 0, 0, 1 ], \"D\": [ 0.1, 0.01, 0, 0 ],\n"
                        "  \"image_size\": [ 640, 480 ] }";
        fxd_opencv_import_opts o = fxd_opencv_import_opts_default();
        assert_int_equal(fxd_opencv_parse(t, strlen(t), &c, &e), FXD_OK);
        assert_int_equal(c.fisheye, -1);
        assert_int_equal(c.width, 640);
        assert_int_equal(fxd_opencv_to_lens(&c, &o, &L, NULL, &e), FXD_E_PARSE);
        assert_int_equal(e.line, 1);
        assert_non_null(strstr(e.message, "say which"));
        o.model = 0;
        assert_int_equal(fxd_opencv_to_lens(&c, &o, &L, NULL, &e), FXD_OK);
        assert_int_equal(L.dist.model, FXD_DIST_OPENCV);
        o.model = 1;
        assert_int_equal(fxd_opencv_to_lens(&c, &o, &L, NULL, &e), FXD_OK);
        assert_int_equal(L.dist.model, FXD_DIST_KANNALA_BRANDT);
    }
}

#define YH "%YAML:1.0\n---\n"
#define YK "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"
#define YSIZE "image_width: 640\nimage_height: 480\n"

static const bad_case cv_bad[] = {
    { "", FXD_E_PARSE, 0, "no '%YAML:1.0' header" },
    { "camera_matrix: 1\n", FXD_E_PARSE, 1, "starts with '%YAML:1.0'" },
    { "<?xml version=\"1.0\"?>\n<opencv_storage>\n", FXD_E_UNSUPPORTED, 1, "XML" },
    { YH YSIZE, FXD_E_PARSE, 0, "no camera matrix" },
    { YH "   rows: 3\n", FXD_E_PARSE, 3, "outside any key" },
    { YH "camera_matrix [1]\n", FXD_E_PARSE, 3, "expected 'key: value'" },
    { YH "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 2. ]\n", FXD_E_PARSE, 3, "rows x cols = 3 x 3 but data has 2" },
    { YH "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: i\n   data: [ 1, 0, 0, 0, 1, 0, 0, 0, 1 ]\n", FXD_E_UNSUPPORTED, 3, "dt 'i'" },
    { YH "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., .Inf, 0., 500., 240., 0., 0., 1. ]\n", FXD_E_PARSE, 7, "'.Inf' is not a finite number" },
    { YH "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., .Nan, 0., 500., 240., 0., 0., 1. ]\n", FXD_E_PARSE, 7, "not a finite number" },
    { YH "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320.,\n 0., 500., 240., 0., 0., 1.\n", FXD_E_PARSE, 8, "not closed" },
    { YH "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500. 0. ]\n", FXD_E_PARSE, 7, "expected ',' or ']'" },
    { YH "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   type: d\n", FXD_E_PARSE, 6, "unexpected 'type' in a matrix" },
    { YH "camera_matrix: !!opencv-matrix\n   rows: 3\n   rows: 3\n", FXD_E_PARSE, 5, "one whole number" },
    { YH "camera_matrix: !!opencv-matrix\n   rows: 3.5\n", FXD_E_PARSE, 4, "one whole number" },
    { YH "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n", FXD_E_PARSE, 3, "needs rows, cols, dt and data" },
    { YH "camera_matrix: !!opencv-matrix\n   rows: 1\n   cols: 9\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n", FXD_E_PARSE, 3, "3 x 3, not 1 x 9" },
    { YH "camera_matrix: [ 500., 0., 320. ]\n", FXD_E_PARSE, 3, "3 numbers, expected 9" },
    { YH "camera_matrix: 500\n", FXD_E_PARSE, 3, "expected a matrix or a list" },
    { YH "camera_matrix:\n   - 1\n", FXD_E_PARSE, 3, "no value" },
    { YH "camera_matrix: { a: 1 }\n", FXD_E_UNSUPPORTED, 3, "not one FileStorage writes" },
    { YH YK "K: [ 1, 0, 0, 0, 1, 0, 0, 0, 1 ]\n", FXD_E_PARSE, 8, "'K' and 'camera_matrix' (line 3) both given" },
    { YH YK YK, FXD_E_PARSE, 8, "duplicate key 'camera_matrix' (first on line 3)" },
    { YH YK "D: [ 0.1, 0.2, 0.3 ]\n", FXD_E_PARSE, 8, "3 coefficients; OpenCV takes 4, 5, 8, 12 or 14" },
    { YH YK "D: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [ 0., 0., 0., 0. ]\n", FXD_E_PARSE, 8, "one row or column" },
    { YH YK "image_width: 640.5\n", FXD_E_PARSE, 8, "whole number" },
    { YH YK "image_width: 640\n", FXD_E_PARSE, 8, "go together" },
    { YH YK "image_size: [ 640, 480 ]\nimage_width: 640\n", FXD_E_PARSE, 8, "both given" },
    { YH YK "image_size: [ 640 ]\n", FXD_E_PARSE, 8, "[ width, height ]" },
    { YH YK "fisheye_model: 2\n", FXD_E_PARSE, 8, "0 or 1" },
    { YH YK "distortion_model: mei\n", FXD_E_PARSE, 8, "expected fisheye" },
    { YH YK "fisheye_model: 1\ndistortion_model: plumb_bob\n", FXD_E_PARSE, 9, "contradicts fisheye_model (line 8)" },
    { YH YK "image_width: 640 junk\n", FXD_E_PARSE, 8, "junk after a number" },
    { YH YK "distortion_model: \"fisheye\n", FXD_E_PARSE, 8, "quoted string not closed" },
    { YH YK "%YAML:1.0\n", FXD_E_PARSE, 8, "second YAML directive" },
    { YH YK "image_width:640\n", FXD_E_PARSE, 8, "blank after" },
    { YH "camera_matrix: !!opencv-matrix\n   rows: 3\x01\n", FXD_E_PARSE, 4, "control byte 0x01" },
    { "{ \"K\": [ 500, 0, 320, 0, 500, 240, 0, 0, 1 ] } x", FXD_E_PARSE, 1, "text after the closing" },
    { "{ \"K\": [ 500, 0, 320, 0, 500, 240, 0, 0, 1 ]\n", FXD_E_PARSE, 2, "not closed by '}'" },
    { "{ \"K\": [ 500, 0, 320, 0, 500, 240, 0, 0, 1 ],\n \"x\": [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]] }",
      FXD_E_PARSE, 2, "nested deeper than 64" },
    { "{ \"K\": { \"type_id\": \"opencv-matrix\", \"rows\": 3, \"cols\": 3, \"dt\": \"d\", \"data\": [ 1, 2 ], \"extra\": 1 } }", FXD_E_PARSE, 1, "unexpected \"extra\" in a matrix" },
    { "{ \"K\": { \"type_id\": \"opencv-nd-matrix\" } }", FXD_E_UNSUPPORTED, 1, "opencv-matrix" },
    { "{ \"K\": { \"rows\": 3 } }", FXD_E_PARSE, 1, "without \"type_id\"" },
    { "{ \"K\": [ 500, 0, 320, 0, 500, 240, 0, 0, NaN ] }", FXD_E_PARSE, 1, "not a finite number" },
    { "{ \"K\": [ 500, 0, 320, 0, 500, 240, 0, 0, 1 ], \"s\": \"a\nb\" }", FXD_E_PARSE, 1, "string not closed" },
    { "{ \"K\": [ 500, 0, 320, 0, 500, 240, 0, 0, 1 ], \"s\": \"\\q\" }", FXD_E_PARSE, 1, "bad escape" },
    { "{ \"K\": [ 500, 0, 320, 0, 500, 240, 0, 0, 1 ], \"s\": \"\\u12\" }", FXD_E_PARSE, 1, "bad \\u escape" },
    { "{ \"K\": [ 500, 0, 320, 0, 500, 240, 0, 0, 1 ], \"t\": nope }", FXD_E_PARSE, 1, "expected a JSON value" },
    { "{ \"K\" [ 1 ] }", FXD_E_PARSE, 1, "expected ':'" },
    { "{ K: 1 }", FXD_E_PARSE, 1, "expected a \"key\"" },
    { "{ \"K\": [ 500, 0, 320, 0, 500, 240, 0, 0, 1 ],", FXD_E_PARSE, 1, "object not closed" },
};

static void test_opencv_rejections(void **state)
{
    unsigned k;
    (void)state;
    for (k = 0; k < sizeof cv_bad / sizeof cv_bad[0]; k++) {
        fxd_opencv_calib c;
        fxd_text_error e;
        int st = fxd_opencv_parse(cv_bad[k].text, strlen(cv_bad[k].text), &c, &e);
        if (st != cv_bad[k].status || e.line != cv_bad[k].line || !strstr(e.message, cv_bad[k].msg))
            print_error("case %u: status %d line %u '%s'; expected %d line %u '%s'\n", k, st, e.line,
                        e.message, cv_bad[k].status, cv_bad[k].line, cv_bad[k].msg);
        assert_int_equal(st, cv_bad[k].status);
        assert_int_equal(e.line, cv_bad[k].line);
        assert_non_null(strstr(e.message, cv_bad[k].msg));
        assert_int_equal(fxd_opencv_parse(cv_bad[k].text, strlen(cv_bad[k].text), &c, NULL), cv_bad[k].status);
    }
    print_message("  %u malformed OpenCV files rejected with their line\n", k);
    {
        /* a skipped node's scalar is not parsed (only its indentation counts) */
        static const char skipped[] = YH YK "calibration_time: \"unclosed\nnote: [ 1,\n   2 ]\n";
        fxd_opencv_calib c;
        assert_int_equal(fxd_opencv_parse(skipped, strlen(skipped), &c, NULL), FXD_OK);
    }
    {
        static const char t[] = YH "camera_matrix: 1\0\n";
        fxd_opencv_calib c;
        fxd_text_error e;
        assert_int_equal(fxd_opencv_parse(t, sizeof t - 1, &c, &e), FXD_E_PARSE);
        assert_int_equal(e.line, 3);
        assert_int_equal(fxd_opencv_parse(NULL, 0, &c, &e), FXD_E_ARG);
    }
}

/* Calibrations that parse but do not make a lens. */
static void test_opencv_to_lens_errors(void **state)
{
    static const struct {
        const char *text;
        int status;
        const char *msg;
    } t[] = {
        { YH "camera_matrix: [ 500., 1., 320., 0., 500., 240., 0., 0., 1. ]\n" YSIZE, FXD_E_UNSUPPORTED, "skew" },
        { YH "camera_matrix: [ 500., 0., 320., 0., 500., 240., 0., 0., 2. ]\n" YSIZE, FXD_E_PARSE, "[0 0 1]" },
        { YH "camera_matrix: [ 500., 0., 320., 1., 500., 240., 0., 0., 1. ]\n" YSIZE, FXD_E_PARSE, "[0 fy cy]" },
        { YH "camera_matrix: [ -500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n" YSIZE, FXD_E_MODEL, "fx and fy" },
        { YH "camera_matrix: [ 500., 0., 1e9, 0., 500., 240., 0., 0., 1. ]\n" YSIZE, FXD_E_MODEL, "principal point" },
        { YH YK, FXD_E_PARSE, "no image size" },
        { YH YK YSIZE "fisheye_model: 1\nD: [ 0.1, 0, 0, 0, 0 ]\n", FXD_E_PARSE, "cv::fisheye takes 4" },
        /* beyond what a lens file holds (found by fuzz_opencv) */
        { YH YK YSIZE "fisheye_model: 1\nD: [ 0.02, -0.01, 190000000000000000e-03, 0 ]\n", FXD_E_MODEL, "beyond" },
        { YH "camera_matrix: [ 500., 250., 320., 0., 500., 240., 0., 0., 1. ]\nfisheye: 1\n" YSIZE "D: [ 0., 0., 0., 0. ]\n", FXD_E_OK_SENTINEL, "" },
    };
    unsigned k;
    (void)state;
    for (k = 0; k < sizeof t / sizeof t[0]; k++) {
        fxd_opencv_calib c;
        fxd_lens L;
        fxd_text_error e;
        int st;
        assert_int_equal(fxd_opencv_parse(t[k].text, strlen(t[k].text), &c, &e), FXD_OK);
        st = fxd_opencv_to_lens(&c, NULL, &L, NULL, &e);
        if (t[k].status == FXD_E_OK_SENTINEL) {
            assert_int_equal(st, FXD_OK); /* fisheye skew 0.5 is allowed */
            ASSERT_NEAR(L.skew, 0.5, 0);
            continue;
        }
        if (st != t[k].status || !strstr(e.message, t[k].msg))
            print_error("case %u: status %d '%s'\n", k, st, e.message);
        assert_int_equal(st, t[k].status);
        assert_non_null(strstr(e.message, t[k].msg));
    }
    {
        fxd_opencv_calib c;
        fxd_lens L;
        fxd_opencv_import_opts o = fxd_opencv_import_opts_default();
        memset(&c, 0, sizeof c);
        assert_int_equal(fxd_opencv_to_lens(NULL, NULL, &L, NULL, NULL), FXD_E_ARG);
        o.model = 3;
        assert_int_equal(fxd_opencv_to_lens(&c, &o, &L, NULL, NULL), FXD_E_ARG);
        o.model = -1;
        o.fov = NAN;
        assert_int_equal(fxd_opencv_to_lens(&c, &o, &L, NULL, NULL), FXD_E_ARG);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_example),
        cmocka_unit_test(test_syntax_variants),
        cmocka_unit_test(test_roundtrip),
        cmocka_unit_test(test_parse_tangent),
        cmocka_unit_test(test_write_errors),
        cmocka_unit_test(test_rejections),
        cmocka_unit_test(test_limits),
        cmocka_unit_test(test_opencv_yaml),
        cmocka_unit_test(test_opencv_json),
        cmocka_unit_test(test_opencv_rejections),
        cmocka_unit_test(test_opencv_to_lens_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
