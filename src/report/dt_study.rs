//! Time-step convergence study (`wallimpact-dem dt-study`): the statistical rule of the step.
//!
//! The post-impact cascade is chaotic, so a single node's η does not converge with dt (the
//! pointwise study of issue #11 showed it: halving an already fine step still moves η by up to
//! 13 APIs at some node). The rule judges the step by what it does to the grid as a whole and
//! against what any perturbation of the lattice does. For each candidate safety factor s, η at
//! every node of a grid (speed × angle × w_y) at dt_safety s/4, s/2, s and 2s, every node at
//! every orientation seed (η of a node: the mean over its seeds), compared with the s/4 result;
//! s passes when
//! - (a) the grid-mean |Δη| ≤ 0.005 ([`MEAN_TOLERANCE`]) at every reading: t_off + settle, and
//!   the settled end when the impacts read it;
//! - (b) no node's |Δη| exceeds max(0.03, 2 × its orientation spread) ([`NODE_FLOOR`],
//!   [`SPREAD_FACTOR`]; the spread: max − min of η over the seeds at s/4), at every reading;
//! - (c) the bare carrier's Hertz contact duration and restitution (no damping, no friction,
//!   elastic wall) are within 0.5 % ([`HERTZ_TOLERANCE`]).
//!
//! The rule picks the largest passing candidate. Everything goes through the public DEM API
//! (`dem::simulate`, `dem::simulate_with_dump`); the grid runs on the one runner
//! (`crate::batch`), cached by impact in a JSON-lines file. The statistics are pure functions
//! ([`percentile`], [`compare`], [`judge`], [`by_angle`]) with unit tests.

use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Instant;

use crate::batch::{self, Bar, JsonLines, Store};
use crate::dem::{self, DemError, DemSettings, ImpactConfig, ReadingRule, WallKind};
use crate::params::ParamSet;

/// (a): the grid-mean |η(s) − η(s/4)| at most this, at every reading.
pub const MEAN_TOLERANCE: f64 = 0.005;
/// (b): no node's |Δη| above max(NODE_FLOOR, SPREAD_FACTOR × its orientation spread).
pub const NODE_FLOOR: f64 = 0.03;
pub const SPREAD_FACTOR: f64 = 2.0;
/// (c): Hertz contact duration and e_n within 0.5 %.
pub const HERTZ_TOLERANCE: f64 = 5e-3;
/// The exact constant of the undamped Hertz contact time t = C (m*² / (R* E*² v))^(1/5):
/// C = 2 √π Γ(7/5) / Γ(9/10) · (15/16)^(2/5) = 2.868266 (the usual 2.87 is 0.06 % high, a
/// needless part of the budget, so the exact value is used here).
pub const HERTZ_CONSTANT: f64 = 2.868_265_699_195_333;

/// What to study.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    pub params: ParamSet,
    pub wall: WallKind,
    /// Candidate safety factors s (each compared at s/4, s/2, s, 2s).
    pub candidates: Vec<f64>,
    /// Orientation seeds: every safety value runs every node at each of them (≥ 2 for the
    /// node bound (b), which needs a spread).
    pub seeds: Vec<u64>,
    pub speeds_m_s: Vec<f64>,
    pub angles_rad: Vec<f64>,
    pub spins_y_rad_s: Vec<f64>,
    /// The impacts' DEM settings but their step (`dt_safety` is the study's): the reading rule,
    /// μ_r, the time cap. η is read at t_off + `settle_s` and, with the settled reading, at the
    /// settled end as well (both judged).
    pub settings: DemSettings,
    /// Hertz check of the bare carrier: speeds and angles.
    pub hertz_speeds_m_s: Vec<f64>,
    pub hertz_angles_rad: Vec<f64>,
    /// Skip the grid (Hertz check and cost only).
    pub skip_grid: bool,
    /// JSON-lines cache of finished grid runs (keyed by the full impact config and the crate
    /// version): a rerun, or a study with other candidates, redoes nothing that is cached.
    pub cache: Option<PathBuf>,
    pub progress: bool,
}

impl StudyOptions {
    fn reads_settled(&self) -> bool {
        matches!(self.settings.reading, ReadingRule::Settled(_))
    }

    /// The readings judged, in order.
    fn readings(&self) -> Vec<Reading> {
        if self.reads_settled() {
            vec![Reading::AfterOff, Reading::Settled]
        } else {
            vec![Reading::AfterOff]
        }
    }
}

/// Which η of an impact is judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reading {
    /// At t_off + `settle_s`.
    AfterOff,
    /// At the settled end (or the cap).
    Settled,
}

/// One grid node.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Node {
    pub speed_m_s: f64,
    /// The angle as simulated [rad] and, for display and grouping, in degrees rounded to 1e-9.
    pub angle_rad: f64,
    pub angle_deg: f64,
    pub spin_y_rad_s: f64,
}

/// What is kept of one grid impact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Run {
    pub node: usize,
    pub safety: f64,
    pub seed: u64,
    /// η at the impact's main reading (the settled end when it reads settled).
    pub eta: f64,
    /// With the settled reading: η at t_off + settle as well.
    #[serde(default)]
    pub eta_early: Option<f64>,
    pub detached_count: u32,
    pub api_count: u32,
    pub restitution_normal: Option<f64>,
    pub t_off_s: Option<f64>,
    pub dt_s: f64,
    pub steps: u64,
    pub wall_time_s: f64,
    pub hit_time_cap: bool,
}

impl Run {
    /// η at `reading` (an impact read at t_off + settle has only that one).
    pub fn eta_at(&self, reading: Reading) -> f64 {
        match reading {
            Reading::AfterOff => self.eta_early.unwrap_or(self.eta),
            Reading::Settled => self.eta,
        }
    }
}

/// |test − reference| over the nodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    pub test_safety: f64,
    pub reference_safety: f64,
    pub nodes: usize,
    pub max_abs: f64,
    pub p99_abs: f64,
    pub mean_abs: f64,
    /// Mean of test − reference (a bias).
    pub mean_signed: f64,
    /// Node indices with |Δ| > tolerance.
    pub failing: Vec<usize>,
    /// The node of max |Δ|.
    pub worst: Option<usize>,
}

/// Nearest-rank percentile (p in [0, 100]) of `values`; NaN for none.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let rank = ((p / 100.0) * v.len() as f64).ceil() as usize;
    v[rank.clamp(1, v.len()) - 1]
}

