/* Plain C trilinear interpolation of a wallimpact table's detached fraction: the floor the
 * table model's per-call cost is compared with (docs/design.md section 7). benches/per_call.rs
 * compiles this file at bench start (cc -O2 -fPIC -shared, IEEE: no -ffast-math) and loads
 * it with dlopen, so the library's build gains no C compiler.
 *
 * Same arithmetic as the table model: clamp each input to its axis (and report whether it
 * was clamped), bracket it, weight t = (x - x0) / (x1 - x0) by a precomputed inverse, then
 * spin, angle and speed lerps a + t (b - a). No validation of NaN or ranges (the Rust calls do
 * that as well), no exactness at t = 1. Two bracketings:
 *   wf_linear: a linear search per axis;
 *   wf_fast:   speed and spin (uniform) by one multiplication, angle (irregular) by a small
 *              index table of cells half the smallest gap wide and one compare. */
#include <stdlib.h>
#include <string.h>

typedef struct {
    int n;
    double lo, hi, inv_h;   /* inv_h: 1 / spacing (uniform axes) */
    double *x, *inv_dx;     /* nodes, 1 / (x[i+1] - x[i]) */
    int m;                  /* index table: m cells over [lo, hi] */
    double inv_map;
    int *map;
} axis;

typedef struct {
    axis s, a, w;
    double *v; /* values, speed outermost, spin innermost */
} wf_table;

static void axis_init(axis *ax, const double *x, int n) {
    ax->n = n;
    ax->x = malloc(sizeof(double) * (size_t)n);
    ax->inv_dx = malloc(sizeof(double) * (size_t)n);
    memcpy(ax->x, x, sizeof(double) * (size_t)n);
    ax->lo = x[0];
    ax->hi = x[n - 1];
    ax->inv_h = (n > 1) ? (n - 1) / (ax->hi - ax->lo) : 0.0;
    double gap = ax->hi - ax->lo;
    for (int i = 0; i + 1 < n; i++) {
        ax->inv_dx[i] = 1.0 / (x[i + 1] - x[i]);
        if (x[i + 1] - x[i] < gap) gap = x[i + 1] - x[i];
    }
    ax->inv_dx[n - 1] = 0.0;
    ax->m = (n > 1) ? (int)(2.0 * (ax->hi - ax->lo) / gap + 0.999999) : 1;
    ax->inv_map = (n > 1) ? ax->m / (ax->hi - ax->lo) : 0.0;
    ax->map = malloc(sizeof(int) * (size_t)(ax->m + 1));
    double cw = (n > 1) ? (ax->hi - ax->lo) / ax->m : 0.0;
    for (int c = 0; c <= ax->m; c++) {
        double probe = ax->lo + (c - 0.25) * cw;
        int i = 0;
        while (i < n - 2 && x[i + 1] <= probe) i++;
        ax->map[c] = i;
    }
}

void *wf_new(const double *speed, int ns, const double *angle, int na, const double *spin, int nw,
             const double *values) {
    wf_table *t = malloc(sizeof *t);
    axis_init(&t->s, speed, ns);
    axis_init(&t->a, angle, na);
    axis_init(&t->w, spin, nw);
    size_t n = (size_t)ns * (size_t)na * (size_t)nw;
    t->v = malloc(sizeof(double) * n);
    memcpy(t->v, values, sizeof(double) * n);
    return t;
}

static inline double clampc(double x, double lo, double hi, int *clamped) {
    *clamped |= (x < lo) | (x > hi);
    x = x < lo ? lo : x;
    return x > hi ? hi : x;
}

static inline double lerp(double a, double b, double t) { return a + t * (b - a); }

static inline double tri(const wf_table *t, int is, int ia, int iw, double ts, double ta, double tw) {
    int nw = t->w.n, na = t->a.n;
    int dw = nw > 1, da = na > 1 ? nw : 0, ds = t->s.n > 1 ? na * nw : 0;
    const double *v = t->v + ((size_t)is * na + ia) * nw + iw;
    double a0 = lerp(lerp(v[0], v[dw], tw), lerp(v[da], v[da + dw], tw), ta);
    double a1 = lerp(lerp(v[ds], v[ds + dw], tw), lerp(v[ds + da], v[ds + da + dw], tw), ta);
    return lerp(a0, a1, ts);
}

static inline int search(const axis *ax, double x) {
    int i = 0;
    while (i < ax->n - 2 && x >= ax->x[i + 1]) i++;
    return i;
}

static inline int uniform(const axis *ax, double x) {
    int i = (int)((x - ax->lo) * ax->inv_h);
    return i < ax->n - 2 ? i : (ax->n > 1 ? ax->n - 2 : 0);
}

static inline int mapped(const axis *ax, double x) {
    int c = (int)((x - ax->lo) * ax->inv_map);
    int i = ax->map[c < ax->m ? c : ax->m - 1];
    return i + (i < ax->n - 2 && x >= ax->x[i + 1]);
}

static inline double weight(const axis *ax, int i, double x) {
    double t = (x - ax->x[i]) * ax->inv_dx[i];
    return t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
}

/* Fraction at (speed, angle, spin_y), written to *out; returns 1 if an input was clamped. */
int wf_linear(const void *tp, double speed, double angle, double spin, double *out) {
    const wf_table *t = tp;
    int c = 0;
    speed = clampc(speed, t->s.lo, t->s.hi, &c);
    angle = clampc(angle, t->a.lo, t->a.hi, &c);
    spin = clampc(spin, t->w.lo, t->w.hi, &c);
    int is = search(&t->s, speed), ia = search(&t->a, angle), iw = search(&t->w, spin);
    *out = tri(t, is, ia, iw, weight(&t->s, is, speed), weight(&t->a, ia, angle), weight(&t->w, iw, spin));
    return c;
}

int wf_fast(const void *tp, double speed, double angle, double spin, double *out) {
    const wf_table *t = tp;
    int c = 0;
    speed = clampc(speed, t->s.lo, t->s.hi, &c);
    angle = clampc(angle, t->a.lo, t->a.hi, &c);
    spin = clampc(spin, t->w.lo, t->w.hi, &c);
    int is = uniform(&t->s, speed), ia = mapped(&t->a, angle), iw = uniform(&t->w, spin);
    *out = tri(t, is, ia, iw, weight(&t->s, is, speed), weight(&t->a, ia, angle), weight(&t->w, iw, spin));
    return c;
}

/* wf_fast over n impacts; returns the number clamped. */
int wf_fast_batch(const void *tp, int n, const double *speed, const double *angle, const double *spin,
                  double *out) {
    int clamped = 0;
    for (int i = 0; i < n; i++) clamped += wf_fast(tp, speed[i], angle[i], spin[i], &out[i]);
    return clamped;
}
