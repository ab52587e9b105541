//! Time-step stress, a deterministic sample: every 53rd node of the paper's grid of the
//! impact-only tables (`-t2us`: table1 elastic and sticky, tong2015 elastic: 46 of 2400 nodes, speeds, angles and
//! spins all represented), simulated with the table's own parameters, wall, DEM settings and
//! first orientation seed at 0.5×, 1× and 2× the default time-step safety factor, and with its
//! second seed at 1× (η read at t_off + 2 µs). It fails when the step handling breaks (shown
//! in docs/robustness.md against a free-flight step made 3× too large); the whole grid and the
//! statistical time-step rule are `wallimpact-dem dt-study` (docs/dem.md), run when a table is
//! made. `WALLIMPACT_DT_STRESS_STRIDE=1` runs every node here too (≈ 10 min on 2 cores).
//! Checked:
//! - nothing NaN, no error, no run at the time cap (the seed-2 runs excepted: a carrier held
//!   by the sticky wall at 1 m/s, 5° reaches the cap with seed 2, as in the table's sweep);
//! - the 1× run reproduces the table's seed-1 impact, for a table made by this engine
//!   (`dem_settings.engine`; an older engine's table is named and skipped for this check). The table keeps the mean η and the
//!   spread (max − min) over its two seeds, not each seed's value, so seed 1's own value is
//!   mean ∓ ½ spread with the sign unknown; the node is also run once with the second seed at
//!   1×, and the checks are count(seed 1) = 2·mean − count(seed 2) and
//!   |count(seed 1) − count(seed 2)| = spread, exactly (in APIs): seed 1's value as the table
//!   and the other seed's run fix it. (A run on the wrong seed, or an engine that ignored the
//!   seed, passes a check that accepts either seed's value and fails this one.)
//! - at every node, |Δ| = |detached(dt×k) − detached(dt×1)| ≤ S_loc + 1 % of N, k = 0.5, 2, with
//!   S_loc the largest orientation spread (`detached_spread`, max − min over the table's two
//!   seeds) among the node and its neighbours one grid step away in speed and in w_y at the
//!   same angle: the step may change η by no more than the lattice orientation changes it
//!   around that node, plus a counting slack of 1 % of the APIs;
//! - for every table and angle, mean |Δ| ≤ ½ mean spread: on average the step changes η by
//!   less than half what the orientation does.
//!
//! docs/robustness.md has the measured distribution and why these bounds (smallest margins
//! measured on the first: 7.8 APIs for table1, 2.4 for tong2015; worst ratio on the second 0.26). The test prints a summary
//! (distributions, worst nodes, cost) to stderr and writes every impact to
//! `$CARGO_TARGET_TMPDIR/dt_stress.csv`. Developer knobs (never set in CI):
//! `WALLIMPACT_DT_STRESS_STRIDE=k` runs every k-th node only (the per-angle means then need
//! ≥ 10 nodes to be checked); `WALLIMPACT_DT_STRESS_REPLAY=FILE` re-evaluates the checks on such
//! a CSV instead of simulating.

use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;
use wallimpact::dem::{self, DemSettings, ImpactConfig, WallKind};
use wallimpact::model::table::Table;

/// The impact-only variants (η at t_off + 2 µs): the step handling of the impact itself, at a
/// cost the test suite affords (a settled impact costs 5–20× more).
const TABLES: [&str; 3] =
    ["tables/table1-elastic-t2us.json", "tables/table1-sticky-t2us.json", "tables/tong2015-elastic-t2us.json"];
