//! What η means: the detached fraction against the time it is read after the impact, over a
//! sweep that recorded η at many reading times (`sweep --settle-us 50 --readings-us ...`), the
//! reading time T* at which the DEM best matches the paper's closed form above 7 m/s, and the
//! paper's statements of its Fig. 3, 4, 7 and 13 re-checked at a reading.
//! `wallimpact-dem reading-study` prints it; `docs/physics.md` shows it.

use super::figures::plot::{Line, LineFigure, Marker, Panel, Series};
use crate::dem::Reading;
use crate::model::closed_form::ClosedForm;
use crate::model::{DetachmentModel, Impact};
use crate::sweep::journal::{self, JournalError};
use crate::sweep::SweepSpec;
use plotters::style::RGBColor;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The part of a journal's outcome the study reads (journals leave run-dependent fields out).
#[derive(serde::Deserialize)]
struct Recorded {
    readings: Vec<Reading>,
    contact_duration_s: f64,
}

/// η at every recorded reading for every (speed, angle, spin) node, mean over the seeds.
#[derive(Debug, Clone)]
pub struct ReadingSweep {
    pub spec: SweepSpec,
    /// Reading times after t_off [s].
    pub readings_s: Vec<f64>,
    /// [speed][angle][spin][reading] → mean η over the seeds.
    eta: Vec<Vec<Vec<Vec<f64>>>>,
    /// Same layout: max − min over the seeds.
    spread: Vec<Vec<Vec<Vec<f64>>>>,
    /// [speed][angle][spin] → mean contact duration (first contact to t_off) [s].
    contact_s: Vec<Vec<Vec<f64>>>,
    /// Impacts that hit the time cap before their last reading.
    pub incomplete: usize,
}

/// Why a sweep's journal does not make a reading study.
#[derive(Debug, thiserror::Error)]
pub enum ReadingError {
    #[error(transparent)]
    Journal(#[from] JournalError),
    #[error("{}: a coverage sweep; the reading study takes full-load sweeps", path.display())]
    CoverageSweep { path: PathBuf },
    #[error("{}: {finished} of {jobs} impacts finished; finish the sweep first", path.display())]
    Unfinished { path: PathBuf, finished: usize, jobs: usize },
    /// A job's outcome record lacks what the study reads.
    #[error("job {job}: {source}")]
    Outcome { job: usize, source: serde_json::Error },
    #[error("{}: the sweep recorded fewer than 2 readings (use --readings-us)", path.display())]
    FewReadings { path: PathBuf },
}

impl ReadingSweep {
    /// Read a finished sweep's journal (every job done, every job with the same readings).
    pub fn load(path: &Path) -> Result<ReadingSweep, ReadingError> {
        let (spec, results) = journal::read(path)?;
        if spec.coverages.len() > 1 {
            return Err(ReadingError::CoverageSweep { path: path.to_path_buf() });
        }
        let (ns, na, nw, nseed) =
            (spec.speeds_m_s.len(), spec.angles_rad.len(), spec.spins_y_rad_s.len(), spec.seeds.len());
        let jobs = ns * na * nw * nseed;
        if results.len() < jobs {
            return Err(ReadingError::Unfinished { path: path.to_path_buf(), finished: results.len(), jobs });
        }
        let mut recorded = Vec::with_capacity(results.len());
        for (&index, r) in &results {
            let o: Recorded = serde_json::from_value(r.outcome.clone())
                .map_err(|source| ReadingError::Outcome { job: index, source })?;
            recorded.push((index, o));
        }
        // The reading times: the longest list (an impact that hit the time cap before its last
        // reading — a carrier held by captured APIs — has fewer; its missing ones are NaN and
        // left out of every mean).
        let readings_s: Vec<f64> = recorded
            .iter()
            .map(|(_, o)| o.readings.iter().map(|r| r.after_off_s).collect::<Vec<f64>>())
            .max_by_key(|t| t.len())
            .unwrap_or_default();
        let mut eta = vec![vec![vec![Vec::<Vec<f64>>::new(); nw]; na]; ns];
        let mut contact = vec![vec![vec![Vec::<f64>::new(); nw]; na]; ns];
        let mut incomplete = 0;
        for (index, o) in &recorded {
            let [i, j, k, _] = spec.job(*index).at;
            if o.readings.len() < readings_s.len() {
                incomplete += 1;
            }
            let at = |t: f64| o.readings.iter().find(|r| r.after_off_s == t).map_or(f64::NAN, |r| r.detached_fraction);
            eta[i][j][k].push(readings_s.iter().map(|&t| at(t)).collect());
            contact[i][j][k].push(o.contact_duration_s);
        }
        if readings_s.len() < 2 {
            return Err(ReadingError::FewReadings { path: path.to_path_buf() });
        }
        let over_seeds = |v: &Vec<Vec<f64>>, f: &dyn Fn(&[f64]) -> f64| -> Vec<f64> {
            (0..readings_s.len()).map(|r| f(&v.iter().map(|s| s[r]).collect::<Vec<_>>())).collect()
        };
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let range = |x: &[f64]| x.iter().cloned().fold(f64::MIN, f64::max) - x.iter().cloned().fold(f64::MAX, f64::min);
        let map3 = |f: &dyn Fn(&Vec<Vec<f64>>) -> Vec<f64>| -> Vec<Vec<Vec<Vec<f64>>>> {
            eta.iter().map(|a| a.iter().map(|w| w.iter().map(f).collect()).collect()).collect()
        };
        let eta_mean = map3(&|v| over_seeds(v, &mean));
        let spread = map3(&|v| over_seeds(v, &range));
        let contact_s =
            contact.iter().map(|a| a.iter().map(|w| w.iter().map(|c| mean(c)).collect()).collect()).collect();
        Ok(ReadingSweep { spec, readings_s, eta: eta_mean, spread, contact_s, incomplete })
    }

