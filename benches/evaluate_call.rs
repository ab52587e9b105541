//! Per-call cost of the query call `wi_evaluate` beside the older call it stands for
//! (docs/design.md §6, §8): the closed form at its own carrier (the precomputed path) and at
//! other diameters (R1, R_eff, F_c and Eq. 12 δ computed per call), Weibull likewise, the
//! coverage table with its rebound, the shipped sized table (carrier-diameter axis, 50–200 µm,
//! with its rebound; docs/design.md §7 target ≤ 25 ns), the shipped history table (history state in
//! and out, docs/repeated-impacts.md) and the batch. Run: `cargo bench --bench evaluate_call`.
//! The inputs cycle through 1024 pre-generated impacts so that nothing is constant-folded.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use std::ffi::CString;
use wallimpact::ffi::{self, WiQuery, WiResult};

const N: usize = 1024;

/// 1024 queries; `diameter_m(k)` gives the carrier diameter of query k.
fn queries(diameter_m: impl Fn(usize) -> f64) -> Vec<WiQuery> {
    let mut s: u64 = 42;
    let mut next = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..N)
        .map(|k| WiQuery {
            speed_m_s: 0.5 + 24.5 * next(),
            angle_rad: std::f64::consts::FRAC_PI_2 * next(),
            spin_y_rad_s: 2e5 * (next() - 0.5),
            remaining: 0.2 + 0.8 * next(),
            carrier_diameter_m: diameter_m(k),
            history: 0.0,
        })
        .collect()
}

/// One model: the older call, wi_evaluate at its own carrier, at other carriers, the batch.
fn one_model(c: &mut Criterion, group: &str, m: *const ffi::WiModel) {
    let own = queries(|_| 0.0);
    // 50–200 µm, a lactose carrier's spread
    let sized = queries(|k| 50e-6 + 150e-6 * (k as f64 / N as f64));
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(1));
    let mut i = 0usize;
    let mut f = 0.0;
    g.bench_function("wi_detachment_fraction", |b| {
        b.iter(|| {
            i = (i + 1) & (N - 1);
            let q = &own[i];
            unsafe { ffi::wi_detachment_fraction(black_box(m), q.speed_m_s, q.angle_rad, q.spin_y_rad_s, &mut f) };
            black_box(f)
        })
    });
    let mut r = WiResult::default();
    for (name, qs) in [("wi_evaluate_own_carrier", &own), ("wi_evaluate_50_to_200_um", &sized)] {
        g.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) & (N - 1);
                unsafe { ffi::wi_evaluate(black_box(m), &qs[i], &mut r) };
                black_box(r.fraction)
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group(format!("{group}_batch"));
    g.throughput(Throughput::Elements(N as u64));
    let mut out = vec![WiResult::default(); N];
    for (name, qs) in [("wi_evaluate_batch_own_1024", &own), ("wi_evaluate_batch_sized_1024", &sized)] {
        g.bench_function(name, |b| {
            b.iter(|| unsafe { ffi::wi_evaluate_batch(black_box(m), N, qs.as_ptr(), out.as_mut_ptr()) })
        });
    }
    g.finish();
}

/// The history table: a carrier in any state, (remaining, history) both drawn, as a tracker
/// chains them; the single call and the batch.
fn history_model(c: &mut Criterion, group: &str, m: *const ffi::WiModel) {
    let mut qs = queries(|_| 0.0);
    let mut s: u64 = 7;
    for q in qs.iter_mut() {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        q.history = (s >> 11) as f64 / (1u64 << 53) as f64;
    }
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(1));
    let mut i = 0usize;
    let mut r = WiResult::default();
    g.bench_function("wi_evaluate_with_history", |b| {
        b.iter(|| {
            i = (i + 1) & (N - 1);
            unsafe { ffi::wi_evaluate(black_box(m), &qs[i], &mut r) };
            black_box(r.history_after)
        })
    });
    g.finish();
    let mut g = c.benchmark_group(format!("{group}_batch"));
    g.throughput(Throughput::Elements(N as u64));
    let mut out = vec![WiResult::default(); N];
    g.bench_function("wi_evaluate_batch_history_1024", |b| {
        b.iter(|| unsafe { ffi::wi_evaluate_batch(black_box(m), N, qs.as_ptr(), out.as_mut_ptr()) })
    });
    g.finish();
}

/// An inhaler-style table (SYNTHETIC values, `synthetic_inhaler_grid`: formula, not DEM) over
/// 5 carrier diameters 50–200 µm × 5 history states × `coverage` remaining slices × the paper's
/// 21 speeds × 9 angles × 3 spins, with rebound and history after; written as a format-4 file
/// and loaded through wi_model_from_table. Each query draws its diameter and history (and its
/// remaining when the table has the axis; else the full load, which is then never clamped).
fn inhaler_table(coverage: &[f64]) -> *mut ffi::WiModel {
    use wallimpact::model::table::synthetic::synthetic_inhaler_grid;
    use wallimpact::model::table::Axes;
    let mut axes = Axes::paper_default();
    axes.spin_y_rad_s = vec![-1e5, 0.0, 1e5];
    axes.coverage = coverage.to_vec();
    let grid = synthetic_inhaler_grid(axes, &[50e-6, 75e-6, 100e-6, 140e-6, 200e-6], &[0.0, 0.25, 0.5, 0.75, 1.0]);
    let path = std::env::temp_dir().join(format!("wallimpact-inhaler-{}-{}.json", coverage.len(), std::process::id()));
    grid.write_json(&path).unwrap();
    let cpath = CString::new(path.to_str().unwrap()).unwrap();
    let m = unsafe { ffi::wi_model_from_table(cpath.as_ptr()) };
    let _ = std::fs::remove_file(&path);
    assert!(!m.is_null());
    m
}