/// Multiples of the default `dt_safety` (0.5): 0.25, 0.5, 1.0 (the largest the engine accepts).
const SCALES: [f64; 3] = [0.5, 1.0, 2.0];
/// Index of the extra run of each node: the table's second orientation seed at dt×1.
const SEED2: usize = 3;
/// A node's runs: seed 1 at dt_safety × SCALES[0..3], then (`SEED2`) seed 2 at dt×1 (a zero
/// `Run` on a one-seed table).
type Runs = [Run; 4];
/// Counting slack of the per-node bound, as a fraction of the APIs (8.8 APIs for table1).
const SLACK_FRACTION: f64 = 0.01;
/// Bound on mean |Δ| / mean orientation spread per table and angle.
const MEAN_RATIO: f64 = 0.5;
/// Every k-th node of the grids (a prime, so that speeds, angles and spins all come round).
const DEFAULT_STRIDE: usize = 53;
/// Fewest nodes of a (table, angle) row for its mean to be checked (a strided run has fewer).
const MIN_NODES_FOR_MEAN: usize = 10;

struct Case {
    table: usize,
    /// Node indices in the table (boundary rows excluded: i_s, i_a ≥ 1).
    node: (usize, usize, usize),
    cfg: ImpactConfig,
    n_api: u32,
    /// The table's mean η over its seeds, in APIs.
    table_mean_apis: f64,
    /// `detached_spread` × N, rounded to whole APIs.
    spread_apis: f64,
    /// The largest spread among the node and its neighbours (speed ± 1 node, w_y ± 1 node, same
    /// angle), in APIs.
    local_spread_apis: f64,
    seeds: usize,
    /// The table's second orientation seed (the `SEED2` run), if it has one.
    seed2: Option<u64>,
}

impl Case {
    /// The per-node bound on |Δ| [APIs].
    fn tolerance(&self) -> f64 {
        self.local_spread_apis + SLACK_FRACTION * self.n_api as f64
    }
}

#[derive(Clone, Copy, Debug)]
struct Run {
    count: u32,
    eta: f64,
    t_off: f64,
    steps: u64,
    wall_s: f64,
}

/// Table `t` was made by this engine (`dem_settings.engine`).
fn same_engine(t: usize) -> bool {
    let tab = Table::load(Path::new(env!("CARGO_MANIFEST_DIR")).join(TABLES[t])).unwrap();
    dem::engine_version_of(tab.dem_settings()) == dem::ENGINE_VERSION
}

fn label(c: &Case) -> String {
    format!(
        "{:<16} {:>2} m/s {:>2.0}° w_y {:>7.0}",
        short(c.table),
        c.cfg.speed_m_s,
        c.cfg.angle_rad.to_degrees(),
        c.cfg.spin_y_rad_s
    )
}

fn short(t: usize) -> &'static str {
    TABLES[t].trim_start_matches("tables/").trim_end_matches(".json")
}

fn cases(stride: usize) -> Vec<Case> {
    let mut out = Vec::new();
    for (k, name) in TABLES.iter().enumerate() {
        let t = Table::load(Path::new(env!("CARGO_MANIFEST_DIR")).join(name)).unwrap_or_else(|e| panic!("{e}"));
        let settings: DemSettings = serde_json::from_value(t.dem_settings().clone()).unwrap();
        let wall: WallKind = t.wall().parse().unwrap();
        let api_count = t.dem_settings().get("api_count").and_then(|v| v.as_u64()).map(|n| n as u32);
        let n_api = api_count.unwrap_or(t.params().api_count);
        let get = |key: &str| t.dem_settings().get(key).and_then(|v| v.as_f64()).unwrap_or(0.0);
        let [ns, na, nw] = t.shape();
        for i_s in 1..ns {
            for i_a in 1..na {
                for i_w in 0..nw {
                    let v = t.values_at(i_s, i_a, i_w).unwrap();
                    let spread = |s: usize, w: usize| t.values_at(s, i_a, w).map_or(0.0, |v| v.detached_spread);
                    let mut local: f64 = 0.0;
                    for s in i_s.saturating_sub(1).max(1)..=i_s + 1 {
                        for w in i_w.saturating_sub(1)..=i_w + 1 {
                            local = local.max(spread(s, w));
                        }
                    }
                    let cfg = ImpactConfig {
                        params: t.params().clone(),
                        speed_m_s: t.speed_m_s()[i_s],
                        angle_rad: t.angle_rad()[i_a],
                        spin_y_rad_s: t.spin_y_rad_s()[i_w],
                        spin_par_rad_s: get("spin_par_rad_s"),
                        spin_per_rad_s: get("spin_per_rad_s"),
                        wall,
                        api_count,
                        // The slice `values_at` reads: the full lattice (1.0) in the shipped tables.
                        coverage: *t.coverage().last().unwrap(),
                        seed: t.orientation_seeds()[0],
                        settings: settings.clone(),
                    };
                    out.push(Case {
                        table: k,
                        node: (i_s, i_a, i_w),
                        cfg,
                        n_api,
                        table_mean_apis: v.detached_fraction * n_api as f64,
                        spread_apis: (v.detached_spread * n_api as f64).round(),
                        local_spread_apis: (local * n_api as f64).round(),
                        seeds: t.orientation_seeds().len(),
                        seed2: t.orientation_seeds().get(1).copied(),
                    });
                }
            }
        }
    }
    out.into_iter().enumerate().filter(|(i, _)| i % stride == 0).map(|(_, c)| c).collect()
}

