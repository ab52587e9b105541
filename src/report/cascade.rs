//! The post-impact cascade, measured: after the carrier leaves the wall, how the APIs' motion
//! relative to the carrier and their collisions with each other evolve, and which dissipation
//! stops the detachment that goes on for tens of µs (rolling resistance, a lossier API contact,
//! no API–API adhesion, the lattice orientation). `wallimpact-dem cascade` prints it;
//! `docs/physics.md` ("What η means") shows it.

use super::figures::plot::{Line, LineFigure, Marker, Panel, Series};
use crate::batch::{self, Bar, NoStore};
use crate::dem::{self, ImpactConfig, Snapshot};
use crate::params::{Damping, ParamSet};
use crate::physics::mixing::{effective_mass, effective_radius, normal_stiffness};
use crate::physics::normal::NormalLaw;
use plotters::style::RGBColor;
use std::fmt::Write;

/// One physics variant of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Variant {
    pub name: String,
    pub rolling_resistance: f64,
    /// Damping of the API contacts (None: Table 1's).
    pub api_damping: Option<Damping>,
    pub api_api_adhesion: bool,
}

/// The carrier–API normal law of `p` with damping γ_n.
fn carrier_api_law(p: &ParamSet, gamma_n: f64) -> NormalLaw {
    NormalLaw::new(
        normal_stiffness(&p.carrier, &p.api),
        effective_radius(p.carrier.radius_m(), p.api.radius_m()),
        effective_mass(p.carrier.mass_kg, p.api.mass_kg),
        gamma_n,
    )
}

/// The API–API normal law of `p` with damping γ_n.
fn api_api_law(p: &ParamSet, gamma_n: f64) -> NormalLaw {
    NormalLaw::new(
        normal_stiffness(&p.api, &p.api),
        effective_radius(p.api.radius_m(), p.api.radius_m()),
        effective_mass(p.api.mass_kg, p.api.mass_kg),
        gamma_n,
    )
}

/// Speed at which a restitution coefficient is quoted [m/s] (e depends weakly on it, ∝ u^{1/5}).
pub const RESTITUTION_SPEED_M_S: f64 = 1.0;

/// γ_n giving the carrier–API contact the restitution `e` at [`RESTITUTION_SPEED_M_S`]
/// (bisection in log γ; e falls monotonically with γ).
pub fn gamma_for_restitution(p: &ParamSet, e: f64) -> f64 {
    let (mut lo, mut hi) = (1e-3_f64.ln(), 1e18_f64.ln());
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if carrier_api_law(p, mid.exp()).restitution(RESTITUTION_SPEED_M_S) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// The restitution coefficients (carrier–API, API–API) of a damping at the quoted speed.
pub fn restitutions(p: &ParamSet, d: Damping) -> (f64, f64) {
    (
        carrier_api_law(p, d.normal).restitution(RESTITUTION_SPEED_M_S),
        api_api_law(p, d.normal).restitution(RESTITUTION_SPEED_M_S),
    )
}

/// The variants of the study: Table 1 as it is; rolling resistance 0.01, 0.05, 0.1; API
/// contacts with restitution 0.99, 0.9, 0.7 (γ_t/γ_n kept at Table 1's ratio); no API–API
/// adhesion.
pub fn variants(p: &ParamSet) -> Vec<Variant> {
    let base =
        Variant { name: "Table 1 as is".into(), rolling_resistance: 0.0, api_damping: None, api_api_adhesion: true };
    let mut v = vec![base.clone()];
    for mu_r in [0.01, 0.05, 0.1] {
        v.push(Variant { name: format!("rolling resistance μ_r = {mu_r}"), rolling_resistance: mu_r, ..base.clone() });
    }
    let ratio = p.damping.tangential / p.damping.normal;
    for e in [0.99, 0.9, 0.7] {
        let g = gamma_for_restitution(p, e);
        v.push(Variant {
            name: format!("API contacts e = {e}"),
            api_damping: Some(Damping { normal: g, tangential: ratio * g }),
            ..base.clone()
        });
    }
    v.push(Variant { name: "no API–API adhesion".into(), api_api_adhesion: false, ..base });
    v
}

/// What one impact does after t_off, sampled in time.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Sample times after t_off [s].
    pub after_off_s: Vec<f64>,
    /// η at each sample.
    pub eta: Vec<f64>,
    /// Kinetic energy of the APIs near the carrier (gap below one API radius) relative to the
    /// carrier's rigid motion (v_c + ω_c × r) [J].
    pub ke_rel_j: Vec<f64>,
    /// API–API pairs interacting, per step, averaged over the interval before each sample.
    pub api_api_per_step: Vec<f64>,
    pub wall_time_s: f64,
}

