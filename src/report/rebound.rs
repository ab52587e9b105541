//! The table's rebound (velocity and spin after the impact) and, on a coverage-aware table,
//! its η at a remaining fraction, against fresh DEM impacts at random points on no grid node.
//! `wallimpact-dem rebound-accuracy` prints it; `docs/accuracy.md` ("Rebound and coverage").

use super::accuracy::{error_stats, ErrorStats};
use crate::batch::{self, Bar, NoStore};
use crate::dem::scene::SplitMix64;
use crate::dem::{self, DemError, ImpactConfig};
use crate::model::table::TableModel;
use crate::model::{DetachmentModel, Impact};
use crate::sweep::dem_runner::{table_impact_config, JobError};
use std::fmt::Write;

/// Why a table's rebound could not be checked against the DEM.
#[derive(Debug, thiserror::Error)]
pub enum ReboundError {
    #[error("{table}: the table has no rebound grids (format 1?)")]
    NoReboundGrids { table: String },
    #[error(transparent)]
    Job(#[from] JobError),
    #[error(transparent)]
    Dem(#[from] DemError),
    #[error("DEM outcome without a velocity ratio")]
    NoVelocityRatio,
}

/// Errors of one table at its random points.
#[derive(Debug, Clone, PartialEq)]
pub struct ReboundErrors {
    pub table: String,
    pub points: usize,
    /// |Δ(v′_z / V)|, |Δ(v′_x / V)| (normal and tangential rebound velocity over impact speed).
    pub normal: ErrorStats,
    pub tangential: ErrorStats,
    /// |Δω′_y| [rad/s].
    pub spin_y: ErrorStats,
    /// |Δη| at the random remaining fraction (coverage-aware tables; else at full load).
    pub eta: ErrorStats,
    /// Mean DEM v′_z / V over the points (for scale).
    pub mean_normal: f64,
    pub coverage_aware: bool,
}

/// `n` uniform random points inside the swept part of the table (speed, angle, w_y and, on a
/// coverage-aware table, the remaining fraction), each simulated with the table's own
/// parameters, wall, DEM settings and every orientation seed (means compared, as stored).
pub fn rebound_errors(
    table: &TableModel,
    name: &str,
    n: usize,
    seed: u64,
    progress: &mut dyn FnMut(&str),
) -> Result<ReboundErrors, ReboundError> {
    let t = table.table();
    if !t.has_rebound() {
        return Err(ReboundError::NoReboundGrids { table: name.to_string() });
    }
    let (s, a, w, c) = (&t.speed_m_s()[1..], &t.angle_rad()[1..], t.spin_y_rad_s(), t.coverage());
    let span = |v: &[f64], u: f64| v[0] + u * (v[v.len() - 1] - v[0]);
    let mut rng = SplitMix64::new(seed);
    let pts: Vec<[f64; 4]> = (0..n)
        .map(|_| {
            let u: [f64; 4] = std::array::from_fn(|_| rng.next_f64());
            [span(s, u[0]), span(a, u[1]), span(w, u[2]), span(c, u[3])]
        })
        .collect();
    // Checked once here; each impact then only sets its point and seed.
    let base = table_impact_config(t, 0.0, 0.0, 0.0, 1.0, 0)?;
    let seeds = t.orientation_seeds().to_vec();
    progress(&format!("rebound-accuracy {name}: {} DEM impacts", n * seeds.len()));
    // Per point: DEM mean of [v'_x/V, v'_z/V, ω'_y, η].
    let point = |k: usize| -> Result<[f64; 4], ReboundError> {
        let p = &pts[k];
        let mut acc = [0.0; 4];
        for &sd in &seeds {
            let cfg = ImpactConfig {
                speed_m_s: p[0],
                angle_rad: p[1],
                spin_y_rad_s: p[2],
                coverage: p[3],
                seed: sd,
                ..base.clone()
            };
            let o = dem::simulate(&cfg)?;
            let u = o.velocity_over_speed.ok_or(ReboundError::NoVelocityRatio)?;
            for (a, x) in acc.iter_mut().zip([u[0], u[2], o.carrier_spin_rad_s[1], o.detached_fraction]) {
                *a += x / seeds.len() as f64;
            }
        }
        Ok(acc)
    };
    let label = format!("rebound-accuracy {name}");
    let bar = Bar { label: &label, unit: "points", total: n, done_before: 0 };
    let jobs: Vec<usize> = (0..n).collect();
    let mut ran = batch::run(&jobs, point, &mut NoStore, Some(bar));
    if let Some((_, e, _)) = ran.first_failure() {
        return Err(e);
    }
    let (mut en, mut et, mut ew, mut ee, mut sum_n) = (vec![], vec![], vec![], vec![], 0.0);
    for (k, p) in pts.iter().enumerate() {
        let d = ran.results[&k];
        let imp = Impact { speed_m_s: p[0], angle_rad: p[1], spin_y_rad_s: p[2] };
        let r = table.rebound_state(&imp, p[3]).expect("checked: the table has rebound grids");
        let e = table.evaluate_remaining(&imp, p[3]);
        et.push((r.velocity_over_speed[0] - d[0]).abs());
        en.push((r.velocity_over_speed[2] - d[1]).abs());
        ew.push((r.spin_rad_s[1] - d[2]).abs());
        ee.push((e.detachment.fraction - d[3]).abs());
        sum_n += d[1];
    }
    Ok(ReboundErrors {
        table: name.to_string(),
        points: n,
        normal: error_stats(&en),
        tangential: error_stats(&et),
        spin_y: error_stats(&ew),
        eta: error_stats(&ee),
        mean_normal: sum_n / n.max(1) as f64,
        coverage_aware: c.len() > 1,
    })
}

pub fn markdown(rows: &[ReboundErrors]) -> String {
    let mut s = String::from(
        "| table | points | mean DEM v′_z/V | \\|Δ v′_z/V\\| mean / p95 / max | \\|Δ v′_x/V\\| mean / p95 / max | \\|Δ ω′_y\\| [rad/s] mean / p95 / max | \\|Δη\\| mean / p95 / max |\n|---|---|---|---|---|---|---|\n",
    );
    let f = |e: &ErrorStats, d: usize| format!("{:.*} / {:.*} / {:.*}", d, e.mean, d, e.p95, d, e.max);
    for r in rows {
        let _ = writeln!(
            s,
            "| {}{} | {} | {:.3} | {} | {} | {} | {} |",
            r.table,
            if r.coverage_aware { " (random remaining fraction)" } else { "" },
            r.points,
            r.mean_normal,
            f(&r.normal, 3),
            f(&r.tangential, 3),
            f(&r.spin_y, 0),
            f(&r.eta, 3)
        );
    }
    s
}
