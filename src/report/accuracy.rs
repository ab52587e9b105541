//! Accuracy of the models against DEM at points that are NOT on a table grid, beside the
//! cost of each model per call (docs/design.md §7: "time per call against error").
//!
//! For each table: reference points (cell midpoints and uniformly random points, from a fixed
//! seed) are simulated with the DEM under exactly the table's own parameters, wall, DEM
//! settings and orientation seeds; every model is evaluated at the same points. DEM results
//! are cached in a JSON-lines file so that a rerun (or a killed run) redoes nothing.

use super::dem_reference::{self, Cache, Job};
use super::error::ReportError;
use crate::dem::scene::SplitMix64;
use crate::dem::ImpactConfig;
use crate::model::closed_form::ClosedForm;
use crate::model::table::{Axes, Generator, Table, TableBuilder, TableMeta, TableModel};
use crate::model::weibull::Weibull;
use crate::model::{DetachmentModel, Impact};
use crate::sweep::dem_runner::table_impact_config;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One off-grid reference impact and its DEM answer (mean over the table's seeds).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Reference {
    pub kind: String,
    pub speed_m_s: f64,
    pub angle_rad: f64,
    pub spin_y_rad_s: f64,
    pub detached_fraction: f64,
}

/// Point placement uses the DEM's own deterministic generator.
struct Rng(SplitMix64);
impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0.next_f64()
    }
    fn index(&mut self, n: usize) -> usize {
        ((self.next_f64() * n as f64) as usize).min(n - 1)
    }
}

/// Off-grid points inside the swept part of a table (boundary rows excluded): `n_mid` cell
/// midpoints (midway between neighbouring nodes on all three axes) and `n_random` uniform
/// points. Deterministic for a seed.
pub fn reference_points(table: &Table, n_mid: usize, n_random: usize, seed: u64) -> Vec<(String, f64, f64, f64)> {
    let (s, a, w) = (table.speed_m_s(), table.angle_rad(), table.spin_y_rad_s());
    // Swept part: skip the speed-0 and angle-0 boundary nodes.
    let (s, a) = (&s[1..], &a[1..]);
    let mut rng = Rng(SplitMix64::new(seed));
    let mid = |v: &[f64], rng: &mut Rng| {
        if v.len() < 2 {
            v[0]
        } else {
            let i = rng.index(v.len() - 1);
            0.5 * (v[i] + v[i + 1])
        }
    };
    let mut pts = Vec::new();
    for _ in 0..n_mid {
        pts.push(("midpoint".to_string(), mid(s, &mut rng), mid(a, &mut rng), mid(w, &mut rng)));
    }
    let span = |v: &[f64], u: f64| v[0] + u * (v[v.len() - 1] - v[0]);
    for _ in 0..n_random {
        let (u1, u2, u3) = (rng.next_f64(), rng.next_f64(), rng.next_f64());
        pts.push(("random".to_string(), span(s, u1), span(a, u2), span(w, u3)));
    }
    pts
}

/// The DEM answer at the points, with the table's own physics; cached in `cache`.
pub fn dem_references(
    table: &Table,
    points: &[(String, f64, f64, f64)],
    cache: &Path,
    progress: bool,
) -> Result<Vec<Reference>, ReportError> {
    // Checked once here; each impact then only sets its point and seed.
    let base = table_impact_config(table, 0.0, 0.0, 0.0, 1.0, 0)?;
    let config = |p: &(String, f64, f64, f64), seed: u64| {
        Ok(ImpactConfig { speed_m_s: p.1, angle_rad: p.2, spin_y_rad_s: p.3, seed, ..base.clone() })
    };
    let reference = |(kind, v, th, w): &(String, f64, f64, f64), eta: f64| Reference {
        kind: kind.clone(),
        speed_m_s: *v,
        angle_rad: *th,
        spin_y_rad_s: *w,
        detached_fraction: eta,
    };
    let job = Job {
        seeds: table.orientation_seeds(),
        config: &config,
        reference: &reference,
        same_point: &|r: &Reference, p: &(String, f64, f64, f64)| r.speed_m_s == p.1,
    };
    let label = format!("accuracy {}", table.source().map(|p| p.display().to_string()).unwrap_or_default());
    let cache = Cache { path: cache, table_checksum: table.checksum() };
    dem_reference::references(&cache, points, &job, progress.then_some(label.as_str()))
}

