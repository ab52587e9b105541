//! DEM engine: one carrier–API agglomerate hitting the wall z = 0, sphere by sphere
//! (docs/design.md §3, the paper's Section 2).
//!
//! - [`scene`]: the agglomerate at the Eq. 12 overlap on a seeded Fibonacci lattice, thinned to
//!   a coverage;
//! - [`agglomerate`]: the agglomerate taken from a finished impact, re-seated and re-impacted;
//! - [`bodies`]: the spheres' state, structure of arrays;
//! - [`neighbors`]: API–API Verlet list and wall candidate list;
//! - [`contact`]: the one pair kernel (normal, tangential, adhesion, rolling laws composed);
//! - [`forces`]: the contact stages — carrier–API batch (SIMD), API–API, wall;
//! - [`integrator`]: velocity Verlet;
//! - [`engine`]: the step that ties the stages together, and the engine's state;
//! - [`timestep`]: the time-step rule;
//! - [`outcome`]: the detachment test and the recorded outcome;
//! - [`counters`], [`timers`]: work counters and wall time per stage.
//!
//! The entry points are [`simulate`] and [`simulate_with_dump`]; [`simulate_agglomerate`] also
//! returns the agglomerate of the APIs still attached and can start from one (re-impact), and
//! [`repeat_impacts`] runs K successive impacts of one agglomerate. An impact is single-threaded
//! and holds no global state: run many in parallel (the sweep does, with rayon).

pub mod agglomerate;
pub mod bodies;
pub mod contact;
pub mod counters;
pub mod engine;
pub mod forces;
pub mod history;
pub mod integrator;
pub mod neighbors;
pub mod outcome;
pub mod scene;
pub mod timers;
pub mod timestep;

use serde::{Deserialize, Serialize};
use std::time::Instant;

use crate::params::{ParamError, ParamSet};
pub use agglomerate::{repeat_impacts, sequence_impacts, Agglomerate, RepeatImpact, RepeatOptions, Reseat};
pub use counters::Counters;
pub use engine::{Engine, Laws, OverlapMaxima};
pub use forces::carrier_api::KernelPath;
pub use forces::wall::WallFlags;
pub use outcome::{Outcome, Reading};
pub use timers::StageTimers;
pub use timestep::StepRule;

/// What the wall does (docs/design.md §3.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallKind {
    /// Every sphere meets the wall with the Table 1 damping (γn 0.3, γt 0.15); no wall adhesion.
    Elastic,
    /// An API that touches the wall is captured (fixed where it touched, still acting on the
    /// carrier and other APIs); the carrier meets the wall with the Table 1 damping.
    Sticky,
    /// Table 1's literal API–wall damping (γn 6e14, γt 6e20), for comparison with the paper.
    StickyDamping,
}

/// A name the DEM settings do not know: a wall kind or a developer flag.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NameError {
    #[error("unknown wall kind `{0}` (known: elastic, sticky, sticky-damping)")]
    WallKind(String),
    #[error("unknown {env} flag `{0}` (known: {known}, all)", env = DevFlags::ENV, known = DevFlags::NAMES.join(", "))]
    DevFlag(String),
}

impl std::str::FromStr for WallKind {
    type Err = NameError;
    fn from_str(s: &str) -> Result<Self, NameError> {
        match s {
            "elastic" => Ok(WallKind::Elastic),
            "sticky" => Ok(WallKind::Sticky),
            "sticky-damping" => Ok(WallKind::StickyDamping),
            o => Err(NameError::WallKind(o.to_string())),
        }
    }
}

impl std::fmt::Display for WallKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            WallKind::Elastic => "elastic",
            WallKind::Sticky => "sticky",
            WallKind::StickyDamping => "sticky-damping",
        })
    }
}

