//! Does `ndarray` keep the table call's cost? The same trilinear lookup of η in
//! tables/table1-elastic.json (21 × 9 × 5 nodes, full-load slice) once from a flat `Vec<f64>`
//! with precomputed strides (the library's layout, `src/model/table/interp.rs`) and once from an
//! `ndarray::Array3<f64>` indexed `a[[i, j, k]]`. Both use one bracketing (a copy of the
//! library's: clamp, uniform-cell index map, one compare, no branch on the input) and one lerp
//! order (spin innermost, speed outermost), and must give the same η to the bit; the library's
//! own `TableModel::fraction` runs beside them as the reference.
//!
//! Timing: `cargo bench --bench ndarray_grid`. Instructions per call without criterion:
//!   cargo bench --no-run --bench ndarray_grid   # prints the executable's path, EXE
//!   valgrind --tool=callgrind --callgrind-out-file=/dev/null '--toggle-collect=*Grids*flat_eta*' \
//!       EXE --calls flat 100000
//! counts the instructions inside the lookup only; divide by 101 024 (the 1024 checked at setup
//! and the 100 000). `ndarray` with `*Grids*ndarray_eta*`, `library` with
//! `*TableModel*fraction*` give the other two.

use criterion::{black_box, criterion_group, Criterion, Throughput};
use ndarray::Array3;
use wallimpact::model::table::{Table, TableModel};
use wallimpact::model::{DetachmentModel, Impact};

mod common;
use common::{impacts, Impacts, N};

/// x limited to [lo, hi] by selects (`maxsd`/`minsd`).
#[inline(always)]
fn clamp_to(x: f64, lo: f64, hi: f64) -> f64 {
    let x = if x < lo { lo } else { x };
    if x > hi {
        hi
    } else {
        x
    }
}

/// One axis bracketed as the library brackets it: a uniform-cell index map whose cell records
/// the lowest interval it can hold, one compare with the next node for the one above; the top
/// node has an interval of its own (inverse 0, no upper node), so an input on a node is at t = 0.
struct Axis {
    lo: f64,
    hi: f64,
    x0: Vec<f64>,
    inv_dx: Vec<f64>,
    /// 1 where the interval has an upper node, 0 on the top node's own.
    up: Vec<usize>,
    map_next: Vec<f64>,
    map_i: Vec<usize>,
    inv_map: f64,
}

/// Where an input lies: lower node, 0/1 to the upper one, weight of the upper one.
#[derive(Clone, Copy)]
struct Located {
    i: usize,
    up: usize,
    t: f64,
}

impl Axis {
    fn new(nodes: &[f64]) -> Axis {
        let n = nodes.len();
        assert!(n >= 2, "the bench's axes have at least two nodes");
        let (lo, hi) = (nodes[0], nodes[n - 1]);
        let last = n - 2;
        let x0 = nodes.to_vec();
        let inv_dx = (0..n).map(|i| nodes.get(i + 1).map_or(0.0, |x1| 1.0 / (x1 - nodes[i]))).collect();
        let up = (0..n).map(|i| usize::from(i + 1 < n)).collect();
        let h = (hi - lo) / (n - 1) as f64;
        let cells: Vec<usize> = if nodes.windows(2).all(|w| ((w[1] - w[0]) - h).abs() <= 1e-12 * h) {
            (0..=last + 1).map(|c| c.min(last)).collect()
        } else {
            let min_gap = nodes.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
            let m = (2.0 * (hi - lo) / min_gap).ceil() as usize;
            let w = (hi - lo) / m as f64;
            (0..=m)
                .map(|c| {
                    let probe = (lo + (c as f64 - 0.25) * w).max(lo);
                    nodes.partition_point(|&v| v <= probe).saturating_sub(1).min(last)
                })
                .collect()
        };
        let inv_map = (cells.len() - 1) as f64 / (hi - lo);
        Axis { lo, hi, x0, inv_dx, up, map_next: cells.iter().map(|&i| nodes[i + 1]).collect(), map_i: cells, inv_map }
    }

    #[inline(always)]
    fn locate(&self, x: f64) -> Located {
        let x = clamp_to(x, self.lo, self.hi);
        let c = ((x - self.lo) * self.inv_map) as u32 as usize;
        let i = self.map_i[c] + (x >= self.map_next[c]) as usize;
        Located { i, up: self.up[i], t: clamp_to((x - self.x0[i]) * self.inv_dx[i], 0.0, 1.0) }
    }
}

#[inline(always)]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + t * (b - a)
}

/// η of the full-load slice on both layouts, with the axes' brackets shared.
struct Grids {
    axes: [Axis; 3],
    flat: Vec<f64>,
    /// Strides of speed and angle in `flat` (spin is innermost, stride 1).
    stride_s: usize,
    stride_a: usize,
    array: Array3<f64>,
}

impl Grids {
    fn new(t: &Table) -> Grids {
        let [ns, na, nw] = t.shape();
        let mut flat = Vec::with_capacity(ns * na * nw);
        for is in 0..ns {
            for ia in 0..na {
                for iw in 0..nw {
                    flat.push(t.values_at(is, ia, iw).unwrap().detached_fraction);
                }
            }
        }
        let array = Array3::from_shape_vec((ns, na, nw), flat.clone()).unwrap();
        Grids {
            axes: [Axis::new(t.speed_m_s()), Axis::new(t.angle_rad()), Axis::new(t.spin_y_rad_s())],
            flat,
            stride_s: na * nw,
            stride_a: nw,
            array,
        }
    }