/// |Δη| statistics of one model over a set of references.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ErrorStats {
    pub n: usize,
    pub mean: f64,
    pub p95: f64,
    pub max: f64,
}

pub fn error_stats(errors: &[f64]) -> ErrorStats {
    if errors.is_empty() {
        return ErrorStats::default();
    }
    let mut e: Vec<f64> = errors.to_vec();
    e.sort_by(|a, b| a.total_cmp(b));
    let p95 = e[((0.95 * (e.len() - 1) as f64).round() as usize).min(e.len() - 1)];
    ErrorStats { n: e.len(), mean: e.iter().sum::<f64>() / e.len() as f64, p95, max: e[e.len() - 1] }
}

/// Median time per call [ns] of `pass`, which makes `calls` calls and returns the sum of
/// their answers (kept, so that nothing is optimised away): 7 timed rounds of enough passes to
/// take a few ms each, after 2 untimed ones (caches, branch predictors, CPU clock). A
/// measurement command, not a test assertion.
pub fn median_ns_per_call(calls: usize, mut pass: impl FnMut() -> f64) -> f64 {
    let reps = (200_000 / calls.max(1)).max(1);
    let mut samples = Vec::new();
    for round in 0..9 {
        let t = std::time::Instant::now();
        let mut acc = 0.0;
        for _ in 0..reps {
            acc += pass();
        }
        std::hint::black_box(acc);
        if round >= 2 {
            samples.push(t.elapsed().as_secs_f64() * 1e9 / (reps * calls) as f64);
        }
    }
    samples.sort_by(|a, b| a.total_cmp(b));
    samples[3]
}

/// Cost per call [ns] of a model over the given impacts, validation included.
pub fn cost_per_call_ns(model: &dyn DetachmentModel, impacts: &[Impact]) -> f64 {
    median_ns_per_call(impacts.len(), || {
        let mut acc = 0.0;
        for i in impacts {
            let i = std::hint::black_box(i);
            if i.validate().is_ok() {
                acc += model.evaluate(i).detachment.fraction;
            }
        }
        acc
    })
}

/// A coarser table: every other swept speed and angle node (the boundary rows and the last
/// node kept), all spin nodes. For measuring what grid density buys.
pub fn coarsen(table: &Table) -> Result<Table, ReportError> {
    let pick = |v: &[f64]| -> Vec<usize> {
        let mut idx = vec![0];
        idx.extend((1..v.len()).filter(|i| (i - 1) % 2 == 0 || *i == v.len() - 1));
        idx
    };
    let (is, ia) = (pick(table.speed_m_s()), pick(table.angle_rad()));
    let nw = table.spin_y_rad_s().len();
    let axes = Axes::new(
        is.iter().map(|&i| table.speed_m_s()[i]).collect(),
        ia.iter().map(|&i| table.angle_rad()[i]).collect(),
        table.spin_y_rad_s().to_vec(),
    );
    let g = table.generator();
    let meta = TableMeta {
        generator: Generator {
            name: g.name.clone(),
            version: g.version.clone(),
            command_line: format!("coarsened from: {}", g.command_line),
        },
        created_utc: table.created_utc().to_string(),
        params: table.params().clone(),
        wall: table.wall().to_string(),
        dem_settings: table.dem_settings().clone(),
        orientation_seeds: table.orientation_seeds().to_vec(),
        notes: Some("every other speed and angle node of the source table".into()),
    };
    let mut b = TableBuilder::new(axes, meta)?;
    for (js, &i_s) in is.iter().enumerate().skip(1) {
        for (ja, &i_a) in ia.iter().enumerate().skip(1) {
            for w in 0..nw {
                let v = table.values_at(i_s, i_a, w).ok_or(ReportError::Coarsen)?;
                b.set(js, ja, w, v)?;
            }
        }
    }
    Ok(b.finish()?)
}