/// Compare `test` with `reference` node by node (same length, same node order).
pub fn compare(test: &[f64], reference: &[f64], tolerance: f64, test_safety: f64, reference_safety: f64) -> Comparison {
    assert_eq!(test.len(), reference.len(), "compare: node counts differ");
    let d: Vec<f64> = test.iter().zip(reference).map(|(t, r)| t - r).collect();
    let abs: Vec<f64> = d.iter().map(|x| x.abs()).collect();
    let n = d.len();
    let worst = (0..n).max_by(|&a, &b| abs[a].total_cmp(&abs[b]));
    Comparison {
        test_safety,
        reference_safety,
        nodes: n,
        max_abs: worst.map_or(f64::NAN, |i| abs[i]),
        p99_abs: percentile(&abs, 99.0),
        mean_abs: if n == 0 { f64::NAN } else { abs.iter().sum::<f64>() / n as f64 },
        mean_signed: if n == 0 { f64::NAN } else { d.iter().sum::<f64>() / n as f64 },
        // A tiny allowance so that a difference of exactly the tolerance (in whole APIs) passes.
        failing: (0..n).filter(|&i| abs[i] > tolerance * (1.0 + 1e-9)).collect(),
        worst,
    }
}

/// One comparison judged by the rule: (a) on the grid mean, (b) node by node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    pub cmp: Comparison,
    /// (a) grid-mean |Δη| ≤ [`MEAN_TOLERANCE`].
    pub mean_ok: bool,
    /// (b) the nodes whose |Δη| exceeds max([`NODE_FLOOR`], [`SPREAD_FACTOR`] × their spread).
    pub over_bound: Vec<usize>,
}

impl Verdict {
    pub fn ok(&self) -> bool {
        self.mean_ok && self.over_bound.is_empty()
    }
}

/// Judge `test` against `reference` (node by node, same order) with each node's orientation
/// spread `spread` (NaN where a node has one seed: then only the floor bounds it).
pub fn judge(test: &[f64], reference: &[f64], spread: &[f64], test_safety: f64, reference_safety: f64) -> Verdict {
    let cmp = compare(test, reference, MEAN_TOLERANCE, test_safety, reference_safety);
    let over_bound = (0..test.len())
        .filter(|&i| {
            let sp = if spread[i].is_finite() { spread[i] } else { 0.0 };
            (test[i] - reference[i]).abs() > NODE_FLOOR.max(SPREAD_FACTOR * sp) * (1.0 + 1e-9)
        })
        .collect();
    Verdict { mean_ok: cmp.mean_abs <= MEAN_TOLERANCE, over_bound, cmp }
}

/// Per-angle summary of |Δ| and of the orientation spread.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AngleRow {
    pub angle_deg: f64,
    pub nodes: usize,
    pub failing: usize,
    pub max_abs: f64,
    pub mean_abs: f64,
    /// Speeds of the failing nodes (min, max) [m/s].
    pub failing_speeds: Option<(f64, f64)>,
    /// Distinct w_y of the failing nodes [rad/s].
    pub failing_spins: Vec<f64>,
    /// Orientation spread |η(seed) − η(other seed)| at these nodes (max, mean), if run.
    pub spread_max: Option<f64>,
    pub spread_mean: Option<f64>,
    /// Failing nodes whose |Δ| is at most the orientation spread at that node.
    pub failing_within_spread: Option<usize>,
}

/// Group |Δ| (node by node, `diff_abs`) and the failing nodes by angle, in the nodes' order of
/// first appearance; `spread` is the per-node orientation spread when it was run.
pub fn by_angle(nodes: &[Node], diff_abs: &[f64], failing: &[usize], spread: Option<&[f64]>) -> Vec<AngleRow> {
    let mut angles: Vec<f64> = Vec::new();
    for n in nodes {
        if !angles.contains(&n.angle_deg) {
            angles.push(n.angle_deg);
        }
    }
    angles
        .into_iter()
        .map(|a| {
            let idx: Vec<usize> = (0..nodes.len()).filter(|&i| nodes[i].angle_deg == a).collect();
            let fail: Vec<usize> = failing.iter().copied().filter(|&i| nodes[i].angle_deg == a).collect();
            let speeds: Vec<f64> = fail.iter().map(|&i| nodes[i].speed_m_s).collect();
            let mut spins: Vec<f64> = Vec::new();
            for &i in &fail {
                if !spins.contains(&nodes[i].spin_y_rad_s) {
                    spins.push(nodes[i].spin_y_rad_s);
                }
            }
            spins.sort_by(|x, y| x.total_cmp(y));
            let sp: Option<Vec<f64>> = spread.map(|s| idx.iter().map(|&i| s[i]).collect());
            AngleRow {
                angle_deg: a,
                nodes: idx.len(),
                failing: fail.len(),
                max_abs: idx.iter().map(|&i| diff_abs[i]).fold(0.0, f64::max),
                mean_abs: idx.iter().map(|&i| diff_abs[i]).sum::<f64>() / idx.len().max(1) as f64,
                failing_speeds: (!speeds.is_empty()).then(|| {
                    (speeds.iter().copied().fold(f64::INFINITY, f64::min), speeds.iter().copied().fold(0.0, f64::max))
                }),
                failing_spins: spins,
                spread_max: sp.as_ref().map(|v| v.iter().copied().fold(0.0, f64::max)),
                spread_mean: sp.as_ref().map(|v| v.iter().sum::<f64>() / v.len().max(1) as f64),
                failing_within_spread: spread.map(|s| fail.iter().filter(|&&i| diff_abs[i] <= s[i]).count()),
            }
        })
        .collect()
}

/// The safety values a set of candidates needs (s/4, s/2, s, 2s each), ascending, distinct.
pub fn safety_values(candidates: &[f64]) -> Vec<f64> {
    let mut v: Vec<f64> = candidates.iter().flat_map(|&s| [0.25 * s, 0.5 * s, s, 2.0 * s]).collect();
    v.sort_by(|a, b| a.total_cmp(b));
    v.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs());
    v
}

/// Root in [0, h] of the cubic Hermite interpolant of a gap g with rates v at both ends
/// (g0 and g1 of opposite sign or g1 = 0), by bisection; returns the time offset.
pub fn hermite_root(g0: f64, v0: f64, g1: f64, v1: f64, h: f64) -> f64 {
    let p = |s: f64| {
        let (s2, s3) = (s * s, s * s * s);
        (2.0 * s3 - 3.0 * s2 + 1.0) * g0
            + (s3 - 2.0 * s2 + s) * h * v0
            + (-2.0 * s3 + 3.0 * s2) * g1
            + (s3 - s2) * h * v1
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    let sign0 = g0 > 0.0;
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if (p(mid) > 0.0) == sign0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi) * h
}