fn simulate_all(cases: &[Case]) -> (Vec<Runs>, f64) {
    // Most expensive first (0.5× costs twice the default, the seed-2 run as 1×), so the two
    // cores finish together.
    let mut jobs: Vec<(usize, usize)> = (0..4)
        .flat_map(|s| (0..cases.len()).map(move |c| (c, s)))
        .filter(|&(c, s)| s != SEED2 || cases[c].seed2.is_some())
        .collect();
    jobs.sort_by_key(|&(c, s)| ([0, 1, 3, 2][s], cases[c].table == 2, c));
    let clock = Instant::now();
    let results: Vec<((usize, usize), Result<Run, String>)> = jobs
        .par_iter()
        .with_max_len(1)
        .map(|&(c, s)| {
            let mut cfg = cases[c].cfg.clone();
            if s == SEED2 {
                cfg.seed = cases[c].seed2.unwrap();
            } else {
                cfg.settings.dt_safety *= SCALES[s];
            }
            let r = dem::simulate(&cfg).map_err(|e| e.to_string()).and_then(|o| {
                let finite = o.detached_fraction.is_finite()
                    && o.carrier_velocity_m_s.iter().chain(o.carrier_spin_rad_s.iter()).all(|x| x.is_finite())
                    && o.restitution_normal.map_or(true, f64::is_finite)
                    && o.energy_final_j.is_finite();
                if !finite {
                    return Err(format!("non-finite outcome: {o:?}"));
                }
                // The seed-2 run only supplies the other seed's count for check 2: a carrier held
                // by a sticky wall until the cap is what the table's sweep recorded too.
                if o.hit_time_cap && s != SEED2 {
                    return Err("hit the time cap".into());
                }
                Ok(Run {
                    count: o.detached_count,
                    eta: o.detached_fraction,
                    t_off: o.t_off_s.unwrap_or(f64::NAN),
                    steps: o.steps,
                    wall_s: o.wall_time_s,
                })
            });
            ((c, s), r)
        })
        .collect();
    let elapsed = clock.elapsed().as_secs_f64();
    let zero = Run { count: 0, eta: 0.0, t_off: 0.0, steps: 0, wall_s: 0.0 };
    let mut runs = vec![[zero; 4]; cases.len()];
    let mut failures = Vec::new();
    for ((c, s), r) in results {
        match r {
            Ok(run) => runs[c][s] = run,
            Err(e) => failures.push(format!("{} at {}: {e}", label(&cases[c]), run_name(s))),
        }
    }
    assert!(failures.is_empty(), "{} impacts failed:\n{}", failures.len(), failures.join("\n"));
    (runs, elapsed)
}