/// Numerical settings of the engine. `Default` gives the documented defaults (docs/dem.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DemSettings {
    /// η is read at t_off + settle [s] (default 2 µs).
    pub settle_s: f64,
    /// dt = dt_safety · τ_min (see [`timestep`]); default 0.5: the largest factor whose Hertz
    /// contact time stays within 0.1 %, and whose η moves no more than 0.25 against 0.125 does
    /// over the paper grid (`wallimpact-dem dt-study`, docs/dem.md).
    pub dt_safety: f64,
    /// Hard cap on simulated time, a safeguard only (reported when hit) [s]; default 100 µs.
    pub max_time_s: f64,
    /// Rolling-resistance coefficient μ_r (0 = off, as in the paper).
    pub rolling_resistance: f64,
    /// Extra η readings after t_off [s] (default 0, 1, 2, 5 µs). The run lasts until
    /// t_off + max(settle, largest reading); an empty list stops at t_off + settle.
    pub readings_after_off_s: Vec<f64>,
    /// Gap between the lowest sphere and the wall at t = 0 [m] (default 10 nm).
    pub initial_gap_m: f64,
    /// Verlet skin of the API–API list and margin of the wall candidate list [m] (0.25 µm).
    pub neighbor_skin_m: f64,
    /// Bare share h of a thinned start (coverage < 1): the missing load is a bare cap of area
    /// h · (1 − coverage) plus a uniform thinning (`dem::history`; 0 = uniform thinning, the
    /// coverage tables). Left out of the serialised settings while 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub bare_share: f64,
    /// Developer switches that turn the engine's skips off, to measure what each one saves
    /// (docs/dem-performance.md). All off by default, and left out of the serialised settings
    /// while all off.
    #[serde(skip_serializing_if = "DevFlags::is_off")]
    pub dev: DevFlags,
}

/// Developer switches, each turning one "skip what a scene doesn't need" off (docs/design.md §3.5). They
/// change the cost, never the physics: a run with any of them gives the same outcome (η, e_n,
/// counters aside) as the default, only slower. Settable here or, for the `wallimpact-dem`
/// binary, through the environment variable `WALLIMPACT_DEM_DEV` (comma-separated flag names,
/// e.g. `WALLIMPACT_DEM_DEV=all_api_pairs,fixed_end`; `all` sets every one), which the
/// `wallimpact-dem` binary reads ([`DevFlags::from_env`]) and OR-s into these fields; the
/// library itself never reads the environment. An unknown name is a [`NameError::DevFlag`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct DevFlags {
    /// Test every API–API pair every step (the Verlet list is still built, and every other
    /// pair is appended to it, so the live pairs are met in the same order).
    pub all_api_pairs: bool,
    /// Test every sphere against the wall every step (no wall candidate list).
    pub all_wall: bool,
    /// Evaluate the full pair law (distance, normal, adhesion, contact) for every tested pair,
    /// also beyond the adhesion cut-off, discarding the result there (it is zero).
    pub beyond_cutoff: bool,
    /// Do the spin arithmetic (relative surface velocity, torques, ω updates) even when nothing
    /// can spin (no initial spin, μ = 0, no rolling resistance).
    pub always_spin: bool,
    /// Do not stop after the last reading: run on to `max_time_s` (a fixed end time, as a code
    /// without the t_off rule must choose). The readings are taken at the same moments.
    pub fixed_end: bool,
    /// Carrier–API contacts one at a time instead of the four-lane batch (same bits, slower).
    pub scalar_pairs: bool,
    /// The four-lane batch without AVX2 (SSE2 only; same bits).
    pub no_avx2: bool,
}