/// The first contact interval of a gap history (t, gap, gap rate), interpolated: (t_in, t_out).
pub fn contact_interval(samples: &[(f64, f64, f64)]) -> Option<(f64, f64)> {
    let mut t_in = None;
    for w in samples.windows(2) {
        let ((t0, g0, v0), (t1, g1, v1)) = (w[0], w[1]);
        let h = t1 - t0;
        if h <= 0.0 {
            continue;
        }
        match t_in {
            None if g0 > 0.0 && g1 <= 0.0 => t_in = Some(t0 + hermite_root(g0, v0, g1, v1, h)),
            Some(a) if g0 <= 0.0 && g1 > 0.0 => return Some((a, t0 + hermite_root(g0, v0, g1, v1, h))),
            _ => {}
        }
    }
    None
}

/// One Hertz case of the bare carrier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HertzRow {
    pub safety: f64,
    pub speed_m_s: f64,
    pub angle_deg: f64,
    pub dt_s: f64,
    pub steps: u64,
    /// Steps inside the (interpolated) contact.
    pub contact_steps: f64,
    pub analytic_s: f64,
    /// Contact duration from the interpolated zero crossings of the gap.
    pub contact_s: f64,
    pub contact_rel_err: f64,
    /// The outcome's `contact_duration_s` (t_off − first contact, whole steps).
    pub outcome_contact_s: f64,
    pub outcome_contact_rel_err: f64,
    pub restitution_normal: f64,
    pub restitution_err: f64,
    pub wall_time_s: f64,
}

/// The undamped, frictionless bare carrier of `params` on the elastic wall.
pub fn bare_carrier_config(
    params: &ParamSet,
    speed_m_s: f64,
    angle_rad: f64,
    safety: f64,
    settle_s: f64,
) -> ImpactConfig {
    let mut p = params.clone();
    p.damping.normal = 0.0;
    p.damping.tangential = 0.0;
    p.friction = 0.0;
    let mut cfg = ImpactConfig::new(p, speed_m_s, angle_rad);
    cfg.api_count = Some(0);
    cfg.wall = WallKind::Elastic;
    cfg.settings = DemSettings { settle_s, dt_safety: safety, readings_after_off_s: vec![], ..DemSettings::default() };
    cfg
}

/// Analytic Hertz contact time of the carrier on the wall at normal speed v_n.
pub fn hertz_time(params: &ParamSet, normal_speed_m_s: f64) -> f64 {
    let e_star = crate::physics::mixing::effective_youngs_modulus(&params.carrier, &params.wall);
    let (m, r) = (params.carrier.mass_kg, params.carrier.radius_m());
    HERTZ_CONSTANT * (m * m / (r * e_star * e_star * normal_speed_m_s)).powf(0.2)
}

/// Run one Hertz case (every step dumped; the contact found by interpolating the gap).
pub fn hertz_case(
    params: &ParamSet,
    speed_m_s: f64,
    angle_rad: f64,
    safety: f64,
    settle_s: f64,
) -> Result<HertzRow, DemError> {
    let cfg = bare_carrier_config(params, speed_m_s, angle_rad, safety, settle_s);
    let r = params.carrier.radius_m();
    let mut samples: Vec<(f64, f64, f64)> = Vec::new();
    // An interval far below dt: a snapshot at every step.
    let out = dem::simulate_with_dump(&cfg, 1e-18, &mut |s: &dem::Snapshot| {
        samples.push((s.time_s, s.positions_m[0][2] - r, s.velocities_m_s[0][2]));
    })?;
    let analytic = hertz_time(params, speed_m_s * angle_rad.sin());
    let contact = contact_interval(&samples).map_or(f64::NAN, |(a, b)| b - a);
    let e_n = out.restitution_normal.unwrap_or(f64::NAN);
    Ok(HertzRow {
        safety,
        speed_m_s,
        angle_deg: angle_rad.to_degrees(),
        dt_s: out.dt_s,
        steps: out.steps,
        contact_steps: contact / out.dt_s,
        analytic_s: analytic,
        contact_s: contact,
        contact_rel_err: contact / analytic - 1.0,
        outcome_contact_s: out.contact_duration_s,
        outcome_contact_rel_err: out.contact_duration_s / analytic - 1.0,
        restitution_normal: e_n,
        restitution_err: e_n - 1.0,
        wall_time_s: out.wall_time_s,
    })
}

/// Cost of one safety value over the grid (study seed only).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cost {
    pub safety: f64,
    pub impacts: usize,
    pub total_steps: u64,
    pub mean_steps: f64,
    /// Sum of the impacts' wall times (each on one core; cached runs keep their first time).
    pub total_wall_s: f64,
    pub mean_wall_s: f64,
    /// dt range over the grid [s].
    pub dt_min_s: f64,
    pub dt_max_s: f64,
}

/// The comparisons of one candidate s at one reading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Judged {
    pub reading: Reading,
    /// s, s/2, 2s against s/4 (2s missing when the engine refuses it).
    pub at_s: Option<Verdict>,
    pub at_half: Option<Verdict>,
    pub at_double: Option<Verdict>,
    /// s against s/4 by angle (failing: over the node bound).
    pub by_angle_s: Vec<AngleRow>,
    /// Each node's orientation spread at s/4 (max − min of η over the seeds).
    pub spread: Vec<f64>,
}

/// What the rule says of one candidate s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    pub safety: f64,
    /// One per reading judged (t_off + settle; the settled end when read).
    pub readings: Vec<Judged>,
    /// Largest |contact error| and |e_n − 1| of the Hertz cases at s.
    pub hertz_contact_max: Option<f64>,
    pub hertz_en_max: Option<f64>,
    /// (a) and (b) at s at every reading.
    pub eta_ok: bool,
    /// (c).
    pub hertz_ok: bool,
    /// Why a comparison is missing.
    pub notes: Vec<String>,
}

/// Everything the study produced.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Report {
    pub preset: String,
    pub wall: WallKind,
    pub api_count: u32,
    pub seeds: Vec<u64>,
    /// The impacts' settings (their `dt_safety` is each run's own).
    pub settings: DemSettings,
    pub readings: Vec<Reading>,
    pub safety_values: Vec<f64>,
    /// Safety values the engine refused, with its message.
    pub refused: Vec<(f64, String)>,
    pub nodes: Vec<Node>,
    pub runs: Vec<Run>,
    pub hertz: Vec<HertzRow>,
    pub cost: Vec<Cost>,
    pub candidates: Vec<Candidate>,
    /// The candidate the rule picks (largest passing), if any.
    pub pick: Option<f64>,
    pub grid_wall_s: f64,
}