/// "dt×0.5", "dt×1", "dt×2", "seed 2 at dt×1".
fn run_name(k: usize) -> String {
    if k == SEED2 {
        "seed 2 at dt×1".into()
    } else {
        format!("dt×{}", SCALES[k])
    }
}

/// The CSV's `scale` and `seed` columns of run `k`.
fn run_key(k: usize) -> (f64, u32) {
    if k == SEED2 {
        (1.0, 2)
    } else {
        (SCALES[k], 1)
    }
}

fn csv_path() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("dt_stress.csv")
}

const CSV_HEADER: &str = "table,i_speed,i_angle,i_spin,speed_m_s,angle_deg,spin_y_rad_s,n_api,spread_apis,scale,detached_count,detached_fraction,t_off_s,steps,wall_time_s,seed";

fn write_csv(cases: &[Case], runs: &[Runs]) {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for (c, r) in cases.iter().zip(runs) {
        for (k, run) in r.iter().enumerate() {
            if k == SEED2 && c.seed2.is_none() {
                continue;
            }
            let (scale, seed) = run_key(k);
            s += &format!(
                "{},{},{},{},{},{},{},{},{},{},{},{:e},{:e},{},{:e},{}\n",
                short(c.table),
                c.node.0,
                c.node.1,
                c.node.2,
                c.cfg.speed_m_s,
                c.cfg.angle_rad.to_degrees(),
                c.cfg.spin_y_rad_s,
                c.n_api,
                c.spread_apis,
                scale,
                run.count,
                run.eta,
                run.t_off,
                run.steps,
                run.wall_s,
                seed
            );
        }
    }
    std::fs::write(csv_path(), s).unwrap();
}

fn read_csv(path: &str, cases: &[Case]) -> Vec<Runs> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut map: BTreeMap<(String, usize, usize, usize, String, u32), Run> = BTreeMap::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let p = |i: usize| f[i].parse::<f64>().unwrap();
        let run = Run { count: p(10) as u32, eta: p(11), t_off: p(12), steps: p(13) as u64, wall_s: p(14) };
        let seed = f.get(15).map_or(1, |s| s.parse().unwrap());
        map.insert((f[0].into(), p(1) as usize, p(2) as usize, p(3) as usize, f[9].into(), seed), run);
    }
    cases
        .iter()
        .map(|c| {
            let (a, b, d) = c.node;
            let get = |k: usize| {
                let (scale, seed) = run_key(k);
                *map.get(&(short(c.table).into(), a, b, d, format!("{scale}"), seed))
                    .unwrap_or_else(|| panic!("{path}: no row for {} at {}", label(c), run_name(k)))
            };
            let seed2 = if c.seed2.is_some() {
                get(SEED2)
            } else {
                Run { count: 0, eta: 0.0, t_off: 0.0, steps: 0, wall_s: 0.0 }
            };
            [get(0), get(1), get(2), seed2]
        })
        .collect()
}

/// The value below which `p` of the sorted values lie (nearest rank).
fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[k - 1]
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v
}

fn diff(r: &Runs, k: usize) -> f64 {
    (r[k].count as f64 - r[1].count as f64).abs()
}

/// Angle classes of the summary: grazing (where the reading time t_off + 2 µs is sensitive) and
/// the rest.
const CLASSES: [(&str, f64, f64); 2] = [("5-10°", 0.0, 15.0), ("20-90°", 15.0, 91.0)];

fn in_class(c: &Case, class: usize) -> bool {
    let deg = c.cfg.angle_rad.to_degrees();
    deg >= CLASSES[class].1 && deg < CLASSES[class].2
}

/// One (table, angle) row: Δ at 0.5× and 2× and the orientation spread over its nodes.
struct AngleRow {
    table: usize,
    angle_deg: f64,
    nodes: usize,
    max_diff: [f64; 2],
    mean_diff: [f64; 2],
    max_spread: f64,
    mean_spread: f64,
}