impl DevFlags {
    /// Names accepted in `WALLIMPACT_DEM_DEV`.
    pub const NAMES: [&'static str; 7] =
        ["all_api_pairs", "all_wall", "beyond_cutoff", "always_spin", "fixed_end", "scalar_pairs", "no_avx2"];
    /// The environment variable read by [`DevFlags::from_env`].
    pub const ENV: &'static str = "WALLIMPACT_DEM_DEV";

    pub fn is_off(&self) -> bool {
        *self == DevFlags::default()
    }

    /// Parse a comma-separated list of flag names (`all` = every flag).
    pub fn parse(list: &str) -> Result<Self, NameError> {
        let mut f = DevFlags::default();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            match name {
                "all_api_pairs" => f.all_api_pairs = true,
                "all_wall" => f.all_wall = true,
                "beyond_cutoff" => f.beyond_cutoff = true,
                "always_spin" => f.always_spin = true,
                "fixed_end" => f.fixed_end = true,
                "scalar_pairs" => f.scalar_pairs = true,
                "no_avx2" => f.no_avx2 = true,
                "all" => {
                    f = DevFlags {
                        all_api_pairs: true,
                        all_wall: true,
                        beyond_cutoff: true,
                        always_spin: true,
                        fixed_end: true,
                        scalar_pairs: true,
                        no_avx2: true,
                    };
                }
                o => return Err(NameError::DevFlag(o.to_string())),
            }
        }
        Ok(f)
    }

    /// The flags in `WALLIMPACT_DEM_DEV` (none when it is unset or empty).
    pub fn from_env() -> Result<Self, NameError> {
        match std::env::var(Self::ENV) {
            Ok(s) => Self::parse(&s),
            Err(_) => Ok(DevFlags::default()),
        }
    }

    /// Every flag set in either.
    pub fn or(self, o: DevFlags) -> DevFlags {
        DevFlags {
            all_api_pairs: self.all_api_pairs || o.all_api_pairs,
            all_wall: self.all_wall || o.all_wall,
            beyond_cutoff: self.beyond_cutoff || o.beyond_cutoff,
            always_spin: self.always_spin || o.always_spin,
            fixed_end: self.fixed_end || o.fixed_end,
            scalar_pairs: self.scalar_pairs || o.scalar_pairs,
            no_avx2: self.no_avx2 || o.no_avx2,
        }
    }
}

impl Default for DemSettings {
    fn default() -> Self {
        DemSettings {
            settle_s: 2e-6,
            dt_safety: 0.5,
            max_time_s: 100e-6,
            rolling_resistance: 0.0,
            readings_after_off_s: vec![0.0, 1e-6, 2e-6, 5e-6],
            initial_gap_m: 10e-9,
            neighbor_skin_m: 0.25e-6,
            bare_share: 0.0,
            dev: DevFlags::default(),
        }
    }
}

/// One impact: the physics, the impact in the docs/design.md §2 frame, the wall and the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImpactConfig {
    pub params: ParamSet,
    pub speed_m_s: f64,
    /// From the wall plane: 0 = grazing, π/2 = head-on.
    pub angle_rad: f64,
    /// Spin about +y (normal to the impact plane) [rad/s].
    pub spin_y_rad_s: f64,
    /// Spin about the direction of motion v̂ [rad/s].
    pub spin_par_rad_s: f64,
    /// Spin about y × v̂ [rad/s].
    pub spin_per_rad_s: f64,
    pub wall: WallKind,
    /// Number of APIs of the full lattice (None: the parameter set's `api_count`; 0: a bare
    /// carrier). `coverage` thins this count.
    pub api_count: Option<u32>,
    /// Fraction of the full lattice's APIs kept on the carrier, in [0, 1] (default 1): the
    /// lattice of `api_count` APIs is built as always and then randomly thinned to
    /// round(coverage · api_count) APIs, the subset drawn from a stream derived from `seed`
    /// ([`scene::thinned_indices`]). 1 is today's full lattice, bit for bit; 0 a bare carrier.
    /// Not Eq. 8's α (that is `ParamSet::coverage`, which is α = 0.5 for table1's 882 APIs).
    #[serde(default = "full_coverage", skip_serializing_if = "is_full_coverage")]
    pub coverage: f64,
    /// Seed of the lattice orientation (and of the coverage thinning).
    pub seed: u64,
    pub settings: DemSettings,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn full_coverage() -> f64 {
    1.0
}

fn is_full_coverage(c: &f64) -> bool {
    *c == 1.0
}