fn grid_config(o: &StudyOptions, node: &Node, safety: f64, seed: u64) -> ImpactConfig {
    let mut cfg = ImpactConfig::new(o.params.clone(), node.speed_m_s, node.angle_rad);
    cfg.spin_y_rad_s = node.spin_y_rad_s;
    cfg.wall = o.wall;
    cfg.seed = seed;
    // A settled run also reads η at t_off + settle (its first reading); one read at t_off +
    // settle stops there.
    let early = if o.reads_settled() { vec![o.settings.settle_s] } else { vec![] };
    cfg.settings = DemSettings { dt_safety: safety, readings_after_off_s: early, ..o.settings.clone() };
    cfg
}

fn cache_key(cfg: &ImpactConfig) -> String {
    format!("{}|{}", env!("CARGO_PKG_VERSION"), serde_json::to_string(cfg).unwrap_or_default())
}

/// Why the study could not be run.
#[derive(Debug, thiserror::Error)]
pub enum DtStudyError {
    #[error("--candidates: give positive safety factors, e.g. 1,0.5")]
    Candidates,
    #[error("--seeds: give at least one orientation seed (two or more for the node bound)")]
    Seeds,
    #[error("Hertz check at safety {safety}, {speed_m_s} m/s, {angle_deg}°: {source}")]
    Hertz { safety: f64, speed_m_s: f64, angle_deg: f64, source: DemError },
    #[error("cannot open the cache {}: {source}", path.display())]
    OpenCache { path: PathBuf, source: std::io::Error },
    /// One grid impact failed.
    #[error("{speed_m_s} m/s {angle_deg}° w_y {spin_y_rad_s} safety {safety} seed {seed}: {source}")]
    Run { speed_m_s: f64, angle_deg: f64, spin_y_rad_s: f64, safety: f64, seed: u64, source: DemError },
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    #[error("writing the cache: {0}")]
    WriteCache(std::io::Error),
}

/// Run the study: the Hertz checks (which also say which safety values the engine accepts),
/// the grid through the one runner, then the rule.
pub fn run(o: &StudyOptions) -> Result<Report, DtStudyError> {
    if o.candidates.is_empty() || o.candidates.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(DtStudyError::Candidates);
    }
    if o.seeds.is_empty() {
        return Err(DtStudyError::Seeds);
    }
    let Hertz { safeties, refused, rows: hertz } = hertz_checks(o, &safety_values(&o.candidates))?;
    let nodes = grid_nodes(o);
    let jobs = if o.skip_grid { Vec::new() } else { grid_jobs(o, &safeties, nodes.len()) };
    let (runs, grid_wall_s) = grid_runs(o, &nodes, &jobs)?;
    let stats = NodeStats::new(&runs, nodes.len());
    let api_count = runs.first().map_or(o.params.api_count, |r| r.api_count);
    let cost: Vec<Cost> = safeties.iter().filter_map(|&s| cost_at(&runs, s)).collect();
    let candidates: Vec<Candidate> =
        o.candidates.iter().map(|&s| candidate(o, s, &nodes, &stats, &refused, &hertz)).collect();
    let pick = candidates
        .iter()
        .filter(|c| c.eta_ok && c.hertz_ok)
        .map(|c| c.safety)
        .fold(None, |b: Option<f64>, s| Some(b.map_or(s, |b| b.max(s))));

    Ok(Report {
        preset: o.params.name.clone(),
        wall: o.wall,
        api_count,
        seeds: o.seeds.clone(),
        settings: o.settings.clone(),
        readings: o.readings(),
        safety_values: safeties,
        refused,
        nodes,
        runs,
        hertz,
        cost,
        candidates,
        pick,
        grid_wall_s,
    })
}

/// η of every node at a safety value and reading: the mean over its seeds, and the spread
/// (max − min over them; NaN with one seed).
struct NodeStats<'a> {
    runs: &'a [Run],
    nodes: usize,
}

impl<'a> NodeStats<'a> {
    fn new(runs: &'a [Run], nodes: usize) -> Self {
        NodeStats { runs, nodes }
    }

    /// (mean, spread) per node; `None` without runs at `s`.
    fn at(&self, s: f64, reading: Reading) -> Option<(Vec<f64>, Vec<f64>)> {
        let mut per: Vec<Vec<f64>> = vec![Vec::new(); self.nodes];
        for r in self.runs.iter().filter(|r| same_safety(r.safety, s)) {
            per[r.node].push(r.eta_at(reading));
        }
        if per.iter().all(|v| v.is_empty()) {
            return None;
        }
        let mean = per.iter().map(|v| v.iter().sum::<f64>() / v.len() as f64).collect();
        let spread = per
            .iter()
            .map(|v| {
                if v.len() < 2 {
                    f64::NAN
                } else {
                    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                        - v.iter().copied().fold(f64::INFINITY, f64::min)
                }
            })
            .collect();
        Some((mean, spread))
    }
}

fn same_safety(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b
}

/// What the Hertz checks gave: the safety values the engine accepted, those it refused (with
/// its message), and the rows.
struct Hertz {
    safeties: Vec<f64>,
    refused: Vec<(f64, String)>,
    rows: Vec<HertzRow>,
}

/// The bare carrier's Hertz cases at every wanted safety value, smallest first; a value the
/// engine refuses is noted and left out of the grid.
fn hertz_checks(o: &StudyOptions, wanted: &[f64]) -> Result<Hertz, DtStudyError> {
    let mut h = Hertz { safeties: Vec::new(), refused: Vec::new(), rows: Vec::new() };
    'safety: for &s in wanted {
        for &v in &o.hertz_speeds_m_s {
            for &a in &o.hertz_angles_rad {
                match hertz_case(&o.params, v, a, s, o.settings.settle_s) {
                    Ok(r) => h.rows.push(r),
                    Err(DemError::Config(m)) => {
                        h.refused.push((s, m));
                        continue 'safety;
                    }
                    Err(source) => {
                        return Err(DtStudyError::Hertz { safety: s, speed_m_s: v, angle_deg: a.to_degrees(), source })
                    }
                }
            }
        }
        h.safeties.push(s);
    }
    Ok(h)
}

/// The grid's nodes, speed-major.
fn grid_nodes(o: &StudyOptions) -> Vec<Node> {
    let mut nodes = Vec::new();
    for &v in &o.speeds_m_s {
        for &a in &o.angles_rad {
            for &w in &o.spins_y_rad_s {
                nodes.push(Node {
                    speed_m_s: v,
                    angle_rad: a,
                    angle_deg: (a.to_degrees() * 1e9).round() / 1e9,
                    spin_y_rad_s: w,
                });
            }
        }
    }
    nodes
}