    pub fn speeds(&self) -> &[f64] {
        &self.spec.speeds_m_s
    }
    pub fn angles(&self) -> &[f64] {
        &self.spec.angles_rad
    }
    pub fn spins(&self) -> &[f64] {
        &self.spec.spins_y_rad_s
    }
    /// Mean η over the seeds at node (speed, angle, spin) and reading index `r`.
    pub fn eta(&self, i: usize, j: usize, k: usize, r: usize) -> f64 {
        self.eta[i][j][k][r]
    }
    pub fn spread(&self, i: usize, j: usize, k: usize, r: usize) -> f64 {
        self.spread[i][j][k][r]
    }
    /// The spin index of w_y = 0.
    pub fn zero_spin(&self) -> Option<usize> {
        self.spins().iter().position(|&w| w == 0.0)
    }
    /// Index of the reading nearest `t_s`.
    pub fn reading_index(&self, t_s: f64) -> usize {
        let d = |r: &f64| (r - t_s).abs();
        (0..self.readings_s.len())
            .min_by(|&a, &b| d(&self.readings_s[a]).total_cmp(&d(&self.readings_s[b])))
            .unwrap_or(0)
    }
    /// η at a time after FIRST CONTACT (linear between readings; NaN outside them).
    fn eta_after_contact(&self, i: usize, j: usize, k: usize, t_s: f64) -> f64 {
        let t = t_s - self.contact_s[i][j][k];
        let r = &self.readings_s;
        if t < r[0] || t > r[r.len() - 1] {
            return f64::NAN;
        }
        let n = r.partition_point(|&x| x <= t).clamp(1, r.len() - 1);
        let u = (t - r[n - 1]) / (r[n] - r[n - 1]);
        self.eta[i][j][k][n - 1] * (1.0 - u) + self.eta[i][j][k][n] * u
    }
}

/// DEM against the closed form at one reading, over a set of nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    pub reading_s: f64,
    pub mean_abs: f64,
    /// Mean DEM − closed form.
    pub bias: f64,
    pub max_abs: f64,
    pub nodes: usize,
}

/// Which nodes a gap is taken over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nodes {
    pub min_speed_m_s: f64,
    pub max_speed_m_s: f64,
    /// Only w_y = 0 (the closed form has no spin), or every spin.
    pub zero_spin_only: bool,
}

impl Nodes {
    /// The paper's claim: v ≥ 7 m/s, no spin.
    pub const PAPER: Nodes = Nodes { min_speed_m_s: 7.0, max_speed_m_s: f64::INFINITY, zero_spin_only: true };
    pub const PAPER_ALL_SPINS: Nodes = Nodes { zero_spin_only: false, ..Nodes::PAPER };
    pub const SLOW: Nodes = Nodes { min_speed_m_s: 0.0, max_speed_m_s: 6.5, zero_spin_only: true };
}

