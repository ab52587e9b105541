//! Repeated impacts: the remaining API fraction of a carrier after k wall impacts at fixed
//! conditions, from a coverage-aware table (each impact answered for the load left by the
//! previous ones) against a direct DEM of k successive impacts of one agglomerate
//! ([`crate::dem::repeat_impacts`]), with and without tumbling between impacts.
//! `wallimpact-dem repeat-compare` prints it; `docs/repeated-impacts.md` shows it.

use super::figures::plot::{Line, LineFigure, Marker, Panel, Series};
use super::ReportError;
use crate::dem::{self, ImpactConfig};
use crate::model::table::{HistoryTableModel, TableModel};
use crate::model::{DetachmentModel, Impact};
use crate::sweep::dem_runner::table_impact_config;
use plotters::style::RGBColor;
use rayon::prelude::*;
use std::fmt::Write;

/// One impact condition of a series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepeatCase {
    pub speed_m_s: f64,
    pub angle_rad: f64,
    pub spin_y_rad_s: f64,
}

impl RepeatCase {
    fn impact(&self) -> Impact {
        Impact { speed_m_s: self.speed_m_s, angle_rad: self.angle_rad, spin_y_rad_s: self.spin_y_rad_s }
    }
    /// "10 m/s 45° w_y 0".
    pub fn label(&self) -> String {
        format!("{} m/s {:.0}° w_y {}", self.speed_m_s, self.angle_rad.to_degrees(), self.spin_y_rad_s)
    }
}

/// Remaining fraction of the original load after impact k = 0..=K by each method.
#[derive(Debug, Clone, PartialEq)]
pub struct RepeatRow {
    /// The conditions of impacts 1..=K.
    pub sequence: Vec<RepeatCase>,
    /// DEM, tumbling between impacts: mean over seeds, and each seed.
    pub dem_tumbling: Vec<f64>,
    pub dem_tumbling_seeds: Vec<Vec<f64>>,
    /// DEM, same face to the wall every time: mean over seeds.
    pub dem_same_face: Vec<f64>,
    /// Coverage-aware table: r_k = r_(k−1) (1 − η(r_(k−1))).
    pub table_coverage: Vec<f64>,
    /// The table's full-load slice alone: r_k = r_(k−1) (1 − η(1)).
    pub table_full_load: Vec<f64>,
    /// Whether the coverage table had to clamp (remaining below its lowest slice).
    pub table_clamped: Vec<bool>,
    /// History table chained through its state (r, h), when one was given; and the state h.
    pub table_history: Option<Vec<f64>>,
    pub history_states: Option<Vec<f64>>,
}

impl RepeatRow {
    /// Whether every impact has the same conditions.
    pub fn is_constant(&self) -> bool {
        self.sequence.windows(2).all(|w| w[0] == w[1])
    }
    /// "10 m/s 45° w_y 0 ×5", or the conditions joined by " → ".
    pub fn label(&self) -> String {
        if self.is_constant() {
            format!("{} ×{}", self.sequence[0].label(), self.sequence.len())
        } else {
            self.sequence.iter().map(RepeatCase::label).collect::<Vec<_>>().join(" → ")
        }
    }
}

/// The table's chain of remaining fractions, k = 0..=K.
fn table_chain(table: &TableModel, seq: &[RepeatCase], aware: bool) -> (Vec<f64>, Vec<bool>) {
    let (mut r, mut out, mut clamped) = (1.0, vec![1.0], vec![false]);
    for case in seq {
        let imp = case.impact();
        let e = if aware { table.evaluate_remaining(&imp, r) } else { table.evaluate(&imp) };
        r *= 1.0 - e.detachment.fraction;
        out.push(r);
        clamped.push(aware && e.clamped);
    }
    (out, clamped)
}

/// The history table's chain: (remaining, history) from (1, 0), each impact answered for the
/// state the last one returned.
fn history_chain(model: &HistoryTableModel, seq: &[RepeatCase]) -> (Vec<f64>, Vec<f64>) {
    let (mut r, mut h, mut rem, mut hs) = (1.0_f64, 0.0_f64, vec![1.0], vec![0.0]);
    for case in seq {
        if r > 0.0 {
            let e = model.evaluate_history(&case.impact(), r, h);
            r *= 1.0 - e.evaluation.detachment.fraction;
            h = e.history_after;
        }
        rem.push(r);
        hs.push(h);
    }
    (rem, hs)
}