impl ImpactConfig {
    /// A table1-style config with the given preset, speed and angle, no spin, elastic wall.
    pub fn new(params: ParamSet, speed_m_s: f64, angle_rad: f64) -> Self {
        ImpactConfig {
            params,
            speed_m_s,
            angle_rad,
            spin_y_rad_s: 0.0,
            spin_par_rad_s: 0.0,
            spin_per_rad_s: 0.0,
            wall: WallKind::Elastic,
            api_count: None,
            coverage: 1.0,
            seed: 0,
            settings: DemSettings::default(),
        }
    }
}

/// Why an impact could not be simulated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DemError {
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error("invalid impact config: {0}")]
    Config(String),
    #[error("numerical failure at t = {time_s:.4e} s: {what}")]
    Numerical { time_s: f64, what: String },
}

/// Highest impact speed the engine accepts [m/s] (the paper's range is 1–20; 50 is tested).
pub const MAX_SPEED_M_S: f64 = 200.0;
/// Highest spin component accepted [rad/s] (1e6 is tested; the paper uses ±1e5).
pub const MAX_SPIN_RAD_S: f64 = 1e7;
/// Most APIs accepted.
pub const MAX_APIS: u32 = 20_000;

pub(crate) fn validate(cfg: &ImpactConfig) -> Result<(), DemError> {
    cfg.params.clone().validate()?;
    let bad = |m: String| Err(DemError::Config(m));
    if !(cfg.speed_m_s.is_finite() && (0.0..=MAX_SPEED_M_S).contains(&cfg.speed_m_s)) {
        return bad(format!("speed_m_s must lie in [0, {MAX_SPEED_M_S}] m/s, got {}", cfg.speed_m_s));
    }
    if !(cfg.angle_rad.is_finite() && (0.0..=std::f64::consts::FRAC_PI_2).contains(&cfg.angle_rad)) {
        return bad(format!("angle_rad must lie in [0, pi/2] (0 = grazing, pi/2 = head-on), got {}", cfg.angle_rad));
    }
    for (name, w) in [
        ("spin_y_rad_s", cfg.spin_y_rad_s),
        ("spin_par_rad_s", cfg.spin_par_rad_s),
        ("spin_per_rad_s", cfg.spin_per_rad_s),
    ] {
        if !(w.is_finite() && w.abs() <= MAX_SPIN_RAD_S) {
            return bad(format!("{name} must be finite with |w| <= {MAX_SPIN_RAD_S} rad/s, got {w}"));
        }
    }
    if !(cfg.coverage.is_finite() && (0.0..=1.0).contains(&cfg.coverage)) {
        return bad(format!(
            "coverage must be finite and lie in [0, 1] (the fraction of the lattice's APIs kept), got {}",
            cfg.coverage
        ));
    }
    if let Some(n) = cfg.api_count {
        if n > MAX_APIS {
            return bad(format!("api_count {n} exceeds {MAX_APIS}"));
        }
    }
    let s = &cfg.settings;
    if !(s.settle_s.is_finite() && s.settle_s >= 0.0) {
        return bad(format!("settle_s must be >= 0 and finite, got {}", s.settle_s));
    }
    if !(s.dt_safety.is_finite() && s.dt_safety > 0.0 && s.dt_safety <= 1.0) {
        return bad(format!("dt_safety must lie in (0, 1], got {}", s.dt_safety));
    }
    if !(s.max_time_s.is_finite() && s.max_time_s > 0.0) {
        return bad(format!("max_time_s must be positive and finite, got {}", s.max_time_s));
    }
    if !(s.rolling_resistance.is_finite() && s.rolling_resistance >= 0.0) {
        return bad(format!("rolling_resistance must be >= 0 and finite, got {}", s.rolling_resistance));
    }
    if s.readings_after_off_s.iter().any(|r| !(r.is_finite() && *r >= 0.0)) {
        return bad("readings_after_off_s must be finite and >= 0".into());
    }
    if !(s.initial_gap_m.is_finite() && s.initial_gap_m >= 0.0) {
        return bad(format!("initial_gap_m must be >= 0 and finite, got {}", s.initial_gap_m));
    }
    if !(s.neighbor_skin_m.is_finite() && s.neighbor_skin_m > 0.0) {
        return bad(format!("neighbor_skin_m must be positive and finite, got {}", s.neighbor_skin_m));
    }
    if !(s.bare_share.is_finite() && (0.0..=1.0).contains(&s.bare_share)) {
        return bad(format!("bare_share must lie in [0, 1], got {}", s.bare_share));
    }
    Ok(())
}