/// One row of the report: a model variant on one table's references.
#[derive(Debug, Clone)]
pub struct Row {
    pub table: String,
    pub model: String,
    pub cost_ns: f64,
    pub low: ErrorStats,
    pub high: ErrorStats,
    pub all: ErrorStats,
}

impl Row {
    /// The row of one model from its (speed [m/s], |Δη|) at every reference, by speed band.
    pub fn from_errors(table: &str, model: &str, cost_ns: f64, errors: &[(f64, f64)]) -> Row {
        let band =
            |f: &dyn Fn(f64) -> bool| error_stats(&errors.iter().filter(|e| f(e.0)).map(|e| e.1).collect::<Vec<_>>());
        Row {
            table: table.to_string(),
            model: model.to_string(),
            cost_ns,
            low: band(&|v| v < BAND_M_S),
            high: band(&|v| v >= BAND_M_S),
            all: band(&|_| true),
        }
    }
}

/// Speed band boundary of the report [m/s] (the closed form claims validity above ~7 m/s).
pub const BAND_M_S: f64 = 7.0;

/// Keep a core busy for ~0.3 s before the first timing, so that the first model timed does
/// not pay for the CPU leaving an idle state (measured: 2× on the first model otherwise).
fn warm_up(model: &dyn DetachmentModel, impacts: &[Impact]) {
    let t = std::time::Instant::now();
    let mut acc = 0.0;
    while t.elapsed().as_secs_f64() < 0.3 {
        for i in impacts {
            acc += model.evaluate(std::hint::black_box(i)).detachment.fraction;
        }
    }
    std::hint::black_box(acc);
}

pub fn evaluate_rows(table_name: &str, refs: &[Reference], variants: &[(String, &dyn DetachmentModel)]) -> Vec<Row> {
    let impacts: Vec<Impact> = refs
        .iter()
        .map(|r| Impact { speed_m_s: r.speed_m_s, angle_rad: r.angle_rad, spin_y_rad_s: r.spin_y_rad_s })
        .collect();
    if let Some((_, m)) = variants.first() {
        warm_up(*m, &impacts);
    }
    variants
        .iter()
        .map(|(name, m)| {
            let err: Vec<(f64, f64)> = refs
                .iter()
                .zip(&impacts)
                .map(|(r, i)| (r.speed_m_s, (m.evaluate(i).detachment.fraction - r.detached_fraction).abs()))
                .collect();
            Row::from_errors(table_name, name, cost_per_call_ns(*m, &impacts), &err)
        })
        .collect()
}

/// Options of the `accuracy` command.
pub struct AccuracyOptions {
    pub tables: Vec<PathBuf>,
    pub midpoints: usize,
    pub random: usize,
    pub seed: u64,
    pub cache: PathBuf,
    pub progress: bool,
}

/// Run everything and return the rows (one per table × model variant).
pub fn run(opts: &AccuracyOptions) -> Result<Vec<Row>, ReportError> {
    let mut rows = Vec::new();
    for path in &opts.tables {
        rows.extend(table_rows(path, (opts.midpoints, opts.random, opts.seed), &[], &[], &opts.cache, opts.progress)?);
    }
    Ok(rows)
}

/// Options of the `cost-vs-error` command.
pub struct CostVsErrorOptions {
    pub tables: Vec<PathBuf>,
    /// Extra table files evaluated on a reference table's points: (reference table, variant).
    pub variants: Vec<(PathBuf, PathBuf)>,
    /// Weibull fit files evaluated on a reference table's points: (reference table, fit file).
    pub weibull: Vec<(PathBuf, PathBuf)>,
    pub random: usize,
    pub seed: u64,
    pub cache: PathBuf,
    pub progress: bool,
}

/// Cost against error on uniformly random points only, so that no variant (a refined table
/// holds the coarse grid's cell midpoints as nodes) is evaluated at its own nodes.
pub fn cost_vs_error(opts: &CostVsErrorOptions) -> Result<Vec<Row>, ReportError> {
    let mut rows = Vec::new();
    for path in &opts.tables {
        // The same placement as `run` with no midpoints: the first random points coincide.
        let (extra, weibull) = (for_table(&opts.variants, path), for_table(&opts.weibull, path));
        rows.extend(table_rows(path, (0, opts.random, opts.seed), &extra, &weibull, &opts.cache, opts.progress)?);
    }
    Ok(rows)
}