fn node_set(s: &ReadingSweep, n: Nodes) -> Vec<(usize, usize, usize)> {
    let z = s.zero_spin();
    let mut out = Vec::new();
    for (i, &v) in s.speeds().iter().enumerate() {
        if v < n.min_speed_m_s || v > n.max_speed_m_s {
            continue;
        }
        for j in 0..s.angles().len() {
            for k in 0..s.spins().len() {
                if !n.zero_spin_only || Some(k) == z {
                    out.push((i, j, k));
                }
            }
        }
    }
    out
}

fn closed(cf: &ClosedForm, v: f64, a: f64) -> f64 {
    cf.evaluate(&Impact { speed_m_s: v, angle_rad: a, spin_y_rad_s: 0.0 }).detachment.fraction
}

fn gap_of(values: impl Iterator<Item = (f64, f64)>, reading_s: f64) -> Gap {
    let (mut sum, mut bias, mut max, mut n) = (0.0, 0.0, 0.0_f64, 0usize);
    for (dem, cf) in values.filter(|(d, _)| d.is_finite()) {
        sum += (dem - cf).abs();
        bias += dem - cf;
        max = max.max((dem - cf).abs());
        n += 1;
    }
    let n_f = n.max(1) as f64;
    Gap { reading_s, mean_abs: sum / n_f, bias: bias / n_f, max_abs: max, nodes: n }
}

/// The gap to the closed form at reading index `r` (after t_off).
pub fn gap_at(s: &ReadingSweep, cf: &ClosedForm, n: Nodes, r: usize) -> Gap {
    let it = node_set(s, n).into_iter().map(|(i, j, k)| (s.eta(i, j, k, r), closed(cf, s.speeds()[i], s.angles()[j])));
    gap_of(it, s.readings_s[r])
}

/// The gap to the closed form at every recorded reading (after t_off).
pub fn gaps(s: &ReadingSweep, cf: &ClosedForm, n: Nodes) -> Vec<Gap> {
    (0..s.readings_s.len()).map(|r| gap_at(s, cf, n, r)).collect()
}

/// The gap at times after FIRST CONTACT (t_off varies with the impact; this reading does not).
pub fn gaps_after_contact(s: &ReadingSweep, cf: &ClosedForm, n: Nodes, times_s: &[f64]) -> Vec<Gap> {
    let nodes = node_set(s, n);
    times_s
        .iter()
        .map(|&t| {
            let it = nodes
                .iter()
                .map(|&(i, j, k)| (s.eta_after_contact(i, j, k, t), closed(cf, s.speeds()[i], s.angles()[j])));
            gap_of(it, t)
        })
        .collect()
}

/// The reading with the smallest mean |DEM − closed form|.
pub fn best(gaps: &[Gap]) -> Option<Gap> {
    gaps.iter().copied().filter(|g| g.nodes > 0).min_by(|a, b| a.mean_abs.total_cmp(&b.mean_abs))
}

fn us(t_s: f64) -> f64 {
    t_s * 1e6
}

fn deg(a: f64) -> f64 {
    a.to_degrees()
}

