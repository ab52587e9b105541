//! Stability stress test of the C ABI (issue 6): 10^7 generated inputs per model — random
//! valid impacts, boundaries, NaN/±inf, subnormals, negatives, huge values, angles one ulp
//! outside [0, π/2], random bit patterns. No crash, no NaN out of an OK call, every OK result
//! in [0, 1], the output untouched on error, and the documented monotonicity held:
//! the closed form is non-decreasing in speed and angle; every accepted table value lies
//! between the values of its cell's eight corner nodes (multilinear interpolation cannot
//! overshoot); every rebound speed is at most V times the largest |v'/V| of the table's nodes.

use std::f64::consts::FRAC_PI_2;
use std::ffi::CString;
use wallimpact::ffi::{self, WI_CLAMPED, WI_OK};
use wallimpact::model::table::Table;

const N: usize = 10_000_000;

struct Rng(u64);
impl Rng {
    fn u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn f(&mut self) -> f64 {
        (self.u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A value for an input whose valid range is [lo, hi].
    fn input(&mut self, lo: f64, hi: f64) -> f64 {
        const SPECIAL: [f64; 12] = [
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            -f64::MAX,
            1e300,
            -1.0,
        ];
        match self.u64() % 10 {
            0..=4 => lo + (hi - lo) * self.f(),
            5 => SPECIAL[(self.u64() % 12) as usize],
            6 => f64::from_bits(self.u64()),
            7 => {
                // one ulp around the ends of the valid range
                let e = if self.u64() % 2 == 0 { lo } else { hi };
                match self.u64() % 3 {
                    0 => e,
                    1 => f64::from_bits(e.to_bits().wrapping_add(1)),
                    _ => f64::from_bits(e.to_bits().wrapping_sub(1)),
                }
            }
            8 => hi * (1.0 + 10.0 * self.f()),
            _ => -hi * self.f(),
        }
    }
}

fn valid(v: f64, a: f64, w: f64) -> bool {
    v.is_finite()
        && a.is_finite()
        && w.is_finite()
        && (0.0..=1e6).contains(&v)
        && (0.0..=FRAC_PI_2).contains(&a)
        && w.abs() <= 1e12
}

fn hammer(
    model: *const ffi::WiModel,
    spin_lo: f64,
    spin_hi: f64,
    mut on_ok: impl FnMut(f64, f64, f64, f64),
) -> (usize, usize) {
    let mut rng = Rng(2024);
    let (mut ok, mut refused) = (0, 0);
    for _ in 0..N {
        let v = rng.input(0.0, 30.0);
        let a = rng.input(0.0, FRAC_PI_2);
        let w = rng.input(spin_lo, spin_hi);
        let mut out = -7.0;
        let s = unsafe { ffi::wi_detachment_fraction(model, v, a, w, &mut out) };
        if s == WI_OK || s == WI_CLAMPED {
            assert!(valid(v, a, w), "accepted invalid input {v} {a} {w}");
            assert!(out.is_finite() && (0.0..=1.0).contains(&out), "{v} {a} {w} -> {out}");
            on_ok(v, a, w, out);
            ok += 1;
        } else {
            assert!(!valid(v, a, w), "refused valid input {v} {a} {w}: status {s}");
            assert_eq!(out, -7.0, "output written on error");
            refused += 1;
        }
    }
    (ok, refused)
}

#[test]
fn closed_form_survives_ten_million_inputs_and_stays_monotone() {
    let m = ffi::wi_model_closed_form();
    let (ok, refused) = hammer(m, -2e5, 2e5, |v, a, w, out| {
        // monotone: a little more speed or angle never detaches less
        let mut up = 0.0;
        let v2 = (v * 1.001).min(1e6);
        let a2 = (a * 1.001).min(FRAC_PI_2);
        assert_eq!(unsafe { ffi::wi_detachment_fraction(m, v2, a2, w, &mut up) }, WI_OK);
        assert!(up >= out, "not monotone: ({v}, {a}) -> {out}, ({v2}, {a2}) -> {up}");
    });
    println!("closed form: {ok} accepted, {refused} refused");
    assert!(ok > N / 3 && refused > N / 10);
    unsafe { ffi::wi_model_free(m) };
}

#[test]
fn table_survives_ten_million_inputs_and_never_overshoots_its_cell() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tables/table1-elastic.json");
    let t = Table::load(path).unwrap();
    let c = CString::new(path).unwrap();
    let m = unsafe { ffi::wi_model_from_table(c.as_ptr()) };
    assert!(!m.is_null());
    let (s_ax, a_ax, w_ax) = (t.speed_m_s().to_vec(), t.angle_rad().to_vec(), t.spin_y_rad_s().to_vec());
    let cell = |ax: &[f64], x: f64| -> (usize, usize) {
        let x = x.clamp(ax[0], ax[ax.len() - 1]);
        let i = ax.partition_point(|&n| n <= x).saturating_sub(1).min(ax.len() - 1);
        let j = if ax[i] == x || i + 1 == ax.len() { i } else { i + 1 };
        (i, j)
    };
    let (lo_w, hi_w) = (w_ax[0] * 1.5, w_ax[w_ax.len() - 1] * 1.5);
    let mut checked = 0usize;
    let (ok, refused) = hammer(m, lo_w, hi_w, |v, a, w, out| {
        checked += 1;
        let (s0, s1) = cell(&s_ax, v);
        let (a0, a1) = cell(&a_ax, a);
        let (w0, w1) = cell(&w_ax, w);
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for is in [s0, s1] {
            for ia in [a0, a1] {
                for iw in [w0, w1] {
                    let e = t.values_at(is, ia, iw).unwrap().detached_fraction;
                    lo = lo.min(e);
                    hi = hi.max(e);
                }
            }
        }
        assert!(out >= lo - 1e-15 && out <= hi + 1e-15, "({v}, {a}, {w}) -> {out} outside its corners [{lo}, {hi}]");
    });
    println!("table: {ok} accepted, {refused} refused, {checked} checked against their cell's corners");
    assert_eq!(checked, ok, "every accepted call is checked against its corners");
    assert!(ok > N / 3 && refused > N / 10);
    unsafe { ffi::wi_model_free(m) };
}

#[test]
fn weibull_survives_ten_million_inputs_and_stays_monotone() {
    let path = CString::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tables/table1-elastic.weibull.json")).unwrap();
    let m = unsafe { ffi::wi_model_weibull(path.as_ptr()) };
    assert!(!m.is_null());
    let (ok, refused) = hammer(m, -2e5, 2e5, |v, a, w, out| {
        let mut up = 0.0;
        let (v2, a2) = ((v * 1.001).min(1e6), (a * 1.001).min(FRAC_PI_2));
        assert_eq!(unsafe { ffi::wi_detachment_fraction(m, v2, a2, w, &mut up) }, WI_OK);
        assert!(up >= out, "not monotone: ({v}, {a}) -> {out}, ({v2}, {a2}) -> {up}");
    });
    println!("weibull: {ok} accepted, {refused} refused");
    assert!(ok > N / 3 && refused > N / 10);
    unsafe { ffi::wi_model_free(m) };
}

/// |a|, scaled so that tiny components (a rebound at V = 1e-163) do not underflow when squared.
fn norm(a: &[f64; 3]) -> f64 {
    let m = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if m == 0.0 {
        return 0.0;
    }
    m * a.iter().map(|x| (x / m) * (x / m)).sum::<f64>().sqrt()
}

/// wi_rebound over 10^7 generated (impact, remaining) inputs on the coverage-aware table:
/// an OK call gives fractions in [0, 1], 0 ≤ remaining_after ≤ remaining, finite velocity
/// and spin, |v'| ≤ V·e_max with e_max the largest |v'/V| over the table's nodes (every
/// slice: the interpolated v'/V is a convex combination of node values, so its length
/// cannot exceed the longest; e_max is 1.35 in the coverage table, spin turned into
/// rebound at grazing angles), each spin component within the nodes' range of that
/// component; a refused call writes nothing.
#[test]
fn rebound_survives_ten_million_inputs() {
    let path = CString::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tables/table1-elastic-coverage.json")).unwrap();
    let m = unsafe { ffi::wi_model_from_table(path.as_ptr()) };
    assert!(!m.is_null());
    let t = Table::load(path.to_str().unwrap()).unwrap();
    let [ns, na, nw] = t.shape();
    let (mut e_max, mut spin_lo, mut spin_hi) = (0.0f64, [f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for ic in 0..t.coverage().len() {
        for (is, ia, iw) in (0..ns).flat_map(|s| (0..na).flat_map(move |a| (0..nw).map(move |w| (s, a, w)))) {
            let r = t.values_at_coverage(ic, is, ia, iw).unwrap().rebound.expect("rebound grids");
            e_max = e_max.max(norm(&r.velocity_over_speed));
            for k in 0..3 {
                spin_lo[k] = spin_lo[k].min(r.spin_rad_s[k]);
                spin_hi[k] = spin_hi[k].max(r.spin_rad_s[k]);
            }
        }
    }
    println!("rebound: e_max = max |v'/V| over the nodes = {e_max}; spin range {spin_lo:?} .. {spin_hi:?}");
    assert!(e_max > 0.5 && e_max < 2.0, "e_max {e_max}");
    let mut rng = Rng(77);
    let (mut ok, mut refused) = (0, 0);
    for _ in 0..N {
        let (v, a, w, r) =
            (rng.input(0.0, 30.0), rng.input(0.0, FRAC_PI_2), rng.input(-1.5e5, 1.5e5), rng.input(0.0, 1.0));
        let mut out = ffi::WiRebound { fraction: -7.0, ..Default::default() };
        let s = unsafe { ffi::wi_rebound(m, v, a, w, r, &mut out) };
        let valid_in = valid(v, a, w) && (0.0..=1.0).contains(&r);
        if s == WI_OK || s == WI_CLAMPED {
            assert!(valid_in, "accepted invalid input {v} {a} {w} {r}");
            for x in [out.fraction, out.north, out.south, out.deposited] {
                assert!((0.0..=1.0).contains(&x), "{v} {a} {w} {r} -> {out:?}");
            }
            assert!(out.remaining_after >= 0.0 && out.remaining_after <= r, "{r} -> {}", out.remaining_after);
            assert!(out.velocity_m_s.iter().chain(&out.spin_rad_s).all(|x| x.is_finite()), "{out:?}");
            // Slack: rounding, and one subnormal ulp per component of v'/V × V for tiny V.
            let speed_after = norm(&out.velocity_m_s);
            assert!(
                speed_after <= v * e_max * (1.0 + 1e-12) + 2.0 * 5e-324,
                "{v} {a} {w} {r}: |v'| {speed_after} > V·e_max = {}",
                v * e_max
            );
            for k in 0..3 {
                let x = out.spin_rad_s[k];
                let slack = 1e-12 * spin_hi[k].abs().max(spin_lo[k].abs());
                assert!(x >= spin_lo[k] - slack && x <= spin_hi[k] + slack, "{v} {a} {w} {r}: spin {out:?}");
            }
            ok += 1;
        } else {
            assert!(!valid_in, "refused valid input {v} {a} {w} {r}: status {s}");
            assert_eq!(out.fraction, -7.0, "output written on error");
            refused += 1;
        }
    }
    println!("rebound: {ok} accepted, {refused} refused");
    assert!(ok > N / 5 && refused > N / 10);
    unsafe { ffi::wi_model_free(m) };
}

/// Queries per model kind of the wi_evaluate stress (10^7 each took 328 s on a loaded 2-core
/// machine; 10^6 keeps the README's test command within its budget).
const N_EVALUATE: usize = 1_000_000;

/// wi_evaluate over 10^6 generated queries per model kind (closed form, the coverage table with
/// its rebound, Weibull), every field drawn from [`Rng::input`]: valid values, NaN, ±inf,
/// subnormals, negatives, huge values, one ulp outside each end, random bit patterns. An
/// accepted query is exactly a valid one (diameter 0 or in (d_API, 1 cm], remaining in [0, 1],
/// history finite and ≥ 0); its result has finite fields, fractions in [0, 1] that add up,
/// 0 ≤ remaining_after ≤ remaining, history_after 0, the rebound flag iff the model has one and
/// the clamped flag iff the status says so; a refused query leaves the output untouched.
#[test]
fn evaluate_survives_a_million_queries_per_model() {
    let root = env!("CARGO_MANIFEST_DIR");
    let cov = CString::new(format!("{root}/tables/table1-elastic-coverage.json")).unwrap();
    let wb = CString::new(format!("{root}/tables/table1-elastic.weibull.json")).unwrap();
    let models = [
        ("closed form", ffi::wi_model_closed_form(), false),
        ("coverage table", unsafe { ffi::wi_model_from_table(cov.as_ptr()) }, true),
        ("weibull", unsafe { ffi::wi_model_weibull(wb.as_ptr()) }, false),
    ];
    const API_DIAMETER_M: f64 = 5e-6; // table1's API, in every model here
    for (name, m, has_rebound) in models {
        assert!(!m.is_null(), "{name}");
        let mut rng = Rng(4242);
        let (mut ok, mut refused, mut sized) = (0usize, 0usize, 0usize);
        for _ in 0..N_EVALUATE {
            let q = ffi::WiQuery {
                speed_m_s: rng.input(0.0, 30.0),
                angle_rad: rng.input(0.0, FRAC_PI_2),
                spin_y_rad_s: rng.input(-1.5e5, 1.5e5),
                remaining: rng.input(0.0, 1.0),
                carrier_diameter_m: if rng.u64() % 4 == 0 { 0.0 } else { rng.input(API_DIAMETER_M, 1e-2) },
                history: rng.input(0.0, 1.0),
            };
            let d = q.carrier_diameter_m;
            let valid_in = valid(q.speed_m_s, q.angle_rad, q.spin_y_rad_s)
                && (0.0..=1.0).contains(&q.remaining)
                && q.history.is_finite()
                && q.history >= 0.0
                && (d == 0.0 || (d > API_DIAMETER_M && d <= 1e-2));
            let mut out = ffi::WiResult { fraction: -7.0, ..Default::default() };
            let s = unsafe { ffi::wi_evaluate(m, &q, &mut out) };
            if s == WI_OK || s == WI_CLAMPED {
                assert!(valid_in, "{name}: accepted invalid query {q:?}");
                let parts = [out.fraction, out.north, out.south, out.deposited];
                assert!(parts.iter().all(|x| (0.0..=1.0).contains(x)), "{name}: {q:?} -> {out:?}");
                assert!((out.north + out.south - out.fraction).abs() <= 1e-15, "{name}: {q:?} -> {out:?}");
                assert!(out.deposited <= out.fraction, "{name}: {q:?} -> {out:?}");
                assert!(out.remaining_after >= 0.0 && out.remaining_after <= q.remaining, "{name}: {q:?} -> {out:?}");
                assert_eq!(out.history_after, 0.0);
                assert!(out.velocity_over_speed.iter().chain(&out.spin_rad_s).all(|x| x.is_finite()), "{out:?}");
                assert_eq!(out.flags & ffi::WI_RESULT_REBOUND != 0, has_rebound, "{name}: flags {}", out.flags);
                assert_eq!(out.flags & ffi::WI_RESULT_CLAMPED != 0, s == WI_CLAMPED, "{name}: flags {}", out.flags);
                if q.remaining == 0.0 {
                    assert!(out.fraction == 0.0 && out.remaining_after == 0.0, "{name}: bare carrier {out:?}");
                }
                sized += (d != 0.0) as usize;
                ok += 1;
            } else {
                assert!(!valid_in, "{name}: refused valid query {q:?}: status {s}");
                assert_eq!(out.fraction, -7.0, "{name}: output written on error");
                refused += 1;
            }
        }
        println!("wi_evaluate, {name}: {ok} accepted ({sized} with a carrier diameter), {refused} refused");
        assert!(ok > N_EVALUATE / 50 && refused > N_EVALUATE / 2 && sized > ok / 2, "{name}: {ok} {refused} {sized}");
        unsafe { ffi::wi_model_free(m) };
    }
}
