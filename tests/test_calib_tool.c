/*
 * test_calib_tool.c - end-to-end tests of fxd-calib (solve, intersect,
 * plane), run as processes from $FXD_BIN under the optional $FXD_RUNNER,
 * in a fresh mkdtemp directory (kept with FXD_KEEP_TEST_DIR). Inputs are
 * synthetic control fields (tests/common/calib_synth.h); outputs are
 * checked with the library: coefficient and lens files parsed, maps built
 * and compared, the plane's map opened and applied with fxd-apply.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fxdewarp/calib.h"
#include "fxdewarp/calibfile.h"
#include "fxdewarp/io.h"
#include "fxdewarp/lensfile.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/model.h"
#include "fxdewarp/status.h"

#include "common/calib_synth.h"
#include "common/run.h"

#define PATH_LEN TR_PATH_LEN
#define DEG (M_PI / 180)
#define PITCH 0.006

#define ASSERT_NEAR_TOOL(a, b, tol) assert_true(fabs((a) - (b)) <= (tol))

#define g_dir (tr_suite.dir)

/* ---- Files and processes (tests/common/run.c) ------------------------------ */

static const char *P(const char *name)
{
    return tr_path(g_dir, name);
}

static char *slurp(const char *path, size_t *len)
{
    return tr_slurp(path, len);
}

static int file_has(const char *path, const char *s)
{
    return tr_file_has(path, s);
}

static int err_has(const char *s)
{
    return file_has(P("stderr.txt"), s);
}

/* A tool of $FXD_BIN, stdin from /dev/null, stdout to `out`. */
#define run_tool(...) tr_run(NULL, __VA_ARGS__)

/* Entries of g_dir with ".tmp." in their names (atomic-write leftovers). */
static int count_tmp(void)
{
    return tr_count_entries(g_dir, 0);
}

static int group_setup(void **state)
{
    (void)state;
    return tr_suite_setup("fxd-test-calib");
}

/* ---- Synthetic inputs -------------------------------------------------------- */

static double g_X[CS_POINTS][3];
static cs_cam g_cam[2];

/* Two photos of the field (7.5 mm, B = 1 m, the suites' distortion, 0.01 mm
 * noise): p1.csv in mm from the centre, p2.csv in pixels from the corner;
 * every 4th point a check point in p1 (p2 leaves it to the other photo);
 * m.csv the check points' matched pixel positions. */
static void write_two_photos(void)
{
    cs_rng rng = { 1 }, nrng = { 42 };
    FILE *f1 = fopen(P("p1.csv"), "w"), *f2 = fopen(P("p2.csv"), "w"), *fm = fopen(P("m.csv"), "w");
    int i, k;
    assert_non_null(f1);
    assert_non_null(f2);
    assert_non_null(fm);
    cs_field(&rng, g_X);
    cs_stations(g_cam, 7.5, 1000);
    for (k = 0; k < 2; k++)
        cs_distort(&g_cam[k], 1);
    fprintf(f1, "# photo 1 of the synthetic field\n# units: object=mm image=mm pitch=0.006\nid,X,Y,Z,x,z,role\n");
    fprintf(f2, "# units: object=mm image=px origin=corner pitch=0.006\nid,X,Y,Z,x,z\n");
    fprintf(fm, "# units: image=px origin=corner\nid,x1,z1,x2,z2\n");
    for (i = 0; i < CS_POINTS; i++) {
        double xz[4];
        for (k = 0; k < 2; k++) {
            assert_true(cs_photo(&g_cam[k], g_X[i], &xz[2 * k], &xz[2 * k + 1]));
            xz[2 * k] += 0.01 * cs_gauss(&nrng);
            xz[2 * k + 1] += 0.01 * cs_gauss(&nrng);
        }
        fprintf(f1, "P%02d,%.4f,%.4f,%.4f,%.6f,%.6f,%s\n", i + 1, g_X[i][0], g_X[i][1], g_X[i][2],
                xz[0], xz[1], i % 4 == 0 ? "check" : "");
        fprintf(f2, "P%02d,%.4f,%.4f,%.4f,%.4f,%.4f\n", i + 1, g_X[i][0], g_X[i][1], g_X[i][2],
                2999.5 + xz[2] / PITCH, 1999.5 + xz[3] / PITCH);
        if (i % 4 == 0)
            fprintf(fm, "P%02d,%.4f,%.4f,%.4f,%.4f\n", i + 1, 2999.5 + xz[0] / PITCH,
                    1999.5 + xz[1] / PITCH, 2999.5 + xz[2] / PITCH, 1999.5 + xz[3] / PITCH);
    }
    fclose(f1);
    fclose(f2);
    fclose(fm);
}

