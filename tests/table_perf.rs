//! Per-call cost of the table model: a measurement, not a timed test (it asserts nothing
//! about time). Run: `cargo test --release --test table_perf -- --ignored --nocapture`
//! (the test profile is opt-level 3 too). The criterion bench is benches/per_call.rs.

use std::time::Instant;
use wallimpact::model::table::synthetic::synthetic_table;
use wallimpact::model::table::{Axes, Bracketing, TableModel};
use wallimpact::model::{DetachmentModel, Impact};

fn inputs(n: usize) -> Vec<Impact> {
    // Spread over and slightly beyond the paper grid, fixed xorshift seed.
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    let mut u = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| Impact {
            speed_m_s: 22.0 * u(),
            angle_rad: std::f64::consts::FRAC_PI_2 * u(),
            spin_y_rad_s: 2.2e5 * (u() - 0.5),
        })
        .collect()
}

#[test]
#[ignore = "measurement; run with --ignored --nocapture"]
fn per_call_cost() {
    let xs = inputs(1 << 12);
    for br in [Bracketing::IndexMap, Bracketing::BinarySearch] {
        let m = TableModel::with_bracketing(synthetic_table(Axes::paper_default()), br);
        let mut best = f64::INFINITY;
        let mut sink = 0.0;
        for _ in 0..500 {
            let t0 = Instant::now();
            for x in &xs {
                let e = m.evaluate(std::hint::black_box(x));
                sink += e.detachment.fraction;
            }
            best = best.min(t0.elapsed().as_secs_f64() / xs.len() as f64);
        }
        std::hint::black_box(sink);
        let mut base = f64::INFINITY;
        for _ in 0..500 {
            let t0 = Instant::now();
            for x in &xs {
                sink += std::hint::black_box(x).speed_m_s;
            }
            base = base.min(t0.elapsed().as_secs_f64() / xs.len() as f64);
        }
        std::hint::black_box(sink);
        println!("loop overhead (reading the input only): {:.2} ns", base * 1e9);
        println!("{br:?}: {:.2} ns per call (best of 500 passes over {} random impacts)", best * 1e9, xs.len());
    }
}