impl AngleRow {
    /// The larger of mean |Δ0.5×| and mean |Δ2×|, over the mean spread.
    fn ratio(&self) -> f64 {
        self.mean_diff[0].max(self.mean_diff[1]) / self.mean_spread
    }
}

fn angle_rows(cases: &[Case], runs: &[Runs]) -> Vec<AngleRow> {
    let mut angles: Vec<f64> = sorted(cases.iter().map(|c| c.cfg.angle_rad.to_degrees().round()).collect());
    angles.dedup();
    let mut rows = Vec::new();
    for t in 0..TABLES.len() {
        for &a in &angles {
            let at: Vec<usize> = (0..cases.len())
                .filter(|&i| cases[i].table == t && cases[i].cfg.angle_rad.to_degrees().round() == a)
                .collect();
            if at.is_empty() {
                continue;
            }
            let n = at.len() as f64;
            let max = |f: &dyn Fn(usize) -> f64| at.iter().map(|&i| f(i)).fold(0.0, f64::max);
            let mean = |f: &dyn Fn(usize) -> f64| at.iter().map(|&i| f(i)).sum::<f64>() / n;
            rows.push(AngleRow {
                table: t,
                angle_deg: a,
                nodes: at.len(),
                max_diff: [max(&|i| diff(&runs[i], 0)), max(&|i| diff(&runs[i], 2))],
                mean_diff: [mean(&|i| diff(&runs[i], 0)), mean(&|i| diff(&runs[i], 2))],
                max_spread: max(&|i| cases[i].spread_apis),
                mean_spread: mean(&|i| cases[i].spread_apis),
            });
        }
    }
    rows
}

/// How far a node stays inside its bound [APIs] (negative: violated).
fn margin(c: &Case, r: &Runs) -> f64 {
    c.tolerance() - diff(r, 0).max(diff(r, 2))
}

/// Every violated check, one message each.
fn violations(cases: &[Case], runs: &[Runs]) -> Vec<String> {
    let mut out = Vec::new();
    for (c, r) in cases.iter().zip(runs) {
        for k in [0, 2] {
            if diff(r, k) > c.tolerance() {
                out.push(format!(
                    "{}: |η(dt×{}) − η(dt×1)| = {} APIs ({} vs {}) exceeds S_loc + {:.0} % N = {:.0} + {:.1}",
                    label(c),
                    SCALES[k],
                    diff(r, k),
                    r[k].count,
                    r[1].count,
                    100.0 * SLACK_FRACTION,
                    c.local_spread_apis,
                    SLACK_FRACTION * c.n_api as f64
                ));
            }
        }
    }
    for row in angle_rows(cases, runs) {
        if row.nodes >= MIN_NODES_FOR_MEAN && (row.ratio().is_nan() || row.ratio() > MEAN_RATIO) {
            out.push(format!(
                "{} at {:.0}°: mean |Δ| {:.2} / {:.2} APIs (dt×0.5 / dt×2) exceeds {MEAN_RATIO} × the mean orientation spread {:.2}",
                short(row.table),
                row.angle_deg,
                row.mean_diff[0],
                row.mean_diff[1],
                row.mean_spread
            ));
        }
    }
    out
}

