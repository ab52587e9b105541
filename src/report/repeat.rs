//! Repeated impacts: the remaining API fraction of a carrier after k wall impacts at fixed
//! conditions, from a coverage-aware table (each impact answered for the load left by the
//! previous ones) against a direct DEM of k successive impacts of one agglomerate
//! ([`crate::dem::repeat_impacts`]), with and without tumbling between impacts.
//! `wallimpact-dem repeat-compare` prints it; `docs/repeated-impacts.md` shows it.

use super::figures::plot::{Line, LineFigure, Marker, Panel, Series};
use super::ReportError;
use crate::dem::{self, ImpactConfig, RepeatOptions};
use crate::model::table::TableModel;
use crate::model::{DetachmentModel, Impact};
use crate::sweep::dem_runner::{table_impact_config, JobError};
use plotters::style::RGBColor;
use std::fmt::Write;

/// One fixed impact condition of a series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepeatCase {
    pub speed_m_s: f64,
    pub angle_rad: f64,
    pub spin_y_rad_s: f64,
}

/// Remaining fraction of the original load after impact k = 0..=K by each method.
#[derive(Debug, Clone, PartialEq)]
pub struct RepeatRow {
    pub case: RepeatCase,
    /// DEM, tumbling between impacts: mean over seeds, and each seed.
    pub dem_tumbling: Vec<f64>,
    pub dem_tumbling_seeds: Vec<Vec<f64>>,
    /// DEM, same face to the wall every time: mean over seeds.
    pub dem_same_face: Vec<f64>,
    /// Coverage-aware table: r_k = r_(k−1) (1 − η(r_(k−1))).
    pub table_coverage: Vec<f64>,
    /// The table's full-load slice alone: r_k = (1 − η(1))^k.
    pub table_full_load: Vec<f64>,
    /// Whether the coverage table had to clamp (remaining below its lowest slice).
    pub table_clamped: Vec<bool>,
}

/// The DEM configuration a table was made with, at one condition.
fn config_of(table: &TableModel, case: &RepeatCase, seed: u64) -> Result<ImpactConfig, JobError> {
    table_impact_config(table.table(), case.speed_m_s, case.angle_rad, case.spin_y_rad_s, 1.0, seed)
}

/// The table's chain of remaining fractions, k = 0..=K.
fn table_chain(table: &TableModel, case: &RepeatCase, impacts: u32, aware: bool) -> (Vec<f64>, Vec<bool>) {
    let imp = Impact { speed_m_s: case.speed_m_s, angle_rad: case.angle_rad, spin_y_rad_s: case.spin_y_rad_s };
    let (mut r, mut out, mut clamped) = (1.0, vec![1.0], vec![false]);
    for _ in 0..impacts {
        let e = if aware { table.evaluate_remaining(&imp, r) } else { table.evaluate(&imp) };
        r *= 1.0 - e.detachment.fraction;
        out.push(r);
        clamped.push(aware && e.clamped);
    }
    (out, clamped)
}