/* "  FDLT   mX mY mZ mt ..." of the stdout table */
static void table_line(const char *out, const char *method, double m[4])
{
    char key[32];
    const char *p;
    snprintf(key, sizeof key, "\n  %-11s ", method);
    p = strstr(out, "m_X");
    assert_non_null(p);
    p = strstr(p, key);
    assert_non_null(p);
    assert_int_equal(sscanf(p + strlen(key), "%lf %lf %lf %lf", &m[0], &m[1], &m[2], &m[3]), 4);
}

/* ---- Tests ------------------------------------------------------------------------ */

static void test_help_and_usage(void **state)
{
    static const char *const subs[] = { "solve", "intersect", "plane" };
    unsigned i;
    (void)state;
    TR_NEED_BIN();
    for (i = 0; i < 3; i++) {
        assert_int_equal(run_tool(P("help.txt"), "fxd-calib", subs[i], "--help", NULL), 0);
        assert_true(file_has(P("help.txt"), "EXIT CODES"));
        assert_true(file_has(P("help.txt"), "Example"));
        assert_true(file_has(P("help.txt"), "  5  output could not be written"));
        assert_true(file_has(P("help.txt"), "exit code 3 also covers"));
    }
    assert_int_equal(run_tool(P("help.txt"), "fxd-calib", "--help", NULL), 0);
    assert_true(file_has(P("help.txt"), "fxd-calib intersect"));
    assert_true(file_has(P("help.txt"), "--check ID,ID"));
    write_two_photos();
    assert_int_equal(run_tool(NULL, "fxd-calib", NULL), 1);
    assert_true(err_has("no photo"));
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p1.csv"), "--bogus", NULL), 1);
    assert_true(err_has("--bogus"));
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p1.csv"), NULL), 1);
    assert_true(err_has("--focal is required"));
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p1.csv"), "--focal", "7.5furlong", NULL), 1);
    assert_true(err_has("unknown unit"));
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p1.csv"), "--focal", "7.5mm", "--check", "P99", NULL), 1);
    assert_true(err_has("no point 'P99'"));
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p1.csv"), "--focal", "7.5mm", "--lens-out",
                              P("x.lens"), NULL), 1);
    assert_true(err_has("--size"));
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p1.csv"), P("p1.csv"), P("p1.csv"), "--focal", "7.5",
                              NULL), 1);
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p1.csv"), "--focal", "7.5", "--method", "dlt", NULL), 1);
    /* p2 is in pixels from the corner: needs the frame size */
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p2.csv"), "--focal", "7.5mm", NULL), 1);
    assert_true(err_has("origin=corner"));
    assert_int_equal(run_tool(NULL, "fxd-calib", "intersect", P("a"), NULL), 1);
    assert_int_equal(run_tool(NULL, "fxd-calib", "plane", P("s.csv"), NULL), 1);
}

static void test_two_photos(void **state)
{
    double fdlt[4], fddlt[4];
    char *out;
    fxd_calib_coeffs_file cf;
    fxd_text_error e;
    size_t len;
    int k;
    (void)state;
    TR_NEED_BIN();
    write_two_photos();
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p1.csv"), P("p2.csv"), "--focal", "7.5mm", "--size",
                              "6000x4000", "--coeffs-out", P("a.coeffs"), "--coeffs-out", P("b.coeffs"), NULL),
                     0);
    out = slurp(P("stdout.txt"), NULL);
    assert_non_null(out);
    assert_non_null(strstr(out, "60 control points, 20 check points"));
    assert_non_null(strstr(out, "residuals, measured - computed (mm)"));
    assert_non_null(strstr(out, "residuals, measured - computed (px)"));
    assert_non_null(strstr(out, "P02        control"));
    assert_non_null(strstr(out, "P01        check"));
    assert_non_null(strstr(out, "l1..l11:"));
    assert_non_null(strstr(out, "k1 k2 k3 p1 p2 (tangent plane, mm)"));
    assert_non_null(strstr(out, "k1 k2 k3 p1 p2 (tangent plane, px)"));
    {
        const char *b = strstr(out, "base (FDDLT projection centres): ");
        double base;
        assert_non_null(b);
        assert_int_equal(sscanf(b + strlen("base (FDDLT projection centres): "), "%lf", &base), 1);
        assert_true(fabs(base - 1000) < 30);
    }
    table_line(out, "FDLT", fdlt);
    table_line(out, "FDDLT", fddlt);
    print_message("fxd-calib: FDLT m_t %.1f mm, FDDLT m_t %.1f mm\n", fdlt[3], fddlt[3]);
    assert_true(fddlt[3] < 0.7 * fdlt[3]);
    assert_true(fabs(fddlt[3] - (fddlt[0] + fddlt[1] + fddlt[2]) / 3) < 1e-3);
    assert_non_null(strstr(out, "(20 check points in both photos)"));
    free(out);
    for (k = 0; k < 2; k++) {
        char *t = slurp(P(k ? "b.coeffs" : "a.coeffs"), &len);
        assert_non_null(t);
        assert_int_equal(fxd_calib_coeffs_parse(t, len, &cf, &e), FXD_OK);
        assert_int_equal(cf.c.method, FXD_CALIB_FDDLT);
        assert_int_equal(cf.image, k ? FXD_IMAGE_UNIT_PX : FXD_IMAGE_UNIT_MM);
        assert_true(cf.c.f == (k ? 7.5 / PITCH : 7.5));
        assert_true(cf.width == 6000 && cf.points == 60);
        free(t);
    }
    assert_int_equal(count_tmp(), 0);

    /* one photo: image-space check residuals, --check in addition to the role column */
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p1.csv"), "--focal", "7.5", "--check", "P02,P03", "-q",
                              NULL), 0);
    assert_true(file_has(P("stdout.txt"), "58 control points, 22 check points"));
    assert_true(file_has(P("stdout.txt"), "check points in photo 1 (image space, mm): FDLT rms"));
    {
        char *t = slurp(P("stdout.txt"), NULL);
        assert_null(strstr(t, "residuals, measured"));
        assert_null(strstr(t, "m_X"));
        free(t);
    }
}