/// Positions at one moment, for `--dump` (a picture of the impact like the paper's Fig. 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    pub time_s: f64,
    /// Sphere 0 is the carrier.
    pub positions_m: Vec<[f64; 3]>,
    pub velocities_m_s: Vec<[f64; 3]>,
    pub radii_m: Vec<f64>,
    /// Sticky wall: captured APIs.
    pub captured: Vec<bool>,
    /// The carrier's angular velocity [rad/s] (for motion relative to the carrier).
    pub carrier_spin_rad_s: [f64; 3],
    /// The engine's counters so far (e.g. API–API interactions between two snapshots).
    pub counters: Counters,
}

fn snapshot(e: &Engine) -> Snapshot {
    let n = e.sphere_count();
    Snapshot {
        time_s: e.time_s(),
        positions_m: (0..n).map(|i| e.position(i).into()).collect(),
        velocities_m_s: (0..n).map(|i| e.velocity(i).into()).collect(),
        radii_m: (0..n).map(|i| e.radius(i)).collect(),
        captured: (0..n).map(|i| e.is_captured(i)).collect(),
        carrier_spin_rad_s: e.spin(0).into(),
        counters: e.counters().clone(),
    }
}

/// Simulate one impact and read its outcome.
pub fn simulate(cfg: &ImpactConfig) -> Result<Outcome, DemError> {
    run(cfg, None, false, None).map(|(o, _)| o)
}

/// Simulate one impact starting from `start` (a re-impact) or, with `None`, from the fresh
/// lattice of `cfg` (then the outcome is [`simulate`]'s, bit for bit but `wall_time_s`), and
/// return the outcome with the agglomerate of the APIs still attached at the main reading
/// (t_off + settle; the hard cap, when it came first), in the carrier's body frame.
///
/// With a `start`, `cfg.api_count`, `cfg.coverage` and `cfg.seed` are not used: the agglomerate
/// says which APIs there are and how it is turned (turn it with [`Agglomerate::tumble`] first
/// to model a tumbling flight); its APIs are re-seated at rest (see [`agglomerate::reseat`]),
/// and the outcome's `reseat` reports how. The returned agglomerate's `impacts` is one more
/// than the start's; its APIs are the start's minus the detached ones
/// (`api_count` − `detached_count` of them).
pub fn simulate_agglomerate(
    cfg: &ImpactConfig,
    start: Option<&Agglomerate>,
) -> Result<(Outcome, Agglomerate), DemError> {
    let (o, a) = run(cfg, start, true, None)?;
    Ok((o, a.expect("tracked run returns its agglomerate")))
}

/// As [`simulate`], calling `sink` with a snapshot every `dump_every_s` of simulated time
/// (and at the start and the end).
pub fn simulate_with_dump(
    cfg: &ImpactConfig,
    dump_every_s: f64,
    sink: &mut dyn FnMut(&Snapshot),
) -> Result<Outcome, DemError> {
    if !(dump_every_s.is_finite() && dump_every_s > 0.0) {
        return Err(DemError::Config(format!("dump interval must be positive and finite, got {dump_every_s}")));
    }
    run(cfg, None, false, Some((dump_every_s, sink))).map(|(o, _)| o)
}

/// Snapshot interval [s] and the sink that receives each snapshot.
type DumpSink<'a> = (f64, &'a mut dyn FnMut(&Snapshot));