fn summary(cases: &[Case], runs: &[Runs], elapsed: f64) -> String {
    let mut out = String::new();
    let mut line = |s: String| {
        out += &s;
        out.push('\n');
    };
    line(format!(
        "DEM time-step stress: {} nodes × dt_safety × {SCALES:?}, η read at t_off + 2 µs, seed = the table's first",
        cases.len()
    ));
    line("|Δ| = |detached(dt×k) − detached(dt×1)| in APIs; spread = the table's |seed 1 − seed 2| at the node".into());
    line(format!(
        "{:<17} {:<7} {:<8} {:>5} {:>5} {:>5} {:>5} {:>6} {:>7} {:>6} {:>8}",
        "table", "angles", "compare", "nodes", "max", "p99", "p95", "mean", "signed", "Δ = 0", "Δ>spread"
    ));
    for t in 0..TABLES.len() {
        for (class, (class_name, _, _)) in CLASSES.iter().enumerate() {
            let idx: Vec<usize> =
                (0..cases.len()).filter(|&i| cases[i].table == t && in_class(&cases[i], class)).collect();
            if idx.is_empty() {
                continue;
            }
            let (lo, hi) = (format!("{}×", SCALES[0]), format!("{}×", SCALES[2]));
            for (name, k) in [(lo.as_str(), Some(0)), (hi.as_str(), Some(2)), ("spread", None)] {
                let signed: Vec<f64> = idx
                    .iter()
                    .map(|&i| k.map_or(cases[i].spread_apis, |k| runs[i][k].count as f64 - runs[i][1].count as f64))
                    .collect();
                let over = match k {
                    Some(k) => idx.iter().filter(|&&i| diff(&runs[i], k) > cases[i].spread_apis).count().to_string(),
                    None => "-".into(),
                };
                let n = signed.len() as f64;
                let d = sorted(signed.iter().map(|x| x.abs()).collect());
                line(format!(
                    "{:<17} {:<7} {:<8} {:>5} {:>5} {:>5} {:>5} {:>6.2} {:>7.2} {:>6} {:>8}",
                    short(t),
                    class_name,
                    name,
                    d.len(),
                    d[d.len() - 1],
                    percentile(&d, 0.99),
                    percentile(&d, 0.95),
                    d.iter().sum::<f64>() / n,
                    signed.iter().sum::<f64>() / n,
                    d.iter().filter(|&&x| x == 0.0).count(),
                    over
                ));
            }
        }
        let idx: Vec<usize> = (0..cases.len()).filter(|&i| cases[i].table == t).collect();
        if let Some(&i0) = idx.first() {
            let cpu: Vec<f64> = (0..3).map(|k| idx.iter().map(|&i| runs[i][k].wall_s).sum()).collect();
            let steps: f64 = idx.iter().map(|&i| runs[i][1].steps as f64).sum::<f64>() / idx.len() as f64;
            line(format!(
                "{:<17} N = {} APIs; mean steps at dt×1: {steps:.0}; cpu time at dt×0.5/1/2: {:.0} / {:.0} / {:.0} s",
                short(t),
                cases[i0].n_api,
                cpu[0],
                cpu[1],
                cpu[2]
            ));
        }
    }
    line(format!(
        "{:<17} {:>5} {:>5} {:>9} {:>9} {:>10} {:>9} {:>9} {:>11} {:>7}",
        "per angle",
        "angle",
        "nodes",
        "max|Δ0.5|",
        "max|Δ2|",
        "max spread",
        "mean|Δ0.5|",
        "mean|Δ2|",
        "mean spread",
        "ratio"
    ));
    for row in angle_rows(cases, runs) {
        line(format!(
            "{:<17} {:>4.0}° {:>5} {:>9} {:>9} {:>10} {:>9.2} {:>9.2} {:>11.2} {:>7.3}",
            short(row.table),
            row.angle_deg,
            row.nodes,
            row.max_diff[0],
            row.max_diff[1],
            row.max_spread,
            row.mean_diff[0],
            row.mean_diff[1],
            row.mean_spread,
            row.ratio()
        ));
    }
    let key = |i: usize| diff(&runs[i], 0).max(diff(&runs[i], 2));
    let mut order: Vec<usize> = (0..cases.len()).collect();
    order.sort_by(|&a, &b| key(b).partial_cmp(&key(a)).unwrap().then(a.cmp(&b)));
    line("worst nodes: detached APIs at dt×0.5/1/2, seed spread at the node / around it (S_loc), bound, t_off at dt×0.5/1/2 [µs]".into());
    for &i in order.iter().take(15) {
        let (c, r) = (&cases[i], &runs[i]);
        line(format!(
            "  {}: {:>3} / {:>3} / {:>3}  spread {:>3.0} / {:>3.0}  bound {:>5.1}  t_off {:.3} / {:.3} / {:.3}",
            label(c),
            r[0].count,
            r[1].count,
            r[2].count,
            c.spread_apis,
            c.local_spread_apis,
            c.tolerance(),
            1e6 * r[0].t_off,
            1e6 * r[1].t_off,
            1e6 * r[2].t_off
        ));
    }
    for t in 0..TABLES.len() {
        let idx = (0..cases.len()).filter(|&i| cases[i].table == t);
        if let Some(i) = idx.min_by(|&a, &b| margin(&cases[a], &runs[a]).total_cmp(&margin(&cases[b], &runs[b]))) {
            let c = &cases[i];
            line(format!(
                "smallest margin of the per-node bound: {:.1} APIs at {} (|Δ| {} ≤ S_loc {:.0} + {:.1})",
                margin(c, &runs[i]),
                label(c),
                diff(&runs[i], 0).max(diff(&runs[i], 2)),
                c.local_spread_apis,
                SLACK_FRACTION * c.n_api as f64
            ));
        }
    }
    line(format!(
        "{} impacts in {elapsed:.0} s wall clock on {} threads; per-impact CSV: {}",
        3 * cases.len() + cases.iter().filter(|c| c.seed2.is_some()).count(),
        rayon::current_num_threads(),
        csv_path().display()
    ));
    out
}