/// The grid's impacts (node, safety, seed): every safety value at every seed, the smallest
/// safety (most expensive) first, for the load balance.
fn grid_jobs(o: &StudyOptions, safeties: &[f64], nodes: usize) -> Vec<(usize, f64, u64)> {
    let mut jobs: Vec<(usize, f64, u64)> = Vec::new();
    for &s in safeties {
        for &seed in &o.seeds {
            jobs.extend((0..nodes).map(|i| (i, s, seed)));
        }
    }
    jobs
}

/// One line of the cache: the impact's key (crate version and full config) and its run.
#[derive(Serialize, Deserialize)]
struct CacheLine<R> {
    key: String,
    run: R,
}

/// The grid's cache, written as the runner hands the runs over.
struct GridCache<'a> {
    file: Option<JsonLines>,
    keys: &'a [String],
}

impl Store<Run> for GridCache<'_> {
    type Error = std::io::Error;
    fn keep(&mut self, job: usize, run: &Run) -> std::io::Result<()> {
        match &mut self.file {
            Some(f) => f.append(&CacheLine { key: self.keys[job].clone(), run }),
            None => Ok(()),
        }
    }
}

/// Every grid impact, in job order: cached ones read back, the others run (the one runner,
/// `crate::batch`) and cached as they finish; and the wall time of the grid.
fn grid_runs(o: &StudyOptions, nodes: &[Node], jobs: &[(usize, f64, u64)]) -> Result<(Vec<Run>, f64), DtStudyError> {
    let config = |k: usize| grid_config(o, &nodes[jobs[k].0], jobs[k].1, jobs[k].2);
    let keys: Vec<String> = (0..jobs.len()).map(|k| cache_key(&config(k))).collect();
    let cached: HashMap<String, Run> = match &o.cache {
        Some(path) => JsonLines::read::<CacheLine<Run>>(path).into_iter().map(|c| (c.key, c.run)).collect(),
        None => HashMap::new(),
    };
    let todo: Vec<usize> = (0..jobs.len()).filter(|&k| !cached.contains_key(&keys[k])).collect();
    let file = match &o.cache {
        Some(path) => {
            Some(JsonLines::open(path).map_err(|source| DtStudyError::OpenCache { path: path.clone(), source })?)
        }
        None => None,
    };
    let mut store = GridCache { file, keys: &keys };
    let label = format!("dt-study {} {}", o.params.name, o.wall);
    let bar = o.progress.then(|| Bar {
        label: &label,
        unit: "impacts",
        total: jobs.len(),
        done_before: jobs.len() - todo.len(),
    });
    let clock = Instant::now();
    let one = |k: usize| -> Result<Run, DtStudyError> {
        let (i, safety, seed) = jobs[k];
        let out = dem::simulate(&config(k)).map_err(|source| DtStudyError::Run {
            speed_m_s: nodes[i].speed_m_s,
            angle_deg: nodes[i].angle_deg,
            spin_y_rad_s: nodes[i].spin_y_rad_s,
            safety,
            seed,
            source,
        })?;
        Ok(Run {
            node: i,
            safety,
            seed,
            eta: out.detached_fraction,
            eta_early: o.reads_settled().then(|| out.readings.first().map_or(f64::NAN, |r| r.detached_fraction)),
            detached_count: out.detached_count,
            api_count: out.api_count,
            restitution_normal: out.restitution_normal,
            t_off_s: out.t_off_s,
            dt_s: out.dt_s,
            steps: out.steps,
            wall_time_s: out.wall_time_s,
            hit_time_cap: out.hit_time_cap,
        })
    };
    let mut ran = batch::run(&todo, one, &mut store, bar);
    let grid_wall_s = clock.elapsed().as_secs_f64();
    if let Some((_, e, _)) = ran.first_failure() {
        return Err(e);
    }
    if let Some(e) = ran.store_error {
        return Err(DtStudyError::WriteCache(e));
    }
    let runs = (0..jobs.len())
        .map(|k| ran.results.remove(&k).unwrap_or_else(|| Run { node: jobs[k].0, ..cached[&keys[k]].clone() }))
        .collect();
    Ok((runs, grid_wall_s))
}

/// Cost of safety `s` over the grid (every seed); `None` without runs there.
fn cost_at(runs: &[Run], s: f64) -> Option<Cost> {
    let rs: Vec<&Run> = runs.iter().filter(|r| same_safety(r.safety, s)).collect();
    if rs.is_empty() {
        return None;
    }
    let steps: u64 = rs.iter().map(|r| r.steps).sum();
    let wall: f64 = rs.iter().map(|r| r.wall_time_s).sum();
    Some(Cost {
        safety: s,
        impacts: rs.len(),
        total_steps: steps,
        mean_steps: steps as f64 / rs.len() as f64,
        total_wall_s: wall,
        mean_wall_s: wall / rs.len() as f64,
        dt_min_s: rs.iter().map(|r| r.dt_s).fold(f64::INFINITY, f64::min),
        dt_max_s: rs.iter().map(|r| r.dt_s).fold(0.0, f64::max),
    })
}

/// Candidate s judged: s, s/2 and 2s against s/4 at every reading, by angle, and its Hertz
/// errors.
fn candidate(
    o: &StudyOptions,
    s: f64,
    nodes: &[Node],
    stats: &NodeStats,
    refused: &[(f64, String)],
    hertz: &[HertzRow],
) -> Candidate {
    let mut notes = Vec::new();
    if !o.skip_grid && stats.at(0.25 * s, Reading::AfterOff).is_none() {
        notes.push(format!("no runs at the ¼ step {}", 0.25 * s));
    }
    if let Some((_, m)) = refused.iter().find(|(x, _)| same_safety(*x, 2.0 * s)) {
        notes.push(format!("2s = {} refused by the engine: {m}", 2.0 * s));
    }
    let readings: Vec<Judged> = o
        .readings()
        .into_iter()
        .map(|reading| {
            let reference = if o.skip_grid { None } else { stats.at(0.25 * s, reading) };
            let spread = reference.as_ref().map_or_else(Vec::new, |r| r.1.clone());
            let verdict = |k: f64| -> Option<Verdict> {
                let (r, sp) = reference.as_ref()?;
                let (t, _) = stats.at(k * s, reading)?;
                Some(judge(&t, r, sp, k * s, 0.25 * s))
            };
            let (at_s, at_half, at_double) = (verdict(1.0), verdict(0.5), verdict(2.0));
            let by_angle_s = match (&at_s, &reference, stats.at(s, reading)) {
                (Some(v), Some((r, sp)), Some((t, _))) => {
                    let abs: Vec<f64> = t.iter().zip(r).map(|(a, b)| (a - b).abs()).collect();
                    by_angle(nodes, &abs, &v.over_bound, Some(sp))
                }
                _ => Vec::new(),
            };
            Judged { reading, at_s, at_half, at_double, by_angle_s, spread }
        })
        .collect();
    let hs: Vec<&HertzRow> = hertz.iter().filter(|h| same_safety(h.safety, s)).collect();
    let hertz_contact_max = (!hs.is_empty()).then(|| hs.iter().map(|h| h.contact_rel_err.abs()).fold(0.0, f64::max));
    let hertz_en_max = (!hs.is_empty()).then(|| hs.iter().map(|h| h.restitution_err.abs()).fold(0.0, f64::max));
    let hertz_ok =
        matches!((hertz_contact_max, hertz_en_max), (Some(c), Some(e)) if c <= HERTZ_TOLERANCE && e <= HERTZ_TOLERANCE);
    let eta_ok = !readings.is_empty() && readings.iter().all(|j| j.at_s.as_ref().is_some_and(Verdict::ok));
    Candidate { safety: s, readings, hertz_contact_max, hertz_en_max, eta_ok, hertz_ok, notes }
}