/// The agglomerate of the APIs attached now (the same test as η), body frame from `q`.
fn attached_agglomerate(e: &Engine, q: &nalgebra::UnitQuaternion<f64>, start: Option<&Agglomerate>) -> Agglomerate {
    let xc = e.position(0);
    let (mut apis_m, mut lattice_index) = (Vec::new(), Vec::new());
    for i in 1..e.sphere_count() {
        if !outcome::api_status(e, i).0 {
            apis_m.push((q.inverse_transform_vector(&(e.position(i) - xc))).into());
            lattice_index.push(e.api_ids()[i - 1]);
        }
    }
    Agglomerate {
        carrier_radius_m: e.radius(0),
        api_radius_m: e.laws().carrier_api.r_sum_m - e.radius(0),
        apis_m,
        lattice_index,
        orientation: [q.w, q.i, q.j, q.k],
        impacts: start.map_or(0, |a| a.impacts) + 1,
        initial_api_count: start.map_or(e.api_count() as u32, |a| a.initial_api_count),
    }
}

/// When to read η after t_off: the configured readings plus settle, sorted, unique.
struct Schedule {
    marks: Vec<f64>,
    next: usize,
}

impl Schedule {
    fn new(s: &DemSettings) -> Self {
        let mut marks: Vec<f64> = s.readings_after_off_s.clone();
        marks.push(s.settle_s);
        marks.sort_by(|a, b| a.partial_cmp(b).unwrap());
        marks.dedup();
        Schedule { marks, next: 0 }
    }
    fn done(&self) -> bool {
        self.next >= self.marks.len()
    }
}

/// What the step loop has seen so far.
#[derive(Default)]
struct Watch {
    readings: Vec<Reading>,
    /// The main reading (t_off + settle) with the carrier's velocity and spin then.
    settle: Option<(Reading, [f64; 3], [f64; 3])>,
    agg: Option<Agglomerate>,
    t_off: Option<f64>,
    first_contact: Option<f64>,
    hit_cap: bool,
}

fn carrier_state(e: &Engine) -> (Reading, [f64; 3], [f64; 3]) {
    (outcome::reading(e, 0.0), e.velocity(0).into(), e.spin(0).into())
}

/// Take every reading due now (at the first step at or after each mark; tolerance: rounding
/// of t). Returns true when the run may stop.
fn take_readings(
    e: &Engine,
    s: &DemSettings,
    sched: &mut Schedule,
    w: &mut Watch,
    track: Option<(&nalgebra::UnitQuaternion<f64>, Option<&Agglomerate>)>,
) -> bool {
    let Some(to) = w.t_off else { return false };
    while !sched.done() && e.time_s() >= to + sched.marks[sched.next] - 1e-3 * e.dt_s() {
        let mark = sched.marks[sched.next];
        let mut r = outcome::reading(e, mark);
        r.after_off_s = mark;
        if mark == s.settle_s {
            let (_, v, sp) = carrier_state(e);
            w.settle = Some((r, v, sp));
            if let Some((q, start)) = track {
                w.agg = Some(attached_agglomerate(e, q, start));
            }
        }
        if s.readings_after_off_s.contains(&mark) {
            w.readings.push(r);
        }
        sched.next += 1;
    }
    sched.done() && !e.dev_flags().fixed_end
}

fn non_finite(e: &Engine) -> DemError {
    DemError::Numerical { time_s: e.time_s(), what: "non-finite position or velocity".into() }
}