#[test]
fn every_paper_case_agrees_at_half_and_double_time_step() {
    let stride: usize =
        std::env::var("WALLIMPACT_DT_STRESS_STRIDE").ok().and_then(|s| s.parse().ok()).unwrap_or(DEFAULT_STRIDE);
    let cases = cases(stride.max(1));
    let (runs, elapsed) = match std::env::var("WALLIMPACT_DT_STRESS_REPLAY") {
        Ok(path) => (read_csv(&path, &cases), 0.0),
        Err(_) => {
            let (runs, elapsed) = simulate_all(&cases);
            write_csv(&cases, &runs);
            (runs, elapsed)
        }
    };

    let report = summary(&cases, &runs, elapsed);
    eprintln!("{report}");

    // The 1× run is the table's seed-1 impact: its count is 2·mean − seed 2's count, and the
    // two seeds are the table's spread apart (a one-seed table's mean is seed 1's value).
    let mut off_seed1 = Vec::new();
    let older: Vec<&str> = (0..TABLES.len()).filter(|&t| !same_engine(t)).map(short).collect();
    if !older.is_empty() {
        eprintln!("OLDER ENGINE: {older:?} were made by an older engine: their seed-1 values are not compared");
    }
    for (c, r) in cases.iter().zip(&runs).filter(|(c, _)| same_engine(c.table)) {
        let (seed1, seed2) = (r[1].count as f64, r[SEED2].count as f64);
        let (want, spread) = match (c.seeds, c.seed2) {
            (1, _) => (c.table_mean_apis, 0.0),
            (2, Some(_)) => (2.0 * c.table_mean_apis - seed2, (seed1 - seed2).abs()),
            _ => panic!("{}: {} orientation seeds; this test knows one or two", label(c), c.seeds),
        };
        if (seed1 - want).abs() > 1e-6 || (spread - c.spread_apis).abs() > 1e-6 {
            off_seed1.push(format!(
                "{}: η(seed 1, 1×) = {seed1} APIs, seed 2 {seed2}: table mean {:.3}, spread {} gives seed 1 = {want:.3}",
                label(c),
                c.table_mean_apis,
                c.spread_apis
            ));
        }
    }
    assert!(
        off_seed1.is_empty(),
        "{} nodes do not reproduce the table's seed-1 value:\n{}",
        off_seed1.len(),
        off_seed1.join("\n")
    );
    let bad = violations(&cases, &runs);
    assert!(bad.is_empty(), "{} time-step checks failed:\n{}", bad.len(), bad.join("\n"));
}