    #[inline(always)]
    fn locate(&self, v: f64, a: f64, w: f64) -> [Located; 3] {
        [self.axes[0].locate(v), self.axes[1].locate(a), self.axes[2].locate(w)]
    }

    /// One base offset, 8 corners at fixed offsets from it.
    #[inline(never)]
    fn flat_eta(&self, v: f64, a: f64, w: f64) -> f64 {
        let [s, an, sp] = self.locate(v, a, w);
        let g = &self.flat;
        let b = s.i * self.stride_s + an.i * self.stride_a + sp.i;
        let (ds, da, dw) = (s.up * self.stride_s, an.up * self.stride_a, sp.up);
        let a0 = lerp(lerp(g[b], g[b + dw], sp.t), lerp(g[b + da], g[b + da + dw], sp.t), an.t);
        let a1 = lerp(lerp(g[b + ds], g[b + ds + dw], sp.t), lerp(g[b + ds + da], g[b + ds + da + dw], sp.t), an.t);
        lerp(a0, a1, s.t)
    }

    /// The same 8 corners through `Array3` indexing (each `[[i, j, k]]` computes its own
    /// offset and checks its own bounds).
    #[inline(never)]
    fn ndarray_eta(&self, v: f64, a: f64, w: f64) -> f64 {
        let [s, an, sp] = self.locate(v, a, w);
        let g = &self.array;
        let (i0, j0, k0) = (s.i, an.i, sp.i);
        let (i1, j1, k1) = (i0 + s.up, j0 + an.up, k0 + sp.up);
        let a0 = lerp(lerp(g[[i0, j0, k0]], g[[i0, j0, k1]], sp.t), lerp(g[[i0, j1, k0]], g[[i0, j1, k1]], sp.t), an.t);
        let a1 = lerp(lerp(g[[i1, j0, k0]], g[[i1, j0, k1]], sp.t), lerp(g[[i1, j1, k0]], g[[i1, j1, k1]], sp.t), an.t);
        lerp(a0, a1, s.t)
    }
}

fn setup() -> (Grids, TableModel, Impacts) {
    let table = Table::load(concat!(env!("CARGO_MANIFEST_DIR"), "/tables/table1-elastic.json")).unwrap();
    let grids = Grids::new(&table);
    let model = TableModel::new(table);
    let (v, a, w) = impacts();
    // Same numbers or the comparison means nothing: both layouts to the bit, and the library's
    // call (its own bracketing and lerps) to rounding.
    for i in 0..N {
        let (f, n) = (grids.flat_eta(v[i], a[i], w[i]), grids.ndarray_eta(v[i], a[i], w[i]));
        assert_eq!(f.to_bits(), n.to_bits(), "impact {i}: flat {f}, ndarray {n}");
        let lib = model.fraction(&Impact { speed_m_s: v[i], angle_rad: a[i], spin_y_rad_s: w[i] }).0;
        assert!((f - lib).abs() <= 1e-12, "impact {i}: bench {f}, library {lib}");
    }
    (grids, model, (v, a, w))
}

fn bench(c: &mut Criterion) {
    let (grids, model, (v, a, w)) = setup();
    let mut g = c.benchmark_group("ndarray_grid");
    g.throughput(Throughput::Elements(1));
    let mut i = 0usize;
    g.bench_function("flat_strides", |b| {
        b.iter(|| {
            i = (i + 1) & (N - 1);
            black_box(grids.flat_eta(black_box(v[i]), a[i], w[i]))
        })
    });
    g.bench_function("ndarray_array3", |b| {
        b.iter(|| {
            i = (i + 1) & (N - 1);
            black_box(grids.ndarray_eta(black_box(v[i]), a[i], w[i]))
        })
    });
    g.bench_function("library_table_fraction", |b| {
        b.iter(|| {
            i = (i + 1) & (N - 1);
            let imp = Impact { speed_m_s: v[i], angle_rad: a[i], spin_y_rad_s: w[i] };
            black_box(model.fraction(black_box(&imp)).0)
        })
    });
    g.finish();
}

/// `--calls flat|ndarray|library COUNT`: COUNT calls and nothing else (for callgrind).
fn count_calls(kind: &str, count: usize) {
    let (grids, model, (v, a, w)) = setup();
    let mut sum = 0.0;
    for n in 0..count {
        let i = n & (N - 1);
        let (v, a, w) = (black_box(v[i]), a[i], w[i]);
        sum += match kind {
            "flat" => grids.flat_eta(v, a, w),
            "ndarray" => grids.ndarray_eta(v, a, w),
            "library" => model.fraction(&Impact { speed_m_s: v, angle_rad: a, spin_y_rad_s: w }).0,
            _ => panic!("--calls takes flat, ndarray or library, not `{kind}`"),
        };
    }
    println!("{kind}: {count} calls, sum of η {sum}");
}

criterion_group!(benches, bench);

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(p) = args.iter().position(|s| s == "--calls") {
        let kind = args.get(p + 1).expect("--calls KIND COUNT");
        let count = args.get(p + 2).and_then(|s| s.parse().ok()).expect("--calls KIND COUNT (an integer)");
        count_calls(kind, count);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