fn run(
    cfg: &ImpactConfig,
    start: Option<&Agglomerate>,
    track: bool,
    mut dump: Option<DumpSink<'_>>,
) -> Result<(Outcome, Option<Agglomerate>), DemError> {
    let clock = Instant::now();
    let (mut e, reseat) = Engine::start(cfg, start)?;
    // Carrier orientation (body → lab), integrated only when the agglomerate is wanted.
    let mut q = e.orientation0();
    let energy_initial_j = e.total_energy();
    let s = &cfg.settings;
    let mut sched = Schedule::new(s);
    let mut w = Watch::default();
    let mut next_dump = 0.0;
    loop {
        if w.first_contact.is_none() && e.flags().any_on_wall {
            w.first_contact = Some(e.time_s());
        }
        if w.t_off.is_none() && e.impact_over() {
            w.t_off = Some(e.time_s());
        }
        let t_read = Instant::now();
        let stop = take_readings(&e, s, &mut sched, &mut w, track.then_some((&q, start)));
        e.add_outcome_time(t_read.elapsed().as_secs_f64());
        if stop {
            break;
        }
        if let Some((every, sink)) = dump.as_mut() {
            if e.time_s() >= next_dump {
                sink(&snapshot(&e));
                next_dump += *every;
            }
        }
        if e.time_s() >= s.max_time_s {
            // With `fixed_end` the cap is the planned end: only a missing reading is a hit.
            w.hit_cap = !sched.done() || w.t_off.is_none();
            break;
        }
        let w_before = e.spin(0);
        e.step();
        if track {
            // Mid-step carrier spin (exact for a constant spin); the carrier's spin changes only
            // at wall contacts and through its APIs, slowly on the scale of one step.
            q = nalgebra::UnitQuaternion::from_scaled_axis((w_before + e.spin(0)) * (0.5 * e.dt_s())) * q;
        }
        let (x0, v0) = (e.position(0), e.velocity(0));
        if !(x0.iter().all(|x| x.is_finite()) && v0.iter().all(|x| x.is_finite()))
            || (e.counters().steps % 1024 == 0 && !e.all_finite())
        {
            return Err(non_finite(&e));
        }
    }
    if !e.all_finite() {
        return Err(non_finite(&e));
    }
    if let Some((_, sink)) = dump.as_mut() {
        sink(&snapshot(&e));
    }
    if track && w.agg.is_none() {
        w.agg = Some(attached_agglomerate(&e, &q, start));
    }
    let t_out = Instant::now();
    let agg = w.agg.take();
    let mut outcome = finish(&e, cfg, w, energy_initial_j, reseat);
    e.add_outcome_time(t_out.elapsed().as_secs_f64());
    outcome.timers = e.timers();
    outcome.wall_time_s = clock.elapsed().as_secs_f64();
    Ok((outcome, agg))
}

/// The outcome from the engine's final state and what the loop saw.
fn finish(e: &Engine, cfg: &ImpactConfig, w: Watch, energy_initial_j: f64, reseat: Option<Reseat>) -> Outcome {
    let t = e.time_s();
    let (main, v, sp) = w.settle.unwrap_or_else(|| {
        let (mut r, v, sp) = carrier_state(e);
        r.after_off_s = t - w.t_off.unwrap_or(t);
        (r, v, sp)
    });
    let n_api = e.api_count() as u32;
    let speed = cfg.speed_m_s;
    let (v_in, w_in) = e.initial_motion();
    let (vx0, vz0) = (v_in.x, v_in.z);
    let tiny = 1e-12 * speed.max(f64::MIN_POSITIVE);
    let (vel, spin) = (nalgebra::Vector3::from(v), nalgebra::Vector3::from(sp));
    let rc = e.radius(0);
    let count = |f: f64| (f * n_api.max(1) as f64).round() as u32;
    Outcome {
        detached_fraction: main.detached_fraction,
        north_fraction: main.north_fraction,
        south_fraction: main.south_fraction,
        deposited_fraction: main.deposited_fraction,
        api_count: n_api,
        detached_count: if n_api == 0 { 0 } else { count(main.detached_fraction) },
        deposited_count: if n_api == 0 { 0 } else { count(main.deposited_fraction) },
        readings: w.readings,
        wall: cfg.wall,
        first_contact_s: w.first_contact,
        t_off_s: w.t_off,
        read_at_s: main.time_s,
        contact_duration_s: match (w.first_contact, w.t_off) {
            (Some(a), Some(b)) => b - a,
            (Some(a), None) => t - a,
            _ => 0.0,
        },
        carrier_velocity_m_s: v,
        carrier_spin_rad_s: sp,
        velocity_over_speed: (speed > 0.0).then(|| [v[0] / speed, v[1] / speed, v[2] / speed]),
        spin_radius_over_speed: (speed > 0.0).then(|| [sp[0] * rc / speed, sp[1] * rc / speed, sp[2] * rc / speed]),
        restitution_normal: (vz0.abs() > tiny).then(|| -v[2] / vz0),
        restitution_tangential: (vx0.abs() > tiny).then(|| v[0] / vx0),
        delta_k_j: 0.5 * e.mass(0) * (vel - v_in).norm_squared(),
        delta_a_j: 0.5 * e.inertia(0) * (spin - w_in).norm_squared(),
        max_overlap_over_radius: e.overlaps().max(),
        max_overlaps: e.overlaps(),
        energy_initial_j,
        energy_final_j: e.total_energy(),
        dt_s: e.dt_s(),
        step_rule: e.step_rule().clone(),
        steps: e.counters().steps,
        simulated_time_s: t,
        hit_time_cap: w.hit_cap,
        counters: e.counters().clone(),
        wall_time_s: 0.0,
        timers: StageTimers::default(),
        reseat,
    }
}