/// The markdown report of an elastic sweep (and, when given, a sticky one).
pub fn markdown(
    elastic: &ReadingSweep,
    sticky: Option<&ReadingSweep>,
    cf: &ClosedForm,
    t_star_s: Option<f64>,
) -> String {
    let mut m = String::new();
    let g7 = gaps(elastic, cf, Nodes::PAPER);
    let g7all = gaps(elastic, cf, Nodes::PAPER_ALL_SPINS);
    let gslow = gaps(elastic, cf, Nodes::SLOW);
    let z = elastic.zero_spin().unwrap_or(0);
    let i1 = elastic.speeds().iter().position(|&v| v == 1.0);
    let _ = writeln!(m, "### The closed form against the DEM, by reading time (elastic wall)\n");
    let _ = writeln!(
        m,
        "Mean over the seeds {:?} at every node; the closed form has no spin. t: reading time after t_off.\n",
        elastic.spec.seeds
    );
    let _ = writeln!(
        m,
        "| t [µs] | mean abs(Δη), v ≥ 7, w_y = 0 | bias | max | mean abs(Δη), v ≥ 7, all spins | mean abs(Δη), v ≤ 6, w_y = 0 | mean η at 1 m/s (all angles) |"
    );
    let _ = writeln!(m, "|---|---|---|---|---|---|---|");
    for r in 0..elastic.readings_s.len() {
        let e1 = i1.map_or(f64::NAN, |i| {
            (0..elastic.angles().len()).map(|j| elastic.eta(i, j, z, r)).sum::<f64>() / elastic.angles().len() as f64
        });
        let _ = writeln!(
            m,
            "| {:.1} | {:.3} | {:+.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            us(elastic.readings_s[r]),
            g7[r].mean_abs,
            g7[r].bias,
            g7[r].max_abs,
            g7all[r].mean_abs,
            gslow[r].mean_abs,
            e1
        );
    }
    for (name, sw) in [("elastic", Some(elastic)), ("sticky", sticky)] {
        if let Some(sw) = sw.filter(|sw| sw.incomplete > 0) {
            let _ = writeln!(
                m,
                "\n{} {name}-wall impact(s) hit the 100 µs time cap before their last reading (a carrier held by the APIs it pressed into the wall); their missing readings are left out.",
                sw.incomplete
            );
        }
    }
    let b = best(&g7);
    let t_star = t_star_s.or(b.map(|g| g.reading_s)).unwrap_or(elastic.readings_s[0]);
    let r_star = elastic.reading_index(t_star);
    if let Some(b) = b {
        let _ = writeln!(
            m,
            "\nSmallest mean abs(Δη) above 7 m/s (w_y = 0): {:.3} at t_off + {:.1} µs ({} nodes; max {:.3}).",
            b.mean_abs,
            us(b.reading_s),
            b.nodes,
            b.max_abs
        );
    }
    // The same, read at a fixed time after first contact.
    let first = elastic.readings_s[0];
    let last = *elastic.readings_s.last().unwrap_or(&first);
    let times: Vec<f64> = (0..=((last - first) / 0.5e-6) as usize).map(|n| first + n as f64 * 0.5e-6).collect();
    let gc = gaps_after_contact(elastic, cf, Nodes::PAPER, &times);
    if let Some(bc) = best(&gc) {
        let _ = writeln!(
            m,
            "Read at a fixed time after first contact instead: smallest mean abs(Δη) {:.3} at {:.1} µs after first contact ({} nodes).",
            bc.mean_abs,
            us(bc.reading_s),
            bc.nodes
        );
    }
    let _ = writeln!(m, "\n### At the reading t_off + {:.1} µs\n", us(t_star));
    paper_checks(&mut m, elastic, sticky, cf, r_star);
    m
}

