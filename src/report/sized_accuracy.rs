//! Accuracy of the sized tables (carrier-diameter axis, docs/design.md §8) against fresh DEM
//! at random off-grid points (d, v, θ, w_y), and their cost per `evaluate_sized` call.
//!
//! Each reference impact uses exactly the table's physics at that diameter:
//! `params.with_carrier_diameter(d)` of the table's reference params, its wall, DEM settings
//! and orientation seeds (the mean over the seeds is the reference, as in the table). DEM
//! results are cached in a JSON-lines file keyed by the table's checksum.

use super::accuracy::{median_ns_per_call, Row};
use super::dem_reference::{self, Cache, Job};
use super::error::ReportError;
use crate::dem::scene::SplitMix64;
use crate::dem::{DemSettings, ImpactConfig};
use crate::model::table::{SizedTable, SizedTableModel};
use crate::model::{DetachmentModel, Impact};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One off-grid reference: the point and its DEM η (mean over the table's seeds).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SizedReference {
    pub carrier_diameter_m: f64,
    pub speed_m_s: f64,
    pub angle_rad: f64,
    pub spin_y_rad_s: f64,
    pub detached_fraction: f64,
}

/// Uniformly random points in the swept box of a sized table: diameter over its axis, speed
/// and angle over the swept nodes (boundary rows excluded), w_y over the spin axis.
/// Deterministic for a seed. Returns (d [m], v [m/s], θ [rad], w_y [rad/s]).
pub fn sized_points(table: &SizedTable, n: usize, seed: u64) -> Vec<(f64, f64, f64, f64)> {
    let s = table.slices().remove(0);
    let (v, a, w) = (&s.speed_m_s()[1..], &s.angle_rad()[1..], s.spin_y_rad_s());
    let d = table.carrier_diameter_m();
    let mut rng = SplitMix64::new(seed);
    let span = |x: &[f64], u: f64| x[0] + u * (x[x.len() - 1] - x[0]);
    (0..n)
        .map(|_| {
            let u: [f64; 4] = std::array::from_fn(|_| rng.next_f64());
            (span(&d, u[0]), span(v, u[1]), span(a, u[2]), span(w, u[3]))
        })
        .collect()
}

/// The DEM impact of a sized table at diameter `d` (its wall, settings, fixed w_par / w_per).
fn impact_config(table: &SizedTable, d: f64, v: f64, th: f64, w: f64, seed: u64) -> Result<ImpactConfig, ReportError> {
    let extra = table.dem_settings();
    let settings: DemSettings = serde_json::from_value(extra.clone())
        .map_err(|source| crate::sweep::JobError::Settings { whose: "the table's", source })?;
    let get = |key: &str| extra.get(key).and_then(|x| x.as_f64()).unwrap_or(0.0);
    Ok(ImpactConfig {
        params: table.params().with_carrier_diameter(d)?,
        speed_m_s: v,
        angle_rad: th,
        spin_y_rad_s: w,
        spin_par_rad_s: get("spin_par_rad_s"),
        spin_per_rad_s: get("spin_per_rad_s"),
        wall: table.wall().parse()?,
        api_count: None,
        coverage: 1.0,
        seed,
        settings,
    })
}

/// The DEM answers at the points, cached in `cache` (a rerun or a killed run redoes nothing).
pub fn sized_references(
    table: &SizedTable,
    points: &[(f64, f64, f64, f64)],
    cache: &Path,
    progress: bool,
) -> Result<Vec<SizedReference>, ReportError> {
    // Checked once here, at the reference diameter: a table the DEM cannot rerun fails early.
    impact_config(table, table.params().carrier.diameter_m, 1.0, 0.5, 0.0, 0)?;
    let config = |&(d, v, th, w): &(f64, f64, f64, f64), seed: u64| impact_config(table, d, v, th, w, seed);
    let reference = |&(d, v, th, w): &(f64, f64, f64, f64), eta: f64| SizedReference {
        carrier_diameter_m: d,
        speed_m_s: v,
        angle_rad: th,
        spin_y_rad_s: w,
        detached_fraction: eta,
    };
    let job = Job {
        seeds: table.orientation_seeds(),
        config: &config,
        reference: &reference,
        same_point: &|r: &SizedReference, p: &(f64, f64, f64, f64)| r.carrier_diameter_m == p.0 && r.speed_m_s == p.1,
    };
    let cache = Cache { path: cache, table_checksum: table.checksum() };
    dem_reference::references(&cache, points, &job, progress.then_some("sized accuracy"))
}