#[cfg(test)]
mod dev_flag_tests {
    use super::*;

    #[test]
    fn parse_names_and_reject_unknown() {
        assert_eq!(DevFlags::parse("").unwrap(), DevFlags::default());
        let f = DevFlags::parse("all_wall, fixed_end").unwrap();
        assert!(f.all_wall && f.fixed_end && !f.all_api_pairs && !f.beyond_cutoff && !f.always_spin);
        let all = DevFlags::parse("all").unwrap();
        assert!(all.all_api_pairs && all.all_wall && all.beyond_cutoff && all.always_spin && all.fixed_end);
        let e = DevFlags::parse("all_walls").unwrap_err();
        assert_eq!(e, NameError::DevFlag("all_walls".into()));
        assert!(e.to_string().contains("unknown WALLIMPACT_DEM_DEV flag `all_walls`"), "{e}");
    }

    #[test]
    fn default_settings_serialise_without_dev() {
        let s = serde_json::to_string(&DemSettings::default()).unwrap();
        assert!(!s.contains("dev"), "{s}");
        let back: DemSettings = serde_json::from_str(&s).unwrap();
        assert_eq!(back, DemSettings::default());
    }

    /// Every skip switched off gives the same outcome as the default, bit for bit (run-length
    /// quantities aside for `fixed_end`), with more work in the counters.
    #[test]
    fn skips_off_change_cost_not_result() {
        if std::env::var_os(DevFlags::ENV).is_some() {
            return; // the default run would not be the default
        }
        let mut cfg = ImpactConfig::new(ParamSet::table1(), 10.0, 45f64.to_radians());
        cfg.api_count = Some(120);
        cfg.params.friction = 0.0; // so that always_spin has something to switch on
        cfg.settings.readings_after_off_s = vec![];
        cfg.settings.settle_s = 0.5e-6;
        let base = simulate(&cfg).unwrap();
        let mut off = cfg.clone();
        off.settings.dev = DevFlags::parse("all").unwrap();
        off.settings.max_time_s = base.simulated_time_s + 0.3e-6;
        let o = simulate(&off).unwrap();
        assert_eq!(o.detached_fraction, base.detached_fraction);
        assert_eq!(o.restitution_normal, base.restitution_normal);
        assert_eq!(o.restitution_tangential, base.restitution_tangential);
        assert_eq!(o.carrier_velocity_m_s, base.carrier_velocity_m_s);
        assert_eq!(o.t_off_s, base.t_off_s);
        assert!(!o.hit_time_cap);
        assert!(o.steps > base.steps);
        assert!(o.counters.api_api_pair_tests > base.counters.api_api_pair_tests);
        assert!(o.counters.wall_tests > base.counters.wall_tests);
        assert_eq!(base.counters.spin_steps, 0);
        assert_eq!(o.counters.spin_steps, o.steps);
    }
}