/// The statements of the paper's Fig. 3, 4, 7 and 13, each with what this DEM gives at reading
/// index `r` (and, for comparison, at the first reading ≥ 2 µs).
fn paper_checks(m: &mut String, e: &ReadingSweep, sticky: Option<&ReadingSweep>, cf: &ClosedForm, r: usize) {
    let z = e.zero_spin().unwrap_or(0);
    let (ns, na) = (e.speeds().len(), e.angles().len());
    let r2 = e.reading_index(2e-6);
    for (label, rr) in [("this reading", r), ("impact-only reading t_off + 2 µs", r2)] {
        let _ = writeln!(m, "**Fig. 3 (elastic wall, w_y = 0), {label} (t_off + {:.1} µs):**\n", us(e.readings_s[rr]));
        // η grows with speed at every angle.
        let (mut pairs, mut falls, mut worst) = (0, 0, 0.0_f64);
        for j in 0..na {
            for i in 1..ns {
                pairs += 1;
                let d = e.eta(i, j, z, rr) - e.eta(i - 1, j, z, rr);
                if d < 0.0 {
                    falls += 1;
                    worst = worst.max(-d);
                }
            }
        }
        let _ = writeln!(
            m,
            "- \"higher velocities yield higher dispersion ratios over the entire angular range\": η falls from one speed to the next in {falls} of {pairs} steps (largest fall {worst:.3})."
        );
        // Zero only at 1 m/s, 5°.
        let mut zeros = Vec::new();
        for i in 0..ns {
            for j in 0..na {
                if e.eta(i, j, z, rr) < 0.005 {
                    zeros.push(format!("{} m/s {}°", e.speeds()[i], deg(e.angles()[j]).round()));
                }
            }
        }
        let _ = writeln!(
            m,
            "- \"only at 1 m/s and 5° the dispersion ratio is zero\": η < 0.005 at {} node(s){}.",
            zeros.len(),
            if zeros.is_empty() {
                String::new()
            } else if zeros.len() <= 8 {
                format!(": {}", zeros.join(", "))
            } else {
                format!(", e.g. {}", zeros[..8].join(", "))
            }
        );
        // Where the maximum over angle lies.
        let mut fast_at_90 = (0, 0);
        let mut slow_in_30_45 = (0, 0);
        let mut slow_where = Vec::new();
        for i in 0..ns {
            let jmax = (0..na).max_by(|&a, &b| e.eta(i, a, z, rr).total_cmp(&e.eta(i, b, z, rr))).unwrap_or(0);
            let a = deg(e.angles()[jmax]).round();
            if e.speeds()[i] > 9.0 {
                fast_at_90.1 += 1;
                if a == 90.0 {
                    fast_at_90.0 += 1;
                }
            } else {
                slow_in_30_45.1 += 1;
                if (30.0..=45.0).contains(&a) {
                    slow_in_30_45.0 += 1;
                }
                slow_where.push(format!("{}: {a}°", e.speeds()[i]));
            }
        }
        let _ = writeln!(
            m,
            "- \"above 9 m/s maximal at 90°\": the largest η over angle is at 90° for {} of {} speeds above 9 m/s; \"below, between 30° and 45°\": {} of {} speeds ≤ 9 m/s (their maxima: {}).",
            fast_at_90.0,
            fast_at_90.1,
            slow_in_30_45.0,
            slow_in_30_45.1,
            slow_where.join(", ")
        );
        if let Some(i1) = e.speeds().iter().position(|&v| v == 1.0) {
            let row: Vec<String> = (0..na).map(|j| format!("{:.2}", e.eta(i1, j, z, rr))).collect();
            let _ = writeln!(m, "- η at 1 m/s, 5° … 90° (the paper's Fig. 3 reaches ≈ 0.5): {}.", row.join(", "));
        }
        // Fig. 13: the closed form.
        let g7 = gap_at(e, cf, Nodes::PAPER, rr);
        let gs = gap_at(e, cf, Nodes::SLOW, rr);
        let _ = writeln!(
            m,
            "- **Fig. 13** \"the simple model is more accurate above 7 m/s\": mean abs(DEM − closed form) {:.3} at v ≥ 7 m/s (bias {:+.3}, max {:.3}) against {:.3} at v ≤ 6 m/s.",
            g7.mean_abs, g7.bias, g7.max_abs, gs.mean_abs
        );
        // Fig. 4 and the spin statements.
        spin_checks(m, e, rr);
        if let Some(s) = sticky {
            wall_checks(m, e, s, rr);
        }
        let _ = writeln!(m);
    }
}