/// Cost per `evaluate_sized` call [ns] (median as in [`median_ns_per_call`]; the criterion
/// bench `benches/sized_call.rs` is the reference).
pub fn sized_cost_per_call_ns(model: &dyn DetachmentModel, calls: &[(Impact, f64)]) -> f64 {
    median_ns_per_call(calls.len(), || {
        let mut acc = 0.0;
        for (i, d) in calls {
            let (i, d) = std::hint::black_box((i, *d));
            acc += model.evaluate_sized(i, 1.0, d).0.detachment.fraction;
        }
        acc
    })
}

/// Options of `accuracy --sized`.
pub struct SizedAccuracyOptions {
    pub tables: Vec<PathBuf>,
    pub random: usize,
    pub seed: u64,
    pub cache: PathBuf,
    pub progress: bool,
}

/// Rows per sized table: the sized model (`evaluate_sized` at the point's diameter) and, for
/// scale, the same table answering every carrier at its reference diameter (size ignored).
/// The speed bands of [`Row`] are v < 7 m/s and v ≥ 7 m/s, as in `accuracy`.
pub fn run(opts: &SizedAccuracyOptions) -> Result<Vec<Row>, ReportError> {
    let mut rows = Vec::new();
    for path in &opts.tables {
        let table = SizedTable::load(path)?;
        let points = sized_points(&table, opts.random, opts.seed);
        let refs = sized_references(&table, &points, &opts.cache, opts.progress)?;
        let model = SizedTableModel::new(table.clone());
        let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into());
        let calls: Vec<(Impact, f64)> = refs
            .iter()
            .map(|r| {
                (
                    Impact { speed_m_s: r.speed_m_s, angle_rad: r.angle_rad, spin_y_rad_s: r.spin_y_rad_s },
                    r.carrier_diameter_m,
                )
            })
            .collect();
        let d_ref = table.params().carrier.diameter_m;
        let um = |d: f64| (d * 1e9).round() / 1e3;
        let nodes: Vec<String> = table.carrier_diameter_m().iter().map(|&d| format!("{}", um(d))).collect();
        for (label, at_ref) in [
            (format!("sized table, diameters {} µm (evaluate_sized)", nodes.join("/")), false),
            (format!("same table, size ignored (every carrier at {} µm)", um(d_ref)), true),
        ] {
            let err: Vec<(f64, f64)> = refs
                .iter()
                .zip(&calls)
                .map(|(r, (i, d))| {
                    let eta =
                        if at_ref { model.evaluate_sized(i, 1.0, d_ref).0 } else { model.evaluate_sized(i, 1.0, *d).0 };
                    (r.speed_m_s, (eta.detachment.fraction - r.detached_fraction).abs())
                })
                .collect();
            let cost_calls: Vec<(Impact, f64)> =
                if at_ref { calls.iter().map(|(i, _)| (*i, d_ref)).collect() } else { calls.clone() };
            rows.push(Row::from_errors(&name, &label, sized_cost_per_call_ns(&model, &cost_calls), &err));
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::table::synthetic::synthetic_sized_table;
    use crate::model::table::Axes;

    #[test]
    fn points_fill_the_swept_box_and_are_deterministic() {
        let t = synthetic_sized_table(Axes::paper_default(), &[50e-6, 100e-6, 200e-6]);
        let p = sized_points(&t, 200, 5);
        assert_eq!(p, sized_points(&t, 200, 5));
        for &(d, v, a, w) in &p {
            assert!((50e-6..=200e-6).contains(&d) && (1.0..=20.0).contains(&v));
            assert!(a >= 5f64.to_radians() - 1e-12 && a <= std::f64::consts::FRAC_PI_2 && w.abs() <= 1e5);
        }
        assert!(p.iter().any(|x| x.0 < 100e-6) && p.iter().any(|x| x.0 > 150e-6));
        // A synthetic table has no DEM wall: the reference impacts refuse it, naming the wall.
        assert!(impact_config(&t, 60e-6, 5.0, 0.5, 0.0, 1).unwrap_err().to_string().contains("synthetic"));
    }
}