/// The relative kinetic energy of the APIs near the carrier in a snapshot.
fn ke_relative(s: &Snapshot, api_mass_kg: f64) -> f64 {
    let (xc, vc, w) = (s.positions_m[0], s.velocities_m_s[0], s.carrier_spin_rad_s);
    let rc = s.radii_m[0];
    let mut ke = 0.0;
    for i in 1..s.positions_m.len() {
        let r = [s.positions_m[i][0] - xc[0], s.positions_m[i][1] - xc[1], s.positions_m[i][2] - xc[2]];
        let d = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        if d - rc - s.radii_m[i] > s.radii_m[i] {
            continue;
        }
        let rigid =
            [vc[0] + w[1] * r[2] - w[2] * r[1], vc[1] + w[2] * r[0] - w[0] * r[2], vc[2] + w[0] * r[1] - w[1] * r[0]];
        let u: f64 = (0..3).map(|k| (s.velocities_m_s[i][k] - rigid[k]).powi(2)).sum();
        ke += 0.5 * api_mass_kg * u;
    }
    ke
}

/// Why a cascade trace could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CascadeError {
    #[error(transparent)]
    Dem(#[from] dem::DemError),
    #[error("the carrier never left the wall")]
    NeverLeftWall,
}

/// Simulate `cfg` to t_off + `until_s`, sampling every `every_s` after t_off.
pub fn trace(cfg: &ImpactConfig, until_s: f64, every_s: f64) -> Result<Trace, CascadeError> {
    let mut cfg = cfg.clone();
    let n = (until_s / every_s).round() as usize;
    cfg.settings.readings_after_off_s = (0..=n).map(|k| k as f64 * every_s).collect();
    cfg.settings.settle_s = until_s;
    cfg.settings.max_time_s = cfg.settings.max_time_s.max(until_s + 60e-6);
    let api_mass = cfg.params.api.mass_kg;
    // Snapshots at a fine interval in absolute time; matched to the readings afterwards.
    let mut snaps: Vec<(f64, f64, u64, u64)> = Vec::new(); // time, ke, api_api, steps
    let o = dem::simulate_with_dump(&cfg, every_s / 4.0, &mut |s: &Snapshot| {
        snaps.push((s.time_s, ke_relative(s, api_mass), s.counters.api_api_interactions, s.counters.steps));
    })?;
    let t_off = o.t_off_s.ok_or(CascadeError::NeverLeftWall)?;
    let mut t = Trace {
        after_off_s: vec![],
        eta: vec![],
        ke_rel_j: vec![],
        api_api_per_step: vec![],
        wall_time_s: o.wall_time_s,
    };
    let mut prev: Option<(u64, u64)> = None;
    for r in &o.readings {
        let at = t_off + r.after_off_s;
        let Some(k) = (0..snaps.len()).min_by(|&a, &b| (snaps[a].0 - at).abs().total_cmp(&(snaps[b].0 - at).abs()))
        else {
            continue;
        };
        let (_, ke, aa, steps) = snaps[k];
        t.after_off_s.push(r.after_off_s);
        t.eta.push(r.detached_fraction);
        t.ke_rel_j.push(ke);
        t.api_api_per_step.push(match prev {
            Some((aa0, s0)) if steps > s0 => (aa - aa0) as f64 / (steps - s0) as f64,
            _ => 0.0,
        });
        prev = Some((aa, steps));
    }
    Ok(t)
}

/// One (variant, impact) row of the study: traces per seed.
#[derive(Debug, Clone, PartialEq)]
pub struct CascadeRow {
    pub variant: Variant,
    pub speed_m_s: f64,
    pub angle_rad: f64,
    pub seeds: Vec<u64>,
    pub traces: Vec<Trace>,
}