fn spin_checks(m: &mut String, e: &ReadingSweep, r: usize) {
    let Some(z) = e.zero_spin() else { return };
    let (ns, na, nw) = (e.speeds().len(), e.angles().len(), e.spins().len());
    let kmax = (0..nw).max_by(|&a, &b| e.spins()[a].total_cmp(&e.spins()[b])).unwrap_or(z);
    let kmin = (0..nw).min_by(|&a, &b| e.spins()[a].total_cmp(&e.spins()[b])).unwrap_or(z);
    if let Some(i5) = e.speeds().iter().position(|&v| v == 5.0) {
        let _ = writeln!(
            m,
            "- **Fig. 4** (5 m/s): η(w_y = {:+.0e}) − η(0) and η(w_y = {:+.0e}) − η(0), beside the orientation spread at w_y = 0, by angle:\n",
            e.spins()[kmax],
            e.spins()[kmin]
        );
        let _ = writeln!(m, "  | angle | η(0) | + spin | − spin | spread |");
        let _ = writeln!(m, "  |---|---|---|---|---|");
        for j in 0..na {
            let _ = writeln!(
                m,
                "  | {}° | {:.3} | {:+.3} | {:+.3} | {:.3} |",
                deg(e.angles()[j]).round(),
                e.eta(i5, j, z, r),
                e.eta(i5, j, kmax, r) - e.eta(i5, j, z, r),
                e.eta(i5, j, kmin, r) - e.eta(i5, j, z, r),
                e.spread(i5, j, z, r)
            );
        }
        let _ = writeln!(m);
        let _ = writeln!(
            m,
            "  The paper: positive w_y below no rotation up to 60°, above it beyond; negative w_y above 60° larger than no rotation (≈ the positive), a marked reduction at 20°."
        );
    }
    let mean_spin_effect = |fast: bool| {
        let (mut s, mut n) = (0.0, 0);
        for i in 0..ns {
            if (e.speeds()[i] >= 7.0) != fast {
                continue;
            }
            for j in 0..na {
                for k in 0..nw {
                    if k != z {
                        s += (e.eta(i, j, k, r) - e.eta(i, j, z, r)).abs();
                        n += 1;
                    }
                }
            }
        }
        s / n.max(1) as f64
    };
    let _ = writeln!(
        m,
        "- \"above 7 m/s the dispersion is not significantly affected by the angular velocity\": mean abs(η(w_y) − η(0)) {:.3} at v ≥ 7 m/s against {:.3} below.",
        mean_spin_effect(true),
        mean_spin_effect(false)
    );
}

fn wall_checks(m: &mut String, e: &ReadingSweep, s: &ReadingSweep, r: usize) {
    let (Some(z), Some(zs)) = (e.zero_spin(), s.zero_spin()) else { return };
    if s.speeds() != e.speeds() || s.angles() != e.angles() {
        return;
    }
    let rs = s.reading_index(e.readings_s[r]);
    let (ns, na) = (e.speeds().len(), e.angles().len());
    let (mut big, mut total) = (Vec::new(), 0.0);
    for i in 0..ns {
        for j in 0..na {
            let d = s.eta(i, j, zs, rs) - e.eta(i, j, z, r);
            total += d.abs();
            if d.abs() > 0.1 {
                big.push(format!("{} m/s {}° ({:+.2})", e.speeds()[i], deg(e.angles()[j]).round(), d));
            }
        }
    }
    let _ = writeln!(
        m,
        "- **Fig. 7** \"the only significant difference [sticky − elastic] occurs at 19 m/s and angles below 20°\": mean abs(Δη) {:.3} over the grid (w_y = 0); abs(Δη) > 0.1 at {} node(s){}.",
        total / (ns * na) as f64,
        big.len(),
        if big.is_empty() {
            String::new()
        } else if big.len() <= 12 {
            format!(": {}", big.join(", "))
        } else {
            format!(", e.g. {}", big[..12].join(", "))
        }
    );
}

/// η against reading time at a few (speed, angle) nodes (w_y = 0), with the closed form.
pub fn figure_eta_vs_time(e: &ReadingSweep, cf: &ClosedForm, points: &[(f64, f64)], t_star_s: f64) -> LineFigure {
    let z = e.zero_spin().unwrap_or(0);
    let mut series = Vec::new();
    for (n, &(v, a_deg)) in points.iter().enumerate() {
        let (Some(i), Some(j)) =
            (e.speeds().iter().position(|&x| x == v), e.angles().iter().position(|&x| (deg(x) - a_deg).abs() < 1e-6))
        else {
            continue;
        };
        let color = palette(n);
        let pts = (0..e.readings_s.len()).map(|r| (us(e.readings_s[r]), e.eta(i, j, z, r))).collect();
        series.push(Series::new(format!("DEM {v} m/s, {a_deg}°"), pts, color).marker(Marker::Circle));
        let c = closed(cf, v, a_deg.to_radians());
        let last = us(*e.readings_s.last().unwrap_or(&0.0));
        series.push(
            Series::new("closed form (dashed)", vec![(0.0, c), (last, c)], color)
                .line(Line::Dashed)
                .marker(Marker::None)
                .width(1),
        );
    }
    let last = us(*e.readings_s.last().unwrap_or(&50e-6));
    series.push(
        Series::new(
            format!("T* = t_off + {:.1} µs", us(t_star_s)),
            vec![(us(t_star_s), 0.0), (us(t_star_s), 1.0)],
            RGBColor(120, 120, 120),
        )
        .line(Line::Dashed)
        .marker(Marker::None)
        .width(1),
    );
    LineFigure {
        title: "η against the reading time (table1, elastic wall, w_y = 0)".into(),
        source: vec![format!(
            "DEM sweep {} ({} seeds); closed form Eq. 25–32; wallimpact-dem reading-study",
            e.spec.params.name,
            e.spec.seeds.len()
        )],
        panels: vec![Panel {
            title: None,
            x_label: "reading time after t_off [µs]".into(),
            y_label: "detached fraction η".into(),
            x_range: (0.0, last),
            y_range: (0.0, 1.0),
            log_y: false,
            series,
        }],
        width: 1100,
        height: 650,
        legend_notes: vec![],
    }
}