/// The Weibull fit beside each reference table (`T.json` → `T.weibull.json`), where there is
/// one: the fits `cost-vs-error` evaluates by default.
pub fn default_weibull_fits(tables: &[PathBuf]) -> Vec<(PathBuf, PathBuf)> {
    tables
        .iter()
        .filter_map(|t| {
            let f = super::fit::fit_path_beside(t);
            f.is_file().then(|| (t.clone(), f))
        })
        .collect()
}

/// The files of (reference, file) pairs whose reference is `table`.
fn for_table<'a>(pairs: &'a [(PathBuf, PathBuf)], table: &Path) -> Vec<&'a Path> {
    pairs.iter().filter(|(r, _)| r == table).map(|(_, f)| f.as_path()).collect()
}

/// One table's rows: DEM references at its (midpoints, random points, seed) placement, then
/// the closed form, the table, the table coarsened ×2, any `extra` tables and any `weibull`
/// fit files (same physics required) evaluated there.
fn table_rows(
    path: &Path,
    (midpoints, random, seed): (usize, usize, u64),
    extra: &[&Path],
    weibull: &[&Path],
    cache: &Path,
    progress: bool,
) -> Result<Vec<Row>, ReportError> {
    let table = Table::load(path)?;
    let file_name = |p: &Path| p.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    let name = file_name(path);
    let refs = dem_references(&table, &reference_points(&table, midpoints, random, seed), cache, progress)?;
    let closed = ClosedForm::new(table.params().clone())?;
    let shape = |t: &Table| {
        let [ns, na, nw] = t.shape();
        format!("{ns}×{na}×{nw} nodes")
    };
    let coarse_table = coarsen(&table)?;
    let mut tables: Vec<(String, TableModel)> = vec![
        (format!("table {name} ({})", shape(&table)), TableModel::new(table.clone())),
        (format!("{name} coarsened ×2 ({})", shape(&coarse_table)), TableModel::new(coarse_table)),
    ];
    for variant in extra {
        let t = Table::load(variant)?;
        if t.params() != table.params() || t.wall() != table.wall() {
            return Err(ReportError::Options(format!(
                "{} has other physics than {}",
                variant.display(),
                path.display()
            )));
        }
        tables.push((format!("table {} ({})", file_name(variant), shape(&t)), TableModel::new(t)));
    }
    let mut fits: Vec<(String, Weibull)> = Vec::new();
    for f in weibull {
        let m = Weibull::load(f)?;
        if m.params() != table.params() || m.wall() != Some(table.wall()) {
            return Err(ReportError::Options(format!(
                "{} is a fit to other physics than {}",
                f.display(),
                path.display()
            )));
        }
        let label = format!("Weibull {} (λ {:.3e}, k {:.3})", file_name(f), m.scale_lambda(), m.shape_k());
        fits.push((label, m));
    }
    let mut variants: Vec<(String, &dyn DetachmentModel)> =
        vec![(format!("closed form ({})", table.params().name), &closed)];
    variants.extend(tables.iter().map(|(n, m)| (n.clone(), m as &dyn DetachmentModel)));
    variants.extend(fits.iter().map(|(n, m)| (n.clone(), m as &dyn DetachmentModel)));
    Ok(evaluate_rows(&name, &refs, &variants))
}