/// Run the DEM series and the table chains for every sequence (all of the same length K ≥ 1).
/// `progress` gets one line per DEM series.
pub fn compare(
    table: &TableModel,
    history: Option<&HistoryTableModel>,
    sequences: &[Vec<RepeatCase>],
    seeds: &[u64],
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<RepeatRow>, ReportError> {
    if seeds.is_empty() {
        return Err(ReportError::Options("give at least one seed".into()));
    }
    let mut rows = Vec::new();
    for seq in sequences {
        if seq.is_empty() {
            return Err(ReportError::Options("a sequence needs at least one impact".into()));
        }
        let impacts = seq.len();
        let mut series = [Vec::new(), Vec::new()];
        for (m, reorient) in [true, false].into_iter().enumerate() {
            let runs: Vec<Result<Vec<f64>, ReportError>> = seeds
                .par_iter()
                .map(|&seed| {
                    let cfgs = seq
                        .iter()
                        .map(|c| {
                            table_impact_config(table.table(), c.speed_m_s, c.angle_rad, c.spin_y_rad_s, 1.0, seed)
                        })
                        .collect::<Result<Vec<ImpactConfig>, _>>()?;
                    let run = dem::sequence_impacts(&cfgs, reorient, &mut |_| {})
                        .map_err(|source| ReportError::Seed { seed, source })?;
                    let mut rem = vec![1.0];
                    rem.extend(run.iter().map(|r| r.remaining_fraction.unwrap_or(0.0)));
                    Ok(rem)
                })
                .collect();
            for (seed, rem) in seeds.iter().zip(runs) {
                let rem = rem?;
                progress(&format!(
                    "repeat-compare: {}: seed {seed}, {}: remaining {:.3} after {impacts}",
                    seq[0].label(),
                    if reorient { "tumbling" } else { "same face" },
                    rem[impacts]
                ));
                series[m].push(rem);
            }
        }
        let mean = |s: &[Vec<f64>]| -> Vec<f64> {
            (0..=impacts).map(|k| s.iter().map(|v| v[k]).sum::<f64>() / s.len() as f64).collect()
        };
        let (table_coverage, table_clamped) = table_chain(table, seq, true);
        let (table_full_load, _) = table_chain(table, seq, false);
        let (table_history, history_states) = match history.map(|h| history_chain(h, seq)) {
            Some((r, h)) => (Some(r), Some(h)),
            None => (None, None),
        };
        let [tumbling, same_face] = series;
        rows.push(RepeatRow {
            sequence: seq.clone(),
            dem_tumbling: mean(&tumbling),
            dem_same_face: mean(&same_face),
            dem_tumbling_seeds: tumbling,
            table_coverage,
            table_full_load,
            table_clamped,
            table_history,
            history_states,
        });
    }
    Ok(rows)
}

/// Largest and mean |model − DEM tumbling mean| over impacts 1..=K of every row.
pub fn deviation(rows: &[RepeatRow], of: impl Fn(&RepeatRow) -> Option<&Vec<f64>>) -> Option<(f64, f64)> {
    let mut d = Vec::new();
    for r in rows {
        let m = of(r)?;
        d.extend((1..r.dem_tumbling.len()).map(|k| (m[k] - r.dem_tumbling[k]).abs()));
    }
    (!d.is_empty()).then(|| (d.iter().cloned().fold(0.0, f64::max), d.iter().sum::<f64>() / d.len() as f64))
}

/// Markdown: one table per sequence, k against the remaining fraction by each method, then
/// the deviation of each table chain from the DEM (tumbling mean).
pub fn markdown(rows: &[RepeatRow], table_name: &str, history_name: Option<&str>) -> String {
    let mut s = String::new();
    for r in rows {
        let _ = writeln!(s, "\n**{}** — remaining fraction of the original API load after k impacts\n", r.label());
        let hist_head = match history_name {
            Some(n) if r.table_history.is_some() => format!(" history table `{n}` (state h) |"),
            _ => String::new(),
        };
        let _ = writeln!(
            s,
            "| k | DEM, tumbling (mean; per seed) | DEM, same face |{hist_head} table `{table_name}`, coverage-aware | same table, full-load slice only |"
        );
        let _ = writeln!(s, "|---|---|---|{}---|---|", if hist_head.is_empty() { "" } else { "---|" });
        for k in 0..r.dem_tumbling.len() {
            let seeds: Vec<String> = r.dem_tumbling_seeds.iter().map(|v| format!("{:.3}", v[k])).collect();
            let hist = match (&r.table_history, &r.history_states) {
                (Some(t), Some(h)) if !hist_head.is_empty() => format!(" {:.3} ({:.2}) |", t[k], h[k]),
                _ => String::new(),
            };
            let _ = writeln!(
                s,
                "| {k} | {:.3} ({}) | {:.3} |{hist} {:.3}{} | {:.3} |",
                r.dem_tumbling[k],
                seeds.join(" / "),
                r.dem_same_face[k],
                r.table_coverage[k],
                if r.table_clamped[k] { " (clamped)" } else { "" },
                r.table_full_load[k]
            );
        }
    }
    let _ = writeln!(
        s,
        "\n**Against the DEM (tumbling mean), impacts 1…K of every sequence above**\n\n| chain | largest \\|Δ\\| | mean \\|Δ\\| |\n|---|---|---|"
    );
    let mut line = |name: String, d: Option<(f64, f64)>| {
        if let Some((max, mean)) = d {
            let _ = writeln!(s, "| {name} | {max:.3} | {mean:.3} |");
        }
    };
    if let Some(n) = history_name {
        line(format!("history table `{n}`"), deviation(rows, |r| r.table_history.as_ref()));
    }
    line(format!("coverage-aware `{table_name}`"), deviation(rows, |r| Some(&r.table_coverage)));
    line("full-load slice only".into(), deviation(rows, |r| Some(&r.table_full_load)));
    s
}

/// The figure: remaining fraction against impact count, one panel per sequence.
pub fn figure(rows: &[RepeatRow], source: Vec<String>) -> LineFigure {
    let k_max = rows.first().map_or(1, |r| r.dem_tumbling.len() - 1) as f64;
    let pts = |v: &[f64]| v.iter().enumerate().map(|(k, &y)| (k as f64, y)).collect::<Vec<_>>();
    let panels = rows
        .iter()
        .map(|r| {
            let mut series = vec![
                Series::new("DEM, tumbling", pts(&r.dem_tumbling), RGBColor(200, 30, 30)),
                Series::new("DEM, same face", pts(&r.dem_same_face), RGBColor(230, 140, 20))
                    .line(Line::Dashed)
                    .marker(Marker::Triangle),
            ];
            if let Some(h) = &r.table_history {
                series.push(Series::new("history table", pts(h), RGBColor(20, 140, 60)).marker(Marker::Square));
            }
            series.push(
                Series::new("coverage table", pts(&r.table_coverage), RGBColor(30, 80, 200))
                    .line(Line::Dashed)
                    .marker(Marker::Square),
            );
            series.push(
                Series::new("full-load table", pts(&r.table_full_load), RGBColor(120, 120, 120))
                    .line(Line::Dashed)
                    .marker(Marker::OpenCircle),
            );
            Panel {
                title: Some(if r.is_constant() { r.label() } else { "changing conditions".into() }),
                x_label: "impact k".into(),
                y_label: "remaining API fraction [-]".into(),
                x_range: (0.0, k_max),
                y_range: (0.0, 1.0),
                log_y: false,
                series,
            }
        })
        .collect();
    LineFigure {
        title: "Repeated wall impacts: remaining API load, table chains against the direct DEM".into(),
        source,
        panels,
        width: 2000,
        height: 1100,
        legend_notes: vec!["DEM: mean over seeds".into()],
    }
}