impl CascadeRow {
    fn mean(&self, f: impl Fn(&Trace) -> &Vec<f64>, k: usize) -> f64 {
        self.traces.iter().map(|t| f(t).get(k).copied().unwrap_or(f64::NAN)).sum::<f64>() / self.traces.len() as f64
    }
}

/// Every variant at every (speed, angle), w_y = 0, for each seed. Runs in parallel.
pub fn study(
    p: &ParamSet,
    wall: dem::WallKind,
    points: &[(f64, f64)],
    seeds: &[u64],
    until_s: f64,
    every_s: f64,
    progress: &mut (dyn FnMut(&str) + Send),
) -> Result<Vec<CascadeRow>, CascadeError> {
    let mut jobs = Vec::new();
    for v in variants(p) {
        for &(speed, angle) in points {
            jobs.push((v.clone(), speed, angle));
        }
    }
    progress(&format!(
        "cascade: {} variants × points, {} seeds each, to t_off + {:.0} µs",
        jobs.len(),
        seeds.len(),
        until_s * 1e6
    ));
    let row = |k: usize| -> Result<CascadeRow, CascadeError> {
        let (v, speed, angle) = &jobs[k];
        let mut params = p.clone();
        params.api_contact_damping = v.api_damping;
        params.api_api_adhesion = v.api_api_adhesion;
        let traces = seeds
            .iter()
            .map(|&seed| {
                let mut cfg = ImpactConfig::new(params.clone(), *speed, *angle);
                cfg.wall = wall;
                cfg.seed = seed;
                cfg.settings.rolling_resistance = v.rolling_resistance;
                trace(&cfg, until_s, every_s)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(CascadeRow { variant: v.clone(), speed_m_s: *speed, angle_rad: *angle, seeds: seeds.to_vec(), traces })
    };
    let bar = Bar { label: "cascade", unit: "variant × point", total: jobs.len(), done_before: 0 };
    let mut ran = batch::run(&(0..jobs.len()).collect::<Vec<_>>(), row, &mut NoStore, Some(bar));
    if let Some((_, e, _)) = ran.first_failure() {
        return Err(e);
    }
    Ok(ran.results.into_values().collect())
}

/// The study as markdown: per point, η and the relative kinetic energy at a few reading times
/// for each variant, and the restitution each damping gives.
pub fn markdown(p: &ParamSet, rows: &[CascadeRow], at_s: &[f64]) -> String {
    let mut m = String::new();
    let (e_ca, e_aa) = restitutions(p, p.damping);
    let _ = writeln!(
        m,
        "Table 1's damping (γ_n = {}) gives a carrier–API restitution of {:.5} and an API–API one of {:.5} at {} m/s (head-on, no adhesion: `NormalLaw::restitution`).\n",
        p.damping.normal, e_ca, e_aa, RESTITUTION_SPEED_M_S
    );
    for v in variants(p) {
        if let Some(d) = v.api_damping {
            let (a, b) = restitutions(p, d);
            let _ = writeln!(m, "- {}: γ_n = {:.3e} (carrier–API e = {a:.3}, API–API e = {b:.3})", v.name, d.normal);
        }
    }
    let mut points: Vec<(f64, f64)> = Vec::new();
    for r in rows {
        if !points.contains(&(r.speed_m_s, r.angle_rad)) {
            points.push((r.speed_m_s, r.angle_rad));
        }
    }
    for (speed, angle) in points {
        let _ = writeln!(m, "\n**{speed} m/s, {:.0}°** (mean over seeds; KE: relative kinetic energy of the APIs near the carrier, nJ; AA: API–API pairs interacting per step)\n", angle.to_degrees());
        let mut head = String::from("| variant |");
        let mut rule = String::from("|---|");
        for &t in at_s {
            let _ = write!(head, " η {0:.0} µs | KE {0:.0} µs | AA {0:.0} µs |", t * 1e6);
            rule.push_str("---|---|---|");
        }
        let _ = writeln!(m, "{head}\n{rule}");
        for r in rows.iter().filter(|r| r.speed_m_s == speed && r.angle_rad == angle) {
            let mut line = format!("| {} |", r.variant.name);
            for &t in at_s {
                let k = r.traces[0].after_off_s.iter().position(|&x| (x - t).abs() < 1e-9);
                match k {
                    Some(k) => {
                        let _ = write!(
                            line,
                            " {:.3} | {:.3} | {:.1} |",
                            r.mean(|t| &t.eta, k),
                            r.mean(|t| &t.ke_rel_j, k) * 1e9,
                            r.mean(|t| &t.api_api_per_step, k)
                        );
                    }
                    None => line.push_str(" – | – | – |"),
                }
            }
            let _ = writeln!(m, "{line}");
        }
        // The spread over lattice orientation of the baseline.
        if let Some(b) =
            rows.iter().find(|r| r.speed_m_s == speed && r.angle_rad == angle && r.variant.name == "Table 1 as is")
        {
            let per_seed: Vec<String> = b
                .traces
                .iter()
                .zip(&b.seeds)
                .map(|(t, s)| {
                    format!(
                        "seed {s}: {}",
                        t.eta.iter().step_by(10).map(|x| format!("{x:.2}")).collect::<Vec<_>>().join("/")
                    )
                })
                .collect();
            let _ = writeln!(m, "\nLattice orientation (Table 1 as is, η every 10 samples): {}.", per_seed.join("; "));
        }
    }
    m
}

/// η(t) and the relative kinetic energy against time for each variant at one point.
pub fn figure(rows: &[CascadeRow], speed_m_s: f64, angle_rad: f64) -> LineFigure {
    let colors = [
        RGBColor(0, 0, 0),
        RGBColor(120, 170, 255),
        RGBColor(40, 90, 230),
        RGBColor(0, 20, 140),
        RGBColor(255, 170, 90),
        RGBColor(230, 100, 0),
        RGBColor(150, 40, 0),
        RGBColor(0, 150, 70),
    ];
    let mut eta_s = Vec::new();
    let mut ke_s = Vec::new();
    let mut t_max: f64 = 1.0;
    for (n, r) in rows.iter().filter(|r| r.speed_m_s == speed_m_s && r.angle_rad == angle_rad).enumerate() {
        let c = colors[n % colors.len()];
        let t0 = &r.traces[0];
        t_max = t_max.max(t0.after_off_s.last().copied().unwrap_or(0.0) * 1e6);
        let k = t0.after_off_s.len();
        let eta: Vec<(f64, f64)> = (0..k).map(|i| (t0.after_off_s[i] * 1e6, r.mean(|t| &t.eta, i))).collect();
        let ke: Vec<(f64, f64)> =
            (0..k).map(|i| (t0.after_off_s[i] * 1e6, (r.mean(|t| &t.ke_rel_j, i) * 1e9).max(1e-6))).collect();
        eta_s.push(Series::new(r.variant.name.clone(), eta, c).marker(Marker::None));
        ke_s.push(Series::new(r.variant.name.clone(), ke, c).marker(Marker::None).line(Line::Solid).unlabelled());
    }
    LineFigure {
        title: format!("The cascade after the impact: {speed_m_s} m/s, {:.0}°, table1, elastic wall", angle_rad.to_degrees()),
        source: vec!["wallimpact-dem cascade (mean over seeds); KE: APIs within one API radius of the carrier, relative to its rigid motion".into()],
        panels: vec![
            Panel {
                title: Some("detached fraction".into()),
                x_label: "time after t_off [µs]".into(),
                y_label: "η".into(),
                x_range: (0.0, t_max),
                y_range: (0.0, 1.0),
                log_y: false,
                series: eta_s,
            },
            Panel {
                title: Some("relative kinetic energy of the API layer".into()),
                x_label: "time after t_off [µs]".into(),
                y_label: "KE [nJ]".into(),
                x_range: (0.0, t_max),
                y_range: (1e-6, 1e2),
                log_y: true,
                series: ke_s,
            },
        ],
        width: 1400,
        height: 600,
        legend_notes: vec![],
    }
}

/// One figure per impact point (speed [m/s], angle [rad]), to BASE-<speed>-<angle in degrees>
/// (PNG and SVG). Returns the files written.
pub fn write_figures(
    rows: &[CascadeRow],
    points: &[(f64, f64)],
    base: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>, super::ReportError> {
    use super::figures::{with_suffix, write_line_figure};
    let mut written = Vec::new();
    for &(v, ang) in points {
        let path = with_suffix(base, &format!("-{v}-{:.0}", ang.to_degrees()));
        written.extend(write_line_figure(&figure(rows, v, ang), &path)?);
    }
    Ok(written)
}