/// The queries of an inhaler table: diameter 50–200 µm and history 0–1 drawn per query, speeds
/// within the table's 0–20 m/s; `full_load` sets every remaining to 1.
fn inhaler_queries(full_load: bool) -> Vec<WiQuery> {
    let mut qs = queries(|k| 50e-6 + 150e-6 * ((k * 389) % N) as f64 / N as f64);
    let mut s: u64 = 7;
    for q in qs.iter_mut() {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        q.history = (s >> 11) as f64 / (1u64 << 53) as f64;
        // in range on every axis: speeds within the table's 0–20 m/s
        q.speed_m_s = q.speed_m_s.min(20.0);
        if full_load {
            q.remaining = 1.0;
        }
    }
    qs
}

/// The 6-axis inhaler table (5 remaining slices too: 70 875 nodes, 6.8 MB of per-node data).
fn inhaler_model(c: &mut Criterion) {
    let qs = inhaler_queries(false);
    // For scale: the same impacts with the carrier fixed (diameter 110 µm, history 0.3,
    // remaining 0.6): the 8 cells read stay in cache; the difference to the drawn call is memory.
    let fixed: Vec<WiQuery> =
        qs.iter().map(|q| WiQuery { carrier_diameter_m: 110e-6, history: 0.3, remaining: 0.6, ..*q }).collect();
    carrier_state_benches(c, "evaluate_inhaler_table", inhaler_table(&[0.1, 0.25, 0.5, 0.75, 1.0]), &qs, &fixed);
}

/// The 5-axis inhaler table of issue #25's gate 2: speed, angle, spin, carrier diameter and
/// history (no remaining axis: full-load carriers), 14 175 nodes (1.4 MB of per-node data, more
/// than this CPU's 512 KiB L2); diameter and history drawn per query: 4 trilinear cells a query.
fn five_axis_model(c: &mut Criterion) {
    let qs = inhaler_queries(true);
    // For scale: the same impacts with the carrier fixed (110 µm, history 0.3): its 4 cells'
    // nodes stay in cache; the difference to the drawn call is memory.
    let fixed: Vec<WiQuery> = qs.iter().map(|q| WiQuery { carrier_diameter_m: 110e-6, history: 0.3, ..*q }).collect();
    carrier_state_benches(c, "evaluate_5axis_table", inhaler_table(&[1.0]), &qs, &fixed);
}

/// `wi_evaluate` on model `m` (freed at the end) with the carrier state drawn per query (`qs`)
/// and fixed (`fixed`), in group `group`; `wi_evaluate_batch` over `qs` in `group`_batch.
fn carrier_state_benches(c: &mut Criterion, group: &str, m: *mut ffi::WiModel, qs: &[WiQuery], fixed: &[WiQuery]) {
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(1));
    let mut i = 0usize;
    let mut r = WiResult::default();
    for (name, qs) in [("wi_evaluate_diameter_history_drawn", qs), ("wi_evaluate_one_carrier_state", fixed)] {
        g.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) & (N - 1);
                unsafe { ffi::wi_evaluate(black_box(m), &qs[i], &mut r) };
                black_box(r.history_after)
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group(format!("{group}_batch"));
    g.throughput(Throughput::Elements(N as u64));
    let mut out = vec![WiResult::default(); N];
    g.bench_function("wi_evaluate_batch_1024", |b| {
        b.iter(|| unsafe { ffi::wi_evaluate_batch(black_box(m), N, qs.as_ptr(), out.as_mut_ptr()) })
    });
    g.finish();
    unsafe { ffi::wi_model_free(m) };
}

fn bench(c: &mut Criterion) {
    five_axis_model(c);
    inhaler_model(c);
    let root = env!("CARGO_MANIFEST_DIR");
    let cf = ffi::wi_model_closed_form();
    one_model(c, "evaluate_closed_form", cf);
    let wb = CString::new(format!("{root}/tables/table1-elastic.weibull.json")).unwrap();
    let w = unsafe { ffi::wi_model_weibull(wb.as_ptr()) };
    assert!(!w.is_null());
    one_model(c, "evaluate_weibull", w);
    let cov = CString::new(format!("{root}/tables/table1-elastic-coverage.json")).unwrap();
    let t = unsafe { ffi::wi_model_from_table(cov.as_ptr()) };
    assert!(!t.is_null());
    one_model(c, "evaluate_coverage_table", t);
    let sz = CString::new(format!("{root}/tables/table1-elastic-sizes.json")).unwrap();
    let s = unsafe { ffi::wi_model_from_table(sz.as_ptr()) };
    assert!(!s.is_null());
    one_model(c, "evaluate_sized_table", s);
    let hi = CString::new(format!("{root}/tables/table1-elastic-history.json")).unwrap();
    let h = unsafe { ffi::wi_model_from_table(hi.as_ptr()) };
    assert!(!h.is_null());
    history_model(c, "evaluate_history_table", h);
    unsafe {
        ffi::wi_model_free(h);
        ffi::wi_model_free(cf);
        ffi::wi_model_free(w);
        ffi::wi_model_free(t);
        ffi::wi_model_free(s);
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
