//! Per-call cost of the detachment models (docs/design.md §7 targets: closed form ≤ 10 ns per call,
//! table ≤ 15 ns, batch ≤ 5 ns per impact). Run: `cargo bench --bench per_call`.
//! The inputs cycle through 1024 pre-generated impacts so that nothing is constant-folded.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use wallimpact::ffi;
use wallimpact::model::closed_form::ClosedForm;
use wallimpact::model::table::{synthetic::synthetic_table, Axes, TableModel};
use wallimpact::model::{DetachmentModel, Impact};

const N: usize = 1024;

fn impacts() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut s: u64 = 42;
    let mut next = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut v = Vec::new();
    let mut a = Vec::new();
    let mut w = Vec::new();
    for _ in 0..N {
        v.push(0.5 + 24.5 * next());
        a.push(std::f64::consts::FRAC_PI_2 * next());
        w.push(2e5 * (next() - 0.5));
    }
    (v, a, w)
}

fn bench(c: &mut Criterion) {
    let (v, a, w) = impacts();
    let cf = ClosedForm::table1();
    let mut g = c.benchmark_group("closed_form");
    g.throughput(Throughput::Elements(1));
    let mut i = 0usize;
    g.bench_function("rust_evaluate", |b| {
        b.iter(|| {
            i = (i + 1) & (N - 1);
            let imp = Impact { speed_m_s: v[i], angle_rad: a[i], spin_y_rad_s: w[i] };
            // the same validation the C ABI does, so the two are comparable
            let ok = imp.validate().is_ok();
            black_box(ok);
            black_box(cf.evaluate(black_box(&imp)).detachment.fraction)
        })
    });
    let m = ffi::wi_model_closed_form();
    let mut out = 0.0;
    g.bench_function("c_abi_single", |b| {
        b.iter(|| {
            i = (i + 1) & (N - 1);
            unsafe { ffi::wi_detachment_fraction(black_box(m), v[i], a[i], w[i], &mut out) };
            black_box(out)
        })
    });
    g.finish();

    let mut g = c.benchmark_group("closed_form_batch");
    g.throughput(Throughput::Elements(N as u64));
    let mut outv = vec![0.0; N];
    g.bench_function("c_abi_batch_1024", |b| {
        b.iter(|| unsafe {
            ffi::wi_detachment_fraction_batch(m, N, v.as_ptr(), a.as_ptr(), w.as_ptr(), outv.as_mut_ptr());
            black_box(outv[7])
        })
    });
    g.finish();
    unsafe { ffi::wi_model_free(m) };

    // Table model on the paper's grid shape (21 × 9 × 5 nodes). Interpolation cost does not
    // depend on the values, so the synthetic fixture stands in for a DEM table here.
    let table = synthetic_table(Axes::paper_default());
    let path = std::env::temp_dir().join(format!("wallimpact-bench-{}.json", std::process::id()));
    table.write_json(&path).unwrap();
    let tm = TableModel::new(table);
    let mut g = c.benchmark_group("table");
    g.throughput(Throughput::Elements(1));
    g.bench_function("rust_fraction", |b| {
        b.iter(|| {
            i = (i + 1) & (N - 1);
            let imp = Impact { speed_m_s: v[i], angle_rad: a[i], spin_y_rad_s: w[i] };
            black_box(imp.validate().is_ok());
            black_box(tm.fraction(black_box(&imp)).0)
        })
    });
    let cpath = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    let mt = unsafe { ffi::wi_model_from_table(cpath.as_ptr()) };
    assert!(!mt.is_null());
    g.bench_function("c_abi_single", |b| {
        b.iter(|| {
            i = (i + 1) & (N - 1);
            unsafe { ffi::wi_detachment_fraction(black_box(mt), v[i], a[i], w[i], &mut out) };
            black_box(out)
        })
    });
    g.finish();
    let mut g = c.benchmark_group("table_batch");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("c_abi_batch_1024", |b| {
        b.iter(|| unsafe {
            ffi::wi_detachment_fraction_batch(mt, N, v.as_ptr(), a.as_ptr(), w.as_ptr(), outv.as_mut_ptr());
            black_box(outv[7])
        })
    });
    g.finish();
    unsafe { ffi::wi_model_free(mt) };
    let _ = std::fs::remove_file(&path);

    // Rebound and remaining load: a coverage-aware synthetic table (5 slices, the shipped
    // coverage table's nodes), remaining fractions spread over them.
    let mut axes = Axes::paper_default();
    axes.coverage = vec![0.1, 0.25, 0.5, 0.75, 1.0];
    let path = std::env::temp_dir().join(format!("wallimpact-bench-cov-{}.json", std::process::id()));
    synthetic_table(axes).write_json(&path).unwrap();
    let cpath = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    let mc = unsafe { ffi::wi_model_from_table(cpath.as_ptr()) };
    assert!(!mc.is_null());
    let r: Vec<f64> = (0..N).map(|k| 0.1 + 0.9 * ((k * 37) % N) as f64 / N as f64).collect();
    let mut rb = ffi::WiRebound::default();
    let mut g = c.benchmark_group("coverage_table");
    g.throughput(Throughput::Elements(1));
    g.bench_function("c_abi_fraction_remaining", |b| {
        b.iter(|| {
            i = (i + 1) & (N - 1);
            unsafe { ffi::wi_detachment_fraction_remaining(black_box(mc), v[i], a[i], w[i], r[i], &mut out) };
            black_box(out)
        })
    });
    g.bench_function("c_abi_rebound", |b| {
        b.iter(|| {
            i = (i + 1) & (N - 1);
            unsafe { ffi::wi_rebound(black_box(mc), v[i], a[i], w[i], r[i], &mut rb) };
            black_box(rb.velocity_m_s[2])
        })
    });
    g.finish();
    unsafe { ffi::wi_model_free(mc) };
    let _ = std::fs::remove_file(&path);

    let wpath =
        std::ffi::CString::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tables/table1-elastic.weibull.json")).unwrap();
    let mw = unsafe { ffi::wi_model_weibull(wpath.as_ptr()) };
    assert!(!mw.is_null());
    let mut g = c.benchmark_group("weibull");
    g.throughput(Throughput::Elements(1));
    g.bench_function("c_abi_single", |b| {
        b.iter(|| {
            i = (i + 1) & (N - 1);
            unsafe { ffi::wi_detachment_fraction(black_box(mw), v[i], a[i], w[i], &mut out) };
            black_box(out)
        })
    });
    g.finish();
    unsafe { ffi::wi_model_free(mw) };
}

criterion_group!(benches, bench);
criterion_main!(benches);