static void test_intersect_tool(void **state)
{
    char *out, *line;
    unsigned n = 0;
    (void)state;
    TR_NEED_BIN();
    write_two_photos();
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p1.csv"), P("p2.csv"), "--focal", "7.5mm", "--size",
                              "6000x4000", "--coeffs-out", P("a.coeffs"), "--coeffs-out", P("b.coeffs"), "-q",
                              NULL), 0);
    assert_int_equal(run_tool(NULL, "fxd-calib", "intersect", P("a.coeffs"), P("b.coeffs"), P("m.csv"), "-o",
                              P("xyz.csv"), NULL), 0);
    assert_true(err_has("wrote"));
    out = slurp(P("xyz.csv"), NULL);
    assert_non_null(out);
    assert_non_null(strstr(out, "# units: object=mm\nid,X,Y,Z,m_X,m_Y,m_Z,s0\n"));
    for (line = strtok(out, "\n"); line; line = strtok(NULL, "\n")) {
        int idx;
        double X, Y, Z, mx, my, mz, s0;
        if (sscanf(line, "P%d,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &idx, &X, &Y, &Z, &mx, &my, &mz, &s0) != 8)
            continue;
        assert_true(idx >= 1 && idx <= CS_POINTS && (idx - 1) % 4 == 0);
        /* within the errors the suites measure for this case (~40 mm) */
        assert_true(fabs(X - g_X[idx - 1][0]) < 150 && fabs(Y - g_X[idx - 1][1]) < 300 &&
                    fabs(Z - g_X[idx - 1][2]) < 100);
        assert_true(mx > 0 && my > 0 && mz > 0 && s0 > 0);
        n++;
    }
    assert_int_equal(n, 20);
    free(out);
    /* stdout, and an a-priori sigma: every s0 is that sigma (in photo 1's unit) */
    assert_int_equal(run_tool(NULL, "fxd-calib", "intersect", P("a.coeffs"), P("b.coeffs"), P("m.csv"),
                              "--sigma", "1px", NULL), 0);
    assert_true(file_has(P("stdout.txt"), ",0.006\n"));
    /* a point outside a sphere: its line */
    {
        FILE *fp = fopen(P("mbad.csv"), "w");
        fprintf(fp, "# units: image=px origin=corner\nid,x1,z1,x2,z2\nq1,3000,2000,3000,2000\nq2,-5000,2000,3000,2000\n");
        fclose(fp);
    }
    assert_int_equal(run_tool(NULL, "fxd-calib", "intersect", P("a.coeffs"), P("b.coeffs"), P("mbad.csv"),
                              NULL), 3);
    assert_true(err_has("mbad.csv: line 4: point q2"));
    /* coefficient files of different object units */
    {
        char *t = slurp(P("b.coeffs"), NULL);
        char *u = strstr(t, "object_unit: mm");
        FILE *fp;
        assert_non_null(u);
        memcpy(u, "object_unit: m ", 15);
        fp = fopen(P("bm.coeffs"), "w");
        fputs(t, fp);
        fclose(fp);
        free(t);
    }
    assert_int_equal(run_tool(NULL, "fxd-calib", "intersect", P("a.coeffs"), P("bm.coeffs"), P("m.csv"),
                              NULL), 4);
    assert_true(err_has("object unit"));
    assert_int_equal(run_tool(NULL, "fxd-calib", "intersect", P("a.coeffs"), P("p1.csv"), P("m.csv"), NULL), 3);
    assert_true(err_has("p1.csv: line 3: expected 'key: value'"));
}

/* Largest difference (px, per coordinate) of two dense 320 x 240 U24
 * maps, every pixel valid in both. */
static double map_worst(const uint8_t *ma, size_t la, const uint8_t *mb, size_t lb)
{
    fxd_map A, B;
    double worst = 0;
    size_t i;
    assert_int_equal(fxd_map_open(&A, ma, la), FXD_OK);
    assert_int_equal(fxd_map_open(&B, mb, lb), FXD_OK);
    for (i = 0; i < 320u * 240u * 6; i += 3) {
        const uint8_t *pa = A.full.entries + i, *pb = B.full.entries + i;
        double va = pa[0] | pa[1] << 8 | pa[2] << 16, vb = pb[0] | pb[1] << 8 | pb[2] << 16;
        assert_true(va != 0xFFFFFF && vb != 0xFFFFFF); /* every pixel valid in both */
        worst = fmax(worst, fabs(va - vb) / 256);
    }
    return worst;
}

/* Photos through an orthographic lens with li-li distortion: --method
 * fddlt-photo writes that lens back; its map matches the true lens's. */
static void test_lens_out(void **state)
{
    cs_rng rng = { 5 };
    fxd_lens Lt, Lr;
    fxd_distortion d;
    double k5[5] = { 0.2, -0.02, 0, 4e-3, -2e-3 }, worst = 0;
    FILE *fp;
    char *t;
    size_t len, i;
    fxd_lens_provenance prov;
    fxd_text_error te;
    fxd_view view;
    fxd_mapgen_opts mo = fxd_mapgen_opts_default();
    uint8_t *ma = NULL, *mb = NULL;
    size_t la, lb;
    (void)state;
    TR_NEED_BIN();
    cs_field(&rng, g_X);
    cs_stations(g_cam, 7.5, 1000);
    assert_int_equal(fxd_lens_init_intrinsics(&Lt, FXD_PROJ_ORTHOGRAPHIC, 6000, 4000, 7.5 / PITCH, 7.5 / PITCH,
                                              2999.5, 1999.5, 0, 150 * DEG), FXD_OK);
    assert_int_equal(fxd_distortion_init(&d, FXD_DIST_LI_LI, k5, 5), FXD_OK);
    assert_int_equal(fxd_lens_set_distortion(&Lt, &d, NULL), FXD_OK);
    fp = fopen(P("lens.csv"), "w");
    fprintf(fp, "# units: object=m image=px\nid,X,Y,Z,x,z\n");
    for (i = 0; i < CS_POINTS; i++) {
        double r[3], sx, sy;
        cs_ray(&g_cam[0], g_X[i], r);
        assert_true(fxd_lens_project(&Lt, r, &sx, &sy));
        fprintf(fp, "L%zu,%.17g,%.17g,%.17g,%.17g,%.17g\n", i, g_X[i][0] / 1000, g_X[i][1] / 1000,
                g_X[i][2] / 1000, sx - 2999.5, sy - 1999.5);
    }
    fclose(fp);
    assert_int_equal(run_tool(NULL, "fxd-calib", P("lens.csv"), "--focal", "1250px", "--method", "fddlt-photo",
                              "--size", "6000x4000", "--lens-out", P("cam.lens"), "-q", NULL), 0);
    assert_true(err_has("wrote"));
    t = slurp(P("cam.lens"), &len);
    assert_non_null(t);
    assert_int_equal(fxd_lensfile_parse(t, len, &Lr, &prov, &te), FXD_OK);
    free(t);
    assert_int_equal(prov.source, FXD_LENS_CALIBRATED);
    assert_non_null(strstr(prov.text, "fxd-calib FDDLT-photo n=80 rms="));
    assert_int_equal(Lr.proj, FXD_PROJ_ORTHOGRAPHIC);
    assert_int_equal(Lr.dist.model, FXD_DIST_LI_LI);
    assert_int_equal(Lr.width, 6000);
    for (i = 0; i < 5; i++)
        assert_true(fabs(Lr.dist.c[i] - k5[i]) < 1e-6);
    /* inside the calibrated field (the lens's fov): 46 deg to the corners */
    assert_int_equal(fxd_view_init_perspective_hfov(&view, 320, 240, 80 * DEG), FXD_OK);
    assert_int_equal(fxd_mapgen_lens(&Lt, &view, &mo, &ma, &la), FXD_OK);
    assert_int_equal(fxd_mapgen_lens(&Lr, &view, &mo, &mb, &lb), FXD_OK);
    worst = map_worst(ma, la, mb, lb);
    print_message("fxd-calib --lens-out (FDDLT-photo) vs the true lens: worst %.4f px\n", worst);
    assert_true(worst <= 0.1);
    free(ma);
    free(mb);
    /* the paper's FDDLT on these photos: its lens (li-li-tangent) is its
     * calibration, whose model is not the photos' */
    assert_int_equal(run_tool(NULL, "fxd-calib", P("lens.csv"), "--focal", "1250px", "--size", "6000x4000",
                              "--lens-out", P("cam2.lens"), "-q", NULL), 0);
    assert_true(err_has("li-li-tangent"));
    t = slurp(P("cam2.lens"), &len);
    assert_non_null(t);
    assert_int_equal(fxd_lensfile_parse(t, len, &Lr, &prov, &te), FXD_OK);
    free(t);
    assert_int_equal(Lr.dist.model, FXD_DIST_LI_LI_TANGENT);
}

/* Photos of the paper's model (the correction on the tangent plane, the
 * principal point 0.3 mm off the centre): the default FDDLT writes a
 * li-li-tangent lens whose map is the model's. */
typedef struct model_view {
    const cs_cam *cam;
    const fxd_view *view;
} model_view;

static int model_coord(void *ctx, double u, double v, double *sx, double *sy)
{
    const model_view *mv = (const model_view *)ctx;
    double ray[3], xp, zp;
    if (!fxd_view_ray(mv->view, u, v, ray) || !(ray[2] > 0) || !cs_photo_of_ray(mv->cam, ray, &xp, &zp))
        return 0;
    *sx = 2999.5 + xp / PITCH;
    *sy = 1999.5 + zp / PITCH;
    return *sx >= -0.5 && *sx <= 5999.5 && *sy >= -0.5 && *sy <= 3999.5;
}

static void test_lens_out_tangent(void **state)
{
    cs_rng rng = { 5 };
    fxd_lens Lr;
    FILE *fp;
    char *t;
    size_t len, i;
    fxd_lens_provenance prov;
    fxd_text_error te;
    fxd_view view;
    fxd_mapgen_opts mo = fxd_mapgen_opts_default();
    uint8_t *ma = NULL, *mb = NULL;
    size_t la, lb;
    model_view mv;
    double worst = 0;
    (void)state;
    TR_NEED_BIN();
    cs_field(&rng, g_X);
    cs_stations(g_cam, 7.5, 1000);
    cs_distort(&g_cam[0], 1);
    g_cam[0].x0 = 0.3;
    g_cam[0].z0 = -0.15;
    fp = fopen(P("tan.csv"), "w");
    assert_non_null(fp);
    fprintf(fp, "# units: object=m image=mm pitch=0.006\nid,X,Y,Z,x,z\n");
    for (i = 0; i < CS_POINTS; i++) {
        double x, z;
        assert_true(cs_photo(&g_cam[0], g_X[i], &x, &z));
        fprintf(fp, "T%zu,%.17g,%.17g,%.17g,%.17g,%.17g\n", i, g_X[i][0] / 1000, g_X[i][1] / 1000,
                g_X[i][2] / 1000, x, z);
    }
    fclose(fp);
    assert_int_equal(run_tool(NULL, "fxd-calib", P("tan.csv"), "--focal", "7.5mm", "--size", "6000x4000",
                              "--lens-out", P("tan.lens"), "-q", NULL), 0);
    assert_true(err_has("li-li-tangent"));
    t = slurp(P("tan.lens"), &len);
    assert_non_null(t);
    assert_int_equal(fxd_lensfile_parse(t, len, &Lr, &prov, &te), FXD_OK);
    free(t);
    assert_non_null(strstr(prov.text, "fxd-calib FDDLT n=80 rms="));
    assert_int_equal(Lr.proj, FXD_PROJ_ORTHOGRAPHIC);
    assert_int_equal(Lr.dist.model, FXD_DIST_LI_LI_TANGENT);
    ASSERT_NEAR_TOOL(Lr.dist.c[5], 0.3 / 7.5, 1e-9);
    ASSERT_NEAR_TOOL(Lr.dist.c[6], -0.15 / 7.5, 1e-9);
    /* inside the calibrated field (102 deg): 46 deg to the corners */
    assert_int_equal(fxd_view_init_perspective_hfov(&view, 320, 240, 80 * DEG), FXD_OK);
    mv.cam = &g_cam[0];
    mv.view = &view;
    assert_int_equal(fxd_mapgen_build(320, 240, 6000, 4000, model_coord, &mv, &mo, &ma, &la), FXD_OK);
    assert_int_equal(fxd_mapgen_lens(&Lr, &view, &mo, &mb, &lb), FXD_OK);
    worst = map_worst(ma, la, mb, lb);
    print_message("fxd-calib --lens-out (FDDLT, li-li-tangent) vs the model: worst %.4f px\n", worst);
    assert_true(worst <= 0.1);
    free(ma);
    free(mb);
}

/* A facade on a small frame (1200 x 800, 0.03 mm pixels, 7.5 mm). */
static void write_facade(const char *name, fxd_lens *lens)
{
    static const double ends[9][4] = {
        { -11, -1, -3, -1 }, { 1, -1, 11, -1 }, { -10, 4, 10, 4 }, { -9, 9, 9, 9 }, { -6, 12, 6, 12 },
        { -10, -1, -10, 12 }, { -4, 0, -4, 10 }, { 5, 1, 5, 11 }, { 10, -1, 10, 12 }
    };
    fxd_plane_pose pose = { 18, 4 * DEG, -3 * DEG };
    FILE *fp = fopen(P(name), "w");
    int i, k;
    assert_int_equal(fxd_lens_init(lens, FXD_PROJ_ORTHOGRAPHIC, 1200, 800, 599.5, 399.5, 7.5 / 0.03, M_PI),
                     FXD_OK);
    fprintf(fp, "# units: object=m image=mm pitch=0.03\nid,kind,length,x1,z1,x2,z2\n");
    for (i = 0; i < 9; i++) {
        double xz[4];
        for (k = 0; k < 2; k++) {
            double ray[3], sx, sy;
            assert_int_equal(fxd_plane_ray(&pose, ends[i][2 * k], ends[i][2 * k + 1], ray), FXD_OK);
            assert_true(fxd_lens_project(lens, ray, &sx, &sy));
            xz[2 * k] = (sx - 599.5) * 0.03;
            xz[2 * k + 1] = (sy - 399.5) * 0.03;
        }
        fprintf(fp, "s%d,%s,%.12g,%.12g,%.12g,%.12g,%.12g\n", i, i < 5 ? "h" : "v",
                hypot(ends[i][2] - ends[i][0], ends[i][3] - ends[i][1]), xz[0], xz[1], xz[2], xz[3]);
    }
    fclose(fp);
}

static void test_plane_tool(void **state)
{
    fxd_lens lens;
    fxd_map map;
    uint8_t *buf = NULL;
    size_t len = 0;
    char *out;
    const char *p;
    double d, phi, omega;
    (void)state;
    TR_NEED_BIN();
    write_facade("facade.csv", &lens);
    assert_int_equal(run_tool(NULL, "fxd-calib", "plane", P("facade.csv"), "--focal", "7.5mm", "--size",
                              "1200x800", "--scale", "1:200", "--pixel", "0.5", "-o", P("facade.fxdmap"), NULL), 0);
    out = slurp(P("stdout.txt"), NULL);
    p = strstr(out, "distance ");
    assert_non_null(p);
    assert_int_equal(sscanf(p, "distance %lf m (+- %*f), phi %lf deg (+- %*f), omega %lf", &d, &phi, &omega), 3);
    assert_true(fabs(d - 18) < 1e-4 && fabs(phi - 4) < 1e-3 && fabs(omega + 3) < 1e-3);
    assert_non_null(strstr(out, "s0         h"));
    free(out);
    assert_true(err_has("view of the plane at 1:200 (0.1 m per pixel)"));
    assert_int_equal(fxd_file_read(P("facade.fxdmap"), 1u << 26, &buf, &len), FXD_OK);
    assert_int_equal(fxd_map_open(&map, buf, len), FXD_OK);
    /* the segments span U -11..11, V -1..12: plus 5% a side, at 0.1 m */
    assert_true(map.out_width >= 240 && map.out_width <= 250);
    assert_true(map.out_height >= 140 && map.out_height <= 160);
    assert_true(map.src_width == 1200 && map.src_height == 800);
    assert_non_null(map.text);
    free(buf);
    /* fxd-apply applies it */
    {
        fxd_host_image img, o;
        fxd_image v;
        uint32_t x, y;
        assert_int_equal(fxd_host_image_alloc(&img, FXD_PIX_GRAY8, 1200, 800), FXD_OK);
        for (y = 0; y < 800; y++)
            for (x = 0; x < 1200; x++)
                img.data[y * img.stride + x] = (uint8_t)((x / 20 + y / 20) & 1 ? 200 : 40);
        v = fxd_host_image_view(&img);
        assert_int_equal(fxd_image_save(P("photo.pgm"), &v), FXD_OK);
        fxd_host_image_free(&img);
        assert_int_equal(run_tool(NULL, "fxd-apply", "-m", P("facade.fxdmap"), "-i", P("photo.pgm"), "-o",
                                  P("facade.pgm"), "-q", NULL), 0);
        assert_int_equal(fxd_image_load(P("facade.pgm"), &o), FXD_OK);
        assert_int_equal(o.width, map.out_width);
        assert_int_equal(o.height, map.out_height);
        fxd_host_image_free(&o);
    }
    /* the same through a lens file */
    {
        fxd_lens_provenance prov = { FXD_LENS_NOMINAL, "the sphere" };
        char *t = NULL;
        size_t tl = 0;
        FILE *fp;
        assert_int_equal(fxd_lensfile_write(&lens, &prov, &t, &tl), FXD_OK);
        fp = fopen(P("facade.lens"), "w");
        fwrite(t, 1, tl, fp);
        fclose(fp);
        free(t);
    }
    assert_int_equal(run_tool(NULL, "fxd-calib", "plane", P("facade.csv"), "--lens", P("facade.lens"), NULL), 0);
    assert_true(file_has(P("stdout.txt"), "distance 18 m"));
    assert_int_equal(run_tool(NULL, "fxd-calib", "plane", P("facade.csv"), "--lens", P("facade.lens"), "--size",
                              "640x480", NULL), 4);
    /* a view too large, and too few segments */
    assert_int_equal(run_tool(NULL, "fxd-calib", "plane", P("facade.csv"), "--focal", "7.5mm", "--size",
                              "1200x800", "--scale", "1:1", "-o", P("big.fxdmap"), NULL), 1);
    assert_true(err_has("change --scale"));
    {
        FILE *fp = fopen(P("two.csv"), "w");
        fprintf(fp, "# units: object=m image=px\nid,kind,length,x1,z1,x2,z2\na,h,1,0,0,10,0\nb,v,1,0,0,0,10\n");
        fclose(fp);
    }
    assert_int_equal(run_tool(NULL, "fxd-calib", "plane", P("two.csv"), "--focal", "250px", "--size", "1200x800",
                              NULL), 3);
    assert_true(err_has("at least 3 segments"));
    assert_int_equal(count_tmp(), 0);
}

static void test_input_errors(void **state)
{
    FILE *fp;
    int i;
    (void)state;
    TR_NEED_BIN();
    write_two_photos();
    /* a line that does not parse */
    fp = fopen(P("bad.csv"), "w");
    fprintf(fp, "# units: object=mm image=mm\nid,X,Y,Z,x,z\na,1,2,3,0,0\nb,1,2,3,0,0\nc,1,2,x,0,0\n");
    fclose(fp);
    assert_int_equal(run_tool(NULL, "fxd-calib", P("bad.csv"), "--focal", "7.5", NULL), 3);
    assert_true(err_has("bad.csv: line 5: column Z: 'x' is not a number"));
    /* fewer than six */
    fp = fopen(P("few.csv"), "w");
    fprintf(fp, "# units: object=mm image=mm\nid,X,Y,Z,x,z\n");
    for (i = 0; i < 5; i++) {
        double x, z;
        assert_true(cs_photo(&g_cam[0], g_X[i], &x, &z));
        fprintf(fp, "p%d,%.6f,%.6f,%.6f,%.8f,%.8f\n", i, g_X[i][0], g_X[i][1], g_X[i][2], x, z);
    }
    fclose(fp);
    assert_int_equal(run_tool(NULL, "fxd-calib", P("few.csv"), "--focal", "7.5", NULL), 3);
    assert_true(err_has("FDLT needs at least 6 control points, not 5"));
    /* seven: FDLT only; the FDDLT not asked for is skipped with a note */
    fp = fopen(P("seven.csv"), "w");
    fprintf(fp, "# units: object=mm image=mm\nid,X,Y,Z,x,z\n");
    for (i = 0; i < 7; i++) {
        double x, z;
        assert_true(cs_photo(&g_cam[0], g_X[i], &x, &z));
        fprintf(fp, "p%d,%.6f,%.6f,%.6f,%.8f,%.8f\n", i, g_X[i][0], g_X[i][1], g_X[i][2], x, z);
    }
    fclose(fp);
    assert_int_equal(run_tool(NULL, "fxd-calib", P("seven.csv"), "--focal", "7.5", "--method", "fdlt",
                              "--coeffs-out", P("seven.coeffs"), NULL), 0);
    assert_true(err_has("note: "));
    assert_true(err_has("FDDLT skipped: "));
    assert_true(err_has("FDDLT with 7 control points: FDDLT needs at least 8 control points, not 7"));
    assert_true(file_has(P("seven.coeffs"), "method: fdlt"));
    assert_int_equal(run_tool(NULL, "fxd-calib", P("seven.csv"), "--focal", "7.5", NULL), 3);
    /* coplanar */
    fp = fopen(P("flat.csv"), "w");
    fprintf(fp, "# units: object=mm image=mm\nid,X,Y,Z,x,z\n");
    for (i = 0; i < 30; i++) {
        double x, z, Q[3] = { g_X[i][0], 4000, g_X[i][2] };
        assert_true(cs_photo(&g_cam[0], Q, &x, &z));
        fprintf(fp, "p%d,%.6f,%.6f,%.6f,%.8f,%.8f\n", i, Q[0], Q[1], Q[2], x, z);
    }
    fclose(fp);
    assert_int_equal(run_tool(NULL, "fxd-calib", P("flat.csv"), "--focal", "7.5", NULL), 3);
    assert_true(err_has("coplanar"));
    /* a point outside the sphere, on line 9 */
    fp = fopen(P("out.csv"), "w");
    fprintf(fp, "# units: object=mm image=mm\nid,X,Y,Z,x,z\n");
    for (i = 0; i < 20; i++) {
        double x, z;
        assert_true(cs_photo(&g_cam[0], g_X[i], &x, &z));
        if (i == 6)
            x = 7.6;
        fprintf(fp, "p%d,%.6f,%.6f,%.6f,%.8f,%.8f\n", i, g_X[i][0], g_X[i][1], g_X[i][2], x, z);
    }
    fclose(fp);
    assert_int_equal(run_tool(NULL, "fxd-calib", P("out.csv"), "--focal", "7.5", NULL), 3);
    assert_true(err_has("out.csv: line 9: point p6: FDDLT: photo point"));
    assert_true(err_has("note: FDLT skipped: "));
    assert_true(err_has("outside the sphere"));
    /* missing file */
    assert_int_equal(run_tool(NULL, "fxd-calib", P("nope.csv"), "--focal", "7.5", NULL), 3);
    assert_true(err_has("cannot read"));
    /* a segments table where points are wanted */
    assert_int_equal(run_tool(NULL, "fxd-calib", P("m.csv"), "--focal", "7.5", NULL), 3);
    assert_true(err_has("not of control points"));
}

static void test_output_errors(void **state)
{
    char *before, *after;
    (void)state;
    TR_NEED_BIN();
    write_two_photos();
    /* no such directory: exit 5, nothing left behind */
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p1.csv"), "--focal", "7.5", "-q", "--coeffs-out",
                              P("no/such/dir/a.coeffs"), NULL), 5);
    assert_true(err_has("cannot write"));
    assert_int_equal(run_tool(NULL, "fxd-calib", P("p1.csv"), "--focal", "7.5", "-q", "--coeffs-out",
                              g_dir, NULL), 5);
    assert_int_equal(count_tmp(), 0);
    /* an existing output survives a failed run */
    {
        FILE *fp = fopen(P("keep.coeffs"), "w");
        fputs("precious\n", fp);
        fclose(fp);
    }
    before = slurp(P("keep.coeffs"), NULL);
    assert_int_equal(run_tool(NULL, "fxd-calib", P("few.csv"), "--focal", "7.5", "--coeffs-out",
                              P("keep.coeffs"), NULL), 3);
    after = slurp(P("keep.coeffs"), NULL);
    assert_string_equal(before, after);
    free(before);
    free(after);
    assert_int_equal(run_tool(NULL, "fxd-calib", "plane", P("facade.csv"), "--focal", "7.5mm", "--size",
                              "1200x800", "-o", P("no/such/dir/p.fxdmap"), NULL), 5);
    assert_int_equal(count_tmp(), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_help_and_usage),
        cmocka_unit_test(test_two_photos),
        cmocka_unit_test(test_intersect_tool),
        cmocka_unit_test(test_lens_out),
        cmocka_unit_test(test_lens_out_tangent),
        cmocka_unit_test(test_plane_tool),
        cmocka_unit_test(test_input_errors),
        cmocka_unit_test(test_output_errors),
    };
    return cmocka_run_group_tests(tests, group_setup, tr_suite_teardown);
}
