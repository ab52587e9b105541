/* The floor of the 3-axis table call, measured as a C caller would see it: a loop of
 * independent calls over the same 1024 in-range impacts (the LCG of benches/common), each
 * answer written to memory the compiler must keep. What is timed is chosen at build time:
 *   -DINLINE   benches/trilinear_floor.c #included: the plain C trilinear inlined into the
 *              loop, so the compiler may hoist the table's constants out of it;
 *   -DFLOOR    the plain C trilinear called in a shared library (what benches/per_call.rs
 *              loads), one call per impact;
 *   -DLIBRARY  wi_detachment_fraction of libwallimpact, one call per impact.
 * The table's axes and η values come from table.h, written by run.sh from a table file, so
 * every variant reads the same nodes. Prints the best of 5 loops of 2e7 calls, in ns per call.
 * scripts/c-floor/run.sh builds and runs every variant. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "table.h"
#if defined(INLINE)
#include "../../benches/trilinear_floor.c"
#define NAME "plain C trilinear inlined into the loop"
#elif defined(FLOOR)
void *wf_new(const double *, int, const double *, int, const double *, int, const double *);
int wf_fast(const void *, double, double, double, double *);
#define NAME "plain C trilinear, a call into a shared library"
#elif defined(LIBRARY)
#include "wallimpact.h"
#define NAME "wi_detachment_fraction (libwallimpact)"
#else
#error "build with -DINLINE, -DFLOOR or -DLIBRARY"
#endif

enum { N = 1024 };

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(int argc, char **argv) {
    double v[N], a[N], w[N], out = 0.0, sum = 0.0;
    unsigned long long s = 42;
    for (int k = 0; k < N; k++) { /* benches/common impacts(), then per_call's in_range() */
        double u[3];
        for (int j = 0; j < 3; j++) {
            s = s * 6364136223846793005ULL + 1442695040888963407ULL;
            u[j] = (double)(s >> 11) / (double)(1ULL << 53);
        }
        v[k] = (0.5 + 24.5 * u[0]) * 20.0 / 25.0;
        a[k] = 1.5707963267948966 * u[1];
        w[k] = 2e5 * (u[2] - 0.5);
    }
#if defined(LIBRARY)
    if (argc < 2) { fprintf(stderr, "usage: %s TABLE.json\n", argv[0]); return 2; }
    WiModel *m = wi_model_from_table(argv[1]);
    if (!m) { fprintf(stderr, "%s\n", wi_last_error()); return 1; }
#define CALL(k) wi_detachment_fraction(m, v[k], a[k], w[k], &out)
#else
    (void)argc; (void)argv;
    void *t = wf_new(SPEED, NS, ANGLE, NA, SPIN, NW, ETA);
#define CALL(k) wf_fast(t, v[k], a[k], w[k], &out)
#endif
    const long M = 20000000;
    double best = 1e300;
    for (int rep = 0; rep < 5; rep++) {
        double t0 = now();
        for (long k = 0; k < M; k++) {
            CALL(k & (N - 1));
            __asm__ volatile("" : : "m"(out));
        }
        double ns = (now() - t0) / M * 1e9;
        if (ns < best) best = ns;
    }
    for (int k = 0; k < N; k++) { CALL(k); sum += out; }
    printf("%-50s %6.2f ns per call   (sum of the 1024 answers %.12f)\n", NAME, best, sum);
    return 0;
}