/// Run the DEM series and the table chains for every case. `progress` gets one line per
/// DEM series.
pub fn compare(
    table: &TableModel,
    cases: &[RepeatCase],
    impacts: u32,
    seeds: &[u64],
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<RepeatRow>, ReportError> {
    if seeds.is_empty() {
        return Err(ReportError::Options("give at least one seed".into()));
    }
    let mut rows = Vec::new();
    for case in cases {
        let mut series = [Vec::new(), Vec::new()];
        for (m, reorient) in [true, false].into_iter().enumerate() {
            for &seed in seeds {
                let cfg = config_of(table, case, seed)?;
                let opts = RepeatOptions { impacts, reorient };
                let run = dem::repeat_impacts(&cfg, &opts, &mut |_| {})?;
                let mut rem = vec![1.0];
                rem.extend(run.iter().map(|r| r.remaining_fraction.unwrap_or(0.0)));
                progress(&format!(
                    "repeat-compare: {} m/s {:.0}° w_y {}: seed {seed}, {}: remaining {:.3} after {impacts}",
                    case.speed_m_s,
                    case.angle_rad.to_degrees(),
                    case.spin_y_rad_s,
                    if reorient { "tumbling" } else { "same face" },
                    rem[impacts as usize]
                ));
                series[m].push(rem);
            }
        }
        let mean = |s: &[Vec<f64>]| -> Vec<f64> {
            (0..=impacts as usize).map(|k| s.iter().map(|v| v[k]).sum::<f64>() / s.len() as f64).collect()
        };
        let (table_coverage, table_clamped) = table_chain(table, case, impacts, true);
        let (table_full_load, _) = table_chain(table, case, impacts, false);
        let [tumbling, same_face] = series;
        rows.push(RepeatRow {
            case: *case,
            dem_tumbling: mean(&tumbling),
            dem_same_face: mean(&same_face),
            dem_tumbling_seeds: tumbling,
            table_coverage,
            table_full_load,
            table_clamped,
        });
    }
    Ok(rows)
}

/// Markdown: one table per case, k against the remaining fraction by each method.
pub fn markdown(rows: &[RepeatRow], table_name: &str) -> String {
    let mut s = String::new();
    for r in rows {
        let c = &r.case;
        let _ = writeln!(
            s,
            "\n**{} m/s, {:.0}°, w_y = {} rad/s** — remaining fraction of the original API load after k impacts\n",
            c.speed_m_s,
            c.angle_rad.to_degrees(),
            c.spin_y_rad_s
        );
        let _ = writeln!(
            s,
            "| k | DEM, tumbling (mean; per seed) | DEM, same face | table `{table_name}`, coverage-aware | same table, full-load slice only |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|");
        for k in 0..r.dem_tumbling.len() {
            let seeds: Vec<String> = r.dem_tumbling_seeds.iter().map(|v| format!("{:.3}", v[k])).collect();
            let _ = writeln!(
                s,
                "| {k} | {:.3} ({}) | {:.3} | {:.3}{} | {:.3} |",
                r.dem_tumbling[k],
                seeds.join(" / "),
                r.dem_same_face[k],
                r.table_coverage[k],
                if r.table_clamped[k] { " (clamped)" } else { "" },
                r.table_full_load[k]
            );
        }
    }
    s
}

/// The figure: remaining fraction against impact count, one panel per case.
pub fn figure(rows: &[RepeatRow], source: Vec<String>) -> LineFigure {
    let k_max = rows.first().map_or(1, |r| r.dem_tumbling.len() - 1) as f64;
    let pts = |v: &[f64]| v.iter().enumerate().map(|(k, &y)| (k as f64, y)).collect::<Vec<_>>();
    let panels = rows
        .iter()
        .map(|r| Panel {
            title: Some(format!(
                "{} m/s, {:.0}°, w_y = {} rad/s",
                r.case.speed_m_s,
                r.case.angle_rad.to_degrees(),
                r.case.spin_y_rad_s
            )),
            x_label: "impact k".into(),
            y_label: "remaining API fraction [-]".into(),
            x_range: (0.0, k_max),
            y_range: (0.0, 1.0),
            log_y: false,
            series: vec![
                Series::new("DEM, tumbling", pts(&r.dem_tumbling), RGBColor(200, 30, 30)),
                Series::new("DEM, same face", pts(&r.dem_same_face), RGBColor(230, 140, 20))
                    .line(Line::Dashed)
                    .marker(Marker::Triangle),
                Series::new("coverage table", pts(&r.table_coverage), RGBColor(30, 80, 200)).marker(Marker::Square),
                Series::new("full-load table", pts(&r.table_full_load), RGBColor(120, 120, 120))
                    .line(Line::Dashed)
                    .marker(Marker::OpenCircle),
            ],
        })
        .collect();
    LineFigure {
        title: "Repeated wall impacts at fixed conditions: remaining API load".into(),
        source,
        panels,
        width: 1800,
        height: 700,
        legend_notes: vec!["DEM: mean over seeds".into(), "full-load table:".into(), "  same η every impact".into()],
    }
}