fn node_label(n: &Node) -> String {
    format!("{} m/s {}° w_y {:e}", n.speed_m_s, n.angle_deg, n.spin_y_rad_s)
}

fn reading_label(r: &Report, reading: Reading) -> String {
    match reading {
        Reading::AfterOff => format!("t_off + {} µs", r.settings.settle_s * 1e6),
        Reading::Settled => format!(
            "the settled end (cap {:.0} µs, μ_r = {})",
            r.settings.max_time_s * 1e6,
            r.settings.rolling_resistance
        ),
    }
}

/// The report as markdown (what the command prints).
pub fn markdown(r: &Report) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let n = r.api_count.max(1) as f64;
    let readings: Vec<String> = r.readings.iter().map(|&x| reading_label(r, x)).collect();
    let _ = writeln!(
        s,
        "Time-step study: {} {} wall, {} nodes × seeds {:?}, η read at {}; safety values {:?}",
        r.preset,
        r.wall,
        r.nodes.len(),
        r.seeds,
        readings.join(" and at "),
        r.safety_values
    );
    let _ = writeln!(
        s,
        "Rule: (a) grid-mean |Δη| against the ¼ step ≤ {MEAN_TOLERANCE} ({:.2} APIs of {}) and (b) no node's |Δη| above max({NODE_FLOOR}, {SPREAD_FACTOR} × its orientation spread), at every reading; (c) Hertz contact time and e_n within {} %. η of a node: the mean over its seeds; its spread: max − min over them at the ¼ step.\n",
        MEAN_TOLERANCE * n,
        r.api_count,
        HERTZ_TOLERANCE * 100.0
    );
    for (x, m) in &r.refused {
        let _ = writeln!(s, "safety {x} refused by the engine: {m}\n");
    }
    if !r.nodes.is_empty() && !r.runs.is_empty() {
        for (k, &reading) in r.readings.iter().enumerate() {
            let _ = writeln!(s, "**η at {}** (APIs of {}):\n", readings[k], r.api_count);
            let _ = writeln!(s, "| candidate s | compared | mean \\|Δη\\| | (a) | max \\|Δη\\| | APIs | p99 \\|Δη\\| | mean Δη | nodes > {MEAN_TOLERANCE} | nodes over the bound (b) | worst node |");
            let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
            for c in &r.candidates {
                let Some(j) = c.readings.iter().find(|j| j.reading == reading) else { continue };
                for (name, v) in [("s", &j.at_s), ("s/2", &j.at_half), ("2s", &j.at_double)] {
                    match v {
                        Some(v) => {
                            let x = &v.cmp;
                            let _ = writeln!(
                                s,
                                "| {} | {name} = {} vs {} | {:.5} | {} | {:.4} | {:.0} | {:.4} | {:+.5} | {} of {} | {} | {} |",
                                c.safety,
                                x.test_safety,
                                x.reference_safety,
                                x.mean_abs,
                                if v.mean_ok { "yes" } else { "no" },
                                x.max_abs,
                                x.max_abs * n,
                                x.p99_abs,
                                x.mean_signed,
                                x.failing.len(),
                                x.nodes,
                                v.over_bound.len(),
                                x.worst.map_or("-".into(), |i| node_label(&r.nodes[i]))
                            );
                        }
                        None => {
                            let _ = writeln!(s, "| {} | {name} | n/a | | | | | | | | |", c.safety);
                        }
                    }
                }
            }
            s.push('\n');
            for c in &r.candidates {
                let Some(j) = c.readings.iter().find(|j| j.reading == reading) else { continue };
                if j.by_angle_s.is_empty() {
                    continue;
                }
                let _ = writeln!(
                    s,
                    "s = {} against s/4 = {}, by angle (APIs; failing: over the bound (b); spread = max − min over the seeds at s/4):\n",
                    c.safety,
                    0.25 * c.safety
                );
                let _ = writeln!(s, "| angle | nodes | failing | failing speeds [m/s] | failing w_y | max \\|Δ\\| | mean \\|Δ\\| | spread max | spread mean |");
                let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
                for a in &j.by_angle_s {
                    let opt = |x: Option<f64>| {
                        x.filter(|v| v.is_finite()).map_or("-".to_string(), |v| format!("{:.1}", v * n))
                    };
                    let _ = writeln!(
                        s,
                        "| {}° | {} | {} | {} | {} | {:.0} | {:.2} | {} | {} |",
                        a.angle_deg,
                        a.nodes,
                        a.failing,
                        a.failing_speeds.map_or("-".into(), |(lo, hi)| format!("{lo}–{hi}")),
                        if a.failing_spins.is_empty() {
                            "-".into()
                        } else {
                            a.failing_spins.iter().map(|w| format!("{w:e}")).collect::<Vec<_>>().join(", ")
                        },
                        a.max_abs * n,
                        a.mean_abs * n,
                        opt(a.spread_max),
                        opt(a.spread_mean)
                    );
                }
                let sp: Vec<f64> = j.spread.iter().copied().filter(|x| x.is_finite()).collect();
                if !sp.is_empty() {
                    let _ = writeln!(
                        s,
                        "\nOrientation spread at s/4 = {}: max {:.4} ({:.0} APIs), p99 {:.4}, mean {:.4}\n",
                        0.25 * c.safety,
                        sp.iter().copied().fold(0.0, f64::max),
                        sp.iter().copied().fold(0.0, f64::max) * n,
                        percentile(&sp, 99.0),
                        sp.iter().sum::<f64>() / sp.len() as f64
                    );
                }
            }
        }
        for c in &r.candidates {
            for note in &c.notes {
                let _ = writeln!(s, "s = {}: {note}", c.safety);
            }
        }
        let caps = r.runs.iter().filter(|x| x.hit_time_cap).count();
        if caps > 0 {
            let _ = writeln!(s, "\n{caps} of {} runs reached the time cap", r.runs.len());
        }
    }
    let _ = writeln!(
        s,
        "\nHertz check (bare carrier, γn = γt = 0, μ = 0, elastic wall; analytic t = {HERTZ_CONSTANT:.6} (m*²/(R* E*² v_n))^(1/5); contact from interpolated gap crossings; outcome = t_off − first contact in whole steps):\n"
    );
    let _ = writeln!(s, "| safety | v [m/s] | angle | dt [ns] | steps in contact | analytic [µs] | contact err | outcome err | e_n − 1 |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for h in &r.hertz {
        let _ = writeln!(
            s,
            "| {} | {} | {}° | {:.3} | {:.1} | {:.5} | {:+.2e} | {:+.2e} | {:+.2e} |",
            h.safety,
            h.speed_m_s,
            h.angle_deg.round(),
            h.dt_s * 1e9,
            h.contact_steps,
            h.analytic_s * 1e6,
            h.contact_rel_err,
            h.outcome_contact_rel_err,
            h.restitution_err
        );
    }
    if !r.cost.is_empty() {
        let _ = writeln!(s, "\nCost over the grid (every seed; wall time = sum of per-impact times, one core each):\n");
        let _ =
            writeln!(s, "| safety | impacts | dt [ns] | mean steps | total steps | mean wall [s] | total wall [s] |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|");
        for c in &r.cost {
            let _ = writeln!(
                s,
                "| {} | {} | {:.3}–{:.3} | {:.0} | {} | {:.3} | {:.0} |",
                c.safety,
                c.impacts,
                c.dt_min_s * 1e9,
                c.dt_max_s * 1e9,
                c.mean_steps,
                c.total_steps,
                c.mean_wall_s,
                c.total_wall_s
            );
        }
        let _ = writeln!(s, "\ngrid elapsed {:.0} s", r.grid_wall_s);
    }
    let _ = writeln!(s, "\n| candidate s | (a) and (b) at s, every reading | Hertz max contact err | Hertz max \\|e_n − 1\\| | (c) Hertz ≤ {} % | passes |", HERTZ_TOLERANCE * 100.0);
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for c in &r.candidates {
        let eta = c
            .readings
            .iter()
            .map(|j| match &j.at_s {
                Some(v) if v.ok() => "yes".to_string(),
                Some(v) => format!(
                    "no ({}mean {:.5}, {} nodes over the bound)",
                    if r.readings.len() > 1 { format!("{}: ", reading_label(r, j.reading)) } else { String::new() },
                    v.cmp.mean_abs,
                    v.over_bound.len()
                ),
                None => "n/a".into(),
            })
            .collect::<Vec<_>>()
            .join("; ");
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            c.safety,
            eta,
            c.hertz_contact_max.map_or("n/a".into(), |x| format!("{x:.2e}")),
            c.hertz_en_max.map_or("n/a".into(), |x| format!("{x:.2e}")),
            if c.hertz_ok { "yes" } else { "no" },
            if c.eta_ok && c.hertz_ok { "**yes**" } else { "no" }
        );
    }
    let _ = writeln!(
        s,
        "\nrule (the largest s that passes (a), (b) and (c)): {}",
        r.pick.map_or("NO candidate passes".to_string(), |p| format!("dt_safety = {p}"))
    );
    s
}

