/* C-ABI test program for libwallimpact: every exported function, every bad-input path,
 * 8 threads against the single-threaded answers (every model kind, the rebound too), valid calls under the floating-point
 * traps OpenFOAM enables by default, and the query call wi_evaluate against the older calls it stands for. Built and run by tests/c_abi.rs (part of `cargo test`).
 * Exit code 0 = all checks passed; each failure prints a line. */
#define _GNU_SOURCE
#include "wallimpact.h"

#include <fenv.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;
#define CHECK(cond, ...)                                                    \
    do {                                                                    \
        if (!(cond)) {                                                      \
            failures++;                                                     \
            fprintf(stderr, "FAIL %s:%d: %s -- ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                   \
            fprintf(stderr, "\n");                                          \
        }                                                                   \
    } while (0)

static const double PI_2 = 1.57079632679489661923;

static int has_message(void) {
    const char *m = wi_last_error();
    return m != NULL && m[0] != '\0';
}

/* A deterministic spread of valid impacts, including the domain's corners. */
#define N_IMPACTS 20000
static double g_speed[N_IMPACTS], g_angle[N_IMPACTS], g_spin[N_IMPACTS], g_ref[N_IMPACTS];

static void make_impacts(void) {
    unsigned long long s = 12345;
    for (int i = 0; i < N_IMPACTS; i++) {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        double u = (double)(s >> 11) / 9007199254740992.0;
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        double w = (double)(s >> 11) / 9007199254740992.0;
        g_speed[i] = 50.0 * u;
        g_angle[i] = PI_2 * w;
        g_spin[i] = (u - 0.5) * 2e5;
    }
    double corners_v[] = {0.0, 5e-324, 1e-300, 1e-9, 1.0, 20.0, 1e4, 1e6};
    double corners_a[] = {0.0, 5e-324, 1e-12, PI_2 / 2, PI_2};
    int k = 0;
    for (int i = 0; i < 8; i++)
        for (int j = 0; j < 5; j++, k++) {
            g_speed[k] = corners_v[i];
            g_angle[k] = corners_a[j];
        }
}

static void test_basic(void) {
    CHECK(wi_version() != NULL && strlen(wi_version()) > 0, "version");
    WiModel *m = wi_model_closed_form();
    CHECK(m != NULL, "closed form model");
    const char *d = wi_model_describe(m);
    CHECK(d != NULL && strstr(d, "closed form") != NULL && strstr(d, "table1") != NULL, "describe: %s", d ? d : "(null)");

    double eta = -1;
    CHECK(wi_detachment_fraction(m, 1.0, PI_2, 0.0, &eta) == WI_OK, "1 m/s head-on");
    CHECK(fabs(eta - 0.573) < 0.005, "1 m/s head-on eta = %g (docs/design.md §4: ~0.57)", eta);
    CHECK(wi_detachment_fraction(m, 20.0, PI_2, 1e5, &eta) == WI_OK, "20 m/s");
    CHECK(fabs(eta - 0.98) < 0.005, "20 m/s head-on eta = %g (docs/design.md §4: ~0.98)", eta);
    CHECK(wi_detachment_fraction(m, 20.0, 0.0, 0.0, &eta) == WI_OK && eta == 0.0, "grazing gives 0: %g", eta);

    WiDetachment det;
    CHECK(wi_detachment(m, 10.0, PI_2 / 2, 0.0, &det) == WI_OK, "breakdown");
    CHECK(fabs(det.north + det.south - det.fraction) < 1e-15 && det.deposited == 0.0 && det.south >= det.north,
          "breakdown sums: %g %g %g", det.fraction, det.north, det.south);

    WiModel *t = wi_model_closed_form_preset("tong2015");
    CHECK(t != NULL, "tong2015 preset");
    CHECK(wi_detachment_fraction(t, 2.0, PI_2, 0.0, &eta) == WI_OK && eta > 0.5, "tong2015 at 2 m/s: %g", eta);
    wi_model_free(t);
    CHECK(wi_model_closed_form_preset("nope") == NULL && has_message(), "unknown preset");
    CHECK(wi_model_closed_form_preset(NULL) == NULL && has_message(), "NULL preset");
    wi_model_free(NULL);
    wi_model_free(m);
}

static void test_bad_inputs(void) {
    WiModel *m = wi_model_closed_form();
    double eta = 42.0;
    struct {
        double v, a, w;
        int status;
    } bad[] = {
        {NAN, 1.0, 0.0, WI_ERR_NOT_FINITE},       {INFINITY, 1.0, 0.0, WI_ERR_NOT_FINITE},
        {-INFINITY, 1.0, 0.0, WI_ERR_NOT_FINITE}, {1.0, NAN, 0.0, WI_ERR_NOT_FINITE},
        {1.0, INFINITY, 0.0, WI_ERR_NOT_FINITE},  {1.0, 1.0, NAN, WI_ERR_NOT_FINITE},
        {1.0, 1.0, -INFINITY, WI_ERR_NOT_FINITE}, {-1.0, 1.0, 0.0, WI_ERR_OUT_OF_RANGE},
        {-5e-324, 1.0, 0.0, WI_ERR_OUT_OF_RANGE}, {1.0, -1e-12, 0.0, WI_ERR_OUT_OF_RANGE},
        {1.0, PI_2 + 1e-12, 0.0, WI_ERR_OUT_OF_RANGE}, {1.0, 4.0, 0.0, WI_ERR_OUT_OF_RANGE},
        {1e300, 1.0, 0.0, WI_ERR_OUT_OF_RANGE},   {1.000001e6, 1.0, 0.0, WI_ERR_OUT_OF_RANGE},
        {1.0, 1.0, 1e13, WI_ERR_OUT_OF_RANGE},    {1.0, 1.0, -1e300, WI_ERR_OUT_OF_RANGE},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int s = wi_detachment_fraction(m, bad[i].v, bad[i].a, bad[i].w, &eta);
        CHECK(s == bad[i].status, "case %zu: status %d, expected %d", i, s, bad[i].status);
        CHECK(has_message(), "case %zu has a message", i);
        CHECK(eta == 42.0, "case %zu left the output untouched", i);
        WiDetachment det = {7, 7, 7, 7};
        CHECK(wi_detachment(m, bad[i].v, bad[i].a, bad[i].w, &det) == bad[i].status && det.fraction == 7, "breakdown case %zu", i);
    }
    CHECK(wi_detachment_fraction(NULL, 1, 1, 0, &eta) == WI_ERR_NULL_POINTER && has_message(), "NULL model");
    CHECK(strstr(wi_last_error(), "model") != NULL, "message names the model: %s", wi_last_error());
    CHECK(wi_detachment_fraction(m, 1, 1, 0, NULL) == WI_ERR_NULL_POINTER, "NULL out");
    CHECK(wi_detachment(m, 1, 1, 0, NULL) == WI_ERR_NULL_POINTER, "NULL breakdown out");
    CHECK(wi_model_describe(NULL) == NULL, "describe NULL");

    /* an error message survives a later successful call */
    wi_detachment_fraction(m, NAN, 1, 0, &eta);
    CHECK(wi_detachment_fraction(m, 1, 1, 0, &eta) == WI_OK && strstr(wi_last_error(), "NaN") != NULL,
          "message kept: %s", wi_last_error());

    CHECK(wi_model_from_table(NULL) == NULL && has_message(), "NULL path");
    CHECK(wi_model_from_table("/nonexistent/table.json") == NULL && strstr(wi_last_error(), "/nonexistent/table.json") != NULL,
          "missing table names the file: %s", wi_last_error());
    wi_model_free(m);
}

/* Tables: the committed fixtures of tests/data/tables (a synthetic valid table, hostile ones). */
static const char *g_tables = NULL;

static void test_tables(void) {
    char path[4096];
    const char *bad[] = {"truncated.json", "bit-flipped.json", "huge-axis.json", "non-monotone-axis.json", "nan-overflow.json",
                         "nan-string.json", "wrong-version.json", "not-a-table.json", "values-above-one.json", "empty.json"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        snprintf(path, sizeof path, "%s/%s", g_tables, bad[i]);
        WiModel *t = wi_model_from_table(path);
        CHECK(t == NULL, "%s refused", bad[i]);
        CHECK(strstr(wi_last_error(), bad[i]) != NULL, "message names the file: %s", wi_last_error());
        wi_model_free(t);
    }
    snprintf(path, sizeof path, "%s/synthetic-small.json", g_tables);
    WiModel *t = wi_model_from_table(path);
    CHECK(t != NULL, "synthetic table loads: %s", wi_last_error());
    if (!t) return;
    CHECK(strstr(wi_model_describe(t), "synthetic-small.json") != NULL, "describe names the table: %s", wi_model_describe(t));
    double e = -1, e2 = -1;
    CHECK(wi_detachment_fraction(t, 0.0, 1.0, 0.0, &e) == WI_OK && e == 0.0, "speed 0 row: %g", e);
    CHECK(wi_detachment_fraction(t, 5.0, 0.0, 0.0, &e) == WI_OK && e == 0.0, "angle 0 row: %g", e);
    int s = wi_detachment_fraction(t, 900.0, 1.0, 0.0, &e);
    CHECK(s == WI_CLAMPED && e >= 0.0 && e <= 1.0, "clamped above the speed axis: %d %g", s, e);
    s = wi_detachment_fraction(t, 1.0, 1.0, 1e11, &e2);
    CHECK(s == WI_CLAMPED && e2 >= 0.0 && e2 <= 1.0, "clamped spin: %d %g", s, e2);
    WiDetachment d;
    CHECK(wi_detachment(t, 3.0, 0.8, 0.0, &d) == WI_OK && fabs(d.north + d.south - d.fraction) < 1e-12, "table breakdown");
    double out[N_IMPACTS > 256 ? 256 : N_IMPACTS];
    s = wi_detachment_fraction_batch(t, 256, g_speed, g_angle, g_spin, out);
    CHECK(s == WI_OK || s == WI_CLAMPED, "table batch: %d", s);
    for (int i = 0; i < 256; i++) {
        double one;
        wi_detachment_fraction(t, g_speed[i], g_angle[i], g_spin[i], &one);
        CHECK(one == out[i], "table batch element %d", i);
    }
    /* FP traps around table calls */
    feclearexcept(FE_ALL_EXCEPT);
    feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    for (int i = 0; i < N_IMPACTS; i++) wi_detachment_fraction(t, g_speed[i], g_angle[i], g_spin[i], &e);
    wi_detachment_fraction(t, 1e6, PI_2, -1e12, &e);
    wi_detachment_fraction(t, 5e-324, 5e-324, 5e-324, &e);
    int raised = fetestexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    fedisableexcept(FE_ALL_EXCEPT);
    CHECK(raised == 0, "table: FP flags raised %#x", raised);
    wi_model_free(t);
}

static void test_batch(void) {
    WiModel *m = wi_model_closed_form();
    double *out = malloc(sizeof(double) * N_IMPACTS);
    CHECK(wi_detachment_fraction_batch(m, N_IMPACTS, g_speed, g_angle, g_spin, out) == WI_OK, "batch ok");
    int same = 1;
    for (int i = 0; i < N_IMPACTS; i++) {
        double e;
        wi_detachment_fraction(m, g_speed[i], g_angle[i], g_spin[i], &e);
        g_ref[i] = e;
        if (e != out[i]) same = 0;
        CHECK(e >= 0.0 && e <= 1.0, "impact %d in [0,1]: %g", i, e);
    }
    CHECK(same, "batch == single calls");
    CHECK(wi_detachment_fraction_batch(m, N_IMPACTS, g_speed, g_angle, NULL, out) == WI_OK, "batch with NULL spin");
    CHECK(wi_detachment_fraction_batch(m, 0, NULL, NULL, NULL, NULL) == WI_OK, "empty batch");
    CHECK(wi_detachment_fraction_batch(m, 3, NULL, g_angle, NULL, out) == WI_ERR_NULL_POINTER && has_message(), "NULL speed");
    CHECK(wi_detachment_fraction_batch(m, 3, g_speed, g_angle, NULL, NULL) == WI_ERR_NULL_POINTER, "NULL out");
    CHECK(wi_detachment_fraction_batch(NULL, 3, g_speed, g_angle, NULL, out) == WI_ERR_NULL_POINTER, "NULL model");

    double v[4] = {10, NAN, 10, -1}, a[4] = {1, 1, 1, 1}, o[4] = {9, 9, 9, 9};
    int s = wi_detachment_fraction_batch(m, 4, v, a, NULL, o);
    CHECK(s == WI_ERR_NOT_FINITE, "first bad element decides the status: %d", s);
    CHECK(strstr(wi_last_error(), "element 1") != NULL, "message names the element: %s", wi_last_error());
    CHECK(o[1] == 0.0 && o[3] == 0.0 && o[0] > 0.0 && o[0] == o[2], "good elements still evaluated");
    free(out);
    wi_model_free(m);
}

static void test_frame(void) {
    WiImpact f;
    double v[3] = {0, 0, -10}, w[3] = {0, 0, 0}, n[3] = {0, 0, 1};
    CHECK(wi_impact_frame(v, w, n, &f) == WI_OK && fabs(f.speed_m_s - 10) < 1e-12 && fabs(f.angle_rad - PI_2) < 1e-12, "head-on");
    double v2[3] = {3, 0, -3}, w2[3] = {0, 100, 0};
    CHECK(wi_impact_frame(v2, w2, n, &f) == WI_OK && fabs(f.angle_rad - PI_2 / 2) < 1e-12 && fabs(f.spin_y_rad_s - 100) < 1e-9,
          "45 deg with w_y: %g %g", f.angle_rad, f.spin_y_rad_s);
    double away[3] = {1, 0, 1};
    CHECK(wi_impact_frame(away, w, n, &f) == WI_OK && f.angle_rad == 0.0, "moving away");
    double zero[3] = {0, 0, 0}, nanv[3] = {0, NAN, 0}, big[3] = {2e6, 0, 0};
    CHECK(wi_impact_frame(v, w, zero, &f) == WI_ERR_INVALID_ARGUMENT && has_message(), "zero normal");
    CHECK(wi_impact_frame(nanv, w, n, &f) == WI_ERR_NOT_FINITE, "NaN velocity");
    CHECK(wi_impact_frame(v, nanv, n, &f) == WI_ERR_NOT_FINITE, "NaN spin");
    CHECK(wi_impact_frame(v, w, nanv, &f) == WI_ERR_NOT_FINITE, "NaN normal");
    CHECK(wi_impact_frame(big, w, n, &f) == WI_ERR_OUT_OF_RANGE, "huge velocity");
    CHECK(wi_impact_frame(NULL, w, n, &f) == WI_ERR_NULL_POINTER, "NULL velocity");
    CHECK(wi_impact_frame(v, NULL, n, &f) == WI_ERR_NULL_POINTER, "NULL spin");
    CHECK(wi_impact_frame(v, w, NULL, &f) == WI_ERR_NULL_POINTER, "NULL normal");
    CHECK(wi_impact_frame(v, w, n, NULL) == WI_ERR_NULL_POINTER, "NULL out");
}

/* --- rebound and remaining load: the shipped DEM table, the synthetic fixture, the closed form --- */
static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void test_rebound(void) {
    char path[4096];
    snprintf(path, sizeof path, "%s/../../../tables/table1-elastic.json", g_tables);
    WiModel *t = wi_model_from_table(path);
    CHECK(t != NULL, "shipped table loads: %s", wi_last_error());
    if (!t) return;
    CHECK(strstr(wi_model_describe(t), "rebound") != NULL, "describe mentions the rebound: %s", wi_model_describe(t));
    /* A tracker's impact on a tilted wall: 10 m/s at 45 deg, some spin. */
    double n[3] = {0.0, 0.6, 0.8}, v[3], w[3] = {2e4, -3e4, 1e4};
    double x[3] = {1.0, 0.0, 0.0}; /* wall-parallel, perpendicular to n */
    for (int i = 0; i < 3; i++) v[i] = 10.0 * (x[i] - n[i]) / sqrt(2.0);
    WiImpact f;
    CHECK(wi_impact_frame(v, w, n, &f) == WI_OK && fabs(f.angle_rad - PI_2 / 2) < 1e-12, "frame: %g", f.angle_rad);
    CHECK(fabs(dot3(f.z_axis, n) - 1.0) < 1e-12 && fabs(dot3(f.x_axis, x) - 1.0) < 1e-12, "frame axes");
    WiRebound r;
    int s = wi_rebound(t, f.speed_m_s, f.angle_rad, f.spin_y_rad_s, 1.0, &r);
    CHECK(s == WI_OK, "rebound status %d: %s", s, wi_last_error());
    double eta;
    wi_detachment_fraction(t, f.speed_m_s, f.angle_rad, f.spin_y_rad_s, &eta);
    CHECK(r.fraction == eta && fabs(r.remaining_after - (1.0 - eta)) < 1e-15, "rebound fraction = plain call: %g %g", r.fraction, eta);
    CHECK(r.velocity_m_s[2] > 0.0 && r.velocity_m_s[0] > 0.0, "carrier leaves the wall going on: %g %g", r.velocity_m_s[0], r.velocity_m_s[2]);
    double vw[3], ww[3];
    CHECK(wi_rebound_to_world(&f, &r, vw, ww) == WI_OK, "to world");
    CHECK(dot3(vw, n) > 0.0 && dot3(vw, n) < 10.0, "world velocity leaves the wall: %g", dot3(vw, n));
    CHECK(fabs(sqrt(dot3(vw, vw)) - sqrt(dot3(r.velocity_m_s, r.velocity_m_s))) < 1e-12, "rotation keeps |v|");
    /* World vectors, component by component: v' = R v'_frame, and w' = R w'_frame plus the
     * part of the incoming world spin about the frame's x-z plane (w - w_y y), which the table
     * was not given and which passes through unchanged. */
    CHECK(fabs(f.spin_par_rad_s) > 1e3 && fabs(f.spin_per_rad_s) > 1e3, "this impact has spin off y: %g %g", f.spin_par_rad_s,
          f.spin_per_rad_s);
    CHECK(fabs(dot3(w, f.y_axis) - f.spin_y_rad_s) < 1e-9, "spin_y is w . y: %g %g", dot3(w, f.y_axis), f.spin_y_rad_s);
    double spin_scale = sqrt(dot3(w, w)) + sqrt(dot3(r.spin_rad_s, r.spin_rad_s));
    for (int i = 0; i < 3; i++) {
        double v_want = r.velocity_m_s[0] * f.x_axis[i] + r.velocity_m_s[1] * f.y_axis[i] + r.velocity_m_s[2] * f.z_axis[i];
        double w_want = r.spin_rad_s[0] * f.x_axis[i] + r.spin_rad_s[1] * f.y_axis[i] + r.spin_rad_s[2] * f.z_axis[i]
                        + (w[i] - f.spin_y_rad_s * f.y_axis[i]);
        CHECK(fabs(vw[i] - v_want) < 1e-12 * 10.0, "world velocity[%d] %.17g, want %.17g", i, vw[i], v_want);
        CHECK(fabs(ww[i] - w_want) < 1e-12 * spin_scale, "world spin[%d] %.17g, want %.17g", i, ww[i], w_want);
    }
    CHECK(fabs(dot3(ww, f.y_axis) - r.spin_rad_s[1]) < 1e-12 * spin_scale, "world spin about y is the table's: %g %g",
          dot3(ww, f.y_axis), r.spin_rad_s[1]);
    /* A spin-free impact passes nothing through: the world spin is the table's, rotated. */
    double w0[3] = {0, 0, 0}, ww0[3];
    WiImpact f0;
    CHECK(wi_impact_frame(v, w0, n, &f0) == WI_OK && wi_rebound(t, f0.speed_m_s, f0.angle_rad, 0.0, 1.0, &r) == WI_OK
              && wi_rebound_to_world(&f0, &r, vw, ww0) == WI_OK, "spin-free rebound");
    for (int i = 0; i < 3; i++) {
        double w_want = r.spin_rad_s[0] * f0.x_axis[i] + r.spin_rad_s[1] * f0.y_axis[i] + r.spin_rad_s[2] * f0.z_axis[i];
        CHECK(fabs(ww0[i] - w_want) < 1e-12 * (1.0 + sqrt(dot3(r.spin_rad_s, r.spin_rad_s))), "spin-free world spin[%d] %g, want %g",
              i, ww0[i], w_want);
    }
    CHECK(sqrt(dot3(r.spin_rad_s, r.spin_rad_s)) > 1.0, "the wall spins the carrier up: %g", sqrt(dot3(r.spin_rad_s, r.spin_rad_s)));
    /* Remaining load: a full-load table clamps remaining < 1 (and says so); 0 gives 0. */
    double e = -1;
    CHECK(wi_detachment_fraction_remaining(t, 10.0, 0.8, 0.0, 0.5, &e) == WI_CLAMPED && e >= 0 && e <= 1, "clamped remaining");
    CHECK(wi_detachment_fraction_remaining(t, 10.0, 0.8, 0.0, 0.0, &e) == WI_OK && e == 0.0, "nothing left: %g", e);
    CHECK(wi_rebound(t, 10.0, 0.8, 0.0, 0.0, &r) == WI_OK && r.fraction == 0.0 && r.remaining_after == 0.0, "bare carrier");
    /* Bad remaining: status, message, output untouched. */
    double bad[4] = {NAN, INFINITY, -0.1, 1.5};
    int want[4] = {WI_ERR_NOT_FINITE, WI_ERR_NOT_FINITE, WI_ERR_OUT_OF_RANGE, WI_ERR_OUT_OF_RANGE};
    for (int i = 0; i < 4; i++) {
        e = 42;
        CHECK(wi_detachment_fraction_remaining(t, 10, 1, 0, bad[i], &e) == want[i] && e == 42 && has_message(), "bad remaining %d", i);
        r.fraction = 7;
        CHECK(wi_rebound(t, 10, 1, 0, bad[i], &r) == want[i] && r.fraction == 7, "rebound bad remaining %d", i);
    }
    CHECK(wi_rebound(t, NAN, 1, 0, 1, &r) == WI_ERR_NOT_FINITE, "rebound NaN speed");
    CHECK(wi_rebound(NULL, 1, 1, 0, 1, &r) == WI_ERR_NULL_POINTER && wi_rebound(t, 1, 1, 0, 1, NULL) == WI_ERR_NULL_POINTER, "NULLs");
    CHECK(wi_rebound_to_world(NULL, &r, vw, ww) == WI_ERR_NULL_POINTER && wi_rebound_to_world(&f, &r, NULL, ww) == WI_ERR_NULL_POINTER,
          "to world NULLs");
    WiImpact junk = f;
    junk.x_axis[0] = 3.0;
    CHECK(wi_rebound_to_world(&junk, &r, vw, ww) == WI_ERR_INVALID_ARGUMENT && has_message(), "junk frame refused");
    /* Under OpenFOAM's traps, extremes included. */
    feclearexcept(FE_ALL_EXCEPT);
    feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    for (int i = 0; i < N_IMPACTS; i += 7) {
        wi_rebound(t, g_speed[i], g_angle[i], g_spin[i], (i % 11) / 10.0, &r);
        wi_rebound_to_world(&f, &r, vw, ww);
    }
    wi_rebound(t, 1e6, PI_2, 1e12, 5e-324, &r);
    wi_rebound(t, 5e-324, 5e-324, -1e12, 1.0, &r);
    wi_rebound(t, NAN, NAN, NAN, NAN, &r);
    int raised = fetestexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    fedisableexcept(FE_ALL_EXCEPT);
    CHECK(raised == 0, "rebound: FP flags raised %#x", raised);
    wi_model_free(t);

    /* Models without rebound data say so and write nothing. */
    WiModel *m = wi_model_closed_form();
    r.fraction = 7;
    CHECK(wi_rebound(m, 10, 1, 0, 1, &r) == WI_ERR_UNSUPPORTED && r.fraction == 7 && strstr(wi_last_error(), "closed-form"),
          "closed form has no rebound: %s", wi_last_error());
    double full, half;
    CHECK(wi_detachment_fraction(m, 10, 1, 0, &full) == WI_OK && wi_detachment_fraction_remaining(m, 10, 1, 0, 0.5, &half) == WI_OK
              && full == half, "closed form: independent APIs, remaining does not matter");
    wi_model_free(m);
    snprintf(path, sizeof path, "%s/legacy-v1-synthetic-small.json", g_tables);
    WiModel *old = wi_model_from_table(path);
    CHECK(old != NULL && wi_rebound(old, 10, 1, 0, 1, &r) == WI_ERR_UNSUPPORTED, "format-1 table has no rebound");
    wi_model_free(old);
}

/* --- the Weibull model from a fit file --- */
static void test_weibull(void) {
    char path[4096];
    snprintf(path, sizeof path, "%s/../../../tables/table1-elastic.weibull.json", g_tables);
    WiModel *w = wi_model_weibull(path);
    CHECK(w != NULL, "Weibull fit loads: %s", wi_last_error());
    if (!w) return;
    CHECK(strstr(wi_model_describe(w), "Weibull") != NULL, "describe: %s", wi_model_describe(w));
    double lo, hi, e;
    CHECK(wi_detachment_fraction(w, 2.0, PI_2, 0.0, &lo) == WI_OK && wi_detachment_fraction(w, 20.0, PI_2, 0.0, &hi) == WI_OK
              && 0.0 < lo && lo < hi && hi <= 1.0, "monotone in speed: %g %g", lo, hi);
    CHECK(wi_detachment_fraction(w, 20.0, 0.0, 0.0, &e) == WI_OK && e == 0.0, "grazing gives 0");
    CHECK(wi_detachment_fraction_remaining(w, 20.0, PI_2, 0.0, 0.3, &e) == WI_OK && e == hi, "remaining load does not matter");
    WiRebound r;
    CHECK(wi_rebound(w, 10, 1, 0, 1, &r) == WI_ERR_UNSUPPORTED && strstr(wi_last_error(), "Weibull"), "no rebound");
    double out[256];
    CHECK(wi_detachment_fraction_batch(w, 256, g_speed, g_angle, g_spin, out) == WI_OK, "batch");
    for (int i = 0; i < 256; i++) {
        wi_detachment_fraction(w, g_speed[i], g_angle[i], g_spin[i], &e);
        CHECK(e == out[i] && e >= 0.0 && e <= 1.0, "batch element %d", i);
    }
    feclearexcept(FE_ALL_EXCEPT);
    feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    for (int i = 0; i < N_IMPACTS; i++) wi_detachment_fraction(w, g_speed[i], g_angle[i], g_spin[i], &e);
    wi_detachment_fraction(w, 1e6, PI_2, 0.0, &e);
    wi_detachment_fraction(w, 1e-300, 1e-300, 0.0, &e);
    wi_detachment_fraction(w, NAN, 1.0, 0.0, &e);
    int raised = fetestexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    fedisableexcept(FE_ALL_EXCEPT);
    CHECK(raised == 0, "Weibull: FP flags raised %#x", raised);
    wi_model_free(w);
    CHECK(wi_model_weibull(NULL) == NULL && has_message(), "NULL path");
    snprintf(path, sizeof path, "%s/synthetic-small.json", g_tables);
    CHECK(wi_model_weibull(path) == NULL && strstr(wi_last_error(), "synthetic-small.json"), "a table is not a fit file: %s",
          wi_last_error());
}

/* --- threads: every model kind from 8 threads, bitwise identical to the single-threaded run --- */
static double g_remaining(int i) { return (i % 11) / 10.0; }

struct job {
    const WiModel *m;
    const double *ref;          /* wi_detachment_fraction, single-threaded */
    const int *ref_status;
    const WiRebound *ref_rebound; /* wi_rebound at g_remaining(i), or NULL: no rebound data */
    const int *ref_rebound_status;
    int id, calls, mismatches, own_error_ok;
};

static void *worker(void *arg) {
    struct job *j = arg;
    for (int rep = 0; rep < 5; rep++)
        for (int i = 0; i < N_IMPACTS; i++) {
            double e;
            int s = wi_detachment_fraction(j->m, g_speed[i], g_angle[i], g_spin[i], &e);
            j->calls++;
            if (s != j->ref_status[i] || e != j->ref[i]) j->mismatches++;
            if (j->ref_rebound) {
                WiRebound r;
                s = wi_rebound(j->m, g_speed[i], g_angle[i], g_spin[i], g_remaining(i), &r);
                j->calls++;
                if (s != j->ref_rebound_status[i] || memcmp(&r, &j->ref_rebound[i], sizeof r) != 0) j->mismatches++;
            }
        }
    /* the last-error message is per thread */
    double e;
    wi_detachment_fraction(j->m, -1.0 - j->id, 1.0, 0.0, &e);
    char want[64];
    snprintf(want, sizeof want, "speed %d m/s", -1 - j->id);
    for (int i = 0; i < 1000; i++) wi_detachment_fraction(j->m, 1.0, 1.0, 0.0, &e);
    j->own_error_ok = strstr(wi_last_error(), want) != NULL;
    return NULL;
}

/* One model from 8 threads at once; `rebound` also runs wi_rebound (a DEM table). */
static void threads_on(const char *name, const WiModel *m, int rebound) {
    CHECK(m != NULL, "%s loads: %s", name, wi_last_error());
    if (!m) return;
    static double ref[N_IMPACTS];
    static int ref_status[N_IMPACTS], ref_rebound_status[N_IMPACTS];
    static WiRebound ref_rebound[N_IMPACTS];
    int clamped = 0;
    for (int i = 0; i < N_IMPACTS; i++) {
        ref_status[i] = wi_detachment_fraction(m, g_speed[i], g_angle[i], g_spin[i], &ref[i]);
        CHECK(ref_status[i] == WI_OK || ref_status[i] == WI_CLAMPED, "%s impact %d: status %d", name, i, ref_status[i]);
        clamped += ref_status[i] == WI_CLAMPED;
        if (rebound) {
            memset(&ref_rebound[i], 0, sizeof ref_rebound[i]);
            ref_rebound_status[i] = wi_rebound(m, g_speed[i], g_angle[i], g_spin[i], g_remaining(i), &ref_rebound[i]);
            CHECK(ref_rebound_status[i] == WI_OK || ref_rebound_status[i] == WI_CLAMPED, "%s rebound %d: status %d", name, i,
                  ref_rebound_status[i]);
        }
    }
    pthread_t th[8];
    struct job jobs[8];
    for (int i = 0; i < 8; i++) {
        jobs[i] = (struct job){m, ref, ref_status, rebound ? ref_rebound : NULL, ref_rebound_status, i, 0, 0, 0};
        pthread_create(&th[i], NULL, worker, &jobs[i]);
    }
    for (int i = 0; i < 8; i++) {
        pthread_join(th[i], NULL);
        CHECK(jobs[i].calls == 5 * N_IMPACTS * (rebound ? 2 : 1), "%s thread %d made %d calls", name, i, jobs[i].calls);
        CHECK(jobs[i].mismatches == 0, "%s thread %d: %d mismatches", name, i, jobs[i].mismatches);
        CHECK(jobs[i].own_error_ok, "%s thread %d sees its own last error", name, i);
    }
    printf("threads: %s, 8 x %d calls, %d of %d impacts clamped\n", name, jobs[0].calls, clamped, N_IMPACTS);
}

static void test_threads(void) {
    char path[4096];
    WiModel *m = wi_model_closed_form();
    threads_on("closed form", m, 0);
    wi_model_free(m);
    m = wi_model_closed_form_preset("tong2015");
    threads_on("closed form tong2015", m, 0);
    wi_model_free(m);
    snprintf(path, sizeof path, "%s/../../../tables/table1-elastic-coverage.json", g_tables);
    m = wi_model_from_table(path);
    threads_on("coverage table (fraction + rebound)", m, 1);
    wi_model_free(m);
    snprintf(path, sizeof path, "%s/../../../tables/table1-elastic.weibull.json", g_tables);
    m = wi_model_weibull(path);
    threads_on("Weibull", m, 0);
    wi_model_free(m);
}

/* --- floating-point traps as OpenFOAM sets them: a valid call raises nothing --- */
static void test_fp_traps(void) {
    WiModel *m = wi_model_closed_form();
    WiModel *t = wi_model_closed_form_preset("tong2015");
    feclearexcept(FE_ALL_EXCEPT);
    feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    double e, sum = 0;
    for (int i = 0; i < N_IMPACTS; i++) {
        wi_detachment_fraction(m, g_speed[i], g_angle[i], g_spin[i], &e);
        sum += e;
        wi_detachment_fraction(t, g_speed[i], g_angle[i], g_spin[i], &e);
        sum += e;
    }
    double out[N_IMPACTS > 64 ? 64 : N_IMPACTS];
    wi_detachment_fraction_batch(m, 64, g_speed, g_angle, g_spin, out);
    /* extremes: zero, subnormal and the largest accepted values */
    double vs[] = {0.0, 5e-324, 2.2e-308, 1e-9, 1e6};
    double as[] = {0.0, 5e-324, 1e-300, PI_2};
    for (int i = 0; i < 5; i++)
        for (int k = 0; k < 4; k++) {
            wi_detachment_fraction(m, vs[i], as[k], 1e12, &e);
            sum += e;
        }
    /* invalid inputs go through the validation path under traps too */
    double bv[4] = {10, NAN, INFINITY, -1}, ba[4] = {NAN, 1, -INFINITY, 1}, bw[4] = {NAN, 0, 0, INFINITY}, bo[4];
    wi_detachment_fraction_batch(m, 4, bv, ba, bw, bo);
    wi_detachment_fraction(m, NAN, 1.0, 0.0, &e);
    wi_detachment_fraction(m, 1.0, NAN, INFINITY, &e);
    wi_detachment_fraction(m, 1e300, 1.0, 0.0, &e);
    /* the frame helper with tiny, huge and degenerate vectors */
    WiImpact f;
    double n_sub[3] = {0, 0, 5e-324}, n_big[3] = {1e300, 1e300, 1e300}, vel[3] = {1e6, -1e6, -1e6};
    double vz[3] = {0, 0, 0}, w[3] = {1e12, -1e12, 5e-324}, vsub[3] = {5e-324, 0, -5e-324};
    wi_impact_frame(vel, w, n_sub, &f);
    wi_impact_frame(vel, w, n_big, &f);
    wi_impact_frame(vz, w, n_big, &f);
    wi_impact_frame(vsub, vz, n_sub, &f);
    wi_detachment_fraction(m, f.speed_m_s, f.angle_rad, f.spin_y_rad_s, &e);
    int raised = fetestexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    fedisableexcept(FE_ALL_EXCEPT);
    CHECK(raised == 0, "FP exception flags raised: %#x", raised);
    CHECK(sum > 0.0, "sum %g", sum);
    wi_model_free(t);
    wi_model_free(m);
}

/* --- wi_evaluate and wi_evaluate_batch: every model kind against the older calls --- */
static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* Field by field (memcmp would compare the padding after `flags` too). */
static int same_result(const WiResult *a, const WiResult *b) {
    int same = a->flags == b->flags && same_bits(a->fraction, b->fraction) && same_bits(a->north, b->north)
               && same_bits(a->south, b->south) && same_bits(a->deposited, b->deposited)
               && same_bits(a->remaining_after, b->remaining_after) && same_bits(a->history_after, b->history_after);
    for (int k = 0; k < 3; k++)
        same = same && same_bits(a->velocity_over_speed[k], b->velocity_over_speed[k]) && same_bits(a->spin_rad_s[k], b->spin_rad_s[k]);
    return same;
}

static WiQuery query_of(int i, double remaining, double diameter) {
    WiQuery q = {g_speed[i], g_angle[i], g_spin[i], remaining, diameter, 0.0};
    return q;
}

/* wi_evaluate at diameter 0 = the older calls, bit for bit, status for status. */
static void evaluate_matches_old_calls(const char *name, const WiModel *m, int has_rebound) {
    int clamped = 0, rebounds = 0;
    WiRebound probe;
    CHECK((wi_rebound(m, 1.0, 0.5, 0.0, 1.0, &probe) != WI_ERR_UNSUPPORTED) == has_rebound, "%s: has a rebound: %d", name, has_rebound);
    for (int i = 0; i < N_IMPACTS; i += 3) {
        double rem = g_remaining(i);
        WiQuery q = query_of(i, rem, 0.0);
        WiResult r;
        memset(&r, 0xab, sizeof r);
        int s = wi_evaluate(m, &q, &r);
        CHECK(s == WI_OK || s == WI_CLAMPED, "%s %d: status %d (%s)", name, i, s, wi_last_error());
        CHECK((s == WI_CLAMPED) == ((r.flags & WI_RESULT_CLAMPED) != 0), "%s %d: clamped flag %u, status %d", name, i, r.flags, s);
        CHECK(((r.flags & WI_RESULT_REBOUND) != 0) == has_rebound, "%s %d: rebound flag %u", name, i, r.flags);
        CHECK(r.history_after == 0.0 && same_bits(r.remaining_after, rem * (1.0 - r.fraction)), "%s %d: after %g %g", name, i,
              r.remaining_after, r.history_after);
        /* a table interpolates eta, north and south each: they add up to rounding */
        CHECK(r.fraction >= 0.0 && r.fraction <= 1.0 && fabs(r.north + r.south - r.fraction) < 1e-12, "%s %d: parts", name, i);
        clamped += s == WI_CLAMPED;
        double f;
        int s_old = wi_detachment_fraction_remaining(m, q.speed_m_s, q.angle_rad, q.spin_y_rad_s, rem, &f);
        if (rem > 0.0 || !has_rebound)
            CHECK(same_bits(f, r.fraction) && (rem == 0.0 || s_old == s), "%s %d: fraction %.17g vs %.17g, status %d vs %d", name, i,
                  r.fraction, f, s, s_old);
        if (rem == 1.0) {
            WiDetachment d;
            s_old = wi_detachment(m, q.speed_m_s, q.angle_rad, q.spin_y_rad_s, &d);
            CHECK(s_old == s && same_bits(d.fraction, r.fraction) && same_bits(d.north, r.north) && same_bits(d.south, r.south)
                      && same_bits(d.deposited, r.deposited),
                  "%s %d: = wi_detachment", name, i);
            s_old = wi_detachment_fraction(m, q.speed_m_s, q.angle_rad, q.spin_y_rad_s, &f);
            CHECK(s_old == s && same_bits(f, r.fraction), "%s %d: = wi_detachment_fraction %.17g %.17g", name, i, f, r.fraction);
        }
        if (has_rebound) {
            WiRebound rb;
            s_old = wi_rebound(m, q.speed_m_s, q.angle_rad, q.spin_y_rad_s, rem, &rb);
            int same = s_old == s && same_bits(rb.fraction, r.fraction) && same_bits(rb.north, r.north) && same_bits(rb.south, r.south)
                       && same_bits(rb.deposited, r.deposited) && same_bits(rb.remaining_after, r.remaining_after);
            for (int k = 0; k < 3; k++)
                same = same && same_bits(rb.velocity_m_s[k], r.velocity_over_speed[k] * q.speed_m_s)
                       && same_bits(rb.spin_rad_s[k], r.spin_rad_s[k]);
            CHECK(same, "%s %d: = wi_rebound (status %d vs %d)", name, i, s, s_old);
            rebounds++;
        } else {
            CHECK(r.velocity_over_speed[0] == 0 && r.velocity_over_speed[2] == 0 && r.spin_rad_s[1] == 0, "%s %d: no rebound", name, i);
        }
        /* the model's own diameter, given, is the same carrier */
        WiResult own;
        q.carrier_diameter_m = 100e-6; /* every model here is made for a 100 um carrier */
        CHECK(wi_evaluate(m, &q, &own) == s && same_result(&own, &r), "%s %d: diameter 0 = own 100 um", name, i);
    }
    printf("wi_evaluate: %s, %d queries = the older calls (%d clamped, %d with rebound)\n", name, (N_IMPACTS + 2) / 3, clamped,
           rebounds);
}

/* The batch: bit-identical to single calls, bad elements zeroed, the first decides. */
static void evaluate_batch_on(const char *name, const WiModel *m) {
    enum { NB = 3000 };
    static WiQuery q[NB];
    static WiResult out[NB];
    double diam[4] = {0.0, 60e-6, 100e-6, 140e-6};
    int any_clamped = 0;
    for (int i = 0; i < NB; i++) q[i] = query_of(i, g_remaining(i), diam[i % 4]);
    int s = wi_evaluate_batch(m, NB, q, out);
    for (int i = 0; i < NB; i++) {
        WiResult one;
        int s1 = wi_evaluate(m, &q[i], &one);
        any_clamped |= s1 == WI_CLAMPED;
        CHECK(s1 <= WI_CLAMPED && same_result(&one, &out[i]), "%s batch element %d = single call", name, i);
    }
    CHECK(s == (any_clamped ? WI_CLAMPED : WI_OK), "%s batch status %d", name, s);
    q[7].remaining = NAN;
    q[9].carrier_diameter_m = -1e-6;
    out[7].fraction = out[9].fraction = 0.5;
    s = wi_evaluate_batch(m, NB, q, out);
    CHECK(s == WI_ERR_NOT_FINITE && strstr(wi_last_error(), "element 7") && strstr(wi_last_error(), "remaining"),
          "%s: first bad element decides: %d %s", name, s, wi_last_error());
    WiResult zero;
    memset(&zero, 0, sizeof zero);
    CHECK(same_result(&out[7], &zero) && same_result(&out[9], &zero), "%s: bad elements zeroed", name);
    WiResult one;
    wi_evaluate(m, &q[8], &one);
    CHECK(same_result(&one, &out[8]), "%s: good elements still answered", name);
    CHECK(wi_evaluate_batch(m, 0, NULL, NULL) == WI_OK, "%s: empty batch", name);
    CHECK(wi_evaluate_batch(m, 3, NULL, out) == WI_ERR_NULL_POINTER && has_message(), "%s: NULL queries", name);
    CHECK(wi_evaluate_batch(m, 3, q, NULL) == WI_ERR_NULL_POINTER, "%s: NULL out", name);
    CHECK(wi_evaluate_batch(NULL, 3, q, out) == WI_ERR_NULL_POINTER, "%s: NULL model", name);
}

/* Every bad field: its status, a message naming the field, the output untouched. */
static void evaluate_refuses_bad_queries(const char *name, const WiModel *m) {
    struct {
        WiQuery q;
        int status;
        const char *word;
    } bad[] = {
        {{NAN, 1, 0, 1, 0, 0}, WI_ERR_NOT_FINITE, "speed is not finite"},
        {{-1, 1, 0, 1, 0, 0}, WI_ERR_OUT_OF_RANGE, "speed must be"},
        {{1e300, 1, 0, 1, 0, 0}, WI_ERR_OUT_OF_RANGE, "speed exceeds"},
        {{10, PI_2 + 1e-12, 0, 1, 0, 0}, WI_ERR_OUT_OF_RANGE, "angle must"},
        {{10, 1, INFINITY, 1, 0, 0}, WI_ERR_NOT_FINITE, "spin_y is not finite"},
        {{10, 1, 1e13, 1, 0, 0}, WI_ERR_OUT_OF_RANGE, "|spin_y| exceeds"},
        {{10, 1, 0, NAN, 0, 0}, WI_ERR_NOT_FINITE, "remaining is not finite"},
        {{10, 1, 0, -INFINITY, 0, 0}, WI_ERR_NOT_FINITE, "remaining is not finite"},
        {{10, 1, 0, -1e-300, 0, 0}, WI_ERR_OUT_OF_RANGE, "remaining API fraction must"},
        {{10, 1, 0, 1.0000000000000002, 0, 0}, WI_ERR_OUT_OF_RANGE, "remaining API fraction must"},
        {{10, 1, 0, 1, NAN, 0}, WI_ERR_NOT_FINITE, "carrier_diameter is not finite"},
        {{10, 1, 0, 1, INFINITY, 0}, WI_ERR_NOT_FINITE, "carrier_diameter is not finite"},
        {{10, 1, 0, 1, -5e-324, 0}, WI_ERR_OUT_OF_RANGE, "carrier diameter must be 0"},
        {{10, 1, 0, 1, -100e-6, 0}, WI_ERR_OUT_OF_RANGE, "carrier diameter must be 0"},
        {{10, 1, 0, 1, 1.0000001e-2, 0}, WI_ERR_OUT_OF_RANGE, "carrier diameter must be 0"},
        {{10, 1, 0, 1, 1e300, 0}, WI_ERR_OUT_OF_RANGE, "carrier diameter must be 0"},
        {{10, 1, 0, 1, 5e-6, 0}, WI_ERR_OUT_OF_RANGE, "larger than the API"},
        {{10, 1, 0, 1, 5e-324, 0}, WI_ERR_OUT_OF_RANGE, "larger than the API"},
        {{10, 1, 0, 1, 0, NAN}, WI_ERR_NOT_FINITE, "history is not finite"},
        {{10, 1, 0, 1, 0, INFINITY}, WI_ERR_NOT_FINITE, "history is not finite"},
        {{10, 1, 0, 1, 0, -1e-9}, WI_ERR_OUT_OF_RANGE, "history must be"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        WiResult r, before;
        memset(&r, 0x5a, sizeof r);
        before = r;
        int s = wi_evaluate(m, &bad[i].q, &r);
        CHECK(s == bad[i].status, "%s bad query %zu: status %d, want %d", name, i, s, bad[i].status);
        CHECK(strstr(wi_last_error(), bad[i].word) != NULL, "%s bad query %zu: message names '%s': %s", name, i, bad[i].word,
              wi_last_error());
        CHECK(memcmp(&r, &before, sizeof r) == 0, "%s bad query %zu: output untouched", name, i);
    }
    WiQuery ok = {10, 1, 0, 1, 0, 0};
    WiResult r;
    CHECK(wi_evaluate(NULL, &ok, &r) == WI_ERR_NULL_POINTER && strstr(wi_last_error(), "model"), "%s: NULL model", name);
    CHECK(wi_evaluate(m, NULL, &r) == WI_ERR_NULL_POINTER && strstr(wi_last_error(), "query"), "%s: NULL query", name);
    CHECK(wi_evaluate(m, &ok, NULL) == WI_ERR_NULL_POINTER && strstr(wi_last_error(), "out"), "%s: NULL out", name);
    /* Edges that are valid: an empty carrier, a carrier one ulp above the API, 1 cm, -0. */
    WiQuery empty = {10, 1, 0, 0.0, 0, 0};
    CHECK(wi_evaluate(m, &empty, &r) <= WI_CLAMPED && r.fraction == 0 && r.north == 0 && r.south == 0 && r.deposited == 0
              && r.remaining_after == 0,
          "%s: an empty carrier loses nothing", name);
    WiQuery edges[3] = {{10, 1, 0, 1, 5.000000000000001e-6, 0}, {10, 1, 0, 1, 1e-2, 0}, {10, 1, 0, -0.0, -0.0, -0.0}};
    for (int i = 0; i < 3; i++)
        CHECK(wi_evaluate(m, &edges[i], &r) <= WI_CLAMPED && r.fraction >= 0 && r.fraction <= 1, "%s: valid edge %d: %s", name, i,
              wi_last_error());
}

/* Diameters: the closed form and Weibull answer others with their own carrier; a table made
 * for one carrier answers every other at its own, flagged WI_CLAMPED. */
static void evaluate_diameters(void) {
    char path[4096];
    WiModel *cf = wi_model_closed_form();
    WiQuery q = {10.0, PI_2 / 2, 0.0, 1.0, 0.0, 0.0};
    WiResult own, small, big, huge;
    CHECK(wi_evaluate(cf, &q, &own) == WI_OK, "closed form own");
    q.carrier_diameter_m = 60e-6;
    CHECK(wi_evaluate(cf, &q, &small) == WI_OK && small.flags == 0, "closed form 60 um: %s", wi_last_error());
    q.carrier_diameter_m = 140e-6;
    CHECK(wi_evaluate(cf, &q, &big) == WI_OK, "closed form 140 um");
    CHECK(small.fraction > own.fraction && own.fraction > big.fraction, "closed form: a bigger carrier holds on harder: %g %g %g",
          small.fraction, own.fraction, big.fraction);
    q.carrier_diameter_m = 1e-2;
    CHECK(wi_evaluate(cf, &q, &huge) == WI_OK && huge.fraction >= 0 && huge.fraction <= 1, "closed form 1 cm: %g", huge.fraction);
    wi_model_free(cf);

    snprintf(path, sizeof path, "%s/../../../tables/table1-elastic.weibull.json", g_tables);
    WiModel *w = wi_model_weibull(path);
    q.speed_m_s = 3.0;
    q.angle_rad = PI_2;
    q.carrier_diameter_m = 0;
    CHECK(w && wi_evaluate(w, &q, &own) == WI_OK, "Weibull own");
    q.carrier_diameter_m = 60e-6;
    CHECK(wi_evaluate(w, &q, &small) == WI_OK, "Weibull 60 um");
    q.carrier_diameter_m = 140e-6;
    CHECK(wi_evaluate(w, &q, &big) == WI_OK, "Weibull 140 um");
    CHECK(small.fraction < own.fraction && own.fraction < big.fraction, "Weibull: E* grows with the carrier: %g %g %g",
          small.fraction, own.fraction, big.fraction);
    wi_model_free(w);

    const char *tables[2] = {"synthetic-small.json", "../../../tables/table1-elastic-coverage.json"};
    for (int k = 0; k < 2; k++) {
        snprintf(path, sizeof path, "%s/%s", g_tables, tables[k]);
        WiModel *t = wi_model_from_table(path);
        CHECK(t != NULL, "%s loads", tables[k]);
        if (!t) continue;
        WiQuery qt = {3.0, 0.8, 0.0, 1.0, 0.0, 0.0};
        WiResult r0, r1;
        int s0 = wi_evaluate(t, &qt, &r0);
        CHECK(s0 == WI_OK, "%s own: %d", tables[k], s0);
        double others[3] = {60e-6, 99e-6, 1e-2};
        for (int i = 0; i < 3; i++) {
            qt.carrier_diameter_m = others[i];
            int s1 = wi_evaluate(t, &qt, &r1);
            CHECK(s1 == WI_CLAMPED && (r1.flags & WI_RESULT_CLAMPED) && r1.fraction == r0.fraction
                      && memcmp(r1.velocity_over_speed, r0.velocity_over_speed, sizeof r0.velocity_over_speed) == 0,
                  "%s at %g m: clamped to its own carrier (%d)", tables[k], others[i], s1);
        }
        qt.carrier_diameter_m = 100e-6 * (1 + 1e-9);
        CHECK(wi_evaluate(t, &qt, &r1) == WI_OK && same_result(&r1, &r0), "%s: its own diameter to 1e-9", tables[k]);
        wi_model_free(t);
    }
}

/* The rebound of wi_evaluate in world vectors = wi_rebound_to_world's. */
static void evaluate_to_world(void) {
    char path[4096];
    snprintf(path, sizeof path, "%s/../../../tables/table1-elastic.json", g_tables);
    WiModel *t = wi_model_from_table(path);
    if (!t) return;
    double n[3] = {0.0, 0.6, 0.8}, v[3] = {7.0, -3.0, -4.0}, w[3] = {2e4, -3e4, 1e4};
    WiImpact f;
    CHECK(wi_impact_frame(v, w, n, &f) == WI_OK, "frame");
    WiQuery q = {f.speed_m_s, f.angle_rad, f.spin_y_rad_s, 0.7, 0.0, 0.0};
    WiResult r;
    WiRebound rb;
    double v1[3], w1[3], v2[3], w2[3];
    CHECK(wi_evaluate(t, &q, &r) <= WI_CLAMPED && wi_rebound(t, q.speed_m_s, q.angle_rad, q.spin_y_rad_s, 0.7, &rb) <= WI_CLAMPED,
          "evaluate and rebound");
    CHECK(wi_result_to_world(&f, &r, v1, w1) == WI_OK && wi_rebound_to_world(&f, &rb, v2, w2) == WI_OK, "to world");
    CHECK(memcmp(v1, v2, sizeof v1) == 0 && memcmp(w1, w2, sizeof w1) == 0, "wi_result_to_world = wi_rebound_to_world");
    r.flags = 0;
    CHECK(wi_result_to_world(&f, &r, v1, w1) == WI_ERR_UNSUPPORTED && has_message(), "no rebound, no world vectors");
    r.flags = WI_RESULT_REBOUND;
    WiImpact junk = f;
    junk.speed_m_s = 1e308;
    CHECK(wi_result_to_world(&junk, &r, v1, w1) == WI_ERR_INVALID_ARGUMENT, "junk speed refused");
    CHECK(wi_result_to_world(NULL, &r, v1, w1) == WI_ERR_NULL_POINTER && wi_result_to_world(&f, NULL, v1, w1) == WI_ERR_NULL_POINTER
              && wi_result_to_world(&f, &r, NULL, w1) == WI_ERR_NULL_POINTER,
          "to world NULLs");
    wi_model_free(t);
}

/* Hostile queries under OpenFOAM's traps: no flag raised, whatever the fields hold. */
static double hostile(unsigned long long *s, double lo, double hi) {
    static const double special[] = {0.0, -0.0, NAN, INFINITY, -INFINITY, 5e-324, -5e-324, 2.2250738585072014e-308,
                                     1.7976931348623157e308, -1.7976931348623157e308, 1e300, -1.0, 5e-6, 1e-2};
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    unsigned pick = (unsigned)(*s >> 60);
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    double u = (double)(*s >> 11) / 9007199254740992.0;
    if (pick < 8) return lo + (hi - lo) * u;
    if (pick < 14) return special[(unsigned)(u * 14) % 14];
    return hi * (1.0 + 10.0 * u);
}

static void evaluate_under_traps(const char *name, const WiModel *m) {
    enum { NT = 4096 };
    static WiQuery q[NT];
    static WiResult out[NT];
    unsigned long long s = 99;
    for (int i = 0; i < NT; i++) {
        q[i].speed_m_s = hostile(&s, 0.0, 30.0);
        q[i].angle_rad = hostile(&s, 0.0, PI_2);
        q[i].spin_y_rad_s = hostile(&s, -2e5, 2e5);
        q[i].remaining = hostile(&s, 0.0, 1.0);
        q[i].carrier_diameter_m = hostile(&s, 0.0, 3e-4);
        q[i].history = hostile(&s, 0.0, 1.0);
    }
    WiImpact f;
    double v[3] = {3, 0, -4}, w[3] = {0, 1e4, 0}, n[3] = {0, 0, 1}, vo[3], wo[3];
    wi_impact_frame(v, w, n, &f);
    feclearexcept(FE_ALL_EXCEPT);
    feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    int ok = 0;
    for (int i = 0; i < NT; i++) {
        WiResult r;
        if (wi_evaluate(m, &q[i], &r) <= WI_CLAMPED) {
            ok++;
            wi_result_to_world(&f, &r, vo, wo);
        }
    }
    wi_evaluate_batch(m, NT, q, out);
    int raised = fetestexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    fedisableexcept(FE_ALL_EXCEPT);
    CHECK(raised == 0, "%s: wi_evaluate raised FP flags %#x", name, raised);
    CHECK(ok > NT / 50 && ok < NT, "%s: %d of %d hostile queries accepted", name, ok, NT);
}

static void test_evaluate(void) {
    char path[4096];
    struct {
        const char *name, *file;
        int rebound;
    } kinds[] = {
        {"closed form", NULL, 0},
        {"closed form tong2015", "tong2015", 0},
        {"synthetic table", "synthetic-small.json", 1},
        {"format-1 table", "legacy-v1-synthetic-small.json", 0},
        {"table1-elastic", "../../../tables/table1-elastic.json", 1},
        {"coverage table", "../../../tables/table1-elastic-coverage.json", 1},
        {"Weibull", "../../../tables/table1-elastic.weibull.json", 0},
    };
    for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; k++) {
        WiModel *m;
        if (!kinds[k].file)
            m = wi_model_closed_form();
        else if (strcmp(kinds[k].file, "tong2015") == 0)
            m = wi_model_closed_form_preset("tong2015");
        else {
            snprintf(path, sizeof path, "%s/%s", g_tables, kinds[k].file);
            m = strstr(kinds[k].file, "weibull") ? wi_model_weibull(path) : wi_model_from_table(path);
        }
        CHECK(m != NULL, "%s loads: %s", kinds[k].name, wi_last_error());
        if (!m) continue;
        evaluate_matches_old_calls(kinds[k].name, m, kinds[k].rebound);
        evaluate_batch_on(kinds[k].name, m);
        evaluate_refuses_bad_queries(kinds[k].name, m);
        evaluate_under_traps(kinds[k].name, m);
        wi_model_free(m);
    }
    evaluate_diameters();
    evaluate_to_world();
}

int main(int argc, char **argv) {
    g_tables = argc > 1 ? argv[1] : "tests/data/tables";
    make_impacts();
    test_basic();
    test_bad_inputs();
    test_batch();
    test_frame();
    test_threads();
    test_fp_traps();
    test_tables();
    test_rebound();
    test_weibull();
    test_evaluate();
    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("abi_test: all checks passed\n");
    return 0;
}