/// Cost per call against mean and maximum |Δη|, one point per model variant and table.
pub fn cost_vs_error_figure(rows: &[Row], base: &Path, source: Vec<String>) -> Result<Vec<PathBuf>, ReportError> {
    use super::figures::plot::{write_both, Line, LineFigure, Marker, Panel, Series};
    use plotters::style::RGBColor;
    let colors = [RGBColor(200, 60, 40), RGBColor(30, 100, 200), RGBColor(40, 150, 70), RGBColor(150, 80, 180)];
    let marker_of = |m: &str| {
        if m.starts_with("closed form") {
            Marker::Triangle
        } else if m.starts_with("Weibull") {
            Marker::Diamond
        } else if m.contains("coarsened") {
            Marker::OpenCircle
        } else if m.contains("refined") {
            Marker::Square
        } else {
            Marker::Circle
        }
    };
    let tables: Vec<String> = rows.iter().fold(Vec::new(), |mut v, r| {
        if !v.contains(&r.table) {
            v.push(r.table.clone());
        }
        v
    });
    let cmax = rows.iter().map(|r| r.cost_ns).fold(0.0, f64::max) * 1.15;
    let panel = |title: &str, y: &dyn Fn(&Row) -> f64, ylab: &str| Panel {
        title: Some(title.to_string()),
        x_label: "cost per call [ns] (validation + evaluation)".into(),
        y_label: ylab.into(),
        x_range: (0.0, cmax.max(1.0)),
        y_range: (1e-3, 1.0),
        log_y: true,
        series: rows
            .iter()
            .map(|r| {
                let c = colors[tables.iter().position(|t| *t == r.table).unwrap_or(0) % colors.len()];
                let kind = if r.model.starts_with("closed form") {
                    "closed form"
                } else if r.model.starts_with("Weibull") {
                    "Weibull fit"
                } else if r.model.contains("coarsened") {
                    "coarse ×2"
                } else if r.model.contains("refined") {
                    "fine ×2"
                } else {
                    "table"
                };
                Series::new(
                    format!("{}: {kind}", r.table.trim_end_matches(".json")),
                    vec![(r.cost_ns, y(r).max(1e-3))],
                    c,
                )
                .line(Line::Solid)
                .marker(marker_of(&r.model))
            })
            .collect(),
    };
    let fig = LineFigure {
        title: "Cost per call against error, every model variant (DEM at random off-grid points)".into(),
        source,
        panels: vec![
            panel("mean |Δη|", &|r| r.all.mean, "mean |η_model − η_DEM|"),
            panel("max |Δη|", &|r| r.all.max, "max |η_model − η_DEM|"),
        ],
        width: 1700,
        height: 650,
        legend_notes: vec![
            "colour: reference table".into(),
            "▲ closed form, ● table (paper grid),".into(),
            "○ every other node, ■ half steps,".into(),
            "◆ Weibull fit to the table".into(),
        ],
    };
    Ok(write_both(&fig, base)?)
}

/// The rows as a markdown table.
pub fn markdown(rows: &[Row]) -> String {
    let mut s = String::from(
        "| table (DEM reference) | model | cost/call [ns] | n | mean abs err, v < 7 m/s | max, v < 7 | mean, v ≥ 7 m/s | max, v ≥ 7 | mean (all) | p95 (all) | max (all) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {:.1} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |\n",
            r.table,
            r.model,
            r.cost_ns,
            r.all.n,
            r.low.mean,
            r.low.max,
            r.high.mean,
            r.high.max,
            r.all.mean,
            r.all.p95,
            r.all.max
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::table::synthetic::synthetic_table;

    #[test]
    fn points_are_off_grid_and_deterministic() {
        let t = synthetic_table(Axes::paper_default());
        let p = reference_points(&t, 20, 20, 3);
        assert_eq!(p, reference_points(&t, 20, 20, 3));
        for (_, v, a, w) in &p {
            let on = |x: f64, ax: &[f64]| ax.iter().any(|n| (n - x).abs() < 1e-9);
            assert!(!(on(*v, t.speed_m_s()) && on(*a, t.angle_rad()) && on(*w, t.spin_y_rad_s())), "{v} {a} {w}");
            assert!((1.0..=20.0).contains(v) && *a >= 5f64.to_radians() - 1e-12);
        }
    }

    #[test]
    fn stats_and_coarsening() {
        let s = error_stats(&[0.1, 0.3, 0.2]);
        assert!((s.mean - 0.2).abs() < 1e-15 && s.max == 0.3 && s.n == 3);
        let t = synthetic_table(Axes::paper_default());
        let c = coarsen(&t).unwrap();
        assert_eq!(c.speed_m_s(), &[0.0, 1.0, 3.0, 5.0, 7.0, 9.0, 11.0, 13.0, 15.0, 17.0, 19.0, 20.0]);
        // Coarse nodes carry the source's values exactly.
        assert_eq!(c.values_at(2, 1, 0), t.values_at(3, 1, 0));
    }
}