/// Every run as CSV (`eta_early`: η at t_off + settle of a run read at the settled end).
pub fn csv(r: &Report) -> String {
    let mut s = String::from("speed_m_s,angle_deg,spin_y_rad_s,safety,seed,eta,eta_early,detached_count,api_count,restitution_normal,t_off_s,dt_s,steps,wall_time_s,hit_time_cap\n");
    for x in &r.runs {
        let n = &r.nodes[x.node];
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            n.speed_m_s,
            n.angle_deg,
            n.spin_y_rad_s,
            x.safety,
            x.seed,
            x.eta,
            x.eta_early.map_or(String::new(), |v| v.to_string()),
            x.detached_count,
            x.api_count,
            x.restitution_normal.map_or(String::new(), |v| v.to_string()),
            x.t_off_s.map_or(String::new(), |v| v.to_string()),
            x.dt_s,
            x.steps,
            x.wall_time_s,
            x.hit_time_cap
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentile() {
        let v: Vec<f64> = (1..=100).map(|i| i as f64).collect();
        assert_eq!(percentile(&v, 99.0), 99.0);
        assert_eq!(percentile(&v, 100.0), 100.0);
        assert_eq!(percentile(&v, 0.0), 1.0);
        // 5 values: rank ceil(0.99 · 5) = 5 → the largest; ceil(0.5 · 5) = 3 → the median.
        assert_eq!(percentile(&[3.0, 1.0, 5.0, 2.0, 4.0], 99.0), 5.0);
        assert_eq!(percentile(&[3.0, 1.0, 5.0, 2.0, 4.0], 50.0), 3.0);
        assert!(percentile(&[], 50.0).is_nan());
    }

    #[test]
    fn compare_by_hand() {
        // In APIs of 882: 0, +3, −5, +4.41 (exactly the tolerance), +12.
        let n = 882.0;
        let reference = [0.1, 0.2, 0.3, 0.4, 0.5];
        let d = [0.0, 3.0 / n, -5.0 / n, 0.005, 12.0 / n];
        let test: Vec<f64> = reference.iter().zip(d).map(|(r, d)| r + d).collect();
        let c = compare(&test, &reference, MEAN_TOLERANCE, 0.5, 0.125);
        assert!((c.max_abs - 12.0 / n).abs() < 1e-12);
        assert_eq!(c.worst, Some(4));
        assert_eq!(c.failing, vec![2, 4]); // 5 and 12 APIs fail, 4.41 passes
        let mean_abs = (3.0 / n + 5.0 / n + 0.005 + 12.0 / n) / 5.0;
        assert!((c.mean_abs - mean_abs).abs() < 1e-12);
        let mean_signed = (3.0 / n - 5.0 / n + 0.005 + 12.0 / n) / 5.0;
        assert!((c.mean_signed - mean_signed).abs() < 1e-12);
        assert!((c.p99_abs - 12.0 / n).abs() < 1e-12);
    }

    #[test]
    fn the_rule_judges_the_grid_mean_and_each_node_against_its_spread() {
        // Five nodes; spreads 0.01, 0.02, NaN (one seed), 0.05, 0.
        let reference = [0.5; 5];
        let spread = [0.01, 0.02, f64::NAN, 0.05, 0.0];
        // |Δ| 0.03 (= the floor: passes), 0.041 (> 2 × 0.02 = 0.04: fails), 0.031 (NaN spread:
        // the floor bounds it, fails), 0.09 (≤ 2 × 0.05: passes), 0: mean 0.0384 > 0.005.
        let test = [0.53, 0.459, 0.531, 0.59, 0.5];
        let v = judge(&test, &reference, &spread, 1.0, 0.25);
        assert_eq!(v.over_bound, vec![1, 2]);
        assert!(!v.mean_ok && !v.ok());
        // Small, spread-sized differences everywhere: the mean passes, so does every node.
        let test = [0.504, 0.496, 0.5, 0.51, 0.499];
        let v = judge(&test, &reference, &spread, 1.0, 0.25);
        assert!(v.mean_ok && v.over_bound.is_empty() && v.ok(), "{v:?}");
        // One node far off while the mean stays small: (b) alone fails it.
        let reference = [0.5; 20];
        let mut test = [0.5; 20];
        test[7] = 0.58;
        let v = judge(&test, &reference, &[0.01; 20], 1.0, 0.25);
        assert!(v.mean_ok && v.over_bound == vec![7] && !v.ok());
    }

    #[test]
    fn a_settled_run_has_both_readings() {
        let r = Run {
            node: 0,
            safety: 1.0,
            seed: 1,
            eta: 0.9,
            eta_early: Some(0.6),
            detached_count: 0,
            api_count: 1,
            restitution_normal: None,
            t_off_s: None,
            dt_s: 1e-9,
            steps: 1,
            wall_time_s: 0.0,
            hit_time_cap: false,
        };
        assert_eq!((r.eta_at(Reading::AfterOff), r.eta_at(Reading::Settled)), (0.6, 0.9));
        let r = Run { eta_early: None, ..r };
        assert_eq!(r.eta_at(Reading::AfterOff), 0.9);
        let stats = NodeStats::new(std::slice::from_ref(&r), 2);
        assert!(stats.at(0.5, Reading::Settled).is_none());
        let (mean, spread) = stats.at(1.0, Reading::Settled).unwrap();
        assert_eq!(mean[0], 0.9);
        assert!(mean[1].is_nan() && spread[0].is_nan());
    }

    #[test]
    fn grouping_by_angle() {
        let nodes = [
            Node { speed_m_s: 1.0, angle_rad: 0.0, angle_deg: 5.0, spin_y_rad_s: 0.0 },
            Node { speed_m_s: 2.0, angle_rad: 0.0, angle_deg: 5.0, spin_y_rad_s: 1e5 },
            Node { speed_m_s: 3.0, angle_rad: 0.0, angle_deg: 5.0, spin_y_rad_s: -1e5 },
            Node { speed_m_s: 1.0, angle_rad: 0.0, angle_deg: 90.0, spin_y_rad_s: 0.0 },
        ];
        let abs = [0.001, 0.010, 0.020, 0.002];
        let spread = [0.0, 0.015, 0.010, 0.0];
        let rows = by_angle(&nodes, &abs, &[1, 2], Some(&spread));
        assert_eq!(rows.len(), 2);
        let r = &rows[0];
        assert_eq!((r.angle_deg, r.nodes, r.failing), (5.0, 3, 2));
        assert_eq!(r.failing_speeds, Some((2.0, 3.0)));
        assert_eq!(r.failing_spins, vec![-1e5, 1e5]);
        assert!((r.max_abs - 0.020).abs() < 1e-15 && (r.mean_abs - 0.031 / 3.0).abs() < 1e-15);
        assert_eq!(r.spread_max, Some(0.015));
        assert_eq!(r.failing_within_spread, Some(1)); // 0.010 ≤ 0.015 yes; 0.020 ≤ 0.010 no
        assert_eq!((rows[1].failing, rows[1].failing_speeds), (0, None));
    }

    #[test]
    fn safety_values_shared() {
        assert_eq!(safety_values(&[1.0, 0.5]), vec![0.125, 0.25, 0.5, 1.0, 2.0]);
    }

    #[test]
    fn hermite_root_of_a_line_and_a_parabola() {
        // g = 1 − 2t on [0, 1]: root 0.5.
        assert!((hermite_root(1.0, -2.0, -1.0, -2.0, 1.0) - 0.5).abs() < 1e-12);
        // g = t² − 0.25 on [0, 1] (cubic Hermite is exact for it): root 0.5.
        assert!((hermite_root(-0.25, 0.0, 0.75, 2.0, 1.0) - 0.5).abs() < 1e-12);
        // A contact interval from samples of g = (t − 1)(t − 3) − ... : a parabola below 0 on (1, 3).
        let s: Vec<(f64, f64, f64)> =
            (0..=8).map(|i| i as f64 * 0.5).map(|t| (t, (t - 1.0) * (t - 3.0), 2.0 * t - 4.0)).collect();
        let (a, b) = contact_interval(&s).unwrap();
        // Sample at t = 1 gives g = 0 (counts as contact): the entry crossing is at t0 + h = 1.
        assert!((a - 1.0).abs() < 1e-9 && (b - 3.0).abs() < 1e-9, "{a} {b}");
    }

    #[test]
    fn hertz_constant_is_the_integral() {
        // C = 2 ∫_0^1 dx / √(1 − x^{5/2}) · (15/16)^{2/5}; with x = 1 − u², dx = −2u du, the
        // integrand is 2u / √(1 − (1 − u²)^{5/2}), smooth at u = 0 (→ 2 / √(5/2)).
        let f = |u: f64| {
            if u == 0.0 {
                2.0 / 2.5f64.sqrt()
            } else {
                2.0 * u / (1.0 - (1.0 - u * u).powf(2.5)).sqrt()
            }
        };
        let m = 20_000;
        let h = 1.0 / m as f64;
        let mut sum = f(0.0) + f(1.0);
        for i in 1..m {
            sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        let integral = sum * h / 3.0;
        let c = 2.0 * integral * (15.0f64 / 16.0).powf(0.4);
        assert!((c - HERTZ_CONSTANT).abs() < 1e-7, "{c}");
    }
}