/// η against angle at several reading times beside the closed form, one panel per speed.
pub fn figure_eta_vs_angle(e: &ReadingSweep, cf: &ClosedForm, speeds: &[f64], readings_s: &[f64]) -> LineFigure {
    let z = e.zero_spin().unwrap_or(0);
    let mut panels = Vec::new();
    for &v in speeds {
        let Some(i) = e.speeds().iter().position(|&x| x == v) else { continue };
        let mut series = Vec::new();
        for (n, &t) in readings_s.iter().enumerate() {
            let r = e.reading_index(t);
            let pts = (0..e.angles().len()).map(|j| (deg(e.angles()[j]), e.eta(i, j, z, r))).collect();
            series.push(Series::new(format!("DEM, t_off + {:.0} µs", us(e.readings_s[r])), pts, palette(n)));
        }
        let cpts = (0..=90).map(|a| (a as f64, closed(cf, v, (a as f64).to_radians()))).collect();
        series.push(Series::new("closed form", cpts, RGBColor(0, 0, 0)).line(Line::Dashed).marker(Marker::None));
        panels.push(Panel {
            title: Some(format!("{v} m/s")),
            x_label: "impact angle [°]".into(),
            y_label: "η".into(),
            x_range: (0.0, 90.0),
            y_range: (0.0, 1.0),
            log_y: false,
            series,
        });
    }
    LineFigure {
        title: "η against angle at several reading times, beside the closed form (table1, elastic, w_y = 0)".into(),
        source: vec![format!("DEM sweep, seeds {:?}; wallimpact-dem reading-study", e.spec.seeds)],
        panels,
        width: 1400,
        height: 560,
        legend_notes: vec![],
    }
}

fn palette(n: usize) -> RGBColor {
    const P: [RGBColor; 6] = [
        RGBColor(0, 90, 200),
        RGBColor(220, 80, 0),
        RGBColor(0, 150, 70),
        RGBColor(150, 0, 150),
        RGBColor(180, 150, 0),
        RGBColor(0, 160, 170),
    ];
    P[n % P.len()]
}

/// The study's two figures, BASE-vs-time (η against the reading time at a few impacts) and
/// BASE-vs-angle (η against the angle at four readings), drawn at `t_star_s` or, by default,
/// at the best reading above 7 m/s. Returns the files written (PNG and SVG of each).
pub fn write_figures(
    e: &ReadingSweep,
    cf: &ClosedForm,
    t_star_s: Option<f64>,
    base: &Path,
) -> Result<Vec<std::path::PathBuf>, super::ReportError> {
    use super::figures::{with_suffix, write_line_figure};
    let t = t_star_s.or(best(&gaps(e, cf, Nodes::PAPER)).map(|g| g.reading_s)).unwrap_or(2e-6);
    let points = [(1.0, 90.0), (5.0, 45.0), (7.0, 45.0), (10.0, 45.0), (20.0, 10.0), (20.0, 90.0)];
    let mut written = write_line_figure(&figure_eta_vs_time(e, cf, &points, t), &with_suffix(base, "-vs-time"))?;
    written.extend(write_line_figure(
        &figure_eta_vs_angle(e, cf, &[1.0, 5.0, 10.0, 20.0], &[2e-6, 10e-6, t, 50e-6]),
        &with_suffix(base, "-vs-angle"),
    )?);
    Ok(written)
}
